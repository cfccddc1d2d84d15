"""Issue 13: the simulator's mount tilt and clock offset agree with the
library's platform model (same conventions, same signs), the scenario keys
are checked, and the pairing engine estimates the parameters in-process."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from radsim import core
from radsim.models import BiasModel, target_position
from radsim.scenario import ScenarioError, load_scenario, parse_scenario, with_overrides
from radsim.sim import simulate

REPO = Path(__file__).resolve().parents[2]
SCEN = REPO / "scenarios"


def _theta(sc, rid: int) -> list[float]:
    r = sc.radar(rid)
    return [0.0, 0.0, 0.0, r.mount_pitch_rad, r.mount_roll_rad, r.clock_offset_s]


@pytest.mark.parametrize("name", ["tilt", "clock"])
def test_model_with_true_parameters_recovers_the_radar_bias(name: str) -> None:
    """Noise-free plots of radar 1, corrected with the true parameters by
    rr_platform_model (reference: the true target position at the plot's
    stamp, its true velocity), leave exactly radar 1's own bias; without the
    parameters they do not (so the comparison can fail)."""
    sc = with_overrides(load_scenario(SCEN / f"{name}.toml"), duration_s=300.0)
    res = simulate(sc, noise_free=True)
    bias = BiasModel(sc)
    r1 = sc.radar(1)
    theta = _theta(sc, 1)
    worst = np.zeros(3)
    worst_plain = np.zeros(3)
    n = 0
    for p in res.plots:
        if p["radar"] != 1:
            continue
        tg = sc.targets[p["target"]]
        stamp_s = (p["time_us"] - sc.mission_start_us) * 1e-6
        true_s = stamp_s - r1.clock_offset_s
        ref = target_position(tg, np.array([stamp_s]))[0]
        vel = (target_position(tg, np.array([stamp_s + 0.01]))[0]
               - target_position(tg, np.array([stamp_s - 0.01]))[0]) / 0.02
        m = (p["range_m"], p["azimuth_rad"], p["elevation_rad"])
        b = bias.bias(1, np.array([true_s]))[0]
        d, _ = core.platform_model(r1.site_estimator_m, m, ref, vel, theta)
        d0, _ = core.platform_model(r1.site_estimator_m, m, ref, vel, None)
        err = np.abs(np.array(d) - b)
        err[1] = abs(math.remainder(d[1] - b[1], 2 * math.pi))
        worst = np.maximum(worst, err)
        e0 = np.abs(np.array(d0) - b)
        e0[1] = abs(math.remainder(d0[1] - b[1], 2 * math.pi))
        worst_plain = np.maximum(worst_plain, e0)
        n += 1
    assert n > 100
    # the bus quantisation (DBC resolutions) and the velocity's finite difference
    assert worst[0] < 2.0 and worst[1] < 1e-4 and worst[2] < 1e-4, worst
    assert max(worst_plain[1], worst_plain[2]) > 1e-3, worst_plain


def test_sensitivity_binding_matches_finite_differences() -> None:
    site, ref, vel = (10.0, 10.0, 4.0), (12000.0, -15000.0, 2500.0), (150.0, 80.0, 0.0)
    m = (19500.0, 2.47, 0.13)
    theta = [30.0, -20.0, 10.0, 0.004, -0.003, 0.2]
    _, sens = core.platform_model(site, m, ref, vel, theta)
    steps = [0.5, 0.5, 0.5, 1e-5, 1e-5, 1e-3]
    for i, h in enumerate(steps):
        tp, tm = list(theta), list(theta)
        tp[i] += h
        tm[i] -= h
        dp, _ = core.platform_model(site, m, ref, vel, tp)
        dm, _ = core.platform_model(site, m, ref, vel, tm)
        for k in range(3):
            fd = -(dp[k] - dm[k]) / (2 * h)
            # range row in m: round-off of a 20 km range over the step
            assert fd == pytest.approx(sens[k][i], rel=1e-4, abs=1e-5 if k == 0 else 1e-10), (i, k)


def test_scenario_keys_are_checked() -> None:
    import tomllib

    data = tomllib.loads((SCEN / "tilt.toml").read_text())
    sc = parse_scenario(data)
    assert sc.radar(1).mount_pitch_rad == pytest.approx(math.radians(0.3))
    assert sc.radar(1).mount_roll_rad == pytest.approx(math.radians(-0.2))
    assert sc.radar(2).mount_pitch_rad == 0.0 and sc.radar(2).clock_offset_s == 0.0
    bad = dict(data)
    bad["radar"] = [dict(data["radar"][0], mount_tilt_deg=[0.3]), data["radar"][1]]
    with pytest.raises(ScenarioError, match="mount_tilt_deg"):
        parse_scenario(bad)
    bad["radar"] = [dict(data["radar"][0], mount_tilt_deg=[30.0, 0.0]), data["radar"][1]]
    with pytest.raises(ScenarioError, match="mount_tilt_deg"):
        parse_scenario(bad)
    bad["radar"] = [dict(data["radar"][0], clock_offset_s=11.0), data["radar"][1]]
    with pytest.raises(ScenarioError, match="clock_offset_s"):
        parse_scenario(bad)


def test_clock_offset_moves_only_the_stamps() -> None:
    sc = with_overrides(load_scenario(SCEN / "clock.toml"), duration_s=120.0)
    radars = tuple(dataclasses.replace(r, clock_offset_s=0.0) for r in sc.radars)
    a = simulate(sc, noise_free=True)
    b = simulate(dataclasses.replace(sc, radars=radars), noise_free=True)
    pa = [p for p in a.plots if p["radar"] == 1]
    pb = [p for p in b.plots if p["radar"] == 1]
    assert len(pa) == len(pb) > 10
    for x, y in zip(pa, pb):
        assert x["time_us"] - y["time_us"] == 300_000
        assert x["range_m"] == y["range_m"] and x["azimuth_rad"] == y["azimuth_rad"]


def test_engine_estimates_the_tilt_and_reports_off_groups() -> None:
    from radsim import platform_eval as pe

    params = pe.with_model({}, {"platform_tilt": 1.0})
    r = pe.evaluate_extended(SCEN / "tilt.toml", 0, params, duration_s=900.0)
    p = r.platform[1]
    truth = r.truth[1]
    assert truth[3] == pytest.approx(math.radians(0.3))
    for i, name in ((3, "pitch"), (4, "roll")):
        assert p[name]["status"] == "estimated"
        assert abs(p[name]["value"] - truth[i]) < 4 * p[name]["std_error"]
    assert p["site_x"]["status"] == "off" and p["clock"]["status"] == "off"
    # the elevation with the model is scored as evaluate scores it
    assert r.scores[1]["accuracy"][2] > 90.0


def test_a_noisy_track_velocity_does_not_bias_the_clock_offset() -> None:
    """clock.toml with every extension on: the clock offset is found within
    its reported standard error, on average over 4 seeds. The velocity taken
    from the main track carries tens of m/s of noise; before the
    errors-in-variables correction (clock_sens_var, radreg/platform.h) its
    estimate was 0.2668 s against the true 0.3 s over seeds 0..9, 2.4 of its
    reported standard errors low (docs/extended-model.md, section 4)."""
    from radsim import platform_eval as pe

    params = pe.with_model({}, {"platform_site": 1.0, "platform_tilt": 1.0,
                                "platform_clock": 1.0})
    est, se = [], []
    for seed in range(4):
        r = pe.evaluate_extended(SCEN / "clock.toml", seed, params)
        p = r.platform[1]["clock"]
        assert p["status"] == "estimated"
        assert r.truth[1][5] == pytest.approx(0.3)
        est.append(p["value"])
        se.append(p["std_error"])
    err = np.mean(est) - 0.3
    sem = float(np.sqrt(np.sum(np.square(se)))) / len(se)
    assert abs(err) < 3 * sem, (est, se)
