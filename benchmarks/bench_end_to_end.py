"""The 2-DOF growth-rate sweep end to end, start-up included, against ``np.linalg.eigvals``.

    python benchmarks/bench_end_to_end.py [--points 8e6] [--repeat 3] [--json OUT.json]

The case of issue 30: a 2-DOF grid with beta != 0 (eps x sigma x beta, 50 values of beta in
[-2, 2], none 0; mu0 = 0.7, gamma = 1) of about ``--points`` points, swept by the command a
user runs, ``sprag-atlas sweep ... --vars growth_rate --compression none -o FILE`` (a fresh
process, the kernels and the bytecode cached, as after an install: its wall time includes the
start-up, the compute and the write), against ``np.linalg.eigvals`` on the stacked 4x4 state
matrices of the same grid (timed on every k-th point, k chosen so that it takes a few seconds,
and quoted for the whole grid: on all 8e6 matrices, in calls of 2e5 or 1e6, eigvals took
23.8-24.4 s where the sample gave 23.4-24.1 s, measured side by side). Target: the command
>= 20x eigvals.

In the same rounds, in this process: the sweep into a store that keeps nothing (the
compute alone) and ``sprag_atlas.api.sweep_to_file`` (compute and write): the file's
share, (to file - compute) / compute, target <= 10 %.  Medians over ``--repeat``
interleaved rounds, with ranges: the machine is shared.  eigvals is timed in every
round too (its sample once), and each ratio is also quoted as the median of the
rounds' own ratios (a slow spell of a shared machine then hits both sides of a ratio),
with the load average (1 min) at the start and the end.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench_kernels import NullStore, state_matrices

from sprag_atlas.api import sweep_to_file
from sprag_atlas.engine import blocks_for, run
from sprag_atlas.scenes import build_scene

BETAS = 50


def flags(points: float) -> list[str]:
    side = round(math.sqrt(points / BETAS))
    return ["--model", "2d", f"--eps=-3:2:{side}", f"--sigma=log:0.01:10:{side}", f"--beta=-2:2:{BETAS}",
            "--mu0", "0.7", "--gamma", "1", "--vars", "growth_rate"]


def scene_of(points: float):
    side = round(math.sqrt(points / BETAS))
    return build_scene(model="2d", eps=f"-3:2:{side}", sigma=f"log:0.01:10:{side}", beta=f"-2:2:{BETAS}",
                       mu0=0.7, gamma=1.0, outputs="growth_rate")


def cli_sweep(args: list[str], out: Path) -> float:
    script = Path(sys.executable).with_name("sprag-atlas")
    argv = [str(script)] if script.exists() else [sys.executable, "-m", "sprag_atlas.cli"]
    # bytecode is written and read, as in any install (PYTHONDONTWRITEBYTECODE, set on
    # these machines, would time the compilation of every source file the command
    # imports to bytecode, run after run: 0.1-0.3 s, which no installed package pays)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    t0 = time.perf_counter()
    proc = subprocess.run(argv + ["sweep", *args, "--compression", "none", "--no-progress", "--overwrite",
                                  "-o", str(out)], capture_output=True, text=True, timeout=3600, env=env)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(proc.stderr)
    return elapsed


def eigvals_sample(scene, target_points: int = 200_000) -> np.ndarray:
    """The state matrices of every k-th point of the grid (about ``target_points``)."""
    axes = list(scene.axes.items())
    stride = max(1, scene.n_points // target_points)
    return state_matrices("2d", axes, dict(scene.fixed), stride)


def eigvals_seconds(mats: np.ndarray, n_points: int) -> float:
    """np.linalg.eigvals on the sample ``mats``, timed once and scaled to ``n_points``."""
    t0 = time.perf_counter()
    np.linalg.eigvals(mats)
    return (time.perf_counter() - t0) / mats.shape[0] * n_points


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=float, default=8e6)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    scene = scene_of(args.points)
    block = blocks_for(scene, None, 2)
    mats = eigvals_sample(scene)
    load = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "sweep.nc"
        cli_sweep(flags(1e4), out)  # the kernels compiled and cached, untimed
        cli_sweep(flags(args.points), out)  # and one full run, untimed (pages, files)
        rounds = {"cli": [], "compute": [], "file": [], "eigvals": []}
        for _ in range(args.repeat):
            rounds["cli"].append(cli_sweep(flags(args.points), out))
            t0 = time.perf_counter()
            run(scene, NullStore(), block=block, progress=False)
            rounds["compute"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            sweep_to_file(scene, Path(tmp) / "api.nc", overwrite=True, compression="none", progress=False)
            rounds["file"].append(time.perf_counter() - t0)
            rounds["eigvals"].append(eigvals_seconds(mats, scene.n_points))
    load.append(os.getloadavg()[0])
    med = {k: statistics.median(v) for k, v in rounds.items()}
    eig = med["eigvals"]

    def paired(k):  # the median of the rounds' own ratios
        return statistics.median(e / t for e, t in zip(rounds["eigvals"], rounds[k]))

    result = {
        "points": scene.n_points, "eigvals_s": eig, "load": load, "cores": os.cpu_count(),
        **{f"{k}_s": m for k, m in med.items()}, **{f"{k}_range_s": [min(v), max(v)] for k, v in rounds.items()},
        "ratio_cli_vs_eigvals": eig / med["cli"], "ratio_compute_vs_eigvals": eig / med["compute"],
        "paired_ratio_cli": paired("cli"), "paired_ratio_compute": paired("compute"),
        "write_overhead": med["file"] / med["compute"] - 1.0,
        "paired_write_overhead": statistics.median(f / c - 1.0 for f, c in zip(rounds["file"], rounds["compute"])),
    }
    print(f"2-DOF beta != 0 growth_rate sweep, {scene.n_points:.3g} points, 2 workers")
    lo, hi = result["eigvals_range_s"]
    print(f"  np.linalg.eigvals on the same state matrices: {eig:.2f} s  ({lo:.2f}-{hi:.2f})")
    for k, label in (("cli", "sprag-atlas sweep (fresh process, to file)"),
                     ("compute", "in process, compute only"), ("file", "in process, to file")):
        lo, hi = result[f"{k}_range_s"]
        print(f"  {label:<44}{med[k]:7.2f} s  ({lo:.2f}-{hi:.2f})  {eig / med[k]:5.1f}x eigvals")
    print(f"  the file adds {100 * result['write_overhead']:.1f} % to the in-process time (median of the rounds' own: "
          f"{100 * result['paired_write_overhead']:.1f} %; target <= 10 %); end to end "
          f"{result['ratio_cli_vs_eigvals']:.1f}x eigvals (the rounds' own: {result['paired_ratio_cli']:.1f}x; "
          f"target >= 20x)")
    print(f"  load average (1 min) {load[0]:.1f} at the start, {load[1]:.1f} at the end, on {os.cpu_count()} cores")
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
