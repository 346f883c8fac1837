"""The damped models (issue 27): roots and labels against eigen-solves of the dimensional
equations with dampers (tests/dimensional.py), exact labels within ulps of the Routh-
Hurwitz boundary, and zeta = 0 giving the undamped models' bits.  The 1-DOF model's own
damped cases are in tests/test_one_dof.py; both models' labels are checked here against
the oracle over >= 10^4 random points (hypothesis)."""

from __future__ import annotations

import math

import dimensional as D
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sprag_atlas.models import evaluate_grid, evaluate_points, exact
from sprag_atlas.models import regimes as R
from sprag_atlas.models.geometry import GEOMETRY_EPS, GEOMETRY_THETA

FULL = ("regime", "stability", "growth_rate", "frequency", "eigenvalues", "normal_force_ratio",
        "damping_ratio")
STABLE = (R.SINK, R.SPIRAL_IN)
UNSTABLE = (R.SOURCE, R.SPIRAL_OUT)
#: the oracle names a label only this far (relative to the largest |root|) from a boundary
MARGIN = 1e-7


def damped_parameters(rng, model, lo=-8.0, hi=3.0, p_zero=0.15):
    """A random dimensional set with dampers c_x, c_y [N s/m]: zeta log-uniform over
    [10^lo, 10^hi], or 0 with probability ``p_zero``."""
    p = D.random_parameters(rng, with_kc=model == "2d")
    w = 2.0 * math.sqrt(p["m"] * p["k2"])
    for name in ("c_x", "c_y") if model == "2d" else ("c_x",):
        p[name] = 0.0 if rng.random() < p_zero else w * 10 ** rng.uniform(lo, hi)
    return p


def atlas_kwargs(model, p, geometry="theta"):
    eps, mu0, sigma, beta, gamma, theta = D.atlas_coordinates(p)
    zx, zy = D.damping_ratios(p)
    kw = {geometry: eps if geometry == "eps" else theta, "mu0": mu0, "sigma": sigma, "beta": beta,
          "zeta_x": zx}
    if model == "2d":
        kw.update(gamma=gamma, zeta_y=zy)
    return kw


def oracle_regime(model, p):
    """The regime from the dimensional eigenvalues, or None within MARGIN of a boundary."""
    nl = D.normal_force_ratio(model, p)
    if not math.isfinite(nl) or abs(nl) > 1e6 or abs(nl) < 1e-6:
        return None
    if nl < 0:
        return R.NO_STEADY_SLIDING
    lam = D.dimensionless_eigenvalues(model, p)
    scale = max(abs(lam))
    lead = lam[0]
    if abs(lead.real) <= MARGIN * scale:
        return None
    rivals = [z for z in lam[1:] if abs(z - np.conj(lead)) > MARGIN * scale]
    if any(abs(z.real - lead.real) <= MARGIN * scale for z in rivals) or 0 < abs(lead.imag) <= MARGIN * scale:
        return None
    if lead.real > 0:
        return R.SOURCE if lead.imag == 0 else R.SPIRAL_OUT
    return R.SINK if lead.imag == 0 else R.SPIRAL_IN


@pytest.mark.parametrize("model", ["1d", "2d"])
@pytest.mark.parametrize("geometry", ["eps", "theta"])
def test_roots_match_a_40_digit_dimensional_eigen_solve_to_1e12(model, geometry):
    # zeta from 1e-8 to 1e3 (and 0): every well-conditioned point to 1e-12 relative
    rng = np.random.default_rng(2027 + (model == "2d") + 2 * (geometry == "eps"))
    checked = 0
    for _ in range(60):
        p = damped_parameters(rng, model)
        r = evaluate_points(model, FULL, **atlas_kwargs(model, p, geometry))
        if r["regime"][()] == R.NO_STEADY_SLIDING or r["ill_conditioned"][()]:
            continue
        ref = D.dimensionless_eigenvalues_mp(model, p)
        got = r["eig_real"] + 1j * r["eig_imag"]
        assert D.root_set_distance(got, ref) < 1e-12, (p, got, ref)
        assert r["normal_force_ratio"][()] == pytest.approx(D.normal_force_ratio(model, p), rel=1e-10)
        checked += 1
    assert checked >= 45


@st.composite
def damped_batches(draw, size=50):
    """``size`` random dimensional sets of one model, dampers 0 or 1e-8 ... 1e3."""
    model = draw(st.sampled_from(["1d", "2d"]))
    seed = draw(st.integers(0, 2**32 - 1))
    lo = draw(st.sampled_from([-8.0, -3.0]))
    hi = draw(st.sampled_from([0.5, 3.0]))
    rng = np.random.default_rng(seed)
    return model, [damped_parameters(rng, model, lo, hi) for _ in range(size)]


@settings(max_examples=220, deadline=None, derandomize=True, database=None)
@given(batch=damped_batches())
def test_no_mislabel_against_the_dimensional_eigen_solve(batch):
    # 220 batches of 50: 11,000 random points, both models, zeta 0 or 1e-8 ... 1e3
    model, sets = batch
    kws = [atlas_kwargs(model, p) for p in sets]
    arrays = {k: np.array([kw[k] for kw in kws]) for k in kws[0]}
    r = evaluate_points(model, ("regime", "growth_rate", "frequency"), **arrays)
    for i, p in enumerate(sets):
        want = oracle_regime(model, p)
        code = int(r["regime"][i])
        if want is not None:
            assert code == want, (model, p, code, want)
        # the labels follow the roots the kernel gives with them
        if code in STABLE:
            assert r["growth_rate"][i] < 0
        elif code in UNSTABLE:
            assert r["growth_rate"][i] > 0
        if code in (R.SINK, R.SOURCE):
            assert r["frequency"][i] == 0


def test_labels_agree_with_exact_arithmetic_at_random():
    rng = np.random.default_rng(31)
    for i in range(160):
        model = ("1d", "2d")[i % 2]
        p = damped_parameters(rng, model, -4.0, 1.0)
        kw = atlas_kwargs(model, p, "eps" if i % 4 < 2 else "theta")
        code = int(evaluate_points(model, ("regime",), **kw)["regime"][()])
        kind = GEOMETRY_EPS if "eps" in kw else GEOMETRY_THETA
        g = kw.get("eps", kw.get("theta"))
        if model == "1d":
            ref = exact.regime_1d(kind, g, kw["mu0"], kw["sigma"], kw["beta"], kw["zeta_x"])
        else:
            ref = exact.regime_2d(kind, g, kw["mu0"], kw["sigma"], kw["beta"], kw["gamma"], kw["zeta_x"],
                                  kw["zeta_y"])
        assert code == ref, (model, kw)


def _stability(code):
    return 1 if code in STABLE else (-1 if code in UNSTABLE else 0)


@pytest.mark.parametrize("zy", [0.0, 0.05])
def test_exact_labels_and_agreeing_roots_within_ulps_of_the_hurwitz_boundary(zy):
    # the critical friction slope of a damped pad, bisected on the labels to the last
    # float: at the floats around it the labels are the exact ones and the growth rate
    # has the label's sign (roots formed again knowing the arbitrated label)
    fixed = dict(theta=20.0, mu0=0.5, sigma=0.5, gamma=2.0, zeta_x=0.03, zeta_y=zy)
    lo, hi = -1.0, 0.0
    assert _stability(int(evaluate_points("2d", **fixed, beta=lo)["regime"])) == -1
    while True:
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        s = _stability(int(evaluate_points("2d", **fixed, beta=mid)["regime"]))
        lo, hi = (mid, hi) if s == -1 else (lo, mid)
    betas = [lo, hi]
    for _ in range(4):
        betas = [np.nextafter(betas[0], -1.0)] + betas + [np.nextafter(betas[-1], 1.0)]
    r = evaluate_points("2d", FULL, **fixed, beta=np.array(betas))
    codes = [int(c) for c in r["regime"]]
    for b, code, g in zip(betas, codes, r["growth_rate"]):
        ref = exact.regime_2d(GEOMETRY_THETA, 20.0, 0.5, 0.5, float(b), 2.0, 0.03, zy)
        assert code == ref
        assert (g < 0) if code in STABLE else ((g > 0) if code in UNSTABLE else g == 0)
    assert _stability(codes[0]) == -1 and _stability(codes[-1]) == 1


@pytest.mark.parametrize("model", ["1d", "2d"])
def test_zero_damping_gives_the_undamped_bits(model):
    # dampers given as 0, or as an axis through 0 beside nonzero values (the damped
    # kernel then runs): the zeta = 0 slice is the undamped evaluation bit for bit,
    # through the sprag curve and the beta = 0 and real/complex boundaries
    axes = [("eps", np.linspace(-3, 2, 41)), ("beta", np.concatenate([np.linspace(-2, 2, 21), [1e-20, -1e-20]]))]
    fixed = {"mu0": 0.7, "sigma": 0.3}
    if model == "2d":
        fixed["gamma"] = 1.0
    outs = ("regime", "stability", "eigenvalues", "normal_force_ratio", "damping_ratio", "growth_rate")
    plain = evaluate_grid(model, axes, fixed, outs)
    names = ("zeta_x", "zeta_y") if model == "2d" else ("zeta_x",)
    for name in names:
        zero = evaluate_grid(model, axes, dict(fixed, **{name: 0.0}), outs)
        mixed = evaluate_grid(model, axes + [(name, np.array([0.0, 0.02]))], fixed, outs)
        for k in plain:
            assert zero[k].tobytes() == plain[k].tobytes(), (name, k)
            assert np.ascontiguousarray(mixed[k][:, :, 0]).tobytes() == plain[k].tobytes(), (name, k)


def test_beta_zero_with_dampers_is_stable_unless_damping_destabilises():
    # beta = 0: no friction slope; equal small dampers keep an undamped-stable structure
    # stable, and a damper in one direction only destabilises where C < 0 (H3 = d1^2 C)
    r = evaluate_points("2d", ("regime", "stability"), theta=np.array([20.0, 120.0]), mu0=0.5, sigma=0.5,
                        beta=0.0, gamma=2.0, zeta_x=0.02, zeta_y=0.0)
    assert [R.regime_name(c) for c in r["regime"]] == ["spiral_in", "spiral_out"]
    assert r["stability"][1] == 6  # damping_destabilised


def test_overdamped_extremes():
    # zeta = 1e3: a heavily overdamped pad; zeta = 1e-8: next to the undamped one
    r = evaluate_points("2d", FULL, theta=20.0, mu0=0.5, sigma=0.5, beta=-0.01, gamma=2.0,
                        zeta_x=np.array([1e3, 1e-8, 1e3]), zeta_y=np.array([1e3, 1e-8, 0.0]))
    # (a damper along x alone leaves the normal mode lightly damped, through the coupling)
    assert [R.regime_name(c) for c in r["regime"]] == ["sink", "spiral_out", "spiral_in"]
    assert not r["ill_conditioned"][0]


def test_regime_only_labels_are_those_of_the_full_evaluation():
    # the certified real-root count skips the roots where all four are complex or all
    # real; everywhere the labels are those the roots give
    rng = np.random.default_rng(41)
    n = 4000
    kw = dict(theta=rng.uniform(1, 179, n), mu0=10 ** rng.uniform(-1, 0.3, n), sigma=10 ** rng.uniform(-2, 2, n),
              gamma=10 ** rng.uniform(-2, 2, n), beta=rng.choice([-1.0, 1.0], n) * 10 ** rng.uniform(-4, 1, n),
              zeta_x=np.where(rng.random(n) < 0.2, 0.0, 10 ** rng.uniform(-8, 3, n)),
              zeta_y=np.where(rng.random(n) < 0.2, 0.0, 10 ** rng.uniform(-8, 3, n)))
    only = evaluate_points("2d", ("regime",), **kw)["regime"]
    full = evaluate_points("2d", FULL, **kw)["regime"]
    assert np.array_equal(only, full)


def test_damped_modal_factors_keep_the_old_path_where_the_direct_start_fails():
    # two_dof_damped.modal_factors_damped, as tests/test_two_dof.py checks the undamped
    # one: the direct start's factors where they are kept (converged, backward stable)
    # give the old path's roots to rounding; elsewhere the old path's factors, bit for bit
    from sprag_atlas.models import two_dof as T
    from sprag_atlas.models import two_dof_damped as TD
    from sprag_atlas.models.geometry_kernels import geometry
    from sprag_atlas.models.roots import backward_stable, roots_from_factors

    rng = np.random.default_rng(43)
    kept = fell_back = 0
    worst = 0.0
    for _ in range(3000):
        theta = rng.uniform(0.5, 179.5)
        mu0, sigma, gamma = 10 ** rng.uniform(-1.5, 0.5), 10 ** rng.uniform(-4, 4), 10 ** rng.uniform(-4, 4)
        c2, sc, s2, epsc2, err, _scale = geometry(GEOMETRY_THETA, theta, mu0)
        s2v, s2e = T.sprag_quantity_2d(sigma, gamma, c2, s2, epsc2, err)
        if not s2v > s2e:
            continue
        d1_target = rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-6, 2)
        zy = 10 ** rng.uniform(-6, 1)
        d1, d2, a3, a2, a1, a0, k11, k22, cc = TD.coefficients_damped(sigma, gamma, c2, s2, sc, mu0, zy, s2v,
                                                                      d1_target * s2v)
        dk = ((sigma - s2) + (c2 - gamma)) / sigma
        new = TD.modal_factors_damped(a3, a2, a1, a0, d1, d2, k11, k22, dk, cc)
        old = TD.modal_refine_damped(d1, d2, k11, k22, dk, cc, a0,
                                     *TD.structured_factors_damped(a3, a2, a1, a0, d1, d2, k11, k22, cc))
        ok, *direct = TD.modal_solve_damped(d1, d2, k11, k22, dk, cc, a0,
                                            *T.modal_start(a3, a2, a1, a0, d1, d2, k11, k22))
        if cc != 0.0 and ok and backward_stable(a3, a2, a1, a0, *direct):
            kept += 1
            assert new == tuple(direct)
            zn, zo = roots_from_factors(*new), roots_from_factors(*old)
            worst = max(worst, D.root_set_distance([complex(*zo[i:i + 2]) for i in range(0, 8, 2)],
                                                   [complex(*zn[i:i + 2]) for i in range(0, 8, 2)]))
        else:
            fell_back += 1
            assert new == old, (theta, mu0, sigma, d1, zy, gamma)  # bit for bit
    assert kept > 1000 and fell_back > 0, (kept, fell_back)
    assert worst <= 1e-13, worst  # (2549 kept, 326 fell back; the largest difference 2.6e-15)
