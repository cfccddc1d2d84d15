/** @file
 * IGMSR-T: our variant of IGMSR that follows a local linear trend of the
 * bias instead of its level (not in the paper; reported as its own row).
 *
 * IGMSR finds the kernel-weighted level of the window; when the bias drifts,
 * that level lags the current bias by about the window's weighted mean age
 * times the drift rate. IGMSR-T fits, by the same robust reweighting, a line
 * x(t) = a + c (t - t_k) through the window, with weights
 *
 *   w_i G_i,  w_i = lambda^(kappa |t_i - t_k|),
 *   G_i = exp(-1/2 sum_d ((x_i,d - a_d - c_d (t_i - t_k)) / h_d)^2),
 *
 * i.e. the kernel measures each sample's distance to the line at its own
 * time. Each iteration solves the 2x2 weighted least-squares system per axis
 * (iteratively reweighted least squares with Gaussian weights: the mean-shift
 * step of a linear model). While the window is less than half full (at
 * least 16 samples), or its times are too concentrated for a slope, it
 * takes level steps.
 *
 * Two additions make it hold up where the bias does not drift:
 *
 *  - Slope shrinkage. The line's value now, a, has no lag under a linear
 *    drift but is noisy; the window's weighted mean, a + c tau_bar (tau_bar
 *    its mean age), is quiet but lags. The reported estimate is
 *    a + (c - c') tau_bar with c' = c * c^2 / (c^2 + k^2 se_c^2) per axis:
 *    the slope is kept as far as the data show one (k = slope_shrink,
 *    default 1.5; 0 reports the line).
 *  - Change detection. A two-sided CUSUM per axis on each new sample's
 *    residual from the line (in sample sigmas, clipped at 3, reference 0.5)
 *    raises an alarm above change_threshold (default 15; 0: off); the
 *    samples from before the change (where the alarming statistic last left
 *    zero) then leave the window. A step is followed in tens of samples
 *    instead of a window's length, and an isolated outlier cannot raise an
 *    alarm.
 *
 * The configuration is IGMSR's (rr_igmsr_config); defaults differ (longer
 * memory, tuned on training seeds, see README). Cost of a push: at most W*K
 * kernel evaluations + O(W). State: all in rr_igmsrt (no heap).
 */
#ifndef RADREG_IGMSRT_H
#define RADREG_IGMSRT_H

#include "radreg/igmsr.h"

#ifdef __cplusplus
extern "C" {
#endif

/** IGMSR-T's state: IGMSR's, run with the trend model, plus the samples'
 *  ages. Use it through the rr_igmsrt_* API. */
typedef struct rr_igmsrt {
    rr_igmsr base; /**< the IGMSR state the trend model extends */
    rr_real tau[RR_IGMSR_MAX_WINDOW]; /**< t_i - t_k, seconds */
} rr_igmsrt;

/** IGMSR-T defaults: W = 512 (or RR_IGMSR_MAX_WINDOW if smaller), K 10,
 *  tolerance 1e-3, lambda 0.9, kappa 0.04 /s, bandwidth
 *  RR_IGMSR_DEFAULT_BANDWIDTH_SCALE * sample_noise, slope_shrink 1.5,
 *  change_threshold 15. W and kappa were chosen on training seeds 1000..1007
 *  of scenarios/paper.toml (as for IGMSR, see rr_igmsr_config_default): a
 *  trend needs a longer memory than a level; slope_shrink and
 *  change_threshold on the same seeds of paper, constant and step.toml. O(1). */
void rr_igmsrt_config_default(rr_igmsr_config *cfg, const rr_sph *sample_noise);
/** Errors: RR_E_ARG, RR_E_CONFIG (as rr_igmsr_config_check). O(1). */
rr_status rr_igmsrt_init(rr_igmsrt *s, const rr_igmsr_config *cfg);
/** As rr_igmsr_push. Cost: at most W*K kernel evaluations + O(W). */
rr_status rr_igmsrt_push(rr_igmsrt *s, const rr_sph *sample, rr_time_us t);
/** As rr_igmsr_get; value is the trend line at the newest sample's time. */
rr_status rr_igmsrt_get(const rr_igmsrt *s, rr_estimate *out);
/** The fitted drift, per second (m/s, rad/s, rad/s). RR_E_EMPTY before the
 *  first sample, RR_E_ARG for NULL. O(1). */
rr_status rr_igmsrt_slope(const rr_igmsrt *s, rr_sph *slope);
/** As rr_igmsr_reset. O(1). */
void rr_igmsrt_reset(rr_igmsrt *s);
/** As rr_igmsr_shift_time. O(W). */
rr_status rr_igmsrt_shift_time(rr_igmsrt *s, rr_time_us delta_us);
/** As rr_igmsr_check, and the trend state. O(W). */
rr_status rr_igmsrt_check(const rr_igmsrt *s);

/** Changes the detector has found since init or reset. 0 for NULL. O(1). */
uint32_t rr_igmsrt_changes(const rr_igmsrt *s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_IGMSRT_H */
