"""Scene -> grid -> blocks -> Dask tasks -> results streamed to a store.

The grid of a scene is cut into rectangular blocks of about ``chunk_points`` points
(:func:`block_shape`: whole trailing dimensions first, so a block is contiguous in C
order); by default about 32 MiB of outputs a block (:func:`default_chunk_points`).
Each block is one Dask task calling :func:`sprag_atlas.models.evaluate_grid` on the
block's sub-axes; the main process receives finished blocks and writes them
to the store. At most a bounded number of blocks is pending at any time (a few per
worker thread), so memory is bounded by the block size, not by the grid size.

Schedulers:

* local (default): Dask's threaded scheduler on a pool of ``workers`` threads (the
  compiled kernels release the GIL). Blocks go to Dask in windows of ``workers``
  blocks, two windows in flight on the same pool, so the workers never wait at a
  window's end; the main thread writes finished windows meanwhile.
* ``scheduler="tcp://host:port"``: a :class:`dask.distributed.Client` on that
  scheduler; blocks are submitted as futures, at most ``2 *`` the cluster's thread
  count at a time, and written in completion order.

The model functions are point-wise and deterministic, so the values written do not
depend on the block size, the worker count or the scheduler: bit for bit.
"""

from __future__ import annotations

import collections
import itertools
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping

import numpy as np

from .errors import InputError
from .scenes import Scene, build_scene
from .store import (
    DEFAULT_COMPRESSION,
    AtlasWriter,
    MemoryStore,
    check_compression,
    check_dtype,
    check_target,
)

#: Largest default block: 2**20 points is 1 MB of regime labels, a reasonable HDF5
#: chunk, and long enough per task (~5 ms for the fastest kernel, regime only) that
#: the per-block overhead (~0.3 ms) stays small.
DEFAULT_CHUNK_POINTS = 2**20
#: Default blocks hold about this many bytes of output arrays (the kernels' own
#: float64 arrays): a first block's fresh pages cost about as much as the kernel's
#: writes, so smaller blocks for heavy outputs cut a sweep's start-up cost.  Measured
#: on a 10^7-point 1-DOF sweep with all outputs (50 bytes a point), 2 workers:
#: 2^19-point blocks (26 MB) 12 % faster than 2^20; regime only, 2^20 stays best.
DEFAULT_BLOCK_BYTES = 32 * 2**20
#: Default blocks are made smaller for grids that would otherwise give fewer blocks
#: than this a worker, so that every worker has work and the last ones are short.
BLOCKS_PER_WORKER = 4
MIN_DEFAULT_CHUNK_POINTS = 2**16
DEFAULT_WORKERS = 2
#: Blocks are also the HDF5 chunks, which HDF5 limits to 4 GiB: 2**26 points keep the
#: largest (2-DOF eigenvalues, 4 float64 roots a point) at 2 GiB.
MAX_CHUNK_POINTS = 2**26

Block = tuple[slice, ...]


def output_bytes_per_point(scene: Scene) -> int:
    """Bytes of the kernels' output arrays per grid point for the scene's outputs."""
    from .models import NROOTS  # (lazily: the models load the compiled kernels)

    outs = set(scene.outputs)
    nroot = NROOTS.get(scene.model, 0)
    n = 1  # regime (int8), always computed
    if "normal_force_ratio" in outs:
        n += 8
    if nroot and outs & {"growth_rate", "frequency", "eigenvalues"}:
        n += 8 + 8 + 1  # growth rate, frequency, ill_conditioned
        if "eigenvalues" in outs:
            n += 2 * 8 * nroot
    return n


def default_chunk_points(scene: Scene, workers: int = DEFAULT_WORKERS) -> int:
    """Points per block when none are asked for: a power of two with about
    DEFAULT_BLOCK_BYTES of outputs, between 2^16 and DEFAULT_CHUNK_POINTS; fewer where
    the grid would otherwise give less than BLOCKS_PER_WORKER blocks a worker (but
    not below 2^16 points)."""
    pts = DEFAULT_BLOCK_BYTES // output_bytes_per_point(scene)
    pts = 1 << max(0, int(pts).bit_length() - 1)
    pts = min(DEFAULT_CHUNK_POINTS, max(MIN_DEFAULT_CHUNK_POINTS, pts))
    spread = -(-scene.n_points // (BLOCKS_PER_WORKER * max(1, int(workers))))
    return int(max(MIN_DEFAULT_CHUNK_POINTS, min(pts, spread)))


def block_shape(shape: tuple[int, ...], chunk_points: int) -> tuple[int, ...]:
    """The shape of the blocks that tile ``shape`` with about ``chunk_points`` points each.

    Filled from the last dimension: whole trailing dimensions while they fit, then a
    part of the next one, and 1 along the leading ones.  That part is cut evenly: the
    fewest pieces of at most the budget, of equal length but the last (no short
    remainder block for one worker to finish alone).
    """
    if chunk_points < 1:
        raise InputError("chunk_points", f"must be >= 1, got {chunk_points}")
    out = [1] * len(shape)
    budget = int(chunk_points)
    for i in range(len(shape) - 1, -1, -1):
        take = max(1, min(shape[i], budget))
        pieces = -(-shape[i] // take)
        take = max(1, -(-shape[i] // pieces))
        out[i] = take
        budget //= take
        if budget <= 1 or take < shape[i]:
            break
    return tuple(out)


def iter_blocks(shape: tuple[int, ...], block: tuple[int, ...]) -> Iterator[Block]:
    """The blocks' index tuples in C order."""
    ranges = [range(0, n, b) for n, b in zip(shape, block)]
    for starts in itertools.product(*ranges):
        yield tuple(slice(s, min(s + b, n)) for s, b, n in zip(starts, block, shape))


def n_blocks(shape: tuple[int, ...], block: tuple[int, ...]) -> int:
    return int(np.prod([-(-n // b) for n, b in zip(shape, block)], dtype=np.int64))


def evaluate_block(
    model: str,
    axes: list[tuple[str, np.ndarray]],
    fixed: dict[str, float],
    outputs: tuple[str, ...],
    dtype: str,
    recycled: "_BufferPool | None" = None,
) -> dict[str, np.ndarray]:
    """One task: the model on one block's sub-axes (runs on a worker).

    ``recycled``: already written results whose arrays this block may reuse (local
    runs only)."""
    from .models import evaluate_grid

    # Fresh writable copies: arrays that arrive through dask.distributed may be
    # read-only views of the message buffers, and a mix of read-only and writable
    # axes would give the compiled kernels differently typed arguments.
    axes = [(name, np.array(values, dtype=np.float64)) for name, values in axes]
    buffers = None
    if recycled is not None:
        buffers = recycled.get(int(np.prod([len(v) for _, v in axes])))
    return evaluate_grid(model, axes, dict(fixed), tuple(outputs), dtype=np.dtype(dtype).type,
                         buffers=buffers)


def _block_args(scene: Scene, index: Block, dtype: str) -> tuple:
    sub_axes = [(name, np.ascontiguousarray(values[sl])) for (name, values), sl in zip(scene.axes.items(), index)]
    return (scene.model, sub_axes, dict(scene.fixed), tuple(scene.outputs), dtype)


# ---------------------------------------------------------------------- schedulers
def _run_local(
    scene: Scene, blocks: Iterator[Block], dtype: str, workers: int,
    recycled: "_BufferPool | None" = None,
) -> Iterator[tuple[Block, dict]]:
    """Dask's threaded scheduler on one pool of ``workers`` threads, windows of
    ``workers`` blocks, two windows in flight.

    Each window is one call of Dask's threaded scheduler (``dask.threaded.get``); the
    next window's tasks are already queued on the shared pool when a window's last
    block finishes, so no worker idles at the window boundary.  Results are yielded
    in block order.  Results already written come back through ``recycled`` and their
    arrays are reused by later blocks (fresh pages cost as much as the kernels' own
    writes)."""
    from dask.threaded import get

    window = workers
    depth = 2

    def compute(batch: list[Block]) -> list:
        # a plain task graph for the threaded scheduler: one task a block, no
        # dependencies (dask.delayed + dask.compute costs ~1 ms a window more, all of it
        # under the GIL); keys need only be unique within one graph
        keys = [("sprag-block", i) for i in range(len(batch))]
        graph = {key: (evaluate_block, *_block_args(scene, ix, dtype), recycled)
                 for key, ix in zip(keys, batch)}
        return get(graph, keys, pool=pool)

    pool = _pool("sprag-worker", workers)
    driver = _pool("sprag-driver", depth)
    pending: collections.deque = collections.deque()
    try:
        def submit_next() -> None:
            batch = list(itertools.islice(blocks, window))
            if batch:
                pending.append((batch, driver.submit(compute, batch)))

        for _ in range(depth):
            submit_next()
        while pending:
            batch, fut = pending.popleft()
            results = fut.result()
            submit_next()
            for ix, res in zip(batch, results):
                yield ix, res
            del results, batch
    finally:
        # a run stopped early (an error while writing): wait for what is in flight, so
        # no block of this run is still computing when the caller goes on
        for _, fut in pending:
            fut.cancel()
        for _, fut in pending:
            if not fut.cancelled():
                fut.exception()


_POOLS: dict[tuple[str, int], ThreadPoolExecutor] = {}
_POOLS_LOCK = threading.Lock()


def _pool(name: str, threads: int) -> ThreadPoolExecutor:
    """A thread pool kept for the life of the process (as Dask keeps its default
    pool): starting and joining threads for every sweep costs about 2 ms a run.
    Idle threads cost nothing and end with the interpreter."""
    with _POOLS_LOCK:
        pool = _POOLS.get((name, threads))
        if pool is None:
            pool = _POOLS[(name, threads)] = ThreadPoolExecutor(
                threads, thread_name_prefix=f"{name}-{threads}")
        return pool


#: how long to wait for a dask.distributed scheduler to answer
CONNECT_TIMEOUT = "10s"


@contextmanager
def connect(scheduler: Any) -> Iterator[Any]:
    """A dask.distributed Client for ``scheduler`` (an address, or a Client, or None).

    An address is connected here (InputError("scheduler", ...) if nobody answers) and
    closed on exit; a Client is passed through; None gives None (local scheduler).
    """
    if scheduler is None or not isinstance(scheduler, str):
        yield scheduler
        return
    from distributed import Client

    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except Exception as exc:
        raise InputError("scheduler", f"cannot connect to {scheduler!r}: {exc}") from None
    try:
        yield client
    finally:
        client.close()


def _run_distributed(
    scene: Scene, blocks: Iterator[Block], dtype: str, client: Any
) -> Iterator[tuple[Block, dict]]:
    """Futures on a dask.distributed cluster, a bounded number in flight."""
    from distributed import as_completed

    nthreads = sum(client.nthreads().values()) or 1
    window = max(2, 2 * nthreads)
    index_of: dict[str, Block] = {}

    def submit(ix: Block):
        fut = client.submit(evaluate_block, *_block_args(scene, ix, dtype), pure=False)
        index_of[fut.key] = ix
        return fut

    pending = [submit(ix) for ix in itertools.islice(blocks, window)]
    ac = as_completed(pending, loop=client.loop)
    del pending
    try:
        for fut in ac:
            res = fut.result()
            ix = index_of.pop(fut.key)
            fut.release()
            nxt = next(blocks, None)
            if nxt is not None:
                ac.add(submit(nxt))
            yield ix, res
            del res
    finally:
        for fut in list(ac.futures):
            fut.cancel()


class _Progress:
    """A one-line progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, total: int, points: int, enabled: bool, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = bool(enabled) and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.total, self.points, self.done = total, points, 0
        self.t0 = time.perf_counter()
        self.last = 0.0

    def update(self, n: int = 1) -> None:
        self.done += n
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self.last < 0.1 and self.done < self.total:
            return
        self.last = now
        frac = self.done / self.total if self.total else 1.0
        width = 30
        bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
        rate = frac * self.points / max(now - self.t0, 1e-9)
        self.stream.write(
            f"\r[{bar}] {frac:6.1%}  {self.done}/{self.total} blocks  {rate:.3g} points/s"
        )
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


def run(
    scene: Scene,
    store: Any,
    *,
    block: tuple[int, ...],
    dtype: str = "float64",
    workers: int = DEFAULT_WORKERS,
    scheduler: Any = None,
    progress: bool = True,
    on_block: Callable[[Block], None] | None = None,
) -> None:
    """Evaluate every block of ``scene`` and write it to ``store`` (``store.write(ix, res)``).

    ``store.write`` must copy what it keeps: in local runs the arrays of a written
    block are reused by later blocks, and by later runs (:class:`_BufferCache`).

    ``scheduler``: None (local threads), an address, or a dask.distributed Client.
    """
    blocks = iter_blocks(scene.shape, block)
    bar = _Progress(n_blocks(scene.shape, block), scene.n_points, progress)
    # written results, for reuse by later local blocks (the stores copy what they
    # write), seeded with those a previous run of the same kind left behind
    key = (scene.model, tuple(scene.outputs), np.dtype(dtype).str)
    with connect(scheduler) as client:
        recycled = None
        if client is not None:
            stream = _run_distributed(scene, blocks, dtype, client)
        else:
            recycled = _BufferPool(2 * int(workers) + 2, _BUFFERS.take(key))
            stream = _run_local(scene, blocks, dtype, workers, recycled)
        try:
            for ix, res in stream:
                store.write(ix, res)
                if recycled is not None:
                    recycled.put(res)
                del res
                if on_block is not None:
                    on_block(ix)
                bar.update()
        finally:
            stream.close()
            bar.close()
            if recycled is not None:
                _BUFFERS.keep(key, recycled.drain())


class _BufferPool:
    """Written results of one local run, by point count, whose arrays later blocks
    of that size overwrite: a sweep does not pay for fresh pages block after block.
    At most ``limit`` results are held (a run has about ``2 * workers + 2`` in
    circulation).  Thread-safe."""

    def __init__(self, limit: int, results: list | None = None) -> None:
        self.limit = limit
        self._lock = threading.Lock()
        self._free: list[dict] = list(results or [])[:limit]

    def get(self, points: int) -> dict | None:
        with self._lock:
            for i, res in enumerate(self._free):
                if res["regime"].size == points:
                    return self._free.pop(i)
        return None

    def put(self, res: dict) -> None:
        with self._lock:
            if len(self._free) < self.limit:
                self._free.append(res)

    def drain(self) -> list[dict]:
        with self._lock:
            out, self._free = self._free, []
            return out


#: Bytes of written blocks' arrays kept between local runs (see :class:`_BufferCache`).
BUFFER_CACHE_BYTES = 256 * 2**20


class _BufferCache:
    """The result arrays local runs leave behind, for the next run of the same model,
    outputs and dtype (for example the rounds of a benchmark, or the scenes of an
    atlas that share a grid).

    Fresh pages cost this machine about as much again as the kernels' own writes:
    a first touch runs at 2-3 GB/s, a second at 5-6 GB/s.  Up to
    :data:`BUFFER_CACHE_BYTES` are kept in all, the most recent run's first;
    :func:`release_buffers` gives them back.  Thread-safe: a run takes the arrays it
    uses out of the cache, so two concurrent runs never share one."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._sets: collections.OrderedDict = collections.OrderedDict()

    def take(self, key) -> list:
        with self._lock:
            return self._sets.pop(key, [])

    def keep(self, key, results: list) -> None:
        if not results:
            return
        with self._lock:
            self._sets[key] = results
            self._sets.move_to_end(key, last=False)
            total = 0
            for k in list(self._sets):
                kept = []
                for res in self._sets[k]:
                    size = sum(a.nbytes for a in res.values())
                    if total + size <= BUFFER_CACHE_BYTES:
                        kept.append(res)
                        total += size
                if kept:
                    self._sets[k] = kept
                else:
                    del self._sets[k]

    def nbytes(self) -> int:
        with self._lock:
            return sum(a.nbytes for sets in self._sets.values() for res in sets
                       for a in res.values())

    def clear(self) -> None:
        with self._lock:
            self._sets.clear()


_BUFFERS = _BufferCache()


def release_buffers() -> None:
    """Free the block arrays kept from earlier local runs (see :class:`_BufferCache`)."""
    _BUFFERS.clear()


def _blocks_of(scene: Scene, chunk_points: int | None, workers: int) -> tuple[int, ...]:
    """The block shape for ``chunk_points`` points, or the default for the scene."""
    return block_shape(scene.shape, int(chunk_points or default_chunk_points(scene, workers)))


def _check_run_options(workers: int, chunk_points: int | None, scheduler: str | None) -> None:
    if not isinstance(workers, (int, np.integer)) or isinstance(workers, bool) or workers < 1:
        raise InputError("workers", f"must be an integer >= 1, got {workers!r}")
    if chunk_points is None:
        pass
    elif (not isinstance(chunk_points, (int, np.integer)) or isinstance(chunk_points, bool)
          or not 1 <= chunk_points <= MAX_CHUNK_POINTS):
        raise InputError(
            "chunk_points", f"must be an integer in 1..{MAX_CHUNK_POINTS}, got {chunk_points!r}"
        )
    if scheduler is not None:
        if not isinstance(scheduler, str) or "://" not in scheduler:
            raise InputError(
                "scheduler", f"expected an address like tcp://host:8786, got {scheduler!r}"
            )


def sweep_to_file(
    scene: Scene,
    output: str | Path,
    *,
    overwrite: bool = False,
    workers: int = DEFAULT_WORKERS,
    chunk_points: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    compression: str = DEFAULT_COMPRESSION,
    complevel: int | None = None,
    dtype: str = "float64",
    history: str | None = None,
) -> Path:
    """Sweep ``scene`` into the NetCDF file ``output``, atomically; returns its path.

    Every option is checked (and the target is refused if it exists and not
    ``overwrite``) before any computation.
    """
    _check_run_options(workers, chunk_points, scheduler)
    check_compression(compression, complevel)
    dt = np.dtype(check_dtype(dtype)).name
    path = check_target(output, overwrite)
    block = _blocks_of(scene, chunk_points, workers)
    with connect(scheduler) as client:  # an unreachable scheduler fails before any file
        with AtlasWriter(
            path,
            scene,
            chunk_shape=block,
            overwrite=overwrite,
            compression=compression,
            complevel=complevel,
            dtype=dt,
            history=history,
        ) as writer:
            run(scene, writer, block=block, dtype=dt, workers=int(workers), scheduler=client, progress=progress)
    return path


def sweep(
    scene_or_path: Scene | str | Path | Mapping[str, Any] | None = None,
    *,
    workers: int = DEFAULT_WORKERS,
    chunk_points: int | None = None,
    scheduler: str | None = None,
    progress: bool = False,
    dtype: str = "float64",
    output: str | Path | None = None,
    overwrite: bool = False,
    compression: str = DEFAULT_COMPRESSION,
    **overrides: Any,
):
    """Sweep a scene and return the atlas as an :class:`xarray.Dataset`.

    ``scene_or_path`` is a :class:`~sprag_atlas.scenes.Scene`, a TOML scene file or a
    scene table; ``overrides`` are those of :func:`~sprag_atlas.scenes.build_scene`
    (``model``, ``outputs``, ``eps``, ``theta``, ``mu0``, ``sigma``, ``beta``,
    ``gamma``: a string in the axis syntax, a number, or a sequence). Without
    ``output`` the result is computed in memory (same schema as the file); with it,
    the file is written as by the ``sweep`` command and opened lazily.

    Example::

        ds = sprag_atlas.sweep(model="1d", eps="-3:1:81", sigma="log:0.01:10:61", beta=-1.0)
        ds.regime.plot()
    """
    if isinstance(scene_or_path, Scene) and not overrides:
        scene = scene_or_path
    else:
        scene = build_scene(scene_or_path, **overrides)
    from .store import history_line

    history = history_line(f"sprag_atlas.sweep() (Python API), scene {scene.name!r}")
    if output is not None:
        from .store import open_atlas

        sweep_to_file(
            scene,
            output,
            overwrite=overwrite,
            workers=workers,
            chunk_points=chunk_points,
            scheduler=scheduler,
            progress=progress,
            compression=compression,
            dtype=dtype,
            history=history,
        )
        return open_atlas(output)
    _check_run_options(workers, chunk_points, scheduler)
    dt = np.dtype(check_dtype(dtype)).name
    store = MemoryStore(scene, dtype=dt, history=history)
    block = _blocks_of(scene, chunk_points, workers)
    run(scene, store, block=block, dtype=dt, workers=int(workers), scheduler=scheduler, progress=progress)
    return store.dataset()
