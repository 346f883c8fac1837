"""Regime and continuous maps of atlas Datasets.

Plot functions take a matplotlib Axes and an :class:`xarray.DataArray` (already
selected down to the axes they draw), draw, and return their artists; they compute
no physics. :func:`plot_dataset` lays out a whole figure (facets, legend, colour bars)
from an atlas Dataset and is what ``sprag-atlas plot`` calls.

Colours: regimes use the Okabe-Ito palette (Okabe & Ito 2008, "Color Universal
Design"), which stays distinguishable for the common colour-vision deficiencies.
"""

from __future__ import annotations

import re
import textwrap
from typing import TYPE_CHECKING, Iterable, Mapping, Sequence

import matplotlib as mpl
import matplotlib.colors as mcolors
import matplotlib.patches as mpatches
import matplotlib.ticker as mticker
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import InputError
from ..store import check_codes as check_flag_codes
from ..models.regimes import REGIME_NAMES
from ..vocabulary import ALL_PARAMETERS, ARRAYS, MODELS, NONLINEAR_OUTPUTS, PARAMETERS
from ..vocabulary import PHYSICAL as DIMENSIONAL
from ..vocabulary.parameters import units_text  # noqa: F401  (maps.units_text: the explorer's too)
from .overlays import draw_overlays
from .spec import PLOTTABLE, PLOTTABLE_TEXT
from .styles import CURVE_COLORS, STYLE, is_log_spaced, overlay_curve  # noqa: F401  (maps.STYLE, ...)

if TYPE_CHECKING:  # xarray is imported where a Dataset is made: a plain file is drawn without it (.labelled)
    import xarray as xr

#: Okabe-Ito colours by regime code.
REGIME_COLORS: dict[int, str] = {
    0: "#999999",  # no_steady_sliding: grey
    1: "#D55E00",  # source: vermillion
    2: "#0072B2",  # sink: blue
    3: "#56B4E9",  # spiral_in: sky blue
    4: "#E69F00",  # spiral_out: orange
    5: "#009E73",  # marginal: bluish green
}

#: Axis labels in the paper's symbols: each parameter's (the vocabulary's
#: :attr:`~sprag_atlas.vocabulary.Parameter.axis_label`), and the friction coefficient
#: along a friction law's axis
AXIS_LABELS: dict[str, str] = {n: p.axis_label for n, p in ALL_PARAMETERS.items()} | {"mu": r"$\mu$"}
#: the atlas's coordinates in the paper's symbols (facets, legends, fixed values)
SYMBOLS: dict[str, str] = {n: p.symbol for n, p in PARAMETERS.items()}
#: a design's physical parameters in the paper's symbols (sprag_atlas.design)
DESIGN_SYMBOLS: dict[str, str] = {n: p.symbol for n, p in DIMENSIONAL.items() if n not in SYMBOLS}
VARIABLE_LABELS: dict[str, str] = {
    "growth_rate_per_s": r"growth rate  max Re$\,\lambda$ [1/s]",
    "frequency_hz": "frequency of the leading root [Hz]",
    "normal_force": "normal force $N$ [N]",
    "stability": "stability verdict",
    "cycle_period": r"cycle period [$\tau$]",
    "cycle_amplitude": r"cycle amplitude [$L/k_2$]",
    "cycle_velocity_amplitude": r"cycle velocity amplitude [$V$]",
    "stick_fraction": "stick fraction",
    "min_normal_force_ratio": r"least $N/L$ of the run",
    "settle_time": r"settle time [$\tau$]",
    "basin_fraction": "share of disturbances ending on stick-slip",
    "cycle_amplitude_y": r"normal amplitude of the cycle [$L/k_2$]",
    "coexisting_period": r"coexisting cycle's period [$\tau$]",
    "coexisting_amplitude": r"coexisting cycle's amplitude [$L/k_2$]",
    "coexisting_amplitude_y": r"coexisting cycle's normal amplitude [$L/k_2$]",
    "coexisting_stick_fraction": "coexisting cycle's stick fraction",
    "regime": "regime",
    "growth_rate": r"growth rate  max Re$\,\lambda$",
    "frequency": r"frequency  |Im$\,\lambda$| of the leading root",
    "damping_ratio": r"damping ratio  $-$Re$\,\lambda/|\lambda|$ of the leading root",
    "normal_force_ratio": r"$N/L$",
    "eig_real": r"Re$\,\lambda$",
    "eig_imag": r"Im$\,\lambda$",
}


def variable_label(var: str, da: xr.DataArray | None = None) -> str:
    """A variable's words for a colour bar or axis: the table's, else its name in words
    with the file's units (no raw underscores); a nonlinear output counted in a unit of
    its own (tau, L/k2, V: ``dimensionless_unit``, the file's or the vocabulary's) names that."""
    if var in VARIABLE_LABELS:
        return VARIABLE_LABELS[var]
    own = ARRAYS[var].dimensionless_unit if var in ARRAYS else None
    if da is not None:
        own = da.attrs.get("dimensionless_unit", own)
    if own:
        return f"{var.replace('_', ' ')} [{own}]"
    units = str(da.attrs.get("units", "")) if da is not None else ""
    words = var.replace("_", " ")
    return f"{words} [{units_text(units)}]" if units and units != "1" else words


#: the gid of a mesh whose empty cells the figure explains in its own words (a title
#: saying "shaded: ..."), rather than by a legend entry
EMPTY_EXPLAINED = "empty cells explained in the title"
#: A second axis with at most this many values is drawn as panels (regimes) or as one
#: line per value (continuous variables) unless --y names it.
SHORT_AXIS = 4


def model_of(obj: xr.Dataset | xr.DataArray) -> str:
    """The model name ("static", "1d", "2d") from the file's attributes or its axes."""
    model = str(obj.attrs.get("model", ""))
    if model in MODELS:
        return model
    return "2d" if "gamma" in obj.coords else "1d"


def regime_label(code: int, model: str, paper_cases: bool = True) -> str:
    """Legend text: the paper's case label and the regime name, e.g. "II: source".

    ``paper_cases=False`` gives the plain names for a 2-DOF slice at beta != 0, where
    the paper's Cases I_2D-III_2D (undamped, Eqs. 47-52) are not what it names: spiral
    out there need not be mode coupling, marginal is not II_2D's centre.
    """
    name = REGIME_NAMES[int(code)].replace("_", " ")
    mdl = MODELS[model]
    if not mdl.dynamic:
        return mdl.case_labels[int(code)] or name
    if not paper_cases and mdl.cases_at_zero_beta:
        return name
    case = mdl.case_labels[int(code)] or name
    if case.replace("-", " ").startswith(name):
        return case.replace("beta", r"$\beta$")
    case = case.replace("_2D", r"$_\mathrm{2D}$")
    return f"{case}: {name}"


def _regime_cmap():
    colors = [REGIME_COLORS[c] for c in range(len(REGIME_NAMES))]
    cmap = mcolors.ListedColormap(colors)
    norm = mcolors.BoundaryNorm(np.arange(len(REGIME_NAMES) + 1) - 0.5, cmap.N)
    return cmap, norm


def label_axes(ax: Axes, x: str, y: str | None = None) -> None:
    """Axis labels in the paper's symbols; log scale on geometrically spaced axes."""
    ax.set_xlabel(AXIS_LABELS.get(x, x))
    if y is not None:
        ax.set_ylabel(AXIS_LABELS.get(y, y))


def _mesh(ax: Axes, da: xr.DataArray, x: str, y: str, **kwargs):
    data = da.transpose(y, x).values
    xs, ys = da[x].values, da[y].values
    if CELL_EDGES in da[x].attrs or CELL_EDGES in da[y].attrs:  # a mapped axis with gaps
        xe, ye = (da[n].attrs.get(CELL_EDGES, _edges(da[n].values)) for n in (x, y))
        mesh = ax.pcolormesh(xe, ye, data, shading="flat", rasterized=True, **kwargs)
        _draw_gaps(ax, da, x, y)
        ax.set_xlim(xe[0], xe[-1])
        ax.set_ylim(ye[0], ye[-1])
        label_axes(ax, x, y)
        return mesh
    mesh = ax.pcolormesh(xs, ys, data, shading="nearest", rasterized=True, **kwargs)
    if is_log_spaced(xs):
        _log_axis(ax.xaxis, ax.set_xscale)
    if is_log_spaced(ys):
        _log_axis(ax.yaxis, ax.set_yscale)
    ax.set_xlim(xs.min() - _half_cell(xs, 0), xs.max() + _half_cell(xs, -1))
    ax.set_ylim(ys.min() - _half_cell(ys, 0), ys.max() + _half_cell(ys, -1))
    label_axes(ax, x, y)
    return mesh


def _edges(v) -> np.ndarray:
    """Cell edges of ascending centres: the midpoints, and half a spacing past each end."""
    v = np.asarray(v, dtype=float)
    if v.size < 2:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[1.5 * v[0] - 0.5 * v[1]], mid, [1.5 * v[-1] - 0.5 * v[-2]]])


class TickFormatter(mticker.Formatter):
    """One notation an axis: plain numbers (0.01, 100, 10000) where every tick reads
    so, else powers of ten in mathtext ($10^{4}$ ... $10^{6}$), never 10000 beside 1e+06."""

    PLAIN = (1e-3, 1e5)

    def __init__(self):
        self.plain = True

    def format_ticks(self, values):
        mags = [abs(float(v)) for v in values if np.isfinite(v) and v != 0]
        self.plain = all(self.PLAIN[0] <= m < self.PLAIN[1] for m in mags)
        return [self(v) for v in values]

    def __call__(self, x, pos=None):
        if x == 0 or not np.isfinite(x) or self.plain:
            return f"{x:g}".replace("-", "\N{MINUS SIGN}")
        exp = int(np.floor(np.log10(abs(x)) + 1e-9))
        mant = x / 10.0 ** exp
        sign = "-" if mant < 0 else ""
        if abs(abs(mant) - 1.0) < 1e-9:
            return f"${sign}10^{{{exp}}}$"
        return f"${mant:.3g}\\times10^{{{exp}}}$"


def _log_axis(axis, set_scale):
    """A log scale in one tick notation (:class:`TickFormatter`), no minor labels."""
    set_scale("log")
    axis.set_major_formatter(TickFormatter())
    axis.set_minor_formatter(mticker.NullFormatter())


def _half_cell(v, end):
    if v.size < 2:
        return 0.5
    if is_log_spaced(v):
        return 0.0  # keep positive limits on log axes
    d = np.diff(np.sort(v))
    return 0.5 * float(d[0] if end == 0 else d[-1])


def regime_map(ax: Axes, da: xr.DataArray, x: str, y: str, colors: Mapping[int, str] | None = None):
    """A categorical map of regime codes (2-D ``da`` over ``x`` and ``y``); ``colors``
    by code for another flag variable (default: the regime palette)."""
    cmap, norm = _regime_cmap() if colors is None else _flag_cmap(colors)
    return _mesh(ax, da, x, y, cmap=cmap, norm=norm)


def regime_handles(codes: Iterable[int], model: str, paper_cases: bool = True) -> list[mpatches.Patch]:
    """Legend patches for the given regime codes, labelled with the paper's cases."""
    return [
        mpatches.Patch(facecolor=REGIME_COLORS[int(c)], edgecolor="none", label=regime_label(c, model, paper_cases))
        for c in sorted(set(int(c) for c in codes))
    ]


#: signed variables whose positive values are unstable (red) / stable (blue)
UNSTABLE_POSITIVE = ("growth_rate", "eig_real", "growth_rate_per_s")
STABLE_POSITIVE = ("damping_ratio",)


def continuous_limits(var: str, values) -> tuple[mcolors.Normalize, str | mcolors.Colormap, str]:
    """Colour normalisation, colormap and colour-bar extension for a variable, from its data.

    N/L diverges at the sprag curve (Eqs. 17, 36), so its scale is logarithmic and
    clipped to the 2nd-98th percentiles of the positive finite values.  A signed
    variable (growth rate, real parts, damping ratio, or any with negative values) is
    drawn on a diverging scale, white at zero, only where its data have both signs;
    data of one sign get a sequential scale over their 2nd-98th percentiles in that
    sign's colour (red unstable, blue stable).  The damping ratio's scale is
    logarithmic away from zero (:class:`~matplotlib.colors.SymLogNorm`), so that the
    +-1 % that decide squeal are not drawn as white beside ratios of order 1.  Other
    variables (frequency) start at zero.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if var == "normal_force_ratio":
        pos = v[v > 0]
        if pos.size == 0:
            return mcolors.Normalize(0.0, 1.0), "viridis", "neither"
        lo, hi = np.percentile(pos, [2.0, 98.0])
        if hi <= lo:
            lo, hi = lo / 2.0, hi * 2.0
        return mcolors.LogNorm(lo, hi), "viridis", "both"
    signed = var in UNSTABLE_POSITIVE + STABLE_POSITIVE or bool(v.size and v.min() < 0)
    if not signed or v.size == 0:
        hi = float(np.percentile(v, 99.0)) if v.size else 1.0
        return mcolors.Normalize(0.0, hi if hi > 0 else 1.0), "viridis", "max"
    red_up = var not in STABLE_POSITIVE
    if v.min() < 0 < v.max() or not np.any(v):
        m = float(np.percentile(np.abs(v), 98.0))
        m = m if m > 0 else 1.0
        return _signed_norm(var, -m, m), "RdBu_r" if red_up else "RdBu", "both"
    lo, hi = (float(x) for x in np.percentile(v, [2.0, 98.0]))
    if hi <= lo:
        lo, hi = (lo / 2.0, hi * 2.0) if lo > 0 else (lo * 2.0, hi / 2.0)
    positive = lo > 0
    return _signed_norm(var, lo, hi), _one_sign_cmap(red=positive == red_up, rising=positive), "both"


def _signed_norm(var: str, lo: float, hi: float) -> mcolors.Normalize:
    if var not in STABLE_POSITIVE:
        return mcolors.Normalize(lo, hi)
    m = max(abs(lo), abs(hi))
    return mcolors.SymLogNorm(linthresh=min(1e-3, m / 10.0), linscale=0.5, vmin=lo, vmax=hi, base=10)


def _one_sign_cmap(red: bool, rising: bool) -> mcolors.Colormap:
    """The red (unstable) or blue (stable) half of the diverging scale, without its white:
    pale at the smallest magnitude, dark at the largest."""
    base = mpl.colormaps["Reds" if red else "Blues"]
    colors = base(np.linspace(0.2, 1.0, 256) if rising else np.linspace(1.0, 0.2, 256))
    return mcolors.ListedColormap(colors, name=("unstable" if red else "stable") + ("" if rising else "_r"))


def continuous_map(ax: Axes, da: xr.DataArray, x: str, y: str, var: str | None = None, norm=None):
    """A continuous map (growth rate, frequency, N/L); no-steady-sliding cells grey."""
    var = var or str(da.name)
    auto_norm, cmap_name, _ = continuous_limits(var, da.values)
    cmap = (mpl.colormaps[cmap_name] if isinstance(cmap_name, str) else cmap_name).with_extremes(bad=REGIME_COLORS[0])
    data = da.where(da > 0) if var == "normal_force_ratio" else da
    return _mesh(ax, data, x, y, cmap=cmap, norm=norm or auto_norm)


def colorbar(fig: Figure, mappable, ax, label: str, extend: str = "neither"):
    """A colour bar; on a log or symmetric-log scale in one tick notation (1, 10, 100)."""
    cbar = fig.colorbar(mappable, ax=ax, label=label, extend=extend)
    norm = mappable.norm
    if isinstance(norm, mcolors.SymLogNorm):  # 1, 2 and 5 a decade on a short range, so that it has ticks too
        decades = np.log10(max(abs(norm.vmin), abs(norm.vmax)) / norm.linthresh)
        subs = (1.0, 2.0, 5.0) if decades < 2.5 else (1.0,)
        cbar.set_ticks(mticker.SymmetricalLogLocator(linthresh=norm.linthresh, base=10, subs=subs))
    if isinstance(mappable.norm, (mcolors.LogNorm, mcolors.SymLogNorm)):
        cbar.ax.yaxis.set_major_formatter(TickFormatter())
        cbar.ax.yaxis.set_minor_formatter(mticker.NullFormatter())
    return cbar


def regime_strip(ax: Axes, da: xr.DataArray, x: str, colors: Mapping[int, str] | None = None):
    """A 1-D regime sweep as coloured bands along ``x``; returns the spans."""
    colors = REGIME_COLORS if colors is None else colors
    xs = da[x].values
    values = np.asarray(da.values, dtype=float)
    codes = np.where(np.isfinite(values), values, -1).astype(int)  # -1: an empty (gap) cell
    edges = np.concatenate([[xs[0]], 0.5 * (xs[1:] + xs[:-1]), [xs[-1]]])
    spans = []
    start = 0
    for i in range(1, len(xs) + 1):
        if i == len(xs) or codes[i] != codes[start]:
            if codes[start] >= 0:
                spans.append(ax.axvspan(edges[start], edges[i], color=colors[codes[start]], lw=0))
            start = i
    if is_log_spaced(xs):
        ax.set_xscale("log")
    ax.set_xlim(xs[0], xs[-1])
    ax.set_yticks([])
    label_axes(ax, x)
    return spans


def line_plot(ax: Axes, da: xr.DataArray, x: str, **kwargs):
    """A 1-D sweep of a continuous variable as a line; returns the Line2D list."""
    lines = ax.plot(da[x].values, da.values, **kwargs)
    if is_log_spaced(da[x].values):
        ax.set_xscale("log")
    label_axes(ax, x)
    ax.set_ylabel(variable_label(str(da.name), da))
    return lines


# ---------------------------------------------------------------- deterministic output
#: Metadata that would vary between runs, blanked per format.
_METADATA = {
    ".png": {"Software": None},
    ".svg": {"Date": None, "Creator": None},
    ".pdf": {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None},
}


def new_figure(width: float = 6.4, height: float = 4.8) -> Figure:
    """A figure with the fixed style and constrained layout on its own Agg canvas.

    Not tied to pyplot: no global figure list, and the process's backend (a notebook's
    inline or a GUI backend) is neither used nor changed.  ``savefig`` to .svg or .pdf
    switches to that format's canvas for the call, as matplotlib does.
    """
    with mpl.rc_context(STYLE):
        fig = Figure(figsize=(width, height), layout="constrained", dpi=STYLE["figure.dpi"])
    FigureCanvasAgg(fig)
    return fig


def check_suffix(path, field: str = "--output") -> str:
    """The image type of ``path`` (".png", ".svg" or ".pdf"), or ``InputError(field, ...)``."""
    from pathlib import Path

    suffix = Path(path).suffix
    if suffix.lower() not in _METADATA:
        shown = f"{suffix!r}" if suffix else f"none ({str(path)!r} has no suffix)"
        raise InputError(field, f"unsupported image type {shown}; use .png, .svg or .pdf")
    return suffix.lower()


def save_figure(fig: Figure, path, dpi: float | None = None) -> None:
    """Write ``fig`` to ``path`` (.png, .svg or .pdf) deterministically."""
    suffix = check_suffix(path)
    with mpl.rc_context(STYLE):
        fig.savefig(path, dpi=dpi or STYLE["savefig.dpi"], metadata=_METADATA[suffix])


# ---------------------------------------------------------------- whole figures
def parse_selections(items: Sequence[str]) -> dict[str, float]:
    """``["beta=-1", "sigma=0.3"]`` -> ``{"beta": -1.0, "sigma": 0.3}``."""
    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError("--sel", f"expected AXIS=VALUE, got {item!r}")
        if name in out:
            raise InputError("--sel", f"{name} is given twice; fix each axis once")
        try:
            out[name] = float(value)
        except ValueError:
            raise InputError("--sel", f"{name}: expected a number, got {value!r}") from None
    return out


def _fixed_text(obj, title: str = "") -> list[str]:
    """The fixed values of ``obj`` (["$\\mu_0$ = 0.7", ...]), but those ``title`` already
    gives as ``name = value`` (a scene's title "..., mu0 = 0.7")."""
    parts = []
    for name, coord in obj.coords.items():
        if coord.ndim == 0 and (name in SYMBOLS or name in DIMENSIONAL) and re.search(
                rf"(?<![\w.]){re.escape(name)} = {re.escape(f'{float(coord.values):.4g}')}(?!\w|\.\d)", title):
            continue
        if coord.ndim == 0 and name in SYMBOLS:
            parts.append(f"${SYMBOLS[name]}$ = {float(coord.values):.4g}")
        elif coord.ndim == 0 and name in DIMENSIONAL:  # a design's physical parameter
            units = DIMENSIONAL[name].units
            parts.append(f"${DESIGN_SYMBOLS[name]}$ = {float(coord.values):.4g}"
                         + (f" {units_text(units)}" if units != "1" else ""))
    return parts


def plottable_variables(ds: xr.Dataset) -> list[str]:
    """What ``--var`` can draw from this file: the vocabulary's outputs first, then the
    file's other numeric variables without a root dimension, in file order."""
    own = [str(v) for v in ds.data_vars
           if ds[v].ndim >= 1 and "root" not in ds[v].dims and np.issubdtype(ds[v].dtype, np.number)]
    return [v for v in PLOTTABLE if v in own] + [v for v in own if v not in PLOTTABLE]


def default_variable(ds: xr.Dataset) -> str:
    """What ``plot`` draws without ``--var``: the regime, or in a file without one (a sweep
    of other outputs, a nonlinear atlas) the first of :func:`plottable_variables` (the
    explorer's first map too)."""
    names = plottable_variables(ds)
    return "regime" if "regime" in names or not names else names[0]


def _selectable(ds, name: str):
    """The 1-D coordinate ``--sel NAME`` picks along: a swept axis or a coordinate along one."""
    if name in ds.dims and name in ds.coords and name != "root":
        return ds[name]
    coord = ds.coords.get(name)
    if coord is not None and coord.ndim == 1:
        return coord
    axes = [str(d) for d in ds.dims if d != "root"]
    raise InputError("--sel", f"{name!r} is not a swept axis; axes: {', '.join(axes)}")


def snap_selections(ds, sel: Mapping[str, float]) -> tuple[dict[str, float], list[str]]:
    """Each ``--sel`` value moved to its grid value, and a note for each that was between points.

    A value outside the coordinate's range is ``InputError("--sel", ...)``: the grid
    says nothing there.  The nearest grid value is taken otherwise; the notes say which.
    """
    exact: dict[str, float] = {}
    notes = []
    for name, value in sel.items():
        coord = _selectable(ds, name)
        if not np.isfinite(value):
            raise InputError("--sel", f"{name}: value must be finite")
        v = np.asarray(coord.values, dtype=float)
        finite = v[np.isfinite(v)]
        if finite.size == 0:
            raise InputError("--sel", f"{name!r} has no finite values to select from")
        lo, hi = float(finite.min()), float(finite.max())
        slack = 1e-9 * max(abs(lo), abs(hi), hi - lo)
        if not lo - slack <= value <= hi + slack:
            raise InputError("--sel", f"{name}={value:g} is outside the grid's range {lo:g} to {hi:g}")
        took = float(finite[np.argmin(np.abs(finite - value))])
        exact[name] = took
        if abs(took - value) > slack:
            notes.append(f"--sel {name}={value:g}: between grid values, took the nearest, {name} = {took:.6g}")
    return exact, notes


def data_array(ds, var: str):
    """``ds[var]`` with its coordinates: xarray's DataArray, or for a file read through
    netCDF4 alone (:class:`sprag_atlas.store.plain.PlainDataset`) a :class:`.labelled.LabelledArray`."""
    from ..store.plain import PlainDataset

    if isinstance(ds, PlainDataset):
        from .labelled import from_plain

        return from_plain(ds, var)
    return ds[var]


def _new_array(like, values, dims, attrs):
    """A coordinate array of the kind of ``like`` (xarray's, or a :class:`.labelled.LabelledArray`)."""
    from .labelled import LabelledArray

    if isinstance(like, LabelledArray):
        return LabelledArray(values, dims=dims, attrs=attrs)
    import xarray as xr

    return xr.DataArray(values, dims=dims, attrs=attrs)


def select(ds: xr.Dataset, var: str, sel: Mapping[str, float]) -> xr.DataArray:
    """The variable with ``sel`` applied (nearest grid value); clear errors for bad input."""
    if var not in ds.data_vars:
        allowed = ", ".join(plottable_variables(ds)) or "none"
        raise InputError("--var", f"{var!r} is not in the file; available: {allowed}")
    da = data_array(ds, var)
    exact, _ = snap_selections(ds, sel)
    for name, value in exact.items():
        coord = _selectable(da, name)
        idx = int(np.flatnonzero(np.asarray(coord.values, dtype=float) == value)[0])
        da = da.isel({coord.dims[0]: idx})
    if "root" in da.dims:
        raise InputError("--var", f"{var!r} has a root dimension; plot {PLOTTABLE_TEXT}")
    return da


def _derived_companion(da: xr.DataArray, name: str, flag: str):
    """theta of an eps axis (or eps of a theta axis) at the slice's one mu0 (Eq. 12), or None."""
    from ..models.geometry import COMPANION, companion_axis

    geom = COMPANION.get(name)
    if geom is None or geom not in da.dims:
        return None
    if "mu0" not in da.coords or da["mu0"].ndim != 0:
        raise InputError(flag, f"{name!r} varies with mu0 too on this grid; fix mu0 with --sel mu0=VALUE")
    _, dim, values = companion_axis({geom: da[geom].values}, {"mu0": float(da["mu0"])})
    return _new_array(da, values, (dim,), {"units": "degree" if name == "theta" else "1"})


def with_axes(da: xr.DataArray, named: Mapping[str, str | None]) -> xr.DataArray:
    """``da`` drawn along the coordinates ``named`` ({flag: name}) asks for, e.g. theta on an eps grid.

    A coordinate along a swept axis (the file's own, or the other geometry axis derived
    through :mod:`sprag_atlas.models.geometry`) replaces that axis, sorted ascending;
    its non-finite values (eps at theta = 90 deg exactly) are left out.
    """
    for flag, name in named.items():
        if name is None or name in da.dims:
            continue
        coord = da.coords.get(name)
        if coord is None or coord.ndim != 1:
            coord = _derived_companion(da, name, flag)
        if coord is None or coord.dims[0] not in da.dims:
            continue  # choose_axes names the axes there are
        da = da.assign_coords({name: coord}).swap_dims({coord.dims[0]: name})
        keep = np.flatnonzero(np.isfinite(da[name].values))
        order = keep[np.argsort(da[name].values[keep], kind="stable")]
        da = _with_gaps(da.isel({name: order}), name, order, str(coord.dims[0]))
    return da


#: the coordinate attribute holding explicit cell edges (where a mapped axis has gaps)
CELL_EDGES = "cell_edges"
#: ... the indices of its gap cells, and the grid axis whose range leaves them out
GAP_CELLS, GAP_OF = "gap_cells", "gap_of"
#: how a gap cell (nothing computed there) is drawn over the map: hatched, and named in the legend
GAP_STYLE = dict(facecolor="#FFFFFF", edgecolor="#BBBBBB", hatch="xx", lw=0.0)


def gap_label(axis: str) -> str:
    """The legend's words for the gap cells of a map drawn along another axis than ``axis``."""
    return f"not on the grid (outside its ${SYMBOLS.get(axis, axis)}$ range)"


def _with_gaps(da: xr.DataArray, name: str, order: np.ndarray, grid_axis: str = "") -> xr.DataArray:
    """Empty (NaN) cells where neighbours along ``name`` were not neighbours on the grid.

    theta of an eps grid that spans eps = 1 jumps from below 90 deg to above (eps > 1 is
    theta > 90): nothing was computed in between, so the mapped axis gets a NaN cell
    there, and explicit cell edges (``attrs[CELL_EDGES]``: midpoints, and half the
    neighbouring spacing on each side of a gap) so that no cell is drawn across it.
    """
    breaks = np.flatnonzero(np.abs(np.diff(order)) != 1)
    c = np.asarray(da[name].values, dtype=float)
    if breaks.size == 0 or c.size < 3:
        return da
    edges = [1.5 * c[0] - 0.5 * c[1]]
    centres = [c[0]]
    gaps: list[int] = []
    for i in range(1, c.size):
        left = c[i - 1] - c[i - 2] if i >= 2 else c[i] - c[i - 1]
        right = c[i + 1] - c[i] if i + 1 < c.size else c[i] - c[i - 1]
        if i - 1 in breaks:  # a gap between c[i-1] and c[i]: its own empty cell
            edges += [c[i - 1] + 0.5 * left, c[i] - 0.5 * right]
            gaps.append(len(centres))
            centres.append(0.5 * (c[i - 1] + c[i]))
        else:
            edges.append(0.5 * (c[i - 1] + c[i]))
        centres.append(c[i])
    edges.append(1.5 * c[-1] - 0.5 * c[-2])
    out = da.reindex({name: np.array(centres)})  # NaN in the gap cells
    out[name].attrs.update(da[name].attrs)
    out[name].attrs[CELL_EDGES] = np.array(edges)
    out[name].attrs[GAP_CELLS] = np.array(gaps, dtype=int)
    out[name].attrs[GAP_OF] = grid_axis
    return out


def gap_cells(da: xr.DataArray) -> dict[str, np.ndarray]:
    """{axis: indices of its gap cells} of a DataArray from :func:`with_axes`."""
    return {str(n): np.asarray(da[n].attrs[GAP_CELLS]) for n in da.dims
            if n in da.coords and len(da[n].attrs.get(GAP_CELLS, ())) > 0}


def _draw_gaps(ax: Axes, da: xr.DataArray, x: str, y: str) -> None:
    """Hatch the gap cells of a mapped axis (nothing was computed there)."""
    for axis, span in ((x, ax.axvspan), (y, ax.axhspan)):
        edges = da[axis].attrs.get(CELL_EDGES)
        for i in da[axis].attrs.get(GAP_CELLS, ()):
            span(edges[i], edges[i + 1], zorder=1.5, **GAP_STYLE)


def choose_axes(da: xr.DataArray, x: str | None, y: str | None, facet: str | None):
    """Pick x, y and facet among the DataArray's dims (in file order), validating choices."""
    dims = [str(d) for d in da.dims if da.sizes[d] > 1]
    for flag, name in (("--x", x), ("--y", y), ("--facet", facet)):
        if name is not None and name not in dims:
            raise InputError(flag, f"{name!r} is not a swept axis with more than one value; axes: {', '.join(dims) or 'none'}")
    chosen = [n for n in (x, y, facet) if n is not None]
    if len(set(chosen)) != len(chosen):
        raise InputError("--x", "x, y and facet must be different axes")
    free = [d for d in dims if d not in chosen]
    if x is None and free:
        x = free.pop(0)
    if y is None and free and len(dims) >= 2:
        y = free.pop(0)
    if facet is None and free:
        facet = free.pop(0)
    if free:
        raise InputError("--sel", f"too many swept axes; fix {', '.join(free)} with --sel AXIS=VALUE")
    if x is None and not [d for d in da.dims if d != "root"]:
        raise InputError("file", "the file holds one point (no swept axis): nothing to map; info and export "
                         "show its values")
    if x is None:
        raise InputError("--x", "the selection has no swept axis left to plot")
    return x, y, facet


def plot_dataset(
    ds: xr.Dataset,
    var: str = "regime",
    sel: Mapping[str, float] | None = None,
    x: str | None = None,
    y: str | None = None,
    facet: str | None = None,
    fig: Figure | None = None,
    max_facets: int = 12,
    overlays: bool = True,
    overlay=None,
) -> Figure:
    """Draw one variable of an atlas Dataset: a map, a line, or facets of either.

    ``overlays`` draws the gallery's closed-form curves where they apply to the slice
    (:mod:`sprag_atlas.plot.overlays`); ``overlay(ax, panel, x, y)`` draws more over each
    map panel and returns its legend entries (traced boundaries: :mod:`sprag_atlas.plot.traced`).
    """
    with mpl.rc_context(STYLE):
        return _plot_dataset(ds, var, sel, x, y, facet, fig, max_facets, overlays, overlay)


#: flag colours by meaning (Okabe-Ito), for int8 flag variables other than regime;
#: meanings not listed take the palette's colours in order
FLAG_COLORS: dict[str, str] = {
    "no_steady_sliding": REGIME_COLORS[0],
    "stable": "#0072B2",
    "marginal": REGIME_COLORS[5],
    "divergence": "#D55E00",
    "mode_coupling": "#CC79A7",
    "negative_damping": "#E69F00",
    "damping_destabilised": "#F0E442",
    "well_conditioned": "#56B4E9",
    "ill_conditioned": "#D55E00",
}
_PALETTE = ("#56B4E9", "#E69F00", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7", "#000000")


def is_flag(da: xr.DataArray) -> bool:
    """An integer variable with CF ``flag_values`` and ``flag_meanings`` (drawn as categories)."""
    return np.issubdtype(da.dtype, np.integer) and "flag_values" in da.attrs and "flag_meanings" in da.attrs


def check_codes(da: xr.DataArray) -> None:
    """InputError("file", ...) if the slice drawn holds a code outside its flag_values
    (the slice is read once, here: nothing else of the file is)."""
    check_flag_codes(da.values, da.name, np.atleast_1d(da.attrs.get("flag_values", np.arange(len(REGIME_NAMES)))))


def check_drawn(ds: xr.Dataset, da: xr.DataArray) -> None:
    """InputError("file", ...) if the slice drawn holds what its file's schema forbids
    (a code outside its flag_values, an infinity: :func:`sprag_atlas.store.validate.check_data`);
    the slice is read here, nothing else of the file is."""
    from ..store.validate import check_data, kind_of

    if da.name == "regime" or is_flag(da):
        check_codes(da)
    check_data(da.values, str(da.name), kind_of(ds) or "atlas", ds.encoding.get("source", "the atlas"))


def flag_categories(da: xr.DataArray, model: str, paper_cases: bool = True) -> tuple[dict[int, str], dict[int, str]]:
    """(colours, legend labels) by code: the regime palette and the paper's cases for
    ``regime``, :data:`FLAG_COLORS` and the meanings' words for any other flag variable."""
    if da.name == "regime":
        codes = range(len(REGIME_NAMES))
        return dict(REGIME_COLORS), {c: regime_label(c, model, paper_cases) for c in codes}
    values = [int(v) for v in np.atleast_1d(da.attrs["flag_values"])]
    meanings = str(da.attrs["flag_meanings"]).split()
    colors, labels = {}, {}
    for i, (v, m) in enumerate(zip(values, meanings)):
        colors[v] = FLAG_COLORS.get(m, _PALETTE[i % len(_PALETTE)])
        labels[v] = m.replace("_", " ")
    return colors, labels


def _flag_cmap(colors: Mapping[int, str]):
    codes = sorted(colors)
    cmap = mcolors.ListedColormap([colors[c] for c in codes])
    edges = np.concatenate([[codes[0] - 0.5], 0.5 * (np.array(codes[1:]) + np.array(codes[:-1])), [codes[-1] + 0.5]])
    return cmap, mcolors.BoundaryNorm(edges, cmap.N)


def _two_dof_paper_cases(da: xr.DataArray) -> bool:
    """The paper's 2-DOF Cases (undamped, beta = 0) name the regimes only where beta = 0."""
    return "beta" not in da.coords or bool(np.all(np.asarray(da["beta"].values) == 0.0))


#: what the default title calls each model (the vocabulary's display names)
MODEL_TEXT = {m.name: m.display for m in MODELS.values()}


#: what a default title calls a variable (else its name in words)
TITLE_WORDS = {"regime": "regimes", "stability": "stability verdict", "growth_rate_per_s": "growth rate [1/s]",
               "frequency_hz": "frequency [Hz]", "normal_force": "normal force [N]", "normal_force_ratio": "$N/L$"}


def plot_title(ds: xr.Dataset, da: xr.DataArray, var: str, model: str, width: int) -> str:
    """The scene's title, or "2-DOF regimes" for a generic one, with the fixed values,
    in lines of at most ``width`` characters (a fixed value is never split)."""
    title = str(ds.attrs.get("title", ""))
    if not title or title.startswith("sprag-atlas "):  # the default of an untitled sweep
        title = f"{MODEL_TEXT.get(model, model)} {TITLE_WORDS.get(var, var.replace('_', ' '))}"
    fixed = _fixed_text(da, title)
    lines = textwrap.wrap(title, width)
    if not fixed:
        return "\n".join(lines)
    if len(lines) == 1 and len(lines[0]) + 2 + len(", ".join(fixed)) <= width:
        return f"{lines[0]}, {', '.join(fixed)}"
    rows, row = [], ""
    for part in fixed:
        if row and len(row) + 2 + len(part) > width:
            rows.append(row + ",")
            row = part
        else:
            row = f"{row}, {part}" if row else part
    return "\n".join(lines + rows + [row])


def fit_suptitle(fig: Figure, make, width: int) -> None:
    """``fig.suptitle(make(width))``, narrowed until it fits the canvas's width."""
    renderer = fig.canvas.get_renderer()
    while True:
        text = fig.suptitle(make(width), fontsize="medium")
        if text.get_window_extent(renderer).width <= 0.96 * fig.bbox.width or width <= 20:
            return
        width = int(width * 0.85)


def _layout(da, var, categorical, x, y, facet, y_given):
    """(y, facet, hue): a short second axis reads better as panels (categories) or lines."""
    hue = None
    if y is not None and not y_given and da.sizes[y] <= SHORT_AXIS:
        if categorical and facet is None:
            facet, y = y, None
        elif not categorical:
            hue, y = y, None
    return y, facet, hue


def _new_figure_for(npanels, y, categorical, hue, strip):
    ncols = min(npanels, 4)
    nrows = int(np.ceil(npanels / ncols))
    return new_figure(
        width=4.6 * ncols + (2.6 if (y or categorical or hue) else 0.8),
        height=(1.6 if strip else 3.7) * nrows + (1.0 if strip else 0.8),
    ), nrows, ncols


def _draw_panel(ax, sub, var, x, y, hue, categorical, colors, norm):
    """One panel: a strip, a line (or lines), or a map; returns a colour mappable or None."""
    if y is None:
        if categorical:
            regime_strip(ax, sub, x, colors)
        elif hue is None:
            line_plot(ax, sub, x, color=CURVE_COLORS[0])
        else:
            for i in range(sub.sizes[hue]):
                line = sub.isel({hue: i})
                label = f"${SYMBOLS.get(hue, hue)}$ = {float(line[hue]):.4g}"
                line_plot(ax, line, x, color=CURVE_COLORS[i % len(CURVE_COLORS)], label=label)
        return None
    if categorical:
        regime_map(ax, sub, x, y, colors)
        return None
    return continuous_map(ax, sub, x, y, var, norm=norm)


def _plot_dataset(ds, var, sel, x, y, facet, fig, max_facets, overlays, overlay=None):
    da = select(ds, var, sel or {})
    # drop length-1 dims so they show as fixed values
    da = with_axes(da.squeeze(drop=False), {"--x": x, "--y": y, "--facet": facet})
    categorical = var == "regime" or is_flag(da)
    check_drawn(ds, da)
    y_given = y is not None
    x, y, facet = choose_axes(da, x, y, facet)
    y, facet, hue = _layout(da, var, categorical, x, y, facet, y_given)
    model = model_of(ds)
    colors, labels = flag_categories(da, model, _two_dof_paper_cases(da)) if categorical else ({}, {})
    panels = [None] if facet is None else list(range(da.sizes[facet]))
    if len(panels) > max_facets:
        raise InputError("--facet", f"{facet} has {len(panels)} values; at most {max_facets} panels (use --sel)")
    if fig is None:
        fig, nrows, ncols = _new_figure_for(len(panels), y, categorical, hue, y is None and categorical)
    else:
        ncols = min(len(panels), 4)
        nrows = int(np.ceil(len(panels) / ncols))
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    mappable, curves = None, {}
    norm = None if categorical else continuous_limits(var, da.values)[0]
    for ax, p in zip(axes.flat, panels):
        sub = da if p is None else da.isel({facet: p})
        mappable = _draw_panel(ax, sub, var, x, y, hue, categorical, colors, norm) or mappable
        if overlays:
            curves.update(draw_overlays(ax, sub, model, x, y))
        if overlay is not None and y is not None:
            curves.update(overlay(ax, sub, x, y) or {})
        if p is not None:
            ax.set_title(f"${SYMBOLS.get(facet, facet)}$ = {float(sub[facet]):.4g}", fontsize="medium")
        if not ax.get_subplotspec().is_last_row():
            ax.set_xlabel("")
        if not ax.get_subplotspec().is_first_col():
            ax.set_ylabel("")
    # wrap to the figure's width (about 11 characters per inch at this size), narrower if need be
    fit_suptitle(fig, lambda w: plot_title(ds, da, var, model, w), max(30, int(11 * fig.get_figwidth())))
    _legends(fig, axes, da, var, categorical, colors, labels, hue, curves, mappable)
    return fig


def _legends(fig, axes, da, var, categorical, colors, labels, hue, curves, mappable):
    from matplotlib.lines import Line2D

    curve_handles = [Line2D([], [], label=label, **style) for label, style in curves.items()]
    gaps = gap_cells(da)
    values = np.asarray(da.drop_isel(gaps).values if gaps else da.values, dtype=float)
    if mappable is not None and np.isnan(values).any():
        # the grey of a continuous map's empty cells, said in words (a nonlinear run's: no cycle)
        curve_handles.append(mpatches.Patch(facecolor=REGIME_COLORS[0], edgecolor="none",
                                            label="no value" if var in NONLINEAR_OUTPUTS else "no steady sliding"))
    for axis in gaps:
        curve_handles.append(mpatches.Patch(**GAP_STYLE, label=gap_label(da[axis].attrs.get(GAP_OF, axis))))
    if categorical:
        codes = np.unique(values[np.isfinite(values)]).astype(int) if da.size else []
        patches = [mpatches.Patch(facecolor=colors[int(c)], edgecolor="none", label=labels[int(c)])
                   for c in sorted({int(c) for c in codes}) if int(c) in colors]
        fig.legend(handles=patches + curve_handles, loc="outside right center", fontsize="small")
        return
    if hue is not None:
        fig.legend(handles=axes.flat[0].get_lines()[:da.sizes[hue]] + curve_handles,
                   loc="outside right center", fontsize="small")
    elif curve_handles:  # below the panels: never over the data
        fig.legend(handles=curve_handles, loc="outside lower center", fontsize="small",
                   ncols=min(3, len(curve_handles)))
    if mappable is not None:
        _, _, extend = continuous_limits(var, da.values)
        colorbar(fig, mappable, axes, variable_label(var, da), extend)
