"""Integrators for the nonlinear sprag models: the smooth law, and the stick-slip limit.

Equations (SI units; K = k cos^2 + k2, P = k sin cos, Q = k sin^2 + kc):

* 1-DOF, Eqs. 5-6:   m x'' = mu(V - x') N - K x,            N = L + P x
* 2-DOF, Eqs. 24-25: m x'' = mu(V - x') N - K x - P y,      N = -kc y
                     m y'' = -P x - Q y - L

(Eq. 5 is Eq. 6 substituted into m x'' + K x = mu N; we keep N explicit because it is
what loss of contact is about.)  Viscous dampers on the mass (issue 27, not in the paper)
add -c_x x' to the first equation and -c_y y' to the second (:attr:`Realisation.damping_x`,
``damping_y``; 0 by default, which leaves the right-hand sides as they were); while
sticking, x' = V, so the friction a stick needs is K x (+ P y) + c_x V.

Two ways to integrate them (:data:`METHODS`):

``RK45``, ``DOP853``, ``Radau``, ``BDF``, ``LSODA``
    the paper's smooth law (Eq. 53) with :func:`scipy.integrate.solve_ivp`.  Near
    w = V - x' = 0 the law's slope is about alpha mu_s, a large positive damping: the
    smooth problem is stiff during quasi-sticking, increasingly so as alpha grows.
``event-driven``
    the non-smooth limit alpha -> infinity (:meth:`FrictionLaw.limit_coefficient`) with
    set-valued stiction mu in [-mu_s, mu_s] at w = 0.  Slip phases are integrated with
    DOP853 (they are not stiff: there is no regularisation left); the switch from slip
    to stick is located as the root of w = 0 by the integrator's event finder; a stick
    is kept only if the friction it needs, F = K x (1-DOF) or K x + P y (2-DOF), lies in
    the friction cone |F| <= mu_s N; the stick phase is x = x_s + V (t - t_s), in closed
    form for 1-DOF (the exit point K x = +-mu_s (L + P x) is linear in x, so the switch
    back to slip is exact) and integrated for y with exit events for 2-DOF.

Tolerances: ``atol`` is ``rtol`` times the natural scale of each state (|x0| for
displacements, V for velocities), so a single number sets the accuracy.  The default
method and rtol (:data:`DEFAULT_METHOD`, :data:`DEFAULT_RTOL`) are chosen from the
work-precision benchmark ``benchmarks/bench_integrators.py`` (see docs/nonlinear.md).

Every run records: the sampled time series; the crossings of the Poincare section
x = x0 upwards; the extrema of x; the sticking intervals (exact stick for the
event-driven method; |w| below the law's peak speed, the regularising branch, for the
smooth law); and stops at loss of contact (N <= 0), where the model no longer holds.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Callable, Optional

import numpy as np

from sprag_atlas.costs import format_bytes
from sprag_atlas.errors import InputError, name
from sprag_atlas import vocabulary as V
from sprag_atlas.vocabulary import check_number
from sprag_atlas.simulate.realise import Realisation, linearised_eigenvalues

SMOOTH_METHODS = V.SMOOTH_METHODS
EVENT_DRIVEN = V.EVENT_DRIVEN
METHODS = V.SIMULATE["method"].choices

#: The default integrator and tolerance, from benchmarks/bench_integrators.py (table in
#: docs/nonlinear.md): at rtol 1e-6 the event-driven method gives the limit cycle's period
#: and amplitude to <= 1.2e-7 and 6e-7 of its rtol-1e-12 reference in 0.1-0.3 s for both
#: paper examples -- the cheapest of all methods at every accuracy, and it computes the
#: alpha -> infinity limit that the smooth law only approaches (2.5 % in period at alpha = 100).
#: For the paper's smooth law, DEFAULT_SMOOTH_METHOD (LSODA switches to its stiff mode in
#: quasi-sticking; explicit RK45/DOP853 are 10x slower in Case II, where the
#: regularisation is stiff) at rtol 1e-8 gives <= 1e-7 in 0.3-0.4 s.
DEFAULT_METHOD = V.SIMULATE["method"].default
DEFAULT_SMOOTH_METHOD = "LSODA"
DEFAULT_RTOL = V.SIMULATE["rtol"].default
#: Default run length [units of tau = t sqrt(k2/m)], output step and start.
DEFAULT_T_END = V.SIMULATE["t_end"].default
DEFAULT_OUTPUT_STEP = V.SIMULATE["output_step"].default
DEFAULT_PERTURBATION = V.SIMULATE["perturbation"].default
#: Step budget of one run (all methods; the event-driven one counts each closed-form
#: stick phase as a step too).  Measured on the paper's Case V (bench host, 1 core):
#: 3,000 steps/s event-driven (DOP853 with event location), 21,000 LSODA, 4,600 DOP853,
#: 2,300 Radau (fewer on a loaded host); so the default ends a run that cannot finish
#: after about 5 s (LSODA) to 45 s (Radau), while the default run (t_end = 300) takes
#: 1,000 (event-driven) to 20,000 (Radau, BDF at rtol 1e-8) steps.
DEFAULT_MAX_STEPS = V.SIMULATE["max_steps"].default
#: Limit on the number of output samples, t_end/output_step + 1: 10^7 samples are 490 MB
#: of 1-DOF time series (650 MB for 2-DOF, :func:`sample_bytes`) before the copies made
#: while integrating and writing.  The default run has 6,001.
DEFAULT_MAX_SAMPLES = V.SIMULATE["max_samples"].default
#: Float arrays per sample of a result: time, x, x', w, mu, N/L (+ y, y' for 2-DOF),
#: and one byte for ``sticking``.
_FLOAT_SERIES = {m.dof: 4 + 2 * m.dof for m in V.MODELS.values() if m.runs}
#: Limit-cycle test: the last LIMIT_CYCLE_CYCLES periods and amplitudes agree to this.
LIMIT_CYCLE_TOLERANCE = 1e-3
LIMIT_CYCLE_CYCLES = 3

#: How a run stopped (:data:`sprag_atlas.vocabulary.RUN_STATUSES`, the response flags'
#: words): at t_end, where N fell to 0, or in a stick that never ends.
STATUS_COMPLETED, STATUS_CONTACT_LOST, STATUS_STUCK = V.RUN_STATUSES
#: (the former name of :data:`STATUS_CONTACT_LOST`, whose word was ``loss_of_contact``)
STATUS_LOSS_OF_CONTACT = STATUS_CONTACT_LOST


class IntegrationError(RuntimeError):
    """The integrator failed (step size underflow, too many steps, ...)."""


def sample_count(t_end: float, output_step: float) -> int:
    """Number of output samples, floor(t_end/output_step + 1e-9) + 1, exactly (a Python int).

    The quotient is taken of the floats' exact rational values, so that no size
    overflows or rounds (t_end = 1e300 at output_step = 1e-300 gives 10^600 + 1).
    """
    q = Fraction(t_end) / Fraction(output_step) + Fraction(1, 10**9)
    return math.floor(q) + 1


def sample_bytes(model: str, samples: int) -> int:
    """Bytes of the time series of a result with ``samples`` samples (exact)."""
    return samples * (8 * _FLOAT_SERIES[V.MODELS[model].dof] + 1)


def _format_count(n: int) -> str:
    if n >= 10**300:
        return f"about 10^{len(str(n)) - 1}"
    return str(n) if n < 10**15 else f"{n:.3g}".replace("e+", "e")


def _round_up(x: Fraction) -> float:
    """x rounded up to 3 significant digits (a step that is surely large enough)."""
    digits = math.floor(math.log10(x)) - 2
    scale = Fraction(10) ** digits
    return float(math.ceil(x / scale) * scale)


def _check_count(name: str, value) -> int:
    """A positive integer option (an int, or a float with an integral value such as 1e6)."""
    if isinstance(value, bool):
        raise InputError(name, f"must be an integer >= 1, got {value!r}")
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        value = int(value)
    if not isinstance(value, int) or value < 1:
        raise InputError(name, f"must be an integer >= 1, got {value!r}")
    return value


def solve_ivp(*args, **kwargs):
    """:func:`scipy.integrate.solve_ivp` (scipy imported at a run's first call, not with
    this module: the command line's help needs none of it)."""
    from scipy.integrate import solve_ivp as scipy_solve_ivp

    return scipy_solve_ivp(*args, **kwargs)


class _StepBudget:
    """Counts the integrators' steps of one run, ends it past ``max_steps``, reports progress.

    :meth:`solver` wraps a scipy method in a subclass whose ``step`` counts first: the
    budget is shared by every ``solve_ivp`` call of a run (the event-driven method makes
    one per phase).  ``progress(t_tau)`` is called after each counted step.
    """

    def __init__(self, max_steps: int, time_scale: float, t_end: float, progress: Optional[Callable] = None,
                 hint: str = ""):
        self.max_steps = max_steps
        self.hint = hint
        self.time_scale = time_scale
        self.t_end = t_end
        self.progress = progress
        self.steps = 0
        self._classes: dict[str, type] = {}

    def tick(self, t: float) -> None:
        """One more step, taken from time t [s]."""
        self.steps += 1
        if self.steps > self.max_steps:
            raise InputError(
                "max_steps",
                f"the integration took more than {self.max_steps} steps by t = {t / self.time_scale:.6g} "
                f"(of t_end = {self.t_end:g}); raise {name('max_steps')} or shorten {name('t_end')}{self.hint}",
            )
        if self.progress is not None:
            self.progress(t / self.time_scale)

    def solver(self, method: str) -> type:
        cls = self._classes.get(method)
        if cls is None:
            import scipy.integrate  # scipy once a run starts, not for the command line's help

            budget = self

            class Counted(getattr(scipy.integrate, method)):
                def step(self):
                    budget.tick(self.t)
                    return super().step()

            Counted.__name__ = Counted.__qualname__ = f"Counted{method}"
            cls = self._classes[method] = Counted
        return cls


@dataclass(frozen=True)
class LimitCycle:
    """A detected periodic orbit: period [s], amplitude (half peak-to-peak of x) [m]."""

    period: float
    amplitude: float
    stick_fraction: float
    velocity_amplitude: float
    start_time: float
    cycles_checked: int
    #: half the peak-to-peak y of the cycle [m] (2-DOF: the normal vibration; NaN for 1-DOF)
    amplitude_y: float = float("nan")

    def to_attrs(self) -> dict:
        out = {
            "period": self.period,
            "amplitude": self.amplitude,
            "stick_fraction": self.stick_fraction,
            "velocity_amplitude": self.velocity_amplitude,
            "limit_cycle_start_time": self.start_time,
            "limit_cycle_cycles_checked": self.cycles_checked,
        }
        if math.isfinite(self.amplitude_y):
            out["amplitude_y"] = self.amplitude_y
        return out


@dataclass
class SimulationResult:
    """One run: time series, events and what was detected."""

    realisation: Realisation
    method: str
    rtol: float
    atol: tuple[float, ...]
    perturbation: float
    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    vertical: np.ndarray | None
    vertical_velocity: np.ndarray | None
    relative_velocity: np.ndarray
    friction_coefficient: np.ndarray
    normal_force_ratio: np.ndarray
    sticking: np.ndarray
    status: str
    message: str
    stop_time: float
    section_times: np.ndarray
    extremum_times: np.ndarray
    extremum_values: np.ndarray
    stick_intervals: np.ndarray  # shape (n, 2)
    limit_cycle: LimitCycle | None
    rhs_evaluations: int
    cpu_time: float
    linear_eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    steps: int = 0  # integrator steps counted against max_steps
    #: how the run settled, when run until it does (:class:`sprag_atlas.simulate.settle.Settling`)
    settling: object | None = None

    @property
    def stick_fraction_total(self) -> float:
        """Fraction of the whole run spent sticking."""
        if self.stop_time <= 0:
            return 0.0
        return float(np.sum(self.stick_intervals[:, 1] - self.stick_intervals[:, 0]) / self.stop_time)


# ----------------------------------------------------------------------------- model
class _System:
    """The realised equations as fast scalar closures."""

    def __init__(self, real: Realisation):
        self.real = real
        r = real
        self.m = r.mass
        self.K = r.sliding_stiffness
        self.P = r.coupling_stiffness
        self.L = r.preload
        self.V = r.belt_speed
        self.two_dof = r.two_dof
        self.kc = r.contact_stiffness if self.two_dof else 0.0
        self.Q = r.inclined_stiffness * r.sin_theta**2 + self.kc
        self.x0 = r.steady_displacement
        self.y0 = r.steady_vertical if self.two_dof else 0.0
        self.mu_s = r.law.mu_static
        self.law = r.law
        self.cx = r.damping_x  # the dampers [N s/m] (issue 27): -c_x x', -c_y y'
        self.cy = r.damping_y if self.two_dof else 0.0

    def normal_force(self, z) -> float:
        if self.two_dof:
            return -self.kc * z[2]
        return self.L + self.P * z[0]

    def required_friction(self, z) -> float:
        """Friction force that keeps x'' = 0 while sticking (x' = V: the damper's c_x V too)."""
        f = self.K * z[0] + self.P * z[2] if self.two_dof else self.K * z[0]
        return f + self.cx * self.V if self.cx else f

    def stick_is_consistent(self, z, slack: float) -> bool:
        """Whether a stick can start at z (with x' = V): the friction it needs is in the cone.

        |F| <= mu_s N, or F on the cone's boundary within ``slack`` (relative) with the
        motion along the stick carrying it inside: then the exact solution makes a slip
        excursion of size O(slack^2) before sticking, which is below the tolerance.
        """
        n = self.normal_force(z)
        f = self.required_friction(z)
        mu_s, V = self.mu_s, self.V
        g_hi, g_lo = f - mu_s * n, -f - mu_s * n
        if g_hi <= 0.0 and g_lo <= 0.0:
            return True
        tol = slack * (abs(f) + mu_s * abs(n))
        if self.two_dof:
            f_dot = self.K * V + self.P * z[3]
            n_dot = -self.kc * z[3]
        else:
            f_dot = self.K * V
            n_dot = self.P * V
        if 0.0 < g_hi <= tol:
            return f_dot - mu_s * n_dot < 0.0
        if 0.0 < g_lo <= tol:
            return -f_dot - mu_s * n_dot < 0.0
        return False

    def never_unsticks(self) -> bool:
        """2-DOF: whether a stick still on at t_end never ends -- both cone edges recede
        along the quasi-static stick, as the batched kernels decide ``stuck``
        (:func:`._batch_kernels_2d.never_unsticks`, the same arithmetic).

        While sticking x' = V and, quasi-statically, y = -(P x + L)/Q, so y' = -P V/Q;
        F = K x + P y + c_x V and N = -kc y change at V (K - P^2/Q) and V kc P/Q, and the
        edges F - mu_s N, -F - mu_s N at V (K - (P + mu_s kc) P/Q) and
        V (-K + (P - mu_s kc) P/Q): both <= 0 is the 2-DOF form of the 1-DOF condition
        K -+ mu_s P (no edge ahead, :meth:`stick_exit`).
        """
        kc, mu_s, q = self.kc, self.mu_s, self.Q
        hi = self.K - (self.P + mu_s * kc) * self.P / q
        lo = -self.K + (self.P - mu_s * kc) * self.P / q
        return bool(hi <= 0.0 and lo <= 0.0)

    def stick_exit(self, xs: float) -> tuple[float, float]:
        """1-DOF stick from x = xs: (time to the exit, sgn(w) after it), or (inf, 0) for none.

        The exits are where K x + c_x V = +-mu_s (L + P x), linear in x, so in closed form.
        """
        K, P, L, mu_s, V = self.K, self.P, self.L, self.mu_s, self.V
        hi, lo = mu_s * L, -mu_s * L
        if self.cx:
            hi, lo = hi - self.cx * V, lo - self.cx * V
        candidates = []
        if (K - mu_s * P) > 0.0:  # upper: F - mu_s N rises with x
            candidates.append((max((hi / (K - mu_s * P) - xs) / V, 0.0), 1.0))
        if (K + mu_s * P) < 0.0:  # lower: -F - mu_s N rises with x
            candidates.append((max((lo / (K + mu_s * P) - xs) / V, 0.0), -1.0))
        return min(candidates) if candidates else (math.inf, 0.0)

    def damped(self, f, stick: bool = False):
        """``f`` with the dampers' forces -c_x x' and -c_y y' added (``f`` itself where both
        are 0, so undamped runs are unchanged); ``stick``: x'' stays 0 (friction takes c_x V)."""
        cx, cy = (0.0 if stick else self.cx) / self.m, self.cy / self.m
        if not (cx or cy):
            return f
        if self.two_dof:

            def g(t, z):
                d = f(t, z)
                return (d[0], d[1] - cx * z[1], d[2], d[3] - cy * z[3])

        else:

            def g(t, z):
                d = f(t, z)
                return (d[0], d[1] - cx * z[1])

        return g

    def smooth_rhs(self):
        m, K, P, L, V, kc, Q = self.m, self.K, self.P, self.L, self.V, self.kc, self.Q
        mu = self.law.coefficient_scalar
        if self.two_dof:

            def f(t, z):
                x, v, y, vy = z
                return (v, (mu(V - v) * (-kc * y) - K * x - P * y) / m, vy, (-P * x - Q * y - L) / m)

        else:

            def f(t, z):
                x, v = z
                return (v, (mu(V - v) * (L + P * x) - K * x) / m)

        return self.damped(f)

    def slip_rhs(self, sign: float):
        """Right-hand side in a slip phase with sgn(w) = sign (alpha -> infinity limit)."""
        m, K, P, L, V, kc, Q = self.m, self.K, self.P, self.L, self.V, self.kc, self.Q
        level = getattr(self.law, "level_scalar", None)
        if level is not None:  # a measured curve (simulate/table.py): its mu(|w|) in the slip phases
            return self.damped(self._tabled_slip_rhs(sign, level))
        mk = self.law.mu_kinetic
        dm = self.law.mu_kinetic - self.law.mu_static
        b = self.law.decay_rate
        exp = math.exp
        if self.two_dof:

            def f(t, z):
                x, v, y, vy = z
                mu = sign * (mk - dm * exp(-b * abs(V - v)))
                return (v, (mu * (-kc * y) - K * x - P * y) / m, vy, (-P * x - Q * y - L) / m)

        else:

            def f(t, z):
                x, v = z
                mu = sign * (mk - dm * exp(-b * abs(V - v)))
                return (v, (mu * (L + P * x) - K * x) / m)

        return self.damped(f)

    def _tabled_slip_rhs(self, sign: float, level):
        """:meth:`slip_rhs` without the dampers on a law given as ``level(|w|)``."""
        m, K, P, L, V, kc, Q = self.m, self.K, self.P, self.L, self.V, self.kc, self.Q
        if self.two_dof:

            def f(t, z):
                x, v, y, vy = z
                return (v, (sign * level(abs(V - v)) * (-kc * y) - K * x - P * y) / m, vy, (-P * x - Q * y - L) / m)

        else:

            def f(t, z):
                x, v = z
                return (v, (sign * level(abs(V - v)) * (L + P * x) - K * x) / m)

        return f

    def stick_rhs(self):
        """2-DOF stick phase: x' = V, x'' = 0, y free (its damper acting)."""
        m, P, Q, L, V = self.m, self.P, self.Q, self.L, self.V

        def f(t, z):
            x, v, y, vy = z
            return (V, 0.0, vy, (-P * x - Q * y - L) / m)

        return self.damped(f, stick=True)


def _event(fun, terminal=False, direction=0.0):
    fun.terminal = terminal
    fun.direction = direction
    return fun


class _StepConsistentEvent:
    """An event function that gives the root finder the same end values the sign test saw.

    solve_ivp detects a crossing from the event at the step's end points (t, y), then
    brackets the root with the dense output sol(t).  For LSODA the dense output at the
    step's start need not equal the state there, so the bracket can lose its sign change
    ("f(a) and f(b) must have different signs").  The first evaluation at each time is the
    end-point one (solve_ivp evaluates every new step end before any root search);
    later evaluations at exactly that time return it, so the bracket is always valid.
    """

    def __init__(self, fun, terminal=False, direction=0.0):
        self.fun = fun
        self.terminal = terminal
        self.direction = direction
        self._cache: dict[float, float] = {}

    def __call__(self, t, z):
        hit = self._cache.get(t)
        if hit is not None:
            return hit
        value = self.fun(t, z)
        if len(self._cache) >= 2:
            self._cache.pop(next(iter(self._cache)))
        self._cache[t] = value
        return value


# ------------------------------------------------------------------------- driver
@dataclass(frozen=True)
class _Options:
    """The checked run options; ``t_end`` and ``output_step`` in tau, sizes exact ints."""

    method: str
    rtol: float
    t_end: float
    perturbation: float
    output_step: float
    samples: int
    max_steps: int


def _check_options(real, method, rtol, t_end, perturbation, output_step, max_steps, max_samples) -> _Options:
    """Validate the run options (before anything is allocated)."""
    if method not in METHODS:
        raise InputError("method", f"must be one of {', '.join(METHODS)}; got {method!r}")
    if method != EVENT_DRIVEN and hasattr(real.law, "level_scalar"):
        raise InputError("method", f"a friction table is the law of the {EVENT_DRIVEN} method's slip phases (exact "
                                   f"stick and slip); {method} integrates Eq. 53's regularised law")
    rtol = check_number("rtol", rtol)
    if not (V.SIMULATE["rtol"].low <= rtol <= V.SIMULATE["rtol"].high):
        raise InputError("rtol", f"must be in [{V.SIMULATE['rtol'].range_text.replace(' ... ', ', ')}], got {rtol!r}")
    t_end = check_number("t_end", t_end, positive=True)
    output_step = check_number("output_step", output_step, positive=True)
    if not math.isfinite(t_end * real.time_scale):
        raise InputError("t_end", f"t_end = {t_end:g} tau is {t_end * real.time_scale:g} s: too long")
    perturbation = check_number("perturbation", perturbation)
    if not 0.0 < abs(perturbation) < 1.0:
        raise InputError("perturbation", f"must satisfy 0 < |perturbation| < 1 (a fraction of V), got {perturbation!r}")
    if output_step > t_end:
        raise InputError("output_step", f"must not exceed t_end = {t_end:g}")
    max_steps = _check_count("max_steps", max_steps)
    max_samples = _check_count("max_samples", max_samples)
    samples = sample_count(t_end, output_step)
    if samples > max_samples:
        need = Fraction(t_end) / (max_samples - 1) if max_samples > 1 else None
        raise InputError(
            "output_step",
            f"t_end = {t_end:g} at output_step = {output_step:g} gives {_format_count(samples)} samples "
            f"({format_bytes(sample_bytes(real.model, samples))} of time series), more than max_samples = "
            f"{max_samples}; " + (f"use {name('output_step', f'{_round_up(need):g}')} or more, "
                                  if need is not None else "")
            + f"shorten {name('t_end')}, or raise {name('max_samples')}",
        )
    return _Options(method, rtol, t_end, perturbation, output_step, samples, max_steps)


#: Radau (L-stable) may step over the 2-DOF contact mode when it is this many times faster
#: than the sliding mode (undamped frequencies): it damps that vibration, which a stiff
#: contact barely excites.  Measured (Case V point, rtol 1e-6): at gamma = 1e8 Radau then
#: takes 29,000 steps (7 s) and its limit cycle agrees with the 1-DOF model's (the rigid
#: limit) to 1e-9 in period and 5e-8 in amplitude; at gamma = 1e4 (ratio 92) 55,000 steps
#: instead of 226,000, the same cycle to 1e-11.
CONTACT_MODE_RATIO = 30.0


def _cap_frequency(real: Realisation, method: str, lam: np.ndarray) -> float:
    """The fastest oscillation the steps must resolve [rad/tau].

    That of the linearisation (its eigenvalues' imaginary parts) or of the undamped
    system (slope C_mu = 0), whose frequencies the nonlinear cycles keep; a fast
    non-oscillating mode (a large real eigenvalue) is left to the error control, so that
    an implicit method can step over it (beta = 1e8: eigenvalues -1e8 and -1e-8 per tau;
    a cap from |lambda| asked 2e10 steps of every method).  With Radau, a 2-DOF contact
    mode :data:`CONTACT_MODE_RATIO` times faster than the sliding mode is left out too.
    """
    undamped = linearised_eigenvalues(replace(real, friction_slope=0.0, damping_x=0.0, damping_y=0.0))
    if real.two_dof and method == "Radau":
        slow = np.sort(np.abs(undamped))
        if slow[-1] > CONTACT_MODE_RATIO * slow[0]:
            sliding = lam[np.argsort(np.abs(lam))][:2]
            return max(float(np.max(np.abs(sliding.imag))), float(slow[1]), 1e-3)
    return max(float(np.max(np.abs(lam.imag))), float(np.max(np.abs(undamped))), 1e-3)


def _stiffness_hint(method: str, lam: np.ndarray) -> str:
    """For an explicit method on a linearisation with a fast decaying or growing mode: a hint."""
    if method not in (EVENT_DRIVEN, "RK45", "DOP853"):
        return ""
    fast = float(np.max(np.abs(lam)))
    if fast <= 1e3 * max(float(np.max(np.abs(lam.imag))), 1.0):
        return ""
    return (f"; the linearised system is stiff (an eigenvalue of {fast:.3g} per tau): an implicit method "
            f"({name('method', 'LSODA')}, Radau or BDF, on the smooth law) steps over it")


def _check_step_bound(real, method, t_stop, max_step, max_steps):
    """Refuse up front a run whose steps, capped at ``max_step``, cannot fit in ``max_steps``.

    Every phase of every method is stepped at most ``max_step`` apart, except the 1-DOF
    event-driven stick phases (closed form), so ceil(t_stop/max_step) steps is a lower
    bound there.  A stiff contact (gamma >> 1) puts a fast vertical mode of frequency
    about sqrt(gamma k/m) into the 2-DOF model; resolving it is what makes such runs long
    for every method but Radau, which may step over it (:func:`_cap_frequency`; measured
    at gamma = 1e8 without the cap: LSODA and BDF took more than 50,000 steps by t = 1.4).
    """
    if not real.two_dof and method == EVENT_DRIVEN:
        return
    if not (max_step > 0.0 and math.isfinite(max_step)):
        raise InputError("max_step", f"the linearised system has no finite time scale (max step {max_step!r})")
    needed = math.ceil(Fraction(t_stop) / Fraction(max_step))
    if needed <= max_steps:
        return
    period = 4.0 * max_step / real.time_scale  # the fastest linear oscillation's period [tau]
    hint = ""
    if real.two_dof and real.gamma is not None and real.gamma > 1e3 and method != "Radau":
        hint = (f"; the contact is stiff (gamma = {real.gamma:g}) and its fast vertical mode sets the step: "
                f"{name('method', 'Radau')} steps over that mode (on the smooth law), or run {name('model', '1d')}, "
                "the rigid-contact "
                "limit that the 2-DOF model approaches as gamma grows")
    raise InputError(
        "max_steps",
        f"t_end = {t_stop / real.time_scale:g} needs at least {_format_count(needed)} steps (a step is at most a "
        f"quarter of the fastest linear oscillation's period, {period:.3g}), more than max_steps = {max_steps}; "
        f"shorten {name('t_end')} or raise {name('max_steps')}{hint}",
    )


def simulate(real: Realisation, *, method: str = DEFAULT_METHOD, rtol: float = DEFAULT_RTOL,
             t_end: float = DEFAULT_T_END, perturbation: float = DEFAULT_PERTURBATION,
             output_step: float = DEFAULT_OUTPUT_STEP, cycle_tolerance: float = LIMIT_CYCLE_TOLERANCE, max_steps: int = DEFAULT_MAX_STEPS,
             max_samples: int = DEFAULT_MAX_SAMPLES, progress: Optional[Callable[[float], None]] = None,
             ) -> SimulationResult:
    """Integrate the realised model from a small perturbation of steady sliding.

    Parameters
    ----------
    real : Realisation
        From :func:`~.realise.realise`.
    method : str
        One of :data:`METHODS`.
    rtol : float
        Relative tolerance; ``atol`` is rtol times |x0| (displacements) and V (velocities).
    t_end, output_step : float
        Run length and sampling step, in units of tau = t sqrt(k2/m) (equal to seconds
        with the default m = 1 kg, k2 = 1 N/m).
    perturbation : float
        Initial velocity x'(0) = perturbation * V, at x(0) = x0 (and y(0) = y0).
    cycle_tolerance : float
        Relative agreement of the last periods and amplitudes for a limit cycle.
    max_steps : int
        Step budget of the run (:data:`DEFAULT_MAX_STEPS`): a run that would need more
        is refused up front where a lower bound shows it, else stopped when it takes
        one step more, with an InputError on ``max_steps``.
    max_samples : int
        Limit on the output samples, floor(t_end/output_step) + 1
        (:data:`DEFAULT_MAX_SAMPLES`), checked before anything is allocated.
    progress : callable, optional
        Called as ``progress(t)`` [tau] after each step.

    Returns
    -------
    SimulationResult
        ``status`` is ``"completed"``, ``"contact_lost"`` (N <= 0 reached: stopped
        there, see ``message``) or ``"stuck"`` (a stick phase that never ends: 1-DOF, no
        cone edge ahead; 2-DOF, a stick on at t_end whose cone edges recede,
        :meth:`_System.never_unsticks`) -- the words of the response flags
        (:data:`sprag_atlas.vocabulary.RUN_STATUSES`).

    Raises
    ------
    InputError
        On bad options, on a run past ``max_samples``, and on a run past ``max_steps``
        (field ``max_steps``).
    IntegrationError
        When the integrator fails.
    """
    options = _check_options(real, method, rtol, float(t_end), float(perturbation), float(output_step), max_steps,
                             max_samples)
    run = _prepare(real, options, progress)
    start = _time.process_time()
    trajectory = _run_event_driven(run) if run.method == EVENT_DRIVEN else _run_smooth(run)
    cpu = _time.process_time() - start
    return _result(run, trajectory, cpu, cycle_tolerance)


@dataclass(frozen=True)
class _Run:
    """What one integration needs: the system, the options and the limits, in SI units."""

    system: _System
    method: str
    rtol: float
    atol: tuple[float, ...]
    perturbation: float
    z0: np.ndarray  # the initial state (x, x'[, y, y'])
    t_stop: float  # [s]
    t_eval: np.ndarray  # the output times [s]
    max_step: float  # [s], so that no oscillation is stepped over (events)
    budget: _StepBudget
    eigenvalues: np.ndarray  # of the linearisation at steady sliding [1/tau]


def _max_step(real: Realisation, method: str, lam: np.ndarray) -> float:
    """The step cap [s]: a quarter of the fastest oscillation's period, so that no event is stepped over."""
    omega = _cap_frequency(real, method, lam) / real.time_scale  # [rad/s]
    return 0.25 * 2 * math.pi / omega


def check_run(real: Realisation, *, method: str = DEFAULT_METHOD, rtol: float = DEFAULT_RTOL,
              t_end: float = DEFAULT_T_END, perturbation: float = DEFAULT_PERTURBATION,
              output_step: float = DEFAULT_OUTPUT_STEP, max_steps: int = DEFAULT_MAX_STEPS, max_samples: int = DEFAULT_MAX_SAMPLES, **_ignored) -> None:
    """The up-front refusals of :func:`simulate` for these options (InputError), without running.

    The options, the samples against ``max_samples`` and the lower bound on the steps
    against ``max_steps``: what a run of length ``t_end`` would be refused for before it
    starts.  Other keywords of :func:`simulate` are accepted and ignored.
    """
    options = _check_options(real, method, rtol, float(t_end), float(perturbation), float(output_step), max_steps,
                             max_samples)
    lam = linearised_eigenvalues(real)
    _check_step_bound(real, options.method, options.t_end * real.time_scale, _max_step(real, options.method, lam),
                      options.max_steps)


def _prepare(real: Realisation, options: _Options, progress) -> _Run:
    """The tolerances, the initial state, the step cap (refused up front if the steps cannot
    fit in the budget) and the output times of a run."""
    ts = real.time_scale
    t_stop = options.t_end * ts
    rtol = options.rtol
    x_scale = abs(real.steady_displacement)
    v_scale = real.belt_speed
    start = [real.steady_displacement, options.perturbation * real.belt_speed]
    if real.two_dof:
        y_scale = abs(real.steady_vertical)
        atol = (rtol * x_scale, rtol * v_scale, rtol * y_scale, rtol * v_scale * y_scale / x_scale)
        start += [real.steady_vertical, 0.0]
    else:
        atol = (rtol * x_scale, rtol * v_scale)
    lam = linearised_eigenvalues(real)
    max_step = _max_step(real, options.method, lam)
    _check_step_bound(real, options.method, t_stop, max_step, options.max_steps)
    budget = _StepBudget(options.max_steps, ts, options.t_end, progress, _stiffness_hint(options.method, lam))
    t_eval = np.arange(options.samples) * (options.output_step * ts)
    return _Run(_System(real), options.method, rtol, atol, options.perturbation, np.array(start), t_stop, t_eval,
                max_step, budget, lam)


@dataclass(frozen=True)
class _Stop:
    """How a run ended: ``status`` (:data:`STATUS_COMPLETED`, ...), a message, the time [s]."""

    status: str
    message: str
    time: float


def _completed(run: _Run) -> _Stop:
    return _Stop(STATUS_COMPLETED, "completed", float(run.t_stop))


def _stuck(t_in: float, t_stop: float, condition: str = "(both edges of the friction cone recede along the "
           "stick: K - (P + mu_s kc) P/Q <= 0 and -K + (P - mu_s kc) P/Q <= 0)") -> _Stop:
    """A stick from ``t_in`` [s] that never ends (1-DOF: no cone edge ahead; 2-DOF: its
    edges recede, :meth:`_System.never_unsticks`), reported at ``t_stop`` [s]."""
    return _Stop(STATUS_STUCK, (
        f"stuck from t = {t_in:.6g} s on: the static friction mu_s N grows faster than the spring force "
        f"{condition}, so the stick phase never ends; the run stops at t_end"), t_stop)


def _loss_of_contact(t: float, real: Realisation) -> _Stop:
    return _Stop(STATUS_CONTACT_LOST, (
        f"loss of contact at t = {t:.6g} s: the normal force N fell to 0; the model "
        f"({'Eqs. 5-6' if real.model == '1d' else 'Eqs. 24-25'}) assumes N > 0 and no longer holds, so the run stops here"
    ), t)


@dataclass(frozen=True)
class _Trajectory:
    """What an integrator returns: the sampled states and the events of the run."""

    time: np.ndarray  # [s]
    states: np.ndarray  # (x, x'[, y, y']) by time, shape (2 or 4, n)
    sticking: np.ndarray  # bool by time
    stop: _Stop
    section_times: np.ndarray  # upward crossings of x = x0 [s]
    extremum_times: np.ndarray  # [s]
    extremum_values: np.ndarray  # x at the extrema [m]
    stick_intervals: np.ndarray  # (start, end) [s], shape (n, 2)
    rhs_evaluations: int
    #: (time [s], y [m]) at the extrema of y (2-DOF), shape (n, 2)
    y_extrema: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


def _result(run: _Run, trajectory: _Trajectory, cpu: float, cycle_tolerance: float) -> SimulationResult:
    """The result of a run: the observables along the trajectory, and the limit cycle."""
    sysm, real, tr = run.system, run.system.real, trajectory
    z = tr.states
    w = real.belt_speed - z[1]
    n = sysm.normal_force(z)
    if run.method == EVENT_DRIVEN:
        mu = real.law.limit_coefficient(w)
        if np.any(tr.sticking):  # while sticking the friction is what the stick needs (set-valued law)
            mu = np.where(tr.sticking, sysm.required_friction(z) / np.where(n != 0, n, np.nan), mu)
            w = np.where(tr.sticking, 0.0, w)
    else:
        mu = real.law.coefficient(w)
    cycle = detect_limit_cycle(tr.section_times, tr.extremum_times, tr.extremum_values, tr.stick_intervals,
                               x_scale=abs(real.steady_displacement), stop_time=tr.stop.time,
                               tolerance=cycle_tolerance, time=tr.time, velocity=z[1],
                               y_extrema=tr.y_extrema if sysm.two_dof else None,
                               y_scale=abs(real.steady_vertical) if sysm.two_dof else None)
    return SimulationResult(
        realisation=real, method=run.method, rtol=run.rtol, atol=tuple(float(a) for a in run.atol),
        perturbation=run.perturbation, time=tr.time, displacement=z[0], velocity=z[1],
        vertical=z[2] if sysm.two_dof else None, vertical_velocity=z[3] if sysm.two_dof else None,
        relative_velocity=w, friction_coefficient=mu, normal_force_ratio=n / sysm.L, sticking=tr.sticking,
        status=tr.stop.status, message=tr.stop.message, stop_time=tr.stop.time, section_times=tr.section_times,
        extremum_times=tr.extremum_times, extremum_values=tr.extremum_values, stick_intervals=tr.stick_intervals,
        limit_cycle=cycle, rhs_evaluations=int(tr.rhs_evaluations), cpu_time=cpu, linear_eigenvalues=run.eigenvalues,
        steps=run.budget.steps,
    )


def _intervals(pairs) -> np.ndarray:
    return np.asarray(pairs, float).reshape(-1, 2)


# ------------------------------------------------------------------ the smooth law
def _run_smooth(run: _Run) -> _Trajectory:
    """One ``solve_ivp`` call on the smooth law (Eq. 53), with its events."""
    sysm, real = run.system, run.system.real
    x0, V = sysm.x0, sysm.V
    peak = real.law.peak_speed()
    band = peak if peak is not None else 1.0 / real.law.alpha
    ev = _StepConsistentEvent
    contact = ev(lambda t, z: sysm.normal_force(z), terminal=True, direction=-1.0)
    section = ev(lambda t, z: z[0] - x0, direction=1.0)
    extremum = ev(lambda t, z: z[1])
    band_hi = ev(lambda t, z: (V - z[1]) - band)
    band_lo = ev(lambda t, z: (V - z[1]) + band)
    events = (contact, section, extremum, band_hi, band_lo)
    if sysm.two_dof:  # the extrema of y (the normal vibration's amplitude)
        events += (ev(lambda t, z: z[3]),)
    sol = _solve_smooth(run, events)
    stop = _completed(run)
    if sol.status == 1 and sol.t_events[0].size:
        stop = _loss_of_contact(float(sol.t_events[0][0]), real)
    # sticking intervals: |w| < band (the regularising branch of the law)
    crossings = np.sort(np.concatenate([sol.t_events[3], sol.t_events[4]]))
    sticks = _band_intervals(crossings, abs(V - run.z0[1]) < band, stop.time)
    return _Trajectory(
        time=sol.t, states=sol.y, sticking=np.abs(V - sol.y[1]) < band, stop=stop,
        section_times=np.asarray(sol.t_events[1], float), extremum_times=np.asarray(sol.t_events[2], float),
        extremum_values=np.asarray(sol.y_events[2][:, 0] if sol.y_events[2].size else np.zeros(0), float),
        stick_intervals=_intervals(sticks), rhs_evaluations=sol.nfev,
        y_extrema=_y_extrema(sol, 5) if sysm.two_dof else np.zeros((0, 2)),
    )


def _y_extrema(sol, index: int) -> np.ndarray:
    """(time, y) at the events ``index`` (y' = 0) of a solve_ivp solution, shape (n, 2)."""
    t = np.asarray(sol.t_events[index], float)
    y = np.asarray(sol.y_events[index][:, 2], float) if t.size else np.zeros(0)
    return np.stack([t, y], axis=1)


def _solve_smooth(run: _Run, events):
    """``solve_ivp`` over the whole run, its failures as :class:`IntegrationError`."""
    method, rtol = run.method, run.rtol
    try:
        sol = solve_ivp(
            run.system.smooth_rhs(), (0.0, run.t_stop), run.z0, method=run.budget.solver(method), rtol=rtol,
            atol=np.asarray(run.atol), t_eval=run.t_eval, events=events, max_step=run.max_step,
        )
    except InputError:  # the step budget (an InputError is a ValueError too)
        raise
    except ValueError as exc:  # scipy's event root bracketing on a dense output that jumps at a step
        raise IntegrationError(
            f"{method} at rtol = {rtol:g}: locating an event failed ({exc}); scipy's dense output of {method} "
            "is not continuous across steps here -- use another method or rtol"
        ) from None
    if sol.status == -1:
        raise IntegrationError(f"{method} failed at rtol = {rtol:g}: {sol.message}")
    return sol


def _band_intervals(crossings: np.ndarray, inside: bool, stop_time: float) -> list:
    """The intervals between successive crossings of the band's edges, starting ``inside``
    or not at t = 0."""
    sticks = []
    t_open = 0.0 if inside else None
    for tc in crossings:
        if inside:
            sticks.append((t_open, float(tc)))
            inside = False
        else:
            t_open = float(tc)
            inside = True
    if inside:
        sticks.append((t_open, stop_time))
    return sticks


# ------------------------------------------------------------ the event-driven method
@dataclass(frozen=True)
class _Phase:
    """The state where a phase of the event-driven method starts, or where the run stopped."""

    t: float  # [s]
    z: np.ndarray
    state: str  # "slip" or "stick"
    sign: float  # sgn(w) of a slip phase
    stop: _Stop | None = None  # the run ends here


class _Record:
    """The samples and events of an event-driven run, added phase by phase."""

    def __init__(self, t_eval: np.ndarray, dim: int):
        self.t_eval, self.dim = t_eval, dim
        self.times, self.states, self.sticking = [], [], []
        self.sections, self.extremum_times, self.extremum_values, self.sticks = [], [], [], []
        self.y_extrema: list[np.ndarray] = []  # (time, y) at the extrema of y (2-DOF)
        self.rhs_evaluations = 0
        self._after_kept = 0  # index in t_eval of the first output time after the last kept

    def samples(self, t_from: float, t_to: float) -> np.ndarray:
        """The output times in [t_from, t_to] after the last one kept (by bisection: a run
        may have many phases and many samples)."""
        t_eval = self.t_eval
        i0 = max(int(np.searchsorted(t_eval, t_from, side="left")), self._after_kept)
        i1 = int(np.searchsorted(t_eval, t_to, side="right"))
        return t_eval[i0:max(i0, i1)]

    def add(self, times: np.ndarray, states: np.ndarray, sticking: bool) -> None:
        if times.size:
            self._after_kept = int(np.searchsorted(self.t_eval, times[-1], side="right"))
        self.times.append(times)
        self.states.append(states)
        self.sticking.append(np.full(times.size, sticking, bool))

    def add_solution(self, sol, sticking: bool) -> None:
        self.rhs_evaluations += sol.nfev
        self.add(np.asarray(sol.t, float), np.asarray(sol.y, float).reshape(self.dim, -1), sticking)

    def trajectory(self, stop: _Stop) -> _Trajectory:
        return _Trajectory(
            time=np.concatenate(self.times) if self.times else np.zeros(0),
            states=np.concatenate(self.states, axis=1) if self.states else np.zeros((self.dim, 0)),
            sticking=np.concatenate(self.sticking) if self.sticking else np.zeros(0, bool), stop=stop,
            section_times=np.asarray(self.sections, float),
            extremum_times=np.asarray(self.extremum_times, float),
            extremum_values=np.asarray(self.extremum_values, float),
            stick_intervals=_intervals(self.sticks), rhs_evaluations=self.rhs_evaluations,
            y_extrema=np.concatenate(self.y_extrema) if self.y_extrema else np.zeros((0, 2)),
        )


#: Most stick/slip switches of one event-driven run.
MAX_SWITCHES = 1_000_000


def _run_event_driven(run: _Run) -> _Trajectory:
    """Slip phases to the switching surface w = 0, stick phases to the friction cone's edge."""
    phases = _EventDriven(run)
    z = np.array(run.z0, float)
    phase = _Phase(0.0, z, "slip", 1.0 if run.system.V - z[1] > 0 else -1.0)
    switches = 0
    while phase.stop is None and phase.t < run.t_stop:
        switches += 1
        if switches > MAX_SWITCHES:
            raise IntegrationError("event-driven integration: more than 1e6 stick/slip switches (Zeno behaviour?)")
        if phase.state == "slip":
            phase = phases.slip(phase)
        elif run.system.two_dof:
            phase = phases.stick_two_dof(phase)
        else:
            phase = phases.stick_one_dof(phase)
    return phases.record.trajectory(phase.stop or _completed(run))


class _EventDriven:
    """The phases of an event-driven run; each takes the :class:`_Phase` it starts from,
    adds its samples and events to :attr:`record` and returns the next one."""

    def __init__(self, run: _Run):
        self.run = run
        sysm = self.system = run.system
        self.record = _Record(run.t_eval, len(run.z0))
        self.atol = np.asarray(run.atol)
        self.solver = run.budget.solver("DOP853")  # slip phases are not stiff: no regularisation is left
        #: length of the first step off the switching surface w = 0, taken without the
        #: w = 0 event (whose root at the starting point would stop the solver at once);
        #: a slip excursion shorter than this is treated as none (error O(h0^2)).
        self.h0 = 1e-7 * sysm.real.time_scale
        self.contact = _event(lambda t, z: sysm.normal_force(z), terminal=True, direction=-1.0)
        self.section = _event(lambda t, z: z[0] - sysm.x0, direction=1.0)
        self.extremum = _event(lambda t, z: z[1])
        #: 2-DOF: the extrema of y, the normal vibration's amplitude (the last event of a phase)
        self.y_extremum = (_event(lambda t, z: z[3]),) if sysm.two_dof else ()

    def _solve(self, rhs, t_span, z, events, **options):
        return solve_ivp(rhs, t_span, z, method=self.solver, rtol=self.run.rtol, atol=self.atol,
                         t_eval=self.record.samples(*t_span), events=events, **options)

    def _failed(self, sol, what: str) -> None:
        if sol.status == -1:
            raise IntegrationError(f"event-driven {what} phase failed at rtol = {self.run.rtol:g}: {sol.message}")

    def land(self, t: float, z: np.ndarray, sign: float) -> _Phase:
        """At w = 0: a stick if the friction it needs is in the cone, else a slip on the side
        that the friction force pushes to; the run stops where N <= 0."""
        sysm = self.system
        if sysm.normal_force(z) <= 0.0:
            return _Phase(t, z, "slip", sign, _loss_of_contact(t, sysm.real))
        if sysm.stick_is_consistent(z, slack=10.0 * self.run.rtol):
            return _Phase(t, z, "stick", sign)
        return _Phase(t, z, "slip", 1.0 if sysm.required_friction(z) > 0 else -1.0)

    def slip(self, phase: _Phase) -> _Phase:
        """Slip with sgn(w) = ``phase.sign`` until w = V - x' reaches 0 from that side."""
        sysm, t_stop = self.system, self.run.t_stop
        rhs = sysm.slip_rhs(phase.sign)
        if phase.z[1] == sysm.V:
            phase, off = self.step_off(phase, rhs)
            if not off or phase.t >= t_stop:
                return phase
        reach = _event(lambda t, z: sysm.V - z[1], terminal=True, direction=-phase.sign)
        sol = self._solve(rhs, (phase.t, t_stop), phase.z,
                          (self.contact, self.section, self.extremum, reach) + self.y_extremum,
                          max_step=self.run.max_step)
        self._failed(sol, "slip")
        self.record.add_solution(sol, False)
        if self.y_extremum:
            self.record.y_extrema.append(_y_extrema(sol, 4))
        self.record.sections.extend(sol.t_events[1])
        self.record.extremum_times.extend(sol.t_events[2])
        if sol.y_events[2].size:
            self.record.extremum_values.extend(sol.y_events[2][:, 0])
        if sol.t_events[0].size:
            return replace(phase, stop=_loss_of_contact(float(sol.t_events[0][0]), sysm.real))
        if not sol.t_events[3].size:
            return replace(phase, stop=_completed(self.run))  # reached t_stop
        z = np.array(sol.y_events[3][0], float)
        z[1] = sysm.V  # exactly on the switching surface
        return self.land(float(sol.t_events[3][0]), z, phase.sign)

    def step_off(self, phase: _Phase, rhs) -> tuple[_Phase, bool]:
        """Leave the switching surface by one short step without the w = 0 event; the phase
        after it, and whether it is off the surface (else back on it, or stopped)."""
        sysm, t, sign = self.system, phase.t, phase.sign
        t1 = min(t + self.h0, self.run.t_stop)
        sol = self._solve(rhs, (t, t1), phase.z, (self.contact,), dense_output=True)
        self.record.add_solution(sol, False)
        if sol.t_events[0].size:
            return replace(phase, stop=_loss_of_contact(float(sol.t_events[0][0]), sysm.real)), False
        z = np.asarray(sol.sol(t1), float)
        if (sysm.V - z[1]) * sign <= 0.0:  # the excursion was shorter than h0: back on the surface
            z[1] = sysm.V
            landed = self.land(t1, z, sign)
            if landed.stop is None and landed.state == "slip" and landed.sign == sign:
                raise IntegrationError(f"event-driven integration cannot leave w = 0 at t = {t1:.9g} s")
            return landed, False
        return _Phase(t1, z, "slip", sign), True

    def stick_one_dof(self, phase: _Phase) -> _Phase:
        """x = x_s + V (t - t_s) in closed form up to the exit K x = +-mu_s (L + P x)."""
        sysm, record, t_stop = self.system, self.record, self.run.t_stop
        V, x0, t, xs = sysm.V, sysm.x0, phase.t, phase.z[0]
        self.run.budget.tick(t)  # a closed-form phase counts as one step
        d_exit, s_exit = sysm.stick_exit(xs)
        t_end_stick = min(t + d_exit, t_stop)
        if xs < x0 <= xs + V * (t_end_stick - t):  # Poincare section crossed while sticking
            record.sections.append(t + (x0 - xs) / V)
        te = record.samples(t, t_end_stick)
        record.add(te, np.vstack([xs + V * (te - t), np.full(te.size, V)]), True)
        record.sticks.append((t, t_end_stick))
        if not math.isfinite(d_exit):
            return replace(phase, stop=_stuck(t, t_stop, "(k cos^2 (1 - mu_s tan theta) + k2 <= 0)"))
        if t + d_exit >= t_stop:
            return replace(phase, stop=_completed(self.run))
        return _Phase(t + d_exit, np.array([xs + V * d_exit, V]), "slip", s_exit)

    def stick_two_dof(self, phase: _Phase) -> _Phase:
        """x moving with the belt, y integrated, up to the exit |F| = mu_s N."""
        sysm, record, t_stop, t_in = self.system, self.record, self.run.t_stop, phase.t
        mu_s = sysm.mu_s
        exit_hi = _event(lambda t, z: sysm.required_friction(z) - mu_s * sysm.normal_force(z), terminal=True,
                         direction=1.0)
        exit_lo = _event(lambda t, z: -sysm.required_friction(z) - mu_s * sysm.normal_force(z), terminal=True,
                         direction=1.0)
        sol = self._solve(sysm.stick_rhs(), (t_in, t_stop), phase.z,
                          (self.contact, self.section, exit_hi, exit_lo) + self.y_extremum, max_step=self.run.max_step)
        self._failed(sol, "stick")
        record.add_solution(sol, True)
        record.y_extrema.append(_y_extrema(sol, 4))
        record.sections.extend(sol.t_events[1])
        if sol.t_events[0].size:
            stop = _loss_of_contact(float(sol.t_events[0][0]), sysm.real)
            record.sticks.append((t_in, stop.time))
            return replace(phase, stop=stop)
        hits = [(float(h[0]), s, i) for h, s, i in ((sol.t_events[2], 1.0, 2), (sol.t_events[3], -1.0, 3)) if h.size]
        if not hits:
            record.sticks.append((t_in, t_stop))
            return replace(phase, stop=_stuck(t_in, t_stop) if sysm.never_unsticks() else _completed(self.run))
        t, sign, i = min(hits)
        z = np.array(sol.y_events[i][0], float)
        z[1] = sysm.V
        record.sticks.append((t_in, t))
        return _Phase(t, z, "slip", sign)


# ----------------------------------------------------------------------- analysis
def detect_limit_cycle(section_times, extremum_times, extremum_values, stick_intervals, *, x_scale, stop_time,
                       tolerance=LIMIT_CYCLE_TOLERANCE, cycles=LIMIT_CYCLE_CYCLES, time=None, velocity=None,
                       y_extrema=None, y_scale=None):
    """A limit cycle from the Poincare section x = x0 (upward crossings), or None.

    Cycle i runs between successive crossings; its amplitude is half the range of the
    extrema of x inside it, its stick fraction the time spent sticking over its
    length.  A limit cycle is reported when the last ``cycles`` cycles agree with the
    last one to ``tolerance`` (relative) in period and amplitude, and the amplitude is
    not negligible (> 1e-6 |x0|: a decayed run is not a cycle).  2-DOF runs give
    ``y_extrema`` ((time, y) at the extrema of y) and ``y_scale`` (|y0|): the normal
    amplitude of each cycle must agree too wherever the last one's exceeds 1e-6 |y0|
    (quasi-periodic motion of the contact is no cycle), and is the cycle's ``amplitude_y``.
    """
    sec = np.asarray(section_times, float)
    if sec.size < cycles + 1:
        return None
    et = np.asarray(extremum_times, float)
    ex = np.asarray(extremum_values, float)
    sticks = np.asarray(stick_intervals, float).reshape(-1, 2)
    periods, amps, fracs = [], [], []
    for a, b in zip(sec[-cycles - 1:-1], sec[-cycles:]):
        inside = (et >= a) & (et < b)
        if inside.sum() < 2:
            return None
        amps.append(0.5 * (ex[inside].max() - ex[inside].min()))
        periods.append(b - a)
        overlap = np.clip(np.minimum(sticks[:, 1], b) - np.maximum(sticks[:, 0], a), 0.0, None).sum()
        fracs.append(overlap / (b - a))
    periods, amps = np.array(periods), np.array(amps)
    if amps[-1] <= 1e-6 * x_scale:
        return None
    if np.max(np.abs(periods / periods[-1] - 1.0)) > tolerance:
        return None
    if np.max(np.abs(amps / amps[-1] - 1.0)) > tolerance:
        return None
    amp_y = _normal_amplitudes(sec[-cycles - 1:], y_extrema) if y_extrema is not None else np.full(1, np.nan)
    y_moves = amp_y[-1] > 1e-6 * (y_scale or 0.0)
    if y_moves and not np.max(np.abs(amp_y / amp_y[-1] - 1.0)) <= tolerance:
        return None
    if y_extrema is not None and _drifting(periods, amps, amp_y if y_moves else None, tolerance):
        return None
    v_amp = float("nan")
    if time is not None and velocity is not None:
        last = (time >= sec[-2]) & (time <= sec[-1])
        if last.sum() > 2:
            v_amp = 0.5 * float(np.ptp(velocity[last]))
    return LimitCycle(
        period=float(periods[-1]),
        amplitude=float(amps[-1]),
        stick_fraction=float(fracs[-1]),
        velocity_amplitude=v_amp,
        start_time=float(sec[-cycles - 1]),
        cycles_checked=cycles,
        amplitude_y=float(amp_y[-1]),
    )


#: a 2-DOF cycle's last change below this times the tolerance is no drift (the batched
#: kernel's DRIFT_FLOOR)
DRIFT_FLOOR = 1e-2


def _drifting(periods, amps, amp_y, tolerance: float) -> bool:
    """A slow decay or growth, not a cycle (2-DOF runs; the batched kernel's
    ``not_drifting``): the cycles agree to ``tolerance``, but their last change c1 is above
    DRIFT_FLOOR tolerance and does not fall geometrically from the one before, c0, to
    leave at most ``tolerance`` to go (c1 rho/(1 - rho), rho = c1/c0 < 1).  The change of
    a cycle is the largest relative change of its period, amplitude and (``amp_y`` given)
    normal amplitude from the cycle before."""
    if len(periods) < 3:
        return False
    parts = [np.asarray(periods, float), np.asarray(amps, float)] + ([np.asarray(amp_y, float)] if amp_y is not None
                                                                     else [])
    change = np.max([np.abs(v[1:] / v[:-1] - 1.0) for v in parts], axis=0)
    c0, c1 = float(change[-2]), float(change[-1])
    if c1 <= DRIFT_FLOOR * tolerance:
        return False
    if not 0.0 < c1 < c0:
        return True
    rho = c1 / c0
    return c1 * rho / (1.0 - rho) > tolerance


def _normal_amplitudes(sections: np.ndarray, y_extrema) -> np.ndarray:
    """Half the range of the extrema of y inside each cycle between ``sections`` (NaN with
    fewer than two)."""
    ey = np.asarray(y_extrema, float).reshape(-1, 2)
    out = []
    for a, b in zip(sections[:-1], sections[1:]):
        inside = ey[(ey[:, 0] >= a) & (ey[:, 0] < b), 1]
        out.append(0.5 * (inside.max() - inside.min()) if inside.size >= 2 else np.nan)
    return np.array(out)


def early_growth_rate(result: SimulationResult, t_start: float, t_stop: float) -> float:
    """Measured growth rate [1/tau] of the perturbation between t_start and t_stop [tau].

    Oscillating runs: least-squares slope of ln(x - x0) at the maxima of x (same-sign
    extrema, so that for the linearised Eq. 13 the ratio of successive maxima is exactly
    exp(Re(lambda) T)).  Non-oscillating runs (real roots): least-squares slope of
    ln|x - x0| over the second half of the window, where the leading root dominates.
    """
    ts = result.realisation.time_scale
    a, b = t_start * ts, t_stop * ts
    x0 = result.realisation.steady_displacement
    et, ex = result.extremum_times, result.extremum_values
    sel = (et >= a) & (et <= b) & (ex > x0)
    if sel.sum() >= 3:
        slope = np.polyfit(et[sel], np.log(ex[sel] - x0), 1)[0]
        return float(slope * ts)
    t = result.time
    mid = 0.5 * (a + b)
    sel = (t >= mid) & (t <= b)
    u = np.abs(result.displacement[sel] - x0)
    if sel.sum() < 3 or np.any(u == 0):
        raise ValueError("too few samples in the window to measure a growth rate")
    return float(np.polyfit(t[sel], np.log(u), 1)[0] * ts)
