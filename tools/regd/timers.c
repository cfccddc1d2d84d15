/* regd pipeline, timers (pipeline.h): heartbeat, bias publication, state
 * save, expiry of plot parts; each fires at its own due time on the
 * daemon's clock. */
#include "log.h"
#include "pipeline_internal.h"

/* a + b for b >= 0, saturating at INT64_MAX: no signed overflow whatever
 * time a frame carries (issue 9). */
static int64_t add_sat(int64_t a, int64_t b)
{
    return (a > INT64_MAX - b) ? INT64_MAX : a + b;
}

int64_t regd_time_after(int64_t t_us, int64_t period_us)
{
    return period_us > 0 ? add_sat(t_us, period_us) : t_us;
}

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
        d->timers[i].next_us = regd_time_after(now_us, d->timers[i].period_us);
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

/* A timer more than REGD_CATCH_UP_PERIODS periods behind (a hole in a log,
 * a machine that slept, one frame stamped far ahead) fires once, now, and
 * runs on from there: re-anchored and counted (timer_reanchors), never a
 * day of heartbeats at once. So one advance fires at most
 * REGD_CATCH_UP_PERIODS + 1 times per timer: bounded, and the loops see
 * their signals promptly. Differences are taken unsigned (now >= due). */
static int64_t due_or_reanchor(regd_daemon *d, unsigned which, int64_t due, int64_t now_us)
{
    const uint64_t behind = (uint64_t)now_us - (uint64_t)due;
    const uint64_t period = (uint64_t)d->timers[which].period_us;
    if (behind / period < (uint64_t)REGD_CATCH_UP_PERIODS) {
        return due;
    }
    if (which == REGD_T_EXPIRE) {
        return now_us; /* one expiry at now does what the missed ones would: not an event */
    }
    d->n.timer_reanchors++;
    if (regd_first_time(d, LOG_TIMER_REANCHOR)) {
        regd_warn("clock %.6f s ahead of a timer's due time (more than %u periods): timers "
                  "re-anchored to now (further ones are only counted: timer_reanchors)",
                  (double)behind / 1e6, (unsigned)REGD_CATCH_UP_PERIODS);
    }
    return now_us;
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
        due = due_or_reanchor(d, which, due, now_us);
        d->now_us = due;
        fire(d, which, due);
        /* saturates: a timer due at INT64_MAX never fires again, no wrap */
        d->timers[which].next_us = regd_time_after(due, d->timers[which].period_us);
        if (d->timers[which].next_us == due) {
            d->timers[which].period_us = 0; /* at the end of time: off, not a spin */
        }
    }
    d->now_us = now_us;
}

void regd_daemon_clock_back(regd_daemon *d, int64_t now_us)
{
    unsigned i, r, s;
    const int64_t old = d->now_us;
    for (i = 0; i < REGD_T_COUNT; ++i) {
        regd_timer *t = &d->timers[i];
        /* keep each timer's remaining time, at most one period */
        const uint64_t left = t->next_us > old ? (uint64_t)t->next_us - (uint64_t)old : 0u;
        const int64_t rem = left < (uint64_t)t->period_us ? (int64_t)left : t->period_us;
        t->next_us = regd_time_after(now_us, rem);
    }
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < d->core->bank.n_est[r]; ++s) {
            regd_est_meta *m = &d->core->bank.meta[r][s];
            if (m->have_rx && m->last_sample_rx_us > now_us) {
                m->last_sample_rx_us = now_us; /* the Stale timer restarts, never freezes */
            }
        }
    }
    d->now_us = now_us;
}
