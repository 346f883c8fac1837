"""How long a terminating signal takes to end a run that numba is compiling, and what it leaves.

    python benchmarks/bench_signals.py [--cases point,sweep2d,sweep2d_blocks,nonlinear,atlas]
        [--signals TERM,INT] [--delays 1,2,4] [--reuse] [--source DIR] [--json OUT.json]

Each run is a user's run from an empty kernel cache (a fresh ``SPRAG_ATLAS_CACHE_DIR``), so
that its first seconds are numba compiling: ``point --model 1d``, a small 2-DOF ``sweep``
(one block: compiled in the main thread; and two blocks: in the worker threads, which
the main thread awaits once the signal has stopped it), a small nonlinear ``sweep`` (the
batched integrator, 8 blocks) and the ``atlas`` (with its compile-ahead helper
process).  Once the entry point has installed its handlers, the script waits DELAY
seconds, sends the signal and times the signal to the process's exit (wall time,
``time.monotonic``).  Then it lists what is left behind: the output folder's files
(a temporary file, a target), live helper processes of the run (``ahead_helper``),
the run's temporary folders in ``$TMPDIR`` (``sprag-atlas-ahead-*``,
``sprag-atlas-numba-*``), and the cache's consistency (numba's temporary ``*.tmp.*``
files; an index that names a missing data file).  With ``--reuse`` the same command
runs again on the cache the signal left, and must succeed.

``--source DIR`` runs another checkout's package (its ``sprag_atlas`` first on
``PYTHONPATH``), for the before/after table.  The load average is printed with each row:
the machine is shared, and a compilation on a loaded core takes longer.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCRIPT = Path(sys.executable).with_name("sprag-atlas")
POINT = ["point", "--model", "1d", "--eps", "0.5", "--sigma", "0.3", "--beta=-0.1"]
CASES = {
    "point": (POINT, None),
    "sweep2d": (["sweep", "--model", "2d", "--eps=-2:4:20", "--sigma", "0.05:1.5:10", "--gamma", "1",
                 "--beta=-0.5", "--no-progress", "-o"], "a.nc"),
    "sweep2d_blocks": (["sweep", "--model", "2d", "--eps=-2:4:20", "--sigma", "0.05:1.5:10", "--gamma", "1",
                        "--beta=-0.5", "--chunk-points", "100", "--no-progress", "-o"], "a.nc"),
    "nonlinear": (["sweep", "--eps=-1:1.5:4", "--beta=-2:1:4", "--mu0", "0.7", "--sigma", "0.3",
                   "--vars", "response", "--no-progress", "-o"], "r.nc"),
    "atlas": (["atlas", "-o"], "atlas"),
}


def armed(proc: subprocess.Popen, timeout: float = 60) -> None:
    """Wait until the process catches SIGTERM (the entry point has installed its handlers)."""
    status = Path(f"/proc/{proc.pid}/status")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            line = next(x for x in status.read_text().splitlines() if x.startswith("SigCgt:"))
            if int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1:
                return
        except (OSError, StopIteration):
            pass
        time.sleep(0.002)


def helpers_of(pid: int) -> list[int]:
    """Live ``ahead_helper`` processes started by ``pid``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            argv = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"sprag_atlas.plot.ahead_helper" in argv and str(pid).encode() in argv:
            state = (entry / "stat").read_text().split(")")[-1].split()[0]
            if state != "Z":
                found.append(int(entry.name))
    return found


def cache_faults(cache: Path) -> list[str]:
    """numba's leftover temporary files, and index entries naming a missing data file."""
    faults = [f"tmp {p.name}" for p in cache.rglob("*.tmp.*")]
    for index in cache.rglob("*.nbi"):
        try:
            with open(index, "rb") as f:
                pickle.load(f)
                _, overloads = pickle.loads(f.read())
        except Exception as exc:  # noqa: BLE001 -- reported, not raised
            faults.append(f"unreadable {index.name}: {exc!r}")
            continue
        faults += [f"missing {name} ({index.name})" for name in overloads.values() if not (index.parent / name).exists()]
    return faults


def run_once(case: str, sig: signal.Signals, delay: float, env: dict, reuse: bool) -> dict:
    args, target = CASES[case]
    work = Path(tempfile.mkdtemp(prefix="bench-signals-"))
    cache, out, tmp = work / "cache", work / "out", work / "tmp"
    for d in (cache, out, tmp):
        d.mkdir()
    argv = [str(SCRIPT), *args] + ([str(out / target)] if target else [])
    env = {**env, "SPRAG_ATLAS_CACHE_DIR": str(cache), "TMPDIR": str(tmp)}
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    armed(proc)
    ignored = int(next(x for x in Path(f"/proc/{proc.pid}/status").read_text().splitlines()
                       if x.startswith("SigIgn:")).split()[1], 16)
    time.sleep(delay)
    finished_first = proc.poll() is not None
    sent = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    took = time.monotonic() - sent
    row = {"case": case, "signal": sig.name, "delay": delay, "exit_s": round(took, 3), "rc": proc.returncode,
           "finished_first": finished_first,
           "ignored": bool(ignored >> (sig - 1) & 1), "stderr": err.strip().splitlines()[-3:],
           "helpers_at_exit": len(helpers_of(proc.pid)), "load": round(os.getloadavg()[0], 2)}
    time.sleep(1.0)
    row["helpers_1s_later"] = len(helpers_of(proc.pid))
    row["left_in_output"] = sorted(p.name for p in out.iterdir()) if target else []
    if target == "atlas" and (out / target).is_dir():
        row["left_in_output"] += sorted(f"atlas/{p.name}" for p in (out / target).iterdir())
    row["left_in_tmpdir"] = sorted(p.name for p in tmp.iterdir())
    row["cache_faults"] = cache_faults(cache)
    if reuse:
        shutil.rmtree(out)
        out.mkdir()
        again = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=900)
        row["reuse_rc"] = again.returncode
        row["reuse_cache_faults"] = cache_faults(cache)
    shutil.rmtree(work, ignore_errors=True)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", default="point,sweep2d,sweep2d_blocks,nonlinear,atlas")
    parser.add_argument("--signals", default="TERM,INT")
    parser.add_argument("--delays", default="1,2,4")
    parser.add_argument("--reuse", action="store_true")
    parser.add_argument("--source", type=Path)
    parser.add_argument("--json", type=Path)
    a = parser.parse_args()
    # a shell's background job starts with SIGINT ignored, and the runs would inherit
    # it (the entry point then keeps it ignored, as under nohup): a handler here is
    # reset to the default in the runs
    signal.signal(signal.SIGINT, signal.default_int_handler)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    if a.source is not None:  # (its scene files: this checkout's)
        env["PYTHONPATH"] = str(a.source.resolve())
        env.setdefault("SPRAG_ATLAS_SWEEPS", str(REPO / "sweeps"))
    rows = []
    for case in a.cases.split(","):
        for name in a.signals.split(","):
            for delay in (float(d) for d in a.delays.split(",")):
                row = run_once(case, signal.Signals[f"SIG{name}"], delay, env, a.reuse)
                rows.append(row)
                print(json.dumps(row), flush=True)
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
