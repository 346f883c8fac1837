"""A design's blocks and points (sprag_atlas.physical): the atlas's models in physical units.

References: the dimensionless atlas at the same coordinates (sigma = k2/k, gamma = kc/k,
beta = C_mu L/sqrt(m k2), Eqs. 14, 33, 34), scaled by T = sqrt(m/k2) and L/k2; the
direct eigen-solve of the dimensional equations (tests/dimensional.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sprag_atlas.api as api
from sprag_atlas import vocabulary as V
from sprag_atlas.errors import InputError
from sprag_atlas.physical import evaluate_design_block, evaluate_design_points
from sprag_atlas.scenes import build_design

PAD = dict(model="2d", m=0.5, k2=2e5, kc=4e5, L=1000.0, mu0=0.5, C_mu=-0.01)
LINEAR = ("regime", "stability", "growth_rate", "frequency", "damping_ratio", "eigenvalues", "normal_force_ratio")


def test_a_design_is_the_atlas_at_its_coordinates_in_si_units():
    d = api.design(**PAD, theta="10:170:9", k="log:1e4:1e6:5", outputs=LINEAR)
    T = math.sqrt(PAD["m"] / PAD["k2"])
    for j, k in enumerate(d.k.values):
        a = api.sweep(model="2d", theta="10:170:9", mu0=0.5, sigma=PAD["k2"] / k, gamma=PAD["kc"] / k,
                      beta=PAD["C_mu"] * PAD["L"] / math.sqrt(PAD["m"] * PAD["k2"]), outputs=LINEAR)
        at = d.isel(k=j)
        for name in ("regime", "stability", "damping_ratio", "ill_conditioned"):
            np.testing.assert_array_equal(at[name].values, a[name].values)
        np.testing.assert_array_equal(at.growth_rate_per_s.values, a.growth_rate.values / T)
        np.testing.assert_array_equal(at.frequency_hz.values, a.frequency.values / (2 * math.pi * T))
        np.testing.assert_array_equal(at.eig_real_per_s.values, a.eig_real.values / T)
        np.testing.assert_array_equal(at.normal_force.values, a.normal_force_ratio.values * PAD["L"])
        np.testing.assert_allclose(at.eig_damping_ratio.values[..., 0], a.damping_ratio.values, rtol=1e-15)


def test_blocks_of_any_shape_give_the_same_bits():
    # two parameters along one axis (sigma and gamma along k), and beta over two (m and L swept:
    # the block goes point by point): the values do not depend on the block size
    swept = {**PAD, "m": "0.3,0.5,0.9", "L": "500:1500:7", "theta": "20:160:11", "k": "log:1e4:1e6:6"}
    whole = api.design(**swept, outputs=LINEAR)
    small = api.design(**swept, outputs=LINEAR, chunk_points=5)
    for name in whole.variables:
        assert whole[name].values.tobytes() == small[name].values.tobytes(), name
    assert whole.beta.dims == whole.regime.dims == ("m", "L", "theta", "k")
    at = whole.isel(m=2, L=3, theta=4, k=5)
    beta = PAD["C_mu"] * float(at.L) / math.sqrt(float(at.m) * PAD["k2"])
    one = api.point("2d", theta=float(at.theta), mu0=0.5, sigma=PAD["k2"] / float(at.k), gamma=PAD["kc"] / float(at.k),
                    beta=beta)
    assert float(at.beta) == beta and at.growth_rate_per_s.values == one["growth_rate"] / math.sqrt(0.9 / PAD["k2"])


@settings(max_examples=25, deadline=None)
@given(st.floats(0.05, 20), st.floats(1e3, 1e6), st.floats(5, 175),
       st.one_of(st.just(0.0), st.floats(1e-6, 0.05), st.floats(-0.05, -1e-6)))
def test_scattered_points_are_the_blocks_values(m, k, theta, c_mu):
    # the tracers' points (boundaries, critical, info --intervals on a design) and the sweep's blocks
    params = dict(m=m, k=k, k2=2e5, kc=4e5, L=1000.0, theta=theta, mu0=0.5, C_mu=c_mu)
    block = evaluate_design_block("2d", [], params, ("regime", "growth_rate", "eigenvalues"), "float64")
    point = evaluate_design_points("2d", ("regime", "growth_rate", "eigenvalues"), **params)
    for name in ("regime", "growth_rate_per_s", "eig_real_per_s", "eig_imag_hz", "eig_damping_ratio"):
        assert np.asarray(block[name]).tobytes() == np.asarray(point[name]).tobytes(), name


def test_nonlinear_outputs_in_seconds_and_metres():
    common = dict(theta=30.0, mu0=0.7, outputs=("response", "cycle_period", "cycle_amplitude",
                                               "min_normal_force_ratio", "settle_time"))
    d = api.design(model="1d", m=2.0, k="1e4,2e4", k2=3e3, L=100.0, C_mu="-0.5,-0.2", **common)
    T, unit = math.sqrt(2.0 / 3e3), 100.0 / 3e3  # s a tau; m a unit L/k2
    beta = np.array([-0.5, -0.2]) * 100.0 / math.sqrt(2.0 * 3e3)
    a = api.sweep(model="1d", sigma=list(3e3 / np.array([1e4, 2e4])), beta=list(beta), **common)
    assert d.cycle_period_s.attrs["units"] == "s" and d.cycle_amplitude_m.attrs["units"] == "m"
    np.testing.assert_array_equal(d.response.values, a.response.values)
    np.testing.assert_array_equal(d.cycle_period_s.values, a.cycle_period.values * T)
    np.testing.assert_array_equal(d.cycle_amplitude_m.values, a.cycle_amplitude.values * unit)
    np.testing.assert_array_equal(d.min_normal_force.values, a.min_normal_force_ratio.values * 100.0)
    np.testing.assert_array_equal(d.settle_time_s.values, a.settle_time.values * T)
    assert (d.response.values == V.RESPONSE_FLAGS.index("stick_slip")).any()


def test_every_si_array_is_a_vocabulary_entry_with_a_scale():
    for array, si in V.designs.SI.items():
        assert array in V.ARRAYS and si.scale in V.designs.SCALES and si.units
    # every array the atlas writes is in a design's file, in SI units or as it is
    for name in V.arrays_for(V.OUTPUTS, design=True):
        assert V.designs.design_name(name) and V.designs.design_attrs(name)


def test_a_derived_coordinate_out_of_range_is_refused_before_anything_runs(tmp_path):
    # sigma = k2/k beyond 1e12 at one corner of a swept k and k2: named with where it comes from
    with pytest.raises(InputError) as err:
        api.design(**{**PAD, "k2": "1e2:1e9:5"}, theta=30.0, k="log:1e-5:1:3", output=tmp_path / "x.nc")
    assert err.value.field == "sigma" and "k2/k" in err.value.message
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(InputError) as err:  # a parameter another model has
        build_design(model="1d", m=1, k=1, k2=1, kc=1, L=1, theta=30, mu0=0.5, C_mu=0)
    assert err.value.field == "kc"
