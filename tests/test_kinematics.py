"""Appendix A kinematics: closed-form checks and comparison with an independent reference."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference import a1_step, a2_step, angle_diff
from somrl.rig import ONE_TRAILER, TWO_TRAILERS, step, step_inplace, wrap_angle

RIGS = [ONE_TRAILER, TWO_TRAILERS]
U = math.radians(30.0)


@pytest.mark.parametrize("a, expected", [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi),
    (-3 * math.pi, math.pi), (2 * math.pi, 0.0), (math.pi + 0.1, -math.pi + 0.1),
    (-math.pi - 0.1, math.pi - 0.1), (1e-12, 1e-12), (-1e-12, -1e-12), (7.5, 7.5 - 2 * math.pi),
])
def test_wrap_angle(a, expected):
    assert wrap_angle(a) == pytest.approx(expected, abs=1e-12)
    assert -math.pi < wrap_angle(a) <= math.pi


@pytest.mark.parametrize("rig", RIGS, ids=lambda r: r.name)
@pytest.mark.parametrize("phi", [0.0, 0.7, -2.0, math.pi])
def test_straight_backing_moves_r_per_step(rig, phi):
    """u = 0 and an aligned rig: A = B = D = r, no rotation, the rear moves r backwards."""
    s = np.array([3.0, -2.0] + [phi] * (rig.n_trailers + 1))
    for t in range(1, 51):
        s = step(s, rig.lengths_array, rig.r, 0.0)
        assert s[0] == pytest.approx(3.0 - t * rig.r * math.cos(phi), abs=1e-9)
        assert s[1] == pytest.approx(-2.0 - t * rig.r * math.sin(phi), abs=1e-9)
        for a in s[2:]:
            assert abs(angle_diff(a, phi)) < 1e-12


@pytest.mark.parametrize("rig", RIGS, ids=lambda r: r.name)
def test_mirrored_start_and_steering_mirror_the_trajectory(rig):
    rng = np.random.default_rng(7)
    s = np.concatenate([[40.0, 5.0], rng.uniform(-0.4, 0.4, rig.n_trailers + 1)])
    m = s * np.array([1, -1] + [-1] * (rig.n_trailers + 1))
    controls = rng.choice([-U, U], size=300)
    for u in controls:
        s = step(s, rig.lengths_array, rig.r, u)
        m = step(m, rig.lengths_array, rig.r, -u)
        assert m[0] == pytest.approx(s[0], abs=1e-9)
        assert m[1] == pytest.approx(-s[1], abs=1e-9)
        for a, b in zip(s[2:], m[2:]):
            assert abs(angle_diff(a, -b)) < 1e-9


@pytest.mark.parametrize("rig", RIGS, ids=lambda r: r.name)
def test_left_steer_from_aligned_rig_turns_hitch_clockwise(rig):
    """From an aligned rig, u = +30 deg (left, counterclockwise wheels) while backing swings the
    cab clockwise: after one step hitch 1 = -atan(r sin u / l_c) exactly (the trailer has not
    moved yet, C = 0), and it keeps growing in magnitude while the steering is held."""
    s = np.array([50.0, 0.0] + [0.0] * (rig.n_trailers + 1))
    s = step(s, rig.lengths_array, rig.r, U)
    l_c = rig.lengths[0]
    hitch1 = wrap_angle(s[2] - s[3])
    assert hitch1 == pytest.approx(-math.atan(rig.r * math.sin(U) / l_c), rel=1e-12)
    assert s[3] == 0.0  # the first trailer does not rotate on the first step
    prev = hitch1
    for _ in range(20):
        s = step(s, rig.lengths_array, rig.r, U)
        h = wrap_angle(s[2] - s[3])
        assert h < prev
        prev = h
    s2 = step(np.array([50.0, 0.0] + [0.0] * (rig.n_trailers + 1)), rig.lengths_array, rig.r, -U)
    assert wrap_angle(s2[2] - s2[3]) > 0  # right steer: the opposite way


def _random_states(rng, n, n_trailers):
    xy = rng.uniform(-100, 100, (n, 2))
    angles = rng.uniform(-math.pi, math.pi, (n, n_trailers + 1))
    # include states at the wrap-around, where a sign or quadrant mistake shows
    angles[: n // 10] = rng.choice([math.pi, -math.pi + 1e-9, math.pi - 1e-9, 0.0, math.pi / 2], (n // 10, n_trailers + 1))
    return np.concatenate([xy, angles], axis=1)


def test_one_trailer_matches_reference_a1():
    rng = np.random.default_rng(11)
    states = _random_states(rng, 5000, 1)
    controls = rng.uniform(-math.pi / 2, math.pi / 2, 5000)
    controls[::3] = rng.choice([-U, U], controls[::3].shape[0])
    L = ONE_TRAILER.lengths_array
    for s, u in zip(states, controls):
        got = s.copy()
        step_inplace(got, L, 0.25, u)
        x, y, th_t, th_c = a1_step(s[0], s[1], s[3], s[2], u)
        assert got[0] == pytest.approx(x, abs=1e-12)
        assert got[1] == pytest.approx(y, abs=1e-12)
        assert abs(angle_diff(got[2], th_c)) < 1e-12
        assert abs(angle_diff(got[3], th_t)) < 1e-12
        assert np.all(got[2:] > -math.pi) and np.all(got[2:] <= math.pi)


def test_two_trailers_match_reference_a2():
    rng = np.random.default_rng(12)
    states = _random_states(rng, 5000, 2)
    controls = rng.choice([-U, U], 5000)
    L = TWO_TRAILERS.lengths_array
    for s, u in zip(states, controls):
        got = s.copy()
        step_inplace(got, L, 0.25, u)
        x, y, th_t, th_p, th_c = a2_step(s[0], s[1], s[3], s[4], s[2], u)
        assert got[0] == pytest.approx(x, abs=1e-12)
        assert got[1] == pytest.approx(y, abs=1e-12)
        assert abs(angle_diff(got[2], th_c)) < 1e-12
        assert abs(angle_diff(got[3], th_t)) < 1e-12
        assert abs(angle_diff(got[4], th_p)) < 1e-12
        assert np.all(got[2:] > -math.pi) and np.all(got[2:] <= math.pi)


angle = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(x=st.floats(-200, 200), y=st.floats(-200, 200), a=angle, b=angle, c=angle,
       u=st.sampled_from([-U, U, 0.0]))
def test_trajectories_match_reference_over_many_steps(x, y, a, b, c, u):
    """Fifty steps of A.2 from a hypothesis-chosen state stay on the reference trajectory."""
    got = np.array([x, y, c, a, b])
    ref = (x, y, a, b, c)
    for _ in range(50):
        step_inplace(got, TWO_TRAILERS.lengths_array, 0.25, u)
        ref = a2_step(*ref, u)
    assert got[0] == pytest.approx(ref[0], abs=1e-8)
    assert got[1] == pytest.approx(ref[1], abs=1e-8)
    assert abs(angle_diff(got[2], ref[4])) < 1e-9
    assert abs(angle_diff(got[3], ref[2])) < 1e-9
    assert abs(angle_diff(got[4], ref[3])) < 1e-9


def test_step_rejects_wrong_state_length():
    with pytest.raises(ValueError, match="state"):
        step(np.zeros(3), ONE_TRAILER.lengths_array, 0.25, 0.0)


def test_rig_validation():
    from somrl.rig import Rig

    with pytest.raises(ValueError, match="lengths"):
        Rig("bad", (7.0,))
    with pytest.raises(ValueError, match=r"lengths\[1\]"):
        Rig("bad", (7.0, float("nan")))
    with pytest.raises(ValueError, match="r:"):
        Rig("bad", (7.0, 11.0), r=0.0)


def test_joints_follow_the_spine():
    s = np.array([10.0, 0.0, math.pi / 2, 0.0])  # trailer along +x, cab straight up
    pts = ONE_TRAILER.joints(s)
    np.testing.assert_allclose(pts, [[10, 0], [21, 0], [21, 7]], atol=1e-12)


def test_sequential_update_order_differs_from_appendix_a_and_matches_its_own_reading():
    """update="sequential": each body from the updated body in front (a reading of A.2's order)."""
    rng = np.random.default_rng(3)
    L = TWO_TRAILERS.lengths_array
    for _ in range(200):
        s0 = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), *rng.uniform(-np.pi, np.pi, 3)])
        u = rng.choice([-1.0, 1.0]) * math.radians(30)
        got = step(s0, L, 0.25, u, sequential=True)
        # by hand: cab first; then each trailer from the new angle of the body in front
        c = math.atan2(8 * math.sin(s0[2]) - 0.25 * math.cos(s0[2]) * math.sin(u),
                       8 * math.cos(s0[2]) + 0.25 * math.sin(s0[2]) * math.sin(u))
        A = 0.25 * math.cos(u)
        B, C = A * math.cos(c - s0[3]), A * math.sin(c - s0[3])
        t1 = math.atan2(16 * math.sin(s0[3]) - C * math.cos(s0[3]), 16 * math.cos(s0[3]) + C * math.sin(s0[3]))
        D, E = B * math.cos(t1 - s0[4]), B * math.sin(t1 - s0[4])
        t2 = math.atan2(16 * math.sin(s0[4]) - E * math.cos(s0[4]), 16 * math.cos(s0[4]) + E * math.sin(s0[4]))
        want = [s0[0] - D * math.cos(t2), s0[1] - D * math.sin(t2), c, t1, t2]
        np.testing.assert_allclose(got, want, atol=1e-12)
    assert not np.allclose(step(s0, L, 0.25, u), got)
