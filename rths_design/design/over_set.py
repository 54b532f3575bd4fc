"""How a controller holds up over a set of plants (stability, tracking, RTHS limit).

For stacked realizations of eq. (4.6) (:class:`~rths_design.uncertainty.Realizations`) and
one discrete two-input controller (interfaces.md section 2), all evaluated
together: every plant is discretized exactly (ZOH, one batched matrix
exponential), the sampled tracking loop's poles come from one batched
eigenvalue call, and the tracking response ``x_m/x_d`` in the band from
batched linear solves. The worst-case RTHS stability limit over the set (the
prediction issue's sampled analysis) is a sweep per realization and takes an
optional executor.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass

import control
import numpy as np

from ..exceptions import ParameterError
from ..parallel import map_ordered
from ..rths.partition import PartitionFamily
from ..rths.sweep import stability_sweep
from ..uncertainty.parametric import Realizations

__all__ = ["SetRobustness", "controller_over_set", "rths_limits_over_set"]


@dataclass(frozen=True)
class SetRobustness:
    """Result of :func:`controller_over_set`.

    Attributes
    ----------
    stable : ndarray of bool
        Sampled tracking loop stable, per realization.
    fraction_stable : float
    spectral_radius : ndarray
    band_hz : ndarray
        Frequencies of the tracking check.
    worst_gain_db : float
        Largest ``|20 log10 |x_m/x_d||`` over the band and the stable realizations.
    worst_lag_deg : float
        Largest phase lag over the band and the stable realizations.
    worst_index : int
        Realization with the largest magnitude error.

    Examples
    --------
    >>> import numpy as np
    >>> from rths_design.plants import TABLE_4_1
    >>> from rths_design.uncertainty import realize
    >>> from rths_design.synthesis import loopshape
    >>> K = loopshape(TABLE_4_1.transfer_function()).discrete
    >>> r = realize(TABLE_4_1, "Kp", np.array([[0.9], [1.0], [1.1]]))   # inner-loop gain -/+10%
    >>> s = controller_over_set(r, K)
    >>> round(s.fraction_stable, 4), round(s.worst_gain_db, 3), round(s.worst_lag_deg, 2), s.worst_index
    (0.6667, 0.627, 0.63, 0)
    >>> s.band_hz.shape, float(s.band_hz[0]), float(s.band_hz[-1])
    ((100,), 0.1, 10.0)
    """

    stable: np.ndarray
    fraction_stable: float
    spectral_radius: np.ndarray
    band_hz: np.ndarray
    worst_gain_db: float
    worst_lag_deg: float
    worst_index: int


def controller_over_set(r: Realizations, controller, band_hz=(0.1, 10.0), points: int = 100) -> SetRobustness:
    """Stability fraction and worst tracking gain/phase of one controller over a set.

    Parameters
    ----------
    r : Realizations
        Stacked SISO plants of eq. (4.6) (:func:`~rths_design.uncertainty.realize`).
    controller : control.StateSpace
        Discrete SISO controller ``[x_d, x_m] -> x_c``.
    band_hz : tuple of float
        ``(lo, hi)`` of the tracking check (Hz), ``0 < lo < hi <`` Nyquist.
    points : int
        Log-spaced frequencies of the check.

    Returns
    -------
    SetRobustness
        Per realization: stability and spectral radius; over the stable ones: worst gain and lag.

    Examples
    --------
    >>> import numpy as np
    >>> from rths_design.plants import TABLE_4_1
    >>> from rths_design.uncertainty import realize
    >>> from rths_design.synthesis import loopshape
    >>> K = loopshape(TABLE_4_1.transfer_function()).discrete
    >>> r = realize(TABLE_4_1, "Kp", np.array([[0.9], [1.0], [1.1]]))   # inner-loop gain -/+10%
    >>> s = controller_over_set(r, K)
    >>> s.stable.tolist(), np.round(s.spectral_radius, 4).tolist()
    ([True, True, False], [0.9796, 0.9886, 1.0009])
    """
    K = control.ss(controller)
    if K.dt in (0, None) or (K.ninputs, K.noutputs) != (2, 1):
        raise ParameterError("controller", "must be a discrete SISO controller [x_d, x_m] -> x_c")
    lo, hi = band_hz
    if not 0 < lo < hi < 0.5 / K.dt:
        raise ParameterError("band_hz", f"must satisfy 0 < lo < hi < Nyquist, got {band_hz}")
    T = K.dt
    Ad, Bd, C = r.zoh(T)
    N, n = C.shape
    nk = K.nstates
    Bmk = K.B[:, 1]
    Dm = K.D[0, 1]
    # closed loop: x+ = Ad x + Bd (Ck xk + Dd x_d + Dm C x); xk+ = Ak xk + Bd_k x_d + Bm_k C x
    L = np.zeros((N, n + nk, n + nk))
    L[:, :n, :n] = Ad + Dm * Bd[:, :, None] * C[:, None, :]
    L[:, :n, n:] = Bd[:, :, None] * K.C[None, :, :]
    L[:, n:, :n] = Bmk[None, :, None] * C[:, None, :]
    L[:, n:, n:] = K.A
    rho = np.max(np.abs(np.linalg.eigvals(L)), axis=1)
    stable = rho < 1.0
    f = np.geomspace(lo, hi, points)
    z = np.exp(2j * np.pi * f * T)
    eye = np.eye(n)
    # G_i(z) = C (z I - Ad)^-1 Bd, batched over realizations and frequencies
    Msys = z[None, :, None, None] * eye[None, None] - Ad[:, None, :, :]
    sol = np.linalg.solve(Msys, np.broadcast_to(Bd[:, None, :, None], (N, f.size, n, 1)))[..., 0]
    G = np.einsum("kj,kfj->kf", C, sol)
    Kf = np.asarray(K(z), dtype=complex).reshape(1, 2, f.size) if nk else \
        np.broadcast_to(K.D.reshape(1, 2, 1), (1, 2, f.size))
    Tr = G * Kf[0, 0][None, :] / (1 - G * Kf[0, 1][None, :])
    err_db = np.abs(20 * np.log10(np.abs(Tr)))
    lag = -np.degrees(np.angle(Tr))
    if stable.any():
        worst_gain = float(np.max(err_db[stable]))
        worst_lag = float(np.max(lag[stable]))
        worst_index = int(np.flatnonzero(stable)[np.argmax(np.max(err_db[stable], axis=1))])
    else:
        worst_gain = worst_lag = float("inf")
        worst_index = int(np.argmax(rho))
    return SetRobustness(stable=stable, fraction_stable=float(stable.mean()), spectral_radius=rho,
                         band_hz=f, worst_gain_db=worst_gain, worst_lag_deg=worst_lag,
                         worst_index=worst_index)


def _limit_job(args):
    num, den, controller, values, family_kwargs = args
    G = control.tf(num, den)
    return stability_sweep(G, controller, values, PartitionFamily("table_7_1", family_kwargs)).limit


def rths_limits_over_set(r: Realizations, controller, frequencies_hz, *,
                         executor: Executor | None = None, **table_7_1_kwargs) -> np.ndarray:
    """Sampled RTHS stability limit (Table 7.1 family) of each realization; NaN if none.

    The worst case over the set is ``np.nanmin`` of the result (a realization
    unstable at the first frequency gives NaN: treat it as no limit at all).

    Parameters
    ----------
    r : Realizations
        Stacked SISO plants of eq. (4.6).
    controller : control.StateSpace
        Discrete SISO controller ``[x_d, x_m] -> x_c``.
    frequencies_hz : array_like
        Reference frequencies of the sweep (Hz), upward.
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Runs the per-realization sweeps (:func:`rths_design.parallel.map_ordered`).
    **table_7_1_kwargs
        Options of :meth:`~rths_design.rths.Partition.table_7_1` (``Me``, ``stiffness_ratio``, ...).

    Returns
    -------
    ndarray
        The sampled limit (Hz) of each realization (:func:`~rths_design.rths.stability_sweep`).

    Examples
    --------
    >>> import numpy as np
    >>> from rths_design.plants import TABLE_4_1
    >>> from rths_design.uncertainty import realize
    >>> from rths_design.synthesis import loopshape
    >>> K = loopshape(TABLE_4_1.transfer_function()).discrete
    >>> r = realize(TABLE_4_1, "Kp", np.array([[0.9], [1.0], [1.1]]))   # inner-loop gain -/+10%
    >>> rths_limits_over_set(r, K, [1.0, 10.0, 20.0])                # Kp x 1.1: unstable at 1 Hz
    array([16.25  , 16.5625,     nan])
    """
    values = np.asarray(frequencies_hz, dtype=float)
    jobs = [(r.num[i], r.den[i], controller, values, table_7_1_kwargs) for i in range(len(r))]
    it = map_ordered(_limit_job, jobs, executor, desc="RTHS limits over the set", unit="plant")
    return np.array([np.nan if v is None else v for v in it], dtype=float)
