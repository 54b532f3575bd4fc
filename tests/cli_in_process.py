"""The CLI's ``main(argv)`` run in this process, for the tests that check what it prints.

Shared by the README tour (tests/test_readme.py) and the fuzz campaign (tests/test_fuzz.py).
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

from rths_design.cli.main import main


def run_main(argv: list, cwd: Path) -> tuple:
    """``(exit status, stdout, stderr)`` of ``main(argv)`` run in ``cwd``.

    The streams are text over bytes, as a terminal's are (an output named ``-``
    writes to ``sys.stdout.buffer``); undecodable bytes are shown replaced."""
    out, err = (io.TextIOWrapper(io.BytesIO(), encoding="utf-8", write_through=True) for _ in "oe")
    with contextlib.chdir(cwd), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.buffer.getvalue().decode("utf-8", "replace"), err.buffer.getvalue().decode("utf-8", "replace")
