"""The part as a solid (weldgen.clearance.part_solid): the derived surface kernel against
finite differences, the signed distance against exact and independently computed
distances, the mesh of the implicit solid, the mesh-file solid and its errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize

from tests.support.cells import per_cell_cache
from weldgen.cell import loads_cell, parse_expression
from weldgen.clearance.part_solid import (
    IMPLICIT_ACCURACY,
    ImplicitSolid,
    MeshSolid,
    box_signed_distance,
    part_solid,
)
from weldgen.errors import CellError

BIG = np.array([[-1e4, 1e4]] * 3)


def kernel(surface: str, seam: tuple[str, str, str], coords: str, backend: str):
    from weldgen.kernels.cell_kernels import seam_library_for

    expr = parse_expression(surface, ("r", "alpha", "x", "y", "z"), "part.surface")
    lam = [parse_expression(e, ("lam",), "seam") for e in seam]
    with per_cell_cache():
        return seam_library_for(expr, *lam, seam_coords=coords, backend=backend).surface_solid


SURFACES = {
    "pipe": ("r - 100", ("100", "lam/100", "lam"), "cylindrical"),
    "skewed pipe": (
        "r - (z - 1000)**2/100**2 - 100",
        ("(lam - 1000)**2/100**2 + 100", "2*pi/2000*lam", "lam"),
        "cylindrical",
    ),
    "plane written in r, alpha": ("r*cos(alpha) - 100", ("100", "lam/100", "lam"), "cylindrical"),
    "bisector": ("x + z", ("0", "lam", "0"), "cartesian"),
    "sphere": ("x**2 + y**2 + z**2 - 100**2", ("100*cos(lam)", "100*sin(lam)", "0"), "cartesian"),
    "sphere in r, z": ("r**2 + z**2 - 100**2", ("100", "lam", "0"), "cylindrical"),
}


def numeric_surface(surface: str):
    """The surface in NumPy, written here (r = hypot(x, y), alpha = atan2(y, x))."""
    import math

    def f(p: np.ndarray) -> np.ndarray:
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        names = {"x": x, "y": y, "z": z, "r": np.hypot(x, y), "alpha": np.arctan2(y, x)}
        names |= {"cos": np.cos, "sin": np.sin, "sqrt": np.sqrt, "pi": math.pi}
        return eval(surface, {"__builtins__": {}}, names)  # test-side, fixed strings

    return f


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("name", list(SURFACES))
def test_surface_kernel_matches_finite_differences(name: str, backend: str) -> None:
    surface, seam, coords = SURFACES[name]
    k = kernel(surface, seam, coords, backend)
    f = numeric_surface(surface)
    rng = np.random.default_rng(7)
    p = rng.uniform(-300, 300, (200, 3))
    p[:, 2] += 1000 if "skewed" in name else 0
    F, g = k(p)
    np.testing.assert_allclose(F, f(p), rtol=1e-12, atol=1e-9)
    h = 1e-4
    fd = np.stack([(f(p + h * e) - f(p - h * e)) / (2 * h) for e in np.eye(3)], -1)
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_on_the_axis_a_regular_surface_is_finite(backend: str) -> None:
    surface, seam, coords = SURFACES["plane written in r, alpha"]
    F, g = kernel(surface, seam, coords, backend)(np.array([[0.0, 0.0, 5.0], [0.0, 0.0, -3.0]]))
    np.testing.assert_allclose(F, [-100, -100])
    np.testing.assert_allclose(g, [[1, 0, 0], [1, 0, 0]], atol=1e-15)
    F, g = kernel(*SURFACES["pipe"], backend)(np.zeros((1, 3)))
    assert np.isfinite(F).all() and np.isfinite(g).all()


EXACT = {
    "pipe": lambda p: np.hypot(p[:, 0], p[:, 1]) - 100,
    "bisector": lambda p: (p[:, 0] + p[:, 2]) / np.sqrt(2),
    "plane written in r, alpha": lambda p: p[:, 0] - 100,
    "sphere": lambda p: np.linalg.norm(p, axis=1) - 100,
    "sphere in r, z": lambda p: np.linalg.norm(p, axis=1) - 100,
}


@pytest.mark.parametrize("name", list(EXACT))
def test_signed_distance_is_exact_for_planes_cylinders_and_spheres(name: str) -> None:
    solid = ImplicitSolid(kernel(*SURFACES[name], "numpy"), BIG)
    rng = np.random.default_rng(3)
    u = rng.normal(size=(5000, 3))
    p = u / np.linalg.norm(u, axis=1, keepdims=True) * rng.uniform(55, 145, (5000, 1))
    want = EXACT[name](p)
    got = solid.signed_distance(p, 50.0)
    near = np.abs(want) < 50
    assert near.sum() > 1000
    np.testing.assert_allclose(got[near], want[near], atol=IMPLICIT_ACCURACY)
    assert np.all(np.abs(got[~near]) >= 50 - IMPLICIT_ACCURACY)


def test_signed_distance_to_the_skewed_pipe_against_a_minimisation() -> None:
    """The reference: the nearest point of the parametric surface
    (R(z) cos a, R(z) sin a, z), R = (z - 1000)^2/1e4 + 100, by Nelder-Mead from 9 starts."""
    solid = ImplicitSolid(kernel(*SURFACES["skewed pipe"], "numpy"), BIG)
    rng = np.random.default_rng(11)

    def P(u: np.ndarray) -> np.ndarray:
        R = (u[1] - 1000) ** 2 / 1e4 + 100
        return np.array([R * np.cos(u[0]), R * np.sin(u[0]), u[1]])

    for _ in range(60):
        p = np.array([*rng.uniform(-260, 260, 2), rng.uniform(200, 1800)])
        a0, z0 = np.arctan2(p[1], p[0]), p[2]

        def gap(u: np.ndarray, p: np.ndarray = p) -> float:
            return float(np.sum((P(u) - p) ** 2))

        fits = [
            minimize(gap, [a0 + da, z0 + dz], method="Nelder-Mead",
                     options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 5000})
            for da in (-0.2, 0, 0.2) for dz in (-50, 0, 50)
        ]  # fmt: skip
        d = np.sqrt(min(f.fun for f in fits))
        sign = np.sign(np.hypot(p[0], p[1]) - ((p[2] - 1000) ** 2 / 1e4 + 100))
        if d < 50:
            got = solid.signed_distance(p[None], 50.0)[0]
            assert got == pytest.approx(sign * d, abs=IMPLICIT_ACCURACY)


def test_the_box_cuts_the_solid() -> None:
    extent = np.array([[-100.0, 100.0], [-300.0, 300.0], [-100.0, 100.0]])
    solid = ImplicitSolid(kernel("z", ("0", "lam", "0"), "cartesian", "numpy"), extent)
    p = np.array(
        [[0, 0, -50.0], [0, 0, 10.0], [0, 290, -50], [150, 0, -50], [0, 0, -150], [500, 0, 0]]
    )
    want = [-50, 10, -10, 50, 50, 400]
    np.testing.assert_allclose(solid.signed_distance(p, 1000.0), want, atol=1e-9)
    np.testing.assert_allclose(box_signed_distance(p, extent), [-50, -90, -10, 50, 50, 400])


def test_outside_the_surface_domain_is_outside_and_finite() -> None:
    # a sphere written as r - sqrt(R^2 - z^2): no value for |z| > 100
    solid = ImplicitSolid(kernel("r - sqrt(100**2 - z**2)", ("100", "lam", "0"), "cylindrical",
                                 "numpy"), BIG)  # fmt: skip
    d = solid.signed_distance(np.array([[0, 0, 150.0], [0, 0, 0.0], [50, 0, 0]]), 20.0)
    assert np.isfinite(d).all()
    assert d[0] >= 20 and d[1] == pytest.approx(-100, abs=1e-9) and d[2] == pytest.approx(-50)


def test_the_mesh_of_a_cut_plate_is_closed_deterministic_and_of_the_right_volume() -> None:
    import trimesh

    extent = np.array([[-100.0, 100.0], [-300.0, 300.0], [-100.0, 100.0]])
    k = kernel("z", ("0", "lam", "0"), "cartesian", "numpy")
    mesh = ImplicitSolid(k, extent).mesh
    again = ImplicitSolid(k, extent).mesh
    assert np.array_equal(mesh.vertices, again.vertices) and np.array_equal(mesh.faces, again.faces)
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=True)
    assert tm.is_watertight
    assert tm.volume == pytest.approx(200 * 600 * 100, rel=0.01)  # positive: outward faces
    np.testing.assert_allclose(tm.bounds, [[-100, -300, -100], [100, 300, 0]], atol=8)


def write_box_stl(path: Path, size=(200.0, 100.0, 50.0)) -> None:
    import trimesh

    trimesh.creation.box(extents=size).export(path)


def test_a_mesh_file_solid_against_the_exact_box_distance(tmp_path: Path) -> None:
    import trimesh

    path = tmp_path / "box.stl"
    write_box_stl(path)
    tm = trimesh.load(path, force="mesh")
    solid = MeshSolid(str(path), tm.vertices, tm.faces)
    assert 0 < solid.accuracy < 1.0
    extent = np.array([[-100.0, 100.0], [-50.0, 50.0], [-25.0, 25.0]])
    np.testing.assert_allclose(solid.extent, extent, atol=1e-9)
    p = np.random.default_rng(5).uniform(-150, 150, (3000, 3))
    want = box_signed_distance(p, extent)
    got = solid.signed_distance(p, 40.0)
    near = np.abs(want) < 40
    assert np.all(np.abs(got[near] - want[near]) <= solid.accuracy)
    assert np.all(np.sign(got[near]) == np.sign(want[near]))


CELL = """
[part]
surface = "z"
{part}
[seam]
x = "0"
y = "lam"
z = "0"
lam = [-150, 150]
"""


def test_mesh_key_errors_name_the_key_and_file(tmp_path: Path) -> None:
    import trimesh

    def error(part: str) -> CellError:
        with pytest.raises(CellError) as err:
            loads_cell(CELL.format(part=part), base_dir=tmp_path)
        assert err.value.key == "part.mesh"
        return err.value

    assert error('mesh = "missing.stl"').code == "mesh-unreadable"
    (tmp_path / "part.step").write_text("x")
    assert error('mesh = "part.step"').code == "mesh-unreadable"
    (tmp_path / "junk.stl").write_bytes(b"\x00" * 10)
    assert error('mesh = "junk.stl"').code in ("mesh-unreadable", "mesh-empty")
    box = trimesh.creation.box(extents=(10, 10, 10))
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2])
    open_box.export(tmp_path / "open.stl")
    err = error('mesh = "open.stl"')
    assert err.code == "mesh-not-watertight" and "open.stl" in str(err)
    write_box_stl(tmp_path / "box.stl")
    both = 'mesh = "box.stl"\nextent = [[0, 1], [0, 1], [0, 1]]'
    assert error(both).code == "extent-and-mesh"


def test_a_mesh_cell_and_the_cache(tmp_path: Path) -> None:
    write_box_stl(tmp_path / "box.stl")
    cell = loads_cell(CELL.format(part='mesh = "box.stl"'), base_dir=tmp_path)
    assert cell.part.mesh == str(tmp_path / "box.stl")
    np.testing.assert_allclose(cell.part.extent, [[-100, 100], [-50, 50], [-25, 25]])
    solid = part_solid(cell)
    assert isinstance(solid, MeshSolid) and part_solid(cell) is solid
    with per_cell_cache():
        a = part_solid(loads_cell(CELL.format(part="")))
        b = part_solid(loads_cell(CELL.format(part="")))
    assert a is b and isinstance(a, ImplicitSolid)
    np.testing.assert_allclose(a.extent, [[-100, 100], [-250, 250], [-100, 100]])
