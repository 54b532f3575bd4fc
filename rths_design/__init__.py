"""rths-design: actuator tracking control for real-time hybrid simulation.

Implements the framework of Gao (2012), *Development of a robust framework for
real-time hybrid simulation* (the "seed"), as a scriptable, verified toolbox.
Units are the user's; the seed's examples use inch, pound-force, second.

Files (``rths_design.io``)
--------------------------
load_system, read_system_file, save_system     system files (TOML, JSON, .mat)
load_controller, read_controller, save_controller  controller files (JSON, .mat)
parse_rational                                 expressions in s, parsed (never eval)

Plants (``rths_design.plants``)
-------------------------------
ActuatorModel, TABLE_4_1                       servo-hydraulic actuator, eq. (4.6)
NonlinearActuator, simulate_actuator           nonlinear model for simulation

Linear facts (``rths_design.lti``)
----------------------------------
frequency_response, equivalent_delay, modal_summary, tracking_loop

Synthesis (``rths_design.synthesis``)
-------------------------------------
ncfsyn, NcfResult                              McFarlane-Glover NCF controller, eqs. (6.3)-(6.11)
loopshape, LoopShapingDesign                   verified Sec. 6.2 tracking design, exported at fs

Compensators (``rths_design.compensators``)
-------------------------------------------
Controller, LinearController                   step(x_d, x_m) -> x_c; MRAC, MCS, Sec. 1.2 compensators
simulate_tracking, chirp                       tracking runs and E_T (eq. 6.15)

Identification (``rths_design.identify``)
-----------------------------------------
estimate_frf, fit_frf, era                     FRFs, rational fits, ERA

Uncertainty (``rths_design.uncertainty``)
-----------------------------------------
performance_degradation_curve, realize         Monte Carlo over Table 4.1 parameters (Fig. 4.7)
makeweight, cover                              multiplicative weights (eq. 4.7), covering weights

RTHS prediction (``rths_design.rths``)
--------------------------------------
Partition                                      numerical + experimental parts (Tables 7.1, 8.3)
stability_sweep, sampled_stability             RTHS stability limits (continuous or sampled)

Errors (``rths_design.exceptions``)
-----------------------------------
RthsDesignError, InputError, FileFormatError, ParameterError, NumericalError,
SimulationDiverged
"""

__version__ = "0.1.0"

from .exceptions import (FileFormatError, InputError, NumericalError, ParameterError,  # noqa: E402
                         RthsDesignError, SimulationDiverged)
from .io import (load_controller, load_system, parse_rational, read_controller,  # noqa: E402
                 read_system_file, save_controller, save_system)
from .lti import equivalent_delay, frequency_response, modal_summary, tracking_loop  # noqa: E402
from .plants import TABLE_4_1, ActuatorModel, NonlinearActuator, simulate_actuator  # noqa: E402
from .rths import Partition, sampled_stability, stability_sweep  # noqa: E402
from .synthesis import LoopShapingDesign, NcfResult, loopshape, ncfsyn  # noqa: E402
from .uncertainty import cover, makeweight, performance_degradation_curve, realize  # noqa: E402

__all__ = ["__version__", "load_system", "read_system_file", "save_system", "load_controller",
           "read_controller", "save_controller", "parse_rational", "ActuatorModel", "TABLE_4_1",
           "NonlinearActuator", "simulate_actuator", "frequency_response", "equivalent_delay",
           "modal_summary", "tracking_loop", "ncfsyn", "NcfResult", "loopshape", "LoopShapingDesign",
           "Partition", "sampled_stability", "stability_sweep", "performance_degradation_curve",
           "realize", "makeweight", "cover", "RthsDesignError", "InputError", "FileFormatError",
           "ParameterError", "NumericalError", "SimulationDiverged"]
