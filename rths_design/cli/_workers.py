"""``--workers N``: the process pool of the commands that run many independent evaluations."""

from __future__ import annotations

import contextlib
import os
from concurrent.futures import ProcessPoolExecutor

from ..exceptions import InputError

__all__ = ["worker_pool"]


def _worker_setup(debug: bool) -> None:
    """Initializer of a ``--workers`` process: one BLAS thread, and numpy's and Python's warnings
    hidden as in the main process (``RTHS_DESIGN_DEBUG=1`` shows them), whatever the start
    method (a spawned or forkserver worker does not inherit the parent's filters)."""
    import warnings

    import numpy as np

    from ..design import limit_blas_threads

    limit_blas_threads(1)
    if not debug:
        warnings.simplefilter("ignore")
        np.seterr(all="ignore")


def worker_pool(workers: int):
    """``--workers N``: a process pool of N workers set up like the main process, or (N = 1) a
    context that gives None (run in this process)."""
    if not 1 <= workers <= 64:
        raise InputError(f"--workers must be 1-64, got {workers}")
    if workers == 1:
        return contextlib.nullcontext(None)
    return ProcessPoolExecutor(workers, initializer=_worker_setup,
                               initargs=(bool(os.environ.get("RTHS_DESIGN_DEBUG")),))
