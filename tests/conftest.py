"""Session settings and fixtures for every test package: reproducible hypothesis profiles,
both kernel backends, and the planned example (tests.support.plans, a plugin)."""

from __future__ import annotations

import pytest
from hypothesis import Phase, settings

pytest_plugins = ["tests.support.plans"]

# Reproducible property tests by default (CI, `make test`): the same examples every
# run, no time-consuming "explain" phase. Explore with --hypothesis-profile=explore.
settings.register_profile(
    "default",
    derandomize=True,
    phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink],
)
settings.register_profile("explore", derandomize=False, max_examples=500)
settings.load_profile("default")


@pytest.fixture(params=["c", "numpy"], scope="session")
def kernels(request: pytest.FixtureRequest):
    """The generated kernel library on each backend."""
    from weldgen.kernels import library

    return library(request.param)
