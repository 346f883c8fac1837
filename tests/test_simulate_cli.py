"""The ``simulate`` command end to end: NetCDF written in a temporary folder and reopened."""

import json
import pathlib

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

SWEEPS = pathlib.Path(__file__).resolve().parents[1] / "sweeps"


@pytest.fixture(scope="module")
def app():
    # the package's app: "simulate" as registered by sprag_atlas.cli, with its one-line errors
    from sprag_atlas.cli import app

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
    # the public reader: the same file, time in plain seconds (not decoded to dates)
    import sprag_atlas

    with sprag_atlas.open_simulation(out) as sim, xr.open_dataset(out, decode_times=False) as raw:
        assert sim.time.dtype == np.float64 and float(sim.time[-1]) == float(raw.time[-1])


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
        assert ds.attrs["status"] == "contact_lost"
        assert "no longer holds" in ds.attrs["status_message"]
        assert ds["time"].values[-1] <= ds.attrs["stop_time"] < 300


#: tests/test_batch_2d.py's stuck point: the sprag under stiction with a stiff contact
STUCK_2D = ["--model", "2d", "--gamma", 100, "--zeta-y", 0.1, "--mu0", 0.7, "--beta=-0.5", "--sigma", 0.05, "--eps", 0]


def test_a_2dof_stick_that_never_ends_says_stuck_everywhere(app, tmp_path):
    # was "completed" (file, --json, no warning) where the nonlinear sweep says stuck
    out = tmp_path / "stuck.nc"
    res = run(app, *STUCK_2D, "--t-end", 60, "--no-settle", "-o", out)
    assert res.exit_code == 0, res.output
    warning = [line for line in res.stderr.splitlines() if line.startswith("warning:")]
    assert len(warning) == 1 and warning[0].startswith("warning: stuck from t = ") and "never ends" in warning[0]
    with xr.open_dataset(out, decode_times=False) as ds:
        assert ds.attrs["status"] == "stuck" and ds.attrs["status_message"] == warning[0].removeprefix("warning: ")
    res = run(app, *STUCK_2D, "--t-end", 60, "--json", "-o", tmp_path / "settled.nc")
    report = json.loads(res.stdout)
    assert report["status"] == "stuck" and report["settling"]["state"] == "stuck" and report["settling"]["settled"]
    with xr.open_dataset(tmp_path / "settled.nc", decode_times=False) as ds:
        assert ds.attrs["settling"] == "stuck" and ds.attrs["settling_message"] == "settled: stuck by t = 60 tau"


def test_a_file_of_the_former_words_reads_as_written(app, tmp_path):
    # series written before the words were the response flags' (loss_of_contact, limit_cycle,
    # not_settled) open, and info shows what they said; a word of neither vocabulary is refused
    from sprag_atlas.cli import app as cli
    from sprag_atlas.store import open_series

    out = tmp_path / "old.nc"
    assert run(app, "--eps", 0.5, "--beta", -0.1, "-o", out).exit_code == 0
    with xr.open_dataset(out, decode_times=False) as ds:
        old = ds.load()
    old.attrs.update(status="loss_of_contact", settling="loss_of_contact",
                     settling_message="settled: loss of contact by t = 22.6 tau")
    old.to_netcdf(tmp_path / "former.nc")
    with open_series(tmp_path / "former.nc") as ds:
        assert ds.attrs["status"] == "loss_of_contact" and ds.attrs["settling"] == "loss_of_contact"
    info = CliRunner().invoke(cli, ["info", str(tmp_path / "former.nc")])
    assert info.exit_code == 0 and "settled: loss of contact by t = 22.6 tau" in info.output
    for key in ("status", "settling"):
        bad = old.copy()
        bad.attrs[key] = "exploded"
        bad.to_netcdf(tmp_path / f"bad_{key}.nc")
        res = CliRunner().invoke(cli, ["info", str(tmp_path / f"bad_{key}.nc")])
        assert res.exit_code == 2 and res.stderr.startswith("error: file: ") and len(res.stderr.splitlines()) == 1
        assert f"attribute '{key}' is 'exploded'" in res.stderr


def test_the_pages_words_of_a_run_are_the_vocabularys():
    # docs/commands/simulate.md's table of status and settling words: the vocabulary's, which
    # are the response flags' (one vocabulary for a run and a sweep's point)
    from sprag_atlas import vocabulary as V

    page = (SWEEPS.parent / "docs" / "commands" / "simulate.md").read_text(encoding="utf-8")
    rows = {line.split("|")[1].split("`")[1]: line.split("|")[2] for line in page.splitlines()
            if line.startswith("| `status`") or line.startswith("| `settling`")}
    words = {k: tuple(w.strip("` ") for w in v.split(",")) for k, v in rows.items()}
    assert words == {"status": V.RUN_STATUSES, "settling": V.SETTLING_STATES}
    assert set(V.RUN_STATUSES[1:]) <= set(V.SETTLING_STATES) <= set(V.RESPONSE_FLAGS)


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
    from sprag_atlas.plot.nonlinear import FIGURES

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


# ------------------------------------------------------------- bounded runs (issue 10, part 4)
def _one_error_line(res, field):
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2, res.output
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}: "), res.output
    return lines[0]


@pytest.mark.timeout(60)
@pytest.mark.parametrize("args", [["--t-end", "1e12"], ["--output-step", "1e-300"],
                                  ["--t-end", "1e300", "--output-step", "1e-300"]])
def test_too_many_samples_is_refused_up_front(app, tmp_path, args):
    # before: numpy allocation tracebacks (146 TiB for --t-end 1e12; "Maximum allowed size
    # exceeded" for --output-step 1e-300)
    out = tmp_path / "big.nc"
    line = _one_error_line(run(app, "--eps", 0.9, "--beta=-0.1", *args, "-o", out), "output_step")
    assert "samples" in line and "--max-samples" in line and "--output-step" in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.timeout(60)
def test_max_samples_sets_the_limit(app, tmp_path):
    out = tmp_path / "s.nc"
    # t_end 10 at output_step 0.05: 201 samples
    line = _one_error_line(run(app, "--eps", 0.9, "--beta=-0.1", "--t-end", 10, "--max-samples", 200, "-o", out),
                           "output_step")
    assert "201 samples" in line and "max_samples = 200" in line and not out.exists()
    res = run(app, "--eps", 0.9, "--beta=-0.1", "--t-end", 10, "--max-samples", 201, "-o", out)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert ds.sizes["time"] == 201


@pytest.mark.timeout(60)
@pytest.mark.parametrize("args,field", [
    (["--beta=-1e300", "--method", "LSODA"], "beta"),  # before: > 10 min, 1.7 GB
    (["--beta=1e-300"], "beta"),
    (["--sigma", "1e13", "--beta=-0.1"], "sigma"),
    (["--model", "2d", "--gamma", "1e-13", "--beta=-0.1"], "gamma"),
    (["--beta=-0.1", "--max-steps", "0"], "max_steps"),
    (["--beta=-0.1", "--max-steps", "1.5"], "max_steps"),
    (["--beta=-0.1", "--max-samples", "many"], "max_samples"),
])
def test_out_of_range_values_are_refused_up_front(app, tmp_path, args, field):
    line = _one_error_line(run(app, "--eps", 0.9, *args, "-o", tmp_path / "r.nc"), field)
    if field in ("beta", "sigma", "gamma"):
        assert "outside the supported range" in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.timeout(60)
def test_stiff_contact_is_refused_up_front(app, tmp_path):
    # before: > 90 s (the fast vertical mode of a gamma = 1e8 contact needs 3.5e6 steps)
    line = _one_error_line(run(app, "--model", "2d", "--gamma", "1e8", "--eps", 0.9, "--beta=-0.1",
                               "-o", tmp_path / "g.nc"), "max_steps")
    assert "needs at least 3486911 steps" in line and "--model 1d" in line and "--max-steps" in line
    assert "--method Radau" in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.timeout(120)
@pytest.mark.parametrize("method", ["event-driven", "RK45", "DOP853", "Radau", "BDF", "LSODA"])
def test_step_budget_ends_the_run_with_one_line(app, tmp_path, method):
    out = tmp_path / "b.nc"
    # within the up-front bound (t_end/step cap: 51 steps for 40 tau), beyond what the run takes
    t_end, budget = (100, 40) if method == "event-driven" else (40, 55)
    line = _one_error_line(run(app, "--eps", 0.9, "--beta=-0.1", "--method", method, "--t-end", t_end,
                               "--max-steps", budget, "-o", out), "max_steps")
    assert line.startswith(f"error: max_steps: the integration took more than {budget} steps by t = ")
    assert line.endswith("; raise --max-steps or shorten --t-end")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.timeout(60)
def test_step_budget_from_the_scene(app, tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('name = "s"\n[fixed]\neps = 0.9\nbeta = -0.1\n[simulate]\nt_end = 20.0\nmax_steps = 5\n')
    out = tmp_path / "o.nc"
    _one_error_line(run(app, scene, "-o", out), "max_steps")
    assert not out.exists()
    res = run(app, scene, "--max-steps", "2e5", "--json", "-o", out)  # the flag replaces the scene's value
    assert res.exit_code == 0, res.output
    assert 5 < json.loads(res.output)["steps"] <= 200_000
    scene.write_text('name = "s"\n[fixed]\neps = 0.9\nbeta = -0.1\n[simulate]\nmax_steps = "many"\n')
    _one_error_line(run(app, scene, "-o", tmp_path / "p.nc"), "max_steps")


class _Terminal:
    """A stderr that says it is a terminal, recording what is written."""

    def __init__(self):
        self.text = ""

    def isatty(self):
        return True

    def write(self, s):
        self.text += s

    def flush(self):
        pass


@pytest.mark.timeout(60)
def test_progress_bar_on_a_terminal(monkeypatch):
    import sys

    from sprag_atlas.commands import simulate as commands
    from sprag_atlas.scenes import SimulationScene

    tty = _Terminal()
    monkeypatch.setattr(sys, "stderr", tty)
    monkeypatch.setattr(commands, "PROGRESS_DELAY", 0.0)
    point = {"eps": 0.9, "beta": -0.1}
    commands.run_simulation(SimulationScene(), point, {}, {"t_end": 40.0}, progress=True)
    assert "\r[" in tty.text and "t = 40 / 40 tau" in tty.text and tty.text.endswith("\n")
    assert "100.0%" in tty.text
    # a failure erases the bar: the error is then the only line
    tty.text = ""
    with pytest.raises(commands.InputError):
        commands.run_simulation(SimulationScene(), point, {}, {"t_end": 40.0, "max_steps": 30}, progress=True)
    assert tty.text.endswith("\r\033[K")
    # short runs (under PROGRESS_DELAY) and non-terminals print nothing
    monkeypatch.setattr(commands, "PROGRESS_DELAY", 60.0)
    tty.text = ""
    commands.run_simulation(SimulationScene(), point, {}, {"t_end": 10.0}, progress=True)
    assert tty.text == ""


@pytest.mark.timeout(90)
def test_stiff_decay_runs_with_an_implicit_method_and_explicit_ones_get_a_hint(app, tmp_path):
    # beta = 1e8: eigenvalues about -1e8 and -1e-8 per tau (over-damped). Before, the step cap
    # came from |lambda| (2e10 steps for any method); now only oscillations cap the step
    out = tmp_path / "stiff.nc"
    res = run(app, "--eps", 0.9, "--beta=1e8", "--method", "LSODA", "--t-end", 50, "-o", out)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "completed" and ds.sizes["time"] == 1001
    line = _one_error_line(run(app, "--eps", 0.9, "--beta=1e8", "--max-steps", 1000, "-o", tmp_path / "e.nc"),
                           "max_steps")
    assert "the linearised system is stiff" in line and "--method LSODA" in line


def test_help_states_the_defaults_the_run_uses():
    # the flags' help text names integrate's and realise's defaults, not copies of them
    import inspect

    from sprag_atlas.commands import simulate as commands

    helps = {n: p.default.help for n, p in inspect.signature(commands.simulate).parameters.items()
             if p.default is not inspect.Parameter.empty}  # (the typer.Context the command takes has none)
    # a run goes on until it settles, --t-end its maximum (issue 12): both defaults named
    # (issue 29: in Typer's own "[default: X]" style, as every other help)
    assert helps["t_end"] == ("Longest run in tau = t sqrt(k2/m) [default: 3000]; "
                              "with --no-settle the run's length [default: 300].")
    assert helps["output_step"] == "Sampling step in tau [default: 0.05]."
    assert helps["alpha"] == "Eq. 53's regularisation rate [s/m] [default: 100]."
