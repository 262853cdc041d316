"""The fault table (thruster loss, motion-capture faults, stuck joints, payload drops) as one
experiment of ``flexair reproduce``: one job per case of ``flexair.faults.suite``.

It has no paper finding to reproduce, so no verdict: its result is the table, each case
survived or failed with the figure that decides it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from flexair.analysis.verdict import Verdict
from flexair.experiments.protocol import Experiment, Job, Plan, Row
from flexair.faults.suite import FaultCase, add_fault_table, fault_rows, run_case, standard_cases
from flexair.report import Report

QUICK_DURATION_S = 4.0
FULL_DURATION_S = 6.0
ROW_FIELDS = ("robot", "fault", "outcome", "deciding_figure", "max_position_error_m",
              "max_tilt_rad", "min_force_margin_before_n", "min_force_margin_after_n",
              "min_torque_margin_before_n_m", "min_torque_margin_after_n_m",
              "hover_feasible_after")


def fly_case(out_dir: str, case: FaultCase, duration_s: float) -> Row:
    """One fault case (a job): its row of the table."""
    (row,) = fault_rows([run_case(case, duration_s=duration_s)])
    return row


@dataclass(frozen=True)
class FaultTableResult:
    rows: tuple[dict[str, Any], ...]

    @property
    def verdict(self) -> Verdict | None:
        return None

    @property
    def explanation(self) -> str:
        survived = sum(r["outcome"] == "survived" for r in self.rows)
        return f"{survived} of {len(self.rows)} fault cases survived"

    def to_json(self) -> dict[str, Any]:
        return {"rows": list(self.rows)}


class FaultTable(Experiment):
    name = "faults"
    title = "Faults in flight"

    def jobs(self, plan: Plan) -> list[Job]:
        duration = plan.duration_s or (QUICK_DURATION_S if plan.quick else FULL_DURATION_S)
        return [Job(self.name, f"case{i}", fly_case, (case, duration), {"case": i})
                for i, case in enumerate(standard_cases())]

    def summarise(self, rows: list[Row], plan: Plan) -> FaultTableResult:
        table = []
        for row in sorted(rows, key=lambda r: r["case"]):  # the suite's order
            if row.get("status") == "error":  # the job raised or its worker died
                case = standard_cases()[row["case"]]
                row = {"robot": case.robot, "fault": case.schedule.label, "outcome": "failed",
                       "deciding_figure": f"error: {row['reason']}"}
            table.append({name: row.get(name) for name in ROW_FIELDS})
        return FaultTableResult(tuple(table))

    def report_section(self, report: Report, result: FaultTableResult, plan: Plan) -> None:
        add_fault_table(report, list(result.rows))
