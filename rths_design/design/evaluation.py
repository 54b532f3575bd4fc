"""RTHS-aware robust design, one candidate: design it, predict its limits, measure its constraints.

The score and the constraints are defined in :mod:`rths_design.design.problem`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control
import numpy as np

from ..delays import delayed_discrete
from ..exceptions import InputError, NumericalError, SimulationDiverged
from ..lti import band_gain, tracking_loop
from ..plants.model import Model, linear_parts
from ..rths.sweep import stability_limit
from ..signals import chirp
from ..simulate.tracking import simulate_tracking
from ..synthesis.discretize import zoh
from ..synthesis.feedforward_lqg import FeedforwardLqgDesign, feedforward_lqg
from ..synthesis.loopshape import LoopShapingDesign, loopshape
from ..synthesis.shapes import target_loop
from ..synthesis.twodof import feedforward_gain, two_degree_of_freedom
from .problem import RobustDesignProblem

__all__ = ["Evaluation", "evaluate", "scenario_limits", "frozen_limits", "chirp_tracking_error", "hf_command_gain",
           "PENALTY", "FAILED_SCORE", "UNSTABLE_SCORE"]

PENALTY = 10.0
FAILED_SCORE = -10.0
UNSTABLE_SCORE = -1.0


@dataclass(frozen=True)
class Evaluation:
    """One candidate: its settings, per-scenario limits and scores, constraint values.

    ``limits[i]`` is None when scenario ``i`` is unstable at the first member; ``failure`` the
    synthesis's message when the candidate could not be designed (then ``score`` is
    ``FAILED_SCORE`` and the other figures are empty).

    Attributes
    ----------
    settings : dict
        All settings of the candidate (the seed's, the problem's fixed ones and the given ones).
    limits : tuple of (float or None)
        Predicted limit per scenario (family unit).
    scores : tuple of float
        Per scenario: ``(limit - v0) / (required - v0)``, or ``UNSTABLE_SCORE``.
    score : float
        The smallest scenario score (scenarios stable over the whole sweep left out unless all are).
    objective : float
        ``score - PENALTY x`` the sum of the relative violations (what the search maximizes).
    constraints : dict
        Measured figures: ``ncf_margin``, ``order``, ``controller_spectral_radius`` and, when
        constrained or asked for, ``tracking_error_pct`` and ``hf_command_gain``.
    violations : dict
        Relative violation of each violated constraint (an unstable controller's is its spectral
        radius: at least 1, see :mod:`~rths_design.design.problem`).
    failure : str or None
        The synthesis's message when the candidate could not be designed.

    Examples
    --------
    >>> import control
    >>> from rths_design.design import SEED_SETTINGS, rths_problem
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> from rths_design.design import DesignConstraints
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0},
    ...                  constraints=DesignConstraints(max_tracking_error_pct=2.0, chirp_s=2.0))
    >>> ev = evaluate(p, SEED_SETTINGS)                               # the seed's hand design
    >>> ev.limits, round(ev.score, 4), ev.feasible
    ((16.25,), 0.8026, False)
    >>> round(ev.constraints["tracking_error_pct"], 2), round(ev.violations["tracking_error_pct"], 3)
    (2.56, 0.282)
    >>> evaluate(p, {"gamma_factor": 0.5}).failure
    'gamma_factor: must be a number in (1, 1e6], got 0.5'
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


def _design(problem: RobustDesignProblem, s: dict) -> LoopShapingDesign | FeedforwardLqgDesign:
    m = linear_parts(problem.plant)[0].ninputs
    G = problem.plant if "design_point" not in s or problem.design_family is None \
        else problem.design_family(s["design_point"])
    if problem.structure == "ff-lqg":
        return feedforward_lqg(G, rolloff_hz=s["ff_rolloff_hz"], lead_ms=s["ff_lead_ms"], q=s["lqg_q"],
                               r=s["lqg_r"], fs=problem.fs)
    Gd = target_loop(s["bandwidth_hz"], s["low_hz"], s["high_hz"], channels=m)
    d = loopshape(G, Gd, rolloff_hz=s["rolloff_hz"], filter_cutoff_hz=s["filter_cutoff_hz"],
                  filter_order=2, filter_damping=s["filter_damping"], gamma_factor=s["gamma_factor"],
                  fs=problem.fs, order=s.get("order"), prewarp_hz=s.get("prewarp_hz"))
    if problem.structure == "2dof":
        d = two_degree_of_freedom(d, rolloff_hz=s["ff_rolloff_hz"], lead_ms=s["ff_lead_ms"], weight=s["ff_weight"])
    return d


def _chirp(problem: RobustDesignProblem) -> np.ndarray:
    return chirp(duration=problem.constraints.chirp_s, fs=problem.fs)[1]


def chirp_tracking_error(plant, controller, x_d) -> float:
    """E_T (eq. (6.15), percent, worst channel) of the sampled loop for the command ``x_d`` applied
    to every channel at once (:func:`~rths_design.simulate.simulate_tracking`, linear back end);
    ``inf`` if the tracking loop is unstable.

    Parameters
    ----------
    plant : control.LTI or Model
        Continuous plant ``x_c -> x_m`` (behind a zero-order hold at the controller's rate); a
        Model's linear plant and delays (a physical model's eq. (4.6)).
    controller : control.StateSpace
        Discrete two-input controller.
    x_d : ndarray
        The command, ``(N,)``, at the controller's rate.

    Returns
    -------
    float

    Examples
    --------
    >>> import control
    >>> from rths_design.signals import chirp
    >>> from rths_design.synthesis.compensators import inverse_compensator
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])       # seed eq. (6.17)
    >>> round(chirp_tracking_error(G, inverse_compensator(15), chirp()[1]), 2)   # seed Table 6.3
    7.47
    """
    return chirp_tracking(plant, controller, x_d)[0]


def chirp_tracking(plant, controller, x_d) -> tuple[float, float, float]:
    """``(E_T %, largest |x_c| in, largest |x_c| rate in/s)`` of the sampled tracking loop for the
    command ``x_d`` on every channel (as :func:`chirp_tracking_error`); ``inf`` for all three if
    the loop is unstable. The rate is ``max |x_c[k] - x_c[k-1]| fs``: the velocity the servo-valve
    is asked for."""
    K = control.ss(controller)
    P, delays = linear_parts(plant)
    L = tracking_loop(delayed_discrete(P, delays, 1.0 / K.dt) if np.any(delays) else zoh(P, 1.0 / K.dt), K)
    if L.nstates and np.max(np.abs(np.linalg.eigvals(L.A))) >= 1.0:
        return math.inf, math.inf, math.inf
    x_d = np.asarray(x_d, dtype=float)
    t = np.arange(x_d.size) * K.dt
    X = np.tile(x_d, (L.ninputs, 1)) if L.ninputs > 1 else x_d
    try:
        lin = Model(P, input_delay=tuple(delays)) if np.any(delays) else P   # a physical model: eq. (4.6)
        r = simulate_tracking(lin, K, t, X, backend="linear")
    except SimulationDiverged:
        return math.inf, math.inf, math.inf
    xc = np.atleast_2d(r.x_c)
    rate = float(np.max(np.abs(np.diff(xc, axis=1)))) / K.dt if xc.shape[1] > 1 else 0.0
    return r.e_t, float(np.max(np.abs(xc))), rate


def hf_command_gain(controller, band_lo_hz: float, points: int = 200) -> float:
    """Largest ``|x_c / x_m|`` (largest singular value for MIMO) of a discrete two-input
    controller from ``band_lo_hz`` to just below Nyquist.

    Parameters
    ----------
    controller : control.StateSpace
        Discrete controller ``[x_d; x_m] -> x_c``.
    band_lo_hz : float
        Lower end of the band (Hz), clipped to ``0.49 fs``.
    points : int
        Frequencies of the linear grid up to ``0.499 fs``.

    Returns
    -------
    float
        The largest gain from the measured displacement to the command (in/in): sensor noise
        into the valve (seed Fig. 6.3).

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> round(hf_command_gain(K, 100.0), 3), round(hf_command_gain(K, 300.0), 3)
    (3.703, 1.686)
    """
    K = control.ss(controller)
    m = K.noutputs
    return band_gain(control.ss(K.A, K.B[:, m:], K.C, K.D[:, m:], K.dt), band_lo_hz, points)


def _score(limit, v0: float, target: float) -> float:
    if limit is None:
        return UNSTABLE_SCORE
    return float((limit - v0) / (target - v0))


def scenario_limits(problem: RobustDesignProblem, controller, *, tolerance: float | None = None) -> tuple:
    """The predicted limit of each scenario for a discrete two-input ``controller`` (None where the
    loop is unstable at the first member of the family).

    Parameters
    ----------
    problem : RobustDesignProblem
        The scenarios, the family and its sweep.
    controller : control.StateSpace
        Discrete controller ``[x_d; x_m] -> x_c`` at ``problem.fs``.
    tolerance : float, optional
        Bisection tolerance (default: the problem's, else a quarter of the smallest sweep step).

    Returns
    -------
    tuple of (float or None)
        One :func:`~rths_design.rths.stability_limit` per scenario, in scenario order.

    Examples
    --------
    >>> import control
    >>> from rths_design.design import SEED_SETTINGS, rths_problem
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> from rths_design.synthesis import loopshape
    >>> from rths_design.uncertainty.plant_set import kp_set
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], plant_set=kp_set(G, points=3))
    >>> [s.label for s in p.scenarios]
    ['nominal', 'Kp x 0.830', 'Kp x 1.170']
    >>> scenario_limits(p, loopshape(G).discrete)            # seed design: unstable for Kp x 1.17
    (16.25, 16.25, None)
    """
    v = problem.values
    tol = tolerance or problem.tolerance or float(np.min(np.abs(np.diff(v)))) / 4
    return tuple(stability_limit(sc.plant, controller, v, problem.family, integrator=problem.integrator,
                                 delay_samples=sc.delay_samples, tolerance=tol)[0]
                 for sc in problem.scenarios)


def frozen_limits(problem: RobustDesignProblem, controller, x_d=None, *, tolerance: float | None = None) -> tuple:
    """The predicted limits of an adaptive compensator: each scenario with the coefficients it
    converged to on that scenario's plant.

    For each scenario the compensator is reset and run adapting on the scenario's plant (its
    extra loop delay as an input delay) over ``x_d`` by the step-by-step tracking simulator; its
    linear form at the final coefficients (``controller.frozen()``) is then predicted on the
    scenario like any linear controller. **Decision**: the sampled-data analysis holds for a
    linear time-invariant loop, so an adaptive compensator is analysed frozen where it settles;
    whether the adaptation itself keeps the loop stable is the simulator's to show.

    Parameters
    ----------
    problem : RobustDesignProblem
        The scenarios, the family and its sweep.
    controller : AdaptiveInverse
        An adaptive compensator with ``reset``, ``step`` and ``frozen`` (e.g.
        :class:`~rths_design.compensators.AdaptiveTimeSeries`) at ``problem.fs``.
    x_d : ndarray, optional
        The command it adapts on (default: the problem's chirp).
    tolerance : float, optional
        Bisection tolerance (:func:`scenario_limits`).

    Returns
    -------
    limits : tuple of (float or None)
        One per scenario.
    coefficients : tuple of ndarray
        The frozen coefficients, one per scenario.

    Examples
    --------
    >>> import control
    >>> from rths_design.compensators import AdaptiveTimeSeries
    >>> from rths_design.design import rths_problem
    >>> from rths_design.rths import Partition
    >>> from rths_design.uncertainty.plant_set import kp_set
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, np.arange(1.0, 51.0), plant_set=kp_set(G, points=2))
    >>> lims, coef = frozen_limits(p, AdaptiveTimeSeries.from_model(G), chirp(duration=5.0)[1])
    >>> lims, [round(float(c[1]) * 1e3, 2) for c in coef]              # Hz; a1 (ms) on each plant
    ((40.5, 40.5, 40.5), [13.71, 16.42, 11.79])
    """
    from ..compensators.adaptive_series import AdaptiveInverse

    if not isinstance(controller, AdaptiveInverse):
        raise InputError(f"frozen_limits needs an adaptive compensator, got {type(controller).__name__}")
    if abs(controller.fs - problem.fs) > 1e-9 * problem.fs:
        raise InputError(f"the compensator runs at {controller.fs:g} Hz, the problem at {problem.fs:g} Hz")
    x_d = _chirp(problem) if x_d is None else np.asarray(x_d, dtype=float)
    t = np.arange(x_d.size) / problem.fs
    limits, coefficients = [], []
    for sc in problem.scenarios:
        P = sc.plant if not sc.delay_samples else Model(linear_parts(sc.plant)[0],
                                                        input_delay=sc.delay_samples / problem.fs)
        controller.reset()
        try:
            simulate_tracking(P, controller, t, x_d)
        except SimulationDiverged:
            limits.append(None)
            coefficients.append(controller.theta.copy())
            continue
        theta = controller.theta.copy()
        single = dataclasses.replace(problem, scenarios=(sc,))
        limits.append(scenario_limits(single, controller.frozen(theta), tolerance=tolerance)[0])
        coefficients.append(theta)
    controller.reset()
    return tuple(limits), tuple(coefficients)


def evaluate(problem: RobustDesignProblem, settings: dict, *, tolerance: float | None = None,
             x_d: np.ndarray | None = None, measure_all: bool = False) -> Evaluation:
    """Design one candidate and measure it (module docstring: score, constraints).

    ``measure_all`` also computes the figures no constraint asks for (tracking error, command
    gain at high frequency), for the report.

    Parameters
    ----------
    problem : RobustDesignProblem
        Scenarios, family, constraints.
    settings : dict
        Knob values over the problem's fixed settings and :data:`SEED_SETTINGS`.
    tolerance : float, optional
        Bisection tolerance of the limits (:func:`scenario_limits`).
    x_d : ndarray, optional
        The tracking command (default: the problem's chirp).
    measure_all : bool
        Also measure the tracking error and the command gain when no constraint asks for them.

    Returns
    -------
    Evaluation
        Limits, scores, constraint figures and violations (``failure`` set when the synthesis
        rejects the candidate; it does not raise).

    Examples
    --------
    >>> import control
    >>> from rths_design.design import SEED_SETTINGS, rths_problem
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0})
    >>> ev = evaluate(p, SEED_SETTINGS)
    >>> ev.limits, round(ev.score, 4), ev.objective == ev.score          # no constraint imposed
    ((16.25,), 0.8026, True)
    >>> round(ev.constraints["ncf_margin"], 4), ev.constraints["order"]
    (0.0727, 10)
    """
    s = {**problem.defaults, **settings}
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
        # not a matter of degree (an unstable controller diverges whenever its loop is open: at
        # start-up, after an interlock): its violation is the spectral radius itself, at least 1,
        # so it costs at least PENALTY and ranks below every candidate missing the other bounds by
        # less (a violation of rho - 1 let a search export rho = 1.017 for a few tenths of score)
        viol["controller_spectral_radius"] = rho_k
    if (c.max_tracking_error_pct is not None or c.max_stroke_in is not None or c.max_velocity_in_s is not None
            or measure_all):
        e_t, stroke, rate = chirp_tracking(problem.plant, Kz, _chirp(problem) if x_d is None else x_d)
        values.update(tracking_error_pct=e_t, command_stroke_in=stroke, command_velocity_in_s=rate)
        for name, got, bound in (("tracking_error_pct", e_t, c.max_tracking_error_pct),
                                 ("command_stroke_in", stroke, c.max_stroke_in),
                                 ("command_velocity_in_s", rate, c.max_velocity_in_s)):
            if bound is not None and got > bound:
                viol[name] = min(got / bound - 1.0, 10.0)
    if c.min_margin is not None and d.plant_margin < c.min_margin:
        viol["ncf_margin"] = 1.0 - d.plant_margin / c.min_margin
    if c.max_hf_gain is not None or measure_all:
        g = hf_command_gain(Kz, c.hf_band_hz)
        values["hf_command_gain"] = g
        if c.max_hf_gain is not None and g > c.max_hf_gain:
            viol["hf_command_gain"] = min(g / c.max_hf_gain - 1.0, 10.0)
    if c.max_ff_gain is not None or measure_all:
        g = feedforward_gain(Kz, c.hf_band_hz)
        values["ff_command_gain"] = g
        if c.max_ff_gain is not None and g > c.max_ff_gain:
            viol["ff_command_gain"] = min(g / c.max_ff_gain - 1.0, 10.0)
    # a scenario stable over the whole sweep has its limit at or beyond the sweep's end: its score
    # is a lower bound, so it only counts when every scenario is there
    open_scores = [x for x, lim in zip(scores, limits) if lim != v[-1]]
    score = float(min(open_scores or scores))
    objective = score - PENALTY * sum(viol.values())
    return Evaluation(settings=s, limits=limits, scores=tuple(scores), score=score,
                      objective=float(objective), constraints=values, violations=viol)
