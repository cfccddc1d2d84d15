"""The Python bindings (radsim.core) against the C core, and the C core
against the NumPy reference implementation of IGMSR (radsim.reference).

Needs the shared library: build/src/libradreg.so, or $RADREG_LIB."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from radsim import core, reference

DEG = np.pi / 180
NOISE = np.array([141.42, 0.4243 * DEG, 0.4243 * DEG])


@pytest.fixture(scope="module")
def lib() -> core._Lib:
    return core.load()


def noisy_samples(n: int, seed: int, drift: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.integers(200_000, 1_500_000, size=n))  # irregular, microseconds
    truth = np.array([300.0, 1.0 * DEG, -0.7 * DEG]) + np.outer(t * 1e-6, [drift, 0, 0])
    x = truth + rng.normal(size=(n, 3)) * NOISE
    x[rng.random(n) < 0.05] += 9 * NOISE  # some gross outliers
    return t, x


def test_sizes_match(lib: core._Lib) -> None:
    # _Lib checks the mirrored structs at load; check the opaque ones exist too
    for name in ("rr_estimator", "rr_estimator_config", "rr_pairing", "rr_pairing_config",
                 "rr_platform", "rr_platform_config"):
        assert lib.sizeof(name) > 0
    assert lib.sizeof("no_such_type") == 0
    # the binding's mirror of rr_platform_geom (rr_platform_model's argument)
    assert lib.sizeof("rr_platform_geom") == ctypes.sizeof(lib.PlatformGeom)


@pytest.mark.parametrize("kind", ["igmsr", "msr"])
def test_c_matches_numpy_reference_all_iterations(lib: core._Lib, kind: str) -> None:
    """With a tolerance that is never met, both run exactly K iterations per
    update from the C's previous estimate: they must agree to 1e-9."""
    if lib.is_float:
        pytest.skip("the 1e-9 cross-check is for the double build")
    window, k = 64, 10
    lam, kappa = (0.9, 0.05) if kind == "igmsr" else (1.0, 0.0)
    h = 2.0 * NOISE
    params: dict[str, float] = {"window": window, "iterations": k, "tolerance": 1e-14}
    if kind == "igmsr":
        params.update({"lambda": lam, "kappa": kappa})
    est = core.Estimator(kind, tuple(NOISE), **params)
    ref = reference.IgmsrReference(window, k, 1e-14, lam, kappa, h)
    t, x = noisy_samples(400, seed=1)
    worst = 0.0
    for ti, xi in zip(t, x):
        assert est.push(tuple(xi), int(ti)) == core.RR_OK
        got = est.get()
        assert got is not None
        # the reference continues from the C's own previous estimate
        want = ref.push(xi, int(ti))
        assert got.iterations == ref.iterations
        worst = max(worst, float(np.max(np.abs(np.array(got.value) - want) / h)))
        ref.x = np.array(got.value)
    assert worst < 1e-9, f"C and NumPy differ by {worst:.3g} bandwidths"


def test_c_matches_numpy_reference_default_tolerance(lib: core._Lib) -> None:
    """With the default tolerance, iteration counts agree except where a step
    lands within rounding of the tolerance, and estimates to within it."""
    window, k, tol, lam, kappa = 128, 10, 1e-3, 0.9, 0.05
    h = 2.0 * NOISE
    est = core.Estimator("igmsr", tuple(NOISE), **{"window": window, "iterations": k,
                                                    "tolerance": tol, "lambda": lam,
                                                    "kappa": kappa, "bandwidth_scale": 2.0})
    ref = reference.IgmsrReference(window, k, tol, lam, kappa, h)
    t, x = noisy_samples(600, seed=2, drift=0.2)
    same_iters = 0
    for ti, xi in zip(t, x):
        est.push(tuple(xi), int(ti))
        got = est.get()
        assert got is not None
        want = ref.push(xi, int(ti))
        same_iters += got.iterations == ref.iterations
        assert np.all(np.abs(np.array(got.value) - want) / h < 10 * tol)
        ref.x = np.array(got.value)
    assert same_iters >= 0.98 * len(t)


def test_estimator_errors_are_raised(lib: core._Lib) -> None:
    with pytest.raises(core.RadregError, match="invalid configuration"):
        core.Estimator("igmsr", tuple(NOISE), window=100000)
    with pytest.raises(core.RadregError, match="window"):
        core.Estimator("igmsr", tuple(NOISE), window=1.5)
    with pytest.raises(ValueError, match="unknown estimator"):
        core.Estimator("nope")
    est = core.Estimator("kf", tuple(NOISE))
    assert est.get() is None
    assert est.push((1.0, 0.0, 0.0), 10) == core.RR_OK
    assert est.push((float("nan"), 0.0, 0.0), 20) == -2
    assert est.push((1.0, 0.0, 0.0), 5) == -8  # backwards


def test_all_estimators_on_identical_samples(lib: core._Lib) -> None:
    t, x = noisy_samples(500, seed=3)
    samples = [(int(ti), tuple(xi)) for ti, xi in zip(t, x)]
    out = core.run_estimators(core.KINDS, samples, tuple(NOISE))
    assert set(out) == set(core.KINDS)
    truth_r = 300.0
    for kind, series in out.items():
        assert len(series) == len(samples), kind
        final = np.array([v[0] for _, v in series[-100:]])
        # robust ones ignore the 5 % outliers at +9 sigma; LS-type ones are pulled ~0.45 sigma
        limit = 40 if kind in ("igmsr", "msr", "igmsr-t") else 110
        assert abs(final.mean() - truth_r) < limit, (kind, final.mean())


def test_pairing_engine_through_bindings(lib: core._Lib) -> None:
    """Two radars at the paper's sites see one target on a straight line;
    radar 1 has a constant bias. The engine pairs, estimates and corrects."""
    from radsim.geometry import cart_to_sph

    site1, site2 = np.array([10.0, 10, 4]), np.array([45.0, 45, 5])
    bias = np.array([250.0, 0.9 * DEG, -0.7 * DEG])
    noise = (100.0, 0.3 * DEG, 0.3 * DEG)
    eng = core.PairingEngine({1: core.RadarSetup(tuple(site1), noise),
                              2: core.RadarSetup(tuple(site2), noise)}, main=2,
                             engine={"max_gap_s": 8.0})
    rng = np.random.default_rng(4)

    def target(ts: float) -> np.ndarray:
        return np.array([-15000 + 100 * ts, 20000 - 30 * ts, 1000.0])

    plots = []
    for radar, period, phase, site in ((2, 3.0, 0.4, site2), (1, 2.0, 1.3, site1)):
        for k in range(int(900 / period)):
            ts = phase + k * period
            m = cart_to_sph((target(ts) - site)[None, :])[0]
            m = m + rng.normal(size=3) * np.array(noise)
            if radar == 1:
                m = m + bias
            plots.append((ts, radar, m))
    plots.sort(key=lambda p: p[0])
    samples = 0
    for ts, radar, m in plots:
        st, events = eng.push(radar, 11 if radar == 1 else 500, int(ts * 1e6), tuple(m))
        assert st == core.RR_OK
        samples += sum(e.kind == core.PAIR_SAMPLE for e in events)
        assert all(e.main_track == 500 for e in events if e.kind == core.PAIR_SAMPLE)
    samples += sum(e.kind == core.PAIR_SAMPLE for e in eng.flush())
    assert samples > 400
    est = eng.estimate(1)
    assert est is not None
    assert abs(est.value[0] - bias[0]) < 60
    assert abs(est.value[1] - bias[1]) < 0.2 * DEG
    st, corrected = eng.correct(1, 11, int(900e6), (20000.0, 1.0, 0.05))
    assert st == core.RR_OK
    assert corrected[0] == pytest.approx(20000.0 - est.value[0])
    with pytest.raises(core.RadregError):
        core.PairingEngine({1: core.RadarSetup(tuple(site1), noise)}, main=1,
                           engine={"no_such_key": 1})


def test_bias_sample_binding(lib: core._Lib) -> None:
    d = core.bias_sample((10, 10, 4), (20300.0, 1.0 + 0.01, 0.05), (10, 10, 4), (20000.0, 1.0, 0.05))
    assert d == pytest.approx((300.0, 0.01, 0.0), abs=1e-6)
    with pytest.raises(core.RadregError, match="range not positive"):
        core.bias_sample((10, 10, 4), (-1.0, 1.0, 0.05), (10, 10, 4), (20000.0, 1.0, 0.05))


def test_errors_cross_process_boundaries() -> None:
    """A library error raised in a worker process must reach the parent."""
    import pickle

    err = pickle.loads(pickle.dumps(core.RadregError("rr_estimator_init(igmsr)", -6)))
    assert isinstance(err, core.RadregError)
    assert err.status == -6 and "invalid configuration" in str(err)


def test_regd_config_subcommand(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """`radsim regd-config` is reachable from the radsim command line."""
    from radsim.cli import main
    from conftest import simulate

    run = simulate("paper", tmp_path / "sim", "--duration", "30")
    ini = tmp_path / "regd.ini"
    assert main(["regd-config", str(run.out / "scenario.json"), "--out", str(ini)]) == 0
    text = ini.read_text()
    assert "[radar.1]" in text and "[radar.2]" in text and "main_radar = 2" in text
