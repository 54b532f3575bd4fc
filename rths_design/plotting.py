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
    """The figure format named by ``path``'s suffix, or an :class:`InputError`.

    The command line calls it before any computation, so that a bad ``--plot`` name fails
    at once.

    Parameters
    ----------
    path : str or Path
        A figure file name.

    Returns
    -------
    str
        ``"png"``, ``"pdf"`` or ``"svg"`` (the suffix in any case).

    Raises
    ------
    InputError
        Another suffix, or none.

    Examples
    --------
    >>> figure_format("runs/fig_6_10.PNG")
    'png'
    >>> figure_format("fig.jpg")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.InputError: fig.jpg: unsupported figure type '.jpg' (use .png, .pdf, .svg)
    """
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise InputError(f"{path}: unsupported figure type {('.' + fmt) if fmt else '(none)'!r} "
                         f"(use {', '.join('.' + f for f in FIGURE_FORMATS)})")
    return fmt


def save_figure(fig, path) -> None:
    """Write ``fig`` (PNG, PDF or SVG by suffix) through a temporary file (never half-written).

    The figure is rendered at 110 dpi with a tight bounding box, then closed.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (closed afterwards).
    path : str or Path
        Destination; the suffix gives the format (:func:`figure_format`).

    Returns
    -------
    None

    Raises
    ------
    InputError
        An unsupported suffix (nothing is drawn or written).
    FileFormatError
        The file cannot be written.

    Examples
    --------
    >>> import os, tempfile
    >>> plt = pyplot()
    >>> fig, ax = plt.subplots(figsize=(2, 2))
    >>> _ = ax.plot([0, 1], [0, 1])
    >>> path = os.path.join(tempfile.mkdtemp(), "line.png")
    >>> save_figure(fig, path)
    >>> open(path, "rb").read(4), plt.fignum_exists(fig.number)
    (b'\\x89PNG', False)
    """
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
        The design (:func:`rths_design.synthesis.loopshape`).
    f_hz : array_like, optional
        Frequency grid (default 0.1 Hz to the Nyquist frequency).
    title : str
        Prefix of the figure title (e.g. the plant file).

    Returns
    -------
    matplotlib.figure.Figure
        Four axes: loop shape (``G``, ``Gd``, ``G H``, ``T_s``, ``S_s`` in dB; singular values
        for MIMO), closed-loop magnitude and phase ``x_m / x_d`` (with and without ``Fs``,
        and sampled; MIMO: every entry and the diagonal phase), and the tracking error
        magnitude (MIMO: the coupling).

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> from rths_design.synthesis import loopshape
    >>> fig = design_figure(loopshape(G, fs=256.0), f_hz=np.logspace(-1, 2, 100))
    >>> len(fig.axes), fig.axes[0].get_title()
    (4, 'loop shape (seed Fig. 6.9)')
    >>> pyplot().close(fig)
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
    """Seed Figs. 7.3-7.5 (SDOF) or 8.10-8.11 (two floors) for an :func:`rths.analyze` result.

    Parameters
    ----------
    result : rths_design.rths.Analysis
        What :func:`~rths_design.rths.analyze` returned for these arguments.
    plant : LTI
        The plant ``x_c -> x_m`` the analysis used.
    controller : control.StateSpace
        The controller it used (its ``dt`` sets the highest frequency drawn, 0.45 ``fs``).
    spec : rths_design.rths.PartitionSpec
        The partition file's content (:func:`rths_design.io.read_partition`).
    integrator : {"cr", "newmark"}
        Integrator of the sampled loop, as in the analysis.
    delay_samples : int
        Extra loop delay (samples), as in the analysis.
    title : str
        Prefix of the magnitude titles.

    Returns
    -------
    matplotlib.figure.Figure
        Four axes: ``|x_d / a_g|`` (s^2) of the first three shown partitions (reference,
        and the RTHS loop by each method analyzed; two floors: one axis per floor), the
        E_SS sweep of eq. (7.1) (SDOF, continuous analysis), the sampled loop's spectral
        radius over the sweep, and the maximum allowable delay (SDOF) or the reference
        modes (two floors) over the sweep. Axes without data are left empty.

    Examples
    --------
    >>> import control, pathlib, tempfile
    >>> from rths_design.io import read_partition
    >>> from rths_design.rths import analyze
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G, fs=256.0).discrete
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t71.toml"
    >>> _ = p.write_text('[partition]\\nfamily = "table_7_1"\\nshow = [5]\\n')
    >>> spec = read_partition(p)
    >>> fig = analysis_figure(analyze(G, K, spec, methods=("sampled",)), G, K, spec)
    >>> len(fig.axes), fig.axes[0].get_title()
    (4, 'x_d / a_g (seed Fig. 7.4)')
    >>> pyplot().close(fig)
    """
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
    >>> from rths_design.diagnose import Model, predict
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


def simulation_figure(result, title: str = ""):
    """Seed Figs. 7.7 / 8.12 style: reference against RTHS, tracking, and the x_d-x_m plot.

    Parameters
    ----------
    result : RthsResult
        From :func:`rths_design.simulate.simulate_rths` (its ``frame`` and ``metrics``).
    title : str
        Prefix of each row's title.

    Returns
    -------
    matplotlib.figure.Figure
        One row per degree of freedom: the reference, RTHS ``x_d`` and measured ``x_m``
        (in) against time (s), titled with E_RTHS and E_T; and ``x_m`` against ``x_d``.

    Examples
    --------
    >>> import control
    >>> from rths_design.rths import Partition
    >>> from rths_design.simulate import GroundMotion, simulate_rths
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> t = np.arange(256) / 256
    >>> gm = GroundMotion(t, 50 * np.sin(2 * np.pi * 2 * t), "2 Hz sine")     # in/s^2, 1 s
    >>> res = simulate_rths(Partition.table_7_1(5.0), G, loopshape(G, fs=256.0).discrete, gm)
    >>> fig = simulation_figure(res, title="Table 7.1 at 5 Hz: ")
    >>> len(fig.axes), fig.axes[0].get_title()
    (2, 'Table 7.1 at 5 Hz: DOF 1: E_RTHS 12.6%, E_T 4.5%')
    >>> pyplot().close(fig)
    """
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


#: Axis label of each knob; the knobs named ``*_hz`` (frequencies, searched on a log scale)
#: are plotted on log axes.
_KNOB_UNITS = {"bandwidth_hz": "target loop gain f_b (Hz)", "low_hz": "target low pole (Hz)",
               "high_hz": "target high pole (Hz)", "rolloff_hz": "pre-compensator roll-off (Hz)",
               "filter_cutoff_hz": "feedback filter cutoff (Hz)", "filter_damping": "feedback filter damping",
               "gamma_factor": "gamma / gamma_min", "design_point": "design plant (family parameter)"}


def knob_figure(sensitivity: dict, labels, parameter: str):
    """The predicted RTHS limit of each scenario against each knob, the others at the optimum
    (:func:`rths_design.design.knob_sensitivity`); the chosen value is marked.

    Parameters
    ----------
    sensitivity : dict
        ``{knob: {"values": [...], "limits": [[per scenario] per value], "chosen": value}}``
        as :func:`~rths_design.design.knob_sensitivity` returns it; a limit of None (the
        design is unstable at the first member, or fails) leaves a gap.
    labels : sequence of str
        The scenarios' names, in the order of the limits.
    parameter : str
        The partition family's parameter with its unit (``PartitionSpec.parameter``).

    Returns
    -------
    matplotlib.figure.Figure
        One axis per knob, up to three per row (unused axes hidden); frequency knobs on a
        log axis.

    Examples
    --------
    A hand-written sensitivity of two knobs for one scenario:

    >>> sens = {"bandwidth_hz": {"values": [30.0, 60.0, 120.0], "limits": [[9.0], [10.5], [None]], "chosen": 60.0},
    ...         "gamma_factor": {"values": [1.05, 1.1, 1.2], "limits": [[10.4], [10.5], [10.3]], "chosen": 1.1}}
    >>> fig = knob_figure(sens, ["Table 7.1"], "reference frequency (Hz)")
    >>> [(ax.get_xlabel(), ax.get_xscale()) for ax in fig.axes]
    [('target loop gain f_b (Hz)', 'log'), ('gamma / gamma_min', 'linear')]
    >>> pyplot().close(fig)
    """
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
    >>> from rths_design.diagnose import Measured, Model, diagnose, predict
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
