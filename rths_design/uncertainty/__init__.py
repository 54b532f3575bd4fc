"""Uncertainty sets (seed Ch. 4): parametric Monte Carlo, PDC, multiplicative weights, covering, plant sets.

How a controller holds up over a set is in :mod:`rths_design.design`.

Parametric (``rths_design.uncertainty.parametric``)
----------------------------------------------------
realize, Realizations             eq. (4.6) plants with scaled Table 4.1 parameters, stacked
performance_degradation_curve     MSG against the bound (Fig. 4.7), nested, seeded, chunked
PdcResult                         its result
peaks_and_stability               exact peak of |x_m/x_c| and stability of each realization
step_responses                    unit-step responses of the realizations (Fig. 4.10)
sample_factors, scale_interval    seeded scale factors; the interval of a bound
PARAMETER_NAMES                   the Table 4.1 names that can be varied
DEFAULT_FLOOR, default_grid       the smallest scale factor; the PDC's frequency grid

Non-parametric (``rths_design.uncertainty.weights``)
-----------------------------------------------------
makeweight                        B(s) from DC, crossover and high-frequency gains (eq. (4.7))
multiplicative_bounds             G (1 +/- B) (eq. (4.8))
random_realizations               stable samples inside the bounds

Covering weights (``rths_design.uncertainty.cover``)
-----------------------------------------------------
cover, CoveringWeight             tightest stable min-phase W (cvxpy + Clarabel)
relative_deviation                |G_i / G - 1| of a set over frequency

Plant sets (``rths_design.uncertainty.plant_set``; the file reader is in ``rths_design.io``)
--------------------------------------------------------------------------------------------
PlantSet, kp_set                  the members a robust design must hold up on; the Kp family
perturbation_set                  gain and pole/zero frequencies moved: the default design's check
"""

from .cover import CoveringWeight, cover, relative_deviation
from .parametric import (
                         DEFAULT_FLOOR,
                         PARAMETER_NAMES,
                         PdcResult,
                         Realizations,
                         default_grid,
                         peaks_and_stability,
                         performance_degradation_curve,
                         realize,
                         sample_factors,
                         scale_interval,
                         step_responses,
)
from .plant_set import PlantSet, kp_set, perturbation_set
from .weights import makeweight, multiplicative_bounds, random_realizations

__all__ = ["realize", "Realizations", "performance_degradation_curve", "PdcResult", "peaks_and_stability",
           "step_responses", "sample_factors", "scale_interval", "PARAMETER_NAMES", "DEFAULT_FLOOR",
           "default_grid", "makeweight", "multiplicative_bounds", "random_realizations", "cover",
           "CoveringWeight", "relative_deviation", "PlantSet", "kp_set", "perturbation_set"]
