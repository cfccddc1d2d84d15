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
