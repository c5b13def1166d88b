"""Shared fixtures: both kernel backends, and the tests' own reference kinematics."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(params=["c", "numpy"], scope="session")
def kernels(request: pytest.FixtureRequest):
    """The generated kernel library on each backend."""
    from weldgen.kernels import library

    return library(request.param)
