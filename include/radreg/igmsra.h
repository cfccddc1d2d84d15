/** @file
 * IGMSR-A: adaptive robust registration (our estimator, not in the paper;
 * the equations and the measurements behind the defaults are in
 * docs/igmsr-a.md).
 *
 * An ensemble of RR_IGMSRA_MEMBERS robust estimators that all see every
 * sample, mixed per axis by how well each one predicted the samples:
 *
 *   member 0 "bank": a bank of RR_IGMSRA_MODES robust Kalman filters per
 *     axis d, each a different model of how the bias moves:
 *       mode 0 "still": level, no process noise, memory bounded by `memory`
 *                       samples (gain floor 1 / memory);
 *       mode 1 "level": level, random walk q_level (m^2/s, rad^2/s);
 *       mode 2 "trend": level and rate, white rate noise q_trend (per s^3);
 *       mode 3 "fast":  level and rate, white rate noise q_fast (per s^3);
 *     mixed as an IMM with a forgetting memory (below), with a step detector;
 *   member 1 "window": IGMSR (the paper's method, library defaults);
 *   member 2 "line":   IGMSR-T (library defaults, one mean-shift iteration
 *                      per sample: it starts from its previous fit);
 *   member 3 "velocity": CVKF (library defaults);
 *   member 4 "walk":   KF (library defaults), given only the samples inside
 *                      the bank's re-acquisition gate (it has no robustness
 *                      of its own);
 *   member 5 "long":   the mean of the newest `long_window` samples inside
 *                      the bank's gate (what MSR's long window gives on a
 *                      still bias, at O(1) per sample: a running sum,
 *                      replaced by a fresh one every `long_window` samples
 *                      so that rounding cannot accumulate).
 *
 * Lagged scoring (why: consecutive samples share main-radar plots, so their
 * noise is correlated over a few samples, and a one-step prediction favours
 * the short memories that follow that noise): every member's estimate, and
 * every mode's prediction, is scored against the sample `lag` samples later.
 *
 * The bank. Mean-shift robustness: each filter weighs a sample by the
 * Gaussian kernel of its normalised innovation, w = exp(-1/2 sum_d nu_d^2 /
 * (h^2 S_d)), h = bandwidth_scale (one mean-shift step from the prediction: a
 * gross outlier gets w ~ 0 and moves nothing). Mode m's discounted robust
 * predictive log-likelihood of its prediction made `lag` samples before,
 *   L_m <- (1 - 1/test_memory) L_m - 1/2 (min(nu^2 / S, 9) + log(S / sigma^2)),
 * gives the probabilities p_m ~ exp(L_m / dispersion - complexity m); the
 * bank's value is sum_m p_m b_m. A mode more than `reseed` nats below the
 * leader is re-seeded from it. `reacquire` samples in a row outside the
 * chi-square(3) `gate` restart every filter on their mean; a smaller step is
 * found per axis by a CUSUM (change_threshold).
 *
 * The ensemble. Per member i and axis d, the discounted loss
 *   E_i,d <- (1 - 1/ensemble_memory) E_i,d + min(((y_d - x_i,d(k - lag)) / sigma_d)^2, 9).
 * Two mixtures of the members: A with the weights
 * w_i,d ~ exp(-sharpness / 2 ((1 - pool) E_i,d + pool mean_d' E_i,d')) (pool = 1:
 * one set of weights for the three axes), B with w_i,d ~ exp(-sharpness / 2
 * E_i,d) (each axis its own). A and B are scored the same lagged way and
 * mixed per axis by those scores, so that the axes share their evidence
 * where they follow the same kind of law and not where they do not. The
 * estimate is that mixture; its standard error the mixture's over the
 * members (rr_igmsra_weights gives the effective weights). The dominant mode
 * (rr_igmsra_mode) is the member with the largest weight summed over the
 * axes, or the bank's dominant mode when that member is the bank.
 *
 * Cost of a push, worst case: one update of each member (IGMSR's worst case
 * at its default W and K, IGMSR-T's single iteration over its default W, the
 * bank's RR_IGMSRA_MODES * 3 scalar 2-state updates, CVKF's and KF's), plus
 * (RR_IGMSRA_MEMBERS * 2 + 2) * 3 exponentials and (RR_IGMSRA_MEMBERS + 2) * 3 losses: no heap, no
 * recursion, bounded by the members' own bounds. Measured (bench/bench_core.c,
 * docs/benchmarks.md, and the Targets table of docs/results.md) against
 * IGMSR's worst case at W = 128, K = 10 in the same run: 2.2 to 2.3 times in
 * double and 2.0 to 2.3 times in float in this session's runs on the x86-64
 * build machine. sizeof(rr_igmsra)
 * is the whole state (it holds its members: 113 KB in the default double
 * build); with RR_IGMSRA_ENSEMBLE 0 it is the bank's, and a push the bank's
 * cost alone.
 */
#ifndef RADREG_IGMSRA_H
#define RADREG_IGMSRA_H

#include "radreg/cvkf.h"
#include "radreg/estimate.h"
#include "radreg/igmsr.h"
#include "radreg/igmsrt.h"
#include "radreg/kf.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Number of models in the bank. */
#define RR_IGMSRA_MODES 4
/** Largest `reacquire` accepted (size of the restart buffer). */
#define RR_IGMSRA_MAX_REACQUIRE 16u

/** Largest `lag` accepted (the rings of past estimates hold this many). */
#define RR_IGMSRA_MAX_LAG 16u
/** Members of the ensemble: the bank, IGMSR, IGMSR-T, CVKF, KF, the long
 *  window; the bank
 *  alone in a build with -DRADREG_IGMSRA_ENSEMBLE=OFF (RR_IGMSRA_ENSEMBLE 0:
 *  the firmware presets, where the members' windows would not fit the RAM). */
#if RR_IGMSRA_ENSEMBLE
#define RR_IGMSRA_MEMBERS 6
#else
#define RR_IGMSRA_MEMBERS 1
#endif
/** Dominant-mode ids that rr_igmsra_mode returns: the bank's modes
 *  (rr_igmsra_mode_id), then one per other member. */
#define RR_IGMSRA_MODE_IDS 9
/** Mixtures of the members: weights from the losses pooled over the axes
 *  (by `pool`), and from each axis's own. */
#define RR_IGMSRA_MIXTURES 2
/** Largest `long_window` accepted (the long-window member's ring). */
#define RR_IGMSRA_MAX_LONG 1024u

/** The models of the bank (rr_igmsra_mode). */
typedef enum rr_igmsra_mode_id {
    RR_IGMSRA_STILL = 0,
    RR_IGMSRA_LEVEL = 1,
    RR_IGMSRA_TREND = 2,
    RR_IGMSRA_FAST = 3,
    RR_IGMSRA_WINDOW = 4,   /**< member IGMSR dominates */
    RR_IGMSRA_LINE = 5,     /**< member IGMSR-T dominates */
    RR_IGMSRA_VELOCITY = 6, /**< member CVKF dominates */
    RR_IGMSRA_WALK = 7,     /**< member KF dominates */
    RR_IGMSRA_LONG = 8      /**< the long-window member dominates */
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
    uint32_t lag;            /**< samples between a prediction and the sample that scores it,
                                  1 .. RR_IGMSRA_MAX_LAG. Default 8 */
    uint32_t ensemble_memory;/**< memory of the members' losses, samples, 2 .. 65536.
                                  Default 4096 */
    rr_real pool;            /**< share of the axes' mean loss in the weights of the first
                                  mixture (the second uses each axis's own), 0 .. 1.
                                  Default 1: one set of weights for the three axes */
    rr_real sharpness;       /**< weights exp(-sharpness / 2 loss), > 0. Default 1 */
    uint32_t long_window;    /**< samples of the long-window member, 2 .. RR_IGMSRA_MAX_LONG.
                                  Default 1024 */
} rr_igmsra_config;

/** IGMSR-A state: caller-owned, no pointers (copyable); initialise with rr_igmsra_init. */
typedef struct rr_igmsra {
    rr_igmsra_config cfg; /**< the configuration */
    uint32_t count;      /**< samples accepted since init/reset */
    uint32_t used;       /**< samples since the last (re)start */
    uint32_t gated_run;  /**< samples in a row outside the dominant mode's gate */
    uint32_t restarts;   /**< re-acquisitions since init/reset */
    uint32_t dominant;   /**< bank mode with the largest probability summed over the axes */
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
    rr_real hb[RR_IGMSRA_MAX_LAG][RR_IGMSRA_MODES][3]; /**< ring: the modes' past levels */
    rr_real hc[RR_IGMSRA_MAX_LAG][RR_IGMSRA_MODES][3]; /**< ring: their past rates */
    rr_real hp[RR_IGMSRA_MAX_LAG][RR_IGMSRA_MODES][3]; /**< ring: their past P_bb */
    rr_time_us ht[RR_IGMSRA_MAX_LAG]; /**< ring: the times of those states */
    uint32_t h_head;  /**< next slot of the modes' ring */
    uint32_t h_len;   /**< its filled slots (cleared by a restart) */
    rr_sph bank_value;     /**< the bank's mixture (m, rad, rad) */
    rr_sph bank_std_error; /**< its standard error */
#if RR_IGMSRA_ENSEMBLE
    rr_igmsr m_igmsr;   /**< member 1 */
    rr_igmsrt m_igmsrt; /**< member 2 */
    rr_cvkf m_cvkf;     /**< member 3 */
    rr_kf m_kf;         /**< member 4 */
    rr_sph lring[RR_IGMSRA_MAX_LONG]; /**< member 5: its samples */
    rr_sph lsum;        /**< member 5: their sum */
    rr_sph lfresh;      /**< member 5: the sum of those written since the ring last wrapped */
    uint32_t lhead;     /**< member 5: next ring slot */
    uint32_t llen;      /**< member 5: samples held */
#endif
    rr_sph mvalue[RR_IGMSRA_MEMBERS]; /**< each member's estimate after the newest sample */
    rr_sph mstd[RR_IGMSRA_MEMBERS];   /**< and its standard error */
    uint32_t mvalid;                  /**< bit i: member i has an estimate */
    rr_sph mh[RR_IGMSRA_MAX_LAG][RR_IGMSRA_MEMBERS]; /**< ring: the members' past estimates */
    uint32_t mh_valid[RR_IGMSRA_MAX_LAG]; /**< ring: their mvalid bits */
    uint32_t e_head;  /**< next slot of the members' ring */
    uint32_t e_len;   /**< its filled slots */
    rr_real loss[RR_IGMSRA_MEMBERS][3];   /**< discounted lagged losses, >= 0 */
    rr_sph mix_h[RR_IGMSRA_MAX_LAG][RR_IGMSRA_MIXTURES]; /**< ring: the two mixtures' past values */
    rr_real mix_loss[RR_IGMSRA_MIXTURES][3];   /**< their discounted lagged losses, >= 0 */
    rr_real mix_weight[RR_IGMSRA_MIXTURES][3]; /**< their weights per axis */
    rr_real weight[RR_IGMSRA_MEMBERS][3]; /**< effective member weights per axis */
    uint32_t dominant_member; /**< member with the largest weight summed over the axes */
    rr_sph value; /**< the ensemble's estimate (m, rad, rad) */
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
 * gate 16.27 (chi-square(3) 99.9 %), reacquire 4, change_threshold 15, lag 8,
 * ensemble_memory 4096, pool 1, sharpness 1, long_window 1024. One configuration for every
 * scenario, chosen on training seeds 1000 and up (docs/igmsr-a.md gives the
 * commands). No-op for NULL cfg. O(1).
 */
void rr_igmsra_config_default(rr_igmsra_config *cfg, const rr_sph *sample_noise);
/** RR_OK, RR_E_CONFIG (a field outside its domain, NaN), RR_E_ARG (NULL). O(1). */
rr_status rr_igmsra_config_check(const rr_igmsra_config *cfg);
/** Check cfg, initialise the members with their defaults for cfg->noise and
 *  clear the state. RR_E_ARG, RR_E_CONFIG (state untouched). O(members' windows). */
rr_status rr_igmsra_init(rr_igmsra *s, const rr_igmsra_config *cfg);
/** Add a sample and update. Errors (state unchanged): RR_E_ARG (NULL),
 *  RR_E_STATE (not initialised), RR_E_NONFINITE, RR_E_TIME (before the
 *  newest sample). Bounded: see the cost above. */
rr_status rr_igmsra_push(rr_igmsra *s, const rr_sph *sample, rr_time_us t);
/** The ensemble's estimate; window = samples since the bank's last (re)start,
 *  iterations = IGMSR's last iteration count.
 *  RR_E_EMPTY before the first sample (out zeroed), RR_E_ARG for NULL. O(1). */
rr_status rr_igmsra_get(const rr_igmsra *s, rr_estimate *out);
/** The dominant mode (rr_igmsra_mode_id, < RR_IGMSRA_MODE_IDS: the bank's
 *  dominant mode when the bank has the largest weight, else the dominant
 *  member's id) and, if probs is not NULL, the bank's mode probabilities per
 *  axis (probs[mode * 3 + axis], RR_IGMSRA_MODES * 3 values). RR_E_EMPTY
 *  before the first sample, RR_E_ARG for NULL s or mode. O(1). */
rr_status rr_igmsra_mode(const rr_igmsra *s, uint32_t *mode, rr_real *probs);
/** The members' weights per axis (weights[member * 3 + axis],
 *  RR_IGMSRA_MEMBERS * 3 values; member 0 the bank). RR_E_EMPTY before the
 *  first sample, RR_E_ARG for NULL. O(1). */
rr_status rr_igmsra_weights(const rr_igmsra *s, rr_real *weights);
/** Short name of a mode id: "still", "level", "trend", "fast", "window",
 *  "line", "velocity", "walk", "long"; "?" otherwise. */
const char *rr_igmsra_mode_name(uint32_t mode);
/** Re-acquisitions since init or reset; 0 for NULL. O(1). */
uint32_t rr_igmsra_restarts(const rr_igmsra *s);
/** Forget all samples (the members' too), keep the configuration. No-op for NULL. */
void rr_igmsra_reset(rr_igmsra *s);
/** Shift the stored time by delta_us. RR_E_ARG for NULL. O(members' windows). */
rr_status rr_igmsra_shift_time(rr_igmsra *s, rr_time_us delta_us);
/** Validate a state: magic, configuration, finite values, covariances
 *  positive, probabilities and weights in [0, 1] summing to 1 per axis,
 *  losses finite and >= 0, indices in range, every member's own check.
 *  RR_OK, RR_E_STATE, RR_E_ARG. O(members' windows). */
rr_status rr_igmsra_check(const rr_igmsra *s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_IGMSRA_H */
