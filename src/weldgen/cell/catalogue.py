"""The built-in arms of ``[robot] model``: the WV15 of the paper and current welding robots.

Public names: :class:`ArmModel`, :data:`CATALOGUE`, :func:`arm_model`. Each entry gives
its standard DH rows ``[alpha_deg, a, d, offset_deg]`` (mm) with joint signs, in the
convention of CONTRACT.md (``A_i = Rz(sign_i q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``,
``q_i`` the controller's own joint value as the ROS-Industrial URDF has it), its joint
position and speed limits, its URDF joint names and the public source of every number.
The data are transcribed from ``../shared/arms/catalogue.md`` (which names the
repository, commit and file of each value); where its sources conflict, the entry's
``note`` says which value was taken and why. docs/cell-file.md lists the models.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Final

__all__ = ["CATALOGUE", "LINK_RADII_RULE", "ArmModel", "arm_model"]

LINK_RADII_RULE: Final = (
    "estimated: (0.16, 0.12, 0.08, 0.07, 0.06, 0.045, 0.035) times L2 + L3 (upper arm plus "
    "forearm), weldgen.cell._bodies.LINK_RADIUS_FACTORS"
)
"""How every built-in model's ``link_radii`` were obtained (the same rule as an arm given
by DH rows or a URDF; there are no published link radii)."""

Row = tuple[float, float, float, float]
Pair = tuple[float, float]


@dataclass(frozen=True)
class ArmModel:
    """One built-in arm (catalogue units: deg, mm, deg/s).

    Attributes
    ----------
    name : str
        The stable lowercase key of ``[robot] model``.
    maker, title : str
        E.g. ``"FANUC"``, ``"M-10iA (ARC Mate 100iC)"``.
    dh_deg : six rows ``(alpha_deg, a, d, offset_deg)``
        Standard DH rows, mm and deg, from the robot's base (ROS-I ``base_link``) to its
        flange (ROS-I ``tool0``).
    joint_sign : six of +-1
        ``theta_i = joint_sign_i q_i + offset_i``.
    joint_limits_deg : six pairs ``(lo, hi)``
        Position limits, deg, in the robot's own joint values.
    joint_speed_deg_s : six numbers
        Speed limits, deg/s.
    joint_names : six strings
        The joints' names in the robot's ROS-I URDF.
    source : str
        Where the numbers come from: repository@commit and file(s).
    note : str
        Source conflicts and the choice made; empty if none.
    link_radii : seven numbers
        mm: the radii of the base column and of links 1..6 for the clearance check
        (docs/clearance.md). No maker publishes them and the ROS-I collision meshes were
        not fitted: each is :data:`LINK_RADII_RULE`, rounded to 5 mm.
    """

    name: str
    maker: str
    title: str
    dh_deg: tuple[Row, ...]
    joint_sign: tuple[int, ...]
    joint_limits_deg: tuple[Pair, ...]
    joint_speed_deg_s: tuple[float, ...]
    joint_names: tuple[str, ...]
    source: str
    note: str = ""
    link_radii: tuple[float, ...] = ()


def _deg(*values_rad: float) -> tuple[float, ...]:
    """Radians as written in a URDF -> degrees."""
    return tuple(math.degrees(v) for v in values_rad)


def _pairs_rad(*pairs: Pair) -> tuple[Pair, ...]:
    """``(lo, hi)`` pairs in radians as written in a URDF -> degrees."""
    return tuple((math.degrees(lo), math.degrees(hi)) for lo, hi in pairs)


_ROS_NAMES: Final = tuple(f"joint_{i}" for i in range(1, 7))
_ABB_EXP: Final = "ros-industrial/abb_experimental@20b9cf86ad274e4f98540b9c9efe59f94245d2d1"
_FANUC: Final = "ros-industrial/fanuc@8fee5e30e535378758ace26dfdffb8ab0403e23c"

_MODELS: Final = (
    ArmModel(
        name="wv15",
        maker="Cybotech",
        title="WV15 (Table 1 of Ahmad and Luo)",
        dh_deg=(
            (90, 0, 1000, 0),
            (0, 1000, 0, 0),
            (-90, 0, 0, 0),
            (90, 0, 1000, 0),
            (-90, 0, 0, 0),
            (0, 0, 0, 0),
        ),
        joint_sign=(1, 1, 1, 1, 1, 1),
        joint_limits_deg=((-180, 180),) * 6,
        joint_speed_deg_s=(180,) * 6,
        joint_names=tuple(f"q{i}" for i in range(1, 7)),
        link_radii=(320, 240, 160, 140, 120, 90, 70),
        source="Ahmad and Luo, Table 1 (the paper's arm)",
        note="The paper gives no joint limits or speeds: the limits are weldgen's long-standing "
        "default (+-180 deg) and the speeds the default of a [robot] dh arm (180 deg/s).",
    ),
    ArmModel(
        name="abb_irb1600_6_12",
        maker="ABB",
        title="IRB 1600-6/1.2",
        dh_deg=(
            (-90, 150, 486.5, 0),
            (0, 475, 0, -90),
            (-90, 0, 0, 0),
            (90, 0, 600, 0),
            (-90, 0, 0, 0),
            (0, 0, 65, 180),
        ),
        joint_sign=(1, 1, 1, 1, 1, 1),
        joint_limits_deg=(
            (-180, 180),
            (-63, 110),
            (-235, 55),
            (-200, 200),
            (-115, 115),
            (-400, 400),
        ),
        joint_speed_deg_s=(150, 160, 170, 320, 400, 450),
        joint_names=_ROS_NAMES,
        link_radii=(170, 130, 85, 75, 65, 50, 40),
        source=f"{_ABB_EXP} abb_irb1600_support/urdf/irb1600_6_12_macro.xacro",
        note="Limits from the URDF (which cites ABB 3HAC023604-001 Rev M); RKC gives "
        "J2 -90/+120 and J3 -245/+65, which are the 8/1.45 variant's URDF values.",
    ),
    ArmModel(
        name="abb_irb1600_8_145",
        maker="ABB",
        title="IRB 1600-8/1.45",
        dh_deg=(
            (-90, 150, 486.5, 0),
            (0, 700, 0, -90),
            (-90, 0, 0, 0),
            (90, 0, 600, 0),
            (-90, 0, 0, 0),
            (0, 0, 65, 180),
        ),
        joint_sign=(1, 1, 1, 1, 1, 1),
        joint_limits_deg=(
            (-180, 180),
            (-90, 120),
            (-245, 65),
            (-200, 200),
            (-115, 115),
            (-400, 400),
        ),
        joint_speed_deg_s=(180, 180, 200, 400, 400, 460),
        joint_names=_ROS_NAMES,
        link_radii=(210, 155, 105, 90, 80, 60, 45),
        source=f"{_ABB_EXP} abb_irb1600_support/urdf/irb1600_8_145_macro.xacro",
    ),
    ArmModel(
        name="abb_irb2600_12_165",
        maker="ABB",
        title="IRB 2600-12/1.65",
        dh_deg=(
            (-90, 150, 445, 0),
            (0, 700, 0, -90),
            (-90, 115, 0, 0),
            (90, 0, 795, 0),
            (-90, 0, 0, 0),
            (0, 0, 85, 180),
        ),
        joint_sign=(1, 1, 1, 1, 1, 1),
        joint_limits_deg=(
            (-180, 180),
            (-95, 155),
            (-180, 75),
            (-400, 400),
            (-120, 120),
            (-400, 400),
        ),
        joint_speed_deg_s=(175, 175, 175, 360, 360, 500),
        joint_names=_ROS_NAMES,
        link_radii=(240, 180, 120, 105, 90, 70, 55),
        source="Jmeyer1292/opw_kinematics@8a32bda8197c50bd0d60dfe1d12ecb4c13111b72 "
        "include/opw_kinematics/opw_parameters_examples.h (makeIrb2600_12_165); "
        f"{_ABB_EXP} abb_irb2600_support/urdf/irb2600_12_165_macro.xacro",
        note="J2/J3 limits conflict: the URDF has J2 -155/+95 and J3 -155/+75; two "
        "independent sources (RKC ABB_IRB_2600_12_165.py and a MATLAB model) give J2 "
        "-95/+155 and J3 -180/+75. Taken: the latter, because they agree with each other "
        "and the URDF's J2 range is their mirror image (catalogue section 3); the other "
        "limits and the speeds are the URDF's.",
    ),
    ArmModel(
        name="kuka_kr16_2",
        maker="KUKA",
        title="KR 16-2",
        dh_deg=(
            (-90, 260, 675, 0),
            (0, 680, 0, 0),
            (-90, -35, 0, -90),
            (90, 0, 670, 0),
            (-90, 0, 0, 0),
            (0, 0, 158, 180),
        ),
        joint_sign=(-1, 1, 1, -1, 1, -1),
        joint_limits_deg=(
            (-185, 185),
            (-155, 35),
            (-130, 154),
            (-350, 350),
            (-130, 130),
            (-350, 350),
        ),
        joint_speed_deg_s=(156, 156, 156, 330, 330, 615),
        joint_names=tuple(f"joint_a{i}" for i in range(1, 7)),
        link_radii=(215, 160, 110, 95, 80, 60, 45),
        source="ros-industrial/kuka_experimental@e78bbd15edb2b39c9053ff3b963ef2947e10a531 "
        "kuka_kr16_support/urdf/kr16_2_macro.xacro",
        note="The KR C2 generation; the current KR 16 is kuka_kr16_r1610_2.",
    ),
    ArmModel(
        name="kuka_kr16_r1610_2",
        maker="KUKA",
        title="KR 16 R1610-2 (KR CYBERTECH)",
        dh_deg=(
            (-90, 160, 520, 0),
            (0, 780, 0, 0),
            (-90, 150, 0, -90),
            (90, 0, 655, 0),
            (-90, 0, 0, 0),
            (0, 0, 153, 180),
        ),
        joint_sign=(-1, 1, 1, -1, 1, -1),
        joint_limits_deg=(
            (-185, 185),
            (-185, 65),
            (-138, 175),
            (-350, 350),
            (-130, 130),
            (-350, 350),
        ),
        joint_speed_deg_s=(200, 175, 190, 430, 430, 630),
        joint_names=_ROS_NAMES,
        link_radii=(230, 175, 115, 100, 85, 65, 50),
        source="kroshu/kuka_robot_descriptions@7766e92afcfd71c06d98cd5e54cbb857eabd015d "
        "kuka_cybertech_support/urdf/kr16_r1610_2_macro.xacro",
        note="DH rows from the catalogue's OPW set (DER from that URDF); RKC KUKA_KR16_R1610.py "
        "has the same geometry.",
    ),
    ArmModel(
        name="fanuc_m10ia",
        maker="FANUC",
        title="M-10iA (ARC Mate 100iC)",
        dh_deg=(
            (-90, 150, 450, 0),
            (0, 600, 0, -90),
            (-90, 200, 0, 0),
            (90, 0, 640, 0),
            (-90, 0, 0, 0),
            (0, 0, 100, 0),
        ),
        joint_sign=(1, 1, -1, -1, -1, -1),
        joint_limits_deg=_pairs_rad(
            (-3.14, 3.14), (-1.57, 2.79), (-3.14, 4.61), (-3.31, 3.31), (-3.31, 3.31), (-6.28, 6.28)
        ),
        joint_speed_deg_s=_deg(3.67, 3.32, 3.67, 6.98, 6.98, 10.47),
        joint_names=_ROS_NAMES,
        link_radii=(205, 150, 100, 90, 75, 55, 45),
        source=f"{_FANUC} fanuc_m10ia_support/config/opw_parameters_m10ia.yaml, "
        "fanuc_m10ia_support/urdf/m10ia_macro.xacro",
        note="Limits from the URDF (rad as written there), in ROS-I joint values: J3 is the "
        "uncoupled J3 (teach pendant J3 = J3 - J2, docs/cell-file.md). RKC (-95/+180) and HHL "
        "(-89/+180) give J3 in FANUC's coupled form, HHL J5 +-140 and J1 +-170: not taken.",
    ),
    ArmModel(
        name="fanuc_m20ia",
        maker="FANUC",
        title="M-20iA (ARC Mate 120iC)",
        dh_deg=(
            (-90, 150, 525, 0),
            (0, 790, 0, -90),
            (-90, 250, 0, 0),
            (90, 0, 835, 0),
            (-90, 0, 0, 0),
            (0, 0, 100, 0),
        ),
        joint_sign=(1, 1, -1, -1, -1, -1),
        joint_limits_deg=_pairs_rad(
            (-2.9671, 2.9671),
            (-1.7453, 2.7925),
            (-3.2289, 4.7668),
            (-3.4907, 3.4907),
            (-2.4435, 2.4435),
            (-4.7124, 4.7124),
        ),
        joint_speed_deg_s=_deg(3.4034, 3.0543, 3.1416, 6.2832, 6.2832, 9.5993),
        joint_names=_ROS_NAMES,
        link_radii=(265, 200, 135, 115, 100, 75, 60),
        source=f"{_FANUC} fanuc_m20ia_support/config/opw_parameters_m20ia.yaml, "
        "fanuc_m20ia_support/urdf/m20ia_macro.xacro",
        note="Limits from the URDF, which follows the cited manual B-82874EN/06 (J3 uncoupled, "
        "as for the M-10iA); RKC's ARC Mate 120iC (J1 +-185, J3 -185/+275.6, J6 +-450) and "
        "M-20iA (J2 +-110, J3 -75/+245, J5 +-180) differ and are not taken.",
    ),
    ArmModel(
        name="yaskawa_ma1440",
        maker="Yaskawa",
        title="Motoman MA1440",
        dh_deg=(
            (-90, 155, 450, 0),
            (0, 614, 0, -90),
            (-90, 200, 0, 0),
            (90, 0, 640, 0),
            (-90, 0, 0, 0),
            (0, 0, 100, 0),
        ),
        joint_sign=(1, 1, -1, -1, -1, -1),
        joint_limits_deg=(
            (-170, 170),
            (-90, 155),
            (-85, 150),
            (-150, 150),
            (-135, 90),
            (-210, 210),
        ),
        joint_speed_deg_s=(230, 200, 230, 430, 430, 630),
        joint_names=("joint_1_s", "joint_2_l", "joint_3_u", "joint_4_r", "joint_5_b", "joint_6_t"),
        link_radii=(205, 155, 105, 90, 75, 60, 45),
        source="ros-industrial/motoman@433be15f6a27cb9a5715cc3887b1cd15ff33a8cb "
        "motoman_mh12_support/config/opw_parameters_mh12.yaml, urdf/mh12_macro.xacro "
        "(geometry; the package is for the MH12 or MA1440); limits and speeds: "
        "hehonglu123/Welding_Motoman@38a4959 config/MA1440_A0_robot_default_config.yml",
        note="The MH12 URDF's limits are the MH12's, not the MA1440's (R, B, T and speeds "
        "differ), so the limits are those of a real MA1440 cell (HHL, a secondary source, "
        "axes as the URDF's). Its U range -85/+150 agrees with the MH12/GP12 URDFs; another "
        "HHL file and RKC give -175/+240 (unresolved, possibly another convention).",
    ),
    ArmModel(
        name="staubli_tx2_90",
        maker="Staubli",
        title="TX2-90",
        dh_deg=(
            (-90, 50, 478, 0),
            (0, 425, 50, -90),
            (-90, 0, 0, -90),
            (90, 0, 425, 0),
            (-90, 0, 0, 0),
            (0, 0, 100, 180),
        ),
        joint_sign=(1, 1, 1, 1, 1, 1),
        joint_limits_deg=(
            (-180, 180),
            (-130, 147.5),
            (-145, 145),
            (-270, 270),
            (-115, 140),
            (-270, 270),
        ),
        joint_speed_deg_s=(265, 210, 315, 450, 370, 630),
        joint_names=_ROS_NAMES,
        link_radii=(135, 100, 70, 60, 50, 40, 30),
        source="ros-industrial/staubli_experimental@256a71acea2161b64e12af1a6b925a7f26695007 "
        "staubli_tx2_90_support/config/opw_parameters_tx2_90.yaml, "
        "staubli_tx2_90_support/urdf/tx2_90_macro.xacro",
        note="Not in ../shared/arms/catalogue.md, which names the package only (the one arm "
        "of its list with a lateral offset, b = 50 mm): geometry, limits and the nominal "
        "speeds from the URDF macro, which agrees with the package's OPW parameters.",
    ),
)

CATALOGUE: Final[Mapping[str, ArmModel]] = MappingProxyType({m.name: m for m in _MODELS})
"""Every built-in arm by its ``[robot] model`` key, ``wv15`` first."""


def arm_model(name: str) -> ArmModel:
    """The built-in arm ``name`` (KeyError if there is none)."""
    return CATALOGUE[name]
