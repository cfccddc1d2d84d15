/** @file
 * radreg bias samples: one observation of the relative bias of a registered
 * radar j against the reference (main) radar, from one pair of measurements
 * of the same target at the same time.
 *
 * The sample estimates d = bias_j - bias_ref in (metres, radians, radians):
 * what radar j's measurement carries in excess of the reference radar's.
 * In the paper's notation radar 1 is the registered radar and radar 2 the
 * reference, so d is the paper's b'(k) = (dr1 - dr2, dbeta1 - dbeta2,
 * deps1 - deps2) of eq. 11 and eq. 15.
 *
 * Two methods, one call:
 *
 *  - RR_SAMPLE_LINEARISED (the paper's eq. 8 to 11): Psi = x_j - x_ref in the
 *    common frame, d = C^-1 Psi with C the Jacobian at radar j's measurement.
 *    It drops second-order terms of the bias (relative error of the order of
 *    the bias itself: about 1 % for a 1 degree angle bias) and assumes
 *    J_j = J_ref (baseline parallax), which matters when the reference radar
 *    is itself biased.
 *
 *  - RR_SAMPLE_EXACT: re-express the reference radar's Cartesian point in
 *    radar j's spherical coordinates and take d = m_j - sph_j(x_ref). No
 *    Taylor expansion, and the baseline parallax is handled exactly: the
 *    corrected plot m_j - d lands exactly on the reference radar's point,
 *    which is what registration to the main radar asks for. With an unbiased
 *    reference, d is exactly bias_j for noise-free data.
 *    (This is the "re-express radar 1's point in radar 2's spherical
 *    coordinates, subtract radar 2's measurement" with the roles named so the
 *    sign gives bias_j - bias_ref.)
 *
 * Azimuth differences are wrapped into (-pi, pi].
 */
#ifndef RADREG_SAMPLE_H
#define RADREG_SAMPLE_H

#include "radreg/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** How a bias sample is computed from a plot pair. */
typedef enum rr_sample_method {
    RR_SAMPLE_LINEARISED = 0, /**< the paper's first-order expansion (eq. 8-11) */
    RR_SAMPLE_EXACT = 1 /**< the main radar's point re-expressed in radar j's coordinates, no expansion */
} rr_sample_method;

/** How bias samples are formed from a pair of plots. */
typedef struct rr_sample_config {
    rr_sample_method method; /**< how samples are formed (exact or linearised) */
    /** Conditioning limit: a sample is rejected (RR_E_ILLCOND) when the cosine
     *  of an elevation it depends on is below this, i.e. the target is too
     *  near the zenith for azimuth to be meaningful. In (0, 1).
     *  Default cos(85 degrees) = 0.0872. */
    rr_real min_cos_el;
    /** Plausibility bound per axis: |d.r| <= max_abs.r metres, and so on.
     *  A sample beyond it is rejected (RR_E_IMPLAUSIBLE). A value <= 0 turns
     *  the bound off for that axis. Default 2000 m, 5 degrees, 5 degrees. */
    rr_sph max_abs;
} rr_sample_config;

/** Fill `cfg` with the defaults documented above. No-op for NULL. O(1). */
void rr_sample_config_default(rr_sample_config *cfg);

/**
 * Check a configuration. RR_OK, or RR_E_CONFIG if the method is unknown,
 * min_cos_el is outside (0, 1) or a bound is NaN. RR_E_ARG for NULL. O(1).
 */
rr_status rr_sample_config_check(const rr_sample_config *cfg);

/**
 * Bias sample of radar j (site_j, measurement m_j) against the reference
 * radar (site_ref, measurement m_ref) of the same target at the same time.
 * On success writes d = bias_j - bias_ref to *d.
 *
 * Errors (d untouched): RR_E_ARG for NULL or an elevation beyond +-pi/2;
 * RR_E_CONFIG for a bad cfg; RR_E_NONFINITE for NaN/inf inputs; RR_E_RANGE
 * for a non-positive range; RR_E_ILLCOND near the zenith (see min_cos_el);
 * RR_E_IMPLAUSIBLE beyond max_abs.
 * O(1): a handful of sin/cos/atan2.
 */
rr_status rr_bias_sample(const rr_sample_config *cfg,
                         const rr_vec3 *site_j, const rr_sph *m_j,
                         const rr_vec3 *site_ref, const rr_sph *m_ref,
                         rr_sph *d);

/**
 * As rr_bias_sample, with the reference given directly as a point p_ref in
 * the common frame (for instance the main radar's track interpolated to the
 * time of m_j). Same errors and cost.
 */
rr_status rr_bias_sample_point(const rr_sample_config *cfg,
                               const rr_vec3 *site_j, const rr_sph *m_j,
                               const rr_vec3 *p_ref, rr_sph *d);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_SAMPLE_H */
