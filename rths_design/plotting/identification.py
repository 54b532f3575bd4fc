"""Figures of the records" stages: the PDC (seed Fig. 4.7), an identified fit against its FRF, and a
diagnosis (measured against the model before and after).
"""

from __future__ import annotations

import numpy as np

from ..identify.frf import estimate_frf
from ..plants.effect_forms import predict
from ..uncertainty.parametric import realize
from ._base import pyplot

__all__ = ["pdc_figure", "identify_figure", "diagnosis_figure"]


def pdc_figure(result, model, f_hz=None):
    """Seed Fig. 4.7 (the PDC) beside the worst realizations' magnitudes (Figs. 4.4-4.6 style).

    Parameters
    ----------
    result : PdcResult
        From :func:`rths_design.uncertainty.performance_degradation_curve`.
    model : ActuatorModel
        The nominal physical model the curve was computed for (Table 4.1).
    f_hz : array_like, optional
        Frequency grid of the magnitudes (default 1 to 200 Hz).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: the maximum system gain (in/in) against the normalized bound ``b``
        (log scale; the nominal peak and the first unstable bound marked), and ``|x_m /
        x_c|`` of the nominal model and of the worst realization at up to about five bounds.

    Examples
    --------
    >>> from rths_design.plants import TABLE_4_1
    >>> from rths_design.uncertainty import performance_degradation_curve
    >>> r = performance_degradation_curve(TABLE_4_1, "k", [0.0, 0.5], samples=20, seed=1)
    >>> fig = pdc_figure(r, TABLE_4_1, f_hz=np.geomspace(1, 200, 100))
    >>> len(fig.axes), fig.axes[0].get_title()
    (2, 'Seed Fig. 4.7: performance degradation curve')
    >>> pyplot().close(fig)
    """
    f = np.geomspace(1.0, 200.0, 600) if f_hz is None else np.asarray(f_hz, float)
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    finite = np.isfinite(result.msg)
    a1.plot(result.bounds[finite], result.msg[finite], "o-", ms=3, label=", ".join(result.names))
    if result.unstable_from is not None:
        a1.axvline(result.unstable_from, color="C3", ls=":", label=f"unstable from b = {result.unstable_from:g}")
    a1.axhline(result.nominal_peak, color="k", lw=0.8, label=f"nominal peak {result.nominal_peak:.3g}")
    a1.set_yscale("log")
    a1.set_xlabel("normalized uncertainty bound b")
    a1.set_ylabel("maximum system gain (in/in)")
    a1.set_title("Seed Fig. 4.7: performance degradation curve")
    nominal = realize(model, result.names, np.ones((1, len(result.names))))
    a2.loglog(f, np.abs(nominal.frequency_response(f)[0]), "k", lw=2, label="nominal")
    idx = np.flatnonzero(finite)
    for k in idx[:: max(1, idx.size // 5)]:
        w = realize(model, result.names, result.worst_factors[k:k + 1])
        a2.loglog(f, np.abs(w.frequency_response(f)[0]), "-.", lw=1,
                  label=f"worst case, b = {result.bounds[k]:g}")
    a2.set_xlabel("frequency (Hz)")
    a2.set_ylabel("|x_m / x_c| (in/in)")
    a2.set_title("worst-case realizations (seed Figs. 4.4-4.6)")
    for ax in (a1, a2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def identify_figure(frf, fit):
    """Measured FRF against the fit: magnitude, phase and coherence per entry.

    Parameters
    ----------
    frf : Frf
        The estimated FRF (:func:`rths_design.identify.estimate_frf` or
        :func:`~rths_design.identify.frf_from_records`), ``p x m`` entries.
    fit : FitResult
        Its rational fit (:func:`rths_design.identify.fit_frf`); the fit band is shaded.

    Returns
    -------
    matplotlib.figure.Figure
        Three rows (magnitude, phase in degrees, coherence against frequency in Hz) and one
        column per entry of the FRF; the title gives chi-square per degree of freedom and
        the largest magnitude and phase errors in the band.

    Examples
    --------
    >>> import control
    >>> from rths_design.plants import Model, predict
    >>> from rths_design.identify import band_limited_noise, estimate_frf, fit_frf
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> x_c = band_limited_noise(256.0, 4.0, (0.5, 60.0), 0.05, seed=0)
    >>> x_m = predict(Model(G), x_c, 256.0) + 1e-5 * np.random.default_rng(0).standard_normal(x_c.size)
    >>> frf = estimate_frf(x_c, x_m, 256.0)
    >>> fig = identify_figure(frf, fit_frf(frf, 4, band_hz=(1.0, 50.0)))
    >>> len(fig.axes), fig.axes[0].get_title()
    (3, 'G: data vs fit')
    >>> pyplot().close(fig)
    """
    p, m = frf.H.shape[:2]
    f = frf.f_hz
    model = fit.response(f)
    plt = pyplot()
    fig, axes = plt.subplots(3, p * m, figsize=(5 * p * m, 8), squeeze=False, sharex=True)
    for i in range(p):
        for j in range(m):
            c = i * m + j
            lab = f"G{i + 1}{j + 1}" if p * m > 1 else "G"
            axes[0, c].loglog(f, np.abs(frf.H[i, j]), ".", ms=2, label=f"measured {lab} ({frf.estimator})")
            axes[0, c].loglog(f, np.abs(model[i, j]), "C3", label="fit")
            axes[1, c].semilogx(f, np.degrees(np.unwrap(np.angle(frf.H[i, j]))), ".", ms=2)
            axes[1, c].semilogx(f, np.degrees(np.unwrap(np.angle(model[i, j]))), "C3")
            axes[2, c].semilogx(f, frf.coherence[i, j], "C2")
            axes[0, c].set_title(f"{lab}: data vs fit")
            axes[0, c].set_ylabel("magnitude")
            axes[1, c].set_ylabel("phase (deg)")
            axes[2, c].set_ylabel("coherence")
            axes[2, c].set_xlabel("frequency (Hz)")
            axes[2, c].set_ylim(0, 1.05)
            for a in axes[:, c]:
                a.grid(True, which="both", alpha=0.3)
                a.axvspan(fit.f_hz[0], fit.f_hz[-1], color="0.9", zorder=0)
            axes[0, c].legend(fontsize=8)
    fig.suptitle(f"identification: chi2/dof {fit.chi2_dof:.3g}, max |error| "
                 f"{100 * fit.max_magnitude_error:.2f}% / {fit.max_phase_error_deg:.2f} deg in the band")
    fig.tight_layout()
    return fig


def diagnosis_figure(model, diagnosis, records):
    """Measured vs model before and after the diagnosis: time (held-out half of the first
    record) and FRF magnitude of every record, with the localized band shaded.

    Parameters
    ----------
    model : rths_design.diagnose.Model
        The model as given to :func:`~rths_design.diagnose.diagnose`.
    diagnosis : rths_design.diagnose.Diagnosis
        Its result (the fixed model, the gaps, the localized bands).
    records : sequence of rths_design.diagnose.Measured
        The records it was diagnosed on.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: ``x_m`` (in) measured, by the model and by the fixed model on the held-out
        half of the first record; and the measured FRF magnitudes (where coherence exceeds
        0.5) against the linear parts of both models.

    Examples
    --------
    >>> import control
    >>> from rths_design.diagnose import Measured, diagnose
    >>> from rths_design.plants import Model, predict
    >>> from rths_design.identify import band_limited_noise
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> x_c = band_limited_noise(256.0, 1.0, (0.5, 30.0), 0.05, seed=0)
    >>> x_m = predict(Model(G), x_c, 256.0) + 1e-4 * np.random.default_rng(1).standard_normal(x_c.size)
    >>> records = [Measured(x_c, x_m, 256.0, "noisy")]
    >>> model = Model(G, noise_rms=2e-5)
    >>> fig = diagnosis_figure(model, diagnose(model, records, candidates=["sensor_noise"]), records)
    >>> len(fig.axes), fig.axes[0].get_title()
    (2, 'Diagnosis: noisy')
    >>> pyplot().close(fig)
    """
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 7))
    r = records[0]
    t = np.arange(r.x_m.size) / r.fs
    h = r.x_m.size // 2
    a1.plot(t[h:], r.x_m[h:], "k", lw=1, label="measured")
    a1.plot(t[h:], predict(model, r.x_c, r.fs)[h:], "C1--", lw=1, label=f"model ({diagnosis.gap_before:.2f}%)")
    a1.plot(t[h:], predict(diagnosis.model, r.x_c, r.fs)[h:], "C2:", lw=1.5,
            label=f"with {', '.join(e['effect'] for e in diagnosis.effects) or 'nothing'} "
                  f"({diagnosis.gap_after:.2f}%)")
    a1.set_xlabel("time (s), held-out half")
    a1.set_ylabel("x_m (in)")
    a1.set_title(f"Diagnosis: {r.label}")
    a1.legend(fontsize=8)
    for k, rec in enumerate(records):
        frf = estimate_frf(rec.x_c, rec.x_m, rec.fs)
        ok = (frf.coherence[0, 0] > 0.5) & (frf.f_hz > 0)          # the excited band only
        a2.loglog(frf.f_hz[ok], np.abs(frf.H[0, 0, ok]), ".", ms=3, color=f"C{k}", alpha=0.7,
                  label=f"measured (coherence > 0.5), {rec.label}")
    f = np.logspace(-1, np.log10(0.45 * records[0].fs), 300)
    a2.loglog(f, np.abs(model.linear_plant()(2j * np.pi * f)), "k--", label="model (linear part)")
    a2.loglog(f, np.abs(diagnosis.model.linear_plant()(2j * np.pi * f)), "k:", label="fixed model (linear part)")
    for b in diagnosis.where.get("band_hz", []):
        if b:
            a2.axvspan(b[0], b[1], color="r", alpha=0.08)
    a2.set_xlabel("frequency (Hz)")
    a2.set_ylabel("|x_m / x_c|")
    a2.grid(True, which="both", alpha=0.3)
    a2.legend(fontsize=7)
    fig.tight_layout()
    return fig
