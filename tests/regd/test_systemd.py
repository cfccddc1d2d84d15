"""regd under systemd, without systemd: the sd_notify protocol on a Python
AF_UNIX datagram socket (NOTIFY_SOCKET), the journal's priority prefixes
(JOURNAL_STREAM), the INI's estimates_file reopened on SIGHUP (logrotate),
and the unit generated for the install prefix. The missing interface at
start is tested live in the VM (live_vcan.py).

Run by ctest (regd_systemd) with REGD set; by hand:
    REGD=build/tools/regd/regd .venv/bin/python -m pytest tests/regd/test_systemd.py -q
"""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Iterator

import pytest

from regdlog import Frame, read_jsonl, read_log

SRC = Path(os.environ.get("RADREG_SOURCE_DIR", Path(__file__).resolve().parents[2]))
REGD = os.environ.get("REGD", str(SRC / "build" / "tools" / "regd" / "regd"))
from radsim import regdconf


def simulate(out: Path, scenario: str, *args: str) -> Path:
    subprocess.run([sys.executable, "-m", "radsim", "simulate", str(SRC / "scenarios" / scenario),
                    "--out", str(out), "-q", *args], check=True)
    return out


@pytest.fixture(scope="session")
def paper(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate(tmp_path_factory.mktemp("paper"), "paper.toml", "--duration", "300")


def make_ini(run: Path, name: str = "regd.ini", **overrides: dict[str, Any]) -> Path:
    return regdconf.write_regd_ini(run / "scenario.json", run / name, state_file="",
                                   overrides=overrides or None)


def regd_built_with_systemd() -> bool:
    """regd calls libsystemd's sd_notify (its dynamic symbols say so)."""
    p = subprocess.run(["nm", "-D", REGD], capture_output=True, text=True)
    return p.returncode == 0 and re.search(r"\bU sd_notify", p.stdout) is not None


class Notify:
    """A NOTIFY_SOCKET: every datagram regd sends, in order."""

    def __init__(self) -> None:
        # sun_path is 108 bytes: a short directory, not pytest's tmp_path.
        self.dir = tempfile.mkdtemp(prefix="regd-notify-", dir="/tmp")
        self.path = os.path.join(self.dir, "notify")
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.sock.bind(self.path)
        self.sock.settimeout(0.05)
        self.messages: list[dict[str, str]] = []

    def poll(self) -> None:
        while True:
            try:
                data = self.sock.recv(4096)
            except (socket.timeout, BlockingIOError):
                return
            fields = dict(line.split("=", 1) for line in data.decode().splitlines() if "=" in line)
            self.messages.append(fields)

    def wait(self, key: str, value: str | None = None, after: int = 0,
             timeout: float = 30.0) -> int:
        """Index of the first message from `after` on that has key (= value)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.poll()
            for i in range(after, len(self.messages)):
                m = self.messages[i]
                if key in m and (value is None or m[key] == value):
                    return i
        raise AssertionError(f"no {key}={value} from regd; got {self.messages}")

    def close(self) -> None:
        self.sock.close()
        os.unlink(self.path)
        os.rmdir(self.dir)


@pytest.fixture
def notify() -> Iterator[Notify]:
    n = Notify()
    yield n
    n.close()


class Daemon:
    """regd --replay - fed through a pipe, with a chosen environment."""

    def __init__(self, run: Path, ini: Path, tag: str, env: dict[str, str],
                 *extra: str) -> None:
        self.err_path = run / f"{tag}.stderr"
        self.err = self.err_path.open("w")
        self.p = subprocess.Popen([REGD, "--config", str(ini), "--replay", "-", *extra],
                                  stdin=subprocess.PIPE, stderr=self.err, text=True,
                                  env={**os.environ, **env}, cwd=run)
        self.sent = 0
        self.wait_for("replaying standard input")

    def stderr(self) -> str:
        return self.err_path.read_text()

    def wait_for(self, text: str, timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while text not in self.stderr():
            assert self.p.poll() is None, f"regd exited {self.p.returncode}\n{self.stderr()}"
            assert time.monotonic() < deadline, f"no '{text}' from regd\n{self.stderr()}"
            time.sleep(0.02)

    def send(self, frames: list[Frame]) -> None:
        assert self.p.stdin is not None
        self.p.stdin.write("".join(f.line() + "\n" for f in frames))
        self.p.stdin.flush()
        self.sent += len(frames)

    def wait_read(self, timeout: float = 30.0) -> None:
        """SIGUSR1 until the status line says every frame sent was handled."""
        deadline = time.monotonic() + timeout
        want = f"frames_done={self.sent} "
        while time.monotonic() < deadline:
            self.p.send_signal(signal.SIGUSR1)
            time.sleep(0.05)
            if want in self.stderr():
                return
        raise AssertionError(f"regd did not report {want}\n{self.stderr()}")

    def close(self) -> int:
        assert self.p.stdin is not None
        self.p.stdin.close()
        rc = self.p.wait(timeout=60)
        self.err.close()
        return rc


STATUS_RE = re.compile(r"^(starting|running|degraded|stopping)((; r\d \S+ "
                       r"(converging|valid|stale|reset) n=\d+)+)$")


# ---- sd_notify -------------------------------------------------------------------

@pytest.mark.skipif(not regd_built_with_systemd(), reason="regd built without libsystemd")
def test_notify_ready_status_reload_and_watchdog(paper: Path, tmp_path: Path,
                                                 notify: Notify) -> None:
    frames = read_log(paper / "plots.log")
    half = len(frames) // 2
    est = tmp_path / "est.jsonl"
    ini = make_ini(paper)
    d = Daemon(tmp_path, ini, "notify",
               {"NOTIFY_SOCKET": notify.path, "WATCHDOG_USEC": "200000"},
               "--estimates-out", str(est))
    ready = notify.wait("READY", "1")
    # Ready before any frame: the state loaded, nothing registered yet.
    status = notify.messages[ready]["STATUS"]
    assert STATUS_RE.match(status), status
    assert " n=0" in status and "valid" not in status
    d.send(frames[:half])
    d.wait_read()
    # The watchdog: pings from the main loop, at most every 100 ms (half of
    # WATCHDOG_USEC), so two of them take a feed of more than 0.1 s.
    first = notify.wait("WATCHDOG", "1")
    t0 = time.monotonic()
    while time.monotonic() - t0 < 0.5:
        d.send(frames[half:half + 1])
        half += 1
        time.sleep(0.02)
    second = notify.wait("WATCHDOG", "1", after=first + 1)
    assert second > first
    d.wait_read()
    # SIGHUP: RELOADING=1 (with MONOTONIC_USEC), then READY=1 with the state
    # of the estimators as they were kept.
    mark = len(notify.messages)
    # a changed file (regd does not reload a file whose content is unchanged)
    with ini.open("a", encoding="utf-8") as f:
        f.write("; reloaded\n")
    d.p.send_signal(signal.SIGHUP)
    reloading = notify.wait("RELOADING", "1", after=mark)
    assert int(notify.messages[reloading]["MONOTONIC_USEC"]) > 0
    again = notify.wait("READY", "1", after=reloading + 1)
    status = notify.messages[again]["STATUS"]
    d.send(frames[half:])
    assert d.close() == 0
    m = STATUS_RE.match(status)
    assert m, status
    # Its n= and state are those of the "reload" JSON line of each primary.
    reload_rows = {r["radar"]: r for r in read_jsonl(est)
                   if r["event"] == "reload" and r["primary"]}
    assert reload_rows
    for radar, row in reload_rows.items():
        part = f"r{radar} {row['estimator']} {row['status']} n={row['samples']}"
        assert part in status, (part, status)
    assert "valid" in status  # 150 s of the paper scenario: IGMSR has converged


@pytest.mark.skipif(not regd_built_with_systemd(), reason="regd built without libsystemd")
def test_no_watchdog_unless_asked(paper: Path, tmp_path: Path, notify: Notify) -> None:
    frames = read_log(paper / "plots.log")[:2000]
    d = Daemon(tmp_path, make_ini(paper), "nowd", {"NOTIFY_SOCKET": notify.path})
    notify.wait("READY", "1")
    d.send(frames)
    d.wait_read()
    assert d.close() == 0
    notify.poll()
    assert not any("WATCHDOG" in m for m in notify.messages), notify.messages
    # The watchdog is someone else's: WATCHDOG_PID names another process.
    d = Daemon(tmp_path, make_ini(paper), "otherpid",
               {"NOTIFY_SOCKET": notify.path, "WATCHDOG_USEC": "100000",
                "WATCHDOG_PID": str(os.getpid())})
    mark = len(notify.messages)
    notify.wait("READY", "1", after=mark)
    d.send(frames)
    d.wait_read()
    assert d.close() == 0
    notify.poll()
    assert not any("WATCHDOG" in m for m in notify.messages[mark:]), notify.messages


@pytest.mark.skipif(regd_built_with_systemd(), reason="regd built with libsystemd")
def test_without_libsystemd_nothing_is_sent(paper: Path, tmp_path: Path, notify: Notify) -> None:
    d = Daemon(tmp_path, make_ini(paper), "nosd",
               {"NOTIFY_SOCKET": notify.path, "WATCHDOG_USEC": "100000"})
    d.send(read_log(paper / "plots.log")[:500])
    d.wait_read()
    assert d.close() == 0
    notify.poll()
    assert notify.messages == []


# ---- the journal -----------------------------------------------------------------

PRIORITY = {"error": 3, "warning": 4, "info": 6, "debug": 7}


def run_logged(paper: Path, tmp_path: Path, tag: str, same_inode: bool) -> list[str]:
    log = tmp_path / f"{tag}.log"
    frames = read_log(paper / "plots.log")[:500]
    lines = [f.line() for f in frames]
    lines.insert(100, "(garbage) not a candump line")  # a warning
    log.write_text("\n".join(lines) + "\n")
    err = tmp_path / f"{tag}.stderr"
    with err.open("w") as fp:
        st = os.fstat(fp.fileno())
        ino = st.st_ino if same_inode else st.st_ino + 1
        subprocess.run([REGD, "--config", str(make_ini(paper)), "--replay", str(log), "-v"],
                       stderr=fp, stdout=subprocess.DEVNULL, timeout=120, check=True,
                       env={**os.environ, "JOURNAL_STREAM": f"{st.st_dev}:{ino}"})
    return err.read_text().splitlines()


def test_journal_stream_gets_priority_prefixes(paper: Path, tmp_path: Path) -> None:
    lines = run_logged(paper, tmp_path, "journal", same_inode=True)
    assert lines
    seen = set()
    for line in lines:
        m = re.match(r"^<(\d)>regd: (error|warning|info|debug): ", line)
        assert m, line
        assert int(m.group(1)) == PRIORITY[m.group(2)], line
        seen.add(m.group(2))
    assert {"warning", "info"} <= seen


def test_no_prefixes_when_stderr_is_not_the_journal(paper: Path, tmp_path: Path) -> None:
    # JOURNAL_STREAM inherited, but stderr was redirected since: plain lines.
    lines = run_logged(paper, tmp_path, "plain", same_inode=False)
    assert lines and all(line.startswith("regd: ") for line in lines), lines[:3]


# ---- the estimates file ------------------------------------------------------------

def rotate_run(paper: Path, run: Path, rename: bool) -> tuple[list[Any], list[Any]]:
    """A third of the log, SIGHUP (after renaming the file if `rename`), the
    rest; the rows of the rotated and of the current file."""
    frames = read_log(paper / "plots.log")
    third = len(frames) // 3
    logs = run / "logs"
    logs.mkdir(parents=True)
    ini = make_ini(paper, "est.ini", regd={"estimates_file": "estimates.jsonl"})
    # Relative: taken in $LOGS_DIRECTORY (systemd LogsDirectory=).
    d = Daemon(run, ini, "rotate", {"LOGS_DIRECTORY": str(logs)})
    d.send(frames[:third])
    d.wait_read()
    current = logs / "estimates.jsonl"
    rotated = logs / "estimates.jsonl.1"
    assert current.is_file() and not (run / "estimates.jsonl").exists()
    if rename:
        current.rename(rotated)  # logrotate, no copytruncate
    d.p.send_signal(signal.SIGHUP)
    d.wait_for("estimates file reopened")
    assert current.is_file()  # created at once, before any new estimate
    d.send(frames[third:])
    assert d.close() == 0
    return (read_jsonl(rotated) if rename else []), read_jsonl(current)


def test_estimates_file_from_ini_reopened_on_sighup(paper: Path, tmp_path: Path) -> None:
    old, new = rotate_run(paper, tmp_path / "rotated", rename=True)
    assert [r for r in old if r["event"] == "update"] and [r for r in new if r["event"] == "update"]
    # Nothing lost, nothing twice: the two files together are the one file
    # of the same run without the rename (reopened in append mode).
    _, ref = rotate_run(paper, tmp_path / "reference", rename=False)
    assert old + new == ref
    assert max(r["t_us"] for r in old) <= min(r["t_us"] for r in new if r["event"] == "update")


def test_estimates_out_overrides_the_ini(paper: Path, tmp_path: Path) -> None:
    ini = make_ini(paper, "est2.ini", regd={"estimates_file": "ini.jsonl"})
    cli = tmp_path / "cli.jsonl"
    p = subprocess.run([REGD, "--config", str(ini), "--replay", str(paper / "plots.log"),
                        "--estimates-out", str(cli)], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path, env={k: v for k, v in os.environ.items()
                                                       if k != "LOGS_DIRECTORY"})
    assert p.returncode == 0, p.stderr
    assert read_jsonl(cli) and not (tmp_path / "ini.jsonl").exists()


# ---- the unit and the INI, generated for the prefix ----------------------------------

@pytest.mark.parametrize("prefix,bindir,confdir", [
    ("/usr", "/usr/bin", "/etc/regd"),  # GNUInstallDirs: /usr's sysconfdir is /etc
    ("/usr/local", "/usr/local/bin", "/usr/local/etc/regd"),
])
def test_unit_follows_the_install_prefix(tmp_path: Path, prefix: str, bindir: str,
                                         confdir: str) -> None:
    build = tmp_path / "build"
    p = subprocess.run(["cmake", "-S", str(SRC), "-B", str(build), "-G", "Ninja",
                        f"-DCMAKE_INSTALL_PREFIX={prefix}", "-DRADREG_PYTHON="],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    unit = (build / "tools" / "regd" / "regd.service").read_text()
    assert "@" + "CMAKE" not in unit and "@REGD" not in unit
    assert f"\nExecStart={bindir}/regd --config {confdir}/regd.ini\n" in unit
    assert f"\nExecStartPre={bindir}/regd --config {confdir}/regd.ini --check-config\n" in unit
    assert "\nType=notify\n" in unit and "\nWatchdogSec=" in unit
    ini = (build / "tools" / "regd" / "regd.ini").read_text()
    assert f"Installed as {confdir}/regd.ini" in ini
    install = (build / "tools" / "regd" / "cmake_install.cmake").read_text()
    assert f'"{confdir}"' in install or f'"{confdir}/regd.ini"' in install
    # The unit is valid for systemd where systemd-analyze can say so.
    if subprocess.run(["sh", "-c", "command -v systemd-analyze"],
                      capture_output=True).returncode == 0:
        unit_path = tmp_path / "regd.service"
        unit_path.write_text(unit)
        v = subprocess.run(["systemd-analyze", "verify", "--man=no", str(unit_path)],
                           capture_output=True, text=True, timeout=60)
        problems = [ln for ln in (v.stdout + v.stderr).splitlines()
                    if ln.strip() and "is not executable" not in ln
                    and "No such file" not in ln and "Command " not in ln]
        assert not [ln for ln in problems if "Unknown" in ln or "Invalid" in ln
                    or "Failed to parse" in ln], problems


def test_ini_keys_estimates_and_metrics_are_checked(paper: Path, tmp_path: Path) -> None:
    ini = make_ini(paper, "bad.ini", metrics={"period_s": "0", "fiel": "x.prom"})
    p = subprocess.run([REGD, "--config", str(ini), "--check-config"], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 78
    assert "[metrics] period_s: " in p.stderr and "[metrics] fiel: unknown key" in p.stderr
    ok = make_ini(paper, "ok.ini", metrics={"file": "regd.prom", "period_s": "5"},
                  regd={"estimates_file": "est.jsonl"})
    p = subprocess.run([REGD, "--config", str(ok), "--check-config"], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert "metrics: regd.prom, every 5 s" in p.stdout
    assert "estimates: est.jsonl" in p.stdout
