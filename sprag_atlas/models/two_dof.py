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
from numba import njit

from . import regimes as R
from .criteria import U, add, certain_sign, mul, scale
from .geometry import GEOMETRY_ERROR_ULPS, geometry
from .one_dof import ILL_CONDITIONED_KAPPA
from .roots import quartic_roots, refine_factors, roots_from_factors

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
        return 2  # the sign of the computed sc is exact (see geometry); zero is exact
    if sc > 0.0:
        return 1
    m, em = mul(mu0, 0.0, gamma, 0.0)
    v, e = add(sc, _GERR * abs(sc), m, em)
    s = certain_sign(v, e)
    if s == 0:
        return 0
    if s == 2:
        return 2
    return -s  # sc < 0


@njit(nogil=True, cache=True, inline="always")
def coefficients_2d(sigma, beta, gamma, c2, s2, s2val):
    """(a3, a2, a1, a0) of p; ``s2val`` is S2."""
    b = beta * (gamma * (sigma + c2) / s2val)
    a2 = (1.0 + gamma + sigma) / sigma
    a1 = b * ((s2 + gamma) / sigma)
    a0 = (s2val / sigma) / sigma
    return b, a2, a1, a0


@njit(nogil=True, cache=True, inline="always")
def _root_error_bounds(coef, eta, rr, ri, err):
    """First-order bounds err_i = sum_k eta_k |a_k||l_i|^k / |p'(l_i)| (inf at a multiple root).

    |p'(l_i)| = prod_{j != i} |l_i - l_j| for the monic p; formed from squared moduli
    (one square root per root, no complex arithmetic).
    """
    for i in range(4):
        d2 = 1.0
        for j in range(4):
            if j != i:
                xr = rr[i] - rr[j]
                xi = ri[i] - ri[j]
                d2 *= xr * xr + xi * xi
        m = math.sqrt(rr[i] * rr[i] + ri[i] * ri[i])
        num = eta[0] * abs(coef[0]) + m * (eta[1] * abs(coef[1]) + m * (
            eta[2] * abs(coef[2]) + m * eta[3] * abs(coef[3])))
        err[i] = num / math.sqrt(d2) if d2 > 0.0 else math.inf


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
def point_2d(kind, g, mu0, sigma, beta, gamma, want_roots, rr, ri, work):
    """(regime, normal_force_ratio, ill) at one point; the sorted roots go into rr, ri.

    See :func:`point_2d_geometry`, which takes the geometry already computed.
    """
    c2, sc, s2, epsc2, epsc2_err, scale_epsc2 = geometry(kind, g, mu0)
    return point_2d_geometry(c2, sc, s2, epsc2, epsc2_err, scale_epsc2, mu0, sigma, beta,
                             gamma, want_roots, rr, ri, work)


@njit(nogil=True, cache=True, inline="always")
def point_2d_geometry(c2, sc, s2, epsc2, epsc2_err, scale_epsc2, mu0, sigma, beta, gamma,
                      want_roots, rr, ri, work):
    """(regime, normal_force_ratio, ill) at one point; the sorted roots go into rr, ri.

    ``rr``/``ri`` are length-4 scratch arrays, filled with NaN where there is no
    steady sliding or the roots were not asked for; ``work`` is a length-12 scratch
    array (the kernels allocate nothing per point).
    """
    s2v, s2e = sprag_quantity_2d(sigma, gamma, c2, s2, epsc2, epsc2_err)
    for i in range(4):
        rr[i] = NAN
        ri[i] = NAN
    sg = certain_sign(s2v, s2e)
    if sg == -1 or sg == 2:
        return R.NO_STEADY_SLIDING, NAN, 0
    if sg == 0 and not s2v > 0.0:
        return R.UNDECIDED, NAN, 1
    nl = gamma * (sigma + c2) / s2v
    code = R.UNDECIDED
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
            elif cs == 2:
                code = R.MARGINAL
    need_roots = want_roots or (code == R.UNDECIDED and sg == 1)
    if not need_roots:
        return code, nl, 0
    scale2 = sigma * gamma + gamma * scale_epsc2 + sigma * s2
    kappa_a0 = scale2 / abs(s2v) + 2.0
    b, a2, a1, a0 = coefficients_2d(sigma, beta, gamma, c2, s2, s2v)
    if beta == 0.0:
        _roots_beta0(sigma, gamma, c2, epsc2, s2v, code, rr, ri)
    else:
        k11 = (sigma + c2) / sigma
        k22 = (s2 + gamma) / sigma
        r0, i0, r1, i1, r2, i2, r3, i3 = structured_roots(b, a2, a1, a0, k11, k22)
        rr[0], ri[0], rr[1], ri[1] = r0, i0, r1, i1
        rr[2], ri[2], rr[3], ri[3] = r2, i2, r3, i3
    coef = work[0:4]
    coef[0] = a0
    coef[1] = a1
    coef[2] = a2
    coef[3] = b
    # relative perturbations of the coefficients: their conditioning with respect to
    # the inputs plus the solver's backward error, with a margin of 4
    eta = work[4:8]
    eta[0] = 4.0 * U * (kappa_a0 + 16.0)
    eta[1] = 4.0 * U * (kappa_a0 + 20.0)
    eta[2] = 4.0 * U * 20.0
    eta[3] = 4.0 * U * (kappa_a0 + 20.0)
    err = work[8:12]
    _root_error_bounds(coef, eta, rr, ri, err)
    kappa = 0.0
    for i in range(4):
        m = math.sqrt(rr[i] * rr[i] + ri[i] * ri[i])
        if m > 0.0:
            kappa = max(kappa, err[i] / (4.0 * U * m))
        else:
            kappa = math.inf
    if code == R.UNDECIDED and sg == 1 and beta != 0.0:
        lr = _leading_is_real(rr, ri, err)
        if lr != 0:
            unstable = beta < 0.0
            if lr == 1:
                code = R.SOURCE if unstable else R.SINK
            else:
                code = R.SPIRAL_OUT if unstable else R.SPIRAL_IN
    ill = 1 if (kappa > ILL_CONDITIONED_KAPPA or code == R.UNDECIDED) else 0
    if not want_roots:
        for i in range(4):
            rr[i] = NAN
            ri[i] = NAN
    return code, nl, ill


_STRUCTURED_RANGE = 1e150


@njit(nogil=True, cache=True, inline="always")
def structured_roots(b, a2, a1, a0, k11, k22):
    """Roots of p = (l^2 + b l + K11)(l^2 + K22) - C from a factorisation started at the
    model's own modes, Newton-refined; the general solver where that does not converge.

    Two starting factorisations: the decoupled one (b, K11, 0, K22), exact at C = 0,
    and the undamped modes (Eq. 49) with the damping split between them to first
    order, alpha_i = b (K22 - kappa_j)/(kappa_i - kappa_j), exact at b = 0.  The one
    with the smaller backward error is refined by Newton on the four coefficient
    equations (:func:`.roots.refine_factors`); a factorisation that satisfies them
    to 8 ulps is backward stable however it was started.  This skips the resolvent
    cubic (a cube root or an arccosine and a cosine) at most points; near-coupled
    or strongly overdamped points fall back to :func:`.roots.quartic_roots`.
    """
    big = max(abs(b), a2, abs(a1), a0)
    if not big < _STRUCTURED_RANGE:
        return quartic_roots(b, a2, a1, a0)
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
        return roots_from_factors(al1, be1, al2, be2)
    return quartic_roots(b, a2, a1, a0)


@njit(nogil=True, cache=True, inline="always")
def _roots_beta0(sigma, gamma, c2, epsc2, s2v, code, rr, ri):
    """Eq. 49 without cancellation: kappa_big from the sum, kappa_small = a0/kappa_big."""
    a = 1.0 + gamma + sigma
    disc = (1.0 + gamma - sigma) ** 2 + 4.0 * sigma * c2 - 4.0 * gamma * epsc2
    a0 = (s2v / sigma) / sigma
    coupled = code == R.SPIRAL_OUT or (code == R.UNDECIDED and disc < 0.0)
    if not coupled:
        kb = (a + math.sqrt(max(disc, 0.0))) / (2.0 * sigma)
        ks = a0 / kb
        wb = math.sqrt(kb)
        ws = math.sqrt(ks)
        rr[0], ri[0] = 0.0, wb
        rr[1], ri[1] = 0.0, ws
        rr[2], ri[2] = 0.0, -ws
        rr[3], ri[3] = 0.0, -wb
        return
    # -kappa = x +- i y with x = -a/(2 sigma) < 0, y = sqrt(-Disc)/(2 sigma);
    # sqrt(x + i y) = |y|/(2t) + i t with t = sqrt((|z| - x)/2): no cancellation
    x = -a / (2.0 * sigma)
    y = math.sqrt(max(-disc, 0.0)) / (2.0 * sigma)
    t = math.sqrt(0.5 * (math.hypot(x, y) - x))
    p = y / (2.0 * t)
    rr[0], ri[0] = p, t
    rr[1], ri[1] = p, -t
    rr[2], ri[2] = -p, t
    rr[3], ri[3] = -p, -t
