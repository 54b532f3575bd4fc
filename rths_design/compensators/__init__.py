"""Outer-loop compensators and adaptive controllers on one step interface (seed Ch. 1, 5, 6).

Interface (``rths_design.compensators.base``)
---------------------------------------------
Controller, LinearController         reset(), step(x_d, x_m) -> x_c, .linear, .history

Delay compensators, seed Sec. 1.2 (``rths_design.compensators.delay``)
----------------------------------------------------------------------
InverseCompensator (1.7), AdaptiveInverseCompensator (1.8), PolynomialExtrapolation (1.1),
HoriuchiKonno (1.2), DiscreteFeedforward (1.6), DarbyDelayEstimation (1.3),
AhmadizadehDelayEstimation (1.4-1.5)

Adaptive (``rths_design.compensators.mrac``, ``.mcs``)
------------------------------------------------------
FirstOrderMRAC (5.9-5.15), GeneralizedMRAC (5.16-5.27), ideal_parameters,
MinimalControlSynthesis (1.11-1.12)

Tracking (``rths_design.compensators.tracking``)
------------------------------------------------
chirp, simulate_tracking, tracking_error (eq. 6.15), tune, kp_family
"""

from .base import Controller, LinearController
from .delay import (AdaptiveInverseCompensator, AhmadizadehDelayEstimation, DarbyDelayEstimation,
                    DiscreteFeedforward, HoriuchiKonno, InverseCompensator, PolynomialExtrapolation)
from .mcs import MinimalControlSynthesis
from .mrac import FirstOrderMRAC, GeneralizedMRAC, ideal_parameters
from .tracking import (TrackingResult, TuningCurve, chirp, kp_family, simulate_tracking,
                       tracking_error, tune)

__all__ = ["Controller", "LinearController", "InverseCompensator", "AdaptiveInverseCompensator",
           "PolynomialExtrapolation", "HoriuchiKonno", "DiscreteFeedforward", "DarbyDelayEstimation",
           "AhmadizadehDelayEstimation", "MinimalControlSynthesis", "FirstOrderMRAC",
           "GeneralizedMRAC", "ideal_parameters", "chirp", "simulate_tracking", "tracking_error",
           "tune", "kp_family", "TrackingResult", "TuningCurve"]
