"""End-to-end runs of regd over a real vcan: inputs, the plan, the VM run, and
the analysis of what came out. Used by tests/e2e (pytest), tools/e2e/reliability
(docs/reliability.md) and tools/demo.sh.

The split (why it looks like this): everything that needs vcan runs in one
process inside one run-on-vcan VM (tools/e2e/guest.py: start regd, candump,
the python-can injector, link changes, signals); everything else runs here on
the host, where Python is several times faster than in the emulated guest:
simulating the scenarios, writing the regd INI files, building bad-frame logs,
decoding the recordings with cantools and the DBC, scoring them with the
evaluator (radsim.evaluate), and comparing with the in-process evaluation of
the same seed.
"""

from __future__ import annotations

import json
import math
import os
import random
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from radsim.canlog import Frame, LogFormatError, parse_line, read_log, write_log
from radsim.protocol import KINDS, protocol
from radsim.published import BiasPub, CorrPlot, decode_output

REPO = Path(__file__).resolve().parents[2]

GUEST = REPO / "tools" / "e2e" / "guest.py"
RUN_ON_VCAN = REPO / "tools" / "vcan" / "run-on-vcan"
VENV_PY = REPO / ".venv" / "bin" / "python"

# Protocol constants: the DBC's value tables and message names (radsim.protocol).
PROTOCOL = protocol()
COMPARE = KINDS[1:]
HB_COUNTERS = tuple(PROTOCOL.hb_counters[p] for p in sorted(PROTOCOL.hb_counters))
HB_STATES = PROTOCOL.hb_states
HB_ID = PROTOCOL.heartbeat_id

# What the end-to-end INI changes from regd's defaults, and why:
#  bias_period_s 0.05: regd publishes on its own (wall) clock; at the suite's
#    replay speed (100 x) one publication then covers 100 * 0.05 s = 5 s of
#    mission time, a few samples, so the published series is only slightly
#    coarser than the estimator's own updates. (Faster costs the emulated
#    guest too much: 6 estimators x 2 pages per period are 12 sends.)
#  part_gap_ms 1000: the emulated guest can stall a process for tens of
#    milliseconds; the default 50 ms between PlotA and PlotB would then turn
#    a scheduling hiccup into a lost plot and make the comparison with the
#    in-process run flaky. The gap rule itself is tested by tests/can and
#    tests/regd, where time is controlled.
E2E_OVERRIDES: dict[str, dict[str, Any]] = {
    "output": {"bias_period_s": 0.05},
    "can": {"part_gap_ms": 1000},
}


# --------------------------------------------------------------------------
# Builds
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Build:
    """A CMake build directory holding tools/regd/regd."""

    name: str
    dir: Path
    sanitized: bool

    @property
    def regd(self) -> Path:
        return self.dir / "tools" / "regd" / "regd"

    @property
    def lib(self) -> Path:
        return self.dir / "src" / "libradreg.so"

    def env(self) -> dict[str, str]:
        """Environment for regd: sanitizer options make any finding fatal and
        visible in its stderr."""
        if not self.sanitized:
            return {}
        return {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0:exitcode=99:halt_on_error=1",
                "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1:exitcode=98"}


def build_from_dir(d: str | Path) -> Build:
    p = Path(d)
    if not p.is_absolute():
        p = REPO / p
    cache = p / "CMakeCache.txt"
    sanitized = False
    if cache.exists():
        sanitized = "RADREG_SANITIZE:BOOL=ON" in cache.read_text(errors="replace")
    return Build(p.name, p, sanitized)


def builds_from_env(default: Sequence[str] = ("build",)) -> list[Build]:
    """$RADREG_E2E_BUILDS (colon-separated build directories), else `default`."""
    env = os.environ.get("RADREG_E2E_BUILDS")
    dirs = [x for x in env.split(":") if x] if env else list(default)
    return [build_from_dir(d) for d in dirs]


def library_for(builds: Sequence[Build]) -> Path:
    """The libradreg.so the host-side evaluator loads: $RADREG_LIB, else the
    first uninstrumented build's, else build/'s (an ASan library cannot be
    loaded into an uninstrumented Python)."""
    env = os.environ.get("RADREG_LIB")
    if env:
        return Path(env)
    for b in builds:
        if not b.sanitized and b.lib.exists():
            return b.lib
    return REPO / "build" / "src" / "libradreg.so"


# --------------------------------------------------------------------------
# Inputs: simulated runs and regd configurations
# --------------------------------------------------------------------------


def simulate(scenario: str | Path, out: Path, *, duration_s: float | None = None,
             seed: int | None = None, fd: bool = False) -> Path:
    """`radsim simulate` in-process; returns out (plots.log, plots.csv,
    truth.csv, scenario.json)."""
    from radsim.scenario import load_scenario, with_overrides
    from radsim.sim import run

    sc = with_overrides(load_scenario(scenario), seed=seed, duration_s=duration_s,
                        frames="fd" if fd else None)
    out.mkdir(parents=True, exist_ok=True)
    run(sc, out)
    return out


def scenario_json(simdir: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((simdir / "scenario.json").read_text())
    return data


def write_ini(simdir: Path, path: Path, *, compare: Sequence[str] = COMPARE,
              state_file: str = "", interface: str = "vcan0", output: str | None = None,
              overrides: Mapping[str, Mapping[str, Any]] | None = None) -> Path:
    """A regd INI for the simulated run (radsim.regdconf) with E2E_OVERRIDES
    and then `overrides` applied."""
    from radsim.regdconf import regd_ini

    ov: dict[str, dict[str, Any]] = {k: dict(v) for k, v in E2E_OVERRIDES.items()}
    for k, v in (overrides or {}).items():
        ov.setdefault(k, {}).update(v)
    path.write_text(regd_ini(simdir / "scenario.json", interface=interface, output=output,
                             compare=list(compare), state_file=state_file, overrides=ov))
    return path


def regd_argv(build: Build, ini: Path, *, estimates: str | None = "est.jsonl",
              state: str | None = None, stats: bool = True, extra: Sequence[str] = ()
              ) -> list[str]:
    # The guest runs everything as root; regd refuses that unless told (issue 9).
    argv = [str(build.regd), "--allow-root", "-c", str(ini)]
    if estimates:
        argv += ["-e", estimates]
    if state:
        argv += ["--state", state]
    else:
        argv += ["--no-state"]
    if stats:
        argv.append("--stats")
    return argv + list(extra)


# --------------------------------------------------------------------------
# Bad frames: a clean plot log with defects inserted, and what each must count
# --------------------------------------------------------------------------

ERR_CLASSES = (0x001, 0x002, 0x004, 0x008, 0x010, 0x020, 0x080)  # not bus-off (0x040)
PLOT_A, PLOT_B, PLOT_FD = (min(PROTOCOL.plot_a), min(PROTOCOL.plot_b),
                           min(PROTOCOL.plot_fd))  # radar 0's ids; + radar id
_PROTOCOL_IDS = frozenset(set(PROTOCOL.plot_a) | set(PROTOCOL.plot_b) | set(PROTOCOL.plot_fd)
                          | set(PROTOCOL.corr_a) | set(PROTOCOL.corr_b) | set(PROTOCOL.corr_fd)
                          | set(PROTOCOL.bias) | {PROTOCOL.heartbeat_id})


def _protocol_id(i: int) -> bool:
    return i in _PROTOCOL_IDS


def _unknown_id(rng: random.Random) -> int:
    while True:
        i = rng.randrange(0, 0x800)
        if not _protocol_id(i):
            return i


def _elevation_raw(data: bytes, bit: int) -> int:
    v = int.from_bytes(data[bit // 8: bit // 8 + 2], "little")
    return v - 0x10000 if v >= 0x8000 else v


def _at(f: Frame, t_us: int) -> Frame:
    """f with another log timestamp."""
    return Frame(t_us, f.channel, f.can_id, f.data, is_extended=f.is_extended, is_fd=f.is_fd,
                 brs=f.brs, esi=f.esi, is_remote=f.is_remote, is_error=f.is_error,
                 remote_len=f.remote_len)


@dataclass
class BadLog:
    frames: list[Frame]
    expected: dict[str, int]           # heartbeat counter -> increments the defects cause
    lost: set[tuple[int, int]]         # (radar, plot time) of clean plots the defects destroy
    defects: dict[str, int]            # defect kind -> occurrences
    n_clean: int

    def counts_line(self) -> str:
        return ", ".join(f"{k} {v}" for k, v in sorted(self.defects.items()))


def make_bad_log(clean: Sequence[Frame], *, seed: int = 5, per_kind: int = 6,
                 main_radar: int = 2, unconfigured_radar: int = 5) -> BadLog:
    """Insert defects into a clean classic plot log (PlotA/PlotB pairs).

    Every defect group goes at its own place, right after the PlotB that
    completes a plot of the radar it concerns (so that radar's assembler slot
    is empty and its next frame is a PlotA), and its effect on the heartbeat
    counters follows from drivers/can/PROTOCOL.md alone:

      unknown_id     a non-protocol id, extended ids (even 0x101), an
                     unconfigured radar's plot id        -> UnknownId
      wrong_dlc      plot ids with lengths other than 8, RTR, FD on a
                     classic id, classic on an FD id, FD length 12 -> WrongDlc
      out_of_range   PlotB / PlotFD with an elevation raw beyond +-90 deg -> OutOfRange
      lone_b         PlotB without its A                  -> UnmatchedPart
      lone_a         PlotA without its B (dropped when the next A comes) -> UnmatchedPart
      counter        A1 (B1, A2 lost) B2: counter mismatch, plots 1 and 2 lost
                                                          -> UnmatchedPart
      swap_parts     B1 before A1: B without A, then A1 incomplete (plot lost)
                                                          -> UnmatchedPart x 2
      dup_a, dup_b   A1 A1 B1 and A1 B1 B1                -> Duplicate
      reorder        plot 2 of a radar sent before its plot 1 (plot 1 lost)
                                                          -> TimeBackwards
      backwards      an extra plot 50 s before the radar's previous one -> TimeBackwards
      same_time      an extra plot at the radar's previous plot time -> TimeBackwards
      error_frame    CAN error frames (not bus-off)       -> ErrorFrames
      random         random payloads: unknown ids (UnknownId), plot ids with
                     random lengths 0..7 (WrongDlc), random 8-byte PlotB
                     (OutOfRange if its elevation raw is beyond +-30000, else
                     UnmatchedPart), random 8-byte PlotA (UnmatchedPart)

    RxFrames counts every frame sent. The plots the defects destroy are
    returned in `lost`, so the expected accepted plots are the clean ones
    minus those.
    """
    from radsim.codec import PlotCodec

    rng = random.Random(seed)
    codec = PlotCodec()
    frames = list(clean)
    n = len(frames)
    # Index the clean plots: (radar, a_index, b_index, time_us, counter).
    plots: list[tuple[int, int, int, int, int]] = []
    pending: dict[int, int] = {}
    for i, f in enumerate(frames):
        if f.is_fd or f.is_extended or f.is_error:
            raise ValueError("make_bad_log wants a classic PlotA/PlotB log")
        base, radar = f.can_id & ~7, f.can_id & 7
        if base == PLOT_A:
            pending[radar] = i
        elif base == PLOT_B and radar in pending:
            a = pending.pop(radar)
            t = int.from_bytes(frames[a].data[2:8], "little")
            plots.append((radar, a, i, t, f.data[0] & 0xF))
    by_radar: dict[int, list[int]] = {}
    for k, p in enumerate(plots):
        by_radar.setdefault(p[0], []).append(k)

    kinds = ["unknown_id", "wrong_dlc", "out_of_range", "lone_b", "lone_a", "counter",
             "swap_parts", "dup_a", "dup_b", "reorder", "backwards", "same_time",
             "error_frame", "random"]
    expected = {k: 0 for k in HB_COUNTERS}
    defects = {k: 0 for k in kinds}
    lost: set[tuple[int, int]] = set()
    # Candidate places: plots in the middle 80 % of the log, never adjacent
    # (a defect may touch the plot after its place).
    cand = [k for k, p in enumerate(plots) if 0.1 * n < p[1] < 0.9 * n]
    rng.shuffle(cand)
    used: set[int] = set()
    chosen: list[tuple[str, int]] = []
    for kind in kinds:
        got = 0
        for k in cand:
            if got == per_kind:
                break
            radar = plots[k][0]
            seq = by_radar[radar]
            pos = seq.index(k)
            if pos + 2 >= len(seq):
                continue
            nxt, nxt2 = seq[pos + 1], seq[pos + 2]
            block = {k, nxt, nxt2}
            if block & used:
                continue
            # The radar's next frames after this plot must be its next plot's
            # A then B, with nothing of the radar in between.
            used |= block
            chosen.append((kind, k))
            got += 1
    # inserts[i] = frames to put after clean frame i; removed / moved by index.
    inserts: dict[int, list[Frame]] = {}
    before: dict[int, list[Frame]] = {}
    drop: set[int] = set()

    def ts(i: int) -> int:
        return frames[i].timestamp_us

    def add(i: int, fs: list[Frame]) -> None:
        inserts.setdefault(i, []).extend(fs)

    def mk(i: int, can_id: int, data: bytes, **kw: Any) -> Frame:
        return Frame(ts(i), frames[i].channel, can_id, data, **kw)

    def plot_frames(i: int, radar: int, counter: int, t_us: int) -> list[Frame]:
        enc = codec.encode(radar, counter, rng.randrange(0, 4096), t_us,
                           rng.uniform(5000.0, 40000.0), rng.uniform(0.0, 6.28),
                           rng.uniform(0.0, 0.3), rng.randrange(0, 256), False)
        return [mk(i, e.can_id, e.data) for e in enc]

    def valid_b(i: int, radar: int) -> Frame:
        return plot_frames(i, radar, rng.randrange(16), 10**9)[1]

    def bad_elevation_b(radar: int, i: int) -> Frame:
        b = bytearray(valid_b(i, radar).data)
        raw = rng.choice([rng.randint(30001, 32767), rng.randint(-32768, -30001)])
        b[5:7] = (raw & 0xFFFF).to_bytes(2, "little")
        return mk(i, PLOT_B + radar, bytes(b))

    for kind, k in chosen:
        radar, ia, ib, t, counter = plots[k]
        seq = by_radar[radar]
        nxt = plots[seq[seq.index(k) + 1]]
        defects[kind] += 1
        if kind == "unknown_id":
            add(ib, [mk(ib, _unknown_id(rng), bytes(rng.randrange(256) for _ in range(8))),
                     mk(ib, PLOT_A + radar, frames[ia].data, is_extended=True),
                     mk(ib, PLOT_A + unconfigured_radar, frames[ia].data),
                     mk(ib, PLOT_B + unconfigured_radar, frames[ib].data)])
            expected["UnknownId"] += 4
        elif kind == "wrong_dlc":
            add(ib, [mk(ib, PLOT_A + radar, frames[ia].data[:rng.randrange(0, 8)]),
                     mk(ib, PLOT_B + radar, frames[ib].data[:5]),
                     mk(ib, PLOT_A + radar, b"", is_remote=True, remote_len=8),
                     mk(ib, PLOT_A + radar, frames[ia].data, is_fd=True),
                     mk(ib, PLOT_FD + radar, frames[ia].data),
                     mk(ib, PLOT_FD + radar, frames[ia].data + frames[ib].data[:4], is_fd=True,
                        brs=True)])
            expected["WrongDlc"] += 6
        elif kind == "out_of_range":
            fd = bytearray(frames[ia].data + frames[ib].data)
            fd[8] &= 0xF0  # the FD form's reserved counter nibble
            fd[13:15] = (rng.randint(30001, 32767)).to_bytes(2, "little")
            add(ib, [bad_elevation_b(radar, ib), mk(ib, PLOT_FD + radar, bytes(fd), is_fd=True,
                                                    brs=True)])
            expected["OutOfRange"] += 2
        elif kind == "lone_b":
            add(ib, [valid_b(ib, radar)])
            expected["UnmatchedPart"] += 1
        elif kind == "lone_a":
            add(ib, [plot_frames(ib, radar, (counter + 5) % 16, t + 1)[0]])
            expected["UnmatchedPart"] += 1
        elif kind == "counter":
            # A1 B1 A2 B2 -> A1 B2: B1 and A2 removed
            _, ia2, ib2, t2, _ = nxt
            drop |= {ib, ia2}
            lost |= {(radar, t), (radar, t2)}
            expected["UnmatchedPart"] += 1
        elif kind == "swap_parts":
            drop |= {ia}
            before.setdefault(ib, []).append(frames[ib])  # B1 first ...
            drop |= {ib}
            add(ib, [frames[ia]])                          # ... then A1
            lost.add((radar, t))
            expected["UnmatchedPart"] += 2
        elif kind == "dup_a":
            add(ia, [frames[ia]])
            expected["Duplicate"] += 1
        elif kind == "dup_b":
            add(ib, [frames[ib]])
            expected["Duplicate"] += 1
        elif kind == "reorder":
            # plot 2 (A2 B2) moved to just before plot 1's A1
            _, ia2, ib2, t2, _ = nxt
            before.setdefault(ia, []).extend([_at(frames[ia2], ts(ia)), _at(frames[ib2], ts(ia))])
            drop |= {ia2, ib2}
            lost.add((radar, t))
            expected["TimeBackwards"] += 1
        elif kind == "backwards":
            add(ib, plot_frames(ib, radar, (counter + 7) % 16, t - 50_000_000))
            expected["TimeBackwards"] += 1
        elif kind == "same_time":
            add(ib, plot_frames(ib, radar, (counter + 9) % 16, t))
            expected["TimeBackwards"] += 1
        elif kind == "error_frame":
            add(ib, [mk(ib, rng.choice(ERR_CLASSES), bytes(rng.randrange(256) for _ in range(8)),
                        is_error=True) for _ in range(3)])
            expected["ErrorFrames"] += 3
        elif kind == "random":
            fs = [mk(ib, _unknown_id(rng), bytes(rng.randrange(256)
                                               for _ in range(rng.randrange(0, 9))))]
            expected["UnknownId"] += 1
            for base in (PLOT_A, PLOT_B):
                fs.append(mk(ib, base + radar, bytes(rng.randrange(256)
                                                     for _ in range(rng.randrange(0, 8)))))
                expected["WrongDlc"] += 1
            rb = bytes(rng.randrange(256) for _ in range(8))
            fs.append(mk(ib, PLOT_B + radar, rb))
            if abs(_elevation_raw(rb, 40)) > 30000:
                expected["OutOfRange"] += 1
            else:
                expected["UnmatchedPart"] += 1
            # last: a random A waits, and is dropped when the radar's next A comes
            fs.append(mk(ib, PLOT_A + radar, bytes(rng.randrange(256) for _ in range(8))))
            expected["UnmatchedPart"] += 1
            add(ib, fs)
    out: list[Frame] = []
    for i, f in enumerate(frames):
        out.extend(before.get(i, []))
        if i not in drop:
            out.append(f)
        out.extend(inserts.get(i, []))
    # Keep the log's own timestamps non-decreasing (they pace the injector).
    fixed: list[Frame] = []
    last = -1
    for f in out:
        t_us = max(f.timestamp_us, last)
        last = t_us
        fixed.append(f if t_us == f.timestamp_us else _at(f, t_us))
    expected["RxFrames"] = len(fixed)
    return BadLog(fixed, expected, lost, {k: v for k, v in defects.items() if v}, n)


# --------------------------------------------------------------------------
# The plan and the VM run
# --------------------------------------------------------------------------


def host_sysctls() -> dict[str, int]:
    """The host's socket buffer limits, for the VM to match (its kernel's
    defaults are smaller: net.core.rmem_max 212992 would cap regd's
    configured 1 MiB receive buffer)."""
    out: dict[str, int] = {}
    for name in ("net.core.rmem_max", "net.core.wmem_max"):
        try:
            out[name] = int(Path("/proc/sys", *name.split(".")).read_text().split()[0])
        except (OSError, ValueError):
            pass
    return out


@dataclass
class Plan:
    jobs: list[dict[str, Any]] = field(default_factory=list)
    sysctl: dict[str, int] = field(default_factory=host_sysctls)

    def add(self, name: str, directory: Path, steps: list[dict[str, Any]],
            ifaces: Sequence[str] = ("vcan0",)) -> None:
        directory.mkdir(parents=True, exist_ok=True)
        self.jobs.append({"name": name, "dir": str(directory), "steps": steps,
                          "ifaces": list(ifaces)})


@dataclass
class GuestRun:
    rc: int
    wall_s: float
    results: dict[str, Any]
    stdout: str
    stderr: str

    def job(self, name: str) -> dict[str, Any]:
        for j in self.results.get("jobs", []):
            if j["name"] == name:
                return dict(j)
        raise KeyError(f"job {name!r} did not run (guest exit status {self.rc}; "
                       f"stderr: {self.stderr[-2000:]})")


def run_plan(plan: Plan, workdir: Path, *, ifaces: str = "vcan0:fd,vcan1:fd",
             timeout_s: int = 900, verbose: bool = False) -> GuestRun:
    """Run the plan in one run-on-vcan session (one VM boot on this machine)."""
    workdir.mkdir(parents=True, exist_ok=True)
    plan_path = workdir / "plan.json"
    res_path = workdir / "results.json"
    plan_path.write_text(json.dumps({"jobs": plan.jobs, "sysctl": plan.sysctl}, indent=1))
    if res_path.exists():
        res_path.unlink()
    cmd = [str(RUN_ON_VCAN), "--ifaces", ifaces, "--timeout", str(timeout_s), "--",
           str(VENV_PY), str(GUEST), str(plan_path), str(res_path)]
    t0 = time.monotonic()
    p = subprocess.run(cmd, cwd=workdir, capture_output=not verbose, text=True)
    wall = time.monotonic() - t0
    results: dict[str, Any] = {}
    if res_path.exists():
        results = json.loads(res_path.read_text())
    return GuestRun(p.returncode, wall, results, p.stdout or "", p.stderr or "")


# --------------------------------------------------------------------------
# Reading what came out
# --------------------------------------------------------------------------


@dataclass
class Recording:
    frames: list[Frame]
    drop_reports: list[str]        # candump -d "DROPCOUNT" lines
    other_lines: list[str]


def read_recording(path: Path) -> Recording:
    """A candump -L -d recording: frames, and candump's drop reports."""
    frames: list[Frame] = []
    drops: list[str] = []
    other: list[str] = []
    with open(path, encoding="ascii", errors="replace") as fh:
        for i, line in enumerate(fh, 1):
            s = line.strip()
            if not s:
                continue
            if s.startswith("("):
                try:
                    frames.append(parse_line(s, i))
                except LogFormatError:
                    other.append(s)
            elif "DROPCOUNT" in s:
                drops.append(s)
            else:
                other.append(s)
    return Recording(frames, drops, other)


_DB: Any = None


def dbc() -> Any:
    global _DB
    if _DB is None:
        from radsim.codec import load_dbc

        _DB = load_dbc()
    return _DB


def _decode(f: Frame) -> dict[str, float]:
    d = dbc().get_message_by_frame_id(f.can_id).decode(f.data, decode_choices=False)
    return {str(k): float(v) for k, v in d.items()}


@dataclass
class Burst:
    """One heartbeat burst: the pages of one Sequence."""

    sequence: int
    t_us: int                      # receive time of its first page
    states: set[int]
    counters: dict[str, int]
    pages: set[int]

    @property
    def complete(self) -> bool:
        return self.pages == set(range(PROTOCOL.hb_pages))

    @property
    def state(self) -> str:
        return "/".join(HB_STATES.get(s, "?") for s in sorted(self.states))


def heartbeats(frames: Iterable[Frame]) -> list[Burst]:
    """Heartbeat bursts in receive order (PROTOCOL.md section 6)."""
    out: list[Burst] = []
    cur: Burst | None = None
    names = PROTOCOL.hb_counters
    for f in frames:
        if f.can_id != HB_ID or f.is_extended or f.is_error:
            continue
        d = _decode(f)
        seq, page, state = int(d["Sequence"]), int(d["Page"]), int(d["State"])
        if cur is None or cur.sequence != seq or page in cur.pages:
            cur = Burst(seq, f.timestamp_us, set(), {}, set())
            out.append(cur)
        cur.pages.add(page)
        cur.states.add(state)
        if page in names:
            cur.counters[names[page]] = int(d[names[page]])
    return out


def regd_output(frames: Sequence[Frame]) -> tuple[list[CorrPlot], list[BiasPub], int]:
    """Corrected plots and bias estimates in a recording (radsim.published, the
    decoder `radsim evaluate --from-log` uses), and the number of parts that
    did not join (a CorrPlotB without its A, a bias page 1 without its page 0)
    or that the DBC rejects."""
    out = decode_output(frames)
    return out.corr, out.bias, out.unjoined + out.undecodable


def read_plots_csv(simdir: Path) -> list[dict[str, float]]:
    import csv

    with open(simdir / "plots.csv", encoding="ascii") as fh:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def plots_of_log(frames: Sequence[Frame]) -> list[tuple[int, int, int]]:
    """(radar, track, time_us) of the complete plots of a clean plot log."""
    out = []
    pend: dict[int, Frame] = {}
    for f in frames:
        base, radar = f.can_id & ~7, f.can_id & 7
        if f.is_error or f.is_extended:
            continue
        if base == PLOT_FD and f.is_fd:
            out.append((radar, (int.from_bytes(f.data[0:2], "little") >> 4) & 0xFFF,
                        int.from_bytes(f.data[2:8], "little")))
        elif base == PLOT_A:
            pend[radar] = f
        elif base == PLOT_B and radar in pend:
            a = pend.pop(radar)
            out.append((radar, (int.from_bytes(a.data[0:2], "little") >> 4) & 0xFFF,
                        int.from_bytes(a.data[2:8], "little")))
    return out


def _wrap_pi(x: float) -> float:
    return (x + math.pi) % (2.0 * math.pi) - math.pi


@dataclass
class CorrectionCheck:
    checked: int = 0
    uncorrected: int = 0                # sent unchanged (no valid estimate yet)
    corrected: int = 0                  # minus the last published primary estimate
    bad: list[str] = field(default_factory=list)


def check_corrections(plots: Sequence[Mapping[str, float]], corr: Sequence[CorrPlot],
                      bias: Sequence[BiasPub], primary: str = "igmsr") -> CorrectionCheck:
    """Every corrected plot is its plot (plots.csv, matched by radar and
    timestamp) minus nothing while no Valid primary estimate has been
    published, and minus exactly the newest primary Bias page 0 published
    before it in the recording once one has (Valid, or Stale after Valid), up to
    the corrected plot's own quantisation (half a step: 0.25 m, half of
    360/2^16 degree, 0.0015 degree) plus the bias resolution."""
    by_key = {(int(p["radar"]), int(p["time_us"])): p for p in plots}
    latest: dict[int, BiasPub] = {}
    ever_valid: set[int] = set()
    bi = 0
    out = CorrectionCheck()
    tol = (0.25 + 0.005 + 1e-6, math.radians(360.0 / 65536 / 2 + 0.00005) + 1e-9,
           math.radians(0.0015 + 0.00005) + 1e-9)
    ordered = sorted(bias, key=lambda b: b.index)
    for c in corr:
        while bi < len(ordered) and ordered[bi].index < c.index:
            b = ordered[bi]
            if b.estimator == primary:
                latest[b.radar] = b
                if b.status == "valid":
                    ever_valid.add(b.radar)
            bi += 1
        p = by_key.get((c.radar, c.t_us))
        out.checked += 1
        if p is None:
            out.bad.append(f"corrected plot of radar {c.radar} at {c.t_us} us matches no plot")
            continue
        d = (p["range_m"] - c.r, _wrap_pi(p["azimuth_rad"] - c.az), p["elevation_rad"] - c.el)
        b = latest.get(c.radar)
        # regd corrects with the newest published primary estimate when it is
        # Valid, or Stale after having been Valid ([output] correct_when = valid)
        use = b is not None and (b.status == "valid" or
                                 (b.status == "stale" and c.radar in ever_valid))
        if not use and all(abs(d[a]) <= tol[a] for a in range(3)):
            out.uncorrected += 1
            continue
        if use and b is not None and all(
                abs(_wrap_pi(d[a] - b.value[a]) if a == 1 else d[a] - b.value[a]) <= tol[a]
                for a in range(3)):
            out.corrected += 1
            continue
        out.bad.append(f"radar {c.radar} t={c.t_us}: plot - corrected = ({d[0]:.3f} m, "
                       f"{math.degrees(d[1]):.5f} deg, {math.degrees(d[2]):.5f} deg), last "
                       f"published {None if b is None else (b.status, b.value)}")
    return out


def regd_log_lines(path: Path) -> list[str]:
    return path.read_text(errors="replace").splitlines() if path.exists() else []


def status_line(lines: Sequence[str]) -> dict[str, str]:
    """The last `status:` line of a regd log as key -> value."""
    for ln in reversed(lines):
        if "status: state=" in ln:
            body = ln.split("status: ", 1)[1]
            return dict(kv.split("=", 1) for kv in body.split() if "=" in kv)
    return {}


def stats_json(path: Path) -> dict[str, Any]:
    """regd's --stats line from its stdout."""
    for ln in reversed(regd_log_lines(path)):
        if ln.startswith("{") and "regd_stats" in ln:
            data: dict[str, Any] = json.loads(ln)
            return data
    return {}


SANITIZER_MARKS = ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:",
                   "SUMMARY: UndefinedBehaviorSanitizer", "SUMMARY: AddressSanitizer")


def sanitizer_findings(lines: Sequence[str]) -> list[str]:
    return [ln for ln in lines if any(m in ln for m in SANITIZER_MARKS)]


# --------------------------------------------------------------------------
# Scoring: the evaluator on the bus, on the JSON lines, and in-process
# --------------------------------------------------------------------------


def score_recording(rec: Path, simdir: Path, kinds: Sequence[str] = KINDS
                    ) -> dict[int, dict[str, dict[str, Any]]]:
    """`radsim evaluate --from-log REC --truth SIMDIR` (every status, clock
    corrplot): per radar and estimator, the metrics."""
    from radsim import evaluate as ev

    run = ev.load_run(simdir)
    dec = ev.decode_bias_log(rec, run, None, "auto")
    pub = {k: v for k, v in dec.published.items() if k[1] in kinds}
    scores, _series = ev.score_published(run, pub, {})
    return scores


def score_json(path: Path, simdir: Path, kinds: Sequence[str] = KINDS
               ) -> dict[int, dict[str, dict[str, Any]]]:
    from radsim import evaluate as ev

    run = ev.load_run(simdir)
    pub = {k: v for k, v in ev.decode_json(path).items() if k[1] in kinds}
    scores, _series = ev.score_published(run, pub, {})
    return scores


@dataclass
class InProcess:
    scores: dict[int, dict[str, dict[str, Any]]]
    series: dict[int, dict[str, Any]]        # radar -> kind -> radsim.evaluate.Series


def in_process(scenario: str | Path, seed: int, duration_s: float | None,
               kinds: Sequence[str] = KINDS) -> InProcess:
    """`radsim evaluate SCENARIO --seed-list SEED [--duration D]`, keeping the series."""
    from radsim import evaluate as ev

    spec = ev.EvalSpec(Path(scenario), tuple(kinds), {}, duration_s, None, True)
    r = ev.evaluate_seed(spec, seed)
    assert r.series is not None
    return InProcess(r.scores, {k: dict(v) for k, v in r.series.items()})


def in_process_of_plots(simdir: Path, keep: Any = None, kinds: Sequence[str] = KINDS
                        ) -> InProcess:
    """The in-process pipeline on a simulated run's plots (plots.csv), or on
    the subset keep(radar, time_us) selects: what regd must compute when
    exactly those plots reach its estimators."""
    import numpy as np

    from radsim import evaluate as ev

    run = ev.load_run(simdir)
    if keep is not None:
        mask = np.array([bool(keep(int(r), int(t)))
                         for r, t in zip(run.plots["radar"], run.plots["time_us"])], dtype=bool)
        run.plots = {k: v[mask] for k, v in run.plots.items()}
    scores, series, _samples, _tm = ev.evaluate_run(run, kinds, {})
    return InProcess(scores, {k: dict(v) for k, v in series.items()})


@dataclass
class JsonMatch:
    lines: int = 0
    compared: int = 0
    max_rel: float = 0.0
    missing: int = 0
    worst: str = ""


def json_vs_series(path: Path, series: Mapping[int, Mapping[str, Any]],
                   event: str = "update") -> JsonMatch:
    """Compare regd's JSON estimates with in-process series: each JSON line
    (radar, estimator, samples n) against the in-process estimate after its
    n-th sample. Returns the largest difference relative to max(1, |value|)
    in SI units (m, rad): 0 up to rounding when both saw the same samples."""
    out = JsonMatch()
    idx: dict[tuple[int, str], dict[int, Any]] = {}
    for rid, by_kind in series.items():
        for kind, s in by_kind.items():
            idx[(rid, kind)] = {int(c): s.x[i] for i, c in enumerate(s.count)}
    for ln in path.read_text().splitlines():
        if not ln.strip():
            continue
        d = json.loads(ln)
        if d.get("event") != event:
            continue
        key = (int(d["radar"]), str(d["estimator"]))
        if key not in idx:
            continue  # an estimator the caller does not compare
        out.lines += 1
        n = int(d["samples"])
        ref = idx[key].get(n)
        if ref is None:
            out.missing += 1
            continue
        got = (d["bias_range_m"], d["bias_azimuth_rad"], d["bias_elevation_rad"])
        for a in range(3):
            rel = abs(float(got[a]) - float(ref[a])) / max(1.0, abs(float(ref[a])))
            if rel > out.max_rel:
                out.max_rel = rel
                out.worst = (f"radar {d['radar']} {d['estimator']} after {n} samples: regd "
                             f"{got}, in-process {tuple(float(x) for x in ref)}")
        out.compared += 1
    return out


def replay_json(build: Build, ini: Path, log: Path, out: Path) -> Path:
    """`regd --replay LOG --estimates-out OUT` with the same binary and INI."""
    r = subprocess.run([str(build.regd), "-c", str(ini), "-r", str(log), "-e", str(out),
                        "--no-state", "-q"], capture_output=True, text=True,
                       env={**os.environ, **build.env()})
    if r.returncode != 0:
        raise RuntimeError(f"regd --replay {log}: exit {r.returncode}: {r.stderr[-2000:]}")
    return out


JSON_SAME_KEYS = ("event", "t_us", "radar", "estimator", "samples", "bias_range_m",
                  "bias_azimuth_rad", "bias_elevation_rad", "std_range_m", "std_azimuth_rad",
                  "std_elevation_rad", "quality", "window", "iterations")


def _differs(x: Any, y: Any, rel: float) -> bool:
    if isinstance(x, float) or isinstance(y, float):
        if x is None or y is None:
            return x is not y
        return abs(float(x) - float(y)) > rel * max(1.0, abs(float(x)), abs(float(y)))
    return bool(x != y)


def json_differences(a: Path, b: Path, keys: Sequence[str] = JSON_SAME_KEYS,
                     rel: float = 1e-9) -> list[str]:
    """Lines of two --estimates-out files that differ in `keys` (the
    receive time and the status, which run on regd's clock, are left out):
    integers exactly, reals beyond `rel` relative (the library picks its
    kernel for the CPU at load time, AVX2 or AVX-512: the same binary rounds
    differently in the VM and on the host)."""
    la = [d for d in json_lines(a) if d["event"] == "update"]
    lb = [d for d in json_lines(b) if d["event"] == "update"]
    out = []
    if len(la) != len(lb):
        out.append(f"{a.name}: {len(la)} update lines, {b.name}: {len(lb)}")
    for i, (x, y) in enumerate(zip(la, lb)):
        diff = [k for k in keys if _differs(x.get(k), y.get(k), rel)]
        if diff:
            out.append(f"update {i} ({x.get('estimator')}, {x.get('samples')} samples): "
                       + ", ".join(f"{k} {x.get(k)} != {y.get(k)}" for k in diff))
    return out


# Half the resolution of Bias page 0 (0.01 m, 0.0001 degree), plus rounding
BIAS_HALF_STEP = (0.005 + 1e-9, math.radians(0.00005) + 1e-12, math.radians(0.00005) + 1e-12)


@dataclass
class BusMatch:
    published: int = 0
    compared: int = 0
    missing: int = 0
    worst: list[str] = field(default_factory=list)


def bus_vs_series(bias: Sequence[BiasPub], series: Mapping[int, Mapping[str, Any]]) -> BusMatch:
    """Every Bias estimate on the bus (page 0 values, page 1 sample count n)
    against the in-process estimate after its n-th sample: equal to within
    the frame's resolution (BIAS_HALF_STEP) when both saw the same samples."""
    idx: dict[tuple[int, str], dict[int, Any]] = {}
    for rid, by_kind in series.items():
        for kind, s in by_kind.items():
            idx[(rid, kind)] = {int(c): s.x[i] for i, c in enumerate(s.count)}
    out = BusMatch()
    for b in bias:
        key = (b.radar, b.estimator)
        if key not in idx or b.samples == 0 or b.status == "reset":
            continue
        out.published += 1
        ref = idx[key].get(b.samples)
        if ref is None:
            out.missing += 1
            continue
        out.compared += 1
        bad = [a for a in range(3) if abs(b.value[a] - float(ref[a])) > BIAS_HALF_STEP[a]]
        if bad and len(out.worst) < 5:
            out.worst.append(f"radar {b.radar} {b.estimator} after {b.samples} samples: bus "
                             f"{b.value}, in-process {tuple(float(x) for x in ref)}")
    return out


# --------------------------------------------------------------------------
# The bus at its own publication points: load-independent comparisons
# --------------------------------------------------------------------------
#
# regd publishes Bias frames every bias_period_s of its own wall clock (live
# mode), so which estimates reach the bus, and at which plot time, depends on
# how the guest schedules regd against the injector: the bus carries a
# sample-and-hold of the estimate whose hold points move with the machine's
# load. The comparisons below take those points from the recording itself
# (each Bias frame's page 1 sample count, and the corrected-plot clock it was
# published at), so that they depend on the code alone.


def published_bias(rec: Path, simdir: Path, kinds: Sequence[str] = KINDS
                   ) -> dict[tuple[int, str], Any]:
    """The Bias estimates of a recording per (radar, estimator), each at its
    corrected-plot clock (radsim.published.Published: what `radsim evaluate
    --from-log` scores)."""
    from radsim import evaluate as ev

    run = ev.load_run(simdir)
    dec = ev.decode_bias_log(rec, run, None, "auto")
    if dec.clock != "corrplot":
        raise ValueError(f"{rec}: no corrected plots to take the plot clock from")
    return {k: v for k, v in dec.published.items() if k[1] in kinds}


def held_in_process(pub: Mapping[tuple[int, str], Any], series: Mapping[int, Mapping[str, Any]]
                    ) -> tuple[dict[tuple[int, str], Any], int]:
    """The in-process series sample-and-held at exactly the bus's publication
    points: for each published estimate (plot clock t, sample count n, status)
    the in-process estimate after n samples, at t. Returns it and the number
    of publications whose n the in-process series never had (left out)."""
    from radsim.published import Published

    out: dict[tuple[int, str], Any] = {}
    missing = 0
    for (rid, kind), p in pub.items():
        s = series.get(rid, {}).get(kind)
        if s is None:
            continue
        by_n = {int(c): s.x[i] for i, c in enumerate(s.count)}
        h = Published()
        for t, n, st in zip(p.t_us, p.count, p.status):
            ref = by_n.get(int(n))
            if ref is None:
                missing += 1
                continue
            h.t_us.append(int(t))
            h.x.append((float(ref[0]), float(ref[1]), float(ref[2])))
            h.count.append(int(n))
            h.status.append(st)
        out[(rid, kind)] = h
    return out, missing


def score_pub(pub: Mapping[tuple[int, str], Any], simdir: Path
              ) -> dict[int, dict[str, dict[str, Any]]]:
    """Score published estimates (per (radar, estimator)) against the truth,
    as `radsim evaluate --from-log` does."""
    from radsim import evaluate as ev

    run = ev.load_run(simdir)
    scores, _series = ev.score_published(run, pub, {})
    return scores


def accuracy_quantisation_points(simdir: Path, rid: int) -> tuple[float, float, float]:
    """How far (accuracy points, per axis) quantising every estimate to the
    Bias frame's resolution can move radar rid's accuracy, for any series.

    The paper's accuracy is a mean over time steps with |b| >= thr (thr =
    max of the two radars' noise, radsim.scoring) of max(0, 100 (1 - |e - b| /
    |b|)); that term moves by at most 100 |de| / |b| <= 100 |de| / thr when the
    estimate e moves by de, and quantisation moves it by at most half a step
    (BIAS_HALF_STEP). So two series at the same instants, one the other
    quantised, score within 100 * half step / thr of each other."""
    from radsim import evaluate as ev

    run = ev.load_run(simdir)
    thr = [max(float(a), float(b)) for a, b in zip(run.sigma(rid), run.sigma(run.main))]
    return tuple(100.0 * BIAS_HALF_STEP[a] / thr[a] for a in range(3))  # type: ignore


@dataclass
class EngineCounts:
    """The pairing engine's sample count per registered radar after each plot
    push, in bus order (what regd's estimators hold once it has processed that
    plot), and after the final flush (regd's stop)."""

    index: dict[tuple[int, int], int]          # (radar, plot time us) -> push position
    after: list[dict[int, int]]                # after[i][radar]: samples after push i
    final: dict[int, int]                      # after the flush


def engine_counts(simdir: Path) -> EngineCounts:
    """Every plot of the simulated run through one libradreg pairing engine
    (as radsim.inprocess.pair_samples, the in-process evaluation), counting
    the SAMPLE events per registered radar after each push."""
    from radsim import core
    from radsim import evaluate as ev

    run = ev.load_run(simdir)
    radars = {int(r["id"]): core.RadarSetup(tuple(r["site_estimator_m"]),
                                            tuple(run.sigma(int(r["id"]))))
              for r in run.scenario["radars"]}
    eng = core.PairingEngine(radars, run.main, "igmsr")
    cur = {j: 0 for j in run.registered}

    def take(evs: list[Any]) -> None:
        for e in evs:
            if e.kind == core.PAIR_SAMPLE and e.radar in cur:
                cur[e.radar] += 1

    p = run.plots
    out = EngineCounts({}, [], {})
    for rid, trk, t, r, az, el, q in zip(p["radar"], p["track"], p["time_us"], p["range_m"],
                                         p["azimuth_rad"], p["elevation_rad"], p["quality"]):
        _st, evs = eng.push(int(rid), int(trk), int(t), (float(r), float(az), float(el)), int(q))
        take(evs)
        out.index[(int(rid), int(t))] = len(out.after)
        out.after.append(dict(cur))
    take(eng.flush())
    out.final = dict(cur)
    return out


@dataclass
class Timeliness:
    checked: int = 0
    wrong: int = 0             # Bias frames whose sample count is outside the bounds
    bad: list[str] = field(default_factory=list)   # the first few of them
    unplaced: int = 0          # corrected plots that match no plot of the run


def bus_timeliness(frames: Sequence[Frame], counts: EngineCounts) -> Timeliness:
    """Every Bias frame carries the estimate of the moment regd published it:
    its sample count n lies between the engine's count after the plot of the
    last corrected plot before it (regd sends a plot's correction, then feeds
    that plot's samples to the estimators, then may publish) and the count
    just before the plot of the next corrected plot (main-radar plots, which
    get no correction, may come in between; after the last one, the count
    after the final flush). Exact, by position in the recording: no clock
    involved. Every estimator here accepts every sample (estimator count =
    engine sample count), which test_bus_estimates_equal_in_process checks
    through the values."""
    out = decode_output(frames)
    corr = sorted(out.corr, key=lambda c: c.index)
    pos = []
    res = Timeliness()
    for c in corr:
        i = counts.index.get((c.radar, c.t_us))
        if i is None:
            res.unplaced += 1
            continue
        pos.append((c.index, i))
    k = 0
    for b in sorted(out.bias, key=lambda x: x.index):
        if b.radar not in counts.final:
            continue
        while k < len(pos) and pos[k][0] < b.index:
            k += 1
        lo = counts.after[pos[k - 1][1]][b.radar] if k > 0 else 0
        hi = counts.after[pos[k][1] - 1][b.radar] if k < len(pos) and pos[k][1] > 0 else (
            0 if k < len(pos) else counts.final[b.radar])
        res.checked += 1
        if not lo <= b.samples <= hi:
            res.wrong += 1
            if len(res.bad) < 5:
                res.bad.append(f"radar {b.radar} {b.estimator} (frame {b.index}): {b.samples} "
                               f"samples published where regd had {lo}..{hi}")
    return res


def json_lines(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    return [json.loads(ln) for ln in path.read_text().splitlines() if ln.strip()]


_RUNS: dict[Path, Any] = {}   # simulated runs loaded by truth_at


def truth_at(simdir: Path, radar: int, t_us: int) -> tuple[float, float, float]:
    """True relative bias of `radar` at mission time t_us (linear
    interpolation of truth.csv)."""
    import numpy as np

    from radsim import evaluate as ev

    run = _RUNS.get(simdir)
    if run is None:
        run = ev.load_run(simdir)
        _RUNS[simdir] = run
    rel = run.relbias[radar]
    t = run.t_us.astype(float)
    return tuple(float(np.interp(float(t_us), t, rel[:, a])) for a in range(3))  # type: ignore



# --------------------------------------------------------------------------
# Small helpers for reports
# --------------------------------------------------------------------------


def machine() -> str:
    cpu = "?"
    try:
        for ln in Path("/proc/cpuinfo").read_text().splitlines():
            if ln.startswith("model name"):
                cpu = ln.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = " / ".join(f"{x:.1f}" for x in os.getloadavg())
    except OSError:
        load = "?"
    osname = "?"
    try:
        for ln in Path("/etc/os-release").read_text().splitlines():
            if ln.startswith("PRETTY_NAME="):
                osname = ln.split("=", 1)[1].strip('"')
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} CPUs, {osname}, load average {load}"
