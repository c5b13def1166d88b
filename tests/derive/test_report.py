"""The derivation report (generated/REPORT.md, generated/report.json; issue 5).

That both files are exactly what `make derive` writes is the golden test's job
(tests/derive/test_generated_golden.py compares every file of generated/). Here: every
"agrees" is backed by a residual <= 1e-9, every correction by one too, every numbered
equation of the method is judged, and every same-work op count is at or below the
paper's.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from weldgen_derive.audit.evidence import VERDICTS, bucket
from weldgen_derive.audit.ops import CATEGORIES, PAPER_K, PAPER_STEPS, paper_total
from weldgen_derive.audit.report import heading

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ROOT / "generated"
TOL = 1e-9


@pytest.fixture(scope="module")
def report() -> dict:
    return json.loads((GENERATED / "report.json").read_text())


@pytest.fixture(scope="module")
def markdown() -> str:
    return (GENERATED / "REPORT.md").read_text()


def test_report_files_present_and_marked(markdown, report):
    assert "Do not edit" in markdown
    assert report["format"] == 1
    assert report["agree_tolerance"] == TOL


def test_every_numbered_equation_is_judged(report):
    eqs = {e["eq"] for e in report["equations"]}
    numbered = set()
    for eq in eqs:
        if re.fullmatch(r"\d+(-\d+)?", eq):
            lo, _, hi = eq.partition("-")
            numbered |= set(range(int(lo), int(hi or lo) + 1))
    assert set(range(6, 59)) <= numbered
    assert "appendix" in eqs
    assert {e["verdict"] for e in report["equations"]} <= set(VERDICTS)


@pytest.mark.parametrize("verdict", ["agrees"])
def test_every_agrees_is_backed_by_a_small_residual(report, verdict):
    rows = [e for e in report["equations"] if e["verdict"] == verdict]
    assert len(rows) >= 20
    for e in rows:
        ev = e["printed_vs_derived"]
        assert ev is not None, e["eq"]
        assert ev["bound"] is not None and ev["bound"] <= TOL, (e["eq"], ev)


def test_every_correction_is_backed_by_a_small_residual(report):
    for e in report["equations"]:
        ev = e["corrected_vs_derived"]
        if e["verdict"] in ("typo", "convention") and ev is not None:
            assert ev["bound"] is not None and ev["bound"] <= TOL, (e["eq"], ev)
            assert e["correction"], e["eq"]
        if e["verdict"] == "typo" and e["printed_vs_derived"] is not None:
            bound = e["printed_vs_derived"]["bound"]
            assert bound is None or bound > TOL, (e["eq"], "a typo that agrees?")


def test_evidence_is_bucketed(report):
    for e in report["equations"]:
        for key in ("printed_vs_derived", "corrected_vs_derived"):
            ev = e[key]
            if ev and ev["bound"]:
                assert bucket(ev["bound"]) == ev["bound"], (e["eq"], ev)
                assert ev["n"] > 0 and f"N = {ev['n']}" in ev["text"]
            if ev and ev["symbolic"] and ev["bound"] == 0.0:
                assert ev["text"] == "0 (symbolic identity)"


def test_markdown_has_a_section_per_row(markdown, report):
    for e in report["equations"]:
        assert f"### {heading(e['eq'])}: {e['topic']} ({e['verdict']})" in markdown
    for section in ("## The track model as printed", "## Operation counts"):
        assert section in markdown


def test_same_work_op_counts_at_or_below_the_papers(report):
    ops = report["op_counts"]
    same = [r for r in ops["rows"] if r["same_work"]]
    assert {r["step"] for r in same} == set("234567")
    for r in same:
        for c in CATEGORIES:
            assert r["ours"][c] <= r["paper"][c], (r["step"], c, r["ours"], r["paper"])
    totals = ops["totals"]
    for c in CATEGORIES:
        assert totals["ours_same_work_steps_2_7"][c] <= totals["paper_steps_2_7"][c], c


def test_paper_counts_are_the_papers():
    assert PAPER_STEPS["6"] == {
        c: sum(PAPER_STEPS[s].get(c, 0) for s in "345") for c in ("mul", "add", "sqrt", "div")
    }
    total = paper_total(PAPER_K)
    assert (total["mul"], total["add"], total["call"], total["div"]) == (439, 269, 4, 6)
    assert total["sqrt"] == 13  # the print says 10: a typo the report states


def test_report_is_computed_from_the_derivations_alone(markdown, report):
    """No benchmark figure in generated/: the derivation package never reads benchmarks/."""
    assert "timing" not in report
    assert "report_timing" not in markdown
    for path in sorted((ROOT / "derive").rglob("*.py")):
        assert "benchmarks/" not in path.read_text(), path
        assert '"benchmarks"' not in path.read_text(), path


def test_bucket():
    assert bucket(0.0) == 0.0
    assert bucket(3e-13) == 1e-12
    assert bucket(1e-12) == 1e-12
    assert bucket(2.0) == 10.0
    assert bucket(1.0) == 1.0
    with pytest.raises(ValueError):
        bucket(float("nan"))
