"""Validation of parsed file data, shared by every reader of ``rths_design.io``.

The stated limits (docs/interfaces.md section 4b) are checked here, where data enters:

* a number has at most :data:`MAX_DIGITS` digits (Python refuses to convert
  integers of more than 4,300; no real coefficient needs more than 17), is
  finite, and is 0 or at least the smallest normal double in magnitude (a
  subnormal such as ``1e-320`` has lost its digits);
* a polynomial has degree at most :data:`MAX_DEGREE` (the expression form's
  cap too) and non-zero coefficients within :data:`MAX_COEFFICIENT_SPAN` of
  each other, a state-space system at most :data:`MAX_STATES` states and
  :data:`MAX_CHANNELS` inputs and outputs;
* a system derived from the file (a polynomial, an expression, a physical
  model) is checked before any computation starts (:meth:`Validator.system`):
  its poles are finite and within :data:`MAX_ROOT_RAD_S` (found before any
  realization is attempted), its monic coefficients and a state-space
  realization are finite; a legal but hard plant (high order, wide scaling) is
  balanced by the stages that use it, an unrealizable one is refused here
  with the reason.
"""

from __future__ import annotations

import math
import re
import sys
import warnings

import numpy as np

from ..exceptions import FileFormatError, ParameterError
from ..validation import check_rate

__all__ = ["Validator", "entry_key", "check_digits", "is_name", "MAX_DIGITS", "MAX_DEGREE", "MAX_COEFFICIENT_SPAN",
           "MAX_STATES", "MAX_CHANNELS"]

#: Most digits in one number (or index) of a file.
MAX_DIGITS = 100
#: Highest polynomial degree of a plant entry (coefficients or expression).
MAX_DEGREE = 128
#: Largest ratio of the largest to the smallest non-zero coefficient of one polynomial.
MAX_COEFFICIENT_SPAN = 1e200
#: Most states of a state-space plant, target or controller.
MAX_STATES = 512
#: Most inputs or outputs of a system.
MAX_CHANNELS = 64

_DIGIT_RUN = re.compile(r"[0-9]{%d,}" % (MAX_DIGITS + 1))


def check_digits(path, text: str) -> None:
    """Refuse a text holding a run of more than :data:`MAX_DIGITS` ASCII digits, naming its line.

    Parameters
    ----------
    path : str
        The file (named in the error).
    text : str
        Its content.

    Returns
    -------
    None

    Raises
    ------
    FileFormatError
        Such a run exists (a number or an index no file of this toolbox needs).

    Examples
    --------
    >>> check_digits("p.toml", "den = [1, 577]")
    >>> check_digits("p.toml", "num = [1]\\nden = [" + "9" * 101 + "]")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: p.toml: [line 2] holds a number of 101 digits (at most 100)
    """
    m = _DIGIT_RUN.search(text)
    if m:
        line = text.count("\n", 0, m.start()) + 1
        raise FileFormatError(str(path), f"line {line}",
                              f"holds a number of {m.end() - m.start()} digits (at most {MAX_DIGITS})")

_NAME_OK = re.compile(r"[^\x00-\x1f\x7f.]{1,200}\Z")  # python-control forbids "."


def is_name(value) -> bool:
    """True for a signal or system name python-control takes: a string of 1-200 characters
    without ``.`` or control characters (the rule of docs/interfaces.md section 1a).

    Parameters
    ----------
    value : object

    Returns
    -------
    bool

    Examples
    --------
    >>> is_name("hinf-loopshaping"), is_name("hinf.v2"), is_name("x_d\\n"), is_name(3.0)
    (True, False, False, False)
    """
    return isinstance(value, str) and _NAME_OK.match(value) is not None


def entry_key(r: int, c: int, p: int, m: int) -> str:
    """File key of MIMO entry (r, c), 0-based, of a p x m system: ``G12``, or ``G10_2`` above 9.

    Parameters
    ----------
    r, c : int
        Row (output) and column (input) of the entry, counted from 0.
    p, m : int
        Outputs and inputs of the system; with 10 or more of either, every key of the
        system takes the ``G<row>_<col>`` form.

    Returns
    -------
    str
        The key of docs/interfaces.md section 1, indices counted from 1.

    Examples
    --------
    >>> entry_key(0, 1, 2, 2), entry_key(9, 1, 10, 2)
    ('G12', 'G10_2')
    """
    return f"G{r + 1}{c + 1}" if p < 10 and m < 10 else f"G{r + 1}_{c + 1}"


class Validator:
    """Validates parsed file data once, where it enters; every error names file and key.

    Each method checks one value of a parsed document (``key`` is its dotted key, e.g.
    ``"plant.den"``) and returns it converted (floats, float arrays), or raises the
    :class:`~rths_design.exceptions.FileFormatError` naming the file, the key and the reason.

    Parameters
    ----------
    path : str
        The file being read (named in every error).

    Examples
    --------
    >>> v = Validator("plant.toml")
    >>> v.vector([1, 577.0], "plant.den").tolist()
    [1.0, 577.0]
    >>> v.number(True, "plant.den[0]")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: plant.toml: [plant.den[0]] must be a number, not a boolean
    >>> A, B, C, D = v.state_space(v.matrix([], "plant.A"), v.matrix([], "plant.B"),
    ...                            v.matrix([], "plant.C"), v.matrix([[2.0]], "plant.D"))
    >>> B.shape, C.shape                          # a static gain: no states
    ((0, 1), (1, 0))
    """

    def __init__(self, path: str):
        self.path = path

    def fail(self, key, reason) -> FileFormatError:
        """The error (to be raised) for ``key``, or for the whole file when ``key`` is None."""
        return FileFormatError(self.path, key, reason)

    def table(self, value, key) -> dict:
        """``value`` if it is a table (dict)."""
        if not isinstance(value, dict):
            raise self.fail(key, f"must be a table, not {_kind(value)}")
        return value

    def number(self, value, key) -> float:
        """``value`` as a finite float (booleans are not numbers)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, f"must be a number, not {_kind(value)}")
        try:
            x = float(value)
        except OverflowError:
            raise self.fail(key, f"number {value} is too large") from None
        if not math.isfinite(x):
            raise self.fail(key, f"must be a finite number, got {x}")
        if x != 0.0 and abs(x) < sys.float_info.min:
            raise self.fail(key, f"{x!r} is below the smallest normal number ({sys.float_info.min:.3g}): "
                                 "write 0 or change the unit")
        return x

    def vector(self, value, key) -> np.ndarray:
        """A non-empty list of numbers as a float array."""
        if not isinstance(value, list):
            raise self.fail(key, f"must be a list of numbers, not {_kind(value)}")
        if not value:
            raise self.fail(key, "must not be empty")
        return np.array([self.number(v, f"{key}[{i}]") for i, v in enumerate(value)], dtype=float)

    def rate(self, value, key) -> float:
        """A sampling rate (Hz) within :data:`~rths_design.validation.RATE_LIMITS_HZ`."""
        try:
            return check_rate(self.number(value, key), key)
        except ParameterError as exc:
            raise self.fail(key, exc.reason) from None

    def polynomial(self, value, key) -> np.ndarray:
        """Coefficients (highest power first) of degree at most :data:`MAX_DEGREE`."""
        if isinstance(value, list) and len(value) > MAX_DEGREE + 1:
            nonzero = [v for v in value[:len(value) - MAX_DEGREE - 1] if v != 0]
            if nonzero:
                raise self.fail(key, f"has degree {len(value) - 1} (at most {MAX_DEGREE})")
        x = self.vector(value, key)
        nz = np.abs(x[x != 0])
        span = float(np.log10(nz.max()) - np.log10(nz.min())) if nz.size else 0.0
        if span > math.log10(MAX_COEFFICIENT_SPAN):
            raise self.fail(key, f"coefficients span {span:.0f} decades (at most "
                                 f"{math.log10(MAX_COEFFICIENT_SPAN):.0f}): the smallest is zero to working "
                                 "precision (write 0) or the units need rescaling")
        return x

    def system(self, G, key):
        """``G`` (a python-control system derived from the file) if it can be computed with.

        Refused with the reason: more than :data:`MAX_STATES` states or :data:`MAX_CHANNELS`
        channels, coefficients that are not finite once each denominator is made monic, or a
        realization whose matrices or poles are not finite (numpy's warnings are silenced:
        the error says what they would have).
        """
        if max(G.ninputs, G.noutputs) > MAX_CHANNELS:
            raise self.fail(key, f"has {G.noutputs} outputs x {G.ninputs} inputs (at most {MAX_CHANNELS})")
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if hasattr(G, "den"):
                for r in range(G.noutputs):
                    for c in range(G.ninputs):
                        num, den = np.asarray(G.num[r][c], float), np.asarray(G.den[r][c], float)
                        nz = den[np.flatnonzero(den)]
                        lead = nz[0] if nz.size else 0.0
                        where = key if G.ninputs * G.noutputs == 1 else f"{key}.{entry_key(r, c, *G.shape)}"
                        if not (np.all(np.isfinite(num / lead)) and np.all(np.isfinite(den / lead))):
                            raise self.fail(where, "coefficients overflow once the denominator is made monic "
                                                   "(they span more than the double range): rescale the "
                                                   "units or give poles and zeros")
                        _check_roots(self, den, where, "pole")
                        _check_roots(self, num, where, "zero")
            else:
                _check_roots(self, np.asarray(G.A, float), key, "pole", matrix=True)
            try:
                import control

                S = control.ss(G)
                n = S.nstates
                if n > MAX_STATES:
                    raise self.fail(key, f"has {n} states (at most {MAX_STATES})")
                finite = all(np.all(np.isfinite(M)) for M in (S.A, S.B, S.C, S.D))
                poles = np.linalg.eigvals(S.A) if finite and n else np.zeros(0)
            except FileFormatError:
                raise
            except Exception as exc:  # noqa: BLE001 - python-control / LAPACK raise several types
                raise self.fail(key, f"has no computable state-space realization ({type(exc).__name__}: "
                                     f"{' '.join(str(exc).split())})") from None
        if not finite or not np.all(np.isfinite(poles)):
            raise self.fail(key, "its state-space realization is not finite (the coefficients span more "
                                 "than the double range): rescale the units or give poles and zeros")
        return G

    def matrix(self, value, key) -> np.ndarray:
        """A list of equally long rows of numbers as a 2-D float array (``[]`` gives 0 x 0)."""
        if not isinstance(value, list):
            raise self.fail(key, f"must be a list of rows, not {_kind(value)}")
        if not value:
            return np.zeros((0, 0))
        rows = []
        for i, row in enumerate(value):
            if not isinstance(row, list):
                raise self.fail(f"{key}[{i}]", f"must be a row (list of numbers), not {_kind(row)}")
            rows.append([self.number(v, f"{key}[{i}][{j}]") for j, v in enumerate(row)])
        widths = {len(r) for r in rows}
        if len(widths) != 1:
            raise self.fail(key, f"rows have different lengths {sorted(widths)}")
        return np.array(rows, dtype=float)

    def names(self, value, key) -> list[str]:
        """A non-empty list of distinct signal names (1-200 characters, no ``.``, no control characters)."""
        if not isinstance(value, list) or not value:
            raise self.fail(key, "must be a non-empty list of signal names")
        out = [self.name(v, f"{key}[{i}]") for i, v in enumerate(value)]
        if len(set(out)) != len(out):
            raise self.fail(key, "names must be distinct")
        return out

    def name(self, value, key) -> str:
        """``value`` if it is a signal or system name (:func:`is_name`): a controller's ``kind``
        names its python-control system, so it follows the signal names' rule."""
        if not is_name(value):
            got = f"got {value[:60]!r}" if isinstance(value, str) else f"not {_kind(value)}"
            raise self.fail(key, f"must be a name of 1-200 characters without '.' or control characters, {got}")
        return value

    def text(self, value, key) -> str:
        """``value`` if it is a string."""
        if not isinstance(value, str):
            raise self.fail(key, f"must be a string, not {_kind(value)}")
        return value

    def state_space(self, A, B, C, D, prefix: str = ""):
        """Check the shapes of parsed A, B, C, D (D sets outputs x inputs); an empty A is a static gain."""
        if D.size == 0:
            raise self.fail(f"{prefix}D", "must not be empty")
        p, m = D.shape
        n = A.shape[0]
        if n > MAX_STATES:
            raise self.fail(f"{prefix}A", f"has {n} states (at most {MAX_STATES})")
        if max(p, m) > MAX_CHANNELS:
            raise self.fail(f"{prefix}D", f"is {p}x{m} (at most {MAX_CHANNELS} inputs and outputs)")
        if A.shape != (n, n):
            raise self.fail(f"{prefix}A", f"must be square, got {A.shape[0]}x{A.shape[1]}")
        if n == 0:
            if B.size or C.size:
                raise self.fail(f"{prefix}{'B' if B.size else 'C'}",
                                f"A is empty (no states), so B and C must be empty too; got B "
                                f"{B.shape[0]}x{B.shape[1]} and C {C.shape[0]}x{C.shape[1]}")
            B, C = np.zeros((0, m)), np.zeros((p, 0))
        if B.shape != (n, m):
            raise self.fail(f"{prefix}B", f"must be {n}x{m} (A is {n}x{n}, D is {p}x{m}), "
                                          f"got {B.shape[0]}x{B.shape[1]}")
        if C.shape != (p, n):
            raise self.fail(f"{prefix}C", f"must be {p}x{n} (A is {n}x{n}, D is {p}x{m}), "
                                          f"got {C.shape[0]}x{C.shape[1]}")
        return A, B, C, D


#: Largest pole or zero magnitude (rad/s) of a plant read from a file: 1e9 Hz.
MAX_ROOT_RAD_S = 2 * math.pi * 1e9


def _check_roots(v: Validator, p, key, what: str, matrix: bool = False) -> None:
    """Refuse poles (zeros: only non-finite ones) that are not finite or lie beyond
    :data:`MAX_ROOT_RAD_S`, before any realization is attempted (SLICOT's conversion did not
    return in 45 minutes on a denominator whose poles sit at 1e159 rad/s)."""
    p = np.asarray(p, float)
    if matrix:
        roots = np.linalg.eigvals(p) if p.size else np.zeros(0)
    else:
        nz = np.flatnonzero(p)
        roots = np.roots(p[nz[0]:]) if nz.size and p.size - nz[0] > 1 else np.zeros(0)
    if roots.size and not np.all(np.isfinite(roots)):
        raise v.fail(key, f"its {what}s cannot be computed (the coefficients are too badly scaled)")
    big = roots[np.abs(roots) > MAX_ROOT_RAD_S] if what == "pole" else roots[:0]
    if big.size:
        raise v.fail(key, f"has a {what} at |s| = {abs(big[0]):.3g} rad/s, beyond {MAX_ROOT_RAD_S:.3g} rad/s "
                          "(1 GHz): a coefficient is misplaced or the units need rescaling")


def _kind(v) -> str:
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "a list"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, (int, float)):
        return "a number"
    return type(v).__name__
