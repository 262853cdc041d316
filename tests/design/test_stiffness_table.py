"""The precomputed stiffness table is what sectionproperties computes from today's design files."""

from __future__ import annotations

import subprocess
import sys

import pytest

from flexair.design.stiffness_table import (
    BUILTIN_DESIGNS,
    builtin_stiffness,
    computed_stiffness,
    stale_designs,
    tabulated_stiffness,
)

REFRESH = "python -m flexair.design.stiffness_table"


def test_the_table_is_current_for_every_builtin_design():
    assert stale_designs() == [], f"design files changed since the table was written: run {REFRESH}"


@pytest.mark.parametrize("name", BUILTIN_DESIGNS)
def test_a_tabulated_entry_equals_the_finite_element_solution(name):
    tabulated = tabulated_stiffness(name)
    if tabulated is None:
        pytest.fail(f"{name}: table stale, run {REFRESH}")
    assert tabulated == computed_stiffness(name)  # every field, to the last digit


@pytest.mark.parametrize("name", BUILTIN_DESIGNS)
def test_builtin_stiffness_answers_from_the_table_or_the_solver_alike(name):
    assert builtin_stiffness(name) == computed_stiffness(name)


def test_loading_a_robot_does_not_import_the_finite_element_stack():
    code = ("import sys; from flexair.description import load_robot; load_robot('loop-link'); "
            "print(any(m.split('.')[0] in ('sectionproperties', 'shapely') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
