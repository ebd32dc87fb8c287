"""Tasks of §5.1: inputs, conventions, success and failure at their boundaries."""

import math

import numpy as np
import pytest

from reference import degrees_between, goal_angle_deg, point_to_segment
from somrl.tasks import (
    FAILURE,
    RUNNING,
    SUCCESS,
    TASKS,
    bumper_distance,
    get_task,
    observe,
    outcome,
    start_state,
    two_trailers,
)

SMALL, LARGE, TWO = TASKS["small-angles"], TASKS["large-angles"], TASKS["two-trailers"]


def _outcome(task, state, t=1):
    inputs = np.zeros(task.n_inputs)
    observe(state, inputs)
    return outcome(state, inputs, t, task.hitch_limit_rad, task.goal_limit_rad, task.max_steps_int,
                   task.target_radius, task.half_width, task.hitches_checked)


def test_registry_and_unknown_task():
    assert list(TASKS) == ["small-angles", "large-angles", "two-trailers", "robot"]
    assert get_task("large-angles") is LARGE
    with pytest.raises(ValueError, match=r"task: unknown task 'nope'; allowed: small-angles"):
        get_task("nope")


def test_parameters_as_the_thesis_states():
    assert SMALL.rig.lengths == (7.0, 11.0) and TWO.rig.lengths == (8.0, 16.0, 16.0)
    assert SMALL.distance_range == (72.0, 72.0) and TWO.distance_range == (24.0, 60.0)
    assert SMALL.goal_angle_range == (-45, 45) and SMALL.hitch_angle_ranges == ((-15, 15),)
    assert LARGE.goal_angle_range == (-180, 180) and LARGE.hitch_angle_ranges == ((-65, 65),)
    assert TWO.goal_angle_range == (-5, 5) and two_trailers(6).hitch_angle_ranges == ((-6, 6), (-6, 6))
    assert LARGE.goal_limit is None and LARGE.max_steps == 1000 and SMALL.max_steps is None
    assert (SMALL.trials, LARGE.trials, TWO.trials) == (500, 500, 1000)
    np.testing.assert_allclose(np.degrees(SMALL.input_bounds), [[-90, 90], [-90, 90]])
    np.testing.assert_allclose(np.degrees(LARGE.input_bounds), [[-90, 90], [-180, 180]])
    np.testing.assert_allclose(np.degrees(TWO.input_bounds), [[-45, 45], [-45, 45], [-90, 90]])
    # somrl's readings on top of the text (TASK_READINGS); the text's own values without them
    from somrl.tasks import TASK_READINGS, literal_task

    assert SMALL.target_radius == LARGE.target_radius == 3.0 and TWO.hitch_limit == 45.0
    assert TASKS["robot"].target_radius == 1.5 and TASKS["robot"].hitch_limit == 90.0
    for name, readings in TASK_READINGS.items():
        lit = literal_task(name)
        assert lit.target_radius == 1.5 and lit.hitch_limit == 90.0
        assert lit.replace(**readings) == TASKS[name]
    np.testing.assert_allclose(np.degrees(literal_task("two-trailers").input_bounds), [[-90, 90]] * 3)
    assert "45 deg" in TWO.description


@pytest.mark.parametrize("task", list(TASKS.values()), ids=lambda t: t.name)
def test_start_state_gives_the_requested_inputs(task):
    """Compare with the reference conventions computed in degrees from the body angles."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        v = task.sample_start(rng)
        s = np.zeros(task.rig.state_size)
        start_state(v[0], v[1], v[2:], s)
        assert math.hypot(s[0], s[1]) == pytest.approx(v[0])
        inputs = np.zeros(task.n_inputs)
        observe(s, inputs)
        deg = np.degrees(s[2:])  # theta_c, theta_1, ..., theta_n
        for k in range(task.rig.n_trailers):
            assert degrees_between(deg[k], deg[k + 1]) == pytest.approx(math.degrees(inputs[k]), abs=1e-9)
        assert goal_angle_deg(s[0], s[1], deg[-1]) == pytest.approx(math.degrees(inputs[-1]), abs=1e-9)
        np.testing.assert_allclose(inputs[:-1], v[2:], atol=1e-12)
        assert inputs[-1] == pytest.approx(v[1], abs=1e-12)
        assert _outcome(task, s, 0) == RUNNING


def test_sign_conventions_by_hand():
    # trailer along +x from its rear at (72, 0): it backs straight at the goal
    s = np.array([72.0, 0.0, 0.0, 0.0])
    out = np.zeros(2)
    observe(s, out)
    assert out == pytest.approx([0.0, 0.0])
    # cab turned 20 deg counterclockwise of the trailer: hitch +20 deg
    s = np.array([72.0, 0.0, math.radians(20), 0.0])
    observe(s, out)
    assert math.degrees(out[0]) == pytest.approx(20.0)
    # goal up and to the left of the backward spine (rear at (72, -10), backing along -x):
    # the goal is counterclockwise of the backward direction when seen from above? The ray to
    # the goal points up-left (angle < 180), so it is clockwise of 180: negative goal angle.
    s = np.array([72.0, -10.0, 0.0, 0.0])
    observe(s, out)
    assert math.degrees(out[1]) == pytest.approx(-math.degrees(math.atan2(10, 72)))
    # goal straight ahead of the cab: goal angle 180 (the upper end of (-180, 180])
    s = np.array([-72.0, 0.0, 0.0, 0.0])
    observe(s, out)
    assert out[1] == math.pi


def test_bumper_distance_matches_point_to_segment():
    rng = np.random.default_rng(5)
    for _ in range(2000):
        x, y = rng.uniform(-10, 10, 2)
        th = rng.uniform(-math.pi, math.pi)
        s = np.array([x, y, th, th])
        h = 2.2
        ax, ay = x - h * -math.sin(th), y - h * math.cos(th)
        bx, by = x + h * -math.sin(th), y + h * math.cos(th)
        assert bumper_distance(s, h) == pytest.approx(point_to_segment(0, 0, ax, ay, bx, by), abs=1e-12)
        assert bumper_distance(s, 0.0) == pytest.approx(math.hypot(x, y), abs=1e-12)


def test_success_at_the_target_radius():
    r = SMALL.target_radius
    eps = 1e-9
    # goal straight behind the bumper
    assert _outcome(SMALL, np.array([r, 0.0, 0.0, 0.0])) == SUCCESS
    assert _outcome(SMALL, np.array([r + eps, 0.0, 0.0, 0.0])) == RUNNING
    # goal off the bumper's corner: lateral 2.2 + r exactly, level with the bumper
    assert _outcome(SMALL, np.array([0.0, -(2.2 + r), 0.0, 0.0])) == SUCCESS
    assert _outcome(SMALL, np.array([0.0, -(2.2 + r + eps), 0.0, 0.0])) != SUCCESS
    point = SMALL.replace(success_test="point")
    assert _outcome(point, np.array([0.0, -(r + 0.1), 0.0, 0.0])) != SUCCESS
    assert _outcome(point, np.array([0.0, -r, 0.0, 0.0])) == SUCCESS


def test_success_is_tested_before_failure():
    # at the goal, but jack-knifed past 90 deg
    s = np.array([1.0, 0.0, math.radians(95), 0.0])
    assert _outcome(SMALL, s) == SUCCESS


@pytest.mark.parametrize("task", [SMALL, TWO], ids=lambda t: t.name)
def test_failure_bounds(task):
    n = task.rig.n_trailers
    eps = 1e-9
    limit = task.hitch_limit_rad  # 90 deg; 45 deg for two trailers (TASK_READINGS)
    # every hitch exactly at the limit: not yet a failure
    for k in range(n):
        for sign in (1, -1):
            h = np.zeros(n)
            h[k] = sign * limit
            s = np.zeros(task.rig.state_size)
            start_state(50.0, 0.0, h, s)
            assert _outcome(task, s) == RUNNING
            h[k] = sign * (limit + eps)
            start_state(50.0, 0.0, h, s)
            assert _outcome(task, s) == FAILURE
    for sign in (1, -1):
        s = np.zeros(task.rig.state_size)
        start_state(50.0, sign * math.pi / 2, np.zeros(n), s)
        assert _outcome(task, s) == RUNNING
        start_state(50.0, sign * (math.pi / 2 + eps), np.zeros(n), s)
        assert _outcome(task, s) == FAILURE


def test_large_angles_goal_wraps_and_step_limit():
    s = np.zeros(4)
    start_state(72.0, math.radians(179.9), np.zeros(1), s)
    assert _outcome(LARGE, s, t=999) == RUNNING
    assert _outcome(LARGE, s, t=1000) == FAILURE
    start_state(72.0, math.pi / 2 + 0.1, np.array([math.pi / 2 + 0.01]), s)
    assert _outcome(LARGE, s, t=1) == FAILURE  # the hitch still fails
    assert _outcome(SMALL, s, t=10**6) == FAILURE


def test_task_validation_names_the_field():
    with pytest.raises(ValueError, match=r"hitch_angle_ranges\[1\]: must lie within \[-90, 90\]"):
        SMALL.replace(hitch_angle_ranges=((-95.0, 15.0),))
    with pytest.raises(ValueError, match="goal_angle_range: lower bound"):
        SMALL.replace(goal_angle_range=(10.0, -10.0))
    with pytest.raises(ValueError, match="max_steps"):
        SMALL.replace(max_steps=0)
    with pytest.raises(ValueError, match="success_test"):
        SMALL.replace(success_test="area")
    with pytest.raises(ValueError, match="distance_range: bounds must be finite"):
        SMALL.replace(distance_range=(float("nan"), 72.0))


@pytest.mark.parametrize("options, match", [
    ({"goal_angle": 50.0}, r"goal_angle: must be a finite number in \[-45, 45\] degrees"),
    ({"hitch_angles": [20.0]}, r"hitch_angles\[1\]: must be a finite number in \[-15, 15\] degrees"),
    ({"hitch_angles": float("nan")}, r"hitch_angles\[1\]"),
    ({"goal_angle": float("inf")}, r"goal_angle"),
    ({"distance": 10.0}, r"distance: must be a finite number in \[72, 72\] inches"),
    ({"hitch_angles": [1.0, 2.0]}, r"hitch_angles: need 1 value"),
    ({"goal_angle": "x"}, r"goal_angle: must be a finite number in \[-45, 45\] degrees, got 'x'"),
    ({"goal_angle": True}, r"goal_angle: must be a finite number"),
    ({"speed": 3}, r"options: unknown key"),
])
def test_bad_start_options(options, match):
    with pytest.raises(ValueError, match=match):
        SMALL.start_from_options(options, np.random.default_rng(0))


def test_two_trailer_failure_test_can_check_only_the_first_hitch():
    """failure_hitches=1: hitch 2 past 90 deg no longer ends the trial (a reading to probe)."""
    task = TASKS["two-trailers"]
    only_first = task.replace(failure_hitches=1)
    # x, y far from the goal, cab and trailer 1 aligned, trailer 2 at 100 deg to trailer 1
    s = np.array([30.0, 0.0, math.pi, math.pi, math.pi - math.radians(100)])
    assert _outcome(task, s) == FAILURE and _outcome(only_first, s) != FAILURE
    assert task.summary()["failure"]["hitches_checked"] == 2 and only_first.hitches_checked == 1
    with pytest.raises(ValueError, match="failure_hitches: must be an integer 1-2 or None"):
        task.replace(failure_hitches=3)


def test_task_readings():
    two = TASKS["two-trailers"]
    t = two.replace(success_test="point", failure_hitches=1, rig_update="sequential", start_angle=5)
    assert t.success_test == "point" and t.hitches_checked == 1 and t.rig.update == "sequential"
    assert t.goal_angle_range == (-5.0, 5.0) and t.hitch_angle_ranges == ((-5.0, 5.0), (-5.0, 5.0))
    assert two.replace() == two and two.replace(start_angle=5) == two
    with pytest.raises(ValueError, match="start_angle: only the two-trailers task"):
        TASKS["small-angles"].replace(start_angle=5)
    with pytest.raises(ValueError, match="update: must be one of"):
        two.replace(rig_update="backwards")


def test_goal_angle_seen_from_the_middle_or_the_hitch():
    rng = np.random.default_rng(4)
    for ref, frac in (("rear", 0.0), ("middle", 0.5), ("hitch", 1.0)):
        task = SMALL.replace(goal_reference=ref)
        assert task.goal_offset == frac * 11.0
        for _ in range(50):
            s = np.array([rng.uniform(-60, 60), rng.uniform(-60, 60), rng.uniform(-3, 3), rng.uniform(-3, 3)])
            out = np.zeros(2)
            observe(s, out, task.goal_offset)
            th = math.degrees(s[3])
            px, py = s[0] + frac * 11.0 * math.cos(s[3]), s[1] + frac * 11.0 * math.sin(s[3])
            assert math.degrees(out[1]) == pytest.approx(goal_angle_deg(px, py, th), abs=1e-9)


def _swept_reference(px, py, x, y, theta, hw, n=200):
    """The distance from the origin to points of the bumper swept from (px, py) to (x, y), sampled."""
    bx, by = -math.sin(theta) * hw, math.cos(theta) * hw
    best = math.inf
    for a in np.linspace(0.0, 1.0, n):
        cx, cy = px + a * (x - px), py + a * (y - py)
        best = min(best, point_to_segment(0.0, 0.0, cx - bx, cy - by, cx + bx, cy + by))
    return best


def test_swept_distance_against_a_sampled_sweep():
    from somrl.tasks.kernels import swept_distance

    rng = np.random.default_rng(5)
    for _ in range(300):
        theta = rng.uniform(-math.pi, math.pi)
        x, y = rng.uniform(-6, 6, 2)
        step = rng.uniform(0.01, 3.0)
        px, py = x + step * math.cos(theta), y + step * math.sin(theta)  # backing: the rear moves against the spine
        hw = rng.choice([0.0, 2.2])
        s = np.array([x, y, theta, theta])
        ref = _swept_reference(px, py, x, y, theta, hw)
        got = swept_distance(s, px, py, hw)
        assert got <= ref + 1e-9 and got == pytest.approx(ref, abs=step / 150 + 1e-9)


def test_success_along_the_path_catches_a_step_that_passes_the_goal():
    path = SMALL.replace(success_along="path", success_test="point")
    point = SMALL.replace(success_test="point")
    # the rear moved from (2, 0.5) to (-2, 0.5) in one (long) step: it passed 0.5 in from the goal
    s = np.array([-2.0, 0.5, 0.0, 0.0])
    inputs = np.zeros(2)
    observe(s, inputs)
    args = (s, inputs, 1, point.hitch_limit_rad, math.inf, 0, 1.5, 0.0, 1)
    assert outcome(*args) == RUNNING
    assert outcome(*args, True, 2.0, 0.5) == SUCCESS
    assert outcome(*args[:-3], 0.4, 0.0, 1, True, 2.0, 0.5) == RUNNING  # a 0.4 in goal is missed
    assert path.kernel_params().params.along_path and not point.kernel_params().params.along_path


def test_readings_registry_and_stored_keys():
    from somrl.tasks import READINGS, Task

    assert set(READINGS) >= {"success_test", "success_along", "target_radius", "goal_reference", "start_from",
                             "partition_hitch", "partition_goal", "hitch_limit", "goal_limit", "failure_hitches",
                             "start_angle", "rig_update"}
    for task in TASKS.values():  # defaults add no key: stored results keep their keys
        d = task.to_dict()
        assert not {"success_along", "goal_reference", "partition_hitch", "partition_goal"} & set(d)
    t = SMALL.replace(partition_hitch=65, partition_goal=60, goal_reference="middle", success_along="path",
                           target_radius=3.0, failure_hitches="all")
    np.testing.assert_allclose(np.degrees(t.input_bounds), [[-65, 65], [-60, 60]])
    assert Task.from_dict(t.to_dict()) == t and t.summary()["goal_reference"] == "middle"
    assert np.degrees(LARGE.replace(partition_hitch=45).input_bounds).tolist() == [[-45, 45], [-180, 180]]
    for bad, msg in (({"partition_hitch": 0}, "partition_hitch: must be a number of degrees in"),
                     ({"goal_reference": "cab"}, "goal_reference: must be one of rear, middle, hitch"),
                     ({"success_along": "air"}, "success_along: must be 'step-end' or 'path'"),
                     ({"target_radius": -1}, "target_radius: must be a finite positive number of inches"),
                     ({"colour": 1}, r"task: unknown field\(s\) \[.colour.\] of small-angles; allowed: name, ")):
        with pytest.raises(ValueError, match=msg):
            SMALL.replace(**bad)
