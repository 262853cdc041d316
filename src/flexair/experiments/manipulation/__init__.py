"""The paper's manipulation experiments (Sec. VI-C to VI-F) in simulation.

``MANIPULATION`` maps a name to ``(run, report)``: ``run(out_dir, quick) -> dict`` returns plain
data (status, measurements, paper outcome, simulation outcome, verdict with a reason) and
``report(report, result)`` adds a section. ``reproduce_manipulation`` runs a selection and
writes ``manipulation.json`` and a report.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from flexair.analysis.summary import jsonable
from flexair.errors import FlexairError
from flexair.experiments.manipulation.grasp import (
    report_grasp,
    report_grasp_bag,
    run_grasp_bag,
    run_grasp_box,
    run_grasp_l_shape,
    run_multi_object,
)
from flexair.experiments.manipulation.impact import report_impact, run_impact
from flexair.experiments.manipulation.painting import report_painting, run_painting
from flexair.experiments.manipulation.payload import report_payload, run_payload
from flexair.experiments.manipulation.thrust5 import report_without_thrust5, run_without_thrust5
from flexair.report import Report

Runner = Callable[..., dict]
Reporter = Callable[[Report, dict], None]

MANIPULATION: dict[str, tuple[Runner, Reporter]] = {
    "without-thrust5": (run_without_thrust5, report_without_thrust5),
    "grasp-box": (run_grasp_box, report_grasp),
    "grasp-l-shape": (run_grasp_l_shape, report_grasp),
    "grasp-bag": (run_grasp_bag, report_grasp_bag),
    "payload": (run_payload, report_payload),
    "multi-object": (run_multi_object, report_grasp),
    "painting": (run_painting, report_painting),
    "impact": (run_impact, report_impact),
}


def _strip_series(value):
    """results.json keeps the numbers, not the per-cycle series (those go into the figures)."""
    if isinstance(value, dict):
        return {k: _strip_series(v) for k, v in value.items() if k != "series"}
    if isinstance(value, list):
        return [_strip_series(v) for v in value]
    return value


def reproduce_manipulation(names: Sequence[str] | None, out_dir: str | Path,
                           quick: bool = False) -> dict:
    """Run the named manipulation experiments (all if None); write JSON and a report."""
    selected = list(names) if names else list(MANIPULATION)
    unknown = [n for n in selected if n not in MANIPULATION]
    if unknown:
        raise FlexairError(f"unknown manipulation experiment {unknown[0]!r} "
                           f"(choose from {', '.join(MANIPULATION)})")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    report = Report("flexair: the paper's manipulation experiments in simulation")
    report.paragraph(f"Mode: **{'quick' if quick else 'full'}**. Every number below comes from "
                     "this run; a verdict says whether the simulation shows the paper's outcome "
                     "under the criterion stated before the run.")
    results: dict = {}
    for name in selected:
        run, add_section = MANIPULATION[name]
        started = time.perf_counter()
        try:
            result = run(out_dir, quick=quick)
        except FlexairError as error:  # recorded, not lost
            result = {"name": name, "status": "failed", "verdict": "not-run",
                      "reason": f"error: {error}"}
            report.heading(name, 2)
            report.status("failed", "error", str(error))
        else:
            add_section(report, result)
            if len(result.get("seeds", [])) > 1:
                report.table(["seed", "verdict", "outcome"],
                             [[r["seed"], r["verdict"], r["reason"]] for r in result["seeds"]],
                             caption=f"{name}: every seed (verdict = the worst)")
        result["wall_time_s"] = time.perf_counter() - started
        results[name] = result
    summary = {"quick": quick, "experiments": _strip_series(results)}
    paths = report.write(out_dir)
    summary["paths"] = {k: str(v) for k, v in paths.items()}
    (out_dir / "manipulation.json").write_text(json.dumps(jsonable(summary), indent=2) + "\n")
    return summary
