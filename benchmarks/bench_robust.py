"""Speed of the RTHS-aware robust design (run by hand: ``python benchmarks/bench_robust.py``).

Reports: one Table 7.1 sampled sweep (50 frequencies + bisection) against the
early-stopping limit search; one candidate of the eq. 6.17 problem (design +
six scenario limits + chirp tracking error); and a 200-candidate search, serial
and with two worker processes (same seed, so the same design). Figures only.
"""

import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from _timing import best_of

from rths_design.design import SEED_SETTINGS, DesignConstraints, evaluate, optimize_design, rths_problem
from rths_design.io import load_system
from rths_design.rths import Partition, stability_limit, stability_sweep
from rths_design.synthesis import loopshape
from rths_design.uncertainty.plant_set import PlantSet, kp_set

EX = Path(__file__).resolve().parents[1] / "examples"



def main():
    G = load_system(EX / "frame_eq6_17.toml")
    K = loopshape(G).discrete
    f = np.arange(1.0, 51.0)
    print(f"Table 7.1 sweep, 50 frequencies + bisection: {best_of(lambda: stability_sweep(G, K, f)) * 1e3:.1f} ms")
    print(f"limit search (stops at the first unstable): {best_of(lambda: stability_limit(G, K, f)) * 1e3:.1f} ms")
    s = kp_set(G, 0.83, 1.17, 5)
    s = PlantSet(labels=s.labels, plants=s.plants, design_family=s.design_family, design_range=s.design_range,
                 extra_delay_samples=(1,))
    prob = rths_problem(G, Partition.table_7_1, f, plant_set=s,
                        requirements={"nominal": 35.0, "set": 20.0, "delay": 15.0},
                        constraints=DesignConstraints(max_tracking_error_pct=4.5))
    print(f"one candidate (design, 6 limits, chirp E_T): {best_of(lambda: evaluate(prob, SEED_SETTINGS)) * 1e3:.0f} ms")
    t0 = time.perf_counter()
    a = optimize_design(prob, budget=200, seed=0)
    t1 = time.perf_counter()
    with ProcessPoolExecutor(2) as pool:
        b = optimize_design(prob, budget=200, seed=0, executor=pool)
    t2 = time.perf_counter()
    same = a.evaluation.settings == b.evaluation.settings
    print(f"search, {a.evaluations} candidates: serial {t1 - t0:.1f} s, 2 workers {t2 - t1:.1f} s "
          f"(same design: {same}; score {a.evaluation.score:.3f})")


if __name__ == "__main__":
    main()
