"""Confusion matrices of the diagnosis on records of the virtual rig, physics it does not share.

Each case is a set of records of :func:`rths_design.simulate.rig.rig_response` (the
independent generator) with one or two effects of :data:`KINDS` switched on, diagnosed against
the nominal Table 4.1 model **without its noise level** (the diagnoser estimates the floor):

- two white-noise commands, 0.5-30 Hz, at 0.01 and 0.05 in RMS, :data:`DURATION` s each at
  1024 Hz (seeded per case), sensor noise :data:`NOISE_RMS` and a 16-bit converter over +/-1 in;
- ``single``: each kind at three magnitudes (small, medium, large: where the records carry
  its signature) and two seeds; ``pair``: the combinations of :data:`PAIRS`; ``clean``: no
  effect; ``outside``: kinds the library has no name for (backlash in the specimen's
  connection, a quadratic sensor nonlinearity, a slowly drifting valve gain).

A case is **right** when the diagnosis names exactly its kinds, in any order, and nothing is left
unexplained, for ``single`` and ``pair`` (``sensor_noise``: with no declared floor a louder
sensor is not a model error; right when nothing is named and the estimated floor is within
:data:`NOISE_TOLERANCE` of the rig's noise);
names nothing for ``clean``; and ends ``unexplained`` with no name before it for ``outside``.
The issue's targets (:data:`TARGETS`): 95% of singles, no false name on clean records, 80% of
pairs, 80% of outside cases, and the held-out gap at least halved whenever a name is right.

Every kind of :data:`KINDS` is an effect of the library (:data:`~rths_design.plants.EFFECTS`), switched
on in the rig by its own physics (the rig shares no form with the diagnoser): the ten first kinds
of the library, then five a servo-hydraulic lab meets (``supply_pressure``, ``second_mode``,
``valve_bandwidth``, ``sensor_gain``, ``sensor_offset``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..identify.excitation import band_limited_noise
from ..plants import TABLE_4_1, Model
from ..simulate.rig import RigOptions, rig_response
from .results import Measured
from .workflow import diagnose

__all__ = ["KINDS", "PAIRS", "OUTSIDE", "TARGETS", "Case", "campaign_cases", "case_records", "rig_records", "run_case",
           "run_campaign", "summarize"]

FS = 1024.0
DURATION = 3.0
AMPLITUDES = (0.01, 0.05)
NOISE_RMS = 2e-5
LSB = 2.0 / 2 ** 16
#: kind -> RigOptions changes at the small, medium and large magnitude: each effect of the library
#: with its physical counterpart on the rig.
KINDS = {
    "time_delay": [{"input_delay": v} for v in (1e-3, 2e-3, 4e-3)],                        # s
    "coulomb_friction": [{"coulomb_force": v} for v in (3.0, 6.0, 12.0)],                   # lbf
    "flow_saturation": [{"spool_limit": v} for v in (0.4, 0.25, 0.15)],                     # mA
    "deadband": [{"valve_overlap": TABLE_4_1.Kp * w} for w in (5e-4, 1e-3, 2e-3)],          # in of servo error
    "unmodeled_zero": [{"command_lead": v} for v in ((4.5, 5.0), (4.0, 5.0), (3.0, 5.0))],   # Hz, command filter
    "unmodeled_mode": [{"command_notch": (40.0, 0.05, v)} for v in (0.1, 0.2, 0.4)],        # command notch
    "specimen_damping": [{"dc": v} for v in (5.0, 10.0, 15.0)],                             # lb-s/in
    "specimen_mass": [{"dm": v} for v in (0.02, 0.04, 0.06)],                               # lb-s^2/in
    "stiffness_nonlinearity": [{"kappa": v} for v in (5.0, 10.0, 20.0)],                     # in^-2
    "sensor_noise": [{"noise_rms": NOISE_RMS * v} for v in (5.0, 10.0, 15.0)],               # in RMS
    "supply_pressure": [{"supply_pressure": v} for v in (1500.0, 800.0, 400.0)],              # psi
    "second_mode": [{"second_mode": (v, 600.0, 0.3)} for v in (0.002, 0.005, 0.01)],       # lb-s^2/in on 600 lb/in
    "valve_bandwidth": [{"valve_time_scale": v} for v in (1.3, 1.6, 2.0)],
    "sensor_gain": [{"sensor_gain": v} for v in (0.01, 0.02, 0.04)],
    "sensor_offset": [{"sensor_offset": v, "sensor_drift": v / 10} for v in (2e-4, 5e-4, 1e-3)],   # in, in/s
}
#: Kinds outside the library: their records must end ``unexplained``.
OUTSIDE = {
    "backlash": [{"backlash": v} for v in (2e-3, 5e-3, 1e-2)],                              # in
    "sensor_quadratic": [{"sensor_quadratic": v} for v in (0.5, 1.0, 2.0)],                 # 1/in
    "valve_gain_drift": [{"valve_gain_drift": v} for v in (-0.01, -0.02, -0.04)],           # 1/s
}
#: Two-effect combinations (medium magnitudes).
PAIRS = (("time_delay", "coulomb_friction"), ("time_delay", "specimen_mass"),
         ("specimen_damping", "flow_saturation"), ("unmodeled_zero", "time_delay"),
         ("deadband", "specimen_damping"), ("stiffness_nonlinearity", "time_delay"))
#: ``sensor_noise`` without a declared floor: right when the estimated floor is within this share
#: of the rig's noise (white noise and quantization) and nothing is named.
NOISE_TOLERANCE = 0.25
#: The issue's targets: shares of cases right (module docstring) and the clean records' false names.
TARGETS = {"single": 0.95, "pair": 0.80, "outside": 0.80, "clean_false_names": 0, "gap_halved": 1.0}


@dataclass(frozen=True)
class Case:
    """One diagnosis of the campaign.

    Attributes
    ----------
    group : str
        ``"single"``, ``"pair"``, ``"clean"`` or ``"outside"``.
    kinds : tuple of str
        The effects switched on (their names: what the diagnosis should say).
    magnitude : int
        0, 1, 2: small, medium, large (1 for pairs, 0 for clean records).
    seed : int
        Seed of the commands and the noise.

    Examples
    --------
    >>> c = campaign_cases(magnitudes=(2,), seeds=(0,), pairs=(), clean=0, outside=False)[0]
    >>> c.group, c.kinds, c.options().input_delay
    ('single', ('time_delay',), 0.004)
    """

    group: str
    kinds: tuple
    magnitude: int
    seed: int

    def options(self) -> RigOptions:
        """The rig of this case."""
        changes = {"noise_rms": NOISE_RMS, "lsb": LSB}
        for k in self.kinds:
            changes.update((KINDS.get(k) or OUTSIDE[k])[self.magnitude])
        return RigOptions(**changes)

    @property
    def label(self) -> str:
        return f"{self.group}: {' + '.join(self.kinds) or 'clean'} (magnitude {self.magnitude}, seed {self.seed})"


def campaign_cases(*, magnitudes=(0, 1, 2), seeds=(0, 1), kinds=None, pairs=PAIRS, clean: int = 10,
                   outside: bool = True) -> list:
    """The cases of a campaign (module docstring), in a fixed order.

    Parameters
    ----------
    magnitudes, seeds : sequence of int
        Of the single and outside cases.
    kinds : sequence of str, optional
        The single kinds (default every one of :data:`KINDS`).
    pairs : sequence of (str, str)
    clean : int
        Clean records (seeds 1000 on).
    outside : bool
        Whether to include :data:`OUTSIDE`.

    Returns
    -------
    list of Case

    Examples
    --------
    >>> len(campaign_cases())      # 15 kinds x 3 x 2, 6 pairs x 2, 10 clean, 3 outside x 3 x 2
    130
    """
    cases = [Case("single", (k,), m, s) for k in (kinds or KINDS) for m in magnitudes for s in seeds]
    cases += [Case("pair", p, 1, s) for p in pairs for s in seeds]
    cases += [Case("clean", (), 0, 1000 + i) for i in range(clean)]
    if outside:
        cases += [Case("outside", (k,), m, s) for k in OUTSIDE for m in magnitudes for s in seeds]
    return cases


def rig_records(options: RigOptions, seed, *, amplitudes=AMPLITUDES, duration: float = DURATION) -> list:
    """White-noise records (0.5-30 Hz, one per RMS amplitude, in) of the virtual rig at 1024 Hz.

    Parameters
    ----------
    options : RigOptions
    seed : int or sequence of int
        Seeds the commands and the sensor noise (``numpy.random.default_rng(seed)``).
    amplitudes : sequence of float
        Command RMS of each record (in).
    duration : float
        Length of each record (s).

    Returns
    -------
    list of Measured

    Examples
    --------
    >>> [r.label for r in rig_records(RigOptions(), 0, duration=0.5)]
    ['white noise 0.01 in RMS', 'white noise 0.05 in RMS']
    """
    rng = np.random.default_rng(seed)
    out = []
    for a in amplitudes:
        x_c = band_limited_noise(FS, duration, (0.5, 30.0), a, seed=int(rng.integers(1 << 30)))
        r = rig_response(x_c, FS, options, seed=int(rng.integers(1 << 30)))
        out.append(Measured(x_c, r["x_m"], FS, f"white noise {a:g} in RMS"))
    return out


def case_records(case: Case) -> list:
    """The records of ``case`` (module docstring), seeded by ``case.seed``.

    Parameters
    ----------
    case : Case

    Returns
    -------
    list of Measured
    """
    return rig_records(case.options(), [case.seed, 19])


def run_case(case: Case) -> dict:
    """Diagnose one case against the nominal Table 4.1 model (noise floor not declared).

    Parameters
    ----------
    case : Case

    Returns
    -------
    dict
        ``label, group, kinds, magnitude, seed, named`` (the effects named, in turn, without
        ``unexplained``), ``verdict`` (the diagnosis' first word), ``unexplained`` (bool),
        ``gap_before``, ``gap_after`` (percent), ``right`` (module docstring).
    """
    nominal = Model(TABLE_4_1.transfer_function(), TABLE_4_1, {}, None)
    d = diagnose(nominal, case_records(case))
    names = [e["effect"] for e in d.effects if e["effect"] != "unexplained"]
    unexplained = any(e["effect"] == "unexplained" for e in d.effects)
    core = [n for n in names if n != "sensor_noise"]
    o = case.options()
    true_noise = math.sqrt(o.noise_rms ** 2 + o.lsb ** 2 / 12)
    noise_ok = abs(d.noise_rms / true_noise - 1) <= NOISE_TOLERANCE
    if case.group in ("single", "pair"):
        want = sorted(k for k in case.kinds if k != "sensor_noise")
        right = sorted(core) == want and not unexplained and ("sensor_noise" not in case.kinds or noise_ok)
    elif case.group == "clean":
        right = not names and not unexplained
    else:
        right = not names and unexplained
    return {"label": case.label, "group": case.group, "kinds": list(case.kinds), "magnitude": case.magnitude,
            "seed": case.seed, "named": names, "verdict": d.effect, "unexplained": unexplained,
            "gap_before": d.gap_before, "gap_after": d.gap_after, "noise_rms": d.noise_rms,
            "true_noise_rms": true_noise, "right": bool(right)}


def run_campaign(cases, *, executor=None, progress: bool = True) -> list:
    """:func:`run_case` of every case, in order, with a progress bar on stderr (tqdm).

    Parameters
    ----------
    cases : sequence of Case
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Runs the cases in parallel; each case is seeded by itself, so the rows are the same
        whatever the executor.
    progress : bool or callable
        A bar on stderr, or ``progress(done, total)`` (:func:`rths_design.parallel.map_ordered`).

    Returns
    -------
    list of dict

    Examples
    --------
    >>> rows = run_campaign(campaign_cases(kinds=["time_delay"], magnitudes=(2,), seeds=(0,), pairs=(), clean=0,
    ...                                    outside=False), progress=False)
    >>> rows[0]["named"], rows[0]["right"]
    (['time_delay'], True)
    """
    from ..parallel import map_ordered

    return map_ordered(run_case, cases, executor, progress=progress, desc="diagnosis campaign", unit="case")


def summarize(rows) -> dict:
    """The campaign's shares against :data:`TARGETS`, and the confusion matrix of the singles.

    Parameters
    ----------
    rows : sequence of dict
        :func:`run_case` results.

    Returns
    -------
    dict
        ``single``, ``pair``, ``outside`` (shares right, None without cases),
        ``clean_false_names`` (count), ``gap_halved`` (share of right named cases whose gap
        fell to half or less), ``matrix`` (truth kind -> {first word of the verdict: count}),
        ``counts`` (cases per group).

    Examples
    --------
    >>> summarize([{"group": "clean", "named": [], "unexplained": False, "right": True, "kinds": [],
    ...             "verdict": "none", "gap_before": 1.0, "gap_after": 1.0}])["clean_false_names"]
    0
    """
    out, counts = {}, {}
    for g in ("single", "pair", "outside", "clean"):
        counts[g] = sum(r["group"] == g for r in rows)
    for g in ("single", "pair", "outside"):
        sel = [r["right"] for r in rows if r["group"] == g]
        out[g] = sum(sel) / len(sel) if sel else None
    out["clean_false_names"] = sum(bool(r["named"]) or r["unexplained"] for r in rows if r["group"] == "clean")
    named_right = [r for r in rows if r["right"] and r["named"]]
    out["gap_halved"] = (sum(r["gap_after"] <= 0.5 * r["gap_before"] for r in named_right) / len(named_right)
                         if named_right else None)
    matrix: dict = {}
    for r in rows:
        if r["group"] in ("single", "outside"):
            row = matrix.setdefault(r["kinds"][0], {})
            row[r["verdict"]] = row.get(r["verdict"], 0) + 1
    out["matrix"] = matrix
    out["counts"] = counts
    return out
