"""The plant of the tick loop, stepped one tick at a time: linear (with exact delays), with the
nonlinear command path of a transfer-function model, or the physical actuator model.

:func:`tick_plant` picks the form from what the loop is given:

- an LTI plant, or a :class:`~rths_design.plants.Model` without nonlinear effects: the plant
  behind the hold with its input delays exactly (:func:`rths_design.delays.delayed_zoh`);
- a transfer-function :class:`~rths_design.plants.Model` with nonlinear effects: its command path
  (:func:`rths_design.plants.command_path`, the same compiled form :func:`rths_design.plants.predict`
  uses) on the delayed command, then the linear plant (**decision**, as in ``predict``: a fraction
  of a tick of delay by linear interpolation between whole-sample shifts);
- an :class:`~rths_design.plants.ActuatorModel`, or a physical :class:`~rths_design.plants.Model`:
  the nonlinear actuator model (:class:`~rths_design.plants.NonlinearActuator`) with the model's
  effects as its options (:meth:`~rths_design.plants.Model.physical_options`) and specimen.

Every form reports ``x_m`` and its first two derivatives at ``kT-`` (the physical model: ``x_m``,
its velocity and the piston force, which is what its load cell reads).
"""

from __future__ import annotations

import math

import control
import numpy as np

from ..delays import delayed_zoh, split_delay
from ..exceptions import InputError, ParameterError
from ..plants.actuator import ActuatorModel
from ..plants.actuator_nonlinear import NonlinearActuator
from ..plants.effect_forms import command_path
from ..plants.model import Model, linear_parts
from ..plants.physical_forms import physical_actuator

__all__ = ["tick_plant", "LinearTickPlant", "PhysicalTickPlant"]


class LinearTickPlant:
    """A linear plant behind the hold, with its delays; optionally a SISO nonlinear command path.

    Parameters
    ----------
    S : control.StateSpace
        Continuous, strictly proper, ``n x n``.
    delays : ndarray
        Input delays (s).
    fs : float
        Loop rate (Hz).
    path : dict, optional
        ``kappa, delta, band, dumax`` of :func:`~rths_design.plants.command_path` (SISO).
    offset : (float, float), optional
        A ``sensor_offset`` effect: offset (in) and drift (in/s) added to the measured ``x_m``
        (SISO), the drift's clock starting at the first tick.

    Examples
    --------
    >>> p = LinearTickPlant(control.ss(control.tf([100.0], [1.0, 100.0])), np.array([0.0]), 1000.0)
    >>> p.step(np.array([1.0])); round(float(p.measure()[0][0]), 6)
    0.095163
    """

    physical = False

    def __init__(self, S, delays, fs: float, path: dict | None = None, offset=(0.0, 0.0)):
        self.n = S.ninputs
        self.path = path
        self.offset, self.T = (float(offset[0]), float(offset[1])), 1.0 / fs
        if path is not None:                      # the delay goes on the command, before the path
            self.i, self.phi = split_delay(float(delays[0]), fs)
            delays = np.zeros_like(delays)
        dz = delayed_zoh(S.A, S.B, delays, fs)
        self.Ad, self.Bd = dz.Ad, dz.Bd
        self.C = dz.output(S.C)
        self.CA = dz.output(S.C @ S.A) + S.C @ S.B @ dz.H
        self.CAA = dz.output(S.C @ S.A @ S.A) + S.C @ S.A @ S.B @ dz.H
        self.reset()

    def reset(self) -> None:
        self.s = np.zeros(self.Ad.shape[0])
        self.history = [0.0] * ((self.i + 2) if self.path is not None else 0)
        self.xm_prev = self.u_prev = 0.0
        self.k = 0

    def measure(self):
        """``(x_m, x_m', x_m'')`` at ``kT-``, each ``(n,)``."""
        o, d = self.offset
        if o or d:
            return self.C @ self.s + (o + d * self.k * self.T), self.CA @ self.s + d, self.CAA @ self.s
        return self.C @ self.s, self.CA @ self.s, self.CAA @ self.s

    def step(self, u) -> None:
        """Advance one tick with the command ``u`` held."""
        if self.path is not None:
            h = self.history
            h.insert(0, float(u[0]))
            h.pop()
            c = (1 - self.phi) * h[self.i] + self.phi * h[self.i + 1] if self.phi else h[self.i]
            xm = float(self.C[0] @ self.s)
            c = command_path(c, xm, self.xm_prev, self.u_prev, self.path["kappa"], self.path["delta"],
                             self.path["band"], self.path["dumax"])
            self.xm_prev, self.u_prev = xm, c
            u = np.array([c])
        self.s = self.Ad @ self.s + self.Bd @ u
        self.k += 1


class PhysicalTickPlant:
    """The nonlinear actuator model in the tick loop (one actuator; its load cell's force).

    Parameters
    ----------
    model : ActuatorModel
        With its nonlinear options.
    fs : float
        Loop rate (Hz).
    gain : float
        A ``sensor_gain`` effect: the recorded ``x_m`` is ``1 + gain`` times the piston's.
    offset : (float, float)
        A ``sensor_offset`` effect: offset (in) and drift (in/s) of the recorded ``x_m``.

    Examples
    --------
    >>> from rths_design.plants import TABLE_4_1
    >>> p = PhysicalTickPlant(TABLE_4_1, 1024.0)
    >>> p.step(np.array([0.1])); p.measure()[0].shape
    (1,)
    """

    physical = True
    n = 1

    def __init__(self, model: ActuatorModel, fs: float, gain: float = 0.0, offset=(0.0, 0.0)):
        self.act = NonlinearActuator(model, 1.0 / fs)
        self.gain, self.offset, self.T = float(gain), (float(offset[0]), float(offset[1])), 1.0 / fs
        self.k = 0

    def reset(self) -> None:
        self.act.reset()
        self.k = 0

    def measure(self):
        """``(x_m, x_m', piston force)``, each ``(1,)``: the recorded ``x_m`` (its sensor's gain,
        offset and drift) and the load cell's force."""
        g, (o, d) = 1.0 + self.gain, self.offset
        return (np.array([g * self.act.x_m + o + d * self.k * self.T]), np.array([g * self.act.state[3] + d]),
                np.array([self.act.force]))

    def step(self, u) -> None:
        self.act.step(float(u[0]))
        self.k += 1


def tick_plant(plant, n: int, fs: float):
    """The tick-loop form of ``plant`` (module docstring) for ``n`` actuators.

    Parameters
    ----------
    plant : control.LTI, Model or ActuatorModel
        What the loop drives.
    n : int
        Actuators of the loop.
    fs : float
        Loop rate (Hz).

    Returns
    -------
    LinearTickPlant or PhysicalTickPlant

    Raises
    ------
    ParameterError, InputError
        A plant of the wrong size or not strictly proper, or effects the form cannot carry.

    Examples
    --------
    >>> import control
    >>> from rths_design.plants import Model
    >>> m = Model(control.tf([100.0], [1.0, 100.0]), effects={"deadband": (0.01,)})
    >>> type(tick_plant(m, 1, 1024.0)).__name__
    'LinearTickPlant'
    """
    if isinstance(plant, ActuatorModel) or (isinstance(plant, Model) and plant.physical):
        if n != 1:
            raise ParameterError("plant", "a physical actuator model drives one degree of freedom")
        if isinstance(plant, Model):
            e = plant.effects
            if "second_mode" in e:
                raise InputError("the tick loop's nonlinear actuator model has one specimen degree of freedom, "
                                 "so it cannot carry a second_mode: simulate the model's linear plant as a "
                                 "transfer function (Model.linear_plant())")
            if "stiffness_nonlinearity" in e:
                raise InputError("the nonlinear actuator model of the tick loop has no cubic spring: the model's "
                                 "stiffness_nonlinearity enters the time domain through predict only (or linearize "
                                 "it: --amplitude)")
            model = physical_actuator(plant.actuator, e).with_parameters(nonlinear=plant.physical_options())
            return PhysicalTickPlant(model, fs, e.get("sensor_gain", (0.0,))[0], e.get("sensor_offset", (0.0, 0.0)))
        return PhysicalTickPlant(plant, fs)
    path = None
    if isinstance(plant, Model) and plant.nonlinear:
        e = plant.effects
        path = {"kappa": e.get("stiffness_nonlinearity", (0.0,))[0], "delta": e.get("coulomb_friction", (0.0,))[0],
                "band": e.get("deadband", (0.0,))[0], "dumax": e.get("flow_saturation", (math.inf,))[0] / fs}
        S, delays = control.ss(plant.linear_plant()), plant.delays
    else:
        S, delays = linear_parts(plant)
    if np.any(S.D != 0) or (S.ninputs, S.noutputs) != (n, n):
        raise ParameterError("plant", f"must be strictly proper and {n} x {n} (one per actuated DOF)")
    if path is not None and n != 1:
        raise InputError("nonlinear effects belong to one-actuator models")
    offset = plant.effects.get("sensor_offset", (0.0, 0.0)) if isinstance(plant, Model) else (0.0, 0.0)
    return LinearTickPlant(S, delays, fs, path, offset)
