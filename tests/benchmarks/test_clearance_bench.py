"""Smoke run of ``benchmarks/bench_clearance.py --quick``: the structure of its result and
that the example's plan clears, never a timing."""

from __future__ import annotations

import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


def test_quick_run():
    sys.path.insert(0, str(BENCH))
    try:
        import bench_clearance
    finally:
        sys.path.remove(str(BENCH))
    res = bench_clearance.main(["--quick"])
    (one,) = res["examples"].values()
    assert one["samples"] == 1094 and one["pairs"] >= 20
    assert set(one["us_per_sample"]) == {"plan_without_clearance", "bodies", "frames", "check"}
    assert all(v > 0 for v in one["us_per_sample"].values())
    assert one["too_close_samples"] == 0 and one["minimum_mm"] > 2.0
    assert one["closest_pair"] == ["torch", "part"]
