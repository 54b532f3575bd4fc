"""The one continuous-time Riccati solver path of the toolbox.

Every Riccati equation the toolbox solves (the NCF synthesis of Ch. 6, the
LQG of Ch. 9) goes through :func:`care`, which
solves with scipy, checks that the solution is symmetric, finite and
stabilizing, and returns its relative residual so that callers can report it.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .exceptions import NumericalError

__all__ = ["care", "RESIDUAL_LIMIT"]

#: Relative residual above which a Riccati solution is refused.
RESIDUAL_LIMIT = 1e-6


def care(a, b, q, r, name: str) -> tuple[np.ndarray, float]:
    """Stabilizing solution ``X`` of ``a' X + X a - X b r^-1 b' X + q = 0``.

    Parameters
    ----------
    a, b, q, r : array_like
        Equation data, as in :func:`scipy.linalg.solve_continuous_are`.
    name : str
        Name of the equation for error messages (e.g. ``"control Riccati (X)"``).

    Returns
    -------
    X : ndarray
        The symmetric stabilizing solution.
    residual : float
        ``||a' X + X a - X b r^-1 b' X + q||_F / max(1, ||q||_F, ||a' X||_F)``.

    Raises
    ------
    NumericalError
        If scipy finds no stabilizing solution, the solution is not finite, or
        the residual or the closed-loop matrix shows it is not the stabilizing one.

    Examples
    --------
    >>> X, res = care([[0.0]], [[1.0]], [[1.0]], [[1.0]], "example")
    >>> round(float(X[0, 0]), 12), res < 1e-12
    (1.0, True)
    """
    a, b, q, r = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (a, b, q, r))
    try:
        X = scipy.linalg.solve_continuous_are(a, b, q, r)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise NumericalError(f"{name}: no stabilizing solution ({exc})") from None
    if not np.all(np.isfinite(X)):
        raise NumericalError(f"{name}: the solution is not finite")
    X = 0.5 * (X + X.T)
    rinv_bt = np.linalg.solve(r, b.T)
    lhs = a.T @ X + X @ a - X @ b @ rinv_bt @ X + q
    scale = max(1.0, np.linalg.norm(q), np.linalg.norm(a.T @ X))
    residual = float(np.linalg.norm(lhs) / scale)
    if residual > RESIDUAL_LIMIT:
        raise NumericalError(f"{name}: residual {residual:.2e} exceeds {RESIDUAL_LIMIT:.0e}")
    closed = a - b @ rinv_bt @ X
    if a.size and np.max(np.linalg.eigvals(closed).real) >= 0:
        raise NumericalError(f"{name}: the solution is not stabilizing")
    return X, residual
