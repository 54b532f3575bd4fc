"""Exception family of rths-design.

Every error the toolbox raises on purpose derives from :class:`RthsDesignError`,
so a script can catch the whole family, and from the matching builtin, so code
that expects a ``ValueError`` for a bad value keeps working (the pattern of
python-control's ``exception.py``).

The command line maps :class:`InputError` (bad input: a file, an argument, a
value) to exit status 2 and prints its one-line message; anything else that
escapes is an internal failure (exit status 1).
"""

from __future__ import annotations

__all__ = [
    "RthsDesignError",
    "InputError",
    "FileFormatError",
    "ParameterError",
    "NumericalError",
    "SimulationDiverged",
    "ExecutionError",
]


class RthsDesignError(Exception):
    """Base class of every error raised on purpose by rths-design.

    Parameters
    ----------
    *args : object
        As for :class:`Exception`: usually one message, a line a user can act on.

    Examples
    --------
    One ``except`` catches the whole family:

    >>> from rths_design.plants import TABLE_4_1
    >>> try:
    ...     TABLE_4_1.with_parameters(tau_v=-1.0)
    ... except RthsDesignError as exc:
    ...     print(type(exc).__name__, exc)
    ParameterError tau_v: must be positive, got -1.0
    """


class InputError(RthsDesignError, ValueError):
    """Bad input: a value, an argument or a file the caller can correct.

    Also a ``ValueError``; the command line exits with status 2 on it.

    Parameters
    ----------
    *args : object
        As for :class:`Exception`: the one-line message.

    Examples
    --------
    >>> try:
    ...     raise InputError("give at least one record")
    ... except ValueError as exc:
    ...     print(repr(exc))
    InputError('give at least one record')
    """


class FileFormatError(InputError):
    """A file that cannot be read as what it claims to be.

    Parameters
    ----------
    path : str
        The file (or another name for the source, e.g. ``"<string>"``).
    key : str or None
        Dotted key inside the file where the problem is (``"plant.G21.den"``),
        or None when the problem concerns the whole file.
    reason : str
        What is wrong, in words a user can act on.

    Examples
    --------
    >>> str(FileFormatError("plant.toml", "plant.den", "is missing"))
    'plant.toml: [plant.den] is missing'
    """

    def __init__(self, path: str, key: str | None, reason: str):
        self.path = str(path)
        self.key = key
        self.reason = " ".join(str(reason).split())  # always one line
        where = f" [{key}]" if key else ""
        super().__init__(f"{self.path}:{where} {self.reason}")

    def __reduce__(self):       # rebuilt from its fields where a worker process's error is read
        return type(self), (self.path, self.key, self.reason)


class ParameterError(InputError):
    """A named physical or design parameter with an invalid value.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (``"tau_v"``).
    reason : str
        What is wrong (whitespace, newlines included, is collapsed to one line).

    Attributes
    ----------
    name, reason : str
        As given (``reason`` on one line).

    Examples
    --------
    >>> e = ParameterError("tau_v", "must be   positive, got -1.0")
    >>> str(e), e.name, isinstance(e, ValueError)
    ('tau_v: must be positive, got -1.0', 'tau_v', True)
    """

    def __init__(self, name: str, reason: str):
        self.name = name
        self.reason = " ".join(str(reason).split())
        super().__init__(f"{name}: {self.reason}")

    def __reduce__(self):
        return type(self), (self.name, self.reason)


class NumericalError(RthsDesignError, ArithmeticError):
    """A computation whose self-check failed (residual, stability, margin).

    Also an ``ArithmeticError``.

    Parameters
    ----------
    *args : object
        As for :class:`Exception`: the one-line message.

    Examples
    --------
    >>> from rths_design.riccati import care
    >>> try:
    ...     care([[1.0]], [[0.0]], [[1.0]], [[1.0]], "example")       # unstabilizable
    ... except NumericalError as exc:
    ...     print(str(exc).split(" (")[0])                                  # then scipy's reason
    example: no stabilizing solution
    """


class SimulationDiverged(NumericalError):
    """A time-domain run whose response grew without bound.

    Parameters
    ----------
    t : float
        Time (s) at which the run was stopped.
    reason : str
        What exceeded which limit.

    Attributes
    ----------
    t : float
        As given (s).
    reason : str
        As given.

    Examples
    --------
    >>> e = SimulationDiverged(1.5, "x_m exceeded 10 in")
    >>> str(e), e.t, isinstance(e, NumericalError)
    ('unstable at t = 1.5 s: x_m exceeded 10 in', 1.5, True)
    """

    def __init__(self, t: float, reason: str):
        self.t = float(t)
        self.reason = reason
        super().__init__(f"unstable at t = {self.t:.6g} s: {reason}")

    def __reduce__(self):
        return type(self), (self.t, self.reason)


class ExecutionError(RthsDesignError, RuntimeError):
    """The executor could not run the work: a process pool's worker died, or the pool was shut down.

    Also a ``RuntimeError``. A dask scheduler re-runs a lost worker's tasks instead
    (:mod:`rths_design.parallel`).

    Parameters
    ----------
    *args : object
        As for :class:`Exception`: the one-line message.

    Examples
    --------
    >>> isinstance(ExecutionError("a worker process died"), RuntimeError)
    True
    """
