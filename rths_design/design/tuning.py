"""Tuning a compensator's parameter by its simulated chirp tracking error (seed Figs. 6.4, 6.8).

:func:`tune` runs :func:`~rths_design.simulate.simulate_tracking` for every value
of one parameter and keeps the smallest E_T (seed eq. (6.15)): the seed's way of
choosing the inverse compensator's ``alpha`` (Sec. 1.2, eq. (1.7)) and the
model-based compensator's (eq. (1.10)). A value whose run diverges scores
``inf``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import SimulationDiverged
from ..simulate.tracking import simulate_tracking

__all__ = ["TuningCurve", "tune"]


@dataclass(frozen=True)
class TuningCurve:
    """E_T against a controller parameter (seed Figs. 6.4, 6.8)."""

    values: np.ndarray
    e_t: np.ndarray
    best: float
    best_e_t: float


def tune(plant, make, values, t, x_d) -> TuningCurve:
    """Chirp E_T for ``make(v)`` over ``values``; the optimum is the smallest E_T."""
    vals = np.asarray(values, dtype=float)
    errs = []
    for v in vals:
        try:
            errs.append(simulate_tracking(plant, make(float(v)), t, x_d).e_t)
        except SimulationDiverged:
            errs.append(np.inf)
    errs = np.array(errs)
    i = int(np.argmin(errs))
    return TuningCurve(values=vals, e_t=errs, best=float(vals[i]), best_e_t=float(errs[i]))
