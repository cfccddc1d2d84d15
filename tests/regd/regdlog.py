"""Reading regd's inputs and outputs for the tests: candump -L logs (plain
parser, no can-utils needed), the frames regd publishes decoded with cantools
from drivers/can/radreg.dbc, and the --estimates-out JSON lines.

The decoding is by the DBC, not by regd's codec, so a layout mistake in regd
cannot hide itself. Angles come out of cantools in degrees (the DBC's unit).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Iterable, Iterator

import cantools
import cantools.database
import numpy as np

LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})"
                  r"(?:#(R\d?|[0-9A-Fa-f]*)|##([0-9A-Fa-f])([0-9A-Fa-f]*))(?: [RT])?$")
ERR_FLAG = 0x20000000
EFF_FLAG = 0x80000000


@dataclass(frozen=True)
class Frame:
    t_us: int
    ifname: str
    can_id: int          # 11 or 29 bits; error frames: the error class bits
    data: bytes
    fd: bool = False
    extended: bool = False
    error: bool = False
    rtr: bool = False

    def line(self) -> str:
        sec, us = divmod(self.t_us, 1_000_000)
        if self.error:
            ident = f"{ERR_FLAG | self.can_id:08X}"
        elif self.extended:
            ident = f"{self.can_id:08X}"
        else:
            ident = f"{self.can_id:03X}"
        if self.rtr:
            body = f"{ident}#R"
        elif self.fd:
            body = f"{ident}##1{self.data.hex().upper()}"
        else:
            body = f"{ident}#{self.data.hex().upper()}"
        return f"({sec:010d}.{us:06d}) {self.ifname} {body}"


def parse_line(text: str) -> Frame:
    m = LINE.match(text.strip())
    if m is None:
        raise ValueError(f"not a candump -L line: {text!r}")
    t = int(m.group(1)) * 1_000_000 + int(m.group(2))
    ident = int(m.group(4), 16)
    extended = len(m.group(4)) == 8 and not ident & ERR_FLAG
    error = bool(ident & ERR_FLAG)
    if m.group(6) is not None:
        return Frame(t, m.group(3), ident & 0x1FFFFFFF, bytes.fromhex(m.group(7)), fd=True,
                     extended=extended)
    payload = m.group(5)
    if payload.startswith("R"):
        return Frame(t, m.group(3), ident, b"", rtr=True, extended=extended)
    return Frame(t, m.group(3), ident & 0x1FFFFFFF, bytes.fromhex(payload),
                 extended=extended, error=error)


def read_log(path: Path) -> list[Frame]:
    return [parse_line(line) for line in path.read_text().splitlines() if line.strip()]


def write_log(path: Path, frames: Iterable[Frame]) -> Path:
    path.write_text("".join(f.line() + "\n" for f in frames))
    return path


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def retime(f: Frame, t_us: int) -> Frame:
    return replace(f, t_us=t_us)


# ---- decoding regd's output ------------------------------------------------

@dataclass
class Bias:
    t_us: int
    radar: int
    counter: int
    status: str
    range_m: float
    azimuth_deg: float
    elevation_deg: float
    estimator: str = ""
    quality: float = 0.0
    samples: int = 0


@dataclass
class CorrPlot:
    t_us: int
    radar: int
    counter: int
    track: int
    timestamp_us: int
    range_m: float
    azimuth_deg: float
    elevation_deg: float
    quality: int
    fd: bool


@dataclass
class Burst:
    t_us: int
    sequence: int
    state: str
    pages: dict[int, dict[str, Any]]


@dataclass
class PlatformPage:
    """One Platform_R<n> page (issue 13): one parameter of the extended model,
    in DBC units (m, deg, s)."""
    t_us: int
    radar: int
    counter: int
    name: str          # SiteX .. Clock (the Page value)
    status: str        # off, unobservable, estimated, zero
    value: float
    std_error: float


class Decoder:
    def __init__(self, dbc: Path) -> None:
        self.db = cantools.database.load_file(str(dbc))

    def _decode(self, f: Frame) -> tuple[str, dict[str, Any]]:
        msg = self.db.get_message_by_frame_id(f.can_id)
        sig = msg.decode(f.data, decode_choices=True, scaling=True)
        return msg.name, {k: (str(v) if hasattr(v, "name") else v) for k, v in sig.items()}

    def outputs(self, frames: Iterable[Frame], same_time: bool = True
                ) -> Iterator[tuple[str, Any]]:
        """Yield ("bias", Bias) once per estimate (page 0 + page 1 joined),
        ("corr", CorrPlot), ("heartbeat", Burst) in output order. Fails on a
        page 1 without its page 0, a CorrPlotB without its A, an incomplete burst.
        same_time: the pages of a message carry one timestamp (a replay's
        virtual time; not so in a live recording)."""
        pending_bias: dict[int, Bias] = {}
        pending_a: dict[int, tuple[Frame, dict[str, Any]]] = {}
        burst: Burst | None = None
        for f in frames:
            name, s = self._decode(f)
            if name.startswith("Bias_R"):
                r = int(name[6:])
                if s["Page"] == "Estimate":
                    assert r not in pending_bias, f"two page 0 in a row for radar {r}"
                    pending_bias[r] = Bias(f.t_us, r, int(s["Counter"]), str(s["Status"]).lower(),
                                           float(s["BiasRange"]), float(s["BiasAzimuth"]),
                                           float(s["BiasElevation"]))
                else:
                    b = pending_bias.pop(r)
                    assert b.counter == int(s["Counter"]), "page 1 counter differs from page 0"
                    assert b.status == str(s["Status"]).lower(), "page 1 status differs"
                    assert b.t_us == f.t_us or not same_time
                    b.estimator = str(s["Estimator"]).lower().replace("_", "-")
                    b.quality = float(s["Quality"])
                    b.samples = int(s["Samples"])
                    yield "bias", b
            elif name.startswith("CorrPlotA_R"):
                r = int(name[11:])
                assert r not in pending_a, f"CorrPlotA of radar {r} without its B"
                pending_a[r] = (f, s)
            elif name.startswith("CorrPlotB_R"):
                r = int(name[11:])
                fa, sa = pending_a.pop(r)
                assert sa["Counter"] == s["Counter"]
                yield "corr", CorrPlot(f.t_us, r, int(s["Counter"]), int(sa["Track"]),
                                       int(sa["Timestamp"]), float(s["Range"]),
                                       float(s["Azimuth"]), float(s["Elevation"]),
                                       int(s["Quality"]), False)
            elif name.startswith("CorrPlotFD_R"):
                r = int(name[12:])
                yield "corr", CorrPlot(f.t_us, r, int(s["Counter"]), int(s["Track"]),
                                       int(s["Timestamp"]), float(s["Range"]),
                                       float(s["Azimuth"]), float(s["Elevation"]),
                                       int(s["Quality"]), True)
            elif name == "Heartbeat":
                page = _HB_PAGES.index(str(s["Page"]))
                if page == 0:
                    assert burst is None, "a burst started before the previous one ended"
                    burst = Burst(f.t_us, int(s["Sequence"]), str(s["State"]), {})
                assert burst is not None and burst.sequence == int(s["Sequence"])
                assert burst.state == str(s["State"]) and (burst.t_us == f.t_us or not same_time)
                burst.pages[page] = s
                if page == len(_HB_PAGES) - 1:
                    assert sorted(burst.pages) == list(range(len(_HB_PAGES)))
                    yield "heartbeat", burst
                    burst = None
            elif name.startswith("Platform_R"):
                page = str(s["Page"])
                yield "platform", PlatformPage(f.t_us, int(name[10:]), int(s["Counter"]), page,
                                               str(s["ParamStatus"]).lower(), float(s[page]),
                                               float(s[page + "StdErr"]))
            else:
                raise AssertionError(f"regd published an unexpected frame {name}")
        assert not pending_bias and not pending_a and burst is None, "output ends mid-message"


_HB_PAGES = ["Info", "RxFrames", "UnknownId", "WrongDlc", "OutOfRange", "UnmatchedPart",
             "Duplicate", "TimeBackwards", "ErrorFrames", "KernelDrops", "TxDrops",
             "ParseErrors", "TracksDropped", "Forced", "CapacityEpisodes"]
HB_COUNTERS = _HB_PAGES[1:11]   # pages 1..10, as in protocol 1 from the start
HB_ADDED = _HB_PAGES[11:]       # pages 11..14, added within protocol 1


def added_counters(burst: Burst) -> dict[str, int]:
    """The counters of pages 11..14 (parse errors, capacity)."""
    return {name: int(burst.pages[11 + i][name]) for i, name in enumerate(HB_ADDED)}


def counters(burst: Burst) -> dict[str, int]:
    return {name: int(burst.pages[i + 1][name]) for i, name in enumerate(HB_COUNTERS)}


# ---- checking the corrections ----------------------------------------------

DEG = 180.0 / 3.141592653589793


def load_plots(run: Path) -> np.ndarray:
    return np.atleast_1d(np.genfromtxt(run / "plots.csv", delimiter=",", names=True))


def plot_index(run: Path) -> dict[tuple[int, int, int], np.void]:
    """radsim's plots.csv (the values as carried on the bus) by (radar, track, time)."""
    return {(int(p["radar"]), int(p["track"]), int(p["time_us"])): p for p in load_plots(run)}


def wrap180(x: float) -> float:
    return (x + 180.0) % 360.0 - 180.0


def regd_real_is_float() -> bool:
    """The regd under test (REGD, else the checkout's build) was built with
    float rr_real (its --version says so)."""
    import os
    import subprocess
    regd = os.environ.get("REGD", str(Path(__file__).resolve().parents[2] / "build" / "tools" /
                                      "regd" / "regd"))
    p = subprocess.run([regd, "--version"], capture_output=True, text=True, timeout=30)
    return "rr_real float" in p.stdout + p.stderr


def check_corrections(run: Path, out: Path, decoder: Decoder, primary: str = "igmsr",
                      same_time: bool = True) -> int:
    """Every corrected plot is the input plot minus the last published primary
    estimate (as decoded from the bus) if that was valid, or stale after valid;
    otherwise the plot itself. To the plot resolution: half a step. Frames that
    are not regd's (a live recording also holds the plots) are left out.
    Returns the number of plots actually corrected."""
    plots = plot_index(run)
    # A float build corrects in float (rr_pairing_correct_by on rr_real): a
    # value within float precision of a rounding boundary of the frame may
    # round to the other neighbour, so there the bound is half a step plus
    # a few float ulps of the value.
    fulp = 4 * 2.0 ** -23 if regd_real_is_float() else 0.0
    applied: dict[int, Bias] = {}
    was_valid: dict[int, bool] = {}
    corrected = 0
    half = {"r": 0.25 + 1e-6, "az": 360.0 / 65536 / 2 + 1e-9, "el": 0.0015 + 1e-9}
    frames = [f for f in read_log(out) if f.can_id >= 0x180 and not f.error and not f.extended]
    for kind, x in decoder.outputs(frames, same_time):
        if kind == "bias" and x.estimator == primary:
            if x.status == "valid":
                was_valid[x.radar] = True
            elif x.status != "stale":
                was_valid[x.radar] = False
            applied[x.radar] = x
        elif kind == "corr":
            c: CorrPlot = x
            p = plots[(c.radar, c.track, c.timestamp_us)]
            b = applied.get(c.radar)
            use = b is not None and (b.status == "valid" or
                                     (b.status == "stale" and was_valid.get(c.radar, False)))
            dr, daz, de = (b.range_m, b.azimuth_deg, b.elevation_deg) if use and b else (0, 0, 0)
            corrected += bool(use)
            assert abs(c.range_m - (p["range_m"] - dr)) <= \
                half["r"] + fulp * abs(p["range_m"]), (c, p, b)
            assert abs(wrap180(c.azimuth_deg - (p["azimuth_rad"] * DEG - daz))) <= \
                half["az"] + fulp * 360.0, (c, p, b)
            assert abs(c.elevation_deg - (p["elevation_rad"] * DEG - de)) <= \
                half["el"] + fulp * 90.0, (c, p, b)
            assert c.quality == int(p["quality"])
    return corrected


