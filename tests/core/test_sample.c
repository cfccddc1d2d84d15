/* Bias samples at the paper's radar sites: both methods recover an injected
 * bias from noise-free data; the linearised method's error is
 * characterised against the exact one; every rejection path. */
#include "radreg/geometry.h"
#include "radreg/sample.h"
#include "testutil.h"

/* Paper section 5: radar 1 (registered) and radar 2 (reference). */
static const double SITE_J[3] = {10, 10, 4};
static const double SITE_REF[3] = {45, 45, 5};

/* Measurements of a target at P by both radars, radar j biased by b_j and
 * the reference by b_ref, no noise. */
static void measure(const rr_vec3 *target, const rr_sph *b_j, const rr_sph *b_ref,
                    rr_sph *m_j, rr_sph *m_ref)
{
    const rr_vec3 sj = vec3(SITE_J[0], SITE_J[1], SITE_J[2]);
    const rr_vec3 sr = vec3(SITE_REF[0], SITE_REF[1], SITE_REF[2]);
    ck_assert_int_eq(rr_enu_to_sph(&sj, target, m_j), RR_OK);
    ck_assert_int_eq(rr_enu_to_sph(&sr, target, m_ref), RR_OK);
    m_j->r += b_j->r;
    m_j->az += b_j->az;
    m_j->el += b_j->el;
    m_ref->r += b_ref->r;
    m_ref->az += b_ref->az;
    m_ref->el += b_ref->el;
}

static rr_status sample_of(rr_sample_method method, const rr_sph *m_j, const rr_sph *m_ref,
                           rr_sph *d)
{
    const rr_vec3 sj = vec3(SITE_J[0], SITE_J[1], SITE_J[2]);
    const rr_vec3 sr = vec3(SITE_REF[0], SITE_REF[1], SITE_REF[2]);
    rr_sample_config cfg;
    rr_sample_config_default(&cfg);
    cfg.method = method;
    return rr_bias_sample(&cfg, &sj, m_j, &sr, m_ref, d);
}

/* Targets of the paper's geometry: 1000 m height, 3 to 60 km, all around. */
static rr_vec3 target_at(test_rng *g)
{
    const double ground = 3000 + 57000 * rng_uniform(g), az = 6.283185 * rng_uniform(g);
    return vec3(ground * sin(az), ground * cos(az), 1000);
}

static double rel_err(const rr_sph *d, const rr_sph *b)
{
    const double er = fabs(d->r - b->r) / fabs(b->r);
    const double ea = fabs(d->az - b->az) / fabs(b->az);
    const double ee = fabs(d->el - b->el) / fabs(b->el);
    return fmax(er, fmax(ea, ee));
}

START_TEST(exact_recovers_bias)
{
    /* With an unbiased reference the exact method is exact. */
    test_rng g = {1};
    const rr_sph zero = sph(0, 0, 0);
    int i;
    for (i = 0; i < 500; ++i) {
        const rr_vec3 p = target_at(&g);
        const rr_sph b = sph(200 + 300 * rng_uniform(&g), (0.6 + 0.9 * rng_uniform(&g)) * DEG,
                             -(0.6 + 0.9 * rng_uniform(&g)) * DEG);
        rr_sph mj, mr, d;
        measure(&p, &b, &zero, &mj, &mr);
        ck_assert_int_eq(sample_of(RR_SAMPLE_EXACT, &mj, &mr, &d), RR_OK);
        ck_assert_msg(rel_err(&d, &b) < TOL(1e-6, 2e-2), "exact relative error %g",
                      rel_err(&d, &b));
    }
}
END_TEST

START_TEST(exact_lands_on_reference)
{
    /* Both radars biased: the exact sample is the correction that puts radar
     * j's plot on the reference radar's point, and approximates
     * b_j - b_ref up to the baseline parallax of b_ref. */
    test_rng g = {2};
    int i;
    if (RR_REAL_IS_FLOAT) {
        return; /* the parallax term is below float resolution */
    }
    for (i = 0; i < 300; ++i) {
        const rr_vec3 p = target_at(&g);
        const rr_sph bj = sph(400, 1.2 * DEG, -0.9 * DEG), br = sph(-100, -0.3 * DEG, 0.4 * DEG);
        const rr_sph rel = sph(bj.r - br.r, bj.az - br.az, bj.el - br.el);
        const rr_vec3 sj = vec3(SITE_J[0], SITE_J[1], SITE_J[2]);
        const rr_vec3 sr = vec3(SITE_REF[0], SITE_REF[1], SITE_REF[2]);
        rr_sph mj, mr, d, corrected;
        rr_vec3 pj, pr;
        measure(&p, &bj, &br, &mj, &mr);
        ck_assert_int_eq(sample_of(RR_SAMPLE_EXACT, &mj, &mr, &d), RR_OK);
        corrected = sph(mj.r - d.r, mj.az - d.az, mj.el - d.el);
        ck_assert_int_eq(rr_sph_to_enu(&sj, &corrected, &pj), RR_OK);
        ck_assert_int_eq(rr_sph_to_enu(&sr, &mr, &pr), RR_OK);
        ck_close(pj.x, pr.x, 1e-6);
        ck_close(pj.y, pr.y, 1e-6);
        ck_close(pj.z, pr.z, 1e-6);
        /* parallax: 50 m of baseline over >= 3 km, times |b_ref| */
        ck_assert_msg(rel_err(&d, &rel) < 2e-2, "relative error %g", rel_err(&d, &rel));
    }
}
END_TEST

START_TEST(linearised_error_characterised)
{
    /* The linearised method drops second-order terms: its error relative to
     * the bias is of the order of the bias itself, |b_angle| (radians) +
     * |b_r| / r, so it falls linearly with the bias and reaches 1e-6
     * relative once the bias is small enough. The exact method has no such
     * term. `ratio` is the error over that first-order scale. */
    test_rng g = {3};
    const rr_sph zero = sph(0, 0, 0);
    const double scales[3] = {1.0, 0.5, 1e-4};
    double worst_ratio[3] = {0, 0, 0}, worst_rel[3] = {0, 0, 0};
    int i, k;
    for (i = 0; i < 400; ++i) {
        const rr_vec3 p = target_at(&g);
        const rr_sph b0 = sph(300, 1.0 * DEG, 0.8 * DEG);
        for (k = 0; k < 3; ++k) {
            const rr_sph b = sph(b0.r * scales[k], b0.az * scales[k], b0.el * scales[k]);
            rr_sph mj, mr, dl, de;
            double scale;
            measure(&p, &b, &zero, &mj, &mr);
            ck_assert_int_eq(sample_of(RR_SAMPLE_LINEARISED, &mj, &mr, &dl), RR_OK);
            ck_assert_int_eq(sample_of(RR_SAMPLE_EXACT, &mj, &mr, &de), RR_OK);
            scale = fabs((double)b.az) + fabs((double)b.el) + fabs((double)b.r) / (double)mj.r;
            worst_ratio[k] = fmax(worst_ratio[k], rel_err(&dl, &b) / scale);
            worst_rel[k] = fmax(worst_rel[k], rel_err(&dl, &b));
            if (!RR_REAL_IS_FLOAT) {
                ck_assert(rel_err(&de, &b) < 1e-6);
            }
        }
    }
    /* First order: the error is within a small multiple of the scale, and
     * really there (not exact by accident). */
    ck_assert_msg(worst_ratio[0] < 2.0, "linearised error / first-order scale %g", worst_ratio[0]);
    ck_assert_msg(worst_rel[0] > 1e-3, "linearised error %g implausibly small", worst_rel[0]);
    if (!RR_REAL_IS_FLOAT) {
        /* halving the bias halves the relative error */
        ck_assert_msg(worst_rel[1] / worst_rel[0] > 0.4 && worst_rel[1] / worst_rel[0] < 0.6,
                      "ratio %g", worst_rel[1] / worst_rel[0]);
        ck_assert_msg(worst_rel[2] < 1e-5, "small-bias relative error %g", worst_rel[2]);
    }
}
END_TEST

START_TEST(rejections)
{
    const rr_vec3 sj = vec3(SITE_J[0], SITE_J[1], SITE_J[2]);
    const rr_vec3 sr = vec3(SITE_REF[0], SITE_REF[1], SITE_REF[2]);
    const rr_sph keep = sph(1, 2, 3);
    rr_sample_config cfg;
    rr_sph mj = sph(20000, 1.0, 0.05), mr = sph(20000, 1.0, 0.05), d = keep, bad;
    rr_vec3 far;
    int method;
    rr_sample_config_default(&cfg);
    ck_assert_int_eq(rr_sample_config_check(&cfg), RR_OK);
    for (method = 0; method < 2; ++method) {
        cfg.method = (rr_sample_method)method;
        ck_assert_int_eq(rr_bias_sample(NULL, &sj, &mj, &sr, &mr, &d), RR_E_ARG);
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &mj, &sr, &mr, NULL), RR_E_ARG);
        ck_assert_int_eq(rr_bias_sample(&cfg, NULL, &mj, &sr, &mr, &d), RR_E_ARG);
        bad = mj;
        bad.r = NAN;
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &bad, &sr, &mr, &d), RR_E_NONFINITE);
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &mj, &sr, &bad, &d), RR_E_NONFINITE);
        bad = mj;
        bad.r = 0;
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &bad, &sr, &mr, &d), RR_E_RANGE);
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &mj, &sr, &bad, &d), RR_E_RANGE);
        bad = mj;
        bad.el = 2.0;
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &bad, &sr, &mr, &d), RR_E_ARG);
        bad.el = (rr_real)(88 * DEG); /* zenith */
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &bad, &sr, &mr, &d), RR_E_ILLCOND);
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &mj, &sr, &bad, &d), RR_E_ILLCOND);
        bad = mr;
        bad.r += 5000; /* 5 km apart: beyond the 2 km plausibility bound */
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &mj, &sr, &bad, &d), RR_E_IMPLAUSIBLE);
        bad = mr;
        bad.az += (rr_real)(6 * DEG);
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &mj, &sr, &bad, &d), RR_E_IMPLAUSIBLE);
        /* bound switched off on the axis: accepted */
        cfg.max_abs.az = 0;
        ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &mj, &sr, &bad, &d), RR_OK);
        rr_sample_config_default(&cfg);
        cfg.method = (rr_sample_method)method;
        d = keep;
        /* reference point exactly overhead radar j: exact method's az undefined */
        far = vec3(SITE_J[0], SITE_J[1], 9000);
        if (method == RR_SAMPLE_EXACT) {
            ck_assert_int_eq(rr_bias_sample_point(&cfg, &sj, &mj, &far, &d), RR_E_ILLCOND);
        }
        ck_assert(d.r == keep.r && d.az == keep.az && d.el == keep.el);
    }
    cfg.method = (rr_sample_method)7;
    ck_assert_int_eq(rr_sample_config_check(&cfg), RR_E_CONFIG);
    ck_assert_int_eq(rr_bias_sample(&cfg, &sj, &mj, &sr, &mr, &d), RR_E_CONFIG);
    rr_sample_config_default(&cfg);
    cfg.min_cos_el = 0;
    ck_assert_int_eq(rr_sample_config_check(&cfg), RR_E_CONFIG);
    cfg.min_cos_el = (rr_real)0.1;
    cfg.max_abs.r = NAN;
    ck_assert_int_eq(rr_sample_config_check(&cfg), RR_E_CONFIG);
}
END_TEST

START_TEST(azimuth_wraps_across_north)
{
    /* Target just east of north for radar j, bias pushes it across 0. */
    const rr_sph zero = sph(0, 0, 0);
    const rr_sph b = sph(0, -1.0 * DEG, 0);
    const rr_vec3 p = vec3(100, 20000, 1000);
    rr_sph mj, mr, d;
    int method;
    measure(&p, &b, &zero, &mj, &mr);
    mj.az = rr_wrap_2pi(mj.az); /* as a radar would report it */
    ck_assert(mj.az > 6.0);
    for (method = 0; method < 2; ++method) {
        ck_assert_int_eq(sample_of((rr_sample_method)method, &mj, &mr, &d), RR_OK);
        ck_close(d.az, b.az, TOL(2e-4, 1e-3) * fabs(b.az) + 1e-9);
    }
}
END_TEST

int main(void)
{
    Suite *s = suite_create("sample");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, exact_recovers_bias);
    tcase_add_test(tc, exact_lands_on_reference);
    tcase_add_test(tc, linearised_error_characterised);
    tcase_add_test(tc, rejections);
    tcase_add_test(tc, azimuth_wraps_across_north);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
