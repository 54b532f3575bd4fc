"""Nonlinear servo-hydraulic actuator for time-domain simulation (seed Sec. 4.1).

States ``[x_v, p_L, x_m, v]``: spool (valve-current units, mA), load pressure
(psi), piston displacement (in) and velocity (in/s). With every option of
:class:`~rths_design.plants.actuator.NonlinearOptions` off, the equations are
exactly the linear ones whose transfer function is eq. (4.6):

.. code-block:: text

    tau_v x_v'        = -x_v + Kp (x_c(t - T_d) - x_m)                (4.1, 4.4)
    V_t/(4 beta_e) p_L' = Q_v - Cl p_L - A v                          (4.3)
    Q_v               = Kq sat(x_v) r(x_v, p_L) - Kc p_L               (4.2)
    m v'              = A p_L - c v - k x_m - F_c tanh(v / v_s)        (4.5)

with ``r = sqrt((P_s - sgn(x_v) p_L)/P_s)`` for the square-root law (else 1),
``sat`` the spool stroke limit (the spool state itself stops at the limit),
``T_d`` the input delay.

Integration is a fixed-step classical Runge-Kutta scheme with ``substeps``
steps per controller tick; the command is held over the tick (zero-order
hold), as a D/A converter does. The delayed command is sampled at the middle
of each Runge-Kutta substep and held over it, so a delay is resolved to the
substep ``dt/substeps`` (exactly, when it is a multiple of it). The step is checked against the linearized
dynamics (including the friction slope) before a run starts.

The substeps run in one compiled kernel (numba, no fast-math: the same IEEE arithmetic as the
Python it replaced, so the same numbers); the tick's bookkeeping (the held command, the delay's
history) stays in Python.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..exceptions import InputError, SimulationDiverged
from .actuator import ActuatorModel

__all__ = ["NonlinearActuator", "ActuatorResponse", "simulate_actuator"]

# |h * lambda| below which RK4 is stable on the imaginary and negative real axes
_RK4_STABILITY = 2.5
# |h * lambda| the automatic choice of substeps aims at (local error ~ 1e-7)
_RK4_ACCURACY = 0.1


@dataclass(frozen=True)
class ActuatorResponse:
    """Sampled response of the nonlinear actuator.

    Attributes
    ----------
    t : ndarray
        Sample times (s).
    x_c : ndarray
        Command (in) held over each sample interval.
    x_m : ndarray
        Piston displacement (in) at each sample time.
    f_p : ndarray
        Piston force ``A p_L`` (lbf) at each sample time.
    states : ndarray
        ``(N, 4)`` states ``[x_v, p_L, x_m, v]`` at each sample time.
    substeps : int
        Runge-Kutta steps per sample interval used.

    Examples
    --------
    :func:`simulate_actuator` returns one; a 0.1 in step of the Table 4.1
    actuator settles at the command, held by the specimen spring force
    ``k x_m`` (200.32 lb/in times 0.1 in):

    >>> import numpy as np
    >>> from rths_design.plants import TABLE_4_1
    >>> t = np.arange(512) / 1024
    >>> r = simulate_actuator(TABLE_4_1, t, np.full(t.size, 0.1))
    >>> r.states.shape, r.substeps, float(r.x_m[0])
    ((512, 4), 4, 0.0)
    >>> round(float(r.x_m[-1]), 4), round(float(r.f_p[-1]), 2)
    (0.1, 20.03)
    """

    t: np.ndarray
    x_c: np.ndarray
    x_m: np.ndarray
    f_p: np.ndarray
    states: np.ndarray
    substeps: int


class NonlinearActuator:
    """Tick-by-tick nonlinear actuator: ``step(x_c) -> x_m`` at a fixed rate.

    Parameters
    ----------
    model : ActuatorModel
        Physical parameters and the nonlinear options.
    dt : float
        Controller tick (s); the command is held over each tick.
    substeps : int, optional
        Runge-Kutta steps per tick. By default the smallest number that keeps
        ``h |lambda|max <= 0.1`` for the linearized model (friction slope
        included).

    Raises
    ------
    InputError
        A non-positive ``dt``, or ``substeps`` too few for a stable explicit
        integration (the message says how many are needed).

    Examples
    --------
    >>> from rths_design.plants import TABLE_4_1
    >>> act = NonlinearActuator(TABLE_4_1, dt=1/1024)
    >>> for _ in range(1024):
    ...     x = act.step(0.1)
    >>> round(x, 4)   # a 0.1 in step settles within a second (DC gain ~1)
    0.1
    """

    def __init__(self, model: ActuatorModel, dt: float, substeps: int | None = None):
        if not isinstance(model, ActuatorModel):
            raise InputError("model must be an ActuatorModel")
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise InputError(f"dt must be a positive number of seconds, got {dt!r}")
        self.model = model
        self.dt = float(dt)
        lam = self.fastest_rate()
        needed = max(1, math.ceil(self.dt * lam / _RK4_STABILITY))
        if substeps is None:
            substeps = max(1, math.ceil(self.dt * lam / _RK4_ACCURACY))
        elif isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
            raise InputError(f"substeps must be a positive integer, got {substeps!r}")
        elif substeps < needed:
            raise InputError(
                f"substeps={substeps} is unstable for this actuator at dt={self.dt:g} s "
                f"(fastest linearized rate {lam:.4g} 1/s): use at least {needed}")
        self.substeps = int(substeps)
        self.h = self.dt / self.substeps
        self._delay = model.nonlinear.input_delay
        # the delayed held command switches once per tick, at the same fraction of every tick
        phase = (self._delay / self.dt) % 1.0
        self._segments = ((0.0, 1.0),) if min(phase, 1.0 - phase) < 1e-9 else ((0.0, phase), (phase, 1.0))
        self._history: deque[float] = deque(maxlen=int(math.ceil(self._delay / self.dt)) + 2)
        self.reset()

    def fastest_rate(self) -> float:
        """Largest ``|lambda|`` (1/s) of the linearized model, friction slope included."""
        opt = self.model.nonlinear
        c_eff = self.model.c + (opt.coulomb_force / opt.friction_velocity if opt.coulomb_force else 0.0)
        A = self.model.with_parameters(c=c_eff).state_space().A
        return float(np.max(np.abs(np.linalg.eigvals(A))))

    # -- state --------------------------------------------------------------------
    def reset(self, state=None) -> None:
        """Return to rest (or to ``state = [x_v, p_L, x_m, v]``) at ``t = 0``."""
        if state is None:
            self.state = [0.0, 0.0, 0.0, 0.0]
        else:
            s = np.asarray(state, dtype=float).ravel()
            if s.shape != (4,) or not np.all(np.isfinite(s)):
                raise InputError("state must be 4 finite numbers [x_v, p_L, x_m, v]")
            self.state = [float(v) for v in s]
        self.t = 0.0
        self.k = 0
        self._history.clear()

    @property
    def x_m(self) -> float:
        """Current piston displacement (in)."""
        return self.state[2]

    @property
    def force(self) -> float:
        """Current piston force ``A p_L`` (lbf)."""
        return self.model.A * self.state[1]

    # -- dynamics -------------------------------------------------------------------
    def _command_at(self, tau: float) -> float:
        """Held command seen by the valve at time ``tau`` (input delay applied)."""
        if self._delay == 0.0:
            return self._history[-1]
        j = math.floor((tau - self._delay) / self.dt)
        if j < 0:
            return 0.0
        back = self.k - min(j, self.k)      # ticks back from the current one
        return self._history[-1 - back] if back < len(self._history) else 0.0

    def step(self, x_c: float) -> float:
        """Hold ``x_c`` for one tick, advance, and return ``x_m`` at the tick's end.

        Raises
        ------
        SimulationDiverged
            A state became non-finite.
        """
        x_c = float(x_c)
        if not math.isfinite(x_c):
            raise InputError(f"command x_c must be finite, got {x_c} at t = {self.t:.6g} s")
        self._history.append(x_c)
        p = self.model
        o = p.nonlinear
        Kp, tau, Kq, Kc, Cl, A = p.Kp, p.tau_v, p.Kq, p.Kc, p.Cl, p.A
        inv_comp, m, c, k = 1.0 / p.compliance, p.m, p.c, p.k
        Ps, lim, Fc, vs = o.supply_pressure, o.spool_limit, o.coulomb_force, o.friction_velocity
        command = self._command_at
        prm = (Kp, tau, Kq, Kc, Cl, A, inv_comp, m, c, k, -1.0 if Ps is None else Ps,
               -1.0 if lim is None else lim, Fc or 0.0, vs)
        xv, pl, x, v = self.state
        t0 = self.t
        for a, b in self._segments:        # the delayed command is constant on each segment
            u = command(t0 + 0.5 * (a + b) * self.dt)
            n = max(1, math.ceil(self.substeps * (b - a) - 1e-9))
            h = (b - a) * self.dt / n         # never longer than dt / substeps
            xv, pl, x, v = _rk4_substeps(prm, u, xv, pl, x, v, h, n)
        if not all(math.isfinite(z) for z in (xv, pl, x, v)):
            raise SimulationDiverged(t0 + self.dt, "actuator state became non-finite")
        self.state = [xv, pl, x, v]
        self.k += 1
        self.t = self.k * self.dt
        return x


@njit(cache=True)
def _rates(prm, u, xv, pl, x, v):
    """The right-hand side of the module docstring's equations (``prm`` as built by ``step``;
    a negative supply pressure or spool limit means none)."""
    Kp, tau, Kq, Kc, Cl, A, inv_comp, m, c, k, Ps, lim, Fc, vs = prm
    dxv = (-xv + Kp * (u - x)) / tau
    xo = xv
    if lim >= 0.0:
        if xv >= lim:
            xo = lim
            dxv = min(dxv, 0.0)
        elif xv <= -lim:
            xo = -lim
            dxv = max(dxv, 0.0)
    q = Kq * xo
    if Ps >= 0.0:
        q *= math.sqrt(max(Ps - (pl if xo >= 0 else -pl), 0.0) / Ps)   # sgn(x_v) p_L, signed
    dpl = inv_comp * (q - Kc * pl - Cl * pl - A * v)
    force = A * pl - c * v - k * x
    if Fc != 0.0:
        force -= Fc * math.tanh(v / vs)
    return dxv, dpl, v, force / m


@njit(cache=True)
def _rk4_substeps(prm, u, xv, pl, x, v, h, n):
    """``n`` classical Runge-Kutta substeps of length ``h`` with the command ``u`` held."""
    lim = prm[11]
    for _ in range(n):
        k1 = _rates(prm, u, xv, pl, x, v)
        k2 = _rates(prm, u, xv + 0.5 * h * k1[0], pl + 0.5 * h * k1[1], x + 0.5 * h * k1[2], v + 0.5 * h * k1[3])
        k3 = _rates(prm, u, xv + 0.5 * h * k2[0], pl + 0.5 * h * k2[1], x + 0.5 * h * k2[2], v + 0.5 * h * k2[3])
        k4 = _rates(prm, u, xv + h * k3[0], pl + h * k3[1], x + h * k3[2], v + h * k3[3])
        xv += h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        pl += h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        x += h / 6.0 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
        v += h / 6.0 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
        if lim >= 0.0:
            xv = min(max(xv, -lim), lim)
    return xv, pl, x, v


def simulate_actuator(model: ActuatorModel, t, x_c, *, substeps: int | None = None) -> ActuatorResponse:
    """Drive the nonlinear actuator from rest with a sampled command.

    Parameters
    ----------
    model : ActuatorModel
        Parameters and nonlinear options.
    t : array_like
        Uniform sample times (s), starting anywhere; ``dt = t[1] - t[0]``.
    x_c : array_like
        Command (in) at each sample time, held until the next one.
    substeps : int, optional
        Runge-Kutta steps per sample interval (see :class:`NonlinearActuator`).

    Returns
    -------
    ActuatorResponse
        ``x_m[i]`` is the displacement at ``t[i]``; ``x_m[0]`` is the rest value.

    Examples
    --------
    >>> import numpy as np
    >>> from rths_design.plants import TABLE_4_1
    >>> t = np.arange(2048) / 1024
    >>> r = simulate_actuator(TABLE_4_1, t, np.full(t.size, 0.1))
    >>> round(float(r.x_m[-1]), 4)
    0.1
    """
    t = np.asarray(t, dtype=float).ravel()
    u = np.asarray(x_c, dtype=float).ravel()
    if t.size < 2 or t.shape != u.shape:
        raise InputError(f"t and x_c must be 1-D of equal length >= 2 (got {t.size} and {u.size})")
    dt = np.diff(t)
    if not np.all(np.isfinite(t)) or np.any(dt <= 0) or np.ptp(dt) > 1e-9 * max(dt[0], 1e-300) * t.size:
        raise InputError("t must be finite, increasing and uniformly sampled")
    act = NonlinearActuator(model, float(dt.mean()), substeps)
    states = np.empty((t.size, 4))
    states[0] = act.state
    for i in range(t.size - 1):
        act.step(u[i])
        states[i + 1] = act.state
    return ActuatorResponse(t=t, x_c=u, x_m=states[:, 2].copy(), f_p=model.A * states[:, 1],
                            states=states, substeps=act.substeps)
