"""Every exported entry point documents itself (python-control's docstring test habit).

For each function and class in the ``__all__`` of a public module of the package: a numpydoc
docstring with a ``Parameters`` section (functions that take arguments; classes: ``Parameters``
or ``Attributes``), a ``Returns`` section (functions) and an ``Examples`` section with at least
one doctest line. The examples themselves run in the default suite (``--doctest-modules``), so a
wrong one fails there. Citations of the seed use one spelling, ``eq. (6.16)``.
"""

from __future__ import annotations

import importlib
import inspect
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "rths_design"

#: The public faces whose exports are checked (subpackages and the foundation modules).
MODULES = ["io", "plants", "identify", "uncertainty", "synthesis", "compensators", "rths", "simulate", "design",
           "diagnose", "lti", "signals", "validation", "records", "riccati", "polynomial", "exceptions",
           "plotting", "cli"]


def _entry_points():
    seen, out = set(), []
    for m in MODULES:
        mod = importlib.import_module(f"rths_design.{m}")
        for name in mod.__all__:
            obj = getattr(mod, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) or id(obj) in seen:
                continue
            if not getattr(obj, "__module__", "").startswith("rths_design"):
                continue
            seen.add(id(obj))
            out.append(pytest.param(obj, id=f"{obj.__module__}.{name}"))
    return out


def _section(doc: str, title: str) -> bool:
    return re.search(rf"^{title}\n-{{{len(title)}}}$", doc, re.M) is not None


@pytest.mark.parametrize("obj", _entry_points())
def test_numpydoc_sections(obj):
    doc = inspect.getdoc(obj) or ""
    missing = []
    if inspect.isfunction(obj):
        if [p for p in inspect.signature(obj).parameters if p != "self"] and not _section(doc, "Parameters"):
            missing.append("Parameters")
        if not (_section(doc, "Returns") or _section(doc, "Yields")):
            missing.append("Returns")
    elif not (_section(doc, "Parameters") or _section(doc, "Attributes")):
        missing.append("Parameters or Attributes")
    if not _section(doc, "Examples") or ">>> " not in doc.split("Examples", 1)[-1]:
        missing.append("Examples (with a doctest)")
    assert not missing, f"{obj.__module__}.{obj.__qualname__}: missing {', '.join(missing)}"


def test_one_citation_spelling():
    """``eq. 6.16`` and ``eqs. 9.6-9.15`` are written ``eq. (6.16)`` and ``eqs. (9.6)-(9.15)``, also where
    a line break (and a comment's ``#``) falls between ``eq.`` and the number."""
    bad = []
    for path in sorted(ROOT.rglob("*.py")):
        text = re.sub(r"\n\s*#?\s*", " ", path.read_text())
        bad += [f"{path.relative_to(ROOT)}: ...{m.group(0)}..." for m in re.finditer(r".{0,30}\beqs?\.\s+\d[\d.]*", text)]
    assert not bad, "\n".join(bad)
