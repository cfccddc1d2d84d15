"""The scenario simulator: scan scheduling, tracks, measurements, bus timing,
and the output files (plots.log, plots.csv, truth.csv, scenario.json).

Measurement model (paper eq. 1-2, 5), per plot of radar i at time t:

    m = sph(R_i^T (p_target(t) - s_i_true)) + bias_i(t) + noise_i,
    s_i_true = s_i_nominal - dpos_i,  noise_i ~ N(0, diag(sr^2, saz^2, sel^2))

with R_i = Rx(pitch_i) Ry(roll_i) the mount tilt (identity by default), and
the plot stamped t + clock_offset_i (the bus carries the stamp; the truth and
the bus timing use the true time t). See docs/extended-model.md.

with an outlier mixture on the noise. Scan timing: the beam of radar i points
at azimuth phase_i + 2 pi tau / T_i; a target is seen (with the detection
probability) when the beam passes its true azimuth from the true site.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .canlog import Frame, write_log
from .codec import PlotCodec, dbc_path, load_dbc, plot_from_signals
from .geometry import TWO_PI, FloatArray, cart_to_sph, wrap_2pi, wrap_pi
from .models import BiasModel, target_azimuth_from, target_exists, target_position, truth_grid
from .scenario import AXES, AXIS_UNIT, BiasTerm, Radar, Scenario, Target, rng_for

PLOTS_COLUMNS = ("time_us", "radar", "track", "range_m", "azimuth_rad", "elevation_rad",
                 "quality", "target", "outlier", "counter", "bus_time_us")


@dataclass
class RadarEvents:
    """Beam-passes of one radar over all targets, in time order."""

    radar: int
    t_us: np.ndarray  # int64 mission-clock microseconds
    tau: FloatArray  # seconds since scenario start, = (t_us - start) / 1e6
    target: np.ndarray  # int
    detected: np.ndarray  # bool
    track: np.ndarray  # int, -1 where not detected
    meas: FloatArray  # (N, 3) measured (r m, az rad, el rad), valid where detected
    outlier: np.ndarray  # bool
    quality: np.ndarray  # int 0..255, valid where detected


@dataclass
class SimResult:
    scenario: Scenario
    noise_free: bool
    frames: list[Frame]
    plots: list[dict[str, Any]]  # rows of plots.csv, in bus order
    truth_header: list[str]
    truth: FloatArray
    counts: dict[str, Any] = field(default_factory=dict)


def quality_figure(r_true_m: FloatArray) -> np.ndarray:
    """Radar-reported quality 0..255: an SNR-like figure falling 40 dB per decade of
    range (radar equation, r^-4), 128 at 10 km. Deterministic (carried through)."""
    q = np.rint(128.0 - 40.0 * np.log10(np.maximum(r_true_m, 1.0) / 10_000.0))
    return np.clip(q, 1, 255).astype(np.int64)


def _opportunities(sc: Scenario, radar: Radar, tg: Target) -> FloatArray:
    """Scenario times (s) at which radar's beam passes target tg.

    The beam azimuth is phase + 2 pi tau / T (unwrapped); the target's true
    azimuth from the true site, unwrapped over time, is a(tau). Passes are the
    roots of psi(tau) = phase + 2 pi tau / T - a(tau) = 2 pi k, k integer; psi
    increases (the beam turns faster than any target moves round the radar),
    so each k gives one pass: bracketed on a grid of T/8, refined by Newton.
    A target crossing north against the beam is therefore seen on every pass.
    """
    T, D = radar.scan_period_s, sc.duration_s
    site = radar.site_true_m
    w = TWO_PI / T
    grid = np.arange(0.0, D + T, T / 8.0)
    a_g = np.unwrap(target_azimuth_from(tg, site, grid))
    psi_g = np.maximum.accumulate(radar.scan_phase_rad + w * grid - a_g)
    k = np.arange(math.ceil(psi_g[0] / TWO_PI), math.floor(psi_g[-1] / TWO_PI) + 1)
    goal = TWO_PI * k.astype(np.float64)
    tau = np.interp(goal, psi_g, grid)
    a_ref = np.interp(tau, grid, a_g)
    for _ in range(4):
        a = a_ref + wrap_pi(target_azimuth_from(tg, site, tau) - a_ref)
        tau = tau - (radar.scan_phase_rad + w * tau - a - goal) / w
        a_ref = a
    return np.sort(tau[(tau >= 0.0) & (tau < D)])


def _schedule_radar(sc: Scenario, radar: Radar, bias: BiasModel, track_max: int,
                    codec: PlotCodec, noise_free: bool) -> tuple[RadarEvents, int]:
    times: list[np.ndarray] = []
    tgts: list[np.ndarray] = []
    covered: list[np.ndarray] = []
    draws: list[np.ndarray] = []
    site = np.asarray(radar.site_true_m)
    for tg in sc.targets:
        tau = _opportunities(sc, radar, tg)
        t_us = sc.mission_start_us + np.rint(tau * 1e6).astype(np.int64)
        tau_q = (t_us - sc.mission_start_us).astype(np.float64) * 1e-6
        sph = cart_to_sph(target_position(tg, tau_q) - site)
        cov = (target_exists(tg, tau_q) & (sph[:, 0] >= radar.min_range_m)
               & (sph[:, 0] <= radar.max_range_m) & (sph[:, 2] >= radar.min_elevation_rad)
               & (sph[:, 2] <= radar.max_elevation_rad))
        times.append(t_us)
        tgts.append(np.full(t_us.size, tg.index, dtype=np.int64))
        covered.append(cov)
        draws.append(rng_for(sc.seed, "detect", radar.id, tg.index).random(t_us.size))
    t_us = np.concatenate(times)
    target = np.concatenate(tgts)
    order = np.lexsort((target, t_us))
    t_us, target = t_us[order], target[order]
    # Plot timestamps of one radar strictly increase (PROTOCOL.md: a plot not after
    # the previous plot of its radar is rejected): two targets seen in the same
    # microsecond are 1 us apart. Truth is evaluated at the final times.
    t_us = _spread(t_us, 1)
    cov = np.concatenate(covered)[order]
    det = cov & (np.concatenate(draws)[order] < radar.detection_probability)
    tau = (t_us - sc.mission_start_us).astype(np.float64) * 1e-6

    # Measurements for every detection (the noise stream is indexed by detection).
    n = t_us.size
    meas = np.zeros((n, 3))
    outlier = np.zeros(n, dtype=bool)
    idx = np.flatnonzero(det)
    true = np.zeros((idx.size, 3))
    for tg in sc.targets:
        sel = target[idx] == tg.index
        if sel.any():
            true[sel] = cart_to_sph(antenna_frame(target_position(tg, tau[idx][sel]) - site,
                                                  radar.mount_pitch_rad, radar.mount_roll_rad))
    noise = rng_for(sc.seed, "noise", radar.id).standard_normal((idx.size, 3)) * radar.sigma
    og = rng_for(sc.seed, "outliers", radar.id)
    is_out = og.random(idx.size) < sc.outliers.probability
    is_box = og.random(idx.size) < sc.outliers.box_fraction
    box = og.uniform(-1.0, 1.0, (idx.size, 3)) * np.array(
        [sc.outliers.box_range_m, sc.outliers.box_azimuth_rad, sc.outliers.box_elevation_rad])
    noise = np.where(is_out[:, None], np.where(is_box[:, None], box, noise * sc.outliers.scale),
                     noise)
    if noise_free:
        noise[:] = 0.0
        is_out[:] = False
    m = true + bias.bias(radar.id, tau[idx]) + noise
    m[:, 1] = wrap_2pi(m[:, 1])
    meas[idx] = m
    outlier[idx] = is_out
    quality = np.zeros(n, dtype=np.int64)
    quality[idx] = quality_figure(true[:, 0])
    ok = np.array([codec.representable(float(r), float(e)) for r, e in m[:, [0, 2]]],
                  dtype=bool) if idx.size else np.zeros(0, dtype=bool)
    dropped = int((~ok).sum())
    det[idx[~ok]] = False

    # Tracks: a detected target without a track gets the radar's next number;
    # after track_drop_scans missed passes in a row the track is dropped.
    if radar.first_track is not None:
        nxt = radar.first_track
    else:
        nxt = int(rng_for(sc.seed, "tracks", radar.id).integers(1, track_max + 1))
    nxt = min(max(nxt, 1), track_max)
    cur: dict[int, int] = {}
    missed: dict[int, int] = {}
    track = np.full(n, -1, dtype=np.int64)
    for k in range(n):
        tg_i = int(target[k])
        if det[k]:
            if tg_i not in cur:
                in_use = set(cur.values())
                while nxt in in_use:
                    nxt = nxt % track_max + 1
                cur[tg_i] = nxt
                nxt = nxt % track_max + 1
            missed[tg_i] = 0
            track[k] = cur[tg_i]
        elif tg_i in cur:
            missed[tg_i] += 1
            if missed[tg_i] >= radar.track_drop_scans:
                del cur[tg_i]
    return RadarEvents(radar.id, t_us, tau, target, det, track, meas, outlier, quality), dropped


def antenna_frame(w: FloatArray, pitch: float, roll: float) -> FloatArray:
    """ENU line-of-sight vectors (..., 3) in the antenna frame of a mount tilted
    by R = Rx(pitch) Ry(roll): R^T w (identity when both are zero)."""
    if pitch == 0.0 and roll == 0.0:
        return w
    cp, sp, cq, sq = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])
    ry = np.array([[cq, 0.0, sq], [0.0, 1.0, 0.0], [-sq, 0.0, cq]])
    return np.asarray(w) @ (rx @ ry)  # rows: (R^T w)^T = w^T R


def _spread(desired: np.ndarray, gap: int) -> np.ndarray:
    """Delay a sorted sequence so consecutive values are at least gap apart:
    out[i] = max(desired[i], out[i-1] + gap), vectorised."""
    i = np.arange(desired.size, dtype=np.int64) * gap
    return i + np.maximum.accumulate(desired - i)


def simulate(sc: Scenario, *, noise_free: bool = False, codec: PlotCodec | None = None
             ) -> SimResult:
    """Run a scenario in memory (deterministic for sc.seed)."""
    codec = codec if codec is not None else PlotCodec()
    bias = BiasModel(sc)
    fd = sc.frames == "fd"
    frames_per_plot = 1 if fd else 2
    gap = sc.bus.frame_gap_us

    events: list[RadarEvents] = []
    dropped = 0
    for radar in sc.radars:
        ev, d = _schedule_radar(sc, radar, bias, codec.track_max, codec, noise_free)
        events.append(ev)
        dropped += d

    # Bus timing per radar: detection + latency, never reordered within a radar.
    sched: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
    for ev in events:
        idx = np.flatnonzero(ev.detected)
        j = sc.bus.latency_jitter_us
        lat = sc.bus.latency_us + rng_for(sc.seed, "latency", ev.radar).integers(
            -j, j + 1, idx.size)
        desired = _spread(ev.t_us[idx] + lat, frames_per_plot * gap)
        for k in range(frames_per_plot):
            sched.append((desired + k * gap, np.full(idx.size, ev.radar),
                          np.arange(idx.size), np.full(idx.size, k)))
    want = np.concatenate([s[0] for s in sched])
    rad = np.concatenate([s[1] for s in sched])
    seq = np.concatenate([s[2] for s in sched])
    part = np.concatenate([s[3] for s in sched])
    order = np.lexsort((part, seq, rad, want))
    bus_us = _spread(want[order], gap) + sc.bus.epoch_s * 1_000_000
    rad, seq, part = rad[order], seq[order], part[order]

    # The radar's clock offset moves the stamp it puts on the bus, nothing else.
    clock_us = {r.id: int(round(r.clock_offset_s * 1e6)) for r in sc.radars}
    # Encode each plot once (cantools, from the DBC); decode back for plots.csv.
    by_radar = {ev.radar: ev for ev in events}
    det_idx = {ev.radar: np.flatnonzero(ev.detected) for ev in events}
    encoded: dict[tuple[int, int], list[Any]] = {}
    frames: list[Frame] = []
    plots: list[dict[str, Any]] = []
    chan = sc.bus.channel
    for k in range(rad.size):
        rid, s, p = int(rad[k]), int(seq[k]), int(part[k])
        key = (rid, s)
        if key not in encoded:
            ev = by_radar[rid]
            e = int(det_idx[rid][s])
            q = int(ev.quality[e])
            encoded[key] = codec.encode(rid, s % codec.counter_modulus, int(ev.track[e]),
                                        int(ev.t_us[e]) + clock_us[rid], float(ev.meas[e, 0]),
                                        float(ev.meas[e, 1]), float(ev.meas[e, 2]), q, fd)
        ef = encoded[key][p]
        frames.append(Frame(int(bus_us[k]), chan, ef.can_id, ef.data, is_extended=ef.is_extended,
                            is_fd=ef.is_fd, brs=ef.brs))
        if p == frames_per_plot - 1:  # the plot is complete on the bus
            parts = encoded.pop(key)
            sig = [codec.decode(x.can_id, x.data)[1] for x in parts]
            pv = plot_from_signals(sig[0], sig[-1])
            ev = by_radar[rid]
            e = int(det_idx[rid][s])
            plots.append({"time_us": pv.time_us, "radar": rid, "track": pv.track,
                          "range_m": pv.range_m, "azimuth_rad": pv.azimuth_rad,
                          "elevation_rad": pv.elevation_rad, "quality": pv.quality,
                          "target": int(ev.target[e]), "outlier": int(ev.outlier[e]),
                          "counter": pv.counter, "bus_time_us": int(bus_us[k])})

    header, truth = _truth_table(sc, bias)
    per_radar = {str(ev.radar): int(ev.detected.sum()) for ev in events}
    tracks = {str(ev.radar): int(np.unique(ev.track[ev.detected]).size) for ev in events}
    counts = {"plots": len(plots), "frames": len(frames), "plots_per_radar": per_radar,
              "tracks_per_radar": tracks,
              "outliers": int(sum(p["outlier"] for p in plots)),
              "beam_passes": int(sum(ev.t_us.size for ev in events)),
              "dropped_unrepresentable": dropped, "truth_rows": int(truth.shape[0])}
    return SimResult(sc, noise_free, frames, plots, header, truth, counts)


def _truth_table(sc: Scenario, bias: BiasModel) -> tuple[list[str], FloatArray]:
    tau = truth_grid(sc)
    cols: list[np.ndarray] = [sc.mission_start_us + np.rint(tau * 1e6)]
    header = ["time_us"]
    units = ("m", "rad", "rad")
    for radar in sc.radars:
        b = bias.bias(radar.id, tau)
        for ai, axis in enumerate(AXES):
            header.append(f"bias_r{radar.id}_{axis}_{units[ai]}")
            cols.append(b[:, ai])
    for radar in sc.radars:
        if radar.id == sc.main_radar:
            continue
        rb = bias.relative_bias(radar.id, tau)
        for ai, axis in enumerate(AXES):
            header.append(f"relbias_r{radar.id}_{axis}_{units[ai]}")
            cols.append(rb[:, ai])
    for tg in sc.targets:
        p = target_position(tg, tau)
        for ci, c in enumerate("xyz"):
            header.append(f"target{tg.index}_{c}_m")
            cols.append(p[:, ci])
        header.append(f"target{tg.index}_exists")
        cols.append(target_exists(tg, tau).astype(np.float64))
    return header, np.stack(cols, axis=1)


# --------------------------------------------------------------------------
# Output files
# --------------------------------------------------------------------------


def _term_dict(axis: str, t: BiasTerm) -> dict[str, Any]:
    k = 1.0 if axis == "range" else 180.0 / math.pi
    if t.law == "constant":
        return {"law": t.law, "value": t.value * k}
    if t.law == "linear":
        return {"law": t.law, "rate_per_s": t.rate * k}
    if t.law == "sinusoid":
        return {"law": t.law, "amplitude": t.amplitude * k, "period_s": t.period_s,
                "phase_deg": math.degrees(t.phase_rad)}
    if t.law == "step":
        return {"law": t.law, "time_s": t.time_s, "size": t.size * k}
    return {"law": t.law, "sigma_per_sqrt_s": t.sigma * k}


def _degrees(d: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, v in d.items():
        if key.endswith("_rad"):
            out[key[:-4] + "_deg"] = math.degrees(v)
        elif isinstance(v, float) and math.isinf(v):
            out[key] = None
        else:
            out[key] = v
    return out


def resolved_scenario(res: SimResult, dbc: Path, files: dict[str, str]) -> dict[str, Any]:
    """The content of scenario.json (all defaults resolved; see docs/scenarios.md)."""
    sc = res.scenario
    radars = []
    for r in sc.radars:
        radars.append({
            "id": r.id, "name": r.name, "main": r.id == sc.main_radar,
            "site_nominal_m": list(r.site_nominal_m),
            "position_error_m": list(r.position_error_m),
            "site_true_m": list(r.site_true_m),
            "estimator_site": r.estimator_site,
            "site_estimator_m": list(r.site_estimator_m),
            "noise": {"range_m": r.sigma_range_m, "azimuth_rad": r.sigma_azimuth_rad,
                      "elevation_rad": r.sigma_elevation_rad,
                      "azimuth_deg": math.degrees(r.sigma_azimuth_rad),
                      "elevation_deg": math.degrees(r.sigma_elevation_rad)},
            "scan_period_s": r.scan_period_s, "scan_phase_deg": math.degrees(r.scan_phase_rad),
            "detection_probability": r.detection_probability,
            "track_drop_scans": r.track_drop_scans, "first_track": r.first_track,
            "min_range_m": r.min_range_m, "max_range_m": r.max_range_m,
            "min_elevation_deg": math.degrees(r.min_elevation_rad),
            "max_elevation_deg": math.degrees(r.max_elevation_rad),
            "bias": {a: [_term_dict(a, t) for t in r.bias[a]] for a in AXES},
            "bias_units": {a: AXIS_UNIT[a] for a in AXES},
            "mount_tilt_deg": [math.degrees(r.mount_pitch_rad), math.degrees(r.mount_roll_rad)],
            "clock_offset_s": r.clock_offset_s,
        })
    targets = []
    for t in sc.targets:
        d = _degrees(dataclasses.asdict(t))
        keep = {"index", "name", "motion", "speed_mps", "appear_s", "disappear_s"}
        keep |= {"line": {"start_m", "heading_deg", "climb_mps"},
                 "weave": {"start_m", "heading_deg", "climb_mps", "weave_amplitude_m",
                           "weave_period_s", "weave_phase_deg"},
                 "circle": {"center_m", "radius_m", "start_bearing_deg", "clockwise"},
                 "waypoints": {"waypoints_m", "loop"}}[t.motion]
        targets.append({k: (list(map(list, v)) if k == "waypoints_m" else
                            list(v) if isinstance(v, tuple) else v)
                        for k, v in d.items() if k in keep})
    blob = dbc.read_bytes()
    return {
        "format": "radsim-scenario-1",
        "radsim_version": __version__,
        "name": sc.name, "description": sc.description,
        "source": sc.source, "source_sha256": sc.source_sha256,
        "seed": sc.seed, "duration_s": sc.duration_s, "noise_free": res.noise_free,
        "mission_start_us": sc.mission_start_us,
        "mission_end_us": sc.mission_start_us + int(round(sc.duration_s * 1e6)),
        "truth_period_s": sc.truth_period_s, "frames": sc.frames,
        "main_radar": sc.main_radar,
        "radars": radars, "targets": targets,
        "outliers": _degrees(dataclasses.asdict(sc.outliers)),
        "bus": dataclasses.asdict(sc.bus),
        "dbc": str(dbc), "dbc_sha256": hashlib.sha256(blob).hexdigest(),
        "counts": res.counts,
        "files": files,
        "plots_columns": list(PLOTS_COLUMNS),
        "truth_columns": res.truth_header,
    }


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_outputs(res: SimResult, out: Path, dbc: Path) -> dict[str, Path]:
    """Write plots.log, plots.csv, truth.csv and scenario.json into out."""
    out.mkdir(parents=True, exist_ok=True)
    files = {"plots_log": "plots.log", "plots_csv": "plots.csv", "truth_csv": "truth.csv",
             "scenario_json": "scenario.json"}
    write_log(out / files["plots_log"], res.frames)
    with open(out / files["plots_csv"], "w", encoding="ascii", newline="\n") as fh:
        fh.write(",".join(PLOTS_COLUMNS) + "\n")
        for p in res.plots:
            fh.write(",".join(_fmt(p[c]) for c in PLOTS_COLUMNS) + "\n")
    with open(out / files["truth_csv"], "w", encoding="ascii", newline="\n") as fh:
        fh.write(",".join(res.truth_header) + "\n")
        exist_cols = {i for i, h in enumerate(res.truth_header)
                      if h == "time_us" or h.endswith("_exists")}
        for row in res.truth:
            fh.write(",".join(str(int(v)) if i in exist_cols else repr(float(v))
                              for i, v in enumerate(row)) + "\n")
    doc = resolved_scenario(res, dbc, files)
    with open(out / files["scenario_json"], "w", encoding="utf-8") as fh:
        json.dump(doc, fh, indent=2, sort_keys=False)
        fh.write("\n")
    return {k: out / v for k, v in files.items()}


def run(sc: Scenario, out: Path, *, noise_free: bool = False, dbc: str | None = None
        ) -> SimResult:
    """Simulate sc and write its files into out (the `radsim simulate` command)."""
    path = dbc_path(dbc)
    codec = PlotCodec(load_dbc(path))
    res = simulate(sc, noise_free=noise_free, codec=codec)
    write_outputs(res, out, path)
    return res
