"""A measured friction curve mu(w) as a law: monotone piecewise-cubic interpolation of a
friction table (issue 27), for the linear analysis and as the law of a run's slip phases.

A table gives mu at sliding speeds w_1 < ... < w_n [m/s] (a tribometer's sweep; read
and checked by :func:`sprag_atlas.scenes.read_friction_table`).  Between them mu is
the PCHIP interpolant (Fritsch-Carlson; :class:`scipy.interpolate.PchipInterpolator`):
C^1, exact at the rows, and monotone wherever the rows are, so it adds no wiggle that a
measurement does not have.  Outside the rows mu is held at the end values, so the law
at w -> 0 is the first row's (the static coefficient mu_s, unless given) and a run that
slides faster than the table keeps its last value.

The linear analysis takes the operating point of a disc speed V inside the table:
mu0 = mu(V) and C_mu = d mu/d w at w = V, the slope of Eq. 9 (``C_mu = d mu/d V_rel``;
a falling curve, C_mu < 0, gives beta < 0 and negative damping -- the sign of
:mod:`.friction`).

:class:`TableLaw` is the curve as the law of a time-domain run (``simulate`` with the
[law] key ``friction_table``, ``design --simulate`` with a design's table): the
non-smooth limit of the event-driven integrator (:mod:`.integrate`), with the table's
mu(|w|) in the slip phases, mu(w) = sgn(w) s mu_T(|w|), and stiction |mu| <= mu_s at
w = 0, mu_s = s mu_T(0+) (the first row's value) unless given.  A design's run takes
the curve as measured (s = 1, so mu(V) = mu0 = mu_T(V) and C_mu = mu_T'(V) are those
of its linear analysis); an atlas point's run scales it by s = mu0/mu_T(V), as the
realisation scales Eq. 53's levels (:mod:`.realise`).  There is no regularisation to
take: the smooth integrators regularise Eq. 53 and do not take a table.  Pure: arrays
in, arrays out; the file is the scenes' business.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..vocabulary import check_friction_table


@dataclass(frozen=True)
class FrictionTable:
    """A checked friction table (``speed`` [m/s] strictly increasing, ``mu`` >= 0) and its
    PCHIP interpolant; ``source`` names where it came from (a file name, for messages)."""

    speed: np.ndarray
    mu: np.ndarray
    source: str = "friction_table"
    _pchip: object = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import PchipInterpolator

        v, m = check_friction_table(self.speed, self.mu)
        object.__setattr__(self, "speed", v)
        object.__setattr__(self, "mu", m)
        object.__setattr__(self, "_pchip", PchipInterpolator(v, m, extrapolate=False))

    @property
    def static(self) -> float:
        """mu at w -> 0: the first row's value (held below the first speed)."""
        return float(self.mu[0])

    def mu_at(self, w) -> np.ndarray:
        """mu(|w|) [1], held at the end values outside the table's speeds; odd in w (the
        friction opposes the sliding), 0 at w = 0 as the laws' sgn(w)."""
        w = np.asarray(w, dtype=np.float64)
        a = np.clip(np.abs(w), self.speed[0], self.speed[-1])
        return np.sign(w) * self._pchip(a)

    def slope_at(self, w) -> np.ndarray:
        """d mu/d w [s/m] at sliding speeds w > 0 (0 outside the table, where mu is held)."""
        w = np.asarray(w, dtype=np.float64)
        inside = (w >= self.speed[0]) & (w <= self.speed[-1])
        d = self._pchip.derivative()(np.where(inside, w, self.speed[0]))
        return np.where(inside, d, 0.0)

    def operating_point(self, V, field_name: str = "V") -> tuple[np.ndarray, np.ndarray]:
        """(mu0, C_mu) at disc speeds ``V`` [m/s]: mu(V) and d mu/d w at V (Eq. 9), for V
        within the table's speeds (else InputError naming ``field_name``)."""
        v = np.asarray(V, dtype=np.float64)
        lo, hi = self.speed[0], self.speed[-1]
        out = ~((v >= lo) & (v <= hi))
        if out.any():
            got = float(v[out].ravel()[0])
            raise InputError(field_name, f"the friction table {self.source} covers {lo:g} ... {hi:g} m/s, "
                                         f"got V = {got:g} m/s")
        mu0 = self._pchip(v)
        if (mu0 <= 0).any():
            raise InputError(field_name, f"mu(V) = 0 at V = {float(v[mu0 <= 0].ravel()[0]):g} m/s in "
                                         f"{self.source}: steady sliding needs mu0 > 0")
        return mu0, self._pchip.derivative()(v)


@dataclass(frozen=True)
class TableLaw:
    """A measured friction curve as the law of a run (module docstring): mu(w) =
    sgn(w) ``scale`` mu_T(|w|) in the slip phases, stiction |mu| <= ``mu_static`` at w = 0.

    Attributes
    ----------
    table : FrictionTable
        The curve mu_T over sliding speed [m/s].
    scale : float
        s > 0 [1]: the curve's factor (1: as measured).
    mu_static : float, optional
        mu_s [1], the stiction limit; None: s times the table's value at w -> 0.
    """

    table: FrictionTable
    scale: float = 1.0
    mu_static: float | None = None
    _pieces: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (isinstance(self.scale, (int, float)) and math.isfinite(self.scale) and self.scale > 0):
            raise InputError("mu0", f"the friction table's factor mu0/mu(V) must be a finite number > 0, "
                                    f"got {self.scale!r}")
        mu_s = self.scale * self.table.static if self.mu_static is None else self.mu_static
        if not (math.isfinite(mu_s) and mu_s > 0):
            raise InputError("mu_static", f"must be a finite number > 0, got {mu_s!r}")
        object.__setattr__(self, "mu_static", float(mu_s))
        pchip = self.table._pchip  # its piecewise cubics (scipy's PPoly form), for the scalar law
        coeffs = tuple(tuple(float(self.scale * c) for c in col) for col in np.asarray(pchip.c).T)
        object.__setattr__(self, "_pieces", (tuple(float(x) for x in pchip.x), coeffs))

    def coefficient(self, w) -> np.ndarray:
        """mu(w) [1] for w != 0 (odd in w; 0 at w = 0, where the run sticks)."""
        return self.scale * self.table.mu_at(w) if self.scale != 1.0 else self.table.mu_at(w)

    limit_coefficient = coefficient  # the law has no regularisation: it is its own limit

    def slope(self, w) -> np.ndarray:
        """d mu/d w [s/m] at w > 0 (C_mu of Eq. 9 at w = V; 0 where the table is held)."""
        return self.scale * self.table.slope_at(np.abs(np.asarray(w, dtype=np.float64)))

    def level_scalar(self, a: float) -> float:
        """s mu_T(a) [1] of one sliding speed a = |w| >= 0 [m/s], held outside the rows (the
        slip phases' right-hand side: the cubic of a's interval, in Horner form)."""
        x, coeffs = self._pieces
        a = min(max(a, x[0]), x[-1])
        i = min(max(bisect.bisect_right(x, a) - 1, 0), len(coeffs) - 1)
        c3, c2, c1, c0 = coeffs[i]
        d = a - x[i]
        return ((c3 * d + c2) * d + c1) * d + c0

    def pieces(self) -> tuple[np.ndarray, np.ndarray]:
        """(breakpoints x_0 < ... < x_n [m/s], (n, 4) coefficients c3, c2, c1, c0 of each
        interval's cubic in d = a - x_i, scaled by s): the cubics of :meth:`level_scalar`,
        for the batched kernels' rows."""
        x, coeffs = self._pieces
        return np.array(x, dtype=np.float64), np.array(coeffs, dtype=np.float64).reshape(-1, 4)

    def peak_speed(self) -> None:
        """None: a table's law has no regularising rise (:meth:`FrictionLaw.peak_speed`)."""
        return None

    def summary(self) -> str:
        """The law in words, for a run's report."""
        scaled = "" if self.scale == 1.0 else f" x {self.scale:.6g}"
        return f"friction table {self.table.source}{scaled}, mu_s = {self.mu_static:.6g}"

    def to_attrs(self, prefix: str = "law_") -> dict:
        """Flat attributes: the law's name, source, factor, mu_s and the table's rows."""
        return {prefix + "name": "table", prefix + "source": self.table.source, prefix + "scale": float(self.scale),
                prefix + "mu_static": self.mu_static, prefix + "table_speed": self.table.speed.copy(),
                prefix + "table_mu": self.table.mu.copy()}
