"""The paper's example planned through the command line once per session: a pytest plugin
(tests/conftest.py lists it in ``pytest_plugins``), so its fixtures reach every package."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import pytest

#: The paper's example cell (Section V), as shipped.
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "skewed_pipe.toml"

#: The moving joints of the example, and of any cell whose table has joint 1 fixed: the
#: track, the arm, the two free table joints; the exports name them so.
MOVING_JOINTS = ["track", *(f"q{i}" for i in range(1, 7)), "table_2", "table_3"]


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


@pytest.fixture(scope="session")
def plan_dir(planned_example: Callable[[int], PlannedExample]) -> Path:
    """The plan folder of the example at 20 mm spacing (110 samples), shared: read only.

    A module that needs another spacing defines its own ``plan_dir``.
    """
    return planned_example(20).plan


def before_clearance(plan: Path, folder: Path) -> Path:
    """A copy of the plan folder ``plan`` in ``folder`` as ``weldgen plan`` wrote it before
    the clearance check (issue 18): no ``bodies.json``, no STL files, no ``clearance.csv``
    or ``fig13_clearance.png``, no ``clearance`` section in ``report.json``."""
    import json
    import shutil

    shutil.copytree(plan, folder)
    for name in ("bodies.json", "clearance.csv", "fig13_clearance.png"):
        (folder / name).unlink(missing_ok=True)
    for stl in folder.glob("*.stl"):
        stl.unlink()
    report = json.loads((folder / "report.json").read_text())
    report.pop("clearance", None)
    (folder / "report.json").write_text(json.dumps(report, indent=1))
    return folder
