"""weldgen layout on a real Dask cluster (issue 8, item 4): a LocalCluster of two worker
processes gives the same search as one local process with the same seed."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from weldgen.layout import LayoutProblem, SearchSettings, parse_vary, search_layout

distributed = pytest.importorskip("dask.distributed")

POOR = Path(__file__).resolve().parents[2] / "examples" / "skewed_pipe_poor_layout.toml"


def test_a_dask_cluster_gives_the_same_result_as_the_local_run() -> None:
    doc = tomllib.loads(POOR.read_text(encoding="utf-8"))
    doc["process"]["spacing"] = 20.0  # 110 samples: a few ms per candidate
    problem = LayoutProblem(
        doc, str(POOR), parse_vary(["table.base.xyz[0]=300:1500", "table.base.xyz[1]=-600:600"])
    )
    settings = SearchSettings(seed=11, maxiter=5, popsize=6, workers=1)
    local = search_layout(problem, settings)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        remote = search_layout(
            problem, SearchSettings(seed=11, maxiter=5, popsize=6, dask=cluster.scheduler_address)
        )
    assert (remote.executor, remote.workers) == ("dask", 2)
    assert remote.x == local.x
    assert remote.objective == local.objective
    assert remote.evaluations == local.evaluations == len(local.history_j)
    assert np.array_equal(remote.history_x, local.history_x)
    assert np.array_equal(remote.history_j, local.history_j)
    assert remote.best.metrics == local.best.metrics
