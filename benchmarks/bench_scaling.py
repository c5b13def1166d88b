"""Scaling of the whole coordinator: plan time and peak memory against the sample count.

The skewed-pipe cell (``examples/skewed_pipe.toml``) is planned with ``[process] spacing``
chosen to give N = 1e2 ... 1e6 samples, each N in a fresh subprocess so that its peak
memory is its own:

* time: ``weldgen.planning.coordinator.plan`` wall time (``time.perf_counter_ns``), after a warm-up
  plan of the same seam at 100 samples in the same process (seam kernels and the C library
  loaded: one-time work, excluded), and the stage times of ``Plan.timings``;
* memory: the peak resident set during the plan minus the resident set just before it (the
  interpreter, the libraries and the warm-up: the baseline). The peak is ``VmHWM`` of
  ``/proc/self/status`` after resetting it (``/proc/self/clear_refs``), where Linux allows,
  else ``resource.getrusage(RUSAGE_SELF).ru_maxrss``; and the ``tracemalloc`` peak of a
  second plan (NumPy reports its buffers to tracemalloc).

The per-sample slopes are least-squares fits ``y = a + b N``; the growth exponents are
fits of ``log y`` on ``log N`` over the largest three N (1 = linear). Also the size of the
generated C sources (``generated/*.c``, bytes) against IKFast's 1.3-2.5 MB for 6-axis arms.

Run: ``python benchmarks/bench_scaling.py [--quick] [--backend c|numpy]``; prints JSON.
"""

from __future__ import annotations

import argparse
import functools
import gc
import json
import os
import re
import resource
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CELL = ROOT / "examples" / "skewed_pipe.toml"
FULL_N = (100, 1_000, 10_000, 100_000, 1_000_000)
QUICK_N = (100, 1_000, 10_000)
IKFAST_BYTES = (1.3e6, 2.5e6)
_SPACING = re.compile(r"^spacing\s*=.*$", re.MULTILINE)


def cell_text(spacing: float) -> str:
    """The skewed-pipe cell file with ``[process] spacing`` set (mm)."""
    text = CELL.read_text()
    if not _SPACING.search(text):
        raise RuntimeError(f"{CELL} has no 'spacing = ...' line")
    return _SPACING.sub(f"spacing = {spacing!r}", text, count=1)


def spacing_for(length: float, n: int) -> float:
    """The spacing (mm) that samples a seam of ``length`` mm at exactly ``n`` points.

    weldgen samples ``floor(L / spacing) + 1`` points; ``L / (n - 0.5)`` lands midway.
    """
    return length / (n - 0.5)


def _status_kib(key: str) -> int | None:
    """A ``VmXXX`` line of ``/proc/self/status`` (KiB), or None where there is none."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


def _reset_peak() -> bool:
    """Reset the peak RSS (VmHWM) of this process (Linux >= 4.0); False if impossible."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def _peak_since_reset() -> tuple[int, int, str]:
    """``(rss_now, peak, how)`` in bytes: VmRSS and VmHWM after a reset where possible,
    else ``ru_maxrss`` (the process's lifetime peak, so a warm-up may hide the plan's)."""
    rss, hwm = _status_kib("VmRSS"), _status_kib("VmHWM")
    if rss is not None and hwm is not None:
        return rss * 1024, hwm * 1024, "VmHWM"
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: KiB
    return peak, peak, "ru_maxrss"


def child(n: int, length: float, backend: str) -> dict:
    """Plan the seam at ``n`` samples in this (fresh) process; time and memory."""
    from weldgen.cell import loads_cell
    from weldgen.planning.coordinator import plan

    # Plan anyway where an axis cannot follow the weld speed: the paper's per-sample track
    # exceeds the track's acceleration limit at a case switch at fine spacings, and the poor
    # layout at every spacing (docs/examples.md); the benchmarks time the planner, check or not.
    plan = functools.partial(plan, allow_over_limits=True)

    plan(loads_cell(cell_text(spacing_for(length, 100)), str(CELL)), backend=backend)
    cell = loads_cell(cell_text(spacing_for(length, n)), str(CELL))
    gc.collect()
    reset = _reset_peak()
    base, _, how = _peak_since_reset()
    t0 = time.perf_counter_ns()
    result = plan(cell, backend=backend)
    seconds = (time.perf_counter_ns() - t0) * 1e-9
    _, peak, _ = _peak_since_reset()
    rss = peak - base
    samples = len(result.track_d)
    timings = dict(result.timings)
    del result
    tracemalloc.start()
    plan(cell, backend=backend)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return {
        "n": samples,
        "seconds": seconds,
        "us_per_sample": seconds / samples * 1e6,
        "stages_s": timings,
        "rss_delta_bytes": rss,
        "rss_method": how if reset else "ru_maxrss (lifetime peak)",
        "tracemalloc_peak_bytes": peak,
    }


def seam_length() -> float:
    """Nominal length of the skewed-pipe seam (mm), by Step 1 at the default spacing."""
    from weldgen.cell import load_cell
    from weldgen.planning.weld_trajectory import weld_trajectory

    return float(weld_trajectory(load_cell(CELL)).length)


def _fit(ns: list[float], ys: list[float]) -> dict:
    import numpy as np

    x, y = np.asarray(ns, dtype=float), np.asarray(ys, dtype=float)
    b, a = np.polyfit(x, y, 1)
    top = slice(max(0, len(x) - 3), len(x))
    xt, yt = x[top], y[top]
    keep = yt > 0  # ru_maxrss may not rise at all for the smallest N
    exponent = np.polyfit(np.log(xt[keep]), np.log(yt[keep]), 1)[0] if keep.sum() >= 2 else None
    return {
        "intercept": float(a),
        "per_sample": float(b),
        "exponent_top3": None if exponent is None else float(exponent),
    }


def generated_c_size() -> dict:
    """Bytes of the generated C sources (and headers) against IKFast's 1.3-2.5 MB."""
    gen = ROOT / "generated"
    c = {p.name: p.stat().st_size for p in sorted(gen.glob("*.c"))}
    h = sum(p.stat().st_size for p in gen.glob("*.h"))
    total = sum(c.values())
    return {
        "files": c,
        "c_bytes": total,
        "h_bytes": h,
        "ikfast_bytes": list(IKFAST_BYTES),
        "fraction_of_ikfast_low": total / IKFAST_BYTES[0],
    }


def run(ns: tuple[int, ...], backend: str = "c", length: float | None = None) -> dict:
    """Every N in its own subprocess; the fits and the C source size."""
    length = seam_length() if length is None else length
    rows = []
    for n in ns:
        out = subprocess.run(
            [sys.executable, __file__, "--child", str(n), "--length", repr(length),
             "--backend", backend],
            capture_output=True, text=True, check=False, env=dict(os.environ),
        )  # fmt: skip
        if out.returncode != 0:
            rows.append({"n": n, "error": out.stderr.strip().splitlines()[-1:]})
            continue
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    good = [r for r in rows if "error" not in r]
    fits = {}
    if len(good) >= 2:
        ns_ok = [r["n"] for r in good]
        fits = {
            "time_s": _fit(ns_ok, [r["seconds"] for r in good]),
            "rss_bytes": _fit(ns_ok, [r["rss_delta_bytes"] for r in good]),
            "tracemalloc_bytes": _fit(ns_ok, [r["tracemalloc_peak_bytes"] for r in good]),
        }
    return {
        "cell": str(CELL.relative_to(ROOT)),
        "backend": backend,
        "seam_length_mm": length,
        "rows": rows,
        "fits": fits,
        "generated_c": generated_c_size(),
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 1e2 .. 1e4 only")
    ap.add_argument("--backend", choices=("c", "numpy"), default="c")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--length", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(child(args.child, args.length, args.backend)))
        return
    print(json.dumps(run(QUICK_N if args.quick else FULL_N, args.backend), indent=1))


if __name__ == "__main__":
    main()
