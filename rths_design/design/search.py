"""RTHS-aware robust design, the search: differential evolution over the knobs, and the result.

The problem, the score and the constraints are defined in :mod:`rths_design.design.problem`.
"""

from __future__ import annotations

import dataclasses
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.optimize
import scipy.stats
from threadpoolctl import threadpool_limits

from ..exceptions import NumericalError, ParameterError
from ..parallel import as_executor, executor_width, map_ordered
from ..rths.sampled import TIMING
from ..synthesis.loopshape import LoopShapingDesign
from .evaluation import Evaluation, _chirp, _design, evaluate
from .problem import SEED_SETTINGS, RobustDesignProblem

__all__ = ["RobustDesign", "optimize_design", "knob_sensitivity", "limit_blas_threads", "pareto_front",
           "PARETO_AXES"]


class _Objective:
    """Picklable ``x -> -objective`` for differential evolution (and executors); ``evaluation(x)``
    the whole :class:`Evaluation` (every figure measured when ``measure_all``: the Pareto front)."""

    def __init__(self, problem: RobustDesignProblem, measure_all: bool = False):
        self.problem, self.measure_all = problem, measure_all
        c = problem.constraints
        self.x_d = _chirp(problem) if c.max_tracking_error_pct is not None or measure_all else None

    def __call__(self, x) -> float:
        return -evaluate(self.problem, self.problem.settings(x), x_d=self.x_d).objective

    def evaluation(self, x) -> Evaluation:
        return evaluate(self.problem, self.problem.settings(x), x_d=self.x_d, measure_all=self.measure_all)


#: The Pareto front's figures: the row's key, the Evaluation's constraint key (None: the worst
#: limit, from the limits), +1 maximized / -1 minimized.
PARETO_AXES = (("worst_limit", None, 1), ("noise_gain", "hf_command_gain", -1), ("ncf_margin", "ncf_margin", 1),
               ("tracking_error_pct", "tracking_error_pct", -1))


def pareto_front(problem: RobustDesignProblem, evaluations) -> list:
    """The non-dominated candidates over (worst predicted limit, noise gain ``|x_c/x_m|`` above the
    band, NCF margin, chirp E_T), best worst limit first.

    The worst limit is the smallest scenario limit in the family's direction (a scenario unstable
    at the first member counts as the first sweep value); a candidate that could not be designed,
    or lacks a figure, is left out. A candidate dominates another when it is at least as good in
    every figure and better in one; constraint violations are not filtered out, so the front shows
    what a constraint costs.

    Parameters
    ----------
    problem : RobustDesignProblem
    evaluations : iterable of Evaluation
        Candidates measured with ``measure_all`` (``optimize_design(pareto=True)`` keeps them).

    Returns
    -------
    list of dict
        ``{"worst_limit", "noise_gain", "ncf_margin", "tracking_error_pct", "feasible", "settings"}``.

    Examples
    --------
    >>> import control
    >>> from rths_design.design import SEED_SETTINGS, rths_problem, evaluate
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0])
    >>> evs = [evaluate(p, {**SEED_SETTINGS, "filter_cutoff_hz": fc}, measure_all=True) for fc in (30.0, 50.0, 80.0)]
    >>> [(r["worst_limit"], round(r["noise_gain"], 2)) for r in pareto_front(p, evs)]   # 80 Hz: dominated
    [(16.25, 3.7), (5.5, 9.38)]
    """
    v0, sign = problem.values[0], float(np.sign(problem.values[-1] - problem.values[0]))
    rows, keys = [], []
    for ev in evaluations:
        c = ev.constraints
        if ev.failure is not None or any(k is not None and k not in c for _, k, _ in PARETO_AXES):
            continue
        lims = [v0 if lim is None else lim for lim in ev.limits]
        worst = min(lims, key=lambda x: sign * (x - v0))
        row = {name: float(worst if k is None else c[k]) for name, k, _ in PARETO_AXES}
        key = np.array([(sign if k is None else sense) * row[name] for name, k, sense in PARETO_AXES])
        row.update(feasible=ev.feasible, settings=ev.settings)
        if np.all(np.isfinite(key)):
            rows.append(row)
            keys.append(key)
    if not rows:
        return []
    K = np.array(keys)
    ge = np.all(K[:, None, :] >= K[None, :, :], axis=2)          # ge[i, j]: i at least as good as j
    gt = np.any(K[:, None, :] > K[None, :, :], axis=2)
    dominated = np.any(ge & gt, axis=0)
    front, seen = [], set()
    for i in np.flatnonzero(~dominated):
        sig = tuple(np.round(K[i], 12))
        if sig not in seen:                                      # the same figures twice: one row
            seen.add(sig)
            front.append(rows[i])
    return sorted(front, key=lambda r: (-sign * r["worst_limit"], r["noise_gain"]))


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

    Examples
    --------
    A search of two knobs over the smallest population (5) for one generation:

    >>> import control
    >>> from rths_design.design import KNOBS, DesignConstraints, rths_problem
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0},
    ...                  constraints=DesignConstraints(chirp_s=2.0),
    ...                  knobs={k: KNOBS[k] for k in ("bandwidth_hz", "gamma_factor")})
    >>> d = optimize_design(p, budget=10, popsize=5)
    >>> d.evaluation.limits, d.baseline.limits, d.binding             # Hz; seed hand design: 16.25
    ((17.5,), (16.25,), 'nominal')
    >>> d.evaluations, round(d.evaluation.settings["bandwidth_hz"], 2), d.design.order
    (10, 57.0, 10)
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
    pareto: tuple = ()

    def report_lines(self, problem: RobustDesignProblem) -> list:
        """The lines ``rths-design design --optimize`` prints: the settings, each scenario's predicted
        limit beside the seed hand design's, the constraints, what binds."""
        ev, last = self.evaluation, problem.values[-1]
        lines = ["  chosen settings: " + ", ".join(f"{k} {v:.4g}" for k, v in ev.settings.items()
                                                   if isinstance(v, float)),
                 f"  predicted limits ({self.timing}); required in brackets; seed hand design:"]
        for i, sc in enumerate(problem.scenarios):
            lim = ev.limits[i]
            base = self.baseline.limits[i] if self.baseline.limits else None
            shown = "unstable" if lim is None else f"{lim:9.4g}" + (" (whole sweep)" if lim == last else "")
            lines.append(f"    {sc.label:<28} " + shown + (f" [{sc.required:g}]" if sc.required is not None else "")
                         + "   seed: " + (f"{base:.4g}" if base is not None else "unstable"))
        c = ev.constraints
        lines.append(f"  tracking error {c.get('tracking_error_pct', float('nan')):.3f}% (chirp 0.3 in, 0-10 Hz); "
                     f"NCF margin {c['ncf_margin']:.4f}; command gain above {problem.constraints.hf_band_hz:g} Hz "
                     f"{c.get('hf_command_gain', float('nan')):.4g}; controller {c['order']} states")
        if problem.structure == "ff-lqg":
            lines.append(f"  structure ff-lqg: model-inverse feedforward (roll-off "
                         f"{ev.settings['ff_rolloff_hz']:.4g} Hz, lead {ev.settings['ff_lead_ms']:.3g} ms) with LQG feedback (q {ev.settings['lqg_q']:.3g}, "
                         f"r {ev.settings['lqg_r']:.3g}); |x_c/x_d| above {problem.constraints.hf_band_hz:g} Hz "
                         f"{c.get('ff_command_gain', float('nan')):.4g}")
        if problem.structure == "2dof":
            lines.append(f"  structure 2dof: model-following feedforward (weight {ev.settings['ff_weight']:.3g}, "
                         f"roll-off {ev.settings['ff_rolloff_hz']:.4g} Hz, lead {ev.settings['ff_lead_ms']:.3g} ms); "
                         f"|x_c/x_d| above {problem.constraints.hf_band_hz:g} Hz "
                         f"{c.get('ff_command_gain', float('nan')):.4g}")
        if "command_stroke_in" in c:
            lines.append(f"  chirp command: largest |x_c| {c['command_stroke_in']:.4g} in, largest rate "
                         f"{c['command_velocity_in_s']:.4g} in/s")
        lines.append(f"  limited by: {self.binding}" + (f"; active constraints: {', '.join(self.active)}"
                                                         if self.active else "; no constraint active"))
        lines.append("  constraints: " + _constraint_text(problem.constraints))
        if ev.violations:
            lines.append("  WARNING: constraints not met: " + ", ".join(f"{k} ({v:.3g} over)"
                                                                        for k, v in ev.violations.items()))
        return lines

    def pareto_lines(self, parameter: str, rows: int = 12) -> list:
        """The Pareto front as ``design --optimize --pareto`` prints it (at most ``rows`` rows)."""
        front = list(self.pareto)
        lines = [f"  Pareto front: {len(front)} non-dominated of {self.evaluations} candidates ({parameter}; "
                 "'*' violates a constraint):",
                 "       worst limit   noise gain   NCF margin   chirp E_T %"]
        step = max(1, -(-len(front) // rows))
        for row in front[::step]:
            lines.append(f"    {'*' if not row['feasible'] else ' '} {row['worst_limit']:11.4g}   "
                         f"{row['noise_gain']:10.4g}   {row['ncf_margin']:10.4f}   {row['tracking_error_pct']:11.3f}")
        if step > 1:
            lines.append(f"    (one row in {step} shown; all in the JSON)")
        return lines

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


def _constraint_text(c) -> str:
    """What the search was held to, in one line."""
    parts = [f"NCF margin >= {c.min_margin:g}" if c.min_margin is not None else "no margin floor",
             f"|x_c/x_m| above {c.hf_band_hz:g} Hz <= {c.max_hf_gain:g}" if c.max_hf_gain is not None
             else "no command-gain bound",
             "stable controller" if c.stable_controller else "controller stability not required"]
    if c.max_tracking_error_pct is not None:
        parts.append(f"chirp E_T <= {c.max_tracking_error_pct:g}%")
    if c.max_stroke_in is not None:
        parts.append(f"|x_c| <= {c.max_stroke_in:g} in")
    if c.max_velocity_in_s is not None:
        parts.append(f"x_c rate <= {c.max_velocity_in_s:g} in/s")
    if c.max_ff_gain is not None:
        parts.append(f"|x_c/x_d| above {c.hf_band_hz:g} Hz <= {c.max_ff_gain:g}")
    return ", ".join(parts)


def _active(problem: RobustDesignProblem, ev: Evaluation) -> tuple:
    c, out = problem.constraints, list(ev.violations)
    pairs = (("tracking_error_pct", c.max_tracking_error_pct, 1), ("hf_command_gain", c.max_hf_gain, 1),
             ("ff_command_gain", c.max_ff_gain, 1),
             ("ncf_margin", c.min_margin, -1), ("command_stroke_in", c.max_stroke_in, 1),
             ("command_velocity_in_s", c.max_velocity_in_s, 1))
    for name, bound, sign in pairs:
        if bound is not None and name not in out and name in ev.constraints:
            if sign * (ev.constraints[name] - bound) > -0.02 * abs(bound):
                out.append(name)
    return tuple(out)


def limit_blas_threads(threads: int | None = 1):
    """Context (and pool initializer) holding BLAS to ``threads`` threads (None: no limit).

    The candidates' matrices are small (tens of states), where a multithreaded BLAS spends more
    on synchronization than it gains: measured on 2 cores (benchmarks/bench_robust.py), 192
    candidates of the eq. (6.17) problem take 16.2 s with OpenBLAS's default threads and 9.6 s
    with one, and 5.3 s on two single-threaded worker processes.

    Parameters
    ----------
    threads : int or None
        BLAS threads inside the context (None: leave the library's default).

    Returns
    -------
    threadpoolctl.threadpool_limits
        A context manager (the limit also holds from the call on, until its ``restore_original_limits``).

    Examples
    --------
    >>> from threadpoolctl import threadpool_info
    >>> with limit_blas_threads(1):
    ...     print({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})
    {1}
    """
    return threadpool_limits(limits=threads, user_api="blas")


def optimize_design(problem: RobustDesignProblem, *, budget: int = 600, seed: int = 0,
                    popsize: int | None = None, executor: Executor | None = None,
                    progress: Callable | None = None, start: dict | None = None,
                    blas_threads: int | None = 1, pareto: bool = False) -> RobustDesign:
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
    executor : concurrent.futures.Executor, dask.distributed.Client or None
        Evaluates each generation in parallel (:func:`rths_design.parallel.map_ordered`, two
        chunks of candidates per worker).
    progress : callable or None
        ``progress(generation, generations, best_objective)`` after each generation.
    start : dict or None
        Settings placed in the initial population (default the seed's hand design).
    blas_threads : int or None
        BLAS threads during the search (:func:`limit_blas_threads`; worker processes forked
        by ``executor`` inherit it, or use it as their initializer).
    pareto : bool
        Measure every figure of every candidate (the chirp and both command gains) and keep the
        :func:`pareto_front` of all the candidates evaluated (``RobustDesign.pareto``). The search
        itself is the same: the same candidates, the same design.

    Returns
    -------
    RobustDesign
        The best candidate re-evaluated with a finer bisection (1/16 of the sweep step), the seed's
        hand design measured the same way, what binds and the search history.

    Raises
    ------
    NumericalError
        No candidate could be designed, the best one fails the final verification, or a stable
        controller is required and the best candidate's is unstable (then none evaluated was both
        stable and within the other bounds' penalty of it).

    Examples
    --------
    >>> import control
    >>> from rths_design.design import KNOBS, DesignConstraints, rths_problem
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0},
    ...                  constraints=DesignConstraints(chirp_s=2.0),
    ...                  knobs={k: KNOBS[k] for k in ("bandwidth_hz", "gamma_factor")})
    >>> gens = []
    >>> d = optimize_design(p, budget=10, popsize=5, seed=0,
    ...                     progress=lambda g, n, best: gens.append((g, n, round(best, 4))))
    >>> gens, d.evaluation.limits                                     # the required 20 Hz not yet reached
    ([(1, 1, 0.8684)], (17.5,))
    """
    if not (isinstance(budget, int) and budget >= 1):
        raise ParameterError("budget", f"must be a positive integer, got {budget!r}")
    nk = len(problem.names)
    if nk == 0:
        raise ParameterError("knobs", "nothing to search: every setting is fixed")
    if popsize is not None and not (isinstance(popsize, int) and popsize >= 5):
        raise ParameterError("popsize", f"must be an integer >= 5 (differential evolution's least), got {popsize!r}")
    pop = popsize or max(8, 2 * nk)
    generations = max(1, budget // pop - 1)
    bounds = [problem.knobs[n].bounds for n in problem.names]
    lo, hi = np.array(bounds).T
    init = lo + (hi - lo) * scipy.stats.qmc.LatinHypercube(d=nk, seed=seed).random(pop)
    init[0] = problem.vector(start or SEED_SETTINGS)
    objective = _Objective(problem, measure_all=pareto)
    history: list[float] = []
    measured: list = []

    def callback(intermediate_result):
        history.append(-float(intermediate_result.fun))
        if progress is not None:
            progress(len(history), generations, history[-1])

    def parallel(func, xs):                # chunks: the objective is shipped once per chunk
        xs = list(xs)
        chunksize = max(1, len(xs) // (2 * width))
        if not pareto:
            return map_ordered(func, xs, executor, chunksize=chunksize)
        evs = map_ordered(objective.evaluation, xs, executor, chunksize=chunksize)
        measured.extend(evs)               # the same objectives, every Evaluation kept
        return [-ev.objective for ev in evs]

    executor = as_executor(executor)
    width = executor_width(executor)
    workers = 1 if executor is None and not pareto else parallel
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
    if "controller_spectral_radius" in best.violations:      # the hardware defaults forbid exporting it
        raise NumericalError(f"the best of {int(res.nfev)} candidates has an unstable controller (spectral radius "
                             f"{best.constraints['controller_spectral_radius']:.6f}; any stable one would rank above "
                             "it): raise the budget or change the knobs' ranges (stable_controller = false lifts "
                             "the requirement)")
    baseline = evaluate(_seed_problem(problem), {**SEED_SETTINGS, **({"design_point": _nominal_point(problem)}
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
                        evaluations=int(res.nfev), history=tuple(history),
                        pareto=tuple(pareto_front(problem, measured)) if pareto else ())


def _seed_problem(problem: RobustDesignProblem) -> RobustDesignProblem:
    """The problem the seed's hand design is measured on: itself, or for the feedforward-LQG
    structure (no loop-shaping knob) the same scenarios with the loop-shaping feedback."""
    if problem.structure != "ff-lqg":
        return problem
    return dataclasses.replace(problem, structure="1dof",
                               knobs={n: k for n, k in problem.knobs.items() if n == "design_point"},
                               fixed={n: v for n, v in problem.fixed.items() if n in ("order", "prewarp_hz")})


def _nominal_point(problem: RobustDesignProblem) -> float:
    lo, hi = problem.design_range
    return float(np.clip(1.0, lo, hi)) if lo <= 1.0 <= hi else 0.5 * (lo + hi)


def knob_sensitivity(problem: RobustDesignProblem, settings: dict, points: int = 9) -> dict:
    """The predicted limits against each knob, the others held at ``settings``.

    Returns ``{knob: {"values": [...], "limits": [[per scenario] per value]}}`` (None where the
    candidate is unstable at the first member or cannot be designed): the data of the plot of
    predicted stability limit against each knob.

    Parameters
    ----------
    problem : RobustDesignProblem
        Its knobs are varied one at a time over their whole range.
    settings : dict
        The design the other knobs are held at (e.g. ``RobustDesign.evaluation.settings``).
    points : int
        Values per knob (at least 2; evenly spaced, on a log scale for the frequencies).

    Returns
    -------
    dict
        ``knob -> {"values": [...], "limits": [[per scenario] per value], "chosen": settings[knob]}``.

    Examples
    --------
    >>> import control
    >>> from rths_design.design import KNOBS, DesignConstraints, rths_problem
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0},
    ...                  constraints=DesignConstraints(chirp_s=2.0),
    ...                  knobs={k: KNOBS[k] for k in ("bandwidth_hz", "gamma_factor")})
    >>> from rths_design.design import SEED_SETTINGS
    >>> ks = knob_sensitivity(p, SEED_SETTINGS, points=2)
    >>> [round(float(v), 2) for v in ks["gamma_factor"]["values"]], ks["gamma_factor"]["limits"]
    ([1.05, 3.0], [[15.0], [3.25]])
    >>> ks["bandwidth_hz"]["limits"], ks["bandwidth_hz"]["chosen"]     # 250 Hz: unstable at 1 Hz
    ([[1.0], [None]], 60.51)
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
