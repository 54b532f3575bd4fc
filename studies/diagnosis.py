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
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rths_design.diagnose import Measured, diagnose
from rths_design.identify.excitation import band_limited_noise
from rths_design.io import load_system
from rths_design.plants import EFFECTS, TABLE_4_1, Model, predict
from rths_design.plotting import diagnosis_figure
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


def run(out_dir: Path, quick: bool = False) -> dict:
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
    report = out / "README.md"
    write_page(report, "Diagnosis: the seed's missing zero (Fig. 7.10) and specimen damping (Sec. 7.4)",
               "python -m studies diagnosis" + (" --quick" if quick else ""), rows, figs,
               notes=["The records are synthesized (the lab's are not in the seed); the diagnoser sees only "
                      "them and the nominal model. The confusion matrix over the whole library is in "
                      "tests/test_diagnose.py (slow test) and the closing note.",
                      "Gaps: normalized RMS error of x_m on the held-out second half of every record."])
    result["report"] = str(report)
    return result
