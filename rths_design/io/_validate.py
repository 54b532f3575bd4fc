"""Validation of parsed file data, shared by every reader of ``rths_design.io``."""

from __future__ import annotations

import math
import re

import numpy as np

from ..exceptions import FileFormatError

__all__ = ["Validator", "entry_key"]

_NAME_OK = re.compile(r"^[^\x00-\x1f\x7f.]{1,200}$")  # python-control forbids "."


def entry_key(r: int, c: int, p: int, m: int) -> str:
    """File key of MIMO entry (r, c), 0-based, of a p x m system: ``G12``, or ``G10_2`` above 9.

    Parameters
    ----------
    r, c : int
        Row (output) and column (input) of the entry, counted from 0.
    p, m : int
        Outputs and inputs of the system; with 10 or more of either, every key of the
        system takes the ``G<row>_<col>`` form.

    Returns
    -------
    str
        The key of docs/interfaces.md section 1, indices counted from 1.

    Examples
    --------
    >>> entry_key(0, 1, 2, 2), entry_key(9, 1, 10, 2)
    ('G12', 'G10_2')
    """
    return f"G{r + 1}{c + 1}" if p < 10 and m < 10 else f"G{r + 1}_{c + 1}"


class Validator:
    """Validates parsed file data once, where it enters; every error names file and key.

    Each method checks one value of a parsed document (``key`` is its dotted key, e.g.
    ``"plant.den"``) and returns it converted (floats, float arrays), or raises the
    :class:`~rths_design.exceptions.FileFormatError` naming the file, the key and the reason.

    Parameters
    ----------
    path : str
        The file being read (named in every error).

    Examples
    --------
    >>> v = Validator("plant.toml")
    >>> v.vector([1, 577.0], "plant.den").tolist()
    [1.0, 577.0]
    >>> v.number(True, "plant.den[0]")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: plant.toml: [plant.den[0]] must be a number, not a boolean
    >>> A, B, C, D = v.state_space(v.matrix([], "plant.A"), v.matrix([], "plant.B"),
    ...                            v.matrix([], "plant.C"), v.matrix([[2.0]], "plant.D"))
    >>> B.shape, C.shape                          # a static gain: no states
    ((0, 1), (1, 0))
    """

    def __init__(self, path: str):
        self.path = path

    def fail(self, key, reason) -> FileFormatError:
        """The error (to be raised) for ``key``, or for the whole file when ``key`` is None."""
        return FileFormatError(self.path, key, reason)

    def table(self, value, key) -> dict:
        """``value`` if it is a table (dict)."""
        if not isinstance(value, dict):
            raise self.fail(key, f"must be a table, not {_kind(value)}")
        return value

    def number(self, value, key) -> float:
        """``value`` as a finite float (booleans are not numbers)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, f"must be a number, not {_kind(value)}")
        try:
            x = float(value)
        except OverflowError:
            raise self.fail(key, f"number {value} is too large") from None
        if not math.isfinite(x):
            raise self.fail(key, f"must be a finite number, got {x}")
        return x

    def vector(self, value, key) -> np.ndarray:
        """A non-empty list of numbers as a float array."""
        if not isinstance(value, list):
            raise self.fail(key, f"must be a list of numbers, not {_kind(value)}")
        if not value:
            raise self.fail(key, "must not be empty")
        return np.array([self.number(v, f"{key}[{i}]") for i, v in enumerate(value)], dtype=float)

    def matrix(self, value, key) -> np.ndarray:
        """A list of equally long rows of numbers as a 2-D float array (``[]`` gives 0 x 0)."""
        if not isinstance(value, list):
            raise self.fail(key, f"must be a list of rows, not {_kind(value)}")
        if not value:
            return np.zeros((0, 0))
        rows = []
        for i, row in enumerate(value):
            if not isinstance(row, list):
                raise self.fail(f"{key}[{i}]", f"must be a row (list of numbers), not {_kind(row)}")
            rows.append([self.number(v, f"{key}[{i}][{j}]") for j, v in enumerate(row)])
        widths = {len(r) for r in rows}
        if len(widths) != 1:
            raise self.fail(key, f"rows have different lengths {sorted(widths)}")
        return np.array(rows, dtype=float)

    def names(self, value, key) -> list[str]:
        """A non-empty list of distinct signal names (1-200 characters, no ``.``, no control characters)."""
        if not isinstance(value, list) or not value:
            raise self.fail(key, "must be a non-empty list of signal names")
        out = []
        for i, v in enumerate(value):
            if not isinstance(v, str) or not _NAME_OK.match(v):
                raise self.fail(f"{key}[{i}]", "must be a name of 1-200 characters without '.' or "
                                              "control characters")
            out.append(v)
        if len(set(out)) != len(out):
            raise self.fail(key, "names must be distinct")
        return out

    def text(self, value, key) -> str:
        """``value`` if it is a string."""
        if not isinstance(value, str):
            raise self.fail(key, f"must be a string, not {_kind(value)}")
        return value

    def state_space(self, A, B, C, D, prefix: str = ""):
        """Check the shapes of parsed A, B, C, D (D sets outputs x inputs); an empty A is a static gain."""
        if D.size == 0:
            raise self.fail(f"{prefix}D", "must not be empty")
        p, m = D.shape
        n = A.shape[0]
        if A.shape != (n, n):
            raise self.fail(f"{prefix}A", f"must be square, got {A.shape[0]}x{A.shape[1]}")
        if n == 0:
            if B.size or C.size:
                raise self.fail(f"{prefix}B", "A is empty, so B and C must be empty too")
            B, C = np.zeros((0, m)), np.zeros((p, 0))
        if B.shape != (n, m):
            raise self.fail(f"{prefix}B", f"must be {n}x{m} (A is {n}x{n}, D is {p}x{m}), "
                                          f"got {B.shape[0]}x{B.shape[1]}")
        if C.shape != (p, n):
            raise self.fail(f"{prefix}C", f"must be {p}x{n} (A is {n}x{n}, D is {p}x{m}), "
                                          f"got {C.shape[0]}x{C.shape[1]}")
        return A, B, C, D


def _kind(v) -> str:
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "a list"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, (int, float)):
        return "a number"
    return type(v).__name__
