"""The files of the emulated robot experiment and of the noise sensitivity (:mod:`somrl.runner.robot`).

:func:`write_robot_experiment` writes an experiment's block means (CSV), outcomes (npz) and what was
run with its summary (JSON); :func:`write_sensitivity` a sensitivity's points (CSV). Each file is
written atomically. The figures are the plots' (:func:`somrl.plots.curves.robot_experiment_result_figure`,
:func:`somrl.plots.curves.sensitivity_result_figures`).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from somrl.files import write_atomic

__all__ = ["write_robot_experiment", "write_sensitivity"]


def _csv(rows: list[dict], empty_fields: list[str] | None = None) -> bytes:
    buf = io.StringIO()
    fields = list(rows[0]) if rows or empty_fields is None else empty_fields
    w = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue().encode()


def write_robot_experiment(experiment, out_dir: str | Path) -> list[Path]:
    """The block means (``<name>-blocks.csv``), the outcomes (``<name>.npz``) and what was run
    (``<name>.json``, with the summary) of a :class:`~somrl.runner.robot.RobotExperiment`, written
    atomically into ``out_dir`` (created); return their paths."""
    exp = experiment
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    name = exp.name
    write_atomic(out / f"{name}-blocks.csv", _csv(exp.block_means(), ["version"]))
    paths.append(out / f"{name}-blocks.csv")
    arrays = {}
    for v in exp.robot:
        arrays[f"v{v}_robot_success"] = exp.robot[v].success
        arrays[f"v{v}_robot_lengths"] = exp.robot[v].lengths
        arrays[f"v{v}_simulation_success"] = exp.simulation[v].success
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    write_atomic(out / f"{name}.npz", buf.getvalue())
    paths.append(out / f"{name}.npz")
    meta = {"format": "somrl-robot-experiment", "seed": exp.seed, "block": exp.block,
            "task": exp.task.to_dict(), "background_task": exp.background_task.to_dict(),
            "configs": {str(v): c.to_dict() for v, c in exp.configs.items()},
            "runs": {str(v): r.runs for v, r in exp.robot.items()},
            "background_runs": {str(v): r.runs for v, r in exp.simulation.items()},
            "summary": {str(v): s for v, s in exp.summary().items()}}
    write_atomic(out / f"{name}.json", (json.dumps(meta, indent=1) + "\n").encode())
    paths.append(out / f"{name}.json")
    return paths


def write_sensitivity(sensitivity, out_dir: str | Path) -> Path:
    """Every point of a :class:`~somrl.runner.robot.Sensitivity` (``sensitivity.csv``: source,
    magnitude, version, ultimate rate and its interval), written atomically into ``out_dir``
    (created); return its path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "sensitivity.csv"
    write_atomic(path, _csv(sensitivity.rows()))
    return path
