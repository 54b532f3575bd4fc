"""``python -m studies NAME|all [--quick] [--out DIR] [--workers N]``."""

import argparse
import inspect
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from tqdm import tqdm

from rths_design.design import limit_blas_threads

from . import STUDIES


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m studies")
    p.add_argument("name", choices=sorted(STUDIES) + ["all"])
    p.add_argument("--quick", action="store_true", help="reduced settings (as in the test suite)")
    p.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "reports"))
    p.add_argument("--workers", type=int, default=1,
                   help="processes for the studies' sweeps and searches (default 1: serial)")
    args = p.parse_args(argv)
    if not 1 <= args.workers <= 64:
        p.error(f"--workers must be 1-64, got {args.workers}")
    names = sorted(STUDIES) if args.name == "all" else [args.name]
    pool = ProcessPoolExecutor(args.workers, initializer=limit_blas_threads, initargs=(1,)) \
        if args.workers > 1 else None
    try:
        for name in tqdm(names, desc="studies", unit="study", disable=len(names) == 1):
            run = STUDIES[name].run
            kwargs = {"executor": pool} if "executor" in inspect.signature(run).parameters else {}
            result = run(Path(args.out), quick=args.quick, **kwargs)
            tqdm.write(f"{name}: wrote {result['report']}")
    finally:
        if pool is not None:
            pool.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
