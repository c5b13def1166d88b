"""Cartesian surfaces and seams (issue 19), planned end to end.

The same seam written in the cylindrical and in the Cartesian form gives the same plan,
and the Cartesian examples pass the independent judge (tests/support/plan_check.py) and
the tests' own seam geometry (tests/support/seam_geometry.py), neither of which uses the
runtime's kinematics.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.support.cells import (
    SPIRAL_LAYOUT,
    cell_toml,
    make_cartesian_seam,
    make_cell,
    make_seam,
    per_cell_cache,
)
from tests.support.plan_check import check_plan, load
from tests.support.seam_geometry import fd_gradient, seam_fn, surface_fn
from weldgen.cell import load_cell
from weldgen.cli import main
from weldgen.io.plan_files import trajectory_columns
from weldgen.planning.coordinator import plan

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: The Cartesian example cells (docs/examples.md).
CARTESIAN_EXAMPLES = ("plate_fillet", "plate_butt")
#: Trajectory columns that are angles (rad); every other numeric column is in mm or s.
ANGLES = ("psi", "q1", "q2", "q3", "q4", "q5", "q6", "cos_q5")

#: The plate z = 0 under the torch on the table of examples/plate_butt.toml.
PLATE_LAYOUT = "base = { xyz = [900, 0, 700], rpy_deg = [0, 0, 0] }"
#: A straight seam 50 mm beside the part axis, in both forms.
PLATE_SEAMS = (
    make_seam("z", "sqrt(lam**2 + 50**2)", "atan2(50, lam)", "0", "[-150, 150]"),
    make_cartesian_seam("z", "lam", "50", "0", "[-150, 150]"),
)
#: A helix on the pipe r = 100, the surface and the seam each in both forms.
HELIX = ("100", "2*pi/2000*lam", "lam")
HELIX_XYZ = ("100*cos(2*pi/2000*lam)", "100*sin(2*pi/2000*lam)", "lam")
PIPE_SEAMS = (
    make_seam("r - 100", *HELIX, "[0, 2000]"),
    make_seam("sqrt(x**2 + y**2) - 100", *HELIX, "[0, 2000]"),
    make_cartesian_seam("r - 100", *HELIX_XYZ, "[0, 2000]"),
    make_cartesian_seam("sqrt(x**2 + y**2) - 100", *HELIX_XYZ, "[0, 2000]"),
)


@pytest.fixture(scope="module", autouse=True)
def _cell_cache():
    with per_cell_cache():
        yield


def _columns(cell) -> dict[str, np.ndarray]:
    # (the paper's spiral layout collides with the default bodies: these tests compare
    # the seam's forms, so collisions are allowed)
    cols = trajectory_columns(plan(cell, allow_collisions=True))
    return {k: np.asarray(v, dtype=float) for k, v in cols.items() if k not in ("case", "branch")}


def _worst(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> tuple[float, float]:
    """Largest difference of the length columns (mm, s) and of the angle columns (rad)."""
    assert a.keys() == b.keys()
    gaps = {k: float(np.abs(a[k] - b[k]).max()) for k in a}
    angles = [v for k, v in gaps.items() if k in ANGLES or k.startswith("tbl_q")]
    return max(v for k, v in gaps.items() if k not in angles), max(angles)


@pytest.mark.parametrize(
    ("seams", "table", "extra"),
    [
        (PLATE_SEAMS, PLATE_LAYOUT, ""),
        (PIPE_SEAMS, SPIRAL_LAYOUT, "[process]\nspacing = 10\n"),
    ],
    ids=["plate", "pipe_helix"],
)
@pytest.mark.parametrize(("method", "tol_mm", "tol_rad"), [("paper", 1e-9, 1e-12),
                                                          ("smooth", 1e-5, 1e-8)])  # fmt: skip
def test_the_same_seam_in_either_form_gives_the_same_plan(
    seams, table, extra, method, tol_mm, tol_rad
):
    """Exactly the same with the paper's rule; with the smooth method (the default) to the
    tolerance of its QP, which turns the forms' last-digit differences into more."""
    extra += f'[redundancy]\nmethod = "{method}"\n'
    cells = [make_cell(seam, table, extra) for seam in seams]
    assert {c.seam.coords for c in cells} == {"cylindrical", "cartesian"}
    reference = _columns(cells[0])
    assert len(reference["s"]) > 30
    for cell in cells[1:]:
        mm, rad = _worst(reference, _columns(cell))
        assert mm <= tol_mm, (cell.part.surface, cell.seam.coords, mm)
        assert rad <= tol_rad, (cell.part.surface, cell.seam.coords, rad)


@pytest.fixture(scope="module", params=CARTESIAN_EXAMPLES)
def example(request, tmp_path_factory) -> tuple[Path, Path]:
    cell = EXAMPLES / f"{request.param}.toml"
    out = tmp_path_factory.mktemp(request.param) / "out"
    assert main(["plan", str(cell), "-o", str(out), "-q", "--no-figures"]) == 0
    return cell, out


def test_cartesian_examples_pass_the_judge(example):
    cell_file, out = example
    check_plan(out)
    cols, cell_json, report = load(out)
    assert report["unreachable_samples"] == 0
    assert set(cell_json["seam"]) == {"x", "y", "z", "lam"}
    cell = load_cell(cell_file)
    p = np.stack([cols["part_x"], cols["part_y"], cols["part_z"]], -1)
    n = np.stack([cols["part_nx"], cols["part_ny"], cols["part_nz"]], -1)
    assert np.abs(p - seam_fn(cell)(cols["lam"])).max() <= 1e-9  # no weave: on the seam
    assert np.abs(surface_fn(cell)(p)).max() <= 1e-9
    g = fd_gradient(surface_fn(cell), p, h=1e-3)
    assert np.abs(n - g / np.linalg.norm(g, axis=-1, keepdims=True)).max() <= 1e-9


def test_the_fillet_is_welded_on_the_bisector():
    """examples/plate_fillet.toml: the normal halves the angle between the two faces."""
    cell = load_cell(EXAMPLES / "plate_fillet.toml")
    assert (cell.part.coords, cell.seam.coords) == ("cartesian", "cartesian")
    g = fd_gradient(surface_fn(cell), np.array([[0.0, 10.0, 0.0]]))[0]
    assert np.allclose(g / np.linalg.norm(g), np.array([1.0, 0.0, 1.0]) / np.sqrt(2), atol=1e-12)


def test_a_cartesian_seam_may_cross_the_axis_with_weave(tmp_path):
    """x = y = 0 is an ordinary point of a Cartesian seam on a Cartesian surface."""
    seam = make_cartesian_seam("z", "lam", "0", "0", "[-100, 100]")
    weave = "[process]\nweave = { amplitude = 2, wavelength = 10 }\n"
    path = tmp_path / "cell.toml"
    path.write_text(cell_toml(seam, PLATE_LAYOUT, weave))
    out = tmp_path / "out"
    assert main(["plan", str(path), "-o", str(out), "-q", "--no-figures"]) == 0
    check_plan(out)
    cols = json.loads((out / "report.json").read_text())
    assert cols["unreachable_samples"] == 0
