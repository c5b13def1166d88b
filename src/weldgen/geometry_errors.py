"""Errors of the weld geometry (Step 1): the seam, its surface, and the table.

Each is a :class:`~weldgen.errors.WeldgenError` (the user's to fix: the cell
describes an impossible geometry) and names where along the seam it happens.
"""

from __future__ import annotations

from .errors import WeldgenError

__all__ = [
    "GeometryError",
    "SeamKernelError",
    "SeamOffSurfaceError",
    "SeamStopsError",
    "SurfaceGradientError",
    "TableError",
    "TableUnreachableError",
]


class GeometryError(WeldgenError):
    """The seam, surface or table of a cell cannot give a down-hand weld trajectory."""


class SeamOffSurfaceError(GeometryError):
    """The seam leaves the part surface.

    Attributes
    ----------
    lam : float
        Seam parameter of the worst point.
    distance : float
        ``|surf| / |grad surf|`` there: the (first-order) distance from the surface, mm.
    """

    def __init__(self, message: str, *, lam: float, distance: float) -> None:
        super().__init__(message)
        self.lam = lam
        self.distance = distance


class SurfaceGradientError(GeometryError):
    """The surface gradient vanishes (or is not finite) on the seam: no normal there.

    Attributes
    ----------
    lam : float
        Seam parameter of the first such point.
    """

    def __init__(self, message: str, *, lam: float) -> None:
        super().__init__(message)
        self.lam = lam


class SeamStopsError(GeometryError):
    """``|dP/dlam|`` vanishes: the seam stops, the tangent (and the weld speed) is undefined.

    Attributes
    ----------
    lam : float or None
        Seam parameter where it stops, when known.
    """

    def __init__(self, message: str, *, lam: float | None) -> None:
        super().__init__(message)
        self.lam = lam


class TableError(GeometryError):
    """The table's DH rows and fixed joints are not a two-joint down-hand positioner."""


class TableUnreachableError(GeometryError):
    """No table joint values make the surface normal vertical at some samples.

    Attributes
    ----------
    samples : tuple of int
        Indices of the samples that miss.
    miss : float
        Largest angle between the best reachable normal and world +z, rad.
    """

    def __init__(self, message: str, *, samples: tuple[int, ...], miss: float) -> None:
        super().__init__(message)
        self.samples = samples
        self.miss = miss


class SeamKernelError(GeometryError):
    """The per-cell seam kernels cannot be built from the cell's expressions, or lose a
    constant to the range of double precision.

    Raised when the derivation fails on the expressions (the surface is not a finite
    real number along the whole seam, e.g. ``sqrt(r - 150)`` on a seam ``r = 100``; a
    number overflows a double), or when the kernels give a sur frame whose axes are not
    unit vectors. The parser refuses constants above ``1e150`` in magnitude, and exact
    constants with long numerators or denominators are derived in floating point, so
    the second case is a last line of defence.

    Attributes
    ----------
    lam : float or None
        Seam parameter of the first bad sample, when known.
    """

    def __init__(self, message: str, *, lam: float | None = None) -> None:
        super().__init__(message)
        self.lam = lam
