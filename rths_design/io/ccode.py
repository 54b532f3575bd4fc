"""C99 code of a linear controller for a real-time target, and reading it back.

docs/interfaces.md section 2b. :func:`write_c` writes ``<name>.h`` and ``<name>.c``:

- static state, no allocation, no library call beyond ``<string.h>`` (``memset``,
  ``memcpy``); ``<name>_init()``, ``<name>_reset()`` (state to zero) and
  ``<name>_step(x_d, x_m, x_c)`` once per tick at the rate in the header;
- the header states the rate, the signal order, the kind, the realization and its predicted
  rounding error, and defines ``<NAME>_NSTATES``, ``<NAME>_NACT``, ``<NAME>_FS``,
  ``<NAME>_TS``, ``<NAME>_KIND``, ``<NAME>_REALIZATION`` and the type ``<name>_real``
  (``double``, or ``float`` with ``precision="float"``);
- the step computes each output and then each state update as one sum, the terms in the order
  ``C x`` then ``D u`` (``A x`` then ``B u``) with ``u = [x_d; x_m]``: the arithmetic of the
  toolbox's own step (:func:`rths_design.lti.dlsim`), so that double-precision code repeats it
  to rounding;
- the matrices are written in the realization of :func:`rths_design.synthesis.realize`
  (``"auto"``: the smallest predicted single-precision error), with every digit (the shortest
  decimal that rounds back to the same double or float).

:func:`read_c` reads such a pair back (either file; the other must sit next to it) with one fixed,
strict grammar (:mod:`rths_design.io._cgrammar`: comments removed first, then C tokens; only
numbers, commas and braces inside a matrix) and validates it as a JSON controller file is; it does
not compile, include or evaluate anything. The writer is safe by construction: every name from a
file reaches the code only through :func:`c_identifier`, comments and string literals, never a
``*/``, ``/*``, trigraph or line splice.
"""

from __future__ import annotations

import math
import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np

from ..exceptions import FileFormatError, InputError
from ..signals import controller_signal_names
from ._cgrammar import FLOAT, HEADER_KEYS, count, header, matrices, number, overflows_float, string
from ._files import atomic_write, check_writable
from ._validate import MAX_CHANNELS, MAX_STATES, Validator
from .controller import ControllerFile, linear_controller

__all__ = ["CExport", "write_c", "read_c", "c_identifier", "c_outputs", "harness_source", "PRECISIONS"]

PRECISIONS = ("double", "float")
def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("rths-design")
    except PackageNotFoundError:       # running from a source tree that is not installed
        return "(source tree)"


_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}\Z")
#: Prefixes C99 reserves for <string.h>, which the source includes (7.26.11): ``memo_init`` could clash.
_RESERVED = re.compile(r"(?:str|mem|wcs)[a-z]")
_C_KEYWORDS = frozenset("""auto break case char const continue default do double else enum extern float for goto if
inline int long register restrict return short signed sizeof static struct switch typedef union unsigned void
volatile while _Bool _Complex _Imaginary""".split())


@dataclass(frozen=True)
class CExport:
    """What :func:`write_c` wrote.

    Attributes
    ----------
    header, source : Path
        ``<name>.h`` and ``<name>.c``.
    name : str
        The C prefix.
    precision : str
        ``"double"`` or ``"float"``.
    realization : rths_design.synthesis.Realization
        The form written and its predicted rounding errors.

    Examples
    --------
    >>> import control, tempfile
    >>> K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    >>> out = write_c(K, tempfile.mkdtemp(), "k1", precision="float")
    >>> out.name, out.precision, out.describe().split(";")[0]
    ('k1', 'float', '1 states, 1 actuator(s), float')
    """

    header: Path
    source: Path
    name: str
    precision: str
    realization: object

    def describe(self) -> str:
        """One line for the CLI."""
        S = self.realization.system
        return (f"{S.nstates} states, {S.noutputs} actuator(s), {self.precision}; {self.realization.describe()}")


def c_identifier(name: str, what: str = "name") -> str:
    """``name`` if it is a C prefix that makes every symbol of :func:`write_c` legal, else an error.

    **Decision**: a letter, then letters, digits or ``_``, at most 63 characters, not a keyword. A
    leading ``_`` is refused because the header's macros are the name in capitals: ``_k`` gives
    ``_K_NSTATES`` and ``_`` gives the type ``__real`` (a GCC keyword), identifiers C reserves
    (C99 7.1.3); so are the ``str``, ``mem`` and ``wcs`` prefixes followed by a lowercase letter
    (reserved for ``<string.h>``, which the source includes).

    Parameters
    ----------
    name : str
    what : str
        What to call it in the message (an argument, ``--name``).

    Returns
    -------
    str

    Raises
    ------
    InputError
        Not an identifier.

    Examples
    --------
    >>> c_identifier("siso_eq6_17")
    'siso_eq6_17'
    >>> c_identifier("_")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.InputError: name must be a C identifier (a letter, then letters, ...), got '_'
    """
    if not isinstance(name, str) or not _IDENT.match(name) or name in _C_KEYWORDS or _RESERVED.match(name):
        raise InputError(f"{what} must be a C identifier (a letter, then letters, digits or _; at most 63; not a "
                         f"keyword; not starting with str, mem or wcs and a lowercase letter), got {name!r}")
    return name


def _literal(v: float, precision: str) -> str:
    """The shortest decimal that reads back as the same double (or float, with the ``f`` suffix)."""
    return _float_literal(v) if precision == "float" else repr(float(v))


def _float_literal(v: float) -> str:
    s = str(np.float32(v))
    if not any(c in s for c in ".e"):
        s += ".0"
    return s + "f"


def _array(name: str, M: np.ndarray, precision: str, ctype: str) -> str:
    rows = []
    for row in M:
        rows.append("    {" + ", ".join(_literal(v, precision) for v in row) + "}")
    return f"static const {ctype} {name}[{M.shape[0]}][{M.shape[1]}] = {{\n" + ",\n".join(rows) + "\n};\n"


def _comment_line(s: str) -> str:
    """``s`` safe inside a one-line C comment by construction: printable ASCII only (a line break
    must not end the comment), no ``*/`` (it would end it), no ``/*`` (``-Wcomment``), no ``??``
    (a trigraph under ``-std=c99``: ``??/`` is a backslash) and no backslash (a line splice)."""
    text = "".join(ch if (ch.isascii() and ch.isprintable()) else "_" for ch in str(s)).replace("\\", "/")
    for pair in ("*/", "/*", "??"):
        while pair in text:
            text = text.replace(pair, pair[0] + "_" + pair[1])
    return text


def write_c(controller, directory, name: str, *, precision: str = "double", form: str = "auto",
            kind: str | None = None, source: str | None = None) -> CExport:
    """Write the C99 pair ``<directory>/<name>.h`` and ``<name>.c`` of a linear controller.

    Parameters
    ----------
    controller : control.StateSpace or ControllerFile or rths_design.compensators.Controller
        A discrete linear controller ``[x_d; x_m] -> x_c``. A compensator that exists only as
        Python code (adaptive or nonlinear: its ``linear`` is None) is refused.
    directory : str or Path
        Created if missing; the two files are written atomically.
    name : str
        The C prefix of every symbol (:func:`c_identifier`).
    precision : {"double", "float"}
    form : {"auto", "balanced", "schur", "as-designed"}
        The realization (:func:`rths_design.synthesis.realize`).
    kind, source : str, optional
        The controller kind and where it came from, for the header (default: the file's).

    Returns
    -------
    CExport

    Raises
    ------
    InputError
        A continuous, non-linear or wrongly shaped controller, a bad name or precision, a
        directory that cannot be made, or an output in the way (a directory, a FIFO): both
        outputs are checked before either is written, and a failed second write restores the
        first file.

    Examples
    --------
    >>> import control, os, tempfile
    >>> K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    >>> out = write_c(K, tempfile.mkdtemp(), "k1")
    >>> out.header.name, out.source.name, out.realization.form in ("balanced", "schur", "as-designed")
    ('k1.h', 'k1.c', True)
    >>> read_c(out.header).system.nstates
    1
    """
    from ..synthesis.realization import realize  # here: reading files does not load the synthesis

    if precision not in PRECISIONS:
        raise InputError(f"precision must be 'double' or 'float', got {precision!r}")
    c_outputs(directory, name)                   # both outputs checked before the work
    K, kind, fs = linear_controller(controller, kind)
    real = realize(K, form)
    S = real.system
    n, p = S.nstates, S.noutputs
    m = 2 * p
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (S.A, S.B, S.C, S.D))
    for M, part in ((A, "A"), (B, "B"), (C, "C"), (D, "D")):     # finite: realize checked them
        if precision == "float" and overflows_float(M):
            raise InputError(f"controller matrix {part} overflows single precision")
    up = name.upper()
    ctype = f"{name}_real"
    d_in, d_out = controller_signal_names(p)
    try:
        Path(directory).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{directory}: cannot make the directory ({exc.strerror or exc})") from None
    h, c = c_outputs(directory, name)            # again: now that the directory exists
    where = _comment_line(source or "the toolbox's library")
    version = _comment_line(_version())
    head = [
        f"/* {name}.h: a discrete-time controller for a real-time target, written by rths-design {version}",
        f" * from {where}. Do not edit: export the controller again.",
        " *",
        f" * kind {_comment_line(kind)}; {n} states; {p} actuator(s); fs = {fs!r} Hz (call {name}_step once per tick).",
        f" * inputs  (in): x_d[0..{p - 1}] = {', '.join(d_in[:p])} (desired displacement),",
        f" *               x_m[0..{p - 1}] = {', '.join(d_in[p:])} (measured displacement)",
        f" * outputs (in): x_c[0..{p - 1}] = {', '.join(d_out)} (command to the actuator's inner loop)",
        " *   s[k+1] = A s[k] + B u[k],  x_c[k] = C s[k] + D u[k],  u = [x_d; x_m]",
        f" * {_comment_line(real.describe())};",
        f" *   transformation from the designed matrices conditioned at {real.condition:.3g}; in double its outputs",
        f" *   differ from theirs by {real.deviation:.2g} of the largest command (reference inputs of realize()).",
        f" * precision: {precision}. Start with {name}_init(); {name}_reset() sets the state to zero.",
        " */",
        f"#ifndef {up}_H",
        f"#define {up}_H",
        "",
        f"#define {up}_NSTATES {n}",
        f"#define {up}_NACT {p}",
        f"#define {up}_NIN {m}",
        f"#define {up}_FS {fs!r}",
        f"#define {up}_TS {1.0 / fs!r}",
        f'#define {up}_KIND "{_c_string(kind)}"',
        f'#define {up}_REALIZATION "{real.form}"',
        f'#define {up}_PRECISION "{precision}"',
        f'#define {up}_SIGNALS "{",".join(d_in)} -> {",".join(d_out)}"',
        "",
        f"typedef {precision} {ctype};",
        "",
        f"void {name}_init(void);",
        f"void {name}_reset(void);",
        f"void {name}_step(const {ctype} x_d[{up}_NACT], const {ctype} x_m[{up}_NACT], {ctype} x_c[{up}_NACT]);",
        "",
        f"#endif /* {up}_H */",
        "",
    ]
    body = [f"/* {name}.c: see {name}.h. Written by rths-design {version}. */",
            "#include <string.h>", f'#include "{name}.h"', ""]
    if n:
        body += [_array(f"{name}_A", A, precision, ctype), _array(f"{name}_B", B, precision, ctype),
                 _array(f"{name}_C", C, precision, ctype)]
    body += [_array(f"{name}_D", D, precision, ctype)]
    if n:
        body += [f"static {ctype} {name}_s[{up}_NSTATES];", f"static {ctype} {name}_sn[{up}_NSTATES];", ""]
    body += [f"void {name}_reset(void)", "{",
             f"    memset({name}_s, 0, sizeof {name}_s);" if n else "    /* no state */", "}", "",
             f"void {name}_init(void)", "{", f"    {name}_reset();", "}", "",
             f"void {name}_step(const {ctype} x_d[{up}_NACT], const {ctype} x_m[{up}_NACT], {ctype} x_c[{up}_NACT])",
             "{",
             f"    {ctype} u[{up}_NIN];",
             f"    {ctype} acc;",
             "    int i, j;",
             f"    for (i = 0; i < {up}_NACT; i++) {{",
             "        u[i] = x_d[i];",
             f"        u[{up}_NACT + i] = x_m[i];",
             "    }",
             f"    for (i = 0; i < {up}_NACT; i++) {{",
             "        acc = 0;"]
    if n:
        body += [f"        for (j = 0; j < {up}_NSTATES; j++) acc += {name}_C[i][j] * {name}_s[j];"]
    body += [f"        for (j = 0; j < {up}_NIN; j++) acc += {name}_D[i][j] * u[j];",
             "        x_c[i] = acc;", "    }"]
    if n:
        body += [f"    for (i = 0; i < {up}_NSTATES; i++) {{",
                 "        acc = 0;",
                 f"        for (j = 0; j < {up}_NSTATES; j++) acc += {name}_A[i][j] * {name}_s[j];",
                 f"        for (j = 0; j < {up}_NIN; j++) acc += {name}_B[i][j] * u[j];",
                 f"        {name}_sn[i] = acc;",
                 "    }",
                 f"    memcpy({name}_s, {name}_sn, sizeof {name}_s);"]
    body += ["}", ""]
    _write_all([(h, "\n".join(head)), (c, "\n".join(body))])
    return CExport(h, c, name, precision, real)


def c_outputs(directory, name: str, what: str = "name") -> tuple[Path, Path]:
    """``(DIR/NAME.h, DIR/NAME.c)``, both checked before either is written: a directory, FIFO or
    device in the way of one refuses the pair (nothing is made; :func:`write_c` makes a missing
    directory only when it writes).

    Parameters
    ----------
    directory : str or Path
    name : str
        A C prefix (:func:`c_identifier`).
    what : str
        What to call the name in the message (``--name``).

    Returns
    -------
    tuple of Path

    Raises
    ------
    InputError
        A bad name, a directory path that is a file, or an output that cannot be written.

    Examples
    --------
    >>> import tempfile
    >>> [p.name for p in c_outputs(tempfile.mkdtemp(), "k1")]
    ['k1.h', 'k1.c']
    """
    name = c_identifier(name, what)
    directory = Path(directory)
    try:
        st = os.stat(directory)
    except FileNotFoundError:
        st = None                                   # made by the write
    except OSError as exc:                          # a name too long, a file on the way, no permission
        raise InputError(f"{directory}: cannot be the output directory ({exc.strerror or exc})") from None
    if st is not None and not stat.S_ISDIR(st.st_mode):
        raise InputError(f"{directory}: is not a directory")
    pair = (directory / f"{name}.h", directory / f"{name}.c")
    if st is not None:
        for f in pair:
            check_writable(f)
    return pair


def _write_all(files) -> None:
    """Write several files, each atomically; when one fails the ones written before it get their
    earlier content back (or are removed), so a failure leaves the earlier pair."""
    done = []
    try:
        for path, text in files:
            try:
                earlier = path.read_bytes() if path.is_file() else None
            except OSError:
                earlier = None
            atomic_write(path, text)
            done.append((path, earlier))
    except BaseException:
        for path, earlier in reversed(done):
            try:
                atomic_write(path, earlier) if earlier is not None else path.unlink()
            except (OSError, InputError):
                pass
        raise


def harness_source(name: str) -> str:
    """A C99 test driver for an exported controller: binary doubles in, binary doubles out.

    It reads ``[x_d; x_m]`` (``2 n`` doubles per tick, native byte order) from standard input
    until it ends, casts them to the controller's type, calls ``<name>_step`` once per tick
    from ``<name>_init()``, and writes the ``n`` commands as doubles to standard output: the
    same input sequence can drive the Python step and the compiled code on the target's own
    compiler (``cc -std=c99 harness.c <name>.c``).

    Parameters
    ----------
    name : str
        The prefix given to :func:`write_c`.

    Returns
    -------
    str

    Examples
    --------
    >>> "k1_step(xd, xm, xc);" in harness_source("k1")
    True
    """
    name = c_identifier(name)
    up = name.upper()
    return "\n".join([
        f"/* Test driver of {name}.c (rths-design): stdin [x_d; x_m] doubles per tick -> stdout x_c doubles. */",
        "#include <stdio.h>", f'#include "{name}.h"', "", "int main(void)", "{",
        f"    double in[{up}_NIN], out[{up}_NACT];", f"    {name}_real xd[{up}_NACT], xm[{up}_NACT], xc[{up}_NACT];",
        "    int i;", f"    {name}_init();",
        f"    while (fread(in, sizeof(double), {up}_NIN, stdin) == {up}_NIN) {{",
        f"        for (i = 0; i < {up}_NACT; i++) {{",
        f"            xd[i] = ({name}_real)in[i];", f"            xm[i] = ({name}_real)in[{up}_NACT + i];", "        }",
        f"        {name}_step(xd, xm, xc);",
        f"        for (i = 0; i < {up}_NACT; i++) out[i] = (double)xc[i];",
        f"        if (fwrite(out, sizeof(double), {up}_NACT, stdout) != {up}_NACT) return 1;",
        "    }", "    return 0;", "}", ""])


def _c_string(s: str) -> str:
    """``s`` as the inside of a C string literal: printable ASCII, ``"`` and ``\\`` as ``_``, and
    ``?`` escaped as ``\\?`` (under ``-std=c99`` ``??/`` is a trigraph for a backslash)."""
    return "".join(("\\?" if ch == "?" else ch) if (ch.isascii() and ch.isprintable() and ch not in '"\\') else "_"
                   for ch in s)


def read_c(path):
    """Read a controller from the C pair :func:`write_c` wrote.

    The grammar is fixed and strict (comments removed first, then C tokens; the header's
    directives, the source's two includes, and each matrix's initializer of numbers, commas and
    braces whose count matches its declared size); the numbers, rate and sizes are validated as
    a JSON controller file's are (:class:`~rths_design.io._validate.Validator`: finite, normal,
    at most 512 states, the rate's limits). Nothing is compiled, included or evaluated.

    Parameters
    ----------
    path : str or Path
        ``<name>.h`` or ``<name>.c``; the other file of the pair must be in the same directory.

    Returns
    -------
    ControllerFile
        The system in the exported realization and precision (a ``float`` file's numbers are
        the decimals written, each the shortest that reads back as the single-precision value),
        ``kind`` and ``fs`` from the header; ``design`` holds ``realization`` and ``precision``.

    Raises
    ------
    FileFormatError
        A missing partner file, or anything that is not this module's grammar (a hand-edited
        dimension, a missing matrix, a count of numbers that does not match, a token that is not
        a number, a directive export does not write), naming the file and the symbol or line.

    Examples
    --------
    >>> import control, tempfile
    >>> K = control.ss([], [], [], [[2.0, -2.0]], 1 / 1024)
    >>> out = write_c(K, tempfile.mkdtemp(), "gain", precision="float")
    >>> f = read_c(out.source)
    >>> f.fs, f.system.D.tolist(), f.design["precision"]
    (1024.0, [[2.0, -2.0]], 'float')
    """
    path = Path(path)
    if path.suffix not in (".h", ".c"):
        raise FileFormatError(str(path), None, "is not a .h or .c file")
    h, c = path.with_suffix(".h"), path.with_suffix(".c")
    for f in (h, c):
        if not f.is_file():
            raise FileFormatError(str(f), None, f"is missing: a C-exported controller is the pair {h.name}, {c.name}")
    name = h.stem
    up = name.upper()
    v = Validator(str(h))
    defs, real_type = header(h, name)
    for key in HEADER_KEYS:
        if key not in defs:
            raise v.fail(f"{up}_{key}", "is not defined (not a header of rths-design export)")
    n = count(v, defs, "NSTATES", up, 0, MAX_STATES)
    p = count(v, defs, "NACT", up, 1, MAX_CHANNELS // 2)
    m = 2 * p
    if count(v, defs, "NIN", up, 2, MAX_CHANNELS) != m:
        raise v.fail(f"{up}_NIN", f"must be twice {up}_NACT ({m})")
    if defs["FS"][0] != "number" or not FLOAT.match(defs["FS"][1]) or FLOAT.match(defs["FS"][1]).group(1):
        raise v.fail(f"{up}_FS", f"must be a floating constant (Hz), got {defs['FS'][1][:40]!r}")
    fs = v.rate(float(defs["FS"][1]), f"{up}_FS")
    ts = number(v, defs["TS"][1], f"{up}_TS", "double") if defs["TS"][0] == "number" else math.nan
    if not math.isclose(ts, 1.0 / fs, rel_tol=1e-12):
        raise v.fail(f"{up}_TS", f"is {defs['TS'][1][:40]}, but 1/{up}_FS is {1.0 / fs!r}")
    kind = v.name(string(v, defs, "KIND", up) or "imported", f"{up}_KIND")
    precision = string(v, defs, "PRECISION", up)
    if precision not in PRECISIONS:
        raise v.fail(f"{up}_PRECISION", f"must be double or float, got {precision!r}")
    if precision != real_type:
        raise v.fail(f"{name}_real", f"is typedef'd {real_type}, but {up}_PRECISION says {precision}")
    in_names, out_names = controller_signal_names(p)
    if string(v, defs, "SIGNALS", up) != f"{','.join(in_names)} -> {','.join(out_names)}":
        raise v.fail(f"{up}_SIGNALS", f"must be {','.join(in_names)} -> {','.join(out_names)} (the order of "
                                      f"{name}_step's arguments)")
    realization = string(v, defs, "REALIZATION", up)
    shapes = {"A": (n, n), "B": (n, m), "C": (p, n), "D": (p, m)}
    found = matrices(c, name, shapes, precision)
    for part in ("ABCD" if n else "D"):
        if part not in found:
            raise FileFormatError(str(c), f"{name}_{part}", "is missing")
    if not n and len(found) > 1:
        raise FileFormatError(str(c), f"{name}_{min(set(found) - {'D'})}", f"is defined, but {up}_NSTATES is 0")
    vc = Validator(str(c))
    A, B, C, D = vc.state_space(found.get("A", np.zeros((0, 0))), found.get("B", np.zeros((0, m))),
                                found.get("C", np.zeros((p, 0))), found["D"], prefix=f"{name}_")
    sys = vc.system(control.ss(A, B, C, D, 1.0 / fs, inputs=in_names, outputs=out_names, name=kind), f"{name}_A")
    return ControllerFile(system=sys, kind=kind, fs=fs, design={"realization": realization, "precision": precision},
                          description=f"read from {h.name} and {c.name}")
