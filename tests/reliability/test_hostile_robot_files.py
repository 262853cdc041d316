"""Hostile robot files through ``flexair model PATH``: exit 2 and one line naming the field.

Files are the built-in loop-link TOML with one mutation (``hostile.py``): a key missing or
unknown, a wrong type, NaN/inf, zero or negative sizes, out-of-range counts, a cyclic or
disconnected joint tree, an unreachable loop, a cut or deleted line. The CLI runs in-process;
any exception other than a handled FlexairError escapes ``main`` and fails the test.
"""

from __future__ import annotations

import math
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexair.cli import main

from . import hostile
from .hostile import Mutant

SETTINGS = settings(max_examples=50, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])
WRONG_TYPES = st.sampled_from(["text", True, [1.0, 2.0], {"a": 1}, [], "", ["x", "y", "z"]])
SPECIAL = st.sampled_from([math.nan, math.inf, -math.inf])
EXTREME = st.sampled_from([0.0, -0.0, -1.0, -1e300, 1e300, 1e308, 1e-300, 1e30, -1e30])


@st.composite
def missing_key(draw) -> Mutant:
    data = hostile.fresh()
    section = draw(st.sampled_from(hostile.SECTIONS))
    index = draw(st.integers(0, len(data[section]) - 1))
    item = data[section][index]
    key = draw(st.sampled_from(hostile.REQUIRED[section][hostile.kind_of(section, item)]))
    del item[key]
    where = f"{section}[{index}].{key}"
    return Mutant(hostile.dumps(data), where, f"missing {where}")


@st.composite
def missing_top(draw) -> Mutant:
    data = hostile.fresh()
    key = draw(st.sampled_from(["name", "links", "thrusters", "joints"]))
    del data[key]
    return Mutant(hostile.dumps(data), key, f"missing {key}")


@st.composite
def unknown_key(draw) -> Mutant:
    data = hostile.fresh()
    path, table = draw(st.sampled_from(hostile.item_paths(data)))
    key = draw(st.sampled_from(["bogus", "Mass_kg", "mass", "length", "zz_extra"]))
    table[key] = draw(st.sampled_from([1.0, "x", True]))
    return Mutant(hostile.dumps(data), hostile.join(path, key), f"unknown {path}.{key}")


def _pick_key(draw, data: dict, numeric: bool | None = None) -> tuple[str, dict, str]:
    """One (path, table, key) of a scalar or 3-vector, drawn in a single step (shrinks well)."""
    choices = [(path, table, key) for path, table in hostile.item_paths(data)
               for key, value in table.items()
               if key != "note" and (not isinstance(value, dict | list) or (
                   isinstance(value, list) and len(value) == 3))
               and (numeric is None or numeric == isinstance(value, float | list))]
    return draw(st.sampled_from(choices))


@st.composite
def wrong_type(draw) -> Mutant:
    data = hostile.fresh()
    path, table, key = _pick_key(draw, data)
    old = table[key]
    new = draw(WRONG_TYPES)
    if (isinstance(old, str) and isinstance(new, str) and new) or type(new) is type(old):
        new = {"a": 1}  # the same type is not a wrong type
    if isinstance(old, list) and isinstance(new, list) and len(new) == 3:
        new = [1.0]
    table[key] = new
    return Mutant(hostile.dumps(data), hostile.join(path, key), f"{path}.{key} = {new!r}")


@st.composite
def non_finite(draw) -> Mutant:
    data = hostile.fresh()
    path, table, key = _pick_key(draw, data, numeric=True)
    value = draw(SPECIAL)
    if isinstance(table[key], list):
        table[key] = list(table[key])
        table[key][draw(st.integers(0, 2))] = value
    else:
        table[key] = value
    return Mutant(hostile.dumps(data), hostile.join(path, key), f"{path}.{key} <- {value}")


@st.composite
def extreme(draw) -> Mutant:
    """Zero, negative, huge and tiny numbers: an error for signed fields, else maybe legal."""
    data = hostile.fresh()
    path, table, key = _pick_key(draw, data, numeric=True)
    value = draw(EXTREME)
    field = None
    if isinstance(table[key], list):
        table[key] = list(table[key])
        table[key][draw(st.integers(0, 2))] = value
    else:
        table[key] = value
        if (key in hostile.POSITIVE and value <= 0) or (key in hostile.NON_NEGATIVE and value < 0):
            field = hostile.join(path, key)
    return Mutant(hostile.dumps(data), field, f"{path}.{key} <- {value}")


@st.composite
def bad_count(draw) -> Mutant:
    data = hostile.fresh()
    key = draw(st.sampled_from(sorted(hostile.COUNTS)))
    low, high = hostile.COUNTS[key]
    value = draw(st.sampled_from([low - 1, high + 1, -(2**63), 2**63 - 1, 10**9, 0]))
    if low <= value <= high:
        value = high + 1
    if key == "winding":
        path, table = "loop", data["loop"]
    elif key == "encoder_counts_per_rev":
        path, table = "sensors", data["sensors"]
    else:
        index = draw(st.sampled_from([4, 6]))  # the flexible links
        path, table = f"links[{index}]", data["links"][index]
    table[key] = value
    return Mutant(hostile.dumps(data), hostile.join(path, key), f"{path}.{key} = {value}")


@st.composite
def broken_tree(draw) -> Mutant:
    """Cycles, disconnected links, a second parent, the base as a child, dangling names."""
    data = hostile.fresh()
    joints = data["joints"]
    case = draw(st.sampled_from(["cycle", "drop", "second_parent", "base_child", "dangling",
                                 "loop_self", "loop_dangling", "duplicate", "flex_mount",
                                 "flex_base", "no_thrusters", "unknown_tracked_thruster"]))
    index = draw(st.integers(0, len(joints) - 1))
    if case == "cycle":  # parent := own child, or a descendant
        joints[index]["parent"] = joints[min(index + 1, len(joints) - 1)]["child"]
        field = "joints"
    elif case == "drop":
        del joints[index]
        field = "joints"
    elif case == "second_parent":
        other = (index + 1) % len(joints)
        joints[index]["child"] = joints[other]["child"]
        field = f"joints[{max(index, other)}].child"
    elif case == "base_child":
        joints[index]["child"] = data["base_link"]
        field = f"joints[{index}].child"
    elif case == "dangling":
        key = draw(st.sampled_from(["parent", "child"]))
        joints[index][key] = "link9"
        field = f"joints[{index}].{key}"
    elif case == "loop_self":
        data["loop"]["target"] = data["loop"]["link"]
        field = "loop.target"
    elif case == "loop_dangling":
        key = draw(st.sampled_from(["link", "target"]))
        data["loop"][key] = "nowhere"
        field = f"loop.{key}"
    elif case == "duplicate":
        section = draw(st.sampled_from(["links", "thrusters", "joints"]))
        data[section][1]["name"] = data[section][0]["name"]
        field = section
    elif case == "flex_mount":
        data["thrusters"][index % 5]["link"] = "flex1"
        field = f"thrusters[{index % 5}].link"
    elif case == "flex_base":
        data["base_link"] = "flex2"
        field = "base_link"
    elif case == "no_thrusters":
        data["thrusters"] = []
        field = "thrusters"
    else:
        data["tracked_thrusters"] = ["rotor9"]
        field = "tracked_thrusters[0]"
    return Mutant(hostile.dumps(data), field, case)


@st.composite
def unreachable_loop(draw) -> Mutant:
    """Valid fields, but the flexible section cannot close the loop at the initial angles."""
    data = hostile.fresh()
    if draw(st.booleans()):
        for joint in data["joints"][:3]:
            joint["initial_rad"] = draw(st.floats(-0.2, 0.2))
    else:
        data["links"][draw(st.sampled_from([4, 6]))]["length_m"] = draw(st.floats(0.001, 0.05))
    return Mutant(hostile.dumps(data), "loop", "unreachable loop")


@st.composite
def cut_text(draw) -> Mutant:
    """Raw-text damage: cut at a random point or delete a random line (may stay valid)."""
    text = hostile.LOOP_TEXT
    if draw(st.booleans()):
        text = text[: draw(st.integers(0, len(text)))]
    else:
        lines = text.splitlines()
        del lines[draw(st.integers(0, len(lines) - 1))]
        text = "\n".join(lines)
    return Mutant(text, None, "cut text")


def _run(capsys, tmp_path, mutant: Mutant) -> tuple[int, str]:
    path = tmp_path / "robot.toml"
    path.write_text(mutant.text, encoding="utf-8")
    capsys.readouterr()
    code = main(["model", str(path)])
    return code, capsys.readouterr().err


def _check(capsys, tmp_path, mutant: Mutant) -> None:
    code, err = _run(capsys, tmp_path, mutant)
    if mutant.field is None and code == 0:
        return
    assert code == 2, (mutant.label, code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("flexair: error: "), (mutant.label, err)
    if mutant.field is not None:
        assert mutant.field in lines[0], (mutant.label, lines[0])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("strategy", [missing_key(), missing_top(), unknown_key(), wrong_type(),
                                      non_finite(), bad_count(), broken_tree(),
                                      unreachable_loop(), cut_text()],
                         ids=["missing", "missing_top", "unknown", "wrong_type", "non_finite",
                              "bad_count", "broken_tree", "unreachable_loop", "cut_text"])
def test_malformed_file_exits_2_naming_the_field(strategy, capsys, tmp_path) -> None:
    @SETTINGS
    @given(strategy)
    def check(mutant: Mutant) -> None:
        _check(capsys, tmp_path, mutant)

    check()


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@SETTINGS
@given(extreme())
def test_extreme_values_never_traceback(capsys, tmp_path, mutant: Mutant) -> None:
    _check(capsys, tmp_path, mutant)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("section,index,key", [("links", 0, "length_m"), ("links", 0, "width_m"),
                                                ("links", 4, "length_m"), ("links", 4, "height_m"),
                                                ("links", 1, "mass_kg"), ("links", 6, "mass_kg")])
def test_huge_sizes_and_masses_are_refused_on_load(capsys, tmp_path, section: str, index: int,
                                                   key: str) -> None:
    data = hostile.fresh()
    data[section][index][key] = 1e308
    _check(capsys, tmp_path, Mutant(hostile.dumps(data), f"{section}[{index}].{key}", key))


def test_round_trip_is_the_builtin_robot() -> None:
    assert tomllib.loads(hostile.dumps(hostile.fresh())) == hostile.LOOP_DATA


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_huge_item_counts(capsys, tmp_path) -> None:
    """Thousands of point masses are legal (and quick); thousands of joints on one link are not
    (a second parent), and must be refused on one line, not by exhausting anything."""
    data = hostile.fresh()
    data["masses"] = [{"name": f"m{i}", "link": "link2", "position_m": [0.1, 0.0, 0.0],
                       "mass_kg": 1e-4} for i in range(3000)]
    _check(capsys, tmp_path, Mutant(hostile.dumps(data), None, "3000 masses"))
    data = hostile.fresh()
    data["joints"] += [{"name": f"j{i}", "kind": "fixed", "parent": "link1", "child": "link3"}
                       for i in range(3000)]
    _check(capsys, tmp_path, Mutant(hostile.dumps(data), "joints[6].child", "3000 joints"))
