"""The ``rths-design`` command line: thin wrappers over the library.

Exit status (docs/interfaces.md section 4): 0 on success; 2 for bad input,
with a one-line message naming the file and what is wrong; 1 for an internal
failure. Set ``RTHS_DESIGN_DEBUG=1`` to see the traceback of an internal
failure.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback

import numpy as np

from . import __version__
from .exceptions import InputError, NotYetAvailable, RthsDesignError

__all__ = ["main", "run"]

#: Subcommands of interfaces.md section 4 whose issues have not landed yet.
_PLANNED = {
    "design": "H-infinity loop-shaping synthesis",
    "identify": "identification from measured records",
    "pdc": "uncertainty sets and performance degradation curves",
    "analyze": "RTHS stability and error prediction",
    "simulate": "the time-domain RTHS simulator",
    "diagnose": "the model-discrepancy diagnosis workflow",
}


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors in one line with exit status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="rths-design",
                description="Design, verify and debug actuator tracking controllers for "
                            "real-time hybrid simulation (units: as in your files; the seed "
                            "uses in, lbf, s).")
    p.add_argument("--version", action="version", version=f"rths-design {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    info = sub.add_parser("info", help="summarize a plant file: poles, natural frequencies, "
                                       "DC gain, equivalent delay")
    info.add_argument("model", metavar="MODEL", help="system file (.toml, .json, .mat)")
    info.add_argument("--band", default="1:10", metavar="LO:HI",
                      help="band (Hz) for the equivalent delay (default 1:10)")
    info.add_argument("--json", metavar="OUT.json", help="also write the summary as JSON")

    conv = sub.add_parser("convert", help="convert a system file between .toml, .json and .mat")
    conv.add_argument("source", metavar="IN")
    conv.add_argument("dest", metavar="OUT")

    d = sub.add_parser("design", help="design an outer-loop controller for PLANT (not yet available)")
    d.add_argument("plant", metavar="PLANT")
    d.add_argument("--method", choices=["hinf", "inverse", "model-based", "none"], default="hinf")
    d.add_argument("--fs", type=float, default=1024.0, metavar="HZ")
    g = d.add_mutually_exclusive_group()
    g.add_argument("--target", metavar="FILE")
    g.add_argument("--bandwidth", type=float, metavar="HZ")
    d.add_argument("--filter-cutoff", type=float, metavar="HZ")
    d.add_argument("--out", metavar="CTRL.json")
    d.add_argument("--plot", metavar="FIG.png")
    d.add_argument("--json", metavar="SUMMARY.json")

    i = sub.add_parser("identify", help="fit a plant to measured records (not yet available)")
    i.add_argument("data", nargs="+", metavar="DATA.csv")
    i.add_argument("--poles", type=int, required=True, metavar="N")
    i.add_argument("--zeros", type=int, default=0, metavar="M")
    i.add_argument("--band", metavar="LO:HI")
    i.add_argument("--out", metavar="PLANT.toml")
    i.add_argument("--plot", metavar="FIG.png")

    q = sub.add_parser("pdc", help="performance degradation curve of a parameter (not yet available)")
    q.add_argument("model", metavar="MODEL")
    q.add_argument("--param", required=True, metavar="NAME")
    q.add_argument("--max-bound", type=float, default=2.0, metavar="B")
    q.add_argument("--steps", type=int, default=20, metavar="N")
    q.add_argument("--samples", type=int, default=1000, metavar="S")
    q.add_argument("--seed", type=int, default=0, metavar="N")
    q.add_argument("--json", metavar="OUT.json")
    q.add_argument("--plot", metavar="FIG.png")

    for name in ("analyze", "simulate"):
        a = sub.add_parser(name, help=f"{_PLANNED[name]} (not yet available)")
        a.add_argument("args", nargs=argparse.REMAINDER)

    dg = sub.add_parser("diagnose", help="find and name a model-measurement gap (not yet available)")
    dg.add_argument("--model", required=True, metavar="MODEL")
    dg.add_argument("--data", nargs="+", required=True, metavar="DATA.csv")
    dg.add_argument("--json", metavar="OUT.json")
    dg.add_argument("--plot", metavar="FIG.png")
    return p


def _band(text: str) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise InputError(f"--band must be LO:HI in Hz, got {text!r}") from None
    if not (0 < lo < hi < float("inf")):
        raise InputError(f"--band needs 0 < LO < HI, got {text!r}")
    return lo, hi


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _info(args) -> int:
    from .io import read_system_file
    from .io._files import atomic_write, json_dumps
    from .lti import equivalent_delay, modal_summary

    band = _band(args.band)
    f = read_system_file(args.model)
    G = f.system if (f.plant is not None or f.actuator is not None) else f.target
    summ = modal_summary(G)
    lines = [f"{args.model}: {'physical actuator model (eq. 4.6)' if f.actuator else ('plant' if f.plant is not None else 'target loop shape')}, "
             f"{G.noutputs} output(s) x {G.ninputs} input(s), order {summ.order}, "
             f"{'stable' if summ.stable else 'UNSTABLE'}"]
    if f.description:
        lines.append(f"  {f.description}")
    lines.append("  poles (rad/s)                     f_n (Hz)   damping")
    for p, fn, z in zip(summ.poles, summ.natural_frequencies_hz, summ.damping_ratios):
        if p.imag < 0:
            continue
        txt = f"{p.real:.6g} {'+/-' if p.imag > 0 else '   '} {abs(p.imag):.6g}j" if p.imag else f"{p.real:.6g}"
        lines.append(f"  {txt:<32}  {fn:8.4g}   {z:7.4f}")
    record = {"file": str(args.model), "outputs": list(G.output_labels), "inputs": list(G.input_labels),
              "order": summ.order, "stable": summ.stable,
              "poles": [[float(p.real), float(p.imag)] for p in summ.poles],
              "natural_frequencies_hz": [float(x) for x in summ.natural_frequencies_hz],
              "damping_ratios": [float(x) for x in summ.damping_ratios],
              "dc_gain": [[float(x) if np.isfinite(x) else None for x in row] for row in summ.dc_gain],
              "delay_band_hz": list(band)}
    lines.append("  DC gain: " + "; ".join(" ".join(_fmt(x) for x in row) for row in summ.dc_gain))
    if G.ninputs == 1 and G.noutputs == 1:
        tau = equivalent_delay(G, band)
        record["equivalent_delay_s"] = tau
        lines.append(f"  equivalent delay over {band[0]:g}-{band[1]:g} Hz: {tau * 1e3:.3g} ms")
    if f.actuator is not None:
        a = f.actuator
        lines.append(f"  total flow-pressure coefficient Kc + Cl = {_fmt(a.Kc_total)} in^3/s/psi")
        if a.nonlinear.any:
            lines.append(f"  nonlinear options (simulation only): {a.nonlinear}")
    if f.target is not None and G is not f.target:
        lines.append(f"  target loop shape: {f.target.noutputs} x {f.target.ninputs}")
    print("\n".join(lines))
    if args.json:
        atomic_write(args.json, json_dumps(record))
    return 0


def _convert(args) -> int:
    from .io import read_system_file, save_system
    f = read_system_file(args.source)
    save_system(args.dest, f.actuator if f.actuator is not None else f.plant, target=f.target,
                description=f.description, source=f.source, units=f.units)
    print(f"wrote {args.dest}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status instead of exiting."""
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors
        return int(exc.code or 0)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        if args.command == "info":
            return _info(args)
        if args.command == "convert":
            return _convert(args)
        raise NotYetAvailable(f"'{args.command}' is not available in rths-design {__version__} yet "
                              f"({_PLANNED[args.command]} is still to be built)")
    except InputError as exc:
        print(f"rths-design {args.command}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except (RthsDesignError, Exception) as exc:  # noqa: BLE001 - the last line of defence
        if os.environ.get("RTHS_DESIGN_DEBUG"):
            traceback.print_exc()
        msg = " ".join(str(exc).split())
        print(f"rths-design {args.command}: internal error: {type(exc).__name__}: {msg} "
              f"(set RTHS_DESIGN_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


def run() -> None:  # pragma: no cover - console-script entry point
    """Console-script entry point."""
    sys.exit(main())
