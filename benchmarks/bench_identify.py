"""Speed of identification (run by hand: ``python benchmarks/bench_identify.py``).

Reports: a 4-pole fit to 2,000 frequency points of eq. (6.14) (with 1% noise),
the same with the delay grid search (0-5 ms), ``identify --poles 10 --zeros 4`` on
the FRF of a 0.5 s record (more poles than the data hold: the refinement runs to
its 2,000-evaluation cap; the CLI call after import), the FRF estimate of a 60 s
record at 1024 Hz, ERA on 800 samples of the two-floor frame, and the
Bouc-Wen fit of four 1.6 s tests. Best of several runs; figures only.
"""

import contextlib
import io
import tempfile
from pathlib import Path

import numpy as np
from _timing import best_of

from rths_design.cli import main as cli_main
from rths_design.identify import BoucWenTest, era, estimate_frf, fit_bouc_wen, fit_rational, white_noise_test
from rths_design.io import load_system
from rths_design.lti import frequency_response
from rths_design.plants import TABLE_9_1, simulate_damper

EX = Path(__file__).resolve().parents[1] / "examples"



def main():
    G = load_system(EX / "spring_eq6_14.toml")
    f = np.geomspace(0.5, 200.0, 2000)
    rng = np.random.default_rng(0)
    H = frequency_response(G, f)[0, 0] * (1 + 0.01 * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)))
    print(f"4-pole fit, 2,000 points: {best_of(lambda: fit_rational(f, H, 4)) * 1e3:.0f} ms")
    Hd = H * np.exp(-2j * np.pi * f * 2e-3)
    t = best_of(lambda: fit_rational(f, Hd, 4, delay_max_s=5e-3), repeat=1)
    print(f"4-pole fit + delay grid 0-5 ms (101 points), 2,000 points: {t:.2f} s")
    with tempfile.TemporaryDirectory() as d, contextlib.redirect_stdout(io.StringIO()):
        rec0 = str(Path(d) / "r0.csv")
        cli_main(["excite", str(EX / "spring_eq6_14.toml"), "--out", rec0, "--duration", "0.5"])
        t = best_of(lambda: cli_main(["identify", rec0, "--poles", "10", "--zeros", "4"]), repeat=1)
    print(f"identify --poles 10 --zeros 4 on a 0.5 s excite record (after import): {t:.2f} s", flush=True)
    rec = white_noise_test(G, duration=60.0)
    t = best_of(lambda: estimate_frf(rec.commands()[0], rec.measured(), rec.fs))
    print(f"FRF (H1, Welch) of a 60 s record at 1024 Hz: {t * 1e3:.0f} ms")
    Y = np.array([[np.exp(-0.02 * k) * np.cos(0.3 * k), np.exp(-0.01 * k) * np.cos(0.9 * k)] for k in range(800)])
    print(f"ERA, 800 samples x 2 outputs, order 4: {best_of(lambda: era(Y, 1 / 2048, order=4)) * 1e3:.0f} ms")
    fs = 256.0
    tt = np.arange(0, 1.6, 1 / fs)
    w = 2 * np.pi * 2.5
    x, xd = 0.2 * np.sin(w * tt), 0.2 * w * np.cos(w * tt)
    tests = [BoucWenTest(tt, x, xd, v, simulate_damper(TABLE_9_1, tt, x, xd, v)) for v in (0.0, 1.0, 2.0, 3.0)]
    start = TABLE_9_1.from_array(TABLE_9_1.as_array() * 1.2).with_(A=TABLE_9_1.A, n=2.0, x0=0.0)
    t = best_of(lambda: fit_bouc_wen(tests, start), repeat=1)
    print(f"Bouc-Wen fit, 4 tests x 1.6 s at 256 Hz, 11 parameters: {t:.1f} s")


if __name__ == "__main__":
    main()
