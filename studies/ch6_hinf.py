"""Seed Ch. 6 and 8 (with the Ch. 7 sampled RTHS check): H-infinity loop shaping.

Regenerates the loop-shaping design of Sec. 6.2 on the frame plant eq. (6.17)
(Figs. 6.9 and 6.10), the reference values of the NCF synthesis (Skogestad &
Postlethwaite Example 9.3, eq. 6.16 alone), the MIMO design of eqs. (8.4)/(8.5)
(Fig. 8.4), the G_off -> G_on robustness of Ch. 9, and the sampled-data RTHS
stability of the worst-case partition of Table 7.1 for the seed's settings and
for a retuned loop shape.
"""

from __future__ import annotations

from pathlib import Path

import control
import numpy as np

from rths_design.io import load_system
from rths_design.lti import frequency_response, tracking_loop
from rths_design.plotting import design_figure, pyplot

plt = pyplot()
from rths_design.rths import sampled_stability
from rths_design.synthesis import loopshape, ncf_factors, ncfsyn, zoh

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: The retuned loop shape that keeps Table 7.1 stable in the sampled loop.
RETUNED = {"filter_cutoff_hz": 90.0, "bandwidth_hz": 100.0}


def _noise_gain(d) -> float:
    """RMS gain from white sensor noise on x_m to the command x_c (seed Fig. 6.3 concern)."""
    w = np.linspace(0.0, d.fs / 2, 4097)[1:]
    return float(np.sqrt(np.mean(np.abs(frequency_response(d.discrete, w)[0, 1]) ** 2)))


def run(out_dir: Path, quick: bool = False) -> dict:
    """Compute the figures and write ``out_dir/ch6_hinf/``; returns the numbers."""
    out = Path(out_dir) / "ch6_hinf"
    out.mkdir(parents=True, exist_ok=True)
    s = control.tf("s")
    sp = ncfsyn(200 / ((10 * s + 1) * (0.05 * s + 1) ** 2), W1=(s + 2) / s)
    g616 = ncf_factors(control.tf([2.39e5], [1, 628.32, 3.95e3]))

    G = load_system(EXAMPLES / "frame_eq6_17.toml")
    seed = loopshape(G)
    tuned = loopshape(G, **RETUNED)
    band = np.linspace(0.01, 10, 100 if quick else 400)
    T = seed.closed_loop(band)[0, 0]
    Tc = seed.closed_loop(band, discrete=False)[0, 0]
    T20 = seed.closed_loop([20.0, 25.0])[0, 0]
    Tc20 = seed.closed_loop([20.0, 25.0], discrete=False)[0, 0]
    T0_25 = seed.closed_loop([25.0], discrete=False, feedback_filter=False)[0, 0, 0]
    Tt = tuned.closed_loop(band)[0, 0]
    figs = [save_figure(design_figure(seed, title="eq. 6.17, seed settings: "), out / "fig6_9_6_10_frame.png")]

    sweep = np.arange(1.0, 45.0, 1.0 if quick else 0.25)
    no_loop = control.ss([], [], [], [[1.0, 0.0]], 1 / seed.fs)
    stab = {"seed settings (Fs 50 Hz, eq. 6.16)": sampled_stability(G, seed.discrete, sweep),
            "retuned (Fs 90 Hz, f_b = 100 Hz)": sampled_stability(G, tuned.discrete, sweep),
            "no outer loop": sampled_stability(G, no_loop, sweep)}
    fig, ax = plt.subplots(figsize=(8, 4))
    for label, r in stab.items():
        ax.plot(r.values, r.measure, label=label)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axvline(25.0, color="grey", ls=":", label="seed lab limit, 25 Hz")
    ax.set_xlabel("reference frequency (Hz), Table 7.1 partition")
    ax.set_ylabel("closed-loop spectral radius")
    ax.set_title("Sampled-data RTHS stability (cf. seed Fig. 7.5): > 1 is unstable")
    ax.set_ylim(0.98, 1.03)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    figs.append(save_figure(fig, out / "fig7_5_sampled_stability.png"))

    G2 = load_system(EXAMPLES / "two_floor_eq8_4.toml")
    mimo = loopshape(G2, load_system(EXAMPLES / "target_eq8_5.toml", "target"))
    figs.append(save_figure(design_figure(mimo, title="eq. 8.4 with eq. 8.5: "), out / "fig8_4_two_floor.png"))
    T2 = mimo.closed_loop(np.linspace(0.01, 20, 100 if quick else 400))
    T2b = mimo.closed_loop(band)
    coupling = float(max(np.abs(T2[0, 1]).max(), np.abs(T2[1, 0]).max()))
    diag = (float(min(np.abs(T2b[0, 0]).min(), np.abs(T2b[1, 1]).min())),
            float(max(np.abs(T2b[0, 0]).max(), np.abs(T2b[1, 1]).max())))
    off = loopshape(load_system(EXAMPLES / "mr_damper_off_eq9_5.toml"))
    on = load_system(EXAMPLES / "mr_damper_on_eq9_5.toml")
    rho_on = float(np.max(np.abs(tracking_loop(zoh(on, off.fs), off.discrete).poles())))

    lim = {k: v.limit for k, v in stab.items()}
    numbers = {
        "sp93_gamma_min": sp.gamma_min, "eq616_gamma_min": g616.gamma_min,
        "gamma_min": seed.gamma_min, "gamma": seed.gamma, "margin": seed.margin, "order": seed.order,
        "band_mag": (float(np.abs(T).min()), float(np.abs(T).max())),
        "band_lag_deg": float(-np.degrees(np.angle(T)).min()),
        "band_mag_continuous": (float(np.abs(Tc).min()), float(np.abs(Tc).max())),
        "rths_limit_hz": lim, "noise_gain": {"seed": _noise_gain(seed), "retuned": _noise_gain(tuned)},
        "mimo_coupling": coupling, "mimo_diag": diag, "mimo_order": mimo.order, "g_on_rho": rho_on,
    }
    fmt = lambda z: f"{abs(z):.3f} / {np.degrees(np.angle(z)):+.1f} deg"  # noqa: E731
    rows = [
        ("S&P Example 9.3 gamma_min", "2.34", f"{sp.gamma_min:.4f}", "MATLAB ncfsyn, ROC.jl agree"),
        ("eq. 6.16 alone: gamma_min (epsilon_max)", "1.657 (0.604)",
         f"{g616.gamma_min:.4f} ({g616.epsilon_max:.4f})", "Riccati and Hankel forms agree"),
        ("eq. 6.17 design: gamma_min, gamma, achieved margin", "not printed",
         f"{seed.gamma_min:.3f}, {seed.gamma:.3f}, {seed.margin:.3f}", "shaped plant Gd R, roll-off 400 Hz"),
        ("controller states", "11", f"{seed.order}", "H 8 + Fs 2"),
        ("|x_m/x_d| 0-10 Hz, sampled (continuous)", "issue: 0.95-1.05",
         f"{numbers['band_mag'][0]:.3f}-{numbers['band_mag'][1]:.3f} "
         f"({numbers['band_mag_continuous'][0]:.3f}-{numbers['band_mag_continuous'][1]:.3f})",
         "sampled loop peaks 0.006 above the figure at 10 Hz"),
        ("phase lag 0-10 Hz (plant alone: 44.4 deg at 10 Hz)", "issue: < 3 deg",
         f"{numbers['band_lag_deg']:.2f} deg", "sampled at 1024 Hz"),
        ("x_m/x_d at 20 Hz, sampled (continuous)", "-", f"{fmt(T20[0])} ({fmt(Tc20[0])})", ""),
        ("x_m/x_d at 25 Hz, sampled (continuous)", "about 1.6, phase near 0 (Fig. 6.10)",
         f"{fmt(T20[1])} ({fmt(Tc20[1])})", "1.67 / +2.7 deg with a near-exact inverse (tests)"),
        ("phase at 25 Hz without Fs", "about 30 times the error with Fs",
         f"{np.degrees(np.angle(T0_25)):+.1f} deg", "continuous"),
        ("sampled RTHS limit, Table 7.1, seed settings (Hz)", "lab: stable to 25",
         f"{lim['seed settings (Fs 50 Hz, eq. 6.16)']:.2f}", "the 35 Hz artificial mode raises |x_m/x_d|"),
        ("sampled RTHS limit, retuned (Hz)", "-", f"{lim['retuned (Fs 90 Hz, f_b = 100 Hz)']}",
         "sweep ends at 44.x Hz (M_t > M_e below 50.7 Hz)"),
        ("retuned: x_m/x_d magnitude and lag 0-10 Hz", "-",
         f"{np.abs(Tt).min():.3f}-{np.abs(Tt).max():.3f}, {-np.degrees(np.angle(Tt)).min():.2f} deg",
         "sampled"),
        ("sampled RTHS, no outer loop", "unstable at 1 Hz (Sec. 7.1)",
         "unstable at 1 Hz" if lim["no outer loop"] is None else f"limit {lim['no outer loop']}", ""),
        ("RMS noise gain x_m -> x_c, seed / retuned", "noise is the design limit (Fig. 6.3)",
         f"{numbers['noise_gain']['seed']:.1f} / {numbers['noise_gain']['retuned']:.1f}", "white noise to 512 Hz"),
        ("MIMO |T12|, |T21| max over 0-20 Hz", "near zero", f"{coupling:.1e}", "issue: < 0.1"),
        ("MIMO |Tii| 0-10 Hz", "issue: 0.9-1.1", f"{diag[0]:.3f}-{diag[1]:.3f}", "sampled"),
        ("MIMO controller states", "31", f"{mimo.order}", "H 28 + Fs 4"),
        ("G_off design on G_on: spectral radius", "stable (Ch. 9)", f"{rho_on:.4f}", "sampled"),
    ]
    report = out / "README.md"
    write_page(report, "Seed Ch. 6 and 8: H-infinity loop shaping (with the sampled RTHS check of Ch. 7)",
               "python -m studies ch6_hinf" + (" --quick" if quick else ""), rows, figs,
               notes=["Units: in, s. Sampled loop: plant by ZOH at 1024 Hz, controller by Tustin; "
                      "RTHS timing: CR next-step x_d, f_m at kT- (rths_design.rths.sampled)."])
    numbers["report"] = str(report)
    return numbers
