"""Frames of the truck-backing environment.

Every frame is drawn by matplotlib's Agg backend with the scene code shared with the
trajectory figures (:mod:`somrl.plots.scene`); no display is needed for ``rgb_array``.
``human`` mode shows those frames in a pygame window (optional dependency, ``pip install
somrl[human]``), as Gymnasium's classic-control environments do.
"""

from __future__ import annotations

import numpy as np

from somrl.tasks.tasks import Task

__all__ = ["Renderer"]


class Renderer:
    """Keeps one Agg figure and redraws the scene into it for each frame."""

    def __init__(self, task: Task, size: tuple[int, int], human: bool = False, fps: int = 30) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.task = task
        self.size = size
        self.fps = fps
        self._window = None
        if human:
            try:
                import pygame
            except ImportError as e:
                from gymnasium.error import DependencyNotInstalled

                raise DependencyNotInstalled(
                    "render_mode='human' needs pygame: pip install 'somrl[human]' "
                    "(or use render_mode='rgb_array', which needs no display)"
                ) from e
            self._pygame = pygame
            pygame.display.init()
            self._window = pygame.display.set_mode(size)
            pygame.display.set_caption(f"somrl: {task.name}")
            self._clock = pygame.time.Clock()
        dpi = 100
        self.fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
        FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes((0.0, 0.0, 1.0, 0.93))
        self.limits = (-1.0, 1.0, -1.0, 1.0)

    def reset(self, state: np.ndarray) -> None:
        from somrl.plots.scene import scene_limits

        self.limits = scene_limits(self.task.rig, state, margin=8.0)

    def draw(self, state: np.ndarray, u: float | None, title: str) -> np.ndarray:
        """Draw the scene and return the frame, ``(height, width, 3)`` uint8."""
        from somrl.plots.scene import draw_goal, draw_rig, scene_limits

        ax = self.ax
        ax.clear()
        x0, x1, y0, y1 = self.limits
        nx0, nx1, ny0, ny1 = scene_limits(self.task.rig, state, margin=2.0, square=False)
        if nx0 < x0 or nx1 > x1 or ny0 < y0 or ny1 > y1:  # the rig left the view: widen it
            self.limits = scene_limits(self.task.rig, state, margin=max(x1 - x0, y1 - y0) / 2)
            x0, x1, y0, y1 = self.limits
        w, h = self.size
        cx, cy, half = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2
        aspect = w / (h * 0.93)  # width / height of the axes in pixels
        ax.set_xlim(cx - half * max(aspect, 1.0), cx + half * max(aspect, 1.0))
        ax.set_ylim(cy - half / min(aspect, 1.0), cy + half / min(aspect, 1.0))
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xticks([])
        ax.set_yticks([])
        draw_goal(ax, self.task.target_radius)
        draw_rig(ax, self.task.rig, state, u=u)
        self.fig.suptitle(title, fontsize=9, y=0.985)
        self.fig.canvas.draw()
        buf = np.asarray(self.fig.canvas.buffer_rgba())
        frame = np.full((h, w, 3), 255, dtype=np.uint8)
        hh, ww = min(h, buf.shape[0]), min(w, buf.shape[1])  # guard against size rounding
        frame[:hh, :ww] = buf[:hh, :ww, :3]
        if self._window is not None:
            pg = self._pygame
            pg.event.pump()
            surf = pg.surfarray.make_surface(frame.swapaxes(0, 1))
            self._window.blit(surf, (0, 0))
            pg.display.flip()
            self._clock.tick(self.fps)
        return frame

    def close(self) -> None:
        if self._window is not None:
            self._pygame.display.quit()
            self._window = None
