"""What the command modules share: the one-line-error parser and small argument types."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..exceptions import InputError
from ..io import RecordMap, describe, read_record, read_record_map, write_json
from ..plotting import save_figure
from ._parser import Parser, ascii_float, ascii_int

__all__ = ["Parser", "ascii_float", "ascii_int", "band", "cutoff", "delay_samples", "fmt", "finite", "default_output",
           "finish", "add_record_arguments", "read_records", "add_operating_point", "linear_model", "check_rates",
           "add_vars_argument", "controller_variables"]


def band(text: str) -> tuple[float, float]:
    """``LO:HI`` in Hz with ``0 < LO < HI``."""
    try:
        if not text.isascii():
            raise ValueError
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise InputError(f"--band must be LO:HI in Hz, got {text!r}") from None
    if not (0 < lo < hi < float("inf")):
        raise InputError(f"--band needs 0 < LO < HI, got {text!r}")
    return lo, hi


def cutoff(text: str):
    """A frequency in Hz, or ``none``."""
    if text.strip().lower() == "none":
        return None
    try:
        return ascii_float(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected a frequency in Hz or 'none', got {text!r}") from None


def delay_samples(text: str) -> int:
    """``--delay N``: an extra loop delay, a whole number of samples 0-1000
    (:data:`rths_design.rths.sampled.MAX_DELAY_SAMPLES`), refused while the arguments are parsed."""
    from ..rths.sampled import MAX_DELAY_SAMPLES

    n = ascii_int(text)
    if not 0 <= n <= MAX_DELAY_SAMPLES:
        raise argparse.ArgumentTypeError(f"must be a whole number of samples 0-{MAX_DELAY_SAMPLES}, got {text!r}")
    return n


def fmt(x: float) -> str:
    return f"{x:.6g}"


def finite(args, *names) -> None:
    """Refuse a non-finite value of any of the named options."""
    for name in names:
        v = getattr(args, name)
        if v is not None and not math.isfinite(v):
            raise InputError(f"--{name.replace('_', '-')} must be a finite number, got {v}")


def default_output(args) -> Path:
    """``--out``, or ``<PLANT stem>_controller.json`` in the working directory."""
    return Path(args.out) if args.out else Path(f"{Path(args.plant).stem}_controller.json")


def finish(lines: list, figures=(), json_path=None, record=None) -> int:
    """Write the figures (``(figure or None, path)`` pairs) and the JSON ``record``, say so in
    ``lines``, print them; exit status 0. Figures are drawn before anything is written, so a
    failure while drawing leaves no partial set of outputs."""
    for fig, path in figures:
        if fig is not None:
            save_figure(fig, path)
            lines.append(f"  wrote {path}")
    if json_path:
        write_json(json_path, record)
        lines.append(f"  wrote {json_path}")
    print("\n".join(lines))
    return 0


def add_record_arguments(p) -> None:
    """The options of every command that reads records: the lab's channel names, units, rate."""
    g = p.add_argument_group("records as the lab wrote them (docs/interfaces.md section 3)")
    g.add_argument("--columns", metavar="CH=NAME,..", help="map the file's columns (names, or 1-based numbers "
                                                            "without a header) to t, x_c, x_m, f_m (x_c1, .. MIMO)")
    g.add_argument("--units", metavar="CH=UNIT,..", help="units of the channels: in, mm, cm, m, ft; lbf, N, kN, "
                                                         "kip; s, ms (converted to in, lbf, s)")
    g.add_argument("--scale", metavar="CH=FACTOR,..", help="or a factor per channel to in / lbf / s")
    g.add_argument("--fs", dest="record_fs", metavar="HZ", help="declare the sample rate (replaces the time column)")
    g.add_argument("--map", metavar="LAB.toml", help="the same mapping as a file: [columns], [units], [scale], fs")


def read_records(args, paths, min_rows: int) -> list:
    """Every record of ``paths`` through the one reader, with the command line's mapping over the
    file's; prints what was read, one line per record."""
    mapping = read_record_map(args.map) if args.map else RecordMap()
    mapping = mapping.merged(RecordMap.parse(args.columns, args.units, args.scale, args.record_fs))
    records = [read_record(p, mapping, min_rows=min_rows) for p in paths]
    for r in records:
        print(f"read {describe(r)}")
    return records


def add_operating_point(p) -> None:
    """The options a linear stage takes to linearize a model's nonlinear effects."""
    g = p.add_argument_group("nonlinear effects of the model (docs/interfaces.md section 1b)")
    g.add_argument("--amplitude", type=float, metavar="IN",
                   help="operating amplitude at which nonlinear effects are linearized (describing functions)")
    g.add_argument("--frequency", type=float, metavar="HZ",
                   help="operating frequency (friction and flow saturation need it)")


def linear_model(args, f):
    """``(model, statement)``: the file's model with its nonlinear effects linearized at the
    command line's operating point (refused, naming them, without one); prints the statement."""
    model, said = f.model.linearized(args.amplitude, args.frequency)
    for line in f.model.describe():
        print(f"model: {line}")
    if said:
        print(f"model: {said}")
    return model, said


def check_rates(fs: float, spec, what: str) -> None:
    """A partition that states its loop rate must agree with the controller's ``fs`` (Hz);
    ``what`` names the controller (its file, or the design's --fs) in the message."""
    if spec.fs is not None and abs(spec.fs - fs) > 1e-9 * spec.fs:
        raise InputError(f"{spec.path}: the test runs at {spec.fs:g} Hz, but {what} at {fs:g} Hz")


def add_vars_argument(p) -> None:
    """``--vars``: the names of a lab's own .mat controller's variables."""
    p.add_argument("--vars", metavar="A=..,B=..,C=..,D=..,Ts=..",
                   help="a lab's own .mat controller: the names of its A, B, C, D and Ts (or fs, Hz) variables "
                        "(default A, B, C, D, Ts; inputs x_d then x_m)")


def controller_variables(args) -> dict | None:
    """``--vars KEY=NAME,...`` as a dict (None without it)."""
    text = getattr(args, "vars", None)
    if text is None:
        return None
    out = {}
    for item in text.split(","):
        key, sep, name = item.partition("=")
        key, name = key.strip(), name.strip()
        if not sep or not key or not name:
            raise InputError(f"--vars: expected KEY=NAME pairs separated by commas, got {item!r}")
        if key in out:
            raise InputError(f"--vars: {key} is given twice")
        out[key] = name
    return out

