"""IGMSR-A's mean member weights per segment of scenario time (training seeds).

The effective weight of each member (rr_igmsra_weights: the bank, window,
line, velocity, walk, long) per axis, averaged over the samples of each
segment and over the seeds; the paired samples come from the cache of
tools/dev/tune_igmsra.py. Usage:

    RADREG_LIB=build/src/libradreg.so .venv/bin/python tools/dev/igmsra_weights.py \
        outliers 1 --edges 636,900,1200,1500,1801
"""
from __future__ import annotations

import argparse
import ctypes
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from radsim import core  # noqa: E402
from radsim.runs import sample_noise  # noqa: E402
import segments  # noqa: E402
from tune_igmsra import _samples  # noqa: E402

MEMBERS = ('bank', 'window', 'line', 'velocity', 'walk', 'long')


def igmsra_state(est: core.Estimator) -> ctypes.c_void_p:
    """The rr_igmsra inside an rr_estimator (the union follows the kind; its
    offset is found by the state check, not assumed)."""
    lib = est.lib.lib
    base = ctypes.addressof(est.state)
    for off in (4, 8):  # the union's alignment: 4 (float build, 32-bit) or 8
        p = ctypes.c_void_p(base + off)
        if lib.rr_igmsra_check(p) == core.RR_OK:
            return p
    raise SystemExit('igmsra_weights: no rr_igmsra state found in the estimator')


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    segments.add_options(ap)
    a = ap.parse_args(argv)
    edges = segments.checked_edges(ap, a)
    per_seed = []
    for seed in range(a.seed0, a.seed0 + a.seeds):
        _, run, samples = _samples(a.scenario, seed)
        if a.radar not in samples:
            ap.error(f'radar {a.radar} is not registered in {a.scenario}.toml')
        sm = samples[a.radar]
        est = core.Estimator('igmsr-a', sample_noise(run, a.radar))
        state = None
        real = est.lib.Sph._fields_[0][1]  # rr_real of this build
        w = (real * (len(MEMBERS) * 3))()
        rows, ts = [], []
        for t, x in zip(sm.t_us, sm.x):
            if est.push((float(x[0]), float(x[1]), float(x[2])), int(t)) != core.RR_OK:
                continue
            state = state or igmsra_state(est)
            if est.lib.lib.rr_igmsra_weights(state, w) == core.RR_OK:
                rows.append(list(w))
                ts.append((int(t) - run.start_us) * 1e-6)
        wa, ta = np.array(rows), np.array(ts)
        per_seed.append([wa[(ta >= lo) & (ta < hi)].mean(axis=0) if np.any((ta >= lo) & (ta < hi))
                         else np.full(len(MEMBERS) * 3, np.nan)
                         for lo, hi in zip(edges, edges[1:])])
    m = np.nanmean(np.array(per_seed), axis=0)
    print(f'{a.scenario}.toml radar {a.radar}, seeds {a.seed0}..{a.seed0 + a.seeds - 1}: '
          'mean weight, range / azimuth / elevation, per segment (s)')
    print('member   ' + ' | '.join(f'{edges[i]:g}-{edges[i + 1]:g}' for i in range(len(edges) - 1)))
    for i, name in enumerate(MEMBERS):
        print(f'{name:8s} ' + ' | '.join(' / '.join(f'{m[s, i * 3 + d]:.2f}' for d in range(3))
                                          for s in range(len(edges) - 1)))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
