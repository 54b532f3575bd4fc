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

    Returns ``(K, objective)``.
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
