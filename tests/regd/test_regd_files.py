"""regd's files (issue 9, "Files"): the state file is written through an
exclusive temporary file that never follows a link; only regular files (or new
paths) are taken for the state and the outputs; a state file regd cannot read
is never overwritten; a failed final save exits non-zero; one regd per state
file; long paths work or are refused; every path names its own file; an
estimates write error is reported when it happens, counted, rate-limited.

Run by ctest (regd_files) with REGD set to the binary; by hand:
    REGD=build/tools/regd/regd .venv/bin/python -m pytest tests/regd/test_regd_files.py -q
"""
from __future__ import annotations

import os
import re
import resource
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

SRC = Path(os.environ.get("RADREG_SOURCE_DIR", Path(__file__).resolve().parents[2]))
REGD = os.environ.get("REGD", str(SRC / "build" / "tools" / "regd" / "regd"))

# Exit codes (sysexits.h), as docs/regd.md documents them.
EX_OK, EX_USAGE, EX_CANTCREAT, EX_IOERR, EX_TEMPFAIL, EX_NOPERM = 0, 64, 73, 74, 75, 77

INI = """[regd]
main_radar = 2
[radar.1]
site = 0, 0, 0
noise_r = 100
noise_az_deg = 0.3
noise_el_deg = 0.3
[radar.2]
site = 100, 50, 10
noise_r = 100
noise_az_deg = 0.3
noise_el_deg = 0.3
[can]
input = vcan0
"""

# Two frames of an id regd does not know: a run that touches every file.
LOG = "(1.000000) vcan0 123#00\n(2.000000) vcan0 124#00\n"


def run(*args: str | Path, **kw: object) -> subprocess.CompletedProcess[str]:
    kw.setdefault("timeout", 60)
    return subprocess.run([REGD, *map(str, args)], capture_output=True, text=True,
                          **kw)  # type: ignore[call-overload]


def errors(p: subprocess.CompletedProcess[str]) -> list[str]:
    return [ln for ln in p.stderr.splitlines() if ln.startswith("regd: error:")]


@pytest.fixture()
def d(tmp_path: Path) -> Path:
    (tmp_path / "regd.ini").write_text(INI)
    (tmp_path / "in.log").write_text(LOG)
    return tmp_path


def replay(d: Path, *args: str | Path, **kw: object) -> subprocess.CompletedProcess[str]:
    return run("-c", d / "regd.ini", "-r", d / "in.log", *args, **kw)


# ---- the save -------------------------------------------------------------------

def test_planted_symlink_at_the_temporary_file_is_not_followed(d: Path) -> None:
    victim = d / "victim"
    victim.write_text("keep me\n")
    state = d / "state.bin"
    (d / "state.bin.tmp").symlink_to(victim)
    p = replay(d, "--state", state)
    assert victim.read_text() == "keep me\n"
    assert (d / "state.bin.tmp").is_symlink()
    assert not state.exists()
    assert any("state.bin.tmp: already exists and is a symbolic link: not followed" in ln
               for ln in errors(p)), p.stderr
    assert p.returncode == EX_IOERR  # the final save failed


def test_save_is_mode_0600_and_leaves_no_temporary_file(d: Path) -> None:
    state = d / "state.bin"
    p = replay(d, "--state", state)
    assert p.returncode == EX_OK, p.stderr
    assert state.stat().st_mode & 0o777 == 0o600
    assert not (d / "state.bin.tmp").exists()


def test_failed_final_save_exits_non_zero(d: Path) -> None:
    sub = d / "sub"
    sub.mkdir()
    state = sub / "state.bin"
    # The start-up check passes; the directory then refuses the rename's
    # temporary file (made read-only while regd reads its log from a pipe).
    proc = subprocess.Popen([REGD, "-c", str(d / "regd.ini"), "-r", "-", "--state", str(state)],
                            stdin=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdin is not None and proc.stderr is not None
    line = proc.stderr.readline()
    while "replaying" not in line:
        assert line, "regd stopped before replaying"
        line = proc.stderr.readline()
    (sub / "state.bin.tmp").mkdir()  # the save cannot create its temporary file
    proc.stdin.write(LOG)
    proc.stdin.close()
    rest = proc.stderr.read()
    assert proc.wait(timeout=60) == EX_IOERR, rest
    assert "the final state save failed" in rest
    assert not state.exists()


# ---- only regular files -----------------------------------------------------------

def private_device(d: Path, name: str, major: int, minor: int) -> Path:
    """A character device node of our own (the same device as /dev/null or
    /dev/zero): a regd that replaced it, as the old one did, must not take
    the machine's /dev/null with it."""
    node = d / name
    try:
        os.mknod(node, 0o666 | stat.S_IFCHR, os.makedev(major, minor))
    except PermissionError:
        pytest.skip("cannot make a device node here (not root, or no CAP_MKNOD)")
    return node


@pytest.mark.parametrize("kind", ["device", "fifo", "directory"])
def test_state_must_be_a_regular_file(d: Path, kind: str) -> None:
    if kind == "device":
        node = private_device(d, "null", 1, 3)
    elif kind == "fifo":
        node = d / "fifo"
        os.mkfifo(node)
    else:
        node = d / "dir"
        node.mkdir()
    before = os.lstat(node)
    p = replay(d, "--state", node, timeout=20)  # a FIFO must not block start-up
    assert p.returncode == EX_CANTCREAT, p.stderr
    errs = errors(p)
    assert len(errs) == 1 and "not a regular file" in errs[0], p.stderr
    after = os.lstat(node)
    assert (after.st_mode, after.st_ino, after.st_rdev) == (before.st_mode, before.st_ino,
                                                           before.st_rdev)
    assert not Path(f"{node}.tmp").exists()


@pytest.mark.parametrize("opt", ["--estimates-out", "--replay-out"])
@pytest.mark.parametrize("kind", ["device", "fifo", "directory"])
def test_outputs_must_be_regular_files(d: Path, opt: str, kind: str) -> None:
    if kind == "device":
        node = private_device(d, "zero", 1, 5)
    elif kind == "fifo":
        node = d / "fifo"
        os.mkfifo(node)
    else:
        node = d / "dir"
        node.mkdir()
    before = os.lstat(node)
    p = replay(d, "--no-state", opt, node, timeout=20)
    assert p.returncode == EX_CANTCREAT, p.stderr
    errs = errors(p)
    assert len(errs) == 1 and "not a regular file" in errs[0] and opt in errs[0], p.stderr
    after = os.lstat(node)
    assert (after.st_mode, after.st_ino) == (before.st_mode, before.st_ino)


def test_outputs_may_be_discarded_into_dev_null(d: Path) -> None:
    null = private_device(d, "null", 1, 3)
    before = os.stat(null)
    p = replay(d, "--no-state", "-o", null, "-e", null)
    assert p.returncode == EX_OK, p.stderr
    after = os.stat(null)
    assert (after.st_mode, after.st_rdev) == (before.st_mode, before.st_rdev)


@pytest.mark.parametrize("kind", ["fifo", "directory"])
def test_config_must_be_a_regular_file(d: Path, kind: str) -> None:
    node = d / "cfg"
    if kind == "fifo":
        os.mkfifo(node)
    else:
        node.mkdir()
    p = run("-c", node, "--check-config", timeout=20)  # a FIFO must not block
    assert p.returncode == 78, p.stderr
    assert f"regd: error: {node}: not a regular file (a {'FIFO' if kind == 'fifo' else 'directory'})" in p.stderr


def test_symlinked_state_file_is_refused(d: Path) -> None:
    real = d / "real.bin"
    assert replay(d, "--state", real).returncode == EX_OK
    link = d / "link.bin"
    link.symlink_to(real)
    p = replay(d, "--state", link)
    assert p.returncode == EX_CANTCREAT and "symbolic link" in p.stderr
    assert link.is_symlink()


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to run regd as another user")
def test_unreadable_state_file_is_not_overwritten() -> None:
    # pytest's tmp_path is under a 0700 directory: nobody could not reach it.
    d = Path(tempfile.mkdtemp(prefix="regd-eacces-", dir="/tmp"))
    try:
        os.chmod(d, 0o777)
        (d / "regd.ini").write_text(INI)
        (d / "in.log").write_text(LOG)
        state = d / "state.bin"
        assert replay(d, "--state", state).returncode == EX_OK
        saved = state.read_bytes()
        state.chmod(0o000)
        p = replay(d, "--state", state, preexec_fn=_become_nobody)
        assert p.returncode == EX_CANTCREAT, p.stderr
        errs = errors(p)
        assert any("exists but cannot be read: Permission denied" in e for e in errs), p.stderr
        assert "cold start" not in p.stderr
        assert state.read_bytes() == saved
    finally:
        shutil.rmtree(d)


def _become_nobody() -> None:
    os.setgid(65534)
    os.setuid(65534)


# ---- one instance per state file -----------------------------------------------------

def test_second_instance_on_one_state_file_refuses(d: Path) -> None:
    state = d / "state.bin"
    first = subprocess.Popen([REGD, "-c", str(d / "regd.ini"), "-r", "-", "--state", str(state)],
                             stdin=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert first.stdin is not None and first.stderr is not None
    try:
        line = first.stderr.readline()
        while "replaying" not in line:
            assert line, "the first regd stopped"
            line = first.stderr.readline()
        second = replay(d, "--state", state)
        assert second.returncode == EX_TEMPFAIL, second.stderr
        errs = errors(second)
        assert len(errs) == 1 and "in use by another regd" in errs[0], second.stderr
    finally:
        first.stdin.close()
        assert first.wait(timeout=60) == EX_OK
    assert replay(d, "--state", state).returncode == EX_OK  # the lock went with it


# ---- long paths ------------------------------------------------------------------------

def test_state_path_over_511_characters_works(d: Path) -> None:
    deep = d.joinpath(*(["x" * 60] * 10))
    deep.mkdir(parents=True)
    state = deep / "state.bin"
    assert len(str(state)) > 600
    p = replay(d, "--state", state)
    assert p.returncode == EX_OK, p.stderr
    assert state.exists() and state.stat().st_size > 64
    p = replay(d, "--state", state)
    assert re.search(r"state file .*state\.bin: .*restored", p.stderr), p.stderr


def test_state_path_longer_than_path_max_is_refused(d: Path) -> None:
    p = replay(d, "--state", d / ("y/" * 2100 + "state.bin"))
    assert p.returncode == EX_USAGE
    assert "--state: path too long" in p.stderr


def test_state_file_key_too_long_is_refused(d: Path) -> None:
    ini = d / "long.ini"
    ini.write_text(INI.replace("[regd]\n", "[regd]\nstate_file = " + "z" * 4100 + "\n"))
    p = run("-c", ini, "--check-config")
    assert p.returncode == 78  # EX_CONFIG
    assert "state_file: path too long" in p.stderr or "line too long" in p.stderr


# ---- every path its own file -------------------------------------------------------------

@pytest.mark.parametrize("args", [
    ("-o", "F", "-e", "F"),
    ("-o", "F", "-e", "./F"),
    ("-e", "{ini}",),
    ("-o", "{log}",),
    ("-e", "{state}", "--state", "{state}"),
    ("--state", "{ini}",),
    ("--state", "{log}",),
    ("-o", "-", "-e", "-"),
    ("-o", "-", "--stats"),
])
def test_paths_are_pairwise_distinct(d: Path, args: tuple[str, ...]) -> None:
    subs = {"ini": str(d / "regd.ini"), "log": str(d / "in.log"), "state": str(d / "st.bin")}
    argv = [a.format(**subs) for a in args]
    if "--state" not in argv:
        argv.append("--no-state")
    before = {f: (d / f).read_bytes() for f in ("regd.ini", "in.log")}
    p = replay(d, *argv, cwd=d)
    assert p.returncode == EX_USAGE, p.stderr
    errs = errors(p)
    assert len(errs) == 1 and ("are the same file" in errs[0] or "--stats" in errs[0]), p.stderr
    assert {f: (d / f).read_bytes() for f in before} == before
    assert not (d / "F").exists()


def test_hard_link_is_the_same_file(d: Path) -> None:
    os.link(d / "regd.ini", d / "alias.ini")
    p = replay(d, "--no-state", "-e", d / "alias.ini")
    assert p.returncode == EX_USAGE and "are the same file" in p.stderr
    assert (d / "regd.ini").read_text() == INI


# ---- estimates write errors --------------------------------------------------------------

def _small_files() -> None:
    # A "full disk" for this process only: writes past 4 KiB fail with EFBIG
    # (SIGXFSZ ignored, as the kernel then returns the error instead).
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))


@pytest.fixture(scope="module")
def paper(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("paper")
    subprocess.run([sys.executable, "-m", "radsim", "simulate", str(SRC / "scenarios" / "paper.toml"),
                    "--out", str(out), "-q"], check=True)
    from radsim import regdconf
    regdconf.write_regd_ini(out / "scenario.json", out / "regd.ini", state_file="")
    return out


def test_estimates_write_error_is_reported_when_it_happens(paper: Path, tmp_path: Path) -> None:
    est = tmp_path / "est.jsonl"
    p = run("-c", paper / "regd.ini", "-r", paper / "plots.log", "--no-state", "-e", est,
            "-v", preexec_fn=_small_files, timeout=120)
    assert p.returncode == EX_IOERR, p.stderr
    lines = p.stderr.splitlines()
    first = next(i for i, ln in enumerate(lines) if "est.jsonl: write error" in ln)
    summary = next(i for i, ln in enumerate(lines) if "status: state=stopping" in ln)
    assert first < summary, "reported only at exit"
    m = re.search(r"estimates_write_errors=(\d+)", lines[summary])
    assert m is not None
    n = int(m.group(1))
    assert n >= 2  # the whole run's estimates are several 64 KiB blocks
    # logged at its first occurrence, then at most once a minute: one line
    # here plus the exit summary, whatever the number of errors
    told = [ln for ln in lines if "est.jsonl: write error" in ln]
    assert len(told) == 1, told
    final = re.search(r"est\.jsonl: (\d+) write errors, (\d+) bytes of estimates lost", p.stderr)
    assert final is not None and int(final.group(1)) >= n  # the exit's flush may add one
    assert est.stat().st_size <= 4096


# ---- root ---------------------------------------------------------------------------------

@pytest.mark.skipif(os.geteuid() != 0, reason="runs only as root")
def test_live_as_root_is_refused_unless_allowed(d: Path) -> None:
    p = run("-c", d / "regd.ini", "--no-state")
    assert p.returncode == EX_NOPERM, p.stderr
    errs = errors(p)
    assert len(errs) == 1 and "refusing to run as root" in errs[0] and "--allow-root" in errs[0]
    # replay and --check-config only touch the files named (checked above)
    assert run("-c", d / "regd.ini", "--check-config").returncode == EX_OK


def _wait_for(stream: object, text: str) -> None:
    line = stream.readline()  # type: ignore[attr-defined]
    while text not in line:
        assert line, f"regd stopped before '{text}'"
        line = stream.readline()  # type: ignore[attr-defined]


def test_reload_keeps_the_locked_state_path(d: Path) -> None:
    a, b = d / "a.bin", d / "b.bin"
    ini = d / "reload.ini"
    ini.write_text(INI.replace("[regd]\n", f"[regd]\nstate_file = {a}\n"))
    proc = subprocess.Popen([REGD, "-c", str(ini), "-r", "-"], stdin=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdin is not None and proc.stderr is not None
    _wait_for(proc.stderr, "replaying")
    ini.write_text(INI.replace("[regd]\n", f"[regd]\nstate_file = {b}\n"))
    proc.send_signal(signal.SIGHUP)
    _wait_for(proc.stderr, "takes effect at the next start only; still saving to")
    proc.stdin.write(LOG)
    proc.stdin.close()
    rest = proc.stderr.read()
    assert proc.wait(timeout=60) == EX_OK, rest
    assert a.exists() and not b.exists()
