"""The fixed uniform partition's regions (eq 4.1-4.2 on the grid of §4.1.1): the one compiled
function, ``fixed_region``, against plain-Python readings of the definition, at the boundaries
where a reading can be off by one; version 1's regions and BOXES's and ASE/ACE's boxes are it."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest

from somrl.learner import Agent, LearnerConfig
from somrl.partition import FIXED, classify_point, fixed_centres, fixed_region, init_input_weights, kind_of
from somrl.peers import method_config
from somrl.tasks import TASKS


# ---------------------------------------------------------------- plain-Python references
def _centres_reference(lo, hi, eta, integer=False):
    """The centres of eta equal intervals of [lo, hi], computed as Python numbers: floats, or
    integers with the division truncated (C's ``/``; the numerator is positive)."""
    if integer:
        return [lo + ((2 * j + 1) * (hi - lo)) // (2 * eta) for j in range(eta)]
    return [lo + ((2 * j + 1) * (hi - lo)) / (2 * eta) for j in range(eta)]


def _nearest_reference(x, bounds, eta, integer=False):
    """Eq 4.2 per input, in plain Python: in each input the nearest centre, ties to the lower
    index, the distances the floating-point (or integer) numbers the system computes; labels
    row-major, the first input most significant."""
    label = 0
    for (lo, hi), v in zip(bounds, x):
        c = _centres_reference(lo, hi, eta, integer)
        label = label * eta + min(range(eta), key=lambda j: (abs(c[j] - v), j))
    return label


def _manhattan_reference(x, bounds, eta):
    """Eq 4.1-4.2 over all eta**d product units in exact rational arithmetic: the least
    Manhattan distance wins, ties to the lowest label (for bounds whose centres floats hold)."""
    centres = [[Fraction(c) for c in _centres_reference(lo, hi, eta)] for lo, hi in bounds]
    dists = [sum(abs(centres[i][j] - Fraction(x[i])) for i, j in enumerate(coords))
             for coords in itertools.product(range(eta), repeat=len(bounds))]
    return min(range(len(dists)), key=lambda u: (dists[u], u))


def _interval_reference(x, lo, hi, eta):
    """The interval of ``x`` among eta equal intervals of [lo, hi], in exact rational arithmetic:
    the lowest j with x <= lo + (j + 1)(hi - lo)/eta (a point on a boundary is in the lower
    interval), and the last interval beyond hi."""
    x, lo, hi = Fraction(x), Fraction(lo), Fraction(hi)
    for j in range(eta):
        if x <= lo + (j + 1) * (hi - lo) / eta:
            return j
    return eta - 1


def _flat(coords, eta):
    label = 0
    for j in coords:
        label = label * eta + j
    return label


def _region(bounds, eta, x, dtype=np.float64):
    b = np.asarray(bounds, dtype=dtype)
    centres = np.zeros((b.shape[0], eta), dtype=dtype)
    fixed_centres(b[:, 0].copy(), b[:, 1].copy(), eta, centres)
    return fixed_region(centres, np.asarray(x, dtype=dtype))


def _probes_1d(lo, hi, eta, ulps=True):
    """Values of one input that expose boundary and off-by-one mistakes: every boundary (the
    interior ones and lo, hi) and (``ulps``) the floats next to it, the centres, points beyond the
    bounds, both zeros. (Next to a boundary the distances to the two centres may round to a tie,
    e.g. for 5e-324 between -0.5 and 0.5, and the lower interval wins, as in the scan of eq 4.2.)"""
    width = (hi - lo) / eta
    edges = [lo + k * (hi - lo) / eta for k in range(eta + 1)]
    out = [-0.0, 0.0, lo - 3 * width, lo - 0.7 * width, hi + 0.7 * width, hi + 3 * width, lo - 1e3, hi + 1e3]
    for e in edges:
        out.append(e)
        if not ulps:
            continue
        out += [float(np.nextafter(e, -np.inf)), float(np.nextafter(e, np.inf)),
                float(np.nextafter(np.nextafter(e, -np.inf), -np.inf)), float(np.nextafter(np.nextafter(e, np.inf), np.inf))]
    out += [lo + (j + 0.5) * width for j in range(eta)]
    return out


# Bounds whose centres and boundaries binary floats hold exactly, so that a point on a boundary
# is exactly as far from the two centres on either side of it.
EXACT = {2: [(-1.0, 1.0), (0.0, 6.0), (-30.0, 2.0)], 3: [(-3.0, 3.0), (0.0, 3.0), (-15.0, 45.0)],
         4: [(-1.0, 1.0), (-2.0, 6.0), (0.0, 0.5)], 5: [(-5.0, 5.0), (0.0, 10.0), (-2.5, 0.0)]}
# Bounds like the tasks' (radians), whose boundaries floats round.
ROUNDED = [(-math.pi / 2, math.pi / 2), (-math.radians(25), math.radians(25)), (-0.3, 1.7), (-1.0, 1.0)]


@pytest.mark.parametrize("eta", [2, 3, 4, 5])
def test_one_input_is_in_its_interval_a_boundary_in_the_lower_one(eta):
    for lo, hi in EXACT[eta]:
        for x in _probes_1d(lo, hi, eta):  # the floats next to the boundaries: as the scan rounds
            assert _region([(lo, hi)], eta, [x]) == _nearest_reference([x], [(lo, hi)], eta), (lo, hi, eta, x)
        for x in _probes_1d(lo, hi, eta, ulps=False):  # exact distances: the exact interval
            expected = _interval_reference(x, lo, hi, eta)
            assert _region([(lo, hi)], eta, [x]) == expected, (lo, hi, eta, x)
            assert _nearest_reference([x], [(lo, hi)], eta) == expected, (lo, hi, eta, x)
            assert _manhattan_reference([x], [(lo, hi)], eta) == expected, (lo, hi, eta, x)
        # on each interior boundary, the lower of the two intervals; on lo the first, on hi the last
        for k in range(1, eta):
            assert _region([(lo, hi)], eta, [lo + k * (hi - lo) / eta]) == k - 1
        assert _region([(lo, hi)], eta, [lo]) == 0 and _region([(lo, hi)], eta, [hi]) == eta - 1
    # negative zero is zero: on [-1, 1] it is a boundary for even eta, inside the middle interval for odd
    for x in (-0.0, 0.0):
        assert _region([(-1.0, 1.0)], eta, [x]) == (eta // 2 - 1 if eta % 2 == 0 else eta // 2)


@pytest.mark.parametrize("eta", [2, 3, 4, 5, 7])
def test_rounded_boundaries_follow_the_scan_of_the_definition_bit_for_bit(eta):
    # where binary floats cannot hold a boundary, no closed form decides the points within a few
    # ulps of it as the rounded distances do; the function must (version 1's results hang on it)
    for lo, hi in ROUNDED:
        for x in _probes_1d(lo, hi, eta):
            assert _region([(lo, hi)], eta, [x]) == _nearest_reference([x], [(lo, hi)], eta), (lo, hi, eta, x)


@pytest.mark.parametrize("d", [2, 3])
def test_several_inputs_label_row_major_the_first_most_significant(d):
    rng = np.random.default_rng(d)
    for eta in (2, 3, 4, 5):
        bounds = [EXACT[eta][i % len(EXACT[eta])] for i in range(d)]
        per_input = [_probes_1d(lo, hi, eta, ulps=False) for lo, hi in bounds]
        points = [[rng.choice(p) for p in per_input] for _ in range(150 if d == 2 else 100)]
        # every combination of boundaries (interior and bounds) of the inputs
        edges = [[lo + k * (hi - lo) / eta for k in range(eta + 1)] for lo, hi in bounds]
        points += [list(c) for c in itertools.product(*edges)]
        for x in points:
            expected = _flat([_interval_reference(x[i], lo, hi, eta) for i, (lo, hi) in enumerate(bounds)], eta)
            assert _region(bounds, eta, x) == expected, (bounds, eta, x)
            assert _nearest_reference(x, bounds, eta) == expected
            if d == 2 or eta <= 3:
                assert _manhattan_reference(x, bounds, eta) == expected
        near = [_probes_1d(lo, hi, eta) for lo, hi in bounds]
        for x in [[rng.choice(p) for p in near] for _ in range(100)]:
            assert _region(bounds, eta, x) == _nearest_reference(x, bounds, eta), (bounds, eta, x)
        rounded = [ROUNDED[i] for i in range(d)]
        for x in [[rng.choice(_probes_1d(lo, hi, eta)) for lo, hi in rounded] for _ in range(100)]:
            assert _region(rounded, eta, x) == _nearest_reference(x, rounded, eta), (rounded, eta, x)


@pytest.mark.parametrize("dtype", [np.int16, np.int32])
def test_integer_centres_truncate_and_the_nearest_still_wins(dtype):
    # integer systems: inputs and centres in whole input units, the centres truncated, so the
    # regions are the nearest truncated centre's, not the equal division (e.g. x = 0 on
    # [-126, 126] in 4 is region 2: the centres are -95, -32, 31, 94)
    assert _region([(-126, 126)], 4, [0], dtype) == 2
    for lo, hi in ((-126, 126), (-63, 63), (0, 7), (-35, 34), (0, 2), (-1, 1)):
        for eta in (2, 3, 4, 5):
            for x in range(lo - 6, hi + 7):
                assert _region([(lo, hi)], eta, [x], dtype) == _nearest_reference([x], [(lo, hi)], eta, True), \
                    (lo, hi, eta, x)
    bounds = [(-126, 126), (-35, 34), (0, 7)]
    for eta in (2, 3, 5):
        rng = np.random.default_rng(eta)
        for x in rng.integers(-140, 141, size=(200, 3)):
            assert _region(bounds, eta, x, dtype) == _nearest_reference(list(map(int, x)), bounds, eta, True)


def test_far_inputs_and_version_1s_weights():
    # beyond the bounds: the end interval, far beyond too; only where every distance rounds to a
    # tie (about 2**53 widths out) does the lowest label win, as the scan of eq 4.2 has it
    assert _region([(-1.0, 1.0)], 4, [1e6]) == 3 and _region([(-1.0, 1.0)], 4, [-1e6]) == 0
    assert _region([(-1.0, 1.0)], 4, [1e20]) == _nearest_reference([1e20], [(-1.0, 1.0)], 4) == 0
    assert _region([(-1.0, 1.0)], 4, [math.inf]) == 0 and _region([(-1.0, 1.0)], 4, [math.nan]) == 0
    # version 1's weights are these centres, and its classification this function
    rng = np.random.default_rng(0)
    for dtype in (np.float64, np.int16):
        lo, hi = np.array([-15, -30, 0], dtype=dtype), np.array([15, 30, 45], dtype=dtype)
        for eta in (2, 3, 5):
            in_w, centres = np.zeros((3, eta), dtype=dtype), np.zeros((3, eta), dtype=dtype)
            init_input_weights(np.random.default_rng(0), kind_of(FIXED), eta, lo, hi, in_w)
            fixed_centres(lo, hi, eta, centres)
            np.testing.assert_array_equal(in_w, centres)
            for x in rng.uniform(-60, 60, size=(100, 3)).astype(dtype):
                got = classify_point(kind_of(FIXED), in_w, x, -1, np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int64))
                assert got == fixed_region(in_w, x)


def test_the_confirmation_finds_the_nearest_from_any_start():
    # the arithmetic start only saves comparisons: from every start the walk along the row ends
    # at the scan's answer, also across runs of equal distances (repeated integer centres,
    # far inputs whose distances round alike) that a walk stopping at the first tie would end on
    from somrl.partition.boxes import _nearest_from

    rows = [(np.array(_centres_reference(lo, hi, eta, True), dtype=np.int32), range(lo - 3, hi + 4))
            for lo, hi, eta in ((0, 2, 4), (0, 3, 5), (-1, 1, 5), (-126, 126, 4), (0, 7, 5))]
    for lo, hi in ROUNDED + EXACT[4]:
        for eta in (2, 3, 5):
            xs = _probes_1d(lo, hi, eta) + [1e17, -1e17, 3e15, -3e15, 1e300, math.inf, -math.inf]
            rows.append((np.array(_centres_reference(lo, hi, eta)), xs))
    for c, xs in rows:
        for x in xs:
            want = min(range(len(c)), key=lambda j: (abs(c[j].item() - x), j))
            for g in range(len(c)):
                assert _nearest_from(c[None, :], 0, x, g) == want, (c, x, g)
    assert all(_nearest_from(np.array([[-1.0, 0.0, 1.0]]), 0, math.nan, g) == 0 for g in range(3))
    # one interval (BOXES allows units=1), and centres all equal (an integer range of one unit)
    assert _region([(-1.0, 1.0)], 1, [0.3]) == 0 and _region([(-1.0, 1.0), (0.0, 1.0)], 1, [5.0, -2.0]) == 0
    assert [_region([(0, 1)], 4, [x], np.int16) for x in (-2, 0, 1, 3)] == [0, 0, 0, 0]


# ---------------------------------------------------------------- the peers' boxes are version 1's regions
def _boxes(method, units, lo, hi, points):
    """The boxes ``method``'s kernel classifies ``points`` into: its centres as the kernel makes
    them (``fixed_centres`` of the bounds its ``prepare`` gives), then ``fixed_region``."""
    kernel = type(method_config(method, units=units)).kernel
    assert kernel.py_func.__globals__["fixed_region"] is fixed_region  # the kernel calls this function
    assert kernel.py_func.__globals__["fixed_centres"] is fixed_centres
    centres = np.zeros((lo.shape[0], units))
    fixed_centres(lo, hi, units, centres)
    return [fixed_region(centres, np.asarray(x, dtype=np.float64)) for x in points]


def test_the_example_point_is_region_6_for_boxes_and_version_1():
    bounds = np.array([[-1.0, 1.0], [-1.0, 1.0]])
    agent = Agent(config=LearnerConfig(version=1, units=4), bounds=bounds)
    x = np.array([0.0, 0.5])  # on the boundary between intervals 1|2 and 2|3
    assert agent.units_of(x[None, :]).tolist() == [6]
    for method in ("boxes", "ase-ace"):
        assert _boxes(method, 4, bounds[:, 0], bounds[:, 1], [x]) == [6]


@pytest.mark.parametrize("units", [2, 3, 4, 5])
def test_boxes_are_version_1s_regions_at_the_boundaries(units):
    rng = np.random.default_rng(units)
    cases = [np.array([[-1.0, 1.0], [-1.0, 1.0]]), np.array(EXACT[units][:3])]
    for task in ("small-angles", "two-trailers"):  # the bounds the peers' prepare gives
        _, lo, hi = method_config("boxes", units=units).prepare(TASKS[task])
        cases.append(np.stack([lo, hi], axis=1))
    for bounds in cases:
        per_input = [_probes_1d(lo, hi, units) for lo, hi in bounds]
        points = [list(c) for c in itertools.product(*[[lo + k * (hi - lo) / units for k in range(units + 1)]
                                                      for lo, hi in bounds])]
        points += [[rng.choice(p) for p in per_input] for _ in range(300)]
        regions = Agent(config=LearnerConfig(version=1, units=units), bounds=bounds).units_of(np.array(points))
        for method in ("boxes", "ase-ace"):
            assert _boxes(method, units, bounds[:, 0].copy(), bounds[:, 1].copy(), points) == regions.tolist()


def test_version_1_integer_regions_read_quantised_inputs():
    # the integer system reads floor(x * scale) units and classifies by truncated centres
    bounds = np.array([[-math.pi / 2, math.pi / 2], [-math.radians(25), math.radians(25)]])
    cfg = LearnerConfig(version=1, units=4, arithmetic="integer")
    agent = Agent(config=cfg, bounds=bounds)
    scale = cfg.input_resolution * 180.0 / math.pi
    ib = [(round(lo * scale), round(hi * scale)) for lo, hi in bounds]
    rng = np.random.default_rng(3)
    points = rng.uniform(-1.8, 1.8, size=(300, 2)) * [1.0, 0.5]
    for x, u in zip(points, agent.units_of(points)):
        assert u == _nearest_reference([math.floor(v * scale) for v in x], ib, 4, True)


# ---------------------------------------------------------------- the threshold decoder (Barto, Sutton & Anderson 1983)
PAPER_INPUT_THRESHOLDS = [[-0.8, 0.8], [-0.5, 0.5],
                          [-math.radians(6), -math.radians(1), 0.0, math.radians(1), math.radians(6)],
                          [-math.radians(50), math.radians(50)]]


def _threshold_reference(x, rows):
    """The box of ``x`` in plain Python: in each input the number of its thresholds strictly below
    the input (a point on a threshold in the lower box); labels row-major, the first input most
    significant."""
    label = 0
    for v, row in zip(x, rows):
        label = label * (len(row) + 1) + sum(1 for t in row if t < v)
    return label


def _threshold_probes(row):
    out = [-1e9, 1e9, -0.0, 0.0, math.nan]
    for t in row:
        out += [t, float(np.nextafter(t, -np.inf)), float(np.nextafter(t, np.inf))]
    out += [(a + b) / 2 for a, b in itertools.pairwise(row)]
    return out


def test_thresholds_count_those_below_a_point_on_one_in_the_lower_box():
    from somrl.partition.boxes import threshold_region, threshold_table

    thresholds, counts = threshold_table(PAPER_INPUT_THRESHOLDS)
    assert thresholds.shape == (4, 5) and counts.tolist() == [2, 2, 5, 2]
    probes = [_threshold_probes(row) for row in PAPER_INPUT_THRESHOLDS]
    labels = set()
    for x in itertools.product(*probes):
        got = threshold_region(thresholds, counts, np.array(x))
        assert got == _threshold_reference(x, PAPER_INPUT_THRESHOLDS), x
        labels.add(got)
    assert labels == set(range(162))  # 3 x 3 x 6 x 3 boxes, each reached
    # on a threshold: the lower box (the grid's rule), the next float above: the upper one
    for k, t in enumerate(PAPER_INPUT_THRESHOLDS[2]):
        x = np.array([0.0, 0.0, t, 0.0])
        assert threshold_region(thresholds, counts, x) % 18 // 3 == k
        x[2] = np.nextafter(t, np.inf)
        assert threshold_region(thresholds, counts, x) % 18 // 3 == k + 1
    # the zero start state: x, x' and theta' in their middle boxes, theta in (-1, 0] deg
    assert threshold_region(thresholds, counts, np.zeros(4)) == 1 * 54 + 1 * 18 + 2 * 3 + 1
    assert threshold_region(thresholds, counts, np.full(4, math.nan)) == 0


def test_one_compiled_signature_serves_any_thresholds():
    from somrl.partition.boxes import threshold_region, threshold_table

    rng = np.random.default_rng(5)
    for _ in range(30):
        d = int(rng.integers(1, 5))
        rows = [sorted(set(rng.uniform(-3, 3, int(rng.integers(0, 7))).round(2).tolist())) for _ in range(d)]
        thresholds, counts = threshold_table(rows)
        for x in rng.uniform(-4, 4, size=(50, d)).round(2):  # rounded: many points on thresholds
            assert threshold_region(thresholds, counts, x) == _threshold_reference(x, rows), (rows, x)
    assert len(threshold_region.signatures) == 1


@pytest.mark.parametrize("rows,message", [
    ([[0.0, 1.0], [2.0, 1.0]], r"^widths: input 1's thresholds must increase strictly"),
    ([[0.0, 0.0]], r"^widths: input 0's thresholds must increase strictly"),
    ([[0.0, math.nan]], r"^widths: input 0's thresholds must be finite"),
    ([[-math.inf, 0.0]], r"^widths: input 0's thresholds must be finite"),
    ([[0.0, "a"]], r"^widths: must be one sequence of numbers per input"),
    ([[0.0, "1.5"]], r"^widths: must be one sequence of numbers per input"),  # a number's text is not one
    ([[False, True]], r"^widths: must be one sequence of numbers per input"),
    ([0.5], r"^widths: must be one sequence of numbers per input"),
    ([], r"^widths: must give the thresholds of at least one input"),
])
def test_bad_thresholds_name_the_field(rows, message):
    from somrl.partition.boxes import threshold_table

    with pytest.raises(ValueError, match=message):
        threshold_table(rows, "widths")


def test_the_peers_decode_through_one_function():
    from somrl.partition.boxes import (
        NO_THRESHOLDS,
        box_count,
        box_region,
        threshold_region,
        threshold_table,
    )

    rng = np.random.default_rng(2)
    bounds = np.array([[-1.0, 1.0], [-2.0, 6.0]])
    centres = np.zeros((2, 4))
    fixed_centres(bounds[:, 0].copy(), bounds[:, 1].copy(), 4, centres)
    thresholds, counts = threshold_table([[-0.5, 0.0, 0.5], [1.0]])
    assert box_count(centres, NO_THRESHOLDS[1]) == 16 and box_count(centres, counts) == 8
    for x in rng.uniform(-3, 7, size=(200, 2)).round(1):
        assert box_region(centres, *NO_THRESHOLDS, x) == fixed_region(centres, x)  # the grid, bit for bit
        assert box_region(centres, thresholds, counts, x) == threshold_region(thresholds, counts, x)
    for method in ("boxes", "ase-ace"):
        g = type(method_config(method)).kernel.py_func.__globals__
        assert g["box_region"] is box_region and g["box_count"] is box_count
