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
"""

from .actuator import (ACTUATOR_KEYS, NONLINEAR_KEYS, SPECIMEN_KEYS, TABLE_4_1, ActuatorModel,
                       NonlinearOptions)
from .actuator_nonlinear import ActuatorResponse, NonlinearActuator, simulate_actuator

__all__ = ["ActuatorModel", "NonlinearOptions", "TABLE_4_1", "ACTUATOR_KEYS", "SPECIMEN_KEYS",
           "NONLINEAR_KEYS", "NonlinearActuator", "simulate_actuator", "ActuatorResponse"]
