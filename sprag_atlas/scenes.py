"""Scenes: what one sweep computes, from a TOML file and/or command-line flags.

A scene names the model, the swept axes (in order: the order of the NetCDF
dimensions), the fixed parameter values and the outputs. A TOML scene::

    name = "example_1d"
    title = "1-DOF regimes in the eps-sigma plane"
    model = "1d"
    outputs = ["regime", "growth_rate", "frequency"]

    [axes]                       # swept axes, in dimension order
    eps = "-3:1:201"             # inclusive range start:stop:num
    sigma = "log:0.01:10:151"    # log-spaced range log:start:stop:num
    beta = [-1.0, 0.0]           # a list (also "-1,0")

    [fixed]
    mu0 = 0.7

Axis values are written the same way in TOML and on the command line: a number
``0.5``, a list ``a,b,c``, an inclusive range ``start:stop:num`` or
``log:start:stop:num``; in TOML native numbers and arrays work too. Everything under
``[axes]`` is swept (a number there is a one-point axis); everything under
``[fixed]`` is one number. On the command line (:func:`build_scene` overrides) a
single number fixes the parameter and a list or range sweeps it; a flag replaces
whatever the file said about that parameter (an axis keeps its place in the
dimension order; a new axis goes after the file's axes, in the order
eps|theta, mu0, sigma, beta, gamma). ``theta`` given as a flag replaces the file's
``eps`` and vice versa; both in the same place is an error.

Bounds: every value is a finite float64 (``inf``, ``nan``, ``1e400`` are refused by
the parser, naming the parameter); a range's count is an integer >= 1. A scene's
grid is at most ``max_points`` points (:data:`DEFAULT_MAX_POINTS`), counted in
exact integers from the text (:class:`Values`) before any axis is built, so a
``0:1:1000000000000`` is refused, not allocated.

The parameters, their meaning, ranges and the defaults for parameters a scene
leaves out, the models and their outputs are those of :mod:`sprag_atlas.vocabulary`
(the geometry, eps or theta, has no default; exactly one of them is given).
"""

from __future__ import annotations

import math
import os
import re
import stat
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np

from . import vocabulary as V
from .costs import estimate
from .errors import InputError
from .vocabulary import files as FILES
from .vocabulary import DEFAULTS, check_friction_table, check_model, check_number, check_values
from .vocabulary import format_value as _fmt

#: Every parameter, in the fixed dimension order used when axes come from flags alone.
PARAMETERS: tuple[str, ...] = tuple(n for n in V.PARAMETERS if n not in V.DAMPING)
#: ... and the dampers after them (0 where a scene leaves them out: not filled in)
NAMES: tuple[str, ...] = PARAMETERS + V.DAMPING
MODELS: tuple[str, ...] = tuple(V.MODELS)
OUTPUTS: tuple[str, ...] = tuple(V.OUTPUTS)
STATIC_OUTPUTS: tuple[str, ...] = V.MODELS["static"].outputs
#: Outputs of a scene that names none.
DEFAULT_OUTPUTS: dict[str, tuple[str, ...]] = {m.name: m.default_outputs for m in V.MODELS.values()}

__all__ = ["DEFAULTS", "KINDS", "PARAMETERS", "MODELS", "OUTPUTS", "Scene", "SimulationScene", "Values",
           "build_scene", "check_model", "check_values", "check_point", "load_scene", "load_simulation_scene",
           "parse", "parse_axis", "parse_values", "scene_from_toml"]

#: What a scene file describes: ``"atlas"``, a grid of the linear atlas
#: (``sprag-atlas sweep``), or ``"simulation"``, time-domain runs (``sprag-atlas
#: simulate``).  Both kinds share the top-level keys and the tables [axes] and [fixed]
#: (the same parameters, the same axis syntax); an atlas adds ``outputs``, a simulation
#: the tables [law] and [simulate].  A file without ``kind`` is read as the kind of the
#: command it is given to.
#: (``"design"``: physical parameters, :mod:`sprag_atlas.design`, read there.)
KINDS: tuple[str, ...] = ("atlas", "simulation", "design")
_COMMON_KEYS = ("name", "title", "description", "kind", "model", "axes", "fixed")
_KIND_KEYS = {"atlas": ("outputs", "nonlinear"), "simulation": ("law", "simulate"),
              "design": ("outputs", "nonlinear", "friction_table")}
#: the keys of a kind that hold a value, not a table
_VALUE_KEYS = ("outputs", "friction_table")
_COMMAND = {"atlas": "sprag-atlas sweep", "simulation": "sprag-atlas simulate", "design": "sprag-atlas design"}

_SYNTAX = "a number, a list a,b,c, a range start:stop:num or log:start:stop:num"


# --------------------------------------------------------------------------- parsing
#: The largest grid a scene may have unless asked otherwise (``max_points=`` of
#: :func:`build_scene`, ``--max-points`` of ``sprag-atlas sweep``): twice the largest
#: sweep the README runs (10^9 points in ``benchmarks/bench_billion.py``); about 40 s
#: and 2 GB of output regime-only, an hour and 150 GB with every 2-DOF output.
DEFAULT_MAX_POINTS = V.DEFAULT_MAX_POINTS
#: Beyond any limit: numpy indexes a grid with 64-bit integers.
HARD_MAX_POINTS = 2**63 - 1
_UNINDEXABLE = "more than 64-bit indices can address (2**63 - 1): no --max-points can run it"


def _show(text: str, limit: int = 40) -> str:
    """``text`` quoted for a message, cut to ``limit`` characters."""
    text = text.strip()
    return repr(text) if len(text) <= limit else repr(text[: limit - 3] + "...")


def _number(name: str, text: str) -> float:
    if "_" in text:  # float() reads "1_0" as 10: a typo, not a number of the axis syntax
        raise InputError(name, f"cannot read {_show(text)} as a number (no '_' in numbers); expected {_SYNTAX}")
    try:
        x = float(text)
    except ValueError:
        raise InputError(name, f"cannot read {_show(text)} as a number; expected {_SYNTAX}") from None
    if not math.isfinite(x):
        raise InputError(name, f"must be a finite number, got {_show(text)}")
    return x


def _count(name: str, text: str) -> int:
    if "_" in text:
        raise InputError(name, f"the number of points {_show(text)} is not an integer (no '_' in numbers)")
    try:
        n = int(text)
    except ValueError:  # (also a count of more than 4300 digits)
        raise InputError(name, f"the number of points {_show(text)} is not an integer") from None
    if n < 1:
        raise InputError(name, f"empty range: the number of points must be >= 1, got {_show(text)}")
    return n


@dataclass(frozen=True)
class Values:
    """One parameter's values as written, not yet built: ``size`` is known (an exact
    integer) before :meth:`array` allocates anything.

    ``kind`` is ``"list"`` (``items``), ``"range"`` or ``"log"`` (``start``, ``stop``,
    ``size`` points, ends included); ``scalar`` tells a bare number (which fixes a
    parameter on the command line) from a list or range."""

    name: str
    kind: str
    size: int
    scalar: bool = False
    items: Any = None
    start: float = 0.0
    stop: float = 0.0

    def check_size(self, max_points: int | None) -> "Values":
        """Raise InputError(max_points) if there are more values than ``max_points``."""
        if self.size > HARD_MAX_POINTS:
            raise InputError("max_points", f"the {self.name} axis has {self.size} points, {_UNINDEXABLE}")
        if max_points is not None and self.size > max_points:
            raise InputError(
                "max_points",
                f"the {self.name} axis has {self.size} points, more than max_points {max_points}; "
                f"pass --max-points {self.size} to allow it",
            )
        return self

    def array(self) -> np.ndarray:
        """The values as a float64 array: finite, between the ends of a range."""
        if self.kind == "list":
            return np.array(self.items, dtype=np.float64).ravel()
        if self.kind == "log":
            with np.errstate(all="ignore"):  # (checked below)
                values = np.logspace(math.log10(self.start), math.log10(self.stop), self.size)
            if not (np.isfinite(values).all() and (values > 0).all()):
                raise InputError(
                    self.name,
                    f"log range {_fmt(self.start)}:{_fmt(self.stop)} overflows float64; "
                    "keep the ends below about 1e308",
                )
            return values
        if abs(self.stop - self.start) <= 1e300:
            return np.linspace(self.start, self.stop, self.size)
        # a span beyond float64 (-1e308:1e308): linspace over the halves, doubled back
        # (exact but for subnormal halves: the ends are set as written)
        values = np.linspace(self.start / 2, self.stop / 2, self.size) * 2
        values[0], values[-1] = self.start, self.stop
        return values


def parse(name: str, value: Any) -> Values:
    """The :class:`Values` of one parameter from the axis syntax (nothing allocated
    for a range), or InputError naming ``name``.

    ``value`` is a string in the axis syntax, a number, or a sequence of numbers.
    Every value must be finite; whether it is allowed for the parameter is
    :func:`check_values`' business.
    """
    if isinstance(value, bool):
        raise InputError(name, f"expected {_SYNTAX}, got {value!r}")
    if isinstance(value, (int, float, np.integer, np.floating)):
        return Values(name, "list", 1, scalar=True, items=(check_number(name, value),))
    if isinstance(value, str):
        return _parse_text(name, value)
    if isinstance(value, np.ndarray) and value.dtype.kind in "iuf":
        if value.size == 0:
            raise InputError(name, "empty list of values")
        with np.errstate(all="ignore"):
            arr = np.array(value, dtype=np.float64).ravel()
        if not np.isfinite(arr).all():
            raise InputError(name, f"must be finite numbers, got {_fmt(float(arr[~np.isfinite(arr)][0]))}")
        return Values(name, "list", arr.size, items=arr)
    if isinstance(value, (np.ndarray, Sequence)):
        items = list(np.asarray(value).ravel()) if isinstance(value, np.ndarray) else list(value)
        if not items:
            raise InputError(name, "empty list of values")
        for item in items:
            if isinstance(item, bool) or not isinstance(item, (int, float, np.integer, np.floating)):
                raise InputError(name, f"list items must be numbers, got {_show(repr(item))}")
        return Values(name, "list", len(items), items=tuple(check_number(name, x) for x in items))
    raise InputError(name, f"expected {_SYNTAX}, got {_show(repr(value))}")


def parse_values(name: str, value: Any, max_points: int | None = None) -> tuple[np.ndarray, bool]:
    """Values of one parameter from the axis syntax: ``(float64 array, is_scalar)``.

    As :func:`parse`, then refused (InputError("max_points", ...)) before anything
    is allocated if there are more than ``max_points`` values (None: no limit but
    numpy's), then built.
    """
    spec = parse(name, value).check_size(max_points)
    return spec.array(), spec.scalar


def _parse_text(name: str, text: str) -> Values:
    s = text.strip()
    if not s:
        raise InputError(name, f"empty value; expected {_SYNTAX}")
    if ":" in s:
        parts = [p.strip() for p in s.split(":")]
        log = parts[0].lower() == "log"
        if log:
            parts = parts[1:]
        if len(parts) != 3 or any(not p for p in parts):
            form = "log:start:stop:num" if log else "start:stop:num"
            raise InputError(name, f"malformed range {_show(s)}; expected {form}")
        start, stop = _number(name, parts[0]), _number(name, parts[1])
        num = _count(name, parts[2])
        if num == 1 and start != stop:
            raise InputError(name, f"a range of 1 point needs start == stop, got {_show(s)}")
        if log and (start <= 0 or stop <= 0):
            raise InputError(name, f"log range ends must be > 0, got {_show(s)}")
        return Values(name, "log" if log else "range", num, start=start, stop=stop)
    if "," in s:
        parts = [p.strip() for p in s.split(",")]
        if parts and parts[-1] == "":  # allow a trailing comma: "0.5," is a 1-point list
            parts = parts[:-1]
        if not parts or any(not p for p in parts):
            raise InputError(name, f"malformed list {_show(s)}; expected a,b,c")
        return Values(name, "list", len(parts), items=tuple(_number(name, p) for p in parts))
    return Values(name, "list", 1, scalar=True, items=(_number(name, s),))


# ------------------------------------------------------------------------ validation
def check_outputs(model: str, outputs: Any, field_name: str = "outputs") -> tuple[str, ...]:
    """The outputs in canonical order, or :class:`InputError`."""
    if isinstance(outputs, str):
        items = [p.strip() for p in outputs.split(",")]
        if items and items[-1] == "":
            items = items[:-1]
    elif isinstance(outputs, Sequence):
        items = list(outputs)
    else:
        raise InputError(field_name, f"expected a list of outputs, got {outputs!r}")
    if not items:
        raise InputError(field_name, f"no outputs given; allowed: {', '.join(OUTPUTS)}")
    for item in items:
        V.check_output(model, item, field_name)
    return tuple(o for o in OUTPUTS if o in items)


def check_point(model: str, params: Mapping[str, float]) -> dict[str, float]:
    """Validate the parameters of one point; returns them with defaults filled in."""
    check_model(model)
    given = {k: v for k, v in params.items() if v is not None}
    for k in given:
        if k not in NAMES:
            raise InputError(k, f"unknown parameter; allowed: {', '.join(NAMES)}")
    V.check_geometry(given)
    out: dict[str, float] = {}
    for name in NAMES:
        if name in given:
            V.check_parameter(model, name)
            spec = parse(name, given[name])
            if not spec.scalar and spec.size != 1:
                raise InputError(name, "a point takes one number, not a list or range")
            values = spec.array()
            check_values(name, values)
            out[name] = float(values[0])
        elif name in V.MODELS[model].parameters:
            out[name] = DEFAULTS[name]
    return out


# ----------------------------------------------------------------------------- scene
@dataclass(frozen=True, eq=False)
class Scene:
    """One validated sweep: the model, the ordered axes, the fixed values, the outputs.

    ``axes`` maps each swept parameter to its (read-only, float64) values, in
    dimension order; ``fixed`` the other parameters of the model to one value each.
    ``specs`` keeps each axis as it was written (``"-3:1:201"`` or a list), so that
    :meth:`to_toml` stays short and re-reads to the same values.
    """

    model: str
    axes: dict[str, np.ndarray]
    fixed: dict[str, float]
    outputs: tuple[str, ...]
    name: str = "sweep"
    title: str = ""
    description: str = ""
    specs: dict[str, Any] = field(default_factory=dict)
    #: the checked ``[nonlinear]`` table (:func:`vocabulary.check_nonlinear`) where the
    #: scene has one or asks for a nonlinear output, else empty
    nonlinear: dict[str, Any] = field(default_factory=dict)
    #: the scene's kind: its axes are the atlas's coordinates
    kind: ClassVar[str] = "atlas"

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    @property
    def n_points(self) -> int:
        """The number of grid points, an exact integer."""
        return math.prod(self.shape)

    @property
    def geometry(self) -> str:
        """``"eps"`` or ``"theta"``: how the scene gives the inclination."""
        return V.check_geometry(set(self.axes) | set(self.fixed))

    def to_dict(self) -> dict[str, Any]:
        axes = {}
        for name, values in self.axes.items():
            spec = self.specs.get(name)
            axes[name] = spec if isinstance(spec, str) else [float(v) for v in values]
        d: dict[str, Any] = {} if self.kind == "atlas" else {"kind": self.kind}
        d["name"] = self.name
        if self.title:
            d["title"] = self.title
        if self.description:
            d["description"] = self.description
        d["model"] = self.model
        d["outputs"] = list(self.outputs)
        d["axes"] = axes
        d["fixed"] = {k: float(v) for k, v in self.fixed.items()}
        if self.nonlinear:  # (a key at None is chosen at run time: mu_static, the table's stiction)
            d["nonlinear"] = {k: v for k, v in self.nonlinear.items() if v is not None}
        if getattr(self, "friction_table", ""):  # mu0 and C_mu come from it again
            d["friction_table"] = self.friction_table
            d["fixed"] = {k: v for k, v in d["fixed"].items() if k not in FROM_TABLE}
        return d

    def to_toml(self) -> str:
        """The scene as TOML text; :func:`scene_from_toml` reads it back to the same scene."""
        import tomli_w

        return tomli_w.dumps(self.to_dict())


@dataclass(frozen=True, eq=False)
class DesignScene(Scene):
    """A validated design (``kind = "design"``): an atlas in physical coordinates.

    ``axes`` and ``fixed`` hold the model's physical parameters
    (:attr:`~sprag_atlas.vocabulary.Model.physical`: m, k, k2, [kc,] L, theta, mu0, C_mu;
    their units in :data:`~sprag_atlas.vocabulary.PHYSICAL`); ``outputs`` are the atlas's
    (``growth_rate``, ``eigenvalues``, ...), which a design's file holds in SI units
    (:mod:`sprag_atlas.vocabulary.designs`).  The engine sweeps it as it sweeps a
    :class:`Scene`, each point mapped to the atlas's coordinates on the way
    (:mod:`sprag_atlas.models.dimensional`)."""

    name: str = "design"
    #: a measured friction curve (issue 27): its file (an absolute path), and its rows
    #: (sliding speeds [m/s], mu); mu0 and C_mu then come from it at the disc speed V
    friction_table: str = ""
    table: tuple = ()
    kind: ClassVar[str] = "design"


def _scene_dict_from_text(text: str, source: str) -> dict[str, Any]:
    """The table of a scene's TOML text, or InputError("scene", ...): not TOML, or
    nested deeper than :data:`~sprag_atlas.vocabulary.files.MAX_SCENE_DEPTH`."""
    depth = FILES.MAX_SCENE_DEPTH
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("scene", f"{source} is not valid TOML: {exc}") from None
    except RecursionError:  # arrays or inline tables nested hundreds deep
        raise InputError("scene", f"{source} nests tables or arrays deeper than {depth} levels") from None
    if _depth(table) > depth:
        raise InputError("scene", f"{source} nests tables or arrays deeper than {depth} levels")
    return table


def _depth(value: Any) -> int:
    """How deep tables and arrays nest in ``value`` (walked without recursion)."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        item, level = stack.pop()
        deepest = max(deepest, level)
        if isinstance(item, dict):
            stack.extend((v, level + 1) for v in item.values())
        elif isinstance(item, list):
            stack.extend((v, level + 1) for v in item)
    return deepest


def read_regular_file(path: str | Path, field_name: str, limit: int, what: str) -> bytes:
    """The bytes of an input file (a scene, a friction table), or one-line
    InputError(field_name, ...): a regular file (a FIFO or a device would block or
    never end: refused before any read) of at most ``limit`` bytes; ``what`` names
    what the file should be."""
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)  # (a FIFO: opened without waiting for a writer)
    except FileNotFoundError:
        raise InputError(field_name, f"no such file: {str(p)!r}") from None
    except OSError as exc:
        raise InputError(field_name, f"cannot read {str(p)!r}: {exc.strerror or exc}") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        if stat.S_ISDIR(mode):
            raise InputError(field_name, f"{str(p)!r} is a directory, not {what}")
        raise InputError(field_name, f"{str(p)!r} is not a regular file (a FIFO, device or socket): {what} "
                         "is read from a file")
    with os.fdopen(fd, "rb") as f:
        try:
            data = f.read(limit + 1)
        except OSError as exc:
            raise InputError(field_name, f"cannot read {str(p)!r}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise InputError(field_name, f"{str(p)!r} is larger than the {limit // 2**20} MiB {what} may have")
    return data


def read_scene_text(path: str | Path) -> str:
    """The text of a scene file, or InputError("scene", ...): a regular file of at most
    :data:`~sprag_atlas.vocabulary.files.MAX_SCENE_BYTES` (:func:`read_regular_file`),
    in UTF-8."""
    data = read_regular_file(path, "scene", FILES.MAX_SCENE_BYTES, "a scene file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError("scene", f"cannot read {str(path)!r}: {exc}") from None


def read_scene_file(path: str | Path) -> dict[str, Any]:
    """The raw table of a TOML scene file, or InputError("scene", ...)."""
    return _scene_dict_from_text(read_scene_text(path), repr(str(path)))


def _is_scalar_toml(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_text(key: str, value: Any) -> None:
    """A scene's free text (``name``, ``title``, ``description``) within its bound
    (:data:`~sprag_atlas.vocabulary.files.MAX_TEXT`), or InputError(key, ...)."""
    limit = FILES.MAX_TEXT.get(key)
    if limit is not None and isinstance(value, str) and len(value) > limit:
        raise InputError(key, f"is {len(value)} characters long; at most {limit}")


def _check_kind(raw: Mapping[str, Any], kind: str) -> None:
    """Refuse a file of the other kind, or a key of the other kind, naming the command."""
    declared = raw.get("kind", kind)
    if declared not in KINDS:
        raise InputError("kind", f"must be one of {', '.join(KINDS)}, got {_show(repr(declared))}")
    if declared != kind:
        raise InputError("scene", f"this is a {declared} scene (kind = {declared!r}): "
                                  f"run it with {_COMMAND[declared]}")
    allowed = _COMMON_KEYS + _KIND_KEYS[kind]
    for key in raw:
        if key in allowed:
            continue
        other = next((k for k, keys in _KIND_KEYS.items() if key in keys), None)
        article = "an" if other and other[0] in "aeiou" else "a"
        where = (f" ({key!r} belongs in {article} {other} scene: if this is one, run it with "
                 f"{_COMMAND[other]})" if other else "")
        raise InputError("scene", f"unknown key {key!r}{where}; allowed: {', '.join(allowed)}")


def scene_parts(raw: Mapping[str, Any], kind: str = "atlas",
                parameters: Sequence[str] = NAMES) -> dict[str, Any]:
    """Check the shape of a raw scene table of ``kind`` (its kind, keys, tables, the
    names under [axes] and [fixed] among ``parameters``: a design's are the physical
    ones); returns its parts (not yet validated)."""
    _check_kind(raw, kind)
    for key in ("name", "title", "description", "model"):
        if key in raw and not isinstance(raw[key], str):
            raise InputError(key, f"must be a string, got {_show(repr(raw[key]))}")
        check_text(key, raw.get(key))
    tables = {key: raw.get(key, {}) for key in ("axes", "fixed") + _KIND_KEYS[kind] if key not in _VALUE_KEYS}
    for key, table in tables.items():
        if not isinstance(table, dict):
            raise InputError(key, f"must be a table, got {_show(repr(table))}")
    axes, fixed = tables["axes"], tables["fixed"]
    for key, table in (("axes", axes), ("fixed", fixed)):
        for name in table:
            if name not in parameters:
                what = "axis" if key == "axes" else "parameter"
                raise InputError(key, f"unknown {what} {name!r}; allowed: {', '.join(parameters)}")
    for name, value in fixed.items():
        if not _is_scalar_toml(value):
            if not (isinstance(value, str) and parse(name, value).scalar):
                raise InputError(name, f"a fixed value must be one number, got {_show(repr(value))}")
    both = set(axes) & set(fixed)
    if both:
        name = sorted(both)[0]
        raise InputError(name, "given both as an axis and as a fixed value")
    parts = {key: raw.get(key) for key in ("name", "title", "description", "model", "outputs")}
    return parts | {key: dict(table) for key, table in tables.items()}


def build_scene(
    scene: str | Path | Mapping[str, Any] | Scene | None = None,
    *,
    model: str | None = None,
    outputs: str | Sequence[str] | None = None,
    name: str | None = None,
    title: str | None = None,
    outputs_field: str = "outputs",
    max_points: int | None = DEFAULT_MAX_POINTS,
    nonlinear: Mapping[str, Any] | None = None,
    ends_only: Sequence[str] = (),
    **params: Any,
) -> Scene:
    """A validated :class:`Scene` from a scene file (or table, or Scene) and overrides.

    ``params`` are parameter overrides by name (``eps``, ``theta``, ``mu0``, ``sigma``,
    ``beta``, ``gamma``); each is a string in the axis syntax, a number (fixes the
    parameter) or a sequence of numbers (sweeps it); ``None`` means "not given".
    ``outputs_field`` names the outputs in error messages (the CLI passes ``"vars"``).
    ``nonlinear``: keys of the ``[nonlinear]`` table replacing the scene's (refused
    when no nonlinear output is asked for: they would change nothing).
    ``max_points``: the largest grid allowed (default :data:`DEFAULT_MAX_POINTS`;
    None: no limit but numpy's). The grid's size is checked, in exact integers,
    before any axis is built.
    ``ends_only``: axes of which only the ends count (a traced axis of ``boundaries``
    or ``critical``: its ends, its scale and its spec as written; its resolution is the
    tracer's): a range is built as its two ends, and left out of the grid's size.
    Every bad input raises :class:`InputError` naming the field.
    """
    _check_max_points(max_points)
    parts = scene_parts(_raw_table(scene))
    mdl = check_model(model if model is not None else parts["model"] or "1d")
    axes, fixed = _entries(mdl, parts, params)
    if outputs is not None:
        outs = check_outputs(mdl, outputs, outputs_field)
    elif parts["outputs"] is not None:
        outs = check_outputs(mdl, parts["outputs"], "outputs")
    else:
        outs = DEFAULT_OUTPUTS[mdl]
    return _scene_of(Scene, mdl, parts, axes, fixed, outs, name=name, title=title, nonlinear=nonlinear,
                     max_points=max_points, outputs_field=outputs_field, ends_only=ends_only)


def _scene_of(cls, mdl: str, parts: Mapping[str, Any], axes: Mapping[str, tuple[Any, Values]],
              fixed: dict[str, float], outs: tuple[str, ...], *, name: str | None, title: str | None,
              nonlinear: Mapping[str, Any] | None, max_points: int | None, outputs_field: str,
              ends_only: Sequence[str] = (), **extra: Any):
    """The scene of class ``cls`` (:class:`Scene`, :class:`DesignScene`) from its checked
    parts: its name checked, its grid's size checked before its axes are built."""
    scene_name = name if name is not None else (parts["name"] or cls.name)
    check_text("name", scene_name)
    check_text("title", title)
    if not re.fullmatch(r"[A-Za-z0-9_.\-]+", scene_name):
        raise InputError("name", f"must be letters, digits, '_', '-' or '.', got {scene_name!r}")
    if nonlinear and not any(o in V.NONLINEAR_OUTPUTS for o in outs):
        # options that would change nothing: most likely a nonlinear output forgotten
        raise InputError("nonlinear", f"options of the nonlinear runs ({', '.join(map(str, nonlinear))}) "
                         f"but {outputs_field} has no nonlinear output: add one of "
                         f"{', '.join(V.NONLINEAR_OUTPUTS)}")
    _check_grid_size(mdl, outs, {nm: a for nm, a in axes.items() if nm not in ends_only}, max_points)
    arrays = {nm: _built(nm, spec, nm in ends_only) for nm, (_, spec) in axes.items()}
    runs = _nonlinear({**(parts.get("nonlinear") or {}), **(nonlinear or {})}, outs)
    if runs:  # the law is a friction table's (event-driven, not Stribeck) or Eq. 53's (no mu_static)
        V.check_law_runs(runs, bool(extra.get("table")))
    return cls(
        model=mdl, axes=arrays, fixed=fixed, outputs=outs, name=scene_name,
        title=title if title is not None else (parts["title"] or ""),
        description=parts["description"] or "",
        specs={nm: value.strip() if isinstance(value, str) else arrays[nm].tolist()
               for nm, (value, _) in axes.items()},
        nonlinear=runs,
        **extra,
    )


#: The physical parameters a design file may sweep or fix (V is for simulations, and for a
#: design with a friction table).
DESIGN_PARAMETERS: tuple[str, ...] = tuple(n for n in V.PHYSICAL if n != "V")
#: What a friction table gives a design at its disc speed V (issue 27; the vocabulary's).
FROM_TABLE: tuple[str, ...] = V.designs.FROM_TABLE


def build_design(
    scene: str | Path | Mapping[str, Any] | Scene | None = None,
    *,
    model: str | None = None,
    outputs: str | Sequence[str] | None = None,
    name: str | None = None,
    title: str | None = None,
    outputs_field: str = "vars",
    max_points: int | None = DEFAULT_MAX_POINTS,
    nonlinear: Mapping[str, Any] | None = None,
    ends_only: Sequence[str] = (),
    friction_table: str | Path | None = None,
    **params: Any,
) -> DesignScene:
    """A validated :class:`DesignScene` from a design file (or table, or scene) and overrides.

    As :func:`build_scene`, with the physical parameters (``m``, ``k``, ``k2``, ``kc``,
    ``L``, ``theta``, ``mu0``, ``C_mu``) for the atlas's: each in the axis syntax, a
    number fixes it, a list or range sweeps it (a new axis goes after the file's);
    ``None`` means "not given".  ``outputs`` are the atlas's (a design's file holds
    them in SI units); ``growth_rate_per_s``, ``frequency_hz`` and ``normal_force`` name
    the outputs they hold.  ``friction_table``: a CSV of sliding speed [m/s] and mu (else
    the file's key of that name, relative to the file): the design then gives the disc
    speed ``V`` (an axis like any other) instead of ``mu0`` and ``C_mu``, which come from
    the table at V (:class:`sprag_atlas.simulate.table.FrictionTable`).  Every bad input
    raises :class:`InputError` naming the field.
    """
    from .vocabulary import designs

    _check_max_points(max_points)
    raw = _raw_table(scene)
    path, table = _friction_table(scene, raw, friction_table)
    parts = scene_parts(raw, "design", parameters=DESIGN_PARAMETERS + (("V",) if table else ()))
    mdl = model if model is not None else parts["model"] or "1d"
    if mdl not in V.DESIGN_MODELS:
        raise InputError("model", f"a design is {' or '.join(V.DESIGN_MODELS)}, got {mdl!r}")
    axes, fixed = _design_entries(mdl, parts, params, bool(table))
    if table:  # every disc speed within the table, before anything is built or evaluated
        _check_speeds(table, path, axes, fixed)
        if "V" in fixed:  # one disc speed: the table's mu0 and C_mu there, as given values
            mu0, c_mu = table_operating_point(table, fixed["V"])
            fixed.update(mu0=float(mu0), C_mu=float(c_mu))
    given, where = (outputs, outputs_field) if outputs is not None else (parts["outputs"], "outputs")
    if given is None:
        outs = DEFAULT_OUTPUTS[mdl]  # the atlas's: a design is an atlas in physical units
    else:
        items = [p.strip() for p in given.split(",") if p.strip()] if isinstance(given, str) else given
        outs = check_outputs(mdl, [designs.OUTPUT_ALIASES.get(o, o) for o in items], where)
    design = _scene_of(DesignScene, mdl, parts, axes, fixed, outs, name=name, title=title, nonlinear=nonlinear,
                       max_points=max_points, outputs_field=outputs_field, ends_only=ends_only,
                       friction_table=path, table=table)
    return design


def _friction_table(scene, raw: Mapping[str, Any], given) -> tuple[str, tuple]:
    """(absolute path, (speeds, mu)) of a design's friction table -- the argument's
    (relative to the working folder) or the file's ``friction_table`` key (relative to
    the file) -- or ("", ())."""
    value = given if given is not None else raw.get("friction_table")
    if value is None or value == "":
        return "", ()
    if not isinstance(value, (str, Path)):
        raise InputError("friction_table", f"must be the path of a CSV file, got {_show(repr(value))}")
    path = Path(value).expanduser()
    if given is None and not path.is_absolute() and isinstance(scene, (str, Path)):
        path = Path(scene).parent / path
    path = path.resolve()
    speed, mu = read_friction_table(path)
    return str(path), (tuple(float(v) for v in speed), tuple(float(v) for v in mu))


def friction_table_of(scene) -> str:
    """The absolute path of a design file's (or table's) ``friction_table``, or ""."""
    if scene is None:
        return ""
    return _friction_table(scene, _raw_table(scene), None)[0]


def table_operating_point(table: tuple, V) -> tuple[np.ndarray, np.ndarray]:
    """(mu0, C_mu) at disc speeds ``V`` [m/s] of a friction table's rows ``table``
    ((speeds, mu)): the PCHIP interpolant mu(V) and its slope d mu/d V_rel at V (Eq. 9) --
    :class:`sprag_atlas.simulate.table.FrictionTable`'s, for V within the table; mu(V) <= 0
    is refused (steady sliding needs mu0 > 0)."""
    from scipy.interpolate import PchipInterpolator

    pchip = PchipInterpolator(np.asarray(table[0], np.float64), np.asarray(table[1], np.float64), extrapolate=False)
    v = np.asarray(V, np.float64)
    mu0 = pchip(v)
    if (mu0 <= 0).any():
        raise InputError("V", f"mu(V) = 0 at V = {float(v[mu0 <= 0].ravel()[0]):g} m/s in the friction table: "
                              "steady sliding needs mu0 > 0")
    return mu0, pchip.derivative()(v)


def _check_speeds(table: tuple, path: str, axes, fixed) -> None:
    """InputError("V", ...) for a disc speed outside the table's sliding speeds."""
    lo, hi = table[0][0], table[0][-1]
    values = np.atleast_1d(axes["V"][1].array()) if "V" in axes else np.atleast_1d(fixed["V"])
    bad = values[~((values >= lo) & (values <= hi))]
    if bad.size:
        raise InputError("V", f"the friction table {Path(path).name} covers {lo:g} ... {hi:g} m/s, "
                              f"got V = {float(bad[0]):g} m/s")


def _design_entries(mdl: str, parts: Mapping[str, Any], params: Mapping[str, Any], table: bool = False):
    """A design's axes (as written, parsed, not built) and fixed values (checked): the
    file's entries in file order, a flag replacing the file's value in its place.  With
    a friction table (``table``) the disc speed V takes the place of mu0 and C_mu."""
    entries = {n: (v, "axes") for n, v in parts["axes"].items()}
    entries.update({n: (v, "fixed") for n, v in parts["fixed"].items()})
    entries.update({n: (v, None) for n, v in params.items() if v is not None})
    required = V.MODELS[mdl].physical
    if table:
        for n in FROM_TABLE:
            if n in entries:
                raise InputError(n, f"the friction table gives mu0 and C_mu at the disc speed V: give V, not {n}")
        required = tuple(n for n in required if n not in FROM_TABLE) + ("V",)
    for n in required:
        if n not in entries:
            p = V.PHYSICAL[n]
            raise InputError(n, f"missing: a {mdl} design needs {', '.join(required)} ({n}: {p.long_name} "
                                f"[{p.units}])")
    if "V" in entries and not table:
        raise InputError("V", "is for --simulate, or the disc speed of a friction table (a design sweep is "
                              "linear: no V)")
    extra = [n for n in entries if n not in required and n not in V.MODELS[mdl].physical_damping]
    if extra:
        raise InputError(extra[0], f"not a parameter of the {mdl} design")
    axes: dict[str, tuple[Any, Values]] = {}
    fixed: dict[str, float] = {}
    for n, (value, where) in entries.items():
        spec = parse(n, value)
        if where == "axes" or (where is None and not spec.scalar):
            axes[n] = (value, spec)
        else:
            values = spec.array()
            check_values(n, values)
            fixed[n] = float(values[0])
    return axes, fixed


def _nonlinear(table: Mapping[str, Any] | None, outputs: tuple[str, ...]) -> dict[str, Any]:
    """The scene's ``[nonlinear]`` table checked (defaults filled in), where it has one or
    asks for a nonlinear output; else empty."""
    if not table and not any(o in V.NONLINEAR_OUTPUTS for o in outputs):
        return {}
    return V.check_nonlinear(dict(table or {}))


def _raw_table(scene: str | Path | Mapping[str, Any] | Scene | None) -> dict[str, Any]:
    """The raw table of what :func:`build_scene` was given: a file, a table, a Scene, nothing."""
    if isinstance(scene, Scene):
        return scene.to_dict()
    if isinstance(scene, Mapping):
        return dict(scene)
    return read_scene_file(scene) if scene is not None else {}


def check_distinct(name: str, arr: np.ndarray) -> np.ndarray:
    """``arr``, an axis's values, if no value appears twice (a map's cells, and a file's
    coordinates, are told apart by their values), else ``InputError(name, ...)``."""
    if arr.size > 1:
        rising, falling = arr[1:] >= arr[:-1], arr[1:] <= arr[:-1]
        # a range is ordered already (compared in place, with no sorted copy of a long axis)
        ordered = arr if rising.all() or falling.all() else np.sort(arr)
        same = np.flatnonzero(ordered[1:] == ordered[:-1])
        if same.size:
            raise InputError(name, f"the value {_fmt(float(ordered[same[0]]))} appears more than once; "
                             "an axis's values must all differ (a single value fixes the parameter)")
    return arr


def _built(name: str, spec: Values, ends_only: bool = False) -> np.ndarray:
    """An axis's values, built (its size was checked; of a range ``ends_only``, its two
    ends: every value between them is in range if they are), checked (:func:`check_distinct`
    too), read-only."""
    if ends_only and spec.kind in ("range", "log") and spec.size > 2:
        spec = Values(name, spec.kind, 2, start=spec.start, stop=spec.stop)
    arr = spec.array()
    check_values(name, arr)
    check_distinct(name, arr)
    arr.setflags(write=False)
    return arr


def _check_max_points(max_points: Any) -> None:
    if max_points is None:
        return
    if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)) or max_points < 1:
        raise InputError("max_points", f"must be an integer >= 1 (or None), got {_show(repr(max_points))}")


def _check_grid_size(
    model: str, outputs: tuple[str, ...], axes: Mapping[str, tuple[Any, Values]], max_points: int | None
) -> None:
    """Refuse a grid of more than ``max_points`` points (counted exactly, nothing built)."""
    shape = [spec.size for _, spec in axes.values()]
    n = math.prod(shape)
    if n <= HARD_MAX_POINTS and (max_points is None or n <= max_points):
        return
    dims = " x ".join(f"{nm} {spec.size}" for nm, (_, spec) in axes.items())
    if n > HARD_MAX_POINTS:
        raise InputError("max_points", f"the grid has {n} points ({dims}), {_UNINDEXABLE}")
    raise InputError(
        "max_points",
        f"the grid has {n} points ({dims}), more than --max-points {max_points}; "
        f"pass --max-points {n} to run it "
        f"({estimate(model, outputs, n).summary()})",
    )


def _entries(
    mdl: str, parts: Mapping[str, Any], params: Mapping[str, Any]
) -> tuple[dict[str, tuple[Any, Values]], dict[str, float]]:
    """The scene's axes (as written, and parsed but not built) in dimension order,
    and its fixed values (checked, defaults filled in), from the file's parts and the
    flags ``params``."""
    for key in params:
        if key not in NAMES:
            raise InputError(key, f"unknown parameter; allowed: {', '.join(NAMES)}")
    flags = {k: v for k, v in params.items() if v is not None}
    file_entries, order = _file_entries(parts, V.check_geometry(flags, required=False))
    axes: dict[str, tuple[Any, Values]] = {}
    fixed: dict[str, float] = {}
    for nm in order:
        if nm in flags:
            value = flags[nm]
            spec = parse(nm, value)
            as_axis = not spec.scalar
        elif nm in file_entries:
            kind, value = file_entries[nm]
            spec = parse(nm, value)
            as_axis = kind == "axis"
        else:
            continue
        V.check_parameter(mdl, nm)
        if as_axis:
            axes[nm] = (value, spec)
        else:
            values = spec.array()
            check_values(nm, values)
            fixed[nm] = float(values[0])
    V.check_geometry(set(axes) | set(fixed))
    for nm in V.MODELS[mdl].parameters:
        if nm not in axes and nm not in fixed:
            fixed[nm] = DEFAULTS[nm]
    if not axes:
        raise InputError("axes", "nothing is swept: give at least one axis as a list or a range")
    return axes, {nm: fixed[nm] for nm in NAMES if nm in fixed}  # fixed in the documented order


def _file_entries(parts: Mapping[str, Any], flag_geometry: str | None) -> tuple[dict[str, tuple[str, Any]], list]:
    """The file's entries (``("axis" | "fixed", value)`` by name) that the flags leave,
    and the order to visit every parameter in: the file's axes in file order (a geometry
    flag takes the place of the file's geometry axis), then the rest in PARAMETERS order."""
    file_entries = {nm: ("axis", v) for nm, v in parts["axes"].items()}
    file_entries.update({nm: ("fixed", v) for nm, v in parts["fixed"].items()})
    V.check_geometry(file_entries, required=False)
    if flag_geometry is not None:  # a geometry flag replaces the file's, whichever it was
        for nm in V.GEOMETRY:
            file_entries.pop(nm, None)
    order = []
    for nm in parts["axes"]:
        if nm in V.GEOMETRY and flag_geometry is not None:
            order.append(flag_geometry)
        elif nm in file_entries:
            order.append(nm)
    return file_entries, order + [nm for nm in NAMES if nm not in order]


# ---------------------------------------------------------------- simulation scenes
#: Most values a simulation scene's axis may have: each is a run of its own (Fig. 17 has 25).
MAX_AXIS_VALUES = 10_000


@dataclass(frozen=True)
class SimulationScene:
    """A scene of kind ``"simulation"``: the atlas point, the law options, the
    integrator options, each a read-only table (realised and run by :mod:`sprag_atlas.runs`).

    ``point`` holds the [fixed] table, ``axes`` at most one swept parameter for a set
    of runs (Fig. 17 sweeps eps) as written, in the atlas's axis syntax; ``law`` the
    [law] table (:data:`~sprag_atlas.vocabulary.LAW`), ``run`` the [simulate] table
    (:data:`~sprag_atlas.vocabulary.SIMULATE`); ``text`` the file's text.
    :meth:`with_overrides` gives the scene with flags on top.
    """

    name: str = "simulation"
    title: str = ""
    description: str = ""
    model: str = "1d"
    point: Mapping[str, Any] = field(default_factory=dict)
    axes: Mapping[str, Any] = field(default_factory=dict)
    law: Mapping[str, Any] = field(default_factory=dict)
    run: Mapping[str, Any] = field(default_factory=dict)
    text: str = ""
    #: the rows (speeds [m/s], mu) of the [law] table's friction_table (its absolute path), read and checked
    table: tuple = ()
    kind: ClassVar[str] = "simulation"

    def __post_init__(self) -> None:
        for table in ("point", "axes", "law", "run"):
            object.__setattr__(self, table, MappingProxyType(dict(getattr(self, table))))
        path = self.law.get("friction_table")
        if path and not self.table:  # a scene made in code names its table: read it here
            object.__setattr__(self, "table", _table_rows(path))

    def with_overrides(self, point: Mapping[str, Any] | None = None, law: Mapping[str, Any] | None = None,
                       run: Mapping[str, Any] | None = None, model: str | None = None) -> "SimulationScene":
        """The scene with ``point``/``law``/``run`` values on top (a parameter replaces the
        scene's value or its axis; eps replaces theta and vice versa) and ``model``."""
        point, axes, fixed = dict(point or {}), dict(self.axes), dict(self.point)
        for key in point:
            axes.pop(key, None)
            if key in V.GEOMETRY:
                for other in V.GEOMETRY:
                    if other != key:
                        fixed.pop(other, None)
                        axes.pop(other, None)
        law = {**self.law, **(law or {})}
        table = self.table if law.get("friction_table") == self.law.get("friction_table") else ()
        if law.get("friction_table"):
            law["friction_table"] = str(Path(law["friction_table"]).expanduser().resolve())
        return replace(self, model=model or self.model, point={**fixed, **point}, axes=axes, law=law,
                       run={**self.run, **(run or {})}, table=table)

    def stored_text(self) -> str:
        """The text a run's file keeps as its ``scene``: the file's own, or (made in code,
        or naming a friction table, whose path the file's text gives relative to itself)
        :meth:`to_toml`, which reads back from any folder."""
        return self.to_toml() if self.law.get("friction_table") or not self.text else self.text

    def to_toml(self) -> str:
        """The scene as TOML that :func:`load_simulation_scene` reads back to the same values
        (written with ``tomli_w``, so any string is escaped)."""
        import tomli_w

        data = {"name": self.name}
        data.update({key: value for key, value in (("title", self.title), ("description", self.description))
                     if value})
        data["model"] = self.model
        for table, values in (("fixed", self.point), ("axes", self.axes), ("law", self.law), ("simulate", self.run)):
            if values:
                data[table] = dict(values)
        return tomli_w.dumps(data)


def _table_rows(path) -> tuple:
    """(speeds, mu) of a friction table's file, as tuples of floats (read and checked)."""
    speed, mu = read_friction_table(path)
    return tuple(float(v) for v in speed), tuple(float(v) for v in mu)


def scene_kind(scene: Any, params: Mapping[str, Any] | None = None) -> str:
    """``"atlas"``, ``"design"`` or ``"simulation"``: a scene object's kind, a file's or a
    table's ``kind`` (checked when it is built), and without one an atlas -- or a design
    where ``params`` give physical parameters the atlas does not have (m, k, L, ...)."""
    if isinstance(scene, (Scene, SimulationScene)):
        return scene.kind
    raw = _raw_table(scene)
    if "kind" in raw:
        return str(raw["kind"])
    given = {k for k, v in (params or {}).items() if v is not None}
    return "design" if given & (set(V.PHYSICAL) - set(V.PARAMETERS)) else "atlas"


def parse_axis(name: str, value: Any) -> np.ndarray:
    """Values of a simulation scene's swept parameter, in the axis syntax
    (:func:`parse_values`), at most :data:`MAX_AXIS_VALUES` of them (counted before
    anything is built)."""
    spec = parse(name, value)
    if spec.size > MAX_AXIS_VALUES:
        raise InputError(name, f"a simulation scene's axis has at most {MAX_AXIS_VALUES} values (each is a run); "
                         f"got {spec.size} in {_show(repr(value))}")
    return spec.array()


def _run_value(table: str, key: str, value: Any) -> Any:
    """One value of a simulation scene's table, checked: an axis as written, the method
    a string, the limits counts (checked further by the integrator), everything else
    one finite number."""
    if table == "axes":
        parse_axis(key, value)
        return value
    if table == "simulate" and key == "method":
        return str(value)
    if table == "law" and key == "friction_table":
        if not isinstance(value, str) or not value:
            raise InputError(key, f"must be the path of a CSV file, got {_show(repr(value))}")
        return value
    if table == "simulate" and key in V.RUN_COUNT_KEYS:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(key, f"must be an integer >= 1, got {value!r}")
        return value
    return check_number(key, value)


def load_simulation_scene(path: str | Path) -> SimulationScene:
    """Read a scene of kind ``"simulation"`` (TOML; ``sweeps/fig15.toml`` is an example).

    The atlas scene's keys and tables ([fixed]: mu0, beta, sigma, eps or theta, gamma;
    optional [axes]: one swept parameter), and [law] (the friction law and the
    realisation's free choices) and [simulate] (method, rtol, t_end, perturbation,
    output_step, and the limits max_steps, max_samples).
    """
    p = Path(path)
    text = read_scene_text(p)
    parts = scene_parts(_scene_dict_from_text(text, repr(str(p))), "simulation")
    model = parts["model"] or "1d"
    if model not in V.RUN_MODELS:
        raise InputError("model", f"simulations take model {' or '.join(map(repr, V.RUN_MODELS))}, "
                                  f"got {model!r}")
    tables: dict[str, dict] = {}
    for table, allowed in (("fixed", PARAMETERS), ("axes", PARAMETERS), ("law", V.LAW_KEYS),
                           ("simulate", V.RUN_KEYS)):
        tables[table] = {}
        for key, value in parts[table].items():
            if key not in allowed:  # (the parameters' names were checked by scene_parts)
                raise InputError(table, f"unknown key {key!r}; allowed: {', '.join(allowed)}")
            tables[table][key] = _run_value(table, key, value)
    if len(tables["axes"]) > 1:
        raise InputError("axes", "a simulation scene sweeps at most one parameter")
    if "friction_table" in tables["law"]:  # relative to the scene's file
        tables["law"]["friction_table"] = str((p.parent / Path(tables["law"]["friction_table"]).expanduser()).resolve())
    return SimulationScene(text=text, name=parts["name"] or p.stem, title=parts["title"] or "",
                           description=parts["description"] or "", model=model, point=tables["fixed"],
                           axes=tables["axes"], law=tables["law"], run=tables["simulate"])


def load_scene(path: str | Path, max_points: int | None = DEFAULT_MAX_POINTS) -> Scene:
    """The validated scene of a TOML file (at most ``max_points`` grid points)."""
    return build_scene(path, max_points=max_points)


def scene_from_toml(text: str, max_points: int | None = DEFAULT_MAX_POINTS) -> Scene:
    """The validated scene of TOML text (for example a NetCDF file's ``scene`` attribute)."""
    return build_scene(_scene_dict_from_text(text, "the scene text"), max_points=max_points)


# ------------------------------------------------------------------ friction tables
#: A measured friction curve has at most this many rows (a tribometer's sweep has
#: tens to thousands), and its file at most this many bytes: reading stays bounded.
MAX_TABLE_ROWS = 100_000
MAX_TABLE_BYTES = 8 * 2**20
#: The columns of a friction table, in order.
TABLE_COLUMNS = ("sliding speed [m/s]", "mu")


def read_friction_table(path: str | Path, field_name: str = "friction_table") -> tuple[np.ndarray, np.ndarray]:
    """A measured friction curve from a CSV file: rows ``sliding speed [m/s], mu``, an
    optional header row (a first row that is not two numbers), ``#`` comments and blank
    lines skipped; checked by :func:`check_friction_table`.  Every error is one line
    naming the file's row (counted from 1 in the file)."""
    import csv

    p = Path(path)
    data = read_regular_file(p, field_name, MAX_TABLE_BYTES, "a friction table")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(field_name, f"{str(p)!r} is not UTF-8 text (a CSV of sliding speed [m/s], mu)") from None
    speed, mu = [], []
    for line_no, row in enumerate(csv.reader(text.splitlines()), start=1):
        cells = [c.strip() for c in row]
        if not any(cells) or cells[0].startswith("#"):
            continue
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if not speed and len(cells) == 2:
                continue  # the header
            raise InputError(field_name, f"{p.name} line {line_no}: expected two numbers (sliding speed [m/s], mu), "
                                         f"got {_show(','.join(cells))}") from None
        if len(values) != 2:
            raise InputError(field_name, f"{p.name} line {line_no}: expected 2 columns (sliding speed [m/s], mu), "
                                         f"got {len(values)}")
        if len(speed) == MAX_TABLE_ROWS:
            raise InputError(field_name, f"{p.name}: more than {MAX_TABLE_ROWS} rows")
        speed.append(values[0])
        mu.append(values[1])
    return check_friction_table(speed, mu, field_name)
