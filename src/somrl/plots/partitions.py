"""Learned partitions of the input space (Figures 4.9-4.12, 4.16, 6.1), coloured by the action.

Each panel shows, over the first two inputs (for three inputs: a slice at a fixed value of the
third), the action the system takes at every point — the colour is computed by the system's own
classification, so it is the policy exactly — with the boundaries between partition regions
(Manhattan-distance cells for a direct map, rectangles for indexed and fixed partitions), and
the units: a direct map's lattice with its topology lines, an indexed or fixed partition's unit
positions along each axis.
"""

from __future__ import annotations

import math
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
    (first input across, the goal angle up; for three inputs the middle one fixed at ``slice_at``
    degrees, default 0, inside its bounds). Returns ``(xs, ys, points)`` with points of shape
    (resolution**2, d)."""
    bounds = task.input_bounds
    d = bounds.shape[0]
    if slice_at is not None:
        if d != 3:
            raise ValueError(f"slice: only a task with three inputs has one to fix; {task.name} has {d}")
        lo, hi = np.degrees(bounds[1])
        slice_at = check_number("slice", slice_at, f"a {task.input_names[1]} angle in [{lo:g}, {hi:g}] degrees",
                                lo=lo, hi=hi)
    slice_at = 0.0 if slice_at is None else slice_at
    xs = np.linspace(bounds[0, 0], bounds[0, 1], resolution)
    ys = np.linspace(bounds[-1, 0], bounds[-1, 1], resolution)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.zeros((gx.size, d))
    pts[:, 0] = gx.ravel()
    pts[:, -1] = gy.ravel()
    if d == 3:
        pts[:, 1] = math.radians(slice_at)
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
    deg = np.degrees
    extent = (deg(xs[0]), deg(xs[-1]), deg(ys[0]), deg(ys[-1]))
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
            lattice = deg(w).reshape((eta,) * d + (d,))
            if d == 2:
                for i in range(eta):
                    ax.plot(lattice[i, :, 0], lattice[i, :, 1], color="black", lw=0.7)
                    ax.plot(lattice[:, i, 0], lattice[:, i, 1], color="black", lw=0.7)
            ax.plot(deg(w[:, 0]), deg(w[:, -1]), "o", color="black", ms=2.5)
        else:
            for v in deg(w[0]):
                ax.axvline(v, color="black", lw=0.5, ls=":")
            for v in deg(w[-1]):
                ax.axhline(v, color="black", lw=0.5, ls=":")
            ax.plot(deg(w[0]), np.full(w.shape[1], extent[2]), "^", color="black", ms=5, clip_on=False)
            ax.plot(np.full(w.shape[1], extent[0]), deg(w[-1]), ">", color="black", ms=5, clip_on=False)
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        ax.set_xlabel(f"{names[0]} angle (deg)")
        ax.set_ylabel(f"{names[-1]} angle (deg)")
        ax.set_title(f"after {trials} trials", fontsize=10)
    sl = f", slice {names[1]} = {slice_at or 0.0:g} deg" if d == 3 else ""
    fig.suptitle(f"{task.name}, version {config.version} ({config.partition}, {config.response}), "
                 f"{config.units} units/input{sl}", fontsize=10)
    fig.legend(handles=[Patch(color=LEFT_COLOR, label="left (w <= 0)"), Patch(color=RIGHT_COLOR, label="right (w > 0)")],
               loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 0.94))
    return save_figure(fig, path)
