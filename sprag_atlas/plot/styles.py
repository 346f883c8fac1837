"""How the plots look: the fixed rendering style, the palettes, the styles of the
overlaid curves, and the two drawing primitives every plot module shares.

A module of its own, below :mod:`.maps`, :mod:`.figures` and :mod:`.overlays`: each
reads the styles from here, so none imports another for them (the figures' curve
styles used to live in figures.py, which overlays.py read: an import cycle
figures -> maps -> overlays -> figures).
"""

from __future__ import annotations

import matplotlib as mpl
import matplotlib.patheffects as patheffects
import numpy as np
from matplotlib.axes import Axes

#: Colours for overlaid closed-form curves (Okabe-Ito black, reddish purple, yellow).
CURVE_COLORS = ("#000000", "#CC79A7", "#F0E442", "#0072B2", "#D55E00", "#009E73")

#: Fixed rendering settings: the same pixels on every machine with this matplotlib.
#: DejaVu Sans ships with matplotlib; the SVG hash salt and empty metadata keep files
#: free of random ids and dates.
STYLE: dict[str, object] = {
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "mathtext.fontset": "dejavusans",
    "axes.titlesize": "medium",
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "svg.hashsalt": "sprag-atlas",
    "svg.fonttype": "path",
    "pdf.fonttype": 42,
    "path.simplify": True,
    "image.interpolation": "nearest",
    "axes.prop_cycle": mpl.cycler(color=list(CURVE_COLORS)),
    "text.hinting": "auto",
    "text.antialiased": True,
}

#: The paper figures' closed-form curves (and the same curves over a user's map,
#: :mod:`.overlays`).
SPRAG_STYLE = dict(color="#000000", lw=1.5)
REAL_COMPLEX_STYLE = dict(color="#CC79A7", lw=1.5, ls="--")
# solid: the boundary is drawn twice (as σ(ε) and ε(σ)), and dashes would not line up
COUPLING_STYLE = dict(color="#FFFFFF", lw=1.2, path_effects=[patheffects.withStroke(linewidth=2.8, foreground="#000000")])
#: Fig. 18: a traced boundary, and a growth-rate level drawn as a stability margin.
TRACED_STYLE = dict(color="#000000", lw=1.2)
MARGIN_STYLE = dict(color="#FFFFFF", lw=1.2, ls="--",
                    path_effects=[patheffects.withStroke(linewidth=2.4, foreground="#000000")])


def is_log_spaced(values) -> bool:
    """True for a positive, geometrically spaced axis of 3+ points (drawn on a log scale)."""
    v = np.asarray(values, dtype=float)
    if v.size < 3 or np.any(v <= 0) or not np.all(np.isfinite(v)):
        return False
    r = np.diff(np.log(v))
    d = np.diff(v)
    return bool(np.allclose(r, r[0], rtol=1e-6) and not np.allclose(d, d[0], rtol=1e-6))


def overlay_curve(ax: Axes, x, y, label: str | None = None, **kwargs):
    """An exact (closed-form) boundary drawn over a map without changing its limits."""
    kwargs.setdefault("color", CURVE_COLORS[0])
    kwargs.setdefault("lw", 1.4)
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    (line,) = ax.plot(x, y, label=label, **kwargs)
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)
    return line
