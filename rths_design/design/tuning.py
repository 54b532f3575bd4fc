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
    """E_T against a controller parameter (seed Figs. 6.4, 6.8).

    Attributes
    ----------
    values : ndarray
        The parameter values tried.
    e_t : ndarray
        Chirp E_T (eq. (6.15), percent) per value; ``inf`` where the run diverged.
    best : float
        The value with the smallest E_T.
    best_e_t : float
        That E_T (percent).

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from rths_design.signals import chirp
    >>> from rths_design.synthesis.compensators import inverse_compensator
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])          # seed eq. (6.17)
    >>> t, x_d = chirp()                                                    # 0.3 in, 0-10 Hz, 20 s
    >>> c = tune(G, inverse_compensator, [14, 15, 16], t, x_d)
    >>> c.values.tolist(), np.round(c.e_t, 2).tolist()
    ([14.0, 15.0, 16.0], [8.51, 7.47, 7.63])
    """

    values: np.ndarray
    e_t: np.ndarray
    best: float
    best_e_t: float


def tune(plant, make, values, t, x_d) -> TuningCurve:
    """Chirp E_T for ``make(v)`` over ``values``; the optimum is the smallest E_T.

    Parameters
    ----------
    plant : control.LTI or ActuatorModel
        The plant of :func:`~rths_design.simulate.simulate_tracking`.
    make : callable
        ``value -> controller`` (e.g. :func:`~rths_design.synthesis.compensators.inverse_compensator`
        of ``alpha`` in samples).
    values : array_like
        The parameter values to try.
    t, x_d : ndarray
        The tracking command (s, in), e.g. :func:`~rths_design.signals.chirp`.

    Returns
    -------
    TuningCurve
        E_T per value and the optimum.

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from rths_design.signals import chirp
    >>> from rths_design.synthesis.compensators import inverse_compensator
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])          # seed eq. (6.17)
    >>> t, x_d = chirp()                                                    # 0.3 in, 0-10 Hz, 20 s
    >>> c = tune(G, inverse_compensator, [10, 15, 40], t, x_d)
    >>> c.best, round(c.best_e_t, 2)                                        # seed Fig. 6.8: alpha 15
    (15.0, 7.47)
    """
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
