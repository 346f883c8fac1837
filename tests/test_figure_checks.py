"""Figures without blemish (issue 29, item 3): every gallery figure and the usual user
plots pass the checks of ``tests/figure_checks.py``, and each check fails on a figure
with the defect it is for (the defects the issue lists, rebuilt here as they were)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.colors as mcolors
import matplotlib.patches as mpatches
import matplotlib.ticker as mticker
import numpy as np
import pytest
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

import figure_checks as fc
from sprag_atlas.plot import maps
from sprag_atlas.plot.gallery import all_figures


def _drawn(monkeypatch, tmp_path, name: str) -> Figure:
    """Figure ``name`` at quality "test", as its recipe saves it."""
    saved = []
    real_savefig = Figure.savefig

    def keep(self, *args, **kwargs):
        saved.append(self)
        return real_savefig(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    all_figures()[name].render(tmp_path / f"{name}.png", "test")
    assert len(saved) == 1
    return saved[0]


@pytest.mark.parametrize("name", sorted(all_figures()))
def test_every_gallery_figure_is_without_blemish(name, monkeypatch, tmp_path):
    fig = _drawn(monkeypatch, tmp_path, name)
    assert fc.blemishes(fig) == []
    legend = [t.get_text() for lg in fig.legends + [a.get_legend() for a in fig.axes if a.get_legend()]
              for t in lg.get_texts()]
    if name == "fig18":  # beta = -0.5 and 0.5: the paper's undamped Cases I_2D-III_2D do not name these
        assert legend and not any("2D" in t for t in legend), legend
    if name == "fig19":  # a title with its fixed values (before: none)
        assert r"$\mu_0$ = 0.7" in fig.get_suptitle() and r"$\sigma$ = 0.3" in fig.get_suptitle()


# ---------------------------------------------------------------- user plots
@pytest.fixture(scope="module")
def design_2d():
    import sprag_atlas

    return sprag_atlas.sweep(model="2d", mu0=0.5, gamma=2, sigma="0.01:2:12", eps="-3:3:19", beta=-0.2,
                             outputs="regime,stability,growth_rate,frequency,damping_ratio")


@pytest.fixture(scope="module")
def pad():
    from sprag_atlas.design import build_design, design_dataset

    return design_dataset(build_design(model="2d", m=0.5, k="log:1e4:1e6:11", k2=2e5, kc=4e5, L=1000, mu0=0.5,
                                       C_mu=-0.01, theta="10:170:21"))


@pytest.mark.parametrize("kwargs", [
    dict(var="regime", x="theta"), dict(var="growth_rate", x="theta"), dict(var="damping_ratio"),
    dict(var="stability"), dict(var="frequency", sel={"sigma": 1.0}),
])
def test_user_plots_of_an_atlas_are_without_blemish(design_2d, kwargs):
    assert fc.blemishes(maps.plot_dataset(design_2d, **kwargs)) == []


@pytest.mark.parametrize("var", ["growth_rate_per_s", "frequency_hz", "normal_force", "regime"])
def test_user_plots_of_a_design_are_without_blemish(pad, var):
    assert fc.blemishes(maps.plot_dataset(pad, var=var)) == []
    # a line: a narrow figure under the design's long list of fixed values
    assert fc.blemishes(maps.plot_dataset(pad.isel(k=3), var=var)) == []


def test_a_theta_map_names_the_cells_its_eps_grid_leaves_out(design_2d):
    # before: a white band between theta(eps = -3) and theta(eps = 3), explained nowhere
    fig = maps.plot_dataset(design_2d, "regime", x="theta")
    texts = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert maps.gap_label("eps") in texts
    hatched = [p for p in fig.axes[0].patches if p.get_hatch() == maps.GAP_STYLE["hatch"]]
    assert len(hatched) == 1
    lo, hi = sorted(hatched[0].get_x() + np.array([0.0, hatched[0].get_width()]))
    theta = design_2d.theta.values
    assert theta[theta < 90].max() <= lo < 90 < hi <= theta[theta > 90].min()


def test_the_damping_ratio_scale_shows_the_percent_that_decide_squeal():
    # before: the scale was fixed at -1 .. 1, so +-0.01 was white beside ratios of order 1
    values = np.array([-0.4, -0.01, 0.0, 0.01, 0.9])
    norm, cmap, _ = maps.continuous_limits("damping_ratio", values)
    assert norm(-0.01) < 0.3 and norm(0.01) > 0.7 and norm(0.0) == pytest.approx(0.5)
    assert cmap == "RdBu"  # unstable (negative) red
    norm, cmap, _ = maps.continuous_limits("growth_rate_per_s", np.array([2.8, 50.0, 110.0]))
    assert not isinstance(cmap, str) and cmap.name == "unstable"  # one sign: no white at zero
    assert norm.vmin > 2.0 and norm.vmax <= 110.0


def test_ticks_of_a_wide_log_axis_are_in_one_notation():
    fmt = maps.TickFormatter()
    assert fmt.format_ticks([1e4, 1e5, 1e6]) == ["$10^{4}$", "$10^{5}$", "$10^{6}$"]
    assert fmt.format_ticks([0.01, 0.1, 1, 10]) == ["0.01", "0.1", "1", "10"]
    assert fmt.format_ticks([2e-5, 1e-4]) == ["$2\\times10^{-5}$", "$10^{-4}$"]


# ---------------------------------------------------------------- each check fails on its defect
def _axes():
    fig = maps.new_figure(5.0, 3.5)
    return fig, fig.subplots()


def _map(ax, values, **kw):
    x, y = np.arange(values.shape[1]), np.arange(values.shape[0])
    return ax.pcolormesh(x, y, values, shading="nearest", **kw)


def test_legend_check_fails_on_an_entry_for_nothing_drawn():
    fig, ax = _axes()  # fig18 before: "regimes meet" without a point
    ax.plot([0, 1], [0, 1], color="k")
    ax.legend(handles=[Line2D([], [], color="k", label="boundary"),
                       Line2D([], [], color="k", ls="none", marker="o", label="regimes meet")])
    assert fc.legend_problems(fig) == ["legend entry 'regimes meet': no such line or marker is drawn in view"]


def test_legend_check_fails_on_unnamed_or_shared_colours():
    fig, ax = _axes()  # fig19 before: "unsettled" and the empty cells in one grey, the empty cells unnamed
    data = np.array([[1.0, np.nan], [2.0, 3.0]])
    _map(ax, data, cmap=mpl_cmap("viridis", bad="#999999"))
    fig.legend(handles=[mpatches.Patch(color="#999999", label="unsettled"),
                        mpatches.Patch(color="#999999", label="no value")])
    problems = fc.legend_problems(fig)
    assert any("look the same" in p for p in problems)
    fig, ax = _axes()
    _map(ax, data, cmap=mpl_cmap("viridis", bad="#999999"))
    assert any("which no legend entry names" in p for p in fc.legend_problems(fig))
    fig, ax = _axes()  # a theta map before: blank cells, explained nowhere
    codes = np.array([[2.0, np.nan], [3.0, 3.0]])
    cmap, norm = maps._regime_cmap()
    _map(ax, codes, cmap=cmap, norm=norm)
    fig.legend(handles=maps.regime_handles([2, 3], "1d"))
    assert fc.legend_problems(fig) == [f"{fc._name(ax)}: empty (NaN) cells are left blank, unexplained"]


def mpl_cmap(name, bad):
    import matplotlib as mpl

    return mpl.colormaps[name].with_extremes(bad=bad)


@pytest.mark.parametrize("text", ["cycle period [tau]", "Eq. 53, alpha = 10 s/m", "alpha -> inf",
                                  "linear |Im(lambda)|/(2 pi)", "steady_sliding", "(mu0, beta, sigma)"])
def test_mathtext_check_fails_on_ascii_symbols(text):
    fig, ax = _axes()  # figs. 14-17 and 19 before
    ax.set_title(text)
    assert len(fc.mathtext_problems(fig)) == 1
    ax.set_title(r"cycle period [$\tau$], $\alpha\to\infty$, stick-slip")
    assert fc.mathtext_problems(fig) == []


def test_colour_limit_check_fails_on_a_scale_not_from_the_data():
    fig, ax = _axes()  # pad.png before: all-positive growth rates on a scale centred on zero
    data = np.linspace(2.8, 110.0, 12).reshape(3, 4)
    _map(ax, data, cmap="RdBu_r", norm=mcolors.Normalize(-110.0, 110.0))
    assert any("diverging" in p for p in fc.colour_limit_problems(fig))
    fig, ax = _axes()  # the damping ratio before: -1 .. 1 for ratios of a few percent
    _map(ax, np.linspace(-0.02, 0.03, 12).reshape(3, 4), cmap="RdBu", norm=mcolors.Normalize(-1.0, 1.0))
    assert any("of the colour scale" in p for p in fc.colour_limit_problems(fig))
    fig, ax = _axes()
    norm, cmap, _ = maps.continuous_limits("growth_rate_per_s", data)
    _map(ax, data, cmap=cmap, norm=norm)
    assert fc.colour_limit_problems(fig) == []


def test_layout_check_fails_on_text_off_the_canvas_over_data_or_over_text():
    fig, ax = _axes()  # "2-DOF frequency hz, m = ..." before: cut off at both ends
    fig.suptitle("2-DOF frequency, " + ", ".join(f"k{i} = {i}e+05 N/m" for i in range(12)))
    assert any("leaves the canvas" in p for p in fc.layout_problems(fig))
    fig, ax = _axes()  # fig13 before: the mu* label over a locus
    ax.plot([0, 2], [1.44, 1.44], color="C1")
    ax.set_ylim(0, 1.5)
    ax.annotate(r"$\mu^*$ = 1.130", (1.0, 1.5), xytext=(4, -12), textcoords="offset points")
    assert any("lies over a drawn line" in p for p in fc.layout_problems(fig))
    fig, ax = _axes()  # fig17 before: a legend over the dotted Case II | V line
    ax.axvline(0.2, ls=":", color="k", label="boundary")
    ax.set_xlim(0, 1)
    ax.legend(loc="upper left")
    assert any("lies over a drawn line" in p for p in fc.layout_problems(fig))
    fig, ax = _axes()
    ax.text(0.5, 0.5, "one", transform=ax.transAxes)
    ax.text(0.5, 0.5, "two", transform=ax.transAxes)
    assert any("overlaps" in p for p in fc.layout_problems(fig))


def test_layout_check_fails_on_ticks_in_two_notations():
    fig, ax = _axes()  # a k = 1e4 .. 1e6 axis before: 10000, 100000, 1e+06
    ax.plot([1e4, 1e6], [0, 1])
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(mticker.FuncFormatter(lambda v, _: f"{v:g}"))
    assert any("mix notations" in p for p in fc.layout_problems(fig))
    ax.xaxis.set_major_formatter(maps.TickFormatter())
    assert fc.layout_problems(fig) == []


def test_a_clean_figure_passes():
    fig, ax = _axes()
    ax.plot([0, 1], [0, 1], color="k", label="a line")
    ax.set_xlabel(r"$\varepsilon$")
    fig.legend(loc="outside right center")
    assert fc.blemishes(fig) == []


def test_the_checks_read_xarray_figures_too():
    da = xr.DataArray(np.arange(12.0).reshape(3, 4), dims=("sigma", "eps"),
                      coords={"sigma": [0.1, 0.2, 0.3], "eps": [0.0, 1.0, 2.0, 3.0], "mu0": 0.7}, name="frequency")
    ds = da.to_dataset().assign_attrs(model="1d")
    assert fc.blemishes(maps.plot_dataset(ds, "frequency", x="eps", y="sigma")) == []
