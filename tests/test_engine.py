"""The engine: blocks, chunk / worker / scheduler invariance bit for bit, bounded streaming."""

from __future__ import annotations

import io
import os
import threading
import time
import tracemalloc

import numpy as np
import pytest
import xarray as xr

from conftest import NO_DASHBOARD_PORT, assert_bitwise_equal, listing
from sprag_atlas import api, engine, executors
from sprag_atlas.errors import InputError
from sprag_atlas.models import evaluate_grid
from sprag_atlas.scenes import build_scene
from sprag_atlas.store import MemoryStore

FULL = "regime,growth_rate,frequency,eigenvalues,normal_force_ratio"


def scene_1d():
    # eps crosses the sprag curve and Im(lambda) = 0 boundaries; beta = 0 gives marginal
    return build_scene(
        model="1d", eps="-3:1.5:23", sigma="log:0.01:10:17", beta="-2,-0.5,0,0.5", outputs=FULL
    )


def scene_2d():
    return build_scene(
        model="2d", eps="-2:6:13", sigma="0.05:2:11", beta="0,-0.3", gamma="0.4,1", outputs=FULL
    )


def scene_small_static():
    return build_scene(model="static", eps="-1:3:20", mu0="0.1:1.5:10")


# --------------------------------------------------------------------------- blocks
@pytest.mark.parametrize(
    "shape,points", [((7, 5, 3), 1), ((7, 5, 3), 4), ((7, 5, 3), 16), ((7, 5, 3), 10**6), ((1000,), 64)]
)
def test_blocks_tile_the_grid_once(shape, points):
    block = engine.block_shape(shape, points)
    assert int(np.prod(block)) <= max(points, 1)
    hits = np.zeros(shape, dtype=int)
    n = 0
    for ix in engine.iter_blocks(shape, block):
        hits[ix] += 1
        n += 1
    assert (hits == 1).all()
    assert n == engine.n_blocks(shape, block)


def test_default_blocks_hold_about_32_mib_of_outputs():
    def pts(model, outputs, **kw):
        return engine.default_chunk_points(build_scene(model=model, outputs=outputs, **kw))

    one = dict(eps="-3:1:10000", sigma="0.1:1:10000", beta=-1.0)  # 10^8 points
    two = dict(one, gamma=1.0)
    assert pts("1d", "regime", **one) == 2**20  # 1 byte a point: the cap
    assert pts("1d", "regime,growth_rate,frequency", **one) == 2**20  # 18 bytes
    assert pts("1d", "regime,growth_rate,frequency,eigenvalues", **one) == 2**19  # 50 bytes
    assert pts("2d", "regime,growth_rate,frequency,eigenvalues", **two) == 2**18  # 82 bytes
    assert pts("static", "regime,normal_force_ratio", eps="-3:1:10000", mu0="0.1:1:10000") == 2**20
    small = dict(eps="-3:1:10", sigma=0.5, beta=-1.0)
    for model, kw in (("1d", small), ("2d", dict(small, gamma=1.0))):
        sc = build_scene(model=model, outputs="regime,eigenvalues,normal_force_ratio", **kw)
        res = engine.evaluate_block(*engine._block_args(sc, tuple(slice(0, n) for n in sc.shape), "float64"))
        kernel_bytes = sum(v.nbytes for v in res.values()) + (8 + 8) * res["regime"].size
        # growth rate and frequency are computed (not returned here): what the rule counts
        assert engine.output_bytes_per_point(sc) * res["regime"].size == kernel_bytes


def test_block_shape_fills_trailing_dimensions_first():
    assert engine.block_shape((100, 50, 4), 1000) == (5, 50, 4)
    assert engine.block_shape((100, 50, 4), 10**9) == (100, 50, 4)
    # a dimension is cut into the fewest pieces of at most the budget, of equal length
    assert engine.block_shape((3, 10**6), 2**18) == (1, 250_000)
    assert engine.block_shape((3162, 3162, 1), 2**20) == (317, 3162, 1)
    assert engine.n_blocks((3162, 3162, 1), (317, 3162, 1)) == 10


def test_small_grids_get_blocks_for_every_worker():
    scene = build_scene(model="1d", eps="-3:1:4000", sigma="0.1:1:2500", beta=-1.0)  # 10^7 points
    per = engine.BLOCKS_PER_WORKER
    assert per == 16
    for workers in (1, 2, 3):
        points = engine.default_chunk_points(scene, workers)
        assert per * workers <= engine.n_blocks(scene.shape, engine.block_shape(scene.shape, points)) <= per * workers + 1
    # the 2-DOF sweep of issue 30 (8e6 points): 34 blocks of 12 eps rows on 2 workers, not 8
    two = build_scene(model="2d", eps="-3:2:400", sigma="log:0.01:10:400", beta="-2:2:50", mu0=0.7, gamma=1.0,
                      outputs="growth_rate")
    assert engine.blocks_for(two, None, 2) == (12, 400, 50)
    tiny = build_scene(model="1d", eps="-3:1:100", sigma="0.1:1:100", beta=-1.0)
    assert engine.default_chunk_points(tiny, 2) == 2**16  # no blocks below 2^16 points


# ----------------------------------------------------------------------- invariance
@pytest.mark.parametrize("make_scene", [scene_1d, scene_2d], ids=["1d", "2d"])
def test_chunk_and_worker_invariance(make_scene):
    scene = make_scene()
    reference = api.sweep(scene, workers=1, chunk_points=10**7)  # one block
    assert reference.regime.size == scene.n_points
    for workers, chunk_points in [(2, 5), (2, 37), (1, 100), (3, 256)]:
        other = api.sweep(scene, workers=workers, chunk_points=chunk_points)
        assert_bitwise_equal(reference, other)
    # the grid is not trivial: several regimes appear
    assert len(np.unique(reference.regime.values)) >= 3


def test_file_equals_memory(tmp_path):
    scene = scene_1d()
    memory = api.sweep(scene, chunk_points=50)
    path = api.sweep_to_file(scene, tmp_path / "a.nc", chunk_points=64, workers=2, progress=False)
    with xr.open_dataset(path) as ds:
        assert_bitwise_equal(memory, ds.load())
        assert ds.regime.dtype == np.int8


def test_float32_is_the_float64_result_rounded():
    scene = build_scene(model="1d", eps="-3:1:9", sigma="0.1,1", beta="-1,0.5", outputs=FULL)
    a = api.sweep(scene, dtype="float64")
    b = api.sweep(scene, dtype="float32")
    assert b.growth_rate.dtype == np.float32
    np.testing.assert_array_equal(a.regime.values, b.regime.values)
    np.testing.assert_allclose(b.growth_rate.values, a.growth_rate.values, rtol=1e-6, atol=1e-6)


def test_regime_only_sweep_writes_only_the_regime(tmp_path):
    scene = build_scene(model="2d", eps="-2:6:9", sigma="0.1,1", outputs="regime")
    path = api.sweep_to_file(scene, tmp_path / "r.nc", progress=False)
    with xr.open_dataset(path) as ds:
        assert list(ds.data_vars) == ["regime"]


def test_distributed_local_cluster_on_loopback():
    distributed = pytest.importorskip("distributed")
    scene = scene_2d()
    reference = api.sweep(scene, workers=2, chunk_points=10**7)
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=2,
        processes=False,
        protocol="tcp",
        host="127.0.0.1",
        dashboard_address=None, scheduler_kwargs=NO_DASHBOARD_PORT,
    ) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        remote = api.sweep(scene, scheduler=cluster.scheduler_address, chunk_points=60)
    assert_bitwise_equal(reference, remote)


# ------------------------------------------------------------------- bounded memory
class CountingStore:
    """Counts blocks evaluated but not yet written: the engine's backlog."""

    def __init__(self, scene):
        self.inner = MemoryStore(scene)
        self.lock = threading.Lock()
        self.evaluated = 0
        self.written = 0
        self.max_backlog = 0

    def evaluated_one(self):
        with self.lock:
            self.evaluated += 1
            self.max_backlog = max(self.max_backlog, self.evaluated - self.written)

    def write(self, ix, res):
        self.inner.write(ix, res)
        with self.lock:
            self.written += 1


def test_blocks_in_flight_are_bounded(monkeypatch):
    scene = build_scene(model="1d", eps="-3:1:400", sigma="0.1:1:50", beta=-1.0, outputs="regime")
    store = CountingStore(scene)
    original = engine.evaluate_block

    def counted(*args):
        res = original(*args)
        store.evaluated_one()
        return res

    monkeypatch.setattr(engine, "evaluate_block", counted)
    workers = 2
    block = engine.block_shape(scene.shape, 100)  # 200 blocks
    engine.run(scene, store, block=block, workers=workers, progress=False)
    assert store.written == engine.n_blocks(scene.shape, block) == 200
    # at most IN_FLIGHT_PER_THREAD blocks a thread submitted and not yet written
    assert store.max_backlog <= executors.IN_FLIGHT_PER_THREAD * workers == 2 * workers
    assert (store.inner.arrays["regime"] == original(*engine._block_args(
        scene, tuple(slice(0, n) for n in scene.shape), "float64"))["regime"]).all()


def test_local_blocks_run_on_dasks_own_executors(monkeypatch):
    """Several blocks run in the threads of Dask's threaded-scheduler pool; a one-block
    sweep runs in the calling thread (executors.InThread: nothing to distribute)."""
    from dask.threaded import ContextAwareThreadPoolExecutor

    from sprag_atlas.executors import InThread

    made, ran_in = [], []
    original = engine.evaluate_block
    for cls in (ContextAwareThreadPoolExecutor, InThread):
        monkeypatch.setattr(cls, "submit", _recording(cls.submit, made), raising=True)

    def where(*args, **kwargs):
        ran_in.append(threading.current_thread())
        return original(*args, **kwargs)

    monkeypatch.setattr(engine, "evaluate_block", where)
    scene = build_scene(model="1d", eps="-3:1:40", sigma="0.1:1:50", beta=-1.0, outputs="regime")
    engine.run(scene, MemoryStore(scene), block=engine.block_shape(scene.shape, 100),
               workers=2, progress=False)
    assert set(made) == {"ContextAwareThreadPoolExecutor"} and len(ran_in) == 20
    assert {t.name.split("_")[0] for t in ran_in} == {"sprag-worker"}
    made.clear(), ran_in.clear()
    engine.run(scene, MemoryStore(scene), block=scene.shape, workers=2, progress=False)
    assert made == ["InThread"] and ran_in == [threading.current_thread()]


def test_the_in_thread_executor_keeps_a_blocks_error_for_its_result():
    # (as Dask's synchronous executor did: the engine's result() raises it, Ctrl-C too)
    from sprag_atlas.executors import InThread

    ex = InThread()
    assert ex.submit(divmod, 7, 2).result() == (3, 1)

    def interrupted():
        raise KeyboardInterrupt

    fut = ex.submit(interrupted)
    assert fut.done() and isinstance(fut.exception(), KeyboardInterrupt)
    with pytest.raises(ZeroDivisionError):
        ex.submit(divmod, 1, 0).result()
    ex.shutdown()
    with pytest.raises(RuntimeError, match="shutdown"):
        ex.submit(divmod, 1, 1)


def _recording(submit, made):
    def recorded(self, fn, *args, **kwargs):
        made.append(type(self).__name__)
        return submit(self, fn, *args, **kwargs)
    return recorded


def test_blocks_are_written_in_grid_order_whichever_finishes_first(monkeypatch, tmp_path):
    # before: blocks were written as they finished, so a slow first block put the HDF5
    # chunks in another order and the same sweep gave files of other bytes
    scene = build_scene(model="1d", eps="-3:1:40", sigma="0.1:1:10", beta=-1.0, outputs="regime")
    block = engine.block_shape(scene.shape, 40)  # 10 blocks
    original, order = engine.evaluate_block, []

    def slow_first(model, axes, fixed, outputs, dtype, out=None):
        if axes[0][1][0] == -3.0:  # the first block: finishes after the others
            time.sleep(0.3)
        return original(model, axes, fixed, outputs, dtype, out)

    class Recording(MemoryStore):
        def write(self, index, results):
            order.append(index)
            super().write(index, results)

    monkeypatch.setattr(engine, "evaluate_block", slow_first)
    engine.run(scene, Recording(scene), block=block, workers=2, progress=False)
    assert order == list(engine.iter_blocks(scene.shape, block))
    # and so the file's bytes are the same as those of a run in which no block is late
    paths = [tmp_path / "late.nc", tmp_path / "even.nc"]
    api.sweep_to_file(scene, paths[0], workers=2, chunk_points=40, history="h", progress=False)
    monkeypatch.setattr(engine, "evaluate_block", original)
    api.sweep_to_file(scene, paths[1], workers=2, chunk_points=40, history="h", progress=False)
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_streaming_memory_does_not_grow_with_the_grid(tmp_path):
    # 2e6 points: 16 MB of float64 N/L and 2 MB of regime if held at once
    scene = build_scene(model="static", eps="-1:3:2000", mu0="0.1:1.5:1000")
    # compile (and cache) the kernels first: compilation allocates, evaluation should not
    api.sweep_to_file(scene_small_static(), tmp_path / "warm.nc", progress=False)
    tracemalloc.start()
    try:
        api.sweep_to_file(scene, tmp_path / "big.nc", chunk_points=2**14, workers=2, progress=False)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 6 * 2**20, f"peak traced memory {peak / 2**20:.1f} MB"
    with xr.open_dataset(tmp_path / "big.nc") as ds:
        assert ds.normal_force_ratio.shape == (2000, 1000)
        # Eq. 1: N/L = 1/eps for the static model, where eps > 0
        nl = ds.normal_force_ratio.isel(eps=-1, mu0=0).item()
        assert nl == pytest.approx(1 / 3.0, rel=1e-12)


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs Linux /proc")
def test_writer_does_not_keep_written_chunks(tmp_path):
    # 8e6 points: 64 MB of N/L. HDF5's default chunk cache (64 MB a variable) would
    # keep written chunks until the file closes; the writer's cache must not.
    from sprag_atlas.store import AtlasWriter

    api.sweep_to_file(scene_small_static(), tmp_path / "warm.nc", progress=False)
    scene = build_scene(model="static", eps="-1:3:8000", mu0="0.1:1.5:1000")
    block = engine.block_shape(scene.shape, 2**17)
    start = _rss_bytes()
    peak = [start]

    def sample(ix):
        peak[0] = max(peak[0], _rss_bytes())

    with AtlasWriter(tmp_path / "big.nc", scene, chunk_shape=block, compression="none") as w:
        engine.run(scene, w, block=block, workers=2, progress=False, on_block=sample)
    growth = peak[0] - start
    assert growth < 24 * 2**20, f"RSS grew by {growth / 2**20:.0f} MB while writing"


@pytest.mark.parametrize("model", ["1d", "2d"])
def test_later_blocks_overwrite_the_arrays_of_written_ones(model, monkeypatch):
    # within one local run only (nothing is kept between runs), and without changing a bit
    kw = dict(model=model, eps="-3:1.5:41", sigma="log:0.01:10:30", beta="-1,0.5", outputs=FULL)
    if model == "2d":
        kw["gamma"] = 1.0
    scene = build_scene(**kw)
    block = engine.block_shape(scene.shape, 120)  # 21 blocks, the last one of 60 points
    reused = []
    original = engine.evaluate_block

    def spy(*args):
        res = original(*args)
        out = args[5]
        reused.append(out is not None and all(np.shares_memory(res[k], out[k]) for k in res))
        return res

    monkeypatch.setattr(engine, "evaluate_block", spy)
    store = CopyingStore(scene)
    engine.run(scene, store, block=block, workers=2, progress=False)
    assert len(reused) == 21
    # all but the first blocks in flight (2 a worker) and the short last one
    assert sum(reused) >= 21 - executors.IN_FLIGHT_PER_THREAD * 2 - 1
    monkeypatch.undo()
    whole = MemoryStore(scene)
    engine.run(scene, whole, block=scene.shape, workers=1, progress=False)
    for name, arr in whole.arrays.items():
        assert arr.tobytes() == store.arrays[name].tobytes(), name


class CopyingStore(MemoryStore):
    """An in-memory store that offers no arrays of its own (as the NetCDF writer)."""

    def out(self, index):
        return None


@pytest.mark.parametrize("model", ["1d", "2d"])
@pytest.mark.parametrize("workers", [1, 2])
def test_an_in_memory_sweep_computes_into_the_store_arrays(model, workers, monkeypatch):
    # before: every block was computed into arrays of its own, then copied into the
    # store's (and those were filled with NaN first): three passes over the bytes
    kw = dict(model=model, eps="-3:1.5:41", sigma="log:0.01:10:30", beta="-1,0.5", outputs=FULL)
    if model == "2d":
        kw["gamma"] = 1.0
    scene = build_scene(**kw)
    block = engine.block_shape(scene.shape, 120)
    store = MemoryStore(scene)
    in_place = []
    original = engine.evaluate_block

    def spy(*args):
        res = original(*args)
        in_place.append(all(np.shares_memory(res[k], store.arrays[k]) for k in res))
        return res

    monkeypatch.setattr(engine, "evaluate_block", spy)
    engine.run(scene, store, block=block, workers=workers, progress=False)
    assert len(in_place) == 21 and all(in_place)
    monkeypatch.undo()
    copied = CopyingStore(scene)
    engine.run(scene, copied, block=scene.shape, workers=1, progress=False)
    for name, arr in copied.arrays.items():
        assert arr.tobytes() == store.arrays[name].tobytes(), name


def test_a_float32_store_gets_copies_of_float64_blocks():
    scene = build_scene(model="1d", eps="-3:1.5:41", sigma="log:0.01:10:30", beta="-1,0.5", outputs=FULL)
    store = MemoryStore(scene, dtype="float32")
    assert store.out((slice(0, 1), slice(0, 30), slice(0, 2))) is None
    engine.run(scene, store, block=engine.block_shape(scene.shape, 120), dtype="float32", workers=2,
               progress=False)
    ref = evaluate_grid("1d", list(scene.axes.items()), scene.fixed, FULL.split(","), dtype="float32")
    for name, arr in store.arrays.items():
        assert arr.dtype == ref[name].dtype and arr.tobytes() == ref[name].tobytes(), name


# ------------------------------------------------------------------------ failures
def test_a_failing_task_leaves_no_file(tmp_path, monkeypatch):
    calls = {"n": 0}
    original = engine.evaluate_block

    def failing(*args):
        calls["n"] += 1
        if calls["n"] == 5:
            raise RuntimeError("kernel failure")
        return original(*args)

    monkeypatch.setattr(engine, "evaluate_block", failing)
    scene = scene_1d()
    with pytest.raises(RuntimeError, match="kernel failure"):
        api.sweep_to_file(scene, tmp_path / "a.nc", chunk_points=40, progress=False)
    assert listing(tmp_path) == []


def test_a_failing_one_block_sweep_leaves_no_file(tmp_path, monkeypatch):
    # one block runs in the calling thread (no pool): its failure is the sweep's failure
    def failing(*args):
        raise RuntimeError("kernel failure")

    monkeypatch.setattr(engine, "evaluate_block", failing)
    with pytest.raises(RuntimeError, match="kernel failure"):
        api.sweep_to_file(scene_1d(), tmp_path / "a.nc", chunk_points=10**6, progress=False)
    assert listing(tmp_path) == []


def test_a_failing_write_stops_the_run_and_the_next_run_is_whole(monkeypatch):
    # a run stopped by its store must not leave blocks computing, nor stale results
    # for the next run
    scene = build_scene(model="1d", eps="-3:1:400", sigma="0.1:1:50", beta=-1.0, outputs="regime")
    block = engine.block_shape(scene.shape, 100)
    running = {"n": 0, "max_after": 0}
    original = engine.evaluate_block
    lock = threading.Lock()

    def tracked(*args):
        with lock:
            running["n"] += 1
        try:
            time.sleep(0.02)  # slow blocks: some are still in flight when the write fails
            return original(*args)
        finally:
            with lock:
                running["n"] -= 1

    class FailingStore:
        written = 0

        def write(self, ix, res):
            self.written += 1
            if self.written == 7:
                raise OSError("disk full")

    monkeypatch.setattr(engine, "evaluate_block", tracked)
    with pytest.raises(OSError, match="disk full"):
        engine.run(scene, FailingStore(), block=block, workers=2, progress=False)
    assert running["n"] == 0
    monkeypatch.undo()
    store = MemoryStore(scene)
    engine.run(scene, store, block=block, workers=2, progress=False)
    whole = MemoryStore(scene)
    engine.run(scene, whole, block=scene.shape, workers=1, progress=False)
    assert (store.arrays["regime"] == whole.arrays["regime"]).all()


@pytest.mark.parametrize(
    "kwargs,field",
    [
        (dict(workers=0), "workers"),
        (dict(workers=executors.MAX_WORKERS + 1), "workers"),
        (dict(workers=99999999999999999999), "workers"),  # past sys.maxsize: islice's ValueError
        (dict(workers=2.0), "workers"),
        (dict(scheduler_timeout=0), "scheduler_timeout"),
        (dict(scheduler_timeout=-1.0), "scheduler_timeout"),
        (dict(scheduler_timeout=float("nan")), "scheduler_timeout"),
        (dict(scheduler_timeout=float("inf")), "scheduler_timeout"),
        (dict(scheduler_timeout="30"), "scheduler_timeout"),
        (dict(chunk_points=0), "chunk_points"),
        (dict(chunk_points=2**27), "chunk_points"),
        (dict(scheduler="localhost"), "scheduler"),
        (dict(scheduler="foo://127.0.0.1:8786"), "scheduler"),
        (dict(scheduler="tcp://127.0.0.1"), "scheduler"),
        (dict(scheduler="tcp://127.0.0.1:0"), "scheduler"),
        (dict(scheduler="tcp://127.0.0.1:70000"), "scheduler"),
        (dict(scheduler="tcp://:8786"), "scheduler"),
        (dict(compression="gzip"), "compression"),
        (dict(dtype="int8"), "dtype"),
    ],
)
def test_bad_options_write_nothing(tmp_path, kwargs, field):
    with pytest.raises(InputError) as info:
        api.sweep_to_file(scene_1d(), tmp_path / "a.nc", progress=False, **kwargs)
    assert info.value.field == field
    assert listing(tmp_path) == []


def test_workers_past_the_maximum_is_one_line_before_anything_runs(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from sprag_atlas.cli import app

    def never(*args):
        raise AssertionError("a block ran")

    monkeypatch.setattr(engine, "evaluate_block", never)
    for workers in ("99999999999999999999", str(executors.MAX_WORKERS + 1), "0"):
        r = CliRunner().invoke(app, ["sweep", "--model", "1d", "--eps=-3:1:40", "--sigma", "0.05,0.3",
                                     "--beta=-1", "--workers", workers, "-o", str(tmp_path / "d.nc")])
        assert r.exit_code == 2, r.output
        assert r.stderr == f"error: workers: must be an integer in 1..{executors.MAX_WORKERS}, got {workers}\n"
    assert listing(tmp_path) == []


def test_existing_output_is_refused_before_computing(tmp_path, monkeypatch):
    target = tmp_path / "a.nc"
    target.write_bytes(b"keep")

    def never(*args):
        raise AssertionError("computed although the output exists")

    monkeypatch.setattr(engine, "evaluate_block", never)
    with pytest.raises(InputError) as info:
        api.sweep_to_file(scene_1d(), target, progress=False)
    assert info.value.field == "output"
    assert target.read_bytes() == b"keep" and listing(tmp_path) == ["a.nc"]


# ------------------------------------------------------------------------ progress
class FakeTTY(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_only_on_a_terminal():
    tty = FakeTTY()
    bar = engine.sweep_progress(total=4, points=400, enabled=True, stream=tty)
    for _ in range(4):
        bar.update()
    bar.close()
    assert "4/4 blocks" in tty.getvalue() and "100.0%" in tty.getvalue()

    pipe = io.StringIO()  # not a terminal
    bar = engine.sweep_progress(total=4, points=400, enabled=True, stream=pipe)
    bar.update()
    bar.close()
    assert pipe.getvalue() == ""

    quiet = FakeTTY()  # a terminal, but --no-progress
    bar = engine.sweep_progress(total=4, points=400, enabled=False, stream=quiet)
    bar.update()
    bar.close()
    assert quiet.getvalue() == ""


def test_api_sweep_with_overrides(sweeps_dir):
    import sprag_atlas

    ds = sprag_atlas.sweep(sweeps_dir / "example_1d.toml", eps="-3:1:5", sigma="0.1,1", beta=-1.0)
    assert ds.regime.dims == ("eps", "sigma") and ds.regime.shape == (5, 2)
    assert float(ds.beta) == -1.0 and ds.attrs["model"] == "1d"


def test_api_sweep_to_a_file(tmp_path):
    import sprag_atlas

    out = tmp_path / "api.nc"
    ds = sprag_atlas.sweep(model="static", theta="10:80:8", output=out)
    try:
        assert out.exists() and ds.regime.shape == (8,)
        assert "Python API" in ds.attrs["history"]
    finally:
        ds.close()
    with pytest.raises(InputError) as info:
        sprag_atlas.sweep(model="static", theta="10:80:8", output=out)
    assert info.value.field == "output"
