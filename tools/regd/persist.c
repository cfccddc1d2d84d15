/* regd persistence (persist.h). */
#include "persist.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "log.h"

static regd_state_record g_rec[REGD_STATE_MAX_RECORDS];
static regd_state_platform g_plat[REGD_STATE_MAX_PLATFORM];

int regd_persist_save(const regd_daemon *d, const char *path)
{
    const regd_bank *b = &d->core->bank;
    unsigned r, s, n = 0, n_plat = 0;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < b->n_est[r]; ++s) {
            const rr_estimator *est = regd_daemon_estimator(d, (uint8_t)r, s);
            if (est == NULL) {
                continue;
            }
            g_rec[n].radar = (uint8_t)r;
            g_rec[n].kind = (uint8_t)b->meta[r][s].kind;
            g_rec[n].hash = b->meta[r][s].hash;
            g_rec[n].est = *est;
            ++n;
        }
    }
    /* The primary's extended platform model, where it is on (issue 13). */
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        const rr_platform *pl = rr_pairing_platform_state(&b->pairing, (uint8_t)r);
        if (b->n_est[r] == 0u || !rr_platform_enabled(pl)) {
            continue;
        }
        g_plat[n_plat].radar = (uint8_t)r;
        g_plat[n_plat].hash = b->meta[r][0].hash;
        g_plat[n_plat].pl = *pl;
        ++n_plat;
    }
    return regd_state_write_all(path, g_rec, n, g_plat, n_plat);
}

int regd_persist_hook(void *ctx, const regd_daemon *d, const char *path)
{
    regd_persist_status *st = (regd_persist_status *)ctx;
    const int rc = regd_persist_save(d, path);
    if (st != NULL) {
        st->failures += rc != 0 ? 1u : 0u;
        if (d->stopping) { /* regd_daemon_stop's save: the last one */
            st->final_done = 1;
            st->final_failed = rc != 0;
        }
    }
    return rc;
}

static void append(char *buf, size_t size, const char *fmt, ...) REGD_PRINTF(3, 4);

static void append(char *buf, size_t size, const char *fmt, ...)
{
    const size_t len = strlen(buf);
    va_list ap;
    if (len + 1u >= size) {
        return;
    }
    va_start(ap, fmt);
    (void)vsnprintf(buf + len, size - len, fmt, ap);
    va_end(ap);
}

/* Apply the record of (r, s) if there is one; 1 if restored. */
static int apply_one(regd_daemon *d, uint8_t r, unsigned s, unsigned n_rec, char *why,
                     size_t why_size)
{
    regd_bank *b = &d->core->bank;
    const regd_est_meta *m = &b->meta[r][s];
    const char *kname = rr_estimator_name(m->kind);
    unsigned i;
    for (i = 0; i < n_rec; ++i) {
        const regd_state_record *rec = &g_rec[i];
        rr_estimator_config embedded;
        const rr_estimator_config *want;
        rr_estimate e;
        if (rec->radar != r || rec->kind != (uint8_t)m->kind) {
            continue;
        }
        (void)rr_estimator_config_of(&rec->est, &embedded);
        want = regd_config_estimator(d->cfg, r, m->kind);
        if (rec->hash != m->hash || want == NULL ||
            regd_estimator_config_hash(&embedded) != regd_estimator_config_hash(want)) {
            append(why, why_size,
                   " radar %u %s: configuration changed since the state was saved: cold start;",
                   (unsigned)r, kname);
            return 0;
        }
        if (regd_daemon_set_estimator(d, r, s, &rec->est) != 0) {
            append(why, why_size, " radar %u %s: state refused by the core: cold start;",
                   (unsigned)r, kname);
            return 0;
        }
        regd_bank_restored(b, d->cfg, r, s, d->now_us);
        memset(&e, 0, sizeof e);
        (void)rr_estimator_get(&rec->est, &e);
        append(why, why_size, " radar %u %s: warm start (%lu samples);", (unsigned)r, kname,
               (unsigned long)e.count);
        return 1;
    }
    append(why, why_size, " radar %u %s: not in the state file: cold start;", (unsigned)r, kname);
    return 0;
}

/* Restore radar r's platform model from its record, if the model is on and
 * its primary was restored from the same configuration. */
static void apply_platform(regd_daemon *d, uint8_t r, int primary_restored, unsigned n_plat,
                           char *why, size_t why_size)
{
    regd_bank *b = &d->core->bank;
    const rr_platform *cur = rr_pairing_platform_state(&b->pairing, r);
    unsigned i;
    if (!rr_platform_enabled(cur)) {
        return;
    }
    for (i = 0; i < n_plat; ++i) {
        if (g_plat[i].radar != r) {
            continue;
        }
        if (!primary_restored || g_plat[i].hash != b->meta[r][0].hash) {
            append(why, why_size, " radar %u platform model: primary not restored: cold start;",
                   (unsigned)r);
        } else if (rr_pairing_set_platform(&b->pairing, r, &g_plat[i].pl) != RR_OK) {
            append(why, why_size,
                   " radar %u platform model: configuration changed since the state was saved: "
                   "cold start;",
                   (unsigned)r);
        } else {
            append(why, why_size, " radar %u platform model: warm start (%lu updates);",
                   (unsigned)r, (unsigned long)g_plat[i].pl.updates);
        }
        return;
    }
    append(why, why_size, " radar %u platform model: not in the state file: cold start;",
           (unsigned)r);
}

regd_state_result regd_persist_load(regd_daemon *d, const char *path, char *why, size_t why_size,
                                    unsigned *n_restored)
{
    static char tmp_why[1024];
    const regd_bank *b = &d->core->bank;
    unsigned r, s, n_rec = 0, n_plat = 0, restored = 0, total = 0;
    regd_state_result res;
    if (why == NULL || why_size == 0u) {
        why = tmp_why;
        why_size = sizeof tmp_why;
    }
    if (n_restored != NULL) {
        *n_restored = 0u;
    }
    res = regd_state_read_all(path, g_rec, &n_rec, g_plat, &n_plat, why, why_size);
    if (res != REGD_STATE_RESTORED) {
        return res;
    }
    (void)snprintf(why, why_size, "state file %s:", path);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        int primary = 0;
        for (s = 0; s < b->n_est[r]; ++s) {
            const int ok = apply_one(d, (uint8_t)r, s, n_rec, why, why_size);
            ++total;
            restored += (unsigned)ok;
            if (s == 0u) {
                primary = ok;
            }
        }
        if (b->n_est[r] > 0u) {
            apply_platform(d, (uint8_t)r, primary, n_plat, why, why_size);
        }
    }
    append(why, why_size, " restored %u of %u estimators", restored, total);
    regd_info("%s", why);
    if (n_restored != NULL) {
        *n_restored = restored;
    }
    return REGD_STATE_RESTORED;
}
