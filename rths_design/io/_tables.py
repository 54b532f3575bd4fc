"""The tables inside record files: delimited text (pandas' C parser), ``.mat`` v4-v7.3, ``.tdms``.

Private to :mod:`rths_design.io.records`, which maps, converts and checks what these return.
"""

from __future__ import annotations

import contextlib
import math
import re
from pathlib import Path

import numpy as np

from ..exceptions import FileFormatError, InputError

__all__ = ["load_table"]

_TEXT_SUFFIXES = {".csv", ".txt", ".tsv", ".dat", ".asc", ".lvm", ""}


#: A cell that is a number: ASCII digits (``1_0``, ``١``, ``0x1`` are not), or a NaN or an
#: infinity, which the reader then refuses by its row and column as not finite. The cell is
#: stripped of ASCII spaces and tabs only (a non-breaking space is not a separator).
_NUMBER = (r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
           r"|[iI][nN][fF](?:[iI][nN][iI][tT][yY])?|[nN][aA][nN])")
_NUMBER_RE = re.compile(_NUMBER + r"\Z")
_SPACES = " \t\r"
#: How far the reader looks for the first data rows (a header or comment line may be long).
MAX_HEAD_BYTES = 64 * 1024 * 1024


def _is_number(text: str) -> bool:
    return _NUMBER_RE.match(text.strip(_SPACES)) is not None


def _exact_floats(pd) -> dict:
    """The C parser's option that reads every decimal to the nearest double (a file written with
    ``repr`` reads back bit for bit): its default from pandas 3 on (where the option is
    deprecated), ``float_precision="round_trip"`` before (whose default may miss by an ulp)."""
    return {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


def _head(path: str):
    """``(leading blank or comment lines, lines, body lines)`` of the start of a text file: read
    until 51 data lines (the sample of the separator and the header) are complete, the file
    ends, or :data:`MAX_HEAD_BYTES` (a header or comment line of any length below it is read)."""
    size, head = 1 << 16, b""
    with open(path, "rb") as fh:
        while True:
            chunk = fh.read(size - len(head))
            head += chunk
            end = len(head) < size
            if b"\x00" in head:
                raise FileFormatError(path, None, "holds binary data, not text (a .mat or .tdms file needs its "
                                                  "suffix)")
            try:
                text = head.decode("utf-8-sig")
            except UnicodeDecodeError as exc:
                if end or exc.start < len(head) - 4:                  # not a character cut at the end
                    raise FileFormatError(path, None, f"is not UTF-8 text (byte {exc.start + 1})") from None
                text = head[:exc.start].decode("utf-8-sig")
            lines = text.splitlines()
            if not end and lines:
                lines = lines[:-1]                                # the last line may be cut
            skip = 0
            while skip < len(lines) and (not lines[skip].strip() or lines[skip].lstrip().startswith("#")):
                skip += 1
            body = [ln for ln in lines[skip:] if ln.strip() and not ln.lstrip().startswith("#")]
            if end or len(body) > 50:
                break
            if size >= MAX_HEAD_BYTES:
                if len(body) > 1:
                    break
                raise FileFormatError(path, None, f"holds no complete data row in its first {MAX_HEAD_BYTES} bytes "
                                                  "(a header or comment line that long is not a record's)")
            size *= 4
    if not body:
        raise FileFormatError(path, None, "is empty (expected rows of numbers, optionally under a header row)")
    return skip, lines, body


def _refuse_inline_comments(path: str, first_row: int, sep, names) -> None:
    """Refuse a ``#`` inside a data line (pandas' comment character would drop the rest of the
    line: ``1#2`` would read as 1); a comment line starts with ``#``. Header lines are not read
    by pandas, so a ``#`` in a column name is kept."""
    line, fresh, comment = 1, True, False        # line number; only white space so far; in a comment
    with open(path, "rb") as fh:
        while block := fh.read(1 << 20):
            pos = 0
            while True:
                if comment:
                    nl = block.find(b"\n", pos)
                    if nl < 0:
                        break
                    line, pos, fresh, comment = line + 1 + block.count(b"\n", pos, nl), nl + 1, True, False
                i = block.find(b"#", pos)
                if i < 0:
                    break
                nl = block.rfind(b"\n", pos, i)
                if nl >= 0:
                    line, fresh, pos = line + 1 + block.count(b"\n", pos, nl), True, nl + 1
                prefix = block[pos:i]
                if fresh and not prefix.strip():
                    comment, pos = True, i + 1
                    continue
                if line >= first_row:
                    cells = prefix.decode("utf-8", "replace")
                    j = cells.count(sep) if sep else len(cells.split()) - (0 if cells[-1:].isspace() else 1)
                    col = names[j] if names and 0 <= j < len(names) else f"column {j + 1}"
                    where = f"row {line}, {col}" if fresh else f"row {line}"
                    raise FileFormatError(path, where, "holds '#' inside the row: a comment must take a whole line "
                                                       "(the rest of the row would be dropped)")
                pos, fresh = i + 1, False
            nl = block.rfind(b"\n", pos)
            if nl >= 0:
                line += 1 + block.count(b"\n", pos, nl)
                fresh, comment = not block[nl + 1:].strip(), False
            elif block[pos:].strip():
                fresh = False


def _text_table(path: str):
    """``(names or None, data N x k, first data row's line number)`` of a delimited text file."""
    import pandas as pd

    skip, lines, body = _head(path)
    sample = body[:50]
    sep = None
    for cand in (",", "\t", ";"):
        counts = {ln.count(cand) for ln in sample}
        if len(counts) == 1 and counts.pop() > 0:
            sep = cand
            break
    split = (lambda ln: ln.split(sep)) if sep else (lambda ln: ln.split())
    first = [c.strip() for c in split(body[0])]
    header = not all(_is_number(c) for c in first)
    if header and len(body) == 1:
        raise FileFormatError(path, None, "holds a header row but no data rows")
    names = first if header else None
    if names is not None and (len(set(names)) != len(names) or any(not n for n in names)):
        raise FileFormatError(path, None, "header names must be distinct and non-empty")
    k = len(first)
    first_row = skip + (2 if header else 1)
    _refuse_inline_comments(path, first_row, sep, names)
    kw = dict(sep=sep if sep else r"\s+", header=None, skiprows=skip + (1 if header else 0), comment="#",
              skip_blank_lines=True, dtype=np.float64, engine="c", encoding="utf-8-sig", **_exact_floats(pd))
    try:
        frame = pd.read_csv(path, names=list(range(k)), **kw)
    except UnicodeDecodeError as exc:
        raise FileFormatError(path, None, f"is not UTF-8 text ({exc.reason} at byte {exc.start + 1} of a block)") \
            from None
    except (ValueError, pd.errors.ParserError) as exc:
        raise _text_error(path, exc, kw, k, names, first_row) from None
    return names, frame.to_numpy(dtype=float), first_row


def _text_error(path, exc, kw, k, names, first_row) -> FileFormatError:
    """The row and column of the first bad cell (read again as text: only on the error path)."""
    import pandas as pd

    m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(exc))
    if m:
        return FileFormatError(path, f"row {int(m.group(2)) + first_row - 1}",
                               f"has {m.group(3)} values, the first row {k}")
    kw = {**kw, "dtype": str}
    for c, chunk in enumerate(pd.read_csv(path, names=list(range(k)), chunksize=1 << 16, keep_default_na=False,
                                          **kw)):
        bad = None                                     # (row in the chunk, column, cell) of the first
        for j in range(k):
            col = chunk[j]
            text = col.fillna("").astype(str).str.strip(_SPACES)
            wrong = np.flatnonzero(~(text.str.fullmatch(_NUMBER) | col.isna()).to_numpy())  # NaN: a short row
            if wrong.size and (bad is None or wrong[0] < bad[0]):
                bad = (int(wrong[0]), j, str(col.iloc[wrong[0]]))
        if bad is not None:
            i, j, cell = bad
            what = "is empty" if not cell.strip(_SPACES) else f"is not a number: {cell.strip(_SPACES)[:40]!r}"
            return FileFormatError(path, f"row {c * (1 << 16) + i + first_row}, "
                                         f"{names[j] if names else f'column {j + 1}'}", what)
    return FileFormatError(path, None, f"cannot be read as rows of numbers ({' '.join(str(exc).split())})")


def _mat_vectors(path: str) -> dict:
    """Named numeric vectors of a ``.mat`` file (v4-v7 via scipy, v7.3 via h5py)."""
    with open(path, "rb") as fh:
        head = fh.read(128)
    if b"MATLAB 7.3" in head:
        return _mat73_vectors(path)
    import scipy.io

    try:
        raw = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False, mat_dtype=False)
    except Exception as exc:  # scipy raises several types for a bad file
        raise FileFormatError(path, None, f"is not a readable MATLAB file ({type(exc).__name__}: {exc})") from None
    out = {}

    def add(name, vec):
        if name in out:
            raise FileFormatError(path, name, "is the name of two columns (a Simulink label repeated, or equal "
                                              "to a variable's name)")
        out[name] = vec

    def walk(name, value):
        struct = scipy.io.matlab.mat_struct
        if isinstance(value, struct):
            fields = value._fieldnames
            if "time" in fields and "signals" in fields:           # Simulink "Structure With Time"
                where = f"{name}.time" if name else "time"
                if np.size(value.time):                           # "Structure" (no time) saves []
                    add(where, _mat_numeric(path, where, value.time))
                sigs = value.signals
                sigs = np.atleast_1d(sigs) if isinstance(sigs, (struct, np.ndarray)) else sigs
                if not (isinstance(sigs, np.ndarray) and all(isinstance(sg, struct) for sg in sigs.ravel())):
                    raise FileFormatError(path, f"{name}.signals", f"must be a struct array with fields values and "
                                                                  f"label, not {_mat_class(value.signals)}")
                for i, sg in enumerate(sigs.ravel()):
                    here = f"{name}.signals({i + 1})"
                    if "values" not in sg._fieldnames:
                        raise FileFormatError(path, here, "has no field values")
                    label = _mat_label(path, f"{here}.label", getattr(sg, "label", None)) \
                        or _mat_label(path, None, getattr(sg, "blockName", None)) or f"signal{i + 1}"
                    vals = _mat_numeric(path, f"{here}.values", sg.values, matrix=True)
                    if vals.ndim == 2:
                        for j in range(vals.shape[1]):
                            add(f"{label}({j + 1})" if vals.shape[1] > 1 else label, vals[:, j])
                    else:
                        add(label, vals)
                return
            for f in fields:
                walk(f"{name}.{f}" if name else f, getattr(value, f))
        elif isinstance(value, np.ndarray) and value.dtype.kind in "fiu" and value.ndim in (1, 2):
            add(name, value.astype(float))
    for key, value in raw.items():
        if not key.startswith("__"):
            walk(key, value)
    return out


def _mat_class(value) -> str:
    """What a loaded MATLAB value is, for a message."""
    import scipy.io

    if isinstance(value, scipy.io.matlab.mat_struct):
        return "a struct"
    if isinstance(value, str):
        return "text"
    if isinstance(value, np.ndarray):
        return {"U": "text", "O": "a cell array or struct array", "c": "complex numbers"}.get(
            value.dtype.kind, f"an array of {value.dtype}")
    return "a number" if isinstance(value, (int, float, np.number)) else type(value).__name__


def _mat_numeric(path, where, value, matrix=False) -> np.ndarray:
    """A real numeric MATLAB value (a scalar counts as one sample) as floats: a vector, or with
    ``matrix`` a samples x width matrix; anything else is refused naming ``where``."""
    arr = value if isinstance(value, np.ndarray) else np.asarray(value) if np.ndim(value) == 0 else None
    if arr is None or arr.dtype.kind not in "fiub":
        raise FileFormatError(path, where, f"must be real numbers, not {_mat_class(value)}")
    arr = np.atleast_1d(arr)
    if arr.ndim > (2 if matrix else 1) and not (arr.ndim == 2 and 1 in arr.shape):
        raise FileFormatError(path, where, f"is a {'x'.join(map(str, arr.shape))} array: only scalar and vector "
                                           "signals are read")
    return arr.astype(float) if matrix else arr.astype(float).ravel()


def _mat_label(path, where, value) -> str | None:
    """A signal label (MATLAB text); None when empty or absent (MATLAB saves ``label = ''`` as an
    empty array). With ``where`` None another type also gives None (an optional field)."""
    if value is None or (isinstance(value, np.ndarray) and value.size == 0):
        return None
    if isinstance(value, str):
        return str(value) or None
    if isinstance(value, np.ndarray) and value.dtype.kind == "U" and value.size == 1:
        return str(value.ravel()[0]) or None
    if where is None:
        return None
    raise FileFormatError(path, where, f"must be text (a MATLAB char array), not {_mat_class(value)}")


def _mat73_vectors(path: str) -> dict:
    try:
        import h5py
    except ImportError:
        raise InputError(f"{path}: a MATLAB v7.3 file needs the 'h5py' package (pip install h5py)") from None
    out = {}
    try:
        with h5py.File(path, "r") as f:
            def visit(name, obj):
                if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fiu" and obj.ndim in (1, 2) \
                        and not name.startswith("#"):
                    out[name.replace("/", ".")] = np.asarray(obj[()], dtype=float).T    # MATLAB is column-major
            f.visititems(visit)
    except OSError as exc:
        raise FileFormatError(path, None, f"is not a readable MATLAB v7.3 (HDF5) file ({exc})") from None
    return out


def _mat_table(path: str):
    vecs = _mat_vectors(path)
    if not vecs:
        raise FileFormatError(path, None, "holds no numeric variables")
    vectors = {k: v.ravel() for k, v in vecs.items() if v.ndim == 1 or 1 in v.shape}
    matrices = {k: v for k, v in vecs.items() if v.ndim == 2 and 1 not in v.shape}
    if not vectors and len(matrices) == 1:                   # one matrix: columns 1..k (rows = samples)
        (name, M), = matrices.items()
        M = M if M.shape[0] >= M.shape[1] else M.T
        return None, M, 1, None
    lengths = {v.size for v in vectors.values() if v.size > 1}
    if len(lengths) != 1:
        raise FileFormatError(path, None, "its vectors differ in length "
                              f"({', '.join(f'{k}: {v.size}' for k, v in vectors.items())})")
    n = lengths.pop()
    names = [k for k, v in vectors.items() if v.size == n]
    return names, np.column_stack([vectors[k] for k in names]), 1, None


def _tdms_table(path: str):
    try:
        from nptdms import TdmsFile
    except ImportError:
        raise InputError(f"{path}: a LabVIEW TDMS file needs the 'npTDMS' package "
                         "(pip install \".[tdms]\" or npTDMS)") from None
    with _captured_logs("nptdms") as logged:
        try:
            tdms = TdmsFile.read(path)
            chans = [(g.name, c) for g in tdms.groups() for c in g.channels() if c.data.dtype.kind in "fiu"]
        except Exception as exc:  # npTDMS raises several types for a bad file
            raise FileFormatError(path, None, f"is not a readable TDMS file ({type(exc).__name__}: "
                                              f"{' '.join(str(exc).split())[:200]})") from None
    if logged:        # a truncated or damaged file npTDMS read anyway: its data would be partial
        raise FileFormatError(path, None, f"is a damaged TDMS file (npTDMS: {' '.join(logged[0].split())[:200]})")
    if not chans:
        raise FileFormatError(path, None, "holds no numeric channels")
    counts = {}
    for _, c in chans:
        counts[c.name] = counts.get(c.name, 0) + 1
    names = [c.name if counts[c.name] == 1 else f"{g}/{c.name}" for g, c in chans]
    lengths = {len(c.data) for _, c in chans}
    if len(lengths) != 1:
        raise FileFormatError(path, None, "its channels differ in length")
    incs = {}
    for name, (_, c) in zip(names, chans):
        inc = c.properties.get("wf_increment")
        if inc is None:
            continue
        if isinstance(inc, (bool, np.bool_)) or not isinstance(inc, (int, float, np.integer, np.floating)) \
                or not (math.isfinite(float(inc)) and float(inc) > 0):
            raise FileFormatError(path, f"{name}.wf_increment", f"must be a positive number of seconds, got "
                                                                f"{str(inc)[:40]!r}")
        incs[float(inc)] = name
    if len(incs) > 1:
        (a, na), (b, nb) = list(incs.items())[:2]
        raise FileFormatError(path, f"{nb}.wf_increment", f"is {b:.9g} s, but {na}'s is {a:.9g} s: the channels "
                                                           "of one record share one rate")
    fs = 1.0 / next(iter(incs)) if incs else None
    return names, np.column_stack([np.asarray(c.data, dtype=float) for _, c in chans]), 1, fs


@contextlib.contextmanager
def _captured_logs(prefix: str):
    """The messages (warning and above) that the loggers ``prefix*`` log inside the block, kept off
    standard error (npTDMS gives its loggers their own console handler)."""
    import logging

    messages: list = []

    class Keep(logging.Handler):
        def emit(self, record):
            messages.append(record.getMessage())

    keep = Keep(logging.WARNING)
    loggers = [lg for n, lg in logging.Logger.manager.loggerDict.items()
               if (n == prefix or n.startswith(prefix + ".")) and isinstance(lg, logging.Logger)]
    saved = [(lg, lg.handlers[:], lg.propagate) for lg in loggers]
    for lg in loggers:
        lg.handlers, lg.propagate = [keep], False
    try:
        yield messages
    finally:
        for lg, handlers, propagate in saved:
            lg.handlers, lg.propagate = handlers, propagate


def load_table(path: str, max_bytes: int):
    """``(names or None, data N x k, first data row, rate or None)`` of a record file of any type."""
    suffix = Path(path).suffix.lower()
    p = Path(path)
    if not p.exists():
        raise FileFormatError(path, None, "does not exist")
    if p.is_dir():
        raise FileFormatError(path, None, "is a directory, not a record")
    if p.stat().st_size > max_bytes:
        raise FileFormatError(path, None, f"is larger than {max_bytes} bytes")
    if suffix == ".mat":
        return _mat_table(path)
    if suffix == ".tdms":
        return _tdms_table(path)
    if suffix not in _TEXT_SUFFIXES:
        raise FileFormatError(path, None, f"has an unsupported record type {suffix!r} "
                                          "(text: .csv .tsv .txt .dat; .mat; .tdms)")
    names, data, first_row = _text_table(path)
    return names, data, first_row, None


