"""Speed of the design a lab would run (issue 20; by hand: ``python benchmarks/bench_twodof.py``).

The eq. 6.17 problem of ``design --optimize`` with the Table 7.2 set (five Kp members and one extra
sample) under the hardware defaults: one candidate with one and with two degrees of freedom
(design, six scenario limits, the chirp, both command gains), the check in time, and the
600-candidate two-degree-of-freedom search on two worker processes (same seed as serial: the
same design, checked on the chosen settings), with and without the Pareto front's measurements.
Figures only.
"""

import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from _timing import best_of

from rths_design.design import DesignConstraints, evaluate, optimize_design, rths_problem, verify_in_time
from rths_design.io import el_centro, load_system, read_uncertainty
from rths_design.rths import Partition

EX = Path(__file__).resolve().parents[1] / "examples"


def main():
    G = load_system(EX / "frame_eq6_17.toml")
    pset = read_uncertainty(EX / "uncertainty_kp_table7_2.toml", G)
    cons = DesignConstraints.from_table(pset.constraints, hardware=True)
    f = np.arange(1.0, 51.0)
    probs = {s: rths_problem(G, Partition.table_7_1, f, plant_set=pset, constraints=cons, structure=s)
             for s in ("1dof", "2dof")}
    ff = {"ff_weight": 0.9, "ff_rolloff_hz": 230.0, "ff_lead_ms": 2.9}
    for s, p in probs.items():
        settings = ff if s == "2dof" else {}
        t = best_of(lambda: evaluate(p, settings, measure_all=True))
        print(f"one candidate, {s} (design, {len(p.scenarios)} limits, chirp, both gains): {t * 1e3:.0f} ms")
    p = probs["2dof"]
    timings = {}
    for pareto in (False, True):
        with ProcessPoolExecutor(2) as pool:
            t0 = time.perf_counter()
            r = optimize_design(p, budget=600, seed=0, executor=pool, pareto=pareto)
            timings[pareto] = (time.perf_counter() - t0, r)
    (t_plain, r), (t_par, rp) = timings[False], timings[True]
    print(f"2dof search, {r.evaluations} candidates on 2 workers: {t_plain:.1f} s "
          f"({t_plain / r.evaluations * 1e3:.0f} ms per candidate); with --pareto {t_par:.1f} s, "
          f"{len(rp.pareto)} designs on the front; same design: {r.evaluation.settings == rp.evaluation.settings}")
    t0 = time.perf_counter()
    checks = verify_in_time(p, r.design.discrete, r.evaluation.limits, el_centro())
    print(f"check in time ({len(checks)} runs, 20 s each at 1024 Hz, tick loop): {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
