"""H-infinity loop shaping for actuator tracking (seed Sec. 6.2, Fig. 6.2; Ch. 8 for MIMO).

The four design steps of Sec. 6.2:

1. a target loop ``Gd`` (eq. (6.16) by default) and a pre-compensator ``W``
   with ``G W = Gd R`` (:func:`~rths_design.synthesis.precompensator.inverse_precompensator`:
   exact inverse with a roll-off ``R`` far above the tracking band);
2. the McFarlane-Glover controller ``K_inf`` of the shaped plant for
   ``gamma = 1.1 gamma_min`` (:func:`~rths_design.synthesis.ncf.ncfsyn`);
3. ``H = W K_inf``;
4. a unity-gain Butterworth low-pass ``Fs`` in the feedback path:
   ``x_c = H (x_d - Fs x_m)``, closed loop ``x_m / x_d = (I + G H Fs)^-1 G H``
   (eq. (6.13)).

The result is verified before it is returned (internal stability of the
continuous loop, achieved margins, Riccati residuals, the accuracy of
``G W = Gd R``, and the discrete loop at ``fs`` with the plant behind a
zero-order hold) and exported as the two-input discrete controller of
interfaces.md section 2 (Tustin at ``fs``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control
import numpy as np

from ..delays import as_delays, delay_response, delayed_discrete, pade
from ..exceptions import NumericalError, ParameterError
from ..lti import balance, frequency_response, tracking_loop, tracking_response
from ..plants.model import Model, linear_parts
from ..signals import controller_signal_names
from ..validation import as_statespace, check_rate
from .discretize import tustin, zoh
from .ncf import DEFAULT_GAMMA_FACTOR, NcfResult, four_block, ncf_margin, ncfsyn
from .precompensator import Precompensator, inverse_precompensator
from .precompensator import shaping_error as _shaping_error
from .shapes import butterworth, lowpass2, seed_target

__all__ = ["LoopShapingDesign", "loopshape", "DEFAULT_ROLLOFF_HZ", "DEFAULT_FILTER_CUTOFF_HZ", "REPORT_HZ"]

#: Roll-off of the pre-compensator (Hz) at 1024 Hz; see :func:`loopshape` for the choice.
DEFAULT_ROLLOFF_HZ = 400.0
#: At other loop rates the default roll-off is this fraction of ``fs`` when lower.
ROLLOFF_FRACTION_OF_FS = 0.4
#: Seed Sec. 6.3: 2nd-order Butterworth at 50 Hz.
DEFAULT_FILTER_CUTOFF_HZ = 50.0
#: Frequencies (Hz) at which a design reports its sampled closed loop (seed Fig. 6.10's range).
REPORT_HZ = (1.0, 5.0, 10.0, 20.0, 25.0)


@dataclass(frozen=True)
class LoopShapingDesign:
    """A verified loop-shaping tracking controller (result of :func:`loopshape`).

    Attributes
    ----------
    plant, target : control.StateSpace
        ``G`` and ``Gd``.
    precompensator : Precompensator
        ``W`` and the exactly shaped plant ``Gd R``.
    ncf : NcfResult
        The NCF synthesis on ``G W`` (``gamma``, ``gamma_min``, ``margin``, ...).
    H : control.StateSpace
        ``W K_inf`` (reduced if ``order`` was given), continuous.
    Fs : control.StateSpace or None
        Feedback filter, continuous (None when no filter).
    controller : control.StateSpace
        Continuous two-input controller ``[x_d; x_m] -> x_c``, ``H [I, -Fs]``.
    discrete : control.StateSpace
        ``controller`` by Tustin at ``fs`` (what is exported).
    fs : float
        Loop rate (Hz).
    plant_margin : float
        NCF margin ``b(G, H Fs)`` of the actual feedback loop.
    discrete_spectral_radius : float
        Largest closed-loop pole magnitude of the sampled loop (plant by ZOH).
    shaping_error : float
        ``max |G W - Gd R| / max |Gd R|`` on the check grid.
    tustin_error : float
        ``max |Kz(z) - K(s(z))| / max |K|`` over 0.1 Hz to 0.45 fs: how exactly the
        exported controller is the bilinear map of the continuous one.
    settings : dict
        The options used (for the controller file's ``design`` record).

    Examples
    --------
    Obtained from :func:`loopshape`; the frame plant of seed eq. (6.17):

    >>> import control
    >>> d = loopshape(control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9]))
    >>> d.settings["rolloff_hz"], d.settings["filter_cutoff_hz"], round(d.margin, 4), round(d.plant_margin, 4)
    (400.0, 50.0, 0.5054, 0.0726)
    >>> d.discrete.input_labels, d.discrete.output_labels, d.discrete.dt == 1 / d.fs
    (['x_d', 'x_m'], ['x_c'], True)
    >>> row = d.closed_loop_table([25.0])[0]              # the sampled loop at 25 Hz
    >>> round(row["magnitude"][0][0], 3), round(row["phase_deg"][0][0], 2)
    (2.059, -3.5)
    """

    plant: control.StateSpace
    target: control.StateSpace
    precompensator: Precompensator
    ncf: NcfResult
    H: control.StateSpace
    Fs: control.StateSpace | None
    controller: control.StateSpace
    discrete: control.StateSpace
    fs: float
    plant_margin: float
    discrete_spectral_radius: float
    shaping_error: float
    tustin_error: float
    settings: dict = field(default_factory=dict)

    @property
    def order(self) -> int:
        """States of the exported controller."""
        return self.discrete.nstates

    @property
    def gamma(self) -> float:
        """H-inf tolerance used in the NCF synthesis (``gamma_factor * gamma_min``)."""
        return self.ncf.gamma

    @property
    def gamma_min(self) -> float:
        """``1 / epsilon_max`` of the shaped plant ``G W`` (seed eq. (6.7))."""
        return self.ncf.gamma_min

    @property
    def epsilon_max(self) -> float:
        """Largest achievable NCF stability margin of the shaped plant ``G W``."""
        return self.ncf.epsilon_max

    @property
    def margin(self) -> float:
        """Achieved NCF margin ``b(G W, K_inf)`` of the shaped loop."""
        return self.ncf.margin

    def closed_loop(self, f_hz, *, discrete: bool = True, feedback_filter: bool = True) -> np.ndarray:
        """Tracking response ``x_m / x_d`` at ``f_hz``, shape ``(m, m, len(f))``.

        ``discrete=True`` evaluates the sampled loop (ZOH plant, exported
        controller); ``feedback_filter=False`` drops ``Fs`` (seed Fig. 6.10's
        "without Fs" curve, continuous only).
        """
        if discrete:
            if not feedback_filter:
                raise ParameterError("feedback_filter", "the exported controller always has Fs")
            plant = delayed_discrete(self.plant, self.delays, self.fs) if np.any(self.delays) else self.plant
            return tracking_response(plant, self.discrete, f_hz)
        if feedback_filter:            # the continuous controller as it is (one or two degrees of freedom)
            return tracking_response(self.plant, self.controller, f_hz, delays=self.delays)
        if self.settings.get("structure") == "2dof":
            raise ParameterError("feedback_filter", "a two-degree-of-freedom controller always has Fs")
        G = (frequency_response(self.plant, f_hz) * delay_response(f_hz, self.delays)[None]).transpose(2, 0, 1)
        m = G.shape[1]
        GH = G @ frequency_response(self.H, f_hz).transpose(2, 0, 1)
        S = np.asarray(self.settings.get("reference_scaling", np.eye(m)), dtype=float)
        return np.linalg.solve(np.eye(m) + GH, GH @ S).transpose(1, 2, 0)

    @property
    def delays(self) -> np.ndarray:
        """The plant's input delays (s) the design was made for."""
        return np.asarray(self.settings.get("input_delay_s") or np.zeros(self.plant.ninputs), dtype=float)

    def loop(self, f_hz) -> np.ndarray:
        """Loop gain ``G H`` (seed Fig. 6.9) with the plant's delays, shape ``(m, m, len(f))``."""
        G = (frequency_response(self.plant, f_hz) * delay_response(f_hz, self.delays)[None]).transpose(2, 0, 1)
        H = frequency_response(self.H, f_hz).transpose(2, 0, 1)
        return (G @ H).transpose(1, 2, 0)

    def closed_loop_table(self, f_hz=REPORT_HZ) -> list:
        """The sampled closed loop ``x_m / x_d`` at ``f_hz`` as plain numbers (the design JSON).

        Parameters
        ----------
        f_hz : sequence of float
            Frequencies (Hz); default :data:`REPORT_HZ`.

        Returns
        -------
        list of dict
            Per frequency ``{"f_hz", "magnitude", "phase_deg"}``, matrices ``outputs x inputs``.
        """
        freqs = [float(f) for f in f_hz]
        T = self.closed_loop(freqs)
        m = T.shape[0]
        return [{"f_hz": fz, "magnitude": [[float(abs(T[i, j, k])) for j in range(m)] for i in range(m)],
                 "phase_deg": [[float(np.degrees(np.angle(T[i, j, k]))) for j in range(m)] for i in range(m)]}
                for k, fz in enumerate(freqs)]

    def report_lines(self, target_name: str, table: list | None = None) -> list:
        """The lines ``rths-design design`` prints about the design and its sampled closed loop."""
        s = self.summary()
        m = self.plant.ninputs
        cutoff, order = s.get("filter_cutoff_hz"), s.get("filter_order")
        lines = [f"  target loop: {target_name}; pre-compensator roll-off "
                 f"{s['rolloff_hz']:g} Hz (order {s['rolloff_order']})",
                 f"  gamma_min {self.gamma_min:.4f} (epsilon_max {self.epsilon_max:.4f}), gamma {self.gamma:.4f}, "
                 f"achieved NCF margin {self.margin:.4f} of the shaped loop",
                 "  feedback filter: " + (f"Butterworth order {order} at {cutoff:g} Hz" if cutoff else "none")
                 + f"; NCF margin of the final loop b(G, H Fs) {self.plant_margin:.4f}",
                 f"  Riccati residuals {s['riccati_residual_X']:.1e} (X), "
                 f"{s['riccati_residual_Z']:.1e} (Z); G W = Gd R to {self.shaping_error:.1e}",
                 f"  controller: {self.order} states, Tustin at {self.fs:g} Hz; sampled loop spectral radius "
                 f"{self.discrete_spectral_radius:.5f} (stable)"]
        if "reference_scaling" in s:
            S = np.asarray(s["reference_scaling"])
            lines.append(f"  reference scaled by T(0)^-1 for unit DC gain: diagonal {np.round(np.diag(S), 5).tolist()}")
        lines.append("  sampled closed loop x_m/x_d:   f (Hz)   magnitude   phase (deg)")
        table = self.closed_loop_table() if table is None else table
        for row in table:
            for i in range(m):
                lab = f"T{i + 1}{i + 1} " if m > 1 else ""
                lines.append(f"  {lab:>30}{row['f_hz']:8g}   {row['magnitude'][i][i]:9.4f}   "
                             f"{row['phase_deg'][i][i]:9.2f}")
        if m > 1:
            worst = max(row["magnitude"][i][j] for row in table for i in range(m) for j in range(m) if i != j)
            lines.append(f"  largest coupling |T_ij| (i != j) at those frequencies: {worst:.2e}")
        return lines

    def summary(self) -> dict:
        """Design figures as plain numbers (the controller file's ``design`` record)."""
        return {
            "gamma": self.gamma, "gamma_min": self.gamma_min, "epsilon_max": self.epsilon_max,
            "margin": self.margin, "plant_margin": self.plant_margin, "order": self.order,
            "order_H": self.H.nstates, "fs": self.fs,
            "riccati_residual_X": self.ncf.factors.residual_X,
            "riccati_residual_Z": self.ncf.factors.residual_Z,
            "shaping_error": self.shaping_error, "tustin_error": self.tustin_error,
            "discrete_spectral_radius": self.discrete_spectral_radius,
            **self.settings,
        }


def loopshape(G, target=None, *, bandwidth_hz: float | None = None,
              rolloff_hz: float | None = None,
              filter_cutoff_hz: float | None = DEFAULT_FILTER_CUTOFF_HZ, filter_order: int = 2,
              filter_damping: float | None = None, gamma: float | None = None, gamma_factor: float = DEFAULT_GAMMA_FACTOR,
              fs: float = 1024.0, prewarp_hz: float | None = None,
              order: int | None = None, unit_dc_gain: bool = False, input_delay=None) -> LoopShapingDesign:
    """Design, verify and discretize the loop-shaping tracking controller of seed Sec. 6.2.

    Parameters
    ----------
    G : control.TransferFunction, control.StateSpace or Model
        Stable, square plant ``x_c -> x_m`` (SISO, or MIMO up to 3 actuators), or a
        :class:`rths_design.plants.Model` (its linear plant and its delays; nonlinear effects
        must be linearized first).
    target : LTI or None
        Target loop ``Gd``; default :func:`seed_target` (eq. (6.16), or eq. (8.5)'s
        diagonal form for several actuators) at ``bandwidth_hz``.
    bandwidth_hz : float or None
        Bandwidth of the default target (see :func:`seed_target`); not with ``target``.
    rolloff_hz : float or None
        Roll-off of the pre-compensator; default ``min(400 Hz, 0.4 fs)``.
        **Decision**: the seed's controller (MATLAB loopsyn) behaves as an
        almost exact inverse: with the roll-off far away, our loop reproduces
        Fig. 6.10 (closed-loop magnitude 1.67 and phase +2.7 degrees at 25 Hz
        with ``Fs``; -35.5 degrees without). The roll-off's lag in the band
        is ``2 atan(f / f_r)`` (7 degrees at 25 Hz for 400 Hz), so it should
        be as high as the loop rate allows; but a roll-off at or above the
        Nyquist frequency is folded by Tustin into controller poles near
        ``z = -1`` (a gain peak at ``fs/2`` that amplifies sensor noise), so
        it is refused. The controller's high-frequency gain grows as
        ``rolloff_hz^2`` (125 at 500 Hz for eq. (6.17) with 400 Hz).
    filter_cutoff_hz : float or None
        Cutoff of the Butterworth feedback filter ``Fs`` (default 50 Hz, seed
        Sec. 6.3); None for no filter (``x_c = H (x_d - x_m)``).
    filter_order : int
        Order of ``Fs`` (default 2).
    filter_damping : float or None
        With ``filter_order = 2``: the damping ratio of ``Fs`` (:func:`lowpass2`) instead of
        the Butterworth's ``1/sqrt 2``.
    gamma, gamma_factor : float
        H-inf tolerance; default ``1.1 gamma_min`` (MATLAB ncfsyn's default).
    fs : float
        Loop rate (Hz) for the Tustin discretization and the sampled-loop check.
    prewarp_hz : float or None
        Tustin prewarp frequency (Hz); None for plain bilinear (as the seed).
    order : int or None
        Reduce ``H`` to this many states by balanced truncation (then every
        check is repeated on the reduced controller).
    unit_dc_gain : bool
        Scale the reference input by the constant ``S = T(0)^-1`` so that
        ``x_m / x_d = I`` at DC: ``x_c = H (S x_d - Fs x_m)``. Default False
        (seed eq. (6.13), no scaling). The target of eq. (6.16) is a *leaky*
        integrator (``Gd(0) = 60.5``), so the seed's loop tracks with
        ``T(0) = L(0) / (1 + L(0))``: 0.971 for eq. (6.17) and for eq. (8.4).
        With 99% of the stiffness experimental (Table 8.3) that 2.9% reads
        as a 2.9% softer specimen, and E_RTHS (El Centro) grows to 32-44%
        where the scaled design gives 10-18%. The scaling raises ``|T|`` by
        the same 2.9% at every frequency (1.087 at 10 Hz on eq. (6.17)), so it
        pays only where the structure responds well below the loop's
        overshoot band: on eq. (6.17) the 0-10 Hz chirp E_T rises from 2.54 to
        3.85% and Table 7.1's E_RTHS at 5 Hz from 30.7 to 38.4%, while at
        1 Hz it falls from 33.0 to 6.7%. **Decision**: a constant reference
        scaling, as the steady-state scaling of a two-degree-of-freedom
        loop-shaping design (Skogestad & Postlethwaite, *Multivariable
        Feedback Control*, 2nd ed., Sec. 9.4.3); it is outside the feedback
        loop, so stability and the NCF margin are those of the unscaled
        design. ``S`` is recorded in ``settings["reference_scaling"]``.
    input_delay : float or sequence, optional
        Pure delay (s) of each plant input (:attr:`rths_design.plants.Model.delays`).
        **Decision**: the pre-compensator inverts the rational plant only; the H-infinity
        synthesis runs on the plant with the delay as its Pade approximant of the lowest order
        (1-8) whose phase stays within 5 deg of the delay's up to ``0.45 fs`` (order and error
        recorded in ``settings``); internal stability and the NCF margin are of that loop, and
        the sampled loop is verified with the exact delay (the modified z-transform).

    Returns
    -------
    LoopShapingDesign

    Raises
    ------
    InputError
        Bad arguments, an unstable plant, plant zeros on the imaginary axis.
    NumericalError
        A verification fails: the message names which.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> d = loopshape(G)
    >>> round(d.gamma_min, 2), d.order, d.discrete_spectral_radius < 1
    (1.82, 10, True)
    >>> T = d.closed_loop([10.0])[0, 0, 0]        # sampled loop at 10 Hz
    >>> round(float(abs(T)), 3), round(float(np.degrees(np.angle(T))), 2)
    (1.056, -0.55)
    """
    if isinstance(G, Model):            # the model every stage uses: its linear plant and delays
        if input_delay is not None:
            raise ParameterError("input_delay", "the model carries its delays; give one or the other")
        linear_parts(G)                 # refuses nonlinear effects, naming them
        G, input_delay = G.linear_plant(), G.delays      # as given: a TF stays a TF, to the bit
    P = as_statespace(G, "G", square=True)
    m = P.ninputs
    if isinstance(G, control.StateSpace):
        # a physical realization (in, psi, spool stroke) spans ten decades: balanced first, and
        # inverted in state space (the pre-compensator's module docstring)
        P = G = balance(P)
    fs = check_rate(fs)
    if target is not None and bandwidth_hz is not None:
        raise ParameterError("bandwidth_hz", "give either a target loop or a bandwidth, not both")
    Gd = seed_target(bandwidth_hz, m) if target is None else target
    T = as_statespace(Gd, "target", square=True)
    if T.ninputs != m:
        raise ParameterError("target", f"must be {m}x{m} like the plant, got {T.noutputs}x{T.ninputs}")
    if rolloff_hz is None:
        rolloff_hz = min(DEFAULT_ROLLOFF_HZ, ROLLOFF_FRACTION_OF_FS * fs)
    rolloff_hz = check_rate(rolloff_hz, "rolloff_hz")
    if rolloff_hz >= fs / 2:
        raise ParameterError("rolloff_hz", f"must be below the Nyquist frequency {fs / 2} Hz, "
                                           f"got {rolloff_hz}")
    if filter_cutoff_hz is not None and check_rate(filter_cutoff_hz, "filter_cutoff_hz") >= fs / 2:
        raise ParameterError("filter_cutoff_hz", f"must be below the Nyquist frequency {fs / 2} Hz, "
                                                 f"got {filter_cutoff_hz}")
    if filter_damping is not None and filter_order != 2:
        raise ParameterError("filter_damping", "applies to a second-order filter (filter_order = 2)")
    if filter_cutoff_hz is None:
        Fs = None
    elif filter_damping is None:
        Fs = butterworth(filter_cutoff_hz, filter_order, m)
    else:
        Fs = lowpass2(filter_cutoff_hz, filter_damping, m)
    if order is not None and not (isinstance(order, int) and order >= 1):
        raise ParameterError("order", f"must be a positive integer, got {order!r}")
    if not isinstance(unit_dc_gain, (bool, np.bool_)):
        raise ParameterError("unit_dc_gain", f"must be True or False, got {unit_dc_gain!r}")
    delays = as_delays(input_delay, m)
    Gp, pade_order, pade_error = _with_pade(P, delays, fs)
    pre = inverse_precompensator(G, Gd, rolloff_hz)
    res = ncfsyn(Gp, W1=pre.W, gamma=gamma, gamma_factor=gamma_factor)
    H = res.K
    reduced_from = None
    if order is not None:
        if not (isinstance(order, int) and 1 <= order < H.nstates):
            raise ParameterError("order", f"must be an integer 1-{H.nstates - 1} (H has "
                                          f"{H.nstates} states), got {order!r}")
        reduced_from = H.nstates
        H = control.ss(control.balred(H, order, method="truncate"))
    feedback = H if Fs is None else control.ss(control.series(Fs, H))
    # x_c = H x_d - H Fs x_m: one realization, H's states shared by both inputs
    if Fs is None:
        Kc = control.ss(H.A, np.hstack([H.B, -H.B]), H.C, np.hstack([H.D, -H.D]))
    else:
        Kc = _h_times_reference_minus_filter(H, Fs)
    names = controller_signal_names(m)
    Kc = balance(control.ss(Kc.A, Kc.B, Kc.C, Kc.D, inputs=names[0], outputs=names[1]))
    scaling = None
    if unit_dc_gain:
        Kc, scaling = _unit_dc(P, Kc, m)
    shaping_error = _shaping_error(P, pre)
    if shaping_error > 1e-6:
        raise NumericalError(f"G W differs from Gd R by {shaping_error:.2e} (relative): the "
                             "pre-compensator is inaccurate")
    loop = four_block(Gp, feedback)
    cl_poles = np.linalg.eigvals(loop.A)
    if np.max(cl_poles.real) >= 0:
        worst = cl_poles[np.argmax(cl_poles.real)]
        raise NumericalError(f"the final loop (G with H Fs) is unstable: pole at {worst:.4g} "
                             f"({abs(worst) / (2 * np.pi):.3g} Hz)"
                             + (f" after reduction to {order} states" if order else ""))
    plant_margin = ncf_margin(Gp, feedback)
    Kz = tustin(Kc, fs, prewarp_hz)
    Kz = control.ss(Kz, inputs=Kc.input_labels, outputs=Kc.output_labels)
    tustin_error = _tustin_error(Kc, Kz, fs, prewarp_hz)
    if tustin_error > 1e-8:
        raise NumericalError(f"the discrete controller departs from the bilinear map of the "
                             f"continuous one by {tustin_error:.1e} (relative): ill-conditioned "
                             "realization")
    loop_z = tracking_loop(delayed_discrete(P, delays, fs) if np.any(delays) else zoh(P, fs), Kz)
    rho = float(np.max(np.abs(loop_z.poles()))) if loop_z.nstates else 0.0
    if rho >= 1.0:
        raise NumericalError(f"the sampled loop at fs = {fs:g} Hz is unstable (spectral radius "
                             f"{rho:.6f}): raise fs or lower rolloff_hz / filter_cutoff_hz")
    settings = {"rolloff_hz": rolloff_hz, "rolloff_order": pre.rolloff_order,
                "filter_cutoff_hz": filter_cutoff_hz, "filter_order": filter_order if Fs else None,
                "filter_damping": filter_damping if Fs else None,
                "bandwidth_hz": bandwidth_hz, "prewarp_hz": prewarp_hz,
                "gamma_factor": res.gamma / res.gamma_min, "reduced_from": reduced_from,
                "discretization": "tustin",
                "reference_scaling": None if scaling is None else scaling.tolist(),
                "input_delay_s": delays.tolist() if np.any(delays) else None,
                "pade_order": pade_order, "pade_phase_error_deg": pade_error}
    settings = {k: v for k, v in settings.items() if v is not None}
    return LoopShapingDesign(plant=P, target=T, precompensator=pre, ncf=res, H=H, Fs=Fs,
                             controller=Kc, discrete=Kz, fs=fs, plant_margin=plant_margin,
                             discrete_spectral_radius=rho, shaping_error=shaping_error,
                             tustin_error=tustin_error, settings=settings)


#: Largest phase error (deg) of the Pade approximant of a delay up to 0.45 fs.
PADE_PHASE_TOLERANCE_DEG = 5.0


def _with_pade(P: control.StateSpace, delays: np.ndarray, fs: float):
    """``(P D_pade, order, worst phase error in deg)``: the plant with each input's delay as its
    lowest-order Pade approximant within :data:`PADE_PHASE_TOLERANCE_DEG` up to ``0.45 fs``."""
    if not np.any(delays):
        return P, None, None
    w = 2 * np.pi * np.linspace(0.0, 0.45 * fs, 400)
    blocks, worst, used = [], 0.0, 1
    for tau in delays:
        for n in range(1, 9):
            D = pade(float(tau), n)
            err = float(np.max(np.abs(np.degrees(np.angle(np.exp(1j * w * tau) * D(1j * w))))))
            if err <= PADE_PHASE_TOLERANCE_DEG:
                break
        blocks.append(control.ss(D))
        worst, used = max(worst, err), max(used, n)
    Dp = blocks[0]
    for b in blocks[1:]:
        Dp = control.append(Dp, b)
    return control.ss(control.series(Dp, P)), used, worst


def _unit_dc(P: control.StateSpace, Kc: control.StateSpace, m: int):
    """``Kc`` with its reference columns times ``T(0)^-1`` (``unit_dc_gain``), and that matrix."""
    T0 = np.atleast_2d(np.asarray(tracking_loop(P, Kc).dcgain(), dtype=float)).reshape(m, m)
    cond = np.linalg.cond(T0)
    if not np.all(np.isfinite(T0)) or cond > 1e6:
        raise NumericalError(f"the loop's DC gain is singular (condition {cond:.2g}): no unit-DC scaling")
    S = np.linalg.inv(T0)
    B = np.hstack([Kc.B[:, :m] @ S, Kc.B[:, m:]])
    D = np.hstack([Kc.D[:, :m] @ S, Kc.D[:, m:]])
    return control.ss(Kc.A, B, Kc.C, D, inputs=Kc.input_labels, outputs=Kc.output_labels), S


def _h_times_reference_minus_filter(H: control.StateSpace, Fs: control.StateSpace):
    """Realize ``[x_d; x_m] -> H (x_d - Fs x_m)`` with ``nH + nF`` states."""
    m = H.ninputs
    nf, nh = Fs.nstates, H.nstates
    # filter state xf: xf' = Af xf + Bf x_m, y_f = Cf xf + Df x_m; e = x_d - y_f
    A = np.block([[Fs.A, np.zeros((nf, nh))], [-H.B @ Fs.C, H.A]])
    B = np.block([[np.zeros((nf, m)), Fs.B], [H.B, -H.B @ Fs.D]])
    C = np.hstack([-H.D @ Fs.C, H.C])
    D = np.hstack([H.D, -H.D @ Fs.D])
    return control.ss(A, B, C, D)


def _tustin_error(Kc: control.StateSpace, Kz: control.StateSpace, fs: float, prewarp_hz) -> float:
    """``max |Kz(z) - Kc(s(z))| / max |Kc|`` with ``s(z)`` the (prewarped) bilinear map."""
    f = np.logspace(-1, math.log10(0.45 * fs), 40)
    z = np.exp(2j * np.pi * f / fs)
    c = 2.0 * fs if prewarp_hz is None else 2 * math.pi * prewarp_hz / math.tan(math.pi * prewarp_hz / fs)
    s = c * (z - 1) / (z + 1)
    Hc = _evaluate(Kc, s)
    Hz = _evaluate(Kz, z)
    return float(np.max(np.abs(Hz - Hc)) / max(np.max(np.abs(Hc)), 1e-300))


def _evaluate(S: control.StateSpace, x) -> np.ndarray:
    """``C (x I - A)^-1 B + D`` by a linear solve at each point (no inverse formed)."""
    n = S.nstates
    out = np.empty((len(x), S.noutputs, S.ninputs), dtype=complex)
    for k, xk in enumerate(x):
        out[k] = S.D if n == 0 else S.C @ np.linalg.solve(xk * np.eye(n) - S.A, S.B) + S.D
    return out
