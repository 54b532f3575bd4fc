"""System files: transfer-function plants, physical actuator models, targets.

The formats are those of ``docs/interfaces.md`` section 1 (TOML, or the same
keys in JSON; MATLAB ``.mat`` files with ``num``/``den`` or ``A``/``B``/``C``/``D``).
Reading is strict and validates everything once, here, where it enters:

* top-level keys: ``plant`` or ``actuator`` + ``specimen`` (+ ``nonlinear``),
  optional ``target``, optional strings ``description``, ``source``, ``units``;
* a system table holds exactly one form: ``num`` + ``den``, ``expr``, MIMO
  entries ``G<row><col>`` (``G<row>_<col>`` for indices above 9), or
  ``A``, ``B``, ``C``, ``D``; optional ``inputs`` and ``outputs`` name lists;
* numbers are finite (booleans are not numbers), ``den`` is not zero, and
  every transfer function is proper;
* unknown keys, missing keys and wrong nesting are errors that name the file,
  the dotted key and the reason (:class:`~rths_design.exceptions.FileFormatError`).

Loading returns python-control objects; writing (:mod:`rths_design.io.systems_write`) and
reading back gives the same coefficients, matrices and signal names.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np

from ..delays import as_delays
from ..exceptions import FileFormatError, InputError, ParameterError
from ..plants.actuator import ACTUATOR_KEYS, NONLINEAR_KEYS, SPECIMEN_KEYS, ActuatorModel, NonlinearOptions
from ..plants.effects import EFFECTS, effect_spec
from ..plants.model import Model
from ..polynomial import degree, is_zero, strip
from ._files import read_document
from ._validate import MAX_CHANNELS, Validator, entry_key
from .expression import ExpressionError, parse_delayed
from .matlab import read_mat_document

__all__ = ["SystemFile", "read_system_file", "read_plant_file", "load_system", "parse_system_document",
           "SYSTEM_SUFFIXES"]

#: File types a system can be read from and written to.
SYSTEM_SUFFIXES = (".toml", ".json", ".mat")
_TOP_KEYS = {"plant", "target", "actuator", "specimen", "nonlinear", "effects", "description", "source", "units"}
_TEXT_KEYS = ("description", "source", "units")
_ENTRY = re.compile(r"^G(?:([0-9])([0-9])|([0-9]{1,3})_([0-9]{1,3}))$")


@dataclass(frozen=True)
class SystemFile:
    """Everything a system file holds.

    Attributes
    ----------
    path : str
        Where it was read from.
    plant : control.TransferFunction or control.StateSpace or None
        The ``[plant]`` table.
    target : control.TransferFunction or control.StateSpace or None
        The ``[target]`` loop shape ``Gd``.
    actuator : ActuatorModel or None
        The physical model of ``[actuator]`` + ``[specimen]`` (+ ``[nonlinear]``).
    description, source, units : str or None
        Free text carried along.
    effects : dict
        The ``[effects]`` table (interfaces.md section 1b): effect name -> tuple of its
        parameter values in the order of :data:`rths_design.plants.EFFECTS` (validated there).
    input_delay : tuple of float or None
        The pure delay (s) of each input of ``[plant]`` (its ``input_delay`` key, or an
        ``exp(-tau s)`` factor of its expressions); None without one.

    Examples
    --------
    :func:`read_system_file` (or :func:`parse_system_document`) returns one; a physical model
    (Table 4.1) gives its plant through :attr:`system`, eq. (4.6):

    >>> from rths_design.io import system_document
    >>> from rths_design.plants import TABLE_4_1
    >>> f = parse_system_document(system_document(TABLE_4_1, description="seed Table 4.1"), "table4_1.toml")
    >>> f.plant is None, f.description, f.actuator.k        # k in lb/in
    (True, 'seed Table 4.1', 200.32)
    >>> len(f.system.den[0][0]) - 1                         # eq. (4.6) is of order 4
    4
    """

    path: str
    plant: control.LTI | None = None
    target: control.LTI | None = None
    actuator: ActuatorModel | None = None
    description: str | None = None
    source: str | None = None
    units: str | None = None
    effects: dict | None = None
    input_delay: tuple | None = None

    @property
    def model(self) -> Model:
        """The model every stage uses (:class:`rths_design.plants.Model`): the plant, its input
        delays (``input_delay``, or the physical model's ``[nonlinear] input_delay``), the
        ``[effects]`` and the declared sensor noise (``[effects] sensor_noise``)."""
        effects = dict(self.effects or {})
        noise = effects.pop("sensor_noise", (None,))[0]
        return Model(self.system, self.actuator, effects, noise, self.input_delay)

    @property
    def system(self) -> control.LTI:
        """The plant: ``[plant]``, or eq. (4.6) of the physical model.

        Raises
        ------
        FileFormatError
            The file holds only a ``[target]``.
        """
        if self.plant is not None:
            return self.plant
        if self.actuator is not None:
            return self.actuator.transfer_function()
        raise FileFormatError(self.path, "plant", "is missing (the file holds only a [target])")


def _polynomials(ctx: Validator, table: dict, key: str) -> tuple[np.ndarray, np.ndarray, float]:
    """``(num, den, delay)`` of one SISO entry given as ``num``/``den`` or ``expr``."""
    has_expr = "expr" in table
    has_coeffs = "num" in table or "den" in table
    if has_expr and has_coeffs:
        raise ctx.fail(key, "give either expr or num/den, not both")
    if has_expr:
        text = ctx.text(table["expr"], f"{key}.expr")
        try:
            num, den, tau = parse_delayed(text)
        except ExpressionError as exc:
            raise ctx.fail(f"{key}.expr", str(exc)) from None
        for part, poly in (("numerator", num), ("denominator", den)):
            ctx.polynomial(poly.tolist(), f"{key}.expr ({part})")
    else:
        tau = 0.0
        for part in ("num", "den"):
            if part not in table:
                raise ctx.fail(f"{key}.{part}", "is missing")
        num = strip(ctx.polynomial(table["num"], f"{key}.num"))
        den = strip(ctx.polynomial(table["den"], f"{key}.den"))
        if is_zero(den):
            raise ctx.fail(f"{key}.den", "is identically zero")
    if not is_zero(num) and degree(num) > degree(den):
        raise ctx.fail(key, f"is improper (numerator degree {degree(num)} > denominator degree "
                            f"{degree(den)}); a proper transfer function is needed")
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise ctx.fail(key, "coefficients are not finite")
    return num, den, tau


def _lti(ctx: Validator, value, key: str, default_io: tuple[str, str]):
    """``(system, input delays or None)`` of a ``[plant]`` or ``[target]`` table."""
    table = ctx.table(value, key)
    entries = {}
    for k in table:
        m = _ENTRY.match(k) if isinstance(k, str) else None
        if m:
            r, c = (m.group(1), m.group(2)) if m.group(1) else (m.group(3), m.group(4))
            r, c = int(r), int(c)
            if r < 1 or c < 1:
                raise ctx.fail(f"{key}.{k}", "row and column indices start at 1")
            if max(r, c) > MAX_CHANNELS:
                raise ctx.fail(f"{key}.{k}", f"a system has at most {MAX_CHANNELS} inputs and outputs")
            if (r, c) in entries:
                raise ctx.fail(f"{key}.{k}", "entry given twice")
            entries[(r, c)] = k
    ss_keys = {"A", "B", "C", "D"} & set(table)
    siso_keys = {"num", "den", "expr"} & set(table)
    forms = sum(bool(x) for x in (entries, ss_keys, siso_keys))
    if forms == 0:
        raise ctx.fail(key, "needs num and den, expr, entries G11..., or A, B, C, D")
    if forms > 1:
        raise ctx.fail(key, "mixes several forms (num/den or expr, G<row><col> entries, A/B/C/D)")
    allowed = {"inputs", "outputs", "input_delay"} | set(entries.values()) | ss_keys | siso_keys
    for k in table:
        if k not in allowed:
            raise ctx.fail(f"{key}.{k}", "is not a known key")

    if ss_keys:
        for part in "ABCD":
            if part not in table:
                raise ctx.fail(f"{key}.{part}", "is missing")
        A, B, C, D = ctx.state_space(*(ctx.matrix(table[p], f"{key}.{p}") for p in "ABCD"), prefix=f"{key}.")
        p, m = D.shape
        inputs, outputs = _io_names(ctx, table, key, m, p, default_io)
        G = ctx.system(control.ss(A, B, C, D, inputs=inputs, outputs=outputs), key)
        return G, _delays(ctx, table, key, m, None)

    if entries:
        p = max(r for r, _ in entries)
        m = max(c for _, c in entries)
        nums, dens, taus = [], [], {}
        for r in range(1, p + 1):
            nrow, drow = [], []
            for c in range(1, m + 1):
                if (r, c) not in entries:
                    raise ctx.fail(f"{key}.{entry_key(r - 1, c - 1, p, m)}", "is missing (write num = [0], den = [1] for a zero entry)")
                ek = entries[(r, c)]
                sub = ctx.table(table[ek], f"{key}.{ek}")
                for k in sub:
                    if k not in ("num", "den", "expr"):
                        raise ctx.fail(f"{key}.{ek}.{k}", "is not a known key")
                n_, d_, tau_ = _polynomials(ctx, sub, f"{key}.{ek}")
                nrow.append(n_.tolist())
                drow.append(d_.tolist())
                if tau_:
                    taus[(r, c)] = tau_
            nums.append(nrow)
            dens.append(drow)
        inputs, outputs = _io_names(ctx, table, key, m, p, default_io)
        per_input = None
        if taus:
            per_input = []
            for c in range(1, m + 1):
                col = {taus.get((r, c), 0.0) for r in range(1, p + 1) if np.any(nums[r - 1][c - 1])}
                if len(col) > 1:
                    raise ctx.fail(key, f"the entries of input {c} have different delays exp(-tau s) "
                                        f"({sorted(col)}): a delay belongs to an input (input_delay)")
                per_input.append(col.pop() if col else 0.0)
        G = ctx.system(control.tf(nums, dens, inputs=inputs, outputs=outputs), key)
        return G, _delays(ctx, table, key, m, per_input)

    num, den, tau = _polynomials(ctx, table, key)
    inputs, outputs = _io_names(ctx, table, key, 1, 1, default_io)
    G = ctx.system(control.tf(num, den, inputs=inputs, outputs=outputs), key)
    return G, _delays(ctx, table, key, 1, [tau] if tau else None)


def _delays(ctx: Validator, table: dict, key: str, m: int, from_expr) -> tuple | None:
    """The ``input_delay`` key (one number, or one per input, s), or the expressions' delays."""
    if "input_delay" not in table:
        return None if from_expr is None else tuple(float(x) for x in from_expr)
    if from_expr is not None:
        raise ctx.fail(f"{key}.input_delay", "the expressions hold exp(-tau s) too: state the delay once")
    raw = table["input_delay"]
    vals = ctx.vector(raw, f"{key}.input_delay") if isinstance(raw, list) else \
        np.array([ctx.number(raw, f"{key}.input_delay")])
    try:
        d = as_delays(vals, m)
    except ParameterError as exc:
        raise ctx.fail(f"{key}.input_delay", exc.reason) from None
    return tuple(d.tolist())


def _io_names(ctx, table, key, m, p, default_io):
    names = []
    for part, count, default in (("inputs", m, default_io[0]), ("outputs", p, default_io[1])):
        if part in table:
            v = ctx.names(table[part], f"{key}.{part}")
            if len(v) != count:
                raise ctx.fail(f"{key}.{part}", f"has {len(v)} names but the system has {count}")
        else:
            v = [default] if count == 1 else [f"{default}{i + 1}" for i in range(count)]
        names.append(v)
    return names


def _physical(ctx: Validator, doc: dict) -> ActuatorModel:
    values = {}
    for section in ("actuator", "specimen"):
        if section not in doc:
            raise ctx.fail(section, "is missing (an [actuator] needs a [specimen] and vice versa)")
    for section, keys in (("actuator", ACTUATOR_KEYS), ("specimen", SPECIMEN_KEYS)):
        table = ctx.table(doc[section], section)
        for k in table:
            if k not in keys:
                raise ctx.fail(f"{section}.{k}", f"is not a known key (expected {', '.join(keys)})")
        for k in keys:
            if k not in table:
                raise ctx.fail(f"{section}.{k}", "is missing")
            values[k] = ctx.number(table[k], f"{section}.{k}")
    options = {}
    if "nonlinear" in doc:
        table = ctx.table(doc["nonlinear"], "nonlinear")
        for k, v in table.items():
            if k not in NONLINEAR_KEYS:
                raise ctx.fail(f"nonlinear.{k}", f"is not a known key (expected {', '.join(NONLINEAR_KEYS)})")
            options[k] = ctx.number(v, f"nonlinear.{k}")
    try:
        nonlinear = NonlinearOptions(**options)
    except ParameterError as exc:
        raise ctx.fail(f"nonlinear.{exc.name}", exc.reason) from None
    try:
        model = ActuatorModel(**values, nonlinear=nonlinear)
    except ParameterError as exc:
        section = "specimen" if exc.name in SPECIMEN_KEYS else "actuator"
        raise ctx.fail(f"{section}.{exc.name}", exc.reason) from None
    with np.errstate(all="ignore"):
        G = model.transfer_function()
    ctx.system(G, "actuator")        # eq. (4.6) of these numbers must be computable
    return model


def parse_system_document(doc: dict, path: str = "<document>") -> SystemFile:
    """Validate a parsed TOML/JSON document and build its systems.

    Parameters
    ----------
    doc : dict
        The document, as ``tomllib`` or ``json`` returns it.
    path : str
        Name used in error messages.

    Returns
    -------
    SystemFile

    Raises
    ------
    FileFormatError
        Anything that does not follow docs/interfaces.md section 1.

    Examples
    --------
    >>> f = parse_system_document({"plant": {"expr": "1/(s+1)"}})
    >>> f.plant.num[0][0].tolist(), f.plant.den[0][0].tolist()
    ([1.0], [1.0, 1.0])
    """
    ctx = Validator(str(path))
    if not isinstance(doc, dict):
        raise ctx.fail(None, "must hold a table at the top level")
    for k in doc:
        if k not in _TOP_KEYS:
            raise ctx.fail(k, f"is not a known top-level key (expected one of {', '.join(sorted(_TOP_KEYS))})")
    has_plant = "plant" in doc
    has_physical = any(k in doc for k in ("actuator", "specimen", "nonlinear"))
    if has_plant and has_physical:
        raise ctx.fail(None, "holds both [plant] and a physical [actuator]/[specimen] model; keep one")
    if not has_plant and not has_physical and "target" not in doc:
        raise ctx.fail(None, "holds no [plant], [actuator] + [specimen] or [target] table")
    if "nonlinear" in doc and "actuator" not in doc:
        raise ctx.fail("nonlinear", "needs an [actuator] and [specimen]")
    plant, delay = _lti(ctx, doc["plant"], "plant", ("x_c", "x_m")) if has_plant else (None, None)
    actuator = _physical(ctx, doc) if has_physical else None
    target, target_delay = _lti(ctx, doc["target"], "target", ("u", "y")) if "target" in doc else (None, None)
    if target_delay is not None:
        raise ctx.fail("target", "a target loop shape has no delay")
    texts = {k: ctx.text(doc[k], k) for k in _TEXT_KEYS if k in doc}
    effects = _effects(ctx, doc["effects"], actuator is not None) if "effects" in doc else None
    if delay is not None and not any(delay):
        delay = None
    f = SystemFile(path=str(path), plant=plant, target=target, actuator=actuator, effects=effects,
                   input_delay=delay, **texts)
    if plant is not None or actuator is not None:
        try:                        # the model every stage builds: delays and effects taken together
            f.model
        except ParameterError as exc:   # e.g. delays adding up past rths_design.delays.MAX_DELAY_S
            raise ctx.fail(None if exc.name == "input_delay" else "effects", exc.reason) from None
        except InputError as exc:       # e.g. effects on a MIMO plant
            raise ctx.fail("effects", str(exc)) from None
    return f


def _effects(ctx: Validator, table, physical: bool) -> dict:
    """``[effects]``: ``name = {param = value, ..}`` for effects of the diagnosis library."""
    t = ctx.table(table, "effects")
    out = {}
    for name, params in t.items():
        if name not in EFFECTS:
            raise ctx.fail(f"effects.{name}", f"is not an effect of the library ({', '.join(EFFECTS)})")
        spec = effect_spec(name, physical)
        if spec.physical and not physical:
            raise ctx.fail(f"effects.{name}", "needs a physical model ([actuator], [specimen])")
        p = ctx.table(params, f"effects.{name}")
        if set(p) != set(spec.params):
            raise ctx.fail(f"effects.{name}", f"takes the parameters {', '.join(spec.params)}")
        vals = []
        for k, lo, hi in zip(spec.params, spec.lower, spec.upper):
            x = ctx.number(p[k], f"effects.{name}.{k}")
            if not lo <= x <= hi:
                raise ctx.fail(f"effects.{name}.{k}", f"must be within [{lo:g}, {hi:g}], got {x:g}")
            vals.append(x)
        out[name] = tuple(vals)
    return out


def read_system_file(path) -> SystemFile:
    """Read a system file (``.toml``, ``.json`` or ``.mat``).

    Parameters
    ----------
    path : str or Path
        The file; its suffix (any case) gives the type.

    Returns
    -------
    SystemFile
        Everything the file holds: ``plant``, ``target``, the physical ``actuator`` model,
        the ``[effects]`` and the text keys (what is absent is None).

    Raises
    ------
    FileFormatError
        The file cannot be read, is not of a supported type, or does not follow
        docs/interfaces.md section 1.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "frame.toml")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write('[plant]\\nexpr = "4.52e9/(s^4 + 577 s^3 + 2.68e5 s^2 + 6.28e7 s + 4.93e9)"\\n')
    >>> read_system_file(path).plant.den[0][0].tolist()
    [1.0, 577.0, 268000.0, 62800000.0, 4930000000.0]
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".mat":
        doc = read_mat_document(path)
    elif suffix in (".toml", ".json"):
        doc = read_document(path, suffix)
    else:
        kind = repr(suffix) if suffix else "(none)"
        raise FileFormatError(str(path), None, f"has an unsupported type {kind} (use .toml, .json or .mat)")
    return parse_system_document(doc, str(path))


def read_plant_file(path, purpose: str = "") -> SystemFile:
    """Read a system file that must hold a plant (``[plant]``) or a physical model (``[actuator]``).

    Parameters
    ----------
    path : str or Path
        A ``.toml``, ``.json`` or ``.mat`` system file.
    purpose : str
        What the plant is for, appended to the message (e.g. ``"to design for"``).

    Returns
    -------
    SystemFile

    Raises
    ------
    InputError
        If the file holds only a ``[target]``, or cannot be read.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "target.toml")
    >>> _ = open(path, "w").write('[target]\\nexpr = "60/s"\\n')
    >>> read_plant_file(path, "to design for")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.InputError: ...target.toml: holds no [plant] or [actuator] to design for
    """
    f = read_system_file(path)
    if f.plant is None and f.actuator is None:
        raise InputError(f"{path}: holds no [plant] or [actuator]" + (f" {purpose}" if purpose else ""))
    return f


def load_system(path, which: str = "plant") -> control.LTI:
    """Load the plant (or the target loop shape) of a system file.

    Parameters
    ----------
    path : str or Path
        A ``.toml``, ``.json`` or ``.mat`` system file.
    which : {"plant", "target"}
        ``"plant"`` gives ``[plant]`` or, for a physical model, its eq. (4.6)
        transfer function; ``"target"`` gives ``[target]``.

    Returns
    -------
    control.TransferFunction or control.StateSpace

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "mimo.json")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write('{"plant": {"G11": {"expr": "1/(s+1)"}, "G12": {"expr": "0"}}}')
    >>> G = load_system(path)
    >>> (G.noutputs, G.ninputs), list(G.input_labels)
    ((1, 2), ['x_c1', 'x_c2'])
    """
    f = read_system_file(path)
    if which == "plant":
        held = ([f"an input delay ({', '.join(f'{d:g}' for d in f.input_delay)} s)"] if f.input_delay else []) \
            + ([f"[effects] {', '.join(f.effects)}"] if f.effects else [])
        if f.actuator is not None and f.actuator.nonlinear.input_delay:
            held.append(f"an input delay ({f.actuator.nonlinear.input_delay:g} s, [nonlinear])")
        if held:
            raise InputError(f"{path}: holds {' and '.join(held)}, which a plain transfer function cannot carry: "
                             "load it with read_system_file(path).model")
        return f.system
    if which == "target":
        if f.target is None:
            raise FileFormatError(str(path), "target", "is missing")
        return f.target
    raise InputError(f"which must be 'plant' or 'target', not {which!r}")
