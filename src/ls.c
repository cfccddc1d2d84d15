#include "radreg/ls.h"

#include "rr_math.h"

#define LS_MAGIC 0x4c535731u  /* "LSW1" */
#define RLS_MAGIC 0x524c5331u /* "RLS1" */

/* Whether sample y is within the chi-square gate of x, with per-axis sigma
 * scaled by sqrt(var_factor). */
static int in_gate(const rr_sph *y, const rr_sph *x, const rr_sph *sigma, rr_real var_factor)
{
    const rr_real u0 = (y->r - x->r) / sigma->r;
    const rr_real u1 = (y->az - x->az) / sigma->az;
    const rr_real u2 = (y->el - x->el) / sigma->el;
    return u0 * u0 + u1 * u1 + u2 * u2 <= RR_C(RR_QUALITY_GATE_CHI2) * var_factor;
}

/* ---- sliding-window mean ---------------------------------------------- */

void rr_ls_config_default(rr_ls_config *cfg, const rr_sph *sample_noise)
{
    if (cfg == NULL) {
        return;
    }
    cfg->window = (uint32_t)RR_IGMSR_MAX_WINDOW < 128u ? (uint32_t)RR_IGMSR_MAX_WINDOW : 128u;
    cfg->noise = (sample_noise != NULL) ? *sample_noise : rr_default_sample_noise();
}

rr_status rr_ls_config_check(const rr_ls_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (cfg->window < 1u || cfg->window > (uint32_t)RR_IGMSR_MAX_WINDOW ||
        !rr_sph_positive(&cfg->noise)) {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

rr_status rr_ls_init(rr_ls *s, const rr_ls_config *cfg)
{
    rr_status st;
    if (s == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_ls_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    s->cfg = *cfg;
    s->magic = LS_MAGIC;
    rr_ls_reset(s);
    return RR_OK;
}

void rr_ls_reset(rr_ls *s)
{
    if (s == NULL) {
        return;
    }
    s->head = 0u;
    s->n = 0u;
    s->count = 0u;
    s->t_latest = 0;
    s->x.r = s->x.az = s->x.el = RR_C(0);
    s->quality = RR_C(0);
    s->nonfinite_resets = 0u;
}

rr_status rr_ls_push(rr_ls *s, const rr_sph *sample, rr_time_us t)
{
    rr_real s0 = RR_C(0), s1 = RR_C(0), s2 = RR_C(0), c0, c1, c2, inside = RR_C(0);
    uint32_t i;
    if (s == NULL || sample == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != LS_MAGIC || rr_ls_config_check(&s->cfg) != RR_OK ||
        s->n > s->cfg.window || s->head >= s->cfg.window) {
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
    s->r[s->head] = sample->r;
    s->az[s->head] = sample->az;
    s->el[s->head] = sample->el;
    s->t[s->head] = t;
    s->head = (s->head + 1u == s->cfg.window) ? 0u : s->head + 1u;
    if (s->n < s->cfg.window) {
        s->n++;
    }
    if (s->count < UINT32_MAX) {
        s->count++;
    }
    s->t_latest = t;
    /* Centred on the newest sample so float sums keep their precision. */
    c0 = sample->r;
    c1 = sample->az;
    c2 = sample->el;
    for (i = 0; i < s->n; ++i) {
        s0 += s->r[i] - c0;
        s1 += s->az[i] - c1;
        s2 += s->el[i] - c2;
    }
    s->x.r = c0 + s0 / (rr_real)s->n;
    s->x.az = c1 + s1 / (rr_real)s->n;
    s->x.el = c2 + s2 / (rr_real)s->n;
    for (i = 0; i < s->n; ++i) {
        const rr_sph y = {s->r[i], s->az[i], s->el[i]};
        inside += in_gate(&y, &s->x, &s->cfg.noise, RR_C(1)) ? RR_C(1) : RR_C(0);
    }
    s->quality = inside / (rr_real)s->n;
    {
        /* Never RR_OK with an estimate that overflowed: reset, count, report. */
        rr_estimate e;
        (void)rr_ls_get(s, &e);
        if (!rr_estimate_finite(&e)) {
            const uint32_t n = s->nonfinite_resets;
            rr_ls_reset(s);
            s->nonfinite_resets = rr_count_up(n);
            return RR_E_NONFINITE;
        }
    }
    return RR_OK;
}

rr_status rr_ls_get(const rr_ls *s, rr_estimate *out)
{
    rr_real k;
    if (s == NULL || out == NULL) {
        return RR_E_ARG;
    }
    k = (s->n > 0u) ? RR_C(1) / RR_SQRT((rr_real)s->n) : RR_C(1);
    out->value = s->x;
    out->std_error.r = s->cfg.noise.r * k;
    out->std_error.az = s->cfg.noise.az * k;
    out->std_error.el = s->cfg.noise.el * k;
    out->quality = s->quality;
    out->count = s->count;
    out->window = s->n;
    out->iterations = (s->count > 0u) ? 1u : 0u;
    out->t = s->t_latest;
    return (s->count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_ls_shift_time(rr_ls *s, rr_time_us delta_us)
{
    uint32_t i;
    if (s == NULL) {
        return RR_E_ARG;
    }
    for (i = 0; i < s->n; ++i) {
        s->t[i] = rr_time_shift(s->t[i], delta_us);
    }
    s->t_latest = rr_time_shift(s->t_latest, delta_us);
    return RR_OK;
}

rr_status rr_ls_check(const rr_ls *s)
{
    uint32_t i;
    if (s == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != LS_MAGIC || rr_ls_config_check(&s->cfg) != RR_OK ||
        s->n > s->cfg.window || s->head >= s->cfg.window || s->count < s->n ||
        (s->n < s->cfg.window && s->head != s->n) || !rr_sph_finite(&s->x) ||
        !(s->quality >= RR_C(0) && s->quality <= RR_C(1))) {
        return RR_E_STATE;
    }
    for (i = 0; i < s->n; ++i) {
        if (!RR_FINITE(s->r[i]) || !RR_FINITE(s->az[i]) || !RR_FINITE(s->el[i]) ||
            s->t[i] > s->t_latest) {
            return RR_E_STATE;
        }
    }
    return RR_OK;
}

/* ---- recursive least squares with forgetting -------------------------- */

void rr_rls_config_default(rr_rls_config *cfg, const rr_sph *sample_noise)
{
    if (cfg == NULL) {
        return;
    }
    cfg->forgetting = RR_C(0.98);
    cfg->noise = (sample_noise != NULL) ? *sample_noise : rr_default_sample_noise();
}

rr_status rr_rls_config_check(const rr_rls_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (!(cfg->forgetting > RR_C(0)) || !(cfg->forgetting <= RR_C(1)) ||
        !rr_sph_positive(&cfg->noise)) {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

rr_status rr_rls_init(rr_rls *s, const rr_rls_config *cfg)
{
    rr_status st;
    if (s == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_rls_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    s->cfg = *cfg;
    s->magic = RLS_MAGIC;
    rr_rls_reset(s);
    return RR_OK;
}

void rr_rls_reset(rr_rls *s)
{
    if (s == NULL) {
        return;
    }
    s->count = 0u;
    s->t_latest = 0;
    s->x.r = s->x.az = s->x.el = RR_C(0);
    s->p = RR_C(1);
    s->quality = RR_C(0);
    s->nonfinite_resets = 0u;
}

rr_status rr_rls_push(rr_rls *s, const rr_sph *sample, rr_time_us t)
{
    rr_real p, k, alpha;
    if (s == NULL || sample == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != RLS_MAGIC || rr_rls_config_check(&s->cfg) != RR_OK) {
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
        s->p = RR_C(1);
        s->quality = RR_C(1);
    } else {
        p = s->p / s->cfg.forgetting;
        alpha = RR_C(1) - s->cfg.forgetting;
        alpha = (alpha > RR_C(0.125)) ? alpha : RR_C(0.125);
        s->quality += alpha * ((in_gate(sample, &s->x, &s->cfg.noise, RR_C(1) + p)
                                    ? RR_C(1) : RR_C(0)) - s->quality);
        k = p / (p + RR_C(1));
        s->x.r += k * (sample->r - s->x.r);
        s->x.az += k * (sample->az - s->x.az);
        s->x.el += k * (sample->el - s->x.el);
        s->p = (RR_C(1) - k) * p;
    }
    if (s->count < UINT32_MAX) {
        s->count++;
    }
    s->t_latest = t;
    {
        /* Never RR_OK with an estimate that overflowed: reset, count, report. */
        rr_estimate e;
        (void)rr_rls_get(s, &e);
        if (!rr_estimate_finite(&e)) {
            const uint32_t n = s->nonfinite_resets;
            rr_rls_reset(s);
            s->nonfinite_resets = rr_count_up(n);
            return RR_E_NONFINITE;
        }
    }
    return RR_OK;
}

rr_status rr_rls_get(const rr_rls *s, rr_estimate *out)
{
    rr_real k;
    if (s == NULL || out == NULL) {
        return RR_E_ARG;
    }
    k = RR_SQRT(s->p);
    out->value = s->x;
    out->std_error.r = s->cfg.noise.r * k;
    out->std_error.az = s->cfg.noise.az * k;
    out->std_error.el = s->cfg.noise.el * k;
    out->quality = s->quality;
    out->count = s->count;
    out->window = s->count; /* every sample contributes, with decaying weight */
    out->iterations = (s->count > 0u) ? 1u : 0u;
    out->t = s->t_latest;
    return (s->count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_rls_shift_time(rr_rls *s, rr_time_us delta_us)
{
    if (s == NULL) {
        return RR_E_ARG;
    }
    s->t_latest = rr_time_shift(s->t_latest, delta_us);
    return RR_OK;
}

rr_status rr_rls_check(const rr_rls *s)
{
    if (s == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != RLS_MAGIC || rr_rls_config_check(&s->cfg) != RR_OK ||
        !rr_sph_finite(&s->x) || !(s->p > RR_C(0)) || !RR_FINITE(s->p) ||
        !(s->quality >= RR_C(0) && s->quality <= RR_C(1))) {
        return RR_E_STATE;
    }
    return RR_OK;
}
