"""The effects' forms: how each changes the ``x_m`` of a :class:`~rths_design.plants.Model`.

The model is the identified linear plant ``x_c -> x_m`` (a transfer-function
file, or eq. (4.6) of a physical actuator + specimen file) with zero or more
effects applied, in this order:

1. the physics (physical models only, :mod:`rths_design.plants.physical_forms`):
   ``specimen_mass`` adds ``dm`` (lb-s^2/in) and ``specimen_damping`` ``dc``
   (lb-s/in) to Table 4.1's ``m`` and ``c``, ``valve_bandwidth`` scales ``tau_v``,
   ``second_mode`` attaches a mass on a spring and a damper to the piston;
2. linear factors: ``unmodeled_zero`` multiplies by ``(1 + s/w_z)/(1 + s/w_p)``
   (a zero the model lacks with the pole that keeps it proper; the DC gain is
   kept), ``unmodeled_mode`` by ``(s^2 + 2 zn w s + w^2)/(s^2 + 2 zd w s + w^2)``,
   ``sensor_gain`` by ``1 + g`` (the recorded channel's calibration);
3. ``time_delay``: the held command delayed by ``tau`` (s), any fraction of a
   tick: the hold switches inside the tick (the modified z-transform), exact
   for the linear and the physical forms. **Decision**: the command-path
   nonlinearities of transfer-function models act on the delayed command at
   the samples, fractions by linear interpolation between whole-sample
   shifts (an error of order ``tau_f (T - tau_f) x''``, below 1e-4 of the
   response at 1024 Hz for these plants, yet visible against a 2e-5 in
   noise floor, so the exact form is used wherever the model allows);
4. nonlinear, in a step loop at the record rate (plain floats), on a
   transfer-function model: ``stiffness_nonlinearity`` (a cubic load: the
   command loses ``kappa x_m^3``, in^-2), ``coulomb_friction`` (an equivalent
   command offset ``delta sign(x_m')``, in: the friction force over the loop's
   stiffness), ``deadband`` (width ``b`` in of the servo error ``x_c - x_m``),
   ``flow_saturation`` (the valve's flow limit as a slew-rate limit ``v_max``
   in/s on the command);
5. ``sensor_offset``: an offset ``o`` (in) and a drift ``d`` (in/s) added to the
   recorded ``x_m``, the drift's clock starting at the record's first sample;
6. ``sensor_noise`` (``sigma``, in): white noise on ``x_m``; it changes the
   likelihood, not the prediction.

The forms are shared: the diagnosis fits them (:func:`predict`), the simulator's tick loop steps
the command path of a transfer-function model tick by tick with the same compiled
:func:`command_path`, and the delay is the modified z-transform of :mod:`rths_design.delays`.

**Decision**: on a transfer-function model the nonlinear effects act on the
closed-loop plant through its command, the only form such a model allows. On
the physical model (an ``[actuator]``) they are physics, stepped in
:func:`_physical_loop` (compiled) with the model's ``[nonlinear]`` options merged in:
``coulomb_friction`` is the force ``F_c tanh(v / v_s)`` on the piston (lbf),
``flow_saturation`` the spool's stroke limit (mA), ``supply_pressure`` the
square-root flow law ``Kq x_v sqrt((P_s - sgn(x_v) p_L)/P_s)`` (psi) and
``stiffness_nonlinearity`` the specimen spring ``k x (1 + kappa x^2)`` (in^-2). The
generator of the tests (the virtual rig, :mod:`rths_design.simulate.rig`, RK4)
shares none of these forms, so the diagnosis is not tested on its own forms.
"""

from __future__ import annotations

import math

import control
import numpy as np
import scipy.linalg
import scipy.signal
from numba import njit

from ..delays import delayed_zoh, split_delay
from ..exceptions import InputError
from ..lti import dlsim, zoh_matrices
from .model import Model
from .physical_forms import physical_matrices

__all__ = ["predict", "command_path", "PHYSICAL_SUBSTEPS"]


def _physical_discrete(model: Model, fs: float):
    """The physical model's states (:func:`~rths_design.plants.physical_forms.physical_matrices`:
    ``[x_v, p_L, x_m, v]``, and a second mode's) by ZOH at ``fs``: ``(A_d, B_cmd, B_force, B_flow,
    C)``, the paths of the command, a force on the piston (lbf) and a flow into the chambers
    (in^3/s), every specimen and valve effect included."""
    A, B, C = physical_matrices(model.actuator, model.effects)
    Ad, Bd = zoh_matrices(A, B, 1.0 / fs)
    return Ad, Bd[:, 0], Bd[:, 1], Bd[:, 2], C


def _shift(u: np.ndarray, m: int) -> np.ndarray:
    return np.concatenate([np.zeros(min(m, u.size)), u[:max(u.size - m, 0)]])


def _delayed(u: np.ndarray, tau: float, fs: float) -> np.ndarray:
    """The delayed command at the samples, fractions by linear interpolation (the command-path
    nonlinearities of transfer-function models act on it)."""
    i, f = split_delay(tau, fs)
    return (1 - f) * _shift(u, i) + f * _shift(u, i + 1) if f else _shift(u, i)


def _linear_polynomials(model: Model):
    """``(num, den)`` of the model's linear plant (specimen and valve changes, a second mode,
    linear factors and the sensor gain), by numpy products, or None where the plant is not a
    SISO transfer function (then :meth:`Model.linear_plant` builds it). The diagnosis evaluates
    thousands of candidate models; python-control's products and conversions were 40% of its
    time."""
    G, e = model.G, model.effects
    if not isinstance(G, control.TransferFunction) or G.ninputs != 1 or G.noutputs != 1:
        return None
    if model.physics_changed:
        A, B, C = physical_matrices(model.actuator, e)
        num, den = scipy.signal.ss2tf(A, B[:, :1], C[None, :], np.zeros((1, 1)))
        num, den = np.trim_zeros(num[0], "f"), den
    else:
        num, den = np.asarray(G.num[0][0], dtype=float), np.asarray(G.den[0][0], dtype=float)
        num = num * (1.0 + e.get("sensor_gain", (0.0,))[0])
    if "unmodeled_zero" in e:
        wz, wp = (2 * math.pi * f for f in e["unmodeled_zero"])
        num, den = np.convolve(num, [1.0 / wz, 1.0]), np.convolve(den, [1.0 / wp, 1.0])
    if "unmodeled_mode" in e:
        f, zn, zd = e["unmodeled_mode"]
        w = 2 * math.pi * f
        num, den = np.convolve(num, [1.0, 2 * zn * w, w * w]), np.convolve(den, [1.0, 2 * zd * w, w * w])
    return num, den


def _state_space(model: Model):
    """``(A, B, C)`` of the strictly proper linear plant: the controllable canonical form of its
    polynomials, diagonally balanced (``scipy.linalg.matrix_balance``: the exponential of the
    ZOH then needs few squarings), or python-control's realization of a non-SISO form."""
    if model.physics_changed and "unmodeled_zero" not in model.effects and "unmodeled_mode" not in model.effects:
        A, B, C = physical_matrices(model.actuator, model.effects)      # the physical states themselves
        return A, B[:, :1], C[None, :]
    polys = _linear_polynomials(model)
    if polys is None:
        S = control.ss(model.linear_plant())
        if np.any(S.D != 0):
            raise InputError("the plant must be strictly proper (an actuator has no direct feedthrough)")
        return np.asarray(S.A, float), np.asarray(S.B, float), np.asarray(S.C, float)
    num, den = polys
    den = np.trim_zeros(den, "f")
    num = np.trim_zeros(num, "f")
    n = den.size - 1
    if n < 1 or num.size > n or not np.all(np.isfinite(den)) or not np.all(np.isfinite(num)):
        raise InputError("the plant must be strictly proper (an actuator has no direct feedthrough)")
    a = den[1:] / den[0]
    b = np.concatenate([np.zeros(n - num.size), num / den[0]])
    A = np.zeros((n, n))
    A[0] = -a
    A[np.arange(1, n), np.arange(n - 1)] = 1.0
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    C = b[None, :]
    Ab, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    return Ab, B / scale[:, None], C * scale[None, :]


def _linear_response(model: Model, x_c: np.ndarray, fs: float, tau: float) -> np.ndarray:
    """Exact response of the linear plant to the held command delayed by ``tau`` (any fraction of
    a tick: the modified z-transform of :func:`rths_design.delays.delayed_zoh`)."""
    A, B, C = _state_space(model)
    dz = delayed_zoh(A, B, tau, fs)
    return dlsim(dz.Ad, dz.Bd, dz.output(C), np.zeros((1, 1)), x_c[None, :])[0]


@njit(cache=True)
def command_path(c, xm, xm_prev, u_prev, kappa, delta, band, dumax):
    """The command after the nonlinear effects of a transfer-function model, one sample.

    In this order: the cubic load ``kappa x_m^3``, the friction offset ``delta`` against the
    sign of ``x_m``'s last step, the deadband ``band`` of the servo error ``c - x_m``, and the
    slew limit ``dumax`` (in per sample) against the previous command ``u_prev``.

    Parameters
    ----------
    c : float
        The (delayed) command (in).
    xm, xm_prev : float
        ``x_m`` now and one sample before (in).
    u_prev : float
        The command this function gave one sample before (in).
    kappa, delta, band, dumax : float
        The effects' parameters (0, and ``inf`` for ``dumax``, when absent).

    Returns
    -------
    float
        The command that drives the linear plant.

    Examples
    --------
    >>> command_path(0.1, 0.095, 0.094, 0.0, 0.0, 0.0, 0.01, np.inf)     # inside the deadband
    0.095
    """
    dv = xm - xm_prev
    sgn = 1.0 if dv > 0 else (-1.0 if dv < 0 else 0.0)
    if kappa != 0.0:
        c -= kappa * xm * xm * xm
    if delta != 0.0:
        c -= delta * sgn
    if band != 0.0:
        err = c - xm
        c = xm + (err - band if err > band else (err + band if err < -band else 0.0))
    if dumax < np.inf:
        du = c - u_prev
        c = u_prev + (dumax if du > dumax else (-dumax if du < -dumax else du))
    return c


@njit(cache=True)
def _command_path_loop(A, B, C, u, kappa, delta, band, dumax):
    """A record through the command path and the ZOH plant, compiled; NaN from a divergence on."""
    n = A.shape[0]
    x = np.zeros(n)
    xn = np.zeros(n)
    y = np.full(u.size, np.nan)
    xm_prev = 0.0
    u_prev = 0.0
    for k in range(u.size):
        xm = 0.0
        for i in range(n):
            xm += C[i] * x[i]
        if not abs(xm) < 1e6:
            break
        y[k] = xm
        c = command_path(u[k], xm, xm_prev, u_prev, kappa, delta, band, dumax)
        for i in range(n):
            acc = B[i] * c
            for j in range(n):
                acc += A[i, j] * x[j]
            xn[i] = acc
        for i in range(n):
            x[i] = xn[i]
        xm_prev, u_prev = xm, c
    return y


def predict(model: Model, x_c, fs: float) -> np.ndarray:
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
    if model.G.ninputs != 1 or model.G.noutputs != 1:
        raise InputError("predict is for one-actuator models")
    y = _plant_response(model, x_c, fs)
    if "sensor_offset" in model.effects:
        o, d = model.effects["sensor_offset"]
        y = y + o + d * (np.arange(x_c.size) / fs)
    return y


def _plant_response(model: Model, x_c: np.ndarray, fs: float) -> np.ndarray:
    """:func:`predict` without the sensor's offset and drift."""
    e = model.effects
    tau = float(model.delays[0])
    if not model.nonlinear:
        return _linear_response(model, x_c, fs, tau)
    if model.actuator is not None and any(n in model.nonlinear for n in PHYSICAL_NONLINEAR):
        other = [n for n in ("unmodeled_zero", "unmodeled_mode", "deadband") if n in e]
        if other:
            raise InputError(f"the physical friction / flow / pressure / spring forms do not combine with "
                             f"{', '.join(other)}: diagnose them in turn")
        o = model.physical_options()      # the [nonlinear] options with the effects merged in
        spool = math.inf if o.spool_limit is None else o.spool_limit
        ps = math.inf if o.supply_pressure is None else o.supply_pressure
        return _physical_loop(model, x_c, fs, tau, o.coulomb_force, spool, ps, o.friction_velocity,
                              e.get("stiffness_nonlinearity", (0.0,))[0])
    vmax = e.get("flow_saturation", (math.inf,))[0]
    u = _delayed(x_c, tau, fs)
    kappa = e.get("stiffness_nonlinearity", (0.0,))[0]
    band = e.get("deadband", (0.0,))[0]
    delta = e.get("coulomb_friction", (0.0,))[0]
    A, B, C = _state_space(model)
    Ad, Bd = zoh_matrices(A, B, 1.0 / fs)
    y = _command_path_loop(np.ascontiguousarray(Ad), np.ascontiguousarray(Bd[:, 0]), np.ascontiguousarray(C[0]),
                           np.ascontiguousarray(u), float(kappa), float(delta), float(band), float(vmax / fs))
    if np.isnan(y[-1]):
        raise InputError("the augmented model diverged on this command")
    return y


#: The nonlinear effects with a physical form on a physical model (stepped in :func:`_physical_loop`).
PHYSICAL_NONLINEAR = ("coulomb_friction", "flow_saturation", "supply_pressure", "stiffness_nonlinearity")


#: Substeps per sample of the physical forms (friction force, spool stroke limit). Measured on
#: the generator's records at 1024 Hz: with 4, a 10 lbf friction left a spurious specimen_mass
#: and the spool limit a 1.2% gap; with 32 both fall to the 2e-5 in noise floor (0.045%, 0.16%).
PHYSICAL_SUBSTEPS = 32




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
def _physical_kernel(A, B, F, Q, nsub, U, C, fc, spool, vs, kq, ps, kk):
    """The substep loop of :func:`_physical_loop`, compiled: segment ``s`` of every tick takes
    ``nsub[s]`` steps of ``(A[s], B[s], F[s], Q[s])`` with the command ``U[s, k]``. The friction
    force is implicit (:func:`_implicit_friction`); the square-root flow law's departure from the
    linear flow, ``Kq x_v (sqrt((P_s - sgn(x_v) p_L) / P_s) - 1)``, enters through the flow path
    ``Q`` at its mid-substep value extrapolated from the last two substeps (Adams-Bashforth 2:
    explicit, its rate ``Kq |x_v| / (2 P_s C_f)`` being far below the substep's; second order,
    where the value at the substep's start left a first-order error of the noise floor's size:
    2.1e-5 in RMS against the virtual rig at 800 psi). The cubic spring's force ``-k kappa x^3``
    (``kk = k kappa``, lbf/in^3) enters through the force path the same way. Stops (NaN from
    there) when ``|x_m|`` passes 1e6."""
    N = U.shape[1]
    n = A.shape[1]
    y = np.full(N, np.nan)
    x = np.zeros(n)
    xn = np.zeros(n)
    dq_prev = 0.0
    fs_prev = 0.0
    for k in range(N):
        ym = 0.0
        for j in range(n):
            ym += C[j] * x[j]
        if not abs(ym) < 1e6:
            break
        y[k] = ym
        for s in range(A.shape[0]):
            c = U[s, k]
            for _ in range(nsub[s]):
                dq = 0.0
                if ps < np.inf:
                    r = ps - (x[1] if x[0] >= 0 else -x[1])
                    q0 = kq * x[0] * ((math.sqrt(r / ps) if r > 0 else 0.0) - 1.0)
                    dq = 1.5 * q0 - 0.5 * dq_prev          # its mid-substep value (Adams-Bashforth 2)
                    dq_prev = q0
                fsp = 0.0
                if kk != 0.0:
                    f0 = -kk * x[2] * x[2] * x[2]
                    fsp = 1.5 * f0 - 0.5 * fs_prev
                    fs_prev = f0
                for j in range(n):
                    acc = B[s, j] * c + Q[s, j] * dq + F[s, j] * fsp
                    for i in range(n):
                        acc += A[s, j, i] * x[i]
                    xn[j] = acc
                if fc > 0:
                    f = _implicit_friction(xn[3], F[s, 3] * fc, vs) * fc
                    for j in range(n):
                        xn[j] += F[s, j] * f
                if xn[0] > spool:
                    xn[0] = spool
                elif xn[0] < -spool:
                    xn[0] = -spool
                for j in range(n):
                    x[j] = xn[j]
    return y


def _physical_loop(model: "Model", x_c: np.ndarray, fs: float, tau: float, fc: float, spool: float, ps: float,
                   vs: float, kappa: float = 0.0):
    """The physical model's states with the friction force ``F_c tanh(v/v_s)`` on the piston, the
    spool held within its stroke, the square-root flow law at supply pressure ``ps`` (psi;
    ``inf``: the linear flow) and the specimen spring ``k x (1 + kappa x^2)``, in substeps of at
    most ``T / PHYSICAL_SUBSTEPS``; the tick is split where the delayed held command switches (exact
    for any delay). **Decision**: the friction force is taken at the end of each substep (backward
    Euler, :func:`_implicit_friction`), so the actuator model's sharp ``v_s = 0.01 in/s`` is stable
    at any substep; an explicit update needed ``v_s >= F_c h / m`` (0.04 in/s for 10 lbf), and that
    smoother law let a spurious ``specimen_mass`` follow ``coulomb_friction``."""
    i, phi = split_delay(tau, fs)
    mats, cmds, nsub = [], [], []
    C = None
    for frac, u in ((phi, _shift(x_c, i + 1)), (1.0 - phi, _shift(x_c, i))):
        if frac > 0:
            n = max(1, math.ceil(PHYSICAL_SUBSTEPS * frac - 1e-9))
            A, B, Bf, Bq, C = _physical_discrete(model, n * fs / frac)
            mats.append((A, B, Bf, Bq))
            cmds.append(u)
            nsub.append(n)
    y = _physical_kernel(*(np.array([m[j] for m in mats]) for j in range(4)), np.array(nsub, dtype=np.int64),
                         np.array(cmds), np.ascontiguousarray(C, dtype=float), float(fc), float(spool), float(vs),
                         float(model.actuator.Kq), float(ps), float(model.actuator.k * kappa))
    if np.isnan(y[-1]):
        raise InputError("the augmented model diverged on this command")
    return y
