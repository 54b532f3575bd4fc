"""The ``rths-design`` command line: one thin module per command over the library.

Exit status (docs/interfaces.md section 4): 0 on success; 2 for bad input,
with a one-line message naming the file and what is wrong; 1 for an internal
or numerical failure; 130 when interrupted. Set ``RTHS_DESIGN_DEBUG=1`` to see
the traceback of an internal failure.

The console script ``rths-design`` is :func:`rths_design.cli.main.run`, which exits with the
status :func:`main` returns.

Entry point (``rths_design.cli.main``)
--------------------------------------
main             the parser, dispatch to one command module, exit codes
"""

from .main import main, run  # noqa: F401 - run is the console script

__all__ = ["main"]
