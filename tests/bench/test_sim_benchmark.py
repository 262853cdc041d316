"""The simulation benchmark: full runs beside physics only, and where a cycle's time goes."""

import mujoco
import pytest

from flexair.bench import sim
from flexair.bench.sim import CYCLE, STAGES, format_sim_benchmark, run_sim_benchmark
from flexair.description import load_robot
from flexair.sim.plant import Plant
from flexair.sim.scenario import builtin_scenarios


def test_both_robots_are_timed_beside_physics_only_with_a_stage_profile():
    report = run_sim_benchmark(duration_s=0.3)
    assert list(report["results"]) == ["loop-link", "serial-link"]
    for result in report["results"].values():
        assert result["status"] == "ok"
        assert result["ratio_to_physics_only"] > 0 and result["cpu_ratio_to_physics_only"] > 0
        assert result["ratio_to_ground_physics"] > 0
        stages = result["stages_us_per_cycle"]
        assert 0 <= result["stage_cycles"]["kept"] <= result["stage_cycles"]["flown"] == 60
        assert set(STAGES) <= set(stages)
        assert all(stages[label] >= 0 for label in STAGES)
        # the stages are parts of the cycle
        assert sum(stages[label] for label in STAGES) <= stages[CYCLE] + 1e-6
    text = format_sim_benchmark(report)
    assert "physics (mj_step)" in text and "model update" in text


def test_the_physics_only_baseline_replays_the_flights_own_physics_to_its_final_state():
    description = load_robot("serial-link")
    replay = sim._Replay(description, builtin_scenarios("serial-link")["hover"].with_duration(0.2))
    assert replay.steps == 200  # the flight's steps, without the set-up's settling
    wall, cpu = replay.time()
    assert wall > 0 and cpu >= 0
    replay.calls[-1] = (replay.calls[-1][0] + 1.0, replay.calls[-1][1])  # other controls
    with pytest.raises(RuntimeError, match="final state"):
        replay.time()


def test_the_stage_timers_are_removed_after_the_profile_flight():
    step, mj_step = Plant.step, mujoco.mj_step
    totals: dict = {}
    with sim._timed({"plant": (Plant, "step"), "physics": (mujoco, "mj_step")}, totals, {}):
        assert Plant.step is not step and mujoco.mj_step is not mj_step
    assert Plant.step is step and mujoco.mj_step is mj_step
