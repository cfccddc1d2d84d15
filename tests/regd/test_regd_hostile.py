"""regd against generated hostile input (issue 9, "A hostile-input test").

Configurations (missing, empty, duplicate keys and sections, huge, NaN, inf,
hex, binary, NUL, long lines, CRLF) and candump logs (garbage, binary,
truncation, odd lengths, long lines, time jumps both ways, a burst of unknown
ids). Each outcome must be one of:
  - a one-line error ("regd: error: ...", one line per problem) with the
    documented exit code (78 for a configuration, 66 for a missing log), or
  - a run that exits 0 and whose counters account for every frame: the final
    status line has frames_read == frames_done == rx (the heartbeat's
    RxFrames), and frames_read + the skipped lines the end-of-replay summary
    reports == the lines the log holds that are not blank;
and never a sanitizer report or a death by signal (run it in the ASan build
too: ctest --test-dir build-asan -R regd_hostile).

Run by ctest (regd_hostile); by hand:
    REGD=build/tools/regd/regd .venv/bin/python -m pytest tests/regd/test_regd_hostile.py -q
The figures in docs/reliability-input.md come from
    REGD=build/tools/regd/regd .venv/bin/python tests/regd/test_regd_hostile.py --summary
"""
from __future__ import annotations

import os
import random
import re
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(os.environ.get("RADREG_SOURCE_DIR", Path(__file__).resolve().parents[2]))
REGD = os.environ.get("REGD", str(SRC / "build" / "tools" / "regd" / "regd"))
EX_OK, EX_DATAERR, EX_NOINPUT, EX_CONFIG = 0, 65, 66, 78
SANITIZER = re.compile(r"AddressSanitizer|UndefinedBehaviorSanitizer|runtime error:|LeakSanitizer")

MINIMAL = """[regd]
main_radar = 2
[radar.1]
site = 0, 0, 0
noise_r = 100
noise_az_deg = 0.3
noise_el_deg = 0.3
[radar.2]
site = 100, 50, 10
noise_r = 50
noise_az_deg = 0.2
noise_el_deg = 0.4
[can]
input = vcan0
"""


def hostile_configs() -> dict[str, bytes | None]:
    """name -> file contents (None: no file at all)."""
    rnd = random.Random(9)
    m = MINIMAL.encode()
    return {
        "missing": None,
        "empty": b"",
        "no_main_radar": m.replace(b"main_radar = 2\n", b""),
        "no_radars": b"[regd]\nmain_radar = 2\n[can]\ninput = vcan0\n",
        "duplicate_key": m + b"input = vcan1\n",
        "duplicate_section": m + b"[radar.1]\nsite = 1, 1, 1\n",
        "duplicate_deg_and_rad": m.replace(b"noise_r = 100\n", b"noise_r = 100\nnoise_az = 0.01\n"),
        "huge_comments": m + b"; comment\n" * 200_000,
        "huge_keys": m + b"".join(b"[estimator.k%d]\nx = 1\n" % i for i in range(3000)),
        "nan": m.replace(b"noise_r = 100", b"noise_r = nan"),
        "inf": m.replace(b"noise_r = 100", b"noise_r = inf"),
        "overflow": m.replace(b"noise_r = 100", b"noise_r = 1e400"),
        "underflow_period": m.replace(b"[regd]\n", b"[regd]\nsave_period_s = 1e-400\n"),
        "tiny_period": m.replace(b"[regd]\n", b"[regd]\nsave_period_s = 0.000001\n"),
        "hex": m.replace(b"site = 0, 0, 0", b"site = 0x10, 0, 0"),
        "hex_float": m.replace(b"noise_r = 100", b"noise_r = 0x1p6"),
        "trailing_garbage": m.replace(b"main_radar = 2", b"main_radar = 2 metres"),
        "negative": m.replace(b"noise_r = 100", b"noise_r = -100"),
        "binary": bytes(rnd.randrange(256) for _ in range(4096)),
        "binary_after_valid": m + bytes(rnd.randrange(256) for _ in range(512)),
        "nul_value": m.replace(b"main_radar = 2", b"main_radar = 2\0garbage"),
        # the tail past the old reader's 1023 bytes was read as a key
        "nul_comment_long": m + b"[output]\n;\0" + b"x" * 1021 + b"heartbeat = off\n",
        "long_line": m + b"name = " + b"y" * 5000 + b"\n",
        "long_comment": m + b"; " + b"z" * 100_000 + b"\n",
        "long_section": m + b"[" + b"s" * 300 + b"]\n",
        "crlf": m.replace(b"\n", b"\r\n"),
        "no_final_newline": m.rstrip(b"\n"),
        "utf8_bom": b"\xef\xbb\xbf" + m,
    }


def run(*args: str | Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([REGD, *map(str, args)], capture_output=True, text=True,
                          errors="replace", timeout=timeout)


def check_clean(p: subprocess.CompletedProcess[str]) -> None:
    assert p.returncode >= 0, f"killed by signal {-p.returncode}\n{p.stderr[-2000:]}"
    assert not SANITIZER.search(p.stderr), p.stderr[-4000:]
    lines = p.stderr.split("\n")
    assert lines[-1] == "", "the last message ends its line"
    for ln in lines[:-1]:  # one line per message, every line regd's
        assert ln.startswith("regd: "), f"not a regd log line: {ln[:200]!r}"


def config_outcome(path: Path) -> tuple[int, list[str]]:
    p = run("-c", path, "--check-config")
    check_clean(p)
    errs = [ln for ln in p.stderr.splitlines() if ln.startswith("regd: error:")]
    if p.returncode == EX_OK:
        assert not errs and p.stdout.rstrip().endswith(": ok"), p.stdout + p.stderr
    else:
        assert p.returncode == EX_CONFIG, (p.returncode, p.stderr[-2000:])
        assert errs and errs[-1] == "regd: error: invalid configuration: not started"
        assert len(errs) <= 66, "errors are capped (64 and a count)"
    return p.returncode, errs


CONFIG_EXPECT = {  # the ones that must be refused; the rest may load
    "missing", "empty", "no_main_radar", "no_radars", "duplicate_key", "duplicate_section",
    "duplicate_deg_and_rad", "huge_keys", "nan", "inf", "overflow", "underflow_period",
    "tiny_period", "hex", "hex_float", "trailing_garbage", "negative", "binary",
    "binary_after_valid", "nul_value", "nul_comment_long", "long_line", "long_comment",
    "long_section",
}


@pytest.mark.parametrize("name", sorted(hostile_configs()))
def test_hostile_configuration(tmp_path: Path, name: str) -> None:
    data = hostile_configs()[name]
    path = tmp_path / "regd.ini"
    if data is not None:
        path.write_bytes(data)
    rc, errs = config_outcome(path)
    if name in CONFIG_EXPECT:
        assert rc == EX_CONFIG, f"{name} was accepted"
    else:
        assert rc == EX_OK, errs
        # and a configuration that loads runs: every frame accounted for
        log = tmp_path / "one.log"
        log.write_text("(1.000000) vcan0 123#00\n")
        account(run("-c", path, "-r", log, "--no-state"), log.read_bytes())


# ---- logs --------------------------------------------------------------------------

def status_counters(stderr: str) -> dict[str, int]:
    lines = [ln for ln in stderr.splitlines() if "status: state=" in ln]
    assert lines, "no final status line"
    return {k: int(v) for k, v in re.findall(r"\b([a-z_]+)=(\d+)\b", lines[-1])}


def _blank_or_comment(line: bytes) -> bool:
    """As rr_candump_parse sees it: RR_CANDUMP_SKIP, in no counter."""
    body = (line[:-1] if line.endswith(b"\r") else line).lstrip(b" \t")
    return body == b"" or body.startswith(b"#")


def account(p: subprocess.CompletedProcess[str], log: bytes) -> dict[str, int]:
    check_clean(p)
    c = status_counters(p.stderr)
    # a log with lines but not one frame is not a success (exit 65, EX_DATAERR,
    # with its one error line); anything else replays and exits 0
    if c["frames_read"] == 0 and re.search(r": \d+ lines were not candump frames", p.stderr):
        assert p.returncode == EX_DATAERR, p.stderr[-2000:]
        assert len([ln for ln in p.stderr.splitlines() if ln.startswith("regd: error:")]) == 1
    else:
        assert p.returncode == EX_OK, p.stderr[-2000:]
    assert c["frames_read"] == c["frames_done"], c
    assert c["rx"] == c["frames_read"] % 2**32, c
    m = re.search(r": (\d+) lines were not candump frames and were skipped", p.stderr)
    skipped = int(m.group(1)) if m else 0
    # every line that is not blank or a comment ('#') is a frame or a skipped line (a last line
    # without '\n' counts; a line longer than the 1 MiB buffer is one or more
    # skipped lines, so it is compared as at least)
    lines = [ln for ln in log.split(b"\n") if not _blank_or_comment(ln)]
    long_lines = sum(1 for ln in lines if len(ln) >= 1 << 20)
    if long_lines == 0:
        assert c["frames_read"] + skipped == len(lines), (c["frames_read"], skipped, len(lines))
    else:
        assert c["frames_read"] + skipped >= len(lines), (c["frames_read"], skipped, len(lines))
    c["skipped_lines"] = skipped
    return c


@pytest.fixture(scope="module")
def paper(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("paper")
    subprocess.run([sys.executable, "-m", "radsim", "simulate", str(SRC / "scenarios" / "paper.toml"),
                    "--out", str(out), "-q", "--duration", "300"], check=True)
    from radsim import regdconf
    regdconf.write_regd_ini(out / "scenario.json", out / "regd.ini", state_file="")
    return out


def _stamp(line: bytes, shift_us: int) -> bytes:
    m = re.match(rb"\((\d+)\.(\d{6})\)(.*)", line, re.S)
    if not m:
        return line
    t = int(m.group(1)) * 1_000_000 + int(m.group(2)) + shift_us
    return b"(%d.%06d)%s" % (t // 1_000_000, t % 1_000_000, m.group(3))


def hostile_logs(clean: bytes) -> dict[str, bytes]:
    rnd = random.Random(9)
    lines = clean.splitlines(keepends=True)
    half = len(lines) // 2
    garbage_text = b"".join(
        bytes(rnd.choice(b"0123456789ABCDEF#().vcan ") for _ in range(rnd.randrange(1, 60))) + b"\n"
        for _ in range(2000))
    odd = b"".join(b"(%d.000000) vcan0 10%d#%s\n" % (1 + i, i % 8, b"A" * (2 * (i % 9) + 1))
                   for i in range(500))
    unknown = b"".join(b"(%d.%06d) vcan0 7FF#0011223344556677\n" % (100 + i // 1000, i % 1000 * 1000)
                       for i in range(100_000))
    jumps_fwd = b"".join(lines[:half]) + b"".join(_stamp(ln, 23 * 3600 * 10**6) for ln in lines[half:])
    jumps_back = b"".join(lines[:half]) + b"".join(_stamp(ln, -3600 * 10**6) for ln in lines[half:])
    jumps_both = (b"".join(lines[:half // 2]) + _stamp(lines[half // 2], 23 * 3600 * 10**6)
                  + _stamp(lines[half // 2 + 1], -10**9) + b"".join(lines[half // 2 + 2:]))
    return {
        "clean": clean,
        "garbage_text": garbage_text,
        "binary": bytes(rnd.randrange(256) for _ in range(200_000)),
        "interleaved_garbage": b"".join(ln + (b"\x00\xff garbage\n" if i % 7 == 0 else b"")
                                        for i, ln in enumerate(lines)),
        "truncated_mid_line": clean[: len(clean) // 2 + 17],
        "odd_lengths": odd,
        "long_line": lines[0] + b"(1.0) vcan0 123#" + b"A" * (3 << 20) + b"\n" + b"".join(lines[1:50]),
        "empty_lines_and_crlf": b"".join(ln.replace(b"\n", b"\r\n") + b"\n" for ln in lines[:500]),
        "time_jump_forward_23h": jumps_fwd,
        "time_jump_back_1h": jumps_back,
        "time_jump_both_ways": jumps_both,
        "unknown_id_burst": b"".join(lines[:half]) + unknown + b"".join(lines[half:]),
        "empty": b"",
    }


@pytest.mark.parametrize("name", sorted(hostile_logs(b"(1.000000) vcan0 123#00\n" * 8)))
def test_hostile_log(paper: Path, tmp_path: Path, name: str) -> None:
    data = hostile_logs((paper / "plots.log").read_bytes())[name]
    log = tmp_path / "in.log"
    log.write_bytes(data)
    p = run("-c", paper / "regd.ini", "-r", log, "--no-state", "-o", tmp_path / "out.log",
            "-e", tmp_path / "est.jsonl", timeout=280)
    account(p, data)


def test_missing_log_is_one_line_and_66(paper: Path, tmp_path: Path) -> None:
    p = run("-c", paper / "regd.ini", "-r", tmp_path / "nope.log", "--no-state")
    check_clean(p)
    assert p.returncode == EX_NOINPUT
    assert [ln for ln in p.stderr.splitlines() if ln.startswith("regd: error:")] == [
        f"regd: error: {tmp_path / 'nope.log'}: cannot open the replay log: No such file or directory"]


def summary() -> int:
    """Print the table of docs/reliability-input.md (every figure from this run)."""
    import tempfile
    with tempfile.TemporaryDirectory() as t:
        d = Path(t)
        print("| configuration | exit | errors |")
        print("|---|---|---|")
        for name, data in sorted(hostile_configs().items()):
            path = d / "regd.ini"
            path.unlink(missing_ok=True)
            if data is not None:
                path.write_bytes(data)
            rc, errs = config_outcome(path)
            first = errs[0][len("regd: error: "):].replace(str(path), "FILE")[:70] if errs else ""
            print(f"| {name} | {rc} | {len(errs)}{': ' + first.replace('|', '/') if first else ''} |")
        sim = d / "sim"
        subprocess.run([sys.executable, "-m", "radsim", "simulate",
                        str(SRC / "scenarios" / "paper.toml"), "--out", str(sim), "-q",
                        "--duration", "300"], check=True)
        from radsim import regdconf
        regdconf.write_regd_ini(sim / "scenario.json", sim / "regd.ini", state_file="")
        print()
        print("| log | bytes | exit | frames_read = frames_done | skipped lines | unknown_id | "
              "time_backwards | plots | corrected |")
        print("|---|---|---|---|---|---|---|---|---|")
        for name, data in hostile_logs((sim / "plots.log").read_bytes()).items():
            log = d / "in.log"
            log.write_bytes(data)
            p = run("-c", sim / "regd.ini", "-r", log, "--no-state", "-o", d / "out.log",
                    "-e", d / "est.jsonl", timeout=280)
            c = account(p, data)
            print(f"| {name} | {len(data)} | {p.returncode} | {c['frames_read']} | "
                  f"{c['skipped_lines']} | {c['unknown_id']} | {c['time_backwards']} | "
                  f"{c['plots']} | {c['corrected']} |")
    return 0


if __name__ == "__main__":
    if "--summary" in sys.argv:
        sys.exit(summary())
    sys.exit(pytest.main([__file__, "-q"]))
