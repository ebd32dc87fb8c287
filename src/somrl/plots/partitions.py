"""Learned partitions of the input space (Figures 4.9-4.12, 4.16, 6.1), coloured by the action.

Each panel shows, over the first two inputs (for three inputs: a slice at a fixed value of the
third), the action the system takes at every point — the colour is computed by the system's own
classification, so it is the policy exactly — with the boundaries between partition regions
(Manhattan-distance cells for a direct map, rectangles for indexed and fixed partitions), and
the units: a direct map's lattice with its topology lines, an indexed or fixed partition's unit
positions along each axis.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from somrl.fields import check_number
from somrl.plots import save_figure

__all__ = ["panel_points", "partition_figure"]

LEFT_COLOR, RIGHT_COLOR = "#9ecae1", "#fdae6b"


def _edges(labels: np.ndarray) -> np.ndarray:
    e = np.zeros(labels.shape, dtype=bool)
    e[:-1, :] |= labels[:-1, :] != labels[1:, :]
    e[:, :-1] |= labels[:, :-1] != labels[:, 1:]
    return e


def panel_points(task, resolution: int = 240, slice_at: float | None = None):
    """The grid a partition panel is computed on: it spans the task's input bounds edge to edge
    (first input across, the last up; for three inputs the middle one fixed at ``slice_at``, in the
    units the task shows it in (``task.display_units``: degrees on the truck), default 0, inside its bounds).
    Returns ``(xs, ys, points)`` with points of shape (resolution**2, d)."""
    bounds = task.input_bounds
    d = bounds.shape[0]
    if slice_at is not None:
        if d != 3:
            raise ValueError(f"slice: only a task with three inputs has one to fix; {task.name} has {d}")
        scale, unit = task.display_units[1]
        lo, hi = bounds[1] * scale
        slice_at = check_number("slice", slice_at, f"a {task.input_names[1]} in [{lo:g}, {hi:g}] {unit}".rstrip(),
                                lo=lo, hi=hi)
    slice_at = 0.0 if slice_at is None else slice_at
    xs = np.linspace(bounds[0, 0], bounds[0, 1], resolution)
    ys = np.linspace(bounds[-1, 0], bounds[-1, 1], resolution)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.zeros((gx.size, d))
    pts[:, 0] = gx.ravel()
    pts[:, -1] = gy.ravel()
    if d == 3:
        pts[:, 1] = slice_at / task.display_units[1][0]
    return xs, ys, pts


def partition_figure(task, config, snaps, path: str | Path, resolution: int = 240, slice_at: float | None = None,
                     size_per_panel: float = 3.6, dpi: int = 100) -> Path:
    """One panel per snapshot ``(trials, SystemArrays)``; written by the file's extension."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    from somrl.learner.agent import Agent

    path = Path(path)
    bounds = task.input_bounds
    d = bounds.shape[0]
    names = task.input_names
    xs, ys, pts = panel_points(task, resolution, slice_at)
    shape = (ys.shape[0], xs.shape[0])
    n = len(snaps)
    fig = Figure(figsize=(size_per_panel * n, size_per_panel + 0.6), dpi=dpi)
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, n, squeeze=False)[0]
    (sx, ux), (sy, uy) = task.display_units[0], task.display_units[-1]
    extent = (sx * xs[0], sx * xs[-1], sy * ys[0], sy * ys[-1])
    for ax, (trials, system) in zip(axes, snaps):
        agent = Agent.from_system(config, bounds, system)
        units = agent.units_of(pts).reshape(shape)
        acts = (system.out_w[units] > 0).astype(float)
        ax.imshow(acts, origin="lower", extent=extent, aspect="auto", cmap=ListedColormap([LEFT_COLOR, RIGHT_COLOR]),
                  vmin=0, vmax=1, interpolation="nearest")
        edges = np.ma.masked_where(~_edges(units), np.ones(units.shape))
        ax.imshow(edges, origin="lower", extent=extent, aspect="auto", cmap=ListedColormap(["#333333"]),
                  interpolation="nearest", alpha=0.8)
        w = agent.input_weights()
        if config.partition == "direct":
            eta = config.units
            lattice = w.reshape((eta,) * d + (d,))
            if d == 2:
                for i in range(eta):
                    ax.plot(sx * lattice[i, :, 0], sy * lattice[i, :, 1], color="black", lw=0.7)
                    ax.plot(sx * lattice[:, i, 0], sy * lattice[:, i, 1], color="black", lw=0.7)
            ax.plot(sx * w[:, 0], sy * w[:, -1], "o", color="black", ms=2.5)
        else:
            for v in sx * w[0]:
                ax.axvline(v, color="black", lw=0.5, ls=":")
            for v in sy * w[-1]:
                ax.axhline(v, color="black", lw=0.5, ls=":")
            ax.plot(sx * w[0], np.full(w.shape[1], extent[2]), "^", color="black", ms=5, clip_on=False)
            ax.plot(np.full(w.shape[1], extent[0]), sy * w[-1], ">", color="black", ms=5, clip_on=False)
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        ax.set_xlabel(f"{names[0]} ({ux})" if ux else names[0])
        ax.set_ylabel(f"{names[-1]} ({uy})" if uy else names[-1])
        ax.set_title(f"after {trials} trials", fontsize=10)
    sl = f", slice {names[1]} = {slice_at or 0.0:g} {task.display_units[1][1]}".rstrip() if d == 3 else ""
    fig.suptitle(f"{task.name}, version {config.version} ({config.partition}, {config.response}), "
                 f"{config.units} units/input{sl}", fontsize=10)
    left, right = task.action_words
    fig.legend(handles=[Patch(color=LEFT_COLOR, label=f"{left} (w <= 0)"), Patch(color=RIGHT_COLOR, label=f"{right} (w > 0)")],
               loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 0.94))
    return save_figure(fig, path)
