"""One candidate layout's evaluation: a pure function of the parameter vector.

Public names: :class:`LayoutProblem` (small and picklable: ``problem(x) -> J``) and
:class:`Evaluation`. A candidate ``x`` (file units: mm, deg) is validated as a cell, planned
on the process's shared Step 1 and reduced to the objective; the same ``x`` gives the same
``J`` in every process. What is shared and the wrist screen are in docs/layout.md, "The
search" and "The wrist screen".
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..cell import Cell, parse_cell
from ..errors import GeometryError, TableUnreachableError
from ..planning.coordinator import Plan, plan
from .keys import LayoutKey, apply_values
from .objective import Metrics, Weights, failure_objective, measure, objective
from .shared_trajectory import SharedWeldTrajectory

__all__ = ["Evaluation", "LayoutProblem"]

_CONTEXTS: OrderedDict[str, SharedWeldTrajectory] = OrderedDict()
_MAX_CONTEXTS = 4


@dataclass(frozen=True)
class Evaluation:
    """The result of one candidate.

    Attributes
    ----------
    x : tuple of float
        The parameter values (file units), in the order of the problem's keys.
    objective : float
        ``J``, to be minimised.
    terms : dict
        The weighted terms of ``J`` (empty when Step 1 failed).
    metrics : Metrics or None
        None when the table cannot make the seam down-hand (``failure`` says why).
    failure : str
        The Step 1 error message, or ``""``.
    """

    x: tuple[float, ...]
    objective: float
    terms: dict[str, float] = field(default_factory=dict)
    metrics: Metrics | None = None
    failure: str = ""


@dataclass(frozen=True)
class LayoutProblem:
    """The layout search's evaluation function: ``problem(x) -> J``.

    Parameters
    ----------
    doc
        The start cell's TOML document (as :func:`tomllib.loads` gives it).
    source
        The cell file's name (for messages).
    keys
        The varied parameters.
    weights
        The objective's weights.
    exact_wrist
        Plan wrist-violating candidates with the wrist constraint on instead of screening
        them with it off (the default; docs/layout.md, "The wrist screen").
    backend
        Kernel backend (None: C where possible).
    """

    doc: Mapping[str, Any]
    source: str
    keys: tuple[LayoutKey, ...]
    weights: Weights = field(default_factory=Weights)
    exact_wrist: bool = False
    backend: str | None = None

    @functools.cached_property
    def weld_key(self) -> str:
        """SHA-256 (hex) of the start document, the file name and the backend: the key of
        the per-process shared Step 1; the varied keys, the weights and ``exact_wrist``
        do not enter it."""
        data = json.dumps([self.doc, self.source, self.backend], sort_keys=True, default=str)
        return hashlib.sha256(data.encode()).hexdigest()

    def cell(self, x: Sequence[float]) -> Cell:
        """The candidate cell for ``x`` (validated by the cell loader)."""
        return parse_cell(apply_values(self.doc, self.keys, x), source=self.source)

    def prepare(self) -> SharedWeldTrajectory:
        """Load the start cell and sample its seam in this process.

        Raises
        ------
        CellError, GeometryError
            The start cell is invalid or its seam cannot be sampled.
        """
        return self._shared(parse_cell(self.doc, source=self.source))

    def _shared(self, cell: Cell) -> SharedWeldTrajectory:
        key = self.weld_key
        shared = _CONTEXTS.get(key)
        if shared is None:
            shared = SharedWeldTrajectory(cell, backend=self.backend)
            _CONTEXTS[key] = shared
            while len(_CONTEXTS) > _MAX_CONTEXTS:
                _CONTEXTS.popitem(last=False)
        return shared

    def plan(self, x: Sequence[float]) -> tuple[Cell, Plan, bool]:
        """Plan candidate ``x``: ``(cell, plan, wrist_screened)``.

        ``wrist_screened`` is True when the plan was made with the wrist constraint off and
        the constraint would act somewhere (docs/layout.md, "The wrist screen").

        Raises
        ------
        weldgen.errors.GeometryError
            Step 1 fails for this candidate (e.g. the table cannot make it down-hand).
        """
        cell = self.cell(x)
        weld = self._shared(cell).weld(cell)
        if cell.constraints.theta5 and not self.exact_wrist:
            free = dataclasses.replace(
                cell, constraints=dataclasses.replace(cell.constraints, theta5=False)
            )
            p = plan(
                free, allow_unreachable=True, allow_outside_limits=True, weld=weld,
                backend=self.backend, allow_over_limits=True, clearance=False,
            )  # fmt: skip
            # Where the constraint would not act, the constrained plan is this one.
            return cell, p, bool((np.abs(p.cos_q5) > cell.constraints.delta5).any())
        p = plan(
            cell, allow_unreachable=True, allow_outside_limits=True, weld=weld,
            backend=self.backend, allow_over_limits=True, clearance=False,
        )  # fmt: skip
        return cell, p, False

    def evaluate(self, x: Sequence[float]) -> Evaluation:
        """Objective, terms and metrics of candidate ``x``."""
        xs = tuple(float(v) for v in x)
        try:
            cell, p, screened = self.plan(xs)
        except TableUnreachableError as exc:
            n = self._n_samples()
            miss = float(exc.miss) if np.isfinite(exc.miss) else np.pi
            j = failure_objective(self.weights, n, len(exc.samples), miss)
            return Evaluation(xs, j, failure=str(exc))
        except GeometryError as exc:
            return Evaluation(xs, failure_objective(self.weights, 1, 1, np.pi), failure=str(exc))
        metrics = measure(cell, p, wrist_screened=screened)
        j, terms = objective(metrics, self.weights, cell)
        return Evaluation(xs, j, terms, metrics)

    def _n_samples(self) -> int:
        shared = _CONTEXTS.get(self.weld_key)
        return shared.n_samples if shared is not None else 1

    def __call__(self, x: Sequence[float]) -> float:
        """``J`` of candidate ``x`` (what the optimiser minimises)."""
        return self.evaluate(x).objective
