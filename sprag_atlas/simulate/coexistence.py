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
some rung ends on stick-slip, else 0.  With Eq. 53's realisation (:mod:`.realise`)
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
)

DEFAULT_RUNGS = V.NONLINEAR["rungs"].default
MAX_RUNGS = int(V.NONLINEAR["rungs"].high)
DEFAULT_PERTURBATION = V.NONLINEAR["perturbation"].default


def ladder(rungs: int, perturbation: float = DEFAULT_PERTURBATION) -> np.ndarray:
    """The start velocities x'(0)/V: ``perturbation`` (small), 1 (sticking), k/(rungs + 1)."""
    if isinstance(rungs, bool) or not isinstance(rungs, int) or not (1 <= rungs <= MAX_RUNGS):
        raise InputError("rungs", f"must be an integer in 1 ... {MAX_RUNGS}, got {rungs!r}")
    return np.concatenate([[perturbation, 1.0], np.arange(1, rungs + 1) / (rungs + 1.0)])


def coexistence_rows(params: np.ndarray, options: BatchOptions, rungs: int = DEFAULT_RUNGS,
                     perturbation: float = DEFAULT_PERTURBATION) -> dict[str, np.ndarray]:
    """Run every point from every start of :func:`ladder`; the small start's outputs
    (:meth:`.batch.BatchResult.dimensionless`) plus ``coexistence`` and ``basin_fraction``."""
    speeds = ladder(rungs, perturbation)
    n, m = params.shape[0], speeds.size
    every = np.repeat(params, m, axis=0)
    starts = np.stack([every[:, K.P_X0], np.tile(speeds, n) * every[:, K.P_V]], axis=1)
    result = run_rows(every, starts, options)
    flags = result.response.reshape(n, m)
    out = {name: values.reshape(n, m)[:, 0] for name, values in result.dimensionless().items()}
    sticks = flags == RESPONSE_CODES["stick_slip"]
    stable = params[:, K.P_STABLE] == 1.0
    out["coexistence"] = (stable & sticks[:, 1:].any(axis=1)).astype(np.int8)
    out["basin_fraction"] = sticks[:, 2:].mean(axis=1)
    return out


def coexistence_batch(reals, options: BatchOptions | None = None, rungs: int = DEFAULT_RUNGS) -> dict[str, np.ndarray]:
    """:func:`coexistence_rows` for realisations (1-DOF)."""
    options = options or BatchOptions()
    return coexistence_rows(parameter_rows(reals, options.t_end), options, rungs)
