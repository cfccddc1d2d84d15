"""`radsim summary DIR...`: the figures of simulated runs, read back from their
files (scenario.json, truth.csv, plots.csv), as Markdown tables. The numbers in
docs/scenarios.md are printed by this command."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np


def _load(out: Path) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    sj = json.loads((out / "scenario.json").read_text())
    truth = np.genfromtxt(out / sj["files"]["truth_csv"], delimiter=",", names=True)
    plots = np.atleast_1d(np.genfromtxt(out / sj["files"]["plots_csv"], delimiter=",",
                                        names=True, dtype=None, encoding="ascii"))
    return sj, np.atleast_1d(truth), plots


def summarize(dirs: list[Path]) -> str:
    runs = [(d, *_load(d)) for d in dirs]
    lines = ["| run | seed | duration s | frames | plots per radar | tracks per radar "
             "| outliers | target range km (min..max over radars) |",
             "|---|---|---|---|---|---|---|---|"]
    for d, sj, truth, plots in runs:
        c = sj["counts"]
        per = ", ".join(f"r{k}: {v}" for k, v in c["plots_per_radar"].items())
        trk = ", ".join(f"r{k}: {v}" for k, v in c["tracks_per_radar"].items())
        lo, hi = math.inf, 0.0
        for tg in sj["targets"]:
            i = tg["index"]
            alive = truth[f"target{i}_exists"] > 0
            p = np.stack([truth[f"target{i}_{a}_m"] for a in "xyz"], axis=1)[alive]
            for r in sj["radars"]:
                rng = np.linalg.norm(p - np.asarray(r["site_true_m"]), axis=1)
                if rng.size:
                    lo, hi = min(lo, rng.min()), max(hi, rng.max())
        lines.append(f"| {sj['name']} | {sj['seed']} | {sj['duration_s']:g} | {c['frames']} "
                     f"| {per} | {trk} | {c['outliers']} ({c['outliers'] / max(c['plots'], 1):.1%}) "
                     f"| {lo / 1000:.1f} .. {hi / 1000:.1f} |")
    lines += ["", "| run | radar | relative range bias m | relative azimuth bias deg "
              "| relative elevation bias deg |", "|---|---|---|---|---|"]
    for d, sj, truth, plots in runs:
        for r in sj["radars"]:
            if r["id"] == sj["main_radar"]:
                continue
            cells = []
            for ax, k in (("range_m", 1.0), ("azimuth_rad", 180 / math.pi),
                          ("elevation_rad", 180 / math.pi)):
                v = truth[f"relbias_r{r['id']}_{ax}"] * k
                nd = 1 if ax == "range_m" else 3
                cells.append(f"{v.min():.{nd}f} .. {v.max():.{nd}f}")
            lines.append(f"| {sj['name']} | {r['id']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
