"""IGMSR-A's tuning harness (issue 12), on training seeds only (1000 and up).

For every scenario of the adaptive targets, the mean accuracy per radar and
axis (on the common steps, as the Targets rows: docs/metrics.md) of IGMSR-A
with the given parameters, the best of every other
estimator (library defaults; cached in $TMPDIR, delete the cache after
changing another estimator), and the margin. Usage:

    RADREG_LIB=build/src/libradreg.so .venv/bin/python tools/dev/tune_igmsra.py \
        igmsr-a.test_memory=1024 igmsr-a.reseed=8       # NSEEDS=8 (default)

The bias samples of every (scenario, seed) are cached too ($TMPDIR/
radreg_tune_igmsra_samples/, pickles of the simulated run and its paired
samples; delete them after changing the simulator or the pairing engine):
simulation and pairing are most of the time of a run, so once they are
cached a configuration costs only IGMSR-A itself and the scoring (about 30 s
for 7 scenarios x 8 seeds on 2 cores instead of about 90 s). The last line
prints the worst margin and the shortfall: the sum over scenarios, radars
and axes of how far each margin is below -0.3 (the issue's target), 0 when
every row is met.

The defaults in include/radreg/igmsra.h were chosen with it (docs/igmsr-a.md).
"""
from __future__ import annotations

import json
import multiprocessing
import os
import pickle
import sys
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / 'tools'))
from radsim import evaluate as ev  # noqa: E402
from radsim.codec import dbc_path  # noqa: E402
from radsim.inprocess import pair_samples, run_series  # noqa: E402
from radsim.montecarlo import SeedResult, cached_codec  # noqa: E402
from radsim.runs import run_from_sim, sample_noise  # noqa: E402
from radsim.scenario import load_scenario, with_overrides  # noqa: E402
from radsim.scoring import DEFAULT_FRACTION, DEFAULT_K_SIGMA, score_run  # noqa: E402
from radsim.sim import simulate  # noqa: E402

SC = ["paper", "constant", "step", "outliers", "async", "many", "fastdrift"]
SEED0 = int(os.environ.get("SEED0", "1000"))  # a second training set: SEED0=1016
if SEED0 < 1000:
    sys.exit("tune_igmsra: SEED0 must be 1000 or more (seeds 0..999 are the reported ones)")
SEEDS = list(range(SEED0, SEED0 + int(os.environ.get("NSEEDS", "8"))))
TMP = Path(os.environ.get('TMPDIR', '/tmp'))
CACHE = TMP / (f'radreg_tune_igmsra_others_common_{len(SEEDS)}.json' if SEED0 == 1000
               else f'radreg_tune_igmsra_others_common_{SEED0}_{len(SEEDS)}.json')
KEY = 'accuracy_common'  # every estimator over the same steps (docs/metrics.md)
SAMPLES = TMP / 'radreg_tune_igmsra_samples'
JOBS = int(os.environ.get("JOBS", "2"))


def run(kinds, params, scen=SC):
    """Every estimator of kinds on the scenarios, uncached (the others' baseline)."""
    out = {}
    for s in scen:
        spec = ev.EvalSpec(REPO / 'scenarios' / f'{s}.toml', tuple(kinds), params, None)
        res = ev.evaluate_seeds(spec, SEEDS, JOBS)
        agg = ev.aggregate(res)
        out[s] = {str(r): {k: agg[r][k][KEY]['mean'] for k in kinds} for r in agg}
    return out


def others():
    if CACHE.exists():
        return json.loads(CACHE.read_text())
    o = run([k for k in ev.KINDS if k != 'igmsr-a'], {})
    CACHE.write_text(json.dumps(o))
    return o


def _samples(scen: str, seed: int) -> tuple[str, Any, Any]:
    """The simulated run and its paired samples, from the cache or made now."""
    f = SAMPLES / f'{scen}_{seed}.pkl'
    if f.exists():
        return pickle.loads(f.read_bytes())
    sc = with_overrides(load_scenario(REPO / 'scenarios' / f'{scen}.toml'), seed=seed,
                        duration_s=None)
    path = dbc_path(None)
    r = run_from_sim(simulate(sc, codec=cached_codec(str(path))), path)
    d = (sc.name, r, pair_samples(r, {}))
    SAMPLES.mkdir(parents=True, exist_ok=True)
    f.write_bytes(pickle.dumps(d))
    return d


def _job(a: tuple[str, int, tuple[str, ...], dict]) -> tuple[str, SeedResult]:
    scen, seed, kinds, params = a
    name, r, samples = _samples(scen, seed)
    series = {rid: run_series(sm, kinds, params, sample_noise(r, rid))
              for rid, sm in samples.items()}
    scores = score_run(r, series, samples, params, DEFAULT_K_SIGMA, DEFAULT_FRACTION, None)
    return scen, SeedResult(seed, name, scores, {}, {})


def run_cached(kinds, params, scen=SC):
    """As run, on the cached samples (the pairing engine's primary is IGMSR with
    its defaults, as in run: params only configure the estimators of kinds)."""
    work = [(s, sd, tuple(kinds), params) for s in scen for sd in SEEDS]
    with multiprocessing.get_context('fork').Pool(JOBS) as pool:
        res = list(pool.imap(_job, work, chunksize=1))
    out = {}
    for s in scen:
        agg = ev.aggregate([r for sc, r in res if sc == s])
        out[s] = {str(r): {k: agg[r][k][KEY]['mean'] for k in kinds} for r in agg}
    return out


def report(params, scen=SC, kinds=('igmsr-a',)):
    o = others()
    # IGMSR-T (the latest first window) in the same run: the same common steps as the others'
    a = run_cached(tuple(kinds) + ('igmsr-t',), params, scen)
    worst, shortfall = 99.0, 0.0
    lines = []
    for s in scen:
        for r in a[s]:
            best = [max(o[s][r][k][i] for k in o[s][r]) for i in range(3)]
            bk = [max(o[s][r], key=lambda k: o[s][r][k][i]) for i in range(3)]
            mine = a[s][r][kinds[0]]
            d = [m - b for m, b in zip(mine, best)]
            worst = min(worst, min(d))
            shortfall += sum(min(0.0, x + 0.3) for x in d)
            lines.append(f"{s:9s} r{r} A {mine[0]:5.2f} {mine[1]:5.2f} {mine[2]:5.2f} | best {best[0]:5.2f}({bk[0]}) {best[1]:5.2f}({bk[1]}) {best[2]:5.2f}({bk[2]}) | d {d[0]:+.2f} {d[1]:+.2f} {d[2]:+.2f}")
    print("\n".join(lines))
    print(f"worst margin {worst:+.2f}  shortfall {shortfall:+.2f}  params {params}")
    return worst


if __name__ == '__main__':
    params: dict = {}
    for item in sys.argv[1:]:
        k, v = item.split('=')
        kind, key = k.split('.', 1)
        params.setdefault(kind, {})[key] = float(v)
    report(params)
