"""Floating-point arithmetic with a running error bound, for exact sign decisions.

A regime label is the sign of a polynomial in the parameters (a discriminant, a
Routh-Hurwitz determinant, the sprag quantity 1 + eps*delta).  Each quantity here
travels with a rigorous bound ``e`` on the absolute error of its value ``v``
(round-to-nearest; the standard model |fl(a op b) - a op b| <= U |fl(a op b)|).
:func:`certain_sign` returns the sign when |v| > e, and 0 -- *undecided* -- when the
rounding errors could have changed it; undecided points are arbitrated in exact
(rational) or 100-digit arithmetic by :mod:`sprag_atlas.models.exact`.  This is the
"semi-static filter" of robust computational geometry (Shewchuk 1997).
"""

from __future__ import annotations

from ._cache import njit

U = 2.0**-53
#: returned by certain_sign for a value computed exactly as zero
EXACT_ZERO = 2
_SAFETY = 1.0 + 1e-12  # covers the rounding of the error bounds themselves
_TINY = 1e-290  # below this the standard model fails (subnormals): never decide there


@njit(nogil=True, cache=True, inline="always")
def add(a, ea, b, eb):
    """a + b with its error bound."""
    v = a + b
    return v, ea + eb + U * abs(v)


@njit(nogil=True, cache=True, inline="always")
def mul(a, ea, b, eb):
    """a * b with its error bound."""
    v = a * b
    return v, abs(a) * eb + abs(b) * ea + ea * eb + U * abs(v)


@njit(nogil=True, cache=True, inline="always")
def scale(k, a, ea):
    """k * a for a power of two k (exact)."""
    return k * a, abs(k) * ea


@njit(nogil=True, cache=True, inline="always")
def certain_sign(v, e):
    """+1 or -1 when the sign of the exact value is certain, else 0 (undecided)."""
    bound = e * _SAFETY
    if v > bound and v > _TINY:
        return 1
    if v < -bound and v < -_TINY:
        return -1
    if v == 0.0 and e == 0.0:
        return EXACT_ZERO  # exactly zero, exactly computed
    return 0

