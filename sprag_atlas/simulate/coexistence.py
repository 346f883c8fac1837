"""Coexistence: steady sliding linearly stable, yet a large disturbance ends on stick-slip.

Each point is run from three kinds of start (all at x = x0, the steady displacement):

* the small perturbation x'(0) = 0.01 V of :func:`.integrate.simulate`, whose outcome
  is the point's ``response``;
* sticking on the belt, x'(0) = V (w = 0; the stick lasts until the spring force
  reaches the cone's edge mu_s N);
* a ladder of ``rungs`` velocity disturbances x'(0) = V k/(rungs + 1), k = 1 ... rungs,
  between the two.

``basin_fraction`` is the share of the ladder's starts that end on a stick-slip cycle;
``coexistence`` is 1 where steady sliding is linearly stable (the atlas's growth rate,
the largest real part of the Jacobian's eigenvalues, is < 0) and the sticking start or
some rung ends on stick-slip, else 0.  Where it is 1 the coexisting cycle is described
(``coexisting_period``, ``_amplitude``, ``_amplitude_y`` for 2-DOF, ``_stick_fraction``):
the cycle the sticking start ends on, or where that start does not end on stick-slip,
the first rung's (smallest disturbance) that does; NaN where coexistence is 0.  2-DOF
points start each run at y = y0, y' = 0.  With Eq. 53's realisation (:mod:`.realise`)
beta > 0 is a law that rises everywhere, so coexistence needs the Stribeck-type law of
:mod:`.laws`, whose slope turns.
"""

from __future__ import annotations

import numpy as np

from sprag_atlas import vocabulary as V
from sprag_atlas.errors import InputError
from sprag_atlas.simulate import _batch_kernels as K
from sprag_atlas.simulate.batch import (
    RESPONSE_CODES,
    BatchOptions,
    parameter_rows,
    run_rows,
    table_rows,
    velocity_starts,
)

#: the coexisting cycle's outputs, and the run output each is taken from
COEXISTING = {"coexisting_period": "cycle_period", "coexisting_amplitude": "cycle_amplitude",
              "coexisting_amplitude_y": "cycle_amplitude_y", "coexisting_stick_fraction": "stick_fraction"}

DEFAULT_RUNGS = V.NONLINEAR["rungs"].default
MAX_RUNGS = int(V.NONLINEAR["rungs"].high)
DEFAULT_PERTURBATION = V.NONLINEAR["perturbation"].default


def ladder(rungs: int, perturbation: float = DEFAULT_PERTURBATION) -> np.ndarray:
    """The start velocities x'(0)/V: ``perturbation`` (small), 1 (sticking), k/(rungs + 1)."""
    if isinstance(rungs, bool) or not isinstance(rungs, int) or not (1 <= rungs <= MAX_RUNGS):
        raise InputError("rungs", f"must be an integer in 1 ... {MAX_RUNGS}, got {rungs!r}")
    return np.concatenate([[perturbation, 1.0], np.arange(1, rungs + 1) / (rungs + 1.0)])


def coexistence_rows(params: np.ndarray, options: BatchOptions, rungs: int = DEFAULT_RUNGS,
                     perturbation: float = DEFAULT_PERTURBATION, tables=None) -> dict[str, np.ndarray]:
    """Run every point (1-DOF or 2-DOF rows) from every start of :func:`ladder`; the small
    start's outputs (:meth:`.batch.BatchResult.dimensionless`) plus ``coexistence``,
    ``basin_fraction`` and the coexisting cycle's (module docstring).  ``tables``: the
    rows' friction tables (:func:`.batch.table_rows`), or None."""
    speeds = ladder(rungs, perturbation)
    n, m = params.shape[0], speeds.size
    every = np.repeat(params, m, axis=0)
    tables = None if tables is None else np.repeat(tables, m, axis=0)
    result = run_rows(every, velocity_starts(every, np.tile(speeds, n)), options, tables)
    flags = result.response.reshape(n, m)
    runs = {name: values.reshape(n, m) for name, values in result.dimensionless().items()}
    out = {name: values[:, 0] for name, values in runs.items()}
    sticks = flags == RESPONSE_CODES["stick_slip"]
    stable = params[:, K.P_STABLE] == 1.0
    out["coexistence"] = (stable & sticks[:, 1:].any(axis=1)).astype(np.int8)
    out["basin_fraction"] = sticks[:, 2:].mean(axis=1)
    out.update(coexisting_cycle(sticks, runs, out["coexistence"]))
    return out


def coexisting_cycle(sticks: np.ndarray, runs: dict[str, np.ndarray], coexistence: np.ndarray) -> dict:
    """The coexisting cycle's outputs (:data:`COEXISTING`) from the ladder's runs: ``sticks``
    (n, 2 + rungs) where a start ended on stick-slip (column 0 the small start, 1 the
    sticking start, then the rungs), ``runs`` their outputs (n, 2 + rungs): the sticking
    start's cycle, or the first rung's that sticks; NaN where ``coexistence`` is 0."""
    chosen = np.where(sticks[:, 1], 1, 2 + np.argmax(sticks[:, 2:], axis=1))
    rows = np.arange(sticks.shape[0])
    return {name: np.where(coexistence == 1, runs[source][rows, chosen], np.nan)
            for name, source in COEXISTING.items() if source in runs}


def coexistence_batch(reals, options: BatchOptions | None = None, rungs: int = DEFAULT_RUNGS) -> dict[str, np.ndarray]:
    """:func:`coexistence_rows` for realisations (all 1-DOF or all 2-DOF)."""
    options = options or BatchOptions()
    return coexistence_rows(parameter_rows(reals, options.t_end), options, rungs, tables=table_rows(r.law for r in reals))
