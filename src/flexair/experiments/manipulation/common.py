"""Shared pieces of the manipulation experiments: margins, verdicts, plain-data helpers."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from flexair.description import Description
from flexair.model.report import model_summary
from flexair.report import Status

REPRODUCED = "reproduced"
PARTIAL = "partial"
NOT_REPRODUCED = "not-reproduced"


def margins(description: Description, joints: dict | None = None) -> dict:
    """Hover wrench-space margins (``model_summary``), plus the vertical acceleration reserve."""
    summary = model_summary(description, joints)
    m = summary["wrench_margins"]
    fz = (m["margins"] or {}).get("fz+")
    return {**m, "mass_kg": summary["mass"],
            "upward_acceleration_reserve_m_s2": fz / summary["mass"] if fz else None}


def status_cell(verdict: str) -> Status:
    return Status({REPRODUCED: "ok", PARTIAL: "partial", NOT_REPRODUCED: "not-reproduced"}
                  .get(verdict, "failed"), verdict)


def out_path(out_dir: str | Path, name: str) -> Path:
    path = Path(out_dir) / name
    path.mkdir(parents=True, exist_ok=True)
    return path


def fmt(value: float | None, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "-"
    return f"{value:.{digits}g}"
