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
]


class RthsDesignError(Exception):
    """Base class of every error raised on purpose by rths-design."""


class InputError(RthsDesignError, ValueError):
    """Bad input: a value, an argument or a file the caller can correct."""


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


class ParameterError(InputError):
    """A named physical or design parameter with an invalid value.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (``"tau_v"``).
    reason : str
        What is wrong.
    """

    def __init__(self, name: str, reason: str):
        self.name = name
        self.reason = " ".join(str(reason).split())
        super().__init__(f"{name}: {self.reason}")


class NumericalError(RthsDesignError, ArithmeticError):
    """A computation whose self-check failed (residual, stability, margin)."""


class SimulationDiverged(NumericalError):
    """A time-domain run whose response grew without bound.

    Parameters
    ----------
    t : float
        Time (s) at which the run was stopped.
    reason : str
        What exceeded which limit.
    """

    def __init__(self, t: float, reason: str):
        self.t = float(t)
        self.reason = reason
        super().__init__(f"unstable at t = {self.t:.6g} s: {reason}")
