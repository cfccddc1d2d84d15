#!/usr/bin/env python3
"""No writable global or static data in the radreg libraries' objects.

    python3 tests/docs/no_global_state.py ARCHIVE.a [ARCHIVE.a ...]

The promise of docs/integrating.md and the headers: the core keeps no
global mutable state, so calls on different structs may run in different
threads or ISRs at once. This checks it on the built archives: every
object's sections that are writable and allocated (readelf's W and A
flags) must be empty, except .data.rel.ro* (tables of pointers to
constants, written only by the dynamic linker before main and read-only
after it, RELRO), and no symbol may be COMMON (a tentative definition).
Exit status 1, naming each object, section and symbol, on a violation.
Standard library and binutils' readelf only.
"""
from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

SECTION = re.compile(r"^\s*\[\s*(\d+)\]\s+(\S+)\s+(\S+)\s+\S+\s+\S+\s+([0-9a-f]+)\s+\S+\s+([A-Z]*)")


def objects(archive: Path, tmp: Path) -> list[Path]:
    out = tmp / archive.stem
    out.mkdir()
    subprocess.run(["ar", "x", str(archive.resolve())], cwd=out, check=True)
    members = subprocess.run(["ar", "t", str(archive)], capture_output=True, text=True,
                             check=True).stdout.split()
    found = sorted(out.glob("*.o"))
    # Two members of one name would overwrite each other in `ar x`.
    if len(found) != len(members):
        raise SystemExit(f"no_global_state: {archive}: {len(members)} members, "
                         f"{len(found)} extracted (duplicate names?)")
    return found


def violations(obj: Path) -> list[str]:
    bad: list[str] = []
    sections = subprocess.run(["readelf", "-SW", str(obj)], capture_output=True, text=True,
                              check=True).stdout
    writable: dict[str, str] = {}
    for line in sections.splitlines():
        m = SECTION.match(line)
        if not m:
            continue
        index, name, _kind, size, flags = m.groups()
        if "W" in flags and "A" in flags and not name.startswith(".data.rel.ro"):
            writable[index] = name
            if int(size, 16) > 0:
                bad.append(f"section {name}: {int(size, 16)} bytes of writable data")
    symbols = subprocess.run(["readelf", "-sW", str(obj)], capture_output=True, text=True,
                             check=True).stdout
    for line in symbols.splitlines():
        f = line.split()
        # Num: Value Size Type Bind Vis Ndx Name
        if len(f) >= 8 and f[0].endswith(":") and f[3] == "OBJECT":
            if f[6] == "COM":
                bad.append(f"symbol {f[7]}: COMMON (a tentative definition)")
            elif f[6] in writable:
                bad.append(f"symbol {f[7]}: in {writable[f[6]]}")
    return bad


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    failed = 0
    n = 0
    with tempfile.TemporaryDirectory() as tmp:
        for archive in map(Path, argv):
            for obj in objects(archive, Path(tmp)):
                n += 1
                for v in violations(obj):
                    print(f"FAIL {archive.name}({obj.name}): {v}", file=sys.stderr)
                    failed += 1
    if n == 0:
        print("no_global_state: no objects found", file=sys.stderr)
        return 1
    print(f"no_global_state: {n} objects of {len(argv)} archives: "
          f"{'no writable global data' if not failed else f'{failed} violations'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
