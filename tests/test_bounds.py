"""Inputs no one listed (issue 25): every one bounded, refused in one line ``error:
FIELD: ...`` with exit 2 and nothing written -- or run, in bounded time and memory.

Traced axes are only their ends; a file-size limit is a full target; a critical run
without a crossing writes its table; scene files are regular, small and shallow; every
input gets the main input's checks; simulate applies the supported ranges; free text is
bounded; the dry run counts blocks and the nonlinear options; a temporary name fits
NAME_MAX; design --simulate advises what design has; a 1_0 is no number.
"""

from __future__ import annotations

import os
import resource
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import listing
from sprag_atlas import costs
from sprag_atlas.cli import app

runner = CliRunner()
#: a test of a hang that is fixed must not hang when it comes back
pytestmark = pytest.mark.timeout(300)


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def refused(r, field, words=""):
    lines = r.stderr.splitlines()
    assert r.exit_code == 2, (r.stdout, r.stderr, r.exception)
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}: "), r.stderr
    assert words in lines[0], lines[0]


@pytest.fixture
def no_axis_built(monkeypatch):
    """Fail if a range of more than 10^6 values is built (np.linspace / np.logspace)."""
    linspace, logspace = np.linspace, np.logspace

    def guard(build):
        def call(start, stop, num=50, *args, **kwargs):
            assert num <= 10**6, f"an axis of {num} values was built"
            return build(start, stop, num, *args, **kwargs)
        return call

    monkeypatch.setattr(np, "linspace", guard(linspace))
    monkeypatch.setattr(np, "logspace", guard(logspace))


# ---------------------------------------------------------------- 1. traced axes
def test_a_traced_axis_is_its_ends_and_its_resolution(tmp_path, no_axis_built):
    # was: a 63-line _ArrayMemoryError (7.28 TiB); 10^8 values: 3.7 GB and 145 s
    out = tmp_path / "b.nc"
    r = invoke("boundaries", "--model", "1d", "--eps=-3:1:1000000000000", "--sigma", "log:0.01:10:2", "--beta=-1",
               "--x", "eps", "--y", "sigma", "--resolution", "0.25", "--refine", "1", "-o", out)
    assert r.exit_code == 0, r.stderr
    r = invoke("info", out, "--scene")  # the scene as written, not as two ends
    assert "-3:1:1000000000000" in r.stdout


def test_the_points_not_traced_are_refused_before_they_are_built(tmp_path, no_axis_built):
    # was: 1.37 GB before the refusal
    r = invoke("critical", "--model", "1d", "--eps=-4:2:2", "--sigma", "0.1:1:100000000", "--beta=-1",
               "--along", "eps", "-o", tmp_path / "c.nc")
    refused(r, "resolution", "first-pass evaluations")
    r = invoke("critical", "--model", "1d", "--eps=-4:2:2", "--sigma", "0.1:1:10000000000000", "--beta=-1",
               "--along", "eps", "-o", tmp_path / "c.nc")
    refused(r, "max_points", "--max-points")
    r = invoke("boundaries", "--model", "1d", "--eps=-3:1:2", "--sigma", "log:0.01:10:2", "--beta=-1:1:1000",
               "--x", "eps", "--y", "sigma", "--max-points", "100", "-o", tmp_path / "b.nc")
    refused(r, "max_points", "more than max_points 100")
    r = invoke("boundaries", "--model", "1d", "--eps=-3:1:1000000000000", "--sigma", "log:0.01:10:2", "--beta=-1",
               "--y", "sigma", "-o", tmp_path / "b.nc")
    refused(r, "x", "missing")
    assert listing(tmp_path) == []


# ---------------------------------------------------------- 2. a file-size limit
@pytest.fixture
def file_size_limit():
    """This process's file-size limit at 64 kB (Python ignores SIGXFSZ: writes get EFBIG)."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))


@pytest.mark.parametrize("args", [
    ["sweep", "--eps=-3:1:100", "--sigma", "log:0.01:10:100", "--no-progress"],
    ["design", "--model", "2d", "--m", "0.5", "--k", "1e5:2e5:100", "--k2", "2e5", "--kc", "4e5", "--L", "1000",
     "--mu0", "0.5", "--C-mu=-0.01", "--theta", "10:170:100"],
])
def test_a_write_past_the_file_size_limit_is_file_too_large(tmp_path, file_size_limit, args):
    # was: a 54-57-line RuntimeError: NetCDF: HDF error
    r = invoke(*args, "-o", tmp_path / "big.nc")
    refused(r, "output", "file too large")
    assert listing(tmp_path) == []


# ------------------------------------------------------ 4. critical, no crossing
def test_a_critical_run_without_a_crossing_writes_its_table(tmp_path):
    # was: ValueError: cannot reshape array of size 0
    csv = tmp_path / "c.csv"
    r = invoke("critical", "--model", "1d", "--eps", "0.5:0.6:2", "--sigma", "0.3,0.4", "--beta", "0.1",
               "--along", "eps", "--resolution", "0.25", "-o", csv, "--format", "csv")
    assert r.exit_code == 0, r.stderr
    assert "0 crossings along eps at 2 points" in r.stdout
    assert csv.read_text().count("\n") == 1  # the header
    nc = tmp_path / "c.nc"
    assert invoke("critical", "--model", "1d", "--eps", "0.5:0.6:2", "--sigma", "0.3,0.4", "--beta", "0.1",
                  "--along", "eps", "--resolution", "0.25", "-o", nc).exit_code == 0
    r = invoke("export", nc, "-o", tmp_path / "e.csv")
    assert r.exit_code == 0 and "0 rows" in r.stdout, r.stderr


# ---------------------------------------------------------------- 5. scene files
@pytest.mark.parametrize("command", ["sweep", "simulate", "design", "boundaries", "critical"])
def test_a_scene_that_is_no_regular_file_is_refused_at_once(tmp_path, command):
    # was: a FIFO hung for ever; /dev/zero read until memory ran out
    fifo = tmp_path / "s.toml"
    os.mkfifo(fifo)
    for scene in (fifo, "/dev/zero"):
        refused(invoke(command, scene, "-o", tmp_path / "x.nc"), "scene", "not a regular file")
    assert listing(tmp_path) == ["s.toml"]


def test_a_scene_too_large_or_too_deep_is_refused(tmp_path):
    big = tmp_path / "big.toml"
    with open(big, "wb") as f:  # sparse: 17 MB of nothing
        f.truncate(17 * 2**20)
    refused(invoke("sweep", big, "-o", tmp_path / "x.nc"), "scene", "larger than the 16 MiB")
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 3000 + "]" * 3000 + "\n")  # was: a ~3,000-line RecursionError
    refused(invoke("sweep", deep, "-o", tmp_path / "x.nc"), "scene", "deeper than 16 levels")
    shallow = tmp_path / "shallow.toml"
    shallow.write_text("[axes]\neps = [[0.0, 0.5], [1.0]]\n")  # nested, within the bound: its own refusal
    refused(invoke("sweep", shallow, "--dry-run"), "eps", "list items must be numbers")


_DESIGN = ["design", "--model", "2d", "--m", "0.5", "--k", "1e5", "--k2", "2e5", "--kc", "4e5", "--L", "1000",
           "--theta", "10:170:3", "--V", "0.5"]


def test_a_friction_table_gets_the_scene_files_checks(tmp_path):
    """A friction table (issue 27) is an input like a scene: a FIFO, a device, a folder
    or a file past its bound is refused before it is read, in one line."""
    fifo = tmp_path / "t.csv"
    os.mkfifo(fifo)  # was: a hang (opened for reading, waiting for a writer)
    big = tmp_path / "big.csv"
    with open(big, "wb") as f:  # sparse: 9 MB of nothing
        f.truncate(9 * 2**20)
    for table, words in (("/dev/zero", "not a regular file"), (fifo, "not a regular file"),  # was: 'larger than'
                         (tmp_path, "is a directory"), (big, "larger than the 8 MiB a friction table may have")):
        refused(invoke(*_DESIGN, "--friction-table", table, "-o", tmp_path / "d.nc"), "friction_table", words)
    scene = tmp_path / "s.toml"  # named by a design file: the same reader
    scene.write_text('kind = "design"\nmodel = "2d"\nfriction_table = "t.csv"\n[parameters]\nm = 0.5\nk = 1e5\n'
                     'k2 = 2e5\nkc = 4e5\nL = 1000\ntheta = "10:170:3"\nV = 0.5\n')
    refused(invoke("design", scene, "-o", tmp_path / "d.nc"), "friction_table", "not a regular file")
    assert listing(tmp_path) == ["big.csv", "s.toml", "t.csv"]


@pytest.mark.parametrize("rows, words", [
    ("0,0.5\n0.2,0.4\n0.1,0.45\n", "speeds must increase row by row"),
    ("0,0.5\n0.2,-0.4\n0.5,0.45\n", "mu must be >= 0"),
    ("0,0.5\n1,0.4\n", "at least 3 rows"),
    ("0,0.5\n0.2,nan\n0.5,0.45\n", "finite number"),
    ("hello world\nthis is text\n", "expected two numbers"),
    ("0,0.5,1\n0.2,0.4,1\n0.5,0.45,1\n", "expected 2 columns"),
    (b"\xff\xfe\x00garbage", "not UTF-8 text"),
])
def test_a_malformed_friction_table_is_one_line(tmp_path, rows, words):
    table = tmp_path / "t.csv"
    table.write_bytes(rows if isinstance(rows, bytes) else f"speed,mu\n{rows}".encode())
    refused(invoke(*_DESIGN, "--friction-table", table, "-o", tmp_path / "d.nc"), "friction_table", words)
    assert listing(tmp_path) == ["t.csv"]


def test_intervals_of_a_design_whose_scene_attribute_is_broken(tmp_path):
    """info --intervals of a friction-table design reads the table its scene attribute
    names: a scene that is no TOML, or names no path, is one line (was: 'error:
    internal: TOMLDecodeError' / 'TypeError', exit 1)."""
    import shutil

    import xarray as xr

    table = tmp_path / "t.csv"
    shutil.copy(Path(__file__).resolve().parents[1] / "sprag_atlas" / "sweeps" / "pad_friction.csv", table)
    design = tmp_path / "d.nc"
    assert invoke(*_DESIGN, "--friction-table", table, "-o", design).exit_code == 0
    with xr.open_dataset(design) as ds:
        ds = ds.load()
    scene = ds.attrs["scene"]
    for i, (text, field) in enumerate((("not toml [[[", "file"), (scene.replace("friction_table", "friction_table = 3\n#"),
                                                                  "intervals"))):
        ds.attrs["scene"] = text
        broken = tmp_path / f"b{i}.nc"
        ds.to_netcdf(broken)
        refused(invoke("info", broken, "--intervals", "theta"), field)


# --------------------------------------------------------- 6. every input checked
def test_plot_boundaries_gets_the_main_inputs_checks(tmp_path):
    atlas = tmp_path / "a.nc"
    assert invoke("sweep", "--eps", "0:1:3", "--sigma", "0.3,1", "--no-progress", "-o", atlas).exit_code == 0
    fifo = tmp_path / "b.nc"
    os.mkfifo(fifo)  # was: a hang
    refused(invoke("plot", atlas, "--boundaries", fifo, "-o", tmp_path / "p.png"), "boundaries", "not a regular file")
    traced = tmp_path / "t.nc"
    assert invoke("boundaries", "--model", "1d", "--eps", "0:1:2", "--sigma", "0.3:1:2", "--x", "eps", "--y",
                  "sigma", "--resolution", "0.25", "--refine", "1", "-o", traced).exit_code == 0
    as_image = tmp_path / "t.png"  # a boundaries file under an image's name
    as_image.write_bytes(traced.read_bytes())
    # was: the traced input overwritten with the PNG
    refused(invoke("plot", atlas, "--boundaries", as_image, "-o", as_image), "output", "is the input file")
    assert as_image.read_bytes() == traced.read_bytes()


def test_a_zero_curve_file_draws_its_map_without_curves(tmp_path):
    atlas, traced = tmp_path / "a.nc", tmp_path / "t.nc"
    assert invoke("sweep", "--eps", "0.5:0.6:3", "--sigma", "0.3:0.4:3", "--beta", "0.1", "--no-progress",
                  "-o", atlas).exit_code == 0
    assert invoke("boundaries", "--model", "1d", "--eps", "0.5:0.6:2", "--sigma", "0.3:0.4:2", "--beta", "0.1",
                  "--x", "eps", "--y", "sigma", "--resolution", "0.25", "--refine", "1", "-o", traced).exit_code == 0
    r = invoke("plot", atlas, "--boundaries", traced, "-o", tmp_path / "p.png")  # was: "no curve lies on this map"
    assert r.exit_code == 0, r.stderr
    assert r.stderr.startswith("note: ") and "holds no curve" in r.stderr


# ------------------------------------------------------------- 9. simulate's ranges
@pytest.mark.parametrize("flag,value,field", [("--mu0", "1e-300", "mu0"), ("--mu0", "1e5", "mu0"),
                                              ("--theta", "1e-13", "theta"), ("--eps", "1e17", "eps")])
def test_simulate_applies_the_supported_ranges(tmp_path, flag, value, field):
    point = {"--mu0": "0.7", "--beta": "-0.1", "--sigma": "0.3", "--eps": "0.9"}
    if flag == "--theta":
        point.pop("--eps")
    point[flag] = value
    r = invoke("simulate", *[x for kv in point.items() for x in kv], "--t-end", "1", "-o", tmp_path / "s.nc")
    refused(r, field, "outside the supported range")
    assert listing(tmp_path) == []


@pytest.mark.parametrize("flag,value", [("--zeta-x", "1e-12"), ("--zeta-y", "1e-300"), ("--zeta-y", "2e3")])
def test_simulate_applies_the_dampers_supported_ranges(tmp_path, flag, value):
    """The dampers (issue 27) too: the atlas's range (0, or 1e-8 ... 1e3), one check
    for both layers (was: simulate ran zeta_x = 1e-12 and zeta_y = 1e-300, which sweep
    refuses)."""
    r = invoke("simulate", "--model", "2d", "--gamma", "20", "--eps", "0.9", "--beta=-0.1", flag, value,
               "--t-end", "1", "-o", tmp_path / "s.nc")
    refused(r, flag[2:].replace("-", "_"), "outside the supported range")
    assert listing(tmp_path) == []


def test_simulates_help_states_the_ranges_it_applies():
    from sprag_atlas import vocabulary as V

    text = " ".join(invoke("simulate", "--help").stdout.split())
    assert "[1e-8, 1e8]" not in text
    for name in ("sigma", "gamma", "mu0"):
        assert V.PARAMETERS[name].range_text in text


# ------------------------------------------------------------------- 10. free text
def test_free_text_is_bounded_at_input(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text(f"title = '{'x' * 10**6}'\n[axes]\neps = '0:1:3'\n")  # was: accepted, plot never finished
    refused(invoke("sweep", scene, "-o", tmp_path / "a.nc"), "title", "at most 256")
    scene.write_text(f"description = '{'x' * 5000}'\n[axes]\neps = '0:1:3'\n")
    refused(invoke("sweep", scene, "-o", tmp_path / "a.nc"), "description", "at most 4096")
    assert listing(tmp_path) == ["s.toml"]


def test_an_error_line_is_bounded(tmp_path):
    # a message that quotes its input whole (was: a line of 100 kB)
    r = invoke("boundaries", "--eps=-3:1:2", "--sigma", "0.1,0.3", "--x", "eps", "--y", "sigma",
               "--level", "x" * 100_000 + "=1", "-o", tmp_path / "b.nc")
    assert r.exit_code == 2 and r.stderr.startswith("error: level: ") and len(r.stderr) <= 2100, len(r.stderr)
    assert r.stderr.endswith("...\n")  # (the message cut at 2000 characters)


# ------------------------------------------------------------- 11. dry-run estimates
def _dry_run_seconds(*args):
    from sprag_atlas.plan import plan_sweep
    from sprag_atlas.scenes import build_scene

    scene = build_scene(**args[0])
    return plan_sweep(scene, **args[1]).estimate.seconds


def test_the_dry_run_counts_every_block():
    # was "under 1 s" for 2e5 blocks of one point (55 s measured) and "about 3.5 s" for 1e8 (7.5 h)
    seconds = _dry_run_seconds({"model": "1d", "eps": "-3:1:1000", "sigma": "log:0.01:10:200", "beta": -1.0,
                                "outputs": "regime"}, {"chunk_points": 1})
    assert 55 / 2 <= seconds <= 55 * 2
    many = _dry_run_seconds({"model": "1d", "eps": "-3:1:10000", "sigma": "log:0.01:10:10000", "beta": -1.0,
                             "outputs": "regime", "max_points": None}, {"chunk_points": 1})
    assert 7.5 * 3600 / 2 <= many <= 7.5 * 3600 * 2


def test_the_dry_run_counts_the_nonlinear_options():
    grid = {"model": "1d", "eps": "0.2:0.95:64", "beta": "-0.3:0.3:64", "sigma": 0.3}
    # the runs' own cost: the measured factors are of the runs, not of the sweep's fixed costs
    fixed = costs.SWEEP_SECONDS + costs.NONLINEAR_SWEEP_SECONDS

    def runs(*args):
        return _dry_run_seconds(*args) - fixed

    base = runs({**grid, "outputs": "response,coexistence"}, {})
    rungs = runs({**grid, "outputs": "response,coexistence", "nonlinear": {"rungs": 64}}, {})
    assert 5 <= rungs / base <= 15  # measured x8.5 (bench_overheads.py: x3.98 and x33.7 the response's)
    long = runs({**grid, "outputs": "response", "nonlinear": {"t_end": 1e7}}, {})
    short = runs({**grid, "outputs": "response"}, {})
    assert 1.5 <= long / short <= 3  # measured x1.56-2.27
    assert costs.run_length_factor(300.0, 1000) == pytest.approx(1000 / costs.STEPS_AT_DEFAULT)


def test_a_small_nonlinear_dry_run_counts_the_kernels_loading():
    # was "under 1 s" for 400 runs of t_end 1e7 that took 1.7-2.5 s (on 2 cores at load ~2),
    # and 2.4 s for 400 with rungs=64 that took 4.8 s: the batched kernels' loading uncounted
    grid = {"model": "1d", "eps": "0.2:0.95:20", "beta": "-0.3:0.3:20", "sigma": 0.3}
    long = _dry_run_seconds({**grid, "outputs": "response", "nonlinear": {"t_end": 1e7}}, {})
    assert 2.5 / 2 <= long <= 1.7 * 2
    rungs = _dry_run_seconds({**grid, "outputs": "response,coexistence", "nonlinear": {"rungs": 64}}, {})
    assert 4.8 / 2 < rungs <= 4.8 * 2


# ------------------------------------------------------------- 14. temporary names
def test_a_legal_253_byte_name_is_written(tmp_path):
    # was: "file name too long": the temporary name added ~40 characters
    name = "a" * 250 + ".nc"
    r = invoke("sweep", "--eps", "0:1:3", "--sigma", "0.3", "--vars", "regime", "--no-progress", "-o",
               tmp_path / name)
    assert r.exit_code == 0, r.stderr
    assert listing(tmp_path) == [name]
    image = "b" * 249 + ".png"
    r = invoke("plot", tmp_path / name, "-o", tmp_path / image)
    assert r.exit_code == 0, r.stderr
    assert sorted(listing(tmp_path)) == sorted([name, image])


def test_a_long_names_temporary_files_are_found_again(tmp_path):
    from sprag_atlas import outputs

    target = tmp_path / ("é" * 120 + ".nc")  # 243 bytes
    tmp = outputs.new_temp(target)
    assert len(tmp.name.encode()) <= outputs.NAME_MAX
    dead = tmp.with_name(tmp.name.replace(f".{os.getpid()}.", ".999999999."))
    tmp.rename(dead)
    assert outputs.stale_temps(target) == [dead]


# ---------------------------------------------------------- 15. design, 1_0, models
def test_design_simulate_advises_what_design_has_and_refuses_vars(tmp_path):
    base = ["design", "--model", "2d", "--m", "0.5", "--k", "1e5", "--k2", "2e5", "--kc", "4e5", "--L", "1000",
            "--mu0", "0.5", "--C-mu=-0.01", "--theta", "120", "--V", "2", "--simulate", "-o", tmp_path / "r.nc"]
    r = invoke(*base, "--t-end", "1e7")  # (1e7 s; it was 1e7 tau, refused on output_step: now on t_end, in s)
    refused(r, "t_end", "design --simulate takes only --t-end")
    assert "use --output-step" not in r.stderr  # was: advice of flags design does not have
    refused(invoke(*base, "--vars", "regime"), "vars", "--simulate")  # was: silently ignored
    assert listing(tmp_path) == []


@pytest.mark.parametrize("value", ["1_0", "0:1:1_0", "1_0,2"])
def test_an_underscore_is_no_digit(tmp_path, value):
    r = invoke("sweep", "--eps", "0:1:3", "--sigma", value, "-o", tmp_path / "a.nc")  # was: read as 10
    refused(r, "sigma", "'_'")


@pytest.mark.parametrize("args,field", [
    (["simulate", "--eps", "0.9", "--beta=-0.1", "--sigma", "1_0", "--t-end", "1", "--no-settle"], "sigma"),
    (["sweep", "--eps", "0:1:3", "--sigma", "0.3", "--scheduler-timeout", "1_0"], "scheduler_timeout"),
])
def test_an_underscore_is_no_digit_in_a_number_flag(tmp_path, args, field):
    refused(invoke(*args, "-o", tmp_path / "a.nc"), field, "'_'")  # was: read as 10
    assert listing(tmp_path) == []
