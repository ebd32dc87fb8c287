"""Closed-form checks of each rule of the learning system (eq 4.1-4.11, 6.2-6.3)."""

import itertools
import math

import numpy as np
import pytest
from numba import njit

from reference_learner import ReferenceLearner
from somrl.arithmetic import schedule_divisor
from somrl.lattice import neighbourhood, radius_of_width
from somrl.learner import LearnerConfig
from somrl.learner.system import act, allocate, end_trial, init_system
from somrl.partition import (
    DIRECT,
    FIXED,
    INDEXED,
    classify_point,
    init_input_weights,
    kind_of,
    learn_partition_now,
    som_width,
)
from somrl.partition.search import cert_length, index_units, nearest_unit, nearest_unit_certified
from somrl.response import cooperate, decay, fired_trace, learn_responses


def _index(in_w):
    """A direct map's search index (order, keys, rank, cert), as the system keeps it."""
    n, d = in_w.shape
    wide = np.float64 if in_w.dtype.kind == "f" else np.int64
    order, rank = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    keys = np.zeros(n, dtype=wide)
    index_units(in_w, order, keys, rank)
    return order, keys, rank, np.full(cert_length(d), -1, dtype=wide)


_NO_INDEX = (np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0))


def _classify(partition, in_w, x, guess=-1):
    order, keys, _, _ = _index(in_w) if partition == DIRECT else _NO_INDEX
    return classify_point(kind_of(partition), in_w, x, guess, order, keys, np.zeros(0), np.zeros(0, dtype=np.int64))


def _full_scan(in_w, x):
    """The winner by the definition (eq 4.1-4.2): every unit's Manhattan distance, ties to the lowest label."""
    dists = [sum(abs(int(w) - int(v)) if in_w.dtype.kind == "i" else abs(float(w) - float(v))
                 for w, v in zip(row, x)) for row in in_w]
    best = min(dists)
    return dists.index(best)

# ---------------------------------------------------------------- eq 4.3, 4.4, 4.11
def _learn(w, e, T, success, t_final=0):
    out_w = np.array([w])
    elig = np.array([e])
    last_t = np.array([t_final], dtype=np.int64)  # fired at the end: no further decay
    f = 1 if success else -1  # the task's critic (somrl.response.critic)
    learn_responses(out_w, elig, last_t, np.array([0]), 1, t_final, T, f, 1, False, 10, False, True, 0, 0, 0, False)
    assert elig[0] == 0 and last_t[0] == -1  # traces reset for the next trial
    return out_w[0]


def test_eq_4_3_sign_flip_when_e_sigma_exceeds_w():
    assert _learn(0.5, 1.0, 1, False) == pytest.approx(-0.5)  # 0.5 - 1 -> flips to -0.5
    assert _learn(-0.5, 1.0, 1, False) == pytest.approx(0.5)
    assert _learn(1.5, 1.0, 1, False) == pytest.approx(0.5)  # e sigma < |w|: no flip
    assert _learn(0.5, 1.0, 1, True) == pytest.approx(1.5)  # success reinforces the sign
    assert _learn(-0.5, 1.0, 1, True) == pytest.approx(-1.5)
    # sigma(11) = 1/2: e sigma = 0.5 < 0.6
    assert _learn(0.6, 1.0, 11, False) == pytest.approx(0.1)
    # sign(0) = -1: a zero weight (acting left) moves away from 0 on success
    assert _learn(0.0, 1.0, 1, True) == pytest.approx(-1.0)
    assert _learn(0.0, 1.0, 1, False) == pytest.approx(1.0)


def test_sigma_and_beta_schedules():
    """sigma = 1/divisor(T, 1) (eq 4.4), beta = 1/divisor(T, 2) (eq 4.11)."""
    div = njit(lambda T, first, staircase, like: schedule_divisor(T, first, staircase, like))
    assert [div(T, 1, False, 0.0) for T in (1, 6, 11)] == [1.0, 1.5, 2.0]  # smooth
    assert [div(T, 1, True, 0.0) for T in (1, 10, 11, 21)] == [1.0, 1.0, 2.0, 3.0]  # staircase
    assert [div(T, 2, False, 0.0) for T in (1, 11)] == [2.0, 3.0]
    assert [div(T, 2, True, 0.0) for T in (10, 11)] == [2.0, 3.0]
    # integers: the staircase whatever the flag (§4.1.3)
    assert [div(T, 1, False, 0) for T in (1, 10, 11, 21, 250)] == [1, 1, 2, 3, 25]
    assert [div(T, 2, False, 0) for T in (1, 10, 11)] == [2, 2, 3]


# ---------------------------------------------------------------- saturating trace, eq 6.2-6.3
def test_saturating_trace_caps_at_the_saturation_value():
    seq, e = [], 0.0
    for t in range(1, 8):
        e = fired_trace(e, 1, t == 1, 1.0, 2.5, 10**6, True)
        seq.append(e)
    # 1, then +1 per step (decay over one step with L = 1e6 is negligible), capped at 2.5
    assert seq[0] == 1.0 and seq[1] == pytest.approx(2.0, abs=1e-5)
    assert all(v == 2.5 for v in seq[2:])
    assert fired_trace(7.0, 3, True, 1.0, 2.5, 10, False) == 1.0  # a first firing starts from 0


def test_trace_decays_between_firings_and_only_the_firing_unit_changes():
    cfg = LearnerConfig(version=1, units=2, half_life=4, decay="exact", base_eligibility=1.0, saturation=10.0)
    p = cfg.kernel_params(1)
    s = allocate(p)
    init_system(np.random.default_rng(0), p, np.array([-1.0]), np.array([1.0]), s)
    act(p, s, np.array([-0.5]), True)  # unit 0 fires at t = 1
    for _ in range(7):
        act(p, s, np.array([0.5]), True)  # unit 1 fires at t = 2..8
    assert s.elig[0] == 1.0 and s.last_t[0] == 1  # untouched since its firing (lazy update)
    act(p, s, np.array([-0.5]), True)  # t = 9: 8 steps = two half-lives later -> 1/4 + 1
    assert s.elig[0] == pytest.approx(1.25)
    assert list(s.fired[: s.counters[0]]) == [0, 1]


@pytest.mark.parametrize("L", [1, 2, 5, 6, 20, 150])
def test_half_life_approximation_against_exact_decay(L):
    for n in range(6 * L + 1):
        approx = decay(1.0, n, L, False)
        exact = decay(1.0, n, L, True)
        assert exact == pytest.approx(2.0 ** (-n / L))
        # eq 6.2-6.3 is the chord of 2^(-x) between whole half-lives: exact at multiples of L,
        # never below the exact decay and at most max (1 - x/2) 2^x - 1 = 6.15 % above it
        assert exact * (1 - 1e-12) <= approx <= exact * 1.0615
        if n % L == 0:
            assert approx == pytest.approx(exact, rel=1e-12)
        k, m = divmod(n, L)
        assert approx == pytest.approx(2.0**-k * (1 - m / (2 * L)), rel=1e-12)
    # the thesis's example: rate 0.9 has a half-life of about 6 steps
    assert 0.9**6 == pytest.approx(decay(1.0, 6, 6, True), abs=0.04)


# ---------------------------------------------------------------- eq 4.10
def test_eq_4_10_on_a_3x3_lattice():
    w = np.arange(1.0, 10.0)  # row-major: (r, c) -> 3r + c + 1
    cooperate(w, 1, 1, True, np.full(2, 3), 2, np.zeros(9), np.zeros(8, dtype=np.int64), np.zeros(9, dtype=np.int64))  # beta(1) = 1/2
    # by hand: corner (0,0) averages {1,2,4,5} = 3 -> 0.5*1 + 0.5*3 = 2; edge (0,1) averages
    # {1..6} = 3.5 -> 2.75; centre averages all nine = 5 -> 5; and so on
    np.testing.assert_allclose(w, [2.0, 2.75, 3.5, 4.25, 5.0, 5.75, 6.5, 7.25, 8.0])


def test_eq_4_10_neighbourhood_size_m_is_edge_clipped_in_3d():
    w = np.zeros(27)
    w[0] = 8.0  # corner of a 3x3x3 cube
    # T = 11: beta = 1/3
    cooperate(w, 1, 11, True, np.full(3, 3), 3, np.zeros(27), np.zeros(12, dtype=np.int64), np.zeros(27, dtype=np.int64))
    assert w[0] == pytest.approx(8.0 * 2 / 3 + (8.0 / 8) / 3)  # a corner's neighbourhood has 2*2*2 units
    assert w[13] == pytest.approx((8.0 / 27) / 3)  # the centre's has all 27
    assert w[26] == 0.0  # the far corner is not a neighbour



@pytest.mark.parametrize("dtype", [np.float64, np.int16])
def test_eq_4_10_on_the_grid_as_an_integer_is_the_sizes_arrays(dtype):
    # the trial's end passes the grid's eta as an integer (somrl.partition.som.lattice_of), a task's boxes as
    # their sizes: both forms of the one neighbourhood rule give the same weights to the last bit
    rng = np.random.default_rng(3)
    for d, eta, radius, T in [(1, 5, 2, 1), (2, 4, 1, 3), (3, 3, 1, 11), (3, 8, 2, 25), (2, 6, 7, 40)]:
        n = eta**d
        w0 = rng.integers(-30000, 30000, n).astype(dtype) if dtype is np.int16 else rng.normal(size=n)
        got, want = w0.copy(), w0.copy()
        cooperate(got, radius, T, True, eta, d, np.zeros(n, dtype), np.zeros(5 * d, dtype=np.int64),
                  np.zeros(n, dtype=np.int64))
        cooperate(want, radius, T, True, np.full(d, eta), d, np.zeros(n, dtype), np.zeros(5 * d, dtype=np.int64),
                  np.zeros(n, dtype=np.int64))
        assert got.tobytes() == want.tobytes()
        assert not np.array_equal(got, w0)  # the rule moved something

# ---------------------------------------------------------------- eq 4.5 and the lattice
def test_neighbourhood_matches_brute_force():
    rng = np.random.default_rng(0)
    for _ in range(300):
        d = int(rng.integers(1, 4))
        eta = int(rng.integers(2, 7))
        radius = int(rng.integers(0, 5))
        u = int(rng.integers(eta**d))
        labels = list(itertools.product(range(eta), repeat=d))
        expected = [i for i, lab in enumerate(labels) if max(abs(a - b) for a, b in zip(lab, labels[u])) <= radius]
        out = np.zeros(eta**d, dtype=np.int64)
        m = neighbourhood(u, radius, eta, d, np.zeros(5 * d, dtype=np.int64), out)
        assert list(out[:m]) == expected


def test_width_to_radius():
    assert [radius_of_width(w) for w in (0, 0.5, 1, 1.99, 2, 3, 4, 17.9)] == [0, 0, 0, 0, 1, 1, 2, 8]


def test_som_width_schedule():
    assert som_width(1, 10.0, 11) == 10.0
    assert som_width(6, 10.0, 11) == pytest.approx(5.0)
    assert som_width(11, 10.0, 11) == 0.0 and som_width(500, 10.0, 11) == 0.0
    assert som_width(1, 8.0, 11, True) == 8.0
    assert som_width(3, 8.0, 11, True) == pytest.approx(4.0)  # halves every (11 - 1)/5 = 2 trials
    assert som_width(10, 8.0, 11, True) == pytest.approx(8.0 / 2**4.5)
    assert som_width(11, 8.0, 11, True) == 0.0


# ---------------------------------------------------------------- eq 4.1-4.2, ties
@pytest.mark.parametrize("dtype", [np.float64, np.int32])
def test_fixed_classification_is_the_manhattan_winner_over_the_product_grid(dtype):
    rng = np.random.default_rng(1)
    # region centres and boundaries are exact (in binary floats too), so boundary points tie exactly
    lo, hi = np.array([-15, -30, 0], dtype=dtype), np.array([15, 30, 45], dtype=dtype)
    for eta in (2, 3, 5):
        in_w = np.zeros((3, eta), dtype=dtype)
        init_input_weights(np.random.default_rng(0), kind_of(FIXED), eta, lo, hi, in_w)
        labels = list(itertools.product(range(eta), repeat=3))
        grid = lo[:, None] + (np.arange(eta + 1)[None, :] / eta) * (hi - lo)[:, None]
        pts = [rng.uniform(lo, hi).astype(dtype) for _ in range(300)]
        # points exactly on region boundaries, where ties must go to the lower label
        pts += [np.array([grid[0, j], grid[1, k], grid[2, m]], dtype=dtype) for j in range(eta + 1)
                for k in range(eta + 1) for m in range(eta + 1)]
        for x in pts:
            dists = [sum(abs(in_w[i, lab[i]] - x[i]) for i in range(3)) for lab in labels]
            assert _classify(FIXED, in_w, x) == min(range(len(labels)), key=lambda u: (dists[u], u))


def test_ties_go_to_the_lowest_label():
    # direct: units 1 and 3 equally near, unit 3 first in distance order but not in label order
    in_w = np.array([[5.0, 5.0], [1.0, 0.0], [9.0, 9.0], [-1.0, 0.0]])
    assert _classify(DIRECT, in_w, np.array([0.0, 0.0])) == 1
    # indexed: each dimension's tie goes to the lower index
    in_w = np.array([[-1.0, 1.0, 3.0], [0.0, 2.0, 2.0]])
    assert _classify(INDEXED, in_w, np.array([0.0, 2.0])) == 0 * 3 + 1
    # fixed: a point on the boundary between regions 1 and 2 of [-3, 3] in thirds -> region 0|1
    in_w = np.zeros((1, 3))
    init_input_weights(np.random.default_rng(0), kind_of(FIXED), 3, np.array([-3.0]), np.array([3.0]), in_w)
    assert _classify(FIXED, in_w, np.array([-1.0])) == 0
    assert _classify(FIXED, in_w, np.array([1.0])) == 1


# ---------------------------------------------------------------- eq 4.6-4.8
def test_eq_4_6_moves_only_units_inside_the_neighbourhood():
    eta, d = 4, 2
    labels = list(itertools.product(range(eta), repeat=d))
    in_w = np.array([[float(a), float(b)] for a, b in labels])  # a tidy 4x4 map on the grid 0..3
    before = in_w.copy()
    x = np.array([0.2, 0.9])  # nearest unit (0, 1), flat 1
    log = x[None, :].copy()
    # T = 1, t_final = 4: alpha gamma = 1 * 2/4 = 0.5; W = 2 for every trial -> radius 1
    learn_partition_now(kind_of(DIRECT), eta, in_w, log, 1, 1, 4, True, 2.0, 10**6, False, 0,
                    np.zeros(5 * d, dtype=np.int64), np.zeros(eta**d, dtype=np.int64), *_index(in_w))
    for u, lab in enumerate(labels):
        if max(abs(lab[0] - 0), abs(lab[1] - 1)) <= 1:
            np.testing.assert_allclose(in_w[u], before[u] + 0.5 * (x - before[u]))
        else:
            np.testing.assert_array_equal(in_w[u], before[u])


def test_eq_4_6_alpha_and_gamma_and_success_leaves_partition_unchanged():
    in_w = np.array([[0.0, 1.0, 2.0, 3.0]])
    log = np.array([[0.0], [3.0], [1.0], [2.0], [1.5]])
    buf_i, buf_u = np.zeros(4, dtype=np.int64), np.zeros(4, dtype=np.int64)
    same = in_w.copy()
    learn_partition_now(kind_of(INDEXED), 4, same, log, 5, 3, 10, False, 0.0, 5, False, 0, buf_i, buf_u, *_NO_INDEX)  # success: f' = 0
    np.testing.assert_array_equal(same, in_w)
    learn_partition_now(kind_of(FIXED), 4, same, log, 5, 3, 10, True, 0.0, 5, False, 0, buf_i, buf_u, *_NO_INDEX)  # fixed: never learns
    np.testing.assert_array_equal(same, in_w)
    # indexed, W = 0: only each input's winner moves, by alpha(3) gamma(10) = (1/3)(2/10)
    w = np.array([[0.0, 1.0, 2.0, 3.0]])
    learn_partition_now(kind_of(INDEXED), 4, w, np.array([[1.3]]), 1, 3, 10, True, 0.0, 5, False, 0, buf_i, buf_u, *_NO_INDEX)
    np.testing.assert_allclose(w, [[0.0, 1.0 + 0.3 / 15, 2.0, 3.0]])
    # gamma is capped at 1: t_final = 1 on trial 1 moves the winner onto the input
    w = np.array([[0.0, 1.0, 2.0, 3.0]])
    learn_partition_now(kind_of(INDEXED), 4, w, np.array([[1.3]]), 1, 1, 1, True, 0.0, 5, False, 0, buf_i, buf_u, *_NO_INDEX)
    np.testing.assert_allclose(w, [[0.0, 1.3, 2.0, 3.0]])


# ---------------------------------------------------------------- the assembled system
def test_fire_on_entry_adds_eligibility_only_when_the_selection_changes():
    cfg = LearnerConfig(version=1, units=2, fire_on="entry", half_life=10**6, decay="exact", base_eligibility=1.0)
    p = cfg.kernel_params(1)
    s = allocate(p)
    init_system(np.random.default_rng(0), p, np.array([-1.0]), np.array([1.0]), s)
    for x in (-0.5, -0.5, -0.5, 0.5, -0.5):
        act(p, s, np.array([x]), True)
    assert s.elig[0] == pytest.approx(2.0, rel=1e-4) and s.elig[1] == 1.0
    every = cfg.replace(fire_on="every-step", saturation=10.0).kernel_params(1)
    s2 = allocate(every)
    init_system(np.random.default_rng(0), every, np.array([-1.0]), np.array([1.0]), s2)
    for x in (-0.5, -0.5, -0.5, 0.5, -0.5):
        act(every, s2, np.array([x]), True)
    assert s2.elig[0] == pytest.approx(4.0, rel=1e-4)


def test_cooperation_stops_after_coop_trials():
    cfg = LearnerConfig(version=2, units=3, coop_trials=2)
    p = cfg.kernel_params(2)
    s = allocate(p)
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    init_system(np.random.default_rng(0), p, lo, hi, s)
    for T in range(1, 5):
        before = s.out_w.copy()
        end_trial(p, s, False, 0.0)  # no unit fired: only cooperation can change weights
        changed = not np.array_equal(before, s.out_w)
        assert changed == (T <= 2)
    assert s.counters[4] == 4


def test_versions_are_two_switches():
    expected = {1: ("fixed", "individual"), 2: ("fixed", "cooperative"), 3: ("direct", "individual"),
                4: ("direct", "cooperative"), 5: ("indexed", "individual"), 6: ("indexed", "cooperative")}
    for v, (part, resp) in expected.items():
        c = LearnerConfig(version=v)
        assert (c.partition, c.response) == (part, resp)


@pytest.mark.parametrize("field, value, match", [
    ("version", 0, "version: must be an integer 1-6"), ("version", 7, "version"), ("units", 1, "units: must be"),
    ("half_life", 0, "half_life"), ("saturation", 5, "saturation: must be >= base_eligibility"),
    ("decay", "linear", "decay"), ("fire_on", "never", "fire_on"), ("output_init", math.nan, "output_init"),
    ("som_width_trials", 0, "som_width_trials"), ("schedule", "x", "schedule"), ("log_length", 0, "log_length"),
    ("units", 2.5, "units"), ("version", True, "version"),
])
def test_config_validation(field, value, match):
    with pytest.raises(ValueError, match=match):
        LearnerConfig(**{field: value})


def test_config_round_trip_and_unknown_field():
    c = LearnerConfig(version=3, units=7, half_life=33, decay="exact")
    assert LearnerConfig.from_dict(c.to_dict()) == c
    with pytest.raises(ValueError, match=r"config: unknown field\(s\) \['gamma'\]"):
        LearnerConfig.from_dict({"gamma": 1})


def test_direct_winner_does_not_depend_on_the_guess():
    """The guess (previous winner) only prunes the search: same winner, ties to the lowest label."""
    rng = np.random.default_rng(4)
    for _ in range(200):
        n, d = int(rng.integers(2, 40)), int(rng.integers(1, 4))
        # coarse weights make exact ties frequent
        in_w = rng.integers(-3, 4, (n, d)).astype(float)
        x = rng.integers(-3, 4, d).astype(float)
        dists = np.abs(in_w - x).sum(axis=1)
        expected = int(np.flatnonzero(dists == dists.min())[0])
        order, keys, _, _ = _index(in_w)
        for guess in [-1, *range(n)]:
            assert classify_point(kind_of(DIRECT), in_w, x, guess, order, keys, np.zeros(0), np.zeros(0, dtype=np.int64)) == expected


@pytest.mark.parametrize("dtype", [np.float64, np.int16])
def test_direct_search_equals_the_full_scan_with_ties_and_equal_weights(dtype):
    """The keyed search (sorted by weight sums, early exit) gives the full scan's winner: coarse
    weights with duplicate units and many equal distances, inputs on and between the units, every
    guess; also for keys that tie and for units whose key equals the input's."""
    rng = np.random.default_rng(11)
    for _ in range(150):
        n, d = int(rng.integers(1, 30)), int(rng.integers(1, 4))
        in_w = rng.integers(-3, 4, (n, d)).astype(dtype)
        if n > 2:
            in_w[rng.integers(n)] = in_w[rng.integers(n)]  # two units with equal weights
        order, keys, _, _ = _index(in_w)
        assert list(keys) == sorted(keys)
        pts = [rng.integers(-4, 5, d).astype(dtype) for _ in range(8)] + [in_w[int(rng.integers(n))].copy()]
        if dtype == np.float64:
            pts += [rng.uniform(-4, 4, d) for _ in range(4)]
        for x in pts:
            expected = _full_scan(in_w, x)
            for guess in (-1, 0, n - 1, int(rng.integers(n))):
                assert nearest_unit(in_w, x, guess, order, keys) == expected


@pytest.mark.parametrize("dtype", [np.float64, np.int16])
def test_certified_search_equals_the_full_scan_along_input_streams(dtype):
    """The certificate (winner, runner-up distance, reference input) skips the search only when
    the triangle inequality proves the winner unchanged: along slow and jumping input streams,
    on coarse maps with ties and duplicate units, every answer is the full scan's."""
    rng = np.random.default_rng(12)
    certified = 0
    for _ in range(60):
        n, d = int(rng.integers(1, 40)), int(rng.integers(1, 4))
        in_w = rng.integers(-6, 7, (n, d)).astype(dtype)
        if n > 2:
            in_w[rng.integers(n)] = in_w[rng.integers(n)]
        order, keys, _, _ = _index(in_w)
        cert = np.full(cert_length(d), -1, dtype=np.float64 if dtype == np.float64 else np.int64)
        x = rng.integers(-6, 7, d).astype(dtype)
        for step in range(120):
            jump = rng.random() < 0.1
            move = rng.integers(-6, 7, d) if jump else rng.integers(-1, 2, d) * (rng.random(d) < 0.3)
            x = np.clip(x + move, -7, 7).astype(dtype)
            if dtype == np.float64 and rng.random() < 0.5:
                x = x + rng.uniform(-0.5, 0.5, d)
            before = cert.copy()
            assert nearest_unit_certified(in_w, x, -1, order, keys, cert) == _full_scan(in_w, x)
            certified += before[d + 1] >= 0 and np.array_equal(before[:d + 1], cert[:d + 1]) \
                and not np.array_equal(cert[:d], x)
    assert certified > 100  # the certificate answered (without a search) often enough to be tested


@pytest.mark.parametrize("arithmetic", ["float", "integer"])
def test_eq_4_6_replay_keeps_the_search_index_exact(arithmetic):
    """Partition learning moves units while it replays a trial; the index it keeps up to date
    unit by unit must equal a fresh one, and the weights must be those of the independent
    reference learner, which finds every replayed input's winner by the full scan."""
    rng = np.random.default_rng(5)
    eta, d = 4, 3
    cfg = LearnerConfig(version=3, units=eta, arithmetic=arithmetic, word_size=16, som_width_start=5.0,
                        som_width_trials=30)
    integer = arithmetic == "integer"
    scale, dtype = (20, np.int16) if integer else (1, np.float64)
    in_w = (rng.uniform(-1, 1, (eta**d, d)) * scale).astype(dtype)
    ref = ReferenceLearner(cfg, [(-math.pi, math.pi)] * d, seed=0)
    ref.v = [[int(v) if integer else float(v) for v in row] for row in in_w]
    order, keys, rank, cert = _index(in_w)
    ibuf, units = np.zeros(5 * d, dtype=np.int64), np.zeros(eta**d, dtype=np.int64)
    for T in range(1, 25):
        # a slowly drifting stream (as a trial's inputs are) and, on some trials, large steps
        # (small T, small t_final) that move units far while the certificate holds
        n_log = int(rng.integers(1, 40))
        walk = np.cumsum(rng.uniform(-0.05, 0.05, (n_log, d)), axis=0) + rng.uniform(-0.8, 0.8, d)
        log = (np.clip(walk, -1, 1) * scale).astype(dtype)
        t_final = int(rng.choice([3, 4, n_log + 2]))
        T_eff = 1 + (T - 1) % 3 if T % 2 else T
        ref.T, ref.t, ref.trace = T_eff - 1, t_final, {}
        ref.log = [[int(v) if integer else float(v) for v in row] for row in log]
        ref.end_trial(False)
        learn_partition_now(kind_of(DIRECT), eta, in_w, log, n_log, T_eff, t_final, True, 5.0, 30, False, 0, ibuf, units,
                        order, keys, rank, cert)
        np.testing.assert_array_equal(in_w, np.array(ref.v, dtype=dtype))
        fresh = _index(in_w)
        np.testing.assert_array_equal(keys, fresh[1])
        assert cert[d + 1] == -1  # left invalid
        assert all(order[rank[u]] == u for u in range(eta**d))
        for x in log:
            assert nearest_unit(in_w, x, -1, order, keys) == _full_scan(in_w, x)
