"""Issue 12, part 2: designs in physical units (sprag_atlas.design and the ``design`` command).

The reference is the direct eigen-solve of the dimensional equations of motion
(tests/dimensional.py: complex-step Jacobian of Eqs. 24-25 in SI units, eigvals).
"""

import math

import numpy as np
import pytest
import xarray as xr
from dimensional import dimensionless_eigenvalues
from typer.testing import CliRunner

from sprag_atlas.cli import app
from sprag_atlas.design import build_design, design_dataset
from sprag_atlas.errors import InputError

# a brake-pad-like design: m = 0.5 kg, k2 = 2e5 N/m (T = sqrt(m/k2) = 1.58 ms), beta = -0.0316
DESIGN_TOML = """
kind = "design"
name = "pad"
model = "2d"
[axes]
theta = "20:160:8"
k = [5e4, 1e5, 4e5]
[fixed]
m = 0.5
k2 = 2e5
kc = 4e5
L = 1000.0
mu0 = 0.5
C_mu = -0.01
"""


def _si_eigenvalues(p):
    """Eigenvalues [1/s] of the linearised Eqs. 24-25 at the physical parameters ``p``."""
    q = {"m": p["m"], "k": p["k"], "k2": p["k2"], "kc": p["kc"], "L": p["L"], "mu0": p["mu0"],
         "c_mu": p["C_mu"], "theta": math.radians(p["theta"]), "V": 1.0}
    return dimensionless_eigenvalues("2d", q) * math.sqrt(q["k2"] / q["m"])


@pytest.fixture(scope="module")
def pad(tmp_path_factory):
    d = tmp_path_factory.mktemp("design")
    scene = d / "pad.toml"
    scene.write_text(DESIGN_TOML)
    out = d / "pad.nc"
    res = CliRunner().invoke(app, ["design", str(scene), "-o", str(out)])
    assert res.exit_code == 0, res.output
    return scene, out, res.output


def test_a_dimensional_scene_gives_growth_rates_per_second_and_hertz(pad):
    # Done when: "growth rates in 1/s and frequencies in Hz from a dimensional scene"
    _, out, text = pad
    assert "growth_rate_per_s" in text and "1/s" in text and "Hz" in text
    with xr.open_dataset(out) as ds:
        assert ds.growth_rate_per_s.attrs["units"] == "s-1" and ds.frequency_hz.attrs["units"] == "Hz"
        assert ds.normal_force.attrs["units"] == "N" and ds.k.attrs["units"] == "N m-1"
        assert ds.growth_rate_per_s.dims == ("theta", "k")
        fixed = {n: float(ds[n]) for n in ("m", "k2", "kc", "L", "mu0", "C_mu")}
        for i, theta in enumerate(ds.theta.values):
            for j, k in enumerate(ds.k.values):
                if ds.regime.values[i, j] == 0:
                    continue
                lam = _si_eigenvalues(fixed | {"theta": float(theta), "k": float(k)})
                lead = lam[np.argmax(lam.real)]
                assert ds.growth_rate_per_s.values[i, j] == pytest.approx(lead.real, rel=1e-7, abs=1e-9)
                assert ds.frequency_hz.values[i, j] == pytest.approx(abs(lead.imag) / (2 * math.pi), rel=1e-7)
        # the derived atlas coordinates ride along (beta is one value: L, m, k2 fixed)
        assert float(ds.beta) == pytest.approx(-0.01 * 1000 / math.sqrt(0.5 * 2e5))
        np.testing.assert_allclose(ds.sigma.values[0], 2e5 / ds.k.values)


def test_flags_override_and_sweep_any_parameter(pad):
    scene, _, _ = pad
    d = build_design(scene, L="500:2000:4", k=1e5)
    assert d.dims == ("theta", "L") and d.fixed["k"] == 1e5 and d.n_points == 32
    ds = design_dataset(d)
    # N scales with L at fixed atlas coordinates (N/L depends on sigma, gamma, theta only)
    ratio = ds.normal_force.values / ds.L.values[None, :]
    np.testing.assert_allclose(ratio, ratio[:, :1] * np.ones((1, 4)), rtol=1e-12)


@pytest.mark.parametrize("kwargs, field", [
    ({"model": "1d", "kc": 1.0}, "kc"),  # kc is 2-DOF only
    ({"m": "0"}, "m"),
    ({"theta": "0:90:3"}, "theta"),
    ({"model": "3d"}, "model"),
])
def test_bad_designs_are_refused_naming_the_field(pad, kwargs, field):
    with pytest.raises(InputError) as info:
        build_design(pad[0], **kwargs)
    assert info.value.field == field


def test_missing_parameters_and_derived_ranges_are_named():
    with pytest.raises(InputError) as info:
        build_design(None, model="1d", m=1, k=1, k2=1, L=1, theta=30, mu0=0.5)
    assert info.value.field == "C_mu" and "s m-1" in info.value.message
    d = build_design(None, model="1d", m=1, k=1e-13, k2=1e3, L=1, theta=30, mu0=0.5, C_mu=0)
    with pytest.raises(InputError) as info:
        design_dataset(d)  # sigma = k2/k = 1e16 is beyond the atlas's supported range
    assert info.value.field == "sigma" and "k2/k" in info.value.message


def test_sweep_refuses_a_design_file_and_plot_reads_one(pad, tmp_path):
    scene, out, _ = pad
    res = CliRunner().invoke(app, ["sweep", str(scene), "-o", str(tmp_path / "x.nc")])
    assert res.exit_code == 2 and "sprag-atlas design" in res.output
    png = tmp_path / "g.png"
    res = CliRunner().invoke(app, ["plot", str(out), "--var", "growth_rate_per_s", "-o", str(png)])
    assert res.exit_code == 0, res.output
    assert png.stat().st_size > 10_000


def test_the_shipped_design_file_reads():
    from pathlib import Path

    d = build_design(Path(__file__).resolve().parents[1] / "sweeps" / "design_pad.toml")
    assert (d.model, d.dims, d.n_points) == ("2d", ("theta", "k"), 81 * 41)
    assert d.fixed["C_mu"] == -0.01


# ---------------------------------------------------------------- simulations (V)
def test_the_decay_rate_is_solved_for_the_slope_at_v():
    from sprag_atlas.scenes import SimulationScene
    from sprag_atlas.simulate.design import decay_rate_for
    from sprag_atlas.simulate.realise import realise_scene

    # the realisation's default law (decay rate 1 s/m) has slope C_mu at V: solved back
    real = realise_scene(SimulationScene(point={"eps": 0.9, "beta": -0.1, "sigma": 0.3, "mu0": 0.7}))
    assert decay_rate_for(0.7, real.friction_slope, real.belt_speed) == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(InputError) as info:  # far steeper than Eq. 53 can fall at V = 1 m/s
        decay_rate_for(0.5, -5.0, 1.0)
    assert info.value.field == "C_mu" and "has slopes from" in info.value.message


def test_a_design_simulation_is_the_atlas_points_run(tmp_path):
    from sprag_atlas.scenes import SimulationScene
    from sprag_atlas.simulate.realise import realise_scene
    from sprag_atlas.store import open_series

    point = {"eps": 0.9, "beta": -0.1, "sigma": 0.3, "mu0": 0.7}
    real = realise_scene(SimulationScene(point=point))
    runner = CliRunner()
    atlas_run = tmp_path / "atlas.nc"
    res = runner.invoke(app, ["simulate", "--eps", "0.9", "--beta=-0.1", "--sigma", "0.3", "--mu0", "0.7",
                              "-o", str(atlas_run)])
    assert res.exit_code == 0, res.output
    design_run = tmp_path / "design.nc"
    flags = {"--m": real.mass, "--k": real.inclined_stiffness, "--k2": real.lateral_stiffness, "--L": real.preload,
             "--theta": real.theta_deg, "--mu0": 0.7, "--C-mu": real.friction_slope, "--V": real.belt_speed}
    res = runner.invoke(app, ["design", "--simulate", "-o", str(design_run)]
                        + [f"{k}={v!r}" for k, v in flags.items()])
    assert res.exit_code == 0, res.output
    with open_series(atlas_run) as a, open_series(design_run) as d:
        assert d.attrs["realisation_preload"] == pytest.approx(real.preload, rel=1e-12)
        assert d.attrs["period"] == pytest.approx(a.attrs["period"], rel=1e-6)
        assert d.attrs["amplitude"] == pytest.approx(a.attrs["amplitude"], rel=1e-6)


def test_design_simulation_input_is_checked(tmp_path):
    base = ["design", "--m", "1", "--k", "1", "--k2", "1", "--L", "1", "--mu0", "0.5", "--C-mu=-0.05",
            "-o", str(tmp_path / "x.nc")]
    for extra, field in ((["--theta", "30", "--simulate"], "V"), (["--theta", "10:30:3", "--simulate", "--V", "1"],
                                                                   "theta"), (["--theta", "30", "--V", "1"], "V")):
        res = CliRunner().invoke(app, base + extra)
        assert res.exit_code == 2 and f"error: {field}:" in res.output, (extra, res.output)
    assert not (tmp_path / "x.nc").exists()


def test_a_design_file_is_checked_as_every_scene_is(tmp_path):
    # the scene format's one check (scenes.scene_parts) with the physical parameters; before,
    # design.py had a reader of its own, and a list under [fixed] silently took its first value
    from sprag_atlas.design import build_design

    path = tmp_path / "d.toml"
    body = 'kind = "design"\nmodel = "2d"\n[axes]\ntheta = "10:170:5"\n[fixed]\n'
    given = "m = 0.5\nk2 = 2e5\nkc = 4e5\nL = 1000\nmu0 = 0.5\nC_mu = -0.01\n"
    for extra, field, words in (("k = [1e4, 2e4]\n", "k", "a fixed value must be one number"),
                                ("k = 1e4\nV = 1\n", "fixed", "unknown parameter 'V'"),
                                ("k = 1e4\n[law]\nalpha = 3\n", "scene", "'law' belongs in a simulation scene")):
        path.write_text(body + given + extra)
        with pytest.raises(InputError) as err:
            build_design(path)
        assert err.value.field == field and words in err.value.message
    path.write_text(body.replace('"design"', '"simulation"') + given + "k = 1e4\n")
    with pytest.raises(InputError) as err:
        build_design(path)
    assert err.value.field == "scene" and "sprag-atlas simulate" in err.value.message


# ------------------------------------------------------------------ dampers, friction tables
#: the designer's pad of issue 27: m 0.2 kg, k 2e5, k2 1e5, kc 4e5 N/m, L 500 N, 20 degrees
PAD = dict(m=0.2, k=2e5, k2=1e5, kc=4e5, L=500.0, theta=20.0, mu0=0.5, C_mu=-0.01)


def _damped_si_eigenvalues(p):
    q = {"m": p["m"], "k": p["k"], "k2": p["k2"], "kc": p["kc"], "L": p["L"], "mu0": p["mu0"],
         "c_mu": p["C_mu"], "theta": math.radians(p["theta"]), "V": 1.0, "c_x": p.get("c_x", 0.0),
         "c_y": p.get("c_y", 0.0)}
    return dimensionless_eigenvalues("2d", q) * math.sqrt(q["k2"] / q["m"])


def test_the_designers_pad_with_dampers_gets_a_verdict(tmp_path):
    # c_x = c_y = 20 N s/m hold the falling slope C_mu = -0.01 s/m; without them it squeals
    for dampers, verdict in (({"c_x": 20.0, "c_y": 20.0}, "stable"), ({}, "negative_damping")):
        d = build_design(model="2d", outputs="regime,stability,growth_rate_per_s,frequency_hz", **PAD, **dampers)
        ds = design_dataset(d)
        assert ds.stability.attrs["flag_meanings"].split()[int(ds.stability)] == verdict
        lam = _damped_si_eigenvalues({**PAD, **dampers})
        assert float(ds.growth_rate_per_s) == pytest.approx(lam[0].real, rel=1e-9)
        assert float(ds.frequency_hz) == pytest.approx(abs(lam[0].imag) / (2 * math.pi), rel=1e-9)
        if dampers:  # zeta = c/(2 sqrt(m k2)) beside the physical dampers
            assert float(ds.zeta_x) == pytest.approx(20.0 / (2 * math.sqrt(0.2 * 1e5)), rel=1e-15)
            assert ds.c_x.attrs["units"] == "N s m-1"
        else:
            assert "zeta_x" not in ds and "c_x" not in ds


def test_a_damper_axis_in_newtons_seconds_per_metre(tmp_path):
    out = tmp_path / "c.nc"
    args = ["design", "--model", "2d", *[f"--{k}={v}" if k != "C_mu" else f"--C-mu={v}" for k, v in PAD.items()],
            "--c-x", "0:40:9", "--c-y", "0", "--vars", "regime,stability,growth_rate_per_s", "-o", str(out)]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 0, r.output
    with xr.open_dataset(out) as ds:
        s = [ds.stability.attrs["flag_meanings"].split()[c] for c in ds.stability.values]
        assert s[0] == "negative_damping" and s[-1] == "stable"  # c_x >= 5.5 N s/m holds it
        for c, g in zip(ds.c_x.values, ds.growth_rate_per_s.values):
            assert g == pytest.approx(_damped_si_eigenvalues({**PAD, "c_x": c})[0].real, rel=1e-8, abs=1e-9)


def test_a_damped_design_simulation_is_the_damped_atlas_points_run(tmp_path):
    # (was test_dampers_with_simulate_are_refused: the integrators had no dampers before
    # issue 27 item 6; now design --simulate runs them, as simulate --zeta-x/--zeta-y does)
    from sprag_atlas.store import open_series

    flags = [f"--{k}={v}" for k, v in PAD.items() if k != "C_mu"] + ["--C-mu=-0.01", "--V", "1"]
    runs = {}
    for name, dampers in (("held", ["--c-x", "20", "--c-y", "20"]), ("squeals", ["--c-x", "2"])):
        out = tmp_path / f"{name}.nc"
        r = CliRunner().invoke(app, ["design", "--model", "2d", *flags, *dampers, "--simulate", "-o", str(out)])
        assert r.exit_code == 0, r.output
        with open_series(out) as ds:
            runs[name] = {k: float(v) if isinstance(v, np.floating) else v for k, v in ds.attrs.items()}
    zeta = 20.0 / (2 * math.sqrt(0.2 * 1e5))
    held = runs["held"]
    assert held["realisation_damping_x"] == pytest.approx(20.0, rel=1e-12) and held["realisation_damping_y"] == \
        pytest.approx(20.0, rel=1e-12) and held["realisation_zeta_x"] == pytest.approx(zeta, rel=1e-12)
    # the linear verdict of the design (held by 20 N s/m, growth rate -39.7 1/s) and the run agree
    lam = _damped_si_eigenvalues({**PAD, "c_x": 20.0, "c_y": 20.0})
    ts = math.sqrt(0.2 / 1e5)
    assert held["linear_growth_rate"] / ts == pytest.approx(lam[0].real, rel=1e-9)
    assert held["settling"] == "steady_sliding"
    info = CliRunner().invoke(app, ["info", str(tmp_path / "held.nc")]).output  # info names the dampers
    assert f"zeta_x = {zeta:.6g}, zeta_y = {zeta:.6g}" in info
    assert runs["squeals"]["linear_growth_rate"] > 0 and runs["squeals"]["settling"] != "steady_sliding"
    # the same run as simulate's of the atlas point with zeta_x = zeta_y (its law's realisation)
    r = CliRunner().invoke(app, ["simulate", "--model", "2d", "--theta", "20", "--mu0", "0.5",
                                 f"--beta={held['realisation_beta']!r}", f"--sigma={held['realisation_sigma']!r}",
                                 f"--gamma={held['realisation_gamma']!r}", f"--zeta-x={zeta!r}", f"--zeta-y={zeta!r}",
                                 "--mass", "0.2", "--lateral-stiffness", "1e5", "--belt-speed", "1",
                                 f"--decay-rate={held['law_decay_rate']!r}", "-o", str(tmp_path / "atlas.nc")])
    assert r.exit_code == 0, r.output
    with open_series(tmp_path / "atlas.nc") as a, open_series(tmp_path / "held.nc") as d:
        assert np.allclose(a.displacement.values, d.displacement.values, rtol=1e-9, atol=1e-12 * 1e-3)


def test_a_table_design_simulation_runs_the_tables_law(sweeps_dir, tmp_path):
    # design --simulate of the speed scene at one disc speed: the table is the law of the slip
    # phases (mu_s its first row), mu0 and C_mu the table's at V, the dampers the file's
    from sprag_atlas.scenes import read_friction_table
    from sprag_atlas.simulate.table import FrictionTable
    from sprag_atlas.store import open_series

    table = FrictionTable(*read_friction_table(sweeps_dir / "pad_friction.csv"))
    for v in (0.1, 1.0):
        out = tmp_path / f"v{v}.nc"
        r = CliRunner().invoke(app, ["design", str(sweeps_dir / "design_pad_speed.toml"), "--V", str(v), "--simulate",
                                     "-o", str(out)])
        assert r.exit_code == 0, r.output
        assert "friction table pad_friction.csv, mu_s = 0.55" in r.output
        mu0, c_mu = (float(x) for x in table.operating_point(v))
        with open_series(out) as ds:
            assert ds.attrs["law_name"] == "table" and ds.attrs["law_scale"] == 1.0
            assert ds.attrs["realisation_mu0"] == mu0 and ds.attrs["realisation_friction_slope"] == pytest.approx(
                c_mu, rel=1e-15)
            assert ds.attrs["realisation_preload"] == pytest.approx(500.0, rel=1e-12)
            slip = ds.sticking.values == 0
            assert np.allclose(ds.friction_coefficient.values[slip], table.mu_at(ds.relative_velocity.values[slip]),
                               rtol=1e-15, atol=0)
            settled = ds.attrs["settling"]
        # 0.1 m/s: the Stribeck fall beyond the dampers (groan, stick-slip); 1 m/s: rising, held
        assert settled == ("stick_slip" if v == 0.1 else "steady_sliding"), (v, settled)


def test_a_table_is_the_nonlinear_sweeps_law_event_driven_only(sweeps_dir):
    # (was test_a_table_is_not_yet_the_nonlinear_sweeps_law: build_design refused a table with a
    # nonlinear output until the batched kernels took the table's law, issue 27 item 4)
    scene = sweeps_dir / "design_pad_speed.toml"
    d = build_design(scene, outputs="regime,response", V="0.1:1:3")
    assert d.table and "response" in d.outputs
    for option, field in (({"method": "smooth"}, "method"), ({"law": "stribeck"}, "law")):
        with pytest.raises(InputError) as err:
            build_design(scene, outputs="regime,response", V="0.1:1:3", nonlinear=option)
        assert err.value.field == field and "friction table" in err.value.message


def _table_design(model: str, **axes):
    """A design on the sample friction table (sweeps/pad_friction.csv) over the disc speed V
    in its falling range and theta: the pad's springs, c_x = 2 N s/m (2-DOF: c_y = 200 N s/m,
    whose stick-slip cycles then settle within 300 tau)."""
    from conftest import REPO

    fixed = {"m": 0.2, "k": 2e5, "k2": 1e5, "L": 500.0, "c_x": 2.0}
    if model == "2d":
        fixed.update(kc=4e5, c_y=200.0)
    return {"kind": "design", "model": model, "friction_table": str(REPO / "sweeps" / "pad_friction.csv"),
            "axes": axes, "fixed": fixed}


@pytest.mark.parametrize("model, axes, t_end, n_points", [
    ("1d", {"V": "0.02:0.18:10", "theta": "10:40:5"}, 100.0, 50),
    # 2-DOF: V at 0.02, 0.05 (on a row of the table), 0.08, 0.11, 0.14 -- an operating point in
    # each of the table's intervals below 0.2 m/s, as the 10 speeds before -- and theta at both
    # ends and the middle (was 10 x 5: 27 s, nearly all simulate's 50 runs of 300 tau; measured,
    # the 15 differ by up to 7.7e-6, the 50 by up to 1.9e-5, against the 1e-4 below)
    ("2d", {"V": "0.02:0.14:5", "theta": "5:25:3"}, 300.0, 15),
])
def test_a_table_designs_nonlinear_sweep_is_simulates_tables_runs(model, axes, t_end, n_points):
    # the batched kernels' table law (through the design's atlas-unit runs: m = k2 = 1, L the
    # velocity unit L/sqrt(m k2)) against simulate's event-driven run of each point, realised in SI
    # units as design --simulate realises it (TableLaw in the slip phases), at the same rtol:
    # 50 points (1-DOF) and 15 (2-DOF), each a stick-slip cycle in both, period, amplitude and
    # stick fraction within 100 rtol.  Not 10 rtol: the PCHIP law is C^1 only, and the embedded error estimates of
    # both integrators miss its kinks at the rows; measured (session 3), the same-rtol runs
    # differ by up to 5.3e-5 (1-DOF) and 1.9e-5 (2-DOF); where they differ most, the batched runs
    # are within 1e-5 of runs at rtol 1e-12 (where the two agree to about 1e-9); on a 4001-row table of Eq. 53
    # (Case V) both are within 7e-8 of such a run at rtol 1e-6.
    from sprag_atlas.api import design
    from sprag_atlas.scenes import read_friction_table
    from sprag_atlas.simulate import simulate
    from sprag_atlas.simulate.design import design_point
    from sprag_atlas.simulate.realise import realise
    from sprag_atlas.simulate.table import FrictionTable

    rtol = 1e-6
    scene = _table_design(model, **axes)
    ds = design(scene, outputs="response,cycle_period,cycle_amplitude,stick_fraction",
                nonlinear={"t_end": t_end, "rtol": rtol})
    assert ds.cycle_period_s.attrs["units"] == "s" and ds.cycle_amplitude_m.attrs["units"] == "m"
    table = FrictionTable(*read_friction_table(scene["friction_table"]))
    assert ds.response.size == n_points
    for i, v in enumerate(ds.V.values):
        for j, theta in enumerate(ds.theta.values):
            mu0, c_mu = (float(a) for a in table.operating_point(v))
            point, law = design_point(model=model, theta=float(theta), mu0=mu0, C_mu=c_mu, V=float(v),
                                      friction_table=scene["friction_table"], **scene["fixed"])
            law["friction_table"] = table
            cycle = simulate(realise(model=model, **point, **law), rtol=rtol, t_end=t_end).limit_cycle
            assert cycle is not None and cycle.stick_fraction > 0
            assert ds.response.values[i, j] == 1  # stick_slip
            assert ds.cycle_period_s.values[i, j] == pytest.approx(cycle.period, rel=100 * rtol)
            assert ds.cycle_amplitude_m.values[i, j] == pytest.approx(cycle.amplitude, rel=100 * rtol)
            assert ds.stick_fraction.values[i, j] == pytest.approx(cycle.stick_fraction, abs=100 * rtol)


def test_a_table_designs_runs_take_a_given_stiction(tmp_path):
    # issue 27 item 4: mu_s is the table's value at v -> 0 (0.55) "unless given": [nonlinear]
    # mu_static is the stiction of the batched runs, as simulate's TableLaw(mu_static=) takes it
    # (same cycles to 100 rtol, as above); 0.7 sticks longer than 0.55; with Eq. 53 (an atlas, or
    # a design without a table) it is refused in one line, exit 2, nothing written
    from sprag_atlas.api import design
    from sprag_atlas.scenes import read_friction_table
    from sprag_atlas.simulate import simulate
    from sprag_atlas.simulate.design import design_point
    from sprag_atlas.simulate.realise import realise
    from sprag_atlas.simulate.table import FrictionTable

    rtol, scene = 1e-6, _table_design("1d", V="0.04:0.16:3", theta="15:35:2")
    outs = "response,cycle_period,cycle_amplitude,stick_fraction"
    given = design(scene, outputs=outs, nonlinear={"t_end": 300.0, "rtol": rtol, "mu_static": 0.7})
    table_s = design(scene, outputs=outs, nonlinear={"t_end": 300.0, "rtol": rtol})
    assert np.all(given.stick_fraction.values > table_s.stick_fraction.values)
    table = FrictionTable(*read_friction_table(scene["friction_table"]))
    for i, v in enumerate(given.V.values):
        for j, theta in enumerate(given.theta.values):
            mu0, c_mu = (float(a) for a in table.operating_point(v))
            point, law = design_point(model="1d", theta=float(theta), mu0=mu0, C_mu=c_mu, V=float(v),
                                      friction_table=scene["friction_table"], **scene["fixed"])
            law.update(friction_table=table, mu_static=0.7)
            cycle = simulate(realise(model="1d", **point, **law), rtol=rtol, t_end=300.0).limit_cycle
            assert given.response.values[i, j] == 1 and cycle is not None
            assert given.cycle_period_s.values[i, j] == pytest.approx(cycle.period, rel=100 * rtol)
            assert given.stick_fraction.values[i, j] == pytest.approx(cycle.stick_fraction, abs=100 * rtol)
    for args in (["sweep", "--eps", "0.9", "--beta=-0.1,0.02", "--sigma", "0.3", "--vars", "response"],
                 ["design", "--m", "0.2", "--k", "2e5", "--k2", "1e5", "--L", "500", "--mu0", "0.5",
                  "--C-mu=-0.01", "--theta", "15:35:2", "--vars", "response"]):
        out = tmp_path / "refused.nc"
        r = CliRunner().invoke(app, [*args, "--nonlinear", "mu_static=0.7", "-o", str(out)])
        assert r.exit_code == 2 and r.output.count("\n") == 1, r.output
        assert r.output.startswith("error: mu_static: is the stiction of a friction table's runs")
        assert not out.exists()


def test_a_speed_sweep_with_nonlinear_outputs_through_the_command_line(sweeps_dir, tmp_path):
    # the sample design (2-DOF, 20 N s/m dampers) with --vars response,cycle_period,...: the cycle in
    # seconds and metres, that of design --simulate at the same speed (the table's law, SI units)
    from sprag_atlas.store import open_series

    out = tmp_path / "speed.nc"
    r = CliRunner().invoke(app, ["design", str(sweeps_dir / "design_pad_speed.toml"), "--V", "1,2.9",
                                 "--vars", "regime,response,cycle_period,cycle_amplitude,cycle_amplitude_y",
                                 "--nonlinear", "t_end=1000", "-o", str(out)])
    assert r.exit_code == 0, r.output
    with xr.open_dataset(out) as ds:
        assert ds.cycle_period_s.attrs["units"] == "s" and ds.cycle_amplitude_m.attrs["units"] == "m"
        names = ds.response.attrs["flag_meanings"].split()
        assert [names[c] for c in ds.response.values] == ["steady_sliding", "slip_cycle"]
        period, amplitude = float(ds.cycle_period_s[1]), float(ds.cycle_amplitude_m[1])
        amplitude_y = float(ds.cycle_amplitude_y_m[1])
    assert 1e-3 < period < 1e-2 and 1e-4 < amplitude < 1e-2  # a squeal of ~160 Hz, a fraction of a mm
    sim = tmp_path / "squeal.nc"
    r = CliRunner().invoke(app, ["design", str(sweeps_dir / "design_pad_speed.toml"), "--V", "2.9", "--simulate",
                                 "-o", str(sim)])
    assert r.exit_code == 0, r.output
    with open_series(sim) as ds:  # (it stops at the first cycles that agree to 1e-3: within that)
        assert ds.attrs["settling"] == "slip_cycle" and ds.attrs["stick_fraction"] == 0.0  # the sweep's word
        assert period == pytest.approx(float(ds.attrs["period"]), rel=1e-3)
        assert amplitude == pytest.approx(float(ds.attrs["amplitude"]), rel=1e-3)
        assert amplitude_y == pytest.approx(float(ds.attrs["amplitude_y"]), rel=1e-3)


def test_critical_along_c_x_gives_the_damping_that_holds_the_pad(tmp_path):
    # the designer's pad with c_y = 0: the damper along the slope must reach c_x = 5.5252 N s/m,
    # the crossing of the 2-DOF Hurwitz cubic in zeta_x (boundaries.critical_betas_2dof
    # inverted: zeta_x at which beta = C_mu L/sqrt(m k2) is critical), to 1e-12 of the span
    from scipy.optimize import brentq

    from sprag_atlas.models import boundaries as B

    out = tmp_path / "c.csv"
    args = ["critical", "--model", "2d", *[f"--{k}={v}" for k, v in PAD.items() if k != "C_mu"], "--C-mu=-0.01",
            "--c-x", "0:40:2", "--c-y", "0", "--along", "c_x", "-o", str(out), "--format", "csv"]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 0, r.output
    rows = [line.split(",") for line in out.read_text().splitlines()]
    assert rows[0][2] == "c_x" and len(rows) == 2 and rows[1][3:5] == ["spiral_out", "spiral_in"]
    w = 2 * math.sqrt(0.2 * 1e5)  # c = 2 zeta sqrt(m k2)
    beta = -0.01 * 500 / math.sqrt(0.2 * 1e5)

    def margin(zx):
        return B.critical_betas_2dof(20.0, 0.5, 0.5, 2.0, zx, 0.0)[0] - beta

    exact = brentq(margin, 1e-4, 0.1, xtol=1e-16) * w
    assert abs(float(rows[1][2]) - exact) <= 1e-11 * 40 and abs(exact - 5.5252) < 1e-4


def test_a_speed_sweep_from_the_sample_friction_table(sweeps_dir):
    # mu0 = mu(V) and C_mu = d mu/d V_rel at V from sweeps/pad_friction.csv; squeal where the
    # slope falls below what the dampers hold, not where it merely turns negative
    from sprag_atlas.scenes import build_design, read_friction_table
    from sprag_atlas.simulate.table import FrictionTable

    ds = design_dataset(build_design(sweeps_dir / "design_pad_speed.toml"))
    table = FrictionTable(*read_friction_table(sweeps_dir / "pad_friction.csv"))
    mu0, c_mu = table.operating_point(ds.V.values)
    assert np.array_equal(ds.table_mu0.values, mu0) and np.array_equal(ds.table_C_mu.values, c_mu)
    names = np.array(ds.stability.attrs["flag_meanings"].split())[ds.stability.values]
    assert set(names) == {"stable", "negative_damping"}
    unstable = names == "negative_damping"
    assert (c_mu[unstable] < 0).all() and ((c_mu < 0) & ~unstable).any()  # a falling slope the dampers hold
    v = ds.V.values
    assert v[unstable].max() > 2 and v[unstable & (v < 1)].max() < 0.2  # creep groan and high-speed squeal


def test_critical_along_the_disc_speed_is_where_the_tables_slope_beats_the_dampers(sweeps_dir, tmp_path):
    # the speeds where squeal starts: the roots in V of beta(V) = beta_c(mu0(V)), beta from
    # the table's slope (Eq. 14), beta_c from the Routh-Hurwitz cubic (boundaries.critical_betas_2dof)
    from scipy.optimize import brentq

    from sprag_atlas.models import boundaries as B
    from sprag_atlas.scenes import read_friction_table
    from sprag_atlas.simulate.table import FrictionTable

    out = tmp_path / "v.csv"
    r = CliRunner().invoke(app, ["critical", str(sweeps_dir / "design_pad_speed.toml"), "--along", "V", "-o", str(out),
                                 "--format", "csv"])
    assert r.exit_code == 0, r.output
    got = [float(line.split(",")[2]) for line in out.read_text().splitlines()[1:]]
    table = FrictionTable(*read_friction_table(sweeps_dir / "pad_friction.csv"))
    zeta = 20.0 / (2 * math.sqrt(0.2 * 1e5))

    def margin(v):
        mu0, c_mu = (float(x) for x in table.operating_point(v))
        beta_c = B.critical_betas_2dof(20.0, mu0, 0.5, 2.0, zeta, zeta)
        return c_mu * 500 / math.sqrt(0.2 * 1e5) - beta_c[np.argmin(abs(beta_c))]

    exact = [brentq(margin, a, b, xtol=1e-15) for a, b in ((0.1, 0.3), (1.9, 2.2))]
    assert len(got) == 2 and max(abs(g - e) for g, e in zip(got, exact)) <= 1e-11 * 4
    assert abs(got[0] - 0.17975) < 1e-4 and abs(got[1] - 2.04814) < 1e-4


@pytest.mark.parametrize("kwargs, field, words", [
    (dict(mu0=0.5, V=1.0), "mu0", "the friction table gives mu0 and C_mu at the disc speed V"),
    (dict(V="0.1,10"), "V", "covers 0 ... 4 m/s, got V = 10 m/s"),
    (dict(), "V", "missing"),
])
def test_a_friction_table_design_is_checked(sweeps_dir, kwargs, field, words):
    base = {n: v for n, v in PAD.items() if n not in ("mu0", "C_mu")}
    with pytest.raises(InputError) as err:
        build_design(model="2d", friction_table=sweeps_dir / "pad_friction.csv", **{**base, **kwargs})
    assert err.value.field == field and words in err.value.message


def test_a_bad_friction_table_is_one_line_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("speed,mu\n0,0.5\n0.5,0.4\n0.4,0.45\n")
    out = tmp_path / "t.nc"
    base = [f"--{k}={v}" for k, v in PAD.items() if k not in ("mu0", "C_mu")]
    r = CliRunner().invoke(app, ["design", "--model", "2d", *base, "--V", "0.2", "--friction-table", str(bad),
                                 "-o", str(out)])
    assert r.exit_code == 2 and not out.exists()
    assert r.output.strip().splitlines()[-1].startswith("error: friction_table: sliding speeds must increase")


def test_a_table_design_file_round_trips_through_info_scene(sweeps_dir, tmp_path):
    out, again_nc = tmp_path / "speed.nc", tmp_path / "again.nc"
    assert CliRunner().invoke(app, ["design", str(sweeps_dir / "design_pad_speed.toml"), "-o", str(out)]).exit_code == 0
    text = CliRunner().invoke(app, ["info", str(out), "--scene"]).output
    assert f'friction_table = "{(sweeps_dir / "pad_friction.csv").resolve()}"' in text
    (tmp_path / "again.toml").write_text(text)
    assert CliRunner().invoke(app, ["design", str(tmp_path / "again.toml"), "-o", str(again_nc)]).exit_code == 0
    with xr.open_dataset(out) as a, xr.open_dataset(again_nc) as b:
        for name in a.data_vars:
            assert a[name].values.tobytes() == b[name].values.tobytes(), name


def test_a_design_simulation_reports_in_seconds(tmp_path):
    """issue 28: design --simulate printed its growth rate per tau while the rest is in
    seconds; now 1/s and Hz, and the settling time in s (m = 0.2 kg, k2 = 1e5 N/m: tau is
    1.41 ms, so the numbers differ from the tau ones by that factor)."""
    import math as _m

    res = CliRunner().invoke(app, ["design", "--simulate", "--m", "0.2", "--k", "2e5", "--k2", "1e5", "--L", "500",
                                   "--theta", "20", "--mu0", "0.5", "--C-mu=-0.01", "--V", "1",
                                   "-o", str(tmp_path / "run.nc")])
    assert res.exit_code == 0, res.output
    assert "/tau" not in res.output and "rad/tau" not in res.output
    line = next(s for s in res.output.splitlines() if "linear growth rate" in s)
    ts = _m.sqrt(0.2 / 1e5)
    from sprag_atlas.store import open_series

    with open_series(tmp_path / "run.nc") as ds:
        g, f = float(ds.attrs["linear_growth_rate"]), float(ds.attrs["linear_frequency"])
    assert f"linear growth rate {g / ts:.6g} 1/s, frequency {f / ts / (2 * _m.pi):.6g} Hz" in line
    settled = next(s for s in res.output.splitlines() if "settled" in s)
    assert " s" in settled and "tau" not in settled.split(";")[0]


def test_opening_a_design_reads_its_coordinates_a_slab_at_a_time(pad, tmp_path, monkeypatch):
    # a design may be as large as an atlas (10^8 points in <= 1 GB, issue 26): its check on
    # opening reads no data variable and the coordinates of every point a slab at a time.
    # Before, the whole file was read (6 GB at 10^8 points, from 0.3 GB while writing).
    from sprag_atlas.store import open_atlas, validate

    _, out, _ = pad
    with xr.open_dataset(out) as ds:
        whole = ds.load()
    assert whole["gamma"].dims == ("theta", "k")  # (8 x 3, a coordinate of every point)
    one_row = tmp_path / "rows.nc"  # the same file in chunks of one theta row
    whole.to_netcdf(one_row, encoding={n: {"chunksizes": (1, 3)} for n in ("gamma", "sigma", "eps")})
    monkeypatch.setattr(validate, "SLAB_BYTES", 8 * 3)  # one theta row a slab
    read = []
    original = validate._read
    monkeypatch.setattr(validate, "_read", lambda da, *a: read.append((da.name, da.shape)) or original(da, *a))
    with open_atlas(one_row) as ds:
        data = set(ds.data_vars)
    assert {"growth_rate_per_s", "regime"} <= data and not data & {name for name, _ in read}
    assert read.count(("gamma", (1, 3))) == 8 and ("gamma", (8, 3)) not in read
    # a bad value in the last slab is still found
    whole["sigma"].values[-1, -1] = np.nan
    bad = tmp_path / "bad.nc"
    whole.to_netcdf(bad, encoding={"sigma": {"chunksizes": (1, 3)}})
    with pytest.raises(InputError, match="'sigma' holds NaN"):
        open_atlas(bad)


# ------------------------------------------- a design's simulation takes its times in seconds
#: the design page's example (docs/commands/design.md): T = sqrt(m/k2) = 1.58 ms
RUN = ["design", "--model", "2d", "--m", "0.5", "--k", "1e5", "--k2", "2e5", "--kc", "4e5", "--L", "1000", "--mu0",
       "0.5", "--C-mu=-0.01", "--theta", "120", "--V", "2", "--simulate"]
T_RUN = math.sqrt(0.5 / 2e5)


def test_design_simulate_takes_t_end_in_seconds(tmp_path):
    # --t-end 0.2 was 0.2 tau (0.32 ms, 5 samples); it is 0.2 s, and every time told is in s
    from sprag_atlas.store import open_series

    res = CliRunner().invoke(app, [*RUN, "--t-end", "0.2", "-o", str(tmp_path / "r.nc")])
    assert res.exit_code == 0, res.output
    assert "samples to t = 0.2 s" in res.output and "tau" not in res.output
    with open_series(tmp_path / "r.nc") as ds:
        assert ds.attrs["stop_time"] == pytest.approx(0.2, rel=4e-16)
        assert ds.sizes["time"] == math.floor(0.2 / T_RUN / 0.05 + 1e-9) + 1
        message, suggested = ds.attrs["settling_message"], ds.attrs["suggested_t_end"]
        assert ds.attrs["settling"] == "unsettled" and message.startswith("not settled by t = 0.2 s: ")
    assert "tau" not in message
    hint = float(message.rsplit("`t_end=", 1)[1].split("`")[0])  # in s: at least the suggested length in tau
    assert hint / T_RUN >= suggested and f"try --t-end {hint:g} (s)" in res.output
    text = CliRunner().invoke(app, ["design", "--help"]).output
    assert "the longest run [s]" in " ".join(text.split()) and "own --t-end is in tau" in " ".join(text.split())


@pytest.mark.parametrize("value, words", [
    ("-1", "must be > 0, got -1"), ("0", "must be > 0, got 0"), ("nan", "finite"), ("inf", "finite"),
    ("1e-300", "shorter than one sampling step"), ("1e-5", "shorter than one sampling step, 7.906e-05 s"),
    ("1e300", "more than max_samples"), ("1000", "at most 790.6 s"),
])
def test_a_bad_design_t_end_is_one_line_in_seconds(tmp_path, value, words):
    out = tmp_path / "r.nc"
    res = CliRunner().invoke(app, [*RUN, f"--t-end={value}", "-o", str(out)])
    lines = res.stderr.splitlines()
    assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error: t_end: "), res.output
    assert words in lines[0] and "tau" not in lines[0].split(";")[0]
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_the_api_takes_a_designs_times_in_seconds_and_it_is_the_atlas_run():
    # api.simulate of a design: t_end and output_step in s; the same run as the atlas's simulate
    # of the design's realised scene at t_end/T and output_step/T in tau, sample for sample
    from sprag_atlas import api
    from sprag_atlas.runs import design_run, design_scene

    pad = dict(m=0.5, k=1e5, k2=2e5, kc=4e5, L=1000.0, mu0=0.5, theta=120.0, C_mu=-0.01)
    ds = api.simulate(model="2d", **pad, V=2.0, t_end=0.05, output_step=1e-4)
    assert ds.attrs["stop_time"] == pytest.approx(0.05, rel=4e-16) and ds.sizes["time"] == 501
    tau = design_run(pad, {"t_end": 0.05, "output_step": 1e-4})
    assert tau == {"t_end": 0.05 / T_RUN, "output_step": 1e-4 / T_RUN}
    atlas = api.simulate(design_scene(pad, "2d", 2.0), **tau)
    for name in ("time", "displacement", "vertical_displacement", "sticking"):
        assert ds[name].values.tobytes() == atlas[name].values.tobytes(), name
    with pytest.raises(InputError) as err:
        api.simulate(model="2d", **pad, V=2.0, t_end=-0.05)
    assert err.value.field == "t_end" and "> 0" in err.value.message


def test_seconds_convert_to_tau_and_back_to_the_same_run_length():
    """A design's t_end [s] is t_end/T tau; the integrator runs to (t_end/T) T [s]
    (Realisation.time_scale, the same T): within an ulp or two of the seconds given, over
    designs whose T spans 3e-6 ... 3e1 s and lengths of 0.03 ... 10^6 T."""
    from hypothesis import given, settings, strategies as st

    from sprag_atlas.runs import design_run
    from sprag_atlas.simulate.realise import realise

    @settings(max_examples=300, deadline=None, derandomize=True)
    @given(m=st.floats(-3.0, 3.0).map(lambda e: 10.0**e), k2=st.floats(-3.0, 9.0).map(lambda e: 10.0**e),
           length=st.floats(-1.5, 6.0))
    def back(m, k2, length):
        seconds = 10.0**length * math.sqrt(m / k2)
        try:
            tau = design_run({"m": m, "k2": k2}, {"t_end": seconds})["t_end"]
        except InputError as exc:  # only a length the samples cannot fit, in seconds
            assert exc.field == "t_end" and ("sampling step" in exc.message or "max_samples" in exc.message)
            return
        real = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9, mass=m, lateral_stiffness=k2)
        assert abs(tau * real.time_scale - seconds) <= 2 * math.ulp(seconds)
        assert tau == seconds / math.sqrt(m / k2)
        ran.append(tau)

    ran = []
    back()
    assert len(ran) > 200  # (most lengths fit: 0.05 T ... 5e5 T)
