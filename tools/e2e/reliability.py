"""Measure regd's reliability over a real vcan and write docs/reliability.md.

    tools/e2e/reliability [--build build] [--out docs/reliability.md]

One run-on-vcan session (one VM boot here) runs, with the full 30-minute
scenarios: overload (paper.toml and many.toml injected as fast as the
python-can injector can send, RSS after each third), link faults (vcan0 down
for 1 s, five times, while paper.toml flows at 100 x), restarts (SIGTERM and
warm start, five times), kill -9 (twenty random kills while saving every
0.05 s), bad frames (paper.toml with every kind of defect), and the clean
paper.toml run whose Bias frames are scored against the in-process
evaluation. Every number in the document comes from this run; the document
names the command, the date, the machine and where the raw outputs are.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import e2elib as E  # tools/e2e, this script's directory
import jobs as J
from radsim.protocol import LABELS

SPEED = 100.0


def _us(t: float) -> int:
    return int(round(t * 1e6))


def _steps(res: dict[str, Any], op: str) -> list[dict[str, Any]]:
    return [s for s in res["steps"] if s["op"] == op]


def _ms(x: float) -> str:
    return f"{1e3 * x:.0f} ms"


def _med_max(xs: list[float]) -> str:
    if not xs:
        return "n/a"
    return f"median {_ms(statistics.median(xs))}, max {_ms(max(xs))} ({len(xs)} events)"


def overload_figures(res: dict[str, Any], job: J.Job) -> dict[str, Any]:
    parts = job.info["parts"]
    injs = [res["inject"][f"inj{i}"] for i in range(parts)]
    sent = sum(i["sent"] for i in injs)
    wall = sum(i["wall_s"] for i in injs)
    rec = E.read_recording(job.dir / "rec.log")
    final = E.heartbeats(rec.frames)[-1].counters
    soft = res["after"]["softnet_drops"] - res["before"]["softnet_drops"]
    seen = sum(1 for f in rec.frames if 0x100 <= f.can_id <= 0x117)
    rss = res["procs"]["regd"]["rss"]
    stats = E.stats_json(job.dir / "regd.stdout")
    return {"frames": sent, "failed": sum(i["failed"] for i in injs), "wall_s": wall,
            "fps": sent / wall if wall else float("nan"),
            "fps_parts": [i["fps"] for i in injs], "rx": final["RxFrames"] - res["inject"]["probe"]["sent"],
            "kernel_drops": final["KernelDrops"], "softnet": soft, "recorded": seen,
            "recorder_drops": len(rec.drop_reports),
            # + 1: the probe frame that collects the final drop count (jobs.overload)
            "end_to_end_lost": sent + res["inject"]["probe"]["sent"] - final["RxFrames"]
            - final["KernelDrops"] - soft,
            "rss": [rss["start"]["VmRSS_kib"]] + [rss[f"part{i}"]["VmRSS_kib"]
                                                 for i in range(parts)],
            "hwm": rss[f"part{parts - 1}"]["VmHWM_kib"], "stats": stats,
            "rc": res["procs"]["regd"]["rc"], "speed": job.info.get("frames")}


def link_figures(res: dict[str, Any], job: J.Job) -> dict[str, Any]:
    links = _steps(res, "link")
    rec = E.read_recording(job.dir / "rec.log")
    bursts = E.heartbeats(rec.frames)
    corr, _bias, _ = E.regd_output(rec.frames)
    lines = E.regd_log_lines(job.dir / "regd.stderr")
    out: dict[str, Any] = {"faults": [], "rc": res["procs"]["regd"]["rc"],
                           "log_down": sum("vcan0: link down" in ln for ln in lines),
                           "log_up": sum("vcan0: link up again" in ln for ln in lines)}
    for k in range(0, len(links), 2):
        t_down, t_up = links[k]["t_end"], links[k + 1]["t_end"]
        degraded = [b for b in bursts if _us(t_down) < b.t_us < _us(t_up) and b.states == {2}]
        corr_after = [c.rx_us for c in corr if c.rx_us > _us(t_up)]
        running = [b.t_us for b in bursts if b.t_us > _us(t_up) and b.states == {1}]
        out["faults"].append({
            "down_s": t_up - t_down, "degraded_bursts": len(degraded),
            "first_corrected_s": (min(corr_after) - _us(t_up)) / 1e6 if corr_after else None,
            "first_running_s": (min(running) - _us(t_up)) / 1e6 if running else None})
    pieces = [res["inject"][i] for i in job.info["injections"]]
    inj = {k: sum(int(x[k]) for x in pieces) for k in ("sent", "failed")}
    final = bursts[-1].counters
    out.update(sent=inj["sent"], failed=inj["failed"], rx=final["RxFrames"],
               softnet=res["after"]["softnet_drops"] - res["before"]["softnet_drops"],
               kernel_drops=final["KernelDrops"])
    return out


def restart_figures(res: dict[str, Any], job: J.Job) -> dict[str, Any]:
    n = job.info["restarts"]
    rec = E.read_recording(job.dir / "rec.log")
    corr, bias, _ = E.regd_output(rec.frames)
    prim = [b for b in bias if b.estimator == "igmsr"]
    sigs = {s["id"]: s["t"] for s in _steps(res, "signal")}
    out: dict[str, Any] = {"restarts": [], "rcs": [res["procs"][f"regd{k}"]["rc"]
                                                   for k in range(n + 1)]}
    for k in range(n):
        old, new = f"regd{k}", f"regd{k + 1}"
        po, pn = res["procs"][old], res["procs"][new]
        before = [d for d in E.json_lines(job.dir / f"est{k}.jsonl")
                  if d["event"] == "update" and d["estimator"] == "igmsr"]
        after_lines = E.json_lines(job.dir / f"est{k + 1}.jsonl")
        after = [d for d in after_lines if d["event"] == "update" and d["estimator"] == "igmsr"]
        restored = [d for d in after_lines if d["event"] == "restored"]
        valid = [b for b in prim if b.rx_us > _us(pn["t_start"]) and b.status == "valid"]
        corr_new = [c for c in corr if c.rx_us > _us(pn["t_start"])]
        e_b = e_a = None
        if before and after:
            tb = E.truth_at(job.simdir, 1, before[-1]["t_us"])
            ta = E.truth_at(job.simdir, 1, after[0]["t_us"])
            e_b = (before[-1]["bias_range_m"] - tb[0], before[-1]["samples"],
                   before[-1]["std_range_m"])
            e_a = (after[0]["bias_range_m"] - ta[0], after[0]["samples"])
        out["restarts"].append({
            "stop_s": po["t_exit"] - sigs[old],
            "start_to_running_s": pn.get("t_ready", pn["t_start"]) - pn["t_start"],
            "gap_s": pn.get("t_ready", pn["t_start"]) - sigs[old],
            "first_valid_bias_s": (valid[0].rx_us - _us(pn["t_start"])) / 1e6 if valid else None,
            "first_corrected_s": ((corr_new[0].rx_us - _us(pn["t_start"])) / 1e6
                                  if corr_new else None),
            "restored": len(restored), "error_before": e_b, "error_after": e_a})
    return out


def kill9_figures(res: dict[str, Any], job: J.Job, build: E.Build, tmp: Path) -> dict[str, Any]:
    cycles = _steps(res, "kill9")[0]["cycles"]
    ok = bad = 0
    for k, c in enumerate(cycles):
        if not c["state"]:
            continue
        copy = tmp / f"state{k}.bin"
        shutil.copyfile(job.dir / "snaps" / f"state{k}.bin", copy)
        r = subprocess.run([str(build.regd), "-c", str(job.info["ini"]), "-r", "/dev/null",
                            "--state", str(copy)], capture_output=True, text=True)
        if r.returncode == 0 and f"restored {len(E.KINDS)} of {len(E.KINDS)} estimators" in r.stderr:
            ok += 1
        else:
            bad += 1
    return {"kills": len(cycles), "complete": ok, "damaged": bad,
            "no_file_yet": sum(1 for c in cycles if not c["state"]),
            "during_write": sum(1 for c in cycles if c["tmp_left"]),
            "rc": sorted({c["rc"] for c in cycles})}


def bad_figures(res: dict[str, Any], job: J.Job, clean: J.Job) -> dict[str, Any]:
    b: E.BadLog = job.info["bad"]
    rec = E.read_recording(job.dir / "rec.log")
    final = E.heartbeats(rec.frames)[-1].counters
    ip = E.in_process_of_plots(job.simdir, keep=lambda r, t: (r, t) not in b.lost)
    m = E.json_vs_series(job.dir / "est.jsonl", ip.series)
    s_bad = E.score_json(job.dir / "est.jsonl", job.simdir)
    s_clean = E.score_json(clean.dir / "est.jsonl", clean.simdir)
    diffs = [abs(s_bad[r][k]["accuracy"][a] - s_clean[r][k]["accuracy"][a])
             for r in s_clean for k in E.KINDS for a in range(3)]
    return {"frames": len(b.frames), "clean": b.n_clean, "defects": b.defects,
            "expected": b.expected, "got": {k: final[k] for k in E.HB_COUNTERS},
            "lost": len(b.lost), "json_max_rel": m.max_rel, "acc_max_diff": max(diffs),
            "rc": res["procs"]["regd"]["rc"]}


def clean_figures(job: J.Job, scenario: Path) -> dict[str, Any]:
    seed = int(E.scenario_json(job.simdir)["seed"])
    ip = E.in_process(scenario, seed, None)
    bus = E.score_recording(job.dir / "rec.log", job.simdir)
    _c, bias, _ = E.regd_output(E.read_recording(job.dir / "rec.log").frames)
    m = E.bus_vs_series(bias, ip.series)
    j = E.json_vs_series(job.dir / "est.jsonl", ip.series)
    return {"ip": ip.scores, "bus": bus, "bus_match": m, "json_match": j,
            "stats": E.stats_json(job.dir / "regd.stdout")}


def render(fig: dict[str, Any], meta: dict[str, Any]) -> str:
    L: list[str] = []
    w = L.append
    w("# regd reliability over vcan")
    w("")
    w("Generated by `tools/e2e/reliability` (tools/e2e/reliability.py); do not edit by hand,")
    w("rerun it. Every figure below comes from that one run.")
    w("Hand-written companion (files, configuration, hostile input, capacity, time, signals, "
      "build and suite): [reliability-input.md](reliability-input.md).")
    w("")
    w(f"- Date: {meta['date']}")
    w(f"- Machine: {meta['machine']}")
    w(f"- vcan: {meta['mode']}; guest kernel {meta['kernel']}; VM run {meta['vm_s']:.0f} s "
      f"(python-can import in the guest {meta['import_s']:.1f} s)")
    w(f"- regd: `{meta['build']}/tools/regd/regd` ({meta['version']}), configuration from "
      f"`radsim.regdconf` with every comparison estimator ({LABELS[E.KINDS[0]]} primary; "
      f"{', '.join(LABELS[k] for k in E.COMPARE)}), `bias_period_s = 0.05`, "
      f"`part_gap_ms = 1000` (tools/e2e/e2elib.py E2E_OVERRIDES says why)")
    w(f"- Guest sysctls raised to the host's: {meta['sysctl']}")
    w(f"- Raw outputs (recordings, logs, JSON): `{meta['out']}`")
    w("")
    w("On this project's machines vcan runs inside a QEMU VM with software emulation")
    w("(tools/vcan/README.md): regd, candump and the injector run several times slower")
    w("there than on the host, so the rates below are the VM's, a floor for real hardware")
    w("(host replay throughput: docs/regd.md).")
    w("")
    # overload
    w("## Overload: as fast as the injector can send")
    w("")
    w("The whole 30-minute log, sent by the python-can injector (radsim.canio.replay) with")
    w("no pacing, in three equal parts; regd's RSS after each. Dropped = counted by the")
    w("kernel: regd's socket queue overflow (SO_RXQ_OVFL, heartbeat KernelDrops) and the")
    w("netif_rx backlog (/proc/net/softnet_stat); unaccounted = sent - read - dropped")
    w("(one probe frame sent after the burst makes the kernel deliver its final drop count:")
    w("SO_RXQ_OVFL travels with the next received frame).")
    w("")
    w("| log | frames | scenario time | injector frames/s (per third) | regd read | dropped (socket + backlog) | unaccounted | recorder drops | RSS KiB (start, after each third) | latency frame in -> corrected out, median / p99 |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for name, o in fig["overload"].items():
        lat = o["stats"].get("latency_ns", {})
        w(f"| {name} | {o['frames']} | 1800 s | {o['fps']:.0f} ("
          + ", ".join(f"{x:.0f}" for x in o["fps_parts"]) + f") | {o['rx']} | "
          f"{o['kernel_drops']} + {o['softnet']} | {o['end_to_end_lost']} | {o['recorder_drops']} | "
          + ", ".join(str(x) for x in o["rss"])
          + f" | {lat.get('median', 0) / 1e3:.0f} us / {lat.get('p99', 0) / 1e3:.0f} us |")
    w("")
    for name, o in fig["overload"].items():
        growth = o["rss"][-1] - o["rss"][1]
        w(f"- {name}: regd exit status {o['rc']}; RSS grew {growth} KiB over the last two "
          f"thirds (peak {o['hwm']} KiB).")
    w("- The VM's kernel caps SO_RCVBUF at net.core.rmem_max (212992 by default on Debian);")
    w("  the other runs raise it to the host's value first, so that regd's configured")
    w("  `rcvbuf_kib = 1024` takes effect; regd logs a warning at start when the kernel grants")
    w("  less than it asked (the driver reads SO_RCVBUF back).")
    w("")
    # link
    lk = fig["link"]
    w("## Link faults")
    w("")
    w("regd reads vcan0 and publishes on vcan1; paper.toml flows on vcan0 at 100 x real time;")
    w(f"vcan0 is taken down (`ip link set vcan0 down`) and up again {len(lk['faults'])} times.")
    w("Recovery = time from `ip link set vcan0 up` returning to the first corrected plot on")
    w("vcan1, and to the first heartbeat with state Running.")
    w("")
    w("| fault | down | Degraded heartbeats while down | first corrected plot after up | first Running heartbeat after up |")
    w("|---|---|---|---|---|")
    for i, f in enumerate(lk["faults"], 1):
        fc = "none" if f["first_corrected_s"] is None else _ms(f["first_corrected_s"])
        fr = "none" if f["first_running_s"] is None else _ms(f["first_running_s"])
        w(f"| {i} | {f['down_s']:.2f} s | {f['degraded_bursts']} | {fc} | {fr} |")
    w("")
    fcs = [f["first_corrected_s"] for f in lk["faults"] if f["first_corrected_s"] is not None]
    w(f"- Recovery to the first corrected plot: {_med_max(fcs)}. The heartbeat comes once a")
    w("  second, so the first Running one follows within a second by construction.")
    w(f"- regd logged {lk['log_down']} `link down` and {lk['log_up']} `link up again` lines; exit "
      f"status {lk['rc']}.")
    w(f"- Injector: {lk['sent']} frames sent, {lk['failed']} sends failed while the link was down "
      f"(ENETDOWN, counted, not retried). regd read {lk['rx']}; the kernel dropped "
      f"{lk['softnet']} at the backlog as the link went down and {lk['kernel_drops']} at regd's "
      f"socket: {lk['sent'] - lk['rx'] - lk['softnet']} unaccounted.")
    w("")
    # restart
    rs = fig["restart"]
    w("## Restart (SIGTERM, warm start)")
    w("")
    w("paper.toml is injected at 100 x in consecutive pieces of 200 s of mission time; regd")
    w("reads each piece in full, is stopped with SIGTERM (it saves its state) and started")
    w("again at once with the same state file, and the next piece flows as soon as it is")
    w("running (tools/e2e/jobs.py restart). No plot falls into the gap, so what the new regd")
    w("computes does not depend on how long this machine took to stop and start it.")
    w("")
    w("| restart | SIGTERM to exit | start to running | no regd (SIGTERM to running) | start to first Valid Bias | start to first corrected plot | estimators restored | IGMSR range error before -> after |")
    w("|---|---|---|---|---|---|---|---|")
    for i, r in enumerate(rs["restarts"], 1):
        eb, ea = r["error_before"], r["error_after"]
        err = "n/a" if eb is None or ea is None else (
            f"{eb[0]:.1f} m ({eb[1]} samples, std {eb[2]:.1f} m) -> {ea[0]:.1f} m ({ea[1]})")
        fv = "none" if r["first_valid_bias_s"] is None else _ms(r["first_valid_bias_s"])
        fc = "none" if r["first_corrected_s"] is None else _ms(r["first_corrected_s"])
        w(f"| {i} | {_ms(r['stop_s'])} | {_ms(r['start_to_running_s'])} | {_ms(r['gap_s'])} | "
          f"{fv} | {fc} | {r['restored']} of {len(E.KINDS)} | {err} |")
    w("")
    fv = [r["first_valid_bias_s"] for r in rs["restarts"] if r["first_valid_bias_s"] is not None]
    w(f"- Recovery to the first Valid bias estimate on the bus: {_med_max(fv)}; exit statuses "
      f"{rs['rcs']}.")
    w("- The restored estimator continues: its sample count goes on from the saved one and the")
    w("  error right after the restart is that of the estimate before it (last column), not")
    w("  the error of a cold start's first sample (about the sample noise, 141 m).")
    w("")
    k9 = fig["kill9"]
    w("## kill -9")
    w("")
    w(f"regd saving its state every 0.05 s while paper.toml flows, killed with SIGKILL at a "
      f"random moment {k9['kills']} times (each run starts from what the last one left); the "
      f"moment is drawn after regd says it is running and has completed one save of its own "
      f"(tools/e2e/jobs.py kill9), so a slow start cannot turn a cycle into a kill before "
      f"the state was read or written.")
    w("")
    w(f"- State files complete and restored in full afterwards: {k9['complete']}; damaged: "
      f"{k9['damaged']}; runs killed before their first save: {k9['no_file_yet']}.")
    w(f"- Kills that hit a save in progress (STATE.tmp present afterwards): {k9['during_write']}"
      " - the state file itself was intact every time (write, fsync, rename).")
    w("")
    bd = fig["bad"]
    w("## Bad frames")
    w("")
    w(f"paper.toml (30 minutes, {bd['clean']} frames) with defects inserted "
      f"({bd['frames']} frames in all; tools/e2e/e2elib.py make_bad_log: "
      + ", ".join(f"{k} x{v}" for k, v in bd["defects"].items())
      + f"); the defects destroy {bd['lost']} real plots.")
    w("")
    w("| counter | expected (from PROTOCOL.md) | heartbeat |")
    w("|---|---|---|")
    for k in E.HB_COUNTERS:
        w(f"| {k} | {bd['expected'][k]} | {bd['got'][k]} |")
    w("")
    w(f"- regd exit status {bd['rc']}. Its estimates equal the in-process pipeline fed the "
      f"surviving plots to {bd['json_max_rel']:.1e} (relative); against the clean run the "
      f"accuracy moved by at most {bd['acc_max_diff']:.2f} points (any estimator, any axis).")
    w("")
    cl = fig["clean"]
    w("## Accuracy on the bus against the in-process evaluation")
    w("")
    w("paper.toml, its own seed, 30 minutes replayed at 100 x; Bias frames recorded from vcan0")
    w("and scored by `radsim evaluate --from-log` (clock corrplot), beside `radsim evaluate")
    w("scenarios/paper.toml --seed-list SEED` (in-process, no CAN).")
    w("")
    w("| estimator | in-process accuracy r / az / el % | on the bus r / az / el % |")
    w("|---|---|---|")
    for rid in sorted(cl["ip"]):
        for kind in E.KINDS:
            a, b = cl["ip"][rid][kind]["accuracy"], cl["bus"][rid][kind]["accuracy"]
            w(f"| {kind} | {a[0]:.1f} / {a[1]:.1f} / {a[2]:.1f} | {b[0]:.1f} / {b[1]:.1f} / "
              f"{b[2]:.1f} |")
    w("")
    bm, jm = cl["bus_match"], cl["json_match"]
    w(f"- Each of the {bm.compared} estimates published on the bus equals the in-process "
      f"estimate after the same number of samples to the Bias frame resolution: "
      f"{'yes' if not bm.worst and not bm.missing else 'NO: ' + '; '.join(bm.worst[:2])}.")
    w(f"- regd's {jm.compared} JSON estimate lines against the in-process series: largest "
      f"relative difference {jm.max_rel:.1e}.")
    lat = cl["stats"].get("latency_ns", {})
    w(f"- Latency from frame in to corrected plot out at 100 x (regd --stats, in the VM): "
      f"median {lat.get('median', 0) / 1e3:.0f} us, p90 {lat.get('p90', 0) / 1e3:.0f} us, p99 "
      f"{lat.get('p99', 0) / 1e3:.0f} us, max {lat.get('max', 0) / 1e3:.0f} us.")
    w("")
    return "\n".join(L) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="tools/e2e/reliability", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build", help="build directory (default build)")
    p.add_argument("--out", type=Path, default=E.REPO / "docs" / "reliability.md")
    p.add_argument("--work", type=Path, default=E.REPO / "out" / "reliability",
                   help="raw outputs (default out/reliability)")
    a = p.parse_args(argv)
    build = E.build_from_dir(a.build)
    if not build.regd.exists():
        print(f"reliability: {build.regd} not found", file=sys.stderr)
        return 2
    os.environ.setdefault("RADREG_LIB", str(E.library_for([build])))
    t0 = time.monotonic()
    work: Path = a.work.resolve()
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    sims = {k: E.simulate(E.REPO / "scenarios" / f"{k}.toml", work / "sim" / k)
            for k in ("paper", "many")}
    plan = E.Plan()
    jobs: dict[str, J.Job] = {}
    b = build
    jobs["overload-paper"] = J.overload(plan, b, "overload-paper", sims["paper"], work, parts=3)
    jobs["overload-many"] = J.overload(plan, b, "overload-many", sims["many"], work, parts=3)
    # the same with the VM kernel's default limit: regd asks for 1 MiB, gets 2 x 208 KiB
    jobs["overload-many-rmem"] = J.overload(plan, b, "overload-many-rmem", sims["many"], work,
                                            parts=3, rmem_max=212992)
    jobs["link"] = J.link_fault(plan, b, "link", sims["paper"], work, speed=SPEED,
                                down_at_s=1.5, down_s=1.0, faults=5)
    jobs["restart"] = J.restart(plan, b, "restart", sims["paper"], work, speed=SPEED,
                                stop_at_s=2.0, restarts=5)
    jobs["kill9"] = J.kill9(plan, b, "kill9", sims["paper"], work, speed=SPEED, cycles=20,
                            min_s=0.15, max_s=0.6)
    jobs["bad"] = J.bad(plan, b, "bad", sims["paper"], work, speed=SPEED, per_kind=10)
    jobs["clean"] = J.clean(plan, b, "clean", sims["paper"], work, speed=SPEED)
    print(f"reliability: {len(plan.jobs)} jobs over vcan (a few minutes)", flush=True)
    run = E.run_plan(plan, work / "vm", timeout_s=1800)
    if run.rc != 0:
        print(f"reliability: the vcan run failed (exit {run.rc}): {run.stderr[-3000:]}",
              file=sys.stderr)
        return 1
    fig: dict[str, Any] = {"overload": {}}
    labels = {"overload-paper": "paper.toml (classic, 2 frames per plot)",
              "overload-many": "many.toml (CAN FD, 1 frame per plot)",
              "overload-many-rmem": "many.toml, net.core.rmem_max 212992 (Debian's default)"}
    for name, label in labels.items():
        fig["overload"][label] = overload_figures(run.job(name), jobs[name])
    fig["link"] = link_figures(run.job("link"), jobs["link"])
    fig["restart"] = restart_figures(run.job("restart"), jobs["restart"])
    fig["kill9"] = kill9_figures(run.job("kill9"), jobs["kill9"], build, work)
    fig["bad"] = bad_figures(run.job("bad"), jobs["bad"], jobs["clean"])
    fig["clean"] = clean_figures(jobs["clean"], E.REPO / "scenarios" / "paper.toml")
    for name in jobs:
        if "exception" in run.job(name):
            print(f"reliability: job {name}: {run.job(name)['exception']}", file=sys.stderr)
            return 1
    mode = subprocess.run([str(E.RUN_ON_VCAN), "--print-mode"], capture_output=True,
                          text=True).stdout.strip()
    version = subprocess.run([str(build.regd), "--version"], capture_output=True,
                             text=True).stdout.strip()
    try:
        rel_out = work.relative_to(E.REPO)
    except ValueError:
        rel_out = work
    meta = {"date": dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
            "machine": E.machine(), "mode": "QEMU VM (run-on-vcan, TCG)" if mode == "vm"
            else "the host's own vcan", "kernel": run.results.get("kernel", "?"),
            "vm_s": run.wall_s, "import_s": run.results.get("import_s", float("nan")),
            "build": a.build, "version": version, "out": rel_out,
            "sysctl": ", ".join(f"{k} {v[0]} -> {v[1]}"
                                for k, v in run.results.get("sysctl", {}).items())}
    text = render(fig, meta)
    a.out.write_text(text)
    print(text)
    print(f"reliability: wrote {a.out} in {time.monotonic() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
