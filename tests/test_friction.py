"""Tests for sprag_atlas.simulate.friction (Eq. 53)."""

import math

import mpmath
import numpy as np
import pytest

from sprag_atlas.errors import InputError
from sprag_atlas.simulate.friction import FrictionLaw

LAW = FrictionLaw(mu_static=1.0, mu_kinetic=0.5, alpha=100.0, decay_rate=1.0)


def _mp_law(w, law):
    """Eq. 53 at 40 digits (the reference for values and the slope)."""
    a = abs(w)
    s = mpmath.sign(w)
    return s * (1 - mpmath.e ** (-law.alpha * a)) * (law.mu_kinetic - (law.mu_kinetic - law.mu_static) * mpmath.e ** (-law.decay_rate * a))


def test_values_match_high_precision_eq53():
    mpmath.mp.dps = 40
    w = np.array([-3.0, -0.2, -1e-3, 1e-6, 0.01, 0.5, 1.0, 7.0])
    ref = np.array([float(_mp_law(mpmath.mpf(x), LAW)) for x in w])
    np.testing.assert_allclose(LAW.coefficient(w), ref, rtol=1e-14, atol=0)
    for x, r in zip(w, ref):
        assert math.isclose(LAW.coefficient_scalar(float(x)), r, rel_tol=1e-14)


def test_slope_is_the_derivative_d_mu_d_w():
    # reference: mpmath numerical derivative of Eq. 53 at 40 digits
    mpmath.mp.dps = 40
    for x in [0.003, 0.05, 0.3, 1.0, 2.5]:
        ref = float(mpmath.diff(lambda v: _mp_law(v, LAW), mpmath.mpf(x)))
        assert math.isclose(float(LAW.slope(x)), ref, rel_tol=1e-12)
        # even in w: mu is odd
        assert math.isclose(float(LAW.slope(-x)), ref, rel_tol=1e-12)


def test_limits_and_symmetry():
    assert LAW.coefficient(0.0) == 0.0
    w = np.linspace(0.01, 5, 50)
    np.testing.assert_array_equal(LAW.coefficient(-w), -LAW.coefficient(w))
    # high speed: mu -> mu_k (Eq. 53 with both exponentials gone)
    assert math.isclose(float(LAW.coefficient(60.0)), 0.5, rel_tol=1e-15)
    # just past the regularisation: mu -> mu_s, the static level of the limit law
    assert float(LAW.limit_coefficient(1e-12)) == pytest.approx(1.0, abs=1e-11)
    # alpha -> infinity: the smooth law tends to the limit law, at rate exp(-alpha w)
    for alpha in (1e2, 1e3, 1e4):
        law = FrictionLaw(1.0, 0.5, alpha, 1.0)
        gap = abs(float(law.coefficient(0.1)) - float(law.limit_coefficient(0.1)))
        assert gap <= math.exp(-alpha * 0.1) * 1.0 + 1e-16


def test_peak_speed():
    peak = LAW.peak_speed()
    assert peak is not None and 0 < peak < 0.1
    assert abs(float(LAW.slope(peak))) < 1e-10
    assert LAW.slope(0.5 * peak) > 0 and LAW.slope(2 * peak) < 0
    # mu_s <= mu_k: the law rises for all w > 0
    assert FrictionLaw(0.5, 1.0, 100.0, 1.0).peak_speed() is None


@pytest.mark.parametrize("field,kwargs", [
    ("mu_static", dict(mu_static=0.0, mu_kinetic=0.5, alpha=1.0, decay_rate=1.0)),
    ("mu_kinetic", dict(mu_static=1.0, mu_kinetic=-0.5, alpha=1.0, decay_rate=1.0)),
    ("alpha", dict(mu_static=1.0, mu_kinetic=0.5, alpha=math.nan, decay_rate=1.0)),
    ("decay_rate", dict(mu_static=1.0, mu_kinetic=0.5, alpha=1.0, decay_rate=math.inf)),
])
def test_bad_parameters(field, kwargs):
    with pytest.raises(InputError) as err:
        FrictionLaw(**kwargs)
    assert err.value.field == field
