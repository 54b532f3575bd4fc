"""The command line's parser: one-line usage errors, ASCII numbers, the files a command names
(no numerical imports).

:mod:`rths_design.cli.main` builds ``rths-design --help`` with it before any command module is
imported, so the top-level help does not wait for numpy, scipy, python-control or matplotlib.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

__all__ = ["Parser", "ascii_float", "ascii_int", "labels", "output_files", "input_files", "FILE_OUTPUT_ARGS"]


class Parser(argparse.ArgumentParser):
    """argparse that reports usage errors in one line with exit status 2.

    ``type=int`` and ``type=float`` options take ASCII numbers only (Python's own
    ``int("\u0663")`` is 3), a float is finite and normal, an integer has at most 18 digits.
    """

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.register("type", int, ascii_int)
        self.register("type", float, ascii_float)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def ascii_float(text: str) -> float:
    """A finite, normal (or zero) float written in ASCII."""
    if not text.isascii():
        raise argparse.ArgumentTypeError(f"expected a number in ASCII digits, got {text!r}")
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    if x != 0.0 and abs(x) < sys.float_info.min:
        raise argparse.ArgumentTypeError(f"{text!r} is below the smallest normal number ({sys.float_info.min:.3g})")
    return x


def ascii_int(text: str) -> int:
    """An integer of at most 18 ASCII digits."""
    t = text.strip()
    body = t[1:] if t[:1] in "+-" else t
    if not (body.isascii() and body.isdigit()) or len(body) > 18:
        raise argparse.ArgumentTypeError(f"expected a whole number of at most 18 ASCII digits, got {text!r}")
    return int(t)


#: Every argument that names an output file (``-`` is standard output for the first five).
FILE_OUTPUT_ARGS = ("out", "json", "plot", "csv", "dest", "knob_plot", "pareto", "simulink")


def labels(parser) -> dict:
    """``dest -> how the user names it`` (``--json``, ``PLANT``) for the arguments of ``parser``."""
    return {a.dest: a.option_strings[-1] if a.option_strings else (a.metavar or a.dest.upper())
            for a in parser._actions}


def output_files(args, names: dict) -> list:
    """``(label, path)`` of every file an output argument names (a command module's
    ``outputs(args)`` adds the files it writes without one)."""
    return [(names.get(k, "--" + k.replace("_", "-")), v) for k in FILE_OUTPUT_ARGS
            if isinstance(v := getattr(args, k, None), str)]


def input_files(args, names: dict) -> list:
    """``(label, path)`` of every other argument that names an existing file (what the command
    reads: PLANT, --controller, --data .., --target, --map ..)."""
    out = []
    for k, v in vars(args).items():
        if k in FILE_OUTPUT_ARGS or k == "command":
            continue
        for x in (v if isinstance(v, (list, tuple)) else [v]):
            if isinstance(x, str) and x != "-" and os.path.isfile(x):
                out.append((names.get(k, k), x))
    return out
