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
from rths_design.rths import Partition, sampled_stability
from rths_design.synthesis import loopshape, ncf_factors, ncfsyn, zoh

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: The retuned loop shape that keeps Table 7.1 stable in the sampled loop.
RETUNED = {"filter_cutoff_hz": 90.0, "bandwidth_hz": 100.0}
#: The frequencies (Hz) of seed Fig. 6.10's closed-loop values.
AT_HZ = (20.0, 25.0)
#: A near-exact inverse (the roll-off far above the band, which needs a fast loop rate), as the
#: seed's loopsyn pre-compensator behaves (tests/test_loopshape.py, loopshape's rolloff_hz).
NEAR_EXACT = {"fs": 51200.0, "rolloff_hz": 10000.0}
#: The issue's figures for the eq. 6.17 design (magnitude range, lag in deg) and the MIMO design.
ISSUE = {"band_mag": (0.95, 1.05), "band_lag_deg": 3.0, "mimo_coupling": 0.1, "mimo_diag": (0.9, 1.1)}
#: The seed's lab stability limit (Hz) of the Table 7.1 test.
SEED_LAB_LIMIT_HZ = 25.0
#: Upper end (Hz) of the MIMO coupling band.
MIMO_COUPLING_HZ = 20.0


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
    T20 = seed.closed_loop(list(AT_HZ))[0, 0]
    Tc20 = seed.closed_loop(list(AT_HZ), discrete=False)[0, 0]
    T0_25 = seed.closed_loop([AT_HZ[1]], discrete=False, feedback_filter=False)[0, 0, 0]
    T_exact = loopshape(G, **NEAR_EXACT).closed_loop([AT_HZ[1]], discrete=False)[0, 0, 0]
    lag_plant = float(-np.degrees(np.angle(frequency_response(G, [band[-1]])[0, 0, 0])))
    f_mode = np.arange(1.0, 100.0, 0.05)              # the artificial mode: the continuous loop's peak
    f_mode = float(f_mode[np.argmax(np.abs(seed.closed_loop(f_mode, discrete=False)[0, 0]))])
    Tt = tuned.closed_loop(band)[0, 0]
    figs = [save_figure(design_figure(seed, title="eq. 6.17, seed settings: "), out / "fig6_9_6_10_frame.png")]

    sweep = np.arange(1.0, 45.0, 1.0 if quick else 0.25)
    no_loop = control.ss([], [], [], [[1.0, 0.0]], 1 / seed.fs)
    seed_key = f"seed settings (Fs {seed.settings['filter_cutoff_hz']:g} Hz, eq. 6.16)"
    tuned_key = f"retuned (Fs {tuned.settings['filter_cutoff_hz']:g} Hz, f_b = {RETUNED['bandwidth_hz']:g} Hz)"
    stab = {seed_key: sampled_stability(G, seed.discrete, sweep),
            tuned_key: sampled_stability(G, tuned.discrete, sweep),
            "no outer loop": sampled_stability(G, no_loop, sweep)}
    fig, ax = plt.subplots(figsize=(8, 4))
    for label, r in stab.items():
        ax.plot(r.values, r.measure, label=label)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axvline(SEED_LAB_LIMIT_HZ, color="grey", ls=":", label=f"seed lab limit, {SEED_LAB_LIMIT_HZ:g} Hz")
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
    T2 = mimo.closed_loop(np.linspace(0.01, MIMO_COUPLING_HZ, 100 if quick else 400))
    T2b = mimo.closed_loop(band)
    coupling = float(max(np.abs(T2[0, 1]).max(), np.abs(T2[1, 0]).max()))
    diag = (float(min(np.abs(T2b[0, 0]).min(), np.abs(T2b[1, 1]).min())),
            float(max(np.abs(T2b[0, 0]).max(), np.abs(T2b[1, 1]).max())))
    off = loopshape(load_system(EXAMPLES / "mr_damper_off_eq9_5.toml"))
    on = load_system(EXAMPLES / "mr_damper_on_eq9_5.toml")
    rho_on = float(np.max(np.abs(tracking_loop(zoh(on, off.fs), off.discrete).poles())))

    lim = {k: v.limit for k, v in stab.items()}
    p71 = Partition.table_7_1(1.0)                   # M_t > M_e below sqrt(K_t / M_e) (any frequency's K_t, M_e)
    f_me = float(np.sqrt(p71.Kt[0, 0] / p71.Me[0, 0]) / (2 * np.pi))
    i_peak = int(np.argmax(np.abs(T)))
    over = float(np.abs(T)[i_peak]) - ISSUE["band_mag"][1]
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
    states = lambda d: f"H {d.H.nstates} + Fs {d.Fs.nstates}"  # noqa: E731
    issue = lambda r: f"issue: {r[0]:g}-{r[1]:g}"  # noqa: E731
    rows = [
        ("S&P Example 9.3 gamma_min", "2.34", f"{sp.gamma_min:.4f}", "MATLAB ncfsyn, ROC.jl agree"),
        ("eq. 6.16 alone: gamma_min (epsilon_max)", "1.657 (0.604)",
         f"{g616.gamma_min:.4f} ({g616.epsilon_max:.4f})", "Riccati and Hankel forms agree"),
        ("eq. 6.17 design: gamma_min, gamma, achieved margin", "not printed",
         f"{seed.gamma_min:.3f}, {seed.gamma:.3f}, {seed.margin:.3f}",
         f"shaped plant Gd R, roll-off {seed.settings['rolloff_hz']:g} Hz"),
        ("controller states", "11", f"{seed.order}", states(seed)),
        (f"|x_m/x_d| up to {band[-1]:g} Hz, sampled (continuous)", issue(ISSUE["band_mag"]),
         f"{numbers['band_mag'][0]:.3f}-{numbers['band_mag'][1]:.3f} "
         f"({numbers['band_mag_continuous'][0]:.3f}-{numbers['band_mag_continuous'][1]:.3f})",
         f"sampled loop peaks {over:.3f} above the issue's figure at {band[i_peak]:g} Hz" if over > 0 else
         "sampled loop within the issue's figure"),
        (f"phase lag up to {band[-1]:g} Hz (plant alone: {lag_plant:.1f} deg at {band[-1]:g} Hz)",
         f"issue: < {ISSUE['band_lag_deg']:g} deg", f"{numbers['band_lag_deg']:.2f} deg", f"sampled at {seed.fs:g} Hz"),
        (f"x_m/x_d at {AT_HZ[0]:g} Hz, sampled (continuous)", "-", f"{fmt(T20[0])} ({fmt(Tc20[0])})", ""),
        (f"x_m/x_d at {AT_HZ[1]:g} Hz, sampled (continuous)", "about 1.6, phase near 0 (Fig. 6.10)",
         f"{fmt(T20[1])} ({fmt(Tc20[1])})",
         f"{abs(T_exact):.2f} / {np.degrees(np.angle(T_exact)):+.1f} deg with a near-exact inverse "
         f"(roll-off {NEAR_EXACT['rolloff_hz']:g} Hz, continuous)"),
        (f"phase at {AT_HZ[1]:g} Hz without Fs", "about 30 times the error with Fs",
         f"{np.degrees(np.angle(T0_25)):+.1f} deg", "continuous"),
        ("sampled RTHS limit, Table 7.1, seed settings (Hz)", f"lab: stable to {SEED_LAB_LIMIT_HZ:g}",
         f"{lim[seed_key]:.2f}", f"the {f_mode:.0f} Hz artificial mode raises |x_m/x_d|"),
        ("sampled RTHS limit, retuned (Hz)", "-", f"{lim[tuned_key]}",
         f"sweep ends at {sweep[-1]:g} Hz (M_t > M_e below {f_me:.1f} Hz)"),
        (f"retuned: x_m/x_d magnitude and lag up to {band[-1]:g} Hz", "-",
         f"{np.abs(Tt).min():.3f}-{np.abs(Tt).max():.3f}, {-np.degrees(np.angle(Tt)).min():.2f} deg",
         "sampled"),
        ("sampled RTHS, no outer loop", "unstable at 1 Hz (Sec. 7.1)",
         f"unstable at {sweep[0]:g} Hz" if lim["no outer loop"] is None else f"limit {lim['no outer loop']}", ""),
        ("RMS noise gain x_m -> x_c, seed / retuned", "noise is the design limit (Fig. 6.3)",
         f"{numbers['noise_gain']['seed']:.1f} / {numbers['noise_gain']['retuned']:.1f}",
         f"white noise to {seed.fs / 2:g} Hz"),
        (f"MIMO |T12|, |T21| max up to {MIMO_COUPLING_HZ:g} Hz", "near zero", f"{coupling:.1e}",
         f"issue: < {ISSUE['mimo_coupling']:g}"),
        (f"MIMO |Tii| up to {band[-1]:g} Hz", issue(ISSUE["mimo_diag"]), f"{diag[0]:.3f}-{diag[1]:.3f}", "sampled"),
        ("MIMO controller states", "31", f"{mimo.order}", states(mimo)),
        ("G_off design on G_on: spectral radius", "stable (Ch. 9)", f"{rho_on:.4f}", "sampled"),
    ]
    report = out / "README.md"
    write_page(report, "Seed Ch. 6 and 8: H-infinity loop shaping (with the sampled RTHS check of Ch. 7)",
               "python -m studies ch6_hinf" + (" --quick" if quick else ""), rows, figs,
               notes=[f"Units: in, s. Sampled loop: plant by ZOH at {seed.fs:g} Hz, controller by Tustin; "
                      "RTHS timing: CR next-step x_d, f_m at kT- (rths_design.rths.sampled)."])
    numbers["report"] = str(report)
    return numbers
