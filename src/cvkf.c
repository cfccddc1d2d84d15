#include "radreg/cvkf.h"

#include <string.h>

#include "rr_math.h"

#define CVKF_MAGIC 0x43564b31u /* "CVK1" */
#define CVKF_QUALITY_ALPHA RR_C(0.03125) /* 1/32 */
#define CVKF_DEFAULT_Q_DIV RR_C(1000)
#define CVKF_DEFAULT_RATE_DIV RR_C(100)

void rr_cvkf_config_default(rr_cvkf_config *cfg, const rr_sph *sample_noise)
{
    rr_sph n;
    if (cfg == NULL) {
        return;
    }
    n = (sample_noise != NULL) ? *sample_noise : rr_default_sample_noise();
    cfg->noise = n;
    cfg->q.r = (n.r / CVKF_DEFAULT_Q_DIV) * (n.r / CVKF_DEFAULT_Q_DIV);
    cfg->q.az = (n.az / CVKF_DEFAULT_Q_DIV) * (n.az / CVKF_DEFAULT_Q_DIV);
    cfg->q.el = (n.el / CVKF_DEFAULT_Q_DIV) * (n.el / CVKF_DEFAULT_Q_DIV);
    cfg->rate_sigma.r = n.r / CVKF_DEFAULT_RATE_DIV;
    cfg->rate_sigma.az = n.az / CVKF_DEFAULT_RATE_DIV;
    cfg->rate_sigma.el = n.el / CVKF_DEFAULT_RATE_DIV;
    cfg->gate = RR_C(RR_CVKF_DEFAULT_GATE);
    cfg->gate_reset = RR_CVKF_DEFAULT_GATE_RESET;
}

rr_status rr_cvkf_config_check(const rr_cvkf_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (!rr_sph_finite(&cfg->q) || cfg->q.r < RR_C(0) || cfg->q.az < RR_C(0) ||
        cfg->q.el < RR_C(0) || !rr_sph_positive(&cfg->noise) ||
        !rr_sph_positive(&cfg->rate_sigma) || !RR_FINITE(cfg->gate) ||
        cfg->gate < RR_C(0)) {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

rr_status rr_cvkf_init(rr_cvkf *s, const rr_cvkf_config *cfg)
{
    rr_status st;
    if (s == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_cvkf_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    s->cfg = *cfg;
    s->magic = CVKF_MAGIC;
    rr_cvkf_reset(s);
    return RR_OK;
}

static rr_real axis_of(const rr_sph *v, int d)
{
    return (d == 0) ? v->r : (d == 1) ? v->az : v->el;
}

static rr_real *axis_ptr(rr_sph *v, int d)
{
    return (d == 0) ? &v->r : (d == 1) ? &v->az : &v->el;
}

/* Start the filter on sample y (the first sample, or a restart). */
static void cvkf_start(rr_cvkf *s, const rr_sph *y)
{
    int d;
    s->b = *y;
    s->c.r = s->c.az = s->c.el = RR_C(0);
    for (d = 0; d < 3; ++d) {
        const rr_real sg = axis_of(&s->cfg.noise, d);
        const rr_real rs = axis_of(&s->cfg.rate_sigma, d);
        s->p[d][0] = sg * sg;
        s->p[d][1] = RR_C(0);
        s->p[d][2] = rs * rs;
    }
    s->used = 1u;
    s->gated_run = 0u;
}

void rr_cvkf_reset(rr_cvkf *s)
{
    rr_sph zero;
    if (s == NULL) {
        return;
    }
    zero.r = zero.az = zero.el = RR_C(0);
    cvkf_start(s, &zero);
    s->used = 0u;
    s->count = 0u;
    s->nonfinite_resets = 0u;
    s->gated = 0u;
    s->restarts = 0u;
    s->t_latest = 0;
    s->quality = RR_C(0);
}

/* Predicted state and covariance of one axis after dt seconds. */
typedef struct cv_pred {
    rr_real b, c, pbb, pbc, pcc;
} cv_pred;

static cv_pred cvkf_predict(const rr_cvkf *s, int d, rr_real dt)
{
    const rr_real q = axis_of(&s->cfg.q, d);
    const rr_real *p = s->p[d];
    cv_pred o;
    o.b = axis_of(&s->b, d) + dt * axis_of(&s->c, d);
    o.c = axis_of(&s->c, d);
    o.pbb = p[0] + dt * (RR_C(2) * p[1] + dt * p[2]) + q * dt * dt * dt / RR_C(3);
    o.pbc = p[1] + dt * p[2] + q * dt * dt / RR_C(2);
    o.pcc = p[2] + q * dt;
    return o;
}

static rr_status cvkf_push(rr_cvkf *s, const rr_sph *sample, rr_time_us t)
{
    cv_pred pr[3];
    rr_real nis = RR_C(0), nis_q = RR_C(0);
    rr_real dt;
    int d, gated;
    if (s == NULL || sample == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != CVKF_MAGIC || rr_cvkf_config_check(&s->cfg) != RR_OK) {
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
        cvkf_start(s, sample);
        s->quality = RR_C(1);
    } else {
        dt = rr_us_to_s(t - s->t_latest);
        for (d = 0; d < 3; ++d) {
            const rr_real sg = axis_of(&s->cfg.noise, d);
            rr_real nu, sv;
            pr[d] = cvkf_predict(s, d, dt);
            nu = axis_of(sample, d) - pr[d].b;
            sv = pr[d].pbb + sg * sg;
            nis += nu * nu / sv;
            nis_q += nu * nu / (sg * sg + s->p[d][0]);
        }
        gated = (s->cfg.gate > RR_C(0) && nis > s->cfg.gate);
        if (gated) {
            s->gated++;
            s->gated_run++;
        }
        if (gated && s->cfg.gate_reset > 0u && s->gated_run >= s->cfg.gate_reset) {
            /* the bias has left the gate for good: start again on this sample */
            cvkf_start(s, sample);
            s->restarts++;
        } else {
            for (d = 0; d < 3; ++d) {
                rr_real *p = s->p[d];
                if (gated) { /* predict only */
                    *axis_ptr(&s->b, d) = pr[d].b;
                    *axis_ptr(&s->c, d) = pr[d].c;
                    p[0] = pr[d].pbb;
                    p[1] = pr[d].pbc;
                    p[2] = pr[d].pcc;
                } else {
                    const rr_real sg = axis_of(&s->cfg.noise, d);
                    const rr_real sv = pr[d].pbb + sg * sg;
                    const rr_real kb = pr[d].pbb / sv, kc = pr[d].pbc / sv;
                    const rr_real nu = axis_of(sample, d) - pr[d].b;
                    *axis_ptr(&s->b, d) = pr[d].b + kb * nu;
                    *axis_ptr(&s->c, d) = pr[d].c + kc * nu;
                    /* P - K S K^T, written so that it stays symmetric */
                    p[0] = pr[d].pbb - kb * pr[d].pbb;
                    p[1] = pr[d].pbc - kb * pr[d].pbc;
                    p[2] = pr[d].pcc - kc * pr[d].pbc;
                }
            }
            if (!gated) {
                s->gated_run = 0u;
                if (s->used < UINT32_MAX) {
                    s->used++;
                }
            }
        }
        s->quality += CVKF_QUALITY_ALPHA *
                      ((nis_q <= RR_C(RR_QUALITY_GATE_CHI2) ? RR_C(1) : RR_C(0)) - s->quality);
    }
    if (s->count < UINT32_MAX) {
        s->count++;
    }
    s->t_latest = t;
    return RR_OK;
}

rr_status rr_cvkf_get(const rr_cvkf *s, rr_estimate *out)
{
    if (s == NULL || out == NULL) {
        return RR_E_ARG;
    }
    memset(out, 0, sizeof *out);
    if (s->count == 0u) {
        return RR_E_EMPTY;
    }
    out->value = s->b;
    out->std_error.r = RR_SQRT(s->p[0][0]);
    out->std_error.az = RR_SQRT(s->p[1][0]);
    out->std_error.el = RR_SQRT(s->p[2][0]);
    out->quality = s->quality;
    out->count = s->count;
    out->window = s->used;
    out->iterations = 1u;
    out->t = s->t_latest;
    return RR_OK;
}

rr_status rr_cvkf_rate(const rr_cvkf *s, rr_sph *rate)
{
    if (s == NULL || rate == NULL) {
        return RR_E_ARG;
    }
    *rate = s->c;
    return (s->count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_cvkf_shift_time(rr_cvkf *s, rr_time_us delta_us)
{
    if (s == NULL) {
        return RR_E_ARG;
    }
    s->t_latest = rr_time_shift(s->t_latest, delta_us);
    return RR_OK;
}

rr_status rr_cvkf_check(const rr_cvkf *s)
{
    int d;
    if (s == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != CVKF_MAGIC || rr_cvkf_config_check(&s->cfg) != RR_OK ||
        !rr_sph_finite(&s->b) || !rr_sph_finite(&s->c) ||
        !(s->quality >= RR_C(0) && s->quality <= RR_C(1)) || s->used > s->count ||
        s->gated > s->count) {
        return RR_E_STATE;
    }
    for (d = 0; d < 3; ++d) {
        const rr_real *p = s->p[d];
        if (!RR_FINITE(p[0]) || !RR_FINITE(p[1]) || !RR_FINITE(p[2]) || !(p[0] > RR_C(0)) ||
            !(p[2] > RR_C(0)) || !(p[0] * p[2] >= p[1] * p[1] * RR_C(0.99))) {
            return RR_E_STATE;
        }
    }
    return RR_OK;
}

rr_status rr_cvkf_push(rr_cvkf *s, const rr_sph *sample, rr_time_us t)
{
    rr_estimate e;
    const rr_status st = cvkf_push(s, sample, t);
    /* Never RR_OK with an estimate that overflowed: reset, count, report. */
    if (st == RR_OK && rr_cvkf_get(s, &e) == RR_OK && !rr_estimate_finite(&e)) {
        const uint32_t n = s->nonfinite_resets;
        rr_cvkf_reset(s);
        s->nonfinite_resets = rr_count_up(n);
        return RR_E_NONFINITE;
    }
    return st;
}
