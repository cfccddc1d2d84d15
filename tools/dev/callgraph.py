#!/usr/bin/env python3
"""Static call-graph check of libradreg, from GCC's -fcallgraph-info=su output.

Proves there is no recursion (no cycle in the call graph, no indirect call)
and no dynamic stack allocation (VLA or alloca), and prints the worst-case
stack depth of every public function: its own frame plus the deepest chain
of callees inside the library (calls to libm and libc count as 0 bytes and
are listed).

    python3 tools/dev/callgraph.py DIR [--max-stack BYTES]

DIR is searched recursively for *.ci files. Exit status 1 on a violation.
Standard library only.
"""
from __future__ import annotations

import argparse
import pathlib
import re
import sys

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"(.*)\}')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
STACK = re.compile(r"\\n(\d+) bytes \((static|dynamic|dynamic,bounded)\)")


def load(root: pathlib.Path) -> tuple[dict[str, tuple[int, str]], dict[str, set[str]], set[str]]:
    frames: dict[str, tuple[int, str]] = {}
    edges: dict[str, set[str]] = {}
    external: set[str] = set()
    for ci in sorted(root.rglob("*.ci")):
        for line in ci.read_text().splitlines():
            m = NODE.match(line)
            if m:
                title, label, rest = m.groups()
                s = STACK.search(label)
                if s:
                    frames[title] = (int(s.group(1)), s.group(2))
                elif "shape : ellipse" in rest:
                    external.add(title)
                continue
            m = EDGE.match(line)
            if m:
                edges.setdefault(m.group(1), set()).add(m.group(2))
    external -= set(frames)
    return frames, edges, external


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=pathlib.Path)
    ap.add_argument("--max-stack", type=int, default=0,
                    help="fail if any public function's worst case exceeds this (0: no limit)")
    args = ap.parse_args()
    frames, edges, external = load(args.dir)
    if not frames:
        print(f"callgraph: no .ci files with stack data under {args.dir}", file=sys.stderr)
        return 1
    problems: list[str] = []
    for fn, (_, kind) in frames.items():
        # "dynamic,bounded" is GCC's word for a frame realigned for vectors:
        # bounded, reported with its bound. Plain "dynamic" is a VLA or alloca.
        if kind == "dynamic":
            problems.append(f"{fn}: dynamic (unbounded) stack allocation")
    for src, dsts in edges.items():
        for d in dsts:
            if d == "__indirect_call":
                problems.append(f"{src}: indirect call")

    # Worst-case depth by iterative DFS; a back edge is recursion.
    depth: dict[str, int] = {}
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    for start in frames:
        if state.get(start) == 2:
            continue
        stack = [(start, iter(sorted(edges.get(start, ()))))]
        state[start] = 1
        while stack:
            fn, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                own = frames.get(fn, (0, ""))[0]
                depth[fn] = own + max((depth.get(c, 0) for c in edges.get(fn, ())), default=0)
                state[fn] = 2
                stack.pop()
                continue
            if nxt not in frames:
                continue  # external (libm, libc): 0 bytes here
            if state.get(nxt) == 1:
                cycle = [f for f, _ in stack] + [nxt]
                problems.append("recursion: " + " -> ".join(cycle[cycle.index(nxt):]))
                continue
            if state.get(nxt) != 2:
                state[nxt] = 1
                stack.append((nxt, iter(sorted(edges.get(nxt, ())))))

    public = sorted(f for f in frames if ":" not in f and f.startswith("rr_"))
    print("worst-case stack of public functions (bytes, own frame + deepest callee chain):")
    for f in public:
        print(f"  {depth.get(f, 0):6d}  {f}")
        if args.max_stack and depth.get(f, 0) > args.max_stack:
            problems.append(f"{f}: worst-case stack {depth[f]} > {args.max_stack}")
    print("external calls (not counted): " + ", ".join(sorted(external)))
    for p in problems:
        print("FAIL " + p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
