#!/usr/bin/env python3
"""Print the figures quoted in drivers/can/PROTOCOL.md, computed from radreg.dbc.

    .venv/bin/python drivers/can/protocol_figures.py [--dbc drivers/can/radreg.dbc]

Everything numeric in PROTOCOL.md (resolutions, quantisation, ranges, frame
bits, bus loads) is printed here, from the DBC itself where the DBC defines it,
so the document and the file cannot silently disagree.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import cantools

HERE = Path(__file__).resolve().parent

# Reference noise of the issue (1 sigma) and the ASTERIX CAT048 resolutions.
NOISE_RANGE_M = 100.0
NOISE_ANGLE_DEG = 0.3
CAT048_RANGE_M = 1852.0 / 256.0
CAT048_AZ_DEG = 360.0 / 65536.0

US_PER_YEAR = 365.25 * 86400.0 * 1e6


def classic_bits(n_bytes: int, extended: bool = False) -> tuple[int, int]:
    """Bits of one classic data frame including the 3-bit intermission.

    Returns (bits without stuffing, worst case with stuffing). Stuff bits are
    inserted after 5 equal bits in SOF..CRC; the worst case is one per 4 bits
    after the first (the usual bound, e.g. Davis et al. 2007).
    """
    if extended:
        fixed = 67 + 8 * n_bytes  # SOF..EOF + IFS, 29-bit id
        stuffed_region = 54 + 8 * n_bytes
    else:
        fixed = 47 + 8 * n_bytes
        stuffed_region = 34 + 8 * n_bytes
    return fixed, fixed + (stuffed_region - 1) // 4


def fd_bits(n_bytes: int) -> tuple[int, int]:
    """Worst-case bits of one CAN FD frame (11-bit id, bit rate switch on).

    Returns (bits at the nominal rate, bits at the data rate). Nominal phase:
    SOF..BRS (17 bits) with up to 4 dynamic stuff bits, then CRC delimiter,
    ACK slot and delimiter, EOF, intermission (13 bits). Data phase: ESI, DLC,
    data with dynamic stuffing, stuff count (4) and CRC (17 or 21) with a fixed
    stuff bit before the stuff count and after every 4 bits.
    """
    nominal = 17 + (17 - 1) // 4 + 1 + 2 + 7 + 3
    crc = 17 if n_bytes <= 16 else 21
    dyn = 1 + 4 + 8 * n_bytes
    data = dyn + dyn // 4 + 4 + crc + math.ceil((4 + crc) / 4)
    return nominal, data


def signal_table(db: cantools.database.Database) -> None:
    print("## Signal resolutions (from the DBC)\n")
    print("| message | signal | bits | signed | resolution | unit | min | max |")
    print("|---|---|---|---|---|---|---|---|")
    for name in ("PlotA_R0", "PlotB_R0", "PlotFD_R0", "Bias_R0", "Heartbeat"):
        m = db.get_message_by_name(name)
        for s in m.signals:
            print(f"| {name} | {s.name} | {s.start}..{s.start + s.length - 1} ({s.length}) | "
                  f"{'yes' if s.is_signed else 'no'} | {s.scale:g} | {s.unit or ''} | "
                  f"{s.minimum:.15g} | {s.maximum:.15g} |")
    print()


def quantisation(db: cantools.database.Database) -> None:
    b = db.get_message_by_name("PlotB_R0")
    a = db.get_message_by_name("PlotA_R0")
    print("## Plot quantisation against the reference noise\n")
    print(f"Reference noise (1 sigma): range {NOISE_RANGE_M:g} m, angles {NOISE_ANGLE_DEG:g} deg.\n")
    print("| signal | resolution | CAT048 | quantisation std = res/sqrt(12) | std / noise "
          "| variance added | largest value |")
    print("|---|---|---|---|---|---|---|")
    rows = [("Range", "m", NOISE_RANGE_M, CAT048_RANGE_M),
            ("Azimuth", "deg", NOISE_ANGLE_DEG, CAT048_AZ_DEG),
            ("Elevation", "deg", NOISE_ANGLE_DEG, None)]
    for sig, unit, noise, cat in rows:
        s = b.get_signal_by_name(sig)
        q = s.scale / math.sqrt(12.0)
        ratio = q / noise
        cat_txt = f"{cat:.6g} {unit}" if cat else "(none)"
        print(f"| {sig} | {s.scale:.6g} {unit} | {cat_txt} | {q:.4g} {unit} | {ratio:.2e} | "
              f"{100.0 * ratio * ratio:.1e} % | {s.maximum:.10g} {unit} |")
    ts = a.get_signal_by_name("Timestamp")
    span_us = ts.maximum + 1
    print(f"\nTimestamp: {ts.length} bits of 1 us: wraps after {span_us:.0f} us = "
          f"{span_us / 1e6 / 86400.0:.1f} days = {span_us / US_PER_YEAR:.2f} years of mission time.")
    tr = a.get_signal_by_name("Track")
    print(f"Track: {tr.length} bits, 0..{tr.maximum:g} (the width of the CAT048 track number).\n")
    bias = db.get_message_by_name("Bias_R0")
    print("Bias page 0: " + ", ".join(
        f"{sig} {bias.get_signal_by_name(sig).scale:g} {bias.get_signal_by_name(sig).unit} "
        f"(+-{bias.get_signal_by_name(sig).maximum:g})"
        for sig in ("BiasRange", "BiasAzimuth", "BiasElevation")) + ".\n")


def bus_load(radars: int, tracks: int, rate_hz: float) -> None:
    print(f"## Frame sizes and bus load ({radars} radars x {tracks} tracks x {rate_hz:g} plot/s)\n")
    c8, c8w = classic_bits(8)
    fdn, fdd = fd_bits(16)
    print(f"Classic frame, 11-bit id, 8 data bytes: {c8} bits without stuffing, {c8w} worst case "
          f"(intermission included). One plot = 2 frames = {2 * c8w} bits worst case.")
    print(f"CAN FD frame, 11-bit id, 16 data bytes, BRS: {fdn} bits at the nominal rate + {fdd} bits "
          f"at the data rate, worst case.\n")
    plots = radars * tracks * rate_hz
    corr = (radars - 1) * tracks * rate_hz  # the main radar's plots are not corrected
    bias_frames = (radars - 1) * 2 * 1.0    # two pages per radar per second
    hb_frames = 11.0                        # one heartbeat burst per second
    print("| traffic | frames/s | 500 kbit/s | 1 Mbit/s |")
    print("|---|---|---|---|")

    def row(label: str, frames: float, bits: float) -> None:
        print(f"| {label} | {frames:.0f} | {100.0 * bits / 500e3:.1f} % | {100.0 * bits / 1e6:.1f} % |")

    row("plots (PlotA+PlotB)", 2 * plots, 2 * plots * c8w)
    row("corrected plots of the non-main radars", 2 * corr, 2 * corr * c8w)
    row("bias (2 pages per non-main radar per s) + heartbeat (11 pages per s)",
        bias_frames + hb_frames, (bias_frames + hb_frames) * c8w)
    total_frames = 2 * plots + 2 * corr + bias_frames + hb_frames
    row("all of it on one bus", total_frames, total_frames * c8w)
    for rate in (500e3, 1e6):
        cap = rate / (2 * c8w)
        print(f"\nAt {rate / 1e3:.0f} kbit/s a bus carries at most {cap:.0f} plots/s worst case "
              f"({0.5 * cap:.0f} plots/s at a 50 % load budget).", end="")
    print("\n")
    print("| CAN FD, plots only (PlotFD) | 500 k / 2 Mbit/s | 1 M / 5 Mbit/s |")
    print("|---|---|---|")
    t1 = plots * (fdn / 500e3 + fdd / 2e6)
    t2 = plots * (fdn / 1e6 + fdd / 5e6)
    print(f"| {plots:.0f} frames/s | {100.0 * t1:.1f} % | {100.0 * t2:.1f} % |\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dbc", type=Path, default=HERE / "radreg.dbc", help="the DBC file")
    ap.add_argument("--radars", type=int, default=8, help="radars on the bus (default 8)")
    ap.add_argument("--tracks", type=int, default=64, help="tracks per radar (default 64)")
    ap.add_argument("--rate", type=float, default=1.0, help="plots per track per second (default 1)")
    args = ap.parse_args()
    db = cantools.database.load_file(str(args.dbc))
    quantisation(db)
    bus_load(args.radars, args.tracks, args.rate)
    signal_table(db)


if __name__ == "__main__":
    main()
