"""Global off-line layout optimisation: where the table and the track stand.

``weldgen layout`` varies layout parameters named by their cell-file keys
(:mod:`~weldgen.layout.keys`) by differential evolution (:mod:`~weldgen.layout.search`),
evaluates each candidate by the whole coordinator (:mod:`~weldgen.layout.evaluate`,
:mod:`~weldgen.layout.objective`), locally or on a Dask cluster
(:mod:`~weldgen.layout.executors`), and writes the best layout, a ranking, its plan and
plots (:mod:`~weldgen.layout.outputs`). See docs/layout.md.
"""

from ..errors import LayoutError
from .evaluate import Evaluation, LayoutProblem
from .keys import LAYOUT_KEYS, LayoutKey, apply_values, parse_vary, start_values
from .objective import Metrics, Weights, measure, objective, parse_weights
from .search import SearchResult, SearchSettings, search_layout
from .toml_writer import dumps_cell

__all__ = [
    "LAYOUT_KEYS",
    "Evaluation",
    "LayoutError",
    "LayoutKey",
    "LayoutProblem",
    "Metrics",
    "SearchResult",
    "SearchSettings",
    "Weights",
    "apply_values",
    "dumps_cell",
    "measure",
    "objective",
    "parse_vary",
    "parse_weights",
    "search_layout",
    "start_values",
]
