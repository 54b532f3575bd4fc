"""rths-design: actuator tracking control for real-time hybrid simulation.

Implements the framework of Gao (2012), *Development of a robust framework for
real-time hybrid simulation* (the "seed"), as a scriptable, verified toolbox.
Units are the user's; the seed's examples use inch, pound-force, second.

The stages import downward only, in the order of the data flow: records,
plants, identification, uncertainty, synthesis, compensators, prediction,
simulation, design, diagnosis; ``io`` reads and writes every file format on
top of them. The names below are the most used entry points; each subpackage
lists its own. They load on first use, so ``import rths_design`` is quick.

Files (``rths_design.io``)
--------------------------
load_system, read_system_file, save_system            system files (TOML, JSON, .mat)
load_controller, read_controller, save_controller     controller files (JSON, .mat)
read_record, write_record                             measured records (CSV)
read_partition, read_uncertainty, read_ground_motion  partition, uncertainty and ground-motion files
parse_rational                                        expressions in s, parsed (never eval)

Records and signals (``rths_design.records``, ``rths_design.signals``)
----------------------------------------------------------------------
Record                                                a test record: time and named channels
chirp, tracking_error                                 the seed's chirp command and E_T (eq. (6.15))

Plants (``rths_design.plants``)
-------------------------------
ActuatorModel, TABLE_4_1                              servo-hydraulic actuator, eq. (4.6)
NonlinearActuator, simulate_actuator                  nonlinear model for simulation

Linear facts (``rths_design.lti``)
----------------------------------
frequency_response, equivalent_delay                  responses on a grid; the phase-slope delay
modal_summary, tracking_loop                          poles and DC gain; the closed loop x_d -> x_m

Identification (``rths_design.identify``)
-----------------------------------------
estimate_frf, fit_frf, era                            FRFs, rational fits, ERA

Uncertainty (``rths_design.uncertainty``)
-----------------------------------------
performance_degradation_curve, realize                Monte Carlo over Table 4.1 parameters (Fig. 4.7)
makeweight, cover                                     multiplicative weights (eq. (4.7)), covering weights

Synthesis (``rths_design.synthesis``)
-------------------------------------
ncfsyn, NcfResult                                     McFarlane-Glover NCF controller, eqs. (6.3)-(6.11)
loopshape, LoopShapingDesign                          verified Sec. 6.2 tracking design, exported at fs

Compensators (``rths_design.compensators``)
-------------------------------------------
Controller, LinearController                          step(x_d, x_m) -> x_c; MRAC, MCS, Sec. 1.2 compensators

RTHS prediction (``rths_design.rths``)
--------------------------------------
Partition                                             numerical + experimental parts (Tables 7.1, 8.3)
analyze, sampled_stability, stability_sweep           the prediction; RTHS stability limits

Simulation (``rths_design.simulate``)
-------------------------------------
simulate_rths, simulate_tracking                      the RTHS loop for a ground motion; tracking tests

Design (``rths_design.design``)
-------------------------------
optimize_design, rths_problem                         the RTHS-aware robust design

Diagnosis (``rths_design.diagnose``; the workflow is ``rths_design.diagnose.diagnose``)
--------------------------------------------------------------------------------------
Diagnosis, Measured                                   its result; one record of x_c and x_m

Errors (``rths_design.exceptions``)
-----------------------------------
RthsDesignError, InputError, FileFormatError          the family; bad input; a bad file
ParameterError, NumericalError, SimulationDiverged    a bad value; a failed self-check; a diverged run
ExecutionError                                        the workers could not run the job

Where the work runs (``rths_design.parallel``)
----------------------------------------------
open_executor, map_ordered                            --workers / --scheduler (dask); ordered results
"""

from __future__ import annotations

from ._lazy import lazy_names

__version__ = "0.1.0"

#: Public name -> the module that defines it (imported on first access, PEP 562).
_HOME = {
    **dict.fromkeys(("load_system", "read_system_file", "save_system", "load_controller", "read_controller",
                     "save_controller", "read_record", "write_record", "read_partition", "read_uncertainty",
                     "read_ground_motion", "parse_rational"), "io"),
    "Record": "records",
    **dict.fromkeys(("chirp", "tracking_error"), "signals"),
    **dict.fromkeys(("ActuatorModel", "TABLE_4_1", "NonlinearActuator", "simulate_actuator"), "plants"),
    **dict.fromkeys(("frequency_response", "equivalent_delay", "modal_summary", "tracking_loop"), "lti"),
    **dict.fromkeys(("estimate_frf", "fit_frf", "era"), "identify"),
    **dict.fromkeys(("performance_degradation_curve", "realize", "makeweight", "cover"), "uncertainty"),
    **dict.fromkeys(("ncfsyn", "NcfResult", "loopshape", "LoopShapingDesign"), "synthesis"),
    **dict.fromkeys(("Controller", "LinearController"), "compensators"),
    **dict.fromkeys(("Partition", "analyze", "sampled_stability", "stability_sweep"), "rths"),
    **dict.fromkeys(("simulate_rths", "simulate_tracking"), "simulate"),
    **dict.fromkeys(("optimize_design", "rths_problem"), "design"),
    **dict.fromkeys(("Diagnosis", "Measured"), "diagnose"),
    **dict.fromkeys(("RthsDesignError", "InputError", "FileFormatError", "ParameterError", "NumericalError",
                     "SimulationDiverged", "ExecutionError"), "exceptions"),
    **dict.fromkeys(("open_executor", "map_ordered"), "parallel"),
}

__all__ = ["__version__", *_HOME]


__getattr__, __dir__ = lazy_names(__name__, _HOME)
