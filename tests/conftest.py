"""Shared fixtures: both kernel backends, and the tests' own reference kinematics."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from hypothesis import Phase, settings

# Reproducible property tests by default (CI, `make test`): the same examples every
# run, no time-consuming "explain" phase. Explore with --hypothesis-profile=explore.
settings.register_profile(
    "default",
    derandomize=True,
    phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink],
)
settings.register_profile("explore", derandomize=False, max_examples=500)
settings.load_profile("default")

sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(params=["c", "numpy"], scope="session")
def kernels(request: pytest.FixtureRequest):
    """The generated kernel library on each backend."""
    from weldgen.kernels import library

    return library(request.param)
