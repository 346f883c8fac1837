"""The explorer: one standalone HTML page of an atlas (``sprag-atlas explore``).

A Bokeh page (resources inlined: it works offline, without a server) with the map of
the regime or of any variable over two swept axes, a selector for every other swept
axis and for the variable, a readout of every variable at the cell under the pointer
(the regime and the verdict in words, growth rate, frequency, damping ratio, ... in
the file's units; also as a tooltip), and the traced boundaries of a ``boundaries``
file drawn over the slice they were traced at.

The page carries the whole cube: every variable's values (float64) and colours (an
index into its palette: the maps' own, :mod:`sprag_atlas.plot.maps`), so that the
selectors only copy a slice in the browser.  Files of more than :data:`MAX_VALUES`
values are refused.
"""

from __future__ import annotations

import html
import json
from dataclasses import dataclass

import matplotlib as mpl
import matplotlib.colors as mcolors
import numpy as np
import xarray as xr

from ..errors import InputError
from . import maps

#: the most values (cells x variables) a page carries (about 8 bytes each, twice: value and colour)
MAX_VALUES = 4_000_000
#: colours of a continuous variable's palette (index 256: its empty-cell colour)
SHADES = 256
#: the verdicts in words: "unstable by <mechanism>" for the unstable ones
VERDICT_WORDS = {"stable": "stable", "marginal": "marginal", "no_steady_sliding": "no steady sliding",
                 "divergence": "unstable by divergence", "mode_coupling": "unstable by mode coupling",
                 "negative_damping": "unstable by negative damping",
                 "damping_destabilised": "unstable by damping destabilisation"}


@dataclass(frozen=True)
class Variable:
    """One variable of the page: its words, its values over the cube, their colours."""

    name: str
    label: str
    units: str
    values: np.ndarray  # float64, the cube flattened (others..., y, x)
    colors: np.ndarray  # uint16 index into palette
    palette: list[str]
    words: dict[int, str] | None  # a flag's words by code
    legend: str  # HTML


#: the y axis of a file that sweeps one axis: one row of cells
ROW = "row"


def _slice_axes(ds: xr.Dataset, x: str | None, y: str | None) -> tuple[str, str, list[str]]:
    """The map's axes and the others (each a selector), from the file's swept axes."""
    first = next(iter(v for v in ("regime", *ds.data_vars) if v in ds.data_vars))
    dims = [str(d) for d in ds[first].dims if d != "root" and ds.sizes[d] > 1]
    for flag, name in (("--x", x), ("--y", y)):
        if name is not None and name not in dims:
            raise InputError(flag, f"{name!r} is not a swept axis with more than one value; axes: {', '.join(dims)}")
    if not dims:
        raise InputError("file", "explore draws maps over swept axes; this file sweeps none")
    if len(dims) == 1:  # one row of cells
        if y is not None:
            raise InputError("--y", f"the file sweeps one axis, {dims[0]}")
        return dims[0], ROW, []
    x = x or next(d for d in dims if d != y)
    y = y or next(d for d in dims if d != x)
    if x == y:
        raise InputError("--x", "x and y must be different axes")
    return x, y, [d for d in dims if d not in (x, y)]


def _variables(ds: xr.Dataset, order: list[str], model: str) -> list[Variable]:
    names = maps.plottable_variables(ds)
    cells = int(np.prod([ds.sizes[d] for d in order]))
    if cells * len(names) > MAX_VALUES:
        raise InputError("file", f"{cells} cells x {len(names)} variables is more than the explorer carries "
                         f"({MAX_VALUES} values); sweep a coarser grid or fewer outputs")
    return [_variable(ds[n].transpose(*order, missing_dims="ignore"), n, order, model) for n in names]


def _variable(da: xr.DataArray, name: str, order: list[str], model: str) -> Variable:
    da = da.expand_dims([d for d in order if d not in da.dims]).transpose(*order)
    values = np.asarray(da.values, dtype=np.float64).ravel()
    units = maps.units_text(str(da.attrs.get("units", ""))) if da.attrs.get("units") not in (None, "1") else ""
    if name == "regime" or maps.is_flag(da):
        colors, labels = maps.flag_categories(da, model, maps._two_dof_paper_cases(da))
        words = dict(labels)
        if name == "stability":
            meanings = str(da.attrs["flag_meanings"]).split()
            words = {int(v): VERDICT_WORDS.get(m, m.replace("_", " "))
                     for v, m in zip(np.atleast_1d(da.attrs["flag_values"]), meanings)}
        codes = sorted(colors)
        index = {c: i for i, c in enumerate(codes)}
        idx = np.array([index.get(int(v), len(codes)) if np.isfinite(v) else len(codes) for v in values], np.uint16)
        palette = [mcolors.to_hex(colors[c]) for c in codes] + ["#ffffff"]
        present = sorted({int(v) for v in values[np.isfinite(values)]})
        legend = "".join(f'<span style="{SWATCH}background:{mcolors.to_hex(colors[c])}"></span>'
                         f"{html.escape(words.get(c, str(c)))} " for c in present if c in colors)
        return Variable(name, _plain(maps.variable_label(name, da)), units, values, idx, palette, words, legend)
    norm, cmap, _ = maps.continuous_limits(name, values)
    cmap = mpl.colormaps[cmap] if isinstance(cmap, str) else cmap
    data = np.where(values > 0, values, np.nan) if name == "normal_force_ratio" else values
    with np.errstate(invalid="ignore"):
        scaled = np.clip(np.asarray(norm(data), dtype=float), 0.0, 1.0)
    finite = np.isfinite(scaled)
    shade = np.minimum((np.where(finite, scaled, 0.0) * SHADES).astype(int), SHADES - 1)
    idx = np.where(finite, shade, SHADES).astype(np.uint16)
    palette = [mcolors.to_hex(cmap(i / (SHADES - 1))) for i in range(SHADES)] + [maps.REGIME_COLORS[0]]
    return Variable(name, _plain(maps.variable_label(name, da)), units, values, idx, palette, None,
                    _colour_legend(norm, cmap, units))


#: mathtext commands as the page writes them (a Div and an axis label show plain text)
TEX = {r"\varepsilon": "ε", r"\lambda": "λ", r"\theta": "θ", r"\sigma": "σ", r"\gamma": "γ", r"\beta": "β",
       r"\alpha": "α", r"\mu": "μ", r"\tau": "τ", r"\delta": "δ", r"\zeta": "ζ", r"\tan": "tan", r"\,": " ",
       r"\infty": "∞", r"\to": "→", r"\mathrm": "", "-Re": "−Re"}


def _plain(label: str) -> str:
    """A mathtext label as plain text for the page: the symbols in Unicode, no markup."""
    out = label.replace("$", "")
    for tex, text in TEX.items():
        out = out.replace(tex, text)
    out = out.replace("_o", "ₒ").replace("_0", "₀").replace("_2", "₂").replace("_c", "c").replace("_s", "s")
    return out.replace("{", "").replace("}", "").replace("\\", "")


def _colour_legend(norm, cmap, units: str) -> str:
    """A colour scale in HTML: a gradient and five values along it."""
    stops = ", ".join(mcolors.to_hex(cmap(t)) for t in np.linspace(0, 1, 11))
    ticks = [float(norm.inverse(t)) for t in np.linspace(0, 1, 5)]
    labels = "".join(f"<span>{v:.3g}</span>" for v in ticks)
    return (f'<div style="{SCALE}background:linear-gradient(to right, {stops})"></div>'
            f'<div style="{TICKS}">{labels}</div>' + (f"<div>[{html.escape(units)}]</div>" if units else ""))


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    if len(values) == 1:
        return np.array([0.0, 1.0])
    v = np.log10(values) if log else np.asarray(values, dtype=float)
    mid = 0.5 * (v[1:] + v[:-1])
    e = np.concatenate([[1.5 * v[0] - 0.5 * v[1]], mid, [1.5 * v[-1] - 0.5 * v[-2]]])
    return 10.0 ** e if log else e


# ------------------------------------------------------------------ the page
#: copies the chosen slice of the chosen variable into the map's cells (selectors' callback)
UPDATE_JS = """
const n = meta.nx * meta.ny;
let s = 0;
for (let k = 0; k < selects.length; k++) {
  s = s * meta.sizes[k] + meta.values[k].indexOf(selects[k].value);
}
const off = s * n, v = variable.value, pal = meta.palettes[v];
const colour = cube.data['c_' + v], data = cells.data;
const fresh = {left: data.left, right: data.right, bottom: data.bottom, top: data.top, color: new Array(n)};
for (let i = 0; i < n; i++) { fresh.color[i] = pal[colour[off + i]]; }
for (const name of meta.names) {
  const vals = cube.data['v_' + name], words = meta.words[name], units = meta.units[name];
  const col = new Array(n);
  for (let i = 0; i < n; i++) { col[i] = describe(vals[off + i], words, units); }
  fresh['t_' + name] = col;
}
cells.data = fresh;
legend.text = meta.legends[v];
heading.text = meta.heading + ' ' + meta.labels[v] + selects.map(
  (sel, k) => ', ' + meta.axes[k] + ' = ' + sel.value).join('');
for (const [src, all] of [[lines, curves], [dashed, levels]]) {
  const keep = all.filter(c => c.at.every((v, k) => v === null ||
      Math.abs(v - Number(selects[k].value)) <= 1e-9 * Math.max(1, Math.abs(v))));
  src.data = {xs: keep.map(c => c.xs), ys: keep.map(c => c.ys)};
}
"""
#: a value in words: a flag's meaning, else the number and its units; none where empty
DESCRIBE_JS = """
function describe(x, words, units) {
  if (x === null || Number.isNaN(x)) { return words ? 'none' : 'no value'; }
  if (words) { return words[String(Math.round(x))] || String(x); }
  return Number(x).toPrecision(6).replace(/\\.?0+(e|$)/, '$1') + (units ? ' ' + units : '');
}
"""
#: the readout under the map: every variable at the cell under the pointer
READOUT_JS = """
function find(edges, v) {
  if (!(v >= edges[0] && v <= edges[edges.length - 1])) { return -1; }
  let lo = 0, hi = edges.length - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (edges[mid] <= v) { lo = mid; } else { hi = mid; } }
  return lo;
}
const i = find(meta.xedges, cb_obj.x), j = find(meta.yedges, cb_obj.y);
if (i < 0 || j < 0) { readout.text = meta.outside; return; }
const k = j * meta.nx + i, data = cells.data;
const at = meta.xname + ' = ' + meta.xvalues[i] + (meta.yname ? ', ' + meta.yname + ' = ' + meta.yvalues[j] : '');
readout.text = '<b>' + at + '</b><br>' + meta.names.map(
  name => meta.labels[name] + ': <span class="v" data-var="' + name + '">' + data['t_' + name][k] + '</span>').join('<br>');
"""
#: inline styles of the legends (each Div is its own shadow DOM: no shared style sheet reaches it)
SWATCH = "display:inline-block;width:1em;height:1em;margin:0 0.3em 0 0.8em;vertical-align:middle;border:1px solid #888;"
SCALE = "height:1em;width:24em;border:1px solid #888;"
TICKS = "display:flex;justify-content:space-between;width:24em;"


def _tooltip_text(v: Variable, values: np.ndarray) -> list[str]:
    out = []
    for x in values:
        if not np.isfinite(x):
            out.append("none" if v.words else "no value")
        elif v.words:
            out.append(v.words.get(int(round(x)), str(x)))
        else:
            out.append(f"{x:.6g}" + (f" {v.units}" if v.units else ""))
    return out


def explorer_page(ds: xr.Dataset, *, x: str | None = None, y: str | None = None, boundaries=None,
                  title: str = "") -> str:
    """The explorer of an atlas Dataset as one standalone HTML page (Bokeh, inlined)."""
    from bokeh.embed import file_html
    from bokeh.events import MouseMove
    from bokeh.layouts import column, row
    from bokeh.models import ColumnDataSource, CustomJS, Div, HoverTool, Select
    from bokeh.plotting import figure
    from bokeh.resources import INLINE

    model = maps.model_of(ds)
    x, y, others = _slice_axes(ds, x, y)
    if y == ROW:
        ds = ds.expand_dims({ROW: [0.5]})
    ds = ds.sortby([x, y])
    variables = _variables(ds, others + [y, x], model)
    xs, ys = ds[x].values.astype(float), ds[y].values.astype(float)
    xlog, ylog = maps.is_log_spaced(xs), maps.is_log_spaced(ys)
    xe, ye = _edges(xs, xlog), _edges(ys, ylog)
    nx, ny = xs.size, ys.size
    first = {v.name: v.values[: nx * ny] for v in variables}
    cells = ColumnDataSource({"left": np.tile(xe[:-1], ny), "right": np.tile(xe[1:], ny),
                              "bottom": np.repeat(ye[:-1], nx), "top": np.repeat(ye[1:], nx),
                              "color": [variables[0].palette[c] for c in variables[0].colors[: nx * ny]],
                              **{f"t_{v.name}": _tooltip_text(v, first[v.name]) for v in variables}}, name="cells")
    cube = ColumnDataSource({**{f"v_{v.name}": v.values for v in variables},
                             **{f"c_{v.name}": v.colors for v in variables}}, name="cube")
    p = figure(name="map", width=720, height=480, x_axis_type="log" if xlog else "linear",
               y_axis_type="log" if ylog else "linear", x_range=(xe[0], xe[-1]), y_range=(ye[0], ye[-1]),
               x_axis_label=_plain(maps.AXIS_LABELS.get(x, x)),
               y_axis_label="" if y == ROW else _plain(maps.AXIS_LABELS.get(y, y)),
               tools="pan,wheel_zoom,box_zoom,reset,save")
    quads = p.quad(left="left", right="right", bottom="bottom", top="top", fill_color="color", line_color=None,
                   source=cells)
    p.grid.visible = False  # the cells are the picture
    p.add_tools(HoverTool(renderers=[quads], tooltips=[(v.label, f"@t_{v.name}") for v in variables]))
    lines, dashed, curves, levels = _boundary_sources(boundaries, ds, x, y, others, p)
    selects = [Select(title=_plain(f"${maps.SYMBOLS[o]}$") if o in maps.SYMBOLS else _plain(maps.AXIS_LABELS.get(o, o)),
                      name=f"select_{o}", value=_fmt(ds[o].values[0]),
                      options=[_fmt(v) for v in ds[o].values]) for o in others]
    variable = Select(title="variable", name="variable", value=variables[0].name,
                      options=[(v.name, v.label) for v in variables])
    meta = _meta(ds, variables, x, y, others, xe, ye, title)
    legend = Div(text=variables[0].legend, name="legend")
    heading = Div(text="", name="heading")
    readout = Div(text=meta["outside"], name="readout", width=720)
    args = dict(cells=cells, cube=cube, selects=selects, variable=variable, meta=meta, legend=legend,
                heading=heading, lines=lines, dashed=dashed, curves=curves, levels=levels)
    update = CustomJS(args=args, code=DESCRIBE_JS + UPDATE_JS)
    for widget in [*selects, variable]:
        widget.js_on_change("value", update)
    p.js_on_event(MouseMove, CustomJS(args=dict(cells=cells, meta=meta, readout=readout), code=READOUT_JS))
    heading.text = html.escape(meta["heading"]) + " " + html.escape(variables[0].label) + "".join(
        f", {html.escape(o)} = {s.value}" for o, s in zip(others, selects))
    page = column(Div(text=f"<h2>{html.escape(title or 'sprag-atlas explorer')}</h2>"), heading,
                  row(variable, *selects), p, legend, readout)
    return file_html(page, resources=INLINE, title=title or "sprag-atlas explorer")


def _fmt(v) -> str:
    return f"{float(v):.6g}"


def _meta(ds, variables, x, y, others, xe, ye, title) -> dict:
    fixed = ", ".join(f"{n} = {float(c.values):.6g}" for n, c in ds.coords.items()
                      if c.ndim == 0 and np.issubdtype(c.dtype, np.number))
    return {"nx": int(xe.size - 1), "ny": int(ye.size - 1), "axes": others,
            "sizes": [int(ds.sizes[o]) for o in others], "values": [[_fmt(v) for v in ds[o].values] for o in others],
            "names": [v.name for v in variables], "labels": {v.name: v.label for v in variables},
            "units": {v.name: v.units for v in variables}, "palettes": {v.name: v.palette for v in variables},
            "words": {v.name: ({str(k): w for k, w in v.words.items()} if v.words else None) for v in variables},
            "legends": {v.name: v.legend for v in variables}, "xedges": [float(e) for e in xe],
            "yedges": [float(e) for e in ye], "xname": x, "yname": "" if y == ROW else y,
            "xvalues": [_fmt(v) for v in ds[x].values], "yvalues": [_fmt(v) for v in ds[y].values],
            "heading": f"{maps.MODEL_TEXT.get(maps.model_of(ds), '')} atlas" + (f" ({fixed})" if fixed else "") + ":",
            "outside": "Move the pointer over the map: every variable at that point is shown here."}


def _boundary_sources(path, ds, x: str, y: str, others: list[str], p):
    """The traced curves of a boundaries file (None: none) over the map: the sources of
    the slice shown (solid boundaries, dashed levels) and every curve with its facet
    values along ``others`` (None where the file does not vary that axis)."""
    from bokeh.models import ColumnDataSource

    lines = ColumnDataSource({"xs": [], "ys": []}, name="boundaries")
    dashed = ColumnDataSource({"xs": [], "ys": []}, name="levels")
    p.multi_line("xs", "ys", source=lines, line_color="#000000", line_width=1.5)
    p.multi_line("xs", "ys", source=dashed, line_color="#0072B2", line_width=1.5, line_dash="dashed")
    if path is None:
        return lines, dashed, [], []
    from .traced import read_boundaries
    from ..store.boundaries import traced_fixed

    bds = read_boundaries(path)
    bx, by = bds.attrs["x_axis"], bds.attrs["y_axis"]
    if {bx, by} != {x, y}:
        raise InputError("boundaries", f"{str(path)!r} traces the {bx} x {by} slice; this map is {x} x {y}")
    for name, value in traced_fixed(bds).items():
        if name in ds.coords and ds[name].ndim == 0 and not np.isclose(float(ds[name]), value, rtol=1e-9, atol=0):
            raise InputError("boundaries", f"{str(path)!r} traces at {name} = {value:g}; this file has "
                             f"{name} = {float(ds[name]):g}")
    starts = np.concatenate([[0], np.cumsum(bds["node_count"].values)])
    xs, ys = bds[f"{bx}_node"].values, bds[f"{by}_node"].values
    curves, levels = [], []
    for c in range(bds.sizes["curve"]):
        a, b = starts[c], starts[c + 1]
        px, py = (xs[a:b], ys[a:b]) if x == bx else (ys[a:b], xs[a:b])
        at = [float(bds[o].values[c]) if o in bds and bds[o].dims == ("curve",) else None for o in others]
        entry = {"xs": [float(v) for v in px], "ys": [float(v) for v in py], "at": at}
        (levels if str(bds["level_variable"].values[c]) else curves).append(entry)
    if not curves and not levels:
        raise InputError("boundaries", f"{str(path)!r} holds no curve")
    _show_first(lines, dashed, curves, levels, ds, others)
    return lines, dashed, curves, levels


def _show_first(lines, dashed, curves, levels, ds, others) -> None:
    """The curves of the first slice, as the page opens."""
    first = [float(ds[o].values[0]) for o in others]
    for src, every in ((lines, curves), (dashed, levels)):
        keep = [c for c in every if all(v is None or abs(v - f) <= 1e-9 * max(1.0, abs(v)) for v, f in zip(c["at"], first))]
        src.data = {"xs": [c["xs"] for c in keep], "ys": [c["ys"] for c in keep]}


def write_explorer(atlas_path, out_path, *, x: str | None = None, y: str | None = None, boundaries=None) -> None:
    """Write the explorer page of an atlas file to ``out_path`` (atomically)."""
    from ..outputs import atomic_output
    from ..store import check_atlas, open_atlas

    from ..store.validate import check_data

    ds = open_atlas(atlas_path, check=False)
    try:
        kind = check_atlas(ds, atlas_path)  # the schema, before any use, as every reader
        ds = ds.load()
        for name in maps.plottable_variables(ds):  # and the values the page carries
            check_data(ds[name].values, name, kind, atlas_path)
        page = explorer_page(ds, x=x, y=y, boundaries=boundaries,
                             title=str(ds.attrs.get("title", "")) or str(atlas_path))
    finally:
        ds.close()
    with atomic_output(out_path) as tmp:
        tmp.write_text(page, encoding="utf-8")


def page_json(page: str) -> dict:  # (for tests: the Bokeh document of a page)
    """The Bokeh document embedded in a page, as JSON."""
    start = page.index('<script type="application/json"')
    body = page[page.index(">", start) + 1:page.index("</script>", start)]
    return json.loads(html.unescape(body) if body.strip().startswith("{&") else body)
