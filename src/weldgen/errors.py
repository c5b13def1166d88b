"""Every error class of weldgen and the helpers that word their messages.

Every error a user can cause is a :class:`WeldgenError` (exit status
:attr:`WeldgenError.exit_code`); Step 1's are :class:`GeometryError` subclasses;
:class:`Interrupted` is a ``KeyboardInterrupt``. Helpers: :func:`one_line`,
:func:`did_you_mean`, :func:`format_key`. docs/errors.md lists every class and message,
with its cause and fix.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from functools import partial

__all__ = [
    "CellError",
    "CellWarning",
    "CollisionError",
    "ConfigurationError",
    "ExportError",
    "ExpressionError",
    "GeometryError",
    "Interrupted",
    "JointLimitError",
    "LayoutError",
    "OutputError",
    "SeamKernelError",
    "SeamOffSurfaceError",
    "SeamSpeedError",
    "SeamStopsError",
    "SurfaceGradientError",
    "TableError",
    "TableUnreachableError",
    "UnreachableError",
    "WeldSpeedError",
    "WeldgenError",
    "did_you_mean",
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


def did_you_mean(
    name: str, candidates: Iterable[str], *, ignore_case: bool = False, brackets: bool = False
) -> str:
    """`` (did you mean `x`?)`` for the candidate closest to ``name``, or ``""``.

    Closest: ``difflib``'s best match at a similarity of at least 0.6; with
    ``ignore_case`` a candidate equal to ``name`` but for case comes first. ``brackets``
    writes the candidate as a section, ``[x]``, instead of ```x```.

    Examples
    --------
    >>> did_you_mean("lamb", ["lam", "r"])
    ' (did you mean `lam`?)'
    """
    names = list(candidates)
    close = [c for c in names if c.lower() == name.lower()] if ignore_case else []
    close = close or difflib.get_close_matches(name, names, n=1, cutoff=0.6)
    if not close:
        return ""
    shown = f"[{close[0]}]" if brackets else f"`{close[0]}`"
    return f" (did you mean {shown}?)"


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


class CellWarning(UserWarning):
    """A likely mistake in a cell file: planned as written, unless ``--strict``.

    Parameters
    ----------
    key : str
        Dotted TOML path of the suspicious value, as for :class:`CellError`.
    problem : str
        What looks wrong and the probable fix.
    source : str or None
        Name of the cell file, when known; it prefixes the message.
    code : str
        Stable identifier (``docs/errors.md``, *Warnings*).

    ``str()`` is ``FILE: [section] key: problem``; :meth:`as_error` gives the
    :class:`CellError` that ``--strict`` raises instead.
    """

    def __init__(self, key: str, problem: str, *, code: str, source: str | None = None) -> None:
        super().__init__(key, problem)
        self.key = key
        self.problem = problem
        self.code = code
        self.source = source

    def __str__(self) -> str:
        parts = [self.source or "", format_key(self.key), self.problem]
        return one_line(": ".join(part for part in parts if part))

    def __reduce__(self) -> tuple[object, tuple[str, str]]:
        return partial(CellWarning, code=self.code, source=self.source), (self.key, self.problem)

    def as_error(self) -> CellError:
        """The :class:`CellError` with the same key, problem, code and source."""
        return CellError(self.key, f"{self.problem} (--strict)", source=self.source, code=self.code)

    def to_json_dict(self) -> dict[str, str]:
        """``{"code", "key", "message"}`` for ``report.json``."""
        return {"code": self.code, "key": self.key, "message": str(self)}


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
        self, key: str, problem: str, *, expression: str | None = None, **where: str | None
    ) -> None:
        super().__init__(key, problem, **where)
        self.expression = expression


class GeometryError(WeldgenError):
    """The seam, surface or table of a cell cannot give a down-hand weld trajectory."""


class SeamOffSurfaceError(GeometryError):
    """The seam leaves the part surface.

    Attributes
    ----------
    lam : float
        Seam parameter of the worst point.
    distance : float
        ``|surf| / |grad surf|`` there: the (first-order) distance from the surface, mm.
    """

    def __init__(self, message: str, *, lam: float, distance: float) -> None:
        super().__init__(message)
        self.lam = lam
        self.distance = distance


class SurfaceGradientError(GeometryError):
    """The surface gradient vanishes (or is not finite) on the seam: no normal there.

    Attributes
    ----------
    lam : float
        Seam parameter of the first such point.
    """

    def __init__(self, message: str, *, lam: float) -> None:
        super().__init__(message)
        self.lam = lam


class SeamStopsError(GeometryError):
    """``|dP/dlam|`` vanishes: the seam stops, the tangent (and the weld speed) is undefined.

    Attributes
    ----------
    lam : float or None
        Seam parameter where it stops, when known.
    """

    def __init__(self, message: str, *, lam: float | None) -> None:
        super().__init__(message)
        self.lam = lam


class TableError(GeometryError):
    """The table's DH rows and fixed joints are not a two-joint down-hand positioner."""


class TableUnreachableError(GeometryError):
    """No table joint values make the surface normal vertical at some samples.

    Attributes
    ----------
    samples : tuple of int
        Indices of the samples that miss.
    miss : float
        Largest angle between the best reachable normal and world +z, rad.
    """

    def __init__(self, message: str, *, samples: tuple[int, ...], miss: float) -> None:
        super().__init__(message)
        self.samples = samples
        self.miss = miss


class SeamKernelError(GeometryError):
    """The per-cell seam kernels cannot be derived from the cell's expressions, or give a
    sur frame whose axes are not unit vectors (docs/errors.md, ``SeamKernelError``).

    Attributes
    ----------
    lam : float or None
        Seam parameter of the first bad sample, when known.
    """

    def __init__(self, message: str, *, lam: float | None = None) -> None:
        super().__init__(message)
        self.lam = lam


class SeamSpeedError(WeldgenError, ValueError):
    """``ds/dlam`` is zero, nearly zero or not finite at :attr:`lam` (the seam stops).

    Raised by :mod:`weldgen.planning.arc_length`; the seam sampling re-raises it as
    :class:`SeamStopsError` (docs/errors.md).

    Attributes
    ----------
    lam : float
        Seam parameter where the speed fails.
    """

    def __init__(self, message: str, lam: float) -> None:
        super().__init__(message)
        self.lam = lam


class UnreachableError(WeldgenError):
    """No track position within the limits reaches some weld points."""


class WeldSpeedError(WeldgenError):
    """An axis cannot follow the weld speed within its speed or acceleration limits, and
    ``[process] speed_min`` is not given or is too high there (docs/errors.md,
    ``WeldSpeedError``).

    Attributes
    ----------
    axis : str or None
        The axis (``track``, an arm joint's name, ``table_j``).
    samples : tuple of int
        The first and last sample of the stretch where it cannot follow.
    s_range : tuple of float
        Their arc lengths, mm.
    quantity : str
        ``"speed"`` or ``"acceleration"``: the limit exceeded.
    need, allowed : float
        The largest value needed there and the limit (mm or rad, per s or s^2).
    speed_that_works : float
        The largest constant weld speed within every limit (without ``speed_min``) or the
        largest ``speed_min`` that works (with it), mm/s, rounded down.
    cause : str
        The message up to the speed it proposes (the axis, where, what it needs and may
        use), for :func:`weldgen.planning.weld_speed.with_speed_that_works`; ``""`` for the
        ``speed_min`` form.
    """

    def __init__(
        self,
        message: str,
        *,
        axis: str | None = None,
        samples: tuple[int, int] = (0, 0),
        s_range: tuple[float, float] = (0.0, 0.0),
        quantity: str = "",
        need: float = 0.0,
        allowed: float = 0.0,
        speed_that_works: float = 0.0,
        cause: str = "",
    ) -> None:
        super().__init__(message)
        self.cause = cause
        self.axis = axis
        self.samples = samples
        self.s_range = s_range
        self.quantity = quantity
        self.need = need
        self.allowed = allowed
        self.speed_that_works = speed_that_works


class JointLimitError(WeldgenError):
    """A joint's path along the seam fits its position limits at no whole number of turns,
    on the chosen branch (or on every branch, with ``branch = "auto"``): the message names
    the joint, the samples and ``s``, the range needed and the limits (docs/errors.md)."""


class CollisionError(WeldgenError):
    """Two bodies that must not touch come closer than ``[constraints] clearance`` along
    the plan, and moving the track within its corridor does not clear them
    (docs/clearance.md; ``--allow-collisions`` plans anyway).

    Attributes
    ----------
    pair : tuple of 2 str
        The two bodies (docs/clearance.md, "The bodies"), e.g. ``("torch", "part")``.
    samples : tuple of int
        The first and last sample of the stretch.
    s_range : tuple of float
        Their arc lengths, mm.
    distance : float
        The smallest signed distance there, mm: negative, it is the penetration depth.
    sample : int
        The sample of that distance.
    margin : float
        ``[constraints] clearance``, mm.
    """

    def __init__(
        self,
        message: str,
        *,
        pair: tuple[str, str] = ("", ""),
        samples: tuple[int, int] = (0, 0),
        s_range: tuple[float, float] = (0.0, 0.0),
        distance: float = 0.0,
        sample: int = 0,
        margin: float = 0.0,
    ) -> None:
        super().__init__(message)
        self.pair = pair
        self.samples = samples
        self.s_range = s_range
        self.distance = distance
        self.sample = sample
        self.margin = margin


class OutputError(WeldgenError):
    """The output folder or file cannot be written as asked."""


class _OneLine:
    """Mixin: the message, whatever it quotes, is kept on one line (:func:`one_line`)."""

    def __init__(self, message: str) -> None:
        super().__init__(one_line(message))


class ExportError(_OneLine, WeldgenError):
    """A plan folder (``trajectory.csv``, ``cell.json``) or cell that cannot be exported;
    one line naming the file and the key or column (docs/errors.md, ``ExportError``)."""


class LayoutError(_OneLine, WeldgenError):
    """A ``weldgen layout`` setting that cannot be used; one line naming the option
    (docs/errors.md, ``LayoutError``; docs/layout.md, *Errors*)."""
