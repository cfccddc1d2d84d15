"""Replay a candump log onto a CAN bus and record a bus into a candump log,
with python-can (interface 'socketcan' on Linux, 'virtual' in tests).

Pacing: frame i is sent when time.monotonic() reaches
start + (ts_i - ts_0) / speed, computed from the log's absolute timestamps, so
sleeping late never accumulates drift. A send that fails with a full transmit
queue (ENOBUFS, EAGAIN, python-can's "Transmit buffer full") is retried with a
short bounded exponential backoff; what still fails is counted.
"""

from __future__ import annotations

import errno
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Callable, Iterable, Protocol, Sequence, cast

import can

from .canlog import Frame, format_line

RETRYABLE_ERRNOS = (errno.ENOBUFS, errno.EAGAIN)


class BusLike(Protocol):
    def send(self, msg: can.Message, timeout: float | None = None) -> None: ...


def frame_to_message(f: Frame) -> can.Message:
    return can.Message(arbitration_id=f.can_id, data=f.data, is_extended_id=f.is_extended,
                       is_fd=f.is_fd, bitrate_switch=f.brs, error_state_indicator=f.esi,
                       is_remote_frame=f.is_remote, is_error_frame=f.is_error,
                       dlc=f.remote_len if f.is_remote else None, check=True)


def message_to_frame(msg: can.Message, channel: str, timestamp_us: int | None = None) -> Frame:
    ts = timestamp_us if timestamp_us is not None else int(round(msg.timestamp * 1e6))
    return Frame(ts, channel, msg.arbitration_id, bytes(msg.data),
                 is_extended=msg.is_extended_id, is_fd=msg.is_fd, brs=msg.bitrate_switch,
                 esi=msg.error_state_indicator, is_remote=msg.is_remote_frame,
                 is_error=msg.is_error_frame,
                 remote_len=msg.dlc if msg.is_remote_frame else 0)


def _retryable(e: can.CanError) -> bool:
    code = getattr(e, "error_code", None)
    return code in RETRYABLE_ERRNOS or "buffer full" in str(e).lower()


@dataclass
class SendStats:
    sent: int = 0
    failed: int = 0
    retries: int = 0
    errors: list[str] = field(default_factory=list)  # the first few error messages
    late_max_s: float = 0.0  # worst lateness of a send against its schedule
    wall_s: float = 0.0


def send_with_retry(bus: BusLike, msg: can.Message, stats: SendStats, *, attempts: int = 8,
                    first_backoff_s: float = 0.0005, max_backoff_s: float = 0.02,
                    sleep: Callable[[float], None] = time.sleep) -> bool:
    """Send msg; on a full tx queue retry up to attempts times with backoff
    (0.5 ms doubling, capped at 20 ms: at most ~70 ms in all). True if sent."""
    backoff = first_backoff_s
    for attempt in range(attempts):
        try:
            bus.send(msg, timeout=0.005)
            stats.sent += 1
            return True
        except can.CanError as e:
            if not _retryable(e) or attempt == attempts - 1:
                stats.failed += 1
                if len(stats.errors) < 10:
                    stats.errors.append(f"id {msg.arbitration_id:#x}: {e}")
                return False
            stats.retries += 1
            sleep(backoff)
            backoff = min(backoff * 2.0, max_backoff_s)
    return False  # not reached


def replay(frames: Sequence[Frame], bus: BusLike, *, speed: float | None = 1.0,
           progress: bool = False, clock: Callable[[], float] = time.monotonic,
           sleep: Callable[[float], None] = time.sleep) -> SendStats:
    """Send frames with their log timing scaled by speed (None: as fast as possible)."""
    stats = SendStats()
    if not frames:
        return stats
    if speed is not None and not speed > 0:
        raise ValueError("speed must be > 0")
    bar: Any = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(frames), unit="frame", mininterval=0.5)
    t0_log = frames[0].timestamp_us
    start = clock()
    try:
        for i, f in enumerate(frames):
            if speed is not None:
                due = start + (f.timestamp_us - t0_log) * 1e-6 / speed
                now = clock()
                if due > now:
                    sleep(due - now)
                else:
                    stats.late_max_s = max(stats.late_max_s, now - due)
            send_with_retry(bus, frame_to_message(f), stats, sleep=sleep)
            if bar is not None and (i & 63) == 63:
                bar.update(64)
        if bar is not None:
            bar.update(len(frames) - bar.n)
    finally:
        if bar is not None:
            bar.close()
    stats.wall_s = clock() - start
    return stats


def id_filters(ids: Iterable[int] | None) -> list[dict[str, Any]] | None:
    """python-can filters matching exactly the given ids (standard ids up to 0x7FF,
    extended above); None records everything."""
    if ids is None:
        return None
    out: list[dict[str, Any]] = []
    for i in ids:
        ext = i > 0x7FF
        out.append({"can_id": i, "can_mask": 0x1FFFFFFF if ext else 0x7FF, "extended": ext})
    return out


class Recorder:
    """Receive frames on a bus in a thread and write them as candump -L lines
    (receive timestamps from python-can, i.e. the kernel's for socketcan).
    radsim's own candump writer, not python-can's CanutilsLogWriter: it keeps
    an error frame's class bits in the id (python-can's writes every error
    frame as a bus error), keeps a timestamp that goes backwards (python-can's
    replaces it with the previous one) and prints the microseconds from an
    integer.

    Stops on stop(), after duration_s, or once idle_s passes without a recorded
    frame (counted from the start or from the last frame)."""

    def __init__(self, bus: can.BusABC, out: IO[str], channel: str, *,
                 ids: Iterable[int] | None = None, duration_s: float | None = None,
                 idle_s: float | None = None) -> None:
        self.bus = bus
        self.out = out
        self.channel = channel
        self.ids = None if ids is None else frozenset(ids)
        self.duration_s = duration_s
        self.idle_s = idle_s
        self.count = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.error: BaseException | None = None
        if ids is not None:
            bus.set_filters(cast(Any, id_filters(ids)))

    def _wanted(self, msg: can.Message) -> bool:
        # Also filtered in software: not every interface filters in hardware.
        return self.ids is None or msg.arbitration_id in self.ids

    def run(self) -> int:
        """Record in the calling thread until a stop condition; returns frames written."""
        start = time.monotonic()
        last = start
        try:
            while not self._stop.is_set():
                now = time.monotonic()
                if self.duration_s is not None and now - start >= self.duration_s:
                    break
                if self.idle_s is not None and now - last >= self.idle_s:
                    break
                timeout = 0.05
                if self.duration_s is not None:
                    timeout = min(timeout, max(0.0, start + self.duration_s - now))
                msg = self.bus.recv(timeout=timeout)
                if msg is None or not self._wanted(msg):
                    continue
                self.out.write(format_line(message_to_frame(msg, self.channel)) + "\n")
                self.count += 1
                last = time.monotonic()
        except BaseException as e:  # reported by the caller
            self.error = e
        self.out.flush()
        return self.count

    def start(self) -> None:
        self._thread = threading.Thread(target=self.run, name="radsim-recorder", daemon=True)
        self._thread.start()

    def stop(self, tail_s: float = 0.0) -> int:
        """Keep recording tail_s more seconds, then stop and join the thread."""
        if tail_s > 0:
            time.sleep(tail_s)
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        return self.count


def open_bus(interface: str, channel: str, fd: bool, **kw: Any) -> can.BusABC:
    """A python-can bus. For socketcan, fd=True enables CAN FD frames."""
    if interface == "socketcan":
        return can.Bus(interface=interface, channel=channel, fd=fd, **kw)
    return can.Bus(interface=interface, channel=channel, **kw)


def record_to_file(path: Path, bus: can.BusABC, channel: str, **kw: Any) -> int:
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        rec = Recorder(bus, fh, channel, **kw)
        n = rec.run()
        if rec.error is not None:
            raise rec.error
        return n
