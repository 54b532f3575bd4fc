"""``rths-design pdc MODEL --param NAME``: the performance degradation curve (seed Fig. 4.7)."""

from __future__ import annotations

import numpy as np

from ..exceptions import InputError
from ..io import read_system_file
from ..plotting import figure_format, pdc_figure
from ..uncertainty import performance_degradation_curve
from ._common import finish
from ._workers import add_parallel_arguments, command_executor


def add_arguments(p) -> None:
    p.add_argument("model", metavar="MODEL", help="physical actuator model file ([actuator], [specimen])")
    p.add_argument("--param", required=True, metavar="NAME",
                   help="Table 4.1 name (Kp, tau_v, Kq, Kc, A, Cl, Vt, beta_e, m, c, k), or several joined by commas")
    p.add_argument("--max-bound", type=float, default=2.0, metavar="B", help="largest normalized bound (default 2)")
    p.add_argument("--steps", type=int, default=20, metavar="N", help="bounds 0, B/N, ..., B (default 20)")
    p.add_argument("--samples", type=int, default=1000, metavar="S",
                   help="Monte Carlo samples per bound (default 1000; interval ends always added)")
    p.add_argument("--seed", type=int, default=0, metavar="N")
    p.add_argument("--json", metavar="OUT.json")
    p.add_argument("--plot", metavar="FIG.png")
    add_parallel_arguments(p, "the Monte Carlo chunks")


def run(args) -> int:
    f = read_system_file(args.model)
    if f.actuator is None:
        raise InputError(f"{args.model}: the PDC perturbs physical parameters: the file needs an "
                         "[actuator] and [specimen] table (Table 4.1), not a transfer function")
    names = tuple(n.strip() for n in args.param.split(","))
    if not np.isfinite(args.max_bound) or args.max_bound <= 0:
        raise InputError(f"--max-bound must be a positive number, got {args.max_bound}")
    if not 1 <= args.steps <= 1000:
        raise InputError(f"--steps must be 1-1000, got {args.steps}")
    if not 1 <= args.samples <= 10 ** 7:
        raise InputError(f"--samples must be 1-10000000, got {args.samples}")
    if args.seed < 0:
        raise InputError(f"--seed must be >= 0, got {args.seed}")
    bounds = np.round(np.linspace(0.0, args.max_bound, args.steps + 1), 12)
    with command_executor(args) as pool:
        res = performance_degradation_curve(f.actuator, names, bounds, samples=args.samples, seed=args.seed,
                                            executor=pool, progress=True)
    figure = None
    if args.plot:
        figure_format(args.plot)
        figure = pdc_figure(res, f.actuator)
    lines = [f"{args.model}: PDC of {', '.join(names)} (each uniform in [max(1-b, 0.01), 1+b] x "
             f"nominal; {args.samples} samples per bound plus the interval ends; seed {args.seed})",
             f"  nominal peak |x_m/x_c| {res.nominal_peak:.4g}" if np.isfinite(res.nominal_peak)
             else "  nominal model unstable: no peak |x_m/x_c|",
             "       bound    MSG"]
    for b, m in zip(res.bounds, res.msg):
        lines.append(f"  {b:10.3g}    {m:.4g}" if np.isfinite(m) else f"  {b:10.3g}    unstable")
    lines.append("  unstable from bound " + (f"{res.unstable_from:g}" if res.unstable_from is not None
                                             else "-- (stable over every bound)"))
    return finish(lines, [(figure, args.plot)], args.json, res.as_dict())
