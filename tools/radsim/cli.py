"""The radsim command line: simulate, inject, record.

Run `radsim --help` or `radsim COMMAND --help`.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from . import __version__

EXAMPLES_SIM = """\
examples:
  radsim simulate scenarios/paper.toml --out out/paper
  radsim simulate scenarios/paper.toml --out out/nf --noise-free --duration 60
  radsim simulate scenarios/many.toml --out out/many --seed 7 --fd

writes into DIR:
  plots.log      the plot stream, candump -L format (bus timestamps = epoch +
                 mission time + latency), frames encoded from the DBC
  plots.csv      every plot with the values exactly as carried on the bus
  truth.csv      true biases, true relative biases, true target positions
                 every truth period
  scenario.json  the resolved scenario (sites, noise, main radar, seed, counts)
column definitions: docs/scenarios.md
"""

EXAMPLES_INJECT = """\
examples:
  radsim inject out/paper/plots.log --channel vcan0 --speed 10
  radsim inject out/paper/plots.log --channel vcan0 --afap --record out/paper/regd.log
  radsim inject plots.log --interface virtual --channel test --speed 100

The exit status is 0 when every frame was sent, 1 when a send finally failed
(after retries on a full transmit queue), 2 on a usage or input error.
"""

EXAMPLES_RECORD = """\
examples:
  radsim record --channel vcan0 --out regd.log --until-idle 5
  radsim record --channel vcan0 --out all.log --ids all --duration 60
  radsim record --channel vcan0 --out bias.log --ids 0x200-0x207

Without --duration or --until-idle it records until interrupted (Ctrl-C).
"""


ALL_IDS = "all"


def _ids(text: str) -> list[int] | str:
    """'all' | comma list of ids and ranges, hex (0x...) or decimal."""
    if text.strip().lower() == ALL_IDS:
        return ALL_IDS
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            if "-" in part:
                lo, hi = (int(x, 0) for x in part.split("-", 1))
                if hi < lo:
                    raise ValueError
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(part, 0))
        except ValueError:
            raise argparse.ArgumentTypeError(f"bad id or range: {part!r}") from None
    if any(not 0 <= i <= 0x1FFFFFFF for i in out):
        raise argparse.ArgumentTypeError("ids must be within 0 .. 0x1FFFFFFF")
    return out


def _positive(text: str) -> float:
    v = float(text)
    if not v > 0:
        raise argparse.ArgumentTypeError("must be > 0")
    return v


def _resolve_ids(given: list[int] | str | None, dbc: str | None) -> list[int] | None:
    """None (record everything) for 'all'; the DBC's regd ids when not given."""
    if given == ALL_IDS:
        return None
    if given is None:
        from .codec import load_dbc, regd_output_ids

        return regd_output_ids(load_dbc(dbc))
    assert isinstance(given, list)
    return given


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="radsim",
        description="radreg scenario simulator and CAN replay tools: simulate a scenario "
                    "into a candump log and truth files, replay a log onto a CAN bus, "
                    "record what regd publishes.")
    p.add_argument("--version", action="version", version=f"radsim {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser(
        "simulate", help="simulate a scenario TOML into DIR",
        description="Simulate SCENARIO.toml: radars scanning asynchronously, targets, "
                    "biases, noise and outliers; write the plot stream as a candump log "
                    "encoded with the DBC, plus plots.csv, truth.csv and scenario.json. "
                    "Deterministic for a seed.",
        epilog=EXAMPLES_SIM, formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("scenario", metavar="SCENARIO.toml", type=Path,
                   help="scenario file (schema: docs/scenarios.md)")
    s.add_argument("--out", metavar="DIR", type=Path, required=True,
                   help="output directory (created; existing files are overwritten)")
    s.add_argument("--seed", type=int, metavar="N",
                   help="override the scenario's seed (an integer >= 0)")
    s.add_argument("--duration", type=_positive, metavar="S",
                   help="override the scenario's duration, seconds")
    s.add_argument("--noise-free", action="store_true",
                   help="no measurement noise and no outliers (biases, schedule and "
                        "tracks stay exactly those of the noisy run with the same seed)")
    s.add_argument("--fd", action="store_true",
                   help="write CAN FD PlotFD_R<n> frames instead of the scenario's choice")
    s.add_argument("--truth-period", type=_positive, metavar="S",
                   help="override the truth sample period, seconds (default: the "
                        "scenario's, usually 0.5)")
    s.add_argument("--dbc", metavar="FILE",
                   help="DBC file (default: $RADREG_DBC or drivers/can/radreg.dbc)")
    s.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")

    i = sub.add_parser(
        "inject", help="replay a candump log onto a CAN interface",
        description="Replay LOG (candump -L format) onto a CAN interface with python-can, "
                    "keeping the log's timing (scaled by --speed) or as fast as possible. "
                    "Pacing uses time.monotonic against the log's timestamps, so it does "
                    "not drift. A full transmit queue (ENOBUFS) is retried with a short "
                    "bounded backoff; frames that still fail are counted and make the exit "
                    "status non-zero.",
        epilog=EXAMPLES_INJECT, formatter_class=argparse.RawDescriptionHelpFormatter)
    i.add_argument("log", metavar="LOG", type=Path, help="candump -L log to replay")
    i.add_argument("--channel", default="vcan0", help="CAN interface (default: vcan0)")
    i.add_argument("--interface", default="socketcan",
                   help="python-can interface (default: socketcan; 'virtual' for tests)")
    pace = i.add_mutually_exclusive_group()
    pace.add_argument("--speed", type=_positive, default=1.0, metavar="X",
                      help="replay X times faster than recorded (default: 1, real time)")
    pace.add_argument("--afap", action="store_true",
                      help="as fast as possible, ignoring the log's timing")
    i.add_argument("--fd", action="store_true",
                   help="open the interface in CAN FD mode (needed for logs with FD "
                        "frames; switched on automatically when the log has any)")
    i.add_argument("--record", metavar="OUT.log", type=Path,
                   help="also record the bus into OUT.log while sending (a thread)")
    i.add_argument("--record-ids", type=_ids, metavar="IDS",
                   help="ids to record: comma list of ids or lo-hi ranges, or 'all' "
                        "(default: every message the DBC says regd sends)")
    i.add_argument("--record-tail", type=float, default=1.0, metavar="S",
                   help="keep recording S seconds after the last frame is sent "
                        "(default: 1)")
    i.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="tqdm progress bar (default: on when stderr is a terminal)")
    i.add_argument("--dbc", metavar="FILE", help="DBC for the default --record-ids")
    i.add_argument("-q", "--quiet", action="store_true", help="print only errors")

    r = sub.add_parser(
        "record", help="record a CAN interface into a candump log",
        description="Listen on a CAN interface and write the frames with their receive "
                    "timestamps in candump -L format. By default only what regd publishes "
                    "(corrected plots, bias estimates, heartbeat: ids from the DBC).",
        epilog=EXAMPLES_RECORD, formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("--channel", default="vcan0", help="CAN interface (default: vcan0)")
    r.add_argument("--interface", default="socketcan",
                   help="python-can interface (default: socketcan)")
    r.add_argument("--out", metavar="OUT.log", type=Path, required=True,
                   help="output candump -L file")
    r.add_argument("--ids", type=_ids, metavar="IDS",
                   help="ids to record: comma list of ids or lo-hi ranges, or 'all' "
                        "(default: every message the DBC says regd sends)")
    stop = r.add_mutually_exclusive_group()
    stop.add_argument("--duration", type=_positive, metavar="S", help="stop after S seconds")
    stop.add_argument("--until-idle", type=_positive, metavar="S",
                      help="stop once S seconds pass without a recorded frame")
    r.add_argument("--fd", action=argparse.BooleanOptionalAction, default=True,
                   help="receive CAN FD frames too (socketcan CAN_RAW_FD_FRAMES; default: "
                        "on, so FD corrected plots are recorded; classic frames are "
                        "received either way)")
    r.add_argument("--dbc", metavar="FILE", help="DBC for the default --ids")
    r.add_argument("-q", "--quiet", action="store_true", help="print only errors")

    m = sub.add_parser(
        "summary", help="print the figures of simulated runs (Markdown tables)",
        description="Read back DIR/scenario.json, truth.csv and plots.csv of runs made by "
                    "`radsim simulate` and print counts, target ranges and the true "
                    "relative-bias ranges as Markdown tables (docs/scenarios.md quotes them).")
    m.add_argument("dirs", metavar="DIR", type=Path, nargs="+", help="output directories")
    return p


def cmd_simulate(a: argparse.Namespace) -> int:
    from .scenario import ScenarioError, load_scenario, with_overrides
    from .sim import run

    try:
        sc = load_scenario(a.scenario)
        sc = with_overrides(sc, seed=a.seed, duration_s=a.duration,
                            frames="fd" if a.fd else None, truth_period_s=a.truth_period)
    except (ScenarioError, OSError) as e:
        print(f"radsim simulate: {e}", file=sys.stderr)
        return 2
    t = time.perf_counter()
    res = run(sc, a.out, noise_free=a.noise_free, dbc=a.dbc)
    if not a.quiet:
        c = res.counts
        print(f"{sc.name}: {c['plots']} plots, {c['frames']} frames, {c['outliers']} outliers, "
              f"{sc.duration_s:g} s simulated in {time.perf_counter() - t:.2f} s -> {a.out}")
    return 0


def cmd_inject(a: argparse.Namespace) -> int:
    from .canio import Recorder, open_bus, replay
    from .canlog import LogFormatError, read_log

    try:
        frames = read_log(a.log)
    except (LogFormatError, OSError, UnicodeDecodeError) as e:
        print(f"radsim inject: {e}", file=sys.stderr)
        return 2
    fd = a.fd or any(f.is_fd for f in frames)
    progress = sys.stderr.isatty() if a.progress is None else a.progress
    rec = None
    rec_fh = None
    try:
        bus = open_bus(a.interface, a.channel, fd)
    except Exception as e:  # python-can raises various types for a missing interface
        print(f"radsim inject: cannot open {a.interface} {a.channel}: {e}", file=sys.stderr)
        return 2
    try:
        if a.record is not None:
            ids = _resolve_ids(a.record_ids, a.dbc)
            rbus = open_bus(a.interface, a.channel, True)  # FD answers too
            rec_fh = open(a.record, "w", encoding="ascii", newline="\n")
            rec = Recorder(rbus, rec_fh, a.channel, ids=ids)
            rec.start()
        try:
            stats = replay(frames, bus, speed=None if a.afap else a.speed, progress=progress)
        except KeyboardInterrupt:
            print("radsim inject: interrupted", file=sys.stderr)
            return 130
        finally:
            if rec is not None:
                rec.stop(tail_s=max(0.0, a.record_tail))
                rec.bus.shutdown()
    finally:
        bus.shutdown()
        if rec_fh is not None:
            rec_fh.close()
    if not a.quiet:
        msg = (f"sent {stats.sent} of {len(frames)} frames in {stats.wall_s:.2f} s "
               f"({stats.retries} retries, {stats.failed} failed)")
        if rec is not None:
            msg += f"; recorded {rec.count} frames to {a.record}"
        print(msg)
    for err in stats.errors:
        print(f"radsim inject: send failed: {err}", file=sys.stderr)
    if rec is not None and rec.error is not None:
        print(f"radsim inject: recorder: {rec.error}", file=sys.stderr)
        return 1
    return 1 if stats.failed else 0


def cmd_record(a: argparse.Namespace) -> int:
    from .canio import Recorder, open_bus

    ids = _resolve_ids(a.ids, a.dbc)
    try:
        bus = open_bus(a.interface, a.channel, a.fd)
    except Exception as e:
        print(f"radsim record: cannot open {a.interface} {a.channel}: {e}", file=sys.stderr)
        return 2
    try:
        with open(a.out, "w", encoding="ascii", newline="\n") as fh:
            rec = Recorder(bus, fh, a.channel, ids=ids, duration_s=a.duration,
                           idle_s=a.until_idle)
            rec.run()
    finally:
        bus.shutdown()
    if rec.error is not None and not isinstance(rec.error, KeyboardInterrupt):
        print(f"radsim record: {rec.error}", file=sys.stderr)
        return 1
    if not a.quiet:
        print(f"recorded {rec.count} frames to {a.out}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    a = build_parser().parse_args(argv)
    if a.command == "simulate":
        return cmd_simulate(a)
    if a.command == "inject":
        return cmd_inject(a)
    if a.command == "summary":
        from .summary import summarize

        print(summarize(a.dirs))
        return 0
    return cmd_record(a)


if __name__ == "__main__":
    sys.exit(main())
