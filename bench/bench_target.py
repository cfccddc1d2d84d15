#!/usr/bin/env python3
"""On-target figures of docs/benchmarks.md: instructions per call on the
Cortex-M4F and Cortex-M7 boards under QEMU (bench/bench_target.c, counted
with -icount), the worst-case stack of every public function on the ARM
build (tools/dev/callgraph.py) and the example firmware's RAM.

    .venv/bin/python bench/bench_target.py [--markdown docs/benchmarks.md]

Configures and builds the CMake presets m4f and m7, runs
`ctest --preset <p> -L bench -V`, `-R target_stack -V` and
`-R firmware_ram -V`, prints the JSON lines and, with --markdown, replaces
the on-target section of the file (from its marker to the end).
Standard library only.
"""
from __future__ import annotations

import argparse
import datetime
import json
import re
import subprocess
import sys
from pathlib import Path

TOP = Path(__file__).resolve().parent.parent
BEGIN = "<!-- on-target section: bench/bench_target.py -->"
PRESETS = {"m4f": "Cortex-M4F, MPS2 AN386, float rr_real and codec",
           "m7": "Cortex-M7, MPS2 AN500, double rr_real and codec"}


def run(*cmd: str) -> str:
    return subprocess.run(cmd, cwd=TOP, check=True, capture_output=True, text=True).stdout


def ctest_output(preset: str, *sel: str) -> list[str]:
    out = run("ctest", "--preset", preset, *sel, "-V")
    return [re.sub(r"^\d+: ", "", ln) for ln in out.splitlines() if re.match(r"^\d+: ", ln)]


def collect(preset: str) -> tuple[list[dict], dict[str, int], str]:
    run("cmake", "--preset", preset)
    run("cmake", "--build", "--preset", preset)
    records = [json.loads(ln) for ln in ctest_output(preset, "-L", "bench") if ln.startswith("{")]
    stack: dict[str, int] = {}
    for ln in ctest_output(preset, "-R", "^target_stack$"):
        m = re.match(r"^\s*(\d+)\s+(rr_\w+)$", ln)
        if m:
            stack[m.group(2)] = int(m.group(1))
    ram = next((ln for ln in ctest_output(preset, "-R", "^firmware_ram$")
                if "firmware RAM" in ln), "firmware RAM: ?")
    hw = next((ln for ln in ctest_output(preset, "-R", "^firmware_replay_paper$")
               if "high-water" in ln), "stack high-water mark ?")
    return records, stack, ram.replace("-- ", "") + "; " + hw.replace("firmware: ", "") + \
        " in the paper.toml replay"


def section(data: dict[str, tuple[list[dict], dict[str, int], str]]) -> str:
    out = [BEGIN, "", "## On the target: Cortex-M4F and Cortex-M7 under QEMU", "",
           f"Produced by `.venv/bin/python bench/bench_target.py --markdown docs/benchmarks.md` "
           f"on {datetime.date.today().isoformat()} (QEMU "
           f"{run('qemu-system-arm', '--version').split()[3]}, "
           f"{run('arm-none-eabi-gcc', '-dumpversion').strip()} arm-none-eabi-gcc, "
           "RelWithDebInfo: -O2, meanshift.c -O3). The presets' limits: W <= 128, MSR window 128, "
           "4 radars.", "",
           "Method: `ctest --preset m4f -L bench -V` (and `m7`) runs bench/bench_target.c under "
           "`qemu-system-arm -icount shift=0` (cmake/qemu-mps2 --icount): every instruction "
           "advances the virtual clock by 1 ns, so the SysTick timer (CPU clock, 25 MHz) read "
           "before and after a call counts instructions, 40 per tick; a loop of known length "
           "calibrates the factor (printed as `instructions_per_tick`) and the cost of the two "
           "timer reads is subtracted. One reading resolves 40 instructions (`asm_frame` is the "
           "mean over a batch of 64 frames). The inputs are bench_core's (same stream, same "
           "configuration), medians of 201 calls. **Instructions are a floor for cycles**: a "
           "real core adds flash wait states, load and FPU latencies, and the multi-cycle "
           "divide and square root; QEMU does not model any of them.", "",
           "| bench | target | real | W | K | case | instructions (median) | p90 |",
           "|---|---|---|---|---|---|---|---|"]
    for preset, (records, _, _) in data.items():
        for r in records:
            if "instructions" in r:
                out.append(f"| {r['bench']} | {r['target']} | {r['real']} | {r['window']} | "
                           f"{r['iterations']} | {r['case']} | {r['instructions']} | "
                           f"{r['p90_instructions']} |")
    m4f = next((r for r in data.get("m4f", ([], {}, ""))[0] if r.get("bench") == "igmsr_push"
                and r["window"] == 128 and r["iterations"] == 10 and r["case"] == "worst"), None)
    if m4f is not None:
        verdict = "meets" if m4f["instructions"] <= 60000 else "misses"
        out += ["", f"Target: a worst-case float update at W = 128, K = 10 in at most 60,000 "
                f"instructions on the Cortex-M4F. Measured: {m4f['instructions']} instructions: "
                f"the library {verdict} it (at 168 MHz and one instruction per cycle, "
                f"{m4f['instructions'] / 168e6 * 1e3:.2f} ms at the least), "
                f"{m4f['instructions'] / 1280:.0f} instructions per window sample and iteration. "
                "On Cortex-M the kernels run lane-major (src/meanshift.c, RR_MS_LANE_MAJOR): the "
                "same operations in the same summation order as the host's 16-lane block order, "
                "one lane at a time so that its partial sums stay in registers; the estimates are "
                "bit for bit those of the host (`ctest --preset m4f -R target_host_agreement`). "
                "What remains is the kernel term itself, about 43 instructions per sample and "
                "iteration in the disassembly (`arm-none-eabi-objdump -d` of build-m4f's "
                "meanshift.c.obj: four loads, the squared distance, the exp2's underflow clamp, "
                "range reduction and degree-5 polynomial, five accumulations), 55,000 at "
                "W = 128, K = 10 on its own, plus the time weights (one exp2 per sample) and the "
                "quality gate once per update. Reaching 60,000 needs a cheaper term, which "
                "changes the results (a shorter polynomial, fused multiply-adds)."]
    out += ["", "### Worst-case stack of every public function on the ARM builds (bytes)", "",
            "Own frame plus the deepest callee chain inside the library, from GCC's "
            "`-fcallgraph-info=su` of the same sources and flags (`ctest --preset m4f -R "
            "target_stack -V`, tools/dev/callgraph.py); libm, libc and libgcc calls count 0.", "",
            "| function | " + " | ".join(data) + " |", "|---|" + "---|" * len(data)]
    names = sorted(set().union(*(s for _, s, _ in data.values())))
    for n in names:
        out.append(f"| `{n}` | " + " | ".join(str(data[p][1].get(n, "")) for p in data) + " |")
    out += ["", "### RAM of the example firmware (firmware/example)", "",
            "`.data` + `.bss` of the linked image, two radars with IGMSR as the primary "
            "(`ctest --preset m4f -R firmware_ram -V`); the stack comes on top (high-water mark "
            "of the painted stack during the 30-minute replay of paper.toml, newlib included: "
            "`ctest --preset m4f -R firmware_replay_paper -V`), and newlib's heap holds only "
            "the semihosting FILE buffers.", ""]
    for preset, (_, _, ram) in data.items():
        out.append(f"- {preset} ({PRESETS[preset]}): {ram}")
    return "\n".join(out) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--markdown", type=Path, help="replace the on-target section of this file")
    ap.add_argument("--preset", action="append", choices=sorted(PRESETS),
                    help="only these presets (default: m4f and m7)")
    a = ap.parse_args()
    data = {}
    for preset in a.preset or ["m4f", "m7"]:
        data[preset] = collect(preset)
        for r in data[preset][0]:
            print(json.dumps(r))
    if a.markdown:
        text = a.markdown.read_text() if a.markdown.exists() else ""
        head = text[:text.index(BEGIN)] if BEGIN in text else text + "\n"
        a.markdown.write_text(head + section(data))
        print(f"wrote {a.markdown}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
