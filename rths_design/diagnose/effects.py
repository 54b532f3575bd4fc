"""The library of candidate effects: small parameterized augmentations of a plant model.

A model here is the identified linear plant ``x_c -> x_m`` (a transfer-function
file, or eq. (4.6) of a physical actuator + specimen file) with zero or more
effects applied, in this order:

1. the specimen (physical models only): ``specimen_mass`` adds ``dm``
   (lb-s^2/in) and ``specimen_damping`` adds ``dc`` (lb-s/in) to Table 4.1's
   ``m`` and ``c`` before eq. (4.6) is formed;
2. linear factors: ``unmodeled_zero`` multiplies by ``(1 + s/w_z)/(1 + s/w_p)``
   (a zero the model lacks with the pole that keeps it proper; the DC gain is
   kept), ``unmodeled_mode`` by ``(s^2 + 2 zn w s + w^2)/(s^2 + 2 zd w s + w^2)``;
3. ``time_delay``: the held command delayed by ``tau`` (s), any fraction of a
   tick: the hold switches inside the tick (the modified z-transform), exact
   for the linear and the physical forms. **Decision**: the command-path
   nonlinearities of transfer-function models act on the delayed command at
   the samples, fractions by linear interpolation between whole-sample
   shifts (an error of order ``tau_f (T - tau_f) x''``, below 1e-4 of the
   response at 1024 Hz for these plants, yet visible against a 2e-5 in
   noise floor, so the exact form is used wherever the model allows);
4. nonlinear, in a step loop at the record rate (plain floats):
   ``stiffness_nonlinearity`` (a cubic load: the command loses ``kappa x_m^3``,
   in^-2), ``coulomb_friction`` (an equivalent command offset ``delta
   sign(x_m')``, in: the friction force over the loop's stiffness),
   ``deadband`` (width ``b`` in of the servo error ``x_c - x_m``),
   ``flow_saturation`` (the valve's flow limit as a slew-rate limit ``v_max``
   in/s on the command);
5. ``sensor_noise`` (``sigma``, in): white noise on ``x_m``; it changes the
   likelihood, not the prediction.

**Decision**: on a transfer-function model the nonlinear effects act on the
closed-loop plant through its command, the only form such a model allows. On
the physical model (an ``[actuator]``), ``coulomb_friction`` is the force
``F_c tanh(v / 0.01 in/s)`` on the piston and ``flow_saturation`` the spool's
stroke limit (mA), stepped in :func:`_physical_loop` (compiled). The
generator of the tests injects friction, flow saturation and delay with the
nonlinear actuator model (RK4), not with these forms, so the diagnosis is not
tested on its own forms only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.signal
from numba import njit

from ..exceptions import InputError, ParameterError
from ..lti import zoh_matrices
from ..plants.effects import EFFECTS
from ..synthesis.discretize import zoh

__all__ = ["Model", "predict"]


@dataclass(frozen=True)
class Model:
    """A base plant and the effects added to it (``{name: parameter tuple}``).

    Attributes
    ----------
    G : control.TransferFunction
        The identified linear plant (continuous, SISO, strictly proper).
    actuator : ActuatorModel or None
        The physical model behind ``G`` (needed by the specimen effects).
    effects : dict
        Effect name of :data:`rths_design.plants.EFFECTS` -> tuple of its parameters in the
        registry's order and units (e.g. ``{"time_delay": (0.004,)}``, s); a scalar is
        taken as a one-parameter tuple. Checked on construction.
    noise_rms : float or None
        The sensor noise of ``x_m`` the model declares (in), if known.

    Raises
    ------
    InputError
        ``G`` is not a continuous SISO system.
    ParameterError
        An unknown effect, a wrong number of parameters, or a physical effect (specimen
        mass or damping) without an ``actuator``.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> m = Model(G, noise_rms=2e-5)
    >>> m2 = m.with_effect("unmodeled_mode", (40.0, 0.2, 0.05))        # Hz, zeta_n, zeta_d
    >>> m.effects, m2.effects, m2.physical
    ({}, {'unmodeled_mode': (40.0, 0.2, 0.05)}, False)
    >>> L = m2.linear_plant()
    >>> len(L.den[0][0]) - 1, round(float(L.dcgain()), 4)             # two more poles; DC gain kept
    (6, 0.9168)
    >>> Model(G, effects={"time_delay": (1e-3, 2e-3)})
    Traceback (most recent call last):
    ...
    rths_design.exceptions.ParameterError: effects: time_delay takes 1 parameter(s) ('tau_s',)
    """

    G: control.TransferFunction
    actuator: object = None
    effects: dict = None
    noise_rms: float | None = None

    def __post_init__(self):
        G = control.tf(self.G)
        if G.ninputs != 1 or G.noutputs != 1 or (G.dt not in (0, None)):
            raise InputError("the diagnosis needs a continuous SISO plant x_c -> x_m")
        object.__setattr__(self, "G", G)
        eff = dict(self.effects or {})
        for name, p in eff.items():
            if name not in EFFECTS:
                raise ParameterError("effects", f"unknown effect {name!r} (library: {', '.join(EFFECTS)})")
            e = EFFECTS[name]
            p = tuple(float(x) for x in np.atleast_1d(p))
            if len(p) != len(e.params):
                raise ParameterError("effects", f"{name} takes {len(e.params)} parameter(s) {e.params}")
            if e.physical and self.actuator is None:
                raise ParameterError("effects", f"{name} needs a physical model ([actuator], [specimen])")
            eff[name] = p
        object.__setattr__(self, "effects", eff)

    @property
    def physical(self) -> bool:
        """Whether the model is a physical actuator model (its effects take physical forms)."""
        return self.actuator is not None

    def with_effect(self, name: str, params) -> "Model":
        """A new model with effect ``name`` added (or replaced) at ``params``."""
        return Model(self.G, self.actuator, {**self.effects, name: tuple(params)}, self.noise_rms)

    def linear_plant(self) -> control.TransferFunction:
        """``G`` with the specimen changes and the linear factors of the effects."""
        e = self.effects
        G = self.G
        if self.actuator is not None and ("specimen_mass" in e or "specimen_damping" in e):
            a = self.actuator
            G = a.with_parameters(m=a.m + e.get("specimen_mass", (0.0,))[0],
                                  c=a.c + e.get("specimen_damping", (0.0,))[0]).transfer_function()
            G = control.tf(G.num[0][0], G.den[0][0])
        if "unmodeled_zero" in e:
            wz, wp = (2 * math.pi * f for f in e["unmodeled_zero"])
            G = G * control.tf([1.0 / wz, 1.0], [1.0 / wp, 1.0])
        if "unmodeled_mode" in e:
            f, zn, zd = e["unmodeled_mode"]
            w = 2 * math.pi * f
            G = G * control.tf([1.0, 2 * zn * w, w * w], [1.0, 2 * zd * w, w * w])
        return G


def _discrete(G: control.TransferFunction, fs: float):
    S = control.ss(G)
    if np.any(S.D != 0):
        raise InputError("the plant must be strictly proper (an actuator has no direct feedthrough)")
    Sz = zoh(S, fs)
    return Sz.A, Sz.B[:, 0], Sz.C[0]


def _physical_discrete(model: "Model", fs: float):
    """The physical model's states ``[x_v, p_L, x_m, v]`` with inputs ``[x_c, F]`` (a force on the
    piston, lbf), by ZOH: the path of a friction force (specimen changes included)."""
    a = model.actuator
    e = model.effects
    a = a.with_parameters(m=a.m + e.get("specimen_mass", (0.0,))[0], c=a.c + e.get("specimen_damping", (0.0,))[0])
    S = a.state_space()
    B = np.column_stack([S.B[:, 0], [0.0, 0.0, 0.0, 1.0 / a.m]])
    Sz = zoh(control.ss(S.A, B, S.C[:1], np.zeros((1, 2))), fs)
    return Sz.A, Sz.B[:, 0], Sz.B[:, 1], Sz.C[0]


def _split_delay(tau: float, fs: float) -> tuple[int, float]:
    """``tau fs`` as whole samples and the fraction of a tick (0 within 1e-9)."""
    d = max(tau, 0.0) * fs
    i = int(math.floor(d + 1e-9))
    f = d - i
    return i, (f if f > 1e-9 else 0.0)


def _shift(u: np.ndarray, m: int) -> np.ndarray:
    return np.concatenate([np.zeros(min(m, u.size)), u[:max(u.size - m, 0)]])


def _delayed(u: np.ndarray, tau: float, fs: float) -> np.ndarray:
    """The delayed command at the samples, fractions by linear interpolation (the command-path
    nonlinearities of transfer-function models act on it)."""
    i, f = _split_delay(tau, fs)
    return (1 - f) * _shift(u, i) + f * _shift(u, i + 1) if f else _shift(u, i)


def _zoh_split(S: control.StateSpace, fs: float, phi: float):
    """ZOH discretization with the held input switching at ``phi`` of the tick: ``x+ = Ad x +
    B_old u_old + B_new u_new`` (the modified z-transform of a delayed hold)."""
    A1, B1 = zoh_matrices(S.A, S.B, phi / fs)
    A2, B2 = zoh_matrices(S.A, S.B, (1 - phi) / fs)
    return A2 @ A1, A2 @ B1, B2


def _linear_response(G: control.TransferFunction, x_c: np.ndarray, fs: float, tau: float) -> np.ndarray:
    """Exact response of the linear plant to the held command delayed by ``tau`` (any fraction of
    a tick: the hold switches inside the tick)."""
    i, phi = _split_delay(tau, fs)
    if not phi:
        num, den, _ = scipy.signal.cont2discrete((np.asarray(G.num[0][0], float),
                                                  np.asarray(G.den[0][0], float)), 1.0 / fs, method="zoh")
        return scipy.signal.lfilter(np.atleast_1d(np.squeeze(num)), den, _shift(x_c, i))
    S = control.ss(G)
    Ad, Bo, Bn = _zoh_split(S, fs, phi)
    y = np.zeros(x_c.size)
    for B, u in ((Bo, _shift(x_c, i + 1)), (Bn, _shift(x_c, i))):
        num, den = scipy.signal.ss2tf(Ad, B, S.C, np.zeros((1, 1)))
        y += scipy.signal.lfilter(np.concatenate([[0.0], np.atleast_1d(np.squeeze(num))[1:]]), den, u)
    return y


def predict(model: Model, x_c: np.ndarray, fs: float) -> np.ndarray:
    """The model's ``x_m`` for the command ``x_c`` at ``fs`` (from rest, command held per sample).

    The effects act in the order of the module docstring: specimen changes and linear
    factors (:meth:`Model.linear_plant`), the delay (exact for any fraction of a tick), then
    the nonlinear ones stepped at the record rate. ``sensor_noise`` does not change it.

    Parameters
    ----------
    model : Model
        The plant and its effects.
    x_c : array_like
        Command (in), one sample per tick, held between samples.
    fs : float
        Sample rate (Hz).

    Returns
    -------
    ndarray
        The predicted ``x_m`` (in) at the same samples; ``x_m[k]`` responds to commands
        before sample ``k`` (a strictly proper plant).

    Raises
    ------
    InputError
        The plant is not strictly proper, the model diverges on this command, or the
        physical friction / flow forms are combined with effects they cannot carry.

    Examples
    --------
    Step response of eq. (6.17) at 1024 Hz, and the same with a delay of two samples:

    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
    >>> x_c = np.ones(256)
    >>> y = predict(Model(G), x_c, 1024.0)
    >>> float(y[0]), round(float(y[-1]), 4)                 # from rest to the DC gain
    (0.0, 0.9168)
    >>> y2 = predict(Model(G, effects={"time_delay": (2 / 1024,)}), x_c, 1024.0)
    >>> bool(np.allclose(y2[2:], y[:-2]))
    True

    A deadband of 0.01 in in the servo error: a 0.1 in step acts as 0.09 in (0.9168 x 0.09 = 0.0825 in):

    >>> y3 = predict(Model(G, effects={"deadband": (0.01,)}), 0.1 * x_c, 1024.0)
    >>> round(float(y3[-1]), 4), round(0.1 * float(G.dcgain()), 4)
    (0.0825, 0.0917)
    """
    x_c = np.asarray(x_c, dtype=float)
    e = model.effects
    G = model.linear_plant()
    tau = e.get("time_delay", (0.0,))[0]
    nonlinear = [n for n in ("stiffness_nonlinearity", "coulomb_friction", "deadband", "flow_saturation")
                 if n in e]
    if not nonlinear:
        return _linear_response(G, x_c, fs, tau)
    vmax = e.get("flow_saturation", (math.inf,))[0]
    if model.actuator is not None and ("coulomb_friction" in e or "flow_saturation" in e):
        other = [n for n in ("unmodeled_zero", "unmodeled_mode", "deadband", "stiffness_nonlinearity") if n in e]
        if other:
            raise InputError(f"the physical friction / flow forms do not combine with {', '.join(other)}: "
                             "diagnose them in turn")
        return _physical_loop(model, x_c, fs, tau, e.get("coulomb_friction", (0.0,))[0], vmax)   # vmax: spool, mA
    u = _delayed(x_c, tau, fs)
    kappa = e.get("stiffness_nonlinearity", (0.0,))[0]
    band = e.get("deadband", (0.0,))[0]
    A, B, C = _discrete(G, fs)
    delta = e.get("coulomb_friction", (0.0,))[0]
    if not (kappa or band or delta):                     # only the slew limit: no output feedback
        c, up, dumax = np.empty(u.size), 0.0, vmax / fs
        for k, uk in enumerate(u.tolist()):
            du = uk - up
            up += dumax if du > dumax else (-dumax if du < -dumax else du)
            c[k] = up
        num, den, _ = scipy.signal.cont2discrete((np.asarray(G.num[0][0], float), np.asarray(G.den[0][0], float)),
                                                 1.0 / fs, method="zoh")
        return scipy.signal.lfilter(np.atleast_1d(np.squeeze(num)), den, c)
    return _step_loop(A, B, C, u, fs, kappa, delta, band, vmax)


#: Substeps per sample of the physical forms (friction force, spool stroke limit). Measured on
#: the generator's records at 1024 Hz: with 4, a 10 lbf friction left a spurious specimen_mass
#: and the spool limit a 1.2% gap; with 32 both fall to the 2e-5 in noise floor (0.045%, 0.16%).
PHYSICAL_SUBSTEPS = 32


#: Velocity (in/s) of the friction law ``F_c tanh(v / v_s)`` (the actuator model's default).
FRICTION_VELOCITY = 0.01


@njit(cache=True)
def _implicit_friction(v0, bf, vs):
    """``-tanh(v / vs)`` at the end-of-substep velocity ``v = v0 - bf tanh(v / vs)`` (backward
    Euler in the friction force: stable for any ``vs``). The root lies in ``[v0 - bf, v0 + bf]``;
    safeguarded Newton."""
    lo, hi = v0 - bf, v0 + bf
    v = v0
    for _ in range(60):
        t = math.tanh(v / vs)
        g = v - v0 + bf * t
        if g > 0:
            hi = v
        else:
            lo = v
        v_new = v - g / (1.0 + bf * (1.0 - t * t) / vs)
        if not (lo <= v_new <= hi):
            v_new = 0.5 * (lo + hi)
        if abs(v_new - v) <= 1e-13 * (1.0 + abs(v)):
            v = v_new
            break
        v = v_new
    return -math.tanh(v / vs)


@njit(cache=True)
def _physical_kernel(A, B, F, nsub, U, C, fc, spool, vs):
    """The substep loop of :func:`_physical_loop`, compiled: segment ``s`` of every tick takes
    ``nsub[s]`` steps of ``(A[s], B[s], F[s])`` with the command ``U[s, k]``. Stops (NaN from
    there) when ``|x_m|`` passes 1e6."""
    N = U.shape[1]
    y = np.full(N, np.nan)
    x = np.zeros(4)
    xn = np.zeros(4)
    for k in range(N):
        ym = C[0] * x[0] + C[1] * x[1] + C[2] * x[2] + C[3] * x[3]
        if not abs(ym) < 1e6:
            break
        y[k] = ym
        for s in range(A.shape[0]):
            c = U[s, k]
            for _ in range(nsub[s]):
                for j in range(4):
                    xn[j] = A[s, j, 0] * x[0] + A[s, j, 1] * x[1] + A[s, j, 2] * x[2] + A[s, j, 3] * x[3] \
                        + B[s, j] * c
                if fc > 0:
                    f = _implicit_friction(xn[3], F[s, 3] * fc, vs) * fc
                    for j in range(4):
                        xn[j] += F[s, j] * f
                if xn[0] > spool:
                    xn[0] = spool
                elif xn[0] < -spool:
                    xn[0] = -spool
                for j in range(4):
                    x[j] = xn[j]
    return y


def _physical_loop(model: "Model", x_c: np.ndarray, fs: float, tau: float, fc: float, spool: float):
    """The physical model's states ``[x_v, p_L, x_m, v]`` with the friction force ``F_c tanh(v/v_s)``
    on the piston and the spool held within its stroke, in substeps of at most ``T /
    PHYSICAL_SUBSTEPS``; the tick is split where the delayed held command switches (exact for
    any delay). **Decision**: the friction force is taken at the end of each substep (backward
    Euler, :func:`_implicit_friction`), so the actuator model's sharp ``v_s = 0.01 in/s`` is
    stable at any substep; an explicit update needed ``v_s >= F_c h / m`` (0.04 in/s for
    10 lbf), and that smoother law let a spurious ``specimen_mass`` follow ``coulomb_friction``."""
    i, phi = _split_delay(tau, fs)
    mats, cmds, nsub = [], [], []
    for frac, u in ((phi, _shift(x_c, i + 1)), (1.0 - phi, _shift(x_c, i))):
        if frac > 0:
            n = max(1, math.ceil(PHYSICAL_SUBSTEPS * frac - 1e-9))
            A, B, Bf, C = _physical_discrete(model, n * fs / frac)
            mats.append((A, B, Bf))
            cmds.append(u)
            nsub.append(n)
    y = _physical_kernel(np.array([m[0] for m in mats]), np.array([m[1] for m in mats]),
                         np.array([m[2] for m in mats]), np.array(nsub, dtype=np.int64), np.array(cmds),
                         np.ascontiguousarray(C, dtype=float), float(fc), float(spool), FRICTION_VELOCITY)
    if np.isnan(y[-1]):
        raise InputError("the augmented model diverged on this command")
    return y


def _step_loop(A, B, C, u, fs, kappa, delta, band, vmax):
    """The command-path nonlinearities of a transfer-function model sample by sample, in plain
    floats (friction as the command offset ``delta`` against the sign of ``x_m``'s step)."""
    dumax = vmax / fs
    n = A.shape[0]
    Al, Bl, Cl = A.tolist(), B.tolist(), C.tolist()
    rn = range(n)
    x = [0.0] * n
    y = np.empty(u.size)
    xm_prev = u_prev = 0.0
    for k, c in enumerate(u.tolist()):
        xm = 0.0
        for i in rn:
            xm += Cl[i] * x[i]
        y[k] = xm
        dv = xm - xm_prev
        sgn = 1.0 if dv > 0 else (-1.0 if dv < 0 else 0.0)
        if kappa:
            c -= kappa * xm * xm * xm
        if delta:
            c -= delta * sgn
        if band:
            err = c - xm
            c = xm + (err - band if err > band else (err + band if err < -band else 0.0))
        if dumax < math.inf:
            du = c - u_prev
            c = u_prev + (dumax if du > dumax else (-dumax if du < -dumax else du))
        x = [sum([Al[i][j] * x[j] for j in rn]) + Bl[i] * c for i in rn]
        if not (abs(xm) < 1e6):
            raise InputError("the augmented model diverged on this command")
        xm_prev, u_prev = xm, c
    return y
