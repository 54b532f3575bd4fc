"""Seed Ch. 9 (Secs. 9.1-9.2): the MR damper, its Bouc-Wen model and its actuator plants.

Regenerates the Bouc-Wen identification (Table 9.1, Fig. 9.3) from
constant-voltage tests simulated with the seed's parameters (the lab's records
are not in the seed), the displacement transfer functions and the H-infinity
design on ``G_off`` checked on ``G_on`` (eq. 9.5, Fig. 9.4), and the tracking
errors against the damper voltage (Table 9.2). The three-phase validation and
the vibration mitigation (Tables 9.3-9.5) are in the ``ch7_simulation`` study.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import control
import numpy as np

from rths_design.identify import fit_bouc_wen, sine_tests
from rths_design.io import load_system
from rths_design.lti import dlsim, equivalent_delay, frequency_response, tracking_loop, tracking_response
from rths_design.plants import TABLE_9_1
from rths_design.plants.mr_damper import simulate_damper
from rths_design.plotting import pyplot
from rths_design.signals import chirp

plt = pyplot()
from rths_design.synthesis import loopshape, zoh

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TABLE_9_2 = {"PID": (51.79, 53.69, 61.81, 64.63), "H-inf": (4.64, 4.89, 7.54, 9.74)}
FITTED = ("alpha_a", "alpha_b", "c0a", "c0b", "c1a", "c1b", "k0", "gamma", "beta", "eta")
#: eq. 9.5: the voltages (V) of the two identified plants, G_off and G_on.
V_OFF, V_ON = 0.0, 3.0
#: The Bouc-Wen fit starts this far (relative, uniform) from Table 9.1.
START_OFF = 0.25
#: eq. 9.5 rows: the equivalent-delay band (Hz) and the frequency (Hz) of the closed-loop value.
DELAY_BAND_HZ, AT_HZ = (1.0, 10.0), 10.0
#: Table 9.2's voltages (V).
TABLE_9_2_VOLTS = (0.0, 1.0, 2.0, 3.0)


def plant_at(G_off, G_on, volts: float) -> control.TransferFunction:
    """The actuator plant at an intermediate voltage: coefficients interpolated linearly in
    ``volts / 3`` between eq. 9.5's ``G_off`` (0 V) and ``G_on`` (3 V). **Decision**: the seed
    identifies only the two ends and expects the plant in between ("likely to fall into the
    bounds between on and off states", Sec. 9.1)."""
    a = (volts - V_OFF) / (V_ON - V_OFF)
    num = (1 - a) * np.asarray(G_off.num[0][0], float) + a * np.asarray(G_on.num[0][0], float)
    den = (1 - a) * np.asarray(G_off.den[0][0], float) + a * np.asarray(G_on.den[0][0], float)
    return control.tf(num, den)


def _e_t(G, K, x_d) -> float:
    L = tracking_loop(zoh(G, 1.0 / K.dt), K)
    y = dlsim(L.A, L.B, L.C, L.D, x_d[None, :])[0]
    return float(100 * np.sqrt(np.mean((y - x_d) ** 2) / np.mean(x_d ** 2)))


def run(out_dir: Path, quick: bool = False) -> dict:
    """Compute the figures and write ``out_dir/ch9_mr_damper/``; returns the numbers."""
    out = Path(out_dir) / "ch9_mr_damper"
    out.mkdir(parents=True, exist_ok=True)
    rows, figs = [], []

    # Table 9.1 / Fig. 9.3: 2.5 Hz, 0.2 in sinusoidal tests at 0-3 V, 0.5% force noise, fit from 25% off
    rng = np.random.default_rng(0)
    tests = sine_tests(TABLE_9_1, rng)
    start = TABLE_9_1.from_array(TABLE_9_1.as_array() * (1 + START_OFF * rng.uniform(-1, 1, 14)))
    start = start.with_(n=2.0, x0=0.0, A=TABLE_9_1.A)
    fit = fit_bouc_wen(tests, start, max_nfev=80 if quick else 200)
    worst = max(abs(getattr(fit.params, k) / getattr(TABLE_9_1, k) - 1) for k in FITTED if getattr(TABLE_9_1, k))
    noise = inspect.signature(sine_tests).parameters["noise"].default
    rows.append(("Table 9.1: largest relative error of the fitted parameters",
                 "Table 9.1 (lab fit)", f"{100 * worst:.2f}%",
                 f"start {100 * START_OFF:g}% off; A, n, x0 held; {', '.join(FITTED)}"))
    rows.append((f"Table 9.1: force NRMSE at {' / '.join(f'{t.volts:g}' for t in tests)} V (%)",
                 "good comparison (Fig. 9.3)",
                 " / ".join(f"{100 * e:.2f}" for e in fit.nrmse), f"{100 * noise:g}% force noise"))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for k, test in enumerate(tests):
        Fm = simulate_damper(fit.params, test.t, test.x, test.xd, test.volts)
        a1.plot(test.x, test.force, ".", ms=2, color=f"C{k}", alpha=0.4)
        a1.plot(test.x, Fm, "-", color=f"C{k}", label=f"{test.volts:g} V")
        a2.plot(test.xd, test.force, ".", ms=2, color=f"C{k}", alpha=0.4)
        a2.plot(test.xd, Fm, "-", color=f"C{k}")
    a1.set_xlabel("displacement (in)")
    a2.set_xlabel("velocity (in/s)")
    for a in (a1, a2):
        a.set_ylabel("damper force (lbf)")
        a.grid(True, alpha=0.3)
    a1.legend(fontsize=8)
    fig.suptitle("Seed Fig. 9.3: Bouc-Wen model (lines, fitted) vs data (dots; simulated tests)")
    figs.append(save_figure(fig, out / "fig9_3_bouc_wen.png"))

    # eq. 9.5 and Fig. 9.4: G_off design, checked on G_on
    G_off = load_system(EXAMPLES / "mr_damper_off_eq9_5.toml")
    G_on = load_system(EXAMPLES / "mr_damper_on_eq9_5.toml")
    d = loopshape(G_off)
    K = d.discrete
    f = np.logspace(-1, 2, 120 if quick else 400)
    fig, (m_ax, p_ax) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name, G, c in ((f"G_off ({V_OFF:g} V)", G_off, "C0"), (f"G_on ({V_ON:g} V)", G_on, "C1")):
        H = frequency_response(G, f)[0, 0]
        T = tracking_response(G, K, f)[0, 0]
        m_ax.loglog(f, np.abs(H), color=c, ls=":", label=f"plant {name}")
        m_ax.loglog(f, np.abs(T), color=c, label=f"H-inf (G_off design) on {name}")
        p_ax.semilogx(f, np.degrees(np.unwrap(np.angle(H))), color=c, ls=":")
        p_ax.semilogx(f, np.degrees(np.unwrap(np.angle(T))), color=c)
    m_ax.set_ylabel("magnitude (in/in)")
    p_ax.set_ylabel("phase (deg)")
    p_ax.set_xlabel("frequency (Hz)")
    for a in (m_ax, p_ax):
        a.grid(True, which="both", alpha=0.3)
    m_ax.legend(fontsize=8)
    m_ax.set_title("Seed Fig. 9.4: displacement transfer functions with the MR damper specimen")
    figs.append(save_figure(fig, out / "fig9_4_transfer.png"))
    for name, G in (("G_off", G_off), ("G_on", G_on)):
        T10 = tracking_response(G, K, [AT_HZ])[0, 0, 0]
        rows.append((f"eq. 9.5 {name}: equivalent delay {DELAY_BAND_HZ[0]:g}-{DELAY_BAND_HZ[1]:g} Hz (ms); "
                     f"H-inf closed loop at {AT_HZ:g} Hz",
                     "off: excellent; on: improved (Fig. 9.4)",
                     f"{1e3 * equivalent_delay(G, DELAY_BAND_HZ):.2f}; {abs(T10):.3f} / "
                     f"{np.degrees(np.angle(T10)):.2f} deg", "magnitude / phase, sampled"))

    # Table 9.2: E_T against the voltage, PID only and H-inf (G_off design)
    _, x_d = chirp(duration=10.0 if quick else 20.0)
    none = control.ss([], [], [], [[1.0, 0.0]], K.dt)
    e = {"PID": [], "H-inf": []}
    for v in TABLE_9_2_VOLTS:
        G = plant_at(G_off, G_on, v)
        e["PID"].append(_e_t(G, none, x_d))
        e["H-inf"].append(_e_t(G, K, x_d))
    between = [v for v in TABLE_9_2_VOLTS if v not in (V_OFF, V_ON)]
    for name in ("PID", "H-inf"):
        rows.append((f"Table 9.2 E_T at {' / '.join(f'{v:g}' for v in TABLE_9_2_VOLTS)} V, {name} (%)",
                     " / ".join(f"{x:g}" for x in TABLE_9_2[name]) + " (lab)",
                     " / ".join(f"{x:.2f}" for x in e[name]),
                     f"{' and '.join(f'{v:g}' for v in between)} V: plants interpolated (plant_at)"))
    rows.append(("Table 9.6 (nonlinear beams, Phases I-II)", "3.1-4.3% E_RTHS", "not reproduced",
                 "the beams are in the numerical model (RT-Frame2D); our numerical substructure is linear"))
    report = out / "README.md"
    write_page(report, "Seed Ch. 9: the MR damper, its model and its plants",
               "python -m studies ch9_mr_damper" + (" --quick" if quick else ""), rows, figs,
               notes=["Units: lbf, in, s, V.",
                      "The lab's Bouc-Wen records are not in the seed: the tests are simulated with Table 9.1 "
                      f"and the fit must recover it from a start {100 * START_OFF:g}% off (a check of the "
                      "identification, not of the lab's damper).",
                      "Table 9.2: the lab's H-inf errors include sensor noise and the damper force's effect "
                      f"on the plant at {min(between):g}-{max(between):g} V, which the interpolated plants only "
                      "approximate; the PID-only "
                      "errors are the plants' own lags.",
                      "Tables 9.3-9.5 (three-phase validation, vibration mitigation, robustness) are in "
                      "ch7_simulation."])
    return {"report": str(report), "bouc_wen_worst_rel": worst, "bouc_wen_nrmse": fit.nrmse.tolist(),
            "e_t": e}
