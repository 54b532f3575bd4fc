"""Plant models: the servo-hydraulic actuator with its specimen (seed Ch. 4).

Linear model
------------
ActuatorModel        physical parameters, eq. (4.6) transfer function, state space
NonlinearOptions     square-root flow law, spool limit, Coulomb friction, input delay
TABLE_4_1            the seed's nominal identified parameters

Nonlinear model
---------------
NonlinearActuator    tick-by-tick fixed-step simulation, ``step(x_c) -> x_m``
simulate_actuator    drive it with a sampled command
ActuatorResponse     sampled result

MR damper (seed Ch. 9)
----------------------
BoucWenParameters, TABLE_9_1   phenomenological Bouc-Wen model, eqs. (9.1)-(9.4)
simulate_damper                force for sampled displacement, velocity and voltage

Hysteretic springs
------------------
HystereticSpring               bilinear / trilinear kinematic hardening story springs
"""

from .actuator import (ACTUATOR_KEYS, NONLINEAR_KEYS, SPECIMEN_KEYS, TABLE_4_1, ActuatorModel,
                       NonlinearOptions)
from .actuator_nonlinear import ActuatorResponse, NonlinearActuator, simulate_actuator
from .hysteretic import HystereticSpring
from .mr_damper import TABLE_9_1, BoucWenParameters, simulate_damper

__all__ = ["ActuatorModel", "NonlinearOptions", "TABLE_4_1", "ACTUATOR_KEYS", "SPECIMEN_KEYS",
           "NONLINEAR_KEYS", "NonlinearActuator", "simulate_actuator", "ActuatorResponse",
           "BoucWenParameters", "TABLE_9_1", "simulate_damper", "HystereticSpring"]
