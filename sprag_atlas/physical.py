"""Designs in physical units: a block of a design (and scattered points) through the atlas's own models.

A design (``kind = "design"``, :class:`sprag_atlas.scenes.DesignScene`) gives the
physical parameters (m, k, k2, kc, L, theta, mu0, C_mu; their units in
:data:`sprag_atlas.vocabulary.PHYSICAL`), any of them swept, in the axis syntax of
scenes::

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

A design is an atlas in physical coordinates: the engine sweeps it block by block as it
sweeps any scene (:func:`sprag_atlas.engine.run`), and :func:`evaluate_design_block` is
its task.  Each block's points are mapped to the atlas's (theta, mu0, sigma, beta, gamma)
by the paper's definitions (:func:`sprag_atlas.models.dimensional.coordinate`); where
each of them varies along one of the block's dimensions at most (sigma = k2/k and
gamma = kc/k both along k, say) the block goes to the grid kernels as it is
(:func:`sprag_atlas.models.evaluate_mapped_into`), else point by point; the same exact
criteria either way.  Every output comes back in SI units
(:mod:`sprag_atlas.vocabulary.designs`: ``growth_rate_per_s`` [s-1], ``frequency_hz``
[Hz], ``normal_force`` [N], every mode's ``eig_real_per_s`` [s-1], ``eig_imag_hz``
[Hz] and ``eig_damping_ratio``, the nonlinear outputs in seconds and metres), with the
atlas coordinates of the points that vary (eps, sigma, beta, gamma, time_scale).
"""

from __future__ import annotations

import math

import numpy as np

from . import vocabulary as V
from .errors import InputError
from .scenes import FROM_TABLE, DesignScene
from .vocabulary import designs as VD

__all__ = ["evaluate_design_block", "evaluate_design_points", "check_design"]

#: A derived coordinate's range is checked over its own parameters' sub-grid, this many points at a time.
CHECK_POINTS = 2**20


def _values(axes, fixed) -> dict:
    """Every physical parameter on a block: a swept one along its own dimension (shaped to
    broadcast over the block), a fixed one as a number."""
    ndim = len(axes)
    out: dict = dict(fixed)
    for d, (name, values) in enumerate(axes):
        shape = [1] * ndim
        shape[d] = len(values)
        out[name] = np.asarray(values, dtype=np.float64).reshape(shape)
    return out


def _with_table(values: dict, table: tuple) -> dict:
    """The block's physical parameters with mu0 and C_mu from a friction table at the disc
    speeds V (shaped as V is: along its own dimension; issue 27), or as they were."""
    if not table or "mu0" in values or "V" not in values:
        return values
    from .scenes import table_operating_point

    mu0, c_mu = table_operating_point(table, values["V"])
    return {**values, "mu0": mu0, "C_mu": c_mu}


def _depends(names, table: tuple) -> tuple[str, ...]:
    """What a coordinate depends on among the block's axes: with a friction table, mu0 and
    C_mu come from V."""
    if not table:
        return tuple(names)
    return tuple("V" if n in FROM_TABLE else n for n in names)


def _atlas_names(model: str, given) -> tuple[str, ...]:
    """The atlas parameters a design's points map to: the geometry and the model's, and
    the damping ratio of each damper the design has (``given``: its physical parameters)."""
    mdl = V.MODELS[model]
    dampers = tuple(z for z in mdl.damping if all(p in given for p in VD.COORDINATES[z]))
    return ("theta",) + mdl.parameters + dampers


def _dims_of(names, axes) -> list[int]:
    """The block dimensions along which the physical parameters ``names`` vary."""
    swept = [n for n, _ in axes]
    return [swept.index(n) for n in names if n in swept]


def _atlas_params(model: str, axes, values, table: tuple = ()) -> tuple[dict, tuple[int, ...]]:
    """The atlas's parameters of a block, for :func:`~sprag_atlas.models.evaluate_mapped_into`,
    and the shape to evaluate on: each along its one dimension (or fixed) where it varies
    along one at most, else every one at every point of the flattened block."""
    shape = tuple(len(v) for _, v in axes)
    names = _atlas_names(model, values)
    dims = {n: _dims_of(_depends(VD.COORDINATES[n], table), axes) for n in names}
    coords = {n: np.asarray(_coordinate(n, values), dtype=np.float64) for n in names}
    if all(len(d) <= 1 for d in dims.values()):
        return {n: (coords[n].ravel(), dims[n][0] if dims[n] else None) for n in names}, shape
    n_points = math.prod(shape)
    return {n: (np.broadcast_to(coords[n], shape).ravel(), 0) for n in names}, (n_points,)


def _coordinate(name, values):
    from .models.dimensional import coordinate

    return coordinate(name, values)


def _si(res: dict, arrays, values, out, roots: bool) -> dict:
    """The block's arrays in a design's units (:data:`~sprag_atlas.vocabulary.designs.SI`),
    into ``out``'s arrays of those names where they fit."""
    from .models.dimensional import to_si

    per_root = {n: (v[..., None] if isinstance(v, np.ndarray) else v) for n, v in values.items()} if roots else {}
    got = {}
    for name in arrays:
        if name == "eig_damping_ratio":
            with np.errstate(invalid="ignore"):
                got[name] = np.negative(res["eig_real"]) / np.hypot(res["eig_real"], res["eig_imag"]) + 0.0
        elif name == "cycle_frequency":  # the cycle's frequency in Hz, from its period (issue 28)
            got[VD.SI[name].name] = to_si(VD.SI[name].scale, res["cycle_period"], values)
        elif name in VD.SI:
            si = VD.SI[name]
            x = res[name]
            buf = out.get(si.name) if out is not None else None
            fits = buf is not None and buf.shape == x.shape and buf.dtype == np.float64 and buf.flags.writeable
            got[si.name] = to_si(si.scale, x, per_root if V.ARRAYS[name].per_root else values,
                                 out=buf if fits else None)
        else:
            got[name] = res[name]
    return got


def evaluate_design_block(model: str, axes: list[tuple[str, np.ndarray]], fixed: dict[str, float],
                          outputs: tuple[str, ...], dtype: str, out: dict | None = None,
                          nonlinear: dict | None = None, table: tuple = ()) -> dict[str, np.ndarray]:
    """One task of a design's sweep: the model on one block (``axes``: the block's physical
    sub-axes, ``fixed``: the other physical parameters; checked by :func:`check_design`),
    every output in SI units, and the atlas coordinates that vary over the block.
    ``out``: a written block's arrays, overwritten where they fit (as the engine's blocks).
    ``table``: a friction table's rows (speeds [m/s], mu): mu0 and C_mu from it at V."""
    from .models import as_stored, evaluate_mapped_into

    values = _with_table(_values(axes, fixed), table)
    shape = tuple(len(v) for _, v in axes)
    params, grid = _atlas_params(model, axes, values, table)
    linear = [o for o in outputs if o not in V.NONLINEAR_OUTPUTS]
    res = evaluate_mapped_into(out, model, grid, params, linear or ("regime",), np.float64, checked=True)
    res = {k: v.reshape(shape + v.shape[len(grid):]) for k, v in res.items()}
    if len(linear) < len(outputs):
        from .simulate.grid import evaluate_nonlinear_points

        points = {n: _flat_param(p, grid, shape) for n, p in params.items()}
        res.update(evaluate_nonlinear_points(shape, points, [o for o in outputs if o in V.NONLINEAR_OUTPUTS],
                                             nonlinear, model=model, table=_table_runs(table, values, shape)))
    arrays = V.arrays_for(outputs, design=True)
    got = _si(res, arrays, values, out, any(V.ARRAYS[a].per_root for a in arrays))
    got = {k: v if v.dtype == np.int8 else as_stored(v, np.dtype(dtype)) for k, v in got.items()}
    for name in VD.derived_names(set(values)):
        if _dims_of(_depends(VD.DERIVED[name].depends, table), axes):
            got[name] = np.broadcast_to(np.asarray(_coordinate(name, values), np.float64), shape)
    return {**res, **got}


def _table_runs(table: tuple, values: dict, shape):
    """A friction table as the law of the block's nonlinear runs (issue 27; None without
    one): the curve as measured, and at each point (C order) the disc speed V [m/s] and
    the velocity unit L/sqrt(m k2) [m/s] of the dimensionless Eq. 13
    (:class:`sprag_atlas.simulate.grid.TableRuns`)."""
    if not table:
        return None
    from .simulate.grid import TableRuns
    from .simulate.table import FrictionTable, TableLaw

    def flat(x):
        return np.broadcast_to(np.asarray(x, np.float64), shape).ravel()

    unit = flat(values["L"]) / np.sqrt(flat(values["m"]) * flat(values["k2"]))
    return TableRuns(TableLaw(FrictionTable(*table)), flat(values["V"]), unit)


def _flat_param(param, grid, shape) -> np.ndarray:
    """An atlas parameter of :func:`_atlas_params` at every point of the block (C order)."""
    values, dim = param
    if grid != shape:  # already one value a point
        return np.asarray(values, np.float64)
    if dim is None:
        return np.full(math.prod(shape), float(np.asarray(values).ravel()[0]))
    view = [1] * len(shape)
    view[dim] = len(values)
    return np.broadcast_to(np.asarray(values, np.float64).reshape(view), shape).ravel()


def evaluate_design_points(model: str, outputs, table: tuple = (), **physical) -> dict[str, np.ndarray]:
    """A design's ``outputs`` (atlas names; their arrays returned in SI units, by their
    design names) where the physical parameters ``physical`` (arrays that broadcast, or
    numbers) meet: the scattered points of ``boundaries``, ``critical`` and
    ``info --intervals`` on a design."""
    from .models import evaluate_points
    from .models.dimensional import coordinate

    values = _with_table({n: np.asarray(v, np.float64) for n, v in physical.items()}, table)
    shape = np.broadcast_shapes(*(np.shape(physical[n]) for n in physical))
    atlas = {n: coordinate(n, values) for n in _atlas_names(model, values)}
    res = evaluate_points(model, tuple(outputs), **atlas)
    arrays = V.arrays_for(outputs, design=True)
    got = _si(res, arrays, values, None, any(V.ARRAYS[a].per_root for a in arrays))
    return {k: np.broadcast_to(v, shape + np.shape(v)[len(shape):]) for k, v in got.items()}


def check_design(scene: DesignScene) -> None:
    """InputError before any block runs if an atlas coordinate of the design's points
    leaves the atlas's supported range (checked over the physical parameters it comes
    from, :data:`CHECK_POINTS` of their sub-grid at a time), naming it and where it comes from."""
    from .models.dimensional import coordinate

    table = getattr(scene, "table", ())
    for name in _atlas_names(scene.model, set(scene.axes) | set(scene.fixed)):
        depends = _depends(VD.COORDINATES[name], table)
        sub = {n: scene.axes[n] for n in scene.axes if n in depends}
        fixed = {n: scene.fixed[n] for n in depends if n in scene.fixed}
        shape = tuple(len(v) for v in sub.values())
        for start in range(0, math.prod(shape), CHECK_POINTS):
            flat = np.arange(start, min(start + CHECK_POINTS, math.prod(shape)))
            index = np.unravel_index(flat, shape) if shape else ()
            values = _with_table({**fixed, **{n: v[i] for (n, v), i in zip(sub.items(), index)}}, table)
            try:
                V.check_values(name, np.asarray(coordinate(name, values), np.float64))
            except InputError as exc:
                derived = VD.DERIVED[name].long_name if name in VD.DERIVED else name
                raise InputError(exc.field, f"{exc.message} (derived from the design: {derived})") from None
