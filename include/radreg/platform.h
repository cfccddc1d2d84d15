/** @file
 * radreg platform model: the extended relative bias model of a registered
 * radar j against the main radar (issue 13). Besides the time-varying
 * relative bias b = (range m, azimuth rad, elevation rad) that the primary
 * estimator follows, a sample carries constant nuisance parameters theta,
 * each group switchable in the configuration:
 *
 *   site offset  ds (3, metres, ENU): radar j's true site relative to the
 *                main radar's, minus the configured (nominal) one:
 *                (s_j_true - s_main_true) - (s_j - s_main);
 *   mount tilt   pitch, roll (radians): radar j's antenna frame is
 *                R = Rx(pitch) Ry(roll) (right-hand rotations about the
 *                east and the north axis) relative to the main radar's
 *                level frame; yaw is the azimuth bias;
 *   clock offset tau (seconds): radar j stamps a plot measured at t with
 *                t + tau (its clock is ahead of the main radar's by tau).
 *
 * Measurement model of radar j (the target at p(t), velocity v):
 *
 *   m_j(t + tau) = sph(R^T (p(t) - s_j - ds)) + b + noise
 *
 * The engine forms the reference point q (the main track at the plot's
 * stamp) and the target velocity v (the main track's), so the sample
 * corrected by a parameter value theta is, exactly (no linearisation),
 *
 *   d(theta) = m_j - g(theta),  g(theta) = sph(R^T (q - v tau - s_j - ds))
 *
 * and d(0) is the plain exact sample (radreg/sample.h). Its sensitivity to
 * the parameters is H = dg/dtheta = J(a) [ -R^T | dR^T/dpitch w | dR^T/droll w
 * | -R^T v ] with w = q - v tau - s_j - ds, a = R^T w and J the inverse of
 * the spherical Jacobian at a (rows e_r, e_az / (r cos el), e_el / r). To
 * first order d(0) = b + H theta + noise. docs/extended-model.md derives it.
 *
 * Estimation (two timescales): an extended Kalman filter on the state
 * (b, theta) in which b is a random walk (intensity bias_walk: it keeps a
 * memory of about a hundred seconds, like the primary estimator's) and
 * theta is constant (it accumulates every sample: long memory). Its only
 * output is theta; b is published by the primary estimator, fed with
 * d(theta_hat). A sample updates the filter only if the primary estimator
 * accepted it and it lies inside the primary's kernel: distance to the
 * primary estimate in kernel bandwidths (kernel_scale x sample noise, plus
 * the parameters' own uncertainty) below gate_chi2; it is weighted by that
 * kernel, exp(-chi2 / 2), as IGMSR weights it. So an outlier the primary
 * estimator ignores does not enter the long-memory part either. A sample
 * whose innovation is beyond gate_chi2 of the filter's own predicted
 * covariance is refused too.
 *
 * Observability guard: a parameter is estimated when its standard error has
 * fallen below max_se_ratio of its prior standard deviation (so the samples
 * carry the information the prior lacked) after at least min_samples
 * updates. The others are unobservable: they stay at their prior (zero), and
 * the estimated ones are reported conditioned on that (theta_O - P_OU
 * P_UU^-1 theta_U, covariance P_OO - P_OU P_UU^-1 P_UO), so a hidden
 * component cannot drag its correlated partners. Significance is decided
 * per group: the site offset's three components form one group, and every
 * other parameter (pitch, roll, clock) is a group of its own. A group is
 * significant when the chi-square of its observable parameters,
 * conditioned on the held ones (x^T P^-1 x over the group), has an upper
 * tail probability below erfc(min_significance / sqrt 2), the two-sided
 * tail of min_significance standard errors; for a group of one parameter
 * that is |estimate| >= min_significance x se. While a group is not
 * significant, its least significant parameter is held at zero
 * (RR_PARAM_ZERO), the others conditioned again and the groups tested
 * again. A significant group is applied whole: the components of one
 * lever-arm error come together, so a vertical offset that is not yet
 * significant alone is applied with the horizontal ones that are (on
 * platform.toml's training seeds 1000..1031 this raised IGMSR's
 * elevation accuracy from 81.6 to 87.7 %, docs/extended-model.md section
 * 6). Applying a correction the data cannot tell from nothing only adds
 * its noise (and any model mismatch) to the samples.
 * The marginal covariance of
 * theta already accounts for the confounding with b (a parameter whose
 * sensitivity does not change over the samples keeps its prior variance).
 *
 * Errors in variables: v comes from the main track's noisy plots, so the
 * clock column H v carries noise that would bias tau towards 0. The caller
 * states its variance (rr_platform_geom.clock_sens_var; the pairing engine
 * computes it from the main radar's noise) and each update removes that
 * much information from tau (a rank-one downdate), up to
 * RR_PLATFORM_MAX_PHANTOM of what the samples added; beyond that share the
 * clock offset is reported unobservable.
 *
 * Numerics: the filter runs in normalised units (each state divided by its
 * prior sigma, each measurement by its noise), so float builds keep their
 * precision with metres and radians side by side.
 *
 * Memory: everything in rr_platform (no heap), sizeof about 1 kB in double.
 * Cost of one rr_platform_update: two evaluations of the model (a handful
 * of sin/cos/atan2/sqrt), three scalar Kalman updates of the 9-state filter
 * (O(9^2) each), the clock's rank-one downdate (O(9^2)), a 3x3 Cholesky
 * gate and the guard (at most 6 passes, each one Gauss elimination of at
 * most 6x6 and, per group, a Cholesky factor of at most 3x3 and one erfc):
 * a few thousand flops, bounded (no open-ended iteration).
 * rr_platform_correct_sample: one model evaluation.
 */
#ifndef RADREG_PLATFORM_H
#define RADREG_PLATFORM_H

#include "radreg/estimate.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Parameter groups (bits of rr_platform_config.groups). */
#define RR_PLATFORM_SITE 1u  /**< site offset, 3 components */
#define RR_PLATFORM_TILT 2u  /**< mount pitch and roll */
#define RR_PLATFORM_CLOCK 4u /**< clock offset */
#define RR_PLATFORM_ALL 7u /**< every parameter group */

/** Number of nuisance parameters and their indices in the arrays below. */
#define RR_PLATFORM_NPARAM 6
#define RR_PLATFORM_SITE_X 0 /**< site offset east, metres */
#define RR_PLATFORM_SITE_Y 1 /**< site offset north, metres */
#define RR_PLATFORM_SITE_Z 2 /**< site offset up, metres */
#define RR_PLATFORM_PITCH 3 /**< mount pitch, radians */
#define RR_PLATFORM_ROLL 4 /**< mount roll, radians */
#define RR_PLATFORM_CLOCK_S 5 /**< clock offset, seconds */
/** Filter state: b (3) then the parameters. */
#define RR_PLATFORM_NSTATE (3 + RR_PLATFORM_NPARAM)

/** Status of one parameter (also carried on the bus). */
typedef enum rr_param_status {
    RR_PARAM_OFF = 0,          /**< its group is switched off */
    RR_PARAM_UNOBSERVABLE = 1, /**< switched on, not revealed by the samples: held at its prior */
    RR_PARAM_ESTIMATED = 2,    /**< estimated, with its standard error */
    RR_PARAM_ZERO = 3          /**< observable, but its group is consistent with its
                                    prior value 0 (the significance test, above): held
                                    at 0, reported with its standard error */
} rr_param_status;

/** The nuisance parameters, SI units. */
typedef struct rr_platform_params {
    rr_vec3 site_offset;  /**< metres, ENU */
    rr_real pitch;        /**< radians, about the east axis */
    rr_real roll;         /**< radians, about the north axis */
    rr_real clock;        /**< seconds, radar j's stamps minus true time */
} rr_platform_params;

/** Largest share of the clock information that the errors-in-variables
 *  correction removes (rr_platform_geom.clock_sens_var). Beyond it the
 *  velocity's noise dominates the clock's signal: the correction stops and
 *  the clock offset is reported unobservable (held at its prior). */
#define RR_PLATFORM_MAX_PHANTOM 0.5

/** The geometry of one sample. */
typedef struct rr_platform_geom {
    rr_vec3 site;   /**< radar j's configured (nominal) site, ENU metres */
    rr_sph m;       /**< radar j's measurement */
    rr_vec3 ref;    /**< the reference point (main track at the plot's stamp), ENU metres */
    rr_vec3 vel;    /**< the target's velocity, ENU metres per second (zeros if unknown) */
    rr_real clock_sens_var; /**< variance that the velocity's error adds to the clock
                                 sensitivity, s^-2, finite and >= 0: the sum over the axes k
                                 of J_k Sigma_v J_k^T / noise_k^2 (J_k: row k of d sample /
                                 d target position, Sigma_v: the covariance of vel's error,
                                 noise: the configuration's sample noise). The update removes
                                 this much phantom information from the clock offset, so that
                                 a noisy velocity does not bias the estimate towards 0
                                 (errors in variables); 0: vel exact or unknown */
} rr_platform_geom;

/** Extended-model configuration: which parameters are estimated and their priors. */
typedef struct rr_platform_config {
    uint32_t groups;        /**< RR_PLATFORM_* bits; 0 turns the model off. Default 0 */
    rr_sph noise;           /**< 1-sigma noise of one bias sample (m, rad, rad), > 0 */
    rr_sph bias_prior;      /**< 1-sigma of b at the start, > 0. Default (800 m, 2 deg, 2 deg) */
    rr_sph bias_walk;       /**< random-walk intensity of b, per sqrt(s), >= 0.
                                 Default 0.01 x noise (a memory of about 100 s at one
                                 sample per second) */
    rr_real prior_site_m;   /**< 1-sigma prior of each site offset component, > 0. Default 300 m */
    rr_real prior_tilt_rad; /**< 1-sigma prior of pitch and roll, > 0. Default 1 degree */
    rr_real prior_clock_s;  /**< 1-sigma prior of the clock offset, > 0. Default 1 s */
    rr_real max_se_ratio;   /**< observable when se < max_se_ratio x prior, in (0, 1).
                                 Default 0.25 */
    uint32_t min_samples;   /**< updates before any parameter is estimated. Default 30 */
    rr_real min_significance; /**< a group of observable parameters is applied only when
                                   its conditioned chi-square's tail probability is below
                                   that of this many standard errors for one parameter
                                   (one parameter: |estimate| >= this x its standard
                                   error), >= 0 (0: always). Default 3 */
    rr_real gate_chi2;      /**< chi-square (3 dof) gate of both tests, > 0. Default 16.27 */
    rr_real kernel_scale;   /**< primary kernel bandwidth in sample-noise units, > 0.
                                 Default RR_IGMSR_DEFAULT_BANDWIDTH_SCALE (2) */
    rr_real min_cos_el;     /**< conditioning limit as rr_sample_config's, in (0, 1).
                                 Default cos(85 deg) */
} rr_platform_config;

/** What rr_platform_get reports. */
typedef struct rr_platform_estimate {
    rr_platform_params value;      /**< guarded estimate: unobservable ones at 0 */
    rr_platform_params std_error;  /**< standard error of each estimated parameter
                                        (conditioned as above); the prior sigma for the
                                        unobservable ones; 0 when off */
    uint8_t status[RR_PLATFORM_NPARAM]; /**< rr_param_status, indexed from RR_PLATFORM_SITE_X on */
    uint32_t updates;              /**< samples that updated the filter */
    uint32_t refused;              /**< samples refused by a gate (outliers) */
} rr_platform_estimate;

/** Extended-model filter of one radar (site, tilt, clock). Private: use the rr_platform_*
 *  functions. */
typedef struct rr_platform {
    rr_platform_config cfg; /**< configuration, copied at init */
    rr_real scale[RR_PLATFORM_NSTATE];   /**< prior sigma of each state (SI units) */
    rr_real x[RR_PLATFORM_NSTATE];       /**< normalised state */
    rr_real p[RR_PLATFORM_NSTATE][RR_PLATFORM_NSTATE]; /**< normalised covariance */
    rr_real guarded[RR_PLATFORM_NPARAM]; /**< guarded estimate, SI units */
    rr_real se[RR_PLATFORM_NPARAM];      /**< its standard errors, SI units */
    uint8_t status[RR_PLATFORM_NPARAM]; /**< rr_param_status of each parameter */
    uint8_t active[RR_PLATFORM_NSTATE];  /**< 1: state in the filter */
    rr_time_us t_last; /**< time of the newest sample */
    rr_real clock_info;    /**< clock information the updates added (normalised units,
                                sum of weight x H_clock^2), >= 0 */
    rr_real clock_noise;   /**< of it, the part that is the velocity's noise
                                (sum of weight x clock_sens_var), >= 0 */
    rr_real clock_removed; /**< the part of clock_noise removed by the correction,
                                0 .. min(clock_noise, RR_PLATFORM_MAX_PHANTOM x clock_info) */
    uint32_t updates; /**< samples that updated the filter */
    uint32_t refused; /**< samples refused by a gate (outliers) */
    uint32_t any;                        /**< a sample has been seen (t_last valid) */
    uint32_t magic; /**< set by init; refused by the check without it */
} rr_platform;

/** Defaults as documented above, groups 0 (off), for the given sample noise
 *  (NULL: two 100 m / 0.3 degree radars). No-op for NULL cfg. O(1). */
void rr_platform_config_default(rr_platform_config *cfg, const rr_sph *sample_noise);

/** RR_OK, RR_E_ARG (NULL) or RR_E_CONFIG (a field outside its documented
 *  domain, NaN, unknown group bits). O(1). */
rr_status rr_platform_config_check(const rr_platform_config *cfg);

/**
 * Set one parameter by name, SI units: site, tilt, clock (0 or 1: switch the
 * group), prior_site_m, prior_tilt_rad, prior_clock_s, max_se_ratio,
 * min_samples, gate_chi2, kernel_scale, bias_walk_r, bias_walk_az,
 * bias_walk_el, bias_prior_r, bias_prior_az, bias_prior_el, min_significance, noise_r,
 * noise_az, noise_el, min_cos_el. RR_E_ARG for NULL; RR_E_CONFIG for an
 * unknown key, NaN, or a non-integer / non-boolean where one is needed.
 * Ranges are checked by rr_platform_config_check. O(number of keys).
 */
rr_status rr_platform_config_set(rr_platform_config *cfg, const char *key, double value);

/** Check cfg and clear the state (parameters at their prior). RR_E_ARG,
 *  RR_E_CONFIG (pl untouched). O(NSTATE^2). */
rr_status rr_platform_init(rr_platform *pl, const rr_platform_config *cfg);

/** Forget every sample, keep the configuration. No-op for NULL or an
 *  uninitialised state. O(NSTATE^2). */
void rr_platform_reset(rr_platform *pl);

/** 1 if pl is initialised with at least one group on, else 0. O(1). */
int rr_platform_enabled(const rr_platform *pl);

/**
 * The model of the header comment: the sample corrected by `theta`,
 * d(theta) = m - g(theta) (azimuth wrapped into (-pi, pi]), and, if `sens`
 * is not NULL, the sensitivity H = dg/dtheta (sens[axis][parameter], axes
 * range, azimuth, elevation; parameters in the RR_PLATFORM_SITE_X.. order;
 * units m or rad per m, rad or s): to first order the plain sample is
 * d(0) = b + H theta. `theta` NULL means zero.
 * Errors (outputs untouched): RR_E_ARG (NULL g or d, |m.el| > pi/2,
 * min_cos_el outside (0, 1), clock_sens_var negative), RR_E_NONFINITE,
 * RR_E_RANGE (m.r <= 0 or the corrected line of sight has zero length),
 * RR_E_ILLCOND (cosine of an elevation below min_cos_el). O(1).
 */
rr_status rr_platform_model(const rr_platform_geom *g, const rr_platform_params *theta,
                            rr_real min_cos_el, rr_sph *d,
                            rr_real sens[3][RR_PLATFORM_NPARAM]);

/**
 * The sample of geometry g corrected by the current guarded estimate (the
 * one the primary estimator is fed). With the model off: the plain exact
 * sample d(0). Errors as rr_platform_model; RR_E_ARG for NULL pl. O(1).
 */
rr_status rr_platform_correct_sample(const rr_platform *pl, const rr_platform_geom *g,
                                     rr_sph *d);

/**
 * Update the long-memory part with one sample of geometry g at time t
 * (non-decreasing). `primary` is the primary estimator's estimate after it
 * took the corrected sample (NULL: none or not trusted yet: only the
 * filter's own gate applies); `primary_accepted` is 0 if the primary refused
 * the sample (the sample is then not used). Returns RR_OK if the sample
 * updated the filter, RR_E_IMPLAUSIBLE if a gate refused it (counted in
 * `refused`), RR_E_TIME for t before the previous update, RR_E_ARG,
 * RR_E_STATE (uninitialised), or the model's errors; every refusal leaves
 * the state unchanged but the counter. With the model off it does nothing
 * and returns RR_OK. Cost: see the header comment.
 */
rr_status rr_platform_update(rr_platform *pl, const rr_platform_geom *g, rr_time_us t,
                             const rr_estimate *primary, int primary_accepted);

/** The guarded estimate with standard errors and status. RR_E_ARG for NULL,
 *  RR_E_STATE uninitialised. O(1). */
rr_status rr_platform_get(const rr_platform *pl, rr_platform_estimate *out);

/**
 * Correct a plot of radar j (site `site`, nominal) with the full model: the
 * relative bias b first, then tilt and site offset, re-expressed from the
 * nominal site: out = sph(R cart(m - b) + ds); the clock offset moves the
 * time: *t_out = t - tau (rounded to the microsecond; t_out may be NULL).
 * Parameters as the guarded estimate. Errors: RR_E_ARG (NULL), RR_E_RANGE
 * (the corrected range is not positive), RR_E_NONFINITE. `out` may alias m.
 * O(1).
 */
rr_status rr_platform_correct_plot(const rr_platform *pl, const rr_sph *m, const rr_sph *b,
                                   rr_time_us t, rr_sph *out, rr_time_us *t_out);

/** Shift the stored time by delta_us. RR_E_ARG for NULL. O(1). */
rr_status rr_platform_shift_time(rr_platform *pl, rr_time_us delta_us);

/** Validate a state read back from a file. RR_OK, RR_E_ARG, RR_E_STATE. O(NSTATE^2). */
rr_status rr_platform_check(const rr_platform *pl);

/** Name of parameter i ("site_x", "site_y", "site_z", "pitch", "roll",
 *  "clock"), "?" outside 0..RR_PLATFORM_NPARAM-1. O(1). */
const char *rr_platform_param_name(int i);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_PLATFORM_H */
