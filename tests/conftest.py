"""Shared fixtures and the deterministic hypothesis profile."""

from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

# Deterministic property tests: the same command gives the same examples.
settings.register_profile("rths", derandomize=True, deadline=None, max_examples=150,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("rths")

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def examples() -> Path:
    return ROOT / "examples"
