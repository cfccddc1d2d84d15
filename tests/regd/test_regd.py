"""regd end to end on replays: radsim scenarios -> regd --replay -> the
published frames (decoded with cantools from the DBC) and the JSON estimates,
checked against the simulation's truth and inputs.

Run by ctest (regd_replay) with REGD set to the binary; by hand:
    REGD=build/tools/regd/regd .venv/bin/python -m pytest tests/regd -q
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from regdlog import (Decoder, Frame, added_counters, check_corrections, counters, plot_index,
                     read_jsonl,
                     read_log, write_log)

SRC = Path(os.environ.get("RADREG_SOURCE_DIR", Path(__file__).resolve().parents[2]))
REGD = os.environ.get("REGD", str(SRC / "build" / "tools" / "regd" / "regd"))
DBC = SRC / "drivers" / "can" / "radreg.dbc"
from radsim import regdconf

EX_CONFIG = 78
EX_USAGE = 64
EX_NOINPUT = 66
ALL_COMPARE = ["msr", "ls", "rls", "kf", "igmsr-t"]
DEG = 180.0 / math.pi


# ---- running things ---------------------------------------------------------

def simulate(out: Path, scenario: str, *args: str) -> Path:
    subprocess.run([sys.executable, "-m", "radsim", "simulate", str(SRC / "scenarios" / scenario),
                    "--out", str(out), "-q", *args], check=True)
    return out


def make_ini(run: Path, name: str = "regd.ini", **kw: Any) -> Path:
    kw.setdefault("state_file", "")
    return regdconf.write_regd_ini(run / "scenario.json", run / name, **kw)


def regd(*args: str | Path, check: bool = True, **kw: Any) -> subprocess.CompletedProcess[str]:
    p = subprocess.run([REGD, *map(str, args)], capture_output=True, text=True, timeout=120, **kw)
    if check and p.returncode != 0:
        raise AssertionError(f"regd exited {p.returncode}\n{p.stderr}")
    return p


def replay(run: Path, ini: Path, log: Path | None = None, tag: str = "out",
           *extra: str) -> tuple[Path, Path, str]:
    out, est = run / f"{tag}.log", run / f"{tag}.jsonl"
    p = regd("--config", ini, "--replay", log or run / "plots.log", "--replay-out", out,
             "--estimates-out", est, *extra)
    return out, est, p.stderr


@pytest.fixture(scope="session")
def decoder() -> Decoder:
    return Decoder(DBC)


@pytest.fixture(scope="session")
def paper(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate(tmp_path_factory.mktemp("paper"), "paper.toml", "--duration", "600")


@pytest.fixture(scope="session")
def asynch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate(tmp_path_factory.mktemp("async"), "async.toml", "--duration", "900")


@pytest.fixture(scope="session")
def many(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate(tmp_path_factory.mktemp("many"), "many.toml")  # CAN FD, 1800 s


@pytest.fixture(scope="session")
def paper_run(paper: Path) -> tuple[Path, Path, str]:
    """paper.toml with comparisons MSR and KF (so that several estimators share an id)."""
    return replay(paper, make_ini(paper, compare=["msr", "kf"]))


def load_truth(run: Path) -> np.ndarray:
    return np.atleast_1d(np.genfromtxt(run / "truth.csv", delimiter=",", names=True))


def scenario(run: Path) -> dict[str, Any]:
    import json
    data: dict[str, Any] = json.loads((run / "scenario.json").read_text())
    return data


def registered(run: Path) -> list[int]:
    return [int(r["id"]) for r in scenario(run)["radars"] if not r["main"]]


def outputs(decoder: Decoder, log: Path) -> list[tuple[str, Any]]:
    return list(decoder.outputs(read_log(log)))


# ---- convergence -------------------------------------------------------------

AXES = (("range", "bias_range_m", "std_range_m", "m", 1.0),
        ("azimuth", "bias_azimuth_rad", "std_azimuth_rad", "rad", DEG),
        ("elevation", "bias_elevation_rad", "std_elevation_rad", "rad", DEG))
WARMUP_S = 120.0     # the estimate needs ~100 samples (W = 128, 1-2 plots/s) to settle
AFTER_STEP_S = 240.0  # a step of the bias takes IGMSR about a window to follow
STD_BOUND = 6.0      # per update, in the estimate's own standard errors
RESIDUAL = 0.15      # RMS error over the run / mean |relative bias| per axis


@pytest.mark.parametrize("name, compare", [("paper", []), ("asynch", []), ("many", ALL_COMPARE)])
def test_estimates_converge_to_the_injected_relative_bias(
        name: str, compare: list[str], request: pytest.FixtureRequest) -> None:
    """Tolerance, and why: after WARMUP_S of scenario time every primary update
    is within STD_BOUND of its own reported standard error of truth.csv's
    relative bias (an unbiased estimate with an honest error exceeds 6 sigma
    about once in 10^9 axis-updates; the slow drifts and random walks of these
    scenarios add a lag: the worst seen is 4.9 sigma), except within
    AFTER_STEP_S of a step of the bias; and the RMS error over the same updates
    is under 15 % of the bias (at most 9 % seen; the paper claims more than
    90 % removed for a constant bias, these drift). A daemon bug (sign, units,
    site, radar mix-up, wrong samples) misses both by far: the biases are 8 to
    35 standard errors."""
    run = request.getfixturevalue(name)
    _, est, _ = replay(run, make_ini(run, compare=compare), None, f"conv-{'-'.join(compare)}")
    rows = [r for r in read_jsonl(est) if r["event"] == "update"]
    truth = load_truth(run)
    sj = scenario(run)
    t0 = sj["mission_start_us"]
    for j in registered(run):
        steps = [term["time_s"] for r in sj["radars"] if r["id"] in (j, sj["main_radar"])
                 for terms in r["bias"].values() for term in terms if term["law"] == "step"]
        mine = [r for r in rows if r["radar"] == j and r["primary"]]
        assert mine and all(r["estimator"] == "igmsr" for r in mine)
        t = np.array([r["t_us"] for r in mine], dtype=float)
        tau = (t - t0) / 1e6
        keep = (tau > WARMUP_S) & np.all([(tau < s) | (tau > s + AFTER_STEP_S) for s in steps]
                                          or [np.ones_like(tau, bool)], axis=0)
        assert keep.sum() > 100
        for axis, key, std_key, unit, scale in AXES:
            true = np.interp(t, truth["time_us"], truth[f"relbias_r{j}_{axis}_{unit}"])
            est_v = np.array([r[key] for r in mine])
            std = np.array([r[std_key] for r in mine])
            err = (est_v - true)[keep]
            z = np.abs(err) / std[keep]
            assert z.max() < STD_BOUND, f"radar {j} {axis}: {z.max():.1f} sigma at " \
                f"{tau[keep][z.argmax()]:.0f} s ({err[z.argmax()] * scale:.4g})"
            rms = math.sqrt(float(np.mean(err ** 2)))
            size = float(np.mean(np.abs(true[keep])))
            assert rms < RESIDUAL * size, f"radar {j} {axis}: RMS {rms * scale:.4g} vs " \
                f"bias {size * scale:.4g}"
        # Every comparison estimator got the identical samples: same counts.
        for k in compare:
            theirs = [r for r in rows if r["radar"] == j and r["estimator"] == k]
            assert [r["samples"] for r in theirs] == [r["samples"] for r in mine]
            assert [r["t_us"] for r in theirs] == [r["t_us"] for r in mine]


def test_status_follows_the_documented_rules(paper_run: tuple[Path, Path, str]) -> None:
    """JSON statuses: converging until valid_min_samples (30) samples with quality
    >= 0.5 (the defaults), then valid until quality < 0.3."""
    _, est, _ = paper_run
    for k in ("igmsr", "msr", "kf"):
        rows = [r for r in read_jsonl(est) if r["event"] == "update" and r["estimator"] == k]
        latched = False
        for r in rows:
            if not latched and r["samples"] >= 30 and r["quality"] >= 0.5:
                latched = True
            elif latched and r["quality"] < 0.3:
                latched = False
            assert r["status"] == ("valid" if latched else "converging"), r
        assert latched, f"{k} never became valid"


# ---- corrected plots -----------------------------------------------------------

def test_one_corrected_plot_per_registered_plot(paper: Path, paper_run: tuple[Path, Path, str],
                                                decoder: Decoder) -> None:
    out, _, _ = paper_run
    corr = [c for kind, c in outputs(decoder, out) if kind == "corr"]
    want = sorted(k for k in plot_index(paper) if k[0] in registered(paper))
    got = sorted((c.radar, c.track, c.timestamp_us) for c in corr)
    assert got == want
    assert not any(c.fd for c in corr), "classic plots in, so classic pairs out"
    for r in registered(paper):
        cs = [c.counter for c in corr if c.radar == r]
        assert cs == [i % 16 for i in range(len(cs))], "CorrPlot counter: +1 mod 16 per plot"


def test_corrected_plot_is_the_plot_minus_the_published_bias(
        paper: Path, paper_run: tuple[Path, Path, str], decoder: Decoder) -> None:
    out, _, _ = paper_run
    n = check_corrections(paper, out, decoder)
    total = sum(1 for k in plot_index(paper) if k[0] in registered(paper))
    assert n > 0.9 * total, f"only {n} of {total} plots corrected"


def test_correct_when_always_and_forward_main(paper: Path, decoder: Decoder) -> None:
    ini = make_ini(paper, "always.ini", overrides={"output": {"correct_when": "always",
                                                               "forward_main": "on",
                                                               "corrected_frames": "fd"}})
    out, _, _ = replay(paper, ini, None, "always")
    corr = [c for kind, c in outputs(decoder, out) if kind == "corr"]
    assert len(corr) == len(plot_index(paper)), "main radar forwarded too"
    assert all(c.fd for c in corr)
    main = scenario(paper)["main_radar"]
    plots = plot_index(paper)
    for c in corr:
        if c.radar == main:  # unchanged
            p = plots[(c.radar, c.track, c.timestamp_us)]
            assert abs(c.range_m - p["range_m"]) < 1e-6
    # With "always", the converging estimate is applied too: the first plots
    # after the first sample are already corrected (not passed through).
    first = [c for c in corr if c.radar != main][40:60]
    assert all(abs(c.range_m - plots[(c.radar, c.track, c.timestamp_us)]["range_m"]) > 50
               for c in first)


# ---- bias and heartbeat frames ----------------------------------------------------

def test_bias_frames(paper: Path, paper_run: tuple[Path, Path, str], decoder: Decoder) -> None:
    """Every bias_period_s (1 s of log time, from the first frame): for every
    registered radar, the primary then each comparison, page 0 and page 1 with
    one counter (+1 mod 16 per estimate), values = the latest JSON update before
    the publication time, to the bus resolution."""
    out, est, _ = paper_run
    first = read_log(paper / "plots.log")[0].t_us
    biases = [b for kind, b in outputs(decoder, out) if kind == "bias"]
    rows = [r for r in read_jsonl(est) if r["event"] == "update"]
    order = ["igmsr", "msr", "kf"]
    times = sorted({b.t_us for b in biases})
    assert times[0] == first
    assert all(b - a == 1_000_000 for a, b in zip(times, times[1:-1])), "1 s period"
    counter = {r: 0 for r in registered(paper)}
    for t in times:
        at = [b for b in biases if b.t_us == t]
        assert [b.estimator for b in at] == order * len(registered(paper))
        for b in at:
            assert b.counter == counter[b.radar]
            counter[b.radar] = (counter[b.radar] + 1) % 16
            # Timers due at t fire before the frame received at t; the final
            # publication, at stop, comes after every frame.
            before = [r for r in rows if r["estimator"] == b.estimator and r["radar"] == b.radar
                      and (r["rx_us"] < t or (t == times[-1] and r["rx_us"] <= t))]
            if not before:
                assert b.status == "reset" and b.samples == 0
                continue
            r = before[-1]
            assert b.samples == r["samples"]
            assert abs(b.range_m - r["bias_range_m"]) <= 0.005 + 1e-9
            assert abs(b.azimuth_deg - r["bias_azimuth_rad"] * DEG) <= 0.00005 + 1e-12
            assert abs(b.elevation_deg - r["bias_elevation_rad"] * DEG) <= 0.00005 + 1e-12
            assert abs(b.quality - r["quality"]) <= 0.0005 + 1e-12
            if b.status != "stale":
                assert b.status == r["status"]


def test_heartbeat_bursts(paper: Path, paper_run: tuple[Path, Path, str],
                          decoder: Decoder) -> None:
    out, _, _ = paper_run
    frames_in = read_log(paper / "plots.log")
    bursts = [b for kind, b in outputs(decoder, out) if kind == "heartbeat"]
    assert [b.sequence for b in bursts] == list(range(len(bursts)))
    ts = [b.t_us for b in bursts]
    assert ts[0] == frames_in[0].t_us
    assert all(b - a == 1_000_000 for a, b in zip(ts, ts[1:-1]))
    assert ts[-1] == frames_in[-1].t_us  # the final burst, at stop
    main = scenario(paper)["main_radar"]
    first_main = next(f.t_us for f in frames_in if (f.can_id & 7) == main)
    for b in bursts[:-1]:
        c = counters(b)
        assert c["RxFrames"] == sum(1 for f in frames_in if f.t_us < b.t_us)
        assert all(v == 0 for k, v in c.items() if k != "RxFrames"), c
        assert int(b.pages[0]["ProtocolVersion"]) == 1 and int(b.pages[0]["MainRadar"]) == main
        assert b.state == ("Starting" if b.t_us <= first_main else "Running")
    assert bursts[-1].state == "Stopping"
    assert counters(bursts[-1])["RxFrames"] == len(frames_in)


# ---- bad input ----------------------------------------------------------------------

def pick(frames: list[Frame], can_id: int, n: int, start: int = 50) -> list[int]:
    """Indices of n frames with can_id, well apart, from index `start`."""
    idx = [i for i, f in enumerate(frames) if f.can_id == can_id and i >= start]
    return idx[:: max(1, len(idx) // (n + 1))][1:n + 1]


def _plot_time(f: Frame) -> int:
    """Timestamp (mission us) of a PlotA / PlotB's plot: the A carries it; for a
    B we only need an upper bound, its bus time minus the epoch."""
    return f.t_us - 1_700_000_000 * 1_000_000


def _plot_a(track: int, ts: int, counter: int) -> bytes:
    return (counter | track << 4 | ts << 16).to_bytes(8, "little")


def _plot_b(range_m: float, counter: int, az_raw: int = 1000, el_raw: int = 300) -> bytes:
    return (counter | round(range_m / 0.5) << 4 | az_raw << 24 | el_raw << 40 | 100 << 56
            ).to_bytes(8, "little")


def test_junk_frames_are_counted_and_change_nothing(paper: Path, paper_run: tuple[Path, Path, str],
                                                    decoder: Decoder) -> None:
    """Frames regd must reject, inserted between plots: each counted in its own
    heartbeat counter, and the estimates and corrected plots are bit-identical
    to the clean run's."""
    frames = read_log(paper / "plots.log")
    ifn = frames[0].ifname
    after_b = pick(frames, 0x109, 8)  # after a PlotB of radar 1: between plots
    junk: dict[int, list[Frame]] = {}

    def add(k: int, *fs: Frame) -> None:
        junk.setdefault(after_b[k], []).extend(fs)

    def at(k: int) -> int:
        return frames[after_b[k]].t_us

    add(0, Frame(at(0), ifn, 0x123, bytes(8)), Frame(at(0), ifn, 0x7FF, b"\x01"),
        Frame(at(0), ifn, 0x18FF0001, bytes(8), extended=True))              # UnknownId 3
    add(1, Frame(at(1), ifn, 0x105, bytes(8)), Frame(at(1), ifn, 0x116, bytes(16), fd=True))
    #                                                       unconfigured radars: UnknownId 2
    add(2, Frame(at(2), ifn, 0x109, bytes(7)),                              # WrongDlc: 7 bytes
        Frame(at(2), ifn, 0x101, bytes(16), fd=True),                       # PlotA as FD
        Frame(at(2), ifn, 0x101, b"", rtr=True))                           # remote frame
    bad_el = bytearray(8)
    bad_el[5], bad_el[6] = 0xFF, 0x7F                                       # elevation 98.3 deg
    add(3, Frame(at(3), ifn, 0x109, bytes(bad_el)), Frame(at(3), ifn, 0x10A, bytes(bad_el)))
    #                                                                       OutOfRange 2
    add(4, Frame(at(4), ifn, 0x004, bytes(8), error=True),
        Frame(at(4), ifn, 0x004, bytes([0, 4, 0, 0, 0, 0, 0, 0]), error=True))  # ErrorFrames 2
    add(6, Frame(at(6), ifn, 0x280, bytes(8)))                              # UnknownId 1
    # A plot of radar 1 at 100 m (a new track, far from every main track: it
    # pairs with nothing) once the estimate (~+400 m) is applied: its
    # corrected range would be negative, so it is not sent (TxDrops 2).
    plots = plot_index(paper)
    t_prev = frames[after_b[5]]
    ts_prev = max(k[2] for k in plots if k[0] == 1 and k[2] < _plot_time(t_prev))
    ts_next = min(k[2] for k in plots if k[0] == 1 and k[2] > ts_prev)
    near = Frame(t_prev.t_us, ifn, 0x101, _plot_a(4000, (ts_prev + ts_next) // 2, 9))
    add(5, near, Frame(t_prev.t_us, ifn, 0x109, _plot_b(100.0, 9)))
    # Duplicates: a PlotB repeated right after itself, twice; a PlotA once.
    a_idx = pick(frames, 0x101, 3, start=after_b[6] + 1)
    out_frames: list[Frame] = []
    for i, f in enumerate(frames):
        out_frames.append(f)
        if i == after_b[7]:
            out_frames += [f, f]                                            # Duplicate 2
        if i == a_idx[0]:
            out_frames.append(f)                                            # Duplicate 1
        out_frames += junk.get(i, [])
    log = write_log(paper / "junk-in.log", out_frames)
    ini = make_ini(paper, compare=["msr", "kf"])
    out, est, err = replay(paper, ini, log, "junk")

    clean_out, clean_est, _ = paper_run
    assert read_jsonl(est) == read_jsonl(clean_est), "estimates changed by junk"
    clean = [x for x in outputs(decoder, clean_out) if x[0] != "heartbeat"]
    dirty = [x for x in outputs(decoder, out) if x[0] != "heartbeat"]
    assert dirty == clean, "published estimates or corrected plots changed by junk"
    last = counters([b for kind, b in outputs(decoder, out) if kind == "heartbeat"][-1])
    assert last == {"RxFrames": len(out_frames), "UnknownId": 6, "WrongDlc": 3, "OutOfRange": 2,
                    "UnmatchedPart": 0, "Duplicate": 3, "TimeBackwards": 0, "ErrorFrames": 2,
                    "KernelDrops": 0, "TxDrops": 2}
    assert "unconfigured=2" in err and "ignored=0" in err and "corr_unrepresentable=1" in err


def test_lost_and_reordered_frames_are_counted(paper: Path, decoder: Decoder) -> None:
    """Lost parts (UnmatchedPart) and plots out of time order (TimeBackwards):
    counted exactly; each such plot gives no corrected plot; the rest do."""
    frames = read_log(paper / "plots.log")
    n_b, n_a, n_swap = 3, 2, 2
    drop_b = pick(frames, 0x109, n_b, start=100)
    drop_a = pick(frames, 0x101, n_a, start=drop_b[-1] + 10)
    # Swap the payloads of two consecutive radar-1 plots (A, B of each), twice:
    # the later plot comes first, the earlier one is then behind it in time.
    r1 = [i for i, f in enumerate(frames) if f.can_id in (0x101, 0x109) and i > drop_a[-1] + 10]
    r1 = r1[1:] if frames[r1[0]].can_id == 0x109 else r1  # start at a PlotA
    swaps = [r1[0:4], r1[40:44]]
    out = list(frames)
    for a1, b1, a2, b2 in swaps:
        assert [frames[k].can_id for k in (a1, b1, a2, b2)] == [0x101, 0x109, 0x101, 0x109]
        out[a1], out[a2] = replace(frames[a2], t_us=frames[a1].t_us), \
            replace(frames[a1], t_us=frames[a2].t_us)
        out[b1], out[b2] = replace(frames[b2], t_us=frames[b1].t_us), \
            replace(frames[b1], t_us=frames[b2].t_us)
    out = [f for i, f in enumerate(out) if i not in drop_b and i not in drop_a]
    log = write_log(paper / "lost-in.log", out)
    res, _, _ = replay(paper, make_ini(paper), log, "lost")
    got = outputs(decoder, res)
    last = counters([b for kind, b in got if kind == "heartbeat"][-1])
    assert last == {"RxFrames": len(out), "UnknownId": 0, "WrongDlc": 0, "OutOfRange": 0,
                    "UnmatchedPart": n_b + n_a, "Duplicate": 0, "TimeBackwards": n_swap,
                    "ErrorFrames": 0, "KernelDrops": 0, "TxDrops": 0}
    n_r1 = sum(1 for k in plot_index(paper) if k[0] == 1)
    corr = [c for kind, c in got if kind == "corr"]
    assert len(corr) == n_r1 - n_b - n_a - n_swap


def test_mission_clock_reset_is_followed(paper: Path, decoder: Decoder) -> None:
    """The shared mission clock goes back 20 minutes half-way (every plot
    Timestamp after that point, both radars): the main radar's first
    REGD_CLOCK_RESET_PLOTS (8) plots on the new clock tell regd it is a reset,
    not reordering; what came before that is rejected and counted, the rest is
    registered on, with the estimate kept."""
    jump = 1200 * 1_000_000  # the run's mission clock starts at 1000 s: stays positive
    frames = read_log(paper / "plots.log")
    half = len(frames) // 2
    half += frames[half].can_id != 0x101 and frames[half].can_id != 0x102  # start at a PlotA
    out = []
    for i, f in enumerate(frames):
        if i >= half and f.can_id in (0x101, 0x102):
            ts = int.from_bytes(f.data[2:8], "little") - jump
            f = replace(f, data=f.data[:2] + ts.to_bytes(6, "little"))
        out.append(f)
    # Expected rejections: every plot after the jump until the 8th main plot.
    main_seen = rejected = 0
    eighth = 0
    for f in out[half:]:
        if f.can_id == 0x102:
            main_seen += 1
            if main_seen == 8:
                eighth = int.from_bytes(f.data[2:8], "little")
                break
            rejected += 1
        elif f.can_id == 0x101:
            rejected += 1
    last_main = max(int.from_bytes(f.data[2:8], "little") for f in out[:half] if f.can_id == 0x102)
    res, est, err = replay(paper, make_ini(paper), write_log(paper / "reset-in.log", out), "reset")
    assert f"the mission clock went back {(last_main - eighth) / 1e6:.6f} s" in err
    assert "clock_resets=1" in err
    got = outputs(decoder, res)
    last = counters([b for kind, b in got if kind == "heartbeat"][-1])
    assert last["TimeBackwards"] == rejected and last["UnmatchedPart"] == 0
    r1_rejected = rejected - 7
    n_r1 = sum(1 for k in plot_index(paper) if k[0] == 1)
    assert len([c for kind, c in got if kind == "corr"]) == n_r1 - r1_rejected
    rows = [r for r in read_jsonl(est) if r["event"] == "update"]
    after = [r for r in rows if r["rx_us"] > frames[half].t_us + 60_000_000]
    assert after and after[-1]["samples"] > after[0]["samples"] + 100, "registration went on"
    assert after[0]["samples"] > 200, "the estimate was kept, not restarted"
    truth = load_truth(paper)
    r = after[-1]
    true = np.interp(r["t_us"] + jump, truth["time_us"], truth["relbias_r1_range_m"])
    assert abs(r["bias_range_m"] - true) < STD_BOUND * r["std_range_m"]


def test_stale_while_a_radar_is_silent(paper: Path, decoder: Decoder) -> None:
    """Radar 1 silent for 70 s: its estimate goes Stale 30 s (stale_after_s) after
    its last sample, plots are still corrected with it, and it is Valid again
    with the next sample."""
    frames = read_log(paper / "plots.log")
    t0 = frames[0].t_us
    lo, hi = t0 + 300_000_000, t0 + 370_000_000
    kept = [f for f in frames if not ((f.can_id & 7) == 1 and lo <= f.t_us < hi)]
    res, est, _ = replay(paper, make_ini(paper), write_log(paper / "gap-in.log", kept), "gap")
    rows = [r for r in read_jsonl(est) if r["event"] == "update"]
    last_rx = max(r["rx_us"] for r in rows if r["rx_us"] < hi)
    next_rx = min(r["rx_us"] for r in rows if r["rx_us"] >= hi)
    for b in (b for kind, b in outputs(decoder, res) if kind == "bias"):
        if last_rx + 30_000_000 < b.t_us <= next_rx:
            assert b.status == "stale", b
        elif lo - 100_000_000 < b.t_us <= last_rx + 30_000_000 or next_rx < b.t_us < hi + 60e6:
            assert b.status == "valid", b
    assert check_corrections(paper, res, decoder) > 0


# ---- FD, comparisons, determinism ----------------------------------------------------

def test_many_fd_all_estimators_published(many: Path, decoder: Decoder) -> None:
    out, est, _ = replay(many, make_ini(many, compare=ALL_COMPARE), None, "all")
    got = outputs(decoder, out)
    corr = [c for kind, c in got if kind == "corr"]
    assert corr and all(c.fd for c in corr), "FD plots in, FD corrected plots out"
    want = sorted(k for k in plot_index(many) if k[0] in registered(many))
    assert sorted((c.radar, c.track, c.timestamp_us) for c in corr) == want
    biases = [b for kind, b in got if kind == "bias"]
    for t in sorted({b.t_us for b in biases})[:-1]:
        at = [(b.radar, b.estimator) for b in biases if b.t_us == t]
        assert at == [(r, k) for r in registered(many) for k in ["igmsr", *ALL_COMPARE]]
    final = [b for b in biases if b.t_us == biases[-1].t_us]
    assert all(b.status == "valid" for b in final), final
    check_corrections(many, out, decoder)


def test_replay_is_deterministic(paper: Path, paper_run: tuple[Path, Path, str]) -> None:
    out, est, _ = replay(paper, make_ini(paper, compare=["msr", "kf"]), None, "again")
    assert out.read_bytes() == paper_run[0].read_bytes()
    assert est.read_bytes() == paper_run[1].read_bytes()


# ---- signals and the state file --------------------------------------------------------

class Daemon:
    """regd --replay - fed through a pipe, so a test decides what it has read."""

    def __init__(self, run: Path, ini: Path, tag: str, *extra: str) -> None:
        self.err_path = run / f"{tag}.stderr"
        self.est = run / f"{tag}.jsonl"
        self.out = run / f"{tag}.log"
        self.err = self.err_path.open("w")
        self.p = subprocess.Popen([REGD, "--config", str(ini), "--replay", "-", "--replay-out",
                                   str(self.out), "--estimates-out", str(self.est), *extra],
                                  stdin=subprocess.PIPE, stderr=self.err, text=True)
        self.sent = 0
        # Signals only once the handlers are in place (SIGUSR1 would kill it before).
        self.wait_for("replaying standard input")

    def wait_for(self, text: str, timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while text not in self.stderr():
            assert self.p.poll() is None, f"regd exited {self.p.returncode}\n{self.stderr()}"
            assert time.monotonic() < deadline, f"no '{text}' from regd\n{self.stderr()}"
            time.sleep(0.02)

    def send(self, frames: list[Frame]) -> None:
        assert self.p.stdin is not None
        self.p.stdin.write("".join(f.line() + "\n" for f in frames))
        self.p.stdin.flush()
        self.sent += len(frames)

    def stderr(self) -> str:
        return self.err_path.read_text()

    def wait_read(self, timeout: float = 30.0) -> None:
        """SIGUSR1 until the status line says every frame sent was handled."""
        deadline = time.monotonic() + timeout
        want = f"frames_done={self.sent} "
        while time.monotonic() < deadline:
            self.p.send_signal(signal.SIGUSR1)
            time.sleep(0.05)
            if want in self.stderr():
                return
        raise AssertionError(f"regd did not report {want}\n{self.stderr()}")

    def stop(self, sig: int | None = signal.SIGTERM) -> int:
        if sig is not None:
            self.p.send_signal(sig)
        else:
            assert self.p.stdin is not None
            self.p.stdin.close()
        rc = self.p.wait(timeout=60)
        self.err.close()
        return rc


def test_sigterm_saves_and_restart_warm_starts(paper: Path, tmp_path: Path) -> None:
    frames = read_log(paper / "plots.log")
    half = len(frames) // 2
    state = tmp_path / "state.bin"
    ini = make_ini(paper, "warm.ini", compare=["msr", "kf"], state_file=str(state))
    d = Daemon(paper, ini, "warm1")
    d.send(frames[:half])
    d.wait_read()
    assert d.stop() == 0
    err1 = d.stderr()
    assert "signal 15: stopping" in err1 and "no state file" in err1
    assert state.exists() and not Path(str(state) + ".tmp").exists()
    last = {}
    for r in read_jsonl(d.est):
        if r["event"] == "update":
            last[(r["radar"], r["estimator"])] = r
    assert set(last) == {(1, "igmsr"), (1, "msr"), (1, "kf")}

    # Restart on the rest of the log: the first lines are the restored states.
    out2, est2, err2 = replay(paper, ini, write_log(tmp_path / "rest.log", frames[half:]), "warm2")
    assert "radar 1 igmsr: warm start" in err2 and "restored 3 of 3 estimators" in err2
    rows = read_jsonl(est2)
    restored = {(r["radar"], r["estimator"]): r for r in rows if r["event"] == "restored"}
    assert set(restored) == set(last)
    for k, r in restored.items():
        for field in ("bias_range_m", "bias_azimuth_rad", "bias_elevation_rad", "std_range_m",
                      "std_azimuth_rad", "std_elevation_rad", "quality", "samples", "t_us"):
            assert r[field] == last[k][field], (k, field)
        assert r["status"] == "valid"
        nxt = next(x for x in rows if x["event"] == "update" and
                   (x["radar"], x["estimator"]) == k)
        assert nxt["samples"] > last[k]["samples"], "continued, not restarted"
    # The first published estimate after the restart is the saved one, Valid.
    biases = [b for kind, b in Decoder(DBC).outputs(read_log(out2)) if kind == "bias"]
    first = biases[0]
    assert first.estimator == "igmsr" and first.status == "valid"
    assert abs(first.range_m - last[(1, "igmsr")]["bias_range_m"]) <= 0.005

    # A changed primary configuration: that estimator starts cold, the others warm.
    ini3 = make_ini(paper, "warm3.ini", compare=["msr", "kf"], state_file=str(state),
                    overrides={"estimator": {"window": 64}})
    _, est3, err3 = replay(paper, ini3, tmp_path / "rest.log", "warm3")
    assert "radar 1 igmsr: configuration changed since the state was saved: cold start" in err3
    assert "restored 2 of 3 estimators" in err3
    rows3 = read_jsonl(est3)
    assert {r["estimator"] for r in rows3 if r["event"] == "restored"} == {"msr", "kf"}
    first3 = next(r for r in rows3 if r["event"] == "update" and r["estimator"] == "igmsr")
    assert first3["samples"] <= 3  # cold

    # A corrupted state file: rejected with a message, cold start, no crash.
    data = bytearray(state.read_bytes())
    data[len(data) // 2] ^= 0xFF
    state.write_bytes(bytes(data))
    _, est4, err4 = replay(paper, ini, tmp_path / "rest.log", "warm4")
    assert "CRC mismatch" in err4 and "cold start" in err4
    assert not [r for r in read_jsonl(est4) if r["event"] == "restored"]


def test_periodic_save_survives_kill_9(paper: Path, tmp_path: Path) -> None:
    frames = read_log(paper / "plots.log")
    state = tmp_path / "state.bin"
    ini = make_ini(paper, "kill.ini", state_file=str(state), overrides={"regd": {"save_period_s": 20}})
    d = Daemon(paper, ini, "kill")
    d.send(frames[: len(frames) // 2])
    d.wait_read()
    assert state.exists(), "saved every 20 s of log time"
    assert d.stop(signal.SIGKILL) == -signal.SIGKILL
    _, _, err = replay(paper, ini, write_log(tmp_path / "rest.log", frames[len(frames) // 2:]),
                       "kill2")
    assert "radar 1 igmsr: warm start" in err


def test_sighup_bad_config_keeps_running_good_config_applies(paper: Path, tmp_path: Path,
                                                            decoder: Decoder) -> None:
    frames = read_log(paper / "plots.log")
    ini = tmp_path / "hup.ini"
    ini.write_text(regdconf.regd_ini(paper / "scenario.json", state_file="", compare=["msr"]))
    good = ini.read_text()
    d = Daemon(paper, ini, "hup")
    third = len(frames) // 3
    d.send(frames[:third])
    d.wait_read()
    ini.write_text(good.replace("[estimator]", "[estimator]\nwindow = 100000"))
    d.p.send_signal(signal.SIGHUP)
    d.send(frames[third:2 * third])
    d.wait_read()
    err = d.stderr()
    assert f"regd: error: {ini}:" in err and "[estimator] window: 100000 is out of range" in err
    assert "reload failed: the new configuration is invalid; still running on the old one" in err
    # A valid change: a comparison added; the running estimators keep their state.
    ini.write_text(good.replace("compare = msr", "compare = msr, kf"))
    d.p.send_signal(signal.SIGHUP)
    d.send(frames[2 * third:])
    assert d.stop(None) == 0  # end of input
    err = d.stderr()
    assert "reload: 2 estimator states kept, 1 started cold" in err and "reload done" in err
    rows = read_jsonl(d.est)
    reload_rows = [r for r in rows if r["event"] == "reload"]
    assert {r["estimator"] for r in reload_rows} == {"igmsr", "msr", "kf"}
    kept = [r for r in reload_rows if r["estimator"] == "igmsr"][0]
    assert kept["samples"] > 100
    # Nothing was lost around the reloads: one corrected plot per plot.
    corr = [c for kind, c in outputs(decoder, d.out) if kind == "corr"]
    assert len(corr) == sum(1 for k in plot_index(paper) if k[0] == 1)


# ---- command line -------------------------------------------------------------------------

def test_bad_config_exits_78_with_file_line_key(tmp_path: Path) -> None:
    ini = tmp_path / "bad.ini"
    ini.write_text("[regd]\nmain_radar = 2\n[radar.1]\nsite = 0, 0\n")
    p = regd("--config", ini, check=False)
    assert p.returncode == EX_CONFIG
    lines = p.stderr.splitlines()
    assert f"regd: error: {ini}:4: [radar.1] site: '0, 0' is not three numbers x, y, z " \
           "(metres)" in lines
    assert lines[-1] == "regd: error: invalid configuration: not started"
    assert all(line.startswith("regd: ") for line in lines)


def test_command_line(paper: Path) -> None:
    ini = make_ini(paper, "cli.ini")
    p = regd("--config", ini, "--check-config")
    assert p.stdout.endswith(f"{ini}: ok\n")
    assert regd("--bogus", check=False).returncode == EX_USAGE
    assert regd(check=False).returncode == EX_USAGE
    assert regd("-c", ini, "--replay-out", "x.log", check=False).returncode == EX_USAGE
    p = regd("-c", ini, "--replay", paper / "plots.log", "--replay-out", paper / "plots.log",
             check=False)
    assert p.returncode == EX_USAGE and "is the replay log itself" in p.stderr
    assert len(read_log(paper / "plots.log")) > 1000  # not emptied
    p = regd("-c", ini, "--replay", paper / "absent.log", check=False)
    assert p.returncode == EX_NOINPUT and "cannot open the replay log" in p.stderr
    h = regd("--help").stdout
    for section in ("SYNOPSIS", "DESCRIPTION", "OPTIONS", "CONFIGURATION FILE", "SIGNALS",
                    "FILES", "EXIT STATUS", "EXAMPLES"):
        assert f"\n{section}\n" in h
    assert regd("--version").stdout.startswith("regd ")
    s = regd("-c", ini, "-r", paper / "plots.log", "--stats", "-q").stdout
    import json
    st = json.loads(s.splitlines()[-1])
    assert st["frames_read"] == st["frames_processed"] == len(read_log(paper / "plots.log"))
    assert st["latency_ns"]["count"] == st["corrected_plots"] > 0


def test_regdconf(paper: Path, tmp_path: Path) -> None:
    text = regdconf.regd_ini(paper / "scenario.json", compare=["kf"], interface="can3",
                             overrides={"radar.1.estimator": {"window": 32}})
    sj = scenario(paper)
    for r in sj["radars"]:
        site = ", ".join(repr(float(x)) for x in r["site_estimator_m"])
        assert f"[radar.{r['id']}]" in text and f"site = {site}" in text
    assert f"main_radar = {sj['main_radar']}" in text and "input = can3" in text
    ini = tmp_path / "x.ini"
    assert regdconf.main([str(paper / "scenario.json"), "--out", str(ini), "--compare", "msr,kf",
                          "--set", "status.valid_min_samples=12"]) == 0
    assert "valid_min_samples = 12" in ini.read_text()
    assert regd("--config", ini, "--check-config").returncode == 0
    assert regdconf.main([str(paper / "scenario.json"), "--compare", "nope"]) == 2
    with pytest.raises(ValueError):
        regdconf.regd_ini(paper / "scenario.json", estimator="nope")


# ---- the extended platform model (issue 13) ------------------------------------

def test_platform_model_switched_in_the_ini_reaches_the_json(tmp_path: Path) -> None:
    """tilt.toml with [pairing] platform_tilt = 1: the primary's JSON lines
    carry the tilt with its standard error, the estimate near the scenario's
    0.3 / -0.2 degree; with the model off (the default) there is no platform
    object."""
    import json

    run = simulate(tmp_path / "tilt", "tilt.toml", "--duration", "900")
    on = make_ini(run, "on.ini", overrides={"pairing": {"platform_tilt": 1}})
    _, est_on, _ = replay(run, on, None, "on")
    _, est_off, _ = replay(run, make_ini(run, "off.ini"), None, "off")
    lines = [json.loads(x) for x in est_on.read_text().splitlines()]
    prim = [x for x in lines if x["event"] == "update" and x["primary"] and x["radar"] == 1]
    assert prim and "platform" in prim[-1]
    pl = prim[-1]["platform"]
    assert pl["site_x"]["status"] == "off" and pl["clock"]["status"] == "off"
    for name, truth in (("pitch", 0.3), ("roll", -0.2)):
        assert pl[name]["status"] == "estimated"
        assert abs(pl[name]["value"] * DEG - truth) < 4 * pl[name]["std_error"] * DEG + 1e-3
    assert pl["updates"] > 100
    off = [json.loads(x) for x in est_off.read_text().splitlines()]
    assert off and all("platform" not in x for x in off)


def test_platform_frames_follow_the_primary_bias_frames(tmp_path: Path, decoder: Decoder) -> None:
    """tilt.toml with the tilt group on: after every primary Bias_R1 estimate
    regd sends the six Platform_R1 pages in order with that estimate's
    Counter; the last pitch and roll pages are estimated near the
    scenario's 0.3 / -0.2 degree, the site and clock pages off. Model off:
    no Platform frame at all."""
    run = simulate(tmp_path / "tilt", "tilt.toml", "--duration", "900")
    on = make_ini(run, "on.ini", overrides={"pairing": {"platform_tilt": 1}})
    log_on, _, _ = replay(run, on, None, "on")
    log_off, _, _ = replay(run, make_ini(run, "off.ini"), None, "off")
    out = list(decoder.outputs(read_log(log_on)))
    names = ["SiteX", "SiteY", "SiteZ", "Pitch", "Roll", "Clock"]
    groups = 0
    i = 0
    while i < len(out):
        kind, obj = out[i]
        if kind == "bias" and obj.radar == 1 and obj.estimator == "igmsr":
            pages = [o for k, o in out[i + 1:i + 7] if k == "platform"]
            assert [p.name for p in pages] == names, f"after the estimate at {obj.t_us}"
            assert all(p.radar == 1 and p.counter == obj.counter for p in pages)
            last = {p.name: p for p in pages}
            groups += 1
            i += 7
            continue
        assert kind != "platform", "a Platform page that does not follow a primary estimate"
        i += 1
    assert groups > 100
    for name in ("SiteX", "SiteY", "SiteZ", "Clock"):
        assert last[name].status == "off" and last[name].value == 0.0
    for name, truth in (("Pitch", 0.3), ("Roll", -0.2)):
        assert last[name].status == "estimated"
        assert 0.0 < last[name].std_error < 0.1
        assert abs(last[name].value - truth) < 4 * last[name].std_error + 1e-3
    assert all(k != "platform" for k, _ in decoder.outputs(read_log(log_off)))


def test_state_file_keeps_the_platform_model(tmp_path: Path, decoder: Decoder) -> None:
    """Warm restart with the extended model on (tilt.toml, tilt group): the
    state saved after the first half carries the model; the restart on the
    second half reports it restored, and its first Platform pages carry the
    saved parameters (the last pages of the first run, to the resolution),
    not the prior. A changed model configuration starts the model cold."""
    run = simulate(tmp_path / "tilt", "tilt.toml", "--duration", "900")
    frames = read_log(run / "plots.log")
    half = len(frames) // 2
    state = tmp_path / "state.bin"
    ini = make_ini(run, "warm.ini", state_file=str(state),
                   overrides={"pairing": {"platform_tilt": 1}})
    out1, _, err1 = replay(run, ini, write_log(tmp_path / "first.log", frames[:half]), "w1")
    assert state.exists(), err1

    def platform_pages(log: Path) -> list[Any]:
        return [p for k, p in decoder.outputs(read_log(log)) if k == "platform" and p.radar == 1]

    last = {p.name: p for p in platform_pages(out1)[-6:]}
    assert last["Pitch"].status == "estimated" and last["Roll"].status == "estimated"
    out2, _, err2 = replay(run, ini, write_log(tmp_path / "rest.log", frames[half:]), "w2")
    assert "radar 1 platform model: warm start" in err2, err2
    first = {p.name: p for p in platform_pages(out2)[:6]}
    for name in ("Pitch", "Roll"):
        assert first[name].status == "estimated", (name, first[name])
        # one publication later at most: within a few standard errors of the saved value
        assert abs(first[name].value - last[name].value) < 2 * last[name].std_error + 2e-5
        assert first[name].std_error <= last[name].std_error + 2e-5
    # a cold restart (no state file) starts at the prior: unobservable
    cold = make_ini(run, "cold.ini", overrides={"pairing": {"platform_tilt": 1}})
    out3, _, _ = replay(run, cold, tmp_path / "rest.log", "w3")
    assert platform_pages(out3)[3].status == "unobservable"
    # a changed model configuration: the model is not restored
    ini4 = make_ini(run, "warm4.ini", state_file=str(state),
                    overrides={"pairing": {"platform_tilt": 1, "platform_prior_tilt_rad": 0.02}})
    _, _, err4 = replay(run, ini4, tmp_path / "rest.log", "w4")
    assert "radar 1 platform model: warm start" not in err4, err4


def _help_parameters() -> list[tuple[str, str]]:
    """(name, domain) of every row of regd --help's PARAMETERS section."""
    out = regd("--help").stdout
    lines = out[out.index("\nPARAMETERS"):].splitlines()[3:]
    rows = []
    for name_line, domain_line in zip(lines[0::2], lines[1::2]):
        if not name_line.startswith("    ") or name_line.startswith("     "):
            break
        rows.append((name_line.split()[0], domain_line.split(": ", 1)[1]))
    return rows


def test_regdconf_follows_the_param_table(paper: Path, tmp_path: Path) -> None:
    """regdconf reads the core's parameter table (ctypes) and agrees with regd's
    --help (generated from the same table) row for row; every [pairing] and
    estimator key regdconf writes is one regd accepts, and one outside its
    domain is refused before regd sees it."""
    table = regdconf.parameters()
    assert [(p.name, p.domain_text()) for p in table] == _help_parameters()
    assert regdconf.find_param("reacquire_after", "pairing") is not None
    checked = 0
    for p in table:
        kinds = (["pairing"] if p.applies_to("pairing") else []) + \
                [k for k in regdconf.ESTIMATORS if p.applies_to(k)]
        for kind in kinds:
            section = "pairing" if kind == "pairing" else "estimator"
            if p.bounds & regdconf.NO_MIN:
                v = -1.0
            elif not p.bounds & regdconf.MIN_OPEN:
                v = p.min  # the closed lower end itself
            elif p.bounds & regdconf.NO_MAX:
                v = p.min + 1.0
            else:
                v = (p.min + p.max) / 2
            value: Any = int(v) if p.type != regdconf.TYPE_REAL else v
            if p.type == regdconf.TYPE_BOOL:
                value = bool(v)
            keys: dict[str, Any] = {p.name: value}
            if p.name.startswith("bandwidth_") and kind in ("igmsr", "igmsr-t"):
                keys["adaptive"] = False
            ini = tmp_path / f"{p.name}-{kind}.ini"
            ini.write_text(regdconf.regd_ini(paper / "scenario.json", state_file="",
                                             estimator="igmsr" if kind == "pairing" else kind,
                                             overrides={section: keys}))
            r = regd("--config", ini, "--check-config", check=False)
            assert r.returncode == 0, (p.name, kind, value, r.stderr)
            checked += 1
            if p.type in (regdconf.TYPE_REAL, regdconf.TYPE_UINT) and not p.bounds & regdconf.NO_MAX:
                with pytest.raises(ValueError, match="out of range"):
                    regdconf.regd_ini(paper / "scenario.json", overrides={
                        section: {p.name: p.max * 2 + 1}},
                        estimator="igmsr" if kind == "pairing" else kind)
    assert checked > 40
    with pytest.raises(ValueError, match="not a parameter"):
        regdconf.regd_ini(paper / "scenario.json", overrides={"pairing": {"no_such_key": 1}})
    with pytest.raises(ValueError, match="not a parameter"):
        regdconf.regd_ini(paper / "scenario.json", overrides={"estimator": {"forgetting": 0.9}})


# ---- time order: one owner (the pairing engine), regd equals in-process ----------------

TS_MASK = (1 << 48) - 1


def _ts(f: Frame) -> int:
    return int.from_bytes(f.data[2:8], "little")


def _with_ts(f: Frame, ts: int) -> Frame:
    return replace(f, data=f.data[:2] + (ts & TS_MASK).to_bytes(6, "little"))


def hostile_time_log(run: Path) -> list[Frame]:
    """The run's log with plots the time rules refuse: per radar, plots behind
    their radar's newest (radar 1 and the main radar); a stuck timestamp bit
    (bit 40, +12.7 days) on two consecutive PlotA frames of radar 1, the
    non-main radar; and the shared mission clock going back 1200 s at three
    quarters of the run (every plot of every radar from there on)."""
    frames = read_log(run / "plots.log")
    main = scenario(run)["main_radar"]
    a1, am = 0x100 | 1, 0x100 | main
    out = list(frames)
    r1 = [i for i, f in enumerate(frames) if f.can_id == a1]
    rm = [i for i, f in enumerate(frames) if f.can_id == am]
    n = len(frames)
    # behind: a plot stamped 2 ms before its radar's previous plot
    for idx in (r1[len(r1) // 8], r1[len(r1) // 5], rm[len(rm) // 6]):
        prev = max(k for k in (r1 if frames[idx].can_id == a1 else rm) if k < idx)
        out[idx] = _with_ts(frames[idx], _ts(frames[prev]) - 2000)
    # a stuck high bit on two consecutive radar-1 PlotA frames
    k = r1[len(r1) // 3]
    for idx in (k, r1[r1.index(k) + 1]):
        out[idx] = _with_ts(frames[idx], _ts(frames[idx]) | 1 << 40)
    # the mission clock goes back 1200 s at 3/4
    jump = 1200 * 1_000_000
    cut = next(i for i in range(3 * n // 4, n) if frames[i].can_id == am)
    for i in range(cut, n):
        if out[i].can_id in (a1, am):
            out[i] = _with_ts(out[i], _ts(out[i]) - jump)
    return out


def in_process(run: Path, frames: list[Frame]) -> tuple[list[tuple[int, tuple[float, ...]]],
                                                        dict[int, int]]:
    """The frames' plots, in the order regd completes them (at the PlotB), with
    the values of plots.csv (those carried on the bus), through one libradreg
    pairing engine (radsim.core over ctypes): the primary estimate of radar 1
    after each push that changed it (samples, value), and the push statuses."""
    from radsim import core
    from radsim import evaluate as ev

    rd = ev.load_run(run)
    radars = {int(r["id"]): core.RadarSetup(tuple(r["site_estimator_m"]), tuple(rd.sigma(int(r["id"]))))
              for r in rd.scenario["radars"]}
    eng = core.PairingEngine(radars, rd.main, "igmsr")
    index = plot_index(run)
    pending_a: dict[int, tuple[Frame, Frame]] = {}  # radar: (as sent, as simulated)
    series: list[tuple[int, tuple[float, ...]]] = []
    statuses: dict[int, int] = {}
    last = 0

    def note() -> None:
        nonlocal last
        e = eng.estimate(1)
        if e is not None and e.count != last:
            last = e.count
            series.append((e.count, tuple(e.value)))

    originals = read_log(run / "plots.log")
    for f, f0 in zip(frames, originals):
        if f.can_id & 0x7F8 == 0x100:      # PlotA: radar in the low bits
            pending_a[f.can_id & 7] = (f, f0)
        elif f.can_id & 0x7F8 == 0x108:    # PlotB
            r = f.can_id & 7
            a, a0 = pending_a.pop(r)
            track = (int.from_bytes(a0.data[0:2], "little") >> 4) & 0xFFF
            p = index[(r, track, _ts(a0))]
            st, _evs = eng.push(r, track, _ts(a), (float(p["range_m"]), float(p["azimuth_rad"]),
                                                   float(p["elevation_rad"])), int(p["quality"]))
            statuses[st] = statuses.get(st, 0) + 1
            note()
    eng.flush()
    note()
    return series, statuses


def test_refused_plots_regd_equals_in_process(paper: Path, decoder: Decoder) -> None:
    """issue 8 item 4: a log with plots the time rules refuse (behind per
    radar, a stuck timestamp bit on a non-main radar, a mission clock reset),
    replayed through regd and pushed in-process through libradreg: the same
    plots refused (TimeBackwards = the engine's RR_E_TIME), the same primary
    estimates after the same samples, exactly; and radar 1 is not locked out
    by the stuck bit (issue 9)."""
    frames = hostile_time_log(paper)
    log = write_log(paper / "time-hostile-in.log", frames)
    res, est, err = replay(paper, make_ini(paper), log, "time-hostile")
    series, statuses = in_process(paper, frames)
    rr_e_time = -8  # RR_E_TIME
    got = outputs(decoder, res)
    last = counters([b for kind, b in got if kind == "heartbeat"][-1])
    refused = sum(v for s, v in statuses.items() if s != 0)
    assert statuses.get(rr_e_time, 0) >= 5 + 2, statuses  # 3 behind, 2 stuck, the reset run
    assert last["TimeBackwards"] == statuses.get(rr_e_time, 0)
    assert last["OutOfRange"] == refused - statuses.get(rr_e_time, 0)
    assert "clock_resets=1" in err
    rows = [r for r in read_jsonl(est) if r["event"] == "update" and r["radar"] == 1
            and r["estimator"] == "igmsr"]
    mine = [(r["samples"], (r["bias_range_m"], r["bias_azimuth_rad"], r["bias_elevation_rad"]))
            for r in rows]
    assert [c for c, _ in mine] == [c for c, _ in series]
    np.testing.assert_allclose([v for _, v in mine], [v for _, v in series], rtol=1e-12,
                               atol=1e-12)
    # not locked out: radar 1 keeps producing samples to the end of the log
    n_r1 = sum(1 for k in plot_index(paper) if k[0] == 1)
    corr = [c for kind, c in got if kind == "corr"]
    assert len(corr) >= n_r1 - 60, (len(corr), n_r1)
    assert rows[-1]["rx_us"] > frames[-1].t_us - 30_000_000


# ---- time: bounded timers (issue 9) --------------------------------------------------------

def test_one_frame_23h_ahead_neither_floods_nor_freezes_the_timers(paper: Path,
                                                                   decoder: Decoder) -> None:
    """An unknown id stamped 23 h ahead, a third into the log: at most one
    burst of each timer fires for it (re-anchored, counted), and the
    heartbeats and Bias publications go on, once a second, for the rest of
    the log (before: 23 h of timers at once, 51 MB, then none at all)."""
    frames = read_log(paper / "plots.log")
    k = len(frames) // 3
    ahead = Frame(frames[k].t_us + 23 * 3600 * 1_000_000, frames[k].ifname, 0x123, bytes(8))
    log = write_log(paper / "ahead-in.log", frames[:k] + [ahead] + frames[k:])
    res, _, err = replay(paper, make_ini(paper), log, "ahead")
    bursts = [b for kind, b in outputs(decoder, res) if kind == "heartbeat"]
    span_s = (frames[-1].t_us - frames[0].t_us) / 1e6
    assert len(bursts) <= span_s + 1 + 3, len(bursts)
    late = [b.t_us for b in bursts if frames[k].t_us < b.t_us <= frames[-1].t_us]
    assert len(late) >= (frames[-1].t_us - frames[k].t_us) / 1e6 - 2, "timers froze"
    assert all(b - a == 1_000_000 for a, b in zip(late, late[1:-1]))
    assert "clock_backs=1" in err and "timer_reanchors=" in err
    assert counters(bursts[-1])["UnknownId"] == 1


def test_timestamp_near_the_int64_limit_neither_hangs_nor_overflows(paper: Path) -> None:
    """A candump line stamped (9223372036853.999999) (issue 9: accepted, then
    the timer arithmetic overflowed and regd spun for good, deaf to
    SIGTERM): a bad line, counted and skipped; the run goes on and ends."""
    frames = read_log(paper / "plots.log")
    lines = [f.line() for f in frames]
    lines.insert(len(lines) // 2, f"(9223372036853.999999) {frames[0].ifname} 123#0000000000000000")
    # the largest time the parser takes (RR_CANDUMP_MAX_T_US): a frame, timers bounded
    lines.insert(len(lines) // 3, f"(999999999999.999999) {frames[0].ifname} 123#0000000000000000")
    log = paper / "int64-in.log"
    log.write_text("\n".join(lines) + "\n")
    p = regd("--config", make_ini(paper), "--replay", log, "--replay-out", paper / "int64.log",
             "--no-state")
    assert "1 lines were not candump frames" in p.stderr
    assert "clock_backs=1" in p.stderr and f"frames_read={len(frames) + 1} " in p.stderr


# ---- counting (issue 9) ----------------------------------------------------------------------

def _last_burst(decoder: Decoder, out: Path) -> Any:
    return [b for kind, b in outputs(decoder, out) if kind == "heartbeat"][-1]


def test_plot_a_waiting_at_stop_is_counted(paper: Path, decoder: Decoder) -> None:
    """A log that ends on a PlotA whose PlotB never came: that part is
    counted (UnmatchedPart 1), not lost (before: in no counter)."""
    frames = read_log(paper / "plots.log")
    end = max(i for i, f in enumerate(frames[:len(frames) // 2]) if f.can_id == 0x101)
    log = write_log(paper / "enda-in.log", frames[:end + 1])
    res, _, err = replay(paper, make_ini(paper), log, "enda")
    assert " unmatched_part=1 " in err  # the status line at stop
    c = counters(_last_burst(decoder, res))
    assert c["UnmatchedPart"] == 1 and c["RxFrames"] == end + 1
    assert "still waiting for their other part" in err


def test_a_log_without_a_frame_exits_65(tmp_path: Path, paper: Path) -> None:
    """Every line invalid: not a success (EX_DATAERR, documented in --help)."""
    log = tmp_path / "garbage.log"
    log.write_text("".join(f"garbage line {i}\n" for i in range(50)))
    p = regd("--config", make_ini(paper), "--replay", log, "--no-state", check=False)
    assert p.returncode == 65, p.stderr
    assert "none of its 50 lines is a candump frame: nothing replayed" in p.stderr
    assert "65  no line of the replay log is a candump frame" in regd("--help").stdout


def test_a_10mb_line_is_one_bad_line(paper: Path, decoder: Decoder) -> None:
    """One 10 MB line between frames: one bad line, one warning, ParseErrors
    1 (before: 10 bad lines, 10 warnings); the frames around it count."""
    frames = read_log(paper / "plots.log")
    half = len(frames) // 2
    log = paper / "long-in.log"
    with log.open("w") as fp:
        fp.write("".join(f.line() + "\n" for f in frames[:half]))
        fp.write("x" * (10 << 20) + "\n")
        fp.write("".join(f.line() + "\n" for f in frames[half:]))
    res, _, err = replay(paper, make_ini(paper), log, "long")
    assert err.count("longer than") == 1, err
    assert "1 lines were not candump frames" in err
    last = _last_burst(decoder, res)
    assert added_counters(last)["ParseErrors"] == 1 and counters(last)["RxFrames"] == len(frames)


def test_parse_errors_reach_the_heartbeat_at_once(paper: Path, decoder: Decoder) -> None:
    """Bad lines early in the log show in the next heartbeat's ParseErrors, not
    only in the end-of-replay summary."""
    frames = read_log(paper / "plots.log")
    lines = [f.line() for f in frames]
    k = next(i for i, f in enumerate(frames) if f.t_us > frames[0].t_us + 5_000_000)
    lines[k:k] = ["(1700000000.5) vcan0 12#", "not a frame", "(x) y z"]
    log = paper / "parse-in.log"
    log.write_text("\n".join(lines) + "\n")
    res, _, err = replay(paper, make_ini(paper), log, "parse")
    bursts = [b for kind, b in outputs(decoder, res) if kind == "heartbeat"]
    after = [b for b in bursts if b.t_us > frames[k].t_us]
    before = [b for b in bursts if b.t_us < frames[k - 1].t_us]
    assert all(added_counters(b)["ParseErrors"] == 0 for b in before)
    assert added_counters(after[0])["ParseErrors"] == 3
    assert added_counters(bursts[-1])["ParseErrors"] == 3 and "parse_errors=3" in err


# ---- capacity (issue 9) ----------------------------------------------------------------------

def test_capacity_is_warned_once_per_episode_and_counted(paper: Path, decoder: Decoder) -> None:
    """120 extra main-radar tracks, every second for 15 s (beyond RR_MAX_TRACKS,
    64): the engine keeps the established tracks and counts what it drops;
    regd warns once for the episode, and the counters reach the heartbeat
    (TracksDropped, CapacityEpisodes) and the status line; registration goes
    on."""
    frames = read_log(paper / "plots.log")
    main = scenario(paper)["main_radar"]
    ifn = frames[0].ifname
    b_main = [i for i, f in enumerate(frames) if f.can_id == 0x108 | main]
    a_main = {i: max(k for k in range(i) if frames[k].can_id == 0x100 | main) for i in b_main}
    start = frames[len(frames) // 3].t_us
    picks, t_next = [], start
    for i in b_main:
        if frames[i].t_us >= t_next and len(picks) < 15:
            picks.append(i)
            t_next = frames[i].t_us + 1_000_000
    extra: dict[int, list[Frame]] = {}
    for i in picks:
        ts = _ts(frames[a_main[i]])
        fs = []
        for k in range(120):
            c = k % 16
            fs += [Frame(frames[i].t_us, ifn, 0x100 | main, _plot_a(3000 + k, ts + 1 + k, c)),
                   Frame(frames[i].t_us, ifn, 0x108 | main, _plot_b(20000.0 + 100 * k, c))]
        extra[i] = fs
    out = []
    for i, f in enumerate(frames):
        out.append(f)
        out += extra.get(i, [])
    res, est, err = replay(paper, make_ini(paper), write_log(paper / "cap-in.log", out), "cap")
    assert "capacity exceeded (episode 1)" in err and " tracks_refused=" in err
    last = _last_burst(decoder, res)
    added = added_counters(last)
    assert counters(last)["TimeBackwards"] == 0 and counters(last)["UnmatchedPart"] == 0
    assert added["TracksDropped"] > 0 and added["CapacityEpisodes"] >= 1
    assert err.count("capacity exceeded (episode") == added["CapacityEpisodes"]
    assert f"capacity_episodes={added['CapacityEpisodes']}" in err
    rows = [r for r in read_jsonl(est) if r["event"] == "update" and r["primary"]]
    assert rows[-1]["rx_us"] > frames[picks[-1]].t_us + 60_000_000, "registration went on"


# ---- signals (issue 9) -----------------------------------------------------------------------

def test_sighup_pending_at_start_is_a_reload_not_a_death(paper: Path, tmp_path: Path) -> None:
    """A SIGHUP sent before regd has its handlers (here: pending and blocked
    from the parent, so the test does not depend on timing) is handled as a
    reload once they are in, never the default action (before: exit 129, or
    never seen)."""
    ini = make_ini(paper)

    def hup_pending() -> None:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGHUP})
        os.kill(os.getpid(), signal.SIGHUP)

    frames = read_log(paper / "plots.log")[:20000]
    log = write_log(tmp_path / "hup-in.log", frames)
    p = subprocess.run([REGD, "--config", str(ini), "--replay", str(log), "--no-state"],
                       capture_output=True, text=True, timeout=120, preexec_fn=hup_pending)
    assert p.returncode == 0, p.stderr
    assert "SIGHUP: " in p.stderr


def test_unchanged_reload_rebuilds_nothing_and_counters_run_on(paper: Path, tmp_path: Path,
                                                              decoder: Decoder) -> None:
    """SIGHUP 30 times on an unchanged file: nothing rebuilt (the estimate
    keeps every sample, as without reloads), and after a real change the
    status line's per-radar counters run on from where they were (before:
    each reload rebuilt the engine and restarted them)."""
    frames = read_log(paper / "plots.log")
    ini = tmp_path / "same.ini"
    ini.write_text(regdconf.regd_ini(paper / "scenario.json", state_file=""))
    d = Daemon(paper, ini, "same")
    n = 30
    step = len(frames) // (n + 1)
    for k in range(n):
        d.send(frames[k * step:(k + 1) * step])
        d.wait_read()
        d.p.send_signal(signal.SIGHUP)
    d.send(frames[n * step:])
    d.wait_read()
    err = d.stderr()
    assert err.count("unchanged (content hash") == n and "reload done" not in err
    before = int(err.rsplit(" r1=plots:", 1)[1].split(",", 1)[0])
    ini.write_text(ini.read_text().replace("[estimator]", "[estimator]\n# a change\n", 1)
                   if "[estimator]" in ini.read_text() else ini.read_text() + "\n# a change\n")
    d.p.send_signal(signal.SIGHUP)
    d.wait_for("reload done")
    d.p.send_signal(signal.SIGUSR1)
    assert d.stop(None) == 0
    err = d.stderr()
    after = int(err.rsplit(" r1=plots:", 1)[1].split(",", 1)[0])
    assert after >= before == sum(1 for k in plot_index(paper) if k[0] == 1)
    clean_rows = [r for r in read_jsonl(replay(paper, ini, None, "same-clean")[1])
                  if r["event"] == "update" and r["primary"]]
    rows = [r for r in read_jsonl(d.est) if r["event"] == "update" and r["primary"]]
    assert rows[-1]["samples"] == clean_rows[-1]["samples"]


def test_plots_without_samples_are_warned(paper: Path, tmp_path: Path) -> None:
    """From half-way, radar 1's plots keep coming but at 100 m, far from every
    main track: none pairs. With [status] no_sample_warn_s = 20 regd warns once
    (issue 9: before, nothing was logged); with 0 it does not."""
    frames = read_log(paper / "plots.log")
    half = len(frames) // 2
    out = [replace(f, data=_plot_b(100.0, f.data[0] & 0xF)) if i >= half and f.can_id == 0x109
           else f for i, f in enumerate(frames)]
    log = write_log(paper / "nosample-in.log", out)
    base = regdconf.regd_ini(paper / "scenario.json", state_file="")
    for value, warned in (("20", 1), ("0", 0)):
        ini = tmp_path / f"ns{value}.ini"
        ini.write_text(base.replace("[status]", f"[status]\nno_sample_warn_s = {value}", 1)
                       if "[status]" in base else base + f"\n[status]\nno_sample_warn_s = {value}\n")
        _, _, err = replay(paper, ini, log, f"ns{value}")
        assert err.count("radar 1: ") and err.count("none gave a sample") == warned, err[-2000:]
        assert f"no_sample_warnings={warned}" in err


def test_two_stuck_bit_frames_do_not_lock_a_radar_out(paper: Path, decoder: Decoder) -> None:
    """Two consecutive PlotA frames of radar 1 (not the main radar) with
    Timestamp bit 40 set (a stuck bit, 12.7 days ahead): those two plots are
    held back (TimeBackwards 2) and every other plot of radar 1 is still
    taken and corrected (issue 9: they became radar 1's clock, corrected plots
    fell from 548 to 101 and the estimate went Stale)."""
    frames = read_log(paper / "plots.log")
    r1 = [i for i, f in enumerate(frames) if f.can_id == 0x101]
    k = r1[len(r1) // 3]
    out = list(frames)
    for idx in (k, r1[r1.index(k) + 1]):
        out[idx] = _with_ts(frames[idx], _ts(frames[idx]) | 1 << 40)
    res, est, err = replay(paper, make_ini(paper), write_log(paper / "stuck-in.log", out), "stuck")
    n_r1 = sum(1 for key in plot_index(paper) if key[0] == 1)
    assert f" corrected={n_r1 - 2} " in err  # the status line at stop
    got = outputs(decoder, res)
    assert counters([b for kind, b in got if kind == "heartbeat"][-1])["TimeBackwards"] == 2
    assert len([c for kind, c in got if kind == "corr"]) == n_r1 - 2
    last = [r for r in read_jsonl(est) if r["event"] == "update" and r["primary"]][-1]
    assert last["status"] == "valid" and last["rx_us"] > frames[-1].t_us - 10_000_000


def test_sigterm_while_timers_catch_up_stops_at_once(paper: Path, tmp_path: Path) -> None:
    """SIGTERM while every frame through the pipe jumps 5 h ahead of the one
    before (each one a timer catch-up: re-anchored, counted) and frames keep
    coming: regd stops at the next line, exits 0 and accounts for every frame
    it read (issue 9, "check signals on every path of the loop": before, a far
    jump made the timer catch-up spin, deaf to SIGTERM). The writer does not
    run dry while regd runs (5.5e7 frames before the parser's time limit), so
    only the signal can end the run, whatever the machine's load."""
    frames = read_log(paper / "plots.log")
    d = Daemon(paper, make_ini(paper), "catchup", "--no-state")
    d.send(frames)
    d.wait_read()
    hop_us = 5 * 3600 * 1_000_000
    t0, ifn = frames[-1].t_us, frames[0].ifname
    # the largest time the parser takes (RR_CANDUMP_MAX_T_US) is never reached
    n_max = (999_999_999_999 * 1_000_000 - t0) // hop_us
    stop = threading.Event()

    def feed() -> None:
        assert d.p.stdin is not None
        k, batch = 0, 2000
        try:
            while not stop.is_set() and k + batch <= n_max:
                d.p.stdin.write("".join(Frame(t0 + (k + j + 1) * hop_us, ifn, 0x123,
                                              bytes(8)).line() + "\n" for j in range(batch)))
                d.p.stdin.flush()
                k += batch
        except (BrokenPipeError, ValueError):
            pass  # regd stopped reading: what the test wants

    feeder = threading.Thread(target=feed, daemon=True)
    feeder.start()
    try:
        # well into the jumps: a hundred re-anchors seen
        deadline = time.monotonic() + 60
        while True:
            d.p.send_signal(signal.SIGUSR1)
            time.sleep(0.05)
            lines = [x for x in d.stderr().splitlines() if " timer_reanchors=" in x]
            if lines and int(lines[-1].split(" timer_reanchors=", 1)[1].split()[0]) >= 100:
                break
            assert time.monotonic() < deadline and d.p.poll() is None, d.stderr()[-3000:]
        d.p.send_signal(signal.SIGTERM)
        rc = d.p.wait(timeout=30)
    finally:
        stop.set()
        if d.p.poll() is None:
            d.p.kill()
            d.p.wait()
        feeder.join(timeout=30)
        with contextlib.suppress(BrokenPipeError):
            d.p.stdin.close()  # type: ignore[union-attr]
        d.err.close()
    err = d.stderr()
    assert rc == 0, err[-3000:]
    assert "signal 15: stopping the replay after line" in err  # the signal, not the end of input
    status = [x for x in err.splitlines() if "status: " in x][-1]
    n = {k: int(v) for k, v in (kv.split("=", 1) for kv in status.split("status: ", 1)[1].split()
                                if "=" in kv and kv.split("=", 1)[1].isdigit())}
    ahead = n["frames_read"] - len(frames)
    assert n["frames_read"] == n["frames_done"] == n["rx"]
    assert ahead >= 100
    assert n["unknown_id"] == ahead
    # every jump re-anchored (heartbeat and Bias timers at least), none caught up period by
    # period: one heartbeat per jump, neither 18000 (flooded) nor none (frozen)
    assert n["timer_reanchors"] >= 2 * ahead
    span_s = (frames[-1].t_us - frames[0].t_us) // 1_000_000
    assert span_s + ahead - 2 <= n["heartbeats"] <= span_s + ahead + 2, (n["heartbeats"], ahead)
