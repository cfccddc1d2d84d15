"""The Monte Carlo: simulate a scenario for each seed in memory, run it
in-process (radsim.inprocess), score it (radsim.scoring), in worker
processes (`jobs`)."""

from __future__ import annotations

import multiprocessing
import os
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .inprocess import pair_samples, run_series
from .protocol import KINDS
from .runs import EvaluationError, Params, RunData, Samples, Series, run_from_sim, sample_noise
from .scoring import DEFAULT_FRACTION, DEFAULT_K_SIGMA, ErrorCurves, score_run

__all__ = ["EvalSpec", "SeedResult", "evaluate_run", "evaluate_seed", "evaluate_seeds",
           "default_jobs", "cached_codec"]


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
    curves: ErrorCurves | None = None   # error on the truth grid (figures over seeds)



def evaluate_run(run: RunData, kinds: Sequence[str], params: Params,
                 k_sigma: float = DEFAULT_K_SIGMA, fraction: float = DEFAULT_FRACTION,
                 curves: ErrorCurves | None = None
                 ) -> tuple[dict[int, dict[str, dict[str, Any]]], dict[int, dict[str, Series]],
                            dict[int, Samples], dict[str, float]]:
    """Pair, estimate and score one run in-process (curves: see score_run)."""
    tm: dict[str, float] = {}
    t0 = time.perf_counter()
    samples = pair_samples(run, params)
    t1 = time.perf_counter()
    series = {rid: run_series(s, kinds, params, sample_noise(run, rid))
              for rid, s in samples.items()}
    t2 = time.perf_counter()
    scores = score_run(run, series, samples, params, k_sigma, fraction, curves)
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
    res = simulate(sc, codec=cached_codec(str(path)))
    run = run_from_sim(res, path)
    t1 = time.perf_counter()
    curves = ErrorCurves(run.t_s())
    scores, series, samples, tm = evaluate_run(run, spec.kinds, spec.params, spec.k_sigma,
                                               spec.fraction, curves)
    tm["simulate"] = t1 - t0
    tm["total"] = time.perf_counter() - t0
    counts = {"plots": int(res.counts["plots"]),
              "samples": {str(k): int(v.t_us.size) for k, v in samples.items()}}
    r = SeedResult(seed, sc.name, scores, tm, counts, curves=curves)
    if spec.keep_series:
        r.series, r.truth_t_s, r.truth_rel, r.samples = series, run.t_s(), run.relbias, samples
    return r


@lru_cache(maxsize=4)
def cached_codec(path: str) -> Any:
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
                   series_seed: int | None = None,
                   all_series: bool = False) -> list[SeedResult]:
    """evaluate_seed for every seed, in `jobs` worker processes (fork). The
    series are kept only for series_seed (figures), or for every seed with
    all_series (an export of the estimates)."""
    from dataclasses import replace

    work = [(replace(spec, keep_series=all_series or s == series_seed), int(s)) for s in seeds]
    if jobs <= 1 or len(work) <= 1:
        return [_job(w) for w in work]
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(min(jobs, len(work))) as pool:
        return list(pool.imap(_job, work, chunksize=1))



def default_jobs() -> int:
    return max(1, min(2, os.cpu_count() or 1))
