"""The extended platform model (issue 13, docs/extended-model.md) evaluated
in-process: one scenario and seed through a pairing engine with the model
switched on, the primary estimator (IGMSR) scored exactly as `radsim
evaluate` scores it (radsim.evaluate), and the model's parameters (site
offset, mount tilt, clock offset) compared with the scenario's truth.

`radsim evaluate --param pairing.platform_site=1 ...` gives the same bias
figures; this module adds the parameters, for `radsim reproduce`'s Targets.
"""

from __future__ import annotations

import math
import multiprocessing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from . import evaluate as ev
from .montecarlo import cached_codec

GROUP_KEYS = ("platform_site", "platform_tilt", "platform_clock")
ALL_ON = {k: 1.0 for k in GROUP_KEYS}


def true_parameters(scenario: dict[str, Any], rid: int) -> tuple[float, ...]:
    """The true extended-model parameters of radar rid relative to the main
    radar, in radsim.core.PLATFORM_PARAMS order (m, m, m, rad, rad, s):
    the relative site the estimator was not told, the relative mount tilt
    and the relative clock offset."""
    def radar(i: int) -> dict[str, Any]:
        return next(r for r in scenario["radars"] if int(r["id"]) == i)

    j, m = radar(rid), radar(int(scenario["main_radar"]))
    ds = [(j["site_true_m"][k] - m["site_true_m"][k])
          - (j["site_estimator_m"][k] - m["site_estimator_m"][k]) for k in range(3)]
    tj = j.get("mount_tilt_deg", [0.0, 0.0])
    tm = m.get("mount_tilt_deg", [0.0, 0.0])
    tilt = [math.radians(tj[k] - tm[k]) for k in range(2)]
    clock = float(j.get("clock_offset_s", 0.0)) - float(m.get("clock_offset_s", 0.0))
    return (ds[0], ds[1], ds[2], tilt[0], tilt[1], clock)


@dataclass
class ExtendedResult:
    seed: int
    scores: dict[int, dict[str, Any]]             # radar -> IGMSR metrics (evaluate's)
    platform: dict[int, dict[str, Any]]           # radar -> parameter dict (core.PlatformValue)
    truth: dict[int, tuple[float, ...]] = field(default_factory=dict)


def pair_with_model(run: ev.RunData, params: ev.Params
                    ) -> tuple[dict[int, ev.Samples], dict[int, Any]]:
    """ev.pair_samples with the engine kept, so the model's parameters can be
    read at the end of the run."""
    from . import core

    radars = {int(r["id"]): core.RadarSetup(tuple(r["site_estimator_m"]),
                                            tuple(run.sigma(int(r["id"]))))
              for r in run.scenario["radars"]}
    eng = core.PairingEngine(radars, run.main, "igmsr", engine=params.get(ev.PAIRING, {}),
                             estimator=params.get("igmsr", {}))
    p = run.plots
    target_of = {(int(r), int(t)): int(tg) for r, t, tg in zip(p["radar"], p["time_us"],
                                                               p["target"])}
    acc: dict[int, list[tuple[int, tuple[float, float, float]]]] = {j: [] for j in run.registered}

    def take(evs: list[Any]) -> None:
        for e in evs:
            if e.kind == core.PAIR_SAMPLE and e.radar in acc and e.status == core.RR_OK:
                acc[e.radar].append((e.t_us, e.sample))

    for rid, trk, t, r, az, el, q in zip(p["radar"], p["track"], p["time_us"], p["range_m"],
                                         p["azimuth_rad"], p["elevation_rad"], p["quality"]):
        _st, evs = eng.push(int(rid), int(trk), int(t), (float(r), float(az), float(el)), int(q))
        take(evs)
    take(eng.flush())
    samples: dict[int, ev.Samples] = {}
    plat: dict[int, Any] = {}
    for j, lst in acc.items():
        t_arr = np.array([t for t, _ in lst], dtype=np.int64)
        x_arr = np.array([s for _, s in lst], dtype=float).reshape(-1, 3)
        tg = np.array([target_of.get((j, int(t)), -1) for t in t_arr], dtype=np.int64)
        fin = eng.estimate(j)
        samples[j] = ev.Samples(t_arr, x_arr, tg, None if fin is None else fin.value)
        plat[j] = eng.platform(j)
    return samples, plat


def evaluate_extended(scenario: Path, seed: int, params: ev.Params,
                      duration_s: float | None = None) -> ExtendedResult:
    """Simulate one seed and score IGMSR with the model configured in
    params['pairing'] (platform_* keys)."""
    from .codec import dbc_path
    from .scenario import load_scenario, with_overrides
    from .sim import simulate

    sc = with_overrides(load_scenario(scenario), seed=seed, duration_s=duration_s)
    path = dbc_path(None)
    res = simulate(sc, codec=cached_codec(str(path)))
    run = ev.run_from_sim(res, path)
    samples, plat = pair_with_model(run, params)
    series = {rid: ev.run_series(s, ("igmsr",), params, ev.sample_noise(run, rid))
              for rid, s in samples.items()}
    scores = ev.score_run(run, series, samples, params)
    return ExtendedResult(seed, {rid: scores[rid]["igmsr"] for rid in scores},
                          {rid: v.as_dict() for rid, v in plat.items()},
                          {rid: true_parameters(run.scenario, rid) for rid in plat})


def _job(args: tuple[Path, int, ev.Params, float | None]) -> ExtendedResult:
    return evaluate_extended(*args)


def evaluate_extended_seeds(scenario: Path, seeds: Sequence[int], params: ev.Params,
                            jobs: int = 1, duration_s: float | None = None
                            ) -> list[ExtendedResult]:
    work = [(scenario, int(s), params, duration_s) for s in seeds]
    if jobs <= 1 or len(work) <= 1:
        return [_job(w) for w in work]
    with multiprocessing.get_context("fork").Pool(min(jobs, len(work))) as pool:
        return list(pool.imap(_job, work, chunksize=1))


def with_model(params: ev.Params, groups: dict[str, float] | None = None) -> ev.Params:
    """params with the model's groups switched on (default: all)."""
    out = {k: dict(v) for k, v in params.items()}
    out.setdefault(ev.PAIRING, {}).update(ALL_ON if groups is None else groups)
    return out


def summary(results: Sequence[ExtendedResult], rid: int = 1) -> dict[str, Any]:
    """Mean accuracy per axis, and per parameter: the share of seeds in which
    it was estimated, the RMS error of the estimate (estimated seeds) and the
    mean reported standard error."""
    from .core import PLATFORM_PARAMS

    acc = np.array([r.scores[rid]["accuracy"] for r in results], dtype=float)
    out: dict[str, Any] = {"accuracy": [float(x) for x in np.nanmean(acc, axis=0)],
                           "seeds": len(results), "params": {}}
    for i, name in enumerate(PLATFORM_PARAMS):
        st = [r.platform[rid][name]["status"] for r in results]
        est = [(r.platform[rid][name]["value"] - r.truth[rid][i],
                r.platform[rid][name]["std_error"]) for r in results
               if r.platform[rid][name]["status"] == "estimated"]
        err = np.array([e for e, _ in est], dtype=float)
        out["params"][name] = {
            "estimated": sum(s == "estimated" for s in st),
            "unobservable": sum(s == "unobservable" for s in st),
            "off": sum(s == "off" for s in st),
            "zero": sum(s == "zero" for s in st),
            "rms_error": float(np.sqrt(np.mean(err ** 2))) if err.size else math.nan,
            "mean_se": float(np.mean([s for _, s in est])) if est else math.nan,
            "truth": float(results[0].truth[rid][i]),
        }
    return out


def trace_parameters(scenario: Path, seed: int, params: ev.Params, every_s: float = 60.0,
                     duration_s: float | None = None) -> list[tuple[float, int, Any, Any]]:
    """The model's guarded parameters and the primary's estimate of every
    registered radar sampled every `every_s` seconds of scenario time while
    the plots are pushed: (s from the first plot, radar, core.PlatformValue,
    rr_estimate or None). What docs/extended-model.md's trace quotes."""
    from . import core
    from .codec import dbc_path
    from .scenario import load_scenario, with_overrides
    from .sim import simulate

    sc = with_overrides(load_scenario(scenario), seed=seed, duration_s=duration_s)
    path = dbc_path(None)
    run = ev.run_from_sim(simulate(sc, codec=cached_codec(str(path))), path)
    radars = {int(r["id"]): core.RadarSetup(tuple(r["site_estimator_m"]),
                                            tuple(run.sigma(int(r["id"]))))
              for r in run.scenario["radars"]}
    eng = core.PairingEngine(radars, run.main, "igmsr", engine=params.get(ev.PAIRING, {}),
                             estimator=params.get("igmsr", {}))
    p = run.plots
    out: list[tuple[float, int, Any, Any]] = []
    t0 = int(p["time_us"][0]) if len(p["time_us"]) else 0
    nxt = 0.0
    for rid, trk, t, r, az, el, q in zip(p["radar"], p["track"], p["time_us"], p["range_m"],
                                         p["azimuth_rad"], p["elevation_rad"], p["quality"]):
        eng.push(int(rid), int(trk), int(t), (float(r), float(az), float(el)), int(q))
        if (int(t) - t0) / 1e6 >= nxt:
            for j in run.registered:
                out.append((nxt, j, eng.platform(j), eng.estimate(j)))
            nxt += every_s
    return out


def model_on(params: ev.Params) -> bool:
    """Whether params switch any group of the extended model on."""
    pr = params.get(ev.PAIRING, {})
    return any(float(pr.get(k, 0.0)) != 0.0 for k in GROUP_KEYS)


_DISPLAY = {"m": ("m", 1.0), "rad": ("deg", 180.0 / math.pi), "s": ("s", 1.0)}


def display_unit(name: str) -> tuple[str, float]:
    """The unit a platform parameter (radsim.core.PLATFORM_PARAMS) is shown in,
    and the factor from its SI value: m, deg (the tilt) or s."""
    from .core import PLATFORM_PARAMS, PLATFORM_UNITS

    return _DISPLAY[PLATFORM_UNITS[PLATFORM_PARAMS.index(name)]]


def parameter_table(results: Sequence[ExtendedResult]) -> str:
    """Markdown: per registered radar and parameter switched on, the truth,
    the final estimate's mean over seeds, its RMS error over the seeds in
    which it was estimated, the mean reported standard error and how many
    seeds ended in each status (radsim evaluate prints it with the model on)."""
    from .core import PLATFORM_PARAMS

    if not results:
        return ""
    lines = [f"Extended platform model, final parameters ({len(results)} seed(s)):", "",
             "| radar | parameter | truth | mean estimate | RMS error (estimated) | "
             "mean std error | estimated / zero / unobservable |",
             "|---|---|---|---|---|---|---|"]
    for rid in sorted(results[0].platform):
        for i, name in enumerate(PLATFORM_PARAMS):
            rows = [r.platform[rid][name] for r in results]
            if all(x["status"] == "off" for x in rows):
                continue
            unit, k = display_unit(name)
            truth = [r.truth[rid][i] for r in results]
            err = [x["value"] - t for x, t in zip(rows, truth) if x["status"] == "estimated"]
            rms = f"{math.sqrt(float(np.mean(np.square(err)))) * k:.4g} {unit}" if err else "-"
            cnt = [sum(x["status"] == st for x in rows)
                   for st in ("estimated", "zero", "unobservable")]
            lines.append(f"| {rid} | {name} | {float(np.mean(truth)) * k:.4g} {unit} | "
                         f"{float(np.mean([x['value'] for x in rows])) * k:.4g} {unit} | {rms} | "
                         f"{float(np.mean([x['std_error'] for x in rows])) * k:.4g} {unit} | "
                         f"{cnt[0]} / {cnt[1]} / {cnt[2]} |")
    return "\n".join(lines)


def parameter_figures(trace: Sequence[tuple[float, int, Any, Any]],
                      truth: dict[int, tuple[float, ...]], out_dir: Path, stem: str,
                      title: str, dpi: int = 100) -> list[Path]:
    """Per registered radar and parameter switched on, PNG and SVG: the
    guarded estimate over time with +-2 reported standard errors, its truth,
    and the time it was held (unobservable or zero) shaded. Returns the PNGs."""
    from .core import PLATFORM_PARAMS
    from .report import _pyplot, _save

    plt = _pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for rid in sorted({j for _, j, _, _ in trace}):
        rows = [(t, pv) for t, j, pv, _ in trace if j == rid]
        t_min = np.array([t for t, _ in rows]) / 60.0
        for i, name in enumerate(PLATFORM_PARAMS):
            st = [pv.status[i] for _, pv in rows]
            if all(x == "off" for x in st):
                continue
            unit, k = display_unit(name)
            v = np.array([pv.value[i] for _, pv in rows]) * k
            se = np.array([pv.std_error[i] for _, pv in rows]) * k
            held = np.array([x != "estimated" for x in st])
            fig, ax = plt.subplots(figsize=(7.0, 3.4))
            ax.axhline(truth[rid][i] * k, color="black", lw=1.6, label="truth", zorder=4)
            ax.plot(t_min, v, drawstyle="steps-post", color="tab:blue", label="estimate")
            ax.fill_between(t_min, v - 2 * se, v + 2 * se, step="post", color="tab:blue",
                            alpha=0.2, label="± 2 standard errors")
            if held.any():
                ax.fill_between(t_min, 0, 1, where=held, step="post", color="grey", alpha=0.15,
                                transform=ax.get_xaxis_transform(),
                                label="held at 0 (unobservable / zero)")
            lim = max(abs(truth[rid][i] * k), float(np.nanmax(np.abs(v))), 1e-9) * 2.5
            ax.set_ylim(-lim, lim)
            ax.set_xlabel("time (min)")
            ax.set_ylabel(f"{name} ({unit})")
            ax.set_title(f"{title}: radar {rid}, {name}", fontsize=10)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, ncol=2, loc="best")
            fig.tight_layout()
            paths.append(_save(fig, out_dir / f"{stem}_r{rid}_platform_{name}", dpi)[0])
            plt.close(fig)
    return paths


def _main(argv: Sequence[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(
        prog="python -m radsim.platform_eval",
        description="Trace the extended model's parameters over one seed (every extension "
                    "on unless --groups), e.g. scenarios/platform.toml --seed 1000 --groups site")
    ap.add_argument("scenario", type=Path)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--every", type=float, default=60.0, help="seconds between lines (60)")
    ap.add_argument("--groups", default="site,tilt,clock", help="comma list of site,tilt,clock")
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                    help="extra pairing.platform_* keys, e.g. platform_min_significance=2")
    a = ap.parse_args(argv)
    groups = {f"platform_{g}": 1.0 for g in a.groups.split(",") if g}
    params = with_model({}, {k: groups.get(k, 0.0) for k in GROUP_KEYS})
    for kv in a.param:
        k, _, v = kv.partition("=")
        params[ev.PAIRING][k] = float(v)
    for t, j, pv, est in trace_parameters(a.scenario, a.seed, params, a.every):
        vals = " ".join(f"{v:.4g}±{s:.3g}({st[0]})" for v, s, st in
                        zip(pv.value, pv.std_error, pv.status) if st != "off")
        b = "-" if est is None else " ".join(f"{x:.5g}" for x in est.value)
        print(f"{t:7.0f} radar {j}: {vals} | primary {b}")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
