"""The diagnosis workflow on two of the seed's cases (records synthesized: the lab's are not in the seed).

1. Fig. 7.10: the identified eq. 6.17 (four poles, no zero) misses "a relatively sharp
   magnitude slope change at a low frequency". The records come from eq. 6.17 with a
   zero-pole pair at 2.0 / 2.2 Hz (a 10% step in gain above 2 Hz) and sensor noise; the
   diagnoser sees eq. 6.17 and the records.
2. Sec. 7.4: the specimen damping the model assumes. The records come from the Table 4.1
   actuator with 5.42 lb-s/in more specimen damping (the seed's C_e); the diagnoser sees the
   nominal physical model.

Each: white-noise commands 0.5-30 Hz at 0.01 and 0.05 in RMS, 4 s at 1024 Hz, 2e-5 in sensor
noise (declared), seeded.

3. The confusion matrix on physics the diagnoser does not share: records of the virtual rig
   (:mod:`rths_design.simulate.rig`) with one or two effects switched on, every kind of
   :mod:`rths_design.diagnose.campaign` at three magnitudes and two seeds, the pairs, ten clean
   records and three kinds outside the library, diagnosed against the nominal Table 4.1 model
   without its noise level (:func:`rths_design.diagnose.campaign.campaign_cases`; quick: the
   library's fifteen kinds at the large magnitude, one pair, two clean records, the outside
   kinds at the large magnitude, one seed). Table, misses and picture in ``confusion.md`` and
   ``confusion.png``.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from rths_design.diagnose import Measured, diagnose
from rths_design.diagnose.campaign import KINDS, OUTSIDE, PAIRS, TARGETS, campaign_cases, run_campaign, summarize
from rths_design.identify.excitation import band_limited_noise
from rths_design.io import atomic_write, load_system
from rths_design.plants import EFFECTS, TABLE_4_1, Model, predict
from rths_design.plotting import diagnosis_figure, pyplot
from rths_design.rths.partition import TABLE_7_1

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FS, NOISE = 1024.0, 2e-5
#: Fig. 7.10 case: the zero / pole (Hz) of the pair the records carry and eq. 6.17 lacks.
ZERO_POLE_HZ = (2.0, 2.2)
#: Sec. 7.4 case: the extra specimen damping (lb-s/in) of the records, the seed's C_e (Table 7.1).
EXTRA_DAMPING = TABLE_7_1["Ce"]
#: The key of the diagnosis' confidence intervals (95%).
CI = "ci95"


def _records(truth: Model, duration: float, seed: int):
    rng = np.random.default_rng(seed)
    out = []
    for a in (0.01, 0.05):
        x_c = band_limited_noise(FS, duration, (0.5, 30.0), a, seed=int(rng.integers(1 << 30)))
        x_m = predict(truth, x_c, FS) + NOISE * rng.standard_normal(x_c.size)
        out.append(Measured(x_c, x_m, FS, f"white noise {a:g} in RMS"))
    return out


#: The library's kinds (the quick campaign's singles).
LIBRARY_KINDS = tuple(EFFECTS)


def _quick_cases():
    return campaign_cases(magnitudes=(2,), seeds=(0,), kinds=LIBRARY_KINDS, pairs=PAIRS[:1], clean=2)


def _confusion(out: Path, quick: bool, executor) -> tuple:
    """The campaign's rows, summary, table rows, the figure and ``confusion.md``."""
    cases = _quick_cases() if quick else campaign_cases()
    t0 = time.perf_counter()
    own = executor is None
    pool = ProcessPoolExecutor(min(2, os.cpu_count() or 1)) if own else executor
    try:
        rows = run_campaign(cases, executor=pool)
    finally:
        if own:
            pool.shutdown()
    wall = time.perf_counter() - t0
    s = summarize(rows)
    c = s["counts"]

    def pct(x):
        return "no cases" if x is None else f"{100 * x:.1f}"
    table = [
        ("Confusion (virtual rig): singles named right (%)", f"target >= {100 * TARGETS['single']:.0f}",
         pct(s["single"]), f"{c['single']} cases, {len({r['kinds'][0] for r in rows if r['group'] == 'single'})} "
                           "kinds"),
        ("Confusion: false names on clean records", f"target {TARGETS['clean_false_names']}",
         str(s["clean_false_names"]), f"{c['clean']} clean records"),
        ("Confusion: pairs fully named (%)", f"target >= {100 * TARGETS['pair']:.0f}", pct(s["pair"]),
         f"{c['pair']} cases"),
        ("Confusion: outside the library, unexplained with no name before (%)",
         f"target >= {100 * TARGETS['outside']:.0f}", pct(s["outside"]), f"{c['outside']} cases"),
        ("Confusion: held-out gap at least halved when a name is right (%)",
         f"target {100 * TARGETS['gap_halved']:.0f}", pct(s["gap_halved"]), ""),
    ]
    verdicts = sorted({r["verdict"] for r in rows if r["group"] in ("single", "outside")})
    kinds = [k for k in list(KINDS) + list(OUTSIDE) if k in s["matrix"]]
    lines = ["# Confusion matrix of the diagnosis on the virtual rig", "",
             f"Regenerate: `python -m studies diagnosis{' --quick' if quick else ''}`", "",
             "Rows: the kind switched on in the rig (singles and outside kinds); columns: the verdict "
             "(the first effect named, `none` or `unexplained`); cells: cases.", "",
             "| kind | " + " | ".join(verdicts) + " |", "|---|" + "---|" * len(verdicts)]
    for k in kinds:
        lines.append(f"| {k} | " + " | ".join(str(s["matrix"][k].get(v, "")) for v in verdicts) + " |")
    lines += ["", "## Every case that misses", "", "| case | named | unexplained | gap before / after (%) |",
              "|---|---|---|---|"]
    for r in rows:
        if not r["right"]:
            lines.append(f"| {r['label']} | {', '.join(r['named']) or '-'} | {'yes' if r['unexplained'] else 'no'} "
                         f"| {r['gap_before']:.3f} / {r['gap_after']:.3f} |")
    atomic_write(out / "confusion.md", "\n".join(lines) + "\n")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(1.2 + 0.75 * len(verdicts), 1.0 + 0.38 * len(kinds)))
    M = np.array([[s["matrix"][k].get(v, 0) for v in verdicts] for k in kinds], dtype=float)
    ax.imshow(M, cmap="Blues", aspect="auto")
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            if M[i, j]:
                ax.text(j, i, f"{M[i, j]:.0f}", ha="center", va="center",
                        color="k" if verdicts[j] in (kinds[i], "unexplained") else "firebrick", fontsize=8)
    ax.set_xticks(range(len(verdicts)), verdicts, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(kinds)), kinds, fontsize=8)
    ax.set_xlabel("verdict")
    ax.set_ylabel("kind switched on in the virtual rig")
    ax.set_title("Diagnosis on the virtual rig (red: a wrong verdict)", fontsize=9)
    fig.tight_layout()
    return rows, s, table, save_figure(fig, out / "confusion.png"), wall


def run(out_dir: Path, quick: bool = False, executor=None) -> dict:
    """Diagnose both cases and write ``out_dir/diagnosis/``; returns the numbers."""
    out = Path(out_dir) / "diagnosis"
    out.mkdir(parents=True, exist_ok=True)
    duration = 3.0 if quick else 4.0
    rows, figs, result = [], [], {}
    G = load_system(EXAMPLES / "frame_eq6_17.toml")
    nominal = Model(G, None, {}, NOISE)
    recs = _records(nominal.with_effect("unmodeled_zero", ZERO_POLE_HZ), duration, 1)
    d = diagnose(nominal, recs)
    p = d.effects[0]["parameters"] if d.effects else {}
    pair = " / ".join(f"{x:.1f}" for x in ZERO_POLE_HZ)
    rows.append((f"Fig. 7.10: effect named (eq. 6.17 against records with a {pair} Hz zero-pole pair)",
                 "a missed low-frequency slope change", d.effect, f"held-out evidence, Bonferroni over "
                 f"{len(d.ranking)} candidates (no specimen effects for a transfer-function model)"))
    if p:
        ci = d.effects[0][CI]
        rows.append((f"Fig. 7.10: fitted zero / pole (Hz), {CI[2:]}% CI", f"{pair} (injected)",
                     f"{p['f_zero_hz']:.3f} [{ci['f_zero_hz'][0]:.3f}, {ci['f_zero_hz'][1]:.3f}] / "
                     f"{p['f_pole_hz']:.3f} [{ci['f_pole_hz'][0]:.3f}, {ci['f_pole_hz'][1]:.3f}]", ""))
    rows.append(("Fig. 7.10: gap before / after, held-out (%)", "after: the noise floor",
                 f"{d.gap_before:.3f} / {d.gap_after:.3f}", f"noise floor {d.noise_rms:.1e} in"))
    figs.append(save_figure(diagnosis_figure(nominal, d, recs), out / "fig7_10_missing_zero.png"))
    result["fig7_10"] = {"effect": d.effect, "parameters": p, "gap": (d.gap_before, d.gap_after)}

    phys = Model(TABLE_4_1.transfer_function(), TABLE_4_1, {}, NOISE)
    recs = _records(phys.with_effect("specimen_damping", (EXTRA_DAMPING,)), duration, 2)
    d = diagnose(phys, recs)
    p = d.effects[0]["parameters"] if d.effects else {}
    rows.append((f"Sec. 7.4: effect named (Table 4.1 model against {EXTRA_DAMPING:g} lb-s/in more specimen damping)",
                 "the C_e assumption", d.effect,
                 f"physical model: {'all ' if len(d.ranking) == len(EFFECTS) else ''}{len(d.ranking)} candidates"))
    if p:
        ci = d.effects[0][CI]["dc_lbf_s_in"]
        rows.append((f"Sec. 7.4: fitted extra damping (lb-s/in), {CI[2:]}% CI",
                     f"{EXTRA_DAMPING:g} (injected; the seed's C_e)",
                     f"{p['dc_lbf_s_in']:.3f} [{ci[0]:.3f}, {ci[1]:.3f}]", ""))
    rows.append(("Sec. 7.4: gap before / after, held-out (%)", "after: the noise floor",
                 f"{d.gap_before:.3f} / {d.gap_after:.3f}", ""))
    figs.append(save_figure(diagnosis_figure(phys, d, recs), out / "sec7_4_specimen_damping.png"))
    result["sec7_4"] = {"effect": d.effect, "parameters": p, "gap": (d.gap_before, d.gap_after)}
    crows, summary, table, cfig, wall = _confusion(out, quick, executor)
    rows += table
    figs.append(cfig)
    result["confusion"] = {"summary": summary, "rows": crows, "wall_s": wall}
    report = out / "README.md"
    write_page(report, "Diagnosis: the seed's missing zero (Fig. 7.10) and specimen damping (Sec. 7.4)",
               "python -m studies diagnosis" + (" --quick" if quick else ""), rows, figs,
               notes=["The records are synthesized (the lab's are not in the seed); the diagnoser sees only "
                      "them and the nominal model.",
                      "The confusion matrix: records of the virtual rig (rths_design.simulate.rig, physics the "
                      "diagnoser does not share), the nominal Table 4.1 model without its noise level; the "
                      "whole table and every miss in confusion.md. Every single and pair kind is an effect "
                      "of the library; the outside kinds (backlash, a quadratic sensor, a drifting valve gain) "
                      "are not, and must end unexplained.",
                      "Gaps: normalized RMS error of x_m on the held-out second half of every record."])
    result["report"] = str(report)
    return result
