"""``rths-design design PLANT``: H-infinity loop shaping (or a Sec. 1.2 compensator), verified and exported.

``--optimize`` is the RTHS-aware robust design (:mod:`rths_design.cli.optimize`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..design import COMPENSATOR_METHODS, MIN_MARGIN, compensator_design, default_design, rths_problem, scenario_limits
from ..exceptions import InputError
from ..io import load_system, read_plant_file, read_uncertainty, save_controller
from ..plotting import design_figure, figure_format
from ..validation import check_plant_rate
from . import optimize
from ._common import add_operating_point, check_rates, cutoff, default_output, finish, finite, linear_model


def add_arguments(d) -> None:
    d.add_argument("plant", metavar="PLANT", help="plant file (.toml, .json, .mat); a [target] "
                                                  "table in it is used as the target loop")
    d.add_argument("--method", choices=["hinf", "inverse", "model-based", "none"], default="hinf")
    d.add_argument("--fs", type=float, default=1024.0, metavar="HZ", help="loop rate (default 1024)")
    g = d.add_mutually_exclusive_group()
    g.add_argument("--target", metavar="FILE", help="file whose [target] table is the target loop Gd")
    g.add_argument("--bandwidth", type=float, metavar="HZ",
                   help="bandwidth f_b of the seed's eq. (6.16) target (default: the rule's; the seed's 60.5 Hz)")
    d.add_argument("--filter-cutoff", type=cutoff, default=argparse.SUPPRESS, metavar="HZ",
                   help="Butterworth feedback filter cutoff, or 'none' (default: the rule's; the seed's 50)")
    d.add_argument("--seed-settings", action="store_true",
                   help="the seed's settings as they are (eq. (6.16), 50 Hz filter): no plant-aware rule, the "
                        "margin floor reported but not enforced")
    d.add_argument("--filter-order", type=int, default=2, metavar="N", help="filter order (default 2)")
    d.add_argument("--rolloff", type=float, metavar="HZ", help="pre-compensator roll-off (default min(400, 0.4 fs))")
    gg = d.add_mutually_exclusive_group()
    gg.add_argument("--gamma", type=float, metavar="G", help="H-infinity tolerance (> gamma_min)")
    gg.add_argument("--gamma-factor", type=float, default=1.1, metavar="F", help="gamma = F gamma_min (default 1.1)")
    d.add_argument("--order", type=int, metavar="N", help="reduce H to N states (balanced truncation)")
    d.add_argument("--unit-dc-gain", action="store_true",
                   help="scale the reference so that x_m/x_d = 1 at DC (the seed's loop: 0.971)")
    d.add_argument("--alpha", type=float, metavar="A",
                   help="inverse (samples, eq. (1.7)) or model-based (eq. (1.10)) compensator parameter")
    d.add_argument("--prewarp", type=float, metavar="HZ", help="Tustin prewarp frequency")
    d.add_argument("--out", metavar="CTRL.json", help="controller file, .json or .mat "
                                                       "(default PLANT-stem_controller.json here)")
    d.add_argument("--plot", metavar="FIG.png", help="draw seed Figs. 6.9/6.10 (8.4 for MIMO)")
    d.add_argument("--json", metavar="SUMMARY.json", help="write the design summary as JSON")
    d.add_argument("--partition", metavar="FILE", help="partition file (family and sweep): predict the "
                                                       "RTHS stability limit of the design")
    optimize.add_arguments(d)
    add_operating_point(d)


def _target(args, f, G):
    """The target loop and where it came from (docs/interfaces.md section 4a, in this order)."""
    if args.target:
        return load_system(args.target, "target"), f"[target] of {args.target}"
    if args.bandwidth is not None:
        return None, f"seed eq. (6.16) family at f_b = {args.bandwidth:g} Hz"
    if f.target is not None:
        return f.target, f"[target] of {args.plant}"
    return None, "seed eq. (6.16)" if G.ninputs == 1 else "seed eq. (8.5) (diagonal)"


def _compensator(args, G) -> int:
    if COMPENSATOR_METHODS[args.method] and args.alpha is None:
        raise InputError(f"--method {args.method} needs --alpha (the seed's optima: inverse 15-18 samples, "
                         "model-based 16-17)")
    d = compensator_design(G, args.method, alpha=args.alpha, fs=args.fs)
    out = default_output(args)
    save_controller(out, d.K, kind=args.method, fs=args.fs, design=d.design,
                    description=f"{args.method} compensator for {args.plant}")
    lines = [f"{args.plant}: {args.method} compensator" + (f", alpha {args.alpha:g}" if args.alpha else "")
             + f", {d.K.nstates} states at {args.fs:g} Hz",
             f"  chirp 0.3 in, 0-10 Hz, 20 s (plant by ZOH): tracking error E_T {d.e_t:.2f}%, eq. (6.15)",
             f"  wrote {out}"]
    record = {"plant": str(args.plant), "controller": str(out), "kind": args.method, **d.design}
    return finish(lines, (), args.json, record)


def outputs(args) -> list:
    """The controller file written without ``--out`` (the dispatcher checks it before any work)."""
    return [] if args.out else [("--out (default)", str(default_output(args)))]


def run(args) -> int:
    f = read_plant_file(args.plant, "to design for")
    G, said = linear_model(args, f)
    robust_flags = optimize.flags_given(args)
    if args.method != "hinf" and (args.partition or args.optimize or robust_flags):
        raise InputError("--partition, --uncertainty and --optimize go with --method hinf")
    if args.unit_dc_gain and (args.method != "hinf" or args.optimize):
        raise InputError("--unit-dc-gain goes with --method hinf, without --optimize")
    finite(args, "fs", "rolloff", "bandwidth", "prewarp", "gamma", "gamma_factor")
    check_plant_rate(args.fs, G.linear_plant(), "--fs")      # every method, --optimize too: a rate in kHz
    if args.method != "hinf":
        return _compensator(args, G)
    if args.optimize:
        return optimize.run(args, f, G)
    if robust_flags and set(robust_flags) - {"uncertainty", "min_margin"}:
        bad = sorted(set(robust_flags) - {"uncertainty", "min_margin"})[0]
        raise InputError(f"--{bad.replace('_', '-')} needs --optimize")
    target, target_name = _target(args, f, G)
    spec = None
    if args.partition:          # read and checked before anything is designed or written
        spec = optimize.partition_family(args.partition)
        check_rates(args.fs, spec, "the design (--fs)")
    fixed = {"filter_order": args.filter_order, "prewarp_hz": args.prewarp, "order": args.order,
             "unit_dc_gain": args.unit_dc_gain,
             **({"gamma": args.gamma} if args.gamma is not None else {"gamma_factor": args.gamma_factor}),
             **{k: v for k, v in (("bandwidth_hz", args.bandwidth), ("rolloff_hz", args.rolloff),
                                  ("target", target)) if v is not None}}
    if hasattr(args, "filter_cutoff"):
        fixed["filter_cutoff_hz"] = args.filter_cutoff
    pset, set_label = None, None
    if args.uncertainty:
        pset = read_uncertainty(args.uncertainty, G.linear_plant())
        set_label = f"{args.uncertainty}"
    dd = default_design(G, fs=args.fs, plant_set=pset, set_label=set_label, fixed=fixed,
                        min_margin=MIN_MARGIN if args.min_margin is None else args.min_margin,
                        seed_settings=args.seed_settings, progress=True)
    d = dd.design
    if "target_pole_hz" in dd.settings:
        target_name = (f"the eq. (6.16) shape at f_b {dd.settings['bandwidth_hz']:.4g} Hz, its pole at "
                       f"{dd.settings['target_pole_hz']:.4g} Hz (the default rule)")
    elif "bandwidth_hz" in dd.settings and args.bandwidth is None:
        target_name = f"seed eq. (6.16) family at f_b = {dd.settings['bandwidth_hz']:.4g} Hz (the default rule)"
    out = default_output(args)
    summary = {**d.summary(), "target": target_name, **dd.summary(), **({"linearized": said} if said else {})}
    table = d.closed_loop_table()
    figure = None
    if args.plot:   # drawn before anything is written, so a failure leaves no partial set
        figure_format(args.plot)
        figure = design_figure(d, title=f"{Path(args.plant).name}: ")
    units = f" ({f.units})" if f.units else ""
    delay = f", input delay {', '.join(f'{1e3 * x:.4g} ms' for x in d.delays)} (Pade order " \
        f"{d.settings['pade_order']} in the synthesis, exact in the sampled loop)" if np.any(d.delays) else ""
    lines = [f"{args.plant}: {G.ninputs} actuator(s){units}; plant order {d.plant.nstates}{delay}",
             *d.report_lines(target_name, table), *dd.lines()]
    prediction = None
    if spec is not None:
        problem = rths_problem(G, spec.member, spec.sweep, parameter=spec.parameter, fs=d.fs)
        lim = scenario_limits(problem, d.discrete)[0]
        prediction = {"partition": str(args.partition), "parameter": spec.parameter, "limit": lim}
        lines.append(f"  predicted RTHS limit ({spec.parameter}, {args.partition}): "
                     + (f"stable from {spec.sweep[0]:g} to {lim:.4g}" if lim is not None
                        else f"unstable at {spec.sweep[0]:g}"))
    save_controller(out, d.discrete, kind="hinf-loopshaping", fs=d.fs, design=summary,
                    description=f"H-infinity loop shaping for {args.plant}")
    lines.append(f"  wrote {out}")
    record = {"plant": str(args.plant), "controller": str(out), "kind": "hinf-loopshaping", **summary,
              "closed_loop": table, **({"prediction": prediction} if prediction is not None else {})}
    return finish(lines, [(figure, args.plot)], args.json, record)
