"""Compare, localize, name and fix: the diagnosis workflow.

Given a model (:class:`~.effects.Model`) and measured records ``(x_c, x_m)``:

1. **Compare**: the model's ``x_m`` for the recorded command; the gap is the
   normalized RMS error (percent) on the held-out part (below).
2. **Localize** (:func:`localize`): the frequency band where the measured FRF
   departs from the model's by more than 3 standard errors (coherence-based,
   :func:`~rths_design.identify.estimate_frf`); the amplitude dependence
   (the gap of each record against its RMS command); the residual's
   correlation with the sign of the velocity (friction-like) and with
   ``x_m^3`` (stiffness-like); its whiteness (Ljung-Box) and its largest
   cross-correlation with the command.
3. **Name**: every candidate of :data:`~.effects.EFFECTS` not yet in the
   model is fitted on the **first half of every record** (at most :data:`FIT_SAMPLES`; grid over the
   first parameter, then bounded least squares) and scored on the **second
   half** (held out): ``dLL = (N_eff / 2) ln(SSR_0 / SSR_1)``, with
   ``N_eff = N (1 - rho) / (1 + rho)`` for the lag-1 autocorrelation ``rho``
   of the residual (a colored residual carries fewer independent samples).
   A candidate is **significant** when ``2 dLL`` exceeds the chi-square
   quantile for its number of parameters at ``1 - alpha / m`` (``m``
   candidates tested: Bonferroni), or at ``1 - 2 alpha / m`` for effects whose
   null sits on the boundary (parameters >= 0: the chi-bar-square null puts
   half its mass at zero). It is **named** when it is significant and also
   explains at least ``min_explained`` of the held-out residual variance in
   excess of the noise floor: a significant effect that leaves most of the
   gap is not the answer; and it must do so **in every record that carries the gap** (at
   least :data:`CARRY_SHARE` of the excess) and make none worse, judged after the effects
   already found are refitted together with it: a model of the wrong structure fits one
   amplitude or band and not the others, and is not named (the verdict is then
   ``unexplained``, with :func:`localize` of the final model: where the gap lives). Of two
   effects one of which contains the other as a limit (:data:`~rths_design.plants.effects.NESTS`:
   a second mode above the band is an added mass), the simpler is named unless the larger
   beats it on the held-out halves by a likelihood-ratio test on the extra parameters.
   ``sensor_noise`` is named when no other candidate
   is, the residual is white and uncorrelated with the command, and its
   variance exceeds the declared noise floor (chi-square test).
4. **Fix and repeat**: the named effect is added, the model refitted, and
   the search repeated (so two hidden effects are found in turn), with all
   the effects found refitted together, until nothing is named (from the second
   round on, the :data:`REFIT_CANDIDATES` best candidates are each refitted with
   the effects found and ranked again by their held-out evidence). A search that
   names effects and still ends ``unexplained`` is retried from the next
   first-round names (at most :data:`ALTERNATIVES`), and the first path that
   explains the records is the result. ``none``:
   nothing named and the residual is consistent with the noise floor;
   ``unexplained``: a significant, colored gap that no candidate explains
   (after named effects: only if it holds more than ``UNEXPLAINED_SHARE`` of
   the first excess residual variance).

The noise floor is the model's declared ``noise_rms``; without it, it is
estimated from the residual's spectrum between 0.3 and 0.45 ``fs`` (where a
servo-hydraulic plant passes almost nothing, so the residual is the sensor).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.optimize
import scipy.signal
import scipy.stats
from threadpoolctl import threadpool_limits

from ..exceptions import InputError, ParameterError
from ..parallel import as_executor, map_ordered
from ..plants.effect_forms import predict
from ..plants.effects import EFFECTS, NESTS, effect_spec
from ..plants.model import Model
from .localize import _ljung_box, localize
from .results import Candidate, Diagnosis, _finite

__all__ = ["diagnose", "localize", "gap_percent"]

ALPHA = 0.01
#: Each record's fitting part is its first half, at most this many samples from its start
#: (8 s at 1024 Hz). **Decision**: the candidates' parameters are fitted on at most 8 s of each
#: record (a model is simulated from rest, so only the window is computed), the evidence is
#: scored on the whole second halves; a record of 3 x 60 s is fitted as fast as one of 3 x 16 s.
FIT_SAMPLES = 8192
MIN_EXPLAINED = 0.3
#: After effects were named, a remaining gap is called unexplained only above this share of the
#: first excess residual variance (a model-form remainder of a few percent is not a new effect).
UNEXPLAINED_SHARE = 0.05
#: When the search ends ``unexplained`` after naming effects, at most this many other first-round
#: names are tried as the first step (the next best first); the first path that explains the
#: records is taken (a greedy search turns wrong when a flexible effect mimics two true ones).
ALTERNATIVES = 2
#: Once effects are named, this many of the next round's best candidates are refitted together
#: with them and ranked again on the held-out halves (a candidate fitted against the earlier
#: effects' one-at-a-time values can mimic their bias: a flexible second mode then outranks the
#: true damping).
REFIT_CANDIDATES = 3


def gap_percent(model: Model, records, part: str = "held_out") -> float:
    """Normalized RMS error (percent) of the model's ``x_m`` on every record's held-out half.

    ``100 sqrt(sum e^2 / sum x_m^2)`` over the second halves of all the records together,
    ``e`` the measured minus the predicted ``x_m``.

    Parameters
    ----------
    model : Model
    records : sequence of Measured
    part : {"held_out", "fit"}
        The second halves (default), or ``"fit"`` for the first halves (any other value
        means the second halves).

    Returns
    -------
    float
        The gap, percent.

    Examples
    --------
    >>> from rths_design.diagnose import Measured
    >>> from rths_design.plants import Model, predict
    >>> import control
    >>> from rths_design.identify import band_limited_noise
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> x_c = band_limited_noise(256.0, 1.0, (0.5, 30.0), 0.05, seed=0)   # 1 s at 256 Hz, 0.05 in RMS
    >>> rig = Model(G, effects={"time_delay": (4e-3,)})                 # the "test": 4 ms late
    >>> x_m = predict(rig, x_c, 256.0) + 2e-5 * np.random.default_rng(0).standard_normal(x_c.size)
    >>> records = [Measured(x_c, x_m, 256.0, "wn 0.05 in")]
    >>> round(gap_percent(Model(G), records), 2), round(gap_percent(rig, records), 3)
    (35.73, 0.071)
    >>> round(gap_percent(Model(G), records, "fit"), 2)
    37.45
    """
    num = den = 0.0
    for r in records:
        e = r.x_m - predict(model, r.x_c, r.fs)
        s = _part(r.x_m.size, part)
        num += float(np.sum(e[s] ** 2))
        den += float(np.sum(r.x_m[s] ** 2))
    if not den > 0:
        raise InputError(f"x_m is zero in the {'first' if part == 'fit' else 'second'} half of every record")
    return 100.0 * math.sqrt(num / den)


def _part(n: int, part: str) -> slice:
    if part not in ("fit", "held_out"):
        raise ParameterError("part", f"must be 'fit' or 'held_out', got {part!r}")
    h = n // 2
    return slice(0, h) if part == "fit" else slice(h, n)


def _residuals(model: Model, records, part: str) -> np.ndarray:
    return np.concatenate([(r.x_m - predict(model, r.x_c, r.fs))[_part(r.x_m.size, part)] for r in records])


def _rho1(e: np.ndarray) -> float:
    e = e - e.mean()
    d = float(e @ e)
    return float(np.clip((e[1:] @ e[:-1]) / d, 0.0, 0.999)) if d > 0 else 0.0


def _noise_floor(model: Model, records) -> float:
    """Sensor noise RMS from the residual's spectrum between 0.3 and 0.45 fs (one-sided PSD x fs/2)."""
    vals = []
    for r in records:
        e = r.x_m - predict(model, r.x_c, r.fs)
        f, P = scipy.signal.welch(e, r.fs, nperseg=min(256, e.size))
        band = (f > 0.3 * r.fs) & (f < 0.45 * r.fs)
        vals.append(float(np.mean(P[band])) * r.fs / 2)
    return math.sqrt(float(np.mean(vals)))


def _fit_residual(make_model, records, fit_idx) -> np.ndarray:
    """Residuals of ``make_model()`` on the fitting halves; a model the data cannot carry (it
    diverges, or its effects do not combine) gets a large constant residual."""
    try:
        m = make_model()
        return np.concatenate([r.x_m[s] - predict(m, r.x_c[:s.stop], r.fs)[s] for r, s in zip(records, fit_idx)])
    except InputError:
        return np.full(sum(s.stop - s.start for s in fit_idx), 1e3)


def _ci95(resid, x, xlo, xhi, logs) -> tuple:
    """95% intervals of the parameters at the least-squares point ``x`` (log10 where ``logs``):
    finite-difference Jacobian, residual variance, the sample size replaced by the effective
    one of the (colored) residual."""
    k = x.size
    r0 = resid(x)
    J = np.empty((r0.size, k))
    for j in range(k):
        h = 1e-4 * max(xhi[j] - xlo[j], 1e-12)
        xp = x.copy()
        xp[j] = x[j] + h if x[j] + h <= xhi[j] else x[j] - h
        J[:, j] = (resid(xp) - r0) / (xp[j] - x[j])
    n_eff = r0.size * (1 - _rho1(r0)) / (1 + _rho1(r0))
    s2 = float(r0 @ r0) / max(r0.size - k, 1)
    try:
        cov = s2 * np.linalg.pinv(J.T @ J) * (r0.size / max(n_eff, 1.0))
        half = 1.96 * np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        half = np.full(k, np.nan)
    with np.errstate(over="ignore", invalid="ignore"):     # an unbounded interval: inf or NaN, as it is
        ends = [np.where(logs, 10.0 ** v, v) for v in (x - half, x + half)]
    return tuple((float(ends[0][j]), float(ends[1][j])) for j in range(k))


def _fit(model: Model, name: str, records, fit_idx) -> tuple:
    """Least-squares parameters of ``name`` on the fitting halves."""
    e = effect_spec(name, model.physical)
    k = len(e.params)
    lo, hi = np.array(e.lower, float), np.array(e.upper, float)
    logs = np.array(e.log)

    def to_x(p):
        return np.where(logs, np.log10(np.maximum(p, 1e-300)), p)

    def to_p(x):
        return np.where(logs, 10.0 ** x, x)

    xlo, xhi = to_x(lo), to_x(hi)

    def resid(x):
        return _fit_residual(lambda: model.with_effect(name, tuple(to_p(np.clip(x, xlo, xhi)))), records, fit_idx)

    def ssr(x):
        r = resid(x)
        return float(r @ r)

    grid = np.linspace(xlo[0], xhi[0], 9 if e.nonlinear else 25)
    best = None
    for g in grid:
        x0 = to_x(np.array(e.nominal, float))
        x0 = np.clip(np.where(np.isfinite(x0), x0, xhi), xlo, xhi)
        x0[0] = g
        if k == 1:
            val = ssr(x0)
        else:
            sol = scipy.optimize.least_squares(lambda y, g=g: resid(np.concatenate([[g], y])), x0[1:],
                                               bounds=(xlo[1:], xhi[1:]), max_nfev=30)
            x0 = np.concatenate([[g], sol.x])
            val = ssr(x0)
        if best is None or val < best[0]:
            best = (val, x0)
    x = best[1]
    if k == 1:
        i = int(np.argmin([abs(g - x[0]) for g in grid]))
        a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        sol = scipy.optimize.minimize_scalar(lambda t: ssr(np.array([t])), bounds=(a, b), method="bounded",
                                             options={"xatol": 1e-7 * (xhi[0] - xlo[0])})
        if sol.fun < best[0]:
            x = np.array([sol.x])
    else:
        sol = scipy.optimize.least_squares(resid, x, bounds=(xlo, xhi), max_nfev=60)
        if ssr(sol.x) < best[0]:
            x = sol.x
    p = to_p(np.clip(x, xlo, xhi))
    ci = _ci95(resid, x, xlo, xhi, logs)
    return tuple(float(v) for v in p), ci


def _refit(model: Model, found: list, records, fit_idx):
    """Joint bounded least squares of the parameters of every effect found (on the fitting halves),
    from their one-at-a-time values: an effect fitted before the next was found is biased by it."""
    names = [c.effect for c in found]
    specs = [effect_spec(n, model.physical) for n in names]
    x0, lo, hi, logs = [], [], [], []
    for n, e in zip(names, specs):
        for v, a, b, lg in zip(model.effects[n], e.lower, e.upper, e.log):
            x0.append(math.log10(v) if lg else v)
            lo.append(math.log10(a) if lg else a)
            hi.append(math.log10(b) if lg else b)
            logs.append(lg)
    x0, lo, hi, logs = (np.array(a, dtype=float) for a in (x0, lo, hi, logs))

    def build(x):
        p = np.where(logs, 10.0 ** x, x)
        eff, i = dict(model.effects), 0
        for n, e in zip(names, specs):
            eff[n] = tuple(float(v) for v in p[i:i + len(e.params)])
            i += len(e.params)
        return dataclasses.replace(model, effects=eff)

    def resid(x):
        return _fit_residual(lambda: build(np.clip(x, lo, hi)), records, fit_idx)

    r0 = resid(x0)
    sol = scipy.optimize.least_squares(resid, np.clip(x0, lo, hi), bounds=(lo, hi), max_nfev=40,
                                       x_scale=np.maximum(hi - lo, 1e-12) * 1e-3)
    if float(sol.fun @ sol.fun) >= float(r0 @ r0):
        return model, found
    x = np.clip(sol.x, lo, hi)
    refit = build(x)
    ci = _ci95(resid, x, lo, hi, logs)
    out, i = [], 0
    for c in found:
        k = len(refit.effects[c.effect])
        out.append(Candidate(c.effect, refit.effects[c.effect], ci[i:i + k], c.dll, c.threshold, c.explained,
                             c.gap_after))
        i += k
    return refit, out


def _candidate_fit(job):
    """``(params, ci, held-out residual)`` of one candidate, or None where it does not combine
    with the model's effects (a top-level function: an executor ships it with its data)."""
    model, name, records, fit_idx = job
    with threadpool_limits(limits=1, user_api="blas"):
        try:
            p, ci = _fit(model, name, records, fit_idx)
            return p, ci, _residuals(model.with_effect(name, p), records, "held_out")
        except InputError:
            return None


#: A record carries the gap when it holds at least this share of the excess held-out residual;
#: a candidate must explain ``min_explained`` of the excess in every record that carries it.
CARRY_SHARE = 0.1


def _per_record(res: np.ndarray, sizes) -> list:
    """Sums of squares of the concatenated held-out residual, record by record."""
    out, i = [], 0
    for n in sizes:
        out.append(float(res[i:i + n] @ res[i:i + n]))
        i += n
    return out


def _record_shares(ssr0_r, ssr1_r, sizes, sigma0) -> tuple:
    """Share of each record's excess held-out residual a candidate removes (NaN where the record
    does not carry the gap: less than :data:`CARRY_SHARE` of the excess; a record the candidate
    makes worse counts with its negative share whatever it carries)."""
    excess = [max(a - n * sigma0 ** 2, 0.0) for a, n in zip(ssr0_r, sizes)]
    total = sum(excess)
    out = []
    for a, b, ex in zip(ssr0_r, ssr1_r, excess):
        if total > 0 and ex >= CARRY_SHARE * total:
            out.append((a - b) / ex)
        elif b > a + max(CARRY_SHARE * total, 0.0):
            out.append((a - b) / max(ex, CARRY_SHARE * total, 1e-300))
        else:
            out.append(float("nan"))
    return tuple(out)


def _noise_candidate(res: np.ndarray, xc_hold: np.ndarray, sigma0: float, m: int, alpha: float):
    """Evidence that the residual is white noise louder than the declared floor."""
    n = res.size
    s2 = float(res @ res) / n
    ratio = s2 / max(sigma0 ** 2, 1e-300)
    dll = 0.5 * n * (ratio - 1.0 - math.log(ratio)) if ratio > 1 else 0.0
    thr = 0.5 * scipy.stats.chi2.ppf(1 - 2 * alpha / m, 1)
    white = _ljung_box(res) > alpha
    cc = scipy.signal.correlate(res - res.mean(), xc_hold - xc_hold.mean(), mode="full", method="fft")
    uncorrelated = np.max(np.abs(cc)) / (np.std(res) * np.std(xc_hold) * n + 1e-300) < 4 / math.sqrt(n)
    return Candidate("sensor_noise", (math.sqrt(s2),), ((math.sqrt(s2) * 0.95, math.sqrt(s2) * 1.05),), dll,
                     thr if (white and uncorrelated) else math.inf, 1.0, float("nan"))


def diagnose(model: Model, records, *, alpha: float = ALPHA, min_explained: float = MIN_EXPLAINED,
             max_effects: int = 3, candidates=None, progress: bool = False, executor=None) -> Diagnosis:
    """Find, name and fix what the model misses (module docstring).

    Parameters
    ----------
    model : Model
        The plant model to check (its ``noise_rms``, if declared, is the noise floor).
    records : sequence of Measured
        Ideally white-noise and chirp tests at two or more amplitudes.
    alpha : float
        Family-wise false-positive rate per round.
    min_explained : float
        Fraction of the excess held-out residual a named effect must explain.
    max_effects : int
        Most rounds of the search (effects named in turn).
    candidates : sequence of str, optional
        Restrict the library (default: every effect the model can take; the physical ones
        only with an ``actuator``).
    progress : bool
        A progress bar on stderr (tqdm) over the candidates of each round.
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Fits the candidates of a round in parallel (each fit is deterministic: the result is
        the same with any executor).

    Returns
    -------
    Diagnosis

    Raises
    ------
    InputError
        No records.
    ParameterError
        ``alpha`` outside (0, 0.5) or an unknown candidate.

    Examples
    --------
    Records of a loop 4 ms later than its model; the search, restricted to the delay so
    that the example is quick, names it and recovers it:

    >>> from rths_design.diagnose import Measured
    >>> from rths_design.plants import Model, predict
    >>> import control
    >>> from rths_design.identify import band_limited_noise
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> x_c = band_limited_noise(256.0, 1.0, (0.5, 30.0), 0.05, seed=0)   # 1 s at 256 Hz, 0.05 in RMS
    >>> rig = Model(G, effects={"time_delay": (4e-3,)})                 # the "test": 4 ms late
    >>> x_m = predict(rig, x_c, 256.0) + 2e-5 * np.random.default_rng(0).standard_normal(x_c.size)
    >>> records = [Measured(x_c, x_m, 256.0, "wn 0.05 in")]
    >>> d = diagnose(Model(G, noise_rms=2e-5), records, candidates=["time_delay"])
    >>> d.effect, round(d.parameters["tau_s"] * 1e3, 3)
    ('time_delay', 4.0)
    >>> round(d.gap_before, 2), round(d.gap_after, 3)                   # percent
    (35.73, 0.071)
    """
    executor = as_executor(executor)
    with threadpool_limits(limits=1, user_api="blas"):     # the same arithmetic in any executor's worker
        return _diagnose(model, list(records), alpha, min_explained, max_effects, candidates, progress, executor)


def _diagnose(model, records, alpha, min_explained, max_effects, candidates, progress, executor) -> Diagnosis:
    """:func:`diagnose`'s body, with BLAS held to one thread (its matrices are small; a
    multithreaded BLAS sums in another order, and the fits must not depend on where they run)."""
    if not records:
        raise InputError("give at least one record")
    if not (0 < alpha < 0.5):
        raise ParameterError("alpha", f"must be in (0, 0.5), got {alpha!r}")
    names = list(candidates) if candidates is not None else list(EFFECTS)
    for n in names:
        if n not in EFFECTS:
            raise ParameterError("candidates", f"unknown effect {n!r}")
    if model.actuator is None:
        names = [n for n in names if not EFFECTS[n].physical]
    declared = model.noise_rms is not None
    sigma0 = float(model.noise_rms) if declared else _noise_floor(model, records)
    fit_idx = [slice(0, min(_part(r.x_m.size, "fit").stop, FIT_SAMPLES)) for r in records]
    hold = [_part(r.x_m.size, "held_out") for r in records]
    sizes = [s.stop - s.start for s in hold]
    xc_hold = np.concatenate([r.x_c[s] for r, s in zip(records, hold)])
    n_hold = int(xc_hold.size)
    xm_hold2 = float(sum(np.sum(r.x_m[s] ** 2) for r, s in zip(records, hold)))
    if not xm_hold2 > 0:
        raise InputError("x_m is zero in the second (held-out) half of every record: nothing to compare")

    def gap(ssr):                     # gap_percent from a held-out sum of squared residuals
        return 100.0 * math.sqrt(ssr / xm_hold2)
    where = localize(model, records)
    res_first = _residuals(model, records, "held_out")
    gap0 = gap(float(res_first @ res_first))
    excess0 = max(float(res_first @ res_first) - n_hold * sigma0 ** 2, 1e-300)

    def holds(shares):
        return all(not (v < min_explained) for v in shares)

    def held_ssr(m):                  # a held-out sum of squares (floored: a ratio's denominator)
        r = _residuals(m, records, "held_out")
        return max(float(r @ r), 1e-300)

    def search(first=None):
        """The rounds of the search (module docstring, steps 3-4): ``(model, found, verdict,
        rounds)``; ``first`` = ``(round-1 ranking, candidate)`` takes that candidate in the first
        round instead of the best."""
        current, found, rounds, verdict = model, [], [], None
        for _ in range(max_effects):
            res0 = _residuals(current, records, "held_out")
            ssr0 = float(res0 @ res0)
            ssr0_r = _per_record(res0, sizes)
            rho = _rho1(res0)
            n_eff = n_hold * (1 - rho) / (1 + rho)
            excess = max(ssr0 - n_hold * sigma0 ** 2, 1e-300)
            if not ssr0 > 0:                  # the model reproduces the records exactly: nothing to name
                break
            loud = n_eff * (ssr0 / n_hold) / max(sigma0 ** 2, 1e-300) > scipy.stats.chi2.ppf(1 - alpha,
                                                                                          max(n_eff, 1.0))
            if found and not loud:            # what is left is the noise floor: done
                break
            if first is not None and not rounds:
                ranked, named = list(first[0]), [first[1]]
            else:
                ranked = _ranking(current, ssr0, ssr0_r, n_eff, excess, len(rounds) + 1, res0)
                named = [c for c in ranked if c.significant and c.effect != "sensor_noise"
                         and c.explained >= min_explained]
            rounds.append(tuple(ranked))

            def judged(c):                  # with every effect found so far refitted together
                """``(trial model, candidates, per-record shares, held-out SSR or None)``; the SSR of a
                first-round candidate (no refit) is computed only when asked (:func:`held_ssr`)."""
                trial, with_c = current.with_effect(c.effect, c.params), found + [c]
                if not found:
                    return trial, with_c, c.per_record, None
                trial, with_c = _refit(trial, with_c, records, fit_idx)
                r = _residuals(trial, records, "held_out")
                return (trial, with_c, _record_shares(ssr0_r, _per_record(r, sizes), sizes, sigma0),
                        max(float(r @ r), 1e-300))

            options = []                    # those that hold in every record carrying the gap
            for c in named:
                trial, with_c, shares, ssr = judged(c)
                if not holds(shares):
                    continue
                score = (0.5 * n_eff * math.log(ssr0 / ssr) if found else c.dll) - c.threshold
                options.append((score, c, trial, with_c, ssr))
                if not found or len(options) == REFIT_CANDIDATES:
                    break
            chosen = None
            if options:                     # the best after the refit (the first of equals)
                _, c, trial, with_c, ssr = max(options, key=lambda o: o[0])
                for b in (b for b in named if b.effect in NESTS.get(c.effect, ())):   # the simpler, unless beaten
                    tb, wb, sb, ssr_b = judged(b)
                    k_extra = len(effect_spec(c.effect, model.physical).params) - len(
                        effect_spec(b.effect, model.physical).params)
                    if holds(sb) and n_eff * math.log((ssr_b or held_ssr(tb)) / (ssr or held_ssr(trial))) \
                            < scipy.stats.chi2.ppf(1 - alpha, k_extra):
                        trial, with_c = tb, wb
                        break
                chosen = (trial, with_c)
            if chosen is not None:
                current, found = chosen
                continue
            noise = [c for c in ranked if c.effect == "sensor_noise" and c.significant]
            if noise and all(not c.significant for c in ranked if c.effect != "sensor_noise"):
                c = noise[0]
                current = current.with_effect("sensor_noise", c.params)
                found.append(c)
                break
            # nothing named: is what is left just noise?
            colored = _ljung_box(res0) < alpha
            if loud and colored and (not found or excess > UNEXPLAINED_SHARE * excess0):
                verdict = "unexplained"
            break
        return current, found, verdict, rounds

    def _ranking(current, ssr0, ssr0_r, n_eff, excess, k, res0):
        """Every candidate fitted and scored against ``current`` (round ``k``), best first."""
        pool = [n for n in names if n not in current.effects and n != "sensor_noise"]
        m = len(pool) + 1
        ranked = []
        jobs = [(current, n, records, fit_idx) for n in pool]
        fits = map_ordered(_candidate_fit, jobs, executor, progress=progress, desc=f"diagnosis, round {k}",
                           unit="candidate")
        for n, fitted in zip(pool, fits):
            if fitted is None:          # not combinable with the effects already in the model
                continue
            p, ci, res1 = fitted
            e = effect_spec(n, current.physical)
            ssr1 = float(res1 @ res1)
            dll = 0.5 * n_eff * math.log(ssr0 / ssr1) if ssr1 > 0 else math.inf
            q = 1 - (2 * alpha / m if e.boundary else alpha / m)
            thr = 0.5 * scipy.stats.chi2.ppf(q, len(e.params))
            ranked.append(Candidate(n, p, ci, dll, thr, (ssr0 - ssr1) / excess, gap(ssr1),
                                    _record_shares(ssr0_r, _per_record(res1, sizes), sizes, sigma0)))
        if declared and "sensor_noise" in names and "sensor_noise" not in current.effects:
            ranked.append(_noise_candidate(res0, xc_hold, sigma0, m, alpha))
        ranked.sort(key=lambda c: c.dll - c.threshold, reverse=True)
        return ranked

    current, found, verdict, rounds = search()
    first_ranking = rounds[0] if rounds else ()
    if verdict == "unexplained" and found:      # the greedy path's first name may be the wrong turn
        others = [c for c in first_ranking if c.significant and c.effect not in ("sensor_noise", found[0].effect)
                  and c.explained >= min_explained and holds(c.per_record)]
        for c in others[:ALTERNATIVES]:
            alt = search((first_ranking, c))
            if alt[2] != "unexplained":
                current, found, verdict, rounds = alt
                break
    def entry(c):
        params = effect_spec(c.effect, model.physical).params
        return {"effect": c.effect, "parameters": dict(zip(params, c.params)),
                "ci95": {k: list(v) for k, v in zip(params, c.ci)}, "evidence": _finite(c.dll),
                "threshold": _finite(c.threshold), "explained": _finite(c.explained)}
    effects = tuple(entry(c) for c in found)
    if verdict == "unexplained":
        effects = effects + ({"effect": "unexplained", "where": localize(current, records)},)
    first = effects[0]["effect"] if effects else "none"
    params = effects[0].get("parameters", {}) if effects else {}
    res_end = _residuals(current, records, "held_out")
    return Diagnosis(effect=first, effects=effects, parameters=params, ranking=first_ranking,
                     gap_before=gap0, gap_after=gap(float(res_end @ res_end)), where=where, model=current,
                     noise_rms=sigma0, noise_declared=declared, rounds=tuple(rounds),
                     residual_rms=float(np.sqrt(np.mean(res_end ** 2))))
