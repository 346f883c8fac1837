"""Real ``sprag-atlas sweep`` processes (issue 10 §3, §6): SIGINT, SIGTERM and SIGHUP mid-sweep
remove the temporary file and end with one line and exit 128 + N; SIGKILL's leftover is
removed by the next sweep to the same target; two concurrent sweeps to one new file: exactly
one wins."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import listing

_SCRIPT = Path(sys.executable).with_name("sprag-atlas")
CLI = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "sprag_atlas.cli"]

#: 16 million 2-DOF points: well over ten seconds, so a signal lands mid-sweep
BIG = ["sweep", "--model", "2d", "--eps=-2:4:4000", "--sigma", "0.05:1.5:1000", "--gamma", "1,3",
       "--beta=-0.5,0.5", "--no-progress"]
SMALL = ["sweep", "--model", "1d", "--eps=-3:1:9", "--sigma", "0.1,0.3", "--beta=-1", "--no-progress"]

pytestmark = pytest.mark.timeout(300)


def _default_signals() -> None:
    """The run's terminating signals at their defaults, as in a user's terminal: a shell's
    background job inherits SIGINT ignored and ``nohup`` SIGHUP, and the run keeps an
    ignored signal ignored (as nohup asks), so a test sending it would test nothing."""
    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        signal.signal(getattr(signal, name), signal.SIG_DFL)


def start(args, out: Path, **kw) -> subprocess.Popen:
    return subprocess.Popen([*CLI, *args, "-o", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)


def temps(folder: Path, target: str) -> list[str]:
    return [n for n in listing(folder) if n.startswith(f".{target}.") and ".tmp" in n]


def wait_for_temp(proc: subprocess.Popen, folder: Path, target: str, timeout: float = 120) -> str:
    """Wait until the sweep has its temporary file open (the sweep is under way)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = temps(folder, target)
        if found:
            time.sleep(0.5)  # into the block loop
            return found[0]
        if proc.poll() is not None:
            pytest.fail(f"the sweep ended before its temporary file appeared: {proc.communicate()}")
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    pytest.fail("no temporary file within the timeout")


@pytest.mark.parametrize(
    "sig,line",
    [(signal.SIGINT, "error: interrupted"),
     (signal.SIGTERM, "error: terminated (SIGTERM)"),
     (signal.SIGHUP, "error: terminated (SIGHUP)")],
)
def test_signal_mid_sweep_cleans_up(tmp_path, sig, line):
    proc = start(BIG, tmp_path / "big.nc", preexec_fn=_default_signals)
    tmp = wait_for_temp(proc, tmp_path, "big.nc")
    assert str(proc.pid) in tmp  # the writer's PID is in the name
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, (proc.returncode, out, err)
    assert err.splitlines() == [line], err
    assert out == ""
    assert listing(tmp_path) == []  # no temporary file, no target


def test_sighup_ignored_under_nohup(tmp_path):
    """A run started with SIGHUP ignored (nohup) keeps running when the terminal goes."""
    args = [*BIG[:2], "2d", "--eps=-2:4:1000", *BIG[4:]]
    proc = start(args, tmp_path / "a.nc", preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    wait_for_temp(proc, tmp_path, "a.nc")
    proc.send_signal(signal.SIGHUP)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err
    assert listing(tmp_path) == ["a.nc"]


def test_sigkill_leftover_removed_by_the_next_sweep(tmp_path):
    proc = start(BIG, tmp_path / "big.nc")
    left = wait_for_temp(proc, tmp_path, "big.nc")
    proc.kill()
    proc.wait()
    assert temps(tmp_path, "big.nc") == [left]  # SIGKILL cannot be cleaned up after...
    done = subprocess.run([*CLI, *SMALL, "-o", str(tmp_path / "big.nc")], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert listing(tmp_path) == ["big.nc"]  # ...but the next run to the target removes it


def test_concurrent_sweeps_to_one_new_file_exactly_one_wins(tmp_path):
    tries = 5
    for n in range(tries):
        out = tmp_path / f"race{n}.nc"
        procs = [start(SMALL, out) for _ in range(2)]
        results = [(p.wait(timeout=120), *p.communicate()) for p in procs]
        codes = sorted(r[0] for r in results)
        assert codes == [0, 2], results
        loser = next(r for r in results if r[0] == 2)
        lines = loser[2].splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: output: "), loser
        winner = next(r for r in results if r[0] == 0)
        assert winner[1].startswith(f"wrote {out}")
        assert listing(tmp_path) == sorted(f"race{i}.nc" for i in range(n + 1))


# ------------------------------------------------------ issue 25, items 12 and 13
def _armed(proc: subprocess.Popen, timeout: float = 60) -> None:
    """Wait until the entry point catches SIGTERM (sprag_atlas.launch has started; before
    it, only the interpreter's own start-up runs, which no program can guard)."""
    deadline = time.monotonic() + timeout
    status = Path(f"/proc/{proc.pid}/status")
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            caught = next(line for line in status.read_text().splitlines() if line.startswith("SigCgt:"))
        except (OSError, StopIteration):
            caught = "SigCgt: 0"
        if int(caught.split()[1], 16) >> (signal.SIGTERM - 1) & 1:
            return
        time.sleep(0.002)
    pytest.fail("the entry point did not start")


@pytest.mark.skipif(not _SCRIPT.exists() or not Path("/proc/self/status").exists(),
                    reason="needs the installed entry point and /proc")
@pytest.mark.parametrize("delay", [0.0, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0])
def test_ctrl_c_in_the_first_second_is_one_line(tmp_path, delay):
    # was: a 25-34-line KeyboardInterrupt while the libraries were imported (once
    # "ImportError: initialization failed")
    proc = start(SMALL, tmp_path / "a.nc", preexec_fn=_default_signals)
    _armed(proc)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    if proc.returncode == 0:  # it finished first: the file is whole
        assert listing(tmp_path) == ["a.nc"]
        return
    assert proc.returncode == 130, err
    assert err.splitlines() == ["error: interrupted"], err
    assert listing(tmp_path) == []


def test_a_signal_after_publication_reports_success(tmp_path, monkeypatch):
    """Once the target is replaced a late SIGTERM must not make the status a failure (it
    was 143, 5 of 5 tries): the status says the file changed."""
    import os

    from typer.testing import CliRunner

    from sprag_atlas import outputs
    from sprag_atlas.cli import app

    fsync = outputs._fsync_dir

    def late(directory):  # the target is in place: the signal arrives now
        fsync(directory)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.1)

    monkeypatch.setattr(outputs, "_fsync_dir", late)
    target = tmp_path / "a.nc"
    r = CliRunner().invoke(app, [*SMALL, "-o", str(target)])
    assert r.exit_code == 0, r.stderr
    assert "published" in r.stderr and r.stderr.count("\n") == 1
    assert listing(tmp_path) == ["a.nc"]


def test_a_signal_before_publication_changes_nothing(tmp_path, monkeypatch):
    import os

    from typer.testing import CliRunner

    from sprag_atlas import outputs
    from sprag_atlas.cli import app

    check = outputs.check_target

    def early(path, *args, **kwargs):  # publish() checks the target again, just before moving it in
        if kwargs.get("inputs") is None and args == (True,):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.1)
        return check(path, *args, **kwargs)

    monkeypatch.setattr(outputs, "check_target", early)
    r = CliRunner().invoke(app, [*SMALL, "-o", str(tmp_path / "a.nc")])
    assert r.exit_code == 128 + signal.SIGTERM, r.stderr
    assert r.stderr.splitlines() == ["error: terminated (SIGTERM)"]
    assert listing(tmp_path) == []


# ------------------------------------------------ a signal while numba compiles
#: a nonlinear sweep (the batched 1-DOF integrator, Eq. 53) of 16 points in 8 blocks: from
#: an empty kernel cache its first block compiles for 40-100 s in a worker thread, which
#: the main thread, once the signal has stopped it, awaited (the old code ended 90-110 s
#: after a SIGTERM, measured on the shared 2-core VM)
COLD_NONLINEAR = ["sweep", "--eps=-1:1.5:4", "--beta=-2:1:4", "--mu0", "0.7", "--sigma", "0.3",
                  "--vars", "response", "--no-progress"]
#: well above the watchdog's 1 s grace and the forced end's few milliseconds, well below
#: the old code's 40-110 s
BOUND = 5.0


def cold_env(tmp_path: Path) -> dict:
    """A run's environment with an empty kernel cache and its own temporary folder."""
    import os

    (tmp_path / "cache").mkdir()
    (tmp_path / "tmp").mkdir()
    return {**os.environ, "SPRAG_ATLAS_CACHE_DIR": str(tmp_path / "cache"), "TMPDIR": str(tmp_path / "tmp")}


def ended_within(proc: subprocess.Popen, sig: int, bound: float = BOUND) -> tuple[float, str]:
    """Send ``sig``; the seconds until the process ended, and its stderr (fails at 4 x bound)."""
    sent = time.monotonic()
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=4 * bound)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f"still running {4 * bound:g} s after {signal.Signals(sig).name}")
    return time.monotonic() - sent, err


def cache_faults(cache: Path) -> list[str]:
    """numba's temporary files left in the cache, and index entries naming a missing data file."""
    import pickle

    faults = [f"partial {p.name}" for p in cache.rglob("*.tmp.*")]
    for index in cache.rglob("*.nbi"):
        with open(index, "rb") as f:
            pickle.load(f)  # numba's version
            _, overloads = pickle.loads(f.read())
        faults += [f"{index.name} names missing {n}" for n in overloads.values() if not (index.parent / n).exists()]
    return faults


@pytest.mark.parametrize("sig,line", [(signal.SIGTERM, "error: terminated (SIGTERM)"),
                                      (signal.SIGINT, "error: interrupted")])
def test_a_signal_while_numba_compiles_ends_the_run_within_seconds(tmp_path, sig, line):
    env = cold_env(tmp_path)
    (tmp_path / "out").mkdir()
    proc = start(COLD_NONLINEAR, tmp_path / "out" / "r.nc", env=env, preexec_fn=_default_signals)
    wait_for_temp(proc, tmp_path / "out", "r.nc")  # the store is open: the blocks compile
    took, err = ended_within(proc, sig)
    assert took < BOUND, took
    assert proc.returncode == 128 + sig, (proc.returncode, err)
    assert err.splitlines() == [line], err
    assert listing(tmp_path / "out") == []  # no temporary file, no target
    assert listing(tmp_path / "tmp") == []
    assert cache_faults(tmp_path / "cache") == []


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc")
def test_a_signal_while_the_atlas_compiles_kills_its_helper_and_leaves_nothing(tmp_path):
    # fig19 first (a nonlinear map: the old code awaited its compiling block, 40-110 s),
    # fig04 second: the helper process compiles fig04's kernels meanwhile
    env = cold_env(tmp_path)
    out = tmp_path / "atlas"
    proc = subprocess.Popen([*CLI, "atlas", "-o", str(out), "--only", "fig19", "--only", "fig04"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    helper = _wait_for_helper(proc)
    time.sleep(0.5)
    took, err = ended_within(proc, signal.SIGTERM)
    assert took < BOUND, took
    assert proc.returncode == 128 + signal.SIGTERM, (proc.returncode, err)
    assert err.splitlines() == ["error: terminated (SIGTERM)"], err
    assert not out.exists()  # the folder the run created, with no figure done, is removed
    assert listing(tmp_path / "tmp") == []  # the helper's folder too
    state = Path(f"/proc/{helper}/stat")
    assert not state.exists() or state.read_text().rpartition(")")[2].split()[0] == "Z"  # killed


def _wait_for_helper(proc: subprocess.Popen, timeout: float = 120) -> int:
    """The PID of the atlas's compile-ahead helper, once it runs."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        for entry in Path("/proc").iterdir():
            try:
                argv = (entry / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if b"sprag_atlas.plot.ahead_helper" in argv and str(proc.pid).encode() in argv:
                return int(entry.name)
        time.sleep(0.05)
    proc.kill()
    pytest.fail(f"no helper process: {proc.communicate()}")
