"""Kernel group ``seam`` of one cell: its seam and surface, derived and emitted at run time.

Unlike the other groups (cell-independent, emitted into ``generated/`` by
``make derive``), this group depends on the user's expressions, so the runtime
(``weldgen.kernels.cell_kernels``) derives it per cell and caches the emitted files.

Kernels (part frame, mm, rad; see :mod:`..derivations.seam` for the conventions), the
same names and shapes for every form of the surface (cylindrical or Cartesian) and of
the seam:

* ``seam_speed(lam)``: ``ds/dlam`` (eq. 54 corrected), for the arc-length quadrature;
* ``seam_frame(lam)``: ``(r, alpha, z)`` (of a Cartesian seam: ``sqrt(x^2 + y^2)``,
  ``atan2(y, x)``, ``z``), the weld point (eq. 6), the sur frame
  ``[n_sur o_sur a_sur]`` (eqs. 8 generalised, 10, 11), ``ds/dlam``, the on-surface
  residual ``surf(r(lam), alpha(lam), z(lam))`` and ``|grad F|^2``, ``|dP/dlam|^2``;
* ``surface_F(p, alpha_ref)``: ``F`` and ``grad F`` at Cartesian points near the seam
  (azimuth unwrapped next to ``alpha_ref``; unused by a Cartesian surface), for projecting
  weave points (eq. 13);
* ``surface_solid(p)``: ``F`` and ``grad F`` at any Cartesian point, the azimuth
  ``atan2(y, x)``, finite on the axis where the surface is regular there, for the part as
  a solid (``weldgen.clearance.part_solid``).
"""

from __future__ import annotations

from collections.abc import Iterable
from functools import partial

import sympy as sp

from ..codegen import Arg, Kernel, KernelGroup, Output
from ..derivations import seam

__all__ = ["GROUP", "literal_constants", "seam_group"]

#: Name of the group (files ``wg_seam.{c,h,py}``, C symbols ``weldgen_seam_*``).
GROUP = "seam"


def literal_constants(expr: sp.Expr) -> sp.Expr:
    """Replace every irrational constant sub-expression by the exact rational value of
    its nearest double.

    ``pi``, ``E``, ``pi/2``, ``log(2)``, ``sqrt(2)/2`` ... would otherwise be printed as
    the C macros ``M_PI``, ``M_E``, ``M_PI_2``, ``M_LN2``, ``M_SQRT1_2``, which strict
    C99 (``-std=c99``) does not define; as rationals they print as exact double
    literals on both backends.  One bottom-up pass, memoised over shared sub-trees.
    """
    memo: dict[sp.Basic, tuple[sp.Basic, bool]] = {}

    def literal(e: sp.Basic) -> sp.Basic:
        return e if e.is_Rational else sp.Rational(float(e))

    def visit(e: sp.Basic) -> tuple[sp.Basic, bool]:
        """``(rewritten e, e is a constant)``; constants are left exact for the parent."""
        if e not in memo:
            if not e.args:
                memo[e] = (e, bool(getattr(e, "is_number", False)))
            else:
                parts = [visit(a) for a in e.args]
                if all(const for _, const in parts):
                    memo[e] = (e, bool(getattr(e, "is_number", False)))
                else:
                    args = [literal(a) if const else a for a, const in parts]
                    memo[e] = (e.func(*args), False)
        return memo[e]

    out, const = visit(sp.sympify(expr))
    return literal(out) if const else out


def _output(name: str, shape: tuple[int, ...], exprs: Iterable[sp.Expr], doc: str) -> Output:
    return Output(name, shape, tuple(literal_constants(sp.sympify(e)) for e in exprs), doc=doc)


def seam_group(
    surface: sp.Expr | str,
    c1: sp.Expr | str,
    c2: sp.Expr | str,
    c3: sp.Expr | str,
    /,
    *,
    seam_coords: str = seam.CYLINDRICAL,
) -> KernelGroup:
    """Kernel specs of one seam on one surface (see the module docstring); the arguments
    as :func:`weldgen_derive.derivations.seam.derive_seam`."""
    forms = seam.derive_seam(surface, c1, c2, c3, seam_coords=seam_coords)
    lam = Arg("lam", doc="seam parameter")
    speed = _output("speed", (), [forms.speed], "ds/dlam, mm per unit lam (eq. 54)")
    seam_kernel = partial(Kernel, derivations=(seam.derive_seam,), inputs=(lam,))
    cylindrical = seam_coords == seam.CYLINDRICAL
    element = "r'^2 + r^2 alpha'^2 + z'^2" if cylindrical else "x'^2 + y'^2 + z'^2"
    on_seam = ", ".join(f"{v.name}(lam)" for v in seam.COORDINATES[forms.surface_coords])
    seam_speed = seam_kernel(
        name="seam_speed",
        doc=f"arc-length integrand ds/dlam = sqrt({element})",
        equations="eq. 54",
        outputs=(speed,),
    )
    seam_frame = seam_kernel(
        name="seam_frame",
        doc="weld point, sur frame [n o a] and fault measures of the seam at lam",
        equations="eqs. 6, 8-11, 54",
        outputs=(
            _output("cyl", (3,), [forms.r, forms.alpha, forms.z], "(r mm, alpha rad, z mm)"),
            _output("P", (3,), forms.P, "weld point Part_P_sur, mm, part frame (eq. 6)"),
            _output(
                "R_sur",
                (3, 3),
                forms.R_part_sur,
                "Part_R_sur = [n_sur o_sur a_sur] (columns), part frame",
            ),
            speed,
            _output(
                "surf",
                (),
                [forms.surf_on_seam],
                f"surf({on_seam}); 0 on the surface",
            ),
            _output("grad_norm2", (), [forms.grad_norm2], "|grad F|^2 on the seam"),
            _output("tangent_norm2", (), [forms.tangent_norm2], "|dP/dlam|^2, mm^2"),
        ),
    )
    p = Arg("p", (3,), doc="point in the part frame, mm")
    alpha_ref = Arg("alpha_ref", doc="azimuth (rad) the point's azimuth is unwrapped next to")
    F, gradF = seam.surface_forms(forms.surface, alpha_ref.symbols()[0])
    to_p = dict(zip((seam.X, seam.Y, seam.Z), p.symbols(), strict=True))
    surface_F = Kernel(
        name="surface_F",
        doc="surface F(x, y, z) (surf < 0 inside the material) and its gradient",
        derivations=(seam.surface_forms,),
        equations="eqs. 7, 13",
        inputs=(p, alpha_ref),
        outputs=(
            _output("F", (), [F.xreplace(to_p)], "surf at p"),
            _output("gradF", (3,), [e.xreplace(to_p) for e in gradF], "dF/d(x, y, z)"),
        ),
    )
    F_solid, grad_solid = seam.surface_solid_forms(forms.surface)
    surface_solid = Kernel(
        name="surface_solid",
        doc="surface F(x, y, z) and its gradient anywhere (the part as a solid; finite on "
        "the axis r = 0 where the surface is regular there)",
        derivations=(seam.surface_solid_forms,),
        equations="eq. 7",
        inputs=(p,),
        outputs=(
            _output("F", (), [F_solid.xreplace(to_p)], "surf at p (< 0 in the material)"),
            _output("gradF", (3,), [e.xreplace(to_p) for e in grad_solid], "dF/d(x, y, z)"),
        ),
    )
    return KernelGroup(
        GROUP,
        "Seam and surface of one cell: weld point, sur frame, arc length, surface",
        (seam_speed, seam_frame, surface_F, surface_solid),
    )
