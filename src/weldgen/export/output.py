"""Writing one export file atomically, refusing to replace it without ``force``.

The text goes to a private temporary file beside the target, which is renamed into
place (``os.replace``) only when complete: an error or an interrupt (SIGINT/SIGTERM,
turned into exceptions by ``weldgen.plan_output.interrupts_as_errors``) leaves no
partial file, and with ``force`` the previous file stays until the rename.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from ..plan_output import OutputError, interrupts_as_errors

__all__ = ["write_text_atomically"]


def write_text_atomically(path: Path, text: str, *, force: bool = False) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` line ends) as the file ``path``.

    Raises
    ------
    OutputError
        ``path`` is a folder, or exists and ``force`` is false, or the system refuses
        to write there (permissions, a missing parent folder, disk full).
    """
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"output {path} is a folder; give a file name")
    if path.exists() and not force:
        raise OutputError(f"output file {path} exists; use --force to replace it")
    tmp: str | None = None
    try:
        with interrupts_as_errors():
            try:
                fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.tmp-", dir=path.parent)
                with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
                    fh.write(text)
                os.chmod(tmp, 0o644)
                os.replace(tmp, path)
                tmp = None
            finally:
                if tmp is not None:
                    with contextlib.suppress(OSError):
                        os.unlink(tmp)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        where = f" ({exc.filename})" if exc.filename else ""
        raise OutputError(f"cannot write the output file {path}: {reason}{where}") from None
    return path
