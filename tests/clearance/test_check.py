"""check_clearance against test-side closed forms: capsule-capsule (parallel, crossing,
skew), capsule-box, box and cylinder against a half-space and a ball, penetration depths,
the broad phase and the exact minimum over configurations against brute force."""

from __future__ import annotations

import coal
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.clearance import reference as ref
from tests.support.dh_reference import random_rotation
from weldgen.clearance.check import PART_ERROR, check_clearance
from weldgen.clearance.shapes import Bodies, Body, Box, Capsule, Cylinder

EPS = 1e-4  # coal's GJK precision on separated curved primitives, mm, as observed


def pose(R=None, p=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def world(n: int) -> np.ndarray:
    return np.broadcast_to(np.eye(4), (n, 4, 4))


def body(name: str, *shapes, frame: str = "world") -> Body:
    return Body(name, "test", frame, tuple(shapes))


def single(b1: Body, b2: Body, frames: dict, part=None, **kw):
    bodies = Bodies((b1, b2), part, ((b1.name, b2.name),))
    return check_clearance(bodies, frames, **kw)


# --------------------------------------------------------------------------- capsules


CAPSULE_CASES = {
    "parallel, overlapping in projection": ((0, 0, 0), (100, 0, 0), (20, 30, 0), (150, 30, 0)),
    "parallel, beyond the end": ((0, 0, 0), (100, 0, 0), (130, 40, 0), (200, 40, 0)),
    "collinear, apart": ((0, 0, 0), (100, 0, 0), (160, 0, 0), (300, 0, 0)),
    "crossing at a right angle": ((0, 0, 0), (100, 0, 0), (50, -50, 20), (50, 50, 20)),
    "skew, ends nearest": ((0, 0, 0), (100, 0, 0), (140, 10, 30), (200, 90, 70)),
    "crossing through (penetrating)": ((0, 0, 0), (100, 0, 0), (50, -50, 0), (50, 50, 0)),
    "a point against a segment": ((40, 25, 5), (40, 25, 5), (0, 0, 0), (100, 0, 0)),
}


@pytest.mark.parametrize("case", list(CAPSULE_CASES))
def test_capsule_capsule(case):
    a1, b1, a2, b2 = (np.array(x, dtype=float) for x in CAPSULE_CASES[case])
    r1, r2 = 7.0, 4.0
    c = single(
        body("one", Capsule(a1, b1, r1)), body("two", Capsule(a2, b2, r2)), {"world": world(1)}
    )
    want = ref.segment_segment(a1, b1, a2, b2) - r1 - r2
    assert c.distance[0, 0] == pytest.approx(want, abs=1e-9)
    assert c.pair_min[0] == pytest.approx(want, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-200, 200), min_size=12, max_size=12), st.floats(0, 30))
def test_capsule_capsule_random(xyz, r):
    a1, b1, a2, b2 = np.array(xyz).reshape(4, 3)
    c = single(
        body("one", Capsule(a1, b1, r)),
        body("two", Capsule(a2, b2, 5.0)),
        {"world": world(1)},
        band=1e4,
    )
    want = ref.segment_segment(a1, b1, a2, b2) - r - 5.0
    assert c.distance[0, 0] == pytest.approx(want, abs=1e-6)


def test_capsule_capsule_in_moving_frames():
    """The second capsule on a frame moved along x: distance = gap of the axes."""
    n = 30
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, 0, 3] = np.linspace(-100, 100, n)
    cap = Capsule(np.array([0.0, 0, 0]), np.array([0.0, 0, 100]), 10.0)
    c = single(
        body("fixed", cap), body("moving", cap, frame="arm1"), {"world": world(n), "arm1": T}
    )
    np.testing.assert_allclose(c.distance[:, 0], np.abs(T[:, 0, 3]) - 20.0, atol=1e-9)


# --------------------------------------------------------------------------- capsule-box


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.floats(-150, 150), min_size=3, max_size=3), st.floats(1, 30), st.integers(0, 999)
)
def test_sphere_box(p, r, seed):
    """A capsule of zero length (a sphere) against a rotated box: the point-box distance
    minus the radius, penetration included."""
    rng = np.random.default_rng(seed)
    R = random_rotation(rng)
    half = rng.uniform(10, 60, 3)
    box_pose = pose(R, rng.uniform(-20, 20, 3))
    p = np.array(p)
    c = single(
        body("ball", Capsule(p, p, r)),
        body("box", Box(box_pose, half)),
        {"world": world(1)},
        band=1e4,
    )
    local = R.T @ (p - box_pose[:3, 3])
    want = float(ref.point_box(local[None], half)[0]) - r
    assert c.distance[0, 0] == pytest.approx(want, abs=1e-3 if want < 0 else EPS)


def test_capsule_parallel_above_a_box_face():
    half = np.array([50.0, 40.0, 10.0])
    cap = Capsule(np.array([-30.0, 0, 25]), np.array([30.0, 10, 25]), 5.0)
    c = single(body("cap", cap), body("box", Box(pose(), half)), {"world": world(1)})
    assert c.distance[0, 0] == pytest.approx(25 - 10 - 5, abs=EPS)


def test_box_box_penetration_depth():
    """Axis-aligned boxes overlapping: the depth is the smallest overlap of the axes."""
    a = Box(pose(), np.array([50.0, 50.0, 50.0]))
    b = Box(pose(p=(90.0, 30.0, -20.0)), np.array([45.0, 40.0, 60.0]))
    c = single(body("a", a), body("b", b), {"world": world(1)})
    overlaps = np.array([50 + 45 - 90, 50 + 40 - 30, 50 + 60 - 20])
    assert c.distance[0, 0] == pytest.approx(-overlaps.min(), abs=1e-4)
    assert c.colliding[0]


# --------------------------------------------------------------------------- the part


def part_case(shape, frames_T: np.ndarray, solid, **kw):
    b = body("thing", shape, frame="arm1")
    n = frames_T.shape[0]
    bodies = Bodies((b,), solid, (("thing", "part"),))
    return check_clearance(bodies, {"arm1": frames_T, "part": world(n)}, **kw)


def random_frames(rng, n, spread=150.0, lift=(-60.0, 220.0)):
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = random_rotation(rng, n)
    T[:, :2, 3] = rng.uniform(-spread, spread, (n, 2))
    T[:, 2, 3] = rng.uniform(*lift, n)
    return T


TOL = PART_ERROR + 1e-9


def test_capsule_half_space():
    rng = np.random.default_rng(1)
    T = random_frames(rng, 300)
    a, b, r = np.array([0.0, 0, -40]), np.array([10.0, 0, 60]), 12.0
    c = part_case(Capsule(a, b, r), T, ref.HalfSpace(), band=100.0)
    za = (T[:, :3, :3] @ a + T[:, :3, 3])[:, 2]
    zb = (T[:, :3, :3] @ b + T[:, :3, 3])[:, 2]
    want = np.minimum(za, zb) - r
    near = np.abs(want) < 100.0
    got = c.distance[:, 0]
    assert np.all((got[near] >= want[near] - 1e-9) & (got[near] <= want[near] + TOL))
    assert np.all(got[want >= 100.0] >= 100.0 - TOL)
    assert np.all(got[want <= -100.0] <= -100.0 + TOL)


def test_cylinder_half_space():
    rng = np.random.default_rng(2)
    T = random_frames(rng, 300)
    cyl = Cylinder(pose(random_rotation(rng), (5.0, -3.0, 8.0)), 15.0, 60.0)
    c = part_case(cyl, T, ref.HalfSpace())
    W = T @ cyl.pose
    want = np.array([ref.cylinder_plane(w[:3, 3], w[:3, 2], 15.0, 60.0) for w in W])
    near = np.abs(want) < 100.0
    got = c.distance[:, 0]
    assert np.all(np.abs(got[near] - want[near]) <= TOL)
    assert np.all(got[want >= 100.0] >= 100.0 - TOL)
    # deeper than band: at least band deep, not refined further
    assert np.all(got[want <= -100.0] <= -100.0 + TOL)


def test_torch_tip_parallel_to_the_surface():
    """The worst case of the bound: a cap parallel to the part, 15 mm above it."""
    T = np.tile(np.eye(4), (3, 1, 1))
    T[:, 2, 3] = [15.0 + 150.0, 40.0 + 150.0, 400.0]
    c = part_case(Cylinder(pose(), 15.0, 150.0), T, ref.HalfSpace())
    np.testing.assert_allclose(c.distance[:2, 0], [15.0, 40.0], atol=TOL)
    assert c.distance[2, 0] >= 100.0


@pytest.mark.parametrize("kind", ["capsule", "box", "cylinder"])
def test_against_a_ball(kind):
    rng = np.random.default_rng(3)
    n = 400
    T = random_frames(rng, n, spread=120.0, lift=(-120.0, 120.0))
    ball = ref.Ball((10.0, -20.0, 0.0), 60.0)
    if kind == "capsule":
        a, b, r = np.array([-30.0, 0, 0]), np.array([40.0, 10, 5]), 9.0
        shape = Capsule(a, b, r)
        want = (
            ref.point_segment(
                np.einsum("nji,nj->ni", T[:, :3, :3], ball.centre - T[:, :3, 3]), a, b
            )
            - r
            - ball.radius
        )
    elif kind == "box":
        shape = Box(pose(random_rotation(rng), (4.0, 2.0, -6.0)), np.array([30.0, 12.0, 50.0]))
    else:
        shape = Cylinder(pose(random_rotation(rng), (4.0, 2.0, -6.0)), 20.0, 45.0)
    if kind != "capsule":
        W = T @ shape.pose
        local = np.einsum("nji,nj->ni", W[:, :3, :3], ball.centre - W[:, :3, 3])
        if kind == "box":
            sd = ref.point_box(local, shape.half)
        else:
            sd = ref.point_cylinder(local, shape.radius, shape.half_length)
        want = sd - ball.radius
    c = part_case(shape, T, ball)
    got = c.distance[:, 0]
    # outside the ball the body's distance is exact; a body reaching into the ball reads
    # its boundary's deepest point, no deeper than the true depth of the solid body
    out = want >= 0
    near = out & (want < 100.0)
    assert np.all(np.abs(got[near] - want[near]) <= TOL)
    assert np.all(got[out & ~near] >= 100.0 - TOL)
    assert np.all(got[~out] < 0)
    assert np.all(np.isfinite(got))


def test_capsule_into_the_ball_depth():
    """A capsule whose axis passes through the ball's centre: depth = R + r."""
    ball = ref.Ball((0.0, 0.0, 0.0), 50.0)
    T = np.eye(4)[None]
    c = part_case(Capsule(np.array([-80.0, 0, 0]), np.array([80.0, 0, 0]), 10.0), T, ball)
    assert c.distance[0, 0] == pytest.approx(-60.0, abs=TOL)
    assert c.colliding[0]


def test_far_minimum_of_a_part_pair():
    """Farther than band everywhere: the exact minimum all the same."""
    rng = np.random.default_rng(4)
    T = random_frames(rng, 200, lift=(400.0, 900.0))
    a, b, r = np.array([0.0, 0, -40]), np.array([10.0, 0, 60]), 12.0
    c = part_case(Capsule(a, b, r), T, ref.HalfSpace(), band=50.0)
    za = (T[:, :3, :3] @ a + T[:, :3, 3])[:, 2]
    zb = (T[:, :3, :3] @ b + T[:, :3, 3])[:, 2]
    want = np.minimum(za, zb) - r
    assert np.all(c.distance[:, 0] >= 50.0 - TOL)
    assert c.pair_min[0] == pytest.approx(want.min(), abs=TOL)
    assert want[c.pair_argmin[0]] == pytest.approx(want.min(), abs=TOL)


# --------------------------------------------------------------------------- broad phase


def coal_distance(s1, W1, s2, W2) -> float:
    """coal on one pair of primitives at world poses (the brute-force reference)."""

    def geometry(s, W):
        if isinstance(s, Capsule):
            u = s.b - s.a
            length = float(np.linalg.norm(u))
            z = u / length
            x = np.cross([0.0, 0.0, 1.0] if abs(z[2]) < 0.9 else [1.0, 0.0, 0.0], z)
            x /= np.linalg.norm(x)
            local = pose(np.column_stack([x, np.cross(z, x), z]), 0.5 * (s.a + s.b))
            return coal.Capsule(s.radius, length), W @ local
        if isinstance(s, Box):
            return coal.Box(*(2 * s.half)), W @ s.pose
        return coal.Cylinder(s.radius, 2 * s.half_length), W @ s.pose

    g1, P1 = geometry(s1, W1)
    g2, P2 = geometry(s2, W2)
    return coal.distance(
        g1,
        coal.Transform3s(P1[:3, :3], P1[:3, 3]),
        g2,
        coal.Transform3s(P2[:3, :3], P2[:3, 3]),
        coal.DistanceRequest(),
        coal.DistanceResult(),
    )


SHAPES = {
    "capsule": lambda: Capsule(np.array([-40.0, 5, 0]), np.array([60.0, -5, 20]), 11.0),
    "box": lambda: Box(
        pose(random_rotation(np.random.default_rng(7)), (3.0, 4.0, 5.0)),
        np.array([70.0, 8.0, 25.0]),
    ),
    "cylinder": lambda: Cylinder(
        pose(random_rotation(np.random.default_rng(8)), (0.0, 9.0, 1.0)), 30.0, 12.0
    ),
}


@settings(max_examples=15, deadline=None)
@given(st.sampled_from(list(SHAPES)), st.sampled_from(list(SHAPES)), st.integers(0, 10_000))
def test_broad_phase_hides_nothing(kind1, kind2, seed):
    """Every configuration within band reads coal's own distance; the others read at least
    band; the minimum is brute force's."""
    rng = np.random.default_rng(seed)
    n = 60
    s1, s2 = SHAPES[kind1](), SHAPES[kind2]()
    T1 = random_frames(rng, n, spread=80.0, lift=(-80.0, 80.0))
    T2 = random_frames(rng, n, spread=80.0, lift=(-80.0, 80.0))
    c = single(
        body("one", s1, frame="arm1"),
        body("two", s2, frame="arm2"),
        {"arm1": T1, "arm2": T2},
        band=40.0,
    )
    brute = np.array([coal_distance(s1, T1[k], s2, T2[k]) for k in range(n)])
    got = c.distance[:, 0]
    near = brute < 40.0
    tol = np.where(brute < 0, 1e-2, EPS)
    assert np.all(np.abs(got[near] - brute[near]) <= tol[near])
    assert np.all(got[~near] >= 40.0 - EPS)
    assert c.pair_min[0] == pytest.approx(brute.min(), abs=1e-2 if brute.min() < 0 else EPS)


@pytest.mark.parametrize("kind", list(SHAPES))
def test_far_minimum_is_brute_force(kind):
    rng = np.random.default_rng(11)
    n = 150
    s1, s2 = SHAPES[kind](), SHAPES["box"]()
    T1 = random_frames(rng, n, spread=300.0, lift=(400.0, 700.0))
    c = single(
        body("one", s1, frame="arm1"), body("two", s2), {"arm1": T1, "world": world(n)}, band=30.0
    )
    brute = np.array([coal_distance(s1, T1[k], s2, np.eye(4)) for k in range(n)])
    assert brute.min() > 30.0
    assert c.pair_min[0] == pytest.approx(brute.min(), abs=EPS)
    assert brute[c.pair_argmin[0]] == pytest.approx(brute.min(), abs=EPS)


# --------------------------------------------------------------------------- the result


def test_clearance_summary_and_collisions():
    n = 40
    T = np.tile(np.eye(4), (n, 1, 1))
    x = np.concatenate([np.linspace(100, 5, 20), np.linspace(5, 100, 20)])
    T[:, 0, 3] = x
    cap = Capsule(np.zeros(3), np.array([0.0, 0, 100]), 10.0)
    bodies = Bodies(
        (body("fixed", cap), body("moving", cap, frame="arm1")),
        None,
        (("fixed", "moving"),),
        margin=15.0,
    )
    c = check_clearance(bodies, {"world": world(n), "arm1": T})
    want = x - 20.0
    np.testing.assert_allclose(c.minimum, want, atol=1e-9)
    assert np.array_equal(c.closest, np.zeros(n, dtype=int))
    assert np.array_equal(c.too_close, want < 15.0)
    assert np.array_equal(c.colliding, want < 0.0)
    s = 2.0 * np.arange(n)
    (run,) = c.collisions(s)
    hits = np.flatnonzero(want < 0)
    assert (run.first, run.last) == (hits[0], hits[-1])
    assert (run.s_first, run.s_last) == (s[hits[0]], s[hits[-1]])
    assert run.depth == pytest.approx(15.0) and run.deepest in (19, 20)
    assert run.pair == ("fixed", "moving")


def test_errors_and_no_nan():
    cap = Capsule(np.zeros(3), np.array([0.0, 0, 100]), 10.0)
    bodies = Bodies((body("a", cap), body("b", cap, frame="arm3")), None, (("a", "b"),))
    with pytest.raises(ValueError, match="body 'b' is fixed to frame 'arm3'"):
        check_clearance(bodies, {"world": world(3)})
    bad = np.tile(np.eye(4), (3, 1, 1))
    bad[1, 0, 3] = np.nan
    with pytest.raises(ValueError, match=r"frame 'arm3' is not finite at configurations \[1\]"):
        check_clearance(bodies, {"world": world(3), "arm3": bad})
    with pytest.raises(ValueError, match="must have shape"):
        check_clearance(bodies, {"world": world(3), "arm3": world(4)})
    with pytest.raises(ValueError, match="no body called 'c'"):
        check_clearance(bodies, {"world": world(3)}, pairs=[("a", "c")])
    with pytest.raises(ValueError, match="no part solid"):
        check_clearance(bodies, {"world": world(3)}, pairs=[("a", "part")])
    with pytest.raises(ValueError, match="band must be"):
        check_clearance(bodies, {"world": world(3), "arm3": world(3)}, band=float("nan"))

    class NaNSolid(ref.HalfSpace):
        def signed_distance(self, points, band):
            return np.full(len(points), np.nan)

    nan_bodies = Bodies((body("a", cap),), NaNSolid(), (("a", "part"),))
    with pytest.raises(ValueError, match="returned NaN"):
        check_clearance(nan_bodies, {"world": world(3), "part": world(3)})
