"""radsim.metrics on hand-made cases whose answers are worked out by hand
(docs/metrics.md gives the definitions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from radsim import metrics

DEG = math.pi / 180


def col(v: list[float]) -> np.ndarray:
    """Values on the range axis only; the angle axes get a constant bias of 1
    and a perfect estimate."""
    a = np.ones((len(v), 3))
    a[:, 0] = v
    return a


def test_hold_is_a_step_function_nan_before_the_first_estimate() -> None:
    t_est = np.array([10, 20, 20, 40])
    x = np.array([[1.0, 0, 0], [2.0, 0, 0], [3.0, 0, 0], [4.0, 0, 0]])
    grid = np.array([0, 9, 10, 15, 20, 39, 40, 100])
    got = metrics.hold(t_est, x, grid)[:, 0]
    # two estimates at t=20: the later one holds; nothing before 10
    want = [np.nan, np.nan, 1.0, 1.0, 3.0, 3.0, 4.0, 4.0]
    np.testing.assert_array_equal(got, want)


def test_hold_rejects_unsorted_times() -> None:
    with pytest.raises(ValueError):
        metrics.hold(np.array([2, 1]), np.zeros((2, 3)), np.array([0]))


def test_accuracy_leaves_out_steps_below_the_noise_and_floors_at_zero() -> None:
    truth = col([50.0, 200.0, 400.0, 300.0, -250.0])
    est = col([500.0, 180.0, 1200.0, 330.0, -200.0])
    # step 0: |b| = 50 < 100 -> left out (its error of 900 % would count as 0)
    # step 1: 1 - 20/200 = 90 %; step 2: 1 - 800/400 < 0 -> 0 %
    # step 3: 1 - 30/300 = 90 %; step 4 (negative bias): 1 - 50/250 = 80 %
    acc = metrics.accuracy(est, truth, threshold=[100.0, 0.0, 0.0])
    assert acc[0] == pytest.approx((90 + 0 + 90 + 80) / 4)
    assert acc[1] == pytest.approx(100.0) and acc[2] == pytest.approx(100.0)


def test_accuracy_mask_and_missing_estimates() -> None:
    truth = col([200.0, 200.0, 200.0, 200.0])
    est = col([np.nan, 100.0, 190.0, 210.0])
    acc = metrics.accuracy(est, truth, [100.0, 0, 0])
    assert acc[0] == pytest.approx((50 + 95 + 95) / 3)  # the NaN step is not scored
    acc = metrics.accuracy(est, truth, [100.0, 0, 0], mask=np.array([0, 0, 1, 1], bool))
    assert acc[0] == pytest.approx(95.0)


def test_accuracy_nan_when_every_step_is_below_the_noise() -> None:
    truth = col([10.0, -20.0])
    acc = metrics.accuracy(truth, truth, [100.0, 0, 0])
    assert math.isnan(acc[0]) and acc[1] == pytest.approx(100.0)


def test_rmse_and_share_removed() -> None:
    truth = col([3.0, 4.0, 0.0, 5.0])
    est = col([4.0, 4.0, 2.0, 3.0])
    # errors 1, 0, 2, -2: RMS sqrt(9/4) = 1.5; RMS bias sqrt(50/4) = 3.5355
    assert metrics.rmse(est, truth)[0] == pytest.approx(1.5)
    removed = metrics.share_removed(est, truth)[0]
    assert removed == pytest.approx(100 * (1 - 1.5 / math.sqrt(12.5)))
    # an estimate of the opposite sign doubles the error: -100 %, not floored
    assert metrics.share_removed(-truth, truth)[0] == pytest.approx(-100.0)
    # twice the bias leaves an error as large as the bias
    assert metrics.share_removed(2 * truth, truth)[0] == pytest.approx(0.0)
    # the zero estimate removes nothing
    assert metrics.share_removed(0 * truth, truth)[0] == pytest.approx(0.0)


def test_bound_ratio_is_rmse_over_rms_bound() -> None:
    truth = col([0.0, 0.0, 0.0, 0.0])
    est = col([2.0, -2.0, 2.0, -2.0])
    var = col([1.0, 1.0, 7.0, 7.0])  # RMS bound sqrt(4) = 2 on range
    var[:, 1:] = np.inf  # angles: no information -> not scored
    r = metrics.bound_ratio(est, truth, var)
    assert r[0] == pytest.approx(1.0)
    assert math.isnan(r[1])


def test_convergence_time_on_a_synthetic_step() -> None:
    t = np.arange(0.0, 100.0, 1.0)
    # error: large until 10 s, inside until 50 s (a step there), large until 63 s,
    # inside after, except one excursion at 30 s
    err = np.where(t < 10, 5.0, 0.1)
    err[30] = 3.0
    err[(t >= 50) & (t < 63)] = 4.0
    inside = err <= 1.0
    assert metrics.convergence_time(t, inside, 0.0, 50.0) == pytest.approx(31.0)
    assert metrics.convergence_time(t, inside, 50.0, 100.0) == pytest.approx(13.0)
    # never back inside before the end of the segment
    assert math.isnan(metrics.convergence_time(t, inside, 0.0, 55.0))
    # inside from the segment's first grid time: 0
    assert metrics.convergence_time(t, inside, 70.0, 100.0) == pytest.approx(0.0)


def test_convergence_band_takes_the_larger_criterion() -> None:
    truth = col([100.0, 1000.0])
    var = col([4.0, 4.0])  # sd 2 -> 3 sd = 6
    band = metrics.convergence_band(truth, var, k_sigma=3.0, fraction=0.1)
    assert band[:, 0] == pytest.approx([10.0, 100.0])
    band = metrics.convergence_band(col([10.0, 10.0]), var, k_sigma=3.0, fraction=0.1)
    assert band[:, 0] == pytest.approx([6.0, 6.0])


def _scenario(bias: dict[int, dict[str, list[dict[str, float | str]]]]) -> dict[str, object]:
    return {"main_radar": 2, "duration_s": 1000.0,
            "radars": [{"id": rid, "bias": b} for rid, b in bias.items()]}


def test_change_times_from_either_radar() -> None:
    sc = _scenario({
        1: {"range": [{"law": "constant", "value": 3.0}, {"law": "step", "time_s": 600.0,
                                                          "size": 5.0}]},
        2: {"elevation": [{"law": "step", "time_s": 300.0, "size": -1.0}],
            "azimuth": [{"law": "step", "time_s": 2000.0, "size": 1.0}]},  # after the end
        3: {"range": [{"law": "step", "time_s": 100.0, "size": 1.0}]},     # another radar
    })
    assert metrics.change_times_s(sc, 1) == [300.0, 600.0]


def test_random_walk_intensity_sums_the_two_radars_in_si_units() -> None:
    sc = _scenario({
        1: {"range": [{"law": "random_walk", "sigma_per_sqrt_s": 0.5}],
            "azimuth": [{"law": "random_walk", "sigma_per_sqrt_s": 0.002}]},
        2: {"range": [{"law": "random_walk", "sigma_per_sqrt_s": 1.0}]},
        3: {"elevation": [{"law": "random_walk", "sigma_per_sqrt_s": 9.0}]},
    })
    q = metrics.random_walk_intensity(sc, 1)
    assert q == pytest.approx([0.25 + 1.0, (0.002 * DEG) ** 2, 0.0])
