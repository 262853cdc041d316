"""Ctrl-C in the middle of a flight still leaves a readable log, marked interrupted."""

import json
import signal
import subprocess
import sys
import time

import numpy as np

from flexair.log import FlightLog
from flexair.log.flight_log import CHUNKS


def _as_at_a_terminal() -> None:
    # A job started in the background (nohup, `cmd &`, some CI runners) inherits SIGINT
    # ignored, and Python then rightly ignores Ctrl-C too; a user at a terminal has it default.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_mid_flight_keeps_the_log(tmp_path):
    out = tmp_path / "run"
    process = subprocess.Popen(
        [sys.executable, "-m", "flexair.cli", "sim", "serial-link", "--scenario", "hover",
         "--duration", "300", "--out", str(out), "--no-animation", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_as_at_a_terminal)
    try:
        deadline = time.monotonic() + 120.0
        # in flight once its first checkpoint is written (a busy machine may take long to get there)
        while not (out / CHUNKS).is_dir() and process.poll() is None:
            assert time.monotonic() < deadline, "the flight never wrote a checkpoint"
            time.sleep(0.2)
        time.sleep(1.0)
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr
    log = FlightLog.load(out)
    assert len(log) > 100  # the cycles flown before Ctrl-C are all there
    assert np.all(np.diff(log.array("t")) > 0)
    meta = json.loads((out / "run.json").read_text())
    assert meta["result"]["reason"] == "interrupted"


def test_a_killed_flight_leaves_its_log_up_to_the_last_checkpoint(tmp_path):
    out = tmp_path / "run"
    process = subprocess.Popen(
        [sys.executable, "-m", "flexair.cli", "sim", "serial-link", "--scenario", "hover",
         "--duration", "300", "--out", str(out), "--no-animation", "--json"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 60
        while time.time() < deadline and not FlightLog.saved_in(out):
            time.sleep(0.2)
        time.sleep(1.0)
        process.kill()  # SIGKILL: no Python exit path runs
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    log = FlightLog.load(out)  # the last checkpoint is complete and readable
    assert len(log) >= 400  # at least the first 2 s checkpoint (200 Hz)
    assert json.loads((out / "run.json").read_text())["result"]["status"] == "running"
