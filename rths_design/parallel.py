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
  including one the nanny restarts), and so has the calling process while :func:`map_ordered`
  runs (its items run there serially, or on threads): a multithreaded BLAS rounds larger
  matrix products differently.
- **Bounded memory.** At most ``window`` items are in flight (default four per worker), so a
  job of 10^6 realizations holds a few chunks' inputs at a time, not the whole set; the size
  of a chunk is the job's (e.g. the PDC's ``chunk`` realizations).
- **A lost worker.** On dask, the scheduler re-runs the items a killed worker held on another
  (its ``allowed-failures``, 3 by default) and the result is unchanged. A process pool cannot:
  a killed process breaks the pool, and the job stops with :class:`ExecutionError` saying so.
- **What crosses to a worker is data.** A task's function and items, and its results, are
  pickled with python-control's state-space systems as their matrices and signal names (its
  ``StateSpace`` holds two lambdas, which a process pool's pickle cannot send and dask's would
  send as code): they are built again where they are read, the same numbers bit for bit.
- **Where each task ran** is recorded, when asked, by :func:`task_trace` (the tests' proof that
  the work was distributed, not run here).
- **The scheduler's address** is ``--scheduler`` or, when that is not given and ``--workers``
  is 1, the environment variable ``RTHS_DESIGN_SCHEDULER``: the command line wins over the
  environment. ``--workers N`` and ``--scheduler`` together are refused (which one is meant?).
  ``local:N`` starts a ``LocalCluster`` of N single-threaded worker processes for the command.
"""

from __future__ import annotations

import contextlib
import contextvars
import io
import os
import pickle
import re
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, CancelledError, Executor, wait

from ._worker import worker_setup
from .exceptions import ExecutionError, InputError, ParameterError

__all__ = ["as_executor", "executor_width", "map_ordered", "open_executor", "task_trace",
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


def _statespace(A, B, C, D, dt, name, inputs, outputs, states):
    """A python-control ``StateSpace`` built again from what :class:`_LtiPickler` sent."""
    import control

    return control.StateSpace(A, B, C, D, dt, name=name, inputs=inputs, outputs=outputs, states=states)


class _LtiPickler(pickle.Pickler):
    """The standard pickler, with a python-control ``StateSpace`` sent as its matrices, sampling
    time and signal names (a subclass arrives as a plain ``StateSpace``): python-control 0.10 keeps
    its update and output functions as lambdas, which the standard pickle cannot send."""

    def reducer_override(self, obj):
        control = sys.modules.get("control")          # not imported: there is no StateSpace to send
        if control is not None and isinstance(obj, control.StateSpace):
            return _statespace, (obj.A, obj.B, obj.C, obj.D, obj.dt, obj.name, list(obj.input_labels),
                                 list(obj.output_labels), list(obj.state_labels))
        return NotImplemented


class _Shipped:
    """``value``, pickled by :class:`_LtiPickler`; unpickled, it is ``value`` itself.

    Whatever pickles it (a process pool's pickle, dask's cloudpickle) sends bytes that hold data
    only. In a thread nothing is pickled: :func:`_unship` takes the value out."""

    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value

    def __reduce__(self):
        buf = io.BytesIO()
        _LtiPickler(buf, pickle.HIGHEST_PROTOCOL).dump(self.value)
        return pickle.loads, (buf.getvalue(),)


def _unship(obj):
    return obj.value if isinstance(obj, _Shipped) else obj


class _Chunk:
    """``func`` over a list of items (picklable: shipped once per chunk, not once per item); its
    result is ``(pid or None, results)``: the pid of the process that ran it when ``trace``."""

    def __init__(self, func, trace: bool = False):
        self.func, self.trace = func, trace

    def __reduce__(self):
        return _Chunk, (_Shipped(self.func), self.trace)

    def __call__(self, items):
        out = [self.func(x) for x in _unship(items)]
        return _Shipped((os.getpid() if self.trace else None, out))


#: The lists of the :func:`task_trace` blocks open in this thread (innermost last).
_TRACES: contextvars.ContextVar[tuple] = contextvars.ContextVar("rths_design_task_traces", default=())


@contextlib.contextmanager
def task_trace():
    """Record the process that ran each task of every :func:`map_ordered` call inside the block.

    For each call that returns, one pid per task (a task is ``chunksize`` items), in the order of
    the tasks, is appended to the list the block yields: the pid is taken inside the task, in the
    process that ran it (for a dask task re-run after its worker died, the process that finished
    it). A call that runs here (no executor, or a single task) records this process's pid. The
    results do not change; without a block, nothing is recorded. Blocks nest (each records
    every call inside it); they are per thread (a ``contextvars`` context).

    Yields
    ------
    list of int
        The pids, appended as the calls inside the block return.

    Examples
    --------
    >>> import os
    >>> from concurrent.futures import ProcessPoolExecutor
    >>> with task_trace() as pids:
    ...     map_ordered(abs, [-1, 2, -3, 4], None, chunksize=2)
    [1, 2, 3, 4]
    >>> pids == [os.getpid(), os.getpid()]                        # two tasks, both run here
    True
    >>> with ProcessPoolExecutor(2) as pool, task_trace() as pids:
    ...     map_ordered(abs, range(-4, 4), pool)
    [4, 3, 2, 1, 0, 1, 2, 3]
    >>> len(pids), os.getpid() in pids                            # eight tasks, none run here
    (8, False)
    """
    pids: list = []
    token = _TRACES.set(_TRACES.get() + (pids,))
    try:
        yield pids
    finally:
        _TRACES.reset(token)


def map_ordered(func: Callable, jobs: Iterable, executor=None, *, chunksize: int = 1,
                window: int | None = None, progress: bool | Callable = False,
                desc: str = "tasks", unit: str = "task") -> list:
    """``[func(job) for job in jobs]``, on ``executor``, in the jobs' order.

    While it runs, this process has one BLAS thread, as the workers have (module docstring): the
    numbers are the same wherever the items ran.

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
        ``func(job)`` for each job, in order. Inside :func:`task_trace`, the pid of the process
        that ran each task is recorded too.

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
    traces = _TRACES.get()
    pids: list = [None] * len(tasks)
    try:
        with _one_blas_thread():                   # here as in a worker: the same rounding
            if executor is None or len(tasks) <= 1:
                for k, items in enumerate(tasks):
                    out[k] = [func(x) for x in items]
                    pids[k] = os.getpid()
                    report(k + 1)
            else:
                width = window or 4 * executor_width(executor)
                pending: dict = {}
                nxt = done = 0
                run = _Chunk(func, trace=bool(traces))
                try:
                    while done < len(tasks):
                        while nxt < len(tasks) and len(pending) < width:
                            pending[executor.submit(run, _Shipped(tasks[nxt]))] = nxt
                            nxt += 1
                        finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                        failed = sorted((pending[f], f) for f in finished if f.exception() is not None)
                        if failed:
                            failed[0][1].result()                   # raises the lowest-numbered error
                        for fut in finished:
                            k = pending.pop(fut)
                            pids[k], out[k] = _unship(fut.result())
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
    for trace in traces:
        trace.extend(pids)
    return [r for chunk in out for r in chunk]


def _one_blas_thread():
    """One BLAS thread in this process (a context): the workers' setting (:func:`worker_setup`),
    for the items run here. A multithreaded BLAS sums in another order on larger matrices (the
    two-floor loop's spectral radius moved in its 13th digit), so the numbers would depend on where
    they ran. The limit is the process's (threadpoolctl's): two map_ordered calls running at once
    in two threads of one process restore it in either order, which the toolbox never does."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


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
        finally:
            # Not cancel_futures=True: on CPython 3.11 it can wait forever when a task could not be
            # pickled (its manager thread then keeps the task in a new dict of pending work while
            # the queue's error handler removes it from the old one: cpython issue 116685).
            # map_ordered has cancelled its tasks that had not started; the others finish.
            pool.shutdown(wait=True)
        return
    m = re.fullmatch(r"local:([0-9]{1,3})", spec)                # ASCII digits: \d matches any Unicode digit
    if spec.startswith("local:") and (m is None or not 1 <= int(m.group(1)) <= _MAX_WORKERS):
        raise InputError(f"--scheduler {spec}: the number of workers must be 1-{_MAX_WORKERS}")
    if not m and not re.fullmatch(r"(tcp|tls|inproc|ws|wss)://\S+|[\w.\-\[\]:]+:[0-9]+", spec):
        raise InputError(f"--scheduler {spec!r}: expected local:N or a scheduler address such as "
                         "tcp://host:8786")
    distributed = _dask()
    import logging

    cluster = None
    try:
        if m:
            cluster = distributed.LocalCluster(n_workers=int(m.group(1)), threads_per_worker=1,
                                               processes=True, dashboard_address=None,
                                               # the cluster's own logs (a heartbeat that fails while
                                               # it closes under load) are not the command's output:
                                               # its failures reach the caller as exceptions
                                               silence_logs=logging.CRITICAL)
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

