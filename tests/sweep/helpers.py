"""Tiny sweep specs the tests fly: 2-3 s flights, 2-4 points, ~1 s of wall time each."""

from __future__ import annotations

from pathlib import Path

TINY = """
name = "tiny"
experiment = "loop-objective"
arm = "thrust-min"
duration_s = {duration}
metrics = ["psi_roll.std", "lambda.std", "mean_total_thrust", "max_tilt", "status"]

[axes]
controller.objective = ["thrust", "thrust-difference"]
seed = [0, 1]
"""

COMPARED = ("index", "key", "controller.objective", "seed", "psi_roll.std", "lambda.std",
            "mean_total_thrust", "max_tilt", "status", "reason")


def write_tiny(folder: Path, duration: float = 2.5) -> Path:
    path = folder / "tiny.toml"
    path.write_text(TINY.format(duration=duration))
    return path


def table(rows: list[dict]) -> list[tuple]:
    """The rows without wall time, in grid order: what must not depend on the backend."""
    return sorted(tuple(row[c] for c in COMPARED) for row in rows)
