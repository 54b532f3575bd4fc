"""What the diagnosis takes and gives: a measured record, a candidate effect's fit, the result.

:class:`Measured` holds one record's ``x_c`` and ``x_m``; :class:`Candidate` one effect's fitted
parameters and held-out evidence; :class:`Diagnosis` the verdict, the fixed model and what the
command line prints and writes (:meth:`Diagnosis.report_lines`, :meth:`Diagnosis.effects_table`,
:meth:`Diagnosis.as_dict`). The workflow itself is :func:`rths_design.diagnose.diagnose`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..exceptions import InputError
from ..plants.effects import effect_spec
from ..plants.model import Model
from ..records import MAX_RECORD_VALUE, Record
from ..validation import check_rate

__all__ = ["Measured", "Candidate", "Diagnosis"]


@dataclass(frozen=True)
class Measured:
    """One record: command, measured displacement (in), rate (Hz), and a label.

    Parameters
    ----------
    x_c, x_m : array_like
        Command and measured displacement (in), 1-D, of equal length, at least 64 samples,
        finite; the command must not be constant.
    fs : float
        Sample rate (Hz).
    label : str
        Name used in the messages and the diagnosis (``where["amplitude"]``).

    Raises
    ------
    InputError
        The arrays do not meet the conditions above.

    Examples
    --------
    >>> t = np.arange(256) / 256
    >>> r = Measured(0.05 * np.sin(2 * np.pi * 4 * t), 0.049 * np.sin(2 * np.pi * 4 * t - 0.1), 256.0, "4 Hz")
    >>> r.x_c.size, r.fs, r.label
    (256, 256.0, '4 Hz')
    >>> Measured(np.ones(256), np.ones(256), 256.0, "dc")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.InputError: record 'dc': the command is constant
    """

    x_c: np.ndarray
    x_m: np.ndarray
    fs: float
    label: str = ""

    def __post_init__(self):
        x_c, x_m = (np.asarray(a, dtype=float) for a in (self.x_c, self.x_m))
        if x_c.ndim != 1 or x_c.shape != x_m.shape or x_c.size < 64:
            raise InputError(f"record {self.label!r}: x_c and x_m must be 1-D, equal length, >= 64 samples")
        if not (np.all(np.isfinite(x_c)) and np.all(np.isfinite(x_m))):
            raise InputError(f"record {self.label!r}: non-finite samples")
        with np.errstate(all="ignore"):
            rms_c, rms_m = (float(np.sqrt(np.mean(np.square(a)))) for a in (x_c - np.mean(x_c), x_m))
        if not rms_c > 1e-100:
            raise InputError(f"record {self.label!r}: the command is constant")
        if not rms_m > 1e-100:
            raise InputError(f"record {self.label!r}: x_m is zero throughout (no response: check the channel)")
        if max(np.max(np.abs(x_c)), np.max(np.abs(x_m))) > MAX_RECORD_VALUE:
            raise InputError(f"record {self.label!r}: samples above {MAX_RECORD_VALUE:g} in magnitude "
                             "(a corrupt channel)")
        check_rate(self.fs, f"record {self.label!r}: fs")
        object.__setattr__(self, "x_c", x_c)
        object.__setattr__(self, "x_m", x_m)

    @classmethod
    def from_record(cls, record: Record) -> "Measured":
        """The ``x_c``, ``x_m`` of a one-actuator :class:`~rths_design.records.Record`.

        Parameters
        ----------
        record : Record
            With the columns ``x_c`` and ``x_m``.

        Returns
        -------
        Measured
            Labelled with the record's file name.

        Raises
        ------
        InputError
            If the record is not of one actuator with ``x_c`` and ``x_m``.

        Examples
        --------
        >>> import numpy as np
        >>> from rths_design.records import Record
        >>> t = np.arange(128) / 1024
        >>> r = Record("runs/wn1.csv", t, {"x_c": np.sin(40 * t), "x_m": np.sin(40 * t)})
        >>> m = Measured.from_record(r)
        >>> m.label, m.fs
        ('wn1.csv', 1024.0)
        """
        if record.actuators != 1 or "x_c" not in record.columns or "x_m" not in record.columns:
            raise InputError(f"{record.path}: needs the columns t, x_c, x_m (one actuator)")
        return cls(record.columns["x_c"], record.columns["x_m"], record.fs, Path(record.path).name)


@dataclass(frozen=True)
class Candidate:
    """A fitted candidate: parameters, held-out evidence and what it explains.

    Attributes
    ----------
    effect : str
        Name of the effect (:data:`rths_design.plants.EFFECTS`).
    params : tuple of float
        Least-squares parameters on the fitting halves, in the registry's order and units.
    ci : tuple of (float, float)
        95% interval of each parameter (effective sample size of the colored residual).
    dll : float
        Held-out evidence ``dLL = (N_eff / 2) ln(SSR_0 / SSR_1)``.
    threshold : float
        Half the chi-square quantile it must exceed (Bonferroni over the candidates of the
        round; infinite for a ``sensor_noise`` whose residual is not white noise).
    explained : float
        Share of the excess held-out residual (above the noise floor) it removes.
    gap_after : float
        Held-out gap (percent, :func:`gap_percent`) with it added; NaN for ``sensor_noise``.
    per_record : tuple of float
        Share of each record's excess held-out residual it removes (NaN where the record does
        not carry the gap; :func:`rths_design.diagnose.workflow._record_shares`).
    significant : bool
        ``dll > threshold`` (a property).

    Examples
    --------
    The ranking of a :class:`Diagnosis` holds them, best first:

    >>> from rths_design.diagnose import diagnose
    >>> from rths_design.plants import predict
    >>> import control
    >>> from rths_design.identify import band_limited_noise
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> x_c = band_limited_noise(256.0, 1.0, (0.5, 30.0), 0.05, seed=0)
    >>> x_m = predict(Model(G), x_c, 256.0) + 1e-4 * np.random.default_rng(1).standard_normal(x_c.size)
    >>> records = [Measured(x_c, x_m, 256.0, "noisy")]     # the sensor is 5 times noisier than declared
    >>> d = diagnose(Model(G, noise_rms=2e-5), records, candidates=["sensor_noise"])
    >>> c = d.ranking[0]
    >>> c.effect, round(c.params[0] * 1e6, 1), bool(c.significant)         # sigma in micro-inches
    ('sensor_noise', 92.1, True)
    """

    effect: str
    params: tuple
    ci: tuple
    dll: float
    threshold: float
    explained: float
    gap_after: float
    per_record: tuple = ()

    @property
    def significant(self) -> bool:
        return bool(self.dll > self.threshold)




@dataclass(frozen=True)
class Diagnosis:
    """Result of :func:`diagnose` (``as_dict`` is the JSON of interfaces.md section 4).

    Attributes
    ----------
    effect : str
        The verdict: the first effect named, ``"none"`` or ``"unexplained"``.
    effects : tuple of dict
        Every effect named, in turn (``effect``, ``parameters``, ``ci95``, ``evidence``,
        ``threshold``, ``explained``), then ``{"effect": "unexplained", "where": ...}`` if so (where
        the fixed model still departs: :func:`~rths_design.diagnose.localize`).
    parameters : dict
        The first effect's parameters (``{name: value}``, the registry's units).
    ranking : tuple of Candidate
        The first round's candidates, by ``dll - threshold``, best first.
    gap_before, gap_after : float
        Held-out gap (percent NRMS of ``x_m``) of the given and of the fixed model.
    where : dict
        :func:`localize` of the given model.
    model : Model
        The fixed model (the effects found, refitted together).
    noise_rms : float
        The noise floor (in): declared, or estimated from the residual between 0.3 and 0.45 ``fs``.
    noise_declared : bool
        Whether ``noise_rms`` was declared by the model.
    rounds : tuple of tuple of Candidate
        The ranking of every round.
    residual_rms : float
        RMS (in) of the fixed model's held-out residual.

    Examples
    --------
    A record whose sensor is noisier than the model declares (a cheap case: no fit needed):

    >>> from rths_design.diagnose import diagnose
    >>> from rths_design.plants import predict
    >>> import control
    >>> from rths_design.identify import band_limited_noise
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> x_c = band_limited_noise(256.0, 1.0, (0.5, 30.0), 0.05, seed=0)
    >>> x_m = predict(Model(G), x_c, 256.0) + 1e-4 * np.random.default_rng(1).standard_normal(x_c.size)
    >>> records = [Measured(x_c, x_m, 256.0, "noisy")]     # the sensor is 5 times noisier than declared
    >>> d = diagnose(Model(G, noise_rms=2e-5), records, candidates=["sensor_noise"])
    >>> d.effect, round(d.parameters["sigma_in"] * 1e6, 1), d.noise_declared
    ('sensor_noise', 92.1, True)
    >>> round(d.gap_before, 3), list(d.model.effects), [c.effect for c in d.ranking]
    (0.313, ['sensor_noise'], ['sensor_noise'])
    """

    effect: str
    effects: tuple
    parameters: dict
    ranking: tuple
    gap_before: float
    gap_after: float
    where: dict
    model: Model
    noise_rms: float
    noise_declared: bool
    rounds: tuple = field(default_factory=tuple)
    #: RMS (in) of the final model's held-out residual: the sensor noise once the model explains
    #: the records (what ``diagnose --out`` writes as ``sensor_noise`` when the floor was estimated)
    residual_rms: float = float("nan")

    def effects_table(self) -> dict:
        """The fixed model's ``[effects]`` (docs/interfaces.md section 1b), noise floor included.

        The floor is the declared one; when it was estimated it is the final model's held-out
        residual RMS (unless the verdict ends in ``unexplained``), so that the fixed model,
        diagnosed again on the same records, gives ``none``.

        Returns
        -------
        dict
            ``{effect: {parameter: value}}``, ready for :func:`rths_design.io.save_system`.
        """
        table = {name: dict(zip(effect_spec(name, self.model.physical).params, (float(x) for x in params)))
                 for name, params in self.model.effects.items()}
        unexplained = bool(self.effects) and self.effects[-1]["effect"] == "unexplained"
        sigma = self.noise_rms if self.noise_declared or unexplained else self.residual_rms
        table.setdefault("sensor_noise", {"sigma_in": float(sigma)})
        return table

    def report_lines(self, records) -> list:
        """The lines ``rths-design diagnose`` prints: floor, gap, verdict, effects, ranking, where."""
        lines = [f"{len(records)} record(s) at {records[0].fs:g} Hz; noise floor {self.noise_rms:.3g} in "
                 f"({'declared' if self.noise_declared else 'estimated above 0.3 fs'})",
                 f"  gap (held-out halves, NRMS of x_m): {self.gap_before:.3f}% before, {self.gap_after:.3f}% after",
                 f"  verdict: {self.effect}" + (f" (then {', '.join(e['effect'] for e in self.effects[1:])})"
                                               if len(self.effects) > 1 else "")]
        for e in self.effects:
            if "parameters" in e:
                spec = effect_spec(e["effect"], self.model.physical)
                ps = ", ".join(f"{k} = {v:.4g} {u} [{e['ci95'][k][0]:.3g}, {e['ci95'][k][1]:.3g}]"
                               for (k, v), u in zip(e["parameters"].items(), spec.units))
                lines.append(f"  {e['effect']}: {ps}; evidence {e['evidence']:.1f} (threshold {e['threshold']:.1f}), "
                             f"explains {100 * e['explained']:.0f}% of the excess")
        lines.append("  ranking (first round, evidence - threshold): "
                     + ", ".join(f"{c.effect} {c.dll - c.threshold:.1f}" for c in self.ranking[:5]))
        lines.append("  where: " + _where(self.where))
        if self.effects and "where" in self.effects[-1]:
            lines.append("  unexplained, left by the fixed model: " + _where(self.effects[-1]["where"]))
        return lines

    def as_dict(self) -> dict:
        """The JSON record of interfaces.md section 4 (``diagnose --json``); non-finite scores are None."""
        return {"effect": self.effect, "parameters": self.parameters,
                "ranking": [{"effect": c.effect, "score": _finite(c.dll - c.threshold)} for c in self.ranking],
                "gap_before": self.gap_before, "gap_after": self.gap_after, "where": self.where,
                "effects": [dict(e) for e in self.effects], "noise_rms": self.noise_rms,
                "noise_declared": self.noise_declared, "residual_rms": _finite(self.residual_rms)}


def _where(w: dict) -> str:
    """One line of :func:`~rths_design.diagnose.localize`'s result."""
    bands = [b for b in w["band_hz"] if b]
    return ((f"FRF outside 3 standard errors in {bands[0][0]:.3g}-{bands[0][1]:.3g} Hz; " if bands
             else "FRF within its uncertainty; ")
            + "gap by command RMS " + ", ".join(f"{a['command_rms_in']:.3g} in: {a['gap_pct']:.2f}%"
                                               for a in w["amplitude"])
            + f"; residual whiteness p = {w['whiteness_p']:.2g}")


def _finite(x):
    """A JSON-safe number: None for inf/NaN (e.g. a noise candidate whose residual is not white)."""
    return float(x) if math.isfinite(x) else None

