"""radsim.crb: the Cramer-Rao bounds against closed forms and Monte Carlo.

- co-located radars: the per-pair information is (R_j + R_0)^-1, so the bound
  with N pairs is (sigma_j^2 + sigma_0^2) / N per axis;
- a wide baseline (where the parallax T = A_j A_0^-1 is far from I): the
  covariance of exact bias samples (the library's rr_bias_sample) equals the
  inverse of the per-pair information, and a Monte Carlo of least squares on a
  constant bias reaches the bound (weighted LS) or stays above it (the
  library's plain LS, the mean of the window);
- the random-walk posterior bound equals a scalar Kalman filter's variance
  (exact for a linear Gaussian model), and reduces to the summed information
  without process noise.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from radsim import core, crb

DEG = math.pi / 180
SIG = np.array([100.0, 0.3 * DEG, 0.3 * DEG])


def sph(d: np.ndarray) -> np.ndarray:
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    r = np.sqrt(x * x + y * y + z * z)
    return np.stack([r, np.mod(np.arctan2(x, y), 2 * np.pi), np.arcsin(z / r)], axis=-1)


def cart(m: np.ndarray) -> np.ndarray:
    r, az, el = m[..., 0], m[..., 1], m[..., 2]
    return np.stack([r * np.sin(az) * np.cos(el), r * np.cos(az) * np.cos(el), r * np.sin(el)],
                    axis=-1)


def exact_sample(s_j: np.ndarray, m_j: np.ndarray, s_0: np.ndarray, m_0: np.ndarray
                 ) -> np.ndarray:
    """d = m_j - sph_j(x_0): the main radar's point in radar j's coordinates."""
    d = m_j - sph(s_0 + cart(m_0) - s_j)
    d[..., 1] = (d[..., 1] + np.pi) % (2 * np.pi) - np.pi
    return d


def track(n: int) -> np.ndarray:
    """A target crossing at 1000 m height, 6..12 km out."""
    u = np.linspace(0.0, 1.0, n)
    return np.stack([-6000 + 12000 * u, 8000 + 1500 * np.sin(3 * u), 1000 + 0 * u], axis=1)


def test_jacobian_matches_finite_differences() -> None:
    rng = np.random.default_rng(3)
    d = rng.uniform(-20000, 20000, size=(20, 3))
    d[:, 2] = np.abs(d[:, 2]) * 0.2 + 100
    a = crb.sph_jacobian(d)
    h = 1e-3
    for c in range(3):
        e = np.zeros(3)
        e[c] = h
        fd = (sph(d + e) - sph(d - e)) / (2 * h)
        fd[:, 1] = ((sph(d + e)[:, 1] - sph(d - e)[:, 1] + np.pi) % (2 * np.pi) - np.pi) / (2 * h)
        np.testing.assert_allclose(a[:, :, c], fd, rtol=1e-6, atol=1e-12)


def test_co_located_radars_bound_is_sigma_sum_over_n() -> None:
    p = track(300)
    s = np.array([10.0, 10.0, 4.0])
    sig_0 = np.array([50.0, 0.2 * DEG, 0.5 * DEG])
    info = crb.pair_information(s, s, p, SIG, sig_0)
    want_per_pair = SIG ** 2 + sig_0 ** 2
    cov = np.linalg.inv(info)
    sd = np.sqrt(want_per_pair)
    np.testing.assert_allclose(cov / np.outer(sd, sd), np.broadcast_to(np.eye(3), (300, 3, 3)),
                               rtol=0, atol=1e-9)
    k = np.arange(1, 301)[:, None]
    np.testing.assert_allclose(crb.full_history_bound(info), want_per_pair / k, rtol=1e-9)
    w = 64
    np.testing.assert_allclose(crb.window_bound(info, w), want_per_pair / np.minimum(k, w),
                               rtol=1e-9)


def test_wide_baseline_information_is_the_exact_sample_covariance() -> None:
    """8 km baseline at 6..12 km range: T is far from I, so the simple
    (R_j + R_0)^-1 would be wrong; the exact samples' covariance must match
    the Schur-complement information. The samples are the library's."""
    s_j, s_0 = np.array([0.0, 0.0, 10.0]), np.array([8000.0, 0.0, 20.0])
    p = np.array([2000.0, 9000.0, 1000.0])
    info = crb.pair_information(s_j, s_0, p[None], SIG, SIG)[0]
    simple = np.diag(1.0 / (2 * SIG ** 2))
    assert not np.allclose(info, simple, rtol=0.2)  # the geometry matters here
    rng = np.random.default_rng(11)
    n = 4000
    m_j = sph(p - s_j) + rng.normal(size=(n, 3)) * SIG
    m_0 = sph(p - s_0) + rng.normal(size=(n, 3)) * SIG
    d = np.array([core.bias_sample(s_j, m_j[i], s_0, m_0[i]) for i in range(n)])
    np.testing.assert_allclose(d[:50], exact_sample(s_j, m_j[:50], s_0, m_0[:50]),
                               rtol=1e-7, atol=1e-9)
    cov = np.cov(d.T)
    want = np.linalg.inv(info)
    sd = np.sqrt(np.diag(want))
    # correlations and variances within Monte Carlo error (n = 4000: ~2.2 % on a variance)
    np.testing.assert_allclose(cov / np.outer(sd, sd), want / np.outer(sd, sd), atol=0.08)


def test_least_squares_monte_carlo_reaches_the_bound_on_a_constant_bias() -> None:
    s_j, s_0 = np.array([0.0, 0.0, 10.0]), np.array([8000.0, 0.0, 20.0])
    n_pairs, runs = 40, 1500
    p = track(n_pairs)
    bias = np.array([300.0, 1.0 * DEG, 0.6 * DEG])  # radar j's; the main radar unbiased
    info = crb.pair_information(s_j, s_0, p, SIG, SIG)
    bound = crb.full_history_bound(info)[-1]
    rng = np.random.default_rng(5)
    m_j = sph(p - s_j)[None] + bias + rng.normal(size=(runs, n_pairs, 3)) * SIG
    m_0 = sph(p - s_0)[None] + rng.normal(size=(runs, n_pairs, 3)) * SIG
    d = exact_sample(s_j, m_j, s_0, m_0)
    # weighted LS with the per-pair information: efficient, reaches the bound
    j_sum = info.sum(axis=0)
    gls = np.linalg.solve(j_sum, np.einsum("kab,rkb->ra", info, d).T).T
    var_gls = gls.var(axis=0, ddof=1)
    np.testing.assert_allclose(var_gls, bound, rtol=0.15)
    np.testing.assert_allclose(gls.mean(axis=0), bias, atol=float(np.sqrt(bound.max())))
    # the library's LS estimator (the window mean), on the same samples
    ls = np.empty((runs, 3))
    noise = tuple(float(v) for v in np.sqrt(2) * SIG)
    for r in range(runs):
        est = core.Estimator("ls", noise, window=n_pairs)
        for k in range(n_pairs):
            assert est.push(tuple(d[r, k]), k * 1_000_000) == core.RR_OK
        v = est.get()
        assert v is not None
        ls[r] = v.value
    np.testing.assert_allclose(ls[:5], d[:5].mean(axis=1), rtol=1e-9)
    var_ls = ls.var(axis=0, ddof=1)
    want_ls = np.diagonal(np.linalg.inv(info), axis1=1, axis2=2).sum(axis=0) / n_pairs ** 2
    np.testing.assert_allclose(var_ls, want_ls, rtol=0.15)
    assert np.all(var_ls >= bound * 0.85)


def test_posterior_bound_is_the_kalman_variance_for_a_random_walk() -> None:
    rng = np.random.default_rng(2)
    n = 200
    t = np.cumsum(rng.uniform(0.5, 3.0, n))
    per_pair = SIG ** 2 * 2
    info = np.broadcast_to(np.diag(1 / per_pair), (n, 3, 3)).copy()
    q = np.array([4.0, 0.0, (0.002 * DEG) ** 2])
    got = crb.pcrb(info, t, q)
    # scalar Kalman filter per axis, diffuse prior
    want = np.empty((n, 3))
    p = np.full(3, np.inf)
    for k in range(n):
        if k:
            p = p + q * (t[k] - t[k - 1])
        p = 1.0 / (1.0 / p + 1.0 / per_pair)
        want[k] = p
    np.testing.assert_allclose(got, want, rtol=1e-9)
    np.testing.assert_allclose(crb.pcrb(info, t, np.zeros(3)), crb.full_history_bound(info),
                               rtol=1e-9)
    # window version: everything when the window covers it all, summed info without q
    np.testing.assert_allclose(crb.window_pcrb(info, t, q, n + 5), got, rtol=1e-9)
    np.testing.assert_allclose(crb.window_pcrb(info, t, np.zeros(3), 30),
                               crb.window_bound(info, 30), rtol=1e-9)
    # with process noise, the window bound is above both the full bound and the
    # window bound of a constant bias
    wq = crb.window_pcrb(info, t, q, 30)
    assert np.all(wq[:, 0] >= got[:, 0] * (1 - 1e-12))
    assert np.all(wq[:, 0] >= crb.window_bound(info, 30)[:, 0] * (1 - 1e-12))


def test_on_grid_holds_and_diffuses() -> None:
    t_pairs = np.array([1.0, 2.0, 4.0])
    var = np.array([[9.0, 1, 1], [4.0, 1, 1], [1.0, 1, 1]])
    grid = np.array([0.0, 1.0, 3.0, 5.0])
    got = crb.on_grid(t_pairs, var, grid, q=np.array([0.5, 0, 0]))
    assert np.isinf(got[0]).all()
    assert got[1:, 0] == pytest.approx([9.0, 4.0 + 0.5, 1.0 + 0.5])
