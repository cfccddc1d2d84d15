/* The extended platform model (radreg/platform.h): the sensitivity against
 * finite differences, exactness of the corrected sample, joint estimation of
 * site offset, tilt and clock offset with IGMSR as the primary estimator,
 * the observability guard on a geometry that hides a component, outliers
 * kept out of the long memory, configuration errors, and the pairing
 * engine's hook. */
#include "radreg/estimator.h"
#include "radreg/geometry.h"
#include "radreg/pairing.h"
#include "radreg/platform.h"
#include "testutil.h"

/* ---- an independent (double) implementation of the measurement model ---- */

typedef struct truth {
    double ds[3];   /* site offset, m */
    double pitch;   /* rad */
    double roll;    /* rad */
    double tau;     /* s */
    double b[3];    /* relative bias (m, rad, rad) */
} truth;

/* Antenna coordinates R^T w, R = Rx(pitch) Ry(roll). */
static void antenna(double pitch, double roll, const double w[3], double a[3])
{
    /* Rx^T w first (the inverse of R applies Rx^T, then Ry^T). */
    const double cp = cos(pitch), sp = sin(pitch), cq = cos(roll), sq = sin(roll);
    const double u0 = w[0], u1 = cp * w[1] + sp * w[2], u2 = -sp * w[1] + cp * w[2];
    a[0] = cq * u0 - sq * u2;
    a[1] = u1;
    a[2] = sq * u0 + cq * u2;
}

static void sph_of(const double a[3], double m[3])
{
    const double rho = hypot(a[0], a[1]);
    m[0] = hypot(rho, a[2]);
    m[1] = atan2(a[0], a[1]);
    if (m[1] < 0) {
        m[1] += 2 * 3.14159265358979323846;
    }
    m[2] = atan2(a[2], rho);
}

/* Radar j at nominal site s measures the target at true position p (the
 * stamp is the true time + tau; the caller evaluates p at the true time). */
static rr_sph measure(const truth *th, const double s[3], const double p[3], test_rng *g,
                      const double sigma[3])
{
    double w[3], a[3], m[3];
    int k;
    for (k = 0; k < 3; ++k) {
        w[k] = p[k] - s[k] - th->ds[k];
    }
    antenna(th->pitch, th->roll, w, a);
    sph_of(a, m);
    for (k = 0; k < 3; ++k) {
        m[k] += th->b[k] + (g != NULL ? sigma[k] * rng_normal(g) : 0.0);
    }
    return sph(m[0], m[1], m[2]);
}

static rr_platform_params params_of(const truth *th)
{
    rr_platform_params p;
    p.site_offset = vec3(th->ds[0], th->ds[1], th->ds[2]);
    p.pitch = (rr_real)th->pitch;
    p.roll = (rr_real)th->roll;
    p.clock = (rr_real)th->tau;
    return p;
}

static double param(const rr_platform_params *p, int i)
{
    switch (i) {
    case 0: return p->site_offset.x;
    case 1: return p->site_offset.y;
    case 2: return p->site_offset.z;
    case 3: return p->pitch;
    case 4: return p->roll;
    default: return p->clock;
    }
}

static void set_param(rr_platform_params *p, int i, double v)
{
    switch (i) {
    case 0: p->site_offset.x = (rr_real)v; break;
    case 1: p->site_offset.y = (rr_real)v; break;
    case 2: p->site_offset.z = (rr_real)v; break;
    case 3: p->pitch = (rr_real)v; break;
    case 4: p->roll = (rr_real)v; break;
    default: p->clock = (rr_real)v; break;
    }
}

static const double SITE[3] = {10, 10, 4};

/* A target at range 5..60 km, all around, 200..6000 m high, moving at up
 * to 300 m/s in any direction. */
static rr_platform_geom random_geom(test_rng *g)
{
    rr_platform_geom geo;
    const double ground = 5000 + 55000 * rng_uniform(g), az = 6.2831853 * rng_uniform(g);
    const double h = 200 + 5800 * rng_uniform(g), hd = 6.2831853 * rng_uniform(g);
    const double v = 300 * rng_uniform(g);
    double p[3], m[3], w[3];
    int k;
    p[0] = ground * sin(az);
    p[1] = ground * cos(az);
    p[2] = h;
    for (k = 0; k < 3; ++k) {
        w[k] = p[k] - SITE[k];
    }
    sph_of(w, m);
    geo.site = vec3(SITE[0], SITE[1], SITE[2]);
    geo.ref = vec3(p[0], p[1], p[2]);
    geo.vel = vec3(v * sin(hd), v * cos(hd), 20 * (rng_uniform(g) - 0.5));
    geo.clock_sens_var = 0;
    /* a measurement with some bias in it: the sensitivity does not depend on m */
    geo.m = sph(m[0] + 300, m[1] + 0.01, m[2] + 0.01);
    return geo;
}

START_TEST(sensitivity_matches_finite_differences)
{
    /* H = dg/dtheta, g = m - d: central differences of d at a random theta. */
    static const double step[6] = {1.0, 1.0, 1.0, 1e-4, 1e-4, 1e-3};
    static const double stepf[6] = {20.0, 20.0, 20.0, 2e-3, 2e-3, 0.3};
    test_rng g = {11};
    int n, i, k;
    for (n = 0; n < 300; ++n) {
        const rr_platform_geom geo = random_geom(&g);
        rr_platform_params th;
        rr_real sens[3][RR_PLATFORM_NPARAM];
        rr_sph d;
        th.site_offset = vec3(400 * (rng_uniform(&g) - 0.5), 400 * (rng_uniform(&g) - 0.5),
                              200 * (rng_uniform(&g) - 0.5));
        th.pitch = (rr_real)((rng_uniform(&g) - 0.5) * DEG);
        th.roll = (rr_real)((rng_uniform(&g) - 0.5) * DEG);
        th.clock = (rr_real)(rng_uniform(&g) - 0.5);
        ck_assert_int_eq(rr_platform_model(&geo, &th, (rr_real)0.0872, &d, sens), RR_OK);
        for (i = 0; i < RR_PLATFORM_NPARAM; ++i) {
            const double hstep = RR_REAL_IS_FLOAT ? stepf[i] : step[i];
            rr_platform_params tp = th, tm = th;
            rr_sph dp, dm;
            double fd[3], an[3], scale[3];
            set_param(&tp, i, param(&th, i) + hstep);
            set_param(&tm, i, param(&th, i) - hstep);
            ck_assert_int_eq(rr_platform_model(&geo, &tp, (rr_real)0.0872, &dp, NULL), RR_OK);
            ck_assert_int_eq(rr_platform_model(&geo, &tm, (rr_real)0.0872, &dm, NULL), RR_OK);
            fd[0] = -((double)dp.r - (double)dm.r) / (2 * hstep);
            fd[1] = -(double)rr_wrap_pi(dp.az - dm.az) / (2 * hstep);
            fd[2] = -((double)dp.el - (double)dm.el) / (2 * hstep);
            an[0] = sens[0][i];
            an[1] = sens[1][i];
            an[2] = sens[2][i];
            /* scale of a column: its largest entry in that row's units, seen
             * at the target's range (so angle rows compare as lengths) */
            scale[0] = 1.0;
            scale[1] = scale[2] = 1.0 / (double)geo.m.r;
            for (k = 0; k < 3; ++k) {
                const double col = fabs(an[0]) / scale[0] + fabs(an[1]) / scale[1] +
                                   fabs(an[2]) / scale[2];
                ck_assert_msg(fabs(fd[k] - an[k]) / scale[k] <= TOL(1e-6, 3e-2) * col +
                                  TOL(1e-9, 1e-3),
                              "param %d axis %d: analytic %.9g, finite difference %.9g", i, k,
                              an[k], fd[k]);
            }
        }
    }
}
END_TEST

START_TEST(tilt_sensitivity_closed_form)
{
    /* At zero tilt: d el / d pitch = -cos az, d el / d roll = sin az,
     * d az / d pitch = -tan el sin az, d az / d roll = -tan el cos az, no
     * range effect; d / d site = -J (range row -e_r). */
    test_rng g = {12};
    int n;
    for (n = 0; n < 200; ++n) {
        const rr_platform_geom geo = random_geom(&g);
        rr_real sens[3][RR_PLATFORM_NPARAM];
        rr_sph d, ref_in_j;
        double az, el;
        ck_assert_int_eq(rr_platform_model(&geo, NULL, (rr_real)0.0872, &d, sens), RR_OK);
        ck_assert_int_eq(rr_enu_to_sph(&geo.site, &geo.ref, &ref_in_j), RR_OK);
        az = ref_in_j.az;
        el = ref_in_j.el;
        ck_close(sens[2][RR_PLATFORM_PITCH], -cos(az), TOL(1e-9, 1e-4));
        ck_close(sens[2][RR_PLATFORM_ROLL], sin(az), TOL(1e-9, 1e-4));
        ck_close(sens[1][RR_PLATFORM_PITCH], -tan(el) * sin(az), TOL(1e-9, 1e-4));
        ck_close(sens[1][RR_PLATFORM_ROLL], -tan(el) * cos(az), TOL(1e-9, 1e-4));
        ck_close(sens[0][RR_PLATFORM_PITCH], 0.0, TOL(1e-6, 2e-2));
        ck_close(sens[0][RR_PLATFORM_SITE_X], -sin(az) * cos(el), TOL(1e-9, 1e-5));
        ck_close(sens[0][RR_PLATFORM_SITE_Y], -cos(az) * cos(el), TOL(1e-9, 1e-5));
        ck_close(sens[0][RR_PLATFORM_SITE_Z], -sin(el), TOL(1e-9, 1e-5));
        /* clock: -J v, range row -e_r . v */
        ck_close(sens[0][RR_PLATFORM_CLOCK_S],
                 -(sin(az) * cos(el) * geo.vel.x + cos(az) * cos(el) * geo.vel.y +
                   sin(el) * geo.vel.z),
                 TOL(1e-7, 1e-3));
    }
}
END_TEST

START_TEST(corrected_sample_is_exact)
{
    /* Noise-free data made with the true parameters: d(theta_true) = b
     * exactly (no linearisation), while d(0) is off by about H theta. */
    test_rng g = {13};
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    const rr_platform_params tp = params_of(&th);
    int n;
    for (n = 0; n < 300; ++n) {
        rr_platform_geom geo = random_geom(&g);
        double p_true[3];
        rr_sph d, d0;
        rr_real sens[3][RR_PLATFORM_NPARAM];
        double lin[3];
        int k, i;
        /* the target at the true measurement time = the stamp - tau */
        p_true[0] = geo.ref.x - geo.vel.x * th.tau;
        p_true[1] = geo.ref.y - geo.vel.y * th.tau;
        p_true[2] = geo.ref.z - geo.vel.z * th.tau;
        geo.m = measure(&th, SITE, p_true, NULL, NULL);
        ck_assert_int_eq(rr_platform_model(&geo, &tp, (rr_real)0.0872, &d, NULL), RR_OK);
        ck_close(d.r, th.b[0], TOL(1e-6, 0.1));
        ck_close(d.az, th.b[1], TOL(1e-10, 5e-6));
        ck_close(d.el, th.b[2], TOL(1e-10, 5e-6));
        ck_assert_int_eq(rr_platform_model(&geo, NULL, (rr_real)0.0872, &d0, sens), RR_OK);
        for (k = 0; k < 3; ++k) {
            lin[k] = th.b[k];
            for (i = 0; i < RR_PLATFORM_NPARAM; ++i) {
                lin[k] += sens[k][i] * param(&tp, i);
            }
        }
        /* first order: the error is second order in theta (ds / r)^2 */
        {
            const double q = 300.0 / (double)geo.m.r;
            ck_assert_msg(fabs(d0.r - lin[0]) < 2 * q * 300 + 2, "range %g vs %g", d0.r,
                          lin[0]);
            ck_assert_msg(fabs(d0.az - lin[1]) < 3 * q * q + 1e-4, "az %g vs %g", d0.az, lin[1]);
            ck_assert_msg(fabs(d0.el - lin[2]) < 3 * q * q + 1e-4, "el %g vs %g", d0.el, lin[2]);
        }
    }
}
END_TEST

/* ---- joint estimation with IGMSR as primary ------------------------------ */

typedef struct run_result {
    rr_platform_estimate pe;
    rr_estimate be;
    double mean_b[3]; /* the primary's estimate averaged over the last third */
    int n_mean;
    double clock_info, clock_noise, clock_removed; /* the errors-in-variables sums */
} run_result;

/* Targets on circles round the ship (kind 0) or one target flying radially
 * out and back along north (kind 1); one sample a second; noise of the
 * default sample noise; `outliers` of the samples get gross errors. */
/* clock_sens_var (radreg/platform.h) for a velocity error of vel_sigma m/s
 * on each ENU component, from this file's own model by central differences. */
static double clock_sens_var_of(const double p[3], double vel_sigma, const double sigma[3])
{
    const truth nominal = {{0, 0, 0}, 0, 0, 0, {0, 0, 0}};
    double out = 0;
    int a, k;
    for (a = 0; a < 3; ++a) {
        double pp[3], pm[3];
        rr_sph hi, lo;
        memcpy(pp, p, sizeof pp);
        memcpy(pm, p, sizeof pm);
        pp[a] += 1.0;
        pm[a] -= 1.0;
        hi = measure(&nominal, SITE, pp, NULL, sigma);
        lo = measure(&nominal, SITE, pm, NULL, sigma);
        for (k = 0; k < 3; ++k) {
            const double dh = k == 0 ? hi.r - lo.r : k == 1 ? hi.az - lo.az : hi.el - lo.el;
            const double j = remainder(dh, 2 * 3.14159265358979323846) / 2.0;
            out += j * j * vel_sigma * vel_sigma / (sigma[k] * sigma[k]);
        }
    }
    return out;
}

/* vel_sigma > 0: the velocity handed to the model carries that much noise
 * per component, and `correct` says whether clock_sens_var tells it so;
 * sample wild_at (-1: none) states a velocity noise 1000 times larger. */
static void run_stream_v(unsigned groups, const truth *th, int kind, int n, double outliers,
                         double vel_sigma, int correct, int wild_at, run_result *res)
{
    rr_estimator_config ecfg;
    rr_estimator est;
    rr_platform_config pcfg;
    rr_platform pl;
    const double sigma[3] = {141.4, 0.4243 * DEG, 0.4243 * DEG};
    const rr_sph noise = sph(sigma[0], sigma[1], sigma[2]);
    test_rng g = {21};
    int i;
    memset(res, 0, sizeof *res);
    ck_assert_int_eq(rr_estimator_config_default(&ecfg, RR_EST_IGMSR, &noise), RR_OK);
    ck_assert_int_eq(rr_estimator_init(&est, &ecfg), RR_OK);
    rr_platform_config_default(&pcfg, &noise);
    pcfg.groups = groups;
    ck_assert_int_eq(rr_platform_init(&pl, &pcfg), RR_OK);
    for (i = 0; i < n; ++i) {
        const double t = (double)i;
        double p[3], v[3], p_true[3];
        rr_platform_geom geo;
        rr_sph d;
        rr_estimate cur;
        rr_status st;
        int k;
        if (kind == 0) {
            const int tg = i % 4;
            const double rad = 12000.0 + 8000.0 * tg, spd = 150.0 + 40.0 * tg;
            const double w = spd / rad * ((tg % 2) ? 1.0 : -1.0);
            const double b0 = 1.7 * tg + w * t, hgt = 1000.0 + 700.0 * tg;
            p[0] = rad * sin(b0);
            p[1] = rad * cos(b0);
            p[2] = hgt;
            v[0] = rad * w * cos(b0);
            v[1] = -rad * w * sin(b0);
            v[2] = 0;
        } else {
            /* out and back along north between 8 and 40 km, 200 m/s, 300 m high */
            const double period = 2 * 32000.0 / 200.0, ph = fmod(t, period);
            const double out = ph < period / 2;
            p[0] = 27.5;
            p[1] = out ? 8000.0 + 200.0 * ph : 40000.0 - 200.0 * (ph - period / 2);
            p[2] = 300.0;
            v[0] = 0;
            v[1] = out ? 200.0 : -200.0;
            v[2] = 0;
        }
        for (k = 0; k < 3; ++k) {
            p_true[k] = p[k] - v[k] * th->tau;
        }
        geo.site = vec3(SITE[0], SITE[1], SITE[2]);
        geo.ref = vec3(p[0], p[1], p[2]);
        geo.vel = vec3(v[0], v[1], v[2]);
        geo.clock_sens_var = 0;
        geo.m = measure(th, SITE, p_true, &g, sigma);
        if (vel_sigma > 0) {
            const double stated = (i == wild_at) ? 1000 * vel_sigma : vel_sigma;
            geo.vel = vec3(v[0] + vel_sigma * rng_normal(&g), v[1] + vel_sigma * rng_normal(&g),
                           v[2] + vel_sigma * rng_normal(&g));
            geo.clock_sens_var = correct ? (rr_real)clock_sens_var_of(p, stated, sigma) : 0;
        }
        if (outliers > 0 && rng_uniform(&g) < outliers) {
            geo.m.r += (rr_real)(3000 * (rng_uniform(&g) - 0.5) * 2);
            geo.m.az += (rr_real)(4 * DEG * (rng_uniform(&g) - 0.5) * 2);
        }
        ck_assert_int_eq(rr_platform_correct_sample(&pl, &geo, &d), RR_OK);
        st = rr_estimator_push(&est, &d, (rr_time_us)(t * 1e6));
        if (i >= n - n / 3 && rr_estimator_get(&est, &cur) == RR_OK) {
            res->mean_b[0] += cur.value.r;
            res->mean_b[1] += cur.value.az;
            res->mean_b[2] += cur.value.el;
            res->n_mean++;
        }
        (void)rr_platform_update(&pl, &geo, (rr_time_us)(t * 1e6),
                                 (st == RR_OK && rr_estimator_get(&est, &cur) == RR_OK &&
                                  cur.count >= 20u) ? &cur : NULL,
                                 st == RR_OK);
    }
    ck_assert_int_eq(rr_platform_get(&pl, &res->pe), RR_OK);
    ck_assert_int_eq(rr_platform_check(&pl), RR_OK);
    res->clock_info = pl.clock_info;
    res->clock_noise = pl.clock_noise;
    res->clock_removed = pl.clock_removed;
    ck_assert_int_eq(rr_estimator_get(&est, &res->be), RR_OK);
    ck_assert_int_gt(res->n_mean, 0);
    for (i = 0; i < 3; ++i) {
        res->mean_b[i] /= res->n_mean;
    }
}

static void run_stream(unsigned groups, const truth *th, int kind, int n, double outliers,
                       run_result *res)
{
    run_stream_v(groups, th, kind, n, outliers, 0.0, 0, -1, res);
}

START_TEST(joint_estimation_recovers_every_parameter)
{
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    const rr_platform_params tp = params_of(&th);
    run_result r;
    int i;
    run_stream(RR_PLATFORM_ALL, &th, 0, 3000, 0.0, &r);
    for (i = 0; i < RR_PLATFORM_NPARAM; ++i) {
        const double est = param(&r.pe.value, i), se = param(&r.pe.std_error, i);
        ck_assert_msg(r.pe.status[i] == RR_PARAM_ESTIMATED, "%s not estimated",
                      rr_platform_param_name(i));
        ck_assert_msg(fabs(est - param(&tp, i)) <= 4 * se + 1e-9,
                      "%s: %.6g, truth %.6g, se %.3g", rr_platform_param_name(i), est,
                      param(&tp, i), se);
        ck_assert_msg(se > 0, "%s: se %g", rr_platform_param_name(i), se);
    }
    /* ... and the primary estimator, on corrected samples, finds b (its
     * estimate averaged over the last third of the run: one window's value
     * has a standard error of about 5 % of b; the parameters' residual
     * errors, about one standard error each, add up to 2 %) */
    for (i = 0; i < 3; ++i) {
        ck_assert_msg(fabs(r.mean_b[i] - th.b[i]) < 0.05 * th.b[i], "b[%d] %g truth %g", i,
                      r.mean_b[i], th.b[i]);
    }
}
END_TEST

START_TEST(without_the_model_the_bias_is_wrong)
{
    /* The same stream with the model off: the plain estimate is far off on
     * at least one axis, so the test above is not passing by accident. */
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    run_result r;
    int i;
    run_stream(0u, &th, 0, 3000, 0.0, &r);
    for (i = 0; i < RR_PLATFORM_NPARAM; ++i) {
        ck_assert_int_eq(r.pe.status[i], RR_PARAM_OFF);
    }
    ck_assert_msg(fabs(r.mean_b[0] - th.b[0]) > 0.1 * th.b[0] ||
                      fabs(r.mean_b[1] - th.b[1]) > 0.1 * th.b[1] ||
                      fabs(r.mean_b[2] - th.b[2]) > 0.1 * th.b[2],
                  "plain estimate unexpectedly right: %g %g %g", r.mean_b[0], r.mean_b[1],
                  r.mean_b[2]);
}
END_TEST

START_TEST(noisy_velocity_does_not_bias_the_clock)
{
    /* A velocity with 50 m/s of noise per component (against 150 to 270 m/s
     * of target speed): told its variance, the filter finds the clock offset
     * within 4 standard errors; not told, the same samples give an estimate
     * pulled towards 0 (errors-in-variables attenuation) by more than 4 of
     * its standard errors, so this test fails if the correction is lost.
     * (The primary's kernel weight, which depends on the velocity, leaves
     * the corrected estimate a little high: docs/extended-model.md, 4.) */
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    run_result fixed, naive;
    double est, se;
    run_stream_v(RR_PLATFORM_ALL, &th, 0, 12000, 0.0, 50.0, 1, -1, &fixed);
    run_stream_v(RR_PLATFORM_ALL, &th, 0, 12000, 0.0, 50.0, 0, -1, &naive);
    ck_assert_int_eq(fixed.pe.status[RR_PLATFORM_CLOCK_S], RR_PARAM_ESTIMATED);
    est = fixed.pe.value.clock;
    se = fixed.pe.std_error.clock;
    ck_assert_msg(fabs(est - th.tau) <= 4 * se, "corrected: %.4f s, truth %.4f, se %.4f", est,
                  th.tau, se);
    est = naive.pe.value.clock;
    se = naive.pe.std_error.clock;
    ck_assert_msg(est < th.tau - 4 * se, "uncorrected: %.4f s, truth %.4f, se %.4f", est, th.tau,
                  se);
    /* the correction gives back information the data never carried */
    ck_assert(fixed.pe.std_error.clock > naive.pe.std_error.clock);
    ck_assert(fixed.clock_removed > 0.1 * fixed.clock_info);
    ck_assert(fixed.clock_removed > 0.99 * fixed.clock_noise);
    ck_assert(naive.clock_noise == 0 && naive.clock_info > 0);
}
END_TEST

START_TEST(one_wild_velocity_does_not_mark_the_clock_noisy)
{
    /* One sample of the 50 m/s stream whose stated velocity noise is 1000
     * times larger (two history entries close in time): its downdate would
     * take most of the clock's information, so it is skipped and left out of
     * the sums, and the clock is still estimated at the end, within 4
     * standard errors (counted in the sums, it alone would mark the clock's
     * column as mostly noise for the rest of the run). */
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    run_result r;
    run_stream_v(RR_PLATFORM_ALL, &th, 0, 12000, 0.0, 50.0, 1, 6000, &r);
    ck_assert(r.clock_noise < RR_PLATFORM_MAX_PHANTOM * r.clock_info);
    ck_assert_int_eq(r.pe.status[RR_PLATFORM_CLOCK_S], RR_PARAM_ESTIMATED);
    ck_assert_msg(fabs(r.pe.value.clock - th.tau) <= 4 * r.pe.std_error.clock, "%.4f s, se %.4f",
                  r.pe.value.clock, r.pe.std_error.clock);
}
END_TEST

START_TEST(velocity_noise_beyond_the_signal_stops_the_correction)
{
    /* 400 m/s of noise on a 150 to 270 m/s velocity: most of the clock
     * column is noise, and the corrected estimator would have no usable
     * variance. The correction stops at RR_PLATFORM_MAX_PHANTOM of the
     * information, and the clock offset, whose estimate is then still
     * attenuated, is reported unobservable and held at 0; the other
     * parameters are still estimated. */
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    run_result r;
    run_stream_v(RR_PLATFORM_ALL, &th, 0, 4000, 0.0, 400.0, 1, -1, &r);
    int i;
    ck_assert(r.clock_noise > RR_PLATFORM_MAX_PHANTOM * r.clock_info);
    ck_assert(r.clock_removed > 0.4 * r.clock_info);
    ck_assert(r.clock_removed <= RR_PLATFORM_MAX_PHANTOM * r.clock_info * 1.000001);
    ck_assert_int_eq(r.pe.status[RR_PLATFORM_CLOCK_S], RR_PARAM_UNOBSERVABLE);
    ck_assert(r.pe.value.clock == 0);
    for (i = 0; i < RR_PLATFORM_CLOCK_S; ++i) {
        ck_assert_msg(r.pe.status[i] == RR_PARAM_ESTIMATED, "%s not estimated",
                      rr_platform_param_name(i));
    }
}
END_TEST

/* The guard decides by group: a vertical offset that is not significant on
 * its own (|estimate| < 3 se) is applied with the horizontal components of
 * the same lever-arm error that are, because the site group's conditioned
 * chi-square is far beyond its 3-degree-of-freedom quantile. Under a rule
 * per component it would be held at 0 (RR_PARAM_ZERO). */
START_TEST(site_offset_is_significant_as_a_group)
{
    const truth th = {{-300, -300, -25}, 0, 0, 0, {300, 1.0 * DEG, 0.8 * DEG}};
    run_result r;
    double z_alone;
    int i;
    run_stream(RR_PLATFORM_SITE, &th, 0, 600, 0.0, &r);
    for (i = 0; i < 3; ++i) {
        ck_assert_msg(r.pe.status[i] == RR_PARAM_ESTIMATED, "%s: status %d",
                      rr_platform_param_name(i), r.pe.status[i]);
        ck_assert_msg(fabs(param(&r.pe.value, i) - th.ds[i]) <= 4 * param(&r.pe.std_error, i),
                      "%s: %.4g, truth %.4g, se %.3g", rr_platform_param_name(i),
                      param(&r.pe.value, i), th.ds[i], param(&r.pe.std_error, i));
    }
    /* the precondition that makes this a test of the group rule */
    z_alone = fabs(param(&r.pe.value, 2)) / param(&r.pe.std_error, 2);
    ck_assert_msg(z_alone < 3.0, "site_z is %.2f se from 0: significant alone", z_alone);
    ck_assert_msg(fabs(param(&r.pe.value, 0)) > 6 * param(&r.pe.std_error, 0),
                  "site_x not significant alone");
}
END_TEST

/* ... and a group of noise stays at 0: no platform error, every site
 * component observable, none applied. */
START_TEST(site_offset_of_noise_stays_at_zero)
{
    const truth th = {{0, 0, 0}, 0, 0, 0, {300, 1.0 * DEG, 0.8 * DEG}};
    run_result r;
    int i;
    run_stream(RR_PLATFORM_SITE, &th, 0, 3000, 0.0, &r);
    for (i = 0; i < 3; ++i) {
        ck_assert_msg(r.pe.status[i] == RR_PARAM_ZERO, "%s: status %d, %.4g se %.3g",
                      rr_platform_param_name(i), r.pe.status[i],
                      param(&r.pe.value, i), param(&r.pe.std_error, i));
    }
}
END_TEST

START_TEST(radial_geometry_hides_the_line_of_sight_offset)
{
    /* One target out and back along north: the north component of the site
     * offset only moves the range like the range bias does, so it must be
     * reported unobservable, held at zero, and not drag the range bias. */
    const truth th = {{0, 0, 0}, 0, 0, 0, {300, 1.0 * DEG, 0.8 * DEG}};
    run_result r;
    run_stream(RR_PLATFORM_SITE, &th, 1, 3000, 0.0, &r);
    ck_assert_int_eq(r.pe.status[RR_PLATFORM_SITE_Y], RR_PARAM_UNOBSERVABLE);
    ck_assert(r.pe.value.site_offset.y == 0);
    ck_close(r.pe.std_error.site_offset.y, 300.0, 1e-3);
    ck_assert_int_eq(r.pe.status[RR_PLATFORM_PITCH], RR_PARAM_OFF);
    ck_assert_msg(fabs(r.mean_b[0] - th.b[0]) < 0.03 * th.b[0], "b_r %g", r.mean_b[0]);
}
END_TEST

START_TEST(stationary_target_hides_the_clock)
{
    const truth th = {{0, 0, 0}, 0, 0, 0, {300, 1.0 * DEG, 0.8 * DEG}};
    rr_estimator_config ecfg;
    rr_estimator est;
    rr_platform_config pcfg;
    rr_platform pl;
    rr_platform_estimate pe;
    const double sigma[3] = {141.4, 0.4243 * DEG, 0.4243 * DEG};
    const double p[3] = {5000, 20000, 1000};
    test_rng g = {5};
    int i;
    rr_estimator_config_default(&ecfg, RR_EST_IGMSR, NULL);
    ck_assert_int_eq(rr_estimator_init(&est, &ecfg), RR_OK);
    rr_platform_config_default(&pcfg, NULL);
    pcfg.groups = RR_PLATFORM_CLOCK;
    ck_assert_int_eq(rr_platform_init(&pl, &pcfg), RR_OK);
    for (i = 0; i < 1000; ++i) {
        rr_platform_geom geo;
        rr_sph d;
        geo.site = vec3(SITE[0], SITE[1], SITE[2]);
        geo.ref = vec3(p[0], p[1], p[2]);
        geo.vel = vec3(0, 0, 0);
        geo.clock_sens_var = 0;
        geo.m = measure(&th, SITE, p, &g, sigma);
        ck_assert_int_eq(rr_platform_correct_sample(&pl, &geo, &d), RR_OK);
        ck_assert_int_eq(rr_estimator_push(&est, &d, (rr_time_us)i * 1000000), RR_OK);
        (void)rr_platform_update(&pl, &geo, (rr_time_us)i * 1000000, NULL, 1);
    }
    ck_assert_int_eq(rr_platform_get(&pl, &pe), RR_OK);
    ck_assert_int_eq(pe.status[RR_PLATFORM_CLOCK_S], RR_PARAM_UNOBSERVABLE);
    ck_assert(pe.value.clock == 0);
    ck_assert_int_eq(pe.status[RR_PLATFORM_SITE_X], RR_PARAM_OFF);
    ck_assert_uint_ge(pe.updates, 990u);
}
END_TEST

START_TEST(outliers_stay_out_of_the_long_memory)
{
    /* 5 % gross errors (up to 3 km, 4 degree): refused by the gates, and the
     * parameters come out as without them. */
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    const rr_platform_params tp = params_of(&th);
    run_result clean, dirty;
    int i;
    run_stream(RR_PLATFORM_ALL, &th, 0, 3000, 0.0, &clean);
    run_stream(RR_PLATFORM_ALL, &th, 0, 3000, 0.05, &dirty);
    ck_assert_uint_gt(dirty.pe.refused, clean.pe.refused + 60u);
    for (i = 0; i < RR_PLATFORM_NPARAM; ++i) {
        const double se = param(&dirty.pe.std_error, i);
        ck_assert_int_eq(dirty.pe.status[i], RR_PARAM_ESTIMATED);
        ck_assert_msg(fabs(param(&dirty.pe.value, i) - param(&tp, i)) <= 5 * se,
                      "%s: %.6g truth %.6g se %.3g", rr_platform_param_name(i),
                      param(&dirty.pe.value, i), param(&tp, i), se);
    }
}
END_TEST

START_TEST(too_little_time_is_unobservable)
{
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    run_result r;
    int i;
    run_stream(RR_PLATFORM_ALL, &th, 0, 10, 0.0, &r);
    for (i = 0; i < RR_PLATFORM_NPARAM; ++i) {
        ck_assert_int_eq(r.pe.status[i], RR_PARAM_UNOBSERVABLE);
        ck_assert(param(&r.pe.value, i) == 0);
    }
}
END_TEST

START_TEST(configuration)
{
    rr_platform_config c;
    rr_platform pl;
    rr_platform_geom geo;
    rr_sph d;
    rr_platform_config_default(&c, NULL);
    ck_assert_int_eq(c.groups, 0u);
    ck_assert_int_eq(rr_platform_config_check(&c), RR_OK);
    ck_assert_int_eq(rr_platform_config_set(&c, "site", 1.0), RR_OK);
    ck_assert_int_eq(rr_platform_config_set(&c, "clock", 1.0), RR_OK);
    ck_assert_int_eq(c.groups, RR_PLATFORM_SITE | RR_PLATFORM_CLOCK);
    ck_assert_int_eq(rr_platform_config_set(&c, "site", 0.0), RR_OK);
    ck_assert_int_eq(c.groups, RR_PLATFORM_CLOCK);
    ck_assert_int_eq(rr_platform_config_set(&c, "tilt", 0.5), RR_E_CONFIG);
    ck_assert_int_eq(rr_platform_config_set(&c, "nope", 1.0), RR_E_CONFIG);
    ck_assert_int_eq(rr_platform_config_set(&c, "min_samples", 2.5), RR_E_CONFIG);
    ck_assert_int_eq(rr_platform_config_set(&c, "prior_site_m", NAN), RR_E_CONFIG);
    ck_assert_int_eq(rr_platform_config_set(NULL, "site", 1.0), RR_E_ARG);
    ck_assert_int_eq(rr_platform_config_set(&c, "max_se_ratio", 1.0), RR_OK);
    ck_assert_int_eq(rr_platform_config_check(&c), RR_E_CONFIG);
    ck_assert_int_eq(rr_platform_init(&pl, &c), RR_E_CONFIG);
    rr_platform_config_default(&c, NULL);
    c.groups = 8u;
    ck_assert_int_eq(rr_platform_config_check(&c), RR_E_CONFIG);
    c.groups = 0u;
    c.prior_tilt_rad = 0;
    ck_assert_int_eq(rr_platform_config_check(&c), RR_E_CONFIG);
    rr_platform_config_default(&c, NULL);
    ck_assert_int_eq(rr_platform_init(&pl, &c), RR_OK);
    ck_assert_int_eq(rr_platform_enabled(&pl), 0);
    ck_assert_int_eq(rr_platform_check(&pl), RR_OK);
    /* model errors */
    geo.site = vec3(0, 0, 0);
    geo.ref = vec3(1000, 1000, 100);
    geo.vel = vec3(0, 0, 0);
    geo.clock_sens_var = 0;
    geo.m = sph(1400, 0.78, 0.07);
    ck_assert_int_eq(rr_platform_model(NULL, NULL, (rr_real)0.08, &d, NULL), RR_E_ARG);
    ck_assert_int_eq(rr_platform_model(&geo, NULL, (rr_real)0.0, &d, NULL), RR_E_ARG);
    geo.m.r = -1;
    ck_assert_int_eq(rr_platform_model(&geo, NULL, (rr_real)0.08, &d, NULL), RR_E_RANGE);
    geo.m.r = NAN;
    ck_assert_int_eq(rr_platform_model(&geo, NULL, (rr_real)0.08, &d, NULL), RR_E_NONFINITE);
    geo.m = sph(1400, 0.78, 0.07);
    geo.ref = vec3(0, 0, 1000); /* straight above */
    ck_assert_int_eq(rr_platform_model(&geo, NULL, (rr_real)0.08, &d, NULL), RR_E_ILLCOND);
    /* the model off: update is a no-op, correction the plain sample */
    geo.ref = vec3(1000, 1000, 100);
    ck_assert_int_eq(rr_platform_update(&pl, &geo, 0, NULL, 1), RR_OK);
    ck_assert_int_eq(pl.updates, 0u);
    /* an uninitialised state */
    memset(&pl, 0, sizeof pl);
    ck_assert_int_eq(rr_platform_update(&pl, &geo, 0, NULL, 1), RR_E_STATE);
    ck_assert_int_eq(rr_platform_check(&pl), RR_E_STATE);
    ck_assert_str_eq(rr_platform_param_name(5), "clock");
    ck_assert_str_eq(rr_platform_param_name(6), "?");
}
END_TEST

START_TEST(time_order_and_refusal_leave_the_state)
{
    rr_platform_config c;
    rr_platform pl, before;
    rr_platform_geom geo;
    rr_platform_config_default(&c, NULL);
    c.groups = RR_PLATFORM_ALL;
    ck_assert_int_eq(rr_platform_init(&pl, &c), RR_OK);
    geo.site = vec3(0, 0, 0);
    geo.ref = vec3(10000, 10000, 1000);
    geo.vel = vec3(100, 0, 0);
    geo.clock_sens_var = 0;
    geo.m = sph(14200, 0.8, 0.07);
    ck_assert_int_eq(rr_platform_update(&pl, &geo, 5000000, NULL, 1), RR_OK);
    before = pl;
    ck_assert_int_eq(rr_platform_update(&pl, &geo, 4000000, NULL, 1), RR_E_TIME);
    ck_assert_int_eq(memcmp(&pl, &before, sizeof pl), 0);
    ck_assert_int_eq(rr_platform_update(&pl, &geo, 6000000, NULL, 0), RR_E_IMPLAUSIBLE);
    ck_assert_int_eq(pl.refused, before.refused + 1u);
    ck_assert_int_eq(pl.updates, before.updates);
    /* a gross sample far outside the filter's predicted covariance */
    geo.m.r = 60000;
    ck_assert_int_eq(rr_platform_update(&pl, &geo, 7000000, NULL, 1), RR_E_IMPLAUSIBLE);
    ck_assert_int_eq(pl.updates, before.updates);
}
END_TEST

START_TEST(correct_plot_inverts_the_model)
{
    /* A plot measured with the true parameters, corrected with them, is the
     * target seen from the nominal site (clock: the stamp moves back). */
    const truth th = {{-200, -150, -80}, 0.3 * DEG, -0.2 * DEG, 0.3, {300, 1.0 * DEG, 0.8 * DEG}};
    rr_platform_config c;
    rr_platform pl;
    rr_sph m, out, ideal;
    rr_time_us t_out;
    const double p[3] = {12000, -20000, 2500};
    double w[3];
    int k;
    rr_platform_config_default(&c, NULL);
    c.groups = RR_PLATFORM_ALL;
    ck_assert_int_eq(rr_platform_init(&pl, &c), RR_OK);
    /* set the guarded estimate directly: the inverse is what is tested */
    pl.guarded[0] = (rr_real)th.ds[0];
    pl.guarded[1] = (rr_real)th.ds[1];
    pl.guarded[2] = (rr_real)th.ds[2];
    pl.guarded[3] = (rr_real)th.pitch;
    pl.guarded[4] = (rr_real)th.roll;
    pl.guarded[5] = (rr_real)th.tau;
    m = measure(&th, SITE, p, NULL, NULL);
    ck_assert_int_eq(rr_platform_correct_plot(&pl, &m, &(rr_sph){(rr_real)th.b[0],
                                                     (rr_real)th.b[1], (rr_real)th.b[2]},
                                              1000000, &out, &t_out),
                     RR_OK);
    for (k = 0; k < 3; ++k) {
        w[k] = p[k] - SITE[k];
    }
    {
        double mm[3];
        sph_of(w, mm);
        ideal = sph(mm[0], mm[1], mm[2]);
    }
    ck_close(out.r, ideal.r, TOL(1e-6, 0.05));
    ck_close(rr_wrap_pi(out.az - ideal.az), 0.0, TOL(1e-10, 5e-6));
    ck_close(out.el, ideal.el, TOL(1e-10, 5e-6));
    ck_assert_int_eq(t_out, 700000);
}
END_TEST

/* ---- the pairing engine's hook ----------------------------------------- */

START_TEST(pairing_estimates_site_offset)
{
    /* Radar 1 (registered) and radar 2 (main) see four targets on circles;
     * radar 1's true site is 200 m east, 150 m south and 80 m below its
     * configured one. With platform_site=1 the engine reports the offset and
     * its corrected plots land on the main radar's points. */
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    static rr_pairing_config cfg;
    static rr_pairing eng;
    rr_pair_event ev[RR_PAIRING_MAX_EVENTS];
    rr_platform_estimate pe;
    const double s1[3] = {10, 10, 4}, s2[3] = {45, 45, 5};
    const truth th = {{200, -150, -80}, 0, 0, 0, {300, 1.0 * DEG, 0.8 * DEG}};
    const double sig[3] = {30, 0.1 * DEG, 0.1 * DEG};
    const truth none = {{0, 0, 0}, 0, 0, 0, {0, 0, 0}};
    test_rng g = {31};
    int i, tg;
    size_t n;
    memset(sites, 0, sizeof sites);
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        noises[i] = sph(sig[0], sig[1], sig[2]);
    }
    sites[1] = vec3(s1[0], s1[1], s1[2]);
    sites[2] = vec3(s2[0], s2[1], s2[2]);
    ck_assert_int_eq(rr_pairing_config_default(&cfg, 0x6u, 2, sites, noises, RR_EST_IGMSR),
                     RR_OK);
    ck_assert_int_eq(rr_pairing_config_set(&cfg, "platform_site", 1.0), RR_OK);
    ck_assert_int_eq(rr_pairing_config_set(&cfg, "platform_bogus", 1.0), RR_E_CONFIG);
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_OK);
    for (i = 0; i < 600; ++i) {
        for (tg = 0; tg < 4; ++tg) {
            const double t2 = 3.0 * i + 0.1 * tg, t1 = t2 + 1.3;
            rr_plot pl;
            double p[3];
            double rad = 12000.0 + 7000.0 * tg, w = (150.0 + 30 * tg) / rad, b0 = 1.6 * tg;
            p[0] = rad * sin(b0 + w * t2);
            p[1] = rad * cos(b0 + w * t2);
            p[2] = 1000.0 + 500.0 * tg;
            pl.t = (rr_time_us)(t2 * 1e6);
            pl.m = measure(&none, s2, p, &g, sig);
            pl.track = (uint16_t)(10 + tg);
            pl.radar = 2;
            pl.quality = 0;
            ck_assert_int_eq(rr_pairing_push(&eng, &pl, ev, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
            p[0] = rad * sin(b0 + w * t1);
            p[1] = rad * cos(b0 + w * t1);
            pl.t = (rr_time_us)(t1 * 1e6);
            pl.m = measure(&th, s1, p, &g, sig);
            pl.track = (uint16_t)(20 + tg);
            pl.radar = 1;
            ck_assert_int_eq(rr_pairing_push(&eng, &pl, ev, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
        }
    }
    ck_assert_int_eq(rr_pairing_flush(&eng, ev, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
    ck_assert_int_eq(rr_pairing_platform(&eng, 1, &pe), RR_OK);
    ck_assert_int_eq(rr_pairing_platform(&eng, 2, &pe), RR_E_ARG);
    ck_assert_int_eq(rr_pairing_platform(&eng, 1, &pe), RR_OK);
    ck_assert_int_eq(pe.status[RR_PLATFORM_SITE_X], RR_PARAM_ESTIMATED);
    ck_assert_int_eq(pe.status[RR_PLATFORM_SITE_Y], RR_PARAM_ESTIMATED);
    ck_assert_int_eq(pe.status[RR_PLATFORM_PITCH], RR_PARAM_OFF);
    ck_assert_msg(fabs(pe.value.site_offset.x - th.ds[0]) < 4 * pe.std_error.site_offset.x + 5,
                  "x %g se %g", pe.value.site_offset.x, pe.std_error.site_offset.x);
    ck_assert_msg(fabs(pe.value.site_offset.y - th.ds[1]) < 4 * pe.std_error.site_offset.y + 5,
                  "y %g se %g", pe.value.site_offset.y, pe.std_error.site_offset.y);
    ck_assert_msg(fabs(pe.value.site_offset.z - th.ds[2]) < 4 * pe.std_error.site_offset.z + 5,
                  "z %g se %g", pe.value.site_offset.z, pe.std_error.site_offset.z);
    {
        /* a corrected plot lands near the truth seen from the nominal site */
        const double p[3] = {-15000, 9000, 2000};
        double w[3], mm[3];
        rr_plot in, out;
        int k;
        in.t = 1800000000;
        in.m = measure(&th, s1, p, NULL, NULL);
        in.track = 20;
        in.radar = 1;
        in.quality = 0;
        ck_assert_int_eq(rr_pairing_correct(&eng, &in, &out), RR_OK);
        for (k = 0; k < 3; ++k) {
            w[k] = p[k] - s1[k];
        }
        sph_of(w, mm);
        ck_assert_msg(fabs(out.m.r - mm[0]) < 20, "r %g vs %g", out.m.r, mm[0]);
        ck_assert_msg(fabs(rr_wrap_pi(out.m.az - mm[1])) < 0.05 * DEG, "az");
        ck_assert_msg(fabs(out.m.el - mm[2]) < 0.05 * DEG, "el");
    }
    {
        /* Restoring the saved model (regd's state file): a fresh engine of the
         * same configuration takes it and reports the same parameters; a
         * state of another configuration, a corrupted one, the main radar
         * or NULL are refused and leave the engine unchanged. */
        static rr_pairing fresh;
        static rr_platform saved, other;
        static rr_pairing_config cfg2;
        rr_platform_estimate pf;
        const rr_platform *st = rr_pairing_platform_state(&eng, 1);
        ck_assert_ptr_nonnull(st);
        saved = *st;
        ck_assert_int_eq(rr_pairing_init(&fresh, &cfg), RR_OK);
        ck_assert_int_eq(rr_pairing_platform(&fresh, 1, &pf), RR_OK);
        ck_assert_int_eq(pf.status[RR_PLATFORM_SITE_X], RR_PARAM_UNOBSERVABLE);
        other = saved;
        other.cfg.prior_site_m *= 2;
        ck_assert_int_eq(rr_pairing_set_platform(&fresh, 1, &other), RR_E_CONFIG);
        other = saved;
        other.p[4][4] = (rr_real)NAN;
        ck_assert_int_eq(rr_pairing_set_platform(&fresh, 1, &other), RR_E_STATE);
        ck_assert_int_eq(rr_pairing_set_platform(&fresh, 2, &saved), RR_E_ARG);
        ck_assert_int_eq(rr_pairing_set_platform(&fresh, 1, NULL), RR_E_ARG);
        ck_assert_int_eq(rr_pairing_set_platform(NULL, 1, &saved), RR_E_ARG);
        ck_assert_int_eq(rr_pairing_platform(&fresh, 1, &pf), RR_OK);
        ck_assert_int_eq(pf.status[RR_PLATFORM_SITE_X], RR_PARAM_UNOBSERVABLE);
        ck_assert_int_eq(rr_pairing_set_platform(&fresh, 1, &saved), RR_OK);
        ck_assert_int_eq(rr_pairing_platform(&fresh, 1, &pf), RR_OK);
        ck_assert_int_eq(pf.status[RR_PLATFORM_SITE_X], RR_PARAM_ESTIMATED);
        ck_assert(pf.value.site_offset.x == pe.value.site_offset.x);
        ck_assert(pf.std_error.site_offset.z == pe.std_error.site_offset.z);
        /* the model off: nothing to restore into */
        cfg2 = cfg;
        ck_assert_int_eq(rr_pairing_config_set(&cfg2, "platform_site", 0.0), RR_OK);
        ck_assert_int_eq(rr_pairing_init(&fresh, &cfg2), RR_OK);
        ck_assert_int_eq(rr_pairing_set_platform(&fresh, 1, &saved), RR_E_CONFIG);
    }
}
END_TEST

int main(void)
{
    Suite *s = suite_create("platform");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, sensitivity_matches_finite_differences);
    tcase_add_test(tc, tilt_sensitivity_closed_form);
    tcase_add_test(tc, corrected_sample_is_exact);
    tcase_add_test(tc, joint_estimation_recovers_every_parameter);
    tcase_add_test(tc, without_the_model_the_bias_is_wrong);
    tcase_add_test(tc, noisy_velocity_does_not_bias_the_clock);
    tcase_add_test(tc, velocity_noise_beyond_the_signal_stops_the_correction);
    tcase_add_test(tc, one_wild_velocity_does_not_mark_the_clock_noisy);
    tcase_add_test(tc, site_offset_is_significant_as_a_group);
    tcase_add_test(tc, site_offset_of_noise_stays_at_zero);
    tcase_add_test(tc, radial_geometry_hides_the_line_of_sight_offset);
    tcase_add_test(tc, stationary_target_hides_the_clock);
    tcase_add_test(tc, outliers_stay_out_of_the_long_memory);
    tcase_add_test(tc, too_little_time_is_unobservable);
    tcase_add_test(tc, configuration);
    tcase_add_test(tc, time_order_and_refusal_leave_the_state);
    tcase_add_test(tc, correct_plot_inverts_the_model);
    tcase_add_test(tc, pairing_estimates_site_offset);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
