"""The smooth redundancy resolution (docs/redundancy.md) against the paper's rule.

The judge (tests/support/plan_check.py) recomputes every row from cell.json and
trajectory.csv; the convergence test reads the plan's track positions (what trajectory.csv
writes, at full precision) and takes its own finite differences.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.support.plan_check import check_plan, finite_differences, load
from weldgen.cell import loads_cell
from weldgen.cli import main
from weldgen.errors import CellError
from weldgen.planning.coordinator import plan

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
PAPER = '\n[redundancy]\nmethod = "paper"\n'


def _plan(tmp_path: Path, text: str, name: str, *extra: str) -> Path:
    cell = tmp_path / f"{name}.toml"
    cell.write_text(text)
    out = tmp_path / name
    argv = ["plan", str(cell), "-o", str(out), "-q", "--no-figures", "--force", *extra]
    assert main(argv) == 0
    return out


@pytest.mark.parametrize("name", sorted(p.stem for p in EXAMPLES.glob("*.toml")))
def test_every_example_plans_smoothly_within_the_judge(tmp_path: Path, name: str) -> None:
    """The default method on every example: the judge's corridor, limits and smooth rows."""
    # (the layout search's poor start collides by design: planned with collisions allowed)
    extra = ("--allow-collisions",) if name == "skewed_pipe_poor_layout" else ()
    out = _plan(tmp_path, (EXAMPLES / f"{name}.toml").read_text(), name, *extra)
    check_plan(out)
    cell = json.loads((out / "cell.json").read_text())
    assert cell["redundancy"] == {"method": "smooth", "tolerance": 1.0}


def test_the_wrist_example_crosses_instead_of_jumping(tmp_path: Path) -> None:
    """The paper's rule moves the track 524 mm between two samples where the wrist
    constraint's side switches; the smooth path crosses within speed * dt, and reports the
    few samples where the constraint cannot hold on the way. On the paper's ++ branch,
    where the constraint acts ("auto" takes -++, where it does not; the wrist's limits
    widened as that branch needs)."""
    text = (
        (EXAMPLES / "wrist_singularity.toml")
        .read_text()
        .replace(
            "[robot]\n",
            '[robot]\nbranch = "++-"\njoint_limits_deg = [[-180, 180], [-180, 180], [-180, 180], '
            "[-360, 360], [-360, 360], [-360, 360]]\n",
            1,
        )
        .replace("[process]\n", "[process]\nspeed_min = 2\n", 1)
    )  # the wrist joints need it there
    # (on ++- the forearm passes through the table top: collisions allowed)
    smooth = _plan(tmp_path, text, "smooth", "--allow-collisions")
    paper = _plan(tmp_path, text + PAPER, "paper", "--allow-collisions")
    cols, cell, report = load(smooth)
    pcols, _, preport = load(paper)
    dt = cols["t"][1] - cols["t"][0]
    assert np.abs(np.diff(pcols["track_d"])).max() == pytest.approx(524.18, abs=0.01)
    assert np.abs(np.diff(cols["track_d"])).max() <= cell["track"]["speed"] * dt
    red = report["redundancy"]
    assert red["smooth_samples"] >= 1 and red["windows"] >= 1
    assert 0 < red["wrist_not_kept_samples"] <= 10
    over = np.abs(cols["cos_q5"]) > cell["constraints"]["delta5"] + 1e-9
    assert int(over.sum()) == red["wrist_not_kept_samples"]
    assert report["constraints"]["wrist_infeasible_samples"] >= red["wrist_not_kept_samples"]
    assert preport["redundancy"]["method"] == "paper"
    assert preport["redundancy"]["smooth_samples"] == 0


def test_the_paper_method_keeps_the_papers_cases(tmp_path: Path) -> None:
    """method = "paper" is the rule as printed: the skewed pipe's ta/tb stretches, the
    cusps where the case switches, no departure; the smooth method keeps the same cases
    (every row within the tolerance) and moves the track only near the switches."""
    text = (EXAMPLES / "skewed_pipe.toml").read_text()
    paper = _plan(tmp_path, text + PAPER, "paper")
    smooth = _plan(tmp_path, text, "smooth")
    pcols, _, preport = load(paper)
    cols, _, report = load(smooth)
    assert preport["cases"]["ta"] == 847 and preport["cases"]["tb"] == 247
    assert list(cols["case"]) == list(pcols["case"])
    assert preport["redundancy"]["max_track_departure_mm"] == 0
    red = report["redundancy"]
    assert red["windows"] == 2 and red["smooth_samples"] == 0
    assert red["max_H_departure_mm"] <= red["tolerance_mm"]
    moved = np.abs(cols["track_d"] - pcols["track_d"]) > 0
    s = cols["s"]
    for lo, hi in red["windows_s_mm"]:
        moved &= ~((s >= lo) & (s <= hi))
    assert not moved.any()
    check_plan(paper)


def test_reruns_are_byte_identical(tmp_path: Path) -> None:
    text = (EXAMPLES / "wrist_singularity.toml").read_text()
    a, b = _plan(tmp_path, text, "a"), _plan(tmp_path, text, "b")
    assert (a / "trajectory.csv").read_bytes() == (b / "trajectory.csv").read_bytes()
    ra, rb = (json.loads((x / "report.json").read_text()) for x in (a, b))
    ra.pop("time_s"), rb.pop("time_s")
    assert ra == rb


def _peaks(spacing: float, method: str = "smooth") -> dict[str, float]:
    text = (EXAMPLES / "skewed_pipe.toml").read_text()
    assert text.count("spacing = 2\n") == 1
    text = text.replace("spacing = 2\n", f"spacing = {spacing}\n")
    cell = loads_cell(text + f'\n[redundancy]\nmethod = "{method}"\n')
    p = plan(cell, allow_over_limits=method == "paper")  # the paper's rule exceeds them
    v, a = finite_differences(p.track_d, p.weld.t)
    _, a1 = finite_differences(p.q[:, 0], p.weld.t)
    return {"v": float(np.abs(v).max()), "a": float(np.abs(a).max()), "a1": float(np.abs(a1).max())}


def test_peak_track_speed_and_acceleration_do_not_depend_on_the_spacing() -> None:
    """Issue item 6: at 2, 0.2 and 0.02 mm (1094, 10935 and 109,348 samples) the peak
    track speed and acceleration, and joint 1's peak acceleration, agree within 5 % and
    stay within [track] speed and accel (1000 mm/s, 2000 mm/s^2). The paper's rule grows
    without bound there (measured: 205, 4776 and 173,049 mm/s^2)."""
    peaks = [_peaks(s) for s in (2.0, 0.2, 0.02)]
    for key in ("v", "a", "a1"):
        values = [p[key] for p in peaks]
        assert max(values) <= 1.05 * min(values), (key, values)
    assert all(p["v"] <= 1000 and p["a"] <= 2000 for p in peaks)
    assert _peaks(0.2, "paper")["a"] > 10 * peaks[1]["a"]


def test_redundancy_keys_are_validated() -> None:
    base = (EXAMPLES / "skewed_pipe.toml").read_text()
    cell = loads_cell(base)
    assert (cell.redundancy.method, cell.redundancy.tolerance) == ("smooth", 1.0)
    assert loads_cell(base + '[redundancy]\nmethod = "paper"\ntolerance = 0.5\n').redundancy \
        .tolerance == 0.5  # fmt: skip
    for bad, words in (
        ('method = "smoothe"', 'must be one of "smooth", "paper"'),
        ("method = 1", "expected a string"),
        ("tolerance = 0", "must be > 0 mm"),
        ('tolerance = "1"', "expected a number"),
        ("window = 3", "unknown key"),
    ):
        with pytest.raises(CellError, match="redundancy") as err:
            loads_cell(base + f"[redundancy]\n{bad}\n")
        assert words in str(err.value)


@pytest.mark.parametrize(
    "change",
    [("delta1 = 100", "delta1 = 990"), ("limits = [-2000, 2000]", "limits = [-300, 300]")],
    ids=["shoulder", "track-limits"],
)
def test_constrained_cells_plan_smoothly_within_the_judge(tmp_path: Path, change) -> None:
    """The shoulder constraint and the track limits active: the smooth plan keeps them
    (the judge: rho >= delta1 and the limits on every row), the corridor and the track's
    speed and acceleration limits."""
    text = (EXAMPLES / "skewed_pipe.toml").read_text().replace(*change)
    out = _plan(tmp_path, text, "cell")
    check_plan(out)
