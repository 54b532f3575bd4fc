"""MATLAB ``.mat`` files (v4-v7; not the HDF5-based v7.3).

A system is read from the variables ``num`` and ``den`` (numeric row vectors
for SISO; cell arrays of size outputs x inputs for MIMO, as MATLAB's
``[num, den] = tfdata(G)`` gives them) or ``A``, ``B``, ``C``, ``D``
(``[A, B, C, D] = ssdata(G)``). Other variables in the file are ignored, so a
saved workspace can be read, but holding both forms is an error. MATLAB
``tf``/``ss`` objects themselves cannot be read outside MATLAB: save their
data as above. The file is converted into the same document that a TOML file
gives and validated by the same code, so the rules of docs/interfaces.md
apply unchanged.
"""

from __future__ import annotations

import io

import numpy as np
import scipy.io

from ..exceptions import FileFormatError, InputError
from ._files import atomic_write, read_bytes
from ._validate import entry_key

__all__ = ["read_mat_document", "write_mat_document", "read_mat_variables"]


def read_mat_variables(path) -> dict:
    """All variables of a ``.mat`` file (header entries dropped).

    Parameters
    ----------
    path : str or Path
        A MATLAB v4-v7 file (not v7.3, which is HDF5).

    Returns
    -------
    dict
        Variable name -> array as ``scipy.io.loadmat`` gives it (not squeezed: a row vector
        is ``1 x n``, a cell array an object array).

    Raises
    ------
    FileFormatError
        The file cannot be read, is a v7.3 (HDF5) file, or is not a MATLAB file.

    Examples
    --------
    >>> import os, tempfile, scipy.io
    >>> path = os.path.join(tempfile.mkdtemp(), "ws.mat")
    >>> scipy.io.savemat(path, {"num": [4.52e9], "den": [1, 577, 2.68e5, 6.28e7, 4.93e9], "fs": 1024.0})
    >>> v = read_mat_variables(path)
    >>> sorted(v), v["den"].shape
    (['den', 'fs', 'num'], (1, 5))
    """
    data = read_bytes(path)
    if data[:128].find(b"MATLAB 7.3") >= 0 or data[:8] == b"\x89HDF\r\n\x1a\n":
        raise FileFormatError(str(path), None,
                              "is a MATLAB v7.3 (HDF5) file; save it with save(..., '-v7')")
    try:
        raw = scipy.io.loadmat(io.BytesIO(data), squeeze_me=False, struct_as_record=True,
                               mat_dtype=False, chars_as_strings=True)
    except NotImplementedError as exc:
        raise FileFormatError(str(path), None, f"cannot be read: {exc}") from None
    except Exception as exc:  # scipy raises several types (ValueError, TypeError, MatReadError...)
        raise FileFormatError(str(path), None, f"is not a readable MATLAB file ({type(exc).__name__}: {exc})") from None
    return {k: v for k, v in raw.items() if not k.startswith("__")}


def _numeric(path, name, value, *, matrix=False):
    if isinstance(value, scipy.io.matlab.MatlabOpaque) or getattr(value, "dtype", None) is None:
        raise FileFormatError(str(path), name, "is not a numeric array (MATLAB objects cannot be read)")
    arr = np.asarray(value)
    if arr.dtype.kind == "c":
        raise FileFormatError(str(path), name, "has complex values")
    if arr.dtype.kind not in "iufb":
        raise FileFormatError(str(path), name, f"is not numeric (MATLAB class {arr.dtype})")
    arr = arr.astype(float)
    if matrix:
        if arr.ndim != 2:
            raise FileFormatError(str(path), name, f"must be a 2-D matrix, got {arr.ndim} dimensions")
        return [[float(v) for v in row] for row in arr] if arr.size else []
    if arr.ndim > 2 or (arr.ndim == 2 and min(arr.shape) > 1):
        raise FileFormatError(str(path), name, f"must be a vector, got shape {arr.shape}")
    return [float(v) for v in arr.ravel()]


def read_mat_document(path) -> dict:
    """Turn the variables of a ``.mat`` file into a system document (see module doc).

    Parameters
    ----------
    path : str or Path
        A ``.mat`` file holding ``num`` and ``den`` (row vectors, or cell arrays for MIMO)
        or ``A``, ``B``, ``C``, ``D``; other variables are ignored.

    Returns
    -------
    dict
        ``{"plant": {...}}`` with the keys of a TOML system file (``num``/``den``,
        ``G<row><col>`` entries or ``A``..``D``) as lists of floats, for
        :func:`~rths_design.io.parse_system_document` to validate.

    Raises
    ------
    FileFormatError
        Both forms or neither, a missing variable, a non-numeric, complex or wrongly
        shaped one, or num and den cell arrays of different sizes.

    Examples
    --------
    >>> import os, tempfile, scipy.io
    >>> path = os.path.join(tempfile.mkdtemp(), "ws.mat")
    >>> scipy.io.savemat(path, {"A": [[-1.0]], "B": [[1.0]], "C": [[2.0]], "D": [[0.0]], "fs": 1024.0})
    >>> read_mat_document(path)
    {'plant': {'A': [[-1.0]], 'B': [[1.0]], 'C': [[2.0]], 'D': [[0.0]]}}
    """
    v = read_mat_variables(path)
    doc = _read_plant_variables(path, v)
    delay = _mat_delays(path, v)
    if delay is not None:
        doc["plant"]["input_delay"] = delay
    return doc


def _mat_delays(path, v: dict):
    """MATLAB's ``InputDelay`` (one per input) or ``IODelay`` (per entry, equal down each column)
    as the plant's ``input_delay``; an ``OutputDelay`` is refused (not an input delay)."""
    if "OutputDelay" in v and any(_numeric(path, "OutputDelay", v["OutputDelay"])):
        raise FileFormatError(str(path), "OutputDelay", "output delays are not supported (move them to the inputs)")
    if "InputDelay" in v and "IODelay" in v:
        raise FileFormatError(str(path), None, "holds both InputDelay and IODelay; keep one")
    if "InputDelay" in v:
        d = _numeric(path, "InputDelay", v["InputDelay"])
        return d if any(d) else None
    if "IODelay" in v:
        M = np.atleast_2d(np.asarray(_numeric(path, "IODelay", v["IODelay"], matrix=True) or [[0.0]], dtype=float))
        if not np.all(M == M[:1, :]):
            raise FileFormatError(str(path), "IODelay", "the delays of an input differ between outputs: "
                                                        "only input delays are supported")
        d = [float(x) for x in M[0]]
        return d if any(d) else None
    return None


def _read_plant_variables(path, v: dict) -> dict:
    tf_form = "num" in v or "den" in v
    ss_form = any(k in v for k in "ABCD")
    if tf_form and ss_form:
        raise FileFormatError(str(path), None, "holds both num/den and A/B/C/D; keep one")
    if ss_form:
        plant = {}
        for k in "ABCD":
            if k not in v:
                raise FileFormatError(str(path), k, "is missing")
            plant[k] = _numeric(path, k, v[k], matrix=True)
        return {"plant": plant}
    if not tf_form:
        raise FileFormatError(str(path), None,
                              "holds no num/den or A/B/C/D variables (in MATLAB: [num,den] = tfdata(G); "
                              "save(file, 'num', 'den'))")
    for k in ("num", "den"):
        if k not in v:
            raise FileFormatError(str(path), k, "is missing")
    num, den = v["num"], v["den"]
    if num.dtype == object or den.dtype == object:
        if not (num.dtype == object and den.dtype == object) or num.shape != den.shape or num.ndim != 2:
            raise FileFormatError(str(path), "num", "num and den must be cell arrays of the same size")
        p, m = num.shape
        if p == 1 and m == 1:
            return {"plant": {"num": _numeric(path, "num{1,1}", num[0, 0]),
                              "den": _numeric(path, "den{1,1}", den[0, 0])}}
        plant: dict = {}
        for r in range(p):
            for c in range(m):
                plant[entry_key(r, c, p, m)] = {"num": _numeric(path, f"num{{{r + 1},{c + 1}}}", num[r, c]),
                              "den": _numeric(path, f"den{{{r + 1},{c + 1}}}", den[r, c])}
        return {"plant": plant}
    return {"plant": {"num": _numeric(path, "num", num), "den": _numeric(path, "den", den)}}


def write_mat_document(path, doc: dict) -> None:
    """Write the ``[plant]`` of a system document as MATLAB variables.

    Only the plant is written: a ``[target]``, the text keys and the signal names of the
    document are not stored in ``.mat`` files (docs/interfaces.md section 1a).

    Parameters
    ----------
    path : str or Path
        Destination, written atomically (MATLAB v5 format, uncompressed).
    doc : dict
        A system document as :func:`~rths_design.io.system_document` builds it.

    Returns
    -------
    None

    Raises
    ------
    InputError
        The document holds no ``[plant]`` (e.g. a physical ``[actuator]`` model or only a
        ``[target]``).

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "g.mat")
    >>> write_mat_document(path, {"plant": {"num": [4.52e9], "den": [1.0, 577.0, 2.68e5, 6.28e7, 4.93e9]}})
    >>> read_mat_document(path)["plant"]["den"]
    [1.0, 577.0, 268000.0, 62800000.0, 4930000000.0]
    """
    plant = doc.get("plant")
    if plant is None:
        raise InputError(f"{path}: only a [plant] can be written to a .mat file")
    out: dict = {}
    if "input_delay" in plant:
        d = plant["input_delay"]
        out["InputDelay"] = np.atleast_1d(np.asarray(d, dtype=float))[:, None]
    if "A" in plant:
        for k in "ABCD":
            out[k] = np.array(plant[k], dtype=float).reshape(
                np.array(plant[k]).shape if plant[k] else (0, 0))
    elif "num" in plant:
        out["num"] = np.array(plant["num"], dtype=float)[None, :]
        out["den"] = np.array(plant["den"], dtype=float)[None, :]
    else:
        p, m = len(plant["outputs"]), len(plant["inputs"])
        num = np.empty((p, m), dtype=object)
        den = np.empty((p, m), dtype=object)
        for r in range(p):
            for c in range(m):
                e = plant[entry_key(r, c, p, m)]
                num[r, c] = np.array(e["num"], dtype=float)[None, :]
                den[r, c] = np.array(e["den"], dtype=float)[None, :]
        out["num"], out["den"] = num, den
    buf = io.BytesIO()
    scipy.io.savemat(buf, out, format="5", do_compression=False)
    atomic_write(path, buf.getvalue())
