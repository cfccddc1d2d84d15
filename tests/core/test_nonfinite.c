/* Issue 9 numerics: an estimator never returns RR_OK with a non-finite
 * estimate. The configuration domains (radreg/params.h) refuse absurd
 * settings (a KF noise of 1e300, a mean-shift bandwidth far below the
 * noise); the guard behind them is tested by writing such values straight
 * into an initialised state (as a corrupted or hand-made state would hold
 * them), and with extreme but finite samples in every kind; each push either reports a finite estimate, or resets the
 * estimator, counts it (nonfinite_resets) and returns RR_E_NONFINITE. The
 * pairing engine counts such resets in stats.estimator_resets. */
#include "radreg/pairing.h"
#include "testutil.h"

static rr_estimator est;
static rr_status fresh_check; /* rr_estimator_check of the state as init left it */

static uint32_t resets_of(const rr_estimator *e)
{
    switch (e->kind) {
    case RR_EST_IGMSR:
        return e->u.igmsr.core.nonfinite_resets;
    case RR_EST_IGMSRT:
        return e->u.igmsrt.base.core.nonfinite_resets;
    case RR_EST_MSR:
        return e->u.msr.core.nonfinite_resets;
    case RR_EST_LS:
        return e->u.ls.nonfinite_resets;
    case RR_EST_RLS:
        return e->u.rls.nonfinite_resets;
    case RR_EST_KF:
        return e->u.kf.nonfinite_resets;
    case RR_EST_CVKF:
        return e->u.cvkf.nonfinite_resets;
    case RR_EST_IGMSRA:
        return e->u.igmsra.nonfinite_resets;
    default:
        return 0;
    }
}

static int finite_estimate(const rr_estimate *e)
{
    return isfinite(e->value.r) && isfinite(e->value.az) && isfinite(e->value.el) &&
           isfinite(e->std_error.r) && isfinite(e->std_error.az) && isfinite(e->std_error.el) &&
           isfinite(e->quality);
}

/* Push `n` samples; check the contract on each; return the resets seen. */
static uint32_t feed(const rr_sph *samples, int n)
{
    int i;
    uint32_t before = resets_of(&est), seen = 0;
    fresh_check = rr_estimator_check(&est);
    for (i = 0; i < n; ++i) {
        rr_estimate e;
        const rr_status st = rr_estimator_push(&est, &samples[i], 1000000 * (rr_time_us)(i + 1));
        if (st == RR_OK) {
            ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
            ck_assert_msg(finite_estimate(&e), "%s: RR_OK with a non-finite estimate at push %d",
                          rr_estimator_name(est.kind), i);
            ck_assert_uint_eq(resets_of(&est), before);
        } else {
            ck_assert_int_eq(st, RR_E_NONFINITE);
            ck_assert_uint_eq(resets_of(&est), before + 1);
            before++;
            seen++;
            ck_assert_int_eq(rr_estimator_get(&est, &e), RR_E_EMPTY); /* reset */
            /* reset to the state init gives (which an absurd configuration
             * may itself fail to pass: config domains are checked elsewhere) */
            ck_assert_int_eq(rr_estimator_check(&est), fresh_check);
        }
    }
    return seen;
}

START_TEST(kf_huge_noise)
{
    const double big = RR_REAL_IS_FLOAT ? 1e30 : 1e300; /* squared: overflows */
    rr_estimator_config c;
    rr_sph s[10];
    int i;
    ck_assert_int_eq(rr_estimator_config_default(&c, RR_EST_KF, NULL), RR_OK);
    /* the domain refuses it ... */
    ck_assert_int_eq(rr_estimator_config_set(&c, "noise_r", big), RR_OK);
    ck_assert_int_eq(rr_estimator_init(&est, &c), RR_E_CONFIG);
    /* ... and the guard holds behind the domain */
    ck_assert_int_eq(rr_estimator_config_default(&c, RR_EST_KF, NULL), RR_OK);
    ck_assert_int_eq(rr_estimator_init(&est, &c), RR_OK);
    est.u.kf.cfg.noise.r = (rr_real)big;
    rr_kf_reset(&est.u.kf); /* its variance: the square of that noise */
    for (i = 0; i < 10; ++i) {
        s[i] = sph(300 + i, 0.01, 0.02);
    }
    ck_assert_uint_eq(feed(s, 10), 10); /* every push: the variance is infinite */
}
END_TEST

START_TEST(every_kind_extreme_inputs)
{
    /* Finite samples of +-1e300 (double) overflow every sum; bandwidths
     * 1e-30 times the noise overflow the scaled samples. Each kind must
     * reset at least once and never report RR_OK with inf or NaN. */
    const double huge = RR_REAL_IS_FLOAT ? 3e38 : 1.7e308;
    const rr_estimator_kind kind = (rr_estimator_kind)_i;
    rr_estimator_config c;
    rr_sph s[40];
    uint32_t seen;
    int i;
    for (i = 0; i < 40; ++i) {
        const double sign = (i % 2) ? -1.0 : 1.0;
        s[i] = (i % 4 < 2) ? sph(sign * huge, sign * huge, 0.01) : sph(300, 0.01, 0.02);
    }
    ck_assert_int_eq(rr_estimator_config_default(&c, kind, NULL), RR_OK);
    ck_assert_int_eq(rr_estimator_init(&est, &c), RR_OK);
    seen = feed(s, 40);
    /* CVKF's innovation gate skips such samples (an infinite innovation is
     * beyond any gate) and restarts on a finite one, so its estimate never
     * overflows: for it the contract checked in feed() is the whole test. */
    ck_assert_msg(seen > 0 || kind == RR_EST_CVKF, "%s: no reset on samples of %g",
                  rr_estimator_name(kind), huge);
    if (kind == RR_EST_IGMSR || kind == RR_EST_IGMSRT || kind == RR_EST_MSR) {
        /* refused by the domain of bandwidth_scale (1e-2 .. 1e2) */
        ck_assert_int_eq(rr_estimator_config_set(&c, "bandwidth_scale", 1e-30), RR_E_CONFIG);
        if (rr_estimator_init(&est, &c) == RR_OK) {
            for (i = 0; i < 40; ++i) {
                s[i] = sph(300 + 50 * (i % 3), 0.01 * (i % 5), 0.02);
            }
            (void)feed(s, 40); /* the contract holds on every push */
        }
    }
}
END_TEST

START_TEST(pairing_counts_resets)
{
    /* Through the engine: a KF of absurd noise; samples are pushed, each
     * resets it, stats.estimator_resets counts them. */
    static rr_pairing eng;
    rr_pairing_config cfg;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    rr_pair_event ev[RR_PAIRING_MAX_EVENTS];
    unsigned i, resets = 0;
    size_t n, k;
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        sites[i] = vec3(10.0 * i, 0, 5);
        noises[i] = sph(50, 0.002, 0.002);
    }
    ck_assert_int_eq(rr_pairing_config_default(&cfg, 3u, 0, sites, noises, RR_EST_KF), RR_OK);
    ck_assert_int_eq(rr_pairing_config_set_estimator(&cfg, 1, "noise_r",
                                                     RR_REAL_IS_FLOAT ? 1e30 : 1e300),
                     RR_OK);
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_E_CONFIG); /* the domain */
    ck_assert_int_eq(rr_pairing_config_default(&cfg, 3u, 0, sites, noises, RR_EST_KF), RR_OK);
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_OK);
    /* the guard behind it: the absurd noise written into the engine's state */
    eng.est[1].u.kf.cfg.noise.r = (rr_real)(RR_REAL_IS_FLOAT ? 1e30 : 1e300);
    rr_kf_reset(&eng.est[1].u.kf);
    for (i = 0; i < 40; ++i) {
        /* one target at 20 km, seen by both radars; main every 2 s, radar 1
         * 0.5 s after it */
        rr_plot p;
        p.m = sph(20000, 1.0 + 0.0005 * i, 0.05);
        p.track = 5;
        p.quality = 0;
        p.radar = 0;
        p.t = 1000000 + 2000000 * (rr_time_us)i;
        ck_assert_int_eq(rr_pairing_push(&eng, &p, ev, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
        for (k = 0; k < n; ++k) {
            ck_assert_int_ne(ev[k].status, RR_OK);
            resets += ev[k].status == RR_E_NONFINITE;
        }
        p.radar = 1;
        p.track = 9;
        p.t += 500000;
        p.m.r += 100;
        ck_assert_int_eq(rr_pairing_push(&eng, &p, ev, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
        for (k = 0; k < n; ++k) {
            ck_assert_int_ne(ev[k].status, RR_OK);
            resets += ev[k].status == RR_E_NONFINITE;
        }
    }
    ck_assert_uint_gt(resets, 10);
    ck_assert_uint_eq(eng.stats.estimator_resets, resets);
    ck_assert_uint_eq(rr_pairing_estimator(&eng, 1)->u.kf.nonfinite_resets, resets);
    ck_assert_uint_eq(eng.stats.samples[1], 0);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("nonfinite");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, kf_huge_noise);
    tcase_add_loop_test(tc, every_kind_extreme_inputs, 0, RR_EST_KIND_COUNT);
    tcase_add_test(tc, pairing_counts_resets);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
