"""The ceiling of a task: the best sign policy over a fixed partition.

During a trial a fixed-partition system (versions 1 and 2) follows one sign per region, since its
output weights change only at the trial's end (§4.1.3, §4.3; :mod:`somrl.runner.policy`). The
start of a trial is drawn independently of that policy, so the chance that any trial succeeds is
at most ``max_pi P(success | pi)``, and so is every run's ultimate success rate (§5.1) on average:
no parameter or learner reading can take versions 1-2 above it. That maximum is the task's
**ceiling** at a size. A thesis cell of version 1 or 2 above our ceiling says that our task is not
the thesis's.

How :func:`find_ceiling` searches (every draw seeded; :class:`CeilingSearch` holds the numbers):
* **Exhaustive** when the partition has at most ``exhaustive_regions`` regions (2-4 units on one
  trailer, 2 on two): every one of the 2^regions policies is scored on the same ``screen[0]``
  starts; the best ``keep[0]`` go on to ``screen[1]`` more starts, the best ``keep[1]`` of the
  summed scores to ``confirm`` more, and the best of those is the answer. Every policy is scored;
  the screens only decide which ones get more starts.
* **Heuristic** otherwise -- a lower bound: the cross-entropy method (``restarts`` runs of
  ``iterations`` rounds: ``population`` policies drawn region by region from probabilities
  ``q``, scored on ``batch`` fresh starts each round, ``q`` moved towards the best ``elite``
  share), then greedy single flips of one region's sign on ``greedy_starts`` common starts,
  started from each restart's result and from the
  policies that ``learner_runs`` runs of versions 1 and 2 settle on (sweeps over the regions
  in label order, keeping each flip that gains, until a sweep gains nothing or after
  ``greedy_sweeps``; the candidates in parallel). The candidate that scores
  best on ``confirm`` other starts is the answer.
* **Honesty:** the answer is re-scored on ``fresh`` starts that no stage of the search used, and
  that score, with its 95 % Clopper-Pearson interval, is the ceiling reported. A heuristic's
  ceiling is a lower bound of the true one (``exhaustive`` says which).

The policies are scored by the system they describe: a version-1 system of the configuration's
arithmetic (the inputs read in its units, eq 4.1-4.2), on the task's compiled episode.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from somrl.errors import Interrupted
from somrl.fields import check_integer, check_number, is_integer
from somrl.files import write_atomic
from somrl.learner.config import LearnerConfig
from somrl.learner.presets import configure
from somrl.runner.batch import check_run_arguments, run_batch
from somrl.runner.engines import LocalEngine
from somrl.runner.policy import draw_starts, improve_policy, policy_outcomes, score_policies
from somrl.tasks import Task, get_task

__all__ = ["CeilingSearch", "Ceiling", "find_ceiling", "find_ceilings", "ceiling_config", "policy_table", "settled_signs",
           "clopper_pearson", "CeilingTable"]

# start streams of a search (SeedSequence(seed, spawn_key=(stream,))): disjoint start sets
_SCREEN, _CONFIRM, _GREEDY, _FRESH, _CEM = 1, 3, 5, 9, 1000


@dataclass(frozen=True)
class CeilingSearch:
    """The numbers of a ceiling search (see the module docstring); the defaults are ours."""

    exhaustive_regions: int = 16
    screen: tuple[int, int] = (30, 200)
    keep: tuple[int, int] = (2048, 64)
    confirm: int = 1000
    fresh: int = 5000
    restarts: int = 3
    iterations: int = 25
    population: int = 100
    batch: int = 100
    elite: float = 0.1
    smoothing: float = 0.7
    greedy_starts: int = 1000
    greedy_sweeps: int = 10
    learner_runs: int = 3

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name in ("elite", "smoothing"):  # the elite a share of the population, smoothing may be 0
                check_number(f.name, v, "a number in (0, 1)" if f.name == "elite" else "a number in [0, 1)",
                             lo=0, hi=1, lo_open=f.name == "elite", hi_open=True, plain=True)
                continue
            lo = 0 if f.name == "learner_runs" else 1
            pair = isinstance(f.default, tuple)  # screen, keep: (first, second) stage
            values = (v if isinstance(v, tuple) and len(v) == 2 else ()) if pair else (v,)
            if not values or not all(is_integer(x, plain=True) and x >= lo for x in values):
                raise ValueError(f"{f.name}: must be {'two whole numbers' if pair else 'a whole number'} >= {lo}, "
                                 f"got {v!r}")

    def to_dict(self) -> dict:
        return {f.name: list(v) if isinstance(v := getattr(self, f.name), tuple) else v
                for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, fields: dict, base: CeilingSearch | None = None) -> CeilingSearch:
        """A search from plain fields (lists for the pairs), on top of ``base`` (default: the
        defaults); an unknown field is refused, naming the allowed ones."""
        allowed = {f.name for f in dataclasses.fields(cls)}
        bad = sorted(set(fields) - allowed)
        if bad:
            raise ValueError(f"search: unknown field(s) {bad}; allowed: {', '.join(sorted(allowed))}")
        merged = (base or cls()).to_dict() | dict(fields)
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in merged.items()})

    @classmethod
    def quick(cls) -> CeilingSearch:
        """A search about eight times cheaper than the default, for screening many readings
        (``somrl ceiling --quick``; benchmarks/ceiling_readings.py)."""
        return cls(screen=(20, 100), keep=(1024, 32), confirm=400, fresh=2000, restarts=2, iterations=15,
                   population=60, batch=60, greedy_starts=400, greedy_sweeps=4, learner_runs=1)

    @classmethod
    def tiny(cls) -> CeilingSearch:
        """A search small enough for a test."""
        return cls(screen=(20, 40), keep=(64, 8), confirm=100, fresh=400, restarts=1, iterations=3, population=20,
                   batch=20, greedy_starts=100, greedy_sweeps=2, learner_runs=1)


@dataclass
class Ceiling:
    """The best sign policy found for a task at a size, and its score on fresh starts."""

    task: Task
    units: int
    config: LearnerConfig
    exhaustive: bool
    policy: np.ndarray  # uint8, one sign per region (1 = right)
    successes: int  # on the fresh starts
    starts: int
    visits: np.ndarray  # fresh trials that acted in each region
    interval: tuple[float, float]  # 95 % Clopper-Pearson, percent
    policies_scored: int
    seconds: float
    seed: int
    search: CeilingSearch = field(default_factory=CeilingSearch)
    seeds: dict = field(default_factory=dict)  # fresh scores of the learners' settled policies, percent

    @property
    def percent(self) -> float:
        return 100.0 * self.successes / self.starts

    @property
    def kind(self) -> str:
        return "exhaustive" if self.exhaustive else "lower bound"

    def to_dict(self) -> dict:
        return {
            "task": self.task.to_dict(), "units": self.units, "config": self.config.to_dict(),
            "exhaustive": self.exhaustive, "kind": self.kind, "percent": self.percent,
            "interval": list(self.interval), "successes": self.successes, "starts": self.starts,
            "policy": "".join("R" if b else "L" for b in self.policy), "visits": self.visits.tolist(),
            "policies_scored": self.policies_scored, "seconds": self.seconds, "seed": self.seed,
            "search": self.search.to_dict(), "learner_policies": self.seeds,
        }

    @classmethod
    def from_dict(cls, d: dict) -> Ceiling:
        return cls(task=Task.from_dict(d["task"]), units=int(d["units"]), config=LearnerConfig.from_dict(d["config"]),
                   exhaustive=bool(d["exhaustive"]), policy=np.array([c == "R" for c in d["policy"]], dtype=np.uint8),
                   successes=int(d["successes"]), starts=int(d["starts"]), visits=np.array(d["visits"], dtype=np.int64),
                   interval=tuple(d["interval"]), policies_scored=int(d["policies_scored"]),
                   seconds=float(d["seconds"]), seed=int(d["seed"]), search=CeilingSearch.from_dict(d["search"]),
                   seeds=dict(d.get("learner_policies", {})))


def ceiling_config(task: Task, units: int, overrides: dict | None = None) -> LearnerConfig:
    """The version-1 configuration whose partition the ceiling is over: the task's defaults
    (:func:`somrl.learner.presets.configure`: its arithmetic decides how inputs are read) at ``units``.
    Checks the request: a size of at least 2, and an exact task (the ceiling is defined on it)."""
    check_integer("units", units, "an integer >= 2", lo=2)
    if task.noise.active:
        raise ValueError(f"task: the ceiling is defined on the exact task; {task.name} has noise "
                         f"({', '.join(task.noise.active)})")
    return configure(task, 1, int(units), **(overrides or {}))


def partition_reading(config: LearnerConfig) -> dict:
    """The fields of a configuration that decide how a fixed partition reads its inputs (and so
    its ceiling): the arithmetic, and for integers the input resolution and the word size."""
    if not config.integer:
        return {"arithmetic": "float"}
    return {"arithmetic": "integer", "input_resolution": config.input_resolution, "word_size": config.word_size}


def clopper_pearson(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """The exact binomial interval of ``k`` successes in ``n``, percent."""
    from scipy.stats import beta

    a = (1.0 - level) / 2.0
    lo = 0.0 if k == 0 else float(beta.ppf(a, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1.0 - a, k + 1, n - k))
    return 100.0 * lo, 100.0 * hi


class _Scorer:
    """Scores policies on an engine's workers (threads or a cluster), in chunks."""

    def __init__(self, task: Task, config: LearnerConfig, engine) -> None:
        self.task, self.config = task.to_dict(), config.to_dict()
        self.engine = engine
        self.workers = getattr(engine, "threads", None) or (engine.n_workers() if hasattr(engine, "n_workers") else 1)
        self.scored = 0

    def score(self, policies: np.ndarray, starts: np.ndarray) -> np.ndarray:
        policies = np.ascontiguousarray(policies, dtype=np.uint8)
        self.scored += policies.shape[0]
        n = max(1, min(policies.shape[0], 4 * self.workers))
        chunks = np.array_split(np.arange(policies.shape[0]), n)
        out = self.engine.map(score_policies, [(self.task, self.config, policies[c], starts) for c in chunks])
        return np.concatenate(out) if out else np.zeros(0, dtype=np.int64)

    def outcomes(self, policy: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = max(1, min(starts.shape[0], 4 * self.workers))
        chunks = np.array_split(np.arange(starts.shape[0]), n)
        out = self.engine.map(policy_outcomes, [(self.task, self.config, policy, starts[c]) for c in chunks])
        return np.concatenate([o[0] for o in out]), np.concatenate([o[1] for o in out])

    def improve(self, candidates: list[np.ndarray], starts: np.ndarray, sweeps: int) -> list[np.ndarray]:
        out = self.engine.map(improve_policy, [(self.task, self.config, c, starts, sweeps) for c in candidates])
        return [policy for policy, _ in out]


def _top(scores: np.ndarray, k: int) -> np.ndarray:
    """Indices of the ``k`` best scores, best first, ties to the lower index."""
    order = np.lexsort((np.arange(scores.shape[0]), -scores))
    return order[:k]


def _all_policies(n: int) -> np.ndarray:
    idx = np.arange(2**n, dtype=np.int64)
    return ((idx[:, None] >> np.arange(n)) & 1).astype(np.uint8)


def _exhaustive(scorer: _Scorer, task: Task, n: int, search: CeilingSearch, seed: int) -> np.ndarray:
    policies = _all_policies(n)
    total = scorer.score(policies, draw_starts(task, search.screen[0], seed, _SCREEN))
    keep = _top(total, search.keep[0])
    policies, total = policies[keep], total[keep]
    total = total + scorer.score(policies, draw_starts(task, search.screen[1], seed, _SCREEN + 1))
    keep = _top(total, search.keep[1])
    policies = policies[keep]
    confirm = scorer.score(policies, draw_starts(task, search.confirm, seed, _CONFIRM))
    return policies[_top(confirm, 1)[0]]


def _cross_entropy(scorer: _Scorer, task: Task, n: int, search: CeilingSearch, seed: int, restart: int) -> np.ndarray:
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(_CEM, int(restart))))
    q = np.full(n, 0.5)
    n_elite = max(1, math.ceil(search.elite * search.population))
    for it in range(search.iterations):
        pop = (rng.random((search.population, n)) < q).astype(np.uint8)
        pop[0] = q > 0.5  # the current mode competes too
        scores = scorer.score(pop, draw_starts(task, search.batch, seed, _CEM + 1 + restart * 1000 + it))
        elite = pop[_top(scores, n_elite)]
        q = search.smoothing * q + (1.0 - search.smoothing) * elite.mean(axis=0)
    return (q > 0.5).astype(np.uint8)


def settled_signs(task: Task, config: LearnerConfig, runs: int, seed: int = 0) -> list[np.ndarray]:
    """The sign table (uint8 per unit, 1: steer right) that each of ``runs`` runs of ``config`` ends
    with: run ``i`` of a batch seeded with ``seed``, after the task's trials. The ceiling's starts
    and the probe's settled policies (:func:`somrl.runner.probe.settled_policies`) are these."""

    return [(run_batch(task, config, runs=1, seed=seed, first_run=i, keep_first=True, threads=1)
             .first_system.out_w > 0).astype(np.uint8) for i in range(runs)]


def _settled_policies(task: Task, units: int, search: CeilingSearch, seed: int, overrides: dict | None
                      ) -> dict[str, np.ndarray]:
    """The sign tables versions 1 and 2 end their runs with (``learner_runs`` runs each)."""
    out = {}
    for version in (1, 2):
        cfg = configure(task, version, units, **(overrides or {}))
        for i, signs in enumerate(settled_signs(task, cfg, search.learner_runs, seed)):
            out[f"v{version} run {i}"] = signs
    return out


def find_ceiling(task: str | Task, units: int, search: CeilingSearch | None = None, seed: int = 0,
                 engine=None, overrides: dict | None = None, threads: int | None = None) -> Ceiling:
    """The best sign policy of ``task``'s fixed partition at ``units`` per input, and its score
    on fresh starts (see the module docstring). ``engine``: a :mod:`somrl.runner.engines`
    engine (entered, for Dask); default, this machine's ``threads``. ``overrides``: learner
    config fields (the arithmetic the partition is read in, and the learners seeding a heuristic
    search)."""

    task = get_task(task)
    search = search or CeilingSearch()
    config = ceiling_config(task, units, overrides)
    t0 = time.perf_counter()
    scorer = _Scorer(task, config, engine or LocalEngine(threads))
    n = config.units ** task.n_inputs
    seeds: dict[str, np.ndarray] = {}
    if n <= search.exhaustive_regions:
        best = _exhaustive(scorer, task, n, search, seed)
        exhaustive = True
    else:
        exhaustive = False
        seeds = _settled_policies(task, config.units, search, seed, overrides)
        candidates = [_cross_entropy(scorer, task, n, search, seed, r) for r in range(search.restarts)]
        candidates += list(seeds.values())
        greedy = draw_starts(task, search.greedy_starts, seed, _GREEDY)
        candidates = scorer.improve(candidates, greedy, search.greedy_sweeps)
        confirm = scorer.score(np.array(candidates), draw_starts(task, search.confirm, seed, _CONFIRM))
        best = candidates[_top(confirm, 1)[0]]
    fresh = draw_starts(task, search.fresh, seed, _FRESH)
    success, visited = scorer.outcomes(best, fresh)
    seed_scores = {}
    if seeds:
        names = list(seeds)
        sc = scorer.score(np.array([seeds[k] for k in names]), fresh)
        seed_scores = {k: 100.0 * float(v) / fresh.shape[0] for k, v in zip(names, sc)}
    k = int(success.sum())
    return Ceiling(task=task, units=config.units, config=config, exhaustive=exhaustive, policy=best.astype(np.uint8),
                   successes=k, starts=fresh.shape[0], visits=visited.sum(axis=0).astype(np.int64),
                   interval=clopper_pearson(k, fresh.shape[0]), policies_scored=scorer.scored,
                   seconds=time.perf_counter() - t0, seed=int(seed), search=search, seeds=seed_scores)


def _edges(lo: float, hi: float, eta: int, unit: str = "") -> list[str]:
    w = (hi - lo) / eta
    digits = 0 if max(abs(lo), abs(hi)) >= 10 else 2
    return [f"[{lo + j * w:+.{digits}f}, {lo + (j + 1) * w:+.{digits}f}]{unit}" for j in range(eta)]


def policy_table(ceiling: Ceiling) -> str:
    """The policy as a readable table: one row per region of the second-to-last input, one column per
    region of the last (a block for each region of the inputs before them), in the units the task shows
    its inputs in (``task.display_units``); R = action 1 (the truck's right), L = action 0, ``.`` = a region no
    fresh trial acted in (its sign does not matter)."""
    task, eta = ceiling.task, ceiling.units
    shown = task.display_units
    bounds = np.array([b * scale for b, (scale, _) in zip(task.input_bounds, shown)])
    units = [f" {u}" if u else "" for _, u in shown]
    names = task.input_names
    d = task.n_inputs
    cols = _edges(*bounds[-1], eta)
    lines = []

    def block(prefix: int) -> None:
        rows = _edges(*bounds[-2], eta)
        width = max(len(c) for c in cols)
        corner = f"{names[-2]} / {names[-1]}{units[-1]}"
        lines.append(f"{corner:<22}" + " ".join(f"{c:>{width}}" for c in cols))
        for j, r in enumerate(rows):
            cells = []
            for g in range(eta):
                u = (prefix * eta + j) * eta + g
                cells.append("." if ceiling.visits[u] == 0 else ("R" if ceiling.policy[u] else "L"))
            lines.append(f"{r + units[-2]:<22}" + " ".join(f"{c:>{width}}" for c in cells))

    if d == 1:
        lines.append(" ".join("." if ceiling.visits[u] == 0 else ("R" if ceiling.policy[u] else "L")
                              for u in range(eta)))
    elif d == 2:
        block(0)
    else:
        for prefix in range(eta ** (d - 2)):
            digits, rest = [], prefix
            for _ in range(d - 2):
                digits.append(rest % eta)
                rest //= eta
            digits.reverse()
            lines.append(", ".join(f"{names[i]} {_edges(*bounds[i], eta)[k]}{units[i]}" for i, k in enumerate(digits))
                         + ":")
            block(prefix)
            lines.append("")
    return "\n".join(lines).rstrip()


class CeilingTable:
    """A folder of ceilings, one JSON file per (task, size, search, seed, config), written
    atomically as each is found: an interrupted table keeps what it finished and resumes."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ValueError(f"out: cannot create folder {folder} ({e.strerror})") from None

    @staticmethod
    def key(task: Task, units: int, search: CeilingSearch, seed: int, overrides: dict | None) -> str:
        """The file name of a ceiling: the task (without its description), the size, the search,
        the seed and how the partition reads its inputs (:func:`partition_reading`)."""
        described = {k: v for k, v in task.to_dict().items() if k != "description"}  # the task, not its blurb
        blob = json.dumps({"task": described, "units": units, "search": search.to_dict(), "seed": seed,
                           "partition": partition_reading(ceiling_config(task, units, overrides))}, sort_keys=True)
        return f"{task.name}-u{units:02d}-{hashlib.sha256(blob.encode()).hexdigest()[:12]}"

    def path(self, key: str) -> Path:
        return self.folder / f"{key}.json"

    def get(self, task: Task, units: int, search: CeilingSearch, seed: int, overrides: dict | None = None,
            engine=None, threads: int | None = None) -> tuple[Ceiling, bool]:
        """The ceiling, from the folder if it holds it, else found and written: ``(ceiling, found_now)``."""

        p = self.path(self.key(task, units, search, seed, overrides))
        if p.exists():
            try:
                return Ceiling.from_dict(json.loads(p.read_text())), False
            except (ValueError, KeyError, TypeError):
                pass  # damaged: found again
        c = find_ceiling(task, units, search, seed, engine=engine, overrides=overrides, threads=threads)
        write_atomic(p, json.dumps(c.to_dict()).encode())
        return c, True


def find_ceilings(tasks: Sequence[str | Task], units: Sequence[int], search: CeilingSearch | None = None,
                  seed: int = 0, overrides: dict | None = None, out: str | Path | None = None, engine=None,
                  threads: int | None = None,
                  on_cell: Callable[[Task, int], None] | None = None) -> list[Ceiling]:
    """The ceiling of every task at every size, tasks first (what ``somrl ceiling`` computes).

    Every request is checked before any search starts. With ``out``, the ceilings are kept in a
    :class:`CeilingTable` there, so that an interrupted call resumes with the ones it had not
    found, and Ctrl-C raises :class:`somrl.errors.Interrupted` saying how many are kept.
    ``on_cell(task, units)`` is called before each ceiling is looked up or searched for.
    """

    check_run_arguments(threads=threads, seed=seed)
    tasks = [get_task(t) for t in tasks]
    units = list(units)
    if not tasks or not units:
        raise ValueError("tasks, units: give at least one task and one size")
    search = CeilingSearch() if search is None else search
    for t in tasks:
        for u in units:
            ceiling_config(t, u, overrides)
    table = CeilingTable(out) if out is not None else None
    found = []
    try:
        for t in tasks:
            for u in units:
                if on_cell is not None:
                    on_cell(t, u)
                if table is not None:
                    found.append(table.get(t, u, search, seed, overrides, engine=engine, threads=threads)[0])
                else:
                    found.append(find_ceiling(t, u, search, seed, engine=engine, overrides=overrides,
                                              threads=threads))
    except KeyboardInterrupt:
        if table is None:
            raise

        raise Interrupted(f"{len(found)} of {len(tasks) * len(units)} ceilings are kept in {out}",
                          "resumes with the others") from None
    return found
