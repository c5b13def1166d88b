"""The files of ``weldgen layout -o DIR``, written atomically like ``weldgen plan``.

* ``best_cell.toml``: the start cell file's document with the best values (a valid cell
  file: it loads with :func:`weldgen.cell.load_cell` and plans to the searched result);
* ``ranking.csv``: the best candidates, their values, objective terms and metrics;
* ``layout.json``: the settings, the seed, the evaluations, the best values and the
  metrics of the start and the best layout; times last (``time_s``);
* ``plan/``: the best layout planned by ``weldgen plan`` (trajectory, report, figures);
* ``objective_<key>.png``: the objective of every evaluated candidate against each
  varied parameter (log scale), the start and the best marked.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .. import __version__
from ..io.atomic import csv_text, write_plan_dir
from ..io.plan_command import plan_cell_to_dir
from .evaluate import Evaluation, LayoutProblem
from .keys import LayoutKey, apply_values
from .objective import Metrics, Weights
from .search import SearchResult, SearchSettings
from .toml_writer import dumps_cell

__all__ = ["best_cell_text", "layout_json", "ranking_csv", "write_layout_dir"]

_METRIC_NAMES = [f.name for f in dataclasses.fields(Metrics)]
_TERM_NAMES = [f.name for f in dataclasses.fields(Weights)]
"""The objective's terms, one per weight (:func:`weldgen.layout.objective.objective`)."""


def best_cell_text(problem: LayoutProblem, result: SearchResult) -> str:
    """``best_cell.toml``: the start document with the best values, and a header."""
    doc = apply_values(problem.doc, problem.keys, result.x)
    header = [
        f"Written by weldgen {__version__} layout from {Path(problem.source).name}: the best "
        f"of {result.evaluations} candidate layouts (objective {result.objective:.6g}; start "
        f"{result.start.objective:.6g}).",
        "Varied: "
        + ", ".join(
            f"{k.key} = {v:.6g} {k.unit} in [{k.lo:g}, {k.hi:g}]"
            for k, v in zip(problem.keys, result.x, strict=True)
        ),
    ]
    return dumps_cell(doc, header=header)


def _row(rank: int | str, ev: Evaluation, keys: Sequence[LayoutKey]) -> dict[str, Any]:
    row: dict[str, Any] = {"rank": rank, "objective": ev.objective}
    row.update({k.key: v for k, v in zip(keys, ev.x, strict=True)})
    for name in _TERM_NAMES:
        row[f"J_{name}"] = ev.terms.get(name, "")
    metrics = ev.metrics.as_dict() if ev.metrics is not None else {}
    row.update({name: metrics.get(name, "") for name in _METRIC_NAMES})
    row["failure"] = "table cannot make it down-hand" if ev.failure else ""
    return row


def ranking_csv(problem: LayoutProblem, result: SearchResult) -> str:
    """``ranking.csv``: rank 1 is the best; the row ``start`` is the start layout."""
    rows = [_row(i + 1, ev, problem.keys) for i, ev in enumerate(result.ranking)]
    rows.append(_row("start", result.start, problem.keys))
    names = list(rows[0])
    return csv_text({n: [r[n] for r in rows] for n in names})


def _finite(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"non-finite number {value!r} in layout.json")
    return value


def _evaluation_json(ev: Evaluation, keys: Sequence[LayoutKey]) -> dict[str, Any]:
    return {
        "values": {k.key: _finite(v) for k, v in zip(keys, ev.x, strict=True)},
        "objective": _finite(ev.objective),
        "terms": {k: _finite(v) for k, v in ev.terms.items()},
        "metrics": (
            {k: _finite(v) for k, v in ev.metrics.as_dict().items()} if ev.metrics else None
        ),
        "failure": ev.failure or None,
    }


def layout_json(
    problem: LayoutProblem, settings: SearchSettings, result: SearchResult
) -> dict[str, Any]:
    """``layout.json``; everything before ``time_s`` depends on the cell and the settings only."""
    return {
        "weldgen": {"version": __version__},
        "cell": Path(problem.source).name,
        "vary": [{"key": k.key, "lo": k.lo, "hi": k.hi, "unit": k.unit} for k in problem.keys],
        "weights": dataclasses.asdict(problem.weights),
        "wrist": "exact" if problem.exact_wrist else "screened",
        "optimizer": {
            "method": "scipy.optimize.differential_evolution",
            "strategy": "best1bin",
            "updating": "deferred",
            "polish": False,
            "seed": settings.seed,
            "maxiter": settings.maxiter,
            "popsize": settings.popsize,
            "tol": settings.tol,
        },
        "evaluations": result.evaluations,
        "generations": result.generations,
        "stopped": result.message,
        "best": _evaluation_json(result.best, problem.keys),
        "start": {
            **_evaluation_json(result.start, problem.keys),
            "objective_in_search": _finite(result.start_objective_in_search),
        },
        "time_s": {
            "search": round(result.time_s, 6),
            "candidates_per_s": round(result.candidates_per_s, 3),
            "executor": result.executor,
            "workers": result.workers,
        },
    }


def write_plots(problem: LayoutProblem, result: SearchResult, out: Path) -> list[str]:
    """``objective_<key>.png`` per varied key; returns the file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    js = result.history_j
    positive = bool(js.size) and bool((js > 0).all())
    for i, k in enumerate(problem.keys):
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.scatter(result.history_x[:, i], js, s=8, alpha=0.45, color="#3b6ea8", lw=0,
                   label=f"{result.evaluations} candidates")  # fmt: skip
        ax.plot(result.start.x[i], result.start.objective, "kx", ms=9, mew=2, label="start")
        ax.plot(result.x[i], result.objective, "r*", ms=13, label="best")
        if positive:
            ax.set_yscale("log")
        ax.set(xlabel=f"{k.key} ({k.unit})", ylabel="objective J (lower is better)",
               title=f"layout objective against {k.key}")  # fmt: skip
        ax.legend(fontsize=8)
        name = f"objective_{k.slug}.png"
        fig.tight_layout()
        fig.savefig(out / name, dpi=100, metadata={"Software": None})
        plt.close(fig)
        names.append(name)
    return names


def write_layout_dir(
    out_dir: Path,
    problem: LayoutProblem,
    settings: SearchSettings,
    result: SearchResult,
    *,
    force: bool = False,
    plots: bool = True,
) -> Path:
    """Write every output file into ``out_dir`` atomically (see the module docstring).

    Raises
    ------
    OutputError
        As for ``weldgen plan``: a non-empty ``out_dir`` without ``force``, or a folder
        that cannot be written.
    """
    cell_text = best_cell_text(problem, result)
    files = {
        "best_cell.toml": cell_text,
        "ranking.csv": ranking_csv(problem, result),
        "layout.json": layout_json(problem, settings, result),
    }
    best_unreachable = bool(result.best.metrics and result.best.metrics.unreachable_samples)

    def extra(folder: Path) -> None:
        if not result.best.failure:  # else no layout in the bounds can be planned at all
            # What `weldgen plan best_cell.toml -o plan` writes (the same function).
            plan_cell_to_dir(folder / "best_cell.toml", folder / "plan",
                             allow_unreachable=best_unreachable,
                             allow_collisions=True, figures=plots)  # fmt: skip
            # (the search screens the clearance on a spread of samples: the plan is
            # written even where the best layout does not clear, as its report.json says)
        if plots:
            write_plots(problem, result, folder)

    return write_plan_dir(Path(out_dir), files, force=force, extra=extra)
