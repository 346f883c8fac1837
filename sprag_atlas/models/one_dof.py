"""The 1-DOF dynamic sprag model (Sec. 2.1 and 3.1, Eqs. 5-17 and 37-46).

A mass on a belt, held by a lateral spring k2 and a spring k inclined at theta,
pressed by a pre-load L (Fig. 1b).  With mu = mu0 - C_mu * xdot (Eq. 7) and the
dimensionless time tau = t*sqrt(k2/m), the linearisation about steady sliding is
(Eq. 13)

    u'' + beta*(1 + delta)/(1 + eps*delta) * u' + (1 + eps*delta) * u = 0,

    beta = C_mu L / sqrt(m k2)   (Eq. 14),   delta = (k/k2) cos^2(theta) = cos^2(theta)/sigma (Eq. 15),
    N/L = (1 + delta)/(1 + eps*delta)   (Eq. 17).

Derivation check (ours): the damping coefficient is C_mu*N0 with N0 = L + k x0 sin cos
(Eq. 6), and N0/L = (k cos^2 + k2)/(eps k cos^2 + k2) because
eps k cos^2 + mu0 k sin cos = k cos^2; this reproduces Eqs. 13 and 17 as printed.

In the geometry quantities of :mod:`.geometry` (c2 = cos^2, epsc2 = eps*cos^2) we
multiply through by sigma > 0 and use

    S1 = sigma*(1 + eps*delta) = sigma + epsc2          (sign: Eq. 37, Case I iff S1 <= 0)
    1 + delta = (sigma + c2)/sigma,   b = beta*(sigma + c2)/S1   (damping),   E = S1/sigma
    D*E^2*sigma^3 = beta^2 (sigma + c2)^2 sigma - 4 S1^3  (sign of the discriminant of Eq. 38)

so that theta = 90 deg (eps -> -inf) is an ordinary point (c2 = epsc2 = 0, E = 1).
The roots of Eq. 38 are formed without cancellation (the larger-magnitude root
first, the other as E/q), and b^2 - 4E is never formed when it could overflow.

Cases (Eqs. 39-46), with the sign of D decided exactly:
I  no steady sliding: S1 <= 0;  II source: beta < 0, D >= 0;  III sink: beta > 0, D >= 0;
IV spiral-in: beta > 0, D < 0;  V spiral-out: beta < 0, D < 0;  beta = 0: a centre (marginal).
On D = 0 (critical damping) the double root is real: II or III.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import regimes as R
from .criteria import U, add, certain_sign, mul, scale
from .geometry import GEOMETRY_ERROR_ULPS, geometry

NAN = np.nan
#: a root whose relative condition number exceeds this is flagged ``ill_conditioned``:
#: a relative change of one ulp in the inputs can move it by more than ~1e-13.
ILL_CONDITIONED_KAPPA = 1.0e3


@njit(nogil=True, cache=True, inline="always")
def sprag_quantity(sigma, epsc2, epsc2_err):
    """S1 = sigma*(1 + eps*delta) and its error bound (Eq. 16 times sigma)."""
    return add(sigma, 0.0, epsc2, epsc2_err)


@njit(nogil=True, cache=True, inline="always")
def discriminant_sign(sigma, beta, c2, s1, s1_err):
    """Certain sign of beta^2 (sigma + c2)^2 sigma - 4 S1^3 (Eqs. 40/42), 0 if undecided."""
    a, ea = add(sigma, 0.0, c2, GEOMETRY_ERROR_ULPS * U * c2)
    bb, eb = mul(beta, 0.0, a, ea)
    bb2, eb2 = mul(bb, eb, bb, eb)
    t1, e1 = mul(bb2, eb2, sigma, 0.0)
    s2, es2 = mul(s1, s1_err, s1, s1_err)
    s3, es3 = mul(s2, es2, s1, s1_err)
    t2, e2 = scale(4.0, s3, es3)
    d, ed = add(t1, e1, -t2, e2)
    if not (math.isfinite(d) and math.isfinite(ed)):
        return 0
    return certain_sign(d, ed)


@njit(nogil=True, cache=True, inline="always")
def regime_1d(kind, g, mu0, sigma, beta):
    """Regime code of the 1-DOF model at one point (UNDECIDED if the filter cannot tell)."""
    c2, sc, s2, epsc2, epsc2_err, _ = geometry(kind, g, mu0)
    s1, s1_err = sprag_quantity(sigma, epsc2, epsc2_err)
    sg = certain_sign(s1, s1_err)
    if sg == 0:
        return R.UNDECIDED
    if sg != 1:
        return R.NO_STEADY_SLIDING
    if beta == 0.0:
        return R.MARGINAL
    sd = discriminant_sign(sigma, beta, c2, s1, s1_err)
    if sd == 0:
        return R.UNDECIDED
    real = sd != -1
    if beta < 0.0:
        return R.SOURCE if real else R.SPIRAL_OUT
    return R.SINK if real else R.SPIRAL_IN


@njit(nogil=True, cache=True, inline="always")
def roots_1d(real, sigma, beta, c2, epsc2, scale_epsc2):
    """Both roots of Eq. 38 (sorted by descending Re, then Im), their max condition number.

    ``real`` is the exactly decided sign of the discriminant (True: D >= 0); the
    root formula follows it, so the roots never contradict the label.  Returns
    (re0, im0, re1, im1, kappa) where kappa is the largest relative condition number
    of a root with respect to relative perturbations of the inputs.
    """
    s1 = sigma + epsc2
    e = s1 / sigma  # 1 + eps*delta
    b = beta * ((sigma + c2) / s1)  # beta (1 + delta)/(1 + eps*delta)
    if real:
        # sqrt(D) = |b| sqrt(1 - 4E/b^2), formed without b^2 (no overflow, no cancellation in b)
        t = (4.0 * e / abs(b)) / abs(b)
        sq = abs(b) * math.sqrt(max(1.0 - t, 0.0))
        q = -0.5 * (b + math.copysign(sq, b))
        r = e / q
        if q >= r:
            re0, re1 = q, r
        else:
            re0, re1 = r, q
        im0 = 0.0
        im1 = 0.0
        gap = sq  # |2 lambda + b| for both roots
        m0 = abs(re0)
        m1 = abs(re1)
    else:
        half = 0.5 * b
        w = half / math.sqrt(e)  # b/(2 sqrt(E)), |w| < 1
        im0 = math.sqrt(e) * math.sqrt(max(1.0 - w * w, 0.0))
        re0 = 0.0 - half  # 0 - x turns -0.0 into +0.0 at beta = 0
        re1 = re0
        im1 = -im0
        gap = 2.0 * im0
        m0 = math.hypot(re0, im0)
        m1 = m0
    # condition: d(lambda) = -(lambda db + dE)/(2 lambda + b), with the relative
    # condition numbers of E = S1/sigma and of b with respect to the inputs
    kappa_e = (sigma + scale_epsc2) / s1 + 1.0
    kappa_b = kappa_e + 2.0
    kappa = 0.0
    if gap > 0.0:
        for m in (m0, m1):
            if m > 0.0:
                k = (m * abs(b) * kappa_b + e * kappa_e) / (m * gap)
                kappa = max(kappa, k)
    else:
        kappa = math.inf
    return re0, im0, re1, im1, kappa


@njit(nogil=True, cache=True, inline="always")
def point_1d(kind, g, mu0, sigma, beta, want_roots):
    """(regime, re0, im0, re1, im1, normal_force_ratio, ill) at one point.

    Eigen outputs are NaN where there is no steady sliding; N/L too (it is negative or
    infinite there, Eq. 17, and means nothing).
    """
    code = regime_1d(kind, g, mu0, sigma, beta)
    c2, sc, s2, epsc2, epsc2_err, scale_epsc2 = geometry(kind, g, mu0)
    if code == R.NO_STEADY_SLIDING:
        return code, NAN, NAN, NAN, NAN, NAN, 0
    s1 = sigma + epsc2
    if code == R.UNDECIDED and not s1 > 0.0:
        return code, NAN, NAN, NAN, NAN, NAN, 1
    nl = (sigma + c2) / s1
    if not want_roots:
        return code, NAN, NAN, NAN, NAN, nl, 0
    if code == R.UNDECIDED:
        # near the sprag curve or critical damping: follow the floating-point
        # discriminant; the label is arbitrated exactly afterwards, and the point is
        # ill-conditioned by construction
        b = beta * ((sigma + c2) / s1)
        e = s1 / sigma
        real = (abs(b) / 2.0) / math.sqrt(e) >= 1.0
    else:
        real = code == R.SOURCE or code == R.SINK
    re0, im0, re1, im1, kappa = roots_1d(real, sigma, beta, c2, epsc2, scale_epsc2)
    ill = 1 if (kappa > ILL_CONDITIONED_KAPPA or code == R.UNDECIDED) else 0
    return code, re0, im0, re1, im1, nl, ill
