"""The clearance check's cost per sample on the examples, and its share of the plan, in
one run.

Run with ``make bench``; writes ``benchmarks/results_clearance.json``. For every example
(the poor layout, which collides, planned with collisions allowed): the plan without the
clearance stage (:func:`weldgen.planning.coordinator.plan`, ``clearance=False``), the
bodies (:func:`weldgen.clearance.bodies.cell_bodies`, the part solid cached as in a plan),
the frames (:func:`weldgen.clearance.frames.body_frames`) and the check
(:func:`weldgen.clearance.check.check_clearance`), each the median of ``REPEATS`` after a
warm-up, in the same process; the ratio ``(frames + check) / plan``. The goal (issue 18,
item 7): at most 20 us per sample on one core for the check.

``--quick``: one repeat of the skewed pipe (the smoke test), nothing written.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

from weldgen.cell import load_cell
from weldgen.clearance.bodies import cell_bodies
from weldgen.clearance.check import check_clearance
from weldgen.clearance.frames import body_frames
from weldgen.planning.coordinator import plan

ROOT = Path(__file__).resolve().parent.parent
OUT = Path(__file__).with_name("results_clearance.json")
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))
REPEATS = 5
GOAL_US = 20.0


def _sig(x: float) -> float:
    return float(f"{x:.3g}")


def _median_s(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def one(path: Path, repeats: int) -> dict:
    """The timings of one example (see the module docstring)."""
    cell = load_cell(path)
    options = {"backend": "c", "clearance": False, "allow_over_limits": True}
    result = plan(cell, **options)
    n = len(result.track_d)
    t_plan = _median_s(lambda: plan(cell, **options), repeats)
    args = (cell, result.weld.table_q, result.track_d, result.q)
    bodies = cell_bodies(cell)
    t_bodies = _median_s(lambda: cell_bodies(cell), repeats)
    t_frames = _median_s(lambda: body_frames(*args), repeats)
    frames = body_frames(*args)
    t_check = _median_s(lambda: check_clearance(bodies, frames), repeats)
    clearance = check_clearance(bodies, frames)
    per = 1e6 / n
    k = int(clearance.minimum.argmin())
    return {
        "samples": n,
        "pairs": len(clearance.pairs),
        "us_per_sample": {
            "plan_without_clearance": _sig(t_plan * per),
            "bodies": _sig(t_bodies * per),
            "frames": _sig(t_frames * per),
            "check": _sig(t_check * per),
        },
        "check_over_plan": _sig((t_frames + t_check) / t_plan),
        "minimum_mm": _sig(float(clearance.minimum[k])),
        "closest_pair": list(clearance.pairs[int(clearance.closest[k])]),
        "too_close_samples": int(clearance.too_close.sum()),
    }


def run(repeats: int, paths: list[Path]) -> dict:
    return {
        "repeats": repeats,
        "machine": {"arch": platform.machine(), "cpus": os.cpu_count()},
        "goal_us_per_sample": GOAL_US,
        "examples": {p.name: one(p, repeats) for p in paths},
    }


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repeat, nothing written")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    if args.quick:
        result = run(1, [ROOT / "examples" / "skewed_pipe.toml"])
    else:
        result = run(REPEATS, EXAMPLES)
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()
