"""Seed Ch. 3, 7.1-7.2 and 8.3: predicting RTHS stability and accuracy before the test.

Regenerates the maximum allowable delay of the Table 7.1 matrix (Fig. 7.3),
the RTHS transfer functions at 1, 5 and 8 Hz for the inverse (alpha 15),
model-based (alpha 17) and H-infinity controllers (Fig. 7.4), the normalized
system error E_SS against the reference frequency (Fig. 7.5) and the
stability limit of each controller by the seed's continuous analysis and by
the sampled-data loop; then the two-floor frame: Table 8.4's reference modes,
the stability of the Table 8.3 configurations and the floor mass at which
the H-infinity loop fails (the seed: 1500 kg).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rths_design.io import load_system
from rths_design.plotting import pyplot

plt = pyplot()
from rths_design.rths import (
    Partition,
    max_allowable_delay,
    reference_response,
    rths_response,
    stability_sweep,
    system_error,
)
from rths_design.synthesis import loopshape
from rths_design.synthesis.compensators import inverse_compensator, model_based_compensator, no_compensation

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SEED_TABLE_8_4 = {1: (1.38, 7.92), 2: (1.95, 11.21), 3: (2.41, 12.79), 4: (2.75, 15.85)}
#: The compensators' alpha (the seed's Sec. 7.1 choices for the frame).
ALPHA_INV, ALPHA_MB = 15, 17
#: Reference frequencies (Hz) of Fig. 7.4 and of the E_SS rows; of the delta_t_max row.
AT_HZ, DELAY_AT_HZ = (1.0, 5.0, 8.0), (1.0, 25.0)
#: The extra command latency (samples) of the timing-convention rows.
EXTRA_SAMPLES = 1


def run(out_dir: Path, quick: bool = False) -> dict:
    """Compute the figures and write ``out_dir/ch7_prediction/``; returns the numbers."""
    out = Path(out_dir) / "ch7_prediction"
    out.mkdir(parents=True, exist_ok=True)
    G = load_system(EXAMPLES / "frame_eq6_17.toml")
    inv, mb = f"inverse, alpha {ALPHA_INV}", f"model-based, alpha {ALPHA_MB}"
    ctrls = {"none (PID only)": no_compensation(), inv: inverse_compensator(ALPHA_INV),
             mb: model_based_compensator(G, ALPHA_MB),
             "H-inf, seed settings": loopshape(G).discrete}
    sweep = np.arange(1.0, 30.0, 1.0 if quick else 0.5)
    figs = []

    # Fig. 7.3
    fd = np.linspace(1, 40, 40 if quick else 200)
    dtm = np.array([max_allowable_delay(Partition.table_7_1(x)) for x in fd])
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.semilogy(fd, dtm * 1e3)
    ax.set_xlabel("reference frequency (Hz)")
    ax.set_ylabel("delta_t_max (ms)")
    ax.set_title("Seed Fig. 7.3: maximum allowable delay, Table 7.1")
    ax.grid(True, which="both", alpha=0.3)
    figs.append(save_figure(fig, out / "fig7_3_max_delay.png"))

    # Fig. 7.4
    f = np.geomspace(0.3, 60, 400 if quick else 1500)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for ax, fr in zip(axes, AT_HZ):
        p = Partition.table_7_1(fr)
        ax.loglog(f, np.abs(reference_response(p, f)[0]), "k:", label="reference")
        for name, K in list(ctrls.items())[1:]:
            ax.loglog(f, np.abs(rths_response(p, G, K, f)[0]), label=name)
        ax.set_title(f"Seed Fig. 7.4: w = {fr:g} Hz")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("|x_d / a_g| (s^2)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    figs.append(save_figure(fig, out / "fig7_4_rths_transfer.png"))

    # Fig. 7.5 and limits
    limits, e_ss = {}, {}
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, K in ctrls.items():
        cont = stability_sweep(G, K, sweep, method="continuous")
        samp = stability_sweep(G, K, sweep)
        limits[name] = (cont.limit, samp.limit)
        es = [system_error(Partition.table_7_1(x), G, K).e_ss if ok else np.nan
              for x, ok in zip(sweep, cont.stable)]
        e_ss[name] = es
        if name != "none (PID only)":
            ax.semilogy(sweep, es, "o-", ms=3, label=name)
    ax.set_xlabel("reference frequency (Hz)")
    ax.set_ylabel("E_SS, eq. (7.1)")
    ax.set_title("Seed Fig. 7.5: normalized RTHS system error (continuous analysis)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    figs.append(save_figure(fig, out / "fig7_5_system_error.png"))

    # Ch. 8
    G2 = load_system(EXAMPLES / "two_floor_eq8_4.toml")
    d2 = loopshape(G2, load_system(EXAMPLES / "target_eq8_5.toml", "target"))
    modes = {c: Partition.table_8_3(c).frequencies_hz for c in SEED_TABLE_8_4}
    fam = lambda m: Partition.two_floor(m, m)  # noqa: E731
    masses = np.arange(8000.0, 999.0, -1000.0 if quick else -250.0)
    mass_s = stability_sweep(G2, d2.discrete, masses, fam, parameter="mass per floor (kg)")
    mass_c = stability_sweep(G2, d2.discrete, masses, fam, method="continuous",
                             parameter="mass per floor (kg)")

    fmt = lambda x: f"unstable at {sweep[0]:g} Hz" if x is None else f"{x:.2f}"  # noqa: E731
    lo, hi = DELAY_AT_HZ
    rows = [(f"delta_t_max at {lo:g} Hz / {hi:g} Hz (ms)", "about 6.4 / 0.34",
             f"{max_allowable_delay(Partition.table_7_1(lo)) * 1e3:.2f} / "
             f"{max_allowable_delay(Partition.table_7_1(hi)) * 1e3:.3f}", "Fig. 7.3")]
    seed_limits = {"none (PID only)": "unstable at 1 Hz", inv: "stable 8, unstable 9",
                   mb: "stable 8, unstable 9", "H-inf, seed settings": "lab: 25"}
    for name, (c, s) in limits.items():
        rows.append((f"stability limit (Hz), {name}: continuous / sampled", seed_limits[name],
                     f"{fmt(c)} / {fmt(s)}", "continuous = the seed's Fig. 7.5 analysis"))
    for name in (inv, mb):
        K = ctrls[name]
        alt = [stability_sweep(G, K, sweep, delay_samples=EXTRA_SAMPLES).limit,
               stability_sweep(G, K, sweep, integrator="newmark").limit]
        rows.append((f"sampled limit (Hz), {name}: +{EXTRA_SAMPLES} sample latency / Newmark", "-",
                     " / ".join(fmt(x) for x in alt), "the timing convention moves the answer"))
    for name in (inv, mb, "H-inf, seed settings"):
        es = dict(zip(sweep, e_ss[name]))
        rows.append((f"E_SS at {' / '.join(f'{x:g}' for x in AT_HZ)} Hz, {name}", "H-inf smallest (Fig. 7.5)",
                     " / ".join(f"{es.get(x, np.nan):.3f}" for x in AT_HZ), "continuous"))
    for c, m in modes.items():
        pc = Partition.table_8_3(c)
        rows.append((f"Table 8.4 config {c} modes (Hz)", " / ".join(f"{x:g}" for x in SEED_TABLE_8_4[c]),
                     " / ".join(f"{x:.2f}" for x in m), f"K_t = {pc.Kt[0, 0] / pc.Ke[0, 0]:g} K_s (eq. 8.9)"))
    rows.append((f"two floors, H-inf: configs {min(SEED_TABLE_8_4)}-{max(SEED_TABLE_8_4)} stable",
                 "yes (lab, Table 8.5)",
                 "yes" if all(stability_sweep(G2, d2.discrete, [1.0], lambda _, c=c: Partition.table_8_3(c)
                                              ).stable[0] for c in SEED_TABLE_8_4) else "NO", "sampled"))
    rows.append(("two floors: lowest stable mass per floor (kg), sampled / continuous",
                 "unstable at 1500", f"{mass_s.limit:.0f} / {mass_c.limit:.0f}", "bisection-refined"))
    report = out / "README.md"
    write_page(report, "Seed Ch. 3, 7 and 8.3: RTHS prediction before the test",
               "python -m studies ch7_prediction" + (" --quick" if quick else ""), rows, figs,
               notes=["Units: lb-s^2/in, lb-s/in, lb/in, Hz. Sampled timing: CR next-step x_d, ZOH "
                      "command, f_m at kT-. Continuous: plant without hold, controller at z = e^(sT)."])
    return {"report": str(report), "limits": limits, "modes": modes,
            "mass_limit_kg": (mass_s.limit, mass_c.limit)}
