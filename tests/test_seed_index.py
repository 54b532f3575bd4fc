"""The seed index (docs/seed-index.md) names only things that exist.

The page maps each equation, table and figure of the seed to the library name
that implements it, the test that checks it and the report that shows it. This
test keeps the page honest as the code moves:

- every backticked ``rths_design...`` name resolves: the longest importable
  module prefix is imported and the rest is looked up with ``getattr``;
- every backticked ``tests/<file>.py::<name>`` names a file that defines
  ``def <name>`` or ``class <name>`` (a parametrized test without its brackets);
- every backticked path (``reports/...``, ``examples/...``, ``studies/...``,
  ``tests/...``, ``docs/...``) exists;
- the tables cite at least 60 distinct seed items (equations, tables and
  figures, ranges such as ``eqs. (5.9)-(5.15)`` counted item by item), and the
  lookup examples of the page's header, eq. (1.10), Table 7.1 and Fig. 4.7,
  each have a row with a library name.

Every failure lists all the offending entries at once. Beyond importing the
package (shared with the rest of the suite) the checks take a few milliseconds.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "seed-index.md"
COLUMNS = ["seed", "what", "implemented by", "checked by", "shown in"]
PATH_PREFIXES = ("reports/", "examples/", "studies/", "tests/", "docs/")

#: A seed reference: the kind word, then one or more numbers joined by "-", ",", "/" or "and".
_REF = re.compile(r"\b(eqs?\.|Tables?|Figs?\.)\s*((?:\(?\d+\.\d+\)?)(?:\s*(?:-|–|,|/|and)\s*\(?\d+\.\d+\)?)*)")
_NUM = re.compile(r"\(?(\d+)\.(\d+)\)?")


def _kind(word: str) -> str:
    return "eq." if word.startswith("eq") else "Table" if word.startswith("Tab") else "Fig."


def seed_items(cell: str) -> set[tuple[str, int, int]]:
    """``{(kind, chapter, number)}`` cited in a ``seed`` cell; ``a-b`` ranges expanded."""
    items = set()
    for m in _REF.finditer(cell):
        kind = _kind(m.group(1))
        text = m.group(2)
        nums = [(int(a), int(b)) for a, b in _NUM.findall(text)]
        seps = re.findall(r"\)?\s*(-|–|,|/|and)\s*\(?", _NUM.sub("#", text))
        items.update((kind, c, n) for c, n in nums)
        for (c0, n0), sep, (c1, n1) in zip(nums, seps, nums[1:]):
            if sep in "-–" and c0 == c1 and n0 < n1:
                items.update((kind, c0, n) for n in range(n0, n1 + 1))
    return items


def _rows() -> list[tuple[int, dict]]:
    """``(line number, {column: cell})`` of every table row under a ``## Ch.`` heading."""
    rows, in_chapter = [], False
    for i, line in enumerate(PAGE.read_text(encoding="utf-8").splitlines(), 1):
        if line.startswith("## "):
            in_chapter = line.startswith("## Ch.")
            continue
        if not (in_chapter and line.startswith("|")):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells == COLUMNS or set("".join(cells)) <= set("-: "):
            continue
        rows.append((i, dict(zip(COLUMNS, cells)) if len(cells) == len(COLUMNS) else {"bad": line}))
    return rows


def _backticked(text: str) -> list[str]:
    return re.findall(r"`([^`\n]+)`", text)


def _tokens():
    names, tests, paths = set(), set(), set()
    for token in _backticked(PAGE.read_text(encoding="utf-8")):
        if re.fullmatch(r"rths_design(\.\w+)+", token):
            names.add(token)
        elif re.fullmatch(r"tests/\w+\.py::\w+", token):
            tests.add(token)
        elif token.startswith(PATH_PREFIXES) and " " not in token:
            paths.add(token)
    return names, tests, paths


def _resolve(name: str, modules: dict) -> str | None:
    """None if ``name`` resolves, else the reason it does not."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        mod_name = ".".join(parts[:i])
        if mod_name not in modules:
            try:
                modules[mod_name] = importlib.import_module(mod_name)
            except ModuleNotFoundError as exc:
                if exc.name is None or not mod_name.startswith(exc.name):
                    return f"importing {mod_name} fails: {exc}"    # a broken import inside the module
                modules[mod_name] = None
            except Exception as exc:                                 # noqa: BLE001 - report any failure
                return f"importing {mod_name} fails: {type(exc).__name__}: {exc}"
        obj = modules[mod_name]
        if obj is None:
            continue
        for attr in parts[i:]:
            try:
                obj = getattr(obj, attr)
            except AttributeError:
                return f"{mod_name} has no {'.'.join(parts[i:])} (stops at {attr!r})"
        return None
    return "no importable module prefix"


def test_page_exists_and_rows_have_five_columns():
    assert PAGE.is_file(), f"{PAGE} is missing"
    rows = _rows()
    assert rows, "no table rows under '## Ch.' headings"
    bad = [f"line {i}: {r['bad']}" for i, r in rows if "bad" in r]
    no_item = [f"line {i}: {r['seed']}" for i, r in rows if "bad" not in r and not seed_items(r["seed"])]
    assert not bad, "rows without the five columns seed | what | implemented by | checked by | shown in:\n" \
        + "\n".join(bad)
    assert not no_item, "rows whose seed cell cites no equation, table or figure:\n" + "\n".join(no_item)


def test_every_library_name_resolves():
    names, _, _ = _tokens()
    assert names, "the page names no rths_design objects"
    modules: dict = {}
    failures = [f"{n}: {why}" for n in sorted(names) if (why := _resolve(n, modules)) is not None]
    assert not failures, f"{len(failures)} of {len(names)} names do not resolve:\n" + "\n".join(failures)


def test_every_test_reference_exists():
    _, tests, _ = _tokens()
    assert tests, "the page names no tests"
    sources: dict = {}
    missing = []
    for ref in sorted(tests):
        file, name = ref.split("::")
        path = ROOT / file
        if not path.is_file():
            missing.append(f"{ref}: no file {file}")
            continue
        src = sources.setdefault(file, path.read_text(encoding="utf-8"))
        if not re.search(rf"^\s*(?:async\s+def|def|class)\s+{re.escape(name)}\b", src, re.MULTILINE):
            missing.append(f"{ref}: {file} defines no def/class {name}")
    assert not missing, f"{len(missing)} of {len(tests)} test references are stale:\n" + "\n".join(missing)


def test_every_path_exists():
    _, _, paths = _tokens()
    assert any(p.startswith("reports/") for p in paths), "the page names no reports"
    missing = sorted(p for p in paths if not (ROOT / p).exists())
    assert not missing, f"{len(missing)} of {len(paths)} paths do not exist:\n" + "\n".join(missing)


@pytest.mark.parametrize("label, item", [("eq. (1.10)", ("eq.", 1, 10)), ("Table 7.1", ("Table", 7, 1)),
                                         ("Fig. 4.7", ("Fig.", 4, 7))])
def test_lookup_examples_have_a_library_name(label, item):
    rows = [r for _, r in _rows() if "bad" not in r and item in seed_items(r["seed"])]
    assert rows, f"no row cites {label} in its seed cell"
    assert any(re.search(r"`rths_design(\.\w+)+`", r["implemented by"]) for r in rows), \
        f"no row citing {label} names a library object"


def test_at_least_60_distinct_seed_items():
    items = set().union(*(seed_items(r["seed"]) for _, r in _rows() if "bad" not in r))
    assert len(items) >= 60, f"only {len(items)} distinct seed items: {sorted(items)}"


def test_seed_item_parser():
    """The counting itself: ranges expand within a chapter, lists and kinds are read."""
    assert seed_items("eqs. (5.9)-(5.15), Fig. 5.2") == {("eq.", 5, n) for n in range(9, 16)} | {("Fig.", 5, 2)}
    assert seed_items("eqs. (6.9), (6.11)") == {("eq.", 6, 9), ("eq.", 6, 11)}
    assert seed_items("Tables 9.3-9.4 (Phases II-III)") == {("Table", 9, 3), ("Table", 9, 4)}
    assert seed_items("Figs. 6.4, 6.8") == {("Fig.", 6, 4), ("Fig.", 6, 8)}
    assert seed_items("Sec. 7.4") == set()
