#!/usr/bin/env python3
"""Core benchmark driver: runs bench_core of one or more builds (e.g. double
and float), times the NumPy reference IGMSR update (radsim.reference) on the
identical samples, start points and iteration counts, and prints JSON lines:
the C lines as bench_core printed them, then one "numpy_reference" line and
one "c_vs_numpy" line (ratio = NumPy median / C median, same run) per
(window, iterations, case, real).

    .venv/bin/python bench/bench_core.py BUILD_DIR [BUILD_DIR ...] [--runs N] [--markdown FILE]

With --markdown, also writes the tables of docs/benchmarks.md (tools/bench.sh
does all of it).
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from radsim.reference import igmsr_iterate

NOISE = np.array([141.42, 0.0074, 0.0074])
H = 2.0 * NOISE  # the default bandwidth: RR_IGMSR_DEFAULT_BANDWIDTH_SCALE * noise
LAMBDA, KAPPA = 0.9, 0.1  # rr_igmsr_config_default, which bench_core uses


def time_numpy(csv: Path, window: int) -> tuple[float, int]:
    """Median time of the reference update on each timed sample, running
    exactly as many iterations as the C core did there (identical work)."""
    data = np.genfromtxt(csv, delimiter=",", names=True)
    t = data["t_us"].astype(np.int64)
    x = np.stack([data["r"], data["az"], data["el"]], axis=1)
    timings = []
    for i in np.flatnonzero(data["timed"] == 1):
        lo = max(0, i - window + 1)
        x0 = np.array([data["x_r"][i], data["x_az"][i], data["x_el"][i]])
        t0 = time.perf_counter_ns()
        dt = (t[i] - t[lo:i + 1]) * 1e-6  # the weights, once per update, as in C
        logw = KAPPA * np.log(LAMBDA) * dt
        _, iters = igmsr_iterate(x[lo:i + 1], logw, x0, H, int(data["iterations"][i]), -1.0)
        timings.append(time.perf_counter_ns() - t0)
    return float(np.median(timings)), len(timings)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


TARGET_BEGIN = "<!-- on-target section: bench/bench_target.py -->"


def markdown(records: list[dict], command: str, repeat: int) -> str:
    out = ["# Benchmarks of the core", "",
           f"Produced by `{command}` on {datetime.date.today().isoformat()}, "
           f"{cpu_model()}, kernel ISA clone used: "
           f"{next((r['isa'] for r in records if 'isa' in r), '?')}. Each figure is the median, "
           f"over {repeat} runs, of the median of "
           f"{next((r['runs'] for r in records if 'runs' in r), '?')} timed calls; the "
           "machine is shared, so compare rows of one run, not runs of different days.", "",
           "## One IGMSR update (push), against the NumPy reference on identical work", "",
           "Worst case: all K iterations run (the tolerance is never met). Typical: a warm-started "
           "update of a steady stream with the default tolerance. The NumPy reference "
           "(`tools/radsim/reference.py`) runs the same number of iterations from the same start "
           "on the same window, weights included; ratio = NumPy median / C median, same run.", "",
           "| real | W | K | case | C median ns | C p90 ns | NumPy median ns | ratio |",
           "|---|---|---|---|---|---|---|---|"]
    c = {(r["real"], r["window"], r["iterations"], r["case"]): r for r in records
         if r["bench"] == "igmsr_push"}
    for r in records:
        if r["bench"] != "c_vs_numpy":
            continue
        cr = c[(r["real"], r["window"], r["iterations"], r["case"])]
        out.append(f"| {r['real']} | {r['window']} | {r['iterations']} | {r['case']} | "
                   f"{cr['median_ns']:.0f} | {cr['p90_ns']:.0f} | {r['numpy_median_ns']:.0f} | "
                   f"{r['ratio']:.1f} |")
    plain = {r["real"]: r for r in records if r["bench"] == "plain_libm_update"}
    worst = {r["real"]: r for r in records if r["bench"] == "igmsr_push" and r["window"] == 128
             and r["iterations"] == 10 and r["case"] == "worst"}
    if plain and worst:
        out += ["", "For scale, the same worst-case update at W = 128, K = 10 written as a plain "
                "loop with libm's `exp()` (`plain_libm_update` below, in bench/bench_core.c): " +
                "; ".join(f"{p} {plain[p]['median_ns']:.0f} ns, the library "
                          f"{plain[p]['median_ns'] / worst[p]['median_ns']:.1f} times faster"
                          for p in sorted(plain) if p in worst) + "."]
    out += ["", "## Other estimators and the pairing engine", "",
            "| bench | real | W | K | case | median ns | p90 ns |", "|---|---|---|---|---|---|---|"]
    for r in records:
        if r["bench"] in ("plain_libm_update", "igmsrt_push", "msr_push", "ls_push", "kf_push",
                          "cvkf_push", "igmsra_push", "pairing_push", "pairing_push_platform", "platform_update",
                          "platform_correct_sample"):
            out.append(f"| {r['bench']} | {r['real']} | {r.get('window', '-')} | "
                       f"{r.get('iterations', '-')} | "
                       f"{r['case']} | {r['median_ns']:.0f} | {r['p90_ns']:.0f} |")
    ada: dict[str, dict] = {}
    for r in records:  # IGMSR-A's worst: the slowest of its typical, worst and restart pushes
        if r["bench"] == "igmsra_push" and (r["real"] not in ada or
                                            r["median_ns"] > ada[r["real"]]["median_ns"]):
            ada[r["real"]] = r
    if ada and worst:
        out += ["", "IGMSR-A's worst case (the slowest of its rows: a typical push, the worst "
                "case with its IGMSR member at 10 iterations, and a restart; the ensemble's "
                "members included) against IGMSR's worst "
                "case at W = 128, K = 10, same run (target: at most 3 times): " +
                "; ".join(f"{p} {ada[p]['median_ns']:.0f} ns, "
                          f"{ada[p]['median_ns'] / worst[p]['median_ns']:.2f} times"
                          for p in sorted(ada) if p in worst) + "."]
    out += ["", "## State sizes of these builds (bytes)", "", "| real | W max | rr_igmsr | "
            "rr_estimator | rr_pairing |", "|---|---|---|---|---|"]
    for r in records:
        if r["bench"] == "sizeof":
            out.append(f"| {r['real']} | {r['igmsr_max_window']} | {r['rr_igmsr']} | "
                       f"{r['rr_estimator']} | {r['rr_pairing']} |")
    return "\n".join(out) + "\n"


def median_records(runs: list[list[dict]]) -> list[dict]:
    """Line by line, the median over repeated runs of every timing field
    (medians of medians: one slow run on a shared machine moves nothing)."""
    out = []
    for lines in zip(*runs):
        rec = dict(lines[0])
        for key in ("median_ns", "p90_ns"):
            if key in rec:
                rec[key] = float(np.median([ln[key] for ln in lines]))
        rec["repeats"] = len(lines)
        out.append(rec)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("builds", nargs="+", type=Path)
    ap.add_argument("--runs", type=int, default=2001, help="timed calls per row and run")
    ap.add_argument("--repeat", type=int, default=5,
                    help="runs of bench_core (and of the NumPy timing) per build; the "
                         "tables report the median of their medians (default 5)")
    ap.add_argument("--markdown", type=Path, help="also write the Markdown tables here")
    args = ap.parse_args()
    records: list[dict] = []
    for build in args.builds:
        exe = build / "bench" / "bench_core"
        runs: list[list[dict]] = []
        numpy_med: dict[tuple[int, int, str], list[float]] = {}
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as tmp:
                out = subprocess.run([str(exe), "--runs", str(args.runs), "--dump", tmp],
                                     check=True, capture_output=True, text=True).stdout
                lines = [json.loads(ln) for ln in out.splitlines()]
                runs.append(lines)
                for rec in lines:
                    if rec["bench"] == "igmsr_push":
                        w, k, case = rec["window"], rec["iterations"], rec["case"]
                        csv = Path(tmp) / f"igmsr_w{w}_k{k}_{case}.csv"
                        numpy_med.setdefault((w, k, case), []).append(time_numpy(csv, w)[0])
        for rec in median_records(runs):
            print(json.dumps(rec), flush=True)
            records.append(rec)
            if rec["bench"] != "igmsr_push":
                continue
            w, k, case = rec["window"], rec["iterations"], rec["case"]
            med = float(np.median(numpy_med[(w, k, case)]))
            print(json.dumps({"bench": "numpy_reference", "window": w, "iterations": k,
                              "real": "double", "case": case, "median_ns": round(med, 1),
                              "repeats": args.repeat, "numpy": np.__version__}), flush=True)
            ratio = {"bench": "c_vs_numpy", "window": w, "iterations": k,
                     "real": rec["real"], "case": case, "median_ns": rec["median_ns"],
                     "numpy_median_ns": round(med, 1),
                     "ratio": round(med / rec["median_ns"], 1)}
            records.append(ratio)
            print(json.dumps(ratio), flush=True)
    if args.markdown:
        # The on-target section (bench/bench_target.py) is another command's:
        # keep it as it is.
        kept = ""
        if args.markdown.exists():
            text = args.markdown.read_text()
            if TARGET_BEGIN in text:
                kept = "\n" + text[text.index(TARGET_BEGIN):]
        args.markdown.write_text(markdown(records, "tools/bench.sh", args.repeat) + kept)
        print(f"wrote {args.markdown}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
