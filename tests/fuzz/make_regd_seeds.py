#!/usr/bin/env python3
"""Write the seed corpora of fuzz_regd_config and fuzz_regd_state (tests/fuzz/corpus/).

    REGD=build/tools/regd/regd .venv/bin/python tests/fuzz/make_regd_seeds.py

corpus/fuzz_regd_config/: regd's commented example (tools/regd/regd.ini), a
minimal file, one with every section, and hostile variants (hex and inf
numbers, a NUL, a long comment line, duplicate keys, tiny periods).
corpus/fuzz_regd_state/: state files written by regd itself after a short
replay of scenarios/paper.toml (one radar, IGMSR; and with a KF comparison),
their truncations, and a header whose version field holds a newline. Deterministic but for the save time field in the header.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(__file__).resolve().parent / "corpus"
REGD = os.environ.get("REGD", str(ROOT / "build" / "tools" / "regd" / "regd"))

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

FULL = MINIMAL + """output = vcan1
fd = on
part_gap_ms = 50
rcvbuf_kib = 1024
[estimator]
kind = igmsr
compare = msr, kf
window = 64
[estimator.kf]
q_r = 1
[radar.1.estimator]
window = 32
[pairing]
gate_chi2 = 16
max_gap_s = 2
sample_method = exact
[output]
bias_period_s = 1
corrected_plots = on
correct_when = always
[status]
valid_min_samples = 30
stale_after_s = 30
"""


def configs() -> dict[str, bytes]:
    m = MINIMAL.encode()
    return {
        "example.ini": (ROOT / "tools" / "regd" / "regd.ini").read_bytes(),
        "minimal.ini": m,
        "full.ini": FULL.encode(),
        "hex.ini": m.replace(b"site = 0, 0, 0", b"site = 0x10, 0, 0"),
        "inf.ini": m.replace(b"noise_r = 100", b"noise_r = inf"),
        "nul_value.ini": m.replace(b"main_radar = 2", b"main_radar = 2\0garbage"),
        "nul_comment.ini": m + b"[output]\n;\0" + b"x" * 1021 + b"heartbeat = off\n",
        "long_line.ini": m + b"name = " + b"y" * 1500 + b"\n",
        "duplicate.ini": m + b"input = vcan1\n",
        "tiny_period.ini": m.replace(b"[regd]\n", b"[regd]\nsave_period_s = 0.000001\n"),
        "crlf.ini": m.replace(b"\n", b"\r\n"),
    }


def version_with_newline(header: bytes) -> bytes:
    """The header with its radreg version field (bytes 16..31) set to
    "0.1.0" and a newline (fuzz_regd_state found regd copying it into the
    one-line log message)."""
    b = bytearray(header)
    b[16:32] = b"0.1.0\n".ljust(16, b"\0")
    return bytes(b)


def states(tmp: Path) -> dict[str, bytes]:
    sys.path.insert(0, str(ROOT / "tools"))
    sim = tmp / "sim"
    subprocess.run([sys.executable, "-m", "radsim", "simulate", str(ROOT / "scenarios" / "paper.toml"),
                    "--out", str(sim), "-q", "--duration", "120"], check=True)
    out: dict[str, bytes] = {}
    from radsim import regdconf
    for name, compare in (("igmsr", ()), ("igmsr_kf", ("kf",))):
        ini = tmp / f"{name}.ini"
        regdconf.write_regd_ini(sim / "scenario.json", ini, state_file="", compare=compare)
        state = tmp / f"{name}.bin"
        subprocess.run([REGD, "-c", str(ini), "-r", str(sim / "plots.log"), "--state", str(state),
                        "-q"], check=True)
        data = state.read_bytes()
        out[f"{name}.bin"] = data
        if name == "igmsr":
            out["header_only.bin"] = data[:68]
            out["half.bin"] = data[: len(data) // 2]
            # a version field with a newline: rejected with a one-line reason
            out["version_with_newline.bin"] = version_with_newline(data[:68])
    return out


def main() -> int:
    (OUT / "fuzz_regd_config").mkdir(parents=True, exist_ok=True)
    for name, data in configs().items():
        (OUT / "fuzz_regd_config" / name).write_bytes(data)
    (OUT / "fuzz_regd_state").mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as t:
        for name, data in states(Path(t)).items():
            (OUT / "fuzz_regd_state" / name).write_bytes(data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
