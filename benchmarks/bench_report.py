"""Time per sample against the paper's: the whole coordinator per sample, and batch arm IK.

Run with ``make bench``; writes ``benchmarks/report_timing.json`` (checked in), the
figures ``docs/benchmarks.md`` sets beside the paper's "about 4 ms on a 16 MHz 68020".
The derivation package (``generated/``) never reads it.

* ``plan``: :func:`weldgen.planning.coordinator.plan` on ``examples/skewed_pipe.toml`` with the C
  kernels, after one warm-up run (which derives or loads the per-cell seam kernels and
  builds the C library: Step 1's one-time work, excluded); median over repeated runs of
  the total and of each stage of ``Plan.timings``, per sample.
* ``arm_ik``: the batch IK kernel (all eight branches), per pose, as ``bench_arm.py``
  measured it in the same run (``benchmarks/results_arm.json``; not timed again).
* ``wrist``: ``track_eval`` evaluations per sample where the wrist constraint is active
  (``examples/wrist_singularity.toml``), the ``k`` of the paper's Step 6; a count, not a
  timing.

The machine is described without dates or host names: ``platform.machine()`` and the
CPU count.
"""

from __future__ import annotations

import dataclasses
import json
import os
import platform
import statistics
from pathlib import Path

import numpy as np

from weldgen.cell import load_cell
from weldgen.geometry.rigid import rigid_inverse
from weldgen.kernels import library
from weldgen.planning.coordinator import plan
from weldgen.planning.track import CASES, resolve_track
from weldgen.planning.weld_trajectory import weld_trajectory

ROOT = Path(__file__).resolve().parent.parent
OUT = Path(__file__).with_name("report_timing.json")
ARM_RESULTS = Path(__file__).with_name("results_arm.json")  # written by bench_arm.py
PLAN_REPEATS = 21


def _sig(x: float) -> float:
    """Three significant digits (the JSON is for people and for docs/benchmarks.md)."""
    return float(f"{x:.3g}")


def time_plan(cell_path: Path) -> dict:
    cell = load_cell(cell_path)
    warm = plan(cell, backend="c")  # one-time: seam kernels derived or loaded, C built
    n = len(warm.track_d)
    runs = [plan(cell, backend="c") for _ in range(PLAN_REPEATS)]
    totals = [sum(p.timings.values()) for p in runs]
    stages = {k: statistics.median(p.timings[k] for p in runs) for k in warm.timings}
    return {
        "cell": str(cell_path.relative_to(ROOT)),
        "backend": runs[0].backend,
        "samples": n,
        "repeats": PLAN_REPEATS,
        "us_per_sample": {
            "total": _sig(statistics.median(totals) / n * 1e6),
            **{k: _sig(v / n * 1e6) for k, v in stages.items()},
        },
    }


def arm_ik_timing() -> dict:
    """The batch IK figure ``bench_arm.py`` measured in the same ``make bench`` run."""
    if not ARM_RESULTS.exists():
        raise SystemExit(f"{ARM_RESULTS} is missing: run benchmarks/bench_arm.py first")
    arm = json.loads(ARM_RESULTS.read_text())
    return {
        "poses": arm["n"],
        "repeats": arm["repeats"],
        "branches": 8,
        "us_per_pose": _sig(arm["kernels"]["arm_ik"]["c_us_per_pose"]),
    }


class _Counting:
    """A kernel library that counts the points ``track_eval`` is evaluated at."""

    def __init__(self, lib):
        self._lib, self.points = lib, 0

    def __getattr__(self, name):
        return getattr(self._lib, name)

    def track_eval(self, P_w, a_w, d, *rest):
        self.points += np.broadcast(np.asarray(P_w)[..., 0], np.asarray(d)).size
        return self._lib.track_eval(P_w, a_w, d, *rest)


def _track_points(cell) -> tuple[int, int, np.ndarray]:
    weld = weld_trajectory(cell, backend="c")
    O_T_6 = weld.O_T_tool @ rigid_inverse(cell.robot.tool)
    P_w = np.ascontiguousarray(O_T_6[:, :3, 3])
    a_w = np.ascontiguousarray(O_T_6[:, :3, 2])
    lib = _Counting(library("c"))
    res = resolve_track(cell, P_w, a_w, lib, pair=0)
    return lib.points, len(P_w), np.asarray(res.case)


def count_wrist_iterations(cell_path: Path) -> dict:
    cell = load_cell(cell_path)
    on, n, case = _track_points(cell)
    free = dataclasses.replace(cell.constraints, theta5=False)
    off, _, _ = _track_points(dataclasses.replace(cell, constraints=free))
    active = int((case == CASES.index("q5")).sum())
    # with the constraint: one check per sample (n points) plus the iteration
    per_active = (on - off - n) / active if active else 0.0
    return {
        "cell": str(cell_path.relative_to(ROOT)),
        "samples": n,
        "active_samples": active,
        "track_eval_points_per_active_sample": _sig(per_active),
    }


def main() -> None:
    out = {
        "machine": {"arch": platform.machine(), "cpus": os.cpu_count()},
        "plan": time_plan(ROOT / "examples" / "skewed_pipe.toml"),
        "arm_ik": arm_ik_timing(),
        "wrist": count_wrist_iterations(ROOT / "examples" / "wrist_singularity.toml"),
    }
    OUT.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    p = out["plan"]
    print(
        f"plan ({p['cell']}, {p['samples']} samples): {p['us_per_sample']['total']} us/sample; "
        f"arm_ik: {out['arm_ik']['us_per_pose']} us/pose; "
        f"wrist k = {out['wrist']['track_eval_points_per_active_sample']}"
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
