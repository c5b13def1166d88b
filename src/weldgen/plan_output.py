"""Writing a plan: ``trajectory.csv``, ``cell.json``, ``report.json`` (CONTRACT.md).

Outputs are written atomically: everything goes into a private temporary folder
beside the target, which is renamed into place only when complete. An interrupt
(SIGINT, or SIGTERM turned into one) or any error removes the temporary folder
and leaves no partial result. A non-empty target folder is not replaced unless
``force`` is given. Numbers are written at full double precision (shortest
round-trip ``repr``); a NaN or infinity never reaches a file.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .errors import WeldgenError

__all__ = ["OutputError", "csv_text", "write_plan_dir"]


class OutputError(WeldgenError):
    """The output folder cannot be written as asked."""


def _cell_text(value: Any) -> str:
    if isinstance(value, str):
        if any(c in value for c in ',"\n'):
            raise ValueError(f"CSV text value {value!r} needs quoting")
        return value
    if isinstance(value, bool | np.bool_):
        return "1" if value else "0"
    if isinstance(value, int | np.integer):
        return str(int(value))
    f = float(value)
    if not np.isfinite(f):
        raise ValueError("non-finite number in trajectory output")
    return repr(f)


def csv_text(columns: Mapping[str, Sequence[Any] | np.ndarray]) -> str:
    """CSV with a header row; every column the same length; full precision.

    Raises ``ValueError`` on ragged columns or a non-finite number: a bug, never
    something to write.
    """
    names = list(columns)
    cols = [
        np.asarray(columns[n]) if not isinstance(columns[n], list) else columns[n] for n in names
    ]
    lengths = {len(c) for c in cols}
    if len(lengths) > 1:
        raise ValueError(
            f"columns of unequal length: {dict(zip(names, map(len, cols), strict=True))}"
        )
    for n, c in zip(names, cols, strict=True):
        if isinstance(c, np.ndarray) and c.dtype.kind == "f" and not np.isfinite(c).all():
            bad = int(np.flatnonzero(~np.isfinite(c))[0])
            raise ValueError(f"column {n} has a non-finite value at row {bad}")
    n_rows = lengths.pop() if lengths else 0
    lines = [",".join(names)]
    for i in range(n_rows):
        lines.append(",".join(_cell_text(c[i]) for c in cols))
    return "\n".join(lines) + "\n"


def _json_text(data: Any) -> str:
    return json.dumps(data, indent=1, allow_nan=False) + "\n"


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    def handler(signum: int, frame: object) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def write_plan_dir(
    out_dir: Path,
    files: Mapping[str, str | Mapping[str, Any]],
    *,
    force: bool = False,
    extra: Callable[[Path], object] | None = None,
) -> Path:
    """Write ``files`` ({name: text or JSON-able mapping}) as the folder ``out_dir``.

    ``extra(folder)`` may write further files (e.g. figures) into the temporary
    folder before it is moved into place.

    Raises
    ------
    OutputError
        ``out_dir`` is a file, or a non-empty folder and ``force`` is false.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"output {out_dir} exists and is not a folder")
    if out_dir.is_dir() and any(out_dir.iterdir()) and not force:
        raise OutputError(f"output folder {out_dir} is not empty; use --force to replace it")
    parent = out_dir.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    with _sigterm_as_interrupt():
        tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.tmp-", dir=parent))
        try:
            for name, content in files.items():
                text = content if isinstance(content, str) else _json_text(content)
                (tmp / name).write_text(text)
            if extra is not None:
                extra(tmp)
            old = None
            if out_dir.exists():
                old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old-", dir=parent))
                os.replace(out_dir, old / "previous")
            os.replace(tmp, out_dir)
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
    return out_dir
