"""The ``rths-design`` entry point: the parser, dispatch to one command module, exit codes.

Only the chosen command's module is imported (``rths_design.cli.<command>``),
so ``rths-design --help`` and a command's ``--help`` do not load the numerical
libraries of the others. Each command module holds ``HELP``, ``add_arguments``
and ``run(args) -> int``.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import sys
import traceback
import warnings

from .. import __version__
from ..exceptions import ExecutionError, InputError, NumericalError
from ._parser import FILE_OUTPUT_ARGS, Parser, input_files, labels, output_files

__all__ = ["main", "run", "COMMANDS"]

#: Command -> one-line help (the module is ``rths_design.cli.<command>``).
COMMANDS = {
    "info": "summarize a plant file: poles, natural frequencies, DC gain, equivalent delay",
    "convert": "convert a system file between .toml, .json and .mat",
    "design": "design, verify and export an outer-loop tracking controller for PLANT "
              "(H-infinity loop shaping, seed Ch. 6 and 8)",
    "identify": "fit a plant with fixed numbers of poles and zeros to measured records "
                "(FRF, SK + stable NLS, optional delay)",
    "pdc": "performance degradation curve of physical parameter(s) (seed Sec. 4.2, Fig. 4.7)",
    "analyze": "predict RTHS stability limits and errors of a partition before the test (seed Ch. 3, 7, 8)",
    "simulate": "run the RTHS loop in the time domain for a ground motion (seed Ch. 7-8)",
    "diagnose": "find where a model and measured records disagree, name the missing effect, add it and "
                "show the gap shrink",
    "export": "write a controller as C99 code for a real-time target or as Simulink Discrete State-Space "
              "parameters (.mat)",
    "excite": "a dry run of an identification test: white noise through the model, written as a record",
}


def _module(command: str):
    return importlib.import_module(f".{command}", __package__)


def _parser(command: str | None) -> Parser:
    p = Parser(prog="rths-design",
               description="Design, verify and debug actuator tracking controllers for real-time hybrid "
                           "simulation (units: as in your files; the seed uses in, lbf, s).")
    p.add_argument("--version", action="version", version=f"rths-design {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    p.labels = {}                       # dest -> how the user names it (--json, PLANT), for messages
    for name, text in COMMANDS.items():
        sp = sub.add_parser(name, help=text, description=text)
        if name == command:
            _module(name).add_arguments(sp)
            p.labels = labels(sp)
    return p


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


#: Arguments that name an output file; one of them may be ``-`` (standard output).
OUTPUT_ARGS = FILE_OUTPUT_ARGS[:5]              # out, json, plot, csv, dest


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status instead of exiting.

    **Decisions**: the warnings of numpy, scipy and python-control are not shown
    (every number the CLI prints or writes has passed the toolbox's own checks;
    ``RTHS_DESIGN_DEBUG=1`` shows them); every output the command will write is
    checked before any work (:func:`rths_design.io.check_outputs`: it can be
    written, no two name one file, none names an input file), so a refusal writes
    nothing; an output named ``-`` goes to standard
    output, the summary then to standard error; Ctrl-C ends with one line and
    status 130; a closed pipe (``| head``) ends quietly with status 141.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 success, 2 bad input, 1 internal or numerical failure, 130 interrupted, 141 when the
        reader of the output went away (a closed pipe, quietly).

    Examples
    --------
    >>> main(["--version"])
    rths-design 0.1.0
    0
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    name = command if command in COMMANDS else None
    try:
        parser = _parser(name)
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help, --version and usage errors
            return int(exc.code or 0)
        if args.command is None:
            parser.print_help()
            return 2
        name = args.command
        return _run(args, parser.labels)
    except KeyboardInterrupt:
        print(f"rths-design{' ' + name if name else ''}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:                 # the reader went away (``| head``): stop quietly
        return _quiet_pipe()


def _run(args, names: dict) -> int:
    dashes = [k for k in OUTPUT_ARGS if getattr(args, k, None) == "-"]
    if len(dashes) > 1:
        print(f"rths-design {args.command}: error: only one output can be - (standard output), got "
              f"{', '.join('--' + k for k in dashes)}", file=sys.stderr)
        return 2
    import numpy as np  # here: --help loads no numerical library

    from ..io import check_outputs, set_stdout

    try:                                # every output checked before any work (and any progress bar)
        implicit = getattr(_module(args.command), "outputs", None)    # files written without a flag
        check_outputs(output_files(args, names) + (implicit(args) if implicit else []), input_files(args, names))
    except InputError as exc:
        print(f"rths-design {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2

    debug = bool(os.environ.get("RTHS_DESIGN_DEBUG"))
    real_stdout = sys.stdout
    try:
        with warnings.catch_warnings(), np.errstate(all="warn" if debug else "ignore"), \
                contextlib.redirect_stdout(sys.stderr if dashes else sys.stdout):
            if not debug:
                warnings.simplefilter("ignore")
            set_stdout(real_stdout if dashes else None)
            try:
                status = _module(args.command).run(args)
            finally:
                set_stdout(None)
        sys.stdout.flush()              # a closed pipe is found here, not at interpreter exit
        return status
    except InputError as exc:
        print(f"rths-design {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except NumericalError as exc:
        print(f"rths-design {args.command}: numerical failure: {_one_line(exc)}", file=sys.stderr)
        return 1
    except ExecutionError as exc:
        print(f"rths-design {args.command}: execution failure: {_one_line(exc)}", file=sys.stderr)
        return 1
    except (KeyboardInterrupt, BrokenPipeError):
        raise
    except Exception as exc:  # noqa: BLE001 - the last line of defence
        if debug:
            traceback.print_exc()
        print(f"rths-design {args.command}: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(set RTHS_DESIGN_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


def _quiet_pipe() -> int:
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 141


def run() -> None:  # pragma: no cover - console-script entry point
    """Console-script entry point (Ctrl-C always stops it: :mod:`rths_design.cli._interrupt`)."""
    from ._interrupt import install

    cancel = install(next((a for a in sys.argv[1:] if a in COMMANDS), ""))
    status = main()
    if cancel() and status == 0:        # a Ctrl-C that a library swallowed: not a success
        print("rths-design: interrupted", file=sys.stderr)
        status = 130
    sys.exit(status)
