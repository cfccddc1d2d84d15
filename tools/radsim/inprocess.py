"""The in-process run: a run's plots through one libradreg pairing engine
(bus order, primary estimator IGMSR), and the identical bias samples of every
registered radar through one standalone estimator of each kind, as regd does
with its comparison estimators."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .runs import PAIRING, Params, RunData, Samples, Series

__all__ = ["pair_samples", "run_series"]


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

