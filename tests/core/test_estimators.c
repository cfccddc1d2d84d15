/* The estimators: convergence on a constant bias with noise (all kinds),
 * IGMSR following a ramp that MSR lags behind, robustness to gross
 * outliers against LS, window eviction, the iteration bound, the config
 * setter, and every rejection path leaving the state unchanged. */
#include <stdlib.h>

#include "radreg/estimator.h"
#include "testutil.h"

static const double NOISE_R = 141.42, NOISE_A = 0.4243 * DEG;
static rr_estimator est, copy;

static rr_sph noise(void)
{
    return sph(NOISE_R, NOISE_A, NOISE_A);
}

static void init_kind(rr_estimator *e, rr_estimator_kind kind)
{
    rr_estimator_config cfg;
    const rr_sph n = noise();
    memset(e, 0, sizeof *e);
    ck_assert_int_eq(rr_estimator_config_default(&cfg, kind, &n), RR_OK);
    ck_assert_int_eq(rr_estimator_init(e, &cfg), RR_OK);
}

/* One noisy sample of `truth`, optionally a gross outlier (+8..15 sigma on
 * every axis, one-sided so that it drags a mean). */
static rr_sph noisy(test_rng *g, const rr_sph *truth, int outlier)
{
    const double k = outlier ? 8 + 7 * rng_uniform(g) : 0;
    return sph(truth->r + NOISE_R * (rng_normal(g) + k),
               truth->az + NOISE_A * (rng_normal(g) + k),
               truth->el + NOISE_A * (rng_normal(g) + k));
}

typedef struct err_acc {
    double r2, a2, e2;
    int n;
} err_acc;

static void acc_add(err_acc *a, const rr_estimate *est_, const rr_sph *truth)
{
    a->r2 += pow(est_->value.r - truth->r, 2);
    a->a2 += pow(est_->value.az - truth->az, 2);
    a->e2 += pow(est_->value.el - truth->el, 2);
    a->n++;
}

/* RMS error per axis in units of the sample noise, worst axis. */
static double acc_rms(const err_acc *a)
{
    const double r = sqrt(a->r2 / a->n) / NOISE_R;
    const double az = sqrt(a->a2 / a->n) / NOISE_A;
    const double el = sqrt(a->e2 / a->n) / NOISE_A;
    return fmax(r, fmax(az, el));
}

START_TEST(constant_bias_converges)
{
    /* Every kind, 1 sample per second for 1000 s around a constant bias:
     * after the first 300 s the RMS error is well below the single-sample
     * noise (a broken estimator that followed the last sample would show
     * RMS 1 here). */
    const rr_estimator_kind kind = (rr_estimator_kind)_i;
    const rr_sph truth = sph(320, 1.1 * DEG, -0.8 * DEG);
    test_rng g = {100u + (uint64_t)_i};
    err_acc acc = {0, 0, 0, 0};
    rr_estimate e;
    int i;
    init_kind(&est, kind);
    ck_assert_int_eq(rr_estimator_get(&est, &e), RR_E_EMPTY);
    ck_assert_uint_eq(e.count, 0);
    for (i = 0; i < 1000; ++i) {
        const rr_sph s = noisy(&g, &truth, 0);
        ck_assert_int_eq(rr_estimator_push(&est, &s, (rr_time_us)i * 1000000), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
        if (i >= 300) {
            acc_add(&acc, &e, &truth);
        }
    }
    ck_assert_msg(acc_rms(&acc) < 0.25, "%s: RMS error %.3f sigma", rr_estimator_name(kind),
                  acc_rms(&acc));
    ck_assert_uint_eq(e.count, 1000);
    ck_assert_int_eq(e.t, 999000000);
    /* quality near 1 for consistent Gaussian samples, std_error below the noise */
    ck_assert_msg(e.quality > 0.8, "%s quality %g", rr_estimator_name(kind), (double)e.quality);
    ck_assert(e.std_error.r > 0 && e.std_error.r < 0.3 * NOISE_R);
    ck_assert_int_eq(rr_estimator_check(&est), RR_OK);
}
END_TEST

START_TEST(igmsr_follows_ramp_msr_lags)
{
    /* Range bias ramps 200 -> 600 m over 2000 s (0.2 m/s). MSR's long
     * unweighted window lags by about half its span; IGMSR's weighted
     * window follows. */
    static rr_estimator ig, ms;
    test_rng g = {5};
    err_acc e_ig = {0, 0, 0, 0}, e_ms = {0, 0, 0, 0};
    rr_estimate a, b;
    double lag_ms = 0;
    int i;
    init_kind(&ig, RR_EST_IGMSR);
    init_kind(&ms, RR_EST_MSR);
    for (i = 0; i < 2000; ++i) {
        const rr_sph truth = sph(200 + 0.2 * i, 1.0 * DEG, 1.0 * DEG);
        const rr_sph s = noisy(&g, &truth, 0);
        const rr_time_us t = (rr_time_us)i * 1000000;
        ck_assert_int_eq(rr_estimator_push(&ig, &s, t), RR_OK);
        ck_assert_int_eq(rr_estimator_push(&ms, &s, t), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&ig, &a), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&ms, &b), RR_OK);
        if (i >= 1100) {
            acc_add(&e_ig, &a, &truth);
            acc_add(&e_ms, &b, &truth);
            lag_ms += truth.r - b.value.r;
        }
    }
    lag_ms /= e_ms.n;
    /* Both figures belong to MSR's default 512-sample window; a build whose
     * limits cap it (RADREG_MSR_MAX_WINDOW = 128, the firmware presets) has
     * an MSR that lags a quarter as much, and runs only the updates above. */
    if (RR_MSR_MAX_WINDOW >= 512) {
        ck_assert_msg(lag_ms > 60, "MSR lag %.1f m: expected about 0.2 m/s * 512 s", lag_ms);
        ck_assert_msg(sqrt(e_ig.r2 / e_ig.n) < 0.4 * sqrt(e_ms.r2 / e_ms.n),
                      "IGMSR range RMS %.1f m vs MSR %.1f m", sqrt(e_ig.r2 / e_ig.n),
                      sqrt(e_ms.r2 / e_ms.n));
    }
}
END_TEST

START_TEST(outliers_move_igmsr_less_than_ls)
{
    static rr_estimator ig, ls;
    const rr_sph truth = sph(300, 1.0 * DEG, 0.7 * DEG);
    test_rng g = {9};
    err_acc e_ig = {0, 0, 0, 0}, e_ls = {0, 0, 0, 0};
    rr_estimate a, b;
    int i;
    init_kind(&ig, RR_EST_IGMSR);
    init_kind(&ls, RR_EST_LS);
    for (i = 0; i < 1500; ++i) {
        const rr_sph s = noisy(&g, &truth, rng_uniform(&g) < 0.10);
        const rr_time_us t = (rr_time_us)i * 1000000;
        ck_assert_int_eq(rr_estimator_push(&ig, &s, t), RR_OK);
        ck_assert_int_eq(rr_estimator_push(&ls, &s, t), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&ig, &a), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&ls, &b), RR_OK);
        if (i >= 300) {
            acc_add(&e_ig, &a, &truth);
            acc_add(&e_ls, &b, &truth);
        }
    }
    /* 10 % at ~11.5 sigma drags the mean by ~1.15 sigma; mean shift ignores them */
    ck_assert_msg(acc_rms(&e_ls) > 0.8, "LS RMS %.3f sigma: the outliers should drag it",
                  acc_rms(&e_ls));
    ck_assert_msg(acc_rms(&e_ig) < 0.3 * acc_rms(&e_ls), "IGMSR %.3f sigma vs LS %.3f sigma",
                  acc_rms(&e_ig), acc_rms(&e_ls));
    ck_assert_msg(a.quality < 0.95 && a.quality > 0.75, "quality %g with 10 %% outliers",
                  (double)a.quality);
}
END_TEST

START_TEST(window_eviction)
{
    /* W = 16, no forgetting: 16 samples at A, then 16 at B = A + 50 sigma.
     * While B is a minority the mean-shift estimate stays on A's mode (B is
     * 25 bandwidths away); once the last A has left the window the estimate
     * is B, and the window never holds more than 16 samples. The window
     * mean (LS) moves by exactly 1/16 of B - A per evicted A. */
    rr_estimator_config cfg;
    const rr_sph n = noise();
    const rr_sph A = sph(100, 0.01, 0.02), B = sph(100 + 50 * NOISE_R, 0.01, 0.02);
    rr_estimate e;
    int i;
    int kinds[2] = {RR_EST_IGMSR, RR_EST_LS};
    int k;
    for (k = 0; k < 2; ++k) {
        ck_assert_int_eq(rr_estimator_config_default(&cfg, (rr_estimator_kind)kinds[k], &n),
                         RR_OK);
        ck_assert_int_eq(rr_estimator_config_set(&cfg, "window", 16), RR_OK);
        if (kinds[k] == RR_EST_IGMSR) {
            ck_assert_int_eq(rr_estimator_config_set(&cfg, "lambda", 1.0), RR_OK);
        }
        ck_assert_int_eq(rr_estimator_init(&est, &cfg), RR_OK);
        for (i = 0; i < 16; ++i) {
            ck_assert_int_eq(rr_estimator_push(&est, &A, i), RR_OK);
        }
        for (i = 16; i < 32; ++i) {
            ck_assert_int_eq(rr_estimator_push(&est, &B, i), RR_OK);
            ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
            ck_assert_uint_eq(e.window, 16);
            if (kinds[k] == RR_EST_LS) {
                ck_close(e.value.r, (double)A.r + ((double)B.r - A.r) * (i - 15) / 16.0,
                         TOL(1e-8, 1e-2));
            } else if (i - 15 <= 8) {
                ck_close(e.value.r, A.r, 1e-3); /* B a minority: the mode holds */
            }
        }
        ck_close(e.value.r, B.r, TOL(1e-6, 0.05)); /* every A evicted */
        ck_assert_uint_eq(e.count, 32);
    }
}
END_TEST

START_TEST(gross_first_sample_does_not_lock_in)
{
    /* The first sample is a gross outlier (10 sigma on every axis); the
     * warm-started mode must not stay on it once good samples arrive. */
    const rr_sph truth = sph(380, 1.2 * DEG, 0.9 * DEG);
    const rr_sph bad = sph(380 + 9 * NOISE_R, 1.2 * DEG + 9 * NOISE_A, 0.9 * DEG - 9 * NOISE_A);
    test_rng g = {29};
    rr_estimate e;
    int i, kind;
    const int kinds[3] = {RR_EST_IGMSR, RR_EST_MSR, RR_EST_IGMSRT};
    for (kind = 0; kind < 3; ++kind) {
        init_kind(&est, (rr_estimator_kind)kinds[kind]);
        ck_assert_int_eq(rr_estimator_push(&est, &bad, 0), RR_OK);
        for (i = 1; i < 40; ++i) {
            const rr_sph s = noisy(&g, &truth, 0);
            ck_assert_int_eq(rr_estimator_push(&est, &s, (rr_time_us)i * 1000000), RR_OK);
        }
        ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
        ck_assert_msg(fabs(e.value.r - truth.r) < 0.5 * NOISE_R, "%s: %.1f m, truth %.1f m",
                      rr_estimator_name((rr_estimator_kind)kinds[kind]), (double)e.value.r,
                      (double)truth.r);
        ck_assert(fabs(e.value.az - truth.az) < 0.5 * NOISE_A);
        ck_assert(e.quality > 0.8);
    }
}
END_TEST

START_TEST(iteration_bound)
{
    /* K is a hard bound: with a tolerance nothing can meet, every push runs
     * exactly K iterations; with a loose tolerance, one. */
    rr_estimator_config cfg;
    const rr_sph n = noise();
    test_rng g = {13};
    const rr_sph truth = sph(300, 0.02, 0.01);
    rr_estimate e;
    int i, k;
    const int kinds[3] = {RR_EST_IGMSR, RR_EST_MSR, RR_EST_IGMSRT};
    for (k = 0; k < 3; ++k) {
        ck_assert_int_eq(rr_estimator_config_default(&cfg, (rr_estimator_kind)kinds[k], &n),
                         RR_OK);
        ck_assert_int_eq(rr_estimator_config_set(&cfg, "iterations", 7), RR_OK);
        ck_assert_int_eq(rr_estimator_config_set(&cfg, "tolerance", 1e-15), RR_OK);
        ck_assert_int_eq(rr_estimator_init(&est, &cfg), RR_OK);
        for (i = 0; i < 300; ++i) {
            const rr_sph s = noisy(&g, &truth, 0);
            ck_assert_int_eq(rr_estimator_push(&est, &s, (rr_time_us)i * 1000000), RR_OK);
            ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
            ck_assert_uint_eq(e.iterations, (i == 0 ? 1u : 7u)); /* one sample: exact at once */
        }
        ck_assert_int_eq(rr_estimator_config_set(&cfg, "tolerance", 1e6), RR_OK);
        ck_assert_int_eq(rr_estimator_init(&est, &cfg), RR_OK);
        for (i = 0; i < 50; ++i) {
            const rr_sph s = noisy(&g, &truth, 0);
            ck_assert_int_eq(rr_estimator_push(&est, &s, (rr_time_us)i * 1000000), RR_OK);
            ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
            ck_assert_uint_eq(e.iterations, 1);
        }
    }
    /* K beyond the compile-time bound is refused at init */
    ck_assert_int_eq(rr_estimator_config_default(&cfg, RR_EST_IGMSR, &n), RR_OK);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "iterations", RR_IGMSR_MAX_ITERATIONS + 1),
                     RR_OK);
    ck_assert_int_eq(rr_estimator_init(&est, &cfg), RR_E_CONFIG);
}
END_TEST

START_TEST(rejections_leave_state_unchanged)
{
    const rr_estimator_kind kind = (rr_estimator_kind)_i;
    test_rng g = {17};
    const rr_sph truth = sph(300, 0.02, 0.01);
    rr_sph bad;
    int i;
    init_kind(&est, kind);
    for (i = 0; i < 40; ++i) {
        const rr_sph s = noisy(&g, &truth, 0);
        ck_assert_int_eq(rr_estimator_push(&est, &s, (rr_time_us)(1000 + i * 1000)), RR_OK);
    }
    memcpy(&copy, &est, sizeof est);
    bad = truth;
    bad.az = NAN;
    ck_assert_int_eq(rr_estimator_push(&est, &bad, 100000), RR_E_NONFINITE);
    bad.az = (rr_real)INFINITY;
    ck_assert_int_eq(rr_estimator_push(&est, &bad, 100000), RR_E_NONFINITE);
    ck_assert_int_eq(rr_estimator_push(&est, &truth, 1000), RR_E_TIME); /* backwards */
    ck_assert_int_eq(rr_estimator_push(&est, NULL, 100000), RR_E_ARG);
    ck_assert_int_eq(rr_estimator_push(NULL, &truth, 100000), RR_E_ARG);
    ck_assert_int_eq(memcmp(&copy, &est, sizeof est), 0);
    /* equal time is allowed (several targets in one scan) */
    ck_assert_int_eq(rr_estimator_push(&est, &truth, 1000 + 39 * 1000), RR_OK);
    /* a state that fails its check is refused before it is used */
    memcpy(&est, &copy, sizeof est);
    ck_assert_int_eq(rr_estimator_check(&est), RR_OK);
    est.kind = (rr_estimator_kind)42;
    ck_assert_int_eq(rr_estimator_check(&est), RR_E_STATE);
    ck_assert_int_eq(rr_estimator_push(&est, &truth, 200000), RR_E_STATE);
}
END_TEST

/* Corrupt one field of a valid state; the check must notice. */
START_TEST(check_detects_corruption)
{
    test_rng g = {19};
    const rr_sph truth = sph(300, 0.02, 0.01);
    int i, c;
    for (c = 0; c < 6; ++c) {
        init_kind(&est, RR_EST_IGMSR);
        for (i = 0; i < 200; ++i) {
            const rr_sph s = noisy(&g, &truth, 0);
            ck_assert_int_eq(rr_estimator_push(&est, &s, (rr_time_us)i * 1000000), RR_OK);
        }
        ck_assert_int_eq(rr_estimator_check(&est), RR_OK);
        switch (c) {
        case 0: est.u.igmsr.core.n = est.u.igmsr.cfg.window + 1u; break;
        case 1: est.u.igmsr.core.head = 100000u; break;
        case 2: est.u.igmsr.r[3] = (rr_real)NAN; break;
        case 3: est.u.igmsr.t[5] = est.u.igmsr.core.t_latest + 1; break;
        case 4: est.u.igmsr.core.magic ^= 1u; break;
        default: est.u.igmsr.zr[7] += 1; break; /* scaled copy out of sync */
        }
        ck_assert_msg(rr_estimator_check(&est) == RR_E_STATE, "corruption %d not detected", c);
    }
}
END_TEST

START_TEST(config_setter_and_init_errors)
{
    rr_estimator_config cfg, before;
    const rr_sph n = noise();
    rr_estimator_kind k;
    ck_assert_int_eq(rr_estimator_config_default(&cfg, RR_EST_IGMSR, &n), RR_OK);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "bandwidth_scale", 3.0), RR_OK);
    ck_close(cfg.u.igmsr.bandwidth.r, 3 * NOISE_R, 1e-3);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "bandwidth_az", 0.5), RR_OK);
    ck_close(cfg.u.igmsr.bandwidth.az, 0.5, 1e-7);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "noise_el", 0.002), RR_OK);
    ck_close(cfg.u.igmsr.noise.el, 0.002, 1e-9);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "window", 12.5), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "window", -1), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "bandwidth_x", 1), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "forgetting", 0.9), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "lambda", NAN), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "adaptive", 2), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(NULL, "window", 1), RR_E_ARG);
    ck_assert_int_eq(rr_estimator_config_default(&cfg, RR_EST_KF, &n), RR_OK);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "q_r", 4.0), RR_OK);
    ck_close(cfg.u.kf.q.r, 4.0, 0);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "window", 5), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_default(&cfg, (rr_estimator_kind)9, &n), RR_E_CONFIG);
    /* each out-of-domain field is refused at init, and the state is untouched */
    {
        struct {
            rr_estimator_kind kind;
            const char *key;
            double value;
        } bad[] = {
            {RR_EST_IGMSR, "window", 0}, {RR_EST_IGMSR, "window", RR_IGMSR_MAX_WINDOW + 1},
            {RR_EST_IGMSR, "iterations", 0}, {RR_EST_IGMSR, "tolerance", 0},
            {RR_EST_IGMSR, "lambda", 0}, {RR_EST_IGMSR, "lambda", 1.5},
            {RR_EST_IGMSR, "kappa", -1}, {RR_EST_IGMSR, "bandwidth_r", 0},
            {RR_EST_IGMSR, "noise_az", -1}, {RR_EST_IGMSR, "adaptive_scale", 0},
            {RR_EST_IGMSRT, "window", RR_IGMSR_MAX_WINDOW + 1},
            {RR_EST_MSR, "window", RR_MSR_MAX_WINDOW + 1}, {RR_EST_MSR, "bandwidth_el", -1},
            {RR_EST_LS, "window", 0}, {RR_EST_RLS, "forgetting", 0},
            {RR_EST_RLS, "forgetting", 1.01}, {RR_EST_KF, "q_az", -1},
            {RR_EST_KF, "noise_r", 0},
        };
        size_t i;
        for (i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
            ck_assert_int_eq(rr_estimator_config_default(&cfg, bad[i].kind, &n), RR_OK);
            ck_assert_int_eq(rr_estimator_config_set(&cfg, bad[i].key, bad[i].value), RR_OK);
            memset(&est, 0xA5, sizeof est);
            memcpy(&copy, &est, sizeof est);
            ck_assert_msg(rr_estimator_init(&est, &cfg) == RR_E_CONFIG, "%s %s=%g accepted",
                          rr_estimator_name(bad[i].kind), bad[i].key, bad[i].value);
            ck_assert_int_eq(memcmp(&copy, &est, sizeof est), 0);
        }
    }
    before = cfg;
    (void)before;
    ck_assert_int_eq(rr_estimator_kind_from_name("igmsr-t", &k), RR_OK);
    ck_assert_int_eq(k, RR_EST_IGMSRT);
    ck_assert_int_eq(rr_estimator_kind_from_name("bogus", &k), RR_E_CONFIG);
    ck_assert_str_eq(rr_estimator_name(RR_EST_KF), "kf");
    ck_assert_str_eq(rr_estimator_name((rr_estimator_kind)77), "?");
    /* the configuration a state carries comes back out, for every kind */
    for (k = (rr_estimator_kind)0; k < RR_EST_KIND_COUNT; k = (rr_estimator_kind)(k + 1)) {
        rr_estimator_config back;
        ck_assert_int_eq(rr_estimator_config_default(&cfg, k, &n), RR_OK);
        ck_assert_int_eq(rr_estimator_config_set(&cfg, "noise_r", 123.0), RR_OK);
        ck_assert_int_eq(rr_estimator_init(&est, &cfg), RR_OK);
        ck_assert_int_eq(rr_estimator_config_of(&est, &back), RR_OK);
        ck_assert_int_eq(back.kind, k);
        ck_assert_int_eq(rr_estimator_config_check(&back), RR_OK);
        ck_assert(back.u.kf.noise.r == cfg.u.kf.noise.r || k != RR_EST_KF);
        ck_assert(back.u.igmsr.noise.r == cfg.u.igmsr.noise.r || (k != RR_EST_IGMSR && k != RR_EST_IGMSRT));
    }
    est.kind = (rr_estimator_kind)99;
    {
        rr_estimator_config back;
        ck_assert_int_eq(rr_estimator_config_of(&est, &back), RR_E_STATE);
    }
}
END_TEST

START_TEST(trend_variant_removes_lag)
{
    /* On a linear drift the trend line has no lag, IGMSR's level has; the
     * default IGMSR-T, which shrinks the slope by its evidence, keeps most
     * of the gain. */
    static rr_estimator ig, tr, tr0;
    rr_estimator_config cfg;
    const rr_sph nz = noise();
    test_rng g = {23};
    double lag_ig = 0, lag_tr = 0, lag_tr0 = 0, mean_slope = 0;
    rr_estimate a, b, c;
    rr_sph slope;
    int i, n = 0;
    init_kind(&ig, RR_EST_IGMSR);
    init_kind(&tr, RR_EST_IGMSRT);
    ck_assert_int_eq(rr_estimator_config_default(&cfg, RR_EST_IGMSRT, &nz), RR_OK);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "slope_shrink", 0), RR_OK);
    ck_assert_int_eq(rr_estimator_init(&tr0, &cfg), RR_OK);
    for (i = 0; i < 3000; ++i) {
        const rr_sph truth = sph(200 + 0.3 * i, 1.0 * DEG, 1.0 * DEG);
        const rr_sph s = noisy(&g, &truth, 0);
        ck_assert_int_eq(rr_estimator_push(&ig, &s, (rr_time_us)i * 1000000), RR_OK);
        ck_assert_int_eq(rr_estimator_push(&tr, &s, (rr_time_us)i * 1000000), RR_OK);
        ck_assert_int_eq(rr_estimator_push(&tr0, &s, (rr_time_us)i * 1000000), RR_OK);
        if (i >= 1000) {
            ck_assert_int_eq(rr_estimator_get(&ig, &a), RR_OK);
            ck_assert_int_eq(rr_estimator_get(&tr, &b), RR_OK);
            ck_assert_int_eq(rr_estimator_get(&tr0, &c), RR_OK);
            lag_ig += truth.r - a.value.r;
            lag_tr += truth.r - b.value.r;
            lag_tr0 += truth.r - c.value.r;
            ck_assert_int_eq(rr_igmsrt_slope(&tr0.u.igmsrt, &slope), RR_OK);
            mean_slope += slope.r;
            n++;
        }
    }
    lag_ig /= n;
    lag_tr /= n;
    lag_tr0 /= n;
    ck_assert_msg(lag_ig > 5, "IGMSR lag %.2f m", lag_ig);
    ck_assert_msg(fabs(lag_tr0) < 0.3 * lag_ig, "IGMSR-T (no shrinkage) mean error %.2f m, "
                  "IGMSR %.2f m", lag_tr0, lag_ig);
    /* The shrunk slope's gain is that of IGMSR-T's default 512-sample window;
     * a build capping it (RADREG_IGMSR_MAX_WINDOW = 128, the firmware presets)
     * keeps the no-shrinkage check above and the slope below. */
    if (RR_IGMSR_MAX_WINDOW >= 512) {
        ck_assert_msg(fabs(lag_tr) < 0.5 * lag_ig, "IGMSR-T mean error %.2f m, IGMSR %.2f m",
                      lag_tr, lag_ig);
    }
    /* a single slope is noisy (about 0.1 m/s for this window); its mean is not */
    ck_close(mean_slope / n, 0.3, 0.03);
}
END_TEST

START_TEST(trend_variant_detects_a_step)
{
    /* A step of 4 sample sigmas on every axis (2 bandwidths): IGMSR-T's
     * change detector drops the samples before it, and 60 samples later the
     * estimate is on the new level, as a mean of those 60 would be; IGMSR's
     * old mode has not yet lost its support in the window. */
    static rr_estimator ig, tr;
    test_rng g = {31};
    rr_estimate a, b;
    const double after = 300 + 4 * NOISE_R;
    int i;
    init_kind(&ig, RR_EST_IGMSR);
    init_kind(&tr, RR_EST_IGMSRT);
    for (i = 0; i < 1060; ++i) {
        const double k = (i < 1000) ? 0.0 : 4.0;
        const rr_sph truth = sph(300 + k * NOISE_R, 1.0 * DEG + k * NOISE_A, 0.7 * DEG - k * NOISE_A);
        const rr_sph s = noisy(&g, &truth, 0);
        ck_assert_int_eq(rr_estimator_push(&ig, &s, (rr_time_us)i * 1000000), RR_OK);
        ck_assert_int_eq(rr_estimator_push(&tr, &s, (rr_time_us)i * 1000000), RR_OK);
    }
    ck_assert_int_eq(rr_estimator_get(&ig, &a), RR_OK);
    ck_assert_int_eq(rr_estimator_get(&tr, &b), RR_OK);
    ck_assert_uint_ge(rr_igmsrt_changes(&tr.u.igmsrt), 1);
    ck_assert_uint_lt(b.window, 100);
    ck_assert_msg(fabs(b.value.r - after) < 0.35 * NOISE_R, "IGMSR-T %.1f m, truth %.1f m",
                  (double)b.value.r, after);
    ck_assert_msg(fabs(b.value.r - after) < fabs(a.value.r - after), "IGMSR-T %.1f m, IGMSR "
                  "%.1f m, truth %.1f m", (double)b.value.r, (double)a.value.r, after);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("estimators");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_loop_test(tc, constant_bias_converges, 0, RR_EST_KIND_COUNT);
    tcase_add_test(tc, igmsr_follows_ramp_msr_lags);
    tcase_add_test(tc, outliers_move_igmsr_less_than_ls);
    tcase_add_test(tc, window_eviction);
    tcase_add_test(tc, gross_first_sample_does_not_lock_in);
    tcase_add_test(tc, iteration_bound);
    tcase_add_loop_test(tc, rejections_leave_state_unchanged, 0, RR_EST_KIND_COUNT);
    tcase_add_test(tc, check_detects_corruption);
    tcase_add_test(tc, config_setter_and_init_errors);
    tcase_add_test(tc, trend_variant_removes_lag);
    tcase_add_test(tc, trend_variant_detects_a_step);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
