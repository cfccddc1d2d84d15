"""Truthless scoring of a recording: the cross-radar residuals.

Without the truth, a registration is judged by how well the radars agree
after it: every corrected plot of a registered radar j is compared with the
main radar's track at the same time. The main track's position at the plot's
time is interpolated linearly between two of its plots (at most
`max_gap_s` apart), the nearest main track within `gate_m` of the plot is
taken, and the residual is the plot minus that position seen from radar j's
site, in radar j's coordinates (range m, azimuth rad wrapped to [-pi, pi),
elevation rad). "Before" is the same for the radar's own uncorrected plot of
the same track and time, when the recording holds the radars' plots too (a
bus recording) or they are given beside it (`--plots`, e.g. the plots.log
regd replayed); it is compared with the main track chosen for the corrected
plot.

The residual's RMS per axis includes both radars' measurement noise; what
registration removes is its systematic part (the relative bias). RMS before
and after, over the whole recording and in time bins, is what
`radsim evaluate --from-log LOG --config regd.ini` prints and draws.
"""

from __future__ import annotations

import configparser
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .geometry import cart_to_sph, sph_to_cart, wrap_pi
from .published import CorrPlot, Output
from .runs import EvaluationError

__all__ = ["DEFAULT_GATE_M", "DEFAULT_MAX_GAP_S", "Geometry", "geometry_from_ini",
           "RadarResiduals", "residuals", "residual_table", "residual_figures"]

DEFAULT_GATE_M = 5000.0
DEFAULT_MAX_GAP_S = 20.0


@dataclass(frozen=True)
class Geometry:
    """What residuals need of the configuration: the main radar and the sites
    (ENU m) regd corrects with."""

    main: int
    sites: dict[int, tuple[float, float, float]]


def geometry_from_ini(path: str | Path) -> Geometry:
    """The main radar ([regd] main_radar) and the sites ([radar.N] site = x, y, z)
    of a regd INI file (tools/regd/regd.ini's format)."""
    cp = configparser.ConfigParser(inline_comment_prefixes=(";", "#"), comment_prefixes=(";", "#"),
                                   interpolation=None)
    try:
        with open(path, encoding="utf-8") as fh:
            cp.read_file(fh)
    except (OSError, configparser.Error) as e:
        raise EvaluationError(f"{path}: {e}") from None
    try:
        main = int(cp.get("regd", "main_radar"))
    except (configparser.Error, ValueError):
        raise EvaluationError(f"{path}: no [regd] main_radar") from None
    sites: dict[int, tuple[float, float, float]] = {}
    for sec in cp.sections():
        if not sec.startswith("radar.") or not sec[len("radar."):].isdigit():
            continue
        rid = int(sec[len("radar."):])
        try:
            xyz = [float(v) for v in cp.get(sec, "site").split(",")]
        except (configparser.Error, ValueError):
            raise EvaluationError(f"{path}: [{sec}] has no site = x, y, z (metres)") from None
        if len(xyz) != 3:
            raise EvaluationError(f"{path}: [{sec}] site wants three values (x, y, z metres)")
        sites[rid] = (xyz[0], xyz[1], xyz[2])
    if main not in sites:
        raise EvaluationError(f"{path}: main radar {main} has no [radar.{main}] site")
    return Geometry(main, sites)


@dataclass
class RadarResiduals:
    """The residuals of one registered radar."""

    radar: int
    t_s: np.ndarray                 # plot times, s from the first corrected plot
    after: np.ndarray               # (n, 3) corrected plot - main track
    before: np.ndarray              # (n, 3) own plot - main track (NaN without raw plots)
    unmatched: int                  # corrected plots with no main track within the gate
    bin_s: float = 60.0
    bins_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))  # bin centres
    bins_before: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # RMS per bin
    bins_after: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    bins_n: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def rms_before(self) -> np.ndarray:
        return _rms(self.before)

    @property
    def rms_after(self) -> np.ndarray:
        return _rms(self.after)


def _rms(x: np.ndarray) -> np.ndarray:
    out = np.full(3, np.nan)
    for a in range(3):
        v = x[:, a][np.isfinite(x[:, a])] if x.size else np.zeros(0)
        if v.size:
            out[a] = float(np.sqrt(np.mean(v * v)))
    return out


def _tracks(plots: Sequence[CorrPlot], site: np.ndarray
            ) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Per track of the main radar: sorted times (us) and ENU positions."""
    by: dict[int, list[tuple[int, np.ndarray]]] = {}
    for p in plots:
        by.setdefault(p.track, []).append((p.t_us, site + sph_to_cart((p.r, p.az, p.el))))
    out = {}
    for trk, lst in by.items():
        lst.sort(key=lambda x: x[0])
        out[trk] = (np.array([t for t, _ in lst], dtype=np.int64), np.stack([q for _, q in lst]))
    return out


def _track_at(t: np.ndarray, pos: np.ndarray, t_us: int, max_gap_us: int) -> np.ndarray | None:
    i = int(np.searchsorted(t, t_us))
    if i < t.size and t[i] == t_us:
        return np.asarray(pos[i], dtype=float)
    if i == 0 or i == t.size or t[i] - t[i - 1] > max_gap_us:
        return None
    w = float(t_us - t[i - 1]) / float(t[i] - t[i - 1])
    return np.asarray(pos[i - 1] + w * (pos[i] - pos[i - 1]), dtype=float)


def _residual(m: tuple[float, float, float], predicted: np.ndarray) -> np.ndarray:
    d = np.array(m, dtype=float) - np.asarray(predicted, dtype=float)
    d[1] = float(wrap_pi(d[1]))
    return np.asarray(d, dtype=float)


def residuals(out: Output, geo: Geometry, *, gate_m: float = DEFAULT_GATE_M,
              max_gap_s: float = DEFAULT_MAX_GAP_S, bin_s: float = 60.0
              ) -> dict[int, RadarResiduals]:
    """The cross-radar residuals of every registered radar with corrected plots
    in `out` (radsim.published.decode_output). The main track comes from the
    main radar's own plots if the recording has them, else from its
    corrected plots (regd publishes those unchanged)."""
    if not out.corr:
        raise EvaluationError("no corrected plots in the recording: nothing to score without "
                              "the truth")
    main_site = np.array(geo.sites[geo.main], dtype=float)
    main_plots = [p for p in out.plots if p.radar == geo.main] or \
        [p for p in out.corr if p.radar == geo.main]
    if not main_plots:
        raise EvaluationError(f"no plots of the main radar {geo.main} in the recording (regd "
                              f"does not publish the main radar's plots: record the radars' "
                              f"ids too, e.g. `radsim record --ids all`, or give their log "
                              f"with --plots)")
    tracks = _tracks(main_plots, main_site)
    raw = {(p.radar, p.track, p.t_us): p for p in out.plots}
    t0 = min(p.t_us for p in out.corr)
    gap_us = int(round(max_gap_s * 1e6))
    res: dict[int, RadarResiduals] = {}
    for rid in sorted({p.radar for p in out.corr} - {geo.main}):
        if rid not in geo.sites:
            raise EvaluationError(f"radar {rid} has corrected plots but no site in the "
                                  f"configuration")
        site = np.array(geo.sites[rid], dtype=float)
        ts: list[float] = []
        after: list[np.ndarray] = []
        before: list[np.ndarray] = []
        unmatched = 0
        for p in (q for q in out.corr if q.radar == rid):
            enu = site + sph_to_cart((p.r, p.az, p.el))
            best: np.ndarray | None = None
            best_d = gate_m
            for t_arr, pos in tracks.values():
                q = _track_at(t_arr, pos, p.t_us, gap_us)
                if q is None:
                    continue
                dist = float(np.linalg.norm(q - enu))
                if dist <= best_d:
                    best, best_d = q, dist
            if best is None:
                unmatched += 1
                continue
            pred = cart_to_sph(best - site)
            ts.append((p.t_us - t0) * 1e-6)
            after.append(_residual((p.r, p.az, p.el), pred))
            r0 = raw.get((rid, p.track, p.t_us))
            before.append(_residual((r0.r, r0.az, r0.el), pred) if r0 is not None
                          else np.full(3, np.nan))
        rr = RadarResiduals(rid, np.array(ts), np.array(after).reshape(-1, 3),
                            np.array(before).reshape(-1, 3), unmatched, bin_s)
        _bin(rr)
        res[rid] = rr
    return res


def _bin(rr: RadarResiduals) -> None:
    if rr.t_s.size == 0:
        return
    idx = np.floor(rr.t_s / rr.bin_s).astype(np.int64)
    bins = np.unique(idx)
    rr.bins_t_s = (bins + 0.5) * rr.bin_s
    rr.bins_before = np.stack([_rms(rr.before[idx == b]) for b in bins])
    rr.bins_after = np.stack([_rms(rr.after[idx == b]) for b in bins])
    rr.bins_n = np.array([int(np.sum(idx == b)) for b in bins], dtype=np.int64)


def _cell(before: float, after: float, scale: float, digits: int) -> str:
    def f(v: float) -> str:
        return "n/a" if not math.isfinite(v) else f"{v * scale:.{digits}f}"

    return f"{f(before)} / {f(after)}"


def residual_table(res: Mapping[int, RadarResiduals], title: str) -> str:
    """Markdown: per registered radar, RMS per axis before / after correction."""
    deg = 180.0 / math.pi
    lines = [f"**{title}: cross-radar residuals against the main radar's tracks "
             f"(no truth), RMS before / after correction**", "",
             "| Radar | Plots compared | Without a main track | Range m | Azimuth deg "
             "| Elevation deg |", "|---|---|---|---|---|---|"]
    for rid, r in res.items():
        b, a = r.rms_before, r.rms_after
        lines.append(f"| {rid} | {r.after.shape[0]} | {r.unmatched} | "
                     f"{_cell(b[0], a[0], 1.0, 1)} | {_cell(b[1], a[1], deg, 4)} | "
                     f"{_cell(b[2], a[2], deg, 4)} |")
    lines.append("")
    if any(not np.isfinite(r.rms_before).any() for r in res.values()):
        lines.append("'n/a' before: the recording holds no uncorrected plots of that radar "
                     "(record the radars' ids too, e.g. `radsim record --ids all`).")
        lines.append("")
    return "\n".join(lines)


def residual_figures(res: Mapping[int, RadarResiduals], out_dir: Path, stem: str,
                     title: str, dpi: int = 100) -> list[Path]:
    """Per registered radar, PNG and SVG: the residual RMS per time bin and
    axis, before (grey) and after (red) correction. Returns the PNG paths."""
    from .report import AXIS_LABEL, AXIS_SCALE, AXIS_UNIT, _pyplot, _save

    plt = _pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for rid, r in res.items():
        fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.6), sharex=True)
        t = r.bins_t_s / 60.0
        for a, ax in enumerate(axes):
            ax.plot(t, r.bins_before[:, a] * AXIS_SCALE[a],
                    color="0.45", lw=1.0, ls="--", marker=".", label="before correction")
            ax.plot(t, r.bins_after[:, a] * AXIS_SCALE[a],
                    color="tab:red", lw=1.8, marker=".", label="after correction")
            ax.set_ylabel(f"RMS {AXIS_LABEL[a]} ({AXIS_UNIT[a]})")
            ax.set_ylim(bottom=0)
            ax.grid(True, alpha=0.3)
        axes[0].set_title(f"{title}: radar {rid} against the main radar's tracks, RMS per "
                          f"{r.bin_s:g} s", fontsize=10)
        axes[0].legend(fontsize=7, loc="upper right")
        axes[-1].set_xlabel("time (min)")
        fig.tight_layout()
        paths.append(_save(fig, out_dir / f"{stem}_r{rid}_residuals", dpi)[0])
        plt.close(fig)
    return paths
