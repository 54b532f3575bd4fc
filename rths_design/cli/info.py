"""``rths-design info MODEL``: order, poles, stability, DC gain, equivalent delay."""

from __future__ import annotations

import numpy as np

from ..io import read_system_file, write_json
from ..lti import equivalent_delay, modal_summary
from ._common import band, fmt


def add_arguments(p) -> None:
    p.add_argument("model", metavar="MODEL", help="system file (.toml, .json, .mat)")
    p.add_argument("--band", default="1:10", metavar="LO:HI",
                   help="band (Hz) for the equivalent delay (default 1:10)")
    p.add_argument("--json", metavar="OUT.json", help="also write the summary as JSON")


def run(args) -> int:
    lo_hi = band(args.band)
    f = read_system_file(args.model)
    has_plant = f.plant is not None or f.actuator is not None
    model = f.model if has_plant else None
    G = model.linear_plant() if has_plant else f.target
    summ = modal_summary(G)
    what = "physical actuator model (eq. (4.6))" if f.actuator else ("plant" if f.plant is not None
                                                                   else "target loop shape")
    lines = [f"{args.model}: {what}, {G.noutputs} output(s) x {G.ninputs} input(s), order {summ.order}, "
             f"{'stable' if summ.stable else 'UNSTABLE'}"]
    if f.description:
        lines.append(f"  {f.description}")
    record = {"file": str(args.model), "outputs": list(G.output_labels), "inputs": list(G.input_labels)}
    if model is not None:
        lines += [f"  {line}" for line in model.describe()]
        record["input_delay_s"] = [float(x) for x in model.delays]
        record["effects"] = {k: list(v) for k, v in model.effects.items()}
        record["nonlinear"] = list(model.nonlinear)
    lines.append("  poles (rad/s)                     f_n (Hz)   damping")
    for p, fn, z in zip(summ.poles, summ.natural_frequencies_hz, summ.damping_ratios):
        if p.imag < 0:
            continue
        txt = f"{p.real:.6g} {'+/-' if p.imag > 0 else '   '} {abs(p.imag):.6g}j" if p.imag else f"{p.real:.6g}"
        lines.append(f"  {txt:<32}  {fn:8.4g}   {z:7.4f}")
    record.update({"order": summ.order, "stable": summ.stable,
                   "poles": [[float(p.real), float(p.imag)] for p in summ.poles],
                   "natural_frequencies_hz": [_finite(x) for x in summ.natural_frequencies_hz],
                   "damping_ratios": [_finite(x) for x in summ.damping_ratios],
                   "dc_gain": [[float(x) if np.isfinite(x) else None for x in row] for row in summ.dc_gain],
                   "delay_band_hz": list(lo_hi)})
    lines.append("  DC gain: " + "; ".join(" ".join(fmt(x) if np.isfinite(x) else "infinite" for x in row)
                                           for row in summ.dc_gain)
                 + ("" if np.all(np.isfinite(summ.dc_gain)) else " (a pole at s = 0: no finite DC gain)"))
    if G.ninputs == 1 and G.noutputs == 1:
        tau = model.equivalent_delay(lo_hi) if model is not None else equivalent_delay(G, lo_hi)
        finite = bool(np.isfinite(tau))
        record["equivalent_delay_s"] = float(tau) if finite else None     # null: undefined
        lines.append(f"  equivalent delay over {lo_hi[0]:g}-{lo_hi[1]:g} Hz: "
                     + (f"{tau * 1e3:.3g} ms" if finite else "undefined (no finite phase slope: a pole at "
                        "s = 0 or a zero DC gain)"))
    if f.actuator is not None:
        a = f.actuator
        lines.append(f"  total flow-pressure coefficient Kc + Cl = {fmt(a.Kc_total)} in^3/s/psi")
    if f.target is not None and has_plant:
        lines.append(f"  target loop shape: {f.target.noutputs} x {f.target.ninputs}")
    if args.json:                   # written first: a refusal leaves no half-done output
        write_json(args.json, record)
    print("\n".join(lines))
    return 0


def _finite(x):
    """``x`` as a float, or None (JSON null) where it is not finite (a pole at s = 0 has no damping)."""
    return float(x) if np.isfinite(x) else None
