"""Flight logs as columns: one array per signal at the control rate, saved with their context.

A log is saved as ``log.npz`` (the columns) beside ``run.json`` (robot description text,
scenario, settings, seed, outcome), so every figure can be recomputed from it and a run can be
reproduced exactly. ``save`` is called on every exit path of a run, failures included, and
(with a checkpoint period) as the run goes, atomically, so even a killed run leaves its log.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class FlightLog:
    columns: dict[str, list] = field(default_factory=dict)
    meta: dict = field(default_factory=dict)

    def append(self, **values) -> None:
        for name, value in values.items():
            self.columns.setdefault(name, []).append(np.array(value, dtype=float, copy=True))

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()), []))

    def array(self, name: str) -> np.ndarray:
        values = self.columns.get(name)
        if not values:
            return np.zeros(0)
        return np.stack(values)

    def arrays(self) -> dict[str, np.ndarray]:
        return {name: self.array(name) for name in self.columns}

    def save(self, directory: str | Path) -> dict[str, Path]:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        columns = directory / "log.npz"
        meta = directory / "run.json"
        # write beside, then rename: a run killed mid-save leaves the previous complete file
        partial = directory / "log.npz.partial"
        with open(partial, "wb") as handle:
            np.savez_compressed(handle, **self.arrays())
        os.replace(partial, columns)
        partial_meta = directory / "run.json.partial"
        partial_meta.write_text(json.dumps(self.meta, indent=2, default=_jsonable) + "\n")
        os.replace(partial_meta, meta)
        return {"log": columns, "meta": meta}

    @classmethod
    def load(cls, directory: str | Path) -> FlightLog:
        directory = Path(directory)
        with np.load(directory / "log.npz") as data:
            columns = {name: list(data[name]) for name in data.files}
        meta_path = directory / "run.json"
        meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
        return cls(columns, meta)


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "__dict__"):
        return value.__dict__
    return str(value)
