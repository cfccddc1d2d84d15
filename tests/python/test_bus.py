"""plots.log follows drivers/can/PROTOCOL.md's sender rules and the timing brief."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from conftest import parse_log, simulate


@pytest.mark.parametrize("name, fd", [("async", False), ("many", True)])
def test_log_order_counters_and_latency(name: str, fd: bool, tmp_path: Path, dbc) -> None:
    run = simulate(name, tmp_path, "--duration", "300")
    sj = run.scenario
    frames = parse_log(run.log_lines)
    ts = np.array([f[0] for f in frames])
    assert (np.diff(ts) >= sj["bus"]["frame_gap_us"]).all()  # bus-time order, serial bus
    expect = {"PlotFD"} if fd else {"PlotA", "PlotB"}
    last_part: dict[int, str] = {}
    counter: dict[int, int] = {}
    last_time: dict[int, int] = {}
    n_plots = 0
    for bus_us, can_id, is_fd, data in frames:
        msg = dbc.get_message_by_frame_id(can_id)
        kind, rid = msg.name.split("_R")
        rid = int(rid)
        assert kind in expect and is_fd == fd and len(data) == msg.length
        sig = msg.decode(data, decode_choices=False)
        if kind in ("PlotA", "PlotFD"):
            # A follows B (or nothing) of the same radar; the counter is +1 mod 16
            assert last_part.get(rid, "PlotB") == "PlotB" or kind == "PlotFD"
            if rid in counter:
                assert sig["Counter"] == (counter[rid] + 1) % 16
            counter[rid] = sig["Counter"]
            # detection timestamps of a radar strictly increase
            assert sig["Timestamp"] > last_time.get(rid, -1)
            last_time[rid] = sig["Timestamp"]
            # bus time = epoch + mission time + latency
            lat = bus_us - sj["bus"]["epoch_s"] * 1_000_000 - sig["Timestamp"]
            assert lat >= sj["bus"]["latency_us"] - sj["bus"]["latency_jitter_us"]
            assert lat < 1_000_000
            n_plots += 1
        else:
            assert last_part.get(rid) == "PlotA" and sig["Counter"] == counter[rid]
        last_part[rid] = kind
    assert n_plots == sj["counts"]["plots"]
    # the candump timestamps are Unix-epoch sized, the plot timestamps mission-clock
    assert ts[0] // 1_000_000 >= sj["bus"]["epoch_s"]
    assert run.plots["time_us"].min() >= sj["mission_start_us"] >= 1_000_000_000


def test_fd_lines_carry_the_brs_flag(tmp_path: Path) -> None:
    run = simulate("many", tmp_path, "--duration", "20")
    assert all("##1" in ln for ln in run.log_lines)  # PROTOCOL.md: FD plots sent with BRS


def test_frames_of_different_radars_interleave(tmp_path: Path, dbc) -> None:
    run = simulate("many", tmp_path, "--duration", "300", "--seed", "5")
    ids = [f[1] for f in parse_log(run.log_lines)]
    radars = [i & 7 for i in ids]
    assert len(set(radars)) == 3
    switches = sum(1 for a, b in zip(radars, radars[1:]) if a != b)
    assert switches > len(radars) // 4


def test_azimuth_that_rounds_to_360_is_sent_as_zero(dbc) -> None:
    from radsim.codec import PlotCodec

    codec = PlotCodec(dbc)
    step = dbc.get_message_by_name("PlotB_R1").get_signal_by_name("Azimuth").scale
    for az_deg, raw_want in ((360.0 - 0.4 * step, 0), (360.0 - 0.6 * step, 65535),
                             (0.4 * step, 0), (180.0, 32768)):
        frames = codec.encode(1, 0, 7, 1_000_000_000, 1000.0, math.radians(az_deg), 0.01,
                              9, fd=False)
        b = dbc.get_message_by_name("PlotB_R1").decode(frames[1].data, scaling=False)
        assert b["Azimuth"] == raw_want, az_deg


def test_values_outside_the_dbc_are_refused_not_clamped(dbc) -> None:
    import cantools

    from radsim.codec import PlotCodec

    codec = PlotCodec(dbc)
    with pytest.raises(cantools.database.EncodeError):
        codec.encode(1, 0, 7, 1_000_000_000, -5.0, 0.1, 0.01, 9, fd=False)
    with pytest.raises(cantools.database.EncodeError):
        codec.encode(1, 0, 7, 1_000_000_000, 1000.0, 0.1, math.radians(91.0), 9, fd=True)
