"""Where the work runs (issue 24): the same numbers serial, on a process pool and on a dask
LocalCluster, a killed worker that changes nothing, and the command line's ``--scheduler``.

The cluster is a 2-worker ``LocalCluster`` of single-threaded processes, started once for the
module (about 3 s); the comparisons are exact (``==`` on every float), not approximate.
"""

from __future__ import annotations

import os
import signal
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from cli_in_process import run_main

from rths_design.exceptions import ExecutionError, InputError, ParameterError
from rths_design.parallel import SCHEDULER_ENV, map_ordered, open_executor, worker_setup
from rths_design.plants import TABLE_4_1
from rths_design.uncertainty import default_grid, performance_degradation_curve

distributed = pytest.importorskip("distributed", reason="dask.distributed is the test extra's (pip install '.[test]')")
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def cluster():
    import logging

    from rths_design._dask_setup import WorkerSetup

    lc = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=logging.CRITICAL)
    client = distributed.Client(lc)
    client.register_plugin(WorkerSetup(), name="rths-design-setup")
    yield client
    client.close()
    lc.close()


@pytest.fixture(scope="module")
def pool():
    with ProcessPoolExecutor(2, initializer=worker_setup) as ex:
        yield ex


def _pdc(executor=None, progress=False, grid=2000):
    return performance_degradation_curve(TABLE_4_1, ("m", "Kp", "k"), [0.2, 0.6, 1.0], samples=6000, seed=5,
                                         chunk=500, f_hz=default_grid(grid), executor=executor, progress=progress)


def _same_pdc(a, b):
    return (np.array_equal(a.msg, b.msg) and np.array_equal(a.worst_factors, b.worst_factors)
            and np.array_equal(a.unstable, b.unstable) and a.nominal_peak == b.nominal_peak)


def test_map_ordered_keeps_the_order_and_chunks():
    jobs = list(range(-7, 13))
    seen = []
    with ThreadPoolExecutor(3) as ex:
        out = map_ordered(abs, jobs, ex, chunksize=3, window=2, progress=lambda d, n: seen.append((d, n)))
    assert out == [abs(j) for j in jobs]
    assert seen[-1] == (7, 7) and [d for d, _ in seen] == list(range(1, 8))
    assert map_ordered(abs, [], None) == []
    with pytest.raises(ParameterError, match="chunksize"):
        map_ordered(abs, jobs, None, chunksize=0)
    with pytest.raises(ParameterError, match="executor"):
        map_ordered(abs, jobs, "tcp://host:1")


def _fails_at_three(x):
    if x == 3:
        raise ValueError("three")
    return x


def test_map_ordered_raises_the_items_own_error():
    with ThreadPoolExecutor(2) as ex, pytest.raises(ValueError, match="three"):
        map_ordered(_fails_at_three, range(8), ex)


def _die_at_two(x):
    if x == 2:
        os.kill(os.getpid(), signal.SIGKILL)
    return x


def _bad_parameter_at(x):
    if x == 2:
        raise ParameterError("tau_v", f"must be positive, got {-x}")
    return x


def test_a_workers_own_error_arrives_as_itself(pool):
    """A ParameterError raised in a pool worker reaches the caller as that error (it unpickles),
    not as a dead pool."""
    with pytest.raises(ParameterError, match="got -2$"):
        map_ordered(_bad_parameter_at, range(12), pool, window=12)


def test_a_dead_pool_worker_is_an_execution_error_not_a_wrong_result():
    with ProcessPoolExecutor(2) as ex, pytest.raises(ExecutionError, match="worker process died"):
        map_ordered(_die_at_two, range(6), ex)


def test_pdc_bit_identical_serial_pool_and_cluster(pool, cluster):
    serial = _pdc()
    assert _same_pdc(serial, _pdc(pool))
    assert _same_pdc(serial, _pdc(cluster))                       # the Client itself
    assert _same_pdc(serial, _pdc(cluster.get_executor()))        # or its executor


def _kill_a_busy_worker(client) -> int:
    """SIGKILL the worker process that is running tasks (any, if none is); its pid."""
    busy = [addr for addr, keys in client.processing().items() if keys] or list(client.scheduler_info()["workers"])
    pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
    os.kill(pid, signal.SIGKILL)
    return pid


def _replaced(client, pid, timeout=60.0) -> bool:
    """Whether two workers run again and neither is the killed process (polled: the scheduler may
    still list the dead worker for a moment)."""
    import time

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            pids = set(client.run(os.getpid).values())
        except Exception:  # noqa: BLE001 - a worker listed but gone: ask again
            pids = set()
        if len(pids) == 2 and pid not in pids:
            return True
        time.sleep(0.2)
    return False


def test_a_killed_cluster_worker_changes_nothing_in_the_pdc(cluster):
    """A worker killed (SIGKILL) while the PDC runs: the nanny restarts it, the scheduler re-runs
    its tasks, and the curve is the serial one bit for bit."""
    serial = _pdc(grid=20000)
    killed = []

    def kill_one(done, total):
        if done == 2 and not killed:
            killed.append((done, total, _kill_a_busy_worker(cluster)))

    got = _pdc(cluster, progress=kill_one, grid=20000)
    assert killed and killed[0][0] < killed[0][1]                  # killed mid-job
    assert _same_pdc(serial, got)
    assert _replaced(cluster, killed[0][2])                        # a new process took its place


def _small_search():
    import control

    from rths_design.design import KNOBS, DesignConstraints, rths_problem
    from rths_design.rths import Partition

    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    return rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0},
                        constraints=DesignConstraints(chirp_s=2.0),
                        knobs={k: KNOBS[k] for k in ("bandwidth_hz", "gamma_factor")})


def test_robust_design_bit_identical_serial_pool_and_cluster_and_a_killed_worker(pool, cluster):
    """The search serial, on the pool, on the cluster, and on the cluster with a worker killed
    while a later generation's eight candidates run (the first moment after the first generation
    that the scheduler reports tasks processing)."""
    import threading

    from rths_design.design import optimize_design

    problem = _small_search()
    runs = [optimize_design(problem, budget=32, popsize=8, seed=3, executor=ex) for ex in (None, pool, cluster)]
    killed, timers, busy = [], [], []

    def kill():
        # as soon as a later generation's candidates run (polled: a fast machine finishes a
        # generation within any fixed delay)
        import time

        end = time.monotonic() + 10.0
        while not any(cluster.processing().values()) and time.monotonic() < end:
            time.sleep(0.002)
        busy.append(any(cluster.processing().values()))
        killed.append(_kill_a_busy_worker(cluster))

    def kill_in_generation_two(generation, generations, best):
        if generation == 1:
            timers.append(threading.Timer(0.0, kill))
            timers[0].start()

    runs.append(optimize_design(problem, budget=32, popsize=8, seed=3, executor=cluster,
                                progress=kill_in_generation_two))
    timers[0].join()
    assert killed and busy == [True], "the kill must land while candidates run"
    assert _replaced(cluster, killed[0])
    for r in runs[1:]:
        assert r.evaluation.settings == runs[0].evaluation.settings
        assert r.evaluation.limits == runs[0].evaluation.limits and r.history == runs[0].history


@pytest.mark.slow          # 25 s; the PDC and search tests above run the same machinery by default
def test_diagnosis_rows_bit_identical_serial_pool_and_cluster(pool, cluster):
    """The campaign's rows serial, on the pool, and on the cluster with the worker that runs the
    second case killed when the first is done."""
    from rths_design.diagnose.campaign import campaign_cases, run_campaign

    cases = campaign_cases(kinds=["coulomb_friction"], magnitudes=(2,), seeds=(0,), pairs=(), clean=2,
                           outside=False)
    killed, busy = [], []

    def kill_after_the_first(done, total):
        if done == 1 and not killed:
            busy.append(any(cluster.processing().values()))
            killed.append(_kill_a_busy_worker(cluster))

    rows = [run_campaign(cases, executor=ex, progress=False) for ex in (None, pool)]
    rows.append(run_campaign(cases, executor=cluster, progress=kill_after_the_first))
    assert killed and busy == [True], "the kill must land while a case runs"
    assert _replaced(cluster, killed[0])
    assert rows[0] == rows[1] == rows[2]
    assert [r["right"] for r in rows[0]] == [True, True, True]


def test_analyze_sweep_identical_on_a_cluster(cluster):
    import control

    from rths_design.rths import Partition, stability_sweep
    from rths_design.synthesis import loopshape

    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
    K = loopshape(G).discrete
    values = np.arange(1.0, 31.0, 2.0)
    for method in ("sampled", "continuous"):
        a = stability_sweep(G, K, values, Partition.table_7_1, method=method)
        b = stability_sweep(G, K, values, Partition.table_7_1, method=method, executor=cluster)
        assert a.limit == b.limit and np.array_equal(a.measure, b.measure)


@pytest.fixture()
def quick_connect(monkeypatch):
    import rths_design.parallel

    monkeypatch.setattr(rths_design.parallel, "CONNECT_TIMEOUT_S", 1.0)


def test_open_executor_refuses_what_it_cannot_do(monkeypatch, quick_connect):
    for workers, scheduler, match in [(2, "local:2", "give one"), (1, "local:0", "1-64"), (1, "local:x", "1-64"),
                                      (1, "not an address", "expected local:N"), (0, None, "--workers"),
                                      (65, None, "--workers")]:
        with pytest.raises(InputError, match=match), open_executor(workers, scheduler):
            pass
    with pytest.raises(InputError, match="cannot connect"), open_executor(1, "tcp://127.0.0.1:9"):
        pass
    monkeypatch.setenv(SCHEDULER_ENV, "not an address")
    with pytest.raises(InputError, match="expected local:N"), open_executor(1, None):
        pass
    with open_executor(2, None) as ex:                 # the command line's --workers wins
        assert isinstance(ex, ProcessPoolExecutor)


def test_cli_pdc_on_a_local_cluster_prints_the_serial_numbers(tmp_path, quick_connect):
    model = EXAMPLES / "actuator_table4_1.toml"
    args = ["pdc", str(model), "--param", "Kp", "--steps", "4", "--samples", "3000"]
    rc0, out0, _ = run_main(args, tmp_path)
    rc1, out1, _ = run_main(args + ["--scheduler", "local:2"], tmp_path)
    assert rc0 == rc1 == 0 and out0 == out1 and "MSG" in out0
    rc, out, err = run_main(args + ["--workers", "2", "--scheduler", "local:2"], tmp_path)
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1 and "give one" in err
    rc, out, err = run_main(args + ["--scheduler", "tcp://127.0.0.1:9"], tmp_path)
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "cannot connect" in err
