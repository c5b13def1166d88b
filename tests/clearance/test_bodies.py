"""The bodies of a cell (weldgen.clearance.bodies): every example, random arms of the
class against a test-side DH chain, the sizes from the keys, and the pair rule."""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import numpy as np
import pytest

from tests.cell.test_arms import load_dh, random_class_arm
from tests.support.cells import per_cell_cache
from weldgen.cell import load_cell, loads_cell
from weldgen.clearance.bodies import cell_bodies
from weldgen.clearance.shapes import FRAMES, Box, Capsule, Cylinder

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.toml"))
NAMES = {"torch", "arm_base", "track", "table_base", "table_top", "part"} | {
    f"arm_link{i}" for i in range(1, 7)
}


def dh(row: np.ndarray, theta: float) -> np.ndarray:
    """Standard DH, written here: Rz(theta + offset) Tz(d) Tx(a) Rx(alpha)."""
    alpha, a, d, offset = row
    ct, st = np.cos(theta + offset), np.sin(theta + offset)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d], [0, 0, 0, 1.0]])  # fmt: skip


def apply(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    return T[:3, :3] @ p + T[:3, 3]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_every_example_gets_bodies(path: Path) -> None:
    cell = load_cell(path)
    with per_cell_cache():
        bodies = cell_bodies(cell)
    names = [b.name for b in bodies.bodies]
    assert len(set(names)) == len(names)
    for body in bodies.bodies:
        assert body.name in NAMES or body.name.startswith("table_link")
        assert body.frame in FRAMES or body.frame.startswith("table")
        assert body.shapes
    everything = [*names, "part"]
    seen = [tuple(sorted(p)) for p in bodies.pairs] + [tuple(sorted(a[:2])) for a in bodies.allowed]
    assert sorted(seen) == sorted(tuple(sorted(p)) for p in combinations(everything, 2))
    assert bodies.margin == cell.constraints.clearance == 2.0
    assert ("torch", "part") in bodies.pairs
    assert bodies.part is not None and np.isfinite(bodies.part.extent).all()


def test_random_arms_link_capsules_follow_the_dh_chain() -> None:
    rng = np.random.default_rng(2024)
    for _ in range(25):
        rows_deg, signs = random_class_arm(rng)
        cell = load_dh(rows_deg, signs)
        bodies = cell_bodies(cell, with_part=False)
        rows = np.array(cell.robot.dh)
        q = rng.uniform(-np.pi, np.pi, 6)
        frames = [np.eye(4)]
        for i in range(6):
            frames.append(frames[-1] @ dh(rows[i], signs[i] * q[i]))
        for i in range(1, 7):
            want = [frames[i - 1][:3, 3], apply(frames[i - 1], [0, 0, rows[i - 1, 2]]),
                    frames[i][:3, 3]]  # fmt: skip
            names = [b.name for b in bodies.bodies]
            if f"arm_link{i}" not in names:
                assert np.linalg.norm(want[0] - want[2]) < 1e-6
                continue
            body = bodies.body(f"arm_link{i}")
            assert body.frame == f"arm{i}"
            ends = [apply(frames[i], e) for s in body.shapes for e in (s.a, s.b)]
            for end in ends:  # every capsule end is one of the three points
                assert min(np.linalg.norm(end - w) for w in want) < 1e-6
            assert all(s.radius == cell.robot.link_radii[i] for s in body.shapes)
        torch = bodies.body("torch").shapes[0]
        assert isinstance(torch, Cylinder) and torch.radius == 10.0
        axis = torch.pose[:3, 2] * torch.half_length
        ends = sorted([torch.pose[:3, 3] - axis, torch.pose[:3, 3] + axis], key=np.linalg.norm)
        np.testing.assert_allclose(ends[0], 0, atol=1e-9)
        np.testing.assert_allclose(ends[1], cell.robot.tool[:3, 3], atol=1e-9)
        column = bodies.body("arm_base").shapes[0]
        assert column.half_length == pytest.approx(abs(rows[0, 2]) / 2)
        np.testing.assert_allclose(column.pose[:3, 3], [0, 0, rows[0, 2] / 2], atol=1e-9)


def test_keys_set_the_sizes() -> None:
    cell = loads_cell(
        """
[robot]
link_radii = [200, 150, 100, 90, 80, 60, 50]
[track]
limits = [-500, 1500]
body = { width = 600, height = 100 }
[table]
base = { xyz = [1500, 0, 1200], rpy_deg = [0, 0, 0] }
link_radius = 40
top = { radius = 300, thickness = 20 }
[torch]
radius = 12
[constraints]
clearance = 5
[part]
surface = "z"
extent = [[-50, 50], [-200, 200], [-30, 0]]
[seam]
x = "0"
y = "lam"
z = "0"
lam = [-150, 150]
"""
    )
    bodies = cell_bodies(cell, with_part=False)
    assert bodies.margin == 5.0
    assert bodies.body("torch").shapes[0].radius == 12
    assert bodies.body("arm_base").shapes[0].radius == 200
    assert bodies.body("arm_link2").shapes[0].radius == 100
    rail = bodies.body("track").shapes[0]
    assert isinstance(rail, Box)
    np.testing.assert_allclose(rail.half, [1000 + 300, 300, 50])
    np.testing.assert_allclose(rail.pose[:3, 3], [0, 500, -50])  # under B, along world y
    np.testing.assert_allclose(rail.pose[:3, 0], [0, 1, 0], atol=1e-12)
    top = bodies.body("table_top").shapes[0]
    assert (top.radius, 2 * top.half_length) == (300, 20)
    np.testing.assert_allclose(top.pose[:3, 3], [0, 0, -30 - 10])  # under the extent
    # the pedestal: from the floor up to below all the table moves (the top's rim)
    pedestal = bodies.body("table_base").shapes[0]
    assert pedestal.radius == 40
    reach = np.hypot(300, 30 + 20) + 40
    assert 2 * pedestal.half_length == pytest.approx(1200 - reach)
    np.testing.assert_allclose(pedestal.pose[:3, 3], [0, 0, -reach - pedestal.half_length])
    doc = cell.to_json_dict(version="1", backend="c")
    assert doc["table"]["top"] == {"radius": 300.0, "thickness": 20.0}
    assert doc["track"]["body"] == {"width": 600.0, "height": 100.0}
    assert doc["part"]["extent"] == [[-50.0, 50.0], [-200.0, 200.0], [-30.0, 0.0]]


def reasons(bodies) -> dict[tuple[str, str], str]:
    return {tuple(sorted(a[:2])): a[2] for a in bodies.allowed}


def test_the_pair_rule_on_the_paper_cell() -> None:
    bodies = cell_bodies(load_cell(EXAMPLES[[p.stem for p in EXAMPLES].index("skewed_pipe")]),
                         with_part=False)  # fmt: skip
    why = reasons(bodies)
    checked = {tuple(sorted(p)) for p in bodies.pairs}
    assert "wrist" in why[("arm_link4", "torch")]
    assert "joint" in why[("arm_base", "track")] and "joint" in why[("arm_link1", "track")]
    assert ("arm_link2", "torch") in checked and ("arm_link2", "track") in checked
    assert ("arm_link4", "track") in checked and ("table_top", "torch") in checked


def test_a_fixed_track_and_a_table_with_offsets_and_a_fixed_joint() -> None:
    cell = loads_cell(
        """
[track]
limits = [0, 0]
[table]
base = { xyz = [1500, 0, 1500], rpy_deg = [0, 0, 0] }
dh = [[-90, 0, 200, 0], [90, 150, 0, 0], [0, 0, 100, 0]]
fixed = { 1 = 0 }
[part]
surface = "z"
[seam]
x = "0"
y = "lam"
z = "0"
lam = [-150, 150]
"""
    )
    with per_cell_cache():
        bodies = cell_bodies(cell)
    why = reasons(bodies)
    checked = {tuple(sorted(p)) for p in bodies.pairs}
    assert "fixed to each other" in why[("arm_base", "track")]
    assert "fixed to each other" in why[("table_base", "table_link1")]  # joint 1 fixed
    assert "fixed to each other" in why[("table_base", "track")]  # both on the world
    assert "joint" in why[("table_link1", "table_link2")]
    assert "joint" in why[("table_link2", "table_link3")]
    assert "clamped" in why[("part", "table_top")]
    assert "fixed to each other" in why[("part", "table_link3")]
    assert ("table_base", "table_top") in checked and ("part", "table_link1") in checked
    assert all(isinstance(s, Capsule) for s in bodies.body("table_link2").shapes)
    assert bodies.body("table_link2").frame == "table2"


def test_catalogue_link_radii_are_the_documented_rule() -> None:
    from weldgen.cell import CATALOGUE

    factors = (0.16, 0.12, 0.08, 0.07, 0.06, 0.045, 0.035)
    for name, model in CATALOGUE.items():
        cell = loads_cell(f'[robot]\nmodel = "{name}"\n' + FLAT)
        reach = cell.robot.opw.L2 + cell.robot.opw.L3
        assert model.link_radii == tuple(5 * round(f * reach / 5) for f in factors), name
        np.testing.assert_array_equal(cell.robot.link_radii, model.link_radii)


FLAT = """
[part]
surface = "z"
[seam]
x = "0"
y = "lam"
z = "0"
lam = [-150, 150]
"""
