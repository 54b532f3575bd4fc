"""Seed Ch. 4 (Sec. 4.1-4.2): the servo-hydraulic actuator model of Table 4.1.

Regenerates, from the physical parameters alone: the eq. (4.6) plant and its
pole pairs; the deterministic inner-loop gain family (the frequency responses
behind Fig. 4.6, Kp = 1.5 ... 4.5, and the step responses of Fig. 4.10); the
amplitude dependence that Coulomb friction produces in the nonlinear model
(the small-amplitude divergence of Fig. 4.3); and the equivalent delays of the
identified plants eqs. (6.14) and (6.17) that Sec. 4.2 and 7.1 quote.
The Monte Carlo realizations and PDC of Figs. 4.4-4.12 belong to the
uncertainty study.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import control  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rths_design.io import load_system  # noqa: E402
from rths_design.lti import equivalent_delay, frequency_response  # noqa: E402
from rths_design.plants import TABLE_4_1, NonlinearOptions, simulate_actuator  # noqa: E402

from ._report import save_figure, write_page  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: Inner-loop gains quoted in the table (a subset of every sweep, quick or not).
SHOWN_KP = (1.5, 3.0, 4.5)
#: Coulomb friction (lbf) assumed for the Fig. 4.3 effect (the seed gives no value) and its velocity scale.
COULOMB_LBF, FRICTION_VELOCITY = 15.0, 0.05
#: RMS amplitudes (in) of the white-noise commands of the friction test.
FRICTION_RMS = (0.01, 0.04, 0.1)
#: Bands (Hz) of the equivalent delays of eqs. (6.14) and (6.17).
BAND_6_14, BAND_6_17 = (1, 5), (1, 10)


def _band(band) -> str:
    return f"{band[0]:g}-{band[1]:g}"


def run(out_dir: Path, quick: bool = False) -> dict:
    """Compute the figures and write ``out_dir/ch4_actuator/``; returns the numbers."""
    out = Path(out_dir) / "ch4_actuator"
    out.mkdir(parents=True, exist_ok=True)
    f = np.logspace(-1, np.log10(200), 150 if quick else 600)
    gains = list(SHOWN_KP) if quick else [1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5]

    # Fig. 4.6-style frequency responses and Fig. 4.10-style step responses over Kp
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    fig_s, ax_s = plt.subplots(figsize=(7, 3.5))
    t = np.arange(0, 0.15, 1 / 5120)
    peaks = {}
    for kp in gains:
        G = TABLE_4_1.with_parameters(Kp=kp).transfer_function()
        H = frequency_response(G, f)[0, 0]
        peaks[kp] = float(np.max(np.abs(H)))
        nominal = kp == TABLE_4_1.Kp
        style = dict(lw=2.0 if nominal else 1.0, label=f"Kp = {kp:g}" + (" (Table 4.1)" if nominal else ""))
        ax_m.semilogx(f, np.abs(H), **style)
        ax_p.semilogx(f, np.degrees(np.unwrap(np.angle(H))), **style)
        ax_s.plot(t * 1e3, control.step_response(G, T=t).outputs, **style)
    ax_m.set_ylabel("|x_m / x_c| (in/in)")
    ax_p.set_ylabel("phase (deg)")
    ax_p.set_xlabel("frequency (Hz)")
    ax_m.set_title("Seed Fig. 4.6: eq. (4.6) plant over the inner-loop gain Kp (Table 4.1)")
    ax_m.legend(fontsize=8)
    for a in (ax_m, ax_p):
        a.grid(True, which="both", alpha=0.3)
    ax_s.set_xlabel("time (ms)")
    ax_s.set_ylabel("x_m (in) for a unit step")
    ax_s.set_title("Seed Fig. 4.10: step responses over Kp")
    ax_s.grid(True, alpha=0.3)
    ax_s.legend(fontsize=8)
    figs = [save_figure(fig, out / "fig4_6_kp_family.png"), save_figure(fig_s, out / "fig4_10_kp_steps.png")]
    plt.close(fig)
    plt.close(fig_s)

    # Fig. 4.3 effect: Coulomb friction makes the small-amplitude response diverge
    fs = 1024.0
    tt = np.arange(int((1.0 if quick else 3.0) * fs)) / fs
    rng = np.random.default_rng(20121)        # seeded white noise, 0-500 Hz at fs = 1024
    noise = rng.standard_normal(tt.size)
    friction = TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(coulomb_force=COULOMB_LBF,
                                                                    friction_velocity=FRICTION_VELOCITY))
    fig_f, ax_f = plt.subplots(figsize=(7, 3.5))
    gaps = {}
    for rms in FRICTION_RMS:
        lin = simulate_actuator(TABLE_4_1, tt, rms * noise).x_m
        nl = simulate_actuator(friction, tt, rms * noise).x_m
        gaps[rms] = float(np.linalg.norm(nl - lin) / np.linalg.norm(lin) * 100)
        ax_f.plot(tt[:256] * 1e3, nl[:256] / rms, lw=1, label=f"RMS {rms:g} in, friction ({gaps[rms]:.0f}% off linear)")
    ax_f.plot(tt[:256] * 1e3, simulate_actuator(TABLE_4_1, tt[:256], noise[:256]).x_m, "k--", lw=1, label="linear eq. (4.6)")
    ax_f.set_xlabel("time (ms)")
    ax_f.set_ylabel("x_m / RMS command")
    ax_f.set_title(f"Seed Fig. 4.3 effect: Coulomb friction ({COULOMB_LBF:g} lbf) at white-noise amplitudes")
    ax_f.legend(fontsize=7)
    ax_f.grid(True, alpha=0.3)
    figs.append(save_figure(fig_f, out / "fig4_3_friction_amplitude.png"))
    plt.close(fig_f)

    G0 = TABLE_4_1.transfer_function()
    f1, f2 = sorted(TABLE_4_1.natural_frequencies_hz())
    d614 = equivalent_delay(load_system(EXAMPLES / "spring_eq6_14.toml"), BAND_6_14)
    g617 = load_system(EXAMPLES / "frame_eq6_17.toml")
    d617 = equivalent_delay(g617, BAND_6_17)
    numbers = {"dc_gain": float(control.dcgain(G0)), "f1_hz": f1, "f2_hz": f2, "stable": TABLE_4_1.is_stable(),
               "delay_eq6_14_ms": d614 * 1e3, "delay_eq6_17_ms": d617 * 1e3,
               "dc_gain_eq6_17": float(control.dcgain(g617)), "peak_by_kp": peaks, "friction_gap_pct": gaps}
    rows = [
        ("eq. 4.6 DC gain (Table 4.1)", "1 (to 1e-5)", f"{numbers['dc_gain']:.7f}", "Kc + Cl total flow-pressure coefficient"),
        ("eq. 4.6 pole pairs (Hz)", "near 31 and 54", f"{f1:.2f}, {f2:.2f}", "derived from eqs. 4.1-4.5"),
        ("eq. 4.6 stable", "yes", "yes" if numbers["stable"] else "NO", ""),
        (f"peak magnitude at Kp = {' / '.join(f'{k:g}' for k in SHOWN_KP)}",
         "nominal about 1.37, grows with Kp (Figs. 4.6, 4.7)",
         " / ".join(f"{peaks[k]:.3f}" for k in SHOWN_KP), "deterministic sweep, not Monte Carlo"),
        (f"eq. 6.14 equivalent delay, {_band(BAND_6_14)} Hz (ms)", "about 17.5", f"{d614 * 1e3:.2f}", "LS phase slope"),
        (f"eq. 6.17 equivalent delay, {_band(BAND_6_17)} Hz (ms)", "12-13", f"{d617 * 1e3:.2f}", "LS phase slope"),
        ("eq. 6.17 DC gain", "0.917", f"{numbers['dc_gain_eq6_17']:.4f}", "identification error, Fig. 7.10"),
        (f"friction gap at RMS {' / '.join(f'{r:g}' for r in FRICTION_RMS)} in (%)",
         "small amplitude diverges (Fig. 4.3, lab)",
         " / ".join(f"{gaps[r]:.1f}" for r in FRICTION_RMS), f"F_c = {COULOMB_LBF:g} lbf assumed, not identified"),
    ]
    report = out / "README.md"
    write_page(report, "Seed Ch. 4: servo-hydraulic actuator model",
               "python -m studies ch4_actuator" + (" --quick" if quick else ""), rows, figs,
               notes=["Units: in, lbf, s. Friction force is illustrative; the seed gives no value."])
    numbers["report"] = str(report)
    return numbers
