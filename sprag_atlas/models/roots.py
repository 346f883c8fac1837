"""Backward-stable roots of real quadratics and quartics, as numba kernels.

The 2-DOF model's characteristic polynomial is the monic real quartic

    p(x) = x^4 + a3 x^3 + a2 x^2 + a1 x + a0,

needed at up to 1e8 parameter points per sweep.  The kernels here are scalar,
allocation-free and inlinable, so a sweep kernel can call them point by point.
All quantities are dimensionless.

Method
------
``quartic_factor`` writes p as a product of two REAL monic quadratics
``(x^2 + alpha1 x + beta1)(x^2 + alpha2 x + beta2)`` following Orellana & De
Michele [1]_:

1. If the root-modulus scale ``rho = max_j |a_j|^(1/(4-j))`` is outside
   [2^-64, 2^64], scale ``x = 2^k y`` (exact in binary floating point) so
   that it lies in [1/2, 1): all roots then have modulus below 2 and no
   intermediate quantity can overflow or underflow harmfully.  [1]_ instead
   rescales after an intermediate has overflowed.
2. Write ``p = v^T M v`` with ``v = (x^2, x, 1)`` and a symmetric 3x3 matrix M
   with one free entry ``l3 = a2/6 + phi/2`` (Eqs. 16, 18 of [1]_).  ``det M = 0``
   is the depressed resolvent cubic ``phi^3 + g phi + h = 0`` (Eqs. 79-86);
   its dominant (largest-modulus) root is taken, computed on the shifted
   quartic ``p(y + s)`` (``s`` removes the y^2 or y^3 term, Eqs. 83, 87),
   then polished by Newton's method.
3. ``M = L D L^T`` with ``D = diag(1, d2, 0)`` gives
   ``p = (x^2 + l1 x + l3)^2 + d2 (x + l2)^2``.  If ``d2 < 0`` this is a
   difference of squares and factors over the reals (Eqs. 37-40); the smaller
   coefficients of each kind are recomputed from the larger ones (Eq. 47).
   Of the three algebraically equal expressions for ``(d2, l2)`` the one with
   the smallest reconstruction error is kept (Eq. 28 ff.).  Departure from
   [1]_: the first candidate (here and in the alpha recomputation) is
   accepted without forming the others when its componentwise residuals are
   already below 64 eps, which is the usual case and saves divisions.  When
   d2 is nonzero only through rounding (a zero pivot, e.g. ``x^4 - 1`` plus
   negligible terms) and the result is poor, the d2 = 0 factorisation (Case
   III of [1]_) is tried as well and the better one kept.
4. If ``d2 > 0`` the two factors are complex conjugates of each other, i.e.
   each contains one root of each conjugate pair (Eqs. 53-56).  [1]_ returns
   the roots from these complex quadratics; here the roots ``z`` and ``w`` of
   one complex factor are turned into the real quadratics
   ``x^2 - 2 Re(z) x + |z|^2`` and ``x^2 - 2 Re(w) x + |w|^2``, so that the
   factorisation is always real.
5. Newton-Raphson on the four coefficient equations
   ``alpha1 + alpha2 = a3``, ``beta1 + beta2 + alpha1 alpha2 = a2``,
   ``alpha1 beta2 + alpha2 beta1 = a1``, ``beta1 beta2 = a0`` (Sec. 2.3 of
   [1]_), stopped when every componentwise residual is at rounding level or
   the backward error stops decreasing.  The 4x4 Newton system is solved in
   closed form through the resultant of the two factors (see
   ``_newton_step``), not through [1]_'s explicit inverse Jacobian.

Accuracy (tests/test_roots.py, against 50-digit mpmath): relative root errors
at most ~2 eps cond(x) over ~10^4 random roots with moduli 1e-6..1e6, where
``cond(x) = sum_k |a_k| |x|^k / (|x| |p'(x)|)``; factor products reproduce
each coefficient to a few ulps of its terms.

Biquadratics (``a3 = a1 = 0``) are factored directly from the quadratic in
``x^2``, so that purely imaginary roots come out with real parts exactly zero.

References
----------
.. [1] A. G. Orellana and C. De Michele, "Algorithm 1010: Boosting efficiency
   in solving quartic equations with no compromise in accuracy",
   ACM Trans. Math. Softw. 46(2) (2020).  Equation numbers quoted here
   follow the comments of the authors' public reference implementation; they
   were not checked against the printed paper.
"""

from __future__ import annotations

import cmath
import math

import numpy as np

from ._cache import njit

__all__ = [
    "quadratic_roots",
    "quartic_factor",
    "quartic_roots",
    "quartic_roots_array",
    "roots_from_factors",
    "refine_factors",
]

#: Compilation options.  fastmath stays off (the no-cancellation formulas rely
#: on IEEE arithmetic); error_model="numpy" gives IEEE division (every division
#: below is guarded, so this only removes the ZeroDivisionError checks).
#: The public scalar kernels are inlined into their callers at numba-IR level
#: (inline="always"); the private helpers are not, because nested IR inlining
#: made a cold compile take minutes (~150 s measured) for no run-time gain:
#: LLVM inlines them anyway when the caller is compiled -- except ``_newton_step``,
#: which it left as a call (a 5-tuple through memory each Newton step), so it is
#: inlined here.
_kernel = njit(nogil=True, cache=True, inline="always", error_model="numpy")
_helper = njit(nogil=True, cache=True, error_model="numpy")

#: Newton iteration caps.  Both iterations converge quadratically from the
#: analytic starting values; the caps only bound the work in degenerate cases.
_MAX_CUBIC_NEWTON = 8
_MAX_FACTOR_NEWTON = 8

#: Relative residual of the starting factorisation above which the d2 = 0
#: alternative is tried (see ``_initial_factors``); well-posed cases start
#: near 1e-15, broken ones near 1.
_RETRY_ERROR = 1e-6

#: Relative residual (per coefficient equation) at which Newton stops:
#: rounding level, where another step cannot improve the factors.
_NEWTON_DONE = 2.220446049250313e-16

#: Relative residual (per coefficient equation) of a refined factorisation that
#: :func:`refine_factors` accepts as backward stable.
_REFINED = 8.0 * _NEWTON_DONE

#: Relative residual at which a starting candidate is accepted without
#: comparing it with the alternatives (Newton removes the rest in one step).
_GOOD_START = 64 * 2.220446049250313e-16

#: Relative residual of the resolvent root below which it is not polished.
_CUBIC_DONE = 4 * 2.220446049250313e-16

#: Floor for term sizes before inverting them (see ``_inverse``).
_TINY_SIZE = 2.0**-1000

#: Rounded reciprocals (multiplying is cheaper than dividing; the resolvent
#: root and LDL^T terms are refined afterwards, so their last bit is immaterial).
_THIRD = 1.0 / 3.0
_SIXTH = 1.0 / 6.0
_NINTH = 1.0 / 9.0

#: Root-modulus scale within which no rescaling is needed (see ``_needs_scaling``).
_SAFE_RADIUS = 2.0**64

#: Exponent assigned to a zero coefficient when choosing the scale.
_ZERO_EXPONENT = -100000

#: Safe ranges for the unscaled quadratic formula (|h|^2 neither overflows nor
#: underflows relative to q).
_QUAD_HUGE = 2.0**500
_QUAD_TINY = 2.0**-500
_QUAD_Q_HUGE = 2.0**1000
_QUAD_Q_TINY = 2.0**-1000


# --------------------------------------------------------------------------
# Quadratic
# --------------------------------------------------------------------------


@_helper
def _quadratic_core(h, q):
    """Roots of ``x^2 - 2 h x + q`` for moderate h, q.

    Returns ``(is_complex, u, v)``: for real roots u is the root of larger
    modulus, ``u = h + sign(h) sqrt(h^2 - q)`` (no cancellation), and v = 0;
    for complex roots ``u +- i v`` with ``u = h``, ``v = sqrt(q - h^2) > 0``.
    """
    disc = h * h - q
    if disc >= 0.0:
        return False, h + math.copysign(math.sqrt(disc), h), 0.0
    return True, h, math.sqrt(-disc)


@_kernel
def quadratic_roots(p, q):
    """Roots of the real monic quadratic ``x^2 + p x + q``.

    With ``h = -p/2`` the discriminant is ``h^2 - q``.  Real roots are
    ``x1 = h + sign(h) sqrt(h^2 - q)`` and ``x2 = q / x1`` (Vieta), which
    avoids the cancellation of the textbook formula; complex roots are
    ``h +- i sqrt(q - h^2)``, real part exactly ``-p/2``.  When ``h^2`` could
    overflow or underflow, the formula is evaluated for ``x = 2^e y`` with
    ``2^e ~ max(|h|, sqrt|q|)`` (exact scaling), and ``x2 = q / x1`` is
    taken in the original scale so that a tiny root does not underflow.

    Returns
    -------
    (re1, im1, re2, im2) : float
        First root has the larger real part (then the larger imaginary part).
    """
    h = -0.5 * p
    ah = abs(h)
    aq = abs(q)
    if ah <= _QUAD_HUGE and aq <= _QUAD_Q_HUGE and (ah >= _QUAD_TINY or aq >= _QUAD_Q_TINY):
        is_complex, u, v = _quadratic_core(h, q)
    else:
        m = max(ah, math.sqrt(aq))
        if m == 0.0:
            return 0.0, 0.0, 0.0, 0.0
        e = math.frexp(m)[1]
        is_complex, u, v = _quadratic_core(math.ldexp(h, -e), math.ldexp(q, -2 * e))
        u = math.ldexp(u, e)
        v = math.ldexp(v, e)
    if is_complex:
        return u, v, u, -v
    small = q / u if u != 0.0 else 0.0
    return max(u, small), 0.0, min(u, small), 0.0


# --------------------------------------------------------------------------
# Scaling
# --------------------------------------------------------------------------


@_helper
def _binary_exponent(v):
    """``e`` with ``|v| = f 2^e``, ``1/2 <= f < 1``; very negative for v = 0."""
    if v == 0.0:
        return _ZERO_EXPONENT
    return math.frexp(v)[1]


@_helper
def _ceil_div(n, k):
    """``ceil(n / k)`` for integers, k > 0."""
    return -((-n) // k)


@_helper
def _scale_exponent(a3, a2, a1, a0):
    """k such that ``x = 2^k y`` makes every ``|a_j| / 2^(k (4 - j)) < 1``.

    ``k = max_j ceil(e_j / (4 - j))`` with e_j the binary exponent of a_j, so
    ``2^k`` is within a factor 2 of ``max_j |a_j|^(1/(4-j))``, a root-modulus
    bound up to a factor 2 (Fujiwara).  0 for the zero polynomial.
    """
    k = max(
        _binary_exponent(a3),
        _ceil_div(_binary_exponent(a2), 2),
        _ceil_div(_binary_exponent(a1), 3),
        _ceil_div(_binary_exponent(a0), 4),
    )
    if k <= _ZERO_EXPONENT // 4:
        return 0
    return k


@_helper
def _needs_scaling(a3, a2, a1, a0):
    """False when the root-modulus scale ``max_j |a_j|^(1/(4-j))`` is in [2^-64, 2^64].

    The kernels are exactly equivariant under ``x = 2^k y`` except through
    overflow and underflow; intermediate quantities are at most of order
    (root modulus)^12 (the squared resolvent constant term), so within
    [2^-64, 2^64] scaling would not change the result and is skipped.
    """
    t3 = abs(a3)
    t2 = abs(a2)
    t1 = abs(a1)
    t0 = abs(a0)
    too_big = t3 > _SAFE_RADIUS or t2 > _SAFE_RADIUS**2 or t1 > _SAFE_RADIUS**3 or t0 > _SAFE_RADIUS**4
    big_enough = (
        t3 >= 1.0 / _SAFE_RADIUS
        or t2 >= 1.0 / _SAFE_RADIUS**2
        or t1 >= 1.0 / _SAFE_RADIUS**3
        or t0 >= 1.0 / _SAFE_RADIUS**4
    )
    return too_big or not big_enough


# --------------------------------------------------------------------------
# Resolvent cubic
# --------------------------------------------------------------------------


@_helper
def _depressed_cubic_dominant_root(g, h):
    """Largest-modulus real root of ``t^3 + g t + h = 0`` (analytic).

    With ``Q = -g/3``, ``R = -h/2`` the cubic is ``t^3 - 3 Q t - 2 R = 0``.
    If ``R^2 < Q^3`` there are three real roots
    ``2 sqrt(Q) cos((theta + 2 pi k)/3)``, ``theta = acos(R / Q^(3/2))``; the
    dominant one is k = 0 for R >= 0 and k = 1 otherwise.  Else (Cardano)
    the real root is ``A + Q/A`` with ``A^3 = R + sign(R) sqrt(R^2 - Q^3)``.
    """
    q_ = -g * _THIRD
    r_ = -0.5 * h
    if r_ == 0.0:
        return math.sqrt(3.0 * q_) if q_ > 0.0 else 0.0
    qcube = q_ * q_ * q_
    if r_ * r_ < qcube:
        sqrt_q = math.sqrt(q_)
        cos_theta = min(1.0, max(-1.0, r_ / (q_ * sqrt_q)))
        theta = math.acos(cos_theta)
        if r_ >= 0.0:
            return 2.0 * sqrt_q * math.cos(theta * _THIRD)
        return 2.0 * sqrt_q * math.cos((theta + 2.0 * math.pi) * _THIRD)
    a_ = np.cbrt(r_ + math.copysign(math.sqrt(r_ * r_ - qcube), r_))
    if a_ == 0.0:
        return 0.0
    return a_ + q_ / a_


@_helper
def _polish_cubic_root(g, h, t):
    """Newton iterations on ``t^3 + g t + h`` while |residual| drops, until it
    is at rounding level."""
    f = t * (t * t + g) + h
    size = max(abs(t * t * t), abs(g * t), abs(h))
    if abs(f) <= _CUBIC_DONE * size:
        return t
    for _ in range(_MAX_CUBIC_NEWTON):
        df = 3.0 * t * t + g
        if df == 0.0:
            break
        t_new = t - f / df
        f_new = t_new * (t_new * t_new + g) + h
        if not abs(f_new) < abs(f):
            break
        t = t_new
        f = f_new
        if abs(f) <= _CUBIC_DONE * max(abs(t * t * t), abs(g * t), abs(h)):
            break
    return t


@_helper
def _resolvent_root(a, b, c, d):
    """Dominant root phi0 of the resolvent cubic of ``x^4 + a x^3 + b x^2 + c x + d``.

    phi parametrises ``l3 = b/6 + phi/2`` and ``det M(l3) = 0`` reads
    ``phi^3 + g phi + h = 0`` with (Eqs. 85-86 of [1]_)
    ``g = a c - 4 d - b^2/3`` and
    ``h = (8 d + a c - 2 b^2/9) b/3 - c^2 - a^2 d``.
    phi is invariant under a shift ``x = y + s``, so g and h are evaluated on
    the shifted coefficients, with s a root of ``6 s^2 + 3 a s + b = 0`` when
    real (y^2 term vanishes), else ``s = -a/4`` (y^3 term vanishes)
    (Eqs. 83, 87 of [1]_).
    """
    disc = 9.0 * a * a - 24.0 * b
    if disc > 0.0:
        s = -2.0 * b / (3.0 * a + math.copysign(math.sqrt(disc), a))
    else:
        s = -0.25 * a
    aq = a + 4.0 * s  # Eq. 83
    bq = b + 3.0 * s * (a + 2.0 * s)
    cq = c + s * (2.0 * b + s * (3.0 * a + 4.0 * s))
    dq = d + s * (c + s * (b + s * (a + s)))
    bq2 = bq * bq
    acq = aq * cq
    g = acq - 4.0 * dq - bq2 * _THIRD  # Eq. 85
    h = (8.0 * dq + acq - 2.0 * bq2 * _NINTH) * bq * _THIRD - cq * cq - dq * aq * aq  # Eq. 86
    t = _depressed_cubic_dominant_root(g, h)
    return _polish_cubic_root(g, h, t)


# --------------------------------------------------------------------------
# Backward errors
# --------------------------------------------------------------------------
#
# Residuals are measured componentwise: each coefficient equation's residual
# is compared with the sum of the moduli of its terms (its "size"), so a
# factorisation exact up to rounding scores a few machine epsilons whatever
# the scale of each coefficient.  The common case is decided by the
# division-free test ``|r_k| <= tol * size_k``; only when that fails are the
# relative errors ``sum_k |r_k| / size_k`` formed to rank candidates.


@_helper
def _inverse(size):
    """``1 / size``, clamped so that it stays finite for zero or subnormal sizes.

    A residual never exceeds its size (the size includes the target
    coefficient), so ``|r| * _inverse(size) <= 1`` and no inf or nan arises.
    """
    return 1.0 / max(size, _TINY_SIZE)


@_helper
def _factor_residuals(a, b, c, d, al1, be1, al2, be2):
    """Residuals and term sizes of the coefficient equations of
    ``(x^2 + alpha1 x + beta1)(x^2 + alpha2 x + beta2) = x^4 + a x^3 + b x^2 + c x + d``:
    ``alpha1 + alpha2 = a``, ``beta1 + beta2 + alpha1 alpha2 = b``,
    ``alpha1 beta2 + alpha2 beta1 = c``, ``beta1 beta2 = d``."""
    p = al1 * al2
    q = al1 * be2
    r = al2 * be1
    t = be1 * be2
    return (
        al1 + al2 - a,
        be1 + be2 + p - b,
        q + r - c,
        t - d,
        abs(al1) + abs(al2) + abs(a),
        abs(be1) + abs(be2) + abs(p) + abs(b),
        abs(q) + abs(r) + abs(c),
        abs(t) + abs(d),
    )


@_helper
def _within(ra, rb, rc, rd, sa, sb, sc, sd, tol):
    """All four residuals at most ``tol`` times their (finite) sizes (no division)."""
    return (
        sa + sb + sc + sd < math.inf
        and abs(ra) <= tol * sa
        and abs(rb) <= tol * sb
        and abs(rc) <= tol * sc
        and abs(rd) <= tol * sd
    )


@_helper
def _relative_error(ra, rb, rc, rd, sa, sb, sc, sd):
    """Componentwise relative backward error ``sum_k |r_k| / size_k``."""
    return (
        abs(ra) * _inverse(sa)
        + abs(rb) * _inverse(sb)
        + abs(rc) * _inverse(sc)
        + abs(rd) * _inverse(sd)
    )


@_helper
def _factor_error(a, b, c, d, al1, be1, al2, be2):
    """Componentwise relative backward error of a factorisation."""
    ra, rb, rc, rd, sa, sb, sc, sd = _factor_residuals(a, b, c, d, al1, be1, al2, be2)
    return _relative_error(ra, rb, rc, rd, sa, sb, sc, sd)


@_helper
def _abc_residual(a, b, c, al1, be1, al2, be2, wa, wb, wc):
    """Residual of the a3, a2, a1 equations weighted by fixed inverse sizes."""
    return (
        abs(al1 + al2 - a) * wa
        + abs(be1 + be2 + al1 * al2 - b) * wb
        + abs(al1 * be2 + al2 * be1 - c) * wc
    )


@_helper
def _ldlt_residuals(b, c, d, l1, l2, l3, d2):
    """Residuals of ``(x^2 + l1 x + l3)^2 + d2 (x + l2)^2`` in b, c, d."""
    return (
        d2 + l1 * l1 + 2.0 * l3 - b,
        2.0 * (d2 * l2 + l1 * l3) - c,
        d2 * l2 * l2 + l3 * l3 - d,
    )


# --------------------------------------------------------------------------
# Starting factorisation
# --------------------------------------------------------------------------


@_helper
def _ldlt_terms(a, b, c, d, phi):
    """``(l1, l2, l3, d2)`` of ``M = L D L^T`` for the resolvent root phi.

    ``l1 = a/2`` (Eq. 16), ``l3 = b/6 + phi/2`` (Eq. 18),
    ``d2 = 2b/3 - phi - l1^2`` (Eq. 20) and ``l2`` from ``2 d2 l2 = c - a l3``
    or ``d2 l2^2 = d - l3^2``.  The three algebraically equal (d2, l2) pairs
    are compared by reconstruction error (Eq. 28 and the discussion after it, errors as Eqs. 29-30 of [1]_);
    the first is accepted at once when its error is already negligible.
    """
    l1 = 0.5 * a
    l3 = b * _SIXTH + 0.5 * phi
    two_d2_l2 = c - a * l3
    d2_l2_sq = d - l3 * l3
    d2_direct = 2.0 * b * _THIRD - phi - l1 * l1

    # Term sizes shared by the three candidates (exact for d2 l2 and d2 l2^2).
    sb = abs(d2_direct) + l1 * l1 + 2.0 * abs(l3) + abs(b)
    sc = abs(two_d2_l2) + 2.0 * abs(l1 * l3) + abs(c)
    sd = abs(d2_l2_sq) + l3 * l3 + abs(d)

    best_l2 = 0.0
    best_d2 = 0.0
    best_err = math.inf
    if d2_direct != 0.0:
        best_l2 = two_d2_l2 / (2.0 * d2_direct)
        best_d2 = d2_direct
        rb, rc, rd = _ldlt_residuals(b, c, d, l1, best_l2, l3, d2_direct)
        if abs(rb) <= _GOOD_START * sb and abs(rc) <= _GOOD_START * sc and abs(rd) <= _GOOD_START * sd:
            return l1, best_l2, l3, d2_direct
        best_err = abs(rb) * _inverse(sb) + abs(rc) * _inverse(sc) + abs(rd) * _inverse(sd)
    if two_d2_l2 != 0.0:
        wb = _inverse(sb)
        wc = _inverse(sc)
        wd = _inverse(sd)
        l2 = 2.0 * d2_l2_sq / two_d2_l2
        if l2 != 0.0:
            d2 = two_d2_l2 / (2.0 * l2)
            rb, rc, rd = _ldlt_residuals(b, c, d, l1, l2, l3, d2)
            err = abs(rb) * wb + abs(rc) * wc + abs(rd) * wd
            if err < best_err:
                best_l2, best_d2, best_err = l2, d2, err
        rb, rc, rd = _ldlt_residuals(b, c, d, l1, l2, l3, d2_direct)
        err = abs(rb) * wb + abs(rc) * wc + abs(rd) * wd
        if err < best_err:
            best_l2, best_d2, best_err = l2, d2_direct, err
    return l1, best_l2, l3, best_d2


@_helper
def _balance_betas(d, be1, be2):
    """Recompute the smaller-modulus beta as ``d / beta_larger`` (Eq. 47).

    Written with selects rather than branches: which beta is larger is a coin
    toss from one polynomial to the next, and mispredicted branches cost more
    than the arithmetic here.
    """
    first_big = abs(be1) >= abs(be2)
    big = be1 if first_big else be2
    small = d / big if big != 0.0 else 0.0
    return (be1, small) if first_big else (small, be2)


@_helper
def _balance_alphas(a, b, c, d, al1, be1, al2, be2):
    """Recompute the smaller-modulus alpha from the a3, a2 or a1 equation.

    Candidates ``a - alpha_big``, ``(b - beta1 - beta2) / alpha_big`` and the
    a1 equation solved for it; the one with the smallest error is kept
    (Eq. 47 of [1]_, errors as Eqs. 48-51), the first at once if its error is negligible.
    Also returns whether the result passed that negligible-error test.
    """
    swap = abs(al1) > abs(al2)
    if swap:  # work with alpha1 the smaller one
        al1, be1, al2, be2 = al2, be2, al1, be1
    best = a - al2
    ra, rb, rc, rd, sa, sb, sc, sd = _factor_residuals(a, b, c, d, best, be1, al2, be2)
    good = _within(ra, rb, rc, rd, sa, sb, sc, sd, _GOOD_START)
    if not good:
        wa = _inverse(sa)
        wb = _inverse(sb)
        wc = _inverse(sc)
        best_err = _abc_residual(a, b, c, best, be1, al2, be2, wa, wb, wc)
        if al2 != 0.0:
            cand = (b - be1 - be2) / al2
            err = _abc_residual(a, b, c, cand, be1, al2, be2, wa, wb, wc)
            if err < best_err:
                best, best_err = cand, err
        if be2 != 0.0:
            cand = (c - al2 * be1) / be2
            err = _abc_residual(a, b, c, cand, be1, al2, be2, wa, wb, wc)
            if err < best_err:
                best, best_err = cand, err
    if swap:
        return al2, be2, best, be1, good
    return best, be1, al2, be2, good


@_helper
def _conjugate_pair_factors(A, B):
    """Real quadratics through the roots of the complex quadratic ``x^2 + A x + B``.

    With roots z (larger modulus, no cancellation) and ``w = B / z`` the real
    factors are ``x^2 - 2 Re(z) x + |z|^2`` and ``x^2 - 2 Re(w) x + |w|^2``:
    the conjugate factor of ``x^2 + A x + B`` supplies conj(z) and conj(w).
    """
    h = -0.5 * A
    root = cmath.sqrt(h * h - B)
    if h.real * root.real + h.imag * root.imag >= 0.0:
        z = h + root
    else:
        z = h - root
    w = B / z if z != 0.0 else 0.0j
    al1 = -2.0 * z.real
    be1 = z.real * z.real + z.imag * z.imag
    al2 = -2.0 * w.real
    be2 = w.real * w.real + w.imag * w.imag
    return al1, be1, al2, be2


@_helper
def _factors_from_ldlt(a, b, c, d, l1, l2, l3, d2):
    """Real factors of ``(x^2 + l1 x + l3)^2 + d2 (x + l2)^2 + d3`` (d3 = 0 if d2 != 0),
    and whether their backward error is already below ``_GOOD_START``."""
    if d2 < 0.0:
        # p = (x^2 + l1 x + l3)^2 - (gamma (x + l2))^2, Eqs. 37-40.
        gamma = math.sqrt(-d2)
        al1 = l1 + gamma
        al2 = l1 - gamma
        be1, be2 = _balance_betas(d, l3 + gamma * l2, l3 - gamma * l2)
    elif d2 > 0.0:
        # Complex-conjugate factors x^2 + (l1 +- i gamma) x + (l3 +- i gamma l2), Eqs. 53-56.
        gamma = math.sqrt(d2)
        al1, be1, al2, be2 = _conjugate_pair_factors(complex(l1, gamma), complex(l3, gamma * l2))
        be1, be2 = _balance_betas(d, be1, be2)
    else:
        # d2 = 0: p = (x^2 + l1 x + l3)^2 + d3 with d3 = d - l3^2 (Case III of [1]_).
        d3 = d - l3 * l3
        if d3 <= 0.0:
            root = math.sqrt(-d3)
            al1 = l1
            al2 = l1
            be1, be2 = _balance_betas(d, l3 + root, l3 - root)
        else:
            al1, be1, al2, be2 = _conjugate_pair_factors(
                complex(l1, 0.0), complex(l3, math.sqrt(d3))
            )
            be1, be2 = _balance_betas(d, be1, be2)
    return _balance_alphas(a, b, c, d, al1, be1, al2, be2)


@_helper
def _initial_factors(a, b, c, d):
    """Real starting factorisation of ``x^4 + a x^3 + b x^2 + c x + d`` (scaled).

    When d2 is nonzero only through rounding (e.g. ``x^4 - 1`` plus tiny
    terms, where the exact LDL^T has a zero pivot d2 and ``l2`` is
    undetermined) the d2 != 0 formulas can return garbage; if a residual
    exceeds ``_RETRY_ERROR`` times its size the d2 = 0 factorisation is tried
    as well and the better one kept (Case III of [1]_ compares the two likewise).
    """
    phi = _resolvent_root(a, b, c, d)
    l1, l2, l3, d2 = _ldlt_terms(a, b, c, d, phi)
    al1, be1, al2, be2, good = _factors_from_ldlt(a, b, c, d, l1, l2, l3, d2)
    if d2 != 0.0 and not good:
        ra, rb, rc, rd, sa, sb, sc, sd = _factor_residuals(a, b, c, d, al1, be1, al2, be2)
        if not _within(ra, rb, rc, rd, sa, sb, sc, sd, _RETRY_ERROR):
            n1, m1, n2, m2, _good = _factors_from_ldlt(a, b, c, d, l1, l2, l3, 0.0)
            err = _relative_error(ra, rb, rc, rd, sa, sb, sc, sd)
            if _factor_error(a, b, c, d, n1, m1, n2, m2) < err or not err == err:
                return n1, m1, n2, m2
    return al1, be1, al2, be2


@_helper
def _biquadratic_factors(b, d):
    """Real factorisation of ``x^4 + b x^2 + d`` from the quadratic in ``y = x^2``.

    Real ``y1, y2`` give ``(x^2 - y1)(x^2 - y2)`` (alphas exactly zero, so
    imaginary roots have zero real part).  Complex ``y`` give
    ``(x^2 - alpha x + beta)(x^2 + alpha x + beta)`` with ``beta = sqrt(d)``
    and ``alpha = sqrt(2 beta - b)`` (compare coefficients of x^2 and x^0).
    """
    is_complex, u, _v = _quadratic_core(-0.5 * b, d)
    if not is_complex:
        small = d / u if u != 0.0 else 0.0
        return 0.0, -u, 0.0, -small
    beta = math.sqrt(d)
    alpha = math.sqrt(2.0 * beta - b)
    return -alpha, beta, alpha, beta


# --------------------------------------------------------------------------
# Newton refinement
# --------------------------------------------------------------------------


@_kernel
def _newton_step(a, b, c, d, al1, be1, al2, be2):
    """One Newton correction of the four coefficient equations.

    The Jacobian applied to ``(da1, db1, da2, db2)`` is the coefficient
    vector of ``q2 u1 + q1 u2`` with ``q_i = x^2 + alpha_i x + beta_i`` and
    ``u_i = da_i x + db_i``.  Reducing ``q2 u1 + q1 u2 = s`` (s the negated
    residual cubic) modulo q1 uses ``q2 = q1 - (e x + f)``,
    ``e = alpha1 - alpha2``, ``f = beta1 - beta2``:
    ``(e x + f) u1 = -s  (mod q1)``, a 2x2 system with determinant the
    resultant ``D = f^2 - e f alpha1 + e^2 beta1``; likewise
    ``(e x + f) u2 = s  (mod q2)``.  Returns the corrections, or four zeros
    and ``ok = False`` when the resultant vanishes (common root).
    """
    s3 = a - al1 - al2
    s2 = b - be1 - be2 - al1 * al2
    s1 = c - al1 * be2 - al2 * be1
    s0 = d - be1 * be2
    e = al1 - al2
    f = be1 - be2
    # s mod q1 = t1 x + t0 (x^2 = -alpha1 x - beta1, x^3 = (alpha1^2 - beta1) x + alpha1 beta1).
    t1 = s3 * (al1 * al1 - be1) - s2 * al1 + s1
    t0 = s3 * al1 * be1 - s2 * be1 + s0
    res1 = f * (f - e * al1) + e * e * be1
    # s mod q2 = r1 x + r0.
    r1 = s3 * (al2 * al2 - be2) - s2 * al2 + s1
    r0 = s3 * al2 * be2 - s2 * be2 + s0
    res2 = f * (f - e * al2) + e * e * be2
    if res1 == 0.0 or res2 == 0.0:
        return False, 0.0, 0.0, 0.0, 0.0
    inv1 = 1.0 / res1
    inv2 = 1.0 / res2
    # (f - e alpha1) u1a + e u1b = -t1 ;  -e beta1 u1a + f u1b = -t0
    da1 = (e * t0 - f * t1) * inv1
    db1 = ((e * al1 - f) * t0 - e * be1 * t1) * inv1
    # (f - e alpha2) u2a + e u2b = r1 ;  -e beta2 u2a + f u2b = r0
    da2 = (f * r1 - e * r0) * inv2
    db2 = ((f - e * al2) * r0 + e * be2 * r1) * inv2
    return True, da1, db1, da2, db2


@_helper
def _newton_refine(a, b, c, d, al1, be1, al2, be2):
    """Newton-Raphson on the factorisation (Sec. 2.3 of [1]_).

    Stops as soon as every residual is at rounding level
    (``|r_k| <= _NEWTON_DONE size_k``); otherwise an iterate is kept only if
    it lowers the componentwise relative backward error.  Also returns whether
    the factors returned satisfy every equation to 8 ulps of its terms (the test of
    :func:`refine_factors`, from the residuals formed here: at rounding level implies
    it, and a kept iterate's residuals are kept with it).
    """
    ra, rb, rc, rd, sa, sb, sc, sd = _factor_residuals(a, b, c, d, al1, be1, al2, be2)
    if _within(ra, rb, rc, rd, sa, sb, sc, sd, _NEWTON_DONE):
        return al1, be1, al2, be2, True
    err = -1.0  # formed only when needed
    for _ in range(_MAX_FACTOR_NEWTON):
        ok, da1, db1, da2, db2 = _newton_step(a, b, c, d, al1, be1, al2, be2)
        if not ok:
            break
        n1 = al1 + da1
        m1 = be1 + db1
        n2 = al2 + da2
        m2 = be2 + db2
        qa, qb, qc, qd, ta, tb, tc, td = _factor_residuals(a, b, c, d, n1, m1, n2, m2)
        if _within(qa, qb, qc, qd, ta, tb, tc, td, _NEWTON_DONE):
            return n1, m1, n2, m2, True
        if err < 0.0:
            err = _relative_error(ra, rb, rc, rd, sa, sb, sc, sd)
        err_new = _relative_error(qa, qb, qc, qd, ta, tb, tc, td)
        if not err_new < err:
            break
        al1, be1, al2, be2, err = n1, m1, n2, m2, err_new
        ra, rb, rc, rd, sa, sb, sc, sd = qa, qb, qc, qd, ta, tb, tc, td
    return al1, be1, al2, be2, _within(ra, rb, rc, rd, sa, sb, sc, sd, _REFINED)


@_helper
def backward_stable(a, b, c, d, al1, be1, al2, be2):
    """Whether the factors satisfy every coefficient equation to 8 ulps of its terms
    (the test of :func:`refine_factors`)."""
    return _within(*_factor_residuals(a, b, c, d, al1, be1, al2, be2), _REFINED)


@_helper
def refine_factors(a, b, c, d, al1, be1, al2, be2):
    """Newton-refine a starting factorisation supplied by the caller; returns
    ``(ok, alpha1, beta1, alpha2, beta2)`` with ``ok`` True when every coefficient
    equation holds to 8 ulps of its terms (a backward-stable factorisation)."""
    al1, be1, al2, be2, ok = _newton_refine(a, b, c, d, al1, be1, al2, be2)
    return ok, al1, be1, al2, be2


# --------------------------------------------------------------------------
# Public quartic kernels
# --------------------------------------------------------------------------


@_kernel
def quartic_factor(a3, a2, a1, a0):
    """Real factorisation ``x^4 + a3 x^3 + a2 x^2 + a1 x + a0 = q1 q2``.

    ``q1 = x^2 + alpha1 x + beta1``, ``q2 = x^2 + alpha2 x + beta2``, all
    real: real roots are paired with real roots, each complex-conjugate pair
    sits in one factor.  Method of [1]_ with the changes listed in the module
    docstring.  Exact structure is kept where it is cheap: ``a0 = 0`` gives a
    beta exactly 0 (a root exactly 0), ``a0 = a1 = 0`` the factor ``x^2``,
    ``a3 = a1 = 0`` alphas that are exactly zero or exactly opposite.

    Backward error: each coefficient equation holds to a few ulps of the
    moduli of its terms.  Exception: after a rescaling (root-modulus scale
    rho outside [2^-64, 2^64]) a coefficient with
    ``|a_j| < 2^-1022 rho^(4-j)`` is subnormal and honoured only to about
    ``2^-1074 rho^(4-j)``, far below its influence on any root.

    Returns
    -------
    (alpha1, beta1, alpha2, beta2) : float
    """
    if a0 == 0.0 and a1 == 0.0:
        return 0.0, 0.0, a3, a2
    if _needs_scaling(a3, a2, a1, a0):
        k = _scale_exponent(a3, a2, a1, a0)
        a = math.ldexp(a3, -k)
        b = math.ldexp(a2, -2 * k)
        c = math.ldexp(a1, -3 * k)
        d = math.ldexp(a0, -4 * k)
    else:
        k = 0
        a, b, c, d = a3, a2, a1, a0
    if a == 0.0 and c == 0.0:
        al1, be1, al2, be2 = _biquadratic_factors(b, d)
    else:
        al1, be1, al2, be2 = _initial_factors(a, b, c, d)
    al1, be1, al2, be2, _ok = _newton_refine(a, b, c, d, al1, be1, al2, be2)
    if d == 0.0:
        if abs(be1) < abs(be2):
            be1 = 0.0
        else:
            be2 = 0.0
    if k == 0:
        return al1, be1, al2, be2
    return (
        math.ldexp(al1, k),
        math.ldexp(be1, 2 * k),
        math.ldexp(al2, k),
        math.ldexp(be2, 2 * k),
    )


@_helper
def _precedes(re1, im1, re2, im2):
    """Order of the output: larger real part first, then larger imaginary part."""
    return re1 > re2 or (re1 == re2 and im1 > im2)


@_kernel
def quartic_roots(a3, a2, a1, a0):
    """The four roots of ``x^4 + a3 x^3 + a2 x^2 + a1 x + a0``.

    ``quartic_factor`` followed by ``quadratic_roots`` on each factor; each
    factor's pair is already ordered, so a three-comparison merge sorts all
    four by descending real part, then descending imaginary part.

    Returns
    -------
    (re0, im0, re1, im1, re2, im2, re3, im3) : float
    """
    al1, be1, al2, be2 = quartic_factor(a3, a2, a1, a0)
    return roots_from_factors(al1, be1, al2, be2)


@_kernel
def roots_from_factors(al1, be1, al2, be2):
    """The four roots of ``(x^2 + al1 x + be1)(x^2 + al2 x + be2)``, sorted as
    ``quartic_roots`` sorts them."""
    r0, i0, r1, i1 = quadratic_roots(al1, be1)
    r2, i2, r3, i3 = quadratic_roots(al2, be2)
    # Merge the sorted pairs (0, 1) and (2, 3).
    if _precedes(r2, i2, r0, i0):
        r0, i0, r2, i2 = r2, i2, r0, i0
    if _precedes(r3, i3, r1, i1):
        r1, i1, r3, i3 = r3, i3, r1, i1
    if _precedes(r2, i2, r1, i1):
        r1, i1, r2, i2 = r2, i2, r1, i1
    return r0, i0, r1, i1, r2, i2, r3, i3


@njit(nogil=True, cache=True, error_model="numpy")
def quartic_roots_array(coeffs):
    """Roots of many quartics: ``coeffs[i] = (a3, a2, a1, a0)``.

    Parameters
    ----------
    coeffs : (n, 4) float array

    Returns
    -------
    (n, 4) complex128 array, each row ordered as ``quartic_roots``.
    """
    n = coeffs.shape[0]
    out = np.empty((n, 8), dtype=np.float64)  # (re, im) interleaved = complex128 layout
    for i in range(n):
        r0, i0, r1, i1, r2, i2, r3, i3 = quartic_roots(
            coeffs[i, 0], coeffs[i, 1], coeffs[i, 2], coeffs[i, 3]
        )
        out[i, 0] = r0
        out[i, 1] = i0
        out[i, 2] = r1
        out[i, 3] = i1
        out[i, 4] = r2
        out[i, 5] = i2
        out[i, 6] = r3
        out[i, 7] = i3
    return out.view(np.complex128)
