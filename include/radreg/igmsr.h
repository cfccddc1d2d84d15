/** @file
 * IGMSR: improved Gaussian mean-shift registration (paper section 4.2,
 * eq. 14 to 18).
 *
 * The estimate is the mode, nearest the previous estimate, of a kernel
 * density of the last W bias samples x_i = (dr, daz, del)_i:
 *
 *   m(x) = sum_i G_i(x) w_i x_i / sum_i G_i(x) w_i              (eq. 18)
 *   G_i(x) = exp(-1/2 sum_d ((x_i,d - x_d) / h_d)^2)             (eq. 16)
 *   w_i = lambda^(kappa |t_i - t_k|)                             (eq. 17)
 *
 * with t_k the time of the newest sample. The bandwidth h is per axis
 * (metres and radians cannot share one h). Each push runs at most K
 * iterations x <- m(x) from the previous estimate (warm start) and stops
 * early when the step, measured in bandwidths, sqrt(sum_d (dx_d / h_d)^2),
 * is below the tolerance (the paper's epsilon).
 *
 * Initial value (the paper leaves it open): the previous estimate, unless
 * it has lost the data. If the kernel mass at the warm start is below 25 %
 * of what samples with the configured noise would put there (a fraction
 * prod_d (1 + sigma_d^2 / h_d^2)^(-1/2) of the window's weight), or the
 * kernel sum underflows, the iteration restarts from the coordinate-wise
 * median of the window, which the next iterations refine. That happens when the
 * estimate sits on an isolated outlier (for instance a gross first sample)
 * or after a step in the bias larger than the kernel; the restart counts as
 * an iteration. The first estimate starts on the first sample.
 *
 * Bandwidth: fixed (default h_d = RR_IGMSR_DEFAULT_BANDWIDTH_SCALE times the
 * configured sample noise sigma_d), or data-driven: the weighted Silverman
 * rule h_d = scale * sigma_hat_d * (4 / (5 n_eff))^(1/7) with sigma_hat the
 * time-weighted standard deviation of the window and n_eff = (sum w)^2 /
 * sum w^2 its effective sample count, recomputed at each push.
 *
 * Cost of a push: O(W*K) kernel evaluations in the worst case (all K
 * iterations run), plus O(W) for the weights, computed once per push, and
 * O(W) for std_error and quality; a restart adds 3 * 24 passes of O(W)
 * comparisons (the median by bisection). No recursion, no heap; the state holds
 * everything (see sizeof(rr_igmsr), stated in README.md).
 */
#ifndef RADREG_IGMSR_H
#define RADREG_IGMSR_H

#include "radreg/estimate.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest iteration bound K accepted at init. */
#define RR_IGMSR_MAX_ITERATIONS 100u
/** Default fixed bandwidth in units of the sample noise sigma: as an
 *  M-estimator of location, about 90 % efficient under Gaussian noise in 3
 *  dimensions, and samples beyond ~6 sigma get negligible weight. 2 and 3
 *  measured alike on the training seeds; 2 rejects outliers sooner. */
#define RR_IGMSR_DEFAULT_BANDWIDTH_SCALE 2.0

/** IGMSR parameters (rr_igmsr_config_default gives the paper's). */
typedef struct rr_igmsr_config {
    uint32_t window;         /**< W: samples kept, 1 .. RR_IGMSR_MAX_WINDOW. Default 128 */
    uint32_t max_iterations; /**< K: iterations per push, 1 .. RR_IGMSR_MAX_ITERATIONS. Default 10 */
    rr_real tolerance;       /**< epsilon, in bandwidths, > 0. Default 1e-3 */
    rr_real lambda;          /**< weight base, in (0, 1]. Default 0.9 */
    rr_real kappa;           /**< weight exponent per second, >= 0. Default 0.1 /s */
    rr_sph noise;            /**< sample noise sigma per axis (m, rad, rad), > 0:
                                  for the default bandwidth, std_error and quality */
    rr_sph bandwidth;        /**< h per axis, > 0 (ignored when adaptive) */
    int adaptive;            /**< 0: fixed bandwidth; 1: weighted Silverman rule */
    rr_real adaptive_scale;  /**< multiplier of the Silverman bandwidth, > 0. Default 1 */
    rr_real slope_shrink;    /**< IGMSR-T only (ignored by IGMSR): k of the slope
                                  shrinkage, >= 0, see igmsrt.h. Default 0 here, 1.5 for IGMSR-T */
    rr_real change_threshold;/**< IGMSR-T only: CUSUM threshold of the change detector, in
                                  sample sigmas, >= 0 (0: off), see igmsrt.h. Default 0 here,
                                  15 for IGMSR-T */
} rr_igmsr_config;

/** Bookkeeping shared by the mean-shift estimators (IGMSR, MSR, IGMSR-T).
 *  Read it through the estimators' API; its layout may change. */
typedef struct rr_ms_core {
    uint32_t head;        /**< next slot to write */
    uint32_t n;           /**< samples held, <= window */
    uint32_t count;       /**< samples accepted since init/reset */
    uint32_t iterations;  /**< iterations of the last push */
    rr_time_us t_latest;  /**< time of the newest sample */
    rr_sph x;             /**< current fit: the level (IGMSR-T: the line's value now) */
    rr_sph slope;         /**< IGMSR-T only: bias drift per second; else zero */
    rr_sph h;             /**< bandwidth in use */
    rr_sph value;         /**< reported estimate (x, or IGMSR-T's shrunk trend) */
    rr_sph std_error; /**< standard error of `value` per axis (m, rad, rad) */
    rr_real quality; /**< rr_estimate quality, 0..1 */
    rr_real cusum[6];     /**< IGMSR-T change detector: +/- per axis */
    uint32_t cusum_len[6];/**< samples since each statistic left zero */
    uint32_t changes;     /**< changes detected since init/reset */
    uint32_t nonfinite_resets; /**< times the estimate overflowed and the estimator reset itself
                                  (its push returned RR_E_NONFINITE); cleared by init/reset only */
    uint32_t magic; /**< set by init; rr_*_check refuses a state without it */
} rr_ms_core;

/** IGMSR state (paper, section 4): the window and the fit. Caller-owned; initialise with
 *  rr_igmsr_init. */
typedef struct rr_igmsr {
    rr_igmsr_config cfg; /**< configuration, copied at init */
    rr_ms_core core; /**< fit, counters and reported estimate shared with MSR */
    uint32_t trend;                      /**< 0: IGMSR; 1: the base of an IGMSR-T state */
    rr_real decay2;                      /**< kappa * log2(lambda), per second */
    rr_real r[RR_IGMSR_MAX_WINDOW];      /**< samples, structure of arrays */
    rr_real az[RR_IGMSR_MAX_WINDOW]; /**< azimuth samples, radians */
    rr_real el[RR_IGMSR_MAX_WINDOW]; /**< elevation samples, radians */
    rr_real zr[RR_IGMSR_MAX_WINDOW];     /**< the same, scaled for the kernel */
    rr_real zaz[RR_IGMSR_MAX_WINDOW]; /**< azimuth samples scaled for the kernel */
    rr_real zel[RR_IGMSR_MAX_WINDOW]; /**< elevation samples scaled for the kernel */
    rr_real lw2[RR_IGMSR_MAX_WINDOW];    /**< log2 of the time weights */
    rr_real w[RR_IGMSR_MAX_WINDOW];      /**< the time weights */
    rr_time_us t[RR_IGMSR_MAX_WINDOW]; /**< sample times, microseconds */
} rr_igmsr;

/**
 * Defaults: W 128, K 10, tolerance 1e-3, lambda 0.9, kappa 0.1 /s, fixed
 * bandwidth RR_IGMSR_DEFAULT_BANDWIDTH_SCALE * sample_noise, adaptive off,
 * adaptive_scale 1. `sample_noise` (m, rad, rad) is the 1-sigma noise of one
 * bias sample (about sqrt(sigma_j^2 + sigma_main^2) per axis). NULL
 * sample_noise gives 141 m, 0.42 degree, 0.42 degree (two radars of 100 m and
 * 0.3 degree). No-op for NULL cfg. O(1).
 * W, lambda, kappa and the bandwidth were chosen on training seeds
 * (1000..1007) of scenarios/paper.toml, which the reported results
 * (docs/results.md, seeds 0..49) do not use:
 *   radsim evaluate scenarios/paper.toml --seed-list 1000..1007 \
 *       --estimators igmsr --param igmsr.window=W --param igmsr.kappa=K
 */
void rr_igmsr_config_default(rr_igmsr_config *cfg, const rr_sph *sample_noise);

/** RR_OK or RR_E_CONFIG (a field outside its documented domain, or NaN);
 *  RR_E_ARG for NULL. O(1). */
rr_status rr_igmsr_config_check(const rr_igmsr_config *cfg);

/** Check cfg and clear the state. Errors: RR_E_ARG, RR_E_CONFIG (state
 *  untouched). O(1) (the sample arrays are not cleared, only emptied). */
rr_status rr_igmsr_init(rr_igmsr *s, const rr_igmsr_config *cfg);

/**
 * Add a sample taken at time t and update the estimate.
 * Errors (state unchanged): RR_E_ARG for NULL; RR_E_STATE if s was not
 * initialised; RR_E_NONFINITE for NaN/inf in the sample; RR_E_TIME if t is
 * before the newest accepted sample.
 * Cost: at most cfg.window * cfg.max_iterations kernel evaluations, + O(W).
 */
rr_status rr_igmsr_push(rr_igmsr *s, const rr_sph *sample, rr_time_us t);

/** Current estimate. RR_E_EMPTY before the first sample (out is still
 *  filled, with zeros and count 0); RR_E_ARG for NULL. O(1). */
rr_status rr_igmsr_get(const rr_igmsr *s, rr_estimate *out);

/** Forget all samples; keep the configuration. No-op for NULL. O(1). */
void rr_igmsr_reset(rr_igmsr *s);

/** Shift every stored time by delta_us (after a clock jump), keeping the
 *  relative weights. RR_E_ARG for NULL. O(W). */
rr_status rr_igmsr_shift_time(rr_igmsr *s, rr_time_us delta_us);

/** Validate a state, e.g. one read back from a file: magic, configuration,
 *  indices, finite values, sample times not after t_latest. RR_OK or
 *  RR_E_STATE (RR_E_ARG for NULL). O(W). */
rr_status rr_igmsr_check(const rr_igmsr *s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_IGMSR_H */
