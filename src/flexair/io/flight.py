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
from flexair.log import FlightLog

DEFAULT_BAND_HZ = (1.0, 8.0)  # both of the paper's experiments look for the links' modes here
SIGNAL_NAMES = ("lambda5", "psi_roll")


def load_flight(path: str | Path) -> FlightLog:
    """A run folder (or its ``log.npz``/``run.json``) or an ``.mcap`` file, as a FlightLog."""
    path = Path(path)
    if path.is_dir():
        if not FlightLog.saved_in(path):
            raise FlexairError(f"{path}: no log.npz in this folder (not a flexair run)")
        return _load_run(path)
    if path.name in ("log.npz", "run.json") and path.is_file():
        return _load_run(path.parent)
    if path.suffix.lower() == ".mcap":
        from flexair.io.mcap_log import read_mcap

        return read_mcap(path)
    if not path.exists():
        raise FlexairError(f"{path}: no such run folder or MCAP file")
    raise FlexairError(f"{path}: expected a run folder (log.npz + run.json) or an .mcap file")


def _load_run(folder: Path) -> FlightLog:
    """``FlightLog.load`` with a damaged file (truncated, not npz, pickled objects, a run.json
    that is not a JSON table) reported on one line naming it."""
    import zipfile

    try:
        log = FlightLog.load(folder)
    except (OSError, ValueError, TypeError, EOFError, zipfile.BadZipFile, KeyError) as error:
        problem = " ".join(str(error).split())[:200]
        raise FlexairError(f"{folder}: log.npz or run.json is unreadable: "
                           f"{type(error).__name__}: {problem}") from None
    if not isinstance(log.meta, dict):
        raise FlexairError(f"{folder / 'run.json'}: expected a JSON object, got "
                           f"{type(log.meta).__name__}")
    return log


def _column(arrays: dict[str, np.ndarray], name: str, length: int | None, ndim: int
            ) -> np.ndarray:
    """A numeric column of the expected rank (and length), else a one-line error naming it."""
    values = arrays[name]
    if not np.issubdtype(values.dtype, np.number) or np.issubdtype(values.dtype,
                                                                   np.complexfloating):
        raise FlexairError(f"column {name}: expected numbers, got {values.dtype}")
    if values.ndim != ndim:
        raise FlexairError(f"column {name}: expected {ndim} dimension(s), got shape "
                           f"{values.shape}")
    if length is not None and len(values) != length:
        raise FlexairError(f"column {name}: {len(values)} samples, the clock t has {length}")
    return values.astype(float)


def _meta_value(log: FlightLog, key: str, kind: type | tuple[type, ...], default):
    value = log.meta.get(key, default)
    if value is None:
        return default
    if not isinstance(value, kind) or isinstance(value, bool):
        raise FlexairError(f"run meta {key}: wrong type {type(value).__name__}")
    return value


def flexible_thruster(log: FlightLog) -> str | None:
    """The thruster the paper calls thrust5, from the log's meta or its robot description."""
    from flexair.io.mcap_fields import flexible_from_text

    return log.meta.get("flexible_thruster") or flexible_from_text(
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
    try:
        arrays = log.arrays()
    except ValueError as error:  # rows of one column with different shapes
        raise FlexairError(f"a column's samples differ in shape: {error}") from None
    if "t" not in arrays or len(arrays["t"]) < 2:
        raise FlexairError("the flight has fewer than two samples")
    t = _column(arrays, "t", None, 1)
    if not np.all(np.isfinite(t)):
        raise FlexairError("column t: the clock holds non-finite times")
    if "lambda5" in arrays:
        lambda5 = _column(arrays, "lambda5", len(t), 1)
    elif "thrust_cmd" in arrays:
        name = flexible_thruster(log)
        thrusters = list(_meta_value(log, "thrusters", list, []))
        if name not in thrusters:
            raise FlexairError("cannot tell which thrust_cmd column is thrust5: the log names "
                               "no flexible thruster among its thrusters")
        commands = _column(arrays, "thrust_cmd", len(t), 2)
        if commands.shape[1] != len(thrusters):
            raise FlexairError(f"column thrust_cmd: {commands.shape[1]} thrusters, the log "
                               f"names {len(thrusters)}")
        lambda5 = commands[:, thrusters.index(name)]
    else:
        raise FlexairError("the flight has no lambda5 (nor thrust_cmd) signal")
    if "psi_roll_true" not in arrays:
        raise FlexairError("the flight has no psi_roll signal")
    psi_roll = _column(arrays, "psi_roll_true", len(t), 1)
    rate = _meta_value(log, "control_rate_hz", (int, float), 0.0)
    try:
        rate = float(rate)
    except OverflowError:  # an integer beyond float range
        rate = 0.0
    rate = rate if np.isfinite(rate) else 0.0
    steps = np.diff(t)
    if not np.all(steps > 0):
        raise FlexairError("the flight's clock does not increase")
    median = float(np.median(steps))
    uniform = float(np.max(np.abs(steps - median))) <= 1e-3 * median
    if rate <= 0 or abs(1.0 / rate - median) > 1e-3 * median:
        rate = 1.0 / median
    if uniform:
        return PaperSignals(t, lambda5, psi_roll, rate, False)
    # a real flight's clock jitters: the FFT wants uniform samples, about as many as it has
    samples = (t[-1] - t[0]) * rate + 1
    if samples > 4 * len(t) + 1000:
        raise FlexairError(f"column t: the clock spans {t[-1] - t[0]:.3g} s with a median step "
                           f"of {median:.3g} s: a uniform clock would need {samples:.3g} "
                           f"samples for the {len(t)} recorded (gaps or a corrupt clock)")
    grid = t[0] + np.arange(int(np.floor(samples - 1)) + 1) / rate
    return PaperSignals(grid, np.interp(grid, t, lambda5), np.interp(grid, t, psi_roll), rate,
                        True)


def default_window(log: FlightLog, t: np.ndarray) -> tuple[float, float]:
    """As the experiments do: the scenario's analysis window, else settle time to the end.

    A flight without a scenario (a real one) is analysed whole.
    """
    scenario = _meta_value(log, "scenario", dict, {})
    end = float(t[-1]) + (float(t[1] - t[0]) if len(t) > 1 else 0.0)
    try:
        window = scenario.get("analysis_window_s")
        if window:
            t0, t1 = float(window[0]), float(window[1])
        elif scenario:
            t0, t1 = float(scenario.get("settle_time_s", 0.0)), float(scenario["duration_s"])
        else:
            return float(t[0]), end
    except (TypeError, ValueError, KeyError, IndexError) as error:
        raise FlexairError(f"run meta scenario: no usable analysis window ({error!r})") from None
    if not (np.isfinite(t0) and np.isfinite(t1)):
        raise FlexairError(f"run meta scenario: analysis window {t0}, {t1} is not finite")
    result = _meta_value(log, "result", dict, {})
    if result.get("status") not in (None, "ok"):
        t1 = min(t1, float(t[-1]))  # analyse what was flown before the failure
    return t0, t1


def analyse_flight(log: FlightLog, window: tuple[float, float] | None = None,
                   band: tuple[float, float] = DEFAULT_BAND_HZ) -> dict:
    """The paper's FFT peak (and rms, growth) of lambda5 and psi_roll; plain JSON-ready data."""
    from flexair.analysis.flight import analyse_signal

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
