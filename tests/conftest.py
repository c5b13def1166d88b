"""Shared fixtures: both kernel backends, the example planned coarsely, and the tests' own
reference kinematics."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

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


@pytest.fixture(params=["c", "numpy"], scope="session")
def kernels(request: pytest.FixtureRequest):
    """The generated kernel library on each backend."""
    from weldgen.kernels import library

    return library(request.param)


EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "skewed_pipe.toml"


class PlannedExample(NamedTuple):
    """``examples/skewed_pipe.toml`` with another sample spacing, and its plan."""

    cell: Path
    """The cell file (TOML) as planned."""
    plan: Path
    """The plan folder ``weldgen plan cell -o plan --no-figures`` wrote."""


@pytest.fixture(scope="session")
def planned_example(
    tmp_path_factory: pytest.TempPathFactory,
) -> Callable[[int], PlannedExample]:
    """Factory: ``planned_example(spacing)`` plans the example with ``[process] spacing``
    in mm (its own is 2 mm) once per session and spacing.

    The folders are shared by every test of the session: read them, or copy them
    (``shutil.copytree``) before changing anything.
    """
    from weldgen.cli import main

    made: dict[int, PlannedExample] = {}

    def make(spacing: int) -> PlannedExample:
        if spacing not in made:
            d = tmp_path_factory.mktemp(f"skewed_pipe_spacing_{spacing}")
            text = EXAMPLE.read_text()
            assert text.count("spacing = 2\n") == 1
            cell = d / "cell.toml"
            cell.write_text(text.replace("spacing = 2\n", f"spacing = {spacing}\n"))
            plan = d / "plan"
            assert main(["plan", str(cell), "-o", str(plan), "-q", "--no-figures"]) == 0
            made[spacing] = PlannedExample(cell=cell, plan=plan)
        return made[spacing]

    return make
