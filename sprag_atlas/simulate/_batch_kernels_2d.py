"""Compiled kernels of the batched 2-DOF integrator (:mod:`sprag_atlas.simulate.batch`).

One run integrates Eqs. 24-25 of the paper, with the viscous dampers of issue 27,

    m x'' = mu(w) N - K x - P y - c_x x',    N = -kc y,    w = V - x'
    m y'' = -P x - Q y - L - c_y y'

(K = k cos^2 + k2, P = k sin cos, Q = k sin^2 + kc, as :mod:`.integrate`; c = 0 takes
no damper arithmetic), on the design of the 1-DOF kernels (:mod:`._batch_kernels`,
whose law, tableau, step control, Illinois iterations and cycle tracker it shares):
DOP853 with scipy's coefficients and error norm (over the four states, atol = rtol
times |x0|, V, |y0| and V |y0|/|x0|, as :func:`.integrate.simulate`), events located
inside a step.

The limit law alpha -> infinity switches exactly in the sliding direction while the
normal coordinate moves on:

* slip phases end where w reaches 0 from their side (located by re-stepping the RK
  formula from the step's start: the switching state is the integrator's own; a
  crossing and return within one step is caught from the located extremum of x');
* a stick is kept where the friction it needs, F = K x + P y + c_x V (x'' = 0 at
  x' = V), is inside the cone |F| <= mu_s N, or on its edge with the motion carrying
  it inside (:meth:`integrate._System.stick_is_consistent`);
* during a stick x = x_s + V (t - t_s) while y moves under m y'' = -P x - Q y - L -
  c_y y' (integrated, with x' = V, x'' = 0 held exactly); it ends where F - mu_s N or
  -F - mu_s N rises through 0 (located as above), and the slip that follows has
  w > 0 or w < 0 respectively;
* a stick still on at t_end whose cone edges recede from it (both drift slopes of
  +-F - mu_s N along the quasi-static stick, V (+-K - (P +- mu_s kc) P/Q), <= 0: the
  2-DOF form of the 1-DOF condition K -+ mu_s P) is ``stuck``.

The smooth law is integrated straight through, as for 1-DOF.  Contact is lost where
N = -kc y falls to 0 (in either phase), which ends the run (``contact_lost``).

Cycles are counted between upward crossings of the Poincare section x = x0, as for
1-DOF; each cycle also records the extremes of y (the normal coordinate: its amplitude
is what a squealing contact radiates), which must agree from cycle to cycle too
(:func:`cycle_agrees`, as :func:`integrate.detect_limit_cycle` for 2-DOF runs), and the
least N/L is taken at the extrema of y.  A 2-DOF
stick ends wherever the normal motion puts the cone's edge, so a stick-slip cycle
does not repeat exactly from its first stick on, as it does for 1-DOF: the early stop
(:func:`_repeats`) asks that the cycles agree to the stop tolerance and that the
geometric trend of their changes leaves less than a hundredth of it to go.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from sprag_atlas.models._cache import njit

from sprag_atlas.simulate import _batch_kernels as K1
from sprag_atlas.simulate._batch_kernels import (
    _A, _A_EXTRA, _B, _D, _E3, _E5, _EXPONENT, _INLINE, _MAX_FACTOR, _MIN_FACTOR, _OPTS, _SAFETY,
    C_AMPLITUDE, C_AMPLITUDE_Y, C_PERIOD, C_START, C_STICK_FRACTION, C_VELOCITY_AMPLITUDE,
    END_BUDGET, END_CONTACT, END_CYCLE, END_LANDED, END_STEADY, END_STUCK, END_T_STOP, END_ZENO,
    CYCLE_MIN_AMPLITUDE, MAX_CYCLES, MAX_SWITCHES, MODE_LIMIT, MODE_SMOOTH, MODE_TABLE, N_STATS,
    O_ATOL_U, O_ATOL_V, O_ATOL_X, O_ATOL_Y, O_CYCLE_TOL, O_CYCLES, O_MAX_STEPS, O_RTOL, O_SAMPLE_STEP,
    O_STEP_OFF, O_STOP_TOL,
    P_BAND, P_CX, P_CY, P_K, P_KC, P_L, P_MASS, P_MAX_STEP, P_MU_S, P_P, P_Q, P_STABLE, P_T_STOP,
    P_TIME_SCALE, P_V, P_X0, P_Y0,
    S_MIN_NORMAL, S_N_DONE, S_N_EXTREMA, S_N_SECTIONS, S_NEXT_SAMPLE, S_STEPS, S_STICKING, S_X_MAX, S_X_MIN,
    SETTLED_DEVIATION, STEP_OFF, STOP_SLIP_FACTOR,
    F_CONTACT_LOST, F_SLIP_CYCLE, F_STEADY, F_STICK_SLIP, F_STUCK, F_UNSETTLED,
    R_AMPLITUDE, R_AMPLITUDE_Y, R_CYCLES, R_FLAG, R_MIN_NORMAL, R_PERIOD, R_SETTLE_TIME, R_STEPS, R_SUGGESTED,
    R_STICK_FRACTION, R_STOP_TIME, R_VELOCITY_AMPLITUDE,
    illinois,
)

PH_SLIP, PH_STICK = np.int64(0), np.int64(1)  # numpy integers, not literals (:mod:`._batch_kernels`)
#: the slip that ends a stick at the upper / lower cone edge (why a phase ended)
END_EXIT = 8

# event functions (:func:`event_value`): those of the 1-DOF kernels, and
EV_W, EV_N, EV_SECTION, EV_V, EV_A, EV_BAND_HI, EV_BAND_LO = K1.EV_W, K1.EV_N, K1.EV_SECTION, K1.EV_V, K1.EV_A, \
    K1.EV_BAND_HI, K1.EV_BAND_LO
# y' (extremum of y), F -+ mu_s N (the cone's edges)
EV_U, EV_EXIT_HI, EV_EXIT_LO = np.int64(7), np.int64(8), np.int64(9)

# the extra running statistics of a 2-DOF run (after the 1-DOF ones)
S_Y_MIN, S_Y_MAX, S_N_Y_EXTREMA = N_STATS, N_STATS + 1, N_STATS + 2
N_STATS_2D = N_STATS + 3
#: rows of a 2-DOF ring of cycles (C_AMPLITUDE_Y is the sixth)
N_RING_2D = 6
#: the early stop's bound on what a geometric convergence leaves to go, relative to
#: stop_tol (10 rtol by default: the reported cycle is then within rtol of its limit)
REMAINING_FACTOR = 0.1
#: a cycle found at the run's end (not by the early stop) is within the cycle tolerance
#: of its limit only if its last change is below DRIFT_FLOOR times that tolerance, or its
#: changes fall geometrically and leave less than the tolerance to go: a slow decay or
#: growth (a change per cycle below the tolerance, but the same from cycle to cycle) is
#: no cycle (as :func:`integrate.detect_limit_cycle` for 2-DOF runs)
DRIFT_FLOOR = 1e-2


# ------------------------------------------------------------------ the field
@njit(**_INLINE)
def deriv(mode, phase, sign, p, x, v, y, u, k, s):
    """k[s, :] = the field of Eqs. 24-25 at (x, x', y, y'): in a slip the law on the side
    ``sign`` (limit) or the smooth law; in a stick x' = V, x'' = 0."""
    ay = -p[P_P] * x - p[P_Q] * y - p[P_L]
    if p[P_CY] != 0.0:
        ay -= p[P_CY] * u
    k[s, 2] = u
    k[s, 3] = ay / p[P_MASS]
    if phase == PH_STICK:
        k[s, 0] = p[P_V]
        k[s, 1] = 0.0
        return
    mu, _ = K1.friction(mode, sign, p, p[P_V] - v)
    f = mu * (-p[P_KC] * y) - p[P_K] * x - p[P_P] * y
    if p[P_CX] != 0.0:
        f -= p[P_CX] * v
    k[s, 0] = v
    k[s, 1] = f / p[P_MASS]


@njit(**_INLINE)
def stick_force(p, x, y):
    """The friction a stick at (x, y) needs: F = K x + P y + c_x V."""
    f = p[P_K] * x + p[P_P] * y
    if p[P_CX] != 0.0:
        f += p[P_CX] * p[P_V]
    return f


@njit(**_OPTS)
def rk_step(mode, phase, sign, p, z, h, k, zn):
    """One DOP853 step of size h from z with k[0] = f(z) set: the new state in zn and
    k[12] = f(zn) (first-same-as-last)."""
    for s in range(1, 12):
        d0 = d1 = d2 = d3 = 0.0
        for j in range(s):
            a = _A[s, j]
            d0 += a * k[j, 0]
            d1 += a * k[j, 1]
            d2 += a * k[j, 2]
            d3 += a * k[j, 3]
        deriv(mode, phase, sign, p, z[0] + h * d0, z[1] + h * d1, z[2] + h * d2, z[3] + h * d3, k, s)
    for i in range(4):
        b = 0.0
        for j in range(12):
            b += _B[j] * k[j, i]
        zn[i] = z[i] + h * b
    deriv(mode, phase, sign, p, zn[0], zn[1], zn[2], zn[3], k, 12)


@njit(**_OPTS)
def error_norm(k, h, z, zn, rtol, atol):
    """scipy's DOP853 error norm of the step just taken over the four states (< 1: accept)."""
    e5 = e3 = 0.0
    for i in range(4):
        sc = atol[i] + max(abs(z[i]), abs(zn[i])) * rtol
        a5 = 0.0
        a3 = 0.0
        for j in range(13):
            a5 += _E5[j] * k[j, i]
            a3 += _E3[j] * k[j, i]
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * 4.0)


@njit(**_OPTS)
def dense_output(mode, phase, sign, p, z, zn, h, k, fd):
    """DOP853's 7th-order continuous extension of the step z -> zn into fd (7, 4)."""
    for s in range(13, 16):
        d0 = d1 = d2 = d3 = 0.0
        for j in range(s):
            a = _A_EXTRA[s - 13, j]
            d0 += a * k[j, 0]
            d1 += a * k[j, 1]
            d2 += a * k[j, 2]
            d3 += a * k[j, 3]
        deriv(mode, phase, sign, p, z[0] + h * d0, z[1] + h * d1, z[2] + h * d2, z[3] + h * d3, k, s)
    for i in range(4):
        fd[0, i] = zn[i] - z[i]
        fd[1, i] = h * k[0, i] - fd[0, i]
        fd[2, i] = 2.0 * fd[0, i] - h * (k[12, i] + k[0, i])
        for r in range(4):
            acc = 0.0
            for j in range(16):
                acc += _D[r, j] * k[j, i]
            fd[3 + r, i] = h * acc


@njit(**_INLINE)
def dense_at(fd, z, theta, out):
    """The state at the fraction theta of the step, into out[0:4]."""
    for c in range(4):
        y = 0.0
        for i in range(7):
            y += fd[6 - i, c]
            y *= theta if i % 2 == 0 else 1.0 - theta
        out[c] = z[c] + y


@njit(**_OPTS)
def event_value(which, mode, phase, sign, p, z):
    """The event functions at the state z (see the EV_* names)."""
    if which == EV_W:
        return p[P_V] - z[1]
    if which == EV_N:
        return -p[P_KC] * z[2]
    if which == EV_SECTION:
        return z[0] - p[P_X0]
    if which == EV_V:
        return z[1]
    if which == EV_U:
        return z[3]
    if which == EV_EXIT_HI:
        return stick_force(p, z[0], z[2]) + p[P_MU_S] * p[P_KC] * z[2]
    if which == EV_EXIT_LO:
        return -stick_force(p, z[0], z[2]) + p[P_MU_S] * p[P_KC] * z[2]
    if which == EV_A:
        mu, _ = K1.friction(mode, sign, p, p[P_V] - z[1])
        f = mu * (-p[P_KC] * z[2]) - p[P_K] * z[0] - p[P_P] * z[2]
        if p[P_CX] != 0.0:
            f -= p[P_CX] * z[1]
        return f / p[P_MASS]
    if which == EV_BAND_HI:
        return p[P_V] - z[1] - p[P_BAND]
    return p[P_V] - z[1] + p[P_BAND]


@njit(**_OPTS)
def dense_root(which, mode, phase, sign, p, fd, z, g0, g1, out):
    """The fraction theta in (0, 1) of the step where event ``which`` changes sign on the
    dense output (Illinois iterations); the state there in out[0:4]."""
    a, fa, b, fb = 0.0, g0, 1.0, g1
    side = 0
    m = 0.5
    for _ in range(100):
        m = (a * fb - b * fa) / (fb - fa)
        if not (a < m < b):
            m = 0.5 * (a + b)
        dense_at(fd, z, m, out)
        fm = event_value(which, mode, phase, sign, p, out)
        if fm == 0.0 or b - a <= 4e-16:
            break
        a, fa, b, fb, side = illinois(a, fa, b, fb, m, fm, side)
    return m


@njit(**_OPTS)
def locate(which, mode, phase, sign, p, z, h, g0, g1, guess, tol, k, out):
    """The time in (0, h] after z where event ``which`` is zero, to ``tol``, by re-stepping
    the RK formula (the state there is the integrator's own), into out[0:4]; k[0] must
    hold f(z), the other stages are overwritten."""
    a, fa, b, fb = 0.0, g0, h, g1
    m = guess
    side = 0
    for _ in range(60):
        if not (a < m < b):
            m = 0.5 * (a + b)
        rk_step(mode, phase, sign, p, z, m, k, out)
        fm = event_value(which, mode, phase, sign, p, out)
        if fm == 0.0 or b - a <= tol:
            break
        a, fa, b, fb, side = illinois(a, fa, b, fb, m, fm, side)
        m_new = (a * fb - b * fa) / (fb - fa)
        if abs(m_new - m) <= 0.5 * tol:
            m = m_new
            rk_step(mode, phase, sign, p, z, m, k, out)
            break
        m = m_new
    return m


# ------------------------------------------------------------ the cycle tracker
@njit(**_OPTS)
def tracker_start(st, p, t, z, sticking):
    """Empty statistics at time t (the 1-DOF ones, and the extremes of y)."""
    K1.tracker_start(st, t, z[1], sticking)
    _open_y(st)
    normal(st, p, z[2])


@njit(**_INLINE)
def _open_y(st):
    st[S_Y_MIN] = np.inf
    st[S_Y_MAX] = -np.inf
    st[S_N_Y_EXTREMA] = 0.0


@njit(**_OPTS)
def normal(st, p, y):
    """The least N/L so far (N = -kc y)."""
    st[S_MIN_NORMAL] = min(st[S_MIN_NORMAL], -p[P_KC] * y / p[P_L])


@njit(**_OPTS)
def section(st, ring, cycles, t, v):
    """An upward crossing of x = x0: the 1-DOF bookkeeping, and the cycle's y amplitude."""
    if st[S_N_SECTIONS] >= 1.0:
        i = int(st[S_N_DONE]) % MAX_CYCLES
        ring[C_AMPLITUDE_Y, i] = 0.5 * (st[S_Y_MAX] - st[S_Y_MIN]) if st[S_N_Y_EXTREMA] >= 2.0 else np.nan
    K1.section(st, ring, cycles, t, v)
    _open_y(st)


@njit(**_OPTS)
def extremum_x(st, x):
    st[S_X_MIN] = min(st[S_X_MIN], x)
    st[S_X_MAX] = max(st[S_X_MAX], x)
    st[S_N_EXTREMA] += 1.0


@njit(**_OPTS)
def extremum_y(st, p, y):
    st[S_Y_MIN] = min(st[S_Y_MIN], y)
    st[S_Y_MAX] = max(st[S_Y_MAX], y)
    st[S_N_Y_EXTREMA] += 1.0
    normal(st, p, y)


@njit(**_INLINE)
def x_scale(p):
    """|x0|, the displacement scale (|y0| where x0 = 0)."""
    return abs(p[P_X0]) if p[P_X0] != 0.0 else abs(p[P_Y0])


@njit(**_OPTS)
def cycle_agrees(p, st, ring, cycles, tol):
    """The 1-DOF test (period and x amplitude of the last ``cycles`` cycles agree to
    ``tol``) and the normal amplitudes' agreement too, wherever the last one exceeds
    CYCLE_MIN_AMPLITUDE |y0| (quasi-periodic motion of the contact is no cycle; where y
    does not move, theta = 90 degrees, there is nothing to compare): as
    :func:`integrate.detect_limit_cycle` for 2-DOF runs."""
    if not K1.cycle_agrees(st, ring, cycles, tol, x_scale(p)):
        return False
    n = int(st[S_N_DONE])
    yl = ring[C_AMPLITUDE_Y, K1.entry(n, 0)]
    if not (yl > CYCLE_MIN_AMPLITUDE * abs(p[P_Y0])):
        return True
    for j in range(cycles):
        if not (abs(ring[C_AMPLITUDE_Y, K1.entry(n, j)] / yl - 1.0) <= tol):
            return False
    return True


@njit(**_OPTS)
def _change(ring, a, b):
    """The largest relative change of period and amplitudes from ring entry b to a."""
    c = max(abs(ring[C_PERIOD, a] / ring[C_PERIOD, b] - 1.0), abs(ring[C_AMPLITUDE, a] / ring[C_AMPLITUDE, b] - 1.0))
    ya, yb = ring[C_AMPLITUDE_Y, a], ring[C_AMPLITUDE_Y, b]
    if ya == ya and yb == yb and yb != 0.0:
        c = max(c, abs(ya / yb - 1.0))
    return c


@njit(**_OPTS)
def _cycle_change(p, ring, a, b):
    """The largest relative change of period, x amplitude and (where it exceeds
    CYCLE_MIN_AMPLITUDE |y0|, as :func:`cycle_agrees`) y amplitude from ring entry b to a."""
    c = max(abs(ring[C_PERIOD, a] / ring[C_PERIOD, b] - 1.0), abs(ring[C_AMPLITUDE, a] / ring[C_AMPLITUDE, b] - 1.0))
    ya, yb = ring[C_AMPLITUDE_Y, a], ring[C_AMPLITUDE_Y, b]
    if ya > CYCLE_MIN_AMPLITUDE * abs(p[P_Y0]) and yb > 0.0:
        c = max(c, abs(ya / yb - 1.0))
    return c


@njit(**_OPTS)
def not_drifting(p, o, st, ring):
    """The agreeing cycles are near their limit, not a slow drift: the last change c1 is
    below DRIFT_FLOOR cycle_tol, or the last two fall geometrically (rho = c1/c0 < 1)
    and leave at most cycle_tol to go, c1 rho/(1 - rho).  With fewer than 3 cycles
    compared there is one change only: no trend to test."""
    n = int(st[S_N_DONE])
    if int(o[O_CYCLES]) < 3 or n < 3:
        return True
    tol = o[O_CYCLE_TOL]
    c1 = _cycle_change(p, ring, K1.entry(n, 0), K1.entry(n, 1))
    if c1 <= DRIFT_FLOOR * tol:
        return True
    c0 = _cycle_change(p, ring, K1.entry(n, 1), K1.entry(n, 2))
    if not (0.0 < c1 < c0):
        return False
    rho = c1 / c0
    return c1 * rho / (1.0 - rho) <= tol


@njit(**_OPTS)
def _repeats(p, o, st, ring):
    """The cycle has converged (an early stop): the last ``cycles`` cycles agree to stop_tol
    and either the last change c1 is below STOP_SLIP_FACTOR stop_tol (the 1-DOF test of
    cycles without sticking), or the last two fall geometrically (rho = c1/c0 < 1) and
    leave less than REMAINING_FACTOR stop_tol to go, c1 rho/(1 - rho)."""
    cycles = int(o[O_CYCLES])
    tol = o[O_STOP_TOL]
    n = int(st[S_N_DONE])
    if tol <= 0.0 or n < max(cycles, 2) or not cycle_agrees(p, st, ring, cycles, tol):
        return False
    last, prev = K1.entry(n, 0), K1.entry(n, 1)
    c1 = _change(ring, last, prev)
    if c1 <= STOP_SLIP_FACTOR * tol:
        return True
    if cycles < 3 or not (c1 == c1):
        return False
    c0 = _change(ring, prev, K1.entry(n, 2))
    if not (0.0 < c1 < c0):
        return False
    rho = c1 / c0
    return c1 * rho / (1.0 - rho) <= REMAINING_FACTOR * tol


# ------------------------------------------------------------------ the phases
@njit(**_OPTS)
def _push_event(ev, n, tau, kind, value):
    return K1._push_event(ev, n, tau, kind, value)


@njit(**_OPTS)
def _step_events(mode, phase, sign, p, z, zn, h, ev, fd, k, out):
    """The non-terminal events of the step z -> zn on its dense output: kinds 0 section
    (value: x'), 1 extremum of x (x), 2 extremum of x' (x'), 3/4 the smooth law's band
    left/entered, 5 extremum of y (y).  Returns how many, sorted by time."""
    n = np.int64(0)  # not a literal 0 (:data:`._batch_kernels.MODE_LIMIT`)
    have_dense = False
    for which in (EV_SECTION, EV_V, EV_A, EV_U, EV_BAND_HI, EV_BAND_LO):
        if phase == PH_STICK and (which == EV_V or which == EV_A):
            continue
        if which >= EV_BAND_HI and which <= EV_BAND_LO and mode != MODE_SMOOTH:
            continue
        if which == EV_A:
            g0, g1 = k[0, 1], k[12, 1]
        else:
            g0 = event_value(which, mode, phase, sign, p, z)
            g1 = event_value(which, mode, phase, sign, p, zn)
        if not (g0 * g1 < 0.0) or (which == EV_SECTION and g1 < 0.0):
            continue
        if not have_dense:
            dense_output(mode, phase, sign, p, z, zn, h, k, fd)
            have_dense = True
        tau = h * dense_root(which, mode, phase, sign, p, fd, z, g0, g1, out)
        if which == EV_SECTION:
            n = _push_event(ev, n, tau, 0.0, out[1])
        elif which == EV_V:
            n = _push_event(ev, n, tau, 1.0, out[0])
        elif which == EV_A:
            n = _push_event(ev, n, tau, 2.0, out[1])
        elif which == EV_U:
            n = _push_event(ev, n, tau, 5.0, out[2])
        else:
            n = _push_event(ev, n, tau, 4.0 if abs(p[P_V] - zn[1]) < p[P_BAND] else 3.0, 0.0)
    return n


@njit(**_OPTS)
def _terminal(mode, phase, sign, p, z, zn, h, tol, ev, n, k, state, scratch):
    """The first terminal event of the step z -> zn: (its time in (0, h], why, the sign of
    w after it) or (inf, -1, 0); the state there in state[0:4].  Slip (limit law): w
    reaching 0 from the side ``sign`` (END_LANDED); stick: a cone edge (END_EXIT, sign
    +1 upper, -1 lower); either: N falling to 0 (END_CONTACT).  A crossing and return
    inside the step is caught from its located extremum (x' for w, y for N)."""
    best, why, after = np.inf, -1, 0.0
    hw, g0, g1 = h, p[P_V] - z[1], p[P_V] - zn[1]
    hn, n0, n1 = h, -p[P_KC] * z[2], -p[P_KC] * zn[2]
    for i in range(n):
        if ev[1, i] == 2.0 and hw == h and sign * (p[P_V] - ev[2, i]) <= 0.0:
            hw, g1 = ev[0, i], p[P_V] - ev[2, i]
        if ev[1, i] == 5.0 and hn == h and -p[P_KC] * ev[2, i] <= 0.0:
            hn, n1 = ev[0, i], -p[P_KC] * ev[2, i]
    if phase == PH_SLIP and mode != MODE_SMOOTH and sign * g0 > 0.0 and sign * g1 <= 0.0:
        best = locate(EV_W, mode, phase, sign, p, z, hw, g0, g1, hw * g0 / (g0 - g1), tol, k, state)
        why = END_LANDED
    if phase == PH_STICK:
        for which, s_exit in ((EV_EXIT_HI, 1.0), (EV_EXIT_LO, -1.0)):
            e0 = event_value(which, mode, phase, sign, p, z)
            e1 = event_value(which, mode, phase, sign, p, zn)
            if e0 <= 0.0 < e1:
                te = locate(which, mode, phase, sign, p, z, h, e0, e1, h * e0 / (e0 - e1), tol, k, scratch)
                if te < best:
                    best, why, after = te, END_EXIT, s_exit
                    for c in range(4):  # (no slice assignment: :func:`._batch_kernels._push_event`)
                        state[c] = scratch[c]
    if n0 > 0.0 and n1 <= 0.0:
        tn = locate(EV_N, mode, phase, sign, p, z, hn, n0, n1, hn * n0 / (n0 - n1), tol, k, scratch)
        if tn < best:
            best, why = tn, END_CONTACT
            for c in range(4):
                state[c] = scratch[c]
    return best, why, after



# (the step loop skips _step_events, _terminal and _after_events where they would find
# nothing: the reference counts of :func:`._batch_kernels._any_event`)
@njit(**_OPTS)
def _any_event(mode, phase, p, z, zn, k):
    """Whether :func:`_step_events` has an event to locate in the step z -> zn: its
    sign-change tests on the same values (:func:`event_value`'s arithmetic, written out)."""
    g0, g1 = z[0] - p[P_X0], zn[0] - p[P_X0]
    if g0 * g1 < 0.0 and not (g1 < 0.0):
        return True
    if phase != PH_STICK and (z[1] * zn[1] < 0.0 or k[0, 1] * k[12, 1] < 0.0):
        return True
    if z[3] * zn[3] < 0.0:
        return True
    if mode != MODE_SMOOTH:
        return False
    if (p[P_V] - z[1] - p[P_BAND]) * (p[P_V] - zn[1] - p[P_BAND]) < 0.0:
        return True
    return (p[P_V] - z[1] + p[P_BAND]) * (p[P_V] - zn[1] + p[P_BAND]) < 0.0


@njit(**_OPTS)
def _may_end(mode, phase, sign, p, z, zn, n):
    """Whether :func:`_terminal` can find a terminal event in the step: always in a stick
    or with events located in the step (n > 0); else its brackets are the step's ends, and
    it finds none unless w (a slip on the limit law) or N changes sign there as its tests ask."""
    if n > 0 or phase == PH_STICK:
        return True
    g0, g1 = p[P_V] - z[1], p[P_V] - zn[1]
    if mode != MODE_SMOOTH and sign * g0 > 0.0 and sign * g1 <= 0.0:
        return True
    return -p[P_KC] * z[2] > 0.0 and -p[P_KC] * zn[2] <= 0.0

@njit(**_OPTS)
def _after_events(p, o, st, ring, t, ev, n):
    """Apply the sorted events of the step from time t to the tracker; True when the cycle
    has converged (:func:`_repeats`)."""
    cycles = int(o[O_CYCLES])
    stop = False
    for i in range(n):
        kind = ev[1, i]
        if kind == 0.0:
            section(st, ring, cycles, t + ev[0, i], ev[2, i])
            stop = stop or _repeats(p, o, st, ring)
        elif kind == 1.0:
            extremum_x(st, ev[2, i])
        elif kind == 2.0:
            K1.extremum_v(st, ev[2, i])
        elif kind == 5.0:
            extremum_y(st, p, ev[2, i])
        else:
            K1.stick_toggle(st, t + ev[0, i], kind == 4.0)
    return stop


@njit(**_OPTS)
def _deviation(p, z):
    """The largest relative distance of z from steady sliding over the four states."""
    xs, ys = x_scale(p), abs(p[P_Y0])
    dev = max(abs(z[0] - p[P_X0]) / xs, abs(z[1]) / p[P_V])
    return max(dev, max(abs(z[2] - p[P_Y0]) / ys, abs(z[3]) * xs / (p[P_V] * ys)))


@njit(**_OPTS)
def _settled(p, z):
    """A linearly stable run within SETTLED_DEVIATION of steady sliding in all four states."""
    return p[P_STABLE] == 1.0 and _deviation(p, z) < SETTLED_DEVIATION


@njit(**_OPTS)
def phase_run(mode, phase, sign, p, o, t, z, h, on_surface, st, ring, w):
    """Integrate a phase from (t, z) -- a slip starting on w = 0 if ``on_surface`` --
    until t_stop, a terminal event, an early stop or the step budget: (t, h, END_*,
    sign after); z is updated in place.  ``w``: the work arrays (:func:`_work`)."""
    k, zn, ev, fd, state, scratch, atol, samples = w.k, w.zn, w.ev, w.fd, w.state, w.scratch, w.atol, w.samples
    t_stop, max_step, rtol = p[P_T_STOP], p[P_MAX_STEP], o[O_RTOL]
    deriv(mode, phase, sign, p, z[0], z[1], z[2], z[3], k, 0)
    rejected = False
    while t < t_stop:
        h = min(h, max_step, t_stop - t)
        if h < 10.0 * abs(np.nextafter(t, np.inf) - t):
            return t, h, END_BUDGET, 0.0
        rk_step(mode, phase, sign, p, z, h, k, zn)
        err = error_norm(k, h, z, zn, rtol, atol)
        if not err < 1.0:
            h *= max(_MIN_FACTOR, _SAFETY * err ** _EXPONENT) if math.isfinite(err) else _MIN_FACTOR
            rejected = True
            continue
        # (mode first: the smooth law's copy drops this test, as the 1-DOF slip does; with
        # on_surface a run-time bool (K1.NO) in its place its runs took 10-15 % longer)
        if mode != MODE_SMOOTH and on_surface and sign * (p[P_V] - zn[1]) <= 0.0:
            if h > o[O_STEP_OFF]:  # back on w = 0 within the step: resolve the excursion
                h = max(0.1 * h, o[O_STEP_OFF])
                continue
            st[S_STEPS] += 1.0
            t += h
            for c in range(4):  # (element by element, not z[:] = zn: _terminal's note)
                z[c] = zn[c]
            z[1] = p[P_V]
            return t, h, END_LANDED, 0.0  # an excursion shorter than the step-off length
        on_surface = False
        st[S_STEPS] += 1.0
        if st[S_STEPS] > o[O_MAX_STEPS]:
            return t, h, END_BUDGET, 0.0
        n = np.int64(0)  # (the three calls only where they can find something: _any_event)
        if _any_event(mode, phase, p, z, zn, k):
            n = _step_events(mode, phase, sign, p, z, zn, h, ev, fd, k, state)
        if samples.size:
            _sample(mode, phase, sign, p, o, t, z, zn, h, k, fd, st, samples, state)
        tau, why, after = np.inf, -1, 0.0
        if _may_end(mode, phase, sign, p, z, zn, n):
            tau, why, after = _terminal(mode, phase, sign, p, z, zn, h, 1e-3 * rtol * p[P_TIME_SCALE], ev, n, k,
                                        state, scratch)
        while n > 0 and ev[0, n - 1] > tau:
            n -= 1
        stop = False
        if n > 0:
            stop = _after_events(p, o, st, ring, t, ev, n)
        if why >= 0:
            for c in range(4):
                z[c] = state[c]
            normal(st, p, z[2])
            if samples.size:  # the samples past the switch belong to the next phase
                st[S_NEXT_SAMPLE] = min(st[S_NEXT_SAMPLE], math.floor((t + tau) / o[O_SAMPLE_STEP]) + 1.0)
            return t + tau, h, why, after
        t += h
        for c in range(4):
            z[c] = zn[c]
            k[0, c] = k[12, c]
        normal(st, p, z[2])
        if stop:
            return t, h, END_CYCLE, 0.0
        if phase == PH_SLIP and _settled(p, z):
            return t, h, END_STEADY, 0.0
        factor = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR, _SAFETY * err ** _EXPONENT)
        h *= min(1.0, factor) if rejected else factor
        rejected = False
    return t, h, END_T_STOP, 0.0


@njit(**_OPTS)
def _sample(mode, phase, sign, p, o, t, z, zn, h, k, fd, st, samples, out):
    """x' at the sample times in (t, t + h] of an accepted step, from the dense output."""
    dt = o[O_SAMPLE_STEP]
    j = int(st[S_NEXT_SAMPLE])
    if j >= samples.size or j * dt > t + h:
        return
    dense_output(mode, phase, sign, p, z, zn, h, k, fd)
    while j < samples.size and j * dt <= t + h:
        dense_at(fd, z, min(max((j * dt - t) / h, 0.0), 1.0), out)
        samples[j] = out[1]
        j += 1
    st[S_NEXT_SAMPLE] = j


# ------------------------------------------------------------------ a whole run
#: the work arrays of one run, allocated once (nothing is allocated in the step loop)
Work = namedtuple("Work", "k zn ev fd state scratch atol samples")


@njit(**_OPTS)
def stick_consistent(p, z, slack):
    """A stick can start at z (x' = V): F = K x + P y + c_x V in the cone |F| <= mu_s N, or
    on its edge within ``slack`` (relative) with the motion carrying it inside (as
    :meth:`integrate._System.stick_is_consistent`)."""
    mu_s, kc = p[P_MU_S], p[P_KC]
    n = -kc * z[2]
    f = stick_force(p, z[0], z[2])
    g_hi, g_lo = f - mu_s * n, -f - mu_s * n
    if g_hi <= 0.0 and g_lo <= 0.0:
        return True
    tol = slack * (abs(f) + mu_s * abs(n))
    f_dot = p[P_K] * p[P_V] + p[P_P] * z[3]
    n_dot = -kc * z[3]
    if 0.0 < g_hi <= tol:
        return f_dot - mu_s * n_dot < 0.0
    if 0.0 < g_lo <= tol:
        return -f_dot - mu_s * n_dot < 0.0
    return False


@njit(**_OPTS)
def _land(p, o, z):
    """At w = 0: END_CONTACT where N <= 0, 0 for a stick, else END_LANDED and the sign of w
    of the slip the friction force pushes to (as :meth:`integrate._EventDriven.land`)."""
    if -p[P_KC] * z[2] <= 0.0:
        return END_CONTACT, 0.0
    if stick_consistent(p, z, 10.0 * o[O_RTOL]):
        return 0, 0.0
    return END_LANDED, 1.0 if stick_force(p, z[0], z[2]) > 0.0 else -1.0


@njit(**_OPTS)
def never_unsticks(p):
    """Both cone edges recede along the quasi-static stick (module docstring): the drift
    slopes of F - mu_s N and -F - mu_s N, y following y = -(P x + L)/Q, are <= 0."""
    kc, mu_s, q = p[P_KC], p[P_MU_S], p[P_Q]
    hi = p[P_K] - (p[P_P] + mu_s * kc) * p[P_P] / q
    lo = -p[P_K] + (p[P_P] - mu_s * kc) * p[P_P] / q
    return hi <= 0.0 and lo <= 0.0


@njit(**_OPTS)
def _stick(p, o, t, z, h, st, ring, w):
    """A stick phase from (t, z) on the belt: (t, h, END_*, sign of w after it)."""
    z[1] = p[P_V]
    K1.stick_toggle(st, t, K1.YES)
    K1.extremum_v(st, p[P_V])
    t, h, end, after = phase_run(MODE_LIMIT, PH_STICK, 0.0, p, o, t, z, h, K1.NO, st, ring, w)
    if end == END_EXIT:
        K1.stick_toggle(st, t, K1.NO)
    elif end == END_T_STOP and never_unsticks(p):
        end = END_STUCK
    return t, h, end, after


@njit(**_OPTS)
def _event_driven(mode, p, o, z, st, ring, w, table):
    """Slip phases to w = 0 (the limit law of ``mode``), stick phases to the cone's edge,
    until the run ends: (t, END_*); ``table`` as :func:`._batch_kernels.run_batch_scaled`."""
    t, h = 0.0, 0.1 * p[P_MAX_STEP]
    sign = 1.0 if p[P_V] - z[1] > 0.0 else -1.0
    landing = z[1] == p[P_V]
    for _ in range(MAX_SWITCHES):
        if landing:
            what, sign = _land(p, o, z)
            if what == END_CONTACT:
                return t, END_CONTACT
            if what == 0:
                t, h, end, sign = _stick(p, o, t, z, h, st, ring, w)
                if end != END_EXIT:
                    return t, end
            z[1] = p[P_V]
        if table is not None and mode == MODE_TABLE:  # (the law a constant: each law's slip compiled apart)
            t, h, end, _ = phase_run(MODE_TABLE, PH_SLIP, sign, p, o, t, z, h, landing, st, ring, w)
        else:
            t, h, end, _ = phase_run(MODE_LIMIT, PH_SLIP, sign, p, o, t, z, h, landing, st, ring, w)
        if end != END_LANDED:
            return t, end
        if _repeats(p, o, st, ring):
            return t, END_CYCLE
        landing = True
        z[1] = p[P_V]
    return t, END_ZENO


@njit(**_OPTS)
def run_one(mode, p, o, z0, out, samples, table):
    """One run from z0 = (x, x', y, y') at t = 0; its results in out[R_*] (SI units; flag
    F_*), and x' every o[O_SAMPLE_STEP] seconds in ``samples`` (if it is not empty);
    ``table`` as :func:`._batch_kernels.run_batch_scaled`."""
    w = Work(np.empty((16, 4)), np.empty(4), np.empty((3, 8)), np.empty((7, 4)), np.empty(4), np.empty(4),
             np.array([o[O_ATOL_X], o[O_ATOL_V], o[O_ATOL_Y], o[O_ATOL_U]]), samples)
    st = np.empty(N_STATS_2D)
    ring = np.full((N_RING_2D, MAX_CYCLES), np.nan)
    z = z0.copy()
    tracker_start(st, p, 0.0, z, mode == MODE_SMOOTH and abs(p[P_V] - z[1]) < p[P_BAND])
    if samples.size:
        samples[0] = z[1]
        st[S_NEXT_SAMPLE] = 1.0
    if mode != MODE_SMOOTH:
        t, end = _event_driven(mode, p, o, z, st, ring, w, table)
    else:
        t, _, end, _ = phase_run(MODE_SMOOTH, PH_SLIP, 1.0, p, o, 0.0, z, 0.1 * p[P_MAX_STEP], K1.NO, st, ring, w)
    _finish(p, o, t, end, st, ring, out)
    if out[R_FLAG] == F_UNSETTLED and end != END_BUDGET and end != END_ZENO:
        out[R_SUGGESTED] = K1.suggest_stop(p, o, t, _deviation(p, z), st, ring, x_scale(p))


@njit(**_OPTS)
def _finish(p, o, t, end, st, ring, out):
    """The flag and the cycle's measures from how the run ended and the last cycles."""
    cycles = int(o[O_CYCLES])
    out[:] = np.nan
    out[R_STOP_TIME] = t
    out[R_STEPS] = st[S_STEPS]
    out[R_CYCLES] = st[S_N_DONE]
    out[R_MIN_NORMAL] = max(st[S_MIN_NORMAL], 0.0)
    if end == END_CONTACT:
        out[R_FLAG] = F_CONTACT_LOST
        out[R_MIN_NORMAL] = 0.0
        return
    if end == END_STUCK:
        out[R_FLAG] = F_STUCK
        return
    if end == END_STEADY:
        out[R_FLAG] = F_STEADY
        out[R_SETTLE_TIME] = t
        return
    if (end in (END_BUDGET, END_ZENO) or not cycle_agrees(p, st, ring, cycles, o[O_CYCLE_TOL])
            or not not_drifting(p, o, st, ring)):
        out[R_FLAG] = F_UNSETTLED
        return
    n = int(st[S_N_DONE])
    last = K1.entry(n, 0)
    out[R_PERIOD] = ring[C_PERIOD, last]
    out[R_AMPLITUDE] = ring[C_AMPLITUDE, last]
    out[R_AMPLITUDE_Y] = ring[C_AMPLITUDE_Y, last]
    out[R_VELOCITY_AMPLITUDE] = ring[C_VELOCITY_AMPLITUDE, last]
    out[R_STICK_FRACTION] = ring[C_STICK_FRACTION, last]
    out[R_FLAG] = F_STICK_SLIP if ring[C_STICK_FRACTION, last] > 0.0 else F_SLIP_CYCLE
    out[R_SETTLE_TIME] = K1.last_min(ring, C_START, n, cycles)


@njit(**_OPTS)
def run_batch_scaled(mode, params, options, starts, out, samples, table):
    """Run i from starts[i] = (x, x', y, y') with params[i] (2-DOF rows), results in out[i]
    (:func:`run_one`); atol is rtol times |x0|, V, |y0| and V |y0|/|x0| of each run, as in
    :func:`.integrate.simulate`; ``samples`` (n, m): x' every options[O_SAMPLE_STEP] tau,
    or (n, 0); ``table``: YES or None, as :func:`._batch_kernels.run_batch_scaled`."""
    o = options.copy()
    for i in range(params.shape[0]):
        p = params[i]
        xs, ys = x_scale(p), abs(p[P_Y0])
        o[O_ATOL_X] = o[O_RTOL] * xs
        o[O_ATOL_V] = o[O_RTOL] * p[P_V]
        o[O_ATOL_Y] = o[O_RTOL] * ys
        o[O_ATOL_U] = o[O_RTOL] * p[P_V] * ys / xs
        o[O_STEP_OFF] = STEP_OFF * p[P_TIME_SCALE]
        o[O_SAMPLE_STEP] = options[O_SAMPLE_STEP] * p[P_TIME_SCALE]
        run_one(K1.row_mode(mode, p), p, o, starts[i], out[i], samples[i], table)
