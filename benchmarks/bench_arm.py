"""Arm kernel timings: batch IK (all eight branches) and FK per pose, C vs NumPy.

Run with ``make bench``. Times are medians of repeated batch calls in one process;
the table also gives the ratio NumPy / C measured in the same run, and the batch IK
timed from C alone (``benchmarks/ik_loop.c`` compiled against ``generated/wg_arm.c`` and
``wg_opw.c`` with the kernel build's flags: no Python, outputs reused; the best of its
repeats). The OPW-class IK (``opw_ik``, parameters and joint map as inputs) is timed
the same ways for the WV15's parameters and for catalogue arms
(``tests/support/arm_catalogue.toml``), beside ``arm_ik`` (the ratio: the issue's
target is 1.5). Writes ``benchmarks/results_arm.json``, which ``bench_report.py`` reads.
"""

from __future__ import annotations

import json
import platform
import shutil
import subprocess
import tempfile
import tomllib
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
CATALOGUE = HERE.parent / "tests" / "support" / "arm_catalogue.toml"
#: The catalogue arms timed with opw_ik (besides the WV15).
OPW_ARMS = ("ABB IRB 2600-12/1.65", "KUKA KR 16-2", "FANUC M-20iA (ARC Mate 120iC)",
            "Yaskawa MH12 / MA1440")  # fmt: skip
#: The WV15 in the OPW class (docs/opw.md): parameters (mm) and joint map (signs, rad).
WV15_OPW = (0.0, 0.0, 0.0, 1000.0, 1000.0, 1000.0, 0.0)
WV15_MAP = (1, -1, -1, 1, 1, 1, 0.0, -np.pi / 2, np.pi / 2, np.pi, 0.0, np.pi)


def opw_arms() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """name -> (OPW parameters, joint map) of the WV15 and :data:`OPW_ARMS`."""
    data = {a["name"]: a for a in tomllib.loads(CATALOGUE.read_text())["arm"]}
    out = {"WV15": (np.array(WV15_OPW), np.array(WV15_MAP))}
    for name in OPW_ARMS:
        a = data[name]
        jmap = np.concatenate([np.array(a["opw_signs"], float), np.radians(a["opw_offsets_deg"])])
        out[name] = (np.array(a["opw"], float), jmap)
    return out


def c_loop_ns_per_pose(arms: dict[str, tuple[np.ndarray, np.ndarray]]) -> dict[str, float] | None:
    """``ik_loop.c``'s best ns per pose: ``arm_ik`` and ``opw_ik`` of each of ``arms``
    (keyed ``opw_ik <name>``), and the on-track IK the planner runs per sample
    (``arm_ik_on_track``, ``opw_ik_on_track <name>``), or None without a C compiler."""
    cc = shutil.which("cc")
    if cc is None:
        return None
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "ik_loop"
        sources = [str(HERE / "ik_loop.c"), *(str(GENERATED / f) for f in ("wg_arm.c", "wg_opw.c"))]
        subprocess.run([cc, *CFLAGS, f"-I{GENERATED}", *sources, "-o", str(exe), "-lm"], check=True)
        params = {
            name: [repr(float(v)) for v in (*prm, *jmap)] for name, (prm, jmap) in arms.items()
        }
        runs = (
            {"arm_ik": []}
            | {f"opw_ik {name}": extra for name, extra in params.items()}
            | {"arm_ik_on_track": ["track"]}
            | {f"opw_ik_on_track {name}": ["track", *extra] for name, extra in params.items()}
        )
        for key, extra in runs.items():
            cmd = [str(exe), str(N), str(REPEATS), *extra]
            out[key] = float(subprocess.run(cmd, check=True, capture_output=True).stdout)
    return out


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
    arms = opw_arms()
    for arm_name, (prm, jmap) in arms.items():
        (T_opw,) = c.opw_fk(q, prm, jmap)
        args = (T_opw, prm, jmap, 1e-9, 1e-12)
        tc = float(np.median(repeat_ns(lambda a=args: c.opw_ik(*a), REPEATS))) / N
        tn = float(np.median(repeat_ns(lambda a=args: n.opw_ik(*a), REPEATS))) / N
        rows[f"opw_ik {arm_name}"] = {
            "c_us_per_pose": tc * 1e-3,
            "numpy_us_per_pose": tn * 1e-3,
            "numpy_over_c": tn / tc,
            "c_over_arm_ik": tc * 1e-3 / rows["arm_ik"]["c_us_per_pose"],
        }
    loops = c_loop_ns_per_pose(arms)
    loop = None if loops is None else loops["arm_ik"]
    print(f"{N} poses per batch, median of {REPEATS}; {platform.processor() or platform.machine()}")
    print(f"{'kernel':<44}{'C us/pose':>12}{'NumPy us/pose':>15}{'NumPy/C':>10}{'C/arm_ik':>10}")
    for name, r in rows.items():
        ratio = f"{r['c_over_arm_ik']:>10.2f}" if "c_over_arm_ik" in r else ""
        print(
            f"{name:<44}{r['c_us_per_pose']:>12.3f}{r['numpy_us_per_pose']:>15.3f}"
            f"{r['numpy_over_c']:>10.1f}{ratio}"
        )
    opw_loop = track_loop = None
    if loops is not None:
        print(f"from C alone (benchmarks/ik_loop.c, best of {REPEATS}), ns/pose:")
        opw_loop, track_loop = {}, {}
        for key, ns in loops.items():
            base = (
                "arm_ik_on_track"
                if key.startswith(("arm_ik_on_track", "opw_ik_on_track"))
                else "arm_ik"
            )
            ratio = ns / loops[base]
            print(f"  {key:<44}{ns:>8.1f}  ({ratio:.2f} x {base})")
            if key.startswith("opw_ik_on_track "):
                track_loop[key.removeprefix("opw_ik_on_track ")] = {
                    "ns_per_pose": ns,
                    "over_arm_ik_on_track": ratio,
                }
            elif key.startswith("opw_ik "):
                opw_loop[key.removeprefix("opw_ik ")] = {"ns_per_pose": ns, "over_arm_ik": ratio}
    result = {
        "n": N,
        "repeats": REPEATS,
        "kernels": rows,
        "arm_ik_c_loop_ns_per_pose": loop,
        "opw_ik_c_loop": opw_loop,
        "arm_ik_on_track_c_loop_ns_per_pose": None if loops is None else loops["arm_ik_on_track"],
        "opw_ik_on_track_c_loop": track_loop,
    }
    OUT.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
