"""Compiled grid kernels: one block of an outer-product grid.

A block is the outer product of up to five 1-D axes.  Each parameter (geometry,
mu0, sigma, beta, gamma) is read from its own 1-D array at the index of the grid
dimension it varies along (``dims[p]``), or from index 0 of a length-1 array when
it is fixed (``dims[p] == FIXED``).

The geometry (cos^2, sin cos, ... of :mod:`.geometry`) depends only on the
geometry value and mu0, so it is tabulated once per block over those two axes:
no trigonometry or hypot in the per-point loop.  The block is then walked in C
order, in tiles of TILE consecutive points (one or more rows of its last varying
dimension, or parts of one): each tile's parameters are laid out in a small
(10, TILE) array that stays in the L1 or L2 cache, and the model's row function
runs over it -- for the 1-DOF model a branch-free loop that LLVM vectorises, which
stores each output straight into its array (or, where only beta or only sigma
varies along the rows, over a whole row with the row's other inputs as numbers:
:func:`grid_1d`).  Every point goes through the same arithmetic whatever the block's
shape, so a sub-block gives bit-identical values to the same slice of a larger
block.  Nothing is allocated per point, no Python object is touched, and the GIL is
released: the pool of Dask's threaded scheduler runs blocks in parallel.
"""

from __future__ import annotations

import functools

import numpy as np

from . import regimes as R
from ._cache import njit
from .geometry_kernels import geometry
from .one_dof import (ROW_BETA, ROW_C2, ROW_EPSC2, ROW_ERR, ROW_MU0, ROW_SCALE, ROWS_1D,
                      ROWS_1D_DAMPED, roots_1d, roots_1d_centre, row_1d_damped, row_1d_full,
                      row_1d_regime, row_1d_roots)
from .static import point_static
from .two_dof import point_2d_geometry
from .two_dof_damped import point_2d_damped

NDIM = 5
FIXED = NDIM  # the index slot that stays 0
#: points per tile (consecutive in C order, across rows): the tile's input rows,
#: 40 KiB, stay in the L2 cache (measured: 128, 256 and 512 run alike)
TILE = 512
ROWS_ALL = tuple(range(10))
#: ... and with the dampers (the damped kernels' tiles)
ROWS_DAMPED = tuple(range(12))
#: rows of beta, or of sigma, of ROW_MIN ... ROW_MAX points are walked row by row (see
#: grid_1d; a row's N/L goes to a scratch row of its length: at most 512 KiB)
ROW_MIN = 8
ROW_MAX = 2**16
# The tile's input rows (names in :mod:`.one_dof`): rows 0 .. GEOMETRY_ROWS - 1 are
# the geometry table's entries (c2, sc, s2, epsc2, epsc2_err, scale), the rows from
# ROW_MU0 on the parameters mu0, sigma, beta, gamma, i.e. parameter p = q - ROW_PARAM
# of ``vals``/``dims`` (p = 0 is the geometry value, which no row holds).
GEOMETRY_ROWS = ROW_MU0
ROW_PARAM = ROW_MU0 - 1
_OPTS = dict(nogil=True, cache=True, error_model="numpy")


@njit(**_OPTS)
def geometry_table(kind, gv, mv, paired):
    """(6, len(gv), len(mv)): c2, sc, s2, epsc2, epsc2_err, scale over the two axes.

    ``paired``: geometry and mu0 vary together along one dimension (a list of
    points); the table is then (6, n, 1), entry i from (gv[i], mv[i]).
    """
    if paired:
        t = np.empty((6, gv.shape[0], 1))
        for i in range(gv.shape[0]):
            c2, sc, s2, epsc2, err, scale = geometry(kind, gv[i], mv[i])
            t[0, i, 0] = c2
            t[1, i, 0] = sc
            t[2, i, 0] = s2
            t[3, i, 0] = epsc2
            t[4, i, 0] = err
            t[5, i, 0] = scale
        return t
    t = np.empty((6, gv.shape[0], mv.shape[0]))
    for i in range(gv.shape[0]):
        for k in range(mv.shape[0]):
            c2, sc, s2, epsc2, err, scale = geometry(kind, gv[i], mv[k])
            t[0, i, k] = c2
            t[1, i, k] = sc
            t[2, i, k] = s2
            t[3, i, k] = epsc2
            t[4, i, k] = err
            t[5, i, k] = scale
    return t


@njit(**_OPTS)
def _fill_rows(table, vals, dims, idx, inner, start, count, rows, at, wanted):
    """Lay out the inputs of points start..start+count of the row at ``idx`` as
    rows[q, at:at+count] (the layout above: the geometry table's rows, then mu0, sigma,
    beta, gamma); only the rows in ``wanted``."""
    dg = dims[0]
    dm = dims[1]
    paired = table.shape[2] == 1 and dg == dm and dg != FIXED
    # unsigned indices: numba adds no negative-index wraparound to them, which keeps
    # these short copy loops cheap and vectorised (rows can be only a few points long)
    u0 = np.uint64(at)
    s0 = np.uint64(start)
    for q in wanted:
        if q < GEOMETRY_ROWS:
            ig = idx[dg]
            im = 0 if paired else idx[dm]
            if dg == inner:
                for j in range(np.uint64(count)):
                    rows[q, u0 + j] = table[q, s0 + j, im]
            elif dm == inner:
                for j in range(np.uint64(count)):
                    rows[q, u0 + j] = table[q, ig, s0 + j]
            else:
                c = table[q, ig, im]
                for j in range(np.uint64(count)):
                    rows[q, u0 + j] = c
        else:
            v = vals[q - ROW_PARAM]
            if dims[q - ROW_PARAM] == inner:
                for j in range(np.uint64(count)):
                    rows[q, u0 + j] = v[s0 + j]
            else:
                c = v[idx[dims[q - ROW_PARAM]]]
                for j in range(np.uint64(count)):
                    rows[q, u0 + j] = c


@njit(**_OPTS)
def _next_row(idx, shape, inner):
    """Advance the odometer over the dimensions before ``inner``; False when done."""
    k = inner - 1
    while k >= 0:
        idx[k] += 1
        if idx[k] < shape[k]:
            return True
        idx[k] = 0
        k -= 1
    return False


@njit(**_OPTS)
def _fill_tile(table, vals, dims, idx, shape, inner, pos, rows, wanted):
    """Lay out the inputs of the next tile of up to TILE consecutive points (C order),
    the first at index ``pos[0]`` of the row at ``idx``; rows may be shorter than a
    tile, so a tile can span several.  Advances ``idx`` and ``pos``; returns the count."""
    length = shape[inner]
    t = 0
    while t < TILE and pos[1] == 0:
        seg = min(TILE - t, length - pos[0])
        _fill_rows(table, vals, dims, idx, inner, pos[0], seg, rows, t, wanted)
        t += seg
        pos[0] += seg
        if pos[0] == length:
            pos[0] = 0
            if not _next_row(idx, shape, inner):
                pos[1] = 1  # the block is done
    return t


@njit(**_OPTS)
def grid_static(kind, gv, mv, dims, shape, inner, regime, nl, want_nl):
    n = regime.shape[0]
    idx = np.zeros(NDIM + 1, np.int64)
    length = shape[inner]
    base = 0
    while base < n:
        ig = idx[dims[0]]
        im = idx[dims[1]]
        for j in range(length):
            if dims[0] == inner:
                ig = j
            if dims[1] == inner:
                im = j
            code, ratio = point_static(kind, gv[ig], mv[im])
            regime[base + j] = code
            if want_nl:
                nl[base + j] = ratio
        base += length
        if not _next_row(idx, shape, inner):
            break


#: What a 1-DOF block computes (the variant of :func:`grid_1d_kernel`): the labels
#: only; with growth rate, frequency and ill_conditioned; and with the roots too.
REGIME, FULL, ROOTS = 0, 1, 2
#: How a 1-DOF block is walked: in tiles, or row by row where only beta or only sigma
#: varies along the rows (the parameter's index in ``vals``).
TILES, ALONG_SIGMA, ALONG_BETA = 0, 2, 3
#: Where beta = 0, the centre's roots: at no point of the block, at every point, or
#: on the rows that have it (walked along sigma).
CENTRE_NEVER, CENTRE_ALWAYS, CENTRE_ROWS = 0, 1, 2


def grid_1d(kind, gv, mv, sv, bv, dims, shape, inner, regime, roots_re, roots_im, growth,
            freq, nl, ill, want_roots, want_nl):
    """Fill regime[n] (and the flattened roots[2 n], growth, frequency, ill[n], N/L[n]
    when asked); the roots arrays are empty when not asked for.

    Where only beta, or only sigma, varies along the rows (the last dimension) and
    they are ROW_MIN ... ROW_MAX points long, the block is walked row by row, and the
    row function takes the row's other inputs as numbers, not laid out point by
    point, and the whole row at once (inlined: with a call and a slice of the row's
    values a tile, rows of 50 points took 1.3x the time, measured).  Along beta, what
    does not depend on beta (the Case I test, S1^3 and its error bound, E, N/L, their
    reciprocals and square roots: four of the six divisions and square roots of a
    point) the compiler then computes once a row, not once a point.  Along sigma (an
    eps-sigma map at one beta) a point still needs all six, but its inputs are not
    copied into tiles: 0.6-0.9x the time of tiles (measured).  Elsewhere the block is
    walked in tiles of TILE points laid out as input rows.  The arithmetic of a point
    is the same either way, and so are the bits of every output.  Where beta = 0 all
    along a row or over the whole block (the eps-sigma maps at beta = 0), the roots
    are a centre and take three of the six (:func:`.one_dof.roots_1d_centre`, the same
    bits; full outputs in about a third of the time, measured).

    The block's variant (outputs, walk, centre) is chosen here and compiled on its
    first use (:func:`grid_1d_kernel`): one compiled loop holding every combination
    took 36 s to compile before a first point could be computed.
    """
    variant = REGIME if not want_roots else (ROOTS if roots_re.shape[0] > 0 else FULL)
    walk = TILES
    if ROW_MIN <= shape[inner] <= ROW_MAX and dims[0] != inner and dims[1] != inner:
        if dims[3] == inner and dims[2] != inner:
            walk = ALONG_BETA
        elif dims[2] == inner and dims[3] != inner:
            walk = ALONG_SIGMA
    centre = CENTRE_NEVER
    if variant != REGIME and walk != ALONG_BETA:
        zero = bv == 0.0
        centre = CENTRE_ALWAYS if zero.all() else (CENTRE_ROWS if walk == ALONG_SIGMA and zero.any() else
                                                   CENTRE_NEVER)
    grid_1d_kernel(variant, walk, centre)(kind, gv, mv, sv, bv, dims, shape, inner, regime, roots_re,
                                          roots_im, growth, freq, nl, ill, want_nl)


@functools.cache
def grid_1d_kernel(variant: int, walk: int, centre: int):
    """The compiled 1-DOF block loop of one variant (:func:`grid_1d`): ``variant``,
    ``walk`` and ``centre`` are constants of the compiled code, which then holds one
    row function (two where some rows are at beta = 0, ``CENTRE_ROWS``); each variant
    compiles on its first call and is cached apart.

    The row function is called by its name in a branch on those constants: numba drops
    the branches not taken before it inlines any function, but inlines every branch of
    an inlined function, taken or not (a dispatching function inlined took 13 s of a
    variant's compilation), and inlines no function held in a variable."""
    is_centre = centre == CENTRE_ALWAYS
    rows_centre = centre == CENTRE_ROWS

    @njit(**_OPTS)
    def grid_1d_variant(kind, gv, mv, sv, bv, dims, shape, inner, regime, roots_re, roots_im, growth,
                        freq, nl, ill, want_nl):
        out = (regime, roots_re, roots_im, growth, freq, nl, ill)
        n = regime.shape[0]
        paired = dims[0] == dims[1] and dims[0] != FIXED
        table = geometry_table(kind, gv, mv, paired)
        idx = np.zeros(NDIM + 1, np.int64)
        base = 0
        # N/L's scratch row: a tile, or a whole row
        nlt = np.empty(max(TILE, shape[inner]) if walk != TILES else TILE)
        if walk != TILES:
            length = shape[inner]
            while base < n:
                ig = idx[dims[0]]
                im = 0 if paired else idx[dims[1]]
                # the row's inputs as numbers at the input rows' positions (ROW_C2 ..
                # ROW_BETA; the 1-DOF model reads c2, epsc2, epsc2_err, scale, sigma, beta;
                # the one along the row is read from its array instead)
                src = (table[ROW_C2, ig, im], 0.0, 0.0, table[ROW_EPSC2, ig, im],
                       table[ROW_ERR, ig, im], table[ROW_SCALE, ig, im], 0.0, sv[idx[dims[2]]],
                       bv[idx[dims[3]]])
                if walk == ALONG_BETA:
                    sigma, beta = src, bv
                else:
                    sigma, beta = sv, src
                # the centre's roots: on every row, or on the rows at beta = 0
                if is_centre or (rows_centre and src[ROW_BETA] == 0.0):
                    if variant == ROOTS:
                        _row_roots(src, sigma, beta, nlt, length, base, out, want_nl, roots_1d_centre)
                    elif variant == FULL:
                        _row_full(src, sigma, beta, nlt, length, base, out, want_nl, roots_1d_centre)
                    else:
                        _row_regime(src, sigma, beta, nlt, length, base, out, want_nl)
                elif variant == ROOTS:
                    _row_roots(src, sigma, beta, nlt, length, base, out, want_nl, roots_1d)
                elif variant == FULL:
                    _row_full(src, sigma, beta, nlt, length, base, out, want_nl, roots_1d)
                else:
                    _row_regime(src, sigma, beta, nlt, length, base, out, want_nl)
                base += length
                _next_row(idx, shape, inner)
            return
        vals = (gv, mv, sv, bv)
        rows = np.empty((10, TILE))
        pos = np.zeros(2, np.int64)  # index within the row; 1 once the block is done
        while base < n:
            count = _fill_tile(table, vals, dims, idx, shape, inner, pos, rows, ROWS_1D)
            if variant == ROOTS:
                if is_centre:
                    _row_roots(rows, rows, rows, nlt, count, base, out, want_nl, roots_1d_centre)
                else:
                    _row_roots(rows, rows, rows, nlt, count, base, out, want_nl, roots_1d)
            elif variant == FULL:
                if is_centre:
                    _row_full(rows, rows, rows, nlt, count, base, out, want_nl, roots_1d_centre)
                else:
                    _row_full(rows, rows, rows, nlt, count, base, out, want_nl, roots_1d)
            else:
                _row_regime(rows, rows, rows, nlt, count, base, out, want_nl)
            base += count

    return grid_1d_variant


# The 1-DOF row function of each variant over ``count`` points from ``base`` (``src``:
# the tile's input rows, or a row's inputs as numbers; ``sigma``, ``beta``: the same,
# or the row's values of the one that varies along it, see :func:`.one_dof.at`), into
# ``out`` = (regime, roots_re, roots_im, growth, freq, nl, ill); ``roots``:
# :func:`.one_dof.roots_1d`, or :func:`.one_dof.roots_1d_centre` where beta = 0 at
# every point (half the divisions and square roots, the same bits).
@njit(inline="always", **_OPTS)
def _row_roots(src, sigma, beta, nlt, count, base, out, want_nl, roots):
    regime, roots_re, roots_im, growth, freq, nl, ill = out
    row_1d_roots(src, sigma, beta, nlt, count, base, regime, growth, freq, ill, roots_re, roots_im, roots)
    _copy_nl(nlt, count, base, nl, want_nl)


@njit(**_OPTS)
def grid_1d_damped(kind, gv, mv, sv, bv, cv, zv, dims, shape, inner, regime, roots_re, roots_im, growth,
                   freq, nl, ill, want_roots, want_nl):
    """:func:`grid_1d` with the damper zeta_x (``zv``, read at ``dims[5]``; ``cv`` and
    ``dims[4]``, gamma's slot, are unused), in tiles of TILE points (12 input rows: the damper in
    ROW_ZETA_X).  Blocks without damping go through :func:`grid_1d`, whose bits these
    are at zeta_x = 0 (:func:`.one_dof.criteria_1d_damped`)."""
    n = regime.shape[0]
    paired = dims[0] == dims[1] and dims[0] != FIXED
    table = geometry_table(kind, gv, mv, paired)
    idx = np.zeros(NDIM + 1, np.int64)
    vals = (gv, mv, sv, bv, bv, zv)
    rows = np.empty((12, TILE))
    nlt = np.empty(TILE)
    pos = np.zeros(2, np.int64)
    base = 0
    while base < n:
        count = _fill_tile(table, vals, dims, idx, shape, inner, pos, rows, ROWS_1D_DAMPED)
        row_1d_damped(rows, nlt, count, base, regime, growth, freq, ill, roots_re, roots_im, want_roots)
        if want_nl:
            b0 = np.uint64(base)
            for j in range(np.uint64(count)):
                nl[b0 + j] = nlt[j]
        base += count


@njit(inline="always", **_OPTS)
def _row_full(src, sigma, beta, nlt, count, base, out, want_nl, roots):
    regime, roots_re, roots_im, growth, freq, nl, ill = out
    row_1d_full(src, sigma, beta, nlt, count, base, regime, growth, freq, ill, roots)
    _copy_nl(nlt, count, base, nl, want_nl)


@njit(inline="always", **_OPTS)
def _row_regime(src, sigma, beta, nlt, count, base, out, want_nl):
    regime, roots_re, roots_im, growth, freq, nl, ill = out
    row_1d_regime(src, sigma, beta, nlt, count, base, regime)
    _copy_nl(nlt, count, base, nl, want_nl)


@njit(inline="always", **_OPTS)
def _copy_nl(nlt, count, base, nl, want_nl):
    if want_nl:  # unsigned indices, as in _fill_rows
        b0 = np.uint64(base)
        for j in range(np.uint64(count)):
            nl[b0 + j] = nlt[j]


@njit(**_OPTS)
def grid_2d(kind, gv, mv, sv, bv, cv, dims, shape, inner, regime, roots_re, roots_im, growth,
            freq, nl, ill, want_roots, want_nl):
    """Fill regime[n] (and roots[n, 4], growth, frequency, ill[n], N/L[n] when asked)."""
    n = regime.shape[0]
    table = geometry_table(kind, gv, mv, dims[0] == dims[1] and dims[0] != FIXED)
    vals = (gv, mv, sv, bv, cv)
    rows = np.empty((10, TILE))
    idx = np.zeros(NDIM + 1, np.int64)
    pos = np.zeros(2, np.int64)
    base = 0
    while base < n:
        count = _fill_tile(table, vals, dims, idx, shape, inner, pos, rows, ROWS_ALL)
        _tile_2d(rows, count, base, regime, roots_re, roots_im, growth, freq, nl, ill,
                 want_roots, want_nl, kind)
        base += count


@njit(**_OPTS)
def _tile_2d(rows, count, base, regime, roots_re, roots_im, growth, freq, nl, ill,
             want_roots, want_nl, kind):
    """The 2-DOF model, point by point, over one tile of input rows (the roots
    arrays are empty when the roots are not asked for)."""
    eigs = roots_re.shape[0] > 0
    for j in range(count):
        code, ratio, bad, has_roots, z = point_2d_geometry(
            rows[0, j], rows[1, j], rows[2, j], rows[3, j], rows[4, j], rows[5, j],
            rows[6, j], rows[7, j], rows[8, j], rows[9, j], want_roots, kind,
        )
        i = base + j
        regime[i] = code
        if want_nl:
            nl[i] = ratio
        if want_roots:
            if has_roots:
                if eigs:
                    for k in range(4):
                        roots_re[i, k] = z[2 * k]
                        roots_im[i, k] = z[2 * k + 1]
                growth[i] = z[0] + 0.0  # +0.0, not -0.0, for a marginal mode
                freq[i] = abs(z[1])
            else:
                if eigs:
                    for k in range(4):
                        roots_re[i, k] = np.nan
                        roots_im[i, k] = np.nan
                growth[i] = np.nan
                freq[i] = np.nan
            ill[i] = bad


@njit(**_OPTS)
def grid_2d_damped(kind, gv, mv, sv, bv, cv, xv, yv, dims, shape, inner, regime, roots_re, roots_im,
                   growth, freq, nl, ill, want_roots, want_nl):
    """:func:`grid_2d` with the dampers zeta_x, zeta_y (``xv``, ``yv`` at ``dims[5]``,
    ``dims[6]``; tiles of 12 input rows), through :func:`.two_dof_damped.point_2d_damped`."""
    n = regime.shape[0]
    table = geometry_table(kind, gv, mv, dims[0] == dims[1] and dims[0] != FIXED)
    vals = (gv, mv, sv, bv, cv, xv, yv)
    rows = np.empty((12, TILE))
    idx = np.zeros(NDIM + 1, np.int64)
    pos = np.zeros(2, np.int64)
    eigs = roots_re.shape[0] > 0
    base = 0
    while base < n:
        count = _fill_tile(table, vals, dims, idx, shape, inner, pos, rows, ROWS_DAMPED)
        for j in range(count):
            code, ratio, bad, has_roots, z = point_2d_damped(
                rows[0, j], rows[1, j], rows[2, j], rows[3, j], rows[4, j], rows[5, j], rows[6, j],
                rows[7, j], rows[8, j], rows[9, j], rows[10, j], rows[11, j], want_roots, kind)
            # stored as _tile_2d stores them, written out here: through a function inlined
            # with the arrays as arguments, numba counted references to all seven at every
            # point (NRT_incref/decref: 1.4-1.8x the kernel's time, measured)
            i = base + j
            regime[i] = code
            if want_nl:
                nl[i] = ratio
            if want_roots:
                if has_roots:
                    if eigs:
                        for k in range(4):
                            roots_re[i, k] = z[2 * k]
                            roots_im[i, k] = z[2 * k + 1]
                    growth[i] = z[0] + 0.0  # +0.0, not -0.0, for a marginal mode
                    freq[i] = abs(z[1])
                else:
                    if eigs:
                        for k in range(4):
                            roots_re[i, k] = np.nan
                            roots_im[i, k] = np.nan
                    growth[i] = np.nan
                    freq[i] = np.nan
                ill[i] = bad
        base += count


def undecided_indices(regime: np.ndarray) -> np.ndarray:
    """Flat indices the filter left for exact arbitration.  UNDECIDED is the largest
    int8, so one pass of ``max`` (no temporary) rules out the usual case of none."""
    if regime.size == 0 or regime.max() < R.UNDECIDED:
        return np.empty(0, np.intp)
    return np.flatnonzero(regime == R.UNDECIDED)
