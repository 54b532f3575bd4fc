"""``--workers N`` and ``--scheduler ADDRESS``: where a command's many independent evaluations run
(:func:`rths_design.parallel.open_executor`)."""

from __future__ import annotations

from ..parallel import SCHEDULER_ENV, open_executor

__all__ = ["add_parallel_arguments", "command_executor"]


def add_parallel_arguments(p, what: str = "the evaluations") -> None:
    """``--workers N`` and ``--scheduler ADDRESS`` on the parser of a command."""
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help=f"local processes running {what} (default 1; the same numbers with any N)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help=f"run {what} on a dask.distributed scheduler: local:N (a LocalCluster of N "
                        f"workers) or tcp://host:port (default ${SCHEDULER_ENV} when --workers is 1)")


def command_executor(args):
    """The executor of a command's ``--workers`` / ``--scheduler`` (a context manager)."""
    return open_executor(args.workers, getattr(args, "scheduler", None))
