"""body_frames against the tests' own DH kinematics and against the planner's weld
trajectory (the torch tip from the frames is the plan's tool point)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.support import dh_reference as ref
from weldgen.cell import load_cell
from weldgen.clearance.frames import body_frames
from weldgen.clearance.shapes import FRAMES
from weldgen.planning.coordinator import plan

EXAMPLES = ["skewed_pipe.toml", "skewed_pipe_kr16.toml"]


@pytest.fixture(scope="module", params=EXAMPLES)
def planned(request):
    from tests.support.plans import EXAMPLE

    cell = load_cell(EXAMPLE.parent / request.param)
    return cell, plan(cell)


def test_every_frame_is_given(planned):
    cell, p = planned
    frames = body_frames(cell, p.weld.table_q_unwrapped, p.track_d, p.q)
    k = cell.table.n_joints
    want = set(FRAMES) | {f"table{j}" for j in range(1, k + 1)}
    assert set(frames) == want
    n = len(p.track_d)
    assert all(np.asarray(T).shape == (n, 4, 4) for T in frames.values())


def test_against_the_reference_chain(planned):
    cell, p = planned
    frames = body_frames(cell, p.weld.table_q, p.track_d, p.q)
    doc = cell.to_json_dict(version="test", backend="numpy")
    O_T_B = ref.track_pose(doc["track"]["origin"], doc["track"]["axis"], p.track_d)
    np.testing.assert_allclose(frames["track"], O_T_B, atol=1e-9)
    signs = np.asarray(doc["robot"]["joint_sign"], dtype=float)
    dh = np.array(doc["robot"]["dh"], dtype=float)
    for i in range(1, 7):
        T = O_T_B @ ref.chain(signs[:i] * p.q[:, :i], dh[:i])
        np.testing.assert_allclose(frames[f"arm{i}"], T, atol=1e-8)
    table = doc["table"]
    tdh = np.array(table["dh"], dtype=float)
    for j in range(len(tdh) + 1):
        T = np.asarray(table["base"]) @ ref.chain(p.weld.table_q[:, :j], tdh[:j])
        np.testing.assert_allclose(frames[f"table{j}"], T, atol=1e-8)
    part = ref.part_pose(table["base"], tdh, table["part"], p.weld.table_q)
    np.testing.assert_allclose(frames["part"], part, atol=1e-8)


def test_torch_tip_is_the_plans_tool_point(planned):
    cell, p = planned
    frames = body_frames(cell, p.weld.table_q_unwrapped, p.track_d, p.q)
    tip = frames["arm6"] @ np.asarray(cell.robot.tool)
    ok = p.reachable
    np.testing.assert_allclose(tip[ok], p.weld.O_T_tool[ok], atol=1e-6)
    np.testing.assert_allclose(frames["part"], p.weld.O_T_part, atol=1e-6)


def test_free_table_joints_only(planned):
    cell, p = planned
    free = [j - 1 for j in cell.table.free_joints]
    full = body_frames(cell, p.weld.table_q, p.track_d, p.q)
    part = body_frames(cell, p.weld.table_q[:, free], p.track_d, p.q)
    np.testing.assert_allclose(part["part"], full["part"], atol=1e-9)


def test_any_configurations_not_only_a_seam(planned):
    """One sample at 40 track positions: the track frame moves, the table frames do not."""
    cell, p = planned
    d = np.linspace(*cell.track.limits, 40)
    frames = body_frames(cell, np.repeat(p.weld.table_q[:1], 40, 0), d, np.repeat(p.q[:1], 40, 0))
    shift = frames["arm6"][:, :3, 3] - frames["arm6"][:1, :3, 3]
    np.testing.assert_allclose(shift, (d - d[0])[:, None] * cell.track.axis, atol=1e-9)
    np.testing.assert_allclose(frames["part"], frames["part"][:1].repeat(40, 0), atol=1e-12)


def test_bad_inputs(planned):
    cell, p = planned
    n = len(p.track_d)
    with pytest.raises(ValueError, match="q must have shape"):
        body_frames(cell, p.weld.table_q, p.track_d, p.q[:, :5])
    with pytest.raises(ValueError, match="table_q has 1 columns"):
        body_frames(cell, p.weld.table_q[:, :1], p.track_d, p.q)
    q = p.q.copy()
    q[3, 2] = np.nan
    with pytest.raises(ValueError, match=r"q is not finite at samples \[3\]"):
        body_frames(cell, p.weld.table_q, p.track_d, q)
    with pytest.raises(ValueError, match="track_d must have shape"):
        body_frames(cell, p.weld.table_q, p.track_d.reshape(n, 1), p.q)
