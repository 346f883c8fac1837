"""The command line end to end: sweep / point / info into a temporary folder, reopened
with xarray, and every bad-input case of issue 2 §7 (exit 2, one line, nothing written)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from conftest import NO_DASHBOARD_PORT, listing
from sprag_atlas import __version__
from sprag_atlas.cli import app
from sprag_atlas.scenes import build_scene, scene_from_toml

runner = CliRunner()


def invoke(*args: str):
    return runner.invoke(app, [str(a) for a in args])


SMALL = ["--eps=-3:1:9", "--sigma", "log:0.01:10:5", "--beta=-1,0.5"]


# ---------------------------------------------------------------------------- sweep
def test_sweep_scene_file_with_overrides(tmp_path, sweeps_dir):
    out = tmp_path / "a.nc"
    r = invoke("sweep", sweeps_dir / "example_1d.toml", *SMALL, "--no-progress", "-o", out)
    assert r.exit_code == 0, r.stderr
    assert f"wrote {out}" in r.stdout
    with xr.open_dataset(out) as ds:
        assert ds.regime.dims == ("eps", "sigma", "beta") and ds.regime.shape == (9, 5, 2)
        assert ds.regime.dtype == np.int8
        assert float(ds.mu0) == 0.7
        assert set(ds.data_vars) >= {"regime", "growth_rate", "frequency", "normal_force_ratio"}
        assert ds.attrs["model"] == "1d"
        assert "example_1d.toml" in ds.attrs["history"] and "sweep" in ds.attrs["history"]
        # the stored scene is the effective one (file + flags) and re-reads to the same grid
        again = scene_from_toml(ds.attrs["scene"])
        assert again.shape == (9, 5, 2)
        # the same values as the Python API
        import sprag_atlas

        api = sprag_atlas.sweep(again)
        for name in api.data_vars:
            assert api[name].values.tobytes() == ds[name].values.tobytes(), name
    assert listing(tmp_path) == ["a.nc"]


def test_sweep_from_flags_alone_2d_eigenvalues_float32_zstd(tmp_path):
    out = tmp_path / "b.nc"
    r = invoke(
        "sweep", "--model", "2d", "--theta", "5:175:9", "--gamma", "0.4,1", "--sigma", "0.5",
        "--vars", "regime,eigenvalues", "--dtype", "float32", "--compression", "zstd",
        "--workers", "1", "--chunk-points", "5", "-o", out,
    )
    assert r.exit_code == 0, r.stderr
    with xr.open_dataset(out) as ds:
        assert ds.regime.dims == ("theta", "gamma")  # documented fixed order
        assert ds.eig_real.shape == (9, 2, 4) and ds.eig_real.dtype == np.float32
        assert ds.theta.attrs["units"] == "degree"
        assert float(ds.sigma) == 0.5 and float(ds.beta) == 0.0
        assert ds.regime.encoding["zstd"]


def test_sweep_static(tmp_path, sweeps_dir):
    out = tmp_path / "s.nc"
    r = invoke("sweep", sweeps_dir / "example_static.toml", "--theta", "10:170:17", "--mu0", "0.7,1", "-o", out)
    assert r.exit_code == 0, r.stderr
    with xr.open_dataset(out) as ds:
        # Eq. 2: no steady sliding where mu0 tan(theta) >= 1: for mu0 = 0.7 from 55.0 deg
        # to 90 deg (tan(theta) < 0 beyond 90 deg gives steady sliding again)
        reg = ds.regime.sel(mu0=0.7)
        theta = ds.theta.values
        expected = (theta > 55.0) & (theta <= 90.0)
        assert ((reg.values == 0) == expected).all()


def test_overwrite(tmp_path):
    out = tmp_path / "a.nc"
    assert invoke("sweep", *SMALL, "-o", out).exit_code == 0
    r = invoke("sweep", "--eps=0:1:3", "--sigma", "1,2", "--overwrite", "-o", out)
    assert r.exit_code == 0, r.stderr
    with xr.open_dataset(out) as ds:
        assert ds.regime.shape == (3, 2)
    assert listing(tmp_path) == ["a.nc"]


def test_sweep_on_a_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    out_local, out_remote = tmp_path / "l.nc", tmp_path / "r.nc"
    assert invoke("sweep", *SMALL, "--chunk-points", "7", "-o", out_local).exit_code == 0
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
        host="127.0.0.1", dashboard_address=None, scheduler_kwargs=NO_DASHBOARD_PORT,
    ) as cluster:
        r = invoke("sweep", *SMALL, "--scheduler", cluster.scheduler_address, "-o", out_remote)
    assert r.exit_code == 0, r.stderr
    with xr.open_dataset(out_local) as a, xr.open_dataset(out_remote) as b:
        for name in a.data_vars:
            assert a[name].values.tobytes() == b[name].values.tobytes()


# ---------------------------------------------------------------------------- point
def test_point_json():
    r = invoke("point", "--model", "1d", "--eps", "0.5", "--sigma", "0.3", "--beta=-0.1", "--json")
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("regime", "eigenvalues", "normal_force_ratio", "theta_deg", "eps", "delta"):
        assert key in d
    assert d["regime"] == "spiral_out"  # Case V: -2(1+eps delta)^(3/2)/(1+delta)^2 < beta < 0
    assert len(d["eigenvalues"]) == 2 and all(len(e) == 2 for e in d["eigenvalues"])
    # Eq. 12: eps = 1 - mu0 tan(theta); Eq. 15 with sigma: delta = cos^2(theta)/sigma
    theta = np.radians(d["theta_deg"])
    assert 1 - 0.7 * np.tan(theta) == pytest.approx(0.5, rel=1e-12)
    assert d["delta"] == pytest.approx(np.cos(theta) ** 2 / 0.3, rel=1e-12)
    # Eq. 17: N/L = (1 + delta)/(1 + eps delta)
    assert d["normal_force_ratio"] == pytest.approx((1 + d["delta"]) / (1 + 0.5 * d["delta"]), rel=1e-12)


def test_point_text_and_geometry_by_theta():
    r = invoke("point", "--model", "2d", "--theta", "30", "--sigma", "1", "--gamma", "1")
    assert r.exit_code == 0, r.stderr
    assert "regime" in r.stdout and "eigenvalues" in r.stdout
    assert r.stdout.count("i\n") == 4  # four eigenvalues for the 2-DOF model


def test_point_static_no_steady_sliding_is_valid_json():
    r = invoke("point", "--model", "static", "--theta", "60", "--json")
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)  # strict JSON: no NaN
    assert d["regime"] == "no_steady_sliding"  # 0.7 tan(60 deg) = 1.21 > 1 (Eq. 1)


# ----------------------------------------------------------------------------- info
def test_info(tmp_path):
    out = tmp_path / "a.nc"
    assert invoke("sweep", *SMALL, "-o", out).exit_code == 0
    r = invoke("info", out)
    assert r.exit_code == 0, r.stderr
    for word in ("eps", "sigma", "beta", "mu0", "no_steady_sliding", "spiral_out", "%"):
        assert word in r.stdout
    d = json.loads(invoke("info", out, "--json").stdout)
    assert d["axes"]["eps"] == {"size": 9, "min": -3.0, "max": 1.0, "units": "1"}
    assert d["fixed"] == {"mu0": 0.7}
    assert d["points"] == 9 * 5 * 2
    assert sum(v["fraction"] for v in d["regimes"].values()) == pytest.approx(1.0)
    with xr.open_dataset(out) as ds:
        n0 = int((ds.regime == 0).sum())
    assert d["regimes"]["no_steady_sliding"]["count"] == n0


def test_info_scene_reproduces_the_file(tmp_path, sweeps_dir):
    first = tmp_path / "first.nc"
    r = invoke("sweep", sweeps_dir / "example_2d.toml", "--eps=-2:6:7", "--sigma", "0.1,1", "-o", first)
    assert r.exit_code == 0, r.stderr
    r = invoke("info", first, "--scene")
    assert r.exit_code == 0 and 'model = "2d"' in r.stdout
    scene = tmp_path / "again.toml"
    scene.write_text(r.stdout)
    second = tmp_path / "second.nc"
    assert invoke("sweep", scene, "-o", second).exit_code == 0
    with xr.open_dataset(first) as a, xr.open_dataset(second) as b:
        assert list(a.data_vars) == list(b.data_vars)
        for name in a.variables:
            assert a[name].values.tobytes() == b[name].values.tobytes(), name


# ----------------------------------------------------------------------- help etc.
@pytest.mark.parametrize("command", [[], ["sweep"], ["point"], ["info"]])
def test_help_has_examples(command):
    r = invoke(*command, "--help")
    assert r.exit_code == 0
    assert "Examples:" in r.stdout and "sprag-atlas" in r.stdout


def _help_examples(text: str) -> list[str]:
    """The example command lines of a help text (continuation lines joined)."""
    lines = text.split("Examples:", 1)[1].split("\n\n", 1)[0].splitlines()
    examples: list[str] = []
    for line in (ln.strip() for ln in lines if ln.strip()):
        if examples and examples[-1].endswith("\\"):
            examples[-1] = examples[-1][:-1] + line
        else:
            examples.append(line)
    return examples


def _commands(words: list[str]) -> list[list[str]]:
    """The sprag-atlas commands of a shell line (split at |, &&, ;, without > FILE)."""
    out, cur, skip = [], [], False
    for w in words + [";"]:
        if skip:
            skip = False
        elif w == ">":
            skip = True
        elif w in ("|", "&&", ";"):
            if cur and cur[0] == "sprag-atlas":
                out.append(cur)
            cur = []
        else:
            cur.append(w)
    return out


def test_every_help_example_is_one_command_line_with_known_options():
    # before: a backslash in design's help, not escaped, joined two lines of an example
    # into one with a run of spaces in it
    import shlex

    import typer

    names = sorted(typer.main.get_command(app).commands)
    assert {"sweep", "design", "plot", "atlas"} <= set(names)
    seen = 0
    for name in names:
        text = invoke(name, "--help").stdout
        if "Examples:" not in text:
            continue
        for example in _help_examples(text):
            command = example.split("  #")[0].strip()  # a comment after two spaces
            assert command.startswith("sprag-atlas "), (name, example)
            assert "   " not in command, (name, example)
            for words in _commands(shlex.split(command)):
                r = invoke(*words[1:], "--help")  # parses every option, runs nothing
                assert r.exit_code == 0, (name, example, r.stderr)
                seen += 1
    assert seen >= len(names)


def test_info_keeps_a_column_for_long_fixed_names(tmp_path):
    # before: "time_scale= 0.00158" (a design file's names are longer than the column)
    import re

    out = tmp_path / "d.nc"
    assert invoke("design", "--model", "1d", "--m", "0.5", "--k", "1e5", "--k2", "2e5", "--L", "1000",
                  "--mu0", "0.5", "--C-mu=-0.01", "--theta", "10:170:5", "-o", out).exit_code == 0
    lines = invoke("info", out).stdout.splitlines()
    fixed = lines[lines.index("fixed") + 1:lines.index(next(x for x in lines if x.startswith("variables")))]
    assert any(x.split()[0] == "time_scale" for x in fixed)
    assert all(re.fullmatch(r"  \S+ += \S+", x) for x in fixed), fixed
    assert len({x.index("=") for x in fixed}) == 1  # one column


def test_info_describes_a_simulation_file_and_gives_back_its_scene(tmp_path):
    # before: "error: file: ...: axis 'time' is not numeric (dtype datetime64[ns])"
    run = tmp_path / "run.nc"
    assert invoke("simulate", "--mu0", "0.7", "--beta=-0.1", "--sigma", "0.3", "--eps", "0.9",
                  "-o", run).exit_code == 0
    r = invoke("info", run)
    assert r.exit_code == 0, r.stderr
    lines = dict(line.split(None, 1) for line in r.stdout.splitlines())
    assert lines["model"] == "1d" and "method event-driven" in lines["run"] and "t = 0 .. 300 s" in lines["run"]
    assert "beta = -0.1" in lines["point"] and "displacement" in lines["variables"]
    assert lines["cycle"].startswith("period ")
    d = json.loads(invoke("info", run, "--json").stdout)
    assert d["kind"] == "simulation" and d["samples"] > 1000 and d["limit_cycle"]["period"] > 0
    again = tmp_path / "again.toml"
    again.write_text(invoke("info", run, "--scene").stdout)
    assert invoke("simulate", again, "-o", tmp_path / "again.nc").exit_code == 0
    with xr.open_dataset(run) as a, xr.open_dataset(tmp_path / "again.nc") as b:
        assert a.displacement.values.tobytes() == b.displacement.values.tobytes()
    r = invoke("info", run, "--intervals", "eps")
    assert r.exit_code == 2 and "simulation file" in r.stderr


def test_version():
    r = invoke("--version")
    assert r.exit_code == 0 and r.stdout.strip() == f"sprag-atlas {__version__}"


def test_console_script(tmp_path):
    exe = os.path.join(os.path.dirname(sys.executable), "sprag-atlas")
    if not os.path.exists(exe):
        pytest.skip("console script not installed")
    ok = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and __version__ in ok.stdout
    bad = subprocess.run(
        [exe, "sweep", "--eps=0:1:3", "--sigma=-1", "-o", str(tmp_path / "x.nc")],
        capture_output=True, text=True, timeout=60,
    )
    assert bad.returncode == 2
    assert bad.stderr == "error: sigma: must be > 0, got -1\n"
    assert listing(tmp_path) == []


# ------------------------------------------------------------------- bad input §7
BAD_SWEEPS = [
    (["--eps=0:1:3", "--sigma", "0"], "sigma"),
    (["--eps=0:1:3", "--sigma=-1"], "sigma"),
    (["--model", "2d", "--eps=0:1:3", "--gamma", "0"], "gamma"),
    (["--model", "2d", "--eps=0:1:3", "--gamma=-1,1"], "gamma"),
    (["--eps=0:1:3", "--mu0", "0"], "mu0"),
    (["--eps=0:1:3", "--mu0=-0.5"], "mu0"),
    (["--eps", "nan,1"], "eps"),
    (["--eps=0:1:3", "--beta", "inf"], "beta"),
    (["--theta", "0:90:3"], "theta"),
    (["--theta", "90,180"], "theta"),
    (["--theta", "200"], "theta"),
    (["--eps=0:1:3", "--theta", "10,20"], "eps"),
    (["--eps", ""], "eps"),
    (["--eps", "0:1:0"], "eps"),
    (["--eps", "0:1"], "eps"),
    (["--eps", "1:2:x"], "eps"),
    (["--eps", "1,,2"], "eps"),
    (["--eps", "log:-1:1:3"], "eps"),
    (["--eps=0:1:3", "--vars", "regime,foo"], "vars"),
    (["--eps=0:1:3", "--vars", ""], "vars"),
    (["--model", "static", "--eps=0:1:3", "--vars", "growth_rate"], "vars"),
    (["--model", "1d", "--eps=0:1:3", "--gamma", "1"], "gamma"),
    (["--model", "3d", "--eps=0:1:3"], "model"),
    (["--sigma", "0.1,1"], "eps"),
    (["--eps", "0.5"], "axes"),
    (["--eps=0:1:3", "--workers", "0"], "workers"),
    (["--eps=0:1:3", "--workers", "two"], "workers"),
    (["--eps=0:1:3", "--chunk-points", "0"], "chunk_points"),
    (["--eps=0:1:3", "--scheduler", "nowhere"], "scheduler"),
    (["--eps=0:1:3", "--compression", "gzip"], "compression"),
    (["--eps=0:1:3", "--dtype", "float16"], "dtype"),
    (["--eps=0:1:3", "--frobnicate"], "usage"),
]


def assert_one_line_error(r, field):
    assert r.exit_code == 2, (r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"error: {field}: "), lines[0]
    assert "Traceback" not in r.stderr and r.stdout == ""


@pytest.mark.parametrize("args,field", BAD_SWEEPS, ids=[" ".join(a) for a, _ in BAD_SWEEPS])
def test_bad_sweep_input(tmp_path, args, field):
    r = invoke("sweep", *args, "-o", tmp_path / "out.nc")
    assert_one_line_error(r, field)
    assert listing(tmp_path) == []  # nothing written


def test_missing_output_option(tmp_path):
    r = invoke("sweep", "--eps=0:1:3")
    assert_one_line_error(r, "output")


def test_existing_output_is_not_clobbered(tmp_path):
    out = tmp_path / "a.nc"
    out.write_bytes(b"precious")
    r = invoke("sweep", *SMALL, "-o", out)
    assert_one_line_error(r, "output")
    assert "--overwrite" in r.stderr
    assert out.read_bytes() == b"precious" and listing(tmp_path) == ["a.nc"]


def test_output_directory_missing(tmp_path):
    r = invoke("sweep", *SMALL, "-o", tmp_path / "no" / "a.nc")
    assert_one_line_error(r, "output")


SCENE_FILES = [
    ("model = \n", "scene"),  # invalid TOML
    ("model='1d'\n[axes]\nfoo='1,2'\n", "axes"),  # unknown axis
    ("model='1d'\n[axes]\neps='0:1:3'\ngamma=1\n", "gamma"),  # gamma for the 1d model
    ("model='1d'\n[axes]\neps='0:1:3'\n[fixed]\nsigma=-1\n", "sigma"),
    ("model='1d'\noutputs=['bogus']\n[axes]\neps='0:1:3'\n", "outputs"),
]


@pytest.mark.parametrize("text,field", SCENE_FILES)
def test_bad_scene_files(tmp_path, text, field):
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    r = invoke("sweep", scene, "-o", tmp_path / "out.nc")
    assert_one_line_error(r, field)
    assert listing(tmp_path) == ["scene.toml"]


def test_unreadable_scene_files(tmp_path):
    assert_one_line_error(invoke("sweep", tmp_path / "none.toml", "-o", tmp_path / "o.nc"), "scene")
    assert_one_line_error(invoke("sweep", tmp_path, "-o", tmp_path / "o.nc"), "scene")
    assert listing(tmp_path) == []


@pytest.mark.parametrize(
    "args,field",
    [
        (["--eps", "0.5", "--sigma", "0"], "sigma"),
        (["--eps", "0.5", "--theta", "20"], "eps"),
        (["--theta", "180"], "theta"),
        (["--eps", "0:1:3"], "eps"),
        (["--model", "1d", "--eps", "0.5", "--gamma", "1"], "gamma"),
        (["--model", "2d", "--eps", "0.5", "--gamma", "-1"], "gamma"),
        (["--eps", "nan"], "eps"),
        (["--model", "5d", "--eps", "0.5"], "model"),
        ([], "eps"),
    ],
)
def test_bad_point_input(args, field):
    assert_one_line_error(invoke("point", *args), field)


def test_bad_info_input(tmp_path):
    assert_one_line_error(invoke("info", tmp_path / "none.nc"), "file")
    junk = tmp_path / "junk.nc"
    junk.write_text("not netcdf")
    assert_one_line_error(invoke("info", junk), "file")
    # NetCDF, but not an atlas
    import netCDF4

    other = tmp_path / "other.nc"
    with netCDF4.Dataset(other, "w") as nc:
        nc.createDimension("x", 2)
    assert_one_line_error(invoke("info", other), "file")


def test_scene_defaults_documented_in_help():
    r = invoke("sweep", "--help")
    assert "default: 0.7" in r.stdout  # mu0 default, matching scenes.DEFAULTS (issue 29: "[default: X]", as every help)
    assert build_scene(eps="0:1:3").fixed["mu0"] == 0.7


# ------------------------------------------------- paper statements, end to end
def test_sprag_angles_near_55_and_90_degrees(tmp_path):
    # Sec. 3.1: "In this example of mu0 = 0.7, as sigma goes to zero, the sprag angles
    # are approximately 55 and 90 deg, where the steady-sliding equilibrium does not
    # exist between 55 and 90 deg." atan(1/0.7) = 55.0 deg.
    out = tmp_path / "angles.nc"
    r = invoke("sweep", "--model", "1d", "--theta", "0.5:179.5:180", "--sigma", "1e-6,1e-4",
               "--beta", "0", "--vars", "regime", "-o", out)
    assert r.exit_code == 0, r.stderr
    with xr.open_dataset(out) as ds:
        theta = ds.theta.values
        for sigma in (1e-6, 1e-4):
            none = ds.regime.sel(sigma=sigma).values == 0
            np.testing.assert_array_equal(none, (theta > 55.0) & (theta < 90.0))
            # beta = 0: a centre wherever steady sliding exists, exactly (no tolerance)
            assert (ds.regime.sel(sigma=sigma).values[~none] == 5).all()


def test_2d_sprag_region_tends_to_the_1d_one_as_gamma_grows(tmp_path):
    # Eq. 35 -> Eq. 16 as gamma -> infinity (Sec. 2.2, Fig. 12)
    args = ["--eps=-3:1:81", "--sigma", "log:0.01:1:41", "--vars", "regime"]
    assert invoke("sweep", "--model", "1d", *args, "-o", tmp_path / "a.nc").exit_code == 0
    assert invoke("sweep", "--model", "2d", "--gamma", "1e9", *args, "-o", tmp_path / "b.nc").exit_code == 0
    assert invoke("sweep", "--model", "2d", "--gamma", "0.4", *args, "-o", tmp_path / "c.nc").exit_code == 0
    with xr.open_dataset(tmp_path / "a.nc") as a, xr.open_dataset(tmp_path / "b.nc") as b, \
            xr.open_dataset(tmp_path / "c.nc") as c:
        one_d = a.regime.values == 0
        stiff = b.regime.values == 0
        soft = c.regime.values == 0
        assert one_d.sum() > 0
        np.testing.assert_array_equal(stiff, one_d)
        # a softer contact needs a smaller sigma to sprag: its region lies inside (Sec. 3.2)
        assert soft.sum() < one_d.sum() and not (soft & ~one_d).any()


def test_every_command_names_its_own_command_line_in_history(tmp_path):
    # one mechanism for all (store.history_line reads what the CLI was given): before,
    # simulate and design wrote this process's sys.argv (pytest's, here), sweep and the
    # tracer their own copies of the invocation
    from sprag_atlas.store import open_series

    runs = {
        "sweep": ["sweep", *SMALL, "--no-progress", "-o", tmp_path / "a.nc"],
        "simulate": ["simulate", "--eps", "0.9", "--beta=-0.1", "--t-end", "40", "--no-settle",
                     "-o", tmp_path / "s.nc"],
        "critical": ["critical", "--model", "1d", "--eps=-4:2:2", "--sigma", "0.3", "--beta=-1",
                     "--along", "eps", "-o", tmp_path / "c.nc"],
    }
    for name, args in runs.items():
        r = invoke(*args)
        assert r.exit_code == 0, (name, r.stderr)
        opener = open_series if name == "simulate" else xr.open_dataset
        with opener(args[-1]) as ds:
            history = ds.attrs["history"]
        assert history.split(": ", 1)[1] == "sprag-atlas " + " ".join(str(a) for a in args), history


# ------------------------------------------------------------------ dampers (issue 27)
DAMPED = ["--model", "2d", "--theta", "10:170:9", "--beta=-0.1:0.1:5", "--mu0", "0.5", "--sigma", "0.5",
          "--gamma", "2", "--zeta-x", "0,0.02", "--zeta-y", "0.02"]


def test_the_dampers_through_sweep_info_scene_export_and_plot(tmp_path):
    first = tmp_path / "d.nc"
    r = invoke("sweep", *DAMPED, "--vars", "regime,stability,growth_rate", "-o", first)
    assert r.exit_code == 0, r.stderr
    with xr.open_dataset(first) as ds:
        assert ds.zeta_x.values.tolist() == [0.0, 0.02] and float(ds.zeta_y) == 0.02
        assert ds.zeta_x.attrs["long_name"].startswith("structural damping ratio")
        # the damped slice is the models' own evaluation at those dampers
        from sprag_atlas.models import evaluate_grid
        ref = evaluate_grid("2d", [("theta", ds.theta.values), ("beta", ds.beta.values)],
                            {"mu0": 0.5, "sigma": 0.5, "gamma": 2.0, "zeta_x": 0.02, "zeta_y": 0.02},
                            ("regime", "stability"))
        assert np.array_equal(ds.stability.sel(zeta_x=0.02).values, ref["stability"])
    info = invoke("info", first)
    assert info.exit_code == 0 and "zeta_x" in info.stdout and "zeta_y" in info.stdout
    scene = tmp_path / "again.toml"
    scene.write_text(invoke("info", first, "--scene").stdout)
    second = tmp_path / "again.nc"
    assert invoke("sweep", scene, "-o", second).exit_code == 0
    with xr.open_dataset(first) as a, xr.open_dataset(second) as b:
        for name in a.variables:
            assert a[name].values.tobytes() == b[name].values.tobytes(), name
    csv_path = tmp_path / "d.csv"
    assert invoke("export", first, "-o", csv_path).exit_code == 0
    assert "zeta_x" in csv_path.read_text().splitlines()[0]
    r = invoke("plot", first, "--var", "stability", "--sel", "zeta_x=0.02", "-o", tmp_path / "d.png")
    assert r.exit_code == 0, r.stderr


def test_point_and_the_api_take_the_dampers():
    import sprag_atlas

    r = invoke("point", "--model", "2d", "--theta", "20", "--mu0", "0.5", "--sigma", "0.5", "--gamma", "2",
               "--beta=-0.0353553", "--zeta-x", "0.0707107", "--zeta-y", "0.0707107", "--json")
    assert r.exit_code == 0, r.stderr
    got = json.loads(r.stdout)
    assert got["stability"] == "stable" and got["zeta_x"] == 0.0707107
    api = sprag_atlas.point("2d", theta=20, mu0=0.5, sigma=0.5, gamma=2, beta=-0.0353553, zeta_x=0.0707107,
                            zeta_y=0.0707107)
    assert api["eigenvalues"] == got["eigenvalues"]
    from sprag_atlas.errors import InputError
    with pytest.raises(InputError, match="unknown parameter"):
        sprag_atlas.point("1d", eps=0.5, zeta=0.1)
    r = invoke("point", "--model", "1d", "--eps", "0.5", "--zeta-y", "0.1")
    assert r.exit_code == 2 and r.stderr.startswith("error: zeta_y: the 1d model has no normal damper")
    r = invoke("point", "--model", "1d", "--eps", "0.5", "--zeta-x=-0.1")
    assert r.exit_code == 2 and "zeta_x: must be >= 0" in r.stderr


def test_boundaries_over_a_damper_axis(tmp_path):
    out = tmp_path / "b.csv"
    r = invoke("boundaries", "--model", "1d", "--eps=-0.5:1.5:2", "--zeta-x", "log:0.001:10:2", "--beta=-0.3",
               "--x", "eps", "--y", "zeta_x", "--format", "csv", "-o", out)
    assert r.exit_code == 0, r.stderr
    assert "spiral_out" in out.read_text() and "spiral_in" in out.read_text()


def test_plot_without_var_draws_a_file_without_regime(tmp_path):
    """plot's default --var is the regime, or the file's first variable where it has none
    (a sweep of other outputs, a nonlinear atlas): was 'regime' is not in the file."""
    from sprag_atlas.plot.maps import default_variable

    made = {"g.nc": ("--vars", "growth_rate"), "n.nc": ("--vars", "response,cycle_period"),
            "r.nc": ("--vars", "growth_rate,regime")}
    expected = {"g.nc": "growth_rate", "n.nc": "response", "r.nc": "regime"}
    for name, vars_ in made.items():
        nc = tmp_path / name
        r = invoke("sweep", "--eps=-0.5:1.5:5", "--beta=-1:-0.2:4", "--mu0", "0.7", "--sigma", "0.3", *vars_, "-o", nc)
        assert r.exit_code == 0, r.stderr
        with xr.open_dataset(nc) as ds:
            assert default_variable(ds) == expected[name]
        r = invoke("plot", nc, "-o", tmp_path / f"{name}.png")
        assert r.exit_code == 0, r.stderr
        assert (tmp_path / f"{name}.png").stat().st_size > 0
