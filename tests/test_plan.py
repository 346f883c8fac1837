"""The plan of a sweep (points, bytes, blocks, time) and the bounds the CLI and the
Python API put on a sweep's size (issue 10 §4, and the parsing cases of §6)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import sprag_atlas
from conftest import listing
from sprag_atlas import engine
from sprag_atlas.cli import app
from sprag_atlas.errors import InputError
from sprag_atlas.plan import (
    NS_PER_POINT,
    OUTPUT_CLASSES,
    estimate,
    format_bytes,
    format_seconds,
    output_class,
    plan_sweep,
)
from sprag_atlas.scenes import DEFAULT_MAX_POINTS, MODELS, STATIC_OUTPUTS, build_scene
from sprag_atlas.vocabulary import MODELS as MODEL_TABLE
from sprag_atlas.vocabulary import NONLINEAR_OUTPUTS

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def subsets(items):
    return [tuple(o for i, o in enumerate(items) if mask >> i & 1) for mask in range(1, 2 ** len(items))]


# ------------------------------------------------------------------------- the rates
def test_every_model_and_output_set_has_a_measured_rate():
    for model in MODELS:
        linear = [o for o in MODEL_TABLE[model].outputs if o not in NONLINEAR_OUTPUTS]
        nonlinear = [(o,) for o in MODEL_TABLE[model].outputs if o in NONLINEAR_OUTPUTS]
        for outputs in subsets(STATIC_OUTPUTS if model == "static" else linear) + nonlinear:
            cls = output_class(model, outputs)
            assert NS_PER_POINT[(model, cls)] > 0
            # the class's measured outputs cost at least these: a superset of the arrays
            measured = OUTPUT_CLASSES[model][cls]
            probe = build_scene(model=model, eps="0,1", outputs=outputs)
            assert engine.output_bytes_per_point(probe) <= engine.output_bytes_per_point(
                build_scene(model=model, eps="0,1", outputs=measured))
    assert set(NS_PER_POINT) == {(m, c) for m, classes in OUTPUT_CLASSES.items() for c in classes}


def test_a_richer_output_set_is_not_estimated_faster():
    for model in ("1d", "2d"):
        rates = [NS_PER_POINT[(model, c)] for c in ("regime", "nfr", "eigen", "all")]
        assert rates == sorted(rates)


def test_the_estimate_uses_the_engines_bytes_in_exact_integers():
    scene = build_scene(model="2d", eps="0:1:7", sigma="1,2", outputs="regime,eigenvalues")
    per_point = engine.output_bytes_per_point(scene)
    n = 10**21 + 1  # beyond float64's exact integers
    est = estimate("2d", scene.outputs, n)
    assert est.bytes_per_point == per_point and est.output_bytes == n * per_point
    assert type(est.output_bytes) is int
    assert est.seconds == pytest.approx(n * NS_PER_POINT[("2d", "all")] * 1e-9)
    assert estimate("2d", scene.outputs, n, workers=1).seconds == pytest.approx(2 * est.seconds)


def test_the_plan_uses_the_engines_blocks():
    scene = build_scene(model="1d", eps="-3:1:301", sigma="log:0.01:10:251", beta="-1,0,1")
    for workers, chunk in ((2, None), (1, None), (2, 1000), (3, 7)):
        plan = plan_sweep(scene, workers=workers, chunk_points=chunk)
        points = chunk or engine.default_chunk_points(scene, workers)
        assert plan.block == engine.block_shape(scene.shape, points)
        assert plan.n_blocks == engine.n_blocks(scene.shape, plan.block)
        assert plan.estimate.n_points == scene.n_points == 301 * 251 * 3


@pytest.mark.parametrize("n, text", [(0, "0 B"), (999, "999 B"), (1500, "1.5 kB"),
                                     (10 * 10**9, "10 GB"), (26 * 10**21, "26 ZB"),
                                     (3 * 10**30, "3e+06 YB")])
def test_format_bytes(n, text):
    assert format_bytes(n) == text


@pytest.mark.parametrize("s, text", [(0.2, "0.2 s"), (2.5, "2.5 s"), (42, "42 s"), (246, "4.1 min"),
                                     (5800, "1.6 h"), (86400 * 6.5, "6.5 days"),
                                     (3.9e18 * 20e-9, "2.47e+03 years")])
def test_format_seconds(s, text):
    assert format_seconds(s) == text


@pytest.mark.parametrize("model, vars_, dtype", [("1d", None, "float64"), ("1d", None, "float32"),
                                                 ("1d", "regime", "float32"),
                                                 ("2d", "regime,eigenvalues,damping_ratio", "float32"),
                                                 ("static", None, "float64")])
def test_the_plans_bytes_are_the_files(tmp_path, model, vars_, dtype):
    """The dry run's output bytes are those of the file's variables, in the floats asked
    for: an uncompressed file holds them and a little more (coordinates, attributes)."""
    out = tmp_path / "a.nc"
    args = ["sweep", "--model", model, "--eps=-2:0.9:60", "--mu0", "0.7", "--dtype", dtype, "--compression", "none"]
    args += ["--sigma", "log:0.1:10:50"] if model != "static" else []
    args += ["--vars", vars_] if vars_ else []
    plan = invoke(*args, "--dry-run")
    assert plan.exit_code == 0, plan.stderr
    line = next(x for x in plan.stdout.splitlines() if x.startswith("output "))
    per_point = int(line.split("(")[1].split()[0])
    # the float dtype is named where the file has floats: a regime-only file has none
    assert (f", {dtype})" in line) == (vars_ != "regime") and ("float" in line) == (vars_ != "regime")
    assert invoke(*args, "-o", out).exit_code == 0
    with xr.open_dataset(out) as ds:
        variables = sum(v.nbytes for v in ds.data_vars.values())
        assert variables == per_point * math.prod(ds.sizes[d] for d in ds.sizes if d != "root")
    assert variables <= out.stat().st_size <= variables + 64 * 1024


# ------------------------------------------------------------------- sweep --dry-run
def test_dry_run_prints_the_plan_and_writes_nothing(tmp_path):
    out = tmp_path / "a.nc"
    r = invoke("sweep", "--model", "1d", "--eps=-3:1:1000", "--sigma", "log:0.01:10:3000",
               "--vars", "regime", "--dry-run", "-o", out)
    assert r.exit_code == 0, r.stderr
    assert "grid      eps 1000 x sigma 3000 = 3000000 points" in r.stdout
    assert "output    3 MB uncompressed (1 byte a point; zlib makes the file smaller)" in r.stdout
    seconds = estimate("1d", ("regime",), 3_000_000).time_text()
    assert f"time      {seconds} with 2 local workers" in r.stdout
    scene = build_scene(model="1d", eps="-3:1:1000", sigma="log:0.01:10:3000", outputs="regime")
    blocks = engine.block_shape(scene.shape, engine.default_chunk_points(scene, 2))
    assert f"blocks    {engine.n_blocks(scene.shape, blocks)} of up to {math.prod(blocks)} points" in r.stdout
    assert f"'{out}' not written" in r.stdout and r.stderr == ""
    assert listing(tmp_path) == []


def test_dry_run_without_output_and_past_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = invoke("sweep", "--model", "2d", "--theta", "5:175:9", "--dry-run")
    assert r.exit_code == 0, r.stderr
    assert "= 9 points" in r.stdout and r.stdout.rstrip().endswith("dry run: nothing computed")
    assert listing(tmp_path) == []


def test_dry_run_checks_the_target_and_the_options(tmp_path):
    (tmp_path / "a.nc").write_bytes(b"keep")
    for extra, field in (([], "output"), (["--workers", "0"], "workers"),
                         (["--compression", "lz4"], "compression"), (["--dtype", "float16"], "dtype"),
                         (["--chunk-points", "0"], "chunk_points")):
        out = tmp_path / ("a.nc" if field == "output" else "b.nc")
        r = invoke("sweep", "--eps=0:1:3", "--dry-run", "-o", out, *extra)
        assert r.exit_code == 2 and r.stderr.startswith(f"error: {field}: "), (field, r.stderr)
        assert r.stderr.count("\n") == 1
    r = invoke("sweep", "--eps=0:1:3", "--dry-run", "-o", tmp_path / "missing" / "a.nc")
    assert r.exit_code == 2 and r.stderr.startswith("error: output: ")
    assert listing(tmp_path) == ["a.nc"] and (tmp_path / "a.nc").read_bytes() == b"keep"


def test_output_is_required_without_dry_run(tmp_path):
    r = invoke("sweep", "--eps=0:1:3")
    assert r.exit_code == 2
    assert r.stderr == "error: output: missing option '-o' / '--output' (needed unless --dry-run)\n"


# ------------------------------------------------------------------------ --max-points
def test_a_grid_past_max_points_is_one_line_that_says_how_to_run_it(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("an axis was built")

    monkeypatch.setattr(np, "linspace", refuse)
    monkeypatch.setattr(np, "logspace", refuse)
    out = tmp_path / "a.nc"
    # before: the sweep started silently (10^10 points), or np.linspace tried 7 TiB
    r = invoke("sweep", "--model", "1d", "--eps=-3:1:100000", "--sigma", "log:0.01:10:100000", "-o", out)
    assert r.exit_code == 2 and r.stdout == ""
    est = estimate("1d", build_scene(model="1d", eps="0,1").outputs, 10**10)
    assert r.stderr == (
        "error: max_points: the grid has 10000000000 points (eps 100000 x sigma 100000), more than "
        f"--max-points {DEFAULT_MAX_POINTS}; pass --max-points 10000000000 to run it ({est.summary()})\n"
    )
    r = invoke("sweep", "--eps=0:1:1000000000000", "--dry-run")
    assert r.exit_code == 2 and r.stderr.startswith("error: max_points: the grid has 1000000000000 points")
    r = invoke("sweep", "--eps=0:1:10000000", "--sigma=1:2:10000000", "--beta=0:1:10000000", "--dry-run",
               "--max-points", str(10**30))
    assert r.exit_code == 2 and "1000000000000000000000 points" in r.stderr
    assert "no --max-points can run it" in r.stderr and r.stderr.count("\n") == 1
    assert listing(tmp_path) == []


def test_max_points_can_be_raised_and_is_checked(tmp_path):
    out = tmp_path / "a.nc"
    args = ("sweep", "--eps=0:1:3", "--sigma", "0.1,0.2", "--vars", "regime", "--no-progress", "-o", out)
    r = invoke(*args, "--max-points", "5")
    assert r.exit_code == 2 and "pass --max-points 6 to run it" in r.stderr
    assert listing(tmp_path) == []
    r = invoke(*args, "--max-points", "6")
    assert r.exit_code == 0, r.stderr
    assert listing(tmp_path) == ["a.nc"]
    for bad in ("0", "-1", "1e10", "many"):
        r = invoke("sweep", "--eps=0:1:3", "--dry-run", "--max-points", bad)
        assert r.exit_code == 2 and r.stderr.startswith("error: max_points: ")
        assert r.stderr.count("\n") == 1


def test_a_scene_file_past_max_points(tmp_path):
    scene = tmp_path / "big.toml"
    scene.write_text('model = "2d"\n[axes]\neps = "-3:1:50000"\nsigma = "log:0.01:10:50000"\n')
    r = invoke("sweep", scene, "--dry-run")
    assert r.exit_code == 2
    assert r.stderr.startswith("error: max_points: the grid has 2500000000 points (eps 50000 x sigma 50000)")
    r = invoke("sweep", scene, "--dry-run", "--max-points", "2500000000", "--vars", "regime")
    assert r.exit_code == 0, r.stderr
    assert "= 2500000000 points" in r.stdout and "output    2.5 GB" in r.stdout


def test_the_python_api_refuses_the_same_way():
    with pytest.raises(InputError) as exc:
        sprag_atlas.sweep(model="1d", eps="-3:1:100000", sigma="log:0.01:10:100000")
    assert exc.value.field == "max_points" and "pass --max-points 10000000000" in exc.value.message
    with pytest.raises(InputError, match="pass --max-points 6 to run it"):
        sprag_atlas.sweep(model="1d", eps="0:1:3", sigma="0.1,0.2", outputs="regime", max_points=5)
    ds = sprag_atlas.sweep(model="1d", eps="0:1:3", sigma="0.1,0.2", outputs="regime", max_points=6)
    assert ds.regime.shape == (3, 2)


# --------------------------------------------------------- one line for extreme text
@pytest.mark.parametrize("flag", ["--eps=-1e308:1e308:5", "--eps=0:1e400:3", "--eps=nan", "--eps=0,inf",
                                  "--sigma=log:1:1.7976931348623157e308:3", "--eps=0:1:0",
                                  "--eps=0:1:1e3", "--eps=0:1:99999999999999999999999"])
def test_extreme_axis_text_is_at_most_one_line_and_no_warning(flag, tmp_path):
    # before: four RuntimeWarning lines and "error: eps: must be a finite number, got nan"
    r = invoke("sweep", flag, *([] if flag.startswith("--eps") else ["--eps=0,1"]), "--dry-run")
    assert "Warning" not in r.stderr and "nan" not in r.stderr.replace("'nan'", "")
    if r.exit_code == 0:  # values inside float64 and allowed by the parameter's range
        assert r.stderr == "" and "dry run: nothing computed" in r.stdout
    else:
        assert r.exit_code == 2 and r.stderr.count("\n") == 1
        field = flag[2:].split("=")[0]
        assert r.stderr.startswith((f"error: {field}: ", "error: max_points: "))


def test_time_text():
    assert estimate("static", ("regime",), 10).time_text() == "under 1 s"
    n = 10**10
    assert estimate("1d", ("regime",), n).time_text() == (
        f"about {format_seconds(n * NS_PER_POINT[('1d', 'regime')] * 1e-9)}")


def test_the_default_limit_admits_every_documented_sweep(sweeps_dir):
    # bench_billion.py's command (the README's largest run: 10^9 points)
    r = invoke("sweep", "--model", "1d", "--eps", "-3:2:3162", "--sigma", "log:0.001:10:3162",
               "--beta", "-2:2:100", "--mu0", "0.7", "--vars", "regime", "--dry-run")
    assert r.exit_code == 0, r.stderr
    assert "= 999824400 points" in r.stdout
    atlas_scenes = sorted(sweeps_dir.glob("example_*.toml")) + [
        sweeps_dir / f"fig{n:02d}.toml" for n in range(4, 14)]  # (fig14-17 are simulations)
    for path in atlas_scenes:
        r = invoke("sweep", path, "--dry-run")
        assert r.exit_code == 0, (path.name, r.stderr)
