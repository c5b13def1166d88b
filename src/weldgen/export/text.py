"""Quoting user-controlled text (file names) inside the comments of exported files."""

from __future__ import annotations

from ..errors import one_line

__all__ = ["comment_text"]


def comment_text(text: str) -> str:
    """``text`` safe inside a one-line comment of any export: control characters escaped
    (``weldgen.errors.one_line``), no ``--`` (which would end an XML comment), no ``*/``."""
    text = one_line(str(text))
    while "--" in text:
        text = text.replace("--", "-\u2010")
    return text.replace("*/", "* /")
