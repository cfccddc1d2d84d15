"""inject + record over a real vcan0 (SocketCAN), through tools/vcan/run-on-vcan:
on the host if its kernel has vcan, else in a QEMU VM (about 15 s here).

Select with `pytest -m vcan`, skip with `pytest -m 'not vcan'`."""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO, parse_log, simulate

RUN_ON_VCAN = REPO / "tools" / "vcan" / "run-on-vcan"

pytestmark = pytest.mark.vcan


def _vcan_available() -> str | None:
    if not RUN_ON_VCAN.exists():
        return "tools/vcan/run-on-vcan does not exist"
    r = subprocess.run([sys.executable, str(RUN_ON_VCAN), "--print-mode"],
                       capture_output=True, text=True)
    return None if r.returncode == 0 else f"run-on-vcan cannot run here: {r.stderr.strip()}"


def test_inject_and_record_over_vcan(tmp_path: Path) -> None:
    why = _vcan_available()
    if why:
        pytest.skip(why)
    classic = simulate("paper", tmp_path / "paper", "--duration", "20")
    fd = simulate("many", tmp_path / "many", "--duration", "10")
    py = shlex.quote(sys.executable)
    rec_c, rec_fd = tmp_path / "paper.rec", tmp_path / "many.rec"
    script = " && ".join([
        f"{py} -m radsim inject {shlex.quote(str(tmp_path / 'paper' / 'plots.log'))} "
        f"--channel vcan0 --speed 10 --record {shlex.quote(str(rec_c))} --record-ids all "
        "--no-progress",
        f"{py} -m radsim inject {shlex.quote(str(tmp_path / 'many' / 'plots.log'))} "
        f"--channel vcan0 --afap --record {shlex.quote(str(rec_fd))} --record-ids all "
        "--record-tail 0.5 --no-progress",
    ])
    r = subprocess.run([sys.executable, str(RUN_ON_VCAN), "--fd", "--timeout", "300", "--",
                        "/bin/sh", "-c", script], capture_output=True, text=True,
                       cwd=REPO, timeout=400)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "0 failed" in r.stdout
    for run, rec, is_fd in ((classic, rec_c, False), (fd, rec_fd, True)):
        sent = parse_log(run.log_lines)
        got = parse_log(rec.read_text().splitlines())
        # every frame arrives intact and in order, FD frames as FD (with BRS)
        assert [(g[1], g[2], g[3]) for g in got] == [(s[1], s[2], s[3]) for s in sent]
        assert all(is_fd == g[2] for g in got)
        if is_fd:
            assert all("##1" in ln for ln in rec.read_text().splitlines())
    # --speed 10: the 20 s classic log spans ~2 s of receive time on the bus
    got = parse_log(rec_c.read_text().splitlines())
    sent = parse_log(classic.log_lines)
    span_log = (sent[-1][0] - sent[0][0]) / 10
    span_rx = got[-1][0] - got[0][0]
    assert 0.9 * span_log <= span_rx <= span_log + 3_000_000
