/*
 * regd pipeline: everything between "a frame was received" and "frames to
 * send", independent of where frames come from (SocketCAN or a candump log)
 * and of which clock drives it (CLOCK_MONOTONIC live, the log's timestamps
 * in replay). live.c and replay.c feed it; it never blocks.
 *
 * Per frame (regd_daemon_frame, pipeline.c): count it, classify it once,
 * join plot parts (rr_can_asm_push_classified), pair it (rr_pairing, inside
 * the estimator bank, bank.c; the engine alone decides time order, pairing.h
 * 5., and regd follows its verdict: rr_pairing_time_info),
 * feed the samples to every estimator of the bank, write the estimate
 * updates as JSON lines (report.c), and publish the corrected plot
 * (publish.c, corrected through rr_pairing_correct_by). On timers
 * (regd_daemon_advance, timers.c): bias estimates, the heartbeat burst, the
 * periodic state save (through the save hook the application installs),
 * the assembler's expiry of stale parts.
 *
 * Memory: all static (the cores are ~3 MB each: one estimator bank);
 * nothing is allocated. One daemon per process.
 */
#ifndef REGD_PIPELINE_H
#define REGD_PIPELINE_H

#include <stdint.h>
#include <stdio.h>

#include "bank.h"
#include "config.h"
#include "radreg/can_codec.h"
#include "stats.h"

/** Where published frames go. send() returns 0, or -1 if the frame could
 *  not be sent (counted in the heartbeat's TxDrops). t_us is the daemon's
 *  clock (the log's time in replay). */
typedef struct regd_sink {
    int (*send)(void *ctx, const rr_can_frame *f, int64_t t_us);
    void *ctx;
} regd_sink;

/** What a configuration (re)load rebuilds: the estimator bank and the
 *  correction in use. */
typedef struct regd_core {
    regd_bank bank;
    rr_sph applied[RR_MAX_RADARS];   /**< the correction in use: the last published primary
                                          estimate, as its Bias frame carries it */
    uint8_t applied_ok[RR_MAX_RADARS];
} regd_core;

struct regd_daemon;

/** Where the state is saved: the application installs it (persist.c's
 *  regd_persist_hook); the save timer and the stop call it. Returns 0 when
 *  the state was written (counted in saves), -1 otherwise. */
typedef struct regd_save_hook {
    int (*save)(void *ctx, const struct regd_daemon *d, const char *path);
    void *ctx;
} regd_save_hook;

/** Counters. hb[] are the heartbeat's (indexed by rr_can_hb_page, 1..10,
 *  wrap at 2^32); the rest appear in the status line and --stats. */
typedef struct regd_counters {
    uint32_t hb[RR_CAN_HB_PAGE_COUNT];
    uint64_t frames_read;          /**< frames handed to regd_daemon_frame */
    uint64_t frames_done;          /**< frames whose handling finished (== read: nothing lost) */
    uint64_t plots;                /**< whole plots out of the assembler */
    uint64_t plots_accepted;       /**< of which accepted by the pairing engine */
    uint64_t corrected;            /**< corrected plots published */
    uint64_t corr_unrepresentable; /**< corrected plot outside the DBC ranges: not sent */
    uint64_t bias_unrepresentable; /**< estimate outside the DBC ranges: not sent */
    uint64_t ignored;              /**< protocol frames not for regd (CorrPlot, Bias, Heartbeat) */
    uint64_t unconfigured;         /**< plot frames of radars not configured (also UnknownId) */
    uint64_t rx_time_backwards;    /**< receive times that went backwards (replay: log order) */
    uint64_t estimate_updates;     /**< estimator updates (one JSON line each) */
    uint64_t bias_published;       /**< Bias estimates sent (two frames each) */
    uint64_t heartbeats;           /**< heartbeat bursts sent */
    uint64_t saves;                /**< state files written */
    uint64_t clock_resets;         /**< mission clock resets followed (RR_TIME_RESET verdicts) */
    uint64_t no_sample_warnings;   /**< radars whose plots gave no sample for no_sample_warn_s */
    uint64_t timer_reanchors;      /**< timers re-anchored instead of catching up */
    uint64_t clock_backs;          /**< receive clock went back > REGD_CLOCK_BACK_US: followed */
    uint64_t clock_jumps;          /**< radar clock jumps taken (RR_TIME_JUMP verdicts) */
    uint64_t clock_returns;        /**< radar clocks taken back (RR_TIME_RETURN verdicts) */
    uint64_t estimates_write_errors; /**< --estimates-out writes that failed (lines lost; main.c) */
} regd_counters;

enum { REGD_T_HEARTBEAT, REGD_T_BIAS, REGD_T_SAVE, REGD_T_EXPIRE, REGD_T_COUNT };

/** A timer this many periods behind the clock fires once now and is
 *  re-anchored there (counted in timer_reanchors) instead of catching up. */
#define REGD_CATCH_UP_PERIODS 3
/** A receive time this far behind the daemon clock moves the clock back to
 *  it (counted in clock_backs): one frame stamped far ahead must not freeze
 *  every timer for the rest of a log. Less is reordering: handled at the
 *  latest time seen (rx_time_backwards). */
#define REGD_CLOCK_BACK_US (10ll * 1000000ll)

typedef struct regd_timer {
    int64_t period_us; /**< 0: off */
    int64_t next_us;
} regd_timer;

#define REGD_MAX_LINKS 4

typedef struct regd_daemon {
    const regd_config *cfg;
    regd_core *core;
    rr_can_asm as;
    regd_counters n;
    regd_sink out;
    FILE *estimates;               /**< JSON lines, or NULL */
    char state_path[REGD_PATH_SIZE]; /**< "" = no state file */
    regd_save_hook save;           /**< {NULL, NULL}: nothing is saved */
    /* kept across reloads */
    rr_pairing_stats pair_base;    /**< the engines' counters before the current one (a reload
                                        that rebuilds the engine adds its counters here) */
    uint32_t capacity_warned;      /**< capacity episodes already warned about */
    struct {                       /**< per radar: plots without a sample ([status] no_sample_warn_s) */
        int64_t since_us;          /**< daemon clock of the first plot since the last sample */
        uint32_t samples;          /**< the radar's sample count then */
        uint32_t plots;            /**< plots since */
        uint8_t armed, warned;
    } no_sample[RR_MAX_RADARS];
    uint8_t bias_counter[RR_MAX_RADARS];
    uint8_t corr_counter[RR_MAX_RADARS];
    uint32_t hb_sequence;
    uint8_t any_main_plot;
    uint8_t link_down[REGD_MAX_LINKS]; /**< set by the I/O loop */
    uint8_t bus_off[REGD_MAX_LINKS];
    uint8_t stopping;
    uint8_t started;
    uint32_t logged;               /**< first-occurrence log lines already written (bits) */
    int64_t now_us;                /**< daemon clock */
    int64_t wall_us;               /**< wall clock of the current frame (JSON rx_us) */
    regd_timer timers[REGD_T_COUNT];
    /* latency of the corrected plots (--stats) */
    regd_hist latency;
    int64_t t_in_ns;               /**< CLOCK_MONOTONIC when the current frame was read */
} regd_daemon;

/** Result bits of regd_daemon_frame. */
#define REGD_FRAME_BUS_OFF 0x1 /**< an error frame said bus-off (live: restart the controller) */

/** Initialise with `cfg` (cold: no estimator state). `cfg` must stay valid
 *  until the next reload. `state_path` ("" or NULL: none) is where the state
 *  is saved. Returns 0, -1 if the core refused it (logged). */
int regd_daemon_init(regd_daemon *d, const regd_config *cfg, const char *state_path,
                     regd_sink out, FILE *estimates);

/** Start the timers at now_us: the heartbeat and the bias estimates are
 *  published at once, then every period; the first save after save_period. */
void regd_daemon_start(regd_daemon *d, int64_t now_us, int64_t wall_us);

/** Run every timer due at or before now_us, in time order, each at its own
 *  due time. The clock never goes back: an earlier now_us is ignored. */
void regd_daemon_advance(regd_daemon *d, int64_t now_us);

/** Earliest due time of a timer (for the live loop's epoll timeout). */
int64_t regd_daemon_next_due(const regd_daemon *d);

/** Handle one received frame (data or error frame) at now_us on the
 *  daemon's clock (wall_us for the JSON rx_us) from link `link`. Returns
 *  REGD_FRAME_* bits. Never fails: every outcome is counted. */
int regd_daemon_frame(regd_daemon *d, const rr_can_frame *f, int64_t now_us, int64_t wall_us,
                      unsigned link);

/** Install the save hook (none after init: nothing is saved). */
void regd_daemon_set_save_hook(regd_daemon *d, regd_save_hook hook);

/** Stop: decide the pending plots (rr_pairing_flush), publish the final
 *  estimates and a heartbeat burst with state Stopping, save the state
 *  (through the save hook). */
void regd_daemon_stop(regd_daemon *d);

/** Apply a new (valid) configuration: decide the pending plots, rebuild
 *  the core, keep the estimator states whose registration configuration is
 *  unchanged (regd_config_reg_hash), reset the others; keep the counters
 *  and the assembler. Returns 0, -1 if the core refused it (old one kept). */
int regd_daemon_reload(regd_daemon *d, const regd_config *cfg, const char *state_path);

/** Publish every estimate now (also the timer's action). */
void regd_daemon_publish_bias(regd_daemon *d, int64_t t_us);
/** Send one heartbeat burst (pages 0..10) now. */
void regd_daemon_heartbeat(regd_daemon *d, int64_t t_us);

/** Heartbeat state now (rr_can_hb_state). */
int regd_daemon_state(const regd_daemon *d);

/** Estimator `slot` of radar `radar` (0: the primary), or NULL. */
const rr_estimator *regd_daemon_estimator(const regd_daemon *d, uint8_t radar, unsigned slot);

/** Bias status (rr_can_bias_status) of an estimator at now_us. */
int regd_daemon_est_status(const regd_daemon *d, uint8_t radar, unsigned slot, int64_t now_us);

/** Write one estimate as a JSON line ("event": update, restored, reset). */
void regd_daemon_json(regd_daemon *d, const char *event, uint8_t radar, unsigned slot);

/** The status line (SIGUSR1), one line, into buf; returns buf. */
const char *regd_daemon_status_line(const regd_daemon *d, char *buf, size_t size);

/** Replace an estimator's state (state file, reload). The state must be of
 *  the slot's kind and pass rr_estimator_check. 0 on success, -1 if not. */
int regd_daemon_set_estimator(regd_daemon *d, uint8_t radar, unsigned slot,
                              const rr_estimator *state);

/** The pairing engine's counters since regd started: those of the engines
 *  a reload replaced plus the current one's (each saturating at
 *  UINT32_MAX; pending_high_water the highest; last_time the current). */
void regd_daemon_pair_totals(const regd_daemon *d, rr_pairing_stats *out);

/** A replay log line that is not a frame (counted in ParseErrors). */
void regd_daemon_parse_error(regd_daemon *d);

/** Name of a bias status ("converging", ...). */
const char *regd_bias_status_name(int status);

#endif /* REGD_PIPELINE_H */
