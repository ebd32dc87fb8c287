"""The integer build: C semantics of the primitives, each rule in integers by hand, and words that
never overflow (or wrap exactly as two's complement when asked to)."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from reference_learner import cdiv
from somrl.arithmetic import halve, narrow_word, quantize_inputs, schedule_divisor, tdiv, uniform_value
from somrl.codes import word_range
from somrl.learner import Agent, LearnerConfig
from somrl.learner.system import allocate, end_trial, init_system, system_bounds, word_dtype
from somrl.partition import INDEXED, kind_of, learn_partition_now
from somrl.partition.som import SOM_ALPHA_FIRST, SOM_GAMMA_FIRST, SOM_JOINT, som_step
from somrl.response import cooperate, decay, fired_trace, learn_responses
from somrl.runner import run_batch
from somrl.tasks import TASKS

_tdiv = njit(lambda a, b: tdiv(a, b))
_halve = njit(lambda e, k: halve(e, k))
_narrow = njit(lambda v, lo, hi, wrap: narrow_word(v, lo, hi, wrap))
_uniform = njit(lambda u, lo, hi: uniform_value(u, lo, hi))
_divisor = njit(lambda T, first: schedule_divisor(T, first, True, 0))
_som_step = njit(lambda diff, T, t_final, form: som_step(diff, T, t_final, form))


@njit
def _quantize(x, scale, out):
    quantize_inputs(x, scale, out)
    return out


# ---------------------------------------------------------------- primitives: C semantics
def test_tdiv_truncates_toward_zero_like_c():
    for a in range(-40, 41):
        for b in (-7, -3, -2, -1, 1, 2, 3, 7, 10):
            assert _tdiv(a, b) == cdiv(a, b) == math.trunc(a / b), (a, b)
    assert _tdiv(7.0, 2) == 3.5  # floats divide exactly
    assert _tdiv(-(2**40) - 1, 2**20) == -(2**20)  # 64-bit operands


def test_halve_is_a_shift_and_frees_every_bit():
    assert [_halve(100, k) for k in range(9)] == [100, 50, 25, 12, 6, 3, 1, 0, 0]
    assert _halve(2**40, 62) == 0 and _halve(2**40, 1000) == 0
    assert _halve(3.0, 2) == 0.75


def test_inputs_read_as_the_floor_of_units():
    scale = 1.4 * 180 / math.pi
    x = np.array([0.0, 1e-9, -1e-9, math.radians(90), -math.radians(90), math.radians(-0.5), math.pi])
    out = _quantize(x, scale, np.zeros(7, dtype=np.int32))
    assert list(out) == [math.floor(v * scale) for v in x]
    assert list(out[:3]) == [0, 0, -1] and out[5] == -1  # floor, not truncation: -0.7 units -> -1
    exact = np.array([2.0, -2.0]) / scale  # whole numbers of units read as themselves (or one less by rounding)
    assert set(_quantize(exact, scale, np.zeros(2, dtype=np.int16))) <= {2, 1, -2, -3}
    assert list(_quantize(np.array([0.25, -0.5]), 1.0, np.zeros(2))) == [0.25, -0.5]  # floats pass unchanged


def test_uniform_integers_cover_every_value_of_the_range():
    u = (np.arange(7000) + 0.5) / 7000  # evenly spread over [0, 1)
    vals = [_uniform(x, -3, 3) for x in u]
    assert set(vals) == set(range(-3, 4))
    assert list(np.bincount(np.array(vals) + 3)) == [1000] * 7  # equal shares of [0, 1)
    assert _uniform(1.0 - 2**-53, 0, 4) == 4 and _uniform(0.0, 0, 4) == 0
    assert _uniform(0.5, -1.0, 1.0) == 0.0


@pytest.mark.parametrize("bits", [16, 32])
def test_words_saturate_or_wrap_at_their_limits(bits):
    lo, hi = word_range(bits)
    assert (lo, hi) == (-(2 ** (bits - 1)), 2 ** (bits - 1) - 1)
    assert _narrow(hi + 1, lo, hi, False) == hi and _narrow(lo - 5, lo, hi, False) == lo
    assert _narrow(hi + 1, lo, hi, True) == lo and _narrow(lo - 1, lo, hi, True) == hi
    assert _narrow(hi + 1 + 2**bits, lo, hi, True) == lo  # more than one turn
    for v in (lo, -1, 0, 1, hi):
        assert _narrow(v, lo, hi, False) == v == _narrow(v, lo, hi, True)
    # wrapping is what a C int of that size does
    assert _narrow(hi + 7, lo, hi, True) == int(np.array([hi + 7]).astype(f"int{bits}")[0])


def test_schedule_divisors_are_the_staircase():
    assert [_divisor(T, 1) for T in (1, 10, 11, 20, 21, 250, 251)] == [1, 1, 2, 2, 3, 25, 26]
    assert [_divisor(T, 2) for T in (1, 10, 11, 250)] == [2, 2, 3, 26]


# ---------------------------------------------------------------- each rule in integers, by hand
def test_eq_6_2_and_6_3_in_integers():
    # e = 100, L = 10: n = 25 -> 100 >> 2 = 25, then 25 - 25 * 5 div 20 = 25 - 6 = 19
    assert decay(100, 25, 10, False) == 19
    assert decay(100, 0, 10, False) == 100
    assert decay(100, 3, 10, False) == 100 - 300 // 20  # within a half-life: no shift
    assert decay(1, 10, 10, False) == 0  # a base of 1 is gone after one half-life
    assert decay(100, 20, 10, True) == 25  # exact decay, truncated
    for e in (1, 7, 64, 1000, 32767):
        for n in range(0, 200, 7):
            expected = (e >> (n // 10)) - cdiv((e >> (n // 10)) * (n % 10), 20)
            assert decay(e, n, 10, False) == expected


def test_saturating_trace_in_integers():
    e, seq = 0, []
    for t in range(6):
        e = fired_trace(e, 1, t == 0, 16, 40, 1000, False)
        seq.append(int(e))
    assert seq == [16, 32, 40, 40, 40, 40]


def _learn_int(w, e, T, success, sign_zero=0, bits=32, wrap=False):
    dt = np.int16 if bits == 16 else np.int32
    out_w, elig = np.array([w], dtype=dt), np.array([e], dtype=dt)
    lo, hi = word_range(bits)
    f = 1 if success else -1  # the task's critic (somrl.response.critic)
    learn_responses(out_w, elig, np.array([0]), np.array([0]), 1, 0, T, f, 1, False, 10, False, True,
                    sign_zero, lo, hi, wrap)
    return int(out_w[0])


def test_eq_4_3_in_integers():
    assert _learn_int(5, 7, 1, False) == -2  # sign(5)(5 - 7) flips the sign
    assert _learn_int(5, 7, 11, False) == 2  # e sigma = 7 div 2 = 3
    assert _learn_int(-5, 7, 21, True) == -7  # 7 div 3 = 2
    assert _learn_int(3, 1, 11, False) == 3  # 1 div 2 = 0: a small eligibility no longer learns
    assert _learn_int(0, 4, 1, True) == -4 and _learn_int(0, 4, 1, False) == 4  # sign(0) = -1
    assert _learn_int(0, 4, 1, True, sign_zero=1) == 0  # sign(0) = 0: a zero weight stays 0
    assert _learn_int(0, 4, 1, False, sign_zero=1) == 0
    assert _learn_int(0, 4, 1, True, sign_zero=2) == 4 and _learn_int(0, 4, 1, False, sign_zero=2) == -4  # +1
    assert _learn_int(3, 3, 1, False) == 0  # a weight can reach exactly 0 ...
    assert _learn_int(-3, 3, 1, False) == 0


def test_eq_4_3_at_the_ends_of_a_16_bit_word():
    lo, hi = word_range(16)
    assert _learn_int(hi - 1, 100, 1, True, bits=16) == hi  # saturates
    assert _learn_int(lo + 1, 100, 1, True, bits=16) == lo
    assert _learn_int(hi - 1, 100, 1, True, bits=16, wrap=True) == lo + 98  # wraps, flipping the action
    assert _learn_int(lo, 30000, 1, False, bits=16) == lo + 30000  # no negation of the most negative word


def test_eq_4_10_in_integers_on_a_3x3_lattice():
    w = np.array([1, 2, 3, 4, 5, 6, 7, 8, 9], dtype=np.int32)
    old = w.copy()
    cooperate(w, 1, 1, True, np.full(2, 3), 2, np.zeros(9, dtype=np.int64), np.zeros(8, dtype=np.int64), np.zeros(9, dtype=np.int64))
    # corner (0,0): neighbourhood {1, 2, 4, 5}, sum 12, mean 12 div 4 = 3; D = 2: (1*1 + 3) div 2 = 2
    # edge (0,1): {1..6} sum 21 div 6 = 3; (2 + 3) div 2 = 2; centre: 45 div 9 = 5; (5 + 5) div 2 = 5
    hood = {0: [0, 1, 3, 4], 1: [0, 1, 2, 3, 4, 5], 4: list(range(9)), 8: [4, 5, 7, 8]}
    for i, members in hood.items():
        assert w[i] == cdiv(old[i] + cdiv(int(old[members].sum()), len(members)), 2)
    assert list(w[[0, 1, 4]]) == [2, 2, 5]
    neg = -np.array([1, 2, 3, 4, 5, 6, 7, 8, 9], dtype=np.int32)
    cooperate(neg, 1, 1, True, np.full(2, 3), 2, np.zeros(9, dtype=np.int64), np.zeros(8, dtype=np.int64), np.zeros(9, dtype=np.int64))
    assert list(neg[[0, 1, 4]]) == [-2, -2, -5]  # truncation toward zero is symmetric


def test_eq_4_6_integer_forms():
    # where the factor 2 comes after a truncation the forms differ: x - v = 7, T = 3, t_final = 4
    assert _som_step(7, 3, 4, SOM_JOINT) == cdiv(14, 12) == 1
    assert _som_step(7, 3, 4, SOM_ALPHA_FIRST) == cdiv(2 * cdiv(7, 3), 4) == 1
    assert _som_step(7, 3, 4, SOM_GAMMA_FIRST) == cdiv(2 * cdiv(7, 4), 3) == 0
    diffs = [(d, T, n) for d in range(-60, 61) for T in (1, 2, 3, 5) for n in (3, 4, 7, 9)]
    forms = {f: [_som_step(d, T, n, f) for d, T, n in diffs] for f in (SOM_JOINT, SOM_ALPHA_FIRST, SOM_GAMMA_FIRST)}
    assert forms[SOM_JOINT] == [cdiv(2 * d, T * n) for d, T, n in diffs]
    assert forms[SOM_ALPHA_FIRST] == [cdiv(2 * cdiv(d, T), n) for d, T, n in diffs]
    assert forms[SOM_GAMMA_FIRST] == [cdiv(2 * cdiv(d, n), T) for d, T, n in diffs]
    assert len({tuple(v) for v in forms.values()}) == 3  # three different rules
    # nested truncating divisions compose: (2(x - v) div t_final) div T is the joint form
    assert forms[SOM_JOINT] == [cdiv(cdiv(2 * d, n), T) for d, T, n in diffs]
    assert _som_step(-9, 2, 1, SOM_JOINT) == -4 and _som_step(-9, 2, 2, SOM_ALPHA_FIRST) == -4  # gamma <= 1
    assert _som_step(7.0, 2, 7, SOM_GAMMA_FIRST) == pytest.approx(1.0)  # floats: all forms agree


def test_integer_maps_freeze_once_the_divisor_exceeds_twice_the_distance():
    w = np.array([[0, 100, 200]], dtype=np.int32)
    log = np.array([[40]], dtype=np.int32)
    bufs = (np.zeros(4, dtype=np.int64), np.zeros(3, dtype=np.int64), np.zeros(0, dtype=np.int64),
            np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
    learn_partition_now(kind_of(INDEXED), 3, w, log, 1, 1, 80, True, 0.0, 2, False, SOM_JOINT, *bufs)  # 80 div 80 = 1
    assert list(w[0]) == [1, 100, 200]
    learn_partition_now(kind_of(INDEXED), 3, w, log, 1, 2, 80, True, 0.0, 2, False, SOM_JOINT, *bufs)  # 78 div 160 = 0
    assert list(w[0]) == [1, 100, 200]


# ---------------------------------------------------------------- configuration
@pytest.mark.parametrize("changes, match", [
    ({"arithmetic": "fixedpoint"}, "arithmetic: must be one of 'float', 'integer', got 'fixedpoint'"),
    ({"input_resolution": 0}, r"input_resolution: must be a finite number > 0 \(input units per degree\), got 0"),
    ({"arithmetic": "integer", "saturation": 4000.5}, "saturation: must be a whole number with arithmetic='integer'"),
    ({"arithmetic": "integer", "word_size": 16, "saturation": 40000},
     r"saturation: must lie in 1-32767 \(<= 32767, the largest 16-bit word\)"),
    ({"arithmetic": "integer", "word_size": 16, "output_init": 33000}, "output_init: must lie in 1-32767"),
    ({"arithmetic": "integer", "word_size": 16, "input_resolution": 200.0},
     "input_resolution: 180 deg must read as at most 32767 units"),
    ({"arithmetic": "integer", "schedule": "smooth"}, "schedule: integer systems divide by 1 \\+ \\(T-1\\) div 10"),
    ({"word_size": 8}, "word_size: must be one of 16, 32, got 8"),
    ({"overflow": "ignore"}, "overflow: must be one of 'saturate', 'wrap'"),
    ({"sign_zero": 0}, "sign_zero: must be one of"),
    ({"som_update": "alpha"}, "som_update: must be one of"),
])
def test_integer_config_errors_name_the_field_and_the_limit(changes, match):
    with pytest.raises(ValueError, match=match):
        LearnerConfig(**changes)


def test_integer_configs_take_whole_floats_and_use_words():
    c = LearnerConfig(arithmetic="integer", saturation=4000.0, word_size=16)
    p = c.kernel_params(2)
    assert p.saturation == 4000 and isinstance(p.saturation, int) and p.integer
    assert word_dtype(p) == np.int16 and word_dtype(LearnerConfig(arithmetic="integer").kernel_params(2)) == np.int32
    s = allocate(p)
    assert s.out_w.dtype == s.elig.dtype == s.in_w.dtype == s.log.dtype == np.int16
    lo, hi = system_bounds(p, np.array([-math.pi / 2]), np.array([math.pi / 2]))
    assert (int(lo[0]), int(hi[0])) == (-126, 126)  # 90 deg at 1.4 units per degree
    with pytest.raises(ValueError, match="input_resolution"):
        system_bounds(LearnerConfig(arithmetic="integer", input_resolution=0.001).kernel_params(1),
                      np.array([-0.001]), np.array([0.001]))


# ---------------------------------------------------------------- no overflow at the extremes
@pytest.mark.slow
@settings(max_examples=15, deadline=None)
@given(version=st.integers(1, 6), bits=st.sampled_from([16, 32]), units=st.sampled_from([2, 3, 10]),
       base=st.integers(1, 2000), sat_over=st.integers(0, 30000), init=st.integers(1, 32767),
       wrap=st.booleans(), seed=st.integers(0, 2**31))
def test_no_word_ever_leaves_its_range(version, bits, units, base, sat_over, init, wrap, seed):
    """Extreme inputs (the ends of every range, exactly +-180 deg), the longest trials (5000 steps in
    one unit, so the trace saturates) and long runs of successes, on the largest networks
    (10 units, three inputs): every stored word stays inside its range; saturating words stop at
    the limit, and eq 4.3's growth per trial never exceeds the saturation."""
    hi_word = word_range(bits)[1]
    cfg = LearnerConfig(version=version, units=units, arithmetic="integer", word_size=bits,
                        overflow="wrap" if wrap else "saturate", base_eligibility=min(base, 2000),
                        saturation=min(hi_word, base + sat_over), output_init=min(init, hi_word),
                        input_resolution=(hi_word - 1) / 180.0 if bits == 16 else 1000.0, half_life=50)
    d = 3
    bounds = [(-math.pi, math.pi)] * d
    agent = Agent(config=cfg, bounds=bounds, seed=seed)
    lo, hi = word_range(bits)
    rng = np.random.default_rng(seed)
    extremes = np.array([-math.pi, math.pi, 0.0, -1e-12, math.pi - 1e-12])
    for trial in range(30):
        before = agent.system.out_w.astype(np.int64)
        steps = 5000 if trial % 10 == 0 else int(rng.integers(1, 300))
        x = rng.choice(extremes, size=d)
        for t in range(steps):
            if t % 97 == 0:
                x = rng.choice(extremes, size=d)
            agent.act(x)
        agent.end_trial(trial % 7 != 3)
        s = agent.system
        for arr in (s.out_w, s.elig, s.in_w):
            assert arr.dtype == np.dtype(f"int{bits}")
            assert lo <= int(arr.min()) and int(arr.max()) <= hi
        assert int(s.in_w.min()) >= math.floor(-math.pi * cfg.kernel_params(d).input_scale) - 1
        if not wrap and not cfg.cooperative:
            growth = np.abs(s.out_w.astype(np.int64)) - np.abs(before)
            assert growth.max() <= cfg.saturation


def test_a_rewarded_16_bit_weight_wraps_or_saturates_as_configured():
    """Eq 4.3 lets a weight rewarded trial after trial grow; with 16-bit words and a large
    saturation it reaches the word's end within a few trials: it saturates by default, and wraps
    (turning its action around) only when asked to."""
    out = {}
    for overflow in ("saturate", "wrap"):
        cfg = LearnerConfig(version=1, units=2, arithmetic="integer", word_size=16, overflow=overflow,
                            base_eligibility=8000, saturation=8000, output_init=1, half_life=1000)
        agent = Agent(config=cfg, bounds=[(-1.0, 1.0)], seed=0)
        history = []
        for _ in range(8):
            agent.act([0.5])
            agent.end_trial(True)
            history.append(int(agent.system.out_w[1]))
        out[overflow] = history
    sat = out["saturate"]
    assert sat[-1] in (32767, -32768) and all(abs(a) <= abs(b) for a, b in itertools.pairwise(sat))
    assert any(np.sign(a) != np.sign(b) for a, b in zip(out["wrap"], out["wrap"][1:]))  # the sign flipped


def test_integer_batches_are_deterministic_and_thread_independent():
    cfg = LearnerConfig(version=6, units=5, arithmetic="integer", input_resolution=4.0)
    a = run_batch("small-angles", cfg, runs=4, trials=30, seed=3, threads=1)
    b = run_batch("small-angles", cfg, runs=4, trials=30, seed=3, threads=2)
    np.testing.assert_array_equal(a.success, b.success)
    np.testing.assert_array_equal(a.lengths, b.lengths)


def test_integer_system_learns_the_small_angle_task():
    """A sanity check of the whole integer build (not a calibration): v6 at 6 units learns case 1."""
    cfg = LearnerConfig(version=6, units=6, arithmetic="integer", input_resolution=8.0, base_eligibility=64,
                        saturation=256, output_init=6)
    r = run_batch(TASKS["small-angles"], cfg, runs=6, trials=300, seed=5)
    first, last = r.success[:, :50].mean(), r.success[:, -50:].mean()
    assert last > first + 0.2 and last > 0.6


def test_end_trial_keeps_counters_and_trials_in_integer_systems():
    cfg = LearnerConfig(version=4, units=3, arithmetic="integer")
    p = cfg.kernel_params(2)
    s = allocate(p)
    lo, hi = system_bounds(p, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    init_system(np.random.default_rng(0), p, lo, hi, s)
    assert np.all(np.abs(s.out_w) <= cfg.output_init) and s.out_w.dtype == np.int32
    end_trial(p, s, False, 0.0)
    assert s.counters[4] == 1
