"""The loader's warnings for likely mistakes (issue 19, item 1; docs/errors.md,
*Warnings*): each triggered by a minimal cell, naming its key and the fix, and absent on
every example and on the CONTRACT cell."""

from __future__ import annotations

import math
import pickle
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.support.cells import CONTRACT_CELL, contract_cell, make_seam
from weldgen.cell import WARNINGS, load_cell, loads_cell
from weldgen.cell._warnings import looks_like_radians
from weldgen.errors import CellError, CellWarning

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))
DOCS = (Path(__file__).resolve().parents[2] / "docs" / "errors.md").read_text(encoding="utf-8")
PIPE = make_seam("r - 100", "100", "lam/100", "lam", "[0, 600]")


def _edit(old: str, new: str, text: str = CONTRACT_CELL) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def _codes(text: str) -> list[tuple[str, str]]:
    return [(w.code, w.key) for w in loads_cell(text, source="cell.toml").warnings]


def _one(text: str, code: str, key: str) -> CellWarning:
    cell = loads_cell(text, source="cell.toml")
    found = [w for w in cell.warnings if w.code == code]
    assert [(w.code, w.key) for w in found] == [(code, key)], cell.warnings
    warning = found[0]
    assert str(warning).startswith(f"cell.toml: [{key.split('.')[0]}] ")
    return warning


def _pipe_cell(**seam: str) -> str:
    """The CONTRACT cell with a plain pipe seam (no warning), edited by ``seam``."""
    return contract_cell({**PIPE, **seam})


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_the_examples_have_no_warning(path: Path) -> None:
    assert load_cell(path).warnings == ()


def test_the_contract_cell_and_the_plain_pipe_have_none() -> None:
    assert _codes(CONTRACT_CELL) == []
    assert _codes(_pipe_cell()) == []


def test_every_code_is_documented_with_a_minimal_cell() -> None:
    section = DOCS.split("## Warnings: likely mistakes", 1)[1].split("\n## ", 1)[0]
    for code in WARNINGS:
        assert f"| `{code}` |" in section, code


def test_a_seam_angle_span_in_degrees() -> None:
    w = _one(_pipe_cell(alpha="lam", lam="[0, 360]"), "seam-angle-turns", "seam.alpha")
    assert "57.3 times" in w.problem and "lam*pi/180" in w.problem
    # a span that is a whole multiple of 15 rad beyond two turns reads as degrees too
    _one(_pipe_cell(alpha="lam", lam="[0, 45]"), "seam-angle-turns", "seam.alpha")
    # a few honest turns (a helix of 3 turns, a span of 19 rad) are not suspected
    assert _codes(_pipe_cell(alpha="lam/100", lam="[0, 1900]")) == []


def test_a_constant_seam_angle_in_degrees() -> None:
    w = _one(_pipe_cell(alpha="90", z="lam"), "seam-angle-constant", "seam.alpha")
    assert "90*pi/180" in w.problem
    _one(_pipe_cell(alpha="lam/100 + 180"), "seam-angle-constant", "seam.alpha")
    assert _codes(_pipe_cell(alpha="pi/2 + lam/100")) == []


def test_radians_in_degree_keys() -> None:
    text = _edit("rpy_deg = [0, 0, 90]", "rpy_deg = [0, 0, 1.5708]")
    w = _one(text, "looks-like-radians", "table.base.rpy_deg")
    assert "1.571" in w.problem and "write 90" in w.problem
    _one(_edit("beta1_deg = 15", "beta1_deg = 0.26"), "looks-like-radians", "torch.beta1_deg")
    limits = "joint_limits_deg = [" + ", ".join(["[-3.1, 3.1]"] * 6) + "]\n"
    text = _edit('model = "wv15"\n', f'model = "wv15"\n{limits}')
    _one(text, "looks-like-radians", "robot.joint_limits_deg")
    speeds = 'model = "wv15"\njoint_speed_deg_s = [3.1, 3.1, 3.1, 5.2, 5.2, 7.5]\n'
    _one(_edit('model = "wv15"\n', speeds), "looks-like-radians", "robot.joint_speed_deg_s")
    text = _edit("[table]\n", "[table]\nfixed = { 1 = 0.785 }\n")
    _one(text, "looks-like-radians", "table.fixed")
    # degrees that happen to be small, or integers, are not suspected
    assert _codes(_edit("beta1_deg = 15", "beta1_deg = 3")) == []
    assert _codes(_edit("beta1_deg = 15", "beta1_deg = 0.5")) == []


def test_a_dh_table_in_radians_is_refused_with_the_hint() -> None:
    rows = "[[1.5708, 0, 1000, 0], [0, 1000, 0, 0], [-1.5708, 0, 0, 0], " \
           "[1.5708, 0, 1000, 0], [-1.5708, 0, 0, 0], [0, 0, 0, 0]]"  # fmt: skip
    with pytest.raises(CellError) as err:
        loads_cell(_edit('model = "wv15"', f"dh = {rows}"))
    assert err.value.code == "arm-not-in-class"
    assert "look like radians" in err.value.problem


def test_a_weave_that_would_alias_refines_the_spacing() -> None:
    text = _edit(
        "weave = { amplitude = 0, wavelength = 10 }", "weave = { amplitude = 2, wavelength = 4 }"
    )
    text = _edit("spacing = 4", "spacing = 2", text)
    w = _one(text, "weave-aliasing", "process.spacing")
    assert "refined to wavelength/4 = 1 mm" in w.problem
    assert loads_cell(text).process.spacing == 1.0
    fine = _edit("spacing = 2", "spacing = 1", text)  # four samples per wavelength: silent
    assert _codes(fine) == [] and loads_cell(fine).process.spacing == 1.0
    flat = _edit("amplitude = 2", "amplitude = 0", text)  # no weave, nothing to alias
    assert _codes(flat) == [] and loads_cell(flat).process.spacing == 2.0


def test_a_seam_in_metres() -> None:
    seam = {"surface": "r - 0.1", "r": "0.1", "alpha": "lam/0.1", "z": "0", "lam": "[0, 0.6]"}
    w = _one(_pipe_cell(**seam), "seam-too-short", "seam.lam")
    assert "0.6 mm long" in w.problem and "1000" in w.problem


def test_an_arm_in_metres() -> None:
    rows = (
        "[[90, 0, 1, 0], [0, 1, 0, 0], [-90, 0, 0, 0], [90, 0, 1, 0], [-90, 0, 0, 0], [0, 0, 0, 0]]"
    )
    cell = loads_cell(_edit('model = "wv15"', f"dh = {rows}"), source="cell.toml")
    assert ("arm-too-small", "robot.dh") in [(w.code, w.key) for w in cell.warnings]


def test_a_whole_cell_in_metres() -> None:
    text = (
        '[robot]\nmodel = "wv15"\ntool = { xyz = [0, 0, 0.3] }\n'
        "[table]\nbase = { xyz = [0.98, 0, 0.9], rpy_deg = [0, 0, 90] }\n"
        "part = { xyz = [0, 0, -1] }\n"
        '[part]\nsurface = "r - (z - 1)**2/10 - 0.1"\n'
        '[seam]\nr = "(lam - 1)**2/10 + 0.1"\nalpha = "pi*lam"\nz = "lam"\nlam = [0, 2]\n'
    )
    codes = _codes(text)
    assert ("cell-too-small", "table.base") in codes and ("seam-too-short", "seam.lam") in codes
    # the same cell in millimetres is the skewed-pipe example: no warning
    assert load_cell(EXAMPLES[[p.name for p in EXAMPLES].index("skewed_pipe.toml")]).warnings == ()


def test_a_warning_pickles_and_becomes_the_strict_error() -> None:
    text = _edit("rpy_deg = [0, 0, 90]", "rpy_deg = [0, 0, 1.5708]")
    (w,) = loads_cell(text, source="cell.toml").warnings
    back = pickle.loads(pickle.dumps(w))
    assert (back.key, back.problem, back.code, back.source) == (w.key, w.problem, w.code, w.source)
    err = w.as_error()
    assert isinstance(err, CellError) and err.code == "looks-like-radians"
    assert str(err) == f"{w} (--strict)"
    assert w.to_json_dict() == {"code": w.code, "key": w.key, "message": str(w)}


@settings(max_examples=200, deadline=None)
@given(st.floats(6.3, 720.0) | st.integers(-720, 720).map(float))
def test_degrees_beyond_a_turn_and_integers_never_look_like_radians(value: float) -> None:
    assert not looks_like_radians(value) and not looks_like_radians(-value)


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 24), st.floats(-0.004, 0.004))
def test_multiples_of_fifteen_degrees_in_radians_do(k: int, noise: float) -> None:
    value = k * math.pi / 12 + noise
    if value != round(value):
        assert looks_like_radians(value) and looks_like_radians(-value)


def test_the_checks_cost_little_per_candidate() -> None:
    """The layout search validates every candidate: the seam's samples are memoised, so a
    second load evaluates no expression, for the warnings and the default extent alike
    (the count of calls is the test, not a time)."""
    from weldgen.cell import _sampling

    loads_cell(CONTRACT_CELL)
    before = _sampling.sample_seam.cache_info()
    for x in (900, 950, 1000, 1050):  # as the layout search moves the table
        loads_cell(_edit("[980, 0, 900]", f"[{x}, 0, 900]"))
    after = _sampling.sample_seam.cache_info()
    assert after.misses == before.misses


def _plate(x: str, lam: str) -> str:
    text = contract_cell(PIPE)
    old = 'r = "100"\nalpha = "lam/100"\nz = "lam"\n'
    assert old in text
    return (
        text.replace(old, f'x = "{x}"\ny = "0"\nz = "0"\n')
        .replace('surface = "r - 100"', 'surface = "z"')
        .replace("lam = [0, 600]", f"lam = {lam}")
    )


def test_a_cartesian_seam_has_no_angle_to_suspect_but_its_length_is_checked() -> None:
    assert _codes(_plate("lam", "[-360, 360]")) == []  # 720 mm of plate seam: fine
    w = _one(_plate("lam", "[0, 0.5]"), "seam-too-short", "seam.lam")
    assert "0.5 mm long" in w.problem
