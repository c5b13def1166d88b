"""The global layout search: differential evolution over the varied layout parameters.

Public names: :func:`search_layout`, :class:`SearchSettings`, :class:`SearchResult`. The
settings, why every executor gives the same search and why the best layout is never worse
than the start: docs/layout.md, "The search".
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution

from .evaluate import Evaluation, LayoutProblem
from .executors import SerialMap, make_executor
from .keys import start_values

__all__ = ["SearchResult", "SearchSettings", "search_layout"]


@dataclass(frozen=True)
class SearchSettings:
    """Settings of the optimiser (``docs/layout.md``).

    ``popsize`` is scipy's multiplier: a generation has ``popsize * len(keys)`` candidates.
    ``workers`` local processes (1: in this process) unless ``dask`` gives a scheduler.
    """

    seed: int = 0
    maxiter: int = 30
    popsize: int = 15
    tol: float = 0.01
    workers: int = 1
    dask: str | None = None
    top: int = 10


@dataclass
class SearchResult:
    """What a search found.

    Attributes
    ----------
    x : tuple of float
        The best parameter values (file units), in the order of the problem's keys.
    objective : float
        Their ``J``.
    evaluations : int
        Candidates evaluated (scipy's ``nfev``).
    generations : int
        Generations after the first (scipy's ``nit``).
    message : str
        scipy's reason for stopping.
    start, best : Evaluation
        The start layout and the best one, with terms and metrics, evaluated with the
        wrist constraint planned exactly (as ``weldgen plan`` plans them) even where the
        search screened it (``LayoutProblem.exact_wrist``); ``objective`` is the search's
        value of the best, equal to ``best.objective`` unless the best is screened.
    start_objective_in_search : float
        The search's value of the start layout (screened like every candidate): the
        ``J`` recorded for it in the first generation when it lies within the bounds
        (scipy scales it to the unit cube and back, so its values agree to round-off),
        else evaluated once for the report.
    ranking : list of Evaluation
        The best ``top`` distinct candidates, best first.
    history_x : (E, P) array, history_j : (E,) array
        Every evaluated candidate and its ``J``, in evaluation order.
    time_s : float
        Wall time of the search, s (not counting the start's evaluation and the ranking).
    executor : str, workers : int
        Which executor ran the evaluations, with how many workers.
    """

    x: tuple[float, ...]
    objective: float
    evaluations: int
    generations: int
    message: str
    start: Evaluation
    best: Evaluation
    start_objective_in_search: float
    ranking: list[Evaluation]
    history_x: np.ndarray
    history_j: np.ndarray
    time_s: float
    executor: str
    workers: int

    @property
    def candidates_per_s(self) -> float:
        """Evaluations per second of wall time spent in the search."""
        return self.evaluations / self.time_s if self.time_s > 0 else 0.0


class _Recorder:
    """A map-like that passes batches to an executor and keeps every ``(x, J)``."""

    def __init__(self, executor: SerialMap) -> None:
        self.executor = executor
        self.xs: list[np.ndarray] = []
        self.js: list[float] = []

    def __call__(self, func: Callable[[Any], float], iterable: Iterable[Any]) -> list[float]:
        items = [np.array(x, dtype=float) for x in iterable]
        out = list(self.executor(func, items))
        self.xs.extend(items)
        self.js.extend(float(j) for j in out)
        return out


def _ranking(problem: LayoutProblem, xs: np.ndarray, js: np.ndarray, top: int) -> list[Evaluation]:
    """The ``top`` best distinct candidates, re-evaluated here for their terms."""
    order = np.argsort(js, kind="stable")
    seen: set[bytes] = set()
    out = []
    for i in order:
        key = xs[i].tobytes()
        if key in seen:
            continue
        seen.add(key)
        out.append(problem.evaluate(xs[i]))
        if len(out) >= top:
            break
    return out


def search_layout(
    problem: LayoutProblem,
    settings: SearchSettings,
    *,
    progress: Callable[[str], None] | None = None,
) -> SearchResult:
    """Search the layout that minimises the objective.

    Raises
    ------
    CellError, GeometryError
        The start cell itself cannot be planned for a reason no layout changes.
    LayoutError
        The executor cannot be started (``--dask`` unreachable, Dask not installed).
    """
    say = progress or (lambda _msg: None)
    problem.prepare()
    x0 = start_values(problem.doc, problem.keys)
    bounds = [(k.lo, k.hi) for k in problem.keys]
    inside = all(k.lo <= v <= k.hi for k, v in zip(problem.keys, x0, strict=True))
    size = settings.popsize * len(problem.keys)
    # Reported with the wrist constraint planned exactly, as `weldgen plan` plans them.
    exact = dataclasses.replace(problem, exact_wrist=True)
    with make_executor(settings.workers, settings.dask) as executor:
        start = exact.evaluate(x0)
        say(f"start layout: objective {start.objective:.6g}")
        t0 = time.perf_counter()
        recorder = _Recorder(executor)
        say(f"searching {len(problem.keys)} parameters, {size} candidates per generation, "
            f"{executor.workers} worker(s) ({executor.label})")  # fmt: skip
        generation = [0]

        def report(intermediate_result: Any) -> None:
            generation[0] += 1
            elapsed = time.perf_counter() - t0
            rate = executor.evaluations / elapsed if elapsed > 0 else 0.0
            say(f"generation {generation[0]}/{settings.maxiter}: best objective "
                f"{float(intermediate_result.fun):.6g}, {executor.evaluations} candidates, "
                f"{rate:.0f} candidates/s")  # fmt: skip

        res = differential_evolution(
            problem,
            bounds,
            rng=settings.seed,
            maxiter=settings.maxiter,
            popsize=settings.popsize,
            tol=settings.tol,
            workers=recorder,
            updating="deferred",
            polish=False,
            x0=np.array(x0) if inside else None,
            callback=report,
        )
        elapsed = time.perf_counter() - t0
        label, workers = executor.label, executor.workers
    xs = np.array(recorder.xs).reshape(-1, len(problem.keys))
    js = np.array(recorder.js)
    # scipy puts x0 first in the first generation: its J is the first one recorded.
    start_in_search = float(js[0]) if inside else problem(x0)
    best = exact.evaluate(res.x)
    return SearchResult(
        x=tuple(float(v) for v in res.x),
        objective=float(res.fun),
        evaluations=int(res.nfev),
        generations=int(res.nit),
        message=str(res.message),
        start=start,
        best=best,
        start_objective_in_search=start_in_search,
        ranking=_ranking(problem, xs, js, settings.top),
        history_x=xs,
        history_j=js,
        time_s=elapsed,
        executor=label,
        workers=workers,
    )
