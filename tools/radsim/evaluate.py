"""The evaluator: feed a scenario through the registration pipeline and score
every estimator against the truth (metric definitions: docs/metrics.md).

This module gathers the evaluator's parts under one name; each part has its
own module:

- radsim.runs        a run's plots and truth, parameters, sample and estimate series;
- radsim.inprocess   the in-process run: one libradreg pairing engine, then the
                     identical samples through one estimator of every kind;
- radsim.scoring     the metrics, the Cramer-Rao bounds, aggregation over seeds;
- radsim.published   the one decoder of regd's output (CAN log, JSON lines);
- radsim.montecarlo  simulate and evaluate many seeds in worker processes;
- radsim.residuals   truthless scoring of a recording (cross-radar residuals).
"""

from __future__ import annotations

from .inprocess import pair_samples, run_series
from .montecarlo import (EvalSpec, SeedResult, default_jobs, evaluate_run, evaluate_seed,
                         evaluate_seeds)
from .protocol import KINDS, LABELS
from .published import (STATUS_BY_NAME, STATUS_NAMES, STATUS_RESET, LogDecode, Published,
                        decode_bias_log, decode_json, kind_name)
from .runs import (PAIRING, PLOT_INT_COLUMNS, EvaluationError, Params, RunData, Samples, Series,
                   load_run, parse_params, run_from_sim, sample_noise)
from .scoring import (DEFAULT_FRACTION, DEFAULT_K_SIGMA, OWN_WINDOW, PER_AXIS, aggregate,
                      bounds_for_radar, capacity, pair_positions, score_published, score_run,
                      score_series, warmup_samples)

__all__ = ["KINDS", "LABELS", "OWN_WINDOW", "PAIRING", "DEFAULT_K_SIGMA", "DEFAULT_FRACTION",
           "PER_AXIS", "PLOT_INT_COLUMNS", "EvaluationError", "RunData", "load_run",
           "run_from_sim", "Params", "parse_params", "sample_noise", "Samples", "Series",
           "pair_samples", "run_series", "capacity", "warmup_samples", "pair_positions",
           "bounds_for_radar", "score_series", "score_run", "score_published", "aggregate",
           "EvalSpec", "SeedResult", "evaluate_run", "evaluate_seed", "evaluate_seeds",
           "default_jobs", "kind_name", "Published", "LogDecode", "decode_bias_log",
           "decode_json", "STATUS_NAMES", "STATUS_BY_NAME", "STATUS_RESET"]
