/* A synthetic multi-radar scene for the pairing engine's tests: targets in
 * straight lines, rotating radars on one ship with their own scan periods
 * and phases, each plot stamped when the beam meets its target, a bias per
 * non-main radar. Plots come out in time order, as on the bus. */
#ifndef RADREG_TEST_SCENE_H
#define RADREG_TEST_SCENE_H

#include <stdlib.h>

#include "radreg/geometry.h"
#include "radreg/pairing.h"
#include "testutil.h"

#define SCENE_MAX_RADARS 8
#define SCENE_MAX_TARGETS 1000

typedef struct scene_target {
    double p0[3], v[3];
} scene_target;

typedef struct scene_cfg {
    unsigned n_radars;           /* radars 0 .. n_radars-1 */
    unsigned main;               /* main radar id */
    double period[SCENE_MAX_RADARS];
    unsigned n_targets;
    double duration;             /* seconds */
    double noise_r, noise_a;     /* 1-sigma plot noise (m, rad); 0: noise free */
    uint64_t seed;
    rr_time_us t0;               /* clock value at scene time 0 */
} scene_cfg;

typedef struct scene {
    scene_cfg cfg;
    scene_target tg[SCENE_MAX_TARGETS];
    rr_sph bias[SCENE_MAX_RADARS];
    rr_plot *plots;
    size_t n, cap;
} scene;

static inline rr_vec3 scene_site(unsigned radar)
{
    /* spread over a ship: tens of metres apart */
    return vec3(10.0 + 17.0 * radar, 10.0 - 9.0 * radar, 4.0 + radar);
}

static inline rr_sph scene_noise(const scene *sc)
{
    return sph(sc->cfg.noise_r > 0 ? sc->cfg.noise_r : 100.0,
               sc->cfg.noise_a > 0 ? sc->cfg.noise_a : 0.3 * DEG,
               sc->cfg.noise_a > 0 ? sc->cfg.noise_a : 0.3 * DEG);
}

static inline uint16_t scene_track_number(unsigned radar, unsigned target)
{
    return (uint16_t)((target * 37u + radar * 4099u + 11u) % 65536u);
}

static inline rr_vec3 scene_pos(const scene_target *tg, double t)
{
    return vec3(tg->p0[0] + tg->v[0] * t, tg->p0[1] + tg->v[1] * t, tg->p0[2] + tg->v[2] * t);
}

static int scene_cmp_plot(const void *a, const void *b)
{
    const rr_plot *x = a, *y = b;
    if (x->t != y->t) {
        return (x->t > y->t) - (x->t < y->t);
    }
    return (x->radar > y->radar) - (x->radar < y->radar);
}

/* Fill sc (plots malloc'ed: free with scene_free). */
static inline void scene_make(scene *sc, const scene_cfg *cfg)
{
    test_rng g;
    unsigned r, k, i;
    memset(sc, 0, sizeof *sc);
    sc->cfg = *cfg;
    g.s = cfg->seed;
    ck_assert(cfg->n_targets <= SCENE_MAX_TARGETS && cfg->n_radars <= SCENE_MAX_RADARS);
    for (i = 0; i < cfg->n_targets; ++i) {
        const double rho = 10000.0 + 50000.0 * rng_uniform(&g);
        const double phi = 2 * 3.14159265358979323846 * rng_uniform(&g);
        const double speed = 50.0 + 250.0 * rng_uniform(&g);
        const double head = 2 * 3.14159265358979323846 * rng_uniform(&g);
        sc->tg[i].p0[0] = rho * sin(phi);
        sc->tg[i].p0[1] = rho * cos(phi);
        sc->tg[i].p0[2] = 1000.0 + 9000.0 * rng_uniform(&g);
        sc->tg[i].v[0] = speed * sin(head);
        sc->tg[i].v[1] = speed * cos(head);
        sc->tg[i].v[2] = 0.0;
    }
    for (r = 0; r < cfg->n_radars; ++r) {
        sc->bias[r] = (r == cfg->main) ? sph(0, 0, 0)
                                       : sph(150.0 + 40.0 * r, (0.3 + 0.1 * r) * DEG,
                                             (-0.2 + 0.05 * r) * DEG);
    }
    sc->cap = 0;
    for (r = 0; r < cfg->n_radars; ++r) {
        sc->cap += (size_t)(cfg->duration / cfg->period[r] + 2.0) * cfg->n_targets;
    }
    sc->plots = malloc(sc->cap * sizeof *sc->plots);
    ck_assert_ptr_nonnull(sc->plots);
    for (r = 0; r < cfg->n_radars; ++r) {
        const rr_vec3 site = scene_site(r);
        const double phase = 0.37 * r + 0.11;
        for (k = 0; phase + k * cfg->period[r] < cfg->duration; ++k) {
            const double start = phase + k * cfg->period[r];
            for (i = 0; i < cfg->n_targets; ++i) {
                double t = start;
                rr_sph m;
                rr_vec3 p;
                int it;
                for (it = 0; it < 3; ++it) { /* the beam meets the target */
                    p = scene_pos(&sc->tg[i], t);
                    ck_assert_int_eq(rr_enu_to_sph(&site, &p, &m), RR_OK);
                    t = start + cfg->period[r] * (double)m.az / (2 * 3.14159265358979323846);
                }
                t = floor(t * 1e6 + 0.5) / 1e6;
                if (t >= cfg->duration) {
                    continue;
                }
                p = scene_pos(&sc->tg[i], t);
                ck_assert_int_eq(rr_enu_to_sph(&site, &p, &m), RR_OK);
                m.r += sc->bias[r].r + (rr_real)(cfg->noise_r * rng_normal(&g));
                m.az = rr_wrap_2pi(m.az + sc->bias[r].az +
                                   (rr_real)(cfg->noise_a * rng_normal(&g)));
                m.el += sc->bias[r].el + (rr_real)(cfg->noise_a * rng_normal(&g));
                ck_assert(sc->n < sc->cap);
                sc->plots[sc->n].t = cfg->t0 + (rr_time_us)floor(t * 1e6 + 0.5);
                sc->plots[sc->n].m = m;
                sc->plots[sc->n].track = scene_track_number(r, i);
                sc->plots[sc->n].radar = (uint8_t)r;
                sc->plots[sc->n].quality = 200;
                sc->n++;
            }
        }
    }
    qsort(sc->plots, sc->n, sizeof sc->plots[0], scene_cmp_plot);
    /* One radar, one microsecond, two plots: the per-radar rule (PROTOCOL.md)
     * refuses the second; nudge it, as a radar stamping them would. */
    for (i = 1; i < sc->n; ++i) {
        size_t j;
        for (j = i; j-- > 0 && sc->plots[j].t + 1000 > sc->plots[i].t;) {
            if (sc->plots[j].radar == sc->plots[i].radar &&
                sc->plots[j].t >= sc->plots[i].t) {
                sc->plots[i].t = sc->plots[j].t + 1;
            }
        }
    }
    qsort(sc->plots, sc->n, sizeof sc->plots[0], scene_cmp_plot);
}

static inline void scene_free(scene *sc)
{
    free(sc->plots);
    sc->plots = NULL;
}

/* An engine for the scene, one estimator kind for every non-main radar. */
static inline void scene_engine(const scene *sc, rr_pairing *e, rr_pairing_config *cfg,
                                rr_estimator_kind kind)
{
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    uint32_t mask = 0;
    unsigned i;
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        sites[i] = scene_site(i);
        noises[i] = scene_noise(sc);
        if (i < sc->cfg.n_radars) {
            mask |= 1u << i;
        }
    }
    ck_assert_int_eq(rr_pairing_config_default(cfg, mask, (uint8_t)sc->cfg.main, sites, noises,
                                               kind),
                     RR_OK);
    ck_assert_int_eq(rr_pairing_init(e, cfg), RR_OK);
}

#endif
