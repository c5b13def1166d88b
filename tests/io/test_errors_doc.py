"""docs/errors.md lists every error class and every cell-file message code the program
has, and nothing that does not exist (issue 7, item 7)."""

from __future__ import annotations

import re
from pathlib import Path

import weldgen.errors
from weldgen.cell import MESSAGES
from weldgen.errors import Interrupted, WeldgenError

DOCS = Path(__file__).resolve().parents[2] / "docs"
TEXT = (DOCS / "errors.md").read_text(encoding="utf-8")
MODULES = (weldgen.errors,)


def _all_subclasses(cls: type) -> set[type]:
    out = set()
    for sub in cls.__subclasses__():
        out |= {sub} | _all_subclasses(sub)
    return out


def _documented_classes() -> set[str]:
    headings = [line for line in TEXT.splitlines() if line.startswith("#")]
    return {name for line in headings for name in re.findall(r"`([A-Z]\w+)`", line)}


def _weldgen_classes() -> dict[str, type]:
    found = {}
    for module in MODULES:
        for name, value in vars(module).items():
            if isinstance(value, type) and issubclass(value, WeldgenError | Interrupted):
                found[name] = value
    return found


def test_every_documented_class_exists_and_is_a_user_error() -> None:
    classes = _weldgen_classes()
    for name in _documented_classes():
        assert name in classes, f"docs/errors.md documents {name}, which does not exist"
        cls = classes[name]
        if cls is not Interrupted:
            assert issubclass(cls, WeldgenError) and cls.exit_code == 2, name


def test_every_user_error_class_is_documented() -> None:
    defined = {
        cls.__name__
        for cls in _all_subclasses(WeldgenError) | {Interrupted}
        if cls.__module__.startswith("weldgen")
    }
    assert defined <= _documented_classes(), defined - _documented_classes()


def test_the_cell_error_table_lists_every_message_code() -> None:
    section = TEXT.split("## Cell-file errors", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^\| `([a-z0-9-]+)` \|", section, flags=re.MULTILINE)
    assert len(listed) == len(set(listed))
    assert set(listed) == set(MESSAGES)
    detailed = (DOCS / "cell-file.md").read_text(encoding="utf-8")
    for code in listed:
        assert f"#### `{code}`" in detailed, code
