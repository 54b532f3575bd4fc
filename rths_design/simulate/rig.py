"""A virtual servo-hydraulic rig: records as a lab's DAQ would write them, from physics the
diagnosis does not share.

The rig is the Table 4.1 actuator (seed Sec. 4.1) written out again as one nonlinear ODE, with
the effects a servo-hydraulic lab meets switched on one by one, integrated finely (classical
Runge-Kutta, many steps per sample) and sampled like a DAQ: the command held over each tick
(D/A), the measured displacement read at each tick through a sensor chain (A/D). It shares no
code with :mod:`rths_design.plants.effect_forms` (the diagnoser's forms) nor with
:class:`~rths_design.plants.NonlinearActuator`: it is the independent generator of the diagnosis
tests and study (issue: diagnosis against physics it did not write).

States ``[x_v, p_L, x, v, x_2, v_2, z_1.. z_j]``:

.. code-block:: text

    u            = F_c(s) x_c(t - T_d)                           command conditioning (lead, notch)
    e            = u - x                                         servo error (the inner loop's LVDT)
    w            = C_f z + D_f e,  z' = A_f z + B_f e            inner-loop filter (lead, notch)
    tau_v s x_v' = -x_v + Kp w                                   servo-valve (s: valve_time_scale)
    x_o          = sat(x_v) with the overlap o: sgn(x_v) max(|x_v| - o, 0)
    Q            = Kq (1 + r t) x_o sqrt((P_s - sgn(x_o) p_L) / P_s) - (Kc + Cl) p_L
    C_f p_L'     = Q - A v                                       (C_f = V_t / 4 beta_e)
    (m + dm) v'  = A p_L - (c + dc) v - F_s(x) - F_f(v) - F_2
    F_s(x)       = k b(x) (1 + kappa b(x)^2),  b(x) = x without the backlash gap g
    F_f(v)       = (F_c + F_st exp(-(v / v_st)^2)) tanh(v / v_s)   Coulomb + Stribeck
    F_2          = k_2 (x - x_2) + c_2 (v - v_2),  m_2 v_2' = F_2  a second specimen mode

and the recorded ``x_m = round_q((1 + g_s)(x + a x^2) + o_s + d_s t + n)`` (calibration error
``g_s``, quadratic sensor nonlinearity ``a``, offset ``o_s`` and drift ``d_s``, white noise
``n``, quantization ``q``). **Decision**: the inner loop feeds back the true piston position (its
own calibrated LVDT); the recorded channel is the DAQ's, so a calibration error shows in the
records as a gain of ``x_m / x_c`` and not as a changed closed loop.

With every option off and no sensor effect the rig is eq. (4.6) under a zero-order hold (tested
against python-control).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numba import njit

from ..exceptions import InputError, ParameterError, SimulationDiverged
from ..plants import TABLE_4_1, ActuatorModel

__all__ = ["RigOptions", "rig_response", "RIG_SUBSTEPS_MIN"]

#: Fewest Runge-Kutta steps per sample (more where the linearized rates need them).
RIG_SUBSTEPS_MIN = 8
#: ``h |lambda|max`` the automatic number of steps keeps to (RK4's local error ~ 1e-7 there).
_ACCURACY = 0.1


@dataclass(frozen=True)
class RigOptions:
    """What the virtual rig has beyond the Table 4.1 model (every default: absent).

    Parameters
    ----------
    input_delay : float
        Delay (s) of the command before the servo-valve (any fraction of a sample).
    supply_pressure : float or None
        ``P_s`` (psi) of the square-root flow law (load-dependent gain).
    spool_limit : float or None
        Spool stroke limit (mA).
    valve_overlap : float
        Spool overlap (mA): no flow within ``+/- overlap`` (a deadband of the servo error
        ``overlap / Kp`` in).
    valve_time_scale : float
        Factor on ``tau_v`` (a slower or faster servo-valve).
    valve_gain_drift : float
        Relative change of ``Kq`` per second (a slowly drifting valve gain).
    coulomb_force, stribeck_force : float
        Coulomb friction (lbf) and the static excess of Stribeck friction (lbf).
    stribeck_velocity, friction_velocity : float
        Stribeck velocity (in/s) and the smoothing velocity of ``tanh`` (in/s).
    dm, dc : float
        Specimen mass (lb-s^2/in) and damping (lb-s/in) added to Table 4.1's.
    kappa : float
        Cubic stiffening of the specimen spring (in^-2).
    backlash : float
        Total gap (in) in the specimen's spring connection.
    second_mode : tuple or None
        ``(m_2, k_2, c_2)`` (lb-s^2/in, lb/in, lb-s/in) of a mass attached to the specimen.
    lead : tuple or None
        ``(f_zero_hz, f_pole_hz)`` of a lead filter ``(1 + s/w_z)/(1 + s/w_p)`` in the inner loop.
    notch : tuple or None
        ``(f_hz, zeta_num, zeta_den)`` of a notch ``(s^2 + 2 zn w s + w^2)/(s^2 + 2 zd w s + w^2)``
        in the inner loop.
    command_lead, command_notch : tuple or None
        The same filters on the command before the inner loop (the servo-controller's analog
        command conditioning), in series with the closed loop.
    sensor_gain, sensor_offset, sensor_drift : float
        Calibration error (relative), offset (in) and drift (in/s) of the recorded ``x_m``.
    sensor_quadratic : float
        Coefficient ``a`` (1/in) of a quadratic sensor nonlinearity ``x + a x^2``.
    noise_rms : float
        White sensor noise (in RMS).
    lsb : float
        Quantization step (in) of the recorded ``x_m`` (0: none).

    Raises
    ------
    ParameterError
        A value that is not finite, or outside its physical range.

    Examples
    --------
    >>> RigOptions(input_delay=2e-3).input_delay
    0.002
    """

    input_delay: float = 0.0
    supply_pressure: float | None = None
    spool_limit: float | None = None
    valve_overlap: float = 0.0
    valve_time_scale: float = 1.0
    valve_gain_drift: float = 0.0
    coulomb_force: float = 0.0
    stribeck_force: float = 0.0
    stribeck_velocity: float = 0.1
    friction_velocity: float = 0.01
    dm: float = 0.0
    dc: float = 0.0
    kappa: float = 0.0
    backlash: float = 0.0
    second_mode: tuple | None = None
    lead: tuple | None = None
    notch: tuple | None = None
    command_lead: tuple | None = None
    command_notch: tuple | None = None
    sensor_gain: float = 0.0
    sensor_offset: float = 0.0
    sensor_drift: float = 0.0
    sensor_quadratic: float = 0.0
    noise_rms: float = 0.0
    lsb: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            vals = v if isinstance(v, tuple) else (() if v is None else (v,))
            for x in vals:
                if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                    raise ParameterError(f.name, f"must be finite numbers, got {v!r}")
        positive = ("valve_time_scale", "stribeck_velocity", "friction_velocity")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ParameterError(name, f"must be positive, got {getattr(self, name)}")
        for name in ("input_delay", "valve_overlap", "coulomb_force", "stribeck_force", "backlash", "noise_rms",
                     "lsb"):
            if getattr(self, name) < 0:
                raise ParameterError(name, f"must be >= 0, got {getattr(self, name)}")
        for name in ("supply_pressure", "spool_limit"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise ParameterError(name, f"must be positive, got {v}")
        for name, n in (("second_mode", 3), ("lead", 2), ("notch", 3), ("command_lead", 2), ("command_notch", 3)):
            v = getattr(self, name)
            if v is not None and (len(v) != n or min(v) <= 0):
                raise ParameterError(name, f"must be {n} positive numbers, got {v!r}")
        if not self.sensor_gain > -1:
            raise ParameterError("sensor_gain", f"must be above -1, got {self.sensor_gain}")


def _filter(lead, notch):
    """``(A_f, B_f, C_f, D_f)`` of a lead then a notch (either None; the identity without both)."""
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    parts = []
    if lead is not None:
        wz, wp = (2 * math.pi * f for f in lead)
        # (1 + s/wz)/(1 + s/wp) = wp/wz + (1 - wp/wz) wp/(s + wp)
        parts.append((np.array([[-wp]]), np.array([[wp]]), np.array([[1.0 - wp / wz]]), np.array([[wp / wz]])))
    if notch is not None:
        f, zn, zd = notch
        w = 2 * math.pi * f
        # (s^2 + 2 zn w s + w^2)/(s^2 + 2 zd w s + w^2) = 1 + 2 (zn - zd) w s / (s^2 + 2 zd w s + w^2)
        parts.append((np.array([[0.0, 1.0], [-w * w, -2 * zd * w]]), np.array([[0.0], [1.0]]),
                      np.array([[0.0, 2 * (zn - zd) * w]]), np.array([[1.0]])))
    for A2, B2, C2, D2 in parts:            # series: this filter after the ones before
        n1, n2 = A.shape[0], A2.shape[0]
        An = np.zeros((n1 + n2, n1 + n2))
        An[:n1, :n1] = A
        An[n1:, :n1] = B2 @ C
        An[n1:, n1:] = A2
        A, B, C, D = An, np.vstack([B, B2 @ D]), np.hstack([D2 @ C, C2]), D2 @ D
    return A, B[:, 0].copy(), C[0].copy(), float(D[0, 0])


@njit(cache=True)
def _rhs(s, u, t, p, Af, Bf, Cf, Df, Ac, Bc, Cc, Dc, out):
    """The right-hand side of the module docstring's ODE (``p``: see :func:`_parameters`); the
    command filter ``(Ac, Bc, Cc, Dc)`` has the states after the inner filter's."""
    (Kp, tau_v, Kq, Kct, A, comp, m, c, k, Ps, lim, ovl, drift, Fc, Fst, vst, vs, kappa, gap, m2, k2, c2) = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14], p[15],
        p[16], p[17], p[18], p[19], p[20], p[21])
    xv, pl, x, v, x2, v2 = s[0], s[1], s[2], s[3], s[4], s[5]
    nf = Af.shape[0]
    nc = Ac.shape[0]
    uf = Dc * u
    for i in range(nc):
        uf += Cc[i] * s[6 + nf + i]
    for i in range(nc):
        acc = Bc[i] * u
        for j in range(nc):
            acc += Ac[i, j] * s[6 + nf + j]
        out[6 + nf + i] = acc
    e = uf - x
    w = Df * e
    for i in range(nf):
        w += Cf[i] * s[6 + i]
    for i in range(nf):
        acc = Bf[i] * e
        for j in range(nf):
            acc += Af[i, j] * s[6 + j]
        out[6 + i] = acc
    dxv = (-xv + Kp * w) / tau_v
    xo = xv
    if lim > 0:
        if xv >= lim:
            xo = lim
            if dxv > 0:
                dxv = 0.0
        elif xv <= -lim:
            xo = -lim
            if dxv < 0:
                dxv = 0.0
    if ovl > 0:
        xo = xo - ovl if xo > ovl else (xo + ovl if xo < -ovl else 0.0)
    q = Kq * (1.0 + drift * t) * xo
    if Ps > 0:
        r = Ps - (pl if xo >= 0 else -pl)
        q *= math.sqrt(r / Ps) if r > 0 else 0.0
    dpl = (q - Kct * pl - A * v) / comp
    b = x
    if gap > 0:
        b = x - 0.5 * gap if x > 0.5 * gap else (x + 0.5 * gap if x < -0.5 * gap else 0.0)
    force = A * pl - c * v - k * b * (1.0 + kappa * b * b)
    if Fc > 0 or Fst > 0:
        force -= (Fc + Fst * math.exp(-(v / vst) ** 2)) * math.tanh(v / vs)
    dv2 = 0.0
    if m2 > 0:
        f2 = k2 * (x - x2) + c2 * (v - v2)
        force -= f2
        dv2 = f2 / m2
    out[0] = dxv
    out[1] = dpl
    out[2] = v
    out[3] = force / m
    out[4] = v2
    out[5] = dv2


@njit(cache=True)
def _integrate(u, dt, delay_ticks, phase, nsub, p, Af, Bf, Cf, Df, Ac, Bc, Cc, Dc, nstate):
    """Sampled ``x`` and ``A p_L`` for the held command ``u``; NaN from a blow-up on."""
    N = u.size
    xs = np.full(N, np.nan)
    fs = np.full(N, np.nan)
    s = np.zeros(nstate)
    k1 = np.zeros(nstate)
    k2 = np.zeros(nstate)
    k3 = np.zeros(nstate)
    k4 = np.zeros(nstate)
    tmp = np.zeros(nstate)
    lim = p[10]
    for n in range(N):
        xs[n] = s[2]
        fs[n] = p[4] * s[1]
        if not (abs(s[2]) < 1e6 and abs(s[1]) < 1e12):
            xs[n] = np.nan
            break
        t0 = n * dt
        for seg in range(2):
            a, b = (0.0, phase) if seg == 0 else (phase, 1.0)
            if b - a <= 0:
                continue
            j = n - delay_ticks - (1 if seg == 0 else 0)
            uc = u[j] if j >= 0 else 0.0
            steps = max(1, int(math.ceil(nsub * (b - a) - 1e-9)))
            h = (b - a) * dt / steps
            for i in range(steps):
                t = t0 + a * dt + i * h
                _rhs(s, uc, t, p, Af, Bf, Cf, Df, Ac, Bc, Cc, Dc, k1)
                for q in range(nstate):
                    tmp[q] = s[q] + 0.5 * h * k1[q]
                _rhs(tmp, uc, t + 0.5 * h, p, Af, Bf, Cf, Df, Ac, Bc, Cc, Dc, k2)
                for q in range(nstate):
                    tmp[q] = s[q] + 0.5 * h * k2[q]
                _rhs(tmp, uc, t + 0.5 * h, p, Af, Bf, Cf, Df, Ac, Bc, Cc, Dc, k3)
                for q in range(nstate):
                    tmp[q] = s[q] + h * k3[q]
                _rhs(tmp, uc, t + h, p, Af, Bf, Cf, Df, Ac, Bc, Cc, Dc, k4)
                for q in range(nstate):
                    s[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
                if lim > 0:
                    if s[0] > lim:
                        s[0] = lim
                    elif s[0] < -lim:
                        s[0] = -lim
    return xs, fs


def _parameters(a: ActuatorModel, o: RigOptions) -> np.ndarray:
    m2, k2, c2 = o.second_mode or (0.0, 0.0, 0.0)
    return np.array([a.Kp, a.tau_v * o.valve_time_scale, a.Kq, a.Kc + a.Cl, a.A, a.compliance, a.m + o.dm,
                     a.c + o.dc, a.k, o.supply_pressure or 0.0, o.spool_limit or 0.0, o.valve_overlap,
                     o.valve_gain_drift, o.coulomb_force, o.stribeck_force, o.stribeck_velocity,
                     o.friction_velocity, o.kappa, o.backlash, m2, k2, c2], dtype=float)


def _fastest_rate(a: ActuatorModel, o: RigOptions, *filters) -> float:
    """Largest |eigenvalue| (1/s) of the rig linearized at rest (friction slope included), and
    of its filters."""
    c_eff = a.c + o.dc + (o.coulomb_force + o.stribeck_force) / o.friction_velocity
    S = a.with_parameters(c=c_eff, m=a.m + o.dm, tau_v=a.tau_v * o.valve_time_scale).state_space()
    lam = float(np.max(np.abs(np.linalg.eigvals(S.A))))
    if o.second_mode is not None:
        m2, k2, c2 = o.second_mode
        lam = max(lam, math.sqrt(k2 / m2 + k2 / (a.m + o.dm)), c2 / m2 + c2 / (a.m + o.dm))
    for F in filters:
        if F[0].size:
            lam = max(lam, float(np.max(np.abs(np.linalg.eigvals(F[0])))))
    return lam


def rig_response(x_c, fs: float, options: RigOptions = RigOptions(), *, actuator: ActuatorModel = TABLE_4_1,
                 seed: int = 0, substeps: int | None = None) -> dict:
    """Drive the virtual rig from rest with a command sampled at ``fs``; the DAQ's record.

    Parameters
    ----------
    x_c : array_like
        Command (in), held over each sample (D/A).
    fs : float
        Sample rate (Hz).
    options : RigOptions
        The rig's effects.
    actuator : ActuatorModel
        The physical parameters (default Table 4.1).
    seed : int
        Seed of the sensor noise.
    substeps : int, optional
        Runge-Kutta steps per sample (default: enough for ``h |lambda| <= 0.1`` of the
        linearized rig, at least :data:`RIG_SUBSTEPS_MIN`).

    Returns
    -------
    dict
        ``x_m`` (the recorded displacement, in), ``x`` (the true piston displacement, in),
        ``f_p`` (the piston force ``A p_L``, lbf), ``substeps``.

    Raises
    ------
    InputError
        A bad command or rate.
    SimulationDiverged
        The rig's state blew up (the time says when).

    Examples
    --------
    A 0.1 in step through the clean rig settles at the command within a second:

    >>> r = rig_response(np.full(1024, 0.1), 1024.0)
    >>> round(float(r["x_m"][-1]), 4), r["substeps"] >= RIG_SUBSTEPS_MIN
    (0.1, True)
    """
    u = np.ascontiguousarray(np.asarray(x_c, dtype=float).ravel())
    if u.size < 2 or not np.all(np.isfinite(u)):
        raise InputError("x_c must hold at least two finite samples")
    if not (isinstance(fs, (int, float)) and math.isfinite(fs) and fs > 0):
        raise InputError(f"fs must be a positive rate (Hz), got {fs!r}")
    if not isinstance(options, RigOptions):
        raise InputError("options must be RigOptions")
    dt = 1.0 / float(fs)
    filt = _filter(options.lead, options.notch)
    cfilt = _filter(options.command_lead, options.command_notch)
    if substeps is None:
        substeps = max(RIG_SUBSTEPS_MIN, math.ceil(dt * _fastest_rate(actuator, options, filt, cfilt) / _ACCURACY))
    i = math.floor(options.input_delay / dt + 1e-9)
    phase = options.input_delay / dt - i
    if phase < 1e-9:
        phase = 0.0
    nstate = 6 + filt[0].shape[0] + cfilt[0].shape[0]
    mats = [np.ascontiguousarray(M) for M in (filt[0], filt[1], filt[2])]
    cmats = [np.ascontiguousarray(M) for M in (cfilt[0], cfilt[1], cfilt[2])]
    xs, fp = _integrate(u, dt, int(i), float(phase), int(substeps), _parameters(actuator, options),
                        *mats, float(filt[3]), *cmats, float(cfilt[3]), nstate)
    if np.isnan(xs[-1]):
        k = int(np.argmax(np.isnan(xs)))
        raise SimulationDiverged(k * dt, "the virtual rig's state blew up")
    o = options
    t = np.arange(u.size) * dt
    y = (1.0 + o.sensor_gain) * (xs + o.sensor_quadratic * xs ** 2) + o.sensor_offset + o.sensor_drift * t
    if o.noise_rms:
        y = y + o.noise_rms * np.random.default_rng(seed).standard_normal(u.size)
    if o.lsb:
        y = np.round(y / o.lsb) * o.lsb
    return {"x_m": y, "x": xs, "f_p": fp, "substeps": int(substeps)}
