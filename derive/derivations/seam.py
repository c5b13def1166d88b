"""Weld seam on a part surface: weld point, sur frame, arc length, weave (Section II).

Paper: Ahmad & Luo, Section II "Geometric Description of Weld Part", eqs. 6-13, and
Section V, eqs. 51-54.  All lengths are in mm, angles in rad, and every vector is
expressed in the part frame ``Part``, whose points are written in cylindrical
``(r, alpha, z)`` (``x = r cos alpha``, ``y = r sin alpha``) or Cartesian ``(x, y, z)``
coordinates.

Conventions fixed here
----------------------
* The part surface is ``surf(r, alpha, z) = 0`` or ``surf(x, y, z) = 0`` (its form
  follows from its symbols, :func:`surface_coords`) with ``surf < 0`` inside the material
  and ``surf > 0`` outside.  The unit normal ``a_sur = grad F / |grad F|`` therefore
  points OUT of the material (for the skewed pipe of eq. 51 the material is inside
  the pipe radius, so ``a_sur`` points away from the pipe axis).
* The seam is ``r(lam), alpha(lam), z(lam)`` (eq. 9, with the paper's time ``t``
  replaced by the curve parameter ``lam``; constant weld speed is obtained later by
  equal arc-length sampling, eq. 54), or ``x(lam), y(lam), z(lam)``.
* The sur frame is ``Part_R_sur = [n_sur o_sur a_sur]`` (columns): ``o_sur`` the unit
  tangent in the direction of increasing ``lam``, ``a_sur`` the outward unit normal,
  ``n_sur = o_sur x a_sur`` (eq. 11), which is to the right of the travel direction
  when the surface is seen from outside the material.  It is right-handed and
  orthonormal whenever the seam lies on the surface.
* Weave (eqs. 12-13): the weld point is displaced by ``x_w = delta_w sin(2 pi s / l_w)``
  along ``n_sur`` (``s = V_p t`` the arc length travelled).

Where the print is wrong
------------------------
* eq. 10: the printed normalisation ``b0 = {(...)^2 + ... ^{2/1/2}}^2`` is garbled; the
  tangent is ``dP/dlam`` divided by its Euclidean norm
  ``b0 = |dP/dlam| = sqrt(r'^2 + r^2 alpha'^2 + z'^2)``.
* eq. 13: the print reads ``P_weld = P_sur = [n o a][x_w, 0, 0]^t``; the weld point is
  ``P_weld = P_sur + [n o a][x_w, 0, 0]^t = P_sur + x_w n_sur``.  This is the
  tangent-plane (first-order) form: the point leaves a curved surface by
  ``O(kappa x_w^2)``; the runtime projects it back along ``a_sur`` by a scalar Newton
  iteration in ``t`` on ``F(P_weld + t a_sur) = 0`` using :func:`surface_forms`.
* eq. 54: the right-hand integrand ``sqrt(r'^2 + k^2 + 1)`` omits the factor ``r^2`` on
  ``k^2 = alpha'^2``; the length element is ``sqrt(r'^2 + r^2 alpha'^2 + z'^2)`` (which
  the middle member of eq. 54 and item 6 of Section V state correctly).  For the
  spiral of eqs. 52-53 the printed integrand gives 2013.2643 mm where the chord
  length of eq. 6 and the corrected integrand both give 2186.9501 mm (relative
  difference 2e-16; see :func:`arc_length_comparison`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp
from numpy.typing import NDArray
from scipy import integrate

__all__ = [
    "ALPHA",
    "CARTESIAN",
    "COORDINATES",
    "CYLINDRICAL",
    "DELTA_W",
    "LAM",
    "L_W",
    "R",
    "S",
    "SeamForms",
    "X",
    "Y",
    "Z",
    "arc_length_comparison",
    "arc_length_speed",
    "arc_length_speed_printed_eq54",
    "check_arc_length",
    "check_eq8_pipe",
    "check_seam_frame",
    "check_seam_normal",
    "check_seam_tangent",
    "check_surface_forms",
    "check_weave",
    "cylindrical_to_cartesian",
    "derive_seam",
    "eq8_normal",
    "max_surface_residual",
    "paper_seam",
    "surface_coords",
    "surface_forms",
    "surface_gradient_cylindrical",
    "surface_solid_forms",
    "weave_offset",
    "weave_point",
    "weld_point",
    "weld_point_derivative",
]

R = sp.Symbol("r", real=True)
ALPHA = sp.Symbol("alpha", real=True)
Z = sp.Symbol("z", real=True)
LAM = sp.Symbol("lam", real=True)
X = sp.Symbol("x", real=True)
Y = sp.Symbol("y", real=True)
DELTA_W = sp.Symbol("delta_w", real=True)
L_W = sp.Symbol("l_w", real=True)
S = sp.Symbol("s", real=True)

CYLINDRICAL = "cylindrical"
CARTESIAN = "cartesian"
#: The two coordinate forms of the surface and the seam, and their symbols.
COORDINATES: dict[str, tuple[sp.Symbol, sp.Symbol, sp.Symbol]] = {
    CYLINDRICAL: (R, ALPHA, Z),
    CARTESIAN: (X, Y, Z),
}

Vec = sp.ImmutableMatrix
FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------- inputs


def _rebind(expr: sp.Expr | str | float, allowed: tuple[sp.Symbol, ...], what: str) -> sp.Expr:
    """Return ``expr`` with its free symbols replaced, by name, by the real ``allowed`` ones.

    Raises
    ------
    ValueError
        If ``expr`` uses a symbol whose name is not among ``allowed``.
    """
    by_name = {s.name: s for s in allowed}
    e = sp.sympify(expr, locals=dict(by_name))
    unknown = sorted(s.name for s in e.free_symbols if s.name not in by_name)
    if unknown:
        raise ValueError(
            f"{what} may only use {sorted(by_name)}; found unknown symbol(s) {unknown}"
        )
    return e.xreplace({s: by_name[s.name] for s in e.free_symbols})


def paper_seam() -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr, tuple[float, float]]:
    """The paper's skewed pipe and spiral seam (eqs. 51-53).

    Returns
    -------
    surface, r, alpha, z, (lam0, lam1)
        ``surf = r - (z - 1000)^2/100^2 - 100`` in ``(r, alpha, z)``; the seam
        ``r = (lam - 1000)^2/100^2 + 100``, ``alpha = 2 pi lam / 2000``, ``z = lam`` (mm,
        rad) in ``lam``; ``lam`` in ``[0, 2000]``.
    """
    surface = R - (Z - 1000) ** 2 / 100**2 - 100
    r = (LAM - 1000) ** 2 / 100**2 + 100
    alpha = 2 * sp.pi / 2000 * LAM
    return surface, r, alpha, LAM, (0.0, 2000.0)


# ------------------------------------------------------------------------- geometry


def cylindrical_to_cartesian(v_r: sp.Expr, v_alpha: sp.Expr, v_z: sp.Expr, alpha: sp.Expr) -> Vec:
    """Cartesian components of ``v_r e_r + v_alpha e_alpha + v_z e_z`` at azimuth ``alpha``.

    ``e_r = (cos alpha, sin alpha, 0)``, ``e_alpha = (-sin alpha, cos alpha, 0)``,
    ``e_z = (0, 0, 1)`` (a right-handed orthonormal basis).  Returns a 3x1 matrix.
    """
    c, s = sp.cos(alpha), sp.sin(alpha)
    return Vec([v_r * c - v_alpha * s, v_r * s + v_alpha * c, v_z])


def weld_point(r: sp.Expr, alpha: sp.Expr, z: sp.Expr) -> Vec:
    """Weld point ``Part_P_sur = (r cos alpha, r sin alpha, z)`` (eq. 6), mm, part frame, 3x1."""
    return cylindrical_to_cartesian(r, 0, z, alpha)


def _cyl_derivative(r: sp.Expr, alpha: sp.Expr, z: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Cylindrical components ``(r', r alpha', z')`` of ``dP/dlam``."""
    return sp.diff(r, LAM), r * sp.diff(alpha, LAM), sp.diff(z, LAM)


def weld_point_derivative(r: sp.Expr, alpha: sp.Expr, z: sp.Expr) -> Vec:
    """``dP/dlam = r' e_r + r alpha' e_alpha + z' e_z`` (numerator of eq. 10), mm per unit lam.

    Derived from eq. 6 by the chain rule (``d e_r / dlam = alpha' e_alpha``).  Returns a
    3x1 matrix in ``lam``, part frame.
    """
    dr, ra, dz = _cyl_derivative(r, alpha, z)
    return cylindrical_to_cartesian(dr, ra, dz, alpha)


def arc_length_speed(r: sp.Expr, alpha: sp.Expr, z: sp.Expr) -> sp.Expr:
    """Arc-length integrand ``ds/dlam = |dP/dlam| = sqrt(r'^2 + r^2 alpha'^2 + z'^2)`` (eq. 54).

    Equals the norm ``b0`` of eq. 10.  The printed eq. 54 integrand
    ``sqrt(r'^2 + k^2 + 1)`` omits ``r^2`` on ``k^2``; see
    :func:`arc_length_speed_printed_eq54` and :func:`arc_length_comparison`.
    Units: mm per unit ``lam``.
    """
    dr, ra, dz = _cyl_derivative(r, alpha, z)
    return sp.sqrt(dr**2 + ra**2 + dz**2)


def arc_length_speed_printed_eq54(r: sp.Expr, alpha: sp.Expr, z: sp.Expr) -> sp.Expr:
    """Eq. 54's integrand as PRINTED, ``sqrt(r'^2 + alpha'^2 + z'^2)`` (wrong; for evidence)."""
    return sp.sqrt(sp.diff(r, LAM) ** 2 + sp.diff(alpha, LAM) ** 2 + sp.diff(z, LAM) ** 2)


def _surface(surface: sp.Expr | str) -> tuple[sp.Expr, str]:
    """The surface rebound to the real symbols, and its form (:func:`surface_coords`)."""
    surf = _rebind(surface, (R, ALPHA, X, Y, Z), "surface")
    used = surf.free_symbols
    cylindrical, cartesian = used & {R, ALPHA}, used & {X, Y}
    if cylindrical and cartesian:
        names = sorted(v.name for v in cylindrical | cartesian)
        raise ValueError(
            f"the surface mixes cylindrical and Cartesian variables ({', '.join(names)}); "
            "write it in r, alpha, z or in x, y, z"
        )
    return surf, CYLINDRICAL if cylindrical else CARTESIAN


def surface_coords(surface: sp.Expr | str) -> str:
    """The form of ``surface``: :data:`CARTESIAN` if it uses ``x`` or ``y``,
    :data:`CYLINDRICAL` if it uses ``r`` or ``alpha``, :data:`CARTESIAN` if only ``z``.

    Raises
    ------
    ValueError
        ``surface`` mixes ``r``/``alpha`` with ``x``/``y``, or uses another symbol.
    """
    return _surface(surface)[1]


def _cart_partials(surface: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Cartesian gradient components ``(F_x, F_y, F_z)`` of ``surf(x, y, z)``."""
    return sp.diff(surface, X), sp.diff(surface, Y), sp.diff(surface, Z)


def _cyl_partials(surface: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Cylindrical gradient components ``(F_r, F_alpha / r, F_z)`` in ``(r, alpha, z)``."""
    return sp.diff(surface, R), sp.diff(surface, ALPHA) / R, sp.diff(surface, Z)


def surface_gradient_cylindrical(surface: sp.Expr | str) -> Vec:
    """Cartesian gradient of ``surf`` written in ``(r, alpha, z)``, 3x1, part frame.

    ``grad F = F_r e_r + (1/r) F_alpha e_alpha + F_z e_z`` with the partials of
    ``surf(r, alpha, z)``; valid for any surface away from the axis ``r = 0``.  Per mm
    of ``surf`` units.
    """
    surf = _rebind(surface, (R, ALPHA, Z), "surface")
    return cylindrical_to_cartesian(*_cyl_partials(surf), ALPHA)


def surface_forms(surface: sp.Expr | str, alpha_ref: sp.Expr | None = None) -> tuple[sp.Expr, Vec]:
    """The surface in Cartesian form and its gradient, for projecting weave points.

    Parameters
    ----------
    surface
        ``surf(r, alpha, z)`` or ``surf(x, y, z)`` (``surf < 0`` in the material). A
        Cartesian surface is returned as it is, with its plain gradient (``alpha_ref``
        unused); the rest of this page is about the cylindrical form.
    alpha_ref
        Optional reference azimuth (rad), e.g. a symbol fed with the seam's own
        ``alpha(lam)``: the azimuth of a point is then taken as
        ``alpha_ref + atan2(y cos alpha_ref - x sin alpha_ref, x cos alpha_ref + y sin alpha_ref)``,
        i.e. unwrapped to within ``pi`` of ``alpha_ref``, which makes ``F`` correct for
        surfaces that are not ``2 pi``-periodic in ``alpha`` (near the seam).  Default:
        ``atan2(y, x)``.

    Returns
    -------
    F : sympy.Expr
        ``F(x, y, z) = surf(sqrt(x^2 + y^2), atan2(y, x), z)`` in the part frame (mm).
    gradF : sympy.ImmutableMatrix, 3x1
        ``dF/d(x, y, z)``, i.e. the cylindrical gradient of
        :func:`surface_gradient_cylindrical` rotated to Cartesian with
        ``cos alpha = x/rho``, ``sin alpha = y/rho``, ``rho = sqrt(x^2 + y^2)``.

    Notes
    -----
    Without ``alpha_ref``, ``atan2`` returns ``alpha`` in ``(-pi, pi]``: ``F`` is the
    surface only if ``surf`` is ``2 pi``-periodic in ``alpha`` (true for every closed
    part; a surface such as a helicoid ``z - alpha`` needs the seam's own ``alpha``,
    hence ``alpha_ref``).  Singular on ``rho = 0``.
    """
    surf, coords = _surface(surface)
    if coords == CARTESIAN:
        return surf, Vec(_cart_partials(surf))
    rho = sp.sqrt(X**2 + Y**2)
    if alpha_ref is None:
        azimuth = sp.atan2(Y, X)
    else:
        c, s = sp.cos(alpha_ref), sp.sin(alpha_ref)
        azimuth = alpha_ref + sp.atan2(Y * c - X * s, X * c + Y * s)
    cart = {R: rho, ALPHA: azimuth}
    g_r, g_a, g_z = (e.xreplace(cart) for e in _cyl_partials(surf))
    grad = Vec([(g_r * X - g_a * Y) / rho, (g_r * Y + g_a * X) / rho, g_z])
    return surf.xreplace(cart), grad


def surface_solid_forms(surface: sp.Expr | str) -> tuple[sp.Expr, Vec]:
    """The surface and its gradient at any Cartesian point, for the part as a solid.

    Parameters
    ----------
    surface
        ``surf(r, alpha, z)`` or ``surf(x, y, z)`` (``surf < 0`` in the material).

    Returns
    -------
    F : sympy.Expr
        ``surf`` at ``(x, y, z)`` (part frame, mm): a Cartesian surface as it is; a
        cylindrical one at ``r = rho = sqrt(x^2 + y^2)``, ``alpha = atan2(y, x)`` (in
        ``(-pi, pi]``: the solid of a surface that is not ``2 pi``-periodic in ``alpha``
        is cut at ``alpha = pi``).
    gradF : sympy.ImmutableMatrix, 3x1
        ``dF/d(x, y, z)``: ``F_r e_r + (F_alpha / r) e_alpha + F_z e_z`` with
        ``e_r = (cos alpha, sin alpha, 0)``.

    Notes
    -----
    Unlike :func:`surface_forms`, no ``x/rho``: the azimuth is kept unevaluated (SymPy
    would turn ``cos(atan2(y, x))`` into ``x/sqrt(x^2 + y^2)``, 0/0 on the axis), so
    ``cos alpha`` and ``sin alpha`` are ``(1, 0)`` on the axis ``rho = 0``, where
    ``atan2(0, 0) = 0``: a surface that is regular on the axis (a plane
    ``r*cos(alpha) - 100``) has a finite value and gradient there. A surface with a ``1/r``
    in ``F_alpha / r`` (the tip of a cone) is still infinite on the axis; a pipe ``r - 100``
    gets the gradient ``(1, 0, 0)`` there.
    """
    surf, coords = _surface(surface)
    if coords == CARTESIAN:
        return surf, Vec(_cart_partials(surf))
    rho = sp.sqrt(X**2 + Y**2)
    azimuth = sp.UnevaluatedExpr(sp.atan2(Y, X))
    c, s = sp.cos(azimuth), sp.sin(azimuth)
    cart = {R: rho, ALPHA: azimuth}
    g_r, g_a, g_z = (e.xreplace(cart) for e in _cyl_partials(surf))
    return surf.xreplace(cart), Vec([g_r * c - g_a * s, g_r * s + g_a * c, g_z])


def eq8_normal(z_of_r_alpha: sp.Expr) -> Vec:
    """Eq. 8 as printed, for a surface given as ``z = z(r, alpha)`` (3x1 in ``r, alpha``).

    ``a = [z_r r cos alpha - z_alpha sin alpha, z_r r sin alpha + z_alpha cos alpha, -r] / a0``.

    Relation to :class:`SeamForms` ``a_sur``: eq. 8 is ``r grad(z(r, alpha) - z)``
    normalised (``r > 0`` does not change the direction), i.e. it is our ``a_sur`` for
    ``surf = z(r, alpha) - z``: it points out of a material lying ABOVE the graph
    ``z > z(r, alpha)``.  For a part whose material is below its top face, our outward
    ``a_sur`` is ``-eq. 8``.  The formula itself is correct; only the orientation is a
    convention the paper leaves implicit.  Checked for both branches of the pipe by
    :func:`check_eq8_pipe`.
    """
    zf = _rebind(z_of_r_alpha, (R, ALPHA), "z(r, alpha)")
    z_r, z_a = sp.diff(zf, R), sp.diff(zf, ALPHA)
    c, s = sp.cos(ALPHA), sp.sin(ALPHA)
    v = Vec([z_r * R * c - z_a * s, z_r * R * s + z_a * c, -R])
    a0 = sp.sqrt(sum(e**2 for e in v))
    return Vec(v / a0)


# ---------------------------------------------------------------------------- seam


@dataclass(frozen=True)
class SeamForms:
    """Closed forms of one seam on one surface, all in ``lam`` (part frame, mm).

    Attributes
    ----------
    surface
        The surface, rebound to the module's real symbols.
    r, alpha, z
        The seam's cylindrical coordinates: the inputs of a cylindrical seam; for a
        Cartesian seam ``sqrt(x^2 + y^2)``, ``atan2(y, x)``, ``z``.
    P : 3x1
        Weld point (eq. 6).
    dP : 3x1
        ``dP/dlam`` (numerator of eq. 10).
    speed
        ``ds/dlam = |dP/dlam|`` (eq. 54 corrected; ``b0`` of eq. 10).
    grad : 3x1
        Unnormalised outward surface gradient at the seam point.
    a_sur, o_sur, n_sur : 3x1
        Outward unit normal, unit tangent (eq. 10), ``o x a`` (eq. 11).
    grad_norm2
        ``|grad F|^2`` on the seam (``F_r^2 + F_alpha^2/r^2 + F_z^2`` for a cylindrical
        surface); zero means the surface has no normal there (a fault).
    tangent_norm2
        ``|dP/dlam|^2`` (``r'^2 + r^2 alpha'^2 + z'^2`` for a cylindrical seam); zero
        means the seam stops (a fault).
    surf_on_seam
        ``surf`` at the seam point, simplified; identically 0 when the seam lies on the
        surface, otherwise the runtime evaluates it (see :func:`max_surface_residual`)
        to report "seam leaves the surface".
    normal_tangent_dot
        ``a_sur . o_sur`` (0 on the surface: ``d surf/dlam = grad . dP``).
    seam_coords, surface_coords
        :data:`CYLINDRICAL` or :data:`CARTESIAN`: the forms the seam and the surface were
        given in.
    seam
        The seam as given, ``(r, alpha, z)`` or ``(x, y, z)`` in ``lam``.
    """

    surface: sp.Expr
    r: sp.Expr
    alpha: sp.Expr
    z: sp.Expr
    P: Vec
    dP: Vec
    speed: sp.Expr
    grad: Vec
    a_sur: Vec
    o_sur: Vec
    n_sur: Vec
    grad_norm2: sp.Expr
    tangent_norm2: sp.Expr
    surf_on_seam: sp.Expr
    normal_tangent_dot: sp.Expr
    seam_coords: str
    surface_coords: str
    seam: tuple[sp.Expr, sp.Expr, sp.Expr]

    @property
    def R_part_sur(self) -> Vec:
        """``Part_R_sur = [n_sur o_sur a_sur]`` (3x3, columns)."""
        return Vec(sp.Matrix.hstack(self.n_sur, self.o_sur, self.a_sur))


def _simplify_residual(expr: sp.Expr) -> sp.Expr:
    """Cheap-first simplification of the on-surface residual."""
    cheap = sp.cancel(sp.expand(expr))
    return cheap if cheap == 0 else sp.simplify(expr)


def _cross(u: tuple[sp.Expr, ...], v: tuple[sp.Expr, ...]) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _seam_gradient(
    surf: sp.Expr, surface_coords: str, seam_coords: str, cyl: tuple[sp.Expr, ...], P: Vec
) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """``grad F`` at the seam point in the seam's basis: ``(e_r, e_alpha, e_z)`` at the
    seam's azimuth for a cylindrical seam, ``(e_x, e_y, e_z)`` for a Cartesian one."""
    if surface_coords == CYLINDRICAL and seam_coords == CYLINDRICAL:
        on_seam = dict(zip((R, ALPHA, Z), cyl, strict=True))
        return tuple(e.xreplace(on_seam) for e in _cyl_partials(surf))
    at_P = dict(zip((X, Y, Z), P, strict=True))
    if surface_coords == CYLINDRICAL:  # a Cartesian seam: r = hypot(x, y), alpha = atan2(y, x)
        return tuple(e.xreplace(at_P) for e in surface_forms(surf)[1])
    g = tuple(e.xreplace(at_P) for e in _cart_partials(surf))
    if seam_coords == CARTESIAN:
        return g
    c, s = sp.cos(cyl[1]), sp.sin(cyl[1])
    return g[0] * c + g[1] * s, g[1] * c - g[0] * s, g[2]


def derive_seam(
    surface: sp.Expr | str,
    c1: sp.Expr | str,
    c2: sp.Expr | str,
    c3: sp.Expr | str,
    /,
    *,
    seam_coords: str = CYLINDRICAL,
) -> SeamForms:
    """Derive the weld point, sur frame and arc-length speed of a seam (eqs. 6-11, 54).

    Parameters
    ----------
    surface
        ``surf(r, alpha, z)`` or ``surf(x, y, z)`` (:func:`surface_coords`);
        ``surf < 0`` inside the material.
    c1, c2, c3
        The seam (eq. 9), expressions in ``lam``: ``r, alpha, z`` (mm, rad, mm) when
        ``seam_coords`` is :data:`CYLINDRICAL`, ``x, y, z`` (mm) when it is
        :data:`CARTESIAN`.
    seam_coords
        The seam's form.

    Returns
    -------
    SeamForms
        Every field an expression (or 3x1 matrix) in ``lam`` only.

    Raises
    ------
    ValueError
        An unknown symbol or ``seam_coords``, or a surface that mixes the two forms.

    Notes
    -----
    All vectors are formed in the seam's basis and rotated to Cartesian once, which
    keeps them compact for CSE. For a cylindrical seam that is ``(e_r, e_alpha, e_z)`` at
    the seam's azimuth: ``dP = (r', r alpha', z')``, ``grad = (F_r, F_alpha/r, F_z)``
    (or a Cartesian surface's gradient turned into it); for a Cartesian seam the
    identity. ``n_sur = (dP x grad) / (|dP| |grad|)`` (both bases are right-handed, so
    the cross product may be taken in them).  A cylindrical seam or surface must avoid
    the axis ``r = 0``; a Cartesian seam on a Cartesian surface may cross it.
    """
    if seam_coords not in COORDINATES:
        raise ValueError(f"seam_coords must be one of {sorted(COORDINATES)}, got {seam_coords!r}")
    surf, surf_coords = _surface(surface)
    names = [v.name for v in COORDINATES[seam_coords]]
    given = tuple(_rebind(e, (LAM,), name) for e, name in zip((c1, c2, c3), names, strict=True))
    if seam_coords == CYLINDRICAL:
        cyl = given
        P = weld_point(*cyl)
        d_seam = _cyl_derivative(*cyl)

        def cart(v: tuple[sp.Expr, ...], scale: sp.Expr = sp.S.One) -> Vec:
            return cylindrical_to_cartesian(v[0] * scale, v[1] * scale, v[2] * scale, cyl[1])

    else:
        x, y, zl = given
        cyl = (sp.sqrt(x**2 + y**2), sp.atan2(y, x), zl)
        P = Vec(given)
        d_seam = tuple(sp.diff(e, LAM) for e in given)

        def cart(v: tuple[sp.Expr, ...], scale: sp.Expr = sp.S.One) -> Vec:
            return Vec([e * scale for e in v])

    g_seam = _seam_gradient(surf, surf_coords, seam_coords, cyl, P)
    tangent_norm2 = sum(e**2 for e in d_seam)
    grad_norm2 = sum(e**2 for e in g_seam)
    speed = sp.sqrt(tangent_norm2)
    grad_norm = sp.sqrt(grad_norm2)
    n_seam = _cross(d_seam, g_seam)
    if surf_coords == CYLINDRICAL:
        on_seam = dict(zip((R, ALPHA, Z), cyl, strict=True))
    else:
        on_seam = dict(zip((X, Y, Z), P, strict=True))

    return SeamForms(
        surface=surf,
        r=cyl[0],
        alpha=cyl[1],
        z=cyl[2],
        P=P,
        dP=cart(d_seam),
        speed=speed,
        grad=cart(g_seam),
        a_sur=cart(g_seam, 1 / grad_norm),
        o_sur=cart(d_seam, 1 / speed),
        n_sur=cart(n_seam, 1 / (speed * grad_norm)),
        grad_norm2=grad_norm2,
        tangent_norm2=tangent_norm2,
        surf_on_seam=_simplify_residual(surf.xreplace(on_seam)),
        normal_tangent_dot=sum(d * g for d, g in zip(d_seam, g_seam, strict=True))
        / (speed * grad_norm),
        seam_coords=seam_coords,
        surface_coords=surf_coords,
        seam=given,
    )


def weave_offset(delta_w: sp.Expr = DELTA_W, l_w: sp.Expr = L_W, s: sp.Expr = S) -> sp.Expr:
    """Sideways weave offset ``x_w = delta_w sin(2 pi s / l_w)`` (eq. 12, ``s = V_p t``), mm."""
    return delta_w * sp.sin(2 * sp.pi * s / l_w)


def weave_point(
    forms: SeamForms, delta_w: sp.Expr = DELTA_W, l_w: sp.Expr = L_W, s: sp.Expr = S
) -> Vec:
    """Weaved weld point ``P + x_w n_sur`` (eq. 13 corrected), 3x1 in ``lam, s, delta_w, l_w``.

    This is the first-order (tangent-plane) form; it lies off a curved surface by
    ``O(kappa x_w^2)``.  Project it back with a scalar Newton iteration in ``t`` on
    ``F(P_w + t a_sur) = 0`` (``t <- t - F / (grad F . a_sur)``, from ``t = 0``) using
    :func:`surface_forms`; ``weldgen.planning.weave.project_along_normal`` does this at
    run time.
    """
    return Vec(forms.P + weave_offset(delta_w, l_w, s) * forms.n_sur)


# -------------------------------------------------------------------- numeric checks


def _vec_fn(exprs: list[sp.Expr], args: tuple[sp.Symbol, ...]) -> Callable[..., FloatArray]:
    """Vectorised evaluator of ``exprs`` -> array of shape ``(N, len(exprs))``."""
    f = sp.lambdify(args, exprs, modules="numpy")

    def call(*vals: FloatArray) -> FloatArray:
        shape = np.broadcast(*vals).shape
        return np.stack([np.broadcast_to(np.asarray(v, float), shape) for v in f(*vals)], -1)

    return call


def _fd(f: Callable[[FloatArray], FloatArray], x: FloatArray, h: float) -> FloatArray:
    """Fourth-order central difference of ``f`` at ``x`` (error ``O(h^4)``)."""
    return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h)


def _seam_numeric(forms: SeamForms) -> Callable[[FloatArray], FloatArray]:
    """Independent numeric seam point: the seam as given, eq. 6 in NumPy for r, alpha, z."""
    if forms.seam_coords == CARTESIAN:
        return _vec_fn(list(forms.seam), (LAM,))
    cyl = _vec_fn(list(forms.seam), (LAM,))

    def point(lam: FloatArray) -> FloatArray:
        c = cyl(lam)
        return np.stack(
            [c[..., 0] * np.cos(c[..., 1]), c[..., 0] * np.sin(c[..., 1]), c[..., 2]], -1
        )

    return point


def _surface_numeric(surface: sp.Expr) -> Callable[[FloatArray, FloatArray], FloatArray]:
    """``surf`` at Cartesian points; for a cylindrical surface ``alpha`` unwrapped next to
    a reference azimuth (unused for a Cartesian one)."""
    if surface_coords(surface) == CARTESIAN:
        g = sp.lambdify((X, Y, Z), surface, modules="numpy")

        def plain(p: FloatArray, alpha_ref: FloatArray) -> FloatArray:
            out = g(p[..., 0], p[..., 1], p[..., 2])
            return np.broadcast_to(np.asarray(out, float), p.shape[:-1])

        return plain
    f = sp.lambdify((R, ALPHA, Z), surface, modules="numpy")

    def value(p: FloatArray, alpha_ref: FloatArray) -> FloatArray:
        a = np.arctan2(p[..., 1], p[..., 0])
        a = alpha_ref + np.angle(np.exp(1j * (a - alpha_ref)))
        out = f(np.hypot(p[..., 0], p[..., 1]), a, p[..., 2])
        return np.broadcast_to(np.asarray(out, float), a.shape)

    return value


def _fd_gradient(
    value: Callable[[FloatArray, FloatArray], FloatArray],
    p: FloatArray,
    alpha_ref: FloatArray,
    h: FloatArray,
) -> FloatArray:
    """Fourth-order central-difference gradient of ``value`` at points ``p`` (N, 3), steps ``h``."""
    cols = []
    for e in np.eye(3):
        step = h[:, None] * e
        cols.append(
            (
                -value(p + 2 * step, alpha_ref)
                + 8 * value(p + step, alpha_ref)
                - 8 * value(p - step, alpha_ref)
                + value(p - 2 * step, alpha_ref)
            )
            / (12 * h)
        )
    return np.stack(cols, -1)


def _random_lam(lam0: float, lam1: float, margin: float, n: int, seed: int) -> FloatArray:
    rng = np.random.default_rng(seed)
    return rng.uniform(lam0 + margin, lam1 - margin, n)


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def check_seam_tangent(
    forms: SeamForms, lam0: float, lam1: float, *, seed: int = 0, n: int = 1000
) -> float:
    """Max relative residual of ``dP``, ``speed`` and ``o_sur`` against finite differences.

    The reference is a fourth-order central difference (step ``1e-4 (lam1 - lam0)``)
    of the seam point evaluated numerically from the seam as given; expect <= 1e-8 (FD truncation
    and round-off), typically ~1e-12.
    """
    h = 1e-4 * (lam1 - lam0)
    lam = _random_lam(lam0, lam1, 2 * h, n, seed)
    dp_fd = _fd(_seam_numeric(forms), lam, h)
    sym = _vec_fn([*forms.dP, forms.speed, *forms.o_sur], (LAM,))(lam)
    scale = np.linalg.norm(dp_fd, axis=-1)
    res_dp = np.linalg.norm(sym[:, :3] - dp_fd, axis=-1) / scale
    res_speed = np.abs(sym[:, 3] - scale) / scale
    res_o = np.linalg.norm(sym[:, 4:] - _unit(dp_fd), axis=-1)
    return float(max(res_dp.max(), res_speed.max(), res_o.max()))


def check_seam_normal(
    forms: SeamForms, lam0: float, lam1: float, *, seed: int = 0, n: int = 1000
) -> float:
    """Max ``|a_sur - a_fd|`` where ``a_fd`` is the normalised FD gradient of ``surf``.

    ``surf`` is evaluated numerically at Cartesian points around the seam point (for a
    cylindrical surface with ``rho = hypot(x, y)`` and ``alpha = atan2(y, x)`` unwrapped
    next to the seam's azimuth), so the reference shares no algebra with the derivation; it points
    towards increasing ``surf``, i.e. out of the material.  Also compares
    ``|grad F|`` with ``sqrt(grad_norm2)`` (relative).  FD tolerance 1e-8.
    """
    lam = _random_lam(lam0, lam1, 0.0, n, seed)
    p = _seam_numeric(forms)(lam)
    alpha_ref = _vec_fn([forms.alpha], (LAM,))(lam)[:, 0]
    h = 1e-4 * np.maximum(np.linalg.norm(p, axis=-1), 1.0)
    g_fd = _fd_gradient(_surface_numeric(forms.surface), p, alpha_ref, h)
    sym = _vec_fn([*forms.a_sur, forms.grad_norm2], (LAM,))(lam)
    g_norm = np.linalg.norm(g_fd, axis=-1)
    res_a = np.linalg.norm(sym[:, :3] - g_fd / g_norm[:, None], axis=-1)
    res_norm = np.abs(np.sqrt(sym[:, 3]) - g_norm) / g_norm
    return float(max(res_a.max(), res_norm.max()))


def check_seam_frame(
    forms: SeamForms, lam0: float, lam1: float, *, seed: int = 0, n: int = 1000
) -> float:
    """Max deviation of ``[n o a]`` from a proper rotation: ``|R^T R - I|``, ``|det R - 1|``.

    Also includes ``|n - o_fd x a_fd|`` with the FD tangent and FD normal (independent
    of the symbolic cross product).  Valid when the seam lies on the surface.
    """
    lam = _random_lam(lam0, lam1, 0.0, n, seed)
    Rm = _vec_fn(list(forms.R_part_sur), (LAM,))(lam).reshape(-1, 3, 3)
    orth = np.abs(np.einsum("nki,nkj->nij", Rm, Rm) - np.eye(3)).max()
    det = np.abs(np.linalg.det(Rm) - 1.0).max()
    h = 1e-4 * (lam1 - lam0)
    o_fd = _unit(_fd(_seam_numeric(forms), lam, h))
    p = _seam_numeric(forms)(lam)
    alpha_ref = _vec_fn([forms.alpha], (LAM,))(lam)[:, 0]
    hp = 1e-4 * np.maximum(np.linalg.norm(p, axis=-1), 1.0)
    a_fd = _unit(_fd_gradient(_surface_numeric(forms.surface), p, alpha_ref, hp))
    res_n = np.linalg.norm(Rm[:, :, 0] - np.cross(o_fd, a_fd), axis=-1).max()
    return float(max(orth, det, res_n))


def check_surface_forms(
    surface: sp.Expr | str,
    center: FloatArray,
    half_width: float,
    *,
    seed: int = 0,
    n: int = 1000,
) -> float:
    """Max residual of :func:`surface_forms` at random points of a box (relative).

    ``F`` is compared with ``surf`` evaluated numerically (``hypot``, ``arctan2`` for a
    cylindrical surface) and
    ``gradF`` with a fourth-order FD of that numeric ``surf``; residuals are relative to
    ``|gradF| * |p|`` and ``|gradF|``.  FD tolerance 1e-8.
    """
    surf, _ = _surface(surface)
    F, gradF = surface_forms(surf)
    rng = np.random.default_rng(seed)
    p = np.asarray(center, float) + rng.uniform(-half_width, half_width, (n, 3))
    sym = _vec_fn([F, *gradF], (X, Y, Z))(p[:, 0], p[:, 1], p[:, 2])
    value = _surface_numeric(surf)
    alpha_ref = np.arctan2(p[:, 1], p[:, 0])
    g_fd = _fd_gradient(value, p, alpha_ref, 1e-4 * np.maximum(np.linalg.norm(p, axis=-1), 1.0))
    g_norm = np.linalg.norm(g_fd, axis=-1)
    res_f = np.abs(sym[:, 0] - value(p, alpha_ref)) / (g_norm * np.linalg.norm(p, axis=-1))
    res_g = np.linalg.norm(sym[:, 1:] - g_fd, axis=-1) / g_norm
    return float(max(res_f.max(), res_g.max()))


def _polyline_length(point: Callable[[FloatArray], FloatArray], lam0: float, lam1: float) -> float:
    """Length of the seam from chords, Richardson-extrapolated (error O(N^-4))."""

    def chords(m: int) -> float:
        p = point(np.linspace(lam0, lam1, m + 1))
        return float(np.linalg.norm(np.diff(p, axis=0), axis=-1).sum())

    m = 200_000
    return (4.0 * chords(2 * m) - chords(m)) / 3.0


def _derived_length(forms: SeamForms, lam0: float, lam1: float) -> float:
    """``quad`` of the derived ``speed`` over ``[lam0, lam1]``, mm."""
    speed = sp.lambdify(LAM, forms.speed, modules="numpy")
    return integrate.quad(speed, lam0, lam1, **_QUAD)[0]


_QUAD: dict[str, float] = {"epsabs": 1e-11, "epsrel": 1e-13, "limit": 500}


def arc_length_comparison(forms: SeamForms, lam0: float, lam1: float) -> dict[str, float]:
    """Seam length three ways (mm): chords of eq. 6, derived integrand, printed eq. 54.

    The printed integrand is in the seam's cylindrical coordinates (for a Cartesian seam
    ``sqrt(x^2 + y^2)`` and ``atan2(y, x)``, which must then avoid the axis).

    Returns
    -------
    dict
        ``polyline`` (Richardson-extrapolated chord length of the numeric eq. 6),
        ``derived`` (``quad`` of ``sqrt(r'^2 + r^2 alpha'^2 + z'^2)``), ``printed_eq54``
        (``quad`` of ``sqrt(r'^2 + alpha'^2 + z'^2)``).
    """
    printed = sp.lambdify(
        LAM, arc_length_speed_printed_eq54(forms.r, forms.alpha, forms.z), modules="numpy"
    )
    return {
        "polyline": _polyline_length(_seam_numeric(forms), lam0, lam1),
        "derived": _derived_length(forms, lam0, lam1),
        "printed_eq54": integrate.quad(printed, lam0, lam1, **_QUAD)[0],
    }


def check_arc_length(forms: SeamForms, lam0: float, lam1: float) -> float:
    """Relative difference between the integral of ``speed`` and the chord length of eq. 6.

    The chord length is Richardson-extrapolated from 2e5 and 4e5 chords; expect
    <= 1e-10.  (The pointwise ``speed`` is checked at 1000 random points by
    :func:`check_seam_tangent`.)
    """
    polyline = _polyline_length(_seam_numeric(forms), lam0, lam1)
    return abs(_derived_length(forms, lam0, lam1) - polyline) / polyline


def check_weave(
    forms: SeamForms,
    lam0: float,
    lam1: float,
    *,
    delta_w: float = 3.0,
    l_w: float = 10.0,
    seed: int = 0,
    n: int = 1000,
) -> float:
    """Max residual (mm) of :func:`weave_point` against ``P + x_w (o_fd x a_fd)``.

    ``s`` is random in ``[0, 10 l_w]``; the reference uses the numeric eq. 6, the FD
    tangent and FD normal.  FD tolerance ``1e-8 * delta_w``.
    """
    lam = _random_lam(lam0, lam1, 0.0, n, seed)
    s = np.random.default_rng(seed + 1).uniform(0.0, 10.0 * l_w, n)
    sym = _vec_fn(list(weave_point(forms)), (LAM, S, DELTA_W, L_W))(lam, s, delta_w, l_w)
    point = _seam_numeric(forms)
    p = point(lam)
    o_fd = _unit(_fd(point, lam, 1e-4 * (lam1 - lam0)))
    alpha_ref = _vec_fn([forms.alpha], (LAM,))(lam)[:, 0]
    hp = 1e-4 * np.maximum(np.linalg.norm(p, axis=-1), 1.0)
    a_fd = _unit(_fd_gradient(_surface_numeric(forms.surface), p, alpha_ref, hp))
    ref = p + (delta_w * np.sin(2 * np.pi * s / l_w))[:, None] * np.cross(o_fd, a_fd)
    return float(np.linalg.norm(sym - ref, axis=-1).max())


def max_surface_residual(
    forms: SeamForms, lam0: float, lam1: float, n: int = 4001, *, as_distance: bool = True
) -> float:
    """Max of ``|surf|`` at the seam point on ``n`` uniform ``lam``.

    With ``as_distance`` (default) each value is divided by ``|grad F|``, which turns it
    into a first-order distance from the surface (mm) for the "seam leaves the
    surface" error; otherwise the raw ``|surf|`` (units of ``surf``) is returned.
    """
    lam = np.linspace(lam0, lam1, n)
    v = _vec_fn([forms.surf_on_seam, forms.grad_norm2], (LAM,))(lam)
    scale = np.sqrt(v[:, 1]) if as_distance else 1.0
    return float(np.max(np.abs(v[:, 0]) / scale))


def check_eq8_pipe(*, seed: int = 0, n: int = 1000) -> float:
    """Max ``|eq8 - sign * a_sur|`` on the paper's seam, both branches of the pipe.

    The skewed pipe (eq. 51) as a graph ``z = 1000 +- 100 sqrt(r - 100)``: on the upper
    branch (``z > 1000``) the material ``surf < 0`` is ``z > z(r)``, so eq. 8 equals
    ``+a_sur``; on the lower branch it equals ``-a_sur``.  Points with
    ``|lam - 1000| < 20`` are skipped (``z_r`` is infinite at ``r = 100``).
    """
    surface, r, alpha, z, (lam0, lam1) = paper_seam()
    forms = derive_seam(surface, r, alpha, z)
    rng = np.random.default_rng(seed)
    lam = rng.uniform(lam0, lam1, 4 * n)
    lam = lam[np.abs(lam - 1000.0) >= 20.0][:n]
    a_sur = _vec_fn(list(forms.a_sur), (LAM,))(lam)
    cyl = _vec_fn([forms.r, forms.alpha], (LAM,))(lam)
    worst = 0.0
    for sign, mask in ((1.0, lam > 1000.0), (-1.0, lam < 1000.0)):
        eq8 = _vec_fn(list(eq8_normal(1000 + sign * 100 * sp.sqrt(R - 100))), (R, ALPHA))
        e = eq8(cyl[mask, 0], cyl[mask, 1])
        worst = max(worst, float(np.linalg.norm(e - sign * a_sur[mask], axis=-1).max()))
    return worst
