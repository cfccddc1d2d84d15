"""The radsim command line: simulate, inject, record, summary, evaluate,
reproduce, tune.

Run `radsim --help` or `radsim COMMAND --help`.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Sequence, TypeAlias

from . import __version__
if TYPE_CHECKING:
    from .runs import Params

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


EXAMPLES_EVALUATE = """\
examples:
  radsim evaluate scenarios/paper.toml --seeds 50 --jobs 2 --markdown out/paper.md
  radsim evaluate scenarios/step.toml --seed-list 0,3,7..9 --figures out/fig
  radsim evaluate scenarios/paper.toml --estimators igmsr,msr --param igmsr.window=64
  radsim evaluate --from-log out/paper/regd.log --truth out/paper
  radsim evaluate --from-json out/paper/estimates.jsonl --truth out/paper
  radsim evaluate --from-log sea-trial.blf --config /etc/regd/regd.ini --figures out/trial
  radsim evaluate scenarios/paper.toml --seeds 5 --estimates-out out/est.csv

In-process it simulates every seed, pairs the plots with one libradreg pairing
engine (primary IGMSR) and feeds the identical samples to every estimator.
From regd's output it decodes the Bias_R<n> frames of a candump log (DBC,
cantools) or the JSON lines, and scores them against DIR's truth (the run the
log was made from). Without --truth, a recording is scored by the cross-radar
residuals of its corrected plots against the main radar's tracks (RMS per axis
before and after correction; sites from regd's INI). Metrics: docs/metrics.md. Seeds 0..N-1 are the reported
seeds; `radsim tune` uses 1000 and up.
"""

EXAMPLES_TUNE = """\
examples:
  radsim tune scenarios/paper.toml --grid igmsr.window=64,128,256 --grid igmsr.kappa=0.02,0.05,0.1
  radsim tune scenarios/paper.toml --train-seeds 1000..1019 --grid ls.window=64,128,256
  radsim tune scenarios/constant.toml --grid rls.forgetting=0.98,0.99,0.995 --objective rmse

Grids of one estimator are searched as their Cartesian product; grids of
different estimators are searched independently (they see identical samples).
Training seeds must be >= 1000, never the reported seeds 0..N-1.
"""

ALL_IDS = "all"
_Subparsers: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"


def seed_list(text: str) -> list[int]:
    """'0,3,7..9' -> [0, 3, 7, 8, 9] (ranges inclusive)."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            if ".." in part:
                lo, hi = (int(x) for x in part.split("..", 1))
                if hi < lo:
                    raise ValueError
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(part))
        except ValueError:
            raise argparse.ArgumentTypeError(f"bad seed or range: {part!r}") from None
    if not out or any(s < 0 for s in out):
        raise argparse.ArgumentTypeError("seeds must be integers >= 0")
    return out


def _estimators(text: str) -> list[str]:
    from .protocol import KINDS  # here, not at import: inject and record need no DBC

    out = [k.strip().lower() for k in text.split(",") if k.strip()]
    bad = [k for k in out if k not in KINDS]
    if bad or not out:
        raise argparse.ArgumentTypeError(
            f"unknown estimator(s) {', '.join(bad) or '(none)'}; choose from {', '.join(KINDS)}")
    return out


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


def _add_simulate(sub: _Subparsers) -> None:
    """The parser of `radsim simulate`."""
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


def _add_inject(sub: _Subparsers) -> None:
    """The parser of `radsim inject`."""
    i = sub.add_parser(
        "inject", help="replay a CAN log onto a CAN interface",
        description="Replay LOG (candump -L, or any format python-can reads: ASC, BLF, MF4 "
                    "with asammdf, TRC, CSV) onto a CAN interface with python-can, "
                    "keeping the log's timing (scaled by --speed) or as fast as possible. "
                    "Pacing uses time.monotonic against the log's timestamps, so it does "
                    "not drift. A full transmit queue (ENOBUFS) is retried with a short "
                    "bounded backoff; frames that still fail are counted and make the exit "
                    "status non-zero.",
        epilog=EXAMPLES_INJECT, formatter_class=argparse.RawDescriptionHelpFormatter)
    i.add_argument("log", metavar="LOG", type=Path,
                   help="log to replay (candump -L, .asc, .blf, .mf4, .trc, ...)")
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


def _add_record(sub: _Subparsers) -> None:
    """The parser of `radsim record`."""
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


def _add_regd_config(sub: _Subparsers) -> None:
    """The parser of regd-config: listed for --help only."""
    # Listed for --help; its own parser (radsim.regdconf) handles the arguments.
    sub.add_parser("regd-config", add_help=False,
                   help="write a regd INI configuration for a simulated scenario "
                        "(radsim regd-config --help)")


def _add_summary(sub: _Subparsers) -> None:
    """The parser of `radsim summary`."""
    m = sub.add_parser(
        "summary", help="print the figures of simulated runs (Markdown tables)",
        description="Read back DIR/scenario.json, truth.csv and plots.csv of runs made by "
                    "`radsim simulate` and print counts, target ranges and the true "
                    "relative-bias ranges as Markdown tables (docs/scenarios.md quotes them).")
    m.add_argument("dirs", metavar="DIR", type=Path, nargs="+", help="output directories")


def _add_evaluate(sub: _Subparsers) -> None:
    """The parser of `radsim evaluate`."""
    e = sub.add_parser(
        "evaluate", help="score the estimators on a scenario (Monte Carlo) or regd's output",
        description="Score bias estimators against the truth: accuracy per axis (the "
                    "paper's Table 1), bias removed, RMSE, RMSE over the Cramer-Rao bound, "
                    "convergence times; mean and standard deviation over seeds. Prints the "
                    "tables (Markdown) and the wall time.",
        epilog=EXAMPLES_EVALUATE, formatter_class=argparse.RawDescriptionHelpFormatter)
    e.add_argument("scenario", metavar="SCENARIO.toml", type=Path, nargs="?",
                   help="scenario to simulate and evaluate in-process")
    seeds = e.add_mutually_exclusive_group()
    seeds.add_argument("--seeds", type=int, metavar="N", default=None,
                       help="evaluate seeds 0..N-1 (default: 10)")
    seeds.add_argument("--seed-list", type=seed_list, metavar="LIST",
                       help="explicit seeds, e.g. 0,3,7..9")
    e.add_argument("--duration", type=_positive, metavar="S",
                   help="override the scenario's duration, seconds")
    e.add_argument("--estimators", type=_estimators, metavar="LIST",
                   help="comma list of estimator kinds (default: every kind in the DBC's "
                        "Estimator value table; a wrong name lists them)")
    e.add_argument("--param", action="append", default=[], metavar="KIND.KEY=VALUE",
                   help="estimator parameter (rr_estimator_config_set key, SI units), e.g. "
                        "igmsr.window=64, kf.q_r=4; `pairing.KEY=VALUE` for the pairing "
                        "engine (rr_pairing_config_set). igmsr.* also configures the engine's "
                        "primary estimator. Repeatable")
    e.add_argument("--figures", type=Path, metavar="DIR",
                   help="write one PNG per registered radar and axis (estimate and truth "
                        "over time) for one seed")
    e.add_argument("--figure-seed", type=int, metavar="N",
                   help="the seed of the figures (default: the first seed)")
    e.add_argument("--markdown", type=Path, metavar="FILE", help="also write the tables here")
    e.add_argument("--json", type=Path, metavar="FILE",
                   help="write every seed's metrics and the aggregate as JSON")
    e.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="worker processes (default: 2, or fewer CPUs)")
    e.add_argument("--band-sigma", type=_positive, default=None, metavar="K",
                   help="convergence band: K times the window bound's standard deviation "
                        "(default 5)")
    e.add_argument("--band-fraction", type=_positive, default=None, metavar="F",
                   help="convergence band: or F times the true bias (default 0.1)")
    e.add_argument("--from-log", type=Path, metavar="LOG",
                   help="score the Bias_R<n> frames of a CAN log (regd --replay-out or "
                        "`radsim record`; candump -L or any format python-can reads) instead "
                        "of running the estimators; without --truth, the cross-radar "
                        "residuals of its corrected plots (needs --config)")
    e.add_argument("--from-json", type=Path, metavar="FILE",
                   help="score regd's --estimates-out JSON lines")
    e.add_argument("--truth", type=Path, metavar="DIR",
                   help="with --from-log/--from-json: the `radsim simulate` output the log "
                        "was produced from")
    e.add_argument("--config", type=Path, metavar="REGD.ini",
                   help="with --from-log and no --truth: regd's configuration (radar sites, "
                        "main radar) for the cross-radar residuals")
    e.add_argument("--plots", type=Path, metavar="LOG",
                   help="with --from-log and no --truth: the radars' own plots, when the "
                        "recording holds only regd's output (regd --replay-out): the main "
                        "radar's tracks and the residuals before correction come from here")
    e.add_argument("--bin", type=_positive, default=60.0, metavar="S",
                   help="with --from-log and no --truth: residual RMS over time in bins of "
                        "S seconds (default 60)")
    e.add_argument("--gate", type=_positive, default=None, metavar="M",
                   help="with --from-log and no --truth: largest distance (m) between a "
                        "corrected plot and the main radar's track it is compared with "
                        "(default: radsim.residuals.DEFAULT_GATE_M)")
    e.add_argument("--estimates-out", type=Path, metavar="FILE",
                   help="export the estimate series (radar, estimator, time, values, "
                        "samples) as CSV, or as Parquet when FILE ends in .parquet "
                        "(needs pyarrow)")
    e.add_argument("--clock", default="auto", metavar="CLOCK",
                   help="with --from-log: mission time of a bias frame: corrplot (newest "
                        "corrected-plot Timestamp before it), epoch (log time - the scenario's "
                        "bus epoch), offset:US (log time - US), auto (corrplot if the log has "
                        "corrected plots, else epoch; default)")
    e.add_argument("--status", choices=("all", "valid"), default="all",
                   help="with --from-log/--from-json: score every published estimate "
                        "(default) or only those with Status Valid")
    e.add_argument("--dbc", metavar="FILE", help="DBC (default: $RADREG_DBC or the repo's)")
    e.add_argument("-q", "--quiet", action="store_true", help="print only the timing line")


def _add_reproduce(sub: _Subparsers) -> None:
    """The parser of `radsim reproduce`."""
    rp = sub.add_parser(
        "reproduce", help="regenerate docs/results.md (every scenario, many seeds)",
        description="Evaluate every scenario in scenarios/ with seeds 0..N-1 and the "
                    "library defaults, and write docs/results.md: the command, the machine, "
                    "the date, the seeds, the tables, the figures (docs/figures/), the "
                    "targets and the comparison with the paper.")
    rp.add_argument("--seeds", type=int, default=50, metavar="N", help="seeds 0..N-1 (default 50)")
    rp.add_argument("--jobs", type=int, default=None, metavar="N",
                    help="worker processes (default: 2, or fewer CPUs)")
    rp.add_argument("--out", type=Path, default=None, metavar="FILE",
                    help="output Markdown (default: docs/results.md when radsim runs from "
                         "a checkout, else ./results.md)")
    rp.add_argument("--figures", type=Path, default=None, metavar="DIR",
                    help="figure directory (default: figures/ next to --out)")
    rp.add_argument("--scenarios", type=Path, nargs="*", metavar="SCENARIO.toml",
                    help="only these scenarios (default: the checkout's scenarios/*.toml, or "
                         "./scenarios/*.toml for an installed radsim; none found: exit 2)")
    rp.add_argument("--duration", type=_positive, metavar="S",
                    help="override every scenario's duration (for a quick look; the "
                         "document says so)")
    rp.add_argument("--param", action="append", default=[], metavar="KIND.KEY=VALUE",
                    help="as for evaluate; the document lists them (default: none, the "
                         "library defaults)")
    rp.add_argument("--tuning", type=Path, metavar="FILE",
                    help="a `radsim tune --markdown` output to include in the document")


def _add_tune(sub: _Subparsers) -> None:
    """The parser of `radsim tune`."""
    tu = sub.add_parser(
        "tune", help="grid search of estimator parameters on training seeds",
        description="Evaluate every combination of a grid on training seeds (1000 and up, "
                    "never the reported seeds) and print the settings ranked by the "
                    "objective, best first.",
        epilog=EXAMPLES_TUNE, formatter_class=argparse.RawDescriptionHelpFormatter)
    tu.add_argument("scenario", metavar="SCENARIO.toml", type=Path)
    tu.add_argument("--train-seeds", type=seed_list, default=None, metavar="LIST",
                    help="training seeds (default 1000..1019; each must be >= 1000)")
    tu.add_argument("--grid", action="append", default=[], required=True,
                    metavar="KIND.KEY=V1,V2,...", help="values to try; repeatable")
    tu.add_argument("--objective", choices=("accuracy", "rmse", "removed"), default="accuracy",
                    help="accuracy: mean over seeds and axes of the accuracy (default); "
                         "rmse: mean over axes of RMSE / full-history bound (lower is better); "
                         "removed: mean share of the bias removed")
    tu.add_argument("--param", action="append", default=[], metavar="KIND.KEY=VALUE",
                    help="fixed parameters besides the grid")
    tu.add_argument("--duration", type=_positive, metavar="S", help="override the duration")
    tu.add_argument("--jobs", type=int, default=None, metavar="N", help="worker processes")
    tu.add_argument("--top", type=int, default=5, metavar="N",
                    help="settings to print per estimator (default 5)")
    tu.add_argument("--markdown", type=Path, metavar="FILE", help="also write the ranking here")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="radsim",
        description="radreg scenario simulator and CAN replay tools: simulate a scenario "
                    "into a candump log and truth files, replay a log onto a CAN bus, "
                    "record what regd publishes.")
    p.add_argument("--version", action="version", version=f"radsim {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    _add_simulate(sub)
    _add_inject(sub)
    _add_record(sub)
    _add_regd_config(sub)
    _add_summary(sub)
    _add_evaluate(sub)
    _add_reproduce(sub)
    _add_tune(sub)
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
    from .canlog import LogFormatError, read_frames

    try:
        frames = read_frames(a.log)
    except (LogFormatError, OSError, UnicodeDecodeError) as e:
        print(f"radsim inject: {e}", file=sys.stderr)
        return 2
    if not frames:
        print(f"radsim inject: {a.log}: no frames to send", file=sys.stderr)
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


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")


PROG_EVALUATE = "radsim evaluate"


def _fail(prog: str, msg: object) -> int:
    print(f"{prog}: {msg}", file=sys.stderr)
    return 2


def cmd_evaluate(a: argparse.Namespace) -> int:
    """`radsim evaluate`: in-process Monte Carlo, regd's output against a
    truth, or a recording without truth (cross-radar residuals)."""
    from . import evaluate as ev

    prog = PROG_EVALUATE
    if a.from_log is not None and a.from_json is not None:
        return _fail(prog, "give --from-log or --from-json, not both")
    from_output = a.from_log is not None or a.from_json is not None
    if from_output and (a.scenario is not None or a.seeds is not None
                        or a.seed_list is not None):
        return _fail(prog, "a scenario or seeds make no sense with --from-log/--from-json "
                           "(the truth is DIR's, or the recording's own)")
    if not from_output and a.scenario is None:
        return _fail(prog, "give SCENARIO.toml, or --from-log/--from-json with --truth, or "
                           "--from-log with --config")
    if a.figures:
        from .report import check_plotting

        try:
            check_plotting()
        except RuntimeError as e:
            return _fail(prog, e)
    try:
        params = ev.parse_params(a.param)
    except ValueError as e:
        return _fail(prog, e)
    if from_output and a.truth is None:
        if a.from_json is not None:
            return _fail(prog, "--from-json needs --truth DIR (the JSON lines hold no plots "
                               "to compare the radars with)")
        return _evaluate_without_truth(a)
    if from_output:
        return _evaluate_output(a, params)
    return _evaluate_in_process(a, params)


def _band(a: argparse.Namespace) -> tuple[float, float]:
    from .scoring import DEFAULT_FRACTION, DEFAULT_K_SIGMA

    return (a.band_sigma if a.band_sigma is not None else DEFAULT_K_SIGMA,
            a.band_fraction if a.band_fraction is not None else DEFAULT_FRACTION)


def _export(a: argparse.Namespace, rows: Iterable[tuple[Any, ...]]) -> str | None:
    """--estimates-out: write the rows; the error message if that failed."""
    from .export import write_estimates
    from .runs import EvaluationError

    if a.estimates_out is None:
        return None
    try:
        n = write_estimates(a.estimates_out, rows)
    except (EvaluationError, OSError) as e:
        return str(e)
    if not a.quiet:
        print(f"wrote {n} estimates to {a.estimates_out}")
    return None


def _evaluate_output(a: argparse.Namespace, params: Params) -> int:
    """--from-log / --from-json with --truth: score regd's estimates."""
    import json as _json

    from . import evaluate as ev
    from .export import estimate_rows
    from .report import figures, tables

    prog = PROG_EVALUATE
    t0 = time.perf_counter()
    kinds = tuple(a.estimators or ev.KINDS)
    k_sigma, frac = _band(a)
    try:
        run = ev.load_run(a.truth)
        extra = ""
        if a.from_log is not None:
            clock, offset = a.clock, 0
            if clock.startswith("offset:"):
                clock, offset = "offset", int(a.clock.split(":", 1)[1])
            dec = ev.decode_bias_log(a.from_log, run, a.dbc, clock, offset)
            pub = dec.published
            extra = (f"{dec.frames} frames, {dec.bias_pages} bias pages, clock {dec.clock}, "
                     f"{dec.unpaired_pages} unpaired pages, {dec.undecodable} undecodable, "
                     f"{dec.no_clock} before the first corrected plot")
            src = str(a.from_log)
        else:
            pub = ev.decode_json(a.from_json)
            src = str(a.from_json)
        pub = {k: v for k, v in pub.items() if k[1] in kinds}
        statuses = None if a.status == "all" else [ev.STATUS_BY_NAME["valid"]]
        scores, series = ev.score_published(run, pub, params,
                                            statuses, k_sigma, frac)
    except (ev.EvaluationError, ValueError, OSError) as e:
        return _fail(prog, e)
    res = ev.SeedResult(int(run.scenario["seed"]), str(run.scenario["name"]), scores, {}, {})
    agg = ev.aggregate([res])
    title = f"{run.scenario['name']} (seed {run.scenario['seed']}), from {src}"
    text = tables(agg, title)
    if not a.quiet:
        print(text)
        if extra:
            print(extra)
    if a.markdown:
        _write(a.markdown, text + "\n")
    if a.figures:
        figures(series, run.t_s(), run.relbias, run.start_us, a.figures,
                f"{run.scenario['name']}_log", title)
    if a.json:
        _write(a.json, _json.dumps({"source": src, "scores": _jsonable(scores),
                                    "aggregate": _jsonable(agg)}, indent=1) + "\n")
    err = _export(a, estimate_rows(series, run.start_us, int(run.scenario["seed"])))
    if err:
        return _fail(prog, err)
    print(f"scored {sum(len(v) for v in series.values())} series in "
          f"{time.perf_counter() - t0:.2f} s")
    return 0


def _evaluate_without_truth(a: argparse.Namespace) -> int:
    """--from-log without --truth: the cross-radar residuals of the corrected
    plots, and the estimates as published."""
    from . import platform_pages as pp
    from . import residuals as rs
    from .export import estimate_rows
    from .published import published_of, read_output
    from .runs import EvaluationError

    prog = PROG_EVALUATE
    t0 = time.perf_counter()
    if a.config is None:
        return _fail(prog, "--from-log without --truth scores the cross-radar residuals and "
                           "needs the radar sites: --config REGD.ini (regd's configuration); "
                           "or give --truth DIR")
    try:
        geo = rs.geometry_from_ini(a.config)
        out = read_output(a.from_log, a.dbc)
        if a.plots is not None:
            out.plots += read_output(a.plots, a.dbc).plots
        res = rs.residuals(out, geo, gate_m=a.gate if a.gate is not None else rs.DEFAULT_GATE_M,
                           bin_s=a.bin)
        pub, _clock, _n = published_of(out, "corrplot" if out.corr_frames else "offset")
    except EvaluationError as e:
        return _fail(prog, e)
    title = f"{Path(a.from_log).name}"
    text = rs.residual_table(res, title)
    plat = pp.platform_table(out.platform, title)
    if plat:
        text += "\n" + plat
    if not a.quiet:
        print(text)
        print(f"{out.frames} frames: {len(out.corr)} corrected plots, {len(out.plots)} radar "
              f"plots, {len(out.bias)} estimates, {out.unjoined} unjoined, "
              f"{out.undecodable} undecodable")
    if a.markdown:
        _write(a.markdown, text + "\n")
    if a.figures:
        rs.residual_figures(res, a.figures, Path(a.from_log).stem, title)
        pp.platform_figures(out.platform, a.figures, Path(a.from_log).stem, title)
    if a.json:
        import json as _json

        _write(a.json, _json.dumps(_jsonable({
            "source": str(a.from_log), "main_radar": geo.main,
            "residuals": {rid: {"compared": int(r.after.shape[0]), "unmatched": r.unmatched,
                                "rms_before": [float(x) for x in r.rms_before],
                                "rms_after": [float(x) for x in r.rms_after]}
                          for rid, r in res.items()},
            "platform": pp.platform_json(out.platform)}), indent=1) + "\n")
    series = {rid: {k: p.series() for (r2, k), p in pub.items() if r2 == rid}
              for rid in {r for r, _ in pub}}
    err = _export(a, estimate_rows(series, 0))
    if err:
        return _fail(prog, err)
    print(f"scored {len(res)} radar(s) without truth in {time.perf_counter() - t0:.2f} s")
    return 0


def _evaluate_in_process(a: argparse.Namespace, params: Params) -> int:
    """SCENARIO.toml: simulate every seed and evaluate it in-process."""
    import json as _json

    from . import evaluate as ev
    from .export import estimate_rows
    from .report import error_figures, figures, tables
    from .scenario import ScenarioError, load_scenario
    from .scoring import mean_error_curves

    prog = PROG_EVALUATE
    t0 = time.perf_counter()
    kinds = tuple(a.estimators or ev.KINDS)
    k_sigma, frac = _band(a)
    jobs = a.jobs if a.jobs is not None else ev.default_jobs()
    seeds = a.seed_list if a.seed_list is not None else list(range(a.seeds if a.seeds else 10))
    fig_seed = a.figure_seed if a.figure_seed is not None else seeds[0]
    if a.figures and fig_seed not in seeds:
        seeds = seeds + [fig_seed]
    spec = ev.EvalSpec(a.scenario, kinds, params, a.duration, a.dbc,
                       False, k_sigma, frac)
    try:
        sc = load_scenario(a.scenario)
        results = ev.evaluate_seeds(spec, seeds, jobs, fig_seed if a.figures else None,
                                    all_series=a.estimates_out is not None)
    except (ScenarioError, OSError, ev.EvaluationError) as e:
        return _fail(prog, e)
    except Exception as e:  # a RadregError (bad --param value) from the library
        from .core import RadregError

        if isinstance(e, RadregError):
            return _fail(prog, e)
        raise
    wall = time.perf_counter() - t0
    agg = ev.aggregate(results)
    name = results[0].scenario
    text = tables(agg, name)
    if not a.quiet:
        print(text)
    if a.markdown:
        _write(a.markdown, text + "\n")
    if a.figures:
        r = next(x for x in results if x.series is not None)
        assert r.series is not None and r.truth_t_s is not None and r.truth_rel is not None
        figures(r.series, r.truth_t_s, r.truth_rel, int(sc.mission_start_us), a.figures, name,
                f"{name}, seed {r.seed}")
        curves = [x.curves for x in results if x.curves is not None]
        error_figures(mean_error_curves(curves), a.figures, name, name)
    _evaluate_platform(a, params, seeds, jobs, fig_seed, name)
    if a.json:
        _write(a.json, _json.dumps({"scenario": str(a.scenario), "seeds": seeds,
                                    "params": params,
                                    "per_seed": [{"seed": r.seed, "scores": _jsonable(r.scores),
                                                  "timing_s": r.timing_s, "counts": r.counts}
                                                 for r in results],
                                    "aggregate": _jsonable(agg)}, indent=1) + "\n")
    rows = [row for r in results if r.series is not None
            for row in estimate_rows(r.series, int(sc.mission_start_us), r.seed)]
    err = _export(a, rows)
    if err:
        return _fail(prog, err)
    per = {k: sum(r.timing_s[k] for r in results) / len(results)
           for k in ("simulate", "pairing", "estimators", "scoring", "total")}
    print(f"evaluated {len(results)} seed(s) x {len(kinds)} estimators in {wall:.2f} s wall "
          f"({jobs} job(s)); per seed: simulate {per['simulate']:.2f} s, pairing "
          f"{per['pairing']:.2f} s, estimators {per['estimators']:.2f} s, scoring "
          f"{per['scoring']:.2f} s, total {per['total']:.2f} s")
    return 0


def _evaluate_platform(a: argparse.Namespace, params: Params, seeds: Sequence[int], jobs: int,
                       fig_seed: int, name: str) -> None:
    """With the extended platform model on (--param pairing.platform_*=1):
    its parameters per radar (value, standard error, status, truth) over the
    seeds, and with --figures their estimate +- 2 standard errors over time
    (radsim.platform_eval; the same engine and samples as the table)."""
    from . import platform_eval as pe

    if not pe.model_on(params):
        return
    res = pe.evaluate_extended_seeds(a.scenario, seeds, params, jobs, a.duration)
    if not a.quiet:
        print(pe.parameter_table(res))
        print()
    if a.figures:
        trace = pe.trace_parameters(a.scenario, fig_seed, params, 10.0, a.duration)
        truth = next(r.truth for r in res if r.seed == fig_seed)
        pe.parameter_figures(trace, truth, a.figures, name, f"{name}, seed {fig_seed}")


def _jsonable(x: object) -> object:
    """NaN/inf -> None and int keys -> str, for json.dumps."""
    import math as _m

    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, float) and not _m.isfinite(x):
        return None
    return x


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "regd-config":
        from .regdconf import main as regd_config_main

        return regd_config_main(argv[1:])
    a = build_parser().parse_args(argv)
    if a.command == "simulate":
        return cmd_simulate(a)
    if a.command == "inject":
        return cmd_inject(a)
    if a.command == "summary":
        from .summary import summarize

        print(summarize(a.dirs))
        return 0
    if a.command == "evaluate":
        return cmd_evaluate(a)
    if a.command == "reproduce":
        from .reproduce import reproduce_main

        return reproduce_main(a)
    if a.command == "tune":
        from .tune import tune_main

        return tune_main(a)
    return cmd_record(a)


if __name__ == "__main__":
    sys.exit(main())
