"""What a test needs from the machine: skipped with the install line outside CI, a failure in CI.

CI (``$CI`` set, as ``.ci/run`` runs) installs everything the suite needs, so a missing
compiler or package there is a broken CI, not a test to skip: it fails the run and says what is
missing. On a developer's machine the test skips and names what to install.
"""

from __future__ import annotations

import functools
import importlib
import os

import pytest

__all__ = ["missing", "needs", "import_or_fail"]


def missing(what: str, install: str) -> None:
    """Skip (outside CI) or fail (with ``$CI`` set) because ``what`` is not on this machine."""
    msg = f"{what} is not on this machine ({install})"
    if os.environ.get("CI"):
        pytest.fail(f"CI must provide it: {msg}", pytrace=False)
    pytest.skip(msg)


def needs(what: str, present: bool, install: str):
    """Decorator: the test runs when ``present``; otherwise :func:`missing`."""
    def deco(fn):
        if present:
            return fn

        @functools.wraps(fn)
        def absent(*args, **kwargs):
            missing(what, install)
        return absent
    return deco


def import_or_fail(module: str, install: str):
    """``importlib.import_module(module)``, or :func:`missing` (at collection: a skipped module
    outside CI, a collection error in CI)."""
    try:
        return importlib.import_module(module)
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail(f"CI must provide it: {module} is not installed ({install})", pytrace=False)
        pytest.skip(f"{module} is not installed ({install})", allow_module_level=True)
