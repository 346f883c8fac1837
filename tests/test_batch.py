"""The batched integrator (sprag_atlas.simulate.batch) against the scipy reference
(sprag_atlas.simulate.integrate.simulate) and against the closed-form classical cycle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sprag_atlas.errors import InputError
from sprag_atlas.simulate import _batch_kernels as K
from sprag_atlas.simulate import realise, simulate
from sprag_atlas.simulate.batch import (
    RESPONSE_CODES,
    BatchOptions,
    parameter_rows,
    run_rows,
    sampled_rows,
    simulate_batch,
    small_perturbation_starts,
)
from sprag_atlas.simulate.classical import classical_cycle, classical_rows

# the paper's Fig. 15 (Case V) and Fig. 16 (Case II) points, (mu0, beta, sigma) = (0.7, ., 0.3)
CASE_V = {"mu0": 0.7, "beta": -0.1, "sigma": 0.3, "eps": 0.9}
CASE_II = {"mu0": 0.7, "beta": -2.0, "sigma": 0.3, "eps": 0.4}


def _assert_matches(batch, i, cycle, rtol):
    """Period and amplitude within 10 rtol of the scipy reference's limit cycle."""
    assert batch.response[i] == RESPONSE_CODES["stick_slip" if cycle.stick_fraction > 0 else "slip_cycle"]
    assert abs(batch.period[i] / cycle.period - 1.0) <= 10 * rtol
    assert abs(batch.amplitude[i] / cycle.amplitude - 1.0) <= 10 * rtol
    assert abs(batch.stick_fraction[i] - cycle.stick_fraction) <= 100 * rtol
    # simulate takes the velocity amplitude from samples 0.05 tau apart
    assert abs(batch.velocity_amplitude[i] / cycle.velocity_amplitude - 1.0) <= 2e-3


@pytest.mark.parametrize("point", [CASE_V, CASE_II], ids=["fig15_case_V", "fig16_case_II"])
@pytest.mark.parametrize("rtol", [1e-6, 1e-8])
def test_event_driven_matches_simulate(point, rtol):
    real = realise(**point)
    reference = simulate(real, rtol=rtol).limit_cycle
    assert reference is not None
    _assert_matches(simulate_batch([real], BatchOptions(rtol=rtol)), 0, reference, rtol)


@pytest.mark.parametrize("method", ["DOP853", "LSODA"])
def test_smooth_matches_simulate(method):
    """The smooth law (Eq. 53 at alpha = 100 s/m) against scipy's own methods."""
    rtol = 1e-7
    real = realise(**CASE_V)
    reference = simulate(real, method=method, rtol=rtol).limit_cycle
    batch = simulate_batch([real], BatchOptions(method="smooth", rtol=rtol))
    assert abs(batch.period[0] / reference.period - 1.0) <= 10 * rtol
    assert abs(batch.amplitude[0] / reference.amplitude - 1.0) <= 10 * rtol


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(eps=st.floats(0.2, 1.2), beta=st.floats(-2.0, -0.05), sigma=st.floats(0.2, 2.0))
def test_event_driven_matches_simulate_anywhere(eps, beta, sigma):
    """Random unstable 1-DOF points: the same outcome as simulate, and the same cycle."""
    try:
        real = realise(mu0=0.7, beta=beta, sigma=sigma, eps=eps)
    except InputError:  # no steady sliding here
        return
    rtol = 1e-7
    ref = simulate(real, rtol=rtol)
    batch = simulate_batch([real], BatchOptions(rtol=rtol))
    if ref.status == "contact_lost":
        assert batch.response[0] == RESPONSE_CODES["contact_lost"]
    elif ref.limit_cycle is not None:
        _assert_matches(batch, 0, ref.limit_cycle, rtol)
    else:
        assert batch.response[0] == RESPONSE_CODES["unsettled"]


def test_blocks_are_bit_identical():
    """Each run is independent: a batch cut into pieces gives the same bits."""
    reals = [realise(mu0=0.7, beta=b, sigma=0.3, eps=e) for b in (-0.1, -1.0, 0.3) for e in (0.4, 0.9)]
    options = BatchOptions()
    whole = simulate_batch(reals, options).rows
    parts = np.concatenate([simulate_batch(reals[i:i + 2], options).rows for i in range(0, len(reals), 2)])
    np.testing.assert_array_equal(whole.view(np.uint64), parts.view(np.uint64))


def test_stable_point_settles_on_steady_sliding():
    """beta > 0: the perturbation decays at the atlas's growth rate (Eq. 38); the run stops
    once within 1e-6 of steady sliding, after about ln(0.01/1e-6)/|Re lambda| tau."""
    real = realise(mu0=0.7, beta=0.5, sigma=0.3, eps=0.9)
    batch = simulate_batch([real])
    assert batch.response[0] == RESPONSE_CODES["steady_sliding"]
    growth = -0.5 * 0.5 * (1 + real.delta) / (1 + real.eps * real.delta)
    settle = batch.dimensionless()["settle_time"][0]
    assert 0.5 < settle / (math.log(0.01 / 1e-6) / -growth) < 2.0


def test_early_stop_changes_nothing_beyond_tolerance():
    real = realise(**CASE_II)
    full = simulate_batch([real], BatchOptions(stop_tolerance=0.0))
    early = simulate_batch([real])
    assert early.rows[0, K.R_STOP_TIME] < 0.5 * full.rows[0, K.R_STOP_TIME]
    assert abs(early.period[0] / full.period[0] - 1) < 1e-5
    assert abs(early.amplitude[0] / full.amplitude[0] - 1) < 1e-5


@pytest.mark.parametrize("rtol", [1e-12, 1e-13])
@pytest.mark.parametrize("system", [(1.3, 2.7, 0.9, 0.4, 0.6, 0.35), (1.0, 1.0, 1.0, 2.0, 0.5, 0.1),
                                    (0.2, 40.0, 3.0, 0.05, 0.9, 0.8)])
def test_classical_stick_slip_cycle(system, rtol):
    """theta -> 0 and the step law: period, amplitude, stick time of the closed form to 1e-9."""
    exact = classical_cycle(*system)
    params, starts = classical_rows(*system, t_end=8 * exact.period / math.sqrt(system[0] / system[1]))
    got = run_rows(params, starts, BatchOptions(rtol=rtol, t_end=1.0, stop_tolerance=0.0))
    assert got.response[0] == RESPONSE_CODES["stick_slip"]
    assert abs(got.period[0] / exact.period - 1) < 1e-9
    assert abs(got.amplitude[0] / exact.amplitude - 1) < 1e-9
    assert abs(got.stick_fraction[0] * got.period[0] / exact.stick_time - 1) < 1e-9
    assert abs(got.velocity_amplitude[0] / exact.velocity_amplitude - 1) < 1e-9


def test_classical_closed_form_against_quadrature():
    """The closed form's slip time is where x' = V again: checked by bisection on the
    harmonic slip solution written out independently."""
    m, k, L, V, ms, mk = 1.3, 2.7, 0.9, 0.4, 0.6, 0.35
    c = classical_cycle(m, k, L, V, ms, mk)
    w = math.sqrt(k / m)
    xs, xk = ms * L / k, mk * L / k

    def v(t):
        return -(xs - xk) * w * math.sin(w * t) + V * math.cos(w * t)

    lo, hi = 1.5 * math.pi / w, 2 * math.pi / w  # v rises back through V in the last quarter
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if v(mid) < V else (lo, mid)
    assert abs(lo + c.stick_time - c.period) < 1e-12


def test_bad_options():
    with pytest.raises(InputError, match="method"):
        BatchOptions(method="RK45")
    with pytest.raises(InputError, match="rtol"):
        BatchOptions(rtol=1.0)
    with pytest.raises(InputError, match="cycles"):
        BatchOptions(cycles=0)
    with pytest.raises(InputError, match="perturbation"):
        small_perturbation_starts(parameter_rows([realise(**CASE_V)], 10.0), 0.0)
    with pytest.raises(InputError, match="model"):  # one batch, one model
        parameter_rows([realise(**CASE_V), realise(model="2d", gamma=1.0, **CASE_V)], 10.0)


@pytest.mark.parametrize("point", [CASE_V, CASE_II], ids=["fig15_case_V", "fig16_case_II"])
def test_sampled_velocity_is_simulates_time_series(point):
    """x' sampled from the dense output (and V while sticking) follows simulate's time
    series at the same output step, to 1e-6 of V at rtol 1e-9 over 60 tau."""
    real = realise(**point)
    ref = simulate(real, rtol=1e-9, t_end=60.0)
    params = parameter_rows([real], 60.0)
    _, velocity = sampled_rows(params, small_perturbation_starts(params), BatchOptions(rtol=1e-9, t_end=60.0),
                                    0.05)
    assert velocity.shape == (1, ref.velocity.size) and not np.isnan(velocity).any()
    assert np.max(np.abs(velocity[0] - ref.velocity)) < 1e-6 * real.belt_speed
    sticking = ref.sticking & (np.abs(ref.velocity - real.belt_speed) == 0)
    np.testing.assert_array_equal(velocity[0, sticking], real.belt_speed)
    with pytest.raises(InputError, match="output_step"):
        sampled_rows(params, small_perturbation_starts(params), BatchOptions(t_end=60.0), 100.0)


def test_contact_loss_as_simulate():
    """Case II below eps ~ 0.28 loses contact (the fig17 scene's note): both paths stop at
    N = 0, at the same time to 10 rtol, with min N/L = 0."""
    real = realise(mu0=0.7, beta=-2.0, sigma=0.3, eps=0.2)
    ref = simulate(real)
    batch = simulate_batch([real])
    assert ref.status == "contact_lost" and batch.response[0] == RESPONSE_CODES["contact_lost"]
    assert abs(batch.rows[0, K.R_STOP_TIME] / ref.stop_time - 1) < 1e-5
    assert batch.min_normal_force_ratio[0] == 0.0


def test_a_stick_that_never_ends_is_stuck():
    """K - mu_s P <= 0 <= K + mu_s P: the static friction mu_s N grows as fast as the spring
    force, so a stick started on the belt never reaches the cone's edge."""
    params, starts = classical_rows(1.0, 1.0, 1.0, 0.5, 0.6, 0.3, t_end=50.0)
    params[0, K.P_P] = 2.0  # K - mu_s P = 1 - 1.2 < 0, K + mu_s P > 0
    got = run_rows(params, starts, BatchOptions(t_end=1.0))
    assert got.response[0] == RESPONSE_CODES["stuck"]
    assert got.rows[0, K.R_STOP_TIME] == params[0, K.P_T_STOP]


# ---------------------------------------------------------------- dampers (issue 27 item 6)
@pytest.mark.parametrize("system, damping", [((1.0, 1.0, 1.0, 0.1, 0.6, 0.3), 0.05),
                                             ((1.0, 1.0, 1.0, 0.1, 0.6, 0.3), 0.3),
                                             ((0.2, 40.0, 3.0, 0.05, 0.9, 0.4), 0.5),
                                             ((1.3, 2.7, 0.9, 0.1, 0.6, 0.35), 0.2)])
def test_damped_classical_cycle(system, damping):
    """theta -> 0, the step law and a damper c: the kernel's cycle is the damped slip's
    (solved without steps or events, classical.py) to 1e-9."""
    exact = classical_cycle(*system, damping=damping)
    params, starts = classical_rows(*system, t_end=8 * exact.period / math.sqrt(system[0] / system[1]),
                                    damping=damping)
    got = run_rows(params, starts, BatchOptions(rtol=1e-12, t_end=1.0, stop_tolerance=0.0))
    assert got.response[0] == RESPONSE_CODES["stick_slip"]
    assert abs(got.period[0] / exact.period - 1) < 1e-9
    assert abs(got.amplitude[0] / exact.amplitude - 1) < 1e-9
    assert abs(got.stick_fraction[0] * got.period[0] / exact.stick_time - 1) < 1e-9
    assert abs(got.velocity_amplitude[0] / exact.velocity_amplitude - 1) < 1e-9


def test_damped_closed_form_tends_to_the_undamped_one():
    """c -> 0: the damped solution (its own formulas) tends to the undamped closed form, at
    the rate c (checked at c = 1e-4 and 1e-6: the distance falls 100-fold)."""
    system = (1.0, 1.0, 1.0, 0.1, 0.6, 0.3)
    undamped = classical_cycle(*system)
    gaps = []
    for c in (1e-4, 1e-6):
        damped = classical_cycle(*system, damping=c)
        gaps.append(max(abs(damped.period / undamped.period - 1), abs(damped.amplitude / undamped.amplitude - 1),
                        abs(damped.stick_time / undamped.stick_time - 1)))
    assert gaps[0] < 1e-3 and 50 < gaps[0] / gaps[1] < 200


@pytest.mark.parametrize("system, damping, why", [((1.3, 2.7, 0.9, 0.4, 0.6, 0.35), 0.05, "decays"),
                                                  ((1.0, 1.0, 1.0, 0.1, 0.6, 0.3), 2.5, "overdamped")])
def test_damping_that_kills_the_cycle_is_said(system, damping, why):
    """Where the damped slip never returns to V there is no cycle, and the kernel settles
    on steady sliding too (the step law's slip is stable once damped)."""
    with pytest.raises(InputError, match=why):
        classical_cycle(*system, damping=damping)
    params, starts = classical_rows(*system, t_end=200.0, damping=damping)
    got = run_rows(params, starts, BatchOptions(t_end=1.0))
    assert got.response[0] not in (RESPONSE_CODES["stick_slip"], RESPONSE_CODES["slip_cycle"])


@pytest.mark.parametrize("point", [CASE_V, CASE_II], ids=["fig15_case_V", "fig16_case_II"])
@pytest.mark.parametrize("zeta_x", [0.01, 0.3])
def test_damped_runs_match_simulate(point, zeta_x):
    """The damper in both integrators: the same outcome and cycle (Case V at zeta_x = 0.3
    is linearly stable: growth rate 0.054 - 0.3 < 0, and both settle on steady sliding)."""
    real = realise(**point, zeta_x=zeta_x)
    rtol = 1e-8
    ref = simulate(real, rtol=rtol)
    batch = simulate_batch([real], BatchOptions(rtol=rtol))
    if ref.limit_cycle is None:
        assert batch.response[0] == RESPONSE_CODES["steady_sliding"]
        assert np.max(np.abs(ref.displacement[-100:] / real.steady_displacement - 1)) < 1e-6
    else:
        _assert_matches(batch, 0, ref.limit_cycle, rtol)
    assert (ref.limit_cycle is None) == (point is CASE_V and zeta_x == 0.3)


def test_undamped_rows_have_no_damper():
    """zeta_x = 0 (the default) is c_x = +0.0 in the kernels' rows: the branch that adds the
    damper's force is not taken, so undamped runs do today's arithmetic."""
    rows = parameter_rows([realise(**CASE_V), realise(**CASE_V, zeta_x=0.0)], 300.0)
    assert np.all(rows[:, K.P_CX] == 0.0) and not np.signbit(rows[:, K.P_CX]).any()
    assert parameter_rows([realise(**CASE_V, zeta_x=0.25)], 300.0)[0, K.P_CX] == 0.5  # 2 zeta sqrt(m k2)


def test_an_unsettled_decay_says_when_it_would_settle():
    """issue 28: a linearly stable run still decaying at t_end (beta = 0.02: growth rate
    -0.0108 per tau) is unsettled, and its own trend (the deviation at the end, at the
    linear growth rate) gives the run length that settles it: that run settles, one of
    0.8 of it does not."""
    real = realise(mu0=0.7, beta=0.02, sigma=0.3, eps=0.9)
    short = simulate_batch([real])
    assert short.response[0] == RESPONSE_CODES["unsettled"]
    suggested = short.dimensionless()["suggested_t_end"][0]
    assert 300 < suggested < 3000
    assert simulate_batch([real], BatchOptions(t_end=suggested)).response[0] == RESPONSE_CODES["steady_sliding"]
    assert simulate_batch([real], BatchOptions(t_end=0.8 * suggested)).response[0] == RESPONSE_CODES["unsettled"]
    settled = simulate_batch([realise(**CASE_V)]).dimensionless()
    assert np.isnan(settled["suggested_t_end"][0])  # only unsettled runs get one


# ------------------------------------------------------- a friction table as the law (issue 27)
def _table_point(model="1d", **extra):
    """Case V realised on the sample friction table (sweeps/pad_friction.csv) at V = 0.1 m/s,
    where it falls, its curve scaled to mu0 = 0.7."""
    from sprag_atlas.scenes import read_friction_table

    from conftest import REPO

    rows = read_friction_table(REPO / "sweeps" / "pad_friction.csv")
    return realise(**CASE_V, model=model, friction_table=rows, belt_speed=0.1, **extra)


def test_a_table_rows_level_is_the_table_laws_own():
    """The kernels' law of a row with a friction table (MODE_TABLE) is TableLaw.level_scalar's,
    bit for bit (the same scaled cubics, the same interval, the same Horner arithmetic), at
    the rows, between them and past both ends, odd in w; the slope is the cubic's derivative
    (0 where the table is held)."""
    from sprag_atlas.simulate.batch import kernel_rows, table_rows

    real = _table_point()
    law = real.law
    assert law.scale != 1.0  # scaled, as an atlas point's run scales it
    row = kernel_rows(parameter_rows([real], 300.0), table_rows([law]), "event-driven")[0]
    assert row[K.P_TABLE] == K.N_PARAMS and row[K.P_MU_S] == law.mu_static
    speeds = np.concatenate([law.table.speed, np.linspace(0.0, 5.0, 2001), [1e-300, np.nextafter(0.2, 0.0), 9.0]])
    got = [K.friction(K.MODE_TABLE, 1.0, row, a) for a in speeds]
    assert [g[0] for g in got] == [law.level_scalar(a) for a in speeds]
    assert [K.friction(K.MODE_TABLE, -1.0, row, -a)[0] for a in speeds] == [-law.level_scalar(a) for a in speeds]
    inside = (speeds > 0.0) & (speeds < 4.0)
    assert np.allclose([g[1] for g, i in zip(got, inside) if i], law.slope(speeds[inside]), rtol=1e-12, atol=1e-15)
    assert K.table_slope(row, 4.5) == 0.0
    # the law of a row's run: the table's where the row has one and the limit law runs
    eq53 = parameter_rows([realise(**CASE_V)], 300.0)[0]
    assert K.row_mode(K.MODE_LIMIT, row) == K.MODE_TABLE and K.row_mode(K.MODE_LIMIT, eq53) == K.MODE_LIMIT
    assert eq53[K.P_TABLE] == 0.0 and K.level(eq53, 0.3) == realise(**CASE_V).law.limit_coefficient(0.3)


@pytest.mark.parametrize("model, extra, t_end", [("1d", {}, 300.0), ("2d", {"gamma": 20.0, "zeta_y": 0.01}, 3000.0)])
def test_a_dense_table_of_eq53_gives_the_eq53_batched_cycle(model, extra, t_end):
    """A 4001-row table of Eq. 53's limit law (tests/test_table.py) as the batched runs' law
    gives Eq. 53's batched stick-slip cycle to the interpolation error, 1e-5."""
    from test_table import _eq53_as_a_table

    point = dict(CASE_V, model=model, zeta_x=0.01, **extra)
    eq53 = realise(**point)
    tabled = realise(**point, friction_table=_eq53_as_a_table(eq53), belt_speed=eq53.belt_speed)
    a, b = (simulate_batch([r], BatchOptions(t_end=t_end)) for r in (eq53, tabled))
    assert a.response[0] == b.response[0] == RESPONSE_CODES["stick_slip"]
    for got, want in ((b.period, a.period), (b.amplitude, a.amplitude), (b.velocity_amplitude, a.velocity_amplitude)):
        assert abs(got[0] / want[0] - 1.0) <= 1e-5
    assert abs(b.stick_fraction[0] - a.stick_fraction[0]) <= 1e-5
    if model == "2d":
        assert abs(b.amplitude_y[0] / a.amplitude_y[0] - 1.0) <= 1e-5


def test_a_tables_run_is_simulates_and_refuses_the_smooth_law():
    """A realisation on the sample table through the batched kernels: simulate's cycle
    (TableLaw in the slip phases, event-driven at the same rtol); mixed with an Eq. 53 row in
    one batch, each row keeps its own law; the smooth method refuses a table in one line."""
    real = _table_point()
    rtol = 1e-8
    reference = simulate(real, rtol=rtol).limit_cycle
    both = simulate_batch([realise(**CASE_V), real], BatchOptions(rtol=rtol))
    assert abs(both.period[1] / reference.period - 1.0) <= 100 * rtol  # (the table's kinks: see test_design)
    assert abs(both.amplitude[1] / reference.amplitude - 1.0) <= 100 * rtol
    alone = simulate_batch([realise(**CASE_V)], BatchOptions(rtol=rtol))
    assert np.array_equal(both.rows[0], alone.rows[0], equal_nan=True)  # the Eq. 53 row's run, bit for bit
    with pytest.raises(InputError, match="method: a friction table is the law of the event-driven"):
        simulate_batch([real], BatchOptions(method="smooth"))


def test_each_batched_kernel_compiles_without_literal_arguments():
    """issue 29 item 5: numba types a Python int or bool constant passed from one compiled
    kernel to another as a literal, and compiles the callee -- and all it calls -- once per
    value: event_value had 6 copies, locate 4.  The kernels pass numpy integers and
    booleans (the EV_*, PH_*, YES, NO), so no kernel's cache entry, 1-DOF or 2-DOF, either
    method, has a literal argument type but the law's (``mode``: compiled in per law on
    purpose, issue 27's MODE_TABLE)."""
    import inspect

    from numba import types
    from numba.core.registry import CPUDispatcher

    from sprag_atlas.simulate import _batch_kernels_2d as K2

    for real in (realise(**CASE_V), realise(model="2d", gamma=2.0, theta=120.0, mu0=0.5, beta=-0.2, sigma=1.5)):
        for method in ("event-driven", "smooth"):
            simulate_batch([real], BatchOptions(method=method, t_end=5.0))
    checked = 0
    for module in (K, K2):
        for name, kernel in vars(module).items():
            if isinstance(kernel, CPUDispatcher) and kernel.py_func.__module__ == module.__name__:
                names = list(inspect.signature(kernel.py_func).parameters)
                signatures = [key[0] for key in kernel._cache._cache_file._load_index()]
                literal = [(names[i], str(t)) for sig in signatures for i, t in enumerate(sig)
                           if isinstance(t, types.Literal) and names[i] != "mode"]
                assert not literal, (module.__name__, name, literal)
                checked += bool(signatures)
    assert checked >= 40  # the kernels compiled on their own (the inlined ones are not)



def _compiled_fresh(kernel, **named):
    """A kernel compiled anew (no cache) for the argument types ``named`` by parameter name
    (those not named: float64 arrays, 1-D or by the table below); its callees load from
    the kernel cache as in a run.  Returns (the compile result, the signature)."""
    import inspect

    import numba
    from numba import types

    arr1, arr2 = types.float64[::1], types.float64[:, ::1]
    by_name = {"mode": types.int64, "phase": types.int64, "x": types.float64, "v": types.float64,
               "sign": types.float64, "t": types.float64, "h": types.float64, "on_surface": types.boolean,
               "ring": arr2, "ev": arr2, "fd": arr2, **named}
    sig = tuple(by_name.get(name, arr1) for name in inspect.signature(kernel.py_func).parameters)
    fresh = numba.njit(nogil=True, error_model="numpy")(kernel.py_func)
    fresh.compile(sig)
    return fresh, sig


def test_a_batch_without_a_table_does_not_type_the_tables_law():
    """Runs without a friction table (every atlas: ``table`` None) reach no slip phase on the
    table's law (MODE_TABLE), so no copy of it is compiled: numba types both sides of a
    branch on a literal law, and prunes only branches on None.  On main 8570ea1 the
    event-driven loops of both models called the table's slip for every run (slip,
    phase_run, rk_step, locate, ... a copy each: a cold 2-DOF compile about 15 s more)."""
    import numba
    from numba import types

    from sprag_atlas.simulate import _batch_kernels_2d as K2

    work = numba.typeof(K2.Work(*[np.empty(4)] * 8)._replace(k=np.empty((16, 4)), ev=np.empty((3, 8)),
                                                                fd=np.empty((7, 4))))
    for kernel, named in ((K._event_driven, {}), (K2._event_driven, {"w": work})):
        fresh, sig = _compiled_fresh(kernel, table=types.none, **named)
        laws = {s.args[0].literal_value for s in fresh.overloads[sig].fndesc.calltypes.values()
                if s is not None and s.args and isinstance(s.args[0], types.Literal)}
        assert laws == {K.MODE_LIMIT}, (kernel.py_func.__module__, laws)


def test_the_smooth_laws_2dof_phase_loop_does_not_test_on_surface():
    """The smooth law's copy of the 2-DOF phase loop does not read ``on_surface`` (a slip
    starting on w = 0: never, for the smooth law).  Since 127a69a it is a run-time bool, not
    a literal False, and the loop tested it before the law: LLVM kept the landing test
    and its block in the smooth copy, and the 2-DOF smooth runs took 10-15 % longer (fails
    on main 8570ea1)."""
    import numba
    from numba import types

    from sprag_atlas.simulate import _batch_kernels_2d as K2

    work = numba.typeof(K2.Work(*[np.empty(4)] * 8)._replace(k=np.empty((16, 4)), ev=np.empty((3, 8)),
                                                                fd=np.empty((7, 4))))
    fresh, sig = _compiled_fresh(K2.phase_run, mode=types.literal(K.MODE_SMOOTH), w=work)
    lines = fresh.inspect_llvm(sig).splitlines()
    assert any(line.startswith("define") and "%arg.on_surface" in line for line in lines)  # the argument
    assert not [line for line in lines if "%arg.on_surface" in line and not line.startswith("define")]
