"""Physical units: a design given dimensionally, as the atlas's coordinates, and back.

A design is given by the physical parameters of the paper's models (Figs. 1(b), 3):
m, k, k2, kc, L, theta, mu0, C_mu, the dampers c_x, c_y (and V for simulations and friction
tables), whose meaning, units and
domain are the vocabulary's (:data:`sprag_atlas.vocabulary.PHYSICAL`, tabled in its
docstring).

They map point by point (arrays broadcast) to the atlas's coordinates by the paper's
definitions:

    eps   = 1 - mu0 tan(theta)          (Eq. 12; kept as theta, which the models take
                                         exactly, with eps beside it from geometry.py)
    sigma = k2 / k                      (Eq. 33)
    gamma = kc / k                      (Eq. 34)
    beta  = C_mu L / sqrt(m k2)         (Eq. 14)
    zeta_x = c_x / (2 sqrt(m k2)),  zeta_y = c_y / (2 sqrt(m k2))   (the dampers, issue 27:
                                         c_x xdot / sqrt(m k2) per unit tau is 2 zeta_x u')

and the dimensionless time tau = t sqrt(k2/m) (above Eqs. 10 and 29) gives the time
scale T = sqrt(m/k2) [s]: an eigenvalue lambda per unit tau is lambda/T per second, so

    growth_rate_per_s = max Re(lambda) / T             [s-1]
    frequency_hz      = |Im(lambda)| / (2 pi T)        [Hz]
    normal_force      = (N/L) L                        [N]   (Eqs. 17, 36)

V does not enter the linear analysis (C_mu is the slope at V_rel = V, Eq. 9); it is
passed through for simulations.  Pure numpy: no scenes, files or plots.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .. import vocabulary as V
from .geometry import eps_from_thetas

#: The physical parameters, each with its meaning, units and domain: the vocabulary's
#: (:data:`sprag_atlas.vocabulary.PHYSICAL`).
PARAMETERS = V.PHYSICAL


def check(name: str, values) -> np.ndarray:
    """``values`` of physical parameter ``name`` as float64 (its shape kept), or
    ``InputError(name, ...)``: the vocabulary's one check (:func:`~sprag_atlas.vocabulary.check_values`:
    finite; > 0 for the masses, stiffnesses, L and V; 0 < theta < 180 degrees)."""
    if name not in PARAMETERS:
        raise InputError(name, f"not a dimensional parameter; allowed: {', '.join(PARAMETERS)}")
    v = np.asarray(values, dtype=np.float64)
    V.check_values(name, v)
    return v


def time_scale(m, k2):
    """T = sqrt(m/k2) [s], the unit of the dimensionless time tau = t sqrt(k2/m).

    Parameters
    ----------
    m : float or array_like
        Mass [kg], > 0.
    k2 : float or array_like
        Stiffness of the lateral spring [N/m], > 0.

    Returns
    -------
    numpy.ndarray
        T [s].
    """
    return np.sqrt(check("m", m) / check("k2", k2))


def _eps(p):
    theta, mu0 = np.broadcast_arrays(np.asarray(p["theta"], np.float64), np.asarray(p["mu0"], np.float64))
    return np.asarray(eps_from_thetas(theta, mu0), dtype=np.float64).reshape(theta.shape)


#: Each atlas coordinate of a design's point from its physical parameters, and the time
#: scale T (what each depends on: :data:`sprag_atlas.vocabulary.designs.DERIVED`).
COORDINATES = {
    "theta": lambda p: p["theta"],
    "mu0": lambda p: p["mu0"],
    "eps": _eps,  # Eq. 12: -inf or +inf at 90 deg exactly
    "sigma": lambda p: p["k2"] / p["k"],  # Eq. 33
    "beta": lambda p: p["C_mu"] * p["L"] / np.sqrt(p["m"] * p["k2"]),  # Eq. 14
    "gamma": lambda p: p["kc"] / p["k"],  # Eq. 34
    "time_scale": lambda p: np.sqrt(p["m"] / p["k2"]),  # tau = t sqrt(k2/m)
    # the dampers (issue 27): c xdot / sqrt(m k2) per unit tau is 2 zeta u'
    "zeta_x": lambda p: p["c_x"] / (2.0 * np.sqrt(p["m"] * p["k2"])),
    "zeta_y": lambda p: p["c_y"] / (2.0 * np.sqrt(p["m"] * p["k2"])),
    # a friction table's mu0 and C_mu at V (given with the physical parameters there)
    "table_mu0": lambda p: p["mu0"],
    "table_C_mu": lambda p: p["C_mu"],
}
#: The conversions of :data:`sprag_atlas.vocabulary.designs.SCALES`: an atlas value ``x``
#: in SI units, from the physical parameters ``p`` (T = sqrt(m/k2) the unit of tau),
#: written into ``out`` where given (numpy-style).
SCALES = {
    "per_second": lambda x, p, out: np.divide(x, np.sqrt(p["m"] / p["k2"]), out=out),  # 1/tau -> 1/s
    "hertz": lambda x, p, out: np.divide(x, 2.0 * math.pi * np.sqrt(p["m"] / p["k2"]), out=out),  # -> Hz
    "second": lambda x, p, out: np.multiply(x, np.sqrt(p["m"] / p["k2"]), out=out),  # tau -> s
    # a period in tau -> its frequency in Hz, 1/(x T)
    "cycle_hertz": lambda x, p, out: np.divide(1.0, np.multiply(x, np.sqrt(p["m"] / p["k2"])), out=out),
    "newton": lambda x, p, out: np.multiply(x, p["L"], out=out),  # N/L -> N (Eqs. 17, 36)
    "metre": lambda x, p, out: np.multiply(x, p["L"] / p["k2"], out=out),  # L/k2 -> m
}


#: The inverse of a conversion of :data:`SCALES`: an SI value back in the atlas's units (a
#: design's run length and output step [s] as the tau the integrator takes).
FROM_SI = {
    "second": lambda x, p: np.divide(x, np.sqrt(p["m"] / p["k2"])),  # s -> tau = t/T
}


def from_si(scale: str, x, values) -> np.ndarray:
    """The SI value ``x`` back in the atlas's units by ``scale`` (:data:`FROM_SI`; ``second``:
    [s] to tau = t sqrt(k2/m)), from the physical parameters ``values``."""
    return FROM_SI[scale](np.asarray(x, dtype=np.float64), values)


def coordinate(name: str, values) -> np.ndarray:
    """Atlas coordinate (or ``time_scale`` [s]) ``name`` from the physical parameters
    ``values`` (arrays that broadcast, or numbers; not checked: :func:`atlas_coordinates`
    checks them)."""
    return COORDINATES[name](values)


def to_si(scale: str, x, values, out: np.ndarray | None = None):
    """The atlas value ``x`` in SI units by ``scale`` (:data:`SCALES`), from the physical
    parameters ``values`` (arrays that broadcast against ``x``, or numbers); into ``out``
    where given."""
    return SCALES[scale](np.asarray(x, dtype=np.float64), values, out)


def atlas_coordinates(*, m, k, k2, L, theta, mu0, C_mu, kc=None, c_x=None, c_y=None) -> dict[str, np.ndarray]:
    """The atlas's coordinates of a dimensional design (Eqs. 12, 14, 33, 34), point by point.

    Returns ``theta`` [deg], ``mu0``, ``sigma``, ``beta``, ``gamma`` (with ``kc``),
    ``zeta_x``, ``zeta_y`` (with ``c_x``, ``c_y``), ``eps`` (from theta, Eq. 12: -inf or
    +inf at 90 deg exactly) and ``time_scale`` [s], all broadcast to one shape.

    Parameters
    ----------
    m : float or array_like
        Mass [kg], > 0.
    k : float or array_like
        Stiffness of the inclined spring [N/m], > 0.
    k2 : float or array_like
        Stiffness of the lateral spring [N/m], > 0.
    L : float or array_like
        Normal pre-load [N], > 0.
    theta : float or array_like
        Inclination θ of the spring [deg], 0 < θ < 180.
    mu0 : float or array_like
        Friction coefficient μ0 at the steady sliding speed (Eq. 7) [1], > 0.
    C_mu : float or array_like
        Friction-velocity slope dμ/dV_rel at the belt speed (Eq. 9) [s/m].
    kc : float or array_like, optional
        Contact stiffness [N/m], > 0 (2-DOF only).
    c_x, c_y : float or array_like, optional
        Viscous dampers on the mass along the sliding and the normal direction [N s/m],
        >= 0 (c_y: 2-DOF only); zeta = c/(2 sqrt(m k2)).

    Returns
    -------
    dict of numpy.ndarray
        The atlas coordinates [1] (the damping ratios with the dampers), theta [deg] and
        time_scale [s].
    """
    optional = {n: v for n, v in (("kc", kc), ("c_x", c_x), ("c_y", c_y)) if v is not None}
    given = dict(m=m, k=k, k2=k2, L=L, theta=theta, mu0=mu0, C_mu=C_mu, **optional)
    p = {n: check(n, v) for n, v in given.items()}
    # each coordinate whose physical parameters are given (the vocabulary's DERIVED: gamma
    # with kc, zeta_x with c_x), theta and mu0 as they are; eps from those last
    names = ("theta", "mu0") + tuple(n for n in V.designs.derived_names(p) if n != "eps")
    out = {n: coordinate(n, p) for n in names}
    shape = np.broadcast_shapes(*(np.shape(v) for v in out.values()))
    out = {n: np.broadcast_to(v, shape).astype(np.float64) for n, v in out.items()}
    out["eps"] = coordinate("eps", out)
    return out


def growth_rate_per_s(growth_rate, time_scale_s):
    """max Re(lambda) [1/s] from the atlas's growth rate [1/tau]: divided by T = sqrt(m/k2)
    (the scale ``per_second`` of :func:`to_si`, given T).

    Parameters
    ----------
    growth_rate : float or array_like
        max Re λ of the atlas [1/τ].
    time_scale_s : float or array_like
        T = √(m/k2) [s].

    Returns
    -------
    numpy.ndarray
        max Re λ [1/s].
    """
    return np.asarray(growth_rate, dtype=np.float64) / time_scale_s


def frequency_hz(frequency, time_scale_s):
    """|Im(lambda)| / (2 pi) [Hz] from the atlas's frequency [rad per unit tau].

    Parameters
    ----------
    frequency : float or array_like
        |Im λ| of the atlas's leading root [rad per unit τ].
    time_scale_s : float or array_like
        T = √(m/k2) [s].

    Returns
    -------
    numpy.ndarray
        The frequency [Hz].
    """
    return np.asarray(frequency, dtype=np.float64) / (2.0 * math.pi * np.asarray(time_scale_s, dtype=np.float64))


def normal_force(normal_force_ratio, L):
    """N [N] from N/L (Eqs. 17, 36) and the pre-load L [N].

    Parameters
    ----------
    normal_force_ratio : float or array_like
        N/L (Eqs. 17, 36) [1].
    L : float or array_like
        Normal pre-load [N], > 0.

    Returns
    -------
    numpy.ndarray
        N [N].
    """
    return np.asarray(normal_force_ratio, dtype=np.float64) * check("L", L)


def design_from_atlas(*, sigma, beta, mu0, theta, gamma=None, m=1.0, k2=1.0, L=1.0):
    """A dimensional design with the given atlas coordinates: m, k2 and L chosen (default
    1 kg, 1 N/m, 1 N), k = k2/sigma, kc = gamma k, C_mu = beta sqrt(m k2)/L (the inverse
    of :func:`atlas_coordinates`)."""
    m, k2, L = check("m", m), check("k2", k2), check("L", L)
    k = k2 / np.asarray(sigma, dtype=np.float64)
    out = {"m": m, "k": k, "k2": k2, "L": L, "theta": check("theta", theta), "mu0": check("mu0", mu0),
           "C_mu": np.asarray(beta, dtype=np.float64) * np.sqrt(m * k2) / L}
    if gamma is not None:
        out["kc"] = np.asarray(gamma, dtype=np.float64) * k
    return out
