"""The checks of the seam kernels' frames (weldgen.planning.seam.check_seam_frames) and their
block-wise screen in sample_seam (weldgen.planning.seam._checked_frames): the same errors, with
the same messages, as the full check of every sample."""

from __future__ import annotations

import numpy as np
import pytest

import weldgen.planning.seam as seam
from weldgen.errors import GeometryError
from weldgen.planning.seam import FRAME_TOL, SURFACE_TOL, check_seam_frames


def helix_frame(lam: np.ndarray) -> tuple[np.ndarray, ...]:
    """``seam_frame`` outputs of a helix on the cylinder r = 50 (a valid frame)."""
    r, alpha, z = np.full_like(lam, 50.0), lam, 20.0 * lam
    cyl = np.stack([r, alpha, z], -1)
    P = np.stack([r * np.cos(alpha), r * np.sin(alpha), z], -1)
    a = np.stack([np.cos(alpha), np.sin(alpha), 0 * lam], -1)
    o = np.stack([-50 * np.sin(alpha), 50 * np.cos(alpha), np.full_like(lam, 20.0)], -1)
    speed = np.linalg.norm(o, axis=-1)
    o = o / speed[:, None]
    R = np.stack([np.cross(o, a), o, a], -1)
    return cyl, P, R, speed, 0 * lam, np.ones_like(lam), speed**2


class FakeLib:
    """A stand-in for the seam kernels: ``seam_frame`` with ``out=``, and faults."""

    def __init__(self, faults=()):
        self.faults = faults

    def seam_frame(self, lam, out=None):
        frame = list(helix_frame(lam))
        for output, at, value in self.faults:
            hit = np.flatnonzero(np.isin(lam, at))
            if hit.size:
                frame[output][hit] = value
        if out is None:
            return tuple(frame)
        for buf, value in zip(out, frame, strict=True):
            buf[...] = value
        return out


LAM = np.linspace(0.0, 6.0, 101)
# (output, lam, value): each a fault of one of check_seam_frames's errors, some twice
FAULTS = {
    "nan P": [(1, LAM[37], np.nan)],
    "inf speed": [(3, LAM[90], np.inf)],
    "nan R": [(2, LAM[12], np.nan)],
    "-inf cyl": [(0, LAM[5], -np.inf)],
    "gradient": [(5, LAM[40], 1e-20), (5, LAM[41], 1e-21)],
    "off surface": [(4, LAM[66], 0.01), (4, LAM[7], 0.002)],
    "just on": [(4, LAM[66], 0.999 * SURFACE_TOL)],
    "stops": [(6, LAM[20], 1e-14), (6, LAM[21], 0.0), (6, LAM[80], 0.0)],
    "normal length": [(2, LAM[55], [[0, 0, 0], [0, 0, 0], [0, 0, 1.0 + 3 * FRAME_TOL]])],
    "tangent length": [(2, LAM[99], [[1, 0, 0], [0, 0.5, 0], [0, 0, 1]])],
    "margin": [(2, LAM[3], [[1, 0, 0], [0, 1, 0], [0, 0, 1 + 0.995 * FRAME_TOL]])],
    "two kinds": [(1, LAM[70], np.nan), (5, LAM[10], 0.0)],
    "huge but finite": [(1, LAM[50], 1e300), (1, LAM[51], 1e300)],
    "sum overflows": [(1, LAM[50], 1.5e308), (1, LAM[51], 1.5e308)],  # the screen cannot tell
}
PASSING = ("just on", "margin", "huge but finite", "sum overflows")


def _outcome(call):
    try:
        call()
    except GeometryError as exc:
        return type(exc), str(exc)
    return None


@pytest.mark.parametrize("name", sorted(FAULTS))
@pytest.mark.parametrize("block", [1, 7, 64, 4096])
def test_screened_check_raises_what_the_full_check_raises(name, block, monkeypatch):
    lib = FakeLib(FAULTS[name])
    frame = lib.seam_frame(LAM)
    monkeypatch.setattr(seam, "_FRAME_BLOCK", block)
    screened = _outcome(lambda: check_seam_frames(LAM, frame))
    in_blocks = _outcome(lambda: seam._checked_frames(lib, LAM, True))
    monkeypatch.setattr(seam._FrameScreen, "passes", lambda self: False)
    full = _outcome(lambda: check_seam_frames(LAM, frame))
    assert screened == full and in_blocks == full
    assert (full is None) == (name in PASSING)


@pytest.mark.parametrize("block", [1, 7, 4096])
def test_checked_frames_are_the_kernel_outputs(block, monkeypatch):
    monkeypatch.setattr(seam, "_FRAME_BLOCK", block)
    P, R, alpha = seam._checked_frames(FakeLib(), LAM, True)
    cyl, P_ref, R_ref = helix_frame(LAM)[:3]
    assert np.array_equal(P, P_ref) and np.array_equal(R, R_ref)
    assert np.array_equal(alpha, cyl[:, 1])
    assert seam._checked_frames(FakeLib(), LAM, False)[2] is None


def test_a_valid_frame_passes_the_screen():
    screen = seam._FrameScreen()
    screen.add(helix_frame(LAM))
    assert screen.passes()
    empty = seam._FrameScreen()
    empty.add(helix_frame(LAM[:0]))
    assert not empty.passes()  # nothing screened: the full check decides
