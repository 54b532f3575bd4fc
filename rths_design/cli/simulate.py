"""``rths-design simulate PLANT --controller CTRL --partition FILE``: the RTHS loop in the time domain."""

from __future__ import annotations

from ..exceptions import InputError, SimulationDiverged
from ..io import read_controller, read_ground_motion, read_partition, read_plant_file, write_frame, write_json
from ..plotting import figure_format, simulation_figure
from ..rths.opensees import OpenSeesPartition
from ..simulate import simulate_rths
from ..simulate.reference import reference_method
from ..validation import check_plant_rate
from ._common import add_vars_argument, check_rates, controller_variables, delay_samples, finish


def add_arguments(p) -> None:
    p.add_argument("plant", metavar="PLANT")
    p.add_argument("--controller", required=True, metavar="CTRL",
                   help="controller file (.json, .mat; a lab's own .mat with --vars; the .h/.c of export --c)")
    add_vars_argument(p)
    p.add_argument("--partition", required=True, metavar="FILE")
    p.add_argument("--trust-model-code", action="store_true",
                   help="run the Python model file an OpenSees partition names (it is code, with your rights)")
    p.add_argument("--member", type=float, metavar="V",
                   help="family member: reference frequency (Hz, table_7_1) or mass per floor (kg, two_floor)")
    p.add_argument("--shown", type=int, metavar="I", help="use the I-th shown partition of the file (1-based)")
    p.add_argument("--motion", default="el-centro", metavar="el-centro|FILE",
                   help="ground motion: el-centro (default), a two-column CSV t,a_g (in/s^2) or a PEER .AT2")
    p.add_argument("--scale", type=float, default=1.0, metavar="S", help="intensity factor (default 1)")
    p.add_argument("--integrator", choices=["cr", "newmark"], default="cr",
                   help="the numerical substructure's integrator (an OpenSees model not declared linear: cr)")
    p.add_argument("--delay", type=delay_samples, default=0, metavar="N", help="extra loop delay (samples, 0-1000)")
    p.add_argument("--backend", choices=["auto", "linear", "tick"], default="auto",
                   help="auto (default): the assembled linear loop when everything is linear, else the step-by-step "
                        "loop; tick: always step by step (an OpenSees model is then stepped by OpenSees)")
    p.add_argument("--noise-xm", type=float, metavar="RMS",
                   help="sensor noise on x_m (in; default: the model's [effects] sensor_noise, else none)")
    p.add_argument("--noise-fm", type=float, default=0.0, metavar="RMS", help="sensor noise on f_m (lbf)")
    p.add_argument("--seed", type=int, default=0, metavar="N")
    p.add_argument("--csv", metavar="OUT.csv",
                   help="time histories t, a_g, x_d, x_c, x_m, f_m, x_ref (full precision; a first # line names "
                        "the reference's method)")
    p.add_argument("--json", metavar="OUT.json", help="metrics (E_T, E_RTHS, J1-J9 per DOF)")
    p.add_argument("--plot", metavar="FIG.png", help="seed Fig. 7.7/8.12-style time histories and x-y plot")


def _partition(args, spec):
    if args.member is not None and args.shown is not None:
        raise InputError("give --member or --shown, not both")
    if args.member is not None:
        if spec.member is None:
            raise InputError(f"{args.partition}: an explicit partition has no family members")
        return f"{spec.parameter.split(' (')[0]} {args.member:g}", spec.member(args.member)
    i = 1 if args.shown is None else args.shown
    if not 1 <= i <= len(spec.shown):
        raise InputError(f"--shown must be 1-{len(spec.shown)} for {args.partition}")
    return spec.shown[i - 1]


def run(args) -> int:
    f = read_plant_file(args.plant)
    G = f.model
    for line in G.describe():
        print(f"model: {line}")
    ctrl = read_controller(args.controller, controller_variables(args))
    check_plant_rate(ctrl.fs, G.linear_plant(), f"{args.controller}: the controller's rate")
    spec = read_partition(args.partition, trust_code=args.trust_model_code)
    check_rates(ctrl.fs, spec, args.controller)
    label, p = _partition(args, spec)
    stepped = isinstance(p, OpenSeesPartition)
    if stepped:            # the run steps the model itself (or, declared linear, its matrices): not a linearization
        label = label.replace(" (initial tangent)", "")
    actuators = len(p.interface) if stepped else p.dofs
    if actuators != G.ninputs or ctrl.system.ninputs != 2 * G.ninputs:
        if stepped:
            raise InputError(f"{args.partition}: the OpenSees model has {actuators} interface DOF(s), the plant "
                             f"{args.plant} {G.ninputs} actuator(s) and the controller {ctrl.system.ninputs // 2}")
        raise InputError("plant, controller and partition disagree on the number of actuators")
    gm = read_ground_motion(args.motion)
    if not 0 < abs(args.scale) <= 1e6:
        raise InputError(f"--scale must be a non-zero factor of at most 1e6 in magnitude, got {args.scale:g}")
    for name in ("noise_xm", "noise_fm"):
        if getattr(args, name) is not None and not getattr(args, name) <= 1e6:
            raise InputError(f"--{name.replace('_', '-')} must be at most 1e6 (RMS), got {getattr(args, name):g}")
    noise_xm = G.noise_rms if args.noise_xm is None and G.noise_rms is not None else (args.noise_xm or 0.0)
    if args.delay < 0 or noise_xm < 0 or args.noise_fm < 0 or args.seed < 0:
        raise InputError("--delay, --noise-xm, --noise-fm and --seed must be >= 0")
    gm = gm.scaled(args.scale)
    modes = "initial-tangent modes" if stepped and not p.linear else "reference modes"
    head = (f"{args.plant} with {args.controller} ({ctrl.kind}); {label} ({modes} "
            f"{', '.join(f'{x:.3g}' for x in p.frequencies_hz)} Hz); {gm.name}, {gm.t[-1]:.1f} s")
    base = {"plant": str(args.plant), "controller": str(args.controller), "partition": label}
    method, how = reference_method(p, 1.0 / ctrl.fs)
    try:
        res = simulate_rths(p, G, ctrl.system, gm, integrator=args.integrator, delay_samples=args.delay,
                            noise_xm=noise_xm, noise_fm=args.noise_fm, seed=args.seed, backend=args.backend)
    except SimulationDiverged as exc:
        print(head + f"\n  {exc}")
        if args.json:
            write_json(args.json, {**base, "diverged": True, "unstable_at_s": exc.t, "reason": str(exc),
                                   "reference": {"method": method, "description": how}})
        return 0
    ref = res.reference
    lines = [head, f"  back end: {res.backend}; timing: CR next-step x_d, ZOH command, f_m at kT-",
             f"  {ref.comment()}"]
    if ref.method != "zoh-exact":      # what the reference's error can do to E_RTHS (indices docstring)
        lines.append("  E_RTHS moves with it by at most about " + ", ".join(
            f"{d} {ref.error_rms[i] * (100 + m['E_RTHS']):.2g}" for i, (d, m) in enumerate(res.metrics.items()))
            + " points")
    for dof, m in res.metrics.items():
        lines.append(f"  {dof}: E_T {m['E_T']:.2f}%, E_RTHS {m['E_RTHS']:.2f}%, tracking delay J1 "
                     f"{m['J1']:.2f} ms, peak errors J3 {m['J3']:.1f}% J5 {m['J5']:.1f}%")
    figure = None
    if args.plot:
        figure_format(args.plot)
        figure = simulation_figure(res, title=f"{label}: ")
    if args.csv:
        write_frame(args.csv, res.frame, [ref.comment()])
        lines.append(f"  wrote {args.csv}")
    return finish(lines, [(figure, args.plot)], args.json,
                  {**base, "diverged": False, "backend": res.backend, "reference": ref.summary(),
                   "metrics": res.metrics})
