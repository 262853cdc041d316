"""Generated robots: plausible, seeded, and written through the public robot file format."""

import math
from collections import Counter

import numpy as np
import pytest

from flexair.description import load_robot
from flexair.description.generate import (
    HOVER_RATIO,
    MAX_HOVER_RATIO,
    MAX_TILT_RAD,
    generate_robot,
    write_robot,
)
from flexair.description.schema import RigidLink
from flexair.model import RobotModel

SEEDS = range(30)


@pytest.fixture(scope="module")
def robots():
    return [generate_robot(seed) for seed in SEEDS]


def test_the_same_seed_gives_the_same_file_and_another_seed_another(robots):
    assert generate_robot(3).text == robots[3].text
    assert len({r.text for r in robots}) == len(robots)


def test_a_written_robot_file_loads_back_with_the_public_loader(tmp_path):
    path = write_robot(5, tmp_path)
    assert path.name == "gen-5.toml"
    description = load_robot(path)
    assert description.name == "gen-5"
    assert "CHOSEN" in path.read_text()


def test_the_drawn_robots_cover_every_kind_within_the_stated_ranges(robots):
    kinds = Counter((r.flexible, r.vectoring) for r in robots)
    assert {flexible for flexible, _ in kinds} == {"none", "tail", "loop"}
    assert {vectoring for _, vectoring in kinds} == {True, False}
    for robot in robots:
        description = robot.description
        rigid = [link for link in description.links if isinstance(link, RigidLink)
                 and link.name.startswith("link")]
        assert 3 <= len(rigid) <= 6
        assert HOVER_RATIO[0] <= robot.hover_ratio <= HOVER_RATIO[1]
        assert (description.loop is not None) == (robot.flexible == "loop")
        assert bool(description.tracked_thrusters) == (robot.flexible != "none")
        for thruster in description.thrusters:
            tilt = math.acos(min(1.0, thruster.axis[2]))
            assert tilt <= MAX_TILT_RAD + 1e-6


def test_every_generated_robot_builds_and_hovers_within_its_thrust(robots):
    from flexair.allocation import AllocationStructure, Allocator, Objective
    from flexair.model import ModelState, thrust_commands

    for robot in robots:
        model = RobotModel(robot.description)
        state = ModelState(model).update(robot.description.initial_joint_angles())
        layout = model.layout
        allocator = Allocator(AllocationStructure(layout.weights, layout.lower_n, layout.upper_n,
                                                  rows=model.controllable_rows),
                              objective=Objective.THRUST)
        allocator.update(state.Q)
        result = allocator.solve(np.array([0, 0, model.total_mass_kg * 9.80665, 0, 0, 0]))
        assert result.ok
        total, _ = thrust_commands(layout, result.lambda_full)
        assert np.all(total <= MAX_HOVER_RATIO * layout.total_max_n + 1e-9)
