"""The results table: one CSV, one row per point, appended as points finish.

Appending row by row (flushed each time) is what makes a sweep resumable: whatever was written
before a stop is kept, and a restart reads the keys already there and flies only the rest. A
row cut short by a kill (the last line, without its newline) is dropped on the next start, so
that point simply runs again.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any, TextIO

from flexair.errors import FlexairError
from flexair.sweep.evaluate import Point
from flexair.sweep.spec import SweepSpec

FIXED_TAIL = ("status", "reason", "wall_time_s")
TEXT_COLUMNS = ("key", "status", "reason")  # never read back as numbers


def columns(spec: SweepSpec) -> list[str]:
    """index, key, the axes (seed always present), the metrics, status, reason, wall time."""
    axes = [axis.path for axis in spec.axes]
    if "seed" not in axes:
        axes.append("seed")
    metrics = [m for m in spec.metrics if m not in FIXED_TAIL]
    return ["index", "key", *axes, *metrics, *FIXED_TAIL]


def cell(value: Any) -> str:
    """CSV text of a value: empty for None/NaN, ``repr`` for floats (exact round trip)."""
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else repr(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    return " ".join(str(value).split()) if isinstance(value, str) else str(value)


def parse_cell(text: str) -> Any:
    """The inverse of ``cell`` for reading a table back (numbers become numbers)."""
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def row_for(point: Point, result: dict[str, Any], header: list[str]) -> list[str]:
    """The CSV row of a finished point: its values from the grid, the rest from ``result``."""
    values = dict(point.values)
    values.setdefault("seed", point.recipe.seed)
    merged = {**result, **values, "index": point.index, "key": point.key}
    return [cell(merged.get(name)) for name in header]


class ResultsTable:
    """``results.csv`` of one sweep: reads what is done, appends what finishes."""

    def __init__(self, path: str | Path, header: list[str]) -> None:
        self.path = Path(path)
        self.header = header
        self._file: TextIO | None = None
        self._writer: Any = None

    def done(self) -> dict[str, dict[str, str]]:
        """Rows already written, by key; repairs a row cut short by a kill."""
        if not self.path.exists() or self.path.stat().st_size == 0:
            return {}
        lines = self._lines()
        rows = list(csv.reader(lines))
        if not rows:
            return {}
        if rows[0] != self.header:
            raise FlexairError(
                f"{self.path} holds a different sweep (its columns differ from this spec's); "
                "use --out DIR for a new table or delete the file")
        complete_lines = [lines[0]]
        done: dict[str, dict[str, str]] = {}
        for line, row in zip(lines[1:], rows[1:], strict=False):
            if len(row) != len(self.header) or not line.endswith("\n"):
                continue  # cut short by a kill: the point runs again
            record = dict(zip(self.header, row, strict=True))
            done[record["key"]] = record
            complete_lines.append(line)
        if len(complete_lines) != len(lines):
            self._rewrite("".join(complete_lines))
        return done

    def _lines(self) -> list[str]:
        with self.path.open(encoding="utf-8", newline="") as handle:
            return handle.read().splitlines(keepends=True)

    def _rewrite(self, text: str) -> None:
        partial = self.path.with_suffix(".csv.tmp")
        with partial.open("w", encoding="utf-8", newline="") as handle:
            handle.write(text)
        os.replace(partial, self.path)

    def drop(self, keys: Iterable[str]) -> None:
        """Remove these points' rows (``--retry-failed``), keeping every other row."""
        keys = set(keys)
        if not keys or not self.path.exists():
            return
        lines = self._lines()
        key_column = self.header.index("key")
        kept = [lines[0]] + [line for line, row in zip(lines[1:], csv.reader(lines[1:]),
                                                         strict=False)
                             if row[key_column] not in keys]
        self._rewrite("".join(kept))

    def open(self) -> ResultsTable:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fresh = not self.path.exists() or self.path.stat().st_size == 0
        self._file = self.path.open("a", encoding="utf-8", newline="")
        self._writer = csv.writer(self._file, lineterminator="\n")
        if fresh:
            self._writer.writerow(self.header)
            self._file.flush()
        return self

    def append(self, row: list[str]) -> None:
        if self._writer is None or self._file is None:
            raise FlexairError("results table is not open")
        self._writer.writerow(row)
        self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
        self._file = self._writer = None

    def __enter__(self) -> ResultsTable:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """A results CSV as dicts of parsed cells (for plots and tests)."""
    with Path(path).open(encoding="utf-8", newline="") as handle:
        reader = csv.DictReader(handle)
        return [{k: v if k in TEXT_COLUMNS else parse_cell(v) for k, v in row.items()}
                for row in reader
                if None not in row and all(v is not None for v in row.values())]
