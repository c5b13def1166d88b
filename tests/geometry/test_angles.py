"""weldgen.geometry.angles against direct readings of their definitions (rad)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from weldgen.geometry.angles import unwrap, wrap_angle, wrapped_step


def _unwrap_direct(x: np.ndarray, ref: float | None) -> np.ndarray:
    """Sample by sample: each value moved by whole turns to within pi of the previous."""
    out = np.empty_like(x)
    prev = x[0] if ref is None else ref
    for i, v in enumerate(x):
        out[i] = v + 2 * math.pi * round((prev - v) / (2 * math.pi))
        prev = out[i]
    return out


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("ref", [None, 0.0, 7.5, -20.0])
def test_unwrap_matches_direct_reading(seed: int, ref: float | None) -> None:
    rng = np.random.default_rng(seed)
    x = wrap_angle(np.cumsum(rng.normal(0.0, 1.0, 2000)))
    got = unwrap(x, ref)
    np.testing.assert_allclose(got, _unwrap_direct(x, ref), rtol=0, atol=1e-9)
    steps = np.diff(np.concatenate([[got[0] if ref is None else ref], got]))
    assert np.abs(steps).max() <= math.pi + 1e-12
    turns = (got - x) / (2 * math.pi)
    np.testing.assert_allclose(turns, np.rint(turns), rtol=0, atol=1e-9)


def test_unwrap_columns_and_edges() -> None:
    rng = np.random.default_rng(7)
    x = wrap_angle(np.cumsum(rng.normal(0.0, 1.0, (500, 6)), axis=0))
    got = unwrap(x, np.zeros(6))
    for j in range(6):
        np.testing.assert_allclose(got[:, j], _unwrap_direct(x[:, j], 0.0), rtol=0, atol=1e-9)
    assert unwrap(np.zeros((0, 6))).shape == (0, 6)
    np.testing.assert_array_equal(unwrap(np.array([3.0])), [3.0])
    assert unwrap(np.array([3.0]), 3.0 + 4 * math.pi)[0] == pytest.approx(3.0 + 4 * math.pi)


def test_wrap_and_step() -> None:
    x = np.linspace(-30, 30, 10001)
    w = wrap_angle(x)
    assert (w > -math.pi).all() and (w <= math.pi).all()
    np.testing.assert_allclose(np.cos(w), np.cos(x), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(x), atol=1e-12)
    s = wrapped_step(x)
    assert (np.abs(s) <= math.pi + 1e-15).all()
    np.testing.assert_allclose(np.cos(s), np.cos(x), atol=1e-12)
