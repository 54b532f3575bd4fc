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

    Examples
    --------
    >>> import control
    >>> Kz = tustin(control.tf([1], [0.01, 1]), 1024.0)
    >>> Kz.dt == 1 / 1024, round(float(Kz.dcgain()), 12)
    (True, 1.0)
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
    """Exact zero-order-hold discretization at ``fs`` (the plant behind a D/A converter)."""
    fs = check_rate(fs)
    return control.ss(control.sample_system(control.ss(sys), 1.0 / fs, method="zoh"))
