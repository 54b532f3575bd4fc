"""The model every stage uses: a linear plant, its input delays, and the effects found in it.

A :class:`Model` is what a system file holds once read (``rths_design.io.read_system_file(..).model``):
the identified linear plant ``x_c -> x_m`` (a transfer function, or eq. (4.6) of a physical
actuator + specimen), the pure delay of each input (``input_delay``, MATLAB's ``InputDelay``),
the effects of its ``[effects]`` table (a diagnosis's findings, :data:`~rths_design.plants.EFFECTS`)
and the declared sensor noise. Every stage takes the same object, so the model a diagnosis fixed
is the model the design, the prediction and the simulation use:

- the **linear** part is exact everywhere: specimen changes and the linear factors of the effects
  (:meth:`Model.linear_plant`), and the delays (the file's ``input_delay`` plus a
  ``time_delay`` effect, :attr:`Model.delays`; exact in the sampled loop by the modified
  z-transform, :mod:`rths_design.delays`);
- the **nonlinear** effects (:attr:`Model.nonlinear`) run in the time domain in their forms
  (:mod:`rths_design.plants.effect_forms`); a linear stage takes them only linearized at a stated
  operating point (:meth:`Model.linearized`), and refuses them otherwise, naming them;
- ``sensor_noise`` is the declared noise floor of ``x_m`` (:attr:`Model.noise_rms`).

Effects belong to one-actuator models (the diagnosis is SISO); a MIMO model carries delays only.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control
import numpy as np

from ..delays import MAX_DELAY_S, DelayedZoh, as_delays, delay_response, delayed_zoh
from ..exceptions import InputError, ParameterError
from ..lti import equivalent_delay, frequency_response
from .effects import EFFECTS
from .physical_forms import PHYSICAL_EFFECTS, physical_matrices

__all__ = ["Model", "NONLINEAR_EFFECTS", "LINEAR_EFFECTS", "SENSOR_EFFECTS", "linear_parts"]

#: Effects that change the linear plant (specimen, valve, a second mode, linear factors, the sensor's
#: gain) or its delay.
LINEAR_EFFECTS = ("time_delay", "unmodeled_zero", "unmodeled_mode", "specimen_damping", "specimen_mass",
                  "second_mode", "valve_bandwidth", "sensor_gain")
#: Effects that only a time-domain run (or a stated linearization) can carry.
NONLINEAR_EFFECTS = ("stiffness_nonlinearity", "coulomb_friction", "deadband", "flow_saturation", "supply_pressure")
#: Effects on the recorded ``x_m`` that do not change the loop's dynamics: the time-domain forms
#: (:func:`~rths_design.plants.predict`, the tick loop) add them, the linear stages leave them out.
SENSOR_EFFECTS = ("sensor_offset",)


@dataclass(frozen=True)
class Model:
    """A base plant, its input delays and the effects added to it (module docstring).

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        The identified linear plant (continuous, ``x_c -> x_m``; SISO when it has effects).
    actuator : ActuatorModel or None
        The physical model behind ``G`` (needed by the specimen effects and the physical
        forms of friction and flow saturation).
    effects : dict
        Effect name of :data:`rths_design.plants.EFFECTS` -> tuple of its parameters in the
        registry's order and units (e.g. ``{"time_delay": (0.004,)}``, s); a scalar is
        taken as a one-parameter tuple. Checked on construction.
    noise_rms : float or None
        The sensor noise of ``x_m`` the model declares (in), if known.
    input_delay : float or sequence, optional
        Pure delay of each input (s), as a system file's ``input_delay`` states it.

    Raises
    ------
    InputError
        ``G`` is not continuous, or carries effects without being SISO.
    ParameterError
        An unknown effect, a wrong number of parameters, a physical effect (specimen mass or
        damping) without an ``actuator``, or a bad delay: each one, and their sum per input
        (:attr:`delays`), within ``[0, MAX_DELAY_S]`` (:data:`rths_design.delays.MAX_DELAY_S`).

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
    >>> Model(G, input_delay=0.002, effects={"time_delay": (0.001,)}).delays.tolist()   # both add up
    [0.003]
    >>> Model(G, effects={"time_delay": (1e-3, 2e-3)})
    Traceback (most recent call last):
    ...
    rths_design.exceptions.ParameterError: effects: time_delay takes 1 parameter(s) ('tau_s',)
    """

    G: control.LTI
    actuator: object = None
    effects: dict = None
    noise_rms: float | None = None
    input_delay: tuple | None = None

    def __post_init__(self):
        G = self.G
        if not isinstance(G, (control.TransferFunction, control.StateSpace)) or G.dt not in (0, None):
            raise InputError("a model needs a continuous plant x_c -> x_m (a TransferFunction or StateSpace)")
        eff = dict(self.effects or {})
        if eff and (G.ninputs != 1 or G.noutputs != 1):
            raise InputError(f"effects belong to one-actuator models; this plant is {G.noutputs}x{G.ninputs}")
        if eff:
            G = control.tf(G)
        object.__setattr__(self, "G", G)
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
        object.__setattr__(self, "input_delay", tuple(as_delays(self.input_delay, G.ninputs).tolist()))
        total = float(np.max(self.delays))
        if total > MAX_DELAY_S:
            raise ParameterError("input_delay", f"the model's delays add up to {total:g} s (input_delay, [effects] "
                                                f"time_delay, [nonlinear] input_delay): at most {MAX_DELAY_S:g} s")

    @property
    def ninputs(self) -> int:
        """Inputs (actuator commands) of the plant."""
        return self.G.ninputs

    @property
    def noutputs(self) -> int:
        """Outputs (measured displacements) of the plant."""
        return self.G.noutputs

    @property
    def physical(self) -> bool:
        """Whether the model is a physical actuator model (its effects take physical forms)."""
        return self.actuator is not None

    @property
    def physics_changed(self) -> bool:
        """Whether a physical model carries effects that change its physics (:data:`PHYSICAL_EFFECTS`:
        its linear plant is then :func:`~rths_design.plants.physical_forms.physical_matrices`, the
        sensor gain included, not the transfer function it was read with)."""
        return self.actuator is not None and any(n in self.effects for n in PHYSICAL_EFFECTS)

    @property
    def delays(self) -> np.ndarray:
        """The delay of each input (s): ``input_delay``, plus a ``time_delay`` effect, plus a physical
        model's ``[nonlinear] input_delay``."""
        d = np.asarray(self.input_delay) + self.effects.get("time_delay", (0.0,))[0]
        if self.actuator is not None:
            d = d + self.actuator.nonlinear.input_delay
        return d

    @property
    def nonlinear(self) -> tuple:
        """The nonlinear effects the model carries, with a physical model's ``[nonlinear]`` options
        as the effects they are (``coulomb_force``: ``coulomb_friction``; ``spool_limit``:
        ``flow_saturation``; ``supply_pressure`` itself). None: the model is linear with delays."""
        names = [n for n in NONLINEAR_EFFECTS if n in self.effects]
        if self.actuator is not None:
            o = self.actuator.nonlinear
            if o.coulomb_force and "coulomb_friction" not in names:
                names.append("coulomb_friction")
            if o.spool_limit is not None and "flow_saturation" not in names:
                names.append("flow_saturation")
            if o.supply_pressure is not None and "supply_pressure" not in names:
                names.append("supply_pressure")
        return tuple(names)

    def physical_options(self):
        """The physical model's :class:`~rths_design.plants.NonlinearOptions` with the effects that
        are physical options merged in: the delays as ``input_delay``, a friction force added to
        ``coulomb_force``, a spool limit as the tighter ``spool_limit``, a supply pressure as the
        lower ``supply_pressure`` (what the nonlinear actuator model runs).

        Returns
        -------
        NonlinearOptions

        Raises
        ------
        InputError
            Not a physical model, or effects that the physical model cannot carry (named).
        """
        if self.actuator is None:
            raise InputError("physical options belong to a physical model ([actuator], [specimen])")
        e = self.effects
        other = [n for n in ("unmodeled_zero", "unmodeled_mode", "deadband") if n in e]
        if other:
            raise InputError(f"the nonlinear actuator model cannot carry the effect{'s' if len(other) > 1 else ''} "
                             f"{', '.join(other)} of this model (they are transfer-function forms)")
        o = self.actuator.nonlinear
        spool, ps = o.spool_limit, o.supply_pressure
        if "flow_saturation" in e and math.isfinite(e["flow_saturation"][0]):
            spool = e["flow_saturation"][0] if spool is None else min(spool, e["flow_saturation"][0])
        if "supply_pressure" in e and math.isfinite(e["supply_pressure"][0]):
            ps = e["supply_pressure"][0] if ps is None else min(ps, e["supply_pressure"][0])
        return dataclasses.replace(o, input_delay=float(self.delays[0]),  # every delay of the model
                                   coulomb_force=o.coulomb_force + e.get("coulomb_friction", (0.0,))[0],
                                   spool_limit=spool, supply_pressure=ps)

    def describe(self) -> list:
        """Lines saying what the model holds beyond its linear plant: delays, effects, noise."""
        out = []
        if np.any(self.delays):
            src = []
            if any(self.input_delay):
                src.append("input_delay")
            if "time_delay" in self.effects:
                src.append("[effects] time_delay")
            if self.actuator is not None and self.actuator.nonlinear.input_delay:
                src.append("[nonlinear] input_delay")
            out.append("input delay " + ", ".join(f"{1e3 * d:.4g} ms" for d in self.delays) + f" ({' + '.join(src)})")
        lin = [n for n in LINEAR_EFFECTS if n in self.effects and n != "time_delay"]
        if lin:
            out.append("linear effects (in every stage): " + ", ".join(
                f"{n} {self.effects[n]}" for n in lin))
        if self.nonlinear:
            out.append("nonlinear effects (time domain; a linear stage linearizes them at a stated operating "
                       "point or refuses them): " + ", ".join(self.nonlinear))
        if "sensor_offset" in self.effects:
            o, d = self.effects["sensor_offset"]
            out.append(f"sensor offset {o:.4g} in and drift {d:.4g} in/s of the recorded x_m (time-domain stages; "
                       "the linear stages leave them out: they do not change the loop's dynamics)")
        if self.noise_rms is not None:
            out.append(f"sensor noise {self.noise_rms:.3g} in RMS (declared)")
        return out

    def with_effect(self, name: str, params) -> "Model":
        """A new model with effect ``name`` added (or replaced) at ``params``."""
        return dataclasses.replace(self, effects={**self.effects, name: tuple(params)})

    def linear_plant(self) -> control.LTI:
        """``G`` with the physical changes (specimen, valve, second mode:
        :func:`~rths_design.plants.physical_forms.physical_matrices`), the linear factors of the
        effects and the sensor's gain (no delay)."""
        e = self.effects
        G = self.G
        if self.physics_changed:
            A, B, C = physical_matrices(self.actuator, e)             # the sensor gain is in C
            G = control.tf(control.ss(A, B[:, :1], C[None, :], 0.0))
            G = control.tf(G.num[0][0], G.den[0][0])
        elif "sensor_gain" in e:
            G = G * (1.0 + e["sensor_gain"][0])
        if "unmodeled_zero" in e:
            wz, wp = (2 * math.pi * f for f in e["unmodeled_zero"])
            G = G * control.tf([1.0 / wz, 1.0], [1.0 / wp, 1.0])
        if "unmodeled_mode" in e:
            f, zn, zd = e["unmodeled_mode"]
            w = 2 * math.pi * f
            G = G * control.tf([1.0, 2 * zn * w, w * w], [1.0, 2 * zd * w, w * w])
        return G

    def frequency_response(self, f_hz) -> np.ndarray:
        """``G(j 2 pi f)`` with the linear effects and the delays, shape ``(p, m, len(f))``.

        Parameters
        ----------
        f_hz : array_like
            Frequencies (Hz).

        Returns
        -------
        ndarray
            Complex; the nonlinear effects are not in it (:meth:`linearized`).
        """
        H = frequency_response(self.linear_plant(), f_hz)
        return H * delay_response(f_hz, self.delays)[None, :, :]

    def equivalent_delay(self, band_hz=(1.0, 10.0)) -> float:
        """Equivalent delay (s) of a one-actuator model over a band: the linear plant's phase slope
        (:func:`rths_design.lti.equivalent_delay`) plus its pure delay (exactly additive).

        Parameters
        ----------
        band_hz : (lo, hi)
            Band (Hz).

        Returns
        -------
        float
        """
        if self.G.ninputs != 1 or self.G.noutputs != 1:
            raise InputError("an equivalent delay is for one-actuator models")
        return equivalent_delay(self.linear_plant(), band_hz) + float(self.delays[0])

    def discrete(self, fs: float) -> tuple[DelayedZoh, np.ndarray]:
        """The linear plant with its delays behind a zero-order hold at ``fs``, exactly.

        Parameters
        ----------
        fs : float
            Sample rate (Hz).

        Returns
        -------
        DelayedZoh, ndarray
            The augmented discrete plant (:func:`rths_design.delays.delayed_zoh`) and the output
            matrix on its state.
        """
        S = control.ss(self.linear_plant())
        if np.any(S.D != 0):
            raise InputError("the plant must be strictly proper (an actuator has no direct feedthrough)")
        dz = delayed_zoh(S.A, S.B, self.delays, fs)
        return dz, dz.output(S.C)

    def linearized(self, amplitude: float | None = None, frequency_hz: float | None = None) -> tuple:
        """The model with its nonlinear effects replaced by their describing-function equivalents.

        **Decision** (the operating point is the user's, stated in every result): a sinusoid of
        ``amplitude`` (in, of ``x_m`` and of the servo error alike) at ``frequency_hz``:

        - ``stiffness_nonlinearity`` (the command loses ``kappa x_m^3``): the cubic's describing
          function ``3/4 kappa A^2`` as a linear feedback of ``x_m``; on a physical model (the
          spring ``k x (1 + kappa x^2)``) the specimen stiffness ``k (1 + 3/4 kappa A^2)``;
        - ``deadband`` (width ``b`` of the servo error): the deadband's describing function
          ``N(A) = 1 - (2/pi)(asin(b/A) + (b/A) sqrt(1 - (b/A)^2))``, so
          ``x_c,eff = N x_c + (1 - N) x_m``;
        - ``coulomb_friction``: the relay's describing function as viscous damping at the
          operating frequency, ``4 delta / (pi A w)`` of command per in/s on a transfer
          function, ``4 F_c / (pi A w)`` lb-s/in of specimen damping on a physical model;
        - ``flow_saturation``: exact when the operating velocity ``A w`` stays below the slew
          limit (transfer function) or the spool amplitude below its stroke (physical model):
          it is then inactive; otherwise refused (the loop saturates: simulate it).

        Parameters
        ----------
        amplitude : float, optional
            Operating amplitude (in).
        frequency_hz : float, optional
            Operating frequency (Hz); friction and flow saturation need it.

        Returns
        -------
        Model, str
            The linear model (delays and linear effects kept) and the statement of what was
            linearized, or ``""`` when there was nothing to linearize.

        Raises
        ------
        InputError
            A nonlinear effect without the operating point it needs, or a saturation active
            at it (the message names the effect).

        Examples
        --------
        >>> import control
        >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
        >>> m = Model(G, effects={"deadband": (0.001,)})
        >>> lin, said = m.linearized(amplitude=0.1)
        >>> round(float(lin.linear_plant().dcgain()), 4), said
        (0.9159, 'deadband linearized at 0.1 in (describing function N = 0.9873)')
        >>> m.linearized()
        Traceback (most recent call last):
        ...
        rths_design.exceptions.InputError: the nonlinear effect deadband needs an operating amplitude to be linearized (or a time-domain run)
        """
        nl = self.nonlinear
        if not nl:
            return self, ""
        if nl == ("supply_pressure",):
            return self, "supply_pressure: eq. (4.6) is the flow law linearized at zero load pressure"
        if amplitude is None or not (math.isfinite(amplitude) and amplitude > 0):
            raise InputError(f"the nonlinear effect{'s' if len(nl) > 1 else ''} {', '.join(nl)} "
                             f"need{'' if len(nl) > 1 else 's'} an operating amplitude to be linearized "
                             "(or a time-domain run)")
        A = float(amplitude)
        w = None if frequency_hz is None else 2 * math.pi * float(frequency_hz)
        for name in ("coulomb_friction", "flow_saturation"):
            if name in nl and (w is None or not w > 0):
                raise InputError(f"the nonlinear effect {name} needs an operating frequency to be linearized "
                                 "(or a time-domain run)")
        said = []
        linear = {k: v for k, v in self.effects.items() if k not in nl}
        opts = self.actuator.nonlinear if self.physical else None
        force = (self.effects.get("coulomb_friction", (0.0,))[0] + opts.coulomb_force) if self.physical else 0.0
        if self.physical and force:                           # friction force -> specimen damping
            c_eq = 4.0 * force / (math.pi * A * w)
            linear["specimen_damping"] = (linear.get("specimen_damping", (0.0,))[0] + c_eq,)
            said.append(f"coulomb_friction linearized at {A:g} in, {frequency_hz:g} Hz ({c_eq:.4g} lb-s/in of damping)")
        actuator = self.actuator
        if self.physical and "stiffness_nonlinearity" in nl:   # the spring k x (1 + kappa x^2) -> k (1 + 3/4 kappa A^2)
            kap = self.effects["stiffness_nonlinearity"][0]
            actuator = actuator.with_parameters(k=actuator.k * (1.0 + 0.75 * kap * A * A))
            linear.setdefault("specimen_damping", (0.0,))      # a physical effect: the linear plant of the new spring
            said.append(f"stiffness_nonlinearity linearized at {A:g} in (specimen stiffness {actuator.k:.4g} lb/in)")
        G = dataclasses.replace(self, actuator=actuator, effects=linear).linear_plant()
        for name in nl:
            if name == "supply_pressure":
                said.append("supply_pressure: eq. (4.6) is the flow law linearized at zero load pressure")
                continue
            if name == "flow_saturation":
                limits = [x for x in (self.effects.get("flow_saturation", (None,))[0],
                                      opts.spool_limit if opts is not None else None) if x is not None]
                self._flow_inactive(min(limits), A, w)
                said.append(f"{name} inactive at {A:g} in, {frequency_hz:g} Hz")
                continue
            p = self.effects.get(name, (0.0,))[0]
            if name == "stiffness_nonlinearity" and not self.physical:
                k_eq = 0.75 * p * A * A
                G = control.feedback(G, control.tf([k_eq], [1.0]))
                said.append(f"{name} linearized at {A:g} in (stiffness {k_eq:.4g} of command per in)")
            elif name == "deadband":
                r = min(p / A, 1.0)
                N = 1.0 - (2.0 / math.pi) * (math.asin(r) + r * math.sqrt(1.0 - r * r))
                if N <= 0:
                    raise InputError(f"the deadband {p:g} in swallows the operating amplitude {A:g} in")
                G = control.tf([N], [1.0]) * control.feedback(G, control.tf([1.0 - N], [1.0]), sign=1)
                said.append(f"deadband linearized at {A:g} in (describing function N = {N:.4f})")
            elif name == "coulomb_friction" and not self.physical:
                c_eq = 4.0 * p / (math.pi * A * w)
                G = control.feedback(G, control.tf([c_eq, 0.0], [1.0]))
                said.append(f"{name} linearized at {A:g} in, {frequency_hz:g} Hz ({c_eq:.4g} in per in/s)")
        return Model(control.tf(G), None, {}, self.noise_rms, tuple(self.delays)), "; ".join(said)

    def _flow_inactive(self, limit: float, A: float, w: float) -> None:
        if self.physical:
            a = self.actuator
            Sv = control.ss(a.state_space())
            xv = abs(complex(control.ss(Sv.A, Sv.B, np.eye(Sv.nstates)[:1], 0)(1j * w)))
            xm = abs(complex(control.ss(Sv)(1j * w)))
            amp = A * xv / xm                               # spool amplitude when x_m has amplitude A
            if amp > limit:
                raise InputError(f"flow_saturation is active at the operating point (spool {amp:.3g} mA "
                                 f"against a stroke of {limit:g} mA): simulate it")
        elif A * w > limit:
            raise InputError(f"flow_saturation is active at the operating point (velocity {A * w:.3g} in/s "
                             f"against {limit:g} in/s): simulate it")


def linear_parts(plant) -> tuple[control.StateSpace, np.ndarray]:
    """``(continuous state space, delays per input)`` of a plant for a linear stage.

    Parameters
    ----------
    plant : control.LTI or Model
        An LTI plant (no delay), or a :class:`Model`: its linear plant (linear effects
        included) and its delays. A model with nonlinear effects is refused, naming them:
        linearize it first (:meth:`Model.linearized`) or run it in the time domain.

    Returns
    -------
    control.StateSpace, ndarray

    Raises
    ------
    InputError
        A model with nonlinear effects, or something that is not a plant.

    Examples
    --------
    >>> import control
    >>> S, d = linear_parts(Model(control.tf([1.0], [1.0, 1.0]), input_delay=0.002))
    >>> S.nstates, d.tolist()
    (1, [0.002])
    """
    if isinstance(plant, Model):
        if plant.nonlinear and plant.nonlinear != ("supply_pressure",):
            raise InputError(f"the model's nonlinear effect{'s' if len(plant.nonlinear) > 1 else ''} "
                             f"{', '.join(n for n in plant.nonlinear if n != 'supply_pressure')} cannot enter a "
                             "linear stage as they are: linearize them at an operating point (--amplitude, "
                             "--frequency) or run the time-domain simulation")
        return control.ss(plant.linear_plant()), plant.delays
    if not isinstance(plant, (control.TransferFunction, control.StateSpace)):
        raise InputError(f"expected a plant (control.TransferFunction, StateSpace or a Model), "
                         f"not {type(plant).__name__}")
    S = control.ss(plant)
    return S, np.zeros(S.ninputs)
