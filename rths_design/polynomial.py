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

    Parameters
    ----------
    p : array_like
        Coefficients, descending powers of ``s`` (a number is a constant).

    Returns
    -------
    ndarray
        A new 1-D float array whose first coefficient is nonzero, or ``[0.]``.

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
    """True when every coefficient of ``p`` is exactly zero.

    Parameters
    ----------
    p : array_like
        Coefficients.

    Returns
    -------
    bool
        No tolerance: a tiny coefficient is not zero.

    Examples
    --------
    >>> is_zero([0, 0.0]), is_zero([0, 1e-300])
    (True, False)
    """
    return not np.any(np.asarray(p, dtype=float))


def degree(p) -> int:
    """Degree of ``p`` after stripping leading zeros (the zero polynomial has degree 0).

    Parameters
    ----------
    p : array_like
        Coefficients, descending powers of ``s``.

    Returns
    -------
    int

    Examples
    --------
    >>> degree([0, 0, 2, 1]), degree([5.0]), degree([0.0])
    (1, 0, 0)
    """
    return strip(p).size - 1


def cancel_s_powers(num, den) -> tuple[np.ndarray, np.ndarray]:
    """Cancel the exact common factor ``s^k`` of a numerator and denominator.

    Parameters
    ----------
    num, den : array_like
        Coefficients, descending powers of ``s``.

    Returns
    -------
    num, den : ndarray
        Stripped (:func:`strip`), with the trailing zeros they share removed; a
        zero numerator is returned with the denominator untouched.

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
    """Sum of two rational functions given as ``(num, den)`` pairs.

    Equal denominators are kept (``n1 + n2 over d``); otherwise the sum is
    formed over ``d1 d2``, with no cancellation (not even of powers of ``s``).

    Parameters
    ----------
    a, b : tuple of ndarray
        ``(num, den)``, 1-D float arrays in descending powers of ``s`` (the
        denominators must be arrays: their shapes are compared).

    Returns
    -------
    num, den : ndarray

    Examples
    --------
    >>> import numpy as np
    >>> one_over = lambda *d: (np.array([1.0]), np.array(d, dtype=float))
    >>> n, d = rational_add(one_over(1, 1), one_over(1, 2))        # 1/(s+1) + 1/(s+2)
    >>> n.tolist(), d.tolist()
    ([2.0, 3.0], [1.0, 3.0, 2.0])
    >>> n, d = rational_add(one_over(1, 1), one_over(1, 1))
    >>> n.tolist(), d.tolist()
    ([2.0], [1.0, 1.0])
    """
    (n1, d1), (n2, d2) = a, b
    if d1.shape == d2.shape and np.array_equal(d1, d2):
        return strip(np.polyadd(n1, n2)), d1
    return strip(np.polyadd(np.polymul(n1, d2), np.polymul(n2, d1))), strip(np.polymul(d1, d2))


def rational_mul(a, b):
    """Product of two rational functions given as ``(num, den)`` pairs.

    Parameters
    ----------
    a, b : tuple of array_like
        ``(num, den)``, coefficients in descending powers of ``s``.

    Returns
    -------
    num, den : ndarray
        ``(n1 n2, d1 d2)`` after :func:`cancel_s_powers`.

    Examples
    --------
    >>> n, d = rational_mul(([1.0, 0.0], [1.0, 1.0]), ([1.0], [1.0, 0.0]))    # s/(s+1) * 1/s
    >>> n.tolist(), d.tolist()
    ([1.0], [1.0, 1.0])
    """
    (n1, d1), (n2, d2) = a, b
    return cancel_s_powers(np.polymul(n1, n2), np.polymul(d1, d2))


def rational_div(a, b):
    """Quotient ``a / b``; raises ``ZeroDivisionError`` when ``b`` is identically zero.

    Parameters
    ----------
    a, b : tuple of array_like
        ``(num, den)``, coefficients in descending powers of ``s``.

    Returns
    -------
    num, den : ndarray
        ``(n1 d2, d1 n2)`` after :func:`cancel_s_powers`.

    Examples
    --------
    >>> n, d = rational_div(([1.0], [1.0, 1.0]), ([1.0], [1.0, 2.0]))         # (s+2)/(s+1)
    >>> n.tolist(), d.tolist()
    ([1.0, 2.0], [1.0, 1.0])
    >>> rational_div(([1.0], [1.0]), ([0.0], [1.0]))
    Traceback (most recent call last):
    ...
    ZeroDivisionError: division by zero
    """
    (n1, d1), (n2, d2) = a, b
    if is_zero(n2):
        raise ZeroDivisionError("division by zero")
    return cancel_s_powers(np.polymul(n1, d2), np.polymul(d1, n2))


def rational_pow(a, k: int):
    """Integer power of a rational function (negative powers invert it).

    Parameters
    ----------
    a : tuple of array_like
        ``(num, den)``, coefficients in descending powers of ``s``.
    k : int
        The power; ``k < 0`` raises ``ZeroDivisionError`` for a zero ``a``, and
        ``k = 0`` gives ``1/1``.

    Returns
    -------
    num, den : ndarray
        After :func:`cancel_s_powers`.

    Examples
    --------
    >>> n, d = rational_pow(([1.0], [1.0, 1.0]), 2)                          # 1/(s+1)^2
    >>> n.tolist(), d.tolist()
    ([1.0], [1.0, 2.0, 1.0])
    >>> n, d = rational_pow(([1.0], [1.0, 1.0]), -2)
    >>> n.tolist(), d.tolist()
    ([1.0, 2.0, 1.0], [1.0])
    """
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
