"""The expression parser for rational functions in s (issue 2: real parser, no eval)."""

import cmath

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from rths_design.io.expression import MAX_EXPONENT, ExpressionError, parse_rational


@pytest.mark.parametrize("text,num,den", [
    ("612 s^3", [612, 0, 0, 0], [1]),
    ("2(s+1)", [2, 2], [1]),
    ("(s+1)(s+2)", [1, 3, 2], [1]),
    ("s s", [1, 0, 0], [1]),
    ("-s^2 + 1", [-1, 0, 1], [1]),
    ("s**2", [1, 0, 0], [1]),
    ("1/(2 s + 1)", [1], [2, 1]),
    ("(s + 1)/2", [0.5, 0.5], [1]),
    ("(1/2) s", [0.5, 0], [1]),
    ("(s+1)^-2", [1], [1, 2, 1]),
    ("2^-1", [0.5], [1]),
    ("s/s", [1], [1]),
    ("(s^2 + 3 s)/s", [1, 3], [1]),
    ("--s", [1, 0], [1]),
    ("2.5e-3s", [2.5e-3, 0], [1]),
    (".5", [0.5], [1]),
])
def test_examples(text, num, den):
    n, d = parse_rational(text)
    assert n.tolist() == [float(x) for x in num]
    assert d.tolist() == [float(x) for x in den]


@pytest.mark.parametrize("text,fragment", [
    ("1/2s", "ambiguous"), ("(s+1)(s+2)/(s+3)(s+4)", "ambiguous"), ("2 3", "operator"),
    ("s 2", "operator"), ("s^2.5", "whole number"), (f"s^{MAX_EXPONENT + 1}", "out of range"),
    ("s^999999999999", "out of range"), ("1/0", "division by zero"), ("1/(s-s)", "division by zero"),
    ("0^-1", "negative power"), ("x + 1", "unknown name"), ("", "empty"), ("   ", "empty"),
    ("(s+1", "missing ')'"), ("s+1)", "unexpected"), ("s^2^2", "chained"), ("1e999", "overflows"),
    ("s +", "ends too early"), ("*s", "unexpected"), ("s $ 1", "unexpected character"),
    ("nan", "unknown name"), ("inf", "unknown name"), ("(1e200 s + 1)^2 * 1e200", "non-finite"),
    ("(" * 500 + "s" + ")" * 500, "nested too deeply"), ("s^" + "s", "whole number"),
    ("eval('1')", "unexpected character"), ("eval(1)", "unknown name"), ("__import__", "unknown name"),
])
def test_malformed_expressions_raise_with_a_reason(text, fragment):
    with pytest.raises(ExpressionError, match=None) as info:
        parse_rational(text)
    assert fragment in str(info.value)


def test_non_string_is_refused():
    with pytest.raises(ExpressionError, match="string"):
        parse_rational(3.0)


# -- property tests -------------------------------------------------------------------
# A random expression tree is rendered as text in several styles, parsed, and the parsed
# rational function is compared with the tree evaluated directly at complex test points.

_POINTS = (0.37 + 1.1j, -0.8 + 0.45j, 2.2 - 0.3j)

leaf = st.one_of(
    st.integers(min_value=1, max_value=9).map(lambda k: ("num", float(k))),
    st.sampled_from([0.5, 1.25, 2.0, 3.5e2, 4.0e-1]).map(lambda x: ("num", x)),
    st.just(("s",)),
)


def _extend(children):
    return st.one_of(
        st.tuples(st.sampled_from(["+", "-", "*", "/", "imp"]), children, children),
        st.tuples(st.just("^"), children, st.integers(min_value=-3, max_value=3)),
        st.tuples(st.just("neg"), children),
    )


trees = st.recursive(leaf, _extend, max_leaves=8)


def _value(tree, s):
    op = tree[0]
    if op == "num":
        return tree[1]
    if op == "s":
        return s
    if op == "neg":
        return -_value(tree[1], s)
    if op == "^":
        return _value(tree[1], s) ** tree[2]
    a, b = _value(tree[1], s), _value(tree[2], s)
    return {"+": a + b, "-": a - b, "*": a * b, "imp": a * b, "/": a / b}[op]


def _render(tree, style):
    op = tree[0]
    if op == "num":
        return repr(tree[1])
    if op == "s":
        return "s"
    if op == "neg":
        return f"(-{_render(tree[1], style)})"
    if op == "^":
        power = "**" if style == 1 else "^"
        return f"({_render(tree[1], style)}){power}{tree[2]}"
    a, b = _render(tree[1], style), _render(tree[2], style)
    if op == "imp":  # juxtaposition before "(": always allowed
        return f"({a}) ({b})" if style != 2 else f"({a})({b})"
    sep = " " if style == 0 else ""
    return f"({a}{sep}{op}{sep}{b})"


@given(trees, st.integers(min_value=0, max_value=2))
def test_parsed_expression_equals_the_tree_it_was_written_from(tree, style):
    try:
        expected = [_value(tree, s) for s in _POINTS]
    except ZeroDivisionError:
        assume(False)
    assume(all(cmath.isfinite(v) and abs(v) < 1e12 for v in expected))
    try:
        num, den = parse_rational(_render(tree, style))
    except ExpressionError as exc:  # only a division by an identically zero polynomial may fail
        assert "zero" in str(exc)
        return
    for s, v in zip(_POINTS, expected):
        got = np.polyval(num, s) / np.polyval(den, s)
        assert abs(got - v) <= 1e-7 * max(1.0, abs(v))


# 0 or at least 1e-100 in magnitude: subnormals, and quotients that overflow, are refused by the
# stated limits (docs/interfaces.md section 4b; tests/test_hostile_input.py)
coefficient = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False,
                        allow_subnormal=False).filter(lambda x: x == 0 or abs(x) >= 1e-100)


@given(st.lists(coefficient, min_size=1, max_size=7), st.lists(coefficient, min_size=1, max_size=7),
       st.booleans())
def test_polynomial_text_round_trips_exactly(num, den, implicit):
    """Coefficients printed with repr() and parsed back are bit-identical."""
    assume(any(den))

    def poly(c):
        n = len(c) - 1
        mult = " " if implicit else "*"
        return " + ".join(f"({x!r}){mult}s^{n - i}" for i, x in enumerate(c))

    n, d = parse_rational(f"({poly(num)}) / ({poly(den)})")
    strip = lambda c: np.trim_zeros(np.array(c, dtype=float), "f")  # noqa: E731
    en, ed = strip(num), strip(den)
    if en.size == 0:
        assert n.tolist() == [0.0]
        return
    # exact common powers of s are cancelled by the parser: cancel them here too
    while en.size > 1 and ed.size > 1 and en[-1] == 0 and ed[-1] == 0:
        en, ed = en[:-1], ed[:-1]
    if ed.size == 1:  # a constant denominator is folded into the numerator (one rounding)
        en, ed = np.trim_zeros(en / ed[0], "f"), np.ones(1)
        en = en if en.size else np.zeros(1)
    assert n.tolist() == en.tolist() and d.tolist() == ed.tolist()


@given(st.text(max_size=40))
def test_any_text_either_parses_or_raises_expression_error(text):
    try:
        num, den = parse_rational(text)
    except ExpressionError as exc:
        assert str(exc)
    else:
        assert np.all(np.isfinite(num)) and np.all(np.isfinite(den)) and np.any(den)


@given(st.text(alphabet="s0123456789.+-*/^() e", max_size=30))
def test_operator_soup_never_escapes_as_another_exception(text):
    try:
        parse_rational(text)
    except ExpressionError:
        pass
