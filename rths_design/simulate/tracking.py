"""Tracking tests: a prescribed ``x_d`` through the actuator loop, and its E_T (seed eq. (6.15)).

This is the one tracking simulator of the toolbox: the chirp tracking errors
of the compensators (seed Ch. 5-6, Tables 6.1-6.3), the tracking constraint
of the robust design and ``rths-design design --method ...`` all come from
:func:`simulate_tracking`.

Timing (the seed-numbers.md convention, the same as the RTHS loop): at tick
``k`` the controller receives ``x_d[k]`` and the measured ``x_m[k]`` (the
plant output at ``kT``, before the new command); its ``x_c[k]`` is held over
the next step (the plant behind a zero-order hold). Two back ends, like
:func:`~rths_design.simulate.simulate_rths`:

- **linear** (LTI plant, linear controller, no noise, quantization,
  saturation, specimen or extra delay): the tracking loop assembled into one
  discrete system (:func:`~rths_design.lti.tracking_loop` on the ZOH plant)
  and run by the compiled recursion (:func:`~rths_design.lti.dlsim`);
- **tick**: the RTHS tick loop with the numerical substructure replaced by
  the prescribed ``x_d``: any :class:`~rths_design.compensators.Controller`
  (adaptive ones included), the physical actuator model, noise,
  quantization, saturation, extra loop delay and a specimen force.

The two agree to rounding (tested to 1e-9). A response that exceeds
``divergence_factor`` times the command's peak stops the run with
:class:`~rths_design.exceptions.SimulationDiverged` ("unstable at t = ...").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np
import pandas as pd

from ..compensators.base import Controller, LinearController
from ..delays import delayed_discrete
from ..exceptions import ParameterError, SimulationDiverged
from ..lti import dlsim, tracking_loop
from ..plants.model import linear_parts
from ..rths.partition import Partition
from ..signals import tracking_error
from ..synthesis.discretize import zoh
from .ground_motion import GroundMotion
from .indices import _delay_ms, _npeak
from .loop import _as_controller, _linear_plant, _tick

__all__ = ["TrackingResult", "simulate_tracking"]


@dataclass(frozen=True)
class TrackingResult:
    """A simulated tracking test.

    Attributes
    ----------
    t : ndarray
        Time (s), ``N`` samples.
    x_d, x_c, x_m, f_m : ndarray
        Desired, commanded and measured displacement and measured force: ``(N,)`` for one
        actuator, ``(n, N)`` for several.
    e_t : float
        Seed eq. (6.15) in percent; for several actuators the worst channel's.
    metrics : dict
        Per actuator (``dof1``, ...): ``E_T`` (%), ``J1`` (tracking delay, ms) and ``J3`` (peak
        error, % of the peak of ``x_d``); definitions in :mod:`rths_design.simulate.loop`.
    backend : str
        ``"linear"`` or ``"tick"``.

    Examples
    --------
    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t, x_d = chirp()                                              # 0.3 in, 0-10 Hz, 20 s
    >>> r = simulate_tracking(G, loopshape(G).discrete, t, x_d)
    >>> round(r.e_t, 2), r.x_m.shape                                  # seed Table 6.3, H-inf: lab 4.59
    (2.54, (20480,))
    >>> {k: round(v, 2) for k, v in r.metrics["dof1"].items()}, list(r.frame.columns)
    ({'E_T': 2.54, 'J1': 0.16, 'J3': 5.63}, ['t', 'x_d', 'x_c', 'x_m', 'f_m'])
    """

    t: np.ndarray
    x_d: np.ndarray
    x_c: np.ndarray
    x_m: np.ndarray
    f_m: np.ndarray
    e_t: float
    metrics: dict = field(default_factory=dict)
    backend: str = ""

    @property
    def frame(self) -> pd.DataFrame:
        """``t`` and per actuator ``x_d, x_c, x_m, f_m`` (suffixes ``1..n`` for several)."""
        cols = {"t": self.t}
        rows = [np.atleast_2d(a) for a in (self.x_d, self.x_c, self.x_m, self.f_m)]
        n = rows[0].shape[0]
        for i in range(n):
            sfx = "" if n == 1 else str(i + 1)
            cols.update({f"x_d{sfx}": rows[0][i], f"x_c{sfx}": rows[1][i], f"x_m{sfx}": rows[2][i],
                         f"f_m{sfx}": rows[3][i]})
        return pd.DataFrame(cols)


def _rate(controller) -> float:
    if isinstance(controller, Controller):
        return controller.fs
    K = control.ss(controller)
    if K.dt in (0, None) or K.dt is True:
        raise ParameterError("controller", "must be a discrete-time system or a Controller")
    return 1.0 / K.dt


def simulate_tracking(plant, controller, t, x_d, *, specimen: Partition | None = None, noise_xm: float = 0.0,
                      seed: int = 0, quantization: float | None = None, saturation: float | None = None,
                      delay_samples: int = 0, divergence_factor: float = 1e6,
                      backend: str = "auto") -> TrackingResult:
    """Track the prescribed ``x_d`` with ``controller`` on ``plant`` (module docstring).

    Parameters
    ----------
    plant : control.LTI, Model or ActuatorModel
        Continuous plant ``x_c -> x_m`` (``n x n``, strictly proper), or the physical
        actuator model (nonlinear options included, one actuator).
    controller : control.StateSpace or Controller
        Discrete, at the rate of ``t``; a state-space system maps ``[x_d; x_m]`` to ``x_c``.
    t : array_like
        Time (s), uniformly sampled at the controller's rate.
    x_d : array_like
        The command: ``(N,)`` for one actuator, ``(n, N)`` for several.
    specimen : Partition, optional
        Its experimental part is the specimen whose force ``f_m`` is reported (default: no
        specimen, ``f_m = 0``).
    noise_xm : float
        RMS of white noise on the measured ``x_m`` (in), seeded by ``seed``.
    quantization, saturation : float, optional
        LSB of the A/D and D/A (in); largest ``|x_c|`` (in).
    delay_samples : int
        Extra loop delay between the controller and the plant (samples).
    divergence_factor : float
        The run stops when ``|x_m|`` exceeds this many times the peak of ``x_d``.
    backend : {"auto", "linear", "tick"}
        ``"auto"`` takes the linear back end whenever it applies: an LTI plant and a linear
        controller, no specimen, quantization, saturation or extra delay, and no noise on an
        ``x_m`` the controller reads (noise on an ``x_m`` it ignores, as ``excite``'s open-loop
        command does, is the tick loop's seeded draws added to the linear response).

    Returns
    -------
    TrackingResult

    Raises
    ------
    SimulationDiverged
        When the response exceeds the divergence limit (the time is in the message).
    ParameterError
        For inconsistent arguments (rates, shapes, a back end that does not apply).

    Examples
    --------
    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.synthesis.compensators import no_compensation
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])          # seed eq. (6.17)
    >>> t, x_d = chirp()
    >>> r = simulate_tracking(G, no_compensation(), t, x_d)                 # the inner loop alone
    >>> r.backend, round(r.e_t, 1)                                          # seed Table 6.3: PID
    ('linear', 44.9)
    """
    t = np.asarray(t, dtype=float)
    X = np.atleast_2d(np.asarray(x_d, dtype=float))
    if t.ndim != 1 or t.size < 2 or X.ndim != 2 or X.shape[1] != t.size or not np.all(np.isfinite(X)):
        raise ParameterError("x_d", "must be finite and match the time vector ((N,) or n x N)")
    siso = np.ndim(x_d) == 1
    n = X.shape[0]
    fs = _rate(controller)
    if not np.allclose(np.diff(t), 1.0 / fs, rtol=1e-6):
        raise ParameterError("t", f"must be sampled at the controller's rate {fs:g} Hz")
    ctrl = _as_controller(controller, fs)
    if backend not in ("auto", "linear", "tick"):
        raise ParameterError("backend", f"must be 'auto', 'linear' or 'tick', got {backend!r}")
    # noise on an x_m the controller does not read (its x_m columns are zero, e.g. an open-loop
    # command) never reaches the loop: the linear back end adds the tick loop's noise afterwards
    blind = isinstance(ctrl, LinearController) and not np.any(ctrl.K.B[:, n:]) and not np.any(ctrl.K.D[:, n:])
    linear_ok = (isinstance(ctrl, LinearController) and _linear_plant(plant) and specimen is None
                 and (noise_xm == 0 or blind) and quantization is None and saturation is None and delay_samples == 0)
    if backend == "linear" and not linear_ok:
        raise ParameterError("backend", "the linear back end needs an LTI plant and a linear controller, "
                                        "without noise it reads, quantization, saturation, specimen or extra delay")
    limit = divergence_factor * max(float(np.max(np.abs(X))), 1e-12)
    if linear_ok and backend != "tick":
        P, delays = linear_parts(plant)
        if (P.ninputs, P.noutputs) != (n, n) or np.any(P.D != 0):
            raise ParameterError("plant", f"must be strictly proper and {n} x {n} (one per command)")
        L = tracking_loop(delayed_discrete(P, delays, fs) if np.any(delays) else zoh(P, fs), ctrl.K,
                          with_command=True)
        Y = dlsim(L.A, L.B, L.C, L.D, X)
        xm, xc = Y[:n], Y[n:]
        bad = np.flatnonzero(~np.isfinite(xm).all(axis=0) | (np.max(np.abs(xm), axis=0) > limit))
        if bad.size:
            raise SimulationDiverged(float(t[bad[0]]), f"x_m exceeded {limit:.3g} in")
        if noise_xm:                    # the tick loop's draws: n per tick, in tick order
            xm = xm + noise_xm * np.random.default_rng(seed).standard_normal((t.size, n)).T
        fm = np.zeros_like(xm)
        used = "linear"
    else:
        if specimen is None:
            z = np.zeros((n, n))
            specimen = Partition(np.eye(n), z, np.eye(n), z, z, z, label="no specimen")
        gm = GroundMotion(t, np.zeros_like(t), "none")
        _, xc, xm, fm, _ = _tick(specimen, plant, ctrl, gm, "cr", delay_samples, noise_xm, 0.0, seed,
                                 quantization, saturation, None, 0.0, limit, prescribed=X)
        used = "tick"
    dt = t[1] - t[0]
    met = {f"dof{i + 1}": {"E_T": tracking_error(X[i], xm[i]), "J1": _delay_ms(X[i], xm[i], dt),
                           "J3": _npeak(X[i] - xm[i], X[i])} for i in range(n)}
    e_t = max(m["E_T"] for m in met.values())
    out = (lambda a: a[0]) if siso else (lambda a: a)
    return TrackingResult(t=t, x_d=out(X), x_c=out(xc), x_m=out(xm), f_m=out(fm), e_t=e_t, metrics=met,
                          backend=used)
