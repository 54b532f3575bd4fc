"""CI fails where a requirement is missing; a developer's machine skips and names it.

Run as a user would: a child pytest on a two-test file, once with ``$CI`` set and once without,
with a PATH that holds no C compiler and a requirement that cannot import.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parent

BODY = '''
import shutil
from needs import import_or_fail, needs

@needs("a C compiler (cc, gcc or clang; or $CC)", shutil.which("cc") is not None, "apt-get install gcc")
def test_compiles():
    pass

def test_dask():
    import_or_fail("no_such_module_rths", "pip install '.[test]'")
'''


def _child(tmp_path: Path, ci: bool):
    (tmp_path / "test_probe.py").write_text(BODY)
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "CC", "PYTEST_XDIST_WORKER")}
    env["PATH"] = str(tmp_path)                       # no cc, gcc or clang on it
    env["PYTHONPATH"] = str(TESTS)
    if ci:
        env["CI"] = "true"
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", "-o", "addopts=",
                           str(tmp_path / "test_probe.py")], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=120)


def test_ci_without_a_compiler_fails_with_the_reason(tmp_path):
    r = _child(tmp_path, ci=True)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "2 failed" in r.stdout
    assert "CI must provide it: a C compiler (cc, gcc or clang; or $CC) is not on this machine (apt-get install gcc)" \
        in r.stdout
    assert "CI must provide it: no_such_module_rths is not installed" in r.stdout


def test_a_developer_machine_skips_naming_what_to_install(tmp_path):
    r = _child(tmp_path, ci=False)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "2 skipped" in r.stdout
    assert "apt-get install gcc" in r.stdout and "pip install '.[test]'" in r.stdout
