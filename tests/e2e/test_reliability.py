"""regd over vcan under bad input, overload, link faults, restarts and kill -9
(the jobs are in tools/e2e/jobs.py; conftest.py runs them all in one VM)."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

import e2elib as E
from conftest import REPO, Suite, note
from test_e2e import guest_ok, recording

# Second half of the overload vs the first (see the test). The pending list
# (RADREG_MAX_PENDING 2048 plots of 346 bytes: 708 KiB) and the engine's event
# buffer are touched page by page as their high water rises, which may still
# happen in the second half (measured: 364 KiB in the sanitized build); more
# than 1 MiB is growth that no table explains.
RSS_GROWTH_KIB = 1024


def _stderr(job_dir: Path, pid: str = "regd") -> list[str]:
    return E.regd_log_lines(job_dir / f"{pid}.stderr")


def _steps(res: dict[str, Any], op: str) -> list[dict[str, Any]]:
    return [s for s in res["steps"] if s["op"] == op]


def _us(t_s: float) -> int:
    return int(round(t_s * 1e6))


# --------------------------------------------------------------------------
# Bad frames
# --------------------------------------------------------------------------


def test_bad_frames_counted_and_harmless(suite: Suite, build: str) -> None:
    """A stream mixed with every kind of bad frame (e2elib.make_bad_log: the
    expected counts come from PROTOCOL.md's rules, not from regd): regd keeps
    running, each heartbeat counter equals what the defects must cause, the
    estimates equal the in-process pipeline fed exactly the plots that survive
    the defects, and the estimate stays within the profile's accuracy
    tolerance (conftest.Profile.acc_tol: 1 point, 2 for the sanitized builds'
    shorter runs) of the clean run's: the defects destroy about 1.5 % of the
    run's plots (24 of 1362 in 600 s), and that, and only that, moves the
    estimate."""
    res = guest_ok(suite, build, "bad")
    job = suite.job(build, "bad")
    bad: E.BadLog = job.info["bad"]
    assert res["procs"]["regd"]["rc"] == 0
    assert res["inject"]["inj"]["sent"] == len(bad.frames)
    bursts = E.heartbeats(recording(job.dir).frames)
    final = bursts[-1]
    assert final.states == {3} and final.complete
    got = {k: final.counters[k] for k in E.HB_COUNTERS}
    assert got == bad.expected, {k: (got[k], bad.expected[k]) for k in got
                                 if got[k] != bad.expected[k]}
    # regd logs each kind of defect once, as a warning, and never an error
    lines = _stderr(job.dir)
    assert not [ln for ln in lines if ": error:" in ln]
    assert not E.sanitizer_findings(lines)
    # the estimators saw exactly the surviving plots
    ip = E.in_process_of_plots(job.simdir, keep=lambda r, t: (r, t) not in bad.lost)
    kinds = tuple(E.KINDS)
    m = E.json_vs_series(job.dir / "est.jsonl",
                         {r: {k: v for k, v in by.items() if k in kinds}
                          for r, by in ip.series.items()})
    assert m.compared > 0 and m.missing == 0 and m.max_rel <= 1e-9, m.worst
    # ... so the estimate stays close to the clean run's
    clean = suite.job(build, "paper")
    s_bad = E.score_json(job.dir / "est.jsonl", job.simdir)
    s_clean = E.score_json(clean.dir / "est.jsonl", clean.simdir)
    worst = 0.0
    # CVKF, the constant-velocity baseline, is left out of this bound: with
    # the lost plots its rate estimate moves more (measured: 2.49 points of
    # elevation in the sanitized half-length run); that it saw exactly the
    # surviving plots is checked above for it as for every kind.
    for rid in s_clean:
        for kind in (k for k in kinds if k != "cvkf"):
            for a in range(3):
                a_bad = s_bad[rid][kind]["accuracy"][a]
                a_clean = s_clean[rid][kind]["accuracy"][a]
                if math.isnan(a_bad) and math.isnan(a_clean):
                    continue  # the run is shorter than the estimator's window: not scored
                d = abs(a_bad - a_clean)
                worst = max(worst, d)
                assert d <= job.info["acc_tol"], (rid, kind, a, s_bad[rid][kind]["accuracy"],
                                      s_clean[rid][kind]["accuracy"])
    # one corrected plot per accepted plot of the registered radar, none for the bad ones
    main = int(E.scenario_json(job.simdir)["main_radar"])
    want = sorted((r, t) for r, _k, t in E.plots_of_log(E.read_log(job.simdir / "plots.log"))
                  if r != main and (r, t) not in bad.lost)
    corr, bias, _ = E.regd_output(recording(job.dir).frames)
    assert sorted((c.radar, c.t_us) for c in corr) == want
    chk = E.check_corrections(E.read_plots_csv(job.simdir), corr, bias)
    assert not chk.bad, chk.bad[:3]
    note(build, "bad frames", f"{len(bad.frames)} frames ({bad.n_clean} clean), {len(bad.defects)} "
         f"kinds of defect, every counter exact, {len(bad.lost)} plots destroyed, accuracy "
         f"within {worst:.2f} points of the clean run")


def _future_log(clean: list[E.Frame], ahead_us: int) -> list[E.Frame]:
    from radsim.codec import PlotCodec

    codec = PlotCodec()
    out: list[E.Frame] = []
    done = False
    for i, f in enumerate(clean):
        out.append(f)
        if not done and i > len(clean) // 3 and f.can_id == 0x109:
            t = int.from_bytes(clean[i - 1].data[2:8], "little") + ahead_us
            for e in codec.encode(1, 5, 77, t, 20000.0, 1.0, 0.05, 200, False):
                out.append(E.Frame(f.timestamp_us, f.channel, e.can_id, e.data))
            done = True
    return out


def test_future_plot_does_not_lock_out_radar(tmp_path: Path) -> None:
    """A single plot whose timestamp is 1000 s ahead of the mission clock (a
    radar clock glitch, or a random payload that happens to pair up) must not
    stop the registration of that radar for the next 1000 s. Host replay (no
    vcan needed): the rule is regd's, not the bus's."""
    from conftest import BUILDS, PROFILES, SCENARIOS

    b = BUILDS[0]
    sim = E.simulate(REPO / SCENARIOS["paper"], tmp_path / "sim",
                     duration_s=PROFILES[b.sanitized].duration("paper"))
    ini = E.write_ini(sim, tmp_path / "regd.ini")
    E.write_log(tmp_path / "future.log", _future_log(E.read_log(sim / "plots.log"), 10**9))
    r = subprocess.run([str(b.regd), "-c", str(ini), "-r", str(tmp_path / "future.log"),
                        "--no-state"], capture_output=True, text=True, env={**os.environ,
                                                                           **b.env()})
    assert r.returncode == 0
    st = E.status_line(r.stderr.splitlines())
    plots = sum(1 for rr, _k, _t in E.plots_of_log(E.read_log(sim / "plots.log")) if rr == 1)
    accepted = int(st["r1"].split(",")[0].split(":")[1])
    assert accepted >= 0.9 * plots, f"radar 1: {accepted} of {plots} plots accepted ({st})"


# --------------------------------------------------------------------------
# Overload
# --------------------------------------------------------------------------


def _candump_drops(rec: E.Recording) -> int:
    total = 0
    for ln in rec.drop_reports:
        m = re.search(r"total drops (\d+)", ln)
        if m:
            total = max(total, int(m.group(1)))
    return total


def test_overload_accounted_and_bounded(suite: Suite, build: str) -> None:
    """The log injected as fast as the python-can injector can send. Every
    frame is either read by regd or counted as dropped by the kernel
    (KernelDrops = SO_RXQ_OVFL, plus the netif_rx backlog drops of
    /proc/net/softnet_stat), regd survives, and its memory does not keep
    growing: RSS grows by at most RSS_GROWTH_KIB over the second half of the
    traffic (regd allocates nothing per frame; the second half can only touch
    more pages of its static tables: the pending list, the event buffer, the
    estimators' windows)."""
    res = guest_ok(suite, build, "overload")
    job = suite.job(build, "overload")
    assert res["procs"]["regd"]["rc"] == 0
    injs = [res["inject"][f"inj{i}"] for i in range(job.info["parts"])]
    sent = sum(i["sent"] for i in injs)
    assert sum(i["failed"] for i in injs) == 0
    wall = sum(i["wall_s"] for i in injs)
    rec = recording(job.dir)
    final = E.heartbeats(rec.frames)[-1]
    softnet = res["after"]["softnet_drops"] - res["before"]["softnet_drops"]
    rx, kdrops = final.counters["RxFrames"], final.counters["KernelDrops"]
    # + 1: the probe frame sent afterwards to collect the final drop count (jobs.overload)
    assert res["inject"]["probe"]["sent"] == 1
    assert rx + kdrops + softnet == sent + 1, (rx, kdrops, softnet, sent)
    assert final.counters["UnknownId"] == 1
    stats = E.stats_json(job.dir / "regd.stdout")
    assert stats["frames_read"] == stats["frames_processed"] == rx
    seen = sum(1 for f in rec.frames if 0x100 <= f.can_id <= 0x117)
    assert seen + _candump_drops(rec) + softnet == sent
    rss = res["procs"]["regd"]["rss"]
    first, last = rss["part0"]["VmRSS_kib"], rss[f"part{job.info['parts'] - 1}"]["VmRSS_kib"]
    assert last - first <= RSS_GROWTH_KIB, rss
    assert not E.sanitizer_findings(_stderr(job.dir))
    note(build, "overload", f"{sent} frames in {wall:.2f} s = {sent / wall:.0f} frames/s sent; "
         f"regd read {rx}, kernel dropped {kdrops} (socket) + {softnet} (backlog); "
         f"RSS {rss['start']['VmRSS_kib']} -> {first} -> {last} KiB")


# --------------------------------------------------------------------------
# Link faults
# --------------------------------------------------------------------------


def test_link_down_up_survived_and_reported(suite: Suite, build: str) -> None:
    """vcan0 (regd's input) goes down for two seconds while plots flow and comes
    back: regd keeps running, says so in its log, sends Degraded heartbeats on
    its output bus (vcan1) during the outage and Running after it, and
    corrects the plots that come after the outage. The heartbeat states are
    checked by their order against the link changes, not by time windows
    (a loaded guest stretches regd's reaction, not the order)."""
    res = guest_ok(suite, build, "link")
    job = suite.job(build, "link")
    assert res["procs"]["regd"]["rc"] == 0
    links = _steps(res, "link")
    assert all(s["rc"] == 0 for s in links), links
    t_down, t_up = links[0]["t_end"], links[1]["t_end"]
    lines = _stderr(job.dir)
    assert any("vcan0: link down" in ln for ln in lines), lines[-10:]
    assert any("vcan0: link up again" in ln for ln in lines), lines[-10:]
    pieces = [res["inject"][i] for i in job.info["injections"]]
    inj = {k: sum(int(x[k]) for x in pieces) for k in ("sent", "failed", "frames")}
    assert inj["frames"] == len(E.read_log(job.simdir / "plots.log"))
    # the pieces sent while the link was down (jobs.link_fault): every send fails
    for k in range(job.info["faults"]):
        down = pieces[2 * k + 1]
        assert down["sent"] == 0 and down["failed"] == down["frames"] > 0, (k, down)
    assert inj["sent"] + inj["failed"] == inj["frames"]
    # Every phase lasted until regd had logged the change and sent a heartbeat
    # after it (jobs.link_fault): count-based, so that none is empty however
    # slowly the guest runs.
    waits = _steps(res, "wait_log") + _steps(res, "wait_status")
    assert waits and all(w["reached"] for w in waits), waits
    bursts = E.heartbeats(recording(job.dir).frames)
    # By order, not by time: the heartbeats (all but the final Stopping one)
    # go Running, then per outage Degraded then Running again; each Degraded
    # run starts after its link went down, and Running resumes only after the
    # link came back up.
    body = bursts[:-1]
    runs: list[tuple[str, list[E.Burst]]] = []
    for b in body:
        st = "degraded" if b.states == {2} else "running" if b.states <= {0, 1} else b.state
        if runs and runs[-1][0] == st:
            runs[-1][1].append(b)
        else:
            runs.append((st, [b]))
    pattern = [st for st, _ in runs]
    assert pattern == ["running"] + ["degraded", "running"] * job.info["faults"], (
        pattern, [(b.t_us, b.state) for b in body])
    for k in range(job.info["faults"]):
        deg, back = runs[1 + 2 * k][1], runs[2 + 2 * k][1]
        assert deg[0].t_us > _us(links[2 * k]["t"]), (k, deg[0].t_us, links[2 * k])
        assert back[0].t_us > _us(links[2 * k + 1]["t"]), (k, back[0].t_us, links[2 * k + 1])
    during = runs[1][1]
    after = runs[2][1]
    # accounting: what the injector sent is what regd read, plus what the
    # kernel dropped as the link went down (frames queued for a device that
    # stopped: netif_rx backlog drops)
    final = bursts[-1]
    softnet = res["after"]["softnet_drops"] - res["before"]["softnet_drops"]
    assert final.counters["RxFrames"] + softnet == inj["sent"], (final.counters, softnet)
    assert final.counters["KernelDrops"] == 0
    # it resumes: every plot of the registered radar that reached regd after
    # the outage has its corrected plot
    corr, _bias, _ = E.regd_output(recording(job.dir).frames)
    main = int(E.scenario_json(job.simdir)["main_radar"])
    on_bus = E.plots_of_log([f for f in recording(job.dir, "rec_in.log").frames
                             if f.timestamp_us > _us(t_up)])
    want = {(r, t) for r, _k, t in on_bus if r != main}
    got = {(c.radar, c.t_us) for c in corr}
    # An outage longer than the track timeout leaves every radar "ahead" of
    # the others' last plots: the engine holds back the first plot to come
    # back (pairing.h, clock glitches) and counts it; the next radar's
    # confirms the time. So at most one plot per outage is missing, counted.
    missing = want - got
    assert want and len(missing) <= job.info["faults"], (
        f"{len(missing)} plots after the outage not corrected")
    assert final.counters["TimeBackwards"] >= len(missing), final.counters
    first = min(c.rx_us for c in corr if c.rx_us > _us(t_up))
    first_running = min(b.t_us for b in bursts if b.t_us > _us(t_up) and b.states == {1})
    note(build, "link fault", f"vcan0 down {t_up - t_down:.2f} s: {len(during)} Degraded "
         f"heartbeats; first corrected plot {(first - _us(t_up)) / 1e3:.0f} ms and first Running "
         f"heartbeat {(first_running - _us(t_up)) / 1e3:.0f} ms after the link came up; "
         f"{inj['failed']} sends failed while down, {softnet} frames dropped by the kernel")


# --------------------------------------------------------------------------
# Restart, damaged state files, kill -9
# --------------------------------------------------------------------------


def test_restart_warm_starts(suite: Suite, build: str) -> None:
    """SIGTERM mid-scenario (once regd has read the first piece of the log:
    jobs.restart), started again at once: the second regd restores every
    estimator from the state file, its first estimate continues the saved
    one (its sample count goes on from the saved count by one, and its error
    against the truth is within 3 standard errors of the error before the
    stop, plus how far the truth moved between the two samples), and the first Bias
    frame it publishes is Valid. A cold start would instead begin from one
    sample: an error of the order of the sample noise (141 m, 0.42 degree)."""
    res = guest_ok(suite, build, "restart")
    job = suite.job(build, "restart")
    assert res["procs"]["regd0"]["rc"] == 0 and res["procs"]["regd1"]["rc"] == 0
    lines = _stderr(job.dir, "regd1")
    assert any(f"restored {len(E.KINDS)} of {len(E.KINDS)} estimators" in ln for ln in lines), [
        ln for ln in lines if "state" in ln]
    before = E.json_lines(job.dir / "est0.jsonl")
    after = E.json_lines(job.dir / "est1.jsonl")
    last = {d["estimator"]: d for d in before if d["event"] == "update"}
    restored = {d["estimator"]: d for d in after if d["event"] == "restored"}
    assert sorted(restored) == sorted(E.KINDS)
    for kind, d in restored.items():
        assert d["samples"] == last[kind]["samples"], kind
        for k in ("bias_range_m", "bias_azimuth_rad", "bias_elevation_rad"):
            assert d[k] == last[kind][k], (kind, k)
    first = next(d for d in after if d["event"] == "update" and d["estimator"] == "igmsr")
    prev = last["igmsr"]
    # regd writes one update line per accepted sample, so the restored count
    # goes on by exactly one, however long no regd ran (how many plots the
    # gap cost depends on the machine's load, not on the code)
    assert first["samples"] == prev["samples"] + 1, (prev["samples"], first["samples"])
    keys = (("bias_range_m", "std_range_m"), ("bias_azimuth_rad", "std_azimuth_rad"),
            ("bias_elevation_rad", "std_elevation_rad"))
    tb = E.truth_at(job.simdir, 1, prev["t_us"])
    ta = E.truth_at(job.simdir, 1, first["t_us"])
    for a, (k, sd) in enumerate(keys):
        e_before = prev[k] - tb[a]
        e_after = first[k] - ta[a]
        # the restored window lags by the mission time no regd ran: allow the
        # truth's own change over that gap on top of 3 standard errors
        drift = abs(ta[a] - tb[a])
        assert abs(e_after - e_before) <= 3 * prev[sd] + drift, (k, e_before, e_after, prev[sd],
                                                                drift)
    # on the bus
    t1 = res["procs"]["regd1"]["t_start"]
    _corr, bias, _ = E.regd_output(recording(job.dir).frames)
    prim = [b for b in bias if b.estimator == "igmsr"]
    new = [b for b in prim if b.rx_us > _us(t1)]
    old = [b for b in prim if b.rx_us < _us(res["procs"]["regd0"]["t_exit"])]
    assert new and new[0].status == "valid", new[:1]
    # the new regd's first publication comes before its first new sample: it
    # is the saved estimate, which the old one published last at its stop
    assert old[-1].samples == new[0].samples == prev["samples"]
    for a in range(3):
        assert abs(new[0].value[a] - old[-1].value[a]) <= 2 * E.BIAS_HALF_STEP[a]
    corr = [c for c in _corr if c.rx_us > _us(t1)]
    t_ready = res["procs"]["regd1"].get("t_ready", t1)
    t_term = [s for s in _steps(res, "signal") if s["id"] == "regd0"][0]["t"]
    note(build, "restart", f"SIGTERM to exit {1e3 * (res['procs']['regd0']['t_exit'] - t_term):.0f} "
         f"ms, new regd running {1e3 * (t_ready - t1):.0f} ms after its start; first Valid Bias "
         f"{(new[0].rx_us - _us(t1)) / 1e3:.0f} ms and first corrected plot "
         f"{(corr[0].rx_us - _us(t1)) / 1e3:.0f} ms after the start; IGMSR error before/after "
         f"(range): {prev['bias_range_m'] - tb[0]:.1f} / {first['bias_range_m'] - ta[0]:.1f} m "
         f"({first['samples'] - prev['samples']} samples apart)")


STATE_MESSAGES = {
    "truncated": "truncated",
    "crc": "CRC mismatch",
    "garbage": "bad magic",
    "empty": "truncated",
}


def test_damaged_state_file_cold_start(suite: Suite, build: str) -> None:
    """Truncated, corrupted (one byte flipped: CRC), foreign (random bytes)
    and empty state files: each is rejected with a message saying why, regd
    starts cold and runs; the intact file (control) warm-starts."""
    res = guest_ok(suite, build, "bad_state")
    job = suite.job(build, "bad_state")
    for label in job.info["states"]:
        pid = f"regd_{label}"
        assert res["procs"][pid]["rc"] == 0, label
        lines = _stderr(job.dir, pid)
        assert not E.sanitizer_findings(lines)
        est = E.json_lines(job.dir / f"est_{label}.jsonl")
        updates = [d for d in est if d["event"] == "update" and d["estimator"] == "igmsr"]
        assert updates, label
        if label == "valid":
            assert any(f"restored {len(E.KINDS)} of {len(E.KINDS)}" in ln for ln in lines), lines
            assert any(d["event"] == "restored" for d in est)
            continue
        msg = [ln for ln in lines if "state file" in ln and "cold start" in ln]
        assert msg and STATE_MESSAGES[label] in msg[0], (label, msg or lines)
        assert ": warning:" in msg[0], msg[0]
        assert not any(d["event"] == "restored" for d in est), label
        assert updates[0]["samples"] == 1, (label, updates[0])


def test_kill9_never_leaves_a_half_written_state(suite: Suite, build: str,
                                                 tmp_path: Path) -> None:
    """regd saving every 0.05 s, killed with SIGKILL at random moments (after
    it is running and has saved once: jobs.kill9): after every kill the state
    file is a complete one that regd restores in full (checked by loading a
    copy of each on the host), and each new run warm-starts from what the
    killed one left."""
    res = guest_ok(suite, build, "kill9")
    job = suite.job(build, "kill9")
    cycles = _steps(res, "kill9")[0]["cycles"]
    assert len(cycles) == job.info["cycles"]
    b = next(x for x in suite.builds if x.name == build)
    snaps = job.dir / "snaps"
    checked = during_write = warm = 0
    for k, c in enumerate(cycles):
        assert c["rc"] == -9, c
        # each kill came min_s..max_s after regd said it was running (it had
        # read the state file) and had replaced the state file once
        # (jobs.kill9): event-based, so every cycle has a state file to check
        assert c["ready"] and c["saved"], (k, c)
        during_write += int(c["tmp_left"])
        assert c["state"], f"cycle {k}: no state file after the kill"
        copy = tmp_path / f"state{k}.bin"
        shutil.copyfile(snaps / f"state{k}.bin", copy)
        r = subprocess.run([str(b.regd), "-c", str(job.info["ini"]), "-r", "/dev/null",
                            "--state", str(copy)], capture_output=True, text=True,
                           env={**os.environ, **b.env()})
        assert r.returncode == 0, r.stderr
        assert f"restored {len(E.KINDS)} of {len(E.KINDS)} estimators" in r.stderr, (k, r.stderr)
        checked += 1
        if k + 1 < len(cycles):
            # the next run loaded what this kill left
            nxt = [ln for ln in E.regd_log_lines(snaps / f"run{k + 1}.stderr")
                   if "state file" in ln]
            assert nxt and f"restored {len(E.KINDS)} of {len(E.KINDS)}" in nxt[0], (k + 1, nxt)
            warm += 1
    assert checked == len(cycles) and warm == len(cycles) - 1, (checked, warm)
    note(build, "kill -9", f"{len(cycles)} kills, {checked} state files checked complete, "
         f"{warm} runs warm-started from a killed run's file, {during_write} kills while a save "
         f"was being written (STATE.tmp present)")


# --------------------------------------------------------------------------
# Sanitizers
# --------------------------------------------------------------------------


def test_no_sanitizer_reports(suite: Suite, build: str) -> None:
    """No regd of this build reported an ASan/UBSan finding in any job, and
    an ASan build really is instrumented (so that this test can fail)."""
    b = next(x for x in suite.builds if x.name == build)
    if b.sanitized:
        syms = subprocess.run(["nm", "-D", "--undefined-only", str(b.regd)], capture_output=True,
                              text=True).stdout
        assert "__asan_init" in syms or "__asan_report" in syms, "regd is not ASan-instrumented"
    found = []
    n = 0
    for p in (suite.workdir / build).rglob("*.stderr"):
        n += 1
        found += [f"{p.name}: {ln}" for ln in E.sanitizer_findings(E.regd_log_lines(p))]
    assert n > 10
    assert not found, found[:10]
    for name in ("paper", "async", "many", "bad", "overload", "link", "restart"):
        for pid, info in suite.result(build, name)["procs"].items():
            if pid.startswith("regd"):
                assert info.get("rc") == 0, (name, pid, info.get("rc"))


def test_summary_is_complete(suite: Suite) -> None:
    """The guest ran every job (a missing job shows here, not as a KeyError)."""
    assert suite.run is not None
    assert suite.run.rc == 0, suite.run.stderr[-3000:]
    names = {j["name"] for j in suite.run.results.get("jobs", [])}
    want = {f"{b}-{n}" for (b, n) in suite.jobs}
    assert want <= names, sorted(want - names)
    assert math.isfinite(suite.run.wall_s)
