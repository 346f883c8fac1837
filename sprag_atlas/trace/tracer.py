"""Every boundary of a 2-D slice, from exact labels, each vertex to a tolerance.

The method, in unit coordinates (u, v) in [0, 1]^2 (each axis in its own scale):

1. **Coarse pass.** The labels at the nodes of an n x n grid of cells, each side at
   most ``resolution`` (the nodes are moved slightly off the slice's round values,
   :data:`WARP`).  A region of one label that contains a square of side
   ``resolution`` contains a node, so it is seen: that is the guarantee.  A region
   thinner than that everywhere (an island, a tongue) may be missed.
2. **Refinement where labels change.** A cell whose corners differ is cut into k x k
   fine cells (k = 2^refine) and every fine node evaluated; a neighbouring cell is
   refined too as soon as a fine node on its edge differs from its corners (a curve
   that bulges through an edge between two equal corners), until nothing changes.
   For a level, also every cell whose corner values come near the level
   (:func:`_near_level`): a level that only touches a maximum inside a cell.
3. **Crossings.** Every fine edge whose end labels differ is bisected on the exact
   label (:mod:`.bisect`) to ``tol``: each vertex lies within tol/2 of the true curve.
4. **Cells to curves.** Around each fine cell the crossings pair up by the regimes
   they separate: two of a pair are joined; four of a pair (a saddle) are joined as
   the label at the cell's centre says; a pair left unmatched ends at a
   **codimension-2 point** (three or more regimes meeting, or two curves crossing),
   located by descending into the cell (the quarter that still has three labels at
   its corners, or a saddle) down to ``tol``.
5. **Polylines.** Joined segments are walked into ordered polylines (open ones end
   on the slice's edge or at a codimension-2 point; closed ones are islands), each
   oriented with the lower label on its right.

Cells where a curve may have been missed or mislocated are flagged (:class:`Flag`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import vocabulary as V
from .bisect import Crossings, bisect_segments
from .probe import NO_VALUE, Axis, Probe, Target

#: Default smallest feature the coarse pass is guaranteed to see (relative to each span).
DEFAULT_RESOLUTION = V.TRACE["resolution"].default
#: Default fine cells per coarse cell along an axis: 2^DEFAULT_REFINE.
DEFAULT_REFINE = V.TRACE["refine"].default
DEFAULT_TOL = V.TRACE["tol"].default
#: A polyline turning by more than this [rad] at a vertex may hide a finer feature.
SHARP_TURN = 0.5 * math.pi
#: Coarse cells at most (a 4096^2 coarse grid).
MAX_COARSE_CELLS = 4096
#: The lattice's nodes are moved off the round values of the slice (eps = 1, beta = 0,
#: theta = 90 degrees on a symmetric span), where a model's label can hold on a line of
#: zero width only (marginal at beta = 0): u = t + WARP sin(pi t) for node t = I / (n k),
#: the slice's edges kept.  Cells are then up to 1 + pi WARP = 1.0063 times their nominal
#: side, which the coarse count allows for.
WARP = 0.002 * (math.sqrt(5.0) - 1.0)


@dataclass(frozen=True)
class Curve:
    """One traced curve: nodes in unit coordinates, ordered, the ``below`` label on the
    right of the direction of travel; ``closed`` if it returns to its first node."""

    below: int
    above: int
    u: np.ndarray
    v: np.ndarray
    closed: bool


@dataclass(frozen=True)
class Point:
    """A codimension-2 point: position, the labels around it, and its size (the side
    of the cell it was located in)."""

    u: float
    v: float
    labels: tuple[int, ...]
    size: float


@dataclass(frozen=True)
class Flag:
    """A cell where a curve may have been missed or mislocated: centre, side, reason."""

    u: float
    v: float
    size: float
    reason: str


@dataclass
class SliceTrace:
    """The result of :func:`trace_slice`."""

    curves: list[Curve]
    points: list[Point]
    flags: list[Flag]
    evaluations: int
    coarse_cells: int
    fine_cells: int
    tol: float


@dataclass
class _Lattice:
    """The fine lattice: labels at nodes (I, J), I, J in 0..n k, -1 where not evaluated."""

    n: int
    k: int
    lab: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.lab = np.full((self.n * self.k + 1,) * 2, -1, np.int8)
        self.coord = lattice_coordinates(self.n, self.k)

    @property
    def size(self) -> int:
        return self.n * self.k


def lattice_coordinates(n: int, k: int) -> np.ndarray:
    """Unit coordinates of the lattice's node lines 0 .. n k (the same along both axes)."""
    t = np.arange(n * k + 1) / (n * k)
    u = t + WARP * np.sin(np.pi * t)
    u[0], u[-1] = 0.0, 1.0
    return u


class _Slice:
    """A slice's evaluation in unit coordinates."""

    def __init__(self, probe: Probe, target: Target, x: Axis, y: Axis) -> None:
        self.probe, self.target, self.x, self.y = probe, target, x, y

    def labels(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return self.probe.labels(self.target, {self.x.name: self.x.values(u), self.y.name: self.y.values(v)})

    def values(self, u: np.ndarray, v: np.ndarray, variable: str | None = None) -> np.ndarray:
        """The traced level's variable (or ``variable``: an output of the same name) at (u, v)."""
        outputs = self.target.outputs if variable is None else (variable,)
        variable = variable or self.target.variable
        res = self.probe.evaluate(outputs, {self.x.name: self.x.values(u), self.y.name: self.y.values(v)})
        return np.asarray(res[variable], np.float64)


def _eval_nodes(sl: _Slice, lat: _Lattice, mask: np.ndarray) -> None:
    need = mask & (lat.lab < 0)
    ii, jj = np.nonzero(need)
    if ii.size:
        lat.lab[ii, jj] = sl.labels(lat.coord[ii], lat.coord[jj])


def _node_mask(lat: _Lattice, cells: np.ndarray) -> np.ndarray:
    """Every fine node of the coarse ``cells`` (a boolean n x n mask)."""
    fine = np.kron(cells, np.ones((lat.k, lat.k), bool))
    nodes = np.zeros_like(lat.lab, dtype=bool)
    for di in (0, 1):
        for dj in (0, 1):
            nodes[di:di + lat.size, dj:dj + lat.size] |= fine
    return nodes


def _edges_disagree(lat: _Lattice) -> np.ndarray:
    """Coarse cells with an evaluated node on their edges unlike their corner (n x n)."""
    n, k, lab = lat.n, lat.k, lat.lab
    corner = lab[:-1:k, :-1:k][:n, :n]
    r = np.arange(k + 1)
    starts = np.arange(n) * k
    # horiz[b, a, :] the nodes of the cell edge from (a k, b k) to ((a+1) k, b k)
    horiz = lab[(starts[:, None] + r)[None, :, :], (np.arange(n + 1) * k)[:, None, None]]
    vert = lab[(np.arange(n + 1) * k)[:, None, None], (starts[:, None] + r)[None, :, :]]
    out = np.zeros((n, n), bool)
    for edge in (horiz[:-1].transpose(1, 0, 2), horiz[1:].transpose(1, 0, 2), vert[:-1], vert[1:]):
        out |= np.any((edge >= 0) & (edge != corner[..., None]), axis=-1)
    return out


def _refine(sl: _Slice, lat: _Lattice) -> np.ndarray:
    """Steps 1-2: coarse labels, then fine nodes where they change (to closure);
    returns the refined coarse cells."""
    coarse = np.zeros_like(lat.lab, dtype=bool)
    coarse[::lat.k, ::lat.k] = True
    _eval_nodes(sl, lat, coarse)
    c = lat.lab[::lat.k, ::lat.k]
    corners = np.stack([c[:-1, :-1], c[1:, :-1], c[:-1, 1:], c[1:, 1:]])
    todo = np.any(corners != corners[0], axis=0) | _near_level(sl, lat)
    done = np.zeros_like(todo)
    while todo.any():
        _eval_nodes(sl, lat, _node_mask(lat, todo))
        done |= todo
        todo = _edges_disagree(lat) & ~done
    return done


def _fine_edges(lat: _Lattice) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    """Step 3's segments: fine edges with two evaluated, different end labels, as
    (I0, J0, horizontal?, start/end labels); horizontal ones first."""
    lab = lat.lab
    h = (lab[:-1, :] >= 0) & (lab[1:, :] >= 0) & (lab[:-1, :] != lab[1:, :])
    v = (lab[:, :-1] >= 0) & (lab[:, 1:] >= 0) & (lab[:, :-1] != lab[:, 1:])
    hi, hj = np.nonzero(h)
    vi, vj = np.nonzero(v)
    i0, j0 = np.concatenate([hi, vi]), np.concatenate([hj, vj])
    horizontal = np.arange(i0.size) < hi.size
    start = lab[i0, j0]
    end = lab[i0 + horizontal, j0 + ~horizontal]
    return i0, j0, horizontal, np.stack([start, end]), hi.size


def _along(c: np.ndarray, i: np.ndarray, j: np.ndarray, hz: np.ndarray, t: np.ndarray):
    """Unit coordinates at t along the lattice edges from node (i, j), horizontal or not."""
    m = c.size - 1
    u = np.where(hz, c[i] + t * (c[np.minimum(i + 1, m)] - c[i]), c[i])
    v = np.where(hz, c[j], c[j] + t * (c[np.minimum(j + 1, m)] - c[j]))
    return u, v


def _crossings(sl: _Slice, lat: _Lattice, tol: float):
    i0, j0, horizontal, (start, end), _ = _fine_edges(lat)
    c = lat.coord
    if sl.target.is_level:
        # a level is not traced into the points without a value (no steady sliding), where
        # the models' exact arbitration is at its costliest: it ends within a fine cell of them
        end = np.where((start == NO_VALUE) | (end == NO_VALUE), start, end)

    def labels_at(seg: np.ndarray, t: np.ndarray) -> np.ndarray:
        hz = horizontal[seg]
        return sl.labels(*_along(c, i0[seg], j0[seg], hz, t))

    length = np.where(horizontal, c[np.minimum(i0 + 1, lat.size)] - c[i0], c[np.minimum(j0 + 1, lat.size)] - c[j0])
    cr = bisect_segments(labels_at, start, end, length, tol)
    u, v = _along(c, i0[cr.segment], j0[cr.segment], horizontal[cr.segment], cr.t)
    return (i0, j0, horizontal), cr, u, v


def _cell_perimeters(lat: _Lattice, edges, cr: Crossings) -> dict[tuple[int, int], list]:
    """For every fine cell with a crossing on its edges: its crossings counter-clockwise
    (bottom, right, top, left), each as (crossing, label behind, label ahead)."""
    i0, j0, horizontal = edges
    on_edge: dict[tuple[int, int, bool], list[int]] = {}
    for c, s in enumerate(cr.segment.tolist()):
        on_edge.setdefault((int(i0[s]), int(j0[s]), bool(horizontal[s])), []).append(c)
    cells = set()
    for (i, j, hz) in on_edge:
        cells.update([(i, j), (i, j - 1)] if hz else [(i, j), (i - 1, j)])
    m = lat.size
    before, after = cr.before.tolist(), cr.after.tolist()
    out = {}
    for (i, j) in sorted(c for c in cells if 0 <= c[0] < m and 0 <= c[1] < m):
        perim = []
        for key, forward in (((i, j, True), True), ((i + 1, j, False), True),
                             ((i, j + 1, True), False), ((i, j, False), False)):
            ids = on_edge.get(key, [])
            for c in (ids if forward else ids[::-1]):
                perim.append((c, before[c], after[c]) if forward else (c, after[c], before[c]))
        if perim:
            out[(i, j)] = perim
    return out


def _pairs(perim: list) -> dict[tuple[int, int], list[int]]:
    groups: dict[tuple[int, int], list[int]] = {}
    for pos, (_, a, b) in enumerate(perim):
        groups.setdefault((min(a, b), max(a, b)), []).append(pos)
    return groups


def _classify(perims: dict) -> tuple[list, list, list]:
    """Step 4's first half: (segments joined, saddle cells, junction cells)."""
    joined, saddles, junctions = [], [], []
    for cell, perim in perims.items():
        groups = _pairs(perim)
        counts = sorted(len(g) for g in groups.values())
        if all(c == 2 for c in counts):
            joined += [(perim[g[0]][0], perim[g[1]][0]) for g in groups.values()]
        elif counts.count(4) == 1 and all(c in (2, 4) for c in counts):
            saddles.append(cell)
            joined += [(perim[g[0]][0], perim[g[1]][0]) for g in groups.values() if len(g) == 2]
        else:
            junctions.append(cell)
    return joined, saddles, junctions


def _join_saddles(sl: _Slice, lat: _Lattice, perims: dict, saddles: list, junctions: list) -> list:
    """Saddle cells joined as the label at their centre says (a third label there: a
    junction cell instead)."""
    if not saddles:
        return []
    ij = np.array(saddles, dtype=np.float64)
    i, j = ij[:, 0].astype(np.int64), ij[:, 1].astype(np.int64)
    c = lat.coord
    centre = sl.labels(0.5 * (c[i] + c[i + 1]), 0.5 * (c[j] + c[j + 1]))
    joined = []
    for cell, mid in zip(saddles, centre.tolist()):
        perim = perims[cell]
        g = next(g for g in _pairs(perim).values() if len(g) == 4)
        c = [perim[p] for p in g]
        if mid == c[0][2]:  # the regions after c0 and after c2 meet through the centre
            joined += [(c[1][0], c[2][0]), (c[3][0], c[0][0])]
        elif mid == c[0][1]:
            joined += [(c[0][0], c[1][0]), (c[2][0], c[3][0])]
        else:
            junctions.append(cell)
    return joined


def _distinct(labels: np.ndarray) -> np.ndarray:
    """How many distinct values each row of ``labels`` has."""
    s = np.sort(labels, axis=1)
    return 1 + np.count_nonzero(s[:, 1:] != s[:, :-1], axis=1)


def _meets(c: np.ndarray) -> np.ndarray:
    """Whether a cell with corners c (rows: c00, c10, c01, c11) may hold a point where
    regimes meet: three or more labels, or a saddle."""
    saddle = (c[:, 0] == c[:, 3]) & (c[:, 1] == c[:, 2]) & (c[:, 0] != c[:, 1])
    return (_distinct(c) >= 3) | saddle


_CHILD = ((0, 0), (1, 0), (0, 1), (1, 1))


def _quarters(ids, x0, y0, corners, hx, hy, new) -> tuple[np.ndarray, ...]:
    """The four quarters of each cell (ids, corners) from its 3 x 3 node labels, those
    that may hold a meeting point, at most four a point (on their common corner)."""
    g = np.empty((ids.size, 3, 3), np.int8)
    g[:, 0, 0], g[:, 2, 0], g[:, 0, 2], g[:, 2, 2] = corners.T
    for (a, b), lab in zip(_MIDS, new):
        g[:, a, b] = lab
    kids = [(ids, x0 + a * hx, y0 + b * hy, np.stack([g[:, a + da, b + db] for da, db in _CHILD], axis=1))
            for a, b in _CHILD]
    ids, x0, y0, corners = (np.concatenate(p) for p in zip(*kids))
    keep = _meets(corners)
    order = np.lexsort((np.arange(int(keep.sum())), ids[keep]))
    ids, x0, y0, corners = (arr[keep][order] for arr in (ids, x0, y0, corners))
    first = np.r_[True, ids[1:] != ids[:-1]]
    rank = np.arange(ids.size) - np.maximum.accumulate(np.where(first, np.arange(ids.size), 0))
    return tuple(arr[rank < 4] for arr in (ids, x0, y0, corners))


_MIDS = ((1, 1), (1, 0), (1, 2), (0, 1), (2, 1))


def _descend(sl: _Slice, lat: _Lattice, cells: list, tol: float) -> list[tuple[float, float, float, bool]]:
    """Codimension-2 points in ``cells`` (fine cells): halve into the quarters that
    still may hold a meeting point, until the centre is within tol of every point of
    the quarter.  (u, v, size, resolved) per cell."""
    ij = np.array(cells, dtype=np.int64).reshape(-1, 2)
    c = lat.coord
    ids = np.arange(len(cells))
    x0, y0 = c[ij[:, 0]], c[ij[:, 1]]
    bx, by = c[ij[:, 0] + 1] - x0, c[ij[:, 1] + 1] - y0  # each cell's sides
    corners = np.stack([lat.lab[ij[:, 0] + di, ij[:, 1] + dj] for di, dj in _CHILD], axis=1)
    last = {k: (float(x0[k] + bx[k] / 2), float(y0[k] + by[k] / 2), float(max(bx[k], by[k])))
            for k in range(len(cells))}
    scale = 1.0
    while ids.size and float(np.hypot(bx[ids], by[ids]).max()) * scale / 2 > tol:
        hx, hy = bx[ids] * scale / 2, by[ids] * scale / 2
        u = np.concatenate([x0 + a * hx for a, _ in _MIDS])
        v = np.concatenate([y0 + b * hy for _, b in _MIDS])
        new = sl.labels(u, v).reshape(len(_MIDS), ids.size)
        ids, x0, y0, corners = _quarters(ids, x0, y0, corners, hx, hy, new)
        scale /= 2
        for k in np.unique(ids).tolist():
            sel = ids == k
            sx, sy = bx[k] * scale, by[k] * scale
            last[k] = (float(np.mean(x0[sel]) + sx / 2), float(np.mean(y0[sel]) + sy / 2), float(max(sx, sy)))
    resolved = np.zeros(len(cells), bool)
    resolved[np.unique(ids)] = True
    return [(*last[k], bool(resolved[k])) for k in range(len(cells))]


def _walk(n_vertices: int, segments: list[tuple[int, int]]) -> list[tuple[list[int], bool]]:
    """Step 5: the segments as ordered vertex chains, (vertices, closed); open chains
    run between vertices of degree other than 2, the rest are cycles."""
    incident: list[list[int]] = [[] for _ in range(n_vertices)]
    for s, (a, b) in enumerate(segments):
        incident[a].append(s)
        incident[b].append(s)
    used = [False] * len(segments)

    def run(start: int, s: int) -> list[int]:
        chain, at = [start], start
        while True:
            used[s] = True
            a, b = segments[s]
            at = b if a == at else a
            chain.append(at)
            nxt = [t for t in incident[at] if not used[t]] if len(incident[at]) == 2 else []
            if not nxt or at == start:
                return chain
            s = nxt[0]

    chains = []
    for vtx in range(n_vertices):
        if len(incident[vtx]) != 2:
            chains += [(run(vtx, s), False) for s in incident[vtx] if not used[s]]
    for s in range(len(segments)):
        if not used[s]:
            chain = run(segments[s][0], s)
            chains.append((chain, chain[0] == chain[-1]))
    return chains


def _oriented(chain: list[int], n_cross: int, u: np.ndarray, v: np.ndarray, cr: Crossings,
              horizontal: np.ndarray) -> list[int]:
    """``chain`` in the direction that has the lower of its two labels on the right."""
    k = next(i for i, c in enumerate(chain) if c < n_cross)
    c = chain[k]
    j = chain[k + 1] if k + 1 < len(chain) else chain[k - 1]
    sign = 1.0 if k + 1 < len(chain) else -1.0
    du, dv = sign * (u[j] - u[c]), sign * (v[j] - v[c])
    hz = bool(horizontal[cr.segment[c]])
    eu, ev = (1.0, 0.0) if hz else (0.0, 1.0)  # the edge runs from label `before` to `after`
    behind_on_right = -(eu * dv - ev * du) > 0  # the side -e lies to the right of (du, dv)
    low_behind = cr.before[c] < cr.after[c]
    return chain if behind_on_right == low_behind else chain[::-1]


def _turns(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Indices of interior nodes where a polyline turns by more than SHARP_TURN."""
    du, dv = np.diff(u), np.diff(v)
    if du.size < 2:
        return np.empty(0, np.int64)
    a = np.arctan2(dv, du)
    turn = np.abs((np.diff(a) + np.pi) % (2 * np.pi) - np.pi)
    return np.flatnonzero(turn > SHARP_TURN) + 1


def check_trace_options(resolution: float, refine: int, tol: float, x: Axis, y: Axis) -> int:
    """Coarse cells per axis for ``resolution``, or InputError for a bad option."""
    from ..errors import InputError

    if not (isinstance(resolution, (int, float)) and 1.0 / MAX_COARSE_CELLS <= resolution <= 0.5):
        raise InputError("resolution", f"must be in [1/{MAX_COARSE_CELLS}, 0.5] of the span, got {resolution!r}")
    if not (isinstance(refine, int) and 0 <= refine <= 6):
        raise InputError("refine", f"must be an integer in 0..6, got {refine!r}")
    check_tol(tol, (x, y))
    return math.ceil((1.0 + math.pi * WARP) / resolution - 1e-9)


def check_tol(tol: float, axes) -> float:
    """``tol`` if float64 can honour it on every axis, else InputError("tol", ...)."""
    from ..errors import InputError

    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not math.isfinite(tol) or tol <= 0:
        raise InputError("tol", f"must be a number > 0, got {tol!r}")
    for ax in axes:
        least = ax.smallest_tol()
        if tol < least:
            raise InputError("tol", f"{tol:g} is below what float64 resolves on the {ax.name} axis "
                             f"({ax.lo:g} .. {ax.hi:g}{', log' if ax.log else ''}): use {least:.2g} or more")
    if tol > 0.01:
        raise InputError("tol", f"must be at most 0.01 of the span, got {tol:g}")
    return float(tol)


def _junction_segments(perims: dict, cells: list, n_cross: int) -> list[tuple[int, int]]:
    return [(c, n_cross + j) for j, cell in enumerate(cells) for c, _, _ in perims[cell]]


def _points(perims: dict, cells: list, found: list, cr: Crossings, target: Target) -> list[Point]:
    out = []
    for cell, (u, v, size, _) in zip(cells, found):
        labels = sorted({lab for c, _, _ in perims[cell] for lab in (int(cr.before[c]), int(cr.after[c]))})
        out.append(Point(u, v, tuple(labels), size))
    return out


def _curves(chains, n_cross: int, u, v, cr: Crossings, horizontal, target: Target, flags: list,
            size: float) -> list[Curve]:
    out = []
    for chain, closed in chains:
        if not any(c < n_cross for c in chain):
            continue
        chain = _oriented(chain, n_cross, u, v, cr, horizontal)
        c = next(c for c in chain if c < n_cross)
        a, b = sorted((int(cr.before[c]), int(cr.after[c])))
        if not bool(target.separates(a, b)):
            continue
        cu, cv = u[chain], v[chain]
        out.append(Curve(a, b, cu, cv, closed))
        for end in ([] if closed else [chain[0], chain[-1]]):
            edge = min(u[end], v[end], 1.0 - u[end], 1.0 - v[end]) <= 1e-15
            if end < n_cross and not edge:
                flags.append(Flag(float(u[end]), float(v[end]), size, "curve_ends_inside"))
        flags.extend(Flag(float(cu[i]), float(cv[i]), size, "sharp_turn") for i in _turns(cu, cv))
    return out


def _near_level(sl: _Slice, lat: _Lattice) -> np.ndarray:
    """For a level: the coarse cells whose corner values come within the bilinear
    interpolation's error estimate (an eighth of the second differences around them) of
    the level, refined as if their labels changed: a smooth output can reach the level
    between the nodes there (a level just touching a maximum, an island smaller than a
    cell) without a node showing it.  (For regimes the growth rate's zero was tried as
    such a proxy: its kinks and the singular damping near the sprag curve gave cells
    where nothing was near.)"""
    if not sl.target.is_level:
        return np.zeros((lat.n, lat.n), bool)
    level = sl.target.value
    c = lat.coord[::lat.k]
    uu, vv = np.meshgrid(c, c, indexing="ij")
    f = sl.values(uu.ravel(), vv.ravel()).reshape(uu.shape)
    corners = np.stack([f[:-1, :-1], f[1:, :-1], f[:-1, 1:], f[1:, 1:]])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    with np.errstate(invalid="ignore"):
        du = np.pad(np.abs(f[2:, :] - 2 * f[1:-1, :] + f[:-2, :]), ((1, 1), (0, 0)), mode="edge")
        dv = np.pad(np.abs(f[:, 2:] - 2 * f[:, 1:-1] + f[:, :-2]), ((0, 0), (1, 1)), mode="edge")
        bend = np.maximum.reduce([du[:-1, :-1], du[1:, :-1], du[:-1, 1:], du[1:, 1:]]) \
            + np.maximum.reduce([dv[:-1, :-1], dv[1:, :-1], dv[:-1, 1:], dv[1:, 1:]])
        near = (lo - bend / 8 <= level) & (level <= hi + bend / 8) & ~((lo == level) & (hi == level))
    return near & np.isfinite(bend)


def _level_jumps(sl: _Slice, cr: Crossings, u, v, tol: float, flags: list, size: float) -> np.ndarray:
    """For a level: the crossings where the value jumps instead of passing the level
    (a switch of the leading eigenvalue); flagged, and True where the crossing is kept."""
    target = sl.target
    keep = np.ones(len(cr), bool)
    if not target.is_level or not len(cr):
        return keep
    f = sl.values(u, v)
    scale = max(1.0, abs(target.value))
    with np.errstate(invalid="ignore"):
        jump = np.abs(f - target.value) > 1e-6 * scale
    jump &= np.asarray(target.separates(cr.before, cr.after))
    flags.extend(Flag(float(a), float(b), size, "level_jump") for a, b in zip(u[jump], v[jump]))
    return keep


def trace_slice(probe: Probe, target: Target, x: Axis, y: Axis, *, tol: float = DEFAULT_TOL,
                resolution: float = DEFAULT_RESOLUTION, refine: int = DEFAULT_REFINE) -> SliceTrace:
    """Every curve of ``target`` over the slice ``x`` x ``y`` (the probe's fixed values
    held), each vertex within tol/2 of the true curve (unit coordinates)."""
    n = check_trace_options(resolution, refine, tol, x, y)
    sl, lat = _Slice(probe, target, x, y), _Lattice(n, 2 ** refine)
    refined = _refine(sl, lat)
    flags: list[Flag] = []
    edges, cr, u, v = _crossings(sl, lat, tol)
    fine = float(np.max(np.diff(lat.coord)))
    _level_jumps(sl, cr, u, v, tol, flags, fine)
    perims = _cell_perimeters(lat, edges, cr)
    joined, saddles, junctions = _classify(perims)
    joined += _join_saddles(sl, lat, perims, saddles, junctions)
    if target.is_level:  # a level curve ends where it meets no value: no point to locate
        joined += [(perims[c][g[0]][0], perims[c][g[1]][0]) for c in junctions
                   for g in _pairs(perims[c]).values() if len(g) == 2]
        junctions = []
    found = _descend(sl, lat, junctions, tol)
    flags += [Flag(a, b, s, "junction_not_resolved") for a, b, s, ok in found if not ok]
    n_cross = len(cr)
    segments = joined + _junction_segments(perims, junctions, n_cross)
    pu = np.concatenate([u, [f[0] for f in found]])
    pv = np.concatenate([v, [f[1] for f in found]])
    chains = _walk(n_cross + len(junctions), segments)
    curves = _curves(chains, n_cross, pu, pv, cr, edges[2], target, flags, fine)
    points = [] if target.is_level else _points(perims, junctions, found, cr, target)
    return SliceTrace(curves, points, flags, probe.count, n * n, int(refined.sum()) * lat.k ** 2, tol)
