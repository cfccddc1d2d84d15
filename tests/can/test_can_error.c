/*
 * Unit tests of the OS-free additions to radreg_can: error-frame
 * classification (rr_can_classify_error, with the Linux bit values written
 * out: this test needs no Linux header), the quantised Bias value
 * (rr_can_bias_quantised must equal what unpack reads back from pack), and
 * the assembler fed pre-classified frames (rr_can_asm_push_classified must
 * answer exactly as rr_can_asm_push).
 */
#include <check.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/can_codec.h"
#include "radreg/can_error.h"

static rr_can_frame err_frame(uint32_t classes, uint8_t len)
{
    rr_can_frame f;
    memset(&f, 0, sizeof f);
    f.id = classes;
    f.flags = RR_CAN_FLAG_ERR;
    f.len = len;
    return f;
}

START_TEST(test_error_bus_off_outranks)
{
    rr_can_frame f = err_frame(0x040u | 0x004u, 8); /* CAN_ERR_BUSOFF | CAN_ERR_CRTL */
    rr_can_errinfo e;
    f.data[1] = 0x20u; /* CAN_ERR_CRTL_TX_PASSIVE */
    ck_assert_int_eq(rr_can_classify_error(&f, &e), RR_CAN_OK);
    ck_assert_int_eq(e.state, RR_CAN_STATE_BUS_OFF);
    ck_assert_uint_eq(e.classes, RR_CAN_ERR_BUSOFF | RR_CAN_ERR_CRTL);
    ck_assert_uint_eq(e.ctrl, RR_CAN_CTRL_TX_PASSIVE);
}
END_TEST

START_TEST(test_error_states_from_ctrl_and_counters)
{
    rr_can_frame f = err_frame(RR_CAN_ERR_CRTL, 8);
    rr_can_errinfo e;
    f.data[1] = RR_CAN_CTRL_RX_WARNING;
    ck_assert_int_eq(rr_can_classify_error(&f, &e), RR_CAN_OK);
    ck_assert_int_eq(e.state, RR_CAN_STATE_WARNING);
    f.data[1] = RR_CAN_CTRL_RX_OVERFLOW; /* a problem, not a state */
    ck_assert_int_eq(rr_can_classify_error(&f, &e), RR_CAN_OK);
    ck_assert_int_eq(e.state, RR_CAN_STATE_UNKNOWN);
    f = err_frame(RR_CAN_ERR_CNT, 8);
    f.data[6] = 95;
    f.data[7] = 127;
    ck_assert_int_eq(rr_can_classify_error(&f, &e), RR_CAN_OK);
    ck_assert_int_eq(e.state, RR_CAN_STATE_WARNING);
    ck_assert_uint_eq(e.tx_errors, 95);
    ck_assert_uint_eq(e.rx_errors, 127);
    f.data[7] = 128;
    ck_assert_int_eq(rr_can_classify_error(&f, &e), RR_CAN_OK);
    ck_assert_int_eq(e.state, RR_CAN_STATE_PASSIVE);
    f = err_frame(RR_CAN_ERR_RESTARTED, 8);
    ck_assert_int_eq(rr_can_classify_error(&f, &e), RR_CAN_OK);
    ck_assert_int_eq(e.state, RR_CAN_STATE_ACTIVE);
}
END_TEST

START_TEST(test_error_rejects)
{
    rr_can_frame f = err_frame(RR_CAN_ERR_BUSOFF, 8);
    rr_can_errinfo e;
    memset(&e, 0x5A, sizeof e);
    f.flags = 0; /* a data frame */
    ck_assert_int_eq(rr_can_classify_error(&f, &e), RR_CAN_E_FLAGS);
    f = err_frame(RR_CAN_ERR_BUSOFF, 6);
    ck_assert_int_eq(rr_can_classify_error(&f, &e), RR_CAN_E_DLC);
    ck_assert_uint_eq(e.tx_errors, 0x5Au); /* untouched on error */
    ck_assert_int_eq(rr_can_classify_error(NULL, &e), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_classify_error(&f, NULL), RR_CAN_E_ARG);
}
END_TEST

/* rr_can_bias_quantised == unpack(pack()) over a sweep of both pages. */
START_TEST(test_bias_quantised_is_the_round_trip)
{
    unsigned i;
    for (i = 0; i < 20000u; ++i) {
        rr_can_bias b, q, back;
        rr_can_frame f;
        const double u = (double)((i * 7919u) % 20001u) / 10000.0 - 1.0; /* -1 .. 1 */
        int pst, qst;
        memset(&b, 0, sizeof b);
        b.radar = (uint8_t)(i % 8u);
        b.page = (uint8_t)(i % 2u);
        b.counter = (uint8_t)(i % 16u);
        b.status = (uint8_t)(i % 4u);
        b.bias_range_m = 5300.0 * u; /* a little beyond the range at the ends */
        b.bias_azimuth_rad = 0.2330 * u;
        b.bias_elevation_rad = -0.2300 * u + 1e-7 * (double)(i % 13u);
        b.quality = 0.5 + 0.51 * u;
        b.samples = i * 104729u;
        b.estimator = (uint8_t)(i % 6u);
        pst = rr_can_bias_pack(&b, &f);
        qst = rr_can_bias_quantised(&b, &q);
        if (pst < 0) {
            ck_assert_int_eq(qst, pst);
            continue;
        }
        ck_assert_int_eq(qst, RR_CAN_OK);
        ck_assert_int_gt(rr_can_bias_unpack(&f, &back), 0);
        ck_assert(q.bias_range_m == back.bias_range_m &&
                  q.bias_azimuth_rad == back.bias_azimuth_rad &&
                  q.bias_elevation_rad == back.bias_elevation_rad && q.quality == back.quality);
        ck_assert_uint_eq(q.samples, back.samples);
        ck_assert_uint_eq(q.estimator, back.estimator);
        ck_assert_uint_eq(q.radar, back.radar);
        ck_assert_uint_eq(q.page, back.page);
        ck_assert_uint_eq(q.counter, back.counter);
        ck_assert_uint_eq(q.status, back.status);
    }
}
END_TEST

START_TEST(test_bias_quantised_rejects)
{
    rr_can_bias b, q;
    memset(&b, 0, sizeof b);
    b.radar = 8;
    ck_assert_int_eq(rr_can_bias_quantised(&b, &q), RR_CAN_E_ARG);
    b.radar = 1;
    b.page = 2;
    ck_assert_int_eq(rr_can_bias_quantised(&b, &q), RR_CAN_E_MUX);
    b.page = 0;
    b.counter = 16;
    ck_assert_int_eq(rr_can_bias_quantised(&b, &q), RR_CAN_E_RANGE);
    ck_assert_int_eq(rr_can_bias_quantised(NULL, &q), RR_CAN_E_ARG);
}
END_TEST

/* Every frame of a mixed stream: the classified push answers as the push. */
START_TEST(test_asm_classified_equals_push)
{
    static rr_can_asm a1, a2;
    unsigned i;
    ck_assert_int_eq(rr_can_asm_init(&a1, 5000), RR_CAN_OK);
    ck_assert_int_eq(rr_can_asm_init(&a2, 5000), RR_CAN_OK);
    for (i = 0; i < 3000u; ++i) {
        rr_can_plot p, o1, o2;
        rr_can_frame fa, fb, fd;
        const rr_can_frame *f;
        rr_can_stream s1 = RR_CAN_STREAM_PLOT, s2 = RR_CAN_STREAM_PLOT;
        uint8_t radar = 0;
        int kind, r1, r2;
        memset(&p, 0, sizeof p);
        p.radar = (uint8_t)((i / 3u) % 8u);
        p.counter = (uint8_t)((i / 5u) % 16u);
        p.track = (uint16_t)(i % 4096u);
        p.timestamp_us = 1000000ll + (int64_t)i * 997;
        p.range_m = 1000.0 + (double)i;
        p.azimuth_rad = 0.001 * (double)(i % 6000u);
        p.elevation_rad = 0.01;
        ck_assert_int_eq(rr_can_plot_pack_parts(&p, (int)(i % 2u), &fa, &fb), 8);
        ck_assert_int_eq(rr_can_plot_fd_pack(&p, &fd), 16);
        f = (i % 7u == 0u) ? &fd : (i % 3u == 1u) ? &fb : &fa; /* losses, dups, FD */
        memset(&o1, 0, sizeof o1);
        memset(&o2, 0, sizeof o2);
        r1 = rr_can_asm_push(&a1, f, (int64_t)i * 1000, &o1, &s1);
        kind = rr_can_classify(f, &radar);
        ck_assert_int_ge(kind, 0);
        r2 = rr_can_asm_push_classified(&a2, f, kind, radar, (int64_t)i * 1000, &o2, &s2);
        ck_assert_int_eq(r1, r2);
        /* field by field: padding bytes of a copied struct are unspecified */
        ck_assert_uint_eq(o1.radar, o2.radar);
        ck_assert_uint_eq(o1.counter, o2.counter);
        ck_assert_uint_eq(o1.track, o2.track);
        ck_assert_int_eq(o1.timestamp_us, o2.timestamp_us);
        ck_assert(o1.range_m == o2.range_m && o1.azimuth_rad == o2.azimuth_rad &&
                  o1.elevation_rad == o2.elevation_rad);
        ck_assert_uint_eq(o1.quality, o2.quality);
        ck_assert_int_eq(s1, s2);
    }
    ck_assert_int_eq(memcmp(&a1.stats, &a2.stats, sizeof a1.stats), 0);
    ck_assert_uint_gt(a1.stats.complete, 100u);
}
END_TEST

START_TEST(test_asm_classified_rejects)
{
    static rr_can_asm a;
    rr_can_plot o;
    rr_can_frame f;
    memset(&f, 0, sizeof f);
    ck_assert_int_eq(rr_can_asm_init(&a, 0), RR_CAN_OK);
    ck_assert_int_eq(rr_can_asm_push_classified(&a, &f, -1, 0, 0, &o, NULL), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_asm_push_classified(&a, &f, RR_CAN_KIND_PLOT_A, 8, 0, &o, NULL),
                     RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_asm_push_classified(&a, &f, RR_CAN_KIND_BIAS, 0, 0, &o, NULL),
                     RR_CAN_E_NOT_PLOT);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("can_error_quantised_classified");
    TCase *tc = tcase_create("error_frames");
    tcase_add_test(tc, test_error_bus_off_outranks);
    tcase_add_test(tc, test_error_states_from_ctrl_and_counters);
    tcase_add_test(tc, test_error_rejects);
    suite_add_tcase(s, tc);
    tc = tcase_create("bias_quantised");
    tcase_add_test(tc, test_bias_quantised_is_the_round_trip);
    tcase_add_test(tc, test_bias_quantised_rejects);
    suite_add_tcase(s, tc);
    tc = tcase_create("asm_classified");
    tcase_add_test(tc, test_asm_classified_equals_push);
    tcase_add_test(tc, test_asm_classified_rejects);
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
