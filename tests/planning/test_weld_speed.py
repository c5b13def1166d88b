"""The weld speed as a process requirement (issue 16, item 4): docs/examples.md, *The weld
speed against the limits*, and docs/errors.md, ``WeldSpeedError``.

The judge recomputes from cell.json and trajectory.csv alone, with its own finite differences
on the (possibly non-uniform) times of trajectory.csv; it never imports
weldgen.planning.weld_speed or weldgen.planning.motion. Cells are planned through the command
line, as a user would.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from tests.support.plan_check import finite_differences, load
from weldgen.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
EXAMPLE = EXAMPLES / "skewed_pipe.toml"
TOL = 1e-6  # relative, as documented; plus rounding (below)
ERROR = re.compile(
    r"^weldgen: error: (?P<axis>\w+) cannot follow the weld speed of (?P<speed>[\d.]+) mm/s "
    r"\(\[process\] speed\): samples (?P<i>\d+)-(?P<j>\d+) \(s = (?P<a>[\d.]+)\.\.(?P<b>[\d.]+)"
    r" mm\) need (?P<need>[\d.e+]+) (?P<unit>\S+) of (?P<quantity>speed|acceleration), allowed "
    r"(?P<allowed>[\d.e+]+) \S+ \((?P<key>[^)]+)\)(?: \(also beyond its limits: [\w, ]+\))?; "
    r"every axis is within its limits at a constant weld speed of (?P<works>[\d.e+-]+) mm/s, "
    r"or give \[process\] speed_min to slow down only where needed$"
)
TOO_HIGH = re.compile(
    r"^weldgen: error: (?P<axis>\w+) cannot follow even at \[process\] speed_min = "
    r"(?P<speed_min>[\d.]+) mm/s: samples (?P<i>\d+)-(?P<j>\d+) \(s = [\d.]+\.\.[\d.]+ mm\) .*; "
    r"speed_min is too high there: every axis is within its limits with speed_min <= "
    r"(?P<works>[\d.e+-]+) mm/s$"
)


# -- the judge ---------------------------------------------------------------------------


def _axes(cell: dict) -> dict[str, tuple[str, float, float]]:
    """Every moving axis: name -> (column, speed limit, acceleration limit), from cell.json."""
    robot, track, table = cell["robot"], cell["track"], cell["table"]
    axes = {"track": ("track_d", track["speed"], track["accel"])}
    for k, name in enumerate(robot["joint_names"]):
        axes[name] = (f"q{k + 1}", robot["joint_speed"][k], robot["joint_accel"][k])
    for j in range(len(table["dh"])):
        if str(j + 1) not in table["fixed"]:
            axes[f"table_{j + 1}"] = (f"tbl_q{j + 1}", table["joint_speed"][j],
                                      table["joint_accel"][j])  # fmt: skip
    return axes


def _ratios(out: Path, limits: Path | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per axis, ``|v| / v_lim`` and ``|a| / a_lim`` at every sample of the plan ``out``, by
    the judge's differences on trajectory.csv's ``t``; the limits of ``limits`` (a plan
    folder, default ``out``)."""
    cols, cell, _ = load(out)
    if limits is not None:
        cell = json.loads((limits / "cell.json").read_text())
    ratios = {}
    for name, (column, v_lim, a_lim) in _axes(cell).items():
        v, a = finite_differences(cols[column], cols["t"])
        ratios[name] = (np.abs(v) / v_lim, np.abs(a) / a_lim)
    return ratios


def _assert_within_limits(out: Path) -> None:
    for name, (rv, ra) in _ratios(out).items():
        # Rounding of the differences: positions up to ~2000 mm or ~10 rad, relative 1e-15.
        assert rv.max() <= 1 + TOL, (name, "speed", rv.max())
        assert ra.max() <= 1 + TOL, (name, "acceleration", ra.max())


def _max_constant_speed(out: Path, speed: float, limits: Path) -> tuple[float, str]:
    """From a plan at the constant weld speed ``speed``: the largest constant weld speed at
    which every axis keeps the limits of the plan folder ``limits`` (speeds scale with the
    weld speed, accelerations with its square), and the axis that sets it."""
    best = {
        name: min(speed / rv.max(), speed / np.sqrt(ra.max()))
        for name, (rv, ra) in _ratios(out, limits).items()
    }
    axis = min(best, key=best.__getitem__)
    return float(best[axis]), axis


# -- planning through the command line ---------------------------------------------------


def _cell(
    tmp: Path,
    name: str,
    *,
    spacing: float = 20,
    speed: float = 10,
    speed_min: float | None = None,
    extra: str = "",
    base: Path = EXAMPLE,
) -> Path:
    """``base`` with ``[process]`` speed, spacing and speed_min set, and the line of
    ``extra`` (``"[section]\nkey = value"``) added to its section."""
    text = base.read_text()
    assert text.count("\nspeed = 10\n") == 1 and text.count("\nspacing = 2\n") == 1
    process = f"\nspeed = {speed!r}\nspacing = {spacing!r}\n"
    if speed_min is not None:
        process += f"speed_min = {speed_min!r}\n"
    text = text.replace("\nspeed = 10\nspacing = 2\n", process)
    if extra:
        section, line = extra.split("\n", 1)
        assert text.count(f"\n{section}\n") == 1
        text = text.replace(f"\n{section}\n", f"\n{section}\n{line}\n")
    path = tmp / f"{name}.toml"
    path.write_text(text)
    return path


def _plan(
    cell: Path, out: Path, capsys: pytest.CaptureFixture[str], *extra: str
) -> tuple[int, str]:
    capsys.readouterr()
    code = main(["plan", str(cell), "-o", str(out), "-q", "--no-figures", *extra])
    return code, capsys.readouterr().err.strip()


# q1 peaks at 0.66 deg/s at 20 mm spacing and 10 mm/s; the acceleration limits as by default.
SLOW_Q1 = (
    "[robot]\njoint_speed_deg_s = [0.4, 180, 180, 180, 180, 180]\n"
    "joint_accel_deg_s2 = [450, 450, 450, 450, 450, 450]"
)


@pytest.fixture(scope="module")
def free(tmp_path_factory) -> Path:
    """The example at 20 mm spacing and its default limits: within them at 10 mm/s."""
    d = tmp_path_factory.mktemp("free")
    assert main(["plan", str(_cell(d, "free")), "-o", str(d / "plan"), "-q", "--no-figures"]) == 0
    return d / "plan"


@pytest.fixture(scope="module")
def slow(tmp_path_factory) -> Path:
    """The same cell with q1 limited to 0.4 deg/s, planned at a low enough constant speed, for
    its cell.json."""
    d = tmp_path_factory.mktemp("slow")
    cell = _cell(d, "slow", speed=1, extra=SLOW_Q1)
    assert main(["plan", str(cell), "-o", str(d / "plan"), "-q", "--no-figures"]) == 0
    return d / "plan"


def test_a_cell_within_its_limits_keeps_the_constant_weld_speed(free):
    cols, cell, report = load(free)
    assert cell["process"]["speed_min"] is None
    assert np.array_equal(cols["t"], cols["s"] / 10)
    _assert_within_limits(free)
    speed = report["speed"]
    assert speed["reduced"] is False and speed["slowed"] == []
    assert speed["weld_speed_mm_s"] == 10 and speed["min_speed_mm_s"] == 10
    assert speed["time_s"] == speed["time_at_weld_speed_s"] == cols["t"][-1]
    works, axis = _max_constant_speed(free, 10, free)
    assert speed["max_constant_speed_axis"] == axis
    assert speed["max_constant_speed_mm_s"] == pytest.approx(works, rel=1e-9)
    assert list(report)[-4:] == ["limits", "speed", "clearance", "time_s"]


def test_speed_min_changes_nothing_where_every_axis_follows(free, tmp_path, capsys):
    code, err = _plan(_cell(tmp_path, "window", speed_min=5), tmp_path / "plan", capsys)
    assert (code, err) == (0, "")
    assert (tmp_path / "plan" / "trajectory.csv").read_bytes() == (
        free / "trajectory.csv"
    ).read_bytes()
    folders = (tmp_path / "plan", free)
    with_min, without = (json.loads((d / "report.json").read_text()) for d in folders)
    del with_min["time_s"], without["time_s"]
    assert with_min == without
    cell_with, cell_without = (json.loads((d / "cell.json").read_text()) for d in folders)
    assert cell_with["process"].pop("speed_min") == 5
    cell_without["process"].pop("speed_min")
    assert cell_with == cell_without


def test_an_axis_too_slow_stops_the_plan_naming_it_and_a_weld_speed_that_works(
    free, slow, tmp_path, capsys
):
    code, err = _plan(_cell(tmp_path, "tight", extra=SLOW_Q1), tmp_path / "out", capsys)
    assert code == 2 and not (tmp_path / "out").exists()
    found = ERROR.match(err)
    assert found, err
    assert err.count("\n") == 0
    assert found["axis"] == "q1" and found["quantity"] == "speed"
    assert found["key"] == "[robot] joint_speed_deg_s[0]"
    assert float(found["allowed"]) == 0.4 and found["unit"] == "deg/s"
    # The judge: the same path (the track does not depend on the speed limits) at 10 mm/s
    # against the tight limits of `slow`'s cell.json.
    ratios = _ratios(free, slow)
    over = ratios["q1"][0] > 1 + TOL
    i, j = int(found["i"]), int(found["j"])
    assert over[i : j + 1].all() and (i == 0 or not over[i - 1])
    assert j + 1 == len(over) or not over[j + 1]
    cols, _, _ = load(free)
    where = (float(found["a"]), float(found["b"]))
    assert where == pytest.approx((cols["s"][i], cols["s"][j]), abs=0.05)
    need = ratios["q1"][0][i : j + 1].max() * 0.4  # deg/s
    assert float(found["need"]) == pytest.approx(need, rel=1e-3)
    works, axis = _max_constant_speed(free, 10, slow)
    assert axis == "q1"
    proposed = float(found["works"])
    # The judge's speed is the fixed path's (at 10 mm/s); the smooth track's profile is
    # made for the weld speed, so the error re-plans and may propose somewhat less.
    assert 0.8 * works <= proposed <= works
    # That speed really works, and a little more does not.
    at = _cell(tmp_path, "at", speed=proposed * 0.999, extra=SLOW_Q1)
    assert _plan(at, tmp_path / "at", capsys) == (0, "")
    _assert_within_limits(tmp_path / "at")
    above = _cell(tmp_path, "above", speed=proposed * 1.01, extra=SLOW_Q1)
    code, err = _plan(above, tmp_path / "above", capsys)
    assert code == 2 and ERROR.match(err)["axis"] == "q1", err


def test_with_speed_min_the_plan_slows_down_only_where_needed(free, slow, tmp_path, capsys):
    out = tmp_path / "p"
    assert _plan(_cell(tmp_path, "window", speed_min=2, extra=SLOW_Q1), out, capsys) == (0, "")
    _assert_within_limits(out)
    cols, cell, report = load(out)
    ref, _, _ = load(free)
    assert cell["process"]["speed_min"] == 2
    # The samples keep their s and their positions; only the times change.
    for name in ("s", "lam", "track_d", "q1", "q2", "q3", "q4", "q5", "q6", "tbl_q2", "tbl_q3"):
        assert np.array_equal(cols[name], ref[name]), name
    ds_dt = np.diff(cols["s"]) / np.diff(cols["t"])  # each interval's mean weld speed
    assert (ds_dt >= 2 * (1 - 1e-12)).all() and (ds_dt <= 10 * (1 + 1e-12)).all()
    slowed = ds_dt < 10 * (1 - 1e-12)
    assert slowed.any() and not slowed.all()
    # Where the constant speed was too fast (the error's samples), it is slower.
    over = _ratios(free, slow)["q1"][0] > 1 + TOL
    section = report["speed"]
    assert section["reduced"] is True
    marked = np.zeros(len(cols["s"]), dtype=bool)
    for stretch in section["slowed"]:
        a, b = stretch["samples"]
        marked[a : b + 1] = True
        assert stretch["s_mm"] == [cols["s"][a], cols["s"][b]]
        assert 2 <= stretch["min_speed_mm_s"] < 10
        assert stretch["limiting_axis"] == "q1"
    assert marked[over].all()
    # An interval is slower than the weld speed iff one of its ends is.
    assert np.array_equal(marked[:-1] | marked[1:], slowed)
    assert section["min_speed_mm_s"] >= 2
    assert section["time_s"] == pytest.approx(cols["t"][-1], rel=1e-12)
    assert section["time_at_weld_speed_s"] == pytest.approx(cols["s"][-1] / 10, rel=1e-12)
    assert section["time_s"] > section["time_at_weld_speed_s"]
    # The v_ and a_ columns follow the new times (the judge's differences, rounding only).
    for name in ("track_d", "q1", "q4", "tbl_q3"):
        v, a = finite_differences(cols[name], cols["t"])
        np.testing.assert_allclose(cols[f"v_{name}"], v, rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(cols[f"a_{name}"], a, rtol=1e-7, atol=1e-9)
    limits = report["limits"]
    assert "q1" not in limits["out_of_limits"] and limits["axes"]["q1"]["speed_ratio"] <= 1 + TOL


def test_a_speed_min_too_high_is_an_error_giving_one_that_works(tmp_path, capsys):
    code, err = _plan(_cell(tmp_path, "high", speed_min=9.5, extra=SLOW_Q1), tmp_path / "o", capsys)
    assert code == 2
    found = TOO_HIGH.match(err)
    assert found, err
    assert found["axis"] == "q1" and float(found["speed_min"]) == 9.5
    works = float(found["works"])
    assert 2 < works < 9.5
    ok = _cell(tmp_path, "ok", speed_min=works, extra=SLOW_Q1)
    assert _plan(ok, tmp_path / "ok", capsys) == (0, "")
    _assert_within_limits(tmp_path / "ok")
    cols = load(tmp_path / "ok")[0]
    assert (np.diff(cols["s"]) / np.diff(cols["t"])).min() >= works * (1 - 1e-9)


@pytest.mark.parametrize("value", [0, -1, 10.5])
def test_bad_speed_min_values_are_errors(tmp_path, capsys, value):
    code, err = _plan(_cell(tmp_path, "bad", speed_min=value), tmp_path / "o", capsys)
    assert code == 2
    assert err.endswith(
        f"[process] speed_min: must be in (0, 10] mm/s (at most [process] speed), got {value}"
    ), err


def test_the_wrist_example_stops_at_its_track_step_and_plans_with_speed_min(tmp_path, capsys):
    """The paper's rule steps the track 524 mm across the wrist constraint (docs/examples.md):
    at the default limits the plan stops there, and with speed_min it slows down there."""
    base = tmp_path / "wrist_paper.toml"  # the paper's rule on its ++ branch (docs/examples.md)
    base.write_text(
        (EXAMPLES / "wrist_singularity.toml")
        .read_text()
        .replace(
            "[robot]\n",
            '[robot]\nbranch = "++-"\njoint_limits_deg = [[-180, 180], [-180, 180], [-180, 180], '
            "[-360, 360], [-360, 360], [-360, 360]]\n",
            1,
        )
        + '\n[redundancy]\nmethod = "paper"\n'
    )
    # (on ++- the forearm passes through the table top, which the clearance check would
    # report first: collisions allowed, to see the weld speed's own error)
    allow = "--allow-collisions"
    code, err = _plan(_cell(tmp_path, "wrist", spacing=2, base=base), tmp_path / "o", capsys, allow)
    assert code == 2
    found = ERROR.match(err)
    assert found, err
    assert found["axis"] == "track" and (found["i"], found["j"]) == ("122", "123")
    assert found["key"] == "[track] accel" and float(found["works"]) == 3.885
    cell = _cell(tmp_path, "wrist_min", spacing=2, speed_min=2, base=base)
    assert _plan(cell, tmp_path / "p", capsys, allow) == (0, "")
    _assert_within_limits(tmp_path / "p")
    cols, _, report = load(tmp_path / "p")
    ds_dt = np.diff(cols["s"]) / np.diff(cols["t"])
    assert ds_dt.min() >= 2 and ds_dt.max() <= 10 * (1 + 1e-12)
    slowed = report["speed"]["slowed"]
    assert [s["limiting_axis"] for s in slowed] == ["track"]
    a, b = slowed[0]["samples"]
    assert a <= 122 and b >= 123
    slow_intervals = np.flatnonzero(ds_dt < 10 * (1 - 1e-12))
    assert slow_intervals.min() >= a - 1 and slow_intervals.max() <= b  # nowhere else
