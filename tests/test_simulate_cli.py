"""The ``simulate`` command end to end: NetCDF written in a temporary folder and reopened."""

import json
import pathlib

import numpy as np
import pytest
import typer
import xarray as xr
from typer.testing import CliRunner

from sprag_atlas.simulate.commands import register

SWEEPS = pathlib.Path(__file__).resolve().parents[1] / "sweeps"


@pytest.fixture(scope="module")
def app():
    app = typer.Typer()
    register(app)

    @app.callback()
    def _root():  # keep "simulate" a subcommand, as in the package's app
        pass

    return app


def run(app, *args):
    return CliRunner().invoke(app, ["simulate", *map(str, args)])


def test_writes_the_time_series(app, tmp_path):
    out = tmp_path / "case5.nc"
    res = run(app, "--eps", 0.9, "--beta", -0.1, "--mu0", 0.7, "--sigma", 0.3, "--t-end", 150,
              "--perturbation", 0.5, "-o", out)
    assert res.exit_code == 0, res.output
    assert "limit cycle: period" in res.output
    with xr.open_dataset(out, decode_times=False) as ds:
        for name, units in [("displacement", "m"), ("velocity", "m s-1"), ("relative_velocity", "m s-1"),
                            ("friction_coefficient", "1"), ("normal_force_ratio", "1")]:
            assert ds[name].dims == ("time",) and ds[name].attrs["units"] == units
        assert ds["time"].attrs["units"] == "s since 1970-01-01 00:00:00"  # CF: a reference time (store.TIME_UNITS)
        a = ds.attrs
        assert a["method"] == "event-driven" and a["rtol"] == 1e-6
        assert a["mu0"] == 0.7 and a["beta"] == -0.1 and a["eps"] == 0.9 and a["sigma"] == 0.3
        assert abs(a["realisation_friction_error"]) <= 1e-10 and abs(a["realisation_beta_error"]) <= 1e-10
        assert 3.0 < a["period"] < 4.0 and a["amplitude"] > 0 and 0 < a["stick_fraction"] < 1
        assert a["status"] == "completed" and a["Conventions"].startswith("CF")
        np.testing.assert_allclose(ds["relative_velocity"], a["realisation_belt_speed"] - ds["velocity"])


def test_scene_file_with_flag_override_and_json(app, tmp_path):
    out = tmp_path / "fig16.nc"
    res = run(app, SWEEPS / "fig16.toml", "--t-end", 60, "--method", "LSODA", "--rtol", 1e-7, "--json", "-o", out)
    assert res.exit_code == 0, res.output
    report = json.loads(res.output)
    assert report["method"] == "LSODA" and report["status"] == "completed"
    assert report["realisation"]["eps"] == 0.4
    with xr.open_dataset(out, decode_times=False) as ds:
        assert ds.attrs["method"] == "LSODA" and ds.attrs["rtol"] == 1e-7
        assert 'name = "fig16"' in ds.attrs["scene"]
        assert ds["time"].values[-1] == pytest.approx(60.0)


def test_swept_scene_needs_its_axis_fixed(app, tmp_path):
    out = tmp_path / "fig17.nc"
    res = run(app, SWEEPS / "fig17.toml", "-o", out)
    assert res.exit_code == 2 and res.output.startswith("error: axes: ") and not out.exists()
    res = run(app, SWEEPS / "fig17.toml", "--theta", 30.0, "--t-end", 40, "-o", out)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert ds.attrs["theta_deg"] == pytest.approx(30.0) and ds.attrs["beta"] == -2.0


def test_two_dof(app, tmp_path):
    out = tmp_path / "two.nc"
    res = run(app, "--model", "2d", "--gamma", 1.0, "--eps", 2.0, "--beta", -0.3, "--t-end", 30, "-o", out)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert {"vertical_displacement", "vertical_velocity"} <= set(ds.data_vars)
        assert ds.attrs["gamma"] == 1.0


def test_loss_of_contact_is_reported_and_written(app, tmp_path):
    out = tmp_path / "lost.nc"
    res = run(app, "--eps", 0.5, "--beta", -0.1, "-o", out)
    assert res.exit_code == 0
    assert "loss of contact" in res.output
    with xr.open_dataset(out, decode_times=False) as ds:
        assert ds.attrs["status"] == "loss_of_contact"
        assert "no longer holds" in ds.attrs["status_message"]
        assert ds["time"].values[-1] <= ds.attrs["stop_time"] < 300


@pytest.mark.parametrize("args,field", [
    (["--eps", -3, "--sigma", 0.01, "--beta", -0.1], "eps"),  # Case I: no steady sliding
    (["--eps", 0.5, "--beta", -0.1, "--mu-static", 0.5, "--mu-kinetic", 1.0], "beta"),  # no falling branch
    (["--eps", 0.5, "--sigma", -1], "sigma"),
    (["--eps", 0.5, "--theta", 30], "eps"),
    (["--beta", -0.1], "eps"),
    (["--eps", 0.5, "--method", "Euler"], "method"),
    (["--eps", 0.5, "--rtol", 0], "rtol"),
    (["--eps", 0.5, "--gamma", 1.0], "gamma"),
    (["--eps", 0.5, "--mu0", "nan"], "mu0"),
    (["--eps", 0.5, "--model", "3d"], "model"),
])
def test_bad_input_one_line_exit_2_nothing_written(app, tmp_path, args, field):
    out = tmp_path / "bad.nc"
    res = run(app, *args, "-o", out)
    assert res.exit_code == 2
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}: ")
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_existing_output_needs_overwrite(app, tmp_path):
    out = tmp_path / "x.nc"
    out.write_text("keep me")
    res = run(app, "--eps", 0.9, "--beta", -0.1, "--t-end", 10, "-o", out)
    assert res.exit_code == 2 and res.output.startswith("error: output: ")
    assert out.read_text() == "keep me"
    res = run(app, "--eps", 0.9, "--beta", -0.1, "--t-end", 10, "--overwrite", "-o", out)
    assert res.exit_code == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "completed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.nc"]  # no temporary left


def test_bad_scene(app, tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('name = "s"\nbogus = 1\n')
    out = tmp_path / "o.nc"
    res = run(app, scene, "-o", out)
    assert res.exit_code == 2 and res.output.startswith("error: scene: ")
    assert not out.exists()


def test_figures_render_at_test_quality(tmp_path):
    # the nonlinear figures (Figs. 14-17) at quality "test": written, and deterministic
    from sprag_atlas.simulate.figures import FIGURES

    assert sorted(FIGURES) == ["fig14", "fig15", "fig16", "fig17"]
    params = {}
    for name, spec in FIGURES.items():
        assert spec.name == name and spec.scene == f"{name}.toml" and (SWEEPS / spec.scene).exists()
        out = tmp_path / f"{name}.png"
        params[name] = spec.render(out, "test")
        assert out.stat().st_size > 10_000 and params[name]["quality"] == "test"
    again = tmp_path / "fig14_again.png"
    FIGURES["fig14"].render(again, "test")
    assert again.read_bytes() == (tmp_path / "fig14.png").read_bytes()
    # Fig. 15 shows the Case V stick-slip limit cycle, Fig. 16 the Case II one
    assert params["fig15"]["stick_fraction"] > 0 and params["fig15"]["beta"] == -0.1
    assert params["fig16"]["stick_fraction"] > 0 and params["fig16"]["beta"] == -2.0
