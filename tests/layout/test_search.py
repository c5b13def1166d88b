"""weldgen layout end to end (issue 8): the skewed pipe from a poor layout, the outputs,
reproducibility across executors, and the command line's errors."""

from __future__ import annotations

import csv
import dataclasses
import json
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np
import pytest

from tests.support.cells import without_motion_limits
from tests.support.dh_reference import WV15_DH, chain
from tests.support.plan_check import check_plan
from tests.support.plan_check import load as load_plan
from weldgen.cell import load_cell
from weldgen.cli import main
from weldgen.layout import (
    LayoutProblem,
    SearchSettings,
    Weights,
    dumps_cell,
    parse_vary,
    search_layout,
)
from weldgen.planning.coordinator import plan
from weldgen.planning.track import CASES

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: The poor-layout example planned by the paper's rule (a copy): these tests compare the
#: search's evaluations with plans to 1e-9 and count the paper's cases.
POOR = Path(tempfile.mkdtemp(prefix="poor_paper_")) / "skewed_pipe_poor_layout.toml"
POOR.write_text(
    (EXAMPLES / "skewed_pipe_poor_layout.toml").read_text() + '\n[redundancy]\nmethod = "paper"\n'
)
VARY = ["table.base.xyz[0]=300:1500", "table.base.xyz[1]=-600:600", "table.base.xyz[2]=600:1400"]


def _vary_args() -> list[str]:
    return [a for v in VARY for a in ("--vary", v)]


@pytest.fixture(scope="module")
def optimised(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("layout") / "poor"
    argv = ["layout", str(POOR), *_vary_args(), "-o", str(out), "--maxiter", "8", "--popsize",
            "8", "--workers", "1", "--seed", "3", "--top", "5", "-q"]  # fmt: skip
    assert main(argv) == 0
    return out


def test_the_poor_example_really_is_poor(tmp_path: Path) -> None:
    # At the default limits its track's step at s = 1866 mm stops the plan (WeldSpeedError);
    # its part goes through the arm (CollisionError): planned with collisions allowed.
    cell = tmp_path / "poor.toml"
    cell.write_text(without_motion_limits(POOR.read_text()))
    argv = ["plan", str(cell), "-o", str(tmp_path / "p"), "--no-figures", "-q"]
    assert main(argv) == 2  # it collides
    assert main([*argv, "--allow-collisions", "--force"]) == 0
    cols, cell, report = load_plan(tmp_path / "p")
    assert report["clearance"]["too_close"] and report["clearance"]["minimum"]["distance"] < 0
    case = np.array(cols["case"])
    lo, _hi = cell["track"]["limits"]
    assert (case == "q5").sum() > 500  # the wrist constraint decides most of the seam
    assert (np.abs(cols["track_d"] - lo) < 1e-9).any()  # the track runs onto its limit
    assert report["margins"]["track_range_used_mm"][0] == lo


def test_the_optimised_skewed_pipe_has_no_active_constraint_and_no_limit_hit(
    optimised: Path,
) -> None:
    check_plan(optimised / "plan")  # every CONTRACT property, all samples reachable
    cols, cell, _report = load_plan(optimised / "plan")
    case = set(cols["case"])
    assert case <= {"ta", "tb"}, case
    lo, hi = cell["track"]["limits"]
    d = cols["track_d"]
    assert d.min() > lo + 1.0 and d.max() < hi - 1.0
    q = np.stack([cols[f"q{k + 1}"] for k in range(6)], -1)
    assert np.abs(np.cos(q[:, 4])).max() < cell["constraints"]["delta5"] - 1e-3
    assert cols["rho"].min() > cell["constraints"]["delta1"] + 1.0
    layout = json.loads((optimised / "layout.json").read_text())
    assert layout["best"]["objective"] < layout["start"]["objective"]
    start, best = layout["start"]["metrics"], layout["best"]["metrics"]
    assert start["wrist_active_samples"] > 500 and start["track_limit_samples"] > 10
    for name in ("unreachable_samples", "wrist_active_samples", "shoulder_active_samples",
                 "track_limit_samples"):  # fmt: skip
        assert best[name] == 0, name
    # The start collides, the best clears, at every sample of its plan.
    assert start["too_close_share"] > 0 and best["too_close_share"] == 0
    assert best["min_clearance_mm"] >= cell["constraints"]["clearance"]
    assert _report["clearance"]["too_close"] == []


def test_outputs_are_consistent_and_the_best_cell_plans_to_the_searched_result(
    optimised: Path,
) -> None:
    layout = json.loads((optimised / "layout.json").read_text())
    assert layout["evaluations"] > 0 and layout["optimizer"]["seed"] == 3
    values = [layout["best"]["values"][v.split("=")[0]] for v in VARY]
    with open(optimised / "ranking.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    ranked = [r for r in rows if r["rank"] != "start"]
    assert len(ranked) == 5 and rows[-1]["rank"] == "start"
    objectives = [float(r["objective"]) for r in ranked]
    assert objectives == sorted(objectives)
    assert objectives[0] == layout["best"]["objective"]
    assert [float(ranked[0][v.split("=")[0]]) for v in VARY] == values
    for v in VARY:
        slug = v.split("=")[0].replace("[", "_").replace("]", "")
        assert (optimised / f"objective_{slug}.png").stat().st_size > 1000
    # best_cell.toml is a valid cell whose values are the best ones ...
    cell = load_cell(optimised / "best_cell.toml")
    assert [float(cell.table.base[i, 3]) for i in range(3)] == values
    # ... and planning it gives the trajectory in plan/ and the searched candidate's plan.
    cols, _c, _r = load_plan(optimised / "plan")
    p = plan(cell)
    assert np.array_equal(cols["track_d"], p.track_d)
    doc = tomllib.loads(POOR.read_text(encoding="utf-8"))
    _cell, searched, _ = LayoutProblem(doc, str(POOR), parse_vary(VARY)).plan(values)
    assert np.array_equal(searched.track_d, p.track_d) and np.array_equal(searched.q, p.q)


def _coarse_problem() -> LayoutProblem:
    doc = tomllib.loads(POOR.read_text(encoding="utf-8"))
    doc["process"]["spacing"] = 20.0
    return LayoutProblem(doc, "poor", parse_vary(VARY))


def test_one_process_and_a_process_pool_give_the_same_search() -> None:
    problem = _coarse_problem()
    runs = [search_layout(problem, SearchSettings(seed=5, maxiter=4, popsize=6, workers=w))
            for w in (1, 2)]  # fmt: skip
    a, b = runs
    assert (a.executor, b.executor) == ("in-process", "process pool")
    assert a.x == b.x and a.objective == b.objective and a.evaluations == b.evaluations
    assert np.array_equal(a.history_x, b.history_x) and np.array_equal(a.history_j, b.history_j)
    other = search_layout(problem, SearchSettings(seed=6, maxiter=4, popsize=6, workers=1))
    assert not np.array_equal(other.history_x, a.history_x)  # the seed matters


def _documented_objective(cell, p, w: Weights) -> float:
    """``J`` by the formula of docs/layout.md, for the plan ``p`` of ``cell`` made with the
    wrist constraint off, as the search screens it (``n_wrist`` counts ``|cos q5| >
    delta5``). ``rho``, ``H`` and ``cos q5`` come from the plan's joints through the tests'
    own kinematics (tests/support/dh_reference.py); the case counts from the plan's track columns.
    """

    def s(x: float) -> float:
        return x / (1 + x)

    def act(count: int) -> float:
        return 0.0 if count == 0 else (1 + count / n) / 2

    c = cell.constraints
    lo, hi = (float(v) for v in cell.track.limits)
    reach = WV15_DH[1, 1] + WV15_DH[3, 2]  # a2 + d4, mm
    q, d = np.asarray(p.q), np.asarray(p.track_d)
    n = len(q)
    shoulder = chain(q[:, :1], WV15_DH[:1])[:, :3, 3]
    wrist = chain(q[:, :5], WV15_DH[:5])[:, :3, 3]
    rho = np.hypot(wrist[:, 0], wrist[:, 1])
    H = np.linalg.norm(wrist - shoulder, axis=-1)
    cos5 = np.abs(np.cos(q[:, 4]))
    case = np.array(CASES)[np.asarray(p.track.case)]
    d1 = np.asarray(p.track.d_stage1)
    u = int((~np.asarray(p.reachable)).sum())
    n_wrist = int((cos5 > c.delta5).sum())
    n_shoulder = int(((case == "t1") | np.asarray(p.track.shoulder_infeasible)).sum())
    n_limit = int(((case == "limit") | (d1 < lo) | (d1 > hi)).sum())
    dt = np.diff(p.weld.s) / cell.process.speed
    m_shoulder = rho.min() / (c.delta1 if c.delta1 > 0 else 100.0)
    m_wrist = (1 - cos5.max()) / (1 - c.delta5)
    m_reach = (reach - H.max()) / (reach / 2)
    m_track = np.minimum(d - lo, hi - d).min() / ((hi - lo) / 2)
    deficit = max(0.0, H.max() - reach)
    # The clearance at 128 samples evenly along the seam (docs/clearance.md, "In the layout
    # search"): the share too close, the smallest distance (at most the check's band).
    from weldgen.clearance.bodies import cell_bodies
    from weldgen.clearance.check import check_clearance
    from weldgen.clearance.frames import body_frames

    idx = np.unique(np.linspace(0, n - 1, min(n, 128)).round().astype(int))
    bodies = cell_bodies(cell)
    band = c.clearance + 200.0
    frames = body_frames(cell, p.weld.table_q[idx], d[idx], q[idx])
    dist = check_clearance(bodies, frames, band=band).distance.min(axis=1)
    share, closest = float((dist < c.clearance).mean()), min(float(dist.min()), band)
    return float(
        (w.unreachable * (1 + u / n + s(deficit / reach)) if u else 0.0)
        + (w.collision * (1 + share + s(max(-closest, 0.0) / 10)) if share else 0.0)
        + w.clearance / (1 + max(closest - c.clearance, 0.0) / 50)
        + w.activations / 3 * (act(n_wrist) + act(n_shoulder) + act(n_limit))
        + w.shoulder / (1 + m_shoulder)
        + w.wrist / (1 + m_wrist)
        + w.reach / (1 + m_reach)
        + w.track / (1 + m_track)
        + w.joint_range * s(np.ptp(q, axis=0).sum() / np.pi)
        + w.track_range * np.ptp(d) / (hi - lo)
        + w.joint_speed * s((np.abs(np.diff(q, axis=0)) / dt[:, None]).max(axis=0).sum() / 1.0)
        + w.track_speed * s((np.abs(np.diff(d)) / dt).max() / (10 * cell.process.speed))
    )


def test_the_start_layout_is_in_the_first_generation_so_the_best_is_never_worse(
    tmp_path: Path,
) -> None:
    problem = _coarse_problem()
    x0 = [300.0, -400.0, 1200.0]
    r = search_layout(problem, SearchSettings(seed=0, maxiter=1, popsize=5, workers=1))
    # (scaled to the unit cube and back by scipy: equal to round-off)
    np.testing.assert_allclose(r.history_x[0], x0, rtol=1e-14, atol=1e-12)
    assert r.history_j[0] == pytest.approx(problem(x0), rel=1e-9)
    assert r.objective <= r.start_objective_in_search == r.history_j[0]  # what it compared
    # The search's value of the start, recomputed independently: the start cell file
    # loaded and planned as the search screens it (wrist constraint off), J by the
    # documented formula ...
    path = tmp_path / "coarse.toml"
    path.write_text(dumps_cell(problem.doc), encoding="utf-8")
    cell = load_cell(path)
    free = dataclasses.replace(
        cell, constraints=dataclasses.replace(cell.constraints, theta5=False)
    )
    screened = plan(free, allow_unreachable=True, clearance=False)  # (checked on 128 samples)
    documented = _documented_objective(cell, screened, Weights())
    assert r.start_objective_in_search == pytest.approx(documented, rel=1e-9)
    # ... and by a fresh problem built from that file.
    fresh = LayoutProblem(tomllib.loads(path.read_text(encoding="utf-8")), str(path),
                          parse_vary(VARY))  # fmt: skip
    assert r.start_objective_in_search == pytest.approx(fresh(x0), rel=1e-9)
    # The start is reported as weldgen plan plans it: the wrist constraint acts.
    assert r.start.metrics.wrist_active_samples > 0
    assert r.start.metrics.max_abs_cos_q5 == pytest.approx(0.98, abs=1e-9)


def _error_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("weldgen: error: "), err
    return err[0]


def test_command_line_errors_are_one_line_and_status_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    out = str(tmp_path / "o")
    base = ["layout", str(POOR), "-o", out]
    line = _error_line(capsys, [*base, "--vary", "table.bse.xyz[0]=1:2"])
    assert "did you mean `table.base.xyz[0]`" in line
    line = _error_line(capsys, [*base, "--vary", VARY[0], "--weights", "wirst=3"])
    assert "did you mean `wrist`" in line
    line = _error_line(capsys, [*base, "--vary", VARY[0], "--workers", "2", "--dask", "x:1"])
    assert "either --workers or --dask" in line
    line = _error_line(capsys, ["layout", str(tmp_path / "none.toml"), "--vary", VARY[0],
                                "-o", out])  # fmt: skip
    assert "cannot read the cell file" in line
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "f").write_text("x")
    line = _error_line(capsys, [*base, "--vary", VARY[0]])
    assert "not empty; use --force" in line
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    line = _error_line(capsys, [*base, "--force", "--vary", VARY[0], "--dask", "tcp://x:1"])
    assert "pip install 'weldgen[dask]'" in line
    assert (tmp_path / "o" / "f").read_text() == "x"  # nothing was replaced


def test_progress_lines_force_and_no_figures(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = tomllib.loads(POOR.read_text(encoding="utf-8"))
    doc["process"]["spacing"] = 20.0
    cell = tmp_path / "coarse.toml"
    cell.write_text(dumps_cell(doc), encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    (out / "old").write_text("x")
    argv = ["layout", str(cell), "--vary", VARY[0], "-o", str(out), "--maxiter", "2",
            "--popsize", "4", "--workers", "2", "--force", "--no-figures"]  # fmt: skip
    assert main(argv) == 0
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert all(line.startswith("weldgen: layout: ") for line in lines)
    gens = [line for line in lines if "generation" in line and "candidates/s" in line]
    assert len(gens) == json.loads((out / "layout.json").read_text())["generations"]
    assert "2 worker(s) (process pool)" in captured.err
    assert captured.out.strip().endswith(f"-> {out}")
    assert sorted(p.name for p in out.iterdir()) == [
        "best_cell.toml", "layout.json", "plan", "ranking.csv"
    ]  # fmt: skip
    assert not list((out / "plan").glob("*.png"))
    assert main([*argv, "-q"]) == 0
    assert capsys.readouterr().err == ""
