"""``python -m studies NAME|all [--quick] [--out DIR] [--workers N] [--check]``.

``--check`` regenerates the reports into a scratch directory and compares every file with
``reports/`` (text line by line, figures byte for byte): exit 1 and the differences when a
study no longer reproduces its committed report.
"""

import argparse
import difflib
import inspect
import sys
import tempfile
from pathlib import Path

from tqdm import tqdm

from rths_design.exceptions import InputError
from rths_design.parallel import _scheduler_spec, open_executor

from . import STUDIES


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m studies")
    p.add_argument("name", choices=sorted(STUDIES) + ["all"])
    p.add_argument("--quick", action="store_true", help="reduced settings (as in the test suite)")
    p.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "reports"))
    p.add_argument("--workers", type=int, default=1,
                   help="processes for the studies' sweeps and searches (default 1: serial)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run them on a dask.distributed scheduler instead: local:N or tcp://host:port "
                        "(default $RTHS_DESIGN_SCHEDULER when --workers is 1)")
    p.add_argument("--check", action="store_true",
                   help="regenerate into a scratch directory and compare with --out (nothing is written there)")
    args = p.parse_args(argv)
    try:
        _scheduler_spec(args.workers, args.scheduler)
    except InputError as exc:
        p.error(str(exc))
    names = sorted(STUDIES) if args.name == "all" else [args.name]
    try:
        if args.check:
            with tempfile.TemporaryDirectory() as scratch:
                _run(names, Path(scratch), args)
                return _compare(names, Path(scratch), Path(args.out))
        _run(names, Path(args.out), args)
    except InputError as exc:             # a scheduler that cannot be reached, and the like
        p.error(str(exc))
    return 0


def _run(names, out: Path, args) -> None:
    with open_executor(args.workers, args.scheduler, debug=True) as pool:
        for name in tqdm(names, desc="studies", unit="study", disable=len(names) == 1):
            run = STUDIES[name].run
            kwargs = {"executor": pool} if "executor" in inspect.signature(run).parameters else {}
            result = run(out, quick=args.quick, **kwargs)
            tqdm.write(f"{name}: wrote {result['report']}")


def _compare(names, new: Path, old: Path) -> int:
    """Print what differs between the regenerated reports and the committed ones; 0 if nothing."""
    bad = 0
    for name in names:
        a, b = old / name, new / name
        files = sorted({p.name for p in a.glob("*")} | {p.name for p in b.glob("*")})
        for f in files:
            if not (a / f).exists() or not (b / f).exists():
                print(f"{name}/{f}: only in {'the new' if (b / f).exists() else 'the committed'} reports")
                bad += 1
            elif f.endswith(".md"):
                diff = list(difflib.unified_diff((a / f).read_text().splitlines(), (b / f).read_text().splitlines(),
                                                 f"reports/{name}/{f}", f"regenerated/{name}/{f}", lineterm="", n=0))
                if diff:
                    print("\n".join(diff))
                    bad += 1
            elif (a / f).read_bytes() != (b / f).read_bytes():
                print(f"{name}/{f}: the figure differs")
                bad += 1
    print(f"{len(names)} studies checked: " + (f"{bad} file(s) differ" if bad else "every report reproduced"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
