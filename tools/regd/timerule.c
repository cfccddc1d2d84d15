/* regd's time rules (timerule.h); moves into rr_pairing with issue 8 item 4. */
#include "timerule.h"

regd_time_verdict regd_timerule_check(regd_timerule *tr, uint8_t radar, int is_main, int64_t t_us,
                                      int64_t track_timeout_us, int64_t *shift_us)
{
    int64_t behind, delta;
    unsigned r;
    if (radar >= RR_MAX_RADARS || !tr->has_last_plot[radar] || t_us > tr->last_plot_t[radar]) {
        return REGD_TIME_OK;
    }
    behind = tr->last_plot_t[radar] - t_us;
    if (!is_main || behind <= track_timeout_us ||
        tr->back_run[radar] + 1u < REGD_CLOCK_RESET_PLOTS) {
        if (tr->back_run[radar] < 0xFFFFu) {
            tr->back_run[radar]++;
        }
        return REGD_TIME_BACKWARDS;
    }
    /* Move every stored time back by behind + 1 so that this plot is the
     * first after them; the estimates and their relative sample ages are kept. */
    delta = -behind - 1;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if (tr->has_last_plot[r]) {
            tr->last_plot_t[r] += delta;
        }
        tr->back_run[r] = 0u;
    }
    *shift_us = delta;
    return REGD_TIME_CLOCK_RESET;
}

void regd_timerule_accepted(regd_timerule *tr, uint8_t radar, int64_t t_us)
{
    if (radar < RR_MAX_RADARS) {
        tr->has_last_plot[radar] = 1u;
        tr->last_plot_t[radar] = t_us;
        tr->back_run[radar] = 0u;
    }
}

void regd_timerule_forget(regd_timerule *tr, uint32_t radar_mask)
{
    unsigned r;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if ((radar_mask & (1u << r)) == 0u) {
            tr->has_last_plot[r] = 0u;
        }
    }
}
