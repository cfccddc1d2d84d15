"""Plot frames encoded and decoded with cantools from drivers/can/radreg.dbc.

The DBC is the single source of truth for ids, bit layouts, scales and ranges:
nothing here knows a bit position. Message names follow the DBC:
PlotA_R<n> + PlotB_R<n> (classic CAN, one plot = two frames sharing a rolling
Counter), PlotFD_R<n> (one CAN FD frame). Angles are degrees on the bus and
radians in this package.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cantools
from cantools.database.can import Database, Message

# The DBC shipped as package data. In a checkout data/radreg.dbc is a symbolic
# link to drivers/can/radreg.dbc (the source of truth); a built wheel holds a
# copy of it (tests/python/test_package.py checks the two are equal).
PACKAGE_DBC = Path(__file__).resolve().parent / "data" / "radreg.dbc"
DEFAULT_DBC = PACKAGE_DBC
SIGNAL_NAMES = ("Counter", "Track", "Timestamp", "Range", "Azimuth", "Elevation", "Quality")


def dbc_path(override: str | os.PathLike[str] | None = None) -> Path:
    """The DBC to use: the argument, else $RADREG_DBC, else the one shipped
    with the package (radsim/data/radreg.dbc)."""
    if override:
        return Path(override)
    env = os.environ.get("RADREG_DBC")
    return Path(env) if env else DEFAULT_DBC


def load_dbc(path: str | os.PathLike[str] | None = None) -> Database:
    db = cantools.database.load_file(str(dbc_path(path)), strict=True)
    assert isinstance(db, Database)
    return db


@dataclass(frozen=True)
class EncodedFrame:
    can_id: int
    data: bytes
    is_fd: bool
    brs: bool
    is_extended: bool
    message: str


@dataclass(frozen=True)
class PlotValues:
    """A plot's physical values as carried on the bus (after quantisation)."""

    counter: int
    track: int
    time_us: int
    range_m: float
    azimuth_rad: float
    elevation_rad: float
    quality: int


def _limit(v: float | None) -> float:
    """A signal's minimum / maximum; the radreg DBC gives every plot signal both."""
    if v is None:
        raise ValueError("drivers/can/radreg.dbc: a plot signal has no min/max")
    return float(v)


def _brs(db: Database, msg: Message) -> bool:
    """Bit-rate switch for an FD message: the message's CANFD_BRS attribute, else the
    DBC's default for it, else on."""
    if msg.dbc is not None and "CANFD_BRS" in msg.dbc.attributes:
        return str(msg.dbc.attributes["CANFD_BRS"].value) == "1"
    if db.dbc is not None and "CANFD_BRS" in db.dbc.attribute_definitions:
        return str(db.dbc.attribute_definitions["CANFD_BRS"].default_value) == "1"
    return True


class PlotCodec:
    """Encode / decode the plots of radars 0..7 with the DBC."""

    def __init__(self, db: Database | None = None) -> None:
        self.db = db if db is not None else load_dbc()
        self._a: dict[int, Message] = {}
        self._b: dict[int, Message] = {}
        self._fd: dict[int, Message] = {}
        for rid in range(8):
            self._a[rid] = self.db.get_message_by_name(f"PlotA_R{rid}")
            self._b[rid] = self.db.get_message_by_name(f"PlotB_R{rid}")
            self._fd[rid] = self.db.get_message_by_name(f"PlotFD_R{rid}")
        sig = self._b[0].get_signal_by_name
        self.az_scale_deg = float(sig("Azimuth").scale)
        self.az_max_deg = _limit(sig("Azimuth").maximum)
        self.range_step_m = float(sig("Range").scale)
        self.el_step_deg = float(sig("Elevation").scale)
        self.el_min_deg = _limit(sig("Elevation").minimum)
        self.el_max_deg = _limit(sig("Elevation").maximum)
        self.range_min_m = _limit(sig("Range").minimum)
        self.range_max_m = _limit(sig("Range").maximum)
        self.track_max = int(_limit(self._a[0].get_signal_by_name("Track").maximum))
        self.counter_modulus = int(_limit(self._a[0].get_signal_by_name("Counter").maximum)) + 1
        self.brs = {rid: _brs(self.db, self._fd[rid]) for rid in range(8)}

    # ---- quantisation helpers ------------------------------------------
    def azimuth_deg_for_bus(self, az_rad: float) -> float:
        """Azimuth in degrees inside the signal's range: values that round to
        360 degrees are sent as 0 (the same direction)."""
        d = math.degrees(az_rad) % 360.0
        if d > self.az_max_deg:
            d = 0.0 if d >= self.az_max_deg + self.az_scale_deg / 2 else self.az_max_deg
        return d

    def representable(self, range_m: float, el_rad: float) -> bool:
        """Whether range and elevation lie inside the DBC's signal ranges."""
        el = math.degrees(el_rad)
        return (self.range_min_m <= range_m <= self.range_max_m
                and self.el_min_deg <= el <= self.el_max_deg)

    # ---- encode / decode -----------------------------------------------
    def encode(self, radar: int, counter: int, track: int, time_us: int, range_m: float,
               azimuth_rad: float, elevation_rad: float, quality: int, fd: bool
               ) -> list[EncodedFrame]:
        """The frame(s) of one plot: [PlotA, PlotB] or [PlotFD].

        Raises cantools EncodeError if a value is outside its signal's range
        (the DBC's range check)."""
        az = self.azimuth_deg_for_bus(azimuth_rad)
        el = math.degrees(elevation_rad)
        part_a = {"Counter": counter, "Track": track, "Timestamp": time_us}
        part_b = {"Counter": counter, "Range": range_m, "Azimuth": az, "Elevation": el,
                  "Quality": quality}
        if fd:
            m = self._fd[radar]
            data = m.encode({**part_a, **part_b}, strict=True)
            return [EncodedFrame(m.frame_id, bytes(data), True, self.brs[radar],
                                 m.is_extended_frame, m.name)]
        out = []
        for m, vals in ((self._a[radar], part_a), (self._b[radar], part_b)):
            data = m.encode(vals, strict=True)
            out.append(EncodedFrame(m.frame_id, bytes(data), False, False,
                                    m.is_extended_frame, m.name))
        return out

    def decode(self, can_id: int, data: bytes) -> tuple[str, dict[str, Any]]:
        """(message name, physical signal values) of one frame (cantools)."""
        m = self.db.get_message_by_frame_id(can_id)
        decoded = m.decode(data, decode_choices=False, scaling=True)
        assert isinstance(decoded, dict)
        return m.name, dict(decoded)


def plot_from_signals(a: dict[str, Any], b: dict[str, Any]) -> PlotValues:
    """Join decoded part A and part B (or one FD frame twice) into physical values."""
    return PlotValues(counter=int(a["Counter"]), track=int(a["Track"]),
                      time_us=int(a["Timestamp"]), range_m=float(b["Range"]),
                      azimuth_rad=math.radians(float(b["Azimuth"])),
                      elevation_rad=math.radians(float(b["Elevation"])),
                      quality=int(b["Quality"]))


def regd_output_ids(db: Database | None = None) -> list[int]:
    """Frame ids of every message the DBC says regd sends (node 'Regd'):
    corrected plots, bias estimates, heartbeat."""
    db = db if db is not None else load_dbc()
    return sorted(m.frame_id for m in db.messages if "Regd" in m.senders)
