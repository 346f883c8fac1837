"""Tests for sprag_atlas.models.roots against 50-digit mpmath references.

Reference values: ``mpmath.polyroots`` at ``mp.dps = 50`` (with extra working
precision) applied to the float coefficients actually passed to the kernel,
so the reference is exact for the rounded polynomial.  A computed root x~ of
a root x is judged against the relative condition number

    cond(x) = sum_k |a_k| |x|^k / (|x| |p'(x)|)      (a_4 = 1),

for which a backward-stable solver gives ``|x~ - x| / |x| <~ eps cond(x)``.
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest

from sprag_atlas.models.roots import (
    quadratic_roots,
    quartic_factor,
    quartic_roots,
    quartic_roots_array,
)

EPS = 2.0**-52
#: The brief's requirement: relative error <= 1e-12 cond(x) ...
BRIEF_COND_TOL = 1e-12
#: ... and <= 1e-13 for well-separated roots.
BRIEF_SEPARATED_TOL = 1e-13
#: What the kernel actually achieves (worst seen over ~10^4 random roots: ~1.1 eps cond),
#: with margin.  Checked as well, so that an accuracy regression is caught long before
#: it reaches the brief's bound.
MEASURED_COND_TOL = 16 * EPS

mp.mp.dps = 50


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------


def coeffs_from_roots(roots):
    """(a3, a2, a1, a0) of prod (x - r), expanded at 50 digits and rounded to float."""
    c = [mp.mpc(1)]
    for r in roots:
        c = [c[0]] + [c[i] - r * c[i - 1] for i in range(1, len(c))] + [-r * c[-1]]
    return np.array([float(mp.re(x)) for x in c[1:]])


def reference_roots(coeffs, extraprec=100):
    """50-digit roots of the float-coefficient quartic.

    ``mpmath.polyroots`` (Durand-Kerner) is accurate relative to the largest
    root only, so a root 1e-60 times smaller comes back as 0; each root is
    therefore polished by Newton's method at 50 significant digits.
    """
    asc = [mp.mpf(float(x)) for x in coeffs[::-1]] + [mp.mpf(1)]
    roots = mp.polyroots(asc, maxsteps=500, extraprec=extraprec, asc=True, cleanup=False)
    with mp.workdps(60):
        polished = []
        for x in roots:
            for _ in range(100):
                value, slope = mp.polyval(asc, x, derivative=True, asc=True)
                if slope == 0:
                    break
                step = value / slope
                x -= step
                if abs(step) <= mp.mpf(10) ** -55 * abs(x):
                    break
            polished.append(x)
    return [+x for x in polished]


def condition_number(coeffs, x):
    """Relative condition number of the simple root x (module docstring)."""
    a = [mp.mpf(1)] + [mp.mpf(float(v)) for v in coeffs]  # a4, a3, a2, a1, a0
    size = sum(abs(a[4 - k]) * abs(x) ** k for k in range(5))
    dp = 4 * x**3 + 3 * a[1] * x**2 + 2 * a[2] * x + a[3]
    return size / (abs(x) * abs(dp))


def match(computed, reference):
    """Permutation of the reference closest to the computed roots (max relative distance)."""
    ref = np.array([complex(z) for z in reference])
    comp = np.asarray(computed, dtype=complex)
    best, best_perm = np.inf, None
    for perm in itertools.permutations(range(4)):
        rp = ref[list(perm)]
        d = np.max(np.abs(comp - rp) / np.maximum(np.abs(rp), 1e-300))
        if d < best:
            best, best_perm = d, perm
    return [reference[j] for j in best_perm]


def root_errors(coeffs, computed, extraprec=100):
    """[(relative error, cond, relative separation)] per root."""
    reference = match(computed, reference_roots(coeffs, extraprec))
    out = []
    for i, x in enumerate(reference):
        assert x != 0, "exact zero roots are tested separately"
        err = abs(mp.mpc(complex(computed[i])) - x) / abs(x)
        sep = min(abs(x - y) / abs(x) for j, y in enumerate(reference) if j != i)
        out.append((float(err), float(condition_number(coeffs, x)), float(sep)))
    return out


def assert_accurate(coeffs, computed, extraprec=100):
    for err, cond, sep in root_errors(coeffs, computed, extraprec):
        assert err <= BRIEF_COND_TOL * cond, (coeffs, computed, err, cond)
        assert err <= MEASURED_COND_TOL * cond, (coeffs, computed, err, cond)
        if sep >= 0.5:
            assert err <= BRIEF_SEPARATED_TOL, (coeffs, computed, err, cond, sep)


def as_complex(row):
    return np.array(row[0::2]) + 1j * np.array(row[1::2])


def random_roots(rng, kind, low=-6.0, high=6.0):
    """Four roots with moduli log-uniform in [10^low, 10^high].

    kind 0: four real, 1: two real and a conjugate pair, 2: two conjugate pairs.
    """

    def modulus():
        return 10.0 ** rng.uniform(low, high)

    def real():
        return mp.mpf(rng.choice([-1.0, 1.0]) * modulus())

    def pair():
        z = modulus() * np.exp(1j * rng.uniform(0.0, np.pi))
        return [mp.mpc(z.real, z.imag), mp.mpc(z.real, -z.imag)]

    if kind == 0:
        return [real() for _ in range(4)]
    if kind == 1:
        return [real(), real()] + pair()
    return pair() + pair()


def exact_residuals(coeffs, factors):
    """Exact residuals and term sizes of the four coefficient equations."""
    a3, a2, a1, a0 = (Fraction(float(v)) for v in coeffs)
    al1, be1, al2, be2 = (Fraction(float(v)) for v in factors)
    return [
        (al1 + al2 - a3, abs(al1) + abs(al2)),
        (be1 + be2 + al1 * al2 - a2, abs(be1) + abs(be2) + abs(al1 * al2)),
        (al1 * be2 + al2 * be1 - a1, abs(al1 * be2) + abs(al2 * be1)),
        (be1 * be2 - a0, abs(be1 * be2)),
    ]


def assert_backward_stable(coeffs, factors, ulps=4, radius=0.0):
    """Each coefficient of the factor product matches to a few ulps of its terms.

    ``radius`` > 0 allows for the kernel's rescaling ``x = radius y``: a coefficient
    a_j that is subnormal after it (|a_j| < 2^-1022 radius^(4-j)) can only be honoured
    to ~2^-1074 radius^(4-j), which is immaterial for the roots.
    """
    for j, (residual, size) in zip((3, 2, 1, 0), exact_residuals(coeffs, factors)):
        floor = Fraction(4 * 2.0**-1074) * Fraction(radius) ** (4 - j)
        assert abs(residual) <= ulps * Fraction(EPS) * size + floor, (coeffs, factors, j)


# --------------------------------------------------------------------------
# quadratic_roots
# --------------------------------------------------------------------------


def test_quadratic_real_roots_without_cancellation():
    # x^2 + 1e8 x + 1: roots -1e8 and -1e-8 (Vieta: product 1); the textbook
    # formula loses all digits of the small root.
    r1, i1, r2, i2 = quadratic_roots(1e8, 1.0)
    assert (i1, i2) == (0.0, 0.0)
    small = float(-2 / (1 + mp.sqrt(1 - mp.mpf(4) / mp.mpf(1e16))) / mp.mpf(1e8))
    assert r1 == pytest.approx(small, rel=2 * EPS)
    assert r2 == pytest.approx(-1e8, rel=2 * EPS)


def test_quadratic_complex_roots_and_order():
    # x^2 - 2x + 5 = (x - 1 - 2i)(x - 1 + 2i), exact in binary.
    assert quadratic_roots(-2.0, 5.0) == (1.0, 2.0, 1.0, -2.0)
    # x^2 - 3x + 2 = (x - 1)(x - 2): larger real part first.
    assert quadratic_roots(-3.0, 2.0) == (2.0, 0.0, 1.0, 0.0)


@pytest.mark.parametrize(
    "p, q",
    [(1e300, 1.0), (-3e307, 1e300), (1e-300, 1e-310), (1e-200, -1e-320), (1e200, 1e308), (0.0, -1e308)],
)
def test_quadratic_extreme_scales_match_mpmath(p, q):
    got = as_complex(quadratic_roots(p, q))
    assert np.all(np.isfinite(got.view(float)))
    # Reference: the same stable formula at 50 digits (mpmath has no exponent limits).
    h = -mp.mpf(p) / 2
    big = h + mp.sign(h) * mp.sqrt(mp.mpc(h * h - mp.mpf(q))) if h != 0 else mp.sqrt(mp.mpc(-mp.mpf(q)))
    ref = [big, mp.mpf(q) / big]
    for z in got:
        nearest = min(ref, key=lambda r: abs(mp.mpc(z) - r))
        assert abs(mp.mpc(z) - nearest) <= 4 * EPS * abs(nearest)


def test_quadratic_zero_polynomial():
    assert quadratic_roots(0.0, 0.0) == (0.0, 0.0, 0.0, 0.0)


# --------------------------------------------------------------------------
# quartic: random roots, against mpmath
# --------------------------------------------------------------------------


@pytest.mark.parametrize("kind", [0, 1, 2], ids=["four_real", "real_and_pair", "two_pairs"])
def test_random_quartics_against_mpmath(kind):
    rng = np.random.default_rng(20200 + kind)
    coeffs = np.array([coeffs_from_roots(random_roots(rng, kind)) for _ in range(60)])
    computed = quartic_roots_array(coeffs)
    for c, r in zip(coeffs, computed):
        assert_accurate(c, r)
        assert_backward_stable(c, quartic_factor(*c))


@pytest.mark.parametrize("scale", [1e-10, 1e10])
def test_coefficients_down_to_1e_minus_40_and_up_to_1e40(scale):
    # Roots of modulus ~scale give a0 ~ scale^4 = 1e-40 or 1e40.
    rng = np.random.default_rng(7)
    coeffs = []
    for kind in (0, 1, 2):
        for _ in range(6):
            coeffs.append(coeffs_from_roots([r * scale for r in random_roots(rng, kind, -0.5, 0.5)]))
    coeffs = np.array(coeffs)
    assert np.max(np.abs(coeffs[:, 3])) > 1e38 or np.min(np.abs(coeffs[:, 3])) < 1e-38
    for c, r in zip(coeffs, quartic_roots_array(coeffs)):
        assert_accurate(c, r)


def test_random_coefficients_spanning_1e_minus_40_to_1e40():
    # Arbitrary coefficients (not built from roots): every root judged by its condition.
    rng = np.random.default_rng(11)
    coeffs = rng.choice([-1.0, 1.0], size=(40, 4)) * 10.0 ** rng.uniform(-40, 40, size=(40, 4))
    for c, r in zip(coeffs, quartic_roots_array(coeffs)):
        assert_accurate(c, r, extraprec=400)
        assert_backward_stable(c, quartic_factor(*c))


# --------------------------------------------------------------------------
# quartic: special structure
# --------------------------------------------------------------------------


def test_tiny_a0_gives_accurate_root_near_zero():
    # x^4 + x^3 + x^2 + x + 1e-30: one root ~ -1e-30 (reference: mpmath).
    c = np.array([1.0, 1.0, 1.0, 1e-30])
    r = as_complex(quartic_roots(*c))
    assert_accurate(c, r)
    assert abs(r[np.argmin(np.abs(r))] + 1e-30) <= 4 * EPS * 1e-30


@pytest.mark.parametrize("gap", [1e-4, 1e-7])
def test_near_double_roots(gap):
    # Roots 1, 1 + gap, -2, 3: cond(1) ~ 1/gap, the accuracy bound scales with it.
    c = coeffs_from_roots([mp.mpf(1), 1 + mp.mpf(gap), mp.mpf(-2), mp.mpf(3)])
    assert_accurate(c, as_complex(quartic_roots(*c)), extraprec=300)


def test_near_double_complex_pairs():
    z = mp.mpc(1, 2)
    c = coeffs_from_roots([z, mp.conj(z), z + mp.mpf("1e-6"), mp.conj(z) + mp.mpf("1e-6")])
    assert_accurate(c, as_complex(quartic_roots(*c)), extraprec=300)


def test_two_pairs_with_nearly_equal_real_parts():
    z1, z2 = mp.mpc(1, 2), mp.mpc(1 + mp.mpf("1e-9"), 3)
    c = coeffs_from_roots([z1, mp.conj(z1), z2, mp.conj(z2)])
    r = as_complex(quartic_roots(*c))
    assert_accurate(c, r)
    al1, be1, al2, be2 = quartic_factor(*c)
    # Each conjugate pair sits in its own real factor.
    assert al1 * al1 < 4 * be1 and al2 * al2 < 4 * be2


def test_pure_imaginary_roots_have_zero_real_part():
    # x^4 + 5x^2 + 4 = (x^2 + 1)(x^2 + 4): roots +-i, +-2i, exactly representable.
    assert quartic_roots(0.0, 5.0, 0.0, 4.0) == (0.0, 2.0, 0.0, 1.0, 0.0, -1.0, 0.0, -2.0)
    rng = np.random.default_rng(3)
    for _ in range(200):
        w1, w2 = 10.0 ** rng.uniform(-6, 6, size=2)
        c = coeffs_from_roots([mp.mpc(0, w1), mp.mpc(0, -w1), mp.mpc(0, w2), mp.mpc(0, -w2)])
        assert c[0] == 0.0 and c[2] == 0.0
        row = quartic_roots(*c)
        assert row[0::2] == (0.0, 0.0, 0.0, 0.0)
        assert sorted(np.abs(row[1::2])) == pytest.approx(sorted([w1, w1, w2, w2]), rel=8 * EPS)


def test_biquadratic_with_a_complex_quartet():
    # x^4 + 2 x^2 + 9 (a3 = a1 = 0) has roots +-1 +- i sqrt(2): real parts +-1.
    row = quartic_roots(0.0, 2.0, 0.0, 9.0)
    r = as_complex(row)
    assert_accurate(np.array([0.0, 2.0, 0.0, 9.0]), r)
    assert row[0] == -row[4]


def test_a3_zero():
    rng = np.random.default_rng(5)
    for _ in range(20):
        roots = random_roots(rng, int(rng.integers(3)), -3, 3)
        c = coeffs_from_roots(roots)
        c[0] = 0.0
        assert_accurate(c, as_complex(quartic_roots(*c)))


def test_a0_zero_gives_an_exact_zero_root():
    rng = np.random.default_rng(6)
    for _ in range(20):
        c = coeffs_from_roots(random_roots(rng, int(rng.integers(3)), -3, 3)[:3] + [mp.mpf(0)])
        c[3] = 0.0
        r = as_complex(quartic_roots(*c))
        assert np.count_nonzero(r == 0.0) == 1
        nonzero = r[r != 0.0]
        ref = [z for z in reference_roots(c) if abs(z) > 1e-30]
        for z in nonzero:
            nearest = min(ref, key=lambda x: abs(mp.mpc(z) - x))
            err = abs(mp.mpc(z) - nearest) / abs(nearest)
            assert err <= MEASURED_COND_TOL * condition_number(c, nearest)


def test_double_root_at_zero_and_zero_polynomial():
    # x^2 (x^2 - 3x + 2): exact.
    assert quartic_factor(-3.0, 2.0, 0.0, 0.0) == (0.0, 0.0, -3.0, 2.0)
    assert quartic_roots(-3.0, 2.0, 0.0, 0.0) == (2.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert quartic_roots(0.0, 0.0, 0.0, 0.0) == (0.0,) * 8


@pytest.mark.parametrize(
    "roots",
    [
        [mp.mpf("1e-8"), mp.mpf(1), mp.mpf("1e8"), mp.mpf("-1e4")],
        [mp.mpc("1e-7", "1e-6"), mp.mpc("1e-7", "-1e-6"), mp.mpf("3e7"), mp.mpf("-2e8")],
        [mp.mpc("-1e-8", "1e-8"), mp.mpc("-1e-8", "-1e-8"), mp.mpc("2e8", "1e7"), mp.mpc("2e8", "-1e7")],
    ],
    ids=["real", "small_pair", "two_pairs"],
)
def test_roots_on_a_wide_scale(roots):
    c = coeffs_from_roots(roots)
    assert_accurate(c, as_complex(quartic_roots(*c)))


# --------------------------------------------------------------------------
# robustness, backward error, ordering
# --------------------------------------------------------------------------


def test_zero_ldlt_pivot_is_recovered():
    # x^4 - 1 plus terms far below rounding: the exact LDL^T has pivot d2 = 0 and the
    # d2 != 0 formulas divide rounding noise by rounding noise.  Found by the
    # random-coefficient sweep below (it produced beta = inf before the d2 = 0 retry).
    c = np.array([-2.7887603711980655e-253, -1.2691618284603448e-36, 3.30884797336462e-239, -1.2315809508103595e277])
    factors = quartic_factor(*c)
    assert np.all(np.isfinite(factors))
    radius = abs(c[3]) ** 0.25
    # a3 / radius ~ 1e-322 is subnormal after rescaling: honoured only to that level.
    assert_backward_stable(c, factors, radius=2 * radius)
    r = as_complex(quartic_roots(*c))
    assert np.allclose(np.sort(np.abs(r)), radius, rtol=4 * EPS)


@pytest.mark.parametrize("k", [-250, -120, -40, 40, 120, 250])
def test_power_of_two_scaling_equivariance(k):
    # x -> 2^k x maps a_j -> 2^(k (4-j)) a_j exactly; the roots must scale by 2^k.
    # |k| >= 120 takes the rescaling path, smaller |k| the unscaled one.
    rng = np.random.default_rng(15)
    coeffs = rng.normal(size=(200, 4))
    powers = np.ldexp(1.0, k * np.arange(1, 5))
    base = quartic_roots_array(coeffs)
    scaled = quartic_roots_array(coeffs * powers)
    assert np.all(np.isfinite(scaled.view(float)))
    # Equal up to rounding (transcendental functions are not exactly equivariant).
    assert np.allclose(scaled / 2.0**k, base, rtol=64 * EPS, atol=0.0) or np.max(
        np.abs(scaled / 2.0**k - base) / np.abs(base).max(axis=1, keepdims=True)
    ) <= 1e-13


def test_finite_output_for_finite_input():
    rng = np.random.default_rng(9)
    n = 20000
    coeffs = rng.choice([-1.0, 1.0], size=(n, 4)) * 10.0 ** rng.uniform(-300, 300, size=(n, 4))
    coeffs[rng.random((n, 4)) < 0.1] = 0.0
    roots = quartic_roots_array(coeffs)
    assert np.all(np.isfinite(roots.view(float)))
    for c in coeffs[:500]:
        assert np.all(np.isfinite(quartic_factor(*c)))


def test_factor_product_reproduces_coefficients():
    rng = np.random.default_rng(10)
    for _ in range(300):
        c = coeffs_from_roots(random_roots(rng, int(rng.integers(3))))
        assert_backward_stable(c, quartic_factor(*c))


def test_factors_pair_real_roots_and_conjugates():
    rng = np.random.default_rng(12)
    for kind in (0, 1, 2):
        for _ in range(30):
            c = coeffs_from_roots(random_roots(rng, kind, -2, 2))
            al1, be1, al2, be2 = quartic_factor(*c)
            disc = sorted([al1 * al1 - 4 * be1, al2 * al2 - 4 * be2])
            # kind 0: both factors real-rooted; 1: one of each; 2: both complex.
            expected = {0: (True, True), 1: (False, True), 2: (False, False)}[kind]
            assert (disc[0] >= 0, disc[1] >= 0) == expected, (c, disc)


def test_output_order():
    rng = np.random.default_rng(13)
    coeffs = rng.normal(size=(2000, 4)) * 10.0 ** rng.uniform(-3, 3, size=(2000, 4))
    roots = quartic_roots_array(coeffs)
    for row in roots:
        keys = [(z.real, z.imag) for z in row]
        assert keys == sorted(keys, reverse=True)


def test_array_matches_scalar_kernel():
    rng = np.random.default_rng(14)
    coeffs = rng.normal(size=(50, 4))
    roots = quartic_roots_array(coeffs)
    for c, r in zip(coeffs, roots):
        assert np.array_equal(r, as_complex(quartic_roots(*c)))


def test_companion_eigvals_loses_small_roots_where_kernel_does_not():
    # Roots 1e-8, 1e-4, 1, 1e8 (reference: mpmath on the rounded coefficients).
    # np.linalg.eigvals on the companion matrix is backward stable for the MATRIX, not
    # for each coefficient: measured, it returns 1e-8 and 1e-4 with relative errors
    # ~1e-12, while quartic_roots is correct to ~1e-16.
    c = coeffs_from_roots([mp.mpf("1e-8"), mp.mpf("1e-4"), mp.mpf(1), mp.mpf("1e8")])
    companion = np.zeros((4, 4))
    companion[0] = -c
    companion[1:, :-1] = np.eye(3)
    ours = as_complex(quartic_roots(*c))
    eig = np.linalg.eigvals(companion)
    ref = reference_roots(c)
    small = min(ref, key=abs)

    def err(roots):
        return min(float(abs(mp.mpc(z) - small) / abs(small)) for z in roots)

    assert err(ours) <= 4 * EPS
    assert err(eig) >= 1e3 * err(ours) and err(eig) > 1e-14
