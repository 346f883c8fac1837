"""Claim: quartic_roots_array is >= 20x faster per polynomial than np.linalg.eigvals.

Both solve n = 10^6 random monic real quartics: ``quartic_roots_array`` on the
(n, 4) coefficient array, ``np.linalg.eigvals`` on the stacked (n, 4, 4)
companion matrices (built outside the timed region).  Single thread each
(numpy's batched eigvals loops LAPACK dgeev matrix by matrix).  Prints the
median wall time per polynomial over a few repeats and the ratio.

Run:  python benchmarks/bench_quartic.py [n] [repeats]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from sprag_atlas.models.roots import quartic_roots_array


def random_coefficients(n, rng):
    """Coefficients of quartics with roots of mixed type and moduli 1e-3..1e3."""
    coeffs = rng.normal(size=(n, 4)) * 10.0 ** rng.uniform(-3, 3, size=(n, 4))
    return coeffs


def companion_matrices(coeffs):
    """Stacked Frobenius companion matrices, first row ``-(a3, a2, a1, a0)``."""
    n = coeffs.shape[0]
    mats = np.zeros((n, 4, 4))
    mats[:, 0, :] = -coeffs
    mats[:, 1, 0] = 1.0
    mats[:, 2, 1] = 1.0
    mats[:, 3, 2] = 1.0
    return mats


def median_time(func, arg, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func(arg)
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main(n=10**6, repeats=5):
    rng = np.random.default_rng(0)
    coeffs = random_coefficients(n, rng)
    mats = companion_matrices(coeffs)
    quartic_roots_array(coeffs[:10])  # compile (or load the cache) outside the timing
    t_kernel = median_time(quartic_roots_array, coeffs, repeats)
    t_eig = median_time(np.linalg.eigvals, mats, max(1, repeats // 2))
    print(f"n = {n}")
    print(f"quartic_roots_array : {1e9 * t_kernel / n:8.1f} ns per polynomial")
    print(f"np.linalg.eigvals   : {1e9 * t_eig / n:8.1f} ns per polynomial")
    print(f"speed-up            : {t_eig / t_kernel:8.1f} x")


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:]]
    main(*args)
