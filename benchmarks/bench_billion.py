"""A 10^9-point 1-DOF regime-only sweep to NetCDF: wall time and peak memory.

    python benchmarks/bench_billion.py [--points 1e9] [--out DIR] [--compression zlib]

Runs ``sprag-atlas sweep`` in a child process on an eps x sigma x beta grid of about
``--points`` points (mu0 = 0.7), writing the regime cube with the default chunking,
and reports the wall time and the child's peak resident memory (ru_maxrss), beside
the targets of the "fast and exact" issue: under 60 s and under 2 GB.  The output
file is deleted afterwards.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=float, default=1e9)
    ap.add_argument("--out", default=None, help="directory for the file (default: a temp dir)")
    ap.add_argument("--compression", default="zlib")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    n = int(args.points)
    n_beta = 100
    side = int(round((n / n_beta) ** 0.5))
    d = args.out or tempfile.mkdtemp(prefix="sprag-billion-")
    out = os.path.join(d, "billion.nc")
    exe = shutil.which("sprag-atlas") or ""
    base = [exe] if exe else [sys.executable, "-m", "sprag_atlas.cli"]
    cmd = base + [
        "sweep", "--model", "1d", "--eps", f"-3:2:{side}", "--sigma", f"log:0.001:10:{side}",
        "--beta", f"-2:2:{n_beta}", "--mu0", "0.7", "--vars", "regime", "-o", out,
        "--overwrite", "--no-progress", "--compression", args.compression,
        "--workers", str(args.workers),
    ]
    # warm the compiled-kernel cache so the timing is of the sweep, not of compilation
    warm = base + ["sweep", "--model", "1d", "--eps", "0,1", "--sigma", "1", "--beta", "0",
                   "--mu0", "0.7", "--vars", "regime", "-o", out, "--overwrite", "--no-progress"]
    subprocess.run(warm, check=True, capture_output=True)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    wall = time.perf_counter() - t0
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    size = os.path.getsize(out)
    points = side * side * n_beta
    print(f"points {points:.3e}  wall {wall:.1f} s (target < 60)  "
          f"peak RSS {peak_kb / 1024**2:.2f} GB (target < 2)  file {size / 1e6:.0f} MB  "
          f"{points / wall / 1e6:.0f} Mpts/s")
    os.remove(out)
    if not args.out:
        shutil.rmtree(d, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
