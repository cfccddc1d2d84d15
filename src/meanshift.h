/* Internal: the mean-shift machinery shared by IGMSR, MSR and IGMSR-T.
 *
 * Samples are kept twice, structure-of-arrays: as given (r, az, el, for the
 * estimate, quality and state checks) and scaled per axis by
 * g_d = sqrt(log2(e) / 2) / h_d, so that the kernel weight of sample i at x is
 *
 *     w_i G_i(x) = 2^(lw2_i - sum_d (z_i,d - zx_d)^2),   z = g x,
 *
 * with lw2_i = log2(w_i). That saves the per-element scaling multiplies and
 * turns exp into exp2, whose range reduction is exact. The loops keep
 * explicit partial-sum lanes and use a branch-free polynomial exp2, so the
 * compiler vectorises them without -ffast-math. On Cortex-M (no vector
 * unit) the same lanes run one after another (RR_MS_LANE_MAJOR in
 * meanshift.c), which keeps the results bit for bit. */
#ifndef RADREG_MEANSHIFT_H
#define RADREG_MEANSHIFT_H

#include <stdint.h>

#include "radreg/igmsr.h"

/* sqrt(log2(e) / 2): the kernel's per-axis scale in units of 1/h. */
#define RR_MS_KSCALE 0.84932180028801904272

/* Pointers to one estimator's sample arrays (all of capacity cap). */
typedef struct rr_ms_arrays {
    rr_real *r, *az, *el;    /* samples as given */
    rr_real *zr, *zaz, *zel; /* samples scaled by g */
    rr_real *lw2;            /* log2 of the time weights; NULL: all 1 */
    rr_real *w;              /* the time weights 2^lw2 (NULL with lw2) */
    rr_real *tau;            /* sample time - newest time, seconds (trend only) */
    rr_time_us *t;
    uint32_t cap;
} rr_ms_arrays;

/* Read-only view of the same arrays, for checks. */
typedef struct rr_ms_view {
    const rr_real *r, *az, *el, *zr, *zaz, *zel;
    const rr_time_us *t;
    uint32_t cap;
} rr_ms_view;

/* Parameters of one push. */
typedef struct rr_ms_params {
    uint32_t window;
    uint32_t max_iterations;
    rr_real tolerance;   /* in bandwidths */
    rr_real decay2;      /* kappa * log2(lambda) per second, <= 0 (0: no forgetting) */
    rr_sph noise;
    rr_sph bandwidth;    /* fixed h (ignored when adaptive) */
    int adaptive;
    rr_real adaptive_scale;
    int trend;           /* 1: IGMSR-T local linear model */
    rr_real slope_shrink; /* trend only: k of the slope shrinkage, see igmsrt.h */
    rr_real change_threshold; /* trend only: CUSUM threshold, sigmas; 0: off */
} rr_ms_params;

/* 2^y for y <= 0 (clamped where it underflows); relative error below 1e-10
 * in double, 2e-7 in float. */
rr_real rr_ms_exp2_neg(rr_real y);

/* The warm start is abandoned for the weighted mean when the kernel mass
 * near it is below this fraction of what the configured noise predicts. */
#define RR_MS_MIN_SUPPORT 0.25

/* Kernel sums below this are treated as an underflow. */
#if RR_REAL_IS_FLOAT
#define RR_MS_TINY 1e-30F
#else
#define RR_MS_TINY 1e-250
#endif

void rr_ms_core_reset(rr_ms_core *c, const rr_ms_params *p);

/* Validate, store a sample and update the estimate (see igmsr.h for the
 * algorithm). RR_E_STATE (core not initialised or inconsistent with p),
 * RR_E_NONFINITE, RR_E_TIME, RR_E_ARG (|t| > RR_TIME_LIMIT_US); nothing changes
 * on error, except an estimate that overflowed: reset, counted in
 * nonfinite_resets, RR_E_NONFINITE (estimate.h). */
rr_status rr_ms_push(rr_ms_core *c, const rr_ms_arrays *a, const rr_ms_params *p,
                     const rr_sph *sample, rr_time_us t);

/* Consistency check of a core against its arrays and parameters. */
rr_status rr_ms_core_check(const rr_ms_core *c, const rr_ms_view *a,
                           const rr_ms_params *p);

void rr_ms_core_get(const rr_ms_core *c, rr_estimate *out);

void rr_ms_shift_time(rr_ms_core *c, const rr_ms_arrays *a, rr_time_us delta_us);

/* IGMSR's implementation, shared with IGMSR-T (igmsr.c): trend selects the
 * model; tau (the ages) is required with it and refused without. */
rr_status rr_igmsr_init_model(rr_igmsr *s, const rr_igmsr_config *cfg, uint32_t trend);
rr_status rr_igmsr_push_model(rr_igmsr *s, rr_real *tau, const rr_sph *sample, rr_time_us t);
rr_status rr_igmsr_check_model(const rr_igmsr *s, uint32_t trend);

/* Exposed for tests and the benchmark: one pass of the level kernel. */
typedef struct rr_ms_sums {
    rr_real s0;    /* sum e_i */
    rr_real s1[3]; /* sum e_i (z_i - zx) per axis */
    rr_real s00;   /* sum e_i^2 */
} rr_ms_sums;

void rr_ms_level_sums(const rr_real *zr, const rr_real *zaz, const rr_real *zel,
                      const rr_real *lw2, uint32_t n, const rr_real zx[3],
                      rr_ms_sums *out);

#endif
