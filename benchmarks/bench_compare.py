"""``make bench``: weldgen against the pseudoinverse method and numerical IK libraries.

One process, pinned to one core, BLAS/OpenMP threads set to 1 before NumPy is imported.
Everything is measured on the same chain (``[track]`` + WV15 + ``[robot] tool`` of
``examples/skewed_pipe.toml``, :mod:`chain`) and the same target poses:

* seam: the world torch-tip poses ``O_T_tool`` along the skewed-pipe seam (Step 1,
  :func:`weldgen.planning.weld_trajectory.weld_trajectory`), in seam order (tracking: the previous
  solution seeds the next);
* cold: FK of seeded random joint vectors (track uniform in its limits, arm joints in
  (-pi, pi)), solved from seeded random seeds.

Rows:

1. ``rmrc``: the paper's baseline (eqs. 1-5, :mod:`rmrc`) along the seam, against ours:
   pose drift (mm, deg), forward-and-back repeatability, singularity margins, time/sample.
2. peers (:mod:`peers`): RTB ``ik_LM``/``ik_NR``/``ik_GN`` and Pinocchio CLIK on the 7-axis
   problem (track free) and the 6-axis one (track locked at our coordinator's value,
   targets in B): per-pose time (median, p95), success rate, final error; after checking
   each peer's FK against ours at seeded random joints.
3. ours: the closed-form IK alone (all eight branches; C and NumPy kernels; one pose per
   Python call and batch), and the whole coordinator per sample (``plan``: seam + table +
   track + arm; batch, and one sample per call for Steps 2-7).
4. ratios to the fastest peer that reaches 1e-9 mm, and the issue's goals as
   ``{goal, measured, met}``; 5. scaling (:mod:`bench_scaling`).

Writes ``benchmarks/results.json`` and prints markdown tables. Times are
``time.perf_counter_ns`` after warm-up; per call for scalar calls, per batch divided by its
size for batches. Lengths in mm, angles in rad (deg where a key says so).

Run: ``python benchmarks/bench_compare.py [--quick] [--no-peers] [--no-scaling]
[--out PATH] [--cpu N]``.
"""

from __future__ import annotations

import functools
import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"  # before NumPy is imported: one core means one BLAS thread too

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

import bench_scaling  # noqa: E402
import numpy as np  # noqa: E402
import peers  # noqa: E402
import rmrc  # noqa: E402
from chain import Chain, FloatArray, pose_error  # noqa: E402
from timing import repeat_ns  # noqa: E402

import weldgen  # noqa: E402
import weldgen.arm as arm  # noqa: E402
from weldgen.cell import load_cell, loads_cell  # noqa: E402
from weldgen.geometry.angles import wrap_angle  # noqa: E402
from weldgen.geometry.rigid import rigid_inverse  # noqa: E402
from weldgen.kernels import library  # noqa: E402
from weldgen.planning.coordinator import Plan, plan  # noqa: E402
from weldgen.planning.kinematics import ArmKinematics, arm_kinematics  # noqa: E402
from weldgen.planning.weld_trajectory import WeldTrajectory  # noqa: E402

# Plan anyway where an axis cannot follow the weld speed: the paper's per-sample track
# exceeds the track's acceleration limit at a case switch at fine spacings, and the poor
# layout at every spacing (docs/examples.md); the benchmarks time the planner, check or not.
plan = functools.partial(plan, allow_over_limits=True)

ROOT = Path(__file__).resolve().parent.parent
CELL = ROOT / "examples" / "skewed_pipe.toml"
OUT = Path(__file__).with_name("results.json")
REACH_MM, REACH_RAD = 1e-9, 1e-9  # "reaches 1e-9 mm": position and rotation error bounds
QUALIFY = 0.99  # a peer setting qualifies if this fraction of its poses reaches 1e-9 mm
ANCHORS_US = {"IKFast": 4.0, "OPW": 1.0, "IK-Geo": 1.7, "RTB LM (Panda)": 55.0}


@dataclasses.dataclass(frozen=True)
class Settings:
    """Sizes of one run (``--quick`` makes everything small)."""

    seam_samples: int | None  # None: the whole seam
    cold_poses: int
    batch_poses: int
    batch_repeats: int
    plan_repeats: int
    scalar_plans: int
    rmrc: tuple[tuple[int, float, bool], ...]  # (substeps, gain, feedback)
    scaling: tuple[int, ...]
    fine_spacing: float  # mm: the seam sampled finely, per-sample cost without fixed costs
    fine_repeats: int


FULL = Settings(
    None, 200, 100_000, 15, 11, 200,
    ((1, 0.0, False), (1, rmrc.GAIN, False), (10, rmrc.GAIN, False), (1, rmrc.GAIN, True)),
    bench_scaling.FULL_N, 0.02, 9,
)  # fmt: skip
QUICK = Settings(
    60, 10, 10_000, 3, 3, 20, ((1, 0.0, False), (1, rmrc.GAIN, False)), bench_scaling.QUICK_N,
    0.5, 2,
)  # fmt: skip


# --------------------------------------------------------------------------- timing


def pin_cpu(cpu: int | None) -> int | None:
    """Pin this process (and its children) to one core: ``cpu``, else the last allowed one."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    allowed = sorted(os.sched_getaffinity(0))
    chosen = allowed[-1] if cpu is None else cpu
    os.sched_setaffinity(0, {chosen})
    return chosen


def stats_us(ns: FloatArray, per: int = 1) -> dict[str, float]:
    """Median and 95th percentile of times in ns, per item, in us."""
    us = np.asarray(ns, dtype=float) / per * 1e-3
    return {"median_us": float(np.median(us)), "p95_us": float(np.percentile(us, 95))}


def time_each(fn: Callable, items: list, warm: int = 3) -> FloatArray:
    """``fn(item)`` timed once per item (ns), after ``warm`` untimed calls."""
    for item in items[:warm]:
        fn(item)
    out = np.empty(len(items))
    for k, item in enumerate(items):
        t0 = time.perf_counter_ns()
        fn(item)
        out[k] = time.perf_counter_ns() - t0
    return out


def time_repeated(fn: Callable[[], object], repeats: int) -> FloatArray:
    """``fn()`` timed ``repeats`` times (ns) after one warm-up call."""
    return repeat_ns(fn, repeats)


# --------------------------------------------------------------------------- the problem


@dataclasses.dataclass(frozen=True, eq=False)
class Problem:
    """The chain, our plan of the seam, and every target set (mm, rad)."""

    cell: object
    chain: Chain
    plan: Plan
    q7: FloatArray  # (N, 7) ours along the seam
    seam: FloatArray  # (N, 4, 4) world torch-tip targets
    seam_B: FloatArray  # (N, 4, 4) the same in B at our track position (6-axis problem)
    cold7: FloatArray
    seed7: FloatArray
    cold6: FloatArray
    seed6: FloatArray


def make_problem(settings: Settings, cell_path: Path = CELL) -> Problem:
    cell = load_cell(cell_path)
    if cell.robot.model is None and not cell.robot.is_wv15:
        raise SystemExit(f"{cell_path}: the benchmark needs [robot] model (weldgen models)")
    chain = Chain.from_cell(cell)
    p = plan(cell, backend="c")
    n = settings.seam_samples or len(p.track_d)
    q7 = np.column_stack([p.track_d, p.q])[:n]
    seam = np.asarray(p.weld.O_T_tool)[:n]
    seam_B = rigid_inverse(chain.base(q7[:, 0])) @ seam
    rng = np.random.default_rng(20261213)
    cold_q = chain.random_q7(rng, settings.cold_poses)
    seed7 = chain.random_q7(rng, settings.cold_poses)
    return Problem(
        cell, chain, p, q7, seam, seam_B,
        cold7=chain.fk(cold_q), seed7=seed7,
        cold6=chain.flange_in_base(cold_q[:, 1:]) @ chain.tool, seed6=seed7[:, 1:],
    )  # fmt: skip


def ours_fk7(chain: Chain, kin: ArmKinematics) -> Callable[[FloatArray], FloatArray]:
    """Our FK of the 7-axis chain: ``O_T_B(d)`` (CONTRACT), the arm's kernel FK, tool."""
    return lambda q: chain.base(q[:, 0]) @ kin.fk(q[:, 1:]) @ chain.tool


def ours_fk6(chain: Chain, kin: ArmKinematics) -> Callable[[FloatArray], FloatArray]:
    return lambda q: kin.fk(q) @ chain.tool


def kinematics(pb: Problem, backend: str | None = None) -> ArmKinematics:
    """The cell's arm on its kernels (the WV15's own, or the OPW kernels)."""
    return arm_kinematics(pb.cell.robot, library(backend))


# --------------------------------------------------------------------------- ours


def _ik_error(chain: Chain, T6: FloatArray, q: FloatArray, valid: FloatArray) -> dict:
    """Largest error of every valid branch (benchmark FK) against flange targets ``T6``."""
    dp, dr = pose_error(chain.flange_in_base(q), T6[..., None, :, :])
    ok = valid.astype(bool)
    per_pose = np.where(ok, dp, 0.0).max(axis=-1)
    reach = np.where(ok, (dp <= REACH_MM) & (dr <= REACH_RAD), True).all(axis=-1)
    return {
        "err_mm_median": float(np.median(per_pose)),
        "err_mm_max": float(dp[ok].max(initial=0.0)),
        "err_deg_max": float(np.degrees(dr[ok].max(initial=0.0))),
        "reach_1e9_rate": float(reach.mean()),
        "valid_branches": int(ok.sum()),
    }


def bench_ours_ik(pb: Problem, st: Settings) -> list[dict]:
    """Closed-form IK alone (all eight branches): scalar calls and batches, C and NumPy."""
    tool_inv = rigid_inverse(pb.chain.tool)
    seam6 = pb.seam_B @ tool_inv  # flange targets B_T_6 along the seam
    q_rand = np.random.default_rng(7).uniform(-np.pi, np.pi, (st.batch_poses, 6))
    rand6 = pb.chain.flange_in_base(q_rand)
    rows = []
    for backend in ("c", "numpy"):
        kin = kinematics(pb, backend)

        def ik(T, kin=kin):
            return kin.ik(T, arm.EPS_LEN, arm.EPS_ANG)

        ns = time_each(ik, list(seam6))
        q, status = ik(seam6)
        valid = (status & (arm.STATUS_OUT_OF_REACH | arm.STATUS_ELBOW_FOLDED)) == 0
        rows.append({
            "who": "weldgen", "method": f"arm_ik {backend}", "axes": 6, "mode": "scalar seam",
            "n": len(seam6), **stats_us(ns), **_ik_error(pb.chain, seam6, q, valid),
            "success_rate": float(valid[:, 0].mean()),
        })  # fmt: skip
        ns = time_repeated(lambda ik=ik: ik(rand6), st.batch_repeats)
        q, status = ik(rand6)
        valid = (status & (arm.STATUS_OUT_OF_REACH | arm.STATUS_ELBOW_FOLDED)) == 0
        rows.append({
            "who": "weldgen", "method": f"arm_ik {backend}", "axes": 6, "mode": "batch cold",
            "n": len(rand6), **stats_us(ns, len(rand6)), **_ik_error(pb.chain, rand6, q, valid),
            "success_rate": float(valid.any(axis=1).mean()),
        })  # fmt: skip
        # The same batches into reused output arrays (out=): the kernel's own cost, without
        # the page faults of fresh output memory (41.6 MB per call at 100 000 poses).
        out = (np.empty_like(q), np.empty_like(status))
        ns = time_repeated(
            lambda kin=kin, out=out: kin.ik(rand6, arm.EPS_LEN, arm.EPS_ANG, out=out),
            st.batch_repeats,
        )
        rows.append({
            "who": "weldgen", "method": f"arm_ik {backend}", "axes": 6,
            "mode": "batch cold, outputs reused", "n": len(rand6), **stats_us(ns, len(rand6)),
        })  # fmt: skip
    model = pb.cell.robot.model
    ns = time_each(lambda T: arm.ik(T, model), list(seam6))
    rows.append({
        "who": "weldgen", "method": "arm.ik (public)", "axes": 6, "mode": "scalar seam",
        "n": len(seam6), **stats_us(ns), "backend": weldgen.kernels.backend,
    })  # fmt: skip
    for backend in ("c", "numpy"):
        solver = arm.PoseIK(backend=backend, model=model)
        targets = [np.ascontiguousarray(T) for T in seam6]
        ns = time_each(solver, targets)
        q = np.array([solver(T)[0].copy() for T in targets])
        valid = np.array([solver(T)[1].copy() for T in targets])
        rows.append({
            "who": "weldgen", "method": f"PoseIK {backend}", "axes": 6, "mode": "scalar seam",
            "n": len(seam6), **stats_us(ns), **_ik_error(pb.chain, seam6, q, valid),
            "success_rate": float(valid[:, 0].mean()),
        })  # fmt: skip
    return rows


def _weld_slice(weld: WeldTrajectory, index: slice) -> WeldTrajectory:
    """A Step 1 result restricted (or reversed) to ``index``: every per-sample array."""
    arrays = {
        f.name: getattr(weld, f.name)[index]
        for f in dataclasses.fields(weld)
        if isinstance(getattr(weld, f.name), np.ndarray)
    }
    return dataclasses.replace(weld, **arrays)


def fine_seam_rows(backend: str, spacing: float, repeats: int) -> list[dict]:
    """The coordinator per sample on the seam sampled every ``spacing`` mm, measured in a
    fresh process (pinned to this one's core): the whole coordinator, the same with every
    run's plan kept alive, and Steps 2-7 alone. A fresh process, as for the scaling runs,
    so that the allocator's state after the earlier phases of this benchmark (100 000-pose
    batches, RMRC, the peers) does not enter the per-sample figure; on this VM that state
    made Steps 2-7 44 % slower (0.386 against 0.268 us/sample, two runs of one commit).
    """
    out = subprocess.run(
        [sys.executable, __file__, "--fine-child", backend, repr(spacing), str(repeats)],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    return json.loads(out.stdout)


def _fine_seam_child(backend: str, spacing: float, repeats: int) -> list[dict]:
    """:func:`fine_seam_rows` in the child process."""
    rows: list[dict] = []
    fine = loads_cell(bench_scaling.cell_text(spacing), str(CELL))
    fine_weld = plan(fine, backend=backend).weld
    n_fine = fine_weld.n_samples
    # Each run's plan is dropped before the next (only its stage timings are kept), as
    # in a program that plans seam after seam. The same runs with every plan kept alive
    # (each run then takes new memory: 844 B a sample by the scaling runs' RSS) are
    # reported beside, as "fresh_memory_median_us"; which is faster varies from run to run.
    fine_stages: list[dict[str, float]] = []
    ns = time_repeated(
        lambda b=backend, c=fine, t=fine_stages: t.append(plan(c, backend=b).timings), repeats
    )
    kept: list[Plan] = []
    ns_kept = time_repeated(lambda b=backend, c=fine, k=kept: k.append(plan(c, backend=b)), repeats)
    kept.clear()
    rows.append({
        "who": "weldgen", "method": f"plan {backend}", "axes": 7, "mode": "batch fine seam",
        "what": "seam + table + track + arm", "n": n_fine, **stats_us(ns, n_fine),
        "min_us": float(ns.min() / n_fine * 1e-3),
        "fresh_memory_median_us": float(np.median(ns_kept) / n_fine * 1e-3),
        "stages_us_per_sample": {
            k: float(np.median([t[k] for t in fine_stages]) / n_fine * 1e6)
            for k in fine_stages[0]
        },
    })  # fmt: skip
    # The peers' problem (world torch poses in, seven joints out): Steps 2-7 with Step 1
    # given, on the same fine seam.
    ns = time_repeated(lambda b=backend, c=fine, w=fine_weld: plan(c, backend=b, weld=w), repeats)
    rows.append({
        "who": "weldgen", "method": f"plan {backend}", "axes": 7, "mode": "batch fine seam",
        "what": "track + arm (Steps 2-7, Step 1 given)", "n": n_fine, **stats_us(ns, n_fine),
        "min_us": float(ns.min() / n_fine * 1e-3),
    })  # fmt: skip
    return rows


def bench_coordinator(pb: Problem, st: Settings) -> list[dict]:
    """The whole coordinator per sample: ``plan`` batch (C, NumPy), Steps 2-7, scalar."""
    rows = []
    n = len(pb.plan.track_d)
    for backend in ("c", "numpy"):
        runs: list[Plan] = []

        def run(backend=backend, runs=runs):
            runs.append(plan(pb.cell, backend=backend))

        ns = time_repeated(run, st.plan_repeats)
        stages = {
            k: float(np.median([r.timings[k] for r in runs]) / n * 1e6) for k in runs[0].timings
        }
        q7 = np.column_stack([runs[0].track_d, runs[0].q])
        dp, dr = pose_error(pb.chain.fk(q7), np.asarray(runs[0].weld.O_T_tool))
        rows.append({
            "who": "weldgen", "method": f"plan {backend}", "axes": 7, "mode": "batch seam",
            "what": "seam + table + track + arm", "n": n, **stats_us(ns, n),
            "success_rate": float(np.mean(runs[0].reachable)),
            "reach_1e9_rate": float(np.mean((dp <= REACH_MM) & (dr <= REACH_RAD))),
            "err_mm_median": float(np.median(dp)), "err_mm_max": float(dp.max()),
            "err_deg_max": float(np.degrees(dr.max())),
            "stages_us_per_sample": stages, "backend": runs[0].backend,
        })  # fmt: skip
        weld = pb.plan.weld
        ns = time_repeated(
            lambda b=backend, w=weld: plan(pb.cell, backend=b, weld=w), st.plan_repeats
        )
        rows.append({
            "who": "weldgen", "method": f"plan {backend}", "axes": 7, "mode": "batch seam",
            "what": "track + arm (Steps 2-7, Step 1 given)", "n": n, **stats_us(ns, n),
        })  # fmt: skip
        if pb.cell.robot.is_wv15:  # the fine seam is the skewed pipe's with the WV15
            rows.extend(fine_seam_rows(backend, st.fine_spacing, st.fine_repeats))
        singles = [_weld_slice(weld, slice(i, i + 1)) for i in range(st.scalar_plans)]
        ns = time_each(lambda w, b=backend: plan(pb.cell, backend=b, weld=w), singles)
        rows.append({
            "who": "weldgen", "method": f"plan {backend}", "axes": 7, "mode": "scalar seam",
            "what": "track + arm (Steps 2-7), one sample per call", "n": len(singles),
            **stats_us(ns),
        })  # fmt: skip
    return rows


# --------------------------------------------------------------------------- peers


def _run_solver(
    solver: peers.Solver,
    targets: FloatArray,
    seeds: FloatArray | None,
    fk: Callable[[FloatArray], FloatArray],
    first: FloatArray,
) -> dict:
    """Solve every target; ``seeds=None`` means tracking (previous solution as seed)."""
    native = [solver.target(T) for T in targets]
    for T in native[:3]:  # warm-up
        solver.solve(T, solver.seed(first if seeds is None else seeds[0]))
    ns = np.empty(len(native))
    qs = np.empty((len(native), len(first)))
    ok = np.zeros(len(native), dtype=bool)
    q = solver.seed(first)
    for k, T in enumerate(native):
        q0 = q if seeds is None else solver.seed(seeds[k])
        t0 = time.perf_counter_ns()
        q, ok[k] = solver.solve(T, q0)
        ns[k] = time.perf_counter_ns() - t0
        qs[k] = solver.joints(q)
    dp, dr = pose_error(fk(qs), targets)
    reach = (dp <= REACH_MM) & (dr <= REACH_RAD)
    return {
        **stats_us(ns), "n": len(native), "success_rate": float(ok.mean()),
        "reach_1e9_rate": float(reach.mean()), "err_mm_median": float(np.median(dp)),
        "err_mm_max": float(dp.max()), "err_deg_max": float(np.degrees(dr.max())),
    }  # fmt: skip


def bench_peers(pb: Problem, installed: dict) -> tuple[list[dict], list[dict]]:
    """Every peer setting on the 7- and 6-axis problems, cold and tracking; FK checks."""
    rows, checks = [], []
    rng = np.random.default_rng(3)
    bench_fk7 = pb.chain.fk
    bench_fk6 = lambda q: pb.chain.flange_in_base(q) @ pb.chain.tool  # noqa: E731
    for track in (True, False):
        axes = 7 if track else 6
        q_check = pb.chain.random_q7(rng, 50)
        q_check = q_check if track else q_check[:, 1:]
        kin = kinematics(pb)
        ours = ours_fk7(pb.chain, kin) if track else ours_fk6(pb.chain, kin)
        fk = bench_fk7 if track else bench_fk6
        checked: dict[str, dict] = {}
        for s in peers.solvers(pb.chain, track, installed):
            if s.peer not in checked:
                checked[s.peer] = peers.fk_check(s, ours, q_check)
                checks.append({"peer": s.peer, "axes": axes, **checked[s.peer]})
            if not checked[s.peer]["ok"]:
                continue  # a chain that disagrees with ours is not timed
            seam = pb.seam if track else pb.seam_B
            first = pb.q7[0] if track else pb.q7[0, 1:]
            cold, seeds = (pb.cold7, pb.seed7) if track else (pb.cold6, pb.seed6)
            for mode, targets, sd in (("tracking seam", seam, None), ("cold", cold, seeds)):
                print(f"  {s.name} {s.setting} {axes}-axis {mode} ...", file=sys.stderr)
                rows.append({
                    "who": s.peer, "method": s.method, "setting": s.setting, "axes": axes,
                    "mode": mode, **_run_solver(s, targets, sd, fk, first),
                })  # fmt: skip
    return rows, checks


# --------------------------------------------------------------------------- rmrc


def bench_rmrc(pb: Problem, st: Settings, plan_c_us: float) -> list[dict]:
    """The pseudoinverse baseline along the seam, forward and back, and ours the same way
    (``plan_c_us``: our time per sample, measured once by :func:`bench_coordinator`)."""
    rows = []
    for substeps, gain, feedback in st.rmrc:
        fwd = rmrc.run_rmrc(
            pb.chain, pb.seam, pb.q7[0], substeps=substeps, gain=gain, feedback=feedback
        )
        back = rmrc.run_rmrc(
            pb.chain, pb.seam[::-1], fwd.q[-1], substeps=substeps, gain=gain, feedback=feedback
        )
        rows.append({
            "who": "rmrc", "method": "pinv" + (" + Yoshikawa" if gain else ""),
            "substeps": substeps, "gain": gain, "feedback": feedback, "n": len(pb.seam),
            "us_per_sample": fwd.seconds / (len(pb.seam) - 1) * 1e6,
            "outside_track_limits": rmrc.outside_limits(pb.chain, fwd.q),
            **rmrc.summarise(pb.chain, fwd.q, pb.seam, back.q[-1]),
        })  # fmt: skip
    n = len(pb.seam)
    weld = pb.plan.weld
    fwd_plan = plan(pb.cell, backend="c", weld=_weld_slice(weld, slice(0, n)))
    rev_plan = plan(pb.cell, backend="c", weld=_weld_slice(weld, slice(n - 1, None, -1)))
    q_fwd = np.column_stack([fwd_plan.track_d, fwd_plan.q])
    q_rev = np.column_stack([rev_plan.track_d, rev_plan.q])[::-1]
    dq = q_rev - q_fwd
    summary = rmrc.summarise(pb.chain, q_fwd, pb.seam, None)
    rows.append({
        "who": "weldgen", "method": "analytic (plan c)", "substeps": 1, "gain": None,
        "feedback": False, "n": n,
        "us_per_sample": plan_c_us,
        "outside_track_limits": rmrc.outside_limits(pb.chain, q_fwd),
        **summary,
        # repeatability: the reversed seam planned from its own start, every sample compared
        "repeat_track_mm": float(np.abs(dq[:, 0]).max()),
        "repeat_joint_deg": float(np.degrees(np.abs(wrap_angle(dq[:, 1:])).max())),
    })  # fmt: skip
    return rows


# --------------------------------------------------------------------------- verdicts


def fastest_peer(rows: list[dict], axes: int, mode: str) -> dict | None:
    """The fastest peer setting (median) whose poses reach 1e-9 mm at rate >= QUALIFY."""
    good = [r for r in rows if r["axes"] == axes and r["mode"] == mode
            and r["reach_1e9_rate"] >= QUALIFY]  # fmt: skip
    return min(good, key=lambda r: r["median_us"]) if good else None


def _best_error(rows: list[dict], axes: int, mode: str) -> float | None:
    errs = [r["err_mm_median"] for r in rows if r["axes"] == axes and r["mode"] == mode]
    return min(errs) if errs else None


def _find(rows: list[dict], **match) -> dict:
    return next(r for r in rows if all(r.get(k) == v for k, v in match.items()))


def _maybe(rows: list[dict], **match) -> dict | None:
    """:func:`_find`, or None where no row matches (the fine seam of a catalogue cell)."""
    return next((r for r in rows if all(r.get(k) == v for k, v in match.items())), None)


def verdicts(ours_ik: list[dict], coord: list[dict], peer_rows: list[dict]) -> tuple[dict, list]:
    """Ratios (peer median / ours) and the issue's goals."""
    ratios: dict[str, dict] = {}
    plan_c = _find(coord, method="plan c", mode="batch seam", what="seam + table + track + arm")
    plan_np = _find(coord, method="plan numpy", mode="batch seam",
                    what="seam + table + track + arm")  # fmt: skip
    whole = "seam + table + track + arm"
    fine_c = _maybe(coord, method="plan c", mode="batch fine seam", what=whole)
    fine_np = _maybe(coord, method="plan numpy", mode="batch fine seam", what=whole)
    fine_c27 = _maybe(coord, method="plan c", mode="batch fine seam",
                      what="track + arm (Steps 2-7, Step 1 given)")  # fmt: skip
    plan_c27 = _find(coord, method="plan c", mode="batch seam",
                     what="track + arm (Steps 2-7, Step 1 given)")  # fmt: skip
    if fine_c is None or fine_c27 is None:  # a catalogue cell: the seam at its own spacing
        fine_c, fine_c27 = plan_c, plan_c27
    ik_c_batch = _find(ours_ik, method="arm_ik c", mode="batch cold")
    ik_c_reused = _find(ours_ik, method="arm_ik c", mode="batch cold, outputs reused")
    comparisons = {
        "7-axis tracking": (7, "tracking seam", {
            "plan c batch (whole coordinator)": plan_c,
            "plan numpy batch (whole coordinator)": plan_np,
            f"plan c batch, {fine_c['n']} samples": fine_c,
            f"plan c batch Steps 2-7 (the peers' problem), {fine_c['n']} samples": fine_c27,
            "plan c scalar (Steps 2-7)": _find(coord, method="plan c", mode="scalar seam"),
        }),
        "7-axis cold": (7, "cold", {
            "plan c batch (whole coordinator)": plan_c,
            f"plan c batch, {fine_c['n']} samples": fine_c,
            f"plan c batch Steps 2-7 (the peers' problem), {fine_c['n']} samples": fine_c27,
        }),
        "6-axis tracking": (6, "tracking seam", {
            "arm_ik c scalar (batch API, one pose)": _find(
                ours_ik, method="arm_ik c", mode="scalar seam"),
            "PoseIK c scalar": _find(ours_ik, method="PoseIK c", mode="scalar seam"),
            "arm_ik c batch": ik_c_batch,
            "arm_ik c batch, outputs reused": ik_c_reused,
            "arm_ik numpy batch": _find(ours_ik, method="arm_ik numpy", mode="batch cold"),
        }),
        "6-axis cold": (6, "cold", {"arm_ik c batch": ik_c_batch,
                                    "arm_ik c batch, outputs reused": ik_c_reused}),
    }  # fmt: skip
    for label, (axes, mode, ours_rows) in comparisons.items():
        peer = fastest_peer(peer_rows, axes, mode)
        entry: dict = {"fastest_peer": None if peer is None else
                       f"{peer['who']}.{peer['method']} {peer['setting']}"}  # fmt: skip
        if peer is None:
            entry["note"] = (
                f"no peer setting reaches {REACH_MM:g} mm on {QUALIFY:.0%} of poses"
                f"; best median error {_best_error(peer_rows, axes, mode)} mm"
            )
        else:
            entry["peer_median_us"] = peer["median_us"]
            for name, r in ours_rows.items():
                entry[name] = peer["median_us"] / r["median_us"]
        ratios[label] = entry
    our_err = max(r.get("err_mm_max", 0.0) for r in ours_ik + coord)
    n_fine = fine_c["n"]
    r7_whole = ratios["7-axis tracking"].get(f"plan c batch, {n_fine} samples")
    r7 = ratios["7-axis tracking"].get(
        f"plan c batch Steps 2-7 (the peers' problem), {n_fine} samples"
    )
    # the issue's goals are stated for the WV15's skewed pipe (its fine seam)
    goals = [] if fine_np is None else [
        {"goal": "batch IK (all eight branches) <= 0.3 us per pose in C (outputs reused)",
         "measured": ik_c_reused["median_us"], "unit": "us/pose",
         "met": ik_c_reused["median_us"] <= 0.3,
         "with_fresh_outputs": ik_c_batch["median_us"]},
        {"goal": f"whole coordinator <= 1 us per sample in C (seam of {n_fine} samples)",
         "measured": fine_c["median_us"], "unit": "us/sample", "met": fine_c["median_us"] <= 1.0,
         "at_default_spacing": plan_c["median_us"],
         "with_fresh_memory": fine_c["fresh_memory_median_us"]},
        {"goal": f"whole coordinator <= 3 us per sample in NumPy batch (seam of {n_fine} samples)",
         "measured": fine_np["median_us"], "unit": "us/sample",
         "met": fine_np["median_us"] <= 3.0, "at_default_spacing": plan_np["median_us"],
         "with_fresh_memory": fine_np["fresh_memory_median_us"]},
        {"goal": ">= 100x faster than the fastest numerical peer at <= 1e-9 mm error "
                 "(7-axis tracking: the peer per pose / ours per sample on the same problem, "
                 "world torch poses to seven joints, i.e. Steps 2-7 in C, batch)",
         "measured": r7, "unit": "ratio", "our_err_mm_max": our_err,
         "met": bool(r7 is not None and r7 >= 100 and our_err <= 1e-9),
         "whole_coordinator_ratio": r7_whole},
    ]  # fmt: skip
    return ratios, goals


# --------------------------------------------------------------------------- report


def machine(cpu: int | None, installed: dict) -> dict:
    model = next((line.split(":", 1)[1].strip() for line in
                  Path("/proc/cpuinfo").read_text().splitlines()
                  if line.startswith("model name")), platform.processor())  # fmt: skip
    return {
        "cpu_model": model, "cores": os.cpu_count(), "pinned_cpu": cpu,
        "python": platform.python_version(), "numpy": np.__version__,
        "platform": platform.platform(), "weldgen": weldgen.__version__ if hasattr(
            weldgen, "__version__") else None, "peers": installed,
        "load_average": list(os.getloadavg()),
    }  # fmt: skip


def _g(x) -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.3g}"
    return str(x)


def _table(head: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_g(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def markdown(res: dict) -> str:
    """The results as markdown tables (also pasted into docs/benchmarks.md)."""
    out = []
    m = res["machine"]
    out.append(
        f"Run {res['date']} ({'quick' if res['quick'] else 'full'}) on {m['cpu_model']}, "
        f"{m['cores']} cores (pinned to cpu {m['pinned_cpu']}), Python {m['python']}, "
        f"NumPy {m['numpy']}, peers {m['peers']}, load average {m['load_average']}."
    )
    ik = res["ik"]
    out.append(
        "\n**Per-pose IK** (median and p95 per pose; 7-axis = track free for the peers, "
        "ours = the whole coordinator per sample; 6-axis = track locked at our value, "
        "targets in B; ours = all eight closed-form branches)\n"
    )
    out.append(_table(
        ["who", "method", "setting", "axes", "mode", "n", "median us", "p95 us", "success",
         "<= 1e-9 mm", "median err mm", "max err mm"],
        [[r["who"], r["method"], r.get("setting", r.get("what", "")), r["axes"], r["mode"], r["n"],
          r["median_us"], r["p95_us"], r.get("success_rate"), r.get("reach_1e9_rate"),
          r.get("err_mm_median"), r.get("err_mm_max")]
         for r in ik["ours"] + ik["coordinator"] + ik["peers"]],
    ))  # fmt: skip
    out.append(
        "\n**FK agreement of the peers with ours** (max abs difference at seeded random joints)\n"
    )
    out.append(_table(["peer", "axes", "samples", "pos mm", "rot", "ok"],
                      [[c["peer"], c["axes"], c["samples"], c["pos_mm"], c["rot"], c["ok"]]
                       for c in ik["fk_check"]]))  # fmt: skip
    out.append("\n**Ratios** (fastest peer median / ours median)\n")
    rows = []
    for label, e in res["ratios"].items():
        extra = {k: v for k, v in e.items() if k not in ("fastest_peer", "peer_median_us", "note")}
        for k, v in extra.items():
            rows.append([label, e["fastest_peer"], e.get("peer_median_us"), k, v])
        if not extra:
            rows.append([label, e["fastest_peer"], None, e.get("note", ""), None])
    out.append(
        _table(["problem", "fastest peer reaching 1e-9 mm", "peer us", "ours", "ratio"], rows)
    )
    out.append(
        "\n**Pseudoinverse baseline (RMRC, eqs. 1-5) vs ours along the seam** "
        "(repeatability: the seam forward then back, joint difference at the return; "
        "ours: the reversed seam planned on its own)\n"
    )
    out.append(_table(
        ["method", "substeps", "gain", "feedback", "us/sample", "drift mm max", "drift deg max",
         "repeat track mm", "repeat joint deg", "min sigma_min", "min w mm^3", "min rho mm",
         "min 1-|cos q5|", "max H mm", "track range mm", "outside limits"],
        [[r["method"], r["substeps"], r["gain"], r["feedback"], r["us_per_sample"],
          r["drift_mm_max"], r["drift_deg_max"], r["repeat_track_mm"], r["repeat_joint_deg"],
          r["min_sigma_min"], r["min_w_mm3"], r["min_rho_mm"], r["min_wrist_margin"],
          r["max_H_mm"], f"{r['track_min_mm']:.0f}..{r['track_max_mm']:.0f}",
          r["outside_track_limits"]] for r in res["rmrc"]],
    ))  # fmt: skip
    out.append("\n**Goals** (checked here, never by a timed test)\n")
    out.append(
        _table(
            ["goal", "measured", "unit", "met"],
            [[g["goal"], g["measured"], g["unit"], g["met"]] for g in res["goals"]],
        )
    )
    sc = res.get("scaling")
    if sc:
        out.append(f"\n**Scaling** (`plan`, {sc['backend']} kernels, each N in a fresh process)\n")
        out.append(_table(
            ["N", "s", "us/sample", "peak RSS delta MB", "tracemalloc peak MB"],
            [[r["n"], r.get("seconds"), r.get("us_per_sample"),
              r.get("rss_delta_bytes", 0) / 1e6, r.get("tracemalloc_peak_bytes", 0) / 1e6]
             for r in sc["rows"]],
        ))  # fmt: skip
        f = sc.get("fits", {})
        if f:
            out.append(
                f"\nSlopes: {f['time_s']['per_sample'] * 1e6:.3g} us/sample (exponent "
                f"{_g(f['time_s']['exponent_top3'])}), {f['rss_bytes']['per_sample']:.0f} B/sample "
                f"RSS (exponent {_g(f['rss_bytes']['exponent_top3'])}), "
                f"{f['tracemalloc_bytes']['per_sample']:.0f} B/sample traced (exponent "
                f"{_g(f['tracemalloc_bytes']['exponent_top3'])}); exponents fitted on log-log "
                "over the largest three N."
            )
        g = sc["generated_c"]
        out.append(
            f"\nGenerated C sources: {g['c_bytes']} bytes (+ {g['h_bytes']} of headers) "
            f"against IKFast's 1.3-2.5 MB for 6-axis arms "
            f"({g['fraction_of_ikfast_low']:.1%} of the low end)."
        )
    out.append(
        "\nPublished anchors (other arms and machines, for orientation only): "
        + ", ".join(f"{k} ~{v:g} us" for k, v in ANCHORS_US.items())
        + " per solve."
    )
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a small, fast smoke run")
    ap.add_argument("--no-peers", action="store_true", help="skip RTB and Pinocchio")
    ap.add_argument("--no-scaling", action="store_true", help="skip the scaling runs")
    ap.add_argument("--out", type=Path, default=OUT, help="results JSON (default: %(default)s)")
    ap.add_argument("--cell", type=Path, default=CELL,
                    help="the cell benchmarked (default: %(default)s)")  # fmt: skip
    ap.add_argument("--cpu", type=int, default=None, help="core to pin to (default: last)")
    ap.add_argument("--fine-child", nargs=3, metavar=("BACKEND", "SPACING", "REPEATS"),
                    help=argparse.SUPPRESS)  # fmt: skip
    args = ap.parse_args(argv)
    if args.fine_child:
        backend, spacing, repeats = args.fine_child
        print(json.dumps(_fine_seam_child(backend, float(spacing), int(repeats))))
        return {}
    st = QUICK if args.quick else FULL
    cpu = pin_cpu(args.cpu)
    installed = peers.versions() if not args.no_peers else {k: None for k in peers.PEERS}
    print("setting up (plan of the seam, targets) ...", file=sys.stderr)
    pb = make_problem(st, args.cell.resolve())
    print("ours: IK and coordinator ...", file=sys.stderr)
    ours_ik = bench_ours_ik(pb, st)
    coord = bench_coordinator(pb, st)
    print("rmrc baseline ...", file=sys.stderr)
    plan_c = _find(coord, method="plan c", mode="batch seam", what="seam + table + track + arm")
    rmrc_rows = bench_rmrc(pb, st, plan_c["median_us"])
    peer_rows, checks = bench_peers(pb, installed) if not args.no_peers else ([], [])
    ratios, goals = verdicts(ours_ik, coord, peer_rows)
    res = {
        "date": datetime.date.today().isoformat(),
        "quick": args.quick,
        "machine": machine(cpu, installed),
        "problem": {
            "cell": str(args.cell.resolve().relative_to(ROOT)),
            "seam_samples": len(pb.seam),
            "arm": pb.cell.robot.model or "dh",
            "cold_poses": len(pb.cold7),
            "reach_mm": REACH_MM,
            "reach_rad": REACH_RAD,
            "qualify_rate": QUALIFY,
            "peers_skipped": args.no_peers,
            "missing_peers": [k for k, v in installed.items() if v is None],
        },
        "ik": {"ours": ours_ik, "coordinator": coord, "peers": peer_rows, "fk_check": checks},
        "rmrc": rmrc_rows,
        "ratios": ratios,
        "goals": goals,
        "anchors_us": ANCHORS_US,
    }
    if not args.no_scaling:
        print("scaling ...", file=sys.stderr)
        res["scaling"] = bench_scaling.run(st.scaling)
    args.out.write_text(json.dumps(res, indent=1) + "\n")
    print(markdown(res))
    print(f"wrote {args.out}", file=sys.stderr)
    return res


if __name__ == "__main__":
    main()
