"""The opw kernel group's derivation side: the WV15's joint map as a chain identity, the
reduction module's imports, and the per-call work the emitted C keeps out of the loop."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import sympy as sp
from weldgen_derive.derivations import opw_wv15

GENERATED = Path(__file__).resolve().parents[2] / "generated"


def test_wv15_joint_map_gives_the_wv15_chain():
    assert opw_wv15.wv15_chain_identity() == sp.zeros(4, 4)


def test_opw_wv15_does_not_import_the_class_check():
    tree = ast.parse(Path(opw_wv15.__file__).read_text())
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    names += [a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names]
    assert not [n for n in names if "opw_class" in n]


def _function(text: str, name: str) -> str:
    start = text.index(name + "(")
    return text[start : text.index("\n}\n", start)]


def test_offsets_trigonometry_is_computed_once_per_call():
    """cos and sin of the joint-map offsets are in the kernels' hoist functions, never in
    the per-sample bodies; the batch loop calls the hoist once."""
    text = (GENERATED / "wg_opw.c").read_text()
    for kernel in ("opw_fk", "opw_ik", "opw_ik_on_track"):
        hoist = _function(text, f"static inline void weldgen_{kernel}_hoist")
        body = _function(text, f"static inline void weldgen_{kernel}_impl")
        assert re.search(r"\bcos\(joint_map\[", hoist)
        assert not re.search(r"\b(cos|sin)\(joint_map\[", body)
        batch = _function(text, f"void weldgen_{kernel}_batch")
        loop = batch[batch.index("for (") :]
        assert f"weldgen_{kernel}_hoist" not in loop
