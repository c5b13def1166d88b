"""The discrete choices (issue 16, item 2): branch keys, home, turns inside the limits,
singular starts, and report.json's choices; judged from cell.json and trajectory.csv by
tests/support/plan_check.py (the tests' own DH chain, not the runtime's kinematics)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from tests.support.cells import SPIRAL, cell_toml
from tests.support.plan_check import check_plan, load
from weldgen.cell import load_cell
from weldgen.errors import CellError, JointLimitError, UnreachableError
from weldgen.io.plan_command import plan_cell_to_dir
from weldgen.planning.coordinator import plan

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
WRIST = (EXAMPLES / "wrist_singularity.toml").read_text()


def _plan(tmp_path: Path, text: str, name: str = "p", **kw) -> Path:
    """Plan ``text``; these tests judge branches and turns, not the weld speed, so the plan
    may slow down where an axis cannot follow at 10 mm/s (``speed_min``)."""
    if "speed_min" not in text:
        slow = "speed_min = 0.5"
        has = "[process]\n" in text
        text = _with(text, "process", slow) if has else text + f"\n[process]\n{slow}\n"
    cell = tmp_path / f"{name}.toml"
    cell.write_text(text)
    out = tmp_path / name
    plan_cell_to_dir(cell, out, figures=False, **kw)
    return out


def _with(text: str, section: str, line: str) -> str:
    """``text`` with ``line`` added at the top of ``[section]``."""
    return text.replace(f"[{section}]\n", f"[{section}]\n{line}\n", 1)


def test_bad_keys_are_refused(tmp_path: Path) -> None:
    for section, line, code in (
        ("robot", 'branch = "+x+"', "bad-branch"),
        ("robot", 'branch = "++"', "bad-branch"),
        ("table", 'branch = "++"', "bad-branch"),
        ("robot", "home_deg = [0, 0, 0, 0, 0, 200]", "home-outside-limits"),
        ("table", "home_deg = [0, 140, 0]", "home-outside-limits"),
    ):
        with pytest.raises(CellError) as err:
            _plan(tmp_path, _with(WRIST, section, line))
        assert err.value.code == code, line


def test_the_wrist_example_auto_stays_inside_the_limits(tmp_path: Path) -> None:
    """Before: ++ (the only branch) took q5 to -219 deg against [-180, 180]; auto finds
    the feasible branch, and every joint of it is inside its limits (the judge)."""
    out = _plan(tmp_path, WRIST)
    check_plan(out)
    cols, cell, report = load(out)
    choices = report["choices"]
    assert choices["requested"]["robot.branch"] == "auto"
    assert cell["robot"]["branch"] == "auto" and cell["robot"]["home"] is None
    assert len(choices["candidates"]) == 8  # one table branch (it never takes one) x 8
    infeasible = [c for c in choices["candidates"] if not c["feasible"]]
    assert any(c["arm_branch"] == "++-" for c in infeasible)
    assert any(o["axis"] == "q5" for c in infeasible for o in c["outside_limits"])
    assert cols["branch"][0] == choices["chosen"]["arm_branch"]


def test_an_asked_branch_is_planned_and_judged(tmp_path: Path) -> None:
    """An explicit branch: the branch column starts with it, and the judge's own FK and
    limits hold; an infeasible explicit branch is a JointLimitError naming the joint."""
    out = _plan(tmp_path, _with(WRIST, "robot", 'branch = "-++"'))
    check_plan(out)
    cols, cell, _report = load(out)
    assert cols["branch"][0] == "-++" and set(cols["branch"]) <= {"-++", "-+-"}
    assert cell["robot"]["branch"] == "-++"
    with pytest.raises(JointLimitError, match=r"q5 needs .*\[robot\] joint_limits_deg"):
        _plan(tmp_path, _with(WRIST, "robot", 'branch = "++-"'), name="q")
    # (on ++- the forearm passes through the table top: collisions allowed)
    out = _plan(tmp_path, _with(WRIST, "robot", 'branch = "++-"'), name="r",
                allow_outside_limits=True, allow_collisions=True)  # fmt: skip
    assert load(out)[0]["branch"][0] == "++-"


def test_home_picks_the_feasible_branch_nearest_it(tmp_path: Path) -> None:
    """With home_deg at the first sample of one feasible alternative, that one is chosen,
    with turns that put its first sample nearest home; among those whose bodies clear,
    when the clearance is checked (on +++ the forearm passes through the pipe)."""
    auto = _plan(tmp_path, (EXAMPLES / "skewed_pipe.toml").read_text().replace(
        'branch = "+--"', 'branch = "auto"'), name="auto")  # fmt: skip
    report = load(auto)[2]
    feasible = [c for c in report["choices"]["candidates"] if c["feasible"]]
    assert len(feasible) >= 2
    target = next(c for c in feasible if c["arm_branch"] == "+++")
    asked = _plan(
        tmp_path,
        (EXAMPLES / "skewed_pipe.toml").read_text().replace('branch = "+--"', 'branch = "+++"'),
        name="asked",
        allow_collisions=True,
    )
    home = np.degrees([load(asked)[0][f"q{k}"][0] for k in range(1, 7)])
    text = (
        (EXAMPLES / "skewed_pipe.toml")
        .read_text()
        .replace('branch = "+--"', "home_deg = [" + ", ".join(repr(float(v)) for v in home) + "]")
    )
    # Home's rule alone: the clearance stage off.
    (tmp_path / "home.toml").write_text(text)
    p = plan(load_cell(tmp_path / "home.toml"), clearance=False)
    assert p.choices["chosen"]["arm_branch"] == "+++" == target["arm_branch"]
    assert p.choices["chosen"]["home_distance_rad"] <= 1e-9
    # As weldgen plan plans it: +++ collides, the next feasible candidate that clears.
    out = _plan(tmp_path, text, name="home")
    check_plan(out)
    cols, cell, report = load(out)
    assert cols["branch"][0] == "+--" == report["choices"]["chosen"]["arm_branch"]
    assert "clear" in report["choices"]["rule"]
    assert np.allclose(cell["robot"]["home"], np.radians(home))


def test_the_table_branch_key_and_home(tmp_path: Path) -> None:
    """The paper's layout (cells.SPIRAL_LAYOUT, the pitch through 180 deg): [table] branch
    picks the branch (the other one flips the part out of reach, an error naming it),
    [table] home_deg the one nearest it; judged."""
    # the arm's joints may turn +-360 deg: on the "+" table no branch of it fits +-180
    wide = "[robot]\njoint_limits_deg = [" + ", ".join(["[-360, 360]"] * 6) + "]\n"

    # (its arm passes through the table top: these tests judge the table's branch, so
    # every plan here allows collisions)
    def text(line: str) -> str:
        return cell_toml(SPIRAL, extra=wide).replace("[table]\n", f"[table]\n{line}\n", 1)

    out = _plan(tmp_path, text('branch = "+"'), name="plus", allow_collisions=True)
    check_plan(out)
    cols, cell, report = load(out)
    assert report["choices"]["chosen"]["table_branch"] == "+" == cell["table"]["branch"]
    pitch = np.degrees(cols["tbl_q2"])
    # the pitch passes 180 deg = -180 deg, as in the paper's Fig. 8
    assert np.ptp(pitch) > 300 and (np.abs(pitch) >= 179).any()
    with pytest.raises(UnreachableError, match="table -"):
        _plan(tmp_path, text('branch = "-"'), name="minus", allow_collisions=True)
    minus = _plan(tmp_path, text('branch = "-"'), name="minus2", allow_unreachable=True,
                  allow_collisions=True)  # fmt: skip
    firsts = {
        sign: [float(np.degrees(load(d)[0][f"tbl_q{k}"][0])) for k in (2, 3)]
        for sign, d in (("+", out), ("-", minus))
    }
    for sign in "+-":
        home = f"home_deg = [0, {firsts[sign][0]!r}, {firsts[sign][1]!r}]"
        out = _plan(tmp_path, text(home), name=f"h{sign}",
                    allow_unreachable=True, allow_collisions=True)  # fmt: skip
        choices = load(out)[2]["choices"]
        assert choices["chosen"]["table_branch"] == sign
        assert len({c["table_branch"] for c in choices["candidates"]}) == 1
    auto = load(_plan(tmp_path, text(""), name="auto", allow_collisions=True))[2]["choices"]
    assert auto["chosen"]["table_branch"] == "+"
    assert any(c["table_branch"] == "-" and c["unreachable_samples"] for c in
               auto["candidates"])  # fmt: skip


def _pipe(lam: str) -> str:
    """A horizontal pipe on the Section V table whose circumferential seam meets the
    table's roll singularity at lam = 0 (the normal along the roll axis, Tbl z)."""
    return (
        "[table]\npart = { xyz = [0, 0, 200], rpy_deg = [0, 90, 0] }\n"
        '[part]\nsurface = "r - 100"\n'
        f'[seam]\nr = "100"\nalpha = "pi + lam/100"\nz = "0"\nlam = {lam}\n'
    )


@pytest.mark.parametrize("lam", ["[0, 200]", "[-100, 100]", "[-200, 0]"])
def test_a_seam_on_the_roll_singularity_has_no_step(tmp_path: Path, lam: str) -> None:
    """Start, middle, end on the singularity. Before, the start case stepped tbl_q3 by 90
    deg, q6 by 83 deg and the track by 81.5 mm between samples 0 and 1. The bound: every
    axis's largest step is at most 1.1 times its largest step between samples more than
    3 samples away from the singular one, plus 1e-9 (the regular neighbours' need)."""
    out = _plan(tmp_path, _pipe(lam))
    check_plan(out)
    cols, _cell, _report = load(out)
    n = len(cols["s"])
    singular = int(np.argmin(np.abs(cols["lam"])))
    far = np.abs(np.arange(n - 1) + 0.5 - singular) > 3
    for name in ("tbl_q2", "tbl_q3", "track_d", *(f"q{k}" for k in range(1, 7))):
        step = np.abs(np.diff(cols[name]))
        assert step.max() <= 1.1 * step[far].max() + 1e-9, (name, step.max(), step[far].max())


def test_auto_reports_every_alternative_and_reruns_are_identical(tmp_path: Path) -> None:
    # the example asks for the paper's branches of the arm and the table: "auto" for both
    text = re.sub(r"(?m)^branch = .*$", "", (EXAMPLES / "skewed_pipe.toml").read_text())
    a = _plan(tmp_path, text, name="a")
    b = _plan(tmp_path, text, name="b")
    assert (a / "trajectory.csv").read_bytes() == (b / "trajectory.csv").read_bytes()
    check_plan(a)
    choices = load(a)[2]["choices"]
    assert len(choices["candidates"]) == 16
    for c in choices["candidates"]:
        assert {"feasible", "limit_margin", "singular_margin", "motion"} <= set(c) or c["skipped"]
    chosen = choices["chosen"]
    best = max(c["limit_margin"] for c in choices["candidates"] if c["feasible"])
    assert chosen["feasible"] and chosen["limit_margin"] >= best - choices["margin_tolerance"]
