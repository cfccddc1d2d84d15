#include "radreg/estimator.h"

#include <string.h>

#include "radreg/params.h"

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

/* The sample noise of cfg's kind, or NULL for an unknown kind. */
static rr_sph *noise_of(rr_estimator_config *cfg)
{
    switch (cfg->kind) {
    case RR_EST_IGMSR:
    case RR_EST_IGMSRT:
        return &cfg->u.igmsr.noise;
    case RR_EST_MSR:
        return &cfg->u.msr.noise;
    case RR_EST_LS:
        return &cfg->u.ls.noise;
    case RR_EST_RLS:
        return &cfg->u.rls.noise;
    case RR_EST_KF:
        return &cfg->u.kf.noise;
    case RR_EST_CVKF:
        return &cfg->u.cvkf.noise;
    case RR_EST_IGMSRA:
        return &cfg->u.igmsra.noise;
    default:
        return NULL;
    }
}

/* The three axes of one of cvkf's / igmsr-a's per-axis fields named
 * PREFIX_r, PREFIX_az, PREFIX_el. */
typedef struct axis_field {
    const char *prefix;
    rr_sph *v;
} axis_field;

/* A real or whole-number field by name. */
typedef struct named_field {
    const char *key;
    rr_real *real; /* or */
    uint32_t *u32;
} named_field;

static rr_status set_fields(const axis_field *ax, size_t n_ax, const named_field *nf, size_t n_nf,
                            const char *key, double value)
{
    size_t i;
    for (i = 0; i < n_ax; ++i) {
        rr_real *a = axis_of(ax[i].v, key, ax[i].prefix);
        if (a != NULL) {
            *a = (rr_real)value;
            return RR_OK;
        }
    }
    for (i = 0; i < n_nf; ++i) {
        if (strcmp(key, nf[i].key) == 0) {
            if (nf[i].u32 != NULL) {
                return set_u32(nf[i].u32, value);
            }
            *nf[i].real = (rr_real)value;
            return RR_OK;
        }
    }
    return RR_E_CONFIG;
}

static int get_fields(const axis_field *ax, size_t n_ax, const named_field *nf, size_t n_nf,
                      const char *key, rr_real *v)
{
    size_t i;
    for (i = 0; i < n_ax; ++i) {
        const rr_real *a = axis_of(ax[i].v, key, ax[i].prefix);
        if (a != NULL) {
            *v = *a;
            return 1;
        }
    }
    for (i = 0; i < n_nf; ++i) {
        if (strcmp(key, nf[i].key) == 0) {
            *v = nf[i].u32 != NULL ? (rr_real)*nf[i].u32 : *nf[i].real;
            return 1;
        }
    }
    return 0;
}

#define CVKF_FIELDS(c)                                                                          \
    const axis_field ax[] = {{"noise", &(c)->noise}, {"q", &(c)->q},                            \
                             {"rate_sigma", &(c)->rate_sigma}};                                 \
    const named_field nf[] = {{"gate", &(c)->gate, NULL}, {"gate_reset", NULL, &(c)->gate_reset}}
#define IGMSRA_FIELDS(c)                                                                        \
    const axis_field ax[] = {{"noise", &(c)->noise},           {"q_level", &(c)->q_level},      \
                             {"q_trend", &(c)->q_trend},       {"q_fast", &(c)->q_fast},        \
                             {"rate_sigma", &(c)->rate_sigma}};                                 \
    const named_field nf[] = {{"memory", NULL, &(c)->memory},                                   \
                              {"test_memory", NULL, &(c)->test_memory},                         \
                              {"reacquire", NULL, &(c)->reacquire},                             \
                              {"bandwidth_scale", &(c)->bandwidth_scale, NULL},                 \
                              {"dispersion", &(c)->dispersion, NULL},                           \
                              {"complexity", &(c)->complexity, NULL},                           \
                              {"change_threshold", &(c)->change_threshold, NULL},               \
                              {"reseed", &(c)->reseed, NULL},                                   \
                              {"gate", &(c)->gate, NULL},                                       \
                              {"lag", NULL, &(c)->lag},                                         \
                              {"ensemble_memory", NULL, &(c)->ensemble_memory},                 \
                              {"pool", &(c)->pool, NULL},                                       \
                              {"sharpness", &(c)->sharpness, NULL},                             \
                              {"long_window", NULL, &(c)->long_window}}

static rr_status set_cvkf(rr_cvkf_config *c, const char *key, double value)
{
    CVKF_FIELDS(c);
    return set_fields(ax, sizeof ax / sizeof ax[0], nf, sizeof nf / sizeof nf[0], key, value);
}

static rr_status set_igmsra(rr_igmsra_config *c, const char *key, double value)
{
    IGMSRA_FIELDS(c);
    return set_fields(ax, sizeof ax / sizeof ax[0], nf, sizeof nf / sizeof nf[0], key, value);
}

/* config_get for the kinds whose fields are listed above (the casts drop a
 * const that the tables do not use for reading). */
static int get_listed(const rr_estimator_config *cfg, const char *key, rr_real *v)
{
    rr_estimator_config tmp = *cfg;
    if (cfg->kind == RR_EST_CVKF) {
        rr_cvkf_config *c = &tmp.u.cvkf;
        CVKF_FIELDS(c);
        return get_fields(ax, sizeof ax / sizeof ax[0], nf, sizeof nf / sizeof nf[0], key, v);
    }
    if (cfg->kind == RR_EST_IGMSRA) {
        rr_igmsra_config *c = &tmp.u.igmsra;
        IGMSRA_FIELDS(c);
        return get_fields(ax, sizeof ax / sizeof ax[0], nf, sizeof nf / sizeof nf[0], key, v);
    }
    return 0;
}

static rr_status set_kind_param(rr_estimator_config *cfg, const char *key, double value);

rr_status rr_estimator_config_set(rr_estimator_config *cfg, const char *key, double value)
{
    const rr_param *param;
    rr_real *axis;
    rr_sph *noise;
    if (cfg == NULL || key == NULL) {
        return RR_E_ARG;
    }
    if (value != value) { /* NaN */
        return RR_E_CONFIG;
    }
    if ((unsigned)cfg->kind >= RR_EST_KIND_COUNT) {
        return RR_E_CONFIG;
    }
    /* The keys are the parameter table's (radreg/params.h); whole numbers
     * must be whole; a shorthand without a field of its own is range checked
     * here, every other value by rr_estimator_config_check. */
    param = rr_param_find(key, RR_PARAM_KIND(cfg->kind));
    if (param == NULL || (param->type != RR_PARAM_REAL &&
                          !(value >= 0.0 && value < 4294967296.0 && value == (double)(uint32_t)value))) {
        return RR_E_CONFIG;
    }
    if ((param->bounds & RR_PARAM_SET_ONLY) != 0u && !rr_param_in_domain(param, value)) {
        return RR_E_CONFIG;
    }
    noise = noise_of(cfg);
    if (noise == NULL) {
        return RR_E_CONFIG;
    }
    axis = axis_of(noise, key, "noise");
    if (axis != NULL) {
        *axis = (rr_real)value;
        return RR_OK;
    }
    return set_kind_param(cfg, key, value);
}

/* The keys of one kind beyond noise_*. */
static rr_status set_kind_param(rr_estimator_config *cfg, const char *key, double value)
{
    rr_real *axis;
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
    case RR_EST_CVKF:
        return set_cvkf(&cfg->u.cvkf, key, value);
    case RR_EST_IGMSRA:
        return set_igmsra(&cfg->u.igmsra, key, value);
    default:
        return RR_E_CONFIG;
    }
}

/* The field of parameter `key` of cfg's kind, as a double; 0 if none. */
static int config_get(const rr_estimator_config *cfg, const char *key, rr_real *v)
{
    const rr_sph *noise = NULL, *bw = NULL;
    const rr_igmsr_config *ig = NULL;
    const size_t n = strlen(key);
    switch (cfg->kind) {
    case RR_EST_CVKF:
    case RR_EST_IGMSRA:
        return get_listed(cfg, key, v);
    case RR_EST_IGMSR:
    case RR_EST_IGMSRT:
        ig = &cfg->u.igmsr;
        noise = &ig->noise;
        bw = &ig->bandwidth;
        break;
    case RR_EST_MSR:
        noise = &cfg->u.msr.noise;
        bw = &cfg->u.msr.bandwidth;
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
    default:
        return 0;
    }
    if (n > 2u && (strncmp(key, "noise_", 6) == 0 || strncmp(key, "bandwidth_", 10) == 0 ||
                   strncmp(key, "q_", 2) == 0)) {
        const rr_sph *v3 = key[0] == 'n' ? noise : key[0] == 'b' ? bw
                         : (cfg->kind == RR_EST_KF ? &cfg->u.kf.q : NULL);
        const char *axis = key + (key[0] == 'n' ? 6 : key[0] == 'b' ? 10 : 2);
        if (v3 == NULL || (ig != NULL && ig->adaptive && key[0] == 'b')) {
            return 0; /* an adaptive bandwidth is computed, not configured */
        }
        *v = (rr_real)(strcmp(axis, "r") == 0 ? v3->r : strcmp(axis, "az") == 0 ? v3->az : v3->el);
        return 1;
    }
    if (strcmp(key, "window") == 0) {
        *v = (rr_real)(ig ? ig->window : cfg->kind == RR_EST_MSR ? cfg->u.msr.window
                                                                : cfg->u.ls.window);
        return 1;
    }
    if (cfg->kind == RR_EST_MSR) {
        const rr_msr_config *m = &cfg->u.msr;
        *v = strcmp(key, "iterations") == 0 ? (rr_real)m->max_iterations : (rr_real)m->tolerance;
        return strcmp(key, "iterations") == 0 || strcmp(key, "tolerance") == 0;
    }
    if (cfg->kind == RR_EST_RLS && strcmp(key, "forgetting") == 0) {
        *v = (rr_real)cfg->u.rls.forgetting;
        return 1;
    }
    if (ig == NULL) {
        return 0;
    }
    *v = strcmp(key, "iterations") == 0         ? (rr_real)ig->max_iterations
       : strcmp(key, "tolerance") == 0          ? (rr_real)ig->tolerance
       : strcmp(key, "lambda") == 0             ? (rr_real)ig->lambda
       : strcmp(key, "kappa") == 0              ? (rr_real)ig->kappa
       : strcmp(key, "adaptive") == 0           ? (rr_real)ig->adaptive
       : strcmp(key, "adaptive_scale") == 0     ? (rr_real)ig->adaptive_scale
       : strcmp(key, "slope_shrink") == 0       ? (rr_real)ig->slope_shrink
       : strcmp(key, "change_threshold") == 0   ? (rr_real)ig->change_threshold
                                                : RR_C(0);
    return 1;
}

/* Every parameter of cfg's kind within its domain (radreg/params.h). */
static rr_status check_domains(const rr_estimator_config *cfg)
{
    size_t i;
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        rr_real v = RR_C(0);
        if ((p->scope & RR_PARAM_KIND(cfg->kind)) == 0u || (p->bounds & RR_PARAM_SET_ONLY) != 0u) {
            continue;
        }
        if (config_get(cfg, p->name, &v) && !rr_param_in_domain_real(p, v)) {
            return RR_E_CONFIG;
        }
    }
    return RR_OK;
}

rr_status rr_estimator_config_check(const rr_estimator_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if ((unsigned)cfg->kind < RR_EST_KIND_COUNT && check_domains(cfg) != RR_OK) {
        return RR_E_CONFIG;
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
