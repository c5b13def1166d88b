"""weldgen plan for any arm of the OPW class: every catalogue arm, random arms of the class
in random DH spellings, on a horizontal and an oblique track; every row judged from
cell.json alone (tests/support/plan_check.py: the arm's own DH chain and joint signs).

The layout is scaled to the arm: the pipe of Section V (shortened) lies along the track in
front of the shoulder at a distance set by the arm's reach, below its shoulder height.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.support.arm_catalogue import ARMS
from tests.support.cells import SPIRAL, seam_sections, without_motion_limits
from tests.support.plan_check import check_plan, load
from weldgen.cell import loads_cell
from weldgen.cli import main

H = math.pi / 2


#: The OPW chain's standard DH rows (alpha, a, d, theta0) from (a1, a2, b, c1, c2, c3, c4),
#: written out here (docs/opw.md) so the test does not take them from weldgen.
def opw_rows(p: tuple[float, ...]) -> np.ndarray:
    a1, a2, b, c1, c2, c3, c4 = p
    return np.array(
        [
            [-H, a1, c1, 0.0],
            [0.0, c2, b, -H],
            [-H, -a2, 0.0, -H],
            [H, 0.0, c3, 0.0],
            [-H, 0.0, 0.0, 0.0],
            [0.0, 0.0, c4, math.pi],
        ]
    )


def respell(rows: np.ndarray, signs: np.ndarray, rng: np.random.Generator):
    """The same arm in another standard-DH spelling (same frames 0 and 6, same motion):
    z of an inner frame flipped (``alpha_i += pi``, ``alpha_{i+1} -= pi``, ``d_{i+1}``
    and joint ``i+1`` negated) or its x flipped (``a_i``, ``alpha_i`` negated,
    ``theta0_i`` and ``theta0_{i+1}`` turned by pi), and random joint zero offsets
    (``theta0_i += c``: the robot's zero moves by ``c``; returned so q can be compared)."""
    rows, signs = rows.copy(), signs.copy()
    for i in range(5):
        if rng.random() < 0.5:
            rows[i, 0] += math.pi
            rows[i + 1, 0] -= math.pi
            rows[i + 1, 2] *= -1
            rows[i + 1, 3] *= -1
            signs[i + 1] *= -1
        if rng.random() < 0.5:
            rows[i, 1] *= -1
            rows[i, 0] *= -1
            rows[i, 3] += math.pi
            rows[i + 1, 3] += math.pi
    rows[:, [0, 3]] = (rows[:, [0, 3]] + math.pi) % (2 * math.pi) - math.pi
    return rows, signs


def cell_text(
    rows: np.ndarray, signs, p, *, axis=(0.0, 1.0, 0.0), extra: str = "", branch: str = "auto"
) -> str:
    """A cell of the shortened Section V pipe for the arm of DH ``rows`` (rad) and ``signs``
    whose OPW parameters are ``p`` (for the layout only), on ``[robot] branch``."""
    a1, a2, _b, c1, c2, c3, _c4 = p
    reach = c2 + math.hypot(a2, c3)
    cols = (np.degrees(rows[:, 0]), rows[:, 1], rows[:, 2], np.degrees(rows[:, 3]))
    dh = ", ".join("[" + ", ".join(repr(float(c[i])) for c in cols) + "]" for i in range(len(rows)))
    u = np.asarray(axis, float) / np.linalg.norm(axis)
    return (
        f'[robot]\ndh = [{dh}]\njoint_sign = {[int(s) for s in signs]}\nbranch = "{branch}"\n'
        "joint_limits_deg = [[-360, 360], [-360, 360], [-360, 360], [-360, 360], "
        "[-360, 360], [-360, 360]]\n"
        "tool = { xyz = [0, 0, 200], rpy_deg = [0, 0, 0] }\n"
        f"[track]\norigin = {{ xyz = [0, 0, 0], rpy_deg = [0, 0, 0] }}\n"
        f"axis = [{float(u[0])!r}, {float(u[1])!r}, {float(u[2])!r}]\nlimits = [-2500, 2500]\n"
        f"[table]\nbase = {{ xyz = [{a1 + 0.45 * reach + 100:.3f}, 0, {c1 - 100:.3f}], "
        "rpy_deg = [0, 0, 90] }\npart = { xyz = [0, 0, -1000], rpy_deg = [0, 0, 0] }\n"
        + seam_sections({**SPIRAL, "lam": "[700, 1300]"})
        + "[torch]\nbeta1_deg = 15\nstickout = 15\n"
        "[process]\nspeed = 10\nspacing = 5\n"
        f"[constraints]\ndelta1 = 100\ndelta5 = 0.98\ntheta5 = true\n{extra}"
    )


def plan(tmp_path: Path, text: str, name: str = "out", *extra: str) -> Path:
    cell = tmp_path / f"{name}.toml"
    cell.write_text(text)
    out = tmp_path / name
    code = main(["plan", str(cell), "-o", str(out), "-q", "--no-figures", "--force", *extra])
    assert code == 0, text
    return out


OBLIQUE = (0.0, 0.97, 0.2)  # a track that climbs: no closed form where a1 != 0


@pytest.mark.parametrize("name", sorted(ARMS))
def test_every_catalogue_arm_plans_within_the_contract(tmp_path: Path, name: str) -> None:
    rows, signs, p, *_ = ARMS[name]
    out = plan(tmp_path, cell_text(rows, np.array(signs), p))
    check_plan(out)
    cols, cell, _ = load(out)
    # the arm is the one given: reach and the default C of CONTRACT (L2 + L3) / 2
    L2, L3 = p[4], math.hypot(p[1], p[5])
    assert cell["constraints"]["C"] == pytest.approx((L2 + L3) / 2, abs=1e-9)
    assert set(cols["case"]) <= {"ta", "tb", "t1", "t5"}


@pytest.mark.parametrize("name", ["KUKA KR 16-2", "FANUC M-20iA (ARC Mate 120iC)"])
def test_an_oblique_track_takes_the_bracketed_root(tmp_path: Path, name: str) -> None:
    """With a shoulder offset and a climbing track H(d) has no closed form: the planner's
    bracketed root gives the same contract (H = C exactly where the case is ta, a true
    minimum where it is tb)."""
    rows, signs, p, *_ = ARMS[name]
    out = plan(tmp_path, cell_text(rows, np.array(signs), p, axis=OBLIQUE))
    check_plan(out)
    cols, _, _ = load(out)
    assert len(cols["case"]) > 10


ARM_SEEDS = range(6)


def random_arm(seed: int) -> tuple[tuple[float, ...], np.ndarray, np.ndarray, np.ndarray]:
    """A random arm of the class: OPW parameters, its DH rows in a random spelling, joint
    signs, and the robot's zero offsets relative to the canonical spelling (radians)."""
    rng = np.random.default_rng(1000 + seed)
    p = (
        rng.uniform(0, 300) * (rng.random() < 0.8),  # a1
        rng.uniform(-200, 200) * (rng.random() < 0.7),  # a2
        rng.uniform(-150, 150) * (rng.random() < 0.5),  # b
        rng.uniform(350, 800),  # c1
        rng.uniform(450, 1000),  # c2
        rng.uniform(450, 1000),  # c3
        rng.uniform(0, 200),  # c4
    )
    rows, signs = respell(opw_rows(p), np.ones(6), rng)
    zeros = rng.uniform(-math.pi, math.pi, 6)
    # the first sample takes the wrist branch whose q4 is nearer the robot's zero
    # (docs/architecture.md, Step 7): joint 4's zero stays so that both pick one branch
    zeros[3] = 0.0
    if p[0] == 0:
        # a1 = 0: the arm's front is where its zero pose puts the wrist centre
        # (docs/opw.md); zeros of joints 2 and 3 would move it, so they stay
        zeros[1:3] = 0.0
    return p, rows, signs, zeros


@pytest.mark.parametrize("seed", ARM_SEEDS)
def test_random_arms_in_random_spellings_plan_the_same_motion(tmp_path: Path, seed: int) -> None:
    """Each random arm is planned twice: in the canonical OPW spelling and in a random
    other spelling with random joint zeros. Both pass the judge, and since the two files
    describe one machine, the track, H, rho and the wrist bend agree, and the joint values
    differ by the zeros alone."""
    p, rows, signs, zeros = random_arm(seed)
    # one branch asked for: its signs are the OPW class's, the same in every spelling
    # ("auto" weighs margins to the joint limits, which the zeros move)
    canon = plan(tmp_path, cell_text(opw_rows(p), np.ones(6), p, branch="+++"), "canon")
    shifted = rows.copy()
    shifted[:, 3] += signs * zeros  # theta = sign q + theta0: q shifts by -zeros
    other = plan(tmp_path, cell_text(shifted, signs, p, branch="+++"), "other")
    check_plan(canon)
    check_plan(other)
    a, _, _ = load(canon)
    b, _, _ = load(other)
    for key in ("track_d", "H", "rho", "cos_q5"):
        assert np.abs(np.asarray(a[key]) - np.asarray(b[key])).max() <= 1e-6, key
    qa = np.stack([a[f"q{i + 1}"] for i in range(6)], -1)
    qb = np.stack([b[f"q{i + 1}"] for i in range(6)], -1)
    # a spelling keeps the robot's joint values; the zeros move them by -zeros
    gap = (qb - qa + zeros + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(gap).max() <= 1e-6, np.abs(gap).max(axis=0)
    assert list(a["case"]) == list(b["case"])


def test_the_numpy_backend_gives_the_c_plan(tmp_path: Path) -> None:
    """The same catalogue arm on an oblique track through both backends: one plan."""
    from weldgen.planning.coordinator import plan as plan_cell

    rows, signs, p, *_ = ARMS["FANUC M-10iA (ARC Mate 100iC)"]
    cell = loads_cell(cell_text(rows, np.array(signs), p, axis=OBLIQUE))
    c = plan_cell(cell, backend="c")
    n = plan_cell(cell, backend="numpy")
    assert n.arm.backend == "numpy" and c.arm.backend == "c"
    assert np.abs(c.track_d - n.track_d).max() <= 1e-7
    assert np.abs(c.q - n.q).max() <= 1e-7


def test_the_wv15_on_the_opw_kernels_plans_what_its_own_kernels_plan(monkeypatch) -> None:
    """The WV15 as the special case at run time: the skewed-pipe example planned on the
    OPW kernels (its parameters and joint map as inputs) has the track, H, rho and cases
    of its plan on the WV15's own kernels. The arm takes the other elbow: the WV15's
    elbow ``+`` (Table 1, cos theta3 >= 0) is the OPW elbow ``-`` (docs/opw.md), so the
    joints differ but every flange pose is the same. The paper's method: the kernels are
    compared, not the smooth stage's QP, whose interior-point tolerance (1e-8) would blur
    the comparison of joint 1 at 1e-9 rad."""
    from tests.support.dh_reference import WV15_DH, chain
    from weldgen.cell import loads_cell
    from weldgen.planning import coordinator
    from weldgen.planning.kinematics import opw_kinematics

    example = Path(__file__).resolve().parents[2] / "examples" / "skewed_pipe.toml"
    # The paper's elbow (the WV15's +, cos theta3 >= 0), on which the forearm passes
    # through the pipe (the example takes +--): the kernels are compared, collisions allowed.
    text = example.read_text().replace('branch = "+--"', 'branch = "++-"')
    cell = loads_cell(text + '\n[redundancy]\nmethod = "paper"\n')
    own = coordinator.plan(cell, allow_collisions=True)
    monkeypatch.setattr(
        coordinator, "arm_kinematics", lambda robot, lib: opw_kinematics(robot.opw, lib, wv15=False)
    )
    opw = coordinator.plan(cell, allow_collisions=True)
    assert own.arm.wv15 and not opw.arm.wv15
    assert np.abs(own.track_d - opw.track_d).max() <= 1e-6
    assert np.abs(own.H - opw.H).max() <= 1e-6
    assert np.abs(own.rho - opw.rho).max() <= 1e-6
    assert list(own.track.case) == list(opw.track.case)
    assert np.abs(own.q[:, 0] - opw.q[:, 0]).max() <= 1e-9
    assert (np.cos(own.q[:, 2]) >= 0).all() and (np.cos(opw.q[:, 2]) <= 0).all()
    pose = np.abs(chain(own.q, WV15_DH) - chain(opw.q, WV15_DH)).max()
    assert pose <= 1e-9, pose


def test_an_arm_given_by_its_urdf_plans_as_its_catalogue_model(tmp_path: Path) -> None:
    """``[robot] urdf`` (a plain URDF of the KUKA KR 16-2, tests/support/urdf) and
    ``[robot] model = "kuka_kr16_2"`` describe one arm: one plan."""
    urdf = Path(__file__).resolve().parents[1] / "support" / "urdf" / "kuka_kr16_2.urdf"
    rows, signs, p, *_ = ARMS["KUKA KR 16-2"]
    text = cell_text(rows, np.array(signs), p, branch="+++")
    rest = 'branch = "+++"\ntool = ' + text.split("tool = ", 1)[1]
    by_model = plan(tmp_path, '[robot]\nmodel = "kuka_kr16_2"\n' + rest, "model")
    source = f'file = "{urdf}", base = "base_link", tip = "tool0"'
    by_urdf = plan(tmp_path, f"[robot]\nurdf = {{ {source} }}\n" + rest, "urdf")
    check_plan(by_urdf)
    a, ca, _ = load(by_model)
    b, cb, _ = load(by_urdf)
    assert cb["robot"]["joint_names"] == ca["robot"]["joint_names"]
    for key in ("track_d", "H", "rho", "q1", "q2", "q3", "q4", "q5", "q6"):
        assert np.abs(np.asarray(a[key]) - np.asarray(b[key])).max() <= 1e-6, key


WRIST_EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "wrist_singularity.toml"


@pytest.mark.parametrize(
    ("model", "table", "pitch", "delta1", "delta5", "active"),
    [
        ("kuka_kr16_2", "[500, 0, 1050]", 30, 100, 0.583, "q5"),
        ("abb_irb2600_12_165", "[500, 0, 1050]", 30, 100, 0.572, "q5"),
        ("kuka_kr16_2", "[900, 0, 1000]", 45, 1200, 0.99, "t1"),
    ],
)
def test_both_constraints_hold_on_catalogue_arms(
    tmp_path: Path, model, table, pitch, delta1, delta5, active
) -> None:
    """The plate arc of examples/wrist_singularity.toml with a catalogue arm: the wrist
    constraint (|cos q5| <= delta5, feasible everywhere here) and the shoulder constraint
    (rho >= delta1) become active and hold on every row (the judge recomputes rho and the
    wrist bend from the arm's DH axes)."""
    text = (
        WRIST_EXAMPLE.read_text()
        # the branch where the constraints act ("auto" may take one where they do not);
        # there q5 passes the model's limits, so the test's are wide
        .replace(
            'model = "wv15"',
            f'model = "{model}"\nbranch = "+++"\njoint_limits_deg = '
            + "["
            + ", ".join(["[-360, 360]"] * 6)
            + "]",
        )
        .replace("xyz = [850, 0, 710]", f"xyz = {table}")
        .replace("[0, 0, 300], rpy_deg = [0, 45, 0]", f"[0, 0, 200], rpy_deg = [0, {pitch}, 0]")
        .replace("delta5 = 0.99", f"delta5 = {delta5}")
        .replace("delta1 = 100", f"delta1 = {delta1}")
    )
    # The default smooth method passes the judge; where it crosses the wrist constraint's
    # forbidden interval it says so (tests/planning/test_smooth.py). The rows below are
    # the paper's rule, which keeps both constraints on every row.
    # (on +++ these arms' upper arm passes through the table top: these tests judge the
    # constraints, so collisions are allowed)
    smooth = plan(tmp_path, text, "smooth", "--allow-collisions")
    check_plan(smooth)
    _, _, smooth_report = load(smooth)
    red = smooth_report["redundancy"]
    assert smooth_report["constraints"]["wrist_infeasible_samples"] == red["wrist_not_kept_samples"]
    # (at the default limits its track step across the wrist's interval stops the plan)
    paper = without_motion_limits(text) + '\n[redundancy]\nmethod = "paper"\n'
    out = plan(tmp_path, paper, "out", "--allow-collisions")
    check_plan(out)
    cols, _, report = load(out)
    assert report["cases"][active] >= 10
    assert report["constraints"]["wrist_infeasible_samples"] == 0
    assert report["constraints"]["shoulder_infeasible_samples"] == 0
    assert min(cols["rho"]) >= delta1 - 1e-9
    assert np.abs(cols["cos_q5"]).max() <= delta5 + 1e-9


@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip
@given(
    seed=st.integers(0, 2**31 - 1),
    climb=st.sampled_from([0.0, 0.0, 0.15, -0.3]),
    depth=st.floats(0.3, 0.6),
    height=st.floats(-300, 200),
)
def test_random_arms_and_layouts_plan_or_fail_cleanly(
    tmp_path: Path, seed: int, climb: float, depth: float, height: float
) -> None:
    """Random arms of the class in random spellings, tracks level or climbing, tables at
    random depths and heights within the arm's reach: every one plans (the examples are
    fixed by ``derandomize``) and every row passes the judge."""
    rng = np.random.default_rng(seed)
    p = (
        rng.uniform(0, 300) * (rng.random() < 0.8), rng.uniform(-200, 200),
        rng.uniform(-150, 150) * (rng.random() < 0.5), rng.uniform(350, 800),
        rng.uniform(450, 1000), rng.uniform(450, 1000), rng.uniform(0, 200),
    )  # fmt: skip
    rows, signs = respell(opw_rows(p), np.ones(6), rng)
    reach = p[4] + math.hypot(p[1], p[5])
    text = cell_text(rows, signs, p, axis=(0.0, 1.0, climb)).replace(
        f"xyz = [{p[0] + 0.45 * reach + 100:.3f}, 0, {p[3] - 100:.3f}]",
        f"xyz = [{p[0] + depth * reach + 100:.3f}, 0, {p[3] + height:.3f}]",
    )
    assert loads_cell(text).warnings == ()  # a cell in mm and degrees raises no suspicion
    cell = tmp_path / "cell.toml"
    cell.write_text(text)
    out = tmp_path / "out"
    if out.exists():
        shutil.rmtree(out)
    assert main(["plan", str(cell), "-o", str(out), "-q", "--no-figures"]) == 0, text
    check_plan(out)
