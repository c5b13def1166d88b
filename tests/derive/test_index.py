"""The equation index (generated/EQUATIONS.md, equations.json): callers found by parsing.

That both files are what `make derive` writes is the golden test's job; here: the
caller search on a small runtime tree of its own, the missing-source case, and that the
shipped index covers every audited equation.
"""

from __future__ import annotations

import json
from pathlib import Path

from weldgen_derive.audit.evidence import Row
from weldgen_derive.audit.index import equation_numbers, render_index, runtime_callers
from weldgen_derive.derivations import arm

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ROOT / "generated"

_RUNTIME = {
    "__init__.py": '_NAMES = ("arm_fk",)\n',
    "plan.py": (
        "class Planner:\n"
        "    def solve(self, lib):\n"
        "        def inner():\n"
        "            return lib.arm_ik(1)\n"
        "        return inner()\n"
        "\n"
        "def fk(lib):\n"
        "    return getattr(lib, 'arm_fk')(0)\n"
        "\n"
        "def unrelated(lib):\n"
        "    return lib.arm_ik_fast, 'arm_ik is here only as a sentence'\n"
    ),
    "sub/__init__.py": "",
    "sub/deep.py": "TABLE = {'k': lambda lib: lib.arm_fk}\n",
}


def _runtime_tree(tmp_path: Path) -> Path:
    src = tmp_path / "weldgen"
    for name, text in _RUNTIME.items():
        path = src / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return src


def test_callers_are_the_enclosing_qualnames(tmp_path):
    found = runtime_callers(["arm_fk", "arm_ik", "track_eval"], _runtime_tree(tmp_path))
    assert found == {
        "arm_fk": ("weldgen", "weldgen.plan.fk", "weldgen.sub.deep"),
        "arm_ik": ("weldgen.plan.Planner.solve.inner",),
        "track_eval": (),
    }


def test_missing_runtime_source_is_said_not_raised(tmp_path):
    assert runtime_callers(["arm_fk"], tmp_path / "absent") is None
    manifest = {
        "groups": [
            {
                "name": "arm",
                "kernels": [
                    {
                        "name": "arm_fk",
                        "derivations": ["weldgen_derive.derivations.arm.forward_kinematics"],
                        "equations": "eq. 16",
                    }
                ],
            }
        ]
    }
    row = Row("16", "fk", "16", "", "agrees", "", None, derivations=(arm.forward_kinematics,))
    files = render_index(manifest, [row], tmp_path / "absent")
    assert "Runtime callers are not listed: runtime source not found" in files["EQUATIONS.md"]
    data = json.loads(files["equations.json"])
    assert data["runtime_source_found"] is False
    (entry,) = data["equations"]
    assert entry["kernels"] == ["arm.arm_fk"]
    assert entry["derivations"] == ["weldgen_derive.derivations.arm.forward_kinematics"]
    assert entry["runtime_callers"] is None


def test_equation_numbers():
    assert equation_numbers("eqs. 6, 8-11, 54") == {6, 8, 9, 10, 11, 54}
    assert equation_numbers("eq. 16") == {16}
    assert equation_numbers("52-53") == {52, 53}
    assert equation_numbers("appendix") == set()


def test_shipped_index_covers_every_audited_equation():
    index = json.loads((GENERATED / "equations.json").read_text())
    report = json.loads((GENERATED / "report.json").read_text())
    assert [e["eq"] for e in index["equations"]] == list(
        dict.fromkeys(e["eq"] for e in report["equations"])
    )
    assert index["runtime_source_found"] is True
    kernels = json.loads((GENERATED / "kernels.json").read_text())
    shipped = {k["name"] for g in kernels["groups"] for k in g["kernels"]}
    assert shipped <= set(index["kernels"])
    for name, entry in index["kernels"].items():
        assert entry["derivations"], name
        assert all(d.startswith("weldgen_derive.") for d in entry["derivations"]), name
