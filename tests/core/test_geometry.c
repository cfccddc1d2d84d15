/* Geometry: hand-computed values, round trips, the Jacobian against finite
 * differences, and every rejection path. */
#include "radreg/geometry.h"
#include "testutil.h"

START_TEST(hand_values)
{
    const rr_vec3 site = vec3(10, 10, 4);
    rr_vec3 p;
    rr_sph m;
    /* north, east, up, and an oblique point worked out by hand:
     * r = 2, az = 45 deg, el = 30 deg: x = y = 2 * 0.70711 * 0.86603 = 1.22474, z = 1. */
    m = sph(1000, 0, 0);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_OK);
    ck_close(p.x, 10, 1e-9);
    ck_close(p.y, 1010, TOL(1e-9, 1e-3));
    ck_close(p.z, 4, 1e-9);
    m = sph(1000, 90 * DEG, 0);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_OK);
    ck_close(p.x, 1010, TOL(1e-9, 1e-3));
    ck_close(p.y, 10, TOL(1e-9, 1e-4));
    m = sph(1000, 0, 90 * DEG);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_OK);
    ck_close(p.z, 1004, TOL(1e-9, 1e-3));
    m = sph(2, 45 * DEG, 30 * DEG);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_OK);
    ck_close(p.x - 10, 1.224744871391589, TOL(1e-12, 1e-5));
    ck_close(p.y - 10, 1.224744871391589, TOL(1e-12, 1e-5));
    ck_close(p.z - 4, 1.0, TOL(1e-12, 1e-5));
    /* west of the site: azimuth 270 degrees, in [0, 2 pi) */
    p = vec3(10 - 500, 10, 4);
    ck_assert_int_eq(rr_enu_to_sph(&site, &p, &m), RR_OK);
    ck_close(m.r, 500, TOL(1e-9, 1e-3));
    ck_close(m.az, 270 * DEG, TOL(1e-12, 1e-6));
    ck_close(m.el, 0, 1e-12);
    /* south-east, below the horizon */
    p = vec3(10 + 300, 10 - 300, 4 - 100);
    ck_assert_int_eq(rr_enu_to_sph(&site, &p, &m), RR_OK);
    ck_close(m.az, 135 * DEG, TOL(1e-12, 1e-6));
    ck_close(m.el, -atan(100.0 / sqrt(2 * 300.0 * 300.0)), TOL(1e-12, 1e-6));
}
END_TEST

START_TEST(round_trips)
{
    test_rng g = {42};
    int i;
    for (i = 0; i < 2000; ++i) {
        const rr_vec3 site = vec3(200 * rng_uniform(&g) - 100, 200 * rng_uniform(&g) - 100,
                                  20 * rng_uniform(&g));
        const rr_sph m = sph(100 + 60000 * rng_uniform(&g), 2 * 3.14159265 * rng_uniform(&g),
                             (170 * rng_uniform(&g) - 85) * DEG);
        rr_vec3 p, p2;
        rr_sph m2;
        ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_OK);
        ck_assert_int_eq(rr_enu_to_sph(&site, &p, &m2), RR_OK);
        ck_close(m2.r, m.r, TOL(1e-8, 2e-2) + 1e-12 * m.r);
        ck_close(rr_wrap_pi(m2.az - m.az), 0, TOL(1e-10, 2e-5));
        ck_close(m2.el, m.el, TOL(1e-10, 2e-5));
        ck_assert_int_eq(rr_sph_to_enu(&site, &m2, &p2), RR_OK);
        ck_close(p2.x, p.x, TOL(1e-7, 0.5));
        ck_close(p2.y, p.y, TOL(1e-7, 0.5));
        ck_close(p2.z, p.z, TOL(1e-7, 0.5));
    }
}
END_TEST

START_TEST(jacobian_finite_differences)
{
    test_rng g = {7};
    int i, row, col;
    for (i = 0; i < 200; ++i) {
        const double r = 1000 + 50000 * rng_uniform(&g);
        const double az = 6.283 * rng_uniform(&g), el = (160 * rng_uniform(&g) - 80) * DEG;
        const rr_sph m = sph(r, az, el);
        const rr_vec3 o = vec3(0, 0, 0);
        const double step[3] = {1e-3, 1e-7, 1e-7};
        rr_mat3 c;
        ck_assert_int_eq(rr_sph_jacobian(&m, &c), RR_OK);
        for (col = 0; col < 3; ++col) {
            rr_sph mp = m, mm = m;
            rr_vec3 pp, pm;
            double fd[3];
            if (col == 0) {
                mp.r += (rr_real)step[0];
                mm.r -= (rr_real)step[0];
            } else if (col == 1) {
                mp.az += (rr_real)step[1];
                mm.az -= (rr_real)step[1];
            } else {
                mp.el += (rr_real)step[2];
                mm.el -= (rr_real)step[2];
            }
            ck_assert_int_eq(rr_sph_to_enu(&o, &mp, &pp), RR_OK);
            ck_assert_int_eq(rr_sph_to_enu(&o, &mm, &pm), RR_OK);
            fd[0] = ((double)pp.x - (double)pm.x) / (2 * step[col]);
            fd[1] = ((double)pp.y - (double)pm.y) / (2 * step[col]);
            fd[2] = ((double)pp.z - (double)pm.z) / (2 * step[col]);
            for (row = 0; row < 3; ++row) {
                /* central differences: error ~ step^2 * third derivative */
                const double scale = (col == 0) ? 1.0 : r;
                if (!RR_REAL_IS_FLOAT) {
                    ck_close(c.m[row][col], fd[row], 1e-5 * scale);
                }
            }
        }
    }
}
END_TEST

START_TEST(jacobian_solve_inverts)
{
    test_rng g = {11};
    int i;
    for (i = 0; i < 500; ++i) {
        const rr_sph m = sph(500 + 40000 * rng_uniform(&g), 6.283 * rng_uniform(&g),
                             (160 * rng_uniform(&g) - 80) * DEG);
        const rr_vec3 v = vec3(200 * rng_uniform(&g) - 100, 200 * rng_uniform(&g) - 100,
                               200 * rng_uniform(&g) - 100);
        rr_mat3 c;
        rr_sph d;
        double back[3];
        int row;
        ck_assert_int_eq(rr_sph_jacobian(&m, &c), RR_OK);
        ck_assert_int_eq(rr_sph_jacobian_solve(&m, &v, (rr_real)0.01, &d), RR_OK);
        for (row = 0; row < 3; ++row) {
            back[row] = (double)c.m[row][0] * d.r + (double)c.m[row][1] * d.az +
                        (double)c.m[row][2] * d.el;
        }
        ck_close(back[0], v.x, TOL(1e-9, 1e-3));
        ck_close(back[1], v.y, TOL(1e-9, 1e-3));
        ck_close(back[2], v.z, TOL(1e-9, 1e-3));
    }
}
END_TEST

START_TEST(wrapping)
{
    ck_close(rr_wrap_pi((rr_real)(3 * 3.14159265358979323846)), 3.14159265358979323846,
             TOL(1e-12, 1e-6));
    ck_close(rr_wrap_pi((rr_real)(-3.14159265358979323846)), 3.14159265358979323846,
             TOL(1e-12, 1e-6));
    ck_close(rr_wrap_pi((rr_real)(190 * DEG)), -170 * DEG, TOL(1e-12, 1e-6));
    ck_close(rr_wrap_pi((rr_real)0.5), 0.5, 0);
    ck_close(rr_wrap_2pi((rr_real)(-10 * DEG)), 350 * DEG, TOL(1e-12, 1e-5));
    ck_close(rr_wrap_2pi((rr_real)(725 * DEG)), 5 * DEG, TOL(1e-12, 1e-5));
    ck_assert(rr_wrap_2pi((rr_real)(2 * 3.14159265358979323846)) < (rr_real)6.2831853);
    ck_assert(isnan(rr_wrap_pi((rr_real)NAN)));
}
END_TEST

START_TEST(rejections_leave_outputs_untouched)
{
    const rr_vec3 site = vec3(0, 0, 0);
    rr_vec3 p = vec3(1, 2, 3);
    rr_sph m = sph(-1, 0, 0), out = sph(7, 8, 9);
    rr_mat3 c;
    ck_assert_int_eq(rr_sph_to_enu(NULL, &m, &p), RR_E_ARG);
    ck_assert_int_eq(rr_sph_to_enu(&site, NULL, &p), RR_E_ARG);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, NULL), RR_E_ARG);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_E_RANGE);
    m = sph(0, 0, 0);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_E_RANGE);
    m = sph(NAN, 0, 0);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_E_NONFINITE);
    m = sph(100, INFINITY, 0);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_E_NONFINITE);
    m = sph(100, 0, 1.6);
    ck_assert_int_eq(rr_sph_to_enu(&site, &m, &p), RR_E_ARG);
    ck_assert_int_eq(rr_sph_jacobian(&m, &c), RR_E_ARG);
    ck_assert(p.x == 1 && p.y == 2 && p.z == 3);
    /* point on the site */
    p = site;
    ck_assert_int_eq(rr_enu_to_sph(&site, &p, &out), RR_E_RANGE);
    p = vec3(NAN, 0, 0);
    ck_assert_int_eq(rr_enu_to_sph(&site, &p, &out), RR_E_NONFINITE);
    ck_assert(out.r == 7 && out.az == 8 && out.el == 9);
    /* near the zenith the solve is ill-conditioned */
    m = sph(1000, 0, 89.5 * DEG);
    p = vec3(1, 1, 1);
    ck_assert_int_eq(rr_sph_jacobian_solve(&m, &p, (rr_real)0.0872, &out), RR_E_ILLCOND);
    ck_assert_int_eq(rr_sph_jacobian_solve(&m, &p, 0, &out), RR_E_ARG);
    ck_assert_int_eq(rr_sph_jacobian_solve(&m, &p, 1, &out), RR_E_ARG);
    p = vec3(1, INFINITY, 1);
    m = sph(1000, 0, 10 * DEG);
    ck_assert_int_eq(rr_sph_jacobian_solve(&m, &p, (rr_real)0.0872, &out), RR_E_NONFINITE);
    ck_assert(out.r == 7 && out.az == 8 && out.el == 9);
    ck_assert_str_eq(rr_status_str(RR_E_ILLCOND), "ill-conditioned (target near zenith)");
    ck_assert_str_eq(rr_status_str((rr_status)-99), "unknown status");
}
END_TEST

int main(void)
{
    Suite *s = suite_create("geometry");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, hand_values);
    tcase_add_test(tc, round_trips);
    tcase_add_test(tc, jacobian_finite_differences);
    tcase_add_test(tc, jacobian_solve_inverts);
    tcase_add_test(tc, wrapping);
    tcase_add_test(tc, rejections_leave_outputs_untouched);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
