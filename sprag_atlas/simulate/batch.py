"""Batched nonlinear runs: many realised 1-DOF points through one compiled integrator.

:func:`simulate_batch` runs each :class:`~.realise.Realisation` (the same realisation
as ``sprag-atlas simulate``) from the same initial state as :func:`.integrate.simulate`
and returns, for each run, what the nonlinear atlas needs: the response flag
(:data:`RESPONSES`), the limit cycle's period, amplitude, velocity amplitude and stick
fraction, the least N/L and the settling time.  The kernels are in
:mod:`._batch_kernels` (DOP853 with scipy's coefficients and error norm, exact
stick/slip switching, events located inside a step); they are compiled once and cached
(:mod:`sprag_atlas.models._cache`).

Methods (:data:`BATCH_METHODS`):

``event-driven``
    the alpha -> infinity limit with set-valued stiction (the default, as in
    :mod:`.integrate`);
``smooth``
    the regularised law itself (Eq. 53, or the Stribeck extension of :mod:`.laws`),
    integrated with the explicit DOP853 pair straight through quasi-sticking (stiff
    where alpha mu_s N is large; the step budget then says so with the flag
    ``unsettled``).

What matches the scipy reference: at the same method and rtol the period and the
amplitude of the limit cycle agree with :func:`.integrate.simulate`'s to 10 rtol
(tests/test_batch.py).  Two things differ on purpose: a run stops early once its last
``cycles`` cycles agree to ``stop_tolerance`` (a 1-DOF stick phase ends at the same
point every time, so a stick-slip cycle repeats exactly from its first stick on), or
once a linearly stable run is within 1e-6 of steady sliding; and the velocity
amplitude is half the range of x' between its located extrema, where ``simulate``
takes it from the output samples (0.05 tau apart; they differ by about 1e-4).

Units of the results: period and settling time in tau = t sqrt(k2/m), amplitude in
L/k2 (the displacement unit of the dimensionless Eq. 13), velocity amplitude as a
fraction of the belt speed V; the SI values are kept as well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sprag_atlas import vocabulary as V
from sprag_atlas.errors import InputError
from sprag_atlas.simulate import _batch_kernels as K
from sprag_atlas.simulate import _batch_kernels_2d as K2
from sprag_atlas.simulate.integrate import (
    DEFAULT_MAX_STEPS,
    DEFAULT_RTOL,
    DEFAULT_T_END,
    LIMIT_CYCLE_TOLERANCE,
)
from sprag_atlas.simulate.realise import Realisation, linearised_eigenvalues

BATCH_METHODS = V.NONLINEAR["method"].choices
EVENT_DRIVEN, SMOOTH = BATCH_METHODS
DEFAULT_PERTURBATION = V.NONLINEAR["perturbation"].default
_MODES = {EVENT_DRIVEN: K.MODE_LIMIT, SMOOTH: K.MODE_SMOOTH}

#: The response flags, in code order (int8 values 0, 1, ...; CF flag_meanings).
RESPONSES = V.RESPONSE_FLAGS
RESPONSE_CODES = {name: code for code, name in enumerate(RESPONSES)}
#: Cycles compared by the limit-cycle test (the vocabulary's ``[nonlinear]`` cycles).
DEFAULT_CYCLES = V.NONLINEAR["cycles"].default


@dataclass(frozen=True)
class BatchOptions:
    """The run options shared by every point of a batch (``t_end`` in tau)."""

    method: str = EVENT_DRIVEN
    rtol: float = DEFAULT_RTOL
    t_end: float = DEFAULT_T_END
    cycles: int = DEFAULT_CYCLES
    cycle_tolerance: float = LIMIT_CYCLE_TOLERANCE
    #: stop a run once its last ``cycles`` cycles stick and agree to this (relative; cycles
    #: without sticking: to 1/100 of it); 0: never; None: 10 rtol (the matching claim).
    stop_tolerance: float | None = None
    max_steps: int = DEFAULT_MAX_STEPS

    def __post_init__(self):
        if self.method not in BATCH_METHODS:
            raise InputError("method", f"must be one of {', '.join(BATCH_METHODS)}; got {self.method!r}")
        V.NONLINEAR["rtol"].check(self.rtol)
        V.check_number("t_end", self.t_end, positive=True)
        if not (isinstance(self.cycles, int) and 1 <= self.cycles <= K.MAX_CYCLES):
            raise InputError("cycles", f"must be an integer in 1 ... {K.MAX_CYCLES}, got {self.cycles!r}")
        if not (isinstance(self.max_steps, int) and self.max_steps >= 1):
            raise InputError("max_steps", f"must be an integer >= 1, got {self.max_steps!r}")

    def vector(self) -> np.ndarray:
        """The kernels' option row (atol: rtol times the state scales, set per run)."""
        o = np.zeros(K.N_OPTIONS)
        o[K.O_RTOL] = self.rtol
        o[K.O_CYCLES] = self.cycles
        o[K.O_CYCLE_TOL] = self.cycle_tolerance
        o[K.O_STOP_TOL] = 10.0 * self.rtol if self.stop_tolerance is None else self.stop_tolerance
        o[K.O_MAX_STEPS] = self.max_steps
        return o


def _law_row(law) -> tuple[float, float, float, float, float, float]:
    """(mu_s, mu_k, rate, viscous, alpha, band) of a law: Eq. 53 (:class:`.friction.FrictionLaw`)
    or one of :mod:`.laws`, whose ``level_parameters`` say it themselves; a friction
    table's (:class:`.table.TableLaw`) is its stiction mu_s, the rest NaN (its cubics are
    its :func:`table_columns`)."""
    if hasattr(law, "level_parameters"):
        return law.level_parameters()
    if hasattr(law, "pieces"):
        return law.mu_static, math.nan, math.nan, math.nan, math.inf, 0.0
    peak = law.peak_speed()
    band = peak if peak is not None else 1.0 / law.alpha
    return law.mu_static, law.mu_kinetic, law.decay_rate, 0.0, law.alpha, band


def _linear_scales(real: Realisation) -> tuple[float, float, float]:
    """(max step [s], 1 if steady sliding is linearly stable else 0, the largest real part
    [1/s]) from the 2x2 Jacobian
    of Eq. 5 (with its damper) at steady sliding (:func:`.realise.linearised_eigenvalues` in closed form):
    a step is at most a quarter of the fastest linear oscillation's period (damped or
    undamped), as :func:`.integrate._cap_frequency`."""
    m, k_s, p = real.mass, real.sliding_stiffness, real.coupling_stiffness
    n0 = real.preload + p * real.steady_displacement
    c0 = (real.mu0 * p - k_s) / m
    c1 = -real.friction_slope * n0 / m
    if real.damping_x:
        c1 -= real.damping_x / m
    root = np.sqrt(complex(c1 * c1 + 4.0 * c0))
    lam = np.array([(c1 + root) / 2.0, (c1 - root) / 2.0]) * real.time_scale
    undamped = abs(np.sqrt(complex(c0))) * real.time_scale
    omega = max(float(np.max(np.abs(lam.imag))), undamped, 1e-3) / real.time_scale
    return 0.25 * 2.0 * math.pi / omega, float(np.max(lam.real) < 0.0), float(np.max(lam.real)) / real.time_scale


def linear_scales_2d(rows: np.ndarray, mu0, c_mu, ok=None) -> None:
    """Max step [s] and linear stability of 2-DOF rows, in place, from the eigenvalues of
    the 4x4 Jacobian of Eqs. 24-25 at steady sliding (dampers included; state order x,
    x', y, y') and of the undamped structure's: a step is at most a quarter of the
    fastest linear oscillation's period, as :func:`.integrate._cap_frequency`.  ``mu0``,
    ``c_mu`` (C_mu [s/m]) one a row; ``ok``: the rows to set (the others are zeroed).
    The one computation of both :func:`parameter_rows` and :mod:`.grid` (batched LAPACK:
    the same bits a row, however many rows)."""
    ok = np.ones(rows.shape[0], bool) if ok is None else ok
    r = rows[ok]
    m = r[:, K.P_MASS]
    jac = np.zeros((r.shape[0], 4, 4))
    jac[:, 0, 1] = 1.0
    jac[:, 2, 3] = 1.0
    jac[:, 1, 0] = -r[:, K.P_K] / m
    jac[:, 1, 2] = (-np.asarray(mu0)[ok] * r[:, K.P_KC] - r[:, K.P_P]) / m
    jac[:, 3, 0] = -r[:, K.P_P] / m
    jac[:, 3, 2] = -r[:, K.P_Q] / m
    undamped = np.linalg.eigvals(jac) if r.shape[0] else np.zeros((0, 4), complex)
    jac[:, 1, 1] = (np.asarray(c_mu)[ok] * (r[:, K.P_KC] * r[:, K.P_Y0]) - r[:, K.P_CX]) / m
    jac[:, 3, 3] = -r[:, K.P_CY] / m
    lam = np.linalg.eigvals(jac) if r.shape[0] else np.zeros((0, 4), complex)
    omega = np.maximum(np.maximum(np.max(np.abs(lam.imag), axis=1, initial=0.0),
                                  np.max(np.abs(undamped), axis=1, initial=0.0)), 1e-3 / r[:, K.P_TIME_SCALE])
    rows[ok, K.P_MAX_STEP] = 0.25 * 2.0 * math.pi / omega
    growth = np.max(lam.real, axis=1, initial=-np.inf)
    # asymptotically stable needs trace < 0 as well (the real parts sum to the trace): exact
    # where the rounded eigenvalues are not, e.g. the centre of beta = 0 with no damper (trace
    # 0.0, growth +-1e-16 by rounding: the two realisations of one point disagreed)
    trace = jac[:, 1, 1] + jac[:, 3, 3]
    rows[ok, K.P_STABLE] = ((growth < 0.0) & (trace < 0.0)).astype(float)
    rows[ok, K.P_GROWTH] = growth
    rows[~ok] = 0.0


def parameter_rows(reals, t_end: float) -> np.ndarray:
    """The kernels' parameter rows (SI) of realisations of one model, for runs of ``t_end``
    tau: N_PARAMS columns for 1-DOF, N_PARAMS_2D for 2-DOF (the 1-DOF row and Q, kc, y0, c_y)."""
    models = {r.model for r in reals}
    if len(models) > 1:
        raise InputError("model", "one batch runs one model (1d or 2d), not both")
    two_dof = models == {"2d"}
    rows = np.zeros((len(reals), K.N_PARAMS_2D if two_dof else K.N_PARAMS))
    for i, r in enumerate(reals):
        max_step, stable, growth = (0.0, 0.0, 0.0) if two_dof else _linear_scales(r)
        rows[i, :K.P_MU_S] = (r.mass, r.sliding_stiffness, r.coupling_stiffness, r.preload, r.belt_speed,
                              r.steady_displacement)
        rows[i, K.P_MU_S:K.P_TIME_SCALE] = _law_row(r.law)
        rows[i, K.P_TIME_SCALE:K.P_STABLE + 1] = (r.time_scale, t_end * r.time_scale, max_step, stable)
        rows[i, K.P_CX] = r.damping_x
        rows[i, K.P_GROWTH] = growth
        if two_dof:
            q = r.inclined_stiffness * (r.sin_theta * r.sin_theta) + r.contact_stiffness
            rows[i, K.P_Q:] = (q, r.contact_stiffness, r.steady_vertical, r.damping_y)
    if two_dof:
        linear_scales_2d(rows, np.array([r.mu0 for r in reals]), np.array([r.friction_slope for r in reals]))
    return rows


def table_columns(law) -> np.ndarray | None:
    """A friction table's columns of a kernel row (:data:`._batch_kernels.P_TABLE`): the
    count of its cubics, the breakpoints [m/s] and each cubic's c3, c2, c1, c0 -- the
    pieces of :class:`.table.TableLaw`, scaled as it scales them; None for a law without."""
    if not hasattr(law, "pieces"):
        return None
    x, c = law.pieces()
    return np.concatenate([[float(c.shape[0])], x, c.ravel()])


def table_rows(laws) -> np.ndarray | None:
    """The friction-table columns of each law, one row a law, padded with zeros to one
    width (a row of zeros: a law without a table); None where no law has one."""
    blocks = [table_columns(law) for law in laws]
    if all(b is None for b in blocks):
        return None
    out = np.zeros((len(blocks), max(b.size for b in blocks if b is not None)))
    for i, b in enumerate(blocks):
        if b is not None:
            out[i, :b.size] = b
    return out


def kernel_rows(params: np.ndarray, tables, method: str) -> np.ndarray:
    """The rows the kernels take: ``params`` itself (no table), or each row followed by its
    friction table's columns (``tables``: :func:`table_rows`, one a row), ``P_TABLE``
    pointing at them where the row has a table.  A table runs the limit law only."""
    if tables is None:
        return params
    tables = np.asarray(tables, dtype=float)
    if tables.ndim != 2 or tables.shape[0] != params.shape[0]:
        raise InputError("tables", f"must have one row a parameter row ({params.shape[0]}), got shape {tables.shape}")
    if method != EVENT_DRIVEN:
        raise InputError("method", f"a friction table is the law of the {EVENT_DRIVEN} runs' slip phases (exact "
                                   f"stick and slip); {method} integrates a regularised law (Eq. 53 or Stribeck)")
    rows = np.hstack([params, tables])
    rows[:, K.P_TABLE] = np.where(tables[:, 0] > 0.0, float(params.shape[1]), 0.0) if tables.shape[1] else 0.0
    return rows


def is_two_dof(params: np.ndarray) -> bool:
    """Whether kernel rows are 2-DOF rows (by their width)."""
    if params.ndim != 2 or params.shape[1] not in (K.N_PARAMS, K.N_PARAMS_2D):
        raise InputError("params", f"kernel rows have {K.N_PARAMS} (1d) or {K.N_PARAMS_2D} (2d) columns, "
                                   f"got shape {params.shape}")
    return params.shape[1] == K.N_PARAMS_2D


def _kernel(params: np.ndarray):
    """The batch entry point of the rows' model."""
    return K2.run_batch_scaled if is_two_dof(params) else K.run_batch_scaled


def _table_flag(tables):
    """The kernels' ``table`` argument: YES where the rows carry friction tables, None
    where none does (a batch without a table then never compiles the table's law)."""
    return None if tables is None else K.YES


def _column(index: int, doc: str) -> property:
    """A result column of :class:`BatchResult` as a read-only property."""
    return property(lambda self: self.rows[:, index], doc=doc)


@dataclass(frozen=True)
class BatchResult:
    """One batch: the raw result rows (SI, :data:`_batch_kernels.R_*`) and derived views."""

    rows: np.ndarray  # (n, N_RESULTS)
    params: np.ndarray  # (n, N_PARAMS) or (n, N_PARAMS_2D)

    @property
    def response(self) -> np.ndarray:
        return self.rows[:, K.R_FLAG].astype(np.int8)

    period = _column(K.R_PERIOD, "The limit cycle's period [s].")
    amplitude = _column(K.R_AMPLITUDE, "Half the peak-to-peak x of the cycle [m].")
    velocity_amplitude = _column(K.R_VELOCITY_AMPLITUDE, "Half the peak-to-peak x' of the cycle [m/s].")
    stick_fraction = _column(K.R_STICK_FRACTION, "Share of the cycle spent sticking.")
    min_normal_force_ratio = _column(K.R_MIN_NORMAL, "The least N/L of the run (0 where contact was lost).")
    amplitude_y = _column(K.R_AMPLITUDE_Y, "Half the peak-to-peak y of the cycle [m] (2-DOF; NaN for 1-DOF).")

    def dimensionless(self) -> dict[str, np.ndarray]:
        """The atlas's outputs: period and settle time in tau, amplitudes in L/k2, velocity
        amplitude in units of V (2-DOF rows: ``cycle_amplitude_y`` too); and, for the
        sweep's closing line, ``suggested_t_end`` [tau] of the unsettled runs."""
        p = self.params
        ts = p[:, K.P_TIME_SCALE]
        unit_x = p[:, K.P_L] / (p[:, K.P_MASS] / ts**2)  # L/k2, with k2 = m/ts^2
        out = {
            "response": self.response,
            "cycle_period": self.period / ts,
            "cycle_amplitude": self.amplitude / unit_x,
            "cycle_velocity_amplitude": self.velocity_amplitude / p[:, K.P_V],
            "stick_fraction": self.stick_fraction,
            "min_normal_force_ratio": self.min_normal_force_ratio,
            "settle_time": self.rows[:, K.R_SETTLE_TIME] / ts,
            "suggested_t_end": self.rows[:, K.R_SUGGESTED] / ts,
        }
        if is_two_dof(p):
            out["cycle_amplitude_y"] = self.amplitude_y / unit_x
        return out


def _checked(params, starts):
    params = np.ascontiguousarray(params, dtype=float)
    starts = np.ascontiguousarray(starts, dtype=float)
    width = 4 if is_two_dof(params) else 2
    if starts.shape != (params.shape[0], width):
        raise InputError("starts", f"must have shape ({params.shape[0]}, {width}), got {starts.shape}")
    return params, starts


def run_rows(params: np.ndarray, starts: np.ndarray, options: BatchOptions, tables=None) -> BatchResult:
    """Run the kernels over parameter rows from ``starts`` [SI]: (n, 2) = (x, x') for 1-DOF
    rows, (n, 4) = (x, x', y, y') for 2-DOF rows; ``tables``: the rows' friction tables
    (:func:`table_rows`), or None."""
    params, starts = _checked(params, starts)
    rows = kernel_rows(params, tables, options.method)
    out = np.empty((params.shape[0], K.N_RESULTS))
    _kernel(params)(_MODES[options.method], rows, options.vector(), starts, out, np.empty((params.shape[0], 0)),
                    _table_flag(tables))
    return BatchResult(out, params)


def sampled_rows(params: np.ndarray, starts: np.ndarray, options: BatchOptions, output_step: float, tables=None):
    """As :func:`run_rows`, and x' [m/s] every ``output_step`` tau from t = 0 to t_end
    (NaN after a run's end): ``(result, velocity)`` with velocity (n, samples).  The
    early stop is off (the samples cover the whole run)."""
    if not (math.isfinite(output_step) and 0.0 < output_step <= options.t_end):
        raise InputError("output_step", f"must be in (0, t_end], got {output_step!r}")
    params, starts = _checked(params, starts)
    rows = kernel_rows(params, tables, options.method)
    out = np.empty((params.shape[0], K.N_RESULTS))
    velocity = np.full((params.shape[0], int(options.t_end / output_step + 1e-9) + 1), np.nan)
    vector = replace(options, stop_tolerance=0.0).vector()
    vector[K.O_SAMPLE_STEP] = output_step
    _kernel(params)(_MODES[options.method], rows, vector, starts, out, velocity, _table_flag(tables))
    return BatchResult(out, params), velocity


def velocity_starts(params: np.ndarray, speeds) -> np.ndarray:
    """x(0) = x0, x'(0) = speeds V (an array, one a row, or one number) [and y(0) = y0,
    y'(0) = 0 for 2-DOF rows]: steady sliding disturbed in velocity."""
    v = np.broadcast_to(np.asarray(speeds, dtype=float), (params.shape[0],)) * params[:, K.P_V]
    if not is_two_dof(params):
        return np.stack([params[:, K.P_X0], v], axis=1)
    return np.stack([params[:, K.P_X0], v, params[:, K.P_Y0], np.zeros(params.shape[0])], axis=1)


def small_perturbation_starts(params: np.ndarray, perturbation: float = DEFAULT_PERTURBATION) -> np.ndarray:
    """x(0) = x0, x'(0) = perturbation V (y(0) = y0, y'(0) = 0): the start of
    :func:`.integrate.simulate`."""
    if not (math.isfinite(perturbation) and 0.0 < abs(perturbation) <= 1.0):
        raise InputError("perturbation", f"must satisfy 0 < |perturbation| <= 1 (a fraction of V), got {perturbation!r}")
    return velocity_starts(params, perturbation)


def simulate_batch(reals, options: BatchOptions | None = None, perturbation: float = DEFAULT_PERTURBATION) -> BatchResult:
    """Run realisations (all 1-DOF or all 2-DOF) from x = x0, x' = perturbation V (and
    y = y0, y' = 0; see the module docstring); a realisation's friction table
    (:class:`.table.TableLaw`) is its law."""
    options = options or BatchOptions()
    params = parameter_rows(reals, options.t_end)
    return run_rows(params, small_perturbation_starts(params, perturbation), options, table_rows(r.law for r in reals))
