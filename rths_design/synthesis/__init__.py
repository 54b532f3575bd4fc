"""Controller synthesis: H-infinity loop shaping (SISO and MIMO).

Normalized coprime factors (``rths_design.synthesis.ncf``)
-----------------------------------------------------------
ncfsyn, NcfResult            McFarlane-Glover controller, seed eqs. (6.3)-(6.11)
ncf_factors                  normalized LCF, Riccati solutions, gamma_min (eq. 6.7)
ncf_margin, four_block       achieved NCF stability margin b(G, K)

Loop shaping for tracking (``rths_design.synthesis.loopshape``)
----------------------------------------------------------------
loopshape, LoopShapingDesign  the verified Sec. 6.2 design, exported at fs
seed_target, butterworth      target loop eq. (6.16)/(8.5), feedback filter Fs
target_loop, lowpass2         the same shapes with every corner free (robust-design knobs)
inverse_precompensator        W with G W = Gd R (exact inverse with roll-off)

RTHS-aware robust design (``rths_design.synthesis.robust``)
------------------------------------------------------------
optimize_design, RobustDesign  search the knobs for the predicted RTHS limit over a plant set
rths_problem, RobustDesignProblem, Scenario, DesignConstraints, evaluate, knob_sensitivity

Discretization (``rths_design.synthesis.discretize``)
------------------------------------------------------
tustin, zoh                   controller (bilinear) and plant (D/A hold) at fs
"""

from .discretize import tustin, zoh
from .loopshape import LoopShapingDesign, butterworth, loopshape, lowpass2, seed_target, target_loop
from .ncf import NcfResult, NormalizedCoprimeFactors, four_block, ncf_factors, ncf_margin, ncfsyn
from .precompensator import Precompensator, inverse_precompensator
from .robust import (DesignConstraints, RobustDesign, RobustDesignProblem, Scenario, evaluate,
                     knob_sensitivity, optimize_design, rths_problem)

__all__ = ["ncfsyn", "NcfResult", "NormalizedCoprimeFactors", "ncf_factors", "ncf_margin",
           "four_block", "loopshape", "LoopShapingDesign", "seed_target", "butterworth", "target_loop", "lowpass2",
           "optimize_design", "RobustDesign", "rths_problem", "RobustDesignProblem", "Scenario",
           "DesignConstraints", "evaluate", "knob_sensitivity",
           "inverse_precompensator", "Precompensator", "tustin", "zoh"]
