"""The controller benchmark runs both model-update schedules and reports p99 beside medians,
beside a fixed workload that shows the machine's own p99 over median."""

from flexair.bench.controller import (
    ARMS,
    FLOOR,
    format_controller_benchmark,
    run_controller_benchmark,
)


def test_every_arm_is_timed_and_the_thread_arm_records_its_hand_overs():
    report = run_controller_benchmark("serial-link", cycles=60)
    assert list(report["results"]) == [label for label, *_ in ARMS] + [FLOOR]
    for entry in report["results"].values():
        assert 0 < entry["median_us"] <= entry["p99_us"]
        assert 0 < entry["cpu_median_us"] <= entry["cpu_p99_us"]
    thread = report["results"][ARMS[0][0]]
    assert thread["handovers"] == 6  # Q at 20 Hz over 60 cycles at 200 Hz
    assert thread["handover_median_ms"] >= thread["compute_median_ms"] > 0
    assert "hand-overs" in format_controller_benchmark(report)
