"""The extended platform model as regd published it (Platform_R<n> pages,
PROTOCOL.md section 5.1), for `radsim evaluate --from-log`: a table of each
radar's newest page per parameter, the pages as JSON rows, and a figure of
every estimated parameter against time with its +-2 standard-error band."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from .core import PLATFORM_PARAMS
from .platform_eval import display_unit
from .published import PlatformPub

__all__ = ["newest_pages", "platform_table", "platform_json", "platform_figures"]


def newest_pages(pages: Sequence[PlatformPub]) -> dict[int, dict[str, tuple[PlatformPub, int]]]:
    """Per radar and parameter: the newest page (by position in the log) and
    how many pages of it the log holds."""
    out: dict[int, dict[str, tuple[PlatformPub, int]]] = {}
    for p in pages:
        cur = out.setdefault(p.radar, {}).get(p.param)
        n = 1 if cur is None else cur[1] + 1
        if cur is None or p.index > cur[0].index:
            out[p.radar][p.param] = (p, n)
        else:
            out[p.radar][p.param] = (cur[0], n)
    return out


def platform_table(pages: Sequence[PlatformPub], title: str) -> str:
    """Markdown: per radar and parameter the newest published value, its
    standard error and status, and the number of pages; '' without pages."""
    newest = newest_pages(pages)
    if not newest:
        return ""
    lines = [f"**{title}: the extended platform model as published (the newest "
             f"Platform_R<n> page of each parameter)**", "",
             "| Radar | Parameter | Status | Value | Standard error | Pages |",
             "|---|---|---|---|---|---|"]
    for rid in sorted(newest):
        for name in PLATFORM_PARAMS:
            if name not in newest[rid]:
                continue
            p, n = newest[rid][name]
            unit, k = display_unit(name)
            lines.append(f"| {rid} | {name} | {p.status} | {p.value * k:.4g} {unit} | "
                         f"{p.std_error * k:.3g} {unit} | {n} |")
    lines.append("")
    return "\n".join(lines)


def platform_json(pages: Sequence[PlatformPub]) -> list[dict[str, Any]]:
    """Every page as a JSON row (SI units)."""
    return [{"radar": p.radar, "param": p.param, "status": p.status, "value": p.value,
             "std_error": p.std_error, "counter": p.counter, "rx_us": p.rx_us}
            for p in pages]


def platform_figures(pages: Sequence[PlatformPub], out_dir: Path, stem: str, title: str,
                     dpi: int = 100) -> list[Path]:
    """Per radar with an estimated parameter, PNG and SVG: each estimated
    parameter against log time with its +-2 standard-error band (pages in
    another status are left out). Returns the PNG paths."""
    from .report import _pyplot, _save

    by_radar: dict[int, dict[str, list[PlatformPub]]] = {}
    for p in pages:
        if p.status == "estimated":
            by_radar.setdefault(p.radar, {}).setdefault(p.param, []).append(p)
    if not by_radar:
        return []
    t0 = min(p.rx_us for p in pages)
    plt = _pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for rid in sorted(by_radar):
        names = [n for n in PLATFORM_PARAMS if n in by_radar[rid]]
        fig, axes = plt.subplots(len(names), 1, figsize=(7.0, 2.2 * len(names) + 0.6),
                                 sharex=True, squeeze=False)
        for ax, name in zip(axes[:, 0], names):
            unit, k = display_unit(name)
            ps = sorted(by_radar[rid][name], key=lambda p: p.index)
            t = [(p.rx_us - t0) * 1e-6 / 60.0 for p in ps]
            v = [p.value * k for p in ps]
            s = [2.0 * p.std_error * k for p in ps]
            ax.fill_between(t, [a - b for a, b in zip(v, s)], [a + b for a, b in zip(v, s)],
                            color="tab:blue", alpha=0.2, lw=0, label="+-2 standard errors")
            ax.plot(t, v, color="tab:blue", lw=1.5, label="published")
            ax.set_ylabel(f"{name} ({unit})")
            ax.grid(True, alpha=0.3)
        axes[0, 0].set_title(f"{title}: radar {rid}, platform parameters as published",
                             fontsize=10)
        axes[0, 0].legend(fontsize=7, loc="upper right")
        axes[-1, 0].set_xlabel("log time (min)")
        fig.tight_layout()
        paths.append(_save(fig, out_dir / f"{stem}_r{rid}_platform", dpi)[0])
        plt.close(fig)
    return paths
