"""The Python API: ``sweep`` (a scene to an xarray Dataset) and ``point`` (one point).

``sweep`` is :func:`sprag_atlas.engine.sweep`; ``point`` validates its parameters as
the scenes do (errors name the parameter) and calls
:func:`sprag_atlas.models.point`.
"""

from __future__ import annotations

from typing import Any

from .engine import sweep
from .scenes import check_point

__all__ = ["sweep", "point"]


def point(
    model: str = "1d",
    *,
    eps: Any = None,
    theta: Any = None,
    mu0: Any = None,
    sigma: Any = None,
    beta: Any = None,
    gamma: Any = None,
) -> dict[str, Any]:
    """One point of a model: regime, eigenvalues, N/L and the derived theta, eps, delta.

    Give the geometry as ``eps`` or ``theta`` [deg]; parameters left out take the
    defaults of :data:`sprag_atlas.vocabulary.DEFAULTS`. Returns a dict with
    at least ``regime`` (a vocabulary word), ``eigenvalues`` (a list of [re, im]),
    ``normal_force_ratio``, ``theta_deg``, ``eps``, ``delta``.

    Example::

        sprag_atlas.point("1d", eps=0.5, sigma=0.3, beta=-0.1)["regime"]
    """
    from . import models

    params = check_point(model, dict(eps=eps, theta=theta, mu0=mu0, sigma=sigma, beta=beta, gamma=gamma))
    return models.point(model, **params)
