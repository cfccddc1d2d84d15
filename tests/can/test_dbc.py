"""Checks of drivers/can/radreg.dbc with cantools, and of logs the C codec writes.

Run by ctest (test can_dbc_py) as ``RADREG_PYTHON -m pytest tests/can/test_dbc.py``
with RADREG_C_LOG / RADREG_C_EXPECT naming the log and expectation file made by
tests/can/write_log (fixture can_c_log). Run alone, the tests that need those
files are skipped; the DBC checks run everywhere.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import cantools
import pytest

ROOT = Path(__file__).resolve().parents[2]
DBC = ROOT / "drivers" / "can" / "radreg.dbc"
PROTOCOL = ROOT / "drivers" / "can" / "PROTOCOL.md"

# The message table of the assignment: (name prefix, base id, length, FD?).
LAYOUTS = [
    ("PlotA", 0x100, 8, False),
    ("PlotB", 0x108, 8, False),
    ("PlotFD", 0x110, 16, True),
    ("CorrPlotA", 0x180, 8, False),
    ("CorrPlotB", 0x188, 8, False),
    ("CorrPlotFD", 0x190, 16, True),
    ("Bias", 0x200, 8, False),
    ("Platform", 0x210, 8, False),  # issue 13: the extended platform model
]


@pytest.fixture(scope="module")
def db() -> Any:
    return cantools.database.load_file(str(DBC))


def signature(msg: Any) -> list[tuple[Any, ...]]:
    """Everything about a message's signals that must be equal across radars."""
    return sorted(
        (s.name, s.start, s.length, s.byte_order, s.is_signed, s.scale, s.offset, s.minimum,
         s.maximum, s.unit, s.is_multiplexer, tuple(s.multiplexer_ids or ()),
         tuple(sorted((int(k), str(v)) for k, v in (s.choices or {}).items())))
        for s in msg.signals)


def test_message_table(db: Any) -> None:
    names = {m.name: m for m in db.messages}
    assert len(db.messages) == 8 * len(LAYOUTS) + 1
    for prefix, base, length, fd in LAYOUTS:
        for n in range(8):
            m = names[f"{prefix}_R{n}"]
            assert m.frame_id == base + n
            assert m.length == length
            assert m.is_fd == fd
            assert not m.is_extended_frame
    hb = names["Heartbeat"]
    assert (hb.frame_id, hb.length, hb.is_fd) == (0x700, 8, False)


def test_eight_copies_identical(db: Any) -> None:
    for prefix, _, _, _ in LAYOUTS:
        ref = signature(db.get_message_by_name(f"{prefix}_R0"))
        for n in range(1, 8):
            assert signature(db.get_message_by_name(f"{prefix}_R{n}")) == ref, f"{prefix}_R{n}"
    # corrected plots share the plot layouts
    for a, b in (("PlotA", "CorrPlotA"), ("PlotB", "CorrPlotB"), ("PlotFD", "CorrPlotFD")):
        assert signature(db.get_message_by_name(f"{a}_R0")) == signature(db.get_message_by_name(f"{b}_R0"))


def test_senders(db: Any) -> None:
    for n in range(8):
        for prefix in ("PlotA", "PlotB", "PlotFD"):
            assert db.get_message_by_name(f"{prefix}_R{n}").senders == [f"Radar{n}"]
        for prefix in ("CorrPlotA", "CorrPlotB", "CorrPlotFD", "Bias", "Platform"):
            assert db.get_message_by_name(f"{prefix}_R{n}").senders == ["Regd"]


def pages(msg: Any) -> dict[int | None, list[Any]]:
    muxes = sorted({v for s in msg.signals for v in (s.multiplexer_ids or [])})
    if not muxes:
        return {None: list(msg.signals)}
    return {v: [s for s in msg.signals if not s.multiplexer_ids or v in s.multiplexer_ids] for v in muxes}


def test_every_frame_fits_its_dlc_without_overlap(db: Any) -> None:
    for msg in db.messages:
        for page, sigs in pages(msg).items():
            used: set[int] = set()
            for s in sigs:
                assert s.byte_order == "little_endian", f"{msg.name}.{s.name}"
                bits = set(range(s.start, s.start + s.length))
                assert max(bits) < 8 * msg.length, f"{msg.name}.{s.name} beyond the DLC"
                assert not (bits & used), f"{msg.name} page {page}: {s.name} overlaps"
                used |= bits


def test_signal_names_are_plain_camel_case(db: Any) -> None:
    for msg in db.messages:
        for s in msg.signals:
            assert re.fullmatch(r"[A-Z][A-Za-z0-9]*", s.name), s.name


def test_required_resolutions(db: Any) -> None:
    """No coarser than ASTERIX CAT048 (range 1/256 NM, azimuth 360/2^16 deg)."""
    b = db.get_message_by_name("PlotB_R0")
    assert b.get_signal_by_name("Range").scale <= 1852.0 / 256.0
    assert b.get_signal_by_name("Azimuth").scale <= 360.0 / 65536.0
    assert b.get_signal_by_name("Elevation").scale <= 360.0 / 65536.0
    assert b.get_signal_by_name("Elevation").minimum == -90
    assert b.get_signal_by_name("Elevation").maximum == 90
    ts = db.get_message_by_name("PlotA_R0").get_signal_by_name("Timestamp")
    assert ts.unit == "us" and ts.scale == 1
    assert (ts.maximum + 1) / 1e6 / 86400 / 365.25 > 5, "timestamp must last years"


def test_value_tables(db: Any) -> None:
    bias = db.get_message_by_name("Bias_R0")
    est = {int(k): str(v) for k, v in bias.get_signal_by_name("Estimator").choices.items()}
    assert est == {0: "IGMSR", 1: "MSR", 2: "LS", 3: "RLS", 4: "KF", 5: "IGMSR_T", 6: "CVKF",
                   7: "IGMSR_A"}
    st = {int(k): str(v) for k, v in bias.get_signal_by_name("Status").choices.items()}
    assert st == {0: "Converging", 1: "Valid", 2: "Stale", 3: "Reset"}
    hb = db.get_message_by_name("Heartbeat")
    state = {int(k): str(v) for k, v in hb.get_signal_by_name("State").choices.items()}
    assert state == {0: "Starting", 1: "Running", 2: "Degraded", 3: "Stopping"}
    assert hb.get_signal_by_name("Page").is_multiplexer
    assert len(pages(hb)) == 15  # 0..10, and 11..14 added within protocol 1


def test_protocol_md_figures_are_current() -> None:
    """Every table row protocol_figures.py prints for sections 7 and 8 is in PROTOCOL.md."""
    out = subprocess.run([sys.executable, str(ROOT / "drivers" / "can" / "protocol_figures.py")],
                         check=True, capture_output=True, text=True).stdout
    doc = PROTOCOL.read_text()
    rows = [ln for ln in out.splitlines()
            if ln.startswith("| Range") or ln.startswith("| Azimuth |") or ln.startswith("| Elevation |")
            or ln.startswith("| plots") or ln.startswith("| corrected") or ln.startswith("| bias")
            or ln.startswith("| all of it")]
    assert len(rows) >= 7
    for row in rows:
        assert row in doc, f"PROTOCOL.md is stale; rerun protocol_figures.py: {row}"


# ---- logs written by the C codec ---------------------------------------------------

def c_files() -> tuple[Path, Path]:
    log, exp = os.environ.get("RADREG_C_LOG"), os.environ.get("RADREG_C_EXPECT")
    if not log or not exp:
        pytest.skip("RADREG_C_LOG / RADREG_C_EXPECT not set (run through ctest)")
    return Path(log), Path(exp)


def parse_expect(path: Path) -> list[tuple[str, int, dict[str, float]]]:
    rows = []
    for line in path.read_text().splitlines():
        name, fid, *kv = line.split()
        rows.append((name, int(fid, 16), {k: float(v) for k, v in (x.split("=") for x in kv)}))
    return rows


def test_c_log_decodes_with_cantools(db: Any) -> None:
    log, exp = c_files()
    want = parse_expect(exp)
    lines = log.read_text().splitlines()
    assert len(lines) == len(want) > 0
    pat = re.compile(r"^\((\d+)\.(\d{6})\) vcan0 ([0-9A-F]{3})(##?)([0-9A-F]?)([0-9A-F]*)$")
    for line, (name, fid, values) in zip(lines, want):
        m = pat.match(line)
        assert m, line
        assert int(m.group(3), 16) == fid
        msg = db.get_message_by_frame_id(fid)
        assert msg.name == name
        data = bytes.fromhex(m.group(6) if m.group(4) == "##" else m.group(5) + m.group(6))
        assert (m.group(4) == "##") == msg.is_fd, line
        decoded = msg.decode(data, decode_choices=False)
        assert set(decoded) == set(values), line
        for sig, v in values.items():
            scale = msg.get_signal_by_name(sig).scale
            assert abs(decoded[sig] - v) <= scale / 2 * (1 + 1e-9), f"{line}: {sig} {decoded[sig]} vs {v}"


def test_c_log_with_cantools_cli(db: Any) -> None:
    """`python -m cantools decode` reads the C log and decodes every frame."""
    log, _ = c_files()
    res = subprocess.run([sys.executable, "-m", "cantools", "decode", str(DBC)], stdin=log.open(),
                         check=True, capture_output=True, text=True)
    n_frames = len(log.read_text().splitlines())
    decoded = [ln for ln in res.stdout.splitlines() if ln.endswith(" ::")]
    assert len(decoded) == n_frames
    assert "Unknown frame id" not in res.stdout and "Wrong data size" not in res.stdout


def test_c_log_with_can_utils() -> None:
    """can-utils' own log2asc reads the C log (all frames, FD ones as CANFD)."""
    log, _ = c_files()
    tool = shutil.which("log2asc")
    if tool is None:
        pytest.skip("log2asc (can-utils) not installed")
    res = subprocess.run([tool, "-I", str(log), "vcan0"], check=True, capture_output=True, text=True)
    text = log.read_text().splitlines()
    body = [ln for ln in res.stdout.splitlines() if re.match(r"^\s*\d+\.\d+ ", ln)]
    assert len(body) == len(text)
    assert sum("CANFD" in ln for ln in body) == sum("##" in ln for ln in text) > 0
