"""Analyst outputs: the error-against-time curves averaged over seeds (with the
Cramer-Rao band), truthless scoring of a recording by cross-radar residuals,
and the estimates exported as CSV / Parquet.

Needs the shared library (build/src/libradreg.so or $RADREG_LIB)."""

from __future__ import annotations

import csv
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from radsim import evaluate as ev
from radsim.cli import main
from radsim.published import CorrPlot, Output
from radsim.residuals import Geometry, geometry_from_ini, residuals
from radsim.scoring import ErrorCurves, mean_error_curves

from conftest import SCENARIOS, corrected_log


# --------------------------------------------------------------------------
# Error against time, averaged over seeds
# --------------------------------------------------------------------------


def test_mean_error_curves_average_what_each_seed_has() -> None:
    t = np.array([0.0, 1.0])
    nan = math.nan
    a = ErrorCurves(t, {1: {"igmsr": np.array([[1.0, 2.0, nan], [nan, 4.0, 1.0]])}},
                    {1: np.array([[4.0, 1.0, nan], [1.0, 1.0, 1.0]])}, 64)
    b = ErrorCurves(t, {1: {"igmsr": np.array([[3.0, -2.0, nan], [5.0, 0.0, 3.0]])}},
                    {1: np.array([[16.0, 1.0, nan], [9.0, 1.0, 1.0]])}, 64)
    m = mean_error_curves([a, b])
    assert m.seeds == 2 and m.window == 64
    np.testing.assert_allclose(m.mean[1]["igmsr"], [[2.0, 0.0, nan], [5.0, 2.0, 2.0]])
    np.testing.assert_allclose(m.rms[1]["igmsr"],
                               [[math.sqrt(5.0), 2.0, nan], [5.0, math.sqrt(8.0), math.sqrt(5.0)]])
    np.testing.assert_allclose(m.crb_sigma[1], [[math.sqrt(10.0), 1.0, nan],
                                                [math.sqrt(5.0), 1.0, 1.0]])


def test_error_curves_are_estimate_minus_truth_on_the_grid() -> None:
    from radsim.scenario import load_scenario

    res = ev.evaluate_seed(ev.EvalSpec(SCENARIOS / "paper.toml", ("igmsr", "ls"), {}, 200.0,
                                       keep_series=True), seed=2)
    assert res.curves is not None and res.series is not None and res.truth_rel is not None
    start = int(load_scenario(SCENARIOS / "paper.toml").mission_start_us)
    grid_us = start + np.rint(res.curves.t_s * 1e6).astype(np.int64)
    for rid, by_kind in res.series.items():
        truth = res.truth_rel[rid]
        for kind, s in by_kind.items():
            err = res.curves.error[rid][kind]
            assert err.shape == truth.shape
            for i in range(0, grid_us.size, 37):
                j = int(np.searchsorted(s.t_us, grid_us[i], side="right")) - 1
                if j < 0:  # no estimate yet
                    assert np.isnan(err[i]).all()
                else:  # the newest estimate at that time minus the truth then
                    np.testing.assert_allclose(err[i], s.x[j] - truth[i], rtol=0, atol=1e-12)
        var = res.curves.crb_var[rid]
        assert var.shape == truth.shape and np.all(var[np.isfinite(var)] > 0)
    assert res.curves.window > 0


def test_figures_png_and_svg_igmsr_prominent(tmp_path: Path) -> None:
    from radsim.report import PAPER_KIND, _style

    assert PAPER_KIND == "igmsr"
    top = _style("igmsr")
    for k in ev.KINDS[1:]:
        s = _style(k)
        assert s["lw"] < top["lw"] and s["alpha"] < top["alpha"] and s["zorder"] < top["zorder"]
        assert s["color"] != top["color"]
    fig = tmp_path / "fig"
    assert main(["evaluate", str(SCENARIOS / "constant.toml"), "--seeds", "2", "--duration",
                 "200", "--figures", str(fig), "-q"]) == 0
    err = sorted(fig.glob("*_error.*"))
    assert [p.suffix for p in err] == [".png", ".svg"]
    root = ET.parse(err[1]).getroot()  # a well-formed SVG
    assert root.tag.endswith("svg")
    text = err[1].read_text()
    assert "Cram" in text and "mean over" in text  # the band and the averaging are labelled


# --------------------------------------------------------------------------
# Truthless scoring: cross-radar residuals
# --------------------------------------------------------------------------


def _sph(v: np.ndarray) -> tuple[float, float, float]:
    from radsim.geometry import cart_to_sph

    s = cart_to_sph(v)
    return (float(s[0]), float(s[1]), float(s[2]))


def test_residuals_of_a_known_geometry() -> None:
    """Main radar at the origin, radar 1 300 m east; one straight target. Radar
    1's raw plots carry a bias of (+40 m, +0.01 rad, -0.005 rad); its corrected
    plots carry none. Before: the bias; after: zero."""
    s0, s1 = np.zeros(3), np.array([300.0, 0.0, 0.0])
    bias = np.array([40.0, 0.01, -0.005])
    out = Output()
    for k in range(40):
        t = 1_000_000 * k
        p = np.array([20_000.0 + 50.0 * k, 30_000.0, 2_000.0])
        m0 = _sph(p - s0)
        out.plots.append(CorrPlot(0, 7, t, *m0, 0, t, 3 * k))
        out.corr.append(CorrPlot(0, 7, t, *m0, 0, t, 3 * k))
        if k % 2:  # radar 1 between the main radar's plots: interpolated
            t1 = t + 500_000
            p1 = np.array([20_000.0 + 50.0 * (k + 0.5), 30_000.0, 2_000.0])
            m1 = np.array(_sph(p1 - s1))
            out.plots.append(CorrPlot(1, 3, t1, *(m1 + bias), 0, t1, 3 * k + 1))
            out.corr.append(CorrPlot(1, 3, t1, *m1, 0, t1, 3 * k + 2))
    far = CorrPlot(1, 9, 5_000_000, 90_000.0, 0.1, 0.01, 0, 0, 999)  # nothing near it
    out.corr.append(far)
    res = residuals(out, Geometry(0, {0: (0.0, 0.0, 0.0), 1: (300.0, 0.0, 0.0)}), bin_s=10.0)
    r = res[1]
    # unmatched: the far plot, and the last one (39.5 s: after the main track's last plot)
    assert r.unmatched == 2 and r.after.shape == (19, 3)
    np.testing.assert_allclose(r.rms_before, np.abs(bias), rtol=1e-6)
    np.testing.assert_allclose(r.rms_after, 0.0, atol=1e-6)
    assert list(r.bins_n) == [5, 5, 5, 4]  # plots at 1.5, 3.5, ... 37.5 s from the first
    assert r.bins_t_s[0] == pytest.approx(5.0)


def test_geometry_from_regd_ini(tmp_path: Path) -> None:
    from radsim.regdconf import write_regd_ini

    sim = tmp_path / "sim"
    assert main(["simulate", str(SCENARIOS / "many.toml"), "--out", str(sim), "-q",
                 "--duration", "20"]) == 0
    import json

    sj = json.loads((sim / "scenario.json").read_text())
    ini = write_regd_ini(sim / "scenario.json", tmp_path / "regd.ini")
    geo = geometry_from_ini(ini)
    assert geo.main == int(sj["main_radar"])
    assert geo.sites == {int(r["id"]): tuple(float(x) for x in r["site_estimator_m"])
                         for r in sj["radars"]}
    bad = tmp_path / "bad.ini"
    bad.write_text("[regd]\nmain_radar = 3\n[radar.0]\nsite = 1, 2\n")
    with pytest.raises(ev.EvaluationError, match="site"):
        geometry_from_ini(bad)


def test_cli_truthless_residuals_shrink_after_correction(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    from radsim.regdconf import write_regd_ini

    sim = tmp_path / "sim"
    assert main(["simulate", str(SCENARIOS / "paper.toml"), "--out", str(sim), "-q",
                 "--duration", "600", "--seed", "4", "--noise-free"]) == 0
    log = corrected_log(sim)
    ini = write_regd_ini(sim / "scenario.json", tmp_path / "regd.ini")
    # without --config there is nothing to compare the radars with: a usage error
    assert main(["evaluate", "--from-log", str(log)]) == 2
    md, fig, js = tmp_path / "res.md", tmp_path / "fig", tmp_path / "res.json"
    capsys.readouterr()
    assert main(["evaluate", "--from-log", str(log), "--config", str(ini), "--markdown",
                 str(md), "--figures", str(fig), "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "cross-radar residuals" in out and md.read_text().startswith("**bus.log")
    import json

    doc = json.loads(js.read_text())["residuals"]
    assert list(doc) == ["1"]
    r = doc["1"]
    assert r["compared"] > 100
    before, after = r["rms_before"], r["rms_after"]
    # the paper's relative bias (hundreds of metres, about a degree) is removed
    # from the corrected plots; what is left is the estimation error
    for a in range(3):
        assert after[a] < 0.5 * before[a], (a, before, after)
    assert sorted(p.suffix for p in fig.iterdir()) == [".png", ".svg"]


# --------------------------------------------------------------------------
# Export
# --------------------------------------------------------------------------


def test_estimates_exported_as_csv(tmp_path: Path) -> None:
    csv_path = tmp_path / "est.csv"
    assert main(["evaluate", str(SCENARIOS / "paper.toml"), "--seed-list", "3,5", "--duration",
                 "120", "--estimators", "igmsr,kf", "--estimates-out", str(csv_path),
                 "-q"]) == 0
    with open(csv_path, encoding="ascii") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["seed"] for r in rows} == {"3", "5"}
    assert {r["estimator"] for r in rows} == {"igmsr", "kf"}
    res = ev.evaluate_seed(ev.EvalSpec(SCENARIOS / "paper.toml", ("igmsr", "kf"), {}, 120.0,
                                       keep_series=True), seed=5)
    assert res.series is not None
    s = res.series[1]["kf"]
    mine = [r for r in rows if r["seed"] == "5" and r["estimator"] == "kf"]
    assert len(mine) == s.t_us.size
    assert [int(r["t_us"]) for r in mine] == [int(t) for t in s.t_us]
    assert [float(r["bias_azimuth_rad"]) for r in mine] == [float(x) for x in s.x[:, 1]]
    assert [int(r["samples"]) for r in mine] == [int(c) for c in s.count]


def test_estimates_exported_as_parquet(tmp_path: Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    path = tmp_path / "est.parquet"
    assert main(["evaluate", str(SCENARIOS / "paper.toml"), "--seeds", "1", "--duration", "120",
                 "--estimators", "igmsr", "--estimates-out", str(path), "-q"]) == 0
    table = pq.read_table(str(path))
    assert table.column_names[:3] == ["seed", "radar", "estimator"]
    assert table.num_rows > 10


def test_parquet_without_pyarrow_is_a_clear_error(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    import builtins
    import importlib

    real = importlib.import_module

    def no_pyarrow(name: str, *a: object, **k: object) -> object:
        if name.startswith("pyarrow"):
            raise ImportError(name)
        return real(name)

    monkeypatch.setattr(importlib, "import_module", no_pyarrow)
    assert builtins is not None
    rc = main(["evaluate", str(SCENARIOS / "paper.toml"), "--seeds", "1", "--duration", "60",
               "--estimators", "igmsr", "--estimates-out", str(tmp_path / "e.parquet"), "-q"])
    assert rc == 2
    assert "pyarrow" in capsys.readouterr().err


def _regd() -> Path | None:
    import os

    from radsim.core import library_path

    env = os.environ.get("RADREG_REGD")
    guess = Path(env) if env else library_path().parents[1] / "tools" / "regd" / "regd"
    return guess if guess.exists() else None


@pytest.mark.skipif(_regd() is None, reason="no regd binary ($RADREG_REGD, or tools/regd/regd "
                                            "in the library's build directory)")
def test_truthless_on_regds_own_replay_output(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    """regd --replay-out holds regd's output only: the main radar's tracks come
    from the replayed plots (--plots); without them the error says so."""
    import json
    import subprocess

    from radsim.regdconf import write_regd_ini

    sim = tmp_path / "sim"
    assert main(["simulate", str(SCENARIOS / "paper.toml"), "--out", str(sim), "-q",
                 "--duration", "600", "--seed", "6"]) == 0
    ini = write_regd_ini(sim / "scenario.json", tmp_path / "regd.ini", state_file="")
    rec = tmp_path / "out.log"
    subprocess.run([str(_regd()), "--config", str(ini), "--replay", str(sim / "plots.log"),
                    "--replay-out", str(rec), "--no-state", "-q"], check=True, timeout=120)
    capsys.readouterr()
    assert main(["evaluate", "--from-log", str(rec), "--config", str(ini)]) == 2
    assert "--plots" in capsys.readouterr().err
    js = tmp_path / "r.json"
    assert main(["evaluate", "--from-log", str(rec), "--plots", str(sim / "plots.log"),
                 "--config", str(ini), "--json", str(js), "-q"]) == 0
    r = json.loads(js.read_text())["residuals"]["1"]
    assert r["compared"] > 300
    for a in range(3):
        assert r["rms_after"][a] < 0.6 * r["rms_before"][a], r


@pytest.mark.skipif(_regd() is None, reason="no regd binary ($RADREG_REGD, or tools/regd/regd "
                                            "in the library's build directory)")
def test_truthless_prints_and_plots_the_published_platform_model(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """platform.toml through regd with the site offset switched on: --from-log
    prints each parameter's newest Platform_R1 page, writes every page to the
    JSON and plots the estimated ones; the newest site offset is the truth
    (-200, -200, -100 m) within four of its standard errors."""
    import json
    import subprocess

    from radsim.regdconf import write_regd_ini

    sim = tmp_path / "sim"
    assert main(["simulate", str(SCENARIOS / "platform.toml"), "--out", str(sim), "-q",
                 "--duration", "1200", "--seed", "2"]) == 0
    ini = write_regd_ini(sim / "scenario.json", tmp_path / "regd.ini", state_file="",
                         overrides={"pairing": {"platform_site": 1}})
    rec = tmp_path / "out.log"
    subprocess.run([str(_regd()), "--config", str(ini), "--replay", str(sim / "plots.log"),
                    "--replay-out", str(rec), "--no-state", "-q"], check=True, timeout=120)
    js, figs = tmp_path / "r.json", tmp_path / "figs"
    capsys.readouterr()
    assert main(["evaluate", "--from-log", str(rec), "--plots", str(sim / "plots.log"),
                 "--config", str(ini), "--json", str(js), "--figures", str(figs)]) == 0
    text = capsys.readouterr().out
    assert "the extended platform model as published" in text
    rows = json.loads(js.read_text())["platform"]
    assert {r["param"] for r in rows if r["radar"] == 1} >= {"site_x", "site_y", "site_z"}
    newest = {}
    for r in rows:
        if r["radar"] == 1:
            newest[r["param"]] = r
    for name, truth in (("site_x", -200.0), ("site_y", -200.0), ("site_z", -100.0)):
        r = newest[name]
        assert r["status"] == "estimated", r
        assert abs(r["value"] - truth) < 4 * r["std_error"] + 1.0, r
        assert f"| 1 | {name} | estimated |" in text
    assert (figs / f"{rec.stem}_r1_platform.png").exists()
    assert (figs / f"{rec.stem}_r1_platform.svg").exists()
