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


# ----------------------------------------------------------------------------------
# Accuracy where two modes nearly coincide and are weakly coupled (issue 10, part 7)


def mp_dimensional_roots(theta_deg, mu0, sigma, beta, gamma, dps=50):
    """Eigenvalues [per unit tau] of the linearised dimensional 2-DOF equations
    (Eqs. 22-25: m = k = L = 1, k2 = sigma, kc = gamma, C_mu = beta sqrt(m k2)/L),
    in ``dps``-digit arithmetic: equilibrium from the static equations, Jacobian of
    the dimensional field written out, eigenvalues by mpmath's QR.  Independent of
    the package's dimensionless coefficients (the reference of the accuracy tests)."""
    import mpmath

    with mpmath.workdps(dps):
        th = mpmath.mpf(theta_deg) * mpmath.pi / 180
        c, s = mpmath.cos(th), mpmath.sin(th)
        k2, kc, mu = mpmath.mpf(sigma), mpmath.mpf(gamma), mpmath.mpf(mu0)
        c_mu = mpmath.mpf(beta) * mpmath.sqrt(k2)
        stiff = mpmath.matrix([[c * c + k2, s * c + mu * kc], [s * c, s * s + kc]])
        _, y0 = mpmath.lu_solve(stiff, mpmath.matrix([0, -1]))
        jac = mpmath.matrix(4, 4)
        jac[0, 2] = jac[1, 3] = 1
        # m xdd = mu(V - xd) N - (k c^2 + k2) x - k s c y, N = -kc y, mu = mu0 - C_mu xd
        jac[2, 0], jac[2, 1], jac[2, 2] = -(c * c + k2), -(mu * kc + s * c), c_mu * kc * y0
        jac[3, 0], jac[3, 1] = -s * c, -(s * s + kc)
        ev = mpmath.eig(jac, left=False, right=False)
        return [complex(z / mpmath.sqrt(k2)) for z in ev]


def _errors_against_mpmath(theta, mu0, sigma, beta, gamma):
    """Per point: worst relative root error, relative growth-rate error, flag."""
    r = evaluate_points("2d", FULL, theta=theta, mu0=mu0, sigma=sigma, beta=beta, gamma=gamma)
    out = []
    for i in range(theta.size):
        ref = mp_dimensional_roots(theta[i], mu0[i], sigma[i], beta[i], gamma[i])
        got = r["eig_real"][i] + 1j * r["eig_imag"][i]
        lead = max(z.real for z in ref)
        out.append((root_set_distance(ref, got), abs(r["growth_rate"][i] - lead) / abs(lead),
                    r["ill_conditioned"][i], np.sign(r["growth_rate"][i]) == np.sign(lead)))
    return np.array(out)


def _near_degenerate(region, n, rng):
    """Two modes of nearly equal frequency, weakly coupled, with damping."""
    sign = lambda: rng.choice([-1.0, 1.0], n)  # noqa: E731
    mu0 = rng.uniform(0.2, 1.5, n)
    if region == "theta_near_90":
        # K11 = 1 + c2/sigma ~ 1 and K22 = (s2 + gamma)/sigma ~ 1 at sigma ~ 1 + gamma;
        # coupling C ~ cos(theta) mu0 gamma / sigma^2 small
        gamma = 10 ** rng.uniform(-8, -3, n)
        theta = 90 + sign() * 10 ** rng.uniform(-8, -2, n)
        sigma = (1 + gamma) * (1 + sign() * 10 ** rng.uniform(-12, -4, n))
        beta = sign() * 10 ** rng.uniform(-8, -1, n)
    else:
        # K22 ~ gamma/sigma ~ K11 ~ 1 at gamma ~ sigma >> 1; C ~ sin cos mu0/sigma small
        sigma = 10 ** rng.uniform(3, 8, n)
        gamma = sigma * (1 + sign() * 10 ** rng.uniform(-12, -3, n))
        theta = rng.uniform(5, 175, n)
        beta = sign() * 10 ** rng.uniform(-8, -3, n)
    return theta, mu0, sigma, beta, gamma


@pytest.mark.parametrize("region", ["theta_near_90", "stiff_and_equal"])
def test_near_degenerate_weakly_coupled_roots_to_1e12(region):
    # The quartic's coefficients round away a weakly coupled mode's damping (before:
    # roots off by up to 3e-8 relative, growth rates by a factor of 100, every point
    # flagged); the problem itself is well-conditioned in the inputs there.
    rng = np.random.default_rng(2026 if region == "theta_near_90" else 2027)
    err = _errors_against_mpmath(*_near_degenerate(region, 150, rng))
    good = err[:, 2] == 0
    assert good.mean() >= 0.95  # the inputs' condition, not the method's, sets the flag
    assert err[good, 0].max() <= 1e-12, err[good, 0].max()
    # the growth rate, a small real part next to |Im| ~ 1, to 1e-6 relative and of the right sign
    assert err[good, 1].max() <= 1e-6, err[good, 1].max()
    assert err[:, 3].all()


def test_random_roots_to_1e12_against_mpmath():
    rng = np.random.default_rng(31)
    n = 200
    theta = rng.uniform(0.5, 179.5, n)
    mu0 = 10 ** rng.uniform(-1.3, 0.3, n)
    sigma, gamma = 10 ** rng.uniform(-3, 3, (2, n))
    beta = rng.choice([-1.0, 1.0, 0.0], n) * 10 ** rng.uniform(-4, 1, n)
    err = _errors_against_mpmath(theta, mu0, sigma, beta, gamma)
    exists = np.isfinite(err[:, 0])
    good = exists & (err[:, 2] == 0)
    assert good.sum() >= 0.8 * exists.sum()
    assert err[good, 0].max() <= 1e-12


def test_ill_conditioned_is_the_inputs_condition():
    # unflagged: perturbing each input by a relative 1e-9 moves no root by more than
    # 1e3 * 1e-9 relative (references at 50 digits); and the flag does fire where the
    # inputs make the roots sensitive (merging modes at beta = 0, Disc -> 0)
    rng = np.random.default_rng(8)
    n = 40
    theta = rng.uniform(1, 179, n)
    mu0 = rng.uniform(0.2, 1.5, n)
    sigma, gamma = 10 ** rng.uniform(-2, 2, (2, n))
    beta = rng.choice([-1.0, 1.0], n) * 10 ** rng.uniform(-3, 0.5, n)
    r = evaluate_points("2d", FULL, theta=theta, mu0=mu0, sigma=sigma, beta=beta, gamma=gamma)
    checked = 0
    for i in np.flatnonzero((r["ill_conditioned"] == 0) & (r["regime"] != R.NO_STEADY_SLIDING)):
        p = [theta[i], mu0[i], sigma[i], beta[i], gamma[i]]
        base = mp_dimensional_roots(*p)
        for k in range(5):
            q = list(p)
            q[k] = q[k] * (1 + 1e-9)
            assert root_set_distance(base, mp_dimensional_roots(*q)) <= 1e3 * 1e-9 * 2
        checked += 1
    assert checked >= 20
    # at the mode-coupling boundary (Disc = 0 at beta = 0): sqrt-sensitivity -> flagged
    def at(sigma):
        return evaluate_points("2d", FULL, eps=1.2, mu0=0.7, sigma=sigma, beta=0.0, gamma=1.0)

    lo, hi = 0.01, 3.0  # spiral_out (mode coupling) at lo, marginal at hi
    assert at(lo)["regime"][()] == R.SPIRAL_OUT and at(hi)["regime"][()] == R.MARGINAL
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if at(mid)["regime"][()] == R.SPIRAL_OUT else (lo, mid)
    assert at(lo)["ill_conditioned"][()] == 1 and at(hi)["ill_conditioned"][()] == 1
    assert at(0.5 * lo)["ill_conditioned"][()] == 0  # well away from it: not flagged


# ----------------------------------------------------------------------------------
# Exact arbitration never raises (issue 10, part 1: mpmath NoConvergence)


def test_exact_label_at_coefficients_spanning_600_decades():
    # sigma = 1e-300: a2, a0 ~ 1e300; polyroots did not converge (NoConvergence)
    assert exact.regime_2d(GEOMETRY_EPS, 0.0, 0.7, 1e-300, -1.0, 1.0) == R.SOURCE
    assert exact.regime_2d(GEOMETRY_EPS, 0.0, 0.7, 1e-300, 1.0, 1.0) == R.SINK


def test_exact_label_falls_back_to_companion_eigenvalues(monkeypatch):
    import mpmath

    def no_convergence(*args, **kwargs):
        raise mpmath.mp.NoConvergence("forced")

    want = exact.regime_2d(GEOMETRY_EPS, 0.3, 0.7, 0.5, -0.2, 2.0)
    monkeypatch.setattr(mpmath, "polyroots", no_convergence)
    assert exact.regime_2d(GEOMETRY_EPS, 0.3, 0.7, 0.5, -0.2, 2.0) == want
    assert exact.regime_2d(GEOMETRY_EPS, 0.0, 0.7, 1e-300, -1.0, 1.0) == R.SOURCE


def test_modal_factors_keep_the_old_path_where_the_direct_start_fails():
    # two_dof.modal_factors: the modal Newton from modal_start where it converges and is
    # backward stable in the coefficients; elsewhere structured_factors then modal_refine,
    # bit for bit. Where the direct start is kept, its factors are the old path's to
    # rounding (the same fixed point). Over the atlas's usual box and wider, both kinds.
    from sprag_atlas.models import two_dof as T
    from sprag_atlas.models.geometry_kernels import geometry
    from sprag_atlas.models.roots import backward_stable, roots_from_factors

    rng = np.random.default_rng(41)
    kept = fell_back = 0
    worst = 0.0
    for _ in range(3000):
        kind = int(rng.integers(2))
        g = rng.uniform(-3.0, 1.9) if kind == GEOMETRY_EPS else rng.uniform(0.5, 179.5)
        mu0, sigma, gamma = 10 ** rng.uniform(-1.5, 0.5), 10 ** rng.uniform(-4, 4), 10 ** rng.uniform(-4, 4)
        beta = rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-6, 2)
        c2, sc, s2, epsc2, err, _scale = geometry(kind, g, mu0)
        s2v, s2e = T.sprag_quantity_2d(sigma, gamma, c2, s2, epsc2, err)
        if not s2v > s2e:
            continue
        b, a2, a1, a0, k22, _inv = T.coefficients_2d(sigma, beta, gamma, c2, s2, s2v)
        k11 = (sigma + c2) / sigma
        cc = (sc + mu0 * gamma) * sc / (sigma * sigma)
        dk = ((sigma - s2) + (c2 - gamma)) / sigma
        new = T.modal_factors(b, a2, a1, a0, k11, k22, dk, cc)
        old = T.modal_refine(b, k11, k22, dk, cc, a0, *T.structured_factors(b, a2, a1, a0, k11, k22, cc))
        ok, *direct = T.modal_solve(b, k11, k22, dk, cc, a0, *T.modal_start(b, a2, a1, a0, b, 0.0, k11, k22))
        if cc != 0.0 and ok and backward_stable(b, a2, a1, a0, *direct):
            kept += 1
            assert new == tuple(direct)
            zn, zo = roots_from_factors(*new), roots_from_factors(*old)
            worst = max(worst, root_set_distance([complex(*zo[i:i + 2]) for i in range(0, 8, 2)],
                                                 [complex(*zn[i:i + 2]) for i in range(0, 8, 2)]))
        else:
            fell_back += 1
            assert new == old, (kind, g, mu0, sigma, beta, gamma)  # bit for bit
    assert kept > 1000 and fell_back > 0, (kept, fell_back)
    assert worst <= 1e-13, worst  # (2539 kept, 247 fell back; the largest difference 1.9e-15)
