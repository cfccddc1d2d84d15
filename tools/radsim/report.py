"""Tables (Markdown, also printed to stdout) and figures (PNG) of evaluation
results: the paper's Table 1 shape and Figures 2 to 4."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .evaluate import KINDS, LABELS, Series

DEG = 180.0 / math.pi
AXIS_LABEL = ("range", "azimuth", "elevation")
AXIS_UNIT = ("m", "deg", "deg")
AXIS_SCALE = (1.0, DEG, DEG)


def _pm(stat: Mapping[str, list[float]], i: int, digits: int, scale: float = 1.0,
        seeds: int | None = None) -> str:
    m, s, n = stat["mean"][i], stat["std"][i], stat["n"][i]
    if n == 0 or not math.isfinite(m):
        return "n/a" if seeds is None else f"never (0/{seeds})"
    txt = f"{m * scale:.{digits}f}"
    if math.isfinite(s):
        txt += f" ± {s * scale:.{digits}f}"
    if seeds is not None and n < seeds:
        txt += f" ({int(n)}/{seeds})"
    return txt


def _triple(stat: Mapping[str, list[float]], digits: int) -> str:
    cells = []
    for i in range(3):
        m = stat["mean"][i]
        cells.append("n/a" if stat["n"][i] == 0 or not math.isfinite(m) else f"{m:.{digits}f}")
    return " / ".join(cells)


def _order(kinds: Sequence[str]) -> list[str]:
    return [k for k in KINDS if k in kinds]


def accuracy_table(agg: Mapping[str, Mapping[str, Any]]) -> str:
    """The paper's Table 1 shape: accuracy per axis, mean ± std over seeds,
    from the first full window, and from the first estimate."""
    lines = ["| Algorithm | Range % | Azimuth % | Elevation % | from the first estimate: "
             "range / azimuth / elevation % |",
             "|---|---|---|---|---|"]
    for k in _order(list(agg)):
        a = agg[k]
        lines.append(f"| {LABELS[k]} | {_pm(a['accuracy'], 0, 1)} | {_pm(a['accuracy'], 1, 1)} | "
                     f"{_pm(a['accuracy'], 2, 1)} | {_triple(a['accuracy_start'], 1)} |")
    return "\n".join(lines)


def error_table(agg: Mapping[str, Mapping[str, Any]]) -> str:
    """Bias removed, RMSE, RMSE over the bounds and convergence times."""
    any_k = next(iter(agg.values()))
    steps = any_k["changes_s"]
    head = ("| Algorithm | Samples (min) | Bias removed % (r / az / el) | RMSE range m | RMSE azimuth deg "
            "| RMSE elevation deg | RMSE / CRB window (r / az / el) | RMSE / CRB full "
            "(r / az / el) | Convergence s |")
    sep = "|---|---|---|---|---|---|---|---|---|"
    for t in steps:
        head += f" after the change at {t:g} s |"
        sep += "---|"
    lines = [head, sep]
    for k in _order(list(agg)):
        a = agg[k]
        n = a["seeds"]
        row = (f"| {LABELS[k]} | {a['samples']['mean'][0]:.0f} ({a['samples_min']:.0f}) | "
               f"{_triple(a['removed'], 1)} | {_pm(a['rmse'], 0, 1)} | "
               f"{_pm(a['rmse'], 1, 4, DEG)} | {_pm(a['rmse'], 2, 4, DEG)} | "
               f"{_triple(a['ratio_window'], 2)} | {_triple(a['ratio_full'], 2)} | "
               f"{_pm(a['conv_start'], 0, 0, seeds=n)} |")
        for st in a["conv_steps"]:
            row += f" {_pm(st, 0, 0, seeds=n)} |"
        lines.append(row)
    return "\n".join(lines)


def bound_line(agg: Mapping[str, Mapping[str, Any]]) -> str:
    """The bounds themselves (the same for every estimator: one set of pairs)."""
    a = agg.get("igmsr") or next(iter(agg.values()))
    w, f = a["crb_window"]["mean"], a["crb_full"]["mean"]
    return (f"Cramér-Rao bound, RMS over the scored time steps, mean over seeds: window of "
            f"{a['crb_window_size']} pairs {w[0]:.1f} m, {w[1] * DEG:.4f} deg, "
            f"{w[2] * DEG:.4f} deg; full history {f[0]:.2f} m, {f[1] * DEG:.5f} deg, "
            f"{f[2] * DEG:.5f} deg.")


def tables(agg: Mapping[int, Mapping[str, Mapping[str, Any]]], title: str) -> str:
    """Both tables for every registered radar, as Markdown."""
    out = []
    for rid, by_kind in agg.items():
        seeds = next(iter(by_kind.values()))["seeds"]
        out.append(f"**{title}, radar {rid} relative to the main radar, {seeds} seed(s)**")
        out.append("")
        out.append(accuracy_table(by_kind))
        out.append("")
        out.append(error_table(by_kind))
        out.append("")
        out.append(bound_line(by_kind))
        out.append("")
    return "\n".join(out)


def figures(series: Mapping[int, Mapping[str, Series]], t_s: np.ndarray,
            truth: Mapping[int, np.ndarray], start_us: int, out_dir: Path, stem: str,
            title: str, dpi: int = 100) -> list[Path]:
    """One PNG per registered radar and axis: truth and every estimator's
    estimate over time (as the paper's Figures 2 to 4)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    colors = {"igmsr": "tab:red", "msr": "tab:blue", "ls": "tab:green", "rls": "tab:olive",
              "kf": "tab:purple", "igmsr-t": "tab:orange", "cvkf": "tab:cyan",
              "igmsr-a": "tab:brown"}
    for rid, by_kind in series.items():
        for a in range(3):
            fig, ax = plt.subplots(figsize=(7.0, 3.4))
            ax.plot(t_s / 60.0, truth[rid][:, a] * AXIS_SCALE[a], color="black", lw=2.0,
                    label="truth")
            for k in _order(list(by_kind)):
                s = by_kind[k]
                if s.t_us.size == 0:
                    continue
                ax.plot((s.t_us - start_us) * 1e-6 / 60.0, s.x[:, a] * AXIS_SCALE[a],
                        color=colors.get(k), lw=0.9, drawstyle="steps-post", label=LABELS[k])
            ax.set_xlabel("time (min)")
            ax.set_ylabel(f"relative {AXIS_LABEL[a]} bias ({AXIS_UNIT[a]})")
            ax.set_title(f"{title}: radar {rid}, {AXIS_LABEL[a]}", fontsize=10)
            lo, hi = np.nanmin(truth[rid][:, a]), np.nanmax(truth[rid][:, a])
            pad = max(0.6 * (hi - lo), 0.5 * max(abs(lo), abs(hi)))
            ax.set_ylim((lo - pad) * AXIS_SCALE[a], (hi + pad) * AXIS_SCALE[a])
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, ncol=4, loc="best")
            fig.tight_layout()
            p = out_dir / f"{stem}_r{rid}_{AXIS_LABEL[a]}.png"
            fig.savefig(p, dpi=dpi)
            plt.close(fig)
            paths.append(p)
    return paths
