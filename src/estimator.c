#include "radreg/estimator.h"

#include <string.h>

#include "rr_math.h"

rr_status rr_estimator_config_default(rr_estimator_config *cfg, rr_estimator_kind kind,
                                      const rr_sph *sample_noise)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    switch (kind) {
    case RR_EST_IGMSR:
        rr_igmsr_config_default(&cfg->u.igmsr, sample_noise);
        break;
    case RR_EST_IGMSRT:
        rr_igmsrt_config_default(&cfg->u.igmsr, sample_noise);
        break;
    case RR_EST_MSR:
        rr_msr_config_default(&cfg->u.msr, sample_noise);
        break;
    case RR_EST_LS:
        rr_ls_config_default(&cfg->u.ls, sample_noise);
        break;
    case RR_EST_RLS:
        rr_rls_config_default(&cfg->u.rls, sample_noise);
        break;
    case RR_EST_KF:
        rr_kf_config_default(&cfg->u.kf, sample_noise);
        break;
    case RR_EST_CVKF:
        rr_cvkf_config_default(&cfg->u.cvkf, sample_noise);
        break;
    case RR_EST_IGMSRA:
        rr_igmsra_config_default(&cfg->u.igmsra, sample_noise);
        break;
    default:
        return RR_E_CONFIG;
    }
    cfg->kind = kind;
    return RR_OK;
}

/* Key "<prefix>_r", "_az" or "_el": the matching component of v, or NULL. */
static rr_real *axis_of(rr_sph *v, const char *key, const char *prefix)
{
    const size_t n = strlen(prefix);
    if (strncmp(key, prefix, n) != 0 || key[n] != '_') {
        return NULL;
    }
    key += n + 1;
    if (strcmp(key, "r") == 0) {
        return &v->r;
    }
    if (strcmp(key, "az") == 0) {
        return &v->az;
    }
    if (strcmp(key, "el") == 0) {
        return &v->el;
    }
    return NULL;
}

static rr_status set_u32(uint32_t *dst, double value)
{
    if (!(value >= 0.0) || !(value < 4294967296.0) || value != (double)(uint32_t)value) {
        return RR_E_CONFIG;
    }
    *dst = (uint32_t)value;
    return RR_OK;
}

/* Keys shared by the mean-shift family: window, iterations, tolerance,
 * bandwidth_*, bandwidth_scale. */
static rr_status set_meanshift(uint32_t *window, uint32_t *iterations, rr_real *tolerance,
                               rr_sph *bandwidth, const rr_sph *noise, const char *key,
                               double value)
{
    rr_real *axis;
    if (strcmp(key, "window") == 0) {
        return set_u32(window, value);
    }
    if (strcmp(key, "iterations") == 0) {
        return set_u32(iterations, value);
    }
    if (strcmp(key, "tolerance") == 0) {
        *tolerance = (rr_real)value;
        return RR_OK;
    }
    if (strcmp(key, "bandwidth_scale") == 0) {
        bandwidth->r = (rr_real)value * noise->r;
        bandwidth->az = (rr_real)value * noise->az;
        bandwidth->el = (rr_real)value * noise->el;
        return RR_OK;
    }
    axis = axis_of(bandwidth, key, "bandwidth");
    if (axis != NULL) {
        *axis = (rr_real)value;
        return RR_OK;
    }
    return RR_E_CONFIG;
}

rr_status rr_estimator_config_set(rr_estimator_config *cfg, const char *key, double value)
{
    rr_real *axis;
    rr_sph *noise;
    if (cfg == NULL || key == NULL) {
        return RR_E_ARG;
    }
    if (value != value) { /* NaN */
        return RR_E_CONFIG;
    }
    switch (cfg->kind) {
    case RR_EST_IGMSR:
    case RR_EST_IGMSRT:
        noise = &cfg->u.igmsr.noise;
        break;
    case RR_EST_MSR:
        noise = &cfg->u.msr.noise;
        break;
    case RR_EST_LS:
        noise = &cfg->u.ls.noise;
        break;
    case RR_EST_RLS:
        noise = &cfg->u.rls.noise;
        break;
    case RR_EST_KF:
        noise = &cfg->u.kf.noise;
        break;
    case RR_EST_CVKF:
        noise = &cfg->u.cvkf.noise;
        break;
    case RR_EST_IGMSRA:
        noise = &cfg->u.igmsra.noise;
        break;
    default:
        return RR_E_CONFIG;
    }
    axis = axis_of(noise, key, "noise");
    if (axis != NULL) {
        *axis = (rr_real)value;
        return RR_OK;
    }
    switch (cfg->kind) {
    case RR_EST_IGMSR:
    case RR_EST_IGMSRT: {
        rr_igmsr_config *c = &cfg->u.igmsr;
        if (strcmp(key, "lambda") == 0) {
            c->lambda = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "kappa") == 0) {
            c->kappa = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "adaptive") == 0) {
            if (value != 0.0 && value != 1.0) {
                return RR_E_CONFIG;
            }
            c->adaptive = (value != 0.0);
            return RR_OK;
        }
        if (strcmp(key, "adaptive_scale") == 0) {
            c->adaptive_scale = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "slope_shrink") == 0 && cfg->kind == RR_EST_IGMSRT) {
            c->slope_shrink = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "change_threshold") == 0 && cfg->kind == RR_EST_IGMSRT) {
            c->change_threshold = (rr_real)value;
            return RR_OK;
        }
        return set_meanshift(&c->window, &c->max_iterations, &c->tolerance, &c->bandwidth,
                             &c->noise, key, value);
    }
    case RR_EST_MSR: {
        rr_msr_config *c = &cfg->u.msr;
        return set_meanshift(&c->window, &c->max_iterations, &c->tolerance, &c->bandwidth,
                             &c->noise, key, value);
    }
    case RR_EST_LS:
        if (strcmp(key, "window") == 0) {
            return set_u32(&cfg->u.ls.window, value);
        }
        return RR_E_CONFIG;
    case RR_EST_RLS:
        if (strcmp(key, "forgetting") == 0) {
            cfg->u.rls.forgetting = (rr_real)value;
            return RR_OK;
        }
        return RR_E_CONFIG;
    case RR_EST_KF:
        axis = axis_of(&cfg->u.kf.q, key, "q");
        if (axis != NULL) {
            *axis = (rr_real)value;
            return RR_OK;
        }
        return RR_E_CONFIG;
    case RR_EST_CVKF: {
        rr_cvkf_config *c = &cfg->u.cvkf;
        axis = axis_of(&c->q, key, "q");
        if (axis == NULL) {
            axis = axis_of(&c->rate_sigma, key, "rate_sigma");
        }
        if (axis != NULL) {
            *axis = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "gate") == 0) {
            c->gate = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "gate_reset") == 0) {
            return set_u32(&c->gate_reset, value);
        }
        return RR_E_CONFIG;
    }
    case RR_EST_IGMSRA: {
        rr_igmsra_config *c = &cfg->u.igmsra;
        axis = axis_of(&c->q_level, key, "q_level");
        if (axis == NULL) {
            axis = axis_of(&c->q_trend, key, "q_trend");
        }
        if (axis == NULL) {
            axis = axis_of(&c->q_fast, key, "q_fast");
        }
        if (axis == NULL) {
            axis = axis_of(&c->rate_sigma, key, "rate_sigma");
        }
        if (axis != NULL) {
            *axis = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "memory") == 0) {
            return set_u32(&c->memory, value);
        }
        if (strcmp(key, "test_memory") == 0) {
            return set_u32(&c->test_memory, value);
        }
        if (strcmp(key, "reacquire") == 0) {
            return set_u32(&c->reacquire, value);
        }
        if (strcmp(key, "bandwidth_scale") == 0) {
            c->bandwidth_scale = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "dispersion") == 0) {
            c->dispersion = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "complexity") == 0) {
            c->complexity = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "change_threshold") == 0) {
            c->change_threshold = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "reseed") == 0) {
            c->reseed = (rr_real)value;
            return RR_OK;
        }
        if (strcmp(key, "gate") == 0) {
            c->gate = (rr_real)value;
            return RR_OK;
        }
        return RR_E_CONFIG;
    }
    default:
        return RR_E_CONFIG;
    }
}

rr_status rr_estimator_config_check(const rr_estimator_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    switch (cfg->kind) {
    case RR_EST_IGMSR:
    case RR_EST_IGMSRT:
        return rr_igmsr_config_check(&cfg->u.igmsr);
    case RR_EST_MSR:
        return rr_msr_config_check(&cfg->u.msr);
    case RR_EST_LS:
        return rr_ls_config_check(&cfg->u.ls);
    case RR_EST_RLS:
        return rr_rls_config_check(&cfg->u.rls);
    case RR_EST_KF:
        return rr_kf_config_check(&cfg->u.kf);
    case RR_EST_CVKF:
        return rr_cvkf_config_check(&cfg->u.cvkf);
    case RR_EST_IGMSRA:
        return rr_igmsra_config_check(&cfg->u.igmsra);
    default:
        return RR_E_CONFIG;
    }
}

rr_status rr_estimator_init(rr_estimator *e, const rr_estimator_config *cfg)
{
    rr_status st;
    if (e == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_estimator_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    switch (cfg->kind) {
    case RR_EST_IGMSR:
        st = rr_igmsr_init(&e->u.igmsr, &cfg->u.igmsr);
        break;
    case RR_EST_IGMSRT:
        st = rr_igmsrt_init(&e->u.igmsrt, &cfg->u.igmsr);
        break;
    case RR_EST_MSR:
        st = rr_msr_init(&e->u.msr, &cfg->u.msr);
        break;
    case RR_EST_LS:
        st = rr_ls_init(&e->u.ls, &cfg->u.ls);
        break;
    case RR_EST_RLS:
        st = rr_rls_init(&e->u.rls, &cfg->u.rls);
        break;
    case RR_EST_KF:
        st = rr_kf_init(&e->u.kf, &cfg->u.kf);
        break;
    case RR_EST_CVKF:
        st = rr_cvkf_init(&e->u.cvkf, &cfg->u.cvkf);
        break;
    case RR_EST_IGMSRA:
        st = rr_igmsra_init(&e->u.igmsra, &cfg->u.igmsra);
        break;
    default:
        return RR_E_CONFIG;
    }
    if (st == RR_OK) {
        e->kind = cfg->kind;
    }
    return st;
}

rr_status rr_estimator_push(rr_estimator *e, const rr_sph *sample, rr_time_us t)
{
    if (e == NULL) {
        return RR_E_ARG;
    }
    switch (e->kind) {
    case RR_EST_IGMSR:
        return rr_igmsr_push(&e->u.igmsr, sample, t);
    case RR_EST_IGMSRT:
        return rr_igmsrt_push(&e->u.igmsrt, sample, t);
    case RR_EST_MSR:
        return rr_msr_push(&e->u.msr, sample, t);
    case RR_EST_LS:
        return rr_ls_push(&e->u.ls, sample, t);
    case RR_EST_RLS:
        return rr_rls_push(&e->u.rls, sample, t);
    case RR_EST_KF:
        return rr_kf_push(&e->u.kf, sample, t);
    case RR_EST_CVKF:
        return rr_cvkf_push(&e->u.cvkf, sample, t);
    case RR_EST_IGMSRA:
        return rr_igmsra_push(&e->u.igmsra, sample, t);
    default:
        return RR_E_STATE;
    }
}

rr_status rr_estimator_get(const rr_estimator *e, rr_estimate *out)
{
    if (e == NULL) {
        return RR_E_ARG;
    }
    switch (e->kind) {
    case RR_EST_IGMSR:
        return rr_igmsr_get(&e->u.igmsr, out);
    case RR_EST_IGMSRT:
        return rr_igmsrt_get(&e->u.igmsrt, out);
    case RR_EST_MSR:
        return rr_msr_get(&e->u.msr, out);
    case RR_EST_LS:
        return rr_ls_get(&e->u.ls, out);
    case RR_EST_RLS:
        return rr_rls_get(&e->u.rls, out);
    case RR_EST_KF:
        return rr_kf_get(&e->u.kf, out);
    case RR_EST_CVKF:
        return rr_cvkf_get(&e->u.cvkf, out);
    case RR_EST_IGMSRA:
        return rr_igmsra_get(&e->u.igmsra, out);
    default:
        return RR_E_STATE;
    }
}

void rr_estimator_reset(rr_estimator *e)
{
    if (e == NULL) {
        return;
    }
    switch (e->kind) {
    case RR_EST_IGMSR:
        rr_igmsr_reset(&e->u.igmsr);
        break;
    case RR_EST_IGMSRT:
        rr_igmsrt_reset(&e->u.igmsrt);
        break;
    case RR_EST_MSR:
        rr_msr_reset(&e->u.msr);
        break;
    case RR_EST_LS:
        rr_ls_reset(&e->u.ls);
        break;
    case RR_EST_RLS:
        rr_rls_reset(&e->u.rls);
        break;
    case RR_EST_KF:
        rr_kf_reset(&e->u.kf);
        break;
    case RR_EST_CVKF:
        rr_cvkf_reset(&e->u.cvkf);
        break;
    case RR_EST_IGMSRA:
        rr_igmsra_reset(&e->u.igmsra);
        break;
    default:
        break;
    }
}

rr_status rr_estimator_shift_time(rr_estimator *e, rr_time_us delta_us)
{
    if (e == NULL) {
        return RR_E_ARG;
    }
    switch (e->kind) {
    case RR_EST_IGMSR:
        return rr_igmsr_shift_time(&e->u.igmsr, delta_us);
    case RR_EST_IGMSRT:
        return rr_igmsrt_shift_time(&e->u.igmsrt, delta_us);
    case RR_EST_MSR:
        return rr_msr_shift_time(&e->u.msr, delta_us);
    case RR_EST_LS:
        return rr_ls_shift_time(&e->u.ls, delta_us);
    case RR_EST_RLS:
        return rr_rls_shift_time(&e->u.rls, delta_us);
    case RR_EST_KF:
        return rr_kf_shift_time(&e->u.kf, delta_us);
    case RR_EST_CVKF:
        return rr_cvkf_shift_time(&e->u.cvkf, delta_us);
    case RR_EST_IGMSRA:
        return rr_igmsra_shift_time(&e->u.igmsra, delta_us);
    default:
        return RR_E_STATE;
    }
}

rr_status rr_estimator_config_of(const rr_estimator *e, rr_estimator_config *out)
{
    if (e == NULL || out == NULL) {
        return RR_E_ARG;
    }
    memset(out, 0, sizeof *out);
    switch (e->kind) {
    case RR_EST_IGMSR:
        out->u.igmsr = e->u.igmsr.cfg;
        break;
    case RR_EST_IGMSRT:
        out->u.igmsr = e->u.igmsrt.base.cfg;
        break;
    case RR_EST_MSR:
        out->u.msr = e->u.msr.cfg;
        break;
    case RR_EST_LS:
        out->u.ls = e->u.ls.cfg;
        break;
    case RR_EST_RLS:
        out->u.rls = e->u.rls.cfg;
        break;
    case RR_EST_KF:
        out->u.kf = e->u.kf.cfg;
        break;
    case RR_EST_CVKF:
        out->u.cvkf = e->u.cvkf.cfg;
        break;
    case RR_EST_IGMSRA:
        out->u.igmsra = e->u.igmsra.cfg;
        break;
    default:
        return RR_E_STATE;
    }
    out->kind = e->kind;
    return RR_OK;
}

rr_status rr_estimator_check(const rr_estimator *e)
{
    if (e == NULL) {
        return RR_E_ARG;
    }
    switch (e->kind) {
    case RR_EST_IGMSR:
        return rr_igmsr_check(&e->u.igmsr);
    case RR_EST_IGMSRT:
        return rr_igmsrt_check(&e->u.igmsrt);
    case RR_EST_MSR:
        return rr_msr_check(&e->u.msr);
    case RR_EST_LS:
        return rr_ls_check(&e->u.ls);
    case RR_EST_RLS:
        return rr_rls_check(&e->u.rls);
    case RR_EST_KF:
        return rr_kf_check(&e->u.kf);
    case RR_EST_CVKF:
        return rr_cvkf_check(&e->u.cvkf);
    case RR_EST_IGMSRA:
        return rr_igmsra_check(&e->u.igmsra);
    default:
        return RR_E_STATE;
    }
}

static const char *const kind_names[RR_EST_KIND_COUNT] = {
    "igmsr", "msr", "ls", "rls", "kf", "igmsr-t", "cvkf", "igmsr-a",
};

const char *rr_estimator_mode_name(const rr_estimator *e)
{
    uint32_t mode;
    if (e == NULL || e->kind != RR_EST_IGMSRA ||
        rr_igmsra_mode(&e->u.igmsra, &mode, NULL) != RR_OK) {
        return NULL;
    }
    return rr_igmsra_mode_name(mode);
}

const char *rr_estimator_name(rr_estimator_kind kind)
{
    const int k = (int)kind;
    return (k >= 0 && k < RR_EST_KIND_COUNT) ? kind_names[k] : "?";
}

rr_status rr_estimator_kind_from_name(const char *name, rr_estimator_kind *kind)
{
    int k;
    if (name == NULL || kind == NULL) {
        return RR_E_ARG;
    }
    for (k = 0; k < RR_EST_KIND_COUNT; ++k) {
        if (strcmp(name, kind_names[k]) == 0) {
            *kind = (rr_estimator_kind)k;
            return RR_OK;
        }
    }
    return RR_E_CONFIG;
}

size_t rr_estimator_sizeof(void)
{
    return sizeof(rr_estimator);
}

size_t rr_estimator_config_sizeof(void)
{
    return sizeof(rr_estimator_config);
}
