"""Critical values: where the regime (or a level's side) changes along one axis, for
every point of the other swept axes, and the folds of those crossings over one of
the other axes (sigma_c, the top of the sprag curve), each to a tolerance.

**Crossings.** Along the axis, the labels at ceil(1 / resolution) + 1 nodes for
every point of the other axes (one batch), then every interval whose end labels
differ bisected to ``tol`` (:mod:`.bisect`), all points at once.

**Folds.** Over a ``fold`` axis, a branch of crossings (the q-th crossing between the
same two labels) with a discrete local maximum or minimum is refined in two steps:
a golden-section search on the crossing value as a function of the fold axis (which
finds the extreme value to tol, its position only to about sqrt(tol): the top is
flat), then the position from the two crossings of the level line y* -+ delta along
the fold axis, whose midpoint tends to the fold linearly in delta: two deltas and a
Richardson step give it to about tol.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .bisect import bisect_segments
from .probe import Axis, Probe, Target

#: The level line's offsets below the fold's extreme value (unit coordinates): the
#: crossings are then about sqrt(delta) ~ 1e-4 apart, far above the tolerance, and the
#: midpoints' quadratic term (delta^2 = 1e-16) below it.
FOLD_DELTA = 1e-8
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class AlongCrossings:
    """Crossings along an axis at each of ``n`` points: unit positions (n, width),
    NaN-padded, and the labels before and after each (-1 padded)."""

    u: np.ndarray
    before: np.ndarray
    after: np.ndarray


def crossings_along(probe: Probe, target: Target, along: Axis, points: dict[str, np.ndarray], tol: float,
                    cells: int) -> AlongCrossings:
    """Every crossing of ``target`` along ``along`` at each point (``points``: the other
    parameters, flat arrays of one length), ``cells`` intervals before bisection."""
    n = len(next(iter(points.values()))) if points else 1
    grid = np.arange(cells + 1) / cells
    base = {k: np.repeat(np.asarray(v, np.float64), cells + 1) for k, v in points.items()}
    lab = probe.labels(target, {**base, along.name: along.values(np.tile(grid, n))}).reshape(n, cells + 1)
    start, end = lab[:, :-1].ravel(), lab[:, 1:].ravel()
    where = np.repeat(np.arange(n), cells)
    node = np.tile(np.arange(cells), n)

    def labels_at(seg: np.ndarray, t: np.ndarray) -> np.ndarray:
        params = {k: np.asarray(v, np.float64)[where[seg]] for k, v in points.items()}
        return probe.labels(target, {**params, along.name: along.values((node[seg] + t) / cells)})

    cr = bisect_segments(labels_at, start, end, 1.0 / cells, tol)
    keep = np.asarray(target.separates(cr.before, cr.after))
    seg, t, before, after = cr.segment[keep], cr.t[keep], cr.before[keep], cr.after[keep]
    p = where[seg]
    rank = np.arange(p.size) - np.searchsorted(p, p)  # crossings are sorted by point, then position
    width = int(rank.max()) + 1 if rank.size else 0
    u = np.full((n, width), np.nan)
    b = np.full((n, width), -1, np.int8)
    a = np.full((n, width), -1, np.int8)
    u[p, rank], b[p, rank], a[p, rank] = (node[seg] + t) / cells, before, after
    return AlongCrossings(u, b, a)


@dataclass(frozen=True)
class Fold:
    """A fold: the crossing value (unit coordinate along the axis) and its place on the
    fold axis (unit), +1 for a maximum or -1 a minimum, and the two labels.  A branch's
    fold (``merge`` False) is an extreme of the crossing value over the fold axis; a
    merge (True), where two crossings meet and vanish, an extreme of the fold axis'
    value along the curve."""

    value: float
    at: float
    kind: int
    before: int
    after: int
    refined: bool
    merge: bool = False


class _Branch:
    """The q-th crossing from ``before`` to ``after`` along the axis, as a function of
    the fold axis' unit coordinate (the other parameters held at one point)."""

    def __init__(self, probe, target, along: Axis, fold: Axis, point: dict, pair, q: int,
                 tol: float, cells: int) -> None:
        self.args = (probe, target, along, fold, point, pair, q, tol, cells)

    def __call__(self, w: float) -> float:
        probe, target, along, fold, point, pair, q, tol, cells = self.args
        pts = {k: np.array([v]) for k, v in point.items()}
        pts[fold.name] = fold.values(np.array([w]))
        c = crossings_along(probe, target, along, pts, tol, cells)
        hits = c.u[0][(c.before[0] == pair[0]) & (c.after[0] == pair[1])]
        return float(hits[q]) if hits.size > q else math.nan


def _golden(g, a: float, b: float, kind: int, width: float) -> tuple[float, float]:
    """The extreme (kind +1: max, -1: min) of ``g`` on [a, b] by golden sections, to
    ``width``: (place, value)."""
    def f(w: float) -> float:
        y = g(w)
        return -math.inf if math.isnan(y) else kind * y

    c, d = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
    fc, fd = f(c), f(d)
    while b - a > width:
        if fc >= fd:
            b, d, fd = d, c, fc
            c = b - GOLDEN * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + GOLDEN * (b - a)
            fd = f(d)
    w = 0.5 * (a + b)
    return w, g(w)


def _level_midpoint(probe, target, along: Axis, fold: Axis, point: dict, w0: float, half: float,
                    y: float, tol: float) -> float:
    """The midpoint of the first crossings on either side of ``w0`` (within ``half``)
    along the fold axis at the level line ``y`` (unit coordinates); NaN if a side has none."""
    sign = np.array([-1.0, 1.0])

    def labels_at(seg: np.ndarray, t: np.ndarray) -> np.ndarray:
        w = np.clip(w0 + sign[seg] * t * half, 0.0, 1.0)
        params = {k: np.full(w.size, v) for k, v in point.items()}
        params[fold.name], params[along.name] = fold.values(w), along.values(np.full(w.size, y))
        return probe.labels(target, params)

    ends = labels_at(np.array([0, 0, 1]), np.array([0.0, 1.0, 1.0]))
    cr = bisect_segments(labels_at, np.array([ends[0], ends[0]], np.int8), ends[1:].astype(np.int8),
                         half, tol)
    firsts = [np.flatnonzero(cr.segment == s) for s in (0, 1)]
    if any(f.size == 0 for f in firsts):
        return math.nan
    lo = w0 - cr.t[firsts[0][0]] * half
    hi = w0 + cr.t[firsts[1][0]] * half
    return 0.5 * (lo + hi)


def refine_fold(probe, target, along: Axis, fold: Axis, point: dict, pair, q: int, kind: int,
                bracket: tuple[float, float], tol: float, cells: int) -> Fold:
    """A fold of the branch ``pair``, ``q`` inside ``bracket`` (fold-axis unit coordinates).

    The golden section's extreme value is off by up to curvature x sqrt(tol)^2 (its place
    is only that close), which shifts both level lines alike and so the Richardson
    place by as much: a second round, from the extreme value at the first round's
    place, removes it.  The crossings inside are located to tol/16."""
    fine = tol / 16
    g = _Branch(probe, target, along, fold, point, pair, q, fine, cells)
    w, y = _golden(g, bracket[0], bracket[1], kind, max(math.sqrt(tol), 8 * tol))
    half = 0.5 * (bracket[1] - bracket[0])
    refined = True
    for _ in range(2):
        m1, m2 = (_level_midpoint(probe, target, along, fold, point, w, half, y - kind * d, fine)
                  for d in (FOLD_DELTA, 2 * FOLD_DELTA))
        if not (math.isfinite(m1) and math.isfinite(m2)):
            refined = False
            break
        w_new = min(1.0, max(0.0, 2.0 * m1 - m2))
        y_new = g(w_new)
        if not math.isfinite(y_new):
            refined = False
            break
        w, y = w_new, y_new
    return Fold(y, w, kind, int(pair[0]), int(pair[1]), refined)


def branch_extrema(u: np.ndarray, before: np.ndarray, after: np.ndarray) -> list[tuple]:
    """Discrete interior extrema of every branch over the fold axis (axis 0 of ``u``,
    crossings on axis 1): (index, pair, q, kind) for each."""
    found = []
    pairs = sorted({(int(b), int(a)) for b, a in zip(before.ravel(), after.ravel()) if b >= 0})
    for pair in pairs:
        mask = (before == pair[0]) & (after == pair[1])
        q_max = int(mask.sum(axis=1).max())
        for q in range(q_max):
            series = np.full(u.shape[0], np.nan)
            for i in range(u.shape[0]):
                hits = u[i][mask[i]]
                if hits.size > q:
                    series[i] = hits[q]
            for kind in (1, -1):
                s = kind * series
                top = (s[1:-1] >= s[:-2]) & (s[1:-1] >= s[2:]) & ((s[1:-1] > s[:-2]) | (s[1:-1] > s[2:]))
                top &= np.isfinite(s[:-2]) & np.isfinite(s[1:-1]) & np.isfinite(s[2:])
                idx = np.flatnonzero(top) + 1
                idx = idx[np.r_[True, np.diff(idx) > 1]] if idx.size else idx  # a plateau once
                found += [(int(i), pair, q, kind) for i in idx]
    return found


def branch_merges(u: np.ndarray, before: np.ndarray, after: np.ndarray) -> list[tuple]:
    """Folds where two neighbouring crossings (a -> b, then b -> a along the axis) vanish
    together between two values of the fold axis (axis 0): (index with them, index
    without, the pair (a, b) of the first, the midpoint and gap of the two there)."""
    found = []
    for i in range(u.shape[0] - 1):
        for here, there in ((i, i + 1), (i + 1, i)):
            ok = np.isfinite(u[here])
            y, b, a = u[here][ok], before[here][ok], after[here][ok]
            for k in range(y.size - 1):
                pair = (int(b[k]), int(a[k]))
                if (int(b[k + 1]), int(a[k + 1])) != pair[::-1]:
                    continue
                n_here = int(np.sum((b == pair[0]) & (a == pair[1])))
                n_there = int(np.sum((before[there] == pair[0]) & (after[there] == pair[1])))
                if n_there == n_here - 1:
                    found.append((here, there, pair, 0.5 * (y[k] + y[k + 1]), y[k + 1] - y[k]))
    return found


def refine_merge(probe, target, along: Axis, fold: Axis, point: dict, pair, w_with: float, w_without: float,
                 y0: float, gap: float, tol: float) -> Fold:
    """Where two crossings of ``pair`` (the region between them labelled pair[1]) merge
    between ``w_with`` and ``w_without`` on the fold axis: the fold axis' value by
    bisection on the label inside the region, at its midpoint followed as it shrinks;
    the axis' value by the Richardson step on the midpoints at two offsets."""
    fine = tol / 16
    inside = pair[1]

    def label(w: float, y: float) -> int:
        params = {k: np.array([v]) for k, v in point.items()}
        params[fold.name], params[along.name] = fold.values(np.array([w])), along.values(np.array([y]))
        return int(probe.labels(target, params)[0])

    def midpoint(w: float, y: float, half: float) -> float:
        return _level_midpoint(probe, target, fold, along, point, y, half, w, fine)

    while abs(w_without - w_with) > fine:
        w = 0.5 * (w_with + w_without)
        if label(w, y0) == inside:
            w_with, m = w, midpoint(w, y0, 2.0 * gap)
            if not math.isfinite(m):
                break
            gap = 2.0 * abs(m - y0) + math.sqrt(abs(w_without - w_with))
            y0 = m
        else:
            w_without = w
    step = math.copysign(1.0, w_with - w_without)
    m1, m2 = (midpoint(w_without + step * d, y0, 4 * math.sqrt(d) + gap) for d in (FOLD_DELTA, 2 * FOLD_DELTA))
    refined = math.isfinite(m1) and math.isfinite(m2)
    y = 2.0 * m1 - m2 if refined else y0
    kind = 1 if w_with < w_without else -1  # the region exists below (a maximum of the fold axis)
    return Fold(y, 0.5 * (w_with + w_without), kind, int(pair[0]), int(pair[1]), refined, merge=True)
