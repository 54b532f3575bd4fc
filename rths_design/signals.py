"""Signals every stage shares: the seed's tracking command, its error index and signal names.

- :func:`chirp`: the tracking command of seed Sec. 6.3 (0.3 in, 0-10 Hz).
- :func:`tracking_error`: the normalized RMS tracking error E_T of seed eq. (6.15).
- :func:`controller_signal_names`: the input/output names of a controller for ``n``
  actuators (docs/interfaces.md section 2: ``x_d..., x_m...`` in, ``x_c...`` out).
"""

from __future__ import annotations

import numpy as np
import scipy.signal

from .exceptions import ParameterError

__all__ = ["chirp", "tracking_error", "controller_signal_names"]


#: Most samples of the chirp (20 s at 1 MHz).
MAX_CHIRP_SAMPLES = 2e7


def chirp(amplitude: float = 0.3, f0: float = 0.0, f1: float = 10.0, duration: float = 20.0,
          fs: float = 1024.0) -> tuple[np.ndarray, np.ndarray]:
    """The seed's tracking command: a linear sine chirp ``f0 -> f1`` (0.3 in, 0-10 Hz, Sec. 6.3).

    Decision: 20 s (the seed gives no duration; E_T changes by 0.2% between 10 and 40 s).

    Parameters
    ----------
    amplitude : float
        Amplitude (in).
    f0, f1 : float
        Start and end frequencies (Hz).
    duration : float
        Length (s).
    fs : float
        Sample rate (Hz).

    Returns
    -------
    t, x_d : ndarray
        Time (s) and the command (in); ``x_d`` starts at 0 (a sine).

    Examples
    --------
    >>> t, x_d = chirp()
    >>> t.size, round(float(x_d[0]), 12), round(float(abs(x_d).max()), 3)
    (20480, 0.0, 0.3)
    """
    if not duration * fs <= MAX_CHIRP_SAMPLES:
        raise ParameterError("fs", f"the chirp of {duration:g} s at {fs:g} Hz has {duration * fs:.3g} samples "
                                   f"(at most {MAX_CHIRP_SAMPLES:.0e}: a loop rate above 1 MHz?)")
    t = np.arange(int(round(duration * fs))) / fs
    return t, amplitude * scipy.signal.chirp(t, f0, duration, f1, method="linear", phi=-90)


def tracking_error(x_d, x_m) -> float:
    """Normalized RMS tracking error of seed eq. (6.15), in percent.

    Parameters
    ----------
    x_d, x_m : array_like
        Desired and measured displacement, same shape.

    Returns
    -------
    float
        ``100 sqrt(mean((x_d - x_m)^2) / mean(x_d^2))``.

    Examples
    --------
    >>> round(tracking_error([1.0, -1.0], [0.9, -0.9]), 9)
    10.0
    """
    x_d, x_m = np.asarray(x_d, dtype=float), np.asarray(x_m, dtype=float)
    return float(100.0 * np.sqrt(np.mean((x_d - x_m) ** 2) / np.mean(x_d ** 2)))


def controller_signal_names(n: int) -> tuple[list[str], list[str]]:
    """Input and output names of a controller for ``n`` actuators (interfaces.md section 2).

    Parameters
    ----------
    n : int
        Number of actuators.

    Returns
    -------
    inputs, outputs : list of str
        ``x_d1..x_dn, x_m1..x_mn`` and ``x_c1..x_cn`` (no suffix for one actuator).

    Examples
    --------
    >>> controller_signal_names(1)
    (['x_d', 'x_m'], ['x_c'])
    >>> controller_signal_names(2)
    (['x_d1', 'x_d2', 'x_m1', 'x_m2'], ['x_c1', 'x_c2'])
    """
    if n == 1:
        return ["x_d", "x_m"], ["x_c"]
    return ([f"x_d{i + 1}" for i in range(n)] + [f"x_m{i + 1}" for i in range(n)],
            [f"x_c{i + 1}" for i in range(n)])
