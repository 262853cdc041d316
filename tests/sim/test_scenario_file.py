"""Scenario files are validated like robot files: one line naming the field, never a traceback."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexair.description import load_robot
from flexair.errors import DescriptionError
from flexair.sim.scenario import Scenario
from flexair.sim.scenario_file import check_scenario, parse_scenario

GOOD = """
name = "slow-morph"
summary = "hover, then q1 = q3 -> 1.4 rad"
duration_s = 30.0
start_on_ground = false
analysis_window_s = [10.0, 30.0]
initial_joints = { q2 = 1.3 }
[[joint_moves]]
t_s = 2.0
targets = { q1 = 1.4, q3 = 1.4 }
[[objects]]
name = "box"
shape = "box"
size_m = [0.1, 0.1, 0.1]
position_m = [0.5, 0.0, 0.1]
mass_kg = 0.3
"""


def test_a_scenario_file_gives_the_same_data_as_python():
    scenario = parse_scenario(GOOD, "s.toml")
    assert isinstance(scenario, Scenario)
    assert scenario.duration_s == 30.0 and not scenario.start_on_ground
    assert scenario.joint_moves[0].targets == {"q1": 1.4, "q3": 1.4}
    assert scenario.objects[0].mass_kg == 0.3 and scenario.objects[0].is_free
    assert scenario.analysis_window_s == (10.0, 30.0)
    check_scenario(scenario, load_robot("loop-link"))  # names exist in the robot


@pytest.mark.parametrize(("old", "new", "field"), [
    ("duration_s = 30.0", "duration_s = -1.0", "duration_s"),
    ("duration_s = 30.0", "", "duration_s"),
    ('name = "slow-morph"', 'name = "slow-morph"\nspeed = 3', "speed"),
    ("analysis_window_s = [10.0, 30.0]", "analysis_window_s = [30.0, 10.0]",
     "analysis_window_s"),
    ("t_s = 2.0", 't_s = "soon"', "joint_moves[0].t_s"),
    ("start_on_ground = false", 'start_on_ground = "no"', "start_on_ground"),
    ('shape = "box"', 'shape = "torus"', "objects[0].shape"),
    ("size_m = [0.1, 0.1, 0.1]", "size_m = [0.1, -0.1, 0.1]", "objects[0].size_m"),
    ("mass_kg = 0.3", "mass_kg = 0.0", "objects[0].mass_kg"),
])
def test_malformed_scenarios_name_the_field(old, new, field):
    with pytest.raises(DescriptionError) as error:
        parse_scenario(GOOD.replace(old, new), "s.toml")
    message = str(error.value)
    assert "\n" not in message and f"s.toml: {field}" in message


def test_names_are_checked_against_the_robot():
    scenario = parse_scenario(GOOD.replace("q1 = 1.4", "q7 = 1.4"), "s.toml")
    with pytest.raises(DescriptionError, match="q7"):
        check_scenario(scenario, load_robot("loop-link"))


VALUES = st.one_of(st.integers(-10**20, 10**20), st.floats(allow_nan=True, allow_infinity=True),
                   st.text(max_size=5), st.booleans(), st.lists(st.floats(), max_size=4))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["duration_s", "t_s", "start_on_ground", "mass_kg", "size_m",
                        "analysis_window_s", "position_m", "q1"]), VALUES)
def test_fuzzed_scenarios_parse_or_fail_with_one_line(key, value):
    lines = []
    for line in GOOD.splitlines():
        if line.startswith(f"{key} = "):
            line = f"{key} = {_toml(value)}"
        lines.append(line)
    text = "\n".join(lines).replace("q1 = 1.4", f"q1 = {_toml(value)}") if key == "q1" else \
        "\n".join(lines)
    try:
        parse_scenario(text, "s.toml")
    except DescriptionError as error:
        assert "\n" not in str(error)


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'
    if isinstance(value, float):
        if value != value:
            return "nan"
        if value in (float("inf"), float("-inf")):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return str(value)
