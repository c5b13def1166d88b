"""weldgen layout: one candidate's evaluation (issue 8).

The shared Step 1 must be the coordinator's own Step 1 bit for bit, the screened wrist
must count what the constrained plan activates, and the objective must order layouts as
documented. Metrics are recomputed here from the plan's arrays with the tests' own
kinematics (tests/support/dh_reference.py).
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

from tests.support.dh_reference import WV15_DH, chain
from weldgen.layout import LayoutProblem, Weights, parse_vary
from weldgen.layout.shared_trajectory import SharedWeldTrajectory
from weldgen.planning.coordinator import plan
from weldgen.planning.weld_trajectory import weld_trajectory

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
POOR = EXAMPLES / "skewed_pipe_poor_layout.toml"


def _doc(path: Path = POOR, spacing: float | None = None) -> dict:
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    # The paper's rule: these tests recount its cases and compare evaluations to 1e-9; the
    # smooth method's QP is reproducible to its tolerance only (docs/redundancy.md).
    doc["redundancy"] = {"method": "paper"}
    if spacing is not None:
        doc["process"]["spacing"] = spacing
    return doc


ALL_KEYS = parse_vary(
    ["table.base.xyz[0]=300:1500", "table.base.xyz[1]=-600:600", "table.base.xyz[2]=600:1400",
     "table.base.rpy_deg[2]=0:180", "table.part.xyz[2]=-1100:-900", "table.part.rpy_deg[0]=-5:5",
     "track.origin.xyz[0]=-200:200", "track.origin.rpy_deg[2]=-20:20", "torch.beta2_deg=-30:30"]
)  # fmt: skip


@pytest.mark.parametrize("vary", [slice(0, 3), slice(6, 9), slice(0, 9)])
def test_shared_step1_is_the_coordinators_step1_bit_for_bit(vary: slice) -> None:
    keys = ALL_KEYS[vary]
    problem = LayoutProblem(_doc(spacing=10.0), "poor", keys)
    rng = np.random.default_rng(7)
    shared = SharedWeldTrajectory(problem.cell([k.lo for k in keys]))
    for _ in range(4):
        cell = problem.cell([rng.uniform(k.lo, k.hi) for k in keys])
        mine, ref = shared.weld(cell), weld_trajectory(cell)
        for f in dataclasses.fields(ref):
            a, b = getattr(mine, f.name), getattr(ref, f.name)
            if isinstance(b, np.ndarray):
                assert a.shape == b.shape and np.array_equal(a, b), f.name
            else:
                assert a == b, f.name


def _independent(p) -> dict[str, float]:
    """min rho, max |cos q5|, max H from the joints with the tests' own DH chain."""
    shoulder = chain(p.q[:, :1], WV15_DH[:1])[:, :3, 3]
    wrist = chain(p.q[:, :5], WV15_DH[:5])[:, :3, 3]
    return {
        "min_rho_mm": float(np.hypot(wrist[:, 0], wrist[:, 1]).min()),
        "max_H_mm": float(np.linalg.norm(wrist - shoulder, axis=-1).max()),
        "max_abs_cos_q5": float(np.abs(np.cos(p.q[:, 4])).max()),
        "track_range_mm": float(np.ptp(p.track_d)),
    }


def test_metrics_match_an_independent_recomputation_and_the_screen_counts_activations() -> None:
    keys = ALL_KEYS[:3]
    problem = LayoutProblem(_doc(spacing=10.0), "poor", keys)
    exact = dataclasses.replace(problem, exact_wrist=True)
    x0 = [300.0, -400.0, 1200.0]  # the poor start: wrist active, track limit hit
    good = [1000.0, 0.0, 900.0]
    for x in (x0, good):
        cell, p, screened = problem.plan(x)
        ev = problem.evaluate(x)
        m = ev.metrics
        assert m is not None
        for name, value in _independent(p).items():
            assert getattr(m, name) == pytest.approx(value, rel=1e-9, abs=1e-6), name
        # The wrist would act exactly where |cos q5| > delta5 without it.
        _, p_on, _ = exact.plan(x)
        on = exact.evaluate(x).metrics
        assert on is not None
        assert m.wrist_active_samples == int((np.asarray(p_on.track.case) == 3).sum())
        assert m.wrist_active_samples == on.wrist_active_samples
        assert m.track_limit_samples == on.track_limit_samples
        # The screen's decision and count, from the plan's joint column q5 (not cos_q5).
        violating = np.abs(np.cos(p.q[:, 4])) > cell.constraints.delta5
        assert screened == bool(violating.any())
        assert m.wrist_active_samples == int(violating.sum())
        if not screened:  # then the plan is the constrained one: same numbers
            assert ev.objective == exact.evaluate(x).objective
    start, best = problem.evaluate(x0), problem.evaluate(good)
    assert start.metrics.wrist_active_samples > 100 and start.metrics.track_limit_samples > 10
    assert best.metrics.wrist_active_samples == best.metrics.track_limit_samples == 0
    assert best.objective < start.objective
    assert start.terms["activations"] > best.terms["activations"] == 0.0


def test_unreachable_and_non_downhand_candidates_rank_below_every_plannable_one() -> None:
    keys = parse_vary(["table.base.xyz[0]=300:6000", "table.part.rpy_deg[0]=-90:90"])
    w = Weights()
    doc = _doc(spacing=20.0)
    doc["table"]["base"]["rpy_deg"] = [30, 0, 90]  # a tilted table: not every mounting works
    problem = LayoutProblem(doc, "poor", keys, weights=w)
    hard = ("unreachable", "collision")  # each above every soft term's sum
    soft = [f.name for f in dataclasses.fields(w) if f.name not in hard]
    worst_soft = sum(getattr(w, name) for name in soft)
    far = problem.evaluate([5000.0, 0.0])  # the table 5 m away: out of reach
    assert far.metrics is not None and far.metrics.unreachable_samples > 0
    assert far.objective >= w.unreachable > worst_soft and w.collision > worst_soft
    farther = problem.evaluate([6000.0, 0.0])
    assert farther.objective > far.objective  # the deficit grows: the search can climb out
    tilted = problem.evaluate([1000.0, 90.0])  # the part rolled 90 deg: not down-hand
    assert tilted.metrics is None and "down-hand" in tilted.failure
    assert tilted.objective >= 10 * w.unreachable > farther.objective
    # At 1000 mm the part goes through the arm (the poor layout's collision): planned, but
    # ranked as a colliding candidate; at 1800 mm it clears (12 mm at 20 mm spacing).
    bump = problem.evaluate([1000.0, 0.0])
    assert bump.metrics is not None and bump.metrics.unreachable_samples == 0
    assert bump.terms["collision"] >= w.collision > worst_soft
    ok = problem.evaluate([1800.0, 0.0])
    assert ok.objective < worst_soft
    assert ok.terms["unreachable"] == ok.terms["collision"] == 0.0
    for name in soft:
        assert 0.0 <= ok.terms[name] <= getattr(w, name), name


def test_the_evaluation_is_the_full_coordinator_on_the_candidate_cell() -> None:
    keys = ALL_KEYS[6:9]
    problem = LayoutProblem(_doc(EXAMPLES / "skewed_pipe.toml", spacing=20.0), "pipe", keys,
                            exact_wrist=True)  # fmt: skip
    x = [50.0, 10.0, 20.0]
    cell, p, _ = problem.plan(x)
    ref = plan(cell, allow_unreachable=True)
    for name in ("track_d", "q", "H", "rho", "cos_q5"):
        assert np.array_equal(getattr(p, name), getattr(ref, name)), name


def test_the_shared_step1_depends_on_the_cell_only_not_on_weights_keys_or_wrist() -> None:
    problem = LayoutProblem(_doc(spacing=20.0), "poor", ALL_KEYS[:3])
    shared = problem.prepare()
    exact = dataclasses.replace(problem, exact_wrist=True, weights=Weights(wrist=3.0))
    assert exact.prepare() is shared  # the search's exact re-evaluations sample no seam
    assert dataclasses.replace(problem, keys=ALL_KEYS[6:9]).prepare() is shared
    finer = LayoutProblem(_doc(spacing=10.0), "poor", ALL_KEYS[:3])
    assert finer.prepare() is not shared
    assert finer.prepare().n_samples > shared.n_samples
