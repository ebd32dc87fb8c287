"""Frames of the truck-backing environment.

Every frame is drawn by matplotlib's Agg backend with the scene code shared with the
trajectory figures (:mod:`somrl.env.scene`); no display is needed for ``rgb_array``.
``human`` mode shows those frames in a matplotlib window, paced at the env's ``render_fps``:
matplotlib is already a dependency, so a plain ``pip install`` runs every render mode (and
Gymnasium's ``check_env``). Without a display (matplotlib's non-interactive Agg backend) the
frames are drawn and nothing is shown.
"""

from __future__ import annotations

import numpy as np

from somrl.tasks import Task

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
            import matplotlib
            import matplotlib.pyplot as plt

            self._plt = plt
            self._window = plt.figure(num=f"somrl: {task.name}", figsize=(size[0] / 100, size[1] / 100))
            self._window_ax = self._window.add_axes((0.0, 0.0, 1.0, 1.0))
            self._window_ax.set_axis_off()
            self._image = None
            self._interactive = matplotlib.get_backend().lower() not in {
                "agg", "pdf", "ps", "svg", "pgf", "cairo", "template", "module://matplotlib_inline.backend_inline"}
            if self._interactive:
                plt.show(block=False)
        dpi = 100
        self.fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
        FigureCanvasAgg(self.fig)
        # inset by a pixel or two, so that the right and bottom edges of the frame's border are drawn
        self.ax = self.fig.add_axes((0.004, 0.004, 0.992, 0.926))
        self.limits = (-1.0, 1.0, -1.0, 1.0)

    def reset(self, state: np.ndarray) -> None:
        from somrl.env.scene import scene_limits

        self.limits = scene_limits(self.task.rig, state, margin=8.0)

    def draw(self, state: np.ndarray, u: float | None, title: str) -> np.ndarray:
        """Draw the scene and return the frame, ``(height, width, 3)`` uint8."""
        from somrl.env.scene import draw_goal, draw_rig, scene_limits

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
            if self._image is None:
                self._image = self._window_ax.imshow(frame)
            else:
                self._image.set_data(frame)
            self._window.canvas.draw_idle()
            if self._interactive:
                self._window.canvas.start_event_loop(1.0 / self.fps)
        return frame

    def close(self) -> None:
        if self._window is not None:
            self._plt.close(self._window)
            self._window = None
