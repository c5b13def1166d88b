"""Equal arc-length sampling of a weld seam (constant weld speed, eq. 54).

The seam parameter ``lam`` is not arc length, so equal steps in ``lam`` do not give a
constant weld speed.  Given the arc-length integrand ``speed(lam) = ds/dlam`` (the
derived ``|dP/dlam| = sqrt(r'^2 + r^2 alpha'^2 + z'^2)``; the print of eq. 54 omits the
``r^2``), this module builds ``s(lam) = int_{lam0}^{lam} speed`` by composite
Gauss-Legendre quadrature on adaptively refined panels and inverts it at
``s_i = i * spacing``.  NumPy and SciPy only; lengths in mm.

Also here: :func:`project_along_normal`, the scalar Newton iteration that puts a weaved
point (eq. 13, tangent-plane form) back onto the surface ``F = 0`` along ``a_sur``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ArcLength",
    "SeamSpeedError",
    "arc_length",
    "project_along_normal",
    "sample_equal_arc_length",
]

FloatArray = NDArray[np.float64]
SpeedFn = Callable[[FloatArray], FloatArray]

_ORDER = 20
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(_ORDER)
_EPS = np.finfo(float).eps
_INITIAL_PANELS = 16


class SeamSpeedError(ValueError):
    """``ds/dlam`` is zero, nearly zero or not finite at :attr:`lam` (the seam stops)."""

    def __init__(self, message: str, lam: float) -> None:
        super().__init__(message)
        self.lam = lam


def _eval_speed(speed: SpeedFn, lam: FloatArray) -> FloatArray:
    """``speed(lam)`` broadcast to ``lam``'s shape; raises if the seam stops."""
    v = np.broadcast_to(np.asarray(speed(lam), dtype=float), lam.shape)
    bad = ~np.isfinite(v)
    if bad.any():
        where = float(lam[bad].flat[0])
        raise SeamSpeedError(f"seam speed ds/dlam is not finite at lam = {where!r}", where)
    if (v <= 0.0).any():
        where = float(lam[v <= 0.0].flat[0])
        raise SeamSpeedError(
            f"seam speed ds/dlam is not positive at lam = {where!r} (the seam stops)", where
        )
    return v


def _gl(speed: SpeedFn, a: FloatArray, b: FloatArray) -> FloatArray:
    """Gauss-Legendre integral of ``speed`` over ``[a, b]`` (element-wise, any shapes)."""
    half = 0.5 * (b - a)
    x = (a + half)[..., None] + half[..., None] * _NODES
    return half * (_eval_speed(speed, x) @ _WEIGHTS)


@dataclass(frozen=True)
class ArcLength:
    """``s(lam)`` on accepted panels: ``s = cum[k] + GL(edges[k], lam)`` in panel ``k``.

    Attributes
    ----------
    speed
        ``ds/dlam`` (vectorised).
    edges
        Panel edges, shape ``(P + 1,)``, from ``lam0`` to ``lam1``.
    cum
        ``s`` at the edges (mm), shape ``(P + 1,)``; ``cum[-1]`` is the total length.
    """

    speed: SpeedFn
    edges: FloatArray
    cum: FloatArray

    @property
    def total(self) -> float:
        """Length of the seam (mm)."""
        return float(self.cum[-1])

    def _panel(self, lam: FloatArray) -> FloatArray:
        k = np.searchsorted(self.edges, lam, side="right") - 1
        return np.clip(k, 0, self.edges.size - 2)

    def s(self, lam: FloatArray) -> FloatArray:
        """Arc length (mm) at ``lam`` (any shape, inside ``[lam0, lam1]``)."""
        lam = np.asarray(lam, dtype=float)
        k = self._panel(lam)
        return self.cum[k] + _gl(self.speed, self.edges[k], lam)

    def lam(self, s: FloatArray, tol: float = 1e-10, max_iter: int = 200) -> FloatArray:
        """Invert ``s(lam) = s`` by safeguarded Newton with bisection fallback.

        Parameters
        ----------
        s
            Target arc lengths (mm), 1-D, within ``[0, total]`` (values up to ``tol``
            beyond ``total`` map to ``lam1``).
        tol
            Absolute tolerance on ``s(lam) - s`` (mm).
        max_iter
            Iteration cap; bisection alone needs ~50 halvings of a panel.

        Returns
        -------
        numpy.ndarray
            ``lam`` with ``|s(lam) - s| <= tol`` (or a bracket of a few ulps).
        """
        target = np.asarray(s, dtype=float)
        k = np.searchsorted(self.cum, target, side="right") - 1
        k = np.clip(k, 0, self.edges.size - 2)
        lo, hi = self.edges[k].copy(), self.edges[k + 1].copy()
        base = self.edges[k]
        width = self.cum[k + 1] - self.cum[k]
        frac = np.clip((target - self.cum[k]) / width, 0.0, 1.0)
        # Start from the cubic Hermite interpolant of lam(s) on the panel (end values and
        # slopes 1 / speed): one Newton step then usually meets tol.
        v = _eval_speed(self.speed, self.edges)
        h00, h10 = (1 + 2 * frac) * (1 - frac) ** 2, frac * (1 - frac) ** 2
        h01, h11 = frac**2 * (3 - 2 * frac), frac**2 * (frac - 1)
        lam = h00 * lo + h01 * hi + width * (h10 / v[k] + h11 / v[k + 1])
        lam = np.clip(lam, lo, hi)
        active = np.ones(target.shape, dtype=bool)
        for _ in range(max_iter):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                return lam
            x = lam[idx]
            f = self.cum[k[idx]] + _gl(self.speed, base[idx], x) - target[idx]
            done = (np.abs(f) <= tol) | (hi[idx] - lo[idx] <= 4 * _EPS * np.maximum(np.abs(x), 1))
            above = f > 0
            hi[idx] = np.where(above, x, hi[idx])
            lo[idx] = np.where(above, lo[idx], x)
            step = x - f / _eval_speed(self.speed, x)
            inside = (step > lo[idx]) & (step < hi[idx])
            new = np.where(inside, step, 0.5 * (lo[idx] + hi[idx]))
            lam[idx] = np.where(done, x, new)
            active[idx[done]] = False
        raise ValueError("arc-length inversion did not converge")  # pragma: no cover

    def sample(self, spacing: float, tol: float = 1e-10) -> tuple[FloatArray, FloatArray]:
        """Samples at ``s_i = i * spacing``, ``i = 0 .. N``; see :func:`sample_equal_arc_length`."""
        if not (np.isfinite(spacing) and spacing > 0):
            raise ValueError(f"spacing must be a positive finite length, got {spacing!r}")
        count = int(np.floor((self.total + tol) / spacing)) + 1
        s = spacing * np.arange(count, dtype=float)
        lam = self.lam(np.minimum(s, self.total), tol=tol)
        lam[s >= self.total] = self.edges[-1]
        lam[0] = self.edges[0]
        return lam, s


def arc_length(
    speed: SpeedFn,
    lam0: float,
    lam1: float,
    *,
    tol: float = 1e-9,
    min_speed_rtol: float = 1e-6,
    max_panels: int = 100_000,
) -> ArcLength:
    """Build ``s(lam)`` by adaptive composite Gauss-Legendre quadrature (order 20).

    A panel is accepted when its one-panel and two-half-panel integrals agree to
    ``tol * width / (lam1 - lam0)`` (floored at a few ulps of the panel integral); its
    two halves become final panels, so the error of ``s`` is below ``tol`` (mm) wherever
    it is evaluated.  Otherwise it is split and retried.

    Parameters
    ----------
    speed
        ``ds/dlam`` evaluated element-wise on an array of ``lam`` (scalars broadcast).
    lam0, lam1
        The seam's parameter range, ``lam0 < lam1``.
    tol
        Absolute accuracy of ``s`` (mm).
    min_speed_rtol
        The seam "stops" where ``speed <= min_speed_rtol * max(speed)`` at a quadrature
        node of the final panels or an end point (a heuristic threshold: a seam that
        moves a million times slower somewhere than elsewhere is treated as stopping).
    max_panels
        Refinement cap.

    Raises
    ------
    SeamSpeedError
        (a :class:`ValueError`, with the ``lam`` where it happens) ``speed`` zero, below
        ``min_speed_rtol`` of its maximum, or not finite where evaluated.
    ValueError
        ``lam0 >= lam1`` or not finite; ``speed`` zero, below ``min_speed_rtol`` of its
        maximum, or not finite where evaluated (the seam stops); refinement not
        converged (speed not integrable smoothly).  A zero where ``speed`` has a kink
        (``|dP/dlam|`` through 0 linearly) draws the refinement to it and is caught; a
        smooth double zero between nodes (e.g. ``z = (lam - c)^3``) may escape
        detection, and the sampling is then still correct, but the tangent is undefined
        at ``c``: the derived ``tangent_norm2`` at the samples is the authoritative check.
    """
    if not (np.isfinite(lam0) and np.isfinite(lam1)):
        raise ValueError(f"seam parameter range must be finite, got [{lam0!r}, {lam1!r}]")
    if lam0 >= lam1:
        raise ValueError(f"seam parameter range is empty: lam0 = {lam0!r} >= lam1 = {lam1!r}")
    _eval_speed(speed, np.array([lam0, lam1], dtype=float))
    span = lam1 - lam0
    pending = np.linspace(lam0, lam1, _INITIAL_PANELS + 1)
    a, b = pending[:-1], pending[1:]
    accepted: list[FloatArray] = []
    while a.size:
        mid = 0.5 * (a + b)
        whole = _gl(speed, a, b)
        halves = _gl(speed, a, mid) + _gl(speed, mid, b)
        allowed = np.maximum(tol * (b - a) / span, 64 * _EPS * np.abs(halves))
        ok = np.abs(whole - halves) <= allowed
        accepted.extend([a[ok], mid[ok]])
        a, b = np.concatenate([a[~ok], mid[~ok]]), np.concatenate([mid[~ok], b[~ok]])
        if sum(x.size for x in accepted) + a.size > max_panels:
            raise ValueError(
                "arc length did not converge: ds/dlam is not smooth enough to integrate"
            )
    edges = np.append(np.sort(np.concatenate(accepted)), lam1)
    _check_not_stopping(speed, edges, min_speed_rtol)
    cum = np.concatenate([[0.0], np.cumsum(_gl(speed, edges[:-1], edges[1:]))])
    return ArcLength(speed=speed, edges=edges, cum=cum)


def _check_not_stopping(speed: SpeedFn, edges: FloatArray, rtol: float) -> None:
    """Raise if ``speed`` at the final nodes and end points dips to ``rtol`` of its max."""
    half = 0.5 * np.diff(edges)
    nodes = (edges[:-1] + half)[:, None] + half[:, None] * _NODES
    x = np.concatenate([nodes.ravel(), edges[[0, -1]]])
    v = _eval_speed(speed, x)
    k = int(np.argmin(v))
    if v[k] <= rtol * v.max():
        raise SeamSpeedError(
            f"seam speed ds/dlam nearly vanishes at lam = {float(x[k])!r} "
            f"({v[k]:.3g} vs max {v.max():.3g}): the seam stops",
            float(x[k]),
        )


def sample_equal_arc_length(
    speed: SpeedFn, lam0: float, lam1: float, spacing: float, *, tol: float = 1e-10
) -> tuple[FloatArray, FloatArray]:
    """Seam parameters at equal arc-length spacing (constant weld speed, eq. 54).

    Parameters
    ----------
    speed
        ``ds/dlam`` (mm per unit ``lam``), vectorised over a NumPy array.
    lam0, lam1
        Parameter range, ``lam0 < lam1``.
    spacing
        Arc length between samples (mm), ``> 0``.
    tol
        Accuracy of the inversion ``|s(lam_i) - i * spacing|`` (mm); ``s`` itself is
        built to 1e-9 mm.

    Returns
    -------
    lam : numpy.ndarray, shape (N + 1,)
        ``lam_0 = lam0`` and ``s(lam_i) = i * spacing``.
    s : numpy.ndarray, shape (N + 1,)
        ``i * spacing`` exactly (mm).  The last sample is the last full spacing not
        beyond the total length, ``N = floor((L + tol) / spacing)``; the remainder
        ``L - N * spacing < spacing`` of the seam is not sampled (a last sample within
        ``tol`` of ``L`` is placed at ``lam1``).  Use :func:`arc_length` for ``L``.

    Raises
    ------
    ValueError
        ``lam0 >= lam1``, ``spacing <= 0`` (or not finite), or ``speed`` zero or not
        finite somewhere it is evaluated (the seam stops).
    """
    if not (np.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be a positive finite length, got {spacing!r}")
    return arc_length(speed, lam0, lam1).sample(spacing, tol=tol)


def project_along_normal(
    F: Callable[[FloatArray], FloatArray],
    gradF: Callable[[FloatArray], FloatArray],
    p: FloatArray,
    a: FloatArray,
    *,
    tol: float = 1e-10,
    max_iter: int = 30,
) -> tuple[FloatArray, FloatArray]:
    """Move points ``p`` along ``a`` onto ``F = 0``: Newton on ``t`` in ``F(p + t a) = 0``.

    Used for weave points (eq. 13 is the tangent-plane form ``P + x_w n_sur``, off a
    curved surface by ``O(kappa x_w^2)``): ``t <- t - F / (gradF . a)``.

    Parameters
    ----------
    F, gradF
        The surface ``F(x, y, z)`` (part frame) on points of shape ``(M, 3)`` returning
        ``(M,)``, and its gradient returning ``(M, 3)``.
    p, a
        Points and unit directions (normally ``a_sur``), shape ``(M, 3)``.
    tol
        Stop when ``|F| / |gradF| <= tol`` (a distance, mm).
    max_iter
        Iteration cap.

    Returns
    -------
    p_on, t
        The projected points ``(M, 3)`` and the distances moved along ``a`` ``(M,)``.

    Raises
    ------
    ValueError
        If ``gradF . a`` vanishes or the iteration does not converge.
    """
    p = np.asarray(p, dtype=float)
    a = np.asarray(a, dtype=float)
    t = np.zeros(p.shape[0])
    for _ in range(max_iter):
        q = p + t[:, None] * a
        f = np.asarray(F(q), dtype=float)
        g = np.asarray(gradF(q), dtype=float)
        slope = np.einsum("ij,ij->i", g, a)
        if np.any(np.abs(slope) <= _EPS * np.linalg.norm(g, axis=-1)):
            raise ValueError("cannot project onto the surface: the direction is tangent to it")
        if np.all(np.abs(f) <= tol * np.linalg.norm(g, axis=-1)):
            return q, t
        t = t - f / slope
    raise ValueError("projection onto the surface did not converge")
