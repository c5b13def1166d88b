"""Tests of the cell-file loader: schema, defaults, poses, cell.json, error messages."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import pickle
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sympy

from weldgen.cell import (
    ARM_MODELS,
    EXAMPLE_TOML,
    MESSAGES,
    Cell,
    load_cell,
    loads_cell,
    parse_cell,
    pose_matrix,
    rotation_rpy_deg,
)
from weldgen.errors import CellError, ExpressionError, WeldgenError, format_key

DOCS = Path(__file__).resolve().parents[2] / "docs" / "cell-file.md"

MINIMAL: dict[str, Any] = {
    "part": {"surface": "r - (z - 1000)**2/100**2 - 100"},
    "seam": {
        "r": "(lam - 1000)**2/100**2 + 100",
        "alpha": "2*pi/2000*lam",
        "z": "lam",
        "lam": [0, 2000],
    },
}

lam = sympy.Symbol("lam", real=True)
r, z = sympy.Symbol("r", real=True), sympy.Symbol("z", real=True)


def with_value(path: str, value: Any, base: dict[str, Any] | None = None) -> dict[str, Any]:
    """A copy of ``base`` (MINIMAL) with the dotted ``path`` set to ``value``."""
    data = copy.deepcopy(MINIMAL if base is None else base)
    *parents, last = path.split(".")
    node = data
    for name in parents:
        node = node.setdefault(name, {})
    node[last] = value
    return data


def without(path: str) -> dict[str, Any]:
    data = copy.deepcopy(MINIMAL)
    section, name = path.split(".")
    del data[section][name]
    return data


def error_of(data: Any) -> CellError:
    with pytest.raises(CellError) as info:
        parse_cell(data, source="cell.toml")
    return info.value


def identity() -> np.ndarray:
    return np.eye(4)


def translation(x: float, y: float, z: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = [x, y, z]
    return matrix


# -- defaults and the example ---------------------------------------------------------


def test_contract_example_is_the_all_defaults_cell() -> None:
    example = loads_cell(EXAMPLE_TOML).to_json_dict(version="0.1.0", backend="c")
    minimal = parse_cell(MINIMAL).to_json_dict(version="0.1.0", backend="c")
    assert example == minimal


def test_defaults_in_cell_json() -> None:
    doc = parse_cell(MINIMAL).to_json_dict(version="0.1.0", backend="numpy")
    half_pi, pi = math.pi / 2, math.pi
    assert doc["robot"] == {
        "model": "wv15",
        "dh": [
            [half_pi, 0.0, 1000.0, 0.0],
            [0.0, 1000.0, 0.0, 0.0],
            [-half_pi, 0.0, 0.0, 0.0],
            [half_pi, 0.0, 1000.0, 0.0],
            [-half_pi, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
        ],
        "tool": translation(0, 0, 300).tolist(),
        "joint_limits": [[-pi, pi]] * 6,
        "joint_sign": [1] * 6,
        "joint_speed": [math.radians(180)] * 6,
        "joint_accel": [math.radians(450)] * 6,
        "joint_names": [f"q{i}" for i in range(1, 7)],
        "branch": "auto",
        "home": None,
        # the catalogue's WV15 radii: 0.16 .. 0.035 of L2 + L3 = 2000 mm, to 5 mm
        "link_radii": [320.0, 240.0, 160.0, 140.0, 120.0, 90.0, 70.0],
    }
    assert doc["track"] == {
        "origin": identity().tolist(),
        "axis": [0.0, 1.0, 0.0],
        "limits": [-2000.0, 2000.0],
        "speed": 1000.0,
        "accel": 2000.0,
        "body": {"width": 2.5 * 320.0, "height": 0.6 * 320.0},
    }
    # the spiral r = 100 .. 200 over one turn, z = 0 .. 2000, grown by 100 mm
    extent = np.array(doc["part"].pop("extent"))
    np.testing.assert_allclose(extent[2], [-100, 2100], atol=1e-9)
    np.testing.assert_allclose(extent[0, 1], 300, atol=1e-9)  # r = 200 at lam = 0 and 2000
    assert -300 < extent[0, 0] < -150 and extent[1, 0] == pytest.approx(-extent[1, 1], abs=0.1)
    top = doc["table"].pop("top")
    # the disc inscribed in the extent's footprint: the largest |x| or |y| of a corner
    inscribed = max(abs(extent[0]).max(), abs(extent[1]).max())
    assert top["radius"] == pytest.approx(inscribed, rel=1e-12)
    assert top["thickness"] == pytest.approx(0.1 * top["radius"], rel=1e-12)
    assert doc["table"].pop("link_radius") == pytest.approx(0.25 * top["radius"], rel=1e-12)
    tilt, roll = math.radians(135), math.radians(720)
    assert doc["table"] == {
        "base": translation(1500, 0, 0).tolist(),
        "dh": [[-half_pi, 0.0, 0.0, 0.0], [half_pi, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]],
        "fixed": {"1": 0.0},
        "part": identity().tolist(),
        "joint_limits": [[-tilt, tilt], [-tilt, tilt], [-roll, roll]],
        "joint_speed": [math.radians(90), math.radians(90), math.radians(180)],
        "joint_accel": [math.radians(225), math.radians(225), math.radians(450)],
        "branch": "auto",
        "home": None,
    }
    assert doc["part"] == {"surface": "r - (z - 1000)**2/100**2 - 100"}
    assert doc["seam"] == {
        "r": "(lam - 1000)**2/100**2 + 100",
        "alpha": "2*pi/2000*lam",
        "z": "lam",
        "lam": [0.0, 2000.0],
    }
    assert doc["torch"] == {
        "beta1": math.radians(15),
        "beta2": 0.0,
        "stickout": 15.0,
        "radius": 10.0,
    }
    assert doc["process"] == {
        "speed": 10.0,
        "spacing": 2.0,
        "weave": {"amplitude": 0.0, "wavelength": 10.0},
        "speed_min": None,
    }
    assert doc["constraints"] == {
        "delta1": 100.0,
        "delta5": 0.98,
        "theta5": True,
        "C": 1000.0,
        "clearance": 2.0,
    }
    assert doc["weldgen"] == {"version": "0.1.0", "backend": "numpy"}


def test_cell_json_key_order_is_the_contract_order() -> None:
    doc = parse_cell(MINIMAL).to_json_dict(version="1", backend="c")
    assert list(doc) == [
        "robot",
        "track",
        "table",
        "part",
        "seam",
        "torch",
        "process",
        "constraints",
        "redundancy",
        "weldgen",
    ]
    assert doc["redundancy"] == {"method": "smooth", "tolerance": 1.0}
    assert list(doc["robot"]) == [
        "model", "dh", "tool", "joint_limits", "joint_sign", "joint_speed", "joint_accel",
        "joint_names", "branch", "home", "link_radii",
    ]  # fmt: skip
    assert list(doc["constraints"]) == ["delta1", "delta5", "theta5", "C", "clearance"]
    assert list(doc["track"]) == ["origin", "axis", "limits", "speed", "accel", "body"]
    assert list(doc["table"]) == [
        "base", "dh", "fixed", "part", "joint_limits", "joint_speed", "joint_accel",
        "branch", "home", "link_radius", "top",
    ]  # fmt: skip


def _leaves(value: Any) -> list[Any]:
    if isinstance(value, dict):
        assert all(isinstance(key, str) for key in value)
        return [leaf for item in value.values() for leaf in _leaves(item)]
    if isinstance(value, list):
        return [leaf for item in value for leaf in _leaves(item)]
    return [value]


def _keys(value: Any) -> list[str]:
    if isinstance(value, dict):
        return [*value, *(key for item in value.values() for key in _keys(item))]
    if isinstance(value, list):
        return [key for item in value for key in _keys(item)]
    return []


def test_cell_json_is_plain_deterministic_json() -> None:
    data = with_value("table.part", {"xyz": [1, 2, 3], "rpy_deg": [10, -20, 30]})
    doc = parse_cell(data).to_json_dict(version="1", backend="c")
    for leaf in _leaves(doc):
        assert type(leaf) in (float, str, bool, type(None)), (leaf, type(leaf))
    assert not [key for key in _keys(doc) if key.endswith("_deg")]
    first = json.dumps(doc)
    again = json.dumps(parse_cell(data).to_json_dict(version="1", backend="c"))
    assert first == again
    assert json.loads(first) == doc


def test_negative_zero_is_not_written() -> None:
    data = with_value("track.origin", {"rpy_deg": [180, 0, 90]})
    text = json.dumps(parse_cell(data).to_json_dict(version="1", backend="c"))
    assert "-0.0" not in text


def test_unknown_backend_is_a_programming_error() -> None:
    with pytest.raises(ValueError, match="backend"):
        parse_cell(MINIMAL).to_json_dict(version="1", backend="fortran")


def test_cell_holds_parsed_expressions_and_texts() -> None:
    cell = parse_cell(MINIMAL)
    assert cell.part.surface == r - (z - 1000) ** 2 / 10000 - 100
    assert cell.seam.r == (lam - 1000) ** 2 / 10000 + 100
    assert cell.seam.alpha == sympy.pi * lam / 1000
    assert cell.seam.z == lam
    assert cell.seam.lam == (0.0, 2000.0)
    assert cell.seam.alpha_text == "2*pi/2000*lam"
    assert cell.source == "<cell>"


def test_cell_is_frozen_and_its_arrays_read_only() -> None:
    cell = parse_cell(MINIMAL)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cell.torch = None  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        cell.robot.dh[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        cell.track.origin[0, 3] = 1.0


def test_ints_are_accepted_where_floats_are() -> None:
    cell = parse_cell(with_value("torch.stickout", 12))
    assert cell.torch.stickout == 12.0
    assert type(cell.torch.stickout) is float
    assert parse_cell(with_value("constraints.delta5", 0.5)).constraints.delta5 == 0.5


def test_units_are_converted_to_mm_and_rad() -> None:
    data = with_value("torch.beta1_deg", 30)
    data = with_value("torch.beta2_deg", -45, data)
    data = with_value("robot.joint_limits_deg", [[-90, 90]] * 6, data)
    cell = parse_cell(data)
    assert cell.torch.beta1 == pytest.approx(math.pi / 6, abs=1e-15)
    assert cell.torch.beta2 == pytest.approx(-math.pi / 4, abs=1e-15)
    np.testing.assert_allclose(cell.robot.joint_limits, [[-math.pi / 2, math.pi / 2]] * 6)


def test_user_robot_dh_replaces_the_model() -> None:
    rows = [
        [90, 0, 500, 10],
        [0, 800, 0, 0],
        [-90, 0, 0, 0],
        [90, 0, 700, 0],
        [-90, 0, 0, 0],
        [0, 0, 0, 0],
    ]
    cell = parse_cell(with_value("robot.dh", rows))
    assert cell.robot.model is None
    assert cell.robot.dh[0].tolist() == [math.pi / 2, 0.0, 500.0, math.radians(10)]
    assert cell.robot.dh[1].tolist() == [0.0, 800.0, 0.0, 0.0]
    assert cell.robot.reach == 800.0 + 700.0  # a2 + d4 of these rows, mm
    assert cell.to_json_dict(version="1", backend="c")["robot"]["model"] is None


def test_builtin_wv15_matches_table_1() -> None:
    assert ARM_MODELS["wv15"] == (
        (90, 0, 1000, 0),
        (0, 1000, 0, 0),
        (-90, 0, 0, 0),
        (90, 0, 1000, 0),
        (-90, 0, 0, 0),
        (0, 0, 0, 0),
    )


def test_table_fixed_joints() -> None:
    own_dh = [[-90, 0, 0, 0], [90, 0, 0, 0]]
    assert parse_cell(with_value("table.dh", own_dh)).table.fixed == {}
    data = with_value("table.fixed", {"2": 30, 3: -90.5})
    table = parse_cell(data).table
    assert dict(table.fixed) == {2: math.radians(30), 3: math.radians(-90.5)}
    assert table.free_joints == (1,)
    assert table.n_joints == 3
    doc = parse_cell(data).to_json_dict(version="1", backend="c")
    assert doc["table"]["fixed"] == {"2": math.radians(30), "3": math.radians(-90.5)}
    assert parse_cell(MINIMAL).table.free_joints == (2, 3)


def test_track_axis_within_tolerance_is_renormalised() -> None:
    cell = parse_cell(with_value("track.axis", [0, 1 + 5e-10, 0]))
    assert cell.track.axis.tolist() == [0.0, 1.0, 0.0]
    diagonal = parse_cell(with_value("track.axis", [0.6, 0.8, 0])).track.axis
    assert np.linalg.norm(diagonal) == pytest.approx(1.0, abs=1e-15)


def test_track_base_pose() -> None:
    data = with_value("track.origin", {"xyz": [10, 20, 30], "rpy_deg": [0, 0, 90]})
    pose = parse_cell(data).track.base_pose(100.0)
    np.testing.assert_array_equal(pose[:3, :3], rotation_rpy_deg(0, 0, 90))
    np.testing.assert_array_equal(pose[:3, 3], [10, 120, 30])


def test_equal_track_limits_are_allowed() -> None:
    assert parse_cell(with_value("track.limits", [5, 5])).track.limits.tolist() == [5.0, 5.0]


# -- the motion limits of every axis ---------------------------------------------------


def test_speed_min_up_to_the_weld_speed_is_written_to_cell_json() -> None:
    for value in (10, 0.5):
        cell = parse_cell(with_value("process.speed_min", value))
        assert cell.process.speed_min == float(value)
        doc = json.loads(json.dumps(cell.to_json_dict(version="1", backend="c")))
        assert doc["process"]["speed_min"] == float(value)
        assert list(doc["process"]) == ["speed", "spacing", "weave", "speed_min"]
    with pytest.raises(CellError) as raised:
        parse_cell(with_value("process.speed_min", 12))
    assert str(raised.value).endswith(
        "[process] speed_min: must be in (0, 10] mm/s (at most [process] speed), got 12"
    )


def test_motion_limits_given_are_converted_to_rad_and_mm() -> None:
    data = with_value("robot.joint_accel_deg_s2", [100, 200, 300, 400, 500, 600])
    data = with_value("track.speed", 1500, data)
    data = with_value("track.accel", 2500.5, data)
    data = with_value("table.joint_limits_deg", [[-10, 10], [-90, 45], [-1080, 1080]], data)
    data = with_value("table.joint_speed_deg_s", [30, 60, 120], data)
    data = with_value("table.joint_accel_deg_s2", [50, 100, 200], data)
    cell = parse_cell(data)
    np.testing.assert_array_equal(
        cell.robot.joint_accel, np.radians([100, 200, 300, 400, 500, 600])
    )
    assert (cell.track.speed, cell.track.accel) == (1500.0, 2500.5)
    np.testing.assert_array_equal(
        cell.table.joint_limits, np.radians([[-10, 10], [-90, 45], [-1080, 1080]])
    )
    np.testing.assert_array_equal(cell.table.joint_speed, np.radians([30, 60, 120]))
    np.testing.assert_array_equal(cell.table.joint_accel, np.radians([50, 100, 200]))
    doc = json.loads(json.dumps(cell.to_json_dict(version="1", backend="c")))
    assert doc["robot"]["joint_accel"] == np.radians([100, 200, 300, 400, 500, 600]).tolist()
    assert (doc["track"]["speed"], doc["track"]["accel"]) == (1500.0, 2500.5)
    table_limits = np.radians([[-10, 10], [-90, 45], [-1080, 1080]]).tolist()
    assert doc["table"]["joint_limits"] == table_limits
    assert doc["table"]["joint_speed"] == np.radians([30, 60, 120]).tolist()
    assert doc["table"]["joint_accel"] == np.radians([50, 100, 200]).tolist()


def test_default_accelerations_follow_the_speeds_given() -> None:
    """2.5/s times each joint's speed: the cell's own, the model's, or the table's."""
    speeds = [100, 110, 120, 300, 350, 400]
    cell = parse_cell(with_value("robot.joint_speed_deg_s", speeds))
    np.testing.assert_allclose(cell.robot.joint_accel, np.radians(2.5 * np.array(speeds)))
    kr16 = parse_cell(with_value("robot.model", "kuka_kr16_2")).robot
    assert not np.allclose(kr16.joint_speed, kr16.joint_speed[0])  # the model's own speeds
    np.testing.assert_allclose(kr16.joint_accel, 2.5 * kr16.joint_speed, rtol=1e-15)
    table = parse_cell(with_value("table.joint_speed_deg_s", [20, 40, 80])).table
    np.testing.assert_allclose(table.joint_accel, np.radians([50, 100, 200]), rtol=1e-15)


@pytest.mark.parametrize("K", [1, 2, 4])
def test_a_table_of_its_own_gets_tilt_limits_then_a_roll_axis(K: int) -> None:
    table = parse_cell(with_value("table.dh", [[90, 0, 0, 0]] * K)).table
    want = [[-135.0, 135.0]] * (K - 1) + [[-720.0, 720.0]]
    np.testing.assert_allclose(np.degrees(table.joint_limits), want, rtol=1e-15)
    np.testing.assert_allclose(
        np.degrees(table.joint_speed), [90.0] * (K - 1) + [180.0], rtol=1e-15
    )
    np.testing.assert_allclose(table.joint_accel, 2.5 * table.joint_speed, rtol=1e-15)


def test_a_fixed_table_joint_on_its_limit_is_accepted() -> None:
    assert parse_cell(with_value("table.fixed", {"1": -135})).table.fixed == {1: math.radians(-135)}
    data = with_value("table.joint_limits_deg", [[0, 10], [-135, 135], [-720, 720]])
    assert parse_cell(data).table.fixed == {1: 0.0}
    err = error_of(with_value("table.fixed", {"2": 200}, data))
    assert err.code == "out-of-range" and "[table] fixed.2" in str(err)
    assert "[-135, 135] deg" in str(err) and "got 200" in str(err)


def test_motion_limits_survive_the_exports_reading_of_cell_json() -> None:
    from weldgen.export.cell_geometry import from_cell, from_cell_json

    data = with_value("table.joint_speed_deg_s", [30, 60, 120])
    data = with_value("track.accel", 1234, data)
    cell = parse_cell(data)
    doc = json.loads(json.dumps(cell.to_json_dict(version="1", backend="c")))
    for g in (from_cell_json(doc, "cell.json"), from_cell(cell)):
        np.testing.assert_array_equal(g.arm_accel, cell.robot.joint_accel)
        assert (g.track_speed, g.track_accel) == (1000.0, 1234.0)
        np.testing.assert_array_equal(g.table_limits, cell.table.joint_limits)
        np.testing.assert_array_equal(g.table_speed, np.radians([30, 60, 120]))
        np.testing.assert_array_equal(g.table_accel, cell.table.joint_accel)


def test_a_cell_json_without_motion_limits_reads_with_the_defaults() -> None:
    from weldgen.export.cell_geometry import from_cell_json

    doc = parse_cell(MINIMAL).to_json_dict(version="1", backend="c")
    want = from_cell_json(doc, "new")
    del doc["robot"]["joint_accel"], doc["track"]["speed"], doc["track"]["accel"]
    for key in ("joint_limits", "joint_speed", "joint_accel"):
        del doc["table"][key]
    old = from_cell_json(doc, "old")
    for name in ("arm_accel", "table_limits", "table_speed", "table_accel"):
        np.testing.assert_array_equal(getattr(old, name), getattr(want, name))
    assert (old.track_speed, old.track_accel) == (want.track_speed, want.track_accel)


def test_boundary_values_are_accepted() -> None:
    parse_cell(with_value("torch.beta1_deg", 0))
    parse_cell(with_value("torch.beta1_deg", 89.999))
    parse_cell(with_value("torch.stickout", 0))
    parse_cell(with_value("constraints.delta1", 0))
    parse_cell(with_value("process.weave", {"amplitude": 0}))


# -- poses ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("rpy", "expected"),
    [
        ([0, 0, 90], [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
        ([90, 0, 0], [[1, 0, 0], [0, 0, -1], [0, 1, 0]]),
        ([0, 90, 0], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
        # Rz(90) Rx(90): the order matters (Rx(90) Rz(90) would be [[0,-1,0],[0,0,-1],[1,0,0]]).
        ([90, 0, 90], [[0, 0, 1], [1, 0, 0], [0, 1, 0]]),
        ([0, 0, 180], [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]),
        ([0, 0, -90], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]),
        ([0, 0, 450], [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
    ],
)
def test_right_angle_rotations_are_exact(rpy: list[float], expected: list[list[float]]) -> None:
    np.testing.assert_array_equal(rotation_rpy_deg(*rpy), np.array(expected, dtype=float))


def test_general_rpy_matches_the_hand_formula() -> None:
    roll, pitch, yaw = 30.0, 45.0, 60.0
    cr, sr = math.sqrt(3) / 2, 0.5
    cp = sp = math.sqrt(2) / 2
    cy, sy = 0.5, math.sqrt(3) / 2
    expected = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    np.testing.assert_allclose(rotation_rpy_deg(roll, pitch, yaw), expected, atol=1e-15)


def test_rotations_are_proper_and_orthonormal() -> None:
    rng = np.random.default_rng(7)
    for angles in rng.uniform(-400, 400, size=(50, 3)):
        rotation = rotation_rpy_deg(*angles)
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-14)


def test_pose_in_the_cell_is_rotate_then_translate() -> None:
    data = with_value("table.part", {"xyz": [1, 2, 3], "rpy_deg": [0, 0, 90]})
    part = parse_cell(data).table.part
    expected = [[0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]]
    np.testing.assert_array_equal(part, np.array(expected, dtype=float))
    # a point at x = 1 in the part frame is at (1, 3, 3) in the table-top frame
    np.testing.assert_array_equal(part @ [1, 0, 0, 1], [1, 3, 3, 1])
    np.testing.assert_array_equal(pose_matrix([1, 2, 3], [0, 0, 90]), part)


def test_pose_keys_are_optional() -> None:
    only_rpy = parse_cell(with_value("robot.tool", {"rpy_deg": [0, 0, 90]})).robot.tool
    np.testing.assert_array_equal(only_rpy[:3, 3], [0, 0, 0])
    only_xyz = parse_cell(with_value("robot.tool", {"xyz": [0, 0, 250]})).robot.tool
    np.testing.assert_array_equal(only_xyz, translation(0, 0, 250))
    np.testing.assert_array_equal(parse_cell(with_value("robot.tool", {})).robot.tool, identity())


# -- every validity rule ------------------------------------------------------------------

SIX_ROWS = [[0, 0, 0, 0]] * 6
WV15_DH = [[90, 0, 1000, 0], [0, 1000, 0, 0], [-90, 0, 0, 0], [90, 0, 1000, 0], [-90, 0, 0, 0],
           [0, 0, 0, 0]]  # fmt: skip

RULES: list[tuple[str, Any, str, str]] = [
    # (what to change, how, key in the message, code)
    ("rbot", {}, "[rbot]", "unknown-section"),
    ("track.axes", [0, 1, 0], "[track] axes", "unknown-key"),
    ("torch.beta1", 15, "[torch] beta1", "unknown-key"),
    ("robot.tool.rpy", [0, 0, 0], "[robot] tool.rpy", "unknown-key"),
    ("process.weave.amp", 1, "[process] weave.amp", "unknown-key"),
    ("robot", 5, "[robot]", "not-a-table"),
    ("robot.tool", [0, 0, 300], "[robot] tool", "not-a-table"),
    ("process.weave", 0, "[process] weave", "not-a-table"),
    ("table.fixed", [0], "[table] fixed", "not-a-table"),
    ("track.limits", "wide", "[track] limits", "wrong-type"),
    ("track.axis", [0, "1", 0], "[track] axis[1]", "wrong-type"),
    ("torch.stickout", True, "[torch] stickout", "wrong-type"),
    ("constraints.theta5", 1, "[constraints] theta5", "wrong-type"),
    ("robot.model", 15, "[robot] model", "wrong-type"),
    ("seam.lam", "0..2000", "[seam] lam", "wrong-type"),
    ("robot.dh", SIX_ROWS[:5], "[robot] dh", "arm-not-in-class"),
    ("robot.dh", [*SIX_ROWS[:3], [0, 0, 0], *SIX_ROWS[:2]], "[robot] dh[3]", "wrong-length"),
    (
        "robot.dh",
        [*SIX_ROWS[:2], [0, math.nan, 0, 0], *SIX_ROWS[:3]],
        "[robot] dh[2][1]",
        "not-finite",
    ),
    ("track.origin", {"xyz": [0, 0]}, "[track] origin.xyz", "wrong-length"),
    ("track.limits", [1, 2, 3], "[track] limits", "wrong-length"),
    ("seam.lam", [0], "[seam] lam", "wrong-length"),
    ("robot.joint_limits_deg", [[-180, 180]] * 5, "[robot] joint_limits_deg", "wrong-length"),
    ("torch.stickout", math.nan, "[torch] stickout", "not-finite"),
    ("track.origin", {"xyz": [math.inf, 0, 0]}, "[track] origin.xyz[0]", "not-finite"),
    ("table.base", {"rpy_deg": [0, -math.inf, 0]}, "[table] base.rpy_deg[1]", "not-finite"),
    ("process.speed", 10**400, "[process] speed", "not-finite"),
    ("torch.stickout", -1, "[torch] stickout", "out-of-range"),
    ("torch.beta1_deg", 90, "[torch] beta1_deg", "out-of-range"),
    ("torch.beta1_deg", -0.5, "[torch] beta1_deg", "out-of-range"),
    ("process.speed", 0, "[process] speed", "out-of-range"),
    ("process.spacing", -2, "[process] spacing", "out-of-range"),
    ("process.weave", {"amplitude": -1}, "[process] weave.amplitude", "out-of-range"),
    ("process.weave", {"wavelength": 0}, "[process] weave.wavelength", "out-of-range"),
    ("constraints.delta5", 1, "[constraints] delta5", "out-of-range"),
    ("constraints.delta5", 0, "[constraints] delta5", "out-of-range"),
    ("constraints.delta1", -1, "[constraints] delta1", "out-of-range"),
    ("seam.lam", [2000, 0], "[seam] lam", "bad-interval"),
    ("seam.lam", [5, 5], "[seam] lam", "bad-interval"),
    ("seam.lam", [0, math.inf], "[seam] lam[1]", "not-finite"),
    (
        "robot.joint_limits_deg",
        [[-1, 1]] * 2 + [[10, -10]] + [[-1, 1]] * 3,
        "[robot] joint_limits_deg[2]",
        "bad-interval",
    ),
    ("track.limits", [10, -10], "[track] limits", "bad-track-limits"),
    ("track.axis", [0, 2, 0], "[track] axis", "not-unit-vector"),
    ("track.axis", [0, 0, 0], "[track] axis", "not-unit-vector"),
    ("track.axis", [0, 1 + 2e-9, 0], "[track] axis", "not-unit-vector"),
    ("robot.model", "wv16", "[robot] model", "unknown-model"),
    ("table.dh", [], "[table] dh", "no-table-joints"),
    ("table.dh", [[0, 0, 0]], "[table] dh[0]", "wrong-length"),
    ("table.fixed", {"0": 0}, "[table] fixed.0", "bad-joint-number"),
    ("table.fixed", {"one": 0}, "[table] fixed.one", "bad-joint-number"),
    ("table.fixed", {"4": 0}, "[table] fixed.4", "no-such-joint"),
    ("table.fixed", {"1": 0, 1: 5}, "[table] fixed.1", "duplicate-joint"),
    ("table.fixed", {"2": "up"}, "[table] fixed.2", "wrong-type"),
    ("part.surface", "5", "[part] surface", "surface-constant"),
    ("part.surface", "alpha - alpha", "[part] surface", "surface-constant"),
    ("part.surface", "r - lam", "[part] surface", "expr-unknown-name"),
    ("seam.r", "x", "[seam] r", "expr-unknown-name"),
    ("seam.alpha", 5, "[seam] alpha", "expr-type"),
    ("seam.z", "lam +", "[seam] z", "expr-syntax"),
    ("seam.z", "__import__('os')", "[seam] z", "expr-dunder"),
    ("robot.dh", SIX_ROWS, "[robot] dh", "arm-not-in-class"),
    ("robot.dh", [*WV15_DH, [0, 0, 10, 0]], "[robot] dh", "arm-not-in-class"),
    ("robot.joint_sign", [1, 1, 1, 1, 1, 1], "[robot] joint_sign", "joint-sign-without-dh"),
    ("robot.urdf", {"file": "no-such.urdf"}, "[robot] urdf.file", "urdf-unreadable"),
    ("robot.urdf", {"base": "base_link"}, "[robot] urdf.file", "missing-key"),
    ("robot.urdf", {"file": "a.urdf", "root": "x"}, "[robot] urdf.root", "unknown-key"),
    (
        "robot.joint_speed_deg_s",
        [180, 180, 0, 180, 180, 180],
        "[robot] joint_speed_deg_s[2]",
        "out-of-range",
    ),
    ("robot.joint_speed_deg_s", [180] * 5, "[robot] joint_speed_deg_s", "wrong-length"),
    ("constraints.C", 0, "[constraints] C", "out-of-range"),
    # the motion limits of every axis (docs/cell-file.md)
    ("robot.joint_accel_deg_s2", [450] * 5, "[robot] joint_accel_deg_s2", "wrong-length"),
    (
        "robot.joint_accel_deg_s2",
        [450, 450, 450, -1, 450, 450],
        "[robot] joint_accel_deg_s2[3]",
        "out-of-range",
    ),
    ("robot.joint_accel_deg_s2", [450] * 5 + [0], "[robot] joint_accel_deg_s2[5]", "out-of-range"),
    (
        "robot.joint_accel_deg_s2",
        [450] * 5 + ["fast"],
        "[robot] joint_accel_deg_s2[5]",
        "wrong-type",
    ),
    ("robot.joint_accel_deg_s2", [math.inf] * 6, "[robot] joint_accel_deg_s2[0]", "not-finite"),
    ("process.speed_min", 0, "[process] speed_min", "out-of-range"),
    ("process.speed_min", -1, "[process] speed_min", "out-of-range"),
    ("process.speed_min", 10.5, "[process] speed_min", "out-of-range"),
    ("process.speed_min", "5 mm/s", "[process] speed_min", "wrong-type"),
    ("process.speed_min", math.nan, "[process] speed_min", "not-finite"),
    ("track.speed", 0, "[track] speed", "out-of-range"),
    ("track.speed", -1000, "[track] speed", "out-of-range"),
    ("track.speed", "1 m/s", "[track] speed", "wrong-type"),
    ("track.accel", 0, "[track] accel", "out-of-range"),
    ("track.accel", math.nan, "[track] accel", "not-finite"),
    ("track.velocity", 1000, "[track] velocity", "unknown-key"),
    ("table.joint_limits_deg", [[-135, 135]] * 2, "[table] joint_limits_deg", "wrong-length"),
    (
        "table.joint_limits_deg",
        [[-135, 135], [10, -10], [-720, 720]],
        "[table] joint_limits_deg[1]",
        "bad-interval",
    ),
    (
        "table.joint_limits_deg",
        [[-135, 135], [-135, 135], [0, 0]],
        "[table] joint_limits_deg[2]",
        "bad-interval",
    ),
    (
        "table.joint_limits_deg",
        [[-135, 135], [-135, 135], [-720]],
        "[table] joint_limits_deg[2]",
        "wrong-length",
    ),
    (
        "table.joint_limits_deg",
        [[10, 20], [-135, 135], [-720, 720]],
        "[table] fixed.1",
        "out-of-range",
    ),
    ("table.joint_speed_deg_s", [90, 90], "[table] joint_speed_deg_s", "wrong-length"),
    ("table.joint_speed_deg_s", [90, 0, 180], "[table] joint_speed_deg_s[1]", "out-of-range"),
    ("table.joint_accel_deg_s2", [225] * 4, "[table] joint_accel_deg_s2", "wrong-length"),
    ("table.joint_accel_deg_s2", [225, 225, -5], "[table] joint_accel_deg_s2[2]", "out-of-range"),
    ("table.fixed", {"1": 136}, "[table] fixed.1", "out-of-range"),
    ("table.joint_limit_deg", [], "[table] joint_limit_deg", "unknown-key"),
    ("constraints.C", "big", "[constraints] C", "wrong-type"),
]


@pytest.mark.parametrize(
    ("path", "value", "where", "code"), RULES, ids=[f"{rule[0]}-{rule[3]}" for rule in RULES]
)
def test_every_rule_names_its_key(path: str, value: Any, where: str, code: str) -> None:
    err = error_of(with_value(path, value))
    assert err.code == code, str(err)
    assert str(err).startswith(f"cell.toml: {where}: "), str(err)
    assert isinstance(err, WeldgenError)
    assert err.exit_code == 2


@pytest.mark.parametrize("path", ["part.surface", "seam.r", "seam.alpha", "seam.z", "seam.lam"])
def test_required_keys(path: str) -> None:
    err = error_of(without(path))
    assert err.code == "missing-key"
    assert err.key == path
    assert format_key(path) in str(err)


def test_missing_sections_mean_missing_required_keys() -> None:
    assert error_of({}).key == "part.surface"
    assert error_of({"part": MINIMAL["part"]}).key == "seam.r"


def test_not_a_mapping_at_all() -> None:
    err = error_of([1, 2])
    assert err.code == "not-a-table"
    assert str(err) == "cell.toml: expected a table, got array [1, 2]"


def test_unit_vector_message_matches_the_brief() -> None:
    err = error_of(with_value("track.axis", [0, 2, 0]))
    assert str(err) == "cell.toml: [track] axis: must be a unit vector, got [0, 2, 0] (length 2)"
    assert "(length 0)" in str(error_of(with_value("track.axis", [0, 0, 0])))


def test_suggestions_for_misspelt_names() -> None:
    assert "did you mean [robot]?" in str(error_of(with_value("rbot", {})))
    assert "did you mean `axis`?" in str(error_of(with_value("track.axes", [0, 1, 0])))
    degrees = str(error_of(with_value("torch.beta1", 15)))
    assert "did you mean `beta1_deg`? angles in the cell file are in degrees" in degrees
    assert "did you mean `rpy_deg`?" in str(error_of(with_value("robot.tool.rpy", [0, 0, 0])))
    model = str(error_of(with_value("robot.model", "wv16")))
    assert "did you mean `wv15`?" in model
    assert "built-in models are wv15" in model


def test_wrong_type_names_expected_and_got() -> None:
    err = error_of(with_value("torch.stickout", True))
    assert err.problem == "expected a number, got boolean true"
    err = error_of(with_value("track.limits", "wide"))
    assert err.problem == 'expected an array of 2 numbers, got string "wide"'


def test_model_and_dh_together() -> None:
    data = with_value("robot", {"model": "wv15", "dh": SIX_ROWS})
    err = error_of(data)
    assert err.code == "model-and-dh"
    assert str(err) == "cell.toml: [robot] dh: give either model or dh, not both"


def test_expression_errors_carry_key_and_source() -> None:
    err = error_of(with_value("seam.r", "lam + sinn(lam)"))
    assert isinstance(err, ExpressionError)
    assert err.key == "seam.r"
    assert err.source == "cell.toml"
    assert str(err).startswith("cell.toml: [seam] r: unknown function `sinn` at column 7")


def test_default_source_is_named() -> None:
    with pytest.raises(CellError) as info:
        parse_cell(with_value("torch.stickout", -1))
    assert str(info.value) == "<cell>: [torch] stickout: must be >= 0 mm, got -1"


# -- files --------------------------------------------------------------------------------


def test_load_cell_from_a_file(tmp_path: Path) -> None:
    path = tmp_path / "cell.toml"
    path.write_text(EXAMPLE_TOML, encoding="utf-8")
    cell = load_cell(path)
    assert isinstance(cell, Cell)
    assert cell.source == str(path)
    assert cell.constraints.theta5 is True


def test_load_cell_errors_name_the_file(tmp_path: Path) -> None:
    path = tmp_path / "cell.toml"
    path.write_text(EXAMPLE_TOML.replace("axis = [0, 1, 0]", "axis = [0, 2, 0]"))
    with pytest.raises(CellError) as info:
        load_cell(path)
    assert str(info.value) == (
        f"{path}: [track] axis: must be a unit vector, got [0, 2, 0] (length 2)"
    )


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(CellError) as info:
        load_cell(tmp_path / "nope.toml")
    assert info.value.code == "file-unreadable"
    assert str(info.value) == (
        f"{tmp_path / 'nope.toml'}: cannot read the cell file (No such file or directory)"
    )
    with pytest.raises(CellError) as info:
        load_cell(tmp_path)
    assert info.value.code == "file-unreadable"


def test_toml_syntax_error_gives_line_and_column(tmp_path: Path) -> None:
    path = tmp_path / "cell.toml"
    path.write_text('[part]\nsurface = "r - 100"\n[seam]\nr = \n')
    with pytest.raises(CellError) as info:
        load_cell(path)
    assert info.value.code == "toml-syntax"
    assert re.search(r"TOML syntax error: .*\(at line 4, column 5\)", str(info.value))
    assert str(info.value).startswith(f"{path}: ")


def test_non_utf8_file(tmp_path: Path) -> None:
    path = tmp_path / "cell.toml"
    path.write_bytes(b'[part]\nsurface = "r \xff"\n')
    with pytest.raises(CellError) as info:
        load_cell(path)
    assert info.value.code == "file-encoding"


def test_toml_nan_and_inf_are_refused() -> None:
    text = EXAMPLE_TOML.replace("stickout = 15 ", "stickout = nan ")
    with pytest.raises(CellError) as info:
        loads_cell(text, source="cell.toml")
    assert str(info.value) == "cell.toml: [torch] stickout: must be a finite number, got nan"
    text = EXAMPLE_TOML.replace("limits = [-2000, 2000]", "limits = [-inf, 2000]")
    with pytest.raises(CellError, match=r"\[track\] limits\[0\]: must be a finite number"):
        loads_cell(text)


def test_toml_fixed_table_with_bare_integer_keys() -> None:
    text = EXAMPLE_TOML.replace("# fixed = { 1 = 0.0 }", "fixed = { 1 = 12.5 }")
    assert dict(loads_cell(text).table.fixed) == {1: math.radians(12.5)}


# -- errors and documentation ---------------------------------------------------------


def test_errors_format_and_pickle() -> None:
    err = CellError("robot.dh[3]", "bad row", source="cell.toml", code="wrong-length")
    assert str(err) == "cell.toml: [robot] dh[3]: bad row"
    assert str(CellError("", "cannot read")) == "cannot read"
    assert str(CellError("robot", "x")) == "[robot]: x"
    again = pickle.loads(pickle.dumps(err))
    assert (again.key, again.problem, again.source, again.code) == (
        "robot.dh[3]",
        "bad row",
        "cell.toml",
        "wrong-length",
    )
    assert issubclass(ExpressionError, CellError)
    assert WeldgenError.exit_code == 2


def test_every_message_code_is_documented() -> None:
    text = DOCS.read_text(encoding="utf-8")
    documented = set(re.findall(r"^#### `([a-z0-9-]+)`", text, flags=re.MULTILINE))
    assert documented == set(MESSAGES)


# ------------------------------------------------------------ Cartesian forms

CARTESIAN: dict[str, Any] = {
    "part": {"surface": "x + z"},
    "seam": {"x": "0", "y": "lam", "z": "0", "lam": [-200, 200]},
}


def test_cartesian_surface_and_seam() -> None:
    cell = parse_cell(CARTESIAN)
    x = sympy.Symbol("x", real=True)
    assert (cell.part.coords, cell.seam.coords) == ("cartesian", "cartesian")
    assert cell.part.surface == x + z
    assert cell.seam.names == ("x", "y", "z")
    assert cell.seam.texts == ("0", "lam", "0")
    assert cell.seam.exprs == (0, lam, 0)
    assert cell.seam.point_exprs == (0, lam, 0)
    assert cell.seam.z == 0 and cell.seam.z_text == "0"
    for name in ("r", "alpha", "r_text", "alpha_text"):
        with pytest.raises(AttributeError, match=f"Seam.{name}: this seam is cartesian"):
            getattr(cell.seam, name)


def test_cylindrical_seam_keeps_its_attributes_and_gives_its_point() -> None:
    seam = parse_cell(MINIMAL).seam
    assert seam.coords == "cylindrical" and seam.names == ("r", "alpha", "z")
    assert (seam.r, seam.alpha, seam.z) == seam.exprs
    assert seam.point_exprs[0] == seam.r * sympy.cos(seam.alpha)
    assert seam.point_exprs[1] == seam.r * sympy.sin(seam.alpha)


@pytest.mark.parametrize(
    ("surface", "coords"),
    [("r - 100", "cylindrical"), ("alpha - z/100", "cylindrical"), ("sqrt(x**2 + y**2) - 100",
     "cartesian"), ("y", "cartesian"), ("z", "cartesian"), ("z - 1 + 0*r", "cartesian")],
)  # fmt: skip
def test_the_surface_form_follows_from_its_variables(surface: str, coords: str) -> None:
    assert parse_cell(with_value("part.surface", surface)).part.coords == coords


@pytest.mark.parametrize(
    ("surface", "found"), [("r - x", "(r) with Cartesian ones (x)"),
                           ("alpha*y + r - z", "(r, alpha) with Cartesian ones (y)")],
)  # fmt: skip
def test_a_surface_mixing_the_forms_is_refused(surface: str, found: str) -> None:
    err = error_of(with_value("part.surface", surface))
    assert err.code == "surface-mixed-coordinates"
    assert err.key == "part.surface"
    assert found in str(err) and "write it in one form" in str(err)


@pytest.mark.parametrize(("extra", "key"), [({"x": "lam"}, "seam.x"), ({"y": "1"}, "seam.y")])
def test_a_seam_mixing_the_forms_is_refused(extra: dict[str, str], key: str) -> None:
    data = copy.deepcopy(MINIMAL)
    data["seam"].update(extra)
    err = error_of(data)
    assert err.code == "seam-mixed-coordinates"
    assert err.key == key
    assert "cylindrical keys (r, alpha) with Cartesian keys" in str(err)


@pytest.mark.parametrize(
    ("keys", "missing", "form"),
    [(("x", "z"), "seam.y", "Cartesian seam needs x, y and z"),
     (("y", "z"), "seam.x", "Cartesian seam needs x, y and z"),
     (("x", "y"), "seam.z", "height"),
     (("r", "z"), "seam.alpha", "cylindrical seam needs r, alpha and z"),
     (("z",), "seam.r", "or x, y, z (Cartesian)")],
)  # fmt: skip
def test_an_incomplete_seam_names_its_form(keys: tuple[str, ...], missing: str, form: str) -> None:
    given = {**MINIMAL["seam"], **CARTESIAN["seam"]}
    seam = {k: given[k] for k in keys} | {"lam": [0, 1]}
    err = error_of({"part": CARTESIAN["part"], "seam": seam})
    assert (err.code, err.key) == ("missing-key", missing)
    assert form in str(err)


def test_unknown_seam_key_hints_both_forms() -> None:
    err = error_of(with_value("seam.xx", "lam", CARTESIAN))
    assert err.code == "unknown-key"
    assert "r, alpha, x, y, z, lam" in str(err)


def test_cartesian_cell_json_round_trip(tmp_path: Path) -> None:
    doc = parse_cell(CARTESIAN).to_json_dict(version="1", backend="c")
    # the seam's bounding box x = 0, y = -200 .. 200, z = 0, grown by 100 mm
    extent = [[-100.0, 100.0], [-300.0, 300.0], [-100.0, 100.0]]
    assert doc["part"] == {"surface": "x + z", "extent": extent}
    assert doc["seam"] == {"x": "0", "y": "lam", "z": "0", "lam": [-200.0, 200.0]}
    again = parse_cell({"part": doc["part"], "seam": doc["seam"]})
    assert again.seam.exprs == parse_cell(CARTESIAN).seam.exprs
    assert again.to_json_dict(version="1", backend="c") == doc
    cyl = parse_cell(MINIMAL).to_json_dict(version="1", backend="c")["seam"]
    assert list(cyl) == ["r", "alpha", "z", "lam"]
