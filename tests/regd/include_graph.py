"""regd's include graph: no cycle between modules (a module is x.c with x.h:
state.c including pipeline.h while pipeline.c includes state.h is a cycle),
and the file format (state.c) does not depend on the pipeline. Exit 0, or 1
naming the offending module.

    python tests/regd/include_graph.py tools/regd
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def graph(root: Path) -> dict[str, set[str]]:
    """file name -> the local files it includes (headers and sources of root)."""
    names = {p.name for p in root.iterdir() if p.suffix in (".c", ".h")}
    return {p.name: {m for m in INCLUDE.findall(p.read_text()) if m in names}
            for p in root.iterdir() if p.suffix in (".c", ".h")}


def closure(g: dict[str, set[str]], start: str) -> set[str]:
    seen: set[str] = set()
    todo = [start]
    while todo:
        for n in g.get(todo.pop(), set()):
            if n not in seen:
                seen.add(n)
                todo.append(n)
    return seen


def modules(g: dict[str, set[str]]) -> dict[str, set[str]]:
    """The same graph between modules (file stems; x_internal.h is x's),
    self-edges dropped."""
    def module(f: str) -> str:
        stem = f.rsplit(".", 1)[0]
        return stem[:-len("_internal")] if stem.endswith("_internal") else stem
    m: dict[str, set[str]] = {}
    for f, deps in g.items():
        m.setdefault(module(f), set()).update(module(d) for d in deps)
    for stem, deps in m.items():
        deps.discard(stem)
    return m


def main(argv: list[str]) -> int:
    g = graph(Path(argv[1]))
    m = modules(g)
    bad = [n for n in m if n in closure(m, n)]
    for n in sorted(bad):
        print(f"include cycle through module {n}", file=sys.stderr)
    # Module contracts: the state file format knows nothing of the daemon.
    for module, forbidden in (("state.c", "pipeline.h"), ("state.h", "pipeline.h"),
                              ("bank.h", "pipeline.h"), ("config.h", "socketcan.h")):
        if forbidden in closure(g, module) | g.get(module, set()):
            print(f"{module} depends on {forbidden}", file=sys.stderr)
            bad.append(module)
    if "radreg/socketcan.h" in INCLUDE.findall((Path(argv[1]) / "config.h").read_text()):
        print("config.h includes radreg/socketcan.h", file=sys.stderr)
        bad.append("config.h")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
