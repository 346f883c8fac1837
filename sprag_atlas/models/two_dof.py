"""The 2-DOF dynamic sprag model (Sec. 2.2 and 3.2, Eqs. 22-36 and 47-52).

The mass also moves vertically, on a contact spring kc (Fig. 3); gamma = kc/k,
sigma = k2/k, delta = cos^2(theta)/sigma.  Linearised about steady sliding, with the
dimensionless time tau = t*sqrt(k2/m) (Eqs. 31-32):

    u'' + b u' + K11 u + K12 v = 0,        v'' + K21 u + K22 v = 0,
    K11 = 1 + delta,  K12 = (sin cos + mu0 gamma)/sigma,
    K21 = sin cos / sigma,  K22 = (sin^2 + gamma)/sigma,
    b = beta (1 + delta)/E2,   E2 = 1 + eps*delta + sin^2/gamma   (Eq. 35),
    N/L = (1 + delta)/E2                                          (Eq. 36).

We re-derived Eqs. 24-36 from the forces of Eqs. 22-23 (N = -kc y, friction mu N on
x, mu = mu0 - C_mu xdot): they hold as printed, with damping C_mu N0.

Characteristic polynomial (ours; det of [[l^2 + b l + K11, K12], [K21, l^2 + K22]]):

    p(l) = l^4 + b l^3 + a2 l^2 + b K22 l + a0,
    a2 = K11 + K22 = (1 + gamma + sigma)/sigma,
    a0 = K11 K22 - K12 K21 = gamma E2 / sigma.

At beta = 0 the roots are l^2 = -kappa with kappa the eigenvalues of K (Eq. 49):
kappa = [(1 + gamma + sigma) +- sqrt(Disc)]/(2 sigma),
Disc = (1 + gamma - sigma)^2 + 4 sigma (sigma - gamma eps) delta (Eq. 48's radicand),
so Case I_2D is a0 <= 0 (Eq. 47), II_2D (marginal) Disc >= 0, III_2D (mode-coupling
flutter, spiral_out) Disc < 0 (Eqs. 50-52).  (Eq. 48's "equivalent" form holds where
Disc >= 0, which a0 <= 0 implies.)

For beta != 0, Routh-Hurwitz on p: a3 = b, a1 = b K22, and the third Hurwitz
determinant reduces exactly to

    a3 a2 a1 - a1^2 - a3^2 a0 = b^2 K12 K21,

so steady sliding is asymptotically stable iff beta > 0 and C = K12 K21 > 0, i.e.
sin cos (sin cos + mu0 gamma) > 0.  For beta > 0 and C < 0 the instability is
oscillatory (p(x) >= a0 > 0 for real x >= 0, so no real root is positive): spiral_out.
C = 0 (theta = 0 or 90 deg, or sin cos = -mu0 gamma) decouples a mode with Re = 0:
marginal.  The remaining question -- is the rightmost root real or complex? -- is
read off the computed roots, certified by first-order error bounds, and arbitrated
exactly (:mod:`.exact`) when the bounds cannot tell.

In the geometry quantities (c2, sc, s2, epsc2 = eps*c2), multiplying by sigma*gamma:
S2 = sigma gamma E2 = sigma gamma + gamma epsc2 + sigma s2, and
Disc = (1 + gamma - sigma)^2 + 4 sigma c2 - 4 gamma epsc2.
"""

from __future__ import annotations

import math

import numpy as np

from . import regimes as R
from ._cache import njit
from .criteria import EXACT_ZERO, U, add, certain_sign, mul, scale
from .geometry import GEOMETRY_EPS, GEOMETRY_ERROR_ULPS
from .geometry_kernels import geometry
from .one_dof import ILL_CONDITIONED_KAPPA
from .roots import backward_stable, quartic_factor, refine_factors, roots_from_factors

NAN = np.nan
_GERR = GEOMETRY_ERROR_ULPS * U


@njit(nogil=True, cache=True, inline="always")
def sprag_quantity_2d(sigma, gamma, c2, s2, epsc2, epsc2_err):
    """S2 = sigma*gamma*(1 + eps*delta + sin^2/gamma) (Eq. 35), its error bound and scale."""
    t1, e1 = mul(sigma, 0.0, gamma, 0.0)
    t2, e2 = mul(gamma, 0.0, epsc2, epsc2_err)
    t3, e3 = mul(sigma, 0.0, s2, _GERR * s2)
    v, e = add(t1, e1, t2, e2)
    v, e = add(v, e, t3, e3)
    return v, e


@njit(nogil=True, cache=True, inline="always")
def mode_coupling_discriminant(sigma, gamma, c2, epsc2, epsc2_err):
    """Disc = (1 + gamma - sigma)^2 + 4 sigma c2 - 4 gamma epsc2 and its error bound."""
    p, ep = add(1.0, 0.0, gamma, 0.0)
    p, ep = add(p, ep, -sigma, 0.0)
    p2, ep2 = mul(p, ep, p, ep)
    t, et = mul(sigma, 0.0, c2, _GERR * c2)
    t, et = scale(4.0, t, et)
    w, ew = mul(gamma, 0.0, epsc2, epsc2_err)
    w, ew = scale(4.0, w, ew)
    v, e = add(p2, ep2, t, et)
    v, e = add(v, e, -w, ew)
    return v, e


@njit(nogil=True, cache=True, inline="always")
def coupling_sign(mu0, gamma, sc):
    """Certain sign of C = K12*K21, i.e. of sc*(sc + mu0*gamma); 0 if undecided, 2 if zero."""
    if sc == 0.0:
        return EXACT_ZERO  # the sign of the computed sc is exact (see geometry)
    if sc > 0.0:
        return 1
    m, em = mul(mu0, 0.0, gamma, 0.0)
    v, e = add(sc, _GERR * abs(sc), m, em)
    s = certain_sign(v, e)
    if s == 0:
        return 0
    if s == EXACT_ZERO:
        return EXACT_ZERO
    return -s  # sc < 0


@njit(nogil=True, cache=True, inline="always")
def coefficients_2d(sigma, beta, gamma, c2, s2, s2val):
    """(a3, a2, a1, a0) of p, K22 and 1/sigma; ``s2val`` is S2.

    Two divisions (1/sigma, 1/S2) serve all five quantities: the products add a
    rounding or two to each coefficient, which the error bounds include."""
    inv_sigma = 1.0 / sigma
    inv_s2 = 1.0 / s2val
    b = beta * (gamma * (sigma + c2) * inv_s2)
    a2 = (1.0 + gamma + sigma) * inv_sigma
    k22 = (s2 + gamma) * inv_sigma
    a1 = b * k22
    a0 = s2val * inv_sigma * inv_sigma
    return b, a2, a1, a0, k22, inv_sigma


# Relative error bounds on the coefficients of p: the ``eta`` of the certified tests
# below (real_root_count, leading_root_real_two_real, _root_error_bound).  To first
# order, a coefficient formed by coefficients_2d from inputs with relative errors of
# a few U is off by (kappa + r) U relative, where kappa is its condition number with
# respect to the inputs and r counts the roundings made in forming it, to which the
# root solver's backward error (also a multiple of U) is added:
# - b, a1 and a0 all pass through S2 = sigma gamma + gamma epsc2 + sigma s2, whose
#   condition is (sum of the terms' magnitudes)/|S2|, with epsc2's magnitude taken
#   as geometry's scale_epsc2 (>= |epsc2| and >= its change per relative change of
#   eps or theta and mu0); a0 = S2/sigma^2 adds 2 for sigma^2, hence
#   kappa_a0 = (sigma gamma + gamma scale_epsc2 + sigma s2)/|S2| + 2, computed in
#   point_2d_geometry and used for all three;
# - a2 = (1 + gamma + sigma)/sigma has no cancellation: kappa = 0, roundings only.
# r = 20 (16 for a0) and the margin of 4 on the whole are the counts chosen when the
# bounds were written (commit 7629e65: "their conditioning with respect to the inputs
# plus the solver's backward error, with a margin of 4"); they are kept bit for bit.
# The root-count and Hurwitz tests take one eta for all four coefficients, b's.
_ETA_MARGIN = 4.0
_ETA_ULPS = 20.0
_ETA_ULPS_A0 = 16.0


@njit(nogil=True, cache=True, inline="always")
def coefficient_eta(kappa_a0, ulps=_ETA_ULPS):
    """Bound on the relative error of a coefficient of p: 4 U (kappa_a0 + ulps) (above)."""
    return _ETA_MARGIN * U * (kappa_a0 + ulps)


@njit(nogil=True, cache=True, inline="always")
def _root_error_bound(i, coef, eta, rr, ri):
    """First-order bound sum_k eta_k |a_k||l_i|^k / |p'(l_i)| on root i (inf at a multiple root).

    |p'(l_i)| = prod_{j != i} |l_i - l_j| for the monic p; formed from squared moduli
    (one square root, no complex arithmetic).  ``coef``, ``eta``, ``rr``, ``ri`` are
    4-tuples (a0..a3; real and imaginary parts).
    """
    d2 = 1.0
    for j in range(4):
        if j != i:
            xr = rr[i] - rr[j]
            xi = ri[i] - ri[j]
            d2 *= xr * xr + xi * xi
    m = math.sqrt(rr[i] * rr[i] + ri[i] * ri[i])
    num = eta[0] * abs(coef[0]) + m * (eta[1] * abs(coef[1]) + m * (
        eta[2] * abs(coef[2]) + m * eta[3] * abs(coef[3])))
    return num / math.sqrt(d2) if d2 > 0.0 else math.inf


@njit(nogil=True, cache=True, inline="always")
def real_root_count(b, a2, k22, a0, eta):
    """Certified number of real roots of p = l^4 + b l^3 + a2 l^2 + b K22 l + a0: 0, 2, 4 or -1.

    From the signs of the discriminant Delta of p and, where Delta > 0, of
    P = 8 a2 - 3 b^2 and D = 64 a0 - 16 a2^2 + 16 b^2 a2 - 16 b^2 K22 - 3 b^4 (the
    classical invariants of a quartic): Delta < 0 two real roots; Delta > 0 four
    (P < 0 and D < 0) or none (P > 0 or D > 0).  With a1 = b K22 the discriminant is
    a cubic in B = b^2 (ours, from the general 16-term formula):

        Delta = Q0 + B Q1 + B^2 Q2 + B^3 Q3,
        Q0 = 16 a0 (a2^2 - 4 a0)^2,
        Q1 = -192 k a0^2 + 144 a2 k^2 a0 + 144 a2 a0^2 - 80 a2^2 k a0 - 4 a2^3 k^2 - 4 a2^3 a0,
        Q2 = -27 k^4 - 6 k^2 a0 + 18 a2 k^3 - 27 a0^2 + 18 a2 k a0 + a2^2 k^2,
        Q3 = -4 k^3          (k = K22).

    At b = 0, Delta = Q0 >= 0 and P > 0: no real roots, the undamped modes.  A sign is
    certain only where the value exceeds a bound on its error -- rounding plus the
    coefficients' own relative error ``eta`` times the degree; otherwise -1.
    """
    k = k22
    d = a0
    bb = b * b
    a22 = a2 * a2
    k2 = k * k
    d2 = d * d
    w = a22 - 4.0 * d
    q0 = 16.0 * d * w * w
    m0 = 16.0 * d * (a22 + 4.0 * d) ** 2
    u1 = -192.0 * k * d2
    u2 = 144.0 * a2 * k2 * d
    u3 = 144.0 * a2 * d2
    u4 = -80.0 * a22 * k * d
    u5 = -4.0 * a22 * a2 * k2
    u6 = -4.0 * a22 * a2 * d
    q1 = (u1 + u2) + (u3 + u4) + (u5 + u6)
    m1 = abs(u1) + abs(u2) + abs(u3) + abs(u4) + abs(u5) + abs(u6)
    v1 = -27.0 * k2 * k2
    v2 = -6.0 * k2 * d
    v3 = 18.0 * a2 * k2 * k
    v4 = -27.0 * d2
    v5 = 18.0 * a2 * k * d
    v6 = a22 * k2
    q2 = (v1 + v2) + (v3 + v4) + (v5 + v6)
    m2 = abs(v1) + abs(v2) + abs(v3) + abs(v4) + abs(v5) + abs(v6)
    q3 = -4.0 * k2 * k
    disc = q0 + bb * (q1 + bb * (q2 + bb * q3))
    mag = m0 + bb * (m1 + bb * (m2 + bb * abs(q3)))
    err = mag * (40.0 * U + 8.0 * eta)
    if not (abs(disc) > err and mag < 1e300):
        return -1
    if disc < 0.0:
        return 2
    pv = 8.0 * a2 - 3.0 * bb
    pe = (8.0 * a2 + 3.0 * bb) * (4.0 * U + 3.0 * eta)
    dv = 64.0 * d - 16.0 * a22 + 16.0 * bb * (a2 - k) - 3.0 * bb * bb
    de = (64.0 * d + 16.0 * a22 + 16.0 * bb * (a2 + k) + 3.0 * bb * bb) * (8.0 * U + 5.0 * eta)
    if pv > pe or dv > de:
        return 0
    if pv < -pe and dv < -de:
        return 4
    return -1


_HURWITZ_MAX_NEWTON = 40


@njit(nogil=True, cache=True)
def leading_root_real_two_real(b, a2, a1, a0, eta):
    """With exactly two real roots certified: is the rightmost root real? +1, -1 or 0.

    At the largest real root r1 (found by Newton from a point right of it: 0 for
    b > 0, |b| for b < 0, where p > 0 and p' > 0), every other root lies left of r1
    iff the deflated cubic p(r1 + z)/z = z^3 + (p3/6) z^2 + (p2/2) z + p1 is Hurwitz
    (p1, p2, p3: the first three derivatives of p at r1), i.e., p1 > 0 being automatic,
    iff

        p3 > 0   and   h = p3 p2 - 12 p1 > 0                         (ours).

    The boundary h = 0 is where the complex pair's real part equals r1.  A Newton
    iterate that crosses a root, stalls, or converges to a root with p' <= 0 (the other
    real root) returns 0.  The signs are certain only beyond a bound on the errors:
    r1's own uncertainty (residual and coefficient errors ``eta`` over p1), times the
    slopes dh/dx = 12 p2 + p3^2 and dp3/dx = 24, plus rounding.
    """
    x = 0.0 if b > 0.0 else -b
    conv = False
    for _ in range(_HURWITZ_MAX_NEWTON):
        pv = (((x + b) * x + a2) * x + a1) * x + a0
        p1 = ((4.0 * x + 3.0 * b) * x + 2.0 * a2) * x + a1
        ax = abs(x)
        mag = (((ax + abs(b)) * ax + a2) * ax + abs(a1)) * ax + a0
        if not (p1 > 0.0):
            return 0
        if abs(pv) <= 8.0 * U * mag:
            conv = True
            break
        if pv < 0.0:
            return 0  # crossed a root: not the monotone regime
        x_new = x - pv / p1
        if not (x_new < x):
            return 0
        x = x_new
    if not conv:
        return 0
    p1 = ((4.0 * x + 3.0 * b) * x + 2.0 * a2) * x + a1
    p2 = (12.0 * x + 6.0 * b) * x + 2.0 * a2
    p3 = 24.0 * x + 6.0 * b
    ax = abs(x)
    mag = (((ax + abs(b)) * ax + a2) * ax + abs(a1)) * ax + a0
    # uncertainty of r1: the residual (rounding) and the coefficients' own errors
    delta = mag * (16.0 * U + 2.0 * eta) / p1
    if not delta <= 1e-6 * max(ax, abs(b)):
        return 0
    m1 = ((4.0 * ax + 3.0 * abs(b)) * ax + 2.0 * a2) * ax + abs(a1)
    m2 = (12.0 * ax + 6.0 * abs(b)) * ax + 2.0 * a2
    m3 = 24.0 * ax + 6.0 * abs(b)
    e3 = 24.0 * delta + m3 * (4.0 * U + eta)
    if p3 < -e3:
        return -1
    if not p3 > e3:
        return 0
    h = p3 * p2 - 12.0 * p1
    eh = (12.0 * abs(p2) + p3 * p3) * 2.0 * delta + (m3 * m2 + 12.0 * m1) * (8.0 * U + 2.0 * eta)
    if h > eh:
        return 1
    if h < -eh:
        return -1
    return 0


@njit(nogil=True, cache=True, inline="always")
def _leading_is_real(rr, ri, err):
    """+1 leading root certainly real, -1 certainly complex, 0 undecided."""
    lead_real = ri[0] == 0.0
    if lead_real:
        for j in range(1, 4):
            dr = rr[0] - rr[j]
            di = ri[0] - ri[j]
            if math.sqrt(dr * dr + di * di) <= err[0] + err[j]:
                return 0
            if ri[j] != 0.0 and rr[j] + err[j] >= rr[0] - err[0]:
                return 0
        return 1
    if abs(ri[0]) <= err[0]:
        return 0
    for j in range(2, 4):
        if ri[j] == 0.0 and rr[j] + err[j] >= rr[0] - err[0]:
            return 0
    return -1


@njit(nogil=True, cache=True, inline="always")
def point_2d_geometry(c2, sc, s2, epsc2, epsc2_err, scale_epsc2, mu0, sigma, beta, gamma,
                      want_roots, kind):
    """(regime, normal_force_ratio, ill, has_roots, roots) at one point.

    The labels come from the exact-sign criteria here; only where they leave the
    rightmost root's type open (two real roots and a complex pair), or where roots
    are asked for, is :func:`roots_2d` called -- a separate, non-inlined function, so
    that the regime-only path stays short (inlining the root code into it made the
    common path four times slower).  ``roots`` is an 8-tuple (re0, im0, ..., re3,
    im3), sorted by descending real then imaginary part; it is meaningful only where
    ``has_roots`` (steady sliding exists and roots were asked for).  No arrays pass
    between the functions, so no reference counting happens per point.
    """
    none = (NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN)
    s2v, s2e = sprag_quantity_2d(sigma, gamma, c2, s2, epsc2, epsc2_err)
    sg = certain_sign(s2v, s2e)
    if sg == -1 or sg == EXACT_ZERO:
        return R.NO_STEADY_SLIDING, NAN, 0, False, none
    if sg == 0 and not s2v > 0.0:
        return R.UNDECIDED, NAN, 1, False, none
    inv_s2 = 1.0 / s2v
    nl = gamma * (sigma + c2) * inv_s2
    code = R.UNDECIDED
    # beta > 0 with the sign of C = K12 K21 within rounding: stable or not is open, and
    # the root-type tests below (which take the stability from beta's sign) cannot
    # close it -- left UNDECIDED, for exact arbitration
    c_open = False
    if sg == 1:
        if beta == 0.0:
            dv, de = mode_coupling_discriminant(sigma, gamma, c2, epsc2, epsc2_err)
            sd = certain_sign(dv, de)
            if sd == -1:
                code = R.SPIRAL_OUT
            elif sd != 0:
                code = R.MARGINAL
        elif beta > 0.0:
            cs = coupling_sign(mu0, gamma, sc)
            if cs == -1:
                code = R.SPIRAL_OUT
            elif cs == EXACT_ZERO:
                code = R.MARGINAL
            c_open = cs == 0
    kappa_a0 = (sigma * gamma + gamma * scale_epsc2 + sigma * s2) * abs(inv_s2) + 2.0
    # formed once, for the criteria and roots_2d alike (which the points left
    # undecided here reach too)
    open_type = code == R.UNDECIDED and sg == 1 and beta != 0.0
    if want_roots or (code == R.UNDECIDED and sg == 1):
        b, a2, a1, a0, k22, inv_sigma = coefficients_2d(sigma, beta, gamma, c2, s2, s2v)
    else:
        b = a2 = a1 = a0 = k22 = inv_sigma = NAN
    if open_type:
        # the rightmost root's type: certain without roots when all four roots are
        # complex (it is then a complex pair) or all four are real
        n_real = real_root_count(b, a2, k22, a0, coefficient_eta(kappa_a0))
        unstable = beta < 0.0
        if n_real == 0:
            code = R.SPIRAL_OUT if unstable else R.SPIRAL_IN
        elif n_real == 4:
            code = R.SOURCE if unstable else R.SINK
        elif n_real == 2 and not want_roots:
            lr = leading_root_real_two_real(b, a2, a1, a0, coefficient_eta(kappa_a0))
            if lr == 1:
                code = R.SOURCE if unstable else R.SINK
            elif lr == -1:
                code = R.SPIRAL_OUT if unstable else R.SPIRAL_IN
    if c_open:
        code = R.UNDECIDED
    if not (want_roots or (code == R.UNDECIDED and sg == 1 and not c_open)):
        return code, nl, 0, False, none
    code, ill, roots = roots_2d(c2, sc, s2, epsc2, mu0, sigma, beta, gamma, s2v, kappa_a0, code,
                                sg, kind, (b, a2, a1, a0, k22, inv_sigma, inv_s2))
    if c_open:
        code = R.UNDECIDED
    return code, nl, ill, want_roots, roots


@njit(nogil=True, cache=True, error_model="numpy")
def roots_2d(c2, sc, s2, epsc2, mu0, sigma, beta, gamma, s2v, kappa_a0, code, sg, kind, formed):
    """(code, ill, roots): the four sorted roots, and the label completed from them.

    ``formed``: what the caller has formed already from these inputs, (b, a2, a1, a0,
    K22, 1/sigma) of :func:`coefficients_2d` and 1/S2 (:func:`point_2d_geometry` passes
    its own; formed again here they would be the same numbers).

    Roots from Eq. 49 at beta = 0, else from :func:`structured_factors` polished by
    :func:`modal_refine`.  ``ill`` is the inputs' condition (:func:`input_condition`)
    above ILL_CONDITIONED_KAPPA.  First-order error bounds (coefficient conditioning
    plus the solver's backward error) certify the type of the rightmost root where the
    criteria left it open; what they cannot certify stays UNDECIDED, for exact
    arbitration.
    """
    b, a2, a1, a0, k22, inv_sigma, inv_s2 = formed
    k11 = (sigma + c2) / sigma
    # C = K12 K21, from the inputs (not as K11 K22 - a0, which cancels where C is small)
    cc = (sc + mu0 * gamma) * sc / (sigma * sigma)
    if beta == 0.0:
        r0, i0, r1, i1, r2, i2, r3, i3 = _roots_beta0(sigma, gamma, c2, epsc2, s2v, code)
    else:
        # K11 - K22 from the inputs: the difference of the rounded K11 and K22 loses
        # digits where the modes are close
        dk = ((sigma - s2) + (c2 - gamma)) / sigma
        al1, be1, al2, be2 = modal_factors(b, a2, a1, a0, k11, k22, dk, cc)
        r0, i0, r1, i1, r2, i2, r3, i3 = roots_from_factors(al1, be1, al2, be2)
    rr = (r0, r1, r2, r3)
    ri = (i0, i1, i2, i3)
    if code == R.UNDECIDED and sg == 1 and beta != 0.0:
        coef = (a0, a1, a2, b)
        # relative perturbations of (a0, a1, a2, b): see coefficient_eta
        e1 = coefficient_eta(kappa_a0)
        eta = (coefficient_eta(kappa_a0, _ETA_ULPS_A0), e1, coefficient_eta(0.0), e1)
        err = (_root_error_bound(0, coef, eta, rr, ri), _root_error_bound(1, coef, eta, rr, ri),
               _root_error_bound(2, coef, eta, rr, ri), _root_error_bound(3, coef, eta, rr, ri))
        lr = _leading_is_real(rr, ri, err)
        if lr != 0:
            unstable = beta < 0.0
            if lr == 1:
                code = R.SOURCE if unstable else R.SINK
            else:
                code = R.SPIRAL_OUT if unstable else R.SPIRAL_IN
    kappa = input_condition(kind, c2, sc, s2, epsc2, mu0, sigma, gamma, inv_sigma, inv_s2, b, k11,
                            k22, cc, rr, ri)
    ill = 1 if (kappa > ILL_CONDITIONED_KAPPA or code == R.UNDECIDED) else 0
    return code, ill, (r0, i0, r1, i1, r2, i2, r3, i3)


@njit(nogil=True, cache=True, inline="always")
def geometry_derivatives(kind, c2, sc, s2, epsc2, mu0):
    """d/d ln g and d/d ln mu0 of (c2, sc, epsc2) for the geometry g (eps or theta):
    their change per unit relative perturbation of the inputs (ours, from the formulas
    of :mod:`.geometry`; s2 = 1 - c2 changes by minus c2's change).

    From eps, with h^2 = mu0^2 + (1 - eps)^2 and eps (1 - eps)/h^2 = eps sc/mu0:
    d ln c2/d ln mu0 = 2 s2, d ln c2/d ln eps = 2 eps sc/mu0, d sc/d ln mu0 = sc (s2 - c2),
    d sc/d ln eps = (epsc2/mu0)(s2 - c2), epsc2 = eps c2.  From theta (t in rad):
    d c2 = -2 sc dt, d sc = (c2 - s2) dt, epsc2 = c2 - mu0 sc.
    Returns (dc2_g, dsc_g, de_g, dc2_m, dsc_m, de_m).
    """
    if kind == GEOMETRY_EPS:
        eps = epsc2 / c2  # c2 > 0 from eps (c2 >= 1e-40 in the supported range)
        dc2_g = 2.0 * c2 * eps * sc / mu0
        dsc_g = epsc2 / mu0 * (s2 - c2)
        de_g = epsc2 + eps * dc2_g
        dc2_m = 2.0 * c2 * s2
        dsc_m = sc * (s2 - c2)
        de_m = eps * dc2_m
        return dc2_g, dsc_g, de_g, dc2_m, dsc_m, de_m
    t = math.atan2(math.sqrt(s2), math.copysign(math.sqrt(c2), sc))  # theta in (0, pi)
    dc2_g = -2.0 * sc * t
    dsc_g = (c2 - s2) * t
    return dc2_g, dsc_g, dc2_g - mu0 * dsc_g, 0.0, 0.0, -mu0 * sc


@njit(nogil=True, cache=True, inline="always")
def input_condition(kind, c2, sc, s2, epsc2, mu0, sigma, gamma, inv_s, inv_v, b, k11, k22, cc, rr, ri):
    """Largest relative condition number of the four roots with respect to relative
    perturbations of the inputs (eps or theta, mu0, sigma, beta, gamma):
    max over roots l of sum_p |d l/d ln p| / |l|.

    The roots solve P(l) = (l^2 + b l + K11)(l^2 + K22) - C = 0, so for each input p
    (forward-mode chain rule, signed, so that K11 K22 - C keeps its cancellation near
    the sprag boundary)

        d l/d ln p = -[l (l^2 + K22) b_p + (l^2 + K22) K11_p + (l^2 + b l + K11) K22_p - C_p] / P'(l),

    with q_p = d q/d ln p for q = b, K11, K22, C from the model's formulas.  Near a
    double root P'(l) -> 0 and kappa -> inf: merging modes are ill-conditioned in the
    inputs themselves; a weakly coupled pair of equal frequencies is not (there
    l^2 + K22 and l^2 + b l + K11 are both small where P' is).
    """
    dc2_g, dsc_g, de_g, dc2_m, dsc_m, de_m = geometry_derivatives(kind, c2, sc, s2, epsc2, mu0)
    inv_s2 = inv_s * inv_s
    w = sc + mu0 * gamma
    sc_c = sigma + c2
    # derivatives of (K11, K22, C, ln b) per input: g, mu0, sigma, beta, gamma
    k11_p = (dc2_g * inv_s, dc2_m * inv_s, -c2 * inv_s, 0.0, 0.0)
    k22_p = (-dc2_g * inv_s, -dc2_m * inv_s, -k22, 0.0, gamma * inv_s)
    c_p = (dsc_g * (w + sc) * inv_s2, (dsc_m * (w + sc) + sc * mu0 * gamma) * inv_s2,
           -2.0 * cc, 0.0, sc * mu0 * gamma * inv_s2)
    lb_p = (dc2_g / sc_c - (gamma * de_g - sigma * dc2_g) * inv_v,
            dc2_m / sc_c - (gamma * de_m - sigma * dc2_m) * inv_v,
            sigma / sc_c - (sigma * gamma + sigma * s2) * inv_v,
            1.0,
            1.0 - (sigma * gamma + gamma * epsc2) * inv_v)
    # real arithmetic, 1-norms in the numerator (an overestimate by at most sqrt 2),
    # one root of each conjugate pair (the other has the same condition)
    kappa = 0.0
    for i in range(4):
        x = rr[i]
        y = ri[i]
        if y < 0.0:
            continue
        fr = x * x - y * y + k22
        fi = 2.0 * x * y
        gr = fr - k22 + b * x + k11
        gi = fi + b * y
        ur = (x * fr - y * fi) * b  # b l (l^2 + K22)
        ui = (x * fi + y * fr) * b
        pr = (2.0 * x + b) * fr - 2.0 * y * fi + 2.0 * (x * gr - y * gi)
        pi = (2.0 * x + b) * fi + 2.0 * y * fr + 2.0 * (x * gi + y * gr)
        num = 0.0
        for k in range(5):
            num += (abs(ur * lb_p[k] + fr * k11_p[k] + gr * k22_p[k] - c_p[k])
                    + abs(ui * lb_p[k] + fi * k11_p[k] + gi * k22_p[k]))
        den2 = (x * x + y * y) * (pr * pr + pi * pi)
        if den2 > 0.0:
            kappa = max(kappa, num / math.sqrt(den2))
        elif num > 0.0 or x * x + y * y == 0.0:
            kappa = math.inf
    return kappa


_STRUCTURED_RANGE = 1e150
#: Newton steps of modal_refine: one or two at most points; from the decoupled start
#: near a double root (K11 ~ K22, C ~ -(K11 - K22)^2/4) it can take ~30
_MODAL_NEWTON = 60
#: relative residuals (per equation, against the sum of its terms' moduli) at which
#: modal_refine stops: done, or stalled at rounding level
_MODAL_DONE = 4.0 * U
_MODAL_STALL = 64.0 * U


@njit(nogil=True, cache=True, inline="always")
def structured_factors(b, a2, a1, a0, k11, k22, cc):
    """A real factorisation (alpha1, beta1, alpha2, beta2) of
    p = (l^2 + b l + K11)(l^2 + K22) - C, started at the model's own modes and
    Newton-refined on the quartic's coefficients; the general solver where that does
    not converge.

    Two starting factorisations: the decoupled one (b, K11, 0, K22), exact at C = 0,
    and the undamped modes (Eq. 49) with the damping split between them to first
    order, alpha_i = b (K22 - kappa_j)/(kappa_i - kappa_j), exact at b = 0.  The one
    with the smaller backward error is refined by Newton on the four coefficient
    equations (:func:`.roots.refine_factors`).  This skips the resolvent cubic at most
    points; near-coupled or strongly overdamped points fall back to
    :func:`.roots.quartic_factor`.
    """
    if cc == 0.0:
        return b, k11, 0.0, k22  # decoupled exactly (C = 0: theta = 0 or 90 deg)
    big = max(abs(b), a2, abs(a1), a0)
    if not big < _STRUCTURED_RANGE:
        return quartic_factor(b, a2, a1, a0)
    c = k11 * k22 - a0
    al1, be1, al2, be2 = b, k11, 0.0, k22
    dd = (k11 - k22) ** 2 + 4.0 * c
    if dd > 0.0:
        kb = 0.5 * (k11 + k22 + math.sqrt(dd))
        ks = a0 / kb
        if kb != ks:
            # m1 + m2 = b and m1 ks + m2 kb = b K22 (the l^3 and l coefficients)
            m1 = b * (kb - k22) / (kb - ks)
            m2 = b - m1
            e_dec = abs(c) / max(a0, 1e-300)
            e_mod = abs(m1 * ks + m2 * kb - a1) / max(abs(a1), 1e-300) + abs(m1 * m2) / max(a2, 1e-300)
            if e_mod < e_dec:
                al1, be1, al2, be2 = m1, kb, m2, ks
    ok, al1, be1, al2, be2 = refine_factors(b, a2, a1, a0, al1, be1, al2, be2)
    if ok:
        return al1, be1, al2, be2
    return quartic_factor(b, a2, a1, a0)


@njit(nogil=True, cache=True, inline="always")
def _damping_split(a3, d1, d2, k11, k22, kb, ks):
    """(alpha1, alpha2) of the factors l^2 + alpha_i l + beta_i with beta1 = kb,
    beta2 = ks, from the l^3 and l equations of p = (l^2 + d1 l + K11)(l^2 + d2 l + K22) - C:
    alpha1 = (d1 (kb - K22) + d2 (kb - K11))/(kb - ks), alpha2 = a3 - alpha1."""
    m1 = (d1 * (kb - k22) + d2 * (kb - k11)) / (kb - ks)
    return m1, a3 - m1


@njit(nogil=True, cache=True, inline="always")
def modal_start(a3, a2, a1, a0, d1, d2, k11, k22):
    """A start for :func:`modal_solve` (and the damped model's
    :func:`.two_dof_damped.modal_solve_damped`): the undamped modes with the damping
    split between them to second order (ours).  ``d1``, ``d2``: the dampings of
    p = (l^2 + d1 l + K11)(l^2 + d2 l + K22) - C (the undamped model: d1 = b, d2 = 0),
    ``a3`` = d1 + d2.

    With factors l^2 + alpha_i l + beta_i, the l^3 and l equations give the alphas from
    the betas (:func:`_damping_split`), and the l^2 and l^0 ones make beta1, beta2 the
    roots of x^2 - (a2 - alpha1 alpha2) x + a0.  From the undamped modes
    (alpha1 alpha2 = 0: Eq. 49's kappa) the alphas are right to first order in the
    damping; one more pass through the betas with alpha1 alpha2 from them makes them
    right to second order.  Where the undamped modes are coupled (kappa = m +- i y
    complex, mode-coupling flutter at beta = 0) the factors are l^2 -+ 2P l + R with
    R = |kappa| = sqrt(a0), P^2 = (R - m)/2 = y^2/(2 (R + m)), the damping a3 split
    equally.  The decoupled factorisation (d1, K11, d2, K22), exact at C = 0, where its
    backward error is the smaller.
    """
    c = k11 * k22 - a0
    dd = (k11 - k22) ** 2 + 4.0 * c
    e_dec = abs(c) / max(a0, 1e-300)
    if dd > 0.0:
        kb = 0.5 * (k11 + k22 + math.sqrt(dd))
        ks = a0 / kb
        if kb != ks:
            m1, m2 = _damping_split(a3, d1, d2, k11, k22, kb, ks)
            sb = a2 - m1 * m2
            q = sb * sb - 4.0 * a0
            if sb > 0.0 and q > 0.0:
                kb2 = 0.5 * (sb + math.sqrt(q))
                ks2 = a0 / kb2
                if kb2 != ks2:
                    kb, ks = kb2, ks2
                    m1, m2 = _damping_split(a3, d1, d2, k11, k22, kb, ks)
            e_mod = (abs(m1 * ks + m2 * kb - a1) / max(abs(a1), 1e-300)
                     + abs(m1 * m2 + kb + ks - a2) / max(a2, 1e-300))
            if e_mod < e_dec:
                return m1, kb, m2, ks
    elif dd < 0.0:
        r = math.sqrt(a0)
        pp = 2.0 * math.sqrt(-0.125 * dd / (r + 0.5 * (k11 + k22)))
        m1 = 0.5 * a3 + pp
        m2 = 0.5 * a3 - pp
        e_mod = abs(a3 * r - a1) / max(abs(a1), 1e-300) + abs(2.0 * r + m1 * m2 - a2) / max(a2, 1e-300)
        if e_mod < e_dec:
            return m1, r, m2, r
    return d1, k11, d2, k22


@njit(nogil=True, cache=True, error_model="numpy")
def modal_factors(b, a2, a1, a0, k11, k22, dk, cc):
    """The factorisation of p that the roots come from: :func:`modal_solve` from
    :func:`modal_start`; where that does not converge to a perturbed normal mode,
    :func:`structured_factors` polished by :func:`modal_refine`.

    Both end at the modal form's fixed point where it converges; the direct start
    saves the Newton steps on the coefficients (:func:`.roots.refine_factors`), two or
    three at most points, that served only as a start for the polish.  Its result is
    kept only where it is also backward stable in the coefficients (the test of
    :func:`.roots.refine_factors`): far from its start, the modal form's own stopping
    test (rounding level relative to its terms) can pass where large terms cancel, e.g.
    a strongly overdamped factor, and the roots are then less accurate than the
    coefficients allow.
    """
    if cc != 0.0 and max(abs(b), a2, abs(a1), a0) < _STRUCTURED_RANGE:
        al1, be1, al2, be2 = modal_start(b, a2, a1, a0, b, 0.0, k11, k22)
        ok, al1, be1, al2, be2 = modal_solve(b, k11, k22, dk, cc, a0, al1, be1, al2, be2)
        if ok and backward_stable(b, a2, a1, a0, al1, be1, al2, be2):
            return al1, be1, al2, be2
    al1, be1, al2, be2 = structured_factors(b, a2, a1, a0, k11, k22, cc)
    return modal_refine(b, k11, k22, dk, cc, a0, al1, be1, al2, be2)


@njit(nogil=True, cache=True, inline="always")
def modal_refine(b, k11, k22, dk, cc, a0, al1, be1, al2, be2):
    """:func:`modal_solve`'s factors where it converged, else the given ones."""
    _ok, al1, be1, al2, be2 = modal_solve(b, k11, k22, dk, cc, a0, al1, be1, al2, be2)
    return al1, be1, al2, be2


@njit(nogil=True, cache=True, error_model="numpy")
def modal_solve(b, k11, k22, dk, cc, a0, al1, be1, al2, be2):
    """Polish a factorisation of p in the model's own variables (a modal perturbation form).

    The quartic's coefficients a2 = K11 + K22, a1 = b K22, a0 = K11 K22 - C round away
    what a weakly coupled mode keeps: its damping alpha ~ b C/(K11 - K22)^2 and its
    stiffness shift ~ C/(K11 - K22) sit below the rounding of a2 and a0.  Here the
    normal mode's factor is l^2 + alpha2 l + (K22 + d2), the belt-wise one
    l^2 + alpha1 l + beta1 with alpha1 = b - alpha2 (so the l^3 equation holds by
    construction and alpha2 can lie far below the rounding of b), and beta1 = K11 + d1
    where |d1| <= K11/2.  The residuals of the other three coefficient equations are
    then (ours)

        s2 = -(d1 + d2 + alpha1 alpha2),
        s1 = -(alpha2 (K11 - K22) + alpha1 d2 + alpha2 d1),
        s0 = -(C + (K11 - K22) d2 + d1 d2 - K22 alpha1 alpha2)   (l^0 minus K22 l^2),

    sums of small terms only, so Newton fixes alpha2, d1, d2 to relative accuracy
    however small they are (the resultant form of :func:`.roots.newton_correction`
    cancels when one factor is strongly overdamped, so the step is solved here).  Where beta1 is far from K11 (near the sprag
    boundary, a0 -> 0) beta1 itself is the unknown, with s2 = (K11 - beta1) - d2 -
    alpha1 alpha2, s1 = -(alpha1 d2 + alpha2 (beta1 - K22)), s0 = a0 - beta1 (K22 + d2)
    (a0 from S2, Eq. 35, accurate there).  Kept only where Newton converged with
    |d2| <= K22/2 (the factor is the normal mode, perturbed); elsewhere the given
    factorisation stands.
    """
    # which factor is the normal mode (l^2 + K22 perturbed)?
    w = math.sqrt(k22)
    if abs(al1) * w + abs(be1 - k22) < abs(al2) * w + abs(be2 - k22):
        al1, be1, al2, be2 = al2, be2, al1, be1
    d2 = be2 - k22
    if not abs(d2) <= 0.5 * k22:
        return False, al1, be1, al2, be2
    offset = abs(be1 - k11) <= 0.5 * k11
    d1 = be1 - k11 if offset else be1  # d1 holds beta1 itself in the absolute form
    done, a2n, d1n, d2n = _modal_newton(b, k11, k22, dk, cc, a0, al2, d1, d2, offset)
    if not done:
        # from the undamped modes (b = 0) of the model's own variables instead: where
        # the coupling beats the detuning (C ~ -(K11 - K22)^2/4 or beyond) the quartic
        # cannot see the split at all, and the given factorisation is no start
        offset = True
        q = 0.25 * dk * dk + cc
        if q >= 0.0:
            r = math.copysign(math.sqrt(q), dk)
            d2 = -cc / (0.5 * dk + r) if 0.5 * dk + r != 0.0 else 0.0
            d1 = -d2
            a2 = b - b * (-d2) / (2.0 * r) if r != 0.0 else 0.5 * b
        else:
            m = 0.5 * (k11 + k22)
            t = -q / (math.hypot(m, math.sqrt(-q)) + m)  # |kappa| - m, no cancellation
            d1 = t - 0.5 * dk
            d2 = t + 0.5 * dk
            a2 = 0.5 * b - math.sqrt(2.0 * t)
        done, a2n, d1n, d2n = _modal_newton(b, k11, k22, dk, cc, a0, a2, d1, d2, offset)
    if not (done and abs(d2n) <= 0.5 * k22):
        return False, al1, be1, al2, be2
    return True, b - a2n, (k11 + d1n if offset else d1n), a2n, k22 + d2n


@njit(nogil=True, cache=True, inline="always")
def _modal_newton(b, k11, k22, dk, cc, a0, al2, d1, d2, offset):
    """Newton in (alpha2, d1 or beta1, d2) for :func:`modal_refine`; (done, alpha2, d1, d2)."""
    done = False
    last, q0, q1, q2 = math.inf, al2, d1, d2
    for _ in range(_MODAL_NEWTON):
        al1 = b - al2
        p = al1 * al2
        if offset:
            s2 = -(d1 + d2 + p)
            m2 = abs(d1) + abs(d2) + abs(p)
            t1 = al2 * (dk + d1)
            t2 = al1 * d2
            s1 = -(t1 + t2)
            m1 = abs(al2) * (abs(dk) + abs(d1)) + abs(t2)
            # the l^0 equation minus K22 times the l^2 one: K11 d2 + K22 d1 cancels
            # to (K11 - K22) d2 where the modes are close, and must not be formed
            u1 = dk * d2
            u3 = d1 * d2
            u4 = k22 * p
            s0 = -(cc + u1 + u3 - u4)
            m0 = abs(cc) + abs(u1) + abs(u3) + abs(u4)
            j20, j21, j22 = -k22 * (al1 - al2), d2, dk + d1
        else:
            s2 = (k11 - d1) - d2 - p
            m2 = k11 + abs(d1) + abs(d2) + abs(p)
            t1 = al2 * (d1 - k22)
            t2 = al1 * d2
            s1 = -(t1 + t2)
            m1 = abs(al2) * (abs(d1) + k22) + abs(t2)
            u1 = d1 * k22
            u3 = d1 * d2
            s0 = a0 - u1 - u3
            m0 = a0 + abs(u1) + abs(u3)
            j20, j21, j22 = 0.0, k22 + d2, d1
        if abs(s2) <= _MODAL_DONE * m2 and abs(s1) <= _MODAL_DONE * m1 and abs(s0) <= _MODAL_DONE * m0:
            done = True
            break
        rel = max(abs(s2) / max(m2, 1e-300), abs(s1) / max(m1, 1e-300), abs(s0) / max(m0, 1e-300))
        if rel >= last and last <= _MODAL_STALL:
            # stalled at rounding level: the previous iterate was as good as it gets
            al2, d1, d2 = q0, q1, q2
            done = True
            break
        last, q0, q1, q2 = rel, al2, d1, d2
        # Newton on (alpha2, d1 or beta1, d2).  The Jacobian rows (l^2, l, 1 equations)
        # are [g, 1, 1], [h, alpha2, alpha1], [j20, j21, j22] with g = alpha1 - alpha2,
        # h = beta1 - beta2; d1 enters the first with coefficient 1, so it is
        # eliminated by hand, leaving a 2x2 system whose determinant is a sum of
        # like-signed terms where the modes are weakly coupled (h^2 + K22 g^2): no
        # pivoting would do better than that, and Gaussian elimination on the 3x3
        # swamps the small entries.
        g = al1 - al2
        h = (dk + d1 if offset else d1 - k22) - d2
        ma = h - al2 * g
        mb = g
        mc = j20 - j21 * g
        md = j22 - j21
        ra = s1 - al2 * s2
        rb = s0 - j21 * s2
        det = ma * md - mb * mc
        if not (det != 0.0 and math.isfinite(det)):
            break
        x0 = (ra * md - mb * rb) / det
        x2 = (ma * rb - mc * ra) / det
        al2 += x0
        d1 += s2 - g * x0 - x2
        d2 += x2
    return done, al2, d1, d2


@njit(nogil=True, cache=True, inline="always")
def _roots_beta0(sigma, gamma, c2, epsc2, s2v, code):
    """Eq. 49 without cancellation: kappa_big from the sum, kappa_small = a0/kappa_big.

    Returns (re0, im0, ..., re3, im3), sorted."""
    a = 1.0 + gamma + sigma
    disc = (1.0 + gamma - sigma) ** 2 + 4.0 * sigma * c2 - 4.0 * gamma * epsc2
    a0 = (s2v / sigma) / sigma
    coupled = code == R.SPIRAL_OUT or (code == R.UNDECIDED and disc < 0.0)
    if not coupled:
        kb = (a + math.sqrt(max(disc, 0.0))) / (2.0 * sigma)
        ks = a0 / kb
        wb = math.sqrt(kb)
        ws = math.sqrt(ks)
        return 0.0, wb, 0.0, ws, 0.0, -ws, 0.0, -wb
    # -kappa = x +- i y with x = -a/(2 sigma) < 0, y = sqrt(-Disc)/(2 sigma);
    # sqrt(x + i y) = |y|/(2t) + i t with t = sqrt((|z| - x)/2): no cancellation
    x = -a / (2.0 * sigma)
    y = math.sqrt(max(-disc, 0.0)) / (2.0 * sigma)
    t = math.sqrt(0.5 * (math.hypot(x, y) - x))
    p = y / (2.0 * t)
    return p, t, p, -t, -p, t, -p, -t


def roots_after_arbitration(kind, g, mu0, sigma, beta, gamma, code):
    """(N/L, roots (8-tuple), ill) at one point whose label ``code`` came from exact
    arbitration: the roots computed knowing the label (at beta = 0 it selects Eq. 49's
    branch).  Where S2 is within rounding of 0 but exactly positive, S2 is taken as its
    rounding-error bound (the smallest value consistent with the exact sign), so the
    outputs are finite and agree with the label; such points are flagged."""
    c2, sc, s2, epsc2, err, scale = geometry(kind, g, mu0)
    s2v, s2e = sprag_quantity_2d(sigma, gamma, c2, s2, epsc2, err)
    near = not s2v > s2e
    s2v = max(s2v, s2e, 1e-300)
    kappa_a0 = (sigma * gamma + gamma * scale + sigma * s2) / s2v + 2.0
    formed = coefficients_2d(sigma, beta, gamma, c2, s2, s2v) + (1.0 / s2v,)
    _code, ill, roots = roots_2d(c2, sc, s2, epsc2, mu0, sigma, beta, gamma, s2v, kappa_a0,
                                 code, 1, kind, formed)
    nl = gamma * (sigma + c2) / s2v
    return nl, roots, 1 if near else ill
