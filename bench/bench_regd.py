#!/usr/bin/env python3
"""bench_regd: regd --replay throughput (frames per second) and per-plot latency
(frame in -> corrected plot out, measured inside regd on CLOCK_MONOTONIC,
--stats) on a long generated log. Prints one JSON object per line, medians
over --runs runs:

  {"bench":"regd_replay","config":"igmsr","scenario":"dense","frames":1000000,
   "runs":5,"median_fps":...,"median_fps_cpu":...,"min_fps":...,"max_fps":...,
   "frames_read":...,"frames_processed":...,"dropped":0,"latency_median_ns":...,
   "latency_p99_ns":...,"target_fps":900000,"meets_target":...,"load_avg":...}

median_fps is frames per second of wall time of the replay loop; the machine
is shared, so median_fps_cpu (frames per second of the process's CPU time over
the same loop) is given too, and load_avg says how busy the machine was.

The log is generated once into --work (default out/bench-regd, outside git)
and reused while it exists: radsim simulate of a generated "dense" scenario
(4 radars, 16 orbiting targets, classic CAN PlotA/PlotB, about 80 frames per
second of log time, at least --frames frames), or of a shipped scenario with
--scenario many.toml (CAN FD, sparse: 4.4 frames/s, so the once-a-second
heartbeat dominates the output).

Configurations:
  igmsr       the default: IGMSR, corrected plots and bias/heartbeat frames
              written to /dev/null as a candump log (--replay-out)
  igmsr+json  the same plus every estimate update as a JSON line (--estimates-out)
  all         IGMSR and five comparison estimators (MSR, LS, RLS, KF, IGMSR-T)
  every       IGMSR and every comparison estimator (the five, CVKF and IGMSR-A):
              what the end-to-end runs over vcan configure (tools/e2e)

Target (the brief): 100 x a saturated 1 Mbit/s classic CAN bus (about 9,000
frames/s) = 900,000 frames/s in replay on one core, with frames read ==
frames processed.

    cmake --build build --target regd && .venv/bin/python bench/bench_regd.py \\
        --regd build/tools/regd/regd
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

SRC = Path(__file__).resolve().parents[1]
TARGET_FPS = 900_000
CONFIGS: dict[str, dict[str, Any]] = {
    "igmsr": {"compare": [], "json": False},
    "igmsr+json": {"compare": [], "json": True},
    "all": {"compare": ["msr", "ls", "rls", "kf", "igmsr-t"], "json": False},
    # None: every kind radsim knows but the primary, IGMSR (radsim.protocol.KINDS,
    # as tools/e2e configures regd), so that a new estimator is not left out
    "every": {"compare": None, "json": False},
}


def dense_toml(radars: int = 4, targets: int = 16) -> str:
    """A busy ship: `radars` radars (radar 0 the main one) on one mast line,
    `targets` targets on orbits that stay in coverage for ever, classic CAN.
    About 90 frames per second of log time for 4 x 16: a bus this busy makes
    the per-frame work, not the once-a-second heartbeat, the cost."""
    out = ['[scenario]', 'name = "dense"',
           f'description = "{radars} radars, {targets} orbiting targets, classic CAN (bench_regd)"',
           'duration_s = 3600.0', 'seed = 7', 'frames = "classic"', 'main_radar = 0', '',
           '[bus]', 'latency_us = 2000', 'latency_jitter_us = 500', 'frame_gap_us = 100', '']
    for r in range(radars):
        out += ['[[radar]]', f'id = {r}', f'site_m = [{-30.0 + 20.0 * r}, {3.0 * r}, {15.0 + r}]',
                'sigma_range_m = 80.0', 'sigma_azimuth_deg = 0.25', 'sigma_elevation_deg = 0.25',
                f'scan_period_s = {1.0 + 0.37 * r:.2f}', f'scan_phase_deg = {47.0 * r:.1f}',
                'detection_probability = 0.9', 'track_drop_scans = 3', 'max_range_m = 80000.0',
                '[[radar.bias.range]]', 'law = "constant"', f'value = {40.0 * (r % 3) - 30.0}',
                '[[radar.bias.azimuth]]', 'law = "sinusoid"', 'amplitude = 0.3',
                f'period_s = {1800.0 + 300.0 * r}', '[[radar.bias.elevation]]', 'law = "constant"',
                f'value = {0.2 * (r % 2) - 0.1}', '']
    for k in range(targets):
        out += ['[[target]]', 'motion = "circle"',
                f'center_m = [{(k % 4 - 1.5) * 12000.0}, {(k // 4 - 1.5) * 12000.0}, '
                f'{500.0 + 400.0 * k}]',
                f'radius_m = {2000.0 + 250.0 * k}', f'start_bearing_deg = {37.0 * k % 360}',
                f'speed_mps = {60.0 + 10.0 * k}', f'clockwise = {"true" if k % 2 else "false"}', '']
    return "\n".join(out)


def generate(work: Path, scenario: str, frames: int, python: str) -> Path:
    """The log, generated once: the duration grows until it holds `frames`."""
    run = work / f"{Path(scenario).stem}-{frames}"
    meta = run / "scenario.json"
    if meta.exists() and json.loads(meta.read_text())["counts"]["frames"] >= frames:
        return run
    if scenario == "dense":
        toml = work / "dense.toml"
        toml.write_text(dense_toml())
        duration = frames / 85.0
    else:
        toml = SRC / "scenarios" / scenario
        duration = frames / 4.4  # many.toml: ~4.4 frames/s on average over long runs
    while True:
        t = time.monotonic()
        subprocess.run([python, "-m", "radsim", "simulate", str(toml),
                        "--out", str(run), "--duration", f"{duration:.0f}", "-q"], check=True)
        got = json.loads(meta.read_text())["counts"]["frames"]
        print(f"bench_regd: generated {got} frames ({duration:.0f} s of {scenario}) in "
              f"{time.monotonic() - t:.0f} s -> {run}", file=sys.stderr)
        if got >= frames:
            return run
        duration *= 1.1 * frames / max(got, 1)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--regd", default=str(SRC / "build" / "tools" / "regd" / "regd"))
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--frames", type=int, default=1_000_000, help="least frames in the log")
    p.add_argument("--scenario", default="dense",
                   help="dense (generated: 4 radars, 16 targets, classic; the default) or a file "
                        "of scenarios/, e.g. many.toml")
    p.add_argument("--work", type=Path, default=SRC / "out" / "bench-regd")
    p.add_argument("--configs", default=",".join(CONFIGS), help="comma list of " + ", ".join(CONFIGS))
    p.add_argument("--python", default=sys.executable, help="Python with radsim")
    args = p.parse_args()
    if args.frames < 1_000_000:
        print("bench_regd: note: fewer than the 1,000,000 frames the brief asks for",
              file=sys.stderr)
    args.work.mkdir(parents=True, exist_ok=True)
    run = generate(args.work, args.scenario, args.frames, args.python)
    from radsim import regdconf
    from radsim.protocol import KINDS

    for name in args.configs.split(","):
        cfg = CONFIGS[name]
        compare = [k for k in KINDS if k != "igmsr"] if cfg["compare"] is None else cfg["compare"]
        ini = regdconf.write_regd_ini(run / "scenario.json", args.work / f"{name}.ini",
                                      compare=compare, state_file="")
        stats = []
        for _ in range(args.runs):
            cmd = [args.regd, "--config", str(ini), "--replay", str(run / "plots.log"),
                   "--replay-out", os.devnull, "--no-state", "--stats", "-q"]
            if cfg["json"]:
                cmd += ["--estimates-out", os.devnull]
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            stats.append(json.loads(out.strip().splitlines()[-1]))
        fps = [s["frames_per_s"] for s in stats]
        cpu_fps = [s["frames_per_cpu_s"] for s in stats]
        read = {s["frames_read"] for s in stats}
        done = {s["frames_processed"] for s in stats}
        med = statistics.median(fps)
        print(json.dumps({
            "bench": "regd_replay", "config": name, "scenario": Path(args.scenario).stem,
            "frames": stats[0]["frames_read"], "plots": stats[0]["plots"],
            "corrected_plots": stats[0]["corrected_plots"],
            "estimate_updates": stats[0]["estimate_updates"], "runs": len(stats),
            "median_fps": round(med), "min_fps": round(min(fps)), "max_fps": round(max(fps)),
            "median_fps_cpu": round(statistics.median(cpu_fps)),
            "median_wall_s": round(statistics.median(s["wall_s"] for s in stats), 4),
            "median_cpu_s": round(statistics.median(s["cpu_s"] for s in stats), 4),
            "frames_read": max(read), "frames_processed": min(done),
            "dropped": max(read) - min(done) if len(read) == 1 and len(done) == 1 else None,
            "latency_median_ns": statistics.median(s["latency_ns"]["median"] for s in stats),
            "latency_p99_ns": statistics.median(s["latency_ns"]["p99"] for s in stats),
            "latency_max_ns": max(s["latency_ns"]["max"] for s in stats),
            "target_fps": TARGET_FPS, "meets_target": med >= TARGET_FPS,
            "meets_target_cpu": statistics.median(cpu_fps) >= TARGET_FPS,
            "load_avg": round(os.getloadavg()[0], 2),
            "machine": f"{platform.machine()} {os.cpu_count()} cpus",
        }), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
