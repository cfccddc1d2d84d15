"""Every scenario file loads and simulates; the shipped scenarios meet the brief."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import ALL_SCENARIOS, SCENARIOS, load_toml, simulate
from radsim.scenario import ScenarioError, load_scenario, parse_scenario

REQUIRED = {"paper", "platform", "constant", "step", "outliers", "async", "many"}


def test_the_required_scenarios_exist() -> None:
    assert REQUIRED <= set(ALL_SCENARIOS)


@pytest.mark.parametrize("name", ALL_SCENARIOS)
def test_scenario_simulates_a_short_stretch(name: str, tmp_path: Path) -> None:
    t = time.perf_counter()
    run = simulate(name, tmp_path, "--duration", "60")
    elapsed = time.perf_counter() - t
    assert elapsed < 20.0  # generous: a smoke bound, not a speed test
    sj = run.scenario
    assert sj["duration_s"] == 60.0
    assert sj["counts"]["plots"] == run.plots.size > 0
    assert sj["counts"]["frames"] == len(run.log_lines)
    # every radar produced plots in one minute, and only the scenario's radars
    ids = {r["id"] for r in sj["radars"]}
    assert set(np.unique(run.plots["radar"])) == ids
    assert sj["main_radar"] in ids
    # plot times lie inside the simulated minute on the mission clock (each
    # radar's stamps on its own clock: moved by its clock_offset_s, issue 13)
    for r in sj["radars"]:
        t = run.plots["time_us"][run.plots["radar"] == r["id"]]
        off = int(round(r["clock_offset_s"] * 1e6))
        assert t.min() >= sj["mission_start_us"] + off
        assert t.max() < sj["mission_start_us"] + 60_000_000 + off


def _relbias(name: str, tmp_path: Path) -> tuple[dict, np.ndarray]:
    run = simulate(name, tmp_path, "--noise-free")
    return run.scenario, run.truth


def test_paper_biases_are_as_the_brief_says(tmp_path: Path) -> None:
    sj, truth = _relbias("paper", tmp_path)
    assert sj["main_radar"] == 2 and {r["id"] for r in sj["radars"]} == {1, 2}
    assert sj["duration_s"] >= 1800.0
    r = truth["relbias_r1_range_m"]
    az = np.degrees(truth["relbias_r1_azimuth_rad"])
    el = np.degrees(truth["relbias_r1_elevation_rad"])
    # 2 to 5 times the noise (100 m, 0.3 deg) during the whole run
    assert 200.0 <= r.min() and r.max() <= 500.0
    assert 0.6 <= az.min() and az.max() <= 1.5
    assert 0.6 <= el.min() and el.max() <= 1.5
    # each changes by at least 30 % of its size
    for v in (r, az, el):
        assert v.max() - v.min() >= 0.3 * np.abs(v).max()
    # no bias period shorter than 10 minutes (from the TOML itself)
    for radar in load_toml("paper")["radar"]:
        for terms in radar["bias"].values():
            for t in terms:
                if t["law"] == "sinusoid":
                    assert t["period_s"] >= 600.0


def test_paper_geometry_is_the_papers(tmp_path: Path) -> None:
    sc = load_scenario(SCENARIOS / "paper.toml")
    r1, r2 = sc.radar(1), sc.radar(2)
    assert r1.site_nominal_m == (10.0, 10.0, 4.0) and r2.site_nominal_m == (45.0, 45.0, 5.0)
    assert r1.position_error_m == (100.0, 100.0, 50.0)
    assert r2.position_error_m == (-100.0, -100.0, -50.0)
    for r in (r1, r2):
        assert r.sigma_range_m == 100.0
        assert math.isclose(math.degrees(r.sigma_azimuth_rad), 0.3)
        assert math.isclose(math.degrees(r.sigma_elevation_rad), 0.3)
        assert 1.0 <= r.scan_period_s <= 4.0
        # the estimator is told the true site = nominal - position error
        assert r.site_estimator_m == tuple(n - e for n, e in
                                           zip(r.site_nominal_m, r.position_error_m))
    motions = sorted(t.motion for t in sc.targets)
    assert motions == ["line", "weave"]
    assert all(t.start_m[2] == 1000.0 and t.climb_mps == 0.0 for t in sc.targets)


@pytest.mark.parametrize("name", ["paper", "many", "async"])
def test_targets_stay_in_plausible_coverage(name: str, tmp_path: Path) -> None:
    run = simulate(name, tmp_path, "--noise-free")
    sj, truth = run.scenario, run.truth
    for tg in sj["targets"]:
        i = tg["index"]
        alive = truth[f"target{i}_exists"] > 0
        p = np.stack([truth[f"target{i}_{c}_m"] for c in "xyz"], axis=1)[alive]
        for r in sj["radars"]:
            d = p - np.asarray(r["site_true_m"])
            rng = np.linalg.norm(d, axis=1)
            el = np.degrees(np.arcsin(d[:, 2] / rng))
            assert rng.min() > 1000.0, (tg["name"], r["id"])
            assert el.max() < 30.0, (tg["name"], r["id"])  # far from the zenith
            if name == "paper":  # the paper's targets: in coverage all the time
                assert rng.max() < 60_000.0


def test_platform_differs_from_paper_only_in_the_estimator_sites() -> None:
    paper, plat = load_toml("paper"), load_toml("platform")
    assert paper["scenario"]["estimator_sites"] == "true"
    assert plat["scenario"]["estimator_sites"] == "nominal"
    for key in ("estimator_sites", "name", "description"):
        paper["scenario"].pop(key)
        plat["scenario"].pop(key)
    assert paper == plat
    sc = load_scenario(SCENARIOS / "platform.toml")
    for r in sc.radars:
        assert r.site_estimator_m == r.site_nominal_m != r.site_true_m


def test_outliers_is_paper_plus_five_percent(tmp_path: Path) -> None:
    paper, out = load_toml("paper"), load_toml("outliers")
    assert out["outliers"]["probability"] == 0.05
    for d in (paper, out):
        d.pop("outliers")
        for key in ("name", "description"):
            d["scenario"].pop(key)
    assert paper == out
    run = simulate("outliers", tmp_path)
    frac = run.plots["outlier"].mean()
    n = run.plots.size
    assert abs(frac - 0.05) < 4 * math.sqrt(0.05 * 0.95 / n)


def test_constant_and_step_relative_biases(tmp_path: Path) -> None:
    _, tc = _relbias("constant", tmp_path / "c")
    for ax in ("range_m", "azimuth_rad", "elevation_rad"):
        v = tc[f"relbias_r1_{ax}"]
        assert np.ptp(v) == 0.0
    assert 200 <= tc["relbias_r1_range_m"][0] <= 500
    sj, ts = _relbias("step", tmp_path / "s")
    t = (ts["time_us"] - sj["mission_start_us"]) * 1e-6
    before, after = t < 900.0, t >= 900.0
    for ax in ("range_m", "azimuth_rad", "elevation_rad"):
        v = ts[f"relbias_r1_{ax}"]
        assert np.ptp(v[before]) == 0.0 and np.ptp(v[after]) == 0.0
        assert abs(v[after][0] - v[before][0]) > 0.3 * abs(v[before][0])


def test_async_periods_and_phases_clearly_differ() -> None:
    sc = load_scenario(SCENARIOS / "async.toml")
    a, b = sc.radars
    assert max(a.scan_period_s, b.scan_period_s) / min(a.scan_period_s, b.scan_period_s) > 2
    assert abs(math.degrees(a.scan_phase_rad - b.scan_phase_rad)) % 360 > 30


def test_many_has_three_radars_and_eight_targets() -> None:
    sc = load_scenario(SCENARIOS / "many.toml")
    assert len(sc.radars) == 3 and len(sc.targets) == 8
    assert {t.motion for t in sc.targets} == {"line", "weave", "circle", "waypoints"}


# ---- schema errors are reported, not defaulted ------------------------------

def _minimal() -> dict:
    return {
        "scenario": {"duration_s": 10.0, "main_radar": 1},
        "radar": [
            {"id": 1, "site_m": [0, 0, 0], "sigma_range_m": 1, "sigma_azimuth_deg": 0.1,
             "sigma_elevation_deg": 0.1, "scan_period_s": 2.0},
            {"id": 2, "site_m": [1, 0, 0], "sigma_range_m": 1, "sigma_azimuth_deg": 0.1,
             "sigma_elevation_deg": 0.1, "scan_period_s": 3.0},
        ],
        "target": [{"motion": "line", "start_m": [0, 5000, 500], "heading_deg": 0,
                    "speed_mps": 10}],
    }


def test_minimal_scenario_gets_documented_defaults() -> None:
    sc = parse_scenario(_minimal())
    assert sc.seed == 1 and sc.mission_start_us == 1_000_000_000
    assert sc.truth_period_s == 0.5 and sc.frames == "classic"
    assert sc.radars[0].detection_probability == 1.0
    assert sc.radars[0].estimator_site == "true"
    assert sc.outliers.probability == 0.0


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d["scenario"].update(duraton_s=5), "unknown key"),
    (lambda d: d["scenario"].update(main_radar=5), "main_radar"),
    (lambda d: d["radar"][1].update(id=1), "duplicate"),
    (lambda d: d["radar"][0].update(id=8), "<= 7"),
    (lambda d: d["radar"][0].update(bias={"range": [{"law": "cubic"}]}), "law"),
    (lambda d: d["radar"][0].update(bias={"range": [{"law": "sinusoid", "amplitude": 1,
                                                     "period_s": 0}]}), "period_s"),
    (lambda d: d["radar"][0].update(detection_probability=1.5), "detection_probability"),
    (lambda d: d["target"][0].update(motion="teleport"), "motion"),
    (lambda d: d["target"][0].update(start_m=[0, 0]), "start_m"),
    (lambda d: d.pop("target"), "target"),
    (lambda d: d["radar"].pop(), "at least two"),
])
def test_schema_errors(mutate, message: str) -> None:
    d = _minimal()
    mutate(d)
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(d)


def test_bad_toml_is_a_scenario_error(tmp_path: Path) -> None:
    p = tmp_path / "bad.toml"
    p.write_text("[scenario\n")
    with pytest.raises(ScenarioError):
        load_scenario(p)


@pytest.mark.parametrize("name, kind", [("paper", "true"), ("platform", "nominal")])
def test_scenario_json_tells_the_estimator_its_sites(name: str, kind: str,
                                                     tmp_path: Path) -> None:
    run = simulate(name, tmp_path, "--duration", "10")
    toml = {r["id"]: r for r in load_toml(name)["radar"]}
    for r in run.scenario["radars"]:
        nominal = np.asarray(toml[r["id"]]["site_m"])
        true = nominal - np.asarray(toml[r["id"]]["position_error_m"])
        assert r["estimator_site"] == kind
        assert np.allclose(r["site_estimator_m"], true if kind == "true" else nominal)
        assert np.allclose(r["site_true_m"], true)
        assert r["noise"]["range_m"] == toml[r["id"]]["sigma_range_m"]
        assert math.isclose(r["noise"]["azimuth_rad"],
                            math.radians(toml[r["id"]]["sigma_azimuth_deg"]))
    assert run.scenario["main_radar"] == 2
    assert run.scenario["files"]["plots_log"] == "plots.log"
