"""`flexair analyze` on logs from other sources: wrong types, damaged files, corrupt clocks.

Every generated log ends in exit status 2 with one line, or in an analysis: never a traceback,
never a huge allocation (a clock spanning 1e12 s is refused, not resampled).
"""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexair.cli import main

N = 400
GOOD = {"t": np.arange(N) * 0.005, "lambda5": np.sin(np.arange(N) * 0.1),
        "psi_roll_true": 0.01 * np.cos(np.arange(N) * 0.1)}
COUNTS: dict[str, int] = {}


@pytest.fixture(scope="module", autouse=True)
def report_counts():
    yield
    print("\ngenerated hostile logs for flexair analyze (exit 2 on one line, or analysed):")
    for kind, count in sorted(COUNTS.items()):
        print(f"  {kind:<50} {count:5d}")


def _analyze(folder, capsys) -> tuple[int, str]:
    code = main(["analyze", str(folder), "--json"])
    err = capsys.readouterr().err.strip()
    return code, err


def _assert_clean(code: int, err: str, kind: str) -> None:
    outcome = f"{kind} -> {'exit 2' if code == 2 else 'analysed'}"
    COUNTS[outcome] = COUNTS.get(outcome, 0) + 1
    assert code in (0, 2), err
    if code == 2:
        assert err.startswith("flexair: error: ") and "\n" not in err, err


hostile_values = st.one_of(
    st.text(max_size=5).map(lambda s: np.array(s)),
    st.lists(st.text(max_size=3), min_size=1, max_size=N).map(np.array),
    st.just(np.zeros((N, 3))), st.just(np.zeros(3)), st.just(np.zeros((0,))),
    st.just(np.array([1 + 2j] * N)), st.just(np.array([True] * N)),
    st.just(np.full(N, np.nan)), st.just(np.full(N, np.inf)),
    st.just(np.cumsum(np.r_[0.0, np.full(N - 1, 0.005)]) + np.r_[0.0, np.zeros(N - 2), 1e12]),
    st.floats(allow_nan=True).map(lambda x: np.full(N, x)),
)
hostile_meta = st.dictionaries(
    st.sampled_from(["control_rate_hz", "scenario", "result", "thrusters", "flexible_thruster",
                     "tracked_thrusters", "description_text", "robot"]),
    st.one_of(st.none(), st.integers(), st.floats(), st.text(max_size=4),
              st.lists(st.integers(), max_size=3),
              st.dictionaries(st.sampled_from(["analysis_window_s", "duration_s",
                                               "settle_time_s", "status"]),
                              st.one_of(st.text(max_size=3), st.floats(),
                                        st.lists(st.floats(), max_size=3)), max_size=3)),
    max_size=4)


@settings(max_examples=120, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(column=st.sampled_from(sorted(GOOD)), value=hostile_values, meta=hostile_meta)
def test_wrong_types_in_a_run_folder_give_one_line(tmp_path_factory, capsys, column, value,
                                                   meta):
    folder = tmp_path_factory.mktemp("run")
    np.savez(folder / "log.npz", **{**GOOD, column: value})
    (folder / "run.json").write_text(json.dumps(meta))
    _assert_clean(*_analyze(folder, capsys), "run folder (npz columns, run.json fields)")


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cut=st.integers(min_value=0, max_value=2000), meta_text=st.text(max_size=20))
def test_damaged_files_give_one_line(tmp_path_factory, capsys, cut, meta_text):
    folder = tmp_path_factory.mktemp("run")
    np.savez(folder / "log.npz", **GOOD)
    data = (folder / "log.npz").read_bytes()
    (folder / "log.npz").write_bytes(data[:cut])
    (folder / "run.json").write_text(meta_text)
    _assert_clean(*_analyze(folder, capsys), "run folder (truncated npz, broken run.json)")


def test_a_pickled_column_is_refused_not_unpickled(tmp_path, capsys):
    np.savez(tmp_path / "log.npz", **GOOD, evil=np.array([{"a": 1}], dtype=object))
    code, err = _analyze(tmp_path, capsys)
    assert code == 2 and "unreadable" in err


def test_a_clock_spanning_1e12_s_is_refused_before_resampling(tmp_path, capsys):
    t = GOOD["t"].copy()
    t[-1] = 1e12
    np.savez(tmp_path / "log.npz", **{**GOOD, "t": t})
    code, err = _analyze(tmp_path, capsys)
    assert code == 2 and "column t" in err and "uniform clock" in err


def test_a_zip_that_is_not_npz(tmp_path, capsys):
    with zipfile.ZipFile(tmp_path / "log.npz", "w") as archive:
        archive.writestr("t.npy", b"not an array")
    code, err = _analyze(tmp_path, capsys)
    assert code == 2 and "\n" not in err


json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=False),
              st.text(max_size=4)),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=3), inner, max_size=3)),
    max_leaves=6)


def _write_mcap(path, messages: list[tuple[str, dict]]) -> None:
    from mcap.writer import Writer

    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema = writer.register_schema("x", "jsonschema", b"{}")
        channels: dict[str, int] = {}
        for k, (topic, body) in enumerate(messages):
            if topic not in channels:
                channels[topic] = writer.register_channel(topic, "json", schema)
            writer.add_message(channels[topic], log_time=k * 5_000_000,
                               publish_time=k * 5_000_000, data=json.dumps(body).encode())
        writer.finish()


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(topic=st.sampled_from(["/flexair/tracked", "/flexair/thrust5", "/flexair/commands",
                              "/flexair/allocation",
                              "/flexair/joints", "/flexair/pose", "/flexair/state",
                              "/flexair/extra"]),
       field=st.sampled_from(["t", "lambda5", "psi_roll", "thrust_n", "pose", "setpoint",
                              "measured_rad", "lambda", "wrench", "status", "anything"]),
       values=st.lists(json_values, min_size=1, max_size=30))
def test_mcap_payloads_of_the_wrong_shape_give_one_line(tmp_path_factory, capsys, topic,
                                                        field, values):
    folder = tmp_path_factory.mktemp("mcap")
    messages = [("/flexair/thrust5", {"t": k * 0.005, "lambda5": 1.0, "psi_roll": 0.0})
                for k in range(40)]
    messages += [(topic, {"t": k * 0.005, field: value}) for k, value in enumerate(values)]
    _write_mcap(folder / "flight.mcap", messages)
    code = main(["analyze", str(folder / "flight.mcap"), "--json"])
    _assert_clean(code, capsys.readouterr().err.strip(), "MCAP (channel payloads)")


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(attachment=st.one_of(st.binary(max_size=40), json_values.map(
    lambda v: json.dumps(v).encode())), robot=st.binary(max_size=20))
def test_mcap_attachments_of_any_content_give_one_line(tmp_path_factory, capsys, attachment,
                                                       robot):
    from mcap.writer import Writer

    path = tmp_path_factory.mktemp("mcap") / "flight.mcap"
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema = writer.register_schema("x", "jsonschema", b"{}")
        channel = writer.register_channel("/flexair/thrust5", "json", schema)
        for k in range(40):
            writer.add_message(channel, log_time=k * 5_000_000, publish_time=k * 5_000_000,
                               data=json.dumps({"t": k * 0.005, "lambda5": 1.0,
                                                "psi_roll": 0.0}).encode())
        writer.add_attachment(0, 0, "run.json", "application/json", attachment)
        writer.add_attachment(0, 0, "robot.toml", "application/toml", robot)
        writer.finish()
    code = main(["analyze", str(path), "--json"])
    _assert_clean(code, capsys.readouterr().err.strip(), "MCAP (attachments)")
