"""The classic delay compensators of seed Sec. 1.2 (SISO), on the step interface.

Each acts on the desired displacement history (and, for the adaptive ones,
the measured one). Velocities and accelerations of ``x_d`` are estimated by
backward differences of the samples the controller receives (the step
interface carries displacements only; an integrator that passes its own
velocity and acceleration would do better).

- :class:`InverseCompensator`: eq. (1.7), Chen (2007).
- :class:`AdaptiveInverseCompensator`: eq. (1.8), after Chen & Ricles (2010).
- :class:`PolynomialExtrapolation`: eq. (1.1), Horiuchi et al. (1999).
- :class:`HoriuchiKonno`: eq. (1.2), Horiuchi & Konno (2001).
- :class:`DiscreteFeedforward`: eq. (1.6), Jung & Shing (2006).
- :class:`DarbyDelayEstimation`: eq. (1.3), Darby et al. (2002), with the eq. (1.5) prediction.
- :class:`AhmadizadehDelayEstimation`: eqs. (1.4)-(1.5), Ahmadizadeh et al. (2008).
"""

from __future__ import annotations

import math
from collections import deque

import control
import numpy as np

from ..exceptions import ParameterError
from ..synthesis.compensators import inverse_compensator
from .base import Controller

__all__ = ["InverseCompensator", "AdaptiveInverseCompensator", "PolynomialExtrapolation",
           "HoriuchiKonno", "DiscreteFeedforward", "DarbyDelayEstimation",
           "AhmadizadehDelayEstimation"]


def _num(name, v, lo=None, hi=None):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ParameterError(name, f"must be a finite number, got {v!r}")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise ParameterError(name, f"must be in [{lo}, {hi}], got {v}")
    return float(v)


class _History(Controller):
    """Keeps the last few ``x_d``, ``x_m`` and ``x_c`` samples (newest first)."""

    depth = 4

    def reset(self) -> None:
        self.xd = deque([0.0] * self.depth, maxlen=self.depth)
        self.xm = deque([0.0] * self.depth, maxlen=self.depth)
        self.xc = deque([0.0] * self.depth, maxlen=self.depth)
        self._history = {}

    def _push(self, x_d, x_m):
        self.xd.appendleft(float(x_d))
        self.xm.appendleft(float(x_m))

    def _derivatives(self):
        """Backward-difference velocity and acceleration of ``x_d`` at the current sample."""
        d = self.dt
        v = (self.xd[0] - self.xd[1]) / d
        a = (self.xd[0] - 2 * self.xd[1] + self.xd[2]) / (d * d)
        a1 = (self.xd[1] - 2 * self.xd[2] + self.xd[3]) / (d * d)
        return v, a, a1

    def _out(self, xc):
        self.xc.appendleft(float(xc))
        return float(xc)


class InverseCompensator(Controller):
    """Seed eq. (1.7): ``x_c[k] = alpha x_d[k] - (alpha - 1) x_d[k-1]`` (alpha in samples).

    Its ``linear`` form is :func:`~rths_design.synthesis.compensators.inverse_compensator`.

    Parameters
    ----------
    alpha : float
        The plant's delay in samples (``>= 0``).
    fs : float
        Loop rate (Hz).

    Examples
    --------
    >>> c = InverseCompensator(15)
    >>> [round(c.step(x, 0.0), 6) for x in (0.1, 0.2, 0.2)]      # 15 x_d[k] - 14 x_d[k-1]
    [1.5, 1.6, 0.2]

    On the frame plant with the seed's 20 s chirp (the linear form runs the same law):

    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.simulate import simulate_tracking
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> round(simulate_tracking(G, c.linear, *chirp()).e_t, 2)            # seed Table 6.3: 7.70
    7.47
    """

    kind = "inverse"

    def __init__(self, alpha: float, fs: float = 1024.0):
        super().__init__(fs)
        self.alpha = _num("alpha", alpha, 0.0)
        self.reset()

    def reset(self) -> None:
        self.prev = 0.0
        self._history = {}

    def step(self, x_d, x_m):
        xc = self.alpha * float(x_d) - (self.alpha - 1.0) * self.prev
        self.prev = float(x_d)
        return xc

    @property
    def linear(self) -> control.StateSpace:
        return inverse_compensator(self.alpha, self.fs)


class AdaptiveInverseCompensator(_History):
    """Seed eq. (1.8): ``(alpha + d_alpha) z - (alpha + d_alpha - 1)`` over ``z``.

    ``d_alpha`` follows the tracking indicator of Chen & Ricles (2010), the
    signed area enclosed by the ``x_d``-``x_m`` trajectory accumulated over
    the test (``TI_k = TI_{k-1} + (x_d dx_m - x_m dx_d) / 2``, growing while
    ``x_m`` lags), normalized by the running mean square of ``x_d`` so that
    the gains do not depend on the amplitude: ``d_alpha = k_p TI_k + k_i
    sum(TI) dt``. ``TI`` is already an integral of the lag, so the default is
    ``k_i = 0`` (a second integration makes ``d_alpha`` oscillate). On eq.
    (6.17) from ``alpha = 5`` it settles at ``alpha + d_alpha = 18`` within the
    0-10 Hz chirp (E_T 9.2% against 32.8% for the fixed ``alpha = 5``).

    Parameters
    ----------
    alpha : float
        Initial delay in samples (``>= 0``).
    fs : float
        Loop rate (Hz).
    kp : float
        Gain (samples) on the normalized tracking indicator ``TI``.
    ki : float
        Gain (samples per second) on the integral of ``TI``.
    d_alpha_max : float
        Largest ``|d_alpha|`` (samples).

    Examples
    --------
    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.simulate import simulate_tracking
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t, x_d = chirp(duration=2.0)                   # 0.3 in, 0-10 Hz in 2 s (the seed's: 20 s)
    >>> c = AdaptiveInverseCompensator(5)
    >>> round(simulate_tracking(G, c, t, x_d).e_t, 2), round(c.alpha + c.d_alpha, 1)
    (8.98, 18.1)
    >>> c.history["d_alpha"].shape                     # one value per tick
    (2048,)
    """

    kind = "adaptive-inverse"

    def __init__(self, alpha: float, fs: float = 1024.0, *, kp: float = 2.0, ki: float = 0.0,
                 d_alpha_max: float = 20.0):
        super().__init__(fs)
        self.alpha = _num("alpha", alpha, 0.0)
        self.kp, self.ki = _num("kp", kp, 0.0), _num("ki", ki, 0.0)
        self.d_alpha_max = _num("d_alpha_max", d_alpha_max, 0.0)
        self.reset()

    def reset(self) -> None:
        super().reset()
        self.ti = 0.0
        self.integral = 0.0
        self.d_alpha = 0.0
        self.power = 0.0
        self.count = 0

    def step(self, x_d, x_m):
        xd1, xm1 = self.xd[0], self.xm[0]
        self._push(x_d, x_m)
        xd, xm = self.xd[0], self.xm[0]
        self.count += 1
        self.power += (xd * xd - self.power) / min(self.count, int(self.fs))
        area = 0.5 * ((xd + xd1) * (xm - xm1) - (xm + xm1) * (xd - xd1))
        norm = max(self.power, 1e-12)
        self.ti += area / norm                    # grows while x_m lags x_d
        self.integral += self.ti * self.dt
        self.d_alpha = float(np.clip(self.kp * self.ti + self.ki * self.integral,
                                     -self.d_alpha_max, self.d_alpha_max))
        a = self.alpha + self.d_alpha
        self._record(d_alpha=self.d_alpha)
        return self._out(a * xd - (a - 1.0) * xd1)


class PolynomialExtrapolation(_History):
    """Seed eq. (1.1): the order-``n`` polynomial through the last ``n + 1`` samples of
    ``x_d``, extrapolated ``delay_s`` ahead (Lagrange weights ``a_i``).

    Parameters
    ----------
    delay_s : float
        Prediction time (s), 0-1.
    order : int
        Polynomial order ``n`` (1-6).
    fs : float
        Loop rate (Hz).

    Examples
    --------
    One sample ahead with a parabola: ``x_c = 3 x_d[k] - 3 x_d[k-1] + x_d[k-2]``, exact on a ramp
    once the history is filled:

    >>> c = PolynomialExtrapolation(1 / 1024, order=2)
    >>> c.weights.round(12).tolist(), c.linear.nstates
    ([3.0, -3.0, 1.0], 2)
    >>> [round(c.step(x, 0.0), 6) for x in (0.1, 0.2, 0.3, 0.4)]
    [0.3, 0.3, 0.4, 0.5]

    On the frame plant, 12.5 ms ahead:

    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.simulate import simulate_tracking
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t, x_d = chirp(duration=2.0)                   # 0.3 in, 0-10 Hz in 2 s (the seed's: 20 s)
    >>> round(simulate_tracking(G, PolynomialExtrapolation(0.0125, 2), t, x_d).e_t, 2)
    10.53
    """

    kind = "polynomial"

    def __init__(self, delay_s: float, order: int = 3, fs: float = 1024.0):
        super().__init__(fs)
        self.delay = _num("delay_s", delay_s, 0.0, 1.0)
        if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 6:
            raise ParameterError("order", f"must be an integer 1-6, got {order!r}")
        self.depth = order + 1
        tau = -np.arange(order + 1) * self.dt                   # sample times, newest first
        t = self.delay
        self.weights = np.array([np.prod([(t - tau[j]) / (tau[i] - tau[j]) for j in range(order + 1) if j != i])
                                 for i in range(order + 1)])
        self.reset()

    def step(self, x_d, x_m):
        self._push(x_d, x_m)
        return self._out(float(np.dot(self.weights, list(self.xd)[:self.depth])))

    @property
    def linear(self) -> control.StateSpace:
        """``x_c = sum a_i x_d[k-i]``: an FIR on ``x_d``."""
        n = self.depth - 1
        A = np.eye(n, k=-1) if n else np.zeros((0, 0))
        B = np.zeros((n, 2))
        if n:
            B[0, 0] = 1.0
        C = self.weights[1:][None, :] if n else np.zeros((1, 0))
        D = np.array([[self.weights[0], 0.0]])
        return control.ss(A, B, C, D, self.dt)


class HoriuchiKonno(_History):
    """Seed eq. (1.2): ``x_c = x_d + d v_d + d^2 a_d / 3 + d^2 a_c / 6``, ``a_c = 2 a_d - a_d[k-1]``.

    The velocity and accelerations are backward differences at the current
    sample, which the step interface provides, so the prediction period is
    ``delay_s`` itself (the authors shift to ``Delta t + delta_t`` only when the
    integrator lacks the current-step acceleration).

    Parameters
    ----------
    delay_s : float
        Prediction time ``d`` (s), 0-1.
    fs : float
        Loop rate (Hz).

    Examples
    --------
    On a ramp of 1.024 in/s the prediction is ``x_d + d v`` once the history is filled
    (ticks 4 and 5 here: 0.004 + 0.0128 and 0.005 + 0.0128):

    >>> c = HoriuchiKonno(0.0125)
    >>> [round(c.step(0.001 * k, 0.0), 6) for k in range(1, 6)][3:]
    [0.0168, 0.0178]

    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.simulate import simulate_tracking
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t, x_d = chirp(duration=2.0)                   # 0.3 in, 0-10 Hz in 2 s (the seed's: 20 s)
    >>> round(simulate_tracking(G, HoriuchiKonno(0.0125), t, x_d).e_t, 2)
    9.96
    """

    kind = "horiuchi-konno"

    def __init__(self, delay_s: float, fs: float = 1024.0):
        super().__init__(fs)
        self.delay = _num("delay_s", delay_s, 0.0, 1.0)
        self.reset()

    def step(self, x_d, x_m):
        self._push(x_d, x_m)
        d = self.delay
        v, a, a1 = self._derivatives()
        ac = 2 * a - a1
        return self._out(self.xd[0] + d * v + d * d * a / 3.0 + d * d * ac / 6.0)


class DiscreteFeedforward(_History):
    """Seed eq. (1.6): ``x_c[k] = x_d[k] + k_DFC (x_c[k-1] - x_m[k-1])``.

    With a plant that lags many ticks the correction feeds back a stale error:
    on eq. (6.17) at 1024 Hz ``k_DFC = 1`` diverges and 0.5 gives E_T 27%.

    Parameters
    ----------
    k_dfc : float
        Feedback gain on the previous step's error ``x_c - x_m`` (0-10).
    fs : float
        Loop rate (Hz).

    Examples
    --------
    >>> c = DiscreteFeedforward(0.5)
    >>> [round(c.step(x, m), 6) for x, m in ((0.1, 0.0), (0.2, 0.05), (0.3, 0.1))]
    [0.1, 0.225, 0.3625]

    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.simulate import simulate_tracking
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t, x_d = chirp(duration=2.0)                   # 0.3 in, 0-10 Hz in 2 s (the seed's: 20 s)
    >>> round(simulate_tracking(G, DiscreteFeedforward(0.5), t, x_d).e_t, 2)
    27.68
    >>> from rths_design.exceptions import SimulationDiverged
    >>> try:
    ...     simulate_tracking(G, DiscreteFeedforward(1.0), t, x_d)
    ... except SimulationDiverged as err:
    ...     print(err)
    unstable at t = 0.243164 s: x_m exceeded 3e+05 in
    """

    kind = "dfc"

    def __init__(self, k_dfc: float = 0.5, fs: float = 1024.0):
        super().__init__(fs)
        self.k = _num("k_dfc", k_dfc, 0.0, 10.0)
        self.reset()

    def step(self, x_d, x_m):
        xc1, xm_now = self.xc[0], float(x_m)
        # x_m received now is the response to the previous command: the "previous step" error
        self._push(x_d, x_m)
        return self._out(self.xd[0] + self.k * (xc1 - xm_now))


class _DelayEstimator(_History):
    """Delay estimation followed by the constant-acceleration prediction of eq. (1.5)."""

    def __init__(self, fs, delay0_s, delay_max_s):
        super().__init__(fs)
        self.delay0 = _num("delay0_s", delay0_s, 0.0, 1.0)
        self.delay_max = _num("delay_max_s", delay_max_s, 0.0, 1.0)
        self.reset()

    def reset(self) -> None:
        super().reset()
        self.delay = self.delay0

    def _predict(self):
        v, a, _ = self._derivatives()
        d = self.delay
        self._record(delay_s=d)
        return self._out(self.xd[0] + d * v + 0.5 * d * d * a)


class DarbyDelayEstimation(_DelayEstimator):
    """Seed eq. (1.3): ``d += C_p tanh(C_v (x_d - x_d[k-1]) / dt) (x_d[k-1] - x_m[k-1])``.

    The estimate ``delay`` (s) is kept in ``[0, delay_max_s]`` and recorded as ``delay_s``.

    Parameters
    ----------
    fs : float
        Loop rate (Hz).
    cp : float
        Adaptation gain ``C_p`` (s/in).
    cv : float
        Velocity scale ``C_v`` of the ``tanh`` (s/in).
    delay0_s : float
        Initial estimate (s).
    delay_max_s : float
        Largest estimate (s).

    Examples
    --------
    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.simulate import simulate_tracking
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t, x_d = chirp(duration=2.0)                   # 0.3 in, 0-10 Hz in 2 s (the seed's: 20 s)
    >>> c = DarbyDelayEstimation()
    >>> round(simulate_tracking(G, c, t, x_d).e_t, 2), round(c.delay * 1e3, 1)    # E_T (%), delay (ms)
    (13.22, 12.0)
    """

    kind = "darby"

    def __init__(self, fs: float = 1024.0, *, cp: float = 5e-4, cv: float = 5.0, delay0_s: float = 0.0,
                 delay_max_s: float = 0.05):
        self.cp, self.cv = _num("cp", cp, 0.0), _num("cv", cv, 0.0)
        super().__init__(fs, delay0_s, delay_max_s)

    def step(self, x_d, x_m):
        self._push(x_d, x_m)
        vel = (self.xd[0] - self.xd[1]) / self.dt
        err = self.xd[1] - self.xm[1]           # previous-step error, as in eq. (1.3)
        self.delay = float(np.clip(self.delay + self.cp * math.tanh(self.cv * vel) * err, 0.0, self.delay_max))
        return self._predict()


class AhmadizadehDelayEstimation(_DelayEstimator):
    """Seed eq. (1.4): ``d += 2 G dt (mean3(x_d) - mean3(x_m)) / (x_m - x_m[k-2])``, then eq. (1.5).

    The update is skipped when ``|x_m - x_m[k-2]|`` is below ``eps`` (near turning points
    the ratio is undefined). The estimate ``delay`` (s) is kept in ``[0, delay_max_s]``.

    Parameters
    ----------
    fs : float
        Loop rate (Hz).
    gain : float
        Adaptation gain ``G`` (dimensionless).
    delay0_s : float
        Initial estimate (s).
    delay_max_s : float
        Largest estimate (s).
    eps : float
        Smallest ``|x_m - x_m[k-2]|`` (in) for an update.

    Examples
    --------
    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.simulate import simulate_tracking
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t, x_d = chirp(duration=2.0)                   # 0.3 in, 0-10 Hz in 2 s (the seed's: 20 s)
    >>> c = AhmadizadehDelayEstimation()
    >>> r = simulate_tracking(G, c, t, x_d)
    >>> round(r.e_t, 2), round(float(np.mean(c.history["delay_s"][-500:])) * 1e3, 1)   # E_T (%), ms
    (15.59, 11.5)
    """

    kind = "ahmadizadeh"

    def __init__(self, fs: float = 1024.0, *, gain: float = 0.001, delay0_s: float = 0.0,
                 delay_max_s: float = 0.05, eps: float = 1e-5):
        self.gain, self.eps = _num("gain", gain, 0.0), _num("eps", eps, 0.0)
        super().__init__(fs, delay0_s, delay_max_s)

    def step(self, x_d, x_m):
        self._push(x_d, x_m)
        den = self.xm[0] - self.xm[2]
        if abs(den) > self.eps:
            xd_bar = (self.xd[0] + self.xd[1] + self.xd[2]) / 3.0     # last three points, eq. (1.4)
            xm_bar = (self.xm[0] + self.xm[1] + self.xm[2]) / 3.0
            self.delay = float(np.clip(self.delay + 2 * self.gain * self.dt * (xd_bar - xm_bar) / den,
                                       0.0, self.delay_max))
        return self._predict()
