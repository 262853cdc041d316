"""Flights for the viz tests: a synthetic log and one short real run (as in tests/io)."""

import pytest

from flexair.control import ControllerSettings
from flexair.io.synthetic import synthetic_flight
from flexair.sim.runner import RunSettings, run
from flexair.sim.scenario import builtin_scenarios

PEAK_HZ = 3.0


@pytest.fixture(scope="session")
def synthetic_log(loop_description):
    return synthetic_flight(loop_description, duration_s=8.0, frequency_hz=PEAK_HZ)


@pytest.fixture(scope="session")
def hover_run(tmp_path_factory, loop_description):
    """A real 2 s loop-link hover saved as a run folder (about a second of wall time)."""
    out = tmp_path_factory.mktemp("hover-run")
    scenario = builtin_scenarios("loop-link")["hover"].with_duration(2.0)
    settings = RunSettings(controller=ControllerSettings.from_description(loop_description))
    result = run(loop_description, scenario, settings, out_dir=out)
    assert result.status == "ok", result.reason
    return out


NEW_COMMANDS = ("flexair.commands.export", "flexair.commands.analyze", "flexair.commands.animate")


@pytest.fixture
def cli(monkeypatch):
    """``flexair.cli.main`` with this issue's commands registered (until COMMAND_MODULES has
    them)."""
    from flexair import cli as module

    missing = tuple(m for m in NEW_COMMANDS if m not in module.COMMAND_MODULES)
    monkeypatch.setattr(module, "COMMAND_MODULES", module.COMMAND_MODULES + missing)
    return module.main
