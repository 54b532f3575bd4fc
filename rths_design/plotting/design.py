"""Figures of a design: the loop shape and closed loop (seed Figs. 6.9, 6.10, 8.4) and the robust
design"s knob sensitivity.
"""

from __future__ import annotations

import numpy as np

from ..lti import frequency_response
from ._base import _db, pyplot

__all__ = ["design_figure", "knob_figure", "pareto_figure"]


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


def pareto_figure(front: list, parameter: str, *, hf_band_hz: float = 100.0):
    """The Pareto front of a robust-design search (:func:`rths_design.design.pareto_front`): the
    worst predicted limit against the noise gain (colour: the NCF margin) and against the chirp
    E_T; a hollow marker violates a constraint of the search.

    Parameters
    ----------
    front : list of dict
        ``{"worst_limit", "noise_gain", "ncf_margin", "tracking_error_pct", "feasible"}`` rows.
    parameter : str
        The family's parameter with its unit.
    hf_band_hz : float
        Where the noise gain's band starts (axis label).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> rows = [{"worst_limit": 20.0, "noise_gain": 9.0, "ncf_margin": 0.06, "tracking_error_pct": 1.5,
    ...          "feasible": True},
    ...         {"worst_limit": 24.0, "noise_gain": 30.0, "ncf_margin": 0.03, "tracking_error_pct": 1.2,
    ...          "feasible": False}]
    >>> fig = pareto_figure(rows, "reference frequency (Hz)")
    >>> [ax.get_xlabel() for ax in fig.axes[:2]]
    ['|x_c/x_m| above 100 Hz', 'chirp E_T (%)']
    >>> pyplot().close(fig)
    """
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    lim = np.array([r["worst_limit"] for r in front], dtype=float)
    gain = np.array([r["noise_gain"] for r in front], dtype=float)
    marg = np.array([r["ncf_margin"] for r in front], dtype=float)
    e_t = np.array([r["tracking_error_pct"] for r in front], dtype=float)
    ok = np.array([bool(r["feasible"]) for r in front])
    sc = None
    for ax, x, xlabel in ((axes[0], gain, f"|x_c/x_m| above {hf_band_hz:g} Hz"), (axes[1], e_t, "chirp E_T (%)")):
        for mask, face in ((ok, None), (~ok, "none")):
            if mask.any():
                kw = {"c": marg[mask], "cmap": "viridis", "vmin": marg.min(), "vmax": marg.max()} if face is None \
                    else {"facecolors": "none", "edgecolors": "0.4"}
                art = ax.scatter(x[mask], lim[mask], s=28, **kw)
                sc = art if face is None else sc
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"worst predicted limit, {parameter}")
        ax.grid(True, alpha=0.3)
    axes[0].set_xscale("log")
    if sc is not None:
        fig.colorbar(sc, ax=axes[1], label="NCF margin b(G, H Fs)")
    fig.suptitle(f"Pareto front: {len(front)} non-dominated designs (hollow: a constraint violated)")
    fig.tight_layout()
    return fig
