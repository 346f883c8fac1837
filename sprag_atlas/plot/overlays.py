"""The gallery's closed-form overlays, drawn on any slice of a user's atlas where they apply.

:func:`draw_overlays` looks at the two axes a panel draws and at the values the slice
holds fixed, and draws the exact curves of :mod:`sprag_atlas.models.boundaries` that
the paper figures draw for that plane, in the same styles and with the same legend
names (:mod:`sprag_atlas.plot.figures`; the styles: :mod:`sprag_atlas.plot.styles`):

==========  ==================================  ===============================================
model       plane (either geometry axis)        curves
==========  ==================================  ===============================================
static      mu0 and theta (or eps)              sprag curve mu tan(theta) = 1 (Eq. 2)
1d          eps|theta and sigma                 sprag curve (Eq. 16); Im lambda = 0 (beta != 0)
1d          eps|theta and beta                  sprag lines (Eq. 16); Im lambda = 0, +-beta_c
1d          eps|theta alone (a line or strip)   sprag points (Eq. 16); A and B (Fig. 8)
2d          eps|theta and sigma                 sprag curve (Eq. 35); mode coupling Disc = 0
==========  ==================================  ===============================================

The mode-coupling boundary is that of the undamped system (beta = 0, Eq. 52); at
beta != 0 its label says so.  Curves are sampled in the plot's own geometry
coordinate and converted through :mod:`sprag_atlas.models.geometry`, so a map in
theta gets the same curves as one in eps.  No physics here beyond that conversion.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes

from .. import vocabulary as V
from ..models import boundaries as bd
from ..models.geometry import eps_from_thetas, thetas_from_eps
from .styles import COUPLING_STYLE, REAL_COMPLEX_STYLE, SPRAG_STYLE, is_log_spaced, overlay_curve

if TYPE_CHECKING:
    import xarray as xr

GEOMETRY = V.GEOMETRY
#: samples along a dense overlay curve
DENSE = 2001


def _fixed(sub: xr.DataArray) -> dict[str, float]:
    return {str(n): float(c.values) for n, c in sub.coords.items() if c.ndim == 0 and np.ndim(c.values) == 0
            and np.issubdtype(c.dtype, np.number)}


def _dense(values, num: int = DENSE) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if is_log_spaced(np.sort(v)):
        return np.geomspace(v.min(), v.max(), num)
    return np.linspace(v.min(), v.max(), num)


def _to_axis(eps, axis: str, mu0: float) -> np.ndarray:
    """eps values in the units of geometry ``axis`` (theta [deg] through Eq. 12)."""
    return np.asarray(eps, dtype=float) if axis == "eps" else thetas_from_eps(eps, mu0)


def _eps_of(g, axis: str, mu0: float) -> np.ndarray:
    """Geometry values of ``axis`` as eps (Eq. 12); theta = 90 exactly (eps infinite) is NaN."""
    eps = np.asarray(g, dtype=float) if axis == "eps" else eps_from_thetas(g, mu0)
    return np.where(np.isfinite(eps), eps, np.nan)


class _Drawer:
    """Draws curves given as (geometry values in eps, other values) on one Axes."""

    def __init__(self, ax: Axes, x: str, y: str | None, mu0: float):
        self.ax, self.x, self.y, self.mu0 = ax, x, y, mu0
        self.geom = x if x in GEOMETRY else str(y)
        self.handles: dict[str, dict] = {}

    def curve(self, eps, other, label: str, style: dict) -> None:
        g = _to_axis(eps, self.geom, self.mu0)
        other = np.broadcast_to(np.asarray(other, dtype=float), g.shape)
        if self.geom == "theta":  # eps = 1 is theta 0 = 180 deg: no line across the panel there
            cut = np.flatnonzero(np.abs(np.diff(g)) > 90.0) + 1
            g, other = np.insert(g, cut, np.nan), np.insert(other, cut, np.nan)
        xs, ys = (g, other) if self.x == self.geom else (other, g)
        if np.isfinite(xs).any() and np.isfinite(ys).any():
            overlay_curve(self.ax, xs, ys, **style)
            self.handles.setdefault(label, style)

    def at(self, eps_values, label: str, style: dict) -> None:
        """Lines across the panel at the given eps values (in the plot's geometry units)."""
        g = _to_axis(np.asarray(eps_values, dtype=float), self.geom, self.mu0)
        along_x = self.x == self.geom
        lo, hi = sorted(self.ax.get_xlim() if along_x else self.ax.get_ylim())
        g = g[np.isfinite(g) & (g >= lo) & (g <= hi)]
        if g.size == 0:
            return
        if self.y is not None:  # a map: lines as the figures draw them (Fig. 5)
            for v in g:
                (self.ax.axvline if along_x else self.ax.axhline)(float(v), **style)
            self.handles.setdefault(label, style)
            return
        # a line plot: a LineCollection across the panel, apart from the data's lines
        kw = {"colors": style["color"], "linewidths": style.get("lw", 1.0), "linestyles": style.get("ls", "-")}
        if along_x:
            self.ax.vlines(g, 0.0, 1.0, transform=self.ax.get_xaxis_transform(), **kw)
        else:
            self.ax.hlines(g, 0.0, 1.0, transform=self.ax.get_yaxis_transform(), **kw)
        self.handles.setdefault(label, style)


def _one_dof_sigma(d: _Drawer, sub, fixed):
    g = _dense(sub[d.geom].values)
    eps = _eps_of(g, d.geom, d.mu0)
    if d.geom == "theta":  # finite through theta = 90 deg
        d.curve(eps, bd.sprag_sigma_1dof_theta(g, d.mu0), "sprag curve (Eq. 16)", SPRAG_STYLE)
    else:
        d.curve(eps, bd.sprag_sigma_1dof(eps, d.mu0), "sprag curve (Eq. 16)", SPRAG_STYLE)
    if "beta" in fixed and fixed["beta"] != 0.0:
        e, s = bd.real_complex_curve_1dof(fixed["beta"], d.mu0)
        d.curve(e, s, r"Im$\,\lambda$ = 0", REAL_COMPLEX_STYLE)


def _one_dof_beta(d: _Drawer, sub, fixed):
    eps = _eps_of(_dense(sub[d.geom].values), d.geom, d.mu0)
    beta_c = bd.real_complex_beta_1dof(eps, fixed["sigma"], d.mu0)
    label = r"Im$\,\lambda$ = 0: $|\beta| = 2(1+\varepsilon\delta)^{3/2}/(1+\delta)$"
    d.curve(eps, beta_c, label, REAL_COMPLEX_STYLE)
    d.curve(eps, -beta_c, label, REAL_COMPLEX_STYLE)
    d.at(bd.sprag_eps_1dof(fixed["sigma"], d.mu0), r"sprag curve $1+\varepsilon\delta=0$ (Eq. 16)", SPRAG_STYLE)


def _one_dof_line(d: _Drawer, sub, fixed):
    d.at(bd.sprag_eps_1dof(fixed["sigma"], d.mu0), "sprag point (Eq. 16)", SPRAG_STYLE)
    if "beta" in fixed and fixed["beta"] != 0.0:
        d.at(bd.transition_eps_1dof(fixed["sigma"], fixed["beta"], d.mu0), r"Im$\,\lambda$ = 0 (A, B of Fig. 8)",
             {"color": "#000000", "lw": 0.8, "ls": ":"})


def _two_dof_sigma(d: _Drawer, sub, fixed):
    gamma = fixed["gamma"]
    other = d.y if d.x == d.geom else d.x
    eps = _eps_of(_dense(sub[d.geom].values, 4001), d.geom, d.mu0)
    d.curve(eps, bd.sprag_sigma_2dof(eps, d.mu0, gamma), "sprag curve (Eq. 35)", SPRAG_STYLE)
    label = "mode coupling Disc = 0 (Eq. 52)"
    if fixed.get("beta", 0.0) != 0.0:
        label += r", undamped ($\beta$ = 0)"
    for s in bd.mode_coupling_sigma_2dof(eps, d.mu0, gamma):
        d.curve(eps, s, label, COUPLING_STYLE)
    sig = _dense(sub[other].values, 4001)
    for e in bd.mode_coupling_eps_2dof(sig, d.mu0, gamma):
        d.curve(e, sig, label, COUPLING_STYLE)


def _static(d: _Drawer, sub, fixed):
    mu = _dense(sub["mu0"].values)
    theta = bd.static_sprag_theta(mu)
    label = r"sprag curve $\mu\tan\theta_o = 1$ (Eq. 2)"
    if d.geom == "theta":
        xs, ys = (mu, theta) if d.x == "mu0" else (theta, mu)
    else:  # eps = 0 on the static sprag curve
        xs, ys = (mu, np.zeros_like(mu)) if d.x == "mu0" else (np.zeros_like(mu), mu)
    overlay_curve(d.ax, xs, ys, **SPRAG_STYLE)
    d.handles.setdefault(label, SPRAG_STYLE)


#: The closed-form curves the figures draw, by model and the plane's axes besides the
#: geometry, with the fixed values each needs.
_RECIPES = {
    ("static", frozenset({"mu0"})): ((), _static),
    ("1d", frozenset({"sigma"})): (("mu0",), _one_dof_sigma),
    ("1d", frozenset({"beta"})): (("mu0", "sigma"), _one_dof_beta),
    ("1d", frozenset()): (("mu0", "sigma"), _one_dof_line),
    ("2d", frozenset({"sigma"})): (("mu0", "gamma"), _two_dof_sigma),
}


def _recipe(model: str, x: str, y: str | None, fixed: dict):
    """The overlay function for this plane, or None where the figures draw none."""
    plane = {x} if y is None else {x, y}
    geom = plane & set(GEOMETRY)
    if len(geom) != 1:
        return None
    needs, recipe = _RECIPES.get((model, frozenset(plane - geom)), ((), None))
    return recipe if all(n in fixed for n in needs) else None


def draw_overlays(ax: Axes, sub: xr.DataArray, model: str, x: str, y: str | None) -> dict[str, dict]:
    """Draw the closed-form curves that apply to this panel; returns {legend label: line style}."""
    fixed = _fixed(sub)
    recipe = _recipe(model, x, y, fixed)
    if recipe is None:
        return {}
    d = _Drawer(ax, x, y, fixed.get("mu0", 1.0))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        recipe(d, sub, fixed)
    return d.handles
