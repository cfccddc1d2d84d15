#include "radreg/igmsrt.h"

#include "meanshift.h"
#include "rr_math.h"

/* IGMSR-T runs on IGMSR's implementation (igmsr.c) with the trend model. */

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

rr_status rr_igmsrt_init(rr_igmsrt *s, const rr_igmsr_config *cfg)
{
    return (s == NULL) ? RR_E_ARG : rr_igmsr_init_model(&s->base, cfg, 1u);
}

void rr_igmsrt_reset(rr_igmsrt *s)
{
    if (s != NULL) {
        rr_igmsr_reset(&s->base);
    }
}

rr_status rr_igmsrt_push(rr_igmsrt *s, const rr_sph *sample, rr_time_us t)
{
    return (s == NULL) ? RR_E_ARG : rr_igmsr_push_model(&s->base, s->tau, sample, t);
}

rr_status rr_igmsrt_get(const rr_igmsrt *s, rr_estimate *out)
{
    return (s == NULL) ? RR_E_ARG : rr_igmsr_get(&s->base, out);
}

rr_status rr_igmsrt_slope(const rr_igmsrt *s, rr_sph *slope)
{
    if (s == NULL || slope == NULL) {
        return RR_E_ARG;
    }
    *slope = s->base.core.slope;
    return (s->base.core.count == 0u) ? RR_E_EMPTY : RR_OK;
}

uint32_t rr_igmsrt_changes(const rr_igmsrt *s)
{
    return (s != NULL) ? s->base.core.changes : 0u;
}

rr_status rr_igmsrt_shift_time(rr_igmsrt *s, rr_time_us delta_us)
{
    return (s == NULL) ? RR_E_ARG : rr_igmsr_shift_time(&s->base, delta_us);
}

rr_status rr_igmsrt_check(const rr_igmsrt *s)
{
    return (s == NULL) ? RR_E_ARG : rr_igmsr_check_model(&s->base, 1u);
}
