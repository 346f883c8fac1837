"""Issue 12, parts 3 and 5: either geometry axis, and ``plot`` as good as the gallery.

The other geometry axis as a coordinate (:func:`geometry.companion_axis`, the store),
``plot --x theta`` / ``--x eps`` on either file, the closed-form overlays of the
figures on user maps (:mod:`sprag_atlas.plot.overlays`), titles, legends, size,
``--sel`` range checks, generic flag variables, and simulation files.
"""

import matplotlib

matplotlib.use("Agg")

import netCDF4
import numpy as np
import pytest
import typer
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import sprag_atlas
from sprag_atlas.commands.plot import register
from sprag_atlas.errors import InputError
from sprag_atlas.models import boundaries as bd
from sprag_atlas.models import geometry
from sprag_atlas.plot import maps, overlays

# the designer's session of issue 12: mu0 = 0.5, gamma = 2, beta = -0.2, 2-DOF
DESIGN = {"model": "2d", "mu0": 0.5, "gamma": 2.0, "beta": -0.2, "sigma": "0.01:2:9"}


@pytest.fixture(scope="module")
def app():
    a = typer.Typer()
    register(a)
    return a


@pytest.fixture(scope="module")
def design_files(tmp_path_factory):
    """The designer's grid swept in theta and in eps (small)."""
    d = tmp_path_factory.mktemp("design")
    theta, eps = d / "theta.nc", d / "eps.nc"
    sprag_atlas.sweep(**DESIGN, theta="10:170:17", output=theta).close()
    sprag_atlas.sweep(**DESIGN, eps="-3:3:25", output=eps).close()
    return theta, eps


def _legend_texts(fig):
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()] + [
        t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]


# ---------------------------------------------------------------- part 3: the other axis
@settings(max_examples=60, deadline=None)
@given(st.floats(-50, 50), st.floats(0.05, 5))
def test_companion_axis_is_the_geometry_conversion(eps, mu0):
    name, dim, values = geometry.companion_axis({"eps": np.array([eps]), "sigma": np.ones(2)}, {"mu0": mu0})
    assert (name, dim) == ("theta", "eps")
    assert values[0] == geometry.thetas_from_eps(eps, mu0)
    assert values[0] == pytest.approx(geometry.theta_from_eps(eps, mu0), rel=1e-14)
    # and back: eps of that theta is eps again (Eq. 12), to the rounding of theta
    # amplified by d eps/d theta = -mu0 sec^2(theta) = -mu0 (1 + ((1 - eps)/mu0)^2)
    back = geometry.companion_axis({"theta": values}, {"mu0": mu0})
    assert back[:2] == ("eps", "theta")
    assert back[2][0] == pytest.approx(eps, abs=1e-12 * mu0 * (1 + ((1 - eps) / mu0) ** 2))


def test_companion_axis_only_along_the_geometry_at_one_mu0():
    assert geometry.companion_axis({"eps": np.zeros(3), "mu0": np.ones(2)}, {}) is None
    assert geometry.companion_axis({"sigma": np.ones(3)}, {"eps": 0.5, "mu0": 0.7}) is None
    _, _, eps = geometry.companion_axis({"theta": np.array([45.0, 90.0, 135.0])}, {"mu0": 0.5})
    assert eps[0] == pytest.approx(0.5) and eps[1] == -np.inf and eps[2] == pytest.approx(1.5)


def test_files_carry_the_other_geometry_axis(design_files):
    theta_file, eps_file = design_files
    with xr.open_dataset(theta_file) as ds:
        assert ds["eps"].dims == ("theta",) and ds["eps"].attrs["units"] == "1"
        np.testing.assert_array_equal(ds["eps"].values, geometry.eps_from_thetas(ds.theta.values, 0.5))
    with xr.open_dataset(eps_file) as ds:
        assert ds["theta"].dims == ("eps",) and ds["theta"].attrs["units"] == "degree"
        np.testing.assert_array_equal(ds["theta"].values, geometry.thetas_from_eps(ds.eps.values, 0.5))
    with netCDF4.Dataset(eps_file) as nc:  # CF: an auxiliary coordinate, named in 'coordinates'
        assert "theta" in nc["regime"].getncattr("coordinates").split()


@pytest.mark.parametrize("which, x", [(0, "eps"), (1, "theta"), (0, "theta"), (1, "eps")])
def test_plot_x_either_geometry_axis_on_either_file(app, design_files, tmp_path, which, x):
    out = tmp_path / f"{which}{x}.png"
    result = CliRunner().invoke(app, ["plot", str(design_files[which]), "--x", x, "-o", str(out)])
    assert result.exit_code == 0, (result.output, result.exception)
    assert out.stat().st_size > 10_000


def test_x_theta_draws_the_same_cells_as_eps(design_files):
    with xr.open_dataset(design_files[1]) as ds:
        fig = maps.plot_dataset(ds.load(), "regime", x="theta")
        ax = fig.axes[0]
        assert ax.get_xlabel() == maps.AXIS_LABELS["theta"]
        mesh = ax.collections[0]
        # the columns are the eps grid in ascending theta (eps falls as theta grows), and one
        # empty column where theta jumps from below 90 deg (eps < 1) to above (eps > 1)
        order = np.argsort(ds.theta.values)
        cells = np.ma.filled(np.asarray(mesh.get_array(), dtype=float), np.nan).reshape(ds.sizes["sigma"], -1)
        assert cells.shape[1] == ds.sizes["eps"] + 1
        empty = np.isnan(cells).all(axis=0)
        assert empty.sum() == 1 and 80 < np.asarray(ax.collections[0].get_coordinates())[0, np.argmax(empty), 0] < 145
        np.testing.assert_array_equal(cells[:, ~empty], ds.regime.values[order].T)


def test_x_theta_needs_one_mu0():
    ds = sprag_atlas.sweep(model="1d", eps="-2:2:9", mu0="0.5,0.7", sigma=0.3, progress=False)
    assert "theta" not in ds.coords  # it would vary over (eps, mu0): not stored
    with pytest.raises(InputError) as info:
        maps.plot_dataset(ds, "regime", x="theta")
    assert info.value.field == "--x" and "mu0" in info.value.message
    fig = maps.plot_dataset(ds, "regime", x="theta", sel={"mu0": 0.7})
    assert fig.axes[0].get_xlabel() == maps.AXIS_LABELS["theta"]


# ---------------------------------------------------------------- part 5: overlays
def _curve_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_xydata().size]


def test_design_map_in_theta_has_the_figures_overlays(design_files):
    # Done when: "a map in theta with overlays"
    with xr.open_dataset(design_files[0]) as ds:
        fig = maps.plot_dataset(ds.load(), "regime")
    texts = _legend_texts(fig)
    assert "sprag curve (Eq. 35)" in texts
    assert any(t.startswith("mode coupling Disc = 0 (Eq. 52)") and "undamped" in t for t in texts)
    ax = fig.axes[0]
    # the overlaid sprag curve is Eq. 35 in theta: sigma = -gamma eps cos^2/(gamma + sin^2)
    sprag = next(ln for ln in _curve_lines(ax) if ln.get_color() == "#000000" and ln.get_linewidth() == 1.5)
    th, sig = sprag.get_xdata(), sprag.get_ydata()
    ok = np.isfinite(sig)
    np.testing.assert_allclose(sig[ok], bd.sprag_sigma_2dof(geometry.eps_from_thetas(th[ok], 0.5), 0.5, 2.0),
                               rtol=1e-9)
    assert "2-DOF regimes" in fig.get_suptitle() and r"$\gamma$ = 2" in fig.get_suptitle()
    assert r"$\beta$ = -0.2" in fig.get_suptitle() and r"$\mu_0$ = 0.5" in fig.get_suptitle()


def test_one_dof_overlays_match_in_eps_and_theta():
    ds = sprag_atlas.sweep(model="1d", eps="-4:1:21", sigma="0.01:0.5:11", beta=-1.0, mu0=0.7, progress=False)
    fig_e = maps.plot_dataset(ds, "regime")
    fig_t = maps.plot_dataset(ds, "regime", x="theta")
    for fig in (fig_e, fig_t):
        texts = _legend_texts(fig)
        assert "sprag curve (Eq. 16)" in texts and r"Im$\,\lambda$ = 0" in texts
    (sprag_t,) = [ln for ln in _curve_lines(fig_t.axes[0]) if ln.get_linestyle() == "-"]
    th, sig = sprag_t.get_xdata(), sprag_t.get_ydata()
    ok = np.isfinite(sig)
    eps = geometry.eps_from_thetas(th[ok], 0.7)
    np.testing.assert_allclose(sig[ok], bd.sprag_sigma_1dof(eps, 0.7), rtol=1e-9)


def test_overlays_where_the_figures_draw_them_and_nowhere_else():
    assert overlays._recipe("1d", "eps", "beta", {"mu0": 0.7, "sigma": 0.3}) is overlays._one_dof_beta
    assert overlays._recipe("1d", "sigma", "theta", {"mu0": 0.7}) is overlays._one_dof_sigma
    assert overlays._recipe("2d", "theta", "sigma", {"mu0": 0.7, "gamma": 1}) is overlays._two_dof_sigma
    assert overlays._recipe("static", "mu0", "theta", {}) is overlays._static
    assert overlays._recipe("1d", "sigma", "beta", {"mu0": 0.7}) is None  # no closed form drawn there
    assert overlays._recipe("2d", "eps", "sigma", {"gamma": 1}) is None  # mu0 swept: not one curve
    ds = sprag_atlas.sweep(model="1d", eps=0.5, sigma="0.1:1:5", beta="-1:1:5", progress=False)
    fig = maps.plot_dataset(ds, "regime")
    assert not any("sprag" in t for t in _legend_texts(fig))


def test_one_dof_eps_beta_and_line_overlays():
    ds = sprag_atlas.sweep(model="1d", eps="-3:1:21", sigma=0.05, beta="-2:2:9", mu0=0.7, progress=False)
    texts = _legend_texts(maps.plot_dataset(ds, "regime"))
    assert any(t.startswith(r"Im$\,\lambda$ = 0: $|\beta|") for t in texts)
    assert any(t.startswith("sprag curve") for t in texts)  # sigma = 0.05 < sigma_c: two sprag eps
    line = sprag_atlas.sweep(model="1d", eps="-3:1:41", sigma=0.3, beta=-1.0, mu0=0.7, progress=False)
    fig = maps.plot_dataset(line, "growth_rate")
    assert r"Im$\,\lambda$ = 0 (A, B of Fig. 8)" in _legend_texts(fig)
    (ax,) = fig.axes
    assert len(ax.get_lines()) == 1  # the data; A and B are a LineCollection
    xs = np.sort(np.concatenate([seg[:, 0] for seg in ax.collections[0].get_segments()]))[::2]
    np.testing.assert_allclose(xs, bd.transition_eps_1dof(0.3, -1.0, 0.7))


# ---------------------------------------------------------------- part 5: legend, size, --sel
def test_legend_names_follow_the_regimes_and_the_cases_only_at_beta_zero():
    assert maps.regime_label(3, "2d") == "spiral in"  # as "spiral out", not "spiral-in"
    assert maps.regime_label(4, "2d", paper_cases=False) == "spiral out"
    assert maps.regime_label(4, "2d").startswith("III")
    ds = sprag_atlas.sweep(model="2d", eps="0:3:9", sigma="0.2:2:7", beta=-0.2, progress=False)
    texts = _legend_texts(maps.plot_dataset(ds, "regime"))
    assert "spiral out" in texts and not any("III" in t for t in texts)


def test_default_figure_is_larger():
    ds = sprag_atlas.sweep(model="1d", eps="-2:1:7", sigma="0.1:1:5", progress=False)
    w, h = maps.plot_dataset(ds, "regime").get_size_inches() * maps.STYLE["figure.dpi"]
    assert w >= 700 and h >= 440  # issue 12: it was 480 x 340


def test_sel_outside_the_grid_is_refused_and_between_points_says_which(app, design_files, tmp_path):
    runner = CliRunner()
    result = runner.invoke(app, ["plot", str(design_files[0]), "--sel", "sigma=5", "-o", str(tmp_path / "a.png")])
    assert isinstance(result.exception, InputError) and result.exception.field == "--sel"
    assert result.exception.message == "sigma=5 is outside the grid's range 0.01 to 2"
    assert not (tmp_path / "a.png").exists()
    exact, notes = maps.snap_selections(xr.open_dataset(design_files[0]), {"sigma": 0.3, "theta": 20.0})
    assert exact == {"sigma": pytest.approx(0.25875), "theta": 20.0}
    assert notes == ["--sel sigma=0.3: between grid values, took the nearest, sigma = 0.25875"]
    result = runner.invoke(app, ["plot", str(design_files[0]), "--var", "growth_rate", "--sel", "sigma=0.3",
                                 "-o", str(tmp_path / "b.png")])
    assert result.exit_code == 0 and "took the nearest, sigma = 0.25875" in result.output
    # a coordinate along a swept axis selects too: theta on the eps file
    exact, _ = maps.snap_selections(xr.open_dataset(design_files[1]), {"theta": 120.0})
    assert 110 < exact["theta"] < 130


# ---------------------------------------------------------------- part 5: flag variables
def test_any_flag_variable_plots_as_categories():
    ds = sprag_atlas.sweep(model="1d", eps="-2:1:7", sigma="0.1:1:5", beta=-0.5, progress=False)
    meanings = "stable marginal no_steady_sliding divergence mode_coupling negative_damping damping_destabilised"
    flags = np.arange(7, dtype=np.int8)
    codes = np.resize(flags, ds.regime.size).reshape(ds.regime.shape).astype(np.int8)
    ds["stability"] = xr.Variable(ds.regime.dims, codes, {"flag_values": flags, "flag_meanings": meanings})
    fig = maps.plot_dataset(ds, "stability")
    texts = _legend_texts(fig)
    assert [t for t in texts if t in meanings.replace("_", " ").split(" ") or " " in t][:7] == [
        m.replace("_", " ") for m in meanings.split()]
    mesh = fig.axes[0].collections[0]
    rgba = mesh.to_rgba(mesh.get_array())
    stable = np.asarray(mesh.get_array()) == 0
    np.testing.assert_allclose(rgba[stable], np.broadcast_to(matplotlib.colors.to_rgba("#0072B2"), rgba[stable].shape))
    assert "stability" in maps.plottable_variables(ds)


# ---------------------------------------------------------------- part 5: simulation files
@pytest.fixture(scope="module")
def sim_file(tmp_path_factory):
    from sprag_atlas.cli import app as cli_app

    path = tmp_path_factory.mktemp("sim") / "s.nc"
    result = CliRunner().invoke(cli_app, ["simulate", "--eps", "0.9", "--beta", "-0.1", "--sigma", "0.3",
                                          "--t-end", "60", "-o", str(path)])
    assert result.exit_code == 0, result.output
    return path


def test_plot_on_a_simulation_file_draws_time_series_and_phase_plane(app, sim_file, tmp_path):
    from sprag_atlas.plot.timeseries import plot_simulation
    from sprag_atlas.store import open_series as open_simulation

    with open_simulation(sim_file) as ds:
        fig = plot_simulation(ds)
    ax_t, ax_p = fig.axes
    assert ax_t.get_xlabel() == "time t [s]" and ax_t.get_ylabel().endswith("[m s-1]")
    assert ax_p.get_title() == "phase plane" and ax_p.get_xlabel() == "x - x0 [m]"
    out = tmp_path / "s.png"
    result = CliRunner().invoke(app, ["plot", str(sim_file), "--var", "relative_velocity", "-o", str(out)])
    assert result.exit_code == 0, result.output
    result = CliRunner().invoke(app, ["plot", str(sim_file), "--var", "regime", "-o", str(tmp_path / "r.png")])
    assert isinstance(result.exception, InputError) and result.exception.field == "--var"
    assert "velocity [m s-1]" in result.exception.message and "displacement [m]" in result.exception.message


def test_a_curve_through_eps_1_is_cut_in_theta():
    # |beta| > 2: the Im lambda = 0 curve runs from eps -> +inf down to 0, through eps = 1,
    # which is theta 0 = 180 deg: in theta it must not be joined across the panel
    ds = sprag_atlas.sweep(model="1d", theta="1:179:37", sigma="0.01:1:9", beta=-3.0, mu0=0.7, progress=False)
    fig = maps.plot_dataset(ds, "regime")
    (curve,) = [ln for ln in _curve_lines(fig.axes[0]) if ln.get_linestyle() == "--"]
    steps = np.diff(np.asarray(curve.get_xdata(), dtype=float))  # NaN where the line is cut
    assert np.isnan(steps).any() and np.all(np.abs(steps[np.isfinite(steps)]) < 90)


def test_the_stability_verdict_plots_as_categories_without_more_code():
    # the verdict of issue 12 part 1 (an int8 CF flag variable) through the generic path
    ds = sprag_atlas.sweep(model="2d", mu0=0.5, gamma=2.0, beta=0.2, sigma="0.3:2:6", theta="100:170:8",
                           outputs="regime,stability", progress=False)
    fig = maps.plot_dataset(ds, "stability")
    texts = _legend_texts(fig)
    meanings = str(ds.stability.attrs["flag_meanings"]).split()
    present = {meanings[int(c)].replace("_", " ") for c in np.unique(ds.stability.values)}
    assert present <= set(texts) and "mode coupling" in present
    assert any(t.startswith("mode coupling Disc = 0") for t in texts)  # the overlays too
