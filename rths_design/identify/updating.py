"""Stiffness updating from identified modes (seed eq. (8.6)) and the static condensation of eq. (8.8).

- :func:`update_stiffness` minimizes ``sum_i alpha (1 - MAC_i) + beta |dw_i / w_i|``
  (seed eq. (8.6)) over the entries of a symmetric stiffness matrix, for a
  known mass matrix, from identified frequencies and mode shapes.
- :func:`condense_static` solves seed eq. (8.8): the two condensed floor
  stiffnesses ``K_1 = k_s1 - k_s2^2/k_s3`` and ``K_2 = k_s3 - k_s2^2/k_s1``
  from one-actuator push-over tests, and the Frobenius norm of the
  dynamically identified matrix (eq. (8.7)), for the three entries of ``K_s``.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

from ..exceptions import NumericalError, ParameterError
from .era import mac, modal_frequencies

__all__ = ["update_stiffness", "condense_static", "EQ_8_7_KIP_PER_IN"]

#: Seed eq. (8.7): the dynamically identified (updated) stiffness, kip/in.
EQ_8_7_KIP_PER_IN = ((80.73, -49.23), (-49.23, 35.10))


def update_stiffness(M, frequencies_hz, shapes, K0, *, alpha: float = 1.0, beta: float = 1.0):
    """Symmetric ``K`` minimizing the objective of seed eq. (8.6), started from ``K0``.

    Returns ``(K, objective)``. The upper-triangle entries of ``K``, scaled by
    those of ``K0``, are searched by Nelder-Mead, restarted from its own result
    until it stops improving (at most 8 runs): the objective has kinks. The
    identified modes are matched to the model's in order of frequency.

    Parameters
    ----------
    M : array_like
        ``n x n`` mass matrix (lb-s^2/in), known.
    frequencies_hz : array_like
        Identified natural frequencies (Hz), at most ``n``, ascending (e.g.
        :attr:`EraResult.frequencies_hz`).
    shapes : array_like
        ``n x len(frequencies_hz)`` identified mode shapes, one column per
        frequency (any scaling: the MAC ignores it).
    K0 : array_like
        ``n x n`` starting stiffness (lb/in, or any unit consistent with ``M``
        and the frequencies); an entry that is zero in ``K0`` stays practically zero.
    alpha, beta : float
        Weights of the shape (``1 - MAC``) and frequency terms of eq. (8.6).

    Returns
    -------
    K : ndarray
        ``n x n`` symmetric updated stiffness.
    objective : float
        The value of the eq. (8.6) objective at ``K`` (0 for a perfect match).

    Raises
    ------
    ParameterError
        Matrices and shapes of inconsistent sizes, or more frequencies than ``n``.

    Examples
    --------
    One floor of the frame (0.18 lb-s^2/in, 79.9 kip/in), started 20% stiff;
    ``studies/ch8_mimo.py`` updates the whole eq. (8.9) matrix from ERA modes:

    >>> M, K = [[0.18]], [[79900.0]]
    >>> f, V = modal_frequencies(M, K)
    >>> Ku, objective = update_stiffness(M, f, V, [[1.2 * 79900.0]])
    >>> round(float(f[0]), 3), Ku.round(1).tolist(), objective < 1e-9
    (106.037, [[79900.0]], True)
    """
    M = np.atleast_2d(np.asarray(M, dtype=float))
    K0 = np.atleast_2d(np.asarray(K0, dtype=float))
    f_id = np.asarray(frequencies_hz, dtype=float)
    phi = np.atleast_2d(np.asarray(shapes, dtype=float))
    n = M.shape[0]
    if K0.shape != (n, n) or phi.shape[0] != n or phi.shape[1] != f_id.size or f_id.size > n:
        raise ParameterError("shapes", "need n x n M and K0, and one n-vector shape per frequency")
    iu = np.triu_indices(n)
    scale = np.abs(K0[iu]) + 1e-12

    def build(p):
        K = np.zeros((n, n))
        K[iu] = p * scale
        return K + np.triu(K, 1).T

    def objective(p):
        K = build(p)
        try:
            f, V = modal_frequencies(M, K)
        except np.linalg.LinAlgError:
            return 1e6
        if not np.all(np.isfinite(f)):
            return 1e6
        total = 0.0
        for i in range(f_id.size):
            total += alpha * (1 - mac(phi[:, i], V[:, i])) + beta * abs((f_id[i] - f[i]) / f_id[i])
        return total

    p = K0[iu] / scale
    best = objective(p)
    for _ in range(8):          # Nelder-Mead restarted from its own result: the objective has kinks
        res = scipy.optimize.minimize(objective, p, method="Nelder-Mead",
                                      options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 4000,
                                               "maxfev": 4000, "adaptive": True})
        if best - res.fun < 1e-14:
            break
        p, best = res.x, res.fun
    return build(p), float(best)


def condense_static(K1: float, K2: float, Kd=EQ_8_7_KIP_PER_IN) -> np.ndarray:
    """Seed eq. (8.8): ``K_s`` (2 x 2) from the floor stiffnesses and ``||K_d||_F``.

    Solves ``K_1 = k_s1 - k_s2^2/k_s3``, ``K_2 = k_s3 - k_s2^2/k_s1`` and
    ``||K_s||_F = ||K_d||_F`` for the three entries, started from ``K_d``.

    Parameters
    ----------
    K1, K2 : float
        Condensed floor stiffnesses from the one-actuator push-over tests,
        positive (kip/in in the seed: 10.64 and 4.75).
    Kd : array_like
        2 x 2 dynamically identified stiffness, same unit (default eq. (8.7),
        :data:`EQ_8_7_KIP_PER_IN`).

    Returns
    -------
    ndarray
        2 x 2 symmetric ``K_s`` in the unit of the arguments.

    Raises
    ------
    ParameterError
        A non-positive ``K1`` or ``K2``.
    NumericalError
        No solution near ``Kd``.

    Examples
    --------
    >>> np.round(condense_static(10.64, 4.75), 1).tolist()      # seed eq. (8.9) (kip/in)
    [[79.9, -49.7], [-49.7, 35.7]]
    """
    Kd = np.asarray(Kd, dtype=float)
    for name, v in (("K1", K1), ("K2", K2)):
        if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
            raise ParameterError(name, f"must be a positive stiffness, got {v!r}")
    target = float(np.sum(Kd ** 2))

    def eqs(k):
        a, b, c = k
        return [a - b * b / c - K1, c - b * b / a - K2, a * a + 2 * b * b + c * c - target]

    # the Frobenius norm counts the off-diagonal entry twice (a symmetric matrix)
    sol, info, ier, msg = scipy.optimize.fsolve(eqs, [Kd[0, 0], Kd[0, 1], Kd[1, 1]], full_output=True)
    if ier != 1 or np.max(np.abs(eqs(sol))) > 1e-8 * target:
        raise NumericalError(f"eq. (8.8) has no solution near the dynamic stiffness: {msg}")
    a, b, c = sol
    return np.array([[a, b], [b, c]])
