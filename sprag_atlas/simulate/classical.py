"""The classical mass-on-a-belt stick-slip cycle in closed form: a check nobody here tuned.

In the limit theta -> 0 (eps -> 1, the inclined spring horizontal) the coupling
P = k sin cos of Eq. 6 vanishes, N = L is constant, and the 1-DOF model (Eq. 5) is the
classical oscillator on a moving belt,

    m x'' + K x = mu L,    K = k + k2,

here with the step (Coulomb) law: stiction |mu| <= mu_s at w = V - x' = 0, and
mu = mu_k sgn(w) while slipping, 0 < mu_k < mu_s.  Its stick-slip cycle is elementary
(a classical result, e.g. K. Popp and P. Stelter, Phil. Trans. R. Soc. A 332 (1990)
89-105; derived again here, so that the test does not quote a formula):

* Stick: x' = V while |K x| <= mu_s L; the stick ends at x_s = mu_s L / K.
* Slip from (x_s, V), with x_k = mu_k L / K and omega = sqrt(K/m):
  x - x_k = R sin(omega t + phi),  x' = omega R cos(omega t + phi),
  R = sqrt((x_s - x_k)^2 + (V/omega)^2),  tan phi = omega (x_s - x_k) / V,  0 < phi < pi/2.
  The slip ends where x' is back at V, rising: omega t = 2 pi - 2 phi, at
  x_l = x_k - (x_s - x_k) = 2 x_k - x_s.  There |K x_l| = |2 mu_k - mu_s| L <= mu_s L,
  so the mass sticks again.
* The stick from x_l to x_s takes 2 (x_s - x_k) / V = 2 (mu_s - mu_k) L / (K V).

So the period is T = (2 pi - 2 phi)/omega + 2 (mu_s - mu_k) L/(K V), the stick time
2 (mu_s - mu_k) L/(K V), the amplitude (half the peak-to-peak x, both extremes
x_k +- R reached in the slip since phi < pi/2) is R, and x' runs from -omega R to V
(velocity amplitude (V + omega R)/2).  The cycle is reached at once from a start
sticking on the belt, which is how :func:`classical_rows` sets it up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sprag_atlas.errors import InputError
from sprag_atlas.vocabulary import check_number
from sprag_atlas.simulate import _batch_kernels as K


@dataclass(frozen=True)
class ClassicalCycle:
    """The closed-form stick-slip cycle [SI units]."""

    period: float  # [s]
    amplitude: float  # half the peak-to-peak x [m]
    stick_time: float  # [s] per cycle
    velocity_amplitude: float  # half the peak-to-peak x' [m/s]

    @property
    def stick_fraction(self) -> float:
        return self.stick_time / self.period


def _check(mass, stiffness, preload, belt_speed, mu_static, mu_kinetic):
    for name, value in (("mass", mass), ("stiffness", stiffness), ("preload", preload),
                        ("belt_speed", belt_speed), ("mu_kinetic", mu_kinetic)):
        check_number(name, value, positive=True)
    if not (math.isfinite(mu_static) and mu_static > mu_kinetic):
        raise InputError("mu_static", f"must exceed mu_kinetic = {mu_kinetic!r} (a stick-slip cycle), got {mu_static!r}")


def classical_cycle(mass: float, stiffness: float, preload: float, belt_speed: float, mu_static: float,
                    mu_kinetic: float) -> ClassicalCycle:
    """The stick-slip cycle of m x'' + K x = mu L on a belt at V (module docstring)."""
    _check(mass, stiffness, preload, belt_speed, mu_static, mu_kinetic)
    omega = math.sqrt(stiffness / mass)
    excess = (mu_static - mu_kinetic) * preload / stiffness  # x_s - x_k
    radius = math.hypot(excess, belt_speed / omega)
    phi = math.atan2(omega * excess, belt_speed)
    stick = 2.0 * excess / belt_speed
    return ClassicalCycle((2.0 * math.pi - 2.0 * phi) / omega + stick, radius, stick,
                          0.5 * (belt_speed + omega * radius))


def classical_rows(mass: float, stiffness: float, preload: float, belt_speed: float, mu_static: float,
                   mu_kinetic: float, t_end: float, n_steps_per_period: float = 4.0):
    """Parameter rows and starts of :mod:`._batch_kernels` for the same system (theta = 0:
    P = 0; the step law: rate = inf), started sticking on the belt at x = x_k: ``(params,
    starts)``, each with one row; ``t_end`` and the step cap (a quarter period) in units of
    sqrt(m/K)."""
    _check(mass, stiffness, preload, belt_speed, mu_static, mu_kinetic)
    p = np.zeros((1, K.N_PARAMS))
    ts = math.sqrt(mass / stiffness)
    x_k = mu_kinetic * preload / stiffness
    p[0, :K.P_MU_S] = (mass, stiffness, 0.0, preload, belt_speed, x_k)
    p[0, K.P_MU_S:K.P_TIME_SCALE] = (mu_static, mu_kinetic, np.inf, 0.0, np.inf, 0.0)
    p[0, K.P_TIME_SCALE:] = (ts, t_end * ts, 2.0 * math.pi * ts / n_steps_per_period, 0.0)
    return p, np.array([[x_k, belt_speed]])
