"""Stability limit search over a family of partitions (reference frequency, mass per floor).

A family is a callable ``value -> Partition`` (e.g. :meth:`Partition.table_7_1`
over the reference frequency, or equal floor masses of the two-floor frame).
The sweep evaluates every value in the order given, reports the verdict per
value, and refines the first stable-to-unstable transition by bisection on
the family's parameter.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ..exceptions import InputError, ParameterError
from .continuous import TIMING as CONTINUOUS_TIMING
from .continuous import continuous_unstable_poles
from .partition import Partition
from .sampled import TIMING as SAMPLED_TIMING
from .sampled import sampled_rths_loop, spectral_radius

__all__ = ["StabilitySweep", "stability_sweep", "sampled_stability", "is_stable"]


@dataclass(frozen=True)
class StabilitySweep:
    """Verdicts of a stability sweep.

    Attributes
    ----------
    parameter : str
        What was swept, with its unit.
    values : ndarray
        The values, in sweep order.
    stable : ndarray of bool
    measure : ndarray
        Sampled: spectral radius (< 1 stable). Continuous: number of
        closed-loop poles in the right half-plane (0 stable).
    limit : float or None
        Last stable value of the run that starts at the first value, refined
        by bisection to ``tolerance`` when a transition follows (None if the
        first value is already unstable).
    first_unstable : float or None
        The refined first unstable value (None if every value is stable).
    method : str
        ``"sampled"`` or ``"continuous"``.
    timing : str
        The timing convention of the answer.
    """

    parameter: str
    values: np.ndarray
    stable: np.ndarray
    measure: np.ndarray
    limit: float | None
    first_unstable: float | None
    method: str
    timing: str

    def as_dict(self) -> dict:
        return {"parameter": self.parameter, "method": self.method, "timing": self.timing,
                "values": self.values.tolist(), "stable": self.stable.tolist(),
                "measure": self.measure.tolist(), "limit": self.limit,
                "first_unstable": self.first_unstable}


def is_stable(partition: Partition, plant, controller, *, method: str = "sampled",
              integrator: str = "cr", delay_samples: int = 0) -> tuple[bool, float]:
    """``(stable, measure)`` of one partition (``measure`` as in :class:`StabilitySweep`)."""
    if method == "sampled":
        K = control.ss(controller)
        if K.dt in (0, None):
            raise ParameterError("controller", "the sampled analysis needs a discrete controller")
        rho = spectral_radius(sampled_rths_loop(partition, plant, K, 1.0 / K.dt,
                                                integrator=integrator, delay_samples=delay_samples))
        return rho < 1.0, rho
    if method == "continuous":
        if delay_samples:
            raise ParameterError("delay_samples", "the continuous analysis has no sample delay")
        k = continuous_unstable_poles(partition, plant, controller)
        return k == 0, float(k)
    raise ParameterError("method", f"must be 'sampled' or 'continuous', got {method!r}")


def stability_sweep(plant, controller, values, family=Partition.table_7_1, *,
                    method: str = "sampled", parameter: str = "reference frequency (Hz)",
                    integrator: str = "cr", delay_samples: int = 0,
                    tolerance: float | None = None) -> StabilitySweep:
    """Stability of ``family(v)`` for each ``v`` in ``values``, with the limit refined.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. 6.17
    >>> K = control.ss([], [], [], [[1.0, 0.0]], 1 / 1024)            # no outer loop
    >>> r = stability_sweep(G, K, [1.0, 2.0])
    >>> r.stable.tolist(), r.limit                                    # seed: unstable at 1 Hz
    ([False, False], None)
    """
    v = np.atleast_1d(np.asarray(values, dtype=float))
    if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)):
        raise InputError("the sweep values must be a non-empty list of finite numbers")
    verdicts = [is_stable(family(float(x)), plant, controller, method=method,
                          integrator=integrator, delay_samples=delay_samples) for x in v]
    stable = np.array([s for s, _ in verdicts])
    measure = np.array([m for _, m in verdicts], dtype=float)
    limit = first_bad = None
    if stable[0]:
        if stable.all():
            limit = float(v[-1])
        else:
            i = int(np.argmin(stable))            # first unstable index
            lo, hi = float(v[i - 1]), float(v[i])
            tol = tolerance if tolerance is not None else abs(hi - lo) / 64
            while abs(hi - lo) > tol:
                mid = 0.5 * (lo + hi)
                ok, _ = is_stable(family(mid), plant, controller, method=method,
                                  integrator=integrator, delay_samples=delay_samples)
                lo, hi = (mid, hi) if ok else (lo, mid)
            limit, first_bad = lo, hi
    else:
        first_bad = float(v[0])
    timing = SAMPLED_TIMING[integrator] if method == "sampled" else CONTINUOUS_TIMING
    return StabilitySweep(parameter=parameter, values=v, stable=stable, measure=measure, limit=limit,
                          first_unstable=first_bad, method=method, timing=timing)


def sampled_stability(plant, controller, frequencies_hz, *, family=Partition.table_7_1,
                      integrator: str = "cr", delay_samples: int = 0) -> StabilitySweep:
    """The sampled-data sweep over reference frequencies (default: seed Table 7.1)."""
    return stability_sweep(plant, controller, frequencies_hz, family, method="sampled",
                           integrator=integrator, delay_samples=delay_samples)
