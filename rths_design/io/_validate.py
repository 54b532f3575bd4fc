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

    Examples
    --------
    >>> entry_key(0, 1, 2, 2), entry_key(9, 1, 10, 2)
    ('G12', 'G10_2')
    """
    return f"G{r + 1}{c + 1}" if p < 10 and m < 10 else f"G{r + 1}_{c + 1}"


class Validator:
    """Validates parsed file data once, where it enters; every error names file and key."""

    def __init__(self, path: str):
        self.path = path

    def fail(self, key, reason) -> FileFormatError:
        return FileFormatError(self.path, key, reason)

    def table(self, value, key) -> dict:
        if not isinstance(value, dict):
            raise self.fail(key, f"must be a table, not {_kind(value)}")
        return value

    def number(self, value, key) -> float:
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
        if not isinstance(value, list):
            raise self.fail(key, f"must be a list of numbers, not {_kind(value)}")
        if not value:
            raise self.fail(key, "must not be empty")
        return np.array([self.number(v, f"{key}[{i}]") for i, v in enumerate(value)], dtype=float)

    def matrix(self, value, key) -> np.ndarray:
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
