"""Seed Sec. 4.2 (Figs. 4.4-4.12): how far the plant can drift before the loop degrades.

Regenerates, from Table 4.1 alone: Monte Carlo realizations of eq. (4.6) with
50% bounds on the specimen mass, the specimen stiffness and the inner-loop
gain (Figs. 4.4-4.6) and their step responses (Figs. 4.8-4.10); the
performance degradation curves (Fig. 4.7); the non-parametric example of
eqs. (4.7)-(4.8) (Figs. 4.11-4.12); a covering weight for the gain set; and
how the seed-configuration H-infinity design holds up over the gain set.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import control
import numpy as np

from rths_design.lti import frequency_response
from rths_design.plants import TABLE_4_1
from rths_design.plotting import pyplot

plt = pyplot()
from rths_design.design import controller_over_set
from rths_design.synthesis import loopshape
from rths_design.uncertainty import (
    cover,
    makeweight,
    multiplicative_bounds,
    performance_degradation_curve,
    random_realizations,
    realize,
    relative_deviation,
    sample_factors,
    step_responses,
)

from ._report import save_figure, write_page

LABELS = {"m": "specimen mass m", "k": "specimen stiffness k", "Kp": "inner-loop gain Kp"}
#: Bound of the Monte Carlo realizations (Figs. 4.4-4.6, 4.8-4.10) and of the covering set.
BOUND = 0.5
#: Seed of the performance degradation curves.
PDC_SEED = 20121
#: The bound at which the mass set's MSG is quoted.
MASS_AT = 1.5
#: eq. (4.7): |B(0)|, the crossover frequency (Hz) where |B| = 1, |B(inf)|.
B_DC, B_CROSSOVER_HZ, B_HF = 0.01, 100.0, 1.5
#: Kp samples and order of the covering weight.
COVER_SAMPLES, COVER_ORDER = 200, 3
#: Bound of the Kp set over which the seed-configuration H-infinity design is checked.
HINF_BOUND = 0.17


def run(out_dir: Path, quick: bool = False, executor=None) -> dict:
    """Compute the figures and write ``out_dir/ch4_uncertainty/``; returns the numbers."""
    out = Path(out_dir) / "ch4_uncertainty"
    out.mkdir(parents=True, exist_ok=True)
    f = np.geomspace(1.0, 200.0, 300 if quick else 1000)
    t = np.arange(0, 0.12, 1 / 5120)
    nreal = 20 if quick else 50
    figs = []
    fig, axes = plt.subplots(1, 3, figsize=(15, 4), sharey=True)
    fig_s, axes_s = plt.subplots(1, 3, figsize=(15, 3.8), sharey=True)
    nominal = realize(TABLE_4_1, "m", np.ones((1, 1)))
    for k, name in enumerate(("m", "k", "Kp")):
        rng = np.random.default_rng(100 + k)
        r = realize(TABLE_4_1, name, sample_factors(rng, nreal, 1, BOUND))
        H = np.abs(r.frequency_response(f))
        worst = int(np.argmax(np.max(H, axis=1)))
        ax, axs = axes[k], axes_s[k]
        for i in range(len(r)):
            ax.loglog(f, H[i], ":", color="C0", lw=0.7)
        ax.loglog(f, np.abs(nominal.frequency_response(f)[0]), "k", lw=2, label="nominal (Table 4.1)")
        ax.loglog(f, H[worst], "-.", color="C3", lw=1.5, label=f"worst case ({name} x {r.factors[worst, 0]:.2f})")
        ax.set_title(f"Seed Fig. 4.{4 + k}: {LABELS[name]}, {100 * BOUND:g}% bound")
        ax.set_xlabel("frequency (Hz)")
        y = step_responses(r, t)
        for i in range(len(r)):
            axs.plot(t * 1e3, y[i], ":", color="C0", lw=0.7)
        axs.plot(t * 1e3, step_responses(nominal, t)[0], "k", lw=2, label="nominal")
        axs.plot(t * 1e3, y[worst], "-.", color="C3", lw=1.5, label="worst case")
        axs.set_title(f"Seed Fig. 4.{8 + k}: step responses, {LABELS[name]}")
        axs.set_xlabel("time (ms)")
        for a in (ax, axs):
            a.grid(True, which="both", alpha=0.3)
            a.legend(fontsize=8)
    axes[0].set_ylabel("|x_m / x_c| (in/in)")
    axes_s[0].set_ylabel("x_m (in), unit step")
    figs.append(save_figure(fig, out / "fig4_4_6_realizations.png"))
    figs.append(save_figure(fig_s, out / "fig4_8_10_steps.png"))

    bounds = np.round(np.arange(0.0, 2.0001, 0.25 if quick else 0.1), 2)
    samples = 300 if quick else 2000
    pdcs = {n: performance_degradation_curve(TABLE_4_1, n, bounds, samples=samples, seed=PDC_SEED,
                                                executor=executor)
            for n in ("m", "k", "Kp")}
    fig, ax = plt.subplots(figsize=(7, 4))
    for n, r in pdcs.items():
        ok = np.isfinite(r.msg)
        ax.semilogy(r.bounds[ok], r.msg[ok], "o-", ms=3, label=f"{LABELS[n]}"
                    + (f" (unstable from {r.unstable_from:g})" if r.unstable_from is not None else ""))
    ax.set_xlabel("normalized uncertainty bound b")
    ax.set_ylabel("maximum system gain (in/in)")
    ax.set_title("Seed Fig. 4.7: performance degradation curves")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    figs.append(save_figure(fig, out / "fig4_7_pdc.png"))

    G = TABLE_4_1.transfer_function()
    B = makeweight(B_DC, B_CROSSOVER_HZ, B_HF)
    fb = np.geomspace(1.0, 1000.0, 400)
    g, up, low = multiplicative_bounds(G, B, fb)
    reals = random_realizations(G, B, 10 if quick else 30, seed=4)
    fig, (am, ap) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    fig_s, ax_s = plt.subplots(figsize=(7, 3.5))
    for R in reals:
        h = frequency_response(R, fb)[0, 0]
        am.loglog(fb, np.abs(h), ":", color="C0", lw=0.7)
        ap.semilogx(fb, np.degrees(np.unwrap(np.angle(h))), ":", color="C0", lw=0.7)
        ax_s.plot(t * 1e3, control.step_response(R, T=t).outputs, ":", color="C0", lw=0.7)
    for h, lab, st in ((g, "nominal", "k-"), (up, "G (1 + B)", "C3--"), (low, "G (1 - B)", "C2--")):
        am.loglog(fb, np.abs(h), st, label=lab)
        ap.semilogx(fb, np.degrees(np.unwrap(np.angle(h))), st, label=lab)
    for Rb, lab, st in ((G, "nominal", "k-"), (G * (1 + B), "G (1 + B)", "C3--"), (G * (1 - B), "G (1 - B)", "C2--")):
        ax_s.plot(t * 1e3, control.step_response(Rb, T=t).outputs, st, label=lab)
    am.set_ylabel("|x_m / x_c| (in/in)")
    ap.set_ylabel("phase (deg)")
    ap.set_xlabel("frequency (Hz)")
    am.set_title(f"Seed Fig. 4.11: non-parametric uncertainty, |B(0)| = {B_DC:g}, "
                 f"|B(j2pi{B_CROSSOVER_HZ:g})| = 1, |B(inf)| = {B_HF:g}")
    ax_s.set_title("Seed Fig. 4.12: step responses within the non-parametric bounds")
    ax_s.set_xlabel("time (ms)")
    ax_s.set_ylabel("x_m (in)")
    for a in (am, ap, ax_s):
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    figs.append(save_figure(fig, out / "fig4_11_nonparametric.png"))
    figs.append(save_figure(fig_s, out / "fig4_12_nonparametric_steps.png"))

    rng = np.random.default_rng(0)
    rk = realize(TABLE_4_1, "Kp", sample_factors(rng, COVER_SAMPLES, 1, BOUND))
    fc = np.geomspace(0.1, 200, 200)
    env = relative_deviation(nominal.frequency_response(fc)[0], rk.frequency_response(fc))
    cw = cover(fc, env, order=COVER_ORDER)
    fig, ax = plt.subplots(figsize=(7, 3.8))
    dev = np.abs(rk.frequency_response(fc) / nominal.frequency_response(fc) - 1)
    for i in range(0, COVER_SAMPLES, 10):
        ax.loglog(fc, dev[i], ":", color="C0", lw=0.6)
    ax.loglog(fc, env, "k", label=f"envelope of {len(rk)} Kp realizations ({100 * BOUND:g}%)")
    ax.loglog(fc, np.abs(frequency_response(cw.W, fc)[0, 0]), "C3--",
              label=f"order-{cw.order} covering weight (+{cw.excess_db:.2f} dB at worst)")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|G_i / G - 1|")
    ax.set_title("Covering weight (cvxpy + Clarabel), MATLAB ucover's job")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    figs.append(save_figure(fig, out / "cover_kp.png"))

    K = loopshape(G).discrete
    r17 = realize(TABLE_4_1, "Kp", sample_factors(np.random.default_rng(7), 400 if quick else 2000, 1, HINF_BOUND))
    rob = controller_over_set(r17, K)

    m_at = dict(zip(pdcs["m"].bounds.tolist(), pdcs["m"].msg))
    rows = [
        ("Kp set: unstable from bound", "between 1.0 and 1.5", f"{pdcs['Kp'].unstable_from}", "Fig. 4.7"),
        (f"mass set: MSG at {MASS_AT:g} / unstable from", "stable at 1.5 (peak near 30) / by 2.0",
         f"{m_at.get(MASS_AT, float('nan')):.1f} / {pdcs['m'].unstable_from}", "Fig. 4.7"),
        ("stiffness set: largest MSG / nominal peak", "within 10% (nominal about 1.37)",
         f"{np.max(pdcs['k'].msg):.3f} / {pdcs['k'].nominal_peak:.3f}", f"up to b = {pdcs['k'].bounds[-1]:g}"),
        (f"|B| of eq. 4.7 at DC, at {B_CROSSOVER_HZ:g} Hz, at infinite frequency", "0.01, 1, 1.5",
         ", ".join(f"{abs(complex(B(x))):.3f}" for x in (0.0, 2j * np.pi * B_CROSSOVER_HZ, 1e12j)),
         "eq. 4.7, first order"),
        (f"covering weight, {len(rk)} Kp samples: excess over the envelope", "issue: within 3 dB",
         f"{cw.excess_db:.2f} dB, order {cw.order}",
         "covers every sample at every grid frequency" if cw.min_ratio >= 1.0 - 1e-9 else
         "does not cover every sample"),
        (f"H-inf (seed settings, on eq. 4.6) over Kp +/-{100 * HINF_BOUND:g}%: fraction stable", "-",
         f"{rob.fraction_stable:.3f}", f"{len(r17)} realizations, sampled loop at {1 / K.dt:g} Hz"),
    ]
    floor = inspect.signature(performance_degradation_curve).parameters["floor"].default
    report = out / "README.md"
    write_page(report, "Seed Sec. 4.2: uncertainty of the actuator plant",
               "python -m studies ch4_uncertainty" + (" --quick" if quick else ""), rows, figs,
               notes=[f"Monte Carlo: {samples} samples per bound plus the interval ends, seed {PDC_SEED}; "
                      "each parameter is its nominal value times a factor uniform within b of unity "
                      f"(the lower end at least {floor:g}); sets nested "
                      "so the curves never decrease (rths_design.uncertainty.parametric).",
                      "Units: in, lbf, s."])
    return {"report": str(report), "pdc": {n: r.as_dict() for n, r in pdcs.items()},
            "cover_excess_db": cw.excess_db, "hinf_kp17_fraction_stable": rob.fraction_stable}
