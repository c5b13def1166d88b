"""Map-like evaluators for the optimiser: in-process, a local process pool, Dask.

Each is a context manager whose instance is called as ``ex(func, iterable)`` (the form
:func:`scipy.optimize.differential_evolution` calls ``workers`` with) and returns the
results in the order of ``iterable``, so every executor gives the optimiser the same
numbers and the search is the same run whichever is used. Each counts the evaluations
(``evaluations``) for the progress line's candidates and candidates per second.
"""

from __future__ import annotations

import math
import multiprocessing
import signal
from collections.abc import Callable, Iterable
from types import TracebackType
from typing import Any

from ..errors import LayoutError

__all__ = ["DaskMap", "PoolMap", "SerialMap", "make_executor"]


def _run_batch(func: Callable[[Any], Any], items: list[Any]) -> list[Any]:
    """Evaluate one batch, in order (in this process, or on a Dask worker)."""
    return [func(item) for item in items]


class SerialMap:
    """Evaluate in this process, one candidate after another (``--workers 1``)."""

    workers = 1
    label = "in-process"

    def __init__(self) -> None:
        self.evaluations = 0

    def __enter__(self) -> SerialMap:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close(failed=kind is not None)

    def close(self, *, failed: bool = False) -> None:
        """Release the workers (terminate them if ``failed``)."""

    def _run(self, func: Callable[[Any], Any], items: list[Any]) -> list[Any]:
        return _run_batch(func, items)

    def __call__(self, func: Callable[[Any], Any], iterable: Iterable[Any]) -> list[Any]:
        items = list(iterable)
        out = self._run(func, items)
        self.evaluations += len(items)
        return out


def _ignore_interrupts() -> None:
    """Worker initialiser: Ctrl-C and SIGTERM are the parent's to handle (it terminates
    the pool), so workers do not print tracebacks of their own."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


class PoolMap(SerialMap):
    """A pool of ``workers`` local processes (forked where the system can, so they start
    with this process's loaded kernels and sampled seam)."""

    label = "process pool"

    def __init__(self, workers: int) -> None:
        super().__init__()
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        self.workers = workers
        self._pool = ctx.Pool(workers, initializer=_ignore_interrupts)

    def close(self, *, failed: bool = False) -> None:
        if failed:
            self._pool.terminate()
        else:
            self._pool.close()
        self._pool.join()

    def _run(self, func: Callable[[Any], Any], items: list[Any]) -> list[Any]:
        chunk = max(1, math.ceil(len(items) / (4 * self.workers)))
        return self._pool.map(func, items, chunksize=chunk)


def _check_address(address: str) -> None:
    """Refuse a malformed scheduler address before a client exists (a half-built client
    would complain again when the process ends). Raises ``ValueError``."""
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import get_backend

    scheme, location = parse_address(address)
    get_backend(scheme)
    if scheme in ("tcp", "tls"):
        parse_host_port(location)


class DaskMap(SerialMap):
    """Send batches of candidates to an existing Dask distributed cluster.

    Parameters
    ----------
    address
        The scheduler's address, e.g. ``tcp://10.0.0.5:8786``.
    """

    label = "dask"

    def __init__(self, address: str, *, timeout_s: float = 10.0) -> None:
        super().__init__()
        try:
            from dask.distributed import Client
        except ImportError:
            raise LayoutError(
                "--dask needs Dask's distributed scheduler, which is not installed: "
                "pip install 'weldgen[dask]'"
            ) from None
        try:
            _check_address(address)
            self._client = Client(address, timeout=timeout_s, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            reason = " ".join(str(exc).split()) or type(exc).__name__
            raise LayoutError(
                f"--dask {address}: cannot connect to the Dask scheduler ({reason})"
            ) from None
        self.address = address
        self.workers = max(1, sum(self._client.nthreads().values()))

    def close(self, *, failed: bool = False) -> None:
        self._client.close()

    def _run(self, func: Callable[[Any], Any], items: list[Any]) -> list[Any]:
        size = max(1, math.ceil(len(items) / (2 * self.workers)))
        batches = [items[i : i + size] for i in range(0, len(items), size)]
        futures = [self._client.submit(_run_batch, func, b, pure=False) for b in batches]
        return [r for batch in self._client.gather(futures) for r in batch]


def make_executor(workers: int, dask: str | None) -> SerialMap:
    """The executor for ``--workers N`` / ``--dask ADDRESS`` (Dask wins when given)."""
    if dask:
        return DaskMap(dask)
    if workers < 1:
        raise LayoutError(f"--workers must be at least 1, got {workers}")
    return SerialMap() if workers == 1 else PoolMap(workers)
