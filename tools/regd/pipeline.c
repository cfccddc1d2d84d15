/*
 * regd pipeline (pipeline.h): the frame path, stop and reload. Publishing is
 * publish.c, the timers timers.c, JSON and the status line report.c, the
 * estimators bank.c; time order is the pairing engine's (follow_time).
 */
#define _DEFAULT_SOURCE 1

#include <string.h>

#include "log.h"
#include "pipeline_internal.h"
#include "radreg/can_error.h"
#include "radreg/static_assert.h"

/* The bank publishes est->kind as the Bias frame's Estimator signal, and
 * radar ids travel in the CAN id's 3-bit radar field. */
RR_STATIC_ASSERT(RR_MAX_RADARS <= RR_CAN_RADARS, radars_fit_the_can_id_radar_field);
RR_STATIC_ASSERT(RR_EST_KIND_COUNT == RR_CAN_EST_MAX + 1u, estimator_counts_agree);
RR_STATIC_ASSERT((int)RR_EST_IGMSR == (int)RR_CAN_EST_IGMSR, igmsr_number);
RR_STATIC_ASSERT((int)RR_EST_MSR == (int)RR_CAN_EST_MSR, msr_number);
RR_STATIC_ASSERT((int)RR_EST_LS == (int)RR_CAN_EST_LS, ls_number);
RR_STATIC_ASSERT((int)RR_EST_RLS == (int)RR_CAN_EST_RLS, rls_number);
RR_STATIC_ASSERT((int)RR_EST_KF == (int)RR_CAN_EST_KF, kf_number);
RR_STATIC_ASSERT((int)RR_EST_IGMSRT == (int)RR_CAN_EST_IGMSR_T, igmsrt_number);

/* Two cores: the one in use and the one a reload builds. */
static regd_core g_cores[2];
static rr_pair_event g_events[RR_PAIRING_MAX_EVENTS];

int regd_first_time(regd_daemon *d, unsigned bit)
{
    const uint32_t m = 1u << bit;
    if ((d->logged & m) != 0u) {
        return 0;
    }
    d->logged |= m;
    return 1;
}

int regd_configured(const regd_config *cfg, unsigned r)
{
    return r < RR_MAX_RADARS && (cfg->radar_mask & (1u << r)) != 0u;
}

int regd_registered(const regd_config *cfg, unsigned r)
{
    return regd_configured(cfg, r) && r != cfg->main_radar;
}

/* ---- estimators ------------------------------------------------------------ */

const rr_estimator *regd_daemon_estimator(const regd_daemon *d, uint8_t radar, unsigned slot)
{
    if (!regd_registered(d->cfg, radar)) {
        return NULL;
    }
    return regd_bank_estimator(&d->core->bank, radar, slot);
}

int regd_daemon_set_estimator(regd_daemon *d, uint8_t radar, unsigned slot,
                              const rr_estimator *state)
{
    if (!regd_registered(d->cfg, radar)) {
        return -1;
    }
    return regd_bank_set(&d->core->bank, radar, slot, state);
}

static int core_build(regd_core *c, const regd_config *cfg)
{
    memset(c->applied_ok, 0, sizeof c->applied_ok);
    memset(c->applied, 0, sizeof c->applied);
    return regd_bank_build(&c->bank, cfg);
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

void regd_daemon_set_save_hook(regd_daemon *d, regd_save_hook hook)
{
    d->save = hook;
}

/* ---- the engine's counters across reloads ------------------------------------------ */

static uint32_t add_sat32(uint32_t a, uint32_t b)
{
    return (a > UINT32_MAX - b) ? UINT32_MAX : a + b;
}

static void stats_add(rr_pairing_stats *acc, const rr_pairing_stats *s)
{
    unsigned i;
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        acc->plots[i] = add_sat32(acc->plots[i], s->plots[i]);
        acc->samples[i] = add_sat32(acc->samples[i], s->samples[i]);
        acc->unpaired[i] = add_sat32(acc->unpaired[i], s->unpaired[i]);
        acc->time_backwards[i] = add_sat32(acc->time_backwards[i], s->time_backwards[i]);
        acc->time_ahead[i] = add_sat32(acc->time_ahead[i], s->time_ahead[i]);
    }
    for (i = 0; i < RR_STATUS_COUNT; ++i) {
        acc->rejected[i] = add_sat32(acc->rejected[i], s->rejected[i]);
    }
    acc->estimator_rejects = add_sat32(acc->estimator_rejects, s->estimator_rejects);
    acc->forced = add_sat32(acc->forced, s->forced);
    acc->reacquisitions = add_sat32(acc->reacquisitions, s->reacquisitions);
    acc->track_evictions = add_sat32(acc->track_evictions, s->track_evictions);
    acc->clock_jumps = add_sat32(acc->clock_jumps, s->clock_jumps);
    acc->clock_returns = add_sat32(acc->clock_returns, s->clock_returns);
    acc->clock_resets = add_sat32(acc->clock_resets, s->clock_resets);
    acc->cold_starts = add_sat32(acc->cold_starts, s->cold_starts);
    acc->estimator_resets = add_sat32(acc->estimator_resets, s->estimator_resets);
    acc->tracks_refused = add_sat32(acc->tracks_refused, s->tracks_refused);
    acc->capacity_episodes = add_sat32(acc->capacity_episodes, s->capacity_episodes);
    if (s->pending_high_water > acc->pending_high_water) {
        acc->pending_high_water = s->pending_high_water;
    }
    acc->capacity_exceeded = s->capacity_exceeded;
    acc->last_time = s->last_time;
}

void regd_daemon_pair_totals(const regd_daemon *d, rr_pairing_stats *out)
{
    *out = d->pair_base;
    stats_add(out, rr_pairing_get_stats(&d->core->bank.pairing));
}

void regd_daemon_parse_error(regd_daemon *d)
{
    d->n.hb[RR_CAN_HB_PARSE_ERRORS]++;
}

/* Beyond capacity the engine keeps registering with the tracks most useful
 * for it (pairing.h 6.) and counts what it dropped; regd warns once per
 * capacity episode. */
static void check_capacity(regd_daemon *d)
{
    rr_pairing_stats t;
    const rr_pairing_stats *cur = rr_pairing_get_stats(&d->core->bank.pairing);
    if (add_sat32(d->pair_base.capacity_episodes, cur->capacity_episodes) <= d->capacity_warned) {
        return;
    }
    regd_daemon_pair_totals(d, &t);
    d->capacity_warned = t.capacity_episodes;
    regd_warn("capacity exceeded (episode %lu): %lu main tracks evicted, %lu not kept, %lu plots "
              "decided early so far; registration goes on with the tracks kept (the established "
              "ones), further drops of this episode are only counted (TracksDropped, Forced)",
              (unsigned long)t.capacity_episodes, (unsigned long)t.track_evictions,
              (unsigned long)t.tracks_refused, (unsigned long)t.forced);
}

/* A registered radar whose plots keep arriving but give no sample for
 * no_sample_warn_us: warned once, until samples come again. */
static void check_no_sample(regd_daemon *d, uint8_t r)
{
    const int64_t limit = d->cfg->no_sample_warn_us;
    const uint32_t samples = add_sat32(d->pair_base.samples[r],
                                       rr_pairing_get_stats(&d->core->bank.pairing)->samples[r]);
    if (limit <= 0 || !regd_registered(d->cfg, r)) {
        return;
    }
    if (!d->no_sample[r].armed || samples != d->no_sample[r].samples) {
        if (d->no_sample[r].warned) {
            regd_info("radar %u: samples again", (unsigned)r);
        }
        d->no_sample[r].armed = 1u;
        d->no_sample[r].warned = 0u;
        d->no_sample[r].since_us = d->now_us;
        d->no_sample[r].samples = samples;
        d->no_sample[r].plots = 0u;
        return;
    }
    d->no_sample[r].plots++;
    if (!d->no_sample[r].warned &&
        (uint64_t)d->now_us - (uint64_t)d->no_sample[r].since_us >= (uint64_t)limit &&
        d->now_us >= d->no_sample[r].since_us) {
        d->no_sample[r].warned = 1u;
        d->n.no_sample_warnings++;
        regd_warn("radar %u: %lu plots in %.0f s, none gave a sample (no main-radar partner "
                  "within the gate: check its site, noise, [pairing] gates, the main radar): "
                  "[status] no_sample_warn_s",
                  (unsigned)r, (unsigned long)d->no_sample[r].plots,
                  (double)(d->now_us - d->no_sample[r].since_us) / 1e6);
    }
}

/* ---- samples and estimate updates --------------------------------------------------- */

/* The events of one pairing step: every estimator of the bank takes the
 * identical samples, then one JSON line per estimator that changed. */
static void handle_events(regd_daemon *d, const rr_pair_event *ev, size_t n)
{
    regd_bank *b = &d->core->bank;
    uint8_t r = 0;
    unsigned s = 0;
    if (regd_bank_feed(b, d->cfg, ev, n) == 0u) {
        return;
    }
    while (regd_bank_next_updated(b, d->cfg, d->now_us, &r, &s)) {
        d->n.estimate_updates++;
        regd_daemon_json(d, "update", r, s);
        ++s;
    }
}

/* Warm-started comparison estimators newer than the data start cold
 * (bank.h); the primary's check is the engine's (pairing.h 5d). */
static void check_future(regd_daemon *d, const rr_plot *p)
{
    const unsigned reset = regd_bank_check_future(&d->core->bank, d->cfg, p->radar, p->t);
    unsigned s;
    for (s = 1; s < REGD_MAX_EST; ++s) {
        if ((reset & (1u << s)) != 0u) {
            regd_daemon_json(d, "reset", p->radar, s);
        }
    }
}

/* ---- time order: the engine decides (pairing.h 5.), regd follows ----------------- */

/* What regd knew of the plot's radar and of the main radar before the push:
 * for the log lines only (the engine's verdict decides). */
typedef struct time_before {
    int64_t radar_latest;
    int64_t main_latest;
    uint8_t radar_any;
    uint8_t main_any;
} time_before;

static void time_before_get(const regd_daemon *d, uint8_t r, time_before *tb)
{
    const rr_pairing *pe = &d->core->bank.pairing;
    const uint8_t m = d->cfg->main_radar;
    tb->radar_latest = pe->latest[r];
    tb->radar_any = pe->any_latest[r];
    tb->main_latest = pe->latest[m];
    tb->main_any = pe->any_latest[m];
}

/* The engine started radar r's restored primary cold (5d): its latch, its
 * correction and its comparison estimators go with it. */
static void follow_cold_start(regd_daemon *d, const rr_plot *p)
{
    regd_bank *b = &d->core->bank;
    const uint8_t r = p->radar;
    unsigned s;
    if (!regd_registered(d->cfg, r) || b->n_est[r] == 0u) {
        return;
    }
    b->meta[r][0].latched = 0u;
    b->meta[r][0].have_rx = 0u;
    b->meta[r][0].check_future = 0u;
    d->core->applied_ok[r] = 0u;
    regd_warn("radar %u %s: the restored estimate is newer than the data (t=%lld us): cold "
              "start",
              (unsigned)r, rr_estimator_name(b->meta[r][0].kind), (long long)p->t);
    regd_daemon_json(d, "reset", r, 0u);
    for (s = 1; s < b->n_est[r]; ++s) {
        if (regd_bank_reset(b, d->cfg, r, s) == 0) {
            b->meta[r][s].check_future = 0u;
            regd_daemon_json(d, "reset", r, s);
        }
    }
}

/* Follow the verdict of the latest push (rr_pairing_time_info). */
static void follow_time(regd_daemon *d, const rr_plot *p, const time_before *tb)
{
    rr_pairing_time ti;
    if (rr_pairing_time_info(&d->core->bank.pairing, &ti) != RR_OK) {
        return;
    }
    switch (ti.verdict) {
    case RR_TIME_RESET:
        /* The engine shifted its own times; the comparisons follow. */
        regd_bank_shift_compare(&d->core->bank, ti.shift_us);
        d->n.clock_resets++;
        regd_warn("the mission clock went back %.6f s (the main radar's last %u plots): every "
                  "stored time shifted by %.6f s, estimates kept",
                  tb->main_any ? (double)(tb->main_latest - p->t) / 1e6 : 0.0,
                  (unsigned)d->cfg->pairing.clock_reset_plots, (double)ti.shift_us / 1e6);
        break;
    case RR_TIME_JUMP:
        /* One verdict per episode: the run that makes a jump is taken once. */
        d->n.clock_jumps++;
        regd_warn("radar %u: its clock jumped ahead to %lld us (%u consecutive plots agree): "
                  "taken as its new time",
                  (unsigned)p->radar, (long long)p->t, (unsigned)d->cfg->pairing.jump_plots);
        break;
    case RR_TIME_RETURN:
        d->n.clock_returns++;
        regd_warn("radar %u: its clock came back to the other radars' (%lld us, %.6f s before "
                  "its newest plot): taken again",
                  (unsigned)p->radar, (long long)p->t,
                  tb->radar_any ? (double)(tb->radar_latest - p->t) / 1e6 : 0.0);
        break;
    case RR_TIME_IN_ORDER:
    case RR_TIME_OUT_OF_DOMAIN: /* refused: plot_rejected */
    case RR_TIME_BACKWARDS:
    case RR_TIME_AHEAD:
    default:
        break;
    }
    if (ti.cold_started) {
        follow_cold_start(d, p);
    }
}

/* ---- frames ---------------------------------------------------------------------------- */

static void plot_rejected(regd_daemon *d, const rr_plot *p, double range_m, rr_status st,
                          const time_before *tb)
{
    rr_pairing_time ti;
    ti.verdict = RR_TIME_IN_ORDER;
    (void)rr_pairing_time_info(&d->core->bank.pairing, &ti);
    if (st == RR_E_TIME) {
        /* not after the radar's newest plot (5b), or held back as ahead (5c) */
        d->n.hb[RR_CAN_HB_TIME_BACKWARDS]++;
        if (regd_first_time(d, LOG_TIME_BACK)) {
            if (ti.verdict == RR_TIME_AHEAD) {
                regd_warn("radar %u: plot time %lld us far ahead of the other radars': held "
                          "back (further ones are only counted: TimeBackwards)",
                          (unsigned)p->radar, (long long)p->t);
            } else {
                regd_warn("radar %u: plot time %lld us not after the previous plot's %lld us: "
                          "rejected (further ones are only counted: TimeBackwards)",
                          (unsigned)p->radar, (long long)p->t, (long long)tb->radar_latest);
            }
        }
        return;
    }
    /* RR_E_ARG with RR_TIME_OUT_OF_DOMAIN (|t| beyond the core's time
     * domain), and every other refusal of a plot's values: OutOfRange */
    d->n.hb[RR_CAN_HB_OUT_OF_RANGE]++;
    if (regd_first_time(d, LOG_PLOT_REJECT)) {
        regd_warn("radar %u: plot (t=%lld us, %.1f m) rejected by the pairing engine: %s%s "
                  "(further ones are only counted)",
                  (unsigned)p->radar, (long long)p->t, range_m, rr_status_str(st),
                  ti.verdict == RR_TIME_OUT_OF_DOMAIN ? " (time outside the core's domain)"
                                                      : "");
    }
}

static void handle_plot(regd_daemon *d, const rr_can_plot *cp, int was_fd)
{
    const uint8_t r = cp->radar;
    rr_plot p;
    size_t n = 0;
    rr_status st;
    time_before tb;
    d->n.plots++;
    p.t = cp->timestamp_us;
    p.m.r = (rr_real)cp->range_m;
    p.m.az = (rr_real)cp->azimuth_rad;
    p.m.el = (rr_real)cp->elevation_rad;
    p.track = cp->track;
    p.radar = r;
    p.quality = cp->quality;
    time_before_get(d, r, &tb);
    st = rr_pairing_push(&d->core->bank.pairing, &p, g_events, RR_PAIRING_MAX_EVENTS, &n);
    follow_time(d, &p, &tb);
    check_capacity(d);
    check_no_sample(d, r);
    if (st != RR_OK) {
        plot_rejected(d, &p, cp->range_m, st, &tb);
        handle_events(d, g_events, n);
        return;
    }
    check_future(d, &p);
    d->n.plots_accepted++;
    if (r == d->cfg->main_radar) {
        d->any_main_plot = 1u;
    }
    if (d->cfg->corrected_plots) {
        regd_publish_corrected(d, cp, was_fd);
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
    if (regd_first_time(d, bit)) {
        regd_warn("frame 0x%03X (len %u%s): %s (further ones are only counted)", (unsigned)f->id,
                  (unsigned)f->len, (f->flags & RR_CAN_FLAG_FD) ? ", FD" : "",
                  rr_can_status_str(rc));
    }
}

/* An error frame: counted; bus-off and restarts change the link's state. */
static int handle_error_frame(regd_daemon *d, const rr_can_frame *f, unsigned li)
{
    rr_can_errinfo info;
    int result = 0;
    d->n.hb[RR_CAN_HB_ERROR_FRAMES]++;
    if (rr_can_classify_error(f, &info) == RR_CAN_OK) {
        if ((info.classes & RR_CAN_ERR_BUSOFF) != 0u || info.state == RR_CAN_STATE_BUS_OFF) {
            if (!d->bus_off[li]) {
                regd_error("link %u: bus-off", li);
            }
            d->bus_off[li] = 1u;
            result |= REGD_FRAME_BUS_OFF;
        } else if ((info.classes & RR_CAN_ERR_RESTARTED) != 0u && d->bus_off[li]) {
            regd_info("link %u: controller restarted", li);
            d->bus_off[li] = 0u;
        }
    }
    if (regd_first_time(d, LOG_ERROR_FRAME)) {
        regd_warn("error frame (class 0x%03X) on link %u (further ones are only counted: "
                  "ErrorFrames)",
                  (unsigned)f->id, li);
    }
    return result;
}

/* A data frame, classified here once: plots go through the assembler
 * (rr_can_asm_push_classified), protocol frames of other nodes are ignored. */
static void handle_data_frame(regd_daemon *d, const rr_can_frame *f, int64_t now_us)
{
    uint8_t radar = 0;
    rr_can_plot plot;
    rr_can_stream stream;
    int rc;
    const int kind = rr_can_classify(f, &radar);
    if (kind < 0) {
        count_asm_error(d, kind, f);
        return;
    }
    if (kind != RR_CAN_KIND_PLOT_A && kind != RR_CAN_KIND_PLOT_B && kind != RR_CAN_KIND_PLOT_FD) {
        d->n.ignored++; /* corrected plots, bias, heartbeat: another node's (or our) output */
        return;
    }
    if (!regd_configured(d->cfg, radar)) {
        d->n.unconfigured++;
        d->n.hb[RR_CAN_HB_UNKNOWN_ID]++;
        if (regd_first_time(d, LOG_UNCONFIGURED)) {
            regd_warn("plot frame 0x%03X of radar %u, which is not configured (counted as "
                      "UnknownId)",
                      (unsigned)f->id, (unsigned)radar);
        }
        return;
    }
    rc = rr_can_asm_push_classified(&d->as, f, kind, radar, now_us, &plot, &stream);
    if (rc == RR_CAN_ASM_COMPLETE) {
        handle_plot(d, &plot, kind == RR_CAN_KIND_PLOT_FD);
    } else if (rc < 0) {
        count_asm_error(d, rc, f);
    }
}

int regd_daemon_frame(regd_daemon *d, const rr_can_frame *f, int64_t now_us, int64_t wall_us,
                      unsigned link)
{
    int result = 0;
    const unsigned li = link < REGD_MAX_LINKS ? link : REGD_MAX_LINKS - 1u;
    if (now_us < d->now_us) {
        const uint64_t back = (uint64_t)d->now_us - (uint64_t)now_us;
        d->n.rx_time_backwards++;
        if (back > (uint64_t)REGD_CLOCK_BACK_US) {
            d->n.clock_backs++;
            if (regd_first_time(d, LOG_CLOCK_BACK)) {
                regd_warn("receive time went back %.6f s: the daemon clock follows it, timers "
                          "re-anchored (further ones are only counted: clock_backs)",
                          (double)back / 1e6);
            }
            regd_daemon_clock_back(d, now_us);
        } else {
            if (regd_first_time(d, LOG_RX_BACK)) {
                regd_warn("receive time went back %.6f s (log out of order?): frames are handled "
                          "at the latest time seen",
                          (double)back / 1e6);
            }
            now_us = d->now_us;
        }
    }
    /* Timers due up to now first: a burst at t counts the frames before t. */
    regd_daemon_advance(d, now_us);
    d->n.frames_read++;
    d->n.hb[RR_CAN_HB_RX_FRAMES]++;
    d->wall_us = wall_us;
    if ((f->flags & RR_CAN_FLAG_ERR) != 0u) {
        result = handle_error_frame(d, f, li);
    } else {
        if (d->bus_off[li]) {
            regd_info("link %u: frames flow again after bus-off", li);
            d->bus_off[li] = 0u;
        }
        handle_data_frame(d, f, now_us);
    }
    d->n.frames_done++;
    return result;
}

/* ---- stop and reload ------------------------------------------------------------------------ */

static void flush_pairing(regd_daemon *d)
{
    size_t n = 0;
    if (rr_pairing_flush(&d->core->bank.pairing, g_events, RR_PAIRING_MAX_EVENTS, &n) == RR_OK) {
        handle_events(d, g_events, n);
    }
    check_capacity(d);
}

/* At stop, a plot part still waiting for its other part (a PlotA without
 * its PlotB) is counted as UnmatchedPart: nothing received goes uncounted. */
static void count_waiting_parts(regd_daemon *d)
{
    unsigned st, r, n = 0;
    for (st = 0; st < RR_CAN_STREAM_COUNT; ++st) {
        for (r = 0; r < RR_CAN_RADARS; ++r) {
            if (d->as.slot[st][r].has_a) {
                d->as.slot[st][r].has_a = 0;
                d->as.stats.incomplete++;
                ++n;
            }
        }
    }
    if (n > 0u) {
        d->n.hb[RR_CAN_HB_UNMATCHED_PART] += n;
        regd_info("stop: %u plot part(s) still waiting for their other part: counted as "
                  "UnmatchedPart",
                  n);
    }
}

void regd_daemon_stop(regd_daemon *d)
{
    count_waiting_parts(d);
    flush_pairing(d);
    d->stopping = 1u;
    if (d->started) {
        regd_daemon_publish_bias(d, d->now_us);
        if (d->cfg->heartbeat) {
            regd_daemon_heartbeat(d, d->now_us);
        }
    }
    regd_daemon_save(d);
}

/* New periods take effect from now; timers keep their phase otherwise. */
static void retime(regd_daemon *d)
{
    regd_timer before[REGD_T_COUNT];
    unsigned i;
    memcpy(before, d->timers, sizeof before);
    regd_timers_set_periods(d);
    for (i = 0; i < REGD_T_COUNT; ++i) {
        if (d->timers[i].period_us != before[i].period_us) {
            d->timers[i].next_us = regd_time_after(d->now_us, d->timers[i].period_us);
        }
    }
}

int regd_daemon_reload(regd_daemon *d, const regd_config *cfg, const char *state_path)
{
    static uint8_t from[RR_MAX_RADARS][REGD_MAX_EST];
    regd_core *old = d->core;
    regd_core *nc = spare_core(d);
    unsigned r, s, kept, reset = 0;
    if (core_build(nc, cfg) != 0) {
        return -1;
    }
    flush_pairing(d);
    kept = regd_bank_adopt(&nc->bank, &old->bank, from);
    stats_add(&d->pair_base, rr_pairing_get_stats(&old->bank.pairing));
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if (nc->bank.n_est[r] > 0u && from[r][0] == 0u) {
            nc->applied[r] = old->applied[r]; /* the primary carried over */
            nc->applied_ok[r] = old->applied_ok[r];
        }
        for (s = 0; s < nc->bank.n_est[r]; ++s) {
            if (from[r][s] == REGD_BANK_COLD) {
                ++reset;
                regd_info("reload: radar %u %s: new or changed configuration: cold start", r,
                          rr_estimator_name(nc->bank.meta[r][s].kind));
            }
        }
    }
    d->cfg = cfg;
    d->core = nc;
    d->as.max_gap_us = cfg->part_gap_us;
    (void)snprintf(d->state_path, sizeof d->state_path, "%s", state_path ? state_path : "");
    retime(d);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < nc->bank.n_est[r]; ++s) {
            regd_daemon_json(d, "reload", (uint8_t)r, s);
        }
    }
    regd_info("reload: %u estimator states kept, %u started cold", kept, reset);
    return 0;
}
