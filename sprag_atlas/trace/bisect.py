"""Crossings of an exact label along segments, located by bisection to a tolerance.

A segment runs from t = 0 to t = 1 between two points whose labels differ.  Its
bracket [lo, hi] keeps label(lo) = the label at t = 0 and label(hi) != it; halving it
until its length (in unit coordinates) is at most ``tol`` leaves a crossing, placed
at the bracket's middle: within tol/2 of a point where the label changes.  If the
label just past the crossing is not the one at t = 1, the segment crosses more than
once (a third regime between two others); the search goes on from there, so every
crossing between differently labelled regions is found (up to ``max_crossings`` a
segment).  Two crossings of the same pair of labels on one segment (a curve that
leaves and comes back between two points) are below the segment's resolution.

Only the labels decide: the bisection is exact for the labels the models give
(exact-sign criteria), and the same points are evaluated however the work is split.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

#: Crossings searched for on one segment at most (each a full bisection).
MAX_CROSSINGS = 8

LabelFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Crossings:
    """Crossings found: segment index, position t in [0, 1], the labels before and
    after it in the direction of increasing t (sorted by segment, then t)."""

    segment: np.ndarray
    t: np.ndarray
    before: np.ndarray
    after: np.ndarray

    def __len__(self) -> int:
        return int(self.segment.size)


def bisect_segments(labels_at: LabelFn, start: np.ndarray, end: np.ndarray, length: np.ndarray,
                    tol: float, max_crossings: int = MAX_CROSSINGS) -> Crossings:
    """Every crossing on the segments with ``start`` != ``end`` labels.

    ``labels_at(segment, t)``: the labels at positions ``t`` of segments ``segment``
    (arrays, one batch a halving); ``length``: each segment's length in unit
    coordinates, so that a crossing is placed within tol/2 of the label's change."""
    start, end = np.asarray(start, np.int8), np.asarray(end, np.int8)
    length = np.broadcast_to(np.asarray(length, np.float64), start.shape)
    seg = np.flatnonzero(start != end)
    lo, hi = np.zeros(seg.size), np.ones(seg.size)
    lab_lo, lab_hi, found = start[seg], end[seg], np.zeros(seg.size, np.int64)
    out: list[tuple[np.ndarray, ...]] = []
    while seg.size:
        mid = 0.5 * (lo + hi)
        lab = labels_at(seg, mid)
        same = lab == lab_lo
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
        lab_hi = np.where(same, lab_hi, lab)
        nxt = 0.5 * (lo + hi)  # (no float left between lo and hi: done as well)
        done = ((hi - lo) * length[seg] <= tol) | (nxt == lo) | (nxt == hi)
        if done.any():
            out.append((seg[done], 0.5 * (lo[done] + hi[done]), lab_lo[done], lab_hi[done]))
            found = found + done
            again = done & (lab_hi != end[seg]) & (found < max_crossings)
            # the search goes on past the crossing: from its far side to the segment's end
            lo, lab_lo = np.where(again, hi, lo), np.where(again, lab_hi, lab_lo)
            hi, lab_hi = np.where(again, 1.0, hi), np.where(again, end[seg], lab_hi)
            keep = ~done | again
            seg, lo, hi, lab_lo, lab_hi, found = (a[keep] for a in (seg, lo, hi, lab_lo, lab_hi, found))
    if not out:
        e = np.empty(0)
        return Crossings(e.astype(np.int64), e, e.astype(np.int8), e.astype(np.int8))
    s, t, b, a = (np.concatenate(parts) for parts in zip(*out))
    order = np.lexsort((t, s))
    return Crossings(s[order], t[order], b[order].astype(np.int8), a[order].astype(np.int8))
