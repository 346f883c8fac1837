"""The console entry point (``sprag-atlas``): the command line imported and run under a
guard, so that Ctrl-C (or SIGTERM, SIGHUP) at any moment -- also in the first second,
while the libraries are imported -- ends in one line and its exit status.

Until the CLI's own handler (:class:`sprag_atlas.cli._OneLineErrors`) takes over, and
after it is done, a signal here is ``error: interrupted`` (exit 130) or ``error:
terminated (SIGTERM)`` (128 + N); an import that a Ctrl-C broke (numpy's
``ImportError: initialization failed``) counts as the interruption it is.  Once an
output file has been published a late signal changes nothing: the run reports
success (exit 0), as the CLI does (:func:`sprag_atlas.outputs.published`).  Where
the main thread cannot end the run itself within a second of the signal (numba
compiling, inside one long call of LLVM; a worker thread's block awaited), the
entry point's watchdog ends it, with the same line and status
(:func:`sprag_atlas.ending.watch`).
"""

from __future__ import annotations

import os
import signal
import sys

_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")
#: the signals met, in order (the import machinery may turn the exception into another)
_MET: list[int] = []


class Caught(KeyboardInterrupt):
    """A terminating signal, raised like Ctrl-C so that everything that cleans up after
    Ctrl-C (temporary files) cleans up after it; ``signum`` is the signal's number."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signum)


def _raise(signum, frame) -> None:
    _MET.append(signum)
    raise Caught(signum)


#: the settings OpenBLAS reads for its thread count, in its order of precedence
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def one_blas_thread(environ=os.environ) -> None:
    """Give numpy's OpenBLAS one thread, unless the user chose a count (any of
    :data:`BLAS_THREAD_VARIABLES` set): the command's parallelism is its own worker
    threads, and its linear algebra is on 2x2 and 4x4 matrices, which OpenBLAS does not
    split.  Its extra threads only compete with the workers: on the 2-DOF sweep of
    8e6 points, 0.14 s more CPU and 0.03-0.04 s more wall time (medians of 8 runs each).
    dask.distributed's nanny sets the same for its workers.  Before numpy is imported."""
    if not any(environ.get(name) for name in BLAS_THREAD_VARIABLES):
        environ["OPENBLAS_NUM_THREADS"] = "1"


def _report(signum: int) -> int:
    from .ending import report

    return report(signum)


def main() -> None:
    """Import the CLI with every terminating signal caught, then run it; once it has
    returned its status, the signals are ignored (the run is over: the interpreter's
    exit is not to be turned into a traceback) and the process ends as the CLI's own
    :func:`sprag_atlas.cli.end_process` ends it: streams flushed, ``atexit`` handlers
    run, no teardown of the imported modules (measured: 0.2-0.4 s of a 2-DOF sweep of
    8e6 points, 0.1-0.2 s of ``point``)."""
    one_blas_thread()
    guarded = []
    for name in _SIGNALS:
        signum = getattr(signal, name, None)
        if signum is not None and signal.getsignal(signum) is not signal.SIG_IGN:  # (nohup keeps SIGHUP ignored)
            signal.signal(signum, _raise)
            guarded.append(signum)
    try:
        try:
            from .ending import watch

            watch()  # (a signal the main thread cannot act on within a second: the watchdog ends the run)
            from .cli import app
        except ImportError:  # an extension's initialisation broken by the signal
            if _MET:
                raise Caught(_MET[0]) from None
            raise
        code = app(standalone_mode=False)
    except KeyboardInterrupt as exc:  # before the CLI's handler is reached, or after it returned
        code = _report(getattr(exc, "signum", signal.SIGINT))
    for signum in guarded:
        signal.signal(signum, signal.SIG_IGN)
    code = code if isinstance(code, int) else 0
    cli = sys.modules.get("sprag_atlas.cli")
    if cli is not None:  # the CLI's exit, without the interpreter's teardown (0.2-0.4 s of a sweep)
        cli.end_process(code)
    sys.stderr.flush()
    sys.exit(code)
