"""A small, real parser for rational expressions in the Laplace variable ``s``.

Grammar (whitespace is ignored; ``**`` is accepted as a synonym of ``^``)::

    expression := term (("+" | "-") term)*
    term       := product (("*" | "/") product)*
    product    := signed factor*            # juxtaposition: "612 s^3", "2(s+1)"
    signed     := ("+" | "-")* power
    factor     := power                      # must start with a name or "("
    power      := atom ("^" integer)?
    atom       := number | "s" | "pi" | "(" expression ")"
    integer    := ("+" | "-")? digits        # |integer| <= MAX_EXPONENT

Decisions a user may need to know (a parser for plant files must never guess):

* Juxtaposition (implicit multiplication) binds tighter than ``*`` and ``/``,
  and is only allowed before a name or ``(`` (``2 3`` and ``s 2`` are errors).
  Because ``1/2s`` reads as ``1/(2s)`` in physics but as ``(1/2)s`` in most
  programming languages, a juxtaposed product right after ``/`` is rejected
  as ambiguous: write ``1/(2 s)`` or ``(1/2) s``.
* Exponents are whole-number literals with ``|n| <= MAX_EXPONENT``; chained
  powers (``s^2^3``) need parentheses.
* The result is expanded into numerator and denominator polynomials. Exact
  common powers of ``s`` are cancelled; other common factors are kept (use
  ``control.minreal`` if you mean to cancel them).
* A constant denominator is folded into the numerator (``(1/2) s`` gives
  ``num = [0.5, 0]``, ``den = [1]``).
* Every number and every resulting coefficient must be finite.

Nothing here calls ``eval``: the text is tokenized and parsed by recursive
descent into polynomial arithmetic.

Examples
--------
>>> num, den = parse_rational("2.59e9 / (s^4 + 6.12e2 s^3 + 2.82e5*s^2 + 4.59e7 s + 2.60e9)")
>>> num.tolist(), den.tolist()
([2590000000.0], [1.0, 612.0, 282000.0, 45900000.0, 2600000000.0])
>>> parse_rational("(s+1)(s+2)")[0].tolist()
[1.0, 3.0, 2.0]
"""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass

import numpy as np

from ..exceptions import InputError
from ..polynomial import cancel_s_powers, is_zero, rational_add, rational_div, rational_mul, rational_pow, strip
from ._validate import MAX_DEGREE, MAX_DIGITS

__all__ = ["ExpressionError", "parse_rational", "parse_delayed", "MAX_EXPONENT", "MAX_DEGREE", "MAX_LENGTH"]

#: Largest exponent magnitude accepted in ``x^n``.
MAX_EXPONENT = 64
#: Longest expression text accepted (characters).
MAX_LENGTH = 20_000
_MAX_DEPTH = 60   # parenthesis levels (each costs about six Python frames)

_TOKEN = re.compile(
    r"""\s*(?:
        (?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
      | (?P<name>[A-Za-z_][A-Za-z_0-9]*)
      | (?P<op>\*\*|[-+*/^()])
    )""",
    re.VERBOSE | re.ASCII,          # ASCII digits only: "\u0663" or a full-width "1" is not a number
)
_NAMES = {"s": (np.array([1.0, 0.0]), np.ones(1)),
          "pi": (np.array([math.pi]), np.ones(1))}


class ExpressionError(InputError):
    """A malformed expression; ``position`` is the 0-based character offset.

    An :class:`~rths_design.exceptions.InputError` (so also a ``ValueError``); the message
    gives the position counted from 1. The system-file readers turn it into a
    :class:`~rths_design.exceptions.FileFormatError` naming the ``expr`` key.

    Parameters
    ----------
    reason : str
        What is wrong.
    position : int or None
        0-based offset of the offending character in the text, None when the problem
        concerns the whole expression.

    Examples
    --------
    >>> try:
    ...     parse_rational("1/(s+1")
    ... except ExpressionError as exc:
    ...     print(exc.reason, exc.position, "|", exc)
    missing ')' 6 | missing ')' at character 7
    """

    def __init__(self, reason: str, position: int | None = None):
        self.reason = reason
        self.position = position
        where = f" at character {position + 1}" if position is not None else ""
        super().__init__(f"{reason}{where}")

    def __reduce__(self):       # rebuilt from its fields where a worker process's error is read
        return type(self), (self.reason, self.position)


@dataclass(frozen=True)
class _Tok:
    kind: str   # "number", "name", "op", "end"
    text: str
    pos: int


def _tokenize(text: str) -> list[_Tok]:
    toks: list[_Tok] = []
    pos = 0
    n = len(text)
    while pos < n:
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            rest = text[pos:].lstrip()
            if not rest:
                break
            bad_at = n - len(rest)
            raise ExpressionError(f"unexpected character {rest[0]!r}", bad_at)
        kind = m.lastgroup
        toks.append(_Tok(kind, m.group(kind), m.start(kind)))
        pos = m.end()
    toks.append(_Tok("end", "", n))
    return toks


class _Parser:
    def __init__(self, text: str):
        self.toks = _tokenize(text)
        self.i = 0
        self.depth = 0

    # -- token helpers -------------------------------------------------
    @property
    def tok(self) -> _Tok:
        return self.toks[self.i]

    def _is_op(self, *ops: str) -> bool:
        t = self.tok
        return t.kind == "op" and t.text in ops

    def _advance(self) -> _Tok:
        t = self.tok
        self.i += 1
        return t

    def _check(self, value, pos: int):
        num, den, tau = value
        if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
            raise ExpressionError("coefficients overflow to a non-finite value", pos)
        if max(num.size, den.size) - 1 > MAX_DEGREE:
            raise ExpressionError(f"polynomial degree exceeds {MAX_DEGREE}", pos)
        if not math.isfinite(tau):
            raise ExpressionError("the delay overflows", pos)
        return value

    # -- rational functions with a delay factor exp(-tau s) ----------------
    @staticmethod
    def _add(a, b, pos):
        if a[2] != b[2]:
            raise ExpressionError("exp(-tau s) must multiply the whole expression (here it multiplies only "
                                  "a term of a sum)", pos)
        return (*rational_add(a[:2], b[:2]), a[2])

    @staticmethod
    def _mul(a, b):
        return (*rational_mul(a[:2], b[:2]), a[2] + b[2])

    @staticmethod
    def _div(a, b, pos):
        if b[2]:
            raise ExpressionError("exp(-tau s) cannot divide (that would be a prediction, not a delay)", pos)
        return (*rational_div(a[:2], b[:2]), a[2])

    # -- grammar ---------------------------------------------------------
    def parse(self):
        if self.tok.kind == "end":
            raise ExpressionError("empty expression")
        value = self.expression()
        if self.tok.kind != "end":
            t = self.tok
            raise ExpressionError(f"unexpected {t.text!r}", t.pos)
        return value

    def expression(self):
        self.depth += 1
        if self.depth > _MAX_DEPTH:
            raise ExpressionError("expression nested too deeply", self.tok.pos)
        value = self.term()
        while self._is_op("+", "-"):
            op = self._advance()
            rhs = self.term()
            if op.text == "-":
                rhs = (-rhs[0], rhs[1], rhs[2])
            value = self._check(self._add(value, rhs, op.pos), op.pos)
        self.depth -= 1
        return value

    def term(self):
        value, _ = self.product()
        while self._is_op("*", "/"):
            op = self._advance()
            rhs, count = self.product()
            if op.text == "*":
                value = self._mul(value, rhs)
            else:
                if count > 1:
                    raise ExpressionError(
                        "ambiguous implicit product after '/': write a/(b c) or (a/b) c", op.pos)
                try:
                    value = self._div(value, rhs, op.pos)
                except ZeroDivisionError:
                    raise ExpressionError("division by zero", op.pos) from None
            value = self._check(value, op.pos)
        return value

    def product(self):
        pos = self.tok.pos
        value = self.signed()
        count = 1
        while self.tok.kind == "name" or self._is_op("("):
            value = self._check(self._mul(value, self.power()), pos)
            count += 1
        if self.tok.kind == "number":
            raise ExpressionError(
                "a number cannot follow without an operator (write '*' between them)", self.tok.pos)
        return value, count

    def signed(self):
        negative = False
        while self._is_op("+", "-"):
            negative ^= self._advance().text == "-"
        value = self.power()
        return (-value[0], value[1], value[2]) if negative else value

    def power(self):
        base_pos = self.tok.pos
        value = self.atom()
        if self._is_op("^", "**"):
            op = self._advance()
            sign = 1
            if self._is_op("+", "-"):
                sign = -1 if self._advance().text == "-" else 1
            t = self.tok
            if t.kind != "number" or not t.text.isdigit():
                raise ExpressionError("exponent must be a whole number", t.pos)
            if len(t.text) > MAX_DIGITS:
                raise ExpressionError(f"exponent {t.text[:12]}... is out of range (|n| <= {MAX_EXPONENT})", t.pos)
            self._advance()
            k = int(t.text)
            if k > MAX_EXPONENT:
                raise ExpressionError(f"exponent {sign * k} is out of range (|n| <= {MAX_EXPONENT})", t.pos)
            if self._is_op("^", "**"):
                raise ExpressionError("chained powers need parentheses, e.g. (s^2)^3", self.tok.pos)
            if value[2] and sign < 0:
                raise ExpressionError("exp(-tau s) cannot have a negative power (a prediction)", op.pos)
            try:
                value = (*rational_pow(value[:2], sign * k), value[2] * k)
            except ZeroDivisionError:
                raise ExpressionError("zero raised to a negative power", op.pos) from None
            value = self._check(value, base_pos)
        return value

    def _delay(self):
        """``exp(-tau s)``: the argument must be ``-tau s`` with ``tau >= 0`` (s)."""
        t = self._advance()
        if not self._is_op("("):
            raise ExpressionError("exp needs an argument in parentheses, exp(-tau s)", self.tok.pos)
        self._advance()
        num, den, tau = self.expression()
        if not self._is_op(")"):
            raise ExpressionError("missing ')'", self.tok.pos)
        self._advance()
        num, den = strip(num), strip(den)
        if tau or den.size != 1 or num.size != 2 or num[1] != 0 or not num[0] / den[0] <= 0:
            raise ExpressionError("exp takes only -tau s with a delay tau >= 0 (s), e.g. exp(-0.003 s)", t.pos)
        return np.ones(1), np.ones(1), float(-num[0] / den[0])

    def atom(self):
        t = self.tok
        if t.kind == "number":
            if sum(ch.isdigit() for ch in t.text) > MAX_DIGITS:
                raise ExpressionError(f"number of more than {MAX_DIGITS} digits", t.pos)
            self._advance()
            x = float(t.text)
            if x != 0.0 and abs(x) < sys.float_info.min:
                raise ExpressionError(f"number {t.text} is below the smallest normal number", t.pos)
            if not math.isfinite(x):
                raise ExpressionError(f"number {t.text} overflows", t.pos)
            return np.array([x]), np.ones(1), 0.0
        if t.kind == "name" and t.text == "exp":
            return self._delay()
        if t.kind == "name":
            self._advance()
            if t.text not in _NAMES:
                raise ExpressionError(f"unknown name {t.text!r} (the variable is s; pi is the only constant; "
                                      "exp(-tau s) is a delay)", t.pos)
            n, d = _NAMES[t.text]
            return n.copy(), d.copy(), 0.0
        if self._is_op("("):
            self._advance()
            value = self.expression()
            if not self._is_op(")"):
                raise ExpressionError("missing ')'", self.tok.pos)
            self._advance()
            return value
        if t.kind == "end":
            raise ExpressionError("expression ends too early", t.pos)
        raise ExpressionError(f"unexpected {t.text!r}", t.pos)


def parse_rational(text: str) -> tuple[np.ndarray, np.ndarray]:
    """Parse a rational expression in ``s`` into numerator and denominator.

    Parameters
    ----------
    text : str
        The expression, e.g. ``"4.52e9/(s^4 + 577 s^3 + 2.68e5 s^2 + 6.28e7 s + 4.93e9)"``.

    Returns
    -------
    num, den : ndarray
        Coefficients in descending powers of ``s``, leading zeros stripped,
        exact common powers of ``s`` cancelled. ``den`` is never zero.

    Raises
    ------
    ExpressionError
        Malformed text, unknown names, non-integer or out-of-range exponents,
        division by zero, non-finite numbers or coefficients.

    Examples
    --------
    >>> num, den = parse_rational("(s + 2)/s")
    >>> num.tolist(), den.tolist()
    ([1.0, 2.0], [1.0, 0.0])
    >>> try:
    ...     parse_rational("1/2s")
    ... except ExpressionError as exc:
    ...     print(exc)
    ambiguous implicit product after '/': write a/(b c) or (a/b) c at character 2
    """
    num, den, tau = parse_delayed(text)
    if tau:
        raise ExpressionError(f"the expression holds a delay exp(-{tau:g} s): it is not a rational function")
    return num, den


def parse_delayed(text: str) -> tuple[np.ndarray, np.ndarray, float]:
    """Parse ``G(s)`` or ``G(s) exp(-tau s)``: numerator, denominator and the delay ``tau`` (s).

    The delay is a factor ``exp(-tau s)`` with ``tau >= 0`` that multiplies the whole
    expression (factors add up; a delay in one term of a sum, in a denominator or to a
    negative power is refused).

    Parameters
    ----------
    text : str
        The expression.

    Returns
    -------
    num, den : ndarray
        As :func:`parse_rational`.
    tau : float
        The delay (s), 0 without one.

    Raises
    ------
    ExpressionError
        As :func:`parse_rational`, and a delay that is not a factor of the whole.

    Examples
    --------
    >>> num, den, tau = parse_delayed("4.52e9 exp(-0.003 s) / (s^4 + 577 s^3 + 2.68e5 s^2 + 6.28e7 s + 4.93e9)")
    >>> num.tolist(), tau
    ([4520000000.0], 0.003)
    >>> parse_delayed("exp(-0.001 s)/(s+1) + 1")
    Traceback (most recent call last):
    ...
    rths_design.io.expression.ExpressionError: exp(-tau s) must multiply the whole expression (here it multiplies only a term of a sum) at character 21
    """
    if not isinstance(text, str):
        raise ExpressionError(f"expression must be a string, not {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression longer than {MAX_LENGTH} characters")
    try:
        num, den, tau = _Parser(text).parse()
    except RecursionError:  # a backstop: the depth limit should always come first
        raise ExpressionError("expression nested too deeply") from None
    num, den = cancel_s_powers(strip(num), strip(den))
    if den.size == 1 and den[0] != 1.0:   # a constant denominator is folded into the numerator
        with np.errstate(all="ignore"):         # an overflow is refused just below
            num, den = strip(num / den[0]), np.ones(1)
    if is_zero(den):  # pragma: no cover - rational_div already refuses this
        raise ExpressionError("denominator is identically zero")
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):     # e.g. 1e308 / 0.5 folded
        raise ExpressionError("coefficients overflow to a non-finite value")
    return num, den, tau
