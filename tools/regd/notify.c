/* regd service manager notification (notify.h). */
#define _DEFAULT_SOURCE 1

#include "notify.h"

#include <stdio.h>

#if defined(REGD_HAVE_SYSTEMD)
#include <systemd/sd-daemon.h>
#endif

#include <string.h>

#include "pipeline.h"
#include "stats.h"

static uint64_t g_wd_usec;
static int64_t g_wd_last_us = -1;

#if defined(REGD_HAVE_SYSTEMD)

void regd_notify_init(void)
{
    uint64_t usec = 0;
    /* 0 = unset_environment: a child would never inherit a watchdog anyway. */
    g_wd_usec = (sd_watchdog_enabled(0, &usec) > 0) ? usec : 0u;
    g_wd_last_us = -1;
}

void regd_notify_ready(const char *status)
{
    if (status != NULL) {
        (void)sd_notifyf(0, "READY=1\nSTATUS=%s", status);
    } else {
        (void)sd_notify(0, "READY=1");
    }
}

void regd_notify_reloading(void)
{
    (void)sd_notifyf(0, "RELOADING=1\nMONOTONIC_USEC=%lld\nSTATUS=reloading the configuration",
                     (long long)regd_mono_us());
}

void regd_notify_stopping(void)
{
    (void)sd_notify(0, "STOPPING=1\nSTATUS=stopping");
}

void regd_notify_status(const char *status)
{
    (void)sd_notifyf(0, "STATUS=%s", status);
}

int regd_notify_watchdog(int64_t now_us)
{
    if (g_wd_usec == 0u) {
        return 0;
    }
    /* Half the period: systemd's own advice, and slack for one slow turn. */
    if (g_wd_last_us >= 0 && now_us - g_wd_last_us < (int64_t)(g_wd_usec / 2u)) {
        return 0;
    }
    g_wd_last_us = now_us;
    (void)sd_notify(0, "WATCHDOG=1");
    return 1;
}

int regd_notify_built_in(void)
{
    return 1;
}

#else /* no libsystemd: nothing to notify */

void regd_notify_init(void)
{
    g_wd_usec = 0u;
    g_wd_last_us = -1;
}

void regd_notify_ready(const char *status)
{
    (void)status;
}

void regd_notify_reloading(void)
{
}

void regd_notify_stopping(void)
{
}

void regd_notify_status(const char *status)
{
    (void)status;
}

int regd_notify_watchdog(int64_t now_us)
{
    (void)now_us;
    return 0;
}

int regd_notify_built_in(void)
{
    return 0;
}

#endif

uint64_t regd_notify_watchdog_usec(void)
{
    return g_wd_usec;
}

const char *regd_notify_status_text(const struct regd_daemon *d, char *buf, size_t size)
{
    static const char *const state_names[] = {"starting", "running", "degraded", "stopping"};
    size_t len;
    unsigned r;
    int n;
    if (size == 0u) {
        return buf;
    }
    n = snprintf(buf, size, "%s", d->core != NULL ? state_names[regd_daemon_state(d) & 3] : "starting");
    len = n > 0 ? (size_t)n : 0u;
    for (r = 0; d->core != NULL && r < RR_MAX_RADARS && len < size; ++r) {
        const rr_estimator *est = regd_daemon_estimator(d, (uint8_t)r, 0u);
        rr_estimate e;
        if (est == NULL) {
            continue;
        }
        memset(&e, 0, sizeof e);
        (void)rr_estimator_get(est, &e);
        n = snprintf(buf + len, size - len, "; r%u %s %s n=%lu", r, rr_estimator_name(est->kind),
                     regd_bias_status_name(regd_daemon_est_status(d, (uint8_t)r, 0u, d->now_us)),
                     (unsigned long)e.count);
        len = n > 0 ? len + (size_t)n : len;
    }
    return buf;
}
