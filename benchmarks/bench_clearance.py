"""The clearance check's cost per sample, and its share of the whole plan, in one run.

Run with ``make bench``; writes ``benchmarks/results_clearance.json``. The cell is
``examples/skewed_pipe.toml`` (1094 samples at 2 mm). :func:`weldgen.planning.coordinator.plan`
is timed (median of ``REPEATS`` after a warm-up), then, on its result, the frames
(:func:`weldgen.clearance.frames.body_frames`) and the check
(:func:`weldgen.clearance.check.check_clearance`), each the median of ``REPEATS``; the
ratio ``(frames + check) / plan`` is measured in the same process. The goal (issue 18,
item 7): at most 20 us per sample on one core for the check.

The bodies: :func:`weldgen.clearance.bodies.cell_bodies` where it exists; until then a
stand-in set built here (``stand_in_bodies``: the WV15's links as capsules along its DH
chain, the torch as a cylinder, the track, the table's base and top as boxes and a
cylinder, about 30 pairs, of which those clear along the plan are kept) and a stand-in
part solid (the example's surface of revolution with its exact distance, ``StandInPipe``).
The JSON says which was used, and how many part-solid points the check evaluated.

``--quick``: one repeat (the smoke test), nothing written.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from weldgen.cell import load_cell
from weldgen.clearance.check import check_clearance
from weldgen.clearance.frames import body_frames
from weldgen.clearance.shapes import Bodies, Body, Box, Capsule, Cylinder, Mesh
from weldgen.planning.coordinator import plan

ROOT = Path(__file__).resolve().parent.parent
OUT = Path(__file__).with_name("results_clearance.json")
CELL = ROOT / "examples" / "skewed_pipe.toml"
REPEATS = 21
GOAL_US = 20.0


def _sig(x: float) -> float:
    return float(f"{x:.3g}")


class StandInPipe:
    """A stand-in for the example's part: the solid ``r < g(z) = 100 + (z - 1000)^2 / 100^2``
    (Part frame, mm) cut to ``0 <= z <= 2000``. The distance to the surface of revolution
    is exact (the nearest point of the profile, Newton on its cubic); the cut takes the
    larger of that and the end planes' signed distances, a lower bound of the true one."""

    source = "stand-in: r < 100 + (z - 1000)^2/100^2, 0 <= z <= 2000 (Part frame)"
    accuracy = 0.0
    extent = np.array([[-200.0, 200.0], [-200.0, 200.0], [0.0, 2000.0]])
    mesh = Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    calls = 0
    points = 0

    def signed_distance(self, points: np.ndarray, band: float) -> np.ndarray:
        StandInPipe.calls += 1
        StandInPipe.points += len(points)
        rho = np.hypot(points[:, 0], points[:, 1])
        u0 = points[:, 2] - 1000.0
        # nearest profile point (g(u), u): 2e-8 u^3 + (1 - 2e-4 (rho - 100)) u = u0
        a, b = 2e-8, 1.0 - 2e-4 * (rho - 100.0)
        u = u0.copy()
        for _ in range(6):
            u -= (a * u**3 + b * u - u0) / (3 * a * u**2 + b)
        side = np.hypot(rho - (100.0 + u * u / 1e4), u - u0)
        side = np.where(rho < 100.0 + u0 * u0 / 1e4, -side, side)
        return np.maximum(side, np.abs(u0) - 1000.0)


def _link_capsules(dh: np.ndarray, radii: list[float]) -> list[Body]:
    """Link i (frame arm_i): capsules from frame i-1's origin along z_{i-1} by d, then
    along x_i by a (the DH legs), in frame i coordinates."""
    bodies = []
    for i, ((alpha, a, d, _), r) in enumerate(zip(dh, radii, strict=True)):
        origin_prev = np.array([-a, -d * np.sin(alpha), -d * np.cos(alpha)])
        corner = np.array([-a, 0.0, 0.0])
        shapes = []
        if abs(d) > 0:
            shapes.append(Capsule(origin_prev, corner, r))
        if abs(a) > 0:
            shapes.append(Capsule(corner, np.zeros(3), r))
        if not shapes:
            shapes.append(Capsule(np.zeros(3), np.array([0.0, 0.0, -r]), r))
        bodies.append(Body(f"arm_link{i + 1}", "arm", f"arm{i + 1}", tuple(shapes), "stand-in"))
    return bodies


def stand_in_bodies(cell) -> Bodies:
    """A stand-in for the cell's bodies (module docstring)."""
    links = _link_capsules(np.asarray(cell.robot.dh), [150.0, 120.0, 100.0, 90.0, 70.0, 60.0])
    tip = np.asarray(cell.robot.tool)[:3, 3]
    torch_pose = np.eye(4)
    torch_pose[:3, 3] = 0.5 * tip
    torch = Body("torch", "torch", "arm6", (Cylinder(torch_pose, 15.0, 0.5 * tip[2]),))
    track = Body(
        "track", "track", "world", (Box(_at(0, 0, -100), np.array([250.0, 2300.0, 100.0])),)
    )
    base = Body("arm_base", "arm", "track", (Cylinder(_at(0, 0, -300), 250.0, 200.0),))
    k = cell.table.n_joints
    table_base = Body(
        "table_base", "table", "world", (Box(_at(980, 0, 250), np.array([250.0, 250.0, 250.0])),)
    )
    top = Body("table_top", "table", f"table{k}", (Cylinder(_at(0, 0, -250), 250.0, 20.0),))
    bodies = (base, *links, torch, track, table_base, top)
    pairs = [("torch", "part"), *((f"arm_link{i}", "part") for i in range(2, 7))]
    for other in ("table_base", "table_top"):
        pairs += [("torch", other), *((f"arm_link{i}", other) for i in range(2, 7))]
    pairs += [("torch", f"arm_link{i}") for i in range(1, 5)]
    pairs += [("track", f"arm_link{i}") for i in range(3, 7)] + [("track", "torch")]
    pairs += [("arm_base", f"arm_link{i}") for i in range(3, 7)] + [("arm_base", "torch")]
    pairs += [("arm_link2", "arm_link5"), ("arm_link2", "arm_link6")]
    return Bodies(bodies, StandInPipe(), tuple(pairs), margin=10.0)


def _at(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _bodies(cell, frames) -> tuple[Bodies, str]:
    try:
        from weldgen.clearance.bodies import cell_bodies  # type: ignore[import-not-found]
    except ImportError:
        # The stand-in's sizes are guesses: keep the pairs that are clear along this plan
        # (a plan that collides stops), so that the cost is a clear plan's.
        bodies = stand_in_bodies(cell)
        clear = check_clearance(bodies, frames).pair_min > 0
        pairs = tuple(p for p, ok in zip(bodies.pairs, clear, strict=True) if ok)
        return dataclasses.replace(bodies, pairs=pairs), "stand-in"
    return cell_bodies(cell), "cell_bodies"


def _median_s(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run(repeats: int) -> dict:
    cell = load_cell(CELL)
    result = plan(cell, backend="c")
    n = len(result.track_d)
    t_plan = _median_s(lambda: plan(cell, backend="c"), repeats)
    args = (cell, result.weld.table_q_unwrapped, result.track_d, result.q)
    t_frames = _median_s(lambda: body_frames(*args), repeats)
    frames = body_frames(*args)
    bodies, which = _bodies(cell, frames)
    t_check = _median_s(lambda: check_clearance(bodies, frames), repeats)
    StandInPipe.calls = StandInPipe.points = 0
    clearance = check_clearance(bodies, frames)
    per = 1e6 / n
    return {
        "cell": str(CELL.relative_to(ROOT)),
        "bodies": which,
        "samples": n,
        "pairs": len(clearance.pairs),
        "repeats": repeats,
        "machine": {"arch": platform.machine(), "cpus": os.cpu_count()},
        "us_per_sample": {
            "plan": _sig(t_plan * per),
            "frames": _sig(t_frames * per),
            "check": _sig(t_check * per),
        },
        "share_of_plan": _sig((t_frames + t_check) / t_plan),
        "goal_us_per_sample": GOAL_US,
        "part_points_per_sample": _sig(StandInPipe.points / n) if which == "stand-in" else None,
        "pair_min_mm": {
            f"{a}-{b}": _sig(m)
            for (a, b), m in zip(clearance.pairs, clearance.pair_min, strict=True)
        },
    }


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repeat, nothing written")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    result = run(1 if args.quick else REPEATS)
    if not args.quick:
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()
