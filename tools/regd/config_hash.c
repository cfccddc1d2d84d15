/* regd configuration: canonical hashes (config.h). */
#include <string.h>

#include "config_internal.h"
#include "radreg/static_assert.h"

/* ---- hashes ---------------------------------------------------------------- */

#define FNV_OFFSET 0xcbf29ce484222325ull
#define FNV_PRIME 0x100000001b3ull

static uint64_t fnv_u64(uint64_t h, uint64_t v)
{
    unsigned i;
    for (i = 0; i < 8u; ++i) {
        h ^= (uint64_t)((v >> (8u * i)) & 0xFFu);
        h *= FNV_PRIME;
    }
    return h;
}

static uint64_t fnv_real(uint64_t h, rr_real r)
{
    double d = (double)r;
    uint64_t bits;
    if (d == 0.0) {
        d = 0.0; /* -0 and +0 hash alike */
    }
    (void)memcpy(&bits, &d, sizeof bits);
    return fnv_u64(h, bits);
}

static uint64_t fnv_sph(uint64_t h, const rr_sph *s)
{
    return fnv_real(fnv_real(fnv_real(h, s->r), s->az), s->el);
}

static uint64_t fnv_igmsr(uint64_t h, const rr_igmsr_config *c)
{
    h = fnv_u64(h, c->window);
    h = fnv_u64(h, c->max_iterations);
    h = fnv_real(h, c->tolerance);
    h = fnv_real(h, c->lambda);
    h = fnv_real(h, c->kappa);
    h = fnv_sph(h, &c->noise);
    h = fnv_sph(h, &c->bandwidth);
    h = fnv_u64(h, (uint64_t)(c->adaptive != 0));
    h = fnv_real(h, c->adaptive_scale);
    h = fnv_real(h, c->slope_shrink);
    return fnv_real(h, c->change_threshold);
}

/*
 * The hash must cover every field of every estimator configuration: a field
 * the core adds and the hash misses would let a state saved under another
 * value be restored. These mirrors hold exactly the fields hashed above; a
 * change of the core's structs breaks the build here until the hash follows.
 */
typedef struct mirror_igmsr {
    uint32_t window, max_iterations;
    rr_real tolerance, lambda, kappa;
    rr_sph noise, bandwidth;
    int adaptive;
    rr_real adaptive_scale, slope_shrink, change_threshold;
} mirror_igmsr;
typedef struct mirror_msr {
    uint32_t window, max_iterations;
    rr_real tolerance;
    rr_sph noise, bandwidth;
} mirror_msr;
typedef struct mirror_ls {
    uint32_t window;
    rr_sph noise;
} mirror_ls;
typedef struct mirror_rls {
    rr_real forgetting;
    rr_sph noise;
} mirror_rls;
typedef struct mirror_kf {
    rr_sph q, noise;
} mirror_kf;
typedef struct mirror_cvkf {
    rr_sph q, noise, rate_sigma;
    rr_real gate;
    uint32_t gate_reset;
} mirror_cvkf;
typedef struct mirror_igmsra {
    rr_sph noise;
    uint32_t memory;
    rr_sph q_level, q_trend, q_fast, rate_sigma;
    rr_real bandwidth_scale;
    uint32_t test_memory;
    rr_real complexity, dispersion, reseed, gate;
    uint32_t reacquire;
    rr_real change_threshold;
    uint32_t lag, ensemble_memory;
    rr_real pool, sharpness;
    uint32_t long_window;
} mirror_igmsra;
#define HASH_COVERS(a, b) RR_STATIC_ASSERT(sizeof(a) == sizeof(b), hash_covers_##a)
HASH_COVERS(rr_igmsr_config, mirror_igmsr);
HASH_COVERS(rr_msr_config, mirror_msr);
HASH_COVERS(rr_ls_config, mirror_ls);
HASH_COVERS(rr_rls_config, mirror_rls);
HASH_COVERS(rr_kf_config, mirror_kf);
HASH_COVERS(rr_cvkf_config, mirror_cvkf);
HASH_COVERS(rr_igmsra_config, mirror_igmsra);

uint64_t regd_estimator_config_hash(const rr_estimator_config *ec)
{
    uint64_t h = FNV_OFFSET;
    h = fnv_u64(h, (uint64_t)ec->kind);
    switch (ec->kind) {
    case RR_EST_IGMSR:
    case RR_EST_IGMSRT:
        h = fnv_igmsr(h, &ec->u.igmsr);
        break;
    case RR_EST_MSR:
        h = fnv_u64(h, ec->u.msr.window);
        h = fnv_u64(h, ec->u.msr.max_iterations);
        h = fnv_real(h, ec->u.msr.tolerance);
        h = fnv_sph(h, &ec->u.msr.noise);
        h = fnv_sph(h, &ec->u.msr.bandwidth);
        break;
    case RR_EST_LS:
        h = fnv_u64(h, ec->u.ls.window);
        h = fnv_sph(h, &ec->u.ls.noise);
        break;
    case RR_EST_RLS:
        h = fnv_real(h, ec->u.rls.forgetting);
        h = fnv_sph(h, &ec->u.rls.noise);
        break;
    case RR_EST_KF:
        h = fnv_sph(h, &ec->u.kf.q);
        h = fnv_sph(h, &ec->u.kf.noise);
        break;
    case RR_EST_CVKF:
        h = fnv_sph(h, &ec->u.cvkf.q);
        h = fnv_sph(h, &ec->u.cvkf.noise);
        h = fnv_sph(h, &ec->u.cvkf.rate_sigma);
        h = fnv_real(h, ec->u.cvkf.gate);
        h = fnv_u64(h, ec->u.cvkf.gate_reset);
        break;
    case RR_EST_IGMSRA: {
        const rr_igmsra_config *a = &ec->u.igmsra;
        h = fnv_sph(h, &a->noise);
        h = fnv_u64(h, a->memory);
        h = fnv_sph(fnv_sph(fnv_sph(fnv_sph(h, &a->q_level), &a->q_trend), &a->q_fast),
                    &a->rate_sigma);
        h = fnv_real(h, a->bandwidth_scale);
        h = fnv_u64(h, a->test_memory);
        h = fnv_real(fnv_real(fnv_real(h, a->complexity), a->dispersion), a->reseed);
        h = fnv_real(h, a->gate);
        h = fnv_u64(h, a->reacquire);
        h = fnv_real(h, a->change_threshold);
        h = fnv_u64(fnv_u64(h, a->lag), a->ensemble_memory);
        h = fnv_real(fnv_real(h, a->pool), a->sharpness);
        h = fnv_u64(h, a->long_window);
        break;
    }
    default:
        h = fnv_u64(h, 0xFFFFu);
        break;
    }
    return h;
}

uint64_t regd_config_reg_hash(const regd_config *cfg, uint8_t radar, const rr_estimator_config *ec)
{
    const uint8_t m = cfg->main_radar;
    uint64_t h = FNV_OFFSET;
    const rr_vec3 *sj = &cfg->pairing.site[radar < RR_MAX_RADARS ? radar : 0];
    const rr_vec3 *sm = &cfg->pairing.site[m];
    h = fnv_u64(h, 0x7265676431ull); /* "regd1": bump when the encoding changes */
    h = fnv_u64(h, m);
    h = fnv_u64(h, radar);
    h = fnv_real(fnv_real(fnv_real(h, sj->x), sj->y), sj->z);
    h = fnv_real(fnv_real(fnv_real(h, sm->x), sm->y), sm->z);
    h = fnv_u64(h, (uint64_t)cfg->pairing.sample.method);
    /* The extended platform model changes the samples the estimator holds;
     * hashed only when on, so the states of configurations without it keep
     * their hashes. */
    if (radar < RR_MAX_RADARS && cfg->pairing.platform[radar].groups != 0u) {
        h = fnv_u64(h, 0x706C6174000000ull | cfg->pairing.platform[radar].groups);
    }
    return fnv_u64(h, regd_estimator_config_hash(ec));
}

