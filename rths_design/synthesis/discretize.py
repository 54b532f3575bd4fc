"""Discretization at the loop rate ``fs``: Tustin for controllers, ZOH for plants.

Seed Sec. 6.3: "All outer-loop controllers are transformed into discrete forms
using a bilinear transformation for digital implementation." The plant, which
is driven by a D/A converter, is discretized with a zero-order hold.
"""

from __future__ import annotations

import math

import control

from ..exceptions import ParameterError
from ..validation import check_rate

__all__ = ["tustin", "zoh"]


def tustin(sys: control.LTI, fs: float, prewarp_hz: float | None = None) -> control.StateSpace:
    """Bilinear (Tustin) discretization at ``fs``, optionally prewarped at ``prewarp_hz``.

    Parameters
    ----------
    sys : control.LTI
        Continuous controller.
    fs : float
        Sample rate (Hz).
    prewarp_hz : float or None
        Frequency (Hz, below ``fs / 2``) at which the discrete response equals the
        continuous one exactly; None for the plain bilinear map (as the seed).

    Returns
    -------
    control.StateSpace
        Discrete system with ``dt = 1 / fs``.

    Examples
    --------
    >>> import control
    >>> Kz = tustin(control.tf([1], [0.01, 1]), 1024.0)
    >>> Kz.dt == 1 / 1024, round(float(Kz.dcgain()), 12)
    (True, 1.0)
    >>> import numpy as np
    >>> z = np.exp(2j * np.pi * 100.0 / 1024.0)                 # 100 Hz
    >>> Kp = tustin(control.tf([1], [0.01, 1]), 1024.0, prewarp_hz=100.0)
    >>> round(abs(complex(Kp(z))), 6), round(abs(complex(Kz(z))), 6), round(1 / abs(1 + 2j * np.pi), 6)
    (0.157177, 0.152331, 0.157177)
    """
    fs = check_rate(fs)
    kwargs = {}
    if prewarp_hz is not None:
        p = check_rate(prewarp_hz, "prewarp_hz")
        if p >= fs / 2:
            raise ParameterError("prewarp_hz", f"must be below the Nyquist frequency {fs / 2} Hz, "
                                               f"got {p}")
        kwargs["prewarp_frequency"] = 2 * math.pi * p
    return control.ss(control.sample_system(control.ss(sys), 1.0 / fs, method="tustin", **kwargs))


def zoh(sys: control.LTI, fs: float) -> control.StateSpace:
    """Exact zero-order-hold discretization at ``fs`` (the plant behind a D/A converter).

    Parameters
    ----------
    sys : control.LTI
        Continuous plant.
    fs : float
        Sample rate (Hz).

    Returns
    -------
    control.StateSpace
        Discrete system with ``dt = 1 / fs`` (same DC gain).

    Examples
    --------
    >>> import control
    >>> Pz = zoh(control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9]), 1024.0)    # seed eq. (6.17)
    >>> Pz.nstates, round(float(Pz.dcgain()), 6)                                  # 4.52e9 / 4.93e9
    (4, 0.916836)
    """
    fs = check_rate(fs)
    return control.ss(control.sample_system(control.ss(sys), 1.0 / fs, method="zoh"))
