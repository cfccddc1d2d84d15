#!/usr/bin/env python3
"""Write CAN test vectors with cantools from drivers/can/radreg.dbc.

    python tests/can/gen_vectors.py OUT.txt [--dbc PATH] [--seed N] [--count N]

tests/can/test_vectors.c decodes every frame with the C codec and compares the
physical values (within half a resolution step), then packs the physical values
with the C codec and compares the bytes. cantools is the reference: it never
sees the C code, so the two can only agree if both follow the DBC.

Line formats (one vector per line, fields separated by single spaces):

    OK <message> <id hex> <C|F> <data hex> <signal>=<value>:<scale> ...
    REJECT <message> <id hex> <C|F> - <signal>=<value>:<scale> ...

Values are in DBC units (metres, degrees, microseconds); <scale> is the
signal's DBC scale. OK lines are what cantools encodes; REJECT lines hold a
value cantools refuses to encode (one step beyond min or max), which the C
packer must refuse too. Values are written with repr() so that C's strtod
reads back the same double.
"""
from __future__ import annotations

import argparse
import math
import random
import sys
from pathlib import Path
from typing import Any

try:
    import cantools
except ImportError:  # fail loudly: a missing reference must not pass as success
    sys.stderr.write("gen_vectors.py: cantools is not importable with %s\n" % sys.executable)
    sys.exit(2)

ROOT = Path(__file__).resolve().parents[2]


def mux_pages(msg: Any) -> list[tuple[str | None, int | None, list[Any]]]:
    """(multiplexer name, page value, signals present) for each page."""
    muxers = [s for s in msg.signals if s.is_multiplexer]
    if not muxers:
        return [(None, None, list(msg.signals))]
    mux = muxers[0]
    values = sorted({v for s in msg.signals for v in (s.multiplexer_ids or [])})
    pages = []
    for v in values:
        sigs = [s for s in msg.signals if s.multiplexer_ids is None or v in s.multiplexer_ids]
        pages.append((mux.name, v, sigs))
    return pages


def on_grid(sig: Any, raw: int) -> float | int:
    value = raw * sig.scale + sig.offset
    return int(value) if isinstance(sig.scale, int) and isinstance(sig.offset, int) else value


def raw_limits(sig: Any) -> tuple[int, int]:
    lo = math.ceil(round((sig.minimum - sig.offset) / sig.scale, 9))
    hi = math.floor(round((sig.maximum - sig.offset) / sig.scale, 9))
    return lo, hi


def random_value(sig: Any, rng: random.Random) -> float | int:
    """A value in [min, max]; scaled signals get off-grid values, never a rounding tie."""
    lo, hi = raw_limits(sig)
    if sig.scale == 1 and sig.offset == 0:
        return rng.randint(lo, hi)
    while True:
        x = rng.uniform(sig.minimum, sig.maximum)
        frac = (x - sig.offset) / sig.scale % 1.0
        if abs(frac - 0.5) > 1e-6:
            return x


def fmt(sig: Any, value: float | int) -> str:
    return f"{sig.name}={value!r}:{sig.scale!r}"


def encode_line(msg: Any, values: dict[str, Any], sigs: list[Any]) -> str:
    data = msg.encode(values, strict=True, padding=False)
    kind = "F" if msg.is_fd else "C"
    parts = ["OK", msg.name, f"{msg.frame_id:X}", kind, data.hex().upper()]
    parts += [fmt(s, values[s.name]) for s in sigs]
    return " ".join(parts)


def reject_line(msg: Any, values: dict[str, Any], sigs: list[Any]) -> str:
    try:
        msg.encode(values, strict=True)
    except Exception:  # cantools refuses: the expected outcome
        kind = "F" if msg.is_fd else "C"
        parts = ["REJECT", msg.name, f"{msg.frame_id:X}", kind, "-"]
        return " ".join(parts + [fmt(s, values[s.name]) for s in sigs])
    raise SystemExit(f"gen_vectors.py: cantools accepted an out-of-range value: {msg.name} {values}")


def vectors_for(msg: Any, rng: random.Random, count: int) -> list[str]:
    lines: list[str] = []
    for mux_name, page, sigs in mux_pages(msg):
        free = [s for s in sigs if s.name != mux_name]

        def base() -> dict[str, Any]:
            v = {s.name: random_value(s, rng) for s in free}
            if mux_name is not None:
                v[mux_name] = page
            return v

        # random values, off the grid
        for _ in range(count):
            lines.append(encode_line(msg, base(), sigs))
        # random values on the grid (exact decode expected)
        for _ in range(max(1, count // 4)):
            v = base()
            for s in free:
                lo, hi = raw_limits(s)
                v[s.name] = on_grid(s, rng.randint(lo, hi))
            lines.append(encode_line(msg, v, sigs))
        # every signal at its minimum, at its maximum, and zero where allowed
        for pick in ("min", "max", "zero"):
            v = base()
            for s in free:
                lo, hi = raw_limits(s)
                if pick == "min":
                    v[s.name] = on_grid(s, lo)
                elif pick == "max":
                    v[s.name] = on_grid(s, hi)
                elif lo <= 0 <= hi:
                    v[s.name] = on_grid(s, 0)
            lines.append(encode_line(msg, v, sigs))
        # exact rounding ties of the metre / unit-less signals (ties to even);
        # angle ties are left out: the C API converts degrees to radians first
        for s in free:
            if s.unit == "deg" or (s.scale == 1 and s.offset == 0):
                continue
            lo, hi = raw_limits(s)
            for raw in (lo, lo + 1, (lo + hi) // 2, hi - 1):
                v = base()
                v[s.name] = raw * s.scale + s.offset + s.scale / 2.0
                if v[s.name] <= s.maximum:
                    lines.append(encode_line(msg, v, sigs))
        # one resolution step beyond each limit: refused
        for s in free:
            for beyond in (s.minimum - s.scale, s.maximum + s.scale):
                v = base()
                v[s.name] = beyond if not isinstance(s.scale, int) else int(beyond)
                lines.append(reject_line(msg, v, sigs))
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path, help="vector file to write")
    ap.add_argument("--dbc", type=Path, default=ROOT / "drivers" / "can" / "radreg.dbc")
    ap.add_argument("--seed", type=int, default=20240611)
    ap.add_argument("--count", type=int, default=12, help="random vectors per message page")
    args = ap.parse_args()
    db = cantools.database.load_file(str(args.dbc))
    rng = random.Random(args.seed)
    lines = [f"# radreg CAN vectors: cantools {cantools.__version__}, {args.dbc.name}, seed {args.seed}"]
    for msg in sorted(db.messages, key=lambda m: m.frame_id):
        lines += vectors_for(msg, rng, args.count)
    args.out.write_text("\n".join(lines) + "\n")
    n_ok = sum(1 for x in lines if x.startswith("OK"))
    n_rej = sum(1 for x in lines if x.startswith("REJECT"))
    print(f"gen_vectors.py: {n_ok} OK and {n_rej} REJECT vectors for {len(db.messages)} messages -> {args.out}")


if __name__ == "__main__":
    main()
