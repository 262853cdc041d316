"""A flight with the controller in one process and the plant in another, over Zenoh."""

import json
import subprocess
import sys

import pytest

pytest.importorskip("zenoh")
pytest.importorskip("rosbags")

from flexair.control import ControllerSettings  # noqa: E402
from flexair.ros.benchmark import compare_flights  # noqa: E402
from flexair.sim.runner import RunSettings  # noqa: E402
from flexair.sim.scenario import builtin_scenarios  # noqa: E402

POSITION_FACTOR = 1.5  # bridged position rms <= 1.5 x the in-process flight's (same seed)


@pytest.mark.slow
def test_a_10_s_hover_across_two_processes_matches_the_in_process_flight(loop_description,
                                                                           tmp_path):
    scenario = builtin_scenarios("loop-link")["hover"].with_duration(10.0)
    settings = RunSettings(controller=ControllerSettings.from_description(loop_description))
    report = compare_flights("loop-link", loop_description, scenario, settings)
    local, remote = report["in_process"], report["bridged"]
    assert local["status"] == "ok" and remote["status"] == "ok", report
    assert remote["cycles"] == local["cycles"] == 2000 - 2  # every cycle after the estimator's
    assert report["controller_process"]["cycles"] == remote["cycles"]
    assert remote["position_rms_m"] <= POSITION_FACTOR * local["position_rms_m"], report
    # the latency really is measured: a round trip is slower than the step alone
    assert remote["latency_p50_ms"] > local["latency_p50_ms"]


def test_the_controller_node_never_imports_the_simulator():
    code = ("import sys, flexair.ros.node, flexair.commands.serve; "
            "bad = [m for m in sys.modules if m.startswith('flexair.sim') or m == 'mujoco']; "
            "print(json.dumps(bad))")
    out = subprocess.run([sys.executable, "-c", "import json; " + code], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    assert json.loads(out) == []


def test_serve_without_a_peer_stops_when_asked_and_reports_its_timing(cli, capsys):
    from flexair.ros.benchmark import free_loopback_port

    port = free_loopback_port()
    assert cli(["serve", "loop-link", "--port", str(port), "--duration", "0.3", "--json"]) == 0
    timing = json.loads(capsys.readouterr().out)
    assert timing["cycles"] == 0 and timing["deadline_misses"] == 0


def test_bad_endpoints_and_bounds_are_one_line_errors(cli, capsys):
    assert cli(["serve", "loop-link", "--port", "0", "--duration", "1"]) == 2
    assert "--port 0" in capsys.readouterr().err
    assert cli(["serve", "loop-link", "--connect", "nonsense", "--duration", "1"]) == 2
    assert "endpoint" in capsys.readouterr().err
