"""The result store of the Chapter 5 grid: one cell per (case, units, version).

Layout of a store folder::

    DIR/cells/case1-u08-v3.npz    success bits (runs x trials, bool) and trial lengths (int32)
    DIR/cells/case1-u08-v3.json   the request (task, config, runs, trials, seed), versions,
                                  wall time and the SHA-256 of the .npz; written last

Both files are written atomically (a temporary file in the same folder, then a rename), the
.npz first. A cell is *finished* only when its .json exists, parses, and names an .npz whose
hash matches; a crash at any moment (even ``kill -9``) leaves at most an .npz without a .json
or a stray temporary file, and the cell is computed again; a cell whose files are damaged
(garbage .json, truncated .npz) is named by :meth:`ResultStore.damaged` and recomputed by the
grid with a word saying why. A finished cell whose stored
request differs from the one asked for is never reused silently: :class:`ConfigMismatch`.
"""

from __future__ import annotations

import hashlib
import io
import json
import platform
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from somrl.files import write_atomic
from somrl.thesis import ULTIMATE_TRIALS, ultimate_rates

__all__ = ["ResultStore", "Cell", "CellRequest", "ConfigMismatch"]

FORMAT = "somrl-cell"
FORMAT_VERSION = 1


class ConfigMismatch(ValueError):
    """A finished cell was computed with another request than the one asked for."""


@dataclass(frozen=True)
class CellRequest:
    """Everything that determines a cell's results."""

    case: int
    task: dict  # Task.summary()
    config: dict  # LearnerConfig.to_dict()
    runs: int
    trials: int
    seed: int

    @property
    def units(self) -> int:
        return int(self.config["units"])

    @property
    def version(self) -> int:
        return int(self.config["version"])

    @property
    def key(self) -> str:
        return cell_key(self.case, self.units, self.version)

    def as_dict(self) -> dict:
        return {"case": self.case, "task": self.task, "config": self.config, "runs": self.runs,
                "trials": self.trials, "seed": self.seed}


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


def cell_key(case: int, units: int, version: int) -> str:
    """The file name of a cell: ``case1-u08-v3``."""
    return f"case{case}-u{units:02d}-v{version}"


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
            if self.root.exists() and not self.root.is_dir():
                raise ValueError(f"out: {self.root} exists and is not a folder")
            self.cells_dir.mkdir(parents=True, exist_ok=True)
            for stray in self.cells_dir.glob(".*.tmp"):  # left by a crash mid-write
                stray.unlink(missing_ok=True)
        elif not self.cells_dir.is_dir():
            raise ValueError(f"dir: {self.root} is not a somrl result store (no cells/ folder)")

    def _paths(self, key: str) -> tuple[Path, Path]:
        return self.cells_dir / f"{key}.npz", self.cells_dir / f"{key}.json"

    def diagnose(self, key: str) -> tuple[str, str]:
        """``(state, reason)`` of the cell ``key``: ``"finished"``, ``"missing"`` (never written, or
        interrupted before its .json) or ``"damaged"`` (its files exist but cannot be trusted)."""
        npz, meta_path = self._paths(key)
        if not meta_path.exists():
            return ("missing", "its .json was never written (interrupted)" if npz.exists() else "not computed")
        try:
            meta = json.loads(meta_path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError):
            return "damaged", "its .json is not valid JSON"
        if not isinstance(meta, dict) or meta.get("format") != FORMAT or "request" not in meta:
            return "damaged", "its .json is not a somrl cell"
        if not npz.exists():
            return "damaged", "its .npz is missing"
        if meta.get("npz_sha256") != _sha256(npz):
            return "damaged", "its .npz does not match the checksum in its .json (truncated or changed)"
        return "finished", ""

    def damaged(self) -> list[tuple[str, str]]:
        """``(key, reason)`` of every cell whose files exist but cannot be read as a finished cell."""
        keys = sorted({p.stem for p in self.cells_dir.glob("case*-u*-v*.json")})
        out = []
        for key in keys:
            state, reason = self.diagnose(key)
            if state == "damaged":
                out.append((key, reason))
        return out

    def status(self, request: CellRequest) -> str:
        """``"finished"`` (reusable), ``"missing"`` or ``"damaged"`` (to compute; :meth:`diagnose`
        says why) — or raise :class:`ConfigMismatch`."""
        state, _ = self.diagnose(request.key)
        if state != "finished":
            return state
        meta = self._read_meta(self._paths(request.key)[1])
        diffs = _differences(meta["request"], json.loads(json.dumps(request.as_dict())))
        if diffs:
            raise ConfigMismatch(
                f"cell {request.key}: stored results were computed with another request ({'; '.join(diffs[:3])}"
                f"{'; ...' if len(diffs) > 3 else ''}); use another --out folder or --overwrite"
            )
        return "finished"

    @staticmethod
    def _read_meta(path: Path) -> dict | None:
        try:
            meta = json.loads(path.read_text())
        except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
            return None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT or "request" not in meta:
            return None
        return meta

    def write(self, request: CellRequest, success: np.ndarray, lengths: np.ndarray, wall_seconds: float) -> None:
        """Store a computed cell: the .npz, then the .json that marks it finished."""
        import numba

        from somrl import __version__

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
            "somrl_version": __version__,
            "numpy_version": np.__version__,
            "numba_version": numba.__version__,
            "python_version": platform.python_version(),
            "machine": platform.machine(),
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "wall_seconds": wall_seconds,
            "npz_sha256": _sha256(npz),
        }
        write_atomic(meta_path, (json.dumps(meta, indent=1) + "\n").encode())

    def cells(self) -> list[Cell]:
        """Every finished cell in the store, in key order (:meth:`damaged` lists the others)."""
        out = []
        for meta_path in sorted(self.cells_dir.glob("case*-u*-v*.json")):
            if self.diagnose(meta_path.stem)[0] != "finished":
                continue
            meta = self._read_meta(meta_path)
            try:
                with np.load(meta_path.with_suffix(".npz"), allow_pickle=False) as z:
                    success, lengths = np.array(z["success"]), np.array(z["lengths"])
            except (OSError, ValueError, KeyError):  # a matching checksum over a file that is not ours
                continue
            r = meta["request"]
            req = CellRequest(int(r["case"]), r["task"], r["config"], int(r["runs"]), int(r["trials"]), int(r["seed"]))
            out.append(Cell(req, success, lengths, meta))
        return out
