#!/usr/bin/env python3
"""The API reference builds from the public headers without a warning, and
an undocumented public symbol fails it (WARN_IF_UNDOCUMENTED, WARN_AS_ERROR
in cmake/Doxyfile.in).

    python3 tests/docs/doxygen_gate.py DOXYGEN BUILD/Doxyfile SRC/include/radreg BUILD_RR_BUILD_H

Runs doxygen twice into scratch directories: on the headers as they are
(must pass, no warning), and on a copy with one undocumented function added
to types.h (must fail, naming it). Standard library only.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

PROBE = "rr_undocumented_probe"


def doxygen(exe: str, doxyfile: Path, inputs: list[Path], out: Path) -> subprocess.CompletedProcess[str]:
    # Later assignments win: the project's settings with the inputs and the
    # output directory replaced.
    cfg = doxyfile.read_text() + "\nINPUT = " + " ".join(map(str, inputs)) + \
        f"\nOUTPUT_DIRECTORY = {out}\n"
    return subprocess.run([exe, "-"], input=cfg, capture_output=True, text=True, timeout=600)


def main(argv: list[str]) -> int:
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    exe, doxyfile, headers, rr_build = argv[0], Path(argv[1]), Path(argv[2]), Path(argv[3])
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        p = doxygen(exe, doxyfile, [headers, rr_build], tmp / "real")
        log = p.stdout + p.stderr
        if p.returncode != 0 or "warning:" in log or "error:" in log:
            print(f"doxygen_gate: FAIL: the headers do not build clean (exit {p.returncode}):\n"
                  f"{log}", file=sys.stderr)
            return 1
        if not (tmp / "real" / "html" / "index.html").is_file():
            print("doxygen_gate: FAIL: no html/index.html", file=sys.stderr)
            return 1
        copy = tmp / "radreg"
        shutil.copytree(headers, copy)
        types = copy / "types.h"
        text = types.read_text()
        guard = text.rindex("#endif")
        types.write_text(text[:guard] + f"int {PROBE}(int x);\n\n" + text[guard:])
        p = doxygen(exe, doxyfile, [copy, rr_build], tmp / "probe")
        log = p.stdout + p.stderr
        if p.returncode == 0 or PROBE not in log:
            print(f"doxygen_gate: FAIL: an undocumented {PROBE}() did not fail the build "
                  f"(exit {p.returncode}):\n{log}", file=sys.stderr)
            return 1
    print(f"doxygen_gate: ok: the headers build clean; an undocumented symbol fails it")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
