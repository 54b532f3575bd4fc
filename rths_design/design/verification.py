"""RTHS-aware robust design, the check in time: each predicted limit run in the simulator, with noise.

The search trusts the sampled-data prediction (:func:`~rths_design.rths.sweep.stability_limit`);
a design a lab is about to run is also run step by step (:func:`~rths_design.simulate.ring_down`:
the record, then free vibration) on both sides of its limit, for the nominal plant and the
set's worst member, with white noise on the measured displacement and force:

- ``below`` short of the limit (default 1 Hz on the Table 7.1 family, one sweep step on a family
  not swept in Hz) the loop must decay;
- ``past`` beyond it (default 2 Hz, or two sweep steps) it must grow or diverge.

**Decisions.** The noise on ``x_m`` is the seed's smaller LVDT level of Fig. 6.3 (0.001 in RMS,
broadband at the loop rate, :data:`SEED_NOISE_XM_IN`); the seed prints no load-cell level, so the
noise on ``f_m`` is the force the same displacement noise gives through the specimen's largest
stiffness (``noise_xm * max K_e``). The tick loop is used (noise forces it). The record is the
first ``record_s`` of the given one (the command line: El Centro, 1940 NS, x 0.1) so that a check
takes seconds; a stable loop near its limit decays slowly, so the verdict is only as sharp as
``tail_s`` is long (the
:func:`~rths_design.simulate.ring_down` docstring); with noise it settles on the noise floor rather
than decaying, so there a loop is stable when it does not diverge and the RMS of ``x_d`` over the
tail's last window is below :data:`NOISE_GROWTH` times its first (a loop 2 Hz past its limit
diverges within a second).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import InputError, ParameterError
from ..simulate import GroundMotion, ring_down
from .problem import RobustDesignProblem

__all__ = ["TimeCheck", "verify_in_time", "time_check_lines", "SEED_NOISE_XM_IN", "SCALE", "RECORD_S", "TAIL_S"]

#: Seed Fig. 6.3's smaller LVDT noise level (in RMS, broadband at 1024 Hz).
SEED_NOISE_XM_IN = 0.001
#: With noise a stable loop settles on the noise floor (the tail's RMS ratio measured 0.97-1.02 on
#: eq. (6.17) 1 Hz short of its limit): stable means no divergence and a ratio below this.
NOISE_GROWTH = 2.0
#: The check's El Centro scale, seconds of the record and of free vibration after it.
SCALE, RECORD_S, TAIL_S = 0.1, 10.0, 10.0


@dataclass(frozen=True)
class TimeCheck:
    """One simulated member: where, what the prediction says, what the simulator found.

    Attributes
    ----------
    scenario : str
    value : float
        The family's parameter simulated (its unit).
    predicted_stable : bool
    stable : bool
        The simulator's verdict (:func:`~rths_design.simulate.ring_down`).
    growth : float
        RMS of ``x_d`` over the tail's last window over its first (``inf`` after a divergence).
    diverged_at : float or None
        Time (s) of the divergence.

    Examples
    --------
    >>> c = TimeCheck("nominal", 18.4, False, False, float("inf"), 0.79)
    >>> c.agrees, c.text(), c.as_dict()["growth"]
    (True, '18.4 unstable predicted: diverged at t = 0.79 s', None)
    """

    scenario: str
    value: float
    predicted_stable: bool
    stable: bool
    growth: float
    diverged_at: float | None

    @property
    def agrees(self) -> bool:
        return self.stable == self.predicted_stable

    def as_dict(self) -> dict:
        """Plain numbers for JSON (``growth`` None after a divergence)."""
        return {"scenario": self.scenario, "value": self.value, "predicted_stable": self.predicted_stable,
                "stable": self.stable, "growth": self.growth if np.isfinite(self.growth) else None,
                "diverged_at": self.diverged_at, "agrees": self.agrees}

    def text(self) -> str:
        got = "stable" if self.stable else ("diverged at t = %.2f s" % self.diverged_at if self.diverged_at
                                            is not None else f"grows x{self.growth:.3g}")
        return f"{self.value:.4g} {'stable' if self.predicted_stable else 'unstable'} predicted: {got}"


def _worst_member(problem: RobustDesignProblem, limits) -> int | None:
    """The set member (no extra delay, not the nominal) with the smallest limit."""
    v0, sign = problem.values[0], np.sign(problem.values[-1] - problem.values[0])
    idx = [i for i, s in enumerate(problem.scenarios) if i > 0 and s.delay_samples == 0]
    if not idx:
        return None
    return min(idx, key=lambda i: -np.inf if limits[i] is None else sign * (limits[i] - v0))


def verify_in_time(problem: RobustDesignProblem, controller, limits, motion: GroundMotion, *,
                   below: float | None = None, past: float | None = None,
                   noise_xm: float = SEED_NOISE_XM_IN, noise_fm: float | None = None, scale: float = SCALE,
                   record_s: float = RECORD_S, tail_s: float = TAIL_S, seed: int = 0) -> tuple:
    """Simulate the nominal plant and the worst member on both sides of their predicted limits.

    Parameters
    ----------
    problem : RobustDesignProblem
        Scenarios and family (``problem.family(value)`` is the partition simulated).
    controller : control.StateSpace or Controller
        The design, at ``problem.fs``.
    limits : sequence of (float or None)
        The predicted limit of every scenario (``Evaluation.limits``).
    motion : GroundMotion
        The record (in/s^2): its first ``record_s`` are run, times ``scale``
        (:func:`rths_design.io.el_centro` for the seed's).
    below, past : float or None
        Offsets (the family's unit) short of and beyond the limit, in the family's direction.
        Default: 1 and 2 Hz for a family swept in Hz (the issue's figure), otherwise one and two
        of the sweep's smallest steps (e.g. 100 and 200 kg on the two-floor family).
    noise_xm : float
        RMS noise on ``x_m`` (in).
    noise_fm : float or None
        RMS noise on ``f_m`` (lbf); default ``noise_xm * max K_e`` of the member.
    scale : float
        The record's scale.
    record_s, tail_s : float
        Seconds of the record, then of free vibration.
    seed : int
        Seed of the noise.

    Returns
    -------
    tuple of TimeCheck
        Per checked scenario (nominal, then the worst member), the point short of the limit and
        the point beyond it; a scenario unstable at the first member, or whose points fall outside
        the family, is left out.

    Raises
    ------
    ParameterError
        An offset that is not positive, or a negative noise level.

    Examples
    --------
    >>> import control
    >>> from rths_design.design import rths_problem, scenario_limits
    >>> from rths_design.io import el_centro
    >>> from rths_design.rths import Partition
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0, 30.0])
    >>> K = loopshape(G).discrete                                     # the seed's design
    >>> lims = scenario_limits(p, K, tolerance=1 / 16)
    >>> lims
    (16.40625,)
    >>> [c.text() for c in verify_in_time(p, K, lims, el_centro(), record_s=3.0, tail_s=4.0)]
    ['15.41 stable predicted: stable', '18.41 unstable predicted: diverged at t = 0.79 s']
    """
    step = float(np.min(np.abs(np.diff(problem.values))))
    hz = "Hz" in problem.parameter
    below = (1.0 if hz else step) if below is None else below
    past = (2.0 if hz else 2 * step) if past is None else past
    for name, val in (("below", below), ("past", past)):
        if not (np.isfinite(val) and val > 0):
            raise ParameterError(name, f"must be a positive offset, got {val!r}")
    for name, val in (("noise_xm", noise_xm), ("noise_fm", noise_fm)):
        if val is not None and not (np.isfinite(val) and val >= 0):
            raise ParameterError(name, f"must be >= 0, got {val!r}")
    if not isinstance(motion, GroundMotion):
        raise ParameterError("motion", f"expected a GroundMotion, got {type(motion).__name__}")
    gm = motion.scaled(scale).resample(problem.fs, record_s)           # its first record_s
    sign = float(np.sign(problem.values[-1] - problem.values[0]))
    checks = []
    worst = _worst_member(problem, limits)
    for i in [0] + ([worst] if worst is not None else []):
        lim, sc = limits[i], problem.scenarios[i]
        if lim is None:
            continue
        for value, predicted in ((lim - sign * below, True), (lim + sign * past, False)):
            try:
                part = problem.family(value)
            except (InputError, ValueError):
                continue
            fm = noise_fm if noise_fm is not None else noise_xm * float(np.max(np.abs(np.atleast_2d(part.Ke))))
            noisy = noise_xm > 0 or fm > 0    # a stable loop settles on the noise, it does not decay
            stable, growth, at = ring_down(part, sc.plant, controller, gm, tail_s=tail_s, backend="tick",
                                           delay_samples=sc.delay_samples, noise_xm=noise_xm, noise_fm=fm,
                                           seed=seed, integrator=problem.integrator,
                                           max_growth=NOISE_GROWTH if noisy else 1.0)
            checks.append(TimeCheck(sc.label, float(value), predicted, bool(stable), float(growth), at))
    return tuple(checks)


def time_check_lines(checks) -> list:
    """The simulator's verdicts beside the prediction's, as ``design --optimize`` prints them (the
    defaults of :func:`verify_in_time` named)."""
    if not checks:
        return []
    lines = [f"  verified in time (tick loop, El Centro x {SCALE:g} for {RECORD_S:g} s then {TAIL_S:g} s free, "
             f"noise x_m {SEED_NOISE_XM_IN:g} in RMS, f_m the force it gives through K_e):"]
    for lab in dict.fromkeys(c.scenario for c in checks):
        lines.append(f"    {lab:<28} " + "; ".join(c.text() for c in checks if c.scenario == lab))
    bad = [c for c in checks if not c.agrees]
    lines.append("  WARNING: the simulator disagrees with the prediction at " + ", ".join(
        f"{c.scenario} {c.value:.4g}" for c in bad) if bad else "  the simulator agrees with every prediction")
    return lines
