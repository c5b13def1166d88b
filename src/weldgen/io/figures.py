"""Plots of a plan, after the paper's Figures 7-11 (matplotlib, no display needed).

* ``fig07_trajectory.png``: the weld trajectory in world XY and YZ (Fig. 7);
* ``fig08_table.png``: ``psi`` and the table joints against ``s`` (Fig. 8);
* ``fig09_track.png``: the track and joint 1 against ``s``, case stretches shaded (Fig. 9);
* ``fig10_11_wrist.png``: joints 4-6 against ``s`` with and without the wrist
  constraint (Figs. 10-11);
* ``fig12_limits.png`` (with the cell's limits): every moving axis's position within its
  range, and its speed and acceleration as fractions of its limits, against ``s`` (the
  ``v_*``/``a_*`` columns of trajectory.csv; not a figure of the paper);
* ``fig13_clearance.png`` (with the clearance check): the distance of the closest pairs of
  bodies along the seam against ``[constraints] clearance``.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from ..cell import Cell
from ..geometry.masks import runs
from ..planning.coordinator import Plan
from ..planning.motion import cell_axes, derivatives
from ..planning.track import CASES
from .plan_files import axis_positions

__all__ = ["write_figures"]

_COLOURS = {
    "ta": "#d8ecd8", "tb": "#f6e3c6", "t1": "#d9e2f3", "q5": "#f3d9e9", "limit": "#e6e6e6",
    "smooth": "#e0d4f0",
}  # fmt: skip


def _shade_cases(ax, p: Plan) -> None:
    s = p.weld.s
    case = np.asarray(p.track.case)
    idx = np.flatnonzero(np.diff(case)) + 1
    bounds = np.concatenate([[0], idx, [len(case)]])
    seen = set()
    for a, b in itertools.pairwise(bounds):
        name = CASES[case[a]]
        ax.axvspan(s[a] / 1000, s[b - 1] / 1000, color=_COLOURS[name], lw=0,
                   label=None if name in seen else f"case {name}")  # fmt: skip
        seen.add(name)


def _joint_axis(ax, *series: np.ndarray) -> None:
    """Hold a joint plot's y range to at least 1 deg around its values: a joint that does
    not move (joint 1 where the track keeps d_tb) would show its rounding at 1e-15 deg."""
    values = np.concatenate([np.ravel(v) for v in series])
    lo, hi = float(values.min()), float(values.max())
    if hi - lo < 1e-6:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - 0.5, mid + 0.5)


_RATIO_FLOOR = 1e-4
"""The limits figure's log scale starts here: a fraction of a limit below it is drawn on it."""


def _limits_figure(p: Plan, cell: Cell, out: Path) -> str:
    """``fig12_limits.png``: position in range, ``|v|/v_max`` and ``|a|/a_max`` per axis."""
    import matplotlib.pyplot as plt

    s = p.weld.s / 1000
    columns = axis_positions(p)
    axes = [axis for axis in cell_axes(cell) if not axis.fixed]
    x = np.column_stack([columns[axis.column] for axis in axes])
    v, a = derivatives(x, p.t)
    fig, (top, mid, low) = plt.subplots(3, 1, figsize=(8, 8.4), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for m, axis in enumerate(axes):
        style = {"color": colours[m % len(colours)], "lw": 1.0,
                 "ls": "-" if m < len(colours) else "--", "label": axis.name}  # fmt: skip
        half = (axis.upper - axis.lower) / 2
        top.plot(s, (x[:, m] - (axis.lower + half)) / half, **style)
        mid.plot(s, np.maximum(np.abs(v[:, m]) / axis.speed, _RATIO_FLOOR), **style)
        low.plot(s, np.maximum(np.abs(a[:, m]) / axis.accel, _RATIO_FLOOR), **style)
    for ax in (top, mid, low):
        ax.axhline(1.0, color="r", lw=1.2, ls=":")
    top.axhline(-1.0, color="r", lw=1.2, ls=":")
    top.set(ylabel="position in range\n(-1 lower, +1 upper limit)",
            title="every axis against its limits (red: the limit)")  # fmt: skip
    mid.set(ylabel="|speed| / speed limit", yscale="log")
    low.set(ylabel="|accel| / accel limit", yscale="log", xlabel="s (m)")
    top.legend(fontsize=7, ncol=5, loc="best")
    return _save(fig, out, "fig12_limits.png")


def write_figures(
    p: Plan, out: Path, *, unconstrained: Plan | None = None, cell: Cell | None = None
) -> list[str]:
    """Write the figures into ``out``; returns the file names. ``fig12_limits.png`` needs
    the ``cell`` (its limits)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = p.weld.s / 1000  # m, as the paper's axes
    w = p.weld.world_point
    names = []

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    a.plot(w[:, 0], w[:, 1])
    a.plot(w[0, 0], w[0, 1], "go", label="start")
    a.plot(w[-1, 0], w[-1, 1], "rs", label="end")
    a.set(xlabel="world x (mm)", ylabel="world y (mm)", title="weld trajectory, XY", aspect="equal")
    a.legend()
    b.plot(w[:, 1], w[:, 2])
    b.set(xlabel="world y (mm)", ylabel="world z (mm)", title="weld trajectory, YZ")
    names.append(_save(fig, out, "fig07_trajectory.png"))

    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.plot(s, np.degrees(np.unwrap(p.weld.psi)), label="psi")
    for k in range(p.weld.table_q.shape[1]):
        ax.plot(s, np.degrees(p.weld.table_q[:, k]), label=f"table q{k + 1} (wrapped)")
    ax.set(xlabel="s (m)", ylabel="deg", title="torch direction psi and table joints")
    ax.legend()
    names.append(_save(fig, out, "fig08_table.png"))

    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    _shade_cases(a, p)
    a.plot(s, p.track_d, "k")
    a.set(ylabel="track d (mm)", title="track and joint 1")
    a.legend(loc="best", fontsize=8)
    _shade_cases(b, p)
    b.plot(s, np.degrees(p.q[:, 0]), "k")
    _joint_axis(b, np.degrees(p.q[:, 0]))
    b.set(xlabel="s (m)", ylabel="q1 (deg)")
    names.append(_save(fig, out, "fig09_track.png"))

    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for k, ax in zip((3, 4, 5), axes, strict=True):
        if unconstrained is not None:
            ax.plot(s, np.degrees(unconstrained.q[:, k]), "r--", label="without wrist constraint")
        ax.plot(s, np.degrees(p.q[:, k]), "k", label="as planned")
        shown = [np.degrees(p.q[:, k])]
        if unconstrained is not None:
            shown.append(np.degrees(unconstrained.q[:, k]))
        _joint_axis(ax, *shown)
        ax.set(ylabel=f"q{k + 1} (deg)")
    axes[0].legend(fontsize=8)
    axes[0].set_title("wrist joints")
    axes[-1].set(xlabel="s (m)")
    names.append(_save(fig, out, "fig10_11_wrist.png"))
    if cell is not None:
        names.append(_limits_figure(p, cell, out))
    if p.clearance is not None:
        names.append(_clearance_figure(p, out))
    return names


_SHOWN_PAIRS = 6  # the closest pairs drawn in fig13_clearance.png


def _clearance_figure(p: Plan, out: Path) -> str:
    """``fig13_clearance.png``: the distance along the seam of the closest pairs (each
    within the check's band), the margin, and the stretches too close shaded."""
    import matplotlib.pyplot as plt

    c = p.clearance
    assert c is not None
    s = p.weld.s / 1000
    fig, ax = plt.subplots(figsize=(8, 4.2))
    order = np.argsort(np.asarray(c.pair_min, dtype=float))[:_SHOWN_PAIRS]
    top = float(c.margin)
    for j in order.tolist():
        d = np.asarray(c.distance[:, j], dtype=float)
        near = d < c.band
        if not near.any():
            continue
        top = max(top, float(d[near].max()))
        ax.plot(s, np.where(near, d, np.nan), label=" / ".join(c.pairs[j]), lw=1)
    ax.axhline(c.margin, color="r", ls="--", lw=1, label=f"clearance {c.margin:g} mm")
    ax.axhline(0.0, color="k", lw=0.6)
    for a, b in runs(c.too_close):
        ax.axvspan(s[a], s[b - 1], color="r", alpha=0.15, lw=0)
    ax.set(
        xlabel="s (m)", ylabel="distance (mm)", ylim=(min(float(c.minimum.min()), 0.0) - 2,
        top * 1.1 + 2), title=f"clearance of the {len(order)} closest pairs (within "
        f"{c.band:g} mm)",
    )  # fmt: skip
    ax.legend(fontsize=7, loc="best")
    return _save(fig, out, "fig13_clearance.png")


def _save(fig, out: Path, name: str) -> str:
    fig.tight_layout()
    fig.savefig(out / name, dpi=110, metadata={"Software": None})
    import matplotlib.pyplot as plt

    plt.close(fig)
    return name
