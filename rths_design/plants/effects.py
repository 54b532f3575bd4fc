"""The registry of model effects: what a system file's ``[effects]`` table may hold.

An effect is a small parameterized augmentation of a plant model (a delay,
friction, a missing zero or mode, a specimen change, ...). This module names
them, with their parameters, units, bounds and nominal values, so that the
file readers (docs/interfaces.md section 1b) and every stage that applies a
model's effects agree on one list. Their forms (how each changes the
predicted ``x_m``) and how each is fitted are in :mod:`rths_design.plants.effect_forms`
(the physical ones: :mod:`rths_design.plants.physical_forms`).

What records each effect needs to be identified (where its signature lives; the diagnosis
names an effect only where every record that carries the gap agrees):

- ``time_delay``, ``unmodeled_zero``, ``unmodeled_mode``: broadband records reaching the band of
  the phase or magnitude change (a white noise to 30 Hz or more, or a chirp);
- ``coulomb_friction``, ``deadband``: two or more amplitudes, the smallest near the friction's
  or band's own size (their share of the response falls with amplitude);
- ``flow_saturation``: a record whose velocity (spool current) reaches the limit (the largest
  amplitude, high frequencies); ``stiffness_nonlinearity``: a large amplitude (cubic);
- ``specimen_mass``, ``specimen_damping`` (physical): the band around the closed loop's
  resonances (20-60 Hz for Table 4.1);
- ``supply_pressure`` (physical, square-root flow law): a load pressure that is a fair part of
  ``P_s`` (large amplitudes, near the loop's resonance); at small amplitude it is invisible;
- ``second_mode`` (physical: a mass on a spring and damper attached to the piston): the band
  around its frequency;
- ``valve_bandwidth`` (physical, ``tau_v`` scaled): the band above the loop's first resonance
  (its phase);
- ``sensor_gain``: any record (a gain of ``x_m / x_c`` at every frequency, the DC gain
  included), but only apart from an identified-in-the-loop model error of the same gain: its
  signature is a ratio flat in frequency and amplitude;
- ``sensor_offset`` (offset and drift of the recorded ``x_m``): records long enough to see the
  drift, starting from rest (the offset is present before the command starts);
- ``sensor_noise``: the band where the plant passes nothing (0.3-0.45 ``fs``).

**Decision**: ``supply_pressure``, ``second_mode`` and ``valve_bandwidth`` exist on physical models
only. A transfer-function model is the closed loop ``x_c -> x_m`` identified as a whole; the load
pressure, the piston's impedance and the valve's pole are inside a loop it does not open, so
these effects have no place to act on it. On such a model their signatures are what the
transfer-function effects carry: a second mode is an ``unmodeled_mode``, a changed valve an
``unmodeled_zero`` or ``unmodeled_mode``; a low supply pressure, an amplitude- and
load-dependent gain, has no transfer-function form and ends ``unexplained``. ``sensor_gain`` and
``sensor_offset`` act on the recorded channel and have the same form on both kinds of model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Effect", "EFFECTS", "NESTS", "PHYSICAL_FRICTION", "PHYSICAL_FLOW", "effect_spec"]


@dataclass(frozen=True)
class Effect:
    """A candidate effect: parameter names, bounds, nominal values and how it is fitted.

    ``boundary`` marks effects whose parameters must be >= 0 with the nominal model at 0
    (the likelihood-ratio test then has the chi-bar-square null: half its mass at zero).

    Parameters
    ----------
    name : str
        The effect's key in a system file's ``[effects]`` table (``"time_delay"``).
    params : tuple of str
        Names of its parameters, in order (the keys of ``[effects.<name>]``).
    lower, upper : tuple of float
        Bounds of each parameter; a file value outside them is refused, and the
        fit searches within them.
    nominal : tuple of float
        The value of each parameter at which the effect vanishes (``inf`` for a
        saturation that never bites).
    units : tuple of str
        Unit of each parameter (``"s"``, ``"in"``, ``"Hz"``, ``"lbf"``; ``"-"``
        for a ratio).
    log : tuple of bool
        Whether each parameter is searched in ``log10`` (positive scale
        parameters spanning decades, such as frequencies).
    boundary : bool
        Whether the nominal model sits on the boundary of the parameter range
        (see above).
    physical : bool
        Whether the effect needs a physical model (``[actuator]``,
        ``[specimen]``), e.g. a change of specimen mass or damping.
    nonlinear : bool
        Whether the effect is nonlinear, so that its prediction needs a
        time-domain simulation (the fit then uses a coarser start grid).

    Examples
    --------
    >>> e = EFFECTS["unmodeled_mode"]
    >>> e.params, e.units, e.nominal
    (('f_hz', 'zeta_num', 'zeta_den'), ('Hz', '-', '-'), (50.0, 0.1, 0.1))
    >>> d = EFFECTS["time_delay"]
    >>> d.lower, d.upper, d.boundary, d.nonlinear
    ((0.0,), (0.02,), True, False)
    """

    name: str
    params: tuple
    lower: tuple
    upper: tuple
    nominal: tuple
    units: tuple
    log: tuple
    boundary: bool = True
    physical: bool = False
    nonlinear: bool = False


EFFECTS = {e.name: e for e in (
    Effect("time_delay", ("tau_s",), (0.0,), (0.02,), (0.0,), ("s",), (False,)),
    Effect("coulomb_friction", ("delta_in",), (0.0,), (0.02,), (0.0,), ("in",), (False,), nonlinear=True),
    # on a physical model the friction is a force on the piston (lbf): see PHYSICAL_FRICTION
    Effect("flow_saturation", ("v_max_in_s",), (0.1,), (200.0,), (math.inf,), ("in/s",), (True,), nonlinear=True),
    Effect("deadband", ("width_in",), (0.0,), (0.02,), (0.0,), ("in",), (False,), nonlinear=True),
    Effect("unmodeled_zero", ("f_zero_hz", "f_pole_hz"), (0.2, 0.2), (200.0, 400.0), (1.0, 1.0), ("Hz", "Hz"),
           (True, True), boundary=False),
    Effect("unmodeled_mode", ("f_hz", "zeta_num", "zeta_den"), (3.0, 0.005, 0.005), (300.0, 1.0, 1.0),
           (50.0, 0.1, 0.1), ("Hz", "-", "-"), (True, True, True), boundary=False),
    Effect("specimen_damping", ("dc_lbf_s_in",), (-50.0,), (200.0,), (0.0,), ("lb-s/in",), (False,),
           boundary=False, physical=True),
    Effect("specimen_mass", ("dm_lb_s2_in",), (-0.05,), (1.0,), (0.0,), ("lb-s^2/in",), (False,),
           boundary=False, physical=True),
    Effect("stiffness_nonlinearity", ("kappa_per_in2",), (-200.0,), (200.0,), (0.0,), ("in^-2",), (False,),
           boundary=False, nonlinear=True),
    Effect("sensor_noise", ("sigma_in",), (0.0,), (1.0,), (0.0,), ("in",), (False,)),
    # the effects of a servo-hydraulic rig (rths_design.plants.physical_forms; their records: the docstring above)
    Effect("supply_pressure", ("p_s_psi",), (100.0,), (1e5,), (math.inf,), ("psi",), (True,), physical=True,
           nonlinear=True),
    Effect("second_mode", ("f_hz", "m2_lb_s2_in", "zeta"), (5.0, 0.0, 0.005), (300.0, 0.1, 1.0), (50.0, 0.0, 0.05),
           ("Hz", "lb-s^2/in", "-"), (True, False, True), physical=True),
    Effect("valve_bandwidth", ("tau_scale",), (0.25,), (4.0,), (1.0,), ("-",), (True,), boundary=False,
           physical=True),
    Effect("sensor_gain", ("gain_error",), (-0.5,), (0.5,), (0.0,), ("-",), (False,), boundary=False),
    Effect("sensor_offset", ("offset_in", "drift_in_s"), (-1.0, -0.1), (1.0, 0.1), (0.0, 0.0), ("in", "in/s"),
           (False, False), boundary=False),
)}


#: Effects that contain others as a limit: a ``second_mode`` whose frequency passes the band is an
#: added ``specimen_mass``. The diagnosis names the simpler one unless the larger fits the held-out
#: halves significantly better (a likelihood-ratio test on the extra parameters).
NESTS = {"second_mode": ("specimen_mass",)}


#: Coulomb friction on a physical model: ``F_c sign(x_m')`` on the piston (lbf), held per sample.
PHYSICAL_FRICTION = Effect("coulomb_friction", ("force_lbf",), (0.0,), (200.0,), (0.0,), ("lbf",), (False,),
                           nonlinear=True)


#: Flow saturation on a physical model: the spool stroke ``x_v`` held within ``+/- limit`` (mA).
PHYSICAL_FLOW = Effect("flow_saturation", ("spool_limit_mA",), (0.005,), (20.0,), (math.inf,), ("mA",), (True,),
                       nonlinear=True)


def effect_spec(name: str, physical: bool) -> Effect:
    """The effect as it applies to a model: friction and flow saturation take their physical
    forms (:data:`PHYSICAL_FRICTION`, :data:`PHYSICAL_FLOW`) on a physical model.

    Parameters
    ----------
    name : str
        A key of :data:`EFFECTS`.
    physical : bool
        Whether the model is a physical actuator model (``[actuator]``, ``[specimen]``).

    Returns
    -------
    Effect

    Examples
    --------
    >>> effect_spec("coulomb_friction", physical=True).params
    ('force_lbf',)
    >>> effect_spec("coulomb_friction", physical=False).params
    ('delta_in',)
    """
    if physical:
        if name == "coulomb_friction":
            return PHYSICAL_FRICTION
        if name == "flow_saturation":
            return PHYSICAL_FLOW
    return EFFECTS[name]
