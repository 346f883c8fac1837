"""Tests for sprag_atlas.simulate.integrate: the nonlinear runs against the linear atlas.

Consistency tolerance (issue #4, Sec. 5): the early growth rate of a small perturbation
(1e-6 .. 1e-9 of V) matches the atlas's growth_rate to 0.5 % (measured: 2e-5 .. 1.3e-3).
"""

import math

import numpy as np
import pytest

from sprag_atlas.errors import InputError
from sprag_atlas.models import point
from sprag_atlas.simulate import integrate
from sprag_atlas.simulate.integrate import (
    EVENT_DRIVEN,
    IntegrationError,
    STATUS_COMPLETED,
    STATUS_LOSS_OF_CONTACT,
    early_growth_rate,
    simulate,
)
from sprag_atlas.simulate.realise import linear_eigenvalues_1d, realise

GROWTH_TOLERANCE = 5e-3

UNSTABLE = [
    # (atlas point, fit window [tau], run length, perturbation): Case V, Case II, 2-DOF flutter
    (dict(model="1d", mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9), (5, 55), 60, 1e-6),
    (dict(model="1d", mu0=0.7, beta=-2.0, sigma=0.3, eps=0.4), (2, 5), 5.5, 1e-9),
    (dict(model="2d", mu0=0.7, beta=-0.3, sigma=0.3, eps=2.0, gamma=1.0), (5, 80), 80, 1e-6),
]


@pytest.mark.parametrize("method", [EVENT_DRIVEN, "LSODA"])
@pytest.mark.parametrize("params,window,t_end,perturbation", UNSTABLE)
def test_early_growth_matches_the_atlas(params, window, t_end, perturbation, method):
    r = realise(**params)
    res = simulate(r, method=method, rtol=1e-10, t_end=t_end, perturbation=perturbation, output_step=0.01)
    atlas = point(**params)["growth_rate"]
    measured = early_growth_rate(res, *window)
    assert abs(measured / atlas - 1) < GROWTH_TOLERANCE
    if params["model"] == "1d":  # and the closed form of Eq. 38, derived independently
        closed = linear_eigenvalues_1d(params["mu0"], params["beta"], params["eps"], params["sigma"])[0].real
        assert abs(measured / closed - 1) < GROWTH_TOLERANCE


STABLE = [
    dict(model="1d", mu0=0.7, beta=0.3, sigma=0.3, eps=0.5),  # Case IV, spiral-in
    dict(model="1d", mu0=0.7, beta=5.0, sigma=0.3, eps=0.5),  # Case III, sink
    dict(model="2d", mu0=0.7, beta=0.5, sigma=0.3, eps=0.5, gamma=1.0),
]


@pytest.mark.parametrize("method", [EVENT_DRIVEN, "LSODA", "Radau"])
@pytest.mark.parametrize("params", STABLE)
def test_stable_runs_decay_to_steady_sliding(params, method):
    assert point(**params)["growth_rate"] < 0
    r = realise(**params)
    res = simulate(r, method=method, rtol=1e-8, t_end=80, perturbation=0.05)
    assert res.status == STATUS_COMPLETED and res.limit_cycle is None
    u = np.abs(res.displacement - r.steady_displacement)
    v = np.abs(res.velocity)
    first = u[res.time < 5].max()
    last = u[res.time > 70].max()
    assert last < 1e-2 * first
    assert v[res.time > 70].max() < 1e-2 * v[res.time < 5].max()
    assert not res.sticking[res.time > 10].any()


def test_case_v_reaches_a_stick_slip_limit_cycle():
    r = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9)
    res = simulate(r, method=EVENT_DRIVEN, rtol=1e-8, t_end=150, perturbation=0.5)
    cyc = res.limit_cycle
    assert res.status == STATUS_COMPLETED and cyc is not None
    assert 0 < cyc.stick_fraction < 0.5
    # the velocity reaches V on every cycle and sticks there
    late = res.time > cyc.start_time
    assert res.velocity[late].max() >= r.belt_speed
    assert res.sticking[late].any() and np.all(res.velocity[late & res.sticking] == r.belt_speed)
    # period between the linear one (2 pi / 1.98 = 3.17) and twice it: stick-slip slows it
    assert 2 * math.pi / 1.9842 < cyc.period < 2 * 2 * math.pi / 1.9842
    # same cycle with the smooth law at alpha = 100: within 1 % in period, 3 % in amplitude
    smooth = simulate(r, method="LSODA", rtol=1e-8, t_end=150, perturbation=0.5).limit_cycle
    assert smooth is not None
    assert smooth.period == pytest.approx(cyc.period, rel=1e-2)
    assert smooth.amplitude == pytest.approx(cyc.amplitude, rel=3e-2)


def test_event_driven_switching_is_exact():
    r = realise(mu0=0.7, beta=-2.0, sigma=0.3, eps=0.9)
    res = simulate(r, method=EVENT_DRIVEN, rtol=1e-10, t_end=60, output_step=0.01)
    assert res.stick_intervals.shape[0] > 3
    stick = res.sticking
    # while sticking: moving with the belt exactly, and the friction inside the cone
    assert np.all(res.velocity[stick] == r.belt_speed)
    assert np.all(np.abs(res.friction_coefficient[stick]) <= r.law.mu_static * (1 + 1e-12))
    # stick ends on the cone: K x = mu_s (L + P x) (closed form, 1-DOF)
    K, P, L = r.sliding_stiffness, r.coupling_stiffness, r.preload
    x_exit = r.law.mu_static * L / (K - r.law.mu_static * P)
    ends = res.stick_intervals[:-1, 1]
    starts = res.stick_intervals[:-1, 0]
    x_at = np.interp(starts, res.time, res.displacement)  # start of each stick (sampled: loose)
    x_end = x_at + r.belt_speed * (ends - starts)
    np.testing.assert_allclose(x_end, x_exit, rtol=2e-2)
    # the Poincare section crossings are ordered and the cycle is found
    assert np.all(np.diff(res.section_times) > 0)
    assert res.limit_cycle is not None and res.limit_cycle.stick_fraction > 0


@pytest.mark.parametrize("method", [EVENT_DRIVEN, "DOP853"])
def test_loss_of_contact_stops_the_run(method):
    # Case V at eps = 0.5: the oscillation grows until N = L + k x sin cos reaches 0
    r = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.5)
    res = simulate(r, method=method, rtol=1e-8, t_end=300)
    assert res.status == STATUS_LOSS_OF_CONTACT
    assert "loss of contact" in res.message and "no longer holds" in res.message
    assert 30 < res.stop_time < 300 and res.time[-1] <= res.stop_time
    assert np.all(res.normal_force_ratio > 0)
    x_stop = -r.preload / r.coupling_stiffness  # where N = 0
    assert res.displacement[-1] == pytest.approx(x_stop, rel=0.1)
    assert res.limit_cycle is None


def test_two_dof_event_driven_and_smooth_agree():
    # 2-DOF at gamma = 20: the sliding mode grows into stick-slip while the weakly unstable
    # vertical mode (Re = 3e-4) modulates it: quasi-periodic, so no limit cycle at 1e-3,
    # but the mean period over the last cycles must agree between the two methods.
    params = dict(model="2d", mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9, gamma=20.0)
    r = realise(**params)
    ev = simulate(r, method=EVENT_DRIVEN, rtol=1e-8, t_end=120, perturbation=0.5)
    sm = simulate(r, method="LSODA", rtol=1e-8, t_end=120, perturbation=0.5)
    for res in (ev, sm):
        assert res.status == STATUS_COMPLETED
        assert res.vertical is not None and res.vertical.shape == res.time.shape
        assert np.all(res.normal_force_ratio > 0)
    assert ev.stick_intervals.shape[0] > 5
    assert np.all(ev.velocity[ev.sticking] == r.belt_speed)
    p_ev = np.diff(ev.section_times)[-8:].mean()
    p_sm = np.diff(sm.section_times)[-8:].mean()
    assert p_sm == pytest.approx(p_ev, rel=1e-2)


def test_bad_options_and_failure():
    r = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9)
    for kwargs, field in [(dict(method="Euler"), "method"), (dict(rtol=0.0), "rtol"), (dict(t_end=-1), "t_end"),
                          (dict(perturbation=2.0), "perturbation"), (dict(output_step=1e3), "output_step")]:
        with pytest.raises(InputError) as err:
            simulate(r, **kwargs)
        assert err.value.field == field


def test_a_failed_integration_raises(monkeypatch):
    r = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9)
    real_solve = integrate.solve_ivp

    def failing(*args, **kwargs):
        sol = real_solve(*args, **kwargs)
        sol.status = -1
        sol.message = "Required step size is less than spacing between numbers."
        return sol

    monkeypatch.setattr(integrate, "solve_ivp", failing)
    for method in ("RK45", EVENT_DRIVEN):
        with pytest.raises(IntegrationError, match="step size"):
            simulate(r, method=method, t_end=5)


def test_stiction_sprag_sticks_for_good():
    # sigma = 0.05, eps = 0: steady sliding exists (k cos^2 (1 - mu0 tan) + k2 = 1 > 0) but with
    # mu_s = 1.02 > mu0 the same stiffness is negative: once stuck, static friction grows
    # faster than the spring force and the stick never ends (sprag under stiction).
    r = realise(mu0=0.7, beta=-0.5, sigma=0.05, eps=0.0)
    k_static = r.sliding_stiffness - r.law.mu_static * r.coupling_stiffness
    assert k_static < 0 < r.sliding_stiffness - r.mu0 * r.coupling_stiffness
    res = simulate(r, method=EVENT_DRIVEN, t_end=50)
    assert res.status == integrate.STATUS_STUCK and "never ends" in res.message
    t_stuck = res.stick_intervals[-1, 0]
    assert res.stick_intervals[-1, 1] == pytest.approx(50.0)
    late = res.time > t_stuck
    assert np.all(res.velocity[late] == r.belt_speed) and np.all(res.sticking[late])


#: the stuck sprag above with a stiff contact (tests/test_batch_2d.py's stuck point): the first
#: stick's cone edges recede and it lasts to t_end
STUCK_2D = dict(model="2d", gamma=100.0, zeta_y=0.1, mu0=0.7, beta=-0.5, sigma=0.05, eps=0.0)


def test_a_2dof_stick_that_never_ends_is_stuck_as_the_batch_says():
    # simulate --model 2d said "completed" for this run, where the batched runs say stuck
    r = realise(**STUCK_2D)
    assert integrate._System(r).never_unsticks()
    res = simulate(r, method=EVENT_DRIVEN, t_end=60)
    assert res.status == integrate.STATUS_STUCK == "stuck" and "never ends" in res.message
    assert res.stick_intervals[-1, 1] == res.stop_time == pytest.approx(60.0)
    assert f"stuck from t = {res.stick_intervals[-1, 0]:.6g} s on" in res.message
    # a 2-DOF stick whose edges do not both recede, still on at t_end, has completed the run
    # (Case V with a contact, gamma = 20: its first stick is 85.66 ... 85.82 tau)
    cut = simulate(realise(model="2d", gamma=20.0, zeta_y=0.05, mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9), t_end=85.75)
    assert cut.stick_intervals[-1, 1] == cut.stop_time and cut.status == STATUS_COMPLETED


def test_the_stuck_test_is_the_batched_kernels():
    """_System.never_unsticks is the 2-DOF kernel's never_unsticks, decision for decision, over
    random 2-DOF realisations (the two paths' rows of the same runs)."""
    from hypothesis import given, settings, strategies as st

    from sprag_atlas.simulate import _batch_kernels_2d as K2
    from sprag_atlas.simulate.batch import parameter_rows

    @settings(max_examples=150, deadline=None, derandomize=True)
    @given(mu0=st.floats(0.3, 1.2), sigma=st.floats(-2.0, 0.0).map(lambda e: 10.0**e), eps=st.floats(-1.0, 0.5),
           gamma=st.floats(0.0, 3.0).map(lambda e: 10.0**e), beta=st.floats(-2.0, 2.0))
    def same(mu0, sigma, eps, gamma, beta):
        try:
            r = realise(model="2d", mu0=mu0, sigma=sigma, eps=eps, gamma=gamma, beta=beta)
        except InputError:
            return
        stuck = bool(integrate._System(r).never_unsticks())
        assert stuck == bool(K2.never_unsticks(parameter_rows([r], 10.0)[0]))
        seen.add(stuck)

    seen = set()
    same()
    assert seen == {True, False}  # (both decisions drawn: about 1 point in 5 is stuck)
    r = realise(**STUCK_2D)
    assert K2.never_unsticks(parameter_rows([r], 10.0)[0])


# ------------------------------------------------------------- bounded runs (issue 10, part 4)
def test_sample_count_is_exact():
    # the old float count, floor(t_end/step + 1e-9) + 1, on ordinary values
    assert integrate.sample_count(300.0, 0.05) == 6001 and integrate.sample_count(60.0, 0.01) == 6001
    assert integrate.sample_count(1e12, 0.05) == 2 * 10**13
    n = integrate.sample_count(1e300, 1e-300)  # float division: inf; int(inf) raised OverflowError
    assert isinstance(n, int) and 10**599 < n < 10**601
    assert integrate.sample_bytes("1d", 10) == 490 and integrate.sample_bytes("2d", 10) == 650


@pytest.mark.timeout(30)
@pytest.mark.parametrize("kwargs", [dict(t_end=1e12), dict(output_step=1e-300), dict(t_end=10, max_samples=200)])
def test_too_many_samples_raise_before_allocating(kwargs):
    r = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9)
    with pytest.raises(InputError) as err:
        simulate(r, **kwargs)
    assert err.value.field == "output_step" and "max_samples" in err.value.message


@pytest.mark.timeout(120)
@pytest.mark.parametrize("method", integrate.METHODS)
def test_step_budget_is_exact_for_every_method(method):
    r = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9)
    done = simulate(r, method=method, t_end=10)
    assert done.steps > 10
    assert simulate(r, method=method, t_end=10, max_steps=done.steps).status == STATUS_COMPLETED
    with pytest.raises(InputError) as err:
        simulate(r, method=method, t_end=10, max_steps=done.steps - 1)
    assert err.value.field == "max_steps"
    assert err.value.message.startswith(f"the integration took more than {done.steps - 1} steps by t = ")


@pytest.mark.timeout(60)
def test_step_budget_counts_the_closed_form_stick_phases():
    # the stuck sprag of test_stiction_sprag_sticks_for_good ends in one stick phase that
    # never ends: it is one step (closed form), not a run without steps
    r = realise(mu0=0.7, beta=-0.5, sigma=0.05, eps=0.0)
    done = simulate(r, method=EVENT_DRIVEN, t_end=50)
    assert done.status == integrate.STATUS_STUCK
    with pytest.raises(InputError):
        simulate(r, method=EVENT_DRIVEN, t_end=50, max_steps=done.steps - 1)


@pytest.mark.timeout(30)
@pytest.mark.parametrize("method", [m for m in integrate.METHODS if m != "Radau"])
def test_stiff_contact_is_refused_up_front(method):
    # gamma = 1e8: the vertical mode (1.8e4 rad/tau) caps the step at 8.6e-5, so t_end = 300
    # needs 3.5e6 steps; before, the default method ran for more than 90 s
    r = realise(model="2d", mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9, gamma=1e8)
    with pytest.raises(InputError) as err:
        simulate(r, method=method)
    assert err.value.field == "max_steps" and "needs at least 3486911 steps" in err.value.message
    # the physics names parameters (issue 26); the command line shows "--model 1d", "--method Radau"
    assert "`model=1d`" in err.value.message and "`method=Radau`" in err.value.message


@pytest.mark.timeout(120)
def test_radau_steps_over_a_stiff_contact_to_the_rigid_limit():
    # Radau (L-stable) is let step over the gamma = 1e8 contact mode (1.8e4 rad/tau, 9200x the
    # sliding mode): 29,000 steps instead of > 3.5e6, and the limit cycle is the rigid-contact
    # limit, the 1-DOF model's (measured: 1e-9 in period, 5e-8 in amplitude)
    stiff = simulate(realise(model="2d", mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9, gamma=1e8), method="Radau")
    rigid = simulate(realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9), method="Radau")
    assert stiff.status == STATUS_COMPLETED and stiff.steps < 50_000
    assert stiff.limit_cycle.period == pytest.approx(rigid.limit_cycle.period, rel=1e-7)
    assert stiff.limit_cycle.amplitude == pytest.approx(rigid.limit_cycle.amplitude, rel=1e-6)


@pytest.mark.timeout(60)
def test_progress_is_called_with_the_time_in_tau():
    r = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9, mass=4.0)  # time scale 2 s
    seen = []
    res = simulate(r, t_end=20, progress=seen.append)
    assert len(seen) == res.steps and seen == sorted(seen) and 0 <= seen[0] and 19 < seen[-1] < 20


@pytest.mark.parametrize("kwargs,field", [(dict(max_steps=0), "max_steps"), (dict(max_steps=2.5), "max_steps"),
                                          (dict(max_steps=True), "max_steps"), (dict(max_samples=-1), "max_samples")])
def test_bad_limits(kwargs, field):
    r = realise(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9)
    with pytest.raises(InputError) as err:
        simulate(r, t_end=1, **kwargs)
    assert err.value.field == field


# ------------------------------------- the event-driven phases (issue 11: small functions, one each)
def _phases(**params):
    r = realise(**{**dict(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9), **params})
    options = integrate._check_options(r, EVENT_DRIVEN, 1e-8, 10.0, 0.01, 0.05, 10**5, 10**7)
    return r, integrate._EventDriven(integrate._prepare(r, options, None))


def test_landing_where_the_contact_is_lost_stops_the_run():
    # a branch no whole run above reaches: w = 0 reached at N <= 0
    r, phases = _phases()
    x_lost = -2.0 * r.preload / r.coupling_stiffness  # N = L + P x < 0
    phase = phases.land(1.5, np.array([x_lost, r.belt_speed]), 1.0)
    assert phase.stop.status == STATUS_LOSS_OF_CONTACT and phase.stop.time == 1.5
    assert "loss of contact at t = 1.5 s" in phase.stop.message


def test_a_slip_started_on_the_wrong_side_comes_back_and_takes_the_other():
    # at w = 0 past the cone's upper edge (K x > mu_s N) a slip with sgn(w) = -1 makes w grow
    # instead: the short step off the surface lands back on it, and the slip goes on with +1
    r, phases = _phases()
    sysm, mu_s = phases.system, r.law.mu_static
    x = 2.0 * mu_s * r.preload / (sysm.K - mu_s * sysm.P)
    start = integrate._Phase(0.0, np.array([x, r.belt_speed]), "slip", -1.0)
    phase, off = phases.step_off(start, sysm.slip_rhs(-1.0))
    assert not off and phase.stop is None
    assert phase.state == "slip" and phase.sign == 1.0 and phase.z[1] == r.belt_speed
    assert phase.t == pytest.approx(phases.h0)
    # and inside the cone the same step lands in a stick
    inside = integrate._Phase(0.0, np.array([r.steady_displacement, r.belt_speed]), "slip", -1.0)
    phase, off = phases.step_off(inside, sysm.slip_rhs(-1.0))
    assert not off and phase.state == "stick"


def test_a_closed_form_stick_ends_on_the_cone():
    r, phases = _phases(beta=-2.0)
    sysm, mu_s = phases.system, r.law.mu_static
    x_exit = mu_s * r.preload / (sysm.K - mu_s * sysm.P)  # K x = mu_s (L + P x)
    phase = phases.stick_one_dof(integrate._Phase(0.0, np.array([r.steady_displacement, r.belt_speed]), "stick", 1.0))
    assert phase.state == "slip" and phase.sign == 1.0 and phase.stop is None
    assert phase.z[0] == pytest.approx(x_exit, rel=1e-14) and phase.z[1] == r.belt_speed
    assert phase.t == pytest.approx((x_exit - r.steady_displacement) / r.belt_speed, rel=1e-14)
    assert phases.record.sticks == [(0.0, phase.t)] and phases.run.budget.steps == 1
