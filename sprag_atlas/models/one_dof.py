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

Departure from the printed text: Eqs. 40, 42, 44 and 46 give the real/complex
threshold as |beta| = 2(1 + eps delta)^{3/2}/(1 + delta)^2; the discriminant of Eq. 38,
b^2 - 4E with b = beta(1 + delta)/E, vanishes at |beta| = 2(1 + eps delta)^{3/2}/(1 + delta)
(one power of 1 + delta, not two), which is what we use -- and what the dimensional
eigen-solve in the tests confirms.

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
from .criteria import U
from .geometry import GEOMETRY_ERROR_ULPS

NAN = np.nan
#: a root whose relative condition number exceeds this is flagged ``ill_conditioned``:
#: a relative change of one ulp in the inputs can move it by more than ~1e-13.
ILL_CONDITIONED_KAPPA = 1.0e3


_SAFE = 1.0 + 1e-12
_TINY = 1e-290
_GERR = GEOMETRY_ERROR_ULPS * U


@njit(nogil=True, cache=True, error_model="numpy", inline="always")
def criteria_1d(c2, epsc2, epsc2_err, sigma, beta):
    """(code, S1, sigma + c2): the label from the filtered exact-sign criteria.

    S1 = sigma (1 + eps delta) decides Case I (Eq. 37); the sign of
    D E^2 sigma^3 = beta^2 (sigma + c2)^2 sigma - 4 S1^3 separates real from complex
    roots (Eqs. 40, 42).  Each carries a rigorous rounding-error bound, written out
    inline (as in :mod:`.criteria`) so the caller's loop stays branch-free; where a
    bound straddles zero the code is UNDECIDED, for exact arbitration.
    """
    s1 = sigma + epsc2
    e1 = epsc2_err + U * abs(s1)
    # bitwise & and | rather than and/or: no short-circuit branches, so loops vectorise
    pos = (s1 > e1 * _SAFE) & (s1 > _TINY)
    neg = ((s1 < -e1 * _SAFE) & (s1 < -_TINY)) | ((s1 == 0.0) & (e1 == 0.0))
    a = sigma + c2
    ea = _GERR * c2 + U * a
    bb = beta * a
    eb = abs(beta) * ea + U * abs(bb)
    bb2 = bb * bb
    eb2 = 2.0 * abs(bb) * eb + eb * eb + U * bb2
    t1 = bb2 * sigma
    et1 = sigma * eb2 + U * t1
    sq1 = s1 * s1
    es = 2.0 * abs(s1) * e1 + e1 * e1 + U * sq1
    cu = sq1 * s1
    ec = sq1 * e1 + abs(s1) * es + es * e1 + U * abs(cu)
    d = t1 - 4.0 * cu
    ed = et1 + 4.0 * ec + U * abs(d)
    dreal = ((d > ed * _SAFE) & (d > _TINY)) | ((d == 0.0) & (ed == 0.0))
    dcplx = (d < -ed * _SAFE) & (d < -_TINY)
    if beta < 0.0:
        lab = R.SOURCE if dreal else (R.SPIRAL_OUT if dcplx else R.UNDECIDED)
    else:
        lab = R.SINK if dreal else (R.SPIRAL_IN if dcplx else R.UNDECIDED)
    if beta == 0.0:
        lab = R.MARGINAL
    code = R.NO_STEADY_SLIDING if neg else (lab if pos else R.UNDECIDED)
    return code, s1, a


# rows of the input buffer (see kernels._fill_rows) and of the output buffer
ROW_C2, ROW_SC, ROW_S2, ROW_EPSC2, ROW_ERR, ROW_SCALE, ROW_MU0, ROW_SIGMA, ROW_BETA, ROW_GAMMA = range(10)
OUT_CODE, OUT_NL, OUT_RE0, OUT_RE1, OUT_IM0, OUT_KAPPA = range(6)


@njit(nogil=True, cache=True, inline="always")
def ill_conditioned(code, kappa):
    """1 where a root's relative condition number exceeds ILL_CONDITIONED_KAPPA (or is
    NaN) or the label needed exact arbitration; 0 where there is no steady sliding."""
    if code == R.NO_STEADY_SLIDING:
        return 0
    if code == R.UNDECIDED or not kappa <= ILL_CONDITIONED_KAPPA:
        return 1
    return 0


@njit(nogil=True, cache=True, error_model="numpy", inline="always")
def row_1d_regime(rows, out, n):
    """Labels and N/L for one row: out[OUT_CODE], out[OUT_NL] (branch-free, vectorised)."""
    for j in range(n):
        code, s1, a = criteria_1d(rows[ROW_C2, j], rows[ROW_EPSC2, j], rows[ROW_ERR, j],
                                  rows[ROW_SIGMA, j], rows[ROW_BETA, j])
        out[OUT_CODE, j] = code
        exists = (code != R.NO_STEADY_SLIDING) & (s1 > 0.0)
        out[OUT_NL, j] = a / s1 if exists else NAN


@njit(nogil=True, cache=True, error_model="numpy", inline="always")
def row_1d_full(rows, out, n):
    """Labels, N/L, both roots of Eq. 38 and their condition number for one row.

    Both root formulas are evaluated and the one the exact label asks for is kept, so
    the roots never contradict the label; the loop is branch-free and vectorised.
    """
    for j in range(n):
        sigma = rows[ROW_SIGMA, j]
        beta = rows[ROW_BETA, j]
        code, s1, a = criteria_1d(rows[ROW_C2, j], rows[ROW_EPSC2, j], rows[ROW_ERR, j],
                                  sigma, beta)
        exists = (code != R.NO_STEADY_SLIDING) & (s1 > 0.0)
        e = s1 / sigma  # 1 + eps delta
        b = beta * (a / s1)  # beta (1 + delta)/(1 + eps delta)
        rt = math.sqrt(e)
        # real pair: sqrt(D) = |b| sqrt(1 - 4E/b^2) without forming b^2; q, then E/q
        ab = abs(b)
        t = (4.0 * e / ab) / ab
        sq = ab * math.sqrt(max(1.0 - t, 0.0))
        q = -0.5 * (b + math.copysign(sq, b))
        r = e / q
        # complex pair: -b/2 +- i sqrt(E) sqrt(1 - (b/(2 sqrt E))^2)
        half = 0.5 * b
        w = half / rt
        im = rt * math.sqrt(max(1.0 - w * w, 0.0))
        re = 0.0 - half  # +0.0 at beta = 0
        use_real = (code == R.SOURCE) | (code == R.SINK) | ((code == R.UNDECIDED) & (ab * 0.5 >= rt))
        re0 = max(q, r) if use_real else re
        re1 = min(q, r) if use_real else re
        im0 = 0.0 if use_real else im
        gap = sq if use_real else 2.0 * im
        m0 = abs(re0) if use_real else math.sqrt(re * re + im * im)
        m1 = abs(re1) if use_real else m0
        # relative condition numbers: d lambda = -(lambda db + dE)/(2 lambda + b), with
        # the conditioning of E = S1/sigma and of b with respect to the inputs
        ke = (sigma + rows[ROW_SCALE, j]) / s1 + 1.0
        kb = ke + 2.0
        k0 = (m0 * ab * kb + e * ke) / (m0 * gap)
        k1 = (m1 * ab * kb + e * ke) / (m1 * gap)
        out[OUT_CODE, j] = code
        out[OUT_NL, j] = a / s1 if exists else NAN
        out[OUT_RE0, j] = re0 if exists else NAN
        out[OUT_RE1, j] = re1 if exists else NAN
        out[OUT_IM0, j] = im0 if exists else NAN
        # the flag itself is set in the scatter loop: a boolean formed here stops LLVM
        # from vectorising this loop
        out[OUT_KAPPA, j] = max(k0, k1)
