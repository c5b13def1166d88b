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

from tests.support.plans import MOVING_JOINTS, before_clearance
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


@pytest.fixture(scope="module")
def old_page(plan_dir, tmp_path_factory) -> Path:
    """The page of the plan as written before the clearance check: no bodies drawn over
    the arm (test_chromium_draws_the_bodies_and_marks_the_too_close_stretch draws them)."""
    d = tmp_path_factory.mktemp("view_old")
    out = d / "view.html"
    assert main(["view", str(before_clearance(plan_dir, d / "plan")), "-o", str(out), "-q"]) == 0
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


def test_chromium_renders_the_scene_without_errors(page, old_page, tmp_path):
    # The plan's own page, with its bodies, renders without errors ...
    dom = _run_browser(page, tmp_path / "profile-new", "--virtual-time-budget=5000", "--dump-dom")
    body = re.search(r"<body[^>]*>", dom)[0]
    assert 'data-rendered="1"' in body and 'data-bodies="0"' not in body, body
    assert 'data-errors="0"' in body, re.search(r'<pre id="errors">(.*?)</pre>', dom, re.S)[1]
    # ... and without them (the translucent bodies tint the arm) shows arm, table and seam.
    page = old_page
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


# ---- the bodies, the part surface and the clearance (issue 18) -------------------------


def _with_clearance(plan_dir: Path, folder: Path) -> dict:
    """A copy of the plan with hand-made bodies (bodies.json, part.stl), a ``clearance``
    column and a ``clearance`` section in report.json with one stretch too close, as
    ``weldgen plan`` writes them; returns that section."""
    import shutil

    from tests.support.bodies import hand_bodies, skewed_pipe_mesh
    from weldgen.export.cell_geometry import read_cell_json
    from weldgen.io.bodies_file import write_bodies

    shutil.copytree(plan_dir, folder)
    write_bodies(folder, hand_bodies(read_cell_json(folder / "cell.json"), skewed_pipe_mesh(8)))
    lines = (folder / "trajectory.csv").read_text().splitlines()
    s = np.array([float(line.split(",")[2]) for line in lines[1:]])
    clearance = 30 + 25 * np.cos(s / 300)  # below the margin of 10 mm around s = 940
    rows = [f"{v!r},{c!r},torch|part" for v, c in zip(s.tolist(), clearance.tolist(), strict=True)]
    (folder / "clearance.csv").write_text("\n".join(["s,clearance,pair", *rows]) + "\n")
    bad = np.flatnonzero(clearance < 10)
    first, last = int(bad[0]), int(bad[-1])
    k = int(np.argmin(clearance))
    pair, worst = ["torch", "part"], clearance[k]
    section = {
        "margin": 10.0,
        "minimum": {"distance": worst, "pair": pair, "sample": k, "s": s[k]},
        "pairs": [{"pair": pair, "min_distance": worst, "sample": k, "s": s[k]}],
        "too_close": [
            {"pair": pair, "first": first, "last": last, "s": [s[first], s[last]],
             "min_distance": worst, "sample": k}
        ],
        "moved_track": [],
    }  # fmt: skip
    report = json.loads((folder / "report.json").read_text())
    report["clearance"] = json.loads(json.dumps(section, default=float))
    (folder / "report.json").write_text(json.dumps(report, indent=1))
    return report["clearance"]


@pytest.fixture(scope="module")
def clearance_page(plan_dir, tmp_path_factory) -> tuple[Path, dict]:
    d = tmp_path_factory.mktemp("view_clearance")
    section = _with_clearance(plan_dir, d / "plan")
    out = d / "view.html"
    assert main(["view", str(d / "plan"), "-o", str(out), "-q"]) == 0
    return out, section


def _data(page: Path) -> dict:
    html = page.read_text(encoding="utf-8")
    return json.loads(re.search(r'id="weldgen-data">(.*?)</script>', html, re.S)[1])


def test_the_bodies_the_part_mesh_and_the_clearance_are_embedded(clearance_page, plan_dir):
    from weldgen.export.view import MAX_PART_FACES, MESH_STEP

    page, section = clearance_page
    html = page.read_text(encoding="utf-8")
    assert "http://" not in html and "https://" not in html
    data = _data(page)
    bodies = data["bodies"]
    names = [b["name"] for b in bodies["bodies"]]
    assert names[:2] == ["arm_base", "arm_link1"] and "torch" in names and "table_top" in names
    assert {b["frame"] for b in bodies["bodies"]} >= {"track", "arm3", "arm6", "world", "table0"}
    shapes = {s["type"] for b in bodies["bodies"] for s in b["shapes"]}
    assert shapes == {"capsule", "box", "cylinder", "mesh"}
    part = bodies["part"]
    assert bodies["mesh_step"] == MESH_STEP and all(isinstance(v, int) for v in part["v"])
    n_faces = len(part["f"]) // 3
    assert 1000 < n_faces <= MAX_PART_FACES and max(part["f"]) == len(part["v"]) // 3 - 1
    # Part frame, mm: the pipe's radius (100 at z = 1000, 200 at the ends) and its ends
    # (z = 0 and 2000, to the 8 mm grid of the test's mesher) bound it.
    v = np.array(part["v"]).reshape(-1, 3) * MESH_STEP
    assert np.hypot(v[:, 0], v[:, 1]).max() <= 201
    assert -8 <= v[:, 2].min() < 10 and 1990 < v[:, 2].max() <= 2008
    assert len(data["frames"]["clearance"]) == len(data["frames"]["s"]) == data["samples"]
    (run,) = data["clearance"]["too_close"]
    want = section["too_close"][0]
    assert run["pair"] == ["torch", "part"] and run["s"] == pytest.approx(want["s"], abs=1e-6)
    assert data["clearance"]["margin"] == 10.0
    assert len(page.read_bytes()) < 500_000
    # A plan folder without bodies or clearance (before issue 18) gives neither.
    old = _data_of(before_clearance(plan_dir, page.parent / "old"), page.parent / "old.html")
    assert old["bodies"] is None and old["clearance"] is None
    assert old["frames"]["clearance"] is None


def _data_of(plan: Path, out: Path) -> dict:
    assert main(["view", str(plan), "-o", str(out), "-q"]) == 0
    return _data(out)


def test_chromium_draws_the_bodies_and_marks_the_too_close_stretch(clearance_page, tmp_path):
    page, section = clearance_page
    s0, s1 = section["too_close"][0]["s"]
    inside, outside = (s0 + s1) / 2, 100.0
    assert not s0 <= outside <= s1
    counts = {}
    for name, s in (("inside", inside), ("outside", outside)):
        dom = _run_browser(
            page, tmp_path / f"d{name}", "--virtual-time-budget=5000", "--dump-dom",
            fragment=f"#s={s}",
        )  # fmt: skip
        body = re.search(r"<body[^>]*>", dom)[0]
        assert 'data-errors="0"' in body, re.search(r'<pre id="errors">(.*?)</pre>', dom, re.S)[1]
        assert 'data-rendered="1"' in body and 'data-bodies="14"' in body
        close = re.search(r'data-too-close="([^"]*)"', body)[1]
        assert close == ("torch-part" if name == "inside" else ""), close
        shot = tmp_path / f"{name}.png"
        _run_browser(
            page, tmp_path / f"p{name}", "--virtual-time-budget=5000",
            f"--screenshot={shot}", "--hide-scrollbars", fragment=f"#s={s}",
        )  # fmt: skip
        scene = _scene(shot)
        magenta = (scene[..., 0] > 150) & (scene[..., 1] < 120) & (scene[..., 2] > 90)
        grey = (np.abs(scene - scene.mean(axis=-1, keepdims=True)).max(axis=-1) < 12) & (
            scene.mean(axis=-1) < 235
        )
        counts[name] = (int(magenta.sum()), int(grey.sum()))
    print("magenta, grey pixels", counts)
    # Inside the stretch the part and the torch turn magenta; outside only the marked
    # stretch of the torch path is; the part mesh is drawn (grey) either way.
    assert counts["inside"][0] > 3000 and counts["inside"][0] > 5 * counts["outside"][0], counts
    assert counts["outside"][1] > 3000, counts


def test_decimate_mesh_keeps_the_surface():
    from tests.support.bodies import skewed_pipe_mesh
    from weldgen.export.view import decimate_mesh

    mesh = skewed_pipe_mesh(8)
    small = decimate_mesh(mesh, 2000)
    assert len(mesh.faces) > 20_000 and 1000 < len(small.faces) <= 2000
    assert decimate_mesh(small, 2000) is small

    def area(m) -> float:
        t = m.vertices[m.faces]
        return float(np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())

    assert area(small) == pytest.approx(area(mesh), rel=0.05)
    # Every vertex kept lies near the surface r = 100 + (z - 1000)^2 / 100^2 or the end caps.
    v = small.vertices
    r, z = np.hypot(v[:, 0], v[:, 1]), v[:, 2]
    off = np.minimum(np.abs(r - 100 - (z - 1000) ** 2 / 1e4), np.minimum(abs(z), abs(z - 2000)))
    assert off.max() < 25, off.max()


def test_a_malformed_clearance_section_is_an_error(clearance_page, tmp_path, capsys):
    import shutil

    page, _section = clearance_page
    folder = tmp_path / "plan"
    shutil.copytree(page.parent / "plan", folder)
    report = json.loads((folder / "report.json").read_text())
    del report["clearance"]["too_close"][0]["first"]
    (folder / "report.json").write_text(json.dumps(report))
    assert main(["view", str(folder), "-o", str(tmp_path / "v.html")]) == 2
    err = capsys.readouterr().err
    assert "clearance.too_close[0]" in err and "'first'" in err and "Traceback" not in err
