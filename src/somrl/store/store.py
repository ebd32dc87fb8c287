"""The result store: one cell per request (a task, a method and its configuration, runs, trials
and seed), keyed by a readable prefix and a hash of the whole request.

Layout of a store folder::

    DIR/cells/small-angles-hougen-v3-u08-3f9a1c2b7d4e.npz   success bits (runs x trials, bool) and
                                                            trial lengths (int32)
    DIR/cells/small-angles-hougen-v3-u08-3f9a1c2b7d4e.json  the request, versions, wall time and the
                                                            SHA-256 of the .npz; written last

Both files are written atomically (a temporary file in the same folder, then a rename), the
.npz first. A cell is *finished* only when its .json exists, parses, and names an .npz whose
hash matches; a crash at any moment (even ``kill -9``) leaves at most an .npz without a .json
or a stray temporary file, and the cell is computed again; a cell whose files are damaged
(garbage .json, truncated .npz) is named by :meth:`ResultStore.damaged` and recomputed by the
grid with a word saying why. Two requests that differ in anything are two cells; the Chapter 5
grid is one list of requests (:func:`somrl.runner.grid.grid_requests`), and a report selects
its cells by case, size and version, refusing a store that holds two cells for one position.
A store of the first format (format 1: cells named ``caseN-uUU-vV``) is refused with the command that
converts it (:func:`upgrade`).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import platform
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from somrl.files import check_folder, write_atomic
from somrl.package import version
from somrl.peers import HOUGEN, METHODS  # the method names only; no method is imported
from somrl.tasks import get_task
from somrl.thesis import CASE_TASKS, ULTIMATE_TRIALS, CellPosition, case_of, cell_position, ultimate_rates

__all__ = ["ResultStore", "Cell", "CellRequest", "ConfigMismatch", "METHODS", "upgrade"]

FORMAT = "somrl-cell"
FORMAT_VERSION = 2
"""2: cells keyed by a hash of the whole request (task, method, config, runs, trials, seed).
1 (the first format): cells named ``caseN-uUU-vV`` after the grid position; read by :func:`upgrade`."""



class ConfigMismatch(ValueError):
    """A finished cell was computed with another request than the one asked for."""


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


@dataclass(frozen=True)
class CellRequest:
    """Everything that determines a cell's results: the task (``Task.to_dict()``), the method and
    its configuration (``"hougen"``: ``LearnerConfig.to_dict()``), runs, trials and seed."""

    task: dict
    config: dict
    runs: int
    trials: int
    seed: int
    method: str = HOUGEN

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method: must be one of {', '.join(METHODS)}, got {self.method!r}")

    @property
    def case(self) -> int:
        """The task's case in Tables 5.2-5.4 (0 for a task outside them)."""
        return int(self.task.get("case", 0))

    @property
    def units(self) -> int:
        return int(self.config["units"])

    @property
    def version(self) -> int:
        return int(self.config["version"])

    @property
    def digest(self) -> str:
        """SHA-256 of the request in canonical JSON (sorted keys, no spaces)."""
        return hashlib.sha256(_canonical(json.loads(json.dumps(self.as_dict()))).encode()).hexdigest()

    @property
    def key(self) -> str:
        """A readable prefix and 12 hex digits of :attr:`digest`: ``small-angles-hougen-v6-u08-3f9a...``
        (another method: ``small-angles-sarsa-3f9a...``)."""
        name = self.task.get('name', 'task')
        if self.method != HOUGEN:
            return f"{name}-{self.method}-{self.digest[:12]}"
        return f"{name}-{self.method}-v{self.version}-u{self.units:02d}-{self.digest[:12]}"

    @staticmethod
    def position(key: str) -> tuple[str, int, int] | None:
        """``(task name, version, units)`` from a :attr:`key` (``None`` if it is not one)."""
        m = re.fullmatch(r"(.+)-[a-z0-9]+-v(\d+)-u(\d+)-[0-9a-f]{12}", key)
        return None if m is None else (m.group(1), int(m.group(2)), int(m.group(3)))

    def as_dict(self) -> dict:
        return {"task": self.task, "method": self.method, "config": self.config, "runs": self.runs,
                "trials": self.trials, "seed": self.seed}

    @classmethod
    def from_dict(cls, d: dict) -> CellRequest:
        return cls(d["task"], d["config"], int(d["runs"]), int(d["trials"]), int(d["seed"]), d.get("method", HOUGEN))


@dataclass
class Cell:
    """A finished cell: its request, outcomes and metadata."""

    request: CellRequest
    success: np.ndarray  # (runs, trials) bool
    lengths: np.ndarray  # (runs, trials) int
    meta: dict

    def per_run_ultimate(self, last: int = ULTIMATE_TRIALS) -> np.ndarray:
        """Each run's success rate over its last ``last`` trials, percent."""
        return ultimate_rates(self.success, last)

    def ultimate_success_rate(self, last: int = ULTIMATE_TRIALS) -> float:
        return float(self.per_run_ultimate(last).mean())


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _differences(a: dict, b: dict, prefix: str = "") -> list[str]:
    out = []
    for k in sorted(set(a) | set(b)):
        va, vb = a.get(k), b.get(k)
        if isinstance(va, dict) and isinstance(vb, dict):
            out += _differences(va, vb, f"{prefix}{k}.")
        elif va != vb:
            out.append(f"{prefix}{k}: stored {va!r}, requested {vb!r}")
    return out


class ResultStore:
    """A folder of grid cells (see the module docstring)."""

    def __init__(self, root: str | Path, create: bool = True) -> None:
        self.root = Path(root)
        self.cells_dir = self.root / "cells"
        if create:
            check_folder(self.root, "out")
            check_folder(self.cells_dir, "out")  # a store copied read-only: refused before any cell is computed
            try:
                self.cells_dir.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise ValueError(f"out: cannot create {self.cells_dir} ({e.strerror})") from None
            for stray in self.cells_dir.glob(".*.tmp"):  # left by a crash mid-write
                stray.unlink(missing_ok=True)
        elif not self.cells_dir.is_dir():
            raise ValueError(f"dir: {self.root} is not a somrl result store (no cells/ folder)")
        if next(self.cells_dir.glob("case*-u*-v*.json"), None) is not None:
            raise ValueError(f"store: {self.root} is in the first format (cells named by grid position, "
                             f"format 1); `somrl upgrade-store {self.root}` converts it in place")

    def _paths(self, key: str) -> tuple[Path, Path]:
        return self.cells_dir / f"{key}.npz", self.cells_dir / f"{key}.json"

    def _inspect(self, key: str) -> tuple[str, str, dict | None]:
        """``(state, reason, meta)``: the .json is read and the .npz hashed once."""
        npz, meta_path = self._paths(key)
        if not meta_path.exists():
            return ("missing", "its .json was never written (interrupted)" if npz.exists() else "not computed",
                    None)
        try:
            meta = json.loads(meta_path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError):
            return "damaged", "its .json is not valid JSON", None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT or "request" not in meta:
            return "damaged", "its .json is not a somrl cell", None
        if meta.get("format_version") != FORMAT_VERSION:
            return ("damaged", f"its .json has format version {meta.get('format_version')!r}, not {FORMAT_VERSION}",
                    None)
        if not npz.exists():
            return "damaged", "its .npz is missing", None
        if meta.get("npz_sha256") != _sha256(npz):
            return "damaged", "its .npz does not match the checksum in its .json (truncated or changed)", None
        return "finished", "", meta

    def diagnose(self, key: str) -> tuple[str, str]:
        """``(state, reason)`` of the cell ``key``: ``"finished"``, ``"missing"`` (never written, or
        interrupted before its .json) or ``"damaged"`` (its files exist but cannot be trusted)."""
        return self._inspect(key)[:2]

    def damaged(self) -> list[tuple[str, str]]:
        """``(key, reason)`` of every cell whose files exist but cannot be read as a finished cell,
        among them a cell whose .npz has no .json (interrupted before the .json, which marks a cell
        finished, was written, or the .json was deleted): a report must not drop it unnoticed, while
        a run that resumes the store recomputes it (:meth:`diagnose` calls it missing)."""
        metas = {p.stem for p in self.cells_dir.glob("[!.]*.json")}
        arrays = {p.stem for p in self.cells_dir.glob("[!.]*.npz")}
        out = []
        for key in sorted(metas | arrays):
            if key not in metas:
                out.append((key, "its .json is missing (interrupted before it was written, or deleted)"))
                continue
            state, reason = self.diagnose(key)
            if state == "damaged":
                out.append((key, reason))
        return out

    def status(self, request: CellRequest) -> str:
        """``"finished"`` (reusable), ``"missing"`` or ``"damaged"`` (to compute; :meth:`diagnose`
        says why) — or raise :class:`ConfigMismatch`."""
        state, _, meta = self._inspect(request.key)
        if state != "finished":
            return state
        diffs = _differences(meta["request"], json.loads(json.dumps(request.as_dict())))
        if diffs:
            raise ConfigMismatch(
                f"cell {request.key}: stored results were computed with another request ({'; '.join(diffs[:3])}"
                f"{'; ...' if len(diffs) > 3 else ''}); use another store folder, or recompute the cell (overwrite)"
            )
        return "finished"

    def read(self, request: CellRequest) -> Cell:
        """The finished cell of ``request`` (a one-line error if it is not finished)."""
        state = self.status(request)
        if state != "finished":
            raise ValueError(f"store: cell {request.key} is {state} ({self.diagnose(request.key)[1]})")
        npz, meta_path = self._paths(request.key)
        with np.load(npz, allow_pickle=False) as z:
            success, lengths = np.array(z["success"]), np.array(z["lengths"])
        return Cell(request, success, lengths, json.loads(meta_path.read_text()))

    def write(self, request: CellRequest, success: np.ndarray, lengths: np.ndarray, wall_seconds: float,
              compute_seconds: float | None = None) -> None:
        """Store a computed cell: the .npz, then the .json that marks it finished.

        ``wall_seconds``: from the cell's first run's start to its last run's end;
        ``compute_seconds``: its runs' compute times summed (its cost on one core), if known."""
        import numba

        npz, meta_path = self._paths(request.key)
        meta_path.unlink(missing_ok=True)  # an old marker must not vouch for new data
        buf = io.BytesIO()
        np.savez_compressed(buf, success=np.asarray(success, dtype=np.bool_),
                            lengths=np.asarray(lengths, dtype=np.int32))
        write_atomic(npz, buf.getvalue())
        meta = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "request": request.as_dict(),
            "somrl_version": version(),
            "numpy_version": np.__version__,
            "numba_version": numba.__version__,
            "python_version": platform.python_version(),
            "machine": platform.machine(),
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "wall_seconds": wall_seconds,
            **({} if compute_seconds is None else {"compute_seconds": compute_seconds}),
            "npz_sha256": _sha256(npz),
        }
        write_atomic(meta_path, (json.dumps(meta, indent=1) + "\n").encode())

    def cells(self) -> list[Cell]:
        """Every finished cell in the store, in key order (:meth:`damaged` lists the others)."""
        out = []
        for meta_path in sorted(self.cells_dir.glob("[!.]*.json")):
            state, _, meta = self._inspect(meta_path.stem)
            if state != "finished":
                continue
            try:
                with np.load(meta_path.with_suffix(".npz"), allow_pickle=False) as z:
                    success, lengths = np.array(z["success"]), np.array(z["lengths"])
            except (OSError, ValueError, KeyError):  # a matching checksum over a file that is not ours
                continue
            out.append(Cell(CellRequest.from_dict(meta["request"]), success, lengths, meta))
        return out

    def cells_at(self, **position) -> list[Cell]:
        """The finished cells at a grid position (any of ``case``, ``units``, ``version``), one per
        position: a damaged cell there, or two cells (other requests) at one position, is refused,
        as the report refuses them (one grid per store)."""

        unknown = sorted(set(position) - set(CellPosition._fields))
        if unknown:
            raise ValueError(f"position: unknown field(s) {unknown}; allowed: {', '.join(CellPosition._fields)}")
        for k, reason in self.damaged():
            pos = CellRequest.position(k)
            if pos is None:
                continue
            where = {"case": case_of(pos[0]), "version": pos[1], "units": pos[2]}
            if all(where[f] == v for f, v in position.items()):
                raise ValueError(f"store: cell {k} is damaged ({reason}); `somrl reproduce` recomputes it")
        found = [c for c in self.cells() if all(getattr(c.request, k) == v for k, v in position.items())]
        seen: dict[tuple, str] = {}
        for c in found:
            r = c.request
            key = cell_position(r)
            if key in seen:
                raise ValueError(f"store: two cells for case {key.case}, {key.units} units, version {key.version} "
                                 f"({seen[key]} and {r.key}: other requests); one grid per store")
            seen[key] = r.key
        return found


def upgrade(root: str | Path, tasks: dict[int, tuple[dict, dict]] | None = None) -> list[tuple[str, str]]:
    """Convert a store of the first format (format 1) in place: each ``caseN-uUU-vV`` cell gets the key of
    its whole request. A format-1 request named its task by case and a summary; ``tasks`` maps a
    case to ``(Task.to_dict(), Task.summary())`` of the task it must have been [default: the
    thesis's three cases as this somrl defines them], and a cell whose stored summary differs is
    refused. Returns ``(old, new)`` names; the .npz files are renamed, not rewritten."""
    if tasks is None:
        tasks = {case: (get_task(name).to_dict(), get_task(name).summary()) for case, name in CASE_TASKS.items()}
    cells_dir = Path(root) / "cells"
    if not cells_dir.is_dir():
        raise ValueError(f"dir: {root} is not a somrl result store (no cells/ folder)")
    done = []
    for meta_path in sorted(cells_dir.glob("case*-u*-v*.json")):
        meta = json.loads(meta_path.read_text())
        old = meta["request"]
        npz = meta_path.with_suffix(".npz")
        if meta.get("format_version") != 1 or not npz.exists() or meta.get("npz_sha256") != _sha256(npz):
            raise ValueError(f"store: cell {meta_path.stem} is not a finished format-1 cell; delete it and "
                             f"recompute it with `somrl reproduce`")
        full, summary = tasks.get(int(old["case"]), (None, None))
        if full is None or json.loads(json.dumps(summary)) != old["task"]:
            raise ValueError(f"store: cell {meta_path.stem} was computed on a task that somrl no longer has "
                             f"(its summary differs); recompute it with `somrl reproduce`")
        req = CellRequest(full, old["config"], int(old["runs"]), int(old["trials"]), int(old["seed"]))
        new_npz, new_meta = cells_dir / f"{req.key}.npz", cells_dir / f"{req.key}.json"
        os.replace(npz, new_npz)
        meta.update(format_version=FORMAT_VERSION, request=req.as_dict(), upgraded_from=meta_path.stem)
        write_atomic(new_meta, (json.dumps(meta, indent=1) + "\n").encode())
        meta_path.unlink()
        done.append((meta_path.stem, req.key))
    return done
