/* regd pipeline, publishing (pipeline.h): Bias frames (and the primary's
 * Platform frames with the extended model on), the heartbeat burst,
 * corrected plots. */
#define _DEFAULT_SOURCE 1 /* M_PI */
#include <math.h>
#include <string.h>

#include "log.h"
#include "pipeline_internal.h"
#include "radreg/static_assert.h"

#define DEG_PER_RAD (180.0 / M_PI)

void regd_send_frame(regd_daemon *d, const rr_can_frame *f, int64_t t_us)
{
    if (d->out.send == NULL) {
        return;
    }
    if (d->out.send(d->out.ctx, f, t_us) != 0) {
        d->n.hb[RR_CAN_HB_TX_DROPS]++;
        if (regd_first_time(d, LOG_TX_DROP)) {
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
    rr_pairing_stats ps;
    memcpy(counts, d->n.hb, sizeof counts);
    regd_daemon_pair_totals(d, &ps);
    /* the capacity pages: the engine's counters since start (wrap at 2^32) */
    counts[RR_CAN_HB_TRACKS_DROPPED] = ps.track_evictions + ps.tracks_refused;
    counts[RR_CAN_HB_FORCED] = ps.forced;
    counts[RR_CAN_HB_CAPACITY_EPISODES] = ps.capacity_episodes;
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
            regd_send_frame(d, &f, t_us);
        }
    }
    d->hb_sequence = (d->hb_sequence + 1u) & RR_CAN_HB_SEQUENCE_MAX;
    d->n.heartbeats++;
}

/* Both pages of one estimate; 0, or -1 if it is outside the Bias ranges. */
static int bias_frames(const regd_daemon *d, uint8_t r, const rr_estimator *est, int status,
                       rr_can_bias *b0, rr_can_frame *f0, rr_can_frame *f1)
{
    rr_can_bias b1;
    rr_estimate e;
    memset(&e, 0, sizeof e);
    (void)rr_estimator_get(est, &e);
    memset(b0, 0, sizeof *b0);
    b0->radar = r;
    b0->page = RR_CAN_BIAS_PAGE_ESTIMATE;
    b0->counter = d->bias_counter[r];
    b0->status = (uint8_t)status;
    b0->bias_range_m = (double)e.value.r;
    b0->bias_azimuth_rad = (double)e.value.az;
    b0->bias_elevation_rad = (double)e.value.el;
    b1 = *b0;
    b1.page = RR_CAN_BIAS_PAGE_STATISTICS;
    b1.bias_range_m = b1.bias_azimuth_rad = b1.bias_elevation_rad = 0.0;
    b1.estimator = (uint8_t)est->kind; /* rr_estimator_kind == rr_can_estimator (bank.c) */
    b1.quality = (double)e.quality < 0.0 ? 0.0 : (double)e.quality > 1.0 ? 1.0 : (double)e.quality;
    b1.samples = e.count;
    if (rr_can_bias_pack(b0, f0) <= 0 || rr_can_bias_pack(&b1, f1) <= 0) {
        return -1;
    }
    return 0;
}

/* The primary estimate just published becomes the correction in use:
 * exactly what the bus carries (the codec's quantised value). */
static void apply_published(regd_daemon *d, uint8_t r, const rr_can_bias *b0, int status)
{
    regd_core *c = d->core;
    rr_can_bias q;
    int use;
    if (rr_can_bias_quantised(b0, &q) != RR_CAN_OK) {
        c->applied_ok[r] = 0u;
        return;
    }
    c->applied[r].r = (rr_real)q.bias_range_m;
    c->applied[r].az = (rr_real)q.bias_azimuth_rad;
    c->applied[r].el = (rr_real)q.bias_elevation_rad;
    if (d->cfg->correct_when == REGD_CORRECT_ALWAYS) {
        use = status != RR_CAN_BIAS_RESET;
    } else {
        use = status == RR_CAN_BIAS_VALID ||
              (status == RR_CAN_BIAS_STALE && c->bank.meta[r][0].latched);
    }
    c->applied_ok[r] = (uint8_t)(use ? 1u : 0u);
}

/* One Platform_R<n> page per parameter of the model, in the same order. */
RR_STATIC_ASSERT(RR_CAN_PLATFORM_PAGE_COUNT == RR_PLATFORM_NPARAM, a_page_per_parameter);

/* Error beyond its signal's range: sent saturated (PROTOCOL.md, section 5.1). */
static double clamp_se(double se, double max)
{
    return se > max ? max : se;
}

/* The six Platform_R<n> pages of the primary's extended model, after its
 * Bias pages and with their Counter, when the model is on for radar r. */
static void publish_platform(regd_daemon *d, uint8_t r, uint8_t counter, int64_t t_us)
{
    static const double rad = M_PI / 180.0;
    static const double se_max[RR_CAN_PLATFORM_PAGE_COUNT] = {
        RR_CAN_PLATFORM_SITE_SE_MAX_M, RR_CAN_PLATFORM_SITE_SE_MAX_M,
        RR_CAN_PLATFORM_SITE_SE_MAX_M, RR_CAN_PLATFORM_TILT_SE_MAX_DEG * rad,
        RR_CAN_PLATFORM_TILT_SE_MAX_DEG * rad, RR_CAN_PLATFORM_CLOCK_SE_MAX_S};
    rr_platform_estimate pe;
    double value[RR_PLATFORM_NPARAM], se[RR_PLATFORM_NPARAM];
    unsigned k;
    if (!regd_platform_values(d, r, &pe, value, se)) {
        return;
    }
    for (k = 0; k < RR_CAN_PLATFORM_PAGE_COUNT; ++k) {
        rr_can_platform p;
        rr_can_frame f;
        memset(&p, 0, sizeof p);
        p.radar = r;
        p.page = (uint8_t)k;
        p.counter = counter;
        p.status = pe.status[k];
        p.value = value[k];
        p.std_error = clamp_se(se[k], se_max[k]);
        if (rr_can_platform_pack(&p, &f) > 0) {
            regd_send_frame(d, &f, t_us);
        } else {
            d->n.hb[RR_CAN_HB_TX_DROPS]++;
            if (regd_first_time(d, LOG_BIAS_RANGE)) {
                regd_warn("radar %u platform parameter %s (%g, standard error %g) is outside "
                          "the Platform frame's range: page not published",
                          (unsigned)r, rr_platform_param_name((int)k), value[k], se[k]);
            }
        }
    }
}

static void publish_one(regd_daemon *d, uint8_t r, unsigned s, int64_t t_us)
{
    const rr_estimator *est = regd_bank_estimator(&d->core->bank, r, s);
    const int status = regd_daemon_est_status(d, r, s, t_us);
    rr_can_bias b0;
    rr_can_frame f0, f1;
    if (bias_frames(d, r, est, status, &b0, &f0, &f1) != 0) {
        d->n.bias_unrepresentable++;
        d->n.hb[RR_CAN_HB_TX_DROPS] += 2u;
        if (regd_first_time(d, LOG_BIAS_RANGE)) {
            regd_warn("radar %u %s estimate (%.2f m, %.4f deg, %.4f deg) is outside the "
                      "Bias frame's range: not published, plots not corrected",
                      (unsigned)r, rr_estimator_name(est->kind), b0.bias_range_m,
                      b0.bias_azimuth_rad * DEG_PER_RAD, b0.bias_elevation_rad * DEG_PER_RAD);
        }
        if (s == 0u) {
            d->core->applied_ok[r] = 0u;
        }
        return;
    }
    regd_send_frame(d, &f0, t_us);
    regd_send_frame(d, &f1, t_us);
    if (s == 0u) {
        publish_platform(d, r, b0.counter, t_us);
    }
    d->bias_counter[r] = (uint8_t)((d->bias_counter[r] + 1u) & RR_CAN_COUNTER_MAX);
    d->n.bias_published++;
    if (s == 0u) {
        apply_published(d, r, &b0, status);
    }
}

void regd_daemon_publish_bias(regd_daemon *d, int64_t t_us)
{
    unsigned r, s;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if (!regd_registered(d->cfg, r)) {
            continue;
        }
        for (s = 0; s < d->core->bank.n_est[r]; ++s) {
            publish_one(d, (uint8_t)r, s, t_us);
        }
    }
}

/* ---- corrected plots ------------------------------------------------------------------ */

/* in corrected by the correction in use, through the core (rr_pairing_correct_by:
 * the azimuth wrap and the elevation clamp are the core's). 0, or -1 if the
 * corrected plot is not a plot (range not positive). */
static int correct(const regd_daemon *d, const rr_can_plot *in, rr_can_plot *out)
{
    const regd_core *c = d->core;
    rr_plot p, q;
    *out = *in;
    if (in->radar == d->cfg->main_radar || !c->applied_ok[in->radar]) {
        return 0;
    }
    memset(&p, 0, sizeof p);
    p.t = in->timestamp_us;
    p.m.r = (rr_real)in->range_m;
    p.m.az = (rr_real)in->azimuth_rad;
    p.m.el = (rr_real)in->elevation_rad;
    p.track = in->track;
    p.radar = in->radar;
    p.quality = in->quality;
    if (rr_pairing_correct_by(&c->bank.pairing, &p, &c->applied[in->radar], &q) != RR_OK) {
        out->range_m = in->range_m - (double)c->applied[in->radar].r;
        return -1;
    }
    out->range_m = (double)q.m.r;
    out->azimuth_rad = (double)q.m.az;
    out->elevation_rad = (double)q.m.el;
    return 0;
}

void regd_publish_corrected(regd_daemon *d, const rr_can_plot *in, int was_fd)
{
    const regd_config *cfg = d->cfg;
    const uint8_t r = in->radar;
    rr_can_plot out;
    rr_can_frame a, b;
    int fd, n = -1;
    if (r == cfg->main_radar && !cfg->forward_main) {
        return;
    }
    fd = cfg->corrected_frames == REGD_FRAMES_FD ||
         (cfg->corrected_frames == REGD_FRAMES_SAME && was_fd);
    if (correct(d, in, &out) == 0) {
        out.counter = d->corr_counter[r];
        n = fd ? rr_can_corrplot_fd_pack(&out, &a)
               : rr_can_plot_pack_parts(&out, RR_CAN_STREAM_CORR, &a, &b);
    }
    if (n <= 0) {
        d->n.corr_unrepresentable++;
        d->n.hb[RR_CAN_HB_TX_DROPS] += fd ? 1u : 2u;
        if (regd_first_time(d, LOG_CORR_RANGE)) {
            regd_warn("radar %u: corrected plot (%.1f m, %.4f rad, %.4f rad) is outside the "
                      "CorrPlot ranges: dropped (counted in TxDrops)",
                      (unsigned)r, out.range_m, out.azimuth_rad, out.elevation_rad);
        }
        return;
    }
    regd_send_frame(d, &a, d->now_us);
    if (!fd) {
        regd_send_frame(d, &b, d->now_us);
    }
    d->corr_counter[r] = (uint8_t)((d->corr_counter[r] + 1u) & RR_CAN_COUNTER_MAX);
    d->n.corrected++;
    if (d->t_in_ns > 0) {
        const int64_t dt = regd_mono_ns() - d->t_in_ns;
        regd_hist_add(&d->latency, dt > 0 ? (uint64_t)dt : 0u);
    }
}
