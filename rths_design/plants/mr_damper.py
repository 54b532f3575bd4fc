"""The phenomenological Bouc-Wen model of an MR damper (seed eqs. (9.1)-(9.4), Table 9.1).

Spencer, Dyke, Sain & Carlson (1997), the model of seed Fig. 9.1:

- ``F = alpha(u) z + c0(u)(x' - y') + k0 (x - y) + k1 (x - x0)``  (eq. (9.1)),
  which equals ``c1(u) y' + k1 (x - x0)``;
- ``z' = -gamma |x' - y'| z |z|^(n-1) - beta (x' - y') |z|^n + A (x' - y')``  (eq. (9.2));
- ``y' = (alpha z + c0 x' + k0 (x - y)) / (c0 + c1)`` (the internal
  displacement of the model; the seed prints only its consequences);
- ``alpha, c0, c1`` linear in the filtered voltage ``u``  (eq. (9.3));
- ``u' = -eta (u - v)``  (eq. (9.4)).

Units: in, lbf, s, V (Table 9.1). :func:`simulate_damper` integrates the
states ``[z, y, u]`` for given displacement and velocity samples with fixed
RK4 substeps (the displacement and velocity are interpolated linearly within
a step and the voltage is held) in one compiled loop over independent tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np
from numba import njit

from ..exceptions import ParameterError

__all__ = ["BoucWenParameters", "TABLE_9_1", "simulate_damper", "damper_force", "DamperState"]


@dataclass(frozen=True)
class BoucWenParameters:
    """Parameters of the model (names of seed Table 9.1).

    Units follow from the in, lbf, s, V of Table 9.1 with the evolutionary
    variable ``z`` in inches; the voltage-dependent ones are eq. (9.3),
    ``alpha = alpha_a + alpha_b u``, ``c0 = c0a + c0b u``, ``c1 = c1a + c1b u``.

    Parameters
    ----------
    alpha_a, alpha_b : float
        Bouc-Wen stiffness of eq. (9.1) at 0 V (lbf/in) and its change per volt (lbf/in/V).
    c0a, c0b : float
        Viscous damping at large velocity (lb-s/in) and its change per volt (lb-s/in/V).
    c1a, c1b : float
        Viscous damping at low velocity, the dashpot that produces the roll-off
        (lb-s/in), and its change per volt (lb-s/in/V).
    k0 : float
        Stiffness at large velocity (lbf/in).
    k1 : float
        Accumulator stiffness (lbf/in).
    gamma, beta : float
        Shape parameters of the hysteresis loop, eq. (9.2) (in^-n, i.e. in^-2 for ``n = 2``).
    A : float
        Scale of eq. (9.2) (dimensionless).
    x0 : float
        Initial displacement of the accumulator spring ``k1`` (in).
    n : float
        Exponent of eq. (9.2), ``>= 1``.
    eta : float
        Rate of the first-order voltage filter of eq. (9.4) (1/s), positive.

    Raises
    ------
    ParameterError
        A value that is not a finite number, ``n < 1`` or ``eta <= 0``.

    Examples
    --------
    >>> TABLE_9_1.alpha_a, TABLE_9_1.n, TABLE_9_1.eta            # seed Table 9.1: 10.97, 2, 60
    (10.97, 2.0, 60.0)
    >>> TABLE_9_1.as_array().shape, BoucWenParameters.from_array(TABLE_9_1.as_array()) == TABLE_9_1
    ((14,), True)
    >>> TABLE_9_1.with_(c0a=4.0).c0a
    4.0
    """

    alpha_a: float
    alpha_b: float
    c0a: float
    c0b: float
    c1a: float
    c1b: float
    k0: float
    k1: float
    gamma: float
    beta: float
    A: float
    x0: float
    n: float
    eta: float

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(f.name, f"must be a finite number, got {v!r}")
        if self.n < 1:
            raise ParameterError("n", f"must be >= 1, got {self.n}")
        if self.eta <= 0:
            raise ParameterError("eta", f"must be > 0, got {self.eta}")

    def as_array(self) -> np.ndarray:
        """The 14 parameters as a float array, in Table 9.1's order (the field order)."""
        return np.array([getattr(self, f.name) for f in fields(self)])

    @classmethod
    def from_array(cls, a) -> "BoucWenParameters":
        """The parameters from 14 numbers in Table 9.1's order (:meth:`as_array`'s inverse)."""
        return cls(*[float(x) for x in a])

    def with_(self, **changes) -> "BoucWenParameters":
        """A copy with some parameters changed (validated like the original)."""
        return replace(self, **changes)


#: Seed Table 9.1 (LORD RD-8041-1).
TABLE_9_1 = BoucWenParameters(alpha_a=10.97, alpha_b=33.59, c0a=3.72, c0b=5.96, c1a=11.93, c1b=82.14,
                              k0=11.08, k1=0.01, gamma=23.44, beta=23.44, A=155.32, x0=0.0, n=2.0,
                              eta=60.0)


_NAMES = ("alpha_a", "alpha_b", "c0a", "c0b", "c1a", "c1b", "k0", "k1", "gamma", "beta", "A", "x0",
          "n", "eta")


def simulate_damper(p, t, x, xd, volts, *, substeps: int = 4, state0=None) -> np.ndarray:
    """Damper force for sampled displacement ``x`` and velocity ``xd`` (in, in/s).

    ``x``, ``xd`` and ``volts`` may be ``(N,)`` or ``(tests, N)`` (independent
    tests integrated together); ``p`` is a :class:`BoucWenParameters` or a
    ``(tests, 14)`` matrix of parameter sets in Table 9.1's order (so that
    many candidate parameter sets are integrated in one pass). ``state0`` defaults to ``z = 0``, ``y = x[0]``,
    ``u = 0`` (voltage switched on at ``t[0]``). Returns the force, same shape.

    Parameters
    ----------
    p : BoucWenParameters or array_like
        One parameter set, or a ``(tests, 14)`` matrix of them in Table 9.1's order.
    t : array_like
        ``(N,)`` sample times (s), increasing (the steps may differ), ``N >= 2``.
    x : array_like
        Displacement (in), ``(N,)`` or ``(tests, N)``.
    xd : array_like
        Velocity (in/s), broadcast with ``x``.
    volts : float or array_like
        Command voltage (V), held over each step; broadcast with ``x``.
    substeps : int
        RK4 substeps per sample step, 1-1000.
    state0 : array_like, optional
        Initial states ``[z, y, u]`` (in, in, V), one set or ``(3, tests)``.

    Returns
    -------
    ndarray
        Force (lbf) at each sample, ``(N,)`` when ``x``, ``xd`` and ``volts`` are
        all at most 1-D and one parameter set is given, else ``(tests, N)`` (one
        row per parameter set and per test, broadcast together).

    Raises
    ------
    ParameterError
        A time vector that does not match the samples, non-finite samples, a
        bad ``substeps`` or a parameter matrix without 14 columns.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 1.2, 1 / 1024)
    >>> w = 2 * np.pi * 2.5
    >>> F = simulate_damper(TABLE_9_1, t, 0.2 * np.sin(w * t), 0.2 * w * np.cos(w * t), 3.0)
    >>> 150 < float(np.max(F[-410:])) < 450                    # lbf at 3 V, 2.5 Hz, 0.2 in
    True

    The seed's four constant-voltage tests (0-3 V, Sec. 9.1) in one pass, peak force (lbf):

    >>> x, xd = 0.2 * np.sin(w * t), 0.2 * w * np.cos(w * t)
    >>> F4 = simulate_damper(TABLE_9_1, t, x, xd, np.array([[0.0], [1.0], [2.0], [3.0]]))
    >>> F4.shape, np.max(F4[:, -410:], axis=1).round(0).tolist()
    ((4, 1229), [24.0, 101.0, 176.0, 250.0])

    Two parameter sets against one test:

    >>> P = np.stack([TABLE_9_1.as_array(), TABLE_9_1.with_(c0a=7.44).as_array()])
    >>> np.max(simulate_damper(P, t, x, xd, 0.0)[:, -410:], axis=1).round(0).tolist()
    [24.0, 27.0]
    """
    t = np.asarray(t, dtype=float)
    one = max(np.ndim(x), np.ndim(xd), np.ndim(volts)) <= 1
    x, xd, v = np.broadcast_arrays(*(np.atleast_2d(np.asarray(a, dtype=float)) for a in (x, xd, volts)))
    if t.ndim != 1 or x.shape[-1] != t.size or t.size < 2:
        raise ParameterError("t", "must be a time vector matching the samples")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(xd)) and np.all(np.isfinite(v))):
        raise ParameterError("x", "displacement, velocity and voltage must be finite")
    if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 1000:
        raise ParameterError("substeps", f"must be an integer 1-1000, got {substeps!r}")
    if isinstance(p, BoucWenParameters):
        P = p.as_array()[None, :]
    else:
        P = np.atleast_2d(np.asarray(p, dtype=float))
        if P.shape[1] != len(_NAMES):
            raise ParameterError("p", f"a parameter matrix needs {len(_NAMES)} columns")
    x, xd, v = np.broadcast_arrays(x, xd, v, np.zeros((P.shape[0], 1)))[:3]
    P = np.broadcast_to(P, (x.shape[0], P.shape[1]))
    one = one and P.shape[0] == 1
    dt = np.diff(t)
    tests = x.shape[0]
    if state0 is None:
        state = np.stack([np.zeros(tests), x[:, 0].copy(), np.zeros(tests)])
    else:
        state = np.array(state0, dtype=float).reshape(3, -1) * np.ones((3, tests))
    F = _records_kernel(np.ascontiguousarray(P), np.ascontiguousarray(x), np.ascontiguousarray(xd),
                        np.ascontiguousarray(v), dt, substeps, state)
    return F[0] if one else F


@njit(cache=True)
def _bw_rates(pv, x, xd, z, y, u, volts):
    """Rates of ``[z, y, u]`` (eqs. (9.2)-(9.4)) for the parameter vector ``pv`` (Table 9.1's order)."""
    alpha = pv[0] + pv[1] * u
    c0 = pv[2] + pv[3] * u
    c1 = pv[4] + pv[5] * u
    yd = (alpha * z + c0 * xd + pv[6] * (x - y)) / (c0 + c1)
    r = xd - yd
    az = abs(z)
    zn1 = az if pv[12] == 2.0 else az ** (pv[12] - 1.0)
    return -pv[8] * abs(r) * z * zn1 - pv[9] * r * zn1 * az + pv[10] * r, yd, -pv[13] * (u - volts)


@njit(cache=True)
def _bw_advance(pv, z, y, u, x0, x1, v0, v1, volts, dt, sub):
    """The states after one step of ``sub`` RK4 substeps (``x``, ``x'`` linear in the step, the
    voltage held)."""
    h = dt / sub
    dx, dv = x1 - x0, v1 - v0
    for s in range(sub):
        a0, a1, a2 = s / sub, (s + 0.5) / sub, (s + 1.0) / sub
        xa, xm, xb = x0 + a0 * dx, x0 + a1 * dx, x0 + a2 * dx
        va, vm, vb = v0 + a0 * dv, v0 + a1 * dv, v0 + a2 * dv
        z1, y1, u1 = _bw_rates(pv, xa, va, z, y, u, volts)
        z2, y2, u2 = _bw_rates(pv, xm, vm, z + 0.5 * h * z1, y + 0.5 * h * y1, u + 0.5 * h * u1, volts)
        z3, y3, u3 = _bw_rates(pv, xm, vm, z + 0.5 * h * z2, y + 0.5 * h * y2, u + 0.5 * h * u2, volts)
        z4, y4, u4 = _bw_rates(pv, xb, vb, z + h * z3, y + h * y3, u + h * u3, volts)
        z += h / 6.0 * (z1 + 2.0 * z2 + 2.0 * z3 + z4)
        y += h / 6.0 * (y1 + 2.0 * y2 + 2.0 * y3 + y4)
        u += h / 6.0 * (u1 + 2.0 * u2 + 2.0 * u3 + u4)
    return z, y, u


@njit(cache=True)
def _bw_force(pv, z, y, u, x, xd):
    """Force of eq. (9.1)."""
    alpha = pv[0] + pv[1] * u
    c0 = pv[2] + pv[3] * u
    c1 = pv[4] + pv[5] * u
    yd = (alpha * z + c0 * xd + pv[6] * (x - y)) / (c0 + c1)
    return alpha * z + c0 * (xd - yd) + pv[6] * (x - y) + pv[7] * (x - pv[11])


def damper_force(p: BoucWenParameters, x, xd, state) -> np.ndarray:
    """Force of eq. (9.1) for displacement, velocity and states ``[z, y, u]`` (broadcast).

    Parameters
    ----------
    p : BoucWenParameters
        The model.
    x : float or array_like
        Displacement (in).
    xd : float or array_like
        Velocity (in/s).
    state : sequence of three floats or arrays
        ``(z, y, u)``: evolutionary variable (in), internal displacement (in)
        and filtered voltage (V), as :class:`DamperState` holds them.

    Returns
    -------
    ndarray
        Force (lbf), the broadcast shape of the arguments (0-d for numbers).

    Examples
    --------
    At rest with ``z = 0`` only the dashpot ``c0`` acts on the part of the
    velocity the internal displacement ``y`` does not take up:

    >>> round(float(damper_force(TABLE_9_1, 0.0, 1.0, (0.0, 0.0, 0.0))), 4)
    2.8358
    >>> damper_force(TABLE_9_1, [0.0, 0.1], [1.0, 2.0], (0.0, 0.0, 0.0)).round(4).tolist()
    [2.8358, 6.5171]
    """
    z, y, u = state
    return _force_vec(p.as_array(), z, y, u, x, xd)


_force_vec = np.vectorize(lambda pv, z, y, u, x, xd: _bw_force(pv, float(z), float(y), float(u), float(x),
                                                                float(xd)), excluded={0})


@njit(cache=True)
def _records_kernel(P, x, xd, v, dt, sub, S0):
    """:func:`simulate_damper`'s loop: test ``i`` with parameters ``P[i]`` from states ``S0[:, i]``."""
    T, N = x.shape
    F = np.empty((T, N))
    for i in range(T):
        pv = P[i]
        z, y, u = S0[0, i], S0[1, i], S0[2, i]
        F[i, 0] = _bw_force(pv, z, y, u, x[i, 0], xd[i, 0])
        for k in range(N - 1):
            z, y, u = _bw_advance(pv, z, y, u, x[i, k], x[i, k + 1], xd[i, k], xd[i, k + 1], v[i, k], dt[k], sub)
            F[i, k + 1] = _bw_force(pv, z, y, u, x[i, k + 1], xd[i, k + 1])
    return F


class DamperState:
    """One damper stepped tick by tick (the simulator's fast path, compiled with numba).

    The same compiled step as :func:`simulate_damper`; ``force(x, v)``
    gives eq. (9.1) for the current states. ``pv`` is the parameter vector
    handed to the compiled kernels (:meth:`BoucWenParameters.as_array`).

    Parameters
    ----------
    p : BoucWenParameters
        The model.
    x0 : float
        Initial displacement (in): the internal displacement starts at ``y = x0``,
        with ``z = 0`` and ``u = 0`` (as :func:`simulate_damper`'s default ``state0``).
    substeps : int
        RK4 substeps per :meth:`step`.

    Attributes
    ----------
    z, y, u : float
        Current states: evolutionary variable (in), internal displacement (in),
        filtered voltage (V).

    Examples
    --------
    >>> d = DamperState(TABLE_9_1)
    >>> d.step(0.0, 0.01, 0.0, 1.0, 3.0, 1 / 1024)       # one tick at 3 V: the filtered voltage rises
    >>> round(d.u, 4)
    0.1707
    >>> round(d.force(0.01, 1.0), 3) == round(float(damper_force(TABLE_9_1, 0.01, 1.0, (d.z, d.y, d.u))), 3)
    True
    """

    def __init__(self, p: BoucWenParameters, x0: float = 0.0, substeps: int = 4):
        self.p, self.sub = p, int(substeps)
        self.pv = p.as_array()
        self.z, self.y, self.u = 0.0, float(x0), 0.0

    def step(self, x0, x1, v0, v1, volts, dt):
        """Advance the states over ``dt`` (s): displacement ``x0 -> x1`` (in) and velocity
        ``v0 -> v1`` (in/s), both linear in the step, ``volts`` (V) held. Returns None."""
        self.z, self.y, self.u = _bw_advance(self.pv, self.z, self.y, self.u, float(x0), float(x1), float(v0),
                                             float(v1), float(volts), float(dt), self.sub)

    def force(self, x, xd):
        """Force of eq. (9.1) (lbf) at displacement ``x`` (in), velocity ``xd`` (in/s), current states."""
        return _bw_force(self.pv, self.z, self.y, self.u, float(x), float(xd))
