"""The ``boundaries`` and ``critical`` commands: parse, call, report; no physics.

``register(app)`` adds them to a Typer app (the package CLI, or a test's own app).
Bad input raises :class:`~sprag_atlas.errors.InputError` before anything is
evaluated or written; the package CLI turns it into one line and exit code 2.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, List, Optional

import typer

from .. import vocabulary as V
from ..store import history_line
from ..trace.tracer import DEFAULT_REFINE, DEFAULT_RESOLUTION, DEFAULT_TOL
from .options import OVERWRITE, RUN, SCENE, parameter, with_options

_LEVEL = ("A level set of a continuous output to trace, VAR=VALUE (growth_rate, frequency or "
          "normal_force_ratio), e.g. growth_rate=0.05; repeatable.")
_SCALE = "relative to the axis' span in its own scale (log for a log axis)"
_TOL = f"Every vertex within this of the true curve, {_SCALE}."
#: critical's: it locates values along one axis, not curves
_CRITICAL_TOL = f"Every crossing, level crossing and fold located to within this of its true value, {_SCALE}."


def _scene(scene, model, params):
    from ..scenes import build_scene

    return build_scene(scene, model=model, max_points=None, **params)


def _options(workers, chunk_points, scheduler, scheduler_timeout):
    from ..engine import check_run_options
    from ..trace.run import RunOptions

    check_run_options(workers, chunk_points, scheduler, scheduler_timeout)
    return RunOptions(workers, chunk_points, scheduler, scheduler_timeout)


#: The options both commands share (the scene's parameters, the output, how the work runs).
_with_common = with_options(SCENE, OVERWRITE, [
    parameter("chunk_points", Optional[int], typer.Option(None, help="Points a task [default: 65536].")),
], RUN)


def _prepare(scene, output, fmt, common: dict):
    """The checked output path, run options and scene of either command."""
    path = check_output_path(output, fmt, common["overwrite"], scene)
    options = _options(common["workers"], common["chunk_points"], common["scheduler"], common["scheduler_timeout"])
    sc = _scene(scene, common["model"], {n: common[n] for n in V.PARAMETERS})
    return path, options, sc


def check_output_path(output, fmt, overwrite, scene):
    from ..store.boundaries import check_output

    return check_output(output, fmt, overwrite, inputs=(scene,))


@_with_common
def boundaries(
    scene: Optional[Path] = typer.Argument(None, help="TOML scene file (see sweeps/)."),
    output: Path = typer.Option(..., "-o", "--output", help="File to write (.nc, or .csv with --format csv)."),
    x: Optional[str] = typer.Option(None, "--x", help="The slice's horizontal axis (a swept axis)."),
    y: Optional[str] = typer.Option(None, "--y", help="The slice's vertical axis (a swept axis)."),
    level: List[str] = typer.Option([], "--level", help=_LEVEL),
    tol: float = typer.Option(DEFAULT_TOL, "--tol", help=_TOL),
    resolution: float = typer.Option(DEFAULT_RESOLUTION, "--resolution", help=(
        "Smallest feature the coarse pass is guaranteed to see: every region containing a square of "
        "this side (relative to the spans) is found.")),
    refine: int = typer.Option(DEFAULT_REFINE, "--refine", help="Fine cells per coarse cell where "
                               "labels change: 2^REFINE along each axis (the polylines' node spacing)."),
    fmt: str = typer.Option("nc", "--format", help="nc (CF-1.8 line geometries) or csv (a flat table)."),
    **common: Any,
) -> None:
    """Trace every regime boundary (and each --level) of a 2-D slice of a scene, to --tol.

    The scene's other swept axes become facets (one set of curves each). Writes CF-1.8
    line geometries (one a curve, regime_below/regime_above), the codimension-2 points
    and the cells where a curve may have been missed.

    \b
    Examples:
      sprag-atlas boundaries sweeps/fig07.toml --x eps --y sigma -o fig07_boundaries.nc
      sprag-atlas boundaries --model 2d --eps=-4:6:2 --sigma log:0.01:10:2 --beta 0.5 --x eps --y sigma --level growth_rate=0.05 -o b.nc
      sprag-atlas boundaries sweeps/fig07.toml --x eps --y sigma --beta=-1 --format csv -o b.csv
    """
    from ..trace.run import check_boundaries, trace_scene
    from ..store.boundaries import boundaries_dataset, boundary_rows, write

    path, options, sc = _prepare(scene, output, fmt, common)
    run = check_boundaries(sc, x, y, level, tol, resolution, refine)
    t0 = time.perf_counter()
    trace_scene(run, tol, options)
    ds = boundaries_dataset(run, tol, history_line())
    write(ds, path, fmt, common["overwrite"], lambda: boundary_rows(ds))
    typer.echo(f"wrote {path}: {ds.sizes.get('curve', 0)} curves, {ds.sizes.get('codim2', 0)} codimension-2 "
               f"points, {ds.sizes.get('flagged', 0)} flagged cells; {run.evaluations} evaluations in "
               f"{time.perf_counter() - t0:.2f} s")


@_with_common
def critical(
    scene: Optional[Path] = typer.Argument(None, help="TOML scene file (see sweeps/)."),
    output: Path = typer.Option(..., "-o", "--output", help="File to write (.nc, or .csv with --format csv)."),
    along: Optional[str] = typer.Option(None, "--along", help="The axis along which the crossings are found."),
    level: List[str] = typer.Option([], "--level", help=_LEVEL),
    fold: str = typer.Option(V.TRACE["fold"].default, "--fold", help="Other axis over which the crossings' maxima and minima "
                             "are located (auto: the first with 3 or more values; none: no extrema)."),
    tol: float = typer.Option(DEFAULT_TOL, "--tol", help=_CRITICAL_TOL),
    resolution: float = typer.Option(DEFAULT_RESOLUTION, "--resolution", help=(
        "Node spacing of the first pass along the axis (relative to its span): intervals of one "
        "regime at least this long are found.")),
    fmt: str = typer.Option("nc", "--format", help="nc or csv (a flat table)."),
    **common: Any,
) -> None:
    """The values of --along at which the regime changes, for every point of the other axes, to --tol.

    Also the crossings of each --level, and the maxima and minima of the crossings over
    the --fold axis (sigma_c, the top of the sprag curve).

    \b
    Examples:
      sprag-atlas critical --model 1d --eps=-4:2:2 --sigma 0.3 --beta=-1 --along eps -o fig08_ab.nc
      sprag-atlas critical --model 1d --eps=-4:2:61 --sigma log:0.005:3:2 --along sigma -o sigma_c.nc
      sprag-atlas critical --model 2d --theta 103.1324 --mu0 0.01:3:2 --sigma 1 --along mu0 -o mu_star.csv --format csv
    """
    from ..trace.run import check_critical, critical_scene
    from ..store.boundaries import critical_dataset, critical_rows, write

    path, options, sc = _prepare(scene, output, fmt, common)
    run = check_critical(sc, along, level, tol, resolution, fold)
    t0 = time.perf_counter()
    critical_scene(run, tol, options)
    ds = critical_dataset(run, tol, history_line())
    write(ds, path, fmt, common["overwrite"], lambda: critical_rows(ds))
    typer.echo(f"wrote {path}: crossings along {run.along.name} at {max(1, int(ds['crossing_value'].size // max(1, ds.sizes.get('crossing', 1))))} "
               f"points; {run.evaluations} evaluations in {time.perf_counter() - t0:.2f} s")


def register(app: typer.Typer) -> None:
    """Add ``boundaries`` and ``critical`` to ``app``."""
    app.command("boundaries", short_help="Trace every regime boundary of a 2-D slice to machine precision.")(boundaries)
    app.command("critical", short_help="Critical values along one axis (and their extrema) to machine precision.")(critical)
