"""``python -m studies NAME|all [--quick] [--out DIR]``."""

import argparse
import sys
from pathlib import Path

from . import STUDIES


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m studies")
    p.add_argument("name", choices=sorted(STUDIES) + ["all"])
    p.add_argument("--quick", action="store_true", help="reduced settings (as in the test suite)")
    p.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "reports"))
    args = p.parse_args(argv)
    names = sorted(STUDIES) if args.name == "all" else [args.name]
    for name in names:
        result = STUDIES[name].run(Path(args.out), quick=args.quick)
        print(f"{name}: wrote {result['report']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
