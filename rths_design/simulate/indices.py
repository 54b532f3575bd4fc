"""The indices of a simulated RTHS test (seed eqs. (6.15), (7.2) and the benchmark's J1-J9).

Per degree of freedom, percent unless noted: ``E_T`` (eq. (6.15), ``x_d`` against ``x_m``),
``E_RTHS`` (eq. (7.2), ``x_ref`` against ``x_d``), ``J1`` (tracking delay, ms: the lag that
maximizes the cross-correlation of ``x_d`` and ``x_m``, parabolic refinement), ``J2``/``J3``
(RMS/peak tracking error normalized by ``x_d``), ``J4``/``J5`` (RMS/peak error of ``x_d`` against
``x_ref``), ``J6``/``J7`` (the same for ``x_m``) and ``J8``/``J9`` (RMS/peak error of the measured
force against the reference's experimental restoring force ``K_e x + C_e x' + M_e x''``), the
reference ``x_ref`` coming from :mod:`rths_design.simulate.reference`.
"""

from __future__ import annotations

import numpy as np
import scipy.signal

__all__ = ["metrics"]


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
