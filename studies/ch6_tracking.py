"""Seed Ch. 5-6 (Tables 6.1-6.3, Figs. 6.4, 6.8): tracking of the spring and frame plants.

The seed's chirp (0.3 in, 0-10 Hz; 20 s here) on the identified plants of
eqs. (6.14) and (6.17), driven through a zero-order hold: the inner loop
alone, MRAC (Ch. 5, at 5120 Hz as in the lab), inverse and model-based
compensation with their alpha curves, and the H-infinity loop shaping design;
then the inner-loop gain sweep of Table 6.2 without redesign.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import numpy as np

from rths_design.compensators import GeneralizedMRAC, InverseCompensator, LinearController
from rths_design.design import tune
from rths_design.exceptions import SimulationDiverged
from rths_design.io import load_system
from rths_design.plants import kp_family
from rths_design.plotting import pyplot
from rths_design.signals import chirp
from rths_design.simulate import simulate_tracking

plt = pyplot()
from rths_design.synthesis import loopshape
from rths_design.synthesis.compensators import model_based_compensator, no_compensation

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
LAB_6_1 = {"PID": 56.43, "MRAC": 20.26, "inverse": 18.86, "model-based": 3.08, "H-inf": 2.83}
LAB_6_3 = {"PID": 44.07, "inverse": 7.70, "model-based": 7.57, "H-inf": 4.59}
LAB_6_2 = {"model-based": [20.05, 10.73, 3.08, 4.73, 10.23], "H-inf": [6.25, 3.99, 2.83, 3.05, 3.60]}
#: The seed's chirp-optimal alpha of the inverse compensator (Figs. 6.4, 6.8), used for Tables 6.1/6.3.
SEED_ALPHA_INV = {"spring": 18, "frame": 15}
#: Loop rates (Hz): the lab's MRAC rate (Ch. 5) and the default loop rate.
FS_LAB, FS = 5120.0, 1024.0
#: Table 6.2: the inner-loop gains of the spring plant, the gain it was designed at, and the
#: alternative feedback-filter cutoff (Hz).
KPS, KP_DESIGN, ALT_CUTOFF_HZ = [5.0, 6.0, 7.0, 8.0, 9.0], 7.0, 70.0


def _et(G, c, t, xd):
    try:
        return simulate_tracking(G, c, t, xd).e_t
    except SimulationDiverged:
        return float("inf")


def run(out_dir: Path, quick: bool = False) -> dict:
    """Compute the figures and write ``out_dir/ch6_tracking/``; returns the numbers."""
    out = Path(out_dir) / "ch6_tracking"
    out.mkdir(parents=True, exist_ok=True)
    spring = load_system(EXAMPLES / "spring_eq6_14.toml")
    frame = load_system(EXAMPLES / "frame_eq6_17.toml")
    dur = 10.0 if quick else 20.0
    t, xd = chirp(duration=dur, fs=FS)
    t5, x5 = chirp(duration=dur, fs=FS_LAB)
    res = {"spring": {}, "frame": {}}
    rate = {("spring", "PID"): FS_LAB, ("spring", "MRAC"): FS_LAB}     # every other run at FS
    res["spring"]["PID"] = _et(spring, LinearController(no_compensation(FS_LAB)), t5, x5)
    res["spring"]["MRAC"] = _et(spring, GeneralizedMRAC(FS_LAB, gamma=100.0), t5, x5)
    res["frame"]["PID"] = _et(frame, LinearController(no_compensation(FS)), t, xd)
    alphas = np.arange(8, 26, 2 if quick else 1)
    curves = {}
    for name, G in (("spring", spring), ("frame", frame)):
        inv = tune(G, lambda a: InverseCompensator(a), alphas, t, xd)
        mb = tune(G, lambda a, G=G: LinearController(model_based_compensator(G, a)), alphas, t, xd)
        curves[name] = (inv, mb)
        a_mb = 16 if name == "spring" else 17
        a_inv = SEED_ALPHA_INV[name]
        res[name]["inverse"] = _et(G, InverseCompensator(a_inv), t, xd)
        res[name]["model-based"] = _et(G, LinearController(model_based_compensator(G, a_mb)), t, xd)
        res[name]["H-inf"] = _et(G, LinearController(loopshape(G).discrete), t, xd)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for ax, (name, (inv, mb)) in zip(axes, curves.items()):
        ax.plot(inv.values, inv.e_t, "o-", ms=3, label=f"inverse (best alpha {inv.best:g})")
        ax.plot(mb.values, mb.e_t, "s-", ms=3, label="model-based (no interior optimum)")
        ax.set_xlabel("alpha")
        ax.set_ylabel("E_T (%)")
        ax.set_title(f"Seed Fig. {'6.4' if name == 'spring' else '6.8'}: alpha curves, {name}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    figs = [save_figure(fig, out / "fig6_4_6_8_alpha_curves.png")]

    kps = KPS
    alt = f"H-inf, Fs {ALT_CUTOFF_HZ:g} Hz"
    sweep = {"model-based": [], "H-inf": [], alt: []}
    Ks = {"model-based": model_based_compensator(spring, 16), "H-inf": loopshape(spring).discrete,
          alt: loopshape(spring, filter_cutoff_hz=ALT_CUTOFF_HZ).discrete}
    for kp in kps:
        G = kp_family(spring, kp, KP_DESIGN)
        for k, K in Ks.items():
            sweep[k].append(_et(G, LinearController(K), t, xd))
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, v in sweep.items():
        v = np.array(v)
        ok = np.isfinite(v) & (v < 100)
        ax.semilogy(np.array(kps)[ok], v[ok], "o-", label=k + ("" if ok.all() else " (unstable beyond)"))
    for k, v in LAB_6_2.items():
        ax.semilogy(kps, v, "k:" if k == "H-inf" else "k--", lw=0.8, label=f"lab {k} (Table 6.2)")
    ax.set_xlabel(f"inner-loop proportional gain Kp (nominal {KP_DESIGN:g})")
    ax.set_ylabel("E_T (%)")
    ax.set_title("Seed Table 6.2: robustness to the inner-loop gain, spring, no redesign")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    figs.append(save_figure(fig, out / "table6_2_kp_sweep.png"))

    fmt = lambda v: "unstable" if not np.isfinite(v) or v > 1000 else f"{v:.2f}"  # noqa: E731
    hz = lambda plant, k: f"{rate.get((plant, k), FS):g} Hz"  # noqa: E731
    rows = [(f"Table 6.1 {k}, spring eq. 6.14 (E_T %)", f"lab {LAB_6_1[k]}", fmt(v), hz("spring", k))
            for k, v in res["spring"].items()]
    rows += [(f"Table 6.3 {k}, frame eq. 6.17 (E_T %)", f"lab {LAB_6_3[k]}", fmt(v), hz("frame", k))
             for k, v in res["frame"].items()]
    seed_alpha = ", ".join(f"{a} ({n})" for n, a in SEED_ALPHA_INV.items())
    rows += [(f"chirp-optimal alpha_inv, {n}", seed_alpha, f"{c[0].best:g}", "Figs. 6.4, 6.8")
             for n, c in curves.items()]
    for k, v in sweep.items():
        lab = LAB_6_2.get(k.split(",")[0], None)
        rows.append((f"Table 6.2 {k}, Kp {'/'.join(f'{x:g}' for x in kps)} (E_T %)",
                     " / ".join(map(str, lab)) if lab else "-",
                     " / ".join(fmt(x) for x in v), f"spring, designed at Kp {KP_DESIGN:g}"))
    chirp_at = inspect.signature(chirp).parameters
    report = out / "README.md"
    write_page(report, "Seed Ch. 5-6: actuator tracking by PID, MRAC, inverse, model-based and H-infinity",
               "python -m studies ch6_tracking" + (" --quick" if quick else ""), rows, figs,
               notes=[f"Chirp {chirp_at['amplitude'].default:g} in, {chirp_at['f0'].default:g}-"
                      f"{chirp_at['f1'].default:g} Hz over {dur:g} s; plants behind a zero-order hold at the "
                      "loop rate; E_T of eq. 6.15. Lab values are from hardware; the simulation uses "
                      "the identified models, which leave out what the lab had (noise, nonlinearity)."])
    return {"report": str(report), "spring": res["spring"], "frame": res["frame"],
            "alpha_inv": {n: c[0].best for n, c in curves.items()}, "kp_sweep": sweep}
