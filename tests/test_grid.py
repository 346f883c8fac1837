"""Nonlinear outputs in sweeps (sprag_atlas.simulate.grid through the engine): the same
realisation as simulate, bit-identical over blocks and workers, consistent with the
linear atlas, and bad input refused."""

from __future__ import annotations

import numpy as np
import xarray as xr
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from conftest import NO_DASHBOARD_PORT
from sprag_atlas import vocabulary as V
from sprag_atlas.api import sweep
from sprag_atlas.cli import app
from sprag_atlas.errors import InputError
from sprag_atlas.scenes import build_scene
from sprag_atlas.simulate import realise, simulate
from sprag_atlas.simulate.batch import BatchOptions, parameter_rows, simulate_batch
from sprag_atlas.simulate.grid import evaluate_nonlinear, realise_rows
from sprag_atlas.simulate.laws import realise_stribeck

CODE = {name: code for code, name in enumerate(V.RESPONSE_FLAGS)}
NONLINEAR = ["response", "cycle_period", "cycle_amplitude", "cycle_velocity_amplitude", "stick_fraction",
             "min_normal_force_ratio", "settle_time"]


@settings(max_examples=30, deadline=None)
@given(law=st.sampled_from(["eq53", "stribeck"]), geometry=st.sampled_from(["eps", "theta"]),
       g=st.floats(0.0, 1.0), mu0=st.floats(0.2, 1.5), sigma=st.floats(0.1, 5.0),
       beta=st.one_of(st.floats(-3.0, -1e-3), st.floats(1e-3, 3.0), st.just(0.0)))
def test_rows_are_the_realisation_of_simulate(law, geometry, g, mu0, sigma, beta):
    """The vectorised realisation gives realise()'s (or realise_stribeck()'s) system."""
    value = g * 1.2 if geometry == "eps" else 5.0 + 80.0 * g
    options = V.check_nonlinear({"law": law})
    rows, code = realise_rows(geometry, [value], [mu0], [sigma], [beta], options, 300.0)
    make = realise if law == "eq53" else realise_stribeck
    try:
        real = make(mu0=mu0, sigma=sigma, beta=beta, **{geometry: value})
    except InputError as exc:
        assert exc.field == "eps" and code[0] == CODE["no_steady_sliding"]
        return
    assert code[0] == -1
    _assert_rows_match(rows, parameter_rows([real], 300.0), 1e-12)


def _assert_rows_match(rows, reference, rtol):
    """Every column to ``rtol``; the growth rate (0 up to rounding where beta = 0) to
    ``rtol`` of the fastest linear rate, 2 pi / (4 max step)."""
    from sprag_atlas.simulate import _batch_kernels as K

    other = [i for i in range(rows.shape[1]) if i != K.P_GROWTH]
    np.testing.assert_allclose(rows[:, other], reference[:, other], rtol=rtol, atol=0)
    scale = 0.5 * np.pi / reference[:, K.P_MAX_STEP]
    np.testing.assert_allclose(rows[:, K.P_GROWTH], reference[:, K.P_GROWTH], rtol=0, atol=float(rtol * scale.max()))


def _scene(**nonlinear):
    return build_scene({"model": "1d", "outputs": ["regime", "growth_rate"] + NONLINEAR,
                        "axes": {"eps": "-0.6:1.2:7", "beta": "-2:0.6:5"}, "fixed": {"sigma": 0.3},
                        "nonlinear": nonlinear})


def test_sweep_is_bit_identical_over_blocks_and_workers():
    scene = _scene(t_end=150.0)
    one = sweep(scene, workers=1)
    many = sweep(scene, workers=2, chunk_points=3)
    for name in NONLINEAR:
        a, b = one[name].values, many[name].values
        np.testing.assert_array_equal(a.view(np.uint8), b.view(np.uint8))
    assert one["response"].attrs["flag_meanings"] == " ".join(V.RESPONSE_FLAGS)


def test_sweep_values_are_the_points_own_runs():
    """A sweep's point is simulate_batch on realise() of that point, and within 10 rtol
    of simulate (the scipy reference) in period and amplitude."""
    real = realise(mu0=0.7, sigma=0.3, eps=0.9, beta=-0.1)
    one = simulate_batch([real], BatchOptions()).dimensionless()
    point = sweep(build_scene({"model": "1d", "outputs": NONLINEAR, "axes": {"eps": [0.9]},
                               "fixed": {"sigma": 0.3, "beta": -0.1}}))
    for name in NONLINEAR:
        np.testing.assert_array_equal(point[name].values[0], one[name][0])
    ref = simulate(real).limit_cycle
    assert abs(point["cycle_period"].values[0] / ref.period - 1) < 1e-5
    unit_x = real.preload / real.lateral_stiffness
    assert abs(point["cycle_amplitude"].values[0] * unit_x / ref.amplitude - 1) < 1e-5


def test_sweep_agrees_with_the_linear_atlas():
    """growth_rate > 0: never steady sliding; growth_rate < -0.03: steady sliding (Eq. 53
    and the Stribeck law); Case I: no_steady_sliding and NaN."""
    for law in ("eq53", "stribeck"):
        ds = sweep(build_scene({"model": "1d", "outputs": ["regime", "growth_rate", "response", "cycle_period"],
                                "axes": {"eps": "-1.5:1.2:10", "beta": "-1.5:1.5:7"}, "fixed": {"sigma": 0.08},
                                "nonlinear": {"law": law, "t_end": 600.0}}))
        g, r = ds["growth_rate"].values, ds["response"].values
        assert np.all(r[g > 0] != CODE["steady_sliding"])
        assert np.all(r[g < -0.03] == CODE["steady_sliding"])
        case_1 = ds["regime"].values == 0
        assert case_1.any() and np.all(r[case_1] == CODE["no_steady_sliding"])
        assert np.all(np.isnan(ds["cycle_period"].values[case_1]))


def test_point_without_realisation_is_a_flag():
    """kinetic_ratio = 1: Eq. 53 has no falling branch, so beta < 0 has no realisation
    (a flag value), while beta > 0 is realised (and run)."""
    out = evaluate_nonlinear([("beta", np.array([-0.5, 0.5]))], {"eps": 0.9, "sigma": 0.3, "mu0": 0.7},
                             ["response"], {"kinetic_ratio": 1.0})
    assert out["response"][0] == CODE["no_realisation"] and out["response"][1] != CODE["no_realisation"]


@pytest.mark.parametrize("args, field", [
    (["--vars", "cycle_amplitude_y"], "vars"),  # the normal coordinate: 2-DOF only
    (["--vars", "cycle_periodz"], "vars"),
])
def test_bad_outputs_exit_2_and_write_nothing(tmp_path, args, field):
    out = tmp_path / "a.nc"
    res = CliRunner().invoke(app, ["sweep", "--eps", "0:1:3", "--beta=-1", *args, "-o", str(out)])
    assert res.exit_code == 2 and not out.exists()
    assert res.output.strip().splitlines()[-1].startswith(f"error: {field}:")


@pytest.mark.parametrize("table, field", [({"lawz": 1}, "nonlinear"), ({"rtol": 5.0}, "rtol"),
                                          ({"law": "coulomb"}, "law"), ({"rungs": 2.5}, "rungs"),
                                          ({"law": "stribeck", "viscous_ratio": 0.6}, "viscous_ratio")])
def test_bad_nonlinear_table(table, field):
    with pytest.raises(InputError) as err:
        _scene(**table)
    assert err.value.field == field


def test_cli_nonlinear_flags(tmp_path):
    """--nonlinear KEY=VALUE replaces the scene's key, and the file stores the options."""
    import xarray as xr

    out = tmp_path / "a.nc"
    res = CliRunner().invoke(app, ["sweep", "--eps", "0.9,1.0", "--beta", "0.2", "--vars", "response,coexistence",
                                   "--nonlinear", "law=stribeck", "--nonlinear", "rungs=6", "-o", str(out)])
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert 'law = "stribeck"' in ds.attrs["scene"] and "rungs = 6" in ds.attrs["scene"]
        assert int(ds["coexistence"].values[0]) == 1  # as at beta = 0.1 and 0.3 (test_coexistence.py)
    bad = CliRunner().invoke(app, ["sweep", "--eps", "0.9,1", "--vars", "response", "--nonlinear", "rungs",
                                   "-o", str(tmp_path / "b.nc")])
    assert bad.exit_code == 2 and not (tmp_path / "b.nc").exists()
    assert bad.output.strip().splitlines()[-1] == "error: nonlinear: must be KEY=VALUE, got 'rungs'"


def test_nonlinear_options_without_a_nonlinear_output_are_refused(tmp_path):
    """--nonlinear (or build_scene's ``nonlinear=``) with only linear outputs would change
    nothing: one line naming the field, exit 2, no file; a scene file's own [nonlinear]
    table stays allowed (it is kept for the scene's nonlinear outputs)."""
    out = tmp_path / "a.nc"
    res = CliRunner().invoke(app, ["sweep", "sweeps/example_1d.toml", "--nonlinear", "law=stribeck", "-o", str(out)])
    assert res.exit_code == 2 and not out.exists()
    line = res.output.strip().splitlines()[-1]
    assert line.startswith("error: nonlinear: options of the nonlinear runs (law) but vars has no nonlinear output")
    with pytest.raises(InputError) as err:
        build_scene(model="1d", eps="0:1:3", outputs=["regime"], nonlinear={"rungs": 6})
    assert err.value.field == "nonlinear" and "outputs has no nonlinear output" in str(err.value)
    kept = build_scene({"model": "1d", "axes": {"eps": [0.5]}, "outputs": ["response"], "nonlinear": {"rungs": 6}},
                       outputs=["regime"])
    assert kept.nonlinear["rungs"] == 6


def test_nonlinear_blocks_are_small():
    from sprag_atlas.engine import NONLINEAR_CHUNK_POINTS, default_chunk_points

    scene = build_scene(model="1d", eps="-1:1.5:200", beta="-2:1:200", outputs=["response"])
    assert default_chunk_points(scene, workers=2) == NONLINEAR_CHUNK_POINTS


def test_nonlinear_sweep_on_a_local_cluster(tmp_path):
    """The [nonlinear] options reach the workers of a dask.distributed cluster (a keyword
    of Client.submit) and give the same bits as local threads."""
    distributed = pytest.importorskip("distributed")
    import xarray as xr

    args = ["sweep", "--eps", "0.4,0.9", "--beta=-2,0.2", "--vars", "response,cycle_period,coexistence",
            "--nonlinear", "law=stribeck", "--nonlinear", "t_end=150", "--chunk-points", "1", "--no-progress"]
    local, remote = tmp_path / "l.nc", tmp_path / "r.nc"
    assert CliRunner().invoke(app, [*args, "-o", str(local)]).exit_code == 0
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None,
                                  scheduler_kwargs=NO_DASHBOARD_PORT) as cluster:
        res = CliRunner().invoke(app, [*args, "--scheduler", cluster.scheduler_address, "-o", str(remote)])
    assert res.exit_code == 0, res.output
    with xr.open_dataset(local) as a, xr.open_dataset(remote) as b:
        assert a.attrs["scene"] == b.attrs["scene"]
        for name in ("response", "cycle_period", "coexistence"):
            assert a[name].values.tobytes() == b[name].values.tobytes()
        assert int(a["coexistence"].sel(eps=0.9, beta=0.2)) == 1


def test_a_law_that_realises_no_point_of_the_scene_is_one_line_and_nothing_written(tmp_path):
    # issue 14 section 7: a whole-scene realisation failure is an error, a point-wise one a
    # flag (before: a file of nothing but no_realisation flags was written)
    from typer.testing import CliRunner

    from sprag_atlas.cli import app

    args = ["sweep", "--eps", "0.3:1.2:5", "--vars", "response", "--nonlinear", "kinetic_ratio=1",
            "--no-progress", "-o"]
    none = tmp_path / "none.nc"
    result = CliRunner().invoke(app, [*args[:3], "--beta=-1,-0.5", *args[3:], str(none)])
    assert result.exit_code == 2 and not none.exists() and list(tmp_path.iterdir()) == []
    line = result.stderr.strip()
    assert "\n" not in line and line.startswith("error: nonlinear: the eq53 law realises no point of the scene")
    some = tmp_path / "some.nc"
    result = CliRunner().invoke(app, [*args[:3], "--beta=-1,0.5", *args[3:], str(some)])
    assert result.exit_code == 0, result.stderr
    with xr.open_dataset(some) as ds:
        names = ds.response.attrs["flag_meanings"].split()
        by_beta = {float(b): {names[int(c)] for c in ds.response.sel(beta=b).values} for b in ds.beta.values}
    assert by_beta[-1.0] == {"no_realisation"} and "no_realisation" not in by_beta[0.5]


def test_the_limit_cycle_tests_cycles_are_a_nonlinear_option(tmp_path):
    """[nonlinear] cycles (issue 26's example of a new option: one vocabulary entry, its
    physics reading it): the batch integrator compares that many cycles; at most the
    kernels' own bound."""
    from sprag_atlas.simulate import _batch_kernels as K
    from sprag_atlas.simulate.grid import options_of

    assert V.NONLINEAR["cycles"].high == K.MAX_CYCLES
    assert options_of(V.check_nonlinear({"cycles": 6})).cycles == 6
    with pytest.raises(InputError) as err:
        V.check_nonlinear({"cycles": 17})
    assert err.value.field == "cycles"
    three = sweep(eps="0.9,1.0", beta=-0.1, outputs=["response", "cycle_period", "settle_time"])
    six = sweep(eps="0.9,1.0", beta=-0.1, outputs=["response", "cycle_period", "settle_time"],
                nonlinear={"cycles": 6})
    np.testing.assert_array_equal(three.response.values, six.response.values)
    # the same cycle, measured over a longer run (the run stops once the compared cycles agree)
    np.testing.assert_allclose(six.cycle_period.values, three.cycle_period.values, rtol=1e-6)
    assert not np.array_equal(six.cycle_period.values, three.cycle_period.values)


# ------------------------------------------------------------------ the 2-DOF model
NONLINEAR_2D = NONLINEAR + ["cycle_amplitude_y"]


@settings(max_examples=30, deadline=None)
@given(law=st.sampled_from(["eq53", "stribeck"]), geometry=st.sampled_from(["eps", "theta"]),
       g=st.floats(0.0, 1.0), mu0=st.floats(0.2, 1.5), sigma=st.floats(0.1, 5.0), gamma=st.floats(0.05, 50.0),
       beta=st.one_of(st.floats(-3.0, -1e-3), st.floats(1e-3, 3.0), st.just(0.0)),
       zeta_x=st.sampled_from([0.0, 0.03]), zeta_y=st.sampled_from([0.0, 0.2]))
# the centre (beta = 0, no damper): stable or not decided by the eigenvalues' rounding before
@example(law="stribeck", geometry="theta", g=0.75, mu0=0.9624802554921135, sigma=3.0, gamma=4.375, beta=0.0,
         zeta_x=0.0, zeta_y=0.0)
def test_2d_rows_are_the_realisation_of_simulate(law, geometry, g, mu0, sigma, gamma, beta, zeta_x, zeta_y):
    """The vectorised 2-DOF realisation (Eqs. 26-27 by Cramer's rule, the 4x4 Jacobians'
    eigenvalues batched) gives realise()'s system, dampers included."""
    value = g * 1.2 if geometry == "eps" else 5.0 + 80.0 * g
    options = V.check_nonlinear({"law": law})
    rows, code = realise_rows(geometry, [value], [mu0], [sigma], [beta], options, 300.0, zeta_x, gamma=[gamma],
                              zeta_y=zeta_y)
    make = realise if law == "eq53" else realise_stribeck
    try:
        real = make(model="2d", mu0=mu0, sigma=sigma, beta=beta, gamma=gamma, zeta_x=zeta_x, zeta_y=zeta_y,
                    **{geometry: value})
    except InputError as exc:
        assert exc.field == "eps" and code[0] == CODE["no_steady_sliding"]
        return
    assert code[0] == -1
    _assert_rows_match(rows, parameter_rows([real], 300.0), 1e-13)


def _scene_2d(**nonlinear):
    return build_scene({"model": "2d", "outputs": ["stability", "growth_rate"] + NONLINEAR_2D,
                        "axes": {"theta": "10:80:6", "sigma": "log:0.2:3:4"},
                        "fixed": {"mu0": 0.5, "gamma": 2.0, "beta": -0.2}, "nonlinear": nonlinear})


def test_2d_sweep_is_bit_identical_over_blocks_and_workers():
    scene = _scene_2d(t_end=150.0)
    one = sweep(scene, workers=1)
    many = sweep(scene, workers=2, chunk_points=5)
    for name in NONLINEAR_2D:
        np.testing.assert_array_equal(one[name].values.view(np.uint8), many[name].values.view(np.uint8))
    assert one["cycle_amplitude_y"].attrs["dimensionless_unit"] == "L/k2"


def test_2d_sweep_values_are_the_points_own_runs():
    """A 2-DOF sweep's point is simulate_batch on realise() of that point: its rows agree
    to a few ulps (the products are formed in another order), so the cycle to 10 rtol."""
    fixed = {"mu0": 0.6, "sigma": 0.44, "beta": -0.46, "gamma": 0.11}
    real = realise(model="2d", eps=2.0, **fixed)
    one = simulate_batch([real], BatchOptions()).dimensionless()
    got = sweep(build_scene({"model": "2d", "outputs": NONLINEAR_2D, "axes": {"eps": [2.0]}, "fixed": fixed}))
    assert got["response"].values[0] == one["response"][0] == CODE["stick_slip"]
    for name in NONLINEAR_2D[1:]:
        np.testing.assert_allclose(got[name].values[0], one[name][0], rtol=1e-5)


def test_2d_sweep_agrees_with_the_linear_atlas():
    """growth_rate > 0: never steady sliding; growth_rate < -0.03: steady sliding; Case I_2D
    (1 + eps delta + sin^2/gamma <= 0): no_steady_sliding and NaN."""
    ds = sweep(build_scene({"model": "2d", "outputs": ["regime", "growth_rate", "response", "cycle_period"],
                            "axes": {"eps": "-3:2.5:12", "beta": "-1.5:1.5:7"},
                            "fixed": {"sigma": 0.05, "gamma": 10.0, "mu0": 0.7},
                            "nonlinear": {"t_end": 600.0, "law": "stribeck"}}))
    g, r = ds["growth_rate"].values, ds["response"].values
    assert np.all(r[g > 0] != CODE["steady_sliding"])
    assert np.all(r[g < -0.03] == CODE["steady_sliding"])
    case_1 = ds["regime"].values == 0
    assert case_1.any() and np.all(r[case_1] == CODE["no_steady_sliding"])
    assert np.all(np.isnan(ds["cycle_period"].values[case_1]))


def test_2d_sweep_with_dampers_from_the_values():
    """zeta_x, zeta_y reach the runs when the point's values carry them (the damping
    parameters' vocabulary entries pass them so): the outcome changes as it must."""
    axes = [("theta", np.array([30.0]))]
    fixed = {"mu0": 0.5, "sigma": 0.5, "beta": -0.2, "gamma": 20.0}
    plain = evaluate_nonlinear(axes, fixed, ["response", "cycle_period"], model="2d")
    held = evaluate_nonlinear(axes, {**fixed, "zeta_x": 0.5, "zeta_y": 0.5}, ["response", "cycle_period"],
                              model="2d")
    assert plain["response"][0] != CODE["steady_sliding"] and held["response"][0] == CODE["steady_sliding"]


def test_the_csv_header_names_each_nonlinear_unit(tmp_path):
    """issue 28: the CSV said cycle_period [1]; now each column names the unit its numbers
    are counted in (tau, L/k2, V), from the file's dimensionless_unit attribute."""
    import csv

    nc, out = tmp_path / "a.nc", tmp_path / "a.csv"
    res = CliRunner().invoke(app, ["sweep", "--model", "2d", "--gamma", "2", "--theta", "30,40", "--sigma", "0.5",
                                   "--beta=-0.2", "--mu0", "0.5", "--nonlinear", "t_end=30", "--no-progress",
                                   "--vars", "response,cycle_period,cycle_amplitude,cycle_amplitude_y,"
                                   "cycle_velocity_amplitude,stick_fraction,settle_time", "-o", str(nc)])
    assert res.exit_code == 0, res.output
    assert CliRunner().invoke(app, ["export", str(nc), "-o", str(out)]).exit_code == 0
    with open(out, newline="") as f:
        header = next(csv.reader(f))
    for column in ("cycle_period [tau]", "cycle_amplitude [L/k2]", "cycle_amplitude_y [L/k2]",
                   "cycle_velocity_amplitude [V]", "stick_fraction [1]", "settle_time [tau]", "response"):
        assert column in header, header


def test_a_nonlinear_sweep_ends_with_its_outcome_and_info_summarises_it(tmp_path):
    """issue 28: the sweep's last line gives the share unsettled and the t_end that would
    settle them; the file keeps it (nonlinear_summary, nonlinear_response_counts); info
    gives the share of each response and the cycles' ranges with their units."""
    out = tmp_path / "a.nc"
    res = CliRunner().invoke(app, ["sweep", "--eps", "0.9", "--beta=-0.1,0.02,0.3", "--sigma", "0.3",
                                   "--vars", "response,cycle_period,cycle_amplitude", "--no-progress", "-o", str(out)])
    assert res.exit_code == 0, res.output
    last = res.output.strip().splitlines()[-1]
    assert last.startswith("nonlinear runs: 33.3% of the points unsettled (1 of 3) at t_end = 300 tau; "
                           "--nonlinear t_end=")
    with xr.open_dataset(out) as ds:
        assert ds.attrs["nonlinear_summary"] == last
        assert "stick_slip=1" in ds.attrs["nonlinear_response_counts"]
    info = CliRunner().invoke(app, ["info", str(out)])
    assert info.exit_code == 0, info.output
    text = info.output
    assert "responses (3 points)" in text and "stick_slip          33.33%  1" in text
    assert "cycle_period              3.204 .. 3.204 [tau] (1 points)" in text
    assert text.strip().splitlines()[-1] == last
    memory = sweep(build_scene(model="1d", eps=[0.9], beta=[-0.1, 0.3], sigma=0.3, outputs=["response"]))
    assert memory.attrs["nonlinear_summary"].startswith("nonlinear runs: every one of the 2 points settled")


def test_2d_nonlinear_sweep_on_a_local_cluster(tmp_path):
    """2-DOF runs on the workers of a dask.distributed cluster: the same bits as local
    threads, block by block (the tally of each block travels back with it)."""
    distributed = pytest.importorskip("distributed")

    args = ["sweep", "--model", "2d", "--theta", "20:160:4", "--sigma", "0.5,2", "--beta=-0.2", "--gamma", "2",
            "--mu0", "0.5", "--vars", "response,cycle_period,cycle_amplitude_y,coexistence,coexisting_period",
            "--nonlinear", "t_end=100", "--chunk-points", "3", "--no-progress"]
    local, remote = tmp_path / "l.nc", tmp_path / "r.nc"
    assert CliRunner().invoke(app, [*args, "-o", str(local)]).exit_code == 0
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None,
                                  scheduler_kwargs=NO_DASHBOARD_PORT) as cluster:
        res = CliRunner().invoke(app, [*args, "--scheduler", cluster.scheduler_address, "-o", str(remote)])
    assert res.exit_code == 0, res.output
    with xr.open_dataset(local) as a, xr.open_dataset(remote) as b:
        for name in ("response", "cycle_period", "cycle_amplitude_y", "coexistence", "coexisting_period"):
            assert a[name].values.tobytes() == b[name].values.tobytes()
        assert a.attrs["nonlinear_summary"] == b.attrs["nonlinear_summary"]


def test_a_2d_design_gives_the_nonlinear_outputs_in_seconds_metres_and_hertz(tmp_path):
    """issue 28: a design (physical units) of the 2-DOF model: the cycle's period in s, its
    frequency in Hz (1/T), the normal amplitude in m; each the atlas point's run scaled by
    T = sqrt(m/k2) and L/k2; the sweep's outcome line closes the command's report."""
    from sprag_atlas.api import design as design_api

    m, k2, L = 0.2, 1e5, 500.0
    thetas, c_mu = [9.8, 17.6, 25.5, 33.3], -0.1
    args = dict(model="2d", m=m, k=2e5, k2=k2, kc=4e5, L=L, mu0=0.5, C_mu=c_mu, theta=thetas)
    d = design_api(**args, outputs=["response", "cycle_period", "cycle_amplitude_y"])
    ts = np.sqrt(m / k2)
    atlas = sweep(build_scene({"model": "2d", "outputs": ["response", "cycle_period", "cycle_amplitude_y"],
                               "axes": {"theta": thetas},
                               "fixed": {"mu0": 0.5, "sigma": k2 / 2e5, "gamma": 2.0,
                                         "beta": c_mu * L / np.sqrt(m * k2)}}))
    assert (d["response"].values == CODE["stick_slip"]).sum() >= 2
    np.testing.assert_array_equal(d["response"].values, atlas["response"].values)
    np.testing.assert_allclose(d["cycle_period_s"].values, atlas["cycle_period"].values * ts, rtol=1e-6)
    np.testing.assert_allclose(d["cycle_frequency_hz"].values, 1.0 / d["cycle_period_s"].values, rtol=1e-15)
    np.testing.assert_allclose(d["cycle_amplitude_y_m"].values, atlas["cycle_amplitude_y"].values * L / k2,
                               rtol=1e-6)
    assert d["cycle_frequency_hz"].attrs["units"] == "Hz" and d["cycle_amplitude_y_m"].attrs["units"] == "m"
    out = tmp_path / "d.nc"
    res = CliRunner().invoke(app, ["design", "--model", "2d", "--m", "0.2", "--k", "2e5", "--k2", "1e5", "--kc", "4e5",
                                   "--L", "500", "--mu0", "0.5", "--C-mu=-0.01", "--theta", "15,40",
                                   "--vars", "response,cycle_period", "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert res.output.strip().splitlines()[-1].startswith("nonlinear runs:")
