"""`radsim tune`: grid search of estimator parameters on training seeds.

Training seeds are 1000 and up; the reported seeds (radsim evaluate and
radsim reproduce) are 0..N-1, so a setting is never chosen on the runs it is
reported on. Each estimator's grid is the Cartesian product of its
`--grid kind.key=v1,v2,...` options, searched independently of the other
estimators' (every estimator sees the identical samples). IGMSR is also the
pairing engine's primary estimator, whose estimate centres the association
gate, so IGMSR candidates are re-paired with their own parameters; the others
use the samples of the engine with the fixed parameters (`--param`).
The library defaults are always evaluated too, as the row "(defaults)".
"""

from __future__ import annotations

import argparse
import itertools
import math
import multiprocessing
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from . import evaluate as ev
from .montecarlo import cached_codec

TRAIN_MIN = 1000
DEFAULT_TRAIN = list(range(1000, 1020))


def parse_grid(items: Sequence[str]) -> dict[str, list[dict[str, float]]]:
    """['igmsr.window=64,128', 'igmsr.kappa=0.02,0.05', 'ls.window=64'] ->
    {'igmsr': [4 combinations], 'ls': [1]}."""
    axes: dict[str, dict[str, list[float]]] = {}
    for it in items:
        if "=" not in it or "." not in it.split("=", 1)[0]:
            raise ValueError(f"bad --grid {it!r}: want kind.key=v1,v2,...")
        lhs, vals = it.split("=", 1)
        kind, key = (x.strip() for x in lhs.split(".", 1))
        kind = kind.lower()
        if kind not in ev.KINDS:
            raise ValueError(f"bad --grid {it!r}: {kind!r} is not an estimator "
                             f"({', '.join(ev.KINDS)})")
        try:
            values = [float(v) for v in vals.split(",") if v.strip()]
        except ValueError:
            raise ValueError(f"bad --grid {it!r}: not a list of numbers") from None
        if not values:
            raise ValueError(f"bad --grid {it!r}: no values")
        axes.setdefault(kind, {})[key] = values
    out: dict[str, list[dict[str, float]]] = {}
    for kind, keys in axes.items():
        names = list(keys)
        out[kind] = [dict(zip(names, combo)) for combo in itertools.product(*keys.values())]
    return out


@dataclass(frozen=True)
class Job:
    scenario: Path
    seed: int
    duration_s: float | None
    fixed: ev.Params
    candidates: tuple[tuple[str, tuple[tuple[str, float], ...]], ...]  # (kind, params); () = defaults


def _merge(fixed: ev.Params, kind: str, cand: dict[str, float]) -> ev.Params:
    p = {k: dict(v) for k, v in fixed.items()}
    p.setdefault(kind, {}).update(cand)
    return p


def _summary(s: dict[str, Any]) -> dict[str, Any]:
    return {"accuracy": s["accuracy"], "ratio_full": s["ratio_full"], "removed": s["removed"],
            "rmse": s["rmse"]}


def _run_job(job: Job) -> dict[tuple[str, tuple[tuple[str, float], ...]], list[dict[str, Any]]]:
    """_run_job_ in a worker, errors as picklable EvaluationError (see evaluate._job)."""
    try:
        return _run_job_(job)
    except Exception as e:
        from .core import RadregError

        if isinstance(e, (RadregError, ValueError, OSError)):
            raise ev.EvaluationError(f"seed {job.seed}: {e}") from None
        raise


def _run_job_(job: Job) -> dict[tuple[str, tuple[tuple[str, float], ...]], list[dict[str, Any]]]:
    """Scores of every candidate on one seed (every registered radar)."""
    from .codec import dbc_path
    from .scenario import load_scenario, with_overrides
    from .sim import simulate

    sc = with_overrides(load_scenario(job.scenario), seed=job.seed, duration_s=job.duration_s)
    path = dbc_path(None)
    run = ev.run_from_sim(simulate(sc, codec=cached_codec(str(path))), path)
    base_samples = ev.pair_samples(run, job.fixed)
    out: dict[tuple[str, tuple[tuple[str, float], ...]], list[dict[str, Any]]] = {}
    for kind, items in job.candidates:
        params = _merge(job.fixed, kind, dict(items))
        samples = ev.pair_samples(run, params) if kind == "igmsr" and items else base_samples
        series = {rid: ev.run_series(s, [kind], params, ev.sample_noise(run, rid))
                  for rid, s in samples.items()}
        scores = ev.score_run(run, series, samples, params)
        out[(kind, items)] = [_summary(scores[rid][kind]) for rid in sorted(scores)]
    return out


def objective_value(rows: list[list[dict[str, Any]]], objective: str) -> tuple[float, float]:
    """(mean, std over seeds) of the objective: per seed, the mean over the
    registered radars and axes of accuracy / RMSE over the full-history bound
    (a normaliser that does not depend on the candidate's window) / share
    removed. NaN (a window never full) counts as 0 % accuracy or inf ratio."""
    vals = []
    for per_radar in rows:
        v = []
        for s in per_radar:
            if objective == "accuracy":
                v += [x if math.isfinite(x) else 0.0 for x in s["accuracy"]]
            elif objective == "rmse":
                v += [x if math.isfinite(x) else math.inf for x in s["ratio_full"]]
            else:
                v += [x if math.isfinite(x) else -math.inf for x in s["removed"]]
        vals.append(float(np.mean(v)))
    a = np.array(vals)
    return float(a.mean()), float(a.std(ddof=1)) if a.size > 1 else 0.0


def tune(scenario: Path, seeds: Sequence[int], grids: dict[str, list[dict[str, float]]],
         fixed: ev.Params, duration_s: float | None, jobs: int, objective: str
         ) -> dict[str, list[dict[str, Any]]]:
    """Every candidate of every grid (plus the defaults) on every seed; per
    estimator the candidates ranked by the objective, best first."""
    if any(s < TRAIN_MIN for s in seeds):
        raise ValueError(f"training seeds must be >= {TRAIN_MIN} (0..N-1 are the reported seeds)")
    cands: list[tuple[str, tuple[tuple[str, float], ...]]] = []
    for kind, combos in grids.items():
        cands.append((kind, ()))
        cands += [(kind, tuple(sorted(c.items()))) for c in combos]
    work = [Job(scenario, int(s), duration_s, fixed, tuple(cands)) for s in seeds]
    if jobs > 1 and len(work) > 1:
        with multiprocessing.get_context("fork").Pool(min(jobs, len(work))) as pool:
            per_seed = list(pool.imap(_run_job, work, chunksize=1))
    else:
        per_seed = [_run_job(w) for w in work]
    ranked: dict[str, list[dict[str, Any]]] = {}
    for kind, items in cands:
        rows = [ps[(kind, items)] for ps in per_seed]
        mean, std = objective_value(rows, objective)
        acc = np.nanmean(np.array([[s["accuracy"] for s in r] for r in rows]), axis=(0, 1))
        ratio = np.nanmean(np.array([[s["ratio_full"] for s in r] for r in rows]), axis=(0, 1))
        ranked.setdefault(kind, []).append({"params": dict(items), "objective": mean, "std": std,
                                            "accuracy": acc.tolist(), "ratio_full": ratio.tolist()})
    for kind in ranked:
        ranked[kind].sort(key=lambda r: (-r["objective"] if objective != "rmse" else r["objective"]))
    return ranked


def format_ranking(ranked: dict[str, list[dict[str, Any]]], objective: str, top: int,
                   title: str) -> str:
    lines = [f"**{title}**", ""]
    for kind, rows in ranked.items():
        lines += [f"{ev.LABELS[kind]} (objective: {objective}, mean ± std over seeds)", "",
                  "| rank | settings | objective | accuracy r / az / el % | RMSE / CRB full "
                  "history r / az / el |", "|---|---|---|---|---|"]
        shown = rows[:top]
        if not any(not r["params"] for r in shown):
            shown = shown + [r for r in rows if not r["params"]]
        for r in shown:
            rank = rows.index(r) + 1
            name = ", ".join(f"{kind}.{k}={v:g}" for k, v in r["params"].items()) or "(defaults)"
            acc = " / ".join(f"{x:.2f}" for x in r["accuracy"])
            rat = " / ".join(f"{x:.2f}" for x in r["ratio_full"])
            lines.append(f"| {rank} | {name} | {r['objective']:.3f} ± {r['std']:.3f} | {acc} | "
                         f"{rat} |")
        best = ", ".join(f"{kind}.{k}={v:g}" for k, v in rows[0]["params"].items())
        lines += ["", f"best: {best or '(the library defaults)'}", ""]
    return "\n".join(lines)


def tune_main(a: argparse.Namespace) -> int:
    prog = "radsim tune"
    try:
        grids = parse_grid(a.grid)
        fixed = ev.parse_params(a.param)
        seeds = a.train_seeds if a.train_seeds is not None else DEFAULT_TRAIN
        jobs = a.jobs if a.jobs is not None else ev.default_jobs()
        t0 = time.perf_counter()
        ranked = tune(a.scenario, seeds, grids, fixed, a.duration, jobs, a.objective)
    except (ValueError, OSError, ev.EvaluationError) as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 2
    except Exception as e:
        from .core import RadregError

        if isinstance(e, RadregError):
            print(f"{prog}: {e}", file=sys.stderr)
            return 2
        raise
    n = sum(len(v) for v in ranked.values())
    title = (f"radsim tune {a.scenario.name}: {n} settings on training seeds "
             f"{seeds[0]}..{seeds[-1]} ({len(seeds)} seeds)")
    text = format_ranking(ranked, a.objective, a.top, title)
    argv = sys.argv[1:] if len(sys.argv) > 1 and sys.argv[1] == "tune" else []
    if argv:
        import shlex

        text = (f"Command: `radsim {' '.join(shlex.quote(x) for x in argv)}`\n\n" + text)
    print(text)
    if a.markdown:
        a.markdown.parent.mkdir(parents=True, exist_ok=True)
        a.markdown.write_text(text + "\n", encoding="utf-8")
    print(f"{n} settings x {len(seeds)} seeds in {time.perf_counter() - t0:.1f} s")
    return 0
