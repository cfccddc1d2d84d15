"""`radsim reproduce`: evaluate every scenario with seeds 0..N-1 and write
docs/results.md (tables, figures, targets, the comparison with the paper),
with the command, the machine, the date and the seeds that produced it.

The library defaults are used unless --param is given (the document lists
any). Tuning never happens here: `radsim tune` uses seeds 1000 and up.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import math
import os
import platform
import shlex
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from . import evaluate as ev
from .report import error_figures, figures, tables
from .scoring import mean_error_curves

REPO = Path(__file__).resolve().parents[2]
# A checkout (an editable install): its scenarios/ and docs/ are the defaults.
CHECKOUT = REPO if (REPO / "scenarios").is_dir() and (REPO / "include" / "radreg").is_dir() \
    else None
PAPER = {"igmsr": (91.2, 92.3, 88.6), "msr": (70.5, 71.3, 64.1)}
ORDER = ("paper", "constant", "step", "outliers", "platform", "async", "many", "fastdrift",
         "tilt", "clock", "radial")


def scenario_dirs() -> list[Path]:
    """Where scenarios are looked for without --scenarios: the checkout's
    scenarios/ when radsim runs from one, else ./scenarios."""
    return [CHECKOUT / "scenarios"] if CHECKOUT is not None else [Path.cwd() / "scenarios"]
# Issue 12: where IGMSR-A must be at least the best other estimator minus
# ADAPTIVE_SLACK points, per radar and axis (platform.toml is left out).
ADAPTIVE_SCENARIOS = ("paper", "constant", "step", "outliers", "async", "many", "fastdrift")
ADAPTIVE = "igmsr-a"
ADAPTIVE_SLACK = 0.3
ADAPTIVE_COST_FACTOR = 3.0


def _scenarios(given: Sequence[Path] | None) -> list[Path]:
    if given is not None:  # `--scenarios` with no file is an empty list: nothing to do
        return list(given)
    found = {p.stem: p for d in scenario_dirs() for p in sorted(d.glob("*.toml"))}
    return [found[n] for n in ORDER if n in found] + [p for n, p in found.items()
                                                      if n not in ORDER]


def _git() -> str:
    try:
        head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short=12", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--",
                                "src", "include", "tools/radsim", "scenarios"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return head + (" (with uncommitted changes in src/include/tools/radsim/scenarios)"
                       if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _lib_source() -> str:
    """'; library built from ...' when the library's build directory has a
    SOURCE_COMMIT file (a build of a clean `git archive` export), else ''."""
    from . import core

    p = Path(core.load().path).resolve().parents[1] / "SOURCE_COMMIT"
    try:
        return f"; the library was built from a clean export of commit {p.read_text().strip()}"
    except OSError:
        return ""


def _machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for ln in Path("/proc/cpuinfo").read_text().splitlines():
            if ln.startswith("model name"):
                cpu = ln.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    osname = platform.platform()
    try:
        for ln in Path("/etc/os-release").read_text().splitlines():
            if ln.startswith("PRETTY_NAME="):
                osname = ln.split("=", 1)[1].strip('"')
    except OSError:
        pass
    from . import core

    lib = core.load()
    return (f"{cpu}, {os.cpu_count()} CPUs visible, {osname}, Python "
            f"{platform.python_version()}, NumPy {np.__version__}, libradreg {lib.version} "
            f"({'float' if lib.is_float else 'double'} rr_real, {lib.path})")


def _acc(agg: dict[str, Any], kind: str) -> list[float]:
    return list(agg[kind]["accuracy"]["mean"])


def _fmt3(v: Sequence[float], d: int = 1) -> str:
    return " / ".join("n/a" if not math.isfinite(x) else f"{x:.{d}f}" for x in v)


def _ok(b: bool) -> str:
    return "met" if b else "**not met**"


def _best(agg: dict[str, Any]) -> str:
    """The estimator with the highest worst-axis accuracy."""
    return max(agg, key=lambda k: min(agg[k]["accuracy"]["mean"]))


def targets_section(res: dict[str, dict[int, dict[str, Any]]]) -> list[str]:
    out = ["## Targets", "",
           "| target | result | |", "|---|---|---|"]
    if "paper" in res:
        a = res["paper"][1]
        ig = _acc(a, "igmsr")
        out.append(f"| paper.toml: IGMSR at least the paper's 91.2 / 92.3 / 88.6 % | "
                   f"{_fmt3(ig, 2)} % | {_ok(all(x >= p for x, p in zip(ig, PAPER['igmsr'])))} |")
        b = _best(a)
        out.append(f"| paper.toml: our best estimator at least 95 % on every axis | "
                   f"{ev.LABELS[b]}: {_fmt3(_acc(a, b), 2)} % | {_ok(min(_acc(a, b)) >= 95.0)} |")
    if "constant" in res:
        a = res["constant"][1]
        for k in ("igmsr", _best(a)):
            acc = _acc(a, k)
            out.append(f"| constant.toml: {ev.LABELS[k]} at least 97 % on every axis | "
                       f"{_fmt3(acc, 2)} % | {_ok(min(acc) >= 97.0)} |")
            if k == "igmsr":
                r = a[k]["ratio_window"]["mean"]
                rf = a[k]["ratio_full"]["mean"]
                out.append(f"| constant.toml: IGMSR RMSE within 1.5 x the bound of its window "
                           f"({a[k]['crb_window_size']} pairs) | RMSE / CRB window "
                           f"{_fmt3(r, 2)}; RMSE / CRB full history {_fmt3(rf, 2)} | "
                           f"{_ok(max(r) <= 1.5)} |")
            if k == "igmsr" and _best(a) == "igmsr":
                break
    if "paper" in res and "outliers" in res:
        p, o = _acc(res["paper"][1], "igmsr"), _acc(res["outliers"][1], "igmsr")
        drop = [x - y for x, y in zip(p, o)]
        out.append(f"| IGMSR drops at most 2 points from paper.toml to outliers.toml | "
                   f"drop {_fmt3(drop, 2)} points | {_ok(max(drop) <= 2.0)} |")
    out += adaptive_targets(res)
    out.append("")
    return out


# ---- issue 13: the extended platform model (radsim.platform_eval) ----------

# (scenario, model groups, label) of the in-process runs with the model on.
PLATFORM_RUNS = (("platform", {"platform_site": 1.0}, "site offset"),
                 ("platform", None, "every extension"),
                 ("tilt", None, "every extension"),
                 ("clock", None, "every extension"),
                 ("paper", None, "every extension"),
                 ("radial", None, "every extension"))


def platform_runs(scenarios: Sequence[Path], seeds: Sequence[int], jobs: int, params: ev.Params,
                  duration_s: float | None) -> dict[tuple[str, str], dict[str, Any]]:
    """IGMSR with the extended model on, per PLATFORM_RUNS entry whose scenario
    is being reproduced: radsim.platform_eval.summary of the seeds."""
    from . import platform_eval as pe

    by_name = {p.stem: p for p in scenarios}
    out: dict[tuple[str, str], dict[str, Any]] = {}
    for name, groups, label in PLATFORM_RUNS:
        if name not in by_name:
            continue
        t0 = time.perf_counter()
        results = pe.evaluate_extended_seeds(by_name[name], seeds, pe.with_model(params, groups),
                                             jobs, duration_s)
        out[(name, label)] = pe.summary(results)
        print(f"{name} with the model ({label}): {len(results)} seeds in "
              f"{time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return out


def _param_txt(summ: dict[str, Any], names: Sequence[str]) -> str:
    """'site_x -200.0 m: error 5.3 m RMS (se 5.1), estimated 50/50; ...'"""
    from .platform_eval import display_unit

    n = summ["seeds"]
    parts = []
    for nm in names:
        p = summ["params"][nm]
        unit, k = display_unit(nm)
        txt = f"{nm} {p['truth'] * k:.3g} {unit}: estimated {p['estimated']}/{n}"
        if p["estimated"]:
            txt += (f", error {p['rms_error'] * k:.3g} {unit} RMS (reported se "
                    f"{p['mean_se'] * k:.3g})")
        if p["unobservable"]:
            txt += f", unobservable {p['unobservable']}/{n}"
        if p["zero"]:
            txt += f", consistent with 0 {p['zero']}/{n}"
        parts.append(txt)
    return "; ".join(parts)


def platform_rows(res: dict[str, dict[int, dict[str, Any]]],
                  ext: dict[tuple[str, str], dict[str, Any]]) -> list[str]:
    """The issue-13 rows of the Targets table (radar 1 of each scenario)."""
    out: list[str] = []
    for (name, label), summ in ext.items():
        acc = summ["accuracy"]
        plain = _acc(res[name][1], "igmsr") if name in res else [math.nan] * 3
        beside = f"model {_fmt3(acc, 2)} %; plain IGMSR {_fmt3(plain, 2)} %"
        if name in ("platform", "tilt", "clock"):
            names = {"platform": ("site_x", "site_y", "site_z"), "tilt": ("pitch", "roll"),
                     "clock": ("clock",)}[name]
            out.append(f"| {name}.toml: IGMSR with the extended model ({label}) at least 93 % "
                       f"on every axis | {beside}; {_param_txt(summ, names)} | "
                       f"{_ok(min(acc) >= 93.0)} |")
        elif name == "paper":
            loss = [p - a for p, a in zip(plain, acc)]
            out.append(f"| paper.toml with every extension on: no axis loses more than 0.2 "
                       f"points against the plain estimator | {beside}; loss {_fmt3(loss, 2)} "
                       f"points | {_ok(max(loss) <= 0.2)} |")
        elif name == "radial":
            loss = [p - a for p, a in zip(plain, acc)]
            hid = summ["params"]["site_y"]
            n = summ["seeds"]
            out.append(f"| radial.toml with every extension on: no axis loses more than 0.3 "
                       f"points, the hidden (north) site offset reported unobservable | "
                       f"{beside}; loss {_fmt3(loss, 2)} points; site_y unobservable in "
                       f"{hid['unobservable']}/{n} seeds; "
                       f"{_param_txt(summ, ('site_x', 'site_z', 'pitch', 'roll', 'clock'))} | "
                       f"{_ok(max(loss) <= 0.3 and hid['unobservable'] == n)} |")
    return out


def _at_least(x: float, y: float) -> bool:
    """x >= y at the 0.01 point the rows print, for the head-to-head rows (two
    estimators on the same samples), so that a row never says "not met"
    between two figures it shows equal: on fastdrift.toml IGMSR-A's weight is
    all on CVKF and their means agree to 1e-5 point. The absolute thresholds
    (98 %) are compared exactly and print the lowest value to 0.001."""
    return round(x, 2) >= round(y, 2)


def _versus_best(a: dict[str, Any], others: Sequence[str], key: str
                 ) -> tuple[list[float], list[float], list[str]]:
    """IGMSR-A's mean `key` accuracy per axis, the best other's and its kind."""
    best_k = [max(others, key=lambda k, i=i: a[k][key]["mean"][i]) for i in range(3)]
    return (list(a[ADAPTIVE][key]["mean"]), [a[k][key]["mean"][i] for i, k in enumerate(best_k)],
            best_k)


def _common_from(a: dict[str, Any]) -> str:
    """When the common steps start: the mean over seeds of the last first-window time."""
    t = a[ADAPTIVE]["common_from_s"]["mean"][0]
    return f"{t:.0f} s" if math.isfinite(t) else "never"


def adaptive_targets(res: dict[str, dict[int, dict[str, Any]]],
                     cost: dict[str, float] | None = None) -> list[str]:
    """The rows of issue 12's targets for IGMSR-A (skipped when it was not run)."""
    out: list[str] = []
    lab = ev.LABELS[ADAPTIVE]
    for name in ADAPTIVE_SCENARIOS:
        for rid, a in sorted(res.get(name, {}).items()):
            if ADAPTIVE not in a:
                continue
            others = [k for k in a if k != ADAPTIVE]
            if not others:
                continue
            mine, best, best_k = _versus_best(a, others, "accuracy_common")
            own, own_best, own_k = _versus_best(a, others, "accuracy")
            ok = all(_at_least(m, b - ADAPTIVE_SLACK) for m, b in zip(mine, best))
            out.append(f"| {name}.toml, radar {rid}: {lab} at least the best other estimator "
                       f"minus {ADAPTIVE_SLACK} points on every axis (common steps, from "
                       f"{_common_from(a)}) | {lab} {_fmt3(mine, 2)} %; best other "
                       + " / ".join(f"{b:.2f} ({ev.LABELS[k]})" for b, k in zip(best, best_k))
                       + f" % (each from its own first window: {lab} {_fmt3(own, 2)}; best "
                       + " / ".join(f"{b:.2f} ({ev.LABELS[k]})" for b, k in zip(own_best, own_k))
                       + f") | {_ok(ok)} |")
    if ADAPTIVE in res.get("constant", {}).get(1, {}):
        acc = _acc(res["constant"][1], ADAPTIVE)
        out.append(f"| constant.toml: {lab} at least 98.0 % on every axis | {_fmt3(acc, 2)} % "
                   f"(lowest {min(acc):.3f}) | {_ok(min(acc) >= 98.0)} |")
    fd = res.get("fastdrift", {})
    for rid, a in sorted(fd.items()):
        if ADAPTIVE in a and "cvkf" in a:
            mine, cv = a[ADAPTIVE]["accuracy_common"]["mean"], a["cvkf"]["accuracy_common"]["mean"]
            out.append(f"| fastdrift.toml, radar {rid}: {lab} at least CVKF on every axis "
                       f"(common steps, from {_common_from(a)}) | "
                       f"{lab} {_fmt3(mine, 2)} %; CVKF {_fmt3(cv, 2)} % (each from its own "
                       f"first window: {_fmt3(_acc(a, ADAPTIVE), 2)}; "
                       f"{_fmt3(_acc(a, 'cvkf'), 2)}) | "
                       f"{_ok(all(_at_least(m, c) for m, c in zip(mine, cv)))} |")
    if ADAPTIVE in res.get("paper", {}).get(1, {}) and ADAPTIVE in res.get("outliers", {}).get(1, {}):
        p, o = _acc(res["paper"][1], ADAPTIVE), _acc(res["outliers"][1], ADAPTIVE)
        drop = [x - y for x, y in zip(p, o)]
        out.append(f"| {lab} on outliers.toml within {ADAPTIVE_SLACK} points of its paper.toml "
                   f"figure | drop {_fmt3(drop, 2)} points | {_ok(max(drop) <= ADAPTIVE_SLACK)} |")
    if any(ADAPTIVE in a for r in res.values() for a in r.values()):
        if cost is None:
            cost = bench_cost()
        if "error" in cost:
            out.append(f"| {lab} worst-case update at most {ADAPTIVE_COST_FACTOR:g} x IGMSR's "
                       f"worst case at W = 128 | not measured: {cost['error']} | **not met** |")
        else:
            ratio = cost["adaptive_ns"] / cost["igmsr_ns"]
            out.append(f"| {lab} worst-case update at most {ADAPTIVE_COST_FACTOR:g} x IGMSR's "
                       f"worst case at W = 128 (K = 10; bench_core, same run, medians) | "
                       f"{cost['adaptive_ns']:.0f} ns vs {cost['igmsr_ns']:.0f} ns: "
                       f"{ratio:.2f} x ({cost['real']}, {cost['binary']}) | "
                       f"{_ok(ratio <= ADAPTIVE_COST_FACTOR)} |")
    return out


def bench_cost(runs: int = 1001) -> dict[str, Any]:
    """IGMSR-A's and IGMSR's worst-case push (medians, one bench_core run of the
    build the library comes from): {"adaptive_ns", "igmsr_ns", "real", "binary"}
    or {"error": why}."""
    import json

    from . import core

    binary = Path(core.load().path).resolve().parents[1] / "bench" / "bench_core"
    if not binary.exists():
        return {"error": f"{binary} not built"}
    try:
        text = subprocess.run([str(binary), "--runs", str(runs)], capture_output=True, text=True,
                              check=True, timeout=600).stdout
    except (OSError, subprocess.SubprocessError) as e:
        return {"error": f"{binary}: {e}"}
    recs = [json.loads(ln) for ln in text.splitlines() if ln.startswith("{")]
    ig = [r for r in recs if r.get("bench") == "igmsr_push" and r.get("window") == 128
          and r.get("iterations") == 10 and r.get("case") == "worst"]
    ad = [r for r in recs if r.get("bench") == "igmsra_push"]
    if not ig or not ad:
        return {"error": f"{binary} printed no igmsr / igmsra rows"}
    return {"adaptive_ns": max(float(r["median_ns"]) for r in ad),
            "igmsr_ns": float(ig[0]["median_ns"]), "real": ig[0]["real"],
            "binary": os.path.relpath(binary, REPO)}


def paper_section(res: dict[str, dict[int, dict[str, Any]]], msr_window: int,
                  pairs_per_s: float) -> list[str]:
    if "paper" not in res:
        return []
    a = res["paper"][1]
    msr_min = msr_window / pairs_per_s / 60.0 if pairs_per_s > 0 else math.nan
    ig, ms = _acc(a, "igmsr"), _acc(a, "msr")
    lines = ["## Against the paper's Table 1", "",
             "| Algorithm | paper: range / azimuth / elevation % | here (paper.toml, mean over "
             "seeds) % |", "|---|---|---|",
             f"| IGMSR | 91.2 / 92.3 / 88.6 | {_fmt3(ig)} |",
             f"| MSR | 70.5 / 71.3 / 64.1 | {_fmt3(ms)} |", ""]
    dig = [x - p for x, p in zip(ig, PAPER["igmsr"])]
    dms = [x - p for x, p in zip(ms, PAPER["msr"])]
    lines += [
        f"Differences from the paper's figures (here minus paper, points): IGMSR "
        f"{_fmt3(dig)}, MSR {_fmt3(dms)}. "
        + ("The ordering is the paper's: IGMSR ahead of MSR on every axis. "
           if all(x > y for x, y in zip(ig, ms)) else
           "The ordering differs from the paper's on at least one axis. ")
        + "The levels cannot be expected to match, because the paper does not give what "
          "they depend on:",
        "",
        "- **The bias laws.** The paper says only that the biases change slowly; "
        "paper.toml's sums of 20- to 60-minute sinusoids and a drift are our choice "
        "(docs/scenarios.md). An estimator's lag error is the drift rate times its memory, "
        "so the accuracy of every estimator, and MSR's most of all, scales with how fast "
        "the chosen law moves relative to its size.",
        f"- **MSR's memory.** The paper's MSR weighs every sample since the start equally; "
        f"ours does the same up to its buffer of {msr_window} samples (the library default, "
        f"RR_MSR_MAX_WINDOW; about {msr_min:.0f} minutes of pairs here at "
        f"{pairs_per_s:.2f} pairs/s), after which it is a sliding window of that size. When "
        f"the run is longer than that, the shorter memory at the end helps MSR a little "
        f"against the paper's version.",
        "- **The parameters.** W, K, lambda, kappa and the bandwidth are not in the paper; "
        "the library defaults (include/radreg/igmsr.h and the other estimators' headers, "
        "as built) are used for every number here unless the parameters line above says "
        "otherwise (see the tuning section for what the training seeds prefer).",
        "- **The samples.** Our bias samples are exact (the main radar's point re-expressed "
        "in radar 1's spherical coordinates), not the first-order eq. 11, and the two "
        "radars' plots are aligned in time by interpolating the main track; the paper does "
        "not say how it pairs asynchronous plots.",
        "- **The accuracy average.** We average 100 (1 - |error| / |bias|), floored at 0, "
        "over the truth grid (every 0.5 s) from the first full window; the paper's exact "
        "averaging is not stated. Both variants (from the first full window, from the "
        "first estimate) are in the tables and differ little.",
        "",
    ]
    return lines


def reproduce(scenarios: Sequence[Path], seeds: Sequence[int], jobs: int, out: Path,
              fig_dir: Path, params: ev.Params, duration_s: float | None, argv: Sequence[str],
              tuning: Path | None = None) -> dict[str, Any]:
    t_all = time.perf_counter()
    commit = _git()
    msr_window, pairs_per_s = 0, 0.0
    res: dict[str, dict[int, dict[str, Any]]] = {}
    sections: list[str] = []
    timing: list[str] = []
    for path in scenarios:
        from .scenario import load_scenario

        sc = load_scenario(path)
        t0 = time.perf_counter()
        spec = ev.EvalSpec(path, ev.KINDS, params, duration_s)
        results = ev.evaluate_seeds(spec, seeds, jobs, series_seed=seeds[0])
        wall = time.perf_counter() - t0
        agg = ev.aggregate(results)
        res[sc.name] = agg
        if sc.name == "paper" and 1 in agg:
            msr_window = int(agg[1]["msr"].get("capacity") or 0)
            pairs_per_s = float(agg[1]["igmsr"]["samples"]["mean"][0]) / float(
                duration_s if duration_s is not None else sc.duration_s)
        r0 = next(r for r in results if r.series is not None)
        assert r0.series is not None and r0.truth_t_s is not None and r0.truth_rel is not None
        pngs = figures(r0.series, r0.truth_t_s, r0.truth_rel, sc.mission_start_us, fig_dir,
                       sc.name, f"{sc.name}, seed {r0.seed}")
        per = {k: float(np.mean([r.timing_s[k] for r in results]))
               for k in ("simulate", "pairing", "estimators", "scoring", "total")}
        plots = float(np.mean([r.counts["plots"] for r in results]))
        timing.append(f"| {sc.name} | {len(results)} | {plots:.0f} | {per['simulate']:.2f} | "
                      f"{per['pairing']:.2f} | {per['estimators']:.2f} | {per['scoring']:.2f} "
                      f"| {per['total']:.2f} | {wall:.1f} |")
        dur = duration_s if duration_s is not None else sc.duration_s
        sections += [f"### {sc.name}.toml", "", f"{sc.description} ({dur:g} s per run).", "",
                     tables(agg, sc.name), ""]
        rel = os.path.relpath(fig_dir, out.parent)
        sections += [f"Seed {r0.seed}, estimate and truth over time (one line per "
                     f"algorithm):", ""]
        sections += [f"![{p.stem}]({rel}/{p.name})" for p in pngs]
        sections.append("")
        errs = error_figures(mean_error_curves([r.curves for r in results
                                                if r.curves is not None]),
                             fig_dir, sc.name, sc.name)
        sections += [f"Estimation error against time, mean over the {len(results)} seeds, "
                     f"with the ±2σ band of the Cramér-Rao bound (window of IGMSR's W pairs; "
                     f"SVG beside each PNG):", ""]
        sections += [f"![{p.stem}]({rel}/{p.name})" for p in errs]
        sections.append("")
        print(f"{sc.name}: {len(results)} seeds in {wall:.1f} s", file=sys.stderr)
    ext = platform_runs(scenarios, seeds, jobs, params, duration_s)
    total = time.perf_counter() - t_all
    cmd = "radsim " + " ".join(shlex.quote(x) for x in argv)
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    seeds_txt = (f"{seeds[0]}..{seeds[-1]} ({len(seeds)} seeds)"
                 if list(seeds) == list(range(seeds[0], seeds[0] + len(seeds)))
                 else ", ".join(map(str, seeds)))
    ptxt = ", ".join(f"{k}.{kk}={v:g}" for k, d in params.items() for kk, v in d.items())
    doc = [
        "# Results: the estimators on every scenario",
        "",
        "Generated; do not edit by hand. Regenerate with",
        "",
        "```sh",
        f".venv/bin/{cmd}",
        "```",
        "",
        f"- date: {now}",
        f"- commit: {commit} (the checkout, at the start of the run)" + _lib_source(),
        f"- machine: {_machine()}",
        f"- seeds: {seeds_txt} for every scenario (the scenario files' own seeds are not used; "
        f"tuning uses seeds 1000 and up, never these)",
        f"- parameters: {ptxt or 'the library defaults (no --param)'}",
        "- duration: " + (f"{duration_s:g} s (overridden with --duration)" if duration_s
                          else "each scenario file's duration_s"),
        f"- wall time: {total:.0f} s for everything",
        "",
        "Metrics, the Cramér-Rao bound and the conventions (when scoring starts, the "
        "convergence band) are defined in [metrics.md](metrics.md). In short: accuracy = "
        "mean over the truth grid (0.5 s) of max(0, 100 (1 - |b_est - b| / |b|)), time steps "
        "with |b| below the detection noise left out, from the moment the estimator's first "
        "window is full (and, in the last column, from its first estimate); bias removed = "
        "100 (1 - RMS error / RMS bias); RMSE / CRB = RMSE over the RMS of the bound (window: "
        "the newest W = IGMSR's window pairs; full: every pair so far); convergence = first "
        "time after which every axis stays within max(5 sigma_CRB(W), 10 % of |b|) until the "
        "next change of the bias or the end. Every estimator sees the identical samples. "
        "Mean ± standard deviation over the seeds; 'never (k/N)' counts the seeds that "
        "converged.",
        "",
    ]
    doc += targets_section(res)
    if ext:  # issue 13's rows, appended to the Targets table
        doc[-1:-1] = platform_rows(res, ext)
    doc += paper_section(res, msr_window, pairs_per_s)
    doc += ["## Per scenario", ""] + sections
    doc += ["## Timing", "",
            f"Per seed (one process), mean over the seeds, seconds; wall = the whole scenario "
            f"with {jobs} worker process(es).", "",
            f"| scenario | seeds | plots | simulate | pairing | {len(ev.KINDS)} estimators | "
            "scoring | total "
            "| wall |", "|---|---|---|---|---|---|---|---|---|"] + timing + [""]
    if tuning is not None:
        doc += ["## Tuning (training seeds, not the seeds above)", "",
                tuning.read_text(encoding="utf-8").strip(), ""]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(doc) + "\n", encoding="utf-8")
    return res


def reproduce_main(a: argparse.Namespace) -> int:
    prog = "radsim reproduce"
    try:
        params = ev.parse_params(a.param)
    except ValueError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 2
    if a.seeds < 1:
        print(f"{prog}: --seeds must be >= 1", file=sys.stderr)
        return 2
    scenarios = _scenarios(a.scenarios)
    if not scenarios:
        print(f"{prog}: nothing to do: no scenarios given (--scenarios) and no *.toml in "
              f"{', '.join(str(d) for d in scenario_dirs())}", file=sys.stderr)
        return 2
    missing = [str(p) for p in scenarios if not p.is_file()]
    if missing:
        print(f"{prog}: no such scenario: {', '.join(missing)}", file=sys.stderr)
        return 2
    out = a.out if a.out is not None else (CHECKOUT / "docs" / "results.md" if CHECKOUT
                                           else Path("results.md"))
    fig = a.figures if a.figures is not None else out.parent / "figures"
    jobs = a.jobs if a.jobs is not None else ev.default_jobs()
    argv = ["reproduce"] + sys.argv[2:] if len(sys.argv) > 1 and sys.argv[1] == "reproduce" \
        else ["reproduce", "--seeds", str(a.seeds), "--jobs", str(jobs)]
    t0 = time.perf_counter()
    try:
        from .report import check_plotting

        check_plotting()
    except RuntimeError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 2
    reproduce(scenarios, list(range(a.seeds)), jobs, out, fig, params,
              a.duration, argv, a.tuning)
    print(f"wrote {out} and its figures in {fig} in {time.perf_counter() - t0:.0f} s")
    return 0
