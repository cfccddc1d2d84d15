"""Scoring functions for bias estimates against the truth (definitions:
docs/metrics.md). Pure NumPy on arrays; no I/O, no library calls.

Arrays of per-axis values have shape (n, 3), the axes being range (m),
azimuth (rad) and elevation (rad); times are microseconds (int64) or seconds
(float) as named. NaN in an estimate means "no estimate yet at that time".
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

AXES = ("range", "azimuth", "elevation")
FloatArray = np.ndarray


def hold(t_est_us: np.ndarray, x_est: FloatArray, t_grid_us: np.ndarray) -> FloatArray:
    """An estimate series as a step function of time: each estimate (taken at
    t_est_us[i], non-decreasing) holds until the next; evaluated at the grid
    times. NaN before the first estimate. (n_grid, 3)."""
    t_est_us = np.asarray(t_est_us, dtype=np.int64)
    x_est = np.asarray(x_est, dtype=float).reshape(-1, 3)
    out = np.full((len(t_grid_us), 3), np.nan)
    if t_est_us.size == 0:
        return out
    if np.any(np.diff(t_est_us) < 0):
        raise ValueError("estimate times must be non-decreasing")
    idx = np.searchsorted(t_est_us, np.asarray(t_grid_us, dtype=np.int64), side="right") - 1
    ok = idx >= 0
    out[ok] = x_est[idx[ok]]
    return out


def _mask(n: int, mask: np.ndarray | None) -> np.ndarray:
    return np.ones(n, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)


def accuracy(est: FloatArray, truth: FloatArray, threshold: Sequence[float],
             mask: np.ndarray | None = None) -> FloatArray:
    """The paper's registration accuracy per axis, in percent:
    mean over the time steps in `mask` where |b| >= threshold (the detection
    noise) and an estimate exists of max(0, 100 (1 - |b_est - b| / |b|)).
    NaN for an axis with no such step. (3,)."""
    est = np.asarray(est, dtype=float).reshape(-1, 3)
    truth = np.asarray(truth, dtype=float).reshape(-1, 3)
    m = _mask(est.shape[0], mask)
    thr = np.asarray(threshold, dtype=float)
    out = np.full(3, np.nan)
    for a in range(3):
        b = truth[:, a]
        sel = m & np.isfinite(est[:, a]) & (np.abs(b) >= thr[a]) & (np.abs(b) > 0)
        if sel.any():
            rel = np.abs(est[sel, a] - b[sel]) / np.abs(b[sel])
            out[a] = float(np.mean(np.maximum(0.0, 100.0 * (1.0 - rel))))
    return out


def _sel(est: FloatArray, mask: np.ndarray | None, a: int) -> np.ndarray:
    out: np.ndarray = _mask(est.shape[0], mask) & np.isfinite(est[:, a])
    return out


def rmse(est: FloatArray, truth: FloatArray, mask: np.ndarray | None = None) -> FloatArray:
    """Root mean square error per axis over the steps in mask with an estimate
    (NaN if none). (3,)."""
    est = np.asarray(est, dtype=float).reshape(-1, 3)
    truth = np.asarray(truth, dtype=float).reshape(-1, 3)
    out = np.full(3, np.nan)
    for a in range(3):
        s = _sel(est, mask, a)
        if s.any():
            out[a] = float(np.sqrt(np.mean((est[s, a] - truth[s, a]) ** 2)))
    return out


def share_removed(est: FloatArray, truth: FloatArray,
                  mask: np.ndarray | None = None) -> FloatArray:
    """Share of the bias removed per axis, percent:
    100 (1 - RMS(b_est - b) / RMS(b)) over the steps in mask with an estimate.
    Not floored: negative when correcting would make things worse. NaN where
    there is no step or the bias is zero throughout. (3,)."""
    est = np.asarray(est, dtype=float).reshape(-1, 3)
    truth = np.asarray(truth, dtype=float).reshape(-1, 3)
    out = np.full(3, np.nan)
    for a in range(3):
        s = _sel(est, mask, a)
        if s.any():
            rb = float(np.sqrt(np.mean(truth[s, a] ** 2)))
            if rb > 0:
                re = float(np.sqrt(np.mean((est[s, a] - truth[s, a]) ** 2)))
                out[a] = 100.0 * (1.0 - re / rb)
    return out


def bound_ratio(est: FloatArray, truth: FloatArray, var_bound: FloatArray,
                mask: np.ndarray | None = None) -> FloatArray:
    """RMSE over the RMS of a bound: RMSE / sqrt(mean(var_bound)), per axis,
    over the steps in mask with an estimate and a finite bound. (3,)."""
    est = np.asarray(est, dtype=float).reshape(-1, 3)
    truth = np.asarray(truth, dtype=float).reshape(-1, 3)
    var_bound = np.asarray(var_bound, dtype=float).reshape(-1, 3)
    out = np.full(3, np.nan)
    for a in range(3):
        s = _sel(est, mask, a) & np.isfinite(var_bound[:, a])
        if s.any():
            re = float(np.sqrt(np.mean((est[s, a] - truth[s, a]) ** 2)))
            rb = float(np.sqrt(np.mean(var_bound[s, a])))
            out[a] = re / rb if rb > 0 else math.inf
    return out


def bound_rms(var_bound: FloatArray, mask: np.ndarray | None = None) -> FloatArray:
    """sqrt(mean(var_bound)) per axis over mask (finite entries). (3,)."""
    var_bound = np.asarray(var_bound, dtype=float).reshape(-1, 3)
    m = _mask(var_bound.shape[0], mask)
    out = np.full(3, np.nan)
    for a in range(3):
        s = m & np.isfinite(var_bound[:, a])
        if s.any():
            out[a] = float(np.sqrt(np.mean(var_bound[s, a])))
    return out


def convergence_band(truth: FloatArray, var_window: FloatArray, k_sigma: float = 3.0,
                     fraction: float = 0.10) -> FloatArray:
    """The band an error must stay in: per step and axis, the larger of
    k_sigma times the window bound's standard deviation and `fraction` of the
    true bias's magnitude. (n, 3)."""
    sd = np.sqrt(np.asarray(var_window, dtype=float))
    out: FloatArray = np.maximum(k_sigma * sd, fraction * np.abs(np.asarray(truth, dtype=float)))
    return out


def convergence_time(t_s: np.ndarray, inside: np.ndarray, start_s: float,
                     end_s: float) -> float:
    """Seconds from start_s to the first grid time after which `inside` (bool
    per grid time, e.g. all axes within their band) holds at every grid time
    up to end_s (exclusive). NaN if it does not hold at the segment's last grid
    time (never converged in the segment), or the segment has no grid time."""
    t_s = np.asarray(t_s, dtype=float)
    inside = np.asarray(inside, dtype=bool)
    seg = (t_s >= start_s) & (t_s < end_s)
    idx = np.flatnonzero(seg)
    if idx.size == 0:
        return math.nan
    ok = inside[idx]
    if not ok[-1]:
        return math.nan
    bad = np.flatnonzero(~ok)
    first = 0 if bad.size == 0 else int(bad[-1]) + 1
    return float(t_s[idx[first]] - start_s)


def change_times_s(scenario: dict[str, Any], radar: int) -> list[float]:
    """Scenario times (s) at which the relative bias of `radar` jumps: every
    `step` term of that radar or of the main radar (scenario.json's `bias`)."""
    main = int(scenario["main_radar"])
    out: set[float] = set()
    for r in scenario["radars"]:
        if r["id"] not in (radar, main):
            continue
        for terms in r.get("bias", {}).values():
            for t in terms:
                if t.get("law") == "step" and float(t.get("size", 0.0)) != 0.0:
                    out.add(float(t["time_s"]))
    dur = float(scenario["duration_s"])
    return sorted(x for x in out if 0.0 < x < dur)


def random_walk_intensity(scenario: dict[str, Any], radar: int) -> FloatArray:
    """Per-axis random-walk intensity of the relative bias of `radar`
    (m^2/s, rad^2/s, rad^2/s): the sum of the two radars' sigma_per_sqrt_s^2
    (independent walks), converted from the TOML units of scenario.json."""
    main = int(scenario["main_radar"])
    q = np.zeros(3)
    for r in scenario["radars"]:
        if r["id"] not in (radar, main):
            continue
        for a, axis in enumerate(AXES):
            for t in r.get("bias", {}).get(axis, []):
                if t.get("law") == "random_walk":
                    s = float(t["sigma_per_sqrt_s"])
                    if a > 0:
                        s = math.radians(s)
                    q[a] += s * s
    return q
