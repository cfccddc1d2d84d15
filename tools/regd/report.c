/* regd pipeline, reports (pipeline.h): the JSON lines of --estimates-out,
 * the status line (SIGUSR1), the bias status. */
#include <math.h>
#include <stdarg.h>
#include <string.h>

#include "log.h"
#include "pipeline_internal.h"

const char *regd_bias_status_name(int status)
{
    switch (status) {
    case RR_CAN_BIAS_CONVERGING:
        return "converging";
    case RR_CAN_BIAS_VALID:
        return "valid";
    case RR_CAN_BIAS_STALE:
        return "stale";
    case RR_CAN_BIAS_RESET:
        return "reset";
    default:
        return "?";
    }
}

int regd_daemon_est_status(const regd_daemon *d, uint8_t radar, unsigned slot, int64_t now_us)
{
    if (!regd_registered(d->cfg, radar)) {
        return RR_CAN_BIAS_RESET;
    }
    return regd_bank_status(&d->core->bank, d->cfg, radar, slot, now_us);
}

/* ---- JSON lines -------------------------------------------------------------- */

static void json_num(FILE *fp, const char *key, double v)
{
    if (isfinite(v)) {
        (void)fprintf(fp, ",\"%s\":%.17g", key, v);
    } else {
        (void)fprintf(fp, ",\"%s\":null", key);
    }
}

/* The extended platform model's parameters of the primary (issue 13):
 * "platform":{"site_x":{"value":..,"std_error":..,"status":".."},...}, SI
 * units (m, rad, s); nothing when the model is off for that radar. */
int regd_platform_values(const regd_daemon *d, uint8_t radar, rr_platform_estimate *pe,
                         double value[RR_PLATFORM_NPARAM], double se[RR_PLATFORM_NPARAM])
{
    const rr_pairing *pairing = &d->core->bank.pairing;
    if (!rr_platform_enabled(rr_pairing_platform_state(pairing, radar)) ||
        rr_pairing_platform(pairing, radar, pe) != RR_OK) {
        return 0;
    }
    value[0] = (double)pe->value.site_offset.x;
    value[1] = (double)pe->value.site_offset.y;
    value[2] = (double)pe->value.site_offset.z;
    value[3] = (double)pe->value.pitch;
    value[4] = (double)pe->value.roll;
    value[5] = (double)pe->value.clock;
    se[0] = (double)pe->std_error.site_offset.x;
    se[1] = (double)pe->std_error.site_offset.y;
    se[2] = (double)pe->std_error.site_offset.z;
    se[3] = (double)pe->std_error.pitch;
    se[4] = (double)pe->std_error.roll;
    se[5] = (double)pe->std_error.clock;
    return 1;
}

/* The extended platform model's parameters of the primary (issue 13):
 * "platform":{"site_x":{"value":..,"std_error":..,"status":".."},...}, SI
 * units (m, rad, s); nothing when the model is off for that radar. */
static void json_platform(FILE *fp, const regd_daemon *d, uint8_t radar)
{
    static const char *const status_names[] = {"off", "unobservable", "estimated", "zero"};
    rr_platform_estimate pe;
    double v[RR_PLATFORM_NPARAM], s[RR_PLATFORM_NPARAM];
    int i;
    if (!regd_platform_values(d, radar, &pe, v, s)) {
        return;
    }
    (void)fprintf(fp, ",\"platform\":{");
    for (i = 0; i < RR_PLATFORM_NPARAM; ++i) {
        const unsigned st = pe.status[i] < 4u ? pe.status[i] : 0u;
        (void)fprintf(fp, "%s\"%s\":{\"status\":\"%s\"", i ? "," : "",
                      rr_platform_param_name(i), status_names[st]);
        json_num(fp, "value", v[i]);
        json_num(fp, "std_error", s[i]);
        (void)fprintf(fp, "}");
    }
    (void)fprintf(fp, ",\"updates\":%lu,\"refused\":%lu}", (unsigned long)pe.updates,
                  (unsigned long)pe.refused);
}

void regd_daemon_json(regd_daemon *d, const char *event, uint8_t radar, unsigned slot)
{
    const rr_estimator *est = regd_daemon_estimator(d, radar, slot);
    rr_estimate e;
    FILE *fp = d->estimates;
    if (fp == NULL || est == NULL) {
        return;
    }
    memset(&e, 0, sizeof e);
    (void)rr_estimator_get(est, &e);
    (void)fprintf(fp,
                  "{\"event\":\"%s\",\"rx_us\":%lld,\"t_us\":%lld,\"radar\":%u,"
                  "\"estimator\":\"%s\",\"primary\":%s,\"status\":\"%s\"",
                  event, (long long)d->wall_us, (long long)e.t, (unsigned)radar,
                  rr_estimator_name(est->kind), slot == 0u ? "true" : "false",
                  regd_bias_status_name(regd_daemon_est_status(d, radar, slot, d->now_us)));
    json_num(fp, "bias_range_m", (double)e.value.r);
    json_num(fp, "bias_azimuth_rad", (double)e.value.az);
    json_num(fp, "bias_elevation_rad", (double)e.value.el);
    json_num(fp, "std_range_m", (double)e.std_error.r);
    json_num(fp, "std_azimuth_rad", (double)e.std_error.az);
    json_num(fp, "std_elevation_rad", (double)e.std_error.el);
    json_num(fp, "quality", (double)e.quality);
    if (rr_estimator_mode_name(est) != NULL) { /* adaptive kinds: the dominant mode */
        (void)fprintf(fp, ",\"mode\":\"%s\"", rr_estimator_mode_name(est));
    }
    (void)fprintf(fp, ",\"samples\":%lu,\"window\":%lu,\"iterations\":%lu",
                  (unsigned long)e.count, (unsigned long)e.window, (unsigned long)e.iterations);
    if (slot == 0u) {
        json_platform(fp, d, radar);
    }
    (void)fprintf(fp, "}\n");
}

/* ---- status line -------------------------------------------------------------- */

/* Append to buf at *len (bounded by size), printf-style. */
static void append(char *buf, size_t size, size_t *len, const char *fmt, ...) REGD_PRINTF(4, 5);

static void append(char *buf, size_t size, size_t *len, const char *fmt, ...)
{
    va_list ap;
    int n;
    if (*len >= size) {
        return;
    }
    va_start(ap, fmt);
    n = vsnprintf(buf + *len, size - *len, fmt, ap);
    va_end(ap);
    *len = (n > 0) ? *len + (size_t)n : *len;
}

static void status_counters(const regd_daemon *d, char *buf, size_t size, size_t *len)
{
    static const char *const state_names[] = {"starting", "running", "degraded", "stopping"};
    const int state = regd_daemon_state(d);
    append(buf, size, len,
           "status: state=%s rx=%lu unknown_id=%lu wrong_dlc=%lu out_of_range=%lu "
           "unmatched_part=%lu duplicate=%lu time_backwards=%lu error_frames=%lu "
           "kernel_drops=%lu tx_drops=%lu",
           state_names[state & 3], (unsigned long)d->n.hb[RR_CAN_HB_RX_FRAMES],
           (unsigned long)d->n.hb[RR_CAN_HB_UNKNOWN_ID], (unsigned long)d->n.hb[RR_CAN_HB_WRONG_DLC],
           (unsigned long)d->n.hb[RR_CAN_HB_OUT_OF_RANGE],
           (unsigned long)d->n.hb[RR_CAN_HB_UNMATCHED_PART],
           (unsigned long)d->n.hb[RR_CAN_HB_DUPLICATE],
           (unsigned long)d->n.hb[RR_CAN_HB_TIME_BACKWARDS],
           (unsigned long)d->n.hb[RR_CAN_HB_ERROR_FRAMES],
           (unsigned long)d->n.hb[RR_CAN_HB_KERNEL_DROPS], (unsigned long)d->n.hb[RR_CAN_HB_TX_DROPS]);
    append(buf, size, len,
           " frames_read=%llu frames_done=%llu plots=%llu accepted=%llu corrected=%llu "
           "ignored=%llu unconfigured=%llu rx_time_backwards=%llu corr_unrepresentable=%llu "
           "bias_unrepresentable=%llu updates=%llu heartbeats=%llu saves=%llu clock_resets=%llu",
           (unsigned long long)d->n.frames_read, (unsigned long long)d->n.frames_done,
           (unsigned long long)d->n.plots, (unsigned long long)d->n.plots_accepted,
           (unsigned long long)d->n.corrected, (unsigned long long)d->n.ignored,
           (unsigned long long)d->n.unconfigured, (unsigned long long)d->n.rx_time_backwards,
           (unsigned long long)d->n.corr_unrepresentable,
           (unsigned long long)d->n.bias_unrepresentable,
           (unsigned long long)d->n.estimate_updates, (unsigned long long)d->n.heartbeats,
           (unsigned long long)d->n.saves, (unsigned long long)d->n.clock_resets);
    append(buf, size, len, " estimates_write_errors=%llu",
           (unsigned long long)d->n.estimates_write_errors);
    append(buf, size, len, " no_sample_warnings=%llu", (unsigned long long)d->n.no_sample_warnings);
    append(buf, size, len, " clock_jumps=%llu clock_returns=%llu clock_backs=%llu timer_reanchors=%llu",
           (unsigned long long)d->n.clock_jumps, (unsigned long long)d->n.clock_returns,
           (unsigned long long)d->n.clock_backs, (unsigned long long)d->n.timer_reanchors);
}

static void status_radars(const regd_daemon *d, char *buf, size_t size, size_t *len)
{
    rr_pairing_stats totals;
    const rr_pairing_stats *ps = &totals;
    unsigned r, s;
    regd_daemon_pair_totals(d, &totals); /* since start: reloads do not restart them */
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if (!regd_configured(d->cfg, r)) {
            continue;
        }
        append(buf, size, len, " r%u=plots:%lu", r, (unsigned long)ps->plots[r]);
        if (r == d->cfg->main_radar) {
            append(buf, size, len, ",main");
            continue;
        }
        append(buf, size, len, ",samples:%lu,unpaired:%lu,behind:%lu,ahead:%lu",
               (unsigned long)ps->samples[r], (unsigned long)ps->unpaired[r],
               (unsigned long)ps->time_backwards[r], (unsigned long)ps->time_ahead[r]);
        for (s = 0; s < d->core->bank.n_est[r]; ++s) {
            rr_estimate e;
            const rr_estimator *est = regd_bank_estimator(&d->core->bank, (uint8_t)r, s);
            memset(&e, 0, sizeof e);
            (void)rr_estimator_get(est, &e);
            append(buf, size, len, ",%s:%s:%lu", rr_estimator_name(est->kind),
                   regd_bias_status_name(regd_daemon_est_status(d, (uint8_t)r, s, d->now_us)),
                   (unsigned long)e.count);
        }
    }
    append(buf, size, len,
           " forced=%lu evictions=%lu tracks_refused=%lu capacity_episodes=%lu "
           "capacity_exceeded=%u pending_high_water=%lu parse_errors=%lu",
           (unsigned long)ps->forced, (unsigned long)ps->track_evictions,
           (unsigned long)ps->tracks_refused, (unsigned long)ps->capacity_episodes,
           (unsigned)rr_pairing_get_stats(&d->core->bank.pairing)->capacity_exceeded,
           (unsigned long)ps->pending_high_water,
           (unsigned long)d->n.hb[RR_CAN_HB_PARSE_ERRORS]);
}

const char *regd_daemon_status_line(const regd_daemon *d, char *buf, size_t size)
{
    size_t len = 0;
    if (size == 0u) {
        return buf;
    }
    buf[0] = '\0';
    status_counters(d, buf, size, &len);
    status_radars(d, buf, size, &len);
    return buf;
}
