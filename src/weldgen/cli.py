"""The ``weldgen`` command line.

``weldgen kernels`` lists the generated kernels, their backend and op counts;
``weldgen demo`` runs the arm pipeline end to end (FK -> all-branch IK -> FK) on
seeded random poses and prints the closure errors. Errors a user can cause exit
with status 2 and a one-line message, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

import numpy as np

from . import __version__
from .errors import WeldgenError

__all__ = ["main"]


def _cmd_kernels(_args: argparse.Namespace) -> int:
    from . import kernels

    lib = kernels.library()
    print(f"weldgen {__version__}: backend {lib.backend}, C cache {kernels.cache_dir()}")
    cats = ("mul", "add", "div", "sqrt", "call")
    print(f"{'kernel':<16}" + "".join(f"{c:>7}" for c in cats))
    for name, spec in sorted(lib.manifest.kernels.items()):
        print(f"{name:<16}" + "".join(f"{spec.ops.get(c, 0):>7}" for c in cats))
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


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="weldgen", description=__doc__.split("\n\n")[0])
    ap.add_argument("--version", action="version", version=f"weldgen {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    k = sub.add_parser("kernels", help="list the generated kernels and their op counts")
    k.set_defaults(func=_cmd_kernels)
    d = sub.add_parser("demo", help="IK round trip of the arm kernels on random poses")
    d.add_argument("--poses", type=int, default=10000)
    d.add_argument("--seed", type=int, default=0)
    d.set_defaults(func=_cmd_demo)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return int(args.func(args))
    except WeldgenError as exc:
        print(f"weldgen: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("weldgen: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
