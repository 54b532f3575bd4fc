"""Where the work runs (issue 24): the same numbers serial, on a process pool and on a dask
LocalCluster, a killed worker that changes nothing, and the command line's ``--scheduler``.

The cluster is a 2-worker ``LocalCluster`` of single-threaded processes, started once for the
module (about 3 s); the comparisons are exact (``==`` on every float), not approximate. Every
parallel run also records, by :func:`~rths_design.parallel.task_trace`, the process that ran
each task: none is this one (a function that ignored its executor would give the same numbers).

A test that kills a worker has a cluster of its own (a kill cannot reach another test), and the
kill is an event, not a timing: a worker plugin SIGKILLs its own process when one of its tasks
enters "executing" after the test armed it (a marker file), once across the cluster (the first
worker to create the claim file, ``O_CREAT | O_EXCL``, writes its pid there and dies). The test
then asserts only what the scheduler guarantees: the kill happened while a task was executing,
the numbers are the serial ones, and the killed process is no longer a worker. That the nanny
has started a replacement by some time is not guaranteed under load, and is not asserted.
"""

from __future__ import annotations

import os
import signal
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from cli_in_process import run_main
from needs import import_or_fail

from rths_design.exceptions import ExecutionError, InputError, ParameterError
from rths_design.parallel import SCHEDULER_ENV, map_ordered, open_executor, task_trace, worker_setup
from rths_design.plants import TABLE_4_1
from rths_design.uncertainty import default_grid, performance_degradation_curve

distributed = import_or_fail("distributed", "pip install '.[test]'")
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def cluster():
    import logging

    from rths_design._dask_setup import WorkerSetup

    lc = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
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


def _pool_pids(pool) -> set:
    """The pids of the pool's worker processes (all started at its first task: fork)."""
    pool.submit(int).result()
    return set(pool._processes)


def _worker_pids(client) -> set:
    return set(client.run(os.getpid).values())


def _ran_on(pids, workers: set, tasks: int) -> bool:
    """One pid per task, each a worker's, none this process's."""
    return len(pids) == tasks and set(pids) <= workers and os.getpid() not in pids


def _ran_here(pids, tasks: int) -> bool:
    return pids == [os.getpid()] * tasks


class KillWhenArmed(distributed.WorkerPlugin):
    """SIGKILL this worker's process when one of its tasks enters "executing" while the file
    ``armed`` exists; once across the cluster: the worker that creates ``claim`` (atomically,
    ``O_CREAT | O_EXCL``) writes its pid and the task's key there, then kills itself."""

    def __init__(self, armed: str, claim: str):
        self.armed, self.claim = armed, claim

    def transition(self, key, start, finish, **kwargs):
        if finish != "executing" or not os.path.exists(self.armed):
            return
        try:
            fd = os.open(self.claim, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return                                          # another worker was killed already
        os.write(fd, f"{os.getpid()} {key}".encode())
        os.fsync(fd)
        os.close(fd)
        os.kill(os.getpid(), signal.SIGKILL)


class DoomedCluster:
    """A 2-worker LocalCluster of its own with :class:`KillWhenArmed` on every worker."""

    def __init__(self, directory: Path):
        import logging

        from rths_design._dask_setup import WorkerSetup

        self.armed, self.claim = directory / "armed", directory / "claim"
        self.cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                                dashboard_address=":0", silence_logs=logging.CRITICAL)
        self.client = distributed.Client(self.cluster)
        self.client.wait_for_workers(2, timeout=600)          # a deadlock guard, not a timing
        self.client.register_plugin(WorkerSetup(), name="rths-design-setup")
        self.client.register_plugin(KillWhenArmed(str(self.armed), str(self.claim)), name="kill-when-armed")
        self.workers_before = _worker_pids(self.client)

    def arm(self) -> None:
        """The next task to enter "executing" on any worker kills that worker."""
        self.armed.touch()

    def killed(self) -> int | None:
        """The pid of the killed worker (None: no task entered "executing" once armed)."""
        return int(self.claim.read_text().split()[0]) if self.claim.exists() else None

    def close(self) -> None:
        """Close the cluster, without waiting for the nanny's replacement of a killed worker (under
        load it has been seen to join only once the cluster closed)."""
        self.client.close()
        self.cluster.close()


@pytest.fixture()
def doomed(tmp_path):
    """A cluster for one test that kills one of its workers (function scope: nothing leaks)."""
    d = DoomedCluster(tmp_path)
    yield d
    d.close()


def _check_the_kill(d: DoomedCluster, pids) -> None:
    """What the scheduler guarantees once a job has returned after a kill (module docstring)."""
    killed = d.killed()
    assert killed is not None, "no task entered 'executing' after the test armed the kill"
    assert killed in d.workers_before
    after = _worker_pids(d.client)            # the lost worker is removed before its tasks re-run
    assert killed not in after
    assert pids and set(pids) <= d.workers_before | after and os.getpid() not in pids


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


def test_task_trace_records_the_process_of_each_task(pool):
    """One pid per task (a task is ``chunksize`` items), in the tasks' order, for each call in the
    block; the pool's when it ran them, this process's when nothing was shipped."""
    workers = _pool_pids(pool)
    with task_trace() as outer:
        with task_trace() as inner:
            assert map_ordered(abs, range(-5, 5), pool, chunksize=3) == [abs(j) for j in range(-5, 5)]
        assert map_ordered(abs, range(4), None, chunksize=3) == [0, 1, 2, 3]
        with ThreadPoolExecutor(2) as ex:
            map_ordered(abs, range(4), ex)
        map_ordered(abs, range(3), pool, chunksize=3)          # one task: run here
    assert _ran_on(inner, workers, tasks=4)
    assert outer[:4] == inner and _ran_here(outer[4:], tasks=2 + 4 + 1)
    assert map_ordered(abs, [-1], pool) == [1]                # outside a block: nothing recorded
    assert len(outer) == 11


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


def _unpicklable_job() -> str:
    try:
        with open_executor(2) as ex:
            map_ordered(abs, [lambda: None] * 12, ex)
    except Exception as exc:  # noqa: BLE001 - which error is the caller's; here: that it returns
        return type(exc).__name__
    return "no error"


def test_a_task_that_cannot_be_pickled_fails_and_does_not_hang():
    """The pool of ``--workers N`` shut down after a task that could not be pickled: on CPython
    3.11, ``shutdown(cancel_futures=True)`` waited forever in about 4 runs of 10 (cpython issue
    116685: its manager thread keeps the task in a new dict of pending work, while the queue's
    pickling-error handler removes it from the old one). Ten runs: each must return its error
    (the join is only a deadlock guard, far above the second a run takes)."""
    import threading

    for _ in range(10):
        got = []
        t = threading.Thread(target=lambda: got.append(_unpicklable_job()), daemon=True)
        t.start()
        t.join(300)
        assert not t.is_alive(), "the pool's shutdown hung after a pickling error"
        assert got and got[0] in ("PicklingError", "AttributeError"), got


def test_a_dead_pool_worker_is_an_execution_error_not_a_wrong_result():
    with ProcessPoolExecutor(2) as ex, pytest.raises(ExecutionError, match="worker process died"):
        map_ordered(_die_at_two, range(6), ex)


#: Tasks of ``_pdc``: 3 bounds x 12 chunks of 500, two chunks a task on a 2-wide executor
#: (about eight tasks a worker); serially, four chunks a task.
PDC_TASKS, PDC_TASKS_SERIAL = 18, 9


def test_pdc_bit_identical_serial_pool_and_cluster(pool, cluster):
    with task_trace() as here:
        serial = _pdc()
    assert _ran_here(here, PDC_TASKS_SERIAL)
    for ex, workers in ((pool, _pool_pids(pool)), (cluster, _worker_pids(cluster)),
                        (cluster.get_executor(), _worker_pids(cluster))):      # the Client, or its executor
        with task_trace() as pids:
            got = _pdc(ex)
        assert _same_pdc(serial, got)
        assert _ran_on(pids, workers, PDC_TASKS)


@pytest.fixture(scope="module")
def serial_pdc_fine():
    return _pdc(grid=20000)


def test_a_killed_cluster_worker_changes_nothing_in_the_pdc(doomed, serial_pdc_fine):
    """A worker killed (SIGKILL) when a task starts after the PDC's second task is done: the
    scheduler re-runs its tasks, and the curve is the serial one bit for bit."""
    seen = []

    def arm_after_two(done, total):
        seen.append((done, total))
        if done == 2:
            doomed.arm()

    with task_trace() as pids:
        got = _pdc(doomed.client, progress=arm_after_two, grid=20000)
    assert seen[-1] == (PDC_TASKS, PDC_TASKS)
    assert _same_pdc(serial_pdc_fine, got)
    _check_the_kill(doomed, pids)


def _small_search():
    import control

    from rths_design.design import KNOBS, DesignConstraints, rths_problem
    from rths_design.rths import Partition

    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    return rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0},
                        constraints=DesignConstraints(chirp_s=2.0),
                        knobs={k: KNOBS[k] for k in ("bandwidth_hz", "gamma_factor")})


#: Tasks of ``_search``: the first population and 3 generations (budget 32 // 8 - 1), each of
#: eight candidates in four tasks of two on a 2-wide executor.
SEARCH_TASKS = 4 * 4


def _search(executor=None, progress=None):
    from rths_design.design import optimize_design

    return optimize_design(_small_search(), budget=32, popsize=8, seed=3, executor=executor, progress=progress)


def _same_search(a, b) -> bool:
    return (a.evaluation.settings == b.evaluation.settings and a.evaluation.limits == b.evaluation.limits
            and a.history == b.history)


@pytest.fixture(scope="module")
def serial_search():
    with task_trace() as pids:
        r = _search()
    return r, pids


def test_robust_design_bit_identical_serial_pool_and_cluster(pool, cluster, serial_search):
    serial, here = serial_search
    assert set(here) <= {os.getpid()}          # serially the search evaluates its candidates itself
    for ex, workers in ((pool, _pool_pids(pool)), (cluster, _worker_pids(cluster))):
        with task_trace() as pids:
            got = _search(ex)
        assert _same_search(serial, got)
        assert _ran_on(pids, workers, SEARCH_TASKS)


def test_a_killed_cluster_worker_changes_nothing_in_the_search(doomed, serial_search):
    """The search on a cluster whose worker is killed when the first of the second generation's
    candidates starts: the same designs, the same history."""
    generations = []

    def arm_after_the_first(generation, total, best):
        generations.append(generation)
        if generation == 1:
            doomed.arm()

    with task_trace() as pids:
        got = _search(doomed.client, progress=arm_after_the_first)
    assert generations == [1, 2, 3]
    assert _same_search(serial_search[0], got)
    _check_the_kill(doomed, pids)
    assert len(pids) == SEARCH_TASKS


@pytest.mark.slow          # 25 s; the PDC and search tests above run the same machinery by default
def test_diagnosis_rows_bit_identical_serial_pool_and_cluster(pool, doomed):
    """The campaign's rows serial, on the pool, and on a cluster whose worker is killed when the
    first case starts (armed before the run: the three cases start at once on two workers)."""
    from rths_design.diagnose.campaign import campaign_cases, run_campaign

    cases = campaign_cases(kinds=["coulomb_friction"], magnitudes=(2,), seeds=(0,), pairs=(), clean=2,
                           outside=False)
    with task_trace() as here:
        rows = [run_campaign(cases, executor=None, progress=False)]
    assert here and set(here) == {os.getpid()}         # the cases, and each diagnosis's own fits
    with task_trace() as pids:
        rows.append(run_campaign(cases, executor=pool, progress=False))
    assert _ran_on(pids, _pool_pids(pool), len(cases))
    doomed.arm()
    with task_trace() as pids:
        rows.append(run_campaign(cases, executor=doomed.client, progress=False))
    _check_the_kill(doomed, pids)
    assert rows[0] == rows[1] == rows[2]
    assert [r["right"] for r in rows[0]] == [True, True, True]


def test_analyze_sweep_identical_on_a_pool_and_a_cluster(pool, cluster):
    import control

    from rths_design.rths import Partition, stability_sweep
    from rths_design.synthesis import loopshape

    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
    K = loopshape(G).discrete                  # a StateSpace: python-control's holds lambdas
    values = np.arange(1.0, 31.0, 2.0)         # 15 values, one a task on a 2-wide executor
    for method in ("sampled", "continuous"):
        with task_trace() as here:
            a = stability_sweep(G, K, values, Partition.table_7_1, method=method)
        assert _ran_here(here, 5)              # serially: three values a task
        for ex, workers in ((pool, _pool_pids(pool)), (cluster, _worker_pids(cluster))):
            with task_trace() as pids:
                b = stability_sweep(G, K, values, Partition.table_7_1, method=method, executor=ex)
            assert a.limit == b.limit and np.array_equal(a.measure, b.measure)
            assert _ran_on(pids, workers, len(values))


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
