"""Time-domain RTHS simulation and tracking tests (seed Ch. 5-9).

Ground motions (``rths_design.simulate.ground_motion``; the readers are in ``rths_design.io``)
---------------------------------------------------------------------------------------------
GroundMotion, G_IN_S2                 a_g in in/s^2, scaling and resampling; 1 g in in/s^2

The RTHS loop (``rths_design.simulate.loop``)
---------------------------------------------
simulate_rths, RthsResult             linear, linear+damper or tick back end; E_T, E_RTHS, J1-J9
ring_down                             time-domain stability verdict (free-vibration tail)

Indices (``rths_design.simulate.indices``)
------------------------------------------
metrics                               E_T, E_RTHS, J1-J9 of one degree of freedom

The reference structure (``rths_design.simulate.reference``)
------------------------------------------------------------
reference_structure, ReferenceStructure   one method per kind of partition, its error estimated
reference_response_time               the exact ZOH solution of a built-in partition

Tracking tests (``rths_design.simulate.tracking``)
--------------------------------------------------
simulate_tracking, TrackingResult     a prescribed x_d (the seed's chirp) and its E_T (eq. (6.15))

The virtual rig (``rths_design.simulate.rig``)
----------------------------------------------
rig_response, RigOptions              records of an independently written nonlinear rig, sampled like a DAQ

Semi-active control, seed Ch. 9 (``rths_design.simulate.semiactive``, ``.phases``)
----------------------------------------------------------------------------------
ClippedOptimalLQG, clipped_optimal      eqs. (9.6)-(9.15)
semi_active_phase_one, PhaseOneResult   Sec. 9.3 Phase I (everything numerical)
semi_active_rths, PhaseResult           Sec. 9.3 Phases II and III (Tables 9.3, 9.4)
"""

from .ground_motion import G_IN_S2, GroundMotion
from .indices import metrics
from .loop import RthsResult, ring_down, simulate_rths
from .phases import PhaseResult, semi_active_rths
from .reference import ReferenceStructure, reference_response_time, reference_structure
from .rig import RigOptions, rig_response
from .semiactive import ClippedOptimalLQG, PhaseOneResult, clipped_optimal, semi_active_phase_one
from .tracking import TrackingResult, simulate_tracking

__all__ = ["GroundMotion", "G_IN_S2", "simulate_rths", "RthsResult", "metrics", "reference_response_time",
           "reference_structure", "ReferenceStructure", "ring_down", "simulate_tracking", "TrackingResult", "ClippedOptimalLQG", "clipped_optimal",
           "semi_active_phase_one", "PhaseOneResult", "semi_active_rths", "PhaseResult", "rig_response",
           "RigOptions"]
