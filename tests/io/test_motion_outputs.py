"""The speed and acceleration of every axis in trajectory.csv and report.json's ``limits``.

The judge recomputes from trajectory.csv's positions and cell.json alone, with its own
finite differences (never weldgen.planning.motion); the module's own scheme is checked on
synthetic motions whose derivatives are known exactly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.support.plan_check import finite_differences, load
from weldgen.cli import main
from weldgen.planning.motion import derivatives

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


# At the default limits the wrist example's track step (1298 mm/s, 13.2 m/s^2) and joint 1
# (541 deg/s^2) cannot follow 10 mm/s and the plan stops (WeldSpeedError, docs/errors.md;
# tests/planning/test_weld_speed.py): these limits let it run at constant speed.
RELAXED = {
    "[robot]": "joint_accel_deg_s2 = [900, 900, 900, 900, 900, 900]",
    "[track]": "speed = 2000\naccel = 20000",
}


@pytest.fixture(scope="module")
def wrist(tmp_path_factory) -> Path:
    """The wrist example planned by the paper's rule (``[redundancy] method = "paper"``),
    whose 524 mm track step is what these tests measure, with limits relaxed so that the
    weld-speed check lets it through; the smooth method's plan is judged in
    tests/planning/test_smooth.py."""
    d = tmp_path_factory.mktemp("wrist_motion")
    text = (EXAMPLES / "wrist_singularity.toml").read_text()
    for section, lines in RELAXED.items():
        assert text.count(f"\n{section}\n") == 1
        text = text.replace(f"\n{section}\n", f"\n{section}\n{lines}\n")
    cell = d / "cell.toml"
    cell.write_text(text + '\n[redundancy]\nmethod = "paper"\n')
    assert main(["plan", str(cell), "-o", str(d / "plan"), "-q", "--no-figures"]) == 0
    return d / "plan"


def _position_columns(cols: dict) -> list[str]:
    K = sum(1 for name in cols if name.startswith("tbl_q"))
    return [*(f"tbl_q{k + 1}" for k in range(K)), "track_d", *(f"q{k}" for k in range(1, 7))]


@pytest.mark.parametrize("which", ["skewed", "wrist"])
def test_speed_and_accel_columns_are_the_finite_differences(which, plan_dir, wrist):
    cols, _, _ = load(plan_dir if which == "skewed" else wrist)
    names = list(cols)
    positions = _position_columns(cols)
    tail = [*(f"v_{n}" for n in positions), *(f"a_{n}" for n in positions)]
    assert names[-len(tail) :] == tail
    assert names[names.index("reachable") + 1 :] == tail
    t = cols["t"]
    h = float(np.mean(np.diff(t)))
    assert np.abs(np.diff(t) - h).max() <= 1e-9 * h  # a uniform grid
    for name in positions:
        x = cols[name]
        v, a = finite_differences(x, t)
        assert np.isfinite(cols[f"v_{name}"]).all() and np.isfinite(cols[f"a_{name}"]).all()
        scale_v = max(1.0, float(np.abs(v).max()))
        scale_a = max(1.0, float(np.abs(a).max()))
        # Rounding only: x up to 2000 mm, h^2 = 0.04 s^2 (or 4 s^2 at 20 mm spacing).
        tol = 1e-12 * max(1.0, float(np.abs(x).max())) / h**2
        assert np.abs(cols[f"v_{name}"] - v).max() <= 1e-9 * scale_v + tol, name
        assert np.abs(cols[f"a_{name}"] - a).max() <= 1e-9 * scale_a + tol, name


def _judge_axes(cell: dict, cols: dict) -> dict[str, tuple[str, list[float], float, float]]:
    """name -> (column, [lo, hi], speed limit, accel limit), from cell.json alone."""
    robot, track, table = cell["robot"], cell["track"], cell["table"]
    axes = {"track": ("track_d", track["limits"], track["speed"], track["accel"])}
    for k, name in enumerate(robot["joint_names"]):
        axes[name] = (f"q{k + 1}", robot["joint_limits"][k], robot["joint_speed"][k],
                      robot["joint_accel"][k])  # fmt: skip
    for j in range(len(table["dh"])):
        axes[f"table_{j + 1}"] = (f"tbl_q{j + 1}", table["joint_limits"][j],
                                  table["joint_speed"][j], table["joint_accel"][j])  # fmt: skip
    return axes


@pytest.mark.parametrize("which", ["skewed", "wrist"])
def test_the_limits_report_agrees_with_the_columns_and_cell_json(which, plan_dir, wrist):
    cols, cell, report = load(plan_dir if which == "skewed" else wrist)
    section = report["limits"]
    judged = _judge_axes(cell, cols)
    assert list(section["axes"]) == list(judged)
    assert list(report)[-4:] == ["limits", "speed", "clearance", "time_s"]
    s = cols["s"]
    out = []
    for name, (column, (lo, hi), v_max, a_max) in judged.items():
        got = section["axes"][name]
        x, v, a = cols[column], np.abs(cols[f"v_{column}"]), np.abs(cols[f"a_{column}"])
        assert got["column"] == column
        assert got["position_limits"] == [lo, hi]
        assert got["position_range"] == [x.min(), x.max()]
        assert got["position_margin"] == pytest.approx(min(x.min() - lo, hi - x.max()), abs=1e-12)
        assert got["peak_speed"] == pytest.approx(v.max(), rel=1e-12, abs=1e-15)
        assert got["peak_accel"] == pytest.approx(a.max(), rel=1e-12, abs=1e-15)
        assert got["peak_speed_at_s_mm"] == s[np.argmax(v)]
        assert got["peak_accel_at_s_mm"] == s[np.argmax(a)]
        assert (got["speed_limit"], got["accel_limit"]) == (v_max, a_max)
        assert got["speed_margin"] == pytest.approx(v_max - v.max(), rel=1e-12, abs=1e-12)
        assert got["accel_margin"] == pytest.approx(a_max - a.max(), rel=1e-12, abs=1e-12)
        assert got["speed_ratio"] == pytest.approx(v.max() / v_max, rel=1e-12, abs=1e-15)
        assert got["accel_ratio"] == pytest.approx(a.max() / a_max, rel=1e-12, abs=1e-15)
        inside = lo <= x.min() and x.max() <= hi and v.max() <= v_max and a.max() <= a_max
        assert got["within_limits"] is bool(inside), name
        if not inside:
            out.append(name)
    assert section["out_of_limits"] == out
    assert section["axes_out_of_limits"] == len(out)


def test_the_wrist_example_is_inside_its_position_limits(wrist):
    """Before the discrete choices the ++ branch took q5 39 deg beyond [-180, 180] and the
    track stepped 524 mm across the wrist constraint; "auto" plans the feasible branch
    (docs/examples.md): every axis inside its position limits, the report says so."""
    _, _, report = load(wrist)
    section = report["limits"]
    assert all(axis["position_margin"] >= -1e-9 for axis in section["axes"].values())
    assert "q5" not in section["out_of_limits"]
    assert report["choices"]["chosen"]["feasible"] is True


def test_fixed_table_joints_do_not_move(plan_dir):
    cols, cell, report = load(plan_dir)
    assert cell["table"]["fixed"] == {"1": 0.0}
    assert not np.any(cols["v_tbl_q1"]) and not np.any(cols["a_tbl_q1"])
    assert report["limits"]["axes"]["table_1"]["fixed"] is True
    assert report["limits"]["axes"]["table_2"]["fixed"] is False


# -- the scheme itself, on motions whose derivatives are known --------------------------


@pytest.mark.parametrize("n", [3, 4, 5, 50])
@pytest.mark.parametrize("uniform", [True, False])
def test_the_scheme_is_exact_for_quadratics(n, uniform):
    rng = np.random.default_rng(n)
    t = np.linspace(0.0, 3.0, n) if uniform else np.cumsum(rng.uniform(0.1, 0.5, n))
    c = np.array([[2.0, -0.5], [-1.5, 30.0], [0.75, -4.0]])  # two axes: x = c0 + c1 t + c2 t^2
    x = c[0] + c[1] * t[:, None] + c[2] * t[:, None] ** 2
    v, a = derivatives(x, t)
    np.testing.assert_allclose(v, c[1] + 2 * c[2] * t[:, None], rtol=0, atol=1e-11)
    np.testing.assert_allclose(a, np.broadcast_to(2 * c[2], x.shape), rtol=0, atol=1e-10)


def test_the_scheme_is_second_order_at_the_ends_too():
    errors = []
    for n in (41, 81, 161):
        t = np.linspace(0.0, 2.0, n)
        v, a = derivatives(np.sin(t), t)
        errors.append([np.abs(v - np.cos(t)).max(), np.abs(a + np.sin(t)).max(),
                       abs(v[0] - 1.0), abs(a[-1] + np.sin(2.0))])  # fmt: skip
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert (ratios > 3.5).all(), ratios  # halving h divides each error by about 4


def test_one_and_two_samples():
    v, a = derivatives(np.array([[5.0, -1.0]]), np.array([0.0]))
    assert v.tolist() == [[0.0, 0.0]] and a.tolist() == [[0.0, 0.0]]
    v, a = derivatives(np.array([1.0, 4.0]), np.array([0.0, 0.5]))
    assert v.tolist() == [6.0, 6.0] and a.tolist() == [0.0, 0.0]
