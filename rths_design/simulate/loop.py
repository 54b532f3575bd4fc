"""The time-domain RTHS loop (seed Ch. 7-9).

Timing is that of :mod:`rths_design.rths.sampled` ("CR next-step x_d, ZOH
command, f_m at kT-"), so a simulation and the sampled prediction describe
the same loop. Three back ends:

- **linear** (LTI plant, linear controller, linear specimen, no noise,
  quantization, saturation or damper): the whole loop is assembled into one
  discrete system (:func:`~rths_design.rths.sampled.sampled_rths_loop`) and
  run by its plain recursion, compiled (:func:`~rths_design.lti.dlsim`);
- **linear+damper**: with an MR damper as the only nonlinearity, the assembled
  loop with the damper stepped beside it (compiled);
- **tick**: a step-by-step loop with any :class:`~rths_design.compensators.Controller`
  (adaptive ones included), the physical actuator model (nonlinear options
  included, sub-stepped), seeded measurement noise on ``x_m`` and
  ``f_m``, A/D quantization of ``x_m``, D/A quantization and saturation of
  ``x_c``, extra loop delay, the Bouc-Wen MR damper added to the
  specimen force at the measured displacement and velocity, and bilinear or
  trilinear hysteretic story springs in place of the specimen's ``K_e``.

The reference structure is solved alone, one way for each kind of partition
(:func:`~rths_design.simulate.reference.reference_structure`): a built-in
partition exactly for a ground acceleration held over each step (ZOH); an
OpenSees model, declared linear or not, by the CR step at the loop's step with
its restoring force from OpenSees (a declared-linear model on its matrices,
the same numbers to round-off), its error estimated by step halving. The
method and the estimate are in ``RthsResult.reference``. A response exceeding
``divergence_factor`` times the reference's peak stops the run with
:class:`~rths_design.exceptions.SimulationDiverged` ("unstable at t = ...").

The metrics of every run (``E_T``, ``E_RTHS``, ``J1``-``J9``) are defined in
:mod:`rths_design.simulate.indices`; the damper fast path is
:mod:`rths_design.simulate.damper_loop`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np
import pandas as pd

from ..compensators.base import Controller, LinearController
from ..exceptions import ParameterError, SimulationDiverged
from ..lti import dlsim as _dlsim
from ..plants.actuator import ActuatorModel
from ..plants.model import Model
from ..plants.mr_damper import DamperState
from ..rths.opensees import OpenSeesFailure, OpenSeesPartition
from ..rths.partition import Partition
from ..rths.sampled import check_delay_samples, cr_parameters, sampled_rths_loop
from .damper_loop import damper_loop
from .ground_motion import GroundMotion
from .indices import _npeak, _nrms, metrics
from .reference import ReferenceStructure, reference_response_time, reference_structure
from .tick_plants import tick_plant

__all__ = ["RthsResult", "simulate_rths", "metrics", "reference_response_time", "ring_down"]


@dataclass(frozen=True)
class RthsResult:
    """A simulated RTHS test.

    Attributes
    ----------
    frame : pandas.DataFrame
        ``t, a_g`` and per DOF ``x_d, x_c, x_m, f_m, x_ref`` (suffix ``1..n`` for several).
    metrics : dict
        Per DOF: ``E_T, E_RTHS, J1 .. J9`` (module docstring).
    backend : str
        ``"linear"``, ``"linear+damper"``, ``"tick"`` or ``"tick+opensees"`` (the tick loop with
        the numerical substructure stepped by OpenSees, :mod:`rths_design.rths.opensees`).
    reference : ReferenceStructure or None
        How ``x_ref`` was computed and its estimated error
        (:func:`~rths_design.simulate.reference.reference_structure`; ``reference.summary()``).

    Examples
    --------
    >>> import control
    >>> from rths_design.io import el_centro
    >>> from rths_design.rths import Partition
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> gm = el_centro()
    >>> quake = GroundMotion(gm.t[:51], gm.a_g[:51], gm.name).scaled(0.1)   # first 1 s, x 0.1
    >>> r = simulate_rths(Partition.table_7_1(5.0), G, K, quake)
    >>> r.backend, list(r.frame.columns)
    ('linear', ['t', 'a_g', 'x_d', 'x_c', 'x_m', 'f_m', 'x_ref'])
    >>> sorted(r.metrics), round(r.metrics["dof1"]["E_RTHS"], 2), r.reference.method
    (['dof1'], 5.57, 'zoh-exact')
    """

    frame: pd.DataFrame
    metrics: dict = field(default_factory=dict)
    backend: str = ""
    reference: ReferenceStructure | None = field(default=None, repr=False)



def _as_controller(controller, fs) -> Controller:
    if isinstance(controller, Controller):
        if abs(controller.fs - fs) > 1e-9 * fs:
            raise ParameterError("controller", f"runs at {controller.fs:g} Hz, the loop at {fs:g} Hz")
        return controller
    K = control.ss(controller)
    if K.dt in (0, None) or abs(1.0 / K.dt - fs) > 1e-6 * fs:
        raise ParameterError("controller", f"must be discrete at the loop rate {fs:g} Hz")
    return LinearController(K)


def _linear_plant(plant) -> bool:
    """Whether the linear back ends can run ``plant`` (an LTI, or a transfer-function Model with
    no nonlinear effects and no sensor offset); a physical model runs in the tick loop, its load
    cell and all."""
    if isinstance(plant, ActuatorModel):
        return False
    if isinstance(plant, Model):
        return not plant.physical and not plant.nonlinear and "sensor_offset" not in plant.effects
    return True


def simulate_rths(partition: Partition, plant, controller, motion: GroundMotion, *, fs: float | None = None,
                  integrator: str = "cr", delay_samples: int = 0, noise_xm: float = 0.0,
                  noise_fm: float = 0.0, seed: int = 0, quantization: float | None = None,
                  saturation: float | None = None, damper=None, damper_volts: float = 0.0,
                  springs=None, actuated=None, semi_active=None, divergence_factor: float = 1e3,
                  backend: str = "auto", reference_error: bool = True) -> RthsResult:
    """Run the RTHS loop for a ground motion (module docstring).

    Parameters
    ----------
    partition : Partition
        Numerical and experimental parts (``n`` degrees of freedom; lb-s^2/in, lb-s/in, lb/in).
    plant : LTI, Model or ActuatorModel
        Continuous plant ``x_c -> x_m`` (``n x n``, strictly proper), or the physical actuator
        model of the foundation issue (nonlinear options included), sub-stepped by
        :class:`~rths_design.plants.NonlinearActuator`; then the measured force is its piston
        force (the specimen ``m, c, k`` is inside the model, and the partition's experimental
        part should describe the same specimen).
    controller : control.StateSpace or Controller
        At the loop rate.
    motion : GroundMotion
        Resampled to ``fs`` here (default: the controller's rate).
    fs : float, optional
        Loop rate (Hz); default the controller's rate (which must equal it).
    integrator : {"cr", "newmark"}
        Integrator of the numerical substructure (:mod:`rths_design.rths.sampled`).
    delay_samples : int
        Extra loop delay on the command (ticks).
    noise_xm, noise_fm : float
        RMS of white measurement noise on ``x_m`` (in) and ``f_m`` (lbf), seeded.
    seed : int
        Seed of the measurement noise.
    quantization : float, optional
        LSB of the A/D on ``x_m`` and the D/A on ``x_c`` (in).
    saturation : float, optional
        Largest ``|x_c|`` (in).
    damper : BoucWenParameters, optional
        An MR damper between the first floor and the ground, at constant ``damper_volts``.
    damper_volts : float
        The damper's command voltage (V) when ``semi_active`` is not given.
    springs : sequence of HystereticSpring, optional
        One hysteretic story spring per story (story ``i`` between floors ``i-1`` and ``i``); they
        replace the specimen's linear ``K_e`` in the measured force (the reference stays linear).
    actuated : sequence of int, optional
        The degrees of freedom driven by actuators (default all). The plant is then
        ``len(actuated)`` square and the partition's experimental matrices must vanish outside
        those DOFs (e.g. seed Sec. 9.3 Phase II: the whole structure numerical, only the damper
        physical at floor 1). Non-actuated DOFs have no ``x_c, x_m, f_m`` (NaN).
    semi_active : ClippedOptimalLQG, optional
        Chooses the damper voltage each tick from the numerical substructure's absolute
        accelerations and the measured damper force (seed Sec. 9.3); overrides ``damper_volts``.
        A ``volts`` column is added.
    divergence_factor : float
        The run stops when a response exceeds this many times the reference's peak displacement.
    backend : {"auto", "linear", "tick"}
        ``"auto"``: the assembled linear loop when everything is linear; with an MR damper as
        the only nonlinearity (linear controller, LTI plant, no noise, quantization,
        saturation, springs or partial actuation) the assembled loop with the damper stepped
        beside it (``result.backend == "linear+damper"``, equal to the tick loop to 1e-11; one
        compiled kernel, about 25x faster); otherwise the tick loop.
    reference_error : bool
        Estimate the reference's error by step halving (an OpenSees model not declared linear:
        two more state determinations per tick); ``result.reference`` holds it.

    Returns
    -------
    RthsResult
        The time histories, the metrics per degree of freedom and the back end used.

    Raises
    ------
    SimulationDiverged
        When the response exceeds ``divergence_factor`` times the reference's peak (the time is in
        the message).
    ParameterError
        For inconsistent arguments (rates, shapes, a back end that does not apply).

    Examples
    --------
    >>> import control
    >>> from rths_design.io import el_centro
    >>> from rths_design.rths import Partition
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> gm = el_centro()
    >>> quake = GroundMotion(gm.t[:51], gm.a_g[:51], gm.name).scaled(0.1)   # first 1 s, x 0.1
    >>> r = simulate_rths(Partition.table_7_1(5.0), G, K, quake)
    >>> r.backend, r.frame.shape, round(r.metrics["dof1"]["E_T"], 2)
    ('linear', (1025, 7), 2.51)

    Measurement noise (seeded) needs the tick loop:

    >>> noisy = simulate_rths(Partition.table_7_1(5.0), G, K, quake, noise_xm=1e-4, seed=1)
    >>> noisy.backend, round(noisy.metrics["dof1"]["E_T"], 2)
    ('tick', 10.8)

    Past the predicted limit (about 16.4 Hz, :func:`~rths_design.rths.stability_limit`) the run
    stops:

    >>> from rths_design.exceptions import SimulationDiverged
    >>> try:
    ...     simulate_rths(Partition.table_7_1(20.0), G, K, quake)
    ... except SimulationDiverged as exc:
    ...     print(exc)
    unstable at t = 0.501953 s: response exceeded 0.229 in (1000 x the reference peak)
    """
    if not isinstance(partition, Partition):
        raise ParameterError("partition", "expected a Partition")
    if not isinstance(motion, GroundMotion):
        raise ParameterError("motion", "expected a GroundMotion")
    fs_c = controller.fs if isinstance(controller, Controller) else 1.0 / control.ss(controller).dt
    fs = float(fs_c if fs is None else fs)
    ctrl = _as_controller(controller, fs)
    gm = motion.resample(fs) if abs(motion.dt - 1.0 / fs) > 1e-9 / fs else motion
    n = partition.dofs
    model = partition.model if isinstance(partition, OpenSeesPartition) else None
    if model is not None:
        if actuated is None and len(partition.interface) < n:
            actuated = list(partition.interface)
        elif actuated is not None and sorted(int(i) for i in actuated) != sorted(partition.interface):
            raise ParameterError("actuated", "an OpenSees partition's actuators are its interface DOFs")
        if not partition.linear and integrator != "cr":
            raise ParameterError("integrator", f"{model.source}: a model not declared linear runs with the explicit "
                                               "CR integrator (one committed state determination per tick)")
    stepped = model is not None and not partition.linear      # OpenSees steps the numerical substructure
    linear_ok = (isinstance(ctrl, LinearController) and noise_xm == 0 and noise_fm == 0 and quantization is None
                 and saturation is None and damper is None and springs is None and actuated is None
                 and semi_active is None and _linear_plant(plant) and not stepped)
    if backend not in ("auto", "linear", "tick"):
        raise ParameterError("backend", f"must be 'auto', 'linear' or 'tick', got {backend!r}")
    check_delay_samples(delay_samples)
    if backend == "linear" and not linear_ok:
        raise ParameterError("backend", "the linear back end needs a linear controller and no noise, "
                                        "quantization, saturation or damper"
                                        + (" (and an OpenSees model declared linear)" if stepped else ""))
    if model is not None and backend == "tick" and partition.linear and integrator == "cr":
        stepped = True                     # the tick loop asked for: OpenSees steps the linear model too
    use_linear = linear_ok and backend != "tick"
    # the damper as the only nonlinearity: the linear parts assembled, the damper stepped beside them
    damper_fast = (backend == "auto" and damper is not None and isinstance(ctrl, LinearController)
                   and noise_xm == 0 and noise_fm == 0 and quantization is None and saturation is None
                   and springs is None and actuated is None and _linear_plant(plant) and not stepped)
    ref = reference_structure(partition, gm, error_estimate=reference_error)
    xr, vr, ar = ref.x, ref.v, ref.acc
    limit = divergence_factor * max(np.max(np.abs(xr)), 1e-12)
    if use_linear:
        loop = sampled_rths_loop(partition, plant, ctrl.K, fs, integrator=integrator, delay_samples=delay_samples)
        Y = _dlsim(loop.A, loop.B, loop.C, loop.D, gm.a_g[None, :])
        # outputs at tick k: x_d = x_{k+1}; align x_d with time: x_d[k] is the displacement at (k+1)T
        xd_next, xm, xc, fm = Y[:n], Y[n:2 * n], Y[2 * n:3 * n], Y[3 * n:]
        bad = np.flatnonzero(~np.isfinite(xd_next).all(axis=0) | (np.max(np.abs(xd_next), axis=0) > limit))
        if bad.size:
            raise SimulationDiverged(float(gm.t[bad[0]]), f"response exceeded {limit:.3g} in "
                                                          f"({divergence_factor:g} x the reference peak)")
        xd = np.hstack([np.zeros((n, 1)), xd_next[:, :-1]])
        be = "linear"
    elif damper_fast:
        xd, xc, xm, fm, volts = damper_loop(partition, plant, ctrl, gm, integrator, delay_samples, damper,
                                             damper_volts, limit, semi_active)
        be = "linear+damper"
    elif stepped:
        with _opensees_output():
            model.reset()
            try:
                xd, xc, xm, fm, volts = _tick(partition, plant, ctrl, gm, integrator, delay_samples, noise_xm,
                                              noise_fm, seed, quantization, saturation, damper, damper_volts, limit,
                                              springs, actuated, semi_active, restoring=model.restoring)
            finally:
                model.reset()
        be = "tick+opensees"
    else:
        xd, xc, xm, fm, volts = _tick(partition, plant, ctrl, gm, integrator, delay_samples, noise_xm, noise_fm,
                                      seed, quantization, saturation, damper, damper_volts, limit, springs,
                                      actuated, semi_active)
        be = "tick"
    p = partition
    f_ref = p.Ke @ xr + p.Ce @ vr + p.Me @ ar
    cols = {"t": gm.t, "a_g": gm.a_g}
    suffix = [""] if n == 1 else [str(i + 1) for i in range(n)]
    for i, s in enumerate(suffix):
        cols.update({f"x_d{s}": xd[i], f"x_c{s}": xc[i], f"x_m{s}": xm[i], f"f_m{s}": fm[i], f"x_ref{s}": xr[i]})
    if semi_active is not None:
        cols["volts"] = volts
    frame = pd.DataFrame(cols)
    met = {}
    for i in range(n):
        if np.all(np.isfinite(xm[i])):
            met[f"dof{i + 1}"] = metrics(xd[i], xm[i], xr[i], fm[i], f_ref[i], 1.0 / fs)
        else:                                    # a DOF without an actuator: only the RTHS errors
            met[f"dof{i + 1}"] = {"E_RTHS": _nrms(xr[i] - xd[i], xr[i]), "J4": _nrms(xd[i] - xr[i], xr[i]),
                                  "J5": _npeak(xd[i] - xr[i], xr[i])}
    return RthsResult(frame=frame, metrics=met, backend=be, reference=ref)


def _tick(p, plant, ctrl, gm, integrator, delay, noise_xm, noise_fm, seed, quant, sat, damper, volts, limit,
          springs=None, actuated=None, semi_active=None, prescribed=None, restoring=None):
    """The step-by-step loop (same timing as the sampled model).

    ``prescribed`` (``n x N``) replaces the numerical substructure: ``x_d[k]`` is given (a tracking
    test through the same actuator, specimen, noise, quantization, saturation and delay path).
    ``restoring`` (``x -> R(x)``, committed; CR only) replaces ``K_n x``: the numerical
    substructure's restoring force from its own model (OpenSees, :mod:`rths_design.rths.opensees`);
    a failed state determination stops the run with the time and OpenSees' message.
    """
    nn = p.dofs
    T = gm.dt
    idx = list(range(nn)) if actuated is None else [int(i) for i in actuated]
    if not idx or len(set(idx)) != len(idx) or min(idx) < 0 or max(idx) >= nn:
        raise ParameterError("actuated", f"must list distinct DOFs 0..{nn - 1}, got {actuated!r}")
    n = len(idx)                                          # actuators
    S = np.eye(nn)[:, idx]                                # actuated force -> all DOFs
    rest = [i for i in range(nn) if i not in idx]
    for name in ("Me", "Ce", "Ke"):
        Mx = getattr(p, name)
        if rest and (np.any(Mx[rest, :] != 0) or np.any(Mx[:, rest] != 0)):
            raise ParameterError("actuated", f"the partition's {name} must vanish outside the actuated DOFs")
    Me, Ce, Ke = (getattr(p, k)[np.ix_(idx, idx)] for k in ("Me", "Ce", "Ke"))
    tp = tick_plant(plant, n, 1.0 / T)
    physical = tp.physical
    if semi_active is not None and damper is None:
        raise ParameterError("semi_active", "needs a damper")
    rng = np.random.default_rng(seed)
    N = gm.t.size
    x = np.zeros(nn)
    v = np.zeros(nn)
    a = np.zeros(nn)
    ones = np.ones(nn)
    Mi = np.linalg.inv(p.Mn)
    alpha = cr_parameters(p.Mn, p.Cn, p.Kn, T) if integrator == "cr" else None
    if integrator not in ("cr", "newmark"):
        raise ParameterError("integrator", f"must be 'cr' or 'newmark', got {integrator!r}")
    Kh = p.Kn + 2.0 / T * p.Cn + 4.0 / (T * T) * p.Mn
    Khi = np.linalg.inv(Kh)
    if alpha is not None:                   # the step's matrices, once (the tick's cost is Python's)
        Ta, T2a = T * alpha, T * T * alpha
    Kn, Cn, Mn, mt1, a_g, full = p.Kn, p.Cn, p.Mn, p.Mt @ ones, gm.a_g, idx == list(range(nn))
    specimen = bool(np.any(Ke) or np.any(Ce) or np.any(Me))        # else f_m is the damper's alone
    at = slice(idx[0], idx[-1] + 1) if idx == list(range(idx[0], idx[-1] + 1)) else idx   # a view if it can
    line = [np.zeros(n) for _ in range(delay)]
    dmp = DamperState(damper) if damper is not None else None
    out_xd = np.empty((nn, N))
    out_xc, out_xm, out_fm = (np.full((nn, N), np.nan) for _ in range(3))
    out_v = np.zeros(N)
    if semi_active is not None:
        semi_active.reset()
    xm_prev, vm_prev = np.zeros(n), np.zeros(n)
    ctrl.reset()
    tp.reset()
    if springs is not None:
        springs = list(springs)
        if len(springs) != n:
            raise ParameterError("springs", f"give one story spring per story ({n}), got {len(springs)}")
        for s in springs:
            s.reset()
        drift = np.eye(n) - np.eye(n, k=-1)               # story i: x_i - x_{i-1}
    for k in range(N):
        if physical:        # the load cell reads the piston force: the specimen is inside the model
            xm_true, vm, fm = tp.measure()
        else:
            xm_true, vm, am = tp.measure()
            if springs is None:
                if specimen:
                    fm = Ke @ xm_true + Ce @ vm + Me @ am
                elif not np.abs(xm_true).max() <= limit:            # nothing carries x_m to the structure
                    raise SimulationDiverged(float(gm.t[k]), f"x_m exceeded {limit:.3g} in")
                else:
                    fm = np.zeros(n)
            else:
                story = np.array([s.force(d) for s, d in zip(springs, drift @ xm_true)])
                fm = drift.T @ story + Ce @ vm + Me @ am
        f_damper = 0.0
        if dmp is not None:
            if k:
                dmp.step(float(xm_prev[0]), float(xm_true[0]), float(vm_prev[0]), float(vm[0]), volts, T)
            fm = fm.copy()
            f_damper = dmp.force(float(xm_true[0]), float(vm[0]))
            fm[0] += f_damper
        xm_prev, vm_prev = xm_true, vm
        xm_meas = xm_true + noise_xm * rng.standard_normal(n) if noise_xm else xm_true
        if quant:
            xm_meas = np.round(xm_meas / quant) * quant
        fm_meas = fm + noise_fm * rng.standard_normal(n) if noise_fm else fm
        F = -mt1 * a_g[k] - (fm_meas if full else S @ fm_meas)
        if prescribed is not None:
            if not np.abs(xm_true).max() <= limit:                   # NaN fails too
                raise SimulationDiverged(float(gm.t[k]), f"x_m exceeded {limit:.3g} in")
            xn = vn = prescribed[:, k]
        elif integrator == "cr":
            if restoring is None:
                R = Kn @ x
            else:
                try:
                    R = restoring(x)
                except OpenSeesFailure as exc:
                    raise SimulationDiverged(float(gm.t[k]), str(exc)) from None
            a = Mi @ (F - Cn @ v - R)
            xn = x + T * v + T2a @ a
            vn = v + Ta @ a
        else:
            Fh = F + Mn @ (4 * x / (T * T) + 4 * v / T + a) + Cn @ (2 * x / T + v)
            xn = Khi @ Fh
            an = 4 * (xn - x) / (T * T) - 4 * v / T - a
            vn = v + T / 2 * (a + an)
            a = an
        if not np.abs(xn).max() <= limit:                             # NaN fails too
            raise SimulationDiverged(float(gm.t[k]), f"response exceeded {limit:.3g} in")
        if semi_active is not None:                  # absolute accelerations of the numerical floors
            volts = semi_active.step(a + a_g[k], f_damper)
        out_v[k] = volts
        xa = xn[at]
        xc = np.atleast_1d(np.asarray(ctrl.step(xa if n > 1 else float(xa[0]),
                                                xm_meas if n > 1 else float(xm_meas[0])), dtype=float))
        if sat is not None:
            xc = np.clip(xc, -sat, sat)
        if quant:
            xc = np.round(xc / quant) * quant
        if delay:
            line.append(xc)
            applied = line.pop(0)
        else:
            applied = xc
        out_xd[:, k] = x if prescribed is None else xn
        out_xc[at, k], out_xm[at, k], out_fm[at, k] = xc, xm_meas, fm_meas
        tp.step(applied)
        x, v = xn, vn
    return out_xd, out_xc, out_xm, out_fm, out_v


def _opensees_output():
    """OpenSees' own printing kept off the terminal while it runs (:mod:`rths_design.rths.opensees`)."""
    from ..rths.opensees_code import _captured
    return _captured()


def ring_down(partition: Partition, plant, controller, motion: GroundMotion, *, tail_s: float = 20.0,
              window_s: float = 2.0, max_growth: float = 1.0, **kwargs) -> tuple[bool, float, float | None]:
    """Time-domain stability verdict: the record, then ``tail_s`` of free vibration.

    Returns ``(stable, growth, diverged_at)``: ``growth`` is the RMS of ``x_d``
    over the last ``window_s`` of the tail divided by its RMS over the first
    ``window_s``; the loop is judged stable when it decays (``growth < 1``)
    and did not diverge. Near a stability limit the decay or growth is slow,
    so the verdict there is only as sharp as the tail is long.

    Parameters
    ----------
    partition, plant, controller
        As for :func:`simulate_rths`.
    motion : GroundMotion
        The excitation; it is resampled to the controller's rate and padded with zeros.
    tail_s : float
        Free vibration after the record (s).
    window_s : float
        Length of the two RMS windows (s) at the start and the end of the tail.
    max_growth : float
        The loop is stable when ``growth`` is below this: 1 (it decays) without noise; with
        measurement noise a stable loop settles on the noise floor instead of decaying, so the
        caller allows more (:data:`rths_design.design.verification.NOISE_GROWTH`).
    **kwargs
        Passed to :func:`simulate_rths`.

    Returns
    -------
    stable : bool
    growth : float
        RMS ratio of the last to the first window (``inf`` after a divergence).
    diverged_at : float or None
        Time (s) at which the run diverged.

    Examples
    --------
    >>> import control
    >>> from rths_design.io import el_centro
    >>> from rths_design.rths import Partition
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> gm = el_centro()
    >>> quake = GroundMotion(gm.t[:51], gm.a_g[:51], gm.name).scaled(0.1)   # first 1 s, x 0.1
    >>> ok, growth, diverged_at = ring_down(Partition.table_7_1(5.0), G, K, quake, tail_s=2.0, window_s=0.5)
    >>> ok, round(growth, 3), diverged_at
    (True, 0.214, None)
    >>> ring_down(Partition.table_7_1(20.0), G, K, quake, tail_s=2.0, window_s=0.5)   # predicted limit 16.4 Hz
    (False, inf, 0.501953125)
    """
    fs = controller.fs if isinstance(controller, Controller) else 1.0 / control.ss(controller).dt
    gm = motion.resample(fs, motion.t[-1] + tail_s)
    try:
        res = simulate_rths(partition, plant, controller, gm, **kwargs)
    except SimulationDiverged as exc:
        return False, float("inf"), exc.t
    df = res.frame
    cols = [c for c in df.columns if c.startswith("x_d")]
    x = df[cols].to_numpy()
    w = int(round(window_s * fs))
    start = int(round(motion.t[-1] * fs)) + 1
    first = np.sqrt(np.mean(x[start:start + w] ** 2))
    last = np.sqrt(np.mean(x[-w:] ** 2))
    growth = float(last / first) if first > 0 else float("inf")
    return growth < max_growth, growth, None
