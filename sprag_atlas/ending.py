"""How a run that a terminating signal stopped ends: one line, its status, within a bounded time.

SIGINT, SIGTERM and SIGHUP become an exception in the main thread
(:mod:`sprag_atlas.launch`, :mod:`sprag_atlas.cli`), so everything that cleans up after
Ctrl-C cleans up after them, and the run ends with :func:`report`'s line and status.
But Python runs a signal's handler only between two bytecodes of the main thread:
while that thread is inside one long C call -- LLVM optimising a kernel numba compiles,
1-2 s a call -- or waits for a worker thread's block (the threaded executor awaits the
running blocks: a cold nonlinear sweep's SIGTERM took 91-108 s to end it, an atlas's
8-79 s at some moments of its compilation, on the shared 2-core VM), the run did not
end.  So the process's entry points also
:func:`watch`: the C-level handler writes the signal's number to a pipe at once
(:func:`signal.set_wakeup_fd`), and a daemon thread reading the pipe, if the process is
still there :data:`GRACE` seconds later, ends it itself (:func:`_force_end`):

1. a kernel-cache save under way is let finish, and no other starts
   (:func:`sprag_atlas.models._cache.abandon`): numba's index and data files stay consistent;
2. the clean-ups registered with :func:`on_forced_end` run, the newest first (the
   atlas's compile-ahead helper killed and its folder removed; the gallery's index
   republished with the figures done, or the folder it created removed);
3. the run's temporary output files are removed and no publication starts after
   (:func:`sprag_atlas.outputs.abandon`; one under way completes first);
4. :func:`outcome`'s line -- the main thread's own -- is written and the process ends
   with its status (``os._exit``: no interpreter clean-up, which would wait for the
   main thread).

Where Python could not raise the signal's exception at all (it was acted on inside a
``__del__``, and Python printed the exception and went on), the watchdog ends the run
at once, without a traceback (:func:`_unraisable`).  Whichever ends the run, the main
thread or the watchdog, writes the one line; the other writes nothing.  Only the entry
points watch (a library caller's process, or a test's, is never ended by this module).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager
from typing import Callable, Iterator

#: seconds the main thread has, after a terminating signal, to end the run itself
GRACE = 1.0
#: seconds the forced end waits, at most, for a step under way (a cache save, a
#: publication, the main thread writing its own line)
HOLD = 0.5
#: the terminating signals
SIGNALS = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))

#: held while the end is reported (by the main thread, or for good by the watchdog)
_END = threading.Lock()
#: the status reported, once it is (the watchdog then only ends the process with it)
_ENDED: list[int] = []
_CLEANUPS: list[Callable[[], None]] = []
_watching = False
#: set when the signal's exception was swallowed: the watchdog then ends the run at once
_SWALLOWED = threading.Event()


def outcome(signum: int, published: list) -> tuple[str, int]:
    """The line and status of a run the signal ``signum`` stopped: once an output was
    published (``published``, the targets in order), the run succeeded (0, a warning:
    the caller must be able to tell from the status that the file changed); else
    ``error: interrupted`` (130) for SIGINT, ``error: terminated (NAME)`` (128 + N)."""
    name = signal.Signals(signum).name
    if published:
        return f"warning: {name} arrived after {str(published[-1])!r} was published; the file is complete", 0
    if signum == signal.SIGINT:
        return "error: interrupted", 128 + signum
    return f"error: terminated ({name})", 128 + signum


def report(signum: int) -> int:
    """Write the line of a run the signal ``signum`` stopped (:func:`outcome`) on stderr;
    returns the status.  Waits for good if the watchdog is ending the process."""
    from .outputs import published

    with _END:
        line, code = outcome(signum, published())
        _ENDED[:] = [code]
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
    return code


@contextmanager
def on_forced_end(cleanup: Callable[[], None]) -> Iterator[None]:
    """While the block runs, ``cleanup`` is part of a forced end (step 2 above): it
    undoes what the block's own ``finally`` would, from another thread, in a bounded time."""
    _CLEANUPS.append(cleanup)
    try:
        yield
    finally:
        _CLEANUPS.remove(cleanup)


def watch(grace: float = GRACE) -> bool:
    """Bound the time from a terminating signal to the process's end (the module
    docstring); for a process's entry point, in its main thread, once.  The watchdog
    thread starts with the signals blocked, so that they are delivered to the main
    thread (and :func:`sprag_atlas.outputs.signals_held` holds them).  Returns whether
    it watches (False where the platform cannot)."""
    global _watching
    if _watching or threading.current_thread() is not threading.main_thread():
        return _watching
    try:
        read, write = os.pipe()
    except OSError:  # (no file descriptor left: the run goes on, unwatched)
        return False
    try:
        os.set_blocking(write, False)
        signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    except (ValueError, OSError):  # pragma: no cover - not POSIX
        os.close(read)
        os.close(write)
        return False
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        threading.Thread(target=_watchdog, args=(read, grace), name="sprag-atlas-signal-watch", daemon=True).start()
    except RuntimeError:  # (no thread can start: the run goes on, unwatched)
        signal.set_wakeup_fd(-1)
        return False
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    sys.unraisablehook = _unraisable(sys.unraisablehook)
    _watching = True
    return True


def _unraisable(default: Callable) -> Callable:
    """``sys.unraisablehook``: a KeyboardInterrupt (the signal's exception) that Python
    cannot raise -- the signal was acted on inside a ``__del__`` or a callback of the
    garbage collector, which printed a traceback and went on with the run -- ends the
    run at once (the watchdog's end, without the grace), in one line; any other
    exception is the ``default``'s."""
    def hook(unraisable) -> None:
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            _SWALLOWED.set()
        else:
            default(unraisable)

    return hook


def _watchdog(fd: int, grace: float) -> None:
    """Wait for the first terminating signal's byte; GRACE seconds later, end the run."""
    wanted = {int(s) for s in SIGNALS}
    while True:
        try:
            data = os.read(fd, 64)
        except OSError:  # pragma: no cover - the pipe is ours and open
            return
        first = next((b for b in data if b in wanted), None)
        if first is not None:
            break
    _SWALLOWED.wait(grace)
    _force_end(first)


def _force_end(signum: int) -> None:
    """End the process now, as the main thread would have (steps 1-4 above); whatever
    step hangs, the process ends within 4 x HOLD seconds (with 128 + N, then)."""
    last_resort = threading.Timer(4 * HOLD, os._exit, (128 + signum,))
    last_resort.daemon = True
    last_resort.start()
    claimed = _END.acquire(timeout=HOLD)  # (never released: the process ends here)
    if claimed and _ENDED:  # the main thread has reported: its exit is under way, ended here
        _exit(_ENDED[0])
    cache = sys.modules.get("sprag_atlas.models._cache")  # (not imported: no kernel, no save)
    if cache is not None:
        cache.abandon(HOLD)
    for cleanup in reversed(list(_CLEANUPS)):
        try:
            cleanup()
        except BaseException:  # noqa: BLE001 -- the others still run, and the process still ends
            pass
    from .outputs import abandon

    line, code = outcome(signum, abandon(HOLD))
    if claimed:  # (else the main thread is writing its line, stuck: a second one would be worse)
        try:
            sys.stderr.write(line + "\n")
        except (OSError, ValueError):
            pass
    _exit(code)


def flush_streams() -> None:
    """Flush stdout and stderr, as far as they still can be (a closed pipe, ``| head``:
    nothing more can be said): before an ``os._exit``, which does not."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass


def _exit(code: int) -> None:
    flush_streams()
    os._exit(code)
