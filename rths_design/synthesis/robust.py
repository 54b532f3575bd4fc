"""RTHS-aware robust design: tune the loop shape for the hybrid test about to be run.

The seed hand-picks the target loop ``Gd``, the feedback filter ``Fs`` and
``gamma`` (Sec. 6.2-6.3); this module searches them to maximize what the lab
cares about, the **predicted sampled-data RTHS stability limit** of a given
partition family (seed Table 7.1 over the reference frequency, the two-floor
frame over the mass per floor, ...), over a set of plants and loop timings,
subject to the constraints the user states.

Problem
-------
- **Knobs** (:data:`KNOBS`): the target loop of :func:`~.loopshape.target_loop`
  (``bandwidth_hz`` = loop gain, ``low_hz`` and ``high_hz`` = its poles), the
  pre-compensator roll-off ``rolloff_hz``, the feedback filter's cutoff and
  damping (``filter_cutoff_hz``, ``filter_damping``), ``gamma_factor`` =
  ``gamma / gamma_min``, and, when the uncertainty set is a one-parameter
  family of plants (e.g. the inner-loop gain ``Kp``), ``design_point``: the
  member of the family the controller is designed on (**decision**: designing
  on a member other than the nominal biases the closed loop's phase across
  the set, the cheapest robustness a loop-shaping design has). The order
  after balanced reduction is a fixed setting (``order``), not a knob.
- **Scenarios** (:class:`Scenario`): a plant and an extra loop delay in
  samples, each with an optional required limit. Every candidate is designed
  and, for each scenario, the limit of the family is found by
  :func:`~rths_design.rths.sweep.stability_limit` (the run of stable members
  from the first sweep value, refined by bisection).
- **Score** of a scenario: ``(limit - v0) / (required - v0)`` with ``v0`` the
  first sweep value (``(limit - v0) / (v_end - v0)`` without a requirement):
  1 means the requirement is met exactly, and the same formula serves a
  family swept upwards (frequency) or downwards (mass). A scenario unstable
  at the first member scores -1. The design's score is the **smallest**
  scenario score (max-min: the worst case over the set, each scenario
  measured against what it must reach); a scenario stable over the whole
  sweep only knows its limit is at least the sweep's end, so it is left out
  of the minimum unless every scenario is.
- **Constraints** (:class:`DesignConstraints`): chirp tracking error (seed
  eq. 6.15, 0.3 in, 0-10 Hz) on the nominal plant, minimum NCF margin
  ``b(G, H Fs)`` of the nominal loop, stable controller, largest command gain
  ``|x_c / x_m|`` of the discrete controller from ``hf_band_hz`` to Nyquist
  (noise amplification, seed Fig. 6.3). A violated constraint subtracts
  ``PENALTY`` times its relative violation from the score; a candidate
  that the synthesis rejects (its own verification fails) scores
  ``FAILED_SCORE``.
- **Search**: :func:`scipy.optimize.differential_evolution` over the knobs
  (log scale for frequencies), seeded, with the budget in evaluations,
  ``progress`` called per generation and an optional executor (its ``map``
  evaluates a generation in parallel). The best candidate is re-evaluated
  with a finer bisection before it is returned.

The result says what limits the design: the binding scenario (the one with
the smallest score), the active constraints (violated or within 2% of the
bound) and the timing convention of the prediction.
"""

from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Callable

import control
import numpy as np
import scipy.optimize
import scipy.stats

from ..exceptions import InputError, NumericalError, ParameterError
from ..lti import dlsim, tracking_loop
from ._checks import as_statespace
from .discretize import zoh
from .loopshape import LoopShapingDesign, loopshape, target_loop

__all__ = ["Knob", "KNOBS", "Scenario", "DesignConstraints", "RobustDesignProblem", "Evaluation",
           "RobustDesign", "evaluate", "optimize_design", "knob_sensitivity", "SEED_SETTINGS", "rths_problem",
           "chirp_tracking_error", "hf_command_gain", "scenario_limits", "limit_blas_threads"]

PENALTY = 10.0
FAILED_SCORE = -10.0
UNSTABLE_SCORE = -1.0
#: The seed's hand design (Sec. 6.3) in these knobs: eq. 6.16 is ``target_loop(60.5, 1.01, 99.0)``.
SEED_SETTINGS = {"bandwidth_hz": 60.51, "low_hz": 1.0101, "high_hz": 98.99, "rolloff_hz": 400.0,
                 "filter_cutoff_hz": 50.0, "filter_damping": 2 ** -0.5, "gamma_factor": 1.1}


@dataclass(frozen=True)
class Knob:
    """A searched setting: bounds and whether it is searched on a log scale."""

    low: float
    high: float
    log: bool = False

    def to_unit(self, value: float) -> float:
        return math.log10(value) if self.log else value

    def from_unit(self, u: float) -> float:
        return 10 ** u if self.log else u

    @property
    def bounds(self) -> tuple[float, float]:
        return (self.to_unit(self.low), self.to_unit(self.high))


#: Default search ranges at 1024 Hz (frequencies above ``0.45 fs`` are clipped to it).
KNOBS = {
    "bandwidth_hz": Knob(20.0, 250.0, True),
    "low_hz": Knob(0.1, 10.0, True),
    "high_hz": Knob(40.0, 450.0, True),
    "rolloff_hz": Knob(100.0, 450.0, True),
    "filter_cutoff_hz": Knob(20.0, 450.0, True),
    "filter_damping": Knob(0.3, 1.2),
    "gamma_factor": Knob(1.05, 3.0),
}


@dataclass(frozen=True)
class Scenario:
    """One plant and loop timing the design must hold up in.

    Attributes
    ----------
    label : str
    plant : control.LTI
        Continuous plant ``x_c -> x_m``.
    delay_samples : int
        Extra loop delay (ticks) on top of the sampled timing.
    required : float or None
        The limit this scenario must reach (same unit as the family's parameter).
    """

    label: str
    plant: control.LTI
    delay_samples: int = 0
    required: float | None = None


@dataclass(frozen=True)
class DesignConstraints:
    """Constraints the design must satisfy (None: not imposed).

    Attributes
    ----------
    max_tracking_error_pct : float or None
        Chirp E_T (eq. 6.15) on the nominal plant, percent.
    min_margin : float or None
        NCF margin ``b(G, H Fs)`` of the nominal loop.
    max_hf_gain : float or None
        Largest ``|x_c / x_m|`` of the discrete controller from ``hf_band_hz`` to ``fs/2``.
    hf_band_hz : float
    stable_controller : bool
        Require the discrete controller's own poles inside the unit circle.
    chirp_s : float
        Duration of the tracking chirp (seed: 0.3 in, 0-10 Hz; 20 s by default).
    """

    max_tracking_error_pct: float | None = None
    min_margin: float | None = None
    max_hf_gain: float | None = None
    hf_band_hz: float = 100.0
    stable_controller: bool = True
    chirp_s: float = 20.0


@dataclass(frozen=True)
class RobustDesignProblem:
    """What to design for (module docstring).

    Attributes
    ----------
    plant : control.LTI
        Nominal plant (square; the design model unless ``design_point`` is searched).
    family : callable
        ``value -> Partition`` (e.g. ``Partition.table_7_1``); picklable for process executors.
    values : ndarray
        The family's sweep, in order of increasing difficulty (frequencies upward, masses
        downward).
    scenarios : tuple of Scenario
    constraints : DesignConstraints
    knobs : dict
        Name -> :class:`Knob` of the searched settings (default :data:`KNOBS`).
    fixed : dict
        Settings held fixed (any knob name, plus ``order`` and ``prewarp_hz``).
    design_family : callable or None
        ``value -> plant`` for the ``design_point`` knob, with ``design_range``.
    design_range : tuple or None
    parameter : str
        The family's parameter with its unit.
    fs : float
    integrator : {"cr", "newmark"}
    tolerance : float or None
        Bisection tolerance of the limits (default: a quarter of the sweep step).
    """

    plant: control.LTI
    family: Callable
    values: np.ndarray
    scenarios: tuple
    constraints: DesignConstraints = field(default_factory=DesignConstraints)
    knobs: dict = field(default_factory=lambda: dict(KNOBS))
    fixed: dict = field(default_factory=dict)
    design_family: Callable | None = None
    design_range: tuple | None = None
    parameter: str = "reference frequency (Hz)"
    fs: float = 1024.0
    integrator: str = "cr"
    tolerance: float | None = None

    def __post_init__(self):
        P = as_statespace(self.plant, "plant", square=True)
        v = np.atleast_1d(np.asarray(self.values, dtype=float))
        if v.ndim != 1 or v.size < 2 or not np.all(np.isfinite(v)):
            raise ParameterError("values", "the family's sweep needs at least two finite values")
        object.__setattr__(self, "values", v)
        if not self.scenarios:
            raise ParameterError("scenarios", "give at least one scenario (the nominal plant)")
        for s in self.scenarios:
            if not isinstance(s, Scenario):
                raise ParameterError("scenarios", f"expected Scenario objects, got {type(s).__name__}")
            S = control.ss(s.plant)
            if (S.ninputs, S.noutputs) != (P.ninputs, P.noutputs):
                raise ParameterError("scenarios", f"{s.label}: the plant must be {P.noutputs}x{P.ninputs} "
                                                  "like the nominal")
            if s.required is not None and (s.required - v[0]) * (v[-1] - v[0]) <= 0:
                raise ParameterError("scenarios", f"{s.label}: the required limit {s.required:g} must lie "
                                                  f"past the first sweep value {v[0]:g}")
        nyq = 0.45 * self.fs
        knobs = {}
        for name, k in self.knobs.items():
            if name not in KNOBS and name != "design_point":
                raise ParameterError("knobs", f"unknown knob {name!r} (expected {sorted(KNOBS)} or "
                                              "'design_point')")
            if name.endswith("_hz"):
                k = Knob(min(k.low, nyq), min(k.high, nyq), k.log)
            if not k.low < k.high:
                raise ParameterError("knobs", f"{name}: empty range [{k.low:g}, {k.high:g}]")
            knobs[name] = k
        if self.design_family is not None:
            if self.design_range is None or not self.design_range[0] < self.design_range[1]:
                raise ParameterError("design_range", "a design family needs a range (lo < hi)")
            knobs.setdefault("design_point", Knob(*map(float, self.design_range)))
        elif "design_point" in knobs:
            raise ParameterError("knobs", "design_point needs a design_family")
        object.__setattr__(self, "knobs", knobs)
        unknown = set(self.fixed) - set(KNOBS) - {"order", "prewarp_hz", "design_point"}
        if unknown:
            raise ParameterError("fixed", f"unknown setting {sorted(unknown)[0]!r}")

    @property
    def names(self) -> tuple:
        return tuple(self.knobs)

    def settings(self, x) -> dict:
        """Knob vector (unit scale) -> settings, merged over the fixed ones and the seed's."""
        out = {**SEED_SETTINGS, **self.fixed}
        out.update({n: self.knobs[n].from_unit(float(u)) for n, u in zip(self.names, x)})
        return out

    def vector(self, settings: dict) -> np.ndarray:
        """Settings -> knob vector (clipped into the bounds)."""
        x = []
        for n in self.names:
            k = self.knobs[n]
            default = 0.5 * (k.low + k.high) if n == "design_point" else SEED_SETTINGS.get(n)
            v = settings.get(n, default)
            x.append(float(np.clip(k.to_unit(v), *k.bounds)))
        return np.array(x)


@dataclass(frozen=True)
class Evaluation:
    """One candidate: its settings, per-scenario limits and scores, constraint values.

    ``limits[i]`` is None when scenario ``i`` is unstable at the first member; ``failure`` the
    synthesis's message when the candidate could not be designed (then ``score`` is
    ``FAILED_SCORE`` and the other figures are empty).
    """

    settings: dict
    limits: tuple
    scores: tuple
    score: float
    objective: float
    constraints: dict
    violations: dict
    failure: str | None = None

    @property
    def feasible(self) -> bool:
        return self.failure is None and not self.violations

    def as_dict(self, labels=None) -> dict:
        d = {"settings": self.settings, "score": self.score, "objective": self.objective,
             "constraints": self.constraints, "violations": self.violations, "failure": self.failure}
        labels = labels or [f"scenario {i}" for i in range(len(self.limits))]
        d["limits"] = {lab: lim for lab, lim in zip(labels, self.limits)}
        return d


def _design(problem: RobustDesignProblem, s: dict) -> LoopShapingDesign:
    m = control.ss(problem.plant).ninputs
    G = problem.plant if "design_point" not in s or problem.design_family is None \
        else problem.design_family(s["design_point"])
    Gd = target_loop(s["bandwidth_hz"], s["low_hz"], s["high_hz"], channels=m)
    return loopshape(G, Gd, rolloff_hz=s["rolloff_hz"], filter_cutoff_hz=s["filter_cutoff_hz"],
                     filter_order=2, filter_damping=s["filter_damping"], gamma_factor=s["gamma_factor"],
                     fs=problem.fs, order=s.get("order"), prewarp_hz=s.get("prewarp_hz"))


def _chirp(problem: RobustDesignProblem) -> np.ndarray:
    from ..compensators.tracking import chirp
    return chirp(duration=problem.constraints.chirp_s, fs=problem.fs)[1]


def chirp_tracking_error(plant, controller, x_d) -> float:
    """E_T (eq. 6.15, percent, worst channel) of the sampled loop for the command ``x_d`` applied
    to every channel at once; ``inf`` if the tracking loop is unstable."""
    L = tracking_loop(zoh(plant, 1.0 / control.ss(controller).dt), controller)
    if L.nstates and np.max(np.abs(np.linalg.eigvals(L.A))) >= 1.0:
        return math.inf
    m = L.ninputs
    y = dlsim(L.A, L.B @ np.ones((m, 1)), L.C, L.D @ np.ones((m, 1)), x_d[None, :])
    e = np.sqrt(np.mean((y - x_d[None, :]) ** 2, axis=1) / np.mean(x_d ** 2))
    return float(100.0 * np.max(e))


def hf_command_gain(controller, band_lo_hz: float, points: int = 200) -> float:
    """Largest ``|x_c / x_m|`` (largest singular value for MIMO) of a discrete two-input
    controller from ``band_lo_hz`` to just below Nyquist."""
    K = control.ss(controller)
    fs = 1.0 / K.dt
    m = K.noutputs
    Km = control.ss(K.A, K.B[:, m:], K.C, K.D[:, m:], K.dt)
    f = np.linspace(min(band_lo_hz, 0.49 * fs), 0.499 * fs, points)
    H = Km(np.exp(2j * np.pi * f / fs))
    H = np.asarray(H).reshape(m, m, f.size) if m > 1 else np.asarray(H).reshape(1, 1, f.size)
    return float(max(np.linalg.svd(H[:, :, k], compute_uv=False)[0] for k in range(f.size)))


def _score(limit, v0: float, target: float) -> float:
    if limit is None:
        return UNSTABLE_SCORE
    return float((limit - v0) / (target - v0))


def scenario_limits(problem: RobustDesignProblem, controller, *, tolerance: float | None = None) -> tuple:
    """The predicted limit of each scenario for a discrete two-input ``controller`` (None where the
    loop is unstable at the first member of the family)."""
    from ..rths.sweep import stability_limit

    v = problem.values
    tol = tolerance or problem.tolerance or float(np.min(np.abs(np.diff(v)))) / 4
    return tuple(stability_limit(sc.plant, controller, v, problem.family, integrator=problem.integrator,
                                 delay_samples=sc.delay_samples, tolerance=tol)[0]
                 for sc in problem.scenarios)


def evaluate(problem: RobustDesignProblem, settings: dict, *, tolerance: float | None = None,
             x_d: np.ndarray | None = None, measure_all: bool = False) -> Evaluation:
    """Design one candidate and measure it (module docstring: score, constraints).

    ``measure_all`` also computes the figures no constraint asks for (tracking error, command
    gain at high frequency), for the report.
    """
    s = {**SEED_SETTINGS, **problem.fixed, **settings}
    try:
        d = _design(problem, s)
    except (NumericalError, InputError) as exc:
        return Evaluation(settings=s, limits=(), scores=(), score=FAILED_SCORE, objective=FAILED_SCORE,
                          constraints={}, violations={}, failure=str(exc))
    v = problem.values
    limits = scenario_limits(problem, d.discrete, tolerance=tolerance)
    scores = [_score(lim, v[0], v[-1] if sc.required is None else sc.required)
              for lim, sc in zip(limits, problem.scenarios)]
    c = problem.constraints
    values, viol = {"ncf_margin": d.plant_margin, "order": d.order}, {}
    Kz = d.discrete
    rho_k = float(np.max(np.abs(np.linalg.eigvals(Kz.A)))) if Kz.nstates else 0.0
    values["controller_spectral_radius"] = rho_k
    if c.stable_controller and rho_k >= 1.0:
        viol["controller_spectral_radius"] = rho_k - 1.0 + 1e-3
    if c.max_tracking_error_pct is not None or measure_all:
        e_t = chirp_tracking_error(problem.plant, Kz, _chirp(problem) if x_d is None else x_d)
        values["tracking_error_pct"] = e_t
        if c.max_tracking_error_pct is not None and e_t > c.max_tracking_error_pct:
            viol["tracking_error_pct"] = min(e_t / c.max_tracking_error_pct - 1.0, 10.0)
    if c.min_margin is not None and d.plant_margin < c.min_margin:
        viol["ncf_margin"] = 1.0 - d.plant_margin / c.min_margin
    if c.max_hf_gain is not None or measure_all:
        g = hf_command_gain(Kz, c.hf_band_hz)
        values["hf_command_gain"] = g
        if c.max_hf_gain is not None and g > c.max_hf_gain:
            viol["hf_command_gain"] = min(g / c.max_hf_gain - 1.0, 10.0)
    # a scenario stable over the whole sweep has its limit at or beyond the sweep's end: its score
    # is a lower bound, so it only counts when every scenario is there
    open_scores = [x for x, lim in zip(scores, limits) if lim != v[-1]]
    score = float(min(open_scores or scores))
    objective = score - PENALTY * sum(viol.values())
    return Evaluation(settings=s, limits=limits, scores=tuple(scores), score=score,
                      objective=float(objective), constraints=values, violations=viol)


class _Objective:
    """Picklable ``x -> -objective`` for differential evolution (and executors)."""

    def __init__(self, problem: RobustDesignProblem):
        self.problem = problem
        self.x_d = _chirp(problem) if problem.constraints.max_tracking_error_pct is not None else None

    def __call__(self, x) -> float:
        return -evaluate(self.problem, self.problem.settings(x), x_d=self.x_d).objective


@dataclass(frozen=True)
class RobustDesign:
    """Result of :func:`optimize_design`.

    Attributes
    ----------
    design : LoopShapingDesign
        The chosen controller, verified by :func:`~.loopshape.loopshape`.
    evaluation : Evaluation
        Its figures (limits refined to the final tolerance).
    baseline : Evaluation
        The seed's hand design (:data:`SEED_SETTINGS`) measured the same way.
    labels : tuple of str
        Scenario labels (order of ``evaluation.limits``).
    binding : str
        The scenario with the smallest score: what limits the design.
    active : tuple of str
        Constraints violated or within 2% of their bound.
    timing : str
        Timing convention of the predicted limits.
    evaluations : int
        Candidates evaluated.
    history : tuple of float
        Best objective after each generation.
    """

    design: LoopShapingDesign
    evaluation: Evaluation
    baseline: Evaluation
    labels: tuple
    binding: str
    active: tuple
    timing: str
    evaluations: int
    history: tuple

    def summary(self) -> dict:
        """Plain numbers for JSON."""
        return {"settings": self.evaluation.settings, "score": self.evaluation.score,
                "limits": dict(zip(self.labels, self.evaluation.limits)),
                "baseline_limits": dict(zip(self.labels, self.baseline.limits)) if self.baseline.limits
                else None,
                "constraints": self.evaluation.constraints, "violations": self.evaluation.violations,
                "binding": self.binding, "active_constraints": list(self.active), "timing": self.timing,
                "evaluations": self.evaluations, "history": list(self.history),
                "design": self.design.summary()}


def _active(problem: RobustDesignProblem, ev: Evaluation) -> tuple:
    c, out = problem.constraints, list(ev.violations)
    pairs = (("tracking_error_pct", c.max_tracking_error_pct, 1), ("hf_command_gain", c.max_hf_gain, 1),
             ("ncf_margin", c.min_margin, -1))
    for name, bound, sign in pairs:
        if bound is not None and name not in out and name in ev.constraints:
            if sign * (ev.constraints[name] - bound) > -0.02 * abs(bound):
                out.append(name)
    return tuple(out)


def limit_blas_threads(threads: int | None = 1):
    """Context (and pool initializer) holding BLAS to ``threads`` threads (None: no limit).

    The candidates' matrices are small (tens of states), where a multithreaded BLAS spends more
    on synchronization than it gains: measured on 2 cores (benchmarks/bench_robust.py), 192
    candidates of the eq. 6.17 problem take 16.2 s with OpenBLAS's default threads and 9.6 s
    with one, and 5.3 s on two single-threaded worker processes.
    """
    from threadpoolctl import threadpool_limits
    return threadpool_limits(limits=threads, user_api="blas")


def optimize_design(problem: RobustDesignProblem, *, budget: int = 600, seed: int = 0,
                    popsize: int | None = None, executor: Executor | None = None,
                    progress: Callable | None = None, start: dict | None = None,
                    blas_threads: int | None = 1) -> RobustDesign:
    """Search the knobs by differential evolution (module docstring); verify and return the best.

    Parameters
    ----------
    problem : RobustDesignProblem
    budget : int
        Approximate number of candidates evaluated (population x generations).
    seed : int
        Seed of the search (same seed, same design).
    popsize : int or None
        Population per generation (default ``max(8, 2 * knobs)``).
    executor : concurrent.futures.Executor or None
        Evaluates each generation in parallel (``executor.map``).
    progress : callable or None
        ``progress(generation, generations, best_objective)`` after each generation.
    start : dict or None
        Settings placed in the initial population (default the seed's hand design).
    blas_threads : int or None
        BLAS threads during the search (:func:`limit_blas_threads`; worker processes forked
        by ``executor`` inherit it, or use it as their initializer).

    Raises
    ------
    NumericalError
        No candidate could be designed, or the best one fails the final verification.
    """
    from ..rths.sampled import TIMING

    if not (isinstance(budget, int) and budget >= 1):
        raise ParameterError("budget", f"must be a positive integer, got {budget!r}")
    nk = len(problem.names)
    if nk == 0:
        raise ParameterError("knobs", "nothing to search: every setting is fixed")
    pop = popsize or max(8, 2 * nk)
    generations = max(1, budget // pop - 1)
    bounds = [problem.knobs[n].bounds for n in problem.names]
    lo, hi = np.array(bounds).T
    init = lo + (hi - lo) * scipy.stats.qmc.LatinHypercube(d=nk, seed=seed).random(pop)
    init[0] = problem.vector(start or SEED_SETTINGS)
    objective = _Objective(problem)
    history: list[float] = []

    def callback(intermediate_result):
        history.append(-float(intermediate_result.fun))
        if progress is not None:
            progress(len(history), generations, history[-1])

    def parallel(func, xs):                # chunks: the objective is pickled once per chunk
        xs = list(xs)
        return list(executor.map(func, xs, chunksize=max(1, len(xs) // 8)))

    workers = 1 if executor is None else parallel
    with limit_blas_threads(blas_threads):
        res = scipy.optimize.differential_evolution(
            objective, bounds, maxiter=generations, popsize=1, init=init, seed=seed, polish=False,
            tol=0.0, atol=0.0, mutation=(0.5, 1.0), recombination=0.7, updating="deferred",
            workers=workers, callback=callback)
    x_d = objective.x_d
    fine = (problem.tolerance or float(np.min(np.abs(np.diff(problem.values))))) / 16
    if x_d is None:
        x_d = _chirp(problem)
    best = evaluate(problem, problem.settings(res.x), tolerance=fine, x_d=x_d, measure_all=True)
    if best.failure is not None:
        raise NumericalError(f"no candidate could be designed: {best.failure}")
    baseline = evaluate(problem, {**SEED_SETTINGS, **({"design_point": _nominal_point(problem)}
                                                       if problem.design_family else {})},
                        tolerance=fine, x_d=x_d, measure_all=True)
    design = _design(problem, best.settings)
    labels = tuple(s.label for s in problem.scenarios)
    capped = [lim == problem.values[-1] for lim in best.limits]
    if all(capped):
        binding = "none: every scenario is stable over the whole sweep"
    else:
        binding = labels[min((i for i in range(len(labels)) if not capped[i]), key=lambda i: best.scores[i])]
    return RobustDesign(design=design, evaluation=best, baseline=baseline, labels=labels, binding=binding,
                        active=_active(problem, best), timing=TIMING[problem.integrator],
                        evaluations=int(res.nfev), history=tuple(history))


def _nominal_point(problem: RobustDesignProblem) -> float:
    lo, hi = problem.design_range
    return float(np.clip(1.0, lo, hi)) if lo <= 1.0 <= hi else 0.5 * (lo + hi)


def knob_sensitivity(problem: RobustDesignProblem, settings: dict, points: int = 9) -> dict:
    """The predicted limits against each knob, the others held at ``settings``.

    Returns ``{knob: {"values": [...], "limits": [[per scenario] per value]}}`` (None where the
    candidate is unstable at the first member or cannot be designed): the data of the plot of
    predicted stability limit against each knob.
    """
    if not (isinstance(points, int) and points >= 2):
        raise ParameterError("points", f"must be an integer >= 2, got {points!r}")
    out = {}
    x_d = _chirp(problem) if problem.constraints.max_tracking_error_pct is not None else None
    for n in problem.names:
        k = problem.knobs[n]
        grid = np.linspace(*k.bounds, points)
        vals = [k.from_unit(u) for u in grid]
        lims = []
        for val in vals:
            ev = evaluate(problem, {**settings, n: val}, x_d=x_d)
            lims.append(list(ev.limits) if ev.failure is None else [None] * len(problem.scenarios))
        out[n] = {"values": vals, "limits": lims, "chosen": settings.get(n)}
    return out


def rths_problem(plant, family, values, *, plant_set=None, requirements: dict | None = None,
                 constraints: DesignConstraints | None = None, parameter: str = "reference frequency (Hz)",
                 fs: float = 1024.0, integrator: str = "cr", **options) -> RobustDesignProblem:
    """Assemble the problem: the nominal plant, every member of ``plant_set`` and the nominal with
    each of the set's extra loop delays, with the required limits ``requirements`` (keys
    ``nominal``, ``set``, ``delay``; default: the set's own) and the design family of the set.

    Examples
    --------
    >>> import control
    >>> from rths_design.rths import Partition
    >>> from rths_design.uncertainty.plant_set import kp_set
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])        # seed eq. 6.17
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 2.0, 3.0], plant_set=kp_set(G, points=3),
    ...                  requirements={"nominal": 3.0, "set": 2.0})
    >>> [(s.label, s.required) for s in p.scenarios]
    [('nominal', 3.0), ('Kp x 0.830', 2.0), ('Kp x 1.170', 2.0)]
    """
    req = dict(getattr(plant_set, "requirements", {}) or {})
    req.update(requirements or {})
    sc = [Scenario("nominal", plant, 0, req.get("nominal"))]
    fam = rng = None
    if plant_set is not None:
        sc += [Scenario(lab, G, 0, req.get("set")) for lab, G in zip(plant_set.labels, plant_set.plants)]
        sc += [Scenario(f"nominal, +{d} sample{'s' if d > 1 else ''}", plant, int(d), req.get("delay"))
               for d in plant_set.extra_delay_samples]
        fam, rng = plant_set.design_family, plant_set.design_range
        if constraints is None and plant_set.constraints:
            constraints = DesignConstraints(**plant_set.constraints)
    return RobustDesignProblem(plant=plant, family=family, values=np.asarray(values, dtype=float),
                               scenarios=tuple(sc), constraints=constraints or DesignConstraints(),
                               design_family=fam, design_range=rng, parameter=parameter, fs=fs,
                               integrator=integrator, **options)
