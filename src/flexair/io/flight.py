"""Any flight as a FlightLog, and the paper's FFT analysis of it (``flexair analyze``).

A flight is a run folder (``log.npz`` + ``run.json``, written by ``flexair sim``) or an MCAP file
(written by ``flexair export RUN --mcap`` or recorded on the real robot with the channel names of
``flexair.io.mcap_log``). The analysis is the experiments' own (``analyse_signal``), so a real
flight and a simulated one are measured the same way.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexair.errors import FlexairError
from flexair.sim.log import FlightLog

DEFAULT_BAND_HZ = (1.0, 8.0)  # both of the paper's experiments look for the links' modes here
SIGNAL_NAMES = ("lambda5", "psi_roll")


def load_flight(path: str | Path) -> FlightLog:
    """A run folder (or its ``log.npz``/``run.json``) or an ``.mcap`` file, as a FlightLog."""
    path = Path(path)
    if path.is_dir():
        if not (path / "log.npz").is_file():
            raise FlexairError(f"{path}: no log.npz in this folder (not a flexair run)")
        return FlightLog.load(path)
    if path.name in ("log.npz", "run.json") and path.is_file():
        return FlightLog.load(path.parent)
    if path.suffix.lower() == ".mcap":
        from flexair.io.mcap_log import read_mcap

        return read_mcap(path)
    if not path.exists():
        raise FlexairError(f"{path}: no such run folder or MCAP file")
    raise FlexairError(f"{path}: expected a run folder (log.npz + run.json) or an .mcap file")


def flexible_thruster(log: FlightLog) -> str | None:
    """The thruster the paper calls thrust5, from the log's meta or its robot description."""
    from flexair.io.mcap_log import _flexible_from_text

    return log.meta.get("flexible_thruster") or _flexible_from_text(
        log.meta.get("description_text"))


@dataclass(frozen=True)
class PaperSignals:
    """lambda5 and psi_roll on a uniform clock (resampled when the log's clock was not)."""

    t: np.ndarray
    lambda5: np.ndarray
    psi_roll: np.ndarray
    rate_hz: float
    resampled: bool

    def series(self) -> dict[str, np.ndarray]:
        return {"lambda5": self.lambda5, "psi_roll": self.psi_roll}


def paper_signals(log: FlightLog) -> PaperSignals:
    """lambda5 (the flexible thruster's command) and psi_roll (its roll) of a flight."""
    arrays = log.arrays()
    t = arrays.get("t", np.zeros(0))
    if len(t) < 2:
        raise FlexairError("the flight has fewer than two samples")
    if "lambda5" in arrays:
        lambda5 = arrays["lambda5"]
    elif "thrust_cmd" in arrays:
        name = flexible_thruster(log)
        thrusters = list(log.meta.get("thrusters") or [])
        if name not in thrusters:
            raise FlexairError("cannot tell which thrust_cmd column is thrust5: the log names "
                               "no flexible thruster among its thrusters")
        lambda5 = arrays["thrust_cmd"][:, thrusters.index(name)]
    else:
        raise FlexairError("the flight has no lambda5 (nor thrust_cmd) signal")
    if "psi_roll_true" not in arrays:
        raise FlexairError("the flight has no psi_roll signal")
    psi_roll = arrays["psi_roll_true"]
    rate = float(log.meta.get("control_rate_hz") or 0.0)
    steps = np.diff(t)
    if not np.all(steps > 0):
        raise FlexairError("the flight's clock does not increase")
    median = float(np.median(steps))
    uniform = float(np.max(np.abs(steps - median))) <= 1e-3 * median
    if rate <= 0 or abs(1.0 / rate - median) > 1e-3 * median:
        rate = 1.0 / median
    if uniform:
        return PaperSignals(t, lambda5, psi_roll, rate, False)
    # a real flight's clock jitters: the FFT wants uniform samples
    grid = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * rate)) + 1) / rate
    return PaperSignals(grid, np.interp(grid, t, lambda5), np.interp(grid, t, psi_roll), rate,
                        True)


def default_window(log: FlightLog, t: np.ndarray) -> tuple[float, float]:
    """As the experiments do: the scenario's analysis window, else settle time to the end.

    A flight without a scenario (a real one) is analysed whole.
    """
    scenario = log.meta.get("scenario") or {}
    end = float(t[-1]) + (float(t[1] - t[0]) if len(t) > 1 else 0.0)
    window = scenario.get("analysis_window_s")
    if window:
        t0, t1 = float(window[0]), float(window[1])
    elif scenario:
        t0, t1 = float(scenario.get("settle_time_s", 0.0)), float(scenario["duration_s"])
    else:
        return float(t[0]), end
    result = log.meta.get("result") or {}
    if result.get("status") not in (None, "ok"):
        t1 = min(t1, float(t[-1]))  # analyse what was flown before the failure
    return t0, t1


def analyse_flight(log: FlightLog, window: tuple[float, float] | None = None,
                   band: tuple[float, float] = DEFAULT_BAND_HZ) -> dict:
    """The paper's FFT peak (and rms, growth) of lambda5 and psi_roll; plain JSON-ready data."""
    from flexair.experiments.execute import analyse_signal

    if not 0 <= band[0] < band[1]:
        raise FlexairError(f"band {band}: expected 0 <= low < high (Hz)")
    signals = paper_signals(log)
    if window is not None and not window[0] < window[1]:
        raise FlexairError(f"window {tuple(window)}: expected start < end (s)")
    # a default window past the end (a short run) is reported by analyse_signal as too short
    window = tuple(window) if window is not None else default_window(log, signals.t)
    results = {name: analyse_signal(signals.t, values, signals.rate_hz, window, band)
               for name, values in signals.series().items()}
    return {
        "robot": log.meta.get("robot"),
        "source": log.meta.get("source"),
        "samples": int(len(signals.t)),
        "rate_hz": signals.rate_hz,
        "resampled": signals.resampled,
        "window_s": list(window),
        "band_hz": list(band),
        "signals": results,
    }


__all__ = [
    "DEFAULT_BAND_HZ",
    "PaperSignals",
    "analyse_flight",
    "default_window",
    "flexible_thruster",
    "load_flight",
    "paper_signals",
]
