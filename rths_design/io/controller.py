"""Controller files: one discrete-time state-space system at ``fs``.

docs/interfaces.md section 2. Inputs are the desired displacements first and
the measured ones second (``x_d1..x_dn, x_m1..x_mn``; ``x_d, x_m`` for one
actuator), outputs the commands ``x_c1..x_cn``. The feedback sign is inside
the matrices: ``x_c = Kd x_d + Km x_m``. A controller without states has
``A = B = C = []``. ``.json`` is the primary format; ``.mat`` holds the same
names as MATLAB variables.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np

from ..exceptions import FileFormatError, InputError
from ..signals import controller_signal_names
from ._files import atomic_write, json_dumps, read_document
from ._validate import Validator
from .matlab import read_mat_variables

__all__ = ["ControllerFile", "read_controller", "load_controller", "save_controller",
           "CONTROLLER_FORMAT", "CONTROLLER_VERSION"]

CONTROLLER_FORMAT = "rths-design.controller"
CONTROLLER_VERSION = 1
_KEYS = {"format", "version", "kind", "fs", "inputs", "outputs", "A", "B", "C", "D", "design",
         "description"}


@dataclass(frozen=True)
class ControllerFile:
    """A controller as stored: the system and what was recorded about its design.

    Attributes
    ----------
    system : control.StateSpace
        Discrete time, ``dt = 1/fs``, signals named as in the file.
    kind : str
        ``"hinf-loopshaping"``, ``"inverse"``, ``"model-based"``, ``"none"``, ...
    fs : float
        Sample rate (Hz).
    design : dict
        Design figures (``gamma``, ``epsilon_max``, ...), JSON values (empty for a ``.mat``
        file, which does not store them).
    description : str or None
        Free text of the file.

    Examples
    --------
    :func:`read_controller` returns one:

    >>> import control, os, tempfile
    >>> K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    >>> path = os.path.join(tempfile.mkdtemp(), "k.json")
    >>> save_controller(path, K, kind="inverse", fs=1024, design={"gamma": 2.0})
    >>> f = read_controller(path)
    >>> f.kind, f.fs, f.design, f.system.nstates
    ('inverse', 1024.0, {'gamma': 2.0}, 1)
    """

    system: control.StateSpace
    kind: str
    fs: float
    design: dict = field(default_factory=dict)
    description: str | None = None


def _check_finite_json(path, key, value, depth=0):
    if depth > 20:
        raise FileFormatError(path, key, "is nested too deeply")
    if isinstance(value, float) and not math.isfinite(value):
        raise FileFormatError(path, key, "must be finite")
    if isinstance(value, dict):
        for k, v in value.items():
            _check_finite_json(path, f"{key}.{k}", v, depth + 1)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_finite_json(path, f"{key}[{i}]", v, depth + 1)


def _from_document(doc: dict, path: str) -> ControllerFile:
    for k in doc:
        if k not in _KEYS:
            raise FileFormatError(path, k, "is not a known controller key")
    for k in ("format", "version", "kind", "fs", "inputs", "outputs", "A", "B", "C", "D"):
        if k not in doc:
            raise FileFormatError(path, k, "is missing")
    if doc["format"] != CONTROLLER_FORMAT:
        raise FileFormatError(path, "format", f"must be {CONTROLLER_FORMAT!r}, got {doc['format']!r}")
    if doc["version"] != CONTROLLER_VERSION or isinstance(doc["version"], bool):
        raise FileFormatError(path, "version", f"version {doc['version']!r} is not supported (expected 1)")
    if not isinstance(doc["kind"], str) or not doc["kind"]:
        raise FileFormatError(path, "kind", "must be a non-empty string")
    v = Validator(path)
    fs = v.rate(doc["fs"], "fs")
    names = {k: v.names(doc[k], k) for k in ("inputs", "outputs")}
    m, p = len(names["inputs"]), len(names["outputs"])
    if m != 2 * p:
        raise FileFormatError(path, "inputs", f"a controller with {p} outputs takes {2 * p} inputs "
                                              f"(x_d then x_m), got {m}")
    want_in, want_out = controller_signal_names(p)
    for key, want in (("inputs", want_in), ("outputs", want_out)):
        if names[key] != want:
            hint = " (the same names in another order: the columns are swapped)" \
                if sorted(names[key]) == sorted(want) else ""
            raise FileFormatError(path, key, f"are {names[key]}, but a controller takes {want_in} and gives "
                                             f"{want_out} in this order (docs/interfaces.md section 2){hint}")
    A, B, C, D = (v.matrix(doc[k], k) for k in "ABCD")
    if D.shape != (p, m):
        raise FileFormatError(path, "D", f"must be {p}x{m}, got {D.shape[0]}x{D.shape[1]}")
    A, B, C, D = v.state_space(A, B, C, D)
    design = doc.get("design", {})
    if not isinstance(design, dict):
        raise FileFormatError(path, "design", "must be a table/object")
    _check_finite_json(path, "design", design)
    description = doc.get("description")
    if description is not None and not isinstance(description, str):
        raise FileFormatError(path, "description", "must be a string")
    sys = v.system(control.ss(A, B, C, D, 1.0 / float(fs), inputs=names["inputs"], outputs=names["outputs"],
                              name=doc["kind"]), "A")
    return ControllerFile(system=sys, kind=doc["kind"], fs=float(fs), design=design,
                          description=description)


def read_controller(path) -> ControllerFile:
    """Read a controller file (``.json`` or ``.mat``) with its design record.

    Parameters
    ----------
    path : str or Path
        A ``.json`` or ``.mat`` controller file (docs/interfaces.md section 2).

    Returns
    -------
    ControllerFile
        The discrete-time system (``dt = 1/fs``, the file's signal names, ``name`` the kind),
        its kind, rate (Hz), design record and description.

    Raises
    ------
    FileFormatError
        Anything that does not follow docs/interfaces.md section 2.

    Examples
    --------
    >>> import control, os, tempfile
    >>> K = control.ss([], [], [], [[2.0, 0.0, -2.0, 0.0], [0.0, 2.0, 0.0, -2.0]], 1 / 512)
    >>> path = os.path.join(tempfile.mkdtemp(), "k2.json")
    >>> save_controller(path, K, kind="none", fs=512, description="two actuators, gain 2")
    >>> f = read_controller(path)
    >>> list(f.system.input_labels), list(f.system.output_labels)
    (['x_d1', 'x_d2', 'x_m1', 'x_m2'], ['x_c1', 'x_c2'])
    >>> f.system.dt, f.description
    (0.001953125, 'two actuators, gain 2')
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".json":
        doc = read_document(path, ".json")
    elif suffix == ".mat":
        doc = _mat_to_document(path)
    else:
        kind = repr(suffix) if suffix else "(none)"
        raise FileFormatError(str(path), None, f"has an unsupported type {kind} (use .json or .mat)")
    return _from_document(doc, str(path))


def load_controller(path) -> control.StateSpace:
    """Load a controller file as a discrete-time python-control ``StateSpace``.

    The system has ``dt = 1/fs`` and the file's signal names; its ``name`` is
    the controller kind. Use :func:`read_controller` for the design record.

    Parameters
    ----------
    path : str or Path
        A ``.json`` or ``.mat`` controller file.

    Returns
    -------
    control.StateSpace
        Inputs ``[x_d; x_m]``, outputs ``x_c``.

    Raises
    ------
    FileFormatError
        Anything that does not follow docs/interfaces.md section 2.

    Examples
    --------
    >>> import control, os, tempfile
    >>> K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    >>> path = os.path.join(tempfile.mkdtemp(), "k.mat")
    >>> save_controller(path, K, kind="inverse", fs=1024)
    >>> Kf = load_controller(path)
    >>> Kf.name, Kf.dt, Kf.A.tolist()
    ('inverse', 0.0009765625, [[0.5]])
    """
    return read_controller(path).system


def _document(K: control.StateSpace, kind: str, fs: float, design: dict | None, description) -> dict:
    if not isinstance(K, control.StateSpace):
        if isinstance(K, control.TransferFunction):
            raise InputError("give the controller as a StateSpace (convert with control.ss)")
        raise InputError(f"controller must be a control.StateSpace, not {type(K).__name__}")
    if not isinstance(fs, (int, float)) or isinstance(fs, bool) or not math.isfinite(fs) or fs <= 0:
        raise InputError(f"fs must be a positive sample rate in Hz, got {fs!r}")
    if K.dt in (0, None) or K.dt is True or not math.isclose(float(K.dt), 1.0 / fs, rel_tol=1e-9):
        raise InputError(f"controller must be discrete-time with dt = 1/fs = {1.0 / fs:.6g} s (got dt = {K.dt})")
    p, m = K.noutputs, K.ninputs
    if m != 2 * p:
        raise InputError(f"a controller with {p} outputs must take {2 * p} inputs (x_d then x_m), got {m}")
    if not isinstance(kind, str) or not kind:
        raise InputError("kind must be a non-empty string")
    inputs, outputs = controller_signal_names(p)
    doc = {"format": CONTROLLER_FORMAT, "version": CONTROLLER_VERSION, "kind": kind, "fs": float(fs),
           "inputs": inputs, "outputs": outputs}
    for part in "ABCD":
        M = np.asarray(getattr(K, part), dtype=float)
        if not np.all(np.isfinite(M)):
            raise InputError(f"controller matrix {part} is not finite")
        doc[part] = [[float(v) for v in row] for row in M] if (K.nstates or part == "D") else []
    doc["design"] = dict(design or {})
    if description is not None:
        doc["description"] = str(description)
    return doc


def save_controller(path, K: control.StateSpace, *, kind: str, fs: float, design: dict | None = None,
                    description: str | None = None) -> None:
    """Write a controller file; ``.json`` (primary) or ``.mat`` by suffix.

    Parameters
    ----------
    path : str or Path
        Destination, written atomically.
    K : control.StateSpace
        Discrete-time controller with ``dt = 1/fs``, inputs ``[x_d; x_m]``.
    kind : str
        The controller kind recorded in the file.
    fs : float
        Sample rate (Hz).
    design : dict, optional
        Design figures to record (JSON-serializable, finite numbers); a ``.mat`` file does not
        store them (docs/interfaces.md section 2a), nor the description.
    description : str, optional
        Free text kept in the file.

    Returns
    -------
    None

    Raises
    ------
    InputError
        ``K`` is not a discrete ``StateSpace`` at ``dt = 1/fs`` with twice as many inputs as
        outputs, a matrix is not finite, ``kind`` is empty, the design record is not JSON, or
        the suffix is neither ``.json`` nor ``.mat``.

    Examples
    --------
    >>> import control, os, tempfile
    >>> K = control.ss([], [], [], [[1.0, -0.5]], 1 / 1024)
    >>> path = os.path.join(tempfile.mkdtemp(), "k.json")
    >>> save_controller(path, K, kind="none", fs=1024)
    >>> load_controller(path).D.tolist()
    [[1.0, -0.5]]
    """
    doc = _document(K, kind, fs, design, description)
    suffix = Path(path).suffix.lower()
    if suffix == ".json":
        try:
            text = json_dumps(doc)
        except (TypeError, ValueError) as exc:
            raise InputError(f"design record cannot be written as JSON: {exc}") from None
        atomic_write(path, text)
    elif suffix == ".mat":
        _write_mat(path, doc)
    else:
        kind = repr(suffix) if suffix else "(none)"
        raise InputError(f"{path}: unsupported controller type {kind} (use .json or .mat)")


def _write_mat(path, doc):
    import io

    import scipy.io
    out = {k: doc[k] for k in ("format", "kind")}
    out["version"] = float(doc["version"])
    out["fs"] = doc["fs"]
    out["inputs"] = np.array(doc["inputs"], dtype=object)[None, :]
    out["outputs"] = np.array(doc["outputs"], dtype=object)[None, :]
    p, m = len(doc["outputs"]), len(doc["inputs"])
    n = len(doc["A"])
    shapes = {"A": (n, n), "B": (n, m), "C": (p, n), "D": (p, m)}
    for k in "ABCD":
        out[k] = np.array(doc[k], dtype=float).reshape(shapes[k])
    buf = io.BytesIO()
    scipy.io.savemat(buf, out, format="5")
    atomic_write(path, buf.getvalue())


def _mat_to_document(path) -> dict:
    v = read_mat_variables(path)
    doc: dict = {}
    for k in ("format", "kind"):
        if k not in v:
            raise FileFormatError(str(path), k, "is missing")
        arr = np.asarray(v[k])
        doc[k] = str(arr.ravel()[0]) if arr.size else ""
    for k in ("version", "fs"):
        if k not in v:
            raise FileFormatError(str(path), k, "is missing")
        arr = np.asarray(v[k])
        if arr.dtype.kind not in "iuf" or arr.size != 1:
            raise FileFormatError(str(path), k, "must be one number")
        doc[k] = float(arr.ravel()[0])
    doc["version"] = int(doc["version"]) if float(doc["version"]).is_integer() else doc["version"]
    for k in ("inputs", "outputs"):
        if k not in v:
            raise FileFormatError(str(path), k, "is missing")
        doc[k] = [str(np.asarray(x).ravel()[0]) for x in np.asarray(v[k]).ravel()]
    for k in "ABCD":
        if k not in v:
            raise FileFormatError(str(path), k, "is missing")
        arr = np.asarray(v[k])
        if arr.dtype.kind not in "iuf":
            raise FileFormatError(str(path), k, "must be a numeric matrix")
        doc[k] = arr.astype(float).tolist() if arr.size else []
    return doc
