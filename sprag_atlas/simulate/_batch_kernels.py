"""Compiled kernels of the batched 1-DOF integrator (:mod:`sprag_atlas.simulate.batch`).

One run integrates Eqs. 5-6 of the paper,

    m x'' = mu(w) N - K x - c_x x',    N = L + P x,    w = V - x'

(K = k cos^2 + k2, P = k sin cos, as :mod:`.integrate`; the viscous damper c_x of
issue 27 is not in the paper, and c_x = 0 leaves the arithmetic as it was), from one
initial state, with
the explicit Runge-Kutta pair of Dormand and Prince of order 8(5,3) -- the coefficients
and the error norm of scipy's ``DOP853``, read from scipy, so that the batched and the
reference path take the same kind of steps -- and locates its events inside a step.

Two laws (:data:`MODE_LIMIT`, :data:`MODE_SMOOTH`), each from one parameter row:

* the limit alpha -> infinity, with set-valued stiction |mu| <= mu_s at w = 0 and exact
  stick/slip switching: slip phases end where w reaches 0 (located by re-stepping the
  Runge-Kutta formula from the step's start, Illinois iterations on the step length, so
  that the switching state is the integrator's own; a crossing and return within one
  step is caught from the located extremum of x'); a stick is kept where the friction it
  needs, F = K x + c_x V, is inside the
  cone |F| <= mu_s N (Eq. 6), and its exit F = +-mu_s (L + P x) is linear in x, so
  the stick phase x = x_s + V (t - t_s) ends in closed form;
* the smooth law (1 - exp(-alpha |w|)) times the same level, integrated straight
  through; "sticking" is then |w| below the law's peak speed (the regularising branch),
  as in :mod:`.integrate`.

The level of both is mu_k + (mu_s - mu_k) exp(-r |w|) + c |w|: Eq. 53 of the paper is
r = its decay rate, c = 0; the Stribeck-type extension of :mod:`.laws` has r = 1/v_s and
a viscous c > 0; r = inf is the step (Coulomb) law mu_s / mu_k of the classical
mass-on-a-belt problem.  A row with a friction table (issue 27; ``P_TABLE`` non-zero)
runs the limit law on the table's piecewise cubics instead (:data:`MODE_TABLE`,
:func:`table_level`: the same PCHIP cubics, scaled, and the same arithmetic as
:class:`.table.TableLaw`, the law of ``simulate``'s slip phases), with the stiction
limit mu_s of its row (the smooth law regularises Eq. 53 or the Stribeck law).

Every run records, as :mod:`.integrate` does, the upward crossings of the Poincare
section x = x0, the extrema of x (amplitude) and of x' (velocity amplitude), the stick
time and the least normal force, and reduces them on the fly to the last
``cycles`` cycles (the non-terminal events are located on DOP853's 7th-order dense
output, as scipy does): a limit cycle is reported when their periods and amplitudes agree
with the last one's to ``cycle_tol`` (:func:`integrate.detect_limit_cycle`'s test).
A run stops early when the cycle repeats to ``stop_tol``, or when a linearly stable run
has decayed below :data:`SETTLED_DEVIATION` of steady sliding.  Nothing is allocated in
the step loop; each run is independent of every other, so a batch gives the same
numbers however it is cut into blocks.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop

from sprag_atlas.models._cache import njit

_OPTS = {"nogil": True, "cache": True, "error_model": "numpy"}
_INLINE = dict(_OPTS, inline="always")

# the DOP853 tableau (scipy's), its 5th and 3rd order error weights
_A = np.ascontiguousarray(_dop.A[:12, :12])
_B = np.ascontiguousarray(_dop.B)
_E3 = np.ascontiguousarray(_dop.E3)
_E5 = np.ascontiguousarray(_dop.E5)
_A_EXTRA = np.ascontiguousarray(_dop.A[13:16, :16])
_D = np.ascontiguousarray(_dop.D)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR, _EXPONENT = 0.9, 0.2, 10.0, -1.0 / 8.0

# ---- the parameter row of one run (SI units)
P_MASS, P_K, P_P, P_L, P_V, P_X0 = 0, 1, 2, 3, 4, 5
P_MU_S, P_MU_K, P_RATE, P_VISCOUS, P_ALPHA, P_BAND = 6, 7, 8, 9, 10, 11
P_TIME_SCALE, P_T_STOP, P_MAX_STEP, P_STABLE = 12, 13, 14, 15
P_CX = 16  # the sliding damper c_x [N s/m] (issue 27; 0: none)
P_GROWTH = 17  # the linearisation's largest real part [1/s] (what an unsettled decay needs)
#: the column where the row's friction table starts (issue 27; 0: the law is the level below)
P_TABLE = 18
N_PARAMS = 19
# the 2-DOF row (:mod:`._batch_kernels_2d`) is this one and: Q = k sin^2 + kc, kc, y0 and
# the normal damper c_y [N s/m]
P_Q, P_KC, P_Y0, P_CY = 19, 20, 21, 22
N_PARAMS_2D = 23
# a friction table's columns, from p[P_TABLE] on: the count n of its cubics, the
# breakpoints x_0 < ... < x_n [m/s], then each cubic's c3, c2, c1, c0 (in that order;
# mu = ((c3 d + c2) d + c1) d + c0 at d = a - x_i on [x_i, x_i+1]: TableLaw's pieces)

MODE_LIMIT = 0
MODE_SMOOTH = 1
#: the limit law on the row's friction table (issue 27): the mode of a row's run where
#: P_TABLE != 0 (:func:`row_mode`).  The slip phases are called with the law as a constant
#: (``_event_driven``), so numba compiles Eq. 53's and the table's apart and LLVM folds the
#: other's branch out of each: a branch on the law at each evaluation of friction cost
#: Eq. 53's runs 3-8 % (1-DOF; 10 % 2-DOF), measured in one process against main's kernels.
#: Numba itself types both sides of a branch on a literal (it prunes branches on None
#: only), so the table's slip is reached only through a ``table is not None`` test: a
#: batch without a table (``table`` None) does not compile it (:func:`run_batch_scaled`).
MODE_TABLE = 2
# The other switches that kernels pass to kernels (the event function, the 2-DOF phase)
# are numpy integers, not Python ints: numba types a Python int constant passed to a
# compiled function as a literal and compiles a copy of the callee (and of all it calls)
# for each value -- event_value had 6 copies, locate 4 -- while an np.int64 is typed
# int64, so one copy serves every value and the branch is taken at run time (the same
# arithmetic, so the same bits).  For the same reason a constant True or False passed
# to a kernel is YES or NO (np.bool_), and last_min is inlined.  The law alone is passed
# as a literal, on purpose (above).
YES, NO = np.bool_(True), np.bool_(False)

# ---- event functions (:func:`event_value`)
EV_W, EV_N, EV_SECTION, EV_V, EV_A, EV_BAND_HI, EV_BAND_LO = (np.int64(i) for i in range(7))

# ---- the result row of one run
R_FLAG, R_PERIOD, R_AMPLITUDE, R_VELOCITY_AMPLITUDE, R_STICK_FRACTION = 0, 1, 2, 3, 4
R_MIN_NORMAL, R_SETTLE_TIME, R_STOP_TIME, R_STEPS, R_CYCLES = 5, 6, 7, 8, 9
R_AMPLITUDE_Y = 10  # half the peak-to-peak y of the cycle [m] (2-DOF; NaN for 1-DOF)
R_SUGGESTED = 11  # an unsettled run: when it would settle [s], from its own trend (NaN: no trend)
N_RESULTS = 12

# ---- response flags (the vocabulary's order, :data:`batch.RESPONSES`)
F_STEADY, F_STICK_SLIP, F_SLIP_CYCLE, F_CONTACT_LOST, F_UNSETTLED, F_NO_STEADY, F_STUCK, F_NO_REALISATION = range(8)

#: a linearly stable run has settled on steady sliding once max(|x - x0|/|x0|, |x'|/V) < this
SETTLED_DEVIATION = 1e-6
#: a cycle's amplitude must exceed this fraction of |x0| (a decayed run is not a cycle)
CYCLE_MIN_AMPLITUDE = 1e-6
#: the early stop's tolerance on cycles without sticking, relative to stop_tol
STOP_SLIP_FACTOR = 1e-2
#: most cycles kept for the limit-cycle test
MAX_CYCLES = 16


# ------------------------------------------------------------------------ the law
@njit(**_INLINE)
def level(p, a):
    """mu_k + (mu_s - mu_k) exp(-r a) + c a for a = |w| >= 0 (r = inf: mu_k)."""
    r = p[P_RATE]
    e = 0.0 if r == np.inf else math.exp(-r * a)
    return p[P_MU_K] + (p[P_MU_S] - p[P_MU_K]) * e + p[P_VISCOUS] * a


@njit(**_INLINE)
def level_slope(p, a):
    """d level / d a."""
    r = p[P_RATE]
    e = 0.0 if r == np.inf else r * math.exp(-r * a)
    return -(p[P_MU_S] - p[P_MU_K]) * e + p[P_VISCOUS]


@njit(**_INLINE)
def table_piece(p, a):
    """(the column of c3 of the cubic that a >= 0 [m/s] falls in, a held to the table's
    speeds): bisection over the breakpoints, the interval of :func:`bisect.bisect_right`
    as :meth:`.table.TableLaw.level_scalar` finds it."""
    t = int(p[P_TABLE])
    n = int(p[t])
    lo, hi = 0, n + 1
    while lo < hi:
        mid = (lo + hi) // 2
        if a < p[t + 1 + mid]:
            hi = mid
        else:
            lo = mid + 1
    return t + n + 2 + 4 * min(max(lo - 1, 0), n - 1), t + 1 + min(max(lo - 1, 0), n - 1)


@njit(**_OPTS)
def table_level(p, a):
    """The friction table's mu at a = |w| >= 0 [m/s], held at its end values outside its
    speeds: its cubic in Horner form, the arithmetic of :meth:`.table.TableLaw.level_scalar`."""
    t = int(p[P_TABLE])
    a = min(max(a, p[t + 1]), p[t + 1 + int(p[t])])
    c, x = table_piece(p, a)
    d = a - p[x]
    return ((p[c] * d + p[c + 1]) * d + p[c + 2]) * d + p[c + 3]


@njit(**_OPTS)
def table_slope(p, a):
    """d mu/d a [s/m] of the friction table at a = |w| >= 0 (0 where it is held)."""
    t = int(p[P_TABLE])
    if not (p[t + 1] <= a <= p[t + 1 + int(p[t])]):
        return 0.0
    c, x = table_piece(p, a)
    d = a - p[x]
    return (3.0 * p[c] * d + 2.0 * p[c + 1]) * d + p[c + 2]


@njit(**_INLINE)
def friction(mode, sign, p, w):
    """mu and d mu / d w: the limit law on the side ``sign`` of w = 0 (on the row's friction
    table for MODE_TABLE), or the smooth law."""
    a = abs(w)
    if mode == MODE_LIMIT:
        return sign * level(p, a), level_slope(p, a)
    if mode == MODE_TABLE:
        return sign * table_level(p, a), table_slope(p, a)
    g = -math.expm1(-p[P_ALPHA] * a)
    lv = level(p, a)
    mu = g * lv if w >= 0.0 else -g * lv
    return mu, p[P_ALPHA] * (1.0 - g) * lv + g * level_slope(p, a)


@njit(**_INLINE)
def acceleration(mode, sign, p, x, v):
    """x'' of Eq. 5 (Eq. 6 for N), with the damper's -c_x x' where c_x != 0."""
    mu, _ = friction(mode, sign, p, p[P_V] - v)
    f = mu * (p[P_L] + p[P_P] * x) - p[P_K] * x
    if p[P_CX] != 0.0:
        f -= p[P_CX] * v
    return f / p[P_MASS]


@njit(**_INLINE)
def stick_force(p, x):
    """The friction a stick at x needs (x' = V, x'' = 0): K x + c_x V."""
    f = p[P_K] * x
    if p[P_CX] != 0.0:
        f += p[P_CX] * p[P_V]
    return f


# ------------------------------------------------------------------ one RK step
@njit(**_OPTS)
def rk_step(mode, sign, p, x, v, h, kx, kv):
    """One DOP853 step of size h from (x, v) with kx[0], kv[0] = f(x, v) set; the new
    state, kx[12], kv[12] = f(new) (first-same-as-last)."""
    for s in range(1, 12):
        dx = 0.0
        dv = 0.0
        for j in range(s):
            dx += _A[s, j] * kx[j]
            dv += _A[s, j] * kv[j]
        xs = x + h * dx
        vs = v + h * dv
        kx[s] = vs
        kv[s] = acceleration(mode, sign, p, xs, vs)
    bx = 0.0
    bv = 0.0
    for j in range(12):
        bx += _B[j] * kx[j]
        bv += _B[j] * kv[j]
    xn = x + h * bx
    vn = v + h * bv
    kx[12] = vn
    kv[12] = acceleration(mode, sign, p, xn, vn)
    return xn, vn


@njit(**_OPTS)
def error_norm(kx, kv, h, x, v, xn, vn, rtol, atol_x, atol_v):
    """scipy's DOP853 error norm of the step just taken (< 1: accept)."""
    sx = atol_x + max(abs(x), abs(xn)) * rtol
    sv = atol_v + max(abs(v), abs(vn)) * rtol
    e5x = e5v = e3x = e3v = 0.0
    for j in range(13):
        e5x += _E5[j] * kx[j]
        e5v += _E5[j] * kv[j]
        e3x += _E3[j] * kx[j]
        e3v += _E3[j] * kv[j]
    e5 = (e5x / sx) ** 2 + (e5v / sv) ** 2
    e3 = (e3x / sx) ** 2 + (e3v / sv) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * 2.0)


# ------------------------------------------------------------- dense output, roots
@njit(**_OPTS)
def dense_output(mode, sign, p, x, v, xn, vn, h, kx, kv, fd):
    """DOP853's 7th-order continuous extension of the step (x, v) -> (xn, vn) into fd (7, 2):
    the three extra stages and scipy's ``Dop853DenseOutput`` coefficients."""
    for s in range(13, 16):
        dx = 0.0
        dv = 0.0
        for j in range(s):
            dx += _A_EXTRA[s - 13, j] * kx[j]
            dv += _A_EXTRA[s - 13, j] * kv[j]
        xs = x + h * dx
        vs = v + h * dv
        kx[s] = vs
        kv[s] = acceleration(mode, sign, p, xs, vs)
    fd[0, 0], fd[0, 1] = xn - x, vn - v
    fd[1, 0], fd[1, 1] = h * kx[0] - fd[0, 0], h * kv[0] - fd[0, 1]
    fd[2, 0], fd[2, 1] = 2.0 * fd[0, 0] - h * (kx[12] + kx[0]), 2.0 * fd[0, 1] - h * (kv[12] + kv[0])
    for r in range(4):
        sx = 0.0
        sv = 0.0
        for j in range(16):
            sx += _D[r, j] * kx[j]
            sv += _D[r, j] * kv[j]
        fd[3 + r, 0] = h * sx
        fd[3 + r, 1] = h * sv


@njit(**_INLINE)
def dense_at(fd, x, v, theta, out):
    """The state at the fraction theta of the step, into out[0:2]."""
    yx = 0.0
    yv = 0.0
    for i in range(7):
        yx += fd[6 - i, 0]
        yv += fd[6 - i, 1]
        f = theta if i % 2 == 0 else 1.0 - theta
        yx *= f
        yv *= f
    out[0] = x + yx
    out[1] = v + yv


@njit(**_OPTS)
def event_value(which, mode, sign, p, x, v):
    """Event functions: EV_W w = V - x', EV_N N = L + P x, EV_SECTION x - x0, EV_V x'
    (extremum of x), EV_A x'' (extremum of x'), EV_BAND_HI/LO w -/+ the sticking band."""
    if which == EV_W:
        return p[P_V] - v
    if which == EV_N:
        return p[P_L] + p[P_P] * x
    if which == EV_SECTION:
        return x - p[P_X0]
    if which == EV_V:
        return v
    if which == EV_A:
        return acceleration(mode, sign, p, x, v)
    if which == EV_BAND_HI:
        return p[P_V] - v - p[P_BAND]
    return p[P_V] - v + p[P_BAND]


@njit(**_INLINE)
def illinois(a, fa, b, fb, m, fm, side):
    """The bracket [a, b] after the value fm at m, halving the end kept twice in a row
    (the Illinois variant of regula falsi); ``side``: which end moved last."""
    if (fm > 0.0) == (fa > 0.0):
        if side == -1:
            fb *= 0.5
        return m, fm, b, fb, -1
    if side == 1:
        fa *= 0.5
    return a, fa, m, fm, 1


@njit(**_OPTS)
def dense_root(which, mode, sign, p, fd, x, v, g0, g1, out):
    """The fraction theta in (0, 1) of the step where event ``which`` changes sign on the
    dense output (Illinois iterations); the state there in out[0:2]."""
    a, fa, b, fb = 0.0, g0, 1.0, g1
    side = 0
    m = 0.5
    for _ in range(100):
        m = (a * fb - b * fa) / (fb - fa)
        if not (a < m < b):
            m = 0.5 * (a + b)
        dense_at(fd, x, v, m, out)
        fm = event_value(which, mode, sign, p, out[0], out[1])
        if fm == 0.0 or b - a <= 4e-16:
            break
        a, fa, b, fb, side = illinois(a, fa, b, fb, m, fm, side)
    return m


@njit(**_OPTS)
def locate(which, mode, sign, p, x, v, h, g0, g1, guess, tol, kx, kv, out):
    """The time in (0, h] after (x, v) where event ``which`` is zero, to ``tol``, by
    re-stepping the RK formula (Illinois on the step length, starting at ``guess``):
    the state there is the integrator's own, not an interpolant's; into out[0:2].
    kx[0], kv[0] must hold f(x, v); the other stages are overwritten."""
    a, fa, b, fb = 0.0, g0, h, g1
    m = guess
    xm, vm = x, v
    side = 0
    for _ in range(60):
        if not (a < m < b):
            m = 0.5 * (a + b)
        xm, vm = rk_step(mode, sign, p, x, v, m, kx, kv)
        fm = event_value(which, mode, sign, p, xm, vm)
        if fm == 0.0 or b - a <= tol:
            break
        a, fa, b, fb, side = illinois(a, fa, b, fb, m, fm, side)
        m_new = (a * fb - b * fa) / (fb - fa)
        if abs(m_new - m) <= 0.5 * tol:
            m = m_new
            xm, vm = rk_step(mode, sign, p, x, v, m, kx, kv)
            break
        m = m_new
    out[0] = xm
    out[1] = vm
    return m


# ------------------------------------------------------------ the cycle tracker
# st[...]: the running statistics of a run; ring[k, i]: the last completed cycles
S_SEC_LAST, S_N_SECTIONS, S_X_MIN, S_X_MAX, S_V_MIN, S_V_MAX = 0, 1, 2, 3, 4, 5
S_STICK, S_N_EXTREMA, S_STICK_OPEN, S_STICKING, S_N_DONE, S_MIN_NORMAL, S_STEPS = 6, 7, 8, 9, 10, 11, 12
S_NEXT_SAMPLE = 13  # index of the next sample of x' to write (sampled runs)
N_STATS = 14
C_PERIOD, C_AMPLITUDE, C_VELOCITY_AMPLITUDE, C_STICK_FRACTION, C_START = 0, 1, 2, 3, 4
C_AMPLITUDE_Y = 5  # (2-DOF rings have this sixth row)


@njit(**_OPTS)
def tracker_start(st, t, v, sticking):
    """Empty statistics at time t (sticking or not)."""
    st[:] = 0.0
    st[S_SEC_LAST] = np.nan
    st[S_MIN_NORMAL] = np.inf
    open_cycle(st, t, v, sticking)


@njit(**_OPTS)
def open_cycle(st, t, v, sticking):
    st[S_X_MIN] = np.inf
    st[S_X_MAX] = -np.inf
    st[S_V_MIN] = v
    st[S_V_MAX] = v
    st[S_STICK] = 0.0
    st[S_N_EXTREMA] = 0.0
    st[S_STICKING] = 1.0 if sticking else 0.0
    st[S_STICK_OPEN] = t


@njit(**_OPTS)
def stick_toggle(st, t, sticking):
    """Sticking starts (True) or ends (False) at time t."""
    if st[S_STICKING] == 1.0 and not sticking:
        st[S_STICK] += t - st[S_STICK_OPEN]
    elif st[S_STICKING] == 0.0 and sticking:
        st[S_STICK_OPEN] = t
    st[S_STICKING] = 1.0 if sticking else 0.0


@njit(**_OPTS)
def extremum_x(st, p, x):
    st[S_X_MIN] = min(st[S_X_MIN], x)
    st[S_X_MAX] = max(st[S_X_MAX], x)
    st[S_N_EXTREMA] += 1.0
    normal(st, p, x)


@njit(**_OPTS)
def extremum_v(st, v):
    st[S_V_MIN] = min(st[S_V_MIN], v)
    st[S_V_MAX] = max(st[S_V_MAX], v)


@njit(**_OPTS)
def normal(st, p, x):
    """The least N/L so far (N = L + P x, Eq. 6)."""
    st[S_MIN_NORMAL] = min(st[S_MIN_NORMAL], 1.0 + p[P_P] * x / p[P_L])


@njit(**_OPTS)
def section(st, ring, cycles, t, v):
    """An upward crossing of x = x0 at time t: the cycle since the last one is complete."""
    sticking = st[S_STICKING] == 1.0
    if st[S_N_SECTIONS] >= 1.0:
        stick_toggle(st, t, NO)
        period = t - st[S_SEC_LAST]
        i = int(st[S_N_DONE]) % MAX_CYCLES
        ring[C_PERIOD, i] = period
        ring[C_AMPLITUDE, i] = 0.5 * (st[S_X_MAX] - st[S_X_MIN]) if st[S_N_EXTREMA] >= 2.0 else np.nan
        ring[C_VELOCITY_AMPLITUDE, i] = 0.5 * (max(st[S_V_MAX], v) - min(st[S_V_MIN], v))
        ring[C_STICK_FRACTION, i] = st[S_STICK] / period
        ring[C_START, i] = st[S_SEC_LAST]
        st[S_N_DONE] += 1.0
    st[S_N_SECTIONS] += 1.0
    st[S_SEC_LAST] = t
    open_cycle(st, t, v, sticking)


@njit(**_OPTS)
def cycle_agrees(st, ring, cycles, tol, x_scale):
    """The last ``cycles`` cycles agree with the last one to ``tol`` in period and amplitude,
    and the amplitude is not negligible (the test of :func:`integrate.detect_limit_cycle`)."""
    n = int(st[S_N_DONE])
    if n < cycles:
        return False
    last = entry(n, 0)
    pl = ring[C_PERIOD, last]
    al = ring[C_AMPLITUDE, last]
    if not (al > CYCLE_MIN_AMPLITUDE * x_scale):
        return False
    for j in range(cycles):
        i = entry(n, j)
        if not (abs(ring[C_PERIOD, i] / pl - 1.0) <= tol and abs(ring[C_AMPLITUDE, i] / al - 1.0) <= tol):
            return False
    return True


@njit(**_INLINE)
def entry(n, back):
    """The ring's column of the cycle ``back`` before the last of ``n`` completed ones (the
    ring keeps the last MAX_CYCLES cycles)."""
    return (n - 1 - back) % MAX_CYCLES


@njit(**_INLINE)
def last_min(ring, row, n, count):
    """The least of ring[row] over the last ``count`` cycles."""
    m = np.inf
    for j in range(count):
        m = min(m, ring[row, entry(n, j)])
    return m


# ------------------------------------------------------------------ the phases
# why a phase ended
END_T_STOP, END_LANDED, END_CONTACT, END_CYCLE, END_STEADY, END_BUDGET, END_STUCK, END_ZENO = 0, 1, 2, 3, 4, 5, 6, 7


@njit(**_OPTS)
def _push_event(ev, n, tau, kind, value):
    """Insert (tau, kind, value) into ev[:, :n], kept sorted by tau.  The columns are
    moved element by element: a slice assignment (``ev[:, i] = ev[:, i - 1]``) can raise
    (a shape mismatch, to numba), and a callee that can raise makes every caller up to
    the run keep the references it counts on its arrays at each call (NRT_incref/decref
    at every step: the exception's exit skips the decref, so numba cannot pair them)."""
    i = n
    while i > 0 and ev[0, i - 1] > tau:
        for r in range(ev.shape[0]):
            ev[r, i] = ev[r, i - 1]
        i -= 1
    ev[0, i] = tau
    ev[1, i] = kind
    ev[2, i] = value
    return n + 1


@njit(**_OPTS)
def _step_events(mode, sign, p, x, v, a, xn, vn, an, h, tend, ev, fd, kx, kv, out):
    """The non-terminal events in (0, tend] of the step (x, v) -> (xn, vn), located on the
    dense output: kinds 0 section (value: x' there), 1 extremum of x (value: x),
    2 extremum of x' (value: x'), 3/4 |w| leaves/enters the smooth law's sticking band.
    Returns how many, sorted by time."""
    n = np.int64(0)  # not a literal 0 (see MODE_LIMIT)
    have_dense = False
    for which in (EV_SECTION, EV_V, EV_A, EV_BAND_HI, EV_BAND_LO):
        if which >= EV_BAND_HI and mode != MODE_SMOOTH:
            break
        if which == EV_A:
            g0, g1 = a, an
        else:
            g0 = event_value(which, mode, sign, p, x, v)
            g1 = event_value(which, mode, sign, p, xn, vn)
        if not (g0 * g1 < 0.0) or (which == EV_SECTION and g1 < 0.0):
            continue
        if not have_dense:
            dense_output(mode, sign, p, x, v, xn, vn, h, kx, kv, fd)
            have_dense = True
        tau = h * dense_root(which, mode, sign, p, fd, x, v, g0, g1, out)
        if tau > tend:
            continue
        if which == EV_SECTION:
            n = _push_event(ev, n, tau, 0.0, out[1])
        elif which == EV_V:
            n = _push_event(ev, n, tau, 1.0, out[0])
        elif which == EV_A:
            n = _push_event(ev, n, tau, 2.0, out[1])
        else:
            n = _push_event(ev, n, tau, 4.0 if abs(p[P_V] - vn) < p[P_BAND] else 3.0, 0.0)
    return n


@njit(**_OPTS)
def _bracket(p, sign, ev, n, h, gw, gn):
    """Where the terminal events' brackets end: at the step's end, or earlier where an
    extremum inside the step is already past the event (w reaching 0 and coming back, or
    N dipping below 0 and rising again, within one step: no sign change at the ends).
    Returns (hw, gw, hn, gn): the bracket ends and the event values there."""
    hw, hn = h, h
    for i in range(n):
        if ev[1, i] == 2.0 and hw == h and sign * (p[P_V] - ev[2, i]) <= 0.0:
            hw, gw = ev[0, i], p[P_V] - ev[2, i]
        if ev[1, i] == 1.0 and hn == h and p[P_L] + p[P_P] * ev[2, i] <= 0.0:
            hn, gn = ev[0, i], p[P_L] + p[P_P] * ev[2, i]
    return hw, gw, hn, gn


@njit(**_OPTS)
def _terminal(mode, sign, p, x, v, xn, vn, h, tol, ev, n, kx, kv, state):
    """The first terminal event of a step (w reaching 0 from the side ``sign`` for the limit
    law; N falling to 0): (its time in (0, h], END_LANDED or END_CONTACT), or (inf, -1).
    The state there in state[0:2]; the stages kx, kv are overwritten."""
    best, why = np.inf, -1
    g0, n0 = p[P_V] - v, p[P_L] + p[P_P] * x
    hw, g1, hn, n1 = _bracket(p, sign, ev, n, h, p[P_V] - vn, p[P_L] + p[P_P] * xn)
    if mode != MODE_SMOOTH and sign * g0 > 0.0 and sign * g1 <= 0.0:
        best = locate(EV_W, mode, sign, p, x, v, hw, g0, g1, hw * g0 / (g0 - g1), tol, kx, kv, state)
        why = END_LANDED
    if n0 > 0.0 and n1 <= 0.0:
        keep0, keep1 = state[0], state[1]
        tn = locate(EV_N, mode, sign, p, x, v, hn, n0, n1, hn * n0 / (n0 - n1), tol, kx, kv, state)
        if tn < best:
            best, why = tn, END_CONTACT
        else:
            state[0], state[1] = keep0, keep1
    return best, why



# Most steps have no event.  _step_events, _terminal and _after_events can raise (their
# callees' status is checked), and numba keeps the reference counts it takes on the array
# arguments of a function with such an exit (NRT_incref/decref, atomic) at every call:
# 16-18 pairs a step, about 13 ns a pair in a microbenchmark.  The step loop asks these
# two first -- no call, nothing that can raise, so no counts -- and skips the calls that
# would find nothing (docs/performance.md, "Reference counts out of the step loops").
@njit(**_OPTS)
def _any_event(mode, p, x, v, a, xn, vn, an):
    """Whether :func:`_step_events` has an event to locate in the step (x, v) -> (xn, vn):
    its sign-change tests on the same values (:func:`event_value`'s arithmetic, written out)."""
    g0, g1 = x - p[P_X0], xn - p[P_X0]
    if g0 * g1 < 0.0 and not (g1 < 0.0):
        return True
    if v * vn < 0.0 or a * an < 0.0:
        return True
    if mode != MODE_SMOOTH:
        return False
    if (p[P_V] - v - p[P_BAND]) * (p[P_V] - vn - p[P_BAND]) < 0.0:
        return True
    return (p[P_V] - v + p[P_BAND]) * (p[P_V] - vn + p[P_BAND]) < 0.0


@njit(**_OPTS)
def _may_end(mode, sign, p, x, v, xn, vn, n):
    """Whether :func:`_terminal` can find a terminal event in the step: with no event
    located in it (n = 0) its brackets are the step's ends, and it finds none unless w
    (limit law) or N changes sign there as its tests ask (written out here)."""
    if n > 0:
        return True
    g0, g1 = p[P_V] - v, p[P_V] - vn
    if mode != MODE_SMOOTH and sign * g0 > 0.0 and sign * g1 <= 0.0:
        return True
    return p[P_L] + p[P_P] * x > 0.0 and p[P_L] + p[P_P] * xn <= 0.0

# run options o[...]
O_RTOL, O_ATOL_X, O_ATOL_V, O_CYCLES, O_CYCLE_TOL, O_STOP_TOL, O_MAX_STEPS, O_STEP_OFF = 0, 1, 2, 3, 4, 5, 6, 7
O_SAMPLE_STEP = 8  # [s] between samples of x' (sampled runs; 0: none)
O_ATOL_Y, O_ATOL_U = 9, 10  # atol of y and y' (2-DOF runs)
N_OPTIONS = 11


@njit(**_OPTS)
def _repeats(p, o, st, ring):
    """The cycle repeats (an early stop): its last ``cycles`` cycles agree to stop_tol and
    each of them sticks -- a 1-DOF stick phase always ends at the same point of the cone's
    edge, so from there on the motion repeats exactly and the cycles differ only by the
    integration's error -- or, for cycles without sticking, which approach their limit
    only geometrically, to STOP_SLIP_FACTOR stop_tol."""
    cycles = int(o[O_CYCLES])
    tol = o[O_STOP_TOL]
    if tol <= 0.0 or st[S_N_DONE] < cycles:
        return False
    if last_min(ring, C_STICK_FRACTION, int(st[S_N_DONE]), cycles) <= 0.0:
        tol *= STOP_SLIP_FACTOR
    return cycle_agrees(st, ring, cycles, tol, abs(p[P_X0]))


@njit(**_OPTS)
def _after_events(p, o, st, ring, t, ev, n):
    """Apply the sorted events of the step from time t to the tracker; True when the cycle
    repeats to stop_tol."""
    cycles = int(o[O_CYCLES])
    stop = False
    for i in range(n):
        kind = ev[1, i]
        if kind == 0.0:
            section(st, ring, cycles, t + ev[0, i], ev[2, i])
            stop = stop or _repeats(p, o, st, ring)
        elif kind == 1.0:
            extremum_x(st, p, ev[2, i])
        elif kind == 2.0:
            extremum_v(st, ev[2, i])
        else:
            stick_toggle(st, t + ev[0, i], kind == 4.0)
    return stop


@njit(**_OPTS)
def _settled(p, x, v):
    """A linearly stable run within SETTLED_DEVIATION of steady sliding."""
    return p[P_STABLE] == 1.0 and max(abs(x - p[P_X0]) / abs(p[P_X0]), abs(v) / p[P_V]) < SETTLED_DEVIATION


@njit(**_OPTS)
def slip(mode, sign, p, o, t, x, v, h, on_surface, st, ring, kx, kv, ev, fd, state, samples):
    """Integrate from (t, x, v) -- on the switching surface w = 0 if ``on_surface`` -- until
    t_stop, a terminal event, an early stop or the step budget: (t, x, v, h, END_*)."""
    t_stop, max_step = p[P_T_STOP], p[P_MAX_STEP]
    rtol, atol_x, atol_v = o[O_RTOL], o[O_ATOL_X], o[O_ATOL_V]
    kx[0] = v
    kv[0] = acceleration(mode, sign, p, x, v)
    a = kv[0]
    rejected = False
    while t < t_stop:
        h = min(h, max_step, t_stop - t)
        if h < 10.0 * abs(np.nextafter(t, np.inf) - t):
            return t, x, v, h, END_BUDGET
        xn, vn = rk_step(mode, sign, p, x, v, h, kx, kv)
        err = error_norm(kx, kv, h, x, v, xn, vn, rtol, atol_x, atol_v)
        if not err < 1.0:
            h *= max(_MIN_FACTOR, _SAFETY * err ** _EXPONENT) if math.isfinite(err) else _MIN_FACTOR
            rejected = True
            continue
        an = kv[12]
        if on_surface and mode != MODE_SMOOTH and sign * (p[P_V] - vn) <= 0.0:
            if h > o[O_STEP_OFF]:  # back on w = 0 within the step: resolve the excursion
                h = max(0.1 * h, o[O_STEP_OFF])
                continue
            st[S_STEPS] += 1.0
            return t + h, xn, p[P_V], h, END_LANDED  # an excursion shorter than the step-off length
        on_surface = False
        st[S_STEPS] += 1.0
        if st[S_STEPS] > o[O_MAX_STEPS]:
            return t, x, v, h, END_BUDGET
        n = np.int64(0)  # (the three calls only where they can find something: _any_event)
        if _any_event(mode, p, x, v, a, xn, vn, an):
            n = _step_events(mode, sign, p, x, v, a, xn, vn, an, h, h, ev, fd, kx, kv, state)
        if samples.size:
            _sample_slip(mode, sign, p, o, t, x, v, xn, vn, h, kx, kv, fd, st, samples)
        tau, why = np.inf, -1
        if _may_end(mode, sign, p, x, v, xn, vn, n):
            tau, why = _terminal(mode, sign, p, x, v, xn, vn, h, 1e-3 * rtol * p[P_TIME_SCALE], ev, n, kx, kv,
                                 state)
        while n > 0 and ev[0, n - 1] > tau:
            n -= 1
        stop = False
        if n > 0:
            stop = _after_events(p, o, st, ring, t, ev, n)
        if why >= 0:
            normal(st, p, state[0])
            if samples.size:  # the samples past the switch belong to the next phase
                st[S_NEXT_SAMPLE] = min(st[S_NEXT_SAMPLE], math.floor((t + tau) / o[O_SAMPLE_STEP]) + 1.0)
            return t + tau, state[0], state[1], h, why
        t, x, v, a = t + h, xn, vn, an
        kx[0] = v
        kv[0] = a
        normal(st, p, x)
        if stop:
            return t, x, v, h, END_CYCLE
        if _settled(p, x, v):
            return t, x, v, h, END_STEADY
        factor = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR, _SAFETY * err ** _EXPONENT)
        h *= min(1.0, factor) if rejected else factor
        rejected = False
    return t, x, v, h, END_T_STOP


@njit(**_OPTS)
def _sample_slip(mode, sign, p, o, t, x, v, xn, vn, h, kx, kv, fd, st, samples):
    """x' at the sample times in (t, t + h] of an accepted step, from the dense output."""
    dt = o[O_SAMPLE_STEP]
    k = int(st[S_NEXT_SAMPLE])
    if k >= samples.size or k * dt > t + h:
        return
    dense_output(mode, sign, p, x, v, xn, vn, h, kx, kv, fd)
    out = np.empty(2)
    while k < samples.size and k * dt <= t + h:
        dense_at(fd, x, v, min(max((k * dt - t) / h, 0.0), 1.0), out)
        samples[k] = out[1]
        k += 1
    st[S_NEXT_SAMPLE] = k


@njit(**_OPTS)
def _sample_stick(p, o, t_end, st, samples):
    """x' = V at the sample times up to t_end of a stick phase."""
    k = int(st[S_NEXT_SAMPLE])
    while k < samples.size and k * o[O_SAMPLE_STEP] <= t_end:
        samples[k] = p[P_V]
        k += 1
    st[S_NEXT_SAMPLE] = k


@njit(**_OPTS)
def stick_consistent(p, x, slack):
    """A stick can start at x (x' = V): F = K x + c_x V in the friction cone |F| <= mu_s N,
    or on its edge within ``slack`` (relative) with the stick carrying it inside (as
    :meth:`integrate._System.stick_is_consistent`)."""
    K, P, L, mu_s, V = p[P_K], p[P_P], p[P_L], p[P_MU_S], p[P_V]
    n = L + P * x
    f = stick_force(p, x)
    g_hi, g_lo = f - mu_s * n, -f - mu_s * n
    if g_hi <= 0.0 and g_lo <= 0.0:
        return True
    tol = slack * (abs(f) + mu_s * abs(n))
    if 0.0 < g_hi <= tol:
        return K * V - mu_s * P * V < 0.0
    if 0.0 < g_lo <= tol:
        return -K * V - mu_s * P * V < 0.0
    return False


@njit(**_OPTS)
def stick(p, o, t, xs, st, ring, samples):
    """The stick phase x = xs + V (t' - t) in closed form, to the cone's edge
    K x + c_x V = +-mu_s (L + P x): (t, x, sign of w after it, END_*)."""
    K, P, L, mu_s, V = p[P_K], p[P_P], p[P_L], p[P_MU_S], p[P_V]
    hi, lo = mu_s * L, -mu_s * L
    if p[P_CX] != 0.0:
        hi -= p[P_CX] * V
        lo -= p[P_CX] * V
    d, s_exit = np.inf, 0.0
    if K - mu_s * P > 0.0:  # upper edge: F - mu_s N rises with x
        d, s_exit = max((hi / (K - mu_s * P) - xs) / V, 0.0), 1.0
    if K + mu_s * P < 0.0:  # lower edge: -F - mu_s N rises with x
        d_lo = max((lo / (K + mu_s * P) - xs) / V, 0.0)
        if d_lo < d:
            d, s_exit = d_lo, -1.0
    st[S_STEPS] += 1.0
    stick_toggle(st, t, YES)
    extremum_v(st, V)
    t_end = min(t + d, p[P_T_STOP])
    if samples.size:
        _sample_stick(p, o, t_end, st, samples)
    x0 = p[P_X0]
    if xs < x0 <= xs + V * (t_end - t):  # the Poincare section is crossed while sticking
        section(st, ring, int(o[O_CYCLES]), t + (x0 - xs) / V, V)
        extremum_v(st, V)
    normal(st, p, xs)
    normal(st, p, xs + V * (t_end - t))
    if not math.isfinite(d):
        return p[P_T_STOP], xs + V * (t_end - t), 0.0, END_STUCK
    if t + d >= p[P_T_STOP]:
        return p[P_T_STOP], xs + V * (t_end - t), 0.0, END_T_STOP
    stick_toggle(st, t + d, NO)
    return t + d, xs + V * d, s_exit, END_LANDED


#: most stick/slip switches of one run (as :data:`integrate.MAX_SWITCHES`)
MAX_SWITCHES = 1_000_000


@njit(**_OPTS)
def _land(p, o, x):
    """At w = 0: END_CONTACT where N <= 0, 0 for a stick, else the sign of w of the slip
    that the friction force pushes to (as :meth:`integrate._EventDriven.land`)."""
    if p[P_L] + p[P_P] * x <= 0.0:
        return END_CONTACT, 0.0
    if stick_consistent(p, x, 10.0 * o[O_RTOL]):
        return 0, 0.0
    return END_LANDED, 1.0 if stick_force(p, x) > 0.0 else -1.0


@njit(**_OPTS)
def _event_driven(mode, p, o, x, v, st, ring, kx, kv, ev, fd, state, samples, table):
    """Slip phases to w = 0 (the limit law of ``mode``), stick phases to the cone's edge,
    until the run ends: (t, x, END_*).  ``table``: None where no row has a friction table
    (the table's slip is then not compiled, :func:`run_batch_scaled`)."""
    t, h = 0.0, 0.1 * p[P_MAX_STEP]
    sign = 1.0 if p[P_V] - v > 0.0 else -1.0
    landing = v == p[P_V]
    for _ in range(MAX_SWITCHES):
        if landing:
            what, sign = _land(p, o, x)
            if what == END_CONTACT:
                return t, x, END_CONTACT
            if what == 0:
                t, x, sign, end = stick(p, o, t, x, st, ring, samples)
                if end != END_LANDED:
                    return t, x, end
                if st[S_STEPS] > o[O_MAX_STEPS]:
                    return t, x, END_BUDGET
            v = p[P_V]
        if table is not None and mode == MODE_TABLE:  # (the law a constant: each law's slip compiled apart)
            t, x, v, h, end = slip(MODE_TABLE, sign, p, o, t, x, v, h, landing, st, ring, kx, kv, ev, fd, state,
                                   samples)
        else:
            t, x, v, h, end = slip(MODE_LIMIT, sign, p, o, t, x, v, h, landing, st, ring, kx, kv, ev, fd, state,
                                   samples)
        if end != END_LANDED:
            return t, x, end
        if _repeats(p, o, st, ring):
            return t, x, END_CYCLE
        landing = True
        v = p[P_V]
    return t, x, END_ZENO


@njit(**_OPTS)
def run_one(mode, p, o, x, v, out, samples, table):
    """One run from (x, v) at t = 0; its results in out[R_*] (SI units; flag F_*), and
    x' every o[O_SAMPLE_STEP] seconds from t = 0 in ``samples`` (if it is not empty;
    samples after the run's end are left as they are); ``table`` as :func:`run_batch_scaled`."""
    kx = np.empty(16)
    kv = np.empty(16)
    ev = np.empty((3, 8))
    fd = np.empty((7, 2))
    state = np.empty(2)
    st = np.empty(N_STATS)
    ring = np.full((5, MAX_CYCLES), np.nan)
    tracker_start(st, 0.0, v, mode == MODE_SMOOTH and abs(p[P_V] - v) < p[P_BAND])
    normal(st, p, x)
    if samples.size:
        samples[0] = v
        st[S_NEXT_SAMPLE] = 1.0
    if mode != MODE_SMOOTH:
        t, x, end = _event_driven(mode, p, o, x, v, st, ring, kx, kv, ev, fd, state, samples, table)
    else:
        t, x, v, _, end = slip(MODE_SMOOTH, 1.0, p, o, 0.0, x, v, 0.1 * p[P_MAX_STEP], NO, st, ring, kx, kv,
                               ev, fd, state, samples)
    _finish(p, o, t, end, st, ring, out)
    if out[R_FLAG] == F_UNSETTLED and end != END_BUDGET and end != END_ZENO:
        out[R_SUGGESTED] = suggest_stop(p, o, t, abs(x - p[P_X0]) / abs(p[P_X0]), st, ring, abs(p[P_X0]))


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
    if end in (END_BUDGET, END_ZENO) or not cycle_agrees(st, ring, cycles, o[O_CYCLE_TOL], abs(p[P_X0])):
        out[R_FLAG] = F_UNSETTLED
        return
    n = int(st[S_N_DONE])
    last = entry(n, 0)
    out[R_PERIOD] = ring[C_PERIOD, last]
    out[R_AMPLITUDE] = ring[C_AMPLITUDE, last]
    out[R_VELOCITY_AMPLITUDE] = ring[C_VELOCITY_AMPLITUDE, last]
    out[R_STICK_FRACTION] = ring[C_STICK_FRACTION, last]
    out[R_FLAG] = F_STICK_SLIP if ring[C_STICK_FRACTION, last] > 0.0 else F_SLIP_CYCLE
    out[R_SETTLE_TIME] = last_min(ring, C_START, n, cycles)


@njit(**_OPTS)
def suggest_stop(p, o, t, deviation, st, ring, x_scale):
    """When an unsettled run would settle [s], from its own trend (as :func:`.settle.suggest_t_end`
    does for ``simulate``), or NaN where it shows none (growing, quasi-periodic, chaotic):

    * linearly stable, its cycles' amplitude falling (or no cycles): the deviation from
      steady sliding at the end, ``deviation`` (relative), extrapolated at the linear growth
      rate to SETTLED_DEVIATION;
    * its cycles converging: a least-squares line through ln(change) of period and
      amplitude from cycle to cycle against time, over the later half of the cycles kept
      (at least 4 changes), extrapolated to the change cycle_tol/4, and ``cycles`` more
      periods for the test to compare; a trend that does not fall, or reaches that only
      past 100 times the run, is none."""
    n = min(int(st[S_N_DONE]), MAX_CYCLES)
    g = p[P_GROWTH]
    falling = n < 2 or ring[C_AMPLITUDE, entry(n, 0)] < ring[C_AMPLITUDE, entry(n, 1)]
    if p[P_STABLE] == 1.0 and g < 0.0 and falling and deviation > SETTLED_DEVIATION:
        return t + math.log(deviation / SETTLED_DEVIATION) / -g
    n_all = int(st[S_N_DONE])
    changes = n - 1  # between the n cycles kept
    use = changes - changes // 2
    if use < 4:
        return np.nan
    sx = sy = sxx = sxy = 0.0
    for j in range(use):
        a, b = entry(n_all, j), entry(n_all, j + 1)
        c = _cycle_change(ring, a, b)
        if not (c > 0.0):
            return np.nan
        x = ring[C_START, a] + ring[C_PERIOD, a]  # the end of the later cycle
        y = math.log(c)
        sx += x
        sy += y
        sxx += x * x
        sxy += x * y
    den = use * sxx - sx * sx
    slope = (use * sxy - sx * sy) / den if den > 0.0 else 0.0
    if not slope < 0.0:
        return np.nan
    icpt = (sy - slope * sx) / use
    t_star = (math.log(0.25 * o[O_CYCLE_TOL]) - icpt) / slope
    t_star = max(t_star, t) + o[O_CYCLES] * ring[C_PERIOD, entry(n_all, 0)]
    return t_star if t_star < 100.0 * t else np.nan


@njit(**_OPTS)
def _cycle_change(ring, a, b):
    """The larger relative change of period and x amplitude from ring entry b to a."""
    return max(abs(ring[C_PERIOD, a] / ring[C_PERIOD, b] - 1.0), abs(ring[C_AMPLITUDE, a] / ring[C_AMPLITUDE, b] - 1.0))


#: length of the first step off the switching surface, in units of tau (as :mod:`.integrate`)
STEP_OFF = 1e-7


@njit(**_INLINE)
def row_mode(mode, p):
    """The law of row p's run: MODE_TABLE for the limit law on a row with a friction table."""
    return MODE_TABLE if mode == MODE_LIMIT and p[P_TABLE] != 0.0 else mode


@njit(**_OPTS)
def run_batch_scaled(mode, params, options, starts, out, samples, table):
    """Run i from starts[i] = (x, x') with params[i], results in out[i] (:func:`run_one`);
    atol is rtol times |x0| and V of each run, as in :func:`.integrate.simulate`;
    ``samples`` (n, m): x' every options[O_SAMPLE_STEP] tau of each run, or (n, 0).
    ``table``: YES where rows may have a friction table (P_TABLE), None where none has:
    numba prunes the branch on ``table is None`` before typing, so a batch without a
    table never compiles the table's slip (MODE_TABLE) and all it calls."""
    o = options.copy()
    for i in range(params.shape[0]):
        p = params[i]
        o[O_ATOL_X] = o[O_RTOL] * abs(p[P_X0])
        o[O_ATOL_V] = o[O_RTOL] * p[P_V]
        o[O_STEP_OFF] = STEP_OFF * p[P_TIME_SCALE]
        o[O_SAMPLE_STEP] = options[O_SAMPLE_STEP] * p[P_TIME_SCALE]
        run_one(row_mode(mode, p), p, o, starts[i, 0], starts[i, 1], out[i], samples[i], table)
