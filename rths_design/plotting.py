"""Matplotlib figures used by the command line and the studies.

Every figure has labelled axes with units, a legend, log-frequency axes in Hz
and the seed's figure number in its title. Figures are written atomically
(:func:`save_figure`). The non-interactive Agg backend is used, so no display
is needed.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .diagnose import predict
from .exceptions import InputError
from .identify.frf import estimate_frf
from .io import atomic_write
from .lti import frequency_response
from .rths.analysis import sampled_response
from .rths.continuous import reference_response, rths_response
from .rths.sensitivity import max_allowable_delay
from .uncertainty.parametric import realize

__all__ = ["pyplot", "save_figure", "figure_format", "design_figure", "analysis_figure", "pdc_figure",
           "identify_figure", "simulation_figure", "knob_figure", "diagnosis_figure"]


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend, imported on first use (so that a
    command that draws nothing does not pay for matplotlib).

    Returns
    -------
    module
        ``matplotlib.pyplot``.

    Examples
    --------
    >>> plt = pyplot()
    >>> plt.get_backend().lower()
    'agg'
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


#: Figure file types, by suffix.
FIGURE_FORMATS = ("png", "pdf", "svg")


def figure_format(path) -> str:
    """The figure format named by ``path``'s suffix, or an :class:`InputError`."""
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise InputError(f"{path}: unsupported figure type {('.' + fmt) if fmt else '(none)'!r} "
                         f"(use {', '.join('.' + f for f in FIGURE_FORMATS)})")
    return fmt


def save_figure(fig, path) -> None:
    """Write ``fig`` (PNG, PDF or SVG by suffix) through a temporary file (never half-written)."""
    fmt = figure_format(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=110, bbox_inches="tight")
    pyplot().close(fig)
    atomic_write(path, buf.getvalue())


def _db(x):
    return 20 * np.log10(np.maximum(np.abs(x), 1e-300))


def design_figure(design, f_hz=None, title: str = ""):
    """Seed Figs. 6.9/6.10 (SISO) or Fig. 8.4-style singular values (MIMO) of a loop-shaping design.

    Parameters
    ----------
    design : rths_design.synthesis.LoopShapingDesign
    f_hz : array_like, optional
        Frequency grid (default 0.1 Hz to the Nyquist frequency).
    title : str
        Prefix of the figure title (e.g. the plant file).
    """
    fs = design.fs
    f = np.logspace(-1, np.log10(0.999 * fs / 2), 500) if f_hz is None else np.asarray(f_hz, float)
    G = frequency_response(design.plant, f)
    Gd = frequency_response(design.target, f)
    L = design.loop(f)
    m = G.shape[0]
    I = np.eye(m)[:, :, None]
    Lt = L.transpose(2, 0, 1)
    S = np.linalg.inv(np.eye(m) + Lt).transpose(1, 2, 0)
    T = I - S
    Y = design.closed_loop(f, discrete=False)
    Y0 = design.closed_loop(f, discrete=False, feedback_filter=False)
    Yz = design.closed_loop(f)
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    (a1, a2), (a3, a4) = axes
    if m == 1:
        a1.semilogx(f, _db(G[0, 0]), label="plant G")
        a1.semilogx(f, _db(Gd[0, 0]), "--", label="target loop Gd")
        a1.semilogx(f, _db(L[0, 0]), label="loop G H")
        a1.semilogx(f, _db(T[0, 0]), label="T_s")
        a1.semilogx(f, _db(S[0, 0]), label="S_s")
        a1.set_title(f"{title}loop shape (seed Fig. 6.9)")
        for ax, data, lab in ((a2, G, "plant G"), (a2, Y0, "closed loop without Fs"),
                              (a2, Y, "closed loop with Fs"), (a2, Yz, f"sampled at {fs:g} Hz")):
            ax.semilogx(f, np.abs(data[0, 0]), label=lab)
        a2.set_title("closed-loop magnitude x_m/x_d (seed Fig. 6.10)")
        a2.set_ylabel("magnitude (in/in)")
        for data, lab in ((G, "plant G"), (Y0, "closed loop without Fs"), (Y, "closed loop with Fs"),
                          (Yz, f"sampled at {fs:g} Hz")):
            a3.semilogx(f, np.degrees(np.unwrap(np.angle(data[0, 0]))), label=lab)
        a3.set_title("closed-loop phase (seed Fig. 6.10)")
        a3.set_ylabel("phase (deg)")
        a3.set_ylim(-360, 90)
        err = np.abs(Yz[0, 0] - 1)
        a4.loglog(f, np.maximum(err, 1e-6), label="|1 - x_m/x_d| (sampled)")
        a4.loglog(f, np.maximum(np.abs(G[0, 0] - 1), 1e-6), "--", label="|1 - G| (plant alone)")
        a4.set_title("tracking error magnitude")
        a4.set_ylabel("|error| (in/in)")
    else:
        sv = lambda M: np.linalg.svd(M.transpose(2, 0, 1), compute_uv=False)  # noqa: E731
        for data, lab, ls in ((G, "plant G", "-"), (Gd, "target Gd", "--"), (L, "loop G H", "-"),
                              (T, "T_s", "-"), (S, "S_s", "-")):
            s = sv(data)
            line, = a1.semilogx(f, _db(s[:, 0]), ls, label=f"{lab} (max, min)")
            a1.semilogx(f, _db(s[:, -1]), ls, color=line.get_color(), alpha=0.5)
        a1.set_title(f"{title}singular values (seed Fig. 8.4)")
        for i in range(m):
            for j in range(m):
                a2.semilogx(f, np.abs(Yz[i, j]), "-" if i == j else ":", label=f"|T{i + 1}{j + 1}|")
        a2.set_title(f"closed-loop x_m/x_d, sampled at {fs:g} Hz")
        a2.set_ylabel("magnitude (in/in)")
        for i in range(m):
            a3.semilogx(f, np.degrees(np.unwrap(np.angle(Yz[i, i]))), label=f"T{i + 1}{i + 1}")
            a3.semilogx(f, np.degrees(np.unwrap(np.angle(G[i, i]))), "--", label=f"G{i + 1}{i + 1}")
        a3.set_title("diagonal phase")
        a3.set_ylabel("phase (deg)")
        a3.set_ylim(-360, 90)
        for i in range(m):
            for j in range(m):
                if i != j:
                    a4.loglog(f, np.maximum(np.abs(Yz[i, j]), 1e-8), label=f"|T{i + 1}{j + 1}| (sampled)")
                    a4.loglog(f, np.maximum(np.abs(G[i, j]), 1e-8), "--", label=f"|G{i + 1}{j + 1}| (plant)")
        a4.set_title("coupling")
        a4.set_ylabel("magnitude (in/in)")
    a1.set_ylabel("magnitude (dB)")
    for ax in axes.ravel():
        ax.set_xlabel("frequency (Hz)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"H-infinity loop shaping: gamma {design.gamma:.3f} (gamma_min {design.gamma_min:.3f}), "
                 f"controller {design.order} states at {fs:g} Hz")
    fig.tight_layout()
    return fig


def analysis_figure(result, plant, controller, spec, *, integrator: str = "cr",
                    delay_samples: int = 0, title: str = ""):
    """Seed Figs. 7.3-7.5 (SDOF) or 8.10-8.11 (two floors) for an :func:`rths.analyze` result."""
    shown = [(lab, p) for lab, p in spec.shown][:3]
    n = shown[0][1].dofs if shown else 1
    fmax = 0.45 / controller.dt if controller.dt else 100.0
    f = np.geomspace(0.1, fmax, 1500)
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    (a1, a2), (a3, a4) = axes
    mag_axes = [a1, a2] if n == 2 else [a1]
    for k, (lab, p) in enumerate(shown):
        color = f"C{k}"
        ref = reference_response(p, f)
        cont = rths_response(p, plant, controller, f) if "continuous" in result.timing else None
        samp = sampled_response(p, plant, controller, f, integrator=integrator,
                                delay_samples=delay_samples) if "sampled" in result.timing else None
        for j, ax in enumerate(mag_axes):
            ax.loglog(f, np.abs(ref[j]), ":", color=color, label=f"{lab}: reference")
            if cont is not None:
                ax.loglog(f, np.abs(cont[j]), "-", color=color, label=f"{lab}: RTHS, continuous")
            if samp is not None:
                ax.loglog(f, np.abs(samp[j]), "--", color=color, alpha=0.7, label=f"{lab}: RTHS, sampled")
    fig_no = "8.10/8.11" if n == 2 else "7.4"
    for j, ax in enumerate(mag_axes):
        ax.set_title(f"{title}x_d / a_g{' floor ' + str(j + 1) if n == 2 else ''} (seed Fig. {fig_no})")
        ax.set_ylabel("|x_d / a_g| (s^2)")
    s = result.sweeps.get("sampled")
    if n == 1:
        if result.e_ss_sweep:
            vals = np.array(result.e_ss_sweep["values"])
            es = np.array([np.nan if e is None else e for e in result.e_ss_sweep["e_ss"]])
            a2.semilogy(vals, es, "o-", ms=3, label="E_SS, continuous analysis")
            a2.set_title("normalized system error E_SS, eq. (7.1) (seed Fig. 7.5)")
            a2.set_xlabel(spec.parameter)
            a2.set_ylabel("E_SS")
        else:
            a2.set_title("E_SS sweep: needs a family sweep and the continuous analysis")
    if s is not None:
        a3.plot(s.values, s.measure, "o-", ms=3, label=f"sampled ({s.timing})")
        a3.axhline(1.0, color="k", lw=0.8)
        if s.limit is not None:
            a3.axvline(s.limit, color="C3", ls=":", label=f"limit {s.limit:.4g}")
        a3.set_title("sampled-data loop: spectral radius (> 1 unstable)")
        a3.set_xlabel(spec.parameter)
        a3.set_ylabel("spectral radius")
    c = result.sweeps.get("continuous")
    if n == 1 and spec.sweep.size:
        vals = spec.sweep
        dtm = [max_allowable_delay(spec.member(float(x))) * 1e3 for x in vals]
        a4.semilogy(vals, dtm, label="delta_t_max = C_t / (K_e - M_e w^2)")
        a4.set_title("maximum allowable delay (seed Fig. 7.3)")
        a4.set_xlabel(spec.parameter)
        a4.set_ylabel("delay (ms)")
    elif spec.sweep.size:
        modes = np.array([spec.member(float(x)).frequencies_hz for x in spec.sweep])
        for j in range(modes.shape[1]):
            a4.plot(spec.sweep, modes[:, j], label=f"reference mode {j + 1}")
        for sw, style in ((s, ":"), (c, "--")):
            if sw is not None and sw.limit is not None:
                a4.axvline(sw.limit, color="C3", ls=style, label=f"{sw.method} limit {sw.limit:.4g}")
        a4.set_title("reference modes over the sweep")
        a4.set_xlabel(spec.parameter)
        a4.set_ylabel("frequency (Hz)")
    for ax in axes.ravel():
        if ax.lines:
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
        if ax in mag_axes:
            ax.set_xlabel("frequency (Hz)")
    fig.tight_layout()
    return fig


def pdc_figure(result, model, f_hz=None):
    """Seed Fig. 4.7 (the PDC) beside the worst realizations' magnitudes (Figs. 4.4-4.6 style)."""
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
    """Measured FRF against the fit: magnitude, phase and coherence per entry."""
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


def simulation_figure(result, title: str = ""):
    """Seed Figs. 7.7 / 8.12 style: reference against RTHS, tracking, and the x_d-x_m plot."""
    df = result.frame
    dofs = [c[3:] for c in df.columns if c.startswith("x_d")]
    plt = pyplot()
    fig, axes = plt.subplots(len(dofs), 2, figsize=(13, 3.6 * len(dofs)), squeeze=False)
    for i, s in enumerate(dofs):
        a, b = axes[i]
        a.plot(df.t, df[f"x_ref{s}"], "k", lw=1, label="reference")
        a.plot(df.t, df[f"x_d{s}"], "C0", lw=0.8, label="RTHS x_d")
        a.plot(df.t, df[f"x_m{s}"], "C3--", lw=0.6, label="measured x_m")
        m = result.metrics[f"dof{i + 1}"]
        a.set_title(f"{title}DOF {i + 1}: E_RTHS {m['E_RTHS']:.1f}%, E_T {m['E_T']:.1f}%")
        a.set_xlabel("time (s)")
        a.set_ylabel("displacement (in)")
        a.legend(fontsize=8)
        b.plot(df[f"x_d{s}"], df[f"x_m{s}"], lw=0.5)
        lim = float(np.max(np.abs(df[f"x_d{s}"]))) or 1.0
        b.plot([-lim, lim], [-lim, lim], "k:", lw=0.8)
        b.set_xlabel("desired x_d (in)")
        b.set_ylabel("measured x_m (in)")
        b.set_title("x_d - x_m (a 45-degree line is perfect tracking)")
        for ax in (a, b):
            ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


#: Knobs searched on a log scale (frequencies): plotted on log axes.
_KNOB_UNITS = {"bandwidth_hz": "target loop gain f_b (Hz)", "low_hz": "target low pole (Hz)",
               "high_hz": "target high pole (Hz)", "rolloff_hz": "pre-compensator roll-off (Hz)",
               "filter_cutoff_hz": "feedback filter cutoff (Hz)", "filter_damping": "feedback filter damping",
               "gamma_factor": "gamma / gamma_min", "design_point": "design plant (family parameter)"}


def knob_figure(sensitivity: dict, labels, parameter: str):
    """The predicted RTHS limit of each scenario against each knob, the others at the optimum
    (:func:`rths_design.design.knob_sensitivity`); the chosen value is marked."""
    names = list(sensitivity)
    cols = min(3, len(names))
    rows = -(-len(names) // cols)
    plt = pyplot()
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    for ax, name in zip(axes.ravel(), names):
        d = sensitivity[name]
        x = np.asarray(d["values"], dtype=float)
        L = np.array([[np.nan if v is None else v for v in row] for row in d["limits"]], dtype=float)
        for j, lab in enumerate(labels):
            ax.plot(x, L[:, j], "o-", ms=3, label=lab)
        if d.get("chosen") is not None:
            ax.axvline(d["chosen"], color="k", lw=0.8, ls="--")
        if name.endswith("_hz"):
            ax.set_xscale("log")
        ax.set_xlabel(_KNOB_UNITS.get(name, name))
        ax.set_ylabel(f"predicted limit: {parameter}")
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes.ravel()[len(names):]:
        ax.set_visible(False)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("RTHS-aware design: predicted stability limit against each knob (dashed: chosen; "
                 "gaps: unstable at the first member)")
    fig.tight_layout()
    return fig


def diagnosis_figure(model, diagnosis, records):
    """Measured vs model before and after the diagnosis: time (held-out half of the first
    record) and FRF magnitude of every record, with the localized band shaded."""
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
