"""Fly one sweep point: the function every backend runs, in a pool process or a Ray worker.

It never raises for a bad point: a flight that fails is ``status = "failed"`` with the
simulator's reason, and a point that cannot even be built or analysed is ``status = "error"``
with the exception on one line, so a sweep records every point and loses none.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flexair.sim.runner import run
from flexair.sweep.metrics import collect
from flexair.sweep.recipe import Recipe, build


@dataclass(frozen=True)
class Point:
    """One point of a sweep: where it sits in the grid, what it sets, and how to fly it."""

    index: int
    key: str
    values: tuple[tuple[str, Any], ...]  # (axis path, value as written in the spec)
    recipe: Recipe
    metrics: tuple[str, ...]
    log_dir: str | None = None  # keep the flight log here (None: keep none)


def one_line(error: BaseException) -> str:
    """``Type: message`` on one line, so a CSV cell and a terminal line can hold it."""
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def evaluate_point(point: Point) -> dict[str, Any]:
    """Fly ``point`` and return its result row (key, metrics, status, reason, wall time)."""
    started = time.perf_counter()
    row: dict[str, Any] = {"key": point.key, "index": point.index}
    try:
        description, scenario, settings = build(point.recipe)
        result = run(description, scenario, settings)
        tracked = next(iter(description.tracked_thrusters), None)
        metrics = collect(result, scenario, tracked, settings.controller.rate_hz,
                          point.recipe.band_hz)
        if point.log_dir:
            result.log.meta["sweep"] = {"key": point.key, "values": dict(point.values),
                                        "robot_summary": description.summary}
            result.log.save(Path(point.log_dir))
        row.update({name: metrics.get(name) for name in point.metrics})
        row["status"], row["reason"] = result.status, result.reason
    except Exception as error:  # noqa: BLE001 - recorded, never lost (see the module doc)
        row.update({name: None for name in point.metrics})
        frame = traceback.extract_tb(error.__traceback__)[-1:] or None
        where = f" [{Path(frame[0].filename).name}:{frame[0].lineno}]" if frame else ""
        row["status"], row["reason"] = "error", one_line(error) + where
    row["wall_time_s"] = time.perf_counter() - started
    return row
