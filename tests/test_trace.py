"""The tracer (sprag_atlas.trace): every boundary of a slice to 1e-12 against the closed
forms of models/boundaries.py, the topology on synthetic label maps (islands, junctions,
crossings, tangency, curves through the edge), and the invariance of the results under
worker counts, task sizes and the distributed scheduler."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import NO_DASHBOARD_PORT
from sprag_atlas.models import boundaries as B
from sprag_atlas.scenes import build_scene
from sprag_atlas.trace.bisect import bisect_segments
from sprag_atlas.trace.probe import Axis, Probe, Target
from sprag_atlas.trace.run import RunOptions, check_boundaries, trace_scene
from sprag_atlas.store.boundaries import boundaries_dataset
from sprag_atlas.trace.tracer import lattice_coordinates, trace_slice

#: The acceptance bound of issue 13: every vertex within 1e-12 of the true curve,
#: relative to the spans (the tracer places them within tol/2 = 5e-13).
BOUND = 1e-12


def curve_distance(curve, x: Axis, y: Axis, sigma_of_eps) -> np.ndarray:
    """Distance (unit coordinates) of a curve's nodes from the explicit closed-form curve
    v = unit(sigma_of_eps(eps)): |F| / |grad F| of F = unit(sigma(eps(u))) - v, to first
    order (exact to O(distance^2), here 1e-24)."""
    h = 1e-6
    f = y.unit(sigma_of_eps(x.values(curve.u))) - curve.v
    dfu = (y.unit(sigma_of_eps(x.values(curve.u + h))) - y.unit(sigma_of_eps(x.values(curve.u - h)))) / (2 * h)
    return np.abs(f) / np.hypot(dfu, 1.0)


def nearest(values: np.ndarray, roots: np.ndarray) -> np.ndarray:
    roots = np.where(np.isnan(roots), np.inf, roots)
    return np.min(np.abs(roots - values[:, None]), axis=1)


def only(curves, below, above):
    found = [c for c in curves if (c.below, c.above) == (below, above)]
    assert found, f"no {below}|{above} curve among {[(c.below, c.above) for c in curves]}"
    return found


EPS = Axis("eps", -4.0, 2.0)
SIGMA = Axis("sigma", 0.005, 3.0, log=True)


@pytest.mark.parametrize("mu0, beta", [(0.7, -1.0), (0.7, 0.4), (1.5, -0.5), (0.3, -2.0)])
def test_one_dof_sprag_curve_eq16_to_1e12(mu0, beta):
    tr = trace_slice(Probe("1d", {"mu0": mu0, "beta": beta}), Target(), EPS, SIGMA)
    for c in only(tr.curves, 0, 2 if beta > 0 else 1):
        d = curve_distance(c, EPS, SIGMA, lambda e: B.sprag_sigma_1dof(np.minimum(e, -1e-300), mu0))
        assert d.max() <= BOUND, d.max()
    assert not tr.flags


@pytest.mark.parametrize("beta", [-0.5, -1.0, -2.0])
def test_one_dof_real_complex_curve_to_1e12(beta):
    tr = trace_slice(Probe("1d", {"mu0": 0.7, "beta": beta}), Target(), EPS, SIGMA)
    (c,) = only(tr.curves, 1, 4)  # source | spiral_out: Im lambda = 0
    e, s = EPS.values(c.u), SIGMA.values(c.v)
    along_sigma = nearest(c.v, SIGMA.unit(B.real_complex_sigma_1dof(e, beta, 0.7)))
    along_eps = np.array([np.min(np.abs(EPS.unit(B.transition_eps_1dof(si, beta, 0.7)) - ui), initial=np.inf)
                          for si, ui in zip(s, c.u)])
    assert np.fmin(along_sigma, along_eps).max() <= BOUND


@pytest.mark.parametrize("gamma", [0.4, 1.0, 3.0])
def test_two_dof_sprag_eq35_and_disc_zero_to_1e12(gamma):
    x, y = Axis("eps", -4.0, 6.0), Axis("sigma", 0.01, 10.0, log=True)
    tr = trace_slice(Probe("2d", {"mu0": 0.7, "beta": 0.0, "gamma": gamma}), Target(), x, y)
    for c in only(tr.curves, 0, 5):
        d = curve_distance(c, x, y, lambda e: B.sprag_sigma_2dof(np.minimum(e, -1e-300), 0.7, gamma))
        assert d.max() <= BOUND
    for c in only(tr.curves, 4, 5):  # mode coupling: Disc = 0
        e, s = x.values(c.u), y.values(c.v)
        roots = np.stack(B.mode_coupling_sigma_2dof(e, 0.7, gamma), axis=1)
        along_sigma = nearest(c.v, y.unit(np.where(roots > 0, roots, np.nan)))
        along_eps = nearest(c.u, x.unit(np.stack(B.mode_coupling_eps_2dof(s, 0.7, gamma), axis=1)))
        assert np.fmin(along_sigma, along_eps).max() <= BOUND


def test_static_sprag_angle_eq2_to_1e12():
    x, y = Axis("theta", 1.0, 179.0), Axis("mu0", 0.05, 5.0, log=True)
    tr = trace_slice(Probe("static", {}), Target(), x, y)
    # mu tan(theta) = 1 (theta_s, Eq. 2) and theta = 90 degrees bound the no-steady-sliding region
    for c in tr.curves:
        t, m = x.values(c.u), y.values(c.v)
        to_sprag = np.abs(x.unit(B.static_sprag_theta(m)) - c.u)
        to_vertical = np.abs(x.unit(np.full_like(t, 90.0)) - c.u)
        assert np.fmin(to_sprag, to_vertical).max() <= BOUND
    assert len(tr.curves) >= 1


@settings(max_examples=12, deadline=None)
@given(mu0=st.floats(0.2, 3.0), beta=st.sampled_from([-1.5, -0.3, 0.2]),
       lo=st.floats(-6.0, -2.5), hi=st.floats(-0.5, 3.0))
def test_sprag_curve_on_random_slices(mu0, beta, lo, hi):
    x, y = Axis("eps", lo, hi), Axis("sigma", 0.002, 2.0, log=True)
    tr = trace_slice(Probe("1d", {"mu0": mu0, "beta": beta}), Target(), x, y, resolution=1 / 32, refine=2)
    sprag = [c for c in tr.curves if c.below == 0]
    assert sprag
    for c in sprag:
        d = curve_distance(c, x, y, lambda e: B.sprag_sigma_1dof(np.minimum(e, -1e-300), mu0))
        assert d.max() <= BOUND


# ------------------------------------------------------------ synthetic label maps
class Shapes:
    """A stand-in for a Probe: labels from a function of the unit coordinates."""

    model = "static"  # (no continuous output to watch)

    def __init__(self, fn):
        self.fn, self.count = fn, 0

    def labels(self, target, params):
        u, v = np.asarray(params["x"], float), np.asarray(params["y"], float)
        self.count += u.size
        return np.asarray(self.fn(u, v), np.int8)


UX, UY = Axis("x", 0.0, 1.0), Axis("y", 0.0, 1.0)


def test_a_small_island_is_found_and_closed():
    c0, r = (0.41, 0.37), 0.03  # its diameter holds a square of side 1/32: guaranteed seen
    tr = trace_slice(Shapes(lambda u, v: np.hypot(u - c0[0], v - c0[1]) < r), Target(), UX, UY,
                     resolution=1 / 32)
    (c,) = tr.curves
    assert c.closed and (c.below, c.above) == (0, 1)
    assert np.abs(np.hypot(c.u - c0[0], c.v - c0[1]) - r).max() <= BOUND
    # the lower label (outside) on the right: counter-clockwise around the island
    area = 0.5 * np.sum(c.u[:-1] * c.v[1:] - c.u[1:] * c.v[:-1])
    assert area > 0 and abs(area - math.pi * r * r) < 1e-3 * r


def test_three_regimes_meet_at_one_point_located_to_tol():
    p = (0.3, 0.6123)

    def sectors(u, v):
        a = np.degrees(np.arctan2(v - p[1], u - p[0])) % 360
        return np.where(a < 100, 0, np.where(a < 230, 1, 2))

    tr = trace_slice(Shapes(sectors), Target(), UX, UY)
    (pt,) = tr.points
    assert pt.labels == (0, 1, 2) and math.hypot(pt.u - p[0], pt.v - p[1]) <= BOUND
    assert sorted((c.below, c.above) for c in tr.curves) == [(0, 1), (0, 2), (1, 2)]
    for c in tr.curves:  # each runs from the slice's edge to the point
        ends = [(c.u[0], c.v[0]), (c.u[-1], c.v[-1])]
        assert any(math.hypot(a - p[0], b - p[1]) <= BOUND for a, b in ends)
        assert any(min(a, b, 1 - a, 1 - b) == 0.0 for a, b in ends)


def test_two_crossing_curves_give_a_four_regime_point():
    def quadrants(u, v):
        return 2 * (v > 0.45 + 0.3 * (u - 0.55)) + (v > 0.45 - 2.0 * (u - 0.55))

    tr = trace_slice(Shapes(quadrants), Target(), UX, UY)
    (pt,) = tr.points
    assert pt.labels == (0, 1, 2, 3) and math.hypot(pt.u - 0.55, pt.v - 0.45) <= BOUND
    assert len(tr.curves) == 4


def test_a_curve_tangent_to_a_grid_line():
    # the circle touches a node line of the lattice (the default 64 x 8 fine lines)
    r, line = 0.1, float(lattice_coordinates(64, 8)[256])
    tr = trace_slice(Shapes(lambda u, v: np.hypot(u - 0.5123, v - line - r) <= r), Target(), UX, UY)
    (c,) = tr.curves
    assert c.closed and np.abs(np.hypot(c.u - 0.5123, c.v - line - r) - r).max() <= BOUND
    assert c.v.min() >= line - BOUND


def test_sprag_curve_meets_beta_zero_in_one_point_of_five_regimes():
    # Fig. 5's eps-beta plane at sigma = 0.05: Cases I-V meet where the sprag curve
    # (Eq. 16) crosses beta = 0; a symmetric beta span puts beta = 0 mid-slice
    for beta_span in ((-2.0, 2.0), (-2.0, 1.7)):
        x, y = Axis("eps", -3.0, 1.0), Axis("beta", *beta_span)
        tr = trace_slice(Probe("1d", {"mu0": 0.7, "sigma": 0.05}), Target(), x, y)
        (pt,) = tr.points
        assert pt.labels == (0, 1, 2, 3, 4)
        eps_high = B.sprag_eps_1dof(0.05, 0.7)[1]
        assert abs(pt.u - x.unit(eps_high)) <= BOUND and abs(pt.v - y.unit(0.0)) <= BOUND
        assert sorted((c.below, c.above) for c in tr.curves) == [(0, 1), (0, 2), (1, 4), (2, 3), (3, 4)]


def test_a_curve_through_the_edges_and_one_edge_crossed_twice():
    # a band between two parabolas, thinner than a fine cell near its ends: one edge of
    # the lattice sees a third label between two others (0 -> 2 -> 1 along v)
    def band(u, v):
        return np.where(v < 0.3 + 0.2 * u * u, 0, np.where(v < 0.3 + 0.2 * u * u + 1e-3, 2, 1))

    tr = trace_slice(Shapes(band), Target(), UX, UY, resolution=1 / 16, refine=1)
    pairs = sorted((c.below, c.above) for c in tr.curves)
    assert pairs == [(0, 2), (1, 2)]
    for c in tr.curves:
        assert not c.closed and c.u[0] in (0.0, 1.0) and c.u[-1] in (0.0, 1.0)
        off = 1e-3 if c.below == 1 else 0.0
        assert np.abs(c.v - (0.3 + 0.2 * c.u ** 2 + off)).max() <= 2 * BOUND


def test_bisection_places_each_crossing_within_half_the_tolerance():
    edges = np.array([0.123456789012345, 0.5, 0.987654321])

    def labels_at(seg, t):
        return np.where(t < edges[seg], 0, 1 + (seg == 2) * (t > 0.99)).astype(np.int8)

    cr = bisect_segments(labels_at, np.zeros(3, np.int8), np.array([1, 1, 2], np.int8), 1.0, 1e-12)
    assert cr.segment.tolist() == [0, 1, 2, 2]
    assert np.abs(cr.t - np.r_[edges, 0.99]).max() <= 0.5e-12
    assert cr.before.tolist() == [0, 0, 0, 1] and cr.after.tolist() == [1, 1, 1, 2]


# -------------------------------------------------------------------- invariance
def _traced(options, **scene):
    sc = build_scene(model="2d", eps="-4:6:2", sigma="log:0.01:10:2", beta="-0.5,0.5", gamma=1.0,
                     max_points=None, **scene)
    run = check_boundaries(sc, "eps", "sigma", ["growth_rate=0.05"], 1e-12, 1 / 16, 2)
    return boundaries_dataset(trace_scene(run, 1e-12, options), 1e-12, "test")


def _same(a, b):
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        x, y = a[name].values, b[name].values
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert (x.tolist() == y.tolist()) if x.dtype == object else x.tobytes() == y.tobytes(), name


def test_bit_identical_over_workers_and_task_sizes():
    one = _traced(RunOptions(workers=1))
    _same(one, _traced(RunOptions(workers=2, chunk_points=97)))
    _same(one, _traced(RunOptions(workers=3, chunk_points=5000)))
    assert one.sizes["curve"] >= 4


def test_bit_identical_on_the_distributed_scheduler():
    distributed = pytest.importorskip("distributed")
    reference = _traced(RunOptions(workers=2))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None,
                                  scheduler_kwargs=NO_DASHBOARD_PORT) as cluster:
        remote = _traced(RunOptions(scheduler=cluster.scheduler_address, chunk_points=4096))
    _same(reference, remote)


class Smooth(Shapes):
    """A stand-in Probe with one continuous output, ``growth_rate`` = fn(u, v)."""

    model = "smooth"

    def evaluate(self, outputs, params):
        u, v = np.asarray(params["x"], float), np.asarray(params["y"], float)
        self.count += u.size
        return {"growth_rate": self.fn(u, v)}

    def labels(self, target, params):
        return target.labels(self.evaluate(target.outputs, params))


def test_a_level_island_between_the_coarse_nodes_is_found():
    # a maximum just above the level: its island (radius 0.005) holds no coarse node, but
    # the corner values come near the level, so the cell is refined and the island traced
    c = lattice_coordinates(65, 8)[::8]
    a, b = 0.5 * (c[30] + c[31]), 0.5 * (c[40] + c[41])

    def bump(u, v):
        return 0.05 + 5e-5 - 2.0 * ((u - a) ** 2 + (v - b) ** 2)

    tr = trace_slice(Smooth(bump), Target("growth_rate", 0.05), UX, UY)
    (curve,) = tr.curves
    assert curve.closed and (curve.below, curve.above) == (0, 2)
    assert np.abs(np.hypot(curve.u - a, curve.v - b) - 0.005).max() <= BOUND
    assert tr.fine_cells < 40 * 64  # the cells around the maximum only


def test_a_plane_far_from_the_level_refines_nothing():
    tr = trace_slice(Smooth(lambda u, v: 0.3 + 0.1 * u - 0.2 * v), Target("growth_rate", 0.05), UX, UY)
    assert tr.curves == [] and tr.flags == [] and tr.fine_cells == 0


# ------------------------------------------------------------------ structural damping
def test_the_damping_that_holds_a_slope_over_eps_to_1e12():
    # a slice with a damper axis: eps x zeta_x at beta = -0.3 (1-DOF); the stability
    # boundary is zeta_x = -beta (1 + delta)/(2 (1 + eps delta)) (critical_zeta_x_1dof)
    x, y = Axis("eps", -0.5, 1.5), Axis("zeta_x", 1e-3, 10.0, log=True)
    tr = trace_slice(Probe("1d", {"mu0": 0.7, "beta": -0.3, "sigma": 0.3}), Target(), x, y)
    stab = {2: 1, 3: 1, 1: -1, 4: -1}
    flips = [c for c in tr.curves if stab[c.below] != stab[c.above]]
    assert flips
    for c in flips:
        d = curve_distance(c, x, y, lambda e: B.critical_zeta_x_1dof(e, 0.3, 0.7, -0.3))
        assert d.max() <= BOUND, d.max()


def _pad_growth(theta_deg, zeta_x, beta=-0.05, zeta_y=0.02, mu0=0.5, sigma=0.5, gamma=2.0):
    """max Re(lambda) [1/tau] of the 2-DOF pad, from numpy's eigen-solve of the dimensional
    Jacobian of Eqs. 24-25 with dampers (m = k2 = L = 1, so C_mu = beta, c = 2 zeta),
    written out here: independent of the atlas's kernels and of the tracer."""
    t = np.radians(theta_deg)
    c, s = np.cos(t), np.sin(t)
    k = 1.0 / sigma
    K, P, Q, kc = k * c * c + 1.0, k * s * c, k * s * s + gamma * k, gamma * k
    det = K * Q - P * (P + mu0 * kc)
    n0 = -kc * (-K / det)  # y0 of [[K, P + mu0 kc], [P, Q]] (x0, y0) = (0, -1)
    jac = np.zeros(np.broadcast(t, zeta_x).shape + (4, 4))
    jac[..., 0, 1] = jac[..., 2, 3] = 1.0
    jac[..., 1, 0], jac[..., 1, 1], jac[..., 1, 2] = -K, -beta * n0 - 2.0 * zeta_x, -mu0 * kc - P
    jac[..., 3, 0], jac[..., 3, 2], jac[..., 3, 3] = -P, -Q, -2.0 * zeta_y
    return np.linalg.eigvals(jac).real.max(axis=-1)


def _pad_critical_zeta_x(theta_deg):
    """The zeta_x at which the pad turns stable (beta -0.05, zeta_y 0.02), at each theta:
    the first sign change on a log grid 1e-3 ... 1, then 64 bisections (all thetas at once)."""
    th = np.atleast_1d(np.asarray(theta_deg, float))[:, None]
    grid = np.geomspace(1e-3, 1.0, 241)[None, :]
    g = _pad_growth(th, grid)
    i = np.argmax((g[:, :-1] > 0) & (g[:, 1:] <= 0), axis=1)
    lo, hi = grid[0, i], grid[0, i + 1]
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        up = _pad_growth(th[:, 0], mid) > 0
        lo, hi = np.where(up, mid, lo), np.where(up, hi, mid)
    return 0.5 * (lo + hi)


def test_the_damping_that_holds_the_pads_slope_over_theta_to_1e12():
    # a 2-DOF slice with a damper axis: theta x zeta_x at beta = -0.05, zeta_y = 0.02 (the
    # designer's pad); the stability boundary against an independent root find in zeta_x
    x, y = Axis("theta", 10.0, 80.0), Axis("zeta_x", 1e-3, 1.0, log=True)
    fixed = {"mu0": 0.5, "sigma": 0.5, "gamma": 2.0, "beta": -0.05, "zeta_y": 0.02}
    tr = trace_slice(Probe("2d", fixed), Target(), x, y, resolution=1 / 32)
    stab = {2: 1, 3: 1, 1: -1, 4: -1}
    flips = [c for c in tr.curves if stab[c.below] != stab[c.above]]
    assert flips and sum(c.u.size for c in flips) >= 10
    assert _pad_critical_zeta_x(20.0)[0] == pytest.approx(0.020794432139973652, rel=1e-12)  # critical --along zeta_x
    for c in flips:
        d = curve_distance(c, x, y, _pad_critical_zeta_x)
        assert d.max() <= BOUND, d.max()


def test_the_critical_slope_over_theta_with_equal_dampers_to_1e12():
    # theta x beta at zeta_x = zeta_y = 0.02 (the designer's pad, fig20's panel a): every
    # stability boundary against the Hurwitz cubic's roots at the nodes' theta
    x, y = Axis("theta", 10.0, 80.0), Axis("beta", -0.2, 0.1)
    fixed = {"mu0": 0.5, "sigma": 0.5, "gamma": 2.0, "zeta_x": 0.02, "zeta_y": 0.02}
    tr = trace_slice(Probe("2d", fixed), Target(), x, y, resolution=1 / 32)
    stab = {2: 1, 3: 1, 1: -1, 4: -1}
    flips = [c for c in tr.curves if stab[c.below] != stab[c.above]]
    assert flips

    def beta_c(theta):  # the one root inside the slice's beta range
        return np.array([[b for b in B.critical_betas_2dof(t, 0.5, 0.5, 2.0, 0.02, 0.02) if -0.2 < b < 0.1][0]
                         for t in np.atleast_1d(theta)])

    for c in flips:
        d = curve_distance(c, x, y, beta_c)
        assert d.max() <= BOUND, d.max()
