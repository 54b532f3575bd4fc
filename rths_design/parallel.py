"""Where the many independent evaluations run: this process, a local process pool, or dask.

The toolbox's heavy jobs (Monte Carlo chunks of a PDC, a search's candidates, a diagnosis's
candidate fits, a campaign's cases, the studies) are lists of independent work items. Each
library function that runs one takes ``executor=``: ``None`` (this process), any
``concurrent.futures.Executor`` (a ``ProcessPoolExecutor``, a ``dask.distributed`` client's
``get_executor()``), or a ``dask.distributed.Client`` itself. :func:`map_ordered` runs the
items; :func:`open_executor` is what ``--workers N`` and ``--scheduler ADDRESS`` open.

Decisions
---------
- **The numbers do not depend on where they ran.** Work items are data (arrays, plant and
  partition objects, settings, a ``numpy.random.SeedSequence`` child per chunk); results are
  put back in the items' order, whatever the order they return in. Every worker has one BLAS
  thread (set when a process pool's worker starts, and by a worker plugin on every dask worker,
  including one the nanny restarts).
- **Bounded memory.** At most ``window`` items are in flight (default four per worker), so a
  job of 10^6 realizations holds a few chunks' inputs at a time, not the whole set; the size
  of a chunk is the job's (e.g. the PDC's ``chunk`` realizations).
- **A lost worker.** On dask, the scheduler re-runs the items a killed worker held on another
  (its ``allowed-failures``, 3 by default) and the result is unchanged. A process pool cannot:
  a killed process breaks the pool, and the job stops with :class:`ExecutionError` saying so.
- **The scheduler's address** is ``--scheduler`` or, when that is not given and ``--workers``
  is 1, the environment variable ``RTHS_DESIGN_SCHEDULER``: the command line wins over the
  environment. ``--workers N`` and ``--scheduler`` together are refused (which one is meant?).
  ``local:N`` starts a ``LocalCluster`` of N single-threaded worker processes for the command.
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, CancelledError, Executor, wait

from ._worker import worker_setup
from .exceptions import ExecutionError, InputError, ParameterError

__all__ = ["as_executor", "executor_width", "map_ordered", "open_executor",
           "SCHEDULER_ENV", "worker_setup"]

#: Environment variable naming the default scheduler of the commands.
SCHEDULER_ENV = "RTHS_DESIGN_SCHEDULER"
#: Seconds to wait for a scheduler named by its address.
CONNECT_TIMEOUT_S = 10.0
_MAX_WORKERS = 64


def _is_client(obj) -> bool:
    return hasattr(obj, "get_executor") and hasattr(obj, "scheduler_info")


def as_executor(executor):
    """The ``concurrent.futures.Executor`` for ``executor=`` (None stays None).

    Parameters
    ----------
    executor : None, concurrent.futures.Executor or dask.distributed.Client
        A client is replaced by its ``get_executor()``.

    Returns
    -------
    concurrent.futures.Executor or None

    Raises
    ------
    ParameterError
        Anything else.

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> as_executor(None) is None
    True
    >>> with ThreadPoolExecutor(1) as pool:
    ...     as_executor(pool) is pool
    True
    >>> as_executor(4)
    Traceback (most recent call last):
    ...
    rths_design.exceptions.ParameterError: executor: must be None, a concurrent.futures.Executor or a dask.distributed Client, got int
    """
    if executor is None or isinstance(executor, Executor):
        return executor
    if _is_client(executor):
        return executor.get_executor(pure=False)        # no hashing of every task's data
    raise ParameterError("executor", "must be None, a concurrent.futures.Executor or a dask.distributed "
                                     f"Client, got {type(executor).__name__}")


def executor_width(executor) -> int:
    """How many items the executor runs at once (1 for None; its workers or dask threads).

    Parameters
    ----------
    executor : None, concurrent.futures.Executor or dask.distributed.Client

    Returns
    -------
    int
    """
    executor = as_executor(executor)
    if executor is None:
        return 1
    client = getattr(executor, "_client", None)
    if client is not None:
        try:
            return max(1, sum(client.nthreads().values()))
        except Exception:  # noqa: BLE001 - a scheduler that does not answer: a guess is enough
            return 1
    return max(1, int(getattr(executor, "_max_workers", 1) or 1))


class _Chunk:
    """``func`` over a list of items (picklable: shipped once per chunk, not once per item)."""

    def __init__(self, func):
        self.func = func

    def __call__(self, items):
        return [self.func(x) for x in items]


def map_ordered(func: Callable, jobs: Iterable, executor=None, *, chunksize: int = 1,
                window: int | None = None, progress: bool | Callable = False,
                desc: str = "tasks", unit: str = "task") -> list:
    """``[func(job) for job in jobs]``, on ``executor``, in the jobs' order.

    Parameters
    ----------
    func : callable
        A top-level function or a picklable object (shipped to the workers with each item).
    jobs : iterable
        The work items (data).
    executor : None, concurrent.futures.Executor or dask.distributed.Client
        None runs them here, one after the other.
    chunksize : int
        Items per task (``func`` is shipped once per task).
    window : int or None
        Tasks in flight at most (default four per worker): bounds the memory the job holds.
    progress : bool or callable
        A tqdm bar on stderr (True), or ``progress(done, total)`` after each task.
    desc, unit : str
        The bar's label and unit.

    Returns
    -------
    list
        ``func(job)`` for each job, in order.

    Raises
    ------
    ExecutionError
        A process pool's worker died (killed, out of memory), the executor was shut down, or a
        dask task was lost with more workers than its allowed failures, or cancelled.
    Exception
        Whatever ``func`` raised: serially the first item's that raised; in parallel the
        lowest-numbered failing item's among the tasks finished when a failure is first seen.
        The tasks not started are cancelled.

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> with ThreadPoolExecutor(2) as pool:
    ...     map_ordered(abs, range(-3, 3), pool, chunksize=2, window=2)
    [3, 2, 1, 0, 1, 2]
    """
    from concurrent.futures.process import BrokenProcessPool

    if isinstance(chunksize, bool) or not isinstance(chunksize, int) or chunksize < 1:
        raise ParameterError("chunksize", f"must be a positive integer, got {chunksize!r}")
    if window is not None and (isinstance(window, bool) or not isinstance(window, int) or window < 1):
        raise ParameterError("window", f"must be a positive integer or None, got {window!r}")
    jobs = list(jobs)
    executor = as_executor(executor)
    tasks = [jobs[i:i + chunksize] for i in range(0, len(jobs), chunksize)]
    bar, report = _progress(progress, len(tasks), desc, unit)
    out: list = [None] * len(tasks)
    try:
        if executor is None or len(tasks) <= 1:
            for k, items in enumerate(tasks):
                out[k] = [func(x) for x in items]
                report(k + 1)
        else:
            width = window or 4 * executor_width(executor)
            pending: dict = {}
            nxt = done = 0
            run = _Chunk(func)
            try:
                while done < len(tasks):
                    while nxt < len(tasks) and len(pending) < width:
                        pending[executor.submit(run, tasks[nxt])] = nxt
                        nxt += 1
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    failed = sorted((pending[f], f) for f in finished if f.exception() is not None)
                    if failed:
                        failed[0][1].result()                   # raises the lowest-numbered error
                    for fut in finished:
                        out[pending.pop(fut)] = fut.result()
                        done += 1
                        report(done)
            finally:
                for fut in pending:                           # after an error: nothing more runs
                    fut.cancel()
    except BrokenProcessPool as exc:
        raise ExecutionError("a worker process died (killed, or out of memory) and the process pool "
                             "cannot re-run its work: run again, or on a dask scheduler "
                             "(--scheduler local:N), which re-runs a lost worker's tasks") from exc
    except RuntimeError as exc:
        if "shutdown" in str(exc):
            raise ExecutionError(f"the executor was shut down: {exc}") from exc
        raise
    except CancelledError as exc:
        raise ExecutionError("a task was cancelled (the scheduler or its workers went away)") from exc
    except Exception as exc:
        if type(exc).__name__ == "KilledWorker":        # dask: lost with more workers than allowed
            raise ExecutionError(f"the dask scheduler gave up a task: {' '.join(str(exc).split())}") from exc
        raise
    finally:
        if bar is not None:
            bar.close()
    return [r for chunk in out for r in chunk]


def _progress(progress, total: int, desc: str, unit: str):
    if callable(progress):
        return None, lambda done: progress(done, total)
    if progress and total > 1:
        from tqdm import tqdm

        bar = tqdm(total=total, desc=desc, unit=unit, leave=False)
        return bar, lambda done: bar.update(done - bar.n)
    return None, lambda done: None


def _scheduler_spec(workers: int, scheduler: str | None) -> str | None:
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= _MAX_WORKERS:
        raise InputError(f"--workers must be 1-{_MAX_WORKERS}, got {workers}")
    if scheduler is not None:
        if workers != 1:
            raise InputError(f"--workers {workers} and --scheduler {scheduler}: give one (a scheduler "
                             "has its own workers)")
        return scheduler.strip()
    if workers == 1:
        env = os.environ.get(SCHEDULER_ENV, "").strip()
        return env or None
    return None


def _dask():
    try:
        import distributed
    except ImportError:
        raise InputError("--scheduler needs dask.distributed: pip install 'rths-design[dask]'") from None
    return distributed


@contextlib.contextmanager
def open_executor(workers: int = 1, scheduler: str | None = None, *, debug: bool | None = None):
    """The executor of ``--workers N`` / ``--scheduler ADDRESS`` (module docstring), closed on exit.

    Parameters
    ----------
    workers : int
        Local processes (1: this process, unless ``RTHS_DESIGN_SCHEDULER`` names a scheduler).
    scheduler : str or None
        ``local:N`` (a ``LocalCluster`` of N worker processes, started and stopped here) or the
        address of a running dask scheduler (``tcp://host:8786``, ``host:8786``).
    debug : bool or None
        Keep the workers' warnings (default: ``RTHS_DESIGN_DEBUG`` set).

    Yields
    ------
    concurrent.futures.Executor or None

    Raises
    ------
    InputError
        A bad ``--workers`` or ``--scheduler``, dask not installed, a scheduler that does not answer
        within :data:`CONNECT_TIMEOUT_S`.

    Examples
    --------
    >>> with open_executor(1, None) as ex:
    ...     ex is None or type(ex).__name__
    True
    >>> with open_executor(1, "local:0") as ex:
    ...     pass
    Traceback (most recent call last):
    ...
    rths_design.exceptions.InputError: --scheduler local:0: the number of workers must be 1-64
    """
    debug = bool(os.environ.get("RTHS_DESIGN_DEBUG")) if debug is None else debug
    spec = _scheduler_spec(workers, scheduler)
    if spec is None:
        if workers == 1:
            yield None
            return
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(workers, initializer=worker_setup, initargs=(debug,))
        try:
            yield pool
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)      # the queued tasks do not run on
            raise
        pool.shutdown(wait=True)
        return
    m = re.fullmatch(r"local:(\d{1,3})", spec)
    if spec.startswith("local:") and (m is None or not 1 <= int(m.group(1)) <= _MAX_WORKERS):
        raise InputError(f"--scheduler {spec}: the number of workers must be 1-{_MAX_WORKERS}")
    if not m and not re.fullmatch(r"(tcp|tls|inproc|ws|wss)://\S+|[\w.\-\[\]:]+:\d+", spec):
        raise InputError(f"--scheduler {spec!r}: expected local:N or a scheduler address such as "
                         "tcp://host:8786")
    distributed = _dask()
    import logging

    cluster = None
    try:
        if m:
            cluster = distributed.LocalCluster(n_workers=int(m.group(1)), threads_per_worker=1,
                                               processes=True, dashboard_address=None,
                                               silence_logs=logging.ERROR)
            client = distributed.Client(cluster)
        else:
            client = distributed.Client(spec, timeout=f"{CONNECT_TIMEOUT_S}s")
    except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, dask's own: all "cannot connect"
        if cluster is not None:
            cluster.close()
        raise InputError(f"--scheduler {spec}: cannot connect ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())})") from None
    try:
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
        except Exception:  # noqa: BLE001 - dask raises TimeoutError of its own kinds
            raise InputError(f"--scheduler {spec}: the scheduler has no workers (none joined within "
                             f"{CONNECT_TIMEOUT_S:g} s)") from None
        from ._dask_setup import WorkerSetup

        client.register_plugin(WorkerSetup(debug), name="rths-design-setup")
        yield client.get_executor(pure=False)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

