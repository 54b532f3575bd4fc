"""Sets of plants for the RTHS-aware robust design, and the uncertainty file that names them.

Three kinds of set (interfaces.md section 7a):

- ``kp_family``: the identified plant at other inner-loop gains (seed eq. 4.6:
  only the numerator and the constant denominator term move with ``Kp``;
  :func:`~rths_design.compensators.tracking.kp_family`), ``points`` members
  evenly spaced over ``kp_ratio`` (the seed's Table 7.2 spans 0.83-1.17). It is
  a one-parameter family, so the robust design may also choose the member the
  controller is designed on.
- ``plants``: other system files (e.g. the MR damper plant at 0 V and at 3 V of
  eq. 9.5), relative to the uncertainty file.
- ``parametric``: Monte Carlo realizations of a physical model (Table 4.1
  parameters scaled uniformly within ``bound``, seeded; seed Sec. 4.3).

The file also holds the required limits (``[requirements]``: ``nominal``,
``set``, ``delay``) and the constraints (``[constraints]``) of the design.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np

from ..exceptions import InputError, ParameterError
from ..io._files import read_document
from ..io._validate import Validator

__all__ = ["KpFamily", "PlantSet", "kp_set", "read_uncertainty"]

KINDS = {"kp_family": {"kp_ratio", "points", "design_point"},
         "plants": {"files"},
         "parametric": {"model", "params", "bound", "samples", "seed"}}
COMMON = {"kind", "extra_delay_samples"}
CONSTRAINT_KEYS = {"max_tracking_error_pct", "min_margin", "max_hf_gain", "hf_band_hz", "stable_controller"}
REQUIREMENT_KEYS = {"nominal", "set", "delay"}


class KpFamily:
    """``ratio -> plant``: an eq. (4.6)-form plant at ``Kp = ratio Kp_nominal`` (picklable).

    Examples
    --------
    >>> import control
    >>> fam = KpFamily(control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9]))     # eq. 6.17
    >>> round(float(fam(0.83).dcgain()), 4)
    0.9015
    """

    def __init__(self, plant):
        from ..compensators.tracking import kp_family
        kp_family(plant, 1.0, 1.0)                     # refuses a plant not of eq. 4.6 form
        self.plant = control.tf(plant)

    def __call__(self, ratio: float):
        from ..compensators.tracking import kp_family
        return kp_family(self.plant, float(ratio), 1.0)


@dataclass(frozen=True)
class PlantSet:
    """Members of an uncertainty set, with what the design must reach on them.

    Attributes
    ----------
    labels, plants : tuple
    design_family : callable or None
        One-parameter family the controller may be designed on (``kp_family``).
    design_range : tuple or None
    extra_delay_samples : tuple of int
        Extra loop delays applied to the nominal plant as further scenarios.
    requirements : dict
        ``nominal``, ``set``, ``delay`` -> required limit (family unit), where given.
    constraints : dict
        Keyword arguments of :class:`~rths_design.synthesis.robust.DesignConstraints`.
    description : str
    """

    labels: tuple
    plants: tuple
    design_family: object = None
    design_range: tuple | None = None
    extra_delay_samples: tuple = ()
    requirements: dict = field(default_factory=dict)
    constraints: dict = field(default_factory=dict)
    description: str = ""


def kp_set(plant, low: float = 0.83, high: float = 1.17, points: int = 5, *,
           design_point: bool = True) -> PlantSet:
    """The ``Kp`` family at ``points`` ratios from ``low`` to ``high`` (the nominal excluded).

    Examples
    --------
    >>> import control
    >>> s = kp_set(control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9]))
    >>> s.labels
    ('Kp x 0.830', 'Kp x 0.915', 'Kp x 1.085', 'Kp x 1.170')
    """
    if not (0 < low < high) or not np.isfinite(high):
        raise ParameterError("kp_ratio", f"needs 0 < low < high, got [{low}, {high}]")
    if not (isinstance(points, int) and 2 <= points <= 200):
        raise ParameterError("points", f"must be an integer 2-200, got {points!r}")
    fam = KpFamily(plant)
    ratios = [r for r in np.linspace(low, high, points) if abs(r - 1.0) > 1e-9]
    return PlantSet(labels=tuple(f"Kp x {r:.3f}" for r in ratios), plants=tuple(fam(r) for r in ratios),
                    design_family=fam if design_point else None,
                    design_range=(float(low), float(high)) if design_point else None)


def read_uncertainty(path, nominal) -> PlantSet:
    """Read and validate an uncertainty file for the nominal plant (errors name file and key)."""
    from ..io.systems import load_system, read_system_file

    path = str(path)
    doc = read_document(path)
    v = Validator(path)
    extra = set(doc) - {"uncertainty", "requirements", "constraints", "description", "source"}
    if extra:
        raise v.fail(sorted(extra)[0], "unknown key (expected [uncertainty], [requirements], "
                                       "[constraints], description, source)")
    t = v.table(doc.get("uncertainty"), "uncertainty") if "uncertainty" in doc else None
    if t is None:
        raise v.fail("uncertainty", "missing: an uncertainty file holds an [uncertainty] table")
    kind = v.text(t.get("kind", ""), "uncertainty.kind")
    if kind not in KINDS:
        raise v.fail("uncertainty.kind", f"must be one of {sorted(KINDS)}, got {kind!r}")
    unknown = set(t) - KINDS[kind] - COMMON
    if unknown:
        raise v.fail(f"uncertainty.{sorted(unknown)[0]}", f"unknown key for kind {kind!r}")
    base = Path(path).parent
    P = control.ss(nominal)
    if kind == "kp_family":
        r = v.vector(t.get("kp_ratio", [0.83, 1.17]), "uncertainty.kp_ratio")
        if r.size != 2:
            raise v.fail("uncertainty.kp_ratio", "must be [low, high]")
        pts = t.get("points", 5)
        if isinstance(pts, bool) or not isinstance(pts, int):
            raise v.fail("uncertainty.points", "must be an integer")
        dp = t.get("design_point", True)
        if not isinstance(dp, bool):
            raise v.fail("uncertainty.design_point", "must be true or false")
        try:
            s = kp_set(nominal, float(r[0]), float(r[1]), pts, design_point=dp)
        except InputError as exc:
            raise v.fail("uncertainty", str(exc)) from None
        labels, plants, fam, rng = s.labels, s.plants, s.design_family, s.design_range
    elif kind == "plants":
        files = t.get("files")
        if not isinstance(files, list) or not files or not all(isinstance(f, str) for f in files):
            raise v.fail("uncertainty.files", "must be a non-empty list of system file names")
        plants = []
        for i, name in enumerate(files):
            try:
                G = load_system(base / name)
            except InputError as exc:
                raise v.fail(f"uncertainty.files[{i}]", str(exc)) from None
            plants.append(G)
        labels, fam, rng = tuple(files), None, None
    else:
        from .parametric import realize, sample_factors
        model_name = v.text(t.get("model", ""), "uncertainty.model")
        try:
            f = read_system_file(base / model_name)
        except InputError as exc:
            raise v.fail("uncertainty.model", str(exc)) from None
        if f.actuator is None:
            raise v.fail("uncertainty.model", "must be a physical model ([actuator], [specimen])")
        params = t.get("params")
        if not isinstance(params, list) or not params or not all(isinstance(p, str) for p in params):
            raise v.fail("uncertainty.params", "must be a non-empty list of Table 4.1 names")
        bound = v.number(t.get("bound", 0.2), "uncertainty.bound")
        n = t.get("samples", 20)
        seed = t.get("seed", 0)
        for key, val in (("samples", n), ("seed", seed)):
            if isinstance(val, bool) or not isinstance(val, int) or val < (1 if key == "samples" else 0):
                raise v.fail(f"uncertainty.{key}", "must be a non-negative integer" if key == "seed"
                                                   else "must be a positive integer")
        try:
            fac = sample_factors(np.random.default_rng(seed), n, len(params), bound)
            real = realize(f.actuator, params, fac)
        except InputError as exc:
            raise v.fail("uncertainty.params", str(exc)) from None
        plants = [real.system(i) for i in range(len(real))]
        labels, fam, rng = tuple(f"sample {i}" for i in range(len(plants))), None, None
    for lab, G in zip(labels, plants):
        S = control.ss(G)
        if (S.ninputs, S.noutputs) != (P.ninputs, P.noutputs):
            raise v.fail("uncertainty", f"member {lab} is {S.noutputs}x{S.ninputs}, the plant "
                                        f"{P.noutputs}x{P.ninputs}")
    delays = t.get("extra_delay_samples", [])
    if not isinstance(delays, list) or not all(isinstance(d, int) and not isinstance(d, bool) and 1 <= d <= 100
                                               for d in delays):
        raise v.fail("uncertainty.extra_delay_samples", "must be a list of integers 1-100")
    req = {}
    if "requirements" in doc:
        rt = v.table(doc["requirements"], "requirements")
        for k in rt:
            if k not in REQUIREMENT_KEYS:
                raise v.fail(f"requirements.{k}", f"unknown key (expected {sorted(REQUIREMENT_KEYS)})")
            req[k] = v.number(rt[k], f"requirements.{k}")
    cons = {}
    if "constraints" in doc:
        ct = v.table(doc["constraints"], "constraints")
        for k in ct:
            if k not in CONSTRAINT_KEYS:
                raise v.fail(f"constraints.{k}", f"unknown key (expected {sorted(CONSTRAINT_KEYS)})")
            if k == "stable_controller":
                if not isinstance(ct[k], bool):
                    raise v.fail("constraints.stable_controller", "must be true or false")
                cons[k] = ct[k]
            else:
                x = v.number(ct[k], f"constraints.{k}")
                if x <= 0:
                    raise v.fail(f"constraints.{k}", "must be positive")
                cons[k] = x
    desc = doc.get("description", "")
    return PlantSet(labels=tuple(labels), plants=tuple(plants), design_family=fam, design_range=rng,
                    extra_delay_samples=tuple(delays), requirements=req, constraints=cons,
                    description=desc if isinstance(desc, str) else "")
