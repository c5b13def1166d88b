"""The warnings that need a plan, the welded side, ``--strict`` and the warnings in
``report.json`` (issue 19, item 1; docs/errors.md, *Warnings*). Positions are judged
from ``trajectory.csv`` and the cell's numbers, not from the runtime's kinematics."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from tests.support.cells import (
    CONTRACT_CELL,
    contract_cell,
    make_seam,
    per_cell_cache,
    without_motion_limits,
)
from tests.support.plan_check import load
from weldgen.cli import main

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))
PLATE = make_seam("z", "sqrt(lam**2 + 50**2)", "atan2(50, lam)", "0", "[-100, 100]")


@pytest.fixture(autouse=True)
def numpy_backend() -> Iterator[None]:
    with per_cell_cache("numpy"):
        yield


def _edit(old: str, new: str, text: str = CONTRACT_CELL) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def _plan(tmp_path: Path, text: str, capsys, *extra: str) -> tuple[int, str, str, Path]:
    cell, out = tmp_path / "cell.toml", tmp_path / "out"
    cell.write_text(text)
    code = main(["plan", str(cell), "-o", str(out), "-q", "--no-figures", "--force", *extra])
    stdout, err = capsys.readouterr()
    return code, stdout, err, out


def _warned(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith("weldgen: warning: ")]


def _report_codes(out: Path) -> list[tuple[str, str]]:
    report = json.loads((out / "report.json").read_text())
    return [(w["code"], w["key"]) for w in report["warnings"]]


#: Examples whose paper-rule track steps faster than the default limits allow at 10 mm/s:
#: `weldgen plan` stops on them (WeldSpeedError, docs/examples.md); planned here without
#: motion limits, to see their warnings.
STOP_AT_THEIR_TRACK_STEP = ("skewed_pipe_poor_layout.toml", "wrist_singularity.toml")

#: The layout search's poor start collides by design (the part goes through the arm's
#: base, docs/examples.md): planned here with collisions allowed, to see its warnings.
COLLIDE = ("skewed_pipe_poor_layout.toml",)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_the_examples_plan_without_warnings(path: Path, tmp_path: Path, capsys) -> None:
    text = path.read_text()
    if path.name in STOP_AT_THEIR_TRACK_STEP:
        text = without_motion_limits(text)
    extra = ("--allow-collisions",) if path.name in COLLIDE else ()
    code, stdout, err, out = _plan(tmp_path, text, capsys, "--strict", *extra)
    assert code == 0, err
    assert _warned(err) == [] and _report_codes(out) == []
    side = json.loads((out / "report.json").read_text())["welded_side"]
    assert f"welding the {side['side']}" in stdout or "facing" in stdout


def test_a_pipe_welded_from_inside(tmp_path: Path, capsys) -> None:
    # (the forearm passes through the pipe: planned with collisions allowed)
    text = contract_cell(make_seam("200 - r", "200", "lam/200", "lam", "[0, 200]"))
    code, stdout, err, out = _plan(
        tmp_path, text, capsys, "--allow-unreachable", "--allow-collisions"
    )
    assert code == 0, err
    assert "welding the inside of the part" in stdout
    (line,) = [w for w in _warned(err) if "[part] surface" in w]
    assert "negate [part] surface" in line
    assert ("weld-inside", "part.surface") in _report_codes(out)
    side = json.loads((out / "report.json").read_text())["welded_side"]
    assert side["side"] == "inside" and side["share"] == 1.0
    # the same pipe from outside: the side is said, and nothing is suspected
    text = contract_cell(make_seam("r - 200", "200", "lam/200", "lam", "[0, 200]"))
    code, stdout, err, out = _plan(tmp_path, text, capsys, "--allow-unreachable")
    assert code == 0 and "welding the outside of the part" in stdout and _warned(err) == []


def test_strict_refuses_and_writes_nothing(tmp_path: Path, capsys) -> None:
    text = contract_cell(make_seam("200 - r", "200", "lam/200", "lam", "[0, 200]"))
    code, stdout, err, out = _plan(
        tmp_path, text, capsys, "--allow-unreachable", "--allow-collisions", "--strict"
    )
    assert code == 2 and stdout == "" and not out.exists()
    (line,) = err.splitlines()
    assert line.startswith("weldgen: error: ") and "[part] surface" in line
    assert line.endswith("(--strict)")
    # a load-time warning stops before planning
    text = _edit("rpy_deg = [0, 0, 90]", "rpy_deg = [0, 0, 1.5708]")
    code, _, err, out = _plan(tmp_path, text, capsys, "--strict")
    assert code == 2 and not out.exists()
    assert "[table] base.rpy_deg: 1.571 look(s) like radians" in err


def test_a_plate_faces_up_and_its_weave_is_refined_not_lost(tmp_path: Path, capsys) -> None:
    layout = "part = { xyz = [0, 0, -1000], rpy_deg = [0, 0, 0] }"
    plate = contract_cell(PLATE).replace(layout, "part = { xyz = [0, 0, 0], rpy_deg = [0, 0, 0] }")
    weave = plate.replace("weave = { amplitude = 0, wavelength = 10 }",
                          "weave = { amplitude = 2, wavelength = 4 }").replace(
                          "spacing = 4", "spacing = 2")  # fmt: skip
    # The weave's first sample accelerates the track beyond 2000 mm/s^2 at 10 mm/s.
    weave = without_motion_limits(weave)
    code, stdout, err, out = _plan(tmp_path, weave, capsys, "--allow-unreachable")
    assert code == 0, err
    assert "welding the side of the part facing +z (part frame)" in stdout
    assert [w for w in _warned(err) if "weave" in w]
    assert ("weave-aliasing", "process.spacing") in _report_codes(out)
    cols, cell, _ = load(out)
    assert cell["process"]["spacing"] == 1.0
    s = np.asarray(cols["s"], dtype=float)
    assert np.allclose(np.diff(s), 1.0, atol=1e-6)
    # the seam is y = 50 on the plate z = 0; the weave moves it sideways, within the plate
    y = np.asarray(cols["part_y"], dtype=float)
    assert np.abs(np.asarray(cols["part_z"], dtype=float)).max() < 1e-9
    assert abs(np.abs(y - 50).max() - 2.0) < 1e-6  # samples fall on the crests


def test_weld_points_below_the_floor_and_in_the_base(tmp_path: Path, capsys) -> None:
    low = _edit("[980, 0, 900]", "[980, 0, -900]")
    code, _, err, out = _plan(tmp_path, low, capsys, "--allow-unreachable")
    assert code == 0, err
    assert ("weld-below-floor", "table.base") in _report_codes(out)
    cols, _, _ = load(out)
    assert np.asarray(cols["world_z"], dtype=float).min() < -1.0  # the judge's own reading
    near = _edit("[980, 0, 900]", "[100, 0, 500]")  # the part in the arm's base: it collides
    code, _, err, out = _plan(tmp_path, near, capsys, "--allow-unreachable", "--allow-collisions")
    assert code == 0, err
    assert ("weld-inside-base", "table.base") in _report_codes(out)
    (line,) = [w for w in _warned(err) if "inside the arm's base" in w]
    assert "the table base" in line


def test_a_fillet_faces_its_bisector(tmp_path: Path, capsys) -> None:
    path = next(p for p in EXAMPLES if p.name == "plate_fillet.toml")
    code, stdout, err, out = _plan(tmp_path, path.read_text(), capsys)
    assert code == 0, err
    assert "welding the side of the part facing (0.71, 0, 0.71) (part frame)" in stdout
    cols, _, _ = load(out)
    normal = np.stack([np.asarray(cols[f"part_n{a}"], dtype=float) for a in "xyz"], -1)
    assert np.abs(normal - np.array([1, 0, 1]) / np.sqrt(2)).max() < 1e-12  # the judge's own
