"""Uncertainty sets (seed Ch. 4): parametric Monte Carlo, PDC, multiplicative weights, covering.

Parametric (``rths_design.uncertainty.parametric``)
----------------------------------------------------
realize, Realizations             eq. (4.6) plants with scaled Table 4.1 parameters, stacked
performance_degradation_curve     MSG against the bound (Fig. 4.7), nested, seeded, chunked
peaks_and_stability, step_responses, sample_factors, scale_interval

Non-parametric (``rths_design.uncertainty.weights``)
-----------------------------------------------------
makeweight                        B(s) from DC, crossover and high-frequency gains (eq. 4.7)
multiplicative_bounds, random_realizations   G (1 +/- B) and stable samples inside (eq. 4.8)

Covering weights (``rths_design.uncertainty.cover``)
-----------------------------------------------------
relative_deviation, cover, CoveringWeight    tightest stable min-phase W (cvxpy + Clarabel)

A controller over a set (``rths_design.uncertainty.robustness``)
-----------------------------------------------------------------
controller_over_set, SetRobustness, rths_limits_over_set
"""

from .cover import CoveringWeight, cover, relative_deviation
from .parametric import (PARAMETER_NAMES, PdcResult, Realizations, peaks_and_stability,
                         performance_degradation_curve, realize, sample_factors, scale_interval,
                         step_responses)
from .robustness import SetRobustness, controller_over_set, rths_limits_over_set
from .weights import makeweight, multiplicative_bounds, random_realizations

__all__ = ["PARAMETER_NAMES", "Realizations", "realize", "peaks_and_stability",
           "performance_degradation_curve", "PdcResult", "step_responses", "sample_factors",
           "scale_interval", "makeweight", "multiplicative_bounds", "random_realizations",
           "relative_deviation", "cover", "CoveringWeight", "controller_over_set", "SetRobustness",
           "rths_limits_over_set"]
