"""regd's metrics file ([metrics] file, period_s): the Prometheus text format
read back with prometheus_client's own parser, its values checked against
what regd reports elsewhere on the same run: the --stats JSON line, the
final status line (its own printer of the heartbeat and pairing counters)
and the last estimate of each estimator in --estimates-out.

Run by ctest (regd_metrics) with REGD set; by hand:
    REGD=build/tools/regd/regd .venv/bin/python -m pytest tests/regd/test_metrics.py -q
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from prometheus_client.parser import text_string_to_metric_families

from regdlog import Frame, read_jsonl, read_log, write_log

SRC = Path(os.environ.get("RADREG_SOURCE_DIR", Path(__file__).resolve().parents[2]))
REGD = os.environ.get("REGD", str(SRC / "build" / "tools" / "regd" / "regd"))
from radsim import regdconf

Labels = tuple[tuple[str, str], ...]


def parse(text: str) -> dict[str, dict[Labels, float]]:
    """{sample name: {sorted labels: value}}, and every family typed."""
    out: dict[str, dict[Labels, float]] = {}
    for fam in text_string_to_metric_families(text):
        assert fam.type in ("counter", "gauge", "histogram"), (fam.name, fam.type)
        assert fam.documentation, fam.name
        for s in fam.samples:
            out.setdefault(s.name, {})[tuple(sorted(s.labels.items()))] = s.value
    return out


def one(m: dict[str, dict[Labels, float]], name: str, **labels: str) -> float:
    return m[name][tuple(sorted(labels.items()))]


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """paper.toml (300 s) with faults added, replayed with --stats, the
    metrics file, --estimates-out and a comparison estimator."""
    work = tmp_path_factory.mktemp("metrics")
    subprocess.run([sys.executable, "-m", "radsim", "simulate",
                    str(SRC / "scenarios" / "paper.toml"), "--out", str(work), "--duration",
                    "300", "-q"], check=True)
    frames = read_log(work / "plots.log")
    faulty: list[Frame] = []
    for i, f in enumerate(frames):
        faulty.append(f)
        if i % 97 == 0:
            faulty.append(Frame(f.t_us, f.ifname, 0x7F0, b"\x01\x02"))      # unknown id
        if i % 89 == 0 and not f.fd and len(f.data) > 1:
            faulty.append(Frame(f.t_us, f.ifname, f.can_id, f.data[:-1]))  # wrong length
    write_log(work / "faulty.log", faulty)
    ini = regdconf.write_regd_ini(work / "scenario.json", work / "regd.ini", state_file="",
                                  compare=["msr"],
                                  overrides={"metrics": {"file": "regd.prom", "period_s": "60"}})
    est = work / "est.jsonl"
    p = subprocess.run([REGD, "--config", str(ini), "--replay", str(work / "faulty.log"),
                        "--estimates-out", str(est), "--stats"], capture_output=True, text=True,
                       timeout=120, cwd=work,
                       env={k: v for k, v in os.environ.items() if k != "STATE_DIRECTORY"})
    assert p.returncode == 0, p.stderr
    stats = json.loads(p.stdout.strip().splitlines()[-1])
    status = [ln for ln in p.stderr.splitlines() if "info: status:" in ln][-1]
    text = (work / "regd.prom").read_text()
    return {"work": work, "stats": stats, "status": status, "text": text,
            "metrics": parse(text), "est": read_jsonl(est), "frames": len(faulty)}


def status_fields(line: str) -> dict[str, str]:
    return dict(tok.split("=", 1) for tok in line.split("status: ", 1)[1].split() if "=" in tok)


def test_counters_match_stats_and_status_line(run: dict[str, Any]) -> None:
    m, st = run["metrics"], run["stats"]
    assert not (run["work"] / "regd.prom.tmp").exists()
    for metric, key in (("regd_frames_read_total", "frames_read"),
                        ("regd_frames_processed_total", "frames_processed"),
                        ("regd_plots_total", "plots"),
                        ("regd_plots_accepted_total", "plots_accepted"),
                        ("regd_corrected_plots_total", "corrected_plots"),
                        ("regd_estimate_updates_total", "estimate_updates")):
        assert one(m, metric) == st[key], metric
    assert st["frames_read"] == run["frames"]
    f = status_fields(run["status"])
    assert one(m, "regd_rx_frames_total") == int(f["rx"])
    for reason in ("unknown_id", "wrong_dlc", "out_of_range", "unmatched_part", "duplicate",
                   "time_backwards"):
        assert one(m, "regd_frames_rejected_total", reason=reason) == int(f[reason]), reason
    # The faults injected are counted (the test's own input, not regd's output).
    assert one(m, "regd_frames_rejected_total", reason="unknown_id") > 0
    assert one(m, "regd_frames_rejected_total", reason="wrong_dlc") > 0
    for metric, key in (("regd_error_frames_total", "error_frames"),
                        ("regd_kernel_drops_total", "kernel_drops"),
                        ("regd_send_failures_total", "tx_drops"),
                        ("regd_ignored_frames_total", "ignored"),
                        ("regd_unconfigured_frames_total", "unconfigured"),
                        ("regd_rx_time_backwards_total", "rx_time_backwards"),
                        ("regd_corrected_unrepresentable_total", "corr_unrepresentable"),
                        ("regd_bias_unrepresentable_total", "bias_unrepresentable"),
                        ("regd_heartbeats_total", "heartbeats"),
                        ("regd_state_saves_total", "saves"),
                        ("regd_mission_clock_resets_total", "clock_resets"),
                        ("regd_pairing_forced_total", "forced"),
                        ("regd_pairing_track_evictions_total", "evictions")):
        assert one(m, metric) == int(f[key]), metric
    assert one(m, "regd_state", state="stopping") == 1
    assert sum(m["regd_state"].values()) == 1


def test_per_radar_pairing_and_estimator_state(run: dict[str, Any]) -> None:
    m = run["metrics"]
    # r1=plots:N,samples:N,unpaired:N,igmsr:valid:COUNT,msr:...  r2=plots:N,main
    radars = re.findall(r" r(\d)=(\S+)", run["status"])
    assert len(radars) == 2
    for radar, fields in radars:
        parts = fields.split(",")
        assert one(m, "regd_pairing_plots_total", radar=radar) == int(parts[0].split(":")[1])
        if parts[1] == "main":
            assert (("radar", radar),) not in m["regd_pairing_samples_total"]
            continue
        assert one(m, "regd_pairing_samples_total", radar=radar) == int(parts[1].split(":")[1])
        assert one(m, "regd_pairing_unpaired_total", radar=radar) == int(parts[2].split(":")[1])
        # after plots, samples, unpaired: named counters (behind:N, ahead:N),
        # then one KIND:STATE:COUNT per estimator
        for slot, est in enumerate(p for p in parts[3:] if p.count(":") == 2):
            kind, state, count = est.split(":")
            lab = {"radar": radar, "estimator": kind, "primary": "true" if slot == 0 else "false"}
            for s in ("converging", "valid", "stale", "reset"):
                assert one(m, "regd_estimator_state", state=s, **lab) == (s == state), (lab, s)
            assert one(m, "regd_estimator_samples", **lab) == int(count)
    # Every rejection reason of the pairing engine is present, none negative.
    reasons = {dict(k)["reason"] for k in m["regd_pairing_rejected_total"]}
    assert {"nopair", "time", "implausible", "full"} <= reasons
    assert all(v >= 0 for v in m["regd_pairing_rejected_total"].values())


def test_bias_values_and_std_errors_are_the_last_estimates(run: dict[str, Any]) -> None:
    m = run["metrics"]
    last: dict[tuple[int, str], dict[str, Any]] = {}
    for row in run["est"]:
        last[(row["radar"], row["estimator"])] = row
    assert len(last) == 2  # igmsr and msr of radar 1
    for (radar, kind), row in last.items():
        lab = {"radar": str(radar), "estimator": kind,
               "primary": "true" if row["primary"] else "false"}
        for metric, key in (("regd_bias_range_meters", "bias_range_m"),
                            ("regd_bias_azimuth_radians", "bias_azimuth_rad"),
                            ("regd_bias_elevation_radians", "bias_elevation_rad"),
                            ("regd_bias_range_std_error_meters", "std_range_m"),
                            ("regd_bias_azimuth_std_error_radians", "std_azimuth_rad"),
                            ("regd_bias_elevation_std_error_radians", "std_elevation_rad"),
                            ("regd_estimator_quality", "quality")):
            assert math.isclose(one(m, metric, **lab), row[key], rel_tol=1e-9,
                                abs_tol=1e-12), (metric, lab)
        assert one(m, "regd_estimator_window", **lab) == row["window"]


def test_latency_histogram(run: dict[str, Any]) -> None:
    m, lat = run["metrics"], run["stats"]["latency_ns"]
    name = "regd_corrected_plot_latency_seconds"
    buckets = sorted(((float(dict(k)["le"]), v) for k, v in m[name + "_bucket"].items()))
    assert buckets[-1][0] == math.inf
    counts = [v for _, v in buckets]
    assert counts == sorted(counts), "cumulative counts must not decrease"
    assert one(m, name + "_count") == lat["count"] == buckets[-1][1] > 0
    assert one(m, "regd_corrected_plot_latency_max_seconds") == pytest.approx(lat["max"] * 1e-9)
    # The median of --stats lies in the bucket where the count crosses half.
    half = next(le for le, v in buckets if v >= (lat["count"] + 1) // 2)
    below = max([le for le, v in buckets if le < half] or [0.0])
    assert below * (1 - 0.04) <= lat["median"] * 1e-9 <= half * (1 + 0.04), (below, half, lat)
    # Mean between the smallest and the largest value.
    mean = one(m, name + "_sum") / one(m, name + "_count")
    assert 0 < mean <= lat["max"] * 1e-9


def test_written_atomically_every_period_while_running(run: dict[str, Any],
                                                       tmp_path: Path) -> None:
    """A reader polling the file while regd rewrites it every 0.1 s never sees
    a partial file, and the counters it sees grow with what was sent."""
    work = run["work"]
    frames = read_log(work / "plots.log")
    ini = regdconf.write_regd_ini(work / "scenario.json", tmp_path / "fast.ini", state_file="",
                                  overrides={"metrics": {"file": str(tmp_path / "regd.prom"),
                                                         "period_s": "0.1"}})
    err = (tmp_path / "regd.err").open("w")
    p = subprocess.Popen([REGD, "--config", str(ini), "--replay", "-"], stdin=subprocess.PIPE,
                         stderr=err, text=True)
    assert p.stdin is not None
    prom = tmp_path / "regd.prom"
    seen: list[float] = []
    chunk = len(frames) // 20
    for i in range(20):
        p.stdin.write("".join(f.line() + "\n" for f in frames[i * chunk:(i + 1) * chunk]))
        p.stdin.flush()
        deadline = time.monotonic() + 0.3
        while time.monotonic() < deadline:
            if prom.exists():
                text = prom.read_text()
                assert text.rstrip().endswith(
                    "regd_corrected_plot_latency_max_seconds " + text.rstrip().rsplit(" ", 1)[1])
                seen.append(one(parse(text), "regd_frames_read_total"))
            time.sleep(0.01)
    p.stdin.close()
    assert p.wait(timeout=60) == 0
    err.close()
    assert len(seen) > 20 and seen == sorted(seen) and seen[-1] <= 20 * chunk
    assert len(set(seen)) > 5  # rewritten as the frames came, not only at the end
    final = parse(prom.read_text())
    assert one(final, "regd_frames_read_total") == 20 * chunk
    assert not (tmp_path / "regd.prom.tmp").exists()


def test_unwritable_metrics_path_is_logged_once_and_regd_keeps_running(
        run: dict[str, Any], tmp_path: Path) -> None:
    work = run["work"]
    ini = regdconf.write_regd_ini(work / "scenario.json", tmp_path / "bad.ini", state_file="",
                                  overrides={"metrics": {"file": str(tmp_path / "no" / "r.prom"),
                                                         "period_s": "0.1"}})
    p = subprocess.Popen([REGD, "--config", str(ini), "--replay", "-"], stdin=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    _, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    errors = [ln for ln in stderr.splitlines() if "cannot write the metrics" in ln]
    assert len(errors) == 1, stderr
    assert "No such file or directory" in errors[0]
