/*
 * The parameter table (radreg/params.h) against its consumers in the core:
 * for every row and every estimator kind (or the pairing engine, or a
 * radar) it applies to, the setter takes the key, a value at each end of the
 * domain passes the config check, a value just outside it is refused by the
 * setter or the check; a key is refused for every kind outside its scope;
 * and the defaults are inside every domain.
 */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/radreg.h"

#define ALL_KINDS ((1u << RR_EST_KIND_COUNT) - 1u)

static const rr_sph g_noise = {100.0, 0.005, 0.005};

/* In-domain values of p: its ends where they are closed, else inside. */
static unsigned inside(const rr_param *p, double v[2])
{
    const int lo = (p->bounds & RR_PARAM_NO_MIN) == 0u;
    const int hi = (p->bounds & RR_PARAM_NO_MAX) == 0u;
    const double a = p->min, b = p->max;
    if (lo && hi) {
        v[0] = (p->bounds & RR_PARAM_MIN_OPEN) ? a + (b - a) * 1e-3 : a;
        v[1] = (p->bounds & RR_PARAM_MAX_OPEN) ? b - (b - a) * 1e-3 : b;
        return 2;
    }
    if (lo) {
        v[0] = (p->bounds & RR_PARAM_MIN_OPEN) ? a + 1.0 : a;
        v[1] = a + 1e6;
        return 2;
    }
    v[0] = hi ? b - 1.0 : 0.0;
    v[1] = hi ? b : -1e6;
    return 2;
}

/* Values just outside p's domain (0, 1 or 2 of them). */
static unsigned outside(const rr_param *p, double v[2])
{
    unsigned n = 0;
    if ((p->bounds & RR_PARAM_NO_MIN) == 0u) {
        v[n++] = (p->bounds & RR_PARAM_MIN_OPEN) ? p->min : p->min - (p->type != RR_PARAM_REAL ? 1.0 : fmax(1.0, fabs(p->min)) * 1e-3);
    }
    if ((p->bounds & RR_PARAM_NO_MAX) == 0u) {
        v[n++] = (p->bounds & RR_PARAM_MAX_OPEN) ? p->max : p->max + (p->type != RR_PARAM_REAL ? 1.0 : fmax(1.0, fabs(p->max)) * 1e-3);
    }
    return n;
}

static void estimator_for(rr_estimator_kind k, const rr_param *p, rr_estimator_config *cfg)
{
    ck_assert_int_eq(rr_estimator_config_default(cfg, k, &g_noise), RR_OK);
    if (strncmp(p->name, "bandwidth_", 10) == 0 && (k == RR_EST_IGMSR || k == RR_EST_IGMSRT)) {
        ck_assert_int_eq(rr_estimator_config_set(cfg, "adaptive", 0.0), RR_OK);
    }
}

START_TEST(test_estimator_setters_follow_the_table)
{
    size_t i;
    unsigned k, j, rows = 0;
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        for (k = 0; k < RR_EST_KIND_COUNT; ++k) {
            rr_estimator_config cfg;
            double in[2], out[2];
            const unsigned n_in = inside(p, in), n_out = outside(p, out);
            if ((p->scope & ALL_KINDS) == 0u) {
                continue;
            }
            estimator_for((rr_estimator_kind)k, p, &cfg);
            if ((p->scope & RR_PARAM_KIND(k)) == 0u) {
                /* no other row of this name for k: the setter refuses it */
                if (rr_param_find(p->name, RR_PARAM_KIND(k)) == NULL) {
                    ck_assert_msg(rr_estimator_config_set(&cfg, p->name, in[0]) == RR_E_CONFIG,
                                  "%s taken for %s", p->name, rr_estimator_name((rr_estimator_kind)k));
                }
                continue;
            }
            ++rows;
            for (j = 0; j < n_in; ++j) {
                estimator_for((rr_estimator_kind)k, p, &cfg);
                ck_assert_msg(rr_param_in_domain(p, in[j]), "%s %g", p->name, in[j]);
                ck_assert_msg(rr_estimator_config_set(&cfg, p->name, in[j]) == RR_OK &&
                                  rr_estimator_config_check(&cfg) == RR_OK,
                              "%s = %g refused for %s", p->name, in[j],
                              rr_estimator_name((rr_estimator_kind)k));
            }
            for (j = 0; j < n_out; ++j) {
                estimator_for((rr_estimator_kind)k, p, &cfg);
                ck_assert_msg(!rr_param_in_domain(p, out[j]), "%s %g", p->name, out[j]);
                ck_assert_msg(rr_estimator_config_set(&cfg, p->name, out[j]) != RR_OK ||
                                  rr_estimator_config_check(&cfg) != RR_OK,
                              "%s = %g accepted for %s", p->name, out[j],
                              rr_estimator_name((rr_estimator_kind)k));
            }
        }
    }
    ck_assert_uint_gt(rows, 40u);
    {
        rr_estimator_config cfg;
        ck_assert_int_eq(rr_estimator_config_default(&cfg, RR_EST_IGMSR, &g_noise), RR_OK);
        ck_assert_int_eq(rr_estimator_config_set(&cfg, "no_such_key", 1.0), RR_E_CONFIG);
        ck_assert_int_eq(rr_estimator_config_set(&cfg, "window", 10.5), RR_E_CONFIG);
        ck_assert_int_eq(rr_estimator_config_set(&cfg, "noise_r", NAN), RR_E_CONFIG);
    }
}
END_TEST

static void pairing_default(rr_pairing_config *cfg)
{
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    unsigned r;
    memset(sites, 0, sizeof sites);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        noises[r] = g_noise;
        sites[r].x = (rr_real)(100.0 * r);
    }
    ck_assert_int_eq(rr_pairing_config_default(cfg, 0x3u, 0, sites, noises, RR_EST_IGMSR), RR_OK);
    ck_assert_int_eq(rr_pairing_config_check(cfg), RR_OK);
}

START_TEST(test_pairing_setter_follows_the_table)
{
    size_t i;
    unsigned j, rows = 0;
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        rr_pairing_config cfg;
        double in[2], out[2];
        const unsigned n_in = inside(p, in), n_out = outside(p, out);
        pairing_default(&cfg);
        if ((p->scope & RR_PARAM_PAIRING) == 0u) {
            if (rr_param_find(p->name, RR_PARAM_PAIRING) == NULL) {
                ck_assert_msg(rr_pairing_config_set(&cfg, p->name, in[0]) == RR_E_CONFIG,
                              "%s taken by the engine", p->name);
            }
            continue;
        }
        ++rows;
        for (j = 0; j < n_in; ++j) {
            pairing_default(&cfg);
            ck_assert_msg(rr_pairing_config_set(&cfg, p->name, in[j]) == RR_OK &&
                              rr_pairing_config_check(&cfg) == RR_OK,
                          "%s = %g refused", p->name, in[j]);
        }
        for (j = 0; j < n_out; ++j) {
            pairing_default(&cfg);
            ck_assert_msg(rr_pairing_config_set(&cfg, p->name, out[j]) != RR_OK ||
                              rr_pairing_config_check(&cfg) != RR_OK,
                          "%s = %g accepted", p->name, out[j]);
        }
    }
    ck_assert_uint_ge(rows, 13u);
}
END_TEST

/* A radar's site and noise: the check enforces the table's domains. */
START_TEST(test_radar_domains_are_checked)
{
    size_t i;
    unsigned j, rows = 0;
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        double in[2], out[2];
        const unsigned n_in = inside(p, in), n_out = outside(p, out);
        if ((p->scope & RR_PARAM_RADAR) == 0u) {
            continue;
        }
        ++rows;
        for (j = 0; j < n_in + n_out; ++j) {
            rr_pairing_config cfg;
            const double v = j < n_in ? in[j] : out[j - n_in];
            pairing_default(&cfg);
            if (strcmp(p->name, "site") == 0) {
                cfg.site[1].y = (rr_real)v;
            } else if (strcmp(p->name, "noise_r") == 0) {
                cfg.noise[1].r = (rr_real)v;
            } else if (strcmp(p->name, "noise_az") == 0) {
                cfg.noise[1].az = (rr_real)v;
            } else {
                ck_assert_str_eq(p->name, "noise_el");
                cfg.noise[1].el = (rr_real)v;
            }
            ck_assert_msg((rr_pairing_config_check(&cfg) == RR_OK) == (j < n_in), "%s = %g",
                          p->name, v);
        }
    }
    ck_assert_uint_eq(rows, 4u);
}
END_TEST

/* Each row's rr_real bounds (the core's own checks) are its double bounds. */
START_TEST(test_real_bounds_are_the_double_bounds)
{
    size_t i;
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        ck_assert_msg(p->min_real == (rr_real)p->min && p->max_real == (rr_real)p->max,
                      "%s: rr_real bounds %g .. %g, double bounds %g .. %g", p->name,
                      (double)p->min_real, (double)p->max_real, p->min, p->max);
    }
}
END_TEST

START_TEST(test_table_rows_are_sound)
{
    size_t i, j;
    ck_assert_ptr_null(rr_param_at(rr_param_count()));
    ck_assert_ptr_null(rr_param_find(NULL, ~0u));
    ck_assert_int_eq(rr_param_in_domain(NULL, 0.0), 0);
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        ck_assert_ptr_nonnull(p->name);
        ck_assert_ptr_nonnull(p->unit);
        ck_assert_ptr_nonnull(p->note);
        ck_assert_ptr_nonnull(p->doc);
        ck_assert_uint_ne(p->scope, 0u);
        ck_assert_int_eq(rr_param_in_domain(p, NAN), 0);
        ck_assert_int_eq(rr_param_in_domain(p, INFINITY), 0);
        /* one row per (name, scope): no two rows of a name share a scope bit */
        for (j = i + 1u; j < rr_param_count(); ++j) {
            const rr_param *q = rr_param_at(j);
            ck_assert_msg(strcmp(p->name, q->name) != 0 || (p->scope & q->scope) == 0u,
                          "%s twice", p->name);
        }
    }
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("params");
    TCase *tc = tcase_create("table");
    tcase_add_test(tc, test_table_rows_are_sound);
    tcase_add_test(tc, test_real_bounds_are_the_double_bounds);
    tcase_add_test(tc, test_estimator_setters_follow_the_table);
    tcase_add_test(tc, test_pairing_setter_follows_the_table);
    tcase_add_test(tc, test_radar_domains_are_checked);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    SRunner *sr = srunner_create(suite());
    int failed;
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
