"""Shared fixtures and the deterministic hypothesis profile."""

from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings
from threadpoolctl import threadpool_limits

# One BLAS thread in every test process: the README's command runs two pytest-xdist workers on
# two cores, and each worker's own BLAS threads would only contend with the other worker (measured:
# 30% more CPU time). The results do not depend on it (the parallel tests compare bit for bit).
threadpool_limits(1)

# Deterministic property tests: the same command gives the same examples.
settings.register_profile("rths", derandomize=True, deadline=None, max_examples=150,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("rths")

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def examples() -> Path:
    return ROOT / "examples"
