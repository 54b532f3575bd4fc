"""RTHS-aware robust design, the problem: knobs, scenarios, constraints (the whole method here).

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
  eq. (6.15), 0.3 in, 0-10 Hz) on the nominal plant, minimum NCF margin
  ``b(G, H Fs)`` of the nominal loop, stable controller, largest command gain
  ``|x_c / x_m|`` of the discrete controller from ``hf_band_hz`` to Nyquist
  (noise amplification, seed Fig. 6.3). A violated constraint subtracts
  ``PENALTY`` times its relative violation from the score; a candidate
  that the synthesis rejects (its own verification fails) scores
  ``FAILED_SCORE``. **Decision**: an unstable controller is not a matter
  of degree (it diverges whenever its loop is open), so its violation is
  its spectral radius, at least 1: it ranks below every candidate that
  misses the other bounds by less, and a search whose best controller is
  still unstable raises instead of returning it.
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
from dataclasses import dataclass, field
from typing import Callable

import control
import numpy as np

from ..exceptions import ParameterError
from ..plants.model import Model, linear_parts
from ..validation import as_statespace

__all__ = ["Knob", "KNOBS", "FEEDFORWARD_KNOBS", "FEEDFORWARD_DEFAULTS", "FF_LQG_KNOBS", "FF_LQG_DEFAULTS",
           "STRUCTURES", "SEED_SETTINGS", "Scenario",
           "DesignConstraints", "HARDWARE_DEFAULTS", "RobustDesignProblem", "rths_problem", "DelayedFamily"]

#: The seed's hand design (Sec. 6.3) in these knobs: eq. (6.16) is ``target_loop(60.5, 1.01, 99.0)``.
SEED_SETTINGS = {"bandwidth_hz": 60.51, "low_hz": 1.0101, "high_hz": 98.99, "rolloff_hz": 400.0,
                 "filter_cutoff_hz": 50.0, "filter_damping": 2 ** -0.5, "gamma_factor": 1.1}


@dataclass(frozen=True)
class Knob:
    """A searched setting: bounds and whether it is searched on a log scale.

    Parameters
    ----------
    low, high : float
        Bounds of the setting in its own unit (Hz for the ``*_hz`` knobs).
    log : bool
        Search ``log10`` of the setting (the frequencies).

    Examples
    --------
    >>> import numpy as np
    >>> k = Knob(20.0, 250.0, True)                                   # KNOBS["bandwidth_hz"]
    >>> np.round(k.bounds, 4).tolist(), k.to_unit(100.0), k.from_unit(2.0)
    ([1.301, 2.3979], 2.0, 100.0)
    >>> KNOBS["filter_damping"].bounds                                # a linear knob
    (0.3, 1.2)
    """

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


#: The feedforward's knobs of a two-degree-of-freedom design (:mod:`rths_design.synthesis.twodof`):
#: the reference model's roll-off and phase lead, and the blend ``beta`` (0: the feedback alone).
FEEDFORWARD_KNOBS = {
    "ff_rolloff_hz": Knob(100.0, 450.0, True),
    "ff_lead_ms": Knob(0.0, 4.0),
    "ff_weight": Knob(0.0, 1.0),
}
#: Their values where not searched: no feedforward, so the seed's hand design stays itself.
FEEDFORWARD_DEFAULTS = {"ff_rolloff_hz": 400.0, "ff_lead_ms": 0.0, "ff_weight": 0.0}
#: The knobs of the feedforward-LQG tracker of Phillips and Spencer (2013),
#: :mod:`rths_design.synthesis.feedforward_lqg`: the model inverse's roll-off and lead, and the LQG's
#: tracking weight ``q`` and noise intensity ``r`` (both dimensionless ratios, searched in decades).
FF_LQG_KNOBS = {
    "ff_rolloff_hz": Knob(100.0, 450.0, True),
    "ff_lead_ms": Knob(0.0, 4.0),
    "lqg_q": Knob(1e-2, 1e6, True),
    "lqg_r": Knob(1e-4, 1e4, True),
}
#: Its settings where not searched (the search's first candidate).
FF_LQG_DEFAULTS = {"ff_rolloff_hz": 400.0, "ff_lead_ms": 0.0, "lqg_q": 1.0, "lqg_r": 1.0}
#: The controller structures a design can search: the loop-shaping feedback alone, with the
#: model-following feedforward, and the feedforward-LQG tracker (no loop-shaping knob).
STRUCTURES = ("1dof", "2dof", "ff-lqg")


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

    Examples
    --------
    Usually built by :func:`rths_problem`; by hand, the nominal plant with one tick of extra
    latency:

    >>> import control
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> sc = Scenario("nominal, +1 sample", G, delay_samples=1, required=15.0)
    >>> p = RobustDesignProblem(plant=G, family=Partition.table_7_1, values=[1.0, 10.0, 20.0],
    ...                         scenarios=(Scenario("nominal", G, 0, 20.0), sc))
    >>> [(s.label, s.delay_samples, s.required) for s in p.scenarios]
    [('nominal', 0, 20.0), ('nominal, +1 sample', 1, 15.0)]
    """

    label: str
    plant: control.LTI
    delay_samples: int = 0
    required: float | None = None


@dataclass(frozen=True)
class DesignConstraints:
    """Constraints the design must satisfy (None: not imposed).

    :meth:`hardware` gives the constraints ``rths-design design --optimize`` imposes unless told
    otherwise (:data:`HARDWARE_DEFAULTS`).

    Attributes
    ----------
    max_tracking_error_pct : float or None
        Chirp E_T (eq. (6.15)) on the nominal plant, percent.
    min_margin : float or None
        NCF margin ``b(G, H Fs)`` of the nominal loop.
    max_hf_gain : float or None
        Largest ``|x_c / x_m|`` of the discrete controller from ``hf_band_hz`` to ``fs/2``.
    hf_band_hz : float
    stable_controller : bool
        Require the discrete controller's own poles inside the unit circle.
    chirp_s : float
        Duration of the tracking chirp (seed: 0.3 in, 0-10 Hz; 20 s by default).
    max_stroke_in : float or None
        Largest ``|x_c|`` (in) while the nominal loop tracks the chirp: the actuator's stroke.
    max_velocity_in_s : float or None
        Largest ``|x_c[k] - x_c[k-1]| fs`` (in/s) over the chirp: what the valve's flow allows.
    max_ff_gain : float or None
        Largest ``|x_c / x_d|`` of the discrete controller from ``hf_band_hz`` to ``fs/2``: what
        the command's own content above the band reaches the valve with (a two-degree-of-freedom
        design's feedforward inverts the plant up to its roll-off).

    Examples
    --------
    >>> import control
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> c = DesignConstraints(max_tracking_error_pct=4.5, min_margin=0.05)
    >>> c.max_hf_gain, c.hf_band_hz, c.stable_controller
    (None, 100.0, True)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], constraints=c)
    >>> p.constraints.min_margin
    0.05
    """

    max_tracking_error_pct: float | None = None
    min_margin: float | None = None
    max_hf_gain: float | None = None
    hf_band_hz: float = 100.0
    stable_controller: bool = True
    chirp_s: float = 20.0
    max_stroke_in: float | None = None
    max_velocity_in_s: float | None = None
    max_ff_gain: float | None = None

    @classmethod
    def hardware(cls, **given) -> DesignConstraints:
        """:data:`HARDWARE_DEFAULTS` with ``given`` over them (a value of None lifts a default).

        **Decision** (issue: designs a lab would run): a search left free buys its limits with
        an NCF margin near 0.02 and forty times the LVDT's noise into the servo-valve above
        100 Hz, so these are imposed unless the uncertainty file or the command line says
        otherwise. The stroke and the velocity have no default: a plant file does not carry
        the actuator's stroke or its valve's flow; give them (``max_stroke_in``,
        ``max_velocity_in_s``) and the chirp's command is held within them.

        Examples
        --------
        >>> c = DesignConstraints.hardware(max_tracking_error_pct=4.5)
        >>> c.min_margin, c.max_hf_gain, c.stable_controller, c.max_tracking_error_pct
        (0.05, 10.0, True, 4.5)
        >>> DesignConstraints.hardware(max_hf_gain=None).max_hf_gain is None
        True
        """
        return cls(**{**HARDWARE_DEFAULTS, **given})

    @classmethod
    def from_table(cls, table: dict, *, hardware: bool = False) -> DesignConstraints:
        """An uncertainty file's ``[constraints]`` (docs/interfaces.md 7a): ``min_margin`` or
        ``max_hf_gain`` of 0 is "not imposed", ``hardware_defaults = false`` drops the defaults.

        Parameters
        ----------
        table : dict
            The table (:attr:`~rths_design.uncertainty.plant_set.PlantSet.constraints`).
        hardware : bool
            Start from :meth:`hardware` (the command line's ``--optimize``) unless the table says
            ``hardware_defaults = false``; the library's own default is not to.

        Examples
        --------
        >>> DesignConstraints.from_table({"min_margin": 0.0}, hardware=True).min_margin is None
        True
        >>> DesignConstraints.from_table({"hardware_defaults": False}, hardware=True).max_hf_gain is None
        True
        """
        t = dict(table)
        hardware = bool(t.pop("hardware_defaults", True)) and hardware
        for key in ("min_margin", "max_hf_gain"):
            if t.get(key) == 0:
                t[key] = None
        return cls.hardware(**t) if hardware else cls(**t)


#: The constraints of :meth:`DesignConstraints.hardware` (``--optimize``'s defaults): the
#: feedback's NCF margin at least 0.05, at most 10 from ``x_m`` to ``x_c`` above 100 Hz, a stable
#: controller.
HARDWARE_DEFAULTS = {"min_margin": 0.05, "max_hf_gain": 10.0, "stable_controller": True}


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
    structure : {"1dof", "2dof", "ff-lqg"}
        ``"2dof"`` adds the model-following feedforward of :mod:`rths_design.synthesis.twodof`
        and its knobs (:data:`FEEDFORWARD_KNOBS`, those not in ``fixed``); the feedback's
        constraints (margin, noise gain) are the feedback's in both. ``"ff-lqg"`` is the
        feedforward-LQG tracker of :mod:`rths_design.synthesis.feedforward_lqg` with its own knobs
        (:data:`FF_LQG_KNOBS`; the default loop-shaping knobs do not apply and are dropped).

    Examples
    --------
    >>> import control
    >>> from rths_design.rths import Partition
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0})
    >>> p.names[:3], p.knobs["high_hz"]                               # 450 Hz = 0.45 fs
    (('bandwidth_hz', 'low_hz', 'high_hz'), Knob(low=40.0, high=450.0, log=True))
    >>> x = p.vector(SEED_SETTINGS)                                   # the seed's hand design (Sec. 6.3)
    >>> round(p.settings(x)["bandwidth_hz"], 2), round(p.settings(x)["high_hz"], 2)
    (60.51, 98.99)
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
    structure: str = "1dof"

    def __post_init__(self):
        if self.structure not in STRUCTURES:
            raise ParameterError("structure", f"must be one of {', '.join(STRUCTURES)}, got {self.structure!r}")
        P = as_statespace(linear_parts(self.plant)[0], "plant", square=True)
        v = np.atleast_1d(np.asarray(self.values, dtype=float))
        if v.ndim != 1 or v.size < 2 or not np.all(np.isfinite(v)):
            raise ParameterError("values", "the family's sweep needs at least two finite values")
        object.__setattr__(self, "values", v)
        if not self.scenarios:
            raise ParameterError("scenarios", "give at least one scenario (the nominal plant)")
        for s in self.scenarios:
            if not isinstance(s, Scenario):
                raise ParameterError("scenarios", f"expected Scenario objects, got {type(s).__name__}")
            S = linear_parts(s.plant)[0]
            if (S.ninputs, S.noutputs) != (P.ninputs, P.noutputs):
                raise ParameterError("scenarios", f"{s.label}: the plant must be {P.noutputs}x{P.ninputs} "
                                                  "like the nominal")
            if s.required is not None and (s.required - v[0]) * (v[-1] - v[0]) <= 0:
                raise ParameterError("scenarios", f"{s.label}: the required limit {s.required:g} must lie "
                                                  f"past the first sweep value {v[0]:g}")
        nyq = 0.45 * self.fs
        known = self._known()
        given = dict(self.knobs)
        if self.structure == "ff-lqg":
            if set(given) - {"design_point"} == set(KNOBS):         # the loop-shaping default: not this one's
                given = {n: k for n, k in given.items() if n == "design_point"}
            given.update({n: k for n, k in FF_LQG_KNOBS.items() if n not in given and n not in self.fixed})
        if self.structure == "2dof":
            given.update({n: k for n, k in FEEDFORWARD_KNOBS.items() if n not in given and n not in self.fixed})
        knobs = {}
        for name, k in given.items():
            if name not in known and name != "design_point":
                raise ParameterError("knobs", f"unknown knob {name!r} (expected {sorted(known)} or "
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
        unknown = set(self.fixed) - set(known) - {"order", "prewarp_hz", "design_point"}
        if unknown:
            raise ParameterError("fixed", f"unknown setting {sorted(unknown)[0]!r}")

    def _known(self) -> dict:
        """The knobs this structure has."""
        if self.structure == "ff-lqg":
            return dict(FF_LQG_KNOBS)
        return {**KNOBS, **(FEEDFORWARD_KNOBS if self.structure == "2dof" else {})}

    @property
    def names(self) -> tuple:
        return tuple(self.knobs)

    @property
    def defaults(self) -> dict:
        """The settings under the knobs: the seed's hand design (with no feedforward; the default
        feedforward-LQG for that structure), the fixed ones."""
        if self.structure == "ff-lqg":
            return {**FF_LQG_DEFAULTS, **self.fixed}
        return {**SEED_SETTINGS, **(FEEDFORWARD_DEFAULTS if self.structure == "2dof" else {}), **self.fixed}

    def settings(self, x) -> dict:
        """Knob vector (unit scale) -> settings, merged over the fixed ones and the seed's."""
        out = self.defaults
        out.update({n: self.knobs[n].from_unit(float(u)) for n, u in zip(self.names, x)})
        return out

    def vector(self, settings: dict) -> np.ndarray:
        """Settings -> knob vector (clipped into the bounds)."""
        x = []
        for n in self.names:
            k = self.knobs[n]
            default = 0.5 * (k.low + k.high) if n == "design_point" else self.defaults.get(n)
            v = settings.get(n, default)
            x.append(float(np.clip(k.to_unit(v), *k.bounds)))
        return np.array(x)


def _with_delays(G, delays):
    """A set member with the nominal model's delays (**decision**: the members of an uncertainty
    set are rational variations of the nominal plant; its input delays belong to the rig)."""
    return G if delays is None or not np.any(delays) or isinstance(G, Model) else Model(G, input_delay=tuple(delays))


class DelayedFamily:
    """``value -> Model``: a one-parameter plant family with the nominal model's delays (picklable).

    Parameters
    ----------
    family : callable
        ``value -> plant``.
    delays : tuple of float
        Input delays (s).

    Examples
    --------
    >>> import control
    >>> from rths_design.plants import KpFamily
    >>> fam = DelayedFamily(KpFamily(control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])), (0.003,))
    >>> fam(0.9).delays.tolist()
    [0.003]
    """

    def __init__(self, family, delays):
        self.family, self.delays = family, tuple(delays)

    def __call__(self, value: float) -> Model:
        return Model(self.family(value), input_delay=self.delays)


def rths_problem(plant, family, values, *, plant_set=None, requirements: dict | None = None,
                 constraints: DesignConstraints | None = None, parameter: str = "reference frequency (Hz)",
                 fs: float = 1024.0, integrator: str = "cr", **options) -> RobustDesignProblem:
    """Assemble the problem: the nominal plant, every member of ``plant_set`` and the nominal with
    each of the set's extra loop delays, with the required limits ``requirements`` (keys
    ``nominal``, ``set``, ``delay``; default: the set's own) and the design family of the set.

    Parameters
    ----------
    plant : control.LTI
        Nominal continuous plant ``x_c -> x_m`` (square).
    family : callable
        ``value -> Partition`` (e.g. :meth:`~rths_design.rths.Partition.table_7_1`, or a
        :class:`~rths_design.rths.PartitionFamily`).
    values : array_like
        The family's sweep, in order of increasing difficulty (at least two values).
    plant_set : PlantSet, optional
        Further plants, extra delays, requirements, constraints and the design family
        (:func:`~rths_design.uncertainty.plant_set.kp_set`, an uncertainty file).
    requirements : dict, optional
        ``nominal``, ``set``, ``delay`` -> required limit (family unit), over the set's own.
    constraints : DesignConstraints, optional
        Default: the set's, else none imposed.
    parameter : str
        The family's parameter with its unit.
    fs : float
        Loop rate (Hz).
    integrator : {"cr", "newmark"}
        Integrator of the predicted loops.
    **options
        Further fields of :class:`RobustDesignProblem` (``knobs``, ``fixed``, ``tolerance``).

    Returns
    -------
    RobustDesignProblem

    Examples
    --------
    >>> import control
    >>> from rths_design.rths import Partition
    >>> from rths_design.uncertainty.plant_set import kp_set
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])        # seed eq. (6.17)
    >>> p = rths_problem(G, Partition.table_7_1, [1.0, 2.0, 3.0], plant_set=kp_set(G, points=3),
    ...                  requirements={"nominal": 3.0, "set": 2.0})
    >>> [(s.label, s.required) for s in p.scenarios]
    [('nominal', 3.0), ('Kp x 0.830', 2.0), ('Kp x 1.170', 2.0)]
    """
    req = dict(getattr(plant_set, "requirements", {}) or {})
    req.update(requirements or {})
    sc = [Scenario("nominal", plant, 0, req.get("nominal"))]
    fam = rng = None
    delays = plant.delays if isinstance(plant, Model) else None
    if plant_set is not None:
        sc += [Scenario(lab, _with_delays(G, delays), 0, req.get("set"))
               for lab, G in zip(plant_set.labels, plant_set.plants)]
        sc += [Scenario(f"nominal, +{d} sample{'s' if d > 1 else ''}", plant, int(d), req.get("delay"))
               for d in plant_set.extra_delay_samples]
        fam, rng = plant_set.design_family, plant_set.design_range
        if fam is not None and delays is not None:
            fam = DelayedFamily(fam, tuple(delays))
        if constraints is None and plant_set.constraints:
            constraints = DesignConstraints.from_table(plant_set.constraints)
    return RobustDesignProblem(plant=plant, family=family, values=np.asarray(values, dtype=float),
                               scenarios=tuple(sc), constraints=constraints or DesignConstraints(),
                               design_family=fam, design_range=rng, parameter=parameter, fs=fs,
                               integrator=integrator, **options)
