"""IGMSR-A's tuning harness (issue 12), on training seeds only (1000 and up).

For every scenario of the adaptive targets, the mean accuracy per radar and
axis of IGMSR-A with the given parameters, the best of every other
estimator (library defaults; cached in $TMPDIR, delete the cache after
changing another estimator), and the margin. Usage:

    RADREG_LIB=build/src/libradreg.so .venv/bin/python tools/dev/tune_igmsra.py \
        igmsr-a.test_memory=1024 igmsr-a.reseed=8       # NSEEDS=8 (default)

The defaults in include/radreg/igmsra.h were chosen with it (docs/igmsr-a.md).
"""
import json
import os
import sys
from pathlib import Path
REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / 'tools'))
from radsim import evaluate as ev

SC = ["paper", "constant", "step", "outliers", "async", "many", "fastdrift"]
SEEDS = list(range(1000, 1000 + int(os.environ.get("NSEEDS", "8"))))
CACHE = Path(os.environ.get('TMPDIR', '/tmp')) / f'radreg_tune_igmsra_others_{len(SEEDS)}.json'

def run(kinds, params, scen=SC):
    out = {}
    for s in scen:
        spec = ev.EvalSpec(REPO / 'scenarios' / f'{s}.toml', tuple(kinds), params, None)
        res = ev.evaluate_seeds(spec, SEEDS, 2)
        agg = ev.aggregate(res)
        out[s] = {str(r): {k: agg[r][k]['accuracy']['mean'] for k in kinds} for r in agg}
    return out

def others():
    if CACHE.exists():
        return json.loads(CACHE.read_text())
    o = run([k for k in ev.KINDS if k != 'igmsr-a'], {})
    CACHE.write_text(json.dumps(o))
    return o

def report(params, scen=SC, kinds=('igmsr-a',)):
    o = others()
    a = run(kinds, params, scen)
    worst = 99.0
    lines = []
    for s in scen:
        for r in a[s]:
            best = [max(o[s][r][k][i] for k in o[s][r]) for i in range(3)]
            bk = [max(o[s][r], key=lambda k: o[s][r][k][i]) for i in range(3)]
            mine = a[s][r][kinds[0]]
            d = [m - b for m, b in zip(mine, best)]
            worst = min(worst, min(d))
            lines.append(f"{s:9s} r{r} A {mine[0]:5.2f} {mine[1]:5.2f} {mine[2]:5.2f} | best {best[0]:5.2f}({bk[0]}) {best[1]:5.2f}({bk[1]}) {best[2]:5.2f}({bk[2]}) | d {d[0]:+.2f} {d[1]:+.2f} {d[2]:+.2f}")
    print("\n".join(lines))
    print(f"worst margin {worst:+.2f}  params {params}")
    return worst

if __name__ == '__main__':
    params = {}
    for item in sys.argv[1:]:
        k, v = item.split('=')
        kind, key = k.split('.', 1)
        params.setdefault(kind, {})[key] = float(v)
    report(params)
