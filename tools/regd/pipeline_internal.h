/*
 * regd pipeline: what its source files (pipeline.c: the frame path,
 * timers.c: the timers, publish.c: publishing, report.c: JSON and the
 * status line) share. Not for other modules: they use pipeline.h.
 */
#ifndef REGD_PIPELINE_INTERNAL_H
#define REGD_PIPELINE_INTERNAL_H

#include "pipeline.h"

/* First-occurrence log bits (regd_daemon.logged). */
enum {
    LOG_UNKNOWN_ID = 0,
    LOG_UNCONFIGURED,
    LOG_WRONG_DLC,
    LOG_OUT_OF_RANGE,
    LOG_UNMATCHED,
    LOG_DUPLICATE,
    LOG_TIME_BACK,
    LOG_ERROR_FRAME,
    LOG_RX_BACK,
    LOG_TX_DROP,
    LOG_CORR_RANGE,
    LOG_BIAS_RANGE,
    LOG_PLOT_REJECT,
    LOG_TIMER_REANCHOR,
    LOG_CLOCK_BACK,
    LOG_CAPACITY,
    LOG_NO_SAMPLE
};

/** 1 the first time `bit` is asked for (then log), 0 after. */
int regd_first_time(regd_daemon *d, unsigned bit);

/** Radar r is in the configuration / is registered (configured, not main). */
int regd_configured(const regd_config *cfg, unsigned r);
int regd_registered(const regd_config *cfg, unsigned r);

/** Hand a frame to the sink; a failure is counted (TxDrops) and logged once. */
void regd_send_frame(regd_daemon *d, const rr_can_frame *f, int64_t t_us);

/** Publish the corrected plot of an accepted plot (publish.c). */
void regd_publish_corrected(regd_daemon *d, const rr_can_plot *in, int was_fd);

/** Save through the hook; counts saves. */
void regd_daemon_save(regd_daemon *d);

/** t_us + period_us, saturating at INT64_MAX (period_us <= 0: t_us). */
int64_t regd_time_after(int64_t t_us, int64_t period_us);

/** The receive clock went back far (REGD_CLOCK_BACK_US): the daemon clock
 *  follows it to now_us, each timer keeps its remaining time (at most one
 *  period), Stale timers restart at now_us (timers.c). */
void regd_daemon_clock_back(regd_daemon *d, int64_t now_us);

/** The primary's extended platform model of radar r in SI units (m, rad, s),
 *  in rr_platform_param_name order, with its standard errors: 1, or 0 when
 *  the model is off for r or has no estimate (report.c; the JSON lines and
 *  the Platform_R<n> frames read it alike). */
int regd_platform_values(const regd_daemon *d, uint8_t radar, rr_platform_estimate *pe,
                         double value[RR_PLATFORM_NPARAM], double se[RR_PLATFORM_NPARAM]);

/** Timer periods from the configuration (timers.c). */
void regd_timers_set_periods(regd_daemon *d);

#endif /* REGD_PIPELINE_INTERNAL_H */
