"""radsim.evaluate end to end on short runs: the table on every scenario, the
ramp on which IGMSR must beat MSR, identical samples, and the regd-output
paths (candump log of Bias_R<n> frames encoded here with cantools, JSON
lines) scored the same as the in-process path on the same estimates.

Needs the shared library (build/src/libradreg.so or $RADREG_LIB)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cantools
import numpy as np
import pytest

from radsim import evaluate as ev
from radsim.canlog import Frame, write_log
from radsim.cli import main

from conftest import ALL_SCENARIOS, DBC, SCENARIOS

DEG = math.pi / 180
EPOCH_US = 1_700_000_000 * 1_000_000  # every shipped scenario's bus epoch
STATUS_VALID, STATUS_CONVERGING = 1, 0
BUS_ID = {"igmsr": 0, "msr": 1, "ls": 2, "rls": 3, "kf": 4, "igmsr-t": 5, "cvkf": 6, "igmsr-a": 7}


@pytest.fixture(scope="module")
def paper_600(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """paper.toml, 600 s, written to disk by the real CLI."""
    out = tmp_path_factory.mktemp("paper600")
    assert main(["simulate", str(SCENARIOS / "paper.toml"), "--out", str(out), "-q",
                 "--duration", "600", "--seed", "3"]) == 0
    return out


@pytest.fixture(scope="module")
def inproc(paper_600: Path) -> tuple[ev.RunData, dict, dict, dict]:
    run = ev.load_run(paper_600)
    scores, series, samples, _tm = ev.evaluate_run(run, ev.KINDS, {})
    return run, scores, series, samples


@pytest.mark.parametrize("name", ALL_SCENARIOS)
def test_table_on_every_scenario(name: str) -> None:
    spec = ev.EvalSpec(SCENARIOS / f"{name}.toml", duration_s=300.0)
    res = ev.evaluate_seed(spec, seed=0)
    assert set(res.scores) == {int(k) for k in res.counts["samples"]}
    for rid, by_kind in res.scores.items():
        assert list(by_kind) == list(ev.KINDS)
        for kind, s in by_kind.items():
            assert s["samples"] > 50, (name, rid, kind)
            for key in ("accuracy", "accuracy_start"):
                for v in s[key]:
                    if key == "accuracy" and s["samples"] < s["warmup_samples"]:
                        assert math.isnan(v)  # the window was never full
                    else:
                        assert 0.0 <= v <= 100.0, (name, rid, kind, key, s[key])
            for v in s["removed"]:
                assert math.isnan(v) or v <= 100.0
            if s["samples"] >= s["warmup_samples"]:
                assert all(np.isfinite(s["rmse"])) and all(np.isfinite(s["ratio_window"]))
    text = __import__("radsim.report", fromlist=["tables"]).tables(ev.aggregate([res]), name)
    for label in ("IGMSR", "MSR", "LS", "RLS", "KF", "IGMSR-T"):
        assert f"| {label} |" in text


def test_outlier_as_first_sample_does_not_lock_the_estimator_out() -> None:
    """outliers.toml seed 1: the first sample is a gross outlier (1675 m,
    3.96 deg, -2.28 deg against a true 380 m, 1.2 deg, 0.92 deg). Before core
    commit ec1695d, IGMSR stayed on that sample (a local mode) and, after
    min_count_for_gate samples, the pairing gate centred on it refused every
    later pair: 26 pairs in 1800 s. A robust pipeline pairs most plots."""
    spec = ev.EvalSpec(SCENARIOS / "outliers.toml", kinds=("igmsr",), duration_s=600.0)
    res = ev.evaluate_seed(spec, seed=1)
    assert res.counts["samples"]["1"] > 300
    assert res.scores[1]["igmsr"]["accuracy"][0] > 80.0


RAMP = """
[scenario]
name = "ramp"
duration_s = 900.0
seed = 1
main_radar = 2
[[radar]]
id = 1
site_m = [-90.0, -90.0, -46.0]
sigma_range_m = 100.0
sigma_azimuth_deg = 0.3
sigma_elevation_deg = 0.3
scan_period_s = 2.0
[[radar.bias.range]]
law = "constant"
value = 250.0
[[radar.bias.range]]
law = "linear"
rate_per_s = 0.3
[[radar.bias.azimuth]]
law = "constant"
value = 0.7
[[radar.bias.azimuth]]
law = "linear"
rate_per_s = 0.0008
[[radar.bias.elevation]]
law = "constant"
value = -0.7
[[radar.bias.elevation]]
law = "linear"
rate_per_s = -0.0007
[[radar]]
id = 2
site_m = [145.0, 145.0, 55.0]
sigma_range_m = 100.0
sigma_azimuth_deg = 0.3
sigma_elevation_deg = 0.3
scan_period_s = 3.0
scan_phase_deg = 120.0
[[target]]
motion = "line"
start_m = [-20000.0, 12000.0, 1000.0]
heading_deg = 90.0
speed_mps = 40.0
[[target]]
motion = "weave"
start_m = [8000.0, -15000.0, 1000.0]
heading_deg = 0.0
speed_mps = 30.0
weave_amplitude_m = 2000.0
weave_period_s = 420.0
"""


def test_igmsr_beats_msr_on_a_ramp(tmp_path: Path) -> None:
    """A bias drifting steadily (+270 m, +0.72 deg, -0.63 deg in 15 min): MSR
    weighs every past sample equally and lags by half the elapsed time; IGMSR
    forgets. Both see the same samples."""
    p = tmp_path / "ramp.toml"
    p.write_text(RAMP)
    res = ev.evaluate_seed(ev.EvalSpec(p, kinds=("igmsr", "msr")), seed=0)
    ig, ms = res.scores[1]["igmsr"], res.scores[1]["msr"]
    for a in range(3):
        assert ig["accuracy"][a] > ms["accuracy"][a] + 5.0, (ig["accuracy"], ms["accuracy"])
        assert ig["rmse"][a] < ms["rmse"][a]


def test_identical_samples_standalone_igmsr_equals_the_engine(inproc: tuple) -> None:
    run, scores, series, samples = inproc
    for rid, s in samples.items():
        assert s.t_us.size > 300 and np.all(np.diff(s.t_us) >= 0)
        assert s.primary_final is not None
        last = series[rid]["igmsr"].x[-1]
        np.testing.assert_allclose(last, s.primary_final, rtol=1e-12, atol=1e-12)
        for kind in ev.KINDS:  # every estimator got every sample
            assert series[rid][kind].t_us.size == s.t_us.size


def test_warmup_convention(inproc: tuple) -> None:
    """Windowed estimators start scoring at their own window, the others at
    IGMSR's (docs/metrics.md section 2); the windows are the configured ones."""
    run = inproc[0]
    noise = ev.sample_noise(run, 1)
    params = {"igmsr": {"window": 100.0}, "igmsr-t": {"window": 200.0}, "ls": {"window": 50.0},
              "msr": {"window": 300.0}}
    got = {k: ev.warmup_samples(k, params, noise) for k in ev.KINDS}
    assert got == {"igmsr": 100, "igmsr-t": 200, "ls": 50, "msr": 100, "rls": 100, "kf": 100,
                   "cvkf": 100, "igmsr-a": 100}
    assert ev.capacity("msr", params, noise) == 300
    assert ev.capacity("rls", params, noise) is None and ev.capacity("kf", params, noise) is None
    series = {"ls": inproc[2][1]["ls"]}
    sc = ev.score_run(run, {1: series}, inproc[3], params)[1]["ls"]
    assert sc["warmup_samples"] == 50
    t50 = (series["ls"].t_us[49] - run.start_us) * 1e-6
    assert sc["window_full_s"] == pytest.approx(t50)


def _bias_frames(db: cantools.database.can.Database, series: dict, epoch_us: int,
                 warmup: dict[str, int]) -> list[Frame]:
    """Every estimate of every (radar, estimator) as Bias_R<n> page 0 + page 1
    (PROTOCOL.md section 5), at bus time epoch + estimate time."""
    events = []
    for rid, by_kind in series.items():
        for kind, s in by_kind.items():
            for t, x, c in zip(s.t_us, s.x, s.count):
                events.append((int(t), rid, kind, x, int(c)))
    events.sort(key=lambda e: (e[0], e[1], BUS_ID[e[2]]))
    counter: dict[int, int] = {}
    out = []
    for t, rid, kind, x, c in events:
        m = db.get_message_by_name(f"Bias_R{rid}")
        k = counter.get(rid, 0)
        counter[rid] = (k + 1) % 16
        st = STATUS_VALID if c >= warmup[kind] else STATUS_CONVERGING
        p0 = m.encode({"Page": 0, "Counter": k, "Status": st, "BiasRange": float(x[0]),
                       "BiasAzimuth": math.degrees(x[1]), "BiasElevation": math.degrees(x[2])},
                      strict=True)
        p1 = m.encode({"Page": 1, "Counter": k, "Status": st, "Estimator": BUS_ID[kind],
                       "Quality": 0.5, "Samples": c}, strict=True)
        out.append(Frame(epoch_us + t, "vcan0", m.frame_id, bytes(p0)))
        out.append(Frame(epoch_us + t + 100, "vcan0", m.frame_id, bytes(p1)))
    return out


def _assert_scores_close(a: dict, b: dict, tol_pct: float, rel: float) -> None:
    assert set(a) == set(b)
    for key in ("accuracy", "accuracy_start", "removed"):
        np.testing.assert_allclose(a[key], b[key], atol=tol_pct, rtol=0)
    for key in ("rmse", "ratio_window", "ratio_full", "crb_window", "crb_full"):
        np.testing.assert_allclose(a[key], b[key], rtol=rel)
    assert a["samples"] == b["samples"] and a["warmup_samples"] == b["warmup_samples"]
    assert a["window_full_s"] == pytest.approx(b["window_full_s"], abs=1e-9)
    for key in ("conv_start", "conv_start_axes", "conv_steps"):
        np.testing.assert_allclose(a[key], b[key], atol=0.5)


def test_log_path_scores_the_same_as_in_process(inproc: tuple, tmp_path: Path,
                                                 paper_600: Path) -> None:
    run, scores, series, _samples = inproc
    db = cantools.database.load_file(str(DBC))
    noise = ev.sample_noise(run, 1)
    warm = {k: ev.warmup_samples(k, {}, noise) for k in ev.KINDS}
    log = tmp_path / "regd.log"
    write_log(log, _bias_frames(db, series, EPOCH_US, warm))
    dec = ev.decode_bias_log(log, run, clock="auto")
    assert dec.clock == "epoch" and dec.unpaired_pages == 0 and dec.undecodable == 0
    # decoded values are the in-process ones to the DBC's resolution
    for kind in ev.KINDS:
        got = dec.published[(1, kind)].series()
        want = series[1][kind]
        np.testing.assert_array_equal(got.t_us, want.t_us)
        np.testing.assert_array_equal(got.count, want.count)
        np.testing.assert_allclose(got.x[:, 0], want.x[:, 0], atol=0.005 + 1e-9, rtol=0)
        np.testing.assert_allclose(got.x[:, 1:], want.x[:, 1:], atol=0.00005 * DEG + 1e-12,
                                   rtol=0)
    got_scores, _ = ev.score_published(run, dec.published, {})
    # quantisation (0.01 m, 0.0001 deg) moves an accuracy by at most
    # 100 * half a step / |bias| (~0.004 %): a looser bound than that would hide bugs
    for kind in ev.KINDS:
        _assert_scores_close(got_scores[1][kind], scores[1][kind], tol_pct=0.01, rel=1e-3)
    # the CLI prints the same table
    assert main(["evaluate", "--from-log", str(log), "--truth", str(paper_600), "-q",
                 "--json", str(tmp_path / "s.json")]) == 0
    doc = json.loads((tmp_path / "s.json").read_text())
    assert doc["scores"]["1"]["igmsr"]["accuracy"] == pytest.approx(
        got_scores[1]["igmsr"]["accuracy"])
    # only Valid estimates: scoring starts when the window is full, as before
    valid, _ = ev.score_published(run, dec.published, {}, statuses=[STATUS_VALID])
    np.testing.assert_allclose(valid[1]["igmsr"]["accuracy"], got_scores[1]["igmsr"]["accuracy"],
                               atol=1e-9)


def test_json_path_scores_exactly_as_in_process(inproc: tuple, tmp_path: Path) -> None:
    """regd's --estimates-out lines (the keys of `regd --help`, ESTIMATES), with
    a reset and a reload event and an estimator without samples mixed in."""
    run, scores, series, _samples = inproc
    p = tmp_path / "est.jsonl"
    with open(p, "w") as fh:
        fh.write(json.dumps({"event": "update", "rx_us": 5, "t_us": run.start_us, "radar": 1,
                             "estimator": "msr", "primary": False, "status": "converging",
                             "bias_range_m": None, "bias_azimuth_rad": None,
                             "bias_elevation_rad": None, "samples": 0}) + "\n")
        for rid, by_kind in series.items():
            for kind, s in by_kind.items():
                for t, x, c in zip(s.t_us, s.x, s.count):
                    fh.write(json.dumps({"event": "update", "rx_us": int(t) + 7, "t_us": int(t),
                                         "radar": rid, "estimator": kind,
                                         "primary": kind == "igmsr", "status": "valid",
                                         "bias_range_m": x[0], "bias_azimuth_rad": x[1],
                                         "bias_elevation_rad": x[2], "std_range_m": 1.0,
                                         "quality": 0.9, "samples": int(c), "window": 5,
                                         "iterations": 1}) + "\n")
        fh.write(json.dumps({"event": "reload", "t_us": run.start_us, "radar": 1,
                             "estimator": "ls", "bias_range_m": 1e6, "bias_azimuth_rad": 1.0,
                             "bias_elevation_rad": 1.0, "samples": 3}) + "\n")
    pub = ev.decode_json(p)
    assert sorted(pub) == sorted((1, k) for k in ev.KINDS)
    got, _ = ev.score_published(run, pub, {})
    for kind in ev.KINDS:
        a, b = got[1][kind], scores[1][kind]
        for key in ("accuracy", "accuracy_start", "removed", "rmse", "ratio_window"):
            np.testing.assert_array_equal(a[key], b[key])


def test_corrplot_clock_and_page_joining(inproc: tuple, tmp_path: Path) -> None:
    """Bias pages get the newest corrected-plot Timestamp as their time, whatever
    the log's own timestamps (a replay at another speed); a page 1 whose Counter
    differs from its page 0 is not joined."""
    run = inproc[0]
    db = cantools.database.load_file(str(DBC))
    corr = db.get_message_by_name("CorrPlotA_R1")
    bias = db.get_message_by_name("Bias_R1")
    t0 = run.start_us
    frames = []
    wall = 5_000_000_000  # an unrelated clock

    def bias_pair(k: int, k1: int, val: float) -> None:
        frames.append(Frame(wall + len(frames), "vcan0", bias.frame_id, bytes(bias.encode(
            {"Page": 0, "Counter": k, "Status": 1, "BiasRange": val, "BiasAzimuth": 1.0,
             "BiasElevation": 1.0}))))
        frames.append(Frame(wall + len(frames), "vcan0", bias.frame_id, bytes(bias.encode(
            {"Page": 1, "Counter": k1, "Status": 1, "Estimator": 2, "Quality": 1.0,
             "Samples": 200}))))

    bias_pair(0, 0, 100.0)  # before any corrected plot: no clock, dropped
    for i, (ts, val) in enumerate([(60_000_000, 200.0), (120_000_000, 300.0)]):
        frames.append(Frame(wall + len(frames), "vcan0", corr.frame_id, bytes(corr.encode(
            {"Counter": i, "Track": 5, "Timestamp": t0 + ts}))))
        bias_pair(i + 1, i + 1, val)
    bias_pair(5, 6, 999.0)  # mismatched counters
    log = tmp_path / "c.log"
    write_log(log, frames)
    dec = ev.decode_bias_log(log, run)
    assert dec.clock == "corrplot" and dec.no_clock == 1 and dec.unpaired_pages == 1
    s = dec.published[(1, "ls")].series()
    assert list(s.t_us) == [t0 + 60_000_000, t0 + 120_000_000]
    assert list(s.x[:, 0]) == [200.0, 300.0]
    dec = ev.decode_bias_log(log, run, clock="offset", offset_us=wall - t0)
    assert dec.published[(1, "ls")].series().t_us[0] == t0  # the first pair, log time


def test_cli_evaluate_writes_tables_figures_json(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    md, js, fig = tmp_path / "t.md", tmp_path / "t.json", tmp_path / "fig"
    rc = main(["evaluate", str(SCENARIOS / "step.toml"), "--seed-list", "0,1", "--duration",
               "400", "--estimators", "igmsr,ls", "--markdown", str(md), "--json", str(js),
               "--figures", str(fig), "--jobs", "2"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "| IGMSR |" in out and "| LS |" in out and "| MSR |" not in out
    assert "evaluated 2 seed(s) x 2 estimators" in out
    assert md.read_text().startswith("**step, radar 1")
    doc = json.loads(js.read_text())
    assert [r["seed"] for r in doc["per_seed"]] == [0, 1]
    assert sorted(p.name for p in fig.iterdir()) == sorted(
        f"step_r1_{what}.{ext}" for what in ("azimuth", "elevation", "range", "error")
        for ext in ("png", "svg"))


def test_cli_evaluate_usage_errors(tmp_path: Path) -> None:
    assert main(["evaluate", str(SCENARIOS / "paper.toml"), "--param", "igmsr.window"]) == 2
    assert main(["evaluate", str(SCENARIOS / "paper.toml"), "--param", "foo.window=3"]) == 2
    assert main(["evaluate", str(SCENARIOS / "paper.toml"), "--seeds", "1", "--duration",
                 "60", "--param", "igmsr.window=0", "-q"]) == 2  # the library refuses W = 0
    assert main(["evaluate", "--from-json", str(tmp_path / "none.jsonl")]) == 2  # no --truth
    with pytest.raises(SystemExit):
        main(["evaluate", str(SCENARIOS / "paper.toml"), "--estimators", "nope"])


def test_seed_lists() -> None:
    from radsim.cli import seed_list

    assert seed_list("0,3,7..9") == [0, 3, 7, 8, 9]
    assert seed_list("1000..1002") == [1000, 1001, 1002]
    with pytest.raises(Exception):
        seed_list("5..1")


def _regd() -> Path | None:
    import os

    from radsim.core import library_path

    env = os.environ.get("RADREG_REGD")
    if env:
        return Path(env)
    guess = library_path().parents[1] / "tools" / "regd" / "regd"  # next to the library
    return guess if guess.exists() else None


@pytest.mark.skipif(_regd() is None, reason="no regd binary ($RADREG_REGD, or tools/regd/regd "
                                            "in the library's build directory)")
def test_real_regd_output_scores_like_in_process(paper_600: Path, inproc: tuple,
                                                 tmp_path: Path) -> None:
    """regd --replay on the same plots, with every estimator as a comparison
    estimator: every estimate it writes (JSON) or publishes (Bias_R<n>) is the
    in-process estimate after the same number of samples (exactly; to the DBC's
    resolution on the bus), so the samples are identical; and the scores agree
    within a fraction of a point (regd writes once per pairing step and
    publishes once a second, in-process scores every sample: the step
    functions differ by that much)."""
    import subprocess

    from radsim.regdconf import write_regd_ini

    run, scores, _series, _samples = inproc
    ini = write_regd_ini(paper_600 / "scenario.json", tmp_path / "regd.ini",
                         compare=[k for k in ev.KINDS if k != "igmsr"], state_file="")
    regd = _regd()
    assert regd is not None
    subprocess.run([str(regd), "--config", str(ini), "--replay", str(paper_600 / "plots.log"),
                    "--replay-out", str(tmp_path / "out.log"), "--estimates-out",
                    str(tmp_path / "est.jsonl"), "--no-state", "-q"], check=True, timeout=120)
    pub_json = ev.decode_json(tmp_path / "est.jsonl")
    dec = ev.decode_bias_log(tmp_path / "out.log", run)
    assert dec.clock == "corrplot" and dec.unpaired_pages == 0 and dec.undecodable == 0
    res = np.array([0.01, 0.0001 * DEG, 0.0001 * DEG])  # the Bias_R<n> resolution
    for kind in ev.KINDS:
        mine = _series[1][kind]
        assert np.array_equal(mine.count, np.arange(1, mine.count.size + 1))
        for pub, tol in ((pub_json[(1, kind)], None), (dec.published[(1, kind)], res)):
            got = pub.series()
            idx = got.count - 1
            want = mine.x[idx]
            if tol is None:
                np.testing.assert_allclose(got.x, want, rtol=1e-12, atol=1e-12)
                np.testing.assert_array_equal(got.t_us, mine.t_us[idx])
            else:
                assert np.all(np.abs(got.x - want) <= tol / 2 + 1e-12)
    from_json, _ = ev.score_published(run, pub_json, {})
    from_log, _ = ev.score_published(run, dec.published, {})
    for kind in ev.KINDS:
        want_s = scores[1][kind]
        for got_s in (from_json[1][kind], from_log[1][kind]):
            assert got_s["samples"] == want_s["samples"]
            np.testing.assert_allclose(got_s["accuracy"], want_s["accuracy"], atol=0.5)


def test_common_steps_start_with_the_last_full_window(inproc: tuple) -> None:
    """accuracy_common scores every estimator from the same grid time: the
    latest first-full-window of the run (IGMSR-T's W = 512 here); for that
    estimator it is its own accuracy, for one that starts earlier it is the
    accuracy over its later steps, recomputed independently here."""
    run, scores, series, _samples = inproc
    by_kind = scores[1]
    fulls = {k: s["window_full_s"] for k, s in by_kind.items()}
    last = max(fulls, key=lambda k: fulls[k])
    assert fulls[last] > fulls["igmsr"]  # the run has estimators that start apart
    for k, s in by_kind.items():
        assert s["common_from_s"] == fulls[last]
    assert by_kind[last]["accuracy_common"] == pytest.approx(by_kind[last]["accuracy"])
    from radsim import metrics

    est = metrics.hold(series[1]["igmsr"].t_us, series[1]["igmsr"].x, run.t_us)
    truth = run.relbias[1]
    thr = np.maximum(run.sigma(1), run.sigma(run.main))
    m = run.t_us >= run.start_us + int(round(fulls[last] * 1e6))
    for a in range(3):
        sel = m & (np.abs(truth[:, a]) >= thr[a])
        want = np.mean(np.maximum(0.0, 100 * (1 - np.abs(est[sel, a] - truth[sel, a])
                                              / np.abs(truth[sel, a]))))
        assert by_kind["igmsr"]["accuracy_common"][a] == pytest.approx(want)
    assert by_kind["igmsr"]["accuracy_common"] != pytest.approx(by_kind["igmsr"]["accuracy"])
