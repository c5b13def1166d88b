"""`weldgen plan`: CONTRACT outputs judged by an independent recomputation from cell.json."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.support.cells import without_motion_limits
from tests.support.plan_check import check_plan, load
from weldgen.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def _plan(cell: Path | None, out: Path, *extra: str) -> Path:
    args = ["plan", *([str(cell)] if cell else []), "-o", str(out), "-q", *extra]
    assert main(args) == 0
    return out


@pytest.fixture(scope="module")
def skewed(tmp_path_factory) -> Path:
    return _plan(EXAMPLES / "skewed_pipe.toml", tmp_path_factory.mktemp("skewed") / "out")


#: The paper's rule as printed; the tests below that measure what the paper reports plan
#: with it (the default smooth method: tests/planning/test_smooth.py).
PAPER = '\n[redundancy]\nmethod = "paper"\n'


def _paper_cell(folder: Path, name: str, text: str | None = None) -> Path:
    cell = folder / "cell.toml"
    cell.write_text((text if text is not None else (EXAMPLES / name).read_text()) + PAPER)
    return cell


@pytest.fixture(scope="module")
def skewed_paper(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("skewed_paper")
    return _plan(_paper_cell(d, "skewed_pipe.toml"), d / "out", "--no-figures")


#: The wrist example on the paper's ++ branch, where its wrist constraint acts (Figs.
#: 10-11); q5 then runs to -219 deg and the free wrist swings q4, q6 further, so the wrist's
#: limits are widened ("auto" takes -++, where the constraint never acts: docs/examples.md).
WRIST_PP = (
    (EXAMPLES / "wrist_singularity.toml")
    .read_text()
    .replace(
        "[robot]\n",
        '[robot]\nbranch = "++-"\njoint_limits_deg = [[-180, 180], [-180, 180], [-180, 180], '
        "[-360, 360], [-360, 360], [-360, 360]]\n",
        1,
    )
)


@pytest.fixture(scope="module")
def wrist(tmp_path_factory) -> Path:
    # The paper's rule on the ++ branch, at the default limits, steps the track across the
    # wrist constraint faster than the track may move: without motion limits, as these
    # tests measure it.
    d = tmp_path_factory.mktemp("wrist")
    text = without_motion_limits(WRIST_PP)
    # On ++- the forearm passes through the table top (the paper's cell has no bodies):
    # these tests measure the wrist constraint, so they plan with collisions allowed.
    return _plan(_paper_cell(d, "wrist_singularity.toml", text), d / "out", "--allow-collisions")


@pytest.fixture(scope="module")
def wrist_free(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("wrist_free")
    text = without_motion_limits(WRIST_PP.replace("theta5 = true", "theta5 = false"))
    (d / "cell.toml").write_text(text)
    return _plan(d / "cell.toml", d / "out", "--no-figures", "--allow-collisions")


def test_skewed_pipe_satisfies_every_row_property(skewed):
    worst = check_plan(skewed)
    assert worst["weld_point_mm"] <= 1e-6


def test_skewed_pipe_shows_the_papers_behaviour(skewed_paper):
    cols, _cell, report = load(skewed_paper)
    case = np.array(cols["case"])
    s = cols["s"]
    assert set(case) == {"ta", "tb"}  # no inequality constraint active
    # tb over one middle stretch, ta before and after it (paper: 1.02 <= s < 1.53 m).
    tb = np.flatnonzero(case == "tb")
    assert tb[0] > 0 and tb[-1] < len(case) - 1
    assert (np.diff(tb) == 1).all()
    assert 0.2 * s[-1] < s[tb[0]] < s[tb[-1]] < 0.8 * s[-1]
    # Joint 1 moves with ta, holds still (+-0.5 deg) on tb; joints 2 and 3 move little.
    q1 = cols["q1"]
    assert np.ptp(q1[case == "ta"]) > np.radians(10)
    assert np.ptp(q1[tb]) < np.radians(0.5)
    assert np.ptp(cols["q2"]) < np.radians(10) and np.ptp(cols["q3"]) < np.radians(1)
    # No jump in any joint or the track (2 mm samples).
    for name in ("q1", "q2", "q3", "q4", "q5", "q6", "tbl_q2", "tbl_q3"):
        assert np.abs(np.diff(cols[name])).max() < np.radians(1), name
    assert np.abs(np.diff(cols["track_d"])).max() < 10.0
    # The roll joint turns through 180 = -180 deg continuously.
    wrapped = np.angle(np.exp(1j * cols["tbl_q3"]))
    assert (np.abs(np.diff(wrapped)) > np.pi).any()
    assert report["cases"]["ta"] + report["cases"]["tb"] == len(case)


def test_report_and_cell_json_are_complete(skewed):
    _cols, cell, report = load(skewed)
    assert cell["weldgen"]["backend"] in ("c", "numpy")
    assert set(report["cases"]) == {"ta", "tb", "t1", "q5", "limit", "smooth"}
    assert report["redundancy"]["method"] == "smooth"
    assert report["closure"]["torch_tip_mm"] <= 1e-9
    assert report["closure"]["torch_rotation_rad"] <= 1e-12
    assert report["closure"]["downhand_rad"] <= 1e-12
    for key in ("min_rho_mm", "max_abs_cos_q5", "max_H_mm", "track_range_used_mm"):
        assert key in report["margins"]
    assert set(report["time_s"]) >= {"step1_seam_table_torch", "steps2_6_track", "step7_ik"}
    figures = sorted(p.name for p in skewed.glob("*.png"))
    assert figures == [
        "fig07_trajectory.png", "fig08_table.png", "fig09_track.png", "fig10_11_wrist.png",
        "fig12_limits.png", "fig13_clearance.png",
    ]  # fmt: skip


def test_wrist_constraint_holds_and_shrinks_the_wrist_motion(wrist, wrist_free):
    check_plan(wrist)
    check_plan(wrist_free)
    c, _, rep = load(wrist)
    f, _, _ = load(wrist_free)
    assert "q5" in set(c["case"])
    assert rep["constraints"]["wrist_infeasible_samples"] == 0
    assert np.abs(c["cos_q5"]).max() <= 0.99 + 1e-9
    assert np.abs(f["cos_q5"]).max() > 0.999  # the free wrist nearly reaches theta5 = 0
    for q in ("q4", "q6"):
        assert np.ptp(c[q]) < 0.5 * np.ptp(f[q]), q


def test_output_is_byte_identical_on_rerun(skewed, tmp_path):
    again = _plan(EXAMPLES / "skewed_pipe.toml", tmp_path / "again")
    same = ("trajectory.csv", "cell.json", "clearance.csv", "bodies.json", "part.stl")
    for name in (*same, *(p.name for p in skewed.glob("*.png"))):
        assert (again / name).read_bytes() == (skewed / name).read_bytes(), name
    # report.json: identical bytes but for its last section, the time spent per stage
    first, second = ((d / "report.json").read_bytes() for d in (skewed, again))
    assert first.index(b'\n "time_s": {') == second.index(b'\n "time_s": {')
    cut = first.index(b'\n "time_s": {')
    assert first[:cut] == second[:cut]
    assert list(json.loads(first))[-1] == "time_s"
    for d in (skewed, again):
        assert sorted(p.name for p in d.iterdir()) == [
            "bodies.json", "cell.json", "clearance.csv", "fig07_trajectory.png",
            "fig08_table.png", "fig09_track.png", "fig10_11_wrist.png", "fig12_limits.png",
            "fig13_clearance.png", "part.stl", "report.json", "trajectory.csv",
        ]  # fmt: skip


def test_non_empty_output_needs_force(skewed, tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    assert main(["plan", str(EXAMPLES / "skewed_pipe.toml"), "-o", str(out), "-q"]) == 2
    assert "use --force" in capsys.readouterr().err
    assert (out / "keep.txt").exists()
    assert main(["plan", str(EXAMPLES / "skewed_pipe.toml"), "-o", str(out), "-q", "--force",
                 "--no-figures"]) == 0  # fmt: skip
    assert not (out / "keep.txt").exists() and (out / "trajectory.csv").exists()


def test_no_cell_runs_the_builtin_example(tmp_path):
    out = _plan(None, tmp_path / "builtin", "--no-figures")
    cols, _, _ = load(out)
    assert len(cols["i"]) > 1000


def test_unreachable_weld_points_are_a_clear_error(tmp_path, capsys):
    text = (EXAMPLES / "skewed_pipe.toml").read_text().replace("[980, 0, 900]", "[3500, 0, 900]")
    (tmp_path / "far.toml").write_text(text)
    assert main(["plan", str(tmp_path / "far.toml"), "-o", str(tmp_path / "o"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "out of reach" in err and "samples 0-" in err and "mm beyond a2 + d4" in err
    assert not (tmp_path / "o").exists()


def test_allow_unreachable_marks_them_in_the_report(tmp_path):
    text = (EXAMPLES / "skewed_pipe.toml").read_text().replace("[980, 0, 900]", "[3500, 0, 900]")
    (tmp_path / "far.toml").write_text(text)
    out = _plan(tmp_path / "far.toml", tmp_path / "o", "--allow-unreachable", "--no-figures")
    report = json.loads((out / "report.json").read_text())
    assert report["unreachable_samples"] > 0


@pytest.mark.parametrize(
    ("change", "case"),
    [
        (("delta1 = 100", "delta1 = 990"), "t1"),  # shoulder constraint active
        (("limits = [-2000, 2000]", "limits = [-300, 300]"), "limit"),  # track limits
    ],
)
def test_inequality_cases_satisfy_every_row_property(tmp_path, change, case):
    text = (EXAMPLES / "skewed_pipe.toml").read_text().replace(*change)
    out = _plan(_paper_cell(tmp_path, "", text), tmp_path / "out", "--no-figures")
    check_plan(out)  # includes rho >= delta1 on every row and the track limits
    cols, cell, _report = load(out)
    assert case in set(cols["case"])
    if case == "t1":
        rho = cols["rho"][np.array(cols["case"]) == "t1"]
        assert np.abs(rho - cell["constraints"]["delta1"]).max() <= 1e-6
        # One stretch over the whole seam: one side followed, no jump.
        assert np.abs(np.diff(cols["track_d"])).max() < 10.0
    else:
        d = cols["track_d"][np.array(cols["case"]) == "limit"]
        assert set(np.round(np.abs(d), 9)) == {300.0}
