"""generated/ is exactly what `make derive` produces (golden diff), and usable from C alone."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.support.dh_reference import WV15_DH, chain

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ROOT / "generated"


def test_generated_is_what_derive_produces(tmp_path):
    """Regenerate into a temporary folder and diff every file against generated/."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    out = tmp_path / "gen"
    subprocess.run(
        [sys.executable, "-m", "weldgen_derive", "--out", str(out)], cwd=ROOT, env=env, check=True,
        capture_output=True, text=True,
    )  # fmt: skip
    want = sorted(p.name for p in out.iterdir())
    have = sorted(p.name for p in GENERATED.iterdir() if p.is_file())
    assert have == want, "generated/ has missing or extra files: run `make derive`"
    stale = [n for n in want if (out / n).read_bytes() != (GENERATED / n).read_bytes()]
    assert not stale, f"generated/ is stale in {stale}: run `make derive` and commit"


def test_every_file_says_do_not_edit():
    for p in GENERATED.iterdir():
        if p.suffix in {".c", ".h", ".py"}:
            assert "Do not edit" in p.read_text(), p


def test_manifest_records_op_counts():
    manifest = json.loads((GENERATED / "kernels.json").read_text())
    kernels = {k["name"]: k for g in manifest["groups"] for k in g["kernels"]}
    for name in ("arm_fk", "arm_ik", "arm_measures"):
        ops = kernels[name]["ops"]
        assert set(ops) >= {"mul", "add", "div", "sqrt", "call"}
        assert ops["mul"] > 0
        # The count stated in the C header comment equals the manifest's.
        c = (GENERATED / "wg_arm.c").read_text()
        assert f"{ops['mul']} mul, {ops['add']} add, {ops['div']} div" in c


C_PROGRAM = r"""
#include <stdio.h>
#include "weldgen_kernels.h"

int main(void) {
    double q[6], T[16], qs[48];
    int status[8];
    while (scanf("%lf %lf %lf %lf %lf %lf", q, q + 1, q + 2, q + 3, q + 4, q + 5) == 6) {
        weldgen_arm_fk(q, T);
        weldgen_arm_ik(T, 1e-9, 1e-12, qs, status);
        for (int i = 0; i < 16; ++i) printf("%.17g ", T[i]);
        for (int i = 0; i < 48; ++i) printf("%.17g ", qs[i]);
        for (int i = 0; i < 8; ++i) printf("%d ", status[i]);
        printf("\n");
    }
    return 0;
}
"""


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_c_program_compiles_against_generated_sources_alone(tmp_path):
    src = tmp_path / "main.c"
    src.write_text(C_PROGRAM)
    exe = tmp_path / "ik_demo"
    sources = [str(p) for p in sorted(GENERATED.glob("*.c"))]
    subprocess.run(
        ["cc", "-std=c99", "-O2", "-Wall", "-Werror", "-I", str(GENERATED), str(src), *sources,
         "-lm", "-o", str(exe)], check=True, capture_output=True, text=True,
    )  # fmt: skip
    q = np.random.default_rng(9).uniform(-np.pi, np.pi, (50, 6))
    stdin = "\n".join(" ".join(repr(float(v)) for v in row) for row in q) + "\n"
    out = subprocess.run([str(exe)], input=stdin, capture_output=True, text=True, check=True)
    rows = [line.split() for line in out.stdout.strip().splitlines()]
    assert len(rows) == len(q)
    from weldgen.kernels import library

    T_ref = chain(q, WV15_DH)
    qs_py, st_py = library("numpy").arm_ik(T_ref, 1e-9, 1e-12)
    for i, row in enumerate(rows):
        T = np.array(row[:16], float).reshape(4, 4)
        np.testing.assert_allclose(T, T_ref[i], atol=1e-9)
        qs = np.array(row[16:64], float).reshape(8, 6)
        np.testing.assert_allclose(qs, qs_py[i], atol=1e-9)
        assert [int(v) for v in row[64:]] == list(st_py[i])
