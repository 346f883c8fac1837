"""The files sprag-atlas writes, declared once: for each kind (an atlas, a design, a
run's time series, traced boundaries, critical values) every global attribute and
every variable, and the bounds of the free text a user gives.

The writers take names, units, long_names and flags from here (or from the tables
these entries are built from: :data:`~.outputs.ARRAYS`, :data:`~.parameters.PARAMETERS`,
:data:`~.parameters.PHYSICAL`); the one validator of each kind
(:func:`sprag_atlas.store.validate.check_file`) reads the same entries before any
reader (``info``, ``plot``, ``export``, ``info --intervals``, ``plot --boundaries``)
uses a file.  A new variable or attribute is one entry here.

A :class:`Variable`'s ``dims`` may hold ``"*"``, the file's axes (an atlas's swept
parameters in file order, a critical file's other axes), or ``"*-fold"``, those axes
but the ``fold`` attribute's; its ``name`` may hold ``{x_axis}``, ``{y_axis}`` or
``{fold}``, filled in from the attributes, and ``{facet}``, one variable per facet of
a boundaries file.  An :class:`Attribute` name ending in ``*`` is a family (``fixed_*``:
one per fixed parameter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from . import designs
from .models import DESIGN_MODELS, MODELS, RUN_MODELS
from .outputs import (ARRAYS, FLAG_REASONS, FORMER_OUTCOMES, LEVEL_OUTPUTS, LEVEL_SIDES, REGIME_NAMES, ROOT_LONG_NAME,
                      RUN_STATUSES, SETTLING_STATES)
from .parameters import PARAMETERS, PHYSICAL

# ------------------------------------------------------------------ free-text bounds
#: A scene file is read only if it is a regular file of at most this many bytes.
MAX_SCENE_BYTES = 16 * 2**20
#: Tables and arrays nest at most this deep in a scene (TOML) file.
MAX_SCENE_DEPTH = 16
#: Characters of a scene's free text (its ``name`` is also letters, digits, _ - .).
MAX_TEXT = {"name": 64, "title": 256, "description": 4096}
#: Characters of any other text attribute a file holds (the scene's TOML, the
#: command line in ``history``: :data:`MAX_SCENE_BYTES`).
MAX_ATTRIBUTE_TEXT = 4096
#: the largest CSV export (``sprag-atlas export``), in rows (grid points or samples): about 0.5-1 GB of text
MAX_EXPORT_ROWS = 5_000_000


# ------------------------------------------------------------------------ the entries
@dataclass(frozen=True)
class Attribute:
    """One global attribute: ``type`` "text" (a string of at most ``max_length``
    characters, one of ``choices`` if given), "number" (a float in [low, high]; NaN only
    with ``nan``), "integer" or "numbers" (a 1-D array of numbers)."""

    name: str
    type: str = "text"
    required: bool = False
    choices: tuple[str, ...] = ()
    low: float = -math.inf
    high: float = math.inf
    nan: bool = False
    inf: bool = False
    max_length: int = MAX_ATTRIBUTE_TEXT
    #: a number in the supported range of this parameter (:func:`~.parameters.check_values`)
    parameter: str | None = None


@dataclass(frozen=True)
class Variable:
    """One variable (or coordinate): its dimensions, dtype ("flag": int8 codes, "int",
    "float": float32 or float64, "text"), attributes, and the values it may hold.

    ``flag_values``/``flag_meanings``: CF flags, codes 0, 1, ... unless given (a value
    ``fill`` pads, as -1 in ``regime_before``); ``masks``: the flags are CF
    ``flag_masks`` (bits).  Floats: ``nan`` and ``inf`` say what may appear besides
    finite values; ``low``/``high`` bound the values; ``parameter``: the values are in
    the supported range of that parameter (``"{name}"``: of the variable's own name).
    ``required``: the file has it (else: may have it); ``distinct``: no value twice
    (an axis); ``group``: it comes with the other variables of its group."""

    name: str
    dims: tuple[str, ...]
    dtype: str = "float"
    units: str | None = None
    long_name: str | None = None
    flag_meanings: tuple[str, ...] | None = None
    flag_values: tuple[int, ...] | None = None
    masks: bool = False
    fill: int | None = None
    required: bool = False
    nan: bool = True
    inf: bool = False
    low: float = -math.inf
    high: float = math.inf
    parameter: str | None = None
    distinct: bool = False
    #: variables of one group come together: a file holding one holds all
    group: str | None = None

    @property
    def codes(self) -> tuple[int, ...] | None:
        """The flag values (0, 1, ... by default), or None for a variable without flags."""
        if self.flag_meanings is None:
            return None
        if self.masks:
            return tuple(1 << i for i in range(len(self.flag_meanings)))
        return self.flag_values if self.flag_values is not None else tuple(range(len(self.flag_meanings)))

    @property
    def attrs(self) -> dict[str, str]:
        """``units`` and ``long_name`` as a writer sets them (None left out)."""
        return {k: v for k, v in (("units", self.units), ("long_name", self.long_name)) if v is not None}

    @property
    def cf_attrs(self) -> dict:
        """:attr:`attrs` and, for flags, CF ``flag_values`` (int8) and ``flag_meanings``:
        what a writer sets on the variable."""
        out: dict = dict(self.attrs)
        if self.flag_meanings is not None and not self.masks:
            import numpy as np

            out.update(flag_values=np.array(self.codes, dtype=np.int8), flag_meanings=" ".join(self.flag_meanings))
        return out


@dataclass(frozen=True)
class FileKind:
    """One kind of file: what it is, which command writes it, how to tell it from the
    others (``markers``: any of these variables, dimensions or attributes), its
    attributes and variables, and whether the validator reads every value (``scan``;
    an atlas may be too large: its axes are read, its data where a reader uses them)."""

    name: str
    what: str
    command: str
    markers: tuple[str, ...]
    attributes: dict[str, Attribute]
    variables: dict[str, Variable]
    scan: bool = True
    #: dimensions of data variables that are no axis (an atlas's ``root``)
    trailing: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default=())


def _table(*items) -> dict:
    return {i.name: i for i in items}


def _text(name: str, required: bool = False, **kw) -> Attribute:
    return Attribute(name, "text", required, **kw)


def _number(name: str, required: bool = False, **kw) -> Attribute:
    return Attribute(name, "number", required, **kw)


#: what every file carries: CF conventions, title, provenance
_COMMON = (_text("Conventions"), _text("title", max_length=MAX_TEXT["title"] + 200), _text("source"),
           _text("history", max_length=MAX_SCENE_BYTES), _text("scene", max_length=MAX_SCENE_BYTES))
_MODEL = _text("model", True, choices=tuple(MODELS))
_PARAMETER_NAMES = tuple(PARAMETERS)


# ------------------------------------------------------------------------------ atlas
def _array_variable(name: str) -> Variable:
    a = ARRAYS[name]
    dims = ("*", "root") if a.per_root else ("*",)
    if a.flag:
        return Variable(name, dims, "flag", a.units, a.long_name, flag_meanings=a.flag_meanings)
    return Variable(name, dims, "float", a.units, a.long_name)


def _parameter_coordinates(names, distinct_axes: bool = True) -> list[Variable]:
    """Each parameter as an axis (its own dimension) or a fixed value (0-d): the same entry."""
    return [Variable(n, (n,), "float", PARAMETERS[n].units, PARAMETERS[n].long_name, nan=False,
                     parameter=n, distinct=distinct_axes) for n in names]


ATLAS = FileKind(
    "atlas", "an atlas file", "sprag-atlas sweep", markers=tuple(ARRAYS),
    attributes=_table(*_COMMON, _MODEL, _text("method"),
                      # a nonlinear sweep's outcome (sprag_atlas.engine.nonlinear_attrs)
                      _text("nonlinear_summary"), _text("nonlinear_response_counts")),
    variables=_table(
        *(_array_variable(n) for n, a in ARRAYS.items() if not a.design_only),
        *_parameter_coordinates(_PARAMETER_NAMES),
        Variable("root", ("root",), "int", None, ROOT_LONG_NAME, nan=False, low=0),
    ),
    scan=False, trailing=("root",),
    notes=("an axis may also be the other geometry's auxiliary coordinate (theta along eps, eps along theta: "
           "-inf or +inf at 90 degrees)",),
)

# ----------------------------------------------------------------------------- design
def _design_variable(name: str) -> Variable:
    """An atlas array as a design's file holds it: in SI units (:mod:`.designs`), or as it is."""
    v = _array_variable(name)
    si = designs.SI.get(name)
    return v if si is None else replace(v, name=si.name, units=si.units, long_name=si.long_name)


#: The outputs of a design (:mod:`.designs`: every atlas array, in SI units where it has
#: them): (units, long_name).
DESIGN_OUTPUTS: dict[str, tuple[str | None, str]] = {
    v.name: (v.units, v.long_name) for v in map(_design_variable, ARRAYS)}
#: The atlas coordinates a design's points map to (auxiliary coordinates): (units, long_name).
DESIGN_DERIVED: dict[str, tuple[str, str]] = {n: (d.units, d.long_name) for n, d in designs.DERIVED.items()}
#: The physical parameters a design file may sweep or fix (V is for simulations).
DESIGN_PARAMETERS: tuple[str, ...] = tuple(PHYSICAL)  # (V: the disc speed of a friction table's design)
#: The physical parameters each model's design needs.
DESIGN_REQUIRED: dict[str, tuple[str, ...]] = {m.name: m.physical for m in MODELS.values() if m.physical}

DESIGN = FileKind(
    "design", "a design file", "sprag-atlas design",
    markers=tuple(si.name for si in designs.SI.values()) + ("time_scale", "C_mu", "k2", "kc"),
    attributes=_table(*_COMMON, _text("model", True, choices=DESIGN_MODELS), _text("method"),
                      _text("nonlinear_summary"), _text("nonlinear_response_counts")),
    variables=_table(
        *map(_design_variable, ARRAYS),
        *(Variable(n, (n,), "float", PHYSICAL[n].units, PHYSICAL[n].long_name, nan=False, parameter=f"physical:{n}",
                   distinct=True) for n in DESIGN_PARAMETERS),
        # derived: one value, or one a point (over the design's axes); eps is +-inf at theta = 90
        *(Variable(n, ("*",), "float", u, ln, nan=False, inf=n == "eps",
                   parameter={"eps": None, "time_scale": None, "table_mu0": "mu0", "table_C_mu": None}.get(n, n), low=0 if n == "time_scale" else -math.inf)
          for n, (u, ln) in DESIGN_DERIVED.items()),
        Variable("root", ("root",), "int", None, ROOT_LONG_NAME, nan=False, low=0),
    ),
    # a design is an atlas in physical coordinates, as large (10^8 points in <= 1 GB, issue
    # 26): its data checked where a reader uses them, its coordinates of every point a
    # slab at a time (store/validate.py); scanned whole, its check held the file in memory
    scan=False, trailing=("root",),
)

# ------------------------------------------------------------------------ time series
#: Units of a run's ``time`` coordinate: seconds since its start (the date is nominal).
TIME_UNITS = "s since 1970-01-01 00:00:00"
#: The float series of a run: (units, long_name); the 2-DOF model adds the last two.
SERIES: dict[str, tuple[str, str]] = {
    "displacement": ("m", "displacement x of the mass along the belt"),
    "velocity": ("m s-1", "velocity dx/dt of the mass"),
    "relative_velocity": ("m s-1", "sliding velocity V - dx/dt"),
    "friction_coefficient": ("1", "friction coefficient mu"),
    "normal_force_ratio": ("1", "normal contact force over pre-load N/L"),
    "vertical_displacement": ("m", "displacement y normal to the belt"),
    "vertical_velocity": ("m s-1", "velocity dy/dt normal to the belt"),
}
#: the series only the 2-DOF model has
SERIES_2D = ("vertical_displacement", "vertical_velocity")
#: a run's ``status`` and ``settling`` (the response flags' words, outputs.py), and the words
#: files written before used (FORMER_OUTCOMES: such a file reads as it was written)
_STATUSES = RUN_STATUSES + tuple(w for w in FORMER_OUTCOMES if w == "loss_of_contact")
_SETTLINGS = SETTLING_STATES + tuple(FORMER_OUTCOMES)
# (eps is -inf or +inf at theta = 90 degrees exactly)
_POINT = tuple(_number(n, n != "gamma", parameter=n) for n in ("mu0", "beta", "sigma", "gamma")) + (
    _number("eps", True, inf=True),)
_REALISATION_NUMBERS = ("mu0", "beta", "eps", "theta_deg", "sigma", "gamma", "delta", "mass", "lateral_stiffness",
                        "inclined_stiffness", "preload", "belt_speed", "friction_slope", "steady_displacement",
                        "normal_force_ratio", "friction_error", "beta_error", "time_scale", "velocity_scale",
                        "contact_stiffness", "steady_vertical", "zeta_x", "damping_x", "zeta_y", "damping_y")

SERIES_KIND = FileKind(
    "series", "a simulation file", "sprag-atlas simulate", markers=("time", "status"),
    attributes=_table(
        *_COMMON, _text("model", True, choices=RUN_MODELS), *_POINT,
        _number("theta_deg", True, low=0, high=180), _text("method", True), _number("rtol", True, low=0),
        Attribute("atol", "numbers", low=0), _number("perturbation"), _text("status", True, choices=_STATUSES),
        _text("status_message"), _number("stop_time", low=0), Attribute("rhs_evaluations", "integer", low=0),
        _number("cpu_time", low=0), _number("linear_growth_rate", nan=True), _number("linear_frequency", nan=True, low=0),
        _number("stick_fraction_total", low=0, high=1),
        _text("realisation_model", choices=RUN_MODELS), _text("realisation_branch"), _text("realisation_notes"),
        *(_number(f"realisation_{n}", inf=n == "eps") for n in _REALISATION_NUMBERS),
        *(_number(f"law_{n}") for n in ("mu_static", "mu_kinetic", "alpha", "decay_rate")),
        # a measured friction curve as the law (simulate/table.TableLaw, issue 27): its file's name, factor, rows
        _text("law_name", choices=("table",)), _text("law_source"), _number("law_scale", low=0),
        *(Attribute(f"law_table_{n}", "numbers", low=0) for n in ("speed", "mu")),
        _number("period", low=0), _number("amplitude", low=0), _number("velocity_amplitude", low=0),
        _number("amplitude_y", low=0),  # (a 2-DOF cycle's normal amplitude)
        _number("stick_fraction", low=0, high=1), _number("limit_cycle_start_time", low=0),
        Attribute("limit_cycle_cycles_checked", "integer", low=0),
        _text("settling", choices=_SETTLINGS), _text("settling_message"), _number("suggested_t_end", low=0),
    ),
    variables=_table(
        Variable("time", ("time",), "float", TIME_UNITS, "time since the start of the run", required=True,
                 nan=False, low=0),
        *(Variable(n, ("time",), "float", u, ln, required=n not in SERIES_2D) for n, (u, ln) in SERIES.items()),
        Variable("sticking", ("time",), "flag", None, "mass sticks to the belt", flag_meanings=("slipping", "sticking"),
                 required=True),
        *(Variable(f"stick_{end}", ("stick_interval",), "float", "s", f"time a stick interval {end}s", nan=False,
                   low=0, required=True) for end in ("start", "end")),
        Variable("section_time", ("section_crossing",), "float", "s",
                 "upward crossings of the Poincare section x = x0", nan=False, low=0, required=True),
    ),
)

# ------------------------------------------------------------------------- boundaries
_AXIS_NAME = dict(choices=_PARAMETER_NAMES)
_SCALE = dict(choices=("linear", "log"))
_TRACED = (_MODEL, _number("tol", True, low=0, high=1), Attribute("evaluations", "integer", low=0),
           _number("fixed_*"))
_CELL_SIZE = "side of the cell it was located in, relative to the spans"


def _regime_flags(name: str, dims: tuple[str, ...], long_name: str, **kw) -> Variable:
    return Variable(name, dims, "flag", None, long_name, flag_meanings=REGIME_NAMES, fill=-1, **kw)


BOUNDARIES = FileKind(
    "boundaries", "a boundaries file", "sprag-atlas boundaries", markers=("boundary", "x_axis", "y_axis"),
    attributes=_table(
        *_COMMON, *_TRACED, _number("resolution", True, low=0, high=1), Attribute("refine", "integer", low=0),
        _text("x_axis", True, **_AXIS_NAME), _text("y_axis", True, **_AXIS_NAME), _text("x_scale", **_SCALE),
        _text("y_scale", **_SCALE), _text("targets", max_length=2**16),
    ),
    variables=_table(
        Variable("boundary", (), "int", required=True),
        Variable("node_count", ("curve",), "int", None, "number of nodes of each curve", low=1, required=True),
        *(Variable(f"{{{a}}}_node", ("node",), "float", None, None, nan=False, parameter=f"{{{a}}}", required=True)
          for a in ("x_axis", "y_axis")),
        _regime_flags("regime_below", ("curve",), "the lower regime of a boundary, on the right of the curve's "
                      "direction (-1: a level)", required=True),
        _regime_flags("regime_above", ("curve",), "the higher regime of a boundary, on the left of the curve's "
                      "direction (-1: a level)", required=True),
        Variable("level_variable", ("curve",), "text", None, "the output of a level curve ('' for a regime boundary)",
                 required=True),
        Variable("level_value", ("curve",), "float", None, "the level of a level curve (NaN for a regime "
                 "boundary); below it on the right", required=True),
        Variable("closed", ("curve",), "int", None, "1 if the curve is closed (its last node is its first)",
                 low=0, high=1, required=True),
        Variable("{facet}", ("curve",), "float", None, None, nan=False, parameter="{facet}"),
        *(Variable(f"codim2_{{{a}}}", ("codim2",), "float", nan=False, parameter=f"{{{a}}}", group="codim2")
          for a in ("x_axis", "y_axis", "facet")),
        Variable("codim2_regimes", ("codim2",), "int", None, "the regimes meeting at a codimension-2 point",
                 flag_meanings=REGIME_NAMES, masks=True, group="codim2"),
        Variable("codim2_size", ("codim2",), "float", None, _CELL_SIZE, nan=False, low=0, group="codim2"),
        *(Variable(f"flagged_{{{a}}}", ("flagged",), "float", nan=False, parameter=f"{{{a}}}", group="flagged")
          for a in ("x_axis", "y_axis", "facet")),
        Variable("flagged_size", ("flagged",), "float", None, _CELL_SIZE, nan=False, low=0, group="flagged"),
        Variable("flagged_reason", ("flagged",), "flag", None, "why a curve may have been missed or mislocated in "
                 "the cell", flag_meanings=FLAG_REASONS, group="flagged"),
        Variable("flagged_target", ("flagged",), "int", None, "index of the traced quantity (the targets attribute) "
                 "the flag concerns", low=0, group="flagged"),
    ),
)

# --------------------------------------------------------------------------- critical
#: the side of a level a point is on, as the critical files store it (no_value aside)
LEVEL_SIDES_STORED = tuple(s for s in LEVEL_SIDES if s != "no_value")
#: the kinds of a crossing's extremum over the fold axis
EXTREMUM_KINDS = ("minimum", "none", "maximum")

CRITICAL = FileKind(
    "critical", "a critical-values file", "sprag-atlas critical",
    markers=("along", "crossing_value", "level_crossing_value", "extremum_value"),
    attributes=_table(
        *_COMMON, *_TRACED, _text("along", True, **_AXIS_NAME), _text("along_scale", **_SCALE),
        Attribute("cells", "integer", low=1), _text("fold", True, choices=("",) + _PARAMETER_NAMES),
    ),
    variables=_table(
        *_parameter_coordinates(_PARAMETER_NAMES),
        Variable("crossing_value", ("*", "crossing"), "float", parameter="{along}", group="crossing"),
        _regime_flags("regime_before", ("*", "crossing"), "regime before the crossing", group="crossing"),
        _regime_flags("regime_after", ("*", "crossing"), "regime after the crossing", group="crossing"),
        Variable("level_crossing_value", ("level", "*", "level_crossing"), "float", parameter="{along}",
                 group="level"),
        Variable("level_side_before", ("level", "*", "level_crossing"), "flag", None,
                 "side of the level before the crossing", flag_meanings=LEVEL_SIDES_STORED, fill=-1, group="level"),
        Variable("level_variable", ("level",), "text", group="level"),
        Variable("level_value", ("level",), "float", nan=False, group="level"),
        Variable("extremum_value", ("*-fold", "extremum"), "float", parameter="{along}", group="extremum"),
        Variable("extremum_{fold}", ("*-fold", "extremum"), "float", parameter="{fold}", group="extremum"),
        Variable("extremum_kind", ("*-fold", "extremum"), "flag", None, "1 a maximum, -1 a minimum of the crossing",
                 flag_meanings=EXTREMUM_KINDS, flag_values=(-1, 0, 1), group="extremum"),
        Variable("extremum_merge", ("*-fold", "extremum"), "int", low=0, high=1, group="extremum"),
        Variable("extremum_refined", ("*-fold", "extremum"), "int", low=0, high=1, group="extremum"),
        _regime_flags("extremum_regime_before", ("*-fold", "extremum"), "regime before the crossing",
                      group="extremum"),
        _regime_flags("extremum_regime_after", ("*-fold", "extremum"), "regime after the crossing",
                      group="extremum"),
    ),
)

#: Every kind, in the order a file is told apart by its markers.
FILE_KINDS: dict[str, FileKind] = {k.name: k for k in (SERIES_KIND, BOUNDARIES, CRITICAL, DESIGN, ATLAS)}
#: What a level curve or crossing may be traced on (``level_variable``; '' for a regime boundary).
LEVEL_VARIABLES: tuple[str, ...] = ("",) + LEVEL_OUTPUTS
