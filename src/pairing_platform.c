/* The pairing engine's hooks into the extended platform model. */
#include "pairing_platform.h"

#include <math.h>
#include <string.h>

#include "radreg/geometry.h"
#include "rr_math.h"

static int registered(const rr_pairing_config *cfg, uint8_t radar)
{
    return radar < (uint8_t)RR_MAX_RADARS && ((cfg->radar_mask >> radar) & 1u) != 0u &&
           radar != cfg->main_radar;
}

void rr_pp_config_default(rr_pairing_config *cfg)
{
    uint8_t i;
    for (i = 0; i < (uint8_t)RR_MAX_RADARS; ++i) {
        rr_sph sn;
        rr_sample_noise(&cfg->noise[i], &cfg->noise[cfg->main_radar], &sn);
        rr_platform_config_default(&cfg->platform[i], rr_sph_positive(&sn) ? &sn : NULL);
    }
}

rr_status rr_pp_config_check(const rr_pairing_config *cfg)
{
    uint8_t i;
    for (i = 0; i < (uint8_t)RR_MAX_RADARS; ++i) {
        if (registered(cfg, i)) {
            const rr_status st = rr_platform_config_check(&cfg->platform[i]);
            if (st != RR_OK) {
                return st;
            }
        }
    }
    return RR_OK;
}

rr_status rr_pp_config_set(rr_pairing_config *cfg, const char *key, double value)
{
    uint8_t i;
    rr_platform_config probe;
    /* Validate the key once, so an unknown key fails even with no radar. */
    rr_platform_config_default(&probe, NULL);
    if (rr_platform_config_set(&probe, key, value) != RR_OK) {
        return RR_E_CONFIG;
    }
    for (i = 0; i < (uint8_t)RR_MAX_RADARS; ++i) {
        if (registered(cfg, i)) {
            const rr_status st = rr_platform_config_set(&cfg->platform[i], key, value);
            if (st != RR_OK) {
                return st;
            }
        }
    }
    return RR_OK;
}

rr_real rr_pp_config_param(const rr_pairing_config *cfg, const char *key)
{
    static const struct {
        const char *key;
        uint32_t bit;
    } groups[] = {{"site", RR_PLATFORM_SITE}, {"tilt", RR_PLATFORM_TILT},
                  {"clock", RR_PLATFORM_CLOCK}};
    rr_platform_config def;
    const rr_platform_config *pc = NULL;
    size_t k;
    uint8_t i;
    for (i = 0; i < (uint8_t)RR_MAX_RADARS && pc == NULL; ++i) {
        if (registered(cfg, i)) {
            pc = &cfg->platform[i];
        }
    }
    if (pc == NULL) {
        rr_platform_config_default(&def, NULL);
        pc = &def;
    }
    for (k = 0; k < sizeof groups / sizeof groups[0]; ++k) {
        if (strcmp(key, groups[k].key) == 0) {
            return (pc->groups & groups[k].bit) != 0u ? RR_C(1) : RR_C(0);
        }
    }
    if (strcmp(key, "min_samples") == 0) {
        return (rr_real)pc->min_samples;
    } else if (strcmp(key, "prior_site_m") == 0) {
        return (rr_real)pc->prior_site_m;
    } else if (strcmp(key, "prior_tilt_rad") == 0) {
        return (rr_real)pc->prior_tilt_rad;
    } else if (strcmp(key, "prior_clock_s") == 0) {
        return (rr_real)pc->prior_clock_s;
    } else if (strcmp(key, "min_significance") == 0) {
        return (rr_real)pc->min_significance;
    } else if (strcmp(key, "max_se_ratio") == 0) {
        return (rr_real)pc->max_se_ratio;
    } else if (strcmp(key, "gate_chi2") == 0) {
        return pc->gate_chi2;
    } else if (strcmp(key, "kernel_scale") == 0) {
        return (rr_real)pc->kernel_scale;
    }
    return (rr_real)NAN;
}

void rr_pp_init(rr_pairing *e)
{
    uint8_t i;
    for (i = 0; i < (uint8_t)RR_MAX_RADARS; ++i) {
        if (registered(&e->cfg, i)) {
            (void)rr_platform_init(&e->plat[i], &e->cfg.platform[i]); /* checked before */
        } else {
            e->plat[i].magic = 0u;
            e->plat[i].cfg.groups = 0u;
        }
    }
}

/* Add w times the covariance of a main-radar plot at p (common ENU frame)
 * to c: the main radar's noise along its range, azimuth and elevation
 * directions at that point. */
static void add_plot_cov(rr_real c[3][3], const rr_vec3 *p, const rr_vec3 *site,
                         const rr_sph *noise, rr_real w)
{
    const rr_real x = p->x - site->x, y = p->y - site->y, z = p->z - site->z;
    const rr_real rho = RR_SQRT(x * x + y * y), r = RR_SQRT(rho * rho + z * z);
    rr_real u[3][3], s[3];
    int m, i, k;
    if (!(rho > RR_C(0))) {
        return; /* overhead: no azimuth direction (and no clock information to speak of) */
    }
    u[0][0] = x / r;
    u[0][1] = y / r;
    u[0][2] = z / r;
    u[1][0] = y / rho;
    u[1][1] = -x / rho;
    u[1][2] = RR_C(0);
    u[2][0] = -(z / r) * (x / rho);
    u[2][1] = -(z / r) * (y / rho);
    u[2][2] = rho / r;
    s[0] = noise->r;
    s[1] = rho * noise->az;
    s[2] = r * noise->el;
    for (m = 0; m < 3; ++m) {
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k) {
                c[i][k] += w * s[m] * s[m] * u[m][i] * u[m][k];
            }
        }
    }
}

/* Target velocity from the main track, from history entries other than the
 * two that bracket the plot (ring slots ia, ib): the reference point is
 * interpolated from those two, and a velocity sharing their noise would
 * correlate with the sample's noise and bias the clock offset. The oldest
 * and the newest of the other entries (they may lie on both sides of the
 * bracket). Zero (unknown: the sample then carries no clock information)
 * when fewer than two other entries span some time. cov (NULL: not
 * wanted): the covariance of its error, from the main radar's noise at the
 * two entries (zeros with v). */
static rr_vec3 track_velocity(const rr_pairing *e, const rr_main_track *tr, uint32_t ia,
                              uint32_t ib, rr_real cov[3][3])
{
    rr_vec3 v;
    uint32_t i, first = RR_TRACK_HISTORY, last = RR_TRACK_HISTORY;
    v.x = v.y = v.z = RR_C(0);
    if (cov != NULL) {
        memset(cov, 0, sizeof(rr_real[3][3]));
    }
    for (i = 0; i < tr->n; ++i) {
        const uint32_t s = (tr->head + i) % RR_TRACK_HISTORY;
        if (s == ia || s == ib) {
            continue;
        }
        if (first == RR_TRACK_HISTORY) {
            first = s;
        }
        last = s;
    }
    if (first != RR_TRACK_HISTORY && last != first && tr->t[last] > tr->t[first]) {
        const rr_real dt = rr_us_to_s(tr->t[last] - tr->t[first]);
        const uint8_t mr = e->cfg.main_radar;
        v.x = (tr->p[last].x - tr->p[first].x) / dt;
        v.y = (tr->p[last].y - tr->p[first].y) / dt;
        v.z = (tr->p[last].z - tr->p[first].z) / dt;
        if (cov != NULL) {
            add_plot_cov(cov, &tr->p[first], &e->cfg.site[mr], &e->cfg.noise[mr],
                         RR_C(1) / (dt * dt));
            add_plot_cov(cov, &tr->p[last], &e->cfg.site[mr], &e->cfg.noise[mr],
                         RR_C(1) / (dt * dt));
        }
    }
    return v;
}

/* geom's clock_sens_var (radreg/platform.h): the velocity's covariance seen
 * through the sample's sensitivity to the target position (the site columns
 * of H, up to sign), in units of the sample noise. */
static rr_real clock_sens_var(const rr_sph *noise, const rr_real sens[3][RR_PLATFORM_NPARAM],
                              const rr_real cov[3][3])
{
    rr_real out = RR_C(0);
    int k, a, c;
    for (k = 0; k < 3; ++k) {
        const rr_real sg = (k == 0) ? noise->r : (k == 1) ? noise->az : noise->el;
        rr_real q = RR_C(0);
        for (a = 0; a < 3; ++a) {
            for (c = 0; c < 3; ++c) {
                q += sens[k][a] * cov[a][c] * sens[k][c];
            }
        }
        out += q / (sg * sg);
    }
    return RR_FINITE(out) ? out : RR_C(0);
}

rr_status rr_pp_candidate(const rr_pairing *e, const rr_pending *p, const rr_main_track *tr,
                          uint32_t a, uint32_t b, const rr_vec3 *q, rr_sph *d,
                          rr_platform_geom *geom)
{
    const uint8_t j = p->plot.radar;
    const rr_platform *pl = &e->plat[j];
    geom->site = e->cfg.site[j];
    geom->m = p->plot.m;
    geom->ref = *q;
    geom->clock_sens_var = RR_C(0);
    if (!rr_platform_enabled(pl)) {
        geom->vel.x = geom->vel.y = geom->vel.z = RR_C(0); /* not used with the model off */
        return RR_OK;
    }
    if (!(pl->cfg.groups & RR_PLATFORM_CLOCK)) {
        geom->vel = track_velocity(e, tr, a, b, NULL);
        return rr_platform_correct_sample(pl, geom, d);
    }
    {
        /* the corrected sample (as rr_platform_correct_sample) and its
         * sensitivity from one evaluation of the model */
        rr_real cov[3][3], sens[3][RR_PLATFORM_NPARAM];
        rr_platform_estimate est;
        rr_status st;
        geom->vel = track_velocity(e, tr, a, b, cov);
        st = rr_platform_get(pl, &est);
        if (st == RR_OK) {
            st = rr_platform_model(geom, &est.value, pl->cfg.min_cos_el, d, sens);
        }
        if (st == RR_OK) {
            geom->clock_sens_var =
                clock_sens_var(&pl->cfg.noise, (const rr_real(*)[RR_PLATFORM_NPARAM])sens,
                               (const rr_real(*)[3])cov);
        }
        return st;
    }
}

rr_status rr_pp_push(rr_pairing *e, uint8_t j, const rr_platform_geom *geom, rr_time_us t,
                     rr_sph *sample)
{
    rr_status st;
    rr_estimate est;
    const rr_estimate *primary = NULL;
    if (!rr_platform_enabled(&e->plat[j])) {
        return rr_estimator_push(&e->est[j], sample, t);
    }
    {
        rr_sph d;
        if (rr_platform_correct_sample(&e->plat[j], geom, &d) == RR_OK) {
            *sample = d; /* with the newest estimate */
        }
    }
    st = rr_estimator_push(&e->est[j], sample, t);
    if (st == RR_OK && rr_estimator_get(&e->est[j], &est) == RR_OK &&
        est.count >= e->cfg.min_count_for_gate) {
        primary = &est;
    }
    (void)rr_platform_update(&e->plat[j], geom, t, primary, st == RR_OK);
    return st;
}

rr_status rr_pp_correct(const rr_pairing *e, const rr_plot *in, const rr_sph *b, rr_plot *out)
{
    rr_plot res = *in;
    const rr_status st =
        rr_platform_correct_plot(&e->plat[in->radar], &in->m, b, in->t, &res.m, &res.t);
    if (st != RR_OK) {
        *out = *in;
        return st;
    }
    *out = res;
    return RR_OK;
}

rr_status rr_pairing_platform(const rr_pairing *e, uint8_t radar, rr_platform_estimate *out)
{
    if (e == NULL || out == NULL || !registered(&e->cfg, radar) ||
        rr_pairing_estimator(e, radar) == NULL) {
        return RR_E_ARG;
    }
    return rr_platform_get(&e->plat[radar], out);
}

const rr_platform *rr_pairing_platform_state(const rr_pairing *e, uint8_t radar)
{
    if (e == NULL || rr_pairing_estimator(e, radar) == NULL) {
        return NULL;
    }
    return &e->plat[radar];
}

static int same_sph(const rr_sph *a, const rr_sph *b)
{
    return a->r == b->r && a->az == b->az && a->el == b->el;
}

/* Field by field: padding bytes may differ between two equal configurations. */
static int same_config(const rr_platform_config *a, const rr_platform_config *b)
{
    return a->groups == b->groups && same_sph(&a->noise, &b->noise) &&
           same_sph(&a->bias_prior, &b->bias_prior) && same_sph(&a->bias_walk, &b->bias_walk) &&
           a->prior_site_m == b->prior_site_m && a->prior_tilt_rad == b->prior_tilt_rad &&
           a->prior_clock_s == b->prior_clock_s && a->max_se_ratio == b->max_se_ratio &&
           a->min_samples == b->min_samples && a->min_significance == b->min_significance &&
           a->gate_chi2 == b->gate_chi2 && a->kernel_scale == b->kernel_scale &&
           a->min_cos_el == b->min_cos_el;
}

rr_status rr_pairing_set_platform(rr_pairing *e, uint8_t radar, const rr_platform *state)
{
    if (e == NULL || state == NULL || !registered(&e->cfg, radar) ||
        rr_pairing_estimator(e, radar) == NULL) {
        return RR_E_ARG;
    }
    if (rr_platform_check(state) != RR_OK) {
        return RR_E_STATE;
    }
    if (!rr_platform_enabled(&e->plat[radar]) ||
        !same_config(&state->cfg, &e->plat[radar].cfg)) {
        return RR_E_CONFIG;
    }
    e->plat[radar] = *state;
    return RR_OK;
}
