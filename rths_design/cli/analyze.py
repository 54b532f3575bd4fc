"""``rths-design analyze PLANT --controller CTRL --partition FILE``: predict the RTHS test (seed Ch. 3, 7, 8)."""

from __future__ import annotations

from pathlib import Path

from ..exceptions import InputError
from ..io import read_controller, read_partition, read_plant_file
from ..plants.model import linear_parts
from ..plotting import analysis_figure, figure_format
from ..rths import analyze
from ..validation import check_plant_rate
from ._common import (add_operating_point, add_vars_argument, check_rates, controller_variables, delay_samples, finish,
                      linear_model)
from ._workers import add_parallel_arguments, command_executor


def add_arguments(p) -> None:
    p.add_argument("plant", metavar="PLANT", help="plant file")
    p.add_argument("--controller", required=True, metavar="CTRL",
                   help="controller file (.json, .mat; a lab's own .mat with --vars; the .h/.c of export --c)")
    add_vars_argument(p)
    p.add_argument("--partition", required=True, metavar="FILE", help="partition file (.toml, .json)")
    p.add_argument("--trust-model-code", action="store_true",
                   help="run the Python model file an OpenSees partition names (it is code, with your rights)")
    p.add_argument("--method", choices=["both", "sampled", "continuous"], default="both")
    p.add_argument("--integrator", choices=["cr", "newmark"], default="cr",
                   help="numerical integrator of the sampled loop (default cr)")
    p.add_argument("--delay", type=delay_samples, default=0, metavar="N",
                   help="extra loop delay in samples, 0-1000 (sampled analysis)")
    p.add_argument("--json", metavar="OUT.json")
    p.add_argument("--plot", metavar="FIG.png", help="draw seed Figs. 7.3-7.5 (8.10-8.11 for two floors)")
    add_operating_point(p)
    add_parallel_arguments(p, "the sweeps' partitions")


def run(args) -> int:
    f = read_plant_file(args.plant, "to analyze")
    G, said = linear_model(args, f)
    ctrl = read_controller(args.controller, controller_variables(args))
    K = ctrl.system
    if K.ninputs != 2 * G.ninputs:
        raise InputError(f"{args.controller}: has {K.ninputs // 2} actuator(s), the plant "
                         f"{args.plant} has {G.ninputs}")
    check_plant_rate(ctrl.fs, linear_parts(G)[0], f"{args.controller}: the controller's rate")
    spec = read_partition(args.partition, trust_code=args.trust_model_code)
    check_rates(ctrl.fs, spec, args.controller)
    dofs = spec.shown[0][1].dofs if spec.shown else spec.member(float(spec.sweep[0])).dofs
    if spec.family == "opensees" and len(spec.shown[0][1].interface) != dofs:     # the initial tangent's
        raise InputError(f"{args.partition}: the OpenSees model has {dofs} mass DOFs and "
                         f"{len(spec.shown[0][1].interface)} interface DOFs: the prediction needs an actuator at "
                         "every mass DOF (simulate runs the model)")
    if dofs != G.ninputs:
        raise InputError(f"{args.partition}: has {dofs} degree(s) of freedom, the plant "
                         f"{args.plant} drives {G.ninputs}")
    if args.delay < 0:
        raise InputError(f"--delay must be >= 0 samples, got {args.delay}")
    methods = ("sampled", "continuous") if args.method == "both" else (args.method,)
    with command_executor(args) as pool:
        res = analyze(G, K, spec, methods=methods, integrator=args.integrator, delay_samples=args.delay,
                      executor=pool)
    figure = None
    if args.plot:
        figure_format(args.plot)
        figure = analysis_figure(res, G, K, spec, integrator=args.integrator,
                                 delay_samples=args.delay, title=f"{Path(args.plant).name}: ")
    lines = [f"{args.plant} with {args.controller} ({ctrl.kind}, {K.nstates} states at {ctrl.fs:g} Hz); "
             f"partition {args.partition} ({spec.family})", *res.report_lines()]
    record = {"plant": str(args.plant), "controller": str(args.controller), "partition": str(args.partition),
              "family": spec.family, "integrator": args.integrator, "delay_samples": args.delay,
              "input_delay_s": [float(x) for x in G.delays], **({"linearized": said} if said else {}), **res.as_dict()}
    return finish(lines, [(figure, args.plot)], args.json, record)
