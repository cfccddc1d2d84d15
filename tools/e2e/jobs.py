"""The end-to-end jobs: what runs over vcan for each regd build, as plan steps
for tools/e2e/guest.py. tests/e2e (the suite, short) and tools/e2e/reliability
(docs/reliability.md, longer) build their plans from these; the analysis of
each job's output is theirs.

Every job writes into its own directory: rec*.log (candump -L recordings),
regd*.stderr / .stdout (log, --stats line), est*.jsonl (--estimates-out).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from e2elib import (PLOT_A, PLOT_B, Build, Frame, Plan, read_log, regd_argv, write_ini,
                    write_log)

READY = "regd: info: running"
PROBE_ID = 0x7FF


@dataclass
class Job:
    """A job's name and where its inputs and outputs are."""

    name: str
    kind: str
    build: Build
    dir: Path
    simdir: Path
    speed: float | None
    info: dict[str, Any] = field(default_factory=dict)


def _regd(build: Build, ini: Path, pid: str, *, est: str | None, state: str | None = None,
          extra: Sequence[str] = ()) -> dict[str, Any]:
    return {"op": "regd", "id": pid, "argv": regd_argv(build, ini, estimates=est, state=state,
                                                       extra=extra),
            "env": build.env(), "ready": READY, "timeout": 60}


def clean(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path, *,
          speed: float | None, log: Path | None = None, kind: str = "clean") -> Job:
    """regd on vcan0 (in and out), candump on vcan0, the whole log injected at
    `speed`, then wait until regd has read every frame, RSS, SIGTERM."""
    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    ini = write_ini(simdir, d / "regd.ini")
    steps = [
        {"op": "record", "id": "rec", "iface": "vcan0", "out": "rec.log"},
        _regd(build, ini, "regd", est="est.jsonl"),
        {"op": "rss", "id": "regd", "label": "start"},
        {"op": "inject", "id": "inj", "log": str(log or simdir / "plots.log"), "speed": speed},
        {"op": "wait_rx", "id": "regd", "sent": ["inj"]},
        {"op": "rss", "id": "regd", "label": "end"},
        {"op": "signal", "id": "regd", "sig": "TERM"},
        {"op": "wait_exit", "id": "regd"},
        {"op": "stop", "id": "rec"},
    ]
    plan.add(name, d, steps)
    return Job(name, kind, build, d, simdir, speed)


def bad(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path, *, speed: float,
        seed: int = 5, per_kind: int = 6) -> Job:
    """The clean log with make_bad_log's defects, otherwise as clean()."""
    from e2elib import make_bad_log

    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    b = make_bad_log(read_log(simdir / "plots.log"), seed=seed, per_kind=per_kind)
    write_log(d / "bad.log", b.frames)
    job = clean(plan, build, name, simdir, workdir, speed=speed, log=d / "bad.log", kind="bad")
    job.info["bad"] = b
    return job


def overload(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path,
             parts: int = 2, rmem_max: int | None = None) -> Job:
    """As fast as the injector can send, in `parts` equal pieces with an RSS
    sample after each (after the first piece every structure regd uses has
    been touched once: what follows shows whether memory still grows)."""
    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    ini = write_ini(simdir, d / "regd.ini")
    n = len(read_log(simdir / "plots.log"))
    cuts = [round(i * n / parts) for i in range(parts + 1)]
    steps: list[dict[str, Any]] = [
        {"op": "record", "id": "rec", "iface": "vcan0", "out": "rec.log"}]
    if rmem_max is not None:  # the limit regd's SO_RCVBUF request meets (restored below)
        steps.append({"op": "sysctl", "name": "net.core.rmem_max", "value": rmem_max})
    steps += [_regd(build, ini, "regd", est=None),
              {"op": "rss", "id": "regd", "label": "start"}]
    if rmem_max is not None:
        steps.append({"op": "sysctl", "name": "net.core.rmem_max",
                      "value": plan.sysctl.get("net.core.rmem_max", rmem_max)})
    for i in range(parts):
        steps += [{"op": "inject", "id": f"inj{i}", "log": str(simdir / "plots.log"),
                   "speed": None, "first": cuts[i], "last": cuts[i + 1]},
                  {"op": "wait_rx", "id": "regd", "sent": [f"inj{k}" for k in range(i + 1)],
                   "timeout": 60, "idle_s": 1.5},
                  {"op": "rss", "id": "regd", "label": f"part{i}"}]
    # SO_RXQ_OVFL reports a socket's drop count with the next frame it
    # receives: drops at the very end of a burst show only when another frame
    # comes. One probe frame (id 0x7FF, not in the protocol: UnknownId) once
    # regd has drained its queue delivers the final count.
    probe = d / "probe.log"
    write_log(probe, [Frame(0, "vcan0", PROBE_ID, b"\x00")])
    steps += [{"op": "inject", "id": "probe", "log": str(probe), "speed": None},
              {"op": "wait_rx", "id": "regd",
               "sent": [f"inj{k}" for k in range(parts)] + ["probe"], "idle_s": 0.5},
              {"op": "signal", "id": "regd", "sig": "TERM"},
              {"op": "wait_exit", "id": "regd"},
              {"op": "stop", "id": "rec"}]
    plan.add(name, d, steps)
    return Job(name, "overload", build, d, simdir, None,
               {"parts": parts, "frames": n, "rmem_max": rmem_max})


def _after_plot(frames: Sequence[Frame], i: int) -> int:
    """A cut at frame i, moved past a PlotB whose PlotA is frame i - 1 (a
    cut between them would cost that plot)."""
    if 0 < i < len(frames) and frames[i - 1].can_id - PLOT_A in range(8) and \
            frames[i].can_id == frames[i - 1].can_id - PLOT_A + PLOT_B:
        return i + 1
    return i


def link_fault(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path, *,
               speed: float, down_at_s: float, down_s: float, faults: int = 1) -> Job:
    """regd reads vcan0 and publishes on vcan1 (a separate output bus, as
    PROTOCOL.md section 8 advises); vcan0 goes down `faults` times while the
    log is injected on it. The log is cut into 2 * faults + 1 equal pieces
    (injections inj0, inj1, ...): for each fault, piece 2k flows (in the
    background) and the link goes down down_at_s after it started; piece
    2k + 1 is sent while the link is down (every send fails: ENETDOWN); the
    link stays down for down_s and until regd has logged it and sent one
    more heartbeat (its own counter), then comes up, the next piece flows
    from then on, and the next fault waits until regd has logged the link
    up and sent a heartbeat since. So there are plots before, during and
    after every outage, and heartbeats in each phase, however slowly a
    loaded guest runs `ip link` or regd. Recorders on both buses."""
    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    ini = write_ini(simdir, d / "regd.ini", output="vcan1")
    frames = read_log(simdir / "plots.log")
    n_pieces = 2 * faults + 1
    cuts = [0] + [_after_plot(frames, round(i * len(frames) / n_pieces))
                  for i in range(1, n_pieces)] + [len(frames)]
    log = str(simdir / "plots.log")

    def piece(i: int, background: bool = False) -> dict[str, Any]:
        return {"op": "inject", "id": f"inj{i}", "log": log, "speed": speed, "first": cuts[i],
                "last": cuts[i + 1], "background": background, "label": f"flow{i}"}

    steps: list[dict[str, Any]] = [
        {"op": "record", "id": "rec", "iface": "vcan1", "out": "rec.log"},
        {"op": "record", "id": "rec_in", "iface": "vcan0", "out": "rec_in.log"},
        _regd(build, ini, "regd", est="est.jsonl"),
    ]
    steps.append(piece(0, background=True))
    for k in range(faults):
        steps += [{"op": "sleep", "s": down_at_s, "since": f"flow{2 * k}"},
                  {"op": "link", "iface": "vcan0", "up": False, "label": f"down{k}"},
                  {"op": "wait_log", "id": "regd", "text": "vcan0: link down", "count": k + 1},
                  {"op": "wait", "id": f"inj{2 * k}"},
                  piece(2 * k + 1),
                  {"op": "wait_status", "id": "regd", "key": "heartbeats", "more": 1},
                  {"op": "sleep", "s": down_s, "since": f"down{k}"},
                  {"op": "link", "iface": "vcan0", "up": True, "label": f"up{k}"},
                  # the next piece flows from the moment the link is up
                  piece(2 * k + 2, background=True),
                  {"op": "wait_log", "id": "regd", "text": "vcan0: link up again",
                   "count": k + 1},
                  {"op": "wait_status", "id": "regd", "key": "heartbeats", "more": 1}]
    ids = [f"inj{i}" for i in range(n_pieces)]
    steps += [{"op": "wait", "id": ids[-1]},
              # the kernel drops what was queued for the link as it went down
              {"op": "wait_rx", "id": "regd", "sent": ids, "idle_s": 1.5},
              {"op": "signal", "id": "regd", "sig": "TERM"},
              {"op": "wait_exit", "id": "regd"},
              {"op": "stop", "id": "rec"},
              {"op": "stop", "id": "rec_in", "idle_s": 0.2}]
    plan.add(name, d, steps, ifaces=("vcan0", "vcan1"))
    return Job(name, "link", build, d, simdir, speed,
               {"down_at_s": down_at_s, "down_s": down_s, "faults": faults,
                "injections": ids, "cuts": cuts})


def restart(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path, *,
            speed: float, stop_at_s: float, restarts: int = 1) -> Job:
    """regd stopped with SIGTERM mid-scenario (state saved) and started again
    with the same state file (warm start), `restarts` times. The log is
    injected in restarts + 1 consecutive pieces of stop_at_s * speed seconds
    of mission time each (the last takes the rest): each regd reads its
    piece in full before it is stopped, and the next piece starts flowing as
    soon as the new regd is running, so no plot falls into the gap, and
    what the new regd computes does not depend on how long the machine took
    to stop and start it (with traffic flowing through the restart, a loaded
    machine loses more mission time, and the estimate after the gap moves
    with it)."""
    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    ini = write_ini(simdir, d / "regd.ini", state_file="state.bin")
    state = d / "state.bin"
    for p in (state, d / "state.bin.tmp"):
        if p.exists():
            p.unlink()
    frames = read_log(simdir / "plots.log")
    t0 = frames[0].timestamp_us if frames else 0
    cuts = [0]
    for k in range(1, restarts + 1):
        t_cut = t0 + round(k * stop_at_s * speed * 1e6)
        cuts.append(next((i for i, f in enumerate(frames) if f.timestamp_us >= t_cut),
                         len(frames)))
    cuts.append(len(frames))
    cuts = [_after_plot(frames, i) for i in cuts]
    steps: list[dict[str, Any]] = [
        {"op": "record", "id": "rec", "iface": "vcan0", "out": "rec.log"},
        _regd(build, ini, "regd0", est="est0.jsonl", state=str(state)),
    ]
    for k in range(restarts + 1):
        steps += [{"op": "inject", "id": f"inj{k}", "log": str(simdir / "plots.log"),
                   "speed": speed, "first": cuts[k], "last": cuts[k + 1]},
                  {"op": "wait_rx", "id": f"regd{k}", "sent": [f"inj{k}"]},
                  {"op": "signal", "id": f"regd{k}", "sig": "TERM"},
                  {"op": "wait_exit", "id": f"regd{k}"}]
        if k < restarts:
            steps += [{"op": "copy", "src": "state.bin", "dst": f"state_saved{k}.bin"},
                      _regd(build, ini, f"regd{k + 1}", est=f"est{k + 1}.jsonl",
                            state=str(state))]
    steps.append({"op": "stop", "id": "rec"})
    plan.add(name, d, steps)
    return Job(name, "restart", build, d, simdir, speed,
               {"restarts": restarts, "cuts": cuts})


def bad_state(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path,
              states: dict[str, bytes], *, speed: float, frames: int = 400) -> Job:
    """One regd per damaged state file, all at once on vcan0 (publishing on
    vcan1, so that they do not see each other's output), fed the first
    `frames` frames of the log."""
    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    ini = write_ini(simdir, d / "regd.ini", output="vcan1", state_file="unused.bin")
    steps: list[dict[str, Any]] = []
    for label, data in states.items():
        (d / f"{label}.bin").write_bytes(data)
        steps.append(_regd(build, ini, f"regd_{label}", est=f"est_{label}.jsonl",
                           state=str(d / f"{label}.bin")))
    steps.append({"op": "inject", "id": "inj", "log": str(simdir / "plots.log"), "speed": speed,
                  "last": frames})
    for label in states:
        steps.append({"op": "wait_rx", "id": f"regd_{label}", "sent": ["inj"]})
    for label in states:
        steps += [{"op": "signal", "id": f"regd_{label}", "sig": "TERM"},
                  {"op": "wait_exit", "id": f"regd_{label}"}]
    plan.add(name, d, steps, ifaces=("vcan0", "vcan1"))
    return Job(name, "bad_state", build, d, simdir, speed, {"states": list(states)})


def kill9(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path, *, speed: float,
          cycles: int, min_s: float, max_s: float, save_period_s: float = 0.05) -> Job:
    """regd saving its state every save_period_s while traffic flows, killed
    with SIGKILL at a random moment, `cycles` times (each run restarts from
    the state the previous one left). The moment is min_s..max_s after regd
    has said it is running (so it has read the state file) and has completed
    one save of its own: counted from those events, not from its start, so
    that a slow start on a loaded machine cannot turn a cycle into a kill
    before the state was read or written. The state file after each kill is kept
    for the host to check."""
    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    ini = write_ini(simdir, d / "regd.ini", state_file="state.bin",
                    overrides={"regd": {"save_period_s": save_period_s}})
    state = d / "state.bin"
    for p in (state, d / "state.bin.tmp"):
        if p.exists():
            p.unlink()
    steps: list[dict[str, Any]] = [
        {"op": "inject", "id": "inj", "log": str(simdir / "plots.log"), "speed": speed,
         "background": True},
        {"op": "kill9", "argv": regd_argv(build, ini, estimates=None, state=str(state),
                                          stats=False),
         "state": str(state), "snap_dir": "snaps", "count": cycles, "min_s": min_s,
         "max_s": max_s, "seed": 11, "env": build.env(), "ready": READY, "saved": True},
        {"op": "wait", "id": "inj"},
    ]
    plan.add(name, d, steps)
    return Job(name, "kill9", build, d, simdir, speed,
               {"cycles": cycles, "ini": ini, "save_period_s": save_period_s})
