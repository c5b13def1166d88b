"""The distance check: the signed distance of every pair of bodies that must not touch, at
N configurations (docs/clearance.md, "The distance check").

Public names: :func:`check_clearance`, :class:`Clearance`, :class:`Collision`,
:data:`PART_ERROR`.

Inputs: the cell's :class:`~weldgen.clearance.shapes.Bodies` and the frames of
:func:`weldgen.clearance.frames.body_frames` (name -> (N, 4, 4), world O, mm). The N
configurations are any set (the samples of a seam, or one sample at many track
positions): nothing here depends on their order but :meth:`Clearance.collisions`.

How a pair is measured (mm; negative = penetration):

- **Two primitives** (capsule, box, cylinder; a mesh through a coal BVH, whose
  penetration is not a volume depth): every shape is
  enclosed in a bounding capsule (itself for a capsule; the axis for a cylinder; the
  longest axis and the other two half sizes' hypotenuse for a box; a sphere for a mesh).
  The distance of the bounding capsules, all shape pairs and all samples at once in
  NumPy, is a lower bound; coal computes the exact signed distance only where that bound
  is below ``band`` (coal's GJK to about 1e-4 mm, and its EPA penetration depth to about
  1e-3 mm for overlapping primitives). Two capsules need no library: the segment distance
  minus the radii is exact, their penetration depth too.
- **A body and the part**: ``bodies.part.signed_distance`` in the Part frame, by branch
  and bound over patches of each shape's boundary (a capsule's axis, its radius
  subtracted; a box's faces; a cylinder's side and caps; a mesh's triangles), evaluated at
  the patches' corners, all configurations at once (:mod:`weldgen.clearance._part` states
  the bound, ``sqrt(D^2 - rho^2) - s`` from the corners' smallest distance ``D``). First,
  the body's bounding sphere drops the configurations where the whole body is farther
  than ``band``. Sampling error: the result is within ``[-accuracy, error + accuracy]``
  of the true smallest distance of the body's boundary (``error``: :data:`PART_ERROR`,
  0.25 mm by default; ``accuracy``: the part solid's). Negative values are the depth of
  the deepest point of the body's boundary under the part's surface (a capsule: its
  axis's deepest point plus the radius); depths beyond ``band`` read ``<= -band`` (at
  least that deep), not refined.

Wherever the true distance is below ``band`` the value is exact to those precisions;
elsewhere it is some value ``>= band`` (within ``error`` for the part pairs: a distance
in ``[band - error, band)`` may read as ``band``). :attr:`Clearance.pair_min` is the exact
minimum over the N configurations for every pair, also where it exceeds ``band``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np
from numpy.typing import ArrayLike

from ..geometry.masks import runs
from ..geometry.rigid import frame_with_z, homogeneous, rigid_inverse
from ._cells import patches_of
from ._part import search_patches, signed_distance, to_part
from ._segments import segment_distance
from .shapes import Bodies, Body, Box, Capsule, Cylinder, Mesh, PartSolid, Shape

__all__ = ["PART_ERROR", "Clearance", "Collision", "check_clearance"]

PART_ERROR = 0.25
"""mm: the part pairs' sampling error (the branch and bound's tolerance), default."""

EPA_ITERATIONS = 1000
EPA_TOLERANCE = 1e-8
"""coal's penetration depth (EPA) settings."""

PART = "part"
"""The part's name in :attr:`Bodies.pairs`."""


@dataclass(frozen=True)
class Collision:
    """One run of consecutive configurations where a pair penetrates (distance < 0), or is
    closer than another threshold (:meth:`Clearance.stretches`).

    ``first``, ``last``: configuration indices (inclusive); ``s_first``, ``s_last``: their
    ``s`` values (mm of seam, or the indices when none were given); ``depth``: minus the
    smallest distance in the run, mm (the largest penetration, > 0, for a collision), at
    configuration ``deepest``.
    """

    pair: tuple[str, str]
    first: int
    last: int
    s_first: float
    s_last: float
    depth: float
    deepest: int


@dataclass(frozen=True, eq=False)
class Clearance:
    """The signed distances of P pairs at N configurations (mm).

    Attributes
    ----------
    pairs : tuple of (str, str)
        The pairs, in the columns' order.
    distance : (N, P)
        Signed distance, mm, negative inside (the penetration depth): exact where below
        ``band`` (module docstring for the precision), else some value ``>= band``.
    pair_min : (P,)
        The smallest distance of each pair over the N configurations, exact (also when it
        exceeds ``band``), mm.
    pair_argmin : (P,) int
        Where it occurs (configuration index).
    margin : float
        The smallest distance allowed (``Bodies.margin``), mm.
    band : float
        The band of :attr:`distance`, mm.
    """

    pairs: tuple[tuple[str, str], ...]
    distance: np.ndarray
    pair_min: np.ndarray
    pair_argmin: np.ndarray
    margin: float
    band: float

    @property
    def minimum(self) -> np.ndarray:
        """(N,) the smallest distance over the pairs at each configuration, mm (``inf``
        when there are no pairs)."""
        if not self.pairs:
            return np.full(self.distance.shape[0], np.inf)
        return self.distance.min(axis=1)

    @property
    def closest(self) -> np.ndarray:
        """(N,) int: the index of the pair at :attr:`minimum` (-1 when there are no pairs)."""
        if not self.pairs:
            return np.full(self.distance.shape[0], -1, dtype=np.intp)
        return self.distance.argmin(axis=1)

    @property
    def too_close(self) -> np.ndarray:
        """(N,) bool: :attr:`minimum` below :attr:`margin`."""
        return self.minimum < self.margin

    @property
    def colliding(self) -> np.ndarray:
        """(N,) bool: some pair penetrates (:attr:`minimum` < 0)."""
        return self.minimum < 0.0

    def collisions(self, s: ArrayLike | None = None) -> list[Collision]:
        """The runs of penetration of every pair (:meth:`stretches` below 0)."""
        return self.stretches(0.0, s)

    def stretches(self, below: float, s: ArrayLike | None = None) -> list[Collision]:
        """The runs of consecutive configurations where a pair is closer than ``below``
        (mm), by pair order then configuration; ``depth`` is minus the run's smallest
        distance (a penetration where positive).

        ``s`` (N,): the configurations' arc lengths (mm) for the runs' ``s_first`` and
        ``s_last``; the indices when omitted. Raises ValueError for another shape.
        """
        n = self.distance.shape[0]
        sv = np.arange(n, dtype=float) if s is None else np.asarray(s, dtype=float)
        if sv.shape != (n,):
            raise ValueError(f"s must have shape ({n},), not {sv.shape}")
        out: list[Collision] = []
        for p, pair in enumerate(self.pairs):
            col = self.distance[:, p]
            for a, b in runs(col < below):
                k = a + int(np.argmin(col[a:b]))
                out.append(
                    Collision(pair, a, b - 1, float(sv[a]), float(sv[b - 1]), float(-col[k]), k)
                )
        return out


# --------------------------------------------------------------------------- placement


def _frame_of(body: Body, frames: dict[str, np.ndarray], n: int | None) -> np.ndarray:
    """The (N, 4, 4) frame of ``body``; ValueError naming the body when it is missing or
    malformed."""
    if body.frame not in frames:
        raise ValueError(
            f"body {body.name!r} is fixed to frame {body.frame!r}, which the frames do not "
            f"have (they have {sorted(frames)})"
        )
    return _checked_frame(body.frame, frames[body.frame], n)


def _checked_frame(name: str, value: ArrayLike, n: int | None) -> np.ndarray:
    T = np.asarray(value, dtype=float)
    if T.ndim != 3 or T.shape[1:] != (4, 4) or (n is not None and T.shape[0] != n):
        want = "(N, 4, 4)" if n is None else f"({n}, 4, 4)"
        raise ValueError(f"frame {name!r} must have shape {want}, not {T.shape}")
    if not np.all(np.isfinite(T)):
        bad = np.flatnonzero(~np.isfinite(T).all(axis=(1, 2)))
        raise ValueError(f"frame {name!r} is not finite at configurations {bad[:10].tolist()}")
    return T


def _axis_pose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A pose (4, 4) at the midpoint of ``a``-``b`` whose z axis points from a to b."""
    return homogeneous(frame_with_z(b - a), 0.5 * (a + b))


@dataclass(frozen=True, eq=False)
class _Placed:
    """One shape of one body: its bounding capsule (body frame), its coal geometry and
    pose (coal's primitives are centred, axis z)."""

    body: str
    shape: Shape
    frame: str
    seg_a: np.ndarray
    seg_b: np.ndarray
    seg_r: float
    geometry: object
    pose: np.ndarray


def _place(body: Body) -> list[_Placed]:
    out = []
    for shape in body.shapes:
        if isinstance(shape, Capsule):
            a, b = np.asarray(shape.a, dtype=float), np.asarray(shape.b, dtype=float)
            r = float(shape.radius)
            length = float(np.linalg.norm(b - a))
            geometry = coal.Capsule(r, length) if length > 0 else coal.Sphere(r)
            pose = _axis_pose(a, b)
        elif isinstance(shape, Box):
            pose = np.asarray(shape.pose, dtype=float)
            half = np.asarray(shape.half, dtype=float)
            k = int(np.argmax(half))
            a, b = pose[:3, 3] - half[k] * pose[:3, k], pose[:3, 3] + half[k] * pose[:3, k]
            r = float(np.sqrt(np.sum(np.delete(half, k) ** 2)))
            geometry = coal.Box(*(2.0 * half))
        elif isinstance(shape, Cylinder):
            pose = np.asarray(shape.pose, dtype=float)
            h = float(shape.half_length)
            a, b = pose[:3, 3] - h * pose[:3, 2], pose[:3, 3] + h * pose[:3, 2]
            r = float(shape.radius)
            geometry = coal.Cylinder(r, 2.0 * h)
        elif isinstance(shape, Mesh):
            v = np.asarray(shape.vertices, dtype=float)
            centre = 0.5 * (v.min(axis=0) + v.max(axis=0))
            a = b = centre
            r = float(np.linalg.norm(v - centre, axis=1).max())
            model = coal.BVHModelOBBRSS()
            model.beginModel(len(shape.faces), len(v))
            model.addVertices(np.ascontiguousarray(v))
            model.addTriangles(np.ascontiguousarray(shape.faces, dtype=np.int64))
            model.endModel()
            geometry, pose = model, np.eye(4)
        else:
            raise TypeError(f"body {body.name!r}: not a shape: {type(shape).__name__}")
        out.append(_Placed(body.name, shape, body.frame, a, b, r, geometry, pose))
    return out


def _world_segments(placed: _Placed, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bounding capsule's axis ends in the world, (N, 3) each."""
    R, p = T[:, :3, :3], T[:, :3, 3]
    return R @ placed.seg_a + p, R @ placed.seg_b + p


# --------------------------------------------------------------------------- primitive pairs


class _CoalPair:
    """The exact signed distance of two placed shapes at chosen configurations (coal, or
    the segment formula for two capsules)."""

    def __init__(self, s1: _Placed, s2: _Placed, T1: np.ndarray, T2: np.ndarray) -> None:
        self.s1, self.s2, self.T1, self.T2 = s1, s2, T1, T2
        self.capsules = isinstance(s1.shape, Capsule) and isinstance(s2.shape, Capsule)
        if not self.capsules:
            self.fn = coal.ComputeDistance(s1.geometry, s2.geometry)
            self.request = coal.DistanceRequest()
            # EPA on curved primitives converges slowly; these settings give the depth
            # to about 1e-3 mm (only penetrating configurations pay for them).
            self.request.epa_max_iterations = EPA_ITERATIONS
            self.request.epa_tolerance = EPA_TOLERANCE
            self.result = coal.DistanceResult()

    def exact(self, idx: np.ndarray) -> np.ndarray:
        """(len(idx),) the exact signed distances at configurations ``idx``, mm."""
        if self.capsules:
            a1, b1 = _world_segments(self.s1, self.T1[idx])
            a2, b2 = _world_segments(self.s2, self.T2[idx])
            return segment_distance(a1, b1, a2, b2) - self.s1.seg_r - self.s2.seg_r
        W1 = self.T1[idx] @ self.s1.pose
        W2 = self.T2[idx] @ self.s2.pose
        R1, p1, R2, p2 = W1[:, :3, :3], W1[:, :3, 3], W2[:, :3, :3], W2[:, :3, 3]
        out = np.empty(len(idx))
        tf1, tf2 = coal.Transform3s(), coal.Transform3s()
        fn, request, result = self.fn, self.request, self.result
        for k in range(len(idx)):
            tf1.setRotation(R1[k])
            tf1.setTranslation(p1[k])
            tf2.setRotation(R2[k])
            tf2.setTranslation(p2[k])
            result.clear()
            out[k] = fn(tf1, tf2, request, result)
        return out


def _primitive_pair(
    shapes1: list[_Placed],
    shapes2: list[_Placed],
    T1: np.ndarray,
    T2: np.ndarray,
    band: float,
) -> tuple[np.ndarray, np.ndarray, list[_CoalPair]]:
    """(distance (N,), lower bound (N,), the shape pairs) of two bodies of primitives."""
    n = T1.shape[0]
    dist = np.full(n, np.inf)
    lower = np.full(n, np.inf)
    pairs = []
    for s1 in shapes1:
        a1, b1 = _world_segments(s1, T1)
        for s2 in shapes2:
            a2, b2 = _world_segments(s2, T2)
            lb = segment_distance(a1, b1, a2, b2) - s1.seg_r - s2.seg_r
            pair = _CoalPair(s1, s2, T1, T2)
            pairs.append(pair)
            lower = np.minimum(lower, lb)
            if pair.capsules:
                dist = np.minimum(dist, lb)
                continue
            value = lb.copy()
            near = np.flatnonzero((lb < band) & (lb < dist))
            if near.size:
                value[near] = pair.exact(near)
            dist = np.minimum(dist, value)
    return dist, lower, pairs


def _primitive_min(
    dist: np.ndarray, lower: np.ndarray, pairs: list[_CoalPair], band: float
) -> tuple[float, int]:
    """The exact minimum of a primitive pair over the configurations, from its band-limited
    distances and lower bounds: the configurations in the order of their lower bound are
    evaluated exactly until the best is no more than the next bound."""
    k = int(np.argmin(dist))
    if dist[k] < band:
        return float(dist[k]), k
    best, where = np.inf, -1
    order = np.argsort(lower, kind="stable")
    start, chunk = 0, 8
    while start < len(order) and lower[order[start]] < best:
        idx = order[start : start + chunk]
        idx = idx[lower[idx] < best]
        values = np.min([p.exact(idx) for p in pairs], axis=0)
        k = int(np.argmin(values))
        if values[k] < best:
            best, where = float(values[k]), int(idx[k])
        start, chunk = start + chunk, 2 * chunk
    return best, where


# --------------------------------------------------------------------------- part pairs


def _bounding_sphere(shapes: Sequence[Shape]) -> tuple[np.ndarray, float]:
    """A sphere (centre (3,), radius) in the body frame holding every shape."""
    points, pads = [], []
    for shape in shapes:
        if isinstance(shape, Capsule):
            points += [np.asarray(shape.a, float), np.asarray(shape.b, float)]
            pads += [float(shape.radius)] * 2
        elif isinstance(shape, Box):
            signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
            corners = (signs * np.asarray(shape.half, float)) @ np.asarray(shape.pose)[:3, :3].T
            points += list(corners + np.asarray(shape.pose, float)[:3, 3])
            pads += [0.0] * 8
        elif isinstance(shape, Cylinder):
            pose = np.asarray(shape.pose, float)
            for z in (-shape.half_length, shape.half_length):
                points.append(pose[:3, 3] + z * pose[:3, 2])
                pads.append(float(shape.radius))
        else:
            points += list(np.asarray(shape.vertices, float))
            pads += [0.0] * len(shape.vertices)
    pts = np.array(points)
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    radius = float(np.max(np.linalg.norm(pts - centre, axis=1) + np.array(pads)))
    return centre, radius


def _far_band(part: PartSolid, points: np.ndarray) -> float:
    """A band within which the part's distance is exact for every one of ``points``
    (Part frame): an upper bound of their distance to the solid, which lies in the extent
    box (the distance to the box plus its diagonal)."""
    ext = np.asarray(part.extent, dtype=float)
    outside = np.maximum(np.maximum(ext[:, 0] - points, points - ext[:, 1]), 0.0)
    diagonal = float(np.linalg.norm(ext[:, 1] - ext[:, 0]))
    return float(np.linalg.norm(outside, axis=1).max()) + diagonal + 1.0


CHUNK = 4096
"""Configurations checked at a time (the search's memory grows with their number)."""

FAR_SAMPLES = 64
"""Configurations, evenly spread, searched first for the minimum of a body-part pair that
stays farther than the band; then only those whose bounding sphere could beat it."""


class _PartPair:
    """A body against the part solid."""

    def __init__(self, body: Body, part: PartSolid, M: np.ndarray, error: float) -> None:
        self.body, self.part, self.M, self.error = body, part, M, error
        self.centre, self.radius = _bounding_sphere(body.shapes)
        self.families = [patches_of(shape) for shape in body.shapes]
        self.points = 0

    def _centres(self, idx: np.ndarray) -> np.ndarray:
        return to_part(self.M, idx, np.broadcast_to(self.centre, (len(idx), 3)))

    def distance(self, band: float) -> np.ndarray:
        """(N,) values: exact below ``band`` (to ``error`` + accuracy), else ``>= band``."""
        every = np.arange(self.M.shape[0])
        lb = signed_distance(self.part, self._centres(every), band + self.radius) - self.radius
        near = np.flatnonzero(lb < band)
        ub = lb.copy()
        ub[near] = np.inf
        for family in self.families:
            self.points += search_patches(
                family, self.part, self.M, near, ub, band=band, error=self.error
            )
        return ub

    def minimum(self, dist: np.ndarray, band: float) -> tuple[float, int]:
        """The exact minimum over every configuration (``dist``: :meth:`distance`)."""
        k = int(np.argmin(dist))
        if dist[k] < band:
            return float(dist[k]), k
        n = self.M.shape[0]
        every = np.arange(n)
        centres = self._centres(every)
        big = _far_band(self.part, centres) + self.radius
        # farther than the band everywhere: first the minimum over FAR_SAMPLES
        # configurations evenly spread and the one whose bounding sphere comes closest
        lb = signed_distance(self.part, centres, big) - self.radius
        spread = np.linspace(0, n - 1, min(n, FAR_SAMPLES)).round().astype(np.int64)
        some = np.unique(np.r_[spread, int(np.argmin(lb))])
        ub = np.full(n, np.inf)
        for family in self.families:
            self.points += search_patches(
                family, self.part, self.M, some, ub, band=big, error=self.error, shared=True
            )
        # then every configuration whose bound could still beat that, with the best so far
        best = int(np.argmin(ub))
        rest = np.flatnonzero((lb < ub[best] - self.error) & ~np.isin(every, some))
        if rest.size:
            rest = np.r_[best, rest]
            for family in self.families:
                self.points += search_patches(
                    family, self.part, self.M, rest, ub, band=big, error=self.error,
                    shared=True,
                )  # fmt: skip
        k = int(np.argmin(ub))
        return float(ub[k]), k


# --------------------------------------------------------------------------- the check


def _pair_names(bodies: Bodies, pairs: Sequence[tuple[str, str]]) -> tuple[tuple[str, str], ...]:
    known = {b.name for b in bodies.bodies}
    out = []
    for pair in pairs:
        if len(pair) != 2 or pair[0] == pair[1]:
            raise ValueError(f"a pair is two different body names, not {pair!r}")
        for name in pair:
            if name == PART:
                if bodies.part is None:
                    raise ValueError(f"pair {pair!r}: the cell has no part solid")
            elif name not in known:
                raise ValueError(f"pair {pair!r}: no body called {name!r}")
        out.append((str(pair[0]), str(pair[1])))
    return tuple(out)


def check_clearance(
    bodies: Bodies,
    frames: dict[str, np.ndarray],
    *,
    band: float = 100.0,
    pairs: Sequence[tuple[str, str]] | None = None,
    error: float = PART_ERROR,
    minima: bool = True,
) -> Clearance:
    """The signed distance of every pair at every configuration (module docstring).

    Parameters
    ----------
    bodies : Bodies
        The bodies and the part solid (name ``"part"``, frame ``"part"``).
    frames : dict of str -> (N, 4, 4)
        World poses of the frames, mm (:func:`weldgen.clearance.frames.body_frames`); only
        those the checked bodies are fixed to are needed.
    band : float
        mm, > 0: distances below it are exact; above it, any value ``>= band``.
    pairs : sequence of (str, str), optional
        The pairs to check; ``bodies.pairs`` when omitted.
    error : float
        mm, > 0: the part pairs' sampling error.
    minima : bool
        Search every pair's exact minimum over the configurations (``pair_min``); without
        it, ``pair_min`` is the smallest of ``distance`` (``>= band`` for a far pair).

    Returns
    -------
    Clearance

    Raises
    ------
    ValueError
        A pair naming no body (or the part when there is none), a frame missing for a
        body or of the wrong shape or not finite, ``band`` or ``error`` not positive, a
        part solid returning NaN.
    """
    if not (np.isfinite(band) and band > 0):
        raise ValueError(f"band must be a positive number of mm, not {band!r}")
    if not (np.isfinite(error) and error > 0):
        raise ValueError(f"error must be a positive number of mm, not {error!r}")
    names = _pair_names(bodies, bodies.pairs if pairs is None else pairs)
    sizes = {np.asarray(v).shape[0] for v in frames.values() if np.ndim(v) == 3}
    if len(sizes) == 1 and (total := sizes.pop()) > CHUNK:
        # in chunks of configurations: the search's memory grows with their number
        parts = [
            check_clearance(
                bodies, {k: np.asarray(v)[a : a + CHUNK] for k, v in frames.items()},
                band=band, pairs=names, error=error, minima=minima,
            )
            for a in range(0, total, CHUNK)
        ]  # fmt: skip
        return _joined(parts, CHUNK)
    used = sorted({name for pair in names for name in pair})
    n: int | None = None
    T: dict[str, np.ndarray] = {}
    for name in used:
        if name == PART:
            if PART not in frames:
                raise ValueError("the part's frame 'part' is missing from the frames")
            T[name] = _checked_frame(PART, frames[PART], n)
        else:
            T[name] = _frame_of(bodies.body(name), frames, n)
        n = T[name].shape[0] if n is None else n
    if n is None:
        n = next((np.asarray(v).shape[0] for v in frames.values()), 0)
    placed = {name: _place(bodies.body(name)) for name in used if name != PART}
    part_T_world = rigid_inverse(T[PART]) if PART in T else None

    distance = np.empty((n, len(names)))
    pair_min = np.empty(len(names))
    pair_argmin = np.zeros(len(names), dtype=np.intp)
    for p, (a, b) in enumerate(names):
        if n == 0:
            pair_min[p], pair_argmin[p] = np.inf, -1
            continue
        if PART in (a, b):
            other = b if a == PART else a
            assert bodies.part is not None and part_T_world is not None
            pp = _PartPair(bodies.body(other), bodies.part, part_T_world @ T[other], error)
            distance[:, p] = pp.distance(band)
            if minima:
                pair_min[p], pair_argmin[p] = pp.minimum(distance[:, p], band)
            else:
                pair_argmin[p] = int(np.argmin(distance[:, p]))
                pair_min[p] = distance[pair_argmin[p], p]
        else:
            dist, lower, shape_pairs = _primitive_pair(placed[a], placed[b], T[a], T[b], band)
            distance[:, p] = dist
            if minima:
                pair_min[p], pair_argmin[p] = _primitive_min(dist, lower, shape_pairs, band)
            else:
                pair_argmin[p] = int(np.argmin(dist))
                pair_min[p] = dist[pair_argmin[p]]
    return Clearance(names, distance, pair_min, pair_argmin, float(bodies.margin), float(band))


def _joined(parts: list[Clearance], chunk: int) -> Clearance:
    """One :class:`Clearance` of consecutive chunks of ``chunk`` configurations."""
    first = parts[0]
    distance = np.concatenate([c.distance for c in parts])
    mins = np.stack([c.pair_min for c in parts])  # (chunks, P)
    best = np.argmin(mins, axis=0)
    cols = np.arange(mins.shape[1])
    argmin = np.stack([c.pair_argmin for c in parts])[best, cols] + best * chunk
    return Clearance(
        first.pairs, distance, mins[best, cols], argmin.astype(np.intp), first.margin, first.band
    )
