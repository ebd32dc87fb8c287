"""Each claim of Chapter 6 (somrl.report.claims) on crafted tables: one where it holds, one where it
does not, and one where its cells are missing."""

from types import SimpleNamespace

import numpy as np
import pytest

from somrl.report import claims
from somrl.report.tables import CellSummary
from somrl.thesis import VERSIONS


def summ(values: dict) -> dict:
    return {k: CellSummary(*k, 10, x, (x, x), None) for k, x in values.items()}


def cell(curve_percent, runs: int = 10):
    """A cell whose success rate over its runs is ``curve_percent`` at each trial (exactly, on 10 runs)."""
    curve = np.asarray(curve_percent, dtype=float)
    success = np.zeros((runs, curve.size), dtype=bool)
    for t, pct in enumerate(curve):
        success[: round(pct * runs / 100), t] = True
    return SimpleNamespace(success=success)


def test_v6_best_counts_the_sets_where_each_version_is_best_or_within_the_tolerance():
    rows = {(1, u, v): 50.0 + (10 if v == 6 else 0) for u in (2, 3) for v in VERSIONS}
    holds, detail = claims.claim_v6_best(summ(rows), {})
    assert holds is True and "over 2 complete experiment sets" in detail and "v6 2" in detail
    rows[(1, 2, 1)] = rows[(1, 3, 1)] = 70.0  # v1 best in both sets
    assert claims.claim_v6_best(summ(rows), {})[0] is False
    rows[(1, 2, 1)] = rows[(1, 3, 1)] = 60.5  # within 1 pp of v6: a tie, still v6's too
    assert claims.claim_v6_best(summ(rows), {})[0] is True
    del rows[(1, 2, 4)], rows[(1, 3, 4)]
    assert claims.claim_v6_best(summ(rows), {}) == (None, "no complete experiment set")


def test_v2_fast_asks_more_than_95_percent_over_trials_51_to_100():
    fast = {(1, u, 2): cell([0] * 50 + [100] * 50) for u in (7, 8)}
    holds, detail = claims.claim_v2_fast(fast)
    assert holds is True and "7 units: 100.0 %" in detail
    fast[(1, 8, 2)] = cell([0] * 50 + [90] * 50)
    assert claims.claim_v2_fast(fast)[0] is False
    assert claims.claim_v2_fast({})[0] is None


def test_v1_v2_learn_nothing_small_is_every_rate_below_5_percent():
    low = {(2, u, v): 4.9 for u in range(2, 6) for v in (1, 2)}
    assert claims.claim_v1v2_nothing_small(summ(low))[0] is True
    low[(2, 3, 1)] = 5.0
    assert claims.claim_v1v2_nothing_small(summ(low))[0] is False
    assert claims.claim_v1v2_nothing_small({})[0] is None


def test_direct_maps_fall_when_the_best_of_5_to_7_exceeds_the_mean_of_8_to_10_by_15():
    rows = {(2, u, v): (80.0 if u <= 7 else 60.0) for u in range(5, 11) for v in (3, 4)}
    holds, detail = claims.claim_direct_falls(summ(rows))
    assert holds is True and "drop 20.0" in detail
    rows.update({(2, u, 4): 70.0 for u in (8, 9, 10)})  # v4 drops 10 only
    assert claims.claim_direct_falls(summ(rows))[0] is False
    del rows[(2, 9, 3)], rows[(2, 8, 3)], rows[(2, 10, 3)]
    assert claims.claim_direct_falls(summ(rows))[0] is None


def test_v2_odd_even_needs_6_and_8_units_above_both_odd_neighbours():
    zigzag = {(3, u, 2): (70.0 if u % 2 == 0 else 40.0) for u in range(4, 11)}
    assert claims.claim_v2_odd_even(summ(zigzag))[0] is True
    zigzag[(3, 7, 2)] = 75.0  # 7 units above 8
    assert claims.claim_v2_odd_even(summ(zigzag))[0] is False
    del zigzag[(3, 10, 2)]
    assert claims.claim_v2_odd_even(summ(zigzag))[0] is None


def test_v4_crash_and_recovery_is_a_10_point_fall_by_trials_201_250_and_a_10_point_rise_after():
    crash = [60] * 150 + [80] * 50 + [50] * 50 + [70] * 700  # blocks: 60 60 60 80 | 50 | ... 70
    cells = {(3, u, 4): cell(crash) for u in (8, 9, 10)}
    holds, detail = claims.claim_v4_crash_recover(cells)
    assert holds is True and "201-250 50.0" in detail
    cells[(3, 9, 4)] = cell([60] * 150 + [80] * 50 + [75] * 750)  # a fall of 5 only
    assert claims.claim_v4_crash_recover(cells)[0] is False
    cells[(3, 9, 4)] = cell([60] * 150 + [80] * 50 + [50] * 750)  # falls, never recovers
    assert claims.claim_v4_crash_recover(cells)[0] is False
    assert claims.claim_v4_crash_recover({})[0] is None


@pytest.mark.parametrize("v6_drop, holds", [(0.0, True), (4.0, True), (6.0, False)])
def test_v6_smooth_is_the_smallest_sum_of_falls_from_one_size_to_the_next(v6_drop, holds):
    rows = {}
    for v in VERSIONS:  # every version but v6 falls 5 pp from 2 to 3 units; v6 falls v6_drop
        fall = v6_drop if v == 6 else 5.0
        rows.update({(1, 2, v): 50.0, (1, 3, v): 50.0 - fall, (1, 4, v): 70.0})
    got, detail = claims.claim_v6_smooth(summ(rows), {})
    assert got is holds and "case 1:" in detail
    assert claims.claim_v6_smooth(summ({k: x for k, x in rows.items() if k[1] != 4}), {})[0] is None
