"""Cramer-Rao bounds on the relative bias (derivation: docs/metrics.md, section 5).

Per paired sample k, radar j and the main radar 0 measure one target at the
same time: m_i = sph(p - s_i) + b_i + n_i, n_i ~ N(0, R_i), R_i diagonal. The
target position p is a nuisance parameter; only the relative bias
beta = b_j - b_0 is identifiable (b_0 alone is absorbed by p). Linearised at the
true geometry, with A_i = d sph(p - s_i) / dp, the Fisher information on beta
after eliminating p (Schur complement) is

    I_k = (R_j + T_k R_0 T_k^T)^-1,     T_k = A_j A_0^-1,

the inverse covariance of an exact bias sample (the main radar's noise carried
into radar j's spherical coordinates, plus radar j's own). For co-located
radars T = I and I_k = (R_j + R_0)^-1: the sample noise.

Bounds (3 x 3, on the variance of an unbiased estimator of beta):
  - constant bias: (sum_k I_k)^-1 over the pairs used (window: the newest W;
    full history: all so far);
  - random-walk bias with intensity Q (per second): the posterior CRB
    recursion (Tichavsky, Muravchik and Nehorai 1998) for a random walk
    x_k = x_{k-1} + w, w ~ N(0, Q dt), observed through I_k:
        P_k^- = J_{k-1}^-1 + Q (t_k - t_{k-1}),   J_k = (P_k^-)^-1 + I_k,
    from a diffuse prior (J_1 = I_1). With Q = 0 it is the summed information.

Everything here is NumPy on arrays; nothing calls the C library.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FloatArray = np.ndarray


def sph_jacobian(d: FloatArray) -> FloatArray:
    """d (r, az, el) / d p for offsets d = p - s of shape (n, 3): (n, 3, 3).
    Azimuth clockwise from north (atan2(x, y)), elevation atan2(z, rho)."""
    d = np.atleast_2d(np.asarray(d, dtype=float))
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    rho2 = x * x + y * y
    rho = np.sqrt(rho2)
    r2 = rho2 + z * z
    r = np.sqrt(r2)
    a = np.empty((d.shape[0], 3, 3))
    a[:, 0, 0], a[:, 0, 1], a[:, 0, 2] = x / r, y / r, z / r
    a[:, 1, 0], a[:, 1, 1], a[:, 1, 2] = y / rho2, -x / rho2, 0.0
    a[:, 2, 0] = -x * z / (r2 * rho)
    a[:, 2, 1] = -y * z / (r2 * rho)
    a[:, 2, 2] = rho / r2
    return a


def pair_information(site_j: FloatArray, site_0: FloatArray, p: FloatArray,
                     sigma_j: FloatArray, sigma_0: FloatArray) -> FloatArray:
    """Fisher information on the relative bias of one pair per row of p
    (true target positions, (n, 3), ENU m), for radar j at site_j and the main
    radar at site_0 with 1-sigma noises sigma (m, rad, rad): (n, 3, 3) in
    (1/m^2, 1/rad^2) units."""
    p = np.atleast_2d(np.asarray(p, dtype=float))
    a_j = sph_jacobian(p - np.asarray(site_j, dtype=float))
    a_0 = sph_jacobian(p - np.asarray(site_0, dtype=float))
    t = a_j @ np.linalg.inv(a_0)
    r_j = np.diag(np.asarray(sigma_j, dtype=float) ** 2)
    r_0 = np.diag(np.asarray(sigma_0, dtype=float) ** 2)
    cov = r_j[None] + t @ r_0[None] @ np.swapaxes(t, 1, 2)
    return np.asarray(np.linalg.inv(cov))


def _inv_diag(j: FloatArray) -> FloatArray:
    """Diagonal of the inverse of each (n, 3, 3) information matrix; +inf
    where it is singular (no information yet)."""
    out = np.full((j.shape[0], 3), np.inf)
    det = np.linalg.det(j)
    ok = np.isfinite(det) & (np.abs(det) > 0)
    if ok.any():
        out[ok] = np.diagonal(np.linalg.inv(j[ok]), axis1=1, axis2=2)
    return out


def full_history_bound(info: FloatArray) -> FloatArray:
    """Constant bias, all pairs so far: diag((sum_{i<=k} I_i)^-1) after each
    pair k, (n, 3) variances."""
    return _inv_diag(np.cumsum(info, axis=0))


def window_bound(info: FloatArray, window: int) -> FloatArray:
    """Constant bias, the newest min(W, k) pairs: diag((sum I)^-1) after each
    pair k, (n, 3) variances."""
    if window < 1:
        raise ValueError("window must be >= 1")
    c = np.cumsum(info, axis=0)
    s = c.copy()
    s[window:] -= c[:-window]
    return _inv_diag(s)


def pcrb(info: FloatArray, t_s: FloatArray, q: FloatArray) -> FloatArray:
    """Posterior CRB of a random-walk bias (per-axis intensity q, unit^2 per
    second) from all pairs so far, diffuse prior: (n, 3) variances after each
    pair. q = 0 gives full_history_bound."""
    q = np.asarray(q, dtype=float)
    n = info.shape[0]
    out = np.empty((n, 3))
    jm: FloatArray | None = None
    for k in range(n):
        if jm is None:
            jm = info[k].copy()
        else:
            dt = max(0.0, float(t_s[k] - t_s[k - 1]))
            jm = np.linalg.inv(np.linalg.inv(jm) + np.diag(q * dt)) + info[k]
        out[k] = _inv_diag(jm[None])[0]
    return out


def window_pcrb(info: FloatArray, t_s: FloatArray, q: FloatArray, window: int) -> FloatArray:
    """Posterior CRB of a random-walk bias using only the newest min(W, k)
    pairs, diffuse prior at the window's first pair: (n, 3) variances. The
    recursion runs for all end points at once (W batched steps)."""
    q = np.asarray(q, dtype=float)
    n = info.shape[0]
    if window < 1:
        raise ValueError("window must be >= 1")
    out = np.empty((n, 3))
    ends = np.arange(n)
    starts = np.maximum(0, ends - window + 1)
    # J for every end point, accumulated from its start forward
    jm = info[starts].copy()
    for step in range(1, window):
        k = starts + step
        live = k <= ends
        if not live.any():
            break
        kk = k[live]
        dt = np.maximum(0.0, t_s[kk] - t_s[kk - 1])
        p = np.linalg.inv(jm[live]) + dt[:, None, None] * np.diag(q)[None]
        jm[live] = np.linalg.inv(p) + info[kk]
    out[:] = _inv_diag(jm)
    return out


def on_grid(t_pairs_s: FloatArray, var_pairs: FloatArray, t_grid_s: FloatArray,
            q: FloatArray | None = None) -> FloatArray:
    """A bound known after each pair, held on a grid of times: the bound of the
    newest pair at or before each grid time (+inf before the first), plus
    q (t - t_k) for a random walk that keeps diffusing since that pair."""
    idx = np.searchsorted(t_pairs_s, t_grid_s, side="right") - 1
    out = np.full((t_grid_s.size, 3), np.inf)
    ok = idx >= 0
    out[ok] = var_pairs[idx[ok]]
    if q is not None and np.any(np.asarray(q) > 0):
        dt = np.where(ok, t_grid_s - t_pairs_s[np.maximum(idx, 0)], 0.0)
        out[ok] += dt[ok, None] * np.asarray(q, dtype=float)[None]
    return out


@dataclass
class Bounds:
    """The bounds of one registered radar on the truth grid: (n_grid, 3) variances."""

    window: FloatArray  # the newest W pairs (W = the reference window)
    full: FloatArray    # every pair so far
    window_size: int
    random_walk: FloatArray  # per-axis random-walk intensity of the relative bias used (unit^2/s)
    steady: FloatArray  # the window bound, held at its value when the first W pairs are in
                        # for the earlier grid times (the band of a convergence time)


def bounds_for(info: FloatArray, t_pairs_s: FloatArray, t_grid_s: FloatArray, window: int,
               q: FloatArray) -> Bounds:
    """Window and full-history bounds on a grid: summed information for the
    axes without a random walk, the posterior recursion where q > 0."""
    q = np.asarray(q, dtype=float)
    if info.shape[0] == 0:
        inf = np.full((t_grid_s.size, 3), np.inf)
        return Bounds(inf, inf.copy(), window, q, inf.copy())
    if np.any(q > 0):
        w = window_pcrb(info, t_pairs_s, q, window)
        f = pcrb(info, t_pairs_s, q)
    else:
        w = window_bound(info, window)
        f = full_history_bound(info)
    wg = on_grid(t_pairs_s, w, t_grid_s, q)
    k_full = min(window, info.shape[0]) - 1
    steady = wg.copy()
    early = t_grid_s < t_pairs_s[k_full]
    steady[early] = w[k_full]
    return Bounds(wg, on_grid(t_pairs_s, f, t_grid_s, q), window, q, steady)
