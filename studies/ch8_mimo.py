"""Seed Ch. 8: the two-floor frame with two coupled actuators.

Regenerates the tracking errors of Table 8.1 (H-infinity against the inner PID
loop alone), the plant and closed-loop transfer matrices (Figs. 8.2, 8.4), the
controller's poles (Fig. 8.3), the ERA identification of the frame and the
stiffness updating of eq. 8.6 (Table 8.2, Sec. 8.2), and the RTHS transfer
functions of configurations 1 and 3 (Figs. 8.10, 8.11). Table 8.4's modes and
the stability limits are in the ``ch7_prediction`` study; Tables 8.5 and 8.6
(time domain) in ``ch7_simulation``.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import control
import numpy as np
import scipy.linalg

from rths_design.identify import condense_static, era, mac, modal_frequencies, update_stiffness
from rths_design.io import load_system
from rths_design.lti import dlsim, frequency_response, tracking_loop, tracking_response
from rths_design.plotting import pyplot
from rths_design.signals import chirp

plt = pyplot()
from rths_design.rths import Partition, sampled_response
from rths_design.rths.continuous import reference_response
from rths_design.rths.partition import EQ_8_9_LB_PER_IN, rayleigh
from rths_design.synthesis import loopshape, zoh

from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TABLE_8_1 = {"H-inf": (7.41, 5.99), "PID": (45.9, 49.43)}
TABLE_8_2_IMPULSE = (24.68, 129.03)
#: Upper ends (Hz) of the tracking band and of the coupling band of the closed-loop row.
BAND_HZ, COUPLING_HZ = 10.0, 20.0
#: The simulated hammer test: frame masses (lb-s^2/in), sensor noise (fraction of the response's
#: standard deviation) and the start of the stiffness updating (factor on eq. 8.9).
FRAME_MASS, NOISE_FRACTION, START_FACTOR = (0.18, 0.16), 0.002, 1.2
#: eq. (8.8): the quasi-static test's story stiffnesses K1, K2 (kip/in).
QUASI_STATIC_KIP_IN = (10.64, 4.75)


def _tracking_errors(G, K, x_d) -> np.ndarray:
    """E_T (eq. 6.15, %) per floor with the same chirp commanded to both floors at once."""
    L = tracking_loop(zoh(G, 1.0 / K.dt), K)
    m = G.ninputs
    y = dlsim(L.A, L.B @ np.ones((m, 1)), L.C, L.D @ np.ones((m, 1)), x_d[None, :])
    return 100 * np.sqrt(np.mean((y - x_d) ** 2, axis=1) / np.mean(x_d ** 2))


def run(out_dir: Path, quick: bool = False) -> dict:
    """Compute the figures and write ``out_dir/ch8_mimo/``; returns the numbers."""
    out = Path(out_dir) / "ch8_mimo"
    out.mkdir(parents=True, exist_ok=True)
    G2 = load_system(EXAMPLES / "two_floor_eq8_4.toml")
    d = loopshape(G2, load_system(EXAMPLES / "target_eq8_5.toml", "target"))
    K2 = d.discrete
    none = control.ss([], [], [], np.hstack([np.eye(2), np.zeros((2, 2))]), K2.dt)   # x_c = x_d: PID only
    _, xd = chirp(duration=10.0 if quick else 20.0)
    e_h, e_p = _tracking_errors(G2, K2, xd), _tracking_errors(G2, none, xd)
    ch = inspect.signature(chirp).parameters
    chirp_note = (f"chirp {ch['amplitude'].default:g} in, {ch['f0'].default:g}-{ch['f1'].default:g} Hz on both "
                  "floors; no sensor noise")
    rows = [(f"Table 8.1 E_T floor 1 / 2, {name} (%)", f"{TABLE_8_1[name][0]} / {TABLE_8_1[name][1]} (lab)",
             f"{e[0]:.2f} / {e[1]:.2f}", chirp_note)
            for name, e in (("H-inf", e_h), ("PID", e_p))]

    # Figs. 8.2 and 8.4: the plant and the sampled closed loop, entry by entry
    f = np.logspace(-1, 2, 120 if quick else 400)
    Gf = frequency_response(G2, f)
    Tf = tracking_response(G2, K2, f)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for i in range(2):
        for j in range(2):
            ax = axes[i, j]
            ax.loglog(f, np.abs(Gf[i, j]), label="plant G (eq. 8.4)")
            ax.loglog(f, np.abs(Tf[i, j]), label="H-inf closed loop x_m / x_d (sampled)")
            ax.set_title(f"x_m{i + 1} / x_c{j + 1}")
            ax.set_ylabel("magnitude (in/in)")
            ax.grid(True, which="both", alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("frequency (Hz)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Seed Figs. 8.2 and 8.4: two-floor plant and H-inf closed loop")
    figs = [save_figure(fig, out / "fig8_2_8_4_transfer_matrix.png")]
    band = f <= BAND_HZ
    coupling = float(np.max(np.abs(Tf[[0, 1], [1, 0]][:, f <= COUPLING_HZ])))
    diag = np.abs(Tf[[0, 1], [0, 1]][:, band])
    rows.append((f"closed loop |T11|, |T22| over {f[0]:g}-{BAND_HZ:g} Hz / max |T12|, |T21| to {COUPLING_HZ:g} Hz",
                 "near 1 / near 0 (Fig. 8.4)", f"{diag.min():.3f}-{diag.max():.3f} / {coupling:.1e}", "sampled"))

    # Fig. 8.3: the controller's poles (continuous H, before Tustin)
    ph = d.H.poles()
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(ph.real, ph.imag, "x", label=f"poles of H ({ph.size})")
    try:
        zh = control.zeros(d.H)
        zh = zh[np.isfinite(zh)]
        ax.plot(zh.real, zh.imag, "o", mfc="none", label=f"transmission zeros ({zh.size})")
    except Exception:  # noqa: BLE001 - zeros of a MIMO realization are optional in this figure
        zh = np.array([])
    ax.set_xscale("symlog")
    ax.set_yscale("symlog")
    ax.set_xlabel("real part (rad/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    ax.set_title("Seed Fig. 8.3: pole-zero map of the H-inf controller H = W K_inf")
    ax.grid(True, alpha=0.3)
    ax.legend()
    figs.append(save_figure(fig, out / "fig8_3_controller_poles.png"))
    rows.append(("H-inf controller: states / slowest pole (Hz) / all poles stable", "31 states (Fig. 8.3)",
                 f"{d.order} / {np.min(np.abs(ph)) / (2 * np.pi):.3g} / {bool(np.all(ph.real < 0))}",
                 f"H {d.H.nstates} + Fs {d.Fs.nstates}"))

    # Sec. 8.2: a simulated hammer test of the frame, ERA, and stiffness updating (eq. 8.6)
    K = np.asarray(EQ_8_9_LB_PER_IN)
    M = np.diag(FRAME_MASS)
    C = rayleigh(M, K, (0.01, 0.01))
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    dt = 1 / 2048
    Ad = scipy.linalg.expm(A * dt)
    z = np.concatenate([np.zeros(2), np.linalg.solve(M, [0.0, 1.0])])      # unit impulse at the top floor
    Y = np.empty((800, 2))
    for k in range(800):
        Y[k] = z[:2]
        z = Ad @ z
    rng = np.random.default_rng(0)
    Y = Y + NOISE_FRACTION * np.std(Y) * rng.standard_normal(Y.shape)
    r = era(Y, dt, order=4)
    f_true, V = modal_frequencies(M, K)
    shapes = r.shapes / np.max(np.abs(r.shapes), axis=0)
    rows.append(("Table 8.2 impulse test: f1 / f2 (Hz)", f"{TABLE_8_2_IMPULSE[0]} / {TABLE_8_2_IMPULSE[1]} (lab)",
                 f"{r.frequencies_hz[0]:.2f} / {r.frequencies_hz[1]:.2f}",
                 f"ERA on a simulated top-floor impulse, eq. 8.9 frame, {100 * NOISE_FRACTION:g}% noise"))
    rows.append(("Table 8.2 mode shapes (floor 1, floor 2), first / second mode", "(0.42, 1) / (1, -0.94) (lab)",
                 f"({shapes[0, 0]:.2f}, {shapes[1, 0]:.2f}) / ({shapes[0, 1]:.2f}, {shapes[1, 1]:.2f})",
                 f"MAC against the model {min(mac(r.shapes[:, i], V[:, i]) for i in range(2)):.4f}"))
    Ku, obj = update_stiffness(M, r.frequencies_hz, r.shapes, START_FACTOR * K)
    rows.append(("eq. 8.6: stiffness updated from the ERA modes (lb/in) vs eq. 8.9",
                 f"{K[0, 0]:g}, {K[0, 1]:g}, {K[1, 1]:g}", f"{Ku[0, 0]:.1f}, {Ku[0, 1]:.1f}, {Ku[1, 1]:.1f}",
                 f"start {100 * (START_FACTOR - 1):.0f}% off; objective {obj:.1e}"))
    Kc = 1e3 * condense_static(*QUASI_STATIC_KIP_IN)                      # kip/in -> lb/in
    rows.append(("eq. 8.8: condensed stiffness from the quasi-static test (lb/in)",
                 f"{K[0, 0]:g}, {K[0, 1]:g}, {K[1, 1]:g} (eq. 8.9)",
                 f"{Kc[0, 0]:.1f}, {Kc[0, 1]:.1f}, {Kc[1, 1]:.1f}",
                 f"K1 {QUASI_STATIC_KIP_IN[0]:g}, K2 {QUASI_STATIC_KIP_IN[1]:g} kip/in"))

    # Figs. 8.10 / 8.11: RTHS transfer functions, configurations 1 and 3
    fr = np.linspace(0.2, 25.0, 150 if quick else 600)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    peaks = {}
    for col, c in enumerate((1, 3)):
        p = Partition.table_8_3(c)
        ref = reference_response(p, fr)
        hyb = sampled_response(p, G2, K2, fr)
        for floor in range(2):
            ax = axes[floor, col]
            ax.semilogy(fr, np.abs(ref[floor]), label="reference")
            ax.semilogy(fr, np.abs(hyb[floor]), "--", label="RTHS (sampled, H-inf)")
            ax.set_title(f"Seed Fig. 8.{10 if c == 1 else 11}: config {c}, floor {floor + 1}")
            ax.set_ylabel("|x / a_g| (s^2)")
            ax.grid(True, which="both", alpha=0.3)
        f12 = p.frequencies_hz
        at = [int(np.argmin(np.abs(fr - fm))) for fm in f12]
        rel = [float(np.max(np.abs(hyb[:, k] - ref[:, k]) / np.abs(ref[:, k]))) for k in at]
        peaks[c] = (rel[0], rel[1], f12)
    for ax in axes[1]:
        ax.set_xlabel("frequency (Hz)")
    axes[0, 0].legend(fontsize=8)
    figs.append(save_figure(fig, out / "fig8_10_8_11_rths_transfer.png"))
    for c, (e1, e2, f12) in peaks.items():
        rows.append((f"config {c}: RTHS transfer-function error at the first / second mode "
                     f"({f12[0]:.2f} / {f12[1]:.2f} Hz)", "error magnified near the 2nd mode (Fig. 8.11)",
                     f"{e1:.3f} / {e2:.3f}", "|x_RTHS - x_ref| / |x_ref|, worse floor"))
    report = out / "README.md"
    write_page(report, "Seed Ch. 8: two coupled actuators on the two-floor frame",
               "python -m studies ch8_mimo" + (" --quick" if quick else ""), rows, figs,
               notes=["Units: in, lbf, s; masses lb-s^2/in; stiffness lb/in.",
                      "Table 8.1: the lab's H-inf error includes sensor noise and the identification error of "
                      "eq. 8.4, which the simulation of eq. 8.4 against itself does not have; the PID-only "
                      "error is the plant's own lag and is reproduced.",
                      f"Table 8.2: the frame model (eq. 8.9 with {' / '.join(f'{m:g}' for m in FRAME_MASS)} "
                      "lb-s^2/in) is the one the "
                      "partitions use; its ERA frequencies are compared with the lab's impulse test."])
    return {"report": str(report), "e_t_hinf": e_h.tolist(), "e_t_pid": e_p.tolist(), "coupling": coupling,
            "era_hz": r.frequencies_hz.tolist(), "true_hz": f_true.tolist(), "updated_K": Ku.tolist(),
            "rths_tf_error": {c: v[:2] for c, v in peaks.items()}}
