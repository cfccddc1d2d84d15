/** @file
 * Kalman filter baseline with a random-walk bias model, per axis d:
 *
 *   b_d(t + dt) = b_d(t) + w,   w ~ N(0, q_d dt)     (process noise q_d per axis)
 *   y_d = b_d + v,              v ~ N(0, sigma_d^2)  (the sample noise)
 *
 * The sample axes are treated as independent (diagonal covariances), so the
 * filter is three scalar filters. The first sample initialises b = y with
 * variance sigma^2. quality: an exponential average (memory 32 samples) of
 * whether each normalised innovation passed the chi-square gate.
 * Same API shape as every estimator (radreg/estimate.h). O(1) per push.
 */
#ifndef RADREG_KF_H
#define RADREG_KF_H

#include "radreg/estimate.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Kalman filter parameters. */
typedef struct rr_kf_config {
    rr_sph q;     /**< process noise per axis, (m^2/s, rad^2/s, rad^2/s), >= 0 */
    rr_sph noise; /**< sample noise sigma per axis, > 0 */
} rr_kf_config;

/** Kalman filter state (random-walk bias). Caller-owned; initialise with rr_kf_init. */
typedef struct rr_kf {
    rr_kf_config cfg; /**< configuration, copied at init */
    uint32_t count; /**< samples accepted since init/reset */
    rr_time_us t_latest; /**< time of the newest sample */
    rr_sph x; /**< state: the bias estimate per axis (m, rad, rad) */
    rr_sph p;     /**< variance per axis */
    rr_real quality; /**< rr_estimate quality, 0..1 */
    uint32_t nonfinite_resets; /**< times the estimate overflowed and the estimator reset itself
                                  (its push returned RR_E_NONFINITE); cleared by init/reset only */
    uint32_t magic; /**< set by init; rr_kf_check refuses a state without it */
} rr_kf;

/** Defaults: q = (sigma_d / 50)^2 per second per axis, with sigma the sample
 *  noise (NULL: 141 m, 0.42 degree), chosen among sigma/30, sigma/50 and
 *  sigma/80 on training seeds 1000..1007 of scenarios/paper.toml. O(1). */
void rr_kf_config_default(rr_kf_config *cfg, const rr_sph *sample_noise);
/** RR_OK, RR_E_CONFIG (a field outside its domain, or NaN) or RR_E_ARG (NULL). O(1). */
rr_status rr_kf_config_check(const rr_kf_config *cfg);
/** Check cfg and clear the state. Errors: RR_E_ARG, RR_E_CONFIG (state untouched). O(1). */
rr_status rr_kf_init(rr_kf *s, const rr_kf_config *cfg);
/** Errors (state unchanged): RR_E_ARG, RR_E_STATE, RR_E_NONFINITE, RR_E_TIME. O(1). */
rr_status rr_kf_push(rr_kf *s, const rr_sph *sample, rr_time_us t);
/** Current estimate, as rr_igmsr_get (RR_E_EMPTY before the first sample). O(1). */
rr_status rr_kf_get(const rr_kf *s, rr_estimate *out);
/** Forget all samples, keep cfg. No-op for NULL. O(1). */
void rr_kf_reset(rr_kf *s);
/** Shift the stored times by delta_us (after a clock jump). RR_E_ARG for NULL. O(1). */
rr_status rr_kf_shift_time(rr_kf *s, rr_time_us delta_us);
/** Validate a state (e.g. read back from a file): RR_OK or RR_E_STATE (RR_E_ARG for NULL).
 *  O(1). */
rr_status rr_kf_check(const rr_kf *s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_KF_H */
