"""Autocorrelation of the paired bias samples' noise (issue 12: why IGMSR-A
scores predictions `lag` samples later). For one scenario and seed, the
samples of each registered radar minus the true relative bias at the sample
time, normalised by the configured sample noise, and their autocorrelation
at lags 1..8 per axis. Usage:

    RADREG_LIB=build/src/libradreg.so .venv/bin/python tools/dev/sample_autocorrelation.py \
        scenarios/paper.toml 1000
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from radsim.codec import dbc_path
from radsim.inprocess import pair_samples
from radsim.montecarlo import cached_codec
from radsim.runs import run_from_sim, sample_noise
from radsim.scenario import load_scenario, with_overrides
from radsim.sim import simulate


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    sc = with_overrides(load_scenario(Path(argv[0])), seed=int(argv[1]), duration_s=None)
    path = dbc_path(None)
    run = run_from_sim(simulate(sc, codec=cached_codec(str(path))), path)
    for rid, sm in pair_samples(run, {}).items():
        truth = np.stack([np.interp(sm.t_us.astype(float), run.t_us.astype(float),
                                    run.relbias[rid][:, a]) for a in range(3)], axis=1)
        z = (sm.x - truth) / np.asarray(sample_noise(run, rid))
        print(f"radar {rid}: {sm.t_us.size} samples, median spacing "
              f"{np.median(np.diff(sm.t_us)) * 1e-6:.2f} s, std / configured noise "
              + " / ".join(f"{v:.2f}" for v in z.std(axis=0)))
        for a, name in enumerate(("range", "azimuth", "elevation")):
            ac = [np.corrcoef(z[:-k, a], z[k:, a])[0, 1] for k in range(1, 9)]
            print(f"  {name:9s} lag 1..8: " + " ".join(f"{v:+.2f}" for v in ac))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
