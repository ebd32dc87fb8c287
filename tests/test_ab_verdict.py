"""The speed guard's verdict (benchmarks/ab.py): faster or slower only beyond the machine's own noise."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import ab


def test_a_verdict_needs_every_round_beyond_the_noise():
    quiet = [1.0, 1.005, 0.996]  # the tree against itself: within 1 %
    assert ab.verdict([1.10, 1.08, 1.12], quiet) == "faster"
    assert ab.verdict([0.90, 0.92, 0.91], quiet) == "slower"
    assert ab.verdict([1.004, 0.998, 1.0], quiet) == "no difference (within ±1 %)"
    assert ab.verdict([1.10, 0.99, 1.12], quiet) == "not decided"  # one round within the noise
    noisy = [1.0, 1.15, 0.9]  # a busy machine: 15 % between two runs of the same code
    assert ab.verdict([1.10, 1.08, 1.12], noisy) == "no difference (within ±15 %)"
    assert ab.verdict([0.70, 0.66, 0.63], noisy) == "slower"  # beyond even that noise
    assert ab.verdict([1.02, 1.02, 1.02], [1.0, 1.0, 1.0]) == "faster"  # the floor: 1 %
    assert ab.verdict([1.009, 1.0, 0.995], [1.0, 1.0, 1.0]) == "no difference (within ±1 %)"


def test_the_busy_reading_is_the_load_beyond_the_guard(monkeypatch):
    monkeypatch.setattr(ab.os, "getloadavg", lambda: (2.5, 0.0, 0.0))
    assert ab.busy() == 1.5
    monkeypatch.setattr(ab.os, "getloadavg", lambda: (0.3, 0.0, 0.0))
    assert ab.busy() == 0.0


def test_the_count_mode_reads_each_batch_from_its_own_dump(tmp_path):
    # callgrind's dumps as --callgrind-out-file=DIR/cg.%p writes them: one per count_stop, one at the end
    (tmp_path / "cg.41").write_text("version: 1\ndesc: Trigger: Program termination\nevents: Ir\ntotals: 0\n")
    (tmp_path / "cg.41.1").write_text("version: 1\ncmd: python\ndesc: Trigger: Client Request: one-trailer-v6-6#0\n"
                                      "events: Ir\nfn=(1) ???\n0 12\nsummary: 1935591667\ntotals: 1935591667\n")
    (tmp_path / "cg.41.2").write_text("desc: Trigger: Client Request: two-trailers-v4-8#1\ntotals: 77\n")
    assert ab.read_dumps(tmp_path) == {"one-trailer-v6-6#0": 1935591667, "two-trailers-v4-8#1": 77}


def test_the_count_mode_has_a_floor_of_its_own():
    same = [1.0, 1.00002]
    assert ab.verdict([1.003, 1.004], same, ab.COUNT_FLOOR) == "faster"  # beyond 0.1 %
    assert ab.verdict([0.996], same, ab.COUNT_FLOOR) == "slower"
    assert ab.verdict([1.0004], same, ab.COUNT_FLOOR) == "no difference (within ±0.1 %)"
    assert ab.verdict([1.003], same) == "no difference (within ±1 %)"  # the timing floor


def test_the_trees_numba_cache_is_named_by_its_source(tmp_path, monkeypatch):
    # numba would hand back a caller compiled before an edit to its callee's file: the tree's side gets a cache
    # of its own for each state of its source, and the cache of an older state goes
    monkeypatch.setattr(ab, "ROOT", tmp_path)
    (tmp_path / "src" / "somrl").mkdir(parents=True)
    (tmp_path / "src" / "somrl" / "a.py").write_text("x = 1\n")
    first = ab.tree_cache(tmp_path / "src")["NUMBA_CACHE_DIR"]
    assert ab.tree_cache(tmp_path / "src")["NUMBA_CACHE_DIR"] == first
    Path(first).mkdir(parents=True)
    (tmp_path / "src" / "somrl" / "a.py").write_text("x = 2\n")
    second = ab.tree_cache(tmp_path / "src")["NUMBA_CACHE_DIR"]
    assert second != first and not Path(first).exists()
    assert ab.tree_cache(tmp_path / ".ab-cache" / "0123" / "src") == {}  # a revision keeps its own
