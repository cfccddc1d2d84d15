/*
 * regd's time rules, gathered in one place: the per-radar rule (a plot whose
 * timestamp is not after the previous accepted plot of its radar is
 * rejected: a duplicate, a reordered frame, a clock that went back) and the
 * mission clock reset rule (REGD_CLOCK_RESET_PLOTS consecutive main-radar
 * plots, each older than the main radar's newest accepted plot by more than
 * track_timeout_us, are the shared mission clock going back: every stored
 * time is shifted by the jump and the estimates are kept).
 *
 * TO BE MOVED: issue 8 item 4 gives time order one owner, the pairing
 * engine (src/pairing.c). When rr_pairing applies these rules itself, this
 * file (timerule.c / timerule.h) and its three calls in pipeline.c
 * (frame_time_rule, the regd_timerule_accepted call in handle_plot, and
 * regd_timerule_forget in regd_daemon_reload) are deleted.
 */
#ifndef REGD_TIMERULE_H
#define REGD_TIMERULE_H

#include <stdint.h>

#include "radreg/radreg.h"

/** Mission clock reset: this many consecutive main-radar plots far behind. */
#define REGD_CLOCK_RESET_PLOTS 8u

typedef struct regd_timerule {
    int64_t last_plot_t[RR_MAX_RADARS];
    uint8_t has_last_plot[RR_MAX_RADARS];
    uint16_t back_run[RR_MAX_RADARS]; /**< consecutive plots rejected as TimeBackwards */
} regd_timerule;

typedef enum regd_time_verdict {
    REGD_TIME_OK = 0,          /**< after the radar's previous plot: go on */
    REGD_TIME_BACKWARDS = 1,   /**< not after it: reject (TimeBackwards) */
    REGD_TIME_CLOCK_RESET = 2  /**< the mission clock went back: shift by *shift_us, then go on */
} regd_time_verdict;

/** The verdict for a plot of `radar` at t_us. For REGD_TIME_CLOCK_RESET
 *  *shift_us receives the (negative) shift to apply to every stored time,
 *  this rule's own times already shifted. */
regd_time_verdict regd_timerule_check(regd_timerule *tr, uint8_t radar, int is_main, int64_t t_us,
                                      int64_t track_timeout_us, int64_t *shift_us);

/** A plot of `radar` at t_us was accepted by the pairing engine. */
void regd_timerule_accepted(regd_timerule *tr, uint8_t radar, int64_t t_us);

/** Forget the radars not in mask (a reload removed them). */
void regd_timerule_forget(regd_timerule *tr, uint32_t radar_mask);

#endif /* REGD_TIMERULE_H */
