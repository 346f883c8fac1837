"""The atlas: every paper figure rendered into one folder with an HTML index page.

Figures come from :mod:`sprag_atlas.plot.figures` (Figs. 4-13, 18),
:mod:`sprag_atlas.plot.nonlinear` (Figs. 14-17), :mod:`~sprag_atlas.plot.nonlinear_map`
(19) and :mod:`~sprag_atlas.plot.squeal_map` (21); each exposes
``FIGURES: dict[str, FigureSpec]``.
"""

from __future__ import annotations

import html
import json
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from .. import __version__
from ..errors import InputError
from ..ending import on_forced_end
from ..outputs import atomic_output, check_folder, check_target, output_error, reset_published
from . import figures, nonlinear, nonlinear_map, squeal_map
from .ahead import compiling_ahead
from .spec import FigureSpec


def all_figures() -> dict[str, FigureSpec]:
    """Every figure the package knows, sorted by name (fig04 ... fig17)."""
    return dict(sorted({**figures.FIGURES, **nonlinear.FIGURES, **nonlinear_map.FIGURES,
                        **squeal_map.FIGURES}.items()))


def get_figure(name: str) -> FigureSpec:
    figures = all_figures()
    if name not in figures:
        raise InputError("NAME", f"unknown figure {name!r}; available: {', '.join(figures) or 'none'}")
    return figures[name]


@dataclass
class Entry:
    """One rendered figure of the atlas."""

    spec: FigureSpec
    image: str  # file name inside the atlas folder
    parameters: dict
    seconds: float
    explorer: str | None = None  # the figure's explorer page in the folder, if it has one


def render_atlas(
    out_dir: Path,
    quality: str = "draft",
    names: Iterable[str] | None = None,
    suffix: str = ".png",
    report: Callable[[str], None] | None = None,
) -> list[Entry]:
    """Render figures into ``out_dir``, publishing each as it is done; returns the entries.

    The folder and every file in it are checked before any rendering.  ``index.html``
    is published first (the figures to come listed as pending, the page reloading
    itself every few seconds) and again after each figure, atomically each time
    (:func:`sprag_atlas.outputs.atomic_output`): the page is valid at every moment and
    shows each figure as soon as it is done.  ``report`` is told the index's path at
    once and each image's when it is published.  Each image is rendered to a
    temporary file beside its target and published whole.  Meanwhile a second process
    compiles the kernels of the figures to come (:func:`.ahead.compiling_ahead`; killed
    when this returns or raises).  If a figure fails, the
    index is published once more without it (and without the reload) and the error
    raised; a folder this run created is removed again if no figure was done.
    """
    out_dir = Path(out_dir)
    figures = all_figures()
    chosen = list(dict.fromkeys(names)) if names else list(figures)  # each once, in the order given
    for n in chosen:
        if n not in figures:
            raise InputError("--only", f"unknown figure {n!r}; available: {', '.join(figures)}")
    pages = [f"{n}.html" for n in chosen if figures[n].render_with_data is not None]
    created = _prepare_folder(out_dir, [f"{n}{suffix}" for n in chosen] + pages + ["index.html"])
    entries: list[Entry] = []
    index = out_dir / "index.html"
    try:
        with on_forced_end(lambda: _after_failure(created, entries, index, quality)):
            _publish_index(index, entries, chosen, quality)
            reset_published()  # (the gallery is complete with its last index only: a signal before is a failure)
            if report:
                report(f"index: {index} (updated as each figure is done)")
            with compiling_ahead(chosen, quality):
                for n in chosen:
                    entries.append(_render_one(figures[n], out_dir / f"{n}{suffix}", quality))
                    _publish_index(index, entries, chosen[len(entries):], quality)
                    if len(entries) < len(chosen):
                        reset_published()
                    if report:
                        report(f"{n}: {out_dir / entries[-1].image} ({entries[-1].seconds:.1f} s)")
    except BaseException:
        _after_failure(created, entries, index, quality)
        raise
    return entries


def _after_failure(created: Path | None, entries: list[Entry], index: Path, quality: str) -> None:
    """A gallery that failed (or a signal stopped): the folder it created removed if no
    figure was done, else the index published with the figures done; nothing counts as
    published (the gallery is complete with its last index only)."""
    if created is not None and not entries:
        shutil.rmtree(created, ignore_errors=True)
    elif entries:
        _publish_index(index, entries, [], quality)
    reset_published()


def _render_one(spec: FigureSpec, target: Path, quality: str) -> Entry:
    """One figure rendered to a temporary file and published as ``target``; a figure of
    an atlas gets its explorer page beside it (``figNN.html``)."""
    start = time.perf_counter()
    ds = None
    with atomic_output(target, keep_suffix=True) as tmp:
        if spec.render_with_data is not None:
            params, ds = spec.render_with_data(tmp, quality)
        else:
            params = spec.render(tmp, quality) or {}
    page = None
    if ds is not None:
        from .explorer import explorer_page

        page = target.with_suffix(".html")
        with atomic_output(page) as tmp:
            tmp.write_text(explorer_page(ds, title=f"{spec.name}: {spec.caption}"), encoding="utf-8")
    return Entry(spec, target.name, params or {}, time.perf_counter() - start, page.name if page else None)


def _publish_index(index: Path, entries: list[Entry], pending: list[str], quality: str) -> None:
    with atomic_output(index) as tmp:
        tmp.write_text(index_html(entries, quality, pending), encoding="utf-8")


def _prepare_folder(out_dir: Path, names: list[str]) -> Path | None:
    """Check the atlas folder and the files to write in it; create it if needed (in an
    existing, writable folder, as every output is: no parents are made).

    Returns the folder if it was created (removed again if the run fails), or None.
    """
    if out_dir.is_symlink() and not out_dir.is_dir():
        raise InputError("output", f"{str(out_dir)!r} is a dangling symbolic link")
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("output", f"{str(out_dir)!r} exists and is not a folder")
    created = None
    if not out_dir.exists():
        check_folder(out_dir.parent)
        try:
            out_dir.mkdir()
        except OSError as exc:
            raise output_error(exc, out_dir) from None
        created = out_dir
    for name in names:  # no FIFO, symlink, device or folder at any of them
        check_target(out_dir / name, True)
    return created


def _format_value(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return ", ".join(_format_value(x) for x in v)
    if isinstance(v, dict):
        return json.dumps(v, sort_keys=True)
    return str(v)


#: seconds between reloads of the page while figures are still to come
RELOAD_SECONDS = 3


def index_html(entries: list[Entry], quality: str, pending: list[str] | None = None) -> str:
    """The gallery page: each figure with its caption, scene and parameters; the
    ``pending`` figures listed as still rendering (the page then reloads itself)."""
    esc = html.escape
    pending = pending or []
    reload = f'<meta http-equiv="refresh" content="{RELOAD_SECONDS}">' if pending else ""
    parts = [
        "<!DOCTYPE html>",
        f'<html lang="en"><head><meta charset="utf-8">{reload}',
        "<title>sprag-atlas: the paper's figures</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
        "figure{margin:2em 0;border-top:1px solid #ccc;padding-top:1em}"
        "img{max-width:100%}table{border-collapse:collapse;font-size:90%}"
        "td,th{border:1px solid #ddd;padding:2px 8px;text-align:left}</style>",
        "</head><body>",
        "<h1>sprag-atlas: figures of “The onset of friction-induced vibration and spragging”</h1>",
        f"<p>sprag-atlas {esc(__version__)}, quality <code>{esc(quality)}</code>. "
        "Regime colours are the Okabe–Ito colour-blind-safe palette; the overlaid lines "
        "are closed-form boundaries, not traced from the grid.</p>",
        "<ul>" + "".join(f'<li><a href="#{esc(e.spec.name)}">{esc(e.spec.name)}</a></li>' for e in entries) + "</ul>",
    ]
    if pending:
        parts.append(f'<p id="pending">Rendering, {len(entries)} of {len(entries) + len(pending)} done; still to '
                     f"come: {esc(', '.join(pending))} (this page reloads itself every {RELOAD_SECONDS} s).</p>")
    for e in entries:
        rows = "".join(
            f"<tr><th>{esc(str(k))}</th><td>{esc(_format_value(v))}</td></tr>" for k, v in e.parameters.items()
        )
        scene = f"<p>Scene: <code>{esc(e.spec.scene)}</code></p>" if e.spec.scene else ""
        parts.append(
            f'<figure id="{esc(e.spec.name)}"><h2>{esc(e.spec.name)}</h2>'
            f'<img src="{esc(e.image)}" alt="{esc(e.spec.name)}">'
            f"<figcaption>{esc(e.spec.caption)}</figcaption>{scene}"
            + (f'<p><a class="explore" href="{esc(e.explorer)}">Explore the map</a>: every variable under the '
               "pointer, a selector for each other axis.</p>" if e.explorer else "")
            + f"<p>Command: <code>sprag-atlas figure {esc(e.spec.name)} --quality {esc(quality)}</code> "
            f"({e.seconds:.1f} s)</p>"
            f"<table>{rows}</table></figure>"
        )
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"
