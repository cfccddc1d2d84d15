/** @file
 * IGMSR-A: adaptive robust registration (our estimator, not in the paper;
 * the equations and the measurements behind the defaults are in
 * docs/igmsr-a.md).
 *
 * A bank of RR_IGMSRA_MODES robust Kalman filters per axis d, each a
 * different model of how the bias moves:
 *
 *   mode 0 "still": level, no process noise, memory bounded by `memory`
 *                   samples (gain floor 1 / memory);
 *   mode 1 "level": level, random walk q_level (m^2/s, rad^2/s);
 *   mode 2 "trend": level and rate, white rate noise q_trend (per s^3);
 *   mode 3 "fast":  level and rate, white rate noise q_fast (per s^3).
 *
 * Mean-shift robustness: each filter weighs a sample by the Gaussian kernel
 * of its normalised innovation, w = exp(-1/2 sum_d nu_d^2 / (h^2 S_d)), with
 * h = bandwidth_scale, i.e. it is updated with the sample noise sigma^2 / w
 * (one mean-shift step from the prediction: a gross outlier gets w ~ 0 and
 * moves nothing).
 *
 * Mixing by predictive likelihood (the model probabilities of an IMM with a
 * forgetting memory instead of a Markov chain): for every mode m and axis d
 * a discounted sum of its robust predictive log-likelihoods,
 *   L_m <- (1 - 1/test_memory) L_m - 1/2 (min(nu^2 / S, 9) + log(S / sigma^2)),
 * gives the probabilities p_m ~ exp(L_m / dispersion - complexity m) (a
 * small prior for the simpler, longer memories). The estimate is the
 * mixture sum_m p_m b_m per axis; the dominant mode is the one with the
 * largest probability summed over the axes. A mode whose L is more than
 * `reseed` nats below the dominant one is re-seeded from it (the
 * interaction of an IMM), keeping its L, so it returns only once its own
 * predictions are better again.
 *
 * Re-acquisition: when `reacquire` samples in a row fall outside the
 * chi-square(3) `gate` of the dominant mode, every filter restarts on their
 * mean (a step is followed after `reacquire` samples, an isolated outlier
 * never restarts anything). A smaller step is found per axis by a
 * two-sided CUSUM of the mixture's normalised innovation (clipped at 3,
 * reference 0.5) above change_threshold: that axis's filters restart on
 * the mean of the samples since the alarming statistic last left zero.
 *
 * Cost of a push, worst case: RR_IGMSRA_MODES * 3 (12) scalar 2-state
 * predictions and updates, RR_IGMSRA_MODES + 12 exponentials and 15 square
 * roots, or instead of the updates a restart averaging at most
 * RR_IGMSRA_MAX_REACQUIRE samples: constant, independent of `memory`, no
 * iteration. Measured (bench/bench_core.c, docs/benchmarks.md): about 0.35 us
 * per push in double on the x86-64 build machine, below a fifth of IGMSR's
 * worst case at W = 128, K = 10. No heap; sizeof(rr_igmsra) is the whole state.
 */
#ifndef RADREG_IGMSRA_H
#define RADREG_IGMSRA_H

#include "radreg/estimate.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Number of models in the bank. */
#define RR_IGMSRA_MODES 4
/** Largest `reacquire` accepted (size of the restart buffer). */
#define RR_IGMSRA_MAX_REACQUIRE 16u

/** The models of the bank (rr_igmsra_mode). */
typedef enum rr_igmsra_mode_id {
    RR_IGMSRA_STILL = 0,
    RR_IGMSRA_LEVEL = 1,
    RR_IGMSRA_TREND = 2,
    RR_IGMSRA_FAST = 3
} rr_igmsra_mode_id;

/** IGMSR-A configuration (rr_estimator_config_set keys: radreg/params.h). */
typedef struct rr_igmsra_config {
    rr_sph noise;            /**< sample noise sigma per axis (m, rad, rad), > 0 */
    uint32_t memory;         /**< mode 0's longest memory, samples, >= 2. Default 1024 */
    rr_sph q_level;          /**< mode 1 random walk (m^2/s, rad^2/s, rad^2/s), > 0 */
    rr_sph q_trend;          /**< mode 2 rate noise (m^2/s^3, rad^2/s^3), > 0 */
    rr_sph q_fast;           /**< mode 3 rate noise (m^2/s^3, rad^2/s^3), > 0 */
    rr_sph rate_sigma;       /**< 1-sigma of the initial rate (m/s, rad/s), > 0 */
    rr_real bandwidth_scale; /**< h of the kernel weights, in sigmas, > 0. Default 4 */
    uint32_t test_memory;    /**< memory of the likelihood sums, samples, 2 .. 4096. Default 1024 */
    rr_real complexity;      /**< log-prior penalty per mode index, >= 0. Default 1 */
    rr_real dispersion;      /**< divisor of the log-likelihood sums (a temperature), > 0:
                                  > 1 where consecutive samples are correlated (they
                                  share main-radar plots). Default 1 */
    rr_real reseed;          /**< log-likelihood deficit (nats) beyond which a mode is
                                  re-seeded from the dominant one, >= 0; 0: never. Default 8 */
    rr_real gate;            /**< chi-square(3) gate of the re-acquisition, > 0. Default 16.27 */
    uint32_t reacquire;      /**< gated samples in a row that restart, from 1 to
                                  RR_IGMSRA_MAX_REACQUIRE; default 4 */
    rr_real change_threshold;/**< CUSUM threshold of the per-axis change detector, in
                                  sample sigmas, >= 0 (0: off). Default 15 */
} rr_igmsra_config;

/** IGMSR-A state: caller-owned, no pointers (copyable); initialise with rr_igmsra_init. */
typedef struct rr_igmsra {
    rr_igmsra_config cfg; /**< the configuration */
    uint32_t count;      /**< samples accepted since init/reset */
    uint32_t used;       /**< samples since the last (re)start */
    uint32_t gated_run;  /**< samples in a row outside the dominant mode's gate */
    uint32_t restarts;   /**< re-acquisitions since init/reset */
    uint32_t dominant;   /**< mode with the largest probability summed over the axes */
    rr_time_us t_latest; /**< time of the newest sample (microseconds) */
    rr_real b[RR_IGMSRA_MODES][3];   /**< level per mode and axis */
    rr_real c[RR_IGMSRA_MODES][3];   /**< rate (modes 2, 3; 0 otherwise), per second */
    rr_real p[RR_IGMSRA_MODES][3][3];/**< P_bb, P_bc, P_cc */
    rr_real u[RR_IGMSRA_MODES][3];   /**< discounted log-likelihood sums, <= 0 */
    rr_real prob[RR_IGMSRA_MODES][3];/**< mode probabilities per axis */
    rr_sph buf[RR_IGMSRA_MAX_REACQUIRE]; /**< the gated samples in a row */
    rr_real cusum[3][2];     /**< per axis: upward, downward statistic */
    rr_real run_sum[3][2];   /**< sum of the samples since each statistic left zero */
    uint32_t run_len[3][2];  /**< their number */
    uint32_t changes;        /**< per-axis restarts by the change detector */
    rr_sph value; /**< the mixed estimate (m, rad, rad) */
    rr_sph std_error; /**< its standard error */
    rr_real quality; /**< exponential average of samples within the quality gate, 0 .. 1 */
    uint32_t nonfinite_resets; /**< times the estimate overflowed and the estimator reset itself
                                  (its push returned RR_E_NONFINITE); cleared by init/reset only */
    uint32_t magic; /**< set by init: a state not initialised is refused */
} rr_igmsra;

/**
 * Defaults for the sample noise sigma (NULL: 141 m, 0.42 degree): memory
 * 1024, q_level (sigma / 50)^2 per s, q_trend (sigma / 20000)^2 per s^3,
 * q_fast (sigma / 1000)^2 per s^3 (CVKF's), rate_sigma sigma / 100 per s,
 * bandwidth_scale 4, test_memory 1024, complexity 1, dispersion 1, reseed 8,
 * gate 16.27 (chi-square(3) 99.9 %), reacquire 4, change_threshold 15. One configuration for every
 * scenario, chosen on training seeds 1000 and up (docs/igmsr-a.md gives the
 * commands). No-op for NULL cfg. O(1).
 */
void rr_igmsra_config_default(rr_igmsra_config *cfg, const rr_sph *sample_noise);
/** RR_OK, RR_E_CONFIG (a field outside its domain, NaN), RR_E_ARG (NULL). O(1). */
rr_status rr_igmsra_config_check(const rr_igmsra_config *cfg);
/** Check cfg and clear the state. RR_E_ARG, RR_E_CONFIG (state untouched). O(1). */
rr_status rr_igmsra_init(rr_igmsra *s, const rr_igmsra_config *cfg);
/** Add a sample and update. Errors (state unchanged): RR_E_ARG (NULL),
 *  RR_E_STATE (not initialised), RR_E_NONFINITE, RR_E_TIME (before the
 *  newest sample). O(1) (see the cost above). */
rr_status rr_igmsra_push(rr_igmsra *s, const rr_sph *sample, rr_time_us t);
/** The mixed estimate; window = samples since the last (re)start.
 *  RR_E_EMPTY before the first sample (out zeroed), RR_E_ARG for NULL. O(1). */
rr_status rr_igmsra_get(const rr_igmsra *s, rr_estimate *out);
/** The dominant mode (rr_igmsra_mode_id) and, if probs is not NULL, the
 *  mode probabilities per axis (probs[mode * 3 + axis]). RR_E_EMPTY before
 *  the first sample, RR_E_ARG for NULL s or mode. O(1). */
rr_status rr_igmsra_mode(const rr_igmsra *s, uint32_t *mode, rr_real *probs);
/** Short name of a mode: "still", "level", "trend", "fast"; "?" otherwise. */
const char *rr_igmsra_mode_name(uint32_t mode);
/** Re-acquisitions since init or reset; 0 for NULL. O(1). */
uint32_t rr_igmsra_restarts(const rr_igmsra *s);
/** Forget all samples, keep the configuration. No-op for NULL. O(1). */
void rr_igmsra_reset(rr_igmsra *s);
/** Shift the stored time by delta_us. RR_E_ARG for NULL. O(1). */
rr_status rr_igmsra_shift_time(rr_igmsra *s, rr_time_us delta_us);
/** Validate a state: magic, configuration, finite values, covariances
 *  positive, probabilities in [0, 1] summing to 1 per axis, indices in
 *  range. RR_OK, RR_E_STATE, RR_E_ARG. O(1). */
rr_status rr_igmsra_check(const rr_igmsra *s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_IGMSRA_H */
