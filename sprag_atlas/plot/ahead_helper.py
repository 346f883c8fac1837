"""The helper process of :mod:`sprag_atlas.plot.ahead`: ``python -m
sprag_atlas.plot.ahead_helper PARENT_PID FOLDER NAME ...`` compiles, into the kernel cache,
what the atlas's figures NAME ... will need (a module of its own: it imports the gallery,
which imports :mod:`.ahead`)."""

from __future__ import annotations

import os
import shutil
import sys
import threading
import time
from pathlib import Path
from typing import Sequence

from .ahead import IDLE_TASKS, PARENT_POLL, QUALITY


def _exit_with_parent(parent: int, folder: str) -> None:
    """End this process, and remove ``folder``, as soon as ``parent`` is no longer its
    parent (the atlas died without killing it)."""
    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_POLL)
        shutil.rmtree(folder, ignore_errors=True)
        os._exit(0)

    threading.Thread(target=watch, daemon=True).start()


def main(argv: Sequence[str]) -> int:
    """The helper: ``python -m sprag_atlas.plot.ahead_helper PARENT_PID FOLDER NAME ...`` renders
    each named figure at :data:`QUALITY` into FOLDER (the atlas removes it), in the order
    given but the nonlinear figures last, after the batched integrators first
    (:func:`compile_batched`: the nonlinear figures' costliest kernels); a figure that
    fails is skipped (the atlas compiles, and reports, what this could not)."""
    parent, folder, names = int(argv[0]), argv[1], list(argv[2:])
    _exit_with_parent(parent, folder)
    from .gallery import all_figures

    figures = all_figures()
    known = [name for name in names if name in figures]
    nonlinear = [name for name in known if "nonlinear" in figures[name].tags]
    tasks = [(name, figures[name].render) for name in known if name not in nonlinear]
    tasks += [(name, figures[name].render) for name in nonlinear]
    if nonlinear:
        tasks.insert(0, ("batched", lambda out, quality: compile_batched()))
    idle = 0
    for name, render in tasks:
        before = entry_count()
        try:
            render(Path(folder) / f"{name}.png", QUALITY)
        except Exception:  # noqa: BLE001 -- an optimisation only: the atlas has the error to report
            pass
        idle = idle + 1 if entry_count() == before else 0
        if idle == IDLE_TASKS:
            break
    return 0


def entry_count() -> int:
    """How many compiled entries the cache holds for the package's current sources."""
    from ..models import _cache

    return sum(1 for _ in _cache.cache_root().glob(f"*_{_cache.entries_key()}/*.nbc"))


def compile_batched() -> None:
    """Compile (or load) the batched nonlinear integrators, 1-DOF and 2-DOF, both laws: one
    short run each.  The helper does this first: they are the costliest kernels of the
    nonlinear figures and no linear figure shares them, so the atlas, compiling the
    first figures' kernels meanwhile, does not compile the same kernels at the same time."""
    from ..simulate import realise
    from ..simulate.batch import BatchOptions, simulate_batch

    for real in (realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9),
                 realise(model="2d", gamma=2.0, theta=120.0, mu0=0.5, beta=-0.2, sigma=1.5)):
        for method in ("event-driven", "smooth"):
            simulate_batch([real], BatchOptions(method=method, t_end=5.0))




if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
