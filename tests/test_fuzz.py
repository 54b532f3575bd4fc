"""Fuzz suite of every input the toolbox reads (project issue 21, item 4).

Categories, each fuzzed with hypothesis under the deterministic ``rths`` profile of
``tests/conftest.py`` (fixed seed, no example database):

1. system files (TOML, JSON): ``[plant]`` as num/den, zeros/poles/gain, expr, A/B/C/D, MIMO
   ``G11``/``G10_2`` entries, ``[actuator]``/``[specimen]``/``[nonlinear]``, ``[effects]``,
   ``input_delay``; read by ``rths_design.io.read_system_file`` and by ``rths-design info``;
2. expressions in s (``rths_design.io.expression.parse_delayed``), checked against a reference
   value at a test point when they parse;
3. records (CSV/TSV/whitespace text: separators, headers, duplicate columns, short and all-zero
   records, broken time stamps, cells that are no number, 100 KiB header and comment lines)
   read by ``rths_design.io.read_record``, and a few diagnoses; Simulink "Structure With Time"
   ``.mat`` files (scipy.io.savemat: odd field types and shapes) and LabVIEW ``.tdms`` files
   (nptdms.TdmsWriter: odd ``wf_increment``, channel types and lengths, damaged bytes; npTDMS
   must print nothing);
4. controller files: a valid ``rths-design design`` output, mutated, read by
   ``rths_design.io.read_controller`` and by ``rths-design simulate``; ``.mat`` controllers
   (ours and a lab's: odd shapes, MATLAB classes, numbers, kinds; every numeric matrix must be
   read as the file holds it); the C pair of ``rths-design export`` with brace, comma, comment,
   number and define edits, read by ``rths_design.io.read_c`` and, when it reads, compared with
   the matrices the C compiler builds from the same files;
5. partition and uncertainty files (``read_partition``, ``read_uncertainty``);
6. command-line arguments of ``rths_design.cli.main.main`` (option values such as 1e308, -0,
   nan, huge integers, non-ASCII digits, odd output paths, record maps with a key given twice).

Every case must end in a correct load (finite numbers, the values that were written) or a
project error (``InputError`` and its subclasses; ``NumericalError`` for numerical failures),
never another exception, and within ``TIME_LIMIT`` seconds. Through the command line: exit 0,
1 with "numerical failure", or 2 with exactly one stderr line; never "internal error" or
"Traceback". Non-ASCII digits ("٣", "１") must never be read as numbers.

The default part is quick. ``test_limit_probes`` runs one case per category at a limit (degree
10,000 plant, 20,000-character expression, ...) in subprocesses with a memory cap, started in
the background when the module starts. ``test_campaign`` (``-m slow``) runs ``FUZZ_CASES``
(default 10^5) cases across the categories, counts the outcomes and distinct failures, writes
them to a JSON file (``FUZZ_REPORT``, else a tmp path) and prints them.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
import tomllib
import traceback
import unicodedata
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np
import pytest
from cli_in_process import run_main
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from test_ccode import CC, compiled_matrices

from rths_design.cli.main import main
from rths_design.exceptions import InputError, NumericalError
from rths_design.io import (
    MAX_SWEEP_POINTS,
    MIN_ROWS,
    RecordMap,
    read_c,
    read_controller,
    read_partition,
    read_record,
    read_system_file,
    read_uncertainty,
)
from rths_design.io.expression import parse_delayed
from rths_design.plants.actuator import ACTUATOR_KEYS, NONLINEAR_KEYS, SPECIMEN_KEYS
from rths_design.plants.effects import EFFECTS, effect_spec
from rths_design.signals import controller_signal_names

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
SPRING = EXAMPLES / "spring_eq6_14.toml"
ACTUATOR = EXAMPLES / "actuator_table4_1.toml"
PARTITION = EXAMPLES / "partition_table7_1.toml"
TIME_LIMIT = 10.0          # seconds per case
HEALTH = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.large_base_example,
          HealthCheck.filter_too_much]


# -- running one case ----------------------------------------------------------------------------

class Hang(BaseException):
    """Raised by the alarm of :func:`time_limit` (a BaseException: ``except Exception`` lets it by)."""


@contextlib.contextmanager
def time_limit(seconds: float):
    """Interrupt Python code running longer than ``seconds`` (a C call finishes first)."""
    def alarm(signum, frame):
        raise Hang(f"longer than {seconds:g} s")
    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@dataclass
class Outcome:
    kind: str               # ok, input, numerical, internal, hang, wrong
    detail: str = ""
    where: str = ""
    elapsed: float = 0.0
    value: object = None

    @property
    def bad(self) -> bool:
        return self.kind in ("internal", "hang", "wrong")

    def key(self) -> str:
        """A fingerprint of the failure: kind, where, message with numbers and paths blanked."""
        msg = re.sub(r"/tmp/\S*|'[^']*'|\"[^\"]*\"", "<x>", self.detail)
        msg = re.sub(r"\d[\d.e+\-]*", "N", msg)[:120]
        return f"{self.kind} | {self.where} | {msg}"


def _where(exc: BaseException) -> str:
    """The deepest frame of the project (else the deepest frame) of the exception's traceback."""
    frames = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in frames if "rths_design" in f.filename and "tests" not in f.filename]
    f = (ours or frames or [None])[-1]
    if f is None:
        return "?"
    name = f.filename.split("rths_design/")[-1] if "rths_design/" in f.filename else Path(f.filename).name
    return f"{name}:{f.lineno} {f.name}"


def run_case(fn, check=None) -> Outcome:
    """Run ``fn()`` (then ``check(value)``, which returns a problem or None) and classify it."""
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            with time_limit(TIME_LIMIT + 0.5):
                value = fn()
                problem = check(value) if check is not None else None
        out = Outcome("wrong", problem, "check") if problem else Outcome("ok", value=value)
    except Hang as exc:
        out = Outcome("hang", str(exc), _where(exc))
    except InputError as exc:
        out = Outcome("input", f"{type(exc).__name__}: {exc}")
    except NumericalError as exc:
        out = Outcome("numerical", f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # noqa: BLE001 - the point of the suite
        out = Outcome("internal", f"{type(exc).__name__}: {' '.join(str(exc).split())[:300]}", _where(exc))
    out.elapsed = time.perf_counter() - t0
    if out.elapsed > TIME_LIMIT and out.kind != "hang":
        out = Outcome("hang", f"took {out.elapsed:.1f} s (then {out.kind}: {out.detail[:100]})", out.where,
                      out.elapsed)
    return out


def run_cli(argv: list[str], workdir: Path, numeric=()) -> Outcome:
    """``main(argv)`` in ``workdir``; exit status and stderr checked against the CLI contract."""
    o = run_case(lambda: run_main(argv, workdir))
    if o.kind != "ok":
        return o
    rc, _, text = o.value
    lines = text.splitlines()
    first = lines[0][:300] if lines else ""
    if "Traceback" in text:
        return Outcome("internal", f"Traceback in stderr: {text[-300:]}", "cli", o.elapsed)
    if "internal error" in text:
        return Outcome("internal", first.split("internal error: ", 1)[-1], f"cli {argv[0]}", o.elapsed)
    if rc == 0:
        bad = [v for v in numeric if has_foreign_digit(v)]
        if bad:
            return Outcome("wrong", f"exit 0 with the non-ASCII number {bad[0]!r}", f"cli {argv[0]}", o.elapsed)
        for name, value in _map_arguments(argv):
            keys = [item.partition("=")[0].strip() for item in value.split(",") if item.strip()]
            if len(set(keys)) != len(keys) or has_foreign_digit(value):
                return Outcome("wrong", f"exit 0 with {name} {value!r} (a key given twice or a non-ASCII "
                                        "number)", f"cli {argv[0]}", o.elapsed)
        return Outcome("ok", elapsed=o.elapsed, value=rc)
    if rc == 1 and "numerical failure" in text and len(lines) == 1:
        return Outcome("numerical", first, elapsed=o.elapsed, value=rc)
    if rc == 2 and len(lines) == 1:
        return Outcome("input", first, elapsed=o.elapsed, value=rc)
    return Outcome("wrong", f"exit {rc} with {len(lines)} stderr line(s): {text[:200]!r}", f"cli {argv[0]}",
                   o.elapsed)


def _map_arguments(argv):
    """``(option, value)`` of the record-map options (``--columns``, ``--units``, ``--scale``) in
    ``argv``, in both spellings; each must refuse a repeated key and a non-ASCII number."""
    out = []
    for i, a in enumerate(argv):
        for name in ("--columns", "--units", "--scale"):
            if a == name and i + 1 < len(argv):
                out.append((name, argv[i + 1]))
            elif a.startswith(name + "="):
                out.append((name, a.split("=", 1)[1]))
    return out


def assert_fine(o: Outcome, case) -> None:
    """The assertion of the default suite: a load, a project error, in time."""
    assert not o.bad, f"{o.kind} ({o.where}) after {o.elapsed:.2f} s: {o.detail}\ncase: {str(case)[:2000]}"


def has_foreign_digit(text) -> bool:
    """True when ``text`` holds a digit outside ASCII ("٣", "１")."""
    return isinstance(text, str) and any(not ch.isascii() and (ch.isdigit() or unicodedata.category(ch) == "Nd")
                                         for ch in text)


# -- values and serializers ---------------------------------------------------------------------

@dataclass(frozen=True)
class Big:
    """An integer of ``digits`` decimal digits, kept as text (str(int) is limited to 4300 digits)."""
    digits: int
    negative: bool = False

    def text(self) -> str:
        return ("-" if self.negative else "") + "9" * self.digits


SPECIAL_FLOATS = [0.0, -0.0, 1e308, -1e308, 1.7976931348623157e308, 1e-320, 5e-324, -5e-324,
                  2.2250738585072014e-308, 1e-308, math.nan, math.inf, -math.inf, 1e16, 1e-16]
WEIRD_STRINGS = ["nan", "NaN", "inf", "-inf", "Infinity", "1e308", "1e999", "-0", "0x10", "1_000", "٣", "１",
                 "١٠٢٤", "", " ", "1,5", "true", "\u00a0", "9" * 400]
NUMBER = st.one_of(st.floats(-1e4, 1e4, allow_nan=False), st.floats(1e-3, 1e4), st.sampled_from(SPECIAL_FLOATS),
                   st.integers(-10 ** 6, 10 ** 6), st.integers(-2 ** 70, 2 ** 70))
HUGE = st.sampled_from([Big(4301), Big(4400, True), Big(310), Big(5000)])
WEIRD = st.one_of(NUMBER, HUGE, st.sampled_from(WEIRD_STRINGS), st.booleans(), st.just([]), st.just({}),
                  st.lists(NUMBER, max_size=3), st.just([[1.0], [2.0, 3.0]]))
#: mostly plain numbers, sometimes anything
VALUE = st.one_of(NUMBER, NUMBER, NUMBER, WEIRD)


def _toml_value(v) -> str:
    if isinstance(v, Big):
        return v.text()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(doc: dict) -> str:
    """TOML text of ``doc`` (top-level tables as sections, deeper ones inline); NaN, inf, Big kept."""
    head, tail = [], []
    for k, v in doc.items():
        key = json.dumps(str(k))
        if isinstance(v, dict):
            tail.append(f"[{key}]")
            tail += [f"{json.dumps(str(k2))} = {_toml_value(v2)}" for k2, v2 in v.items()]
        else:
            head.append(f"{key} = {_toml_value(v)}")
    return "\n".join(head + tail) + "\n"


def _json_value(v) -> str:
    if isinstance(v, Big):
        return v.text()
    if isinstance(v, float) and not math.isfinite(v):
        return "NaN" if math.isnan(v) else ("Infinity" if v > 0 else "-Infinity")
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_json_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))}: {_json_value(x)}" for k, x in v.items()) + "}"
    return json.dumps(v)


def to_json(doc: dict) -> str:
    return _json_value(doc) + "\n"


PAYLOADS = ["", "\x00", "٣", "１", "nan", "inf", "1e308", "-0", "\n", "=", "[", "]", "{", "}", '"', ",", "\t", ";",
            "\ufeff", "\u00a0", "9" * 4301, "#", "[plant]", "é", "\r\n", "[[x]]", "0" * 30, "e", ".", "-"]
EDITS = st.lists(st.tuples(st.floats(0, 1), st.sampled_from(["insert", "delete", "replace", "dupline", "cut"]),
                           st.sampled_from(PAYLOADS), st.integers(1, 8)), min_size=1, max_size=4)


def mutate(text: str, edits) -> str:
    """``text`` with character-level edits (insert, delete, replace, duplicate a line, truncate)."""
    for frac, op, payload, n in edits:
        i = int(frac * len(text))
        if op == "insert":
            text = text[:i] + payload + text[i:]
        elif op == "delete":
            text = text[:i] + text[i + n:]
        elif op == "replace":
            text = text[:i] + payload + text[i + n:]
        elif op == "dupline":
            lines = text.splitlines(keepends=True) or [""]
            j = min(int(frac * len(lines)), len(lines) - 1)
            text = "".join(lines[:j + 1] + lines[j:])
        else:
            text = text[:i]
    return text


def write(path: Path, content) -> Path:
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_bytes(content.encode("utf-8", "surrogatepass"))
    return path


# -- 1. system files -----------------------------------------------------------------------------

COEFFS = st.lists(st.one_of(st.floats(-1e4, 1e4, allow_nan=False), st.floats(-1e4, 1e4, allow_nan=False),
                            st.integers(-100, 100), st.sampled_from(SPECIAL_FLOATS), HUGE, WEIRD),
                  min_size=0, max_size=7)
CLEAN_COEFFS = st.lists(st.floats(-1e3, 1e3, allow_nan=False).filter(lambda x: x != 0), min_size=1, max_size=6)
NAMES = st.lists(st.sampled_from(["x_c", "x_m", "u", "y", "a.b", "", "é", "x" * 201, "\t", "x_c1", "٣"]),
                 min_size=0, max_size=3)
ENTRY_KEYS = ["G11", "G12", "G21", "G22", "G1_1", "G10_2", "G0_1", "G١١", "G1", "G111", "G01", "G2_1", "G١2"]


@st.composite
def matrices(draw, rows=None, cols=None):
    r = draw(st.integers(0, 3)) if rows is None else rows
    c = draw(st.integers(0, 3)) if cols is None else cols
    m = [[draw(st.one_of(st.floats(-10, 10), st.floats(-10, 10), VALUE)) for _ in range(c)] for _ in range(r)]
    if m and draw(st.integers(0, 9)) == 0:
        m[0] = m[0][:-1]                 # a ragged row
    return m


@st.composite
def siso_tables(draw, exprs):
    form = draw(st.sampled_from(["tf", "tf", "clean", "expr", "expr", "zpk", "both", "none"]))
    if form == "clean":
        den = draw(CLEAN_COEFFS)
        num = draw(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=1, max_size=len(den)))
        t = {"num": num, "den": den}
    elif form == "tf":
        t = {"num": draw(COEFFS), "den": draw(COEFFS)}
    elif form == "expr":
        t = {"expr": draw(exprs)}
    elif form == "zpk":
        t = {"zeros": draw(COEFFS), "poles": draw(COEFFS), "gain": draw(VALUE)}
    elif form == "both":
        t = {"num": draw(COEFFS), "den": draw(COEFFS), "expr": draw(exprs)}
    else:
        t = {}
    if draw(st.integers(0, 5)) == 0:
        t[draw(st.sampled_from(["num", "den", "expr", "extra", "Num"]))] = draw(WEIRD)
    return t


@st.composite
def lti_tables(draw, exprs):
    form = draw(st.sampled_from(["siso", "siso", "siso", "ss", "mimo"]))
    if form == "siso":
        t = draw(siso_tables(exprs))
    elif form == "ss":
        n, m, p = draw(st.integers(0, 3)), draw(st.integers(1, 2)), draw(st.integers(1, 2))
        shapes = {"A": (n, n), "B": (n, m), "C": (p, n), "D": (p, m)}
        t = {}
        for k, (r, c) in shapes.items():
            if draw(st.integers(0, 7)) == 0:
                r, c = draw(st.integers(0, 3)), draw(st.integers(0, 3))
            t[k] = draw(matrices(r, c))
        if draw(st.integers(0, 7)) == 0:
            del t[draw(st.sampled_from("ABCD"))]
    else:
        keys = draw(st.lists(st.sampled_from(ENTRY_KEYS), min_size=1, max_size=4, unique=True))
        if draw(st.booleans()):
            keys = ["G11", "G12", "G21", "G22"]
        t = {k: draw(siso_tables(exprs)) for k in keys}
    if draw(st.integers(0, 3)) == 0:
        t["input_delay"] = draw(st.one_of(st.floats(0, 0.01), VALUE, st.lists(st.floats(0, 0.01), max_size=3)))
    for part in ("inputs", "outputs"):
        if draw(st.integers(0, 5)) == 0:
            t[part] = draw(NAMES)
    return t


NOMINAL = {"Kp": 3.0, "tau_v": 4.52e-3, "Kq": 38.97, "Kc": 2.53e-6, "A": 0.86, "Cl": 1e-6, "Vt": 32.33,
           "beta_e": 95387.0, "m": 0.06, "c": 17.45, "k": 200.32}


@st.composite
def physical_tables(draw):
    out = {}
    for section, keys in (("actuator", ACTUATOR_KEYS), ("specimen", SPECIMEN_KEYS)):
        t = {}
        for k in keys:
            pick = draw(st.integers(0, 9))
            if pick < 6:
                t[k] = NOMINAL[k]
            elif pick < 8:
                t[k] = NOMINAL[k] * draw(st.sampled_from([1e-300, 1e-10, 0.5, 2.0, 1e10, 1e300, -1.0, 0.0]))
            elif pick < 9:
                t[k] = draw(VALUE)
        if draw(st.integers(0, 9)) == 0:
            t["junk"] = 1.0
        out[section] = t
    if draw(st.integers(0, 3)) == 0:
        out["nonlinear"] = {k: draw(st.one_of(st.floats(0, 100), VALUE))
                            for k in draw(st.lists(st.sampled_from(list(NONLINEAR_KEYS) + ["junk"]), max_size=3))}
    return out


@st.composite
def effects_tables(draw, physical):
    t = {}
    for name in draw(st.lists(st.sampled_from(list(EFFECTS) + ["no_such_effect"]), max_size=3, unique=True)):
        if name not in EFFECTS:
            t[name] = {"x": 1.0}
            continue
        spec = effect_spec(name, physical)
        p = {}
        for k, lo, hi in zip(spec.params, spec.lower, spec.upper):
            p[k] = draw(st.one_of(st.floats(lo, hi), st.sampled_from([lo, hi]), VALUE))
        if draw(st.integers(0, 7)) == 0:
            p.pop(spec.params[0]) if draw(st.booleans()) else p.update(extra=1.0)
        t[name] = p
    return t


@st.composite
def system_documents(draw):
    exprs = expression_texts()
    kind = draw(st.sampled_from(["plant", "plant", "physical", "target", "plant+target", "both", "empty"]))
    doc = {}
    if kind in ("plant", "plant+target", "both"):
        doc["plant"] = draw(lti_tables(exprs))
    if kind in ("physical", "both"):
        doc.update(draw(physical_tables()))
    if kind in ("target", "plant+target"):
        doc["target"] = draw(lti_tables(exprs))
    if draw(st.integers(0, 2)) == 0:
        doc["effects"] = draw(effects_tables("actuator" in doc))
    for k in ("description", "source", "units"):
        if draw(st.integers(0, 5)) == 0:
            doc[k] = draw(st.one_of(st.text(max_size=20), WEIRD))
    if draw(st.integers(0, 9)) == 0:
        doc[draw(st.sampled_from(["plantt", "Plant", "extra", "nonlinear"]))] = draw(st.one_of(WEIRD, st.just({})))
    return doc


@st.composite
def system_files(draw):
    """``(suffix, content)``: a document as TOML or JSON, sometimes mutated, sometimes junk."""
    how = draw(st.sampled_from(["toml", "toml", "json", "json", "mutated", "junk", "deep"]))
    if how == "junk":
        return draw(st.sampled_from([".toml", ".json"])), draw(st.one_of(st.binary(max_size=80), st.just(b""),
                                                                          st.just(b"\xef\xbb\xbf")))
    if how == "deep":
        depth = draw(st.sampled_from([50, 1000, 100000]))
        if draw(st.booleans()):
            return ".json", '{"plant": ' + "[" * depth + "]" * depth + "}"
        return ".toml", "plant = " + "[" * depth + "]" * depth + "\n"
    doc = draw(system_documents())
    suffix = ".json" if how == "json" or (how == "mutated" and draw(st.booleans())) else ".toml"
    text = to_json(doc) if suffix == ".json" else to_toml(doc)
    if how == "mutated":
        text = mutate(text, draw(EDITS))
    return draw(st.sampled_from([suffix] * 8 + [suffix.upper(), ".mat", ".txt"])), text


def _lti_problem(G, what) -> str | None:
    if isinstance(G, control.TransferFunction):
        for row_n, row_d in zip(G.num, G.den):
            for n, d in zip(row_n, row_d):
                if not (np.all(np.isfinite(n)) and np.all(np.isfinite(d))):
                    return f"{what} has non-finite coefficients num={n!r} den={d!r}"
                if not np.any(d):
                    return f"{what} has a zero denominator"
    elif isinstance(G, control.StateSpace):
        for part in "ABCD":
            if not np.all(np.isfinite(getattr(G, part))):
                return f"{what}.{part} is not finite"
    else:
        return f"{what} is a {type(G).__name__}"
    return None


def _trimmed(v) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    nz = np.flatnonzero(a)
    return a[nz[0]:] if nz.size else np.zeros(1)


def _parsed(text: str, suffix: str):
    try:
        return json.loads(text) if suffix.lower() == ".json" else tomllib.loads(text)
    except Exception:  # noqa: BLE001 - the reader decides; this is only for the check
        return None


def _walk(doc, keys: list, exprs: list) -> None:
    if isinstance(doc, dict):
        for k, v in doc.items():
            keys.append(k)
            if k == "expr":
                exprs.append(v)
            _walk(v, keys, exprs)


def check_system(doc_text: str, suffix: str):
    """The check of a loaded system file (finite, as written, no non-ASCII numbers)."""
    def check(f):
        keys, exprs = [], []
        _walk(_parsed(doc_text, suffix), keys, exprs)
        if any(has_foreign_digit(k) for k in keys):
            return f"a key with non-ASCII digits was read as a MIMO entry: {[k for k in keys if has_foreign_digit(k)]}"
        if any(has_foreign_digit(e) for e in exprs):
            return f"an expression with non-ASCII digits was read as a number: {exprs}"
        for what in ("plant", "target"):
            G = getattr(f, what)
            if G is not None and (p := _lti_problem(G, what)):
                return p
        if f.actuator is not None and (p := _lti_problem(f.actuator.transfer_function(), "physical model")):
            return p
        if f.input_delay is not None and not all(math.isfinite(d) and d >= 0 for d in f.input_delay):
            return f"input_delay {f.input_delay}"
        if f.plant is not None or f.actuator is not None:
            f.model                                      # noqa: B018 - must build
        return None
    return check


def system_case(suffix: str, content, workdir: Path, cli: bool = False) -> Outcome:
    path = write(workdir / f"system{suffix}", content)
    text = content if isinstance(content, str) else content.decode("utf-8", "replace")
    if cli:
        return run_cli(["info", str(path), "--json", str(workdir / "info.json")], workdir)
    o = run_case(lambda: read_system_file(path), check_system(text, suffix))
    if o.kind == "ok" and suffix == ".toml":
        doc = _clean_tf(text)
        if doc is not None:
            G, num, den = o.value.plant, _trimmed(doc["num"]), _trimmed(doc["den"])
            if not np.any(num):
                den = np.ones(1)        # python-control writes a zero transfer function as 0/1
            if not (np.array_equal(G.den[0][0], den) and np.array_equal(G.num[0][0], num)):
                return Outcome("wrong", f"read num/den {G.num[0][0]} / {G.den[0][0]} from {doc}", "check")
    return o


def _clean_tf(text: str):
    try:
        doc = tomllib.loads(text)
    except Exception:  # noqa: BLE001 - any text that is not a plain document
        return None
    p = doc.get("plant")
    if isinstance(p, dict) and set(p) == {"num", "den"} and all(
            isinstance(p[k], list) and p[k] and all(isinstance(x, float) for x in p[k]) for k in ("num", "den")):
        return p
    return None


# -- 2. expressions ------------------------------------------------------------------------------

S0 = complex(0.37, 1.13)     # the test point of the reference values


@st.composite
def expression_trees(draw, depth=0):
    """``(text, level, value, bound)``: an expression of the grammar, its value at S0 and a bound on
    the rounding error of any evaluation of it (None: no reference)."""
    leaf = depth >= 4 or draw(st.integers(0, 2)) == 0
    if leaf:
        kind = draw(st.sampled_from(["num", "num", "s", "s", "pi"]))
        if kind == "num":
            x = draw(st.one_of(st.integers(0, 1000).map(float), st.floats(0, 1e3), st.sampled_from(
                [1e308, 1e-320, 5e-324, 0.0, 2.59e9, 1e-300, 1e300])))
            text = draw(st.sampled_from([repr(x), f"{x:.6g}", f"{x:e}"]))
            return text, 4, float(text), abs(float(text))
        if kind == "s":
            return "s", 4, S0, abs(S0)
        return "pi", 4, complex(math.pi), math.pi
    op = draw(st.sampled_from(["+", "-", "*", "/", "juxt", "^", "neg", "paren"]))
    a = draw(expression_trees(depth + 1))
    if op == "^":
        a = _wrap(a, 4)
        n = draw(st.one_of(st.integers(0, 4), st.integers(-3, -1), st.sampled_from([64, 65, -64])))
        text = f"{a[0]}^{n}" if n >= 0 or draw(st.booleans()) else f"{a[0]}^({n})"
        if text.endswith(")") and "^(" in text:
            return text, 3, None, None          # "^(-1)" is not in the grammar: an error is expected
        return text, 3, *_pow(a, n)
    if op == "neg":
        a = _wrap(a, 3)
        return f"-{a[0]}", 2, _neg(a[2]), a[3]
    if op == "paren":
        return f"({a[0]})", 4, a[2], a[3]
    b = draw(expression_trees(depth + 1))
    if op in "+-":
        b = _wrap(b, 1)
        return f"{a[0]} {op} {b[0]}", 0, *_arith(op, a, b)
    if op == "*":
        a, b = _wrap(a, 1), _wrap(b, 2)
        return f"{a[0]} * {b[0]}", 1, *_arith("*", a, b)
    if op == "/":
        a, b = _wrap(a, 1), _wrap(b, 3)
        return f"{a[0]}/{b[0]}", 1, *_arith("/", a, b)
    a, b = _wrap(a, 3), _wrap(b, 3)            # juxtaposition: b must start with a name or "("
    if not (b[0].startswith("(") or b[0][0].isalpha()):
        b = (f"({b[0]})", 4, b[2], b[3])
    return f"{a[0]} {b[0]}", 2, *_arith("*", a, b)


def _wrap(node, level):
    return node if node[1] >= level else (f"({node[0]})", 4, node[2], node[3])


def _neg(v):
    return None if v is None else -v


def _arith(op, a, b):
    """Value and magnitude scale of ``a op b``. The scale is the expression evaluated with every
    leaf and intermediate replaced by its magnitude (an upper bound on |value|), so a result that
    cancels to zero keeps the scale of the terms that cancelled (a value of 0 carries no
    information about its rounding)."""
    va, ma, vb, mb = a[2], a[3], b[2], b[3]
    if va is None or vb is None:
        return None, None
    try:
        if op in "+-":
            return (va + vb if op == "+" else va - vb), ma + mb
        if op == "*":
            return va * vb, ma * mb
        v = va / vb
        return v, (ma + abs(va) * mb / abs(vb)) / abs(vb)
    except (ZeroDivisionError, OverflowError):
        return None, None


def _pow(a, n):
    v, m = a[2], a[3]
    if v is None:
        return None, None
    try:
        if v == 0 and n < 0:
            return None, None
        if n >= 0:
            return v ** n, m ** n
        return v ** n, ((1.0 + m / abs(v)) / abs(v)) ** -n
    except (ZeroDivisionError, OverflowError):
        return None, None


NASTY_EXPRESSIONS = [
    "1/(s+1)^64", "(s+1)^64/(s+2)^64", "٣", "１/(s+1)", "s^٢", "1/(s+١)", "exp(-0.003 s)/(s+1)",
    "exp(-1e308 s)/(s+1)", "exp(-1e-320 s)", "exp(-5e-324 s)", "1e308*s/(1e-308*s+1)", "1e-320/(s+1e-320)",
    "(" * 61 + "s" + ")" * 61, "(" * 59 + "s" + ")" * 59, "1/0", "0^-1", "s^-65", "s^64^2", "pi pi", "1/2s",
    "exp(exp(-s))", "((s+1)^64)^2", "s/s", "(s-s)/(s+1)", "exp(-0 s)", "exp(+0.1 s)", "2 3", "s 2", "1e999",
    "9" * 400, "s" * 50, "1/(s^2+1e308 s+1e308)", "1/(1e-308 s + 1e308)", "1/(s+1)^64 * (s+1)^64", "", " ",
    "s\u00a0+1", "s\u2003+\u20031", "s**2", "s^+2", "s^2.0", "0.1.2", ".", "e5", "1e", "(s+1)(s+2)(s+3)",
    "exp(-0.001 s)^64", "exp(-0.001 s)^-1", "1/exp(-s)", "-(-(-s))", "+-+-s", "s^0", "0^0", "(0)^64",
    "1/(1e-200 s^2 + 1e-200)^2", "1e200 s^2 / (s^2+1)", "1e-400 s", "1" + "0" * 308 + "/(s+1)",
]


def expression_texts():
    grammar = expression_trees().map(lambda n: n[0])
    return st.one_of(grammar, grammar, st.sampled_from(NASTY_EXPRESSIONS),
                     st.tuples(grammar, EDITS).map(lambda te: mutate(te[0], te[1])),
                     st.text(alphabet="s0123456789.e+-*/^() pi٣１", max_size=30))


EXPRESSION_CASES = st.one_of(expression_trees(), expression_trees(),
                             expression_texts().map(lambda t: (t, 0, None, None)))


def check_expression(text: str, value, bound):
    def check(r):
        num, den, tau = r
        if has_foreign_digit(text):
            return f"non-ASCII digits were read as a number: {text!r} -> {num.tolist()} / {den.tolist()}"
        if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den)) and math.isfinite(tau) and tau >= 0):
            return f"non-finite result {num} / {den}, tau {tau}"
        if not np.any(den):
            return "zero denominator"
        if value is None or bound is None or not (math.isfinite(abs(value)) and math.isfinite(bound)) \
                or bound > 1e200 or 0 < abs(value) < 1e-200:
            return None
        d = np.polyval(den, S0)
        if d == 0 or not np.isfinite(d):
            return None
        got = np.polyval(num, S0) / d * np.exp(-tau * S0)
        slack = 1e-6 * (bound + abs(value) + np.polyval(np.abs(num), abs(S0)) / abs(d)
                        * (1 + np.polyval(np.abs(den), abs(S0)) / abs(d))) + 1e-250   # underflow floor
        if not abs(got - value) <= slack:
            return f"value at s = {S0}: parsed {got:.6g}, expected {value:.6g} (num {num.tolist()}, den {den.tolist()})"
        return None
    return check


def expression_case(case, workdir: Path, via_file: bool = False) -> Outcome:
    text, _, value, bound = case
    if via_file:
        return system_case(".toml", to_toml({"plant": {"expr": text}}), workdir)
    return run_case(lambda: parse_delayed(text), check_expression(text, value, bound))


# -- 3. records ----------------------------------------------------------------------------------

HEADERS = [["t", "x_c", "x_m"], ["t", "x_c", "x_m"], ["time", "x_c", "x_m"], ["Time", "x_c", "x_m"],
           ["t", "x_c", "x_c1", "x_m"], ["t", "x_c", "x_c", "x_m"], ["t", "x_c1", "x_m1", "x_c2", "x_m2"],
           ["t", "x_c", "x_m", "f_m"], ["t", "x_m"], None, ["t", "x_c", "x_m", ""], ["t", "x_ç", "x_m"],
           ["T", "X_C", "X_M"], ["t", "x_c", "x_m", "x_m"], ["x_c", "x_m"], ["t", "x_c1", "x_m1"], ["t", "x_c", "٣"]]
CELLS = ["nan", "inf", "", "١", "１", "1e309", "-0", "0x1", "1_0", "+", "1,5", "True", "1e-320", "5e-324", "NA",
         "9" * 4301, "\x00", "1e308", "-1e308", "é", " ", "\t", "\u00a0", "1#2", "1 #2", "2.5"]
#: Cells that are no number: a record holding one must be refused (``1#2`` is not 1), and, where
#: nothing else is wrong with the record, refused naming the row.
NOT_NUMBERS = {"nan", "inf", "", "١", "１", "1e309", "0x1", "1_0", "+", "1,5", "True", "NA", "9" * 4301, "\x00", "é",
               " ", "\t", "\u00a0", "1#2", "1 #2"}
#: A line of 100 KiB before the data (a header or comment line that long must not hide the data).
LONG = "y" * (100 * 1024)


@st.composite
def record_texts(draw):
    """``(suffix, content, expected, foreign, bad_cell, twin)``: ``expected`` holds the written x_c,
    x_m of a plain record; ``foreign`` says that a data cell holds non-ASCII digits; ``bad_cell``
    is "any" when a data cell is no number, "only, COLUMN]" when that is all that is wrong (the
    error must name the row and that column); ``twin`` is the same record without its 100 KiB
    header or comment line (both must read alike)."""
    if draw(st.integers(0, 15)) == 0:
        return (".csv", draw(st.one_of(st.binary(max_size=100), st.just(b""), st.just(b"\xef\xbb\xbf"))), None, False,
                None, None)
    clean = draw(st.integers(0, 2)) == 0           # a good record but for one cell (or a long line)

    def pick(strategy, good):
        return good if clean else draw(strategy)
    n = draw(st.integers(16, 200)) if clean else draw(st.one_of(st.integers(0, 40), st.sampled_from([15, 16, 17]),
                                                                st.integers(16, 200)))
    fs = pick(st.sampled_from([1024.0, 1000.0, 512.0, 1e-3, 1e6, 2048.0, 1e300, 3.0]), 1024.0)
    header = pick(st.sampled_from(HEADERS), ["t", "x_c", "x_m"])
    k = len(header) if header else 3
    sep = pick(st.sampled_from([",", "\t", ";", " ", "  ", ", ", "\t "]), draw(st.sampled_from([",", ";", "\t"])))
    tmode = pick(st.sampled_from(["uniform", "uniform", "uniform", "jitter", "drop", "repeat", "back", "coarse",
                                  "same", "offset", "ms"]), "uniform")
    t = np.arange(n) / fs
    if tmode == "jitter" and n:
        t = t + np.asarray(draw(st.lists(st.floats(-0.3, 0.3), min_size=n, max_size=n))) / fs
    elif tmode == "drop" and n > 3:
        t = np.delete(np.arange(n + 1) / fs, n // 2)
    elif tmode == "repeat" and n > 3:
        t[n // 2] = t[n // 2 - 1]
    elif tmode == "back" and n > 3:
        t[n // 2] = -1.0
    elif tmode == "coarse":
        t = np.round(t, 2)
    elif tmode == "same":
        t = np.zeros(n)
    elif tmode == "offset":
        t = t + 1e9
    cols, modes = [t], []
    for _ in range(k - 1):
        mode = pick(st.sampled_from(["sine", "sine", "zeros", "const", "huge", "tiny", "random"]), "sine")
        modes.append(mode)
        i = np.arange(n)
        col = {"sine": np.sin(i / 7.0), "zeros": np.zeros(n), "const": np.full(n, 3.5), "huge": np.full(n, 1e308),
               "tiny": np.full(n, 1e-320), "random": np.cos(i * 1.7) * 1e3}[mode]
        cols.append(col)
    fmt = pick(st.sampled_from([repr, lambda x: f"{x:.6g}", lambda x: f"{x:.17g}"]), repr)
    rows = [[fmt(float(v)) for v in row] for row in zip(*cols)]
    # where each bad cell goes, from a seeded generator (hypothesis' small numbers would put it at row 1 and t)
    spots = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    overrides = [(float(spots.random()), int(spots.integers(k)), cell) for cell in
                 draw(st.lists(st.sampled_from(CELLS), max_size=1 if clean else 3))]
    for frac, j, cell in overrides:
        if rows:
            rows[min(int(frac * len(rows)), len(rows) - 1)][j] = cell
    lines = ([sep.join(header)] if header else []) + [sep.join(r) for r in rows]
    extra = draw(st.sampled_from(["", "comment", "longcomment", "longheader"] if clean else
                                 ["", "", "comment", "blank", "bom", "crlf", "trailing", "ragged", "longcomment",
                                  "longheader"]))
    twin = None
    if extra in ("longcomment", "longheader") and lines:
        short = [ln for ln in lines]
        if extra == "longcomment" or header is None:
            lines.insert(0, "#" + LONG)
            short.insert(0, "#" + LONG[:10])
        else:
            lines = [lines[0] + sep + LONG] + [ln + sep + "0.5" for ln in lines[1:]]
            short = [short[0] + sep + "y"] + [ln + sep + "0.5" for ln in short[1:]]
        twin = "\n".join(short) + "\n"
    if extra == "comment":
        lines.insert(0, "# a comment")
        lines.insert(len(lines) // 2, "# in the middle")
    elif extra == "blank" and lines:
        lines.insert(len(lines) // 2, "")
    elif extra == "trailing":
        lines = [ln + sep for ln in lines]
    elif extra == "ragged" and len(lines) > 2:
        lines[2] = lines[2] + sep + "1.0"
    eol = "\r\n" if extra == "crlf" else "\n"
    text = ("\ufeff" if extra == "bom" else "") + eol.join(lines) + eol
    plain = header in (["t", "x_c", "x_m"], ["time", "x_c", "x_m"]) and not overrides and extra in ("", "comment",
                                                                                                    "bom", "crlf")
    expected = {"x_c": [float(r[1]) for r in rows], "x_m": [float(r[2]) for r in rows]} if plain else None
    suffix = pick(st.sampled_from([".csv", ".csv", ".tsv", ".txt", ".dat", "", ".CSV", ".xyz"]), ".csv")
    # from the cells as written: a later override can replace a non-ASCII one in the same cell
    written = {cell for row in rows for cell in row}
    bad = None
    if written & NOT_NUMBERS:
        only = (len(overrides) == 1 and header in (["t", "x_c", "x_m"], ["time", "x_c", "x_m"])
                and tmode == "uniform" and n >= MIN_ROWS and fs in (1024.0, 1000.0, 512.0, 2048.0)
                and extra in ("", "comment", "bom", "crlf") and suffix != ".xyz"
                and overrides[0][2] not in ("\x00", "1,5", sep.strip() or sep) and sep in (",", ";", "\t", ", ")
                and not {"huge"} & set(modes))
        bad = f"only, {header[overrides[0][1]]}]" if only else "any"     # the error must name its column
    return suffix, text, expected, any(has_foreign_digit(cell) for row in rows for cell in row), bad, twin


def check_record(expected, foreign, bad_cell=None):
    def check(r):
        if foreign:
            return "a cell with non-ASCII digits was read as a number"
        if bad_cell:
            return "a cell that is no number was read as one"
        if r.t.size < MIN_ROWS or not np.all(np.isfinite(r.t)) or not (math.isfinite(r.fs) and r.fs > 0):
            return f"rows {r.t.size}, fs {r.fs}, t finite {np.all(np.isfinite(r.t))}"
        if r.t.size > 1 and not np.all(np.diff(r.t) > 0):
            return "time does not increase"
        for k, v in r.columns.items():
            if np.asarray(v).shape != r.t.shape or not np.all(np.isfinite(v)):
                return f"column {k} is not {r.t.size} finite values"
        if expected is not None:
            for k, v in expected.items():
                if not np.array_equal(r.columns[k], np.asarray(v)):
                    return f"column {k} differs from what was written"
        return None
    return check


def record_case(case, workdir: Path) -> Outcome:
    suffix, content, expected, foreign, bad_cell, twin = case
    path = write(workdir / f"record{suffix}", content)
    o = run_case(lambda: read_record(path), check_record(expected, foreign, bad_cell))
    if o.kind == "input" and (bad_cell or "").startswith("only") and not ("[row " in o.detail and
                                                                          bad_cell[4:] in o.detail):
        return Outcome("wrong", f"a bad cell refused without its row and column ({bad_cell[6:-1]}): "
                                f"{o.detail[:200]}", "check", o.elapsed)
    if twin is not None and o.kind in ("ok", "input"):
        t = run_case(lambda: read_record(write(workdir / f"twin{suffix}", twin)))

        def reason(outcome):              # the message without the file, row numbers and the long name
            return re.sub(r"[0-9]+", "N", outcome.detail.replace(LONG, "y").split(": ", 2)[-1])
        if t.kind != o.kind or (o.kind == "input" and reason(o) != reason(t)) or (
                o.kind == "ok" and any(not np.array_equal(v, t.value.columns.get(k, np.zeros(0)))
                                       for k, v in o.value.columns.items() if k != LONG)):
            return Outcome("wrong", f"a 100 KiB line before the data changed the read: {o.kind}: {o.detail[:150]} "
                                    f"against {t.kind}: {t.detail[:150]}", "check", o.elapsed)
    return o


def diagnosis_case(columns: dict, workdir: Path) -> Outcome:
    """``rths-design diagnose`` of the spring plant on a 128-row record of ``columns``."""
    n = 128
    xc, xm = (np.asarray(columns[k], dtype=float).tolist() for k in ("x_c", "x_m"))
    lines = ["t,x_c,x_m"] + [f"{i / 1024!r},{xc[i]!r},{xm[i]!r}" for i in range(n)]
    path = write(workdir / "diag.csv", "\n".join(lines) + "\n")
    return run_cli(["diagnose", "--model", str(SPRING), "--data", str(path)], workdir)


# -- 3b. records as Simulink structs (.mat) and LabVIEW files (.tdms) ------------------------------

SIM_VALUES = ["vector", "vector", "vector", "column", "matrix", "3d", "scalar", "empty", "text", "struct", "cell",
              "complex", "logical", "int", "nan"]


SIM_FAULTS = ["values", "values", "label", "label", "fields", "signals", "time", "extra", "count"]


@st.composite
def simulink_structs(draw):
    """``(variables, expected)``: a Simulink "Structure With Time" for scipy.io.savemat, valid
    (two labelled vector signals), then with up to three faults as MATLAB saves them: values of
    another shape or type (column, matrix, 3-D, scalar, empty, text, struct, cell, complex,
    logical, integer, NaN), a label empty, numeric, a cell, repeated, non-ASCII or a variable's
    name, fields missing or added, ``signals`` or ``time`` not what they should be; and
    ``{label: values}`` of the signals that must read as written when the file reads."""
    n = draw(st.sampled_from([64, 64, 64, 16, 3]))
    rows = [{"values": np.sin(np.arange(n) / (3.0 + i)), "label": f"sig{i}", "vk": "vector"} for i in range(2)]
    fields, signals, t = ["values", "label"], "struct", np.arange(n) / 1024.0
    time_, extra = t, False
    for fault in draw(st.lists(st.sampled_from(SIM_FAULTS), max_size=3)):
        if fault == "count":
            rows = rows[:draw(st.integers(0, 1))] + ([{"values": np.cos(np.arange(n)), "label": "sig2", "vk": "vector"}]
                                                      if draw(st.booleans()) else [])
        if not rows:
            continue
        r = rows[draw(st.integers(0, len(rows) - 1))]
        if fault == "values":
            vk = draw(st.sampled_from(SIM_VALUES))
            base = np.asarray(r["values"], dtype=float).ravel() if r["vk"] == "vector" else np.sin(np.arange(n) / 3.0)
            r["vk"] = vk
            r["values"] = {"vector": base, "column": base[:, None], "matrix": np.column_stack([base, -base]),
                           "3d": np.ones((n, 2, 2)), "scalar": 1.5, "empty": np.zeros((0, 0)), "text": "abc",
                           "struct": {"q": 1.0}, "cell": np.array([1.0, "a"], dtype=object), "complex": base + 1j,
                           "logical": base > 0, "int": np.arange(n, dtype=np.int32),
                           "nan": np.full(n, math.nan)}[vk]
        elif fault == "label":
            r["label"] = {"empty": "", "number": 3.0, "cell": np.array(["a"], dtype=object), "dup": rows[0]["label"],
                          "nonascii": "Kraft\u00e9", "varname": "extra"}[draw(st.sampled_from(
                              ["empty", "empty", "number", "cell", "dup", "nonascii", "varname"]))]
        elif fault == "fields":
            fields = draw(st.sampled_from([["label"], ["values"], ["values", "label", "blockName"],
                                           ["values", "label", "dimensions"]]))
        elif fault == "signals":
            signals = draw(st.sampled_from(["text", "number", "empty", "cell"]))
        elif fault == "time":
            time_ = {"empty": np.zeros((0, 0)), "text": "abc", "short": t[:-1], "struct": {"s": 1.0},
                     "column": t[:, None]}[draw(st.sampled_from(["empty", "text", "short", "struct", "column"]))]
        elif fault == "extra":
            extra = True
    sig = np.empty(len(rows), dtype=[(f, object) for f in fields])
    expected = {}
    for i, r in enumerate(rows):
        r = {**r, "blockName": f"blk{i}", "dimensions": 1.0}
        for f in fields:
            sig[f][i] = r[f]
        if "values" in fields and r["vk"] in ("vector", "column", "int", "logical") and isinstance(r["label"], str):
            name = (r["label"] if "label" in fields else "") or (f"blk{i}" if "blockName" in fields else
                                                                  f"signal{i + 1}")
            expected[name] = np.asarray(r["values"], dtype=float).ravel()
    signals = {"struct": sig, "text": "abc", "number": 3.0, "empty": np.zeros((0, 0)),
               "cell": np.array([1.0, "x"], dtype=object)}[signals]
    variables = {"rec": {"time": time_, "signals": signals}}
    if extra:
        variables["extra"] = np.cos(np.arange(n) / 5.0)          # a variable beside the struct
    return variables, expected


def check_simulink(expected: dict):
    def check(r):
        if (problem := check_record(None, False)(r)):
            return problem
        if len({v.size for v in expected.values()}) == 1:
            for label, v in expected.items():
                col = next((c for k, c in r.columns.items() if k == label), None)
                if col is None:
                    chans = r.meta.get("channels", {})
                    key = next((k for k, src in chans.items() if src.split(" (")[0] == label), None)
                    col = r.columns.get(key)
                if col is None or not np.array_equal(col, v):
                    return f"signal {label!r} was not read as written"
        return None
    return check


def simulink_case(case, workdir: Path) -> Outcome:
    import scipy.io

    variables, expected = case
    path = workdir / "simulink.mat"
    scipy.io.savemat(path, variables)
    labels = list(expected)[:2] if len(expected) >= 2 else ["sig0", "sig1"]
    mapping = RecordMap.parse(columns=f"x_c={labels[0]},x_m={labels[1]}", fs="1024")
    return run_case(lambda: read_record(path, mapping), check_simulink(expected))


TDMS_INCREMENTS = [None, 1 / 1024, 1 / 1024, 1 / 1024, "abc", "0.001", -1.0, 0.0, math.nan, math.inf, 1, True,
                   1e-300, 1e300, 1 / 512]


TDMS_FAULTS = ["increment", "increment", "type", "length", "channel", "no rate", "edit", "edit"]


@st.composite
def tdms_files(draw):
    """``(channels, edit, where)``: channels ``(group, name, dtype, length, wf_increment)`` for
    nptdms.TdmsWriter, valid (x_c and x_m, 64 samples at 1/1024 s), then with up to three faults:
    an odd increment (text, negative, zero, NaN, boolean, another rate), a channel of another type
    (integer, string, boolean) or length, a channel more (``t``, another group's ``x_m``), no
    increment; and a byte edit of the file written (cut short, a byte flipped, junk)."""
    chans = [["run", "x_c", "float", 64, 1 / 1024], ["run", "x_m", "float", 64, 1 / 1024]]
    edit = None
    for fault in draw(st.lists(st.sampled_from(TDMS_FAULTS), max_size=3)):
        c = chans[draw(st.integers(0, len(chans) - 1))]
        if fault == "increment":
            c[4] = draw(st.sampled_from(TDMS_INCREMENTS))
        elif fault == "type":
            c[2] = draw(st.sampled_from(["int", "string", "bool"]))
        elif fault == "length":
            c[3] = draw(st.sampled_from([16, 3, 0, 65]))
        elif fault == "channel":
            chans.append(draw(st.sampled_from([["run", "t", "float", 64, None], ["other", "x_m", "float", 64, 1 / 1024],
                                               ["run", "Command", "int", 64, None]])))
        elif fault == "no rate":
            for c in chans:
                c[4] = None
        else:
            edit = draw(st.sampled_from(["cut", "flip", "junk", "append", "head"]))
    return [tuple(c) for c in chans], edit, draw(st.floats(0, 1))


def tdms_case(case, workdir: Path) -> Outcome:
    """``read_record`` of a TDMS file; when it reads, each numeric channel is the data written and
    a written positive increment is the rate; npTDMS never prints (its console handler watched)."""
    import nptdms
    from nptdms.log import log_manager

    chans, edit, where = case
    data = {}
    objs = []
    for g, name, dtype, n, inc in chans:
        x = {"float": np.sin(np.arange(n) / 7.0), "int": np.arange(n, dtype=np.int32),
             "string": np.array([f"s{i}" for i in range(n)]), "bool": np.arange(n) % 2 == 0}[dtype]
        objs.append(nptdms.ChannelObject(g, name, x, properties={} if inc is None else {"wf_increment": inc}))
        data[(g, name)] = (x, dtype, inc)
    path = workdir / "record.tdms"
    try:
        with nptdms.TdmsWriter(path) as w:
            w.write_segment(objs)
    except Exception as exc:  # noqa: BLE001 - a channel npTDMS cannot write is not the reader's case
        return Outcome("ok", f"unwritable: {type(exc).__name__}")
    raw = path.read_bytes()
    i = int(where * len(raw))
    raw = {None: raw, "cut": raw[:i], "flip": raw[:i] + bytes([raw[i] ^ 0xFF]) + raw[i + 1:] if i < len(raw) else raw,
           "junk": bytes(range(256)) * 2, "append": raw + bytes(range(64)), "head": b"TDSm" + raw[4:i]}[edit]
    path.write_bytes(raw)

    def check(r):
        if (problem := check_record(None, False)(r)):
            return problem
        if edit is not None:
            return None                     # a damaged file that still reads: only finite, uniform
        numeric = {k: v for k, v in data.items() if v[1] in ("float", "int")}
        names = [k[1] for k in numeric]
        for (g, name), (x, _, _) in numeric.items():
            key = name if names.count(name) == 1 else f"{g}/{name}"
            if key != "t" and not np.array_equal(r.columns.get(key, np.zeros(0)), np.asarray(x, dtype=float)):
                return f"channel {key} was not read as written"       # (t is the time, not a column)
        incs = {v[2] for v in numeric.values()} - {None}
        if len(incs) == 1 and not r.meta["rate"].startswith("time") and r.fs != 1.0 / float(incs.pop()):
            return f"rate {r.fs} Hz, the file's increment says otherwise"
        return None

    stream = io.StringIO()
    old = log_manager.console_handler.setStream(stream)
    try:
        o = run_case(lambda: read_record(path), check)
    finally:
        log_manager.console_handler.setStream(old)
    if stream.getvalue():
        return Outcome("wrong", f"npTDMS printed {stream.getvalue()[:200]!r}", "tdms", o.elapsed)
    return o


# -- 4. controller files -------------------------------------------------------------------------

CONTROLLER_KEYS = ["format", "version", "kind", "fs", "inputs", "outputs", "A", "B", "C", "D", "design",
                   "description", "extra"]


@st.composite
def controller_mutations(draw):
    """A list of edits of the controller document, then how to write it."""
    ops = []
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["set", "set", "del", "cell", "row", "swap", "names", "deep"]))
        key = draw(st.sampled_from(CONTROLLER_KEYS))
        if op == "set":
            val = draw(st.one_of(WEIRD, st.sampled_from([0, -1, 1024, 1024.0, 1e308, 5e-324, 1e-320, "1024", True,
                                                         1.0, 2, "hinf", "", Big(4301)])))
        elif op == "names":
            val = draw(st.sampled_from([["x_m", "x_d"], ["x_d"], ["x_d", "x_m", "x_m"], ["x_d1", "x_m1"], [],
                                        ["x_d", "x.m"], ["x_d", "x_m"], ["x_c"], ["x_c1", "x_c2"]]))
        elif op == "cell":
            val = (draw(st.floats(0, 1)), draw(st.floats(0, 1)), draw(VALUE))
        elif op == "deep":
            val = draw(st.sampled_from([10, 25, 300]))
        else:
            val = None
        ops.append((op, key, val))
    how = draw(st.sampled_from(["json", "json", "json", "mutated", "junk"]))
    edits = draw(EDITS) if how == "mutated" else None
    suffix = draw(st.sampled_from([".json", ".json", ".json", ".JSON", ".mat", ".toml"]))
    return ops, how, edits, suffix


def apply_controller_ops(base: dict, ops) -> dict:
    doc = json.loads(json.dumps(base))
    for op, key, val in ops:
        if op == "set":
            doc[key] = val
        elif op == "del":
            doc.pop(key, None)
        elif op == "names":
            doc["inputs" if key < "o" else "outputs"] = val
        elif op == "cell":
            m = doc.get(key if key in "ABCD" else "A")
            if isinstance(m, list) and m and isinstance(m[0], list) and m[0]:
                i, j = int(val[0] * len(m)) % len(m), int(val[1] * len(m[0])) % len(m[0])
                if isinstance(m[i], list) and m[i]:
                    m[i][j % len(m[i])] = val[2]
        elif op == "row":
            m = doc.get(key if key in "ABCD" else "B")
            if isinstance(m, list) and m:
                m.pop()
        elif op == "swap":
            doc["A"], doc["B"] = doc.get("B"), doc.get("A")
        elif op == "deep":
            inner = 1.0
            for _ in range(val):
                inner = {"k": inner} if val < 100 else [inner]
            doc["design"] = {"deep": inner}
    return doc


def controller_text(doc: dict, how, edits):
    if how == "junk":
        return b"\x00\x01MATLAB 5.0 junk" + bytes(range(256))
    try:
        text = to_json(doc)
    except RecursionError:
        text = json.dumps({"design": "too deep to write"})
    return mutate(text, edits) if how == "mutated" else text


def check_controller(cf) -> str | None:
    K = cf.system
    if not (math.isfinite(cf.fs) and cf.fs > 0):
        return f"fs {cf.fs}"
    if not (isinstance(K.dt, float) and math.isfinite(K.dt) and K.dt > 0):
        return f"dt {K.dt!r} for fs {cf.fs}"
    for part in "ABCD":
        if not np.all(np.isfinite(getattr(K, part))):
            return f"{part} is not finite"
    return None


def controller_case(base: dict, mutation, workdir: Path, cli: bool = False) -> Outcome:
    ops, how, edits, suffix = mutation
    path = write(workdir / f"k{suffix}", controller_text(apply_controller_ops(base, ops), how, edits))
    if cli:
        return run_cli(["simulate", str(SPRING), "--controller", str(path), "--partition", str(PARTITION),
                        "--shown", "1"], workdir)
    return run_case(lambda: read_controller(path), check_controller)


# -- 4b. controller files as MATLAB variables and as the C pair of export --------------------------

#: Whole-variable values of odd MATLAB classes (scipy.io.savemat writes each).
ODD_MAT = {"text": "abc", "empty": np.zeros((0, 0)), "3d": np.ones((2, 2, 2)), "complex": np.array([[1 + 2j]]),
           "logical": np.array([[True, False]]), "cell": np.array(["a", "b"], dtype=object)[None, :],
           "struct": {"f": 1.0}, "int": np.array([[1, 2]], dtype=np.int32), "scalar": 3.0, "row": np.ones((1, 5))}
MAT_SPECIALS = [0.0, 1e-320, 5e-324, math.nan, math.inf, -math.inf, 1e308, -0.0]
MAT_RATES = [1 / 1024, 1 / 1024, 1 / 1024, 0.0, -1.0, math.nan, math.inf, 1e-300, 5e-324, 1e300, "abc",
             np.array([[1.0, 2.0]]), np.zeros((0, 0))]
MAT_KINDS = ["hinf", "hinf", "hinf.v2", "", 3.0, "x\ny", np.array(["a"], dtype=object)[None, :], "k" * 201, "é"]
MAT_NAMES = [["x_d", "x_m"], ["x_d", "x_m"], ["x_m", "x_d"], ["x_d"], ["u[0]", "u[1]"], ["x.d", "x_m"], [],
             ["x_d1", "x_d2", "x_m1", "x_m2"]]


MAT_FAULTS = ["missing", "class", "shape", "empty A", "number", "rate", "kind", "names", "x0", "format"]


@st.composite
def mat_controllers(draw):
    """``variables`` of a ``.mat`` controller for scipy.io.savemat: this toolbox's (with
    ``format``) or a lab's (``A, B, C, D, Ts``), valid, then with up to three faults: a matrix
    missing, of an odd MATLAB class (text, cell, struct, complex, logical, 3-D) or shape (an
    empty A with a full B and C), a special number (subnormal, NaN, infinity) in an entry, an odd
    rate, kind (dotted, numeric, a cell), names, ``x0`` or format tag."""
    ours = draw(st.booleans())
    n, p = draw(st.sampled_from([0, 0, 1, 2, 3])), draw(st.sampled_from([1, 1, 2]))
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    shapes = {"A": (n, n), "B": (n, 2 * p), "C": (p, n), "D": (p, 2 * p)}
    v = {k: 0.3 * rng.standard_normal(rc) for k, rc in shapes.items()}
    ins, outs = controller_signal_names(p)
    if ours:
        v.update({"format": "rths-design.controller", "version": 1.0, "kind": "hinf", "fs": 1024.0,
                  "inputs": np.array(ins, dtype=object)[None, :], "outputs": np.array(outs, dtype=object)[None, :]})
    else:
        v["Ts"] = 1 / 1024
    for fault in draw(st.lists(st.sampled_from(MAT_FAULTS), max_size=3)):
        k = draw(st.sampled_from("ABCD"))
        if fault == "missing":
            v.pop(k, None)
        elif fault == "class":
            v[k] = ODD_MAT[draw(st.sampled_from(sorted(ODD_MAT)))]
        elif fault == "shape":
            v[k] = 0.3 * rng.standard_normal((draw(st.integers(0, 3)), draw(st.integers(0, 4))))
        elif fault == "empty A":                  # the campaign's lab file: A = [] with full B and C
            v.update(A=np.zeros((0, 0)), B=np.ones((3, 2 * p)), C=np.ones((p, 3)))
        elif fault == "number" and isinstance(v.get(k), np.ndarray) and v[k].size and v[k].dtype.kind == "f":
            v[k] = v[k].copy()
            v[k].flat[draw(st.integers(0, v[k].size - 1))] = draw(st.sampled_from(MAT_SPECIALS))
        elif fault == "rate":
            v["fs" if ours else "Ts"] = draw(st.sampled_from(MAT_RATES))
        elif fault == "kind":
            v["kind"] = draw(st.sampled_from(MAT_KINDS))
        elif fault == "names":
            key = draw(st.sampled_from(["inputs", "outputs"]))
            names = draw(st.sampled_from(MAT_NAMES if key == "inputs" else [["x_c"], ["x_c1", "x_c2"], [], ["x.c"]]))
            v[key] = np.array(names, dtype=object)[None, :] if names else np.zeros((0, 0))
        elif fault == "x0":
            v["x0"] = draw(st.sampled_from([np.zeros((n, 1)), np.ones((n, 1)), "abc", np.zeros((0, 0))]))
        elif fault == "format" and ours:
            v[draw(st.sampled_from(["format", "version"]))] = draw(st.sampled_from(["other", 3.0, 2.0, "1", True]))
    return v


def check_mat_controller(variables: dict):
    """A loaded ``.mat`` controller holds every numeric matrix of the file as the file holds it: a
    file matrix with entries is never dropped (``A = []`` with a full B), none is reshaped."""
    def check(cf):
        if (problem := check_controller(cf)):
            return problem
        for part in "ABCD":
            raw = variables.get(part)
            if not isinstance(raw, np.ndarray) or raw.dtype.kind not in "iuf":
                continue
            got = np.asarray(getattr(cf.system, part), dtype=float)
            if raw.size != got.size or (raw.size and raw.shape != got.shape):
                return f"{part}: the file holds {raw.shape}, the controller {got.shape}"
            if raw.size and not np.array_equal(raw.astype(float), got):
                return f"{part}: the values differ from the file's"
        return None
    return check


def mat_controller_case(variables: dict, workdir: Path) -> Outcome:
    import scipy.io

    path = workdir / "kmat.mat"
    scipy.io.savemat(path, variables)
    return run_case(lambda: read_controller(path), check_mat_controller(variables))


#: What an edit of the C pair puts in: at a number, other spellings the compiler reads otherwise
#: (or not at all); at a brace or comma of a matrix initializer, structure (text outside the rows,
#: a number too many, a comment hiding a brace); at a define's value, sizes and rates out of range;
#: anywhere, any of these and directives, trigraphs, splices, identifiers.
C_NUMBERS = ["1.0", "1.0f", "-", "+", "- -", "1_0", "1e300", "1e-320", "0x1p3", "010", "010.0", "85", "1e999", "nan",
             "inf", "1_0.5", ".5", "5.", "1e5", "1E+05f", "1.0L", "2.5", "-0.0", "1e-40f", "3.5e38f", "garbage"]
C_STRUCTURE = ["{", "}", ",", "1.0, ", "1.0, ", ", 7.0", ", 7.0", " 2.5,", "{ 1.0, ", "}, {", "/* }, { */",
               "/* }, { */", "/* ", " */", "// }\n", "garbage +", "{1.0, 2.0}", ",}", "{}", ";"]
C_DEFINES = ["600", "513", "512", "0", "1_0", "010", "1e300", "0.0", "-1", "abc", '"a.b"', '"??/"', '""', "1024",
             "2048.0", "2", "3", '"float"', '"double"']
C_ANY = C_NUMBERS + C_STRUCTURE + C_DEFINES + ["\n", " ", "\u00e9", "#define kf_D kf_A\n", "??/", "\\\n", '"', "'",
                                               "kf_D", "static const kf_real kf_D[1][2] = {{1.0, 2.0}};\n"]
_BRACE_EDIT = st.tuples(st.just("c"), st.just("brace"), st.floats(0, 1),
                        st.sampled_from(["insert", "insert", "replace", "delete"]), st.sampled_from(C_STRUCTURE))
C_EDIT = st.one_of(
    st.tuples(st.just("c"), st.just("number"), st.floats(0, 1), st.sampled_from(["replace", "replace", "insert"]),
              st.sampled_from(C_NUMBERS)),
    _BRACE_EDIT, _BRACE_EDIT,
    st.tuples(st.just("c"), st.just("outside"), st.floats(0, 1), st.just("insert"),
              st.sampled_from(["1.0, ", "-2.5, ", ", 7.0", ", -0.5"])),
    st.tuples(st.just("h"), st.just("define"), st.floats(0, 1), st.just("replace"), st.sampled_from(C_DEFINES)),
    st.tuples(st.sampled_from(["h", "c"]), st.just("char"), st.floats(0, 1),
              st.sampled_from(["insert", "replace", "delete"]), st.sampled_from(C_ANY)))
C_EDITS = st.lists(C_EDIT, min_size=1, max_size=2)
#: The valid exports the C mutations start from (static and dynamic, double and float, 1 and 2 actuators).
C_BASES = ("gain", "dynamic", "float", "two")


def c_base_pairs(directory: Path) -> dict:
    """``{base: (header text, source text)}`` of ``write_c`` exports named ``kf``."""
    from rths_design.io import write_c

    rng = np.random.default_rng(5)
    systems = {"gain": (control.ss([], [], [], [[85.697, -1.4506]], 1 / 1024), "double"),
               "dynamic": (control.ss(np.diag([0.5, -0.25]), rng.standard_normal((2, 2)), rng.standard_normal((1, 2)),
                                      rng.standard_normal((1, 2)), 1 / 1024), "double"),
               "float": (control.ss(np.diag([0.5, 0.9]), rng.standard_normal((2, 2)), rng.standard_normal((1, 2)),
                                    rng.standard_normal((1, 2)), 1 / 2048), "float"),
               "two": (control.ss([[0.5]], rng.standard_normal((1, 4)), rng.standard_normal((2, 1)),
                                  rng.standard_normal((2, 4)), 1 / 512), "double")}
    out = {}
    for base, (K, precision) in systems.items():
        w = write_c(K, directory / base, "kf", precision=precision, form="as-designed")
        out[base] = (w.header.read_text(), w.source.read_text())
    return out


def mutate_c(text: str, how: str, frac: float, op: str, payload: str) -> str:
    """``text`` with one edit at a number, a brace or comma (of a matrix initializer), a define's
    value, or any character."""
    inits = [m.span(1) for m in re.finditer(r"\] = (\{.*?\};)", text, re.S)]     # the matrices' initializers

    def inside(i):
        return any(a <= i < b for a, b in inits)
    if how == "number":
        spots = [m.span() for m in re.finditer(r"(?<![A-Za-z_])[0-9.][0-9.eE+\-]*f?", text) if inside(m.start())]
    elif how == "brace":
        spots = [m.span() for m in re.finditer(r"[{},]", text) if inside(m.start())]
    elif how == "outside":            # text beside the rows: "{ 1.0, {..}, {..} }", "{ {..}, {..}, 7.0 }"
        spots = [(a + 1, a + 1) if payload.endswith(", ") else (b - 2, b - 2) for a, b in inits]
    elif how == "define":
        spots = [m.span(1) for m in re.finditer(r"^#define \w+ (.+)$", text, re.M)]
    else:
        spots = [(int(frac * len(text)), int(frac * len(text)) + 1)]
    if not spots:
        return text
    a, b = spots[min(int(frac * len(spots)), len(spots) - 1)]
    return text[:a] + payload + text[a:] if op == "insert" else text[:a] + text[b:] if op == "delete" \
        else text[:a] + payload + text[b:]


@st.composite
def c_pair_mutations(draw):
    return draw(st.sampled_from(C_BASES)), draw(C_EDITS)


def c_pair_case(bases: dict, case, workdir: Path, compiler: bool = True) -> Outcome:
    """``read_c`` of a mutated export; when it reads, the matrices must be the ones the C compiler
    builds from the same files (a probe compiled against the source; a pair the compiler refuses
    is no silent result and is not compared)."""
    base, edits = case
    h_text, c_text = bases[base]
    for f, how, frac, op, payload in edits:
        if f == "h":
            h_text = mutate_c(h_text, how, frac, op, payload)
        else:
            c_text = mutate_c(c_text, how, frac, op, payload)
    d = workdir / "cpair"
    d.mkdir(exist_ok=True)
    write(d / "kf.h", h_text)
    write(d / "kf.c", c_text)
    o = run_case(lambda: read_c(d / "kf.h"), check_controller)
    if o.kind != "ok" or not compiler or CC is None:
        return o
    K, precision = o.value.system, o.value.design["precision"]
    parts = "ABCD" if K.nstates else "D"
    t0 = time.perf_counter()
    built = compiled_matrices(d, "kf", parts, must_compile=False)
    if built is None:
        return o
    for part in parts:
        M = np.asarray(getattr(K, part), dtype=float)
        if precision == "float":
            M = M.astype(np.float32).astype(float)
        if built[part].shape != M.shape or not np.array_equal(built[part], M):
            return Outcome("wrong", f"{part}: read {M.tolist()}, the compiler builds {built[part].tolist()}",
                           "read_c", o.elapsed + time.perf_counter() - t0)
    return o


# -- 5. partitions and uncertainty sets ----------------------------------------------------------

SWEEP = st.one_of(st.fixed_dictionaries({"start": VALUE, "stop": VALUE, "step": VALUE}),
                  st.fixed_dictionaries({"start": st.floats(0.1, 50), "stop": st.floats(0.1, 50),
                                         "step": st.sampled_from([0.5, -0.5, 1.0, 1e-300, 0.0, 1e308])}),
                  st.lists(st.one_of(st.floats(0.1, 50), VALUE), max_size=5), WEIRD)


@st.composite
def partition_documents(draw):
    family = draw(st.sampled_from(["table_7_1", "table_7_1", "two_floor", "explicit", "other", 7]))
    t = {"family": family}
    if family == "explicit":
        for side in ("numerical", "experimental"):
            if draw(st.integers(0, 9)):
                t[side] = {k: draw(st.one_of(st.floats(0, 1e4), st.floats(0, 1e4), VALUE,
                                             matrices(*(2 * [draw(st.integers(0, 2))]))))
                           for k in draw(st.lists(st.sampled_from(["M", "C", "K", "X"]), min_size=2, max_size=4,
                                                  unique=True))}
    else:
        keys = ["sweep", "show", "fs", "Me", "Ce", "Ke", "stiffness_ratio", "damping_ratio", "subtract_experimental",
                "Ks", "frame_mass", "frame_damping", "configurations_kg", "junk"]
        for k in draw(st.lists(st.sampled_from(keys), max_size=4, unique=True)):
            if k in ("sweep", "show"):
                t[k] = draw(SWEEP)
            elif k == "Ks":
                t[k] = draw(matrices(2, 2))
            elif k in ("frame_mass", "frame_damping"):
                t[k] = draw(st.lists(VALUE, max_size=3))
            elif k == "configurations_kg":
                t[k] = draw(st.one_of(matrices(None, 2), st.just([[8000, 8000]]), WEIRD))
            elif k == "subtract_experimental":
                t[k] = draw(st.one_of(st.booleans(), WEIRD))
            else:
                t[k] = draw(st.one_of(st.floats(1e-3, 1e4), VALUE))
    doc = {"partition": t}
    if draw(st.integers(0, 9)) == 0:
        doc[draw(st.sampled_from(["description", "junk"]))] = draw(WEIRD)
    return doc


def check_partition(spec) -> str | None:
    if spec.sweep.size > MAX_SWEEP_POINTS or not np.all(np.isfinite(spec.sweep)):
        return f"sweep of {spec.sweep.size} values, finite {np.all(np.isfinite(spec.sweep))}"
    for label, p in spec.shown:
        f = np.asarray(p.frequencies_hz)
        if not np.all(np.isfinite(f)):
            return f"{label}: natural frequencies {f}"
    return None


@st.composite
def uncertainty_documents(draw):
    kind = draw(st.sampled_from(["kp_family", "kp_family", "plants", "parametric", "parametric", "bad"]))
    t = {"kind": kind}
    if kind == "kp_family":
        for k in draw(st.lists(st.sampled_from(["kp_ratio", "points", "design_point"]), max_size=3, unique=True)):
            t[k] = draw({"kp_ratio": st.one_of(st.lists(st.floats(0.1, 3), min_size=2, max_size=2),
                                               st.lists(VALUE, max_size=3)),
                         "points": st.one_of(st.integers(-2, 12), WEIRD),
                         "design_point": st.one_of(st.booleans(), WEIRD)}[k])
    elif kind == "plants":
        t["files"] = draw(st.one_of(st.lists(st.sampled_from(
            ["member.toml", "missing.toml", ".", "member.json", str(SPRING), "../member.toml", "target.toml",
             "mimo.toml", "", "member"]), max_size=3), WEIRD))
    elif kind == "parametric":
        t["model"] = draw(st.sampled_from([str(ACTUATOR), str(SPRING), "missing.toml", "", str(ACTUATOR)]))
        t["params"] = draw(st.one_of(st.lists(st.sampled_from(list(ACTUATOR_KEYS + SPECIMEN_KEYS) + ["junk", ""]),
                                              min_size=1, max_size=3), WEIRD))
        for k in draw(st.lists(st.sampled_from(["bound", "samples", "seed"]), max_size=3, unique=True)):
            t[k] = draw({"bound": st.one_of(st.floats(0, 0.9), VALUE),
                         "samples": st.one_of(st.integers(-1, 30), st.sampled_from([0, True, 2.0, Big(4301)])),
                         "seed": st.one_of(st.integers(0, 2 ** 70), st.sampled_from([-1, True, Big(4301)]))}[k])
    if draw(st.integers(0, 3)) == 0:
        t["extra_delay_samples"] = draw(st.one_of(st.lists(st.integers(-1, 120), max_size=3), WEIRD))
    doc = {"uncertainty": t}
    for table, keys in (("requirements", ["nominal", "set", "delay", "junk"]),
                        ("constraints", ["max_tracking_error_pct", "min_margin", "max_hf_gain", "hf_band_hz",
                                         "stable_controller", "max_stroke_in", "max_velocity_in_s",
                                         "hardware_defaults", "junk"])):
        if draw(st.integers(0, 2)) == 0:
            doc[table] = {k: draw(st.one_of(st.floats(0.1, 50), st.booleans(), VALUE))
                          for k in draw(st.lists(st.sampled_from(keys), max_size=3, unique=True))}
    return doc


def check_uncertainty(s) -> str | None:
    if len(s.labels) != len(s.plants):
        return f"{len(s.labels)} labels for {len(s.plants)} plants"
    for lab, G in zip(s.labels, s.plants):
        if (p := _lti_problem(G, lab)):
            return p
    for k, v in {**s.requirements, **s.constraints}.items():
        if not isinstance(v, bool) and not math.isfinite(v):
            return f"{k} = {v}"
    return None


def partition_case(doc_and_form, workdir: Path) -> Outcome:
    doc, suffix, edits = doc_and_form
    text = to_json(doc) if suffix == ".json" else to_toml(doc)
    path = write(workdir / f"partition{suffix}", mutate(text, edits) if edits else text)
    return run_case(lambda: read_partition(path), check_partition)


def uncertainty_case(doc_and_form, workdir: Path) -> Outcome:
    doc, suffix, edits = doc_and_form
    text = to_json(doc) if suffix == ".json" else to_toml(doc)
    path = write(workdir / f"uncertainty{suffix}", mutate(text, edits) if edits else text)
    nominal = control.tf([2.59e9], [1.0, 6.12e2, 2.82e5, 4.59e7, 2.60e9])
    return run_case(lambda: read_uncertainty(path, nominal), check_uncertainty)


def files_of(docs):
    return st.tuples(docs, st.sampled_from([".toml", ".toml", ".json"]),
                     st.one_of(st.none(), st.none(), st.none(), EDITS))


# -- 6. command-line arguments -------------------------------------------------------------------

NUM_TEXT = ["1", "0", "-0", "-1", "1e308", "-1e308", "1e-320", "5e-324", "nan", "inf", "-inf", "1e400", "٣", "١٠٢٤",
            "１", "0x10", "1_0", " 2", "", "1.5", "9" * 5000, "1e-300", "NaN", "infinity", "+3", "2.5e2", "10",
            "4", "1024", "0.5"]
INT_TEXT = ["0", "1", "2", "3", "-1", "٣", "１", "1_0", "9" * 5000, "99999999999999999999", " 4", "", "2.0", "1e3",
            "10", "4"]


@st.composite
def cli_argvs(draw, workdir: Path):
    """``(argv, numeric values)`` for a fast command with fuzzed option values."""
    num = st.one_of(st.sampled_from(NUM_TEXT), st.floats(allow_nan=True).map(repr))
    outs = st.sampled_from([str(workdir / "o.json"), str(workdir / "no" / "dir" / "o.json"), str(workdir), "",
                            str(workdir / "o.unknown"), str(workdir / "ö€.json"), "/proc/o.json",
                            str(workdir / ("x" * 300 + ".json")), str(workdir / "o.mat"), str(workdir / "o.toml"),
                            str(workdir / "o.csv"), "-"])
    cmd = draw(st.sampled_from(["info", "info", "convert", "excite", "excite", "design", "pdc", "simulate",
                                "identify", "export", "nosuch"]))
    model = draw(st.sampled_from([str(SPRING), str(ACTUATOR), str(EXAMPLES / "two_floor_eq8_4.toml"),
                                  str(EXAMPLES / "target_eq6_16.toml"), str(workdir / "missing.toml"), str(workdir)]))
    argv, numeric = [cmd], []

    def opt(name, strategy):
        if draw(st.booleans()):
            v = draw(strategy)
            argv.extend([name, v] if draw(st.integers(0, 4)) else [f"{name}={v}"])
            if strategy is num or strategy is ints:
                numeric.append(v)

    ints = st.sampled_from(INT_TEXT)
    bands = st.one_of(st.tuples(num, num).map(":".join), st.sampled_from(["1:10", "10:1", "1", "::", "١:٣"]))
    if cmd == "info":
        argv.append(model)
        opt("--band", bands)
        opt("--json", outs)
    elif cmd == "convert":
        argv += [model, draw(outs)]
    elif cmd == "excite":
        argv += [model, "--out", draw(outs)]
        for name in ("--duration", "--fs", "--rms", "--noise"):
            opt(name, num)
        opt("--band", bands)
        opt("--actuator", ints)
        opt("--seed", ints)
    elif cmd == "design":
        argv += [model, "--method", draw(st.sampled_from(["none", "none", "inverse", "model-based"])),
                 "--out", draw(outs)]
        for name in ("--fs", "--bandwidth", "--rolloff", "--alpha", "--prewarp", "--filter-cutoff"):
            opt(name, num)
        opt("--filter-order", ints)
    elif cmd == "pdc":
        argv += [model, "--param", draw(st.sampled_from(["Kp", "beta_e", "k", "junk", "٣"])),
                 "--samples", draw(st.sampled_from(["5", "0", "-1", "٣", "1_0"]))]
        opt("--max-bound", num)
        opt("--steps", st.sampled_from(["0", "1", "3", "-1", "٣", "9" * 5000]))
        opt("--seed", ints)
        opt("--json", outs)
    elif cmd == "simulate":
        argv += [model, "--controller", str(workdir / "k0.json"), "--partition", str(PARTITION)]
        opt("--member", num)
        opt("--shown", ints)
        for name in ("--scale", "--noise-xm", "--noise-fm"):
            opt(name, num)
        opt("--delay", ints)
        opt("--seed", ints)
        opt("--csv", outs)
        opt("--motion", st.sampled_from(["el-centro", "missing.AT2", str(SPRING), "", "EL-CENTRO"]))
    elif cmd == "export":
        argv.append(draw(st.sampled_from([str(workdir / "k0.json"), str(workdir / "k.json"), str(SPRING),
                                          str(workdir / "missing.h"), str(workdir / "o.mat"), str(workdir)])))
        opt("--c", st.sampled_from([str(workdir / "cdir"), str(workdir / "k0.json"), "/proc/cdir", "",
                                    str(workdir / ("x" * 300)), str(workdir / "ö€")]))
        opt("--simulink", outs)
        opt("--name", st.sampled_from(["k", "int", "9x", "", "ö", "a" * 100, 'k; system("x")', "K_1"]))
        opt("--vars", st.sampled_from(["A=A", "A", "=", "A=Ak,A=B", "Ts=" + "x" * 300, "fs=fs,A=A"]))
        opt("--realization", st.sampled_from(["auto", "balanced", "schur", "as-designed", "bogus"]))
        if draw(st.booleans()):
            argv.append("--float")
    elif cmd == "identify":
        argv += [str(workdir / "r0.csv"), "--poles", draw(ints)]
        numeric.append(argv[-1])
        opt("--zeros", ints)
        opt("--delay", num)
        opt("--band", bands)
        opt("--nperseg", ints)
        opt("--fs", num)
        opt("--scale", st.sampled_from(["x_m=2", "x_m=٣", "x_m=nan", "x_m=0", "x_m=1e308", "q=1"]))
        opt("--columns", st.sampled_from(["x_c=x_c", "x_c=2", "x_c=٢", "x_c=99", "x_c=x_m", "t=1", "x_c=x_c,x_c=x_m",
                                          "x_m=x_m,x_c=x_c,x_m=x_c", "x_c=x_c,x_m=٣"]))
        opt("--units", st.sampled_from(["x_c=mm", "x_c=furlong", "t=ms", "x_c=ｍｍ", "x_c=mm,x_c=m", "x_m=in,x_m=in"]))
    if draw(st.integers(0, 9)) == 0:
        argv.insert(draw(st.integers(1, len(argv))), draw(st.sampled_from(["--", "-x", "--no-such", "--fs", "-"])))
    # keep the in-process runs small: a finite duration x rate beyond 1e7 samples is the limit probe's job
    d = _as_float(argv, "--duration", 60.0)
    f = _as_float(argv, "--fs", 1024.0)
    if cmd == "excite" and d is not None and f is not None and 1e6 < abs(d * f) < 1e300:
        argv += ["--duration", "0.5", "--fs", "1024"]       # the last one counts
    return argv, numeric


def _as_float(argv, name, default):
    val = default
    for i, a in enumerate(argv):
        if a == name and i + 1 < len(argv):
            val = argv[i + 1]
        elif a.startswith(name + "="):
            val = a.split("=", 1)[1]
    try:
        x = float(val)
    except (ValueError, TypeError):
        return None
    return x if math.isfinite(x) else None


# -- fixtures ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    """A folder with a designed controller (k.json), a plain one (k0.json), a record and member files."""
    d = tmp_path_factory.mktemp("fuzz")
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["design", str(SPRING), "--seed-settings", "--out", str(d / "k.json")]) == 0
        assert main(["design", str(SPRING), "--method", "none", "--out", str(d / "k0.json")]) == 0
        assert main(["excite", str(SPRING), "--out", str(d / "r0.csv"), "--duration", "0.5"]) == 0
    (d / "member.toml").write_text('[plant]\nnum = [2.0e9]\nden = [1.0, 612.0, 2.82e5, 4.59e7, 2.6e9]\n')
    (d / "member.json").write_text('{"plant": {"num": [1e9], "den": [1.0, 612.0, 2.82e5, 4.59e7, 2.6e9]}}')
    (d / "target.toml").write_text('[target]\nexpr = "60/s"\n')
    (d / "mimo.toml").write_text((EXAMPLES / "two_floor_eq8_4.toml").read_text())
    return d


@pytest.fixture(scope="module")
def controller_doc(workdir) -> dict:
    return json.loads((workdir / "k.json").read_text())


# -- the default suite ---------------------------------------------------------------------------

@settings(max_examples=200, suppress_health_check=HEALTH)
@given(case=system_files())
def test_system_files(case, workdir):
    assert_fine(system_case(*case, workdir), case)


@settings(max_examples=40, suppress_health_check=HEALTH)
@given(case=system_files())
def test_system_files_info(case, workdir):
    assert_fine(system_case(*case, workdir, cli=True), case)


@settings(max_examples=200, suppress_health_check=HEALTH)
@given(case=EXPRESSION_CASES)
def test_expressions(case, workdir):
    assert_fine(expression_case(case, workdir), case[0])


@settings(max_examples=40, suppress_health_check=HEALTH)
@given(case=EXPRESSION_CASES)
def test_expressions_in_files(case, workdir):
    assert_fine(expression_case(case, workdir, via_file=True), case[0])


@settings(max_examples=150, suppress_health_check=HEALTH)
@given(case=record_texts())
def test_records(case, workdir):
    assert_fine(record_case(case, workdir), (case[0], str(case[1])[:3000]))


@pytest.mark.parametrize("name, columns", [
    ("all-zero x_m", {"x_c": list(np.sin(np.arange(128) / 7.0)), "x_m": [0.0] * 128}),
    ("all-zero x_c", {"x_c": [0.0] * 128, "x_m": list(np.sin(np.arange(128) / 7.0))}),
    ("subnormal x_m", {"x_c": list(np.sin(np.arange(128) / 7.0)), "x_m": [1e-320] * 128}),
])
def test_records_diagnose(name, columns, workdir):
    assert_fine(diagnosis_case(columns, workdir), name)


@settings(max_examples=120, suppress_health_check=HEALTH)
@given(mutation=controller_mutations())
def test_controller_files(mutation, workdir, controller_doc):
    assert_fine(controller_case(controller_doc, mutation, workdir), mutation)


@settings(max_examples=25, suppress_health_check=HEALTH)
@given(mutation=controller_mutations())
def test_controller_files_simulate(mutation, workdir, controller_doc):
    assert_fine(controller_case(controller_doc, mutation, workdir, cli=True), mutation)


@pytest.fixture(scope="module")
def c_bases(workdir) -> dict:
    return c_base_pairs(workdir / "cbases")


@settings(max_examples=40, suppress_health_check=HEALTH)
@given(variables=mat_controllers())
def test_mat_controller_files(variables, workdir):
    assert_fine(mat_controller_case(variables, workdir), variables)


@settings(max_examples=40, suppress_health_check=HEALTH)
@given(case=c_pair_mutations())
def test_c_pair_files(case, workdir, c_bases):
    assert_fine(c_pair_case(c_bases, case, workdir), case)


@settings(max_examples=30, suppress_health_check=HEALTH)
@given(case=simulink_structs())
def test_simulink_records(case, workdir):
    assert_fine(simulink_case(case, workdir), case)


@settings(max_examples=30, suppress_health_check=HEALTH)
@given(case=tdms_files())
def test_tdms_records(case, workdir):
    assert_fine(tdms_case(case, workdir), case)


@settings(max_examples=120, suppress_health_check=HEALTH)
@given(case=files_of(partition_documents()))
def test_partition_files(case, workdir):
    assert_fine(partition_case(case, workdir), case)


@settings(max_examples=80, suppress_health_check=HEALTH)
@given(case=files_of(uncertainty_documents()))
def test_uncertainty_files(case, workdir):
    assert_fine(uncertainty_case(case, workdir), case)


@settings(max_examples=80, suppress_health_check=HEALTH)
@given(data=st.data())
def test_cli_arguments(data, workdir):
    argv, numeric = data.draw(cli_argvs(workdir))
    assert_fine(run_cli(argv, workdir, numeric), argv)


# -- one case per category at a limit, in subprocesses ---------------------------------------------

def _long_expression() -> str:
    head = "(" * 59 + "s" + ")" * 59 + " + 1.5 s^64"
    body = head + " + 2.5 s^3" * ((20000 - len(head) - 4) // 10)
    return body + " + 1" + " " * (20000 - len(body) - 4)


def _two_floor_sweep() -> str:
    step = -(8000 - 1) / (MAX_SWEEP_POINTS - 1)
    return f'[partition]\nfamily = "two_floor"\nsweep = {{start = 8000, stop = 1, step = {step!r}}}\n'


#: name -> (kind, file name, content (a callable), CLI argv or a size)
LIMIT_PROBES = {
    "system: coefficient plant of degree 10,000 (info)":
        ("cli", "plant.toml", lambda: "[plant]\nnum = [1.0]\nden = [" + ", ".join(["1.0"] * 10001) + "]\n",
         ["info", "{f}"]),
    "expression: 20,000 characters, 59 parentheses deep":
        ("expr", None, _long_expression, None),
    "records: 10^6 rows":
        ("record", "big.csv", lambda: "t,x_c,x_m\n" + "".join(f"{i / 1024!r},{i % 7},{i % 5}\n"
                                                               for i in range(10 ** 6)), None),
    "controller: 1,000 states":
        ("controller", "k.json", None, 1000),
    "partition: a sweep of MAX_SWEEP_POINTS two-floor members":
        ("partition", "p.toml", _two_floor_sweep, None),
    "uncertainty: 100,000 parametric samples":
        ("uncertainty", "u.toml", lambda: f'[uncertainty]\nkind = "parametric"\nmodel = "{ACTUATOR}"\n'
                                          'params = ["Kp"]\nsamples = 100000\n', None),
    "cli: excite --duration 1e6 --fs 1e6":
        ("cli", None, None, ["excite", str(SPRING), "--out", "{d}/r.csv", "--duration", "1e6", "--fs", "1e6"]),
}


def run_limit_probe(name: str, workdir: Path) -> Outcome:
    """One limit probe, in this process (the subprocess of :func:`limit_probes` calls it)."""
    kind, fname, content, extra = LIMIT_PROBES[name]
    f = write(workdir / fname, content()) if fname and content is not None else None
    if kind == "cli":
        return run_cli([a.format(f=f, d=workdir) for a in extra], workdir)
    if kind == "expr":
        text = content()
        return run_case(lambda: parse_delayed(text), check_expression(text, None, None))
    if kind == "record":
        return run_case(lambda: read_record(f), check_record(None, False))
    if kind == "controller":
        n = extra
        rng = np.random.default_rng(0)
        doc = {"format": "rths-design.controller", "version": 1, "kind": "none", "fs": 1024.0,
               "inputs": ["x_d", "x_m"], "outputs": ["x_c"], "A": (np.eye(n) * 0.5).tolist(),
               "B": rng.standard_normal((n, 2)).tolist(), "C": rng.standard_normal((1, n)).tolist(),
               "D": [[1.0, -1.0]], "design": {}}
        f = write(workdir / fname, json.dumps(doc))
        return run_case(lambda: read_controller(f), check_controller)
    if kind == "partition":
        return run_case(lambda: read_partition(f), check_partition)
    nominal = control.tf([2.59e9], [1.0, 6.12e2, 2.82e5, 4.59e7, 2.60e9])
    return run_case(lambda: read_uncertainty(f, nominal), check_uncertainty)


def probe_main(name: str, workdir: str) -> None:
    """The subprocess of a limit probe: a 3 GiB memory cap, a watchdog, one JSON line on stdout."""
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
    t0 = time.perf_counter()

    def watchdog():
        print(json.dumps({"kind": "hang", "detail": f"no answer in {time.perf_counter() - t0:.1f} s",
                          "where": "watchdog", "elapsed": time.perf_counter() - t0}), flush=True)
        os._exit(0)

    timer = threading.Timer(TIME_LIMIT + 2.0, watchdog)
    timer.daemon = True
    timer.start()
    o = run_limit_probe(name, Path(workdir))
    print(json.dumps({"kind": o.kind, "detail": o.detail, "where": o.where, "elapsed": o.elapsed}), flush=True)
    os._exit(0)


_PROBE_CODE = "import sys; sys.path.insert(0, {tests!r}); import test_fuzz; test_fuzz.probe_main({name!r}, {work!r})"


@pytest.fixture(scope="module", autouse=True)
def limit_probes(tmp_path_factory):
    """Start every limit probe in the background when the module starts (they share the cores)."""
    procs = {}
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    for i, name in enumerate(LIMIT_PROBES):
        d = tmp_path_factory.mktemp(f"probe{i}")
        code = _PROBE_CODE.format(tests=str(Path(__file__).parent), name=name, work=str(d))
        procs[name] = (subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        text=True, cwd=d, env=env, start_new_session=True), time.monotonic())
    yield procs
    for p, _ in procs.values():
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


@pytest.mark.parametrize("name", list(LIMIT_PROBES))
def test_limit_probes(name, limit_probes):
    proc, started = limit_probes[name]
    budget = TIME_LIMIT + 60.0      # the imports and the file of a subprocess on a busy machine, the case
    try:
        out, err = proc.communicate(timeout=max(1.0, started + budget - time.monotonic()))
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        pytest.fail(f"{name}: no answer within {budget:g} s (hang)")
    lines = out.strip().splitlines()
    assert lines and proc.returncode == 0, f"{name}: exit {proc.returncode}: {err[-1500:]}"
    o = Outcome(**json.loads(lines[-1]))
    assert_fine(o, name)


# -- the campaign --------------------------------------------------------------------------------

@dataclass
class Tally:
    tried: int = 0
    counts: dict = field(default_factory=dict)
    failures: dict = field(default_factory=dict)      # fingerprint -> [count, shortest reproducer]

    def add(self, o: Outcome, case) -> None:
        self.tried += 1
        self.counts[o.kind] = self.counts.get(o.kind, 0) + 1
        if o.detail.startswith("Traceback"):
            self.counts["tracebacks"] = self.counts.get("tracebacks", 0) + 1
        if o.bad:
            r = repr(case)
            r = r if len(r) < 3000 else r[:3000] + "..."
            entry = self.failures.setdefault(o.key(), [0, r, o.detail[:300]])
            entry[0] += 1
            if len(r) < len(entry[1]):
                entry[1], entry[2] = r, o.detail[:300]


CAMPAIGN_SHARES = {"system": 0.25, "system_info": 0.05, "expression": 0.25, "expression_file": 0.03,
                   "record": 0.15, "controller": 0.09, "controller_simulate": 0.005, "partition": 0.08,
                   "uncertainty": 0.04, "cli": 0.055, "diagnose": 0.0001, "controller_mat": 0.02, "controller_c": 0.02,
                   "record_simulink": 0.015, "record_tdms": 0.015}


def _campaign_of(strategy, runner, tally: Tally, n: int):
    """A hypothesis run of ``n`` cases that only counts (generation phase only: nothing to shrink)."""
    @settings(max_examples=n, phases=[Phase.generate], suppress_health_check=HEALTH)
    @given(case=strategy)
    def campaign(case):
        tally.add(runner(case), case)
    return campaign


@pytest.mark.slow
def test_campaign(workdir, controller_doc, c_bases, tmp_path):
    total = int(os.environ.get("FUZZ_CASES", 10 ** 5))
    tallies = {k: Tally() for k in CAMPAIGN_SHARES}
    runners = {
        "system": (system_files(), lambda c: system_case(*c, workdir)),
        "system_info": (system_files(), lambda c: system_case(*c, workdir, cli=True)),
        "expression": (EXPRESSION_CASES, lambda c: expression_case(c, workdir)),
        "expression_file": (EXPRESSION_CASES, lambda c: expression_case(c, workdir, via_file=True)),
        "record": (record_texts(), lambda c: record_case(c, workdir)),
        "controller": (controller_mutations(), lambda c: controller_case(controller_doc, c, workdir)),
        "controller_simulate": (controller_mutations(), lambda c: controller_case(controller_doc, c, workdir, True)),
        "partition": (files_of(partition_documents()), lambda c: partition_case(c, workdir)),
        "uncertainty": (files_of(uncertainty_documents()), lambda c: uncertainty_case(c, workdir)),
        "cli": (cli_argvs(workdir), lambda c: run_cli(c[0], workdir, c[1])),
        "controller_mat": (mat_controllers(), lambda c: mat_controller_case(c, workdir)),
        "controller_c": (c_pair_mutations(), lambda c: c_pair_case(c_bases, c, workdir)),
        "record_simulink": (simulink_structs(), lambda c: simulink_case(c, workdir)),
        "record_tdms": (tdms_files(), lambda c: tdms_case(c, workdir)),
        "diagnose": (st.sampled_from([{"x_c": [0.0] * 128, "x_m": [0.0] * 128},
                                      {"x_c": [1e300] * 128, "x_m": [1e300] * 128},
                                      {"x_c": list(np.sin(np.arange(128.0))), "x_m": [-0.0] * 128}]),
                     lambda c: diagnosis_case(c, workdir)),
    }
    started = time.perf_counter()
    for cat, (strategy, runner) in runners.items():
        n = max(3, int(total * CAMPAIGN_SHARES[cat]))

        _campaign_of(strategy, runner, tallies[cat], n)()
    report = {"cases": sum(t.tried for t in tallies.values()), "seconds": round(time.perf_counter() - started, 1),
              "categories": {k: {"tried": t.tried, **t.counts,
                                 "internal_errors": t.counts.get("internal", 0), "hangs": t.counts.get("hang", 0),
                                 "wrong_results": t.counts.get("wrong", 0),
                                 "tracebacks": t.counts.get("tracebacks", 0)} for k, t in tallies.items()},
              "failures": {k: {"category": cat, "count": v[0], "reproducer": v[1], "detail": v[2]}
                           for cat, t in tallies.items() for k, v in t.failures.items()}}
    out = Path(os.environ.get("FUZZ_REPORT") or tmp_path / "fuzz_campaign.json")
    out.write_text(json.dumps(report, indent=2, ensure_ascii=False) + "\n")
    print(f"\nfuzz campaign: {report['cases']} cases in {report['seconds']} s, report {out}")
    for k, v in report["categories"].items():
        print(f"  {k:20s} {v}")
    for k, v in report["failures"].items():
        print(f"  [{v['category']}] x{v['count']}: {k}")
    assert report["cases"] >= min(total, 10 ** 5) * 0.99
    assert not report["failures"], f"{len(report['failures'])} distinct failures, see {out}"
