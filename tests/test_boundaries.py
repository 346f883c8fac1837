"""Closed-form boundaries against brute-force grids and the paper's stated values.

The brute-force side never uses the closed forms: it builds the dimensional stiffness
and damping of the equations of motion (Eqs. 5-8 for 1-DOF, Eqs. 24-25 for 2-DOF, with
m = k = L = 1, k2 = σ, kc = γ) and asks numpy for eigenvalues and the steady state.
A curve agrees with a grid when every change of the criterion between neighbouring
grid points is bracketed by a curve point, and every curve point inside the grid sits
in a cell where the criterion changes.
"""

import numpy as np
import pytest

from sprag_atlas.models import boundaries as b

MU0 = 0.7  # the paper's example friction coefficient (Figs. 5-12)


# ---------------------------------------------------------------- brute force helpers
def _angles(eps, mu0=MU0):
    theta = np.radians(b.theta_from_eps(eps, mu0))
    return np.sin(theta), np.cos(theta)


def _one_dof_stiffness_damping(eps, sigma, beta, mu0=MU0):
    """Eq. 8 linearised about x0 (Eq. 11) with m = k = L = 1, k2 = σ, C_μ = β√σ.

    Time is in units of √(m/k2) as in Eq. 10, so both are divided by k2 = σ.
    """
    s, c = _angles(eps, mu0)
    k_eff = c**2 * (1.0 - mu0 * s / c) + sigma  # k cos²θ (1 − μ0 tanθ) + k2
    x0 = mu0 / k_eff  # Eq. 11
    c_mu = beta * np.sqrt(sigma)
    damping = c_mu * 1.0 + c_mu * c * s * x0  # C_μ L + C_μ k cosθ sinθ x0 (Eq. 8)
    return k_eff / sigma, damping / np.sqrt(sigma)


def _one_dof_eigs(eps, sigma, beta, mu0=MU0):
    k_eff, damp = _one_dof_stiffness_damping(eps, sigma, beta, mu0)
    a = np.zeros(np.broadcast(k_eff, damp).shape + (2, 2))
    a[..., 0, 1] = 1.0
    a[..., 1, 0] = -k_eff
    a[..., 1, 1] = -damp
    return np.linalg.eigvals(a)


def _two_dof_matrices(eps, sigma, gamma, mu0=MU0):
    """Stiffness of Eqs. 24-25 (m = k = 1, k2 = σ, kc = γ), friction μ0 at steady state."""
    s, c = _angles(eps, mu0)
    shape = np.broadcast(s, sigma, gamma).shape
    k = np.zeros(shape + (2, 2))
    k[..., 0, 0] = c**2 + sigma
    k[..., 0, 1] = s * c + mu0 * gamma
    k[..., 1, 0] = s * c
    k[..., 1, 1] = s**2 + gamma
    return k


def _two_dof_no_steady_sliding(eps, sigma, gamma, mu0=MU0):
    """N = −kc y0 ≤ 0 from the static solve of Eqs. 24-25 with L = 1 (Eq. 36)."""
    k = _two_dof_matrices(eps, sigma, gamma, mu0)
    rhs = np.zeros(k.shape[:-1] + (1,))
    rhs[..., 1, 0] = -1.0
    y0 = np.linalg.solve(k, rhs)[..., 1, 0]
    return -gamma * y0 <= 0.0


def _two_dof_flutter(eps, sigma, gamma, mu0=MU0):
    """β = 0: λ² = −eig(K); complex eig(K) is mode-coupling flutter (Case III_2D)."""
    w = np.linalg.eigvals(_two_dof_matrices(eps, sigma, gamma, mu0))
    return np.any(np.imag(w) != 0.0, axis=-1)


def _assert_curve_matches_columns(y_grid, flags, curve_y):
    """``flags[i, j]`` on rows ``y_grid[i]``; ``curve_y[j, m]`` the curve's y values in column j.

    Each flag change between rows i and i+1 must have a curve value in [y_i, y_{i+1}],
    and each curve value inside the grid must fall in a cell where the flag changes.
    """
    curve_y = np.asarray(curve_y, dtype=float)
    if curve_y.ndim == 1:
        curve_y = curve_y[:, None]
    changes = 0
    for j in range(flags.shape[1]):
        ys = curve_y[j][np.isfinite(curve_y[j])]
        for i in np.flatnonzero(flags[1:, j] != flags[:-1, j]):
            lo, hi = y_grid[i], y_grid[i + 1]
            assert np.any((ys >= lo) & (ys <= hi)), (j, lo, hi, ys)
            changes += 1
        for y in ys[(ys > y_grid[0]) & (ys < y_grid[-1])]:
            i = np.searchsorted(y_grid, y) - 1
            assert flags[i, j] != flags[i + 1, j], (j, y)
    assert changes > 0  # the grid must actually see the boundary


# ---------------------------------------------------------------- parameter mapping
def test_theta_eps_round_trip():
    theta = np.array([1.0, 30.0, 55.0, 89.0, 91.0, 135.0, 179.0])
    np.testing.assert_allclose(b.theta_from_eps(b.eps_from_theta(theta, MU0), MU0), theta, rtol=1e-12)
    # ε < 1 is θ < 90°, ε > 1 is θ > 90° (Eq. 12 with μ0 > 0)
    assert np.all((b.eps_from_theta(theta, MU0) < 1.0) == (theta < 90.0))


def test_eps_theta_conversion_keeps_its_accuracy_next_to_90_degrees():
    """The curves convert through models.geometry (reduction in degrees): within 1e-9
    deg of 90 a plain tan(radians(theta)) is off by ~1e-7 relative (cos(pi/2) = 6e-17);
    the reference is 50-digit mpmath."""
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 50
    theta = np.array([90.0 - 1e-9, 90.0 - 1e-12, 90.0 + 1e-10, 89.9999])
    rad = [mpmath.mpf(t) * mpmath.pi / 180 for t in theta]
    eps_ref = np.array([float(1 - mpmath.mpf(MU0) * mpmath.tan(r)) for r in rad])
    np.testing.assert_allclose(b.eps_from_theta(theta, MU0), eps_ref, rtol=1e-13)
    sigma_ref = np.array([float(mpmath.cos(r) * (mpmath.mpf(MU0) * mpmath.sin(r) - mpmath.cos(r))) for r in rad])
    ok = sigma_ref > 0
    np.testing.assert_allclose(b.sprag_sigma_1dof_theta(theta, MU0)[ok], sigma_ref[ok], rtol=1e-13)
    assert np.isnan(b.sprag_sigma_1dof_theta(theta, MU0)[~ok]).all()


# ---------------------------------------------------------------- static model
def test_static_sprag_curve_against_grid():
    mu = np.linspace(0.05, 2.0, 60)
    theta = np.linspace(1.0, 89.5, 400)
    no_sliding = (1.0 - mu[None, :] * np.tan(np.radians(theta[:, None]))) <= 0.0  # Eq. 1
    _assert_curve_matches_columns(theta, no_sliding, b.static_sprag_theta(mu))


def test_static_sprag_angle_decreases_with_friction():
    # Sec. 3.1: "the inclined angle required for the no steady-sliding decreases as the
    # friction coefficient increases (Fig. 4)"
    assert np.all(np.diff(b.static_sprag_theta(np.linspace(0.1, 3.0, 50))) < 0.0)
    assert b.static_sprag_theta(1.0) == pytest.approx(45.0)  # tan 45° = 1


# ---------------------------------------------------------------- 1-DOF sprag curve
def test_one_dof_sprag_curve_against_grid():
    eps = np.linspace(-6.0, 0.5, 53)
    sigma = np.linspace(0.001, 0.15, 300)
    k_eff, _ = _one_dof_stiffness_damping(eps[None, :], sigma[:, None], 1.0)
    _assert_curve_matches_columns(sigma, k_eff <= 0.0, b.sprag_sigma_1dof(eps, MU0))


def test_sprag_eps_solves_the_sprag_curve_against_grid():
    sigma = np.linspace(0.002, 0.2, 40)
    eps = np.linspace(-30.0, 0.5, 3000)
    k_eff, _ = _one_dof_stiffness_damping(eps[:, None], sigma[None, :], 1.0)
    low, high = b.sprag_eps_1dof(sigma, MU0)
    _assert_curve_matches_columns(eps, k_eff <= 0.0, np.stack([low, high], axis=1))
    ok = np.isfinite(high)
    np.testing.assert_allclose(b.sprag_sigma_1dof(high[ok], MU0), sigma[ok], rtol=1e-10)
    np.testing.assert_allclose(b.sprag_sigma_1dof(low[ok], MU0), sigma[ok], rtol=1e-10)


def test_one_dof_sprag_curve_in_theta_matches_eps_form():
    theta = np.linspace(56.0, 89.0, 30)
    np.testing.assert_allclose(
        b.sprag_sigma_1dof_theta(theta, MU0),
        b.sprag_sigma_1dof(b.eps_from_theta(theta, MU0), MU0),
        rtol=1e-10,
    )


def test_critical_sigma_is_the_curve_maximum():
    eps = np.linspace(-20.0, -1e-6, 200001)
    curve = b.sprag_sigma_1dof(eps, MU0)
    assert np.nanmax(curve) == pytest.approx(b.critical_sigma_1dof(MU0), rel=1e-9)
    assert eps[np.nanargmax(curve)] == pytest.approx(b.critical_eps_1dof(MU0), abs=2e-4)
    # analytic value (√(1 + 0.49) − 1)/2, derived in the docstring
    assert b.critical_sigma_1dof(MU0) == pytest.approx(0.110327780786685, rel=1e-12)


def test_sprag_angles_tend_to_55_and_90_degrees():
    # Sec. 3.1: "In this example of μ0 = 0.7, as σ goes to zero, the sprag angles are
    # approximately 55° and 90°"
    theta1, theta2 = b.sprag_angles_1dof(1e-9, MU0)
    assert theta1 == pytest.approx(55.0, abs=0.05)
    assert theta2 == pytest.approx(90.0, abs=1e-3)
    # between them no steady sliding; at the angles the sprag condition holds
    sigma = 0.05
    t1, t2 = b.sprag_angles_1dof(sigma, MU0)
    for t in (t1, t2):
        assert b.sprag_sigma_1dof_theta(t, MU0) == pytest.approx(sigma, rel=1e-10)
    inside = np.linspace(t1, t2, 9)[1:-1]
    k_eff, _ = _one_dof_stiffness_damping(b.eps_from_theta(inside, MU0), sigma, 1.0)
    assert np.all(k_eff < 0.0)
    # no sprag angle above σ_c (Fig. 6: "for σ < σ_c the sprag condition can be met")
    assert np.all(np.isnan(b.sprag_angles_1dof(b.critical_sigma_1dof(MU0) * 1.01, MU0)))


# ---------------------------------------------------------------- 1-DOF Im λ = 0
@pytest.mark.parametrize("beta", [-0.5, -1.0, -1.5, -2.0])
def test_real_complex_curve_satisfies_the_criterion(beta):
    eps, sigma = b.real_complex_curve_1dof(beta, MU0)
    assert eps.size > 1000
    cos2 = MU0**2 / (MU0**2 + (1.0 - eps) ** 2)
    delta = cos2 / sigma
    lhs = beta**2 * (1.0 + delta) ** 2
    rhs = 4.0 * (1.0 + eps * delta) ** 3
    np.testing.assert_allclose(lhs, rhs, rtol=1e-8)


@pytest.mark.parametrize("beta", [-0.5, -1.0, -2.0])
def test_real_complex_sigma_against_eigen_grid(beta):
    eps = np.linspace(-4.0, 1.5, 45)
    sigma = np.geomspace(0.005, 3.0, 400)
    lam = _one_dof_eigs(eps[None, :], sigma[:, None], beta)
    # below the sprag curve the stiffness is negative and the roots real as well, so the
    # real/complex flag changes only on the Im λ = 0 curve
    real = np.all(np.imag(lam) == 0.0, axis=-1)
    _assert_curve_matches_columns(sigma, real, b.real_complex_sigma_1dof(eps, beta, MU0))


def test_real_complex_parametric_and_per_eps_forms_agree():
    eps, sigma = b.real_complex_curve_1dof(-1.0, MU0)
    pick = (sigma > 1e-3) & (np.abs(eps) < 5.0)
    roots = b.real_complex_sigma_1dof(eps[pick], -1.0, MU0)
    nearest = np.nanmin(np.abs(roots - sigma[pick][:, None]) / sigma[pick][:, None], axis=1)
    assert np.max(nearest) < 1e-6


def test_real_complex_beta_against_eigen_grid():
    sigma = 0.3
    eps = np.linspace(-5.0, 2.0, 40)
    beta = np.linspace(-3.0, 3.0, 301)
    lam = _one_dof_eigs(eps[None, :], sigma, beta[:, None])
    real = np.all(np.imag(lam) == 0.0, axis=-1)
    beta_c = b.real_complex_beta_1dof(eps, sigma, MU0)
    _assert_curve_matches_columns(beta, real, np.stack([-beta_c, beta_c], axis=1))


def test_transition_points_a_b_of_fig8():
    # Fig. 8 (β = −1, σ = 0.3): Im λ reaches 0 at two points A and B, between which the
    # steady sliding is a source (Case II) and outside a spiral-out (Case V)
    eps_ab = b.transition_eps_1dof(0.3, -1.0, MU0)
    assert eps_ab.size == 2
    eps = np.linspace(-6.0, 1.5, 751)
    lam = _one_dof_eigs(eps, 0.3, -1.0)
    real = np.all(np.imag(lam) == 0.0, axis=-1).astype(int)
    change = np.flatnonzero(np.diff(real))
    assert change.size == 2
    for i, e in zip(change, eps_ab):
        assert eps[i] <= e <= eps[i + 1]
    assert np.all(real[(eps > eps_ab[0] + 0.02) & (eps < eps_ab[1] - 0.02)] == 1)
    # and they lie on the ε–β curve at σ = 0.3
    np.testing.assert_allclose(b.real_complex_beta_1dof(eps_ab, 0.3, MU0), 1.0, rtol=1e-9)


# ---------------------------------------------------------------- 2-DOF
@pytest.mark.parametrize("gamma", [0.4, 1.0, 5.0])
def test_two_dof_sprag_curve_against_static_solve(gamma):
    eps = np.linspace(-6.0, 0.5, 40)
    sigma = np.linspace(0.001, 0.15, 300)
    flags = _two_dof_no_steady_sliding(eps[None, :], sigma[:, None], gamma)
    _assert_curve_matches_columns(sigma, flags, b.sprag_sigma_2dof(eps, MU0, gamma))


def test_two_dof_sprag_curve_tends_to_one_dof():
    # Eq. 35: "this sprag condition reduces to that of the single degree-of-freedom
    # model (Eq. (16)) as γ → ∞"; Sec. 3.2: decreasing γ decreases the σ needed to sprag
    eps = np.linspace(-8.0, -0.01, 100)
    one = b.sprag_sigma_1dof(eps, MU0)
    gaps = [np.max(np.abs(b.sprag_sigma_2dof(eps, MU0, g) - one)) for g in (1.0, 10.0, 100.0, 1e4)]
    assert np.all(np.diff(gaps) < 0.0) and gaps[-1] < 1e-4
    assert np.all(b.sprag_sigma_2dof(eps, MU0, 0.4) < b.sprag_sigma_2dof(eps, MU0, 1.0))


@pytest.mark.parametrize("gamma", [0.4, 1.0])
def test_mode_coupling_boundary_against_eigen_grid(gamma):
    eps = np.linspace(-2.0, 8.0, 60)
    sigma = np.linspace(0.01, 3.0, 300)
    flags = _two_dof_flutter(eps[None, :], sigma[:, None], gamma)
    low, high = b.mode_coupling_sigma_2dof(eps, MU0, gamma)
    _assert_curve_matches_columns(sigma, flags, np.stack([low, high], axis=1))


@pytest.mark.parametrize("gamma", [0.4, 1.0, 3.0])
def test_mode_coupling_eps_of_sigma_against_eigen_grid(gamma):
    sigma = np.geomspace(0.01, 5.0, 50)
    eps = np.linspace(-2.0, 10.0, 600)
    flags = _two_dof_flutter(eps[:, None], sigma[None, :], gamma)
    low, high = b.mode_coupling_eps_2dof(sigma, MU0, gamma)
    _assert_curve_matches_columns(eps, flags, np.stack([low, high], axis=1))


def test_mode_coupling_needs_eps_above_one_and_shrinks_with_gamma():
    # Below Eq. 52 the paper needs ε > 0; the sharp condition is ε > 1 (module notes)
    eps = np.linspace(-3.0, 1.0, 80)
    sigma = np.geomspace(1e-3, 10.0, 80)
    for gamma in (0.4, 1.0, 3.0):
        assert not np.any(_two_dof_flutter(eps[None, :], sigma[:, None], gamma))
        assert np.all(np.isnan(b.mode_coupling_sigma_2dof(eps, MU0, gamma)[1]))
    # Sec. 3.2: "When the contact stiffness γ is decreased, the region ... corresponding
    # to the onset of squeal is significantly decreased"
    eps = np.linspace(1.0, 6.0, 2001)
    widths = []
    for gamma in (0.4, 0.7, 1.0):
        low, high = b.mode_coupling_sigma_2dof(eps, MU0, gamma)
        widths.append(np.nansum(high - low) * (eps[1] - eps[0]))
    assert widths[0] < widths[1] < widths[2]


def test_mode_coupling_onset_in_mu_of_fig13():
    # Fig. 13 at θ = 1.8 rad, σ = γ = 1: the eigen-grid over μ flutters above μ*
    theta = np.degrees(1.8)
    mu_star = float(b.mode_coupling_mu_2dof(theta, 1.0, 1.0))
    mu = np.linspace(0.01, 2.5, 500)
    flutter = _two_dof_flutter(b.eps_from_theta(theta, mu), 1.0, 1.0, mu0=mu)
    i = np.flatnonzero(np.diff(flutter.astype(int)))
    assert i.size == 1 and mu[i[0]] <= mu_star <= mu[i[0] + 1]
    assert flutter[-1]
    # by hand from Eqs. 24-25: (K11 − K22)² + 4 K12 K21 = 0 with K11 = 1 + cos²θ,
    # K22 = 1 + sin²θ, K12 = sc + μ, K21 = sc, sc = sin 1.8 cos 1.8 = −0.221260
    assert mu_star == pytest.approx(0.804175 / (4 * 0.221260) + 0.221260, abs=1e-5)
    assert np.isnan(b.mode_coupling_mu_2dof(60.0, 1.0, 1.0))  # none below 90°


# ---------------------------------------------------------------- the package's own grids
# The regime codes from sprag_atlas.models.evaluate_grid (exact criteria) change exactly
# where the closed-form overlays of the atlas figures run.
def _grid(model, axes, fixed):
    from sprag_atlas.models import evaluate_grid

    return evaluate_grid(model, axes, fixed, outputs=("regime",))["regime"]


REAL_OR_NONE = (0, 1, 2)  # no steady sliding, source, sink: both roots real


def test_static_grid_changes_on_the_sprag_curve():
    mu = np.linspace(0.05, 2.0, 40)
    theta = np.linspace(0.5, 179.5, 500)
    regime = _grid("static", [("theta", theta), ("mu0", mu)], {})
    curves = np.stack([b.static_sprag_theta(mu), np.full(mu.size, 90.0)], axis=1)
    _assert_curve_matches_columns(theta, regime == 0, curves)


@pytest.mark.parametrize("beta", [-0.5, -1.0, -2.0])
def test_one_dof_grid_changes_on_the_overlays_of_fig7(beta):
    eps = np.linspace(-4.0, 2.0, 61)
    sigma = np.geomspace(0.005, 3.0, 300)
    regime = _grid("1d", [("sigma", sigma), ("eps", eps)], {"mu0": MU0, "beta": beta})
    _assert_curve_matches_columns(sigma, regime == 0, b.sprag_sigma_1dof(eps, MU0))
    _assert_curve_matches_columns(sigma, np.isin(regime, REAL_OR_NONE), b.real_complex_sigma_1dof(eps, beta, MU0))


def test_one_dof_grid_changes_on_the_overlays_of_fig5():
    sigma = 0.3
    eps = np.linspace(-4.0, 2.0, 41)
    beta = np.linspace(-3.0, 3.0, 301)
    regime = _grid("1d", [("beta", beta), ("eps", eps)], {"mu0": MU0, "sigma": sigma})
    beta_c = b.real_complex_beta_1dof(eps, sigma, MU0)
    _assert_curve_matches_columns(beta, np.isin(regime, REAL_OR_NONE), np.stack([-beta_c, beta_c], axis=1))


@pytest.mark.parametrize("gamma", [0.4, 1.0])
def test_two_dof_grid_changes_on_the_overlays_of_fig10(gamma):
    eps = np.linspace(-4.0, 8.0, 49)
    sigma = np.geomspace(0.005, 5.0, 300)
    regime = _grid("2d", [("sigma", sigma), ("eps", eps)], {"mu0": MU0, "beta": 0.0, "gamma": gamma})
    _assert_curve_matches_columns(sigma, regime == 0, b.sprag_sigma_2dof(eps, MU0, gamma))
    low, high = b.mode_coupling_sigma_2dof(eps, MU0, gamma)
    _assert_curve_matches_columns(sigma, regime == 4, np.stack([low, high], axis=1))


def test_a_thin_flutter_band_survives_at_large_eps_for_soft_contact():
    # the module notes: even at γ = 0.1 < 1/(2μ0) mode coupling exists for large ε
    from sprag_atlas.models import evaluate_grid

    low, high = b.mode_coupling_sigma_2dof(np.array([20.0, 100.0]), MU0, 0.1)
    assert np.all(high - low > 0.0) and np.all(high - low < 0.2)
    mid = 0.5 * (low + high)
    assert np.all(_two_dof_flutter(np.array([20.0, 100.0]), mid, 0.1))
    regime = evaluate_grid("2d", [("eps", np.array([20.0]))], {"sigma": float(mid[0]), "gamma": 0.1,
                                                               "mu0": MU0, "beta": 0.0})["regime"]
    assert regime[0] == 4  # spiral_out (III_2D)
