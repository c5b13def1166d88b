"""The ``weldgen`` command line.

``weldgen plan [CELL.toml] -o DIR`` plans every axis's motion for a cell (the
built-in skewed-pipe example of Section V when no cell is given) and writes
``trajectory.csv``, ``cell.json``, ``report.json`` and the figures;
``weldgen kernels`` lists the generated kernels, their backend and op counts;
``weldgen models`` lists the built-in arms of ``[robot] model`` (``--json`` for machines);
``weldgen demo`` runs the arm pipeline end to end (FK -> all-branch IK -> FK) on
seeded random poses and prints the closure errors. ``weldgen export`` (URDF, ROS 2,
ABB RAPID) and ``weldgen view`` (:mod:`weldgen.export.cli`) and ``weldgen layout``
(:mod:`weldgen.layout.cli`) live in their own modules. Errors a user can cause exit
with status 2 and a one-line message, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

import numpy as np

from . import __version__
from .errors import Interrupted, WeldgenError

__all__ = ["main"]

# Further subcommands live in their own modules; each has ``register(subparsers)``
# which adds its parser and sets ``func`` (returning the exit status).
_SUBCOMMAND_MODULES: tuple[str, ...] = ("weldgen.export.cli", "weldgen.layout.cli")


def _cmd_kernels(_args: argparse.Namespace) -> int:
    from . import kernels

    lib = kernels.library()
    print(f"weldgen {__version__}: backend {lib.backend}, C cache {kernels.cache_dir()}")
    cats = ("mul", "add", "div", "sqrt", "call")
    print(f"{'kernel':<16}" + "".join(f"{c:>7}" for c in cats))
    for name, spec in sorted(lib.manifest.kernels.items()):
        print(f"{name:<16}" + "".join(f"{spec.ops.get(c, 0):>7}" for c in cats))
    return 0


def _model_rows() -> list[dict[str, object]]:
    """One row per built-in arm: key, maker, title, reach (mm), a1..c4 (mm), source."""
    from .cell import CATALOGUE, loads_cell

    rows: list[dict[str, object]] = []
    for name, model in CATALOGUE.items():
        text = f'[robot]\nmodel = "{name}"\n[part]\nsurface = "r - 100"\n'
        text += '[seam]\nr = "100"\nalpha = "lam/100"\nz = "lam"\nlam = [0, 1]\n'
        robot = loads_cell(text, source=f"<model {name}>").robot
        opw = robot.opw
        rows.append(
            {"name": name, "maker": model.maker, "title": model.title, "reach": robot.reach}
            | dict(zip(("a1", "a2", "b", "c1", "c2", "c3", "c4"), opw.lengths, strict=True))
            | {"source": model.source}
        )
    return rows


def _cmd_models(args: argparse.Namespace) -> int:
    import json

    rows = _model_rows()
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    lengths = ("a1", "a2", "b", "c1", "c2", "c3", "c4")
    head = f"{'model':<20}{'maker':<10}{'title':<34}{'reach':>8}"
    print(head + "".join(f"{k:>8}" for k in lengths))
    for row in rows:
        print(
            f"{row['name']:<20}{row['maker']:<10}{row['title']:<34}{row['reach']:>8.1f}"
            + "".join(f"{float(row[k]) + 0.0:>8.1f}" for k in lengths)  # type: ignore[arg-type]
        )
        print(f"{'':<20}source: {row['source']}")
    print("mm; the parameters of the ortho-parallel spherical-wrist class (docs/opw.md)")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from . import arm, kernels

    rng = np.random.default_rng(args.seed)
    q = rng.uniform(-np.pi, np.pi, (args.poses, 6))
    t0 = time.perf_counter()
    T = arm.fk(q)
    qs, valid = arm.ik(T)
    t1 = time.perf_counter()
    T_back = arm.fk(qs)
    err = np.abs(T_back[..., :3, 3] - T[:, None, :3, 3]).max(axis=-1)
    rot = np.abs(T_back[..., :3, :3] - T[:, None, :3, :3]).max(axis=(-1, -2))
    print(f"backend: {kernels.backend}")
    print(f"{args.poses} random WV15 poses -> {int(valid.sum())} valid IK solutions "
          f"({valid.sum(axis=1).min()}..{valid.sum(axis=1).max()} branches per pose)")  # fmt: skip
    print(f"FK(IK(T)) closure: position {err[valid].max():.2e} mm, rotation {rot[valid].max():.2e}")
    print(f"FK + IK of the batch: {(t1 - t0) * 1e3:.2f} ms")
    return 0


def _builtin_example() -> Path:
    from importlib import resources

    return Path(str(resources.files("weldgen.examples") / "skewed_pipe.toml"))


def _cmd_plan(args: argparse.Namespace) -> int:
    from .io.plan_command import plan_cell_to_dir

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"weldgen: {msg}", file=sys.stderr, flush=True)

    cell_path = Path(args.cell) if args.cell else _builtin_example()
    if not args.cell:
        say(f"no cell given: planning the built-in example {cell_path.name}")
    summary = plan_cell_to_dir(
        cell_path,
        args.output,
        force=args.force,
        allow_unreachable=args.allow_unreachable,
        allow_outside_limits=args.allow_outside_limits,
        allow_collisions=args.allow_collisions,
        figures=not args.no_figures,
        strict=args.strict,
        progress=say,
    )
    print(summary)
    return 0


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="weldgen", description=__doc__.split("\n\n")[0])
    ap.add_argument("--version", action="version", version=f"weldgen {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plan", help="plan every axis's motion for a cell")
    p.add_argument("cell", nargs="?", help="cell file (TOML); default: the skewed-pipe example")
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--force", action="store_true", help="replace a non-empty output folder")
    p.add_argument(
        "--allow-unreachable", action="store_true",
        help="plan even where weld points are out of reach (counted in report.json)",
    )  # fmt: skip
    p.add_argument(
        "--allow-outside-limits", action="store_true",
        help="plan even where a joint fits its position limits at no whole turn (report.json)",
    )  # fmt: skip
    p.add_argument(
        "--allow-collisions", action="store_true",
        help="plan even where bodies come closer than [constraints] clearance (report.json, "
        "clearance.csv)",
    )  # fmt: skip
    p.add_argument("--no-figures", action="store_true", help="do not write the PNG figures")
    p.add_argument(
        "--strict", action="store_true",
        help="refuse likely mistakes (units, scale, aliasing weave; docs/errors.md) as errors",
    )  # fmt: skip
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    p.set_defaults(func=_cmd_plan)
    k = sub.add_parser("kernels", help="list the generated kernels and their op counts")
    k.set_defaults(func=_cmd_kernels)
    m = sub.add_parser("models", help="list the built-in arms of [robot] model")
    m.add_argument("--json", action="store_true", help="machine-readable output (a JSON list)")
    m.set_defaults(func=_cmd_models)
    d = sub.add_parser("demo", help="IK round trip of the arm kernels on random poses")
    d.add_argument("--poses", type=int, default=10000)
    d.add_argument("--seed", type=int, default=0)
    d.set_defaults(func=_cmd_demo)
    for name in _SUBCOMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return ap


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """Print a warning as one line ``weldgen: warning: ...`` (no source location)."""
    text = " ".join(str(message).split()).removeprefix("weldgen: ")
    print(f"weldgen: warning: {text}", file=file or sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    0 success; 2 a user-caused error (one line ``weldgen: error: ...`` on stderr;
    warnings, e.g. the fallback to the NumPy kernels, as ``weldgen: warning: ...``);
    130 after SIGINT (Ctrl-C), 143 after SIGTERM, with the line ``weldgen: interrupted
    (SIGINT)``: output is written atomically, so an interrupted run leaves none.
    """
    from .io.atomic import interrupts_as_errors

    args = _parser().parse_args(argv)
    try:
        with interrupts_as_errors(), warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return int(args.func(args))
    except WeldgenError as exc:
        print(f"weldgen: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt as exc:
        signum = exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)
        print(f"weldgen: interrupted ({signal.Signals(signum).name})", file=sys.stderr)
        return 128 + signum


if __name__ == "__main__":
    raise SystemExit(main())
