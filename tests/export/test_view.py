"""`weldgen view DIR -o view.html`: a self-contained page that headless Chromium renders
without errors (its own flags in the DOM) into a screenshot that is not blank.

Without Chromium the browser tests are skipped, unless WELDGEN_REQUIRE_BROWSER=1 (CI),
where a missing browser is a failure.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.support.plans import MOVING_JOINTS
from weldgen.cli import main

WIDTH, HEIGHT = 1280, 800
SCENE = (11, 41, 831, 641)  # the 3D canvas (x0, y0, x1, y1), pixels, in the page layout


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    if os.environ.get("WELDGEN_REQUIRE_BROWSER") == "1":
        pytest.fail(
            "WELDGEN_REQUIRE_BROWSER=1 but no chromium on PATH (Debian: apt-get install chromium)"
        )
    pytest.skip("no chromium on PATH (set WELDGEN_REQUIRE_BROWSER=1 to make this a failure)")


def _run_browser(page: Path, profile: Path, *extra: str, fragment: str = "") -> str:
    args = [
        _chromium(),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={profile}",
        f"--window-size={WIDTH},{HEIGHT}",
        *extra,
        page.resolve().as_uri() + fragment,
    ]
    done = subprocess.run(args, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def _png_rgb(path: Path) -> np.ndarray:
    """The screenshot as 0..255 integers, (H, W, 3) (matplotlib's PNG reader)."""
    from matplotlib import image

    return np.round(image.imread(path)[:, :, :3] * 255).astype(np.int64)


@pytest.fixture(scope="module")
def page(plan_dir, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("view") / "view.html"
    assert main(["view", str(plan_dir), "-o", str(out), "-q"]) == 0
    return out


def test_the_page_is_self_contained(page):
    html = page.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", html, re.I)
    assert "http://" not in html and "https://" not in html
    assert "<canvas" in html and 'id="play"' in html and 'type="range"' in html
    data = json.loads(re.search(r'id="weldgen-data">(.*?)</script>', html, re.S)[1])
    frames = data["frames"]
    assert len(frames["s"]) == data["samples"] == 110  # below MAX_FRAMES: every sample
    assert [p["name"] for p in data["plots"]] == MOVING_JOINTS
    assert len(page.read_bytes()) < 500_000


def test_frames_are_decimated_by_the_stated_rule():
    from weldgen.export.view import MAX_FRAMES, frame_indices

    for n in (1, 2, MAX_FRAMES, MAX_FRAMES + 1, 1001, 5000):
        keep = frame_indices(n, MAX_FRAMES)
        assert keep[0] == 0 and keep[-1] == n - 1 and len(keep) <= MAX_FRAMES
        assert len(set(np.diff(keep[:-1]))) <= 1
        assert keep == sorted(set(keep))
        if n <= MAX_FRAMES:
            assert keep == list(range(n))


def test_chromium_renders_the_scene_without_errors(page, tmp_path):
    dom = _run_browser(page, tmp_path / "profile-dom", "--virtual-time-budget=5000", "--dump-dom")
    body = re.search(r"<body[^>]*>", dom)[0]
    assert 'data-rendered="1"' in body, body
    assert 'data-errors="0"' in body, re.search(r'<pre id="errors">(.*?)</pre>', dom, re.S)[1]
    shot = tmp_path / "shot.png"
    _run_browser(
        page,
        tmp_path / "profile-shot",
        "--virtual-time-budget=5000",
        f"--screenshot={shot}",
        "--hide-scrollbars",
    )
    rgb = _png_rgb(shot)
    assert rgb.shape == (HEIGHT, WIDTH, 3)
    x0, y0, x1, y1 = SCENE
    scene = rgb[y0 + 2 : y1 - 2, x0 + 2 : x1 - 2]
    background = np.array([255, 255, 255])
    drawn = np.abs(scene - background).sum(axis=-1) > 30
    colours = {tuple(c) for c in scene.reshape(-1, 3)[::7]}
    # The arm (orange), the table (blue) and the seam (red) are there, shaded.
    orange = (
        (scene[..., 0] > 180) & (scene[..., 1] > 60) & (scene[..., 1] < 170) & (scene[..., 2] < 80)
    )
    blue = (scene[..., 2] > 110) & (scene[..., 0] < 110) & (scene[..., 1] < 150)
    red = (scene[..., 0] > 150) & (scene[..., 1] < 70) & (scene[..., 2] < 70)
    assert drawn.mean() > 0.03, drawn.mean()
    assert len(colours) > 200, len(colours)
    assert orange.sum() > 500 and blue.sum() > 500 and red.sum() > 30, (
        orange.sum(),
        blue.sum(),
        red.sum(),
    )


def test_view_errors_exit_2(tmp_path, page, plan_dir, capsys):
    assert main(["view", str(tmp_path / "nothing"), "-o", str(tmp_path / "v.html")]) == 2
    assert main(["view", str(plan_dir), "-o", str(page)]) == 2  # exists
    err = capsys.readouterr().err
    assert err.count("weldgen: error: ") == 2 and "Traceback" not in err


def _scene(shot: Path) -> np.ndarray:
    x0, y0, x1, y1 = SCENE
    return _png_rgb(shot)[y0 + 2 : y1 - 2, x0 + 2 : x1 - 2]


def test_the_slider_position_and_play_move_the_scene(page, tmp_path):
    dom = _run_browser(
        page, tmp_path / "p1", "--virtual-time-budget=3000", "--dump-dom", fragment="#s=1500"
    )
    assert 'data-s="1500.000"' in dom and 'data-errors="0"' in dom
    dom = _run_browser(
        page, tmp_path / "p2", "--virtual-time-budget=3000", "--dump-dom", fragment="#play"
    )
    s = float(re.search(r'data-s="([0-9.]+)"', dom)[1])
    assert s > 0 and 'data-errors="0"' in dom
    shots = []
    for k, fragment in enumerate(("#s=0", "#s=1500")):
        shot = tmp_path / f"s{k}.png"
        _run_browser(
            page,
            tmp_path / f"q{k}",
            "--virtual-time-budget=3000",
            f"--screenshot={shot}",
            "--hide-scrollbars",
            fragment=fragment,
        )
        shots.append(_scene(shot))
    changed = (np.abs(shots[0] - shots[1]).sum(axis=-1) > 30).mean()
    assert changed > 0.005, changed
