"""Exported C controllers: accuracy against the Python step and time per step (run by hand:
``python benchmarks/bench_ccode.py``; needs a C compiler, ``$CC`` or ``cc``).

Designs the eq. (6.17) SISO default controller (10 states), the eq. (8.4) MIMO controller (32 states)
and a robust-design optimum (``design --optimize``, full budget), exports each with ``rths-design
export --c`` in double and in float, compiles it with ``-O2`` and reports:

- accuracy over 10^5 steps of white-noise and tracking-chirp inputs (tests/test_ccode.py's): the
  double code's largest error relative to the largest command, and the float code's RMS error
  against the rounding error its realization predicts;
- time per step (ns), the best of 5 runs of 10^6 steps in a C loop (``clock()``), against the loop
  budgets at 1024 Hz (977 us) and 4096 Hz (244 us).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from cli_in_process import run_main  # noqa: E402
from test_ccode import CFLAGS, _compile, _inputs, _run  # noqa: E402

from rths_design.io import read_c, read_controller  # noqa: E402
from rths_design.lti import dlsim  # noqa: E402
from rths_design.synthesis import rounding_error  # noqa: E402

EX = Path(__file__).resolve().parents[1] / "examples"
CC = os.environ.get("CC") or shutil.which("cc")
TIMED_STEPS = 1_000_000

TIMER = r"""
#include <stdio.h>
#include <time.h>
#include "{name}.h"
#define M 1024
int main(void)
{{
    static {name}_real xd[M][{up}_NACT], xm[M][{up}_NACT];
    {name}_real xc[{up}_NACT];
    volatile double sink = 0;
    long k, steps = {steps};
    int i, r;
    double best = 1e300;
    for (k = 0; k < M; k++)
        for (i = 0; i < {up}_NACT; i++) {{
            xd[k][i] = ({name}_real)(0.1 * ((k * 7919 + i * 104729) % 2000 - 1000) / 1000.0);
            xm[k][i] = ({name}_real)(0.9 * xd[(k + M - 3) % M][i]);
        }}
    for (r = 0; r < 5; r++) {{
        clock_t t0 = clock();
        {name}_init();
        for (k = 0; k < steps; k++) {{
            {name}_step(xd[k % M], xm[k % M], xc);
            sink += xc[0];
        }}
        double t = (double)(clock() - t0) / CLOCKS_PER_SEC;
        if (t < best) best = t;
    }}
    printf("%.3f\n", best / steps * 1e9);
    return sink != sink;
}}
"""


def _design(d: Path, name: str, *argv) -> Path:
    rc, out, err = run_main(["design", *argv, "--out", f"{name}.json"], d)
    if rc:
        raise SystemExit(err)
    return d / f"{name}.json"


def main():
    if CC is None:
        raise SystemExit("no C compiler ($CC or cc)")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        cases = {
            "siso": _design(d, "siso", str(EX / "frame_eq6_17.toml")),
            "mimo": _design(d, "mimo", str(EX / "two_floor_eq8_4.toml")),
            "robust": _design(d, "robust", str(EX / "frame_eq6_17.toml"), "--optimize", "--partition",
                              str(EX / "partition_table7_1.toml"), "--uncertainty",
                              str(EX / "uncertainty_kp_table7_2.toml"), "--seed", "0"),
        }
        print(f"compiler: {subprocess.run([CC, '--version'], capture_output=True, text=True).stdout.splitlines()[0]}; "
              f"flags {' '.join(CFLAGS)}")
        for case, path in cases.items():
            K = read_controller(path).system
            p = K.noutputs
            for precision in ("double", "float"):
                out_dir = d / f"{case}_{precision}"
                rc, out, err = run_main(["export", str(path), "--c", str(out_dir), "--name", case,
                                         *(["--float"] if precision == "float" else [])], d)
                if rc:
                    raise SystemExit(err)
                exe = _compile(out_dir, case)
                exported = read_c(out_dir / f"{case}.h").system
                parts = []
                for kind in ("random", "chirp"):
                    u = _inputs(p, kind)
                    ref = dlsim(K.A, K.B, K.C, K.D, u)
                    y = _run(exe, u)
                    if precision == "double":
                        parts.append(f"{kind} max error {np.max(np.abs(y - ref)) / np.max(np.abs(ref)):.2e}")
                    else:
                        meas = np.sqrt(np.sum((y - ref) ** 2) / np.sum(ref ** 2))
                        pred = rounding_error(exported, u, "float")
                        parts.append(f"{kind} RMS error {meas:.2e} (predicted {pred:.2e})")
                (out_dir / "timer.c").write_text(TIMER.format(name=case, up=case.upper(), steps=TIMED_STEPS))
                r = subprocess.run([CC, *CFLAGS, "timer.c", f"{case}.c", "-o", "timer"], cwd=out_dir,
                                   capture_output=True, text=True)
                if r.returncode:
                    raise SystemExit(r.stderr)
                ns = float(subprocess.run([str(out_dir / "timer")], capture_output=True, text=True).stdout)
                form = read_c(out_dir / f"{case}.h").design["realization"]
                print(f"{case} ({K.nstates} states, {p} actuator(s)), {precision}, {form}: {'; '.join(parts)}; "
                      f"{ns:.0f} ns per step = {ns / 976.5625e3 * 100:.3f}% of the 1024 Hz budget, "
                      f"{ns / 244.140625e3 * 100:.3f}% of 4096 Hz")


if __name__ == "__main__":
    main()
