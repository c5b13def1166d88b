"""The clearance check through ``weldgen plan`` (docs/clearance.md): constructed collisions
stop with the documented error naming the bodies, the samples and the depth, and
``--allow-collisions`` reports them; the distances are recomputed here from the plan
folder's ``cell.json`` and ``trajectory.csv`` with the tests' own kinematics
(tests/support/dh_reference.py) and analytic solids, not the runtime's."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.support import dh_reference as ref
from tests.support.plan_check import load
from weldgen.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SKEWED = (EXAMPLES / "skewed_pipe.toml").read_text()
TOL = 0.6  # mm: the check's sampling error (0.25) and the part solid's, with room


def _with_part(part: str, seam: str, text: str = SKEWED) -> str:
    """``text`` with its ``[part]`` and ``[seam]`` sections replaced."""
    a, b = text.index("[part]"), text.index("[torch]")
    return text[:a] + part + "\n" + seam + "\n" + text[b:]


def _plan(tmp_path: Path, text: str, *flags: str, name: str = "plan") -> tuple[int, Path]:
    cell = tmp_path / f"{name}.toml"
    cell.write_text(text)
    out = tmp_path / name
    return main(["plan", str(cell), "-o", str(out), "-q", "--no-figures", *flags]), out


def _torch_surface(cell: dict, cols: dict, rings: int = 301, around: int = 144) -> np.ndarray:
    """Points (N, M, 3) on the torch body's surface in the part frame: the cylinder of
    ``[torch] radius`` from the flange to the tip (side and both end discs), mm."""
    d = np.asarray(cols["track_d"], dtype=float)
    q = np.stack([np.asarray(cols[f"q{i}"], dtype=float) for i in range(1, 7)], -1)
    k = len(cell["table"]["dh"])
    tbl = np.stack([np.asarray(cols[f"tbl_q{j}"], dtype=float) for j in range(1, k + 1)], -1)
    O_T_tip = ref.tool_pose(cell, d, q)
    O_T_6 = O_T_tip @ np.linalg.inv(np.array(cell["robot"]["tool"], dtype=float))
    table = cell["table"]
    part_T_O = np.linalg.inv(ref.part_pose(table["base"], table["dh"], table["part"], tbl))
    tip, flange = O_T_tip[:, :3, 3], O_T_6[:, :3, 3]
    axis = tip - flange
    length = np.linalg.norm(axis, axis=1, keepdims=True)
    u = axis / length
    helper = np.where(np.abs(u[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(u, e1)
    radius = float(cell["torch"]["radius"])
    phi = np.linspace(0, 2 * np.pi, around, endpoint=False)
    ring = np.cos(phi)[None, :, None] * e1[:, None] + np.sin(phi)[None, :, None] * e2[:, None]
    along = np.linspace(0, 1, rings)
    side = flange[:, None, None] + along[None, None, :, None] * axis[:, None, None]
    side = side + radius * ring[:, :, None]
    discs = [
        end[:, None, None]
        + (radius * np.linspace(0, 1, 11))[None, None, :, None] * ring[:, :, None]
        for end in (tip, flange)
    ]
    pts = np.concatenate(
        [side.reshape(len(d), -1, 3)] + [x.reshape(len(d), -1, 3) for x in discs], 1
    )
    return np.einsum("nij,nmj->nmi", part_T_O[:, :3, :3], pts) + part_T_O[:, None, :3, 3]


def _box_sdf(p: np.ndarray, extent: np.ndarray) -> np.ndarray:
    e = np.asarray(extent, dtype=float)
    c, h = e.mean(axis=1), (e[:, 1] - e[:, 0]) / 2
    qq = np.abs(p - c) - h
    return np.linalg.norm(np.maximum(qq, 0), axis=-1) + np.minimum(qq.max(axis=-1), 0)


def _too_close(report: dict, a: str, b: str) -> list[dict]:
    return [r for r in report["clearance"]["too_close"] if sorted(r["pair"]) == sorted([a, b])]


INSIDE_PIPE = _with_part(
    '[part]\nsurface = "100 - r"\nextent = [[-130, 130], [-130, 130], [900, 1100]]\n',
    '[seam]\nr = "100"\nalpha = "lam/100"\nz = "1000"\nlam = [0, 100]\n',
)


def test_inside_pipe_weld_stops_naming_the_torch_and_the_part(tmp_path, capsys):
    """A weld on the inside of a 200 mm pipe: the torch reaches through the opposite wall
    (issue 18). The plan stops (exit 2) and the message names torch and part."""
    code, out = _plan(tmp_path, INSIDE_PIPE)
    err = capsys.readouterr().err
    assert code == 2 and not out.exists()
    assert "clearance:" in err and "collide: penetration" in err
    assert "torch and part" in err and "--allow-collisions" in err


def test_inside_pipe_depth_is_the_torch_in_the_wall(tmp_path):
    """With --allow-collisions: report.json's torch/part stretch, its depth equal to the
    deepest point of the torch's surface in the wall ``{r > 100} ∩ extent``, recomputed."""
    code, out = _plan(tmp_path, INSIDE_PIPE, "--allow-collisions")
    assert code == 0
    cols, cell, report = load(out)
    (run,) = _too_close(report, "torch", "part")
    n = len(cols["s"])
    assert (run["first"], run["last"]) == (0, n - 1)
    p = _torch_surface(cell, cols)
    solid = np.maximum(100 - np.hypot(p[..., 0], p[..., 1]), _box_sdf(p, cell["part"]["extent"]))
    want = solid.min(axis=1)
    assert run["min_distance"] == pytest.approx(want.min(), abs=TOL)
    assert want[run["sample"]] == pytest.approx(want.min(), abs=TOL)
    assert want.min() < -10  # a real penetration, not a graze
    rows = np.loadtxt(out / "clearance.csv", delimiter=",", skiprows=1, usecols=(0, 1))
    assert rows.shape == (n, 2) and (rows[:, 1] <= want + TOL).all()


def test_plain_pipe_clearance_is_the_torch_tip_over_the_surface(tmp_path):
    """The outside of a plain pipe ``r - 100``: no collision; the torch/part minimum equals
    the distance of the torch's surface to ``{r < 100} ∩ extent`` recomputed here (about
    ``stickout cos(beta1) - radius sin(beta1)`` = 11.9 mm)."""
    text = _with_part(
        '[part]\nsurface = "r - 100"\n',
        '[seam]\nr = "100"\nalpha = "lam/100"\nz = "lam/4 + 900"\nlam = [0, 400]\n',
    )
    code, out = _plan(tmp_path, text)
    assert code == 0
    cols, cell, report = load(out)
    section = report["clearance"]
    assert section["too_close"] == []
    (entry,) = [e for e in section["pairs"] if sorted(e["pair"]) == ["part", "torch"]]
    p = _torch_surface(cell, cols)
    solid = np.maximum(np.hypot(p[..., 0], p[..., 1]) - 100, _box_sdf(p, cell["part"]["extent"]))
    want = solid.min(axis=1)
    assert entry["min_distance"] == pytest.approx(want.min(), abs=TOL)
    assert 11.0 < want.min() < 13.0
    assert section["minimum"]["distance"] <= entry["min_distance"] + 1e-9
    assert section["minimum"]["distance"] >= section["margin"]


def test_part_inside_the_arm_base(tmp_path, capsys):
    """The table put at the arm's foot (issue 19's weld-inside-base layout): the plan stops
    naming the arm's base column and a body of the table or the part."""
    text = SKEWED.replace(
        "xyz = [980, 0, 900], rpy_deg = [0, 0, 90]", "xyz = [150, 0, 700], rpy_deg = [0, 0, 90]"
    )
    assert text != SKEWED
    code, out = _plan(tmp_path, text, "--allow-collisions", "--allow-unreachable",
                      "--allow-outside-limits")  # fmt: skip
    assert code == 0
    report = json.loads((out / "report.json").read_text())
    hits = [r for r in report["clearance"]["too_close"] if "arm_base" in r["pair"]]
    assert hits and min(r["min_distance"] for r in hits) < 0
    code, _ = _plan(tmp_path, text, "--allow-unreachable", "--allow-outside-limits", name="stop")
    err = capsys.readouterr().err
    assert code == 2 and "clearance:" in err and "collide" in err


def test_torch_through_the_table_top(tmp_path):
    """A plate welded from below (``surface = "-z"``): the torch side is the table's, so the
    torch passes through the table top. The torch/table_top depth is recomputed from the
    disc of cell.json's ``table.top`` under the part's extent."""
    text = _with_part(
        '[part]\nsurface = "-z"\n', '[seam]\nx = "lam - 50"\ny = "0"\nz = "0"\nlam = [0, 100]\n',
        SKEWED.replace("part = { xyz = [0, 0, -1000], rpy_deg = [0, 0, 0] }",
                       "part = { xyz = [0, 0, 0], rpy_deg = [0, 0, 0] }"),
    )  # fmt: skip
    # the table turns the plate over (tilt 180 deg, beyond its default +-135 deg)
    code, out = _plan(tmp_path, text, "--allow-collisions", "--allow-outside-limits")
    assert code == 0
    cols, cell, report = load(out)
    (run,) = _too_close(report, "torch", "table_top")
    top = cell["table"]["top"]
    R, t = float(top["radius"]), float(top["thickness"])
    extent = np.asarray(cell["part"]["extent"], dtype=float)
    face = min(0.0, float(extent[2, 0]))  # the part frame is Tbl here
    p = _torch_surface(cell, cols)
    disc = np.maximum(
        np.hypot(p[..., 0], p[..., 1]) - R, np.abs(p[..., 2] - (face - t / 2)) - t / 2
    )
    deepest = disc.min(axis=1)  # the deepest point of the torch's surface in the disc
    assert deepest.min() < 0
    # between two primitives the depth is the library's penetration depth, the shortest
    # translation that separates them: at least the deepest point's depth, at most the
    # torch's length (it can always slide out along its axis)
    length = float(np.linalg.norm(np.asarray(cell["robot"]["tool"])[:3, 3]))
    assert -deepest.min() - 0.05 <= -run["min_distance"] <= length + 1e-6
    assert deepest[run["sample"]] < 0


def test_cell_in_metres_stops(tmp_path, capsys):
    """The skewed pipe with every length in metres: the part at the arm's foot. The plan
    stops with the clearance error (issue 18), after the scale warning (issue 19)."""
    text = (
        SKEWED.replace("[980, 0, 900]", "[0.98, 0, 0.9]").replace("[0, 0, -1000]", "[0, 0, -1]")
        .replace('"r - (z - 1000)**2/100**2 - 100"', '"r - (z - 1)**2/10 - 0.1"')
        .replace('"(lam - 1000)**2/100**2 + 100"', '"(lam - 1)**2/10 + 0.1"')
        .replace('"2*pi/2000*lam"', '"2*pi/2*lam"').replace("lam = [0, 2000]", "lam = [0, 2]")
        .replace("spacing = 2", "spacing = 0.02").replace("stickout = 15", "stickout = 0.015")
    )  # fmt: skip
    code, _out = _plan(tmp_path, text, "--allow-unreachable", "--allow-outside-limits")
    err = capsys.readouterr().err
    assert "warning" in err
    assert code == 2 and "clearance:" in err


@pytest.mark.parametrize(
    "name", ["skewed_pipe.toml", "plate_fillet.toml", "wrist_singularity.toml"]
)
def test_examples_clear(tmp_path, name):
    """Every shipped example but the poor layout (docs/examples.md) plans with its bodies
    clear by at least the margin, and says so in report.json and clearance.csv."""
    code, out = _plan(tmp_path, (EXAMPLES / name).read_text())
    assert code == 0
    report = json.loads((out / "report.json").read_text())
    section = report["clearance"]
    assert section["too_close"] == []
    assert min(e["min_distance"] for e in section["pairs"]) >= section["margin"]
    assert (out / "bodies.json").is_file() and (out / "part.stl").is_file()
    rows = np.loadtxt(out / "clearance.csv", delimiter=",", skiprows=1, usecols=(1,))
    assert np.isfinite(rows).all() and rows.min() >= section["margin"]
