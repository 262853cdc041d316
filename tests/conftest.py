"""Shared fixtures: the built-in robots, loaded once per test session."""

import os
import signal
import subprocess
import time

import pytest

from flexair.description import load_robot
from flexair.description.generate import PRE_IDENTIFICATION_COMPOSITE
from flexair.model import RobotModel


@pytest.fixture(scope="session")
def loop_description():
    return load_robot("loop-link")


@pytest.fixture(scope="session")
def serial_description():
    return load_robot("serial-link")


# Tests of physics or analysis that need a calm link, whatever the identified section does, fly
# the built-in robots with the composite's stiffness from before its identification (issue 19),
# the values the generated robots and worked examples keep as CHOSEN.
CALM_COMPOSITE = PRE_IDENTIFICATION_COMPOSITE


def with_calm_links(description):
    """The robot with every flexible link at the pre-identification composite stiffness."""
    from flexair.description.schema import FlexibleLink, with_spring_scale

    spring = next(link.spring for link in description.links if isinstance(link, FlexibleLink))
    return with_spring_scale(
        description,
        horizontal=CALM_COMPOSITE["ei_horizontal_n_m2"] / spring.ei_horizontal_n_m2,
        vertical=CALM_COMPOSITE["ei_vertical_n_m2"] / spring.ei_vertical_n_m2,
        torsion=CALM_COMPOSITE["gj_n_m2"] / spring.gj_n_m2)


@pytest.fixture(scope="session")
def calm_loop_description(loop_description):
    return with_calm_links(loop_description)


@pytest.fixture(scope="session")
def calm_serial_description(serial_description):
    return with_calm_links(serial_description)


@pytest.fixture(scope="session")
def loop_model(loop_description):
    return RobotModel(loop_description)


@pytest.fixture(scope="session")
def serial_model(serial_description):
    return RobotModel(serial_description)


@pytest.fixture(scope="session")
def synthetic_log(loop_description):
    """A synthetic flight log with a known 3 Hz oscillation of lambda5 and psi_roll."""
    from flexair.io.synthetic import synthetic_flight

    return synthetic_flight(loop_description, duration_s=8.0, frequency_hz=3.0)


@pytest.fixture(scope="session")
def hover_run(tmp_path_factory, loop_description):
    """A real 2 s loop-link hover saved as a run folder (about a second of wall time)."""
    from flexair.control import ControllerSettings
    from flexair.sim.runner import RunSettings, run
    from flexair.sim.scenario import builtin_scenarios

    out = tmp_path_factory.mktemp("hover-run")
    scenario = builtin_scenarios("loop-link")["hover"].with_duration(2.0)
    settings = RunSettings(controller=ControllerSettings.from_description(loop_description))
    result = run(loop_description, scenario, settings, out_dir=out)
    assert result.status == "ok", result.reason
    return out


@pytest.fixture
def cli():
    """The command line's entry point, called in-process."""
    from flexair.cli import main

    return main


@pytest.fixture
def kill_when():
    """``kill_when(command, ready)``: start ``command`` in its own session and, once ``ready()``
    is true (or it ends, or 120 s pass), SIGKILL its whole process group, as a kill would."""
    def run(command: list[str], ready, timeout_s: float = 120.0) -> None:
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline and process.poll() is None and not ready():
                time.sleep(0.05)
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)  # the command and its pool
            process.wait(timeout=30)

    return run
