"""The indices of a simulated RTHS test (seed eqs. (6.15), (7.2) and the benchmark's J1-J9) and
the reference structure they are measured against.

Per degree of freedom, percent unless noted: ``E_T`` (eq. (6.15), ``x_d`` against ``x_m``),
``E_RTHS`` (eq. (7.2), ``x_ref`` against ``x_d``), ``J1`` (tracking delay, ms: the lag that
maximizes the cross-correlation of ``x_d`` and ``x_m``, parabolic refinement), ``J2``/``J3``
(RMS/peak tracking error normalized by ``x_d``), ``J4``/``J5`` (RMS/peak error of ``x_d`` against
``x_ref``), ``J6``/``J7`` (the same for ``x_m``) and ``J8``/``J9`` (RMS/peak error of the measured
force against the reference's experimental restoring force ``K_e x + C_e x' + M_e x''``).
"""

from __future__ import annotations

import numpy as np
import scipy.signal

from ..lti import dlsim as _dlsim
from ..lti import zoh_matrices
from ..rths.partition import Partition
from .ground_motion import GroundMotion

__all__ = ["metrics", "reference_response_time"]


def reference_response_time(p: Partition, motion: GroundMotion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``x, x', x''`` (each ``n x N``) of the reference structure for ``a_g`` held over each step.

    Parameters
    ----------
    p : Partition
        Its totals ``M_t, C_t, K_t`` are the reference structure.
    motion : GroundMotion
        Ground acceleration (in/s^2), used at its own sampling (no resampling here).

    Returns
    -------
    x, v, acc : ndarray
        Relative displacement (in), velocity (in/s) and acceleration (in/s^2), each
        ``n x len(motion.t)``.

    Examples
    --------
    >>> import numpy as np
    >>> from rths_design.io import el_centro
    >>> from rths_design.rths import Partition
    >>> gm = el_centro()
    >>> quake = GroundMotion(gm.t[:51], gm.a_g[:51], gm.name).scaled(0.1).resample(1024.0)
    >>> x, v, acc = reference_response_time(Partition.table_7_1(5.0), quake)
    >>> x.shape, round(float(np.abs(x).max()), 5)
    ((1, 1025), 0.00373)
    """
    n = p.dofs
    Mi = np.linalg.inv(p.Mt)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ p.Kt, -Mi @ p.Ct]])
    B = np.vstack([np.zeros((n, 1)), -np.ones((n, 1))])
    Ad, Bd = zoh_matrices(A, B, motion.dt)
    X = _dlsim(Ad, Bd, np.eye(2 * n), np.zeros((2 * n, 1)), motion.a_g[None, :])
    x, v = X[:n], X[n:]
    acc = -Mi @ (p.Kt @ x + p.Ct @ v) - motion.a_g[None, :]
    return x, v, acc


def _delay_ms(a, b, dt):
    a, b = a - a.mean(), b - b.mean()
    n = a.size
    c = scipy.signal.correlate(b, a, mode="full", method="fft")
    lags = np.arange(-n + 1, n)
    k = int(np.argmax(c))
    if 0 < k < c.size - 1:
        y0, y1, y2 = c[k - 1], c[k], c[k + 1]
        den = y0 - 2 * y1 + y2
        frac = 0.5 * (y0 - y2) / den if den != 0 else 0.0
    else:
        frac = 0.0
    return float((lags[k] + frac) * dt * 1e3)


def _nrms(err, ref):
    r = np.sqrt(np.mean(ref ** 2))
    return float(100 * np.sqrt(np.mean(err ** 2)) / r) if r > 0 else float("nan")


def _npeak(err, ref):
    r = np.max(np.abs(ref))
    return float(100 * np.max(np.abs(err)) / r) if r > 0 else float("nan")


def metrics(x_d, x_m, x_ref, f_m, f_ref, dt: float) -> dict:
    """``E_T, E_RTHS, J1..J9`` of one degree of freedom (module docstring).

    Parameters
    ----------
    x_d, x_m, x_ref : ndarray
        Desired, measured and reference displacement (in), same length.
    f_m, f_ref : ndarray
        Measured specimen force and the reference's experimental restoring force (lbf).
    dt : float
        Sampling interval (s).

    Returns
    -------
    dict
        ``E_T`` (eq. (6.15)), ``E_RTHS`` (eq. (7.2)), ``J2``-``J9`` in percent and ``J1`` (the
        tracking delay of ``x_m`` behind ``x_d``) in ms.

    Examples
    --------
    A 2 Hz sine tracked 10 ms late, against a reference 5% larger:

    >>> import numpy as np
    >>> t = np.arange(1024) / 1024.0
    >>> x_d = np.sin(2 * np.pi * 2 * t)
    >>> x_m = np.sin(2 * np.pi * 2 * (t - 0.01))
    >>> m = metrics(x_d, x_m, 1.05 * x_d, 100 * x_m, 105 * x_d, 1 / 1024.0)
    >>> {k: round(m[k], 2) for k in ("E_T", "E_RTHS", "J1", "J3")}
    {'E_T': 12.56, 'E_RTHS': 4.76, 'J1': 9.89, 'J3': 12.56}
    """
    return {"E_T": _nrms(x_d - x_m, x_d), "E_RTHS": _nrms(x_ref - x_d, x_ref),
            "J1": _delay_ms(x_d, x_m, dt), "J2": _nrms(x_d - x_m, x_d), "J3": _npeak(x_d - x_m, x_d),
            "J4": _nrms(x_d - x_ref, x_ref), "J5": _npeak(x_d - x_ref, x_ref),
            "J6": _nrms(x_m - x_ref, x_ref), "J7": _npeak(x_m - x_ref, x_ref),
            "J8": _nrms(f_m - f_ref, f_ref), "J9": _npeak(f_m - f_ref, f_ref)}
