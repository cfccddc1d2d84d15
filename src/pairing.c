#include "radreg/pairing.h"

#include <string.h>

#include "pairing_platform.h"
#include "radreg/geometry.h"
#include "radreg/params.h"
#include "radreg/static_assert.h"
#include "rr_math.h"

#define PAIRING_MAGIC 0x50414952u /* "PAIR" */

/* Radar ids index 32-bit masks; track history indices are uint8_t. */
RR_STATIC_ASSERT(RR_MAX_RADARS >= 2 && RR_MAX_RADARS <= 32, radars_fit_a_mask);
RR_STATIC_ASSERT(RR_TRACK_HISTORY >= 2u && RR_TRACK_HISTORY <= 255u, history_fits_uint8);
/* order[] holds uint16_t slot indices. */
RR_STATIC_ASSERT(RR_MAX_PENDING >= 1 && RR_MAX_PENDING <= 65535 && RR_MAX_TRACKS >= 1,
                 pending_fits_uint16);

/* The pending plot at position i of the time order. */
#define PENDING(e, i) (&(e)->pending[(e)->order[i]])

typedef struct event_sink {
    rr_pair_event *buf; /* NULL: events are not reported */
    size_t n;
} event_sink;

static int configured(const rr_pairing_config *cfg, uint8_t radar)
{
    return radar < (uint8_t)RR_MAX_RADARS && ((cfg->radar_mask >> radar) & 1u) != 0u;
}

static int is_registered_cfg(const rr_pairing *e, uint8_t radar)
{
    return configured(&e->cfg, radar) && radar != e->cfg.main_radar;
}

void rr_sample_noise(const rr_sph *a, const rr_sph *b, rr_sph *out)
{
    if (a == NULL || b == NULL || out == NULL) {
        return;
    }
    out->r = RR_SQRT(a->r * a->r + b->r * b->r);
    out->az = RR_SQRT(a->az * a->az + b->az * b->az);
    out->el = RR_SQRT(a->el * a->el + b->el * b->el);
}

rr_status rr_pairing_config_default(rr_pairing_config *cfg, uint32_t radar_mask,
                                    uint8_t main_radar, const rr_vec3 *sites,
                                    const rr_sph *noises, rr_estimator_kind kind)
{
    uint8_t i;
    if (cfg == NULL || sites == NULL || noises == NULL) {
        return RR_E_ARG;
    }
    if (main_radar >= (uint8_t)RR_MAX_RADARS || ((radar_mask >> main_radar) & 1u) == 0u) {
        return RR_E_CONFIG;
    }
    cfg->main_radar = main_radar;
    cfg->radar_mask = radar_mask;
    cfg->max_gap_us = 10000000;
    cfg->track_timeout_us = 60000000;
    cfg->gate_chi2 = RR_C(16.266236196238129); /* chi-square(3) 99.9 % */
    cfg->bias_prior.r = RR_C(800.0);
    cfg->bias_prior.az = RR_C(2.0) * RR_PI / RR_C(180.0);
    cfg->bias_prior.el = RR_C(2.0) * RR_PI / RR_C(180.0);
    cfg->min_count_for_gate = 20u;
    cfg->reacquire_after = 10u;
    cfg->jump_plots = RR_PAIRING_JUMP_PLOTS;
    cfg->clock_reset_plots = RR_PAIRING_CLOCK_RESET_PLOTS;
    rr_sample_config_default(&cfg->sample);
    for (i = 0; i < (uint8_t)RR_MAX_RADARS; ++i) {
        rr_sph sn;
        rr_status st;
        cfg->site[i] = sites[i];
        cfg->noise[i] = noises[i];
        rr_sample_noise(&noises[i], &noises[main_radar], &sn);
        st = rr_estimator_config_default(&cfg->estimator[i], kind,
                                         rr_sph_positive(&sn) ? &sn : NULL);
        if (st != RR_OK) {
            return st;
        }
    }
    rr_pp_config_default(cfg);
    return RR_OK;
}

/* The value of engine parameter `key` (a RR_PARAM_PAIRING row) of cfg. */
static rr_real pairing_param(const rr_pairing_config *cfg, const char *key)
{
    static const char *const names[] = {"max_gap_s",      "track_timeout_s", "gate_chi2",
                                        "bias_prior_r",   "bias_prior_az",   "bias_prior_el",
                                        "min_count_for_gate", "reacquire_after", "sample_method",
                                        "min_cos_el",     "max_abs_r",       "max_abs_az",
                                        "max_abs_el", "jump_plots", "clock_reset_plots"};
    const rr_real v[] = {(rr_real)cfg->max_gap_us / RR_C(1e6),
                        (rr_real)cfg->track_timeout_us / RR_C(1e6),
                        (rr_real)cfg->gate_chi2,
                        (rr_real)cfg->bias_prior.r,
                        (rr_real)cfg->bias_prior.az,
                        (rr_real)cfg->bias_prior.el,
                        (rr_real)cfg->min_count_for_gate,
                        (rr_real)cfg->reacquire_after,
                        cfg->sample.method == RR_SAMPLE_EXACT ? RR_C(1) : RR_C(0),
                        (rr_real)cfg->sample.min_cos_el,
                        (rr_real)cfg->sample.max_abs.r,
                        (rr_real)cfg->sample.max_abs.az,
                        (rr_real)cfg->sample.max_abs.el,
                        (rr_real)cfg->jump_plots,
                        (rr_real)cfg->clock_reset_plots};
    size_t i;
    if (strncmp(key, "platform_", 9) == 0) {
        return rr_pp_config_param(cfg, key + 9);
    }
    for (i = 0; i < sizeof names / sizeof names[0]; ++i) {
        if (strcmp(names[i], key) == 0) {
            return v[i];
        }
    }
    return (rr_real)NAN; /* a table row without a field here: fails the check */
}

/* The engine's parameters and every configured radar's site and noise
 * within the table's domains (radreg/params.h). */
static rr_status check_domains(const rr_pairing_config *cfg)
{
    const rr_param *site = rr_param_find("site", RR_PARAM_RADAR);
    const rr_param *nr = rr_param_find("noise_r", RR_PARAM_RADAR);
    const rr_param *naz = rr_param_find("noise_az", RR_PARAM_RADAR);
    const rr_param *nel = rr_param_find("noise_el", RR_PARAM_RADAR);
    size_t k;
    uint8_t i;
    for (k = 0; k < rr_param_count(); ++k) {
        const rr_param *p = rr_param_at(k);
        if ((p->scope & RR_PARAM_PAIRING) != 0u && !rr_param_in_domain_real(p, pairing_param(cfg, p->name))) {
            return RR_E_CONFIG;
        }
    }
    for (i = 0; i < (uint8_t)RR_MAX_RADARS; ++i) {
        const rr_vec3 *s = &cfg->site[i];
        const rr_sph *n = &cfg->noise[i];
        if (!configured(cfg, i)) {
            continue;
        }
        if (!rr_param_in_domain_real(site, s->x) || !rr_param_in_domain_real(site, s->y) ||
            !rr_param_in_domain_real(site, s->z) || !rr_param_in_domain_real(nr, n->r) ||
            !rr_param_in_domain_real(naz, n->az) || !rr_param_in_domain_real(nel, n->el)) {
            return RR_E_CONFIG;
        }
    }
    return RR_OK;
}

rr_status rr_pairing_config_check(const rr_pairing_config *cfg)
{
    uint8_t i;
    rr_status st;
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (cfg->radar_mask == 0u ||
        (cfg->radar_mask & ~(uint32_t)(((uint64_t)1u << RR_MAX_RADARS) - 1u)) != 0u ||
        !configured(cfg, cfg->main_radar) || cfg->max_gap_us <= 0 ||
        cfg->track_timeout_us <= 0 || !(cfg->gate_chi2 > RR_C(0)) || cfg->reacquire_after < 1u ||
        cfg->jump_plots < 1u || cfg->clock_reset_plots < 1u ||
        !RR_FINITE(cfg->gate_chi2) || !rr_sph_positive(&cfg->bias_prior)) {
        return RR_E_CONFIG;
    }
    st = rr_sample_config_check(&cfg->sample);
    if (st != RR_OK) {
        return st;
    }
    if (check_domains(cfg) != RR_OK) {
        return RR_E_CONFIG;
    }
    for (i = 0; i < (uint8_t)RR_MAX_RADARS; ++i) {
        if (!configured(cfg, i)) {
            continue;
        }
        if (!rr_vec3_finite(&cfg->site[i]) || !rr_sph_positive(&cfg->noise[i])) {
            return RR_E_CONFIG;
        }
        if (i != cfg->main_radar) {
            st = rr_estimator_config_check(&cfg->estimator[i]);
            if (st != RR_OK) {
                return st;
            }
        }
    }
    return rr_pp_config_check(cfg);
}

rr_status rr_pairing_config_set(rr_pairing_config *cfg, const char *key, double value)
{
    const rr_param *param;
    if (cfg == NULL || key == NULL) {
        return RR_E_ARG;
    }
    if (value != value) {
        return RR_E_CONFIG;
    }
    /* The keys are the parameter table's (radreg/params.h); ranges are
     * checked by rr_pairing_config_check. */
    param = rr_param_find(key, RR_PARAM_PAIRING);
    if (param == NULL) {
        return RR_E_CONFIG;
    }
    if (strncmp(key, "platform_", 9) == 0) {
        return rr_pp_config_set(cfg, key + 9, value);
    }
    if (strcmp(key, "max_gap_s") == 0 || strcmp(key, "track_timeout_s") == 0) {
        const double us = value * 1e6;
        if (!(us >= 0.0) || !(us < 9.2e18)) {
            return RR_E_CONFIG;
        }
        if (key[0] == 'm') {
            cfg->max_gap_us = (rr_time_us)(us + 0.5);
        } else {
            cfg->track_timeout_us = (rr_time_us)(us + 0.5);
        }
        return RR_OK;
    }
    if (strcmp(key, "gate_chi2") == 0) {
        cfg->gate_chi2 = (rr_real)value;
    } else if (strcmp(key, "bias_prior_r") == 0) {
        cfg->bias_prior.r = (rr_real)value;
    } else if (strcmp(key, "bias_prior_az") == 0) {
        cfg->bias_prior.az = (rr_real)value;
    } else if (strcmp(key, "bias_prior_el") == 0) {
        cfg->bias_prior.el = (rr_real)value;
    } else if (strcmp(key, "min_count_for_gate") == 0 || strcmp(key, "reacquire_after") == 0 ||
               strcmp(key, "jump_plots") == 0 || strcmp(key, "clock_reset_plots") == 0) {
        if (!(value >= 0.0) || !(value < 4294967296.0) || value != (double)(uint32_t)value) {
            return RR_E_CONFIG;
        }
        if (key[0] == 'm') {
            cfg->min_count_for_gate = (uint32_t)value;
        } else if (key[0] == 'r') {
            cfg->reacquire_after = (uint32_t)value;
        } else if (key[0] == 'j') {
            cfg->jump_plots = (uint32_t)value;
        } else {
            cfg->clock_reset_plots = (uint32_t)value;
        }
    } else if (strcmp(key, "sample_method") == 0) {
        if (value != 0.0 && value != 1.0) {
            return RR_E_CONFIG;
        }
        cfg->sample.method = (value == 0.0) ? RR_SAMPLE_LINEARISED : RR_SAMPLE_EXACT;
    } else if (strcmp(key, "min_cos_el") == 0) {
        cfg->sample.min_cos_el = (rr_real)value;
    } else if (strcmp(key, "max_abs_r") == 0) {
        cfg->sample.max_abs.r = (rr_real)value;
    } else if (strcmp(key, "max_abs_az") == 0) {
        cfg->sample.max_abs.az = (rr_real)value;
    } else if (strcmp(key, "max_abs_el") == 0) {
        cfg->sample.max_abs.el = (rr_real)value;
    } else {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

rr_status rr_pairing_config_set_estimator(rr_pairing_config *cfg, uint8_t radar,
                                          const char *key, double value)
{
    uint8_t i;
    if (cfg == NULL || key == NULL) {
        return RR_E_ARG;
    }
    if (radar != RR_ALL_RADARS) {
        if (radar >= (uint8_t)RR_MAX_RADARS) {
            return RR_E_ARG;
        }
        return rr_estimator_config_set(&cfg->estimator[radar], key, value);
    }
    for (i = 0; i < (uint8_t)RR_MAX_RADARS; ++i) {
        if (configured(cfg, i) && i != cfg->main_radar) {
            const rr_status st = rr_estimator_config_set(&cfg->estimator[i], key, value);
            if (st != RR_OK) {
                return st;
            }
        }
    }
    return RR_OK;
}

static void count(uint32_t *c)
{
    if (*c < UINT32_MAX) {
        (*c)++;
    }
}

rr_status rr_pairing_init(rr_pairing *e, const rr_pairing_config *cfg)
{
    rr_status st;
    uint32_t i, k;
    if (e == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_pairing_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    e->cfg = *cfg;
    memset(&e->stats, 0, sizeof e->stats);
    for (i = 0; i < (uint32_t)RR_MAX_RADARS; ++i) {
        e->reacquiring[i] = 0u;
        e->latest[i] = 0;
        e->any_latest[i] = 0u;
        e->restored[i] = 0u;
        e->ahead_last[i] = 0;
        e->ahead_run[i] = 0u;
        e->behind_last[i] = 0;
        e->behind_run[i] = 0u;
        e->starved[i] = 0u;
        e->reacquired[i] = 0u;
        if (configured(cfg, (uint8_t)i) && i != cfg->main_radar) {
            st = rr_estimator_init(&e->est[i], &cfg->estimator[i]);
            if (st != RR_OK) {
                e->magic = 0u;
                return st; /* cannot happen: checked above */
            }
        }
    }
    for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
        e->main[k].used = 0u;
    }
    e->n_pending = 0u;
    for (k = 0; k < (uint32_t)RR_MAX_PENDING; ++k) {
        e->order[k] = (uint16_t)k;
    }
    e->main_latest = 0;
    e->expired_at = 0;
    e->last_drop = 0;
    e->behind_first = 0;
    e->stats.last_time.verdict = RR_TIME_IN_ORDER;
    e->stats.last_time.shift_us = 0;
    e->stats.last_time.cold_started = 0u;
    e->any_main = 0u;
    rr_pp_init(e);
    e->magic = PAIRING_MAGIC;
    return RR_OK;
}

/* ---- tracks ------------------------------------------------------------ */

/* |a - b| <= limit, without overflow. */
static int within(rr_time_us a, rr_time_us b, rr_time_us limit)
{
    const uint64_t d = (a >= b) ? rr_time_span(b, a) : rr_time_span(a, b);
    return d <= (uint64_t)limit;
}

/* a is more than limit after b. */
static int after_by_more(rr_time_us a, rr_time_us b, rr_time_us limit)
{
    return a > b && rr_time_span(b, a) > (uint64_t)limit;
}

static rr_main_track *main_find(rr_pairing *e, uint16_t number)
{
    uint32_t k;
    for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
        if (e->main[k].used && e->main[k].number == number) {
            return &e->main[k];
        }
    }
    return NULL;
}

/* Forget main tracks silent for longer than the timeout (on the main
 * radar's own time, so a glitch of another radar's clock forgets nothing).
 * The sweep is O(RR_MAX_TRACKS), so it runs when the main time has advanced
 * by 1/16 of the timeout since the last one (a track is then forgotten at
 * most 6 % late), or when the table is full (force). */
static void expire_tracks(rr_pairing *e, int force)
{
    uint32_t k;
    if (!force && e->main_latest >= e->expired_at &&
        rr_time_span(e->expired_at, e->main_latest) < (uint64_t)(e->cfg.track_timeout_us / 16)) {
        return;
    }
    e->expired_at = e->main_latest;
    for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
        if (e->main[k].used &&
            after_by_more(e->main_latest, e->main[k].last, e->cfg.track_timeout_us)) {
            e->main[k].used = 0u;
        }
    }
}

/* A capacity drop (a track refused, a pending plot forced): the first after
 * a quiet track_timeout_us starts an episode. */
static void capacity_drop(rr_pairing *e)
{
    if (!e->stats.capacity_exceeded) {
        e->stats.capacity_exceeded = 1u;
        count(&e->stats.capacity_episodes);
    }
    e->last_drop = e->main_latest;
}

static void capacity_quiet(rr_pairing *e)
{
    if (e->stats.capacity_exceeded &&
        after_by_more(e->main_latest, e->last_drop, e->cfg.track_timeout_us)) {
        e->stats.capacity_exceeded = 0u;
    }
}

/* A slot for a new main track at time t (pairing.h, 6.): a free one, one
 * freed by expiry, or the stalest track's if it is silent for more than
 * max_gap_us (counted as an eviction). NULL: every track is still being
 * followed; the new one is not kept. */
static rr_main_track *main_alloc(rr_pairing *e, uint16_t number, rr_time_us t)
{
    uint32_t k, best = (uint32_t)RR_MAX_TRACKS;
    int pass;
    for (pass = 0; pass < 2 && best == (uint32_t)RR_MAX_TRACKS; ++pass) {
        if (pass == 1) {
            expire_tracks(e, 1); /* forget the silent ones before evicting */
        }
        for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
            if (!e->main[k].used) {
                best = k;
                break;
            }
        }
    }
    if (best == (uint32_t)RR_MAX_TRACKS) {
        for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
            if (after_by_more(t, e->main[k].last, e->cfg.max_gap_us) &&
                (best == (uint32_t)RR_MAX_TRACKS || e->main[k].last < e->main[best].last)) {
                best = k;
            }
        }
        if (best == (uint32_t)RR_MAX_TRACKS) {
            count(&e->stats.tracks_refused);
            capacity_drop(e);
            return NULL;
        }
        count(&e->stats.track_evictions);
    }
    e->main[best].used = 1u;
    e->main[best].number = number;
    e->main[best].head = 0u;
    e->main[best].n = 0u;
    return &e->main[best];
}

/* ---- candidates and decisions ------------------------------------------ */

/* Chi-square of sample d against estimate b, per axis normalised by
 * sigma_j^2 + sigma_main^2 + u^2. */
static rr_real innovation_chi2(const rr_pairing *e, uint8_t j, uint8_t m, const rr_sph *d,
                               const rr_sph *b, const rr_sph *u)
{
    const rr_sph *nj = &e->cfg.noise[j], *nm = &e->cfg.noise[m];
    const rr_real dr = d->r - b->r, da = rr_wrap_pi(d->az - b->az), de = d->el - b->el;
    return dr * dr / (nj->r * nj->r + nm->r * nm->r + u->r * u->r) +
           da * da / (nj->az * nj->az + nm->az * nm->az + u->az * u->az) +
           de * de / (nj->el * nj->el + nm->el * nm->el + u->el * u->el);
}

/* Consider main track `tr` interpolated between history entries a and b
 * (chronological, t_a <= p.t <= t_b) as the partner of pending plot p. */
static void consider(rr_pairing *e, rr_pending *p, const rr_main_track *tr, uint32_t a,
                     uint32_t b)
{
    const uint8_t j = p->plot.radar;
    const uint8_t m = e->cfg.main_radar;
    const rr_time_us ta = tr->t[a], tb = tr->t[b];
    rr_vec3 q;
    rr_sph d, u;
    rr_platform_geom geom;
    rr_estimate est;
    rr_real f, chi2, wide;
    rr_status st;
    int trusted;

    /* Spans as unsigned counts: no overflow whatever the times. */
    f = (tb > ta) ? (rr_real)rr_time_span(ta, p->plot.t) / (rr_real)rr_time_span(ta, tb)
                  : RR_C(0);
    q.x = tr->p[a].x + f * (tr->p[b].x - tr->p[a].x);
    q.y = tr->p[a].y + f * (tr->p[b].y - tr->p[a].y);
    q.z = tr->p[a].z + f * (tr->p[b].z - tr->p[a].z);
    if (p->reach > RR_C(0)) {
        /* Cheap pre-check: a candidate further from radar j's point than
         * any plausible sample reaches would be refused as implausible. */
        const rr_real dx = q.x - p->x.x, dy = q.y - p->x.y, dz = q.z - p->x.z;
        if (dx * dx + dy * dy + dz * dz > p->reach * p->reach) {
            p->last_reject = RR_E_IMPLAUSIBLE;
            return;
        }
    }
    st = rr_bias_sample_point(&e->cfg.sample, &e->cfg.site[j], &p->plot.m, &q, &d);
    if (st == RR_OK) {
        st = rr_pp_candidate(e, p, tr, a, b, &q, &d, &geom); /* extended model, if on */
    }
    if (st != RR_OK) {
        p->last_reject = st;
        return;
    }
    st = rr_estimator_get(&e->est[j], &est);
    if (st != RR_OK) {
        est.value.r = est.value.az = est.value.el = RR_C(0);
        est.count = 0u;
    }
    trusted = est.count >= e->cfg.min_count_for_gate;
    u = trusted ? est.std_error : e->cfg.bias_prior;
    chi2 = innovation_chi2(e, j, m, &d, &est.value, &u);
    wide = trusted ? innovation_chi2(e, j, m, &d, &est.value, &e->cfg.bias_prior) : chi2;
    if (chi2 <= e->cfg.gate_chi2 && (!p->has_candidate || chi2 < p->best_chi2)) {
        p->has_candidate = 1u;
        p->best_chi2 = chi2;
        p->best_sample = d;
        p->best_geom = geom;
        p->best_track = tr->number;
    }
    if (wide <= e->cfg.gate_chi2 && (!p->has_wide || wide < p->wide_chi2)) {
        p->has_wide = 1u;
        p->wide_chi2 = wide;
        p->wide_sample = d;
        p->wide_geom = geom;
        p->wide_track = tr->number;
    }
    if (!(chi2 <= e->cfg.gate_chi2)) {
        p->last_reject = RR_E_NOPAIR;
    }
}

/* Every consecutive pair of history entries of tr that brackets p.t within
 * the gap (normally one). */
static void consider_track(rr_pairing *e, rr_pending *p, const rr_main_track *tr)
{
    uint32_t i;
    for (i = 0; i + 1u < tr->n; ++i) {
        const uint32_t a = (tr->head + i) % RR_TRACK_HISTORY;
        const uint32_t b = (tr->head + i + 1u) % RR_TRACK_HISTORY;
        if (tr->t[a] <= p->plot.t && p->plot.t <= tr->t[b] &&
            rr_time_span(tr->t[a], tr->t[b]) <= (uint64_t)e->cfg.max_gap_us) {
            consider(e, p, tr, a, b);
            return;
        }
    }
}

/* Can no main track still bracket p? */
static int is_decidable(const rr_pairing *e, const rr_pending *p)
{
    uint32_t k;
    if (!e->any_main) {
        return 0;
    }
    if (e->main_latest >= p->plot.t &&
        rr_time_span(p->plot.t, e->main_latest) >= (uint64_t)e->cfg.max_gap_us) {
        return 1;
    }
    for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
        if (e->main[k].used) {
            const rr_time_us last = e->main[k].last;
            if (last < p->plot.t &&
                rr_time_span(last, p->plot.t) <= (uint64_t)e->cfg.max_gap_us) {
                return 0; /* its next plot may still bracket p */
            }
        }
    }
    return 1;
}

static void decide(rr_pairing *e, const rr_pending *p, int forced, event_sink *sink)
{
    const uint8_t j = p->plot.radar;
    rr_pair_event ev;
    int take_wide = 0;
    ev.plot = p->plot;
    ev.forced = (uint8_t)(forced ? 1u : 0u);
    ev.wide = 0u;
    if (e->reacquiring[j]) {
        /* Re-acquisition: gate wide; leave it once min_count_for_gate samples
         * in a row are also consistent with the estimate again. */
        take_wide = p->has_wide && !p->has_candidate;
        if (p->has_candidate) {
            if (++e->reacquired[j] >= e->cfg.min_count_for_gate) {
                e->reacquiring[j] = 0u;
                e->starved[j] = 0u;
            }
        } else if (p->has_wide) {
            e->reacquired[j] = 0u;
        }
    } else if (p->has_candidate) {
        e->starved[j] = 0u;
    } else if (p->has_wide) {
        /* Refused by the gate, accepted by the wide one: a sign that the
         * estimate has left the data. */
        if (e->starved[j] < UINT32_MAX) {
            e->starved[j]++;
        }
        if (e->starved[j] >= e->cfg.reacquire_after) {
            count(&e->stats.reacquisitions);
            e->reacquiring[j] = 1u;
            e->reacquired[j] = 0u;
            take_wide = 1;
        }
    }
    if (p->has_candidate || take_wide) {
        ev.kind = (uint8_t)RR_PAIR_SAMPLE;
        ev.sample = take_wide ? p->wide_sample : p->best_sample;
        ev.chi2 = take_wide ? p->wide_chi2 : p->best_chi2;
        ev.main_track = take_wide ? p->wide_track : p->best_track;
        ev.wide = (uint8_t)(take_wide ? 1u : 0u);
        ev.status = rr_pp_push(e, j, take_wide ? &p->wide_geom : &p->best_geom, p->plot.t,
                               &ev.sample);
        if (ev.status == RR_OK) {
            count(&e->stats.samples[j]);
        } else {
            count(&e->stats.estimator_rejects);
            if (ev.status == RR_E_NONFINITE) {
                /* the sample was finite (checked by rr_bias_sample): the
                 * estimate was not, and the estimator reset itself */
                count(&e->stats.estimator_resets);
            }
        }
    } else {
        ev.kind = (uint8_t)RR_PAIR_UNPAIRED;
        ev.sample.r = ev.sample.az = ev.sample.el = RR_C(0);
        ev.chi2 = RR_C(0);
        ev.main_track = 0u;
        ev.status = p->last_reject;
        count(&e->stats.unpaired[j]);
    }
    if (forced) {
        count(&e->stats.forced);
        capacity_drop(e);
    }
    if (sink->buf != NULL) {
        sink->buf[sink->n] = ev;
    }
    sink->n++;
}

/* order[] is a permutation of the slots: the first n_pending in time order,
 * the rest free; moving two-byte indices keeps insert and remove cheap. */
static void remove_pending(rr_pairing *e, uint32_t i)
{
    const uint16_t slot = e->order[i];
    for (; i + 1u < e->n_pending; ++i) {
        e->order[i] = e->order[i + 1u];
    }
    e->n_pending--;
    e->order[e->n_pending] = slot;
}

/* Decide, in time order, every pending plot that can be decided; a radar
 * whose oldest pending plot must wait blocks its later ones, so each
 * estimator sees its samples in time order. */
static void decide_ready(rr_pairing *e, int force_all, event_sink *sink)
{
    uint32_t i = 0u, blocked = 0u;
    while (i < e->n_pending) {
        const rr_pending *p = PENDING(e, i);
        const uint32_t bit = 1u << p->plot.radar;
        if ((blocked & bit) == 0u && (force_all || is_decidable(e, p))) {
            decide(e, p, 0, sink);
            remove_pending(e, i);
        } else {
            blocked |= bit;
            ++i;
        }
    }
}

/* ---- time order (pairing.h, 5.) ---------------------------------------- */

static rr_status validate_plot(const rr_pairing *e, const rr_plot *plot)
{
    if (!configured(&e->cfg, plot->radar)) {
        return RR_E_ARG;
    }
    if (!rr_sph_finite(&plot->m)) {
        return RR_E_NONFINITE;
    }
    if (plot->m.r <= RR_C(0)) {
        return RR_E_RANGE;
    }
    if (RR_FABS(plot->m.el) > RR_HALF_PI) {
        return RR_E_ARG;
    }
    return RR_OK;
}

static void shift_all(rr_pairing *e, rr_time_us delta_us)
{
    uint32_t i, k, h;
    for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
        for (h = 0; h < RR_TRACK_HISTORY; ++h) {
            e->main[k].t[h] = rr_time_shift(e->main[k].t[h], delta_us);
        }
        e->main[k].last = rr_time_shift(e->main[k].last, delta_us);
    }
    for (i = 0; i < (uint32_t)RR_MAX_RADARS; ++i) {
        e->latest[i] = rr_time_shift(e->latest[i], delta_us);
        e->ahead_last[i] = rr_time_shift(e->ahead_last[i], delta_us);
        e->behind_last[i] = rr_time_shift(e->behind_last[i], delta_us);
        if (is_registered_cfg(e, (uint8_t)i)) {
            (void)rr_estimator_shift_time(&e->est[i], delta_us);
            (void)rr_platform_shift_time(&e->plat[i], delta_us);
        }
    }
    for (k = 0; k < e->n_pending; ++k) {
        PENDING(e, k)->plot.t = rr_time_shift(PENDING(e, k)->plot.t, delta_us);
    }
    e->main_latest = rr_time_shift(e->main_latest, delta_us);
    e->expired_at = rr_time_shift(e->expired_at, delta_us);
    e->last_drop = rr_time_shift(e->last_drop, delta_us);
    e->behind_first = rr_time_shift(e->behind_first, delta_us);
}

/* Radar r's clock came back to the others' at t after a jump (5b): drop
 * what it stored at or after t, so that t and its later plots are taken. */
static void clock_return(rr_pairing *e, uint8_t r, rr_time_us t, event_sink *sink)
{
    uint32_t i, k;
    if (r == e->cfg.main_radar) {
        int any = 0;
        for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
            if (e->main[k].used && e->main[k].last >= t) {
                e->main[k].used = 0u;
            } else if (e->main[k].used && (!any || e->main[k].last > e->main_latest)) {
                e->main_latest = e->main[k].last;
                any = 1;
            }
        }
        if (!any) {
            e->main_latest = t;
            e->any_main = 0u;
        }
        e->expired_at = e->main_latest;
        e->last_drop = e->main_latest;
        return;
    }
    /* Its pending plots newer than t are decided now (time order per radar). */
    i = 0u;
    while (i < e->n_pending) {
        const rr_pending *p = PENDING(e, i);
        if (p->plot.radar == r && p->plot.t >= t) {
            decide(e, p, 0, sink);
            remove_pending(e, i);
        } else {
            ++i;
        }
    }
    {
        rr_estimate est;
        if (rr_estimator_get(&e->est[r], &est) == RR_OK && est.t >= t) {
            /* samples taken on the jumped clock: keep the estimate, move its
             * time just before t so that the estimator takes t again */
            (void)rr_estimator_shift_time(&e->est[r], -(rr_time_us)rr_time_span(t, est.t) - 1);
        }
    }
}

/* The time rules of pairing.h, 5a-5c, for a valid plot. RR_OK: the plot is
 * taken (e->stats.last_time.verdict says under which rule). */
static rr_status check_time(rr_pairing *e, const rr_plot *plot, event_sink *sink)
{
    const uint8_t r = plot->radar;
    const rr_time_us t = plot->t, limit = e->cfg.track_timeout_us;
    rr_time_us acc = 0, ref = 0;
    int have_acc = 0, have_ref = 0;
    uint8_t k;
    if (!rr_time_ok(t)) {
        e->stats.last_time.verdict = RR_TIME_OUT_OF_DOMAIN;
        return RR_E_ARG;
    }
    /* The others' time: their newest accepted plots (acc), and also their
     * plots held back as ahead (ref): after an outage of the whole bus every
     * radar comes back "ahead", and the second one to speak confirms the
     * first's time. */
    for (k = 0; k < (uint8_t)RR_MAX_RADARS; ++k) {
        if (k == r) {
            continue;
        }
        if (e->any_latest[k] && (!have_acc || e->latest[k] > acc)) {
            acc = e->latest[k];
            have_acc = 1;
        }
        if (e->ahead_run[k] > 0u && (!have_ref || e->ahead_last[k] > ref)) {
            ref = e->ahead_last[k];
            have_ref = 1;
        }
    }
    if (have_acc && (!have_ref || acc > ref)) {
        ref = acc;
        have_ref = 1;
    }
    if (e->any_latest[r] && t <= e->latest[r]) {
        if (!after_by_more(e->latest[r], t, limit)) {
            e->stats.last_time.verdict = RR_TIME_BACKWARDS; /* duplicate, reordered frame */
            count(&e->stats.time_backwards[r]);
            return RR_E_TIME;
        }
        if (have_acc && within(t, acc, limit)) {
            clock_return(e, r, t, sink);
            e->stats.last_time.verdict = RR_TIME_RETURN;
            count(&e->stats.clock_returns);
            return RR_OK;
        }
        if (r == e->cfg.main_radar) {
            if (e->behind_run[r] > 0u && t >= e->behind_last[r] &&
                !after_by_more(t, e->behind_last[r], limit)) {
                count(&e->behind_run[r]);
            } else {
                e->behind_run[r] = 1u;
                e->behind_first = t;
            }
            e->behind_last[r] = t;
            if (e->behind_run[r] >= e->cfg.clock_reset_plots) {
                /* Every stored time goes before the run's first plot, so that
                 * every radar's plots on the new clock come after its own.
                 * newest - first <= 2 RR_TIME_LIMIT_US: representable. */
                rr_time_us newest = e->latest[r], shift;
                for (k = 0; k < (uint8_t)RR_MAX_RADARS; ++k) {
                    if (e->any_latest[k] && e->latest[k] > newest) {
                        newest = e->latest[k];
                    }
                }
                shift = -(rr_time_us)rr_time_span(e->behind_first, newest) - 1;
                shift_all(e, shift);
                e->stats.last_time.verdict = RR_TIME_RESET;
                e->stats.last_time.shift_us = shift;
                count(&e->stats.clock_resets);
                return RR_OK;
            }
        }
        e->stats.last_time.verdict = RR_TIME_BACKWARDS;
        count(&e->stats.time_backwards[r]);
        return RR_E_TIME;
    }
    /* Ahead only when also far ahead of the radar's own newest plot: a
     * radar whose clock runs on continuously is never held back because
     * another radar's clock is far behind. */
    if (have_ref && after_by_more(t, ref, limit) &&
        (!e->any_latest[r] || after_by_more(t, e->latest[r], limit))) {
        if (e->ahead_run[r] > 0u && t >= e->ahead_last[r] &&
            !after_by_more(t, e->ahead_last[r], limit)) {
            count(&e->ahead_run[r]);
        } else {
            e->ahead_run[r] = 1u;
        }
        e->ahead_last[r] = t;
        if (e->ahead_run[r] < e->cfg.jump_plots) {
            e->stats.last_time.verdict = RR_TIME_AHEAD;
            count(&e->stats.time_ahead[r]);
            return RR_E_TIME;
        }
        e->stats.last_time.verdict = RR_TIME_JUMP; /* consistent: the radar's clock jumped */
        count(&e->stats.clock_jumps);
    }
    return RR_OK;
}

/* Bookkeeping of a taken plot of radar r at t. */
static void taken(rr_pairing *e, uint8_t r, rr_time_us t)
{
    uint8_t k;
    e->latest[r] = t;
    e->any_latest[r] = 1u;
    e->ahead_run[r] = 0u;
    e->behind_run[r] = 0u;
    /* A plot on the old time contradicts another radar's run of plots
     * ahead: that run was corrupted timestamps, not a clock. */
    for (k = 0; k < (uint8_t)RR_MAX_RADARS; ++k) {
        if (k != r && e->ahead_run[k] > 0u &&
            after_by_more(e->ahead_last[k], t, e->cfg.track_timeout_us)) {
            e->ahead_run[k] = 0u;
        }
    }
}

/* 5d: a restored estimator newer than the data starts cold. */
static void check_restored(rr_pairing *e, const rr_plot *plot)
{
    const uint8_t r = plot->radar;
    rr_estimate est;
    if (!e->restored[r]) {
        return;
    }
    e->restored[r] = 0u;
    if (rr_estimator_get(&e->est[r], &est) == RR_OK &&
        after_by_more(est.t, plot->t, e->cfg.max_gap_us) &&
        rr_estimator_init(&e->est[r], &e->cfg.estimator[r]) == RR_OK) {
        e->reacquiring[r] = 0u;
        e->starved[r] = 0u;
        e->reacquired[r] = 0u;
        e->stats.last_time.cold_started = 1u;
        count(&e->stats.cold_starts);
    }
}

/* ---- push ---------------------------------------------------------------- */

static rr_status push_main(rr_pairing *e, const rr_plot *plot, event_sink *sink)
{
    rr_main_track *tr = main_find(e, plot->track);
    rr_vec3 q;
    uint32_t i, slot;
    const rr_status st = rr_sph_to_enu(&e->cfg.site[e->cfg.main_radar], &plot->m, &q);
    if (st != RR_OK) {
        return st;
    }
    if (!e->any_main || plot->t > e->main_latest) {
        e->main_latest = plot->t;
    }
    e->any_main = 1u;
    count(&e->stats.plots[plot->radar]);
    if (tr != NULL && tr->n > 0u && plot->t <= tr->last) {
        tr->n = 0u; /* cannot happen after the time rules; restart the track */
        tr->head = 0u;
    }
    if (tr == NULL) {
        tr = main_alloc(e, plot->track, plot->t);
    }
    if (tr != NULL) {
        if (tr->n == RR_TRACK_HISTORY) {
            tr->head = (uint8_t)((tr->head + 1u) % RR_TRACK_HISTORY);
            tr->n--;
        }
        slot = (tr->head + tr->n) % RR_TRACK_HISTORY;
        tr->t[slot] = plot->t;
        tr->p[slot] = q;
        tr->last = plot->t;
        tr->n++;
        if (tr->n >= 2u) {
            const uint32_t a = (tr->head + tr->n - 2u) % RR_TRACK_HISTORY;
            for (i = 0; i < e->n_pending; ++i) {
                rr_pending *p = PENDING(e, i);
                if (tr->t[a] <= p->plot.t && p->plot.t <= plot->t &&
                    rr_time_span(tr->t[a], plot->t) <= (uint64_t)e->cfg.max_gap_us) {
                    consider(e, p, tr, a, slot);
                }
            }
        }
    }
    expire_tracks(e, 0);
    decide_ready(e, 0, sink);
    return RR_OK;
}

static rr_status push_other(rr_pairing *e, const rr_plot *plot, event_sink *sink)
{
    const uint8_t j = plot->radar;
    rr_pending *p;
    uint32_t i, k;
    if (e->n_pending == (uint32_t)RR_MAX_PENDING) {
        decide(e, PENDING(e, 0u), 1, sink); /* make room: oldest first */
        remove_pending(e, 0u);
    }
    /* Insert in time order (after equal times: arrival order kept), into the
     * first free slot. */
    {
        const uint16_t slot = e->order[e->n_pending];
        i = e->n_pending;
        while (i > 0u && PENDING(e, i - 1u)->plot.t > plot->t) {
            e->order[i] = e->order[i - 1u];
            --i;
        }
        e->order[i] = slot;
        p = &e->pending[slot];
        e->n_pending++;
        if (e->n_pending > e->stats.pending_high_water) {
            e->stats.pending_high_water = e->n_pending;
        }
    }
    p->plot = *plot;
    p->has_candidate = 0u;
    p->has_wide = 0u;
    p->best_chi2 = RR_C(0);
    p->wide_chi2 = RR_C(0);
    p->best_track = 0u;
    p->wide_track = 0u;
    p->last_reject = RR_E_NOPAIR;
    /* Radar j's point and how far a plausible sample can reach from it:
     * |d.r| <= R, |d.az| <= A, |d.el| <= E keep the reference point within
     * R + (r + R)(A + E) (arc lengths bound the chords); 0: no bound. */
    {
        const rr_sph *mx = &e->cfg.sample.max_abs;
        p->reach = RR_C(0);
        if (rr_sph_to_enu(&e->cfg.site[j], &plot->m, &p->x) == RR_OK && mx->r > RR_C(0) &&
            mx->az > RR_C(0) && mx->el > RR_C(0)) {
            p->reach = mx->r + (plot->m.r + mx->r) * (mx->az + mx->el);
        }
    }
    count(&e->stats.plots[j]);
    for (k = 0; k < (uint32_t)RR_MAX_TRACKS; ++k) {
        if (e->main[k].used) {
            consider_track(e, p, &e->main[k]);
        }
    }
    decide_ready(e, 0, sink);
    return RR_OK;
}

rr_status rr_pairing_push(rr_pairing *e, const rr_plot *plot, rr_pair_event *events,
                          size_t capacity, size_t *n_events)
{
    event_sink sink;
    rr_status st;
    if (n_events != NULL) {
        *n_events = 0u;
    }
    if (e == NULL || plot == NULL || e->magic != PAIRING_MAGIC) {
        return RR_E_ARG;
    }
    if (events != NULL && capacity < RR_PAIRING_MAX_EVENTS) {
        return RR_E_ARG;
    }
    sink.buf = events;
    sink.n = 0u;
    e->stats.last_time.verdict = RR_TIME_IN_ORDER;
    e->stats.last_time.shift_us = 0;
    e->stats.last_time.cold_started = 0u;
    st = validate_plot(e, plot);
    if (st == RR_OK) {
        st = check_time(e, plot, &sink);
    }
    if (st == RR_OK) {
        if (plot->radar == e->cfg.main_radar) {
            st = push_main(e, plot, &sink);
        } else {
            check_restored(e, plot);
            st = push_other(e, plot, &sink);
        }
    }
    if (st == RR_OK) {
        taken(e, plot->radar, plot->t);
        capacity_quiet(e);
    }
    if (st != RR_OK) {
        count(&e->stats.rejected[-(int)st]);
    }
    if (n_events != NULL) {
        *n_events = sink.n;
    }
    return st;
}

rr_status rr_pairing_flush(rr_pairing *e, rr_pair_event *events, size_t capacity,
                           size_t *n_events)
{
    event_sink sink;
    if (n_events != NULL) {
        *n_events = 0u;
    }
    if (e == NULL || e->magic != PAIRING_MAGIC ||
        (events != NULL && capacity < RR_PAIRING_MAX_EVENTS)) {
        return RR_E_ARG;
    }
    sink.buf = events;
    sink.n = 0u;
    decide_ready(e, 1, &sink);
    if (n_events != NULL) {
        *n_events = sink.n;
    }
    return RR_OK;
}

/* ---- estimates and correction ------------------------------------------- */

static int is_registered(const rr_pairing *e, uint8_t radar)
{
    return e->magic == PAIRING_MAGIC && configured(&e->cfg, radar) &&
           radar != e->cfg.main_radar;
}

rr_status rr_pairing_correct(const rr_pairing *e, const rr_plot *in, rr_plot *out)
{
    rr_estimate est;
    rr_status st;
    if (e == NULL || in == NULL || out == NULL || e->magic != PAIRING_MAGIC ||
        !configured(&e->cfg, in->radar)) {
        return RR_E_ARG;
    }
    if (in->radar == e->cfg.main_radar) {
        *out = *in;
        return RR_OK;
    }
    st = rr_estimator_get(&e->est[in->radar], &est);
    if (st != RR_OK) {
        *out = *in;
        return st;
    }
    return rr_pairing_correct_by(e, in, &est.value, out);
}

rr_status rr_pairing_correct_by(const rr_pairing *e, const rr_plot *in, const rr_sph *bias,
                                rr_plot *out)
{
    rr_plot res;
    if (e == NULL || in == NULL || bias == NULL || out == NULL || e->magic != PAIRING_MAGIC ||
        !configured(&e->cfg, in->radar)) {
        return RR_E_ARG;
    }
    res = *in;
    if (in->radar == e->cfg.main_radar) {
        *out = res;
        return RR_OK;
    }
    if (rr_platform_enabled(&e->plat[in->radar])) {
        return rr_pp_correct(e, in, bias, out);
    }
    res.m.r = in->m.r - bias->r;
    res.m.az = rr_wrap_2pi(in->m.az - bias->az);
    res.m.el = in->m.el - bias->el;
    if (res.m.el > RR_HALF_PI) {
        res.m.el = RR_HALF_PI;
    }
    if (res.m.el < -RR_HALF_PI) {
        res.m.el = -RR_HALF_PI;
    }
    if (!(res.m.r > RR_C(0))) {
        *out = *in;
        return RR_E_RANGE;
    }
    *out = res;
    return RR_OK;
}

rr_status rr_pairing_estimate(const rr_pairing *e, uint8_t radar, rr_estimate *out)
{
    if (e == NULL || out == NULL || !is_registered(e, radar)) {
        return RR_E_ARG;
    }
    return rr_estimator_get(&e->est[radar], out);
}

const rr_estimator *rr_pairing_estimator(const rr_pairing *e, uint8_t radar)
{
    if (e == NULL || !is_registered(e, radar)) {
        return NULL;
    }
    return &e->est[radar];
}

rr_status rr_pairing_restore_estimator(rr_pairing *e, uint8_t radar, const rr_estimator *state)
{
    if (e == NULL || state == NULL || !is_registered(e, radar)) {
        return RR_E_ARG;
    }
    if (state->kind != e->cfg.estimator[radar].kind || rr_estimator_check(state) != RR_OK) {
        return RR_E_STATE;
    }
    e->est[radar] = *state;
    e->restored[radar] = 1u;
    return RR_OK;
}

const rr_pairing_stats *rr_pairing_get_stats(const rr_pairing *e)
{
    return (e != NULL) ? &e->stats : NULL;
}

rr_status rr_pairing_time_info(const rr_pairing *e, rr_pairing_time *out)
{
    if (e == NULL || out == NULL || e->magic != PAIRING_MAGIC) {
        return RR_E_ARG;
    }
    *out = e->stats.last_time;
    return RR_OK;
}

rr_status rr_pairing_shift_time(rr_pairing *e, rr_time_us delta_us)
{
    if (e == NULL || e->magic != PAIRING_MAGIC) {
        return RR_E_ARG;
    }
    shift_all(e, delta_us);
    return RR_OK;
}
