"""Writing system files (docs/interfaces.md section 1): plants, physical models, targets, effects.

The type follows the suffix (``.toml``, ``.json``, ``.mat``); every file is written atomically
and reads back (:func:`rths_design.io.read_system_file`) to the same coefficients, matrices,
signal names and ``[effects]``.
"""

from __future__ import annotations

import re
from pathlib import Path

import control
import numpy as np

from ..delays import as_delays
from ..exceptions import InputError
from ..plants.actuator import ACTUATOR_KEYS, NONLINEAR_KEYS, SPECIMEN_KEYS, ActuatorModel, NonlinearOptions
from ..plants.effects import EFFECTS, effect_spec
from ..polynomial import strip
from . import _toml
from ._files import atomic_write, json_dumps
from ._validate import entry_key
from .matlab import write_mat_document
from .systems import _TEXT_KEYS

__all__ = ["system_document", "save_system"]


def _default_names(names, default) -> bool:
    n = len(names)
    return list(names) == ([default] if n == 1 else [f"{default}{i + 1}" for i in range(n)])


#: python-control's names for unnamed signals (``u[0]``, ``y[1]``): written as the file's defaults.
_GENERIC = re.compile(r"^[uy]\[\d+\]$")


def _signal_names(names, default) -> list:
    names = list(names)
    if names and all(_GENERIC.match(x) for x in names):
        return [default] if len(names) == 1 else [f"{default}{i + 1}" for i in range(len(names))]
    return names


def _lti_table(sys: control.LTI, default_io: tuple[str, str]) -> dict:
    if not isinstance(sys, (control.TransferFunction, control.StateSpace)):
        raise InputError(f"cannot write a {type(sys).__name__}; give a TransferFunction or StateSpace")
    if sys.dt not in (0, None):
        raise InputError("only continuous-time systems go in system files (controllers: save_controller)")
    table: dict = {}
    inputs, outputs = _signal_names(sys.input_labels, default_io[0]), _signal_names(sys.output_labels, default_io[1])
    if not _default_names(inputs, default_io[0]):
        table["inputs"] = inputs
    if not _default_names(outputs, default_io[1]):
        table["outputs"] = outputs
    if isinstance(sys, control.StateSpace):
        for part in "ABCD":
            M = np.asarray(getattr(sys, part), dtype=float)
            table[part] = [[float(v) for v in row] for row in M] if M.size else []
        return table
    if sys.ninputs == 1 and sys.noutputs == 1:
        table["num"] = [float(v) for v in strip(sys.num[0][0])]
        table["den"] = [float(v) for v in strip(sys.den[0][0])]
        return table
    table.setdefault("inputs", inputs)
    table.setdefault("outputs", outputs)
    for r in range(sys.noutputs):
        for c in range(sys.ninputs):
            table[entry_key(r, c, sys.noutputs, sys.ninputs)] = {"num": [float(v) for v in strip(sys.num[r][c])],
                           "den": [float(v) for v in strip(sys.den[r][c])]}
    return table


def _effects_table(effects: dict, physical: bool) -> dict:
    """``{name: parameters}`` (tuples in the registry's order, or dicts) as the ``[effects]`` table."""
    table = {}
    for name, params in effects.items():
        if name not in EFFECTS:
            raise InputError(f"effects: {name!r} is not an effect of the library ({', '.join(EFFECTS)})")
        spec = effect_spec(name, physical)
        if isinstance(params, dict):
            if set(params) != set(spec.params):
                raise InputError(f"effects: {name} takes the parameters {', '.join(spec.params)}")
            values = [params[k] for k in spec.params]
        else:
            values = list(np.atleast_1d(np.asarray(params, dtype=float)))
            if len(values) != len(spec.params):
                raise InputError(f"effects: {name} takes {len(spec.params)} parameter(s) {spec.params}")
        table[name] = {k: float(v) for k, v in zip(spec.params, values)}
    return table


def system_document(plant=None, *, target=None, description=None, source=None, units=None,
                    effects: dict | None = None, input_delay=None) -> dict:
    """The document (dict) that :func:`save_system` writes; see it for parameters.

    Parameters
    ----------
    plant : control.TransferFunction, control.StateSpace or ActuatorModel, optional
        The plant (a ``[plant]`` table), or a physical model (``[actuator]``, ``[specimen]``
        and the ``[nonlinear]`` options that differ from the defaults).
    target : control.TransferFunction or control.StateSpace, optional
        The ``[target]`` loop shape ``Gd``.
    description, source, units : str, optional
        Free text.
    effects : dict, optional
        Effect name -> parameters (tuple in the registry's order, or dict), the ``[effects]``
        table.

    Returns
    -------
    dict
        The TOML/JSON document: coefficients and matrices as lists of floats; signal names
        only where they differ from the file defaults (``x_c``, ``x_m`` for a plant, ``u``,
        ``y`` for a target); python-control's generic names (``u[0]``, ``y[0]`` of a plain
        ``control.tf``) mean "unnamed" and are written as those defaults.
        :func:`parse_system_document` reads it back.

    Raises
    ------
    InputError
        Nothing to write, a discrete-time system, an unknown effect or wrong parameters,
        a text that is not a string.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9], inputs="x_c", outputs="x_m")
    >>> doc = system_document(G, description="seed eq. (6.17)", effects={"time_delay": (0.004,)})
    >>> doc["plant"]
    {'num': [4520000000.0], 'den': [1.0, 577.0, 268000.0, 62800000.0, 4930000000.0]}
    >>> doc["description"], doc["effects"]
    ('seed eq. (6.17)', {'time_delay': {'tau_s': 0.004}})
    >>> from rths_design.plants import TABLE_4_1
    >>> doc = system_document(TABLE_4_1)
    >>> sorted(doc), doc["specimen"]
    (['actuator', 'specimen'], {'m': 0.06, 'c': 17.45, 'k': 200.32})
    """
    doc: dict = {}
    for k, v in (("description", description), ("source", source), ("units", units)):
        if v is not None:
            if not isinstance(v, str):
                raise InputError(f"{k} must be a string")
            doc[k] = v
    if isinstance(plant, ActuatorModel):
        doc["actuator"] = {k: getattr(plant, k) for k in ACTUATOR_KEYS}
        doc["specimen"] = {k: getattr(plant, k) for k in SPECIMEN_KEYS}
        opts = plant.nonlinear
        nl = {k: getattr(opts, k) for k in NONLINEAR_KEYS
              if getattr(opts, k) is not None and getattr(opts, k) != getattr(NonlinearOptions(), k)}
        if nl:
            doc["nonlinear"] = nl
    elif plant is not None:
        doc["plant"] = _lti_table(plant, ("x_c", "x_m"))
        d = [float(x) for x in as_delays(input_delay, plant.ninputs)]
        if any(d):
            doc["plant"]["input_delay"] = d[0] if len(d) == 1 else d
    if input_delay is not None and np.any(input_delay) and isinstance(plant, ActuatorModel):
        raise InputError("a physical model states its delay as [nonlinear] input_delay")
    if target is not None:
        doc["target"] = _lti_table(target, ("u", "y"))
    if "plant" not in doc and "actuator" not in doc and "target" not in doc:
        raise InputError("nothing to write: give a plant, an ActuatorModel or a target")
    if effects:
        doc["effects"] = _effects_table(effects, isinstance(plant, ActuatorModel))
    return doc


def save_system(path, plant=None, *, target=None, description=None, source=None, units=None,
                effects: dict | None = None, input_delay=None, header: str | None = None) -> None:
    """Write a system file; the type follows the suffix (``.toml``, ``.json``, ``.mat``).

    Parameters
    ----------
    path : str or Path
        Destination; written atomically (temporary file, then rename).
    plant : control.TransferFunction, control.StateSpace or ActuatorModel, optional
        The plant, or a physical actuator model.
    target : control.TransferFunction or control.StateSpace, optional
        A target loop shape ``Gd``.
    description, source, units : str, optional
        Free text kept in the file (not in ``.mat`` files).
    effects : dict, optional
        The ``[effects]`` table (docs/interfaces.md section 1b): effect name -> parameters, as a
        tuple in the registry's order (:data:`rths_design.plants.EFFECTS`) or a dict. A ``.mat``
        file cannot hold them (refused).
    input_delay : float or sequence, optional
        The pure delay (s) of each input of a transfer-function plant (``[plant]
        input_delay``; MATLAB's ``InputDelay`` in a ``.mat`` file).
    header : str, optional
        First comment line of a ``.toml`` file (default "written by rths-design").

    Returns
    -------
    None

    Examples
    --------
    >>> import control, tempfile, os
    >>> from rths_design.io import load_system
    >>> d = tempfile.mkdtemp()
    >>> G = control.tf([2.59e9], [1, 6.12e2, 2.82e5, 4.59e7, 2.60e9])
    >>> save_system(os.path.join(d, "g.toml"), G)
    >>> load_system(os.path.join(d, "g.toml")).den[0][0].tolist() == G.den[0][0].tolist()
    True
    """
    suffix = Path(path).suffix.lower()
    doc = system_document(plant, target=target, description=description, source=source, units=units,
                          effects=effects, input_delay=input_delay)
    if suffix == ".mat" and "effects" in doc:
        raise InputError(f"{path}: a .mat file cannot hold the model's [effects]; write .toml or .json")
    if suffix == ".toml":
        text = "\n".join(f"{k}: {doc[k]}" for k in _TEXT_KEYS if k in doc and "\n" not in doc[k]) or None
        first = header or "written by rths-design"
        atomic_write(path, _toml.dumps(doc, header=first + ("\n" + text if text else "")))
    elif suffix == ".json":
        atomic_write(path, json_dumps(doc))
    elif suffix == ".mat":
        write_mat_document(path, doc)
    else:
        kind = repr(suffix) if suffix else "(none)"
        raise InputError(f"{path}: unsupported type {kind} (use .toml, .json or .mat)")
