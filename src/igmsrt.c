#include "radreg/igmsrt.h"

#include "meanshift.h"
#include "rr_math.h"

void rr_igmsrt_config_default(rr_igmsr_config *cfg, const rr_sph *sample_noise)
{
    if (cfg == NULL) {
        return;
    }
    rr_igmsr_config_default(cfg, sample_noise);
    cfg->window = (uint32_t)RR_IGMSR_MAX_WINDOW < 512u ? (uint32_t)RR_IGMSR_MAX_WINDOW : 512u;
    cfg->kappa = RR_C(0.04);
    cfg->slope_shrink = RR_C(1.5);
    cfg->change_threshold = RR_C(15.0);
}

static rr_ms_arrays arrays(rr_igmsrt *s)
{
    rr_ms_arrays a;
    a.r = s->r;
    a.az = s->az;
    a.el = s->el;
    a.zr = s->zr;
    a.zaz = s->zaz;
    a.zel = s->zel;
    a.lw2 = s->lw2;
    a.w = s->w;
    a.tau = s->tau;
    a.t = s->t;
    a.cap = (uint32_t)RR_IGMSR_MAX_WINDOW;
    return a;
}

static rr_ms_params params(const rr_igmsrt *s)
{
    rr_ms_params p;
    p.window = s->cfg.window;
    p.max_iterations = s->cfg.max_iterations;
    p.tolerance = s->cfg.tolerance;
    p.decay2 = s->decay2;
    p.noise = s->cfg.noise;
    p.bandwidth = s->cfg.bandwidth;
    p.adaptive = s->cfg.adaptive;
    p.adaptive_scale = s->cfg.adaptive_scale;
    p.trend = 1;
    p.slope_shrink = s->cfg.slope_shrink;
    p.change_threshold = s->cfg.change_threshold;
    return p;
}

rr_status rr_igmsrt_init(rr_igmsrt *s, const rr_igmsr_config *cfg)
{
    rr_status st;
    if (s == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_igmsr_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    s->cfg = *cfg;
    s->decay2 = cfg->kappa * RR_LOG(cfg->lambda) * RR_C(1.4426950408889634);
    rr_igmsrt_reset(s);
    return RR_OK;
}

void rr_igmsrt_reset(rr_igmsrt *s)
{
    rr_ms_params p;
    if (s == NULL) {
        return;
    }
    p = params(s);
    rr_ms_core_reset(&s->core, &p);
}

rr_status rr_igmsrt_push(rr_igmsrt *s, const rr_sph *sample, rr_time_us t)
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

rr_status rr_igmsrt_get(const rr_igmsrt *s, rr_estimate *out)
{
    if (s == NULL || out == NULL) {
        return RR_E_ARG;
    }
    rr_ms_core_get(&s->core, out);
    return (s->core.count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_igmsrt_slope(const rr_igmsrt *s, rr_sph *slope)
{
    if (s == NULL || slope == NULL) {
        return RR_E_ARG;
    }
    *slope = s->core.slope;
    return (s->core.count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_igmsrt_shift_time(rr_igmsrt *s, rr_time_us delta_us)
{
    rr_ms_arrays a;
    if (s == NULL) {
        return RR_E_ARG;
    }
    a = arrays(s);
    rr_ms_shift_time(&s->core, &a, delta_us);
    return RR_OK;
}

rr_status rr_igmsrt_check(const rr_igmsrt *s)
{
    rr_ms_view v;
    rr_ms_params p;
    if (s == NULL) {
        return RR_E_ARG;
    }
    if (rr_igmsr_config_check(&s->cfg) != RR_OK || !RR_FINITE(s->decay2) ||
        s->decay2 > RR_C(0)) {
        return RR_E_STATE;
    }
    v.r = s->r;
    v.az = s->az;
    v.el = s->el;
    v.zr = s->zr;
    v.zaz = s->zaz;
    v.zel = s->zel;
    v.t = s->t;
    v.cap = (uint32_t)RR_IGMSR_MAX_WINDOW;
    p = params(s);
    return rr_ms_core_check(&s->core, &v, &p);
}

uint32_t rr_igmsrt_changes(const rr_igmsrt *s)
{
    return (s != NULL) ? s->core.changes : 0u;
}
