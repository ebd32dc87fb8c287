"""Calibration: the parameters and readings the thesis leaves open, searched jointly (Optuna); and
one tuning budget for every method of the comparison (:mod:`somrl.calibrate.tuning`)."""

from somrl.calibrate.methods import TUNED_METHODS, TUNING_SPACES
from somrl.calibrate.space import SCOPES, SPACE_VERSION, Point, point_from_params, suggest
from somrl.calibrate.study import (
    Score,
    StudySpec,
    best_point,
    importances,
    open_study,
    report_markdown,
    rescore,
    run_study,
    score_point,
)
from somrl.calibrate.tuning import TunedSetting, TuneResult, tune

__all__ = ["SPACE_VERSION", "SCOPES", "Point", "suggest", "point_from_params", "StudySpec", "Score", "score_point",
           "open_study", "run_study", "rescore", "importances", "report_markdown", "best_point",
           "TUNING_SPACES", "TUNED_METHODS", "TuneResult", "TunedSetting", "tune"]
