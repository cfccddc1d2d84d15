#include "radreg/kf.h"

#include "rr_math.h"

#define KF_MAGIC 0x4b465731u /* "KFW1" */
#define KF_QUALITY_ALPHA RR_C(0.03125) /* 1/32 */

void rr_kf_config_default(rr_kf_config *cfg, const rr_sph *sample_noise)
{
    if (cfg == NULL) {
        return;
    }
    cfg->noise = (sample_noise != NULL) ? *sample_noise : rr_default_sample_noise();
    cfg->q.r = (cfg->noise.r / RR_C(50)) * (cfg->noise.r / RR_C(50));
    cfg->q.az = (cfg->noise.az / RR_C(50)) * (cfg->noise.az / RR_C(50));
    cfg->q.el = (cfg->noise.el / RR_C(50)) * (cfg->noise.el / RR_C(50));
}

rr_status rr_kf_config_check(const rr_kf_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (!rr_sph_finite(&cfg->q) || cfg->q.r < RR_C(0) || cfg->q.az < RR_C(0) ||
        cfg->q.el < RR_C(0) || !rr_sph_positive(&cfg->noise)) {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

rr_status rr_kf_init(rr_kf *s, const rr_kf_config *cfg)
{
    rr_status st;
    if (s == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_kf_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    s->cfg = *cfg;
    s->magic = KF_MAGIC;
    rr_kf_reset(s);
    return RR_OK;
}

void rr_kf_reset(rr_kf *s)
{
    if (s == NULL) {
        return;
    }
    s->count = 0u;
    s->t_latest = 0;
    s->x.r = s->x.az = s->x.el = RR_C(0);
    s->p.r = s->cfg.noise.r * s->cfg.noise.r;
    s->p.az = s->cfg.noise.az * s->cfg.noise.az;
    s->p.el = s->cfg.noise.el * s->cfg.noise.el;
    s->quality = RR_C(0);
    s->nonfinite_resets = 0u;
}

/* One scalar update; returns the squared normalised innovation. */
static rr_real kf_axis(rr_real *x, rr_real *p, rr_real q_dt, rr_real sigma, rr_real y)
{
    const rr_real r = sigma * sigma;
    const rr_real pp = *p + q_dt;
    const rr_real innov = y - *x;
    const rr_real sv = pp + r;
    const rr_real k = pp / sv;
    *x += k * innov;
    *p = (RR_C(1) - k) * pp;
    return innov * innov / sv;
}

rr_status rr_kf_push(rr_kf *s, const rr_sph *sample, rr_time_us t)
{
    rr_real dt, nis;
    if (s == NULL || sample == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != KF_MAGIC || rr_kf_config_check(&s->cfg) != RR_OK) {
        return RR_E_STATE;
    }
    if (!rr_sph_finite(sample)) {
        return RR_E_NONFINITE;
    }
    if (!rr_time_ok(t)) {
        return RR_E_ARG;
    }
    if (s->count > 0u && t < s->t_latest) {
        return RR_E_TIME;
    }
    if (s->count == 0u) {
        s->x = *sample;
        s->quality = RR_C(1);
    } else {
        dt = rr_us_to_s(t - s->t_latest);
        nis = kf_axis(&s->x.r, &s->p.r, s->cfg.q.r * dt, s->cfg.noise.r, sample->r);
        nis += kf_axis(&s->x.az, &s->p.az, s->cfg.q.az * dt, s->cfg.noise.az, sample->az);
        nis += kf_axis(&s->x.el, &s->p.el, s->cfg.q.el * dt, s->cfg.noise.el, sample->el);
        s->quality += KF_QUALITY_ALPHA *
                      ((nis <= RR_C(RR_QUALITY_GATE_CHI2) ? RR_C(1) : RR_C(0)) - s->quality);
    }
    if (s->count < UINT32_MAX) {
        s->count++;
    }
    s->t_latest = t;
    {
        /* Never RR_OK with an estimate that overflowed (absurd noise): reset,
         * count, report. */
        rr_estimate e;
        (void)rr_kf_get(s, &e);
        if (!rr_estimate_finite(&e)) {
            const uint32_t n = s->nonfinite_resets;
            rr_kf_reset(s);
            s->nonfinite_resets = rr_count_up(n);
            return RR_E_NONFINITE;
        }
    }
    return RR_OK;
}

rr_status rr_kf_get(const rr_kf *s, rr_estimate *out)
{
    if (s == NULL || out == NULL) {
        return RR_E_ARG;
    }
    out->value = s->x;
    out->std_error.r = RR_SQRT(s->p.r);
    out->std_error.az = RR_SQRT(s->p.az);
    out->std_error.el = RR_SQRT(s->p.el);
    out->quality = s->quality;
    out->count = s->count;
    out->window = s->count;
    out->iterations = (s->count > 0u) ? 1u : 0u;
    out->t = s->t_latest;
    return (s->count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_kf_shift_time(rr_kf *s, rr_time_us delta_us)
{
    if (s == NULL) {
        return RR_E_ARG;
    }
    s->t_latest = rr_time_shift(s->t_latest, delta_us);
    return RR_OK;
}

rr_status rr_kf_check(const rr_kf *s)
{
    if (s == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != KF_MAGIC || rr_kf_config_check(&s->cfg) != RR_OK ||
        !rr_sph_finite(&s->x) || !rr_sph_finite(&s->p) || !(s->p.r > RR_C(0)) ||
        !(s->p.az > RR_C(0)) || !(s->p.el > RR_C(0)) ||
        !(s->quality >= RR_C(0) && s->quality <= RR_C(1))) {
        return RR_E_STATE;
    }
    return RR_OK;
}
