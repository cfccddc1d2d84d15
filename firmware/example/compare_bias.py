#!/usr/bin/env python3
"""Compare the Bias frames of two candump logs (regd's and the firmware's).

--identical: the same frames (time stamp, id, payload) in the same order.
--within-one-step: the same frames in the same order, each raw signal equal
but for the bias values and quality, which may differ by one raw step (a
float build against a double one); every difference is counted and printed.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cantools  # type: ignore[import-untyped]

BIAS_IDS = range(0x200, 0x208)
ONE_STEP = ("BiasRange", "BiasAzimuth", "BiasElevation", "Quality")


def bias_frames(path: Path) -> list[tuple[int, int, bytes]]:
    out = []
    for line in path.read_text().splitlines():
        parts = line.split()
        if len(parts) < 3 or not parts[0].startswith("("):
            continue
        t = parts[0].strip("()")
        sec, _, usec = t.partition(".")
        can_id, sep, data = parts[2].partition("#")
        if not sep:
            continue
        ident = int(can_id, 16)
        if ident in BIAS_IDS:
            out.append((int(sec) * 1_000_000 + int(usec), ident, bytes.fromhex(data)))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--identical", action="store_true")
    mode.add_argument("--within-one-step", action="store_true")
    ap.add_argument("--dbc", type=Path, required=True)
    ap.add_argument("reference", type=Path)
    ap.add_argument("candidate", type=Path)
    a = ap.parse_args()
    ref, cand = bias_frames(a.reference), bias_frames(a.candidate)
    if not ref:
        print(f"{a.reference}: no Bias frames", file=sys.stderr)
        return 1
    if len(ref) != len(cand):
        print(f"{len(ref)} Bias frames in {a.reference}, {len(cand)} in {a.candidate}",
              file=sys.stderr)
        return 1
    db = cantools.database.load_file(str(a.dbc))
    exact = one_step = 0
    bad = 0
    for i, ((tr, ir, dr), (tc, ic, dc)) in enumerate(zip(ref, cand)):
        if (tr, ir) != (tc, ic):
            print(f"frame {i}: reference {tr} us id {ir:X}, candidate {tc} us id {ic:X}",
                  file=sys.stderr)
            bad += 1
            continue
        if dr == dc:
            exact += 1
            continue
        if a.identical:
            print(f"frame {i} ({tr} us, {ir:X}): {dr.hex()} != {dc.hex()}", file=sys.stderr)
            bad += 1
            continue
        msg = db.get_message_by_frame_id(ir)
        sr = msg.decode(dr, scaling=False, decode_choices=False)
        sc = msg.decode(dc, scaling=False, decode_choices=False)
        for k in sr:
            d = abs(int(sr[k]) - int(sc.get(k, sr[k])))
            if d == 0:
                continue
            if d == 1 and any(k.startswith(p) for p in ONE_STEP):
                continue
            print(f"frame {i} ({tr} us, {ir:X}): {k} raw {sr[k]} != {sc[k]}", file=sys.stderr)
            bad += 1
        one_step += 1
    print(f"{len(ref)} Bias frames: {exact} identical, {one_step} within one step, {bad} differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
