"""Status bits are named once, by the derivation (generated/kernels.json), and the runtime's
``STATUS_*`` constants read them from there; the values are the documented ones
(docs/conventions.md). tests/kernels/test_arm_kernels.py checks, by these names, that each
bit is set at a pose built for it."""

from __future__ import annotations

import pytest

import weldgen.arm as arm
from weldgen.kernels import status_bits
from weldgen.planning import arm as arm_impl
from weldgen.planning import track

#: docs/conventions.md: the IK bits; the track_solve bits of its kernel doc.
DOCUMENTED_IK = {"OUT_OF_REACH": 1, "SHOULDER_SINGULAR": 2, "WRIST_SINGULAR": 4, "ELBOW_FOLDED": 8}
DOCUMENTED_TRACK = {
    "H_OUT_OF_REACH": 1,
    "RHO_OUT_OF_REACH": 2,
    "AXIS_ALONG_Z": 4,
    "AXIS_DEGENERATE": 8,
}


def test_manifest_names_the_documented_bits():
    assert status_bits("arm_ik") == DOCUMENTED_IK
    assert status_bits("arm_ik_on_track") == DOCUMENTED_IK
    assert status_bits("track_solve") == DOCUMENTED_TRACK


def test_runtime_constants_come_from_the_manifest():
    assert DOCUMENTED_IK["OUT_OF_REACH"] == arm.STATUS_OUT_OF_REACH
    assert DOCUMENTED_IK["SHOULDER_SINGULAR"] == arm.STATUS_SHOULDER_SINGULAR
    assert DOCUMENTED_IK["WRIST_SINGULAR"] == arm.STATUS_WRIST_SINGULAR
    assert DOCUMENTED_IK["ELBOW_FOLDED"] == arm.STATUS_ELBOW_FOLDED
    assert DOCUMENTED_IK["OUT_OF_REACH"] | DOCUMENTED_IK["ELBOW_FOLDED"] == arm.STATUS_UNREACHED
    assert DOCUMENTED_TRACK["H_OUT_OF_REACH"] == track.STATUS_NO_TA
    # read from the manifest, not typed again
    assert status_bits("arm_ik") == arm_impl._IK_BITS
    assert status_bits("track_solve") == track._SOLVE_BITS


def test_unknown_kernel_or_output_is_a_clear_key_error():
    with pytest.raises(KeyError, match="no output"):
        status_bits("arm_ik", "H")
    with pytest.raises(KeyError, match="declares no bits"):
        status_bits("arm_ik_on_track", "H")
