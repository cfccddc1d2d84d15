#!/usr/bin/env python3
"""Compare the Bias frames of two candump logs (regd's and the firmware's).

--identical: the same frames (time stamp, id, payload) in the same order.
--within-one-step: the same frames in the same order, each raw signal equal
but for the bias values and quality, which may differ by one raw step (a
float build against a double one); every difference is counted and printed.
A self-check then moves one frame's bias range by two raw steps and requires
the comparison to catch it.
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


def compare(db: cantools.database.Database, ref: list[tuple[int, int, bytes]],
            cand: list[tuple[int, int, bytes]], identical: bool,
            quiet: bool = False) -> tuple[int, int, int]:
    """(identical frames, frames within one step, differences)."""
    def say(msg: str) -> None:
        if not quiet:
            print(msg, file=sys.stderr)
    if len(ref) != len(cand):
        say(f"{len(ref)} Bias frames in the reference, {len(cand)} in the candidate")
        return 0, 0, 1
    exact = one_step = bad = 0
    for i, ((tr, ir, dr), (tc, ic, dc)) in enumerate(zip(ref, cand)):
        if (tr, ir) != (tc, ic):
            say(f"frame {i}: reference {tr} us id {ir:X}, candidate {tc} us id {ic:X}")
            bad += 1
            continue
        if dr == dc:
            exact += 1
            continue
        if identical:
            say(f"frame {i} ({tr} us, {ir:X}): {dr.hex()} != {dc.hex()}")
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
            say(f"frame {i} ({tr} us, {ir:X}): {k} raw {sr[k]} != {sc[k]}")
            bad += 1
        one_step += 1
    return exact, one_step, bad


def corrupted(db: cantools.database.Database,
              frames: list[tuple[int, int, bytes]]) -> list[tuple[int, int, bytes]]:
    """The frames with the bias range of the last estimate page moved by two raw steps."""
    out = list(frames)
    for i in range(len(out) - 1, -1, -1):
        t, ident, data = out[i]
        msg = db.get_message_by_frame_id(ident)
        sig = msg.decode(data, scaling=False, decode_choices=False)
        if "BiasRange" in sig:
            sig["BiasRange"] = int(sig["BiasRange"]) + 2
            out[i] = (t, ident, msg.encode(sig, scaling=False, strict=False))
            return out
    raise SystemExit("no estimate page to corrupt")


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
    db = cantools.database.load_file(str(a.dbc))
    exact, one_step, bad = compare(db, ref, cand, a.identical)
    print(f"{len(ref)} Bias frames: {exact} identical, {one_step} within one step, {bad} differ")
    # The comparison can fail: two raw steps off in one frame must be caught.
    if compare(db, ref, corrupted(db, cand), a.identical, quiet=True)[2] == 0:
        print("self-check: a frame two steps off was not detected", file=sys.stderr)
        return 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
