"""End-to-end suite: regd over a real vcan, for one or more builds of regd.

One session = one run-on-vcan VM boot: the fixture `suite` prepares every
input on the host (simulations, INI files, the bad-frame log, damaged state
files), runs every job of every build in one guest process
(tools/e2e/guest.py), and the tests then analyse the outputs on the host.

    tools/e2e/run                          # build/
    tools/e2e/run build build-asan         # both, one VM boot
    RADREG_E2E_BUILDS=build .venv/bin/python -m pytest tests/e2e

Environment: RADREG_E2E_BUILDS (colon-separated build dirs, default build),
RADREG_E2E_OUT (work directory, default out/e2e), RADREG_E2E_SPEED (replay
speed, default 100; see Profile), RADREG_LIB (the libradreg.so the evaluator loads,
default: the first uninstrumented build's).
"""

from __future__ import annotations

import os
import random
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[2]
import e2elib as E  # tools/e2e, on sys.path by tests/e2e/pytest.ini
import jobs as J

BUILDS = E.builds_from_env()
os.environ.setdefault("RADREG_LIB", str(E.library_for(BUILDS)))

OUT = Path(os.environ.get("RADREG_E2E_OUT", str(REPO / "out" / "e2e")))


@dataclass(frozen=True)
class Profile:
    """Replay speed and scenario durations for one kind of build.

    The scenario files say 1800 s; the suite cuts paper and async to 600 s
    and many to 400 s (a third and less; each still fills IGMSR's 128-sample
    window within its first quarter and is scored for the rest). Sanitized
    builds (ASan + UBSan, -O0 in build-asan) run several times slower in the
    emulated guest: they get half the durations at half the speed, the same
    wall time. many.toml (3 radars, CAN FD, 2 registered radars x 6
    estimators) replays at half the others' speed for the same reason."""

    speed: float
    many_speed: float
    durations: tuple[tuple[str, float], ...]
    acc_tol: float   # accuracy points, the bad run vs the clean run (test_reliability.py)

    def duration(self, key: str) -> float:
        return dict(self.durations)[key]

    def speed_for(self, key: str) -> float:
        return self.many_speed if key == "many" else self.speed


_SPEED = float(os.environ.get("RADREG_E2E_SPEED", "100"))
PROFILES = {
    False: Profile(_SPEED, _SPEED / 2, (("paper", 600.0), ("async", 600.0), ("many", 400.0)), 1.0),
    True: Profile(_SPEED / 2, _SPEED / 4, (("paper", 300.0), ("async", 300.0), ("many", 200.0)),
                  2.0),
}
SCENARIOS = {"paper": "scenarios/paper.toml", "async": "scenarios/async.toml",
             "many": "scenarios/many.toml"}


@dataclass
class Suite:
    builds: list[E.Build]
    jobs: dict[tuple[str, str], J.Job]
    sims: dict[tuple[str, float], Path]
    run: E.GuestRun | None
    workdir: Path
    prep_s: float = 0.0
    notes: list[str] = field(default_factory=list)

    def job(self, build: str, name: str) -> J.Job:
        return self.jobs[(build, name)]

    def result(self, build: str, name: str) -> dict[str, Any]:
        assert self.run is not None, "the VM did not run"
        return self.run.job(f"{build}-{name}")


def _state_files(build: E.Build, simdir: Path, d: Path) -> dict[str, bytes]:
    """A valid state file written by this build (regd --replay on the host),
    and damaged copies of it."""
    d.mkdir(parents=True, exist_ok=True)
    ini = E.write_ini(simdir, d / "regd.ini", state_file="state.bin")
    state = d / "state.bin"
    if state.exists():
        state.unlink()
    r = subprocess.run([str(build.regd), "-c", str(ini), "-r", str(simdir / "plots.log"),
                        "--state", str(state), "-q"], capture_output=True, text=True,
                       env={**os.environ, **build.env()})
    assert r.returncode == 0 and state.exists(), f"regd --replay did not write a state: {r.stderr}"
    good = state.read_bytes()
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0x5A
    rng = random.Random(3)
    return {
        "valid": good,
        "truncated": good[: len(good) // 2],
        "crc": bytes(flipped),
        "garbage": bytes(rng.randrange(256) for _ in range(4096)),
        "empty": b"",
    }


NOTES: list[tuple[str, str, str]] = []


def note(build: str, what: str, text: str) -> None:
    """A measured figure, printed at the end of the session (and kept in
    OUT/notes.txt)."""
    NOTES.append((build, what, text))


def pytest_terminal_summary(terminalreporter: Any) -> None:
    if not NOTES:
        return
    terminalreporter.section("e2e figures")
    lines = [f"{b}: {w}: {t}" for b, w, t in NOTES]
    for ln in lines:
        terminalreporter.write_line(ln)
    try:
        (OUT / "notes.txt").write_text("\n".join(lines) + "\n")
    except OSError:
        pass


# RADREG_E2E_REUSE=1: analyse the outputs of the previous session again
# without booting the VM (inputs are regenerated: they are deterministic).
REUSE = os.environ.get("RADREG_E2E_REUSE") == "1"


@pytest.fixture(scope="session")
def suite() -> Suite:
    import time

    t0 = time.monotonic()
    for b in BUILDS:
        if not b.regd.exists():
            pytest.fail(f"{b.regd} does not exist: build it (cmake --build {b.dir} --target regd)")
    if OUT.exists() and not REUSE:
        shutil.rmtree(OUT)
    OUT.mkdir(parents=True, exist_ok=True)
    sims: dict[tuple[str, float], Path] = {}

    def sim(key: str, dur: float) -> Path:
        if (key, dur) not in sims:
            sims[(key, dur)] = E.simulate(REPO / SCENARIOS[key], OUT / "sim" / f"{key}-{dur:g}",
                                          duration_s=dur)
        return sims[(key, dur)]

    plan = E.Plan()
    jobs: dict[tuple[str, str], J.Job] = {}
    for b in BUILDS:
        w = OUT / b.name
        prof = PROFILES[b.sanitized]
        paper = sim("paper", prof.duration("paper"))
        speed = prof.speed

        def add(name: str, job: J.Job, key: str = "paper") -> None:
            job.info.update(scenario=SCENARIOS[key], duration=prof.duration(key),
                            acc_tol=prof.acc_tol)
            jobs[(b.name, name)] = job

        for key in SCENARIOS:
            add(key, J.clean(plan, b, f"{b.name}-{key}", sim(key, prof.duration(key)), w,
                             speed=prof.speed_for(key)), key)
        # 6 defects of each kind in 600 s (24 plots destroyed of ~1360), 3 in 300 s
        add("bad", J.bad(plan, b, f"{b.name}-bad", paper, w, speed=speed,
                         per_kind=max(2, round(6 * prof.duration("paper") / 600))))
        add("overload", J.overload(plan, b, f"{b.name}-overload",
                                   sim("many", prof.duration("many")), w), "many")
        # 2 s down: at least one heartbeat (1 s period) falls well inside the outage
        add("link", J.link_fault(plan, b, f"{b.name}-link", paper, w, speed=speed,
                                 down_at_s=1.5, down_s=2.0))
        add("restart", J.restart(plan, b, f"{b.name}-restart", paper, w, speed=speed,
                                 stop_at_s=2.0))
        states = _state_files(b, paper, w / "state-prep")
        add("bad_state", J.bad_state(plan, b, f"{b.name}-bad_state", paper, w, states,
                                     speed=speed))
        # a sanitized regd takes ~0.2 s to start in the guest: longer runs
        lo, hi = (0.5, 1.0) if b.sanitized else (0.15, 0.45)
        add("kill9", J.kill9(plan, b, f"{b.name}-kill9", paper, w, speed=speed,
                             cycles=8, min_s=lo, max_s=hi))
    prep = time.monotonic() - t0
    if REUSE and (OUT / "vm" / "results.json").exists():
        import json

        run = E.GuestRun(0, 0.0, json.loads((OUT / "vm" / "results.json").read_text()), "", "")
    else:
        run = E.run_plan(plan, OUT / "vm", timeout_s=900)
    s = Suite(BUILDS, jobs, sims, run, OUT, prep)
    print(f"\ne2e: inputs prepared in {prep:.1f} s; VM run {run.wall_s:.1f} s "
          f"(exit {run.rc}; guest import {run.results.get('import_s', float('nan')):.1f} s); "
          f"outputs in {OUT}")
    return s


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "build" in metafunc.fixturenames:
        metafunc.parametrize("build", [b.name for b in BUILDS])
