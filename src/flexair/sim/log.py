"""Flight logs as columns: one array per signal at the control rate, saved with their context.

A log is saved as ``log.npz`` (the columns) beside ``run.json`` (robot description text,
scenario, settings, seed, outcome), so every figure can be recomputed from it and a run can be
reproduced exactly. ``save`` is called on every exit path of a run, failures included.

As the run goes, ``checkpoint`` appends the rows added since the last one as one more chunk
under ``log.chunks/`` (atomically, each chunk written beside and renamed), so a checkpoint costs
the same however long the flight has been, and even a killed run leaves its log: ``load`` reads
``log.npz`` if the run finished, else the chunks. The final ``save`` writes ``log.npz`` and then
removes the chunks.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

CHUNKS = "log.chunks"


@dataclass
class FlightLog:
    columns: dict[str, list] = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    # rows of each column already written as checkpoint chunks
    checkpointed: dict[str, int] = field(default_factory=dict, repr=False, compare=False)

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
        """The whole log as ``log.npz`` + ``run.json`` (the checkpoint chunks then go)."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        columns = directory / "log.npz"
        # write beside, then rename: a run killed mid-save leaves the previous complete file
        _write_npz(columns, self.arrays())
        meta = self._save_meta(directory)
        if (directory / CHUNKS).is_dir():
            shutil.rmtree(directory / CHUNKS)
        return {"log": columns, "meta": meta}

    def checkpoint(self, directory: str | Path) -> Path:
        """Append the rows since the last checkpoint as one chunk, and rewrite ``run.json``."""
        directory = Path(directory)
        chunks = directory / CHUNKS
        chunks.mkdir(parents=True, exist_ok=True)
        new = {name: values[self.checkpointed.get(name, 0):]
               for name, values in self.columns.items()}
        index = len(list(chunks.glob("*.npz")))
        path = chunks / f"{index:06d}.npz"
        if any(new.values()):
            _write_npz(path, {name: np.stack(rows) for name, rows in new.items() if rows})
        self.checkpointed = {name: len(values) for name, values in self.columns.items()}
        self._save_meta(directory)
        return path

    def _save_meta(self, directory: Path) -> Path:
        meta = directory / "run.json"
        partial_meta = directory / "run.json.partial"
        partial_meta.write_text(json.dumps(self.meta, indent=2, default=_jsonable) + "\n")
        os.replace(partial_meta, meta)
        return meta

    @staticmethod
    def saved_in(directory: str | Path) -> bool:
        """Whether ``directory`` holds a log (finished, or checkpointed by a run cut short)."""
        directory = Path(directory)
        return (directory / "log.npz").is_file() or any((directory / CHUNKS).glob("*.npz"))

    @classmethod
    def load(cls, directory: str | Path) -> FlightLog:
        directory = Path(directory)
        if (directory / "log.npz").is_file() or not (directory / CHUNKS).is_dir():
            with np.load(directory / "log.npz") as data:
                columns = {name: list(data[name]) for name in data.files}
        else:
            columns = {}
            for path in sorted((directory / CHUNKS).glob("*.npz")):
                with np.load(path) as data:
                    for name in data.files:
                        columns.setdefault(name, []).extend(data[name])
        meta_path = directory / "run.json"
        meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
        return cls(columns, meta)


WALL_CLOCK_KEYS = ("wall_time", "realtime_factor")  # in meta["result"]: not reproducible


def without_wall_clock(meta: dict) -> dict:
    """``meta`` without what depends on the machine's speed: what determinism promises is the
    rest (the same inputs and seed give the same log, messages and context)."""
    result = meta.get("result")
    if not isinstance(result, dict):
        return meta
    return {**meta, "result": {k: v for k, v in result.items() if k not in WALL_CLOCK_KEYS}}


def _write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    partial = path.with_name(path.name + ".partial")
    with open(partial, "wb") as handle:
        np.savez_compressed(handle, **arrays)
    os.replace(partial, path)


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
