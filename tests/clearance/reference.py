"""Test-side distances, written independently of weldgen.clearance: closed forms for
points, segments, planes, boxes, cylinders and spheres, and analytic part solids."""

from __future__ import annotations

import numpy as np

from weldgen.clearance.shapes import Mesh


def point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points p (..., 3) to the segments a-b (..., 3): projection, clamped."""
    d = b - a
    dd = np.sum(d * d, axis=-1)
    t = np.where(dd > 0, np.sum((p - a) * d, axis=-1) / np.where(dd > 0, dd, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * d), axis=-1)


def segment_segment(p1, q1, p2, q2) -> float:
    """Distance between two segments: the smaller of the interior stationary point of
    |x(s) - y(t)|^2 (when it lies in the unit square) and the four edge cases (an end
    against the other segment)."""
    p1, q1, p2, q2 = (np.asarray(x, dtype=float) for x in (p1, q1, p2, q2))
    best = min(
        point_segment(p1, p2, q2),
        point_segment(q1, p2, q2),
        point_segment(p2, p1, q1),
        point_segment(q2, p1, q1),
    )
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    A = np.array([[d1 @ d1, -(d1 @ d2)], [-(d1 @ d2), d2 @ d2]])
    if abs(np.linalg.det(A)) > 1e-9 * max(A[0, 0] * A[1, 1], 1e-300):
        s, t = np.linalg.solve(A, [-(d1 @ r), d2 @ r])
        if 0 <= s <= 1 and 0 <= t <= 1:
            best = min(best, float(np.linalg.norm(p1 + s * d1 - p2 - t * d2)))
    return float(best)


def point_box(p: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Signed distance of points p (M, 3) in the box's own frame to the box of half sizes."""
    q = np.abs(p) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(q.max(axis=-1), 0.0)


def point_cylinder(p: np.ndarray, radius: float, half_length: float) -> np.ndarray:
    """Signed distance of points p (M, 3) in the cylinder's frame (axis z) to the solid."""
    radial = np.hypot(p[:, 0], p[:, 1]) - radius
    axial = np.abs(p[:, 2]) - half_length
    outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
    return outside + np.minimum(np.maximum(radial, axial), 0.0)


def cylinder_plane(centre: np.ndarray, axis: np.ndarray, radius: float, half: float) -> float:
    """Lowest z of a cylinder (centre, unit axis): its height above the plane z = 0."""
    uz = abs(axis[2])
    return float(centre[2] - half * uz - radius * np.sqrt(max(1.0 - uz * uz, 0.0)))


class HalfSpace:
    """The part solid z < 0 (Part frame), exact signed distance ``z``; within 300 mm."""

    source = "test half-space z < 0"
    accuracy = 0.0
    extent = np.array([[-300.0, 300.0], [-300.0, 300.0], [-300.0, 0.0]])
    mesh = Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))

    def signed_distance(self, points: np.ndarray, band: float) -> np.ndarray:
        return points[:, 2].copy()


class Ball:
    """The part solid |p - centre| < radius, exact signed distance; far values clipped
    to the band (as the protocol allows)."""

    source = "test ball"
    accuracy = 0.0
    mesh = Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))

    def __init__(self, centre, radius: float) -> None:
        self.centre = np.asarray(centre, dtype=float)
        self.radius = float(radius)
        self.extent = np.column_stack([self.centre - radius, self.centre + radius])
        self.points = 0

    def signed_distance(self, points: np.ndarray, band: float) -> np.ndarray:
        self.points += len(points)
        d = np.linalg.norm(points - self.centre, axis=1) - self.radius
        return np.where(d > band, band + 7.0, np.where(d < -band, -band - 7.0, d))
