"""Measured records as acquisition systems write them (docs/interfaces.md section 3).

One reader for every command that reads records (:func:`read_record`):

- **File types**: delimited text (comma, semicolon, tab or whitespace; with or without a
  header row; ``#`` comment lines) read by pandas' C parser; MATLAB ``.mat`` v4-v7 (scipy)
  and v7.3 (HDF5, h5py); LabVIEW ``.tdms`` (npTDMS, the optional extra ``.[tdms]``). A
  ``.mat`` file holds named vectors of one length, one 2-D matrix (columns ``1..k``), a struct
  of vectors, or Simulink's "Structure With Time" (``time``, ``signals.values``,
  ``signals.label``); a TDMS file one group's channels (``group/channel`` where a name
  repeats), its rate from the channels' ``wf_increment`` when they hold one.
- **Channels** (:class:`RecordMap`): the lab's names (or 1-based column numbers) mapped to
  ``t, x_c, x_m, f_m`` (``x_c1.., x_m1.., f_m1..`` for several actuators), each with its unit
  (``in, mm, cm, m, ft``; ``lbf, N, kN, kip``; ``s, ms``) or an explicit scale factor to the
  toolbox's units (inch, pound-force, second). Without a map the file's own names must be the
  canonical ones (``time`` is taken for ``t``). A mapped channel the file lacks is an error
  naming it and listing the file's columns. Unmapped columns are kept as they are.
- **Time stamps** (decision): the step is the least-squares slope of ``t`` against the sample
  index over the whole column; stamps within a quarter of a step of that grid are accepted as
  rounding or clock jitter and replaced by the grid. The rate is then rounded to six
  significant digits when that moves it by less than three standard deviations of its
  estimate (a 1024 Hz DAQ written with 6 digits gives exactly 1024 Hz; a clock really off
  nominal keeps its rate). A dropped or repeated sample, an extra sample, a step change of rate,
  time running backwards, or stamps written more coarsely than the step are refused, naming
  the first offending row; a declared rate (``fs``) replaces the time column (which may then
  be missing or unusable).
- **Nothing lost, nothing invented**: rows are never dropped, interpolated or reordered; NaN,
  infinity, empty cells, ragged rows, binary data and header-only files are errors naming the
  file, the row and the column. Rows are counted as lines of a file without blank or comment
  lines inside its data, the header being row 1. ``Record.meta`` says what was read (rows,
  rate and where it came from, duration, the source and unit of each channel):
  :func:`describe` prints it in one line.
"""

from __future__ import annotations

import io
import math
import re
import sys
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import FileFormatError, InputError
from ..records import MAX_RECORD_VALUE, Record
from ._files import atomic_write, read_document
from ._tables import load_table
from ._validate import Validator

__all__ = ["RecordMap", "read_record_map", "read_record", "write_record", "write_frame", "describe", "MIN_ROWS",
           "LENGTH_UNITS", "FORCE_UNITS", "TIME_UNITS", "MAX_RECORD_BYTES"]

#: The shortest record accepted (a command may need more: it says so).
MIN_ROWS = 16
#: Largest record file accepted (bytes).
MAX_RECORD_BYTES = 4 * 1024 ** 3
#: Sampling rates a record may have (Hz); an RTHS DAQ runs at 100 Hz - 100 kHz, the limits are wider.
RECORD_RATE_HZ = (1.0, 1e7)
#: Largest time stamp (s): UNIX times (1.7e9 s) pass, a corrupt column does not.
MAX_TIME_STAMP_S = 1e12
#: Length units -> inches.
LENGTH_UNITS = {"in": 1.0, "mm": 1 / 25.4, "cm": 1 / 2.54, "m": 1 / 0.0254, "ft": 12.0}
#: Force units -> pound-force.
FORCE_UNITS = {"lbf": 1.0, "N": 1 / 4.4482216152605, "kN": 1000 / 4.4482216152605, "kip": 1000.0}
#: Time units -> seconds.
TIME_UNITS = {"s": 1.0, "ms": 1e-3}
#: Largest deviation of a stamp from the fitted grid accepted as rounding or jitter (steps).
STAMP_TOLERANCE = 0.25
_CANONICAL = re.compile(r"(t|x_c|x_m|f_m)([0-9]*)\Z")


def _kind(name: str) -> str:
    m = _CANONICAL.match(name)
    if not m:
        raise InputError(f"{name!r} is not a record channel (t, x_c, x_m, f_m, or x_c1, x_m1, f_m1, ...)")
    return {"t": "time", "x_c": "length", "x_m": "length", "f_m": "force"}[m.group(1)]


_UNITS = {"time": TIME_UNITS, "length": LENGTH_UNITS, "force": FORCE_UNITS}


@dataclass(frozen=True)
class RecordMap:
    """How a lab's record maps to the toolbox's channels (``--columns``, ``--units``, ``--scale``,
    ``--fs``, or a small TOML file per lab, :func:`read_record_map`).

    Parameters
    ----------
    columns : dict
        Canonical channel (``t``, ``x_c``, ``x_m``, ``f_m``, ``x_c1``, ...) -> the file's column
        name, or its 1-based number as a string (for files without a header).
    units : dict
        Canonical channel -> unit (keys of :data:`LENGTH_UNITS`, :data:`FORCE_UNITS`,
        :data:`TIME_UNITS`); the record is converted to inch, pound-force, second.
    scale : dict
        Canonical channel -> factor to the toolbox's unit (instead of a unit name).
    fs : float, optional
        Declared sample rate (Hz): replaces the time column.

    Examples
    --------
    >>> m = RecordMap.parse(columns="x_c=Command,x_m=LVDT1", units="x_c=mm,x_m=mm", fs="1024")
    >>> m.columns, m.factor("x_m"), m.fs
    ({'x_c': 'Command', 'x_m': 'LVDT1'}, 0.03937007874015748, 1024.0)
    """

    columns: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    scale: dict = field(default_factory=dict)
    fs: float | None = None

    def __post_init__(self):
        for table in (self.columns, self.units, self.scale):
            for k in table:
                _kind(k)
        for k, u in self.units.items():
            if u not in _UNITS[_kind(k)]:
                raise InputError(f"unit {u!r} of {k}: use one of {', '.join(_UNITS[_kind(k)])}")
        for k, v in self.scale.items():
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                    and abs(v) >= sys.float_info.min):
                raise InputError(f"scale of {k} must be a finite non-zero number, got {v!r}")
        both = set(self.units) & set(self.scale)
        if both:
            raise InputError(f"give {sorted(both)[0]} a unit or a scale factor, not both")
        if self.fs is not None and not RECORD_RATE_HZ[0] <= self.fs <= RECORD_RATE_HZ[1]:
            raise InputError(f"the declared rate must be {RECORD_RATE_HZ[0]:g} - {RECORD_RATE_HZ[1]:g} Hz, "
                             f"got {self.fs!r}")
        sources = [v for v in self.columns.values()]
        if len(set(sources)) != len(sources):
            raise InputError("two channels map to the same column")
        for k, v in self.columns.items():
            if isinstance(v, str) and v.isdigit() and not v.isascii():
                raise InputError(f"columns: {k}={v}: a column number is written in ASCII digits")

    def factor(self, channel: str) -> float:
        """The factor that takes ``channel`` to the toolbox's unit (1 when nothing is said)."""
        if channel in self.scale:
            return float(self.scale[channel])
        unit = self.units.get(channel)
        return 1.0 if unit is None else _UNITS[_kind(channel)][unit]

    def merged(self, other: "RecordMap") -> "RecordMap":
        """This map with ``other``'s entries on top (the command line over a lab's file)."""
        units = {**{k: v for k, v in self.units.items() if k not in other.scale}, **other.units}
        scale = {**{k: v for k, v in self.scale.items() if k not in other.units}, **other.scale}
        return RecordMap({**self.columns, **other.columns}, units, scale,
                         other.fs if other.fs is not None else self.fs)

    @classmethod
    def parse(cls, columns: str | None = None, units: str | None = None, scale: str | None = None,
              fs: str | float | None = None) -> "RecordMap":
        """The map of the command line's ``--columns``, ``--units``, ``--scale`` and ``--fs``
        (``name=value`` pairs joined by commas)."""
        def pairs(text, what):
            out = {}
            for item in (text or "").split(","):
                if not item.strip():
                    continue
                key, sep, val = item.partition("=")
                if not sep or not key.strip() or not val.strip():
                    raise InputError(f"--{what} takes channel=value pairs joined by commas, got {item!r}")
                if key.strip() in out:
                    raise InputError(f"--{what}: {key.strip()} is given twice ({out[key.strip()]!r} and "
                                     f"{val.strip()!r})")
                out[key.strip()] = val.strip()
            return out
        def number(text, what):             # ranges are the map's own checks (__post_init__)
            try:
                if not isinstance(text, str) or text.isascii():
                    return float(text)
            except ValueError:
                pass
            raise InputError(f"{what} must be a number in ASCII digits, got {text!r}")
        sc = {k: number(v, f"--scale {k}=: the factor") for k, v in pairs(scale, "scale").items()}
        rate = None if fs is None else number(fs, "--fs")
        return cls(pairs(columns, "columns"), pairs(units, "units"), sc, rate)


def read_record_map(path) -> RecordMap:
    """A lab's channel map from a TOML file: ``[columns]``, ``[units]``, ``[scale]``, ``fs``.

    Parameters
    ----------
    path : str or Path
        The file, e.g. ``x_c = "Command"`` under ``[columns]`` and ``x_c = "mm"`` under ``[units]``.

    Returns
    -------
    RecordMap

    Raises
    ------
    FileFormatError
        An unreadable file, an unknown key, or a bad unit, factor or rate (naming the key).

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "lab.toml")
    >>> _ = open(p, "w").write('[columns]\\nx_c = "Command"\\nx_m = "LVDT1"\\n[units]\\nx_m = "mm"\\n')
    >>> read_record_map(p).columns
    {'x_c': 'Command', 'x_m': 'LVDT1'}
    """
    path = str(path)
    doc = read_document(path, ".toml")
    v = Validator(path)
    extra = set(doc) - {"columns", "units", "scale", "fs", "description"}
    if extra:
        raise FileFormatError(path, sorted(extra)[0], "unknown key (expected [columns], [units], [scale], fs)")
    tables = {}
    for key in ("columns", "units", "scale"):
        t = doc.get(key, {})
        if not isinstance(t, dict):
            raise FileFormatError(path, key, "must be a table")
        tables[key] = {k: v.number(x, f"{key}.{k}") if key == "scale" else v.text(x, f"{key}.{k}")
                       for k, x in t.items()}
    fs = v.number(doc["fs"], "fs") if "fs" in doc else None
    try:
        return RecordMap(tables["columns"], tables["units"], tables["scale"], fs)
    except InputError as exc:
        raise FileFormatError(path, None, str(exc)) from None


# -- channels and time ------------------------------------------------------------------------

def _column(path, names, data, source: str, channel: str) -> int:
    """Index of ``source`` (a name, or a 1-based number) in the table."""
    if names is not None:
        if source in names:
            return names.index(source)
        folded = [i for i, n in enumerate(names) if n.strip().lower() == source.strip().lower()]
        if len(folded) == 1:
            return folded[0]
    if source.isascii() and source.isdigit() and 1 <= int(source) <= data.shape[1]:
        return int(source) - 1
    have = ", ".join(names) if names is not None else f"columns 1-{data.shape[1]} (no header)"
    raise FileFormatError(path, channel, f"maps to {source!r}, which the file does not have (it has: {have})")


def _channels(path, names, data, mapping: RecordMap) -> tuple[dict, dict]:
    """``{canonical: column index}`` and ``{canonical: source label}``."""
    idx, label = {}, {}
    for ch, src in mapping.columns.items():
        idx[ch] = _column(path, names, data, str(src), ch)
        label[ch] = names[idx[ch]] if names is not None else f"column {idx[ch] + 1}"
    if names is not None:
        for j, n in enumerate(names):
            key = "t" if n in ("time", "Time") and "t" not in idx and "t" not in names else n
            if _CANONICAL.match(key) and key not in idx and j not in idx.values():
                idx[key], label[key] = j, n
    return idx, label


def _check_names(path, chans: set) -> int:
    """The number of actuators of a record with these canonical channels (refusing mixes)."""
    single = {c for c in chans if c in ("x_c", "x_m", "f_m")}
    multi = {c for c in chans if _CANONICAL.match(c) and c != "t" and _CANONICAL.match(c).group(2)}
    if single and multi:
        raise FileFormatError(path, sorted(multi)[0], f"a record has x_c, x_m (one actuator) or x_c1, x_m1, ... "
                                                      f"(several), not both (it has {sorted(single)[0]} too)")
    if single:
        for k in ("x_c", "x_m"):
            if k not in chans:
                raise FileFormatError(path, k, "missing (a record holds x_c and x_m; map them with --columns)")
        return 1
    n = sum(1 for c in multi if c.startswith("x_c"))
    if n == 0:
        raise FileFormatError(path, "x_c", "missing (x_c, x_m or x_c1.., x_m1..; map the lab's names with --columns)")
    for i in range(1, n + 1):
        for k in (f"x_c{i}", f"x_m{i}"):
            if k not in chans:
                raise FileFormatError(path, k, "missing")
    return n


def _rate_from_stamps(path, t: np.ndarray, first_row: int) -> tuple[float, float, float]:
    """``(fs, t0, largest deviation in steps)`` from a time column, or the row where it breaks."""
    n = t.size
    far = np.flatnonzero(~(np.abs(t) <= MAX_TIME_STAMP_S))
    if far.size:
        r = int(far[0])
        raise FileFormatError(path, f"row {r + first_row}, t", f"the time stamp {t[r]:.6g} s is beyond "
                                                               f"+/-{MAX_TIME_STAMP_S:g} s (check the time unit)")
    d = np.diff(t)
    back = np.flatnonzero(d < 0)
    if back.size:
        r = int(back[0]) + 1
        raise FileFormatError(path, f"row {r + first_row}, t", f"time runs backwards (from {t[r - 1]:.9g} s "
                                                               f"to {t[r]:.9g} s)")
    k = np.arange(n, dtype=float)
    kc, tc = k - k.mean(), t - t.mean()
    h = float(kc @ tc / (kc @ kc))
    if not h > 0:
        raise FileFormatError(path, "t", "does not advance (every stamp is the same)")
    dev = (tc - h * kc) / h
    worst = float(np.max(np.abs(dev)))
    if worst > STAMP_TOLERANCE:
        zeros = np.flatnonzero(d == 0)
        gaps = np.flatnonzero(d > 1.5 * h)
        extra = np.flatnonzero((d > 0) & (d < 0.5 * h))
        if zeros.size > 1:
            r = int(zeros[0]) + 1
            q = float(np.median(d[d > 0])) if np.any(d > 0) else 0.0
            raise FileFormatError(path, f"row {r + first_row}, t",
                                  f"the time stamps are written more coarsely than the sample step: from here on "
                                  f"they repeat ({zeros.size} repeats; resolution about {q:.3g} s against a step of "
                                  f"{h:.6g} s); declare the rate with --fs HZ")
        if zeros.size == 1:
            r = int(zeros[0]) + 1
            raise FileFormatError(path, f"row {r + first_row}, t", f"repeats the time stamp {t[r]:.9g} s "
                                                                   "(a repeated sample)")
        if gaps.size:
            r = int(gaps[0]) + 1
            raise FileFormatError(path, f"row {r + first_row}, t",
                                  f"the step grows to {d[r - 1]:.6g} s from {h:.6g} s: "
                                  f"{int(round(d[r - 1] / h)) - 1} sample(s) dropped")
        if extra.size:
            r = int(extra[0]) + 1
            raise FileFormatError(path, f"row {r + first_row}, t", f"the step shrinks to {d[r - 1]:.6g} s from "
                                                                   f"{h:.6g} s (an extra sample)")
        c = np.cumsum(d - d.mean())                    # the change point of the step (CUSUM)
        r = int(np.argmax(np.abs(c))) + 1
        raise FileFormatError(path, f"row {r + first_row}, t",
                              f"the sampling rate changes near here: the step is {np.median(d[:r]):.6g} s before "
                              f"and {np.median(d[r:]):.6g} s after (the stamps leave the uniform grid by up to "
                              f"{worst:.2f} steps; at most {STAMP_TOLERANCE} is accepted)")
    fs = 1.0 / h
    sigma = float(np.std(dev)) * h * math.sqrt(12.0 / max(n ** 3 - n, 1))       # std of the slope
    snapped = float(f"{fs:.6g}")
    if abs(1.0 / snapped - h) <= 3.0 * sigma + 1e-12 * h:
        fs = snapped
    return fs, float(t[0]), worst


def read_record(path, mapping: RecordMap | None = None, *, fs: float | None = None,
                min_rows: int = MIN_ROWS) -> Record:
    """Read a record of any supported type (module docstring), map and convert its channels.

    Parameters
    ----------
    path : str or Path
        ``.csv``/``.tsv``/``.txt``/``.dat`` (delimited text), ``.mat`` or ``.tdms``.
    mapping : RecordMap, optional
        The lab's channel names, units or scale factors and a declared rate.
    fs : float, optional
        Declared sample rate (Hz), over the map's.
    min_rows : int
        The fewest rows accepted (default :data:`MIN_ROWS`; a command asks for what it needs).

    Returns
    -------
    Record
        ``t`` exactly uniform, every mapped channel in inch / pound-force, unmapped columns as
        they are; ``meta`` holds what was read (:func:`describe`).

    Raises
    ------
    FileFormatError
        Names the file and the row and/or column (module docstring).
    InputError
        A bad map, or an optional reader (h5py, npTDMS) that is not installed.

    Examples
    --------
    A record in mm with the lab's names and a time column written to 6 significant digits:

    >>> import os, tempfile
    >>> import numpy as np
    >>> p = os.path.join(tempfile.mkdtemp(), "lab.csv")
    >>> k = np.arange(2048)
    >>> rows = [f"{x / 1024:.6g};{2.54 * np.sin(x / 50):.10g};{2.54 * np.sin(x / 51):.10g}" for x in k]
    >>> _ = open(p, "w").write("Time;Command;LVDT1\\n" + "\\n".join(rows) + "\\n")
    >>> r = read_record(p, RecordMap.parse(columns="x_c=Command,x_m=LVDT1", units="x_c=mm,x_m=mm"))
    >>> r.fs, round(float(r.columns["x_c"].max()), 4), r.meta["rate"]
    (1024.0, 0.1, 'time column (least squares)')
    """
    path = str(path)
    mapping = mapping or RecordMap()
    if fs is not None:
        mapping = mapping.merged(RecordMap(fs=float(fs)))
    names, data, first_row, file_fs = load_table(path, MAX_RECORD_BYTES)
    if data.ndim != 2 or data.shape[0] < min_rows:
        raise FileFormatError(path, None, f"has {data.shape[0] if data.ndim == 2 else 0} data rows "
                                          f"(at least {min_rows} needed)")
    bad = ~np.isfinite(data)
    if bad.any():
        i, j = (int(x) for x in np.argwhere(bad)[0])
        col = names[j] if names is not None else f"column {j + 1}"
        raise FileFormatError(path, f"row {i + first_row}, {col}", "is empty or not a finite number")
    idx, label = _channels(path, names, data, mapping)
    actuators = _check_names(path, set(idx))
    n = data.shape[0]
    declared = mapping.fs if mapping.fs is not None else file_fs
    if declared is not None:
        rate, t0, worst = float(declared), 0.0, None
        how = "declared (--fs)" if mapping.fs is not None else "the file's waveform increment"
        if "t" in idx:
            t0 = float(data[0, idx["t"]]) * mapping.factor("t")
    elif "t" in idx:
        rate, t0, worst = _rate_from_stamps(path, data[:, idx["t"]] * mapping.factor("t"), first_row)
        how = "time column (least squares)"
    else:
        raise FileFormatError(path, "t", "missing: name the time column (--columns t=NAME) or declare the "
                                         "rate (--fs HZ)")
    if not RECORD_RATE_HZ[0] <= rate <= RECORD_RATE_HZ[1]:
        raise FileFormatError(path, "t" if how.startswith("time") else None,
                              f"gives a sampling rate of {rate:.6g} Hz ({how}), outside "
                              f"{RECORD_RATE_HZ[0]:g} Hz - {RECORD_RATE_HZ[1]:g} Hz: check the time unit")
    t = t0 + np.arange(n) / rate
    cols, units = {}, {}
    if "t" in idx and label["t"] != "t":
        units["t"] = f"{label['t']} ({mapping.units.get('t', 's')})"
    for ch, j in idx.items():
        if ch == "t":
            continue
        f = mapping.factor(ch)
        cols[ch] = data[:, j] * f if f != 1.0 else data[:, j].copy()
        big = np.flatnonzero(~(np.abs(cols[ch]) <= MAX_RECORD_VALUE))
        if big.size:
            raise FileFormatError(path, f"row {int(big[0]) + first_row}, {label[ch]}",
                                  f"holds {data[big[0], j]:.6g} (at most {MAX_RECORD_VALUE:g} in magnitude "
                                  "after the unit: a saturated or corrupt channel)")
        unit = mapping.units.get(ch) or (f"x {mapping.scale[ch]:g}" if ch in mapping.scale else "as read")
        units[ch] = f"{label[ch]} ({unit})" if label[ch] != ch or unit != "as read" else ch
    used = set(idx.values())
    for j in range(data.shape[1]):
        if j not in used:
            key = names[j] if names is not None else str(j + 1)
            cols.setdefault(key, data[:, j].copy())
    meta = {"rows": n, "fs_hz": rate, "duration_s": n / rate, "rate": how, "channels": units,
            "actuators": actuators, "largest_stamp_deviation_steps": worst}
    return Record(path=path, t=t, columns=cols, sample_rate=rate, meta=meta)


def describe(record: Record) -> str:
    """One line of what was read: rows, rate and its source, duration, each channel's source.

    Parameters
    ----------
    record : Record
        As :func:`read_record` returns it.

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> from rths_design.records import Record
    >>> r = Record("r.csv", np.arange(4) / 1024, {"x_c": np.ones(4), "x_m": np.ones(4)}, sample_rate=1024.0,
    ...            meta={"rows": 4, "fs_hz": 1024.0, "duration_s": 4 / 1024, "rate": "declared (--fs)",
    ...                  "channels": {"x_c": "Command (mm)", "x_m": "x_m"}})
    >>> describe(r)
    'r.csv: 4 rows at 1024 Hz (declared (--fs)), 0.00391 s; x_c <- Command (mm), x_m'
    """
    m = record.meta or {}
    chans = ", ".join(k if v == k else f"{k} <- {v}" for k, v in m.get("channels", {}).items())
    dev = m.get("largest_stamp_deviation_steps")
    how = m.get("rate", "")
    if dev is not None:
        how += f", stamps within {dev:.2g} of a step of the grid" if dev >= 1e-3 else ", stamps on the grid"
    return (f"{record.path}: {m.get('rows', record.t.size)} rows at {record.fs:.6g} Hz ({how}), "
            f"{m.get('duration_s', record.t.size / record.fs):.3g} s; {chans}")


def write_record(path, t, columns: dict) -> None:
    """Write a record as CSV with a header row (``repr`` precision, atomically).

    Parameters
    ----------
    path : str or Path
        Destination (section 3's format).
    t : array_like
        Time (s), ``N`` values (at least :data:`MIN_ROWS`).
    columns : dict of str -> array_like
        The other columns, each ``N`` values (not ``t``).

    Returns
    -------
    None

    Raises
    ------
    InputError
        Too few rows, a column named ``t``, or columns of different lengths.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> p = os.path.join(tempfile.mkdtemp(), "r.csv")
    >>> write_record(p, np.arange(16) / 1024, {"x_c": np.zeros(16), "x_m": np.zeros(16)})
    >>> open(p).readline()
    't,x_c,x_m\\n'
    """
    t = np.asarray(t, dtype=float)
    if "t" in columns:
        raise InputError("the time goes in t, not among the columns")
    arrs = [np.asarray(columns[k], dtype=float) for k in columns]
    if t.ndim != 1 or t.size < MIN_ROWS or any(a.shape != t.shape for a in arrs):
        raise InputError(f"a record needs at least {MIN_ROWS} rows and columns as long as t")
    names = ["t"] + list(columns)
    buf = io.StringIO()
    buf.write(",".join(names) + "\n")
    for row in np.column_stack([t] + arrs):
        buf.write(",".join(repr(float(v)) for v in row) + "\n")
    atomic_write(path, buf.getvalue())


def write_frame(path, frame, comments=()) -> None:
    """Write a table of time histories (a :class:`pandas.DataFrame`, e.g. a simulation's
    ``frame``) as CSV with a header row, atomically, every number in full double precision (the
    shortest decimal that reads back to the same double, as ``repr``; NaN as an empty cell).

    Parameters
    ----------
    path : str or Path
        Destination.
    frame : pandas.DataFrame
        Its columns, ``t`` first (the record format of docs/interfaces.md section 3).
    comments : sequence of str
        Lines written first, each after ``# `` (one line each; the record readers skip them).

    Returns
    -------
    None

    Raises
    ------
    InputError
        A comment holding a line break.

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> p = os.path.join(tempfile.mkdtemp(), "run.csv")
    >>> write_frame(p, pd.DataFrame({"t": [0.0, 0.5], "x_d": [0.0, 1.0 / 3]}), ["made by a doctest"])
    >>> open(p).read().splitlines()
    ['# made by a doctest', 't,x_d', '0.0,0.0', '0.5,0.3333333333333333']
    """
    lines = [str(c) for c in comments]
    if any("\n" in c or "\r" in c for c in lines):
        raise InputError("a CSV comment must be one line")
    head = "".join(f"# {c}\n" for c in lines)
    atomic_write(path, head + frame.to_csv(index=False, float_format=None, lineterminator="\n"))
