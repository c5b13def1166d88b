"""Plan a cell file into an output folder: the work of ``weldgen plan``.

Public name: :func:`plan_cell_to_dir`, called by ``weldgen plan`` and by the layout search
for the best layout's ``plan/`` folder. The files are described in README.md and
docs/errors.md lists what it raises.
"""

from __future__ import annotations

import dataclasses
import os
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

from ..errors import CellWarning

__all__ = ["plan_cell_to_dir"]


def plan_cell_to_dir(
    cell_path: str | os.PathLike[str],
    output: str | os.PathLike[str],
    *,
    force: bool = False,
    allow_unreachable: bool = False,
    allow_outside_limits: bool = False,
    allow_collisions: bool = False,
    figures: bool = True,
    strict: bool = False,
    progress: Callable[[str], None] | None = None,
) -> str:
    """Plan the cell file ``cell_path`` and write the plan as the folder ``output``.

    Parameters
    ----------
    cell_path
        The cell file (TOML).
    output
        The output folder; named as given in the progress messages and the summary.
    force
        Replace a non-empty ``output``.
    allow_unreachable
        Plan even where weld points are out of reach (counted in ``report.json``).
    allow_outside_limits
        Plan even where a joint fits its position limits at no whole number of turns
        (``report.json``: ``choices``, ``limits``).
    allow_collisions
        Plan even where bodies stay closer than ``[constraints] clearance``
        (``report.json``: ``clearance.too_close``; ``clearance.csv``).
    figures
        Write the PNG figures (with the wrist constraint on, also plan the cell with it
        off for the comparison figure).
    strict
        Refuse the likely mistakes of ``docs/errors.md`` (*Warnings*) as errors; otherwise
        each is issued as a :class:`~weldgen.errors.CellWarning` (``warnings.warn``) and
        listed in ``report.json``.
    progress
        Called with each progress message (``"writing out"``, the coordinator's steps).

    Returns
    -------
    str
        The one-line summary ``weldgen plan`` prints: ``"<samples> samples (<case>
        <count>, ...), welding <side> -> <output>"``.

    Raises
    ------
    CellError, GeometryError, UnreachableError, JointLimitError, CollisionError, OutputError
        As :func:`weldgen.cell.load_cell`, :func:`weldgen.planning.coordinator.plan` and
        :func:`weldgen.io.atomic.write_plan_dir` raise them; with ``strict``, the
        :class:`CellError` of the first warning.
    """
    from .. import __version__, kernels
    from ..cell import load_cell
    from ..planning.coordinator import plan
    from ..planning.plan_warnings import plan_warnings
    from .atomic import csv_text, write_plan_dir
    from .bodies_file import write_bodies
    from .figures import write_figures
    from .plan_files import clearance_columns, report, trajectory_columns

    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    cell = load_cell(Path(cell_path))
    timings = {"load_cell": time.perf_counter() - t0}
    _issue(cell.warnings, strict)
    result = plan(
        cell, allow_unreachable=allow_unreachable, allow_outside_limits=allow_outside_limits,
        allow_collisions=allow_collisions, progress=say,
    )  # fmt: skip
    timings.update(result.timings)
    side, found = plan_warnings(cell, result)
    _issue(found, strict)
    other = None
    if figures and cell.constraints.theta5:
        say("wrist constraint off, for the comparison figure")
        free = dataclasses.replace(
            cell, constraints=dataclasses.replace(cell.constraints, theta5=False)
        )
        # the same choices (table, branch at the first sample), the constraint off
        other = plan(
            free, allow_unreachable=True, allow_outside_limits=True, weld=result.weld,
            arm_branch=result.choices["chosen"]["arm_branch"], allow_over_limits=True,
            clearance=False,
        )  # fmt: skip
    t = time.perf_counter()
    files = {
        "trajectory.csv": csv_text(trajectory_columns(result)),
        "cell.json": cell.to_json_dict(version=__version__, backend=kernels.backend),
    }
    if result.clearance is not None:
        files["clearance.csv"] = csv_text(clearance_columns(result))
    timings["write_trajectory"] = time.perf_counter() - t
    files["report.json"] = report(
        cell, result, timings, warnings=(*cell.warnings, *found), side=side
    )
    bodies = result.clearance_bodies

    def extra(folder: Path) -> None:
        if bodies is not None:
            write_bodies(folder, bodies)
        if figures:
            write_figures(result, folder, unconstrained=other, cell=cell)

    say(f"writing {output}")
    write_plan_dir(Path(output), files, force=force, extra=extra)
    counts = files["report.json"]["cases"]
    summary = ", ".join(f"{k} {v}" for k, v in counts.items() if v)
    welding = f"welding {side.describe()}"
    return f"{result.weld.n_samples} samples ({summary}), {welding} -> {output}"


def _issue(found: Sequence[CellWarning], strict: bool) -> None:
    """Warn of each likely mistake; with ``strict``, raise the first as a CellError."""
    if strict and found:
        error = found[0].as_error()
        if len(found) > 1:
            error.problem += f"; and {len(found) - 1} more: " + ", ".join(w.code for w in found[1:])
        raise error
    for warning in found:
        warnings.warn(warning, stacklevel=3)
