"""Calibration studies: the open parameters and readings searched jointly against the thesis's tables.

A study is an Optuna study (TPE) in a journal file (Optuna's ``JournalFileBackend``): every
finished trial is appended to the file at once, so a study killed at any moment loses at most
the trial in progress, and the same command resumes it (the interrupted trial is run again).
One process works on a study file at a time (a lock file next to it says so).

Each trial draws a point of the search space (:mod:`somrl.calibrate.space`), runs every cell of
the study's grid (cases x units x versions) with a few runs per cell on the *screening* seed, and
scores it by the MAD from the target table (the thesis's Tables 5.2-5.4 by default) over all the
cells. The Chapter 6 claims that the cells can decide are counted as a tie-breaker. Finalists are
re-scored with more runs on a seed disjoint from the screen and from the report (seed 0).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from somrl.calibrate.journal import (
    check_study_file,
    fail_interrupted,
    interrupt,
    locked,
    make_folder,
    open_journal,
    stored_spec,
)
from somrl.calibrate.space import (
    BASELINES,
    SCOPES,
    SPACE_VERSION,
    TASK_READINGS,
    Point,
    describe,
    point_from_params,
    suggest,
)
from somrl.fields import check_integer, is_integer
from somrl.learner import LearnerConfig
from somrl.thesis import CASE_TASKS, VERSIONS, thesis_values

__all__ = ["StudySpec", "Score", "score_point", "open_study", "run_study", "rescore", "finalists",
           "importances", "report_markdown"]

STUDY_NAME = "somrl-calibration"
REPORT_SEED = 0  # the seed of docs/reproduction: never used for search or re-scoring


@dataclass(frozen=True)
class StudySpec:
    """What a study measures. Stored with the study; a study file is never reused with another."""

    cases: tuple[int, ...] = (1, 2)
    units: tuple[int, ...] = tuple(range(2, 11))
    versions: tuple[int, ...] = tuple(VERSIONS)
    runs: int = 4
    seed: int = 10_000
    target: tuple[tuple[int, int, int, float], ...] = ()  # (case, units, version, percent) per cell
    target_name: str = "thesis Tables 5.2-5.4"
    space: str = SPACE_VERSION
    fixed: tuple[tuple[str, object], ...] = ()  # search-space parameters held at one value

    def __post_init__(self) -> None:
        scope = [name for name, cases in SCOPES.items() if set(self.cases) <= set(cases)]
        if not self.cases or not scope:
            raise ValueError("cases: one study fits one parameter set: cases 1 and/or 2 (one trailer) or case 3 "
                             f"(two trailers), got {list(self.cases)}")
        if not self.units or not all(is_integer(u, plain=True) and u >= 2 for u in self.units):
            raise ValueError(f"units: must be integers >= 2, got {list(self.units)}")
        if not self.versions or not all(is_integer(v, plain=True) and v in VERSIONS for v in self.versions):
            raise ValueError(f"versions: must be among {VERSIONS[0]}-{VERSIONS[-1]} (Table 5.1), got {list(self.versions)}")
        check_integer("runs", self.runs, "an integer >= 1", lo=1, plain=True)
        check_integer("seed", self.seed, "an integer >= 0", lo=0, plain=True)
        if self.seed == REPORT_SEED:
            raise ValueError(f"seed: {REPORT_SEED} is the report's seed; a study screens on another")
        if self.fixed:
            unknown = [k for k, _ in self.fixed if k not in BASELINES[self.scope][0]]
            if unknown:
                raise ValueError(f"fix: {', '.join(unknown)}: not a parameter of the search space; allowed: "
                                 f"{', '.join(BASELINES[self.scope][0])}")
            try:
                point_from_params(BASELINES[self.scope][0] | dict(self.fixed), self.scope)
            except (ValueError, KeyError, TypeError) as e:
                names = ", ".join(k for k, _ in self.fixed)
                raise ValueError(f"fix: {names}: not a parameter of the search space, or a value outside its "
                                 f"range ({e})") from None

    @property
    def scope(self) -> str:
        return next(name for name, cases in SCOPES.items() if set(self.cases) <= set(cases))

    @property
    def cells(self) -> list[tuple[int, int, int]]:
        return [(c, u, v) for c in self.cases for u in self.units for v in self.versions]

    @property
    def target_values(self) -> dict[tuple[int, int, int], float]:
        return {(c, u, v): x for c, u, v, x in self.target}

    @classmethod
    def make(cls, cases, units, versions, runs, seed, target_csv: str | None = None,
             fixed: dict | None = None) -> StudySpec:
        """A spec whose target holds the study's cells, read from ``target_csv`` (thesis layout)."""

        try:
            values = thesis_values(target_csv)
        except ValueError as e:
            raise ValueError(f"target: {e}") from None
        cells = [(c, u, v) for c in cases for u in units for v in versions]
        missing = [k for k in cells if k not in values or not math.isfinite(values[k])]
        if missing:
            c, u, v = missing[0]
            raise ValueError(f"target: {target_csv or 'the thesis table'} has no value for case {c}, {u} units, "
                             f"version {v} ({len(missing)} cells missing)")
        return cls(tuple(cases), tuple(units), tuple(versions), runs, seed,
                   tuple((c, u, v, values[(c, u, v)]) for c, u, v in cells),
                   "thesis Tables 5.2-5.4" if target_csv is None else Path(target_csv).name,
                   fixed=tuple(sorted((fixed or {}).items())))

    def to_json(self) -> dict:
        return json.loads(json.dumps(dataclasses.asdict(self)))

    @classmethod
    def from_json(cls, data: dict) -> StudySpec:
        d = dict(data)
        for k in ("cases", "units", "versions"):
            d[k] = tuple(d[k])
        d["target"] = tuple(tuple(row) for row in d["target"])
        d["fixed"] = tuple(tuple(row) for row in d.get("fixed", ()))
        return cls(**d)


@dataclass
class Score:
    """A point's results on a set of cells."""

    mad: float
    mad_by_case: dict[int, float]
    claims_held: list[str]
    claims_decided: int
    rates: dict[tuple[int, int, int], float]

    def to_json(self) -> dict:
        return {"mad": self.mad, "mad_by_case": {str(k): v for k, v in self.mad_by_case.items()},
                "claims_held": self.claims_held, "claims_decided": self.claims_decided,
                "rates": {f"{c}-{u}-{v}": r for (c, u, v), r in self.rates.items()}}

    @classmethod
    def from_json(cls, d: dict) -> Score:
        rates = {tuple(int(x) for x in k.split("-")): r for k, r in d["rates"].items()}
        return cls(d["mad"], {int(k): v for k, v in d["mad_by_case"].items()}, list(d["claims_held"]),
                   int(d["claims_decided"]), rates)


def _task(case: int, point: Point):
    """The task of a case under a point's readings, on the task without somrl's chosen readings
    (:func:`somrl.tasks.catalogue.literal_task`): a point's task readings describe its task whole."""
    from somrl.tasks import literal_task

    task = dict(point.task)
    if case == 3 and point.two_trailer_start_angle is not None:
        task["start_angle"] = point.two_trailer_start_angle
    return literal_task(CASE_TASKS[case]).replace(**task)


def score_point(point: Point, spec: StudySpec, runs: int | None = None, seed: int | None = None,
                threads: int | None = None, progress: Callable[[int, int], None] | None = None,
                engine=None) -> Score:
    """Run every cell of ``spec`` for ``point`` and score it against the spec's target (on
    ``engine``, :mod:`somrl.runner.engines`, if given; else on ``threads`` local threads)."""
    from somrl.report.claims import check_claims
    from somrl.report.tables import mad, summarise
    from somrl.runner import run_many
    from somrl.store.store import Cell, CellRequest

    runs = spec.runs if runs is None else runs
    seed = spec.seed if seed is None else seed
    batches, keys = [], []
    for case, units, version in spec.cells:
        task = _task(case, point)
        config = LearnerConfig(version=version, units=units, **point.config)
        batches.append((task, config, runs, None, seed))
        keys.append((case, units, version))
    total = runs * len(batches)
    results = run_many(batches, threads=threads, progress=(lambda n: progress(n, total)) if progress else None,
                       engine=engine)
    target = spec.target_values
    cells = []
    for (case, units, version), (task, config, *_), res in zip(keys, batches, results):
        req = CellRequest(task.to_dict(), config.to_dict(), runs, res.trials, seed)
        cells.append(Cell(req, res.success, res.lengths, {}))
    summary = summarise(cells, target, intervals=False)
    rates = {k: s.ours for k, s in summary.items()}
    by_case = {c: mad([(rates[k], target[k]) for k in rates if k[0] == c]) for c in spec.cases}
    claims = check_claims(summary, cells, target)
    return Score(mad([(rates[k], target[k]) for k in rates]), by_case,
                 [name for name, holds, _ in claims if holds], sum(1 for _, holds, _ in claims if holds is not None),
                 rates)


# ---------------------------------------------------------------- the study file














def open_study(path: str | Path, spec: StudySpec | None = None, start: list[dict] | None = None):
    """Load the study at ``path``, or create it with ``spec``. A stored study whose spec differs
    from ``spec`` (another search space, cells, runs, seed or target) is refused. The points in
    ``start`` (parameters) are queued, ahead of the baselines of a new study."""
    import optuna

    path = check_study_file(path)
    if not (path.exists() and path.stat().st_size > 0) and spec is None:
        raise ValueError(f"study: {path} does not exist; give the cells to create it")
    make_folder(path)
    storage, exists = open_journal(path, STUDY_NAME, "calibration")
    if not exists:
        study = optuna.create_study(storage=storage, study_name=STUDY_NAME, direction="minimize",
                                    sampler=_sampler(spec, 0))
        study.set_user_attr("spec", spec.to_json())
        queued = []
        for params in [*(start or []), *BASELINES[spec.scope]]:
            params = params | dict(spec.fixed)
            if params not in queued:
                study.enqueue_trial(params)
                queued.append(params)
        return study, spec
    study = optuna.load_study(study_name=STUDY_NAME, storage=storage)
    kept = StudySpec.from_json(stored_spec(study, path, SPACE_VERSION, "search space", "searches"))
    if spec is not None and spec != kept:
        diffs = [f.name for f in dataclasses.fields(StudySpec) if getattr(spec, f.name) != getattr(kept, f.name)]
        raise ValueError(f"study: {path} measures other {', '.join(diffs)} than asked; omit those options to "
                         f"continue it, or start a new study file")
    study.sampler = _sampler(kept, len(study.trials))
    for params in start or []:
        study.enqueue_trial(params | dict(kept.fixed))
    return study, kept


def resolve_spec(path: str | Path, cases=None, units=None, versions=None, runs: int | None = None,
                 seed: int | None = None, target: str | None = None, fixed: dict | None = None) -> StudySpec | None:
    """The spec to open the study at ``path`` with: ``None`` to resume it as stored (nothing given),
    else a :class:`StudySpec` of what is given, the stored study's values (or the defaults, for a
    new study) filling in what is not. A resumed study whose stored spec differs from the one
    given is refused by :func:`open_study`; a target left out keeps the stored one (maybe a user's
    CSV)."""
    path = Path(path)
    given = [v is not None for v in (cases, units, versions, runs, seed, target)] + [bool(fixed)]
    if path.exists() and not any(given):
        return None
    stored = open_study(path, None)[1] if path.exists() else StudySpec()
    spec = StudySpec.make(stored.cases if cases is None else cases, stored.units if units is None else units,
                          stored.versions if versions is None else versions, stored.runs if runs is None else runs,
                          stored.seed if seed is None else seed, target,
                          dict(fixed) if fixed else dict(stored.fixed))
    if target is None and path.exists():
        spec = dataclasses.replace(spec, target=stored.target, target_name=stored.target_name)
    return spec




def _sampler(spec: StudySpec, n_trials: int):
    import optuna

    # multivariate TPE models the parameters jointly; the seed moves on with the study's length so
    # that a resumed study does not replay its first session's draws
    return optuna.samplers.TPESampler(seed=spec.seed + n_trials, multivariate=True, n_startup_trials=16)




def start_points(other: str | Path, scope: str) -> list[dict]:
    """The best point of the study in ``other`` as parameters of ``scope`` (parameters that scope
    has and the other study lacks take the scope's first baseline values), to queue first."""
    study, spec = open_study(other, None)
    best = best_point(study, spec)
    if best is None:
        raise ValueError(f"start-from: {other} has no finished trial")
    params = dict(study.trials[best[0]].params)
    if params.get("task_reading") not in TASK_READINGS[scope]:  # the readings of one scope's tasks only
        params.pop("task_reading", None)
    return [BASELINES[scope][0] | params]


def run_study(path: str | Path, spec: StudySpec | None, n_trials: int, threads: int | None = None,
              on_trial_start: Callable[[int], None] | None = None,
              on_runs: Callable[[int, int], None] | None = None,
              on_trial_end: Callable[[int, Score], None] | None = None,
              start: list[dict] | None = None, engine=None):
    """Add ``n_trials`` finished trials to the study at ``path`` (created with ``spec`` if new).

    A trial interrupted by a killed process is scored again before anything new is drawn; the
    points in ``start`` (parameters, e.g. from :func:`start_points`) are queued next. Ctrl-C
    raises :class:`somrl.errors.Interrupted` once the finished trials are safe in the journal (a
    new study that finished none is removed), and leaves no lock file behind.
    """
    from somrl.runner.batch import check_run_arguments

    check_integer("trials", n_trials, "an integer >= 0", lo=0)
    check_run_arguments(threads=threads)
    path = Path(path)
    new = not path.exists()
    if spec is not None and new:
        make_folder(path)
    finished = [0]
    try:
        with locked(path):
            return _run_study(path, spec, n_trials, threads, on_trial_start, on_runs, on_trial_end, start, engine,
                              finished)
    except KeyboardInterrupt:
        raise interrupt(path, new, finished[0]) from None


def _run_study(path, spec, n_trials, threads, on_trial_start, on_runs, on_trial_end, start, engine, finished):
    import optuna
    from optuna.trial import TrialState

    study, spec = open_study(path, spec, start)
    redo = fail_interrupted(study)
    for params, _ in redo[n_trials:]:  # not scored in this session: queued for a later one
        study.enqueue_trial(params)
    for k in range(n_trials):
        if k < len(redo):
            params, distributions = redo[k]
            number = len(study.trials)
            if on_trial_start:
                on_trial_start(number)
            score = score_point(point_from_params(params, spec.scope), spec, threads=threads, progress=on_runs,
                                engine=engine)
            study.add_trial(optuna.trial.create_trial(params=params, distributions=distributions, value=score.mad,
                                                      user_attrs={"screen": score.to_json(), "rerun": True}))
        else:
            if spec.fixed and not study.get_trials(deepcopy=False, states=(TrialState.WAITING,)):
                study.enqueue_trial(dict(spec.fixed))  # the sampler draws the others
            trial = study.ask()
            number = trial.number
            if on_trial_start:
                on_trial_start(number)
            score = score_point(suggest(trial, spec.scope), spec, threads=threads, progress=on_runs,
                                engine=engine)
            trial.set_user_attr("screen", score.to_json())
            study.tell(trial, score.mad)
        finished[0] += 1
        if on_trial_end:
            on_trial_end(number, score)
    return study, spec


def finalists(study, top: int) -> list:
    """The ``top`` finished trials with the lowest screening MAD."""
    from optuna.trial import TrialState

    done = [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)) if t.value is not None]
    return sorted(done, key=lambda t: (t.value, t.number))[:top]


def rescore(path: str | Path, top: int, runs: int, seed: int, threads: int | None = None,
            on_trial_start: Callable[[int], None] | None = None,
            on_runs: Callable[[int, int], None] | None = None, engine=None) -> list[tuple[int, Score]]:
    """Re-score the ``top`` best trials with ``runs`` runs per cell on ``seed`` (disjoint from the
    screen's seed and from the report's). Results are kept in the study (already re-scored
    finalists are not run again)."""
    from somrl.runner.batch import check_run_arguments

    check_integer("rescore", top, "an integer >= 0", lo=0)
    check_run_arguments(runs=runs, threads=threads)
    path = Path(path)
    try:
        with locked(path):
            return _rescore(path, top, runs, seed, threads, on_trial_start, on_runs, engine)
    except KeyboardInterrupt:
        raise interrupt(path) from None


def _rescore(path, top, runs, seed, threads, on_trial_start, on_runs, engine):
    study, spec = open_study(path, None)
    if seed in (spec.seed, REPORT_SEED):
        raise ValueError(f"seed: a re-score's must differ from the screening seed ({spec.seed}) and the report's "
                         f"({REPORT_SEED}), got {seed}")
    out = []
    for t in finalists(study, top):
        key = f"rescore:{t.number}:{runs}:{seed}"
        if key not in study.user_attrs:
            if on_trial_start:
                on_trial_start(t.number)
            score = score_point(point_from_params(t.params, spec.scope), spec, runs=runs, seed=seed,
                                threads=threads, progress=on_runs, engine=engine)
            study.set_user_attr(key, score.to_json())
        out.append((t.number, Score.from_json(study.user_attrs[key])))
    return out


def rescored(study) -> list[tuple[int, int, int, Score]]:
    """Every re-score kept in the study: ``(trial number, runs, seed, score)``."""
    out = []
    for key, value in study.user_attrs.items():
        if key.startswith("rescore:"):
            _, number, runs, seed = key.split(":")
            out.append((int(number), int(runs), int(seed), Score.from_json(value)))
    return sorted(out, key=lambda r: (r[3].mad, -len(r[3].claims_held)))


def importances(study) -> dict[str, float]:
    """Parameter importances of the screening MAD (Optuna's PED-ANOVA: which parameters separate
    the best 10 % of trials from the rest); empty before enough trials have finished."""
    import optuna
    from optuna.trial import TrialState

    done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    if len(done) < 10:
        return {}
    evaluator = optuna.importance.PedAnovaImportanceEvaluator()
    return dict(optuna.importance.get_param_importances(study, evaluator=evaluator))


def _fmt(x: float) -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"


def report_markdown(study, spec: StudySpec, top: int = 10) -> str:
    """The study as markdown: the best points, the re-scored finalists and the importances."""
    from optuna.trial import TrialState

    from somrl.runner.grid import format_int_set

    states = {s: len(study.get_trials(deepcopy=False, states=(s,))) for s in TrialState}
    lines = [f"Study `{STUDY_NAME}`, search space `{spec.space}`: cases {', '.join(map(str, spec.cases))}, "
             f"units {format_int_set(spec.units)}, versions {format_int_set(spec.versions)} "
             f"({len(spec.cells)} cells), {spec.runs} runs per cell on seed {spec.seed}, target: {spec.target_name}"
             + ("; held fixed: " + ", ".join(f"{k} = {v}" for k, v in spec.fixed) if spec.fixed else "") + ". "
             f"Trials: {states[TrialState.COMPLETE]} complete, {states[TrialState.FAIL]} failed "
             f"(interrupted and run again), {states[TrialState.RUNNING]} running.", ""]
    best = finalists(study, top)
    if best:
        cases = spec.cases
        lines += [f"### The {len(best)} best points by screening MAD", "",
                  "| trial | MAD | " + " | ".join(f"case {c}" for c in cases) + " | claims | point |",
                  "|---|---|" + "---|" * len(cases) + "---|---|"]
        for t in best:
            sc = Score.from_json(t.user_attrs["screen"])
            lines.append(f"| {t.number} | {_fmt(sc.mad)} | " + " | ".join(_fmt(sc.mad_by_case.get(c)) for c in cases)
                         + f" | {len(sc.claims_held)}/{sc.claims_decided} | {describe(point_from_params(t.params, spec.scope))} |")
        lines.append("")
    finals = rescored(study)
    if finals:
        lines += ["### Finalists re-scored on disjoint seeds", "",
                  "| trial | runs | seed | MAD | " + " | ".join(f"case {c}" for c in spec.cases)
                  + " | claims held |", "|---|---|---|---|" + "---|" * len(spec.cases) + "---|"]
        for number, runs, seed, sc in finals:
            lines.append(f"| {number} | {runs} | {seed} | **{_fmt(sc.mad)}** | "
                         + " | ".join(_fmt(sc.mad_by_case.get(c)) for c in spec.cases)
                         + f" | {len(sc.claims_held)}/{sc.claims_decided}: {'; '.join(sc.claims_held) or '–'} |")
        lines.append("")
    imp = importances(study)
    if imp:
        lines += ["### Parameter importances (PED-ANOVA, screening MAD)", "", "| parameter | importance |",
                  "|---|---|"] + [f"| {k} | {v:.3f} |" for k, v in imp.items()] + [""]
    return "\n".join(lines) + "\n"


def best_point(study, spec: StudySpec) -> tuple[int, Point, Score] | None:
    """The re-scored finalist with the lowest MAD (claims break ties), else the best screened point."""
    finals = rescored(study)
    if finals:
        number = finals[0][0]
        t = study.trials[number]
        return number, point_from_params(t.params, spec.scope), finals[0][3]
    best = finalists(study, 1)
    if not best:
        return None
    t = best[0]
    return t.number, point_from_params(t.params, spec.scope), Score.from_json(t.user_attrs["screen"])

