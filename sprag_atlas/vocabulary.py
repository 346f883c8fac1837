"""The vocabulary of sprag-atlas, written once: models, parameters, outputs, and the
one check of a parameter's values.

Every layer reads these tables -- the models (which parameters and outputs a model
has, how many roots), the scenes (names, defaults, order), the engine and the plan
(bytes a point), the store (NetCDF names, units, long_name), the CLI (help texts) --
and none repeats them.  This module sits at the bottom of the layer stack, beside
:mod:`sprag_atlas.errors`: it imports only numpy and the errors, so that
:mod:`sprag_atlas.models` can read it without importing upward (and without the
compiled kernels loading when the CLI only prints its help).

Parameters (paper symbols, see the README's table):

========  =========================================================  ========  ========
name      meaning                                                    units     default
========  =========================================================  ========  ========
eps       sprag parameter 1 - mu0 tan(theta) (Eq. 12)                1         --
theta     inclination angle, 0 < theta < 180 (instead of eps)        degree    --
mu0       friction coefficient at steady sliding, > 0 (Eq. 7)        1         0.7
sigma     stiffness ratio k2/k, > 0 (Eq. 33)                         1         0.3
beta      friction-velocity slope C_mu L / sqrt(m k2) (Eq. 14)       1         0
gamma     contact stiffness ratio kc/k, > 0 (Eq. 34), 2d only        1         1
========  =========================================================  ========  ========

The supported ranges (:attr:`Parameter.range_text`) and why they end where they do:
:mod:`sprag_atlas.models.ranges`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import InputError


# ------------------------------------------------------------------------ parameters
@dataclass(frozen=True)
class Parameter:
    """One parameter of the models.

    ``low``/``high`` bound the supported range of ``|value|`` (``eps``: ``|eps| <=
    high``; ``beta``: 0 allowed too); ``domain`` is what the physics allows at all
    (``"positive"``, ``"angle"`` for 0 < theta < 180 degrees, or ``"any"``)."""

    name: str
    help: str  # one line for the CLI: meaning and domain
    long_name: str  # the NetCDF coordinate's long_name
    units: str
    equation: str
    default: float | None
    low: float
    high: float
    range_text: str
    domain: str = "any"
    #: what a model without this parameter lacks ("lateral spring")
    absent: str = ""

    @property
    def attrs(self) -> dict[str, str]:
        """The NetCDF attributes of the parameter's coordinate (in file order)."""
        return {"units": self.units, "long_name": self.long_name}

    def cli_help(self, extra: str = "") -> str:
        """The help text of the parameter's CLI flag (``extra`` before the default)."""
        text = self.help + (f": {extra}" if extra else "")
        if self.default is not None:
            text += f" [default {self.default:g}]"
        return text + "."


#: Every parameter, in the dimension order of axes given by flags alone.
PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        Parameter("eps", "Sprag parameter eps = 1 - mu0 tan(theta)",
                  "sprag parameter eps = 1 - mu0 tan(theta) (Eq. 12)", "1", "Eq. 12", None,
                  0.0, 1e16, "|eps| <= 1e16"),
        Parameter("theta", "Inclination [deg], 0 < theta < 180 (instead of eps)",
                  "inclination angle theta of the inclined spring", "degree", "Eq. 12", None,
                  1e-12, 180.0 - 1e-12, "1e-12 <= theta <= 180 - 1e-12 degrees", "angle"),
        # mu0 = 0.7 is the paper's example throughout (Figs. 5-12)
        Parameter("mu0", "Friction coefficient mu0 > 0",
                  "friction coefficient mu0 at the steady sliding speed (Eq. 7)", "1", "Eq. 7",
                  0.7, 1e-4, 1e4, "1e-4 <= mu0 <= 1e4", "positive"),
        # sigma = 0.3: that of Figs. 15-17
        Parameter("sigma", "Stiffness ratio sigma = k2/k > 0",
                  "stiffness ratio sigma = k2/k (Eq. 33)", "1", "Eq. 33",
                  0.3, 1e-12, 1e12, "1e-12 <= sigma <= 1e12", "positive", "lateral spring"),
        # beta = 0: a friction law of zero slope
        Parameter("beta", "Friction-slope parameter beta",
                  "friction-slope parameter beta = C_mu L / sqrt(m k2) (Eq. 14)", "1", "Eq. 14",
                  0.0, 1e-20, 1e12, "beta = 0 or 1e-20 <= |beta| <= 1e12", "any",
                  "friction-velocity slope"),
        # gamma = 1: that of Figs. 10(b), 11 and 13
        Parameter("gamma", "Contact stiffness ratio gamma = kc/k > 0, 2d only",
                  "contact stiffness ratio gamma = kc/k (Eq. 34)", "1", "Eq. 34",
                  1.0, 1e-12, 1e12, "1e-12 <= gamma <= 1e12", "positive", "contact stiffness"),
    )
}
#: The two ways of giving the inclination; a scene gives exactly one.
GEOMETRY: tuple[str, ...] = ("eps", "theta")
#: Values of the parameters a scene leaves out (the geometry has none).
DEFAULTS: dict[str, float] = {n: p.default for n, p in PARAMETERS.items() if p.default is not None}


def format_value(x: float) -> str:
    """A value for a message: ``1e+20``, ``-0.5``, ``nan``."""
    return f"{x:g}" if math.isfinite(x) else str(x)


def in_range(name: str, values) -> np.ndarray:
    """Boolean mask: which (finite) values lie in the supported range of ``name``."""
    v = np.asarray(values, dtype=np.float64)
    p = PARAMETERS[name]
    if name == "eps":
        return np.abs(v) <= p.high
    if name == "beta":
        a = np.abs(v)
        return (a == 0) | ((a >= p.low) & (a <= p.high))
    return (v >= p.low) & (v <= p.high)


_DOMAIN = {
    "positive": (lambda v: v > 0, "must be > 0"),
    "angle": (lambda v: (v > 0) & (v < 180), "must be in (0, 180) degrees"),
}


def check_values(name: str, values) -> None:
    """The one check of a parameter's values: raise :class:`InputError` naming the
    first value of ``name`` that is not finite, outside the parameter's domain, or
    outside its supported range -- each message ``<what it must be>, got <value>``."""
    arr = np.asarray(values, dtype=np.float64).ravel()
    if arr.size == 0:
        raise InputError(name, "no values given")
    p = PARAMETERS[name]
    test, message = _DOMAIN.get(p.domain, (None, ""))
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(arr)
        ok = finite & test(arr) if test else finite
    if not ok.all():
        first = int(np.argmin(ok))
        message = message if finite[first] else "must be a finite number"
        raise InputError(name, f"{message}, got {format_value(float(arr[first]))}")
    ok = in_range(name, arr)
    if not ok.all():
        got = format_value(float(arr[~ok][0]))
        raise InputError(name, f"outside the supported range ({p.range_text}), got {got}")


def check_number(name: str, value: Any, *, positive: bool = False) -> float:
    """The one check of a single number that is not a model parameter (a friction
    level, a mass, a tolerance, a parameter of one run): ``value`` as a finite float,
    or :class:`InputError` in :func:`check_values`'s words (``must be a number``,
    ``must be a finite number, got inf``, ``must be > 0, got -1``)."""
    if isinstance(value, (bool, np.bool_)):
        raise InputError(name, f"must be a number, got {value!r}")
    try:
        x = float(value)
    except OverflowError:  # an integer beyond float64
        x = math.inf
    except (TypeError, ValueError):
        raise InputError(name, f"must be a number, got {str(value)[:40]!r}") from None
    if not math.isfinite(x):
        raise InputError(name, f"must be a finite number, got {str(value)[:40]}")
    if positive and x <= 0.0:
        raise InputError(name, f"must be > 0, got {format_value(x)}")
    return x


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
    #: a flag's meanings, by code 0, 1, ... (CF flag_meanings; regime's are the store's)
    flag_meanings: tuple[str, ...] | None = None

    @property
    def dtype(self) -> type:
        """The kernels' dtype (a file may store the floats as float32)."""
        return np.int8 if self.flag else np.float64

    def bytes_per_point(self, n_roots: int, floats: Any = np.float64) -> int:
        """Bytes of the array a grid point, its floats as ``floats`` (the kernels':
        float64; a file's may be float32)."""
        itemsize = np.dtype(self.dtype if self.flag else floats).itemsize
        return itemsize * (n_roots if self.per_root else 1)

    @property
    def attrs(self) -> dict[str, str]:
        """The NetCDF attributes (in file order; the flags' own are the store's)."""
        out = {"units": self.units} if self.units is not None else {}
        out["long_name"] = self.long_name
        if self.comment is not None:
            out["comment"] = self.comment
        return out


_TIME_NOTE = "per unit dimensionless time tau = t sqrt(k2/m)"
#: The codes of the nonlinear ``response`` flag (int8 0, 1, ...).
RESPONSE_FLAGS = ("steady_sliding", "stick_slip", "slip_cycle", "contact_lost", "unsettled", "no_steady_sliding",
                  "stuck", "no_realisation")

#: Every array, in the order of the variables of a file.
ARRAYS: dict[str, Array] = {
    a.name: a
    for a in (
        Array("regime", "regime of the steady-sliding equilibrium", None, flag=True,
              comment="0 no steady sliding (paper Case I / I_2D); 1-4 the 1-DOF Cases II-V "
              "(source, sink, spiral_in, spiral_out); 5 marginal (a centre: beta = 0, II_2D); "
              "2-DOF mode-coupling flutter (III_2D) is spiral_out"),
        Array("stability", "stability verdict of steady sliding and the mechanism of its loss",
              None, flag=True,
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
        Array("ill_conditioned", "eigenvalues computed near a multiple root (reduced accuracy)",
              None, flag=True, from_roots=True),
        # the nonlinear atlas: one run of Eq. 5 a point (sprag_atlas.simulate.grid)
        Array("response", "what the nonlinear run from a small perturbation of steady sliding ends on",
              None, flag=True, nonlinear=True, flag_meanings=RESPONSE_FLAGS,
              comment="steady_sliding: within 1e-6 of it (linearly stable points); stick_slip / slip_cycle: "
              "a limit cycle with / without sticking; contact_lost: N fell to 0 (the model stops holding); "
              "unsettled: none of these by t_end or the step budget; no_steady_sliding: Case I; stuck: a "
              "stick that never ends; no_realisation: the friction law cannot give mu0 and beta here"),
        Array("cycle_period", "period of the limit cycle in units of tau = t sqrt(k2/m)", nonlinear=True),
        Array("cycle_amplitude", "half the peak-to-peak displacement of the limit cycle, in units of L/k2",
              nonlinear=True),
        Array("cycle_velocity_amplitude", "half the peak-to-peak velocity of the limit cycle over the belt speed V",
              nonlinear=True),
        Array("stick_fraction", "share of the limit cycle's period spent sticking", nonlinear=True),
        Array("min_normal_force_ratio", "least normal force over pre-load N/L of the nonlinear run",
              nonlinear=True),
        Array("settle_time", "time the run took to settle (start of the cycles compared, or within 1e-6 of "
              "steady sliding), in units of tau", nonlinear=True),
        Array("coexistence", "steady sliding linearly stable, yet a large disturbance ends on stick-slip", None,
              flag=True, nonlinear=True, flag_meanings=("no_coexistence", "coexistence")),
        Array("basin_fraction", "share of the ladder of initial disturbances that ends on stick-slip",
              nonlinear=True),
    )
}
#: The dtypes a file may store the float arrays in (the kernels compute float64).
FLOAT_DTYPES: dict[str, type] = {"float64": np.float64, "float32": np.float32}
#: long_name of the ``root`` coordinate of the per-root arrays
ROOT_LONG_NAME = "eigenvalue index, by descending real part then descending imaginary part"


@dataclass(frozen=True)
class Output:
    """One output a user asks for (``--vars``), and the arrays it brings."""

    name: str
    arrays: tuple[str, ...]
    help: str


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
        Output("eigenvalues", ("eig_real", "eig_imag", "ill_conditioned"), "every eigenvalue"),
        Output("normal_force_ratio", ("normal_force_ratio",), "N/L at steady sliding"),
        Output("response", ("response",), "nonlinear outcome of a small perturbation (int8 code)"),
        Output("cycle_period", ("cycle_period",), "limit cycle's period [tau]"),
        Output("cycle_amplitude", ("cycle_amplitude",), "limit cycle's amplitude [L/k2]"),
        Output("cycle_velocity_amplitude", ("cycle_velocity_amplitude",), "limit cycle's velocity amplitude [V]"),
        Output("stick_fraction", ("stick_fraction",), "share of the cycle spent sticking"),
        Output("min_normal_force_ratio", ("min_normal_force_ratio",), "least N/L of the nonlinear run"),
        Output("settle_time", ("settle_time",), "time to settle [tau]"),
        Output("coexistence", ("coexistence",), "stable sliding coexisting with stick-slip (int8)"),
        Output("basin_fraction", ("basin_fraction",), "share of large disturbances ending on stick-slip"),
    )
}
#: Traced boundary files (:mod:`sprag_atlas.store.boundaries`): the side of a level a
#: point is on (the value below, equal to or above the level, or none: no steady
#: sliding), and why a cell is flagged as not fully resolved.
LEVEL_SIDES = ("below", "equal", "above", "no_value")
FLAG_REASONS = ("junction_not_resolved", "curve_ends_inside", "sharp_turn", "level_jump")

#: The outputs of nonlinear runs (1-DOF only).
NONLINEAR_OUTPUTS = tuple(o.name for o in OUTPUTS.values() if all(ARRAYS[a].nonlinear for a in o.arrays))


def arrays_for(outputs) -> tuple[str, ...]:
    """The arrays (file variables) the ``outputs`` bring, in file order."""
    wanted = {a for o in outputs for a in OUTPUTS[o].arrays}
    return tuple(a for a in ARRAYS if a in wanted)


def needs_roots(outputs) -> bool:
    """Whether any of ``outputs`` needs the eigenvalues formed everywhere."""
    return any(ARRAYS[a].from_roots for a in arrays_for(outputs))


# ---------------------------------------------------------------------------- models
@dataclass(frozen=True)
class Model:
    """One model: its parameters (besides the geometry), root count, outputs."""

    name: str
    parameters: tuple[str, ...]
    n_roots: int  # eigenvalues a point (0: no dynamics)
    outputs: tuple[str, ...]  # the outputs it allows
    default_outputs: tuple[str, ...]  # those of a scene that names none
    method: str  # the ``method`` attribute of its files

    def computed_arrays(self, outputs) -> tuple[str, ...]:
        """The arrays the kernels compute for ``outputs``, in file order: those the
        outputs bring, the regime label always, and wherever the eigenvalues are formed
        the growth rate, frequency and flags (the roots themselves only when asked)."""
        names = set(arrays_for(outputs)) | {"regime"}
        if self.n_roots and needs_roots(outputs):
            names |= {a.name for a in ARRAYS.values()
                      if a.from_roots and not a.per_root and not a.derived}
        return tuple(a for a in ARRAYS if a in names)

    def bytes_per_point(self, outputs) -> int:
        """Bytes of the kernels' output arrays a grid point for ``outputs``."""
        return sum(ARRAYS[a].bytes_per_point(self.n_roots) for a in self.computed_arrays(outputs))

    def stored_bytes_per_point(self, outputs, floats: Any = np.float64) -> int:
        """Bytes a grid point of the variables a file (or an in-memory atlas) of
        ``outputs`` holds, uncompressed, its floats as ``floats`` (a numpy dtype or its name)."""
        return sum(ARRAYS[a].bytes_per_point(self.n_roots, floats) for a in arrays_for(outputs))


_STATIC_OUTPUTS = ("regime", "stability", "normal_force_ratio")
_DYNAMIC_OUTPUTS = tuple(o for o in OUTPUTS if o not in NONLINEAR_OUTPUTS)
_DYNAMIC_DEFAULTS = ("regime", "stability", "growth_rate", "frequency", "normal_force_ratio")

MODELS: dict[str, Model] = {
    m.name: m
    for m in (
        Model("static", ("mu0",), 0, _STATIC_OUTPUTS, _STATIC_OUTPUTS,
              "static sprag model, closed form N/L = 1/(1 - mu0 tan(theta)) (Eqs. 1-2)"),
        Model("1d", ("mu0", "sigma", "beta"), 2, _DYNAMIC_OUTPUTS + NONLINEAR_OUTPUTS, _DYNAMIC_DEFAULTS,
              "1-DOF dynamic sprag model (Eqs. 13-17): regime from exact-sign criteria "
              "(Eqs. 37-46, filtered floating point with exact arbitration); roots of Eq. 38 in "
              "cancellation-free form"),
        Model("2d", ("mu0", "sigma", "beta", "gamma"), 4, _DYNAMIC_OUTPUTS, _DYNAMIC_DEFAULTS,
              "2-DOF dynamic sprag model (Eqs. 31-36): regime from exact-sign criteria "
              "(Eqs. 47-52, Routh-Hurwitz; rightmost-root type from a certified real-root count, "
              "a deflated-cubic Hurwitz test or certified roots; exact arbitration); roots from "
              "Eq. 49 (beta = 0) or a real factorisation of the characteristic quartic refined "
              "in the modes' own variables (beta != 0)"),
    )
}


def check_model(model, field_name: str = "model") -> str:
    """``model`` if it names a model, else :class:`InputError`."""
    if not isinstance(model, str) or model not in MODELS:
        raise InputError(field_name, f"unknown model {model!r}; allowed: {', '.join(MODELS)}")
    return model


def check_geometry(names, required: bool = True, both_field: str = "eps") -> str | None:
    """Which of eps and theta ``names`` give the inclination by, or :class:`InputError`
    (both given, naming ``both_field``; neither, if ``required``)."""
    given = [n for n in GEOMETRY if n in names]
    if len(given) > 1:
        raise InputError(both_field, "give the geometry as eps or as theta, not both")
    if not given and required:
        raise InputError("eps", "the geometry is missing: give eps or theta")
    return given[0] if given else None


def check_parameter(model: str, name: str) -> None:
    """Raise :class:`InputError` unless ``name`` is a parameter of ``model`` (or the
    geometry)."""
    if name not in PARAMETERS:
        raise InputError(name, f"unknown parameter; allowed: {', '.join(PARAMETERS)}")
    if name in GEOMETRY or name in MODELS[model].parameters:
        return
    allowed = ", ".join(("eps|theta",) + MODELS[model].parameters)
    raise InputError(
        name, f"the {model} model has no {PARAMETERS[name].absent}; its parameters are {allowed}"
    )


def check_output(model: str, name, field_name: str = "outputs") -> None:
    """Raise :class:`InputError` unless ``name`` is an output of ``model``."""
    if name not in OUTPUTS:
        raise InputError(field_name, f"unknown output {name!r}; allowed: {', '.join(OUTPUTS)}")
    allowed = MODELS[model].outputs
    if name not in allowed:
        raise InputError(
            field_name, f"the {model} model gives no {name}; allowed: {', '.join(allowed)}"
        )


# ------------------------------------------------------------- time-domain runs
#: The keys of a simulation scene's [law] table: the friction law of Eq. 53 and the
#: realisation's free choices (:func:`sprag_atlas.simulate.realise.realise`).
LAW_KEYS: tuple[str, ...] = ("mu_static", "mu_kinetic", "alpha", "decay_rate", "kinetic_ratio", "belt_speed",
                             "mass", "lateral_stiffness", "preload")
#: The keys of a simulation scene's [simulate] table: the integrator's options
#: (:func:`sprag_atlas.simulate.integrate.simulate`).
RUN_KEYS: tuple[str, ...] = ("method", "rtol", "t_end", "perturbation", "output_step", "max_steps", "max_samples")
#: Run keys whose values are counts (integers >= 1, checked by the integrator).
RUN_COUNT_KEYS: tuple[str, ...] = ("max_steps", "max_samples")
#: The models a time-domain run integrates.
RUN_MODELS: tuple[str, ...] = ("1d", "2d")


# ------------------------------------------------------------- the nonlinear atlas
@dataclass(frozen=True)
class NonlinearKey:
    """One key of an atlas scene's ``[nonlinear]`` table: a choice among ``choices``, an
    integer or a number in [low, high]; ``default`` where the table leaves it out."""

    name: str
    default: Any
    help: str
    choices: tuple[str, ...] = ()
    low: float = 0.0
    high: float = math.inf
    integer: bool = False


#: The keys of ``[nonlinear]``: the law, the realisation's free choices (as the
#: simulation scenes' [law]), the run (as [simulate]), the ladder of coexistence.
NONLINEAR_KEYS: dict[str, NonlinearKey] = {
    k.name: k
    for k in (
        NonlinearKey("law", "eq53", "friction law: Eq. 53, or the Stribeck-type extension",
                     choices=("eq53", "stribeck")),
        NonlinearKey("method", "event-driven", "alpha -> infinity with exact stick/slip, or the smooth law",
                     choices=("event-driven", "smooth")),
        NonlinearKey("rtol", 1e-6, "relative tolerance of the integration", low=1e-13, high=0.1),
        NonlinearKey("t_end", 300.0, "run length [tau]", low=1e-3, high=1e7),
        NonlinearKey("perturbation", 0.01, "the small start's x'(0)/V", low=1e-12, high=1.0),
        NonlinearKey("rungs", 4, "initial disturbances of the coexistence ladder", low=1, high=64, integer=True),
        NonlinearKey("max_steps", 100_000, "integrator steps a run", low=1, high=1e9, integer=True),
        NonlinearKey("alpha", 100.0, "regularisation rate of the law [s/m]", low=1e-6, high=1e12),
        NonlinearKey("decay_rate", 1.0, "Eq. 53's decay rate [s/m]", low=1e-6, high=1e6),
        NonlinearKey("kinetic_ratio", 0.5, "mu_k/mu_s of the falling law", low=1e-6, high=1e6),
        NonlinearKey("stribeck_speed", 1.0, "Stribeck speed v_s [m/s]", low=1e-6, high=1e6),
        NonlinearKey("viscous_ratio", 0.1, "c v_s/mu_s of the Stribeck law", low=1e-9, high=1.0),
    )
}


def check_nonlinear(table: Any) -> dict[str, Any]:
    """The ``[nonlinear]`` table checked, every key filled in (defaults), or InputError."""
    if table is None:
        table = {}
    if not isinstance(table, dict):
        raise InputError("nonlinear", f"must be a table, got {str(table)[:40]!r}")
    out: dict[str, Any] = {}
    for name in table:
        if name not in NONLINEAR_KEYS:
            raise InputError("nonlinear", f"unknown key {name!r}; allowed: {', '.join(NONLINEAR_KEYS)}")
    for name, key in NONLINEAR_KEYS.items():
        value = table.get(name, key.default)
        if key.choices:
            if value not in key.choices:
                raise InputError(name, f"must be one of {', '.join(key.choices)}; got {str(value)[:40]!r}")
            out[name] = value
            continue
        x = check_number(name, value)
        if key.integer and (not float(x).is_integer() or isinstance(value, float) and not value.is_integer()):
            raise InputError(name, f"must be an integer, got {format_value(x)}")
        if not (key.low <= x <= key.high):
            raise InputError(name, f"must be in [{format_value(key.low)}, {format_value(key.high)}], "
                                   f"got {format_value(x)}")
        out[name] = int(x) if key.integer else x
    if out["law"] == "stribeck" and out["kinetic_ratio"] + out["viscous_ratio"] >= 1.0:
        raise InputError("viscous_ratio", "the Stribeck law needs kinetic_ratio + viscous_ratio < 1, so that it "
                         f"falls and then rises; got {format_value(out['kinetic_ratio'])} + "
                         f"{format_value(out['viscous_ratio'])}")
    return out
