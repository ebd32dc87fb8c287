"""One trial of a (trained) system: the rig drawn every k-th step (Figures 4.6, 4.14, 4.26, 5.21),
and the same trial as an animation built from the environment's ``rgb_array`` frames."""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from somrl.fields import check_integer
from somrl.files import write_atomic
from somrl.plots import check_figure_path, save_figure

__all__ = ["Trial", "rollout", "trajectory_figure", "check_trajectory", "animate_trial", "check_animation"]


@dataclass
class Trial:
    task: object
    states: np.ndarray  # (t_final + 1, state_size)
    controls: np.ndarray  # (t_final,) steering angles, radians
    success: bool
    frames: list | None = None
    frame_every: int = 1  # the steps between two of ``frames`` (the last step's is always kept)


def rollout(task, agent, seed: int | None = 0, options: dict | None = None, frames: bool = False,
            render_size: tuple[int, int] = (480, 480), frame_every: int = 1) -> Trial:
    """Run one trial of ``task`` with ``agent`` (not learning) from a seeded or explicit start; with ``frames``,
    the environment's frame of every ``frame_every``-th step and of the last (rendering a frame costs more
    than a step, so an animation that keeps every k-th renders only those)."""
    from somrl.env.truck_backing import TruckBackingEnv

    env = TruckBackingEnv(task, render_mode="rgb_array" if frames else None, render_size=render_size)
    learning = agent.learning
    agent.learning = False
    try:
        obs, info = env.reset(seed=seed, options=options)
        states, controls, images = [info["state"]], [], []
        if frames:
            images.append(env.render())
        while True:
            a = agent.act(obs)
            obs, _, terminated, truncated, info = env.step(a)
            states.append(info["state"])
            controls.append(info["steering"])
            done = terminated or truncated
            if frames and (done or len(controls) % frame_every == 0):
                images.append(env.render())
            if done:
                break
    finally:
        agent.learning = learning
        env.close()
    return Trial(env.task, np.array(states), np.array(controls), bool(info["is_success"]), images or None,
                 frame_every)


def check_trajectory(path: str | Path, every: int | None) -> Path:
    """The checks of :func:`trajectory_figure` on its options, for callers that train first."""
    check_integer("every", every, "an integer >= 1", lo=1, none=True)
    return check_figure_path(path)


def trajectory_figure(trial: Trial, path: str | Path, every: int | None = None, title: str | None = None,
                      size: tuple[float, float] = (7.0, 6.0), dpi: int = 100) -> Path:
    """The rig every ``every`` steps (default 10; 15 for two trailers), start and end emphasised."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from somrl.env.scene import draw_goal, draw_rig, scene_limits

    path = check_trajectory(path, every)
    rig = trial.task.rig
    every = every or (15 if rig.n_trailers > 1 else 10)
    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    x0, x1, y0, y1 = scene_limits(rig, trial.states, margin=6.0)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    draw_goal(ax, trial.task.target_radius)
    for k in range(every, len(trial.states) - 1, every):
        draw_rig(ax, rig, trial.states[k], alpha=0.35, lw=0.6, filled=False)
    ax.plot(trial.states[:, 0], trial.states[:, 1], color="black", lw=0.6, alpha=0.6)  # rear of the last trailer
    draw_rig(ax, rig, trial.states[0], u=None)
    draw_rig(ax, rig, trial.states[-1], u=trial.controls[-1] if len(trial.controls) else None)
    outcome = "success" if trial.success else "failure"
    ax.set_title(title or f"{trial.task.name}: {outcome} after {len(trial.controls)} steps "
                          f"(rig every {every} steps)", fontsize=10)
    ax.set_xlabel("x (in)")
    ax.set_ylabel("y (in)")
    ax.grid(alpha=0.2)
    fig.tight_layout()
    return save_figure(fig, path)


def check_animation(path: str | Path, fps: int, every: int) -> Path:
    """The checks of :func:`animate_trial` on its options, for callers that train first."""
    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"out: an animation is written as .gif, got {path.name!r}")
    check_integer("fps", fps, "an integer 1-50 (GIF frames per second)", lo=1, hi=50)
    check_integer("every", every, "an integer >= 1", lo=1)
    return path


def animate_trial(trial: Trial, path: str | Path, fps: int = 30, every: int = 2) -> Path:
    """A GIF of the trial from the environment's frames: every ``every``-th step, shown at ``fps``
    frames per second (GIF delays are whole hundredths of a second, so 1-50), the last frame held."""

    path = check_animation(path, fps, every)
    if not trial.frames:
        raise ValueError("trial: has no frames; roll it out with frames=True")
    if every % trial.frame_every:
        raise ValueError(f"every: {every} is not a multiple of the {trial.frame_every} steps between the trial's frames")
    picked = trial.frames[::every // trial.frame_every]
    if picked[-1] is not trial.frames[-1]:
        picked.append(trial.frames[-1])
    images = [Image.fromarray(f) for f in picked]
    durations = [10 * round(100 / fps)] * (len(images) - 1) + [1500]  # milliseconds, in steps of 10
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=durations, loop=0)
    write_atomic(path, buf.getvalue())
    return path
