"""The ``weldgen export`` and ``weldgen view`` subcommands.

- ``weldgen export urdf CELL -o cell.urdf``: the cell as URDF; ``CELL`` is a cell file
  (TOML), a resolved ``cell.json`` or a plan folder (then the seam drawn is the plan's);
  with the cell's bodies (a plan folder's ``bodies.json``, or built from the cell file)
  their collision geometry, the meshes as ``cell.*.stl`` beside the URDF.
- ``weldgen export DIR --format ros2 -o traj.yaml``: the plan as a ROS 2 JointTrajectory.
- ``weldgen export DIR --format rapid [--tolerance MM] -o seam.mod``: an ABB RAPID module.
- ``weldgen view DIR -o view.html``: a self-contained page animating the plan.

Every output is one file written atomically; an existing file needs ``--force``. Notes go
to stderr (none with ``-q``); errors are one line and exit status 2 (weldgen.cli).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ExportError
from ..io.atomic import check_output_file, check_output_folder, write_binary_file, write_text_file

if TYPE_CHECKING:
    from ..cell import Cell
    from ..clearance.shapes import Bodies
    from .cell_geometry import CellGeometry

__all__ = ["register"]

_FORMATS = ("urdf", "ros2", "rapid")
_SUFFIX = {"urdf": ".urdf", "ros2": ".yaml", "rapid": ".mod"}


def _say(args: argparse.Namespace, message: str) -> None:
    if not args.quiet:
        print(f"weldgen: {message}", file=sys.stderr, flush=True)


def _seam_of_cell(cell: Cell) -> np.ndarray | None:
    """Seam points of a loaded cell (part frame, mm) at 129 values of ``lam``, for drawing.

    The expressions were parsed by the cell loader's whitelist parser, in which the seam
    variable is ``Symbol("lam", real=True)`` (``weldgen.cell.SEAM_VARIABLES``); they are
    evaluated by SymPy (no Python ``eval``). Points where the seam is not a finite real
    are left out; None if fewer than two remain.
    """
    import sympy

    from ..cell import SEAM_VARIABLES

    (name,) = SEAM_VARIABLES
    lam = sympy.Symbol(name, real=True)
    exprs = cell.seam.point_exprs
    lo, hi = cell.seam.lam
    points = []
    for value in np.linspace(lo, hi, 129):
        try:
            point = [complex(e.evalf(subs={lam: float(value)})) for e in exprs]
        except (TypeError, ValueError, ZeroDivisionError):
            continue
        if all(abs(v.imag) < 1e-12 and math.isfinite(v.real) for v in point):
            points.append([v.real for v in point])
    return np.array(points) if len(points) > 1 else None


def _urdf_source(source: Path) -> tuple[CellGeometry, np.ndarray | None, Bodies | None]:
    """The cell of ``weldgen export urdf SOURCE``, each file read once, the seam drawn and
    the bodies.

    A plan folder gives its ``cell.json``, its samples' weld points and its bodies
    (``bodies.json``, none for a plan written before the clearance check); a ``cell.json``
    no seam, and the bodies of the folder it is in; a cell file (TOML) its seam sampled by
    :func:`_seam_of_cell` and its bodies built anew. Part frame, mm.
    """
    from ..cell import load_cell
    from ..clearance.bodies import cell_bodies
    from ..io.bodies_file import read_bodies
    from .cell_geometry import from_cell, read_cell_json
    from .plan_data import read_plan

    if source.is_dir():
        plan = read_plan(source)
        return plan.geometry, plan.part_point, read_bodies(source)
    if source.suffix.lower() == ".json":
        return read_cell_json(source), None, read_bodies(source.parent)
    cell = load_cell(source)
    return from_cell(cell), _seam_of_cell(cell), cell_bodies(cell)


def _write_urdf(args: argparse.Namespace, source: Path, output: Path) -> int:
    """The URDF and its mesh files beside it, each written atomically (meshes first)."""
    from .urdf import urdf_files

    check_output_file(output, force=args.force)
    # the URDF's own error where its folder is missing, before its meshes would name theirs
    check_output_folder(output)
    geometry, seam, bodies = _urdf_source(source)
    files = urdf_files(geometry, seam=seam, bodies=bodies, stem=output.stem)
    for name in files.meshes:
        check_output_file(output.parent / name, force=args.force)
    for name, data in files.meshes.items():
        write_binary_file(output.parent / name, data, force=args.force)
    write_text_file(output, files.text, force=args.force)
    if bodies is None:
        what = "no collision geometry: the source has no bodies"
    else:
        n = len(bodies.bodies) + (bodies.part is not None)
        what = f"collision geometry of {n} bodies"
        if files.meshes:
            what += f", meshes {', '.join(files.meshes)} beside it"
    _say(args, f"URDF (metres, radians) written to {output}; {what}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from .plan_data import read_plan

    source = Path(args.source)
    fmt = args.format
    if fmt is None:
        raise ExportError(
            "give the format: weldgen export urdf CELL, or "
            "weldgen export DIR --format ros2|rapid|urdf"
        )
    output = Path(args.output) if args.output else None
    if output is None:
        raise ExportError("give the output file with -o, e.g. -o cell" + _SUFFIX[fmt])
    if fmt != "rapid" and args.tolerance != 0:
        raise ExportError("--tolerance applies to --format rapid only")
    if not math.isfinite(args.tolerance) or args.tolerance < 0:
        raise ExportError(f"--tolerance must be a finite number of mm >= 0, got {args.tolerance}")
    if fmt == "urdf":
        return _write_urdf(args, source, output)
    if not source.is_dir():
        raise ExportError(f"{source}: --format {fmt} needs a plan folder (weldgen plan -o DIR)")
    plan = read_plan(source)
    unreachable = int((~plan.reachable).sum())
    if unreachable and not args.allow_unreachable:
        raise ExportError(
            f"{source}: {unreachable} of {plan.n} samples are out of reach "
            "(planned with --allow-unreachable); the program would miss the "
            "seam there; use --allow-unreachable to export anyway"
        )
    if fmt == "ros2":
        from .ros2 import joint_trajectory, joint_trajectory_yaml

        traj = joint_trajectory(plan)
        text = joint_trajectory_yaml(plan, traj)
        write_text_file(output, text, force=args.force)
        ramps = [r for r in (traj.ramp_in, traj.ramp_out) if not r.within_limits]
        note = "" if not ramps else "; a ramp goes beyond the limits of cell.json (see its header)"
        _say(
            args,
            f"JointTrajectory of {len(traj.time)} points ({traj.n_in} ramp-in, {plan.n} weld, "
            f"{traj.n_out} ramp-out) written to {output}{note}",
        )
        return 0
    from .rapid import rapid_program

    program = rapid_program(plan, tolerance=args.tolerance, module=args.module)
    write_text_file(output, program.text, force=args.force)
    targets = len(program.kept)
    _say(args, f"RAPID module: {targets} targets for {plan.n} samples written to {output}")
    return 0


def _view(args: argparse.Namespace) -> int:
    from ..io.bodies_file import read_bodies
    from .plan_data import read_clearance, read_plan
    from .view import view_html

    folder = Path(args.plan)
    plan = read_plan(folder)
    text = view_html(plan, read_bodies(folder), read_clearance(folder))
    write_text_file(Path(args.output), text, force=args.force)
    _say(args, f"view ({len(text.encode()) // 1024} KiB) written to {args.output}")
    return 0


def _parse_export(args: argparse.Namespace) -> int:
    """``export urdf CELL`` (format as first word) or ``export DIR --format F``."""
    if args.what in _FORMATS and args.source is not None:
        if args.format not in (None, args.what):
            raise ExportError(f"two formats given: {args.what} and --format {args.format}")
        args.format = args.what
    elif args.what in _FORMATS:
        raise ExportError(
            f"give the cell or plan folder to export: weldgen export {args.what} CELL -o FILE"
        )
    elif args.source is None:
        args.source = args.what
    else:
        raise ExportError(f"unknown export format {args.what!r}; formats are {', '.join(_FORMATS)}")
    return _export(args)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``export`` and ``view`` parsers to ``weldgen``'s subcommands."""
    e = subparsers.add_parser(
        "export",
        help="export a cell (URDF) or a plan (ROS 2 trajectory, ABB RAPID)",
        description="weldgen export urdf CELL -o cell.urdf | "
        "weldgen export DIR --format ros2|rapid|urdf -o FILE",
    )
    e.add_argument("what", metavar="urdf|DIR", help="'urdf' then a cell, or a plan folder")
    e.add_argument("source", nargs="?", help="with 'urdf': a cell file, cell.json or plan folder")
    e.add_argument("--format", choices=_FORMATS, help="what to write for a plan folder")
    e.add_argument("-o", "--output", help="output file")
    e.add_argument("--force", action="store_true", help="replace an existing output file")
    e.add_argument(
        "--tolerance",
        type=float,
        default=0.0,
        metavar="MM",
        help="rapid: drop samples the joint-linear moves keep within MM of the "
        "torch path (part frame); 0 keeps every sample",
    )
    e.add_argument("--module", default="WeldgenSeam", help="rapid: the module name")
    e.add_argument(
        "--allow-unreachable",
        action="store_true",
        help="export a plan that has samples out of reach",
    )
    e.add_argument("-q", "--quiet", action="store_true", help="no notes on stderr")
    e.set_defaults(func=_parse_export)
    v = subparsers.add_parser("view", help="an HTML page animating a plan (self-contained)")
    v.add_argument("plan", help="plan folder (weldgen plan -o DIR)")
    v.add_argument("-o", "--output", required=True, help="output HTML file")
    v.add_argument("--force", action="store_true", help="replace an existing output file")
    v.add_argument("-q", "--quiet", action="store_true", help="no notes on stderr")
    v.set_defaults(func=_view)
