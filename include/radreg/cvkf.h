/** @file
 * CVKF: constant-velocity Kalman filter baseline on the bias and its rate,
 * per axis d (the model a tracking engineer reaches for first; not in the
 * paper, reported as its own row):
 *
 *   state x_d = (b_d, c_d): bias (m or rad) and its rate (per second)
 *   x_d(t + dt) = F x_d(t) + w,   F = [[1, dt], [0, 1]],
 *   w ~ N(0, q_d [[dt^3/3, dt^2/2], [dt^2/2, dt]])  (white-noise rate change,
 *                                                    q_d in m^2/s^3 or rad^2/s^3)
 *   y_d = b_d + v,                v ~ N(0, sigma_d^2)  (the sample noise)
 *
 * The axes are independent (three 2-state filters). The first sample sets
 * b = y with variance sigma^2 and c = 0 with variance (rate_sigma)^2.
 *
 * Chi-square innovation gate: before an update, the normalised innovation
 * squared summed over the three axes, nis = sum_d nu_d^2 / S_d with
 * S_d = P_bb,d + sigma_d^2, is compared with `gate` (chi-square with 3
 * degrees of freedom; default RR_CVKF_DEFAULT_GATE, its 99.9 % quantile). A
 * sample beyond it is not used for the update (the filter only predicts), so
 * an abnormal point moves nothing. After `gate_reset` gated samples in a row
 * the filter is restarted on the newest sample (a step in the bias larger
 * than the gate cannot lock the filter out for ever); 0 never restarts.
 * quality: exponential average (memory 32 samples) of whether a sample
 * passed the RR_QUALITY_GATE_CHI2 gate.
 *
 * Same API shape as every estimator (radreg/estimate.h). O(1) per push
 * (a fixed number of scalar operations), no heap; the state is
 * sizeof(rr_cvkf).
 */
#ifndef RADREG_CVKF_H
#define RADREG_CVKF_H

#include "radreg/estimate.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Chi-square(3 dof) 99.9 % quantile, the default innovation gate. */
#define RR_CVKF_DEFAULT_GATE 16.266236196238129
/** Default number of gated samples in a row that restarts the filter. */
#define RR_CVKF_DEFAULT_GATE_RESET 8u

/** CVKF configuration (rr_estimator_config_set keys: radreg/params.h). */
typedef struct rr_cvkf_config {
    rr_sph q;          /**< rate process noise per axis (m^2/s^3, rad^2/s^3, rad^2/s^3), >= 0 */
    rr_sph noise;      /**< sample noise sigma per axis (m, rad, rad), > 0 */
    rr_sph rate_sigma; /**< 1-sigma of the initial rate (m/s, rad/s, rad/s), > 0 */
    rr_real gate;      /**< chi-square(3) innovation gate, > 0; 0 turns the gate off */
    uint32_t gate_reset; /**< gated samples in a row that restart the filter; 0: never */
} rr_cvkf_config;

/** CVKF state: caller-owned, no pointers (copyable); initialise with rr_cvkf_init. */
typedef struct rr_cvkf {
    rr_cvkf_config cfg; /**< the configuration */
    uint32_t count;     /**< samples accepted (gated ones included) since init/reset */
    uint32_t used;      /**< samples used by the updates since the last (re)start */
    uint32_t gated_run; /**< gated samples in a row */
    uint32_t gated;     /**< gated samples since init/reset */
    uint32_t restarts;  /**< restarts by the gate since init/reset */
    rr_time_us t_latest; /**< time of the newest sample (microseconds) */
    rr_sph b;           /**< bias */
    rr_sph c;           /**< rate, per second */
    rr_real p[3][3];    /**< per axis: P_bb, P_bc, P_cc */
    rr_real quality; /**< exponential average of samples within the quality gate, 0 .. 1 */
    uint32_t nonfinite_resets; /**< times the estimate overflowed and the estimator reset itself
                                  (its push returned RR_E_NONFINITE); cleared by init/reset only */
    uint32_t magic; /**< set by init: a state not initialised is refused */
} rr_cvkf;

/**
 * Defaults: q = (sigma_d / 1000)^2 per s^3 per axis, rate_sigma = sigma_d /
 * 100 per second, gate RR_CVKF_DEFAULT_GATE, gate_reset
 * RR_CVKF_DEFAULT_GATE_RESET; sigma the sample noise (NULL: 141 m, 0.42
 * degree). q was chosen among sigma/1000, /2000, /4000 on training seeds
 * 1000..1009 of scenarios/paper.toml
 * and fastdrift.toml (docs/results.md, tuning section). No-op for NULL
 * cfg. O(1).
 */
void rr_cvkf_config_default(rr_cvkf_config *cfg, const rr_sph *sample_noise);
/** RR_OK, RR_E_CONFIG (a field outside its domain, NaN), RR_E_ARG (NULL). O(1). */
rr_status rr_cvkf_config_check(const rr_cvkf_config *cfg);
/** Check cfg and clear the state. RR_E_ARG, RR_E_CONFIG (state untouched). O(1). */
rr_status rr_cvkf_init(rr_cvkf *s, const rr_cvkf_config *cfg);
/** Add a sample and update. Errors (state unchanged): RR_E_ARG (NULL),
 *  RR_E_STATE (not initialised), RR_E_NONFINITE, RR_E_TIME (before the
 *  newest sample). A gated sample is accepted (RR_OK, counted) but not used.
 *  O(1). */
rr_status rr_cvkf_push(rr_cvkf *s, const rr_sph *sample, rr_time_us t);
/** Estimate at the newest sample's time; window = samples used since the
 *  last (re)start. RR_E_EMPTY before the first sample (out filled with
 *  zeros), RR_E_ARG for NULL. O(1). */
rr_status rr_cvkf_get(const rr_cvkf *s, rr_estimate *out);
/** The rate estimate (m/s, rad/s, rad/s). RR_E_EMPTY before the first
 *  sample, RR_E_ARG for NULL. O(1). */
rr_status rr_cvkf_rate(const rr_cvkf *s, rr_sph *rate);
/** Forget all samples, keep the configuration. No-op for NULL. O(1). */
void rr_cvkf_reset(rr_cvkf *s);
/** Shift the stored time by delta_us. RR_E_ARG for NULL. O(1). */
rr_status rr_cvkf_shift_time(rr_cvkf *s, rr_time_us delta_us);
/** Validate a state: magic, configuration, finite values, positive
 *  definite covariances, quality in [0, 1]. RR_OK, RR_E_STATE, RR_E_ARG. O(1). */
rr_status rr_cvkf_check(const rr_cvkf *s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_CVKF_H */
