"""User-facing errors of weldgen.

Every error a user can cause (a bad cell file, a bad expression, ...) is a
:class:`WeldgenError`; the command line prints its message and exits with
:attr:`WeldgenError.exit_code`. Anything else escaping the program is a bug.
"""

from __future__ import annotations

__all__ = [
    "CellError",
    "ConfigurationError",
    "ExpressionError",
    "Interrupted",
    "WeldgenError",
    "format_key",
    "one_line",
]


class WeldgenError(Exception):
    """Base class of every error that is the user's to fix.

    Attributes
    ----------
    exit_code : int
        Process exit status the command line uses for this error (2).
    """

    exit_code: int = 2


class ConfigurationError(WeldgenError, ValueError):
    """A bad setting of the environment, e.g. ``WELDGEN_BACKEND=fortran``, or
    ``WELDGEN_BACKEND=c`` where the C kernels cannot be built."""


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM raised as an interrupt, so that clean-up code runs.

    Attributes
    ----------
    signum : int
        The signal number; the command line exits with ``128 + signum`` (143).
    """

    def __init__(self, signum: int) -> None:
        super().__init__(f"signal {signum}")
        self.signum = signum


def one_line(text: str) -> str:
    """``text`` with control characters escaped (``\\n``, ``\\t``, ``\\u0007``), so that
    an error quoting a user's value stays one line."""
    out = []
    for ch in text:
        if ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ch == "\r":
            out.append("\\r")
        elif ord(ch) < 32 or 0x7F <= ord(ch) < 0xA0 or ch in "\u2028\u2029":
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return "".join(out)


def format_key(key: str) -> str:
    """Render a dotted key path the way the cell file spells it.

    Parameters
    ----------
    key : str
        Dotted path such as ``"track.axis"``, ``"robot.dh[3]"`` or ``"robot"``;
        ``""`` for the file as a whole.

    Returns
    -------
    str
        ``"[track] axis"``, ``"[robot] dh[3]"``, ``"[robot]"`` or ``""``.

    Examples
    --------
    >>> format_key("process.weave.amplitude")
    '[process] weave.amplitude'
    """
    if not key:
        return ""
    section, _, rest = key.partition(".")
    return f"[{section}] {rest}" if rest else f"[{section}]"


class CellError(WeldgenError):
    """A problem in a cell file, located by its key path.

    Parameters
    ----------
    key : str
        Dotted TOML path of the offending value, e.g. ``"track.axis"`` or
        ``"robot.dh[3]"`` (indices in brackets count from 0); ``""`` when the
        problem concerns the whole file (unreadable, TOML syntax).
    problem : str
        What is wrong, in words, including the offending value.
    source : str or None
        Name of the cell file, when known; it prefixes the message.
    code : str or None
        Stable identifier of the message (see ``docs/cell-file.md``).

    Examples
    --------
    >>> str(CellError("track.axis", "must be a unit vector", source="cell.toml"))
    'cell.toml: [track] axis: must be a unit vector'
    """

    def __init__(
        self,
        key: str,
        problem: str,
        *,
        source: str | None = None,
        code: str | None = None,
    ) -> None:
        super().__init__(key, problem)
        self.key = key
        self.problem = problem
        self.source = source
        self.code = code

    def __str__(self) -> str:
        parts = [self.source or "", format_key(self.key), self.problem]
        return one_line(": ".join(part for part in parts if part))


class ExpressionError(CellError):
    """An expression string in a cell file that the safe parser refused.

    Parameters
    ----------
    key, problem, source, code
        As for :class:`CellError`.
    expression : str or None
        The refused text (truncated to 200 characters for very long input).
    """

    def __init__(
        self,
        key: str,
        problem: str,
        *,
        source: str | None = None,
        code: str | None = None,
        expression: str | None = None,
    ) -> None:
        super().__init__(key, problem, source=source, code=code)
        self.expression = expression
