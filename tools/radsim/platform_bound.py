"""A causal (filtering) Bayesian Cramer-Rao bound on the relative bias when
the relative site offset is unknown, and the registration accuracy that bound
allows (issue 13; docs/extended-model.md, section 10).

Model (the linearisation of docs/metrics.md section 4-5, extended by the site
offset of docs/extended-model.md section 3). Per pair k, after the target
position is eliminated (Schur complement, crb.pair_information), the plain
bias sample of radar j against the main radar is, to first order,

    d_k = b(t_k) + H_k ds + e_k,    e_k ~ N(0, I_k^-1),
    H_k = d sph(p_k - s_j - ds) / d ds = -A_j(p_k - s_j)   (3 x 3),

at the TRUE geometry (true sites, true target position p_k); A_j is
crb.sph_jacobian, and H_k is the site block of the core's sensitivity
(rr_platform_model at zero tilt; tests/python/test_platform_bound.py checks it
against the core and against finite differences of radsim.geometry).

State x = [b_r, b_az, b_el, ds_x, ds_y, ds_z]:
  - b: a random walk, per-axis intensity q (unit^2 / s), diffuse at the start
    (the prior of crb.pcrb);
  - ds: constant, prior N(0, sigma_ds^2 I) (the core's prior_site_m, 300 m).
The model is linear and Gaussian, so its Bayesian information J_k (the
posterior CRB recursion of Tichavsky et al. 1998) is the inverse covariance of
the Kalman filter over x, here run in information form so that the diffuse
start is exact:

    predict:  J^- = J - J_{:,W} (J_{W,W} + (Q_W dt)^-1)^-1 J_{W,:}
              (W: the b axes with q > 0; Woodbury's form of (J^-1 + Q dt)^-1,
              valid for a singular J)
    update:   J = J^- + G_k^T I_k G_k,    G_k = [I_3, H_k].

diag(J_k^-1)[b] is the bound on the variance of b at t_k of ANY causal
estimator (using only the pairs up to t_k), averaged over the prior; with ds
known (no ds states) it is exactly crb.pcrb (crb.full_history_bound for q = 0).
It is held on the truth grid like the existing bounds (crb.on_grid: plus
q (t - t_k) since the newest pair).

Accuracy allowed by a variance: for e ~ N(0, s^2) and a true bias b,
E[max(0, 100 (1 - |e| / |b|))] = 100 (erf(u / sqrt 2) - sqrt(2 / pi) (1 - exp(-u^2 / 2)) / u),
u = |b| / s, averaged over the grid times the accuracy metric averages
(docs/metrics.md section 3: from the first full window, |b| >= the detection
noise). It is the expected accuracy of an estimator whose error is zero-mean
Gaussian at the bound: a reference, not a theorem for every error
distribution (the accuracy is not a function of the variance alone; at one
fixed offset even the optimal estimator's error has a mean).

Beside the bound, radar_bound runs the bound's own filter (its posterior mean)
on the engine's plain samples: with ds unknown, with ds known (the samples
corrected by the true offset) and as the oracle of the q = 0 bound (the drift
law known up to a constant), the oracle also on samples drawn from the
bound's model at the same pairs. They use the true geometry, which no real
estimator has: they say what the model leaves out, not what is implementable.

The bound leaves out what the existing one leaves out (metrics.md section 5)
and the tilt and clock parameters (platform.toml has neither).

    python -m radsim.platform_bound scenarios/platform.toml --seeds 0..3
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from . import crb, metrics

FloatArray = np.ndarray

__all__ = ["CORE_SITE_PRIOR_M", "CORE_WALK_FRACTION", "site_jacobian", "FilterBound",
           "joint_bound", "known_bound", "accuracy_from_variance", "bound_accuracy",
           "RadarBound", "radar_bound", "SeedBound", "evaluate_seed", "main"]

# The core's defaults (src/platform.c, rr_platform_config_default): the prior
# sigma of each site-offset component, and the bias random walk its filter
# assumes, as a fraction of the sample noise per sqrt(s).
CORE_SITE_PRIOR_M = 300.0
CORE_WALK_FRACTION = 0.01


def site_jacobian(site_j: FloatArray, p: FloatArray) -> FloatArray:
    """d sample / d ds for pairs at true target positions p ((n, 3), ENU m)
    seen from radar j's true site s_j: (n, 3, 3) in (m/m, rad/m, rad/m).
    The plain sample is m_j - sph(q - s_j) with m_j = sph(p - s_j - ds) + b,
    so d(0) = b + sph(p - s_j - ds) - sph(p - s_j) = b - A_j(p - s_j) ds to
    first order: the Jacobian is -A_j (crb.sph_jacobian), the core's site
    sensitivity dg/d ds at zero tilt (docs/extended-model.md section 3)."""
    p = np.atleast_2d(np.asarray(p, dtype=float))
    return np.asarray(-crb.sph_jacobian(p - np.asarray(site_j, dtype=float)))


@dataclass
class FilterBound:
    """The bound after each pair: variances of b ((n, 3)) and of the
    nuisance parameters ((n, m); m = 0 when they are known)."""

    var_b: FloatArray
    var_nuisance: FloatArray
    mean: FloatArray | None = None  # (n, 3 + m) the filter's estimate, when given samples


def joint_bound(info: FloatArray, h: FloatArray | None, t_s: FloatArray, q: FloatArray,
                prior_sigma: FloatArray | float | None,
                samples: FloatArray | None = None,
                b_prior: FloatArray | None = None) -> FilterBound:
    """The information filter over [b, theta]: b a random walk of per-axis
    intensity q (unit^2 / s, 0 = constant) from a diffuse start, theta
    constant with prior N(0, diag(prior_sigma^2)), observed per pair k
    through d_k = b + h_k theta + e_k, e_k ~ N(0, info_k^-1).

    info: (n, 3, 3) pair information (crb.pair_information); h: (n, 3, m)
    nuisance Jacobians, or None for theta known (then it is crb.pcrb);
    t_s: (n,) pair times (s, non-decreasing). Cost O(n (3 + m)^3).
    b_prior: the 1-sigma of b at the start (3,), None for a diffuse start.
    With samples ((n, 3), the d_k), the filter's estimate (the posterior mean
    of this linear Gaussian model, theta's prior mean 0) after each pair too.

    Internally every state is scaled (b by the sample sigma, theta by its
    prior sigma), so a prior sigma -> 0 and metres beside radians stay well
    conditioned. Raises ValueError on inconsistent shapes or a negative q or
    prior."""
    info = np.asarray(info, dtype=float)
    t_s = np.asarray(t_s, dtype=float)
    q = np.asarray(q, dtype=float).reshape(3)
    n = info.shape[0]
    if info.shape[1:] != (3, 3) or t_s.shape != (n,):
        raise ValueError("info must be (n, 3, 3) and t_s (n,)")
    if np.any(q < 0) or not np.all(np.isfinite(q)):
        raise ValueError("q must be finite and >= 0")
    m = 0 if h is None else int(np.asarray(h).shape[2])
    if h is not None:
        h = np.asarray(h, dtype=float)
        if h.shape != (n, 3, m):
            raise ValueError("h must be (n, 3, m)")
        sig = np.broadcast_to(np.asarray(prior_sigma, dtype=float), (m,)).copy()
        if np.any(sig < 0) or not np.all(np.isfinite(sig)):
            raise ValueError("prior_sigma must be finite and >= 0")
    else:
        sig = np.zeros(0)
    if samples is not None:
        samples = np.asarray(samples, dtype=float)
        if samples.shape != (n, 3):
            raise ValueError("samples must be (n, 3)")
    var_b = np.full((n, 3), np.inf)
    var_t = np.full((n, m), np.inf)
    mean = None if samples is None else np.full((n, 3 + m), np.nan)
    if n == 0:
        return FilterBound(var_b, var_t, mean)
    d = 3 + m
    diag0 = np.diagonal(info, axis1=1, axis2=2)
    b_scale = 1.0 / np.sqrt(np.mean(diag0, axis=0))       # a typical sample sigma per axis
    walk = np.flatnonzero(q > 0)
    jm = np.zeros((d, d))
    jm[3:, 3:] = np.eye(m)                                # theta's prior, scaled: N(0, 1)
    if b_prior is not None:
        bp = np.asarray(b_prior, dtype=float).reshape(3)
        if np.any(bp <= 0) or not np.all(np.isfinite(bp)):
            raise ValueError("b_prior must be finite and > 0")
        jm[:3, :3] = np.diag(b_scale ** 2 / bp ** 2)
    yv = np.zeros(d)                                      # information vector J x (scaled)
    scale = np.sqrt(np.concatenate([b_scale ** 2, sig ** 2]))
    gs = np.zeros((3, d))
    gs[:, :3] = np.diag(b_scale)
    scale2 = np.concatenate([b_scale ** 2, sig ** 2])
    for k in range(n):
        if k > 0 and walk.size:
            dt = float(t_s[k] - t_s[k - 1])
            if dt > 0:
                qinv = np.diag(b_scale[walk] ** 2 / (q[walk] * dt))
                jw = jm[:, walk]
                mw = jm[np.ix_(walk, walk)] + qinv
                yv = yv - jw @ np.linalg.solve(mw, yv[walk])
                jm = jm - jw @ np.linalg.solve(mw, jw.T)
                jm = 0.5 * (jm + jm.T)
        if m:
            assert h is not None
            gs[:, 3:] = h[k] * sig[None, :]
        jm = jm + gs.T @ info[k] @ gs
        if samples is not None:
            yv = yv + gs.T @ (info[k] @ samples[k])
        try:
            pinv = np.linalg.inv(jm)
        except np.linalg.LinAlgError:
            continue
        pv = np.diagonal(pinv) * scale2
        var_b[k] = pv[:3]
        var_t[k] = pv[3:]
        if mean is not None:
            mean[k] = (pinv @ yv) * scale
    return FilterBound(var_b, var_t, mean)


def known_bound(info: FloatArray, t_s: FloatArray, q: FloatArray,
                b_prior: FloatArray | None = None) -> FilterBound:
    """The same filter with the nuisance parameters known (b only)."""
    return joint_bound(info, None, t_s, q, None, None, b_prior)


def accuracy_from_variance(b: FloatArray, var: FloatArray) -> FloatArray:
    """E[max(0, 100 (1 - |e| / |b|))] for e ~ N(0, var), elementwise, percent.
    100 where var = 0 (and b != 0), 0 where var = inf or b = 0."""
    b = np.abs(np.asarray(b, dtype=float))
    var = np.asarray(var, dtype=float)
    b, var = np.broadcast_arrays(b, var)
    out = np.zeros(b.shape)
    sd = np.sqrt(np.where(np.isfinite(var), np.maximum(var, 0.0), np.inf))
    exact = (sd == 0) & (b > 0)
    out[exact] = 100.0
    gen = (sd > 0) & np.isfinite(sd) & (b > 0)
    u = b[gen] / sd[gen]
    erf = np.frompyfunc(math.erf, 1, 1)
    term = np.asarray(erf(u / math.sqrt(2.0)), dtype=float) \
        - math.sqrt(2.0 / math.pi) * (-np.expm1(-0.5 * u * u)) / u
    out[gen] = 100.0 * np.maximum(term, 0.0)
    return out


def bound_accuracy(truth: FloatArray, var: FloatArray, threshold: Sequence[float],
                   mask: np.ndarray | None = None) -> FloatArray:
    """The accuracy a variance allows, averaged as metrics.accuracy averages:
    over the steps in mask where |b| >= threshold (and |b| > 0). (3,), NaN
    for an axis with no such step."""
    truth = np.asarray(truth, dtype=float).reshape(-1, 3)
    var = np.asarray(var, dtype=float).reshape(-1, 3)
    m = np.ones(truth.shape[0], bool) if mask is None else np.asarray(mask, dtype=bool)
    thr = np.asarray(threshold, dtype=float)
    out = np.full(3, np.nan)
    for a in range(3):
        bb = truth[:, a]
        sel = m & (np.abs(bb) >= thr[a]) & (np.abs(bb) > 0)
        if sel.any():
            out[a] = float(np.mean(accuracy_from_variance(bb[sel], var[sel, a])))
    return out


# --------------------------------------------------------------------------
# On a simulated run
# --------------------------------------------------------------------------


@dataclass
class RadarBound:
    """One registered radar of one run: the bounds on the truth grid and the
    accuracies they allow (from the first full window), beside IGMSR's."""

    radar: int
    t_s: FloatArray                   # truth grid, s from mission start
    var_unknown: FloatArray           # (n_grid, 3): ds unknown
    var_known: FloatArray             # (n_grid, 3): ds known
    var_site: FloatArray              # (n_grid, 3): bound on ds itself
    t_full_s: float                   # scoring starts here (IGMSR's first full window)
    acc_unknown: FloatArray           # (3,) %
    acc_known: FloatArray             # (3,) %
    achieved: FloatArray | None       # (3,) % IGMSR with the model (radsim's metric)
    segments: list[tuple[float, float, FloatArray, FloatArray, FloatArray | None]] = \
        field(default_factory=list)   # (from s, to s, unknown, known, achieved)
    crb_check: float = math.nan       # max relative difference of var_known and crb's full bound
    site_error_sd: dict[float, FloatArray] = field(default_factory=dict)  # time -> (3,) m
    walk_q: FloatArray | None = None  # (3,) the bias random walk used (unit^2 / s)
    kalman: FloatArray | None = None  # (3,) % the bound's own filter run on the plain samples
    kalman_segments: list[FloatArray] = field(default_factory=list)
    kalman_known: FloatArray | None = None  # (3,) % the same with ds known (samples corrected)
    oracle: FloatArray | None = None  # (3,) % drift law known up to a constant, ds unknown
    drift_f: dict[float, FloatArray] = field(default_factory=dict)  # lag s -> (3,) matched F
    oracle_synthetic: FloatArray | None = None  # (3,) % the oracle on samples from the model
    oracle_synthetic_draws: FloatArray | None = None  # (draws, 3) % each draw's
    residual_mean: FloatArray | None = None     # (3,) real samples minus the model, whitened
    residual_sd: FloatArray | None = None       # (3,)
    linearisation_rms: FloatArray | None = None  # (3,) exact minus H ds, in sample sigmas


def radar_bound(run: Any, rid: int, samples: Any, q: FloatArray, site_prior_m: float,
                t_full_s: float, est_grid: FloatArray | None = None,
                achieved: FloatArray | None = None,
                segments_s: Sequence[float] = (), site_times_s: Sequence[float] = (),
                plain: Any = None, b_prior: FloatArray | None = None,
                rng_seed: int = 0, synthetic_draws: int = 4) -> RadarBound:
    """The bounds of radar rid at the true geometry of its pairs (`samples`,
    radsim.runs.Samples) and the accuracies they allow from t_full_s on;
    est_grid (IGMSR's estimate on the truth grid) gives the achieved accuracy
    per segment (boundaries segments_s, s from mission start). With `plain`
    (the engine's samples with the model off, d(0)), the bound's own filter
    is also run on them and scored: an estimator that attains the bound in
    the linear Gaussian model, here facing the scenario's real bias laws
    (its Jacobians and noise at the true geometry: an oracle's geometry, not
    an implementable estimator's)."""
    from .scoring import pair_positions

    pos, ok = pair_positions(run, samples)
    s_j = np.asarray(run.radar(rid)["site_true_m"], dtype=float)
    s_0 = np.asarray(run.radar(run.main)["site_true_m"], dtype=float)
    t_grid = run.t_s()
    if not ok.any():
        inf = np.full((t_grid.size, 3), np.inf)
        nan = np.full(3, np.nan)
        return RadarBound(rid, t_grid, inf, inf.copy(), inf.copy(), t_full_s, nan, nan.copy(),
                          achieved)
    p = pos[ok]
    info = crb.pair_information(s_j, s_0, p, run.sigma(rid), run.sigma(run.main))
    h = site_jacobian(s_j, p)
    t_pairs = (samples.t_us[ok] - run.start_us) * 1e-6
    unk = joint_bound(info, h, t_pairs, q, site_prior_m, None, b_prior)
    kn = known_bound(info, t_pairs, q, b_prior)
    kn_diffuse = kn if b_prior is None else known_bound(info, t_pairs, q)
    g_unk = crb.on_grid(t_pairs, unk.var_b, t_grid, q)
    g_kn = crb.on_grid(t_pairs, kn.var_b, t_grid, q)
    g_site = crb.on_grid(t_pairs, unk.var_nuisance, t_grid)
    ref = crb.pcrb(info, t_pairs, q) if np.any(q > 0) else crb.full_history_bound(info)
    with np.errstate(invalid="ignore"):
        rel = np.abs(kn_diffuse.var_b - ref) / np.abs(ref)
    check = float(np.nanmax(rel)) if np.isfinite(rel).any() else math.nan
    truth = run.relbias[rid]
    thr = np.maximum(run.sigma(rid), run.sigma(run.main))
    full = t_grid >= t_full_s
    out = RadarBound(rid, t_grid, g_unk, g_kn, g_site, t_full_s,
                     bound_accuracy(truth, g_unk, thr, full),
                     bound_accuracy(truth, g_kn, thr, full), achieved, crb_check=check,
                     walk_q=np.asarray(q, dtype=float))
    t_end = float(t_grid[-1]) if t_grid.size else -math.inf
    edges = [t_full_s] + [float(x) for x in segments_s if t_full_s < float(x) <= t_end] \
        + [math.inf]
    for lo, hi in zip(edges[:-1], edges[1:]):
        seg = full & (t_grid >= lo) & (t_grid < hi)
        a_est = None if est_grid is None else metrics.accuracy(est_grid, truth, thr, seg)
        out.segments.append((lo, hi, bound_accuracy(truth, g_unk, thr, seg),
                             bound_accuracy(truth, g_kn, thr, seg), a_est))
    if plain is not None:
        from .platform_eval import true_parameters

        ppos, pok = pair_positions(run, plain)
        if pok.any():
            pp = ppos[pok]
            pinfo = crb.pair_information(s_j, s_0, pp, run.sigma(rid), run.sigma(run.main))
            ph = site_jacobian(s_j, pp)
            pt = (plain.t_us[pok] - run.start_us) * 1e-6
            kf = joint_bound(pinfo, ph, pt, q, site_prior_m, plain.x[pok], b_prior)
            # ds known: the samples corrected by the true offset (to first order)
            ds_true = np.asarray(true_parameters(run.scenario, rid)[:3], dtype=float)
            kk = joint_bound(pinfo, None, pt, q, None, plain.x[pok] - ph @ ds_true, b_prior)
            # the oracle of the rigorous floor: the drift law known up to a constant
            # (samples minus b(t) - b(t_1)), ds unknown, b constant (q = 0)
            tt = run.t_s()
            drift = np.stack([np.interp(pt, tt, truth[:, a]) for a in range(3)], axis=1)
            drift -= drift[0]
            ko = joint_bound(pinfo, ph, pt, np.zeros(3), site_prior_m, plain.x[pok] - drift,
                             b_prior)
            assert kf.mean is not None and kk.mean is not None and ko.mean is not None
            ko_grid = metrics.hold(plain.t_us[pok], ko.mean[:, :3] + drift, run.t_us)
            out.oracle = metrics.accuracy(ko_grid, truth, thr, full)
            # the same oracle on samples drawn from the bound's model (same pairs, true
            # drift and offset, independent Gaussian noise of covariance info^-1): what
            # the real samples cost beside the model
            b_k = drift + np.stack([np.interp(pt[:1], tt, truth[:, a]) for a in range(3)],
                                   axis=1)
            chol = np.linalg.cholesky(np.linalg.inv(pinfo))
            rng = np.random.default_rng(rng_seed)
            draws = []
            for _ in range(max(1, synthetic_draws)):
                syn = b_k + ph @ ds_true + np.einsum("nij,nj->ni", chol,
                                                     rng.normal(size=pt.shape + (3,)))
                ks = joint_bound(pinfo, ph, pt, np.zeros(3), site_prior_m, syn - drift, b_prior)
                assert ks.mean is not None
                ks_grid = metrics.hold(plain.t_us[pok], ks.mean[:, :3] + drift, run.t_us)
                draws.append(metrics.accuracy(ks_grid, truth, thr, full))
            out.oracle_synthetic_draws = np.array(draws)
            out.oracle_synthetic = np.mean(out.oracle_synthetic_draws, axis=0)
            # the real samples against the model: whitened residual, and the offset's
            # linearisation error, in sample sigmas
            from .geometry import cart_to_sph, wrap_pi

            resid = plain.x[pok] - b_k - ph @ ds_true
            resid[:, 1] = wrap_pi(resid[:, 1])
            white = np.linalg.solve(chol, resid[..., None])[..., 0]
            out.residual_mean = white.mean(axis=0)
            out.residual_sd = white.std(axis=0)
            exact = cart_to_sph(pp - s_j - ds_true) - cart_to_sph(pp - s_j)
            exact[:, 1] = wrap_pi(exact[:, 1])
            sd = np.sqrt(np.diagonal(np.linalg.inv(pinfo), axis1=1, axis2=2))
            out.linearisation_rms = np.sqrt(np.mean(((exact - ph @ ds_true) / sd) ** 2, axis=0))
            grids = [metrics.hold(plain.t_us[pok], f.mean[:, :3], run.t_us) for f in (kf, kk)]
            out.kalman = metrics.accuracy(grids[0], truth, thr, full)
            out.kalman_known = metrics.accuracy(grids[1], truth, thr, full)
            for lo, hi, *_rest in out.segments:
                seg = full & (t_grid >= lo) & (t_grid < hi)
                out.kalman_segments.append(metrics.accuracy(grids[0], truth, thr, seg))
    out.drift_f = drift_as_walk(t_grid, truth, np.hypot(run.sigma(rid), run.sigma(run.main)))
    for ts in site_times_s:
        i = int(np.searchsorted(t_grid, float(ts), side="right")) - 1
        if i >= 0:
            out.site_error_sd[float(ts)] = np.sqrt(g_site[i])
    return out


def drift_as_walk(t_s: FloatArray, truth: FloatArray, noise: FloatArray,
                  lags_s: Sequence[float] = (100.0, 300.0)) -> dict[float, FloatArray]:
    """The true bias's drift read as a random walk: per lag tau, the F with
    (F x noise)^2 tau = mean over t of (b(t + tau) - b(t))^2, per axis. A
    random walk gives the same F at every lag; a smooth drift a growing one."""
    out: dict[float, FloatArray] = {}
    t_s = np.asarray(t_s, dtype=float)
    if t_s.size < 2:
        return out
    step = float(np.median(np.diff(t_s)))
    for lag in lags_s:
        k = int(round(float(lag) / step))
        if 0 < k < t_s.size:
            dmean = np.mean((truth[k:] - truth[:-k]) ** 2, axis=0)
            out[float(lag)] = np.sqrt(dmean / (k * step)) / np.asarray(noise, dtype=float)
    return out


@dataclass
class SeedBound:
    seed: int
    radars: dict[int, RadarBound]


def walk_intensity(mode: str, run: Any, rid: int) -> FloatArray:
    """The bias random walk of the bound, per axis (unit^2 / s):
    'scenario': the existing CRB's (metrics.random_walk_intensity), 0 where
    the scenario's laws are deterministic (then b is constant in the bound);
    'core': the core filter's default assumption, (0.01 x sample noise)^2;
    'noise:F': (F x sample noise)^2 for a number F >= 0."""
    from .runs import sample_noise

    if mode == "scenario":
        return np.asarray(metrics.random_walk_intensity(run.scenario, rid), dtype=float)
    if mode == "core":
        mode = f"noise:{CORE_WALK_FRACTION}"
    if mode.startswith("noise:"):
        try:
            f = float(mode[len("noise:"):])
        except ValueError:
            f = -1.0
        if f >= 0 and math.isfinite(f):
            return (f * np.asarray(sample_noise(run, rid), dtype=float)) ** 2
    raise ValueError(f"bad walk {mode!r}: want scenario, core or noise:F (F >= 0)")


def check_walk(mode: str) -> bool:
    """Whether walk_intensity accepts mode (for the CLI's error message)."""
    if mode in ("scenario", "core"):
        return True
    if mode.startswith("noise:"):
        try:
            f = float(mode[len("noise:"):])
        except ValueError:
            return False
        return f >= 0 and math.isfinite(f)
    return False


def evaluate_seed(scenario: Path, seed: int, walks: Sequence[str], site_prior_m: float,
                  groups: dict[str, float] | None = None, segments_s: Sequence[float] = (),
                  site_times_s: Sequence[float] = (), duration_s: float | None = None,
                  pairing: dict[str, float] | None = None,
                  b_prior: FloatArray | None = None, draws: int = 4) -> dict[str, SeedBound]:
    """Simulate one seed, run the pairing engine with the model (groups,
    default the site group only; extra engine keys `pairing`, e.g.
    platform_min_significance) and IGMSR as radsim.platform_eval does, and
    compute the bounds of every registered radar for each random-walk mode
    (the bounds do not depend on the engine's keys: only IGMSR's figure and
    the start of scoring do)."""
    from . import evaluate as ev
    from . import platform_eval as pe
    from .inprocess import pair_samples
    from .codec import dbc_path
    from .montecarlo import cached_codec
    from .scenario import load_scenario, with_overrides
    from .scoring import score_run, warmup_samples
    from .sim import simulate

    params = pe.with_model({}, groups if groups is not None else
                           {"platform_site": 1.0, "platform_tilt": 0.0, "platform_clock": 0.0})
    params[ev.PAIRING].update(pairing or {})
    sc = with_overrides(load_scenario(scenario), seed=seed, duration_s=duration_s)
    path = dbc_path(None)
    run = ev.run_from_sim(simulate(sc, codec=cached_codec(str(path))), path)
    samples, _plat = pe.pair_with_model(run, params)
    series = {rid: ev.run_series(s, ("igmsr",), params, ev.sample_noise(run, rid))
              for rid, s in samples.items()}
    scores = score_run(run, series, samples, params)
    plain = pair_samples(run, {ev.PAIRING: dict(pairing or {})} if pairing else {})
    out: dict[str, SeedBound] = {}
    for mode in walks:
        radars: dict[int, RadarBound] = {}
        for rid, s in samples.items():
            ser = series[rid]["igmsr"]
            warm = warmup_samples("igmsr", params, ev.sample_noise(run, rid))
            idx = np.flatnonzero(ser.count >= warm)
            t_full = (float(ser.t_us[idx[0]] - run.start_us) * 1e-6) if idx.size else math.inf
            est = metrics.hold(ser.t_us, ser.x, run.t_us)
            radars[rid] = radar_bound(run, rid, s, walk_intensity(mode, run, rid), site_prior_m,
                                      t_full, est,
                                      np.asarray(scores[rid]["igmsr"]["accuracy"], dtype=float),
                                      segments_s, site_times_s, plain.get(rid), b_prior,
                                      rng_seed=seed * 1000 + rid, synthetic_draws=draws)
        out[mode] = SeedBound(seed, radars)
    return out


# --------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------


def _fmt(a: FloatArray | None) -> str:
    if a is None:
        return "-"
    return " / ".join("n/a" if not np.isfinite(x) else f"{x:.2f}" for x in a)


def _sd_txt(rows: list[FloatArray | None]) -> str:
    """'; sd over seeds a / b / c' for two or more rows, else ''."""
    ok = [np.asarray(r, dtype=float) for r in rows if r is not None]
    if len(ok) < 2:
        return ""
    return f"; sd over seeds {_fmt(np.std(np.stack(ok), axis=0, ddof=1))}"


def _fmt3(a: FloatArray | None) -> str:
    return "-" if a is None else " / ".join(f"{x:.3f}" for x in a)


def _mean(rows: list[FloatArray | None]) -> FloatArray | None:
    if any(r is None for r in rows) or not rows:
        return None
    a = np.stack([np.asarray(r, dtype=float) for r in rows])
    fin = np.isfinite(a)
    cnt = fin.sum(axis=0)
    tot = np.where(fin, a, 0.0).sum(axis=0)
    return np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)  # mean of the finite values


def report(results: list[dict[str, SeedBound]], walks: Sequence[str], scenario: str,
           site_prior_m: float, b_prior: FloatArray | None = None) -> str:
    """Text: per walk mode and radar, the mean over seeds of the accuracies
    (range / azimuth / elevation %), per segment, and the site bound's sd."""
    lines: list[str] = []
    seeds = [r[walks[0]].seed for r in results]
    for mode in walks:
        per = [r[mode] for r in results]
        lines.append(f"{scenario}: seeds {','.join(str(s) for s in seeds)}; bias random walk "
                     f"'{mode}'; site-offset prior sigma {site_prior_m:g} m; b at the start: "
                     + ("diffuse" if b_prior is None else
                        f"{b_prior[0]:g} m, {math.degrees(b_prior[1]):g} deg, "
                        f"{math.degrees(b_prior[2]):g} deg (1 sigma)"))
        for rid in sorted(per[0].radars):
            rb = [p.radars[rid] for p in per]
            lines.append(f"  radar {rid}: from the first full window (mean "
                         f"{np.mean([x.t_full_s for x in rb]):.0f} s), range / azimuth / "
                         "elevation %")
            wq = rb[0].walk_q
            if wq is not None:
                lines.append(f"    bias random walk (per sqrt s): {math.sqrt(wq[0]):.3g} m, "
                             f"{math.degrees(math.sqrt(wq[1])):.3g} deg, "
                             f"{math.degrees(math.sqrt(wq[2])):.3g} deg")
            for lag in rb[0].drift_f:
                f = _mean([x.drift_f.get(lag) for x in rb])
                lines.append(f"    the true drift as a random walk over {lag:.0f} s: F = "
                             + ("-" if f is None else " / ".join(f"{v:.4f}" for v in f))
                             + " (x sample noise per sqrt s)")
            acc_u = _fmt(_mean([x.acc_unknown for x in rb]))
            acc_k = _fmt(_mean([x.acc_known for x in rb]))
            lines.append(f"    bound-allowed, ds unknown : {acc_u}")
            lines.append(f"    bound-allowed, ds known   : {acc_k}")
            lines.append(f"    IGMSR with the model      : {_fmt(_mean([x.achieved for x in rb]))}"
                         + _sd_txt([x.achieved for x in rb]))
            lines.append(f"    the bound's filter, ds unknown, on the plain samples: "
                         f"{_fmt(_mean([x.kalman for x in rb]))}")
            lines.append(f"    the bound's filter, ds known, on the corrected samples: "
                         f"{_fmt(_mean([x.kalman_known for x in rb]))}")
            lines.append("    oracle filter (drift law known up to a constant, ds unknown; "
                         "the estimator of the q = 0 bound): "
                         f"{_fmt(_mean([x.oracle for x in rb]))}" + _sd_txt([x.oracle for x in rb]))
            draws = [x.oracle_synthetic_draws for x in rb if x.oracle_synthetic_draws is not None]
            nd = sum(d.shape[0] for d in draws)
            sd_draws = "" if nd < 2 else \
                f"; sd over draws {_fmt(np.std(np.concatenate(draws), axis=0, ddof=1))}"
            lines.append(f"    the same oracle on samples drawn from the bound's model ({nd} "
                         f"draws): {_fmt(_mean([x.oracle_synthetic for x in rb]))}{sd_draws}")
            lines.append("    real samples minus the model (whitened): mean "
                         + _fmt3(_mean([x.residual_mean for x in rb])) + ", sd "
                         + _fmt3(_mean([x.residual_sd for x in rb]))
                         + "; linearisation of H ds, RMS in sample sigmas: "
                         + _fmt3(_mean([x.linearisation_rms for x in rb])))
            lines.append(f"    ds-known filter vs crb full-history bound: max relative "
                         f"difference {max(x.crb_check for x in rb):.2e}")
            lines.append("    per segment (s): bound ds unknown | bound ds known | IGMSR | "
                         "the bound's filter")
            for i, seg in enumerate(rb[0].segments):
                lo, hi = seg[0], seg[1]
                segs = [x.segments[i] for x in rb if i < len(x.segments)]
                kseg = [x.kalman_segments[i] for x in rb if i < len(x.kalman_segments)]
                lines.append(f"      [{lo:6.0f}, {hi:6.0f}): {_fmt(_mean([s[2] for s in segs]))} | "
                             f"{_fmt(_mean([s[3] for s in segs]))} | "
                             f"{_fmt(_mean([s[4] for s in segs]))} | "
                             f"{_fmt(_mean(kseg) if kseg else None)}")
            if rb[0].site_error_sd:
                lines.append("    bound on the site offset, sd (x / y / z m):")
                for ts in rb[0].site_error_sd:
                    v = _mean([x.site_error_sd.get(ts) for x in rb])
                    lines.append(f"      at {ts:6.0f} s: {_fmt(v)}")
        lines.append("")
    return "\n".join(lines)


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"bad list of seconds: {text!r}") from None


def main(argv: Sequence[str] | None = None) -> int:
    from .cli import seed_list

    ap = argparse.ArgumentParser(
        prog="python -m radsim.platform_bound",
        description="The causal Bayesian CRB on the relative bias with the relative site "
                    "offset unknown (and known), the registration accuracy it allows, and "
                    "IGMSR's with the extended model (site group) on the same seeds.",
        epilog="e.g. python -m radsim.platform_bound scenarios/platform.toml --seeds 0..3")
    ap.add_argument("scenario", type=Path, help="a scenario TOML, e.g. scenarios/platform.toml")
    ap.add_argument("--seeds", type=seed_list, default=[0, 1, 2, 3], metavar="LIST",
                    help="seeds, e.g. 0..3 or 0,5 (default 0..3)")
    ap.add_argument("--walk", default="scenario,core", metavar="MODES",
                    help="bias random-walk priors, comma list of 'scenario' (the existing "
                         "CRB's intensity, metrics.random_walk_intensity; 0 = constant bias), "
                         "'core' (the core filter's 0.01 x sample noise per sqrt s) and "
                         "'noise:F' (F x sample noise per sqrt s); default scenario,core")
    ap.add_argument("--site-prior", type=float, default=CORE_SITE_PRIOR_M, metavar="M",
                    help=f"prior sigma of each site-offset component, m (default "
                         f"{CORE_SITE_PRIOR_M:g}, the core's prior_site_m)")
    ap.add_argument("--bias-prior", default=None, metavar="R_M,AZ_DEG,EL_DEG",
                    help="1-sigma of b at the start (default: diffuse, as the existing CRB); "
                         "'core' for the core filter's bias_prior, 800 m, 2 deg, 2 deg")
    ap.add_argument("--draws", type=int, default=4, metavar="N",
                    help="draws per seed of the oracle on samples from the bound's model "
                         "(default 4)")
    ap.add_argument("--segments", type=_floats, default=[300.0, 600.0, 900.0],
                    metavar="S,S,...", help="segment boundaries, s from mission start "
                         "(default 300,600,900; '' for none)")
    ap.add_argument("--site-times", type=_floats, default=[150.0, 300.0, 600.0, 900.0, 1800.0],
                    metavar="S,S,...", help="times (s) at which the site bound is printed "
                         "(default 150,300,600,900,1800; '' for none)")
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                    help="extra pairing keys for IGMSR's run, e.g. platform_min_significance=0")
    ap.add_argument("--duration", type=float, default=None, metavar="S",
                    help="override the scenario's duration, s")
    a = ap.parse_args(argv)
    walks = [w.strip() for w in a.walk.split(",") if w.strip()]
    if not walks:
        ap.error("--walk: no mode given")
    for w in walks:
        if not check_walk(w):
            ap.error(f"--walk: {w!r} is not scenario, core or noise:F with a number F >= 0")
    if a.draws < 1:
        ap.error("--draws must be >= 1")
    if not (a.site_prior > 0 and math.isfinite(a.site_prior)):
        ap.error("--site-prior must be a positive number of metres")
    if not a.scenario.is_file():
        ap.error(f"{a.scenario}: no such scenario file")
    extra: dict[str, float] = {}
    for kv in a.param:
        k, sep, v = kv.partition("=")
        try:
            extra[k.strip()] = float(v)
        except ValueError:
            ap.error(f"--param {kv!r}: want KEY=NUMBER")
        if not sep or not k.strip():
            ap.error(f"--param {kv!r}: want KEY=NUMBER")
    b_prior = None
    if a.bias_prior:
        txt = "800,2,2" if a.bias_prior == "core" else a.bias_prior
        try:
            v = [float(x) for x in txt.split(",")]
        except ValueError:
            v = []
        if len(v) != 3 or not all(x > 0 and math.isfinite(x) for x in v):
            ap.error(f"--bias-prior {a.bias_prior!r}: want core or R_M,AZ_DEG,EL_DEG (> 0)")
        b_prior = np.array([v[0], math.radians(v[1]), math.radians(v[2])])
    results = [evaluate_seed(a.scenario, s, walks, a.site_prior, None, a.segments,
                             a.site_times, a.duration, extra, b_prior, a.draws)
               for s in a.seeds]
    print(report(results, walks, a.scenario.name, a.site_prior, b_prior))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
