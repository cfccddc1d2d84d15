#!/usr/bin/env python3
"""Write the seed corpus of fuzz_pairing (tests/fuzz/corpus/fuzz_pairing/).

    python3 tests/fuzz/make_pairing_seeds.py

The input encoding is fuzz_pairing.c's: an 8-byte header (main radar, radar
mask, estimator kind, track timeout code, max gap code, jump_plots,
clock_reset_plots, flags) and 16-byte records (op, radar, track, time,
range, azimuth, elevation, quality). The seeds are small two- and
three-radar scenes: ordinary traffic, a stuck timestamp bit, a clock reset,
times near the int64 limits. Deterministic: the same files every run.
"""
from __future__ import annotations

import random
import struct
from pathlib import Path

OUT = Path(__file__).resolve().parent / "corpus" / "fuzz_pairing"
PUSH, NEAR, FLUSH, SHIFT = 0, 1, 2, 3


def rec(op: int, radar: int, track: int, t: int, r: int, az: int, el: int, q: int = 0) -> bytes:
    return bytes([op, radar]) + struct.pack("<Hq", track, t) + bytes([r, az, el, q])


def header(main: int, mask: int, kind: int = 0, window16: bool = True) -> bytes:
    # timeout code 4 (60 s), gap code 3 (10 s), jump 2, reset 3
    return bytes([main, mask, kind, 4, 3, 1, 2, 1 if window16 else 0])


def scene(rng: random.Random, radars: list[int], scans: int, t0: int) -> list[tuple[int, int, int, int]]:
    plots = []
    for r in radars:
        period = 2_000_000 + 700_000 * r
        for k in range(scans):
            for tgt in range(3):
                t = t0 + k * period + tgt * 150_000 + r * 10_000
                plots.append((t, r, 100 * r + tgt, 40 + 30 * tgt))
    plots.sort()
    return plots


def main() -> None:
    rng = random.Random(11)
    OUT.mkdir(parents=True, exist_ok=True)
    seeds: dict[str, bytes] = {}
    base = scene(rng, [0, 1], 12, 1_000_000_000)
    body = b"".join(rec(PUSH, r, trk, t, rv, 60 + r, 130) for t, r, trk, rv in base)
    seeds["two_radars"] = header(0, 0b11) + body + rec(FLUSH, 0, 0, 0, 0, 0, 0)
    stuck = list(base)
    i = len(stuck) // 2
    body = b"".join(rec(PUSH, r, trk, t, rv, 60 + r, 130) for t, r, trk, rv in stuck[:i])
    body += rec(PUSH, 1, 555, stuck[i][0] + (1 << 40), 50, 61, 130) * 2
    body += b"".join(rec(PUSH, r, trk, t, rv, 60 + r, 130) for t, r, trk, rv in stuck[i:])
    seeds["stuck_bit"] = header(0, 0b11) + body
    body = b"".join(rec(PUSH, r, trk, t - (3_600_000_000 if n > i else 0), rv, 60 + r, 130)
                    for n, (t, r, trk, rv) in enumerate(base))
    seeds["clock_reset"] = header(0, 0b11) + body
    three = scene(rng, [0, 1, 2], 8, -5_000_000)
    seeds["three_radars_main2"] = header(2, 0b111, kind=4) + b"".join(
        rec(NEAR if n else PUSH, r, trk, (t - three[n - 1][0]) // 1000 if n else t, rv, 70, 128)
        for n, (t, r, trk, rv) in enumerate(three))
    edges = [2**63 - 1, -2**63, 10**18, -10**18, 10**18 + 1, 0, 1, -1]
    seeds["int64_edges"] = header(1, 0b11, kind=2) + b"".join(
        rec(PUSH, n % 2, n, t, 30, 40, 128) for n, t in enumerate(edges)) + rec(
        SHIFT, 0, 0, -2**63, 0, 0, 0, 1) + rec(PUSH, 1, 9, 5, 30, 40, 128)
    for name, data in seeds.items():
        (OUT / name).write_bytes(data)


if __name__ == "__main__":
    main()
