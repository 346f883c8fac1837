"""Scene -> grid -> blocks -> executor -> store.

The grid of a scene is cut into rectangular blocks of about ``chunk_points`` points
(:func:`block_shape`: whole trailing dimensions first, so a block is contiguous in C
order); by default about 32 MiB of outputs a block (:func:`default_chunk_points`).
Each block is one task, :func:`evaluate_block`, the model on the block's sub-axes.
:func:`run` is the whole pipeline, one loop: keep at most two blocks a worker
thread submitted, wait for the oldest to finish, write it to the store, submit the
next.  Memory is bounded by the block size, not by the grid size, and blocks are
written in grid order, so the file's bytes do not depend on which block finished first.

The executor (:mod:`sprag_atlas.executors`) is local threads or a dask.distributed
cluster.  Locally the kernels write where the store offers (``store.out(index)``: an
in-memory store's own arrays, so a block needs no copy), else into the arrays of a
block already written (:func:`sprag_atlas.models.evaluate_grid_into`): fresh memory
pages cost about as much as the kernels' own writes.  On a cluster, every wait is
bounded by ``scheduler_timeout``.

The engine knows no file: a store is given to :func:`run` (the functions that open
files, :func:`sprag_atlas.api.sweep_to_file` and :func:`sprag_atlas.api.sweep_scene`,
are above it).

The model functions are point-wise and deterministic, so the values written do not
depend on the block size, the worker count or the scheduler: bit for bit.
"""

from __future__ import annotations

import concurrent.futures as cf
import functools
import itertools
import math
from typing import Any, Callable, Iterator

import numpy as np

from . import vocabulary as V
from .errors import InputError
from .executors import (
    DEFAULT_SCHEDULER_TIMEOUT,
    DEFAULT_WORKERS,
    Block,
    check_executor_options,
    connect,
    executor,
    is_int,
)
from .progress import Progress
from .scenes import Scene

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
#: than this a worker, so that every worker has work and the last ones are short: the
#: workers finish within about one block of each other, so the sweep's tail (one worker
#: idle) is about half a block, 1/32 of a worker's share here.  Each block costs about
#: costs.BLOCK_SECONDS (0.5 ms) of the main thread's time besides, so this many stays
#: cheap: it binds only for grids of fewer than 2^20 x 16 points a worker (3.4e7 on two),
#: whose blocks are then 16 a worker or, at the 2^16 floor, fewer.  (At 4 a worker, the 8e6-point 2-DOF sweep of issue 30
#: ran in 8 blocks of 0.2 s, and one worker idled 0.01-0.14 s at its end.)
BLOCKS_PER_WORKER = 16
#: ... and for nonlinear outputs, whose blocks are batches of runs (a larger batch steps
#: more runs at once): at least this many a worker.
NONLINEAR_BLOCKS_PER_WORKER = 4
MIN_DEFAULT_CHUNK_POINTS = 2**16
#: Default block of a sweep with nonlinear outputs (one run, about 0.1-1 ms, a point):
#: about a second of work a task, and at least NONLINEAR_BLOCKS_PER_WORKER blocks a worker.
NONLINEAR_CHUNK_POINTS = 2**11
#: Blocks are also the HDF5 chunks, which HDF5 limits to 4 GiB (the vocabulary's bound).
MAX_CHUNK_POINTS = V.MAX_CHUNK_POINTS

def output_bytes_per_point(scene: Scene) -> int:
    """Bytes of the kernels' output arrays per grid point for the scene's outputs (of a
    design: with its arrays in SI units beside them)."""
    model = V.MODELS[scene.model]
    extra = model.stored_bytes_per_point(scene.outputs, design=True) if scene.kind == "design" else 0
    return model.bytes_per_point(scene.outputs) + extra


def default_chunk_points(scene: Scene, workers: int = DEFAULT_WORKERS) -> int:
    """Points per block when none are asked for: a power of two with about
    DEFAULT_BLOCK_BYTES of outputs, between 2^16 and DEFAULT_CHUNK_POINTS; fewer where
    the grid would otherwise give less than BLOCKS_PER_WORKER blocks a worker (but
    not below 2^16 points); NONLINEAR_CHUNK_POINTS or fewer for nonlinear outputs
    (at least NONLINEAR_BLOCKS_PER_WORKER blocks a worker)."""
    if any(o in V.NONLINEAR_OUTPUTS for o in scene.outputs):
        spread = -(-scene.n_points // (NONLINEAR_BLOCKS_PER_WORKER * max(1, int(workers))))
        return int(max(1, min(NONLINEAR_CHUNK_POINTS, spread)))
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
    """How many blocks of shape ``block`` tile ``shape`` (an exact integer)."""
    return math.prod(-(-n // b) for n, b in zip(shape, block))


def evaluate_block(
    model: str,
    axes: list[tuple[str, np.ndarray]],
    fixed: dict[str, float],
    outputs: tuple[str, ...],
    dtype: str,
    out: dict[str, np.ndarray] | None = None,
    nonlinear: dict[str, Any] | None = None,
) -> dict[str, np.ndarray]:
    """One task: the model on one block's sub-axes (runs on a worker; the values are
    the scene's, which :func:`run` checked); ``out``: arrays to overwrite (local
    threads only), the store's own at this block or a written block's.  Axes that
    arrive read-only (views of the scene's arrays, or of dask.distributed's message
    buffers) are made writable where the kernels are called, in ``models._run``.
    Nonlinear outputs (``nonlinear``: the scene's checked table) are one run a point
    through :func:`sprag_atlas.simulate.grid.evaluate_nonlinear`."""
    from .models import evaluate_grid_into

    wanted = [o for o in outputs if o not in V.NONLINEAR_OUTPUTS]
    res = evaluate_grid_into(out, model, axes, fixed, wanted or ("regime",), dtype, checked=True)
    if len(wanted) < len(outputs):
        from .simulate.grid import evaluate_nonlinear

        res.update(evaluate_nonlinear(axes, fixed, [o for o in outputs if o in V.NONLINEAR_OUTPUTS], nonlinear,
                                      dtype, model=model))
    return res


def _task(scene: Scene) -> Callable:
    """A block's task: :func:`evaluate_block`, or a design's (:func:`sprag_atlas.physical.evaluate_design_block`:
    the same models, the points mapped from physical units and the outputs back to SI)."""
    if scene.kind == "design":
        from .physical import evaluate_design_block

        return evaluate_design_block
    return evaluate_block


def _block_args(scene: Scene, index: Block, dtype: str) -> tuple:
    sub_axes = [(name, np.ascontiguousarray(values[sl])) for (name, values), sl in zip(scene.axes.items(), index)]
    return (scene.model, sub_axes, dict(scene.fixed), tuple(scene.outputs), dtype)


# ------------------------------------------------------------------------ the loop
def run(
    scene: Scene,
    store: Any,
    *,
    block: tuple[int, ...],
    dtype: str = V.EXECUTION["dtype"].default,
    workers: int = DEFAULT_WORKERS,
    scheduler: Any = None,
    scheduler_timeout: float = DEFAULT_SCHEDULER_TIMEOUT,
    progress: bool = True,
    on_block: Callable[[Block], None] | None = None,
):
    """Evaluate every block of ``scene`` and write it to ``store`` (``store.write(ix, res)``).

    Returns the nonlinear runs' :class:`~sprag_atlas.simulate.settle.UnsettledTally`
    (None without nonlinear outputs), which a store with ``annotate(attrs)`` also gets as
    global attributes (:func:`nonlinear_attrs`).

    ``scheduler``: None (``workers`` local threads), an address, or a
    dask.distributed Client.  Blocks are written in the order they were submitted (the
    grid's C order), so a file's bytes do not depend on which block finishes first; at
    most ``IN_FLIGHT_PER_THREAD`` blocks a thread are submitted and not yet written.
    A store may offer, with ``store.out(index)``, its own arrays at a block for the
    kernels to write into (or None); then ``store.write`` gets them back.  Otherwise
    ``store.write`` must copy what it keeps: locally, a written block's arrays are
    overwritten by a later block (fresh memory pages cost this machine about as much
    as the kernels' own writes: measured, 1.4-2x on a 1-DOF sweep of all outputs).
    """
    for name, values in [*scene.axes.items(), *((n, [v]) for n, v in scene.fixed.items())]:
        V.check_values(name, values)  # once a sweep (a Scene made by hand, too), not a block
    total = n_blocks(scene.shape, block)
    bar = sweep_progress(total, scene.n_points, progress)
    todo = iter_blocks(scene.shape, block)
    task = functools.partial(_task(scene), **({"nonlinear": dict(scene.nonlinear)} if scene.nonlinear else {}),
                             **({"table": scene.table} if getattr(scene, "table", ()) else {}))
    tally = None  # the nonlinear runs' outcomes (simulate.settle.UnsettledTally), block by block
    with connect(scheduler, scheduler_timeout) as client, \
            executor(client, workers, scheduler_timeout, total) as ex:
        # where the kernels write: the store's own arrays where it offers them (and the
        # block runs in this process), else a written block's arrays, else new ones
        offer = getattr(store, "out", None) if ex.local else None
        pending: dict[cf.Future, tuple[Block, bool]] = {}  # block, and whether its arrays are the store's
        written: list[dict] = []  # written blocks, whose arrays the next blocks overwrite
        try:
            while True:
                for ix in itertools.islice(todo, ex.in_flight - len(pending)):
                    out = offer(ix) if offer is not None else None
                    owned = out is not None
                    if not owned and written:
                        out = written.pop()
                    fut = ex.submit(task, *_block_args(scene, ix, dtype), out)
                    pending[fut] = ix, owned
                if not pending:
                    break
                fut = next(iter(pending))  # the oldest: blocks are written in grid order
                ex.wait(fut)
                ix, owned = pending.pop(fut)
                res = ex.result(fut, ix)
                tally = _take_tally(res, tally)
                store.write(ix, res)
                if ex.local and not owned:
                    written.append(res)
                if on_block is not None:
                    on_block(ix)
                bar.update()
        finally:
            for fut in pending:
                fut.cancel()
            bar.close()
    if tally is not None and hasattr(store, "annotate"):
        store.annotate(nonlinear_attrs(scene, tally))
    return tally


def _take_tally(res: dict, tally):
    """A nonlinear block's :class:`~sprag_atlas.simulate.settle.UnsettledTally`, taken out
    of its results (the store writes only variables) and added to the sweep's."""
    block = res.pop("nonlinear_tally", None)
    if block is None:
        return tally
    if tally is None:
        return block
    tally.add(block)
    return tally


def nonlinear_attrs(scene: Scene, tally) -> dict[str, str]:
    """The global attributes of a nonlinear sweep's outcome: ``nonlinear_summary`` (the
    closing line: the share unsettled and the t_end that would settle them) and
    ``nonlinear_response_counts`` (``name=count`` of every response)."""
    code = V.RESPONSE_FLAGS.index("unsettled")
    counts = " ".join(f"{name}={int(n)}" for name, n in zip(V.RESPONSE_FLAGS, tally.counts))
    return {"nonlinear_summary": tally.line(float(V.check_nonlinear(scene.nonlinear)["t_end"]), code),
            "nonlinear_response_counts": counts}


def sweep_progress(total: int, points: int, enabled: bool, stream=None) -> Progress:
    """The sweep's bar (:class:`sprag_atlas.progress.Progress`): blocks done and points a
    second, on ``stream`` (stderr) when it is a terminal."""
    def describe(done: float, total: float, elapsed: float) -> str:
        rate = (done / total if total else 1.0) * points / elapsed
        return f"{done}/{total} blocks  {rate:.3g} points/s"

    return Progress(total, enabled=enabled, stream=stream, describe=describe)


def blocks_for(scene: Scene, chunk_points: int | None, workers: int) -> tuple[int, ...]:
    """The block shape for ``chunk_points`` points, or the default for the scene."""
    return block_shape(scene.shape, int(chunk_points or default_chunk_points(scene, workers)))


def check_scene(scene: Scene) -> None:
    """What a scene's points must be before any block runs: a design's atlas coordinates
    within the atlas's supported ranges (:func:`sprag_atlas.physical.check_design`); a scene
    asking for nonlinear outputs realisable by its law somewhere (one point that cannot be
    realised is a flag).  InputError otherwise."""
    if scene.kind == "design":
        from .physical import check_design

        check_design(scene)
    if any(o in V.NONLINEAR_OUTPUTS for o in scene.outputs) and not getattr(scene, "table", ()):
        # (a design's friction table is the law of every point: mu0 and C_mu are its own at V)
        from .simulate.grid import check_realisable

        # beta has the sign of C_mu (Eq. 14: beta = C_mu L/sqrt(m k2)), which is what the law's branch needs
        slope = "C_mu" if scene.kind == "design" else "beta"
        betas = scene.axes[slope] if slope in scene.axes else [scene.fixed[slope]]
        check_realisable(scene.nonlinear, betas)



def check_run_options(workers: int, chunk_points: int | None, scheduler: str | None,
                      scheduler_timeout: float = DEFAULT_SCHEDULER_TIMEOUT) -> None:
    """InputError for a bad option, before anything is computed or connected."""
    check_executor_options(workers, scheduler, scheduler_timeout)
    if chunk_points is not None and (not is_int(chunk_points)
                                     or not 1 <= chunk_points <= MAX_CHUNK_POINTS):
        raise InputError(
            "chunk_points", f"must be an integer in 1..{MAX_CHUNK_POINTS}, got {chunk_points!r}"
        )


# ------------------------------------------------------------- scattered points
def evaluate_points_task(model: str, outputs: tuple[str, ...], params: dict[str, np.ndarray],
                         design: bool = False, table: tuple = ()) -> dict:
    """One task of scattered points: :func:`sprag_atlas.models.evaluate_points` (of a design's
    physical parameters: :func:`sprag_atlas.physical.evaluate_design_points`, in SI units; runs on a
    worker; point-wise, so the values do not depend on how the points are split)."""
    if design:
        from .physical import evaluate_design_points

        return evaluate_design_points(model, outputs, table, **params)
    from .models import evaluate_points

    return evaluate_points(model, outputs, **params)
