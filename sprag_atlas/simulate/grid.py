"""The nonlinear atlas: one nonlinear run a grid point, for the sweep engine's blocks.

:func:`evaluate_nonlinear` is what :func:`sprag_atlas.engine.evaluate_block` calls for
the outputs of :data:`sprag_atlas.vocabulary.NONLINEAR_OUTPUTS`, for the 1-DOF and the
2-DOF model (:func:`sprag_atlas.vocabulary.nonlinear_outputs` says which each gives):
it realises every point of a block as ``sprag-atlas simulate`` does (:func:`.realise.realise` for Eq. 53,
:func:`.laws.realise_stribeck` for the Stribeck-type law), runs the batched integrator
(:mod:`.batch`) and, only if ``coexistence`` or ``basin_fraction`` is asked for, the
ladder of large disturbances (:mod:`.coexistence`).

The realisation is vectorised.  With the levels of the law left free (the only way a
scene can give it), realise() fixes the law's shape and the belt speed V by the sign
of beta alone and scales the levels by mu0 (mu(V) = mu0 is linear in them): so the
law, V and C_mu = d mu/d w at V are taken, once per sign of beta, from one realise()
call, scaled by mu0, and the rest is Eqs. 11-14 (2-DOF: 26-27, 34) in closed form
(m = 1 kg, k2 = 1 N/m: t is tau; L = beta/C_mu, or 1 N at beta = 0); the dampers are
c = 2 zeta.  ``tests/test_grid.py``
checks every row against realise() point by point.

A point without steady sliding (Case I, 1 + eps delta <= 0) gets the response
``no_steady_sliding``; a point the law cannot realise (no branch of the sign of beta),
``no_realisation``; their other outputs are NaN (``coexistence`` 0).  A law the whole
scene cannot realise is an InputError before any block runs (:func:`check_realisable`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sprag_atlas import vocabulary as V
from sprag_atlas.errors import InputError
from sprag_atlas.models.geometry import trig_from_theta
from sprag_atlas.simulate import _batch_kernels as K
from sprag_atlas.simulate.batch import (
    BatchOptions,
    _law_row,
    linear_scales_2d,
    run_rows,
    small_perturbation_starts,
    table_columns,
)
from sprag_atlas.simulate.coexistence import coexistence_rows
from sprag_atlas.simulate.laws import realise_stribeck
from sprag_atlas.simulate.realise import DEFAULT_ZETA_X, DEFAULT_ZETA_Y, realise
from sprag_atlas.simulate.settle import UnsettledTally

_COEXISTENCE_OUTPUTS = V.LADDER_OUTPUTS
#: the representative point whose realisation gives a branch's law (any point with steady sliding)
_PROBE = {"mu0": 1.0, "sigma": 1.0, "eps": 0.5}


@dataclass(frozen=True)
class _Branch:
    """The law of one sign of beta at mu0 = 1: its kernel row entries, V and C_mu."""

    law_row: tuple[float, ...]  # (mu_s, mu_k, rate, viscous, alpha, band) at mu0 = 1
    belt_speed: float
    slope: float  # C_mu at mu0 = 1 [s/m]


@dataclass(frozen=True)
class TableRuns:
    """A measured friction curve as the law of a design's nonlinear runs (issue 27).

    Each point runs in the atlas's units, m = 1 kg and k2 = 1 N/m (t is tau), with the
    pre-load L [N] equal in number to the design point's velocity unit L/sqrt(m k2) of
    the dimensionless Eq. 13 [m/s] (``velocity_unit``): the run's unit is then the
    design's, so its sliding speeds are the design's in m/s, its belt speed is the
    design's V, and the law is the table's curve as measured (``law``: a
    :class:`.table.TableLaw` of scale 1, mu_s its value at w -> 0); C_mu = mu'(V) and
    beta = C_mu L (Eq. 14) are the design's.  Periods come back in tau and amplitudes in
    L/k2, as every nonlinear output (the design converts them to SI).
    """

    law: object  # a TableLaw
    belt_speed: np.ndarray  # V [m/s] at each point
    velocity_unit: np.ndarray  # L/sqrt(m k2) [m/s] at each point

    def columns(self, n: int) -> np.ndarray:
        """The kernel rows' friction-table columns of ``n`` points (the same at every point)."""
        block = table_columns(self.law)
        return np.broadcast_to(block, (n, block.size))


def _realiser(options: dict):
    """The scene's realise(): Eq. 53 (the simulation scenes' [law] choices) or the Stribeck law."""
    if options["law"] == "stribeck":
        return lambda **pt: realise_stribeck(alpha=options["alpha"], kinetic_ratio=options["kinetic_ratio"],
                                             stribeck_speed=options["stribeck_speed"],
                                             viscous_ratio=options["viscous_ratio"], **pt)
    return lambda **pt: realise(alpha=options["alpha"], decay_rate=options["decay_rate"],
                                kinetic_ratio=options["kinetic_ratio"], **pt)


def branches(options: dict) -> dict[float, _Branch | str]:
    """The law of each sign of beta (-1, 0, 1) at mu0 = 1, or why there is none."""
    out: dict[float, _Branch | str] = {}
    make = _realiser(options)
    for sign in (-1.0, 0.0, 1.0):
        try:
            real = make(beta=sign * 0.1, **_PROBE)
        except InputError as exc:
            out[sign] = f"{exc.field}: {exc.message}"
            continue
        row = _law_row(real.law)
        out[sign] = _Branch((row[0], row[1], row[2], row[3], row[4], row[5]), real.belt_speed, real.friction_slope)
    return out


def check_realisable(nonlinear: dict | None, betas) -> None:
    """InputError if the law realises no point of a scene whose beta takes ``betas``
    (a whole-scene failure: the realisation depends on the point only through the sign
    of beta); a law that realises some of them leaves the others to the flag
    ``no_realisation``."""
    options = V.check_nonlinear(nonlinear)
    found = branches(options)
    signs = sorted({float(np.sign(b)) for b in np.asarray(betas, float).ravel()})
    if signs and all(isinstance(found[s], str) for s in signs):
        where = " and ".join({-1.0: "< 0", 0.0: "= 0", 1.0: "> 0"}[s] for s in signs)
        raise InputError("nonlinear", f"the {options['law']} law realises no point of the scene "
                                      f"(beta {where}): {found[signs[0]]}")


def _trig(kind: str, geometry: np.ndarray, mu0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos, sin of theta in [0, 180) deg, as :func:`.realise._geometry`."""
    if kind == "eps":
        h = np.hypot(mu0, 1.0 - geometry)
        c, s = mu0 / h, (1.0 - geometry) / h
    else:
        cs = np.array([trig_from_theta(float(t)) for t in geometry.ravel()]).reshape(geometry.shape + (2,))
        c, s = cs[..., 0], cs[..., 1]
    flip = s < 0.0
    return np.where(flip, -c, c), np.where(flip, -s, s)


def realise_rows(kind: str, geometry, mu0, sigma, beta, options: dict, t_end: float,
                 zeta_x=DEFAULT_ZETA_X, *, gamma=None, zeta_y=DEFAULT_ZETA_Y, table: TableRuns | None = None):
    """Kernel parameter rows of 1-D arrays of points, and a response code for each point
    that cannot be run (-1 where it can): ``(rows, code)``.  ``gamma`` (kc/k, Eq. 34)
    given: 2-DOF rows (Eqs. 24-27).  ``zeta_x``, ``zeta_y`` (numbers or arrays like the
    others): the dampers, c = 2 zeta sqrt(m k2) (zeta_y: 2-DOF).  ``table``: a friction
    table's law, V and L at each point (:class:`TableRuns`; its columns go beside the
    rows, :meth:`TableRuns.columns`) in place of the law of ``options``."""
    geometry, mu0, sigma, beta = (np.asarray(a, dtype=float).ravel() for a in (geometry, mu0, sigma, beta))
    n = geometry.size
    two_dof = gamma is not None
    rows = np.zeros((n, K.N_PARAMS_2D if two_dof else K.N_PARAMS))
    code = np.full(n, -1, dtype=np.int8)
    c, s = _trig(kind, geometry, mu0)
    k = 1.0 / sigma  # k = k2/sigma with k2 = 1 N/m (Eq. 33)
    eps_cos2 = c * c - mu0 * (s * c)
    if two_dof:
        gamma = np.broadcast_to(np.asarray(gamma, dtype=float).ravel(), (n,))
        code[sigma + eps_cos2 + sigma * (s * s) / gamma <= 0.0] = _NO_STEADY  # Case I_2D (Eq. 35)
    else:
        code[sigma + eps_cos2 <= 0.0] = _NO_STEADY  # Case I (Eq. 16)
    c_mu = _law_columns(rows, code, mu0, beta, options) if table is None else _table_columns(rows, table)
    rows[:, K.P_MASS] = 1.0
    rows[:, K.P_K] = k * (c * c) + 1.0
    rows[:, K.P_P] = k * (s * c)
    rows[:, K.P_CX] = 2.0 * np.broadcast_to(np.asarray(zeta_x, dtype=float), (n,))  # sqrt(m k2) = 1
    if two_dof:
        _steady_sliding_2d(rows, code, k, s, mu0, gamma, zeta_y)
        rows[:, K.P_TIME_SCALE] = 1.0
        linear_scales_2d(rows, mu0, c_mu, code < 0)
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            rows[:, K.P_X0] = mu0 * rows[:, K.P_L] / (k * eps_cos2 + 1.0)  # Eq. 11
        rows[:, K.P_STABLE] = c_mu
        _linear_scales(rows, mu0, code)
    rows[:, K.P_TIME_SCALE] = 1.0
    rows[:, K.P_T_STOP] = t_end
    return rows, code


_NO_STEADY = V.RESPONSE_FLAGS.index("no_steady_sliding")


def _law_columns(rows, code, mu0, beta, options) -> np.ndarray:
    """The law, V and L = beta/C_mu (Eq. 14) of every point, by the sign of its beta
    (points without a realisation flagged in ``code``); returns C_mu at each point."""
    sign = np.sign(beta)
    c_mu_all = np.zeros(beta.size)
    for value, branch in branches(options).items():
        here = sign == value
        if isinstance(branch, str):
            code[here & (code < 0)] = V.RESPONSE_FLAGS.index("no_realisation")
            continue
        c_mu = mu0[here] * branch.slope
        preload = np.where(beta[here] != 0.0, beta[here] / np.where(c_mu != 0.0, c_mu, 1.0), 1.0)  # Eq. 14
        rows[here, K.P_L] = preload
        rows[here, K.P_V] = branch.belt_speed
        law = np.array(branch.law_row)
        rows[here, K.P_MU_S:K.P_TIME_SCALE] = law
        rows[here, K.P_MU_S] *= mu0[here]
        rows[here, K.P_MU_K] *= mu0[here]
        rows[here, K.P_VISCOUS] *= mu0[here]
        c_mu_all[here] = c_mu
    return c_mu_all


def _table_columns(rows, table: TableRuns) -> np.ndarray:
    """A friction table's law (its stiction mu_s; the cubics are its own columns), V and
    L = L/sqrt(m k2) of the design's points (:class:`TableRuns`); returns C_mu = mu'(V)."""
    rows[:, K.P_L] = table.velocity_unit
    rows[:, K.P_V] = table.belt_speed
    rows[:, K.P_MU_S:K.P_TIME_SCALE] = _law_row(table.law)
    return np.asarray(table.law.slope(table.belt_speed), dtype=float)


def _steady_sliding_2d(rows, code, k, s, mu0, gamma, zeta_y) -> None:
    """Q, kc, c_y and steady sliding (x0, y0) of Eqs. 24-25 at rest,
    [[K, P + mu0 kc], [P, Q]] [x0, y0] = [0, -L] (Eqs. 26-27), solved as
    :func:`.realise.realise` solves it (batched LAPACK: the same bits a point)."""
    kc = gamma * k  # Eq. 34
    rows[:, K.P_KC] = kc
    rows[:, K.P_Q] = k * (s * s) + kc
    rows[:, K.P_CY] = 2.0 * np.broadcast_to(np.asarray(zeta_y, dtype=float), (rows.shape[0],))
    ok = code < 0
    a = np.empty((int(ok.sum()), 2, 2))
    a[:, 0, 0] = rows[ok, K.P_K]
    a[:, 0, 1] = rows[ok, K.P_P] + mu0[ok] * kc[ok]
    a[:, 1, 0] = rows[ok, K.P_P]
    a[:, 1, 1] = rows[ok, K.P_Q]
    b = np.zeros((a.shape[0], 2, 1))
    b[:, 1, 0] = -rows[ok, K.P_L]
    if a.shape[0]:
        z = np.linalg.solve(a, b)[:, :, 0]
        rows[ok, K.P_X0], rows[ok, K.P_Y0] = z[:, 0], z[:, 1]
    code[ok & ~(-kc * rows[:, K.P_Y0] > 0.0)] = _NO_STEADY  # N0 <= 0 (rounding at the edge)


def _linear_scales(rows: np.ndarray, mu0: np.ndarray, code: np.ndarray) -> None:
    """Max step and linear stability from the Jacobian of Eq. 5 at steady sliding (as
    :func:`.batch._linear_scales`, vectorised); rows[:, P_STABLE] holds C_mu on entry."""
    c_mu = rows[:, K.P_STABLE].copy()
    n0 = rows[:, K.P_L] + rows[:, K.P_P] * rows[:, K.P_X0]
    c0 = mu0 * rows[:, K.P_P] - rows[:, K.P_K]
    c1 = -c_mu * n0 - rows[:, K.P_CX]  # (subtracting +0.0 changes no bit)
    root = np.sqrt((c1 * c1 + 4.0 * c0).astype(complex))
    lam = np.stack([(c1 + root) / 2.0, (c1 - root) / 2.0])
    undamped = np.abs(np.sqrt(c0.astype(complex)))
    omega = np.maximum(np.maximum(np.max(np.abs(lam.imag), axis=0), undamped), 1e-3)
    rows[:, K.P_MAX_STEP] = 0.25 * 2.0 * math.pi / omega
    rows[:, K.P_STABLE] = (np.max(lam.real, axis=0) < 0.0).astype(float)
    rows[:, K.P_GROWTH] = np.max(lam.real, axis=0)
    bad = code >= 0
    rows[bad] = rows[bad] * 0.0


def options_of(nonlinear: dict) -> BatchOptions:
    """The batch options of a checked ``[nonlinear]`` table."""
    return BatchOptions(method=nonlinear["method"], rtol=nonlinear["rtol"], t_end=nonlinear["t_end"],
                        max_steps=nonlinear["max_steps"], cycles=nonlinear["cycles"])


def _point_values(axes, fixed) -> tuple[tuple[int, ...], dict[str, np.ndarray]]:
    """The grid's shape and every parameter's value at each point (C order, raveled)."""
    shape = tuple(len(values) for _, values in axes)
    grids = np.meshgrid(*[np.asarray(values, float) for _, values in axes], indexing="ij") if axes else []
    values = {name: g.ravel() for (name, _), g in zip(axes, grids)}
    n = math.prod(shape)
    for name, value in fixed.items():
        values[name] = np.full(n, float(value))
    return shape, values


def evaluate_nonlinear(axes, fixed, outputs, nonlinear: dict | None = None, dtype=np.float64,
                       model: str = "1d") -> dict:
    """The nonlinear ``outputs`` of ``model`` (1d or 2d) on the outer product of ``axes``
    (a list of (name, values)), ``fixed`` held: arrays of the grid's shape."""
    shape, values = _point_values(list(axes), dict(fixed))
    return evaluate_nonlinear_points(shape, values, outputs, nonlinear, dtype, model)


def evaluate_nonlinear_points(shape, values, outputs, nonlinear: dict | None = None, dtype=np.float64,
                              model: str = "1d", table: TableRuns | None = None) -> dict:
    """The nonlinear ``outputs`` of ``model`` (1d or 2d) at points: ``values``, every
    parameter's value at each point (flat arrays, C order of ``shape``); arrays of
    ``shape``.  The dampers zeta_x, zeta_y are taken from the values where given (0
    otherwise).  ``table``: a design's friction table as the law (:class:`TableRuns`)."""
    nonlinear = V.check_nonlinear(nonlinear)
    V.check_law_runs(nonlinear, table is not None)
    if table is not None and nonlinear["mu_static"] is not None:  # the stiction given, not the table's first row
        table = replace(table, law=replace(table.law, mu_static=nonlinear["mu_static"]))
    if model not in V.RUN_MODELS:
        raise InputError("model", f"nonlinear runs integrate the 1d or 2d model, not {model!r}")
    kind = V.check_geometry(values)
    n = math.prod(shape)
    mu0 = values.get("mu0", np.full(n, V.DEFAULTS["mu0"]))
    options = options_of(nonlinear)
    extra = {"gamma": values.get("gamma", np.full(n, V.DEFAULTS["gamma"])),
             "zeta_y": values.get("zeta_y", 0.0)} if model == "2d" else {}
    rows, code = realise_rows(kind, values[kind], mu0, values["sigma"], values["beta"], nonlinear, options.t_end,
                              values.get("zeta_x", 0.0), table=table, **extra)
    ok = code < 0
    tables = None if table is None else table.columns(n)[ok]
    if any(o in outputs for o in _COEXISTENCE_OUTPUTS):
        got = coexistence_rows(rows[ok], options, nonlinear["rungs"], nonlinear["perturbation"], tables)
    else:
        got = run_rows(rows[ok], small_perturbation_starts(rows[ok], nonlinear["perturbation"]),
                       options, tables).dimensionless()
    out = {}
    for name in V.arrays_for(outputs):
        flag = V.ARRAYS[name].flag
        full = np.zeros(code.size, np.int8) if flag else np.full(code.size, np.nan, dtype=dtype)
        full[ok] = got[name]
        if name == "response":
            full[~ok] = code[~ok]
        out[name] = full.reshape(shape)
    out[TALLY] = _tally(code, ok, got)
    return out


#: the key of a block's :class:`.settle.UnsettledTally` among its results (the engine
#: takes it out before the store sees them)
TALLY = "nonlinear_tally"


def _tally(code, ok, got) -> UnsettledTally:
    response = code.copy()
    response[ok] = got["response"]
    suggested = np.full(code.size, np.nan)
    suggested[ok] = got["suggested_t_end"]
    return UnsettledTally.of_block(len(V.RESPONSE_FLAGS), response, suggested)
