/*
 * radreg plot pairing engine: turns the asynchronous plot streams of up to
 * RR_MAX_RADARS radars into bias samples of each radar j against the main
 * radar, feeds them to radar j's estimator, and corrects radar j's plots
 * with its current relative bias estimate.
 *
 * How a plot of radar j becomes a sample:
 *
 *  1. Time alignment. Radars scan asynchronously, so the main radar has no
 *     plot at the time t of radar j's plot. The engine keeps the last
 *     RR_TRACK_HISTORY plots of every main-radar track and interpolates the
 *     track linearly (in the common frame) to t, between its two plots that
 *     bracket t, if they are at most max_gap_us apart. It never extrapolates.
 *     A plot of radar j waits (in a fixed pending list of RR_MAX_PENDING)
 *     until every main track that could still bracket it has a plot at or
 *     after t, or the main radar's time has passed t + max_gap_us.
 *
 *  2. Association. Track numbers differ between radars, so the partner is
 *     found by gated nearest neighbour: for each main track that brackets t,
 *     the candidate sample d (see radreg/sample.h) minus radar j's current
 *     estimate b is normalised per axis by sqrt(sigma_j^2 + sigma_main^2 +
 *     u^2), with u the estimate's standard error (or bias_prior until the
 *     estimator holds min_count_for_gate samples), and the candidate with
 *     the smallest chi-square below gate_chi2 is taken. Comparing in radar
 *     j's spherical coordinates after removing the current bias estimate is
 *     the same as comparing positions in the common frame after correction,
 *     with range-independent angle gates.
 *
 *  3. The sample goes to radar j's estimator at time t. Samples of one radar
 *     are produced in time order (the estimators require it).
 *
 *  4. Re-acquisition. A gate centred on a wrong estimate (after a large step
 *     of the bias, say) would refuse every later pair and starve the
 *     estimator for ever. So the engine also remembers, for each plot, the
 *     best candidate within the wide bias_prior gate; after reacquire_after
 *     consecutive plots of radar j paired only that way, it takes such
 *     candidates as samples (gating with bias_prior) until
 *     min_count_for_gate samples in a row are consistent with the estimate
 *     again.
 *
 *  5. Clock glitches. A plot stamped more than track_timeout_us ahead of the
 *     newest plot of every other radar is held back (RR_E_TIME): one bad
 *     timestamp must not make every later plot of its radar look old. A
 *     plot held back this way counts as its radar's newest for the others,
 *     and a second consistent plot of the same radar is taken (a clock jump,
 *     RR_PAIRING_JUMP_PLOTS), so after an outage of the whole bus longer than
 *     the timeout only the first plot to come back is lost.
 *
 * Every plot pushed ends up in exactly one event (a sample or "unpaired"),
 * immediately or on a later push; nothing is dropped silently. When the
 * pending list is full the oldest pending plot is decided early.
 *
 * Memory: everything in rr_pairing (no heap); sizeof is dominated by
 * RR_MAX_RADARS estimators (sizeof(rr_estimator) each).
 */
#ifndef RADREG_PAIRING_H
#define RADREG_PAIRING_H

#include "radreg/estimator.h"
#include "radreg/sample.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Plots kept per main-radar track for interpolation. */
#define RR_TRACK_HISTORY 4u
/** Consecutive plots of one radar, consistently ahead of the others by more
 *  than the track timeout (each within the timeout of the previous one), from
 *  which on the engine takes them as a clock jump: a corrupted timestamp is
 *  one plot; two in a row that agree are the radar's clock. */
#define RR_PAIRING_JUMP_PLOTS 2u
/** Most events one push can produce (every pending plot, plus one). A
 *  caller that wants events passes a buffer of at least this many. */
#define RR_PAIRING_MAX_EVENTS ((size_t)RR_MAX_PENDING + 1u)

typedef struct rr_pairing_config {
    uint8_t main_radar;              /**< id of the main radar, in radar_mask */
    uint32_t radar_mask;             /**< bit i set: radar i is configured (main included) */
    rr_vec3 site[RR_MAX_RADARS];     /**< site of each radar in the common frame, metres */
    rr_sph noise[RR_MAX_RADARS];     /**< 1-sigma measurement noise of each radar */
    rr_time_us max_gap_us;           /**< longest main-track gap interpolated across. Default 10 s */
    rr_time_us track_timeout_us;     /**< a track silent this long is forgotten. Default 60 s */
    rr_real gate_chi2;               /**< association gate, chi-square 3 dof. Default 16.27 (99.9 %) */
    rr_sph bias_prior;               /**< 1-sigma of the bias before the estimate is trusted.
                                          Default (800 m, 2 deg, 2 deg) */
    uint32_t min_count_for_gate;     /**< samples before the estimate's own std error is used
                                          for gating. Default 20 */
    uint32_t reacquire_after;        /**< consecutive plots of a radar refused by the gate but
                                          within the bias_prior gate before the engine goes
                                          back to the bias_prior gate (re-acquisition). Default 10 */
    rr_sample_config sample;         /**< sample method and rejection bounds */
    rr_estimator_config estimator[RR_MAX_RADARS]; /**< estimator of each non-main radar */
} rr_pairing_config;

/**
 * Defaults for a configuration: radars in radar_mask, the main radar, their
 * sites and measurement noises (arrays indexed by radar id, RR_MAX_RADARS
 * long), and one estimator kind for every non-main radar with its defaults
 * for that radar's sample noise (rr_sample_noise). Other fields as documented.
 * Errors: RR_E_ARG (NULL), RR_E_CONFIG (main not in mask, bad kind). O(RR_MAX_RADARS).
 */
rr_status rr_pairing_config_default(rr_pairing_config *cfg, uint32_t radar_mask,
                                    uint8_t main_radar, const rr_vec3 *sites,
                                    const rr_sph *noises, rr_estimator_kind kind);

/** RR_OK, RR_E_ARG or RR_E_CONFIG (with the first offending field's cause). */
rr_status rr_pairing_config_check(const rr_pairing_config *cfg);

/**
 * Set one engine parameter by name, in SI units, as a configuration file or
 * a binding would: max_gap_s, track_timeout_s (seconds), gate_chi2,
 * bias_prior_r, bias_prior_az, bias_prior_el, min_count_for_gate,
 * reacquire_after, sample_method (0 linearised, 1 exact), min_cos_el,
 * max_abs_r, max_abs_az, max_abs_el. RR_E_ARG for NULL; RR_E_CONFIG for an unknown key, NaN, or a
 * non-integer where an integer is needed. Ranges are checked by
 * rr_pairing_config_check / rr_pairing_init. O(number of keys).
 */
rr_status rr_pairing_config_set(rr_pairing_config *cfg, const char *key, double value);

/**
 * Set an estimator parameter (rr_estimator_config_set keys) for radar
 * `radar`, or for every non-main configured radar when radar is
 * RR_ALL_RADARS. Errors as rr_estimator_config_set; RR_E_ARG for a radar
 * out of range.
 */
rr_status rr_pairing_config_set_estimator(rr_pairing_config *cfg, uint8_t radar,
                                          const char *key, double value);
#define RR_ALL_RADARS 0xFFu

typedef enum rr_pair_event_kind {
    RR_PAIR_SAMPLE = 0,   /**< the plot was paired; sample pushed to its estimator */
    RR_PAIR_UNPAIRED = 1  /**< no partner within the gate and the gap */
} rr_pair_event_kind;

typedef struct rr_pair_event {
    rr_plot plot;          /**< the plot of radar j */
    rr_sph sample;         /**< RR_PAIR_SAMPLE: the bias sample */
    rr_real chi2;          /**< RR_PAIR_SAMPLE: its association chi-square */
    uint16_t main_track;   /**< RR_PAIR_SAMPLE: the main radar's track number */
    uint8_t kind;          /**< rr_pair_event_kind */
    uint8_t forced;        /**< decided early because the pending list was full */
    uint8_t wide;          /**< RR_PAIR_SAMPLE taken in the bias_prior gate (re-acquisition) */
    rr_status status;      /**< SAMPLE: the estimator's push status; UNPAIRED: RR_E_NOPAIR, or
                                the last rejection of a candidate sample (e.g. RR_E_IMPLAUSIBLE) */
} rr_pair_event;

typedef struct rr_pairing_stats {
    uint32_t plots[RR_MAX_RADARS];        /**< plots accepted, per radar */
    uint32_t samples[RR_MAX_RADARS];      /**< samples produced, per radar */
    uint32_t unpaired[RR_MAX_RADARS];     /**< plots of non-main radars left without a partner */
    uint32_t rejected[RR_STATUS_COUNT];   /**< plots rejected by push, indexed by -status */
    uint32_t estimator_rejects;           /**< samples the estimator refused */
    uint32_t forced;                      /**< pending plots decided early (list full) */
    uint32_t reacquisitions;              /**< times a radar went back to the wide gate */
    uint32_t track_evictions;             /**< tracks dropped to make room (tables full) */
} rr_pairing_stats;

typedef struct rr_main_track {
    rr_time_us t[RR_TRACK_HISTORY];  /* ring, chronological from `head` */
    rr_time_us last;                 /* time of the newest entry */
    rr_vec3 p[RR_TRACK_HISTORY];
    uint8_t head;                    /* slot of the oldest entry */
    uint8_t n;
    uint8_t used;
    uint16_t number;
} rr_main_track;

typedef struct rr_radar_track {
    rr_time_us t_last;
    uint16_t number;
    uint8_t used;
} rr_radar_track;

typedef struct rr_pending {
    rr_plot plot;
    rr_vec3 x;               /* the plot's point in the common frame */
    rr_real reach;           /* no plausible partner is further from x; 0: unbounded */
    rr_sph best_sample;      /* best candidate within the gate */
    rr_sph wide_sample;      /* best candidate within the bias_prior gate */
    rr_real best_chi2;
    rr_real wide_chi2;
    rr_status last_reject;
    uint16_t best_track;
    uint16_t wide_track;
    uint8_t has_candidate;
    uint8_t has_wide;
} rr_pending;

typedef struct rr_pairing {
    rr_pairing_config cfg;
    rr_main_track main[RR_MAX_TRACKS];
    rr_radar_track tracks[RR_MAX_RADARS][RR_MAX_TRACKS]; /* non-main radars: order checks */
    rr_pending pending[RR_MAX_PENDING];  /* slots */
    uint8_t order[RR_MAX_PENDING];       /* slot indices: the first n_pending by plot time */
    uint32_t n_pending;
    rr_time_us main_latest;              /* newest main-radar plot time */
    rr_time_us now;                      /* newest plot time of any radar */
    rr_time_us expired_at;               /* `now` at the last expiry sweep */
    rr_time_us decided[RR_MAX_RADARS];   /* newest decided plot time per radar */
    uint8_t any_decided[RR_MAX_RADARS];
    rr_time_us latest[RR_MAX_RADARS];    /* newest accepted plot time per radar */
    uint8_t any_latest[RR_MAX_RADARS];
    rr_time_us ahead_last[RR_MAX_RADARS];/* newest plot held back as ahead */
    uint32_t ahead_run[RR_MAX_RADARS];   /* consecutive consistent plots ahead */
    uint8_t reacquiring[RR_MAX_RADARS];  /* gating with bias_prior again */
    uint32_t starved[RR_MAX_RADARS];     /* consecutive plots paired only in the wide gate */
    uint32_t reacquired[RR_MAX_RADARS];  /* consecutive consistent samples while re-acquiring */
    uint8_t any_main;
    rr_estimator est[RR_MAX_RADARS];
    rr_pairing_stats stats;
    uint32_t magic;
} rr_pairing;

/** Check cfg and initialise the engine and every non-main radar's
 *  estimator. Errors: RR_E_ARG, RR_E_CONFIG (engine untouched). O(RR_MAX_RADARS). */
rr_status rr_pairing_init(rr_pairing *e, const rr_pairing_config *cfg);

/**
 * Push one plot of any configured radar. Plots of the main radar extend its
 * tracks (and may decide pending plots); plots of other radars are paired.
 *
 * `events` receives the plots decided by this push (see rr_pair_event); pass
 * NULL and capacity 0 to ignore them, or a buffer of at least
 * RR_PAIRING_MAX_EVENTS. *n_events (may be NULL) receives their number.
 *
 * Returns RR_OK if the plot was accepted. A rejected plot changes nothing
 * but the counters (stats.rejected, and the run of plots ahead that
 * recognises a clock jump): RR_E_ARG (NULL, capacity too small,
 * radar not configured, elevation beyond +-pi/2), RR_E_NONFINITE,
 * RR_E_RANGE (range <= 0), RR_E_TIME (not after the previous plot of its
 * track, or, for a non-main radar, older than its newest decided plot: a
 * duplicate, a reordered frame or a clock that went backwards; or more than
 * track_timeout_us ahead of every other radar, see 5. above).
 *
 * Worst-case cost: O(RR_MAX_PENDING * (RR_MAX_TRACKS + RR_TRACK_HISTORY))
 * sample computations and checks, plus at most RR_MAX_PENDING + 1 estimator
 * pushes (each O(W*K) for IGMSR).
 */
rr_status rr_pairing_push(rr_pairing *e, const rr_plot *plot, rr_pair_event *events,
                          size_t capacity, size_t *n_events);

/**
 * Decide every pending plot now (end of a replay, or before a shutdown), as
 * if the main radar's time had passed them all. Same event contract.
 * RR_E_ARG for NULL e or a too small buffer. O(RR_MAX_PENDING) estimator pushes.
 */
rr_status rr_pairing_flush(rr_pairing *e, rr_pair_event *events, size_t capacity,
                           size_t *n_events);

/**
 * Correct a plot with its radar's relative bias estimate: m - b (azimuth
 * wrapped into [0, 2 pi), elevation clamped to +-pi/2). Plots of the main
 * radar are copied unchanged (RR_OK). For a radar without an estimate yet
 * the plot is copied unchanged and RR_E_EMPTY returned. RR_E_ARG for NULL or
 * an unconfigured radar. `out` may alias `in`. O(1).
 */
rr_status rr_pairing_correct(const rr_pairing *e, const rr_plot *in, rr_plot *out);

/**
 * rr_pairing_correct with a given bias instead of the estimator's current
 * estimate (regd corrects with the last published, quantised estimate):
 * m - bias, azimuth wrapped into [0, 2 pi), elevation clamped to +-pi/2.
 * Main-radar plots are copied unchanged (RR_OK). RR_E_RANGE (plot copied
 * unchanged) when the corrected range is not positive; RR_E_ARG for NULL or
 * an unconfigured radar. `out` may alias `in`. O(1).
 */
rr_status rr_pairing_correct_by(const rr_pairing *e, const rr_plot *in, const rr_sph *bias,
                                rr_plot *out);

/** Radar j's current estimate (as rr_estimator_get). RR_E_ARG for NULL, an
 *  unconfigured radar or the main radar. O(1). */
rr_status rr_pairing_estimate(const rr_pairing *e, uint8_t radar, rr_estimate *out);

/** Radar j's estimator, read-only (for saving its state). NULL for NULL e,
 *  an unconfigured radar or the main radar. O(1). */
const rr_estimator *rr_pairing_estimator(const rr_pairing *e, uint8_t radar);

/**
 * Replace radar j's estimator state (a warm start from a saved state). The
 * state must pass rr_estimator_check and be of the configured kind.
 * Errors: RR_E_ARG (NULL, unconfigured or main radar), RR_E_STATE (invalid
 * state or other kind; nothing changed). O(W).
 */
rr_status rr_pairing_restore_estimator(rr_pairing *e, uint8_t radar, const rr_estimator *state);

/** Counters since init. O(1). */
const rr_pairing_stats *rr_pairing_get_stats(const rr_pairing *e);

/** Shift every stored time (tracks, pending plots, estimators) by delta_us,
 *  for a caller that detected a jump of the shared clock. O(size). */
rr_status rr_pairing_shift_time(rr_pairing *e, rr_time_us delta_us);

/** Sample noise per axis of a pair of radars: sqrt(a^2 + b^2). No-op on NULL. */
void rr_sample_noise(const rr_sph *noise_a, const rr_sph *noise_b, rr_sph *out);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_PAIRING_H */
