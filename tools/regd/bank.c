/* regd estimator bank (bank.h). */
#include "bank.h"

#include <string.h>

#include "log.h"
#include "radreg/can_codec.h"

static rr_estimator g_scratch_est;

int regd_bank_build(regd_bank *b, const regd_config *cfg)
{
    unsigned r, s;
    rr_status st = rr_pairing_init(&b->pairing, &cfg->pairing);
    if (st != RR_OK) {
        regd_error("the radreg core refused the configuration: %s", rr_status_str(st));
        return -1;
    }
    memset(b->meta, 0, sizeof b->meta);
    memset(b->n_est, 0, sizeof b->n_est);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        rr_estimator_kind kinds[REGD_MAX_EST];
        const unsigned n = regd_config_estimators(cfg, (uint8_t)r, kinds);
        b->n_est[r] = (uint8_t)n;
        for (s = 0; s < n; ++s) {
            const rr_estimator_config *ec = regd_config_estimator(cfg, (uint8_t)r, kinds[s]);
            b->meta[r][s].kind = kinds[s];
            b->meta[r][s].hash = regd_config_reg_hash(cfg, (uint8_t)r, ec);
            if (s == 0u) {
                continue; /* the primary: initialised by rr_pairing_init */
            }
            st = rr_estimator_init(&b->compare[r][s - 1u], ec);
            if (st != RR_OK) {
                regd_error("the radreg core refused the %s estimator of radar %u: %s",
                           rr_estimator_name(kinds[s]), r, rr_status_str(st));
                return -1;
            }
        }
    }
    return 0;
}

/* The one place that knows where an estimator lives. */
const rr_estimator *regd_bank_estimator(const regd_bank *b, uint8_t radar, unsigned slot)
{
    if (radar >= RR_MAX_RADARS || slot >= b->n_est[radar]) {
        return NULL;
    }
    if (slot == 0u) {
        return rr_pairing_estimator(&b->pairing, radar);
    }
    return &b->compare[radar][slot - 1u];
}

int regd_bank_set(regd_bank *b, uint8_t radar, unsigned slot, const rr_estimator *state)
{
    if (state == NULL || radar >= RR_MAX_RADARS || slot >= b->n_est[radar] ||
        state->kind != b->meta[radar][slot].kind || rr_estimator_check(state) != RR_OK) {
        return -1;
    }
    if (slot == 0u) {
        return rr_pairing_restore_estimator(&b->pairing, radar, state) == RR_OK ? 0 : -1;
    }
    b->compare[radar][slot - 1u] = *state;
    return 0;
}

int regd_bank_reset(regd_bank *b, const regd_config *cfg, uint8_t radar, unsigned slot)
{
    const rr_estimator_config *ec;
    if (radar >= RR_MAX_RADARS || slot >= b->n_est[radar]) {
        return -1;
    }
    ec = regd_config_estimator(cfg, radar, b->meta[radar][slot].kind);
    if (ec == NULL || rr_estimator_init(&g_scratch_est, ec) != RR_OK ||
        regd_bank_set(b, radar, slot, &g_scratch_est) != 0) {
        return -1;
    }
    b->meta[radar][slot].latched = 0u;
    b->meta[radar][slot].have_rx = 0u;
    return 0;
}

void regd_bank_latch(const regd_config *cfg, regd_est_meta *m, const rr_estimate *e,
                     rr_status get)
{
    if (get != RR_OK || e->count == 0u) {
        m->latched = 0u;
        return;
    }
    if (!m->latched) {
        if (e->count >= cfg->valid_min_samples && (double)e->quality >= cfg->valid_min_quality) {
            m->latched = 1u;
        }
    } else if ((double)e->quality < cfg->invalid_quality) {
        m->latched = 0u;
    }
}

static int registered(const regd_config *cfg, unsigned r)
{
    return r < RR_MAX_RADARS && (cfg->radar_mask & (1u << r)) != 0u && r != cfg->main_radar;
}

unsigned regd_bank_feed(regd_bank *b, const regd_config *cfg, const rr_pair_event *ev, size_t n)
{
    unsigned updated = 0, s;
    size_t i;
    for (i = 0; i < n; ++i) {
        const uint8_t j = ev[i].plot.radar;
        if (ev[i].kind != (uint8_t)RR_PAIR_SAMPLE || !registered(cfg, j)) {
            continue;
        }
        for (s = 0; s < b->n_est[j]; ++s) {
            /* slot 0 took the sample inside rr_pairing_push (ev.status) */
            const rr_status st = s == 0u ? ev[i].status
                                         : rr_estimator_push(&b->compare[j][s - 1u],
                                                             &ev[i].sample, ev[i].plot.t);
            if (st == RR_OK) {
                updated += b->meta[j][s].updated ? 0u : 1u;
                b->meta[j][s].updated = 1u;
            }
        }
    }
    return updated;
}

int regd_bank_next_updated(regd_bank *b, const regd_config *cfg, int64_t now_us, uint8_t *radar,
                           unsigned *slot)
{
    unsigned r, s;
    for (r = *radar; r < RR_MAX_RADARS; ++r) {
        for (s = (r == *radar) ? *slot : 0u; s < b->n_est[r]; ++s) {
            regd_est_meta *m = &b->meta[r][s];
            rr_estimate e;
            rr_status st;
            if (!m->updated) {
                continue;
            }
            m->updated = 0u;
            st = rr_estimator_get(regd_bank_estimator(b, (uint8_t)r, s), &e);
            m->have_rx = 1u;
            m->last_sample_rx_us = now_us;
            regd_bank_latch(cfg, m, &e, st);
            *radar = (uint8_t)r;
            *slot = s;
            return 1;
        }
    }
    return 0;
}

unsigned regd_bank_check_future(regd_bank *b, const regd_config *cfg, uint8_t radar, int64_t t_us)
{
    unsigned s, reset = 0;
    if (radar >= RR_MAX_RADARS) {
        return 0u;
    }
    /* from slot 1: the primary's check is the engine's (pairing.h 5d) */
    for (s = 1; s < b->n_est[radar]; ++s) {
        regd_est_meta *m = &b->meta[radar][s];
        rr_estimate e;
        if (!m->check_future) {
            continue;
        }
        m->check_future = 0u;
        if (rr_estimator_get(regd_bank_estimator(b, radar, s), &e) != RR_OK ||
            e.t <= t_us + cfg->pairing.max_gap_us) {
            continue;
        }
        if (regd_bank_reset(b, cfg, radar, s) != 0) {
            continue;
        }
        regd_warn("radar %u %s: the restored estimate (t=%lld us) is newer than the data "
                  "(t=%lld us): cold start",
                  (unsigned)radar, rr_estimator_name(m->kind), (long long)e.t, (long long)t_us);
        reset |= 1u << s;
    }
    return reset;
}

void regd_bank_restored(regd_bank *b, const regd_config *cfg, uint8_t radar, unsigned slot,
                        int64_t now_us)
{
    regd_est_meta *m = &b->meta[radar][slot];
    rr_estimate e;
    rr_status st;
    memset(&e, 0, sizeof e);
    st = rr_estimator_get(regd_bank_estimator(b, radar, slot), &e);
    /* the engine checks the primary itself (rr_pairing_restore_estimator
     * marked it); regd checks the comparisons */
    m->check_future = slot > 0u ? 1u : 0u;
    m->have_rx = 1u;
    m->last_sample_rx_us = now_us;
    m->latched = 0u;
    regd_bank_latch(cfg, m, &e, st);
}

void regd_bank_shift_compare(regd_bank *b, int64_t delta_us)
{
    unsigned r, s;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 1; s < b->n_est[r]; ++s) {
            (void)rr_estimator_shift_time(&b->compare[r][s - 1u], delta_us);
        }
    }
}

unsigned regd_bank_adopt(regd_bank *nb, const regd_bank *old,
                         uint8_t from[RR_MAX_RADARS][REGD_MAX_EST])
{
    unsigned r, s, o, kept = 0;
    memset(from, REGD_BANK_COLD, sizeof(uint8_t) * RR_MAX_RADARS * REGD_MAX_EST);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < nb->n_est[r]; ++s) {
            regd_est_meta *m = &nb->meta[r][s];
            for (o = 0; o < old->n_est[r]; ++o) {
                const regd_est_meta *om = &old->meta[r][o];
                if (om->kind != m->kind || om->hash != m->hash) {
                    continue;
                }
                if (regd_bank_set(nb, (uint8_t)r, s, regd_bank_estimator(old, (uint8_t)r, o)) ==
                    0) {
                    m->latched = om->latched;
                    m->have_rx = om->have_rx;
                    m->last_sample_rx_us = om->last_sample_rx_us;
                    from[r][s] = (uint8_t)o;
                    ++kept;
                }
                break;
            }
        }
    }
    return kept;
}

int regd_bank_status(const regd_bank *b, const regd_config *cfg, uint8_t radar, unsigned slot,
                     int64_t now_us)
{
    const rr_estimator *est = regd_bank_estimator(b, radar, slot);
    const regd_est_meta *m;
    rr_estimate e;
    if (est == NULL || rr_estimator_get(est, &e) != RR_OK || e.count == 0u) {
        return RR_CAN_BIAS_RESET;
    }
    m = &b->meta[radar][slot];
    if (!m->have_rx || now_us - m->last_sample_rx_us > cfg->stale_after_us) {
        return RR_CAN_BIAS_STALE;
    }
    return m->latched ? RR_CAN_BIAS_VALID : RR_CAN_BIAS_CONVERGING;
}
