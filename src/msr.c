#include "radreg/msr.h"

#include "meanshift.h"
#include "rr_math.h"

void rr_msr_config_default(rr_msr_config *cfg, const rr_sph *sample_noise)
{
    rr_igmsr_config ig;
    if (cfg == NULL) {
        return;
    }
    rr_igmsr_config_default(&ig, sample_noise); /* same noise and bandwidth defaults */
    cfg->window = (uint32_t)RR_MSR_MAX_WINDOW;
    cfg->max_iterations = ig.max_iterations;
    cfg->tolerance = ig.tolerance;
    cfg->noise = ig.noise;
    cfg->bandwidth = ig.bandwidth;
}

/* MSR is IGMSR without forgetting: check it as an IGMSR configuration with
 * lambda = 1, and its own window bound. */
static rr_igmsr_config as_igmsr(const rr_msr_config *cfg)
{
    rr_igmsr_config ig;
    rr_igmsr_config_default(&ig, NULL);
    ig.window = 1u;
    ig.max_iterations = cfg->max_iterations;
    ig.tolerance = cfg->tolerance;
    ig.lambda = RR_C(1);
    ig.kappa = RR_C(0);
    ig.noise = cfg->noise;
    ig.bandwidth = cfg->bandwidth;
    ig.adaptive = 0;
    return ig;
}

rr_status rr_msr_config_check(const rr_msr_config *cfg)
{
    rr_igmsr_config ig;
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (cfg->window < 1u || cfg->window > (uint32_t)RR_MSR_MAX_WINDOW) {
        return RR_E_CONFIG;
    }
    ig = as_igmsr(cfg);
    return rr_igmsr_config_check(&ig);
}

static rr_ms_arrays arrays(rr_msr *s)
{
    rr_ms_arrays a;
    a.r = s->r;
    a.az = s->az;
    a.el = s->el;
    a.zr = s->zr;
    a.zaz = s->zaz;
    a.zel = s->zel;
    a.lw2 = NULL; /* equal weights */
    a.w = NULL;
    a.tau = NULL;
    a.t = s->t;
    a.cap = (uint32_t)RR_MSR_MAX_WINDOW;
    return a;
}

static rr_ms_params params(const rr_msr *s)
{
    rr_ms_params p;
    p.window = s->cfg.window;
    p.max_iterations = s->cfg.max_iterations;
    p.tolerance = s->cfg.tolerance;
    p.decay2 = RR_C(0);
    p.noise = s->cfg.noise;
    p.bandwidth = s->cfg.bandwidth;
    p.adaptive = 0;
    p.adaptive_scale = RR_C(1);
    p.trend = 0;
    p.slope_shrink = RR_C(0);
    p.change_threshold = RR_C(0);
    return p;
}

rr_status rr_msr_init(rr_msr *s, const rr_msr_config *cfg)
{
    rr_status st;
    if (s == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_msr_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    s->cfg = *cfg;
    rr_msr_reset(s);
    return RR_OK;
}

void rr_msr_reset(rr_msr *s)
{
    rr_ms_params p;
    if (s == NULL) {
        return;
    }
    p = params(s);
    rr_ms_core_reset(&s->core, &p);
}

rr_status rr_msr_push(rr_msr *s, const rr_sph *sample, rr_time_us t)
{
    rr_ms_arrays a;
    rr_ms_params p;
    if (s == NULL || sample == NULL) {
        return RR_E_ARG;
    }
    a = arrays(s);
    p = params(s);
    return rr_ms_push(&s->core, &a, &p, sample, t);
}

rr_status rr_msr_get(const rr_msr *s, rr_estimate *out)
{
    if (s == NULL || out == NULL) {
        return RR_E_ARG;
    }
    rr_ms_core_get(&s->core, out);
    return (s->core.count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_msr_shift_time(rr_msr *s, rr_time_us delta_us)
{
    rr_ms_arrays a;
    if (s == NULL) {
        return RR_E_ARG;
    }
    a = arrays(s);
    rr_ms_shift_time(&s->core, &a, delta_us);
    return RR_OK;
}

rr_status rr_msr_check(const rr_msr *s)
{
    rr_ms_view v;
    rr_ms_params p;
    if (s == NULL) {
        return RR_E_ARG;
    }
    if (rr_msr_config_check(&s->cfg) != RR_OK) {
        return RR_E_STATE;
    }
    v.r = s->r;
    v.az = s->az;
    v.el = s->el;
    v.zr = s->zr;
    v.zaz = s->zaz;
    v.zel = s->zel;
    v.t = s->t;
    v.cap = (uint32_t)RR_MSR_MAX_WINDOW;
    p = params(s);
    return rr_ms_core_check(&s->core, &v, &p);
}
