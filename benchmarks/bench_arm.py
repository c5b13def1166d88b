"""Arm kernel timings: batch IK (all eight branches) and FK per pose, C vs NumPy.

Run with ``make bench``. Times are medians of repeated batch calls in one process;
the table also gives the ratio NumPy / C measured in the same run, and the batch IK
timed from C alone (``benchmarks/ik_loop.c`` compiled against ``generated/wg_arm.c``
with the kernel build's flags: no Python, outputs reused; the best of its repeats).
Writes ``benchmarks/results_arm.json``, which ``bench_report.py`` reads.
"""

from __future__ import annotations

import json
import platform
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from timing import repeat_ns

from weldgen.kernels import library
from weldgen.kernels._cbuild import CFLAGS

N = 100_000
REPEATS = 15
HERE = Path(__file__).resolve().parent
GENERATED = HERE.parent / "generated"
OUT = HERE / "results_arm.json"


def c_loop_ns_per_pose() -> float | None:
    """``ik_loop.c``'s best ns per pose, or None without a C compiler."""
    cc = shutil.which("cc")
    if cc is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "ik_loop"
        sources = [str(HERE / "ik_loop.c"), str(GENERATED / "wg_arm.c")]
        subprocess.run([cc, *CFLAGS, f"-I{GENERATED}", *sources, "-o", str(exe), "-lm"], check=True)
        out = subprocess.run([str(exe), str(N), str(REPEATS)], check=True, capture_output=True)
    return float(out.stdout)


def main() -> None:
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (N, 6))
    c, n = library("c"), library("numpy")
    T = c.arm_fk(q).T
    rows = {}
    for name, args in {
        "arm_fk": (q,),
        "arm_ik": (T, 1e-9, 1e-12),
        "arm_measures": (T[:, :3, 3], T[:, :3, 2], 1e-9),
    }.items():
        fc, fn = getattr(c, name), getattr(n, name)
        tc = float(np.median(repeat_ns(lambda f=fc, a=args: f(*a), REPEATS))) / N
        tn = float(np.median(repeat_ns(lambda f=fn, a=args: f(*a), REPEATS))) / N
        rows[name] = {
            "c_us_per_pose": tc * 1e-3,
            "numpy_us_per_pose": tn * 1e-3,
            "numpy_over_c": tn / tc,
        }
    loop = c_loop_ns_per_pose()
    print(f"{N} poses per batch, median of {REPEATS}; {platform.processor() or platform.machine()}")
    print(f"{'kernel':<14}{'C us/pose':>12}{'NumPy us/pose':>15}{'NumPy/C':>10}")
    for name, r in rows.items():
        print(
            f"{name:<14}{r['c_us_per_pose']:>12.3f}{r['numpy_us_per_pose']:>15.3f}{r['numpy_over_c']:>10.1f}"
        )
    if loop is not None:
        print(f"arm_ik from C alone (benchmarks/ik_loop.c, best of {REPEATS}): {loop:.1f} ns/pose")
    result = {"n": N, "repeats": REPEATS, "kernels": rows, "arm_ik_c_loop_ns_per_pose": loop}
    OUT.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
