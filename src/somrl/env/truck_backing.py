"""Gymnasium environment for the thesis's truck-backing tasks."""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym

from somrl.env.episode_env import EpisodeEnv
from somrl.env.render import Renderer
from somrl.fields import is_integer
from somrl.package import ENV_ID
from somrl.tasks import Task
from somrl.tasks.episode import FAILURE, LEFT, RIGHT, SUCCESS

__all__ = ["TruckBackingEnv", "LEFT", "RIGHT"]


class TruckBackingEnv(EpisodeEnv):
    """Back a truck with one or two trailers to a goal (Hougen, thesis §5.1 and Appendix A).

    ## Description
    A truck cab pushes one trailer (tasks ``small-angles``, ``large-angles``) or two
    (``two-trailers``) backwards at a constant 0.25 in per step of its front wheels. On each
    step the controller chooses hard left or hard right (±30 deg). It sees only angles: the
    hitch angle(s) and the goal angle, never the distance or position. A trial ends in
    success when the rear bumper of the last trailer touches the goal, and in failure when
    the rig jack-knifes (a hitch angle past its limit), misses the goal (the goal angle past
    its limit, except for ``large-angles``) or, for ``large-angles``, after 1000 steps. The
    shipped tasks (``somrl.tasks.TASKS``, under somrl's readings of the text):

    <!-- task table: written by docs/task_docs.py from Task.summary(); do not edit -->
    | task | thesis | trailers | inputs (observation bounds) | start distance | start goal angle | start hitch angle(s) | failure | success | trials per run | noise |
    |---|---|---|---|---|---|---|---|---|---|---|
    | `small-angles` | §5.1.1 | 1 | hitch ±90°, goal ±90° | 72 in | ±45° | ±15° | the hitch past 90°, the goal angle past 90° | the bumper (4.4 in) touches a 3 in disc | 500 | none |
    | `large-angles` | §5.1.2 | 1 | hitch ±90°, goal ±180° (wraps) | 72 in | ±180° | ±65° | the hitch past 90°, 1,000 steps | the bumper (4.4 in) touches a 3 in disc | 500 | none |
    | `two-trailers` | §5.1.3 | 2 | hitch_1 ±45°, hitch_2 ±45°, goal ±90° | 24–60 in | ±5° | ±5°, ±5° | either hitch past 45°, the goal angle past 90° | the bumper (4.4 in) touches a 1.5 in disc | 1,000 | none |
    | `robot` | §5.2 | 1 | hitch ±90°, goal ±90° | 96 in (the cab's front) | ±45° | ±15° | the hitch past 90°, the goal angle past 90° | the bumper (4.4 in) touches a 1.5 in disc | 150 | jitter, nonlinearity, steering_slop, steering_delay, wheel_slip, positioning, hitch_dropout |
    <!-- end of the task table -->

    ## Equations (Appendix A)
    With ``A = r cos u``, ``B = A cos(theta_c - theta_1)``, ``C = A sin(theta_c - theta_1)``
    (and for two trailers ``D = B cos(theta_1 - theta_2)``, ``E = B sin(theta_1 - theta_2)``)::

        x' = x - B cos theta_1           y' = y - B sin theta_1     (D, theta_2 for two trailers)
        theta_c' = atan2(l_c sin theta_c - r cos theta_c sin u, l_c cos theta_c + r sin theta_c sin u)
        theta_1' = atan2(l_1 sin theta_1 - C cos theta_1, l_1 cos theta_1 + C sin theta_1)
        theta_2' = atan2(l_2 sin theta_2 - E cos theta_2, l_2 cos theta_2 + E sin theta_2)

    with l_c = 7, l_1 = 11 in (one trailer) or l_c = 8, l_1 = l_2 = 16 in (two trailers).

    ## Action space
    ``Discrete(2)``: ``0`` = hard left (u = +30 deg), ``1`` = hard right (u = -30 deg).

    ## Observation space
    ``Box(float64)`` of the task's inputs in radians, ordered ``[hitch_1, ..., hitch_n, goal]``,
    bounded by the failure limits (the table above, in degrees).

    Hitch angle k is the angle of the body in front of trailer k measured from trailer k;
    the goal angle is the direction of the goal seen from the rear of the last trailer,
    measured from its spine pointing backwards; counterclockwise positive, in (-pi, pi].
    On a failing step an angle may lie just past its bound; the observation is then
    clipped to the bounds and ``info["inputs"]`` holds the unclipped values. With a task's
    sensing noise (``Task.noise``, e.g. the ``robot`` task) the observation is the robot's
    reading and ``info["true_inputs"]`` the true angles (the outcome is always judged on the
    true state).

    ## Rewards
    +1 on success, -1 on failure, 0 on every other step: the learner is told nothing until
    the trial ends (§5).

    ## Starting state
    The rear of the last trailer starts at the task's distance from the goal (on the robot,
    the cab's front) with goal and hitch angles drawn uniformly from the task's ranges (the
    table above).
    ``reset(options={"distance": in, "goal_angle": deg, "hitch_angles": deg or [deg, deg]})``
    sets any of them explicitly; values are checked against the task's start ranges.

    ## Episode end
    ``terminated`` on success or failure (the 1000-step limit of ``large-angles`` is a
    failure of the task; a trial of a task without a limit that runs ``STEP_CAP`` = 100 000
    steps fails too, as in the batch runner). The environment never truncates; ``info["is_success"]`` tells the
    outcome, ``info["state"]`` is ``[x, y, theta_c, theta_1, ..., theta_n]`` (inches, radians),
    ``info["steering"]`` the steering angle u of the last step (radians; ``None`` after a reset),
    ``info["measure"]`` the task's measure of the trial so far (minus the rear's distance to the goal,
    inches; what the relative critic compares at the trial's end, :func:`somrl.tasks.episode.trial_measure`).
    Each step is one step of the compiled episode (:mod:`somrl.tasks.episode`) that the batch
    runner uses, so a seeded env and agent reproduce a batch run exactly.

    ## Arguments
    ``gymnasium.make("somrl/TruckBacking-v0", task="small-angles", render_mode=None)``;
    ``task`` is a task name or a :class:`somrl.tasks.Task` (e.g. two trailers from ±5 deg:
    ``somrl.tasks.two_trailers(start_angle=5)``). ``render_mode`` is ``"rgb_array"`` (an
    ``(H, W, 3)`` uint8 frame drawn with matplotlib's Agg backend, no display needed) or
    ``"human"`` (the same frames in a matplotlib window, at ``render_fps``). ``render_size`` is
    ``(width, height)`` in pixels.

    ## Version history
    * v0: first version.

    >>> import gymnasium as gym, somrl
    >>> env = gym.make("somrl/TruckBacking-v0", task="small-angles")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape
    (2,)
    """

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array", "human"], "render_fps": 30}
    env_id: ClassVar[str] = ENV_ID

    def __init__(
        self,
        task: str | Task = "small-angles",
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 480),
    ) -> None:
        super().__init__(task, render_mode)
        w, h = render_size
        if not (is_integer(w, plain=True) and is_integer(h, plain=True) and w >= 16 and h >= 16):
            raise ValueError(f"render_size: must be two integers >= 16 (width, height), got {render_size!r}")
        self.render_size = (w, h)
        self._renderer = None

    def _shown(self) -> None:
        if self._renderer is not None:
            self._renderer.reset(self.state)
        if self.render_mode == "human":
            self.render()

    def render(self):
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode; pass render_mode='rgb_array' to gymnasium.make"
            )
            return None
        if self._renderer is None:
            self._renderer = Renderer(
                self.task, self.render_size, human=self.render_mode == "human", fps=self.metadata["render_fps"]
            )
            self._renderer.reset(self.state)
        title = f"{self.task.name}  t={self._t}"
        if self._status == SUCCESS:
            title += "  success"
        elif self._status == FAILURE:
            title += "  failure"
        frame = self._renderer.draw(self.state, self._action_value, title)
        return frame if self.render_mode == "rgb_array" else None

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
