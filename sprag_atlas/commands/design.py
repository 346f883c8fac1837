"""The ``design`` command: a design in physical units, swept and written; parse, call, report.

``register(app)`` adds it to a Typer app; :mod:`sprag_atlas.cli` registers it.  Its
parameters' flags are generated from the vocabulary (:data:`sprag_atlas.vocabulary.PHYSICAL`).
Bad input raises :class:`~sprag_atlas.errors.InputError` (one line, exit 2, nothing written).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import typer

from .. import vocabulary as V
from ..errors import InputError
from .options import (FILE, NONLINEAR, OVERWRITE, RUN, command_history, key_values, option, parameter, parameter_option,
                      with_options)

#: the physical parameters a design gives (V is for its simulation)
_PARAMETERS = tuple(n for n in V.PHYSICAL if n != "V")
_MODEL = parameter("model", Optional[str], typer.Option(
    None, "--model", help=f"{' or '.join(V.DESIGN_MODELS)} [default: the file's, else 1d]."))
_VARS = (f"Outputs, comma-separated: the atlas's ({', '.join(V.OUTPUTS)}), written in SI units "
         f"[default: the file's, else {', '.join(V.MODELS['2d'].default_outputs)}].")


@with_options([_MODEL, *[parameter_option(n, default=False) for n in _PARAMETERS]], after="output")
@with_options(OVERWRITE, RUN, FILE, NONLINEAR, [
    parameter_option("V", as_name="belt_speed", extra="With --simulate (one number), or with --friction-table "
                     "(the disc speed, an axis like any other: a number, a list or a range)."),
    option(V.DESIGN_SIMULATE["t_end"], given=True, help="With --simulate: the longest run [s] (the run goes on until "
           f"it settles) [default: {V.DESIGN_SIMULATE['t_end'].default_text}]; simulate's own --t-end is in tau."),
    option(V.FRICTION_TABLE, given=True, help="A measured friction curve (CSV: sliding speed [m/s], mu): mu0 and "
           "C_mu come from it at the disc speed --V (with --simulate it is the run's law too) [default: the file's "
           "friction_table]."),
], after="vars_")
def design(
    ctx: typer.Context,
    scene: Optional[Path] = typer.Argument(None, help="A design file (TOML, kind = \"design\")."),
    output: Path = typer.Option(..., "-o", "--output", help="NetCDF file to write."),
    vars_: Optional[str] = typer.Option(None, "--vars", help=_VARS),
    simulate: bool = typer.Option(False, "--simulate", help="Integrate the nonlinear model at the design's one point "
                                  "(all parameters fixed, --V given) and write its time series, as `simulate` does."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Progress bar on a terminal."),
    **common: Any,
) -> None:
    """Sweep a design given in physical units and write its atlas in SI units (1/s, Hz, N).

    Each point is mapped to the atlas's (theta, mu0, sigma = k2/k, beta = C_mu L/sqrt(m k2),
    gamma = kc/k) and evaluated by the same exact criteria, block by block as any sweep;
    every output of the atlas can be asked for (--vars stability,damping_ratio,eigenvalues:
    every mode's growth rate in 1/s, frequency in Hz and damping ratio); time in seconds
    through tau = t sqrt(k2/m).

    \b
    Examples:
      sprag-atlas design --model 2d --m 0.5 --k 1e5 --k2 2e5 --kc 4e5 --L 1000 --mu0 0.5 \\
          --C-mu=-0.01 --theta 10:170:81 -o pad.nc
      sprag-atlas design sweeps/design_pad.toml --vars stability,damping_ratio,eigenvalues -o pad.nc
      sprag-atlas plot pad.nc --var growth_rate_per_s
      sprag-atlas design --model 2d --m 0.5 --k 1e5 --k2 2e5 --kc 4e5 --L 1000 --mu0 0.5 \\
          --C-mu=-0.01 --theta 120 --V 2 --simulate -o run.nc

    With --simulate the one point is integrated (until it settles, --t-end the maximum)
    with m, k2, L, V and the dampers as given and Eq. 53's decay rate solved so that its
    slope at V is C_mu -- or, with a friction table, the table itself as the law of the
    slip phases (mu_s its value at v -> 0); the time series is written as by `simulate`.
    """
    from ..outputs import check_target
    from ..scenes import build_design, friction_table_of

    friction_table = common["friction_table"]
    check_target(output, common["overwrite"], inputs=tuple(Path(p) for p in (scene, friction_table) if p))
    speed = common["belt_speed"]
    tabled = not simulate or friction_table is not None or bool(friction_table_of(scene))
    d = build_design(scene, model=common["model"], outputs=vars_, nonlinear=key_values("nonlinear", common["nonlinear"]),
                     friction_table=friction_table, **{n: common[n] for n in _PARAMETERS},
                     **({"V": speed} if tabled else {}))
    if simulate:
        if vars_ is not None:
            raise InputError("vars", "is for a design sweep; --simulate writes the time series of one run "
                             "(its variables are the run's)")
        _simulate(d, None if speed is None else V.check_number("V", speed, positive=True), common["t_end"], output,
                  common["overwrite"], command_history(ctx))  # (t_end in seconds)
        return
    if common["t_end"] is not None:
        raise InputError("t_end", "is for --simulate (a design sweep is linear)")
    _sweep(d, output, progress, common, command_history(ctx))


def _sweep(d, output: Path, progress: bool, common: dict, history: str) -> None:
    """The design swept into ``output`` (:func:`sprag_atlas.api.design`), and its summary."""
    from ..api import design as api_design
    from ..store import check_netcdf_target

    target = check_netcdf_target(output, common["overwrite"])
    run = {k: common[k] for k in ("workers", "scheduler", "scheduler_timeout", "chunk_points", "compression", "dtype")}
    with api_design(d, output=target, overwrite=common["overwrite"], progress=progress, history=history,
                    **run) as ds:
        typer.echo(_summary(target, d, ds))


def _simulate(d, v, t_end, output: Path, overwrite: bool, history: str) -> None:
    """``--simulate``: the design's one point run as `simulate` runs an atlas point, its
    longest run ``t_end`` [s] (:func:`sprag_atlas.runs.design_run`: to tau)."""
    from ..runs import design_run, design_scene
    from ..store import check_netcdf_target
    from .simulate import run_and_report

    if d.axes:
        raise InputError(next(iter(d.axes)), "--simulate runs one point: give every parameter one value")
    if v is None:
        raise InputError("V", f"--simulate needs the belt speed --V [{V.PHYSICAL['V'].units}]")
    target = check_netcdf_target(output, overwrite)
    scene = design_scene(d.fixed, d.model, v, friction_table=d.friction_table, table=d.table)  # L, k, kc, V as given
    try:
        run = design_run(d.fixed, {} if t_end is None else {"t_end": t_end})
        run_and_report(scene, {}, {}, run, target, overwrite=overwrite, as_json=False, settle=True, history=history,
                       physical=True)
    except InputError as exc:
        raise InputError(exc.field, _design_advice(exc.message)) from None


#: run options of `simulate` that `design --simulate` does not take
_SIMULATE_ONLY = ("--output-step", "--max-samples", "--max-steps", "--method", "--model 1d")


def _design_advice(message: str) -> str:
    """A refusal of the run in words ``design --simulate`` can act on: the integrator's
    advice names `simulate`'s flags (--output-step, --max-samples, ...), which design
    has not; what is left is --t-end, or the same point run by `simulate`."""
    from .options import cli_text

    message = cli_text(message)  # (the integrator names parameters; their flags are simulate's)
    if not any(flag in message for flag in _SIMULATE_ONLY):
        return message
    head = message.split("; ")[0]
    return (f"{head}; design --simulate takes only --t-end: shorten it, or run this point with "
            "`sprag-atlas simulate` and its run options (--output-step, --max-samples, --max-steps, --method)")


def _summary(path: Path, d, ds) -> str:
    """``wrote pad.nc: 2d design, theta 81 x k 41 = 3321 points``, then each float output's range in its units."""
    from ..store import value_range

    grid = " x ".join(f"{n} {len(v)}" for n, v in d.axes.items())
    lines = [f"wrote {path}: {d.model} design, " + (f"{grid} = {d.n_points} points" if grid else "one point")]
    for name in ds.data_vars:
        units = ds[name].attrs.get("units")
        if units in (None, "1") or "root" in ds[name].dims:
            continue
        low, high = ds[name].attrs["actual_range"] if "actual_range" in ds[name].attrs else value_range(ds, name, path)
        if low is not None:
            lines.append(f"  {name:<18} {low:.6g} to {high:.6g} {_READABLE.get(units, units)}")
    if "nonlinear_summary" in ds.attrs:  # the nonlinear runs' outcome (the t_end they name is the option's, in tau)
        lines.append(str(ds.attrs["nonlinear_summary"]))
    return "\n".join(lines)


#: units as the summary shows them
_READABLE = {"s-1": "1/s", "N m-1": "N/m", "m s-1": "m/s"}


def register(app: typer.Typer) -> None:
    """Add the ``design`` command to ``app``."""
    app.command("design", short_help="Sweep a design in physical units (1/s, Hz, N).")(design)
