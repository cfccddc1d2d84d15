"""regd(8) is kept in step with `regd --help` and with the option table regd
parses (main.c's getopt_long table): the same options, the same exit
statuses, the same signals; groff reads it without a warning; it is
installed.

Run by ctest (regd_manpage) with REGD set; by hand:
    REGD=build/tools/regd/regd .venv/bin/python -m pytest tests/regd/test_manpage.py -q
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

SRC = Path(os.environ.get("RADREG_SOURCE_DIR", Path(__file__).resolve().parents[2]))
REGD = os.environ.get("REGD", str(SRC / "build" / "tools" / "regd" / "regd"))
MAN = SRC / "tools" / "regd" / "regd.8"
OPT = re.compile(r"(?<![\w-])(--[a-z][a-z-]*|-[a-zA-Z])(?![\w-])")


def help_sections() -> dict[str, list[str]]:
    text = subprocess.run([REGD, "--help"], capture_output=True, text=True, check=True).stdout
    out: dict[str, list[str]] = {}
    cur = ""
    for line in text.splitlines():
        if line and not line[0].isspace():
            cur = line.strip()
            out[cur] = []
        elif cur:
            out[cur].append(line)
    return out


def man_sections() -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    cur = ""
    for line in MAN.read_text().splitlines():
        line = line.replace("\\-", "-")
        if line.startswith(".SH "):
            cur = line[4:].strip().strip('"')
            out[cur] = []
        elif cur:
            out[cur].append(line)
    return out


def help_options() -> set[str]:
    opts: set[str] = set()
    for line in help_sections()["OPTIONS"]:
        # "    -c, --config FILE   text": the option names come before the text.
        head = re.match(r"^\s+((?:-[a-zA-Z], )?--?[a-zA-Z][a-z-]*)", line)
        if head:
            opts.update(OPT.findall(head.group(1)))
    return opts


def man_options() -> set[str]:
    opts: set[str] = set()
    lines = man_sections()["OPTIONS"]
    for i, line in enumerate(lines):
        if i > 0 and lines[i - 1].startswith(".TP"):
            opts.update(OPT.findall(re.sub(r"\\f[BIR]", "", line)))
    return opts


def getopt_options() -> set[str]:
    main = (SRC / "tools" / "regd" / "main.c").read_text()
    longs = {"--" + m for m in re.findall(r'\{"([a-z-]+)", (?:no|required)_argument', main)}
    shorts = re.search(r'getopt_long\(argc, argv, "([^"]+)"', main)
    assert shorts
    return longs | {"-" + c for c in shorts.group(1) if c.isalpha()}


def test_options_match_help_and_getopt() -> None:
    h, m, g = help_options(), man_options(), getopt_options()
    assert "--config" in h and "-c" in h and "--no-state" in h
    assert h == g, f"--help vs main.c: only in --help {h - g}, only in main.c {g - h}"
    assert m == h, f"regd.8 vs --help: only in regd.8 {m - h}, only in --help {h - m}"


def test_exit_statuses_match() -> None:
    h = {int(x) for x in re.findall(r"^\s+(\d+)\s", "\n".join(help_sections()["EXIT STATUS"]),
                                    re.M)}
    m = {int(x) for x in re.findall(r"^\.B (\d+)$", "\n".join(man_sections()["EXIT STATUS"]),
                                    re.M)}
    assert h and h == m


def test_signals_match() -> None:
    sig = re.compile(r"\bSIG[A-Z0-9]+\b")
    h = set(sig.findall("\n".join(help_sections()["SIGNALS"])))
    m = set(sig.findall("\n".join(man_sections()["SIGNALS"])))
    assert h == m == {"SIGTERM", "SIGINT", "SIGHUP", "SIGUSR1"}


def test_config_sections_named() -> None:
    body = "\n".join(man_sections()["CONFIGURATION"])
    for sec in re.findall(r"^\s+(\[[a-z.]+\])", "\n".join(help_sections()["CONFIGURATION FILE"]),
                          re.M):
        assert sec in body, sec


@pytest.mark.skipif(shutil.which("groff") is None, reason="no groff")
def test_groff_reads_it_without_warnings() -> None:
    p = subprocess.run(["groff", "-man", "-Tutf8", "-ww", "-z", str(MAN)], capture_output=True,
                       text=True)
    assert p.returncode == 0 and p.stderr == "", p.stderr


def test_installed_with_the_daemon() -> None:
    install = Path(REGD).resolve().parent / "cmake_install.cmake"
    text = install.read_text()
    assert "share/man/man8" in text and "regd.8" in text
