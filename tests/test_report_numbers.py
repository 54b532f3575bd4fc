"""No typed numbers in the study reports: every figure on a page is computed by its study.

The rule (studies/): a number a report prints -- a result, or a setting the computation used --
is formatted from the variable or constant that holds it, never typed into a string, so that
the prose cannot drift from the table or from the code. Only the seed's own numbers (data from
the dissertation) may be typed, and only in the "seed" column.

This test reads each study's source (no study is run) and collects the text that can reach its
``README.md``:

* every ``(quantity, seed, ours, note)`` tuple assigned, appended or added to ``rows``, except
  its seed column;
* the ``title`` and ``notes`` arguments of ``write_page``;
* recursively, whatever those expressions use: the values assigned to the names they mention
  (anywhere in the module) and the bodies of the helpers (functions, lambdas) they call.

In that text it flags every digit of a plain string literal and every digit of an f-string's
literal part (outside ``{}``), unless it belongs to one of the few forms of ``ALLOWED``:
citations (``eq. (6.15)``, ``Table 7.1``, ``Figs. 4.6, 4.7``, ``Sec. 9.3``, ``Ch. 8``), exponents
(``s^2``), file names, a year in a citation (``Gao (2012)``), ordinals (``2nd``), digits glued to
a name (``J1-J9``, ``H1``, ``x_c1``, ``T12``) and floor numbers (``floor 1 / 2``).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

STUDIES_DIR = Path(__file__).resolve().parents[1] / "studies"
STUDY_FILES = sorted(p for p in STUDIES_DIR.glob("*.py") if not p.name.startswith("_"))

#: The only digits a report's prose may carry literally (removed before looking for digits).
_NUM = r"\(?\d+(?:\.\d+)*\)?"
ALLOWED = {
    # a list of citations: "eqs. 4.1-4.5", "Figs. 4.6, 4.7", "Tables 9.3-9.5", "Ch. 3, 7 and 8.3"
    "citation list": rf"\b(?:eqs|Tables|Figs|Secs|Chs|Ch|Examples)\.? ?{_NUM}(?:\s*(?:-|/|,|and)\s*{_NUM})*",
    # one citation (or a range): "eq. (6.15)", "Table 7.1", "Fig. 7.10", "Sec. 4.1-4.2", "Example 9.3"
    "citation": rf"\b(?:eq|Eq|Table|Fig|Sec|Example)\.? ?{_NUM}(?:\s*(?:-|/)\s*{_NUM})*",
    "exponent": r"\^-?\d+",                                   # s^2, in^2, w^2
    "file name": r"[\w./-]*\.(?:py|toml|png|md|csv|json|mat)\b",  # tests/test_diagnose.py
    "year of a citation": r"\b[A-Z][A-Za-z]+(?: et al\.)? \(\d{4}\)",  # Gao (2012)
    "ordinal": r"\b\d+(?:st|nd|rd|th)\b",                     # 2nd mode
    "floor number": r"\bfloors? \d+(?: / \d+)?\b",            # E_RTHS floor 1 / 2
    "digits glued to a name": r"(?<=[A-Za-z_])\d+",           # J1-J9, H1, x_c1, T12, K1
}


class _Module:
    """One study's AST, with the names it assigns and the helpers it defines."""

    def __init__(self, path: Path):
        self.path = path
        self.tree = ast.parse(path.read_text(), filename=str(path))
        self.values: dict[str, list[ast.AST]] = {}      # name -> every value assigned to it
        self.helpers: dict[str, list[ast.AST]] = {}     # name -> function definitions
        for node in ast.walk(self.tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                self.helpers.setdefault(node.name, []).append(node)
            elif isinstance(node, ast.Assign):
                for target in node.targets:
                    self._bind(target, node.value)
            elif isinstance(node, (ast.AnnAssign, ast.AugAssign)) and node.value is not None:
                self._bind(node.target, node.value)

    def _bind(self, target, value):
        if isinstance(target, ast.Name):
            self.values.setdefault(target.id, []).append(value)
        elif isinstance(target, ast.Tuple) and isinstance(value, ast.Tuple) and len(target.elts) == len(value.elts):
            for t, v in zip(target.elts, value.elts):
                self._bind(t, v)

    def roots(self):
        """The expressions whose text reaches the page (module docstring)."""
        for node in ast.walk(self.tree):
            rows = None
            if isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                if any(isinstance(t, ast.Name) and t.id == "rows" for t in targets):
                    rows = [node.value]
            elif isinstance(node, ast.Call):
                f = node.func
                if isinstance(f, ast.Attribute) and f.attr in ("append", "extend", "insert") \
                        and isinstance(f.value, ast.Name) and f.value.id == "rows":
                    rows = node.args
                elif isinstance(f, ast.Name) and f.id == "write_page":
                    yield from node.args[1:2]                                   # title
                    yield from node.args[5:6]                                   # notes, by position
                    yield from (k.value for k in node.keywords if k.arg in ("title", "notes"))
            for value in rows or ():
                for t in ast.walk(value):
                    if isinstance(t, ast.Tuple) and len(t.elts) == 4:
                        yield from (t.elts[0], t.elts[2], t.elts[3])           # not the seed column

    def texts(self):
        """``(line, literal text)`` of every string piece reachable from the roots."""
        seen: set = set()
        for root in self.roots():
            yield from self._texts(root, seen)

    def _texts(self, node, seen):
        if isinstance(node, ast.Constant):
            if isinstance(node.value, str):
                yield node.lineno, node.value
        elif isinstance(node, ast.JoinedStr):
            for part in node.values:
                if isinstance(part, ast.Constant):
                    yield node.lineno, part.value
                else:                       # FormattedValue: its expression, not its format spec
                    yield from self._texts(part.value, seen)
        elif isinstance(node, ast.Name):
            if node.id not in seen:
                seen.add(node.id)
                for value in self.values.get(node.id, ()):
                    yield from self._texts(value, seen)
                for fn in self.helpers.get(node.id, ()):
                    body = fn.body[1:] if ast.get_docstring(fn) is not None else fn.body
                    for stmt in body:
                        yield from self._texts(stmt, seen)
        else:
            for child in ast.iter_child_nodes(node):
                yield from self._texts(child, seen)


def typed_numbers(text: str) -> list[str]:
    """The digit runs of ``text`` that no ``ALLOWED`` form explains."""
    for pattern in ALLOWED.values():
        text = re.sub(pattern, " ", text)
    return re.findall(r"\d+(?:\.\d+)?", text)


def offences(path: Path) -> list[str]:
    m = _Module(path)
    return [f"{path.name}:{line}: {found} typed in {text!r}"
            for line, text in m.texts() if (found := typed_numbers(text))]


def test_every_study_is_scanned():
    assert len(STUDY_FILES) >= 10
    for path in STUDY_FILES:
        assert any(True for _ in _Module(path).roots()), f"{path.name}: no rows or notes found"


@pytest.mark.parametrize("path", STUDY_FILES, ids=lambda p: p.stem)
def test_no_typed_numbers_in_the_report_text(path):
    bad = offences(path)
    assert not bad, "typed numbers (format them from the variable that holds them):\n" + "\n".join(bad)


def test_the_check_catches_a_typed_number(tmp_path):
    """The scanner itself: a typed result is caught in a note, a row and a helper; formatted is fine."""
    src = tmp_path / "study.py"
    src.write_text(
        "LIMIT = 16.4\n"
        "fmt = lambda x: 'unstable at 1 Hz' if x is None else f'{x:.2f}'\n"
        "label = 'seed settings (Fs 50 Hz)'\n"
        "def run():\n"
        "    rows = [('eq. 6.17 limit (Hz)', 'lab: 25', fmt(LIMIT), f'{LIMIT:.1f} Hz, Table 7.1')]\n"
        "    rows.append((f'{label}: gap', '3.1', f'{LIMIT:.3f}', ''))\n"
        "    write_page(p, 'Seed Ch. 7', 'cmd', rows, [], notes=['the limit is 16.4 Hz', f'ratio {LIMIT:.3f}'])\n")
    found = offences(src)
    assert len(found) == 3, found
    assert any("'the limit is 16.4 Hz'" in f for f in found)
    assert any("'unstable at 1 Hz'" in f for f in found)
    assert any("'seed settings (Fs 50 Hz)'" in f for f in found)
    assert typed_numbers("eqs. (9.6)-(9.15), Figs. 4.6, 4.7, Gao (2012), s^2, J1-J9, floor 1 / 2") == []
    assert typed_numbers("Table 7.1 at 5 Hz") == ["5"]
