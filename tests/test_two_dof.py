"""2-DOF model: roots against the dimensional eigen-solve, exact labels, paper statements."""

from __future__ import annotations

import math

import numpy as np
import pytest
from dimensional import (
    root_set_distance,
    atlas_coordinates,
    dimensionless_eigenvalues,
    normal_force_ratio,
    random_parameters,
)

from sprag_atlas.models import evaluate_grid, evaluate_points, exact, point
from sprag_atlas.models import regimes as R
from sprag_atlas.models.geometry import GEOMETRY_EPS, GEOMETRY_THETA

FULL = ("regime", "growth_rate", "frequency", "eigenvalues", "normal_force_ratio")


@pytest.mark.parametrize("geometry", ["eps", "theta"])
@pytest.mark.parametrize("damped", [False, True])
def test_roots_match_dimensional_eigen_solve(geometry, damped):
    rng = np.random.default_rng(99 + damped)
    checked = 0
    for _ in range(300):
        p = random_parameters(rng, with_kc=True)
        if not damped:
            p["c_mu"] = 0.0
        eps, mu0, sigma, beta, gamma, theta = atlas_coordinates(p)
        geo = {"eps": eps} if geometry == "eps" else {"theta": theta}
        r = evaluate_points("2d", FULL, mu0=mu0, sigma=sigma, beta=beta, gamma=gamma, **geo)
        e2 = 1 + eps * math.cos(p["theta"]) ** 2 / sigma + math.sin(p["theta"]) ** 2 / gamma
        if e2 <= 1e-6:
            assert r["regime"][()] == R.NO_STEADY_SLIDING
            continue
        if r["ill_conditioned"][()]:
            continue
        ref = dimensionless_eigenvalues("2d", p)
        got = r["eig_real"] + 1j * r["eig_imag"]
        assert root_set_distance(got, ref) < 1e-8
        assert r["normal_force_ratio"][()] == pytest.approx(normal_force_ratio("2d", p), rel=1e-9)
        checked += 1
    assert checked > 150


def test_labels_follow_the_eigenvalues():
    rng = np.random.default_rng(5)
    n = 3000
    eps = rng.uniform(-3, 1.5, n)
    sigma = 10 ** rng.uniform(-2, 1, n)
    gamma = 10 ** rng.uniform(-1, 1, n)
    beta = rng.choice([0.0, 1.0, -1.0], n) * 10 ** rng.uniform(-2, 0.5, n)
    r = evaluate_points("2d", FULL, eps=eps, mu0=0.7, sigma=sigma, beta=beta, gamma=gamma)
    lam = r["eig_real"] + 1j * r["eig_imag"]
    for i in range(n):
        code = r["regime"][i]
        if code == R.NO_STEADY_SLIDING:
            assert np.isnan(lam[i]).all()
            continue
        lead = lam[i, 0]
        assert lead.real == lam[i].real.max()
        if code == R.MARGINAL:
            assert abs(lead.real) <= 1e-12 * abs(lead)
        elif code in (R.SOURCE, R.SINK):
            assert lead.imag == 0 and (lead.real > 0) == (code == R.SOURCE)
        else:
            assert lead.imag != 0 and (lead.real > 0) == (code == R.SPIRAL_OUT)


def test_beta_zero_cases_follow_eqs_47_to_52():
    eps = np.linspace(-2, 1.5, 71)
    sigma = np.geomspace(0.01, 3, 53)
    r = evaluate_grid("2d", [("eps", eps), ("sigma", sigma)],
                      {"mu0": 0.7, "beta": 0.0, "gamma": 1.0}, FULL)
    e, s = np.meshgrid(eps, sigma, indexing="ij")
    c2 = 0.49 / (0.49 + (1 - e) ** 2)
    s2 = 1 - c2
    delta = c2 / s
    sprag = 1 + e * delta + s2 / 1.0
    disc = (1 + 1.0 - s) ** 2 + 4 * s * (s - 1.0 * e) * delta
    clear = (np.abs(sprag) > 1e-9) & (np.abs(disc) > 1e-9)
    want = np.where(sprag <= 0, R.NO_STEADY_SLIDING, np.where(disc < 0, R.SPIRAL_OUT, R.MARGINAL))
    assert (r["regime"][clear] == want[clear]).all()
    assert {R.NO_STEADY_SLIDING, R.SPIRAL_OUT, R.MARGINAL} <= set(np.unique(r["regime"]))
    marginal = r["regime"] == R.MARGINAL
    assert (r["eig_real"][marginal] == 0.0).all()


def test_mode_coupling_needs_positive_eps():
    # Sec. 3.2: mode coupling only where sigma - gamma*eps < 0, hence eps > 0
    rng = np.random.default_rng(1)
    eps = rng.uniform(-3, 2, 5000)
    sigma = 10 ** rng.uniform(-2, 1, 5000)
    gamma = 10 ** rng.uniform(-1, 1, 5000)
    r = evaluate_points("2d", ["regime"], eps=eps, mu0=0.7, sigma=sigma, beta=0.0, gamma=gamma)
    coupled = r["regime"] == R.SPIRAL_OUT
    assert coupled.any()
    assert (eps[coupled] > 0).all() and (sigma[coupled] < gamma[coupled] * eps[coupled]).all()


def test_damping_with_negative_coupling_destabilises():
    # beta > 0 and K12*K21 < 0 fails Routh-Hurwitz (a3 a2 a1 - a1^2 - a3^2 a0 = b^2 K12 K21)
    r = point("2d", theta=150.0, mu0=0.7, sigma=1.0, beta=0.5, gamma=1.0)
    sc = math.sin(math.radians(150)) * math.cos(math.radians(150))
    assert sc * (sc + 0.7) < 0
    assert r["regime"] == "spiral_out" and r["growth_rate"] > 0


def test_sprag_curve_tends_to_1dof_as_gamma_grows():
    # Eq. 35 -> Eq. 16 as gamma -> infinity
    eps = np.linspace(-3, -0.01, 300)
    sigma = np.geomspace(1e-3, 2, 300)
    one = evaluate_grid("1d", [("eps", eps), ("sigma", sigma)], {"mu0": 0.7, "beta": 0.0})
    two = evaluate_grid("2d", [("eps", eps), ("sigma", sigma)], {"mu0": 0.7, "beta": 0.0, "gamma": 1e9})
    nss1 = one["regime"] == R.NO_STEADY_SLIDING
    nss2 = two["regime"] == R.NO_STEADY_SLIDING
    assert (nss1 != nss2).mean() < 1e-3
    smaller = evaluate_grid("2d", [("eps", eps), ("sigma", sigma)], {"mu0": 0.7, "beta": 0.0, "gamma": 0.3})
    # a softer contact needs less lateral stiffness for spragging: fewer no-sliding cells
    assert (smaller["regime"] == R.NO_STEADY_SLIDING).sum() < nss2.sum()


def test_labels_match_exact_reference_at_random():
    rng = np.random.default_rng(12)
    for _ in range(150):
        eps = float(rng.uniform(-2, 1.5))
        sigma = float(10 ** rng.uniform(-2, 1))
        gamma = float(10 ** rng.uniform(-1, 1))
        beta = float(rng.choice([0.0, 1.0, -1.0]) * 10 ** rng.uniform(-2, 0.5))
        got = evaluate_points("2d", ["regime"], eps=eps, mu0=0.7, sigma=sigma, beta=beta, gamma=gamma)
        assert got["regime"][()] == exact.regime_2d(GEOMETRY_EPS, eps, 0.7, sigma, beta, gamma)
        th = float(rng.uniform(1, 179))
        got = evaluate_points("2d", ["regime"], theta=th, mu0=0.7, sigma=sigma, beta=beta, gamma=gamma)
        assert got["regime"][()] == exact.regime_2d(GEOMETRY_THETA, th, 0.7, sigma, beta, gamma)


def test_regime_only_matches_full():
    rng = np.random.default_rng(8)
    n = 20000
    kw = dict(eps=rng.uniform(-3, 1.5, n), mu0=0.7, sigma=10 ** rng.uniform(-2, 1, n),
              beta=rng.uniform(-2, 2, n), gamma=10 ** rng.uniform(-1, 1, n))
    a = evaluate_points("2d", ["regime"], **kw)
    b = evaluate_points("2d", FULL, **kw)
    assert (a["regime"] == b["regime"]).all()


def test_certified_real_root_count_matches_the_roots():
    # the discriminant-based count (Delta as a cubic in b^2) against 50-digit roots of
    # the same quartic; -1 (undecided) is allowed, a wrong count is not
    import mpmath
    from numba import njit

    from sprag_atlas.models.two_dof import real_root_count

    count = njit(lambda b, a2, k, a0: real_root_count(b, a2, k, a0, 0.0))
    rng = np.random.default_rng(21)
    decided = 0
    for _ in range(400):
        b = float(rng.normal() * 10 ** rng.uniform(-2, 1.5))
        a2 = float(10 ** rng.uniform(-1, 2))
        k = float(rng.uniform(0.01, 1.0) * a2)
        a0 = float(10 ** rng.uniform(-2, 2))
        n = count(b, a2, k, a0)
        if n < 0:
            continue
        with mpmath.workdps(50):
            roots = mpmath.polyroots([a0, b * k, a2, b, 1], maxsteps=200, extraprec=200, asc=True)
            real = sum(1 for z in roots if abs(mpmath.im(z)) <= mpmath.mpf(10) ** -30 * abs(z))
        assert n == real, (b, a2, k, a0)
        decided += 1
    assert decided > 350


def test_deflated_cubic_test_for_the_rightmost_root():
    # with two real roots and a complex pair, the Hurwitz test of p(r1 + z)/z at the
    # largest real root r1 against 50-digit roots; 0 (undecided) is allowed
    import mpmath
    from numba import njit

    from sprag_atlas.models.two_dof import leading_root_real_two_real, real_root_count

    count = njit(lambda b, a2, k, a0: real_root_count(b, a2, k, a0, 0.0))
    rng = np.random.default_rng(33)
    decided = {1: 0, -1: 0}
    for _ in range(3000):
        b = float(rng.choice([-1, 1]) * 10 ** rng.uniform(-1, 1.5))
        a2 = float(10 ** rng.uniform(-1, 2))
        k = float(rng.uniform(0.01, 1.0) * a2)
        a0 = float(10 ** rng.uniform(-2, 2))
        if count(b, a2, k, a0) != 2:
            continue
        lr = leading_root_real_two_real(b, a2, b * k, a0, 0.0)
        if lr == 0:
            continue
        with mpmath.workdps(50):
            roots = mpmath.polyroots([a0, b * k, a2, b, 1], maxsteps=200, extraprec=200, asc=True)
            lead = max(roots, key=lambda z: mpmath.re(z))
            real = abs(mpmath.im(lead)) <= mpmath.mpf(10) ** -30 * abs(lead)
        assert (lr == 1) == real, (b, a2, k, a0)
        decided[lr] += 1
    assert decided[1] > 20 and decided[-1] > 20, decided
