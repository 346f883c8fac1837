"""The ``plot``, ``figure`` and ``atlas`` commands: parse, call, report; no physics.

``register(app)`` adds them to a Typer app (the package CLI, or a test's own app).
Bad input raises :class:`~sprag_atlas.errors.InputError`, which the package CLI turns
into one line and exit code 2.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import List, Optional

import typer

from .. import vocabulary as V
from ..errors import InputError
from ..plot.spec import PLOTTABLE_TEXT, check_quality

#: the --quality help of figure and atlas (the qualities and their words: the vocabulary's)
QUALITY_HELP = f"{V.qualities_text()}."

#: an existing image (a regular file) is replaced, as matplotlib's savefig does;
#: anything else at the path is refused (:func:`sprag_atlas.outputs.check_target`)
IMAGES_REPLACED = True


def _check_suffix(path: Path, field: str = "--output") -> None:
    from ..plot.maps import check_suffix  # matplotlib only once a command runs, not for --help

    check_suffix(path, field)


def plot(
    file: Path = typer.Argument(..., help="An atlas NetCDF file (from `sprag-atlas sweep`) or a simulation file."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Image to write (.png, .svg, .pdf) [default: FILE with .png]."),
    var: Optional[str] = typer.Option(None, "--var", help=f"The variable to draw: {PLOTTABLE_TEXT}, or any other of the file's "
                                     "(a nonlinear atlas's response or cycle_period, a design's, a simulation's) "
                                     "[default: regime, or the file's first variable where it has none; velocity for a simulation]."),
    sel: List[str] = typer.Option([], "--sel", help="Fix an axis: AXIS=VALUE (nearest grid value); repeatable."),
    x: Optional[str] = typer.Option(None, "--x", help="Axis along x (eps or theta on either geometry) [default: the first swept axis]."),
    y: Optional[str] = typer.Option(None, "--y", help="Axis along y [default: the next one]."),
    facet: Optional[str] = typer.Option(None, "--facet", help="Axis drawn as one panel per value."),
    boundaries: Optional[Path] = typer.Option(None, "--boundaries", help="Draw the traced boundaries of "
                                              "this file (from `sprag-atlas boundaries`) over each map."),
) -> None:
    """Draw an atlas file: a regime or continuous map, a line for one axis, facets for a third.

    \b
    Examples:
      sprag-atlas plot atlas_1d.nc -o regimes.png --facet beta
      sprag-atlas plot atlas_1d.nc --var normal_force_ratio --sel beta=-1 -o nl.svg
      sprag-atlas plot atlas_1d.nc --var frequency --sel beta=-1 --sel sigma=0.3 -o f.pdf
      sprag-atlas plot design.nc --x theta --var stability
      sprag-atlas plot sim.nc --var relative_velocity   # a time series and its phase plane

    --var defaults to regime (an atlas without one: its first variable, e.g. a nonlinear
    atlas's response) or velocity (simulation); any int8 flag variable
    (CF flag_values / flag_meanings) is drawn as categories. --sel outside the grid's
    range is refused; a value between grid points takes the nearest and says which.
    """
    from ..outputs import atomic_output, check_target
    from ..plot.maps import parse_selections, save_figure
    from ..store import open_checked

    out = output if output is not None else file.with_suffix(".png")
    check_target(out, IMAGES_REPLACED, inputs=(file, boundaries))  # first: a folder or device is named as such
    _check_suffix(out)
    selections = parse_selections(sel)
    overlay = None
    if boundaries is not None:
        from ..plot.traced import boundary_overlay

        overlay = boundary_overlay(boundaries)
    # validated before any use; an atlas that needs no CF decoding through netCDF4 alone
    # (store/plain.py, drawn as plot/labelled.py's arrays: no xarray, pandas or dask to import)
    ds, _ = open_checked(file, ("atlas", "design", "series"), plain=True)
    try:
        if overlay is not None and overlay.model != ds.attrs.get("model"):
            raise InputError("boundaries", f"{str(boundaries)!r} traces the {overlay.model} model; "
                             f"{str(file)!r} is a {ds.attrs.get('model')} atlas")
        try:
            fig = _draw(ds, file, var, selections, x, y, facet, overlay)
        except RuntimeError as exc:  # netCDF4 reading a corrupt chunk of another variable
            if "NetCDF" not in str(exc) and "HDF" not in str(exc):
                raise
            raise InputError("file", f"cannot read {str(file)!r}: {exc} (a corrupt or truncated file?)") from None
        if overlay is not None and not overlay.curves and overlay.total:
            raise InputError("boundaries", f"no curve of {str(boundaries)!r} lies on this map: it traces "
                             f"{overlay.describe()}")
        if overlay is not None and not overlay.total:  # a slice of one regime: nothing to draw, nothing wrong
            typer.echo(f"note: {str(boundaries)!r} holds no curve (its slice, {overlay.describe()}, has one "
                       "regime): the map is drawn without", err=True)
        with atomic_output(out, IMAGES_REPLACED, keep_suffix=True) as tmp:
            save_figure(fig, tmp)
    finally:
        ds.close()
    typer.echo(str(out))


def _is_simulation(ds) -> bool:
    from ..store import is_simulation

    return is_simulation(ds)


def _draw(ds, file: Path, var, selections, x, y, facet, overlay=None):
    """The figure of an atlas (its notes on --sel echoed) or of a simulation file."""
    from ..plot.maps import plot_dataset, snap_selections

    if _is_simulation(ds):
        from ..plot.timeseries import plot_simulation
        from ..store import open_series

        if selections or x or y or facet:
            raise InputError("--sel", "a simulation file has one time axis; --sel, --x, --y and --facet are for atlases")
        with open_series(file) as sim:
            return plot_simulation(sim, var)
    if var is None:
        from ..plot.maps import default_variable

        var = default_variable(ds)
    exact, notes = snap_selections(ds, selections)
    for note in notes:
        typer.echo(note, err=True)
    return plot_dataset(ds, var=var, sel=exact, x=x, y=y, facet=facet, overlay=overlay)


def figure(
    name: str = typer.Argument(..., help=f"Figure name: {V.figures_text()}."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Image to write [default: NAME.png]."),
    quality: str = typer.Option(V.DEFAULT_QUALITY, "--quality", help=QUALITY_HELP),
) -> None:
    """Compute a figure (its scene: sweeps/NAME.toml) and draw it.

    \b
    Examples:
      sprag-atlas figure fig07 -o fig07.png
      sprag-atlas figure fig10 --quality fine -o fig10.pdf
    """
    from ..outputs import atomic_output, check_target
    from ..plot.gallery import get_figure

    check_quality(quality)
    spec = get_figure(name)
    out = output if output is not None else Path(f"{name}.png")
    check_target(out, IMAGES_REPLACED)
    _check_suffix(out)
    start = time.perf_counter()
    with atomic_output(out, IMAGES_REPLACED, keep_suffix=True) as tmp:
        spec.render(tmp, quality)
    typer.echo(f"{out} ({time.perf_counter() - start:.1f} s)")


def atlas(
    output: Path = typer.Option(..., "-o", "--output", help="Folder for the images and index.html."),
    quality: str = typer.Option(V.DEFAULT_QUALITY, "--quality", help=QUALITY_HELP),
    only: List[str] = typer.Option([], "--only", help="Render only this figure (repeatable); index.html then lists only these."),
    image_format: str = typer.Option("png", "--format", help="png, svg or pdf."),
) -> None:
    """Render every figure -- {figures} -- into a folder with an HTML index page.

    The index is written first and its path printed: open it at once, it shows each
    figure as soon as it is done.

    \b
    Examples:
      sprag-atlas atlas -o atlas
      sprag-atlas atlas -o atlas-fine --quality fine
      sprag-atlas atlas -o some --only fig07 --only fig10
    """
    from ..plot.gallery import render_atlas

    check_quality(quality)
    suffix = "." + image_format.lower().lstrip(".")
    _check_suffix(Path("x" + suffix), "--format")
    start = time.perf_counter()
    entries = render_atlas(output, quality, only or None, suffix, report=typer.echo)
    typer.echo(f"{len(entries)} figures, index {output / 'index.html'} ({time.perf_counter() - start:.1f} s)")


atlas.__doc__ = atlas.__doc__.replace("{figures}", V.figures_text())


def explore(
    file: Path = typer.Argument(..., help="An atlas NetCDF file (from `sprag-atlas sweep` or `design`)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="The HTML page to write [default: FILE with .html]."),
    boundaries: Optional[Path] = typer.Option(None, "--boundaries", help="Draw the traced boundaries of this "
                                              "file (from `sprag-atlas boundaries`) over the slice they were traced at."),
    x: Optional[str] = typer.Option(None, "--x", help="Axis along x [default: the first swept axis]."),
    y: Optional[str] = typer.Option(None, "--y", help="Axis along y [default: the next one]."),
) -> None:
    """Write one standalone HTML page to explore an atlas in a browser (offline, no server).

    The map of the regime or of any variable over two swept axes, a selector for each
    other swept axis and for the variable, and, under the map and as a tooltip, every
    variable at the point under the pointer (the regime and the verdict in words,
    growth rate, frequency, damping ratio, ... in the file's units).

    \b
    Examples:
      sprag-atlas explore atlas_1d.nc -o atlas_1d.html
      sprag-atlas explore atlas_1d.nc --boundaries fig07_boundaries.nc -o traced.html
    """
    from ..outputs import check_target
    from ..plot.explorer import write_explorer

    out = output if output is not None else file.with_suffix(".html")
    check_target(out, IMAGES_REPLACED, inputs=(file,) + ((boundaries,) if boundaries else ()))
    if out.suffix.lower() not in (".html", ".htm"):
        raise InputError("--output", f"{str(out)!r}: the page is HTML, so the name must end in .html")
    write_explorer(file, out, x=x, y=y, boundaries=boundaries)
    typer.echo(str(out))


def register(app: typer.Typer) -> None:
    """Add ``plot``, ``figure`` and ``atlas`` to ``app``."""
    app.command("plot", short_help="Draw an atlas file: regime or continuous maps, lines, facets.")(plot)
    app.command("figure", short_help="Compute one figure and draw it.")(figure)
    app.command("atlas", short_help=f"Render all {len(V.FIGURES)} figures into a folder with an HTML index.")(atlas)
    app.command("explore", short_help="One standalone HTML page to explore an atlas: maps, selectors, a readout.")(explore)
