/** @file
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
 *  5. Time order (the one owner of it: a caller applies no rule of its
 *     own). Let "the others' time" be the newest accepted plot time of every
 *     other radar (and, for 5b, a plot of theirs held back as ahead). For a
 *     plot of radar r at t, in this order (rr_pairing_time_info tells which
 *     rule decided the latest push):
 *     a. |t| > RR_TIME_LIMIT_US: refused (RR_E_ARG, RR_TIME_OUT_OF_DOMAIN).
 *     b. Per radar (PROTOCOL.md): t must be after radar r's newest accepted
 *        plot. Otherwise refused (RR_E_TIME, RR_TIME_BACKWARDS: a duplicate,
 *        a reordered frame), except when t is more than track_timeout_us
 *        behind it:
 *        - and within track_timeout_us of the others' time: radar r's clock
 *          came back after a jump taken by 5c (a stuck timestamp bit, say).
 *          Its time is taken again (RR_TIME_RETURN): radar r's state newer
 *          than t is dropped (its pending plots newer than t are decided
 *          now, main tracks with plots at or after t forgotten), so a radar
 *          is never locked out by plots it sent itself;
 *        - of the main radar, and clock_reset_plots consecutive such plots,
 *          each within track_timeout_us after the previous one: the shared
 *          mission clock went back. Every stored time (tracks, pending plots,
 *          estimators, the per-radar times) is shifted by
 *          shift_us = t1 - newest - 1 (t1 the run's first plot, newest the
 *          newest plot of any radar), so that every radar's plots on the new
 *          clock come after its stored ones; the estimates and their sample
 *          ages are kept, and the plot is taken (RR_TIME_RESET). A caller holding estimators of its own
 *          shifts them by the same shift_us. Until then: RR_TIME_BACKWARDS.
 *     c. A plot more than track_timeout_us ahead of the others' time and of
 *        its own radar's newest plot is held back (RR_E_TIME, RR_TIME_AHEAD):
 *        one bad timestamp must not make every later plot of its radar look
 *        old. (A radar whose own clock runs on is never held back because
 *        another radar's clock lags.) jump_plots consecutive
 *        such plots, each within track_timeout_us after the previous one,
 *        with no plot of another radar accepted on the old time meanwhile,
 *        are the radar's clock: taken (RR_TIME_JUMP). A held-back plot
 *        counts as its radar's time for the others, so after an outage of
 *        the whole bus only the first plot to come back is lost.
 *     d. A radar's estimator restored (rr_pairing_restore_estimator) with a
 *        newest sample more than max_gap_us after its radar's first taken
 *        plot is newer than the data (an old log replayed, a reset clock):
 *        it is started cold (rr_pairing_time_info.cold_started).
 *     Rejected plots change nothing but counters and the runs of 5b and 5c.
 *
 *  6. Capacity. Beyond RR_MAX_TRACKS main-radar tracks or RR_MAX_PENDING
 *     pending plots the engine keeps registering with the tracks most
 *     useful for it: a new main track takes a free slot, else that of a
 *     track silent for longer than track_timeout_us (forgotten), else that
 *     of the stalest track silent for more than max_gap_us (it can no longer
 *     be interpolated across: stats.track_evictions); a track still being
 *     followed is never evicted, so a new track that finds no such slot is
 *     not kept (stats.tracks_refused) and the established ones keep pairing.
 *     A full pending list decides its oldest plot early (stats.forced).
 *     Each refusal or forced decision is a capacity drop; the first drop
 *     after track_timeout_us of main-radar time without any starts a
 *     capacity episode (stats.capacity_episodes, stats.capacity_exceeded
 *     set until the episode ends), so a caller can warn once per episode.
 *
 * Every plot pushed ends up in exactly one event (a sample or "unpaired"),
 * immediately or on a later push; nothing is dropped silently. When the
 * pending list is full the oldest pending plot is decided early.
 *
 * Memory: everything in rr_pairing (no heap): RR_MAX_RADARS estimators
 * (sizeof(rr_estimator) each), RR_MAX_TRACKS main-radar tracks and
 * RR_MAX_PENDING pending plots; nothing scales as radars x tracks. All
 * three limits are CMake cache variables (RADREG_MAX_*), baked into
 * rr_build.h. bench/rr_sizes prints sizeof(rr_pairing) for a build.
 */
#ifndef RADREG_PAIRING_H
#define RADREG_PAIRING_H

#include "radreg/estimator.h"
#include "radreg/platform.h"
#include "radreg/sample.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Plots kept per main-radar track for interpolation. */
#define RR_TRACK_HISTORY 4u
/** Default jump_plots (5c): consecutive plots of one radar, consistently
 *  ahead of the others by more than the track timeout, from which on the
 *  engine takes them as a clock jump. A stuck timestamp bit can corrupt a
 *  few frames in a row; a radar whose clock really jumped keeps agreeing. */
#define RR_PAIRING_JUMP_PLOTS 8u
/** Default clock_reset_plots (5b): consecutive main-radar plots, each more
 *  than the track timeout behind its newest, taken as a reset of the shared
 *  mission clock (regd's former REGD_CLOCK_RESET_PLOTS). */
#define RR_PAIRING_CLOCK_RESET_PLOTS 8u
/** Most events one push can produce (every pending plot, plus one). A
 *  caller that wants events passes a buffer of at least this many. */
#define RR_PAIRING_MAX_EVENTS ((size_t)RR_MAX_PENDING + 1u)

/** Engine configuration: radars, sites, noise, gates, the primary estimators
 *  (rr_pairing_config_default). */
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
    uint32_t jump_plots;             /**< >= 1: plots ahead taken as a clock jump (5c).
                                          Default RR_PAIRING_JUMP_PLOTS */
    uint32_t clock_reset_plots;      /**< >= 1: main-radar plots behind taken as a reset of the
                                          shared clock (5b). Default RR_PAIRING_CLOCK_RESET_PLOTS */
    rr_platform_config platform[RR_MAX_RADARS];   /**< extended model of each non-main radar
                                                       (radreg/platform.h); groups 0: off */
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
 * reacquire_after, jump_plots, clock_reset_plots, sample_method (0 linearised, 1 exact), min_cos_el,
 * max_abs_r, max_abs_az, max_abs_el; and platform_<key> for every non-main
 * radar's extended model (rr_platform_config_set keys, e.g. platform_site=1).
 * RR_E_ARG for NULL; RR_E_CONFIG for an unknown key, NaN, or a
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
#define RR_ALL_RADARS 0xFFu /**< every radar (rr_pairing_config_set_estimator's radar argument) */

/** What happened to a plot (rr_pair_event.kind). */
typedef enum rr_pair_event_kind {
    RR_PAIR_SAMPLE = 0,   /**< the plot was paired; sample pushed to its estimator */
    RR_PAIR_UNPAIRED = 1  /**< no partner within the gate and the gap */
} rr_pair_event_kind;

/** What became of one plot in a push (rr_pairing_push's events). */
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

/** Which time rule decided the latest push (pairing.h, 5.). */
typedef enum rr_time_verdict {
    RR_TIME_IN_ORDER = 0,      /**< after its radar's newest plot: taken */
    RR_TIME_OUT_OF_DOMAIN = 1, /**< |t| > RR_TIME_LIMIT_US: refused, RR_E_ARG (5a) */
    RR_TIME_BACKWARDS = 2,     /**< not after its radar's newest plot: refused, RR_E_TIME (5b) */
    RR_TIME_AHEAD = 3,         /**< far ahead of the other radars: held back, RR_E_TIME (5c) */
    RR_TIME_JUMP = 4,          /**< the radar's clock jumped ahead: taken (5c) */
    RR_TIME_RETURN = 5,        /**< the radar's clock came back to the others': taken (5b) */
    RR_TIME_RESET = 6          /**< the shared clock went back: every stored time shifted by
                                    shift_us, taken (5b) */
} rr_time_verdict;

/** What the time rules did on the latest push (rr_pairing_time_info). */
typedef struct rr_pairing_time {
    rr_time_verdict verdict;  /**< RR_TIME_IN_ORDER for a push refused before the time rules */
    rr_time_us shift_us;      /**< RR_TIME_RESET: the shift applied to every stored time (< 0) */
    uint8_t cold_started;     /**< 1: the plot's radar's restored estimator was newer than the
                                   data and was started cold (5d) */
} rr_pairing_time;

/** Counters since init. Every counter saturates at UINT32_MAX. */
typedef struct rr_pairing_stats {
    uint32_t plots[RR_MAX_RADARS];        /**< plots accepted, per radar */
    uint32_t samples[RR_MAX_RADARS];      /**< samples produced, per radar */
    uint32_t unpaired[RR_MAX_RADARS];     /**< plots of non-main radars left without a partner */
    uint32_t rejected[RR_STATUS_COUNT];   /**< plots rejected by push, indexed by -status */
    uint32_t estimator_rejects;           /**< samples the estimator refused */
    uint32_t forced;                      /**< pending plots decided early (list full): capacity */
    uint32_t reacquisitions;              /**< times a radar went back to the wide gate */
    uint32_t track_evictions;             /**< main tracks silent > max_gap_us replaced (table full) */
    /* time order (5.) */
    uint32_t time_backwards[RR_MAX_RADARS]; /**< refused: not after the radar's newest plot (5b) */
    uint32_t time_ahead[RR_MAX_RADARS];   /**< held back: far ahead of the others (5c) */
    uint32_t clock_jumps;                 /**< RR_TIME_JUMP verdicts */
    uint32_t clock_returns;               /**< RR_TIME_RETURN verdicts */
    uint32_t clock_resets;                /**< RR_TIME_RESET verdicts (shared clock went back) */
    uint32_t cold_starts;                 /**< restored estimators newer than the data (5d) */
    uint32_t estimator_resets;            /**< estimators that reset themselves on a non-finite
                                               estimate (their push returned RR_E_NONFINITE) */
    /* capacity (6.) */
    uint32_t tracks_refused;              /**< main plots of a new track not kept: table full of
                                               followed tracks */
    uint32_t capacity_episodes;           /**< capacity episodes started */
    uint32_t pending_high_water;          /**< most plots pending at once */
    uint8_t capacity_exceeded;            /**< 1 while a capacity episode lasts */
    rr_pairing_time last_time;            /**< not a counter: the latest push's time verdict
                                               (rr_pairing_time_info) */
} rr_pairing_stats;



/** One main-radar track: its recent positions for interpolation. Private to the engine. */
typedef struct rr_main_track {
    rr_time_us t[RR_TRACK_HISTORY];  /**< ring, chronological from `head` */
    rr_time_us last;                 /**< time of the newest entry */
    rr_vec3 p[RR_TRACK_HISTORY]; /**< positions (common ENU frame, metres), same ring as `t` */
    uint8_t head;                    /**< slot of the oldest entry */
    uint8_t n; /**< entries in the ring */
    uint8_t used; /**< 1: the slot holds a track */
    uint16_t number; /**< the main radar's track number */
} rr_main_track;

/** A plot waiting for its partner. Private to the engine. */
typedef struct rr_pending {
    rr_plot plot; /**< the plot, as pushed */
    rr_vec3 x;               /**< the plot's point in the common frame */
    rr_real reach;           /**< no plausible partner is further from x; 0: unbounded */
    rr_sph best_sample;      /**< best candidate within the gate */
    rr_sph wide_sample;      /**< best candidate within the bias_prior gate */
    rr_real best_chi2; /**< chi-square of best_sample */
    rr_real wide_chi2; /**< chi-square of wide_sample */
    rr_status last_reject; /**< why the last candidate was refused */
    uint16_t best_track; /**< track of best_sample */
    uint16_t wide_track; /**< track of wide_sample */
    uint8_t has_candidate; /**< 1: best_sample is set */
    uint8_t has_wide; /**< 1: wide_sample is set */
    rr_platform_geom best_geom; /**< geometry of best_sample (extended model) */
    rr_platform_geom wide_geom; /**< geometry of wide_sample */
} rr_pending;

/** The pairing engine: tracks, pending plots, the primary estimators, counters.
 *  Caller-owned (large: see bench/rr_sizes); initialise with rr_pairing_init. Fields are
 *  private: use the functions. */
typedef struct rr_pairing {
    rr_pairing_config cfg; /**< configuration, copied at init */
    rr_main_track main[RR_MAX_TRACKS]; /**< main-radar tracks, interpolated for pairing */
    rr_pending pending[RR_MAX_PENDING];  /**< slots */
    uint16_t order[RR_MAX_PENDING];      /**< slot indices: the first n_pending by plot time */
    uint32_t n_pending; /**< plots pending in `pending` */
    rr_time_us main_latest;              /**< newest main-radar plot time */
    rr_time_us expired_at;               /**< main_latest at the last expiry sweep */
    rr_time_us last_drop;                /**< main_latest at the latest capacity drop */
    rr_time_us latest[RR_MAX_RADARS];    /**< newest accepted plot time per radar */
    uint8_t any_latest[RR_MAX_RADARS]; /**< 1 once `latest` of that radar is valid */
    uint8_t restored[RR_MAX_RADARS];     /**< estimator restored, not yet checked against data */
    rr_time_us ahead_last[RR_MAX_RADARS];/**< newest plot held back as ahead */
    uint32_t ahead_run[RR_MAX_RADARS];   /**< consecutive consistent plots ahead */
    rr_time_us behind_last[RR_MAX_RADARS];/**< newest main plot held back as behind (5b) */
    uint32_t behind_run[RR_MAX_RADARS];  /**< consecutive consistent plots far behind */
    rr_time_us behind_first;             /**< the main radar's first plot of that run */
    uint8_t reacquiring[RR_MAX_RADARS];  /**< gating with bias_prior again */
    uint32_t starved[RR_MAX_RADARS];     /**< consecutive plots paired only in the wide gate */
    uint32_t reacquired[RR_MAX_RADARS];  /**< consecutive consistent samples while re-acquiring */
    uint8_t any_main; /**< 1 once a main-radar plot was accepted */
    rr_estimator est[RR_MAX_RADARS]; /**< primary estimator of each radar (unused for the main radar) */
    rr_platform plat[RR_MAX_RADARS];     /**< extended model of each non-main radar */
    rr_pairing_stats stats; /**< counters (rr_pairing_get_stats) */
    uint32_t magic; /**< set by init; rr_pairing_check refuses a state without it */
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
 * but the counters (stats.rejected and the time counters, and the runs of
 * plots ahead or behind that recognise a clock jump or reset): RR_E_ARG
 * (NULL, capacity too small, radar not configured, elevation beyond
 * +-pi/2, |t| > RR_TIME_LIMIT_US), RR_E_NONFINITE, RR_E_RANGE (range <= 0),
 * RR_E_TIME (not after the previous plot of its radar: a duplicate, a
 * reordered frame or a clock that went backwards; or more than
 * track_timeout_us ahead of every other radar; see 5. above).
 * rr_pairing_time_info says which time rule decided.
 *
 * Worst-case cost: O(RR_MAX_PENDING * (RR_MAX_TRACKS + RR_TRACK_HISTORY))
 * sample computations and checks, plus at most RR_MAX_PENDING + 1 estimator
 * pushes (each O(W*K) for IGMSR); a clock reset (5b) adds one shift of every
 * stored time, O(RR_MAX_TRACKS + RR_MAX_PENDING + RR_MAX_RADARS * W).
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
 * wrapped into [0, 2 pi), elevation clamped to +-pi/2). With radar j's
 * extended model on, the full model instead (rr_platform_correct_plot: bias,
 * tilt and site offset; the clock offset moves out->t). Plots of the main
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

/**
 * Radar j's extended-model parameters (radreg/platform.h): guarded values,
 * standard errors and status. With the model off for that radar every
 * status is RR_PARAM_OFF. RR_E_ARG for NULL, an unconfigured radar or the
 * main radar. O(1).
 */
rr_status rr_pairing_platform(const rr_pairing *e, uint8_t radar, rr_platform_estimate *out);

/** Radar j's extended-model state, read-only (for saving it). NULL as
 *  rr_pairing_estimator. O(1). */
const rr_platform *rr_pairing_platform_state(const rr_pairing *e, uint8_t radar);

/**
 * Restore radar's extended-model state (one read back from a file, e.g.
 * rr_pairing_platform_state saved by regd). The state must pass
 * rr_platform_check and carry the configuration the engine holds for that
 * radar, field by field (else RR_E_CONFIG: a state of another model is not
 * mixed in); the model must be on for the radar. RR_E_ARG for NULL or a
 * radar that is not registered, RR_E_STATE for a state that fails the
 * check. On error the engine is unchanged. O(RR_PLATFORM_NSTATE^2).
 */
rr_status rr_pairing_set_platform(rr_pairing *e, uint8_t radar, const rr_platform *state);

/** Counters since init. O(1). */
const rr_pairing_stats *rr_pairing_get_stats(const rr_pairing *e);

/** What the time rules (5.) did on the latest rr_pairing_push: the verdict,
 *  the shift of a clock reset, a cold start. A caller that keeps estimators
 *  of its own applies the same: rr_estimator_shift_time(shift_us) on
 *  RR_TIME_RESET, a cold start of that radar's on cold_started. RR_E_ARG
 *  for NULL or an uninitialised engine. O(1). */
rr_status rr_pairing_time_info(const rr_pairing *e, rr_pairing_time *out);

/** Shift every stored time (tracks, pending plots, estimators) by delta_us.
 *  Times saturate at +-RR_TIME_LIMIT_US. The engine does this itself on a
 *  reset of the shared clock (5b); a caller needs it only for a clock it
 *  knows moved. RR_E_ARG for NULL. O(size). */
rr_status rr_pairing_shift_time(rr_pairing *e, rr_time_us delta_us);

/** Sample noise per axis of a pair of radars: sqrt(a^2 + b^2). No-op on NULL. */
void rr_sample_noise(const rr_sph *noise_a, const rr_sph *noise_b, rr_sph *out);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_PAIRING_H */
