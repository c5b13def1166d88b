"""Smoke run of ``benchmarks/bench_clearance.py --quick``: the structure of its result and
that the stand-in plan is clear, never a timing."""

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
    assert res["samples"] == 1094 and res["pairs"] >= 20
    assert set(res["us_per_sample"]) == {"plan", "frames", "check"}
    assert all(v > 0 for v in res["us_per_sample"].values())
    assert min(res["pair_min_mm"].values()) > 0
