"""Small parsing helpers shared by the subcommands."""

from __future__ import annotations

import math
from pathlib import Path

from flexair.errors import FlexairError


def parse_assignments(items: list[str], option: str) -> dict[str, float]:
    """``["q1=1.5", "q3=1.5"]`` -> ``{"q1": 1.5, "q3": 1.5}`` with one-line errors."""
    values: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise FlexairError(f"{option} {item!r}: expected NAME=VALUE")
        try:
            value = float(text)
        except ValueError:
            raise FlexairError(f"{option} {item!r}: {text!r} is not a number") from None
        if not math.isfinite(value):
            raise FlexairError(f"{option} {item!r}: the value must be finite")
        values[name.strip()] = value
    return values


def output_dir(requested: str | None, default: Path, overwrite: bool) -> Path:
    """The folder a command writes into; refuses to mix with a previous run's unless asked."""
    out = Path(requested) if requested else default
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise FlexairError(f"{out} already holds a previous run (use --overwrite or --out DIR)")
    if out.exists() and overwrite:
        import shutil

        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    return out
