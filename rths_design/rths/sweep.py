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
from ..parallel import executor_width, map_ordered
from .continuous import TIMING as CONTINUOUS_TIMING
from .continuous import continuous_unstable_poles
from .partition import Partition
from .sampled import TIMING as SAMPLED_TIMING
from .sampled import SampledLoop

__all__ = ["StabilitySweep", "stability_sweep", "stability_limit", "sampled_stability", "is_stable"]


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

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> r = stability_sweep(G, K, [1.0, 10.0, 20.0])
    >>> r.stable.tolist(), r.limit, r.first_unstable                  # lab: stable to 25 Hz
    ([True, True, False], 16.40625, 16.5625)
    >>> r.method, sorted(r.as_dict())[:3]
    ('sampled', ['first_unstable', 'limit', 'measure'])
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


class _Verdict:
    """``partition -> (stable, measure)`` with the plant and controller prepared once (picklable:
    an executor ships it with the partitions of a sweep)."""

    def __init__(self, plant, controller, method: str, integrator: str, delay_samples: int):
        if method == "sampled":
            K = control.ss(controller)
            if K.dt in (0, None):
                raise ParameterError("controller", "the sampled analysis needs a discrete controller")
            controller = K
        elif method == "continuous":
            if delay_samples:
                raise ParameterError("delay_samples", "the continuous analysis has no sample delay")
        else:
            raise ParameterError("method", f"must be 'sampled' or 'continuous', got {method!r}")
        self.plant, self.controller, self.method = plant, controller, method
        self.integrator, self.delay_samples = integrator, delay_samples
        self._loops: dict = {}

    def __getstate__(self):
        return {**self.__dict__, "_loops": {}}       # the loops are rebuilt where they run

    def __call__(self, partition) -> tuple[bool, float]:
        if self.method == "continuous":
            k = continuous_unstable_poles(partition, self.plant, self.controller)
            return k == 0, float(k)
        n = partition.dofs
        if n not in self._loops:
            self._loops[n] = SampledLoop(self.plant, self.controller, 1.0 / self.controller.dt,
                                         integrator=self.integrator, delay_samples=self.delay_samples, dofs=n)
        rho = self._loops[n].radius(partition)
        return rho < 1.0, rho


class _MemberVerdict:
    """``value -> verdict(family(value))`` (picklable)."""

    def __init__(self, verdict: _Verdict, family):
        self.verdict, self.family = verdict, family

    def __call__(self, value: float) -> tuple[bool, float]:
        return self.verdict(self.family(float(value)))


def is_stable(partition: Partition, plant, controller, *, method: str = "sampled",
              integrator: str = "cr", delay_samples: int = 0) -> tuple[bool, float]:
    """``(stable, measure)`` of one partition (``measure`` as in :class:`StabilitySweep`).

    Parameters
    ----------
    partition : Partition
        Numerical and experimental parts.
    plant : control.LTI
        Continuous plant ``x_c -> x_m`` (``n x n``).
    controller : control.LTI
        Controller ``[x_d; x_m] -> x_c``; discrete for ``method="sampled"``.
    method : {"sampled", "continuous"}
        The sampled-data loop (:mod:`~rths_design.rths.sampled`) or the continuous analysis
        (:func:`~rths_design.rths.continuous.continuous_unstable_poles`).
    integrator : {"cr", "newmark"}
        Integrator of the sampled analysis.
    delay_samples : int
        Extra command delay in ticks (sampled analysis only).

    Returns
    -------
    stable : bool
    measure : float
        Spectral radius (sampled) or number of right half-plane poles (continuous).

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> p = Partition.table_7_1(5.0)
    >>> ok, rho = is_stable(p, G, K)
    >>> ok, round(rho, 6)
    (True, 0.998992)
    >>> is_stable(p, G, K, delay_samples=1)[0], is_stable(p, G, K, method="continuous")
    (False, (True, 0.0))
    """
    return _Verdict(plant, controller, method, integrator, delay_samples)(partition)


def _sweep_values(values) -> np.ndarray:
    v = np.atleast_1d(np.asarray(values, dtype=float))
    if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)):
        raise InputError("the sweep values must be a non-empty list of finite numbers")
    return v


def _bisect(verdict, family, lo: float, hi: float, tol: float) -> tuple[float, float]:
    """Refine a stable ``lo`` / unstable ``hi`` pair of the family's parameter to ``tol``."""
    while abs(hi - lo) > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if verdict(family(mid))[0] else (lo, mid)
    return lo, hi


def stability_sweep(plant, controller, values, family=Partition.table_7_1, *,
                    method: str = "sampled", parameter: str = "reference frequency (Hz)",
                    integrator: str = "cr", delay_samples: int = 0,
                    tolerance: float | None = None, executor=None) -> StabilitySweep:
    """Stability of ``family(v)`` for each ``v`` in ``values``, with the limit refined.

    Parameters
    ----------
    plant : control.LTI
        Continuous plant ``x_c -> x_m`` (``n x n``).
    controller : control.LTI
        Controller ``[x_d; x_m] -> x_c``; discrete for ``method="sampled"``.
    values : array_like
        The family's parameter, in sweep order (e.g. reference frequencies in Hz upward, floor
        masses in kg downward).
    family : callable
        ``value -> Partition`` (default :meth:`Partition.table_7_1`; see :class:`PartitionFamily`).
    method : {"sampled", "continuous"}
        As for :func:`is_stable`.
    parameter : str
        What is swept, with its unit (reported).
    integrator : {"cr", "newmark"}
        Integrator of the sampled analysis.
    delay_samples : int
        Extra command delay in ticks (sampled analysis only).
    tolerance : float, optional
        Bisection tolerance of the limit (default: 1/64 of the step around the transition).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Evaluates the values' verdicts (:func:`rths_design.parallel.map_ordered`); the
        bisection that follows is sequential, here.

    Returns
    -------
    StabilitySweep
        Verdicts per value, the refined limit and the timing convention.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = control.ss([], [], [], [[1.0, 0.0]], 1 / 1024)            # no outer loop
    >>> r = stability_sweep(G, K, [1.0, 2.0])
    >>> r.stable.tolist(), r.limit                                    # seed: unstable at 1 Hz
    ([False, False], None)

    The inverse compensator (alpha = 15 samples) by both analyses:

    >>> from rths_design.synthesis.compensators import inverse_compensator
    >>> Ki = inverse_compensator(15)
    >>> stability_sweep(G, Ki, [1.0, 5.0, 10.0]).limit                # seed: stable 8, unstable 9
    9.375
    >>> c = stability_sweep(G, Ki, [1.0, 5.0, 10.0], method="continuous")
    >>> c.measure.tolist(), c.limit
    ([0.0, 0.0, 2.0], 8.203125)
    """
    v = _sweep_values(values)
    verdict = _Verdict(plant, controller, method, integrator, delay_samples)
    verdicts = map_ordered(_MemberVerdict(verdict, family), v.tolist(), executor,
                           chunksize=max(1, v.size // (4 * executor_width(executor))))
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
            limit, first_bad = _bisect(verdict, family, lo, hi, tol)
    else:
        first_bad = float(v[0])
    timing = SAMPLED_TIMING[integrator] if method == "sampled" else CONTINUOUS_TIMING
    return StabilitySweep(parameter=parameter, values=v, stable=stable, measure=measure, limit=limit,
                          first_unstable=first_bad, method=method, timing=timing)


def sampled_stability(plant, controller, frequencies_hz, *, family=Partition.table_7_1,
                      integrator: str = "cr", delay_samples: int = 0) -> StabilitySweep:
    """The sampled-data sweep over reference frequencies (default: seed Table 7.1).

    Parameters
    ----------
    plant : control.LTI
        Continuous plant ``x_c -> x_m``.
    controller : control.LTI
        Discrete controller ``[x_d; x_m] -> x_c``.
    frequencies_hz : array_like
        Reference frequencies (Hz), in sweep order.
    family : callable
        ``value -> Partition`` (default :meth:`Partition.table_7_1`).
    integrator : {"cr", "newmark"}
        Integrator of the numerical substructure.
    delay_samples : int
        Extra command delay in ticks.

    Returns
    -------
    StabilitySweep
        As :func:`stability_sweep` with ``method="sampled"``.

    Examples
    --------
    The timing convention moves the answer (inverse compensator, alpha = 15 samples):

    >>> import control
    >>> from rths_design.synthesis.compensators import inverse_compensator
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = inverse_compensator(15)
    >>> sampled_stability(G, K, [1.0, 5.0, 10.0]).limit
    9.375
    >>> sampled_stability(G, K, [1.0, 5.0, 10.0], integrator="newmark").limit
    7.109375
    """
    return stability_sweep(plant, controller, frequencies_hz, family, method="sampled",
                           integrator=integrator, delay_samples=delay_samples)


def stability_limit(plant, controller, values, family=Partition.table_7_1, *, integrator: str = "cr",
                    delay_samples: int = 0, tolerance: float | None = None) -> tuple[float | None, float | None]:
    """``(limit, first_unstable)`` of the sampled analysis, stopping at the first unstable value.

    The same answer as :func:`stability_sweep` (``limit`` is the last stable value of the run
    that starts at ``values[0]``, refined by bisection) without evaluating the values past the
    first unstable one: the search the robust design repeats for every candidate.

    Parameters
    ----------
    plant : control.LTI
        Continuous plant ``x_c -> x_m``.
    controller : control.LTI
        Discrete controller ``[x_d; x_m] -> x_c``.
    values : array_like
        The family's parameter, in sweep order.
    family : callable
        ``value -> Partition`` (default :meth:`Partition.table_7_1`).
    integrator : {"cr", "newmark"}
        Integrator of the numerical substructure.
    delay_samples : int
        Extra command delay in ticks.
    tolerance : float, optional
        Bisection tolerance (default: 1/64 of the step around the transition).

    Returns
    -------
    limit : float or None
        Last stable value (None if ``values[0]`` is unstable; ``values[-1]`` if all are stable).
    first_unstable : float or None
        The refined first unstable value (None if every value is stable).

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = control.ss([], [], [], [[1.0, 0.0]], 1 / 1024)            # no outer loop
    >>> stability_limit(G, K, [1.0, 2.0])
    (None, 1.0)
    >>> from rths_design.synthesis import loopshape
    >>> Kh = loopshape(G).discrete                                    # the seed's H-infinity design
    >>> stability_limit(G, Kh, [1.0, 10.0, 20.0], tolerance=0.01)     # seed: lab stable to 25 Hz
    (16.42578125, 16.435546875)
    >>> stability_limit(G, Kh, [1.0, 10.0])                           # stable over the whole sweep
    (10.0, None)
    """
    v = _sweep_values(values)
    verdict = _Verdict(plant, controller, "sampled", integrator, delay_samples)
    for i, x in enumerate(v):
        if not verdict(family(float(x)))[0]:
            if i == 0:
                return None, float(x)
            lo, hi = float(v[i - 1]), float(x)
            return _bisect(verdict, family, lo, hi, tolerance if tolerance is not None else abs(hi - lo) / 64)
    return float(v[-1]), None
