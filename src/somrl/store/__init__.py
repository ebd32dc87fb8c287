"""Result store of the Chapter 5 grid (open formats, atomic writes, resumable)."""

from somrl.store.store import Cell, CellRequest, ConfigMismatch, ResultStore

__all__ = ["ResultStore", "Cell", "CellRequest", "ConfigMismatch"]
