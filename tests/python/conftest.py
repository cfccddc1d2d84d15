"""Shared fixtures for the radsim tests (pytest tests/python)."""

from __future__ import annotations

import json
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cantools
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
DBC = REPO / "drivers" / "can" / "radreg.dbc"
ALL_SCENARIOS = sorted(p.stem for p in SCENARIOS.glob("*.toml"))

LOG_LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{3})(##?)([0-9A-F]*)$")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "vcan: needs tools/vcan/run-on-vcan (a QEMU VM with a real vcan0); "
                   "deselect with -m 'not vcan'")


@dataclass
class Run:
    """The files of one `radsim simulate` run, loaded."""

    out: Path
    scenario: dict[str, Any]  # scenario.json
    plots: np.ndarray  # plots.csv (structured)
    truth: np.ndarray  # truth.csv (structured)
    log_lines: list[str]


def simulate(scenario: str, out: Path, *extra: str) -> Run:
    """Run the real CLI entry point (in-process) and load what it wrote."""
    from radsim.cli import main

    rc = main(["simulate", str(SCENARIOS / f"{scenario}.toml"), "--out", str(out), "-q",
               *extra])
    assert rc == 0
    return load_run(out)


def load_run(out: Path) -> Run:
    sj = json.loads((out / "scenario.json").read_text())
    plots = np.genfromtxt(out / "plots.csv", delimiter=",", names=True, dtype=None,
                          encoding="ascii")
    truth = np.genfromtxt(out / "truth.csv", delimiter=",", names=True)
    lines = (out / "plots.log").read_text().splitlines()
    return Run(out, sj, np.atleast_1d(plots), np.atleast_1d(truth), lines)


def load_toml(scenario: str) -> dict[str, Any]:
    return tomllib.loads((SCENARIOS / f"{scenario}.toml").read_text())


@pytest.fixture(scope="session")
def dbc() -> cantools.database.can.Database:
    return cantools.database.load_file(str(DBC))


def parse_log(lines: list[str]) -> list[tuple[int, int, bool, bytes]]:
    """(timestamp_us, can_id, is_fd, data) per candump -L line; asserts the format."""
    out = []
    for ln in lines:
        m = LOG_LINE.match(ln)
        assert m, f"not a candump -L line: {ln!r}"
        sec, usec, _chan, ident, sep, hexdata = m.groups()
        is_fd = sep == "##"
        if is_fd:
            hexdata = hexdata[1:]  # the flags nibble
        out.append((int(sec) * 1_000_000 + int(usec), int(ident, 16), is_fd,
                    bytes.fromhex(hexdata)))
    return out


def sph(d: np.ndarray) -> np.ndarray:
    """ENU offset -> (r, az clockwise from north in [0, 2pi), el): the project convention."""
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    r = np.sqrt(x * x + y * y + z * z)
    az = np.mod(np.arctan2(x, y), 2 * np.pi)
    el = np.arcsin(z / r)
    return np.stack([r, az, el], axis=1)


def corrected_log(sim: Path) -> Path:
    """plots.log with the corrected plots interleaved, as a bus recording of
    radars and regd: every plot through libradreg's pairing engine
    (rr_pairing_correct), encoded as CorrPlotA/B with the DBC."""
    import math

    from radsim import core
    from radsim import evaluate as ev
    from radsim.canlog import Frame, read_log, write_log

    run = ev.load_run(sim)
    db = cantools.database.load_file(str(DBC))
    radars = {int(r["id"]): core.RadarSetup(tuple(r["site_estimator_m"]),
                                            tuple(run.sigma(int(r["id"]))))
              for r in run.scenario["radars"]}
    eng = core.PairingEngine(radars, run.main, "igmsr")
    frames = read_log(sim / "plots.log")
    p = run.plots
    out: list[Frame] = []
    counter: dict[int, int] = {}
    plot_frames = iter(frames)
    for rid, trk, t, r, az, el, q in zip(p["radar"], p["track"], p["time_us"], p["range_m"],
                                         p["azimuth_rad"], p["elevation_rad"], p["quality"]):
        m = (float(r), float(az), float(el))
        own = [next(plot_frames)]
        if not own[0].is_fd:
            own.append(next(plot_frames))
        out += own
        eng.push(int(rid), int(trk), int(t), m, int(q))
        st, c = eng.correct(int(rid), int(trk), int(t), m)
        if st != core.RR_OK:
            continue
        k = counter.get(int(rid), 0)
        counter[int(rid)] = (k + 1) % 16
        a = db.get_message_by_name(f"CorrPlotA_R{int(rid)}")
        b = db.get_message_by_name(f"CorrPlotB_R{int(rid)}")
        ts = own[-1].timestamp_us + 50
        out.append(Frame(ts, "vcan0", a.frame_id, bytes(a.encode(
            {"Counter": k, "Track": int(trk), "Timestamp": int(t)}))))
        out.append(Frame(ts + 1, "vcan0", b.frame_id, bytes(b.encode(
            {"Counter": k, "Range": c[0], "Azimuth": math.degrees(c[1]) % 360.0,
             "Elevation": math.degrees(c[2]), "Quality": int(q)}))))
    log = sim / "bus.log"
    write_log(log, out)
    return log
