"""The batched 2-DOF integrator (sprag_atlas.simulate._batch_kernels_2d through .batch)
against the scipy reference (simulate --model 2d), the classical cycle, and the 1-DOF
model as the contact stiffens (gamma -> infinity)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sprag_atlas.errors import InputError
from sprag_atlas.models import evaluate_points
from sprag_atlas.simulate import _batch_kernels as K
from sprag_atlas.simulate import realise, simulate
from sprag_atlas.simulate.batch import (
    RESPONSE_CODES,
    BatchOptions,
    parameter_rows,
    run_rows,
    simulate_batch,
    small_perturbation_starts,
)
from sprag_atlas.simulate.classical import classical_cycle, classical_rows
from sprag_atlas.simulate.integrate import _drifting

CASE_V = {"mu0": 0.7, "beta": -0.1, "sigma": 0.3, "eps": 0.9}
CASE_II = {"mu0": 0.7, "beta": -2.0, "sigma": 0.3, "eps": 0.4}
# points of the two mechanisms of the linear atlas (stability), each ending on a
# stick-slip cycle in both paths (found by benchmarks/agreement_2d.py's sampling)
MODE_COUPLING = [
    {"mu0": 0.7063571561734788, "sigma": 1.0532541380452973, "eps": 1.9004524597302046, "gamma": 0.7168656085172602,
     "beta": -2.5829714499644685, "zeta_y": 0.057361840907146494},
    {"mu0": 0.9, "sigma": 0.5, "eps": 2.0, "gamma": 1.5, "beta": -1.0, "zeta_y": 0.1},
]
NEGATIVE_DAMPING = [
    dict(CASE_V, gamma=20.0, zeta_y=0.05),
    {"mu0": 0.680537494025796, "sigma": 1.6740958938496115, "eps": -0.4917844994895557, "gamma": 13.915880525612785,
     "beta": -0.3607109550334129, "zeta_y": 0.2188966339289832, "zeta_x": 0.04315894611749433},
    {"mu0": 0.6048081227244271, "sigma": 0.4396334271625905, "eps": 2.0115890467106388, "gamma": 0.10873117428791407,
     "beta": -0.45928332654818316},
]
MECHANISMS = ["mode_coupling"] * len(MODE_COUPLING) + ["negative_damping"] * len(NEGATIVE_DAMPING)


@pytest.mark.parametrize("point, mechanism", list(zip(MODE_COUPLING + NEGATIVE_DAMPING, MECHANISMS)),
                         ids=["mode_coupling_a", "mode_coupling_b", "negative_damping_V", "negative_damping_b",
                              "negative_damping_c"])
def test_event_driven_matches_simulate(point, mechanism):
    """Same method, same rtol (1e-7): the same cycle, period and sliding amplitude within
    10 rtol, stick fraction 100 rtol.  The normal amplitude (both paths locate the
    extrema of y) within 10 rtol of simulate at rtol 1e-10: at the same rtol simulate's
    own error in it reaches 10-30 rtol at some points (mode_coupling_a: 1.0e-6 at rtol
    1e-7), which the tight run shows to be simulate's (benchmarks/agreement_2d.py)."""
    from sprag_atlas.models import evaluate_points
    from sprag_atlas.models.verdict import STABILITY_NAMES

    linear = {k: np.array([v]) for k, v in point.items() if not k.startswith("zeta")}
    assert STABILITY_NAMES[int(evaluate_points("2d", ("stability",), **linear)["stability"][0])] == mechanism
    rtol = 1e-7
    real = realise(model="2d", **point)
    ref = simulate(real, rtol=rtol)
    got = simulate_batch([real], BatchOptions(rtol=rtol))
    cycle = ref.limit_cycle
    assert cycle is not None and got.response[0] == RESPONSE_CODES["stick_slip"]
    assert abs(got.period[0] / cycle.period - 1) <= 10 * rtol
    assert abs(got.amplitude[0] / cycle.amplitude - 1) <= 10 * rtol
    assert abs(got.stick_fraction[0] - cycle.stick_fraction) <= 100 * rtol
    assert abs(got.amplitude_y[0] / cycle.amplitude_y - 1) <= 100 * rtol
    tight = simulate(real, rtol=1e-10).limit_cycle
    assert abs(got.amplitude_y[0] / tight.amplitude_y - 1) <= 10 * rtol


def test_smooth_law_matches_scipy_dop853():
    """The smooth law (Eq. 53, alpha = 100 s/m) against scipy's DOP853 on the same law."""
    rtol = 1e-7
    real = realise(model="2d", **NEGATIVE_DAMPING[0])
    ref = simulate(real, method="DOP853", rtol=rtol).limit_cycle
    got = simulate_batch([real], BatchOptions(method="smooth", rtol=rtol))
    assert ref is not None and got.response[0] == RESPONSE_CODES["stick_slip"]
    assert abs(got.period[0] / ref.period - 1) <= 10 * rtol
    assert abs(got.amplitude[0] / ref.amplitude - 1) <= 10 * rtol


def test_contact_loss_as_simulate():
    """2-DOF flutter (eps = 2, gamma = 1, beta = -0.3) grows until N = 0: both paths stop
    there, at the same time, with min N/L = 0."""
    real = realise(model="2d", mu0=0.7, beta=-0.3, sigma=0.3, eps=2.0, gamma=1.0)
    ref = simulate(real)
    got = simulate_batch([real])
    assert ref.status == "contact_lost" and got.response[0] == RESPONSE_CODES["contact_lost"]
    assert abs(got.rows[0, K.R_STOP_TIME] / ref.stop_time - 1) < 1e-5
    assert got.min_normal_force_ratio[0] == 0.0


def test_stable_point_settles_and_samples_follow_simulate():
    """beta > 0 at the designer's pad: the run decays onto steady sliding in all four
    states (stops once within 1e-6), and the sampled x' is simulate's to 1e-6 V."""
    from sprag_atlas.simulate.batch import sampled_rows

    real = realise(model="2d", mu0=0.5, beta=0.2, sigma=0.5, theta=30.0, gamma=2.0)
    got = simulate_batch([real])
    assert got.response[0] == RESPONSE_CODES["steady_sliding"]
    ref = simulate(real, rtol=1e-9, t_end=40.0)
    params = parameter_rows([real], 40.0)
    _, v = sampled_rows(params, small_perturbation_starts(params), BatchOptions(rtol=1e-9, t_end=40.0), 0.05)
    assert np.max(np.abs(v[0] - ref.velocity)) < 1e-6 * real.belt_speed


@pytest.mark.parametrize("damping", [0.0, 0.2])
def test_classical_cycle_with_the_normal_coordinate(damping):
    """theta = 0 (P = 0): y stays at -L/kc (N = L) and the 2-DOF kernel gives the
    block-on-belt cycle of classical.py, with and without the sliding damper, to 1e-9."""
    system = (1.0, 1.0, 1.0, 0.1, 0.6, 0.3)
    exact = classical_cycle(*system, damping=damping)
    one, starts = classical_rows(*system, t_end=8 * exact.period, damping=damping)
    rows = np.zeros((1, K.N_PARAMS_2D))
    rows[:, :K.N_PARAMS] = one
    kc = 7.0
    rows[0, K.P_Q:] = (kc, kc, -system[2] / kc, 0.3)
    got = run_rows(rows, np.array([[starts[0, 0], starts[0, 1], -system[2] / kc, 0.0]]),
                   BatchOptions(rtol=1e-12, t_end=1.0, stop_tolerance=0.0))
    assert got.response[0] == RESPONSE_CODES["stick_slip"]
    assert abs(got.period[0] / exact.period - 1) < 1e-9
    assert abs(got.amplitude[0] / exact.amplitude - 1) < 1e-9
    assert abs(got.stick_fraction[0] * got.period[0] / exact.stick_time - 1) < 1e-9
    assert got.min_normal_force_ratio[0] == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("point", [CASE_V, CASE_II], ids=["case_V", "case_II"])
def test_rigid_contact_limit_is_the_one_dof_model(point):
    """gamma -> infinity: the 2-DOF cycle tends to the 1-DOF one at the rate 1/gamma (N =
    (L + P x)(1 - k sin^2/Q) + O(inertia), Q = k sin^2 + gamma k): the distance of period
    and amplitude at gamma = 1e2, 1e3, 1e4 falls 10-fold a decade (5-20 allowed).  A normal
    damper (zeta_y = 0.05) lets the contact mode that each stick excites decay; without
    one the motion stays quasi-periodic (benchmarks/agreement_2d.py)."""
    options = BatchOptions(rtol=1e-8, t_end=3000.0)
    one = simulate_batch([realise(**point)], options)
    gaps = []
    for gamma in (1e2, 1e3, 1e4):
        two = simulate_batch([realise(model="2d", gamma=gamma, zeta_y=0.05, **point)], options)
        assert two.response[0] == RESPONSE_CODES["stick_slip"]
        gaps.append(max(abs(two.period[0] / one.period[0] - 1), abs(two.amplitude[0] / one.amplitude[0] - 1)))
    assert gaps[0] < 3e-3
    assert 5 < gaps[0] / gaps[1] < 20 and 5 < gaps[1] / gaps[2] < 20


def test_blocks_are_bit_identical():
    reals = [realise(model="2d", gamma=g, zeta_y=z, **CASE_V) for g in (2.0, 20.0) for z in (0.0, 0.1)]
    whole = simulate_batch(reals).rows
    parts = np.concatenate([simulate_batch(reals[i:i + 1]).rows for i in range(len(reals))])
    np.testing.assert_array_equal(whole.view(np.uint64), parts.view(np.uint64))


def test_a_stick_that_never_ends_is_stuck():
    """The 1-DOF example of docs/nonlinear.md (0.7, -0.5, 0.05, eps = 0) with a stiff
    contact: the first stick's cone edges recede (both drift slopes < 0), the stick lasts
    to t_end, as in simulate, and the batch says stuck."""
    real = realise(model="2d", gamma=100.0, zeta_y=0.1, mu0=0.7, beta=-0.5, sigma=0.05, eps=0.0)
    got = simulate_batch([real], BatchOptions(t_end=60.0))
    assert got.response[0] == RESPONSE_CODES["stuck"]
    ref = simulate(real, t_end=60.0)
    assert ref.stick_intervals[-1, 1] == ref.stop_time


def test_bad_rows_and_starts():
    params = parameter_rows([realise(model="2d", gamma=1.0, **CASE_V)], 10.0)
    with pytest.raises(InputError, match="starts"):
        run_rows(params, np.zeros((1, 2)), BatchOptions())
    with pytest.raises(InputError, match="params"):
        run_rows(params[:, :5], np.zeros((1, 2)), BatchOptions())
    assert small_perturbation_starts(params).shape == (1, 4)


def test_an_unsettled_cycle_says_when_it_would_settle():
    """A 2-DOF cycle still converging at t_end: the least-squares trend of its
    cycle-to-cycle changes gives a length (times the 1.25 margin the sweep's line uses)
    at which it ends on the cycle."""
    real = realise(model="2d", mu0=0.5, beta=-0.2, sigma=3.0, theta=75.0, gamma=2.0, zeta_y=0.05)
    short = simulate_batch([real])
    assert short.response[0] == RESPONSE_CODES["unsettled"]
    suggested = short.dimensionless()["suggested_t_end"][0]
    assert 300 < suggested < 3000
    longer = simulate_batch([real], BatchOptions(t_end=1.25 * suggested))
    assert longer.response[0] == RESPONSE_CODES["stick_slip"]


def test_quasi_periodic_contact_motion_is_no_cycle():
    """Without a normal damper the contact mode that each stick excites never decays
    (Case V, gamma = 100): x repeats to 1e-3 or nearly so, y does not, and neither path
    calls it a cycle; with zeta_y = 0.05 both find the same one, normal amplitude included."""
    undamped = realise(model="2d", gamma=100.0, **CASE_V)
    assert simulate_batch([undamped], BatchOptions(t_end=600.0)).response[0] == RESPONSE_CODES["unsettled"]
    assert simulate(undamped, t_end=600.0).limit_cycle is None
    damped = realise(model="2d", gamma=100.0, zeta_y=0.05, **CASE_V)
    ref = simulate(damped, rtol=1e-8).limit_cycle
    got = simulate_batch([damped], BatchOptions(rtol=1e-8))
    assert ref is not None and got.response[0] == RESPONSE_CODES["stick_slip"]
    assert abs(got.amplitude_y[0] / ref.amplitude_y - 1) <= 1e-6
    assert ref.to_attrs()["amplitude_y"] == ref.amplitude_y
    assert "amplitude_y" not in simulate(realise(**CASE_V)).limit_cycle.to_attrs()  # 1-DOF: none


@pytest.mark.parametrize("theta, sigma", [(27.333333333333332, 0.9099), (131.33333333333334, 0.0869)])
def test_a_slow_decay_is_no_slip_cycle(theta, sigma):
    """Near the stability boundary of the damped pad (fig21's scene) steady sliding is
    stable but decays so slowly (|growth rate| T ~ 3e-4 a cycle, below the cycles' 1e-3
    tolerance) that any three cycles agree: both paths called it a `slip_cycle` at
    1e-3 of the start's amplitude. The changes do not fall from cycle to cycle (a
    drift, not a convergence), so neither path calls it a cycle; the sweep's estimate
    says how long the decay takes."""
    point = {"mu0": 0.5, "beta": -0.2, "gamma": 2.0, "theta": theta, "sigma": sigma, "zeta_x": 0.0707107,
             "zeta_y": 0.0707107}
    growth = evaluate_points("2d", ("growth_rate",), **{k: np.array([v]) for k, v in point.items()})["growth_rate"][0]
    assert -2e-4 < growth < 0
    real = realise(model="2d", **point)
    got = simulate_batch([real])
    assert got.response[0] == RESPONSE_CODES["unsettled"]
    assert simulate(real).limit_cycle is None
    assert got.dimensionless()["suggested_t_end"][0] > 1e4  # ln(1e4)/|growth| at least


def test_drift_against_convergence():
    """detect_limit_cycle's trend test (2-DOF runs), as the kernel's not_drifting: a
    geometric convergence that leaves less than the tolerance to go is a cycle, a steady
    change per cycle above 1e-2 of the tolerance is a drift, a change below it is none."""
    tol = 1e-3
    periods = np.ones(3)
    assert not _drifting(periods, np.array([1.0, 1.0004, 1.0006]), None, tol)  # changes 4e-4, 2e-4: 2e-4 to go
    assert _drifting(periods, 1e-3 * 0.9997 ** np.arange(3), None, tol)  # decay by 3e-4 a cycle
    assert _drifting(periods, 1e-3 * 1.0003 ** np.arange(3), None, tol)  # growth
    assert not _drifting(periods, 1e-3 * 0.999995 ** np.arange(3), None, tol)  # 5e-6 a cycle: below the floor
    assert _drifting(periods, np.ones(3), 1.0 + np.array([0.0, 3e-4, 6e-4]), tol)  # the normal amplitude drifts
    assert not _drifting(np.ones(2), np.array([1.0, 1.0005]), None, tol)  # one change: no trend
