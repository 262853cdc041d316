"""The default objective flies every generated robot the thrust objective flies (issue 14).

Ten seeded robots from ``flexair.description.generate``, each written as a robot file and loaded
back, flown from the air (6 s) and from the ground (take off to 1 m and hold, 8 s) with the
thrust objective and with regulated-difference. Limits (``flexair.bench.generated``): no failure,
tilt <= 0.35 rad and CoG position RMS <= 0.2 m after settling, a climb of >= 0.5 m from the
ground; every thruster's mean thrust within +-30 % (+0.5 N) of the baseline's. Shorter flights
than the benchmark's (30 s / 15 s, ``benchmarks/bench_generated_robots.py``, 50 robots) to keep
the suite's CPU cost modest; a failing seed reproduces with ``compare(seed)``.
"""

import pytest

from flexair.bench.generated import compare

SEEDS = range(10)


@pytest.fixture(scope="module")
def results():
    return [compare(seed, air_s=6.0, ground_s=8.0) for seed in SEEDS]


def test_most_generated_robots_fly_with_the_thrust_objective(results):
    assert sum(r["baseline_holds"] for r in results) >= 7


def test_every_robot_the_baseline_flies_flies_with_the_default_objective(results):
    lost = [r["seed"] for r in results if r["baseline_holds"] and not r["candidate_holds"]]
    assert lost == []


def test_its_mean_thrusts_stay_within_the_band_of_the_baselines(results):
    off = [(r["seed"], r["worst_thrust_ratio"]) for r in results
           if r["baseline_holds"] and not r["thrust_within_band"]]
    assert off == []
