"""The smooth redundancy resolution's cost against the paper's rule, in one run.

Run with ``make bench``; writes ``benchmarks/results_smooth.json``. The seam is
``examples/skewed_pipe.toml`` at ``[process] spacing = 0.02`` mm (109,348 samples). Step 1
(seam, table, torch) is the same for both methods and is computed once and handed to
:func:`weldgen.planning.coordinator.plan` (``weld=``); each method is then planned
``REPEATS`` times, alternating, after one warm-up each, and the medians compared: the
planner without Step 1 (Steps 2-8, the redundancy stage included) and the whole plan
(Step 1 added). The goal (issue 16): the smooth method at most 2x the paper's.

``--quick``: 2 mm spacing, one repeat (the smoke test).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

from weldgen.cell import loads_cell
from weldgen.planning.coordinator import plan
from weldgen.planning.weld_trajectory import weld_trajectory

ROOT = Path(__file__).resolve().parent.parent
OUT = Path(__file__).with_name("results_smooth.json")
REPEATS = 5
SPACING = 0.02


def _sig(x: float) -> float:
    return float(f"{x:.3g}")


def run(spacing: float, repeats: int) -> dict:
    text = (ROOT / "examples" / "skewed_pipe.toml").read_text()
    assert text.count("spacing = 2\n") == 1
    text = text.replace("spacing = 2\n", f"spacing = {spacing}\n")
    cells = {m: loads_cell(text + f'\n[redundancy]\nmethod = "{m}"\n') for m in ("paper", "smooth")}
    t0 = time.perf_counter()
    weld = weld_trajectory(cells["paper"], backend="c")
    step1 = time.perf_counter() - t0
    seconds: dict[str, list[float]] = {m: [] for m in cells}
    stages: dict[str, dict[str, list[float]]] = {m: {} for m in cells}
    # The paper's rule exceeds the track's limits at this spacing (what the smooth method
    # mends): both plan with the weld-speed check measured but not stopping them.
    for cell in cells.values():
        plan(cell, backend="c", weld=weld, allow_over_limits=True)  # warm-up
    samples = len(weld.s)
    for _ in range(repeats):
        for m, cell in cells.items():
            t = time.perf_counter()
            p = plan(cell, backend="c", weld=weld, allow_over_limits=True)
            seconds[m].append(time.perf_counter() - t)
            for k, v in p.timings.items():
                stages[m].setdefault(k, []).append(v)
    med = {m: statistics.median(v) for m, v in seconds.items()}
    return {
        "cell": "examples/skewed_pipe.toml",
        "spacing_mm": spacing,
        "samples": samples,
        "repeats": repeats,
        "machine": {"arch": platform.machine(), "cpus": os.cpu_count()},
        "step1_s": _sig(step1),
        "steps2_8_s": {m: _sig(v) for m, v in med.items()},
        "stages_s": {
            m: {k: _sig(statistics.median(v)) for k, v in st.items()} for m, st in stages.items()
        },
        "ratio_steps2_8": _sig(med["smooth"] / med["paper"]),
        "ratio_whole_plan": _sig((med["smooth"] + step1) / (med["paper"] + step1)),
        "goal_ratio": 2.0,
    }


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 mm spacing, one repeat")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    result = run(2.0, 1) if args.quick else run(SPACING, REPEATS)
    if not args.quick:
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()
