"""Uncertainty files (docs/interfaces.md section 7a): the plant set of the robust design.

Three kinds of set, built by :mod:`rths_design.uncertainty.plant_set`:

- ``kp_family``: the identified plant at other inner-loop gains, ``points``
  members evenly spaced over ``kp_ratio`` (the seed's Table 7.2 spans 0.83-1.17);
  the robust design may also choose the member the controller is designed on.
- ``plants``: other system files (e.g. the MR damper plant at 0 V and at 3 V of
  eq. 9.5), relative to the uncertainty file.
- ``parametric``: Monte Carlo realizations of a physical model (Table 4.1
  parameters scaled uniformly within ``bound``, seeded; seed Sec. 4.3).

The file also holds the required limits (``[requirements]``: ``nominal``,
``set``, ``delay``) and the constraints (``[constraints]``) of the design.
"""

from __future__ import annotations

from pathlib import Path

import control
import numpy as np

from ..exceptions import InputError
from ..uncertainty.parametric import realize, sample_factors
from ..uncertainty.plant_set import PlantSet, kp_set
from ._files import read_document
from ._validate import Validator
from .systems import load_system, read_system_file

__all__ = ["read_uncertainty", "KINDS", "CONSTRAINT_KEYS", "REQUIREMENT_KEYS"]

KINDS = {"kp_family": {"kp_ratio", "points", "design_point"},
         "plants": {"files"},
         "parametric": {"model", "params", "bound", "samples", "seed"}}
COMMON = {"kind", "extra_delay_samples"}
CONSTRAINT_KEYS = {"max_tracking_error_pct", "min_margin", "max_hf_gain", "hf_band_hz", "stable_controller"}
REQUIREMENT_KEYS = {"nominal", "set", "delay"}


def read_uncertainty(path, nominal) -> PlantSet:
    """Read and validate an uncertainty file for the nominal plant (errors name file and key)."""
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
