#include "radreg/igmsr.h"

#include "meanshift.h"
#include "rr_math.h"

void rr_igmsr_config_default(rr_igmsr_config *cfg, const rr_sph *sample_noise)
{
    const rr_real scale = RR_C(RR_IGMSR_DEFAULT_BANDWIDTH_SCALE);
    if (cfg == NULL) {
        return;
    }
    cfg->window = 128u;
    cfg->max_iterations = 10u;
    cfg->tolerance = RR_C(1e-3);
    cfg->lambda = RR_C(0.9);
    cfg->kappa = RR_C(0.1);
    cfg->noise = (sample_noise != NULL) ? *sample_noise : rr_default_sample_noise();
    cfg->bandwidth.r = scale * cfg->noise.r;
    cfg->bandwidth.az = scale * cfg->noise.az;
    cfg->bandwidth.el = scale * cfg->noise.el;
    cfg->adaptive = 0;
    cfg->adaptive_scale = RR_C(1.0);
    cfg->slope_shrink = RR_C(0);
    cfg->change_threshold = RR_C(0);
}

rr_status rr_igmsr_config_check(const rr_igmsr_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (cfg->window < 1u || cfg->window > (uint32_t)RR_IGMSR_MAX_WINDOW ||
        cfg->max_iterations < 1u || cfg->max_iterations > RR_IGMSR_MAX_ITERATIONS ||
        !(cfg->tolerance > RR_C(0)) || !RR_FINITE(cfg->tolerance) ||
        !(cfg->lambda > RR_C(0)) || !(cfg->lambda <= RR_C(1)) ||
        !(cfg->kappa >= RR_C(0)) || !RR_FINITE(cfg->kappa) ||
        !rr_sph_positive(&cfg->noise) ||
        (cfg->adaptive != 0 && cfg->adaptive != 1) ||
        (cfg->adaptive == 0 && !rr_sph_positive(&cfg->bandwidth)) ||
        !(cfg->adaptive_scale > RR_C(0)) || !RR_FINITE(cfg->adaptive_scale) ||
        !(cfg->slope_shrink >= RR_C(0)) || !RR_FINITE(cfg->slope_shrink) ||
        !(cfg->change_threshold >= RR_C(0)) || !RR_FINITE(cfg->change_threshold)) {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

/* IGMSR and IGMSR-T share this implementation: an IGMSR-T state is an
 * IGMSR state with trend = 1 plus the samples' ages (tau), see igmsrt.c. */

static rr_ms_arrays arrays(rr_igmsr *s, rr_real *tau)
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
    a.tau = tau;
    a.t = s->t;
    a.cap = (uint32_t)RR_IGMSR_MAX_WINDOW;
    return a;
}

static rr_ms_params params(const rr_igmsr *s)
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
    p.trend = (int)s->trend;
    p.slope_shrink = s->trend ? s->cfg.slope_shrink : RR_C(0);
    p.change_threshold = s->trend ? s->cfg.change_threshold : RR_C(0);
    return p;
}

rr_status rr_igmsr_init_model(rr_igmsr *s, const rr_igmsr_config *cfg, uint32_t trend)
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
    s->trend = trend;
    /* log2(lambda^(kappa dt)) = kappa log2(lambda) dt */
    s->decay2 = cfg->kappa * RR_LOG(cfg->lambda) * RR_C(1.4426950408889634);
    rr_igmsr_reset(s);
    return RR_OK;
}

rr_status rr_igmsr_push_model(rr_igmsr *s, rr_real *tau, const rr_sph *sample, rr_time_us t)
{
    rr_ms_arrays a;
    rr_ms_params p;
    if (s == NULL || sample == NULL) {
        return RR_E_ARG;
    }
    if ((s->trend != 0u) != (tau != NULL)) {
        return RR_E_STATE; /* an IGMSR-T state through the IGMSR API, or the reverse */
    }
    a = arrays(s, tau);
    p = params(s);
    return rr_ms_push(&s->core, &a, &p, sample, t);
}

rr_status rr_igmsr_check_model(const rr_igmsr *s, uint32_t trend)
{
    rr_ms_view a;
    rr_ms_params p;
    if (s == NULL) {
        return RR_E_ARG;
    }
    if (s->trend != trend || rr_igmsr_config_check(&s->cfg) != RR_OK ||
        !RR_FINITE(s->decay2) || s->decay2 > RR_C(0)) {
        return RR_E_STATE;
    }
    a.r = s->r;
    a.az = s->az;
    a.el = s->el;
    a.zr = s->zr;
    a.zaz = s->zaz;
    a.zel = s->zel;
    a.t = s->t;
    a.cap = (uint32_t)RR_IGMSR_MAX_WINDOW;
    p = params(s);
    return rr_ms_core_check(&s->core, &a, &p);
}

rr_status rr_igmsr_init(rr_igmsr *s, const rr_igmsr_config *cfg)
{
    return rr_igmsr_init_model(s, cfg, 0u);
}

void rr_igmsr_reset(rr_igmsr *s)
{
    rr_ms_params p;
    if (s == NULL) {
        return;
    }
    p = params(s);
    rr_ms_core_reset(&s->core, &p);
}

rr_status rr_igmsr_push(rr_igmsr *s, const rr_sph *sample, rr_time_us t)
{
    return rr_igmsr_push_model(s, NULL, sample, t);
}

rr_status rr_igmsr_get(const rr_igmsr *s, rr_estimate *out)
{
    if (s == NULL || out == NULL) {
        return RR_E_ARG;
    }
    rr_ms_core_get(&s->core, out);
    return (s->core.count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_igmsr_shift_time(rr_igmsr *s, rr_time_us delta_us)
{
    rr_ms_arrays a;
    if (s == NULL) {
        return RR_E_ARG;
    }
    a = arrays(s, NULL);
    rr_ms_shift_time(&s->core, &a, delta_us);
    return RR_OK;
}

rr_status rr_igmsr_check(const rr_igmsr *s)
{
    return rr_igmsr_check_model(s, 0u);
}
