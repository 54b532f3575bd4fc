"""The house rules of the package, checked on its source (issue: one-way house).

- Stages import downward only, in the data-flow order of ``STAGES`` (every import counts:
  module level or inside a function, ``import`` or ``from``, relative or absolute).
- The package graph has no cycle.
- Only ``rths_design.io`` touches ``io``'s private modules.
- No library module over 600 lines; every ``cli`` module under 200.
- Every subpackage face (``__init__`` docstring) lists exactly the names of its ``__all__``, and
  every listed name imports.
"""

from __future__ import annotations

import ast
import importlib
import re
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "rths_design"

#: The data flow, lowest first: records -> plant -> uncertainty -> controller -> prediction ->
#: simulation -> design -> diagnosis, then the file formats, the figures and the command line on
#: top. A module may import its own stage or any lower one, never a higher one.
STAGES = [
    {"exceptions", "_lazy", "_worker", "parallel", "_dask_setup"},
    {"polynomial", "validation", "signals", "records", "riccati", "lti", "delays"},
    {"plants"},
    {"identify"},
    {"uncertainty"},
    {"synthesis"},
    {"compensators"},
    {"rths"},
    {"simulate"},
    {"design"},
    {"diagnose"},
    {"io"},
    {"plotting"},
    {"cli", "__main__", "(root)"},
]
LEVEL = {name: i for i, stage in enumerate(STAGES) for name in stage}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _is_module(dotted: str) -> bool:
    path = ROOT.parent.joinpath(*dotted.split("."))
    return path.with_suffix(".py").exists() or (path / "__init__.py").exists()


def _imports():
    """``(module, target, line)`` for every import of an ``rths_design`` module, at any depth."""
    out = []
    for path in sorted(ROOT.rglob("*.py")):
        mod = _module_name(path)
        package = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                    names = [target]
                    if node.module is None:             # from . import x: x may be a module
                        names = [f"{target}.{a.name}" if _is_module(f"{target}.{a.name}") else target
                                 for a in node.names]
                else:
                    names = [node.module or ""]
                out += [(mod, t, node.lineno) for t in names if t.startswith("rths_design")]
            elif isinstance(node, ast.Import):
                out += [(mod, a.name, node.lineno) for a in node.names if a.name.startswith("rths_design")]
    return out


def _stage(mod: str) -> str:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 else "(root)"


def test_every_module_belongs_to_a_stage():
    stages = {_stage(_module_name(p)) for p in ROOT.rglob("*.py")}
    assert stages <= set(LEVEL), f"modules outside the declared stages: {sorted(stages - set(LEVEL))}"


def test_no_upward_import():
    upward = [f"{mod}:{line} imports {target}" for mod, target, line in _imports()
              if LEVEL[_stage(target)] > LEVEL[_stage(mod)]]
    assert not upward, "upward imports:\n" + "\n".join(upward)


def test_no_package_cycle():
    graph = defaultdict(set)
    for mod, target, _ in _imports():
        a, b = _stage(mod), _stage(target)
        if a != b:
            graph[a].add(b)
    seen, stack, cycles = set(), [], []

    def visit(node):
        if node in stack:
            cycles.append(stack[stack.index(node):] + [node])
            return
        if node in seen:
            return
        seen.add(node)
        stack.append(node)
        for nxt in sorted(graph[node]):
            visit(nxt)
        stack.pop()

    for node in sorted(graph):
        visit(node)
    assert not cycles, f"package cycles: {cycles}"


def test_only_io_touches_its_private_modules():
    bad = [f"{mod}:{line} imports {target}" for mod, target, line in _imports()
           if re.match(r"rths_design\.io\._", target) and not mod.startswith("rths_design.io")]
    assert not bad, "\n".join(bad)


def test_module_sizes():
    big = {str(p.relative_to(ROOT)): n for p in ROOT.rglob("*.py")
           if (n := len(p.read_text().splitlines())) > (200 if p.parent.name == "cli" else 600)}
    assert not big, f"modules over the limit (600 lines; cli/ 200): {big}"


def _packages():
    return sorted(p.parent for p in ROOT.rglob("__init__.py"))


def _listed(doc: str) -> set:
    """Names in the table-of-contents lines of a package docstring: the comma-separated names
    before the first run of two spaces, in lines under a dashed section underline."""
    names, in_section = set(), False
    lines = doc.splitlines()
    for i, line in enumerate(lines):
        if re.fullmatch(r"-{3,}", line.strip()):
            in_section = True
            continue
        if not line.strip():
            in_section = in_section and not (i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1].strip()))
            continue
        if in_section and i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1].strip()):
            continue                                        # the next section's title
        if in_section and not line.startswith(" "):
            head = re.split(r"\s{2,}", line.strip())[0]
            names |= {n.strip() for n in head.split(",") if n.strip()}
    return names


@pytest.mark.parametrize("package", _packages(), ids=lambda p: _module_name(p / "__init__.py"))
def test_package_face_lists_exactly_its_exports(package):
    name = _module_name(package / "__init__.py")
    mod = importlib.import_module(name)
    exported = set(mod.__all__) - {"__version__"}
    listed = _listed(mod.__doc__ or "")
    assert listed == exported, (f"{name}: listed but not exported {sorted(listed - exported)}; "
                                f"exported but not listed {sorted(exported - listed)}")
    for n in exported:
        assert getattr(mod, n) is not None, f"{name}.{n} does not import"
