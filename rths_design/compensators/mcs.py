"""Minimal control synthesis (Stoten & Benchoubane 1993; seed eqs. (1.11)-(1.12)).

``x_c = K_m x_m + K_d x_d`` with ``K_m = alpha int C_e x_e x_m + beta C_e x_e x_m + K_m(0)``
and ``K_d = alpha int C_e x_e x_d + beta C_e x_e x_d + K_d(0)``, where
``x_e = x_r - x_m`` is the error against a first-order reference model
``x_r' = -a (x_r - x_d)`` (unity DC gain, bandwidth ``a``, discretized exactly)
and the integrals are accumulated with the tick.
"""

from __future__ import annotations

import math

import control

from ..exceptions import ParameterError
from ..synthesis.discretize import zoh
from .base import Controller

__all__ = ["MinimalControlSynthesis"]


class MinimalControlSynthesis(Controller):
    """MCS on the step interface (SISO).

    The gains are recorded each tick as ``K_m`` and ``K_d``; with ``alpha = beta = 0`` the
    controller is ``x_c = km0 x_m + kd0 x_d`` (by default ``x_c = x_d``).

    Parameters
    ----------
    fs : float
        Loop rate (Hz).
    bandwidth_hz : float
        Bandwidth ``a / (2 pi)`` (Hz) of the first-order reference model.
    alpha : float
        Integral adaptive gain (``alpha ce`` in 1/(in^2 s)).
    beta : float
        Proportional adaptive gain (``beta ce`` in 1/in^2).
    ce : float
        Error weight ``C_e``.
    km0, kd0 : float
        Initial gains ``K_m(0)`` on ``x_m`` and ``K_d(0)`` on ``x_d`` (dimensionless).

    Examples
    --------
    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.simulate import simulate_tracking
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t, x_d = chirp(duration=2.0)                   # 0.3 in, 0-10 Hz in 2 s (the seed's: 20 s)
    >>> c = MinimalControlSynthesis()
    >>> round(simulate_tracking(G, c, t, x_d).e_t, 2), sorted(c.history)
    (40.78, ['K_d', 'K_m'])
    >>> round(simulate_tracking(G, MinimalControlSynthesis(alpha=0.0, beta=0.0), t, x_d).e_t, 2)   # x_c = x_d
    45.38
    """

    kind = "mcs"

    def __init__(self, fs: float = 1024.0, *, bandwidth_hz: float = 50.0, alpha: float = 100.0,
                 beta: float = 1.0, ce: float = 1.0, km0: float = 0.0, kd0: float = 1.0):
        super().__init__(fs)
        for name, v in (("bandwidth_hz", bandwidth_hz), ("alpha", alpha), ("beta", beta), ("ce", ce)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ParameterError(name, f"must be a number >= 0, got {v!r}")
        a = 2 * math.pi * float(bandwidth_hz)
        Rz = zoh(control.tf([a], [1.0, a]), self.fs)
        self.ra, self.rb, self.rc = float(Rz.A[0, 0]), float(Rz.B[0, 0]), float(Rz.C[0, 0])
        self.alpha, self.beta, self.ce = float(alpha), float(beta), float(ce)
        self.km0, self.kd0 = float(km0), float(kd0)
        self.reset()

    def reset(self) -> None:
        self.xr_state = 0.0
        self.im = self.id = 0.0
        self._history = {}

    def step(self, x_d, x_m):
        xd, xm = float(x_d), float(x_m)
        xr = self.rc * self.xr_state
        xe = xr - xm
        self.im += self.ce * xe * xm * self.dt
        self.id += self.ce * xe * xd * self.dt
        km = self.alpha * self.im + self.beta * self.ce * xe * xm + self.km0
        kd = self.alpha * self.id + self.beta * self.ce * xe * xd + self.kd0
        self.xr_state = self.ra * self.xr_state + self.rb * xd
        self._record(K_m=km, K_d=kd)
        return km * xm + kd * xd
