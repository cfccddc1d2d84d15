/** @file
 * MSR: Gaussian mean-shift registration, the baseline of the paper (Qi et
 * al. 2008, "Algorithm 1" of the paper's figures): the same mean-shift
 * iteration as IGMSR (igmsr.h) with equal sample weights and no forgetting,
 * over the largest window the build allows (RR_MSR_MAX_WINDOW samples, by
 * default; a smaller window may be configured).
 *
 * Cost of a push: at most W*K kernel evaluations + O(W). State: all in
 * rr_msr (no heap).
 */
#ifndef RADREG_MSR_H
#define RADREG_MSR_H

#include "radreg/igmsr.h"

#ifdef __cplusplus
extern "C" {
#endif

/** MSR parameters. */
typedef struct rr_msr_config {
    uint32_t window;         /**< 1 .. RR_MSR_MAX_WINDOW. Default RR_MSR_MAX_WINDOW */
    uint32_t max_iterations; /**< 1 .. RR_IGMSR_MAX_ITERATIONS. Default 10 */
    rr_real tolerance;       /**< in bandwidths, > 0. Default 1e-3 */
    rr_sph noise;            /**< sample noise sigma per axis, > 0 */
    rr_sph bandwidth;        /**< h per axis, > 0. Default RR_IGMSR_DEFAULT_BANDWIDTH_SCALE * noise */
} rr_msr_config;

/** MSR (plain mean-shift registration) state. Caller-owned; initialise with rr_msr_init. */
typedef struct rr_msr {
    rr_msr_config cfg; /**< configuration, copied at init */
    rr_ms_core core; /**< fit, counters and reported estimate shared with IGMSR */
    rr_real r[RR_MSR_MAX_WINDOW]; /**< range samples of the window (ring), metres */
    rr_real az[RR_MSR_MAX_WINDOW]; /**< azimuth samples, radians */
    rr_real el[RR_MSR_MAX_WINDOW]; /**< elevation samples, radians */
    rr_real zr[RR_MSR_MAX_WINDOW]; /**< range samples scaled for the kernel */
    rr_real zaz[RR_MSR_MAX_WINDOW]; /**< azimuth samples scaled for the kernel */
    rr_real zel[RR_MSR_MAX_WINDOW]; /**< elevation samples scaled for the kernel */
    rr_time_us t[RR_MSR_MAX_WINDOW]; /**< sample times, microseconds */
} rr_msr;

/** Defaults as documented in rr_msr_config; sample_noise as in
 *  rr_igmsr_config_default (NULL: two 100 m / 0.3 degree radars). O(1). */
void rr_msr_config_default(rr_msr_config *cfg, const rr_sph *sample_noise);
/** RR_OK, RR_E_CONFIG or RR_E_ARG. O(1). */
rr_status rr_msr_config_check(const rr_msr_config *cfg);
/** Errors: RR_E_ARG, RR_E_CONFIG (state untouched). O(1). */
rr_status rr_msr_init(rr_msr *s, const rr_msr_config *cfg);
/** As rr_igmsr_push. Cost: at most W*K kernel evaluations + O(W). */
rr_status rr_msr_push(rr_msr *s, const rr_sph *sample, rr_time_us t);
/** As rr_igmsr_get. O(1). */
rr_status rr_msr_get(const rr_msr *s, rr_estimate *out);
/** Forget all samples, keep cfg. No-op for NULL. O(1). */
void rr_msr_reset(rr_msr *s);
/** As rr_igmsr_shift_time. O(W). */
rr_status rr_msr_shift_time(rr_msr *s, rr_time_us delta_us);
/** As rr_igmsr_check. O(W). */
rr_status rr_msr_check(const rr_msr *s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_MSR_H */
