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
from ._validate import Validator, is_name
from .matlab import read_mat_variables

__all__ = ["ControllerFile", "read_controller", "load_controller", "save_controller", "save_simulink",
           "linear_controller", "CONTROLLER_FORMAT", "CONTROLLER_VERSION", "LAB_VARIABLES"]

CONTROLLER_FORMAT = "rths-design.controller"
#: The variables of a lab's own ``.mat`` controller (a Simulink Discrete State-Space block's
#: parameters) and their default names; ``variables=`` maps them to the file's names.
LAB_VARIABLES = {"A": "A", "B": "B", "C": "C", "D": "D", "Ts": "Ts"}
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
    v = Validator(path)
    v.name(doc["kind"], "kind")             # it names the python-control system (no '.')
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


def read_controller(path, variables: dict | None = None) -> ControllerFile:
    """Read a controller file with its design record (docs/interfaces.md sections 2, 2a, 2b).

    Three kinds of file:

    - ``.json``, or ``.mat`` with the same names (this toolbox's controller files);
    - a lab's own ``.mat`` (no ``format`` variable): a discrete state-space as a Simulink
      Discrete State-Space block takes it, the variables ``A, B, C, D, Ts`` (or the names
      ``variables`` maps them to, e.g. ``{"A": "Ak", "Ts": "dt"}``; ``fs`` in Hz may replace
      ``Ts``), the inputs ``[x_d; x_m]`` in that order (checked against ``inputs`` /
      ``outputs`` cell arrays where the file has them), an initial state ``x0`` if any zero;
    - ``.h`` or ``.c``: the C pair of ``rths-design export --c`` (:func:`rths_design.io.read_c`).

    Parameters
    ----------
    path : str or Path
        The file.
    variables : dict, optional
        For a lab's ``.mat``: the file's names of ``A, B, C, D, Ts`` (or ``fs``).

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
    if variables is not None and suffix != ".mat":
        raise InputError(f"{path}: variable names are for a lab's .mat controller, not a {suffix or 'file'} file")
    if suffix == ".json":
        doc = read_document(path, ".json")
    elif suffix == ".mat":
        doc = _mat_to_document(path, variables)
    elif suffix in (".h", ".c"):
        from .ccode import read_c

        return read_c(path)
    else:
        kind = repr(suffix) if suffix else "(none)"
        raise FileFormatError(str(path), None, f"has an unsupported type {kind} (use .json, .mat, or the .h/.c "
                                               "of rths-design export)")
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


def linear_controller(controller, kind: str | None = None) -> tuple:
    """``(K, kind, fs)`` of a discrete linear controller given as a ``control.StateSpace``, a
    :class:`ControllerFile` or a compensator with a ``linear`` face, checked like
    :func:`save_controller` checks it (discrete, ``x_d`` then ``x_m`` in, finite).

    Parameters
    ----------
    controller : control.StateSpace or ControllerFile or rths_design.compensators.Controller
    kind : str, optional
        The kind to record (default: the file's, the compensator's, the system's name, or
        ``"linear"``).

    Returns
    -------
    tuple
        ``(control.StateSpace, str, float)``.

    Raises
    ------
    InputError
        A compensator that exists only as Python code (its ``linear`` is None: adaptive or
        nonlinear), or a system :func:`save_controller` would refuse.

    Examples
    --------
    >>> K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    >>> linear_controller(K)[1:]
    ('linear', 1024.0)
    """
    if isinstance(controller, ControllerFile):
        K, kind, fs = controller.system, kind or controller.kind, controller.fs
    else:
        if isinstance(controller, control.StateSpace):
            K = controller
            name = K.name if isinstance(K.name, str) and not K.name.startswith("sys[") else "linear"
        else:
            K = getattr(controller, "linear", "missing")
            name = getattr(controller, "kind", "linear")
            if K is None:
                what = getattr(controller, "kind", type(controller).__name__)
                raise InputError(f"the {what} compensator adapts or is nonlinear and exists only as Python code: "
                                 "it cannot be exported (export a linear controller, or run it in the simulator)")
            if not isinstance(K, control.StateSpace):
                raise InputError(f"cannot export a {type(controller).__name__}: give a discrete control.StateSpace, "
                                 "a controller file or a linear compensator")
        if K.dt in (0, None) or K.dt is True:
            raise InputError("the controller must be discrete-time (dt = 1/fs)")
        kind, fs = kind or name, 1.0 / float(K.dt)
    _document(K, kind, fs, None, None)                  # the checks of a controller file
    return K, kind, fs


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
    if not is_name(kind):
        raise InputError(f"kind must be a name of 1-200 characters without '.' or control characters (it names "
                         f"the python-control system), got {kind!r}")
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


def _mat_to_document(path, variables=None) -> dict:
    v = read_mat_variables(path)
    if "format" not in v:
        return _lab_mat_document(path, v, variables)
    if variables is not None:
        raise InputError(f"{path}: is an rths-design controller file (it has 'format'); variable names are for "
                         "a lab's own .mat")
    doc: dict = {}
    for k in ("format", "kind"):
        if k not in v:
            raise FileFormatError(str(path), k, "is missing")
        doc[k] = _mat_text(path, k, v[k])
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
        doc[k] = _cellstr(v[k])
    for k in "ABCD":
        if k not in v:
            raise FileFormatError(str(path), k, "is missing")
        arr = np.asarray(v[k])
        if arr.dtype.kind not in "iuf":
            raise FileFormatError(str(path), k, "must be a numeric matrix")
        doc[k] = arr.astype(float).tolist() if arr.size else []
    return doc


def _mat_text(path, name, value) -> str:
    """A MATLAB char array as a string (``''`` gives ``""``); a number, cell or struct is refused."""
    arr = np.asarray(value)
    if arr.dtype.kind != "U" or arr.size > 1:
        raise FileFormatError(str(path), name, f"must be text (a MATLAB char array), not MATLAB class {arr.dtype}")
    return str(arr.ravel()[0]) if arr.size else ""


def _cellstr(value) -> list:
    """A MATLAB cell array of strings as a list (an empty cell is ``""``)."""
    return [str(np.asarray(x).ravel()[0]) if np.asarray(x).size else "" for x in np.asarray(value).ravel()]


def _lab_numeric(path, name, value):
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise FileFormatError(str(path), name, "must be a real numeric matrix")
    if arr.ndim > 2:
        raise FileFormatError(str(path), name, f"must be a matrix, got {arr.ndim} dimensions")
    return np.atleast_2d(arr.astype(float)) if arr.size else np.zeros((0, 0))


def _lab_mat_document(path, v: dict, variables) -> dict:
    """The controller document of a lab's own ``.mat`` (:func:`read_controller`)."""
    names = dict(LAB_VARIABLES)
    for key, name in (variables or {}).items():
        if key not in LAB_VARIABLES and key != "fs":
            raise InputError(f"variables: {key!r} is not one of A, B, C, D, Ts, fs")
        if not isinstance(name, str) or not name:
            raise InputError(f"variables: the name of {key} must be a variable name, got {name!r}")
        if key == "fs":
            names.pop("Ts")
        names[key] = name
    if "Ts" in names and names["Ts"] not in v and "fs" in v and not (variables or {}).get("Ts"):
        names.pop("Ts")
        names["fs"] = "fs"
    missing = [f"{k} (as {n!r})" for k, n in names.items() if n not in v]
    if missing:
        raise FileFormatError(str(path), None, f"is not an rths-design controller file (no 'format') and lacks the "
                                               f"state-space variables {', '.join(missing)}; name them with --vars "
                                               f"(e.g. --vars A=Ak,B=Bk,C=Ck,D=Dk,Ts=Ts)")
    A, B, C, D = (_lab_numeric(path, names[k], v[names[k]]) for k in "ABCD")
    rate_key = "Ts" if "Ts" in names else "fs"
    r = np.asarray(v[names[rate_key]])
    if r.dtype.kind not in "iuf" or r.size != 1 or not np.isfinite(float(r.ravel()[0])) or float(r.ravel()[0]) <= 0:
        raise FileFormatError(str(path), names[rate_key], "must be one positive number "
                                                          f"({'the sample time, s' if rate_key == 'Ts' else 'Hz'})")
    fs = 1.0 / float(r.ravel()[0]) if rate_key == "Ts" else float(r.ravel()[0])
    if D.size == 0:
        raise FileFormatError(str(path), names["D"], "must not be empty")
    p, m = D.shape
    if m != 2 * p:
        hint = ("; an error-feedback controller K(x_d - x_m) is [x_d; x_m] -> x_c with B = [Bk, -Bk] and "
                "D = [Dk, -Dk]" if m == p else "")
        raise FileFormatError(str(path), names["D"], f"is {p}x{m}: a controller takes {2 * p} inputs, x_d then "
                                                     f"x_m, for {p} output(s){hint}")
    if "x0" in v:
        x0 = _lab_numeric(path, "x0", v["x0"])
        if x0.size and np.any(x0 != 0):
            raise FileFormatError(str(path), "x0", "is not zero: the toolbox starts every controller from rest")
    inputs, outputs = controller_signal_names(p)
    doc = {"format": CONTROLLER_FORMAT, "version": CONTROLLER_VERSION, "fs": fs, "inputs": inputs,
           "outputs": outputs, "kind": "imported"}
    for key in ("inputs", "outputs"):
        if key in v:
            doc[key] = _cellstr(v[key])
    if "kind" in v:
        doc["kind"] = _mat_text(path, "kind", v["kind"]) or "imported"
    # every matrix as the file holds it: the shapes are checked as a JSON file's are (an empty A
    # with a full B or C is refused, not read as a static gain)
    doc.update({k: M.tolist() if M.size else [] for k, M in zip("ABCD", (A, B, C, D))})
    return doc


def save_simulink(path, controller, *, form: str = "as-designed") -> dict:
    """Write the variables of a Simulink Discrete State-Space block to a ``.mat`` file.

    ``A, B, C, D`` (the block's matrices), ``Ts`` (its sample time, s), ``x0`` (its initial
    state, zero), and for the reader ``inputs`` and ``outputs`` (the order of the block's input
    vector ``[x_d; x_m]``, e.g. a Mux, and of its output), ``fs``, ``kind`` and ``realization``.
    A lab model sets the block's parameters to these names and loads the file as it is;
    :func:`read_controller` reads it back (a lab ``.mat``: no ``format`` variable).

    **Decision**: the matrices are the controller's own (``form="as-designed"``) unless another
    realization is asked for (:func:`rths_design.synthesis.realize`): Simulink computes in
    double, where every form is exact to rounding, and the file then holds the matrices the
    controller file holds.

    Parameters
    ----------
    path : str or Path
        A ``.mat`` destination (MATLAB v5), written atomically.
    controller : ControllerFile or control.StateSpace or a linear compensator
        A discrete controller ``[x_d; x_m] -> x_c`` (:func:`linear_controller`).
    form : str
        ``"as-designed"``, ``"auto"``, ``"balanced"`` or ``"schur"``.

    Returns
    -------
    dict
        The variables written.

    Raises
    ------
    InputError
        Not a ``.mat`` path, or a controller :func:`save_controller` would refuse.

    Examples
    --------
    >>> import control, os, tempfile
    >>> K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    >>> path = os.path.join(tempfile.mkdtemp(), "k_simulink.mat")
    >>> v = save_simulink(path, K)
    >>> sorted(v)
    ['A', 'B', 'C', 'D', 'Ts', 'fs', 'inputs', 'kind', 'outputs', 'realization', 'x0']
    >>> f = read_controller(path)
    >>> f.fs, f.system.A.tolist(), f.kind
    (1024.0, [[0.5]], 'linear')
    """
    import io

    import scipy.io

    from ..synthesis.realization import realize  # here: reading files does not load the synthesis

    if Path(path).suffix.lower() != ".mat":
        raise InputError(f"{path}: a Simulink parameter file must be a .mat file")
    K, kind, fs = linear_controller(controller)
    doc = _document(K, kind, fs, None, None)
    real = realize(K, form)
    S = real.system
    n, p, m = S.nstates, S.noutputs, S.ninputs
    out = {"A": np.asarray(S.A, float).reshape(n, n), "B": np.asarray(S.B, float).reshape(n, m),
           "C": np.asarray(S.C, float).reshape(p, n), "D": np.asarray(S.D, float).reshape(p, m),
           "Ts": 1.0 / doc["fs"], "x0": np.zeros((n, 1)), "fs": doc["fs"], "kind": kind,
           "inputs": np.array(doc["inputs"], dtype=object)[None, :],
           "outputs": np.array(doc["outputs"], dtype=object)[None, :], "realization": real.form}
    buf = io.BytesIO()
    scipy.io.savemat(buf, out, format="5")
    atomic_write(path, buf.getvalue())
    return out
