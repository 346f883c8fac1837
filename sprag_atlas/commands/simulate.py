"""The ``simulate`` command: parse, call, report. No physics here.

``register(app)`` adds the command to a Typer app, and :mod:`sprag_atlas.cli`
registers it on the package's ``sprag-atlas``.  Bad input raises :class:`~sprag_atlas.errors.InputError`,
which the package's app turns into one line ``error: <field>: <message>`` and exit 2;
a failed integration is reported here as ``error: integration: ...``, exit 1.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer

from sprag_atlas.errors import InputError
from sprag_atlas import vocabulary as V
from sprag_atlas.vocabulary import check_number
from sprag_atlas.commands.options import cli_text, command_history, given, option, parameter_option, with_options

if TYPE_CHECKING:  # imported where used: registering the command (and --help) loads no numpy, store or simulate
    from sprag_atlas.progress import Progress
    from sprag_atlas.scenes import SimulationScene

EXIT_INTEGRATION_FAILED = 1

_HELP = """Integrate the nonlinear 1-DOF (Eq. 5) or 2-DOF (Eqs. 24-25) model from a small
perturbation of steady sliding, and write the time series to NetCDF.

The atlas point (mu0, beta, eps or theta, sigma[, gamma]) is realised as a dimensional
system with the friction law of Eq. 53 (mu(V) = mu0, slope giving beta); the
realisation, the method and the tolerance are stored as attributes, with the limit
cycle's period, amplitude and stick_fraction once one is found. Loss of contact
(N <= 0) stops the run there, with a message.

By default a run goes on until it settles -- steady sliding, a limit cycle, or contact
lost -- with --t-end as the maximum (lengths 300, 600, 1200, ... tau, each from the
start); one that has not settled by then says so and suggests the --t-end that would
do. --no-settle runs exactly --t-end.

Runs are bounded: every parameter within its supported range ({ranges});
t_end/output_step + 1 samples at most --max-samples; at most --max-steps integrator
steps (refused up front when the step cap shows it cannot fit, else stopped with one
line, exit 2). On a terminal, runs longer than 2 s show a progress bar on stderr.

\b
Examples:
  sprag-atlas simulate sweeps/fig15.toml -o fig15.nc
  sprag-atlas simulate --mu0 0.7 --beta -0.1 --sigma 0.3 --eps 0.9 -o case5.nc
  sprag-atlas simulate --eps 0.4 --beta -2 --method LSODA --rtol 1e-8 --alpha 300 -o case2.nc
  sprag-atlas simulate --model 2d --gamma 20 --eps 0.9 --beta -0.1 -o two_dof.nc
"""
# the supported ranges are the vocabulary's (the one check of both layers applies them)
_HELP = _HELP.replace("{ranges}", "; ".join(V.PARAMETERS[n].range_text for n in dict.fromkeys(
    p for m in V.RUN_MODELS for p in V.MODELS[m].parameters)))  # (the integrated models' own)


#: Seconds before the progress bar appears (on a terminal): short runs print nothing.
PROGRESS_DELAY = 2.0


def _progress_bar(t_end: float, time_scale: float | None = None) -> Progress:
    """The bar of a run of ``t_end`` [tau], told in tau, or in seconds given T = ``time_scale`` [s]."""
    from sprag_atlas.progress import Progress

    if time_scale is None:
        return Progress(t_end, delay=PROGRESS_DELAY,
                        describe=lambda done, total, elapsed: f"t = {done:.4g} / {total:.4g} tau  {elapsed:.0f} s")
    return Progress(t_end, delay=PROGRESS_DELAY, describe=lambda done, total, elapsed: (
        f"t = {done * time_scale:.4g} / {total * time_scale:.4g} s  ({elapsed:.0f} s)"))


def run_simulation(scene: SimulationScene, point: dict, law: dict, run: dict, progress: bool = False,
                   settle: bool = False, seconds: bool = False):
    """Realise and integrate one point (:func:`sprag_atlas.runs.run_scene`): the scene's
    values with ``point``/``law``/``run`` on top; with ``settle``, until the motion settles
    (``t_end`` the maximum, ``result.settling`` how: in seconds with ``seconds``, a
    design's run); with ``progress``, a bar (in seconds too)."""
    from ..runs import check_point, run_scene, run_t_end

    scene = scene.with_overrides(point, law, run)
    check_point(scene)
    bar = _progress_bar(run_t_end(scene, settle), _time_scale(scene) if seconds else None) if progress else None
    try:
        real, result = run_scene(scene, settle=settle, progress=None if bar is None else bar.set, seconds=seconds)
    except BaseException:
        if bar is not None:
            bar.clear()  # the error is then the only line
        raise
    if bar is not None:
        bar.set(result.stop_time / real.time_scale)  # where the run ended (t_end, or loss of contact)
        bar.close()
    return real, result


#: the run's length: the longest run until the motion settles, or (--no-settle) exactly this
_T_END_HELP = (f"{V.SETTLE_T_END.help} [default: {V.format_value(V.SETTLE_T_END.default)}]; "
               f"with --no-settle the run's length [default: {V.format_value(V.SIMULATE['t_end'].default)}].")
#: the atlas point, the [simulate] and the [law] tables' options: generated from the vocabulary
_POINT = [parameter_option(n, number=True) for n in V.PARAMETERS]
_RUN = [option(V.SIMULATE[n], given=True, help=_T_END_HELP if n == "t_end" else None) for n in V.SIMULATE]
_LAW = [option(V.LAW[n], given=True) for n in V.LAW]


@with_options(_POINT, _RUN, _LAW, after="model")
def simulate(
    ctx: typer.Context,
    scene_path: Optional[Path] = typer.Argument(None, metavar="scene", help="A simulation scene (TOML)."),
    output: Path = typer.Option(..., "-o", "--output", help="The NetCDF file to write."),
    model: Optional[str] = typer.Option(None, "--model", help="1d (Eq. 5) or 2d (Eqs. 24-25)."),
    settle: bool = typer.Option(True, "--settle/--no-settle", help=f"Run until the motion settles (steady sliding, "
                                f"a limit cycle, contact lost), --t-end the maximum [default: "
                                f"{V.format_value(V.SETTLE_T_END.default)}]; --no-settle runs exactly --t-end."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output file."),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
    **values,
) -> None:
    from sprag_atlas.store import check_netcdf_target

    target = check_netcdf_target(output, overwrite, inputs=(scene_path,))
    scene = _scene(scene_path, model)
    if values["eps"] is not None and values["theta"] is not None:
        raise InputError("eps", "give exactly one of --eps and --theta")
    point = {n: check_number(n, values[n]) for n in V.PARAMETERS if values[n] is not None}
    run_and_report(scene, point, given(V.LAW, values), given(V.SIMULATE, values), target, overwrite=overwrite,
                   as_json=as_json, settle=settle, history=command_history(ctx))


def run_and_report(scene: SimulationScene, point: dict, law: dict, run: dict, target: Path, *, overwrite: bool,
                   as_json: bool, settle: bool, history: str, physical: bool = False) -> None:
    """Run the scene's point (:func:`run_simulation`), write its series to ``target`` with
    ``history`` and report it (also the ``design --simulate`` command's, ``physical``: every
    time in seconds, rates in 1/s and Hz)."""
    from sprag_atlas.simulate import integrate
    from sprag_atlas.store import write_series

    try:
        real, result = run_simulation(scene, point, law, run, progress=True, settle=settle, seconds=physical)
    except integrate.IntegrationError as exc:
        typer.echo(f"error: integration: {' '.join(cli_text(exc).split())}", err=True)
        raise typer.Exit(EXIT_INTEGRATION_FAILED)
    ran = scene.with_overrides(point, law, run)
    write_series(result, target, overwrite=overwrite, scene_text=ran.stored_text(),
                 history=history)
    report = _report(target, real, result)
    if as_json:
        typer.echo(json.dumps(report, indent=2, default=float))
        return
    _print_report(target, real, result, report, physical)
    if result.status != integrate.STATUS_COMPLETED:
        typer.echo(f"warning: {cli_text(result.message)}", err=True)
    elif result.settling is not None and not result.settling.settled:
        typer.echo(f"warning: {cli_text(result.settling.message)}", err=True)


def _time_scale(scene: SimulationScene) -> float:
    """T = sqrt(m/k2) [s] of the scene's realisation (a design's m and k2, in its [law])."""
    from sprag_atlas.models.dimensional import time_scale

    return float(time_scale(scene.law.get("mass", V.LAW["mass"].default),
                            scene.law.get("lateral_stiffness", V.LAW["lateral_stiffness"].default)))


def _scene(scene_path: Optional[Path], model: Optional[str]) -> SimulationScene:
    """The scene file's scene (or the defaults), with ``--model`` on top."""
    from sprag_atlas.scenes import SimulationScene, load_simulation_scene

    scene = load_simulation_scene(scene_path) if scene_path is not None else SimulationScene()
    if model is not None:
        if model not in V.RUN_MODELS:
            raise InputError("model", f"must be {' or '.join(V.RUN_MODELS)}, got {model!r}")
        scene = scene.with_overrides(model=model)
    return scene


def _report(target: Path, real, result) -> dict:
    """What ``--json`` prints: the run, its realisation and its limit cycle."""
    cycle = result.limit_cycle
    return {
        "output": str(target),
        "status": result.status,
        "message": result.message,
        "method": result.method,
        "rtol": result.rtol,
        "stop_time": result.stop_time,
        "linear_growth_rate": float(result.linear_eigenvalues[0].real),
        "linear_frequency": float(abs(result.linear_eigenvalues[0].imag)),
        "realisation": {k.removeprefix("realisation_"): v for k, v in real.to_attrs().items()},
        "limit_cycle": None if cycle is None else cycle.to_attrs(),
        "stick_fraction_total": result.stick_fraction_total,
        "cpu_time": result.cpu_time,
        "steps": result.steps,
        "settling": None if result.settling is None else result.settling.to_dict(),
    }


def _print_report(target: Path, real, result, report: dict, physical: bool = False) -> None:
    typer.echo(f"wrote {target}: {result.time.size} samples to t = {result.stop_time:.6g} s, "
               f"method {result.method}, rtol {result.rtol:g}")
    typer.echo(f"  realisation: m = {real.mass:g} kg, k = {real.inclined_stiffness:.6g} N/m, k2 = "
               f"{real.lateral_stiffness:g} N/m, L = {real.preload:.6g} N, V = {real.belt_speed:.6g} m/s, "
               f"{real.law.summary()} ({real.branch} branch); "
               f"mu(V) - mu0 = {real.friction_error:.2g}, beta error = {real.beta_error:.2g}")
    if physical:  # a design in physical units: 1/s and Hz, as the design's own sweep reports
        ts = real.time_scale
        typer.echo(f"  linear growth rate {report['linear_growth_rate'] / ts:.6g} 1/s, frequency "
                   f"{report['linear_frequency'] / ts / (2.0 * math.pi):.6g} Hz")
    else:
        typer.echo(f"  linear growth rate {report['linear_growth_rate']:.6g} /tau, frequency "
                   f"{report['linear_frequency']:.6g} rad/tau")
    cycle = result.limit_cycle
    if cycle is not None:
        typer.echo(f"  limit cycle: period {cycle.period:.6g} s, amplitude {cycle.amplitude:.6g} m, "
                   f"stick fraction {cycle.stick_fraction:.4g}")
    else:
        typer.echo("  no limit cycle detected")
    if result.settling is not None:
        typer.echo(f"  {cli_text(result.settling.message)}")  # (in seconds for a design's run)


def register(app: typer.Typer) -> None:
    """Add the ``simulate`` command to ``app`` (its bad input raises InputError: give ``app``
    the package's one-line handler, as :mod:`sprag_atlas.cli` does)."""
    app.command("simulate", help=_HELP,
                short_help="Integrate the nonlinear model at one point: stick-slip, limit cycles.")(simulate)
