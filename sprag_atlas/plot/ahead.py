"""Compiling ahead: the kernels of an atlas's later figures, compiled by a second process.

Most of an atlas from an empty kernel cache is numba compiling, on one core (the
figures are rendered one after another, and a compilation holds its process), while
the other core idles.  :func:`compiling_ahead` starts a helper process beside the
atlas (:mod:`.ahead_helper`) that compiles the batched nonlinear integrators first (no
linear figure shares their kernels, so the two processes do not compile the same ones
at once), then renders the figures still to come, the last first and the nonlinear
ones after the linear ones, at the quality ``test`` (tiny grids and short runs, but the
same compiled kernels: the 2-DOF and damped models) into a temporary folder the atlas
removes again, until two tasks in a row compiled nothing (a warm cache, or the atlas
has caught up).  Whatever the helper compiles goes into the same on-disk cache
(:mod:`sprag_atlas.models._cache`),
where the atlas, reaching that figure, loads it instead of compiling it.

The helper is only an optimisation: it writes nothing but cache entries (saved under
the cache folder's lock, so two processes never mix up entries), its output and errors
go nowhere, and the atlas's own figures, index, report lines and errors are exactly
what they would be without it.  It is killed when the atlas ends, however it ends (a
figure's error, Ctrl-C, SIGTERM -- also a signal that ends the atlas from another
thread while this process compiles: :func:`sprag_atlas.ending.on_forced_end`), and it
ends itself if the atlas process dies without killing it.  It is not started where it
cannot help: for fewer than two figures, at the quality ``test`` (the atlas itself is
then as cheap as the helper), or where the cache folder cannot be written (each
process would compile into a private folder).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
from typing import Iterator, Sequence

from ..ending import on_forced_end

#: the quality the helper renders at (the figures' tiny grids, same kernels)
QUALITY = "test"
#: seconds between the helper's checks that the atlas process is still alive
PARENT_POLL = 0.5
#: the helper stops after this many tasks in a row that compiled nothing: the cache held
#: their kernels already (a warm cache), or the atlas got there first
IDLE_TASKS = 2
#: the helper process's module (:mod:`sprag_atlas.plot.ahead_helper`: it imports the
#: gallery, which imports this module)
HELPER = "sprag_atlas.plot.ahead_helper"


def helper_figures(chosen: Sequence[str], quality: str) -> list[str]:
    """The figures the helper renders: those after the first, the last first; none where
    it cannot help (fewer than two figures, or the atlas is at the helper's quality)."""
    if quality == QUALITY or len(chosen) < 2:
        return []
    return list(reversed(chosen[1:]))


def _cache_writable() -> bool:
    from ..models import _cache

    root = _cache.cache_root()
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(root, os.W_OK | os.X_OK)


@contextlib.contextmanager
def compiling_ahead(chosen: Sequence[str], quality: str) -> Iterator[subprocess.Popen | None]:
    """While the block runs, a helper process compiles the kernels of ``chosen``'s later
    figures (:func:`helper_figures`); it is killed when the block ends.  Yields the
    process, or None where none was started (nothing to do, or it could not start)."""
    names = helper_figures(chosen, quality)
    proc = folder = None
    if names and _cache_writable():
        try:
            folder = tempfile.mkdtemp(prefix="sprag-atlas-ahead-")
            proc = subprocess.Popen([sys.executable, "-m", HELPER, str(os.getpid()), folder, *names],
                                    stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, close_fds=True)
        except OSError:
            proc = None
    with on_forced_end(lambda: _stop(proc, folder, wait=False)):  # (a signal while this process compiles)
        try:
            yield proc
        finally:
            _stop(proc, folder)


def _stop(proc: subprocess.Popen | None, folder: str | None, wait: bool = True) -> None:
    """Kill the helper (and reap it, if ``wait``) and remove its folder."""
    if proc is not None:
        proc.kill()
        if wait:
            proc.wait()
    if folder is not None:
        shutil.rmtree(folder, ignore_errors=True)
