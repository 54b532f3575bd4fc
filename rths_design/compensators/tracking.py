"""Tracking simulations of the seed's Ch. 5-6 (chirp, E_T of eq. 6.15) and parameter tuning.

:func:`simulate_tracking` runs any controller of the step interface against
an LTI plant discretized exactly with a zero-order hold at the controller
rate: at tick ``k`` the controller receives ``x_d[k]`` and the measured
``x_m[k]`` (the plant output at ``kT``, before the new command) and its
``x_c[k]`` is held over the next step (the seed-numbers.md convention). A
response that exceeds 1e6 times the command's peak stops the run with
:class:`~rths_design.exceptions.SimulationDiverged`.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.signal

from ..exceptions import ParameterError, SimulationDiverged
from .base import Controller

__all__ = ["chirp", "tracking_error", "TrackingResult", "simulate_tracking", "tune", "TuningCurve",
           "kp_family"]


def chirp(amplitude: float = 0.3, f0: float = 0.0, f1: float = 10.0, duration: float = 20.0,
          fs: float = 1024.0) -> tuple[np.ndarray, np.ndarray]:
    """The seed's tracking command: a linear sine chirp ``f0 -> f1`` (0.3 in, 0-10 Hz, Sec. 6.3).

    Decision: 20 s (the seed gives no duration; E_T changes by 0.2% between 10 and 40 s).
    """
    t = np.arange(int(round(duration * fs))) / fs
    return t, amplitude * scipy.signal.chirp(t, f0, duration, f1, method="linear", phi=-90)


def tracking_error(x_d, x_m) -> float:
    """Normalized RMS tracking error of seed eq. (6.15), in percent."""
    x_d, x_m = np.asarray(x_d, dtype=float), np.asarray(x_m, dtype=float)
    return float(100.0 * np.sqrt(np.mean((x_d - x_m) ** 2) / np.mean(x_d ** 2)))


@dataclass(frozen=True)
class TrackingResult:
    """``t, x_d, x_c, x_m`` and ``e_t`` (eq. 6.15, %)."""

    t: np.ndarray
    x_d: np.ndarray
    x_c: np.ndarray
    x_m: np.ndarray
    e_t: float


def simulate_tracking(plant, controller: Controller, t, x_d) -> TrackingResult:
    """Closed-loop tracking of ``x_d`` by ``controller`` on the continuous SISO ``plant``."""
    t = np.asarray(t, dtype=float)
    x_d = np.asarray(x_d, dtype=float)
    if t.shape != x_d.shape or t.ndim != 1 or t.size < 2:
        raise ParameterError("x_d", "must match the time vector")
    if not np.allclose(np.diff(t), controller.dt, rtol=1e-6):
        raise ParameterError("t", f"must be sampled at the controller's rate {controller.fs:g} Hz")
    P = control.ss(plant)
    if P.dt not in (0, None) or (P.ninputs, P.noutputs) != (1, 1) or np.any(P.D != 0):
        raise ParameterError("plant", "must be a continuous, strictly proper SISO plant")
    Pz = control.sample_system(P, controller.dt, method="zoh")
    A, B, C = Pz.A, Pz.B[:, 0], Pz.C[0]
    x = np.zeros(A.shape[0])
    xc = np.empty_like(x_d)
    xm = np.empty_like(x_d)
    limit = 1e6 * max(np.max(np.abs(x_d)), 1e-12)
    controller.reset()
    for k in range(t.size):
        xm[k] = C @ x
        if not np.isfinite(xm[k]) or abs(xm[k]) > limit:
            raise SimulationDiverged(float(t[k]), f"response exceeded {limit:.3g}")
        xc[k] = controller.step(x_d[k], xm[k])
        x = A @ x + B * xc[k]
    return TrackingResult(t=t, x_d=x_d, x_c=xc, x_m=xm, e_t=tracking_error(x_d, xm))


@dataclass(frozen=True)
class TuningCurve:
    """E_T against a controller parameter (seed Figs. 6.4, 6.8)."""

    values: np.ndarray
    e_t: np.ndarray
    best: float
    best_e_t: float


def tune(plant, make, values, t, x_d) -> TuningCurve:
    """Chirp E_T for ``make(v)`` over ``values``; the optimum is the smallest E_T."""
    vals = np.asarray(values, dtype=float)
    errs = []
    for v in vals:
        try:
            errs.append(simulate_tracking(plant, make(float(v)), t, x_d).e_t)
        except SimulationDiverged:
            errs.append(np.inf)
    errs = np.array(errs)
    i = int(np.argmin(errs))
    return TuningCurve(values=vals, e_t=errs, best=float(vals[i]), best_e_t=float(errs[i]))


def kp_family(G, kp: float, kp_nominal: float) -> control.TransferFunction:
    """The plant at inner-loop gain ``kp`` from an identified eq. (4.6)-form plant at ``kp_nominal``.

    Eq. (4.6): only the numerator and the constant denominator term depend on
    ``Kp`` (both by ``Kp Kq A``), so ``num -> num kp/kp0`` and
    ``den[-1] -> den[-1] + num (kp/kp0 - 1)``.
    """
    T = control.tf(G)
    num = np.asarray(T.num[0][0], dtype=float)
    den = np.asarray(T.den[0][0], dtype=float).copy()
    if num.size != 1:
        raise ParameterError("G", "needs the eq. 4.6 form (constant numerator)")
    ratio = kp / kp_nominal
    den[-1] = den[-1] + num[0] * (ratio - 1.0)
    return control.tf(num * ratio, den)
