"""The grammar :func:`rths_design.io.read_c` reads: the C pair of ``rths-design export --c``.

Private to :mod:`rths_design.io.ccode`. Comments are removed first, as the compiler's translation
phase 3 does (a comment is one space); then the text is cut into C preprocessing tokens (a number
is a preprocessing number, ``1_0`` one token, as the compiler cuts it). The header's directives
must be the guard and ``#define <NAME>_<KEY> <one token>`` of the keys :func:`~rths_design.io.write_c`
writes, and ``typedef double|float <name>_real;``; the source's only directives are its two
includes. Each matrix is ``static const <name>_real <name>_<X>[r][k] = { {n, ..}, .. };`` with
exactly r rows of k numbers: a floating constant (ASCII digits with a point or an exponent, an
``f`` suffix only in a float file), optionally after one sign; C's trailing commas are allowed.
Anything else is refused, naming the file and the symbol or line: text the reader skipped could
change what the compiler builds (``{1.0, {85.7, -1.45}}`` is a 1x2 ``{1.0, 85.7}`` to the compiler).
Nothing is compiled, included or evaluated.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..exceptions import FileFormatError
from ._files import read_bytes
from ._validate import Validator, check_digits

__all__ = ["header", "matrices", "count", "string", "number", "overflows_float", "FLOAT", "TYPES", "HEADER_KEYS"]

TYPES = ("double", "float")

_COMMENTS = re.compile(r'"(?:[^"\\\n]|\\.)*"|\'(?:[^\'\\\n]|\\.)*\'|/\*.*?\*/|//[^\n]*|/\*', re.S)
_TOKEN = re.compile(r"""(?P<space>[ \t\n\f\v]+)
                      |(?P<string>"(?:[^"\\\n]|\\.)*")
                      |(?P<number>\.?[0-9](?:[eEpP][+-]|[0-9A-Za-z_.])*)
                      |(?P<name>[A-Za-z_][A-Za-z0-9_]*)
                      |(?P<punct>.)""", re.X | re.S)
FLOAT = re.compile(r"(?:(?:[0-9]+\.[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[0-9]+[eE][+-]?[0-9]+)([fF]?)\Z", re.A)
_COUNT = re.compile(r"(?:0|[1-9][0-9]*)\Z", re.A)
_STRING = re.compile(r'"((?:[^"\\]|\\\?)*)"\Z')
#: The header's defines (``<NAME>_<KEY>``), every one of which write_c writes.
HEADER_KEYS = ("NSTATES", "NACT", "NIN", "FS", "TS", "KIND", "REALIZATION", "PRECISION", "SIGNALS")


def _text(path: Path, what: str) -> str:
    try:
        text = read_bytes(path).decode("ascii")
    except UnicodeDecodeError:
        raise FileFormatError(str(path), None, f"is not an ASCII C {what} written by rths-design export") from None
    check_digits(path, text)
    text = text.replace("\r\n", "\n")
    if "\\\n" in text or re.search(r"\?\?[=/'()!<>-]", text) or "\r" in text:
        raise FileFormatError(str(path), None, "holds a line continuation, a trigraph or a carriage return, which "
                                               "rths-design export does not write")
    return text


def _tokens(path: Path, text: str) -> list:
    """``[(kind, text, line)]`` of the C text without comments and white space."""
    def blank(m):
        if m.group(0) == "/*":
            raise FileFormatError(str(path), f"line {text.count(chr(10), 0, m.start()) + 1}", "opens a comment that "
                                                                                              "is never closed")
        return m.group(0) if m.group(0)[0] in "\"'" else " " + "\n" * m.group(0).count("\n")
    code = _COMMENTS.sub(blank, text)
    out, line = [], 1
    for m in _TOKEN.finditer(code):
        if m.lastgroup != "space":
            out.append((m.lastgroup, m.group(0), line))
        line += m.group(0).count("\n")
    return out


def _lines(tokens: list) -> list:
    """The tokens grouped by line (a directive is one line)."""
    rows: dict = {}
    for t in tokens:
        rows.setdefault(t[2], []).append(t)
    return list(rows.values())


def header(h: Path, name: str) -> tuple[dict, str]:
    """``({KEY: value token}, typedef'd type)`` of the header, its directives checked."""
    up = name.upper()
    defs: dict = {}
    toks = _tokens(h, _text(h, "header"))
    code = []
    for line in _lines(toks):
        if line[0][1] != "#":
            code += line
            continue
        words = [t[1] for t in line[1:]]
        key = f"line {line[0][2]}"
        if words in (["ifndef", f"{up}_H"], ["define", f"{up}_H"], ["endif"]):
            continue
        if len(words) == 3 and words[0] == "define" and words[1].startswith(f"{up}_") \
                and words[1][len(up) + 1:] in HEADER_KEYS:
            k = words[1][len(up) + 1:]
            if k in defs:
                raise FileFormatError(str(h), words[1], "is defined twice")
            defs[k] = (line[3][0], words[2])
            continue
        raise FileFormatError(str(h), key, f"holds the directive {' '.join(['#'] + words)[:60]!r}, which is not one "
                                           f"rths-design export writes for {name}")
    real = None
    for i in range(len(code) - 3):
        if [t[1] for t in code[i:i + 4:3]] == ["typedef", ";"] and code[i + 2][1] == f"{name}_real":
            real = code[i + 1][1]
    if real not in TYPES:
        raise FileFormatError(str(h), f"{name}_real", "must be declared 'typedef double' or 'typedef float'")
    return defs, real


def count(v: Validator, defs: dict, key: str, up: str, lo: int, hi: int) -> int:
    kind, text = defs[key]
    if kind != "number" or not _COUNT.match(text):
        raise v.fail(f"{up}_{key}", f"must be a whole number in decimal digits, got {text[:40]!r}")
    n = int(text)
    if not lo <= n <= hi:
        raise v.fail(f"{up}_{key}", f"is {n} (at most {hi})" if n > hi else f"is {n} (at least {lo})")
    return n


def string(v: Validator, defs: dict, key: str, up: str) -> str:
    kind, text = defs[key]
    m = _STRING.match(text) if kind == "string" else None
    if m is None:
        raise v.fail(f"{up}_{key}", f"must be a string without escapes other than \\?, got {text[:40]!r}")
    return m.group(1).replace("\\?", "?")


def number(v: Validator, text: str, key: str, precision: str) -> float:
    """The value of one floating constant of the grammar (checked like a JSON number)."""
    m = FLOAT.match(text)
    if m is None:
        raise v.fail(key, f"holds {text[:40]!r}, which is not a floating constant (digits with a point or an "
                          "exponent)")
    if m.group(1) and precision != "float":
        raise v.fail(key, f"holds {text[:40]!r}: a float constant in a double file (the compiler rounds it)")
    x = v.number(float(text[:len(text) - len(m.group(1))]), key)
    if precision == "float" and overflows_float(x):
        raise v.fail(key, f"holds {text[:40]!r}, beyond the single-precision range")
    return x


def overflows_float(x) -> bool:
    """True when ``x`` (a number or an array) rounds to an infinity in single precision."""
    with np.errstate(over="ignore"):
        return bool(np.any(np.isinf(np.asarray(x, dtype=np.float32))))


def _initializer(v: Validator, toks: list, i: int, key: str, shape: tuple, precision: str) -> tuple:
    """``(matrix, index after the ';')`` of ``{ {n, ..}, .. };`` starting at ``toks[i]``."""
    def at(j):
        return toks[j][1] if j < len(toks) else "the end of the file"

    def expect(j, what):
        if at(j) != what:
            raise v.fail(key, f"the initializer holds {at(j)[:40]!r} where {what!r} belongs (line "
                              f"{toks[min(j, len(toks) - 1)][2]}): only numbers, commas and braces")
        return j + 1

    rows: list = []
    j = expect(i, "{")
    while True:
        j = expect(j, "{")
        row = []
        while True:
            sign = ""
            if at(j) in "+-" and j < len(toks):
                sign, j = at(j), j + 1
            if j >= len(toks) or toks[j][0] != "number":
                raise v.fail(key, f"the initializer holds {at(j)[:40]!r} where a number belongs (line "
                                  f"{toks[min(j, len(toks) - 1)][2]})")
            x = number(v, toks[j][1], f"{key}[{len(rows)}][{len(row)}]", precision)
            row.append(-x if sign == "-" else x)
            j += 1
            if at(j) == "," and at(j + 1) == "}":
                j += 1                                  # C allows a trailing comma
            if at(j) == "}":
                break
            j = expect(j, ",")
        rows.append(row)
        j += 1
        if at(j) == "," and at(j + 1) == "}":
            j += 1
        if at(j) == "}":
            break
        j = expect(j, ",")
    j = expect(j + 1, ";")
    counts = sorted({len(r) for r in rows})
    if len(rows) != shape[0] or counts != [shape[1]]:
        raise v.fail(key, f"holds {len(rows)} row(s) of {', '.join(map(str, counts))} number(s); it is declared "
                          f"{shape[0]}x{shape[1]}")
    return np.array(rows, dtype=float).reshape(shape), j


def matrices(c: Path, name: str, shapes: dict, precision: str) -> dict:
    v = Validator(str(c))
    toks = _tokens(c, _text(c, "source"))
    found: dict = {}
    for line in _lines(toks):
        if line[0][1] == "#" and [t[1] for t in line[1:]] not in (["include", "<", "string", ".", "h", ">"],
                                                                  ["include", f'"{name}.h"']):
            raise v.fail(f"line {line[0][2]}", f"holds the directive {' '.join(t[1] for t in line)[:60]!r}, which "
                                               "is not one rths-design export writes")
    i = 0
    while i < len(toks):
        words = [t[1] for t in toks[i:i + 4]]
        if words[:2] != ["static", "const"] or len(words) < 4 or words[3][:len(name) + 1] != f"{name}_" \
                or words[3][len(name) + 1:] not in ("A", "B", "C", "D"):
            i += 1
            continue
        part, key = words[3][-1], words[3]
        if words[2] != f"{name}_real":
            raise v.fail(key, f"is declared {words[2]!r}, not {name}_real")
        dims = [t[1] for t in toks[i + 4:i + 11]]
        if len(dims) < 7 or dims[0::3][:2] != ["[", "["] or dims[2::3][:2] != ["]", "]"] or dims[6] != "=" \
                or not all(_COUNT.match(d) for d in dims[1::3][:2]):
            raise v.fail(key, f"is not declared as {key}[rows][columns] = {{...}}")
        shape = (int(dims[1]), int(dims[4]))
        if part in found:
            raise v.fail(key, "is defined twice")
        if shape != shapes[part]:
            raise v.fail(key, f"is {shape[0]}x{shape[1]}, the header says {shapes[part][0]}x{shapes[part][1]}")
        found[part], i = _initializer(v, toks, i + 11, key, shape, precision)
    return found


