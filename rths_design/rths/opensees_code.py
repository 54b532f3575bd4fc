"""Running a lab's OpenSees model file (:mod:`rths_design.rths.opensees`): the file is code.

:func:`load_builder` runs a trusted model file as a module and returns its ``build(ops)``. Trusted
is not unchecked: the file must be ``.py``; whatever running it or its builder raises
(``sys.exit`` and ``GeneratorExit`` included; only Ctrl-C passes through) is one line naming the
file and the line; and both run under a watchdog (:func:`_time_limit`): after
:data:`BUILD_TIME_LIMIT_S` (``$RTHS_DESIGN_BUILD_TIME_LIMIT``, seconds, 0 for none) a
``SIGALRM`` stops them with one line. **Decision**: the watchdog, not a thread or a subprocess,
because the OpenSees domain is process-global state the rest of the run steps, so the build must
run in this process and its main thread. Its limits: it cannot stop a loop inside compiled
OpenSees code that never returns to the interpreter, it is not armed off the main thread (a
dask worker thread) or where ``setitimer`` is missing (Windows), and a model file that catches
``BaseException`` in its loop can defeat it. :func:`_captured` keeps what OpenSees prints on
file descriptors 1 and 2 for the messages.
"""

from __future__ import annotations

import contextlib
import importlib.machinery
import importlib.util
import math
import os
import signal
import sys
import tempfile
import threading
import traceback
from pathlib import Path

from ..exceptions import InputError

__all__ = ["load_builder", "BUILD_TIME_LIMIT_S", "BUILD_TIME_LIMIT_ENV"]

#: Longest a model file may take to run, and its builder to build the model (s, each time);
#: ``$RTHS_DESIGN_BUILD_TIME_LIMIT`` (seconds, 0 for none) replaces it.
BUILD_TIME_LIMIT_S = 300.0
BUILD_TIME_LIMIT_ENV = "RTHS_DESIGN_BUILD_TIME_LIMIT"


@contextlib.contextmanager
def _captured():
    """OpenSees writes on file descriptors 1 and 2: send them to a temporary file for the
    duration; yields a function returning what was written."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 1)
        os.dup2(tmp.fileno(), 2)

        def text() -> str:
            tmp.flush()
            tmp.seek(0)
            return tmp.read().decode("utf-8", "replace")
        try:
            yield text
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)


class _TimeLimit(BaseException):
    """Raised by the watchdog of :func:`_time_limit` where the user's code runs (a BaseException,
    so that an ``except Exception`` in the model file does not swallow it)."""


def _build_time_limit() -> float:
    """:data:`BUILD_TIME_LIMIT_S`, or ``$RTHS_DESIGN_BUILD_TIME_LIMIT`` (s; 0: none)."""
    text = os.environ.get(BUILD_TIME_LIMIT_ENV)
    if text is None or not text.strip():
        return BUILD_TIME_LIMIT_S
    try:
        if not text.isascii():
            raise ValueError
        seconds = float(text)
        if not (math.isfinite(seconds) and 0 <= seconds <= 1e6):
            raise ValueError
    except ValueError:
        raise InputError(f"${BUILD_TIME_LIMIT_ENV} must be a number of seconds 0-1e6 (0: no limit), "
                         f"got {text!r}") from None
    return seconds


@contextlib.contextmanager
def _time_limit(source, what: str):
    """Run the block under the watchdog of the module docstring: after the limit, an
    :class:`InputError` naming ``source`` and ``what`` ran too long."""
    seconds = _build_time_limit()
    if not seconds or not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
        yield
        return
    armed = [True]

    def alarm(signum, frame):
        if armed[0]:
            armed[0] = False
            raise _TimeLimit

    previous = signal.signal(signal.SIGALRM, alarm)
    outer, _ = signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
        armed[0] = False                # ended in time: an alarm from here on is ignored
    except _TimeLimit:
        raise InputError(f"{source}: {what} did not end within {seconds:g} s and was stopped (an endless loop? "
                         f"${BUILD_TIME_LIMIT_ENV} sets the limit)") from None
    finally:
        armed[0] = False
        left, _ = signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if outer:                       # someone else's timer was running: give it back what is left
            signal.setitimer(signal.ITIMER_REAL, max(outer - (seconds - left), 1e-3))


def _raised(exc: BaseException) -> str:
    """What the user's code raised, for a message (``sys.exit(0)`` says so)."""
    if isinstance(exc, SystemExit):
        return f"it called sys.exit({exc.code!r})"
    return f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def _last_message(text: str) -> str:
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    flagged = [ln for ln in lines if ln.startswith(("WARNING", "ERROR")) or "::" in ln]
    return (flagged or lines or [""])[-1][:300]


def load_builder(path, function: str = "build"):
    """The function ``function(ops)`` of the Python file ``path`` (the module docstring's builder).

    The file runs as a module (it is code: call this only for a file you trust). Every failure is
    one line naming the file: a missing or unreadable file, a syntax error (with its line), an
    exception while the module runs, a missing or non-callable function.

    Parameters
    ----------
    path : str or Path
        The model file.
    function : str
        Name of the builder (default ``build``).

    Returns
    -------
    callable

    Raises
    ------
    InputError
        As above.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "bad.py"
    >>> _ = p.write_text("def build(ops)\\n    pass\\n")
    >>> try:
    ...     load_builder(p)
    ... except InputError as exc:
    ...     print(str(exc).replace(str(p), "bad.py"))
    bad.py line 1: syntax error: expected ':'
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such model file")
    if p.suffix.lower() != ".py":
        raise InputError(f"{p}: a model file is Python code (.py), not {p.suffix or 'a file without a suffix'}: "
                         "partition.model names the file whose build(ops) builds the OpenSees model")
    try:
        source = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot be read as UTF-8 text ({type(exc).__name__})") from None
    try:
        compile(source, str(p), "exec")
    except SyntaxError as exc:
        raise InputError(f"{p} line {exc.lineno}: syntax error: {exc.msg}") from None
    name = f"_rths_opensees_model_{abs(hash(str(p.resolve())))}"
    loader = importlib.machinery.SourceFileLoader(name, str(p))     # any suffix; never a None spec
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(name, loader))
    with _time_limit(p, "running the model file"):
        try:
            loader.exec_module(module)
        except (KeyboardInterrupt, _TimeLimit):
            raise
        except BaseException as exc:       # the user's module: any failure (sys.exit too) is named, in one line
            raise InputError(f"{p}{_line_in(exc, p)}: running the model file failed: {_raised(exc)}") from None
    fn = getattr(module, function, None)
    if not callable(fn):
        raise InputError(f"{p}: has no function {function}(ops)")
    return fn


def _line_in(exc: BaseException, filename) -> str:
    """`` line N`` of the innermost frame of ``exc`` in the file ``filename``, or ''."""
    where = [f for f in traceback.extract_tb(exc.__traceback__) if Path(f.filename) == Path(filename)]
    return f" line {where[-1].lineno}" if where else ""


def _line_of_builder(exc: BaseException, builder) -> str:
    """:func:`_line_in` the file that defines ``builder`` (a function without code: '')."""
    code = getattr(builder, "__code__", None)
    return "" if code is None else _line_in(exc, code.co_filename)
