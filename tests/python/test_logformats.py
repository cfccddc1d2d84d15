"""Log input in every format python-can reads (radsim.canlog.read_frames):
ASC, BLF, gzip-compressed candump, MF4 when asammdf is installed, and
candump -L through radsim's own reader, which keeps what python-can's loses.

Needs the shared library (build/src/libradreg.so or $RADREG_LIB) for the
evaluate test."""

from __future__ import annotations

import json
from pathlib import Path

import can
import pytest

from radsim.canio import frame_to_message
from radsim.canlog import CAN_ERR_FLAG, Frame, LogFormatError, read_frames, read_log, write_log
from radsim.cli import main

from conftest import SCENARIOS, corrected_log


def _write_with_python_can(path: Path, frames: list[Frame]) -> None:
    with can.Logger(str(path)) as w:
        for f in frames:
            m = frame_to_message(f)
            m.timestamp = f.timestamp_us / 1e6
            m.channel = f.channel
            w.on_message_received(m)


@pytest.fixture(scope="module")
def sim_frames(tmp_path_factory: pytest.TempPathFactory) -> list[Frame]:
    out = tmp_path_factory.mktemp("fmt")
    assert main(["simulate", str(SCENARIOS / "many.toml"), "--out", str(out), "-q",
                 "--duration", "20", "--fd"]) == 0
    frames = read_log(out / "plots.log")[:300]
    assert any(f.is_fd for f in frames)
    return frames + [Frame(frames[-1].timestamp_us + 10, "vcan0", 0x1ABCDEF, b"\x01",
                           is_extended=True)]


def _key(f: Frame) -> tuple[object, ...]:
    return (f.can_id, f.data, f.is_fd, f.brs, f.is_extended, f.is_remote, f.is_error)


@pytest.mark.parametrize("suffix,absolute", [(".blf", True), (".log.gz", True),
                                             (".asc", False), (".mf4", True)])
def test_python_can_formats_read_back(tmp_path: Path, sim_frames: list[Frame], suffix: str,
                                      absolute: bool) -> None:
    if suffix == ".mf4":
        pytest.importorskip("asammdf", reason="MF4 needs python-can's [mf4] extra (asammdf)")
    p = tmp_path / f"plots{suffix}"
    _write_with_python_can(p, sim_frames)
    got = read_frames(p)
    assert [_key(f) for f in got] == [_key(f) for f in sim_frames]
    t0, g0 = sim_frames[0].timestamp_us, got[0].timestamp_us
    if absolute:
        assert [f.timestamp_us for f in got] == [f.timestamp_us for f in sim_frames]
    else:  # ASC stores times relative to its start, to the microsecond
        assert [f.timestamp_us - g0 for f in got] == [f.timestamp_us - t0 for f in sim_frames]


def test_candump_keeps_error_classes_and_microseconds(tmp_path: Path) -> None:
    """Why candump -L has radsim's own reader: python-can's CanutilsLogReader
    drops the error class of an error frame (and goes through float seconds)."""
    err = Frame(1_700_000_000_000_001, "vcan0", 0x004, b"\x00\x10\x00\x00\x00\x00\x00\x00",
                is_error=True)  # controller problem, not a bus error
    ok = Frame(1_700_000_000_999_999, "vcan0", 0x123, b"\xAA")
    p = tmp_path / "e.log"
    write_log(p, [err, ok])
    assert read_frames(p) == [err, ok]
    theirs = list(can.LogReader(str(p)))
    lost = not theirs[0].is_error_frame or (theirs[0].arbitration_id & ~CAN_ERR_FLAG) != 0x004
    assert lost, "python-can now keeps error classes: read candump through it too (radsim.canlog)"


def test_unreadable_and_missing_logs(tmp_path: Path) -> None:
    bad = tmp_path / "x.blf"
    bad.write_bytes(b"not a blf file at all")
    with pytest.raises(LogFormatError):
        read_frames(bad)
    unknown = tmp_path / "x.weird"
    unknown.write_text("hello\n")
    with pytest.raises(LogFormatError):
        read_frames(unknown)
    with pytest.raises(FileNotFoundError):
        read_frames(tmp_path / "none.blf")


def test_evaluate_from_a_blf_recording_equals_the_candump_one(tmp_path: Path) -> None:
    from radsim.regdconf import write_regd_ini

    sim = tmp_path / "sim"
    assert main(["simulate", str(SCENARIOS / "paper.toml"), "--out", str(sim), "-q",
                 "--duration", "300", "--seed", "2"]) == 0
    log = corrected_log(sim)
    blf = tmp_path / "bus.blf"
    _write_with_python_can(blf, read_log(log))
    ini = write_regd_ini(sim / "scenario.json", tmp_path / "regd.ini")
    docs = []
    for src in (log, blf):
        js = tmp_path / f"{src.suffix}.json"
        assert main(["evaluate", "--from-log", str(src), "--config", str(ini), "--json",
                     str(js), "-q"]) == 0
        d = json.loads(js.read_text())
        del d["source"]
        docs.append(d)
    assert docs[0] == docs[1]
    assert docs[0]["residuals"]["1"]["compared"] > 50
