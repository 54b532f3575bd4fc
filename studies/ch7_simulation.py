"""Seed Ch. 7.3 and 8.3 in the time domain: El Centro on the Table 7.1 and Table 8.3 partitions.

Regenerates the normalized RTHS error E_RTHS and tracking error E_T against
the reference frequency for the inverse (alpha 15), model-based (alpha 17)
and H-infinity controllers (seed Fig. 7.6), with the time-domain verdict
(the record, then 20 s of free vibration) next to the sampled prediction;
and the two-floor configurations of Table 8.3 with the MIMO H-infinity
controller (Tables 8.5, 8.6), plus the floor mass at which the simulated
test grows.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rths_design.exceptions import SimulationDiverged
from rths_design.io import load_system
from rths_design.plotting import plt
from rths_design.rths import Partition, stability_sweep
from rths_design.plants import TABLE_9_1
from rths_design.simulate import el_centro, ring_down, semi_active_phase_one, simulate_rths
from rths_design.synthesis import loopshape
from rths_design.synthesis.compensators import inverse_compensator, model_based_compensator

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TABLE_8_5 = {"E_RTHS": [(12.88, 11.82), (12.04, 11.15), (19.03, 18.98), (17.74, 17.25)],
             "E_T": [(5.11, 4.03), (4.14, 3.25), (4.35, 3.28), (7.71, 4.98)]}
TABLE_9_4_PHASE_I_RMS = {1: (69.90, 69.87), 2: (38.33, 38.42), 3: (38.30, 38.39), 4: (39.16, 39.37)}
TABLE_8_6 = [(16.52, 16.51), (21.54, 21.56), (18.70, 18.74), (15.76, 15.73)]
INTENSITY = {1: 0.07, 2: 0.1, 3: 0.15, 4: 0.15}


def run(out_dir: Path, quick: bool = False) -> dict:
    """Compute the figures and write ``out_dir/ch7_simulation/``; returns the numbers."""
    out = Path(out_dir) / "ch7_simulation"
    out.mkdir(parents=True, exist_ok=True)
    G = load_system(EXAMPLES / "frame_eq6_17.toml")
    ctrls = {"inverse, alpha 15": inverse_compensator(15), "model-based, alpha 17": model_based_compensator(G, 17),
             "H-inf, seed settings": loopshape(G).discrete}
    freqs = np.arange(1.0, 21.0, 2.0 if quick else 1.0)
    gm = el_centro().scaled(0.1)
    curves, agree = {}, {}
    for name, K in ctrls.items():
        pred = stability_sweep(G, K, freqs)
        e_r, e_t, mism = [], [], []
        for f, ok in zip(freqs, pred.stable):
            p = Partition.table_7_1(float(f))
            stable_td = ring_down(p, G, K, gm)[0]
            if stable_td != bool(ok):
                mism.append(float(f))
            try:
                m = simulate_rths(p, G, K, gm).metrics["dof1"]
                e_r.append(m["E_RTHS"] if stable_td else np.nan)
                e_t.append(m["E_T"] if stable_td else np.nan)
            except SimulationDiverged:
                e_r.append(np.nan)
                e_t.append(np.nan)
        curves[name] = (np.array(e_r), np.array(e_t), pred.limit)
        agree[name] = mism
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4))
    for name, (er, et, lim) in curves.items():
        a1.semilogy(freqs, er, "o-", ms=3, label=f"{name} (predicted limit {lim:.1f} Hz)")
        a2.semilogy(freqs, et, "o-", ms=3, label=name)
    a1.set_title("Seed Fig. 7.6: E_RTHS, El Centro x 0.1, Table 7.1 (simulated)")
    a2.set_title("tracking error E_T (simulated)")
    for a in (a1, a2):
        a.set_xlabel("reference frequency (Hz)")
        a.set_ylabel("error (%)")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    figs = [save_figure(fig, out / "fig7_6_errors.png")]

    G2 = load_system(EXAMPLES / "two_floor_eq8_4.toml")
    K2 = loopshape(G2, load_system(EXAMPLES / "target_eq8_5.toml", "target")).discrete
    rows8 = []
    for c in (1, 2, 3, 4):
        r = simulate_rths(Partition.table_8_3(c), G2, K2, el_centro().scaled(INTENSITY[c]))
        m1, m2 = r.metrics["dof1"], r.metrics["dof2"]
        rows8.append((c, m1["E_RTHS"], m2["E_RTHS"], m1["E_T"], m2["E_T"]))
    masses = np.arange(2000.0, 999.0, -250.0 if quick else -100.0)
    grows = [m for m in masses if not ring_down(Partition.two_floor(m, m), G2, K2, el_centro().scaled(0.07))[0]]
    first_growing = float(max(grows)) if grows else None

    rows = []
    for name, (er, et, lim) in curves.items():
        at = dict(zip(freqs.tolist(), er))
        rows.append((f"{name}: sampled limit / time-domain mismatches", "Fig. 7.5",
                     f"{lim:.2f} Hz / {agree[name] or 'none'}", "1 Hz grid" if not quick else "2 Hz grid"))
        rows.append((f"{name}: E_RTHS at 1 / 5 Hz (%)", "Fig. 7.6 (lab)",
                     f"{at.get(1.0, np.nan):.1f} / {at.get(5.0, np.nan):.1f}", "El Centro x 0.1"))
    for c, r1, r2, t1, t2 in rows8:
        rows.append((f"config {c}: E_RTHS floor 1 / 2 (%)",
                     f"lab {TABLE_8_5['E_RTHS'][c - 1][0]} / {TABLE_8_5['E_RTHS'][c - 1][1]}; "
                     f"sim {TABLE_8_6[c - 1][0]} / {TABLE_8_6[c - 1][1]}", f"{r1:.2f} / {r2:.2f}",
                     f"El Centro x {INTENSITY[c]}"))
        rows.append((f"config {c}: E_T floor 1 / 2 (%)",
                     f"lab {TABLE_8_5['E_T'][c - 1][0]} / {TABLE_8_5['E_T'][c - 1][1]}", f"{t1:.2f} / {t2:.2f}",
                     "no sensor noise here"))
    phase1 = {}
    for c in (1, 2, 3, 4):
        pc = Partition.table_8_3(c)
        r = semi_active_phase_one(pc.Mt, pc.Ct, pc.Kt, TABLE_9_1, el_centro().scaled(INTENSITY[c]))
        phase1[c] = (100 * r.rms_ratio(), 100 * r.peak_ratio())
        rows.append((f"config {c}, MR damper, Phase I: RMS floor 1 / 2 (% of uncontrolled)",
                     f"{TABLE_9_4_PHASE_I_RMS[c][0]} / {TABLE_9_4_PHASE_I_RMS[c][1]} (Table 9.4)",
                     f"{phase1[c][0][0]:.1f} / {phase1[c][0][1]:.1f}", "clipped-optimal LQG, all numerical"))
    rows.append(("two floors: largest mass per floor that grows (kg)", "unstable at 1500",
                 f"{first_growing:.0f}" if first_growing else "none", "ring-down test, El Centro x 0.07"))
    report = out / "README.md"
    write_page(report, "Seed Ch. 7.3 and 8.3 in the time domain", "python -m studies ch7_simulation"
               + (" --quick" if quick else ""), rows, figs,
               notes=["Simulated with the identified plants and no sensor noise: the lab's E_T includes "
                      "noise-excited oscillation (seed Fig. 7.9) that the model lacks. Timing: CR next-step "
                      "x_d, ZOH command, f_m at kT-."])
    return {"report": str(report), "mismatches": agree, "config_errors": rows8,
            "first_growing_mass_kg": first_growing, "phase1_rms_pct": {c: v[0].tolist() for c, v in phase1.items()}}
