"""The simulation benchmark: full runs beside physics only, and where a cycle's time goes."""

from flexair.bench import sim
from flexair.bench.sim import STAGES, format_sim_benchmark, run_sim_benchmark
from flexair.sim.plant import Plant


def test_both_robots_are_timed_beside_physics_only_with_a_stage_profile():
    report = run_sim_benchmark(duration_s=0.3)
    assert list(report["results"]) == ["loop-link", "serial-link"]
    for result in report["results"].values():
        assert result["status"] == "ok"
        assert result["ratio_to_physics_only"] > 0 and result["cpu_ratio_to_physics_only"] > 0
        stages = result["stages_us_per_cycle"]
        assert set(STAGES) <= set(stages)
        assert all(stages[label] >= 0 for label in STAGES)
        # the stages are parts of the cycle
        assert sum(stages[label] for label in STAGES) <= stages["cycle"] + 1e-6
    text = format_sim_benchmark(report)
    assert "physics (Plant.step)" in text and "model update" in text


def test_the_stage_timers_are_removed_after_the_profile_flight():
    step = Plant.step
    totals: dict = {}
    with sim._timed({"physics": (Plant, "step")}, totals):
        assert Plant.step is not step
    assert Plant.step is step
