"""The set-up of a worker process (a process pool's initializer, a dask worker plugin's setup)."""

from __future__ import annotations

__all__ = ["worker_setup"]


def worker_setup(debug: bool = False) -> None:
    """Set up a worker process like the command's own: one BLAS thread, and Python's warnings
    hidden (``debug`` shows them), whatever the start method. A forked worker gets Python's own
    Ctrl-C handler back (not the console script's grace timer, :mod:`rths_design.cli._interrupt`:
    the caller alone says "interrupted"). numpy's floating-point error state
    is set too; it is per thread, so on a dask worker (whose tasks run in another thread than
    this set-up) the warning filter is what hides numpy's warnings.

    Parameters
    ----------
    debug : bool
        Keep the warnings (``RTHS_DESIGN_DEBUG=1``).
    """
    import signal
    import threading
    import warnings

    import numpy as np
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if not debug:
        warnings.simplefilter("ignore")
        np.seterr(all="ignore")
