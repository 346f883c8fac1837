"""The stability verdict and the mechanism of its loss; the damping ratio.

The verdict (``stability``, int8 CF flags, codes below) is decided by the same exact
criteria as the regime labels (:mod:`.regimes`), from the regime and, for the 2-DOF
model, the exact sign of the undamped system's discriminant (Eq. 52):

==========================  ==================================================================
``stable``                  every Re(lambda) < 0: regime sink or spiral_in (beta > 0; for 2-DOF
                            also C = K12 K21 > 0, the Routh-Hurwitz condition of two_dof.py)
``marginal``                no Re(lambda) > 0, some = 0: regime marginal (beta = 0 without
                            flutter; 2-DOF beta > 0 with C = 0; the static model where it slides)
``no_steady_sliding``       no equilibrium (Eqs. 37, 47)
``divergence``              the rightmost root is real and > 0: regime source (beta < 0)
``mode_coupling``           unstable, and the undamped system at the same point is already
                            flutter-unstable: Disc < 0 (Eq. 52)
``negative_damping``        unstable, beta < 0, the undamped system marginal (Disc >= 0)
``damping_destabilised``    unstable, beta > 0, Disc >= 0: the Routh-Hurwitz term
                            b^2 K12 K21 < 0 (destabilisation by damping, as in Ziegler's paradox)
==========================  ==================================================================

Precedence where two apply: the table's order.  Only two overlaps exist.  (1) A real
rightmost root > 0 with beta < 0 is ``divergence`` whatever Disc says: the motion
grows without oscillating, which is what the verdict reports first.  (Without damping
no root is real and > 0 -- a0 > 0 and a2 > 0 put the undamped roots on the imaginary
axis or, for Disc < 0, off it as complex quadruples -- so divergence is always driven
by a negative friction slope.)  (2) ``mode_coupling`` before ``negative_damping``:
with Disc < 0 the structure flutters even with a friction law of zero slope, so the
cure is structural (stiffness, geometry), not the friction material.  For beta > 0,
Disc < 0 implies C < 0 (Disc = sigma^2 (K11 - K22)^2 + 4 sigma^2 C), so a mode-coupling
point at beta > 0 is always unstable and never also ``damping_destabilised`` (which
requires Disc >= 0).  Disc = 0 (a double undamped frequency) counts as not fluttering,
as in the regime labels (Eqs. 50-52).  The 1-DOF undamped system (Eq. 13, beta = 0) is
a centre wherever it slides, so its unstable points are ``divergence`` (Case II) or
``negative_damping`` (Case V).

The damping ratio zeta = -Re(lambda)/|lambda| of the leading eigenvalue (the one of
``growth_rate`` and ``frequency``: largest real part), negative where unstable, 0 where
marginal, NaN without steady sliding; a ratio, so the same in any time unit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import exact
from . import regimes as R
from .criteria import certain_sign
from .geometry import geometry
from .two_dof import mode_coupling_discriminant

STABLE = 0
MARGINAL = 1
NO_STEADY_SLIDING = 2
DIVERGENCE = 3
MODE_COUPLING = 4
NEGATIVE_DAMPING = 5
DAMPING_DESTABILISED = 6

STABILITY_NAMES: tuple[str, ...] = (
    "stable",
    "marginal",
    "no_steady_sliding",
    "divergence",
    "mode_coupling",
    "negative_damping",
    "damping_destabilised",
)
FLAG_VALUES = np.arange(len(STABILITY_NAMES), dtype=np.int8)
FLAG_MEANINGS = " ".join(STABILITY_NAMES)
#: the unstable verdicts, each with its mechanism in words (``info``)
MECHANISM_WORDS = {
    DIVERGENCE: "divergence",
    MODE_COUPLING: "mode coupling",
    NEGATIVE_DAMPING: "negative damping",
    DAMPING_DESTABILISED: "damping destabilisation",
}

#: the verdict of each regime code; spiral_out is decided further (below)
_FROM_REGIME = np.full(len(R.REGIME_NAMES), -1, dtype=np.int8)
_FROM_REGIME[R.NO_STEADY_SLIDING] = NO_STEADY_SLIDING
_FROM_REGIME[R.SOURCE] = DIVERGENCE
_FROM_REGIME[R.SINK] = STABLE
_FROM_REGIME[R.SPIRAL_IN] = STABLE
_FROM_REGIME[R.MARGINAL] = MARGINAL
_FROM_REGIME[R.SPIRAL_OUT] = NEGATIVE_DAMPING  # 1-DOF; 2-DOF decided by Disc and beta


def stability_name(code: int) -> str:
    """The vocabulary word of a stability code."""
    return STABILITY_NAMES[int(code)]


@njit(nogil=True, cache=True)
def flutter_signs(kind, g, mu0, sigma, gamma):
    """Certain sign of Disc (Eq. 52) at each point: -1 (undamped flutter), +1 (Disc >= 0,
    exact zero included) or 0 (within rounding: arbitrate exactly)."""
    out = np.empty(g.shape[0], np.int8)
    for i in range(g.shape[0]):
        c2, _sc, _s2, epsc2, err, _scale = geometry(kind, g[i], mu0[i])
        v, e = mode_coupling_discriminant(sigma[i], gamma[i], c2, epsc2, err)
        s = certain_sign(v, e)
        out[i] = -1 if s == -1 else (0 if s == 0 else 1)
    return out


def undamped_flutter(kind: int, g, mu0, sigma, gamma) -> np.ndarray:
    """Boolean array: Disc < 0 at each point (float filter, exact arbitration)."""
    args = [np.ascontiguousarray(a, dtype=np.float64) for a in (g, mu0, sigma, gamma)]
    signs = flutter_signs(kind, *args)
    for i in np.flatnonzero(signs == 0):
        p = [float(a[i]) for a in args]
        signs[i] = -1 if exact.undamped_flutter_2d(kind, *p) else 1
    return signs < 0


def stability_codes(model: str, kind: int, regime: np.ndarray, point_values) -> np.ndarray:
    """The verdict (int8) at each point from its exact ``regime`` code.

    ``point_values(indices)`` returns the parameters (g, mu0, sigma, beta, gamma) at
    the given flat indices: only the 2-DOF spiral_out points need them."""
    codes = _FROM_REGIME[regime]
    if model != "2d":
        return codes
    todo = np.flatnonzero(regime == R.SPIRAL_OUT)
    if todo.size:
        g, mu0, sigma, beta, gamma = point_values(todo)
        flutter = undamped_flutter(kind, g, mu0, sigma, gamma)
        damped = np.where(beta > 0, DAMPING_DESTABILISED, NEGATIVE_DAMPING).astype(np.int8)
        # beta = 0 and spiral_out is Disc < 0 itself (Eq. 52)
        codes[todo] = np.where(flutter | (beta == 0), MODE_COUPLING, damped)
    return codes


def damping_ratio(growth: np.ndarray, frequency: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """zeta = -Re/|lambda| of the leading eigenvalue, from its real part (``growth``) and
    |imaginary part| (``frequency``); +0.0 where marginal, NaN where they are NaN."""
    with np.errstate(invalid="ignore"):
        return np.add(np.negative(growth) / np.hypot(growth, frequency), 0.0, out=out)
