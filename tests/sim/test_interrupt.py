"""Ctrl-C in the middle of a flight still leaves a readable log, marked interrupted."""

import json
import signal
import subprocess
import sys
import time

import numpy as np

from flexair.sim.log import FlightLog


def test_ctrl_c_mid_flight_keeps_the_log(tmp_path):
    out = tmp_path / "run"
    process = subprocess.Popen(
        [sys.executable, "-m", "flexair.cli", "sim", "serial-link", "--scenario", "hover",
         "--duration", "300", "--out", str(out), "--no-animation", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(10.0)  # imports, the plant's settle, then some seconds of flight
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
