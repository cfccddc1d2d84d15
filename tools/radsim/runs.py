"""Runs and their data: a scenario's plots and truth (from a `radsim simulate`
directory or from memory), the estimator parameters, and the two series
types every stage passes on (bias samples, estimate series)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from .protocol import KINDS

__all__ = ["EvaluationError", "RunData", "load_run", "run_from_sim", "Params", "PAIRING",
           "parse_params", "sample_noise", "Samples", "Series", "PLOT_INT_COLUMNS"]

PAIRING = "pairing"


class EvaluationError(RuntimeError):
    """Inputs that cannot be scored (missing files, no estimates, bad log)."""



@dataclass
class RunData:
    """One simulated run: scenario.json, the plot columns, the truth grid."""

    scenario: dict[str, Any]
    plots: dict[str, np.ndarray]     # plots.csv columns, bus order
    t_us: np.ndarray                 # truth grid, mission clock, within the run
    relbias: dict[int, np.ndarray]   # radar -> (n, 3) true relative bias (m, rad, rad)
    target_pos: dict[int, np.ndarray]  # target index -> (n, 3) ENU m
    target_exists: dict[int, np.ndarray]

    @property
    def main(self) -> int:
        return int(self.scenario["main_radar"])

    @property
    def registered(self) -> list[int]:
        return [int(r["id"]) for r in self.scenario["radars"] if int(r["id"]) != self.main]

    @property
    def start_us(self) -> int:
        return int(self.scenario["mission_start_us"])

    def radar(self, rid: int) -> dict[str, Any]:
        for r in self.scenario["radars"]:
            if int(r["id"]) == rid:
                return dict(r)
        raise KeyError(rid)

    def sigma(self, rid: int) -> np.ndarray:
        n = self.radar(rid)["noise"]
        return np.array([n["range_m"], n["azimuth_rad"], n["elevation_rad"]], dtype=float)

    def t_s(self) -> np.ndarray:
        return (self.t_us - self.start_us) * 1e-6


def _truth_from(header: Sequence[str], table: np.ndarray, scenario: dict[str, Any],
                plots: dict[str, np.ndarray]) -> RunData:
    col = {h: i for i, h in enumerate(header)}
    t_us = np.rint(table[:, col["time_us"]]).astype(np.int64)
    keep = t_us <= int(scenario["mission_end_us"])
    t_us = t_us[keep]
    table = table[keep]
    rel: dict[int, np.ndarray] = {}
    for r in scenario["radars"]:
        rid = int(r["id"])
        if rid == int(scenario["main_radar"]):
            continue
        rel[rid] = np.stack([table[:, col[f"relbias_r{rid}_{a}"]]
                             for a in ("range_m", "azimuth_rad", "elevation_rad")], axis=1)
    pos: dict[int, np.ndarray] = {}
    ex: dict[int, np.ndarray] = {}
    for tg in scenario["targets"]:
        i = int(tg["index"])
        pos[i] = np.stack([table[:, col[f"target{i}_{c}_m"]] for c in "xyz"], axis=1)
        ex[i] = table[:, col[f"target{i}_exists"]] > 0
    return RunData(scenario, plots, t_us, rel, pos, ex)


PLOT_INT_COLUMNS = ("time_us", "radar", "track", "quality", "target", "outlier", "counter",
                    "bus_time_us")


def load_run(directory: str | Path) -> RunData:
    """A run written by `radsim simulate --out DIR`."""
    d = Path(directory)
    try:
        sj = json.loads((d / "scenario.json").read_text())
    except OSError as e:
        raise EvaluationError(f"{d}: no scenario.json ({e.strerror})") from None
    files = sj.get("files", {})
    truth_path = d / files.get("truth_csv", "truth.csv")
    plots_path = d / files.get("plots_csv", "plots.csv")
    with open(truth_path, encoding="ascii") as fh:
        header = fh.readline().strip().split(",")
    table = np.loadtxt(truth_path, delimiter=",", skiprows=1, ndmin=2)
    with open(plots_path, encoding="ascii") as fh:
        pheader = fh.readline().strip().split(",")
    ptab = np.loadtxt(plots_path, delimiter=",", skiprows=1, ndmin=2)
    plots: dict[str, np.ndarray] = {}
    for i, h in enumerate(pheader):
        v = ptab[:, i] if ptab.size else np.zeros(0)
        plots[h] = np.rint(v).astype(np.int64) if h in PLOT_INT_COLUMNS else v.astype(float)
    return _truth_from(header, table, sj, plots)


def run_from_sim(res: Any, dbc: Path) -> RunData:
    """The same RunData from an in-memory radsim.sim.SimResult."""
    from .sim import PLOTS_COLUMNS, resolved_scenario

    files = {"plots_log": "plots.log", "plots_csv": "plots.csv", "truth_csv": "truth.csv",
             "scenario_json": "scenario.json"}
    sj = resolved_scenario(res, dbc, files)
    plots: dict[str, np.ndarray] = {}
    for c in PLOTS_COLUMNS:
        dt = np.int64 if c in PLOT_INT_COLUMNS else float
        plots[c] = np.array([p[c] for p in res.plots], dtype=dt)
    return _truth_from(res.truth_header, np.asarray(res.truth), sj, plots)




Params = dict[str, dict[str, float]]


def parse_params(items: Iterable[str]) -> Params:
    """`kind.key=value` (kind: an estimator or `pairing`) into {kind: {key: value}}."""
    out: Params = {}
    for it in items:
        if "=" not in it or "." not in it.split("=", 1)[0]:
            raise ValueError(f"bad --param {it!r}: want kind.key=value, e.g. igmsr.window=64")
        lhs, val = it.split("=", 1)
        kind, key = lhs.split(".", 1)
        kind = kind.strip().lower()
        if kind not in KINDS and kind != PAIRING:
            raise ValueError(f"bad --param {it!r}: {kind!r} is not one of "
                             f"{', '.join(KINDS + (PAIRING,))}")
        try:
            v = float(val)
        except ValueError:
            raise ValueError(f"bad --param {it!r}: {val!r} is not a number") from None
        out.setdefault(kind, {})[key.strip()] = v
    return out


def sample_noise(run: RunData, rid: int) -> tuple[float, float, float]:
    """The 1-sigma noise of one bias sample of radar rid: sqrt(sigma_j^2 +
    sigma_main^2) per axis (what the pairing engine configures, rr_sample_noise)."""
    s = np.hypot(run.sigma(rid), run.sigma(run.main))
    return (float(s[0]), float(s[1]), float(s[2]))



@dataclass
class Samples:
    """The bias samples of one registered radar, in the order they were pushed."""

    t_us: np.ndarray       # int64 sample times (the radar j plot's time)
    x: np.ndarray          # (n, 3) samples (m, rad, rad)
    target: np.ndarray     # truth: target index of the radar j plot (-1 unknown)
    primary_final: tuple[float, float, float] | None = None  # the engine's own estimate


@dataclass
class Series:
    """An estimate series: value after each update, with its sample count."""

    t_us: np.ndarray
    x: np.ndarray          # (n, 3)
    count: np.ndarray      # samples accepted when the estimate was made

