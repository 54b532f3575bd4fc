"""The ``rths-design`` command line: one thin module per command over the library.

Exit status (docs/interfaces.md section 4): 0 on success; 2 for bad input,
with a one-line message naming the file and what is wrong; 1 for an internal
or numerical failure; 130 when interrupted. Set ``RTHS_DESIGN_DEBUG=1`` to see
the traceback of an internal failure.

Layout (``rths_design.cli``)
----------------------------
main, run        the entry point (``rths_design.cli.main``): the parser, dispatch and exit codes
"""

from .main import main, run

__all__ = ["main", "run"]
