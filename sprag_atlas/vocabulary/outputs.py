"""The arrays the models compute (a file's data variables) and the outputs a user
asks for, each with the arrays it brings.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any


# --------------------------------------------------------------------------- outputs
@dataclass(frozen=True)
class Array:
    """One array the kernels compute (one NetCDF data variable).

    ``per_root``: it has a trailing ``root`` dimension; ``from_roots``: computing it
    needs the eigenvalues; ``derived``: formed after the kernels from their other
    arrays, only when asked for; ``flag``: an int8 label, else a float (float64 from
    the kernels, float64 or float32 in a file)."""

    name: str
    long_name: str
    units: str | None = "1"
    flag: bool = False
    per_root: bool = False
    from_roots: bool = False
    comment: str | None = None
    derived: bool = False
    #: computed by nonlinear runs (sprag_atlas.simulate.grid), not by the linear kernels
    nonlinear: bool = False
    #: a flag's meanings, by code 0, 1, ... (CF flag_meanings)
    flag_meanings: tuple[str, ...] | None = None
    #: held by a design's files only (:mod:`.designs`), formed from the others after the kernels
    design_only: bool = False
    #: the unit a dimensionless nonlinear value is counted in ("tau", "L/k2", "V"), where
    #: ``units`` can only say "1" (CF: UDUNITS knows no tau): the attribute
    #: ``dimensionless_unit``, and the unit a CSV header names
    dimensionless_unit: str | None = None

    @property
    def dtype(self) -> type:
        """The kernels' dtype (a file may store the floats as float32)."""
        import numpy as np

        return np.int8 if self.flag else np.float64

    def bytes_per_point(self, n_roots: int, floats: Any = "float64") -> int:
        """Bytes of the array a grid point, its floats as ``floats`` (a numpy dtype or
        its name; the kernels': float64; a file's may be float32)."""
        import numpy as np

        itemsize = np.dtype(self.dtype if self.flag else floats).itemsize
        return itemsize * (n_roots if self.per_root else 1)

    @property
    def attrs(self) -> dict[str, str]:
        """The NetCDF attributes (in file order; the flags' own are the store's)."""
        out = {"units": self.units} if self.units is not None else {}
        out["long_name"] = self.long_name
        if self.dimensionless_unit is not None:
            out["dimensionless_unit"] = self.dimensionless_unit
        if self.comment is not None:
            out["comment"] = self.comment
        return out


_TIME_NOTE = "per unit dimensionless time tau = t sqrt(k2/m)"
#: The codes of the ``regime`` flag (int8 0, 1, ...): the paper's 1-DOF Cases I-V, then
#: marginal (:mod:`sprag_atlas.models.regimes`).
REGIME_NAMES = ("no_steady_sliding", "source", "sink", "spiral_in", "spiral_out", "marginal")
#: The codes of the ``stability`` verdict (:mod:`sprag_atlas.models.verdict`).
STABILITY_NAMES = ("stable", "marginal", "no_steady_sliding", "divergence", "mode_coupling", "negative_damping",
                   "damping_destabilised")
_TAU = "tau"  # t sqrt(k2/m)
_LENGTH = "L/k2"
_COEXISTING = ("where coexistence is 1: the cycle reached from the start sticking on the belt, or, where "
               "that start settles, from the ladder's first disturbance that ends on stick-slip; NaN elsewhere")
#: The codes of the nonlinear ``response`` flag (int8 0, 1, ...).
RESPONSE_FLAGS = ("steady_sliding", "stick_slip", "slip_cycle", "contact_lost", "unsettled", "no_steady_sliding",
                  "stuck", "no_realisation")
#: How a time-domain run stopped (``sprag-atlas simulate``'s ``status``): it ran to t_end
#: (``completed``), or it ended on one of the responses that end a run, named as the
#: response flags name them (``contact_lost``: N fell to 0; ``stuck``: a stick that never
#: ends), so that a run and a nonlinear sweep's point say the same thing.
RUN_STATUSES = ("completed", "contact_lost", "stuck")
#: How a run until it settles ended up (``sprag-atlas simulate``'s ``settling``): the
#: response flag a nonlinear sweep gives the same run (a limit cycle is ``stick_slip`` or
#: ``slip_cycle`` by whether it sticks; ``unsettled``: none of them by the longest run).
SETTLING_STATES = tuple(f for f in RESPONSE_FLAGS if f not in ("no_steady_sliding", "no_realisation"))
#: The words of time series written before a run's words were the response flags' (files
#: of December 2026 and earlier), and the word for the same outcome now: such a file is
#: read as it was written (its ``status`` and ``settling`` say what they said).
FORMER_OUTCOMES = {"loss_of_contact": "contact_lost", "limit_cycle": "stick_slip or slip_cycle",
                   "not_settled": "unsettled"}


def cycle_response(stick_fraction: float) -> str:
    """The response flag of a limit cycle: ``stick_slip`` if it sticks at all (its stick
    fraction > 0), else ``slip_cycle`` (as the batched runs flag it)."""
    return "stick_slip" if stick_fraction > 0.0 else "slip_cycle"


#: Every array, in the order of the variables of a file.
ARRAYS: dict[str, Array] = {
    a.name: a
    for a in (
        Array("regime", "regime of the steady-sliding equilibrium", None, flag=True, flag_meanings=REGIME_NAMES,
              comment="0 no steady sliding (paper Case I / I_2D); 1-4 the 1-DOF Cases II-V "
              "(source, sink, spiral_in, spiral_out); 5 marginal (a centre: beta = 0, II_2D); "
              "2-DOF mode-coupling flutter (III_2D) is spiral_out"),
        Array("stability", "stability verdict of steady sliding and the mechanism of its loss",
              None, flag=True, flag_meanings=STABILITY_NAMES,
              comment="0 stable, 1 marginal, 2 no_steady_sliding; unstable: 3 divergence (leading "
              "root real > 0), 4 mode_coupling (the undamped system flutters, Disc < 0, Eq. 52), "
              "5 negative_damping (beta < 0, Disc >= 0), 6 damping_destabilised (beta > 0, "
              "Disc >= 0); where two apply the lower code wins"),
        Array("growth_rate", f"largest real part of the eigenvalues, {_TIME_NOTE}",
              from_roots=True),
        Array("frequency",
              f"|imaginary part| of the leading eigenvalue (angular frequency {_TIME_NOTE})",
              from_roots=True),
        Array("damping_ratio",
              "damping ratio -Re/|lambda| of the leading eigenvalue (negative where unstable)",
              from_roots=True, derived=True),
        Array("normal_force_ratio",
              "normal contact force over pre-load N/L at steady sliding (Eqs. 1, 17, 36)"),
        Array("eig_real", f"real parts of the eigenvalues, {_TIME_NOTE}", per_root=True,
              from_roots=True),
        Array("eig_imag", f"imaginary parts of the eigenvalues, {_TIME_NOTE}", per_root=True,
              from_roots=True),
        # each mode's damping ratio: a design shows which modes grow (a second unstable mode)
        Array("eig_damping_ratio", "damping ratio -Re/|lambda| of each eigenvalue (negative where its mode grows)",
              per_root=True, from_roots=True, derived=True, design_only=True),
        Array("ill_conditioned", "eigenvalues computed near a multiple root (reduced accuracy)",
              None, flag=True, from_roots=True, flag_meanings=("well_conditioned", "ill_conditioned")),
        # the nonlinear atlas: one run of Eq. 5 (1-DOF) or Eqs. 24-25 (2-DOF) a point
        Array("response", "what the nonlinear run from a small perturbation of steady sliding ends on",
              None, flag=True, nonlinear=True, flag_meanings=RESPONSE_FLAGS,
              comment="steady_sliding: within 1e-6 of it (linearly stable points); stick_slip / slip_cycle: "
              "a limit cycle with / without sticking (slip_cycle: e.g. flutter bounded by the friction law "
              "alone); contact_lost: N fell to 0 (the model stops holding); "
              "unsettled: none of these by t_end or the step budget; no_steady_sliding: Case I; stuck: a "
              "stick that never ends; no_realisation: the friction law cannot give mu0 and beta here"),
        Array("cycle_period", "period of the limit cycle in units of tau = t sqrt(k2/m)", nonlinear=True,
              dimensionless_unit=_TAU),
        Array("cycle_frequency", "frequency 1/T of the limit cycle, per unit tau", nonlinear=True,
              dimensionless_unit="1/tau", derived=True, design_only=True),
        Array("cycle_amplitude", "half the peak-to-peak displacement of the limit cycle, in units of L/k2",
              nonlinear=True, dimensionless_unit=_LENGTH),
        Array("cycle_amplitude_y", "half the peak-to-peak normal displacement y of the limit cycle (the "
              "contact's vibration, which radiates the noise), in units of L/k2", nonlinear=True,
              dimensionless_unit=_LENGTH),
        Array("cycle_velocity_amplitude", "half the peak-to-peak velocity of the limit cycle over the belt speed V",
              nonlinear=True, dimensionless_unit="V"),
        Array("stick_fraction", "share of the limit cycle's period spent sticking", nonlinear=True),
        Array("min_normal_force_ratio", "least normal force over pre-load N/L of the nonlinear run",
              nonlinear=True),
        Array("settle_time", "time the run took to settle (start of the cycles compared, or within 1e-6 of "
              "steady sliding), in units of tau", nonlinear=True, dimensionless_unit=_TAU),
        Array("coexistence", "steady sliding linearly stable, yet a large disturbance ends on stick-slip", None,
              flag=True, nonlinear=True, flag_meanings=("no_coexistence", "coexistence")),
        Array("basin_fraction", "share of the ladder of initial disturbances that ends on stick-slip",
              nonlinear=True),
        # the coexisting cycle: reached from the sticking start (else the first rung that sticks)
        Array("coexisting_period", "period of the stick-slip cycle that coexists with stable steady "
              "sliding, in units of tau", nonlinear=True, dimensionless_unit=_TAU, comment=_COEXISTING),
        Array("coexisting_amplitude", "half the peak-to-peak displacement of the coexisting stick-slip cycle, "
              "in units of L/k2", nonlinear=True, dimensionless_unit=_LENGTH, comment=_COEXISTING),
        Array("coexisting_amplitude_y", "half the peak-to-peak normal displacement y of the coexisting "
              "stick-slip cycle, in units of L/k2", nonlinear=True, dimensionless_unit=_LENGTH,
              comment=_COEXISTING),
        Array("coexisting_stick_fraction", "share of the coexisting stick-slip cycle's period spent sticking",
              nonlinear=True, comment=_COEXISTING),
    )
}
class _FloatDtypes(Mapping):
    """name -> numpy float type, numpy imported when a type is first looked up (so that
    the vocabulary, and the command line's ``--help`` that reads it, import no numpy)."""

    _NAMES = ("float64", "float32")

    def __getitem__(self, name: str) -> type:
        if name not in self._NAMES:
            raise KeyError(name)
        import numpy as np

        return getattr(np, name)

    def __iter__(self) -> Iterator[str]:
        return iter(self._NAMES)

    def __len__(self) -> int:
        return len(self._NAMES)

    def __repr__(self) -> str:
        return repr(dict(self))


#: The dtypes a file may store the float arrays in (the kernels compute float64).
FLOAT_DTYPES: Mapping[str, type] = _FloatDtypes()
#: long_name of the ``root`` coordinate of the per-root arrays
ROOT_LONG_NAME = "eigenvalue index, by descending real part then descending imaginary part"


@dataclass(frozen=True)
class Output:
    """One output a user asks for (``--vars``), and the arrays it brings; ``models``:
    for a nonlinear output, the models whose runs give it (the linear outputs are
    allotted by each model's own list, :data:`MODELS`)."""

    name: str
    arrays: tuple[str, ...]
    help: str
    models: tuple[str, ...] = ()


_RUNS = ("1d", "2d")  # the models with nonlinear runs
#: Every output, in canonical order.
OUTPUTS: dict[str, Output] = {
    o.name: o
    for o in (
        Output("regime", ("regime",), "regime label (int8 code)"),
        Output("stability", ("stability",), "stability verdict and mechanism (int8 code)"),
        Output("growth_rate", ("growth_rate", "ill_conditioned"), "largest Re of the eigenvalues"),
        Output("frequency", ("frequency", "ill_conditioned"), "|Im| of the leading eigenvalue"),
        Output("damping_ratio", ("damping_ratio", "ill_conditioned"),
               "damping ratio of the leading eigenvalue"),
        Output("eigenvalues", ("eig_real", "eig_imag", "eig_damping_ratio", "ill_conditioned"), "every eigenvalue"),
        Output("normal_force_ratio", ("normal_force_ratio",), "N/L at steady sliding"),
        Output("response", ("response",), "nonlinear outcome of a small perturbation (int8 code)", _RUNS),
        Output("cycle_period", ("cycle_period", "cycle_frequency"), "limit cycle's period [tau] (a design's: "
               "cycle_period_s [s] and cycle_frequency_hz [Hz])", _RUNS),
        Output("cycle_amplitude", ("cycle_amplitude",), "limit cycle's amplitude [L/k2]", _RUNS),
        Output("cycle_amplitude_y", ("cycle_amplitude_y",), "limit cycle's normal amplitude [L/k2]", ("2d",)),
        Output("cycle_velocity_amplitude", ("cycle_velocity_amplitude",), "limit cycle's velocity amplitude [V]",
               _RUNS),
        Output("stick_fraction", ("stick_fraction",), "share of the cycle spent sticking", _RUNS),
        Output("min_normal_force_ratio", ("min_normal_force_ratio",), "least N/L of the nonlinear run", _RUNS),
        Output("settle_time", ("settle_time",), "time to settle [tau]", _RUNS),
        Output("coexistence", ("coexistence",), "stable sliding coexisting with stick-slip (int8)", _RUNS),
        Output("basin_fraction", ("basin_fraction",), "share of large disturbances ending on stick-slip", _RUNS),
        Output("coexisting_period", ("coexisting_period",), "coexisting cycle's period [tau]", _RUNS),
        Output("coexisting_amplitude", ("coexisting_amplitude",), "coexisting cycle's amplitude [L/k2]", _RUNS),
        Output("coexisting_amplitude_y", ("coexisting_amplitude_y",), "coexisting cycle's normal amplitude [L/k2]",
               ("2d",)),
        Output("coexisting_stick_fraction", ("coexisting_stick_fraction",), "coexisting cycle's stick fraction",
               _RUNS),
    )
}
#: Traced boundary files (:mod:`sprag_atlas.store.boundaries`): the side of a level a
#: point is on (the value below, equal to or above the level, or none: no steady
#: sliding), and why a cell is flagged as not fully resolved.
LEVEL_SIDES = ("below", "equal", "above", "no_value")
FLAG_REASONS = ("junction_not_resolved", "curve_ends_inside", "sharp_turn", "level_jump")
#: The continuous outputs a level curve or level crossing may be traced on.
LEVEL_OUTPUTS = ("growth_rate", "frequency", "normal_force_ratio")

#: The outputs of nonlinear runs (each says which models give it: :attr:`Output.models`).
NONLINEAR_OUTPUTS = tuple(o.name for o in OUTPUTS.values() if all(ARRAYS[a].nonlinear for a in o.arrays))
#: The nonlinear outputs that need the ladder of large disturbances (2 + rungs runs a point).
LADDER_OUTPUTS = ("coexistence", "basin_fraction", "coexisting_period", "coexisting_amplitude",
                  "coexisting_amplitude_y", "coexisting_stick_fraction")


def nonlinear_outputs(model: str) -> tuple[str, ...]:
    """The nonlinear outputs ``model`` gives, in canonical order."""
    return tuple(o for o in NONLINEAR_OUTPUTS if model in OUTPUTS[o].models)


def arrays_for(outputs, design: bool = False) -> tuple[str, ...]:
    """The arrays (file variables) the ``outputs`` bring, in file order (of a design's
    file, with ``design``: its own too)."""
    wanted = {a for o in outputs for a in OUTPUTS[o].arrays}
    return tuple(a for a, spec in ARRAYS.items() if a in wanted and (design or not spec.design_only))


def needs_roots(outputs) -> bool:
    """Whether any of ``outputs`` needs the eigenvalues formed everywhere."""
    return any(ARRAYS[a].from_roots for a in arrays_for(outputs))
