"""The set-up of a worker process (a process pool's initializer, a dask worker plugin's setup)."""

from __future__ import annotations

__all__ = ["worker_setup"]


def worker_setup(debug: bool = False) -> None:
    """Set up a worker process like the command's own: one BLAS thread, and Python's warnings
    hidden (``debug`` shows them), whatever the start method. numpy's floating-point error state
    is set too; it is per thread, so on a dask worker (whose tasks run in another thread than
    this set-up) the warning filter is what hides numpy's warnings.

    Parameters
    ----------
    debug : bool
        Keep the warnings (``RTHS_DESIGN_DEBUG=1``).
    """
    import warnings

    import numpy as np
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")
    if not debug:
        warnings.simplefilter("ignore")
        np.seterr(all="ignore")
