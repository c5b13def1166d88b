"""Weave (eqs. 12-13): the offset along the seam and the weave points on the surface.

Public names: :func:`weave_offset`, :func:`weave_points`, :func:`project_along_normal`.
Part frame, mm. How a weave point is put back onto the surface and its frame taken there:
docs/conventions.md, "The sur frame [n o a]".
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Final

import numpy as np

from ..errors import GeometryError, SurfaceGradientError
from ..geometry.arrays import FloatArray
from ..geometry.masks import first_where
from ..kernels import KernelLibrary

__all__ = ["project_along_normal", "weave_offset", "weave_points"]


_EPS: Final = np.finfo(float).eps
#: mm: weave points are put back onto the surface to this distance.
_PROJECTION_TOL: Final = 1e-10


def weave_offset(s: FloatArray, amplitude: float, wavelength: float) -> FloatArray:
    """Weave ``x_w = delta_w sin(2 pi s / l_w)`` (eq. 12 with ``V_p t = s``), mm.

    Parameters
    ----------
    s : (N,)
        Arc length, mm.
    amplitude, wavelength
        ``delta_w`` and ``l_w``, mm.

    Returns
    -------
    numpy.ndarray, shape (N,)
        ``x_w``, mm, along ``n_sur``.
    """
    return amplitude * np.sin(2.0 * np.pi * np.asarray(s, dtype=float) / wavelength)


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def weave_points(
    lib: KernelLibrary, lam: FloatArray, alpha: FloatArray, P: FloatArray, R: FloatArray,
    x_w: FloatArray,
) -> tuple[FloatArray, FloatArray]:  # fmt: skip
    """Weave points (eq. 13) moved onto the surface along ``a_sur``, and their sur frames.

    Parameters
    ----------
    lib
        The cell's seam kernels (kernel ``surface_F``).
    lam, alpha : (N,)
        Seam parameters and cylindrical angles of the samples, rad for ``alpha``.
    P : (N, 3)
        Nominal seam points, part frame, mm.
    R : (N, 3, 3)
        Their sur frames ``[n o a]`` in the part frame.
    x_w : (N,)
        Weave offsets along ``n_sur``, mm (:func:`weave_offset`).

    Returns
    -------
    point : (N, 3)
        The weave points on the surface, part frame, mm.
    R_weave : (N, 3, 3)
        Their sur frames in the part frame.

    Raises
    ------
    GeometryError
        A weave point cannot be projected onto the surface.
    SurfaceGradientError
        The surface has no normal at a weave point.
    """

    def surface(q: FloatArray) -> tuple[FloatArray, FloatArray]:
        value = lib.surface_F(q, alpha)  # one kernel call gives F and its gradient
        return value.F, value.gradF

    try:
        point, _, g = project_along_normal(
            surface, P + x_w[:, None] * R[..., 0], R[..., 2], tol=_PROJECTION_TOL
        )
    except ValueError as exc:
        raise GeometryError(
            f"[process] weave: a weave point cannot be put back onto the surface ({exc}); "
            "reduce weave.amplitude"
        ) from None
    g_norm = np.linalg.norm(g, axis=-1)
    if not (np.isfinite(g).all() and (g_norm > 0).all()):
        bad = ~(np.isfinite(g).all(-1) & (g_norm > 0))
        raise SurfaceGradientError(
            f"[process] weave: the surface has no normal at the weave point of lam = "
            f"{first_where(bad, lam):.9g}",
            lam=first_where(bad, lam),
        )
    a = g / g_norm[:, None]
    o = R[..., 1]
    o = _unit(o - np.einsum("ij,ij->i", o, a)[:, None] * a)
    return point, np.stack([np.cross(o, a), o, a], axis=-1)


def project_along_normal(
    surface: Callable[[FloatArray], tuple[FloatArray, FloatArray]],
    p: FloatArray,
    a: FloatArray,
    *,
    tol: float = 1e-10,
    max_iter: int = 30,
) -> tuple[FloatArray, FloatArray]:
    """Move points ``p`` along ``a`` onto ``F = 0``: Newton on ``t`` in ``F(p + t a) = 0``.

    The update is ``t <- t - F / (gradF . a)``.

    Parameters
    ----------
    surface
        The surface on points of shape ``(M, 3)`` (part frame): ``(F, gradF)``, the values
        ``F(x, y, z)`` ``(M,)`` and the gradients ``(M, 3)``, from one evaluation.
    p, a
        Points and unit directions (normally ``a_sur``), shape ``(M, 3)``.
    tol
        Stop when ``|F| / |gradF| <= tol`` (a distance, mm).
    max_iter
        Iteration cap.

    Returns
    -------
    p_on, t, g
        The projected points ``(M, 3)``, the distances moved along ``a`` ``(M,)`` and
        ``gradF`` at the projected points ``(M, 3)``.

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
        f, g = (np.asarray(v, dtype=float) for v in surface(q))
        slope = np.einsum("ij,ij->i", g, a)
        if np.any(np.abs(slope) <= _EPS * np.linalg.norm(g, axis=-1)):
            raise ValueError("cannot project onto the surface: the direction is tangent to it")
        if np.all(np.abs(f) <= tol * np.linalg.norm(g, axis=-1)):
            return q, t, g
        t = t - f / slope
    raise ValueError("projection onto the surface did not converge")
