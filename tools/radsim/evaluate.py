"""The evaluator: feed a scenario through the registration pipeline and score
every estimator against the truth (metric definitions: docs/metrics.md).

Two ways in, one scoring:

- in-process (`evaluate_seeds`): simulate the scenario for each seed,
  push every plot (bus order) through one libradreg pairing engine (primary
  estimator IGMSR), and feed the identical (time, sample) sequence of each
  registered radar to one standalone estimator of every kind, as regd does
  with its comparison estimators. Monte Carlo over seeds runs in worker
  processes (`jobs`).
- from regd's output (`score_log`, `score_json`): the estimates regd published
  as Bias_R<n> frames in a candump log (decoded with cantools and the DBC) or
  its JSON lines, scored against the truth of the simulated run they came from.

Each estimator's estimate is a step function of time (each value holds until
the next one) evaluated on the truth grid (truth.csv times), per registered
radar.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from . import crb, metrics

KINDS = ("igmsr", "msr", "ls", "rls", "kf", "igmsr-t", "cvkf", "igmsr-a")
LABELS = {"igmsr": "IGMSR", "msr": "MSR", "ls": "LS", "rls": "RLS", "kf": "KF",
          "igmsr-t": "IGMSR-T", "cvkf": "CVKF", "igmsr-a": "IGMSR-A"}
# Estimators whose configured window is the window of "the first window is
# full"; the others (MSR: all samples in the paper, ours capped only by the
# build's buffer; RLS, KF: unbounded memory) use the reference (IGMSR) window.
OWN_WINDOW = ("igmsr", "igmsr-t", "ls")
PAIRING = "pairing"
DEFAULT_K_SIGMA = 5.0
DEFAULT_FRACTION = 0.10


class EvaluationError(RuntimeError):
    """Inputs that cannot be scored (missing files, no estimates, bad log)."""


# --------------------------------------------------------------------------
# Runs: a scenario's plots and truth, from a directory or from memory
# --------------------------------------------------------------------------


@dataclass
class RunData:
    """One simulated run: scenario.json, the plot columns, the truth grid."""

    scenario: dict[str, Any]
    plots: dict[str, np.ndarray]     # plots.csv columns, bus order
    t_us: np.ndarray                 # truth grid, mission clock, within the run
    relbias: dict[int, np.ndarray]   # radar -> (n, 3) true relative bias (m, rad, rad)
    target_pos: dict[int, np.ndarray]  # target index -> (n, 3) ENU m
    target_exists: dict[int, np.ndarray]

    @property
    def main(self) -> int:
        return int(self.scenario["main_radar"])

    @property
    def registered(self) -> list[int]:
        return [int(r["id"]) for r in self.scenario["radars"] if int(r["id"]) != self.main]

    @property
    def start_us(self) -> int:
        return int(self.scenario["mission_start_us"])

    def radar(self, rid: int) -> dict[str, Any]:
        for r in self.scenario["radars"]:
            if int(r["id"]) == rid:
                return dict(r)
        raise KeyError(rid)

    def sigma(self, rid: int) -> np.ndarray:
        n = self.radar(rid)["noise"]
        return np.array([n["range_m"], n["azimuth_rad"], n["elevation_rad"]], dtype=float)

    def t_s(self) -> np.ndarray:
        return (self.t_us - self.start_us) * 1e-6


def _truth_from(header: Sequence[str], table: np.ndarray, scenario: dict[str, Any],
                plots: dict[str, np.ndarray]) -> RunData:
    col = {h: i for i, h in enumerate(header)}
    t_us = np.rint(table[:, col["time_us"]]).astype(np.int64)
    keep = t_us <= int(scenario["mission_end_us"])
    t_us = t_us[keep]
    table = table[keep]
    rel: dict[int, np.ndarray] = {}
    for r in scenario["radars"]:
        rid = int(r["id"])
        if rid == int(scenario["main_radar"]):
            continue
        rel[rid] = np.stack([table[:, col[f"relbias_r{rid}_{a}"]]
                             for a in ("range_m", "azimuth_rad", "elevation_rad")], axis=1)
    pos: dict[int, np.ndarray] = {}
    ex: dict[int, np.ndarray] = {}
    for tg in scenario["targets"]:
        i = int(tg["index"])
        pos[i] = np.stack([table[:, col[f"target{i}_{c}_m"]] for c in "xyz"], axis=1)
        ex[i] = table[:, col[f"target{i}_exists"]] > 0
    return RunData(scenario, plots, t_us, rel, pos, ex)


PLOT_INT_COLUMNS = ("time_us", "radar", "track", "quality", "target", "outlier", "counter",
                    "bus_time_us")


def load_run(directory: str | Path) -> RunData:
    """A run written by `radsim simulate --out DIR`."""
    d = Path(directory)
    try:
        sj = json.loads((d / "scenario.json").read_text())
    except OSError as e:
        raise EvaluationError(f"{d}: no scenario.json ({e.strerror})") from None
    files = sj.get("files", {})
    truth_path = d / files.get("truth_csv", "truth.csv")
    plots_path = d / files.get("plots_csv", "plots.csv")
    with open(truth_path, encoding="ascii") as fh:
        header = fh.readline().strip().split(",")
    table = np.loadtxt(truth_path, delimiter=",", skiprows=1, ndmin=2)
    with open(plots_path, encoding="ascii") as fh:
        pheader = fh.readline().strip().split(",")
    ptab = np.loadtxt(plots_path, delimiter=",", skiprows=1, ndmin=2)
    plots: dict[str, np.ndarray] = {}
    for i, h in enumerate(pheader):
        v = ptab[:, i] if ptab.size else np.zeros(0)
        plots[h] = np.rint(v).astype(np.int64) if h in PLOT_INT_COLUMNS else v.astype(float)
    return _truth_from(header, table, sj, plots)


def run_from_sim(res: Any, dbc: Path) -> RunData:
    """The same RunData from an in-memory radsim.sim.SimResult."""
    from .sim import PLOTS_COLUMNS, resolved_scenario

    files = {"plots_log": "plots.log", "plots_csv": "plots.csv", "truth_csv": "truth.csv",
             "scenario_json": "scenario.json"}
    sj = resolved_scenario(res, dbc, files)
    plots: dict[str, np.ndarray] = {}
    for c in PLOTS_COLUMNS:
        dt = np.int64 if c in PLOT_INT_COLUMNS else float
        plots[c] = np.array([p[c] for p in res.plots], dtype=dt)
    return _truth_from(res.truth_header, np.asarray(res.truth), sj, plots)


# --------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------

Params = dict[str, dict[str, float]]


def parse_params(items: Iterable[str]) -> Params:
    """`kind.key=value` (kind: an estimator or `pairing`) into {kind: {key: value}}."""
    out: Params = {}
    for it in items:
        if "=" not in it or "." not in it.split("=", 1)[0]:
            raise ValueError(f"bad --param {it!r}: want kind.key=value, e.g. igmsr.window=64")
        lhs, val = it.split("=", 1)
        kind, key = lhs.split(".", 1)
        kind = kind.strip().lower()
        if kind not in KINDS and kind != PAIRING:
            raise ValueError(f"bad --param {it!r}: {kind!r} is not one of "
                             f"{', '.join(KINDS + (PAIRING,))}")
        try:
            v = float(val)
        except ValueError:
            raise ValueError(f"bad --param {it!r}: {val!r} is not a number") from None
        out.setdefault(kind, {})[key.strip()] = v
    return out


def sample_noise(run: RunData, rid: int) -> tuple[float, float, float]:
    """The 1-sigma noise of one bias sample of radar rid: sqrt(sigma_j^2 +
    sigma_main^2) per axis (what the pairing engine configures, rr_sample_noise)."""
    s = np.hypot(run.sigma(rid), run.sigma(run.main))
    return (float(s[0]), float(s[1]), float(s[2]))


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
# Samples and estimate series
# --------------------------------------------------------------------------


@dataclass
class Samples:
    """The bias samples of one registered radar, in the order they were pushed."""

    t_us: np.ndarray       # int64 sample times (the radar j plot's time)
    x: np.ndarray          # (n, 3) samples (m, rad, rad)
    target: np.ndarray     # truth: target index of the radar j plot (-1 unknown)
    primary_final: tuple[float, float, float] | None = None  # the engine's own estimate


@dataclass
class Series:
    """An estimate series: value after each update, with its sample count."""

    t_us: np.ndarray
    x: np.ndarray          # (n, 3)
    count: np.ndarray      # samples accepted when the estimate was made


def pair_samples(run: RunData, params: Params) -> dict[int, Samples]:
    """Every plot of the run, in bus order, through one pairing engine
    (primary IGMSR with params['igmsr'], engine keys params['pairing']);
    returns each registered radar's SAMPLE events."""
    from . import core

    radars = {int(r["id"]): core.RadarSetup(tuple(r["site_estimator_m"]),
                                            tuple(run.sigma(int(r["id"]))))
              for r in run.scenario["radars"]}
    eng = core.PairingEngine(radars, run.main, "igmsr", engine=params.get(PAIRING, {}),
                             estimator=params.get("igmsr", {}))
    p = run.plots
    target_of: dict[tuple[int, int], int] = {}
    for rid, t, tg in zip(p["radar"], p["time_us"], p["target"]):
        target_of[(int(rid), int(t))] = int(tg)
    acc: dict[int, list[tuple[int, tuple[float, float, float]]]] = {j: [] for j in run.registered}

    def take(evs: list[Any]) -> None:
        for e in evs:
            if e.kind == core.PAIR_SAMPLE and e.radar in acc:
                acc[e.radar].append((e.t_us, e.sample))

    for rid, trk, t, r, az, el, q in zip(p["radar"], p["track"], p["time_us"], p["range_m"],
                                         p["azimuth_rad"], p["elevation_rad"], p["quality"]):
        _st, evs = eng.push(int(rid), int(trk), int(t), (float(r), float(az), float(el)), int(q))
        take(evs)
    take(eng.flush())
    out: dict[int, Samples] = {}
    for j, lst in acc.items():
        t_arr = np.array([t for t, _ in lst], dtype=np.int64)
        x_arr = np.array([s for _, s in lst], dtype=float).reshape(-1, 3)
        tg = np.array([target_of.get((j, int(t)), -1) for t in t_arr], dtype=np.int64)
        fin = eng.estimate(j)
        out[j] = Samples(t_arr, x_arr, tg, None if fin is None else fin.value)
    return out


def run_series(samples: Samples, kinds: Sequence[str], params: Params,
               noise: Sequence[float]) -> dict[str, Series]:
    """Feed the identical sample sequence to one estimator of each kind; the
    estimate after each accepted sample."""
    from . import core

    out: dict[str, Series] = {}
    for kind in kinds:
        est = core.Estimator(kind, noise, **params.get(kind, {}))
        ts: list[int] = []
        xs: list[tuple[float, float, float]] = []
        cs: list[int] = []
        for t, s in zip(samples.t_us, samples.x):
            if est.push((float(s[0]), float(s[1]), float(s[2])), int(t)) == core.RR_OK:
                v = est.get()
                assert v is not None
                ts.append(int(t))
                xs.append(v.value)
                cs.append(v.count)
        out[kind] = Series(np.array(ts, dtype=np.int64), np.array(xs, dtype=float).reshape(-1, 3),
                           np.array(cs, dtype=np.int64))
    return out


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


def score_series(run: RunData, rid: int, series: Series, bounds: crb.Bounds, warmup: int,
                 k_sigma: float = DEFAULT_K_SIGMA,
                 fraction: float = DEFAULT_FRACTION,
                 capacity_of: int | None = None) -> dict[str, Any]:
    """Every metric of one estimator's series for radar rid (docs/metrics.md).
    Per-axis values are lists [range, azimuth, elevation] in SI units."""
    truth = run.relbias[rid]
    est = metrics.hold(series.t_us, series.x, run.t_us)
    t_s = run.t_s()
    thr = np.maximum(run.sigma(rid), run.sigma(run.main))
    full_idx = np.flatnonzero(series.count >= warmup)
    t_full_us = int(series.t_us[full_idx[0]]) if full_idx.size else None
    m_full = (run.t_us >= t_full_us) if t_full_us is not None else np.zeros(t_s.size, bool)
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
class EvalSpec:
    """What to evaluate in-process."""

    scenario: Path
    kinds: tuple[str, ...] = KINDS
    params: Params = field(default_factory=dict)
    duration_s: float | None = None
    dbc: str | None = None
    keep_series: bool = False    # return the series (for figures) too
    k_sigma: float = DEFAULT_K_SIGMA
    fraction: float = DEFAULT_FRACTION


@dataclass
class SeedResult:
    seed: int
    scenario: str
    scores: dict[int, dict[str, dict[str, Any]]]   # radar -> kind -> metrics
    timing_s: dict[str, float]
    counts: dict[str, Any]
    series: dict[int, dict[str, Series]] | None = None
    truth_t_s: np.ndarray | None = None
    truth_rel: dict[int, np.ndarray] | None = None
    samples: dict[int, Samples] | None = None


def score_run(run: RunData, series: Mapping[int, Mapping[str, Series]],
              samples: Mapping[int, Samples], params: Params,
              k_sigma: float = DEFAULT_K_SIGMA,
              fraction: float = DEFAULT_FRACTION) -> dict[int, dict[str, dict[str, Any]]]:
    """Score every (radar, kind) series; the bounds come from `samples` (the
    pairs), with the reference window (IGMSR's)."""
    out: dict[int, dict[str, dict[str, Any]]] = {}
    for rid, by_kind in series.items():
        noise = sample_noise(run, rid)
        ref = capacity("igmsr", params, noise)
        assert ref is not None
        b = bounds_for_radar(run, rid, samples[rid], ref)
        out[rid] = {k: score_series(run, rid, s, b, warmup_samples(k, params, noise),
                                    k_sigma, fraction, capacity(k, params, noise))
                    for k, s in by_kind.items()}
    return out


def evaluate_run(run: RunData, kinds: Sequence[str], params: Params,
                 k_sigma: float = DEFAULT_K_SIGMA, fraction: float = DEFAULT_FRACTION
                 ) -> tuple[dict[int, dict[str, dict[str, Any]]], dict[int, dict[str, Series]],
                            dict[int, Samples], dict[str, float]]:
    """Pair, estimate and score one run in-process."""
    tm: dict[str, float] = {}
    t0 = time.perf_counter()
    samples = pair_samples(run, params)
    t1 = time.perf_counter()
    series = {rid: run_series(s, kinds, params, sample_noise(run, rid))
              for rid, s in samples.items()}
    t2 = time.perf_counter()
    scores = score_run(run, series, samples, params, k_sigma, fraction)
    t3 = time.perf_counter()
    tm.update(pairing=t1 - t0, estimators=t2 - t1, scoring=t3 - t2)
    return scores, series, samples, tm


def evaluate_seed(spec: EvalSpec, seed: int) -> SeedResult:
    """Simulate one seed in memory and evaluate it."""
    from .codec import dbc_path
    from .scenario import load_scenario, with_overrides
    from .sim import simulate

    t0 = time.perf_counter()
    sc = with_overrides(load_scenario(spec.scenario), seed=seed, duration_s=spec.duration_s)
    path = dbc_path(spec.dbc)
    res = simulate(sc, codec=_codec(str(path)))
    run = run_from_sim(res, path)
    t1 = time.perf_counter()
    scores, series, samples, tm = evaluate_run(run, spec.kinds, spec.params, spec.k_sigma,
                                               spec.fraction)
    tm["simulate"] = t1 - t0
    tm["total"] = time.perf_counter() - t0
    counts = {"plots": int(res.counts["plots"]),
              "samples": {str(k): int(v.t_us.size) for k, v in samples.items()}}
    r = SeedResult(seed, sc.name, scores, tm, counts)
    if spec.keep_series:
        r.series, r.truth_t_s, r.truth_rel, r.samples = series, run.t_s(), run.relbias, samples
    return r


@lru_cache(maxsize=4)
def _codec(path: str) -> Any:
    from .codec import PlotCodec, load_dbc

    return PlotCodec(load_dbc(path))


def _job(args: tuple[EvalSpec, int]) -> SeedResult:
    """evaluate_seed in a worker. Errors come back as EvaluationError with the
    seed in the message (radsim.core.RadregError cannot be pickled back to the
    parent: its constructor takes two arguments)."""
    try:
        return evaluate_seed(*args)
    except EvaluationError:
        raise
    except Exception as e:
        from .core import RadregError

        if isinstance(e, (RadregError, ValueError, OSError)):
            raise EvaluationError(f"seed {args[1]}: {e}") from None
        raise


def evaluate_seeds(spec: EvalSpec, seeds: Sequence[int], jobs: int = 1,
                   series_seed: int | None = None) -> list[SeedResult]:
    """evaluate_seed for every seed, in `jobs` worker processes (fork). The
    series are kept only for series_seed (figures)."""
    from dataclasses import replace

    work = [(replace(spec, keep_series=(s == series_seed)), int(s)) for s in seeds]
    if jobs <= 1 or len(work) <= 1:
        return [_job(w) for w in work]
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(min(jobs, len(work))) as pool:
        return list(pool.imap(_job, work, chunksize=1))


# --------------------------------------------------------------------------
# Aggregation over seeds
# --------------------------------------------------------------------------

PER_AXIS = ("accuracy", "accuracy_start", "removed", "rmse", "ratio_window", "ratio_full",
            "crb_window", "crb_full", "conv_start_axes")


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


# --------------------------------------------------------------------------
# regd's output: a candump log of Bias_R<n> frames, or JSON lines
# --------------------------------------------------------------------------

ESTIMATOR_IDS = {0: "igmsr", 1: "msr", 2: "ls", 3: "rls", 4: "kf", 5: "igmsr-t", 6: "cvkf",
                 7: "igmsr-a"}
STATUS_NAMES = {0: "converging", 1: "valid", 2: "stale", 3: "reset"}
STATUS_RESET = 3


def kind_name(v: Any) -> str:
    """An estimator given as its bus id, its DBC choice name (IGMSR_T) or its
    library name (igmsr-t)."""
    if isinstance(v, (int, np.integer)) or (isinstance(v, str) and v.strip().isdigit()):
        k = int(v)
        if k not in ESTIMATOR_IDS:
            raise EvaluationError(f"unknown estimator id {k}")
        return ESTIMATOR_IDS[k]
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


def _decode(db: Any, can_id: int, data: bytes) -> dict[str, float]:
    """Physical values of one frame (cantools, no choice names)."""
    d = db.get_message_by_frame_id(can_id).decode(data, decode_choices=False)
    assert isinstance(d, dict)
    return {str(k): float(v) for k, v in d.items()}


def decode_bias_log(path: str | Path, run: RunData, dbc: str | None = None,
                    clock: str = "auto", offset_us: int = 0) -> LogDecode:
    """Decode the Bias_R<n> frames of a candump log (cantools, the DBC) into
    estimates per (radar, estimator).

    A page 0 (values, Counter, Status) is joined with the page 1 (Estimator,
    Samples) of the same id and Counter that follows it (PROTOCOL.md section 5).
    The mission time of an estimate is, by `clock`:
      corrplot  the newest Timestamp of the corrected plots (CorrPlot*) seen
                before it in the log: the plot time regd had reached when it
                published (any replay speed, live or replayed);
      epoch     the log timestamp minus the scenario's bus epoch (a log whose
                timestamps are the original bus times, e.g. regd --replay-out);
      offset    the log timestamp minus offset_us;
      auto      corrplot if the log has corrected plots, else epoch.
    """
    from .canlog import LogFormatError, iter_log
    from .codec import load_dbc

    db = load_dbc(dbc)
    bias_ids: dict[int, int] = {}
    corr_ids: set[int] = set()
    for m in db.messages:
        if m.name.startswith("Bias_R"):
            bias_ids[m.frame_id] = int(m.name[len("Bias_R"):])
        elif m.name.startswith("CorrPlotA_R") or m.name.startswith("CorrPlotFD_R"):
            corr_ids.add(m.frame_id)
    try:
        frames = list(iter_log(path))
    except (OSError, LogFormatError, UnicodeDecodeError) as e:
        raise EvaluationError(f"{path}: {e}") from None
    if clock == "auto":
        clock = "corrplot" if any(f.can_id in corr_ids and not f.is_extended for f in frames) \
            else "epoch"
    if clock not in ("corrplot", "epoch", "offset"):
        raise EvaluationError(f"unknown clock {clock!r}")
    epoch_us = int(run.scenario["bus"]["epoch_s"]) * 1_000_000
    pending: dict[int, tuple[int, int, int | None, tuple[float, float, float]]] = {}
    pub: dict[tuple[int, str], Published] = {}
    latest_plot: int | None = None
    n_bias = unpaired = bad = no_clock = 0
    for f in frames:
        if f.is_extended or f.is_remote or f.is_error:
            continue
        if f.can_id in corr_ids:
            try:
                sig = _decode(db, f.can_id, f.data)
            except Exception:
                bad += 1
                continue
            ts = int(sig["Timestamp"])
            latest_plot = ts if latest_plot is None else max(latest_plot, ts)
            continue
        if f.can_id not in bias_ids:
            continue
        n_bias += 1
        try:
            sig = _decode(db, f.can_id, f.data)
        except Exception:
            bad += 1
            continue
        page, counter, status = int(sig["Page"]), int(sig["Counter"]), int(sig["Status"])
        if page == 0:
            if f.can_id in pending:
                unpaired += 1
            t: int | None
            if clock == "corrplot":
                if latest_plot is None:
                    no_clock += 1  # joined with its page 1 below, then dropped
                t = latest_plot
            elif clock == "epoch":
                t = f.timestamp_us - epoch_us
            else:
                t = f.timestamp_us - offset_us
            val = (float(sig["BiasRange"]), math.radians(float(sig["BiasAzimuth"])),
                   math.radians(float(sig["BiasElevation"])))
            pending[f.can_id] = (counter, status, t, val)
        else:
            p0 = pending.pop(f.can_id, None)
            if p0 is None or p0[0] != counter:
                unpaired += 1
                continue
            kind = ESTIMATOR_IDS.get(int(sig["Estimator"]))
            if kind is None:
                bad += 1
                continue
            if p0[2] is None:
                continue
            if int(sig["Samples"]) == 0 or p0[1] == STATUS_RESET:
                continue  # no estimate behind it
            rec = pub.setdefault((bias_ids[f.can_id], kind), Published())
            rec.t_us.append(p0[2])
            rec.x.append(p0[3])
            rec.count.append(int(sig["Samples"]))
            rec.status.append(p0[1])
    unpaired += len(pending)
    return LogDecode(pub, len(frames), n_bias, unpaired, bad, no_clock, clock)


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


STATUS_BY_NAME = {v: k for k, v in STATUS_NAMES.items()}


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
        rec.status.append(int(st) if st is not None else 1)
    return pub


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


def default_jobs() -> int:
    return max(1, min(2, os.cpu_count() or 1))
