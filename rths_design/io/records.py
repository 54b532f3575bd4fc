"""Measured records (interfaces.md section 3): uniformly sampled CSV with a header row.

Columns: ``t`` (s), ``x_c`` (command), ``x_m`` (measured displacement),
optional ``f_m`` (force); several actuators use ``x_c1, x_c2, x_m1, ...``.
Extra columns are kept. Reading is strict: a missing column, a non-number, a
NaN, time that does not increase uniformly (relative jitter above 1e-6 of
the step), or fewer than 16 rows is an error naming the file, the row or the
column.
"""

from __future__ import annotations

import csv
import io
import math

import numpy as np

from ..exceptions import FileFormatError
from ..records import Record
from ._files import atomic_write, decode, read_bytes

__all__ = ["read_record", "write_record", "write_frame", "MIN_ROWS"]

MIN_ROWS = 16
_JITTER = 1e-6


def read_record(path) -> Record:
    """Read and validate a CSV record.

    Parameters
    ----------
    path : str or Path
        A CSV file of docs/interfaces.md section 3: a header row with ``t`` (s) and
        ``x_c``, ``x_m`` (in; or ``x_c1..x_cn``, ``x_m1..x_mn``), optional ``f_m`` (lbf) and
        any other columns, then at least :data:`MIN_ROWS` rows.

    Returns
    -------
    Record
        ``t`` made exactly uniform (the jitter of up to 1e-6 of the step is removed) and every
        other column by name.

    Raises
    ------
    FileFormatError
        Names the file and the row and/or column: a missing column, a cell that is not a
        finite number, a short row, fewer than 16 rows, or time that does not increase
        uniformly.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> p = os.path.join(tempfile.mkdtemp(), "r.csv")
    >>> t = np.arange(32) / 1024
    >>> write_record(p, t, {"x_c": np.sin(t), "x_m": np.sin(t)})
    >>> r = read_record(p)
    >>> r.fs, r.actuators
    (1024.0, 1)

    Two actuators, and a time step that is not uniform:

    >>> write_record(p, t, {"x_c1": t, "x_c2": -t, "x_m1": t, "x_m2": -t})
    >>> read_record(p).measured().shape
    (2, 32)
    >>> t[5] += 1e-4
    >>> write_record(p, t, {"x_c": t, "x_m": t})
    >>> read_record(p)
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: ...r.csv: [row 7, t] is not uniformly sampled (step 0.0010765625 s, ...)
    """
    path = str(path)
    text = decode(path, read_bytes(path))
    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise FileFormatError(path, None, "is empty (expected a header row and data rows)")
    header = [h.strip() for h in rows[0]]
    if len(set(header)) != len(header) or any(not h for h in header):
        raise FileFormatError(path, None, "header names must be distinct and non-empty")
    if "t" not in header:
        raise FileFormatError(path, "t", "missing: the first column should be the time t (s)")
    data = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise FileFormatError(path, f"row {i}", f"has {len(row)} values, the header {len(header)}")
        for j, cell in enumerate(row):
            try:
                v = float(cell)
            except ValueError:
                raise FileFormatError(path, f"row {i}, {header[j]}", f"is not a number: {cell.strip()!r}") from None
            if not math.isfinite(v):
                raise FileFormatError(path, f"row {i}, {header[j]}", f"must be finite, got {cell.strip()}")
            data[i - 2, j] = v
    if data.shape[0] < MIN_ROWS:
        raise FileFormatError(path, None, f"has {data.shape[0]} data rows (at least {MIN_ROWS} needed)")
    cols = {h: data[:, j].copy() for j, h in enumerate(header)}
    t = cols.pop("t")
    dt = np.diff(t)
    step = (t[-1] - t[0]) / (t.size - 1)
    if step <= 0 or np.any(dt <= 0):
        raise FileFormatError(path, "t", "must increase from row to row")
    bad = np.flatnonzero(np.abs(dt - step) > _JITTER * step + 1e-12)
    if bad.size:
        raise FileFormatError(path, f"row {bad[0] + 3}, t", f"is not uniformly sampled (step "
                                                           f"{dt[bad[0]]:.9g} s, expected {step:.9g} s)")
    t = t[0] + step * np.arange(t.size)
    has_single = "x_c" in cols or "x_m" in cols
    if has_single:
        for k in ("x_c", "x_m"):
            if k not in cols:
                raise FileFormatError(path, k, "missing (a record holds x_c and x_m)")
    else:
        n = sum(1 for k in cols if k.startswith("x_c") and k[3:].isdigit())
        if n == 0:
            raise FileFormatError(path, "x_c", "missing (x_c, x_m or x_c1.., x_m1..)")
        for i in range(1, n + 1):
            for k in (f"x_c{i}", f"x_m{i}"):
                if k not in cols:
                    raise FileFormatError(path, k, "missing")
    return Record(path=path, t=t, columns=cols)


def write_record(path, t, columns: dict) -> None:
    """Write a record as CSV (``repr`` precision, atomically).

    Parameters
    ----------
    path : str or Path
        Destination.
    t : array_like
        Time (s).
    columns : dict of str -> array_like
        The other columns in order (``x_c``, ``x_m``, ``f_m``, ...), each as long as ``t``.
        Nothing is checked here: :func:`read_record` validates when the file is read.

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "r.csv")
    >>> write_record(p, [0.0, 1 / 3], {"x_c": [0.1, 0.2]})
    >>> open(p).read().splitlines()
    ['t,x_c', '0.0,0.1', '0.3333333333333333,0.2']
    """
    t = np.asarray(t, dtype=float)
    names = ["t"] + list(columns)
    arr = np.column_stack([t] + [np.asarray(columns[k], dtype=float) for k in columns])
    lines = [",".join(names)] + [",".join(repr(float(v)) for v in row) for row in arr]
    atomic_write(path, "\n".join(lines) + "\n")


def write_frame(path, frame) -> None:
    """Write a table of time histories (a :class:`pandas.DataFrame`, e.g. a simulation's
    ``frame``) as CSV with a header row, 10 significant digits, atomically.

    Parameters
    ----------
    path : str or Path
        Destination.
    frame : pandas.DataFrame
        Its columns, ``t`` first (the record format of docs/interfaces.md section 3).

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> p = os.path.join(tempfile.mkdtemp(), "run.csv")
    >>> write_frame(p, pd.DataFrame({"t": [0.0, 0.5], "x_d": [0.0, 1.0 / 3]}))
    >>> open(p).read().splitlines()
    ['t,x_d', '0,0', '0.5,0.3333333333']
    """
    atomic_write(path, frame.to_csv(index=False, float_format="%.10g"))
