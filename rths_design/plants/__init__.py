"""Plant models: the servo-hydraulic actuator with its specimen, the MR damper, model effects (seed Ch. 4, 9).

Linear actuator model (``rths_design.plants.actuator``)
-------------------------------------------------------
ActuatorModel, TABLE_4_1                physical parameters, eq. (4.6) transfer function, state space
NonlinearOptions                        square-root flow law, spool limit, Coulomb friction, input delay
ACTUATOR_KEYS, SPECIMEN_KEYS            the Table 4.1 names of a system file's [actuator], [specimen]
NONLINEAR_KEYS                          the names of its [nonlinear] table
eq_4_6_coefficients                     eq. (4.6) numerator and denominator, vectorized over parameters

Nonlinear actuator (``rths_design.plants.actuator_nonlinear``)
--------------------------------------------------------------
NonlinearActuator                       tick-by-tick fixed-step simulation, step(x_c) -> x_m
simulate_actuator, ActuatorResponse     drive it with a sampled command

Plant families (``rths_design.plants.families``)
------------------------------------------------
kp_family, KpFamily                     an eq. (4.6)-form plant at another inner-loop gain Kp

The model every stage uses (``rths_design.plants.model``, ``.effect_forms``)
----------------------------------------------------------------------------
Model                                   a plant, its input delays, the effects found in it
LINEAR_EFFECTS, NONLINEAR_EFFECTS       which effects are exact in linear stages, which need a run
predict, command_path                   the effects' forms: x_m for a command; one tick of the command path
PHYSICAL_SUBSTEPS                       the physical forms' substeps a sample
SENSOR_EFFECTS                          effects on the recorded x_m only (left out of linear stages)
physical_actuator, physical_matrices    a physical model with its specimen, valve, second-mode and sensor effects
PHYSICAL_EFFECTS                        the effects that change a physical model's physics

Model effects (``rths_design.plants.effects``)
----------------------------------------------
Effect, EFFECTS, effect_spec            the [effects] a model may carry: names, parameters, bounds
PHYSICAL_FRICTION, PHYSICAL_FLOW        friction and flow saturation on a physical model

MR damper, seed Ch. 9 (``rths_design.plants.mr_damper``)
--------------------------------------------------------
BoucWenParameters, TABLE_9_1            phenomenological Bouc-Wen model, eqs. (9.1)-(9.4)
simulate_damper, damper_force           force for sampled displacement, velocity and voltage
DamperState                             the damper stepped tick by tick

Hysteretic springs (``rths_design.plants.hysteretic``)
------------------------------------------------------
HystereticSpring                        bilinear / trilinear kinematic hardening story springs
"""

from .actuator import (
                       ACTUATOR_KEYS,
                       NONLINEAR_KEYS,
                       SPECIMEN_KEYS,
                       TABLE_4_1,
                       ActuatorModel,
                       NonlinearOptions,
                       eq_4_6_coefficients,
)
from .actuator_nonlinear import ActuatorResponse, NonlinearActuator, simulate_actuator
from .effect_forms import PHYSICAL_SUBSTEPS, command_path, predict
from .effects import EFFECTS, PHYSICAL_FLOW, PHYSICAL_FRICTION, Effect, effect_spec
from .families import KpFamily, kp_family
from .hysteretic import HystereticSpring
from .model import LINEAR_EFFECTS, NONLINEAR_EFFECTS, SENSOR_EFFECTS, Model
from .mr_damper import TABLE_9_1, BoucWenParameters, DamperState, damper_force, simulate_damper
from .physical_forms import PHYSICAL_EFFECTS, physical_actuator, physical_matrices

__all__ = ["ActuatorModel", "TABLE_4_1", "NonlinearOptions", "ACTUATOR_KEYS", "SPECIMEN_KEYS", "NONLINEAR_KEYS",
           "eq_4_6_coefficients", "NonlinearActuator", "simulate_actuator", "ActuatorResponse", "kp_family",
           "KpFamily", "Model", "LINEAR_EFFECTS", "NONLINEAR_EFFECTS", "SENSOR_EFFECTS", "predict", "command_path",
           "physical_actuator", "physical_matrices", "PHYSICAL_EFFECTS", "PHYSICAL_SUBSTEPS", "Effect", "EFFECTS",
           "effect_spec", "PHYSICAL_FRICTION", "PHYSICAL_FLOW",
           "BoucWenParameters", "TABLE_9_1", "simulate_damper", "damper_force", "DamperState",
           "HystereticSpring"]
