"""``flexair design leaf-spring``: the table and JSON a user reads."""

import argparse
import json

import pytest

from flexair.commands import design as design_command
from flexair.errors import DescriptionError


def run(argv, capsys):
    parser = argparse.ArgumentParser(prog="flexair")
    design_command.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    code = args.func(args)
    return code, capsys.readouterr().out


def test_json_lists_all_three_designs_with_units_in_the_keys(capsys):
    code, out = run(["design", "leaf-spring", "--json"], capsys)
    assert code == 0
    designs = json.loads(out)["designs"]
    assert [d["design"] for d in designs] == ["flat", "folded", "composite"]
    for d in designs:
        assert {"ei_horizontal_n_m2", "ei_vertical_n_m2", "gj_n_m2"} <= set(d["stiffness"])
        assert set(d["frequencies"]) == {
            "horizontal_bending_hz",
            "vertical_bending_hz",
            "torsion_hz",
        }
        assert d["buckling"]["hover_thrust_n"] == 10.0


def test_length_override_changes_the_frequencies_not_the_section(capsys):
    _, base = run(["design", "leaf-spring", "--design", "composite", "--json"], capsys)
    _, long = run(
        ["design", "leaf-spring", "--design", "composite", "--length", "0.5", "--json"], capsys
    )
    base, long = json.loads(base)["designs"][0], json.loads(long)["designs"][0]
    assert long["length_m"] == 0.5
    assert long["stiffness"] == base["stiffness"]
    assert long["frequencies"]["vertical_bending_hz"] < base["frequencies"]["vertical_bending_hz"]
    assert (
        long["buckling"]["lateral_torsional_buckling_n"]
        < base["buckling"]["lateral_torsional_buckling_n"]
    )


def test_table_has_one_column_per_design_and_the_frequency_rows(capsys):
    code, out = run(["design", "leaf-spring", "--design", "flat", "--design", "folded"], capsys)
    assert code == 0
    header = next(line for line in out.splitlines() if line.strip().startswith("design "))
    assert header.split()[1:] == ["flat", "folded"]
    for row in ("gj_n_m2", "torsion_hz", "vertical_bending_hz", "lateral_torsional_buckling_n"):
        assert any(line.strip().startswith(row) for line in out.splitlines()), row


def test_a_design_file_path_is_accepted(tmp_path, capsys):
    path = tmp_path / "thin.toml"
    path.write_text(
        'length_m = 0.2\n[section]\nshape = "flat"\nthickness_m = 0.001\nheight_m = 0.02\n'
    )
    code, out = run(["design", "leaf-spring", "--design", str(path), "--json"], capsys)
    assert code == 0
    assert json.loads(out)["designs"][0]["design"] == "thin"


def test_an_unknown_design_is_a_description_error(capsys):
    with pytest.raises(DescriptionError, match="no such design file"):
        run(["design", "leaf-spring", "--design", "corrugated"], capsys)


def test_a_bad_length_is_refused_by_the_parser(capsys):
    with pytest.raises(SystemExit):
        run(["design", "leaf-spring", "--length", "-1"], capsys)
    assert "positive length" in capsys.readouterr().err


def test_design_without_an_action_prints_help(capsys):
    code, out = run(["design"], capsys)
    assert code == 2
    assert "leaf-spring" in out
