"""CVKF and IGMSR-A through the Python bindings: the kinds exist, IGMSR-A
reports its dominant mode (None for the other kinds and before any sample),
and the evaluator scores both by default."""

from __future__ import annotations

import numpy as np

from radsim import core
from radsim import evaluate as ev
from radsim import protocol

NOISE = (141.42, 0.0074, 0.0074)


def test_kinds_in_the_default_lists() -> None:
    assert "cvkf" in ev.KINDS and "igmsr-a" in ev.KINDS
    assert protocol.KIND_IDS["cvkf"] == 6 and protocol.KIND_IDS["igmsr-a"] == 7
    assert ev.kind_name("IGMSR_A") == "igmsr-a" and ev.kind_name(6) == "cvkf"


def test_igmsra_mode_visible() -> None:
    rng = np.random.default_rng(1)
    a = core.Estimator("igmsr-a", NOISE)
    kf = core.Estimator("cvkf", NOISE)
    assert a.mode() is None and kf.mode() is None
    truth = np.array([350.0, 0.0175, 0.0175])
    for i in range(1500):
        s = truth + rng.normal(size=3) * np.array(NOISE)
        assert a.push(tuple(s), i * 1_000_000) == core.RR_OK
        assert kf.push(tuple(s), i * 1_000_000) == core.RR_OK
    assert a.mode() in ("still", "long")  # a long memory: the bank's or the long window's
    assert kf.mode() is None
    va, vk = a.get(), kf.get()
    assert va is not None and vk is not None
    # the long memory beats the CV filter on a constant bias
    assert abs(va.value[0] - truth[0]) < 0.2 * NOISE[0]


def test_igmsra_parameters() -> None:
    core.Estimator("igmsr-a", NOISE, memory=512, test_memory=16, complexity=0.5)
    try:
        core.Estimator("igmsr-a", NOISE, memory=1)
    except core.RadregError as e:
        assert e.status == -6
    else:
        raise AssertionError("memory=1 accepted")


def _agg(acc: dict[str, tuple[float, float, float]], own_shift: float = 0.0) -> dict[str, dict]:
    """Aggregates whose common-steps accuracy is `acc` and whose own-window
    accuracy is `acc` + own_shift for every estimator but IGMSR-A (the verdicts
    of the head-to-head rows must follow the common steps)."""
    return {k: {"accuracy_common": {"mean": list(v)},
                "accuracy": {"mean": [x + (0.0 if k == "igmsr-a" else own_shift) for x in v]},
                "common_from_s": {"mean": [250.0]}} for k, v in acc.items()}


def test_reproduce_adaptive_targets() -> None:
    """The Targets rows of issue 12: met within 0.3 points of the best other
    estimator per axis, not met beyond; constant 98 %; fastdrift against CVKF;
    the outliers drop; the cost row from given bench figures."""
    from radsim import reproduce as rp

    res = {
        "paper": {1: _agg({"igmsr-a": (95.0, 95.0, 95.0), "igmsr": (95.3, 94.0, 94.0),
                           "cvkf": (94.0, 95.31, 94.0)})},
        "outliers": {1: _agg({"igmsr-a": (94.8, 94.9, 94.75), "igmsr": (94.0, 94.0, 94.0)},
                             own_shift=2.0)},
        "constant": {1: _agg({"igmsr-a": (98.0, 98.1, 97.99), "msr": (98.2, 98.2, 98.2)})},
        "fastdrift": {1: _agg({"igmsr-a": (91.0, 92.0, 90.0), "cvkf": (90.9, 92.0, 90.1)})},
    }
    rows = rp.adaptive_targets(res, cost={"adaptive_ns": 300.0, "igmsr_ns": 100.0,
                                          "real": "double", "binary": "b"})
    text = {r.split("|")[1].strip(): r.split("|")[3].strip() for r in rows}
    head = " on every axis (common steps, from 250 s)"
    assert text["paper.toml, radar 1: IGMSR-A at least the best other estimator minus 0.3 "
                "points" + head] == "**not met**"  # 95.0 < 95.31 - 0.3 on azimuth
    # met on the common steps although IGMSR's own-window figure is 2 points higher
    assert text["outliers.toml, radar 1: IGMSR-A at least the best other estimator minus 0.3 "
                "points" + head] == "met"
    assert text["constant.toml: IGMSR-A at least 98.0 % on every axis"] == "**not met**"
    assert text["fastdrift.toml, radar 1: IGMSR-A at least CVKF" + head] == "**not met**"
    # equal at the printed 0.01 point is "at least"; 0.01 below is not
    res["fastdrift"] = {1: _agg({"igmsr-a": (91.0, 92.0, 90.1 - 4e-6), "cvkf": (90.9, 92.0, 90.1)})}
    text = {r.split("|")[1].strip(): r.split("|")[3].strip()
            for r in rp.adaptive_targets(res, cost={"adaptive_ns": 1.0, "igmsr_ns": 1.0,
                                                     "real": "double", "binary": "b"})}
    assert text["fastdrift.toml, radar 1: IGMSR-A at least CVKF" + head] == "met"
    res["fastdrift"][1]["igmsr-a"]["accuracy_common"]["mean"][2] = 90.09
    text = {r.split("|")[1].strip(): r.split("|")[3].strip()
            for r in rp.adaptive_targets(res, cost={"adaptive_ns": 1.0, "igmsr_ns": 1.0,
                                                     "real": "double", "binary": "b"})}
    assert text["fastdrift.toml, radar 1: IGMSR-A at least CVKF" + head] == "**not met**"
    drop = "IGMSR-A on outliers.toml within 0.3 points of its paper.toml figure"
    assert text[drop] == "met"  # drops 0.2 / 0.1 / 0.25
    cost = [v for k, v in text.items() if k.startswith("IGMSR-A worst-case update")]
    assert cost == ["met"]  # 3.0 x is at most 3 x
    res["outliers"][1]["igmsr-a"]["accuracy"]["mean"][2] = 94.6  # drop 0.4
    res["outliers"][1]["igmsr-a"]["accuracy_common"]["mean"][2] = 94.6
    rows = rp.adaptive_targets(res, cost={"adaptive_ns": 301.0, "igmsr_ns": 100.0,
                                          "real": "double", "binary": "b"})
    text = {r.split("|")[1].strip(): r.split("|")[3].strip() for r in rows}
    assert text[drop] == "**not met**"
    assert [v for k, v in text.items() if k.startswith("IGMSR-A worst-case")] == ["**not met**"]
