/* regd pipeline, timers (pipeline.h): heartbeat, bias publication, state
 * save, expiry of plot parts; each fires at its own due time on the
 * daemon's clock. */
#include "log.h"
#include "pipeline_internal.h"

#define CATCH_UP_LIMIT_US (24ll * 3600ll * 1000000ll)

void regd_timers_set_periods(regd_daemon *d)
{
    const regd_config *cfg = d->cfg;
    d->timers[REGD_T_HEARTBEAT].period_us = cfg->heartbeat ? 1000000ll : 0;
    d->timers[REGD_T_BIAS].period_us = cfg->bias_period_us;
    d->timers[REGD_T_SAVE].period_us = d->state_path[0] ? cfg->save_period_us : 0;
    d->timers[REGD_T_EXPIRE].period_us =
        cfg->part_gap_us > 0 ? (cfg->part_gap_us > 100000 ? cfg->part_gap_us : 100000) : 0;
}

void regd_daemon_start(regd_daemon *d, int64_t now_us, int64_t wall_us)
{
    unsigned i, r, s;
    regd_timers_set_periods(d);
    d->now_us = now_us;
    d->wall_us = wall_us;
    for (i = 0; i < REGD_T_COUNT; ++i) {
        d->timers[i].next_us = now_us + d->timers[i].period_us;
    }
    d->timers[REGD_T_HEARTBEAT].next_us = now_us;
    d->timers[REGD_T_BIAS].next_us = now_us;
    d->started = 1u;
    /* Estimators restored from the state file count as fresh from now on
     * (their Stale timer starts here); each gets a "restored" JSON line. */
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < d->core->bank.n_est[r]; ++s) {
            regd_est_meta *m = &d->core->bank.meta[r][s];
            if (m->have_rx) {
                m->last_sample_rx_us = now_us;
                regd_daemon_json(d, "restored", (uint8_t)r, s);
            }
        }
    }
}

int64_t regd_daemon_next_due(const regd_daemon *d)
{
    int64_t due = INT64_MAX;
    unsigned i;
    for (i = 0; i < REGD_T_COUNT; ++i) {
        if (d->timers[i].period_us > 0 && d->timers[i].next_us < due) {
            due = d->timers[i].next_us;
        }
    }
    return due;
}

void regd_daemon_save(regd_daemon *d)
{
    if (d->state_path[0] == '\0' || d->save.save == NULL) {
        return;
    }
    if (d->save.save(d->save.ctx, d, d->state_path) == 0) {
        d->n.saves++;
    }
}

static void fire(regd_daemon *d, unsigned which, int64_t t)
{
    int n;
    switch (which) {
    case REGD_T_HEARTBEAT:
        regd_daemon_heartbeat(d, t);
        break;
    case REGD_T_BIAS:
        regd_daemon_publish_bias(d, t);
        break;
    case REGD_T_SAVE:
        regd_daemon_save(d);
        break;
    case REGD_T_EXPIRE:
        n = rr_can_asm_expire(&d->as, t);
        if (n > 0) {
            d->n.hb[RR_CAN_HB_UNMATCHED_PART] += (uint32_t)n;
        }
        break;
    default:
        break;
    }
}

void regd_daemon_advance(regd_daemon *d, int64_t now_us)
{
    if (!d->started) {
        return;
    }
    if (now_us < d->now_us) {
        now_us = d->now_us;
    }
    for (;;) {
        unsigned i, which = REGD_T_COUNT;
        int64_t due = INT64_MAX;
        for (i = 0; i < REGD_T_COUNT; ++i) {
            if (d->timers[i].period_us > 0 && d->timers[i].next_us < due) {
                due = d->timers[i].next_us;
                which = i;
            }
        }
        if (which == REGD_T_COUNT || due > now_us) {
            break;
        }
        if (now_us - due > CATCH_UP_LIMIT_US) {
            /* The clock leapt by more than a day (a log with a hole, a machine
             * that slept): do not replay a day of timers, restart them now. */
            regd_warn("clock jumped %.0f s ahead: timers restarted", (double)(now_us - due) / 1e6);
            for (i = 0; i < REGD_T_COUNT; ++i) {
                d->timers[i].next_us = now_us;
            }
            continue;
        }
        d->now_us = due;
        fire(d, which, due);
        d->timers[which].next_us = due + d->timers[which].period_us;
    }
    d->now_us = now_us;
}
