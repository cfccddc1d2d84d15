/** @file
 * Least-squares baselines. A bias sample is a direct observation of the
 * relative bias plus noise, so least squares is a (weighted) mean:
 *
 *  - rr_ls:  the mean of the last W samples (sliding-window least squares).
 *  - rr_rls: recursive least squares with forgetting factor mu in (0, 1]:
 *            P <- P / mu; k = P / (P + 1); x <- x + k (y - x); P <- (1 - k) P,
 *            an exponentially weighted mean whose memory is about
 *            (1 + mu) / (1 - mu) samples (mu = 1: the mean of all samples).
 *
 * Same API shape as every estimator (radreg/estimate.h). std_error comes
 * from the configured sample noise. quality: rr_ls, the share of the window
 * within the chi-square gate of the mean; rr_rls, an exponential average
 * (memory as the estimator's, at least 8 samples) of whether each innovation
 * passed the gate.
 */
#ifndef RADREG_LS_H
#define RADREG_LS_H

#include "radreg/estimate.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Sliding-window least-squares parameters. */
typedef struct rr_ls_config {
    uint32_t window; /**< 1 .. RR_IGMSR_MAX_WINDOW. Default 128 */
    rr_sph noise;    /**< sample noise sigma per axis, > 0 */
} rr_ls_config;

/** Sliding-window least-squares state (the window mean). Caller-owned; initialise with
 *  rr_ls_init. */
typedef struct rr_ls {
    rr_ls_config cfg; /**< configuration, copied at init */
    rr_real r[RR_IGMSR_MAX_WINDOW]; /**< range samples of the window (ring), metres */
    rr_real az[RR_IGMSR_MAX_WINDOW]; /**< azimuth samples, radians */
    rr_real el[RR_IGMSR_MAX_WINDOW]; /**< elevation samples, radians */
    rr_time_us t[RR_IGMSR_MAX_WINDOW]; /**< sample times, microseconds */
    uint32_t head;  /**< ring index of the oldest sample */
    uint32_t n;     /**< samples in the window */
    uint32_t count; /**< samples accepted since init/reset */
    rr_time_us t_latest; /**< time of the newest sample */
    rr_sph x; /**< the estimate: the window mean per axis (m, rad, rad) */
    rr_real quality; /**< rr_estimate quality, 0..1 */
    uint32_t nonfinite_resets; /**< times the estimate overflowed and the estimator reset itself
                                  (its push returned RR_E_NONFINITE); cleared by init/reset only */
    uint32_t magic; /**< set by init; rr_ls_check refuses a state without it */
} rr_ls;

/** Defaults: window 128; noise = sample_noise (NULL: 141 m, 0.42 degree). O(1). */
void rr_ls_config_default(rr_ls_config *cfg, const rr_sph *sample_noise);
/** RR_OK, RR_E_CONFIG (a field outside its domain, or NaN) or RR_E_ARG (NULL). O(1). */
rr_status rr_ls_config_check(const rr_ls_config *cfg);
/** Errors: RR_E_ARG, RR_E_CONFIG (state untouched). O(1). */
rr_status rr_ls_init(rr_ls *s, const rr_ls_config *cfg);
/** Errors (state unchanged): RR_E_ARG, RR_E_STATE, RR_E_NONFINITE, RR_E_TIME.
 *  O(W): the mean is recomputed from the window (no drift of running sums). */
rr_status rr_ls_push(rr_ls *s, const rr_sph *sample, rr_time_us t);
/** RR_E_EMPTY before the first sample. O(1). */
rr_status rr_ls_get(const rr_ls *s, rr_estimate *out);
/** Forget all samples, keep cfg. No-op for NULL. O(1). */
void rr_ls_reset(rr_ls *s);
/** Shift every stored time by delta_us (after a clock jump). RR_E_ARG for NULL. O(W). */
rr_status rr_ls_shift_time(rr_ls *s, rr_time_us delta_us);
/** RR_OK or RR_E_STATE. O(W). */
rr_status rr_ls_check(const rr_ls *s);

/** Recursive least-squares parameters. */
typedef struct rr_rls_config {
    rr_real forgetting; /**< mu in (0, 1]. Default 0.98 (memory about 100 samples, chosen on
                             training seeds 1000..1007 of scenarios/paper.toml) */
    rr_sph noise;       /**< sample noise sigma per axis, > 0 */
} rr_rls_config;

/** Recursive least-squares state (exponential forgetting). Caller-owned; initialise with
 *  rr_rls_init. */
typedef struct rr_rls {
    rr_rls_config cfg; /**< configuration, copied at init */
    uint32_t count; /**< samples accepted since init/reset */
    rr_time_us t_latest; /**< time of the newest sample */
    rr_sph x; /**< the estimate per axis (m, rad, rad) */
    rr_real p;        /**< estimate variance in units of the sample variance */
    rr_real quality; /**< rr_estimate quality, 0..1 */
    uint32_t nonfinite_resets; /**< times the estimate overflowed and the estimator reset itself
                                  (its push returned RR_E_NONFINITE); cleared by init/reset only */
    uint32_t magic; /**< set by init; rr_rls_check refuses a state without it */
} rr_rls;

/** Defaults as documented in rr_rls_config; noise = sample_noise (NULL: 141 m, 0.42
 *  degree). O(1). */
void rr_rls_config_default(rr_rls_config *cfg, const rr_sph *sample_noise);
/** RR_OK, RR_E_CONFIG (a field outside its domain, or NaN) or RR_E_ARG (NULL). O(1). */
rr_status rr_rls_config_check(const rr_rls_config *cfg);
/** Check cfg and clear the state. Errors: RR_E_ARG, RR_E_CONFIG (state untouched). O(1). */
rr_status rr_rls_init(rr_rls *s, const rr_rls_config *cfg);
/** Errors as rr_ls_push. O(1). */
rr_status rr_rls_push(rr_rls *s, const rr_sph *sample, rr_time_us t);
/** Current estimate, as rr_ls_get (RR_E_EMPTY before the first sample). O(1). */
rr_status rr_rls_get(const rr_rls *s, rr_estimate *out);
/** Forget all samples, keep cfg. No-op for NULL. O(1). */
void rr_rls_reset(rr_rls *s);
/** Shift the stored times by delta_us (after a clock jump). RR_E_ARG for NULL. O(1). */
rr_status rr_rls_shift_time(rr_rls *s, rr_time_us delta_us);
/** Validate a state: RR_OK or RR_E_STATE (RR_E_ARG for NULL). O(1). */
rr_status rr_rls_check(const rr_rls *s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_LS_H */
