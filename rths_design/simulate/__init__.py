"""Time-domain RTHS simulation (seed Ch. 7-9).

Ground motions (``rths_design.simulate.ground_motion``)
-------------------------------------------------------
GroundMotion, el_centro, read_at2, read_ground_csv   in/s^2; scaling, resampling

The loop (``rths_design.simulate.loop``)
----------------------------------------
simulate_rths, RthsResult, metrics                    linear or tick back end; E_T, E_RTHS, J1-J9
simulate_command                                      a tracking test (chirp) through the same tick loop
ring_down                                             time-domain stability verdict (free-vibration tail)

Semi-active control (``rths_design.simulate.semiactive``)
---------------------------------------------------------
ClippedOptimalLQG, semi_active_phase_one              eqs. 9.6-9.15; Sec. 9.3 Phase I
semi_active_rths, PhaseResult                         Sec. 9.3 Phases II and III (Tables 9.3, 9.4)
"""

from .ground_motion import G_IN_S2, GroundMotion, el_centro, read_at2, read_ground_csv
from .loop import RthsResult, metrics, reference_response_time, ring_down, simulate_command, simulate_rths
from .semiactive import ClippedOptimalLQG, PhaseOneResult, PhaseResult, semi_active_phase_one, semi_active_rths

__all__ = ["GroundMotion", "el_centro", "read_at2", "read_ground_csv", "G_IN_S2", "simulate_rths", "simulate_command",
           "RthsResult", "metrics", "reference_response_time", "ring_down", "ClippedOptimalLQG",
           "PhaseOneResult", "semi_active_phase_one", "PhaseResult", "semi_active_rths"]
