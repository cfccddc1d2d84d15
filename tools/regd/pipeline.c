/*
 * regd pipeline (pipeline.h): frames in, estimates and corrected plots out.
 */
#define _DEFAULT_SOURCE 1

#include "pipeline.h"

#include <math.h>
#include <string.h>

#include "log.h"
#include "radreg/socketcan.h"
#include "state.h"

#define TWO_PI 6.283185307179586476925286766559

/* Two cores: the one in use and the one a reload builds. */
static regd_core g_cores[2];
static rr_pair_event g_events[RR_PAIRING_MAX_EVENTS];
static rr_estimator g_scratch_est;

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
    LOG_PLOT_REJECT
};

static int first_time(regd_daemon *d, unsigned bit)
{
    const uint32_t m = 1u << bit;
    if ((d->logged & m) != 0u) {
        return 0;
    }
    d->logged |= m;
    return 1;
}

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

static int configured(const regd_config *cfg, unsigned r)
{
    return r < RR_MAX_RADARS && (cfg->radar_mask & (1u << r)) != 0u;
}

static int registered(const regd_config *cfg, unsigned r)
{
    return configured(cfg, r) && r != cfg->main_radar;
}

/* ---- estimators ------------------------------------------------------------ */

static const rr_estimator *core_est(const regd_core *c, uint8_t radar, unsigned slot)
{
    if (slot == 0u) {
        return rr_pairing_estimator(&c->pairing, radar);
    }
    if (slot < c->n_est[radar]) {
        return &c->compare[radar][slot - 1u];
    }
    return NULL;
}

const rr_estimator *regd_daemon_estimator(const regd_daemon *d, uint8_t radar, unsigned slot)
{
    if (!registered(d->cfg, radar) || slot >= d->core->n_est[radar]) {
        return NULL;
    }
    return core_est(d->core, radar, slot);
}

int regd_daemon_set_estimator(regd_daemon *d, uint8_t radar, unsigned slot,
                              const rr_estimator *state)
{
    regd_core *c = d->core;
    if (!registered(d->cfg, radar) || slot >= c->n_est[radar] ||
        state->kind != c->meta[radar][slot].kind || rr_estimator_check(state) != RR_OK) {
        return -1;
    }
    if (slot == 0u) {
        return rr_pairing_restore_estimator(&c->pairing, radar, state) == RR_OK ? 0 : -1;
    }
    c->compare[radar][slot - 1u] = *state;
    return 0;
}

/* Update the Valid latch after a change of the estimate (hysteresis). */
static void update_latch(const regd_config *cfg, regd_est_meta *m, const rr_estimate *e,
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

int regd_daemon_est_status(const regd_daemon *d, uint8_t radar, unsigned slot, int64_t now_us)
{
    const rr_estimator *est = regd_daemon_estimator(d, radar, slot);
    const regd_est_meta *m;
    rr_estimate e;
    if (est == NULL || rr_estimator_get(est, &e) != RR_OK || e.count == 0u) {
        return RR_CAN_BIAS_RESET;
    }
    m = &d->core->meta[radar][slot];
    if (!m->have_rx || now_us - m->last_sample_rx_us > d->cfg->stale_after_us) {
        return RR_CAN_BIAS_STALE;
    }
    return m->latched ? RR_CAN_BIAS_VALID : RR_CAN_BIAS_CONVERGING;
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
    (void)fprintf(fp, ",\"samples\":%lu,\"window\":%lu,\"iterations\":%lu}\n",
                  (unsigned long)e.count, (unsigned long)e.window, (unsigned long)e.iterations);
}

/* ---- building a core ---------------------------------------------------------- */

static int core_build(regd_core *c, const regd_config *cfg)
{
    unsigned r, s;
    rr_status st = rr_pairing_init(&c->pairing, &cfg->pairing);
    if (st != RR_OK) {
        regd_error("the radreg core refused the configuration: %s", rr_status_str(st));
        return -1;
    }
    memset(c->meta, 0, sizeof c->meta);
    memset(c->n_est, 0, sizeof c->n_est);
    memset(c->applied_ok, 0, sizeof c->applied_ok);
    memset(c->applied, 0, sizeof c->applied);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        rr_estimator_kind kinds[REGD_MAX_EST];
        const unsigned n = regd_config_estimators(cfg, (uint8_t)r, kinds);
        c->n_est[r] = (uint8_t)n;
        for (s = 0; s < n; ++s) {
            const rr_estimator_config *ec = regd_config_estimator(cfg, (uint8_t)r, kinds[s]);
            c->meta[r][s].kind = kinds[s];
            c->meta[r][s].hash = regd_config_reg_hash(cfg, (uint8_t)r, ec);
            if (s > 0u) {
                st = rr_estimator_init(&c->compare[r][s - 1u], ec);
                if (st != RR_OK) {
                    regd_error("the radreg core refused the %s estimator of radar %u: %s",
                               rr_estimator_name(kinds[s]), r, rr_status_str(st));
                    return -1;
                }
            }
        }
    }
    return 0;
}

static regd_core *spare_core(const regd_daemon *d)
{
    return (d->core == &g_cores[0]) ? &g_cores[1] : &g_cores[0];
}

int regd_daemon_init(regd_daemon *d, const regd_config *cfg, const char *state_path,
                     regd_sink out, FILE *estimates)
{
    memset(d, 0, sizeof *d);
    d->cfg = cfg;
    d->core = &g_cores[0];
    d->out = out;
    d->estimates = estimates;
    (void)snprintf(d->state_path, sizeof d->state_path, "%s", state_path ? state_path : "");
    regd_hist_clear(&d->latency);
    if (rr_can_asm_init(&d->as, cfg->part_gap_us) != RR_CAN_OK) {
        regd_error("plot assembler: bad part gap %lld us", (long long)cfg->part_gap_us);
        return -1;
    }
    return core_build(d->core, cfg);
}

/* ---- sending -------------------------------------------------------------------- */

static void send_frame(regd_daemon *d, const rr_can_frame *f, int64_t t_us)
{
    if (d->out.send == NULL) {
        return;
    }
    if (d->out.send(d->out.ctx, f, t_us) != 0) {
        d->n.hb[RR_CAN_HB_TX_DROPS]++;
        if (first_time(d, LOG_TX_DROP)) {
            regd_warn("could not send frame 0x%03X (further send failures are only counted: "
                      "TxDrops)",
                      (unsigned)f->id);
        }
    }
}

int regd_daemon_state(const regd_daemon *d)
{
    unsigned i;
    if (d->stopping) {
        return RR_CAN_HB_STOPPING;
    }
    for (i = 0; i < REGD_MAX_LINKS; ++i) {
        if (d->link_down[i] || d->bus_off[i]) {
            return RR_CAN_HB_DEGRADED;
        }
    }
    return d->any_main_plot ? RR_CAN_HB_RUNNING : RR_CAN_HB_STARTING;
}

void regd_daemon_heartbeat(regd_daemon *d, int64_t t_us)
{
    rr_can_heartbeat hb;
    rr_can_frame f;
    unsigned page;
    const uint8_t state = (uint8_t)regd_daemon_state(d);
    /* Snapshot the counters first: the burst carries one consistent set even
     * if one of its own frames fails to send. */
    uint32_t counts[RR_CAN_HB_PAGE_COUNT];
    memcpy(counts, d->n.hb, sizeof counts);
    for (page = 0; page < RR_CAN_HB_PAGE_COUNT; ++page) {
        memset(&hb, 0, sizeof hb);
        hb.sequence = d->hb_sequence;
        hb.page = (uint8_t)page;
        hb.state = state;
        if (page == RR_CAN_HB_INFO) {
            hb.protocol_version = (uint8_t)RR_CAN_PROTOCOL_VERSION;
            hb.main_radar = d->cfg->main_radar;
        } else {
            hb.count = counts[page];
        }
        if (rr_can_heartbeat_pack(&hb, &f) > 0) {
            send_frame(d, &f, t_us);
        }
    }
    d->hb_sequence = (d->hb_sequence + 1u) & RR_CAN_HB_SEQUENCE_MAX;
    d->n.heartbeats++;
}

void regd_daemon_publish_bias(regd_daemon *d, int64_t t_us)
{
    unsigned r, s;
    regd_core *c = d->core;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if (!registered(d->cfg, r)) {
            continue;
        }
        for (s = 0; s < c->n_est[r]; ++s) {
            const rr_estimator *est = core_est(c, (uint8_t)r, s);
            rr_can_bias b0, b1, back;
            rr_can_frame f0, f1;
            rr_estimate e;
            const int status = regd_daemon_est_status(d, (uint8_t)r, s, t_us);
            memset(&e, 0, sizeof e);
            (void)rr_estimator_get(est, &e);
            memset(&b0, 0, sizeof b0);
            b0.radar = (uint8_t)r;
            b0.page = RR_CAN_BIAS_PAGE_ESTIMATE;
            b0.counter = d->bias_counter[r];
            b0.status = (uint8_t)status;
            b0.bias_range_m = (double)e.value.r;
            b0.bias_azimuth_rad = (double)e.value.az;
            b0.bias_elevation_rad = (double)e.value.el;
            b1 = b0;
            b1.page = RR_CAN_BIAS_PAGE_STATISTICS;
            b1.bias_range_m = b1.bias_azimuth_rad = b1.bias_elevation_rad = 0.0;
            b1.estimator = (uint8_t)est->kind; /* rr_estimator_kind == rr_can_estimator */
            b1.quality = (double)e.quality < 0.0 ? 0.0 : (double)e.quality > 1.0 ? 1.0
                                                                                  : (double)e.quality;
            b1.samples = e.count;
            if (rr_can_bias_pack(&b0, &f0) <= 0 || rr_can_bias_pack(&b1, &f1) <= 0) {
                d->n.bias_unrepresentable++;
                d->n.hb[RR_CAN_HB_TX_DROPS] += 2u;
                if (first_time(d, LOG_BIAS_RANGE)) {
                    regd_warn("radar %u %s estimate (%.2f m, %.4f deg, %.4f deg) is outside the "
                              "Bias frame's range: not published, plots not corrected",
                              r, rr_estimator_name(est->kind), (double)e.value.r,
                              (double)e.value.az * 180.0 / 3.14159265358979,
                              (double)e.value.el * 180.0 / 3.14159265358979);
                }
                if (s == 0u) {
                    c->applied_ok[r] = 0u;
                }
                continue;
            }
            send_frame(d, &f0, t_us);
            send_frame(d, &f1, t_us);
            d->bias_counter[r] = (uint8_t)((d->bias_counter[r] + 1u) & RR_CAN_COUNTER_MAX);
            d->n.bias_published++;
            if (s == 0u) {
                /* Correct with exactly what the bus carries. */
                int use;
                (void)rr_can_bias_unpack(&f0, &back);
                c->applied[r].r = (rr_real)back.bias_range_m;
                c->applied[r].az = (rr_real)back.bias_azimuth_rad;
                c->applied[r].el = (rr_real)back.bias_elevation_rad;
                if (d->cfg->correct_when == REGD_CORRECT_ALWAYS) {
                    use = status != RR_CAN_BIAS_RESET;
                } else {
                    use = status == RR_CAN_BIAS_VALID ||
                          (status == RR_CAN_BIAS_STALE && c->meta[r][0].latched);
                }
                c->applied_ok[r] = (uint8_t)(use ? 1u : 0u);
            }
        }
    }
}

/* ---- timers ----------------------------------------------------------------------- */

#define CATCH_UP_LIMIT_US (24ll * 3600ll * 1000000ll)

static void set_periods(regd_daemon *d)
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
    set_periods(d);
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
        for (s = 0; s < d->core->n_est[r]; ++s) {
            regd_est_meta *m = &d->core->meta[r][s];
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
        if (regd_state_save(d, d->state_path) == 0) {
            d->n.saves++;
        }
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

/* ---- samples and estimate updates --------------------------------------------------- */

static void after_update(regd_daemon *d, uint8_t r, unsigned s)
{
    regd_core *c = d->core;
    regd_est_meta *m = &c->meta[r][s];
    rr_estimate e;
    const rr_estimator *est = core_est(c, r, s);
    const rr_status st = rr_estimator_get(est, &e);
    m->have_rx = 1u;
    m->last_sample_rx_us = d->now_us;
    update_latch(d->cfg, m, &e, st);
    d->n.estimate_updates++;
    regd_daemon_json(d, "update", r, s);
}

/* The events of one pairing step: feed the comparisons the identical
 * samples, then one JSON line per estimator that changed. */
static void handle_events(regd_daemon *d, const rr_pair_event *ev, size_t n)
{
    regd_core *c = d->core;
    size_t i;
    unsigned r, s;
    int any = 0;
    for (i = 0; i < n; ++i) {
        const uint8_t j = ev[i].plot.radar;
        if (ev[i].kind != (uint8_t)RR_PAIR_SAMPLE || !registered(d->cfg, j)) {
            continue;
        }
        if (ev[i].status == RR_OK) {
            c->meta[j][0].updated = 1u;
            any = 1;
        }
        for (s = 1; s < c->n_est[j]; ++s) {
            if (rr_estimator_push(&c->compare[j][s - 1u], &ev[i].sample, ev[i].plot.t) == RR_OK) {
                c->meta[j][s].updated = 1u;
                any = 1;
            }
        }
    }
    if (!any) {
        return;
    }
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < c->n_est[r]; ++s) {
            if (c->meta[r][s].updated) {
                c->meta[r][s].updated = 0u;
                after_update(d, (uint8_t)r, s);
            }
        }
    }
}

/* A warm-started estimator newer than the data (the mission clock was reset,
 * or an old log is replayed) would refuse every sample: start it cold. */
static void check_future(regd_daemon *d, const rr_plot *p)
{
    regd_core *c = d->core;
    const uint8_t r = p->radar;
    unsigned s;
    for (s = 0; s < c->n_est[r]; ++s) {
        regd_est_meta *m = &c->meta[r][s];
        rr_estimate e;
        const rr_estimator *est;
        const rr_estimator_config *ec;
        if (!m->check_future) {
            continue;
        }
        m->check_future = 0u;
        est = core_est(c, r, s);
        if (rr_estimator_get(est, &e) != RR_OK || e.t <= p->t + d->cfg->pairing.max_gap_us) {
            continue;
        }
        ec = regd_config_estimator(d->cfg, r, m->kind);
        if (ec == NULL || rr_estimator_init(&g_scratch_est, ec) != RR_OK ||
            regd_daemon_set_estimator(d, r, s, &g_scratch_est) != 0) {
            continue;
        }
        regd_warn("radar %u %s: the restored estimate (t=%lld us) is newer than the data "
                  "(t=%lld us): cold start",
                  (unsigned)r, rr_estimator_name(m->kind), (long long)e.t, (long long)p->t);
        m->latched = 0u;
        m->have_rx = 0u;
        if (s == 0u) {
            c->applied_ok[r] = 0u;
        }
        regd_daemon_json(d, "reset", r, s);
    }
}

/* The shared mission clock went back: the main radar's plot is behind_us
 * older than its newest accepted one. Move every stored time back by
 * behind_us + 1 so that this plot is the first after them; the estimates and
 * their relative sample ages are kept. */
static void follow_clock_reset(regd_daemon *d, int64_t behind_us)
{
    regd_core *c = d->core;
    const int64_t delta_us = -behind_us - 1;
    unsigned r, s;
    (void)rr_pairing_shift_time(&c->pairing, delta_us);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 1; s < c->n_est[r]; ++s) {
            (void)rr_estimator_shift_time(&c->compare[r][s - 1u], delta_us);
        }
        if (d->has_last_plot[r]) {
            d->last_plot_t[r] += delta_us;
        }
        d->back_run[r] = 0u;
    }
    d->n.clock_resets++;
    regd_warn("the mission clock went back %.6f s (the main radar's last %u plots): every stored "
              "time shifted, estimates kept",
              (double)behind_us / 1e6, REGD_CLOCK_RESET_PLOTS);
}

/* ---- corrected plots ------------------------------------------------------------------ */

static void publish_corrected(regd_daemon *d, const rr_can_plot *in, int was_fd)
{
    const regd_config *cfg = d->cfg;
    regd_core *c = d->core;
    const uint8_t r = in->radar;
    rr_can_plot out = *in;
    rr_can_frame a, b;
    int fd, n;
    if (r == cfg->main_radar) {
        if (!cfg->forward_main) {
            return;
        }
    } else if (c->applied_ok[r]) {
        double az = in->azimuth_rad - (double)c->applied[r].az;
        if (az < 0.0) {
            az += TWO_PI;
        } else if (az >= TWO_PI) {
            az -= TWO_PI;
        }
        out.range_m = in->range_m - (double)c->applied[r].r;
        out.azimuth_rad = az;
        out.elevation_rad = in->elevation_rad - (double)c->applied[r].el;
    }
    out.counter = d->corr_counter[r];
    fd = cfg->corrected_frames == REGD_FRAMES_FD ||
         (cfg->corrected_frames == REGD_FRAMES_SAME && was_fd);
    if (fd) {
        n = rr_can_corrplot_fd_pack(&out, &a);
    } else {
        n = rr_can_plot_pack_parts(&out, RR_CAN_STREAM_CORR, &a, &b);
    }
    if (n <= 0) {
        d->n.corr_unrepresentable++;
        d->n.hb[RR_CAN_HB_TX_DROPS] += fd ? 1u : 2u;
        if (first_time(d, LOG_CORR_RANGE)) {
            regd_warn("radar %u: corrected plot (%.1f m, %.4f rad, %.4f rad) is outside the "
                      "CorrPlot ranges: dropped (counted in TxDrops)",
                      (unsigned)r, out.range_m, out.azimuth_rad, out.elevation_rad);
        }
        return;
    }
    send_frame(d, &a, d->now_us);
    if (!fd) {
        send_frame(d, &b, d->now_us);
    }
    d->corr_counter[r] = (uint8_t)((d->corr_counter[r] + 1u) & RR_CAN_COUNTER_MAX);
    d->n.corrected++;
    if (d->t_in_ns > 0) {
        const int64_t dt = regd_mono_ns() - d->t_in_ns;
        regd_hist_add(&d->latency, dt > 0 ? (uint64_t)dt : 0u);
    }
}

/* ---- frames ---------------------------------------------------------------------------- */

static void handle_plot(regd_daemon *d, const rr_can_plot *cp, int was_fd)
{
    const uint8_t r = cp->radar;
    rr_plot p;
    size_t n = 0;
    rr_status st;
    d->n.plots++;
    p.t = cp->timestamp_us;
    p.m.r = (rr_real)cp->range_m;
    p.m.az = (rr_real)cp->azimuth_rad;
    p.m.el = (rr_real)cp->elevation_rad;
    p.track = cp->track;
    p.radar = r;
    p.quality = cp->quality;
    /* PROTOCOL.md: a plot whose timestamp is not after the previous plot of
     * its radar is rejected (a duplicate, a reordered frame, a clock that
     * went back). */
    if (d->has_last_plot[r] && p.t <= d->last_plot_t[r]) {
        const int64_t behind = d->last_plot_t[r] - p.t;
        if (r == d->cfg->main_radar && behind > d->cfg->pairing.track_timeout_us &&
            d->back_run[r] + 1u >= REGD_CLOCK_RESET_PLOTS) {
            follow_clock_reset(d, behind); /* then this plot is the first on the new clock */
        } else {
            d->n.hb[RR_CAN_HB_TIME_BACKWARDS]++;
            d->back_run[r] = (uint16_t)(d->back_run[r] < 0xFFFFu ? d->back_run[r] + 1u : d->back_run[r]);
            if (first_time(d, LOG_TIME_BACK)) {
                regd_warn("radar %u: plot time %lld us not after the previous plot's %lld us: "
                          "rejected (further ones are only counted: TimeBackwards)",
                          (unsigned)r, (long long)p.t, (long long)d->last_plot_t[r]);
            }
            return;
        }
    }
    check_future(d, &p);
    st = rr_pairing_push(&d->core->pairing, &p, g_events, RR_PAIRING_MAX_EVENTS, &n);
    if (st != RR_OK) {
        if (st == RR_E_TIME) {
            d->n.hb[RR_CAN_HB_TIME_BACKWARDS]++;
        } else {
            d->n.hb[RR_CAN_HB_OUT_OF_RANGE]++;
        }
        if (first_time(d, LOG_PLOT_REJECT)) {
            regd_warn("radar %u: plot (t=%lld us, %.1f m) rejected by the pairing engine: %s "
                      "(further ones are only counted)",
                      (unsigned)r, (long long)p.t, cp->range_m, rr_status_str(st));
        }
        return;
    }
    d->has_last_plot[r] = 1u;
    d->last_plot_t[r] = p.t;
    d->back_run[r] = 0u;
    d->n.plots_accepted++;
    if (r == d->cfg->main_radar) {
        d->any_main_plot = 1u;
    }
    if (d->cfg->corrected_plots) {
        publish_corrected(d, cp, was_fd);
    }
    handle_events(d, g_events, n);
}

static void count_asm_error(regd_daemon *d, int rc, const rr_can_frame *f)
{
    unsigned page, bit;
    switch (rc) {
    case RR_CAN_E_INCOMPLETE:
    case RR_CAN_E_NO_A:
    case RR_CAN_E_COUNTER:
    case RR_CAN_E_LATE:
        page = RR_CAN_HB_UNMATCHED_PART;
        bit = LOG_UNMATCHED;
        break;
    case RR_CAN_E_DUP:
        page = RR_CAN_HB_DUPLICATE;
        bit = LOG_DUPLICATE;
        break;
    case RR_CAN_E_RANGE:
    case RR_CAN_E_NONFINITE:
    case RR_CAN_E_MUX:
        page = RR_CAN_HB_OUT_OF_RANGE;
        bit = LOG_OUT_OF_RANGE;
        break;
    case RR_CAN_E_ID:
        page = RR_CAN_HB_UNKNOWN_ID;
        bit = LOG_UNKNOWN_ID;
        break;
    default: /* RR_CAN_E_DLC, RR_CAN_E_FLAGS and anything unexpected */
        page = RR_CAN_HB_WRONG_DLC;
        bit = LOG_WRONG_DLC;
        break;
    }
    d->n.hb[page]++;
    if (first_time(d, bit)) {
        regd_warn("frame 0x%03X (len %u%s): %s (further ones are only counted)", (unsigned)f->id,
                  (unsigned)f->len, (f->flags & RR_CAN_FLAG_FD) ? ", FD" : "",
                  rr_can_status_str(rc));
    }
}

int regd_daemon_frame(regd_daemon *d, const rr_can_frame *f, int64_t now_us, int64_t wall_us,
                      unsigned link)
{
    uint8_t radar = 0;
    int kind, rc, result = 0;
    rr_can_plot plot;
    rr_can_stream stream;
    const unsigned li = link < REGD_MAX_LINKS ? link : REGD_MAX_LINKS - 1u;
    if (now_us < d->now_us) {
        d->n.rx_time_backwards++;
        if (first_time(d, LOG_RX_BACK)) {
            regd_warn("receive time went back %.6f s (log out of order?): frames are handled at "
                      "the latest time seen",
                      (double)(d->now_us - now_us) / 1e6);
        }
        now_us = d->now_us;
    }
    /* Timers due up to now first: a burst at t counts the frames before t. */
    regd_daemon_advance(d, now_us);
    d->n.frames_read++;
    d->n.hb[RR_CAN_HB_RX_FRAMES]++;
    d->wall_us = wall_us;
    if ((f->flags & RR_CAN_FLAG_ERR) != 0u) {
        rr_sc_errinfo info;
        d->n.hb[RR_CAN_HB_ERROR_FRAMES]++;
        if (rr_sc_classify_error(f, &info) == RR_SC_OK) {
            if ((info.classes & RR_SC_ERR_BUSOFF) != 0u || info.state == RR_SC_STATE_BUS_OFF) {
                if (!d->bus_off[li]) {
                    regd_error("link %u: bus-off", li);
                }
                d->bus_off[li] = 1u;
                result |= REGD_FRAME_BUS_OFF;
            } else if ((info.classes & RR_SC_ERR_RESTARTED) != 0u && d->bus_off[li]) {
                regd_info("link %u: controller restarted", li);
                d->bus_off[li] = 0u;
            }
        }
        if (first_time(d, LOG_ERROR_FRAME)) {
            regd_warn("error frame (class 0x%03X) on link %u (further ones are only counted: "
                      "ErrorFrames)",
                      (unsigned)f->id, li);
        }
        d->n.frames_done++;
        return result;
    }
    if (d->bus_off[li]) {
        regd_info("link %u: frames flow again after bus-off", li);
        d->bus_off[li] = 0u;
    }
    kind = rr_can_classify(f, &radar);
    if (kind < 0) {
        count_asm_error(d, kind, f);
        d->n.frames_done++;
        return result;
    }
    switch (kind) {
    case RR_CAN_KIND_PLOT_A:
    case RR_CAN_KIND_PLOT_B:
    case RR_CAN_KIND_PLOT_FD:
        if (!configured(d->cfg, radar)) {
            d->n.unconfigured++;
            d->n.hb[RR_CAN_HB_UNKNOWN_ID]++;
            if (first_time(d, LOG_UNCONFIGURED)) {
                regd_warn("plot frame 0x%03X of radar %u, which is not configured (counted as "
                          "UnknownId)",
                          (unsigned)f->id, (unsigned)radar);
            }
            break;
        }
        rc = rr_can_asm_push(&d->as, f, now_us, &plot, &stream);
        if (rc == RR_CAN_ASM_COMPLETE) {
            handle_plot(d, &plot, kind == RR_CAN_KIND_PLOT_FD);
        } else if (rc < 0) {
            count_asm_error(d, rc, f);
        }
        break;
    default: /* corrected plots, bias, heartbeat: another node's (or our) output */
        d->n.ignored++;
        break;
    }
    d->n.frames_done++;
    return result;
}

/* ---- stop and reload ------------------------------------------------------------------------ */

static void flush_pairing(regd_daemon *d)
{
    size_t n = 0;
    if (rr_pairing_flush(&d->core->pairing, g_events, RR_PAIRING_MAX_EVENTS, &n) == RR_OK) {
        handle_events(d, g_events, n);
    }
}

void regd_daemon_stop(regd_daemon *d)
{
    flush_pairing(d);
    d->stopping = 1u;
    if (d->started) {
        regd_daemon_publish_bias(d, d->now_us);
        if (d->cfg->heartbeat) {
            regd_daemon_heartbeat(d, d->now_us);
        }
    }
    if (d->state_path[0] != '\0' && regd_state_save(d, d->state_path) == 0) {
        d->n.saves++;
    }
}

int regd_daemon_reload(regd_daemon *d, const regd_config *cfg, const char *state_path)
{
    regd_core *old = d->core;
    regd_core *nc = spare_core(d);
    const regd_config *old_cfg = d->cfg;
    unsigned r, s, o, kept = 0, reset = 0;
    if (core_build(nc, cfg) != 0) {
        return -1;
    }
    flush_pairing(d);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < nc->n_est[r]; ++s) {
            int found = 0;
            regd_est_meta *m = &nc->meta[r][s];
            if (registered(old_cfg, r)) {
                for (o = 0; o < old->n_est[r]; ++o) {
                    if (old->meta[r][o].kind == m->kind && old->meta[r][o].hash == m->hash) {
                        const rr_estimator *src = core_est(old, (uint8_t)r, o);
                        int ok;
                        if (s == 0u) {
                            ok = rr_pairing_restore_estimator(&nc->pairing, (uint8_t)r, src) ==
                                 RR_OK;
                        } else {
                            nc->compare[r][s - 1u] = *src;
                            ok = 1;
                        }
                        if (ok) {
                            m->latched = old->meta[r][o].latched;
                            m->have_rx = old->meta[r][o].have_rx;
                            m->last_sample_rx_us = old->meta[r][o].last_sample_rx_us;
                            if (s == 0u && o == 0u) {
                                nc->applied[r] = old->applied[r];
                                nc->applied_ok[r] = old->applied_ok[r];
                            }
                            found = 1;
                        }
                        break;
                    }
                }
            }
            if (found) {
                ++kept;
            } else {
                ++reset;
                regd_info("reload: radar %u %s: new or changed configuration: cold start", r,
                          rr_estimator_name(m->kind));
            }
        }
    }
    d->cfg = cfg;
    d->core = nc;
    d->as.max_gap_us = cfg->part_gap_us;
    (void)snprintf(d->state_path, sizeof d->state_path, "%s", state_path ? state_path : "");
    /* New periods take effect from now; timers keep their phase otherwise. */
    {
        regd_timer before[REGD_T_COUNT];
        memcpy(before, d->timers, sizeof before);
        set_periods(d);
        for (s = 0; s < REGD_T_COUNT; ++s) {
            if (d->timers[s].period_us != before[s].period_us) {
                d->timers[s].next_us = d->now_us + d->timers[s].period_us;
            }
        }
    }
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if (!configured(cfg, r)) {
            d->has_last_plot[r] = 0u;
        }
        for (s = 0; s < nc->n_est[r]; ++s) {
            regd_daemon_json(d, "reload", (uint8_t)r, s);
        }
    }
    regd_info("reload: %u estimator states kept, %u started cold", kept, reset);
    return 0;
}

/* ---- status line ------------------------------------------------------------------------------ */

const char *regd_daemon_status_line(const regd_daemon *d, char *buf, size_t size)
{
    static const char *const state_names[] = {"starting", "running", "degraded", "stopping"};
    const rr_pairing_stats *ps = rr_pairing_get_stats(&d->core->pairing);
    size_t len = 0;
    unsigned r, s;
    const int state = regd_daemon_state(d);
#define APPEND(...)                                                                  \
    do {                                                                             \
        if (len < size) {                                                            \
            int n_ = snprintf(buf + len, size - len, __VA_ARGS__);                   \
            len = (n_ > 0) ? len + (size_t)n_ : len;                                 \
        }                                                                            \
    } while (0)
    if (size == 0u) {
        return buf;
    }
    buf[0] = '\0';
    APPEND("status: state=%s rx=%lu unknown_id=%lu wrong_dlc=%lu out_of_range=%lu "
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
    APPEND(" frames_read=%llu frames_done=%llu plots=%llu accepted=%llu corrected=%llu "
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
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if (!configured(d->cfg, r)) {
            continue;
        }
        APPEND(" r%u=plots:%lu", r, (unsigned long)ps->plots[r]);
        if (r == d->cfg->main_radar) {
            APPEND(",main");
            continue;
        }
        APPEND(",samples:%lu,unpaired:%lu", (unsigned long)ps->samples[r],
               (unsigned long)ps->unpaired[r]);
        for (s = 0; s < d->core->n_est[r]; ++s) {
            rr_estimate e;
            const rr_estimator *est = core_est(d->core, (uint8_t)r, s);
            memset(&e, 0, sizeof e);
            (void)rr_estimator_get(est, &e);
            APPEND(",%s:%s:%lu", rr_estimator_name(est->kind),
                   regd_bias_status_name(regd_daemon_est_status(d, (uint8_t)r, s, d->now_us)),
                   (unsigned long)e.count);
        }
    }
    APPEND(" forced=%lu evictions=%lu", (unsigned long)ps->forced,
           (unsigned long)ps->track_evictions);
#undef APPEND
    return buf;
}
