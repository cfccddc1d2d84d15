"""regd over vcan with real processes: the clean scenarios.

For paper.toml, async.toml and many.toml (CAN FD), shortened (conftest.py
SCENARIOS), regd runs live on vcan0, the python-can injector replays the
simulated plot log at RADREG_E2E_SPEED times real time, candump records the
bus, and regd is stopped with SIGTERM once it has read every frame.

What is compared with what:
- regd's JSON estimates (--estimates-out) against the in-process evaluation of
  the same scenario, seed and duration (radsim.evaluate.evaluate_seed), line
  by line: after n samples regd's estimate must be the in-process estimate
  after its n-th sample, to 1e-9 relative. Accelerated replay changes only
  the bus timing, not the plot timestamps, and the pairing engine orders by
  plot timestamps, so the samples are the same and so must the estimates be.
- The Bias frames recorded from the bus, scored by the evaluator (clock
  "corrplot"), against the in-process series sample-and-held at exactly the
  bus's publication points: regd publishes every bias_period_s of its own
  (wall) clock, so the bus carries a sample-and-hold of the estimate whose
  hold points (which sample count, at which plot time) depend on how the
  guest schedules regd against the injector, i.e. on the machine's load
  (the same run scored 94.77 % on the bus against 93.69 % in-process under
  load, within 0.55 points when quiet). Each Bias frame says where it holds:
  its page 1 sample count n and the corrected-plot clock t it was published
  at. The reference is the in-process estimate after n samples, held from t,
  for every frame on the bus; bus and reference then differ only by the
  frame's quantisation (0.01 m, 0.0001 degree), which bounds the accuracy
  difference by 100 * half a step / the scoring threshold per axis
  (e2elib.accuracy_quantisation_points: about 0.005 points), whatever the load.
  How much the sample-and-hold itself cost against the in-process series at
  every sample is printed as a figure, not asserted: it is the scheduling's.
- That the bus is timely, which the hold points alone do not show: every
  Bias frame carries the estimate regd had when it sent it, i.e. its sample
  count lies between the engine's count after the plot of the last corrected
  plot before it in the recording and the count before the next one's plot
  (e2elib.bus_timeliness; by position in the recording, no clock). An
  estimate published late, or a lost sample, fails it.
- The same Bias frames one by one: each is the in-process estimate after the
  sample count its page 1 carries, to the frame's resolution (exact, no
  timing involved).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

import e2elib as E
from conftest import REPO, SCENARIOS, Suite, note

JSON_REL_TOL = 1e-9    # relative, JSON vs in-process (same samples, same code)

_INPROC: dict[str, E.InProcess] = {}
_RECORDINGS: dict[str, E.Recording] = {}


def inproc(suite: Suite, build: str, name: str) -> E.InProcess:
    """The in-process evaluation of the job's scenario, seed and duration
    (radsim evaluate SCENARIO --seed-list SEED --duration D), once per session."""
    job = suite.job(build, name)
    scen, dur = job.info["scenario"], job.info["duration"]
    key = f"{scen}:{dur}"
    if key not in _INPROC:
        seed = int(E.scenario_json(job.simdir)["seed"])
        _INPROC[key] = E.in_process(REPO / scen, seed, dur)
    return _INPROC[key]


def recording(job_dir: Path, name: str = "rec.log") -> E.Recording:
    path = str(job_dir / name)
    if path not in _RECORDINGS:
        _RECORDINGS[path] = E.read_recording(job_dir / name)
    return _RECORDINGS[path]


def guest_ok(suite: Suite, build: str, name: str) -> dict[str, Any]:
    res = suite.result(build, name)
    assert "exception" not in res, res["exception"]
    for inj in res["inject"].values():
        assert "exception" not in inj, inj["exception"]
    return res


scenarios = pytest.mark.parametrize("key", list(SCENARIOS))


@scenarios
def test_regd_ran_clean(suite: Suite, build: str, key: str) -> None:
    """regd started, read every injected frame, stopped on SIGTERM with exit
    status 0; no sanitizer report; the injector sent every frame."""
    res = guest_ok(suite, build, key)
    job = suite.job(build, key)
    inj = res["inject"]["inj"]
    assert inj["failed"] == 0 and inj["sent"] == inj["frames"], inj
    assert res["procs"]["regd"]["rc"] == 0, E.regd_log_lines(job.dir / "regd.stderr")[-20:]
    wait = [s for s in res["steps"] if s["op"] == "wait_rx"][0]
    assert wait["reached"], wait
    lines = E.regd_log_lines(job.dir / "regd.stderr")
    assert not E.sanitizer_findings(lines)
    assert not [ln for ln in lines if ": error:" in ln], lines


@scenarios
def test_json_estimates_equal_in_process(suite: Suite, build: str, key: str) -> None:
    job = suite.job(build, key)
    ip = inproc(suite, build, key)
    kinds = tuple(E.KINDS)  # every build rounds alike: test_igmsrt_same_in_every_build
    series = {r: {k: v for k, v in by.items() if k in kinds} for r, by in ip.series.items()}
    m = E.json_vs_series(job.dir / "est.jsonl", series)
    assert m.compared >= 100 * len(kinds) * len(series) // 2, f"only {m.compared} estimate lines"
    assert m.missing == 0, f"{m.missing} JSON lines with a sample count the in-process run never had"
    assert m.max_rel <= JSON_REL_TOL, m.worst


@scenarios
def test_live_equals_replay(suite: Suite, build: str, key: str) -> None:
    """Live over vcan, regd computes exactly what the same binary computes
    with --replay of the same log (every estimator, every update line: the
    values, sample counts, iterations; not the receive time or the status,
    which run on its clock)."""
    job = suite.job(build, key)
    b = next(x for x in suite.builds if x.name == build)
    rep = E.replay_json(b, job.dir / "regd.ini", job.simdir / "plots.log",
                        job.dir / "replay.jsonl")
    diff = E.json_differences(job.dir / "est.jsonl", rep)
    assert not diff, diff[:5]


def test_igmsrt_same_in_every_build(suite: Suite) -> None:
    """The same samples give the same IGMSR-T estimate whatever the build.
    IGMSR-T takes discrete decisions (the change detector, the slope's use)
    that amplify the last bit of a difference, so this checks that the
    library rounds the same under every build: it is compiled without
    fused multiply-add contraction (src/CMakeLists.txt) for that reason."""
    if len(suite.builds) < 2:
        pytest.skip("needs two differently compiled builds (e.g. tools/e2e/run build build-asan)")
    diffs: list[str] = []
    for key in ("paper", "many"):
        a = suite.job(suite.builds[0].name, key)
        outs = [E.replay_json(b, a.dir / "regd.ini", a.simdir / "plots.log",
                              suite.workdir / f"igmsrt-{b.name}-{key}.jsonl")
                for b in suite.builds]
        for o in outs[1:]:
            diffs += [f"{key}: {d}" for d in E.json_differences(outs[0], o)]
    assert not diffs, diffs[:3]


@scenarios
def test_bus_estimates_equal_in_process(suite: Suite, build: str, key: str) -> None:
    """Every estimate regd published on the bus (Bias page 0, with page 1's
    sample count n) is the in-process estimate after n samples, to the Bias
    frame's resolution (0.01 m, 0.0001 degree)."""
    job = suite.job(build, key)
    ip = inproc(suite, build, key)
    kinds = tuple(E.KINDS)  # every build rounds alike: test_igmsrt_same_in_every_build
    series = {r: {k: v for k, v in by.items() if k in kinds} for r, by in ip.series.items()}
    _corr, bias, _ = E.regd_output(recording(job.dir).frames)
    m = E.bus_vs_series(bias, series)
    assert m.compared >= 50 * len(kinds) * len(series), m
    assert m.missing == 0, f"{m.missing} of {m.published} published estimates have a sample count " \
                           f"the in-process run never had"
    assert not m.worst, m.worst


@scenarios
def test_bus_accuracy_matches_in_process(suite: Suite, build: str, key: str) -> None:
    """The bus's estimates, scored as `radsim evaluate --from-log` scores
    them, equal the in-process series held at the bus's own publication
    points (same sample counts, same plot times) to within the Bias frame's
    quantisation, for every estimator and axis (module docstring)."""
    job = suite.job(build, key)
    ip = inproc(suite, build, key)
    pub = E.published_bias(job.dir / "rec.log", job.simdir)
    held, missing = E.held_in_process(pub, ip.series)
    assert missing == 0, f"{missing} published estimates with a sample count the in-process " \
                         f"run never had"
    bus = E.score_pub(pub, job.simdir)
    ref = E.score_pub(held, job.simdir)
    assert sorted(bus) == sorted(ip.scores) == sorted(ref), "registered radars differ"
    worst_q = worst_hold = 0.0
    for rid in ip.scores:
        assert sorted(bus[rid]) == sorted(E.KINDS), f"radar {rid}: estimators on the bus"
        quant = E.accuracy_quantisation_points(job.simdir, rid)
        for kind in E.KINDS:
            a_bus = bus[rid][kind]["accuracy"]
            a_ref = ref[rid][kind]["accuracy"]
            a_ip = ip.scores[rid][kind]["accuracy"]
            for axis, name in enumerate(("range", "azimuth", "elevation")):
                if math.isnan(a_ip[axis]):
                    # the run is shorter than this estimator's window (IGMSR-T's
                    # 512 samples in the halved sanitizer runs): not scored, either way
                    assert math.isnan(a_bus[axis]) and math.isnan(a_ref[axis]), (rid, kind, name)
                    continue
                assert math.isfinite(a_bus[axis]) and math.isfinite(a_ref[axis]), (
                    rid, kind, name)
                d = abs(a_bus[axis] - a_ref[axis])
                assert d <= quant[axis] + 1e-9, (
                    f"radar {rid} {kind} {name}: bus {a_bus[axis]:.4f} %, in-process held at "
                    f"the bus's publication points {a_ref[axis]:.4f} % (quantisation allows "
                    f"{quant[axis]:.4f}); in-process at every sample {a_ip[axis]:.4f} %")
                worst_q = max(worst_q, d)
                worst_hold = max(worst_hold, abs(a_bus[axis] - a_ip[axis]))
    note(build, f"bus accuracy ({key})", f"bus = in-process held at the bus's points within "
         f"{worst_q:.4f} points; the hold itself (this run's publication points, scheduling-"
         f"dependent) moved accuracy by up to {worst_hold:.2f} points from the every-sample "
         f"series")


@scenarios
def test_bus_estimates_are_current(suite: Suite, build: str, key: str) -> None:
    """Each Bias frame carries the estimate regd had when it sent it: its
    sample count is the pairing engine's count at regd's position in the
    stream, located by the corrected plots around it in the recording
    (e2elib.bus_timeliness). Count-based: the same whatever the load."""
    job = suite.job(build, key)
    counts = E.engine_counts(job.simdir)
    t = E.bus_timeliness(recording(job.dir).frames, counts)
    assert t.unplaced == 0, f"{t.unplaced} corrected plots match no plot of the run"
    assert t.checked >= 50 * len(E.KINDS) * len(counts.final), t
    assert t.wrong == 0, f"{t.wrong} of {t.checked} Bias frames not current: {t.bad}"


@scenarios
def test_corrected_plot_for_every_plot(suite: Suite, build: str, key: str) -> None:
    """One corrected plot per plot of a registered radar (none for the main
    radar), each equal to its plot minus the last published primary estimate
    (or unchanged before the estimate is Valid)."""
    job = suite.job(build, key)
    main = int(E.scenario_json(job.simdir)["main_radar"])
    want = sorted((r, t) for r, _trk, t in E.plots_of_log(E.read_log(job.simdir / "plots.log"))
                  if r != main)
    corr, bias, unjoined = E.regd_output(recording(job.dir).frames)
    got = sorted((c.radar, c.t_us) for c in corr)
    assert unjoined == 0
    assert got == want, f"{len(got)} corrected plots for {len(want)} plots"
    chk = E.check_corrections(E.read_plots_csv(job.simdir), corr, bias)
    assert not chk.bad, chk.bad[:5]
    assert chk.corrected > 0 and chk.corrected + chk.uncorrected == chk.checked


@scenarios
def test_heartbeat_counts_what_was_injected(suite: Suite, build: str, key: str) -> None:
    res = guest_ok(suite, build, key)
    job = suite.job(build, key)
    bursts = E.heartbeats(recording(job.dir).frames)
    assert bursts, "no heartbeat recorded"
    assert all(b.complete for b in bursts), [b.pages for b in bursts if not b.complete]
    seqs = [b.sequence for b in bursts]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs))), "heartbeat Sequence skipped"
    final = bursts[-1]
    assert final.states == {3}, f"last burst state {final.state}, expected stopping"
    assert all(b.states <= {0, 1} for b in bursts[:-1]), [b.state for b in bursts]
    sent = res["inject"]["inj"]["sent"]
    assert final.counters["RxFrames"] == sent
    for name in E.HB_COUNTERS[1:]:
        assert final.counters[name] == 0, f"{name} = {final.counters[name]} on clean input"
    status = E.status_line(E.regd_log_lines(job.dir / "regd.stderr"))
    assert int(status["heartbeats"]) == len(bursts), "heartbeat bursts regd sent vs recorded"


@scenarios
def test_no_frame_dropped(suite: Suite, build: str, key: str) -> None:
    """Kernel counters (regd's SO_RXQ_OVFL as KernelDrops, candump's drop
    monitor, the netif_rx backlog drops of /proc/net/softnet_stat) are zero,
    the recorder saw exactly the injected frames, in order, and exactly the
    frames regd says it sent."""
    res = guest_ok(suite, build, key)
    job = suite.job(build, key)
    rec = recording(job.dir)
    assert not rec.drop_reports, rec.drop_reports
    assert res["after"]["softnet_drops"] - res["before"]["softnet_drops"] == 0
    bursts = E.heartbeats(rec.frames)
    assert bursts[-1].counters["KernelDrops"] == 0
    assert bursts[-1].counters["TxDrops"] == 0
    sent = E.read_log(job.simdir / "plots.log")
    seen = [(f.can_id, f.data, f.is_fd) for f in rec.frames if 0x100 <= f.can_id <= 0x117]
    assert seen == [(f.can_id, f.data, f.is_fd) for f in sent]
    corr, _bias, _ = E.regd_output(rec.frames)
    stats = E.stats_json(job.dir / "regd.stdout")
    assert stats["frames_read"] == stats["frames_processed"] == len(sent)
    assert stats["corrected_plots"] == len(corr)
