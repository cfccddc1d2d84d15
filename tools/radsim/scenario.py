"""Scenario files: parse a TOML scenario into typed, validated dataclasses.

The schema (every key, unit and default) is documented in docs/scenarios.md;
this module is its implementation. Units in TOML are the human ones (metres,
seconds, degrees); the dataclasses hold SI values with angles in radians.
Unknown keys are errors, so that a typo cannot silently fall back to a default.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

AXES = ("range", "azimuth", "elevation")
AXIS_UNIT = {"range": "m", "azimuth": "deg", "elevation": "deg"}
BIAS_LAWS = ("constant", "linear", "sinusoid", "step", "random_walk")
MOTIONS = ("line", "weave", "circle", "waypoints")
MAX_RADAR_ID = 7

DEFAULT_MISSION_START_US = 1_000_000_000
DEFAULT_EPOCH_S = 1_700_000_000


class ScenarioError(ValueError):
    """A scenario file is malformed or inconsistent (message names the key)."""


# --------------------------------------------------------------------------
# Dataclasses (SI units, radians)
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class BiasTerm:
    """One term of a bias law; the axis's law is the sum of its terms.

    Values are in the axis's SI unit: metres for range, radians for angles.
    law: constant(value) | linear(rate per s) | sinusoid(amplitude, period_s,
    phase_rad) | step(time_s, size) | random_walk(sigma per sqrt(s)).
    """

    law: str
    value: float = 0.0
    rate: float = 0.0
    amplitude: float = 0.0
    period_s: float = 0.0
    phase_rad: float = 0.0
    time_s: float = 0.0
    size: float = 0.0
    sigma: float = 0.0


@dataclass(frozen=True)
class Radar:
    id: int
    name: str
    site_nominal_m: tuple[float, float, float]
    position_error_m: tuple[float, float, float]
    estimator_site: str  # "true" | "nominal" | "explicit"
    site_estimator_m: tuple[float, float, float]
    sigma_range_m: float
    sigma_azimuth_rad: float
    sigma_elevation_rad: float
    scan_period_s: float
    scan_phase_rad: float
    detection_probability: float
    track_drop_scans: int
    first_track: int | None  # None: drawn from the seed
    min_range_m: float
    max_range_m: float
    min_elevation_rad: float
    max_elevation_rad: float
    bias: dict[str, tuple[BiasTerm, ...]]
    # Platform imperfections (issue 13; docs/extended-model.md): the antenna
    # frame is R = Rx(pitch) Ry(roll) in ENU (right-hand rotations about the
    # east and the north axis), and the radar stamps a plot measured at t
    # with t + clock_offset_s.
    mount_pitch_rad: float = 0.0
    mount_roll_rad: float = 0.0
    clock_offset_s: float = 0.0

    @property
    def site_true_m(self) -> tuple[float, float, float]:
        """True site = nominal site - platform position error (paper eq. 5)."""
        return (
            self.site_nominal_m[0] - self.position_error_m[0],
            self.site_nominal_m[1] - self.position_error_m[1],
            self.site_nominal_m[2] - self.position_error_m[2],
        )

    @property
    def sigma(self) -> tuple[float, float, float]:
        """Noise standard deviations (m, rad, rad)."""
        return (self.sigma_range_m, self.sigma_azimuth_rad, self.sigma_elevation_rad)


@dataclass(frozen=True)
class Target:
    index: int
    name: str
    motion: str
    speed_mps: float
    appear_s: float
    disappear_s: float
    # line / weave
    start_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    heading_rad: float = 0.0
    climb_mps: float = 0.0
    weave_amplitude_m: float = 0.0
    weave_period_s: float = 0.0
    weave_phase_rad: float = 0.0
    # circle
    center_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius_m: float = 0.0
    start_bearing_rad: float = 0.0
    clockwise: bool = True
    # waypoints
    waypoints_m: tuple[tuple[float, float, float], ...] = ()
    loop: bool = False


@dataclass(frozen=True)
class Outliers:
    probability: float = 0.0
    scale: float = 10.0
    box_fraction: float = 0.0
    box_range_m: float = 2000.0
    box_azimuth_rad: float = math.radians(5.0)
    box_elevation_rad: float = math.radians(5.0)


@dataclass(frozen=True)
class Bus:
    channel: str = "vcan0"
    epoch_s: int = DEFAULT_EPOCH_S
    latency_us: int = 2000
    latency_jitter_us: int = 500
    frame_gap_us: int = 250


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    source: str  # path of the TOML file ("" when built from a dict)
    source_sha256: str
    duration_s: float
    seed: int
    mission_start_us: int
    truth_period_s: float
    frames: str  # "classic" | "fd"
    main_radar: int
    radars: tuple[Radar, ...]
    targets: tuple[Target, ...]
    outliers: Outliers
    bus: Bus
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    def radar(self, rid: int) -> Radar:
        for r in self.radars:
            if r.id == rid:
                return r
        raise KeyError(rid)


# --------------------------------------------------------------------------
# Parsing helpers
# --------------------------------------------------------------------------


class _Table:
    """A TOML table with typed getters that record which keys were read."""

    def __init__(self, data: Mapping[str, Any], where: str) -> None:
        if not isinstance(data, Mapping):
            raise ScenarioError(f"{where}: expected a table")
        self.data = data
        self.where = where
        self.used: set[str] = set()

    def _get(self, key: str) -> Any:
        self.used.add(key)
        return self.data.get(key)

    def has(self, key: str) -> bool:
        return key in self.data

    def number(self, key: str, default: float | None = None, *, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False) -> float:
        v = self._get(key)
        if v is None:
            if default is None:
                raise ScenarioError(f"{self.where}.{key}: required")
            v = default
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ScenarioError(f"{self.where}.{key}: expected a number, got {v!r}")
        x = float(v)
        if not math.isfinite(x) and not (math.isinf(x) and x > 0 and hi is None):
            raise ScenarioError(f"{self.where}.{key}: must be finite")
        if lo is not None and (x < lo or (lo_open and x == lo)):
            raise ScenarioError(f"{self.where}.{key}: {x} must be {'>' if lo_open else '>='} {lo}")
        if hi is not None and x > hi:
            raise ScenarioError(f"{self.where}.{key}: {x} must be <= {hi}")
        return x

    def integer(self, key: str, default: int | None = None, *, lo: int | None = None,
                hi: int | None = None) -> int:
        v = self._get(key)
        if v is None:
            if default is None:
                raise ScenarioError(f"{self.where}.{key}: required")
            v = default
        if isinstance(v, bool) or not isinstance(v, int):
            raise ScenarioError(f"{self.where}.{key}: expected an integer, got {v!r}")
        if lo is not None and v < lo:
            raise ScenarioError(f"{self.where}.{key}: {v} must be >= {lo}")
        if hi is not None and v > hi:
            raise ScenarioError(f"{self.where}.{key}: {v} must be <= {hi}")
        return int(v)

    def optional_integer(self, key: str, *, lo: int, hi: int) -> int | None:
        if key not in self.data:
            self.used.add(key)
            return None
        return self.integer(key, lo=lo, hi=hi)

    def string(self, key: str, default: str | None = None,
               choices: tuple[str, ...] | None = None) -> str:
        v = self._get(key)
        if v is None:
            if default is None:
                raise ScenarioError(f"{self.where}.{key}: required")
            v = default
        if not isinstance(v, str):
            raise ScenarioError(f"{self.where}.{key}: expected a string, got {v!r}")
        if choices is not None and v not in choices:
            raise ScenarioError(f"{self.where}.{key}: {v!r} is not one of {', '.join(choices)}")
        return v

    def boolean(self, key: str, default: bool) -> bool:
        v = self._get(key)
        if v is None:
            return default
        if not isinstance(v, bool):
            raise ScenarioError(f"{self.where}.{key}: expected true or false, got {v!r}")
        return v

    def vec3(self, key: str, default: tuple[float, float, float] | None = None
             ) -> tuple[float, float, float]:
        v = self._get(key)
        if v is None:
            if default is None:
                raise ScenarioError(f"{self.where}.{key}: required")
            return default
        return _vec3(v, f"{self.where}.{key}")

    def vec2(self, key: str, default: tuple[float, float]) -> tuple[float, float]:
        v = self._get(key)
        if v is None:
            return default
        if not isinstance(v, list) or len(v) != 2 or any(
                isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c)
                for c in v):
            raise ScenarioError(f"{self.where}.{key}: expected [a, b] (two finite numbers)")
        return (float(v[0]), float(v[1]))

    def finish(self, extra_ok: tuple[str, ...] = ()) -> None:
        unknown = set(self.data) - self.used - set(extra_ok)
        if unknown:
            raise ScenarioError(f"{self.where}: unknown key(s) {', '.join(sorted(unknown))}")


def _vec3(v: Any, where: str) -> tuple[float, float, float]:
    if not isinstance(v, list) or len(v) != 3 or any(
            isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c)
            for c in v):
        raise ScenarioError(f"{where}: expected [x, y, z] (three finite numbers, metres)")
    return (float(v[0]), float(v[1]), float(v[2]))


def _bias_term(d: Mapping[str, Any], where: str, axis: str) -> BiasTerm:
    t = _Table(d, where)
    law = t.string("law", choices=BIAS_LAWS)
    k = 1.0 if axis == "range" else math.pi / 180.0  # TOML unit -> SI
    if law == "constant":
        term = BiasTerm(law, value=k * t.number("value"))
    elif law == "linear":
        term = BiasTerm(law, rate=k * t.number("rate_per_s"))
    elif law == "sinusoid":
        term = BiasTerm(law, amplitude=k * t.number("amplitude"),
                        period_s=t.number("period_s", lo=0.0, lo_open=True),
                        phase_rad=math.radians(t.number("phase_deg", 0.0)))
    elif law == "step":
        term = BiasTerm(law, time_s=t.number("time_s", lo=0.0), size=k * t.number("size"))
    else:  # random_walk
        term = BiasTerm(law, sigma=k * t.number("sigma_per_sqrt_s", lo=0.0))
    t.finish()
    return term


def _radar(d: Mapping[str, Any], where: str, default_estimator: str) -> Radar:
    t = _Table(d, where)
    rid = t.integer("id", lo=0, hi=MAX_RADAR_ID)
    where = f"radar id {rid}"
    t.where = where
    nominal = t.vec3("site_m")
    perr = t.vec3("position_error_m", (0.0, 0.0, 0.0))
    true_site = (nominal[0] - perr[0], nominal[1] - perr[1], nominal[2] - perr[2])
    est_raw = t._get("estimator_site")
    if est_raw is None:
        est_raw = default_estimator
    if isinstance(est_raw, str):
        if est_raw == "true":
            est_kind, est_site = "true", true_site
        elif est_raw == "nominal":
            est_kind, est_site = "nominal", nominal
        else:
            raise ScenarioError(f"{where}.estimator_site: 'true', 'nominal' or [x, y, z]")
    else:
        est_kind, est_site = "explicit", _vec3(est_raw, f"{where}.estimator_site")
    bias_tab = t._get("bias") or {}
    if not isinstance(bias_tab, Mapping):
        raise ScenarioError(f"{where}.bias: expected a table of axes")
    bias: dict[str, tuple[BiasTerm, ...]] = {}
    for axis in AXES:
        terms = bias_tab.get(axis, [])
        if isinstance(terms, Mapping):
            terms = [terms]
        if not isinstance(terms, list):
            raise ScenarioError(f"{where}.bias.{axis}: expected [[radar.bias.{axis}]] tables")
        bias[axis] = tuple(_bias_term(x, f"{where}.bias.{axis}[{i}]", axis)
                           for i, x in enumerate(terms))
    unknown_axes = set(bias_tab) - set(AXES)
    if unknown_axes:
        raise ScenarioError(f"{where}.bias: unknown axis {', '.join(sorted(unknown_axes))}")
    min_el = t.number("min_elevation_deg", -10.0, lo=-90.0, hi=90.0)
    max_el = t.number("max_elevation_deg", 70.0, lo=-90.0, hi=90.0)
    if max_el <= min_el:
        raise ScenarioError(f"{where}: max_elevation_deg must exceed min_elevation_deg")
    min_r = t.number("min_range_m", 200.0, lo=0.0)
    max_r = t.number("max_range_m", 80000.0, lo=0.0, lo_open=True)
    if max_r <= min_r:
        raise ScenarioError(f"{where}: max_range_m must exceed min_range_m")
    tilt = t.vec2("mount_tilt_deg", (0.0, 0.0))
    if max(abs(tilt[0]), abs(tilt[1])) > 10.0:
        raise ScenarioError(f"{where}.mount_tilt_deg: at most 10 degrees each")
    radar = Radar(
        id=rid,
        name=t.string("name", f"radar {rid}"),
        site_nominal_m=nominal,
        position_error_m=perr,
        estimator_site=est_kind,
        site_estimator_m=est_site,
        sigma_range_m=t.number("sigma_range_m", lo=0.0),
        sigma_azimuth_rad=math.radians(t.number("sigma_azimuth_deg", lo=0.0)),
        sigma_elevation_rad=math.radians(t.number("sigma_elevation_deg", lo=0.0)),
        scan_period_s=t.number("scan_period_s", lo=0.05, hi=60.0),
        scan_phase_rad=math.radians(t.number("scan_phase_deg", 0.0)),
        detection_probability=t.number("detection_probability", 1.0, lo=0.0, hi=1.0),
        track_drop_scans=t.integer("track_drop_scans", 3, lo=1),
        first_track=t.optional_integer("first_track", lo=0, hi=65535),
        min_range_m=min_r,
        max_range_m=max_r,
        min_elevation_rad=math.radians(min_el),
        max_elevation_rad=math.radians(max_el),
        bias=bias,
        mount_pitch_rad=math.radians(tilt[0]),
        mount_roll_rad=math.radians(tilt[1]),
        clock_offset_s=t.number("clock_offset_s", 0.0, lo=-10.0, hi=10.0),
    )
    t.finish()
    return radar


def _target(d: Mapping[str, Any], index: int, duration_s: float) -> Target:
    where = f"target[{index}]"
    t = _Table(d, where)
    motion = t.string("motion", choices=MOTIONS)
    name = t.string("name", f"T{index}")
    t.where = f"target {name!r}"
    speed = t.number("speed_mps", lo=0.0)
    appear = t.number("appear_s", 0.0, lo=0.0)
    disappear = t.number("disappear_s", math.inf, lo=0.0)
    if disappear <= appear:
        raise ScenarioError(f"{t.where}: disappear_s must exceed appear_s")
    common: dict[str, Any] = dict(index=index, name=name, motion=motion, speed_mps=speed,
                                  appear_s=appear, disappear_s=disappear)
    if motion in ("line", "weave"):
        common.update(start_m=t.vec3("start_m"),
                      heading_rad=math.radians(t.number("heading_deg")),
                      climb_mps=t.number("climb_mps", 0.0))
        if motion == "weave":
            common.update(weave_amplitude_m=t.number("weave_amplitude_m", lo=0.0),
                          weave_period_s=t.number("weave_period_s", lo=0.0, lo_open=True),
                          weave_phase_rad=math.radians(t.number("weave_phase_deg", 0.0)))
    elif motion == "circle":
        radius = t.number("radius_m", lo=0.0, lo_open=True)
        common.update(center_m=t.vec3("center_m"), radius_m=radius,
                      start_bearing_rad=math.radians(t.number("start_bearing_deg", 0.0)),
                      clockwise=t.boolean("clockwise", True))
    else:
        raw = t._get("waypoints_m")
        if not isinstance(raw, list) or len(raw) < 2:
            raise ScenarioError(f"{t.where}.waypoints_m: at least two [x, y, z] points")
        pts = tuple(_vec3(p, f"{t.where}.waypoints_m[{i}]") for i, p in enumerate(raw))
        if speed <= 0.0:
            raise ScenarioError(f"{t.where}.speed_mps: must be > 0 for waypoints")
        common.update(waypoints_m=pts, loop=t.boolean("loop", False))
    t.finish()
    return Target(**common)


# --------------------------------------------------------------------------
# Public entry points
# --------------------------------------------------------------------------


def parse_scenario(data: Mapping[str, Any], *, name: str = "scenario", source: str = "",
                   sha256: str = "") -> Scenario:
    """Validate a scenario given as a parsed-TOML mapping. Raises ScenarioError."""
    top = _Table(data, "")
    sc = _Table(data.get("scenario", {}), "scenario")
    top.used.add("scenario")
    duration = sc.number("duration_s", lo=0.0, lo_open=True)
    seed = sc.integer("seed", 1, lo=0, hi=2**63 - 1)
    mission_start = sc.integer("mission_start_us", DEFAULT_MISSION_START_US, lo=0,
                               hi=2**62)
    truth_period = sc.number("truth_period_s", 0.5, lo=1e-3)
    frames = sc.string("frames", "classic", ("classic", "fd"))
    default_est = sc.string("estimator_sites", "true", ("true", "nominal"))
    main = sc.integer("main_radar", lo=0, hi=MAX_RADAR_ID)
    sname = sc.string("name", name)
    desc = sc.string("description", "")
    sc.finish()

    top.used.add("radar")
    raw_radars = data.get("radar", [])
    if not isinstance(raw_radars, list) or len(raw_radars) < 2:
        raise ScenarioError("radar: at least two [[radar]] tables")
    radars = tuple(_radar(r, f"radar[{i}]", default_est) for i, r in enumerate(raw_radars))
    ids = [r.id for r in radars]
    if len(set(ids)) != len(ids):
        raise ScenarioError(f"radar: duplicate ids {ids}")
    if main not in ids:
        raise ScenarioError(f"scenario.main_radar: {main} is not a radar id ({ids})")

    top.used.add("target")
    raw_targets = data.get("target", [])
    if not isinstance(raw_targets, list) or not raw_targets:
        raise ScenarioError("target: at least one [[target]] table")
    targets = tuple(_target(t, i, duration) for i, t in enumerate(raw_targets))

    ot = _Table(data.get("outliers", {}), "outliers")
    top.used.add("outliers")
    outliers = Outliers(
        probability=ot.number("probability", 0.0, lo=0.0, hi=1.0),
        scale=ot.number("scale", 10.0, lo=0.0),
        box_fraction=ot.number("box_fraction", 0.0, lo=0.0, hi=1.0),
        box_range_m=ot.number("box_range_m", 2000.0, lo=0.0),
        box_azimuth_rad=math.radians(ot.number("box_azimuth_deg", 5.0, lo=0.0, hi=180.0)),
        box_elevation_rad=math.radians(ot.number("box_elevation_deg", 5.0, lo=0.0, hi=45.0)),
    )
    ot.finish()

    bt = _Table(data.get("bus", {}), "bus")
    top.used.add("bus")
    bus = Bus(
        channel=bt.string("channel", "vcan0"),
        epoch_s=bt.integer("epoch_s", DEFAULT_EPOCH_S, lo=0, hi=2**40),
        latency_us=bt.integer("latency_us", 2000, lo=0, hi=10_000_000),
        latency_jitter_us=bt.integer("latency_jitter_us", 500, lo=0, hi=10_000_000),
        frame_gap_us=bt.integer("frame_gap_us", 250, lo=1, hi=1_000_000),
    )
    bt.finish()
    if bus.latency_jitter_us > bus.latency_us:
        raise ScenarioError("bus.latency_jitter_us must not exceed bus.latency_us")
    top.finish()
    return Scenario(name=sname, description=desc, source=source, source_sha256=sha256,
                    duration_s=duration, seed=seed, mission_start_us=mission_start,
                    truth_period_s=truth_period, frames=frames, main_radar=main,
                    radars=radars, targets=targets, outliers=outliers, bus=bus,
                    raw=dict(data))


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file. Raises ScenarioError, OSError."""
    p = Path(path)
    blob = p.read_bytes()
    try:
        data = tomllib.loads(blob.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{p}: {e}") from e
    try:
        return parse_scenario(data, name=p.stem, source=str(p),
                              sha256=hashlib.sha256(blob).hexdigest())
    except ScenarioError as e:
        raise ScenarioError(f"{p}: {e}") from e


def with_overrides(sc: Scenario, *, seed: int | None = None, duration_s: float | None = None,
                   frames: str | None = None, truth_period_s: float | None = None) -> Scenario:
    """A copy of sc with command-line overrides applied (None: keep)."""
    import dataclasses

    changes: dict[str, Any] = {}
    if seed is not None:
        if seed < 0:
            raise ScenarioError("seed must be >= 0")
        changes["seed"] = seed
    if duration_s is not None:
        if not duration_s > 0:
            raise ScenarioError("duration must be > 0")
        changes["duration_s"] = float(duration_s)
    if frames is not None:
        changes["frames"] = frames
    if truth_period_s is not None:
        if not truth_period_s >= 1e-3:
            raise ScenarioError("truth period must be >= 0.001 s")
        changes["truth_period_s"] = float(truth_period_s)
    return dataclasses.replace(sc, **changes)


def rng_for(seed: int, stream: str, *keys: int) -> np.random.Generator:
    """An independent, reproducible generator for one named random stream.

    Streams are separated (noise, detection, latency, random-walk biases...), so
    that e.g. --noise-free keeps exactly the same detections and biases.
    """
    tag = int.from_bytes(hashlib.sha256(stream.encode()).digest()[:4], "little")
    return np.random.default_rng(np.random.SeedSequence([seed, tag, *keys]))
