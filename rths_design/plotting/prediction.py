"""Figures of a prediction and of a run: seed Figs. 7.3-7.5 and 8.10-8.11, and the time histories of
a simulated test (Figs. 7.7, 8.12).
"""

from __future__ import annotations

import numpy as np

from ..rths.analysis import sampled_response
from ..rths.continuous import reference_response, rths_response
from ..rths.sensitivity import max_allowable_delay
from ._base import pyplot

__all__ = ["analysis_figure", "simulation_figure"]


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
