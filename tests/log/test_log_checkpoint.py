"""Checkpoints append: each writes only the rows since the last, so its cost does not grow."""

from __future__ import annotations

import numpy as np

from flexair.log import CHUNKS, FlightLog


def _fly(log: FlightLog, rows: int, start: int) -> None:
    for k in range(start, start + rows):
        log.append(t=k * 0.005, thrust_n=np.full(6, float(k)))


def test_each_checkpoint_holds_only_the_new_rows(tmp_path):
    log = FlightLog(meta={"robot": "x"})
    for chunk in range(5):
        _fly(log, 400, 400 * chunk)
        path = log.checkpoint(tmp_path)
        with np.load(path) as data:
            assert data["t"].shape == (400,)  # not 400 * (chunk + 1): no rewrite of the past
            assert data["thrust_n"][0, 0] == 400 * chunk
    sizes = [p.stat().st_size for p in sorted((tmp_path / CHUNKS).glob("*.npz"))]
    assert max(sizes) < 1.5 * min(sizes)  # the same cost per flown second, early or late


def test_a_log_cut_short_reads_back_from_its_chunks(tmp_path):
    log = FlightLog(meta={"robot": "x"})
    _fly(log, 300, 0)
    log.checkpoint(tmp_path)
    _fly(log, 250, 300)
    log.checkpoint(tmp_path)
    assert FlightLog.saved_in(tmp_path) and not (tmp_path / "log.npz").exists()
    again = FlightLog.load(tmp_path)
    assert np.array_equal(again.array("t"), log.array("t"))
    assert np.array_equal(again.array("thrust_n"), log.array("thrust_n"))


def test_the_final_save_writes_the_whole_log_and_drops_the_chunks(tmp_path):
    log = FlightLog(meta={"robot": "x"})
    _fly(log, 300, 0)
    log.checkpoint(tmp_path)
    _fly(log, 10, 300)
    log.save(tmp_path)
    assert not (tmp_path / CHUNKS).exists()
    assert np.array_equal(FlightLog.load(tmp_path).array("t"), log.array("t"))
