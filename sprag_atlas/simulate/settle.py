"""Simulations that finish what they start: run until the motion settles (issue 12, part 6).

A run has *settled* when it

* lost contact (N <= 0, where the model stops: ``contact_lost``) or stuck for good
  (``stuck``);
* found a limit cycle (:func:`~.integrate.detect_limit_cycle`): ``stick_slip`` if it
  sticks, else ``slip_cycle``;
* returned to steady sliding: over the last tenth of the run |x - x0| and |dx/dt|
  stay below :data:`SETTLED_DEVIATION` times |x0| and V (the level below which
  :func:`~.integrate.detect_limit_cycle` calls an amplitude decayed): ``steady_sliding``.

The states are the response flags' words (:data:`sprag_atlas.vocabulary.SETTLING_STATES`):
a run says what a nonlinear sweep's point says of the same run; one that has not settled
is ``unsettled``.

:func:`simulate_until_settled` runs the lengths t1 = min(DEFAULT_T_END, maximum), 2 t1,
4 t1, ... up to the maximum, each from the start, and returns the first that settled
(so its result is exactly the run of that length, reproducible with ``--t-end``), at
most twice the work of the last run.  If the maximum is reached unsettled, the
returned :class:`Settling` says so and suggests the length that would do
(:func:`suggest_t_end`).  Lengths are in tau = t sqrt(k2/m), as ``--t-end``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from itertools import pairwise

import numpy as np

from sprag_atlas import vocabulary as V
from sprag_atlas.errors import InputError, name
from sprag_atlas.simulate import integrate

#: The maximum run length [tau] when none is given: ten default runs.
DEFAULT_MAX_T_END = V.SETTLE_T_END.default
#: Relative deviation from steady sliding below which a run has returned to it.
SETTLED_DEVIATION = 1e-6
#: A suggested length is the extrapolated one times this margin, rounded up to 2 digits.
SUGGESTION_MARGIN = 1.25
#: The state of a run that has not settled by the longest run (a response flag).
UNSETTLED = "unsettled"


@dataclass(frozen=True)
class Settling:
    """How a run ended up: ``state`` is one of :data:`sprag_atlas.vocabulary.SETTLING_STATES`
    (``steady_sliding``, ``stick_slip``, ``slip_cycle``, ``contact_lost``, ``stuck``, or
    ``unsettled``); ``t_end`` the length run [tau]; for ``unsettled``,
    ``suggested_t_end`` [tau] and the ``reason``."""

    state: str
    t_end: float
    suggested_t_end: float | None = None
    reason: str = ""
    extended: bool = False  # run longer than the first length to settle
    #: T = sqrt(m/k2) [s] where the run's times are told in seconds (a design's run: its
    #: ``t_end`` is given in s); None: in tau
    time_scale: float | None = None

    @property
    def settled(self) -> bool:
        return self.state != UNSETTLED

    @property
    def message(self) -> str:
        """One line for the report."""
        ts = self.time_scale
        t = f"{self.t_end:g} tau" if ts is None else f"{self.t_end * ts:.6g} s"
        if self.settled:  # (the state's word as a sweep's response names it: stick_slip, ...)
            return f"settled: {self.state} by t = {t}" + (" (run extended until it settled)" if self.extended else "")
        hint = ""
        if self.suggested_t_end and ts is None:
            hint = f"; try {name('t_end', f'{self.suggested_t_end:g}')}"
        elif self.suggested_t_end:  # in seconds, rounded up again (at least the length in tau)
            hint = f"; try {name('t_end', f'{_round_up(self.suggested_t_end * ts):g}')} (s)"
        return f"not settled by t = {t}: {self.reason}{hint}"

    def to_attrs(self) -> dict:
        """File attributes: ``settling`` (the state), ``settling_message``, ``suggested_t_end`` [tau]."""
        attrs = {"settling": self.state, "settling_message": self.message}
        if self.suggested_t_end is not None:
            attrs["suggested_t_end"] = self.suggested_t_end
        return attrs

    def to_dict(self) -> dict:
        return {"state": self.state, "settled": self.settled, "t_end": self.t_end,
                "suggested_t_end": self.suggested_t_end, "reason": self.reason}


def run_lengths(first: float, maximum: float) -> list[float]:
    """``first``, doubled until the next would pass ``maximum``, then ``maximum``."""
    lengths = [min(first, maximum)]
    while lengths[-1] < maximum:
        lengths.append(min(2.0 * lengths[-1], maximum))
    return lengths


def deviation(result: integrate.SimulationResult, tenth: int = 1) -> float:
    """Largest relative distance from steady sliding over the last tenth of the run
    (``tenth=2``: the tenth before it): max |x - x0|/|x0| and |dx/dt|/V."""
    real = result.realisation
    n = result.time.size
    size = max(2, n // 10)
    tail = slice(max(0, n - tenth * size), n - (tenth - 1) * size)
    x0 = abs(real.steady_displacement) or 1.0
    dx = np.max(np.abs(result.displacement[tail] - real.steady_displacement)) / x0
    dv = np.max(np.abs(result.velocity[tail])) / real.belt_speed
    return float(max(dx, dv))


def _cycle_changes(result: integrate.SimulationResult):
    """(end times [s], relative change of period and amplitude from the cycle before)."""
    sec = np.asarray(result.section_times, float)
    et, ex = np.asarray(result.extremum_times, float), np.asarray(result.extremum_values, float)
    amps = []
    for a, b in pairwise(sec):
        inside = ex[(et >= a) & (et < b)]
        amps.append(np.ptp(inside) if inside.size >= 2 else np.nan)
    amps, periods = np.array(amps), np.diff(sec)
    if periods.size < 2:
        return np.empty(0), np.empty(0)
    with np.errstate(invalid="ignore", divide="ignore"):
        change = np.maximum(np.abs(periods[1:] / periods[:-1] - 1.0), np.abs(amps[1:] / amps[:-1] - 1.0))
    keep = np.isfinite(change) & (change > 0)
    return sec[2:][keep], change[keep]


def _round_up(x: float) -> float:
    """Up to two significant digits (1234 -> 1300)."""
    scale = 10.0 ** (math.floor(math.log10(x)) - 1)
    return math.ceil(x / scale) * scale


def suggest_t_end(result: integrate.SimulationResult, tolerance: float = integrate.LIMIT_CYCLE_TOLERANCE,
                  seconds: bool = False):
    """(length [tau] that would settle the run, why it has not yet), from its trend
    (``seconds``: the reason's rates per second, as a design's run tells them).

    A decay to steady sliding (Re(lambda) < 0 and the deviation falling) is
    extrapolated at the linear growth rate to the time the deviation reaches
    :data:`SETTLED_DEVIATION`; an oscillation whose cycle-to-cycle change of period
    and amplitude falls geometrically (a least-squares line through ln(change) over the
    later half of the cycles) to the time the change is below tolerance/4; anything
    else (growing, irregular, or an extrapolation past 100 times the run) gets twice
    the length run.
    """
    ts = result.realisation.time_scale
    t_now = result.stop_time / ts
    dev = deviation(result)
    growth = float(result.linear_eigenvalues[0].real) if result.linear_eigenvalues.size else 0.0
    if growth < 0 and deviation(result, 2) > dev > SETTLED_DEVIATION:  # decaying to steady sliding
        t_star = t_now + math.log(dev / SETTLED_DEVIATION) / -growth
        rate = f"{growth / ts:.3g} 1/s" if seconds else f"{growth:.3g} /tau"
        return _round_up(SUGGESTION_MARGIN * t_star), (
            f"still decaying to steady sliding (deviation {dev:.1e}, growth rate {rate})")
    ends, change = _cycle_changes(result)
    if change.size >= 4:
        late = slice(change.size // 2, None)
        slope, icpt = np.polyfit(ends[late], np.log(change[late]), 1)
        t_star = (math.log(tolerance / 4.0) - icpt) / slope / ts if slope < 0 else math.inf
        if t_star < 100 * t_now:
            return _round_up(SUGGESTION_MARGIN * max(t_star, t_now)), (
                f"the cycle is still converging (period and amplitude change by {change[-1]:.1e} a cycle, "
                f"a limit cycle needs {tolerance:g})")
        return _round_up(2.0 * t_now), (
            f"the oscillation has not converged to a cycle over its last {change[late].size} cycles "
            "(quasi-periodic or chaotic?)")
    return _round_up(2.0 * t_now), f"the motion is still growing or irregular (deviation {dev:.1e})"


def settling(result: integrate.SimulationResult, tolerance: float = integrate.LIMIT_CYCLE_TOLERANCE,
             seconds: bool = False) -> Settling:
    """Whether ``result`` settled, and how (a suggestion when it did not); ``seconds``: told
    in seconds (:attr:`Settling.time_scale`; the lengths stay in tau)."""
    ts = result.realisation.time_scale
    t_end, told = result.stop_time / ts, ts if seconds else None
    if result.status != integrate.STATUS_COMPLETED:  # contact_lost or stuck: the status's word
        return Settling(result.status, t_end, time_scale=told)
    if result.limit_cycle is not None:
        return Settling(V.cycle_response(result.limit_cycle.stick_fraction), t_end, time_scale=told)
    if deviation(result) <= SETTLED_DEVIATION:
        return Settling("steady_sliding", t_end, time_scale=told)
    suggestion, reason = suggest_t_end(result, tolerance, seconds)
    return Settling(UNSETTLED, t_end, suggestion, reason, time_scale=told)


def simulate_until_settled(real, *, t_end: float | None = None, progress=None, seconds: bool = False, **options):
    """:func:`~.integrate.simulate` until it settles, ``t_end`` [tau] the maximum
    (``seconds``: the settling told in seconds, :func:`settling`).

    ``t_end`` None means :data:`DEFAULT_MAX_T_END`; then a longer run that its limits
    refuse (``max_steps``, ``max_samples``) ends the extension there, with the reason.
    A given ``t_end`` is checked up front as a run of that length would be.  Returns
    ``(result, settling)``.
    """
    tolerance = options.get("cycle_tolerance", integrate.LIMIT_CYCLE_TOLERANCE)
    maximum = DEFAULT_MAX_T_END if t_end is None else float(t_end)
    if t_end is not None:
        integrate.check_run(real, t_end=maximum, **options)
    lengths = run_lengths(integrate.DEFAULT_T_END, maximum)
    result, state = None, None
    for length in lengths:
        try:
            result = integrate.simulate(real, t_end=length, progress=progress, **options)
        except InputError as exc:
            if result is None or exc.field not in ("max_steps", "output_step"):
                raise
            return result, replace(state, reason=f"{state.reason}; a longer run is refused: {exc.message}")
        state = settling(result, tolerance, seconds)
        if state.settled:
            return result, replace(state, extended=length > lengths[0])
    return result, state


# ------------------------------------------------------------------ nonlinear sweeps
@dataclass
class UnsettledTally:
    """What the runs of a nonlinear sweep ended on, gathered block by block (issue 28):
    ``counts`` of each response code (:data:`sprag_atlas.vocabulary.RESPONSE_FLAGS`), and
    for the ``unsettled`` runs the run length [tau] each would settle by, estimated from
    its own trend by the kernels (decay at the linear growth rate, or the geometric
    convergence of its cycles); NaN where a run shows no such trend (growing,
    quasi-periodic, chaotic, or stopped by the step budget)."""

    counts: np.ndarray
    suggested: list

    @classmethod
    def empty(cls, n_codes: int) -> "UnsettledTally":
        return cls(np.zeros(n_codes, np.int64), [])

    @classmethod
    def of_block(cls, n_codes: int, response: np.ndarray, suggested: np.ndarray) -> "UnsettledTally":
        """One block's tally: the response codes of its points, the suggestions of all."""
        response = np.asarray(response).ravel()
        unsettled = response == V.RESPONSE_FLAGS.index("unsettled")
        return cls(np.bincount(response.astype(np.int64), minlength=n_codes)[:n_codes],
                   [np.asarray(suggested, float).ravel()[unsettled]])

    def add(self, other: "UnsettledTally") -> None:
        self.counts += other.counts
        self.suggested.extend(other.suggested)

    @property
    def points(self) -> int:
        return int(self.counts.sum())

    def line(self, t_end: float, unsettled_code: int) -> str:
        """The sweep's closing line: the share unsettled and the t_end that would settle them."""
        n, total = int(self.counts[unsettled_code]), self.points
        if not n:
            return f"nonlinear runs: every one of the {total:,} points settled by t_end = {t_end:g} tau"
        s = np.concatenate(self.suggested) if self.suggested else np.zeros(0)
        trend = s[np.isfinite(s)]
        text = f"nonlinear runs: {n / total:.1%} of the points unsettled ({n:,} of {total:,}) at t_end = {t_end:g} tau"
        if trend.size:
            text += (f"; --nonlinear t_end={_round_up(SUGGESTION_MARGIN * float(trend.max())):g} would settle the "
                     f"{trend.size:,} whose decay or cycles converge (half of them by "
                     f"{_round_up(SUGGESTION_MARGIN * float(np.median(trend))):g}; estimated from the runs)")
        if trend.size < n:
            text += (f"; {n - trend.size:,} show no converging trend (growing, quasi-periodic or chaotic, or "
                     "out of steps): a longer run need not settle them")
        return text
