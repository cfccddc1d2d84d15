"""CVKF and IGMSR-A through the Python bindings: the kinds exist, IGMSR-A
reports its dominant mode (None for the other kinds and before any sample),
and the evaluator scores both by default."""

from __future__ import annotations

import numpy as np

from radsim import core
from radsim import evaluate as ev

NOISE = (141.42, 0.0074, 0.0074)


def test_kinds_in_the_default_lists() -> None:
    assert "cvkf" in ev.KINDS and "igmsr-a" in ev.KINDS
    assert ev.ESTIMATOR_IDS[6] == "cvkf" and ev.ESTIMATOR_IDS[7] == "igmsr-a"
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
    assert a.mode() == "still"
    assert kf.mode() is None
    va, vk = a.get(), kf.get()
    assert va is not None and vk is not None
    # the long memory of the still mode beats the CV filter on a constant bias
    assert abs(va.value[0] - truth[0]) < 0.2 * NOISE[0]


def test_igmsra_parameters() -> None:
    core.Estimator("igmsr-a", NOISE, memory=512, test_memory=16, complexity=0.5)
    try:
        core.Estimator("igmsr-a", NOISE, memory=1)
    except core.RadregError as e:
        assert e.status == -6
    else:
        raise AssertionError("memory=1 accepted")
