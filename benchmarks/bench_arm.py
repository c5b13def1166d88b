"""Arm kernel timings: batch IK (all eight branches) and FK per pose, C vs NumPy.

Run with ``make bench``. Times are medians of repeated batch calls in one process;
the table also gives the ratio NumPy / C measured in the same run.
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import numpy as np

from weldgen.kernels import library

N = 100_000
REPEATS = 15


def _median_time(fn, *args) -> float:
    fn(*args)  # warm up
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (N, 6))
    c, n = library("c"), library("numpy")
    (T,) = c.arm_fk(q)
    rows = {}
    for name, args in {
        "arm_fk": (q,),
        "arm_ik": (T, 1e-9, 1e-12),
        "arm_measures": (T[:, :3, 3], T[:, :3, 2], 1e-9),
    }.items():
        tc = _median_time(getattr(c, name), *args) / N
        tn = _median_time(getattr(n, name), *args) / N
        rows[name] = {
            "c_us_per_pose": tc * 1e6,
            "numpy_us_per_pose": tn * 1e6,
            "numpy_over_c": tn / tc,
        }
    print(f"{N} poses per batch, median of {REPEATS}; {platform.processor() or platform.machine()}")
    print(f"{'kernel':<14}{'C us/pose':>12}{'NumPy us/pose':>15}{'NumPy/C':>10}")
    for name, r in rows.items():
        print(
            f"{name:<14}{r['c_us_per_pose']:>12.3f}{r['numpy_us_per_pose']:>15.3f}{r['numpy_over_c']:>10.1f}"
        )
    out = Path(__file__).with_name("results_arm.json")
    out.write_text(json.dumps({"n": N, "repeats": REPEATS, "kernels": rows}, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
