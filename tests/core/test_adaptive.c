/* CVKF and IGMSR-A: what each must do that the level estimators cannot.
 * CVKF follows a ramp without the lag of the random-walk KF, ignores a gross
 * outlier through its gate and restarts after a step beyond the gate.
 * IGMSR-A settles in its long-memory mode on a constant bias (beating the
 * 128-sample IGMSR there), switches to a trend mode on a ramp (beating
 * IGMSR's lag), re-acquires a large step within a few samples and a small
 * one through its change detector, is not moved by a gross outlier, reports
 * its mode through the generic interface, and refuses bad configurations
 * and corrupted states. */
#include <stdlib.h>

#include "radreg/estimator.h"
#include "testutil.h"

static const double NOISE_R = 141.42, NOISE_A = 0.4243 * DEG;
static rr_estimator est, other, copy;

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

static rr_sph noisy(test_rng *g, const rr_sph *truth)
{
    /* one draw per statement: the order of a call's arguments is
     * unspecified (gcc and clang differ), the noise must not be; drawn in
     * the order gcc used when the checks were written (elevation first) */
    const double nel = rng_normal(g);
    const double naz = rng_normal(g);
    const double nr = rng_normal(g);
    return sph(truth->r + NOISE_R * nr, truth->az + NOISE_A * naz, truth->el + NOISE_A * nel);
}

static rr_time_us sec(int i)
{
    return (rr_time_us)i * 1000000;
}

/* Mean range error (estimate - truth) and its RMS over samples from..to-1 of
 * a ramp 200 + rate * i m (1 sample per second). */
static void run_ramp(rr_estimator *e, uint64_t seed, double rate, int n, int from, double *mean,
                     double *rms)
{
    test_rng g = {seed};
    rr_estimate out;
    double s = 0, s2 = 0;
    int i;
    for (i = 0; i < n; ++i) {
        const rr_sph truth = sph(200 + rate * i, 1.0 * DEG, 0.8 * DEG);
        const rr_sph y = noisy(&g, &truth);
        ck_assert_int_eq(rr_estimator_push(e, &y, sec(i)), RR_OK);
        ck_assert_int_eq(rr_estimator_get(e, &out), RR_OK);
        if (i >= from) {
            const double d = (double)out.value.r - truth.r;
            s += d;
            s2 += d * d;
        }
    }
    *mean = s / (n - from);
    *rms = sqrt(s2 / (n - from));
}

START_TEST(cvkf_follows_ramp_kf_lags)
{
    double m_cv, r_cv, m_kf, r_kf;
    rr_sph rate;
    init_kind(&est, RR_EST_CVKF);
    init_kind(&other, RR_EST_KF);
    run_ramp(&est, 3, 0.5, 3000, 1500, &m_cv, &r_cv);
    run_ramp(&other, 3, 0.5, 3000, 1500, &m_kf, &r_kf);
    ck_assert_msg(m_kf < -10, "KF lag %.1f m: a random walk model lags a ramp", m_kf);
    ck_assert_msg(fabs(m_cv) < 0.3 * fabs(m_kf), "CVKF mean error %.1f m, KF %.1f m", m_cv, m_kf);
    ck_assert_msg(r_cv < r_kf, "CVKF RMS %.1f m, KF %.1f m", r_cv, r_kf);
    ck_assert_int_eq(rr_cvkf_rate(&est.u.cvkf, &rate), RR_OK);
    ck_close(rate.r, 0.5, 0.15);
    ck_assert_int_eq(rr_estimator_check(&est), RR_OK);
}
END_TEST

START_TEST(cvkf_gate_and_restart)
{
    /* 500 samples on a constant bias, one sample 40 sigma off: it is gated
     * (the estimate does not move by more than its prediction step); then a
     * step of 30 sigma: after gate_reset samples the filter restarts on it. */
    test_rng g = {7};
    const rr_sph a = sph(300, 1.0 * DEG, 0.5 * DEG), b = sph(300 + 30 * NOISE_R, 1.0 * DEG,
                                                            0.5 * DEG);
    rr_estimate before, after;
    rr_sph y;
    int i;
    init_kind(&est, RR_EST_CVKF);
    for (i = 0; i < 500; ++i) {
        y = noisy(&g, &a);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
    }
    ck_assert_int_eq(rr_estimator_get(&est, &before), RR_OK);
    y = sph(a.r + 40 * NOISE_R, a.az - 40 * NOISE_A, a.el);
    ck_assert_int_eq(rr_estimator_push(&est, &y, sec(500)), RR_OK);
    ck_assert_int_eq(rr_estimator_get(&est, &after), RR_OK);
    ck_assert_uint_eq(est.u.cvkf.gated, 1);
    ck_assert_msg(fabs(after.value.r - before.value.r) < 0.05 * NOISE_R, "moved %.1f m",
                  (double)(after.value.r - before.value.r));
    ck_assert_uint_eq(after.count, 501);
    for (i = 501; i < 501 + (int)RR_CVKF_DEFAULT_GATE_RESET + 20; ++i) {
        y = noisy(&g, &b);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
    }
    ck_assert_int_eq(rr_estimator_get(&est, &after), RR_OK);
    ck_assert_uint_eq(est.u.cvkf.restarts, 1);
    ck_assert_msg(fabs(after.value.r - b.r) < 0.5 * NOISE_R, "after the step %.1f m, truth %.1f",
                  (double)after.value.r, b.r);
    /* the outlier and 7 step samples make the 8 gated in a row: 1 + 20 used */
    ck_assert_uint_le(after.window, 22);
}
END_TEST

START_TEST(igmsra_constant_still_mode)
{
    /* 2000 s on a constant bias: IGMSR-A ends in a long-memory mode and
     * its error over the second half is below IGMSR's (window 128). */
    test_rng g1 = {11}, g2 = {11};
    const rr_sph truth = sph(350, 1.0 * DEG, 1.0 * DEG);
    rr_estimate a, b;
    double ea = 0, eb = 0;
    const char *mode;
    int i;
    init_kind(&est, RR_EST_IGMSRA);
    init_kind(&other, RR_EST_IGMSR);
    ck_assert_ptr_null(rr_estimator_mode_name(&est));
    for (i = 0; i < 2000; ++i) {
        const rr_sph y1 = noisy(&g1, &truth), y2 = noisy(&g2, &truth);
        ck_assert_int_eq(rr_estimator_push(&est, &y1, sec(i)), RR_OK);
        ck_assert_int_eq(rr_estimator_push(&other, &y2, sec(i)), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&est, &a), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&other, &b), RR_OK);
        if (i >= 1000) {
            ea += pow(a.value.r - truth.r, 2) + pow((a.value.az - truth.az) * NOISE_R / NOISE_A, 2);
            eb += pow(b.value.r - truth.r, 2) + pow((b.value.az - truth.az) * NOISE_R / NOISE_A, 2);
        }
    }
    mode = rr_estimator_mode_name(&est);
    ck_assert_ptr_nonnull(mode);
    /* a long memory: the bank's still mode, or the long-window member */
    ck_assert_msg(strcmp(mode, "still") == 0 || strcmp(mode, "long") == 0, "mode %s", mode);
    ck_assert_msg(ea < 0.5 * eb, "IGMSR-A squared error %.0f, IGMSR %.0f", ea, eb);
    ck_assert_ptr_null(rr_estimator_mode_name(&other));
    ck_assert(a.quality > 0.8);
    ck_assert_int_eq(rr_estimator_check(&est), RR_OK);
}
END_TEST

START_TEST(igmsra_ramp_trend_mode)
{
    double m_a, r_a, m_i, r_i;
    uint32_t mode;
    rr_real probs[RR_IGMSRA_MODES * 3];
    init_kind(&est, RR_EST_IGMSRA);
    init_kind(&other, RR_EST_IGMSR);
    run_ramp(&est, 5, 0.5, 3000, 1500, &m_a, &r_a);
    run_ramp(&other, 5, 0.5, 3000, 1500, &m_i, &r_i);
    ck_assert_msg(m_i < -5, "IGMSR lag %.1f m", m_i);
    ck_assert_msg(r_a < r_i, "IGMSR-A RMS %.1f m, IGMSR %.1f m", r_a, r_i);
    ck_assert_msg(fabs(m_a) < 0.8 * fabs(m_i), "IGMSR-A mean error %.1f m, IGMSR %.1f", m_a, m_i);
    ck_assert_int_eq(rr_igmsra_mode(&est.u.igmsra, &mode, probs), RR_OK);
    ck_assert_uint_lt(mode, RR_IGMSRA_MODES);
    {
        double sum = 0;
        int k;
        for (k = 0; k < RR_IGMSRA_MODES; ++k) {
            sum += (double)probs[k * 3];
        }
        ck_close(sum, 1.0, 1e-4);
    }
}
END_TEST

START_TEST(igmsra_steps)
{
    /* A 30-sigma step restarts the bank within `reacquire` samples; a
     * 2-sigma step on one axis is found by the change detector: 100 samples
     * later the estimate is on the new level. */
    test_rng g = {13};
    rr_sph truth = sph(300, 1.0 * DEG, 0.5 * DEG), y;
    rr_estimate e;
    int i;
    init_kind(&est, RR_EST_IGMSRA);
    for (i = 0; i < 600; ++i) {
        y = noisy(&g, &truth);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
    }
    truth.r += 30 * NOISE_R;
    for (; i < 610; ++i) {
        y = noisy(&g, &truth);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
    }
    ck_assert_uint_eq(rr_igmsra_restarts(&est.u.igmsra), 1);
    ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
    ck_assert_msg(fabs(e.value.r - truth.r) < 0.6 * NOISE_R, "%.1f m, truth %.1f m",
                  (double)e.value.r, truth.r);
    for (; i < 1200; ++i) {
        y = noisy(&g, &truth);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
    }
    ck_assert_uint_eq(est.u.igmsra.changes, 0);
    truth.az += 2 * NOISE_A;
    for (; i < 1300; ++i) {
        y = noisy(&g, &truth);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
    }
    ck_assert_uint_ge(est.u.igmsra.changes, 1);
    ck_assert_uint_eq(rr_igmsra_restarts(&est.u.igmsra), 1);
    ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
    ck_assert_msg(fabs(e.value.az - truth.az) < 0.3 * NOISE_A, "%.4f deg, truth %.4f deg",
                  (double)e.value.az / DEG, truth.az / DEG);
}
END_TEST

START_TEST(igmsra_outlier_does_not_move)
{
    test_rng g = {17};
    const rr_sph truth = sph(300, 1.0 * DEG, 0.5 * DEG);
    rr_estimate before, after;
    rr_sph y;
    int i;
    init_kind(&est, RR_EST_IGMSRA);
    for (i = 0; i < 800; ++i) {
        y = noisy(&g, &truth);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
    }
    ck_assert_int_eq(rr_estimator_get(&est, &before), RR_OK);
    y = sph(truth.r + 25 * NOISE_R, truth.az + 25 * NOISE_A, truth.el - 25 * NOISE_A);
    ck_assert_int_eq(rr_estimator_push(&est, &y, sec(800)), RR_OK);
    ck_assert_int_eq(rr_estimator_get(&est, &after), RR_OK);
    ck_assert_msg(fabs(after.value.r - before.value.r) < 0.02 * NOISE_R, "moved %.2f m",
                  (double)(after.value.r - before.value.r));
    ck_assert_uint_eq(rr_igmsra_restarts(&est.u.igmsra), 0);
}
END_TEST

START_TEST(config_errors_and_corruption)
{
    rr_estimator_config cfg;
    const rr_sph n = noise();
    rr_estimator_kind k;
    size_t i;
    struct {
        rr_estimator_kind kind;
        const char *key;
        double value;
    } bad[] = {
        {RR_EST_CVKF, "q_r", -1},          {RR_EST_CVKF, "noise_az", 0},
        {RR_EST_CVKF, "rate_sigma_el", 0}, {RR_EST_CVKF, "gate", -1},
        {RR_EST_IGMSRA, "memory", 1},      {RR_EST_IGMSRA, "q_level_r", 0},
        {RR_EST_IGMSRA, "q_trend_az", -1}, {RR_EST_IGMSRA, "q_fast_el", 0},
        {RR_EST_IGMSRA, "test_memory", 1}, {RR_EST_IGMSRA, "test_memory", 5000},
        {RR_EST_IGMSRA, "complexity", -1}, {RR_EST_IGMSRA, "dispersion", 0},
        {RR_EST_IGMSRA, "reseed", -1},     {RR_EST_IGMSRA, "gate", 0},
        {RR_EST_IGMSRA, "reacquire", 0},   {RR_EST_IGMSRA, "reacquire", RR_IGMSRA_MAX_REACQUIRE + 1},
        {RR_EST_IGMSRA, "bandwidth_scale", 0}, {RR_EST_IGMSRA, "change_threshold", -1},
        {RR_EST_IGMSRA, "lag", 0},         {RR_EST_IGMSRA, "lag", RR_IGMSRA_MAX_LAG + 1},
        {RR_EST_IGMSRA, "ensemble_memory", 1}, {RR_EST_IGMSRA, "ensemble_memory", 65537},
        {RR_EST_IGMSRA, "pool", -0.1},     {RR_EST_IGMSRA, "pool", 1.5},
        {RR_EST_IGMSRA, "sharpness", 0},  {RR_EST_IGMSRA, "long_window", 1},
        {RR_EST_IGMSRA, "long_window", RR_IGMSRA_MAX_LONG + 1},
    };
    for (i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        ck_assert_int_eq(rr_estimator_config_default(&cfg, bad[i].kind, &n), RR_OK);
        ck_assert_int_eq(rr_estimator_config_set(&cfg, bad[i].key, bad[i].value), RR_OK);
        memset(&est, 0xA5, sizeof est);
        memcpy(&copy, &est, sizeof est);
        ck_assert_msg(rr_estimator_init(&est, &cfg) == RR_E_CONFIG, "%s %s=%g accepted",
                      rr_estimator_name(bad[i].kind), bad[i].key, bad[i].value);
        ck_assert_int_eq(memcmp(&copy, &est, sizeof est), 0);
    }
    ck_assert_int_eq(rr_estimator_config_default(&cfg, RR_EST_CVKF, &n), RR_OK);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "gate_reset", 2.5), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "window", 5), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "q_az", 1e-12), RR_OK);
    ck_assert(cfg.u.cvkf.q.az == (rr_real)1e-12);
    ck_assert_int_eq(rr_estimator_config_default(&cfg, RR_EST_IGMSRA, &n), RR_OK);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "memory", 100.5), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "lambda", 0.9), RR_E_CONFIG);
    ck_assert_int_eq(rr_estimator_config_set(&cfg, "q_trend_r", 2e-5), RR_OK);
    ck_assert(cfg.u.igmsra.q_trend.r == (rr_real)2e-5);
    ck_assert_int_eq(rr_estimator_kind_from_name("cvkf", &k), RR_OK);
    ck_assert_int_eq(k, RR_EST_CVKF);
    ck_assert_int_eq(rr_estimator_kind_from_name("igmsr-a", &k), RR_OK);
    ck_assert_int_eq(k, RR_EST_IGMSRA);
    ck_assert_str_eq(rr_estimator_name(RR_EST_IGMSRA), "igmsr-a");
    ck_assert_str_eq(rr_igmsra_mode_name(9), "?");

    /* corrupted states are refused by check and by push */
    {
        test_rng g = {19};
        const rr_sph truth = sph(300, 0.01, 0.01);
        rr_sph y;
        int j;
        for (k = RR_EST_CVKF; k <= RR_EST_IGMSRA; k = (rr_estimator_kind)(k + 1)) {
            init_kind(&est, k);
            for (j = 0; j < 50; ++j) {
                y = noisy(&g, &truth);
                ck_assert_int_eq(rr_estimator_push(&est, &y, sec(j)), RR_OK);
            }
            ck_assert_int_eq(rr_estimator_check(&est), RR_OK);
            memcpy(&copy, &est, sizeof est);
            if (k == RR_EST_CVKF) {
                est.u.cvkf.p[1][0] = -1;
            } else {
                est.u.igmsra.prob[2][1] = (rr_real)0.9;
            }
            ck_assert_int_eq(rr_estimator_check(&est), RR_E_STATE);
            memcpy(&est, &copy, sizeof est);
#if RR_IGMSRA_ENSEMBLE
            if (k == RR_EST_IGMSRA) {
                /* the ensemble's weights, and a member's own state */
                est.u.igmsra.weight[1][2] += (rr_real)0.5;
                ck_assert_int_eq(rr_estimator_check(&est), RR_E_STATE);
                memcpy(&est, &copy, sizeof est);
                est.u.igmsra.m_cvkf.magic ^= 1u;
                ck_assert_int_eq(rr_estimator_check(&est), RR_E_STATE);
                memcpy(&est, &copy, sizeof est);
                est.u.igmsra.e_head = RR_IGMSRA_MAX_LAG;
                ck_assert_int_eq(rr_estimator_check(&est), RR_E_STATE);
                memcpy(&est, &copy, sizeof est);
                est.u.igmsra.llen = RR_IGMSRA_MAX_LONG + 1u;
                ck_assert_int_eq(rr_estimator_check(&est), RR_E_STATE);
                memcpy(&est, &copy, sizeof est);
            }
#endif
            if (k == RR_EST_CVKF) {
                est.u.cvkf.magic ^= 1u;
            } else {
                est.u.igmsra.magic ^= 1u;
            }
            ck_assert_int_eq(rr_estimator_check(&est), RR_E_STATE);
            ck_assert_int_eq(rr_estimator_push(&est, &y, sec(60)), RR_E_STATE);
            memcpy(&est, &copy, sizeof est);
            y.r = NAN;
            ck_assert_int_eq(rr_estimator_push(&est, &y, sec(60)), RR_E_NONFINITE);
            y.r = 300;
            ck_assert_int_eq(rr_estimator_push(&est, &y, sec(10)), RR_E_TIME);
            ck_assert_int_eq(memcmp(&copy, &est, sizeof est), 0);
            rr_estimator_reset(&est);
            ck_assert_int_eq(rr_estimator_check(&est), RR_OK);
            ck_assert_int_eq(rr_estimator_get(&est, &(rr_estimate){0}), RR_E_EMPTY);
        }
    }
}
END_TEST

#if RR_IGMSRA_ENSEMBLE
/* Squared range error over samples 300..2999 of a sinusoidal bias (amplitude
 * 10 sigma, period 600 s: fast for every level model) for one estimator. */
static double sinusoid_error(rr_estimator_kind kind)
{
    test_rng g = {23};
    rr_estimate e;
    double err = 0;
    int i;
    init_kind(&est, kind);
    for (i = 0; i < 3000; ++i) {
        const rr_sph truth = sph(300 + 10 * NOISE_R * sin(6.283185307179586 * i / 600.0), 1.0 * DEG,
                                 1.0 * DEG);
        const rr_sph y = noisy(&g, &truth);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&est, &e), RR_OK);
        if (i >= 300) {
            err += pow(e.value.r - truth.r, 2);
        }
    }
    return err;
}

START_TEST(igmsra_long_window_member)
{
    /* The long-window member is the mean of the newest long_window samples
     * inside the bank's gate: recomputed here from the samples pushed (across
     * two wraps of its ring), a gross outlier left out. */
    enum { N = 2600, W = 1024 };
    static rr_sph ys[N];
    test_rng g = {31};
    const rr_sph truth = sph(250, 0.8 * DEG, -0.4 * DEG);
    double mean[3] = {0, 0, 0};
    int i;
    init_kind(&est, RR_EST_IGMSRA);
    ck_assert_uint_eq(est.u.igmsra.cfg.long_window, W);
    for (i = 0; i < N; ++i) {
        /* half the configured noise: no ordinary sample leaves the gate */
        const double nel = rng_normal(&g), naz = rng_normal(&g), nr = rng_normal(&g);
        ys[i] = sph(truth.r + 0.5 * NOISE_R * nr, truth.az + 0.5 * NOISE_A * naz,
                    truth.el + 0.5 * NOISE_A * nel);
        if (i == N - 10) {
            ys[i] = sph(truth.r + 40 * NOISE_R, truth.az, truth.el); /* outside the gate */
        }
        ck_assert_int_eq(rr_estimator_push(&est, &ys[i], sec(i)), RR_OK);
    }
    /* the newest W samples inside the gate: the outlier out, one older in */
    for (i = N - W - 1; i < N; ++i) {
        if (i != N - 10) {
            mean[0] += ys[i].r / W;
            mean[1] += ys[i].az / W;
            mean[2] += ys[i].el / W;
        }
    }
    ck_assert_uint_eq(est.u.igmsra.llen, W);
    {
        /* rounding of the running sums: 1e-9 sigma in double; in a float
         * build 1e-5 of the value (1024 float additions; the outlier left in
         * would move the range by 40 sigma / 1024, 5.5 m) */
        const double rel = RR_REAL_IS_FLOAT ? 1e-5 : 0.0;
        ck_close(est.u.igmsra.mvalue[5].r, mean[0], 1e-9 * NOISE_R + rel * fabs(mean[0]));
        ck_close(est.u.igmsra.mvalue[5].az, mean[1], 1e-9 * NOISE_A + rel * fabs(mean[1]));
        ck_close(est.u.igmsra.mvalue[5].el, mean[2], 1e-9 * NOISE_A + rel * fabs(mean[2]));
    }
    ck_assert_str_eq(rr_igmsra_mode_name(RR_IGMSRA_LONG), "long");
}
END_TEST

START_TEST(igmsra_ensemble_lagged_scoring)
{
    /* The bank alone speaks until the members have been scored once; the
     * weights are a distribution per axis; and on a bias that moves faster
     * than the level models follow, the ensemble is as good as its best
     * member run alone (within 10 %), far better than its worst. */
    test_rng g = {29};
    const rr_sph truth = sph(300, 0.5 * DEG, 0.5 * DEG);
    rr_real w[RR_IGMSRA_MEMBERS * 3];
    const rr_estimator_kind members[] = {RR_EST_IGMSR, RR_EST_IGMSRT, RR_EST_CVKF, RR_EST_KF};
    double ea, best = 1e300, worst = 0;
    int i, m, d;
    init_kind(&est, RR_EST_IGMSRA);
    ck_assert_int_eq(rr_igmsra_weights(&est.u.igmsra, w), RR_E_EMPTY);
    ck_assert_int_eq(rr_igmsra_weights(NULL, w), RR_E_ARG);
    for (i = 0; i < 200; ++i) {
        const rr_sph y = noisy(&g, &truth);
        ck_assert_int_eq(rr_estimator_push(&est, &y, sec(i)), RR_OK);
        ck_assert_int_eq(rr_igmsra_weights(&est.u.igmsra, w), RR_OK);
        for (d = 0; d < 3; ++d) {
            double sum = 0;
            for (m = 0; m < RR_IGMSRA_MEMBERS; ++m) {
                sum += (double)w[m * 3 + d];
            }
            ck_close(sum, 1.0, 1e-6);
            if (i < 7) {
                ck_assert_msg(w[d] == (rr_real)1, "sample %d: the bank's weight %g", i,
                              (double)w[d]);
            }
        }
    }
    ck_assert_msg(w[0] < (rr_real)1, "the other members never weighed");
    for (m = 0; m < 4; ++m) {
        const double e = sinusoid_error(members[m]);
        best = (e < best) ? e : best;
        worst = (e > worst) ? e : worst;
    }
    ea = sinusoid_error(RR_EST_IGMSRA);
    ck_assert_msg(ea < 1.1 * best && ea < 0.5 * worst, "IGMSR-A %.0f m^2, members %.0f .. %.0f",
                  ea, best, worst);
}
END_TEST
#endif

int main(void)
{
    Suite *s = suite_create("adaptive");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, cvkf_follows_ramp_kf_lags);
    tcase_add_test(tc, cvkf_gate_and_restart);
    tcase_add_test(tc, igmsra_constant_still_mode);
    tcase_add_test(tc, igmsra_ramp_trend_mode);
    tcase_add_test(tc, igmsra_steps);
    tcase_add_test(tc, igmsra_outlier_does_not_move);
    tcase_add_test(tc, config_errors_and_corruption);
#if RR_IGMSRA_ENSEMBLE
    tcase_add_test(tc, igmsra_ensemble_lagged_scoring);
    tcase_add_test(tc, igmsra_long_window_member);
#endif
    suite_add_tcase(s, tc);
    return run_suite(s);
}
