"""Truth models: bias laws (per radar, per axis) and target motion.

All functions are vectorised over the scenario time tau (seconds since the
scenario's mission start, float64 array).
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import FloatArray, wrap_2pi
from .scenario import AXES, BiasTerm, Scenario, Target, rng_for


class BiasModel:
    """The true bias of every radar as a function of scenario time.

    Random-walk terms are sampled on the truth grid tau_k = k * truth_period_s
    (k = 0 .. ceil(duration / period) + 1, starting at 0) and are piecewise
    linear between samples, so interpolating truth.csv reproduces them exactly.
    """

    def __init__(self, sc: Scenario) -> None:
        self.sc = sc
        self.grid = truth_grid(sc, extra=1)
        self._rw: dict[tuple[int, int, int], FloatArray] = {}
        dt = sc.truth_period_s
        for radar in sc.radars:
            for ai, axis in enumerate(AXES):
                for ti, term in enumerate(radar.bias[axis]):
                    if term.law != "random_walk":
                        continue
                    g = rng_for(sc.seed, "bias-random-walk", radar.id, ai, ti)
                    steps = g.standard_normal(self.grid.size - 1) * term.sigma * math.sqrt(dt)
                    self._rw[(radar.id, ai, ti)] = np.concatenate([[0.0], np.cumsum(steps)])

    def _term(self, rid: int, ai: int, ti: int, term: BiasTerm, tau: FloatArray) -> FloatArray:
        if term.law == "constant":
            return np.full_like(tau, term.value)
        if term.law == "linear":
            return term.rate * tau
        if term.law == "sinusoid":
            return term.amplitude * np.sin(2.0 * np.pi * tau / term.period_s + term.phase_rad)
        if term.law == "step":
            return np.where(tau >= term.time_s, term.size, 0.0)
        if term.law == "random_walk":
            return np.interp(tau, self.grid, self._rw[(rid, ai, ti)])
        raise ValueError(term.law)

    def bias(self, rid: int, tau: FloatArray) -> FloatArray:
        """True bias (range m, azimuth rad, elevation rad) of radar rid, shape (N, 3)."""
        tau = np.asarray(tau, dtype=np.float64)
        out = np.zeros((tau.size, 3))
        radar = self.sc.radar(rid)
        for ai, axis in enumerate(AXES):
            for ti, term in enumerate(radar.bias[axis]):
                out[:, ai] += self._term(rid, ai, ti, term, tau)
        return out

    def relative_bias(self, rid: int, tau: FloatArray) -> FloatArray:
        """bias_rid - bias_main (the quantity the estimator must find), shape (N, 3)."""
        return self.bias(rid, tau) - self.bias(self.sc.main_radar, tau)


def truth_grid(sc: Scenario, extra: int = 0) -> FloatArray:
    """Truth times tau_k = k * truth_period_s covering [0, duration] (+ extra samples)."""
    n = int(math.ceil(sc.duration_s / sc.truth_period_s - 1e-9)) + 1 + extra
    return np.arange(n, dtype=np.float64) * sc.truth_period_s


def _waypoint_path(tg: Target) -> tuple[FloatArray, FloatArray]:
    pts = np.asarray(tg.waypoints_m, dtype=np.float64)
    if tg.loop:
        pts = np.vstack([pts, pts[:1]])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    return pts, np.concatenate([[0.0], np.cumsum(seg)])


def target_end_s(tg: Target) -> float:
    """Scenario time at which the target stops existing (disappear_s, or the end
    of its last waypoint leg)."""
    end = tg.disappear_s
    if tg.motion == "waypoints" and not tg.loop:
        _, cum = _waypoint_path(tg)
        end = min(end, tg.appear_s + cum[-1] / tg.speed_mps)
    return end


def target_exists(tg: Target, tau: FloatArray) -> np.ndarray:
    """True where the target exists (appear_s <= tau < end)."""
    tau = np.asarray(tau, dtype=np.float64)
    return (tau >= tg.appear_s) & (tau < target_end_s(tg))


def target_position(tg: Target, tau: FloatArray) -> FloatArray:
    """ENU position (m) of the target, shape (N, 3). Motion time starts at
    appear_s: the start point (start_m, the circle's start bearing, the first
    waypoint) is where the target is when it appears."""
    tau = np.asarray(tau, dtype=np.float64)
    mt = tau - tg.appear_s
    if tg.motion in ("line", "weave"):
        h = tg.heading_rad
        along = tg.speed_mps * mt
        cross = np.zeros_like(mt)
        if tg.motion == "weave":
            a, w, ph = tg.weave_amplitude_m, 2.0 * np.pi / tg.weave_period_s, tg.weave_phase_rad
            cross = a * (np.sin(w * mt + ph) - math.sin(ph))
        # along-track unit (sin h, cos h), cross-track (to the right) (cos h, -sin h)
        x = tg.start_m[0] + along * math.sin(h) + cross * math.cos(h)
        y = tg.start_m[1] + along * math.cos(h) - cross * math.sin(h)
        z = tg.start_m[2] + tg.climb_mps * mt
        return np.stack([x, y, z], axis=-1)
    if tg.motion == "circle":
        sgn = 1.0 if tg.clockwise else -1.0
        b = tg.start_bearing_rad + sgn * (tg.speed_mps / tg.radius_m) * mt
        c = tg.center_m
        return np.stack([c[0] + tg.radius_m * np.sin(b), c[1] + tg.radius_m * np.cos(b),
                         np.full_like(mt, c[2])], axis=-1)
    pts, cum = _waypoint_path(tg)
    s = tg.speed_mps * np.maximum(mt, 0.0)
    s = np.mod(s, cum[-1]) if tg.loop else np.minimum(s, cum[-1])
    return np.stack([np.interp(s, cum, pts[:, k]) for k in range(3)], axis=-1)


def target_azimuth_from(tg: Target, site: tuple[float, float, float], tau: FloatArray
                        ) -> FloatArray:
    """True azimuth (rad, [0, 2pi)) of the target seen from site."""
    p = target_position(tg, tau)
    return wrap_2pi(np.arctan2(p[:, 0] - site[0], p[:, 1] - site[1]))
