"""sprag_atlas.ending: a run a signal stopped ends in one line, with its status, within a
bounded time -- also where the main thread cannot act on the signal (the watchdog).

The watchdog ends a process, so its tests run in subprocesses: a main thread that never
lets the signal end it (it swallows the KeyboardInterrupt, as the old code's main thread
spent 40-110 s awaiting a compiling block) stands in for numba compiling.  The end to
end runs, from an empty kernel cache, are in test_signals.py.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from conftest import listing
from sprag_atlas import ending, outputs

pytestmark = pytest.mark.timeout(120)

#: a main thread the signal cannot end (``stuck``: the KeyboardInterrupt is swallowed, for
#: 60 s; it prints ``ready`` inside the loop that swallows it), and one it ends (``signalled``)
STUCK = """
def stuck():
    ready = False
    for _ in range(600):
        try:
            if not ready:
                ready = True
                print("ready", flush=True)
            time.sleep(0.1)
        except KeyboardInterrupt:
            pass


def signalled():
    # a main thread the signal does end: it prints ``ready`` and waits (60 s at most)
    # for the signal's KeyboardInterrupt
    try:
        print("ready", flush=True)
        time.sleep(60)
    except KeyboardInterrupt:
        pass
"""


def run_stuck(body: str, sig: int = signal.SIGTERM, env: dict | None = None) -> tuple[float, subprocess.CompletedProcess]:
    """Run ``body`` (after ``ending.watch()`` and the stuck main thread's definition; it
    prints ``ready`` when the signal may come) in a fresh interpreter, send ``sig``; the
    seconds to its end and the process."""
    code = "import os, sys, time\nfrom sprag_atlas import ending, outputs\n" + STUCK + textwrap.dedent(body)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, **(env or {})},
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.stdout.readline() == "ready\n", proc.communicate()
    sent = time.monotonic()
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    return time.monotonic() - sent, subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


@pytest.mark.parametrize("sig,line", [(signal.SIGTERM, "error: terminated (SIGTERM)"),
                                      (signal.SIGINT, "error: interrupted"),
                                      (signal.SIGHUP, "error: terminated (SIGHUP)")])
def test_the_watchdog_ends_a_main_thread_that_cannot(tmp_path, sig, line):
    target = tmp_path / "a.nc"
    took, r = run_stuck(f"""
        ending.watch()
        import signal
        signal.signal(signal.SIGTERM, signal.default_int_handler)  # (the CLI's: raise, like Ctrl-C)
        signal.signal(signal.SIGHUP, signal.default_int_handler)
        tmp = outputs.new_temp({str(target)!r})
        cleaned = {str(tmp_path / "cleaned")!r}
        with ending.on_forced_end(lambda: open(cleaned, "w").close()):
            stuck()
        """, sig)
    assert ending.GRACE <= took < ending.GRACE + 2.0, took
    assert r.returncode == 128 + sig, r
    assert r.stderr.splitlines() == [line] and r.stdout == ""
    assert listing(tmp_path) == ["cleaned"]  # the clean-up ran; the temporary file is removed


def test_after_publication_the_forced_end_is_success(tmp_path):
    target = tmp_path / "a.nc"
    took, r = run_stuck(f"""
        ending.watch()
        import signal
        signal.signal(signal.SIGTERM, signal.default_int_handler)
        with outputs.atomic_output({str(target)!r}) as tmp:
            tmp.write_text("whole")
        later = outputs.new_temp({str(tmp_path / "b.nc")!r})  # a second output, not published
        stuck()
        """)
    assert r.returncode == 0, r
    assert r.stderr.splitlines() == [f"warning: SIGTERM arrived after {str(target)!r} was published; "
                                     "the file is complete"]
    assert listing(tmp_path) == ["a.nc"] and target.read_text() == "whole"


def test_the_main_threads_own_end_is_the_only_line(tmp_path):
    # the main thread reports (ending.report) and its exit then hangs: the watchdog only
    # ends the process, with the main thread's status, and writes nothing
    took, r = run_stuck("""
        ending.watch()
        import signal, threading
        signal.signal(signal.SIGTERM, signal.default_int_handler)
        signalled()
        ending.report(signal.SIGTERM)
        threading.Event().wait(60)  # an exit that waits (a thread, a library's atexit)
        """)
    assert ending.GRACE <= took < ending.GRACE + 2.0, took
    assert r.returncode == 143, r
    assert r.stderr.splitlines() == ["error: terminated (SIGTERM)"]


def test_a_run_that_ends_within_the_grace_ends_as_before(tmp_path):
    took, r = run_stuck("""
        ending.watch()
        import signal
        signal.signal(signal.SIGTERM, signal.default_int_handler)
        signalled()
        sys.exit(ending.report(signal.SIGTERM))
        """)
    assert took < ending.GRACE, took
    assert r.returncode == 143 and r.stderr.splitlines() == ["error: terminated (SIGTERM)"]


def test_a_signal_python_cannot_raise_ends_the_run_at_once_in_one_line():
    # a signal acted on inside a __del__: Python printed 'Exception ignored in ...' and
    # the KeyboardInterrupt's traceback, and went on with the run (seen once in ~40 cold
    # runs of `point`, SIGINT 1 s in)
    took, r = run_stuck("""
        ending.watch()
        import signal
        signal.signal(signal.SIGTERM, signal.default_int_handler)

        class Slow:
            def __del__(self):
                print("ready", flush=True)
                time.sleep(30)  # the signal arrives here

        Slow()
        time.sleep(30)
        """)
    assert took < ending.GRACE, took
    assert r.returncode == 143 and r.stderr.splitlines() == ["error: terminated (SIGTERM)"], r


def test_a_hanging_clean_up_still_ends_the_process(tmp_path):
    took, r = run_stuck("""
        ending.watch()
        import signal, threading
        signal.signal(signal.SIGTERM, signal.default_int_handler)
        with ending.on_forced_end(lambda: threading.Event().wait(60)):
            stuck()
        """)
    assert took < ending.GRACE + 4 * ending.HOLD + 1.5, took
    assert r.returncode == 143, r


def test_an_ignored_signal_stays_ignored(tmp_path):
    # nohup: SIGHUP ignored, so no byte reaches the watchdog and the run goes on
    code = ("import signal, sys, time\nfrom sprag_atlas import ending\n"
            "signal.signal(signal.SIGHUP, signal.SIG_IGN)\nending.watch()\n"
            "print('ready', flush=True)\ntime.sleep(ending.GRACE + 1.0)\nprint('done')\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "ready\n"
    proc.send_signal(signal.SIGHUP)
    out, err = proc.communicate(timeout=60)
    assert (proc.returncode, out, err) == (0, "done\n", "")


def test_the_watchdog_leaves_the_signals_to_the_main_thread():
    # its thread starts with them blocked: outputs.signals_held in the main thread holds
    # them (else the kernel could deliver one to the watchdog's thread, and CPython would
    # run the handler in the main thread at once, within the held block)
    code = ("import signal, threading, json\nfrom sprag_atlas import ending\nending.watch()\n"
            "t = next(t for t in threading.enumerate() if t.name == 'sprag-atlas-signal-watch')\n"
            "status = open(f'/proc/self/task/{t.native_id}/status').read()\n"
            "mask = int(next(l for l in status.splitlines() if l.startswith('SigBlk:')).split()[1], 16)\n"
            "print(json.dumps([bool(mask >> (s - 1) & 1) for s in ending.SIGNALS]))\n")
    if not Path("/proc/self/task").exists():
        pytest.skip("needs /proc")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "[true, true, true]", out


def test_outcome():
    assert ending.outcome(signal.SIGINT, []) == ("error: interrupted", 130)
    assert ending.outcome(signal.SIGTERM, []) == ("error: terminated (SIGTERM)", 143)
    assert ending.outcome(signal.SIGHUP, []) == ("error: terminated (SIGHUP)", 129)
    line, code = ending.outcome(signal.SIGTERM, [Path("x.nc"), Path("a.nc")])
    assert code == 0 and line == "warning: SIGTERM arrived after 'a.nc' was published; the file is complete"


def test_on_forced_end_registers_for_the_block_only():
    def mark():
        pass

    with ending.on_forced_end(mark):
        assert ending._CLEANUPS[-1] is mark
    assert mark not in ending._CLEANUPS


def test_abandon_removes_the_live_temporary_files_and_publishes_nothing_after(tmp_path):
    a, b = outputs.new_temp(tmp_path / "a.nc"), outputs.new_temp(tmp_path / "b.nc")
    outputs.discard(b)
    outputs.reset_published()
    try:
        assert outputs.abandon(0.1) == []
        assert listing(tmp_path) == []
        assert not outputs._PUBLISHING.acquire(timeout=0.05)  # a publication would wait for good
    finally:
        outputs._PUBLISHING.release()
    assert a not in outputs._LIVE
