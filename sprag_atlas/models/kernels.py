"""Compiled grid kernels: one block of an outer-product grid, point by point.

A block is the outer product of up to five 1-D axes.  Each parameter (geometry,
mu0, sigma, beta, gamma) is read from its own 1-D array at the index of the grid
dimension it varies along (``dims[p]``), or from index 0 of a length-1 array when
it is fixed (``dims[p] == FIXED``).  The kernels allocate nothing per point, hold no
Python objects and release the GIL, so a Dask thread pool runs them in parallel.
Every point is computed by the same scalar code path whatever the block's shape,
so a sub-block gives bit-identical values to the same slice of a larger block.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import regimes as R
from .one_dof import point_1d
from .static import point_static
from .two_dof import point_2d

NDIM = 5
FIXED = NDIM  # the index slot that stays 0


@njit(nogil=True, cache=True, inline="always")
def _advance(idx, shape):
    k = NDIM - 1
    while k >= 0:
        idx[k] += 1
        if idx[k] < shape[k]:
            return
        idx[k] = 0
        k -= 1


@njit(nogil=True, cache=True)
def grid_static(kind, gv, mv, dims, shape, regime, nl, want_nl):
    n = regime.shape[0]
    idx = np.zeros(NDIM + 1, np.int64)
    for i in range(n):
        code, ratio = point_static(kind, gv[idx[dims[0]]], mv[idx[dims[1]]])
        regime[i] = code
        if want_nl:
            nl[i] = ratio
        _advance(idx, shape)


@njit(nogil=True, cache=True)
def grid_1d(kind, gv, mv, sv, bv, dims, shape, regime, roots_re, roots_im, growth, freq,
            nl, ill, want_roots, want_nl):
    """Fill regime[n] (and roots[n,2], growth, frequency, ill[n], N/L[n] when asked)."""
    n = regime.shape[0]
    idx = np.zeros(NDIM + 1, np.int64)
    for i in range(n):
        code, r0, i0, r1, i1, ratio, bad = point_1d(
            kind, gv[idx[dims[0]]], mv[idx[dims[1]]], sv[idx[dims[2]]], bv[idx[dims[3]]],
            want_roots,
        )
        regime[i] = code
        if want_nl:
            nl[i] = ratio
        if want_roots:
            roots_re[i, 0] = r0
            roots_im[i, 0] = i0
            roots_re[i, 1] = r1
            roots_im[i, 1] = i1
            growth[i] = r0
            freq[i] = abs(i0)
            ill[i] = bad
        _advance(idx, shape)


@njit(nogil=True, cache=True)
def grid_2d(kind, gv, mv, sv, bv, cv, dims, shape, regime, roots_re, roots_im, growth, freq,
            nl, ill, want_roots, want_nl):
    """Fill regime[n] (and roots[n,4], growth, frequency, ill[n], N/L[n] when asked)."""
    n = regime.shape[0]
    idx = np.zeros(NDIM + 1, np.int64)
    rr = np.empty(4)
    ri = np.empty(4)
    work = np.empty(12)
    for i in range(n):
        code, ratio, bad = point_2d(
            kind, gv[idx[dims[0]]], mv[idx[dims[1]]], sv[idx[dims[2]]], bv[idx[dims[3]]],
            cv[idx[dims[4]]], want_roots, rr, ri, work,
        )
        regime[i] = code
        if want_nl:
            nl[i] = ratio
        if want_roots:
            for k in range(4):
                roots_re[i, k] = rr[k]
                roots_im[i, k] = ri[k]
            growth[i] = rr[0]
            freq[i] = abs(ri[0])
            ill[i] = bad
        _advance(idx, shape)


def undecided_indices(regime: np.ndarray) -> np.ndarray:
    """Flat indices the filter left for exact arbitration."""
    return np.flatnonzero(regime == R.UNDECIDED)
