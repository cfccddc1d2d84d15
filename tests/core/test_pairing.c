/* The plot pairing engine on a synthetic two-radar scene at the paper's
 * sites: asynchronous scans, track numbers that differ between radars, a
 * track that disappears and comes back under a new number, timestamps that
 * go backwards, a full pending list, and every rejection path. */
#include <stdlib.h>

#include "radreg/geometry.h"
#include "radreg/pairing.h"
#include "testutil.h"

#define MAIN 2u
#define REG 1u
#define MAXPLOTS 20000

typedef struct target {
    double p0[3], v[3];
} target;

static const target targets[2] = {
    {{-20000, 15000, 1000}, {120, -10, 0}},
    {{8000, -25000, 1000}, {-20, 90, 0}},
};
static const uint16_t main_number[2] = {100, 101};
static const uint16_t reg_number[2] = {7, 3};

static rr_pairing eng, eng_copy;
static rr_plot plots[MAXPLOTS];
static int n_plots;
static rr_pair_event events[RR_PAIRING_MAX_EVENTS];

typedef struct scene {
    rr_sph bias_reg;   /* radar REG's bias; MAIN is unbiased */
    double step_time;  /* from then on REG's bias is bias_reg + step (0: no step) */
    rr_sph step;
    double noise_r, noise_a;
    double duration;
    double gap_from, gap_to;  /* MAIN does not see target 1 in [from, to) */
    uint16_t renumber;        /* MAIN's number for target 1 after the gap */
    uint64_t seed;
} scene;

static rr_vec3 site_of(unsigned radar)
{
    return radar == MAIN ? vec3(45, 45, 5) : vec3(10, 10, 4);
}

static rr_vec3 pos(const target *tg, double t)
{
    return vec3(tg->p0[0] + tg->v[0] * t, tg->p0[1] + tg->v[1] * t, tg->p0[2] + tg->v[2] * t);
}

static int cmp_plot(const void *a, const void *b)
{
    const rr_plot *x = a, *y = b;
    return (x->t > y->t) - (x->t < y->t);
}

/* Rotating radars: MAIN every 2.0 s from 0.3 s, REG every 3.1 s from 1.1 s; a
 * target is seen when the beam passes its azimuth. Plots in time order. */
static void make_scene(const scene *sc)
{
    const double period[2] = {2.0, 3.1}, phase[2] = {0.3, 1.1};
    const unsigned radar_of[2] = {MAIN, REG};
    test_rng g = {sc->seed};
    int r, k, tg;
    n_plots = 0;
    for (r = 0; r < 2; ++r) {
        const rr_vec3 site = site_of(radar_of[r]);
        for (k = 0; phase[r] + k * period[r] < sc->duration; ++k) {
            for (tg = 0; tg < 2; ++tg) {
                const double start = phase[r] + k * period[r];
                double t = start;
                rr_sph m;
                rr_vec3 p;
                int it;
                for (it = 0; it < 3; ++it) { /* the beam meets the target */
                    p = pos(&targets[tg], t);
                    ck_assert_int_eq(rr_enu_to_sph(&site, &p, &m), RR_OK);
                    t = start + period[r] * (double)m.az / (2 * 3.14159265358979323846);
                }
                t = floor(t * 1e6 + 0.5) / 1e6; /* the plot carries whole microseconds */
                p = pos(&targets[tg], t);
                ck_assert_int_eq(rr_enu_to_sph(&site, &p, &m), RR_OK);
                if (radar_of[r] == MAIN && tg == 1 && t >= sc->gap_from && t < sc->gap_to) {
                    continue;
                }
                if (radar_of[r] == REG) {
                    const int stepped = sc->step_time > 0 && t >= sc->step_time;
                    m.r += sc->bias_reg.r + (stepped ? sc->step.r : 0);
                    m.az += sc->bias_reg.az + (stepped ? sc->step.az : 0);
                    m.el += sc->bias_reg.el + (stepped ? sc->step.el : 0);
                }
                m.r += (rr_real)(sc->noise_r * rng_normal(&g));
                m.az = rr_wrap_2pi(m.az + (rr_real)(sc->noise_a * rng_normal(&g)));
                m.el += (rr_real)(sc->noise_a * rng_normal(&g));
                ck_assert(n_plots < MAXPLOTS);
                plots[n_plots].t = (rr_time_us)floor(t * 1e6 + 0.5) + 1000000000; /* big clock */
                plots[n_plots].m = m;
                plots[n_plots].radar = (uint8_t)radar_of[r];
                plots[n_plots].quality = 200;
                if (radar_of[r] == MAIN) {
                    plots[n_plots].track =
                        (tg == 1 && t >= sc->gap_to && sc->renumber) ? sc->renumber : main_number[tg];
                } else {
                    plots[n_plots].track = reg_number[tg];
                }
                n_plots++;
            }
        }
    }
    qsort(plots, (size_t)n_plots, sizeof plots[0], cmp_plot);
}

static void init_engine(double noise_r, double noise_a)
{
    rr_pairing_config cfg;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    unsigned i;
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        sites[i] = site_of(i);
        noises[i] = sph(noise_r > 0 ? noise_r : 100, noise_a > 0 ? noise_a : 0.3 * DEG,
                        noise_a > 0 ? noise_a : 0.3 * DEG);
    }
    ck_assert_int_eq(rr_pairing_config_default(&cfg, (1u << MAIN) | (1u << REG), MAIN, sites,
                                               noises, RR_EST_IGMSR),
                     RR_OK);
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_OK);
}

/* Which target a REG plot shows (by its own track number). */
static int target_of_reg(uint16_t number)
{
    return number == reg_number[0] ? 0 : 1;
}

typedef struct tally {
    int samples, unpaired, wrong_partner, events, reg_plots;
    double worst_rel;
} tally;

static void count(tally *ty, const rr_pair_event *ev, size_t n, const scene *sc, int check_value)
{
    size_t i;
    for (i = 0; i < n; ++i) {
        const rr_pair_event *e = &ev[i];
        ck_assert_uint_eq(e->plot.radar, REG);
        ty->events++;
        if (e->kind == RR_PAIR_SAMPLE) {
            const int tg = target_of_reg(e->plot.track);
            const uint16_t expect = (tg == 1 && sc->renumber &&
                                     (double)(e->plot.t - 1000000000) / 1e6 >= sc->gap_to)
                                        ? sc->renumber
                                        : main_number[tg];
            ty->samples++;
            ck_assert_int_eq(e->status, RR_OK);
            if (e->main_track != expect) {
                ty->wrong_partner++;
            }
            if (check_value) {
                const double rel = fmax(fabs(e->sample.r - sc->bias_reg.r) / fabs(sc->bias_reg.r),
                                        fmax(fabs(e->sample.az - sc->bias_reg.az) /
                                                 fabs(sc->bias_reg.az),
                                             fabs(e->sample.el - sc->bias_reg.el) /
                                                 fabs(sc->bias_reg.el)));
                ty->worst_rel = fmax(ty->worst_rel, rel);
            }
        } else {
            ty->unpaired++;
        }
    }
}

static void run(const scene *sc, tally *ty, int check_value)
{
    int i;
    size_t n;
    memset(ty, 0, sizeof *ty);
    for (i = 0; i < n_plots; ++i) {
        ck_assert_int_eq(rr_pairing_push(&eng, &plots[i], events, RR_PAIRING_MAX_EVENTS, &n),
                         RR_OK);
        count(ty, events, n, sc, check_value);
        ty->reg_plots += plots[i].radar == REG;
    }
    ck_assert_int_eq(rr_pairing_flush(&eng, events, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
    count(ty, events, n, sc, check_value);
}

START_TEST(async_noise_free_exact)
{
    /* Targets move in straight lines, so interpolating the main radar's
     * track is exact: every sample is the injected bias. */
    const scene sc = {{350, 1.2 * DEG, -0.9 * DEG}, 0, {0, 0, 0}, 0, 0, 600, 0, 0, 0, 1};
    tally ty;
    rr_estimate e;
    rr_plot corrected;
    int i;
    make_scene(&sc);
    init_engine(0, 0);
    run(&sc, &ty, 1);
    ck_assert_int_eq(ty.events, ty.reg_plots); /* every plot decided exactly once */
    ck_assert_int_eq(ty.wrong_partner, 0);
    ck_assert_msg(ty.samples >= ty.reg_plots - 4, "%d samples of %d plots", ty.samples,
                  ty.reg_plots);
    ck_assert_msg(ty.worst_rel < TOL(1e-6, 2e-2), "worst relative sample error %g",
                  ty.worst_rel);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &e), RR_OK);
    ck_close(e.value.r, sc.bias_reg.r, TOL(1e-4, 1.0));
    ck_close(e.value.az, sc.bias_reg.az, TOL(1e-9, 1e-4));
    ck_close(e.value.el, sc.bias_reg.el, TOL(1e-9, 1e-4));
    ck_assert_uint_eq(e.count, (unsigned)ty.samples);
    ck_assert_uint_eq(rr_pairing_get_stats(&eng)->samples[REG], (unsigned)ty.samples);
    /* corrected plots of REG land on the true target positions */
    for (i = n_plots - 10; i < n_plots; ++i) {
        if (plots[i].radar == REG) {
            const rr_vec3 s = site_of(REG);
            const int tg = target_of_reg(plots[i].track);
            const rr_vec3 truth = pos(&targets[tg], (double)(plots[i].t - 1000000000) / 1e6);
            rr_vec3 p;
            ck_assert_int_eq(rr_pairing_correct(&eng, &plots[i], &corrected), RR_OK);
            ck_assert_int_eq(rr_sph_to_enu(&s, &corrected.m, &p), RR_OK);
            ck_close(p.x, truth.x, TOL(1e-3, 5.0));
            ck_close(p.y, truth.y, TOL(1e-3, 5.0));
            ck_close(p.z, truth.z, TOL(1e-3, 5.0));
            ck_assert_uint_eq(corrected.track, plots[i].track);
        }
    }
}
END_TEST

START_TEST(noisy_converges)
{
    const scene sc = {{-280, -1.0 * DEG, 0.8 * DEG}, 0, {0, 0, 0}, 100, 0.3 * DEG, 1800, 0, 0, 0, 2};
    tally ty;
    rr_estimate e;
    make_scene(&sc);
    init_engine(100, 0.3 * DEG);
    run(&sc, &ty, 0);
    ck_assert_int_eq(ty.events, ty.reg_plots);
    ck_assert_msg(ty.wrong_partner == 0, "%d wrong partners", ty.wrong_partner);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &e), RR_OK);
    /* W = 128 samples of 141 m noise: about 15 m standard error */
    ck_close(e.value.r, sc.bias_reg.r, 60);
    ck_close(e.value.az, sc.bias_reg.az, 0.18 * DEG);
    ck_close(e.value.el, sc.bias_reg.el, 0.18 * DEG);
}
END_TEST

START_TEST(track_disappears_and_returns)
{
    /* MAIN loses target 1 for 200 s and picks it up under a new number. REG's
     * plots of target 1 in the gap stay unpaired (target 0 is far outside
     * the gate); afterwards they pair with the new number. */
    const scene sc = {{300, 1.0 * DEG, 1.0 * DEG}, 0, {0, 0, 0}, 0, 0, 900, 300, 500, 205, 3};
    tally ty;
    make_scene(&sc);
    init_engine(0, 0);
    run(&sc, &ty, 1);
    ck_assert_int_eq(ty.events, ty.reg_plots);
    ck_assert_int_eq(ty.wrong_partner, 0);
    /* about 200 s / 3.1 s = 64 plots of target 1 unpaired */
    ck_assert_msg(ty.unpaired >= 60 && ty.unpaired <= 72, "%d unpaired", ty.unpaired);
    ck_assert(ty.worst_rel < TOL(1e-6, 2e-2));
}
END_TEST

START_TEST(backwards_and_duplicates_rejected)
{
    const scene sc = {{300, 1.0 * DEG, 1.0 * DEG}, 0, {0, 0, 0}, 0, 0, 120, 0, 0, 0, 4};
    tally ty;
    rr_plot p;
    rr_pairing_stats saved;
    int i, last_reg = -1, last_main = -1;
    make_scene(&sc);
    init_engine(0, 0);
    run(&sc, &ty, 1);
    for (i = 0; i < n_plots; ++i) {
        if (plots[i].radar == REG) {
            last_reg = i;
        } else {
            last_main = i;
        }
    }
    memcpy(&eng_copy, &eng, sizeof eng);
    /* the same frame again (duplicate) and one from the past (reordered) */
    ck_assert_int_eq(rr_pairing_push(&eng, &plots[last_reg], NULL, 0, NULL), RR_E_TIME);
    ck_assert_int_eq(rr_pairing_push(&eng, &plots[last_main], NULL, 0, NULL), RR_E_TIME);
    p = plots[last_reg];
    p.t -= 5000000;
    ck_assert_int_eq(rr_pairing_push(&eng, &p, NULL, 0, NULL), RR_E_TIME);
    p = plots[last_main];
    p.t -= 1; /* older than its track's newest plot */
    ck_assert_int_eq(rr_pairing_push(&eng, &p, NULL, 0, NULL), RR_E_TIME);
    ck_assert_uint_eq(eng.stats.rejected[-RR_E_TIME], 4);
    /* nothing else changed */
    saved = eng.stats;
    eng.stats = eng_copy.stats;
    ck_assert_int_eq(memcmp(&eng, &eng_copy, sizeof eng), 0);
    eng.stats = saved;
    /* a plot of another REG track earlier than the newest REG plot but not
     * before the newest decided one is still fine: different track numbers */
    p = plots[last_reg];
    p.track = 99;
    p.t += 1;
    ck_assert_int_eq(rr_pairing_push(&eng, &p, NULL, 0, NULL), RR_OK);
}
END_TEST

START_TEST(reacquires_after_a_large_step)
{
    /* After convergence REG's azimuth bias jumps by 2.5 degrees: six times
     * the sample noise, far outside the gate around the converged estimate.
     * The engine must go back to the wide gate, re-acquire, and converge on
     * the new bias; the partners stay right throughout. */
    const scene sc = {{300, 1.2 * DEG, -0.9 * DEG}, 400, {0, 2.5 * DEG, 0}, 0, 0, 1200, 0, 0, 0, 6};
    tally ty;
    rr_estimate e;
    make_scene(&sc);
    init_engine(0, 0);
    run(&sc, &ty, 0);
    ck_assert_int_eq(ty.events, ty.reg_plots);
    ck_assert_int_eq(ty.wrong_partner, 0);
    ck_assert_uint_eq(eng.stats.reacquisitions, 1);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &e), RR_OK);
    ck_close(e.value.az, 3.7 * DEG, TOL(1e-6, 1e-4));
    ck_close(e.value.r, 300, TOL(1e-3, 1.0));
    /* only the plots before re-acquisition were refused */
    ck_assert_msg(ty.unpaired < 30, "%d unpaired", ty.unpaired);
}
END_TEST

START_TEST(future_glitch_does_not_lock_out)
{
    /* One REG plot stamped 1000 s ahead: held back, and the plots after it
     * pair as if it had never come. A REG clock that really jumps is
     * followed after RR_PAIRING_JUMP_PLOTS plots. */
    const scene sc = {{300, 1.0 * DEG, 1.0 * DEG}, 0, {0, 0, 0}, 0, 0, 300, 0, 0, 0, 7};
    tally ty, ref;
    rr_plot glitch;
    rr_estimate a, b;
    int i, half;
    size_t n;
    make_scene(&sc);
    init_engine(0, 0);
    run(&sc, &ref, 0);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &a), RR_OK);
    init_engine(0, 0);
    memset(&ty, 0, sizeof ty);
    half = n_plots / 2;
    for (i = 0; i < n_plots; ++i) {
        if (i == half) {
            glitch = plots[i];
            glitch.radar = REG;
            glitch.track = 77;
            glitch.t += 1000000000;
            ck_assert_int_eq(rr_pairing_push(&eng, &glitch, events, RR_PAIRING_MAX_EVENTS, &n),
                             RR_E_TIME);
            ck_assert_uint_eq(n, 0);
        }
        ck_assert_int_eq(rr_pairing_push(&eng, &plots[i], events, RR_PAIRING_MAX_EVENTS, &n),
                         RR_OK);
        count(&ty, events, n, &sc, 0);
        ty.reg_plots += plots[i].radar == REG;
    }
    ck_assert_int_eq(rr_pairing_flush(&eng, events, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
    count(&ty, events, n, &sc, 0);
    ck_assert_int_eq(ty.samples, ref.samples);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &b), RR_OK);
    ck_assert(a.value.r == b.value.r && a.count == b.count);
    /* an outage of the whole bus: both radars come back 200 s later; only the
     * first plot is held back, the second radar's confirms the time */
    {
        rr_plot m1 = plots[n_plots - 1], r1 = plots[n_plots - 1];
        m1.radar = MAIN;
        m1.track = 300;
        r1.radar = REG;
        r1.track = 301;
        r1.t = plots[n_plots - 1].t + 200000000;
        m1.t = r1.t + 500000;
        ck_assert_int_eq(rr_pairing_push(&eng, &r1, NULL, 0, NULL), RR_E_TIME);
        ck_assert_int_eq(rr_pairing_push(&eng, &m1, NULL, 0, NULL), RR_OK);
        r1.t = m1.t + 500000;
        ck_assert_int_eq(rr_pairing_push(&eng, &r1, NULL, 0, NULL), RR_OK);
    }
    /* a jump: consistent plots ahead are taken after RR_PAIRING_JUMP_PLOTS */
    glitch = plots[n_plots - 1];
    glitch.radar = REG;
    for (i = 1; i <= (int)RR_PAIRING_JUMP_PLOTS; ++i) {
        glitch.track = (uint16_t)(200 + i);
        glitch.t = plots[n_plots - 1].t + 7200000000LL + (rr_time_us)i * 1000000;
        ck_assert_int_eq(rr_pairing_push(&eng, &glitch, NULL, 0, NULL),
                         i < (int)RR_PAIRING_JUMP_PLOTS ? RR_E_TIME : RR_OK);
    }
}
END_TEST

START_TEST(rejections)
{
    rr_plot p;
    rr_pairing_config cfg;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    size_t n = 99;
    unsigned i;
    init_engine(0, 0);
    p.t = 1000;
    p.m = sph(20000, 1.0, 0.05);
    p.track = 1;
    p.quality = 0;
    p.radar = 5; /* not configured */
    memcpy(&eng_copy, &eng, sizeof eng);
    ck_assert_int_eq(rr_pairing_push(&eng, &p, events, RR_PAIRING_MAX_EVENTS, &n), RR_E_ARG);
    ck_assert_uint_eq(n, 0);
    p.radar = REG;
    p.m.r = NAN;
    ck_assert_int_eq(rr_pairing_push(&eng, &p, NULL, 0, NULL), RR_E_NONFINITE);
    p.m.r = -5;
    ck_assert_int_eq(rr_pairing_push(&eng, &p, NULL, 0, NULL), RR_E_RANGE);
    p.m.r = 20000;
    p.m.el = 2;
    ck_assert_int_eq(rr_pairing_push(&eng, &p, NULL, 0, NULL), RR_E_ARG);
    p.m.el = (rr_real)0.05;
    ck_assert_int_eq(rr_pairing_push(&eng, &p, events, 3, NULL), RR_E_ARG); /* buffer too small */
    ck_assert_int_eq(rr_pairing_push(NULL, &p, NULL, 0, NULL), RR_E_ARG);
    ck_assert_uint_eq(eng.stats.rejected[-RR_E_ARG], 2); /* NULL engine and short buffer: not counted */
    ck_assert_uint_eq(eng.stats.rejected[-RR_E_NONFINITE], 1);
    ck_assert_uint_eq(eng.stats.rejected[-RR_E_RANGE], 1);
    eng.stats = eng_copy.stats;
    ck_assert_int_eq(memcmp(&eng, &eng_copy, sizeof eng), 0);
    /* no estimate yet: correction copies and says so */
    {
        rr_plot out;
        ck_assert_int_eq(rr_pairing_correct(&eng, &p, &out), RR_E_EMPTY);
        ck_assert(out.m.r == p.m.r);
    }
    ck_assert_ptr_null(rr_pairing_estimator(&eng, MAIN));
    ck_assert_ptr_nonnull(rr_pairing_estimator(&eng, REG));
    /* configuration errors */
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        sites[i] = site_of(i);
        noises[i] = sph(100, 0.005, 0.005);
    }
    ck_assert_int_eq(rr_pairing_config_default(&cfg, 1u << REG, MAIN, sites, noises, RR_EST_KF),
                     RR_E_CONFIG);
    ck_assert_int_eq(rr_pairing_config_default(&cfg, (1u << MAIN) | (1u << REG), MAIN, sites,
                                               noises, RR_EST_KF),
                     RR_OK);
    cfg.max_gap_us = 0;
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_E_CONFIG);
    cfg.max_gap_us = 1000;
    cfg.noise[REG].az = 0;
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_E_CONFIG);
    cfg.noise[REG].az = (rr_real)0.005;
    cfg.radar_mask |= 1u << 31;
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_E_CONFIG);
    cfg.radar_mask = (1u << MAIN) | (1u << REG);
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_OK);
    /* restoring a state of another kind is refused */
    {
        static rr_estimator other;
        rr_estimator_config ec;
        ck_assert_int_eq(rr_estimator_config_default(&ec, RR_EST_LS, NULL), RR_OK);
        ck_assert_int_eq(rr_estimator_init(&other, &ec), RR_OK);
        ck_assert_int_eq(rr_pairing_restore_estimator(&eng, REG, &other), RR_E_STATE);
        ck_assert_int_eq(rr_pairing_restore_estimator(&eng, MAIN, &other), RR_E_ARG);
    }
}
END_TEST

START_TEST(pending_full_forces_oldest)
{
    /* Plots of REG with no main radar at all: nothing can be paired; the
     * list fills, then each new plot forces out the oldest, and flush decides
     * the rest. Nothing is lost. */
    rr_plot p;
    size_t n, total = 0, forced = 0, k;
    const int n_push = RR_MAX_PENDING + 86; /* 150 with the former limit of 64 */
    int i;
    init_engine(0, 0);
    for (i = 0; i < n_push; ++i) {
        p.t = 1000000 + (rr_time_us)i * 100000;
        p.m = sph(20000, 1.0, 0.05);
        p.track = (uint16_t)(i % 5);
        p.radar = REG;
        p.quality = 0;
        ck_assert_int_eq(rr_pairing_push(&eng, &p, events, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
        for (k = 0; k < n; ++k) {
            ck_assert_int_eq(events[k].kind, RR_PAIR_UNPAIRED);
            ck_assert(events[k].forced);
            forced++;
        }
        total += n;
    }
    ck_assert_uint_eq(forced, (unsigned)(n_push - RR_MAX_PENDING));
    ck_assert_int_eq(rr_pairing_flush(&eng, events, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
    total += n;
    ck_assert_uint_eq(total, (unsigned)n_push);
    ck_assert_uint_eq(eng.stats.unpaired[REG], (unsigned)n_push);
    ck_assert_uint_eq(eng.stats.forced, (unsigned)(n_push - RR_MAX_PENDING));
}
END_TEST

START_TEST(restore_and_shift_time)
{
    /* A converged estimator state, saved and restored into a fresh engine,
     * gives the same estimate; shifting the clock keeps it. */
    static rr_estimator saved;
    const scene sc = {{300, 1.0 * DEG, 1.0 * DEG}, 0, {0, 0, 0}, 0, 0, 300, 0, 0, 0, 5};
    tally ty;
    rr_estimate a, b;
    make_scene(&sc);
    init_engine(0, 0);
    run(&sc, &ty, 0);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &a), RR_OK);
    memcpy(&saved, rr_pairing_estimator(&eng, REG), sizeof saved);
    init_engine(0, 0);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &b), RR_E_EMPTY);
    ck_assert_int_eq(rr_pairing_restore_estimator(&eng, REG, &saved), RR_OK);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &b), RR_OK);
    ck_assert(a.value.r == b.value.r && a.count == b.count);
    ck_assert_int_eq(rr_pairing_shift_time(&eng, -3600000000LL), RR_OK);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &b), RR_OK);
    ck_assert_int_eq(b.t, a.t - 3600000000LL);
    ck_assert(a.value.r == b.value.r);
    saved.u.igmsr.core.n = 100000u; /* corrupted */
    ck_assert_int_eq(rr_pairing_restore_estimator(&eng, REG, &saved), RR_E_STATE);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("pairing");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, async_noise_free_exact);
    tcase_add_test(tc, noisy_converges);
    tcase_add_test(tc, track_disappears_and_returns);
    tcase_add_test(tc, backwards_and_duplicates_rejected);
    tcase_add_test(tc, reacquires_after_a_large_step);
    tcase_add_test(tc, future_glitch_does_not_lock_out);
    tcase_add_test(tc, rejections);
    tcase_add_test(tc, pending_full_forces_oldest);
    tcase_add_test(tc, restore_and_shift_time);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
