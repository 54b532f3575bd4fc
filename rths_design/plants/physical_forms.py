"""The physical model with its effects: eq. (4.6)'s states, the specimen, the valve, a second mode.

A physical :class:`~rths_design.plants.Model` (an ``[actuator]`` and ``[specimen]``) carries the
effects that change its physics as changes of the physics, not as factors on a transfer
function:

- ``specimen_mass`` / ``specimen_damping`` add ``dm`` / ``dc`` to Table 4.1's ``m`` / ``c``;
- ``valve_bandwidth`` scales the servo-valve's time constant ``tau_v`` (a scale above 1 is a
  slower valve: a worn valve, a lower supply to the pilot stage, a warm oil);
- ``second_mode`` attaches a mass ``m_2`` to the piston through a spring and a damper, tuned to
  ``f`` Hz with damping ratio ``zeta`` on the piston held still (``k_2 = m_2 (2 pi f)^2``,
  ``c_2 = 2 zeta m_2 2 pi f``): a specimen with a second degree of freedom, a reaction frame, a
  loose fixture;
- ``sensor_gain`` scales the recorded ``x_m`` by ``1 + g`` (a calibration error of the DAQ
  channel; **decision**, as on the virtual rig: the inner loop feeds back its own calibrated LVDT,
  so the closed loop is unchanged and the records show a gain of ``x_m / x_c``).

:func:`physical_matrices` writes the result as one state space with the inputs the nonlinear
forms need (a force on the piston, a flow into the chambers), so the linear response, the
friction force, the spool stroke and the square-root flow law of
:mod:`rths_design.plants.effect_forms` all act on the same states.
"""

from __future__ import annotations

import math

import numpy as np

from .actuator import ActuatorModel

__all__ = ["PHYSICAL_EFFECTS", "physical_actuator", "physical_matrices", "second_mode_coefficients"]

#: The effects that change a physical model's physics (its linear plant is then
#: :func:`physical_matrices`, not the transfer function it was read with).
PHYSICAL_EFFECTS = ("specimen_mass", "specimen_damping", "valve_bandwidth", "second_mode")


def physical_actuator(actuator: ActuatorModel, effects: dict) -> ActuatorModel:
    """The actuator and specimen with the specimen and valve effects applied.

    Parameters
    ----------
    actuator : ActuatorModel
    effects : dict
        A model's effects (only ``specimen_mass``, ``specimen_damping`` and
        ``valve_bandwidth`` act here).

    Returns
    -------
    ActuatorModel

    Examples
    --------
    >>> from rths_design.plants import TABLE_4_1
    >>> a = physical_actuator(TABLE_4_1, {"valve_bandwidth": (2.0,), "specimen_mass": (0.01,)})
    >>> round(a.tau_v / TABLE_4_1.tau_v, 6), round(a.m, 6)
    (2.0, 0.07)
    """
    e = effects
    if not any(n in e for n in ("specimen_mass", "specimen_damping", "valve_bandwidth")):
        return actuator
    return actuator.with_parameters(m=actuator.m + e.get("specimen_mass", (0.0,))[0],
                                    c=actuator.c + e.get("specimen_damping", (0.0,))[0],
                                    tau_v=actuator.tau_v * e.get("valve_bandwidth", (1.0,))[0])


def second_mode_coefficients(params) -> tuple[float, float, float]:
    """``(m_2, k_2, c_2)`` (lb-s^2/in, lb/in, lb-s/in) of a ``second_mode`` effect ``(f_hz, m_2, zeta)``.

    Examples
    --------
    >>> m2, k2, c2 = second_mode_coefficients((50.0, 0.004, 0.05))
    >>> round(k2, 2), round(c2, 4)
    (394.78, 0.1257)
    """
    f, m2, zeta = (float(v) for v in params)
    w = 2 * math.pi * f
    return m2, m2 * w * w, 2 * zeta * m2 * w


def physical_matrices(actuator: ActuatorModel, effects: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C)`` of the physical model with its effects (module docstring).

    States ``[x_v, p_L, x, v]`` (mA, psi, in, in/s), plus ``[x_2, v_2]`` of an attached mass
    when the model has a ``second_mode`` with ``m_2 > 0``. Inputs (columns of ``B``): the
    command ``x_c`` (in), a force on the piston (lbf), a flow into the chambers (in^3/s).
    ``C`` (a row) is the recorded ``x_m``, with the sensor's gain error.

    Parameters
    ----------
    actuator : ActuatorModel
    effects : dict

    Returns
    -------
    A : ndarray, (n, n)
    B : ndarray, (n, 3)
    C : ndarray, (n,)

    Examples
    --------
    >>> from rths_design.plants import TABLE_4_1
    >>> A, B, C = physical_matrices(TABLE_4_1, {"second_mode": (60.0, 0.005, 0.05), "sensor_gain": (0.02,)})
    >>> A.shape, B.shape, C.tolist()
    ((6, 6), (6, 3), [0.0, 0.0, 1.02, 0.0, 0.0, 0.0])
    """
    a = physical_actuator(actuator, effects)
    S = a.state_space()
    m2, k2, c2 = second_mode_coefficients(effects["second_mode"]) if "second_mode" in effects else (0.0, 0.0, 0.0)
    n = 6 if m2 > 0 else 4
    A = np.zeros((n, n))
    A[:4, :4] = np.asarray(S.A, dtype=float)
    B = np.zeros((n, 3))
    B[:4, 0] = np.asarray(S.B, dtype=float)[:, 0]
    B[3, 1] = 1.0 / a.m
    B[1, 2] = 1.0 / a.compliance
    if n == 6:          # m v' = ... - k_2 (x - x_2) - c_2 (v - v_2);  m_2 v_2' = k_2 (x - x_2) + c_2 (v - v_2)
        A[3, 2] -= k2 / a.m
        A[3, 3] -= c2 / a.m
        A[3, 4] += k2 / a.m
        A[3, 5] += c2 / a.m
        A[4, 5] = 1.0
        A[5, 2], A[5, 3], A[5, 4], A[5, 5] = k2 / m2, c2 / m2, -k2 / m2, -c2 / m2
    C = np.zeros(n)
    C[2] = 1.0 + effects.get("sensor_gain", (0.0,))[0]
    return A, B, C
