"""The causal Bayesian CRB with the site offset unknown (radsim.platform_bound):
its Jacobian against the core and against finite differences, the filter's
limits (prior -> 0, a fully confounded nuisance, the existing crb recursion),
and the accuracy a variance allows against a Monte Carlo of a folded normal."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from radsim import core, crb, metrics
from radsim import platform_bound as pb
from radsim.geometry import cart_to_sph, wrap_pi

SCEN = Path(__file__).resolve().parents[2] / "scenarios"


def _geometries(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    sites = rng.uniform(-200.0, 200.0, (n, 3))
    rho = rng.uniform(3000.0, 40000.0, n)
    az = rng.uniform(0.0, 2 * math.pi, n)
    p = np.stack([rho * np.sin(az), rho * np.cos(az), rng.uniform(200.0, 8000.0, n)], axis=1)
    return sites, p


def test_site_jacobian_matches_the_core_sensitivity() -> None:
    rng = np.random.default_rng(13)
    sites, p = _geometries(rng, 40)
    for s, pk in zip(sites, p):
        jac = pb.site_jacobian(s, pk[None])[0]
        m = tuple(cart_to_sph(pk - s))
        _, sens = core.platform_model(tuple(s), m, tuple(pk), (0.0, 0.0, 0.0))
        ref = np.array(sens)[:, :3]           # site columns, zero tilt
        assert np.allclose(jac, ref, rtol=1e-9, atol=1e-15), (jac, ref)


def test_site_jacobian_matches_finite_differences_of_the_sample_model() -> None:
    rng = np.random.default_rng(7)
    sites, p = _geometries(rng, 40)
    step = 0.5  # m
    for s, pk in zip(sites, p):
        jac = pb.site_jacobian(s, pk[None])[0]
        m_true = cart_to_sph(pk - s)          # what radar j sees (bias aside)
        for c in range(3):
            dp = np.zeros(3)
            dp[c] = step
            # the plain sample's change when the true site moves by ds: m_j - sph(q - s)
            plus = cart_to_sph(pk - s - dp) - m_true
            minus = cart_to_sph(pk - s + dp) - m_true
            diff = plus - minus
            diff[1] = float(wrap_pi(diff[1]))
            fd = diff / (2 * step)
            assert np.allclose(fd, jac[:, c], rtol=1e-5, atol=1e-12), (c, fd, jac[:, c])


def _random_problem(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    sites, p = _geometries(rng, 1)
    site_j = sites[0]
    track = p[0] + np.cumsum(rng.normal(0.0, 60.0, (n, 3)), axis=0)
    track[:, 2] = np.abs(track[:, 2]) + 300.0
    info = crb.pair_information(site_j, site_j + [350.0, -120.0, 2.0], track,
                                [100.0, math.radians(0.3), math.radians(0.3)],
                                [100.0, math.radians(0.3), math.radians(0.3)])
    h = pb.site_jacobian(site_j, track)
    t = np.cumsum(rng.uniform(0.5, 3.0, n))
    return info, h, t


@pytest.mark.parametrize("q", [np.zeros(3), np.array([4.0, 1e-9, 3e-9])])
def test_ds_known_filter_is_the_existing_crb_recursion(q: np.ndarray) -> None:
    info, _h, t = _random_problem(np.random.default_rng(1), 300)
    got = pb.known_bound(info, t, q).var_b
    ref = crb.pcrb(info, t, q) if np.any(q > 0) else crb.full_history_bound(info)
    assert np.allclose(got, ref, rtol=1e-9, atol=0.0)


@pytest.mark.parametrize("q", [np.zeros(3), np.array([4.0, 1e-9, 3e-9])])
def test_prior_sigma_to_zero_gives_the_ds_known_filter(q: np.ndarray) -> None:
    info, h, t = _random_problem(np.random.default_rng(2), 300)
    known = pb.known_bound(info, t, q).var_b
    tiny = pb.joint_bound(info, h, t, q, 1e-6).var_b
    assert np.allclose(tiny, known, rtol=1e-6, atol=0.0)
    # and the site offset matters at the core's prior (else the check above says nothing)
    wide = pb.joint_bound(info, h, t, q, 300.0).var_b
    assert np.all(wide >= known * (1 - 1e-9))
    assert np.max(wide / known) > 2.0


@pytest.mark.parametrize("q", [np.zeros(3), np.array([4.0, 1e-9, 3e-9])])
def test_fully_confounded_nuisance_stays_at_its_prior(q: np.ndarray) -> None:
    # d = b + theta + e with theta constant, b diffuse: only c = b + theta is seen,
    # theta keeps its prior, and var(b) = var(c) + sigma^2 on every axis
    info, _h, t = _random_problem(np.random.default_rng(3), 200)
    sigma = np.array([40.0, math.radians(0.5), math.radians(0.2)])
    h = np.broadcast_to(np.eye(3), (info.shape[0], 3, 3)).copy()
    res = pb.joint_bound(info, h, t, q, sigma)
    c = crb.pcrb(info, t, q) if np.any(q > 0) else crb.full_history_bound(info)
    assert np.allclose(res.var_b, c + sigma ** 2, rtol=1e-7, atol=0.0)
    assert np.allclose(res.var_nuisance, np.broadcast_to(sigma ** 2, res.var_nuisance.shape),
                       rtol=1e-7)


def test_joint_filter_rejects_bad_arguments() -> None:
    info, h, t = _random_problem(np.random.default_rng(4), 10)
    with pytest.raises(ValueError):
        pb.joint_bound(info, h, t, np.array([-1.0, 0.0, 0.0]), 300.0)
    with pytest.raises(ValueError):
        pb.joint_bound(info, h[:5], t, np.zeros(3), 300.0)
    with pytest.raises(ValueError):
        pb.joint_bound(info, h, t, np.zeros(3), -3.0)


@pytest.mark.parametrize("b,sd", [(1.0, 0.05), (1.0, 0.4), (1.0, 1.0), (-2.0, 5.0), (0.3, 0.29)])
def test_accuracy_from_variance_matches_a_folded_normal_monte_carlo(b: float, sd: float) -> None:
    rng = np.random.default_rng(20261215)
    n = 400_000
    e = rng.normal(0.0, sd, n)
    a = np.maximum(0.0, 100.0 * (1.0 - np.abs(e) / abs(b)))
    mc, se = float(a.mean()), float(a.std(ddof=1) / math.sqrt(n))
    got = float(pb.accuracy_from_variance(np.array([b]), np.array([sd * sd]))[0])
    assert abs(got - mc) < 5 * se + 1e-12, (got, mc, se)


def test_accuracy_from_variance_limits() -> None:
    got = pb.accuracy_from_variance(np.array([1.0, 1.0, 0.0, 2.0]),
                                    np.array([0.0, np.inf, 1.0, 1e-30]))
    assert got[0] == 100.0 and got[1] == 0.0 and got[2] == 0.0
    assert got[3] == pytest.approx(100.0, abs=1e-9)


def test_bound_accuracy_averages_over_the_metrics_steps() -> None:
    # steps below the threshold and outside the mask are left out, as metrics.accuracy does
    truth = np.array([[1.0, 1.0, 1.0], [0.1, 0.1, 0.1], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0]])
    var = np.full((4, 3), 0.25)
    mask = np.array([True, True, True, False])
    thr = [0.5, 0.5, 0.5]
    got = pb.bound_accuracy(truth, var, thr, mask)
    want = float(np.mean(pb.accuracy_from_variance(np.array([1.0, 2.0]), np.array([0.25, 0.25]))))
    assert np.allclose(got, want)
    # the same selection as the metric: an estimate exact on the kept steps scores 100
    est = truth.copy()
    est[1] += 10.0
    est[3] += 10.0
    assert np.allclose(metrics.accuracy(est, truth, thr, mask), 100.0)


def test_on_platform_toml_the_unknown_site_costs_accuracy_and_the_known_bound_is_crb() -> None:
    out = pb.evaluate_seed(SCEN / "platform.toml", 0, ["scenario", "core"], 300.0,
                           duration_s=400.0)
    for mode, sb in out.items():
        rb = sb.radars[1]
        assert rb.crb_check < 1e-9, mode
        fin = np.isfinite(rb.var_known) & np.isfinite(rb.var_unknown)
        assert fin.any()
        assert np.all(rb.var_unknown[fin] >= rb.var_known[fin] * (1 - 1e-9)), mode
        assert np.all(rb.acc_unknown <= rb.acc_known + 1e-9), mode
        # the vertical offset (100 m) is what the elevation cannot yet separate at 400 s
        assert rb.acc_known[2] - rb.acc_unknown[2] > 2.0, (mode, rb.acc_known, rb.acc_unknown)
        assert rb.achieved is not None and np.all(np.isfinite(rb.achieved))


def test_the_filter_attains_the_bound_when_the_truth_is_drawn_from_its_model() -> None:
    # b a random walk from a wide start, ds from its prior, independent sample noise:
    # the filter's error variance over many draws is the bound it reports (Kalman
    # optimality; a wrong predict, update or scaling moves it away)
    rng = np.random.default_rng(99)
    info, h, t = _random_problem(np.random.default_rng(5), 40)
    q = np.array([25.0, 2e-8, 4e-8])
    sigma = 300.0
    res = pb.joint_bound(info, h, t, q, sigma)
    cov = np.linalg.inv(info)
    chol = np.linalg.cholesky(cov)
    reps = 1200
    err = np.empty((reps, 6))
    start_sd = np.array([2000.0, 0.5, 0.5])  # "diffuse": far wider than the data's resolution
    for r in range(reps):
        b0 = rng.normal(0.0, start_sd)
        steps = rng.normal(0.0, 1.0, (t.size, 3)) * np.sqrt(q * np.diff(t, prepend=t[0])[:, None])
        b = b0 + np.cumsum(steps, axis=0)
        ds = rng.normal(0.0, sigma, 3)
        noise = np.einsum("nij,nj->ni", chol, rng.normal(size=(t.size, 3)))
        d = b + np.einsum("nij,j->ni", h, ds) + noise
        est = pb.joint_bound(info, h, t, q, sigma, d).mean
        assert est is not None
        err[r, :3] = est[-1, :3] - b[-1]
        err[r, 3:] = est[-1, 3:] - ds
    emp = np.mean(err ** 2, axis=0)
    want = np.concatenate([res.var_b[-1], res.var_nuisance[-1]])
    # relative standard error of a mean of squared normals: sqrt(2 / reps) = 4 %
    assert np.all(np.abs(emp / want - 1.0) < 4 * math.sqrt(2.0 / reps)), emp / want
    # and the ds-unknown bound is well above the ds-known one here (the test has teeth)
    assert np.max(res.var_b[-1] / pb.known_bound(info, t, q).var_b[-1]) > 1.5


def test_cli_prints_every_figure_and_refuses_bad_arguments(
        capsys: pytest.CaptureFixture[str]) -> None:
    rc = pb.main([str(SCEN / "platform.toml"), "--seeds", "0", "--duration", "300",
                  "--walk", "scenario,noise:0.01"])
    out = capsys.readouterr().out
    assert rc == 0
    for want in ("bound-allowed, ds unknown", "bound-allowed, ds known", "IGMSR with the model",
                 "oracle filter", "walk 'noise:0.01'", "bound on the site offset",
                 "drawn from the bound's model", "linearisation of H ds"):
        assert want in out, want
    for bad in (["--walk", "brownian"], ["--walk", "noise:-1"], ["--site-prior", "0"],
                ["--param", "platform_min_samples"], ["--draws", "0"]):
        with pytest.raises(SystemExit) as ex:
            pb.main([str(SCEN / "platform.toml"), "--seeds", "0", *bad])
        assert ex.value.code == 2, bad


def test_drift_as_walk_reads_a_walk_as_its_intensity_and_a_ramp_as_growing() -> None:
    t = np.arange(0.0, 200_000.0, 0.5)
    noise = np.array([100.0, 0.01, 0.02])
    rng = np.random.default_rng(3)
    f_true = np.array([0.01, 0.02, 0.005])
    walk = np.cumsum(rng.normal(0.0, 1.0, (t.size, 3)) * f_true * noise * math.sqrt(0.5), axis=0)
    got = pb.drift_as_walk(t, walk, noise)
    for lag, f in got.items():
        assert np.allclose(f, f_true, rtol=0.1), (lag, f)
    ramp = np.outer(t, [1.0, 1e-4, 2e-4])
    g = pb.drift_as_walk(t, ramp, noise)
    assert np.allclose(g[300.0] / g[100.0], math.sqrt(3.0), rtol=1e-9)


def test_a_proper_bias_prior_only_lowers_the_bound_and_a_wide_one_is_diffuse() -> None:
    info, h, t = _random_problem(np.random.default_rng(6), 80)
    q = np.array([4.0, 1e-9, 3e-9])
    diffuse = pb.joint_bound(info, h, t, q, 300.0).var_b
    wide = pb.joint_bound(info, h, t, q, 300.0, b_prior=np.array([1e7, 1e3, 1e3])).var_b
    tight = pb.joint_bound(info, h, t, q, 300.0, b_prior=np.array([50.0, 0.01, 0.01])).var_b
    assert np.allclose(wide, diffuse, rtol=1e-6)
    assert np.all(tight <= diffuse * (1 + 1e-12)) and np.any(tight < 0.9 * diffuse)
    # the first pair: the prior and the pair's information add (ds known)
    k0 = pb.known_bound(info[:1], t[:1], q, b_prior=np.array([50.0, 0.01, 0.01])).var_b[0]
    want = np.diag(np.linalg.inv(info[0] + np.diag(1.0 / np.array([50.0, 0.01, 0.01]) ** 2)))
    assert np.allclose(k0, want, rtol=1e-9)
