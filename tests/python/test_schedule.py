"""Scan scheduling, detection probability and track numbering.

Beam law (the brief): radar i with period T and phase phi sees a target at
azimuth az at t = t_rev_start + T * az / 2pi, i.e. phi + 2 pi tau / T equals the
target's true azimuth (from the true site) modulo 2 pi at every plot time.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from conftest import simulate


def _psi_revs(run, rid: int, sel: np.ndarray) -> np.ndarray:
    """(beam azimuth - target azimuth) / 2pi at each selected plot: an integer
    (the pass number) if the beam law holds."""
    sj, truth = run.scenario, run.truth
    r = next(x for x in sj["radars"] if x["id"] == rid)
    site = np.asarray(r["site_true_m"])
    t_grid = truth["time_us"].astype(float)
    out = np.empty(sel.size)
    plots = run.plots[sel]
    for k in np.unique(plots["target"]):
        m = plots["target"] == k
        x = truth[f"target{k}_x_m"] - site[0]
        y = truth[f"target{k}_y_m"] - site[1]
        a_grid = np.unwrap(np.arctan2(x, y))  # clockwise from north, continuous in time
        a = np.interp(plots["time_us"][m].astype(float), t_grid, a_grid)
        tau = (plots["time_us"][m] - sj["mission_start_us"]) * 1e-6
        beam = math.radians(r["scan_phase_deg"]) + 2 * math.pi * tau / r["scan_period_s"]
        out[m] = (beam - a) / (2 * math.pi)
    return out


@pytest.mark.parametrize("name", ["paper", "async"])
def test_every_plot_is_where_the_beam_points(name: str, tmp_path: Path) -> None:
    run = simulate(name, tmp_path, "--noise-free", "--duration", "240",
                   "--truth-period", "0.01")
    for r in run.scenario["radars"]:
        sel = np.flatnonzero(run.plots["radar"] == r["id"])
        revs = _psi_revs(run, r["id"], sel)
        # microsecond timestamps alone give ~3e-6 rad of beam angle; 1e-4 rad
        # leaves room for interpolating the 10 ms truth grid.
        assert np.abs(revs - np.rint(revs)).max() * 2 * math.pi < 1e-4


def test_async_radars_really_are_asynchronous(tmp_path: Path) -> None:
    run = simulate("async", tmp_path, "--duration", "600")
    p = run.plots
    t1 = p["time_us"][p["radar"] == 1]
    t2 = p["time_us"][p["radar"] == 2]
    assert np.intersect1d(t1, t2).size == 0
    # per target, the lag from a main-radar plot to the nearest radar-1 plot varies
    for k in np.unique(p["target"]):
        a = np.sort(p["time_us"][(p["radar"] == 1) & (p["target"] == k)])
        b = np.sort(p["time_us"][(p["radar"] == 2) & (p["target"] == k)])
        j = np.clip(np.searchsorted(a, b), 1, a.size - 1)
        lag = np.minimum(np.abs(a[j] - b), np.abs(a[j - 1] - b)) * 1e-6
        assert lag.std() > 0.1 and lag.max() > 0.3
    # and the scan periods are the configured ones (median spacing per target)
    for r in run.scenario["radars"]:
        for k in np.unique(p["target"]):
            t = np.sort(p["time_us"][(p["radar"] == r["id"]) & (p["target"] == k)]) * 1e-6
            assert abs(np.median(np.diff(t)) - r["scan_period_s"]) < 0.02 * r["scan_period_s"]


def test_detection_probability_is_respected(tmp_path: Path) -> None:
    # paper.toml: both targets in coverage all the run, so every beam pass is a
    # detection opportunity; passes = D / T within 2 (the target's net azimuth
    # change over the run is less than one turn).
    run = simulate("paper", tmp_path, "--noise-free")
    sj, p = run.scenario, run.plots
    for r in sj["radars"]:
        pd = r["detection_probability"]
        n = 2 * sj["duration_s"] / r["scan_period_s"]  # two targets
        k = int((p["radar"] == r["id"]).sum())
        sd = math.sqrt(n * pd * (1 - pd))
        assert abs(k - pd * n) < 4 * sd + 4, (r["id"], k, pd * n)


def test_detection_probability_follows_the_configuration(tmp_path: Path) -> None:
    # async.toml: the two radars have different Pd (0.85, 0.95); both targets in
    # coverage all the run.
    run = simulate("async", tmp_path, "--noise-free")
    sj, p = run.scenario, run.plots
    rates = {}
    for r in sj["radars"]:
        n = 2 * sj["duration_s"] / r["scan_period_s"]
        rates[r["id"]] = (p["radar"] == r["id"]).sum() / n
        assert abs(rates[r["id"]] - r["detection_probability"]) < 0.03


def test_track_numbers_differ_between_radars(tmp_path: Path) -> None:
    for name in ("paper", "many"):
        run = simulate(name, tmp_path / name, "--duration", "900")
        p = run.plots
        sets = [set(p["track"][p["radar"] == r["id"]]) for r in run.scenario["radars"]]
        for i in range(len(sets)):
            for j in range(i + 1, len(sets)):
                assert not sets[i] & sets[j], name


def test_many_tracks_come_and_go_by_the_drop_rule(tmp_path: Path) -> None:
    run = simulate("many", tmp_path, "--noise-free")
    sj, p = run.scenario, run.plots
    end_us = sj["mission_end_us"]
    new_after_gap = 0
    ended_early = 0
    for r in sj["radars"]:
        rid, n_drop, T = r["id"], r["track_drop_scans"], r["scan_period_s"]
        sel = np.flatnonzero(p["radar"] == rid)
        revs = _psi_revs(run, rid, sel)
        assert np.abs(revs - np.rint(revs)).max() < 0.05  # beam law, coarse truth grid
        passes = np.rint(revs).astype(np.int64)
        rp = p[sel]
        # a track number belongs to one target only
        for tr in np.unique(rp["track"]):
            assert np.unique(rp["target"][rp["track"] == tr]).size == 1
        for k in np.unique(rp["target"]):
            m = rp["target"] == k
            order = np.argsort(rp["time_us"][m])
            tracks = rp["track"][m][order]
            pk = passes[m][order]
            missed = np.diff(pk) - 1
            assert (missed >= 0).all()
            changed = tracks[1:] != tracks[:-1]
            # the rule: a new number exactly when N or more passes were missed
            assert np.array_equal(changed, missed >= n_drop), (rid, k)
            new_after_gap += int(changed.sum())
        last = {tr: rp["time_us"][rp["track"] == tr].max() for tr in np.unique(rp["track"])}
        ended_early += sum(1 for t in last.values() if t < end_us - 60_000_000)
    assert new_after_gap >= 10  # tracks lost and re-acquired under new numbers
    assert ended_early >= 5  # tracks that end (targets leave or disappear)
