"""The coordinator's wrist-branch rule against a direct reading of it.

The rule (weldgen.planning.coordinator): at every sample keep the wrist branch whose joints are
nearest (least sum of wrapped steps) the branch kept at the previous sample; start with
the smaller ``|q4|``. The direct version below follows it sample by sample.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from weldgen.planning.coordinator import _wrist_continuity


def _wrap(x: float) -> float:
    return math.remainder(x, 2 * math.pi)


def _direct(pair: np.ndarray) -> np.ndarray:
    n = len(pair)
    out = np.zeros(n, dtype=np.int8)
    out[0] = abs(pair[0, 1, 3]) < abs(pair[0, 0, 3])
    for i in range(1, n):
        prev = pair[i - 1, out[i - 1], 3:]
        cost = [
            sum(abs(_wrap(a - b)) for a, b in zip(pair[i, k, 3:], prev, strict=True))
            for k in (0, 1)
        ]
        keep = int(out[i - 1])
        out[i] = keep if cost[keep] <= cost[1 - keep] else 1 - keep  # a tie keeps the branch
    return out


def _pairs(rng: np.random.Generator, n: int, singular_rate: float) -> tuple[np.ndarray, np.ndarray]:
    walk = np.cumsum(rng.normal(0.0, 0.4, (n, 3)), axis=0)
    q4 = np.angle(np.exp(1j * walk[:, 0]))
    q5 = np.abs(np.angle(np.exp(1j * walk[:, 1])))
    q6 = np.angle(np.exp(1j * walk[:, 2]))
    singular = rng.random(n) < singular_rate
    q4 = np.where(singular, 0.0, q4)
    q5 = np.where(singular, 0.0, q5)
    pair = np.zeros((n, 2, 6))
    pair[:, :, :3] = rng.uniform(-3, 3, (n, 1, 3))
    pair[:, 0, 3:] = np.stack([q4, q5, q6], axis=1)

    def turn(x: np.ndarray) -> np.ndarray:
        return np.where(x > 0, x - np.pi, x + np.pi)

    # The kernel's "-" branch: (q4 +- pi, -q5, q6 +- pi); at the wrist singularity
    # q4 = 0 and q6 carries q4 + q6 in both branches.
    pair[:, 1, 3] = np.where(singular, 0.0, turn(q4))
    pair[:, 1, 4] = -q5
    pair[:, 1, 5] = np.where(singular, q6, turn(q6))
    return pair, singular


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("singular_rate", [0.0, 0.05, 0.5])
def test_wrist_rule_matches_direct_reading(seed: int, singular_rate: float) -> None:
    pair, singular = _pairs(np.random.default_rng(seed), 3000, singular_rate)
    got = _wrist_continuity(pair, singular)
    want = _direct(pair)
    assert got.dtype == np.int8
    np.testing.assert_array_equal(got, want)


def test_empty_and_single() -> None:
    assert _wrist_continuity(np.zeros((0, 2, 6)), np.zeros(0, dtype=bool)).shape == (0,)
    pair, singular = _pairs(np.random.default_rng(9), 1, 0.0)
    np.testing.assert_array_equal(_wrist_continuity(pair, singular), _direct(pair))
