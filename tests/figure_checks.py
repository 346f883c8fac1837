"""Checks of a drawn figure that a reader would make (issue 29, item 3).

Each check takes a :class:`matplotlib.figure.Figure`, draws it once on its Agg canvas
and returns a list of problems in words (empty: clean).  :func:`blemishes` runs them
all.  They read the artists matplotlib laid out, not the pixels:

* :func:`legend_problems` -- every legend entry stands for something drawn (a line of
  its colour, style and marker with a point in view; a patch colour some map cell,
  band or patch has; a hatch some patch has), every colour a categorical map draws has
  an entry, empty cells are drawn in a named colour (or covered by a named patch), and
  no two entries share one look;
* :func:`mathtext_problems` -- symbols as mathtext, not ASCII (``mu0``, ``alpha -> inf``,
  ``Im(lambda)``, ``[tau]``), and no raw names with underscores (``steady_sliding``);
* :func:`colour_limit_problems` -- a continuous map's colour limits come from its data:
  the data use at least half of the scale, and a diverging scale (white at zero) is
  used only for data on both sides of zero;
* :func:`layout_problems` -- every text inside the canvas, no two texts (legends
  counted as one box) overlapping, no text over a drawn line or marker, and the tick
  labels of one axis in one notation (not 10000 beside 1e+06).
"""

from __future__ import annotations

import re
from itertools import combinations

import numpy as np
from matplotlib.collections import LineCollection, PathCollection, PolyCollection, QuadMesh
from matplotlib.colors import BoundaryNorm, ListedColormap, to_rgba
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.path import Path
from matplotlib.transforms import Bbox

from sprag_atlas.plot.maps import EMPTY_EXPLAINED  # a mesh whose empty cells its title explains

#: colormaps whose middle is a neutral colour for zero
DIVERGING = {"RdBu", "RdBu_r", "coolwarm", "bwr", "seismic", "PuOr", "PuOr_r", "BrBG", "PiYG", "PRGn", "RdYlBu"}
#: ASCII stand-ins for symbols the figures write in mathtext
ASCII_SYMBOLS = re.compile(
    r"(?<![A-Za-z])(mu0|mu_s|mu_k|mu|alpha|beta|sigma|gamma|eps|epsilon|theta|lambda|tau|delta|zeta|pi|inf)"
    r"(?![A-Za-z])|->|_"
)
_SCIENTIFIC = re.compile(r"\de[+-]?\d|\\times|10\^|^\$10")


def blemishes(fig) -> list[str]:
    """Every problem the checks of this module find in ``fig``."""
    return legend_problems(fig) + mathtext_problems(fig) + colour_limit_problems(fig) + layout_problems(fig)


# ------------------------------------------------------------------ what there is
def _renderer(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _axes(fig):
    """The visible data axes (not colour bars), with their secondary axes."""
    out = []
    for ax in fig.axes:
        if ax.get_visible() and not hasattr(ax, "_colorbar"):
            out.append(ax)
    return out


def _rgba(c) -> tuple:
    return tuple(np.round(to_rgba(c), 3))


def _line_key(color, ls, marker) -> tuple:
    ls = {"solid": "-", "dashed": "--", "dotted": ":", "dashdot": "-."}.get(ls, ls)
    ls = "" if ls in ("None", "none", " ", "") else ls
    marker = "" if marker in (None, "None", "none", " ", "") else marker
    return _rgba(color)[:3], ls, marker


def _display_xy(artist, xy):
    xy = np.asarray(xy, dtype=float)
    if xy.size == 0:
        return xy.reshape(0, 2)
    return artist.get_transform().transform(xy)


def _in_view(ax, pts) -> bool:
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if pts.size == 0:
        return False
    box = ax.bbox
    inside = (pts[:, 0] >= box.x0 - 1) & (pts[:, 0] <= box.x1 + 1) & (pts[:, 1] >= box.y0 - 1) & (pts[:, 1] <= box.y1 + 1)
    if inside.any():
        return True
    # a segment may cross the view with both ends outside (an axvline, a long chord)
    return any(_segments_cross(seg, box) for seg in _runs(pts))


def _runs(pts):
    """Runs of finite points (NaN breaks a line)."""
    finite = np.all(np.isfinite(pts), axis=1)
    runs, start = [], None
    for i, ok in enumerate(np.append(finite, False)):
        if ok and start is None:
            start = i
        elif not ok and start is not None:
            runs.append(pts[start:i])
            start = None
    return runs


def _segments_cross(pts, box: Bbox) -> bool:
    if len(pts) < 2:
        return False
    return Path(pts).intersects_bbox(box, filled=False)


def _lines(ax):
    """(artist, display points, style key, marker size) of each visible line-like artist."""
    out = []
    for line in ax.get_lines():
        if line.get_visible():
            pts = _display_xy(line, line.get_xydata())
            out.append((line, pts, _line_key(line.get_color(), line.get_linestyle(), line.get_marker()),
                        float(line.get_markersize())))
    for coll in ax.collections:
        if isinstance(coll, LineCollection) and coll.get_visible():
            colors = coll.get_colors() if len(coll.get_colors()) else [(0, 0, 0, 1)]
            styles = coll.get_linestyle()
            ls = "-" if not styles or styles[0][1] is None else "--"
            for path, color in zip(coll.get_paths(), np.resize(np.array(colors), (len(coll.get_paths()), 4))):
                pts = coll.get_transform().transform(path.vertices)
                out.append((coll, pts, _line_key(color, ls, ""), 0.0))
    return out


def _mesh_colours(mesh: QuadMesh) -> set:
    rgba = mesh.to_rgba(mesh.get_array()).reshape(-1, 4)
    return {tuple(np.round(c, 3)) for c in np.unique(np.round(rgba, 3), axis=0) if c[3] > 0}


def _is_categorical(mesh: QuadMesh) -> bool:
    return isinstance(mesh.cmap, ListedColormap) and isinstance(mesh.norm, BoundaryNorm)


def _patch_colours(ax) -> set:
    out = set()
    for p in ax.patches:
        if p.get_visible() and p.get_facecolor()[3] > 0:
            out.add(_rgba(p.get_facecolor()))
    for coll in ax.collections:
        if isinstance(coll, PolyCollection) and coll.get_visible():
            out |= {_rgba(c) for c in coll.get_facecolors() if c[3] > 0}
    return out


def _hatches(ax) -> set:
    out = {p.get_hatch() for p in ax.patches if p.get_visible() and p.get_hatch()}
    for coll in ax.collections:
        if not coll.get_visible() or not any(len(p.vertices) for p in coll.get_paths()):
            continue
        for h in [coll.get_hatch()] + list(getattr(coll, "hatches", None) or []):  # a ContourSet's own
            if h:
                out.add(h)
    return out


def _legends(fig):
    out = list(fig.legends)
    for ax in fig.axes:
        if ax.get_visible() and ax.get_legend() is not None:
            out.append(ax.get_legend())
    return out


def _entries(legend: Legend):
    return [(h, t.get_text()) for h, t in zip(legend.legend_handles, legend.get_texts()) if t.get_text()]


# ------------------------------------------------------------------ legends
def legend_problems(fig) -> list[str]:
    """Entries for what is drawn only; every categorical colour and empty cell named."""
    _renderer(fig)
    axes = _axes(fig)
    lines = [key for ax in axes for _, pts, key, _ in _lines(ax) if _in_view(ax, pts)]
    colours = set()
    for ax in axes:
        colours |= _patch_colours(ax)
        for coll in ax.collections:
            if isinstance(coll, QuadMesh) and coll.get_visible():
                colours |= _mesh_colours(coll)
    hatches = set().union(*(_hatches(ax) for ax in axes)) if axes else set()
    problems, looks = [], {}
    named_colours = set()
    for legend in _legends(fig):
        for handle, label in _entries(legend):
            if isinstance(handle, Line2D):
                key = _line_key(handle.get_color(), handle.get_linestyle(), handle.get_marker())
                if not any(_same_line(key, k) for k in lines):
                    problems.append(f"legend entry {label!r}: no such line or marker is drawn in view")
                named_colours.add(key[0])
                look = ("line",) + key
            elif isinstance(handle, Patch):
                face, hatch = _rgba(handle.get_facecolor()), handle.get_hatch()
                if face[3] > 0 and face not in colours:
                    problems.append(f"legend entry {label!r}: its colour is drawn nowhere")
                if hatch and hatch not in hatches:
                    problems.append(f"legend entry {label!r}: its hatch is drawn nowhere")
                named_colours.add(face[:3])
                look = ("patch", face, hatch)
            else:
                continue
            if look in looks and looks[look] != label:
                problems.append(f"legend entries {looks[look]!r} and {label!r} look the same")
            looks.setdefault(look, label)
    for ax in axes:
        problems += _unexplained(ax, named_colours, hatches)
    return problems


def _same_line(a, b) -> bool:
    return np.allclose(a[0], b[0], atol=2e-3) and a[1] == b[1] and a[2] == b[2]


def _unexplained(ax, named_colours: set, hatches: set) -> list[str]:
    """Colours of categorical cells without an entry; empty cells drawn in no named colour."""
    out = []
    for mesh in [c for c in ax.collections if isinstance(c, QuadMesh) and c.get_visible()]:
        data = np.ma.masked_invalid(mesh.get_array())
        if _is_categorical(mesh):
            for c in _mesh_colours(mesh):
                if c[:3] not in named_colours:
                    out.append(f"{_name(ax)}: a map colour {c[:3]} has no legend entry")
        if not np.ma.is_masked(data) or mesh.get_gid() == EMPTY_EXPLAINED:
            continue
        bad = _rgba(mesh.cmap.get_bad())
        if bad[3] > 0:
            if bad[:3] not in named_colours:
                out.append(f"{_name(ax)}: empty cells are drawn in {bad[:3]}, which no legend entry names")
        elif not _covered(ax, mesh, data):
            out.append(f"{_name(ax)}: empty (NaN) cells are left blank, unexplained")
    return out


def _covered(ax, mesh, data) -> bool:
    """Whether every empty cell's centre lies under a visible, hatched or coloured patch."""
    coords = mesh.get_coordinates()
    centres = 0.25 * (coords[:-1, :-1] + coords[1:, :-1] + coords[:-1, 1:] + coords[1:, 1:])
    mask = np.ma.getmaskarray(data).reshape(centres.shape[:2])
    pts = mesh.get_transform().transform(centres[mask])
    patches = [p for p in ax.patches if p.get_visible() and (p.get_hatch() or p.get_facecolor()[3] > 0)]
    return all(any(p.contains_point(xy) for p in patches) for xy in pts)


def _name(ax) -> str:
    return f"panel {ax.get_title() or ax.get_label() or id(ax)!r}"


# ------------------------------------------------------------------ mathtext
def _texts(fig, renderer):
    """(what, Text) of every visible, non-empty text, tick labels included."""
    out = [("figure text", t) for t in fig.texts]
    for legend in _legends(fig):
        out += [("legend", t) for t in legend.get_texts()]
        if legend.get_title().get_text():
            out.append(("legend title", legend.get_title()))
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        out += [("title", t) for t in (ax.title, ax._left_title, ax._right_title)]
        for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y")):
            out.append((f"{name} label", axis.label))
            out += [(f"{name} tick", t) for t in _tick_labels(axis)]
        out += [("annotation", t) for t in ax.texts]
    return [(w, t) for w, t in out if t.get_visible() and t.get_text().strip()]


def _tick_labels(axis):
    """The tick labels drawn: of the ticks inside the view interval."""
    lo, hi = sorted(axis.get_view_interval())
    slack = 1e-9 * max(abs(lo), abs(hi), hi - lo)
    out = []
    for tick in axis.get_major_ticks() + axis.get_minor_ticks():
        if lo - slack <= tick.get_loc() <= hi + slack:
            out += [t for t in (tick.label1, tick.label2) if t.get_visible() and t.get_text().strip()]
    return out


def mathtext_problems(fig) -> list[str]:
    """Symbols in mathtext, names in words: nothing ASCII outside ``$...$``."""
    out = []
    for what, t in _texts(fig, _renderer(fig)):
        plain = re.sub(r"\$[^$]*\$", "", t.get_text())
        m = ASCII_SYMBOLS.search(plain)
        if m:
            out.append(f"{what} {t.get_text()!r}: {m.group(0)!r} outside mathtext")
    return out


# ------------------------------------------------------------------ colour limits
def colour_limit_problems(fig) -> list[str]:
    """A continuous map's colour scale fitted to its data."""
    _renderer(fig)
    out = []
    for ax in _axes(fig):
        for mesh in [c for c in ax.collections if isinstance(c, QuadMesh) and c.get_visible()]:
            if _is_categorical(mesh):
                continue
            data = np.ma.masked_invalid(mesh.get_array()).compressed()
            if data.size < 2 or np.ptp(data) == 0:
                continue
            n = np.clip(np.asarray(mesh.norm(data), dtype=float), 0.0, 1.0)
            lo, hi = np.percentile(n, [2.0, 98.0])
            if hi - lo < 0.5:
                out.append(f"{_name(ax)}: the data use {hi - lo:.0%} of the colour scale "
                           f"({mesh.norm.vmin:g} to {mesh.norm.vmax:g})")
            if mesh.cmap.name in DIVERGING and not (n.min() < 0.5 < n.max()):
                out.append(f"{_name(ax)}: a diverging scale centred on zero for data of one sign "
                           f"({data.min():g} to {data.max():g})")
    return out


# ------------------------------------------------------------------ layout
def _boxes(fig, renderer):
    """(what, text, display bbox) of every text, each legend as one box."""
    out = []
    for legend in _legends(fig):
        out.append(("legend", legend, legend.get_window_extent(renderer)))
    for what, t in _texts(fig, renderer):
        if what.startswith("legend"):
            continue
        out.append((what, t, t.get_window_extent(renderer)))
    return out


def _shrunk(box: Bbox, px: float = 1.0) -> Bbox:
    return Bbox.from_extents(box.x0 + px, box.y0 + px, box.x1 - px, box.y1 - px)


def _overlap(a: Bbox, b: Bbox) -> bool:
    a, b = _shrunk(a), _shrunk(b)
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def layout_problems(fig) -> list[str]:
    """Texts inside the canvas, apart from each other and off the drawn lines; one
    tick notation an axis."""
    renderer = _renderer(fig)
    canvas = fig.bbox
    boxes = _boxes(fig, renderer)
    out = []
    for what, t, box in boxes:
        if box.x0 < canvas.x0 - 0.5 or box.y0 < canvas.y0 - 0.5 or box.x1 > canvas.x1 + 0.5 or box.y1 > canvas.y1 + 0.5:
            out.append(f"{what} {_words(t)}: leaves the canvas")
    for (wa, ta, a), (wb, tb, b) in combinations(boxes, 2):
        if _overlap(a, b):
            out.append(f"{wa} {_words(ta)} overlaps {wb} {_words(tb)}")
    for ax in _axes(fig):
        for _, pts, key, ms in _lines(ax):
            for what, t, box in boxes:
                if what.endswith("tick") or what.endswith("label"):
                    continue
                if _line_crosses(ax, pts, key, ms, box):
                    out.append(f"{what} {_words(t)} lies over a drawn line or marker of {_name(ax)}")
    out += _tick_notation_problems(fig, renderer)
    return sorted(set(out), key=out.index)


def _line_crosses(ax, pts, key, ms, box) -> bool:
    area = Bbox.intersection(_shrunk(box), ax.bbox)
    if area is None or area.width <= 0 or area.height <= 0:
        return False
    if key[2]:  # markers: a point within half a marker of the box
        half = 0.5 * ms * ax.figure.dpi / 72.0
        grown = Bbox.from_extents(area.x0 - half, area.y0 - half, area.x1 + half, area.y1 + half)
        finite = pts[np.all(np.isfinite(pts), axis=1)]
        if finite.size and _inside(finite, grown):
            return True
    if key[1]:
        return any(_segments_cross(run, area) or _inside(run, area) for run in _runs(pts))
    return False


def _inside(pts, box: Bbox) -> bool:
    return bool(np.any((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1)))


def _words(t) -> str:
    if isinstance(t, Legend):
        return repr([x.get_text() for x in t.get_texts()][:3])
    return repr(t.get_text())


def _tick_notation_problems(fig, renderer) -> list[str]:
    out = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y")):
            labels = [t.get_text() for t in _tick_labels(axis)]
            kinds = {bool(_SCIENTIFIC.search(s)) for s in labels}
            if len(kinds) > 1:
                out.append(f"{_name(ax)} {name} ticks mix notations: {labels}")
    return out
