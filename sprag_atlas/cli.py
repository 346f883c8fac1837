"""The ``sprag-atlas`` command: parse, call, report. No physics here.

Commands: ``sweep`` (a scene to a NetCDF atlas), ``point`` (one point's eigenvalues
and regime), ``info`` (what an atlas holds). Every bad input -- ours
(:class:`~sprag_atlas.errors.InputError`) or the option parser's -- ends as one line
``error: <field>: <message>`` on stderr and exit code 2, before anything is written.

Other modules add commands with a ``register(app)`` function, one line each below.
"""

from __future__ import annotations

import atexit
import errno
import json
import math
import os
import signal
import sys
import threading
import time
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Optional

import typer
from typer.core import TyperGroup

try:  # typer >= 0.20 carries its own copy of click
    from typer._click import exceptions as _click_exc
except ImportError:  # pragma: no cover - older typer on top of click
    from click import exceptions as _click_exc

from . import vocabulary as V
from .commands.options import (FILE, MAX_POINTS, MODELS_TEXT, NONLINEAR, OVERWRITE, RUN, SCENE, cli_text, command_history,
                               key_values, parameter, parameter_option, with_options)
from .errors import InputError, Terminated

EXIT_BAD_INPUT = 2

#: characters of an error line at most (a message quotes what it refuses: bounded here too)
MAX_LINE = 2000
#: exit status of a failure that is sprag-atlas's own (a bug): one line too
EXIT_INTERNAL = 1


def _one_line(text: str) -> str:
    line = " ".join(str(text).split())
    return line if len(line) <= MAX_LINE else line[: MAX_LINE - 3] + "..."


def _error(field: str, message: str) -> None:
    typer.echo(f"error: {field}: {_one_line(cli_text(message))}", err=True)


#: signals that end a run like Ctrl-C: temporary files removed, exit 128 + signum
_TERMINATING = ("SIGTERM", "SIGHUP")


def _raise_terminated(signum, frame) -> None:
    raise Terminated(signum)


@contextmanager
def _terminate_like_ctrl_c():
    """In the main thread, SIGTERM/SIGHUP raise :class:`Terminated` (unless ignored, e.g. nohup)."""
    installed = {}
    if threading.current_thread() is threading.main_thread():
        for name in _TERMINATING:
            signum = getattr(signal, name, None)
            if signum is None or signal.getsignal(signum) is signal.SIG_IGN:
                continue
            installed[signum] = signal.signal(signum, _raise_terminated)
    try:
        yield
    finally:
        for signum, previous in installed.items():
            signal.signal(signum, previous)


class _Stopped(Exception):
    """A KeyboardInterrupt or :class:`Terminated` carried past click's handler."""

    def __init__(self, interrupt: KeyboardInterrupt):
        self.interrupt = interrupt
        super().__init__(repr(interrupt))


def _interrupted(exc: KeyboardInterrupt) -> int:
    """The line and status of a run a signal ended (:func:`sprag_atlas.ending.report`):
    128 + N, nothing changed -- or, once its output was published
    (:func:`sprag_atlas.outputs.published`), success: the file is complete and the
    caller must be able to tell from the status that it changed."""
    from .ending import report

    return report(getattr(exc, "signum", signal.SIGINT))


def _flush_warnings(caught: list) -> None:
    """Warnings of a successful run, each as one line after the work (none before an error)."""
    seen = set()
    for w in caught:
        text = _one_line(cli_text(f"{w.category.__name__}: {w.message}"))
        if text not in seen:
            seen.add(text)
            typer.echo(f"warning: {text}", err=True)


class _OneLineErrors(TyperGroup):
    """Every failure as one line on stderr, no traceback, no warnings before it.

    Exit codes: 0 success (also when a signal arrives after the output was published);
    2 bad input, an unwritable target or a full disk (nothing written); 130 Ctrl-C,
    128 + N for SIGTERM (143) and SIGHUP (129), temporary files removed, nothing
    changed; 1 a failure of sprag-atlas itself (a bug), one line too.
    """

    def get_help_option(self, ctx):
        """The group's ``--help``, with False as its value when it is not given (not None):
        Typer coerces a parameter's value through pydantic unless it is a plain bool, and
        importing pydantic to read a flag nobody gave took 0.1 s of every subcommand's
        ``--help``."""
        option = super().get_help_option(ctx)
        if option is not None and option.default is None:
            option.default = False
        return option

    def resolve_command(self, ctx, args):
        """The subcommand, its parameters coerced without pydantic where a plain step
        does (:mod:`sprag_atlas.commands.coercion`: 0.1-0.2 s of every command)."""
        from .commands.coercion import install

        name, command, rest = super().resolve_command(ctx, args)
        install(command, ctx)
        return name, command, rest

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt as exc:  # past click's own handler, which prints a blank line
            raise _Stopped(exc) from None

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        from .outputs import reset_published

        reset_published()
        # the command line, for the history of every file the command writes (command_history)
        extra.setdefault("obj", {"argv": [str(a) for a in (sys.argv[1:] if args is None else args)]})
        caught: list = []
        try:
            with _terminate_like_ctrl_c(), warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("default")
                rv = super().main(
                    args=args,
                    prog_name=prog_name,
                    complete_var=complete_var,
                    standalone_mode=False,
                    **extra,
                )
            _flush_warnings(caught)
        except InputError as exc:
            _error(exc.field, exc.message)
            rv = EXIT_BAD_INPUT
        except OSError as exc:  # the environment (disk full, permissions), not a bug
            field = "output" if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EROFS) else "io"
            where = f": {exc.filename!r}" if exc.filename else ""
            _error(field, f"{exc.strerror or exc}{where}")
            rv = EXIT_BAD_INPUT
        except _Stopped as exc:
            rv = _interrupted(exc.interrupt)
        except KeyboardInterrupt as exc:  # outside a command (while parsing)
            rv = _interrupted(exc)
        except typer.Abort:  # click's own Ctrl-C (at a prompt)
            typer.echo("error: interrupted", err=True)
            rv = 128 + signal.SIGINT
        except _click_exc.NoArgsIsHelpError as exc:
            typer.echo(exc.ctx.get_help())
            rv = 0
        except _click_exc.ClickException as exc:
            param = getattr(exc, "param", None)
            field = param.name if param is not None and param.name else "usage"
            _error(field, exc.format_message())
            rv = EXIT_BAD_INPUT
        except (typer.Exit, SystemExit):
            raise
        except Exception as exc:  # a bug: still one line (SPRAG_ATLAS_TRACEBACK=1 shows the traceback)
            import os

            if os.environ.get("SPRAG_ATLAS_TRACEBACK"):
                raise
            _error("internal", f"{type(exc).__name__}: {exc} (a bug of sprag-atlas: please report the command "
                               "line; SPRAG_ATLAS_TRACEBACK=1 shows where)")
            rv = EXIT_INTERNAL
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
        from . import __version__

        typer.echo(f"sprag-atlas {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Show the version and exit."
    ),
) -> None:
    pass


_NOT_DEFAULT = [o for o in V.OUTPUTS if o not in V.MODELS["1d"].default_outputs]
_VARS_HELP = (f"Outputs, comma-separated: {', '.join(V.OUTPUTS)} "
              f"[default: the scene's, else all but {', '.join(_NOT_DEFAULT)}].")


@app.command()
@with_options(OVERWRITE, RUN, FILE, MAX_POINTS, NONLINEAR, after="vars_")
@with_options(SCENE, after="output")
def sweep(
    ctx: typer.Context,
    scene: Optional[Path] = typer.Argument(None, help="TOML scene file (see sweeps/)."),
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", help="NetCDF file to write (required unless --dry-run)."
    ),
    vars_: Optional[str] = typer.Option(None, "--vars", help=_VARS_HELP),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Progress bar on a terminal."),
    dry_run: bool = typer.Option(
        False, "--dry-run", help="Check everything and print the grid's points, blocks, output "
        "bytes and estimated time; compute and write nothing (-o, if given, is checked)."
    ),
    **common: Any,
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
      sprag-atlas sweep --eps=-3:1:10000 --sigma log:0.01:10:10000 --dry-run
    """
    from .api import sweep_to_file  # (api.sweep would reopen the file with xarray: 0.5 s for nothing here)
    from .scenes import build_scene
    from .store import check_netcdf_target

    target = None
    if output is not None:  # checked first (with --dry-run too); never the scene file itself
        target = check_netcdf_target(output, common["overwrite"], inputs=(scene,))
    sc = build_scene(scene, model=common["model"], outputs=vars_, outputs_field="vars",
                     max_points=common["max_points"], nonlinear=key_values("nonlinear", common["nonlinear"]),
                     **{n: common[n] for n in V.PARAMETERS})
    run = {k: common[k] for k in ("workers", "chunk_points", "scheduler", "scheduler_timeout", "compression", "dtype")}
    if dry_run:
        _print_plan(sc, output, **run)
        return
    if output is None:
        raise InputError("output", "missing option '-o' / '--output' (needed unless --dry-run)")
    t0 = time.perf_counter()
    sweep_to_file(sc, output, overwrite=common["overwrite"], progress=progress, history=command_history(ctx), **run)
    dims = " x ".join(f"{n} {len(v)}" for n, v in sc.axes.items())
    typer.echo(f"wrote {target}: {sc.model}, {dims} = {sc.n_points} points in {time.perf_counter() - t0:.2f} s")
    if any(o in V.NONLINEAR_OUTPUTS for o in sc.outputs):  # the runs' outcome, from the file itself
        import netCDF4

        with netCDF4.Dataset(target) as ds:
            typer.echo(ds.getncattr("nonlinear_summary"))


def _print_plan(sc, output, *, workers, chunk_points, scheduler, scheduler_timeout, compression, dtype) -> None:
    """``sweep --dry-run``: the run's options checked as ``sweep_to_file`` checks them
    (the scheduler not contacted; the target was checked by the caller), then its
    plan; nothing computed or written."""
    from .engine import check_run_options
    from .plan import plan_sweep
    from .store import check_compression, check_dtype

    check_run_options(workers, chunk_points, scheduler, scheduler_timeout)
    check_compression(compression)
    check_dtype(dtype)
    plan = plan_sweep(sc, workers=workers, chunk_points=chunk_points, distributed=scheduler is not None,
                      dtype=dtype, compression=compression)
    for line in plan.lines():
        typer.echo(line)
    typer.echo(f"dry run: nothing computed{'' if output is None else f', {str(output)!r} not written'}")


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
@with_options([parameter("model", str, typer.Option("1d", help=f"Model: {MODELS_TEXT}.")),
               *[parameter_option(n, axis=False) for n in V.PARAMETERS]], after="")
def point(
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of text."),
    **params: Any,
) -> None:
    """One point: its regime, eigenvalues, N/L and the derived theta, eps and delta.

    \b
    Examples:
      sprag-atlas point --model 1d --eps 0.5 --sigma 0.3 --beta=-0.1
      sprag-atlas point --model 2d --theta 30 --sigma 1 --gamma 1 --json
      sprag-atlas point --model static --theta 50 --mu0 0.7
    """
    from .api import point as point_api

    model = params.pop("model")
    result = point_api(model=model, **params)
    if as_json:
        typer.echo(json.dumps(_json_safe(result), allow_nan=False))
        return
    typer.echo(f"model               {model}")
    for key in ("regime", "stability", "eps", "theta_deg", "delta", *V.DAMPING, "normal_force_ratio",
                "growth_rate", "frequency", "damping_ratio"):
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


#: what ``info`` reports of a simulation file's run, from its attributes
_RUN_POINT = ("mu0", "beta", "eps", "theta_deg", "sigma", "gamma")
_RUN_CYCLE = ("period", "amplitude", "velocity_amplitude", "stick_fraction")


def _file_header(ds, path: Path) -> dict[str, Any]:
    """The lines every ``info`` starts with: the file and its global attributes."""
    a = ds.attrs
    return {"file": str(path), "model": a.get("model"), "title": a.get("title", ""),
            "source": a.get("source", ""), "history": a.get("history", "")}


def _summarize_simulation(ds, path: Path) -> dict[str, Any]:
    """What ``info`` reports about a simulation file (``sprag-atlas simulate``)."""
    import numpy as np

    from .store import read_values

    t = read_values(ds["time"], path)
    seconds = (t - np.datetime64("1970-01-01")) / np.timedelta64(1, "s") if t.dtype.kind == "M" else t
    a = ds.attrs
    return {
        **_file_header(ds, path), "kind": "simulation", "samples": int(t.size), "time_s": [float(seconds[0]), float(seconds[-1])] if t.size else [],
        "method": a.get("method"), "rtol": a.get("rtol"), "status": a.get("status_message", ""),
        "point": {**{k: a[k] for k in _RUN_POINT if k in a},  # and the dampers, where the run had them
                  **{n: a[f"realisation_{n}"] for n in V.DAMPING if f"realisation_{n}" in a}},
        "variables": list(ds.data_vars),
        "settling": a.get("settling_message", ""),
        "limit_cycle": {k: a[k] for k in _RUN_CYCLE if k in a},
    }


def summarize(path: Path) -> dict[str, Any]:
    """What ``info`` reports about an atlas, simulation, boundaries or critical file,
    as a dict (``InputError`` for a bad file)."""
    from .models.regimes import FLAG_VALUES, REGIME_NAMES
    from .store import open_checked, read_values, regime_counts, response_summary

    # validated against its kind's schema before any use; an atlas through netCDF4 alone
    # where it can be (xarray's import would take longer than the rest of the command)
    ds, kind = open_checked(path, plain=True)
    try:
        if kind == "series":
            return _summarize_simulation(ds, path)
        if kind in ("boundaries", "critical"):
            from .store.boundaries import traced_summary

            return {**_file_header(ds, path), **traced_summary(ds)}
        axes = {}
        for name in ds.dims:
            if name == "root" or name not in ds.coords:
                continue
            v = read_values(ds[name], path)
            axes[name] = {
                "size": int(v.size),
                "min": float(v.min()),
                "max": float(v.max()),
                "units": ds[name].attrs.get("units", ""),
            }
        fixed = {k: float(read_values(ds[k], path)) for k in ds.coords if ds[k].ndim == 0}
        out: dict[str, Any] = {
            **_file_header(ds, path),
            "axes": axes,
            "fixed": fixed,
            "variables": list(ds.data_vars),
        }
        if "regime" in ds:
            counts = regime_counts(ds, path)[list(FLAG_VALUES)]
            total = int(counts.sum())
            out["points"] = total
            out["regimes"] = {
                name: {"count": int(c), "fraction": (c / total if total else 0.0)}
                for name, c in zip(REGIME_NAMES, counts)
            }
        if "stability" in ds:
            out.update(_verdict.stability_summary(ds, path))
        if "response" in ds:
            out.update(response_summary(ds, path))
        return out
    finally:
        ds.close()


@app.command()
def info(
    file: Path = typer.Argument(..., help="A NetCDF file of sweep, design, simulate, boundaries or critical."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of text."),
    scene: bool = typer.Option(
        False, "--scene", help="Print only the scene (TOML) that made the file: a re-runnable input."
    ),
    intervals: Optional[str] = typer.Option(
        None, "--intervals", metavar="AXIS", help="Also list the stable intervals along AXIS at each "
        "combination of the other axes, each end located by bisection on the exact verdict."
    ),
) -> None:
    """What an atlas holds: model, axes and their ranges, fixed values, regime fractions
    (of a simulation file: the run's point, method, samples and limit cycle; of a
    boundaries or critical file: what was traced and found).

    \b
    Examples:
      sprag-atlas info atlas_1d.nc
      sprag-atlas info atlas_1d.nc --json
      sprag-atlas info atlas_1d.nc --scene > again.toml && sprag-atlas sweep again.toml -o again.nc
      sprag-atlas info case5.nc --scene > again.toml && sprag-atlas simulate again.toml -o again.nc
    """
    if scene and (as_json or intervals is not None):
        raise InputError("--scene", f"prints the scene's TOML alone; not with {'--json' if as_json else '--intervals'}")
    if scene:  # the attribute alone: no summary read (regime counts go through the whole file)
        from .store import open_checked

        ds, _ = open_checked(file, plain=True)
        with ds:
            text = ds.attrs.get("scene")
        if not text:
            raise InputError("file", f"{str(file)!r} has no 'scene' attribute")
        typer.echo(text, nl=False)
        return
    s = summarize(file)
    if intervals is not None:
        if s.get("kind"):
            raise InputError("--intervals", f"{str(file)!r} is a {s['kind']} file; intervals are an atlas's")
        s["intervals"] = _verdict.intervals_of_file(file, intervals)
    if as_json:
        typer.echo(json.dumps(_json_safe(s), allow_nan=False))
        return
    typer.echo(f"file      {s['file']}")
    typer.echo(f"model     {s['model']}")
    typer.echo(f"title     {s['title']}")
    typer.echo(f"source    {s['source']}")
    if s.get("kind") == "simulation":
        for line in _simulation_lines(s):
            typer.echo(line)
        return
    if s.get("kind") in ("boundaries", "critical"):
        for line in _traced_lines(s):
            typer.echo(line)
        return
    w = max([7] + [len(n) + 1 for n in [*s["axes"], *s["fixed"]]])  # a column for the longest name
    typer.echo("axes")
    for name, a in s["axes"].items():
        typer.echo(f"  {name:<{w}}{a['size']:>8} points  {a['min']:.6g} .. {a['max']:.6g}  [{a['units']}]")
    if s["fixed"]:
        typer.echo("fixed")
        for name, v in s["fixed"].items():
            typer.echo(f"  {name:<{w}}= {v:.6g}")
    typer.echo(f"variables {', '.join(s['variables'])}")
    if "regimes" in s:
        typer.echo(f"regimes   ({s['points']} points)")
        for name, r in s["regimes"].items():
            typer.echo(f"  {name:<18}{r['fraction']:8.2%}  {r['count']}")
    for line in _verdict.info_lines(s):
        typer.echo(line)
    for line in _response_lines(s):
        typer.echo(line)


def _response_lines(s: dict[str, Any]) -> list[str]:
    """A nonlinear atlas's outcomes: the share of each response, the cycles' ranges."""
    if "responses" not in s:
        return []
    lines = [f"responses ({sum(r['count'] for r in s['responses'].values())} points)"]
    lines += [f"  {name:<18}{r['fraction']:8.2%}  {r['count']}" for name, r in s["responses"].items()]
    for name, r in s["nonlinear_ranges"].items():
        lines.append(f"  {name:<26}{r['min']:.4g} .. {r['max']:.4g} [{r['units']}] ({r['points']} points)")
    if s.get("nonlinear_summary"):
        lines.append(s["nonlinear_summary"])
    return lines


def _simulation_lines(s: dict[str, Any]) -> list[str]:
    span = f", t = {s['time_s'][0]:.6g} .. {s['time_s'][1]:.6g} s" if s["time_s"] else ""
    lines = [f"run       {s['samples']} samples{span}, method {s['method']}, rtol {s['rtol']:.3g}: {s['status']}",
             "point     " + ", ".join(f"{k} = {v:.6g}" for k, v in s["point"].items()),
             f"variables {', '.join(s['variables'])}"]
    if s["settling"]:
        lines.append(f"settling  {s['settling']}")
    c = s["limit_cycle"]
    if c:
        lines.append(f"cycle     period {c.get('period', math.nan):.6g} s, amplitude {c.get('amplitude', math.nan):.6g} m, "
                     f"stick fraction {c.get('stick_fraction', math.nan):.4g}")
    return lines


def _traced_lines(s: dict[str, Any]) -> list[str]:
    fixed = ", ".join(f"{k} = {v:.6g}" for k, v in s["fixed"].items())
    if s["kind"] == "boundaries":
        lines = [f"slice     {s['x']} x {s['y']} ({s['targets']}), tol {s['tol']:.3g}",
                 f"curves    {s['curves']} ({s['nodes']} nodes), {s['codim2']} codimension-2 points, "
                 f"{s['flagged']} flagged cells"]
    else:
        lines = [f"along     {s['along']}, tol {s['tol']:.3g}",
                 f"found     {s['crossings']} crossings, {s['level_crossings']} level crossings, {s['extrema']} extrema"]
    return lines + ([f"fixed     {fixed}"] if fixed else []) + [f"variables {', '.join(s['variables'])}"]


# Commands of other modules: one line each.
from .commands import verdict as _verdict  # noqa: E402

_verdict.register(app)
from .commands.plot import register as _register_plot  # noqa: E402

_register_plot(app)
from .commands.simulate import register as _register_simulate  # noqa: E402

_register_simulate(app)
from .commands.design import register as _register_design  # noqa: E402

_register_design(app)
from .commands.trace import register as _register_trace  # noqa: E402

_register_trace(app)


def main() -> None:
    """Console entry point (``python -m sprag_atlas.cli``): run the command, then end the
    process (:func:`end_process`); a terminating signal ends it within a bounded time
    (:func:`sprag_atlas.ending.watch`)."""
    from .ending import watch

    watch()
    end_process(app(standalone_mode=False))


def end_process(code: int) -> None:
    """Exit with ``code`` without the interpreter's teardown, which took 0.06 s of
    ``--help``, 0.25 s of ``info`` and 0.4 s of ``point`` and ``plot`` (CPU, measured:
    collecting numba's, xarray's and matplotlib's modules at exit).  The streams are
    flushed and the ``atexit`` handlers run first, as at a normal exit; while another
    (non-daemon) thread runs, the exit is the normal one, which waits for it."""
    from .ending import flush_streams

    if any(t is not threading.main_thread() and not t.daemon for t in threading.enumerate()):
        sys.exit(code)
    flush_streams()
    atexit._run_exitfuncs()
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    main()
