"""The tables inside record files: delimited text (pandas' C parser), ``.mat`` v4-v7.3, ``.tdms``.

Private to :mod:`rths_design.io.records`, which maps, converts and checks what these return.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..exceptions import FileFormatError, InputError

__all__ = ["load_table"]

_TEXT_SUFFIXES = {".csv", ".txt", ".tsv", ".dat", ".asc", ".lvm", ""}


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return text.strip().isascii()


def _text_table(path: str):
    """``(names or None, data N x k, first data row's line number)`` of a delimited text file."""
    import pandas as pd

    with open(path, "rb") as fh:
        head = fh.read(1 << 16)
    if b"\x00" in head:
        raise FileFormatError(path, None, "holds binary data, not text (a .mat or .tdms file needs its suffix)")
    try:
        text = head.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        if len(head) < (1 << 16) or exc.start < len(head) - 4:      # not a character cut at the end
            raise FileFormatError(path, None, f"is not UTF-8 text (byte {exc.start + 1})") from None
        text = head[:exc.start].decode("utf-8-sig")
    lines = text.splitlines()
    if len(head) == (1 << 16) and lines:
        lines = lines[:-1]                                # the last line may be cut
    skip = 0
    while skip < len(lines) and (not lines[skip].strip() or lines[skip].lstrip().startswith("#")):
        skip += 1
    body = [ln for ln in lines[skip:] if ln.strip() and not ln.lstrip().startswith("#")]
    if not body:
        raise FileFormatError(path, None, "is empty (expected rows of numbers, optionally under a header row)")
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
    kw = dict(sep=sep if sep else r"\s+", header=None, skiprows=skip + (1 if header else 0), comment="#",
              skip_blank_lines=True, dtype=np.float64, engine="c", encoding="utf-8-sig")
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
    for chunk_start, chunk in enumerate(pd.read_csv(path, names=list(range(k)), chunksize=1 << 16,
                                                    keep_default_na=False, **kw)):
        for j in range(k):
            col = chunk[j].to_numpy()
            for i, cell in enumerate(col):
                if cell is None or not _is_number(str(cell)) and str(cell).strip() != "":
                    row = chunk_start * (1 << 16) + i + first_row
                    return FileFormatError(path, f"row {row}, {names[j] if names else f'column {j + 1}'}",
                                           f"is not a number: {str(cell).strip()!r}")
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

    def walk(name, value):
        if isinstance(value, scipy.io.matlab.mat_struct):
            fields = value._fieldnames
            if "time" in fields and "signals" in fields:           # Simulink "Structure With Time"
                walk(f"{name}.time" if name else "time", value.time)
                sigs = np.atleast_1d(value.signals)
                for i, sg in enumerate(sigs):
                    label = str(getattr(sg, "label", "") or getattr(sg, "blockName", "") or f"signal{i + 1}")
                    vals = np.asarray(sg.values, dtype=float)
                    if vals.ndim == 2:
                        for j in range(vals.shape[1]):
                            out[f"{label}({j + 1})" if vals.shape[1] > 1 else label] = vals[:, j]
                    else:
                        out[label] = vals
                return
            for f in fields:
                walk(f"{name}.{f}" if name else f, getattr(value, f))
        elif isinstance(value, np.ndarray) and value.dtype.kind in "fiu" and value.ndim in (1, 2):
            out[name] = value.astype(float)
    for key, value in raw.items():
        if not key.startswith("__"):
            walk(key, value)
    return out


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
    try:
        tdms = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises several types for a bad file
        raise FileFormatError(path, None, f"is not a readable TDMS file ({type(exc).__name__}: {exc})") from None
    chans = [(g.name, c) for g in tdms.groups() for c in g.channels() if c.data.dtype.kind in "fiu"]
    if not chans:
        raise FileFormatError(path, None, "holds no numeric channels")
    counts = {}
    for _, c in chans:
        counts[c.name] = counts.get(c.name, 0) + 1
    names = [c.name if counts[c.name] == 1 else f"{g}/{c.name}" for g, c in chans]
    lengths = {len(c.data) for _, c in chans}
    if len(lengths) != 1:
        raise FileFormatError(path, None, "its channels differ in length")
    incs = {c.properties.get("wf_increment") for _, c in chans} - {None}
    fs = 1.0 / float(incs.pop()) if len(incs) == 1 and float(next(iter(incs), 1.0) or 0) > 0 else None
    return names, np.column_stack([np.asarray(c.data, dtype=float) for _, c in chans]), 1, fs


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


