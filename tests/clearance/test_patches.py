"""The patch families' covering radii and sagittas: every point of a patch lies within
``cover + sagitta`` of one of its corners (the bound's premise), on random patches."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.clearance import reference as ref
from tests.support.dh_reference import random_rotation
from weldgen.clearance._cells import patches_of
from weldgen.clearance.check import PART_ERROR, check_clearance
from weldgen.clearance.shapes import Bodies, Body, Box, Capsule, Cylinder, Mesh


def _pose(rng):
    T = np.eye(4)
    T[:3, :3] = random_rotation(rng)
    T[:3, 3] = rng.normal(size=3) * 20
    return T


SHAPES = {
    "capsule": lambda rng: Capsule(rng.normal(size=3) * 50, rng.normal(size=3) * 50, 5.0),
    "box": lambda rng: Box(_pose(rng), rng.uniform(1, 80, 3)),
    "cylinder": lambda rng: Cylinder(_pose(rng), rng.uniform(1, 40), rng.uniform(1, 150)),
}


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(list(SHAPES)), st.integers(0, 10_000))
def test_every_point_near_a_corner(kind, seed):
    rng = np.random.default_rng(seed)
    family = patches_of(SHAPES[kind](rng))
    pid, lo, hi = family.roots()
    # shrink the roots at random to a sub-patch, as the search makes them
    a = rng.uniform(0, 1, lo.shape)
    b = rng.uniform(0, 1, lo.shape)
    lo2 = lo + np.minimum(a, b) * (hi - lo)
    hi2 = lo + np.maximum(a, b) * (hi - lo)
    bound = family.cover(pid, lo2, hi2) + family.sagitta(pid, lo2, hi2)
    choices = [(0, 0), (1, 0), (1, 1), (0, 1)] if family.dim == 2 else [(0,), (1,)]
    corners = np.stack(
        [family.point(pid, np.where(np.array(c, bool), hi2, lo2)) for c in choices], axis=1
    )
    for _ in range(20):
        u = lo2 + rng.uniform(0, 1, lo2.shape) * (hi2 - lo2)
        x = family.point(pid, u)
        nearest = np.linalg.norm(corners - x[:, None], axis=2).min(axis=1)
        assert np.all(nearest <= bound + 1e-9)


def test_mesh_body():
    """A cube given as a mesh: against a half-space (its triangles) and a box (coal BVH)."""
    v = np.array([[x, y, z] for x in (-10, 10) for y in (-10, 10) for z in (-10, 10)], float)
    faces = np.array(
        [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    )  # fmt: skip
    n = 5
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = random_rotation(np.random.default_rng(5), n)
    T[:, 2, 3] = np.linspace(20, 80, n)
    cube = Body("cube", "test", "arm1", (Mesh(v, faces),))
    box = Body("box", "test", "world", (Box(np.eye(4), np.array([100.0, 100.0, 1.0])),))
    bodies = Bodies((cube, box), ref.HalfSpace(), (("cube", "part"), ("cube", "box")))
    world = np.broadcast_to(np.eye(4), (n, 4, 4))
    c = check_clearance(bodies, {"arm1": T, "part": world, "world": world})
    lowest = (np.einsum("nij,vj->nvi", T[:, :3, :3], v) + T[:, None, :3, 3])[:, :, 2].min(1)
    np.testing.assert_allclose(c.distance[:, 0], lowest, atol=PART_ERROR + 1e-9)
    np.testing.assert_allclose(c.distance[:, 1], lowest - 1.0, atol=1e-4)
    assert c.pair_min[1] == pytest.approx(lowest.min() - 1.0, abs=1e-4)
