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
from typing import Optional

import typer

from sprag_atlas.errors import InputError
from sprag_atlas import vocabulary as V
from sprag_atlas import vocabulary as V
from sprag_atlas.vocabulary import check_number
from sprag_atlas.commands.options import cli_text
from sprag_atlas.progress import Progress
from sprag_atlas.simulate import integrate
from sprag_atlas.scenes import SimulationScene, load_simulation_scene
from sprag_atlas.store import check_netcdf_target, history_line, write_series

DEFAULT_MAX_T_END = V.SETTLE_T_END.default
DEFAULT_ALPHA = V.LAW["alpha"].default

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
_HELP = _HELP.replace("{ranges}", "; ".join(V.PARAMETERS[n].range_text for n in ("mu0", "sigma", "beta", "gamma")))


def _float_or_none(name: str, value: Optional[float]) -> Optional[float]:
    return None if value is None else check_number(name, value)


def _count_or_none(name: str, value: Optional[str]) -> Optional[int]:
    """An integer >= 1 from the command line ("200000", "2e5"; exact for long integers)."""
    if value is None:
        return None
    text = value.strip().replace("_", "")
    try:
        number = int(text)
    except ValueError:
        try:
            number = float(text)
        except ValueError:
            raise InputError(name, f"must be an integer >= 1, got {value!r}") from None
        if not (math.isfinite(number) and number.is_integer()):
            raise InputError(name, f"must be an integer >= 1, got {value!r}")
        number = int(number)
    if number < 1:
        raise InputError(name, f"must be an integer >= 1, got {value!r}")
    return number


#: Seconds before the progress bar appears (on a terminal): short runs print nothing.
PROGRESS_DELAY = 2.0


def _progress_bar(t_end: float) -> Progress:
    return Progress(t_end, delay=PROGRESS_DELAY,
                    describe=lambda done, total, elapsed: f"t = {done:.4g} / {total:.4g} tau  {elapsed:.0f} s")


def run_simulation(scene: SimulationScene, point: dict, law: dict, run: dict, progress: bool = False,
                   settle: bool = False):
    """Realise and integrate one point (:func:`sprag_atlas.runs.run_scene`): the scene's
    values with ``point``/``law``/``run`` on top; with ``settle``, until the motion settles
    (``t_end`` the maximum, ``result.settling`` how); with ``progress``, a bar."""
    from ..runs import check_point, run_scene, run_t_end

    scene = scene.with_overrides(point, law, run)
    check_point(scene)
    bar = _progress_bar(run_t_end(scene, settle)) if progress else None
    try:
        real, result = run_scene(scene, settle=settle, progress=None if bar is None else bar.set)
    except BaseException:
        if bar is not None:
            bar.clear()  # the error is then the only line
        raise
    if bar is not None:
        bar.set(result.stop_time / real.time_scale)  # where the run ended (t_end, or loss of contact)
        bar.close()
    return real, result


def simulate(
    scene_path: Optional[Path] = typer.Argument(None, metavar="scene", help="A simulation scene (TOML)."),
    output: Path = typer.Option(..., "-o", "--output", help="The NetCDF file to write."),
    model: Optional[str] = typer.Option(None, "--model", help="1d (Eq. 5) or 2d (Eqs. 24-25)."),
    eps: Optional[float] = typer.Option(None, "--eps", help="Sprag parameter eps = 1 - mu0 tan(theta)."),
    theta: Optional[float] = typer.Option(None, "--theta", help="Inclination angle [deg], 0 < theta < 180."),
    mu0: Optional[float] = typer.Option(None, "--mu0", help="Friction coefficient at steady sliding."),
    sigma: Optional[float] = typer.Option(None, "--sigma", help="Stiffness ratio k2/k > 0."),
    beta: Optional[float] = typer.Option(None, "--beta", help="Friction-slope parameter C_mu L/sqrt(m k2)."),
    gamma: Optional[float] = typer.Option(None, "--gamma", help="kc/k > 0 (2-DOF only)."),
    t_end: Optional[float] = typer.Option(None, "--t-end", help=f"Longest run in tau = t sqrt(k2/m) [default: {DEFAULT_MAX_T_END:g}]; "
                                                                   f"with --no-settle the run's length [default: {integrate.DEFAULT_T_END:g}]."),
    settle: bool = typer.Option(True, "--settle/--no-settle", help=f"Run until the motion settles (steady sliding, "
                                f"a limit cycle, contact lost), --t-end the maximum [default: {DEFAULT_MAX_T_END:g}]; "
                                "--no-settle runs exactly --t-end."),
    method: Optional[str] = typer.Option(
        None, "--method", help=f"One of {', '.join(integrate.METHODS)} [default: {integrate.DEFAULT_METHOD}]."
    ),
    rtol: Optional[float] = typer.Option(None, "--rtol", help=f"Relative tolerance [default: {integrate.DEFAULT_RTOL:g}]."),
    perturbation: Optional[float] = typer.Option(None, "--perturbation", help="Initial dx/dt over V [default: 0.01]."),
    output_step: Optional[float] = typer.Option(None, "--output-step", help=f"Sampling step in tau [default: {integrate.DEFAULT_OUTPUT_STEP:g}]."),
    max_steps: Optional[str] = typer.Option(
        None, "--max-steps", metavar="N", help=f"Step budget (scene key max_steps): a run that needs more ends with "
        f"one error line, exit 2 [default: {integrate.DEFAULT_MAX_STEPS}]."
    ),
    max_samples: Optional[str] = typer.Option(
        None, "--max-samples", metavar="N", help=f"Limit on the samples, t_end/output_step + 1, checked before the run "
        f"(scene key max_samples) [default: {integrate.DEFAULT_MAX_SAMPLES}]."
    ),
    alpha: Optional[float] = typer.Option(None, "--alpha", help=f"Eq. 53's regularisation rate [s/m] [default: {DEFAULT_ALPHA:g}]."),
    decay_rate: Optional[float] = typer.Option(None, "--decay-rate", help="Eq. 53's decay rate mu_s -> mu_k [s/m]."),
    mu_static: Optional[float] = typer.Option(None, "--mu-static", help="mu_s of Eq. 53 (default: scaled to mu0)."),
    mu_kinetic: Optional[float] = typer.Option(None, "--mu-kinetic", help="mu_k of Eq. 53 (default: scaled to mu0)."),
    belt_speed: Optional[float] = typer.Option(None, "--belt-speed", help="V [m/s] (default 1/decay_rate)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output file."),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
) -> None:
    target = check_netcdf_target(output, overwrite, inputs=(scene_path,))
    scene = _scene(scene_path, model)
    if eps is not None and theta is not None:
        raise InputError("eps", "give exactly one of --eps and --theta")
    point = _floats(eps=eps, theta=theta, mu0=mu0, sigma=sigma, beta=beta, gamma=gamma)
    law = _floats(alpha=alpha, decay_rate=decay_rate, mu_static=mu_static, mu_kinetic=mu_kinetic,
                  belt_speed=belt_speed)
    run = {**_floats(t_end=t_end), **({} if method is None else {"method": method}),
           **_floats(rtol=rtol, perturbation=perturbation, output_step=output_step),
           **{k: _count_or_none(k, v) for k, v in (("max_steps", max_steps), ("max_samples", max_samples))
              if v is not None}}
    run_and_report(scene, point, law, run, target, overwrite=overwrite, as_json=as_json, settle=settle)


def run_and_report(scene: SimulationScene, point: dict, law: dict, run: dict, target: Path, *, overwrite: bool,
                   as_json: bool, settle: bool) -> None:
    """Run the scene's point (:func:`run_simulation`), write its series to ``target`` and
    report it (also the ``design --simulate`` command's)."""
    try:
        real, result = run_simulation(scene, point, law, run, progress=True, settle=settle)
    except integrate.IntegrationError as exc:
        typer.echo(f"error: integration: {' '.join(cli_text(exc).split())}", err=True)
        raise typer.Exit(EXIT_INTEGRATION_FAILED)
    ran = scene.with_overrides(point, law, run)
    write_series(result, target, overwrite=overwrite, scene_text=ran.text or ran.to_toml(),
                 history=history_line())
    report = _report(target, real, result)
    if as_json:
        typer.echo(json.dumps(report, indent=2, default=float))
        return
    _print_report(target, real, result, report)
    if result.status != integrate.STATUS_COMPLETED:
        typer.echo(f"warning: {cli_text(result.message)}", err=True)
    elif result.settling is not None and not result.settling.settled:
        typer.echo(f"warning: {cli_text(result.settling.message)}", err=True)


def _scene(scene_path: Optional[Path], model: Optional[str]) -> SimulationScene:
    """The scene file's scene (or the defaults), with ``--model`` on top."""
    scene = load_simulation_scene(scene_path) if scene_path is not None else SimulationScene()
    if model is not None:
        if model not in V.RUN_MODELS:
            raise InputError("model", f"must be {' or '.join(V.RUN_MODELS)}, got {model!r}")
        scene = scene.with_overrides(model=model)
    return scene


def _floats(**values: Optional[float]) -> dict[str, float]:
    """The given flags (those not None) as finite floats, checked in order."""
    return {k: _float_or_none(k, v) for k, v in values.items() if v is not None}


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


def _print_report(target: Path, real, result, report: dict) -> None:
    typer.echo(f"wrote {target}: {result.time.size} samples to t = {result.stop_time:.6g} s, "
               f"method {result.method}, rtol {result.rtol:g}")
    typer.echo(f"  realisation: m = {real.mass:g} kg, k = {real.inclined_stiffness:.6g} N/m, k2 = "
               f"{real.lateral_stiffness:g} N/m, L = {real.preload:.6g} N, V = {real.belt_speed:.6g} m/s, "
               f"mu_s = {real.law.mu_static:.6g}, mu_k = {real.law.mu_kinetic:.6g}, alpha = {real.law.alpha:g} s/m, "
               f"decay_rate = {real.law.decay_rate:g} s/m ({real.branch} branch); "
               f"mu(V) - mu0 = {real.friction_error:.2g}, beta error = {real.beta_error:.2g}")
    typer.echo(f"  linear growth rate {report['linear_growth_rate']:.6g} /tau, frequency "
               f"{report['linear_frequency']:.6g} rad/tau")
    cycle = result.limit_cycle
    if cycle is not None:
        typer.echo(f"  limit cycle: period {cycle.period:.6g} s, amplitude {cycle.amplitude:.6g} m, "
                   f"stick fraction {cycle.stick_fraction:.4g}")
    else:
        typer.echo("  no limit cycle detected")
    if result.settling is not None:
        typer.echo(f"  {cli_text(result.settling.message)}")


def register(app: typer.Typer) -> None:
    """Add the ``simulate`` command to ``app`` (its bad input raises InputError: give ``app``
    the package's one-line handler, as :mod:`sprag_atlas.cli` does)."""
    app.command("simulate", help=_HELP,
                short_help="Integrate the nonlinear model at one point: stick-slip, limit cycles.")(simulate)
