"""Uncertainty files (docs/interfaces.md section 7a): the plant set of the robust design.

An ``[uncertainty]`` table of ``kind`` ``kp_family``, ``plants`` (system files
relative to the uncertainty file) or ``parametric`` (a physical model file and
its Table 4.1 parameters); the kinds are described in
:mod:`rths_design.uncertainty.plant_set`, which builds them. Optional
``[requirements]`` (``nominal``, ``set``, ``delay``) and ``[constraints]``
(:class:`~rths_design.design.DesignConstraints`' keywords).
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
CONSTRAINT_KEYS = {"max_tracking_error_pct", "min_margin", "max_hf_gain", "hf_band_hz", "stable_controller",
                   "max_stroke_in", "max_velocity_in_s", "max_ff_gain", "hardware_defaults"}
REQUIREMENT_KEYS = {"nominal", "set", "delay"}


def _keyed(v: Validator, doc: dict, table: str, keys: set, value) -> dict:
    """``{key: value(key, raw, dotted key)}`` of an optional table whose keys must be in ``keys``."""
    out = {}
    if table in doc:
        t = v.table(doc[table], table)
        for k in t:
            if k not in keys:
                raise v.fail(f"{table}.{k}", f"unknown key (expected {sorted(keys)})")
            out[k] = value(k, t[k], f"{table}.{k}")
    return out


#: Most members of a parametric set read from a file.
MAX_SAMPLES = 5000


def _constraint(v: Validator):
    def value(k, x, key):
        if k in ("stable_controller", "hardware_defaults"):
            if not isinstance(x, bool):
                raise v.fail(key, "must be true or false")
            return x
        x = v.number(x, key)
        if k in ("min_margin", "max_hf_gain") and x == 0:      # 0: the default lifted
            return 0.0
        if x <= 0:
            raise v.fail(key, "must be positive" + (" (or 0: not imposed)" if k in ("min_margin", "max_hf_gain")
                                                    else ""))
        if k == "min_margin" and x >= 1:
            raise v.fail(key, "must be below 1 (an NCF margin is at most 1)")
        return x
    return value


def read_uncertainty(path, nominal) -> PlantSet:
    """Read and validate an uncertainty file for the nominal plant (errors name file and key).

    Parameters
    ----------
    path : str or Path
        A ``.toml`` or ``.json`` uncertainty file (docs/interfaces.md section 7a). System
        and model files it names are read relative to its folder.
    nominal : control.TransferFunction or control.StateSpace
        The nominal plant ``x_c -> x_m`` (in/in): the ``kp_family`` is built on it, and every
        member must have its numbers of inputs and outputs.

    Returns
    -------
    PlantSet
        The members and their labels, the design family and range (``kp_family`` with
        ``design_point``), the extra loop delays (samples), the ``[requirements]`` (limits in
        the partition family's unit, e.g. Hz) and the ``[constraints]``.

    Raises
    ------
    FileFormatError
        An unknown or missing key, a wrong type or value, a member file that cannot be
        read, or a member of another size than ``nominal``.

    Examples
    --------
    >>> import control, os, tempfile
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> d = tempfile.mkdtemp()
    >>> path = os.path.join(d, "kp.toml")
    >>> _ = open(path, "w").write('[uncertainty]\\nkind = "kp_family"\\npoints = 3\\n'
    ...                           'extra_delay_samples = [1]\\n[requirements]\\nset = 20.0\\n')
    >>> s = read_uncertainty(path, G)
    >>> s.labels, s.extra_delay_samples, s.requirements       # the ratio 1 is the nominal: left out
    (('Kp x 0.830', 'Kp x 1.170'), (1,), {'set': 20.0})

    Members given as system files, beside the uncertainty file:

    >>> from rths_design.io import save_system
    >>> save_system(os.path.join(d, "soft.toml"), control.tf([4.0e9], [1, 577, 2.68e5, 6.28e7, 4.93e9]))
    >>> _ = open(path, "w").write('[uncertainty]\\nkind = "plants"\\nfiles = ["soft.toml"]\\n'
    ...                           '[constraints]\\nmin_margin = 0.3\\n')
    >>> s = read_uncertainty(path, G)
    >>> s.labels, s.constraints
    (('soft.toml',), {'min_margin': 0.3})
    """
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
        if not np.all((r >= 0.01) & (r <= 100)):
            raise v.fail("uncertainty.kp_ratio", f"must be ratios of the nominal Kp within 0.01 - 100, got "
                                                 f"{r.tolist()}")
        pts = t.get("points", 5)
        if isinstance(pts, bool) or not isinstance(pts, int):
            raise v.fail("uncertainty.points", "must be an integer")
        dp = t.get("design_point", True)
        if not isinstance(dp, bool):
            raise v.fail("uncertainty.design_point", "must be true or false")
        try:
            with np.errstate(all="ignore"):
                s = kp_set(nominal, float(r[0]), float(r[1]), pts, design_point=dp)
        except InputError as exc:
            raise v.fail("uncertainty", str(exc)) from None
        except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
            raise v.fail("uncertainty.kp_ratio", f"gives plants that cannot be computed ({type(exc).__name__})") \
                from None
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
        if n > MAX_SAMPLES:
            raise v.fail("uncertainty.samples", f"must be at most {MAX_SAMPLES} (every member is checked "
                                                "against the design: a set is for checking, not sampling)")
        try:
            fac = sample_factors(np.random.default_rng(seed), n, len(params), bound)
            real = realize(f.actuator, params, fac)
        except InputError as exc:
            raise v.fail("uncertainty.params", str(exc)) from None
        plants = [real.system(i) for i in range(len(real))]
        labels, fam, rng = tuple(f"sample {i}" for i in range(len(plants))), None, None
    for lab, G in zip(labels, plants):
        S = control.ss(v.system(G, f"uncertainty (member {lab})"))
        if (S.ninputs, S.noutputs) != (P.ninputs, P.noutputs):
            raise v.fail("uncertainty", f"member {lab} is {S.noutputs}x{S.ninputs}, the plant "
                                        f"{P.noutputs}x{P.ninputs}")
    delays = t.get("extra_delay_samples", [])
    if not isinstance(delays, list) or not all(isinstance(d, int) and not isinstance(d, bool) and 1 <= d <= 100
                                               for d in delays):
        raise v.fail("uncertainty.extra_delay_samples", "must be a list of integers 1-100")
    req = _keyed(v, doc, "requirements", REQUIREMENT_KEYS, lambda k, x, key: v.number(x, key))
    cons = _keyed(v, doc, "constraints", CONSTRAINT_KEYS, _constraint(v))
    desc = v.text(doc["description"], "description") if "description" in doc else ""
    return PlantSet(labels=tuple(labels), plants=tuple(plants), design_family=fam, design_range=rng,
                    extra_delay_samples=tuple(delays), requirements=req, constraints=cons,
                    description=desc)
