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
    defaults of :data:`sprag_atlas.vocabulary.DEFAULTS`.

    Parameters
    ----------
    model : {"static", "1d", "2d"}
        The model [name].
    eps : float, optional
        Sprag parameter ε = 1 − μ0 tan θ (Eq. 12) [1]; or give ``theta``.
    theta : float, optional
        Inclination θ of the spring [deg], 0 < θ < 180.
    mu0 : float, optional
        Friction coefficient at the steady sliding speed (Eq. 7) [1].
    sigma : float, optional
        Stiffness ratio σ = k2/k (Eq. 33) [1] (1d, 2d).
    beta : float, optional
        Friction-slope parameter β = C_μ L/√(m k2) (Eq. 14) [1] (1d, 2d).
    gamma : float, optional
        Contact stiffness ratio γ = kc/k (Eq. 34) [1] (2d).

    Returns
    -------
    dict
        At least ``regime`` and ``stability`` (vocabulary words), ``eigenvalues`` (a
        list of [re, im], per unit τ = t√(k2/m)), ``growth_rate`` [1/τ],
        ``frequency`` [rad/τ], ``damping_ratio`` [1], ``normal_force_ratio`` [1],
        ``theta_deg`` [deg], ``eps`` [1], ``delta`` [1] (NaN where a value does not exist).

    Raises
    ------
    sprag_atlas.InputError
        A parameter outside its domain or supported range, named in ``field``.

    Examples
    --------
    >>> sprag_atlas.point("1d", eps=0.5, sigma=0.3, beta=-0.1)["regime"]  # doctest: +SKIP
    'spiral_out'
    """
    from . import models

    params = check_point(model, dict(eps=eps, theta=theta, mu0=mu0, sigma=sigma, beta=beta, gamma=gamma))
    return models.point(model, **params)
