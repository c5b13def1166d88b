"""The URDF's collision geometry: every body of the cell is there, in the link of its frame,
and where the URDF's forward kinematics (yourdfpy) puts it is where the body is (the tests'
own DH code, tests/support/dh_reference.py); the part mesh loads as a collision mesh."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from tests.export.test_urdf import TRICKY
from tests.support.bodies import hand_bodies, skewed_pipe_mesh
from tests.support.dh_reference import chain, track_pose
from tests.support.plans import before_clearance
from weldgen.cell import load_cell
from weldgen.clearance.shapes import Box, Capsule, Cylinder, Mesh
from weldgen.cli import main
from weldgen.export.cell_geometry import from_cell, read_cell_json
from weldgen.export.urdf import urdf_files
from weldgen.io.bodies_file import read_bodies, read_stl, stl_bytes, write_bodies

yourdfpy = pytest.importorskip("yourdfpy")


@pytest.fixture(scope="module")
def tricky(tmp_path_factory):
    """The tricky cell of test_urdf.py with hand-made bodies, its URDF and meshes."""
    d = tmp_path_factory.mktemp("collision")
    (d / "cell.toml").write_text(TRICKY)
    cell = load_cell(d / "cell.toml")
    g = from_cell(cell)
    bodies = hand_bodies(g, skewed_pipe_mesh(step=40.0))
    files = urdf_files(g, bodies=bodies, stem="tricky")
    for name, data in files.meshes.items():
        (d / name).write_bytes(data)
    (d / "tricky.urdf").write_text(files.text)
    return cell, bodies, d / "tricky.urdf"


def _frame_pose(cell, frame: str, d: float, q: np.ndarray, tq: np.ndarray) -> np.ndarray:
    """world_T_frame (mm) of a body frame, from the tests' own DH code."""
    dh, tdh = np.array(cell.robot.dh), np.array(cell.table.dh)
    B = track_pose(cell.track.origin, cell.track.axis, np.array([d]))[0]
    if frame == "world":
        return np.eye(4)
    if frame == "track":
        return B
    if frame.startswith("arm"):
        i = int(frame[3:])
        return B @ chain(np.asarray(cell.robot.joint_sign)[:i] * q[:i], dh[:i])
    base = np.array(cell.table.base)
    if frame == "part":
        return base @ chain(tq, tdh) @ np.array(cell.table.part)
    j = int(frame[5:])
    return base @ chain(tq[:j], tdh[:j]) if j else base


def _urdf_pose(robot, link: str) -> np.ndarray:
    T = np.array(robot.get_transform(link, "world"), dtype=float)
    T[:3, 3] *= 1000.0
    return T


def _collisions(robot) -> dict[str, tuple[str, object]]:
    """Every collision element by name: (its link, the element)."""
    found = {}
    for name, link in robot.link_map.items():
        for c in link.collisions:
            assert c.name not in found, c.name
            found[c.name] = (name, c)
    return found


def test_every_body_has_collision_geometry_and_the_part_a_mesh(tricky):
    _cell, bodies, urdf = tricky
    robot = yourdfpy.URDF.load(
        str(urdf), build_collision_scene_graph=True, load_collision_meshes=True
    )
    found = _collisions(robot)
    for body in bodies.bodies:
        for k, shape in enumerate(body.shapes):
            name = body.name if len(body.shapes) == 1 else f"{body.name}_{k}"
            if isinstance(shape, Capsule):
                assert {f"{name}_a", f"{name}_b"} <= set(found), name
            else:
                assert name in found, name
    link, part = found["part"]
    assert link == "part" and part.geometry.mesh.filename == "tricky.part.stl"
    visuals = [v for v in robot.link_map["part"].visuals if v.name == "part"]
    assert len(visuals) == 1 and visuals[0].geometry.mesh.filename == "tricky.part.stl"
    assert found["table_top"][0] == "table_top"
    assert found["torch"][0] == "flange" and found["track"][0] == "world"
    # The collision meshes were loaded: the part's, in metres, has the mesh's vertices.
    scene = robot.collision_scene
    meshes = [g for g in scene.geometry.values() if len(g.faces) == len(bodies.part.mesh.faces)]
    assert len(meshes) == 1
    got = np.unique(np.round(np.asarray(meshes[0].vertices) * 1000, 2), axis=0)
    want = np.unique(np.round(bodies.part.mesh.vertices, 2), axis=0)
    assert got.shape == want.shape and np.abs(got - want).max() <= 0.011


def test_the_collision_geometry_sits_on_the_bodies_at_random_joint_values(tricky):
    cell, bodies, urdf = tricky
    robot = yourdfpy.URDF.load(str(urdf), load_meshes=False)
    found = _collisions(robot)
    rng = np.random.default_rng(18)
    worst = 0.0
    for _ in range(12):
        d = rng.uniform(*cell.track.limits)
        q = rng.uniform(cell.robot.joint_limits[:, 0], cell.robot.joint_limits[:, 1])
        tq = np.array([cell.table.fixed[1], *rng.uniform(-np.pi, np.pi, 2)])
        cfg = {"track": d / 1000, **{f"q{i + 1}": q[i] for i in range(6)}}
        robot.update_cfg(cfg | {"table_2": tq[1], "table_3": tq[2]})
        for body in bodies.bodies:
            F = _frame_pose(cell, body.frame, d, q, tq)
            for k, shape in enumerate(body.shapes):
                name = body.name if len(body.shapes) == 1 else f"{body.name}_{k}"
                if isinstance(shape, Capsule):
                    checks = []
                    for end, point in (("a", shape.a), ("b", shape.b)):
                        link, c = found[f"{name}_{end}"]
                        got = (_urdf_pose(robot, link) @ _metres_to_mm(c.origin))[:3, 3]
                        checks.append((got, F[:3, :3] @ point + F[:3, 3]))
                        assert c.geometry.sphere.radius * 1000 == pytest.approx(shape.radius)
                    if np.array_equal(shape.a, shape.b):  # a sphere: no cylinder
                        assert name not in found
                    else:
                        link, c = found[name]
                        T = _urdf_pose(robot, link) @ _metres_to_mm(c.origin)
                        half = c.geometry.cylinder.length * 500 * T[:3, 2]
                        a, b = (F[:3, :3] @ p + F[:3, 3] for p in (shape.a, shape.b))
                        checks += [(T[:3, 3] - half, a), (T[:3, 3] + half, b)]
                        assert c.geometry.cylinder.radius * 1000 == pytest.approx(shape.radius)
                    for got, want in checks:
                        worst = max(worst, float(np.abs(got - want).max()))
                elif isinstance(shape, Box | Cylinder):
                    link, c = found[name]
                    T = _urdf_pose(robot, link) @ _metres_to_mm(c.origin)
                    want = F @ shape.pose
                    worst = max(worst, float(np.abs(T[:3, 3] - want[:3, 3]).max()))
                    assert np.abs(T[:3, :3] - want[:3, :3]).max() <= 1e-12
                    if isinstance(shape, Box):
                        np.testing.assert_allclose(c.geometry.box.size * 500, shape.half)
                    else:
                        assert c.geometry.cylinder.length * 500 == pytest.approx(shape.half_length)
                else:
                    link, c = found[name]
                    T = _urdf_pose(robot, link) @ _metres_to_mm(c.origin)
                    worst = max(worst, float(np.abs(T - F)[:3, 3].max()))
        link, c = found["part"]
        T = _urdf_pose(robot, link) @ _metres_to_mm(c.origin)
        worst = max(worst, float(np.abs(T - _frame_pose(cell, "part", d, q, tq))[:3].max()))
    assert worst <= 1e-9, worst


def _metres_to_mm(T) -> np.ndarray:
    T = np.array(T, dtype=float)
    T[:3, 3] *= 1000.0
    return T


def test_a_plan_folder_with_bodies_exports_them(plan_dir, tmp_path):
    """bodies.json and part.stl in the plan folder (write_bodies) reach the URDF of
    ``weldgen export urdf DIR``, the meshes beside it; without them, none."""
    folder = tmp_path / "plan"
    shutil.copytree(plan_dir, folder)
    g = read_cell_json(folder / "cell.json")
    bodies = hand_bodies(g, skewed_pipe_mesh())
    written = write_bodies(folder, bodies)
    assert written == ["table_top.stl", "part.stl", "bodies.json"]
    out = tmp_path / "out" / "cell.urdf"
    out.parent.mkdir()
    assert main(["export", "urdf", str(folder), "-o", str(out), "-q"]) == 0
    assert sorted(p.name for p in out.parent.iterdir()) == [
        "cell.part.stl",
        "cell.table_top.stl",
        "cell.urdf",
    ]
    robot = yourdfpy.URDF.load(str(out), load_collision_meshes=True)
    n_capsule = [
        2 if np.array_equal(s.a, s.b) else 3
        for b in bodies.bodies
        for s in b.shapes
        if isinstance(s, Capsule)
    ]
    n_other = sum(not isinstance(s, Capsule) for b in bodies.bodies for s in b.shapes)
    assert len(_collisions(robot)) == sum(n_capsule) + n_other + 1
    # The meshes exist: without --force nothing is replaced.
    assert main(["export", "urdf", str(folder), "-o", str(out), "-q"]) == 2
    (out.parent / "cell.urdf").unlink()
    assert main(["export", "urdf", str(folder), "-o", str(out), "-q"]) == 2
    assert not out.exists()
    assert main(["export", "urdf", str(folder), "-o", str(out), "-q", "--force"]) == 0
    # A cell.json finds the bodies of its folder; an old plan folder has none.
    json_out = tmp_path / "json.urdf"
    assert main(["export", "urdf", str(folder / "cell.json"), "-o", str(json_out), "-q"]) == 0
    assert (tmp_path / "json.part.stl").is_file()
    old = tmp_path / "old.urdf"
    old_plan = before_clearance(plan_dir, tmp_path / "old_plan")
    assert main(["export", "urdf", str(old_plan), "-o", str(old), "-q"]) == 0
    assert "<collision" not in old.read_text() and not (tmp_path / "old.part.stl").exists()
    # A plan folder of today's weldgen plan carries its own bodies.
    new = tmp_path / "new.urdf"
    assert main(["export", "urdf", str(plan_dir), "-o", str(new), "-q"]) == 0
    assert "<collision" in new.read_text() and (tmp_path / "new.part.stl").is_file()


def test_bodies_file_round_trip(tmp_path, plan_dir):
    g = read_cell_json(plan_dir / "cell.json")
    bodies = hand_bodies(g, skewed_pipe_mesh(step=50.0), margin=3.5)
    write_bodies(tmp_path, bodies)
    back = read_bodies(tmp_path)
    assert back is not None
    assert back.pairs == bodies.pairs and back.allowed == bodies.allowed and back.margin == 3.5
    assert [b.name for b in back.bodies] == [b.name for b in bodies.bodies]
    for a, b in zip(bodies.bodies, back.bodies, strict=True):
        assert (a.group, a.frame) == (b.group, b.frame)
        for sa, sb in zip(a.shapes, b.shapes, strict=True):
            assert type(sa) is type(sb)
            if isinstance(sa, Mesh):
                _same_mesh(sa, sb)
            else:
                for field in vars(sa):
                    np.testing.assert_array_equal(getattr(sa, field), getattr(sb, field))
    _same_mesh(bodies.part.mesh, back.part.mesh)
    assert read_bodies(before_clearance(plan_dir, tmp_path / "old_plan")) is None
    assert read_bodies(plan_dir) is not None  # weldgen plan writes them


def _same_mesh(a: Mesh, b: Mesh) -> None:
    """The same triangles, to float32 (STL) precision."""
    ta = np.sort(np.round(a.vertices[a.faces], 3).reshape(-1, 9), axis=0)
    tb = np.sort(np.round(b.vertices[b.faces], 3).reshape(-1, 9), axis=0)
    assert ta.shape == tb.shape and np.abs(ta - tb).max() <= 2e-3


def test_stl_is_binary_and_read_back(tmp_path):
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    data = stl_bytes(v, f, "solid looking header")
    assert not data.startswith(b"solid") and len(data) == 84 + 4 * 50
    back = read_stl(data)
    np.testing.assert_array_equal(back.vertices[back.faces], v[f])
    import trimesh

    (tmp_path / "t.stl").write_bytes(data)
    loaded = trimesh.load(tmp_path / "t.stl")
    assert loaded.is_watertight and loaded.volume == pytest.approx(1 / 6)
