"""Injector and recorder over python-can's in-process 'virtual' interface (no
kernel CAN needed), the candump -L codec, and send retries on a full queue."""

from __future__ import annotations

import errno
import io
import shutil
import subprocess
import threading
import time
import uuid
from pathlib import Path

import can
import pytest

from conftest import parse_log, simulate
from radsim import canio
from radsim.canlog import Frame, LogFormatError, format_line, parse_line, read_log, write_log
from radsim.cli import main


def _channel() -> str:
    return f"radsim-test-{uuid.uuid4().hex[:8]}"


def _frames(n: int, span_s: float, t0_us: int = 1_700_001_000_000_000) -> list[Frame]:
    step = int(span_s * 1e6 / max(n - 1, 1))
    return [Frame(t0_us + i * step, "vcan0", 0x100 + (i % 8), bytes([i & 0xFF, i >> 8, 1, 2]))
            for i in range(n)]


class _Collector:
    """Receives on a virtual channel in a thread, keeping every message."""

    def __init__(self, channel: str) -> None:
        self.bus = can.Bus(interface="virtual", channel=channel)
        self.msgs: list[can.Message] = []
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            m = self.bus.recv(timeout=0.02)
            if m is not None:
                self.msgs.append(m)

    def close(self) -> list[can.Message]:
        time.sleep(0.1)
        self._stop.set()
        self._t.join()
        self.bus.shutdown()
        return self.msgs


# ---- candump -L codec ----------------------------------------------------

@pytest.mark.parametrize("line", [
    "(1700001000.000001) vcan0 101#0123456789ABCDEF",
    "(0.000000) can1 7FF#",
    "(1700001000.500000) vcan0 12345678#DEAD",
    "(1700001000.500000) vcan0 110##100112233445566778899AABBCCDDEEFF",
    "(1700001000.500000) vcan0 110##3",
    "(1.000000) vcan0 123#R",
    "(1.000000) vcan0 123#R4",
    "(1.000000) vcan0 20000080#0000000000000000",
])
def test_candump_lines_round_trip(line: str) -> None:
    assert format_line(parse_line(line)) == line


@pytest.mark.parametrize("line", ["", "(1.5) vcan0 101#00", "(1.000000) vcan0 1#00",
                                  "(1.000000) vcan0 101#0", "(1.000000) vcan0 101#00112233445566778899",
                                  "(1.000000) vcan0 110##1001122334455667788"])
def test_candump_bad_lines_are_rejected(line: str) -> None:
    with pytest.raises(LogFormatError):
        parse_line(line)


def test_plots_log_reads_with_python_can_and_can_utils(tmp_path: Path) -> None:
    run = simulate("paper", tmp_path, "--duration", "30")
    ours = read_log(tmp_path / "plots.log")
    theirs = list(can.CanutilsLogReader(str(tmp_path / "plots.log")))
    assert len(ours) == len(theirs) == len(run.log_lines)
    for a, b in zip(ours, theirs):
        assert a.can_id == b.arbitration_id and a.data == bytes(b.data)
        assert abs(a.timestamp_us * 1e-6 - b.timestamp) < 1e-6
    if shutil.which("log2asc"):  # can-utils' own parser of the candump -L format
        r = subprocess.run(["log2asc", "-I", str(tmp_path / "plots.log"), "-O",
                            str(tmp_path / "plots.asc"), "vcan0"], capture_output=True)
        assert r.returncode == 0, r.stderr
        body = [ln for ln in (tmp_path / "plots.asc").read_text().splitlines()
                if " Rx " in ln]
        assert len(body) == len(ours)


# ---- replay --------------------------------------------------------------

def test_replay_at_100x_keeps_timing_and_delivers_every_frame_in_order() -> None:
    ch = _channel()
    frames = _frames(300, span_s=30.0)  # 30 s of log -> 0.3 s at 100x
    col = _Collector(ch)
    tx = can.Bus(interface="virtual", channel=ch)
    try:
        stats = canio.replay(frames, tx, speed=100.0)
    finally:
        tx.shutdown()
    got = col.close()
    assert stats.sent == 300 and stats.failed == 0
    assert 0.3 * 0.98 <= stats.wall_s < 0.3 + 2.0  # generous upper bound
    assert [(m.arbitration_id, bytes(m.data)) for m in got] == \
        [(f.can_id, f.data) for f in frames]
    # the receive times follow the log's shape, scaled: the midpoint arrives near
    # the middle of the replay, not at its start (a sender that ignored the
    # timing would put all frames within a few ms)
    mid = got[150].timestamp - got[0].timestamp
    assert 0.1 < mid < 0.1 + 0.15 + 0.5 * (stats.wall_s - 0.3)


def test_pacing_does_not_accumulate_oversleep() -> None:
    """Each sleep overshoots by 2 ms; sends stay within one overshoot of their
    schedule instead of drifting by 2 ms per frame."""
    now = [0.0]
    sent_at: list[float] = []

    def clock() -> float:
        return now[0]

    def sleep(s: float) -> None:
        now[0] += s + 0.002

    class Bus:
        def send(self, msg: can.Message, timeout: float | None = None) -> None:
            sent_at.append(now[0])

    frames = _frames(101, span_s=1.0)  # one every 10 ms
    canio.replay(frames, Bus(), speed=1.0, clock=clock, sleep=sleep)
    for i, t in enumerate(sent_at):
        assert i * 0.01 <= t <= i * 0.01 + 0.0021


def test_afap_does_not_sleep() -> None:
    slept: list[float] = []

    class Bus:
        def send(self, msg: can.Message, timeout: float | None = None) -> None:
            pass

    stats = canio.replay(_frames(50, 100.0), Bus(), speed=None, sleep=slept.append)
    assert stats.sent == 50 and slept == []


class _FlakyBus:
    """Fails with ENOBUFS on the first `fail` attempts of every send."""

    def __init__(self, fail: int, code: int = errno.ENOBUFS) -> None:
        self.fail, self.code, self.attempts, self.ok = fail, code, 0, 0
        self._left = fail

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self.attempts += 1
        if self._left > 0:
            self._left -= 1
            raise can.CanOperationError("Failed to transmit: No buffer space", self.code)
        self._left = self.fail
        self.ok += 1


def test_enobufs_is_retried_with_bounded_backoff() -> None:
    naps: list[float] = []
    bus = _FlakyBus(fail=3)
    stats = canio.replay(_frames(10, 0.0), bus, speed=None, sleep=naps.append)
    assert stats.sent == 10 and stats.failed == 0 and stats.retries == 30
    assert naps[:3] == [0.0005, 0.001, 0.002]
    assert max(naps) <= 0.02


def test_persistent_enobufs_is_counted_as_failed() -> None:
    naps: list[float] = []
    bus = _FlakyBus(fail=10**9)
    stats = canio.replay(_frames(3, 0.0), bus, speed=None, sleep=naps.append)
    assert stats.sent == 0 and stats.failed == 3
    assert sum(naps) < 3 * 0.1  # bounded: under 100 ms per frame
    assert "No buffer space" in stats.errors[0]


def test_other_send_errors_are_not_retried() -> None:
    bus = _FlakyBus(fail=1, code=errno.ENETDOWN)
    stats = canio.replay(_frames(1, 0.0), bus, speed=None, sleep=lambda s: None)
    assert stats.failed == 1 and stats.retries == 0 and bus.attempts == 1


def test_cli_inject_exits_nonzero_when_sends_fail(tmp_path: Path, monkeypatch) -> None:
    log = tmp_path / "in.log"
    write_log(log, _frames(5, 0.0))
    monkeypatch.setattr(canio, "open_bus", lambda *a, **k: _ShutBus(_FlakyBus(10**9)))
    monkeypatch.setattr(canio.time, "sleep", lambda s: None)
    assert main(["inject", str(log), "--afap", "-q"]) == 1


class _ShutBus:
    def __init__(self, inner: _FlakyBus) -> None:
        self.inner = inner

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self.inner.send(msg, timeout)

    def shutdown(self) -> None:
        pass


# ---- recorder --------------------------------------------------------------

def test_recorder_filters_ids_and_writes_candump_lines() -> None:
    ch = _channel()
    rx = can.Bus(interface="virtual", channel=ch)
    buf = io.StringIO()
    rec = canio.Recorder(rx, buf, "vcan0", ids=[0x180, 0x200, 0x700], idle_s=0.5)
    rec.start()
    tx = can.Bus(interface="virtual", channel=ch)
    want = []
    for i in range(40):
        cid = [0x101, 0x180, 0x109, 0x200, 0x700][i % 5]
        tx.send(can.Message(arbitration_id=cid, data=bytes([i]), is_extended_id=False))
        if cid in (0x180, 0x200, 0x700):
            want.append((cid, bytes([i])))
    n = rec.stop(tail_s=0.2)
    tx.shutdown()
    rx.shutdown()
    lines = buf.getvalue().splitlines()
    assert n == len(lines) == len(want)
    assert [(f[1], f[3]) for f in parse_log(lines)] == want
    ts = [f[0] for f in parse_log(lines)]
    assert ts == sorted(ts) and abs(ts[0] / 1e6 - time.time()) < 60  # receive times


def test_recorder_until_idle_stops_by_itself(tmp_path: Path) -> None:
    ch = _channel()
    t = time.monotonic()
    assert main(["record", "--interface", "virtual", "--channel", ch, "--out",
                 str(tmp_path / "r.log"), "--until-idle", "0.3", "-q"]) == 0
    assert 0.25 < time.monotonic() - t < 5.0
    assert (tmp_path / "r.log").read_text() == ""


def test_cli_inject_records_what_a_daemon_answers(tmp_path: Path) -> None:
    """One process injects and records; a fake 'regd' answers each PlotB with a
    CorrPlotB: the recorder, on regd's ids from the DBC by default, gets only those."""
    sim = simulate("paper", tmp_path / "sim", "--duration", "20")
    ch = _channel()
    fake = can.Bus(interface="virtual", channel=ch)
    stop = threading.Event()

    def regd() -> None:
        while not stop.is_set():
            m = fake.recv(timeout=0.02)
            if m is not None and 0x108 <= m.arbitration_id <= 0x10F:
                fake.send(can.Message(arbitration_id=m.arbitration_id + 0x80, data=m.data,
                                      is_extended_id=False))

    th = threading.Thread(target=regd, daemon=True)
    th.start()
    rec = tmp_path / "regd.log"
    try:
        rc = main(["inject", str(tmp_path / "sim" / "plots.log"), "--interface", "virtual",
                   "--channel", ch, "--speed", "200", "--record", str(rec),
                   "--record-tail", "0.3", "--no-progress", "-q"])
    finally:
        stop.set()
        th.join()
        fake.shutdown()
    assert rc == 0
    got = parse_log(rec.read_text().splitlines())
    sent_b = [f for f in parse_log(sim.log_lines) if 0x108 <= f[1] <= 0x10F]
    assert [(g[1], g[3]) for g in got] == [(b[1] + 0x80, b[3]) for b in sent_b]


def test_cli_inject_help_mentions_the_essentials(capsys) -> None:
    with pytest.raises(SystemExit):
        main(["inject", "--help"])
    text = capsys.readouterr().out
    for word in ("--speed", "--afap", "--record", "ENOBUFS", "exit status"):
        assert word in text
