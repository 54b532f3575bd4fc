"""Where a model and its records disagree: the band, the amplitude, the residual's signatures.

Step 2 of the diagnosis workflow (:mod:`rths_design.diagnose.workflow`): :func:`localize` says
where the gap lives before anything is named, and where it is left when nothing explains it
(the ``where`` of an ``unexplained`` verdict).
"""

from __future__ import annotations

import numpy as np
import scipy.signal
import scipy.stats

from ..identify.frf import estimate_frf
from ..plants.effect_forms import predict
from ..plants.model import Model

__all__ = ["localize"]


def _ljung_box(e: np.ndarray, lags: int = 20) -> float:
    e = e - e.mean()
    n = e.size
    d = float(e @ e)
    if d == 0:
        return 1.0
    r = np.array([(e[k:] @ e[:-k]) / d for k in range(1, lags + 1)])
    q = n * (n + 2) * np.sum(r ** 2 / (n - np.arange(1, lags + 1)))
    return float(scipy.stats.chi2.sf(q, lags))


def localize(model: Model, records) -> dict:
    """Where the model and the records disagree (module docstring, step 2).

    Parameters
    ----------
    model : Model
    records : sequence of Measured

    Returns
    -------
    dict
        ``band_hz``: per record, ``[low, high]`` (Hz) of the bins where the measured FRF is
        more than 3 standard errors (coherence above 0.5) from the model's own FRF: the
        response of :func:`~rths_design.plants.predict` to the same command, estimated with the
        same Welch settings, so that the command's hold, the delays, the nonlinear effects and
        the estimator's leakage at the edges of the excitation are in both; or
        None; ``amplitude``: per record, its label, command RMS (in) and gap (percent, whole
        record); ``residual_vs_velocity_sign`` and ``residual_vs_x_m_cubed``: correlations of
        the residual; ``whiteness_p``: Ljung-Box p-value (20 lags) of the residual;
        ``max_input_residual_correlation``: the largest normalized cross-correlation of
        residual and command.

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
    >>> w = localize(Model(G), records)
    >>> w["band_hz"], round(w["amplitude"][0]["gap_pct"], 1), round(w["max_input_residual_correlation"], 2)
    ([[8.0, 44.0]], 36.9, 0.8)
    >>> localize(rig, records)["band_hz"]                               # the right model: nowhere
    [None]
    """
    out = {}
    bands, amps, residuals = [], [], []
    for r in records:
        frf = estimate_frf(r.x_c, r.x_m, r.fs)
        f = frf.f_hz
        Hm = frf.H[0, 0]
        xp = predict(model, r.x_c, r.fs)
        Gz = estimate_frf(r.x_c, xp, r.fs).H[0, 0]       # like with like (docstring)
        se = np.maximum(frf.std_error[0, 0], 1e-12) if frf.std_error is not None else np.full(f.size, np.inf)
        z = np.abs(Hm - Gz) / (se * np.maximum(np.abs(Hm), 1e-300))     # std_error is relative to |H|
        coh = frf.coherence[0, 0]
        ok = (coh > 0.5) & (f > 0)
        bad = f[ok & (z > 3)]
        bands.append([float(bad.min()), float(bad.max())] if bad.size else None)
        e = r.x_m - xp
        residuals.append(e)
        amps.append({"record": r.label, "command_rms_in": float(np.std(r.x_c)),
                     "gap_pct": float(100 * np.sqrt(np.mean(e ** 2) / np.mean(r.x_m ** 2)))})
    out["band_hz"] = bands
    out["amplitude"] = amps
    es = np.concatenate(residuals)
    xm = np.concatenate([r.x_m for r in records])
    xc = np.concatenate([r.x_c for r in records])
    v = np.sign(np.gradient(xm))
    out["residual_vs_velocity_sign"] = float(np.corrcoef(es, v)[0, 1]) if np.std(es) > 0 else 0.0
    out["residual_vs_x_m_cubed"] = float(np.corrcoef(es, xm ** 3)[0, 1]) if np.std(es) > 0 else 0.0
    out["whiteness_p"] = _ljung_box(es)
    cc = scipy.signal.correlate(es - es.mean(), xc - xc.mean(), mode="full", method="fft")
    out["max_input_residual_correlation"] = float(np.max(np.abs(cc)) / (np.std(es) * np.std(xc) * es.size + 1e-300))
    return out
