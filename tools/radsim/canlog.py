"""CAN logs: read in every format python-can reads (read_frames), and the
candump -L format read and written here.

candump -L log lines: ``(sec.usec) IFACE ID#HEX`` (classic), ``ID##FHEX``
(CAN FD, F = flags nibble: 1 BRS, 2 ESI), ``ID#R`` / ``ID#R<len>`` (remote).

The format of can-utils' ``candump -L`` / ``canplayer``: standard ids are three
hex digits, extended ids eight, data bytes upper-case hex without separators.
Error frames carry CAN_ERR_FLAG (0x20000000) in an eight-digit id. Timestamps
are kept as integer microseconds so that an epoch-sized value keeps its
microsecond digit exactly.

Why candump -L has its own reader and writer: python-can's CanutilsLogReader
and CanutilsLogWriter go through float seconds, drop what the error frames
carry (the reader turns an error frame of another class than bus error into
an extended data frame, the writer writes every error frame as a bus error)
and the writer replaces a timestamp that goes backwards with the previous
one; the bad-frame logs of tests/e2e and tests/regd are made of exactly
those. Every other format (ASC, BLF, MF4 when asammdf is
installed, TRC, CSV, SQLite, and candump files with other suffixes python-can
recognises) is read through python-can's own readers (can.LogReader).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Iterable, Iterator

CAN_EFF_FLAG = 0x80000000
CAN_RTR_FLAG = 0x40000000
CAN_ERR_FLAG = 0x20000000
CAN_SFF_MASK = 0x7FF
CAN_EFF_MASK = 0x1FFFFFFF
CANFD_BRS = 0x01
CANFD_ESI = 0x02
FD_LENGTHS = (0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64)

_LINE = re.compile(r"^\((\d+)\.(\d{6})\)\s+(\S+)\s+([0-9A-Fa-f]+)(#.*)$")


class LogFormatError(ValueError):
    """A line is not in candump -L format (message names the line number)."""


@dataclass(frozen=True)
class Frame:
    """One CAN frame with its log timestamp (integer microseconds)."""

    timestamp_us: int
    channel: str
    can_id: int  # identifier only, no flag bits
    data: bytes
    is_extended: bool = False
    is_fd: bool = False
    brs: bool = False
    esi: bool = False
    is_remote: bool = False
    is_error: bool = False
    remote_len: int = 0  # DLC of a remote frame

    def __post_init__(self) -> None:
        limit = CAN_EFF_MASK if (self.is_extended or self.is_error) else CAN_SFF_MASK
        if not 0 <= self.can_id <= limit:
            raise ValueError(f"can id {self.can_id:#x} out of range")
        if self.is_fd:
            if len(self.data) not in FD_LENGTHS:
                raise ValueError(f"CAN FD length {len(self.data)} is not a valid FD length")
        elif len(self.data) > 8:
            raise ValueError("classic CAN frames carry at most 8 bytes")


def format_line(f: Frame) -> str:
    """The candump -L line for f (no newline)."""
    ts = f"({f.timestamp_us // 1_000_000}.{f.timestamp_us % 1_000_000:06d})"
    if f.is_error:
        ident = f"{f.can_id | CAN_ERR_FLAG:08X}"
    elif f.is_extended:
        ident = f"{f.can_id:08X}"
    else:
        ident = f"{f.can_id:03X}"
    if f.is_fd:
        flags = (CANFD_BRS if f.brs else 0) | (CANFD_ESI if f.esi else 0)
        body = f"##{flags:X}{f.data.hex().upper()}"
    elif f.is_remote:
        body = "#R" + (str(f.remote_len) if f.remote_len else "")
    else:
        body = "#" + f.data.hex().upper()
    return f"{ts} {f.channel} {ident}{body}"


def parse_line(line: str, lineno: int = 0) -> Frame:
    """Parse one candump -L line. Raises LogFormatError."""
    m = _LINE.match(line.strip())
    if not m:
        raise LogFormatError(f"line {lineno}: not a candump -L line: {line.strip()[:80]!r}")
    sec, usec, chan, ident, rest = m.groups()
    ts = int(sec) * 1_000_000 + int(usec)
    raw_id = int(ident, 16)
    if len(ident) == 3:
        ext, err, can_id = False, False, raw_id
    elif len(ident) == 8:
        err = bool(raw_id & CAN_ERR_FLAG)
        ext = not err
        can_id = raw_id & CAN_EFF_MASK
    else:
        raise LogFormatError(f"line {lineno}: id must have 3 or 8 hex digits: {ident}")
    try:
        if rest.startswith("##"):
            if len(rest) < 3:
                raise LogFormatError(f"line {lineno}: CAN FD frame without flags")
            flags = int(rest[2], 16)
            data = bytes.fromhex(rest[3:])
            return Frame(ts, chan, can_id, data, is_extended=ext, is_fd=True,
                         brs=bool(flags & CANFD_BRS), esi=bool(flags & CANFD_ESI))
        body = rest[1:]
        if body[:1] in ("R", "r"):
            rlen = int(body[1:]) if body[1:] else 0
            return Frame(ts, chan, can_id, b"", is_extended=ext, is_remote=True, remote_len=rlen)
        if "_" in body:  # candump's optional "_<dlc>" suffix for len 8 with DLC > 8
            body = body.split("_", 1)[0]
        data = bytes.fromhex(body)
        return Frame(ts, chan, can_id, data, is_extended=ext, is_error=err)
    except ValueError as e:
        if isinstance(e, LogFormatError):
            raise
        raise LogFormatError(f"line {lineno}: {e}") from e


def read_log(path: str | Path) -> list[Frame]:
    """All frames of a candump -L file, in file order. Blank lines are skipped."""
    return list(iter_log(path))


def iter_log(path: str | Path) -> Iterator[Frame]:
    with open(path, "r", encoding="ascii") as fh:
        for i, line in enumerate(fh, 1):
            if line.strip():
                yield parse_line(line, i)


def write_log(path: str | Path | IO[str], frames: Iterable[Frame]) -> int:
    """Write frames as candump -L lines; returns the number of lines."""
    n = 0
    if isinstance(path, (str, Path)):
        with open(path, "w", encoding="ascii", newline="\n") as fh:
            for f in frames:
                fh.write(format_line(f) + "\n")
                n += 1
    else:
        for f in frames:
            path.write(format_line(f) + "\n")
            n += 1
    return n


# Suffixes read as candump -L by the reader above (python-can maps .log to
# its candump reader too; .txt is what `candump -l` users often choose).
CANDUMP_SUFFIXES = (".log", ".candump", ".txt")


def _is_candump(path: Path) -> bool:
    if path.suffix.lower() in CANDUMP_SUFFIXES:
        return True
    try:
        with open(path, "rb") as fh:
            head = fh.read(64)
    except OSError:
        return False
    return _LINE.match(head.split(b"\n", 1)[0].decode("ascii", "replace").strip()) is not None


def frame_of_message(msg: Any, channel: str = "can0") -> Frame:
    """A python-can Message as a Frame (timestamp rounded to microseconds)."""
    ch = str(msg.channel) if msg.channel is not None else channel
    ts = int(round(float(msg.timestamp) * 1e6))
    if msg.is_error_frame:
        return Frame(ts, ch, int(msg.arbitration_id) & CAN_EFF_MASK, bytes(msg.data or b""),
                     is_error=True)
    return Frame(ts, ch, int(msg.arbitration_id), bytes(msg.data or b""),
                 is_extended=bool(msg.is_extended_id), is_fd=bool(msg.is_fd),
                 brs=bool(msg.bitrate_switch), esi=bool(msg.error_state_indicator),
                 is_remote=bool(msg.is_remote_frame),
                 remote_len=int(msg.dlc) if msg.is_remote_frame else 0)


def read_frames(path: str | Path) -> list[Frame]:
    """Every frame of a CAN log in file order, in any format python-can reads:
    candump -L through this module's reader (exact integer microseconds,
    error classes), anything else through can.LogReader (ASC, BLF, MF4 with
    asammdf, TRC, CSV, SQLite; gzip-compressed files too). Raises
    LogFormatError for a file python-can cannot read, OSError for a missing one."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(2, "No such file or directory", str(p))
    if _is_candump(p):
        return read_log(p)
    import can

    try:
        reader = can.LogReader(str(p))
    except OSError:
        raise
    except Exception as e:  # an unknown suffix, a missing optional reader, a bad header
        raise LogFormatError(f"{p}: not a log python-can reads ({type(e).__name__}: "
                             f"{e})") from None
    try:
        return [frame_of_message(m) for m in reader]
    except Exception as e:  # python-can's readers raise what their parsers raise
        raise LogFormatError(f"{p}: {type(e).__name__}: {e}") from None
    finally:
        reader.stop()
