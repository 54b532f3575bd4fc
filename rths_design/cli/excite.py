"""``rths-design excite MODEL --out REC.csv``: a dry run of an identification test on a model.

The command is seeded band-limited white noise (:func:`rths_design.identify.band_limited_noise`),
held by a D/A at ``--fs`` and applied to the model through the one tracking simulator
(:func:`rths_design.simulate.simulate_tracking`, the inner loop alone): a physical model file
runs the nonlinear actuator model with its ``[nonlinear]`` options (delay, friction, flow law,
spool limit); a transfer-function plant its exact zero-order-hold response with its delays; the
model's ``[effects]`` act in their forms (:mod:`rths_design.simulate.tick_plants`). White sensor noise
of ``--noise`` in RMS is added to ``x_m``. The record is docs/interfaces.md section 3
(``t, x_c, x_m``; ``x_c1.., x_m1..`` for several actuators).
"""

from __future__ import annotations

import control
import numpy as np

from ..exceptions import InputError
from ..identify import band_limited_noise
from ..io import read_plant_file, write_record
from ..signals import controller_signal_names
from ..simulate import simulate_tracking
from ..validation import check_plant_rate
from ._common import band

#: Most samples of one excitation record (about 13.6 hours at 1024 Hz).
MAX_SAMPLES = 50_000_000


def add_arguments(p) -> None:
    p.add_argument("model", metavar="MODEL", help="plant or physical model file (.toml, .json, .mat)")
    p.add_argument("--out", required=True, metavar="REC.csv", help="the record to write")
    p.add_argument("--rms", type=float, default=0.05, metavar="IN", help="command RMS (default 0.05 in)")
    p.add_argument("--band", default="0.5:50", metavar="LO:HI", help="command band in Hz (default 0.5:50)")
    p.add_argument("--duration", type=float, default=60.0, metavar="S", help="record length (default 60 s)")
    p.add_argument("--fs", type=float, default=1024.0, metavar="HZ", help="sample rate (default 1024)")
    p.add_argument("--noise", type=float, default=2e-5, metavar="IN",
                   help="RMS of the sensor noise on x_m (default 2e-5 in)")
    p.add_argument("--actuator", type=int, default=1, metavar="I", help="the actuator excited (MIMO; default 1)")
    p.add_argument("--seed", type=int, default=0, metavar="N")


def run(args) -> int:
    f = read_plant_file(args.model, "to excite")
    model = f.model
    for name in ("rms", "duration", "fs"):
        v = getattr(args, name)
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"--{name} must be a positive number, got {v}")
    if not (np.isfinite(args.noise) and args.noise >= 0) or args.seed < 0:
        raise InputError("--noise and --seed must be >= 0")
    check_plant_rate(args.fs, model.linear_plant(), "--fs")       # a rate in kHz: no record of the plant
    if args.duration * args.fs > MAX_SAMPLES:
        raise InputError(f"--duration {args.duration:g} s at --fs {args.fs:g} Hz is "
                         f"{args.duration * args.fs:.3g} samples (at most {MAX_SAMPLES:.0e}: split the test)")
    if args.duration * args.fs < 64:
        raise InputError(f"--duration {args.duration:g} s at --fs {args.fs:g} Hz is under 64 samples")
    n = model.ninputs
    if not 1 <= args.actuator <= n:
        raise InputError(f"--actuator must be 1-{n} for {args.model}")
    lo, hi = band(args.band)
    if hi >= args.fs / 2:
        raise InputError(f"--band must stay below the Nyquist frequency {args.fs / 2:g} Hz")
    t = np.arange(int(round(args.duration * args.fs))) / args.fs
    x_c = np.zeros((n, t.size))
    x_c[args.actuator - 1] = band_limited_noise(args.fs, args.duration, (lo, hi), args.rms, seed=args.seed)
    names = controller_signal_names(n)
    passthrough = control.ss([], [], [], np.hstack([np.eye(n), np.zeros((n, n))]), 1.0 / args.fs,
                             inputs=names[0], outputs=names[1])
    for line in model.describe():
        print(f"model: {line}")
    r = simulate_tracking(model, passthrough, t, x_c if n > 1 else x_c[0], noise_xm=args.noise, seed=args.seed)
    xm = np.atleast_2d(r.x_m)
    cols = {"x_c": x_c[0], "x_m": xm[0]} if n == 1 else \
        {**{f"x_c{i + 1}": x_c[i] for i in range(n)}, **{f"x_m{i + 1}": xm[i] for i in range(n)}}
    write_record(args.out, t, cols)
    print(f"{args.model}: {args.duration:g} s at {args.fs:g} Hz, actuator {args.actuator} driven by white noise "
          f"{lo:g}-{hi:g} Hz, {args.rms:g} in RMS (seed {args.seed}); sensor noise {args.noise:g} in RMS\n"
          f"  x_m RMS {np.sqrt(np.mean(xm[args.actuator - 1] ** 2)):.4g} in ({r.backend} back end)\n"
          f"  wrote {args.out}")
    return 0
