"""The workflow the toolbox promises, closed: identify -> diagnose -> fix -> design -> predict -> run.

The "true" rig is the seed's actuator-frame plant (eq. 6.17) behind the D/A's zero-order hold,
with a command delay of 3 ms that appeared after the plant was identified (a new real-time
link, say). Its records come from an integrator the toolbox does not use: ``scipy.signal.lsim``
on a grid 125 times finer than the loop's, the held command shifted by the delay on that grid
(3 ms is a whole number of fine steps, 3.072 ticks), plus sensor noise.

1. Identify: a commissioning white-noise test (before the delay) -> FRF -> four poles, no zero,
   the D/A's hold divided out (as ``rths-design identify`` does by default).
2. Diagnose: two test-day records (0.01 and 0.05 in RMS white noise) against the identified
   model; the noise floor is not declared (the diagnosis estimates it).
3. Fix: the diagnosis's model (the identified plant with the effects it found).
4. Design: H-infinity loop shaping (seed settings) on the identified and on the fixed model.
5. Predict: the sampled Table 7.1 sweep of both controllers on the true plant.
6. Run: the simulated limit (a ring-down verdict per grid value, by bisection) and the seed's
   chirp E_T, both controllers on the true plant (tick back end).
"""

from __future__ import annotations

import inspect
from pathlib import Path

import control
import numpy as np
import scipy.signal

from rths_design.diagnose import Measured, diagnose
from rths_design.exceptions import SimulationDiverged
from rths_design.identify import band_limited_noise, fit_frf, frf_from_records
from rths_design.io import load_system
from rths_design.plants import Model
from rths_design.plotting import pyplot
from rths_design.records import Record
from rths_design.rths import Partition, stability_sweep
from rths_design.signals import chirp
from rths_design.simulate import GroundMotion, ring_down, simulate_tracking
from rths_design.synthesis import loopshape

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FS = 1024.0
#: The hidden delay (s) and the sensor noise (in RMS) of the true rig.
HIDDEN_DELAY_S, NOISE = 0.003, 2e-5
#: Fine steps per tick of the independent integrator (3 ms = 384 of them).
SUBSTEPS = 125
#: Commissioning test: RMS (in), band (Hz), length (s); test-day RMS amplitudes (in) and band.
COMMISSIONING = (0.05, (0.5, 50.0), 16.0)
TEST_DAY_RMS, TEST_DAY_BAND = (0.01, 0.05), (0.5, 30.0)
#: Identified structure: the seed's eq. (6.17), four poles and no zero, over this band (Hz).
POLES, ZEROS, FIT_BAND = 4, 0, (0.5, 50.0)
#: The Table 7.1 sweep (Hz) of the prediction, and the grid step (Hz) of the simulated limit.
SWEEP = (1.0, 40.0, 0.5)
#: The ring-down kick: 50 in/s^2 at 3 Hz for 1 s, then free vibration for TAIL_S.
KICK, TAIL_S = (50.0, 3.0, 1.0), 30.0
#: The key of the diagnosis' confidence intervals (95%).
CI = "ci95"
#: The seed's chirp as :func:`rths_design.signals.chirp` makes it (its defaults).
CHIRP = {k: v.default for k, v in inspect.signature(chirp).parameters.items()}


def _true_records(G, x_c: np.ndarray, delay_s: float, rng) -> np.ndarray:
    """x_m of the true rig: the D/A-held command, delayed, through ``G`` on the fine grid."""
    S = control.ss(G)
    shift = int(round(delay_s * FS * SUBSTEPS))
    if abs(shift - delay_s * FS * SUBSTEPS) > 1e-9:
        raise ValueError(f"{delay_s} s is not a whole number of the integrator's steps")
    u = np.zeros(x_c.size * SUBSTEPS)
    u[shift:] = np.repeat(x_c, SUBSTEPS)[:u.size - shift]
    t = np.arange(u.size) / (FS * SUBSTEPS)
    _, y, _ = scipy.signal.lsim((S.A, S.B, S.C, S.D), u, t, interp=False)
    return y[::SUBSTEPS] + NOISE * rng.standard_normal(x_c.size)


def _simulated_limit(true, K, step: float):
    """Largest grid value (``SWEEP`` start + k ``step``) whose ring-down decays, by bisection
    (monotone verdicts assumed, as the prediction finds them); ``None`` if the first is unstable."""
    grid = np.arange(SWEEP[0], SWEEP[1] + step / 2, step)
    t = np.arange(int(2 * KICK[2] * FS)) / FS
    a, f, dur = KICK
    kick = GroundMotion(t, a * np.sin(2 * np.pi * f * t) * (t < dur), "kick")
    stable = lambda i: ring_down(Partition.table_7_1(float(grid[i])), true, K, kick,  # noqa: E731
                                 tail_s=TAIL_S, backend="tick")[0]
    if not stable(0):
        return None, float(grid[0])
    if stable(grid.size - 1):
        return float(grid[-1]), None
    lo, hi = 0, grid.size - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return float(grid[lo]), float(grid[hi])


def _chirp_e_t(true, K):
    """``(E_T %, the run or None, diverged at s or None)`` of the seed's chirp on the true plant."""
    t, x_d = chirp(fs=FS)
    try:
        r = simulate_tracking(true, K, t, x_d, backend="tick")
    except SimulationDiverged as e:
        return None, None, e.t
    return r.e_t, r, None


def run(out_dir: Path, quick: bool = False) -> dict:
    """Run the workflow and write ``out_dir/workflow/``; returns the numbers."""
    out = Path(out_dir) / "workflow"
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(2026)
    G_true = load_system(EXAMPLES / "frame_eq6_17.toml")
    true = Model(G_true, input_delay=HIDDEN_DELAY_S)

    rms, bandc, dur = COMMISSIONING
    x_c = band_limited_noise(FS, dur / 2 if quick else dur, bandc, rms, seed=int(rng.integers(1 << 30)))
    rec = Record("<commissioning test>", np.arange(x_c.size) / FS,
                 {"x_c": x_c, "x_m": _true_records(G_true, x_c, 0.0, rng)}, FS)
    fit = fit_frf(frf_from_records([rec]), POLES, ZEROS, band_hz=FIT_BAND, hold_fs=FS)
    identified = Model(fit.G)
    true_hz = np.sort(np.abs(G_true.poles())) / (2 * np.pi)
    fit_hz = np.sort(np.abs(fit.G.poles())) / (2 * np.pi)

    day = []
    for a in TEST_DAY_RMS:
        x = band_limited_noise(FS, 3.0 if quick else 4.0, TEST_DAY_BAND, a, seed=int(rng.integers(1 << 30)))
        day.append(Measured(x, _true_records(G_true, x, HIDDEN_DELAY_S, rng), FS, f"white noise {a:g} in RMS"))
    d = diagnose(identified, day)
    fixed = d.model

    step = 2 * SWEEP[2] if quick else SWEEP[2] / 2
    sweep = np.arange(SWEEP[0], SWEEP[1] + 1e-9, 2 * SWEEP[2] if quick else SWEEP[2])
    designs, numbers = {"identified (nominal) model": identified, "diagnosed (fixed) model": fixed}, {}
    for name, model in designs.items():
        K = loopshape(model).discrete
        pred = stability_sweep(true, K, sweep, Partition.table_7_1)
        sim = _simulated_limit(true, K, step)
        e_t, run_, div = _chirp_e_t(true, K)
        numbers[name] = {"K": K, "sweep": pred, "simulated": sim, "e_t": e_t, "run": run_, "diverged_at": div}

    rows = [("commissioning fit: pole magnitudes (Hz), identified / true",
             "eq. (6.17)", " / ".join(f"{a:.2f}" for a in fit_hz[::2]) + " vs "
             + " / ".join(f"{a:.2f}" for a in true_hz[::2]),
             f"{POLES} poles over {FIT_BAND[0]:g}-{FIT_BAND[1]:g} Hz, hold divided out; max phase error "
             f"{fit.max_phase_error_deg:.2f} deg"),
            ("diagnosis: effect named", f"time_delay (hidden {1e3 * HIDDEN_DELAY_S:g} ms)", d.effect,
             f"held-out evidence over {len(d.ranking)} candidates; noise floor estimated "
             f"{d.noise_rms:.2e} in (true {NOISE:g})")]
    if d.effect == "time_delay":
        lo, hi = d.effects[0][CI]["tau_s"]
        rows.append((f"diagnosis: fitted delay (ms), {CI[2:]}% CI", f"{1e3 * HIDDEN_DELAY_S:g} (hidden)",
                     f"{1e3 * d.parameters['tau_s']:.4f} [{1e3 * lo:.4f}, {1e3 * hi:.4f}]", ""))
    rows.append(("diagnosis: gap before / after, held-out (%)", "after: the noise floor",
                 f"{d.gap_before:.2f} / {d.gap_after:.3f}", ""))

    def limit_text(r):
        pred = r["sweep"]
        return "unstable at the sweep's first value" if pred.limit is None else f"{pred.limit:.2f} Hz"

    def sim_text(r):
        lo, hi = r["simulated"]
        if lo is None:
            return f"grows at {hi:g} Hz (the grid's first value)"
        return f"decays at {lo:g} Hz" + (f", grows at {hi:g} Hz" if hi is not None else " (the grid's end)")

    expected = stability_sweep(identified, numbers["identified (nominal) model"]["K"], sweep, Partition.table_7_1)
    rows.append(("what the lab expected: the nominal design's predicted limit on the identified model", "",
                 limit_text({"sweep": expected}), "the plant without the delay"))
    for name, r in numbers.items():
        rows.append((f"design on the {name}: predicted Table 7.1 limit on the true plant", "",
                     limit_text(r), f"sampled sweep {sweep[0]:g}-{sweep[-1]:g} Hz, refined by bisection"))
        rows.append((f"design on the {name}: simulated (ring-down) on the true plant", "", sim_text(r),
                     f"grid step {step:g} Hz, tick back end, {TAIL_S:g} s of free vibration"))
        rows.append((f"design on the {name}: chirp E_T on the true plant (%)", "",
                     f"{r['e_t']:.2f}" if r["e_t"] is not None
                     else f"diverges (stopped at t = {r['diverged_at']:.2f} s)",
                     f"the seed's chirp, {CHIRP['amplitude']:g} in {CHIRP['f0']:g}-{CHIRP['f1']:g} Hz over "
                     f"{CHIRP['duration']:g} s (eq. (6.15))"))
    fig = _figure(identified, fixed, day, true, numbers)
    figs = [save_figure(fig, out / "workflow.png")]
    report = out / "README.md"
    pred_ok = {n: r["sweep"].limit for n, r in numbers.items()}
    write_page(report, f"The closed workflow: a hidden {1e3 * HIDDEN_DELAY_S:g} ms delay found, fixed and designed for",
               "python -m studies workflow" + (" --quick" if quick else ""), rows, figs,
               notes=["The records come from scipy.signal.lsim on a fine grid with the held command delayed, not "
                      "from the toolbox's own discretization; the diagnosis sees only them and the identified model.",
                      "The identified model is what the lab had before the delay appeared (its commissioning test); "
                      "both controllers are run on the true plant, eq. (6.17) with the delay.",
                      "Predicted and simulated limits agree when the simulated transition brackets the predicted "
                      "limit within one grid step."])
    return {"report": str(report), "fit_pole_hz": fit_hz.tolist(), "effect": d.effect,
            "parameters": d.parameters, "ci95": d.effects[0].get(CI) if d.effects else None,
            "gap": (d.gap_before, d.gap_after), "predicted_limit_hz": pred_ok, "expected_limit_hz": expected.limit,
            "simulated": {n: r["simulated"] for n, r in numbers.items()},
            "e_t": {n: r["e_t"] for n, r in numbers.items()},
            "diverged_at": {n: r["diverged_at"] for n, r in numbers.items()}, "step_hz": step}


def _figure(identified, fixed, day, true, numbers):
    """FRF phase of the test-day record against both models; the predicted spectral radius of
    both designs on the true plant; their chirp tracking error on it."""
    plt = pyplot()
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(16, 4.2))
    m = day[-1]
    rec = Record(m.label, np.arange(m.x_c.size) / FS, {"x_c": m.x_c, "x_m": m.x_m}, FS)
    frf = frf_from_records([rec]).band(*TEST_DAY_BAND)
    f = frf.f_hz
    sT = 2j * np.pi * f / FS
    H = frf.H[0, 0] / ((1 - np.exp(-sT)) / sT)          # the hold divided out, as the fit does
    ok = frf.coherence[0, 0] > 0.5
    a1.plot(f[ok], np.degrees(np.unwrap(np.angle(H[ok]))), ".", ms=3, label="test-day record (hold divided out)")
    for label, model in (("identified model", identified), ("diagnosed model", fixed), ("true rig", true)):
        a1.plot(f, np.degrees(np.unwrap(np.angle(model.frequency_response(f)[0, 0]))), label=label)
    a1.set(xlabel="frequency (Hz)", ylabel="phase of x_m / x_c (deg)", title="what the diagnosis saw")
    for name, r in numbers.items():
        s = r["sweep"]
        a2.plot(s.values, s.measure, "o-", ms=3, label=f"design on the {name}")
        lo, hi = r["simulated"]
        if lo is not None:
            a2.axvline(lo, ls=":", color=a2.lines[-1].get_color())
    a2.axhline(1.0, color="k", lw=0.8)
    a2.set(xlabel="Table 7.1 reference frequency (Hz)", ylabel="spectral radius (sampled loop)",
           title="prediction on the true plant (dotted: last simulated decay)")
    for name, r in numbers.items():
        if r["run"] is not None:
            a3.plot(r["run"].t, r["run"].x_m - r["run"].x_d, lw=0.8, label=f"design on the {name}")
        else:
            a3.plot([], [], label=f"design on the {name}: diverges at {r['diverged_at']:.2f} s")
    a3.set(xlabel="time (s)", ylabel="x_m - x_d (in)", title="chirp on the true plant")
    for a in (a1, a2, a3):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    return fig
