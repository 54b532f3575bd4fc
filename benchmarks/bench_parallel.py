"""Where the work runs (run by hand: ``python benchmarks/bench_parallel.py [--quick]``).

Reports, serial vs a 2-process pool vs a 2-worker dask ``LocalCluster`` (issue 24):

- a PDC of 10^6 realizations over five Table 4.1 parameters on 2000 frequencies (exact peaks),
  chunks of 2000 realizations;
- a 2000-candidate robust-design search (eq. 6.17, the Table 7.2 Kp set + one extra sample);
- for each: wall time, whether the result is bit-identical to the serial one, and the peak
  resident memory of each worker process (``ru_maxrss``, which includes the imports);
- the executor's overhead per task (2000 no-op tasks) and the cluster's start-up time;
- a projection (stated as such, not measured) of the time on 8 and 64 workers:
  ``serial compute / min(N, width) + tasks x overhead per task``, the overhead paid where the
  results come back; the search's width is its population (a generation waits for the last).

``--quick``: 10^5 realizations and 200 candidates. Figures only, never asserted.
"""

import argparse
import logging
import os
import resource
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from rths_design.design import DesignConstraints, optimize_design, rths_problem
from rths_design.io import load_system
from rths_design.parallel import map_ordered, worker_setup
from rths_design.plants import TABLE_4_1
from rths_design.rths import Partition
from rths_design.uncertainty import default_grid, performance_degradation_curve
from rths_design.uncertainty.plant_set import PlantSet, kp_set

EX = Path(__file__).resolve().parents[1] / "examples"
PARAMS = ("Kp", "tau_v", "beta_e", "m", "k")


def _rss_mb(_=None):
    time.sleep(0.05)               # so that every worker takes one
    return os.getpid(), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _noop(x):
    return x


def _peak_memory(ex, cluster):
    if cluster is not None:
        return sorted(v for _, v in cluster.run(_rss_mb).values())
    seen = dict(map_ordered(_rss_mb, range(8), ex))
    return sorted(seen.values())


def _pdc(n, ex):
    return performance_degradation_curve(TABLE_4_1, PARAMS, [1.0], samples=n, seed=7, chunk=2000,
                                         f_hz=default_grid(2000), executor=ex)


def _search_problem():
    G = load_system(EX / "frame_eq6_17.toml")
    s = kp_set(G, 0.83, 1.17, 5)
    s = PlantSet(labels=s.labels, plants=s.plants, design_family=s.design_family, design_range=s.design_range,
                 extra_delay_samples=(1,))
    return rths_problem(G, Partition.table_7_1, np.arange(1.0, 51.0), plant_set=s,
                        requirements={"nominal": 35.0, "set": 20.0, "delay": 15.0},
                        constraints=DesignConstraints(max_tracking_error_pct=4.5))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    n_real, budget = (10 ** 5, 200) if args.quick else (10 ** 6, 2000)
    import distributed

    problem = _search_problem()
    jobs = {"pdc": lambda ex: _pdc(n_real, ex),
            "search": lambda ex: optimize_design(problem, budget=budget, seed=0, executor=ex)}
    same = {"pdc": lambda a, b: np.array_equal(a.msg, b.msg) and np.array_equal(a.worst_factors, b.worst_factors),
            "search": lambda a, b: a.evaluation.settings == b.evaluation.settings and a.history == b.history}
    tasks = {"pdc": n_real // 2000, "search": None}
    results, times, memory, overhead = {}, {}, {}, {}
    worker_setup()                                  # the serial run with one BLAS thread too
    for name, job in jobs.items():
        t0 = time.perf_counter()
        results[(name, "serial")] = job(None)
        times[(name, "serial")] = time.perf_counter() - t0
    memory["serial"] = [resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0]

    def measure(where, ex, cluster=None):
        map_ordered(_noop, range(4), ex)            # the workers started
        for name, job in jobs.items():
            t0 = time.perf_counter()
            results[(name, where)] = job(ex)
            times[(name, where)] = time.perf_counter() - t0
        memory[where] = _peak_memory(ex, cluster)
        t0 = time.perf_counter()
        map_ordered(_noop, range(2000), ex)
        overhead[where] = (time.perf_counter() - t0) / 2000

    with ProcessPoolExecutor(2, initializer=worker_setup) as pool:
        measure("pool", pool)
    t0 = time.perf_counter()
    from rths_design._dask_setup import WorkerSetup
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=logging.ERROR)
    client = distributed.Client(cluster)
    client.register_plugin(WorkerSetup(), name="rths-design-setup")
    start = time.perf_counter() - t0
    try:
        measure("cluster", client, client)
    finally:
        client.close()
        cluster.close()
    tasks["search"] = results[("search", "serial")].evaluations
    print(f"PDC: {n_real} realizations x 5 parameters ({', '.join(PARAMS)}), 2000 frequencies, "
          f"{tasks['pdc']} chunks of 2000; search: budget {budget}, {tasks['search']} candidates evaluated "
          f"(eq. 6.17, Kp set + 1 sample; differential evolution stops early when every member of its "
          f"population scores the same)")
    print("job     executor           wall (s)   bit-identical   peak RSS per process (MB)")
    for name in jobs:
        for where, label in (("serial", "serial"), ("pool", "2-process pool"), ("cluster", "2-worker cluster")):
            ok = "--" if where == "serial" else str(same[name](results[(name, "serial")], results[(name, where)]))
            mem = ", ".join(f"{m:.0f}" for m in memory[where])
            print(f"{name:7s} {label:18s} {times[(name, where)]:8.2f}   {ok:13s}   {mem}")
    print(f"overhead per task (2000 no-op tasks): pool {overhead['pool'] * 1e3:.2f} ms, "
          f"cluster {overhead['cluster'] * 1e3:.2f} ms; cluster start-up {start:.1f} s")
    r = results[("search", "serial")]
    pop = max(1, round(r.evaluations / (len(r.history) + 1)))
    print("projection (not measured): serial compute / min(N, parallel width) + tasks x the cluster's "
          "overhead per task")
    def n_tasks(name, w):               # the PDC groups its chunks about eight tasks a worker
        if name == "search":
            return tasks["search"]
        per = max(1, tasks["pdc"] // (8 * w))
        return -(-tasks["pdc"] // per)

    for name, width in (("pdc", tasks["pdc"]), ("search", pop)):
        compute = times[(name, "serial")]
        proj = ", ".join(f"{w} workers {compute / min(w, width) + n_tasks(name, w) * overhead['cluster']:.1f} s "
                         f"({n_tasks(name, w)} tasks)" for w in (8, 64))
        note = f" (a generation of {pop} candidates is the search's width)" if name == "search" else ""
        print(f"  {name}: {proj}{note}")


if __name__ == "__main__":
    main()
