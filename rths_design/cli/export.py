"""``rths-design export CTRL --c DIR | --simulink FILE.mat``: the controller for a real-time target."""

from __future__ import annotations

import re
from pathlib import Path

from ..exceptions import InputError
from ..io import read_controller, save_simulink, write_c
from ..io.ccode import c_identifier, c_outputs
from ..synthesis import REALIZATIONS
from ._common import add_vars_argument, controller_variables


def add_arguments(p) -> None:
    p.add_argument("controller", metavar="CTRL", help="controller file (.json, .mat, a lab's .mat with --vars, .h/.c)")
    add_vars_argument(p)
    p.add_argument("--c", metavar="DIR", help="write DIR/NAME.h and DIR/NAME.c (C99, static state, no allocation)")
    p.add_argument("--simulink", metavar="FILE.mat",
                   help="write A, B, C, D, Ts, x0 and the signal names for a Discrete State-Space block")
    p.add_argument("--name", metavar="NAME", help="C prefix of every symbol (default: CTRL's file name)")
    p.add_argument("--float", action="store_true", help="single precision (default double)")
    p.add_argument("--realization", choices=["auto", *REALIZATIONS], default=None,
                   help="state coordinates (default: auto for C, the least predicted rounding error; "
                        "as-designed for Simulink)")


def _default_name(path: str) -> str:
    """CTRL's file stem made a C identifier (:func:`~rths_design.io.ccode.c_identifier`): each run
    of characters other than ASCII letters, digits and ``_`` becomes one ``_``, leading and
    trailing ``_`` are dropped (a C prefix starts with a letter), and ``k_`` goes
    before a stem that starts with a digit, is a C keyword or a reserved prefix; a stem with no
    ASCII letter or digit is refused (give ``--name``)."""
    stem = re.sub(r"[^A-Za-z0-9_]+", "_", Path(path).stem).strip("_")[:60]
    if not stem:
        raise InputError(f"--name: the file name {Path(path).name!r} gives no C identifier (it has no ASCII "
                         "letter or digit); give --name NAME")
    try:
        return c_identifier(stem)
    except InputError:
        return c_identifier("k_" + stem, "--name")


def _c_name(args) -> str:
    """The C prefix: ``--name``, or the controller file's stem made an identifier."""
    return args.name if args.name is not None else _default_name(args.controller)


def outputs(args) -> list:
    """``export --c``'s ``.h``/``.c`` pair (the dispatcher checks it with the flags' outputs before
    any work; a directory that does not exist yet is made by the write, so nothing in it is
    checked)."""
    if not args.c:
        return []
    pair = c_outputs(args.c, _c_name(args), "--name")
    return [("--c", str(p)) for p in pair] if Path(args.c).is_dir() else []


def run(args) -> int:
    if not args.c and not args.simulink:
        raise InputError("give --c DIR and/or --simulink FILE.mat (what to write)")
    if args.float and not args.c:
        raise InputError("--float is for --c (Simulink runs the block in double)")
    name = _c_name(args) if args.c else None      # its pair checked by the dispatcher (outputs)
    ctrl = read_controller(args.controller, controller_variables(args))
    lines = [f"{args.controller}: {ctrl.kind}, {ctrl.system.nstates} states, {ctrl.system.noutputs} actuator(s) "
             f"at {ctrl.fs:g} Hz (inputs x_d then x_m, in; output x_c, in)"]
    if args.c:
        out = write_c(ctrl, args.c, name, precision="float" if args.float else "double",
                      form=args.realization or "auto", source=str(args.controller))
        lines.append(f"  C: {out.describe()}")
        lines.append(f"  wrote {out.header} and {out.source}")
    if args.simulink:
        v = save_simulink(args.simulink, ctrl, form=args.realization or "as-designed")
        lines.append(f"  Simulink: A, B, C, D, Ts = {v['Ts']:.9g} s, x0 = 0 ({v['realization']}); input vector "
                     f"[{'; '.join(v['inputs'].ravel().tolist())}]")
        lines.append(f"  wrote {args.simulink}")
    print("\n".join(lines))
    return 0
