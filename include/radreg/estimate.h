/** @file
 * radreg estimates: what every estimator reports, in one shape.
 *
 * Every estimator (IGMSR, MSR, LS, RLS, KF, IGMSR-T, CVKF, IGMSR-A) has the same API shape:
 *   `rr_<est>_config_default(cfg, sample_noise)`  defaults from the sample noise
 *   `rr_<est>_init(state, cfg)`                   check cfg, clear the state
 *   `rr_<est>_push(state, sample, t)`             add a sample, update the estimate
 *   `rr_<est>_get(state, estimate)`               read the current estimate
 *   `rr_<est>_reset(state)`                       forget all samples, keep cfg
 *   `rr_<est>_check(state)`                       validate a state (e.g. restored
 *                                                 from a file) before using it
 * All storage is inside the caller's state struct (no heap). States hold no
 * pointers, so a state may be copied with memcpy and saved as bytes by a
 * program that restores it into the same build (same rr_build.h).
 *
 * Samples must come in non-decreasing time order: a push with a time before
 * the newest accepted sample returns RR_E_TIME and changes nothing; one with
 * |t| > RR_TIME_LIMIT_US returns RR_E_ARG. Every rejected push leaves the
 * state exactly as it was, with one exception: a push whose estimate would
 * not be finite (value, std_error or quality overflowed, e.g. with a noise
 * of 1e300 or a bandwidth far below the noise) never returns RR_OK; the
 * estimator resets itself (as rr_<est>_reset), counts it in its state's
 * nonfinite_resets and returns RR_E_NONFINITE. A sample that is itself not
 * finite is refused with RR_E_NONFINITE without a reset.
 */
#ifndef RADREG_ESTIMATE_H
#define RADREG_ESTIMATE_H

#include "radreg/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Identifiers of the estimators (also carried on the CAN bus, see the DBC). */
typedef enum rr_estimator_kind {
    RR_EST_IGMSR = 0,  /**< improved Gaussian mean-shift registration (the paper) */
    RR_EST_MSR = 1,    /**< Gaussian mean-shift, equal weights, no forgetting (baseline) */
    RR_EST_LS = 2,     /**< least squares: mean over a sliding window (baseline) */
    RR_EST_RLS = 3,    /**< recursive least squares with a forgetting factor (baseline) */
    RR_EST_KF = 4,     /**< Kalman filter, random-walk bias model (baseline) */
    RR_EST_IGMSRT = 5, /**< IGMSR-T: our variant, mean shift along a local linear trend */
    RR_EST_CVKF = 6,   /**< constant-velocity Kalman filter with an innovation gate (baseline) */
    RR_EST_IGMSRA = 7  /**< IGMSR-A: adaptive bank of robust filters (our estimator) */
} rr_estimator_kind;

#define RR_EST_KIND_COUNT 8 /**< number of rr_estimator_kind values */

/** The estimate of one estimator. */
typedef struct rr_estimate {
    rr_sph value;      /**< relative bias estimate bias_j - bias_main (m, rad, rad) */
    rr_sph std_error;  /**< estimated 1-sigma standard error per axis, from the
                            configured sample noise and the effective weights */
    rr_real quality;   /**< 0..1: weighted share of recent samples consistent
                            with the estimate (normalised squared distance,
                            using the configured sample noise, within the
                            chi-square(3) 99 % gate); low means outliers or a
                            bias that moved away from the estimate */
    uint32_t count;    /**< samples accepted since init or reset */
    uint32_t window;   /**< samples currently contributing (window fill) */
    uint32_t iterations; /**< iterations used by the last update (iterative
                              estimators; 1 for the others) */
    rr_time_us t;      /**< time of the newest accepted sample */
} rr_estimate;

/** Chi-square(3 dof) 99 % quantile, the consistency gate used by `quality`. */
#define RR_QUALITY_GATE_CHI2 11.344866730144373

#ifdef __cplusplus
}
#endif

#endif /* RADREG_ESTIMATE_H */
