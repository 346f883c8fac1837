"""The 2-DOF sprag model with structural damping (issue 27): viscous dampers on the mass.

A damper c_x along the sliding direction and c_y along the normal one act on the mass
(Fig. 3), not in the contact, so N = -kc y (Eq. 23) and the equilibrium (Eqs. 26-28) are
unchanged.  Per unit of the paper's tau = t sqrt(k2/m) they add 2 zeta_x u' and
2 zeta_y v' to Eqs. 31-32, with zeta_x = c_x/(2 sqrt(m k2)), zeta_y = c_y/(2 sqrt(m k2))
(ours, from Eqs. 24-25 with the dampers' forces -c_x xdot, -c_y ydot):

    u'' + d1 u' + K11 u + K12 v = 0,      v'' + d2 v' + K21 u + K22 v = 0,
    d1 = b + 2 zeta_x  (b = beta (1 + delta)/E2, Eq. 35),   d2 = 2 zeta_y,

a damping matrix diag(d1, d2) that is not proportional to the (non-symmetric)
stiffness matrix K.  The characteristic polynomial (det of
[[l^2 + d1 l + K11, K12], [K21, l^2 + d2 l + K22]]) is

    p(l) = l^4 + a3 l^3 + a2 l^2 + a1 l + a0,
    a3 = d1 + d2,  a2 = K11 + K22 + d1 d2,  a1 = d1 K22 + d2 K11,  a0 = K11 K22 - C,

with C = K12 K21 and a0 = gamma E2/sigma > 0 wherever steady sliding exists.

**Routh-Hurwitz** (a0 > 0): every root has Re < 0 iff a3 > 0, a1 > 0 and
H3 = a3 a2 a1 - a1^2 - a3^2 a0 > 0.  With s = a3, t = a1 one has
s t (K11 + K22) - t^2 - s^2 K11 K22 = -(t - s K11)(t - s K22) = d1 d2 (K11 - K22)^2, so
(ours)

    H3 = d1 d2 [(K11 - K22)^2 + (d1 + d2)(d1 K22 + d2 K11)] + (d1 + d2)^2 C,

which at d2 = 0 is the undamped b^2 C of :mod:`.two_dof`.  Multiplied by powers of
sigma > 0 and S2 = sigma gamma E2 > 0, every criterion is a polynomial in the inputs,
so its sign is decided exactly (filtered here, arbitrated in :mod:`.exact`):

    B1 = S2 d1 = beta gamma (sigma + c2) + 2 zeta_x S2,   D2 = S2 d2 = 2 zeta_y S2,
    A3 = S2 a3 = B1 + D2,   A1 = S2 sigma a1 = B1 (s2 + gamma) + D2 (sigma + c2),
    H = S2^4 sigma^2 H3 = B1 D2 [S2^2 dK^2 + sigma A3 A1] + S2^2 A3^2 Cn,
    dK = sigma (K11 - K22) = (sigma - s2) + (c2 - gamma),   Cn = sigma^2 C = sc (sc + mu0 gamma).

Stable iff A3, A1, H > 0.  Marginal (roots on the imaginary axis, none to its right):
H = 0 with A3, A1 > 0 (p = (l^2 + a1/a3)(l^2 + a3 l + a0 a3/a1)), or A3 = A1 = 0 with
the biquadratic's roots imaginary (a2 > 0, a2^2 >= 4 a0): the undamped case, or a
damper exactly cancelled by the friction slope.  Unstable otherwise: any of A3, A1, H
negative (H < 0 excludes A3 = A1 = 0, where H = -D2^2 S2^2 dK^2 and D2 dK = 0).  The
rightmost root's type (source/sink against spiral) is read off certified roots.

The roots: a real factorisation of p started at the model's own modes, Newton-refined
on the coefficients and then in the modes' own variables (:func:`modal_refine_damped`,
the damped form of :func:`.two_dof.modal_refine`), so a weakly coupled mode keeps its
damping to relative accuracy.  At zeta_x = zeta_y = 0 every function here hands over
to :mod:`.two_dof`, so undamped points keep their bits.
"""

from __future__ import annotations

import math

import numpy as np
from ._cache import njit

from . import regimes as R
from .criteria import EXACT_ZERO, U, add, certain_sign, mul
from .geometry import GEOMETRY_ERROR_ULPS
from .one_dof import ILL_CONDITIONED_KAPPA
from .roots import _factor_residuals, backward_stable, quartic_factor, refine_factors, roots_from_factors
from .two_dof import (
    _STRUCTURED_RANGE,
    _leading_is_real,
    geometry_derivatives,
    modal_start,
    point_2d_geometry,
    sprag_quantity_2d,
)

NAN = np.nan
_GERR = GEOMETRY_ERROR_ULPS * U
_NONE = (NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN)
#: Newton steps of the modal polish at most, and its stopping rules (as in two_dof)
_MODAL_NEWTON = 60
_MODAL_DONE = 4.0 * U
_MODAL_STALL = 64.0 * U
#: first-order root error bounds are doubled (their second-order terms, and the
#: rounding of the bounds themselves)
_ROOT_ERR_SAFETY = 2.0


@njit(nogil=True, cache=True, inline="always")
def hurwitz_terms(c2, sc, s2, epsc2, epsc2_err, mu0, sigma, beta, gamma, zx, zy, s2v, s2e):
    """(B1, D2, A3, A1, H) of the module docstring, each as (value, error bound):
    the running-error arithmetic of :mod:`.criteria` from the inputs' own bounds."""
    ec2, es2, esc = _GERR * c2, _GERR * s2, _GERR * abs(sc)
    k11 = add(sigma, 0.0, c2, ec2)
    k22 = add(s2, es2, gamma, 0.0)
    bg = mul(beta * gamma, U * abs(beta * gamma), k11[0], k11[1])
    zs = mul(2.0 * zx, 0.0, s2v, s2e)
    b1 = add(bg[0], bg[1], zs[0], zs[1])
    d2 = mul(2.0 * zy, 0.0, s2v, s2e)
    a3 = add(b1[0], b1[1], d2[0], d2[1])
    t1 = mul(b1[0], b1[1], k22[0], k22[1])
    t2 = mul(d2[0], d2[1], k11[0], k11[1])
    a1 = add(t1[0], t1[1], t2[0], t2[1])
    u1 = add(sigma, 0.0, -s2, es2)
    u2 = add(c2, ec2, -gamma, 0.0)
    dk = add(u1[0], u1[1], u2[0], u2[1])
    mg = mul(mu0, 0.0, gamma, 0.0)
    w = add(sc, esc, mg[0], mg[1])
    cn = mul(sc, esc, w[0], w[1])
    sq = mul(s2v, s2e, s2v, s2e)
    dk2 = mul(dk[0], dk[1], dk[0], dk[1])
    x1 = mul(sq[0], sq[1], dk2[0], dk2[1])
    x2 = mul(a3[0], a3[1], a1[0], a1[1])
    x2 = mul(sigma, 0.0, x2[0], x2[1])
    x = add(x1[0], x1[1], x2[0], x2[1])
    bd = mul(b1[0], b1[1], d2[0], d2[1])
    h1 = mul(bd[0], bd[1], x[0], x[1])
    a33 = mul(a3[0], a3[1], a3[0], a3[1])
    h2 = mul(a33[0], a33[1], cn[0], cn[1])
    h2 = mul(sq[0], sq[1], h2[0], h2[1])
    h = add(h1[0], h1[1], h2[0], h2[1])
    return b1, d2, a3, a1, h


@njit(nogil=True, cache=True, inline="always")
def stability_sign(a3, a1, h):
    """+1 certainly stable (A3, A1, H > 0), -1 certainly unstable (one of them < 0),
    0 undecided (for exact arbitration: on or within rounding of the boundary)."""
    s3 = certain_sign(a3[0], a3[1])
    s1 = certain_sign(a1[0], a1[1])
    sh = certain_sign(h[0], h[1])
    if s3 == -1 or s1 == -1 or sh == -1:
        return -1
    if s3 == 1 and s1 == 1 and sh == 1:
        return 1
    return 0


@njit(nogil=True, cache=True, inline="always")
def coefficients_damped(sigma, gamma, c2, s2, sc, mu0, zy, s2v, b1):
    """(d1, d2, a3, a2, a1, a0, K11, K22, C) of p from B1 (d1 = B1/S2: its sign is B1's)."""
    inv_sigma = 1.0 / sigma
    d1 = b1 / s2v
    d2 = 2.0 * zy
    k11 = (sigma + c2) * inv_sigma
    k22 = (s2 + gamma) * inv_sigma
    a3 = d1 + d2
    a2 = (1.0 + gamma + sigma) * inv_sigma + d1 * d2
    a1 = d1 * k22 + d2 * k11
    a0 = s2v * inv_sigma * inv_sigma
    cc = (sc + mu0 * gamma) * sc * (inv_sigma * inv_sigma)
    return d1, d2, a3, a2, a1, a0, k11, k22, cc


@njit(nogil=True, cache=True, inline="always")
def coefficient_errors(sigma, gamma, c2, s2, zy, s2v, s2e, b1, eb1, d1, d2, a2, a1, a0, k11, k22):
    """Absolute error bounds (e3, e2, e1, e0) of the coefficients of
    :func:`coefficients_damped` against those of the exact inputs: B1's and S2's
    bounds carried through the divisions (|B1*/S2* - B1/S2| <= (eB1 + |d1| eS2)/(S2 - eS2)),
    the products' second-order terms and each rounding counted; infinite where S2 is not
    known to a factor of 2."""
    rel = s2e / s2v
    if not rel < 0.5:
        return math.inf, math.inf, math.inf, math.inf
    ed1 = (eb1 + abs(d1) * s2e) / (s2v * (1.0 - rel)) * (1.0 + 4.0 * U) + U * abs(d1)
    ek11 = (_GERR * c2 / sigma) + 3.0 * U * k11
    ek22 = (_GERR * s2 / sigma) + 3.0 * U * k22
    e3 = ed1 + U * abs(d1 + d2)
    e2 = 4.0 * U * (1.0 + gamma + sigma) / sigma + ed1 * d2 + 2.0 * U * abs(d1 * d2) + U * abs(a2)
    e1 = (ed1 * (k22 + ek22) + abs(d1) * ek22 + d2 * ek11 + 3.0 * U * (abs(d1 * k22) + d2 * k11)
          + U * abs(a1))
    e0 = (s2e + 3.0 * U * s2v) / (sigma * sigma)
    return e3, e2, e1, e0 + U * a0


@njit(nogil=True, cache=True, inline="always")
def _quartic_invariants(b, c, d, e):
    """(Delta, P, D) of x^4 + b x^3 + c x^2 + d x + e: the discriminant (the 16-term
    formula) and P = 8c - 3b^2, D = 64e - 16c^2 + 16b^2 c - 16bd - 3b^4."""
    b2, c2, d2, e2 = b * b, c * c, d * d, e * e
    disc = (256.0 * e2 * e - 192.0 * b * d * e2 - 128.0 * c2 * e2 + 144.0 * c * d2 * e - 27.0 * d2 * d2
            + 144.0 * b2 * c * e2 - 6.0 * b2 * d2 * e - 80.0 * b * c2 * d * e + 18.0 * b * c * d2 * d
            + 16.0 * c2 * c2 * e - 4.0 * c2 * c * d2 - 27.0 * b2 * b2 * e2 + 18.0 * b2 * b * c * d * e
            - 4.0 * b2 * b * d2 * d - 4.0 * b2 * c2 * c * e + b2 * c2 * d2)
    return disc, 8.0 * c - 3.0 * b2, 64.0 * e - 16.0 * c2 + 16.0 * b2 * c - 16.0 * b * d - 3.0 * b2 * b2


@njit(nogil=True, cache=True, inline="always")
def _invariant_magnitudes(b, c, d, e):
    """The same polynomials with every term's absolute value (b, c, d, e >= 0 given)."""
    b2, c2, d2, e2 = b * b, c * c, d * d, e * e
    disc = (256.0 * e2 * e + 192.0 * b * d * e2 + 128.0 * c2 * e2 + 144.0 * c * d2 * e + 27.0 * d2 * d2
            + 144.0 * b2 * c * e2 + 6.0 * b2 * d2 * e + 80.0 * b * c2 * d * e + 18.0 * b * c * d2 * d
            + 16.0 * c2 * c2 * e + 4.0 * c2 * c * d2 + 27.0 * b2 * b2 * e2 + 18.0 * b2 * b * c * d * e
            + 4.0 * b2 * b * d2 * d + 4.0 * b2 * c2 * c * e + b2 * c2 * d2)
    return disc, 8.0 * c + 3.0 * b2, 64.0 * e + 16.0 * c2 + 16.0 * b2 * c + 16.0 * b * d + 3.0 * b2 * b2


#: relative rounding of _quartic_invariants against the magnitudes: 16 terms of up to 7
#: factors and constants, summed in order: (7 + 16) U, with margin
_INVARIANT_ROUNDING = 32.0 * U


@njit(nogil=True, cache=True, inline="always")
def _certain(v, m_at, m_hi):
    """The certain sign of an invariant ``v`` (+1, -1; 0 undecided): its error is bounded
    by how much its magnitude polynomial grows from the coefficients' moduli (``m_at``)
    to the moduli plus their errors (``m_hi``) -- every monomial's change is bounded so,
    to all orders -- plus the rounding of both evaluations."""
    err = (m_hi - m_at) + _INVARIANT_ROUNDING * (m_hi + m_at) + 4.0 * U * m_hi
    if not (m_hi < 1e300 and abs(v) > err and abs(v) > 1e-290):
        return 0
    return 1 if v > 0.0 else -1


@njit(nogil=True, cache=True, inline="always")
def real_root_count_damped(a3, a2, a1, a0, e3, e2, e1, e0):
    """Certified number of real roots of the monic quartic (0, 2, 4) or -1 (undecided),
    from the signs of its discriminant Delta and, where Delta > 0, of P and D: Delta < 0
    two real roots; Delta > 0 four (P < 0 and D < 0) or none (P > 0 or D > 0).  The
    coefficients carry absolute error bounds e3..e0 (:func:`coefficient_errors`)."""
    dv, pv, qv = _quartic_invariants(a3, a2, a1, a0)
    dm, pm, qm = _invariant_magnitudes(abs(a3), abs(a2), abs(a1), abs(a0))
    dh, ph, qh = _invariant_magnitudes(abs(a3) + e3, abs(a2) + e2, abs(a1) + e1, abs(a0) + e0)
    sd = _certain(dv, dm, dh)
    if sd == -1:
        return 2
    if sd == 0:
        return -1
    sp, sq = _certain(pv, pm, ph), _certain(qv, qm, qh)
    if sp == 1 or sq == 1:
        return 0
    if sp == -1 and sq == -1:
        return 4
    return -1


@njit(nogil=True, cache=True, inline="always")
def structured_factors_damped(a3, a2, a1, a0, d1, d2, k11, k22, cc):
    """A real factorisation of p = (l^2 + d1 l + K11)(l^2 + d2 l + K22) - C, started at the
    decoupled factors (exact at C = 0) or at the undamped modes with the damping split
    between them to first order (alpha_i (kappa_j - kappa_i) = a1 - a3 kappa_i, exact at
    d1 = d2 = 0), whichever has the smaller backward error, Newton-refined on the
    coefficients (:func:`.roots.refine_factors`); the general solver where that fails."""
    if cc == 0.0:
        return d1, k11, d2, k22
    big = max(abs(a3), a2, abs(a1), a0)
    if not big < _STRUCTURED_RANGE:
        return quartic_factor(a3, a2, a1, a0)
    c = k11 * k22 - a0
    al1, be1, al2, be2 = d1, k11, d2, k22
    dd = (k11 - k22) ** 2 + 4.0 * c
    if dd > 0.0:
        kb = 0.5 * (k11 + k22 + math.sqrt(dd))
        ks = a0 / kb
        if kb != ks:
            m1 = (d1 * (kb - k22) + d2 * (kb - k11)) / (kb - ks)
            m2 = a3 - m1
            e_dec = abs(c) / max(a0, 1e-300)
            e_mod = abs(m1 * ks + m2 * kb - a1) / max(abs(a1), 1e-300) + abs(m1 * m2 - d1 * d2) / max(a2, 1e-300)
            if e_mod < e_dec:
                al1, be1, al2, be2 = m1, kb, m2, ks
    ok, al1, be1, al2, be2 = refine_factors(a3, a2, a1, a0, al1, be1, al2, be2)
    if ok:
        return al1, be1, al2, be2
    return quartic_factor(a3, a2, a1, a0)


@njit(nogil=True, cache=True, error_model="numpy")
def modal_factors_damped(a3, a2, a1, a0, d1, d2, k11, k22, dk, cc):
    """:func:`.two_dof.modal_factors` for the damped p: :func:`modal_solve_damped` from
    :func:`.two_dof.modal_start`, kept where it converged and is backward stable in the
    coefficients; elsewhere :func:`structured_factors_damped` polished by
    :func:`modal_refine_damped`."""
    if cc != 0.0 and max(abs(a3), a2, abs(a1), a0) < _STRUCTURED_RANGE:
        al1, be1, al2, be2 = modal_start(a3, a2, a1, a0, d1, d2, k11, k22)
        ok, al1, be1, al2, be2 = modal_solve_damped(d1, d2, k11, k22, dk, cc, a0, al1, be1, al2, be2)
        if ok and backward_stable(a3, a2, a1, a0, al1, be1, al2, be2):
            return al1, be1, al2, be2
    al1, be1, al2, be2 = structured_factors_damped(a3, a2, a1, a0, d1, d2, k11, k22, cc)
    return modal_refine_damped(d1, d2, k11, k22, dk, cc, a0, al1, be1, al2, be2)


@njit(nogil=True, cache=True, inline="always")
def modal_refine_damped(d1, d2, k11, k22, dk, cc, a0, al1, be1, al2, be2):
    """:func:`modal_solve_damped`'s factors where it converged, else the given ones."""
    _ok, al1, be1, al2, be2 = modal_solve_damped(d1, d2, k11, k22, dk, cc, a0, al1, be1, al2, be2)
    return al1, be1, al2, be2


@njit(nogil=True, cache=True, error_model="numpy")
def modal_solve_damped(d1, d2, k11, k22, dk, cc, a0, al1, be1, al2, be2):
    """Polish a factorisation of p in the modes' own variables: the normal mode's factor
    l^2 + (d2 + e) l + (K22 + D2), the belt-wise one l^2 + (d1 - e) l + beta1 with
    beta1 = K11 + D1 (so the l^3 equation holds by construction).  The other three
    coefficient equations (the l^0 one minus K22 times the l^2 one) are then (ours; at
    d2 = 0 those of :func:`.two_dof.modal_refine`, with alpha2 = e)

        s2 = -(D1 + D2 + e (alpha1 - d2)),
        s1 = -(e (dK + D1) + alpha1 D2 + d2 D1),
        s0 = -(C + dK D2 + D1 D2 - K22 e (alpha1 - d2)),

    sums of small terms where the modes are weakly coupled; where beta1 is far from K11
    (near the sprag boundary) beta1 itself is the unknown, with s2 = (K11 - beta1) - D2 -
    e (alpha1 - d2), s1 = -(e (beta1 - K22) + alpha1 D2 + d2 (beta1 - K11)),
    s0 = a0 - beta1 (K22 + D2).  The Jacobian is that of the undamped form (the same
    rows in alpha1 - alpha2, beta1 - beta2, D1, D2), so the step is solved as there.
    Kept only where Newton converged with |D2| <= K22/2."""
    w = math.sqrt(k22)
    if abs(al1 - d2) * w + abs(be1 - k22) < abs(al2 - d2) * w + abs(be2 - k22):
        al1, be1, al2, be2 = al2, be2, al1, be1
    q2 = be2 - k22
    if not abs(q2) <= 0.5 * k22:
        return False, al1, be1, al2, be2
    offset = abs(be1 - k11) <= 0.5 * k11
    q1 = be1 - k11 if offset else be1
    done, e, q1, q2 = _modal_newton_damped(d1, d2, k11, k22, dk, cc, a0, al2 - d2, q1, q2, offset)
    if not (done and abs(q2) <= 0.5 * k22):
        return False, al1, be1, al2, be2
    return True, d1 - e, (k11 + q1 if offset else q1), d2 + e, k22 + q2


@njit(nogil=True, cache=True, inline="always")
def _modal_newton_damped(d1, d2, k11, k22, dk, cc, a0, e, q1, q2, offset):
    """Newton in (e, D1 or beta1, D2) for :func:`modal_refine_damped`; (done, e, D1, D2)."""
    done = False
    last, p0, p1, p2 = math.inf, e, q1, q2
    for _ in range(_MODAL_NEWTON):
        al1 = d1 - e
        al2 = d2 + e
        p = e * (al1 - d2)  # alpha1 alpha2 - d1 d2
        if offset:
            s2 = -(q1 + q2 + p)
            m2 = abs(q1) + abs(q2) + abs(p)
            t1 = e * (dk + q1)
            t2 = al1 * q2
            t3 = d2 * q1
            s1 = -(t1 + t2 + t3)
            m1 = abs(e) * (abs(dk) + abs(q1)) + abs(t2) + abs(t3)
            u1 = dk * q2
            u3 = q1 * q2
            u4 = k22 * p
            s0 = -(cc + u1 + u3 - u4)
            m0 = abs(cc) + abs(u1) + abs(u3) + abs(u4)
            j20, j21, j22 = -k22 * (al1 - al2), q2, dk + q1
        else:
            s2 = (k11 - q1) - q2 - p
            m2 = k11 + abs(q1) + abs(q2) + abs(p)
            t1 = e * (q1 - k22)
            t2 = al1 * q2
            t3 = d2 * (q1 - k11)
            s1 = -(t1 + t2 + t3)
            m1 = abs(e) * (abs(q1) + k22) + abs(t2) + abs(t3)
            u1 = q1 * k22
            u3 = q1 * q2
            s0 = a0 - u1 - u3
            m0 = a0 + abs(u1) + abs(u3)
            j20, j21, j22 = 0.0, k22 + q2, q1
        if abs(s2) <= _MODAL_DONE * m2 and abs(s1) <= _MODAL_DONE * m1 and abs(s0) <= _MODAL_DONE * m0:
            done = True
            break
        rel = max(abs(s2) / max(m2, 1e-300), abs(s1) / max(m1, 1e-300), abs(s0) / max(m0, 1e-300))
        if rel >= last and last <= _MODAL_STALL:
            e, q1, q2 = p0, p1, p2
            done = True
            break
        last, p0, p1, p2 = rel, e, q1, q2
        g = al1 - al2
        h = (dk + q1 if offset else q1 - k22) - q2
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
        e += x0
        q1 += s2 - g * x0 - x2
        q2 += x2
    return done, e, q1, q2


@njit(nogil=True, cache=True, inline="always")
def _root_bound(i, coef, err, rr, ri):
    """First-order bound sum_k err_k |l_i|^k / |p'(l_i)| on root i (inf at a multiple root),
    ``err``: absolute bounds on the coefficients a0..a3 (inputs' and solver's)."""
    d2 = 1.0
    for j in range(4):
        if j != i:
            xr = rr[i] - rr[j]
            xi = ri[i] - ri[j]
            d2 *= xr * xr + xi * xi
    m = math.sqrt(rr[i] * rr[i] + ri[i] * ri[i])
    num = err[0] + m * (err[1] + m * (err[2] + m * err[3]))
    return _ROOT_ERR_SAFETY * num / math.sqrt(d2) if d2 > 0.0 else math.inf


@njit(nogil=True, cache=True, inline="always")
def input_condition_damped(kind, c2, sc, s2, epsc2, mu0, sigma, beta, gamma, zx, zy, s2v, b, d1, d2,
                           k11, k22, cc, rr, ri):
    """:func:`.two_dof.input_condition` with the dampers: the roots solve
    P = (l^2 + d1 l + K11)(l^2 + d2 l + K22) - C = 0, so per input p

        d l/d ln p = -[l f2 d1_p + l f1 d2_p + f2 K11_p + f1 K22_p - C_p] / P'(l),
        f1 = l^2 + d1 l + K11,  f2 = l^2 + d2 l + K22,

    with d1_p = b (ln b)_p (+ 2 zeta_x for zeta_x), d2_p = 2 zeta_y for zeta_y;
    inputs g, mu0, sigma, beta, gamma, zeta_x, zeta_y."""
    dc2_g, dsc_g, de_g, dc2_m, dsc_m, de_m = geometry_derivatives(kind, c2, sc, s2, epsc2, mu0)
    inv_s = 1.0 / sigma
    inv_s2 = inv_s * inv_s
    w = sc + mu0 * gamma
    sc_c = sigma + c2
    k11_p = (dc2_g * inv_s, dc2_m * inv_s, -c2 * inv_s, 0.0, 0.0, 0.0, 0.0)
    k22_p = (-dc2_g * inv_s, -dc2_m * inv_s, -k22, 0.0, gamma * inv_s, 0.0, 0.0)
    c_p = (dsc_g * (w + sc) * inv_s2, (dsc_m * (w + sc) + sc * mu0 * gamma) * inv_s2,
           -2.0 * cc, 0.0, sc * mu0 * gamma * inv_s2, 0.0, 0.0)
    inv_v = 1.0 / s2v
    d1_p = (b * (dc2_g / sc_c - (gamma * de_g - sigma * dc2_g) * inv_v),
            b * (dc2_m / sc_c - (gamma * de_m - sigma * dc2_m) * inv_v),
            b * (sigma / sc_c - (sigma * gamma + sigma * s2) * inv_v),
            b,
            b * (1.0 - (sigma * gamma + gamma * epsc2) * inv_v),
            2.0 * zx, 0.0)
    d2_p = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0 * zy)
    kappa = 0.0
    for i in range(4):
        x = rr[i]
        y = ri[i]
        if y < 0.0:
            continue
        f2r = x * x - y * y + d2 * x + k22
        f2i = 2.0 * x * y + d2 * y
        f1r = x * x - y * y + d1 * x + k11
        f1i = 2.0 * x * y + d1 * y
        # P'(l) = (2 l + d1) f2 + (2 l + d2) f1
        pr = (2.0 * x + d1) * f2r - 2.0 * y * f2i + (2.0 * x + d2) * f1r - 2.0 * y * f1i
        pi = (2.0 * x + d1) * f2i + 2.0 * y * f2r + (2.0 * x + d2) * f1i + 2.0 * y * f1r
        u2r, u2i = x * f2r - y * f2i, x * f2i + y * f2r  # l f2
        u1r, u1i = x * f1r - y * f1i, x * f1i + y * f1r  # l f1
        num = 0.0
        for k in range(7):
            num += (abs(u2r * d1_p[k] + u1r * d2_p[k] + f2r * k11_p[k] + f1r * k22_p[k] - c_p[k])
                    + abs(u2i * d1_p[k] + u1i * d2_p[k] + f2i * k11_p[k] + f1i * k22_p[k]))
        den2 = (x * x + y * y) * (pr * pr + pi * pi)
        if den2 > 0.0:
            kappa = max(kappa, num / math.sqrt(den2))
        elif num > 0.0 or x * x + y * y == 0.0:
            kappa = math.inf
    return kappa


@njit(nogil=True, cache=True, error_model="numpy")
def roots_2d_damped(c2, sc, s2, epsc2, epsc2_err, mu0, sigma, beta, gamma, zx, zy, s2v, s2e, b1, eb1,
                    code, complete, kind):
    """(code, ill, roots): the four sorted roots of the damped p, and, with ``complete``,
    the label's root type completed from them (``code`` then carries the stability
    alone, SINK for stable and SOURCE for unstable; see :func:`point_2d_damped`).  First-order bounds (the coefficients' own, and the
    factorisation's backward error) certify the type of the rightmost root; what they
    cannot certify is UNDECIDED, for exact arbitration."""
    d1, d2, a3, a2, a1, a0, k11, k22, cc = coefficients_damped(sigma, gamma, c2, s2, sc, mu0, zy, s2v, b1)
    dk = ((sigma - s2) + (c2 - gamma)) / sigma
    al1, be1, al2, be2 = modal_factors_damped(a3, a2, a1, a0, d1, d2, k11, k22, dk, cc)
    r0, i0, r1, i1, r2, i2, r3, i3 = roots_from_factors(al1, be1, al2, be2)
    rr = (r0, r1, r2, r3)
    ri = (i0, i1, i2, i3)
    e3, e2, e1, e0 = coefficient_errors(sigma, gamma, c2, s2, zy, s2v, s2e, b1, eb1, d1, d2, a2, a1, a0,
                                        k11, k22)
    q3, q2, q1, q0, t3, t2, t1, t0 = _factor_residuals(a3, a2, a1, a0, al1, be1, al2, be2)
    err = (e0 + abs(q0) + 4.0 * U * t0, e1 + abs(q1) + 4.0 * U * t1, e2 + abs(q2) + 4.0 * U * t2,
           e3 + abs(q3) + 4.0 * U * t3)
    coef = (a0, a1, a2, a3)
    bound = (_root_bound(0, coef, err, rr, ri), _root_bound(1, coef, err, rr, ri),
             _root_bound(2, coef, err, rr, ri), _root_bound(3, coef, err, rr, ri))
    if complete and (code == R.SINK or code == R.SOURCE):
        lr = _leading_is_real(rr, ri, bound)
        if lr == 0:
            code = R.UNDECIDED
        elif code == R.SOURCE:
            code = R.SOURCE if lr == 1 else R.SPIRAL_OUT
        else:
            code = R.SINK if lr == 1 else R.SPIRAL_IN
    b = b1 / s2v - 2.0 * zx
    kappa = input_condition_damped(kind, c2, sc, s2, epsc2, mu0, sigma, beta, gamma, zx, zy, s2v, b, d1,
                                   d2, k11, k22, cc, rr, ri)
    ill = 1 if (kappa > ILL_CONDITIONED_KAPPA or code == R.UNDECIDED) else 0
    return code, ill, (r0, i0, r1, i1, r2, i2, r3, i3), bound[0]


@njit(nogil=True, cache=True, inline="always")
def disagrees(code, lead):
    """Whether the rightmost root's real part ``lead`` has not the sign the label says
    (within rounding of the stability boundary the roots cannot tell)."""
    stable = code == R.SINK or code == R.SPIRAL_IN
    unstable = code == R.SOURCE or code == R.SPIRAL_OUT
    return (stable and not lead < 0.0) or (unstable and not lead > 0.0)


@njit(nogil=True, cache=True, inline="always")
def point_2d_damped(c2, sc, s2, epsc2, epsc2_err, scale_epsc2, mu0, sigma, beta, gamma, zx, zy,
                    want_roots, kind):
    """(regime, normal_force_ratio, ill, has_roots, roots) at one point with dampers:
    :func:`.two_dof.point_2d_geometry` where zeta_x = zeta_y = 0 (its bits); else the
    stability from :func:`stability_sign` and the rightmost root's type from a certified
    real-root count (:func:`real_root_count_damped`: no roots formed where all four are
    complex or all real, in a regime-only evaluation) or else from the certified roots
    of :func:`roots_2d_damped`."""
    if zx == 0.0 and zy == 0.0:
        return point_2d_geometry(c2, sc, s2, epsc2, epsc2_err, scale_epsc2, mu0, sigma, beta, gamma,
                                 want_roots, kind)
    s2v, s2e = sprag_quantity_2d(sigma, gamma, c2, s2, epsc2, epsc2_err)
    sg = certain_sign(s2v, s2e)
    if sg == -1 or sg == EXACT_ZERO:
        return R.NO_STEADY_SLIDING, NAN, 0, False, _NONE
    if sg == 0:
        return R.UNDECIDED, NAN, 1, False, _NONE
    nl = gamma * (sigma + c2) * (1.0 / s2v)
    b1, _d2, a3, a1, h = hurwitz_terms(c2, sc, s2, epsc2, epsc2_err, mu0, sigma, beta, gamma, zx, zy,
                                       s2v, s2e)
    st = stability_sign(a3, a1, h)
    code = R.SINK if st == 1 else (R.SOURCE if st == -1 else R.UNDECIDED)
    if not want_roots:
        # the rightmost root's type without roots where all four are complex (then a pair
        # is rightmost) or all four real; an undecided stability is arbitrated anyway
        if code == R.UNDECIDED:
            return code, nl, 1, False, _NONE
        d1, d2, c3, c2_, c1, c0, k11, k22, _cc = coefficients_damped(sigma, gamma, c2, s2, sc, mu0, zy, s2v, b1[0])
        e3, e2, e1, e0 = coefficient_errors(sigma, gamma, c2, s2, zy, s2v, s2e, b1[0], b1[1], d1, d2, c2_, c1, c0,
                                            k11, k22)
        n_real = real_root_count_damped(c3, c2_, c1, c0, e3, e2, e1, e0)
        if n_real == 0:
            return (R.SPIRAL_IN if st == 1 else R.SPIRAL_OUT), nl, 0, False, _NONE
        if n_real == 4:
            return (R.SINK if st == 1 else R.SOURCE), nl, 0, False, _NONE
    code, ill, roots, _bound = roots_2d_damped(c2, sc, s2, epsc2, epsc2_err, mu0, sigma, beta, gamma, zx,
                                               zy, s2v, s2e, b1[0], b1[1], code, True, kind)
    if disagrees(code, roots[0]):  # arbitrated, and the roots formed again knowing the label
        code, ill = R.UNDECIDED, 1
    return code, nl, ill, want_roots, roots


def roots_after_arbitration_damped(kind, g, mu0, sigma, beta, gamma, code, zeta_x, zeta_y):
    """(N/L, roots (8-tuple), ill) at one point whose label ``code`` came from exact
    arbitration; S2 within rounding of 0 taken as its bound (as in
    :func:`.two_dof.roots_after_arbitration`).  The point is flagged ill-conditioned."""
    from .geometry_kernels import geometry

    c2, sc, s2, epsc2, err, _scale = geometry(kind, g, mu0)
    s2v, s2e = sprag_quantity_2d(sigma, gamma, c2, s2, epsc2, err)
    s2v = max(s2v, s2e, 1e-300)
    b1, _d2, _a3, _a1, _h = hurwitz_terms(c2, sc, s2, epsc2, err, mu0, sigma, beta, gamma, zeta_x, zeta_y,
                                          s2v, s2e)
    _code, _ill, roots, bound = roots_2d_damped(c2, sc, s2, epsc2, err, mu0, sigma, beta, gamma, zeta_x,
                                                zeta_y, s2v, s2e, b1[0], b1[1], code, False, kind)
    nl = gamma * (sigma + c2) / s2v
    return nl, agree_with_label(code, roots, bound), 1


def agree_with_label(code: int, roots: tuple, bound: float) -> tuple:
    """The roots of an arbitrated point, the rightmost one's real part (and its
    conjugate's) made to agree with the exact label: 0 where the label is marginal; where
    its sign is not the label's, the middle of what its error bound ``bound`` leaves on
    the label's side, (bound - |Re|)/2, or the smallest double of that sign where the
    bound leaves nothing (the value is then known only to lie within rounding of 0)."""
    z = list(roots)
    lead = z[0]
    if code == R.MARGINAL:
        new = 0.0
    elif disagrees(code, lead):
        side = 1.0 if code in (R.SOURCE, R.SPIRAL_OUT) else -1.0
        room = 0.5 * (bound - abs(lead)) if math.isfinite(bound) else 0.0
        new = side * max(room, 5e-324)
    else:
        return tuple(z)
    conjugate = z[1] != 0.0 and z[2] == lead and z[3] == -z[1]
    z[0] = new
    if conjugate:
        z[2] = new
    return tuple(z)
