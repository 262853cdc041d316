"""The runner's order of flying: the costliest jobs first, so the workers finish together."""

from __future__ import annotations

import json

from flexair.experiments.jobs import STORE_NAME, fly, flying_order
from flexair.experiments.manipulation import MANIPULATION, QUICK_COST_S
from flexair.experiments.protocol import Job, Plan
from flexair.experiments.registry import select


def echo(out_dir: str, value: int) -> dict:
    return {"value": value}


def test_the_costliest_jobs_come_first_and_ties_keep_their_order():
    jobs = [Job("e", f"j{i}", echo, (i,), cost_s=cost)
            for i, cost in enumerate([1.0, 5.0, 1.0, 30.0, 5.0])]
    assert [job.name for job in flying_order(jobs)] == ["j3", "j1", "j4", "j0", "j2"]


def test_the_cost_is_not_part_of_a_jobs_key():
    assert Job("e", "j", echo, (1,), cost_s=1.0).key == Job("e", "j", echo, (1,), cost_s=9.0).key


def test_one_worker_flies_the_jobs_costliest_first(tmp_path):
    jobs = [Job("e", f"j{i}", echo, (i,), cost_s=float(i)) for i in range(4)]
    rows, counts = fly(jobs, tmp_path, workers=1, progress=False)
    assert counts["ran"] == 4 and [rows[job.key]["value"] for job in jobs] == [0, 1, 2, 3]
    flown = [json.loads(line)["value"] for line in (tmp_path / STORE_NAME).open()]
    assert flown == [3, 2, 1, 0]


def test_the_quick_runs_longest_job_starts_first(tmp_path):
    """The bag grasp (~1 min in --quick, the longest job by far) must not start last."""
    plan = Plan(tmp_path, quick=True)
    jobs = [job for experiment in select(None) for job in experiment.jobs(plan)]
    assert flying_order(jobs)[0].experiment == "grasp-bag"
    assert set(QUICK_COST_S) == set(MANIPULATION)  # every scenario has its estimate
