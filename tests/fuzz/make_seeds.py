#!/usr/bin/env python3
"""Write the committed seed corpora of the fuzz targets (tests/fuzz/corpus/).

    .venv/bin/python tests/fuzz/make_seeds.py

corpus/fuzz_can_frame/: frame streams in the input encoding of fuzz_can_frame.c
(a configuration byte, then per frame flags, id lo, id hi, len, gap, data), made from valid messages encoded with
cantools from the DBC: plot pairs, FD plots, bias pages, heartbeat pages, plus
a few streams with losses and duplicates. corpus/fuzz_candump/: can-utils log lines
(tests/can/data/canutils.log split up) and lines made from the same messages.
Deterministic: the same files every run.
"""
from __future__ import annotations

import random
from pathlib import Path

import cantools

ROOT = Path(__file__).resolve().parents[2]
DBC = ROOT / "drivers" / "can" / "radreg.dbc"
OUT = Path(__file__).resolve().parent / "corpus"

FLAG_FD, FLAG_BRS = 0x08, 0x10


def frame(msg: cantools.database.Message, values: dict, gap: int = 1) -> bytes:
    data = msg.encode(values, strict=True)
    flags = FLAG_FD | FLAG_BRS if msg.is_fd else 0
    return bytes([flags, msg.frame_id & 0xFF, msg.frame_id >> 8, len(data), gap]) + data


def main() -> None:
    db = cantools.database.load_file(str(DBC))
    rng = random.Random(7)
    m = db.get_message_by_name

    def plot_values(counter: int) -> tuple[dict, dict]:
        a = {"Counter": counter, "Track": rng.randint(0, 4095), "Timestamp": rng.randint(0, 2**48 - 1)}
        b = {"Counter": counter, "Range": rng.uniform(0, 524287.5), "Azimuth": rng.uniform(0, 359.99),
             "Elevation": rng.uniform(-90, 90), "Quality": rng.randint(0, 255)}
        return a, b

    streams: dict[str, bytes] = {}
    for n in range(8):
        a, b = plot_values(n)
        streams[f"pair_r{n}"] = frame(m(f"PlotA_R{n}"), a) + frame(m(f"PlotB_R{n}"), b)
    a, b = plot_values(3)
    streams["corr_pair"] = frame(m("CorrPlotA_R5"), a) + frame(m("CorrPlotB_R5"), b)
    streams["fd_plot"] = frame(m("PlotFD_R2"), {**a, **b})
    streams["corr_fd_plot"] = frame(m("CorrPlotFD_R7"), {**a, **b})
    a1, b1 = plot_values(1)
    a2, b2 = plot_values(2)
    streams["lost_b"] = frame(m("PlotA_R1"), a1) + frame(m("PlotA_R1"), a2) + frame(m("PlotB_R1"), b2)
    streams["lost_a"] = frame(m("PlotA_R1"), a1) + frame(m("PlotB_R1"), b1) + frame(m("PlotB_R1"), b2)
    streams["mismatch"] = frame(m("PlotA_R4"), a1) + frame(m("PlotB_R4"), b2)
    streams["duplicates"] = (frame(m("PlotA_R6"), a1) * 2) + (frame(m("PlotB_R6"), b1) * 2)
    streams["late"] = bytes([20]) + frame(m("PlotA_R0"), a1) + frame(m("PlotB_R0"), b1, gap=255)
    streams["interleave"] = (frame(m("PlotA_R0"), a1) + frame(m("PlotA_R3"), a2)
                             + frame(m("PlotB_R3"), b2) + frame(m("PlotB_R0"), b1))
    streams["bias_pages"] = (
        frame(m("Bias_R3"), {"Page": 0, "Counter": 4, "Status": 1, "BiasRange": -250.5,
                             "BiasAzimuth": 0.8, "BiasElevation": -1.1})
        + frame(m("Bias_R3"), {"Page": 1, "Counter": 4, "Status": 1, "Estimator": 5,
                               "Quality": 0.9, "Samples": 12345}))
    hb = m("Heartbeat")
    burst = frame(hb, {"Page": 0, "State": 1, "Sequence": 42, "ProtocolVersion": 1, "MainRadar": 2})
    for page, name in enumerate([s.name for s in hb.signals
                                 if s.multiplexer_ids and s.multiplexer_ids[0] > 0], start=1):
        burst += frame(hb, {"Page": page, "State": 1, "Sequence": 42, name: 1000 + page})
    streams["heartbeat_burst"] = burst
    streams["error_frame"] = bytes([0x04, 0x04, 0x00, 8, 1]) + bytes(8)
    streams["bad_dlc"] = bytes([0, 0x00, 0x01, 7, 1]) + bytes(7)
    streams["fd_in_classic"] = bytes([FLAG_FD, 0x00, 0x01, 8, 1]) + bytes(8)

    d = OUT / "fuzz_can_frame"
    d.mkdir(parents=True, exist_ok=True)
    for name, blob in streams.items():
        config = b"" if name == "late" else bytes([0])  # first byte: max_gap_us / 100
        (d / f"{name}.bin").write_bytes(config + blob)

    d = OUT / "fuzz_candump"
    d.mkdir(parents=True, exist_ok=True)
    log = (ROOT / "tests" / "can" / "data" / "canutils.log").read_text().splitlines()
    for i, chunk in enumerate(range(0, len(log), 4)):
        (d / f"canutils_{i}.log").write_text("\n".join(log[chunk:chunk + 4]) + "\n")
    extra = [
        "# comment\n\n(1700000000.000001) vcan0 100#53000000CA9A3B00\r\n",
        "(1700000000.000002) can1 110##5" + "00" * 16 + " T\n",
        "(1700000000.000003) vcan0 1FFFFFFF#R8 R\n",
        "(1700000000.000004) vcan0 20000080#0000000000000000\n",
        "(9223372036853.999999) longifname01234 123#1122334455667788_F\n",
        "(1700000000.000005) vcan0 12345678##7" + "AB" * 64 + "\n",
    ]
    for i, text in enumerate(extra):
        (d / f"extra_{i}.log").write_text(text)


if __name__ == "__main__":
    main()
