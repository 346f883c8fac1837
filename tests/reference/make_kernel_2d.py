"""Generate the 2-DOF kernel's bit-for-bit reference, tests/reference/kernel_2d.npz.

    python tests/reference/make_kernel_2d.py      # writes tests/reference/kernel_2d.npz

Every output of the 2-DOF model (labels, roots, growth rate, frequency, damping ratio,
N/L, stability, ill_conditioned) as the kernels computed them once the roots came from
the modal form's Newton started directly (``two_dof.modal_factors``, issue 30): on a coarse copy of the benchmarks' grid
(benchmarks/bench_kernels.py, bench_end_to_end.py: eps -3..2, sigma 0.01..10 log,
beta -2..2, mu0 0.7, gamma 1) and at random points of both geometry kinds over the
supported ranges (fixed seed; beta of both signs and 0), and at a quarter of the
extreme points of tests/reference/extremes_2d.npz.  These are not accuracy
references (tests/test_extremes.py has those): they pin the bits, so that a speed-up
that changes any of them fails tests/test_kernel_2d_bits.py.

tests/reference/kernel_2d_8570ea1.npz holds the same cases as main 8570ea1 computed
them, before the kernel was made faster (the refinement on the quartic's coefficients
first, then the modal polish): the test checks that a change of method that does
change bits keeps every label and flag and moves no value beyond rounding.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent.parent))

from sprag_atlas.models import evaluate_grid, evaluate_points  # noqa: E402

OUTPUTS = ("regime", "stability", "growth_rate", "frequency", "damping_ratio", "eigenvalues",
           "normal_force_ratio")
N_RANDOM = 1000


def grid_axes():
    """A 24 x 24 x 10 copy of the benchmarks' eps x sigma x beta grid."""
    return [("eps", np.linspace(-3.0, 2.0, 24)), ("sigma", np.geomspace(0.01, 10.0, 24)),
            ("beta", np.linspace(-2.0, 2.0, 10))], {"mu0": 0.7, "gamma": 1.0}


def _loguniform(rng, lo, hi, n):
    return np.exp(rng.uniform(np.log(lo), np.log(hi), n))


def random_points(kind: str, seed: int) -> dict[str, np.ndarray]:
    """Points over the supported ranges (log-uniform; a tenth at beta = 0)."""
    rng = np.random.default_rng(seed)
    n = N_RANDOM
    p = {"mu0": _loguniform(rng, 1e-4, 1e4, n), "sigma": _loguniform(rng, 1e-12, 1e12, n),
         "gamma": _loguniform(rng, 1e-12, 1e12, n),
         "beta": rng.choice([-1.0, 1.0], n) * _loguniform(rng, 1e-20, 1e12, n)}
    usual = rng.random(n) < 0.5  # half of them in the atlas's usual box
    p["mu0"][usual] = _loguniform(rng, 0.05, 3.0, usual.sum())
    p["sigma"][usual] = _loguniform(rng, 1e-3, 1e3, usual.sum())
    p["gamma"][usual] = _loguniform(rng, 1e-3, 1e3, usual.sum())
    p["beta"][usual] = rng.uniform(-3.0, 3.0, usual.sum())
    p["beta"][rng.random(n) < 0.1] = 0.0
    if kind == "eps":
        g = rng.uniform(-4.0, 3.0, n)
        wide = rng.random(n) < 0.2
        g[wide] = rng.choice([-1.0, 1.0], wide.sum()) * _loguniform(rng, 1e-16, 1e16, wide.sum())
    else:
        g = np.clip(rng.uniform(0.0, 180.0, n), 1e-12, 180.0 - 1e-12)
    p[kind] = g
    return p


def extreme_points(kind: int) -> dict[str, np.ndarray]:
    """Every 4th point (from the second) of tests/reference/extremes_2d.npz of one geometry kind (near-merging
    mode pairs among them: the points flagged ill_conditioned)."""
    with np.load(HERE / "extremes_2d.npz") as d:
        p = d["params"][d["kind"] == kind][1::4]
    return {("eps", "theta")[kind]: p[:, 0], "mu0": p[:, 1], "sigma": p[:, 2], "beta": p[:, 3],
            "gamma": p[:, 4]}


def cases():
    """(name, outputs) of every case the reference holds."""
    axes, fixed = grid_axes()
    yield "grid", evaluate_grid("2d", axes, fixed, OUTPUTS)
    for kind, seed in (("eps", 1), ("theta", 2)):
        yield kind, evaluate_points("2d", OUTPUTS, **random_points(kind, seed))
    for kind in (0, 1):
        yield f"extremes_{kind}", evaluate_points("2d", OUTPUTS, **extreme_points(kind))


if __name__ == "__main__":
    out = {f"{case}/{name}": v for case, res in cases() for name, v in res.items()}
    np.savez_compressed(HERE / "kernel_2d.npz", **out)
    print(f"wrote {HERE / 'kernel_2d.npz'}: {len(out)} arrays")
