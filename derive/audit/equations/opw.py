"""Audit rows of the generalised arm (the OPW class, docs/opw.md; not in the paper).

The WV15 reduction (:func:`weldgen_derive.derivations.opw_wv15.wv15_reduction_residuals`,
each residual its own row: the WV15's forms come out as the special case of the OPW
ones) and the emitted OPW kernels (:mod:`weldgen_derive.groups.opw`: FK, IK and measures,
judged by the group's own numeric check on the emitted NumPy text, with their op counts).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from ...codegen import emit_group
from ...derivations import opw, opw_wv15
from ...derivations.verify import load_module
from ...groups import opw as opw_group
from ..evidence import Evidence, Row
from ..ops import fmt_ops
from ._common import latex_eq

__all__ = ["opw_rows"]

_TOPIC = "OPW class"
_NOT_REDUCED = "SymPy does not reduce it to 0 (judged by the numeric rows)"


@cache
def _emitted() -> tuple[dict[str, dict], dict[str, float]]:
    """The opw group's manifest entries by kernel and its check's residuals."""
    emitted = emit_group(opw_group.group())
    mod = load_module("wg_opw", emitted.files["wg_opw.py"])
    kernels = {k["name"]: k for k in emitted.manifest["kernels"]}
    return kernels, opw_group.check(mod)


def _ops(k: dict) -> str:
    text = f"{fmt_ops(k['ops'])} per sample"
    if "ops_per_call" in k:
        text += f", {fmt_ops(k['ops_per_call'])} once per call (shared inputs)"
    return text


def _reduction_rows() -> list[Row]:
    res = opw_wv15.wv15_reduction_residuals()
    n = int(res.pop("branches compared (numeric)"))
    rows = []
    for k, (name, value) in enumerate(res.items(), start=1):
        if name.endswith("(numeric)"):
            ev = Evidence.max_of(
                value, n, "rad, wrapped",
                "reachable branches of seeded random poses and random d1, a2, d4, against the "
                "WV15's IK through its joint map",
            )  # fmt: skip
        elif value == 0.0:
            ev = Evidence(0.0, 0, text="0 (symbolic identity)")
        else:
            ev = Evidence.differs(_NOT_REDUCED)
        rows.append(
            Row(
                f"OPW-R{k:02d}",
                f"{_TOPIC}: the WV15 as the special case, {name}",
                "",
                "",
                "agrees",
                "The OPW form with a1 = a2 = b = c4 = 0, c1 = d1, c2 = a2, c3 = d4 and the "
                "WV15's joint map (signs (1, -1, -1, 1, 1, 1), offsets (0, -90, 90, 180, 0, "
                "180) deg) against the WV15's own form (derive/derivations/arm.py): the WV15 "
                "forms come out as the special case. The OPW elbow sign is minus the WV15's.",
                ev,
                derivations=(opw_wv15.wv15_reduction_residuals,),
            )
        )
    return rows


def _kernel_rows() -> list[Row]:
    sym, ik = opw.derived_opw_ik()
    kernels, res = _emitted()
    poses = (
        f"poses: {opw_group.N_SAMPLES} seeded random configurations of each of "
        f"{opw_group.N_ARMS} random arms of the class (random signs and offsets) and the WV15"
    )
    n_poses = opw_group.N_SAMPLES * (opw_group.N_ARMS + 1)
    pairs = "(pose, branch) pairs, " + poses
    named = {s.name: e for s, e in ik.bindings}
    rho = sp.Symbol(r"\rho", positive=True)
    X = sym.s1 * sp.sqrt(rho**2 - sym.b**2)
    return [
        Row(
            "OPW-FK",
            f"{_TOPIC}: forward kinematics (opw_fk)",
            "",
            latex_eq(r"q^{opw}_i", sp.Symbol("sign_i") * sp.Symbol("q_i") - sp.Symbol("off_i")),
            "agrees",
            "The generic OPW chain (docs/opw.md) at the robot's joint values through the "
            f"joint map. Emitted: {_ops(kernels['opw_fk'])}.",
            Evidence.max_of(res["fk_vs_dh_mm"], n_poses, "mm", poses),
            derivations=(opw.forward_kinematics, opw.robot_joint_values),
        ),
        Row(
            "OPW-IK",
            f"{_TOPIC}: all-branch inverse kinematics (opw_ik)",
            "",
            latex_eq("X", X) + r",\quad " + latex_eq(r"H^2", named["ik_Hsq"]),
            "agrees",
            "Eight branches, the joint map folded into the atan2 arguments (the robot's "
            "joint values in (-pi, pi]), the wrist '-' branch the flip of the '+' one. "
            f"Emitted: {_ops(kernels['opw_ik'])}; the track form opw_ik_on_track "
            f"(two branches): {_ops(kernels['opw_ik_on_track'])}. Round trip FK(IK) on every "
            f"valid branch; rotation entries ≤ {res['fk_ik_roundtrip_rot']:.0e}, the "
            f"generating configuration recovered to {res['generating_config_recovered_rad']:.0e}"
            " rad (regular poses).",
            Evidence.max_of(res["fk_ik_roundtrip_mm"], 8 * n_poses, "mm", pairs),
            derivations=(opw.opw_ik, opw.opw_ik_branches),
        ),
        Row(
            "OPW-M",
            f"{_TOPIC}: singularity measures (opw_measures)",
            "",
            latex_eq("C", opw.class_lengths(sym)["C"]),
            "agrees",
            "H per shoulder (wrist centre to joint 2's axis), rho (to joint 1's axis), "
            "cos q5 per (shoulder, elbow) from the flange origin and approach, against the "
            "distances to the axes of the reference chain at the IK's configurations; "
            f"rho ≤ {res['rho_mm']:.0e} mm, cos q5 ≤ {res['cos_q5_vs_ik']:.0e}. "
            f"Emitted: {_ops(kernels['opw_measures'])}.",
            Evidence.max_of(res["H_mm"], 8 * n_poses, "mm", pairs),
            derivations=(opw.opw_measures, opw.class_lengths),
        ),
    ]


def opw_rows() -> list[Row]:
    """The WV15 reduction residuals, then the OPW kernels' rows."""
    return _reduction_rows() + _kernel_rows()
