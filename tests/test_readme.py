"""README.md runs as written: its console examples print what it shows, its Python examples pass.

The tour's ``console`` blocks are run in order, in a scratch directory that sees the bundled
``examples/`` (every other file a command reads is made by a command before it): each
``$ rths-design ...`` command must exit 0 and print every line shown under it, in order (a line
``...`` stands for any number of lines). The ``>>>`` examples run as doctests in the same
directory. The robust design (``--optimize``) takes a minute as written: the default run makes
it with a small budget and checks only that it succeeds; the slow run checks its output too.
The default run calls the CLI's ``main`` in this process (each command would otherwise pay the
3-4 s import again: 80 of the tour's 119 s); the slow run starts every command as its own
process, as a user's shell does (and tests/test_cli.py runs the console script as a process).
"""

from __future__ import annotations

import doctest
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from cli_in_process import run_main

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def _console_commands(text: str) -> list:
    """``(argv, expected lines)`` of every ``$ rths-design`` command in the console blocks."""
    out = []
    for block in re.findall(r"```console\n(.*?)```", text, flags=re.S):
        lines = block.splitlines()
        i = 0
        while i < len(lines):
            line = lines[i]
            if not line.startswith("$ "):
                i += 1
                continue
            cmd = line[2:]
            while cmd.endswith("\\"):
                i += 1
                cmd = cmd[:-1] + " " + lines[i].strip()
            i += 1
            expected = []
            while i < len(lines) and not lines[i].startswith("$ "):
                expected.append(lines[i].rstrip())
                i += 1
            argv = shlex.split(cmd.split("  #")[0])
            assert argv[0] == "rths-design", f"README console commands run rths-design, got {cmd!r}"
            out.append((argv[1:], [e for e in expected if e.strip()]))
    return out


def _matches(expected: list, actual: list) -> str | None:
    """None if every expected line appears in ``actual`` in order (``...`` skips); else the first
    line that does not."""
    pos = 0
    for line in expected:
        if line.strip() == "...":
            continue
        while pos < len(actual) and actual[pos].rstrip() != line:
            pos += 1
        if pos == len(actual):
            return line
        pos += 1
    return None


@pytest.fixture(scope="module")
def tour_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("tour")
    (d / "examples").symlink_to(ROOT / "examples")
    return d


def _run_tour(tour_dir: Path, *, full: bool):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    failures = []
    commands = _console_commands(README.read_text())
    assert len(commands) >= 10, "the README's tour lost its console examples"
    for argv, expected in commands:
        check = True
        if "--optimize" in argv and not full:
            argv = [a if i == 0 or argv[i - 1] != "--budget" else "16" for i, a in enumerate(argv)]
            check = False
        if full:
            proc = subprocess.run([sys.executable, "-m", "rths_design", *argv], cwd=tour_dir, env=env,
                                  capture_output=True, text=True, timeout=900)
            rc, stdout, stderr = proc.returncode, proc.stdout, proc.stderr
        else:
            rc, stdout, stderr = run_main(argv, tour_dir)
        if rc != 0:
            failures.append(f"rths-design {' '.join(argv)}: exit {rc}: {stderr.strip()}")
            continue
        missing = _matches(expected, stdout.splitlines()) if check else None
        if missing is not None:
            failures.append(f"rths-design {' '.join(argv)}: does not print {missing!r}; it printed:\n{stdout}")
    assert not failures, "\n\n".join(failures)


def test_readme_tour_runs_as_written(tour_dir):
    _run_tour(tour_dir, full=False)


@pytest.mark.slow
def test_readme_tour_with_the_full_robust_design(tmp_path):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    _run_tour(tmp_path, full=True)


def test_readme_python_examples(tour_dir, monkeypatch):
    monkeypatch.chdir(tour_dir)
    result = doctest.testfile(str(README), module_relative=False, optionflags=doctest.ELLIPSIS, verbose=False)
    assert result.attempted >= 5 and result.failed == 0


def test_readme_opens_with_the_two_commands():
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), flags=re.S)
    assert "pip install . && rths-design design examples/" in blocks[0]
    assert 'pip install ".[test]" && python -m pytest -q -n 2' in blocks[1]
    ci = (ROOT / ".ci" / "run").read_text()
    assert blocks[1].strip() in ci, ".ci/run must run exactly the README's test command"
