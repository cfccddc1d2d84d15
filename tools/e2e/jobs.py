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

from e2elib import Build, Frame, Plan, read_log, regd_argv, write_ini, write_log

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
                   "timeout": 60},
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


def link_fault(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path, *,
               speed: float, down_at_s: float, down_s: float, faults: int = 1) -> Job:
    """regd reads vcan0 and publishes on vcan1 (a separate output bus, as
    PROTOCOL.md section 8 advises); while the log is injected on vcan0, vcan0
    goes down for down_s seconds, `faults` times. Recorders on both buses."""
    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    ini = write_ini(simdir, d / "regd.ini", output="vcan1")
    steps: list[dict[str, Any]] = [
        {"op": "record", "id": "rec", "iface": "vcan1", "out": "rec.log"},
        {"op": "record", "id": "rec_in", "iface": "vcan0", "out": "rec_in.log"},
        _regd(build, ini, "regd", est="est.jsonl"),
        {"op": "inject", "id": "inj", "log": str(simdir / "plots.log"), "speed": speed,
         "background": True},
        {"op": "sleep", "s": down_at_s},
    ]
    for k in range(faults):
        steps += [{"op": "link", "iface": "vcan0", "up": False, "label": f"down{k}"},
                  {"op": "sleep", "s": down_s},
                  {"op": "link", "iface": "vcan0", "up": True, "label": f"up{k}"},
                  {"op": "sleep", "s": down_at_s}]
    steps += [{"op": "wait", "id": "inj"},
              {"op": "wait_rx", "id": "regd", "sent": ["inj"]},
              {"op": "signal", "id": "regd", "sig": "TERM"},
              {"op": "wait_exit", "id": "regd"},
              {"op": "stop", "id": "rec"},
              {"op": "stop", "id": "rec_in", "idle_s": 0.2}]
    plan.add(name, d, steps, ifaces=("vcan0", "vcan1"))
    return Job(name, "link", build, d, simdir, speed,
               {"down_at_s": down_at_s, "down_s": down_s, "faults": faults})


def restart(plan: Plan, build: Build, name: str, simdir: Path, workdir: Path, *,
            speed: float, stop_at_s: float, restarts: int = 1) -> Job:
    """Traffic flows the whole time (the radars do not wait for regd); regd is
    stopped with SIGTERM at stop_at_s (state saved), started again at once
    with the same state file (warm start), `restarts` times."""
    d = workdir / name
    d.mkdir(parents=True, exist_ok=True)
    ini = write_ini(simdir, d / "regd.ini", state_file="state.bin")
    state = d / "state.bin"
    for p in (state, d / "state.bin.tmp"):
        if p.exists():
            p.unlink()
    steps: list[dict[str, Any]] = [
        {"op": "record", "id": "rec", "iface": "vcan0", "out": "rec.log"},
        _regd(build, ini, "regd0", est="est0.jsonl", state=str(state)),
        {"op": "inject", "id": "inj", "log": str(simdir / "plots.log"), "speed": speed,
         "background": True},
    ]
    for k in range(restarts):
        steps += [{"op": "sleep", "s": stop_at_s},
                  {"op": "signal", "id": f"regd{k}", "sig": "TERM"},
                  {"op": "wait_exit", "id": f"regd{k}"},
                  {"op": "copy", "src": "state.bin", "dst": f"state_saved{k}.bin"},
                  _regd(build, ini, f"regd{k + 1}", est=f"est{k + 1}.jsonl", state=str(state))]
    steps += [{"op": "wait", "id": "inj"},
              {"op": "sleep", "s": 0.5},
              {"op": "signal", "id": f"regd{restarts}", "sig": "TERM"},
              {"op": "wait_exit", "id": f"regd{restarts}"},
              {"op": "stop", "id": "rec"}]
    plan.add(name, d, steps)
    return Job(name, "restart", build, d, simdir, speed, {"restarts": restarts})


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
    the state the previous one left). The state file after each kill is kept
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
         "max_s": max_s, "seed": 11, "env": build.env()},
        {"op": "wait", "id": "inj"},
    ]
    plan.add(name, d, steps)
    return Job(name, "kill9", build, d, simdir, speed,
               {"cycles": cycles, "ini": ini, "save_period_s": save_period_s})
