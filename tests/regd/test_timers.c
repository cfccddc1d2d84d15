/*
 * regd timers (timers.c, issue 9): whatever time the clock is given, the
 * timers never overflow (UBSan in the sanitizer build), never spin, and
 * fire a bounded number of times per advance (REGD_CATCH_UP_PERIODS), then
 * run on once a period from the new time.
 */
#define _DEFAULT_SOURCE 1

#include <check.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "config.h"
#include "pipeline.h"

static char g_ini[512];
static char g_err[REGD_ERR_SIZE];
static regd_config g_cfg;
static regd_daemon g_d;

static const char cfg_text[] = "[regd]\nmain_radar = 2\n"
                               "[radar.1]\nsite = 0, 0, 0\nnoise_r = 100\nnoise_az_deg = 0.3\n"
                               "noise_el_deg = 0.3\n"
                               "[radar.2]\nsite = 100, 50, 10\nnoise_r = 100\nnoise_az_deg = 0.3\n"
                               "noise_el_deg = 0.3\n"
                               "[can]\ninput = vcan0\n";

static void setup_daemon(int64_t start_us)
{
    const regd_sink none = {NULL, NULL};
    FILE *fp;
    (void)snprintf(g_ini, sizeof g_ini, "/tmp/regd_timers_%ld.ini", (long)getpid());
    fp = fopen(g_ini, "w");
    ck_assert_ptr_nonnull(fp);
    (void)fputs(cfg_text, fp);
    ck_assert_int_eq(fclose(fp), 0);
    ck_assert_msg(regd_config_load(&g_cfg, g_ini, g_err, sizeof g_err) == 0, "%s", g_err);
    (void)unlink(g_ini);
    ck_assert_int_eq(regd_daemon_init(&g_d, &g_cfg, "", none, NULL), 0);
    regd_daemon_start(&g_d, start_us, start_us);
}

START_TEST(advance_to_the_int64_limit_is_bounded)
{
    static const int64_t ends[] = {INT64_MAX - 1, INT64_MAX};
    unsigned i;
    setup_daemon(0);
    for (i = 0; i < 2u; ++i) {
        const uint64_t before = g_d.n.heartbeats;
        regd_daemon_advance(&g_d, ends[i]);
        /* the one at start, then at most REGD_CATCH_UP_PERIODS + 1 */
        ck_assert_uint_le(g_d.n.heartbeats - before, (uint64_t)REGD_CATCH_UP_PERIODS + 2u);
        ck_assert_int_eq(g_d.now_us, ends[i]);
    }
    ck_assert_uint_ge(g_d.n.timer_reanchors, 1u);
    /* a timer due at the end of time stays quiet: next_due is not in the past */
    ck_assert_int_ge(regd_daemon_next_due(&g_d), INT64_MAX - 1000000);
}
END_TEST

START_TEST(a_day_ahead_fires_once_then_once_a_second)
{
    const int64_t day = 24ll * 3600ll * 1000000ll;
    uint64_t n0;
    setup_daemon(1000000);
    regd_daemon_advance(&g_d, 1000000 + 2500000); /* 2.5 periods: caught up, each at its time */
    ck_assert_uint_eq(g_d.n.heartbeats, 3u);
    n0 = g_d.n.heartbeats;
    regd_daemon_advance(&g_d, 3500000 + day);
    ck_assert_uint_eq(g_d.n.heartbeats - n0, 1u); /* re-anchored: one burst, now */
    ck_assert_uint_ge(g_d.n.timer_reanchors, 1u);
    n0 = g_d.n.heartbeats;
    regd_daemon_advance(&g_d, 3500000 + day + 2000000);
    ck_assert_uint_eq(g_d.n.heartbeats - n0, 2u); /* runs on from the new time */
}
END_TEST

START_TEST(a_frame_far_back_moves_the_clock_back)
{
    rr_can_frame f = {0};
    uint64_t n0;
    setup_daemon(1000000);
    f.id = 0x123;
    f.len = 8;
    (void)regd_daemon_frame(&g_d, &f, 1000000 + 23ll * 3600ll * 1000000ll, 0, 0);
    n0 = g_d.n.heartbeats;
    (void)regd_daemon_frame(&g_d, &f, 2000000, 0, 0);
    ck_assert_int_eq(g_d.now_us, 2000000);
    ck_assert_uint_eq(g_d.n.clock_backs, 1u);
    (void)regd_daemon_frame(&g_d, &f, 5000000, 0, 0);
    ck_assert_uint_ge(g_d.n.heartbeats - n0, 2u); /* not frozen */
    ck_assert_uint_le(g_d.n.heartbeats - n0, 4u);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("regd_timers");
    TCase *tc = tcase_create("timers");
    tcase_add_test(tc, advance_to_the_int64_limit_is_bounded);
    tcase_add_test(tc, a_day_ahead_fires_once_then_once_a_second);
    tcase_add_test(tc, a_frame_far_back_moves_the_clock_back);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    int failed;
    SRunner *sr = srunner_create(suite());
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
