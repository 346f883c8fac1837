"""Designs in physical units: a scene of kind ``"design"``, swept point by point (issue 12, part 2).

A design gives the physical parameters of :mod:`sprag_atlas.models.dimensional` (m, k,
k2, kc, L, theta, mu0, C_mu), any of them swept, in the axis syntax of scenes::

    kind = "design"
    name = "pad"
    model = "2d"
    [axes]
    theta = "10:170:81"          # degree
    k = "log:1e4:1e6:41"         # N/m
    [fixed]
    m = 0.5                      # kg
    k2 = 2e5                     # N/m
    kc = 4e5                     # N/m
    L = 1000                     # N
    mu0 = 0.5
    C_mu = -0.01                 # s/m

Each grid point is mapped to (theta, mu0, sigma, beta, gamma) by the paper's
definitions (:func:`~sprag_atlas.models.dimensional.atlas_coordinates`) and evaluated
by the atlas's own models (:func:`sprag_atlas.models.evaluate_points`: the same exact
criteria); the outputs come back in SI units: ``regime``, ``growth_rate_per_s``
[s-1], ``frequency_hz`` [Hz] and ``normal_force`` [N].  The file (:func:`write_design`)
has one dimension per swept physical parameter, the fixed ones as 0-d coordinates, and
the derived atlas coordinates (eps, sigma, beta, gamma, time_scale) as auxiliary
coordinates, so ``plot`` and ``info`` read it as any atlas.  Dimensionless scenes are
unchanged: this is a kind of its own.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError
from .vocabulary import files as FILES
from .models import dimensional as D
from .models.regimes import FLAG_MEANINGS, FLAG_VALUES
from .scenes import check_distinct, parse, read_scene_file, scene_parts

KIND = "design"
MODELS = ("1d", "2d")
#: the physical parameters each model needs
REQUIRED = FILES.DESIGN_REQUIRED
#: outputs of a design: (units, long_name), and the atlas coordinates each point maps to
#: (auxiliary coordinates): the design file's schema (:mod:`sprag_atlas.vocabulary.files`)
OUTPUTS: dict[str, tuple[str | None, str]] = FILES.DESIGN_OUTPUTS
DERIVED: dict[str, tuple[str, str]] = FILES.DESIGN_DERIVED
#: largest design grid (every point's coordinates and outputs are held in memory)
DEFAULT_MAX_POINTS = 4_000_000


@dataclass(frozen=True)
class Design:
    """A validated design: model, swept physical parameters (in order), fixed ones, outputs."""

    model: str
    axes: dict[str, np.ndarray]
    fixed: dict[str, float]
    outputs: tuple[str, ...]
    name: str = "design"
    title: str = ""

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(self.axes)

    @property
    def n_points(self) -> int:
        return math.prod(len(v) for v in self.axes.values())

    def to_toml(self) -> str:
        import tomli_w

        d = {"kind": KIND, "name": self.name, "model": self.model, "outputs": list(self.outputs),
             "axes": {n: [float(x) for x in v] for n, v in self.axes.items()},
             "fixed": {n: float(v) for n, v in self.fixed.items()}}
        if self.title:
            d["title"] = self.title
        return tomli_w.dumps(d)


def _raw(scene) -> dict[str, Any]:
    """The raw table of a design file (or table), checked as every scene is
    (:func:`sprag_atlas.scenes.scene_parts`: kind, keys, tables), with the physical
    parameters as the names allowed under [axes] and [fixed] (V is for simulations)."""
    raw = dict(scene) if isinstance(scene, Mapping) else (read_scene_file(scene) if scene is not None else {})
    scene_parts(raw, KIND, parameters=tuple(n for n in D.PARAMETERS if n != "V"))
    return raw


def _outputs(value) -> tuple[str, ...]:
    if value is None:
        return tuple(OUTPUTS)
    items = [s.strip() for s in value.split(",")] if isinstance(value, str) else list(value)
    for item in items:
        if item not in OUTPUTS:
            raise InputError("vars", f"unknown design output {item!r}; allowed: {', '.join(OUTPUTS)}")
    return tuple(o for o in OUTPUTS if o in items)


def build_design(scene=None, *, model: str | None = None, outputs=None, name: str | None = None,
                 max_points: int = DEFAULT_MAX_POINTS, **params) -> Design:
    """A validated :class:`Design` from a design file (or table) and flag overrides.

    ``params`` by physical name (``m``, ``k``, ``k2``, ``kc``, ``L``, ``theta``, ``mu0``,
    ``C_mu``) in the axis syntax: a number fixes the parameter, a list or range sweeps it
    (a new axis goes after the file's); None means not given.  Every bad input is
    InputError naming the field; the grid's size is checked before anything is built.
    """
    raw = _raw(scene)
    mdl = model or raw.get("model") or "1d"
    if mdl not in MODELS:
        raise InputError("model", f"a design is 1d or 2d, got {mdl!r}")
    specs = {n: (v, "axes") for n, v in raw.get("axes", {}).items()}
    specs.update({n: (v, "fixed") for n, v in raw.get("fixed", {}).items()})
    for n, v in params.items():
        if v is not None:
            specs[n] = (v, None)
    for n in REQUIRED[mdl]:
        if n not in specs:
            raise InputError(n, f"missing: a {mdl} design needs {', '.join(REQUIRED[mdl])} "
                                f"({n}: {D.PARAMETERS[n].long_name} [{D.PARAMETERS[n].units}])")
    extra = [n for n in specs if n not in REQUIRED[mdl]]
    if extra:
        raise InputError(extra[0], f"not a parameter of the {mdl} design")
    parsed = {n: (parse(n, v), where) for n, (v, where) in specs.items()}
    swept = [n for n, (p, where) in parsed.items() if where == "axes" or (where is None and not p.scalar)]
    size = math.prod(parsed[n][0].size for n in swept)
    if size > max_points:
        raise InputError("max_points", f"the design has {size} points, more than max_points {max_points}")
    axes = {n: check_distinct(n, D.check(n, parsed[n][0].array())) for n in swept}
    fixed = {n: float(D.check(n, p.array())[0]) for n, (p, _) in parsed.items() if n not in axes}
    return Design(mdl, axes, fixed, _outputs(outputs), name or raw.get("name") or "design", raw.get("title", ""))


def physical_grid(design: Design) -> dict[str, np.ndarray]:
    """Every physical parameter over the design's grid (swept ones along their axes)."""
    grids = np.meshgrid(*design.axes.values(), indexing="ij") if design.axes else []
    shape = grids[0].shape if grids else ()
    values = dict(zip(design.dims, grids))
    values.update({n: np.full(shape, v) for n, v in design.fixed.items()})
    return values


def evaluate_design(design: Design) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """(outputs in SI units, atlas coordinates) over the design's grid."""
    from .models import evaluate_points

    grid = physical_grid(design)
    c = D.atlas_coordinates(**{n: grid[n] for n in REQUIRED[design.model]})
    atlas = {n: c[n] for n in ("theta", "mu0", "sigma", "beta") + (("gamma",) if design.model == "2d" else ())}
    try:
        res = evaluate_points(design.model, ("regime", "growth_rate", "frequency", "normal_force_ratio"), **atlas)
    except InputError as exc:  # a derived coordinate outside the atlas's supported range
        derived = DERIVED.get(exc.field, ("", exc.field))[1]
        raise InputError(exc.field, f"{exc.message} (derived from the design: {derived})") from None
    out = {
        "regime": res["regime"],
        "growth_rate_per_s": D.growth_rate_per_s(res["growth_rate"], c["time_scale"]),
        "frequency_hz": D.frequency_hz(res["frequency"], c["time_scale"]),
        "normal_force": D.normal_force(res["normal_force_ratio"], grid["L"]),
    }
    return {n: out[n] for n in design.outputs}, c


def _coordinate(dims, values, units, long_name):
    import xarray as xr

    v = np.asarray(values, dtype=np.float64)
    if v.ndim and np.all(v == v.flat[0]):  # the same at every point: one value
        v, dims = v.flat[0], ()
    var = xr.Variable(dims, v, {"units": units, "long_name": long_name})
    var.encoding["_FillValue"] = None
    return var


def design_dataset(design: Design, history: str | None = None):
    """The design's outputs and coordinates as an :class:`xarray.Dataset` (CF-1.10)."""
    import xarray as xr

    from . import __version__
    from .store import CONVENTIONS, history_line

    outputs, c = evaluate_design(design)
    dims = design.dims
    coords = {n: _coordinate((n,), v, D.PARAMETERS[n].units, D.PARAMETERS[n].long_name) for n, v in design.axes.items()}
    coords.update({n: _coordinate((), v, D.PARAMETERS[n].units, D.PARAMETERS[n].long_name) for n, v in design.fixed.items()})
    for n, (units, long_name) in DERIVED.items():
        if n in c:
            coords[n] = _coordinate(dims, c[n], units, long_name)
    data = {}
    for n, v in outputs.items():
        units, long_name = OUTPUTS[n]
        attrs = {"long_name": long_name}
        if n == "regime":
            attrs.update(flag_values=FLAG_VALUES, flag_meanings=FLAG_MEANINGS)
        else:
            attrs["units"] = units
        data[n] = xr.Variable(dims, v, attrs)
        if n == "regime":
            data[n].encoding["_FillValue"] = None
    attrs = {
        "Conventions": CONVENTIONS,
        "title": design.title or f"sprag-atlas {design.model} design"
                                 + ("" if design.name == "design" else f" {design.name}"),
        "source": f"sprag-atlas {__version__}",
        "history": history or history_line(),
        "scene": design.to_toml(),
        "model": design.model,
        "method": "a dimensional design mapped point by point to the atlas's coordinates (Eqs. 12, 14, 33, 34; "
                  "tau = t sqrt(k2/m)) and evaluated by the atlas's exact criteria",
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_design(design: Design, path, *, overwrite: bool = False, history: str | None = None) -> Path:
    """Evaluate ``design`` and write it to ``path`` atomically (:mod:`sprag_atlas.outputs`)."""
    from .outputs import atomic_output
    from .store import check_netcdf_target

    target = check_netcdf_target(path, overwrite)
    ds = design_dataset(design, history)
    encoding = {n: {"zlib": True, "complevel": 1} for n in ds.data_vars}
    with atomic_output(target, overwrite) as tmp:
        ds.to_netcdf(tmp, format="NETCDF4", engine="netcdf4", encoding=encoding)
    return target
