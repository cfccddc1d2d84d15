"""Decoding what regd publishes: the one decoder of its CAN output (corrected
plots and Bias_R<n> estimates, cantools and the DBC) and of its JSON lines.
`radsim evaluate --from-log/--from-json` and the end-to-end harness
(tools/e2e/e2elib.py) both read regd's output through this module.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .canlog import Frame
from .protocol import KINDS, STATUS_BY_NAME, STATUS_NAMES, protocol
from .runs import EvaluationError, RunData, Series

__all__ = ["CorrPlot", "BiasPub", "Output", "decode_output", "read_output", "kind_name",
           "Published", "published_of", "PlatformPub", "PLATFORM_PAGE_PARAMS", "LogDecode", "decode_bias_log", "decode_json",
           "SCORED_EVENTS", "STATUS_NAMES", "STATUS_BY_NAME", "STATUS_RESET"]

STATUS_RESET = STATUS_BY_NAME["reset"]
STATUS_VALID = STATUS_BY_NAME["valid"]


@dataclass(frozen=True)
class CorrPlot:
    """A corrected plot as regd published it (physical values, radians)."""

    radar: int
    track: int
    t_us: int       # its Timestamp: mission time
    r: float        # m
    az: float       # rad
    el: float       # rad
    quality: int
    rx_us: int      # log timestamp of its (last) frame
    index: int      # position of its (last) frame in the log


@dataclass(frozen=True)
class BiasPub:
    """One published estimate: page 0 (values, Counter, Status) joined with the
    page 1 (Estimator, Samples, Quality) of the same id and Counter that follows
    it (PROTOCOL.md section 5)."""

    radar: int
    estimator: str                      # library name (igmsr-t)
    counter: int
    status: str                         # lower-case DBC name (valid)
    value: tuple[float, float, float]   # m, rad, rad
    samples: int
    quality: float
    rx_us: int                          # log timestamp of page 0
    index: int                          # position of page 0 in the log
    status_code: int = 0                # the Status value on the bus
    plot_clock_us: int | None = None    # newest corrected-plot Timestamp before page 0


# Platform_R<n> page names (DBC) -> radsim.core.PLATFORM_PARAMS names, with the
# factor from the bus unit to SI (deg -> rad for the tilt).
PLATFORM_PAGE_PARAMS = {"SiteX": ("site_x", 1.0), "SiteY": ("site_y", 1.0),
                        "SiteZ": ("site_z", 1.0), "Pitch": ("pitch", math.pi / 180.0),
                        "Roll": ("roll", math.pi / 180.0), "Clock": ("clock", 1.0)}


@dataclass(frozen=True)
class PlatformPub:
    """One Platform_R<n> page (PROTOCOL.md section 5.1): one parameter of the
    extended platform model, SI units (m, rad, s)."""

    radar: int
    counter: int                        # the Counter of the Bias estimate it follows
    param: str                          # radsim.core.PLATFORM_PARAMS name
    status: str                         # off, unobservable, estimated, zero
    value: float
    std_error: float
    rx_us: int                          # log timestamp
    index: int                          # position in the log


@dataclass
class Output:
    corr: list[CorrPlot] = field(default_factory=list)
    bias: list[BiasPub] = field(default_factory=list)
    plots: list[CorrPlot] = field(default_factory=list)  # the radars' own (uncorrected) plots
    frames: int = 0
    bias_pages: int = 0
    corr_frames: int = 0       # CorrPlotA / CorrPlotFD frames (they set the plot clock)
    unpaired_bias: int = 0     # a bias page 0 without its page 1 (or the reverse)
    unjoined_corr: int = 0     # a CorrPlotB without its A (or the reverse)
    unjoined_plots: int = 0    # the same for the radars' PlotA / PlotB
    undecodable: int = 0       # the DBC rejects the frame, or an unknown estimator id
    platform: list[PlatformPub] = field(default_factory=list)  # Platform_R<n> pages

    @property
    def unjoined(self) -> int:
        return self.unpaired_bias + self.unjoined_corr


def _signals(db: Any, can_id: int, data: bytes) -> dict[str, float]:
    """Physical values of one frame (cantools, no choice names)."""
    d = db.get_message_by_frame_id(can_id).decode(data, decode_choices=False)
    assert isinstance(d, dict)
    return {str(k): float(v) for k, v in d.items()}


def decode_output(frames: Iterable[Frame], dbc: str | None = None) -> Output:
    """Corrected plots, bias estimates and the radars' own plots among frames,
    in log order. Other frames (heartbeat, extended, remote, error, unknown
    ids) are only counted in `frames`."""
    from .codec import load_dbc

    db = load_dbc(dbc)
    pr = protocol(dbc)
    family: dict[int, tuple[str, int]] = {}
    for tag, ids in (("pa", pr.plot_a), ("pb", pr.plot_b), ("pfd", pr.plot_fd),
                     ("ca", pr.corr_a), ("cb", pr.corr_b), ("cfd", pr.corr_fd),
                     ("bias", pr.bias), ("plat", pr.platform)):
        family.update({cid: (tag, radar) for cid, radar in ids.items()})
    out = Output()
    pend_a: dict[tuple[str, int], tuple[int, dict[str, float]]] = {}
    pend_b0: dict[int, tuple[int, Frame, dict[str, float], int | None]] = {}
    clock: int | None = None
    for i, f in enumerate(frames):
        out.frames += 1
        if f.is_extended or f.is_error or f.is_remote or f.can_id not in family:
            continue
        tag, radar = family[f.can_id]
        if tag == "bias":
            out.bias_pages += 1
        elif tag in ("ca", "cfd"):
            out.corr_frames += 1
        try:
            d = _signals(db, f.can_id, f.data)
        except Exception:  # cantools raises several types for a frame the DBC rejects
            out.undecodable += 1
            continue
        if tag == "plat":
            page = pr.platform_pages.get(int(d["Page"]))
            if page not in PLATFORM_PAGE_PARAMS:
                out.undecodable += 1
                continue
            pname, k = PLATFORM_PAGE_PARAMS[page]
            out.platform.append(PlatformPub(radar, int(d["Counter"]), pname,
                                            pr.param_status_names.get(int(d["ParamStatus"]), "?"),
                                            d[page] * k, d[page + "StdErr"] * k,
                                            f.timestamp_us, i))
            continue
        if tag in ("ca", "cfd"):
            ts = int(d["Timestamp"])
            clock = ts if clock is None else max(clock, ts)
        if tag in ("ca", "pa"):
            if (tag, radar) in pend_a:
                if tag == "ca":
                    out.unjoined_corr += 1
                else:
                    out.unjoined_plots += 1
            pend_a[(tag, radar)] = (i, d)
        elif tag in ("cb", "pb"):
            a = pend_a.pop(("ca" if tag == "cb" else "pa", radar), None)
            dest = out.corr if tag == "cb" else out.plots
            if a is None or int(a[1]["Counter"]) != int(d["Counter"]):
                if tag == "cb":
                    out.unjoined_corr += 1
                else:
                    out.unjoined_plots += 1
                continue
            dest.append(CorrPlot(radar, int(a[1]["Track"]), int(a[1]["Timestamp"]),
                                 d["Range"], math.radians(d["Azimuth"]),
                                 math.radians(d["Elevation"]), int(d["Quality"]),
                                 f.timestamp_us, i))
        elif tag in ("cfd", "pfd"):
            dest = out.corr if tag == "cfd" else out.plots
            dest.append(CorrPlot(radar, int(d["Track"]), int(d["Timestamp"]), d["Range"],
                                 math.radians(d["Azimuth"]), math.radians(d["Elevation"]),
                                 int(d["Quality"]), f.timestamp_us, i))
        elif int(d["Page"]) == 0:
            if radar in pend_b0:
                out.unpaired_bias += 1
            pend_b0[radar] = (i, f, d, clock)
        else:
            p0 = pend_b0.pop(radar, None)
            if p0 is None or int(p0[2]["Counter"]) != int(d["Counter"]):
                out.unpaired_bias += 1
                continue
            kind = pr.kind_of_id(int(d["Estimator"]))
            if kind is None:
                out.undecodable += 1
                continue
            v = p0[2]
            code = int(v["Status"])
            out.bias.append(BiasPub(radar, kind, int(v["Counter"]),
                                    pr.status_names.get(code, "?"),
                                    (v["BiasRange"], math.radians(v["BiasAzimuth"]),
                                     math.radians(v["BiasElevation"])),
                                    int(d["Samples"]), d["Quality"], p0[1].timestamp_us, p0[0],
                                    code, p0[3]))
    out.unjoined_corr += sum(1 for tag, _ in pend_a if tag == "ca")
    out.unjoined_plots += sum(1 for tag, _ in pend_a if tag == "pa")
    out.unpaired_bias += len(pend_b0)
    return out


def read_output(path: str | Path, dbc: str | None = None) -> Output:
    """decode_output of a log file in any format radsim.canlog.read_frames reads."""
    from .canlog import LogFormatError, read_frames

    try:
        frames = read_frames(path)
    except (OSError, LogFormatError, UnicodeDecodeError, ValueError) as e:
        raise EvaluationError(f"{path}: {e}") from None
    return decode_output(frames, dbc)


def kind_name(v: Any) -> str:
    """An estimator given as its bus id, its DBC choice name (IGMSR_T) or its
    library name (igmsr-t)."""
    pr = protocol()
    if isinstance(v, (int, np.integer)) or (isinstance(v, str) and v.strip().isdigit()):
        k = pr.kind_of_id(int(v))
        if k is None:
            raise EvaluationError(f"unknown estimator id {int(v)}")
        return k
    s = str(v).strip().lower().replace("_", "-")
    if s not in KINDS:
        raise EvaluationError(f"unknown estimator {v!r}")
    return s


@dataclass
class Published:
    """Estimates of one radar and estimator as published: time, value, count, status."""

    t_us: list[int] = field(default_factory=list)
    x: list[tuple[float, float, float]] = field(default_factory=list)
    count: list[int] = field(default_factory=list)
    status: list[int] = field(default_factory=list)

    def series(self, statuses: Sequence[int] | None = None) -> Series:
        idx = [i for i in range(len(self.t_us)) if statuses is None or self.status[i] in statuses]
        order = sorted(idx, key=lambda i: self.t_us[i])  # stable
        return Series(np.array([self.t_us[i] for i in order], dtype=np.int64),
                      np.array([self.x[i] for i in order], dtype=float).reshape(-1, 3),
                      np.array([self.count[i] for i in order], dtype=np.int64))


@dataclass
class LogDecode:
    published: dict[tuple[int, str], Published]
    frames: int
    bias_pages: int
    unpaired_pages: int      # page 0 without its page 1 (or the reverse)
    undecodable: int
    no_clock: int            # estimates before the first corrected plot (clock "corrplot")
    clock: str
    output: Output | None = None


def published_of(out: Output, clock: str = "auto", epoch_us: int = 0,
                 offset_us: int = 0) -> tuple[dict[tuple[int, str], Published], str, int]:
    """The estimates of a decoded log per (radar, estimator), each at its
    mission time by `clock` (see decode_bias_log); returns (published, the
    clock used, estimates dropped for want of a corrected plot before them)."""
    if clock == "auto":
        clock = "corrplot" if out.corr_frames else "epoch"
    if clock not in ("corrplot", "epoch", "offset"):
        raise EvaluationError(f"unknown clock {clock!r}")
    pub: dict[tuple[int, str], Published] = {}
    no_clock = 0
    for b in out.bias:
        if clock == "corrplot":
            t = b.plot_clock_us
            if t is None:
                no_clock += 1
                continue
        elif clock == "epoch":
            t = b.rx_us - epoch_us
        else:
            t = b.rx_us - offset_us
        if b.samples == 0 or b.status_code == STATUS_RESET:
            continue  # no estimate behind it
        rec = pub.setdefault((b.radar, b.estimator), Published())
        rec.t_us.append(t)
        rec.x.append(b.value)
        rec.count.append(b.samples)
        rec.status.append(b.status_code)
    return pub, clock, no_clock


def decode_bias_log(path: str | Path, run: RunData | None, dbc: str | None = None,
                    clock: str = "auto", offset_us: int = 0) -> LogDecode:
    """Decode the Bias_R<n> frames of a log (any format read_frames reads)
    into estimates per (radar, estimator).

    The mission time of an estimate is, by `clock`:
      corrplot  the newest Timestamp of the corrected plots (CorrPlot*) seen
                before it in the log: the plot time regd had reached when it
                published (any replay speed, live or replayed);
      epoch     the log timestamp minus the scenario's bus epoch (a log whose
                timestamps are the original bus times, e.g. regd --replay-out);
                needs `run`;
      offset    the log timestamp minus offset_us;
      auto      corrplot if the log has corrected plots, else epoch.
    """
    out = read_output(path, dbc)
    epoch_us = int(run.scenario["bus"]["epoch_s"]) * 1_000_000 if run is not None else 0
    if run is None and (clock == "epoch" or (clock == "auto" and not out.corr_frames)):
        raise EvaluationError(f"{path}: the epoch clock needs the truth (--truth DIR); the log "
                              f"has no corrected plots to take the mission time from")
    pub, used, no_clock = published_of(out, clock, epoch_us, offset_us)
    return LogDecode(pub, out.frames, out.bias_pages, out.unpaired_bias, out.undecodable,
                     no_clock, used, out)


def _first(d: Mapping[str, Any], *keys: str) -> Any:
    for k in keys:
        if k in d and d[k] is not None:
            return d[k]
    return None


def _value3(d: Mapping[str, Any]) -> tuple[float, float, float] | None:
    """(range m, azimuth rad, elevation rad) from a JSON estimate: top-level or
    under "bias"/"value"/"estimate", as an object (range_m, azimuth_rad or
    azimuth_deg, elevation_rad or elevation_deg) or a 3-list in SI units."""
    for src in (d, d.get("bias"), d.get("value"), d.get("estimate")):
        if isinstance(src, (list, tuple)) and len(src) == 3:
            return (float(src[0]), float(src[1]), float(src[2]))
        if isinstance(src, Mapping):
            r = _first(src, "bias_range_m", "range_m", "r_m", "range")
            az = _first(src, "bias_azimuth_rad", "azimuth_rad", "az_rad")
            el = _first(src, "bias_elevation_rad", "elevation_rad", "el_rad")
            if az is None and _first(src, "azimuth_deg", "az_deg") is not None:
                az = math.radians(float(_first(src, "azimuth_deg", "az_deg")))
            if el is None and _first(src, "elevation_deg", "el_deg") is not None:
                el = math.radians(float(_first(src, "elevation_deg", "el_deg")))
            if r is not None and az is not None and el is not None:
                return (float(r), float(az), float(el))
    return None


SCORED_EVENTS = ("update", "restored")


def decode_json(path: str | Path) -> dict[tuple[int, str], Published]:
    """regd's --estimates-out JSON lines: one object per estimate update with
    the mission time in microseconds (t_us, time_us or mission_time_us), radar,
    estimator (name or bus id), the three values (bias_range_m,
    bias_azimuth_rad, bias_elevation_rad as regd writes them; see _value3 for
    the other spellings accepted), the sample count (samples or count) and
    optionally status (name or bus value) and event. Lines whose event is not
    an estimate (regd's reset, reload) and lines without an estimate yet
    (0 samples, null values) are skipped."""
    pub: dict[tuple[int, str], Published] = {}
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except OSError as e:
        raise EvaluationError(f"{path}: {e.strerror}") from None
    for n, ln in enumerate(lines, 1):
        if not ln.strip():
            continue
        try:
            d = json.loads(ln)
        except json.JSONDecodeError as e:
            raise EvaluationError(f"{path}:{n}: not JSON ({e.msg})") from None
        if not isinstance(d, dict):
            raise EvaluationError(f"{path}:{n}: not a JSON object")
        if "event" in d and d["event"] not in SCORED_EVENTS:
            continue
        cnt = _first(d, "samples", "count")
        if cnt is not None and int(cnt) == 0:
            continue
        t = _first(d, "t_us", "time_us", "mission_time_us")
        rid = _first(d, "radar")
        kind = _first(d, "estimator", "kind")
        val = _value3(d)
        if val is None and "bias_range_m" in d:
            continue  # null values: no estimate
        if t is None or rid is None or kind is None or val is None:
            raise EvaluationError(f"{path}:{n}: want t_us, radar, estimator and the three "
                                  f"bias values")
        st = _first(d, "status")
        if isinstance(st, str):
            st = STATUS_BY_NAME.get(st.strip().lower(), -1)
        rec = pub.setdefault((int(rid), kind_name(kind)), Published())
        rec.t_us.append(int(t))
        rec.x.append(val)
        rec.count.append(int(cnt) if cnt is not None else len(rec.t_us))
        rec.status.append(int(st) if st is not None else STATUS_VALID)
    return pub
