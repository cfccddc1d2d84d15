"""A noise-free run's plots, decoded from plots.log with cantools, equal
sph(true target position - true site) + true bias at the plot time, within
the DBC's quantisation (half a resolution step)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from conftest import load_toml, parse_log, simulate, sph

TRUTH_PERIOD = "0.01"  # fine truth grid: interpolating smooth motion is then exact to < 1 mm


def _decode_plots(run, dbc) -> dict[int, list[dict]]:
    """Per radar, the plots of plots.log joined from their frames (A+B or FD)."""
    out: dict[int, list[dict]] = {}
    pending: dict[int, dict] = {}
    for ts, can_id, is_fd, data in parse_log(run.log_lines):
        msg = dbc.get_message_by_frame_id(can_id)
        assert msg.is_fd == is_fd
        sig = msg.decode(data, decode_choices=False)
        radar = int(msg.name.rsplit("_R", 1)[1])
        if msg.name.startswith("PlotFD_"):
            out.setdefault(radar, []).append({**sig, "bus_us": ts})
        elif msg.name.startswith("PlotA_"):
            assert radar not in pending, "two part A frames without a part B"
            pending[radar] = sig
        else:
            assert msg.name.startswith("PlotB_")
            a = pending.pop(radar)
            assert a["Counter"] == sig["Counter"]
            out.setdefault(radar, []).append({**a, **sig, "bus_us": ts})
    assert not pending
    return out


def _interp(truth, col: str, t_us: np.ndarray) -> np.ndarray:
    return np.interp(t_us.astype(float), truth["time_us"].astype(float), truth[col])


def _check(name: str, tmp_path: Path, dbc, extra: tuple[str, ...] = (),
           duration_s: float = 240.0) -> int:
    run = simulate(name, tmp_path, "--noise-free", "--duration", str(duration_s),
                   "--truth-period", TRUTH_PERIOD, *extra)
    sj, truth = run.scenario, run.truth
    toml = load_toml(name)
    plots = _decode_plots(run, dbc)
    b = dbc.get_message_by_name("PlotB_R0")
    half = {s: b.get_signal_by_name(s).scale / 2 for s in ("Range", "Azimuth", "Elevation")}
    steps = [t["time_s"] for r in toml["radar"] for ts in r.get("bias", {}).values()
             for t in ts if t["law"] == "step"]
    n_checked = 0
    for radar_cfg in toml["radar"]:
        rid = radar_cfg["id"]
        # the true site straight from the TOML: nominal - platform position error
        site = np.asarray(radar_cfg["site_m"]) - np.asarray(
            radar_cfg.get("position_error_m", [0.0, 0.0, 0.0]))
        rs = next(r for r in sj["radars"] if r["id"] == rid)
        assert np.allclose(rs["site_true_m"], site)
        ps = plots[rid]
        t = np.array([p["Timestamp"] for p in ps], dtype=np.int64)
        meas = np.array([[p["Range"], p["Azimuth"], p["Elevation"]] for p in ps])
        tgt = run.plots["target"][run.plots["radar"] == rid]
        assert tgt.size == len(ps)
        pos = np.stack([np.array([_interp(truth, f"target{k}_{c}_m", t[i:i + 1])[0]
                                  for c in "xyz"]) for i, k in enumerate(tgt)])
        bias = np.stack([_interp(truth, f"bias_r{rid}_{ax}", t)
                         for ax in ("range_m", "azimuth_rad", "elevation_rad")], axis=1)
        want = sph(pos - site) + bias
        tau = (t - sj["mission_start_us"]) * 1e-6
        ok = np.ones(t.size, dtype=bool)
        for s in steps:  # the truth grid cannot interpolate across a step
            ok &= np.abs(tau - s) > float(TRUTH_PERIOD)
        dr = np.abs(meas[:, 0] - want[:, 0])
        daz = np.abs((meas[:, 1] - np.degrees(want[:, 1]) + 180.0) % 360.0 - 180.0)
        del_ = np.abs(meas[:, 2] - np.degrees(want[:, 2]))
        eps = 1e-6  # float slack on top of the half step
        assert dr[ok].max() <= half["Range"] + 1e-3, (rid, dr.max())
        assert daz[ok].max() <= half["Azimuth"] + eps, (rid, daz.max())
        assert del_[ok].max() <= half["Elevation"] + eps, (rid, del_.max())
        # and the quantisation is really there (values are not carried exactly)
        assert dr.max() > 0.0
        n_checked += int(ok.sum())
    return n_checked


def test_noise_free_paper_plots_match_truth(tmp_path: Path, dbc) -> None:
    assert _check("paper", tmp_path, dbc) > 100


def test_noise_free_step_plots_match_truth(tmp_path: Path, dbc) -> None:
    # long enough to contain the step at 900 s
    n = _check("step", tmp_path, dbc, duration_s=1000.0)
    assert n > 500


def test_noise_free_many_fd_plots_match_truth(tmp_path: Path, dbc) -> None:
    # CAN FD frames, circles, waypoints, random-walk biases, three radars
    assert _check("many", tmp_path, dbc) > 500


def test_classic_plots_forced_to_fd_match_truth(tmp_path: Path, dbc) -> None:
    assert _check("paper", tmp_path, dbc, ("--fd",)) > 100


def test_csv_carries_exactly_the_bus_values(tmp_path: Path, dbc) -> None:
    run = simulate("outliers", tmp_path, "--duration", "120")
    plots = _decode_plots(run, dbc)
    rows = run.plots
    got = {}
    for rid, ps in plots.items():
        got[rid] = iter(ps)
    for row in rows:  # plots.csv is in bus order, like the log
        p = next(got[int(row["radar"])])
        assert row["time_us"] == p["Timestamp"]
        assert row["track"] == p["Track"]
        assert row["counter"] == p["Counter"]
        assert row["quality"] == p["Quality"]
        assert row["range_m"] == p["Range"]
        assert row["azimuth_rad"] == math.radians(p["Azimuth"])
        assert row["elevation_rad"] == math.radians(p["Elevation"])
        assert row["bus_time_us"] == p["bus_us"]


def test_noisy_plots_scatter_like_the_configured_noise(tmp_path: Path) -> None:
    """Measured minus truth has the configured sigma (and bias is not in it twice)."""
    run = simulate("paper", tmp_path, "--duration", "900", "--truth-period", "0.05")
    truth, sj = run.truth, run.scenario
    for r in sj["radars"]:
        rid = r["id"]
        sel = run.plots[run.plots["radar"] == rid]
        t = sel["time_us"]
        pos = np.stack([[np.interp(float(ti), truth["time_us"].astype(float),
                                   truth[f"target{k}_{c}_m"]) for c in "xyz"]
                        for ti, k in zip(t, sel["target"])])
        want = sph(pos - np.asarray(r["site_true_m"]))
        bias = np.stack([_interp(truth, f"bias_r{rid}_{ax}", t)
                         for ax in ("range_m", "azimuth_rad", "elevation_rad")], axis=1)
        res = np.stack([sel["range_m"], sel["azimuth_rad"], sel["elevation_rad"]], 1) \
            - want - bias
        res[:, 1] = (res[:, 1] + np.pi) % (2 * np.pi) - np.pi
        sigma = np.array([r["noise"]["range_m"], r["noise"]["azimuth_rad"],
                          r["noise"]["elevation_rad"]])
        n = t.size
        assert np.all(np.abs(res.mean(axis=0)) < 4 * sigma / math.sqrt(n))
        assert np.all(np.abs(res.std(axis=0) / sigma - 1) < 0.1)
