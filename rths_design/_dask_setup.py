"""The dask worker plugin of :func:`rths_design.parallel.open_executor` (imports distributed)."""

from __future__ import annotations

from distributed import WorkerPlugin

from ._worker import worker_setup


class WorkerSetup(WorkerPlugin):
    """:func:`~rths_design.parallel.worker_setup` on every worker, one the nanny restarts included."""

    def __init__(self, debug: bool = False):
        self.debug = debug

    def setup(self, worker) -> None:
        worker_setup(self.debug)
