/* regd metrics in the Prometheus text format (metrics.h). */
#define _DEFAULT_SOURCE 1

#include "metrics.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "log.h"
#include "radreg/can_codec.h"
#include "stats.h"

/* The rr_status of a rejection as a label, indexed by -status. */
static const char *const reject_names[RR_STATUS_COUNT] = {
    "ok",    "arg",  "nonfinite", "range", "illcond", "implausible",
    "config", "full", "time",      "nopair", "empty",  "state"};

/* The heartbeat's rejection counters by reason. */
static const struct {
    int page;
    const char *reason;
} hb_rejections[] = {
    {RR_CAN_HB_UNKNOWN_ID, "unknown_id"},         {RR_CAN_HB_WRONG_DLC, "wrong_dlc"},
    {RR_CAN_HB_OUT_OF_RANGE, "out_of_range"},     {RR_CAN_HB_UNMATCHED_PART, "unmatched_part"},
    {RR_CAN_HB_DUPLICATE, "duplicate"},           {RR_CAN_HB_TIME_BACKWARDS, "time_backwards"},
};

static const char *const state_names[] = {"starting", "running", "degraded", "stopping"};
static const char *const bias_states[] = {"converging", "valid", "stale", "reset"};

static void head(FILE *fp, const char *name, const char *type, const char *help)
{
    (void)fprintf(fp, "# HELP %s %s\n# TYPE %s %s\n", name, help, name, type);
}

static void counter(FILE *fp, const char *name, const char *help, unsigned long long v)
{
    head(fp, name, "counter", help);
    (void)fprintf(fp, "%s %llu\n", name, v);
}

static void gauge(FILE *fp, const char *name, const char *help, double v)
{
    head(fp, name, "gauge", help);
    (void)fprintf(fp, "%s %.17g\n", name, v);
}

/* One counter per radar (every configured one). */
static void per_radar(FILE *fp, const regd_daemon *d, const char *name, const char *help,
                      const uint32_t *v, int registered_only)
{
    unsigned r;
    head(fp, name, "counter", help);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if ((d->cfg->radar_mask & (1u << r)) == 0u ||
            (registered_only && r == d->cfg->main_radar)) {
            continue;
        }
        (void)fprintf(fp, "%s{radar=\"%u\"} %lu\n", name, r, (unsigned long)v[r]);
    }
}

static void daemon_counters(FILE *fp, const regd_daemon *d)
{
    const regd_counters *n = &d->n;
    unsigned i;
    counter(fp, "regd_frames_read_total", "Frames handed to the pipeline.", n->frames_read);
    counter(fp, "regd_frames_processed_total", "Frames whose handling finished.", n->frames_done);
    counter(fp, "regd_rx_frames_total", "Frames received (heartbeat RxFrames, wraps at 2^32).",
            n->hb[RR_CAN_HB_RX_FRAMES]);
    head(fp, "regd_frames_rejected_total", "counter",
         "Frames or plot parts rejected by the protocol layer, by reason (heartbeat pages, wrap "
         "at 2^32).");
    for (i = 0; i < sizeof hb_rejections / sizeof hb_rejections[0]; ++i) {
        (void)fprintf(fp, "regd_frames_rejected_total{reason=\"%s\"} %lu\n",
                      hb_rejections[i].reason, (unsigned long)n->hb[hb_rejections[i].page]);
    }
    counter(fp, "regd_error_frames_total", "CAN error frames received.",
            n->hb[RR_CAN_HB_ERROR_FRAMES]);
    counter(fp, "regd_kernel_drops_total", "Frames the kernel dropped (receive queue overflow).",
            n->hb[RR_CAN_HB_KERNEL_DROPS]);
    counter(fp, "regd_send_failures_total", "Frames regd failed to send (heartbeat TxDrops).",
            n->hb[RR_CAN_HB_TX_DROPS]);
    counter(fp, "regd_plots_total", "Whole plots out of the assembler.", n->plots);
    counter(fp, "regd_plots_accepted_total", "Plots accepted by the pairing engine.",
            n->plots_accepted);
    counter(fp, "regd_corrected_plots_total", "Corrected plots published.", n->corrected);
    counter(fp, "regd_corrected_unrepresentable_total",
            "Corrected plots outside the DBC ranges (not sent).", n->corr_unrepresentable);
    counter(fp, "regd_bias_unrepresentable_total", "Estimates outside the DBC ranges (not sent).",
            n->bias_unrepresentable);
    counter(fp, "regd_ignored_frames_total", "Protocol frames not for regd (CorrPlot, Bias, "
            "Heartbeat).", n->ignored);
    counter(fp, "regd_unconfigured_frames_total", "Plot frames of radars not configured.",
            n->unconfigured);
    counter(fp, "regd_rx_time_backwards_total", "Receive times that went backwards.",
            n->rx_time_backwards);
    counter(fp, "regd_estimate_updates_total", "Estimator updates.", n->estimate_updates);
    counter(fp, "regd_bias_published_total", "Bias estimates sent.", n->bias_published);
    counter(fp, "regd_heartbeats_total", "Heartbeat bursts sent.", n->heartbeats);
    counter(fp, "regd_state_saves_total", "State files written.", n->saves);
    counter(fp, "regd_mission_clock_resets_total", "Mission clock resets followed.",
            n->clock_resets);
}

static void pairing_counters(FILE *fp, const regd_daemon *d)
{
    const rr_pairing_stats *ps = rr_pairing_get_stats(&d->core->bank.pairing);
    unsigned i;
    per_radar(fp, d, "regd_pairing_plots_total", "Plots accepted by the pairing engine, per radar.",
              ps->plots, 0);
    per_radar(fp, d, "regd_pairing_samples_total", "Bias samples produced, per radar.", ps->samples,
              1);
    per_radar(fp, d, "regd_pairing_unpaired_total", "Plots left without a partner, per radar.",
              ps->unpaired, 1);
    per_radar(fp, d, "regd_pairing_time_backwards_total",
              "Plots refused: not after the radar's newest plot.", ps->time_backwards, 0);
    per_radar(fp, d, "regd_pairing_time_ahead_total",
              "Plots held back: far ahead of the other radars.", ps->time_ahead, 0);
    head(fp, "regd_pairing_rejected_total", "counter",
         "Plots rejected by the pairing engine, by reason (rr_status).");
    for (i = 1; i < RR_STATUS_COUNT; ++i) {
        (void)fprintf(fp, "regd_pairing_rejected_total{reason=\"%s\"} %lu\n", reject_names[i],
                      (unsigned long)ps->rejected[i]);
    }
    counter(fp, "regd_pairing_estimator_rejects_total", "Samples the estimator refused.",
            ps->estimator_rejects);
    counter(fp, "regd_pairing_forced_total",
            "Pending plots decided early because the list was full.", ps->forced);
    counter(fp, "regd_pairing_reacquisitions_total", "Times a radar went back to the wide gate.",
            ps->reacquisitions);
    counter(fp, "regd_pairing_track_evictions_total", "Main tracks replaced (table full).",
            ps->track_evictions);
    counter(fp, "regd_pairing_clock_jumps_total", "Shared clock jumps (RR_TIME_JUMP).",
            ps->clock_jumps);
    counter(fp, "regd_pairing_clock_returns_total", "Shared clock returns (RR_TIME_RETURN).",
            ps->clock_returns);
    counter(fp, "regd_pairing_clock_resets_total", "Shared clock resets (RR_TIME_RESET).",
            ps->clock_resets);
    counter(fp, "regd_pairing_cold_starts_total", "Restored estimators newer than the data.",
            ps->cold_starts);
    counter(fp, "regd_pairing_estimator_resets_total",
            "Estimators reset on a non-finite estimate.", ps->estimator_resets);
    counter(fp, "regd_pairing_tracks_refused_total", "Main plots of a new track not kept.",
            ps->tracks_refused);
    counter(fp, "regd_pairing_capacity_episodes_total", "Capacity episodes started.",
            ps->capacity_episodes);
    gauge(fp, "regd_pairing_pending_high_water", "Most plots pending at once.",
          (double)ps->pending_high_water);
    gauge(fp, "regd_pairing_capacity_exceeded", "1 while a capacity episode lasts.",
          (double)ps->capacity_exceeded);
}

/* Per-radar, per-estimator gauges. */
static void estimators(FILE *fp, const regd_daemon *d)
{
    static const struct {
        const char *name;
        const char *help;
    } g[] = {
        {"regd_bias_range_meters", "Relative range bias estimate (radar minus main), metres."},
        {"regd_bias_azimuth_radians", "Relative azimuth bias estimate, radians."},
        {"regd_bias_elevation_radians", "Relative elevation bias estimate, radians."},
        {"regd_bias_range_std_error_meters", "1-sigma standard error of the range bias, metres."},
        {"regd_bias_azimuth_std_error_radians", "1-sigma standard error of the azimuth bias."},
        {"regd_bias_elevation_std_error_radians", "1-sigma standard error of the elevation bias."},
        {"regd_estimator_quality", "Share of recent samples consistent with the estimate, 0..1."},
        {"regd_estimator_samples", "Samples accepted since init or reset."},
        {"regd_estimator_window", "Samples currently contributing."},
    };
    unsigned k, r, s, b;
    head(fp, "regd_estimator_state", "gauge",
         "Bias status of each estimator (a state set: 1 for the current state).");
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < d->core->bank.n_est[r]; ++s) {
            const rr_estimator *est = regd_daemon_estimator(d, (uint8_t)r, s);
            const int st = regd_daemon_est_status(d, (uint8_t)r, s, d->now_us);
            for (b = 0; b < 4u; ++b) {
                (void)fprintf(fp,
                              "regd_estimator_state{radar=\"%u\",estimator=\"%s\",primary=\"%s\","
                              "state=\"%s\"} %d\n",
                              r, rr_estimator_name(est->kind), s == 0u ? "true" : "false",
                              bias_states[b], st == (int)b ? 1 : 0);
            }
        }
    }
    for (k = 0; k < sizeof g / sizeof g[0]; ++k) {
        head(fp, g[k].name, "gauge", g[k].help);
        for (r = 0; r < RR_MAX_RADARS; ++r) {
            for (s = 0; s < d->core->bank.n_est[r]; ++s) {
                const rr_estimator *est = regd_daemon_estimator(d, (uint8_t)r, s);
                rr_estimate e;
                double v[9];
                memset(&e, 0, sizeof e);
                if (rr_estimator_get(est, &e) != RR_OK && k < 7u) {
                    continue; /* no estimate yet: no value (count and window are 0) */
                }
                v[0] = (double)e.value.r;
                v[1] = (double)e.value.az;
                v[2] = (double)e.value.el;
                v[3] = (double)e.std_error.r;
                v[4] = (double)e.std_error.az;
                v[5] = (double)e.std_error.el;
                v[6] = (double)e.quality;
                v[7] = (double)e.count;
                v[8] = (double)e.window;
                (void)fprintf(fp, "%s{radar=\"%u\",estimator=\"%s\",primary=\"%s\"} %.17g\n",
                              g[k].name, r, rr_estimator_name(est->kind),
                              s == 0u ? "true" : "false", v[k]);
            }
        }
    }
}

/* The latency histogram at its octave boundaries, where its counts are
 * exact: a bucket of regd_hist never straddles a power of two, and values
 * are integer nanoseconds, so "v < 2^k ns" is "v <= (2^k - 1) ns". */
static void latency(FILE *fp, const regd_hist *h)
{
    static const char name[] = "regd_corrected_plot_latency_seconds";
    unsigned k, i = 0;
    uint64_t cum = 0;
    head(fp, name, "histogram",
         "Time from reading a plot's last frame to publishing its corrected plot.");
    for (k = 10; k <= 34u; ++k) { /* 1 us .. 17 s */
        const uint64_t below = (uint64_t)1u << k;
        for (; i < REGD_HIST_BUCKETS; ++i) {
            /* bucket i's smallest value: i below 32; (32 + sub) << (octave - 1) above */
            const uint64_t lo = i < REGD_HIST_SUB
                                    ? i
                                    : ((uint64_t)(REGD_HIST_SUB + i % REGD_HIST_SUB))
                                          << (i / REGD_HIST_SUB - 1u);
            if (lo >= below) {
                break;
            }
            cum += h->b[i];
        }
        (void)fprintf(fp, "%s_bucket{le=\"%.9g\"} %llu\n", name, (double)(below - 1u) * 1e-9,
                      (unsigned long long)cum);
    }
    (void)fprintf(fp, "%s_bucket{le=\"+Inf\"} %llu\n", name, (unsigned long long)h->count);
    (void)fprintf(fp, "%s_sum %.9g\n", name, (double)h->sum * 1e-9);
    (void)fprintf(fp, "%s_count %llu\n", name, (unsigned long long)h->count);
    gauge(fp, "regd_corrected_plot_latency_max_seconds", "Largest latency seen.",
          (double)h->max * 1e-9);
}

int regd_metrics_print(const regd_app *app, FILE *fp)
{
    const regd_daemon *d = &app->d;
    unsigned i;
    const int state = regd_daemon_state(d);
    head(fp, "regd_state", "gauge", "Heartbeat state (a state set: 1 for the current state).");
    for (i = 0; i < 4u; ++i) {
        (void)fprintf(fp, "regd_state{state=\"%s\"} %d\n", state_names[i], (state & 3) == (int)i);
    }
    head(fp, "regd_link_down", "gauge", "1 while a CAN link (by bus index) is down or missing.");
    for (i = 0; i < REGD_MAX_LINKS; ++i) {
        (void)fprintf(fp, "regd_link_down{link=\"%u\"} %d\n", i, d->link_down[i] ? 1 : 0);
    }
    daemon_counters(fp, d);
    pairing_counters(fp, d);
    estimators(fp, d);
    latency(fp, &d->latency);
    return ferror(fp) ? -1 : 0;
}

int regd_metrics_write(const regd_app *app, const char *path)
{
    static int last_errno;
    char tmp[REGD_PATH_SIZE + 8];
    FILE *fp;
    int rc, err = 0;
    (void)snprintf(tmp, sizeof tmp, "%s.tmp", path);
    fp = fopen(tmp, "w");
    if (fp == NULL) {
        err = errno;
    } else {
        rc = regd_metrics_print(app, fp);
        if (fclose(fp) != 0 || rc != 0) {
            err = errno != 0 ? errno : EIO;
            (void)remove(tmp);
        } else if (rename(tmp, path) != 0) {
            err = errno;
            (void)remove(tmp);
        }
    }
    if (err != 0) {
        if (err != last_errno) {
            regd_error("%s: cannot write the metrics: %s", path, strerror(err));
        }
        last_errno = err;
        return -1;
    }
    if (last_errno != 0) {
        regd_info("%s: metrics written again", path);
    }
    last_errno = 0;
    return 0;
}
