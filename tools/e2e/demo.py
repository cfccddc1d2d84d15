"""The demo's run (tools/demo.sh does the setup, then calls this):

1. simulate scenarios/paper.toml (the paper's section 5: two radars, 30
   minutes) into OUT/sim;
2. write regd's INI for it (radsim.regdconf: every estimator, IGMSR primary
   and MSR, LS, RLS, KF, IGMSR-T compared on the identical samples);
3. over vcan (tools/vcan/run-on-vcan: the host's own vcan if it has one, else
   a QEMU VM): start regd live on vcan0, record vcan0 with candump, replay the
   simulated plots with the python-can injector at SPEED times real time,
   stop regd with SIGTERM;
4. score the Bias frames recorded from the bus against the truth
   (`radsim evaluate --from-log`), print the Table 1 comparison and write the
   figures; print the in-process evaluation of the same seed beside it.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import e2elib as E  # tools/e2e, this script's directory
import jobs as J


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="tools/demo.sh", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build", help="build directory with tools/regd/regd "
                   "(default build)")
    p.add_argument("--out", type=Path, default=E.REPO / "out" / "demo",
                   help="output directory (default out/demo)")
    p.add_argument("--scenario", type=Path, default=E.REPO / "scenarios" / "paper.toml")
    p.add_argument("--duration", type=float, default=None,
                   help="scenario time, s (default: the scenario's, 1800 for paper.toml)")
    p.add_argument("--seed", type=int, default=None, help="seed (default: the scenario's)")
    p.add_argument("--speed", type=float, default=60.0,
                   help="replay speed, times real time (default 60: 30 minutes in 30 s)")
    a = p.parse_args(argv)

    build = E.build_from_dir(a.build)
    if not build.regd.exists():
        print(f"demo: {build.regd} not found (build it: cmake --build {build.dir})", file=sys.stderr)
        return 2
    import os

    os.environ.setdefault("RADREG_LIB", str(E.library_for([build])))
    out: Path = a.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    print(f"demo: simulating {a.scenario.name} into {out / 'sim'}", flush=True)
    sim = E.simulate(a.scenario, out / "sim", duration_s=a.duration, seed=a.seed)
    sj = E.scenario_json(sim)
    print(f"demo: {sj['counts']['plots']} plots, {sj['counts']['frames']} frames, "
          f"{sj['duration_s']:g} s of scenario time, seed {sj['seed']}", flush=True)

    plan = E.Plan()
    job = J.clean(plan, build, "demo", sim, out, speed=a.speed)
    mode = subprocess.run([str(E.RUN_ON_VCAN), "--print-mode"], capture_output=True,
                          text=True).stdout.strip() or "?"
    print(f"demo: regd live on vcan0 ({'a QEMU VM' if mode == 'vm' else 'this host'}), "
          f"plots replayed at {a.speed:g} x with the python-can injector, candump recording "
          f"(about {sj['duration_s'] / a.speed + 15:.0f} s)", flush=True)
    run = E.run_plan(plan, out / "vm", timeout_s=1800)
    if run.rc != 0 or not run.results.get("jobs"):
        print(f"demo: the vcan run failed (exit {run.rc}):\n{run.stderr[-3000:]}", file=sys.stderr)
        return 1
    res = run.job("demo")
    if "exception" in res:
        print(f"demo: {res['exception']}", file=sys.stderr)
        return 1
    inj = res["inject"]["inj"]
    rec = E.read_recording(job.dir / "rec.log")
    bursts = E.heartbeats(rec.frames)
    corr, bias, _ = E.regd_output(rec.frames)
    final = bursts[-1].counters if bursts else {}
    stats = E.stats_json(job.dir / "regd.stdout")
    print(f"demo: injected {inj['sent']} of {inj['frames']} frames in {inj['wall_s']:.1f} s; "
          f"regd read {final.get('RxFrames', '?')} (kernel drops {final.get('KernelDrops', '?')}), "
          f"published {len(corr)} corrected plots and {len(bias)} bias estimates; latency "
          f"frame in -> corrected plot out: median {stats['latency_ns']['median'] / 1e3:.0f} us, "
          f"p99 {stats['latency_ns']['p99'] / 1e3:.0f} us", flush=True)

    figures = out / "figures"
    table = out / "table1.md"
    print("\n==== Table 1, from the Bias frames regd published on the bus\n", flush=True)
    r = subprocess.run([str(E.VENV_PY), "-m", "radsim", "evaluate", "--from-log",
                        str(job.dir / "rec.log"), "--truth", str(sim), "--figures", str(figures),
                        "--markdown", str(table)])
    if r.returncode != 0:
        return r.returncode
    ip = E.in_process(a.scenario, int(sj["seed"]), a.duration)
    bus = E.score_recording(job.dir / "rec.log", sim)
    print("\n==== the same seed in-process (radsim evaluate, no CAN), accuracy r / az / el %\n")
    for rid in sorted(ip.scores):
        for kind in E.KINDS:
            a_ip = ip.scores[rid][kind]["accuracy"]
            a_bus = bus[rid][kind]["accuracy"]
            print(f"  radar {rid} {kind:8s} in-process {a_ip[0]:5.1f} / {a_ip[1]:5.1f} / "
                  f"{a_ip[2]:5.1f}    on the bus {a_bus[0]:5.1f} / {a_bus[1]:5.1f} / {a_bus[2]:5.1f}")
    print("\n==== outputs\n")
    for f in sorted(figures.glob("*.png")):
        print(f"  figure  {f}")
    print(f"  table   {table}")
    print(f"  bus     {job.dir / 'rec.log'} (candump -L)")
    print(f"  JSON    {job.dir / 'est.jsonl'} (regd --estimates-out)")
    print(f"  regd    {job.dir / 'regd.stderr'} (log), {job.dir / 'regd.ini'} (configuration)")
    print(f"\ndemo: done in {time.monotonic() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
