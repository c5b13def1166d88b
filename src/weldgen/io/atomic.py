"""Writing a plan folder and the one-file outputs of ``weldgen export`` and ``weldgen view``.

Public names: :func:`write_plan_dir`, :func:`write_text_file`, :func:`write_binary_file`,
:func:`check_output_dir`, :func:`check_output_file`,
:func:`csv_text`, :func:`interrupts_as_errors`. Everything goes into a temporary folder (or
file) beside the target and is renamed into place only when complete; an error or an
interrupt leaves no partial result, and ``force`` is needed to replace an existing output.
Numbers are written at full double precision; a NaN or infinity never reaches a file. What
the user sees: docs/errors.md, "How errors are reported" and ``OutputError``.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
import signal
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import Interrupted, OutputError

__all__ = [
    "check_output_dir",
    "check_output_file",
    "check_output_folder",
    "csv_text",
    "interrupts_as_errors",
    "write_binary_file",
    "write_plan_dir",
    "write_text_file",
]


def _cannot_write(what: str, path: Path, exc: OSError) -> OutputError:
    """``cannot write the {what} {path}: {reason} ({file})`` for a refused write."""
    reason = exc.strerror or type(exc).__name__
    where = f" ({exc.filename})" if exc.filename else ""
    return OutputError(f"cannot write the {what} {path}: {reason}{where}")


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


_received: list[int] = []
"""Signals received inside the outermost :func:`interrupts_as_errors` block."""
_depth = 0


@contextlib.contextmanager
def interrupts_as_errors() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise :class:`~weldgen.errors.Interrupted`
    (a ``KeyboardInterrupt``), so ``finally`` clauses run as for Ctrl-C, and are recorded:
    :func:`write_plan_dir` does not rename a finished folder into place after a signal,
    even if library code swallowed the exception (e.g. raised inside a finaliser).

    A signal the process ignores (a background job's SIGINT) stays ignored. Outside the
    main thread signals cannot be handled and are left alone.
    """
    global _depth

    def handler(signum: int, frame: object) -> None:
        _received.append(signum)
        raise Interrupted(signum)

    previous: dict[int, Any] = {}
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(sig) is not signal.SIG_IGN:
                previous[sig] = signal.signal(sig, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    if _depth == 0:
        _received.clear()
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1
        for sig, old in previous.items():
            signal.signal(sig, old)
        if _depth == 0:
            _received.clear()


def _raise_if_interrupted() -> None:
    if _received:
        raise Interrupted(_received[-1])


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
        ``out_dir`` is a file, or a non-empty folder and ``force`` is false, or the
        system refuses to write there (permissions, a file on the path, disk full).
    """
    out_dir = Path(out_dir)
    check_output_dir(out_dir, force=force)
    try:
        return _write_atomically(out_dir, files, extra)
    except OSError as exc:
        raise _cannot_write("output folder", out_dir, exc) from None


def check_output_dir(out_dir: Path, *, force: bool = False) -> None:
    """Refuse, before any work, an output folder :func:`write_plan_dir` would refuse.

    Raises
    ------
    OutputError
        ``out_dir`` is a file, or a non-empty folder and ``force`` is false, or the
        system refuses to list it.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"output {out_dir} exists and is not a folder")
    try:
        if out_dir.is_dir() and any(out_dir.iterdir()) and not force:
            raise OutputError(f"output folder {out_dir} is not empty; use --force to replace it")
    except OSError as exc:
        raise _cannot_write("output folder", out_dir, exc) from None


def _write_atomically(
    out_dir: Path,
    files: Mapping[str, str | Mapping[str, Any]],
    extra: Callable[[Path], object] | None,
) -> Path:
    """The body of :func:`write_plan_dir`: temporary folder, then rename.

    Each step that creates or moves a folder runs with SIGINT and SIGTERM held back
    (:func:`_signals_deferred`) together with the bookkeeping of what it did, so that an
    interrupt arriving at any moment leaves the flags telling the clean-up exactly
    what to remove or put back.
    """
    parent = out_dir.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp: Path | None = None
    old: Path | None = None
    moved = done = False
    with interrupts_as_errors():
        try:
            with _signals_deferred():
                tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.tmp-", dir=parent))
            for name, content in files.items():
                text = content if isinstance(content, str) else _json_text(content)
                (tmp / name).write_text(text, encoding="utf-8", newline="\n")
            if extra is not None:
                extra(tmp)
            if out_dir.exists():
                with _signals_deferred():
                    old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old-", dir=parent))
                with _signals_deferred():
                    os.replace(out_dir, old / "previous")
                    moved = True
            _raise_if_interrupted()
            with _signals_deferred():
                os.replace(tmp, out_dir)
                done = True
        finally:
            with _signals_deferred():
                if moved and not done and old is not None:  # put the previous output back
                    os.replace(old / "previous", out_dir)
                for folder in (tmp, old):
                    if folder is not None and folder.exists():
                        shutil.rmtree(folder, ignore_errors=True)
    return out_dir


def write_text_file(path: Path, text: str, *, force: bool = False) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` line ends, mode 0644) as the one file ``path``.

    The text goes to a private temporary file beside ``path`` that is renamed into place
    when complete (:func:`_write_file_atomically`): an error or an interrupt leaves no
    partial file, and with ``force`` the previous file stays until the rename.

    Raises
    ------
    OutputError
        ``path`` is a folder, or exists and ``force`` is false, or the system refuses
        to write there (permissions, a missing parent folder, disk full).
    """
    return _write_one_file(Path(path), text, force)


def write_binary_file(path: Path, data: bytes, *, force: bool = False) -> Path:
    """Write ``data`` (mode 0644) as the one file ``path``, as :func:`write_text_file`.

    Raises
    ------
    OutputError
        As :func:`write_text_file`.
    """
    return _write_one_file(Path(path), data, force)


def check_output_file(path: Path, *, force: bool = False) -> None:
    """Refuse, before any work, an output file :func:`write_text_file` would refuse.

    Raises
    ------
    OutputError
        ``path`` is a folder, or exists and ``force`` is false.
    """
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"output {path} is a folder; give a file name")
    if path.exists() and not force:
        raise OutputError(f"output file {path} exists; use --force to replace it")


def check_output_folder(path: Path) -> None:
    """Refuse, before any work, an output file whose folder does not exist, with the
    message :func:`write_text_file` would give (a file written beside it, such as a
    URDF's meshes, would otherwise be refused first, under its own name).

    Raises
    ------
    OutputError
        ``path``'s parent is not a folder.
    """
    path = Path(path)
    if not path.parent.is_dir():
        missing = FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), str(path.parent))
        raise _cannot_write("output file", path, missing)


def _write_one_file(path: Path, content: str | bytes, force: bool) -> Path:
    check_output_file(path, force=force)
    try:
        return _write_file_atomically(path, content)
    except OSError as exc:
        raise _cannot_write("output file", path, exc) from None


def _write_file_atomically(path: Path, content: str | bytes) -> Path:
    """The body of :func:`write_text_file`: temporary file, then rename.

    As in :func:`_write_atomically`, creating, renaming and removing the temporary file
    run with SIGINT and SIGTERM held back (:func:`_signals_deferred`) together with the
    bookkeeping of ``tmp``, and a signal swallowed by library code stops the rename.
    """
    tmp: str | None = None
    with interrupts_as_errors():
        try:
            with _signals_deferred():
                fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.tmp-", dir=path.parent)
                if isinstance(content, bytes):
                    fh = os.fdopen(fd, "wb")
                else:
                    fh = os.fdopen(fd, "w", encoding="utf-8", newline="\n")
            with fh:
                fh.write(content)
            os.chmod(tmp, 0o644)
            _raise_if_interrupted()
            with _signals_deferred():
                os.replace(tmp, path)
                tmp = None
        finally:
            with _signals_deferred():
                if tmp is not None:
                    with contextlib.suppress(OSError):
                        os.unlink(tmp)
    return path


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back during the block (POSIX; elsewhere a no-op): a
    signal that arrives meanwhile is handled as the block ends."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
