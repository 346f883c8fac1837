"""Claim: quartic_roots_array is >= 20x faster per polynomial than np.linalg.eigvals.

Both solve the same n = 10^6 monic real quartics: ``quartic_roots_array`` on
the (n, 4) coefficient array, ``np.linalg.eigvals`` on the stacked (n, 4, 4)
companion matrices (built outside the timed region).  Both run on one thread
(numpy's batched eigvals loops LAPACK dgeev matrix by matrix).

Two data sets:

* ``random``: coefficients ``N(0, 1) * 10^U(-3, 3)``, independent per
  polynomial.  Every polynomial differs in kind (real / complex roots, which
  branch of the resolvent), so branch prediction fails often: a worst case.
* ``sweep``: a smooth 1000 x 1000 grid family
  ``a3 = 2 s, a2 = 1 + g + s^2, a1 = 2 s g - 0.3, a0 = g`` with s, g
  log-spaced in [1e-3, 1e3]; neighbouring points are alike, as in an atlas
  sweep, and the family crosses real and complex root regimes.

Timings are interleaved (kernel, eigvals, kernel, ...) so that both see the
same machine load, and reported as medians of wall time and of process CPU
time per polynomial; on a shared machine the CPU-time ratio is the steadier
figure.

Run:  python benchmarks/bench_quartic.py [n] [repeats]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from sprag_atlas.models.roots import quartic_roots_array


def random_coefficients(n, rng):
    """Independent coefficients ``N(0, 1) * 10^U(-3, 3)``."""
    return rng.normal(size=(n, 4)) * 10.0 ** rng.uniform(-3, 3, size=(n, 4))


def sweep_coefficients(n):
    """A smooth two-parameter family on a sqrt(n) x sqrt(n) log grid."""
    side = int(round(np.sqrt(n)))
    s, g = np.meshgrid(np.logspace(-3, 3, side), np.logspace(-3, 3, side), indexing="ij")
    s = s.ravel()
    g = g.ravel()
    return np.stack([2 * s, 1 + g + s * s, 2 * s * g - 0.3, g], axis=1)


def companion_matrices(coeffs):
    """Stacked Frobenius companion matrices, first row ``-(a3, a2, a1, a0)``."""
    n = coeffs.shape[0]
    mats = np.zeros((n, 4, 4))
    mats[:, 0, :] = -coeffs
    mats[:, 1, 0] = 1.0
    mats[:, 2, 1] = 1.0
    mats[:, 3, 2] = 1.0
    return mats


def timed(func, arg):
    """(wall, cpu) seconds of one call."""
    wall, cpu = time.perf_counter(), time.process_time()
    func(arg)
    return time.perf_counter() - wall, time.process_time() - cpu


def compare(name, coeffs, repeats):
    n = coeffs.shape[0]
    mats = companion_matrices(coeffs)
    kernel, eig = [], []
    for _ in range(repeats):
        kernel.append(timed(quartic_roots_array, coeffs))
        eig.append(timed(np.linalg.eigvals, mats))
    k_wall, k_cpu = np.median(kernel, axis=0) * 1e9 / n
    e_wall, e_cpu = np.median(eig, axis=0) * 1e9 / n
    print(f"{name} (n = {n}, median of {repeats})")
    print(f"  quartic_roots_array : {k_wall:8.1f} ns wall {k_cpu:8.1f} ns cpu per polynomial")
    print(f"  np.linalg.eigvals   : {e_wall:8.1f} ns wall {e_cpu:8.1f} ns cpu per polynomial")
    print(f"  speed-up            : {e_wall / k_wall:8.1f} x wall {e_cpu / k_cpu:8.1f} x cpu")


def main(n=10**6, repeats=3):
    quartic_roots_array(np.ones((2, 4)))  # compile (or load the cache) outside the timing
    compare("random", random_coefficients(n, np.random.default_rng(0)), repeats)
    compare("sweep", sweep_coefficients(n), repeats)


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:]))
