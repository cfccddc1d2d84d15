"""Accuracy per segment of scenario time, on training seeds (1000 and up).

Where in a run one estimator gains or loses against another: the mean
accuracy (docs/metrics.md) of each estimator kind over each segment of
scenario time, averaged over the seeds. It reads and fills the paired-sample
cache of tools/dev/tune_igmsra.py ($TMPDIR/radreg_tune_igmsra_samples/).
Usage:

    RADREG_LIB=build/src/libradreg.so .venv/bin/python tools/dev/segment_accuracy.py \
        outliers 1 igmsr-a,igmsr-t,igmsr --edges 636,900,1200,1500,1801
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from radsim import metrics  # noqa: E402
from radsim.inprocess import run_series  # noqa: E402
from radsim.runs import sample_noise  # noqa: E402
import segments  # noqa: E402
from tune_igmsra import _samples  # noqa: E402


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    segments.add_options(ap)
    ap.add_argument('kinds', help='estimator kinds, comma separated (e.g. igmsr-a,igmsr-t)')
    a = ap.parse_args(argv)
    edges = segments.checked_edges(ap, a)
    kinds = a.kinds.split(',')
    acc: dict[str, list[list[list[float]]]] = {k: [] for k in kinds}
    for seed in range(a.seed0, a.seed0 + a.seeds):
        _, run, samples = _samples(a.scenario, seed)
        if a.radar not in samples:
            ap.error(f'radar {a.radar} is not registered in {a.scenario}.toml')
        series = run_series(samples[a.radar], kinds, {}, sample_noise(run, a.radar))
        truth = run.relbias[a.radar]
        thr = np.maximum(run.sigma(a.radar), run.sigma(run.main))
        t_s = run.t_s()
        for k in kinds:
            est = metrics.hold(series[k].t_us, series[k].x, run.t_us)
            acc[k].append([list(metrics.accuracy(est, truth, thr, (t_s >= lo) & (t_s < hi)))
                           for lo, hi in zip(edges, edges[1:])])
    print(f'{a.scenario}.toml radar {a.radar}, seeds {a.seed0}..{a.seed0 + a.seeds - 1}: '
          'range / azimuth / elevation % per segment (s)')
    for k in kinds:
        m = np.nanmean(np.array(acc[k], dtype=float), axis=0)
        cells = [f'{edges[i]:g}-{edges[i + 1]:g}: ' + ' / '.join(f'{v:.2f}' for v in m[i])
                 for i in range(len(edges) - 1)]
        print(f'{k:8s} ' + ' | '.join(cells))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
