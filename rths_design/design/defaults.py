"""The default loop-shaping design: settings chosen for the plant at hand, and a margin it proves.

The seed's settings (eq. (6.16) target at 60.5 Hz, a 50 Hz second-order Butterworth feedback
filter, the pre-compensator roll-off at ``min(400 Hz, 0.4 fs)``, ``gamma = 1.1 gamma_min``)
were chosen for the seed's plants. On a plant of another bandwidth, delay or rate they can
leave the loop that is actually closed, ``b(G, H Fs)``, with almost no margin. The default
design therefore:

1. **Reads the plant** (:func:`plant_features`): the smallest -3 dB bandwidth ``f_p`` of the
   diagonal entries, the largest resonance peak of ``|G_ii| / |G_ii(0)|`` and its frequency,
   the uninvertible delay ``tau_u`` (the largest input delay plus the hold's half sample), the
   equivalent delay of the rational part over ``0.1-1 f_p`` (reported), and the Nyquist rate.
2. **Applies the rule** (:func:`default_rule`), the decision of this module: the target is the
   eq. (6.16) shape at ``f_b`` no higher than ``f_b0 = min(60.5 Hz, fs / 16, 4 f_p,
   0.5 / tau_u, 0.5 f_res)`` -- the seed's value; a crossover a decade and a half below the loop
   rate (Tustin's warping there is under 1 deg); a pre-compensator gain at crossover of at most
   about 4 per plant pole above ``f_p``; at most half a cycle of pure delay at crossover; below
   a lightly damped resonance (peak over 2, 6 dB) -- the last only for resonances the roll-off
   cannot reach. The feedback filter is a second-order Butterworth at ``r f_b`` with ``r`` one
   of :data:`FILTER_RATIOS` (``0.826``, the seed's 50 Hz at 60.5, then ``0.9``, ``1``, ``1.2``,
   ``2``, ``4``; kept below ``0.45 fs``), each with the eq. (6.16) shape and a wide shape (its
   roll-off pole at ``min(5 f_b, 0.6 roll-off)``); the roll-off is the seed's Nyquist rule
   ``min(400 Hz, 0.4 fs)``.
3. **Proves a margin and retunes**: for each filter ratio and shape the largest ``f_b`` on the ladder
   ``f_b0 0.92^k`` (down to ``f_b0 / 20``) whose final-loop NCF margin ``b(G, H Fs)`` reaches
   the floor (default 0.05) is found by bisection (the margin grows as ``f_b`` falls on every
   plant measured); among those, the one with the lowest chirp E_T (eq. (6.15), the seed's
   chirp, the plant's delays included) whose sampled tracking loop is stable on every member of
   the plant set (default :func:`~rths_design.uncertainty.perturbation_set`: +/-15% gain and
   +/-5% on the pole and zero frequencies, its 4-8 corners and 56 seeded draws, each with the
   nominal's delays) is the design. A candidate failing the set is replaced by its ratio's next
   step down. If no setting reaches the floor, :class:`~rths_design.exceptions.NumericalError`
   names the best margin found and its setting: nothing is exported.

Settings the user fixes (``fixed``) are held; the rule chooses the others. With
``seed_settings=True`` the seed's settings are used as they are (today's controllers, to the
bit) and the floor is reported, not enforced.

Every result carries its robustness (:class:`Robustness`): the final-loop NCF margin, the worst
spectral radius of the sampled tracking loop over the set, and each loop's gain and phase
margins (loop at a time, the others closed; discrete, with the delays).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control
import numpy as np
from tqdm import tqdm

from ..exceptions import InputError, NumericalError, ParameterError
from ..lti import equivalent_delay, frequency_response
from ..plants.model import linear_parts
from ..signals import chirp
from ..synthesis import loopshape, target_loop
from ..synthesis.loopshape import DEFAULT_FILTER_CUTOFF_HZ, DEFAULT_ROLLOFF_HZ, ROLLOFF_FRACTION_OF_FS
from ..synthesis.precompensator import inverse_precompensator
from ..synthesis.shapes import SEED_TARGET, seed_target
from ..uncertainty.plant_set import PlantSet, perturbation_set
from ..validation import check_plant_rate, check_rate
from .evaluation import chirp_tracking_error
from .robustness import DEFAULT_SET_LABEL, Robustness, _set_radii, robustness

__all__ = ["PlantFeatures", "plant_features", "default_rule", "DefaultRule", "default_design", "DefaultDesign",
           "MIN_MARGIN", "FILTER_RATIOS"]

#: The default floor on the final-loop NCF margin ``b(G, H Fs)``.
MIN_MARGIN = 0.05
#: The seed's target bandwidth ``f_b`` of eq. (6.16) (Hz): the top of the rule.
SEED_BANDWIDTH_HZ = SEED_TARGET[0] / (2 * math.pi * SEED_TARGET[1][1])
#: The feedback filter's cutoff as a multiple of the target bandwidth: the seed's (50 / 60.5),
#: then wider.
FILTER_RATIOS = (DEFAULT_FILTER_CUTOFF_HZ / SEED_BANDWIDTH_HZ, 0.9, 1.0, 1.2, 2.0, 4.0)
#: Eq. (6.16)'s two poles (Hz): the leaky integrator's corner and the roll-off pole.
SEED_POLES_HZ = tuple(sorted(float(abs(r)) / (2 * math.pi) for r in np.roots(SEED_TARGET[1])))
#: The wide target: its roll-off pole at this multiple of ``f_b`` (eq. (6.16): 1.64), capped at
#: this fraction of the pre-compensator roll-off.
WIDE_POLE_RATIO, WIDE_POLE_CAP = 5.0, 0.6
#: The ladder of target bandwidths: ``f_b0 LADDER_STEP^k`` down to ``f_b0 / LADDER_SPAN``.
LADDER_STEP, LADDER_SPAN = 0.92, 20.0
#: A resonance this far above the DC gain (|G_ii| / |G_ii(0)|) caps the target bandwidth.
RESONANCE_PEAK = 2.0


@dataclass(frozen=True)
class PlantFeatures:
    """What the rule reads from the plant (:func:`plant_features`).

    Attributes
    ----------
    bandwidth_hz : float
        Smallest -3 dB bandwidth of the diagonal entries (Hz).
    resonance_hz, resonance_peak : float or None
        The largest peak of ``|G_ii(j w)| / |G_ii(0)|`` above 1, and where (None if none).
    input_delay_s : float
        Largest pure input delay (s).
    uninvertible_delay_s : float
        ``input_delay_s`` plus the hold's half sample.
    equivalent_delay_s : float
        Equivalent delay of the rational part over ``0.1-1 bandwidth_hz`` (s, first channel).
    fs : float
        Loop rate (Hz).

    Examples
    --------
    Made by :func:`plant_features`; its line is what ``rths-design design`` prints first:

    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> plant_features(G, fs=2048).lines()[0].split(", ")[-1]
    'loop rate 2048 Hz'
    """

    bandwidth_hz: float
    resonance_hz: float | None
    resonance_peak: float | None
    input_delay_s: float
    uninvertible_delay_s: float
    equivalent_delay_s: float
    fs: float

    def lines(self) -> list:
        """One line for the output."""
        res = (f"resonance peak {self.resonance_peak:.2f} at {self.resonance_hz:.3g} Hz"
               if self.resonance_hz is not None else "no resonance above the DC gain")
        below = self.bandwidth_hz < 0.5 * self.fs * (1 - 1e-9)        # plant_features: the grid's end if not
        bw = f"{self.bandwidth_hz:.3g} Hz (-3 dB)" if below else \
            f"above the Nyquist rate {0.5 * self.fs:g} Hz (no -3 dB point below it)"
        return [f"plant: bandwidth {bw}, {res}, input delay "
                f"{1e3 * self.input_delay_s:.3g} ms, rational part's equivalent delay "
                f"{1e3 * self.equivalent_delay_s:.3g} ms over {0.1 * self.bandwidth_hz:.3g}-"
                f"{self.bandwidth_hz:.3g} Hz, "
                f"loop rate {self.fs:g} Hz"]


#: A chirp tracking error (percent) from which the design's lines warn that the loop hardly tracks.
POOR_TRACKING_PCT = 50.0


def plant_features(plant, fs: float = 1024.0) -> PlantFeatures:
    """Bandwidth, resonance, delays of a plant at a loop rate (module docstring, step 1).

    Parameters
    ----------
    plant : control.LTI or Model
        Stable square plant (a Model's linear plant and delays).
    fs : float
        Loop rate (Hz).

    Returns
    -------
    PlantFeatures

    Raises
    ------
    ParameterError
        ``fs`` below twice the plant's bandwidth (:func:`~rths_design.validation.check_plant_rate`).
    InputError
        A channel without a finite non-zero DC gain.

    Examples
    --------
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> f = plant_features(G)
    >>> round(f.bandwidth_hz, 1), f.resonance_hz, round(1e3 * f.uninvertible_delay_s, 3)
    (20.9, None, 0.488)
    """
    P, delays = linear_parts(plant)
    fs = check_plant_rate(fs, P)            # a rate below twice the band: no feature below Nyquist is the plant's
    f = np.geomspace(0.01, 0.5 * fs, 4000)
    H = frequency_response(P, f)
    m = P.ninputs
    bws, peak, peak_f = [], None, None
    for i in range(m):
        h = np.abs(H[i, i])
        dc = h[0]
        if not np.isfinite(dc) or dc <= 0:
            raise InputError(f"channel {i + 1} of the plant has no finite non-zero DC gain: no default design")
        below = np.flatnonzero(h < dc / math.sqrt(2))
        bws.append(float(f[below[0]]) if below.size else float(f[-1]))
        k = int(np.argmax(h))
        if h[k] > dc * (1 + 1e-6) and (peak is None or h[k] / dc > peak):
            peak, peak_f = float(h[k] / dc), float(f[k])
    bw = min(bws)
    siso = control.ss(P)[0, 0]
    eq = equivalent_delay(siso, (0.1 * bw, bw))
    tau = float(np.max(delays)) if delays.size else 0.0
    return PlantFeatures(bandwidth_hz=bw, resonance_hz=peak_f, resonance_peak=peak, input_delay_s=tau,
                         uninvertible_delay_s=tau + 0.5 / fs, equivalent_delay_s=float(eq), fs=fs)


@dataclass(frozen=True)
class DefaultRule:
    """The rule's starting point (:func:`default_rule`).

    Attributes
    ----------
    bandwidth_hz : float
        ``f_b0``, the highest target bandwidth the rule allows (Hz).
    bound : str
        Which bound set it (for the output).
    rolloff_hz : float
        The pre-compensator roll-off (Hz).
    filter_ratios : tuple of float
        The feedback filter cutoffs tried, as multiples of ``f_b``.

    Examples
    --------
    Made by :func:`default_rule`; a plant with 8 ms of input delay is bounded by it:

    >>> from rths_design.plants import Model
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> r = default_rule(plant_features(Model(G, input_delay=0.008)))
    >>> round(r.bandwidth_hz, 1), r.bound, r.ladder().size
    (58.9, 'half a cycle of delay at crossover', 36)
    """

    bandwidth_hz: float
    bound: str
    rolloff_hz: float
    filter_ratios: tuple

    def ladder(self) -> np.ndarray:
        """The target bandwidths tried, highest first (Hz)."""
        k = int(math.floor(math.log(1.0 / LADDER_SPAN) / math.log(LADDER_STEP)))
        return self.bandwidth_hz * LADDER_STEP ** np.arange(k + 1)


def default_rule(features: PlantFeatures) -> DefaultRule:
    """The starting point of the default design for a plant (module docstring, step 2).

    Parameters
    ----------
    features : PlantFeatures

    Returns
    -------
    DefaultRule

    Examples
    --------
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> r = default_rule(plant_features(G))
    >>> round(r.bandwidth_hz, 2), r.bound, r.rolloff_hz
    (60.54, "the seed's eq. (6.16)", 400.0)
    """
    fs = features.fs
    rolloff = min(DEFAULT_ROLLOFF_HZ, ROLLOFF_FRACTION_OF_FS * fs)
    bounds = [(SEED_BANDWIDTH_HZ, "the seed's eq. (6.16)"), (fs / 16, "fs / 16"),
              (4 * features.bandwidth_hz, "4 x the plant's bandwidth"),
              (0.5 / features.uninvertible_delay_s, "half a cycle of delay at crossover")]
    if (features.resonance_peak is not None and features.resonance_peak > RESONANCE_PEAK
            and features.resonance_hz < rolloff):
        bounds.append((0.5 * features.resonance_hz, "half the resonance frequency"))
    f_b, why = min(bounds, key=lambda b: b[0])
    return DefaultRule(bandwidth_hz=float(f_b), bound=why, rolloff_hz=float(rolloff), filter_ratios=FILTER_RATIOS)


@dataclass(frozen=True)
class DefaultDesign:
    """Result of :func:`default_design`.

    Attributes
    ----------
    design : LoopShapingDesign
        The accepted design.
    settings : dict
        Its loop-shaping settings (``bandwidth_hz``, ``filter_cutoff_hz``, ``rolloff_hz``, and
        whatever was fixed).
    features : PlantFeatures or None
        What the rule read (None with ``seed_settings``).
    rule : DefaultRule or None
    robustness : Robustness
    floor : float
        The margin floor.
    seed_settings : bool
    e_t : float
        The chirp E_T (eq. (6.15), %) of the design on the plant, with its delays.
    tried : tuple of dict
        Every candidate designed: settings, margin (or the failure), E_T when measured.

    Examples
    --------
    Made by :func:`default_design`; its lines are what ``rths-design design`` prints:

    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> d = default_design(G)
    >>> d.lines()[2]
    '  chosen: f_b 60.5 Hz (target pole 240 Hz), filter 54.5 Hz, chirp E_T 2.06% (36 candidates designed)'
    >>> sorted(d.summary())
    ['chirp_tracking_error_pct', 'default', 'margin_floor', 'robustness', 'seed_settings']
    """

    design: object
    settings: dict
    features: PlantFeatures | None
    rule: DefaultRule | None
    robustness: Robustness
    floor: float
    seed_settings: bool
    e_t: float
    tried: tuple = field(default_factory=tuple)

    def lines(self) -> list:
        """The rule, the choice and the robustness, for the output."""
        out = []
        if self.seed_settings:
            out.append("  settings: the seed's (--seed-settings): no retuning")
        else:
            r = self.rule
            out += [f"  {line}" for line in self.features.lines()]
            out.append(f"  rule: target bandwidth at most {r.bandwidth_hz:.3g} Hz (bound: {r.bound}); feedback "
                       f"filter at {', '.join(f'{x:.3g}' for x in r.filter_ratios)} x f_b; roll-off "
                       f"{r.rolloff_hz:g} Hz; NCF margin floor {self.floor:g}")
            fb, fc = self.settings.get("bandwidth_hz"), self.settings.get("filter_cutoff_hz")
            target = "the given target" if fb is None else f"f_b {fb:.3g} Hz"
            if "target_pole_hz" in self.settings:
                target += f" (target pole {self.settings['target_pole_hz']:.3g} Hz)"
            out.append(f"  chosen: {target}, filter {'none' if fc is None else f'{fc:.3g} Hz'}, "
                       f"chirp E_T {self.e_t:.2f}% ({len(self.tried)} candidates designed)")
        out += self.robustness.lines()
        if self.e_t >= POOR_TRACKING_PCT:
            out.append(f"  warning: chirp E_T {self.e_t:.3g}% (at least {POOR_TRACKING_PCT:g}%): the loop is safe but "
                       "hardly tracks; the plant's delay or resonance bounds its bandwidth (a delay compensator, "
                       "a faster loop rate or a stiffer inner loop would help)")
        if self.robustness.margin < self.floor:
            out.append(f"  NCF margin {self.robustness.margin:.4f} below the floor {self.floor:g}: exported "
                       "because the seed's settings were asked for")
        return out

    def summary(self) -> dict:
        """The design record's additions (``robustness``, ``default``)."""
        rec = {"robustness": self.robustness.as_dict(), "chirp_tracking_error_pct": self.e_t,
               "margin_floor": self.floor, "seed_settings": self.seed_settings}
        if not self.seed_settings:
            rec["default"] = {"chosen": dict(self.settings), "bound": self.rule.bound,
                              "bandwidth_max_hz": self.rule.bandwidth_hz,
                              "filter_ratios": list(self.rule.filter_ratios), "candidates": len(self.tried),
                              "plant_bandwidth_hz": self.features.bandwidth_hz,
                              "uninvertible_delay_s": self.features.uninvertible_delay_s}
        return rec


def default_design(plant, *, fs: float = 1024.0, plant_set: PlantSet | None = None, set_label: str | None = None,
                   min_margin: float = MIN_MARGIN, fixed: dict | None = None, seed_settings: bool = False,
                   progress: bool = False) -> DefaultDesign:
    """The default loop-shaping design of a plant (module docstring).

    Parameters
    ----------
    plant : control.LTI or Model
        Stable square plant (a Model's linear plant and delays; nonlinear effects linearized
        first).
    fs : float
        Loop rate (Hz).
    plant_set : PlantSet, optional
        The set the sampled tracking loop must be stable on (default: the perturbation set).
    set_label : str, optional
        Its name in the output.
    min_margin : float
        Floor on the final-loop NCF margin, in ``(0, 1)``.
    fixed : dict, optional
        :func:`~rths_design.synthesis.loopshape` settings the user fixed (``bandwidth_hz``,
        ``target``, ``filter_cutoff_hz``, ``rolloff_hz``, ``gamma``, ...): held as given.
    seed_settings : bool
        Use the seed's settings (over ``fixed``) without retuning; the floor is reported.
    progress : bool
        A progress bar on stderr.

    Returns
    -------
    DefaultDesign

    Raises
    ------
    NumericalError
        No setting reaches the floor with a loop stable over the set: the message names the
        best margin found and its setting.
    InputError
        Every setting is refused for the plant's own reason (unstable, a zero on the axis):
        the first such reason. A refusal of one setting only (its pre-compensator made the
        shaped plant undetectable) counts as that setting's failure.
    ParameterError
        A floor out of range.

    Examples
    --------
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> d = default_design(G)
    >>> round(d.settings["bandwidth_hz"], 2), round(d.settings["filter_cutoff_hz"], 1), round(d.e_t, 2)
    (60.54, 54.5, 2.06)
    >>> round(d.robustness.margin, 4), d.robustness.worst_spectral_radius < 1     # the seed's: 0.0726, no
    (0.0851, True)
    """
    if not (isinstance(min_margin, (int, float)) and 0 < min_margin < 1):
        raise ParameterError("min_margin", f"must be in (0, 1), got {min_margin!r}")
    fs = check_rate(fs)
    fixed = dict(fixed or {})
    _, x_d = chirp(fs=fs)
    P, delays = linear_parts(plant)
    if plant_set is None:
        plant_set, set_label = perturbation_set(P), DEFAULT_SET_LABEL
    if seed_settings:
        d = loopshape(plant, fs=fs, **fixed)
        rob = robustness(plant, d, plant_set, set_label)
        return DefaultDesign(design=d, settings=dict(fixed), features=None, rule=None, robustness=rob,
                             floor=float(min_margin), seed_settings=True,
                             e_t=chirp_tracking_error(plant, d.discrete, x_d), tried=())
    features = plant_features(plant, fs)
    rule = default_rule(features)
    try:                            # the plant's own refusals (relative degree, axis zeros) first
        inverse_precompensator(P, seed_target(channels=P.ninputs), rule.rolloff_hz)
    except NumericalError:
        pass                        # a setting's matter: the search retunes
    search = _Search(plant, P.ninputs, fs, rule, fixed, min_margin, x_d, progress)
    best = search.run(plant_set, delays)
    rob = robustness(plant, best["design"], plant_set, set_label)
    return DefaultDesign(design=best["design"], settings=best["settings"], features=features, rule=rule,
                         robustness=rob, floor=float(min_margin), seed_settings=False, e_t=best["e_t"],
                         tried=tuple({k: v for k, v in t.items() if k != "design"} for t in search.tried))


class _Search:
    """The retuning of the module docstring, step 3: the largest passing f_b per shape."""

    def __init__(self, plant, m, fs, rule, fixed, floor, x_d, progress):
        self.plant, self.m, self.fs, self.rule, self.fixed, self.floor, self.x_d = \
            plant, m, fs, rule, fixed, floor, x_d
        self.tried, self.cache = [], {}
        free_target = "target" not in fixed
        self.ladder = rule.ladder() if free_target and "bandwidth_hz" not in fixed else \
            np.array([fixed.get("bandwidth_hz", math.nan)])
        ratios = (None,) if "filter_cutoff_hz" in fixed else rule.filter_ratios
        widths = (False, True) if free_target else (False,)
        self.shapes = tuple((r, w) for w in widths for r in ratios)
        self.bar = tqdm(desc="default design", unit="design", disable=not progress, leave=False)

    def settings(self, i: int, shape) -> dict:
        """The settings of ladder step ``i`` with ``shape = (filter ratio, wide target)``, as
        numbers; at the top of a ladder that starts at the seed's bandwidth, the seed's shape is
        eq. (6.16) itself and the seed's ratio its 50 Hz filter (the seed's design, to the bit)."""
        ratio, wide = shape
        s = {"rolloff_hz": self.rule.rolloff_hz, **{k: v for k, v in self.fixed.items() if k != "target"}}
        fb = float(self.ladder[i])
        seed_top = i == 0 and self.rule.bandwidth_hz == SEED_BANDWIDTH_HZ and "bandwidth_hz" not in self.fixed
        if wide:
            s["bandwidth_hz"] = fb
            s["target_pole_hz"] = float(min(WIDE_POLE_RATIO * fb, WIDE_POLE_CAP * self.rule.rolloff_hz))
        elif np.isfinite(fb) and not seed_top:
            s["bandwidth_hz"] = fb
        if ratio is not None:
            cut = ratio * (fb if np.isfinite(fb) else SEED_BANDWIDTH_HZ)
            s["filter_cutoff_hz"] = DEFAULT_FILTER_CUTOFF_HZ if seed_top and not wide and ratio == FILTER_RATIOS[0] \
                else float(min(cut, 0.45 * self.fs))
        return s

    def design(self, s: dict):
        """:func:`~rths_design.synthesis.loopshape` of settings ``s``."""
        kw = dict(s)
        if "target_pole_hz" in kw:
            kw["target"] = target_loop(kw.pop("bandwidth_hz"), SEED_POLES_HZ[0], kw.pop("target_pole_hz"),
                                       channels=self.m)
        elif "target" in self.fixed:
            kw["target"] = self.fixed["target"]
        return loopshape(self.plant, fs=self.fs, **kw)

    def candidate(self, i: int, shape) -> dict:
        key = (i, shape)
        if key not in self.cache:
            s = self.settings(i, shape)
            rec = {"settings": s}
            try:
                d = self.design(s)
                rec.update(design=d, margin=float(d.plant_margin))
            except NumericalError as e:
                rec.update(design=None, margin=-1.0, failure=str(e))
            except InputError as e:     # e.g. a shaped plant this setting's W made undetectable
                rec.update(design=None, margin=-1.0, failure=str(e), input_error=e)
            self.bar.update()
            self.cache[key] = rec
            self.tried.append(rec)
        return self.cache[key]

    def passes(self, i, ratio) -> bool:
        return self.candidate(i, ratio)["margin"] >= self.floor

    def largest_passing(self, ratio, start: int = 0):
        """Index of the largest f_b on the ladder (from ``start``) whose margin reaches the floor."""
        n = self.ladder.size
        if start >= n:
            return None
        if self.passes(start, ratio):
            return start
        if not self.passes(n - 1, ratio):
            return None
        lo, hi = start, n - 1              # lo fails, hi passes
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (lo, mid) if self.passes(mid, ratio) else (mid, hi)
        return hi

    def run(self, plant_set, delays) -> dict:
        """Each round: every ratio's largest passing f_b; the lowest E_T of them is checked on the
        set; if it fails, that ratio steps down and the round is repeated."""
        start = {r: 0 for r in self.shapes}
        try:
            while True:
                found = []
                for r in self.shapes:
                    i = self.largest_passing(r, start[r])
                    if i is None:
                        continue
                    c = self.candidate(i, r)
                    if "e_t" not in c:
                        c["e_t"] = chirp_tracking_error(self.plant, c["design"].discrete, self.x_d)
                    if np.isfinite(c["e_t"]):
                        found.append((c["e_t"], i, r))
                    else:
                        start[r] = i + 1
                if not found:
                    if any(start[r] < self.ladder.size and self.largest_passing(r, start[r]) is not None
                           for r in self.shapes):
                        continue
                    break
                e_t, i, r = min(found, key=lambda x: x[0])
                c = self.candidate(i, r)
                if "set_worst_spectral_radius" not in c:
                    rho = _set_radii(plant_set, delays, control.ss(c["design"].discrete))
                    c["set_worst_spectral_radius"] = float(np.max(rho))
                if c["set_worst_spectral_radius"] < 1.0:
                    return c
                start[r] = i + 1
        finally:
            self.bar.close()
        ok = [t for t in self.tried if t.get("design") is not None]
        if not ok:
            if all("input_error" in t for t in self.tried):     # the plant's fault, whatever the setting
                raise self.tried[0]["input_error"]
            raise NumericalError("no candidate setting could be designed: " + self.tried[0].get("failure", ""))
        b = max(ok, key=lambda t: (t["margin"] >= self.floor and t.get("set_worst_spectral_radius", 0) < 1,
                                   t["margin"]))
        s = b["settings"]
        why = (f"margin {b['margin']:.4f} below {self.floor:g}" if b["margin"] < self.floor else
               f"margin {b['margin']:.4f} reached, but the sampled tracking loop is unstable on the plant set "
               f"(spectral radius {b.get('set_worst_spectral_radius', math.nan):.4f})")
        raise NumericalError(f"{why}: no setting of the rule reaches the floor with a loop stable over the set "
                             f"({len(self.tried)} tried; the best: f_b {s.get('bandwidth_hz', math.nan):.3g} Hz, "
                             f"filter {s.get('filter_cutoff_hz', 'none')} Hz)")
