"""Polynomials and rational functions in ``s`` with float coefficients.

Coefficients are 1-D float arrays in descending powers of ``s`` (the
convention of ``numpy.polyval`` and of python-control's ``tf``). These helpers
keep the arithmetic exact where it can be (stripping exact leading zeros,
cancelling exact common powers of ``s``) and never cancel near-common factors
silently: that is a modelling decision (``control.minreal``), not parsing.
"""

from __future__ import annotations

import numpy as np

__all__ = ["strip", "degree", "is_zero", "cancel_s_powers", "rational_add",
           "rational_mul", "rational_div", "rational_pow"]


def strip(p) -> np.ndarray:
    """Return ``p`` as a float array without exact leading zeros (``[0.]`` for zero).

    Examples
    --------
    >>> strip([0, 0, 2, 1]).tolist()
    [2.0, 1.0]
    >>> strip([0, 0]).tolist()
    [0.0]
    """
    a = np.atleast_1d(np.asarray(p, dtype=float))
    nz = np.flatnonzero(a)
    return a[nz[0]:].copy() if nz.size else np.zeros(1)


def is_zero(p) -> bool:
    """True when every coefficient of ``p`` is exactly zero."""
    return not np.any(np.asarray(p, dtype=float))


def degree(p) -> int:
    """Degree of ``p`` after stripping leading zeros (the zero polynomial has degree 0)."""
    return strip(p).size - 1


def cancel_s_powers(num, den) -> tuple[np.ndarray, np.ndarray]:
    """Cancel the exact common factor ``s^k`` of a numerator and denominator.

    Examples
    --------
    >>> n, d = cancel_s_powers([2, 0, 0], [1, 3, 0])
    >>> n.tolist(), d.tolist()
    ([2.0, 0.0], [1.0, 3.0])
    """
    n, d = strip(num), strip(den)
    if is_zero(n):
        return n, d
    while n.size > 1 and d.size > 1 and n[-1] == 0.0 and d[-1] == 0.0:
        n, d = n[:-1], d[:-1]
    return n, d


def rational_add(a, b):
    """Sum of two rational functions given as ``(num, den)`` pairs."""
    (n1, d1), (n2, d2) = a, b
    if d1.shape == d2.shape and np.array_equal(d1, d2):
        return strip(np.polyadd(n1, n2)), d1
    return strip(np.polyadd(np.polymul(n1, d2), np.polymul(n2, d1))), strip(np.polymul(d1, d2))


def rational_mul(a, b):
    """Product of two rational functions given as ``(num, den)`` pairs."""
    (n1, d1), (n2, d2) = a, b
    return cancel_s_powers(np.polymul(n1, n2), np.polymul(d1, d2))


def rational_div(a, b):
    """Quotient ``a / b``; raises ``ZeroDivisionError`` when ``b`` is identically zero."""
    (n1, d1), (n2, d2) = a, b
    if is_zero(n2):
        raise ZeroDivisionError("division by zero")
    return cancel_s_powers(np.polymul(n1, d2), np.polymul(d1, n2))


def rational_pow(a, k: int):
    """Integer power of a rational function (negative powers invert it)."""
    n, d = a
    if k < 0:
        if is_zero(n):
            raise ZeroDivisionError("zero raised to a negative power")
        n, d, k = d, n, -k
    rn, rd = np.ones(1), np.ones(1)
    bn, bd = n, d
    while k:  # square-and-multiply keeps the rounding error small
        if k & 1:
            rn, rd = np.polymul(rn, bn), np.polymul(rd, bd)
        k >>= 1
        if k:
            bn, bd = np.polymul(bn, bn), np.polymul(bd, bd)
    return cancel_s_powers(rn, rd)
