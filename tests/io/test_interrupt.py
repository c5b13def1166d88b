"""An interrupted ``weldgen plan`` (SIGINT or SIGTERM mid-way) leaves no partial result
(issue 7, item 6): no output folder, no temporary folder, a previous output intact, a
one-line message and the exit status 128 + signal number (130, 143).

The run is a real ``weldgen plan`` in a subprocess; the signal is sent once its progress
messages show it planning, or once its temporary output folder exists (while it draws
the figures, which takes about a second).
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

CELL = Path(__file__).resolve().parents[2] / "examples" / "skewed_pipe.toml"


def _wait_for(condition, timeout: float = 60.0) -> None:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError("timed out")
        time.sleep(0.001)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("phase", ["planning", "writing", "replacing"])
def test_interrupted_plan_leaves_no_partial_result(
    tmp_path: Path, sig: signal.Signals, phase: str
) -> None:
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "weldgen.cli", "plan", str(CELL), "-o", str(out)]
    if phase == "replacing":
        out.mkdir()
        (out / "previous.txt").write_text("the previous plan")
        argv.append("--force")
    proc = subprocess.Popen(
        argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        assert proc.stderr is not None
        trigger = "weldgen: step 1" if phase == "planning" else "weldgen: writing"
        seen = []
        for line in proc.stderr:
            seen.append(line)
            if line.startswith(trigger):
                break
        else:
            raise AssertionError(f"the run ended before {trigger!r}: {''.join(seen)}")
        if phase != "planning":
            _wait_for(lambda: any(tmp_path.glob(".out.tmp-*")))
        proc.send_signal(sig)
        stdout, rest = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    err = "".join(seen) + rest
    assert proc.returncode == 128 + sig, err
    # no traceback, unless Python reports the interrupt landing in a finaliser it ignores
    assert "Traceback" not in err or "Exception ignored in" in err, err
    assert err.splitlines()[-1] == f"weldgen: interrupted ({sig.name})"
    assert stdout == ""
    left = sorted(p.name for p in tmp_path.iterdir())
    if phase == "replacing":
        assert left == ["out"]
        assert [p.name for p in out.iterdir()] == ["previous.txt"]
    else:
        assert left == []


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_an_interrupt_swallowed_by_library_code_still_stops_the_rename(
    tmp_path: Path, sig: signal.Signals
) -> None:
    """Python drops an exception raised in a finaliser (``Exception ignored in ...``);
    the signal is recorded as well, so the finished folder is not renamed into place."""
    import os

    from weldgen.errors import Interrupted
    from weldgen.io.atomic import write_plan_dir

    def swallowing_figures(folder: Path) -> None:
        (folder / "figure.png").write_bytes(b"png")
        try:
            os.kill(os.getpid(), sig)
            time.sleep(1.0)  # the handler runs here
        except KeyboardInterrupt:
            pass  # what a careless library (or a finaliser) does

    with pytest.raises(Interrupted) as info:
        write_plan_dir(tmp_path / "out", {"a.csv": "x\n"}, extra=swallowing_figures)
    assert info.value.signum == sig
    assert list(tmp_path.iterdir()) == []
    assert write_plan_dir(tmp_path / "out", {"a.csv": "x\n"}) == tmp_path / "out"  # reset


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_swallowed_interrupt_stops_the_rename_of_a_one_file_output(
    tmp_path: Path, sig: signal.Signals, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The one-file writer of ``weldgen export`` / ``view`` records the signal too: the
    previous file stays, and the temporary file is removed."""
    import os

    from weldgen.errors import Interrupted
    from weldgen.io import atomic as plan_output

    target = tmp_path / "out.urdf"
    target.write_text("the previous export")
    real_chmod = os.chmod

    def swallowing_chmod(path: str, mode: int) -> None:
        real_chmod(path, mode)
        try:
            os.kill(os.getpid(), sig)
            time.sleep(1.0)  # the handler runs here
        except KeyboardInterrupt:
            pass  # what a careless library (or a finaliser) does

    monkeypatch.setattr(plan_output.os, "chmod", swallowing_chmod)
    with pytest.raises(Interrupted) as info:
        plan_output.write_text_file(target, "the new export", force=True)
    assert info.value.signum == sig
    assert [p.name for p in tmp_path.iterdir()] == ["out.urdf"]
    assert target.read_text() == "the previous export"
    monkeypatch.undo()
    assert plan_output.write_text_file(target, "the new export", force=True) == target
    assert target.read_text() == "the new export"
    assert (target.stat().st_mode & 0o777) == 0o644
