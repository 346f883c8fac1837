"""The ``sprag-atlas`` command: parse, call, report. No physics here.

Commands: ``sweep`` (a scene to a NetCDF atlas), ``point`` (one point's eigenvalues
and regime), ``info`` (what an atlas holds). Every bad input -- ours
(:class:`~sprag_atlas.errors.InputError`) or the option parser's -- ends as one line
``error: <field>: <message>`` on stderr and exit code 2, before anything is written.

Other modules add commands with a ``register(app)`` function, one line each below.
"""

from __future__ import annotations

import json
import math
import shlex
import sys
import time
from pathlib import Path
from typing import Any, Optional

import typer
from typer.core import TyperGroup

try:  # typer >= 0.20 carries its own copy of click
    from typer._click import exceptions as _click_exc
except ImportError:  # pragma: no cover - older typer on top of click
    from click import exceptions as _click_exc

from . import __version__
from .engine import DEFAULT_CHUNK_POINTS, DEFAULT_SCHEDULER_TIMEOUT, MAX_WORKERS
from .errors import InputError

EXIT_BAD_INPUT = 2

#: the arguments of the running command, for the ``history`` attribute
_INVOCATION: list[str] = []


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _error(field: str, message: str) -> None:
    typer.echo(f"error: {field}: {_one_line(message)}", err=True)


class _OneLineErrors(TyperGroup):
    """Every bad-input error as one line on stderr, exit code 2, no traceback."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        global _INVOCATION
        _INVOCATION = list(sys.argv[1:] if args is None else args)
        try:
            rv = super().main(
                args=args,
                prog_name=prog_name,
                complete_var=complete_var,
                standalone_mode=False,
                **extra,
            )
        except InputError as exc:
            _error(exc.field, exc.message)
            rv = EXIT_BAD_INPUT
        except OSError as exc:  # the environment (disk full, permissions), not a bug
            _error("io", str(exc))
            rv = 1
        except typer.Abort:
            typer.echo("error: aborted", err=True)
            rv = 1
        except _click_exc.NoArgsIsHelpError as exc:
            typer.echo(exc.ctx.get_help())
            rv = 0
        except _click_exc.ClickException as exc:
            param = getattr(exc, "param", None)
            field = param.name if param is not None and param.name else "usage"
            _error(field, exc.format_message())
            rv = EXIT_BAD_INPUT
        code = rv if isinstance(rv, int) else 0
        if standalone_mode:
            sys.exit(code)
        return code


app = typer.Typer(
    cls=_OneLineErrors,
    name="sprag-atlas",
    help=(
        "Maps of steady sliding, spragging and friction-induced instability in the "
        "static, 1-DOF and 2-DOF sprag models.\n\n"
        "\b\nExamples:\n"
        "  sprag-atlas sweep sweeps/example_1d.toml -o atlas_1d.nc\n"
        "  sprag-atlas point --model 1d --eps 0.5 --sigma 0.3 --beta -0.1\n"
        "  sprag-atlas info atlas_1d.nc"
    ),
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    add_completion=False,
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"sprag-atlas {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Show the version and exit."
    ),
) -> None:
    pass


_AXIS_HELP = "a number (fixed), a list a,b,c, a range start:stop:num or log:start:stop:num"


@app.command()
def sweep(
    scene: Optional[Path] = typer.Argument(None, help="TOML scene file (see sweeps/)."),
    output: Path = typer.Option(..., "-o", "--output", help="NetCDF file to write."),
    eps: Optional[str] = typer.Option(None, help=f"Sprag parameter eps = 1 - mu0 tan(theta): {_AXIS_HELP}."),
    theta: Optional[str] = typer.Option(None, help=f"Inclination [deg], 0 < theta < 180 (instead of eps): {_AXIS_HELP}."),
    mu0: Optional[str] = typer.Option(None, help="Friction coefficient mu0 > 0 [default 0.7]."),
    sigma: Optional[str] = typer.Option(None, help="Stiffness ratio sigma = k2/k > 0 [default 0.3]."),
    beta: Optional[str] = typer.Option(None, help="Friction-slope parameter beta [default 0]."),
    gamma: Optional[str] = typer.Option(None, help="Contact stiffness ratio gamma = kc/k > 0, 2d only [default 1]."),
    model: Optional[str] = typer.Option(None, help="Model: static, 1d or 2d [default: the scene's, else 1d]."),
    vars_: Optional[str] = typer.Option(
        None,
        "--vars",
        help="Outputs, comma-separated: regime, growth_rate, frequency, eigenvalues, "
        "normal_force_ratio [default: the scene's, else all but eigenvalues].",
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output file."),
    workers: int = typer.Option(2, help=f"Worker threads (local scheduler), 1..{MAX_WORKERS}."),
    chunk_points: Optional[int] = typer.Option(
        None,
        help="Points per block (and per HDF5 chunk) [default: about 32 MiB of outputs a "
        f"block, a power of two up to {DEFAULT_CHUNK_POINTS}; smaller for grids that would "
        "give fewer than 4 blocks a worker].",
    ),
    scheduler: Optional[str] = typer.Option(
        None, help="Address of a dask.distributed scheduler, e.g. tcp://127.0.0.1:8786."
    ),
    scheduler_timeout: float = typer.Option(
        DEFAULT_SCHEDULER_TIMEOUT, help="Seconds to wait for the scheduler to answer, and for "
        "a worker while the cluster has none; then exit 2 with one line."
    ),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Progress bar on a terminal."),
    compression: str = typer.Option("zlib", help="none, zlib (level 1 + shuffle) or zstd."),
    dtype: str = typer.Option("float64", help="float64 or float32 for the float variables."),
) -> None:
    """Sweep a scene over its grid and write a NetCDF atlas.

    Flags override the scene file; a flag with one number fixes that parameter, a
    list or a range sweeps it. Axes from flags alone are ordered eps|theta, mu0,
    sigma, beta, gamma.

    \b
    Examples:
      sprag-atlas sweep sweeps/example_1d.toml -o atlas_1d.nc
      sprag-atlas sweep --model 1d --eps=-3:1:201 --sigma log:0.01:10:151 --beta=-1 -o a.nc
      sprag-atlas sweep sweeps/example_2d.toml --gamma 0.4 --vars regime -o g04.nc
      sprag-atlas sweep sweeps/example_1d.toml --scheduler tcp://127.0.0.1:8786 -o a.nc
    """
    from .engine import sweep_to_file
    from .scenes import build_scene
    from .store import history_line

    sc = build_scene(
        scene,
        model=model,
        outputs=vars_,
        outputs_field="vars",
        eps=eps,
        theta=theta,
        mu0=mu0,
        sigma=sigma,
        beta=beta,
        gamma=gamma,
    )
    t0 = time.perf_counter()
    path = sweep_to_file(
        sc,
        output,
        overwrite=overwrite,
        workers=workers,
        chunk_points=chunk_points,
        scheduler=scheduler,
        scheduler_timeout=scheduler_timeout,
        progress=progress,
        compression=compression,
        dtype=dtype,
        history=history_line(shlex.join(["sprag-atlas", *map(str, _INVOCATION)])),
    )
    dims = " x ".join(f"{n} {len(v)}" for n, v in sc.axes.items())
    typer.echo(f"wrote {path}: {sc.model}, {dims} = {sc.n_points} points in {time.perf_counter() - t0:.2f} s")


def _json_safe(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if hasattr(value, "item"):  # numpy scalar
        return _json_safe(value.item())
    return value


@app.command()
def point(
    model: str = typer.Option("1d", help="Model: static, 1d or 2d."),
    eps: Optional[str] = typer.Option(None, help="Sprag parameter eps = 1 - mu0 tan(theta)."),
    theta: Optional[str] = typer.Option(None, help="Inclination [deg], 0 < theta < 180 (instead of eps)."),
    mu0: Optional[str] = typer.Option(None, help="Friction coefficient mu0 > 0 [default 0.7]."),
    sigma: Optional[str] = typer.Option(None, help="Stiffness ratio sigma = k2/k > 0 [default 0.3]."),
    beta: Optional[str] = typer.Option(None, help="Friction-slope parameter beta [default 0]."),
    gamma: Optional[str] = typer.Option(None, help="Contact stiffness ratio gamma = kc/k > 0, 2d only [default 1]."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of text."),
) -> None:
    """One point: its regime, eigenvalues, N/L and the derived theta, eps and delta.

    \b
    Examples:
      sprag-atlas point --model 1d --eps 0.5 --sigma 0.3 --beta=-0.1
      sprag-atlas point --model 2d --theta 30 --sigma 1 --gamma 1 --json
      sprag-atlas point --model static --theta 50 --mu0 0.7
    """
    from .api import point as point_api

    params = {"eps": eps, "theta": theta, "mu0": mu0, "sigma": sigma, "beta": beta, "gamma": gamma}
    result = point_api(model=model, **params)
    if as_json:
        typer.echo(json.dumps(_json_safe(result), allow_nan=False))
        return
    typer.echo(f"model               {model}")
    for key in ("regime", "eps", "theta_deg", "delta", "normal_force_ratio", "growth_rate", "frequency"):
        if key in result:
            value = result[key]
            text = f"{value:.17g}" if isinstance(value, float) else str(value)
            typer.echo(f"{key:<20}{text}")
    if result.get("eigenvalues"):
        typer.echo("eigenvalues")
        for re_, im_ in result["eigenvalues"]:
            typer.echo(f"  {re_:+.17g} {im_:+.17g}i")
    if result.get("ill_conditioned"):
        typer.echo("note                near a multiple root: reduced accuracy")


def summarize(path: Path) -> dict[str, Any]:
    """What ``info`` reports about an atlas file, as a dict."""
    import numpy as np

    from .models.regimes import REGIME_NAMES
    from .store import open_atlas

    ds = open_atlas(path)
    try:
        if "model" not in ds.attrs:
            raise InputError("file", f"{str(path)!r} is not a sprag-atlas file (no 'model' attribute)")
        axes = {}
        for name in ds.dims:
            if name == "root" or name not in ds.coords:
                continue
            v = ds[name].values
            axes[name] = {
                "size": int(v.size),
                "min": float(np.min(v)),
                "max": float(np.max(v)),
                "units": ds[name].attrs.get("units", ""),
            }
        fixed = {k: float(ds[k].values) for k in ds.coords if ds[k].ndim == 0}
        out: dict[str, Any] = {
            "file": str(path),
            "model": ds.attrs.get("model"),
            "title": ds.attrs.get("title", ""),
            "source": ds.attrs.get("source", ""),
            "history": ds.attrs.get("history", ""),
            "axes": axes,
            "fixed": fixed,
            "variables": list(ds.data_vars),
        }
        if "regime" in ds:
            counts = np.zeros(len(REGIME_NAMES), dtype=np.int64)
            reg = ds["regime"]
            lead = reg.dims[0]
            row = int(np.prod(reg.shape[1:], dtype=np.int64)) or 1
            step = max(1, 2**22 // row)  # bounded memory whatever the file size
            for start in range(0, reg.shape[0], step):
                block = np.asarray(reg.isel({lead: slice(start, start + step)}).values)
                counts += np.bincount(block.ravel().astype(np.int64), minlength=len(REGIME_NAMES))[
                    : len(REGIME_NAMES)
                ]
            total = int(counts.sum())
            out["points"] = total
            out["regimes"] = {
                name: {"count": int(c), "fraction": (c / total if total else 0.0)}
                for name, c in zip(REGIME_NAMES, counts)
            }
        return out
    finally:
        ds.close()


@app.command()
def info(
    file: Path = typer.Argument(..., help="A NetCDF atlas written by 'sprag-atlas sweep'."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of text."),
    scene: bool = typer.Option(
        False, "--scene", help="Print only the scene (TOML) that made the file: a re-runnable input."
    ),
) -> None:
    """What an atlas holds: model, axes and their ranges, fixed values, regime fractions.

    \b
    Examples:
      sprag-atlas info atlas_1d.nc
      sprag-atlas info atlas_1d.nc --json
      sprag-atlas info atlas_1d.nc --scene > again.toml && sprag-atlas sweep again.toml -o again.nc
    """
    if scene:
        from .store import open_atlas

        with open_atlas(file) as ds:
            text = ds.attrs.get("scene")
        if not text:
            raise InputError("file", f"{str(file)!r} has no 'scene' attribute")
        typer.echo(text, nl=False)
        return
    s = summarize(file)
    if as_json:
        typer.echo(json.dumps(_json_safe(s), allow_nan=False))
        return
    typer.echo(f"file      {s['file']}")
    typer.echo(f"model     {s['model']}")
    typer.echo(f"title     {s['title']}")
    typer.echo(f"source    {s['source']}")
    typer.echo("axes")
    for name, a in s["axes"].items():
        typer.echo(f"  {name:<7}{a['size']:>8} points  {a['min']:.6g} .. {a['max']:.6g}  [{a['units']}]")
    if s["fixed"]:
        typer.echo("fixed")
        for name, v in s["fixed"].items():
            typer.echo(f"  {name:<7}= {v:.6g}")
    typer.echo(f"variables {', '.join(s['variables'])}")
    if "regimes" in s:
        typer.echo(f"regimes   ({s['points']} points)")
        for name, r in s["regimes"].items():
            typer.echo(f"  {name:<18}{r['fraction']:8.2%}  {r['count']}")


# Commands of other modules: one line each.
from .plot.commands import register as _register_plot  # noqa: E402

_register_plot(app)
from .simulate.commands import register as _register_simulate  # noqa: E402

_register_simulate(app)


def main() -> None:
    """Console entry point (``sprag-atlas``)."""
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
