"""The public arm API (README): FK, IK and singularity measures of the Cybotech WV15.

A thin facade over :mod:`weldgen.planning.arm`, where the functions and their contracts
(frames, units, branch numbering, status bits) are documented; it re-exports that
module's ``__all__``.
"""

from __future__ import annotations

from .planning import arm as _arm
from .planning.arm import *  # noqa: F403 (the facade: exactly weldgen.planning.arm.__all__)

__all__ = _arm.__all__
