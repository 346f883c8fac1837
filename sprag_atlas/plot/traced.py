"""Traced boundaries (a ``sprag-atlas boundaries`` file) drawn over regime maps.

:func:`boundary_overlay` reads the file once and returns the function
:func:`~sprag_atlas.plot.maps.plot_dataset` calls for every map panel: it draws the
curves (regime boundaries solid, levels dashed) and the codimension-2 points whose
facet values are those of the panel and whose axes are the panel's (either way round).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes

from ..errors import InputError
from ..store.boundaries import traced_fixed
from .maps import overlay_curve

if TYPE_CHECKING:
    import xarray as xr

#: Two facet values are the same panel within this (relative).
SAME = 1e-9
TRACED_STYLE = {"color": "#000000", "lw": 1.0}
LEVEL_STYLE = {"color": "#0072B2", "lw": 1.2, "ls": "--"}  # (not the Im lambda = 0 overlay's pink)
POINT_STYLE = {"ls": "none", "marker": "o", "ms": 4, "mfc": "#FFFFFF", "mec": "#000000", "mew": 1.0}
_CURVE_VARS = ("node_count", "regime_below", "regime_above", "level_variable", "level_value", "closed")


def read_boundaries(path: str | Path) -> xr.Dataset:
    """The boundaries file in memory, validated against its schema as every input is
    (:func:`sprag_atlas.store.open_checked`), or InputError("boundaries", ...)."""
    from ..store import open_checked

    ds, _ = open_checked(path, ("boundaries",), field="boundaries")
    with ds:
        return ds.load()


def _matches(values: np.ndarray, wanted: float) -> np.ndarray:
    return np.abs(values - wanted) <= SAME * max(1.0, abs(wanted))


def boundary_overlay(path: str | Path):
    """The panel function for ``plot_dataset(..., overlay=...)``: it draws the curves
    traced at the panel's values (the file's fixed values and facets compared with the
    panel's), refuses a panel over other axes than the file's slice, and counts the
    curves it drew (``.curves``; ``.describe()`` says where the file traced)."""
    bds = read_boundaries(path)
    bx, by = bds.attrs["x_axis"], bds.attrs["y_axis"]
    facets = [str(n) for n in bds.variables if bds[n].dims == ("curve",) and n not in _CURVE_VARS]
    fixed = traced_fixed(bds)
    starts = np.concatenate([[0], np.cumsum(bds["node_count"].values)])

    def draw(ax: Axes, sub: xr.DataArray, x: str, y: str) -> dict:
        if {x, y} != {bx, by}:
            raise InputError("boundaries", f"{str(path)!r} traces the {bx} x {by} slice; this map is {x} x {y}")
        keep = np.ones(bds.sizes["curve"], bool)
        for f in facets:
            if f in sub.coords and sub[f].ndim == 0:
                keep &= _matches(bds[f].values, float(sub[f]))
        for name, value in fixed.items():  # traced there only
            if name in sub.coords and sub[name].ndim == 0 and not _matches(np.array(value), float(sub[name])):
                keep[:] = False
        draw.curves += int(keep.sum())
        xs, ys = bds[f"{bx}_node"].values, bds[f"{by}_node"].values
        legend = {}
        for c in np.flatnonzero(keep):
            a, b = starts[c], starts[c + 1]
            level = str(bds["level_variable"].values[c])
            px, py = (xs[a:b], ys[a:b]) if x == bx else (ys[a:b], xs[a:b])
            style = LEVEL_STYLE if level else TRACED_STYLE
            overlay_curve(ax, px, py, **style)
            name = f"traced {level} = {float(bds['level_value'].values[c]):g}" if level else "traced boundary"
            legend[name] = style
        if keep.any() and _points(ax, bds, sub, facets, x == bx, bx, by):
            legend["regimes meet"] = POINT_STYLE
        return legend

    def describe() -> str:
        at = [f"{k} = {v:g}" for k, v in fixed.items()]
        at += [f"{f} = {', '.join(f'{v:g}' for v in np.unique(bds[f].values))}" for f in facets]
        return f"{bds.attrs.get('model', '')} over {bx} x {by}" + (f" at {'; '.join(at)}" if at else "")

    draw.curves = 0
    draw.total = int(bds.sizes.get("curve", 0))  # the file's curves, on any map
    draw.model = bds.attrs.get("model")
    draw.describe = describe
    return draw


def _points(ax: Axes, bds: xr.Dataset, sub, facets, straight: bool, bx: str, by: str) -> bool:
    if not bds.sizes.get("codim2"):
        return False
    keep = np.ones(bds.sizes["codim2"], bool)
    for f in facets:
        if f in sub.coords and sub[f].ndim == 0 and f"codim2_{f}" in bds:
            keep &= _matches(bds[f"codim2_{f}"].values, float(sub[f]))
    px, py = bds[f"codim2_{bx}"].values[keep], bds[f"codim2_{by}"].values[keep]
    if not straight:
        px, py = py, px
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    ax.plot(px, py, **POINT_STYLE)
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)
    return bool(px.size)
