"""Per-cell seam kernels (weldgen.kernels.cell_kernels): derivation, the disk cache,
three-way checks."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from tests.support.cells import SPIRAL, make_cell, per_cell_cache
from weldgen.kernels import cell_kernels as sk
from weldgen.kernels import library

#: The repository root: the subprocesses import ``tests.support`` from it.
ROOT = str(Path(__file__).resolve().parents[2])
LAM = sp.Symbol("lam", real=True)
BUMPY = {
    "surface": "r - 100 - 10*sin(3*alpha) - z**2/2000",
    "r": "100 + 10*sin(3*lam/100) + (50*sin(lam/50))**2/2000",
    "alpha": "lam/100",
    "z": "50*sin(lam/50)",
    "lam": "[0, 900]",
}


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    """An empty cache, no library loaded in memory, and a count of derivations."""
    library("c"), library("numpy")  # built-in kernels: from the user's cache
    monkeypatch.setenv("WELDGEN_CACHE_DIR", str(tmp_path))
    sk.clear_loaded()
    calls = []
    derive = sk._derive_files

    def counting(*args):
        calls.append(args)
        return derive(*args)

    monkeypatch.setattr(sk, "_derive_files", counting)
    yield tmp_path, calls
    sk.clear_loaded()


def test_second_run_uses_the_cache(fresh_cache, capsys):
    root, calls = fresh_cache
    cell = make_cell()
    lib = sk.seam_library(cell, backend="numpy")
    assert len(calls) == 1
    assert "deriving the seam kernels" in capsys.readouterr().err
    key = sk.cell_key(cell.part.surface, cell.seam.r, cell.seam.alpha, cell.seam.z)
    entry = root / "cells" / key
    assert entry.is_dir()
    assert {"kernels.json", "wg_seam.c", "wg_seam.py", "checksums.json"} <= {
        p.name for p in entry.iterdir()
    }
    assert not [p for p in (root / "cells").iterdir() if p.name.startswith(".tmp")]
    sk.clear_loaded()  # a new process, as far as the cache is concerned
    lib2 = sk.seam_library(make_cell(), backend="numpy")
    assert len(calls) == 1
    assert capsys.readouterr().err == ""
    lam = np.linspace(0, 2000, 7)
    assert np.array_equal(lib.seam_frame(lam)[1], lib2.seam_frame(lam)[1])


@pytest.mark.parametrize("damage", ["truncate", "edit", "delete", "checksums"])
def test_corrupted_entry_is_rebuilt(fresh_cache, damage):
    root, calls = fresh_cache
    sk.seam_library(make_cell(), backend="numpy")
    (entry,) = (root / "cells").iterdir()
    target = entry / ("checksums.json" if damage == "checksums" else "wg_seam.py")
    if damage == "truncate":
        target.write_bytes(target.read_bytes()[:200])
    elif damage == "edit":
        target.write_text(target.read_text().replace("numpy.sqrt", "numpy.cbrt"))
    else:
        target.unlink()
    sk.clear_loaded()
    lib = sk.seam_library(make_cell(), backend="numpy")
    assert len(calls) == 2
    assert sk._entry_ok(entry)
    (P,) = lib.seam_frame(np.array([1000.0]))[1:2]
    assert np.allclose(P, [[-100.0, 0.0, 1000.0]], atol=1e-12)


_C_RUN = (
    "import numpy as np\nfrom tests.support.cells import make_cell\n"
    "from weldgen.kernels import cell_kernels as sk\n"
    "lib = sk.seam_library(make_cell(), backend='c')\n"
    "print(lib.backend, repr(float(lib.seam_frame(np.array([3.0]))[1][0, 0])))\n"
)


def _c_run() -> subprocess.CompletedProcess:
    # Never load a cell's C extension in this process: the test overwrites the file.
    return subprocess.run(
        [sys.executable, "-c", _C_RUN], capture_output=True, text=True, check=True,
        env={**os.environ, "PYTHONPATH": ROOT},
    )  # fmt: skip


@pytest.mark.parametrize("damage", ["garbage", "half"])
def test_c_extension_is_cached_in_the_entry_and_rebuilt_when_broken(fresh_cache, damage):
    root, _calls = fresh_cache
    first = _c_run()
    assert "deriving the seam kernels" in first.stderr
    backend, value = first.stdout.split()
    assert backend == "c"
    (entry,) = (root / "cells").iterdir()
    (ext,) = entry.glob("_weldgen_kernels_*")
    data = ext.read_bytes()
    ext.write_bytes(b"\x7fELF truncated" if damage == "garbage" else data[: len(data) // 2])
    again = _c_run()
    assert "deriving" not in again.stderr  # the sources were fine: only the build is redone
    assert again.stdout.split() == ["c", value]
    assert ext.stat().st_size == len(data)
    r = 997.0**2 / 100**2 + 100  # eq. 52 at lam = 3
    assert float(value) == pytest.approx(r * np.cos(2 * np.pi / 2000 * 3), rel=1e-14)


def test_key_is_independent_of_the_hash_seed_and_of_spacing():
    code = (
        "from tests.support.cells import make_cell\n"
        "from weldgen.kernels.cell_kernels import cell_key\n"
        "c = make_cell()\nprint(cell_key(c.part.surface, c.seam.r, c.seam.alpha, c.seam.z))"
    )
    keys = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": ROOT},
        ).stdout.strip()
        for seed in ("1", "2")
    }
    assert len(keys) == 1
    spaced = make_cell({**SPIRAL, "surface": "r-(z-1000)**2/100**2-100"})
    c = make_cell()
    assert sk.cell_key(spaced.part.surface, spaced.seam.r, spaced.seam.alpha, spaced.seam.z) == (
        sk.cell_key(c.part.surface, c.seam.r, c.seam.alpha, c.seam.z)
    )
    other = make_cell({**SPIRAL, "z": "lam + 0"}, extra="")
    assert other.seam.z == c.seam.z  # same expression after parsing: same key
    changed = make_cell({**SPIRAL, "alpha": "2*pi/2001*lam"})
    assert sk.cell_key(c.part.surface, c.seam.r, changed.seam.alpha, c.seam.z) != (
        sk.cell_key(c.part.surface, c.seam.r, c.seam.alpha, c.seam.z)
    )


@pytest.fixture(scope="module")
def bumpy_libs():
    with per_cell_cache():
        cell = make_cell(BUMPY)
        yield cell, {be: sk.seam_library(cell, backend=be) for be in ("c", "numpy")}


def test_three_way_c_numpy_sympy(bumpy_libs):
    """Both backends and the SymPy forms (lambdify of weldgen_derive.derivations.seam) agree."""
    from weldgen_derive.derivations import seam

    cell, libs = bumpy_libs
    forms = seam.derive_seam(cell.part.surface, cell.seam.r, cell.seam.alpha, cell.seam.z)
    lam = np.random.default_rng(3).uniform(0, 900, 1000)
    ref = sp.lambdify(
        LAM, [*forms.P, *forms.R_part_sur, forms.speed, forms.grad_norm2, forms.tangent_norm2],
        modules="numpy",
    )(lam)  # fmt: skip
    ref = np.stack([np.broadcast_to(v, lam.shape) for v in ref], -1)
    out = {}
    for be, lib in libs.items():
        _cyl, P, R, speed, surf, g2, t2 = lib.seam_frame(lam)
        got = np.concatenate([P, R.reshape(-1, 9), speed[:, None], g2[:, None], t2[:, None]], -1)
        scale = np.maximum(np.abs(ref), 1.0)
        assert (np.abs(got - ref) / scale).max() <= 1e-13, be
        assert np.abs(surf).max() == 0.0  # the seam lies on the surface identically
        (speed_only,) = lib.seam_speed(lam)
        assert np.abs(speed_only - speed).max() <= 1e-14 * speed.max()
        out[be] = got
    assert np.abs(out["c"] - out["numpy"]).max() <= 1e-12
    # surface_F: F vanishes on the seam, its gradient is parallel to a_sur
    for lib in libs.values():
        cyl, P, R, *_ = lib.seam_frame(lam)
        F, gradF = lib.surface_F(P, cyl[:, 1])
        assert np.abs(F).max() <= 1e-12
        g = gradF / np.linalg.norm(gradF, axis=-1, keepdims=True)
        assert np.abs(g - R[..., 2]).max() <= 1e-13


def test_emitted_c_uses_no_math_macros(bumpy_libs):
    _cell, libs = bumpy_libs
    c_text = (libs["c"].manifest.root / "wg_seam.c").read_text()
    assert "M_PI" not in c_text and "M_E" not in c_text
    manifest = json.loads((libs["c"].manifest.root / "kernels.json").read_text())
    names = [k["name"] for g in manifest["groups"] for k in g["kernels"]]
    assert names == ["seam_speed", "seam_frame", "surface_F", "surface_solid"]


def test_literal_constants():
    from weldgen_derive.groups.cell import literal_constants

    x = sp.Symbol("x", real=True)
    e = literal_constants(sp.pi * x / 2 + sp.log(2) + sp.sqrt(2) / 2 * sp.sin(sp.E * x))
    assert not e.atoms(sp.NumberSymbol)
    assert all(n.is_Rational for n in e.atoms(sp.Number))
    f = sp.lambdify(x, e)
    assert f(0.3) == pytest.approx(np.pi * 0.3 / 2 + np.log(2) + np.sin(np.e * 0.3) / np.sqrt(2),
                                   rel=1e-15)  # fmt: skip


# ------------------------------------------------------------ Cartesian forms


def test_the_seam_form_is_part_of_the_key():
    """x, y, z and r, alpha, z with the same three expressions are different seams."""
    surface = sp.Symbol("z", real=True)
    same = (sp.Integer(100), LAM / 100, LAM)
    cyl = sk.cell_key(surface, *same)
    assert sk.cell_key(surface, *same, seam_coords="cylindrical") == cyl
    assert sk.cell_key(surface, *same, seam_coords="cartesian") != cyl


@pytest.fixture(scope="module")
def axis_libs():
    """A Cartesian seam through the axis x = y = 0 on a Cartesian surface."""
    seam = {"surface": "x + z", "x": "lam", "y": "lam/2", "z": "-lam", "lam": "[-100, 100]"}
    with per_cell_cache():
        cell = make_cell(seam)
        yield cell, {be: sk.seam_library(cell, backend=be) for be in ("c", "numpy")}


def test_cartesian_seam_kernels_through_the_axis(axis_libs):
    cell, libs = axis_libs
    assert (cell.part.coords, cell.seam.coords) == ("cartesian", "cartesian")
    lam = np.linspace(-100.0, 100.0, 201)  # lam = 0 is on the axis
    p = np.stack([lam, lam / 2, -lam], -1)
    a = np.array([1.0, 0.0, 1.0]) / np.sqrt(2)
    o = np.array([1.0, 0.5, -1.0]) / 1.5
    for be, lib in libs.items():
        cyl, P, R, speed, surf, g2, t2 = lib.seam_frame(lam)
        assert np.isfinite(cyl).all() and np.abs(cyl[:, 0] - np.hypot(lam, lam / 2)).max() < 1e-12
        assert np.abs(P - p).max() == 0.0, be
        assert np.abs(R[..., 2] - a).max() <= 1e-15 and np.abs(R[..., 1] - o).max() <= 1e-15
        assert np.abs(R[..., 0] - np.cross(o, a)).max() <= 1e-15
        assert np.abs(speed - 1.5).max() <= 1e-15 and np.abs(surf).max() == 0.0
        assert np.abs(g2 - 2.0).max() <= 1e-15 and np.abs(t2 - 2.25).max() <= 1e-14
        F, gradF = lib.surface_F(p + 3.0, np.full(lam.shape, 123.0))  # alpha_ref unused
        assert np.abs(F - 6.0).max() <= 1e-12 and np.abs(gradF - [1.0, 0.0, 1.0]).max() == 0.0
    source = json.loads((libs["c"].manifest.root / "source.json").read_text())
    assert source["seam"] == {"x": "lam", "y": "lam/2", "z": "-lam"}


@pytest.mark.skipif(not shutil.which("cc"), reason="no C compiler")
def test_emitted_c_of_every_form_compiles_without_warnings(tmp_path):
    """-Wall -Wextra -Werror: no unused parameter (alpha_ref of a Cartesian surface, lam
    of a straight seam) and no other warning."""
    from weldgen_derive import emit_group, seam_group

    for k, (surface, seam, form) in enumerate(
        [("x + z", ("0", "lam", "0"), "cartesian"),
         ("r - 100", ("100", "lam", "lam"), "cylindrical"),
         ("r - 100", ("100*cos(lam)", "100*sin(lam)", "0"), "cartesian"),
         ("z", ("300", "lam", "0"), "cylindrical")]
    ):  # fmt: skip
        folder = tmp_path / str(k)
        folder.mkdir()
        for name, text in emit_group(seam_group(surface, *seam, seam_coords=form)).files.items():
            (folder / name).write_text(text)
        run = subprocess.run(
            ["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-c", "wg_seam.c", "-o", "x.o"],
            cwd=folder, capture_output=True, text=True,
        )  # fmt: skip
        assert run.returncode == 0, (surface, form, run.stderr)
