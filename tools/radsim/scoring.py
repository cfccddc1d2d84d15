"""Scoring: every metric of an estimate series against the truth
(docs/metrics.md), with the Cramer-Rao bounds of the run's pairs, and the
aggregation of scores over seeds.

Each estimator's estimate is a step function of time (each value holds until
the next one) evaluated on the truth grid (truth.csv times), per registered
radar.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from . import crb, metrics
from .inprocess import pair_samples
from .protocol import KINDS
from .runs import EvaluationError, Params, RunData, Samples, Series, sample_noise

if TYPE_CHECKING:
    from .montecarlo import SeedResult
    from .published import Published

__all__ = ["DEFAULT_K_SIGMA", "DEFAULT_FRACTION", "OWN_WINDOW", "capacity", "warmup_samples",
           "pair_positions", "bounds_for_radar", "score_series", "score_run", "score_published",
           "aggregate", "PER_AXIS", "ErrorCurves", "MeanErrorCurves", "mean_error_curves"]

DEFAULT_K_SIGMA = 5.0
DEFAULT_FRACTION = 0.10
# Estimators whose configured window is the window of "the first window is
# full" (a kind added to the DBC that keeps a sliding window of its own goes
# here too); the others (MSR: all samples in the paper, ours capped only by the
# build's buffer; RLS, KF: unbounded memory) use the reference (IGMSR) window.
OWN_WINDOW = ("igmsr", "igmsr-t", "ls")


@lru_cache(maxsize=256)
def _capacity(kind: str, items: tuple[tuple[str, float], ...],
              noise: tuple[float, float, float]) -> int | None:
    """The number of samples an estimator holds at most (its window), probed
    from the library: push constant samples until `window` stops growing.
    None for an unbounded memory (RLS, KF)."""
    from . import core

    lib = core.load()
    limit = int(lib.lib.rr_abi_limit(b"RR_MSR_MAX_WINDOW")) + 2
    est = core.Estimator(kind, noise, **dict(items))
    prev = 0
    for i in range(limit):
        est.push((0.0, 0.0, 0.0), i)
        v = est.get()
        assert v is not None
        if v.window == prev:
            return prev
        prev = v.window
    return None


def capacity(kind: str, params: Params, noise: Sequence[float]) -> int | None:
    return _capacity(kind, tuple(sorted(params.get(kind, {}).items())),
                     (float(noise[0]), float(noise[1]), float(noise[2])))


def warmup_samples(kind: str, params: Params, noise: Sequence[float]) -> int:
    """Samples after which an estimator's "first window is full" (docs/metrics.md):
    its own window for IGMSR, IGMSR-T and LS; the reference window (IGMSR's) for
    MSR, RLS and KF."""
    ref = capacity("igmsr", params, noise)
    assert ref is not None
    if kind in OWN_WINDOW:
        own = capacity(kind, params, noise)
        return own if own is not None else ref
    return ref



# --------------------------------------------------------------------------
# Bounds
# --------------------------------------------------------------------------


def pair_positions(run: RunData, samples: Samples) -> tuple[np.ndarray, np.ndarray]:
    """True target position at each sample time (linear interpolation of the
    truth grid), and a mask of the samples whose target is known."""
    pos = np.full((samples.t_us.size, 3), np.nan)
    ok = samples.target >= 0
    for tg in np.unique(samples.target[ok]):
        sel = samples.target == tg
        tp = run.target_pos[int(tg)]
        for c in range(3):
            pos[sel, c] = np.interp(samples.t_us[sel].astype(float), run.t_us.astype(float),
                                    tp[:, c])
    return pos, ok & np.all(np.isfinite(pos), axis=1)


def bounds_for_radar(run: RunData, rid: int, samples: Samples, window: int) -> crb.Bounds:
    """Window (newest `window` pairs) and full-history bounds of radar rid on
    the truth grid, at the true sites and target positions of its pairs."""
    pos, ok = pair_positions(run, samples)
    s_j = np.asarray(run.radar(rid)["site_true_m"], dtype=float)
    s_0 = np.asarray(run.radar(run.main)["site_true_m"], dtype=float)
    info = crb.pair_information(s_j, s_0, pos[ok], run.sigma(rid), run.sigma(run.main)) \
        if ok.any() else np.zeros((0, 3, 3))
    t_pairs = (samples.t_us[ok] - run.start_us) * 1e-6
    q = metrics.random_walk_intensity(run.scenario, rid)
    return crb.bounds_for(info, t_pairs, run.t_s(), window, q)


# --------------------------------------------------------------------------
# Scoring
# --------------------------------------------------------------------------


def _first_full_us(series: Series, warmup: int) -> int | None:
    """Time of the first estimate made from at least `warmup` samples (when
    the estimator's first window is full), None if there is none."""
    full_idx = np.flatnonzero(series.count >= warmup)
    return int(series.t_us[full_idx[0]]) if full_idx.size else None


def score_series(run: RunData, rid: int, series: Series, bounds: crb.Bounds, warmup: int,
                 k_sigma: float = DEFAULT_K_SIGMA,
                 fraction: float = DEFAULT_FRACTION,
                 capacity_of: int | None = None,
                 common_from_us: int | None = None) -> dict[str, Any]:
    """Every metric of one estimator's series for radar rid (docs/metrics.md).
    Per-axis values are lists [range, azimuth, elevation] in SI units.
    accuracy_common is scored from common_from_us (the run's common steps;
    NaN when None)."""
    truth = run.relbias[rid]
    est = metrics.hold(series.t_us, series.x, run.t_us)
    t_s = run.t_s()
    thr = np.maximum(run.sigma(rid), run.sigma(run.main))
    t_full_us = _first_full_us(series, warmup)
    m_full = (run.t_us >= t_full_us) if t_full_us is not None else np.zeros(t_s.size, bool)
    m_common = (run.t_us >= common_from_us) if common_from_us is not None else \
        np.zeros(t_s.size, bool)
    m_start = np.isfinite(est[:, 0])
    err = np.abs(est - truth)
    band = metrics.convergence_band(truth, bounds.steady, k_sigma, fraction)
    inside_axes = np.isfinite(err) & (err <= band)
    inside = np.all(inside_axes, axis=1)
    dur = float(run.scenario["duration_s"])
    changes = metrics.change_times_s(run.scenario, rid)
    edges = [0.0] + changes + [dur + 1e-9]
    conv_axes = [metrics.convergence_time(t_s, inside_axes[:, a], 0.0, edges[1])
                 for a in range(3)]
    conv_steps = [metrics.convergence_time(t_s, inside, edges[i], edges[i + 1])
                  for i in range(1, len(edges) - 1)]

    def lst(a: np.ndarray) -> list[float]:
        return [float(v) for v in a]

    return {
        "radar": rid,
        "samples": int(series.count[-1]) if series.count.size else 0,
        "updates": int(series.t_us.size),
        "warmup_samples": int(warmup),
        "capacity": capacity_of,
        "window_full_s": None if t_full_us is None else (t_full_us - run.start_us) * 1e-6,
        "accuracy": lst(metrics.accuracy(est, truth, thr, m_full)),
        "accuracy_start": lst(metrics.accuracy(est, truth, thr, m_start)),
        "accuracy_common": lst(metrics.accuracy(est, truth, thr, m_common)),
        "common_from_s": None if common_from_us is None else
        (common_from_us - run.start_us) * 1e-6,
        "removed": lst(metrics.share_removed(est, truth, m_full)),
        "rmse": lst(metrics.rmse(est, truth, m_full)),
        "ratio_window": lst(metrics.bound_ratio(est, truth, bounds.window, m_full)),
        "ratio_full": lst(metrics.bound_ratio(est, truth, bounds.full, m_full)),
        "crb_window": lst(metrics.bound_rms(bounds.window, m_full & m_start)),
        "crb_full": lst(metrics.bound_rms(bounds.full, m_full & m_start)),
        "crb_window_size": int(bounds.window_size),
        "conv_start": metrics.convergence_time(t_s, inside, 0.0, edges[1]),
        "conv_start_axes": conv_axes,
        "changes_s": changes,
        "conv_steps": conv_steps,
    }



@dataclass
class ErrorCurves:
    """The estimation error of every series on the truth grid, and the window
    bound there: what the error-against-time figures average over seeds."""

    t_s: np.ndarray                                   # truth grid, s from mission start
    error: dict[int, dict[str, np.ndarray]] = field(default_factory=dict)  # (n, 3) est - truth
    crb_var: dict[int, np.ndarray] = field(default_factory=dict)  # (n, 3) window bound
    window: int = 0                                   # pairs in the window bound


def score_run(run: RunData, series: Mapping[int, Mapping[str, Series]],
              samples: Mapping[int, Samples], params: Params,
              k_sigma: float = DEFAULT_K_SIGMA,
              fraction: float = DEFAULT_FRACTION,
              curves: ErrorCurves | None = None) -> dict[int, dict[str, dict[str, Any]]]:
    """Score every (radar, kind) series; the bounds come from `samples` (the
    pairs), with the reference window (IGMSR's). With `curves`, also fill it
    with the error of every series on the truth grid and the window bound."""
    out: dict[int, dict[str, dict[str, Any]]] = {}
    for rid, by_kind in series.items():
        noise = sample_noise(run, rid)
        ref = capacity("igmsr", params, noise)
        assert ref is not None
        b = bounds_for_radar(run, rid, samples[rid], ref)
        if curves is not None:
            curves.crb_var[rid] = np.asarray(b.window, dtype=float)
            curves.window = int(b.window_size)
            curves.error[rid] = {k: metrics.hold(s.t_us, s.x, run.t_us) - run.relbias[rid]
                                 for k, s in by_kind.items()}
        warm = {k: warmup_samples(k, params, noise) for k in by_kind}
        # the common steps (docs/metrics.md): from the last first-full window
        fulls = [_first_full_us(s, warm[k]) for k, s in by_kind.items()]
        common = None if not fulls or any(f is None for f in fulls) else \
            max(f for f in fulls if f is not None)
        out[rid] = {k: score_series(run, rid, s, b, warm[k], k_sigma, fraction,
                                    capacity(k, params, noise), common)
                    for k, s in by_kind.items()}
    return out


def score_published(run: RunData, pub: Mapping[tuple[int, str], Published], params: Params,
                    statuses: Sequence[int] | None = None,
                    k_sigma: float = DEFAULT_K_SIGMA, fraction: float = DEFAULT_FRACTION
                    ) -> tuple[dict[int, dict[str, dict[str, Any]]], dict[int, dict[str, Series]]]:
    """Score published estimates against the run's truth. The bounds need the
    pairs: they come from the in-process pairing of the run's plots (same
    engine, params['pairing'] and params['igmsr'])."""
    samples = pair_samples(run, params)
    series: dict[int, dict[str, Series]] = {}
    for (rid, kind), p in sorted(pub.items(), key=lambda kv: (kv[0][0], KINDS.index(kv[0][1]))):
        if rid not in run.relbias:
            raise EvaluationError(f"estimates for radar {rid}, which is not a registered radar "
                                  f"of {run.scenario['name']} (registered: {run.registered})")
        s = p.series(statuses)
        if s.t_us.size:
            series.setdefault(rid, {})[kind] = s
    if not series:
        raise EvaluationError("no estimates to score")
    return score_run(run, series, samples, params, k_sigma, fraction), series



# --------------------------------------------------------------------------
# Aggregation over seeds
# --------------------------------------------------------------------------

PER_AXIS = ("accuracy", "accuracy_start", "accuracy_common", "removed", "rmse", "ratio_window",
            "ratio_full", "crb_window", "crb_full", "conv_start_axes")


def aggregate(results: Sequence[SeedResult]) -> dict[int, dict[str, dict[str, Any]]]:
    """Mean, standard deviation (ddof 1; NaN for one seed) and number of finite
    values over seeds of every metric, per radar and estimator."""
    out: dict[int, dict[str, dict[str, Any]]] = {}
    if not results:
        return out
    radars = sorted(results[0].scores)
    for rid in radars:
        out[rid] = {}
        for kind in results[0].scores[rid]:
            rows = [r.scores[rid][kind] for r in results]
            agg: dict[str, Any] = {"seeds": len(rows)}
            for key in PER_AXIS:
                a = np.array([row[key] for row in rows], dtype=float)
                agg[key] = _stats(a)
            agg["conv_start"] = _stats(np.array([[row["conv_start"]] for row in rows]))
            n_steps = len(rows[0]["conv_steps"])
            agg["conv_steps"] = [_stats(np.array([[row["conv_steps"][i]] for row in rows]))
                                 for i in range(n_steps)]
            agg["changes_s"] = rows[0]["changes_s"]
            agg["warmup_samples"] = rows[0]["warmup_samples"]
            agg["capacity"] = rows[0].get("capacity")
            agg["crb_window_size"] = rows[0]["crb_window_size"]
            agg["common_from_s"] = _stats(np.array([[row["common_from_s"]
                                                     if row["common_from_s"] is not None
                                                     else math.nan] for row in rows]))
            agg["samples"] = _stats(np.array([[row["samples"]] for row in rows], dtype=float))
            agg["samples_min"] = int(min(row["samples"] for row in rows))
            out[rid][kind] = agg
    return out


def _stats(a: np.ndarray) -> dict[str, list[float]]:
    """Columns of a (n_seeds, k) array: mean, std, finite count (NaN ignored)."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    mean: list[float] = []
    std: list[float] = []
    n: list[float] = []
    for c in range(a.shape[1]):
        v = a[:, c][np.isfinite(a[:, c])]
        n.append(float(v.size))
        mean.append(float(v.mean()) if v.size else math.nan)
        std.append(float(v.std(ddof=1)) if v.size > 1 else math.nan)
    return {"mean": mean, "std": std, "n": n}



@dataclass
class MeanErrorCurves:
    """ErrorCurves averaged over seeds: per radar and kind the mean and the RMS
    over seeds of the error (NaN where no seed has an estimate yet), and the
    window bound's standard deviation (root of the mean variance)."""

    t_s: np.ndarray
    mean: dict[int, dict[str, np.ndarray]]
    rms: dict[int, dict[str, np.ndarray]]
    crb_sigma: dict[int, np.ndarray]
    seeds: int
    window: int


def mean_error_curves(curves: Sequence[ErrorCurves]) -> MeanErrorCurves:
    """Average the error curves of several seeds of one scenario (one grid)."""
    if not curves:
        raise EvaluationError("no error curves to average")
    t = curves[0].t_s
    n = min(c.t_s.size for c in curves)  # equal for one scenario; min guards a shorter run
    mean: dict[int, dict[str, np.ndarray]] = {}
    rms: dict[int, dict[str, np.ndarray]] = {}
    sig: dict[int, np.ndarray] = {}
    for rid in curves[0].error:
        var = np.stack([c.crb_var[rid][:n] for c in curves])
        vfin = np.isfinite(var)
        vcnt = vfin.sum(axis=0)
        vsum = np.where(vfin, var, 0.0).sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            sig[rid] = np.where(vcnt > 0, np.sqrt(vsum / np.maximum(vcnt, 1)), np.nan)
        mean[rid], rms[rid] = {}, {}
        for kind in curves[0].error[rid]:
            e = np.stack([c.error[rid][kind][:n] for c in curves if kind in c.error.get(rid, {})])
            fin = np.isfinite(e)
            cnt = fin.sum(axis=0)
            s1 = np.where(fin, e, 0.0).sum(axis=0)
            s2 = np.where(fin, e * e, 0.0).sum(axis=0)
            with np.errstate(invalid="ignore", divide="ignore"):
                mean[rid][kind] = np.where(cnt > 0, s1 / np.maximum(cnt, 1), np.nan)
                rms[rid][kind] = np.where(cnt > 0, np.sqrt(s2 / np.maximum(cnt, 1)), np.nan)
    return MeanErrorCurves(t[:n], mean, rms, sig, len(curves), curves[0].window)
