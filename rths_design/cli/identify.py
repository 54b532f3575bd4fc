"""``rths-design identify DATA.csv ... --poles N``: an FRF and a rational fit of the plant."""

from __future__ import annotations

import numpy as np

from ..exceptions import InputError
from ..identify import fit_frf, frf_from_records
from ..io import save_system
from ..plotting import figure_format, identify_figure
from ._common import add_record_arguments, band, finish, read_records

#: Fewest rows an FRF takes: 8 Welch segments of the shortest segment (64 samples).
MIN_ROWS = 512


def add_arguments(p) -> None:
    p.add_argument("data", nargs="+", metavar="DATA.csv",
                   help="record(s) of interfaces.md section 3; MIMO: one record per excited actuator")
    p.add_argument("--poles", type=int, required=True, metavar="N")
    p.add_argument("--zeros", type=int, default=0, metavar="M")
    p.add_argument("--band", metavar="LO:HI", help="fit band in Hz (default: the whole FRF)")
    p.add_argument("--delay", type=float, default=0.0, metavar="MAX_MS",
                   help="also fit an input delay up to MAX_MS milliseconds (SISO)")
    p.add_argument("--hold", choices=["zoh", "none"], default="zoh",
                   help="the commands' D/A hold at the record's rate, divided out before the fit (default zoh; "
                        "none: the command was not held at that rate)")
    p.add_argument("--common-denominator", action="store_true",
                   help="MIMO: one denominator for every entry (default: entry by entry)")
    p.add_argument("--nperseg", type=int, metavar="N", help="Welch segment length (default: N/8, power of 2)")
    p.add_argument("--out", metavar="PLANT.toml", help="write the fitted plant (default: print only)")
    p.add_argument("--plot", metavar="FIG.png", help="data vs fit: magnitude, phase, coherence")
    add_record_arguments(p)


def run(args) -> int:
    records = read_records(args, args.data, MIN_ROWS)
    n = records[0].actuators
    frf = frf_from_records(records, nperseg=args.nperseg)
    fit_band = band(args.band) if args.band else None
    if not 0 <= args.delay <= 1000:
        raise InputError(f"--delay must be 0-1000 ms, got {args.delay}")
    if args.delay and n > 1 and not args.common_denominator:
        raise InputError("--delay is fitted for SISO plants or with --common-denominator")
    fit = fit_frf(frf, args.poles, args.zeros, band_hz=fit_band, common_denominator=args.common_denominator,
                  delay_max_s=args.delay * 1e-3, hold_fs=records[0].fs if args.hold == "zoh" else None)
    G = fit.G
    lines = [f"{', '.join(args.data)}: {n} actuator(s), fs {records[0].fs:g} Hz, "
             f"{frf.averages} averages ({frf.estimator}), fit over {fit.f_hz[0]:.3g}-{fit.f_hz[-1]:.3g} Hz"
             + (f" (the FRF bins in --band, {frf.f_hz[0]:.3g} Hz apart)" if fit_band else "")
             + (", the D/A's hold divided out" if args.hold == "zoh" else ", no hold"),
             f"  {args.poles} poles, {args.zeros} zeros" + (f", input delay {fit.delay_s * 1e3:.3f} ms"
                                                         if args.delay else ""),
             f"  chi-square per degree of freedom {fit.chi2_dof:.3g}; max magnitude error "
             f"{100 * fit.max_magnitude_error:.2f}%, max phase error {fit.max_phase_error_deg:.2f} deg"]
    for p in sorted(G.poles(), key=abs):
        if p.imag >= 0:
            lines.append(f"  pole {p.real:.6g}{p.imag:+.6g}j rad/s ("
                         + (f"{abs(p) / (2 * np.pi):.4g} Hz, damping {-p.real / abs(p):.4f})" if abs(p) > 0
                            else "at s = 0: an integrator)"))
    figure = None
    if args.plot:
        figure_format(args.plot)
        figure = identify_figure(frf, fit)
    if args.out:
        desc = f"identified from {', '.join(args.data)}: {args.poles} poles, {args.zeros} zeros" \
            + (f", input delay {fit.delay_s * 1e3:.3f} ms" if args.delay else "") \
            + (" (the D/A's hold divided out: stages put it back)" if args.hold == "zoh" else " (no hold)")
        save_system(args.out, G, description=desc, source="rths-design identify",
                    units="x_c, x_m in the records' units (after --units)",
                    input_delay=_written_delay(fit.delay_s) if args.delay else None)
        lines.append(f"  wrote {args.out}")
    return finish(lines, [(figure, args.plot)])


def _written_delay(tau_s: float) -> float | None:
    """The fitted delay as written: to 0.1 microsecond (1e-4 of a tick at 1024 Hz, 0.002 deg at 50 Hz),
    and no ``input_delay`` at all when that rounds to zero."""
    tau = round(float(tau_s), 7)
    return tau if tau > 0 else None
