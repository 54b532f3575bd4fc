"""The slow paths of issue 24, before and after, in one run (by hand:
``python benchmarks/bench_slow_paths.py [--before COMMIT]``).

The "before" tree is a ``git worktree`` of ``COMMIT`` (default 143969f, main before the issue's
work) in a scratch directory; each measurement runs in a fresh interpreter with the tree first on
``PYTHONPATH``, after one untimed warm-up (numba's cache, the OS's file cache). Both trees
analyze the same controller file (the bundled design, written once by the current tree).

- ``rths-design --help`` and ``rths-design info examples/frame_eq6_17.toml``: wall time of the
  whole command (interpreter start and imports included), best of 3;
- ``rths-design analyze`` on the bundled Table 7.1 partition: wall time, best of 3;
- ERA on 800 samples x 2 outputs at order 4: in-process, best of 5;
- the nonlinear actuator with every option on (3000 psi, spool limit, 15 lbf friction, 2 ms delay),
  10 s at 1024 Hz: the real-time factor, best of 2.

Figures only, never asserted.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

ERA = """
import time, numpy as np
from rths_design.identify import era
Y = np.array([[np.exp(-0.02 * k) * np.cos(0.3 * k), np.exp(-0.01 * k) * np.cos(0.9 * k)] for k in range(800)])
era(Y, 1 / 2048, order=4)
best = 1e9
for _ in range(5):
    t0 = time.perf_counter(); era(Y, 1 / 2048, order=4); best = min(best, time.perf_counter() - t0)
print(best)
"""
ACTUATOR = """
import time, numpy as np
from rths_design.plants import TABLE_4_1, NonlinearOptions, simulate_actuator
fs, seconds = 1024.0, 10.0
t = np.arange(int(fs * seconds)) / fs
u = 0.05 * np.random.default_rng(0).standard_normal(t.size)
full = TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(supply_pressure=3000.0, spool_limit=0.05,
                                 coulomb_force=15.0, friction_velocity=0.05, input_delay=2e-3))
simulate_actuator(full, t[:64], u[:64])
best = 1e9
for _ in range(2):
    t0 = time.perf_counter(); simulate_actuator(full, t, u); best = min(best, time.perf_counter() - t0)
print(seconds / best)
"""


def _env(tree: Path) -> dict:
    return {**os.environ, "PYTHONPATH": str(tree), "PYTHONDONTWRITEBYTECODE": ""}


def _wall(tree: Path, argv, cwd, repeat=3) -> float:
    cmd = [sys.executable, "-m", "rths_design", *argv]
    subprocess.run(cmd, cwd=cwd, env=_env(tree), capture_output=True, check=True)        # warm-up
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=cwd, env=_env(tree), capture_output=True, check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def _script(tree: Path, code: str, cwd) -> float:
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=_env(tree), capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def _which(tree: Path, cwd) -> str:
    out = subprocess.run([sys.executable, "-c", "import rths_design; print(rths_design.__file__)"], cwd=cwd,
                         env=_env(tree), capture_output=True, text=True, check=True)
    return out.stdout.strip()


def measure(tree: Path, ctrl: Path, cwd: Path) -> dict:
    ex = tree / "examples"
    return {
        "rths-design --help (s)": _wall(tree, ["--help"], cwd),
        "rths-design info (s)": _wall(tree, ["info", str(ex / "frame_eq6_17.toml")], cwd),
        "rths-design analyze, Table 7.1 partition (s)": _wall(
            tree, ["analyze", str(ex / "frame_eq6_17.toml"), "--controller", str(ctrl), "--partition",
                   str(ex / "partition_table7_1.toml")], cwd),
        "ERA, 800 samples, order 4 (ms)": 1e3 * _script(tree, ERA, cwd),
        "actuator, every option, 1024 Hz (x real time)": _script(tree, ACTUATOR, cwd),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", default="143969f", help="the commit measured as 'before'")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        before = scratch / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(before), args.before],
                       check=True, capture_output=True)
        try:
            ctrl = scratch / "k.json"
            subprocess.run([sys.executable, "-m", "rths_design", "design", str(ROOT / "examples" / "frame_eq6_17.toml"),
                            "--out", str(ctrl)], cwd=scratch, env=_env(ROOT), capture_output=True, check=True)
            for tree in (before, ROOT):
                assert Path(_which(tree, scratch)).is_relative_to(tree), f"{tree} is not the tree imported"
            rows = {"before": measure(before, ctrl, scratch), "after": measure(ROOT, ctrl, scratch)}
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(before)],
                           capture_output=True)
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    print(f"slow paths: before = {args.before}, after = {head} (the working tree)")
    print(f"{'':48s} {'before':>10s} {'after':>10s}")
    for k in rows["before"]:
        print(f"{k:48s} {rows['before'][k]:10.3g} {rows['after'][k]:10.3g}")


if __name__ == "__main__":
    main()
