"""Speed of the loop-shaping design (run by hand: ``python benchmarks/bench_synthesis.py``).

Reports, for the SISO frame plant (seed eq. 6.17) and the 2x2 two-floor plant
(eq. 8.4 with target eq. 8.5): the NCF synthesis call alone (``ncfsyn`` on the
shaped plant), the whole verified design (``loopshape``: pre-compensator,
synthesis, every check, Tustin), the whole command line
(``rths-design design`` in a fresh interpreter, imports included), and a
40-frequency sampled RTHS stability sweep. Best of several runs; figures
only, never asserts.
"""

import functools
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from _timing import best_of

from rths_design.io import load_system
from rths_design.rths import sampled_stability
from rths_design.synthesis import inverse_precompensator, loopshape, ncfsyn, seed_target

EX = Path(__file__).resolve().parents[1] / "examples"


best_of = functools.partial(best_of, repeat=5)


def main():
    cases = {
        "eq. 6.17 (SISO)": (EX / "frame_eq6_17.toml", None),
        "eq. 8.4 (2x2)": (EX / "two_floor_eq8_4.toml", EX / "target_eq8_5.toml"),
    }
    for label, (plant, target) in cases.items():
        G = load_system(plant)
        Gd = load_system(target, "target") if target else seed_target()
        pre = inverse_precompensator(G, Gd, 400.0)
        t_syn = best_of(lambda: ncfsyn(G, W1=pre.W))
        t_des = best_of(lambda: loopshape(G, Gd))
        with tempfile.TemporaryDirectory() as tmp:
            argv = [sys.executable, "-m", "rths_design", "design", str(plant), "--out",
                    str(Path(tmp) / "k.json")] + (["--target", str(target)] if target else [])
            t_cli = best_of(lambda: subprocess.run(argv, check=True, capture_output=True), repeat=3)
        d = loopshape(G, Gd)
        print(f"{label}: ncfsyn {t_syn * 1e3:.1f} ms; loopshape (verified, exported) "
              f"{t_des * 1e3:.1f} ms; CLI command {t_cli:.2f} s; controller {d.order} states")
    G = load_system(EX / "frame_eq6_17.toml")
    d = loopshape(G)
    t_rths = best_of(lambda: sampled_stability(G, d.discrete, np.arange(1.0, 41.0)), repeat=3)
    print(f"sampled RTHS stability, 40 reference frequencies (Table 7.1): {t_rths * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
