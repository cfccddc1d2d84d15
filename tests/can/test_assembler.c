/*
 * Unit tests of the plot assembler (rr_can_asm_*): every rule of
 * include/radreg/can_codec.h / PROTOCOL.md section 3, replayed as the frame
 * sequences a receiver sees on a bus (losses, gateway duplicates, radars
 * interleaving, late parts).
 */
#include <check.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/can_codec.h"

#define PI 3.14159265358979323846

typedef struct parts {
    rr_can_frame a, b, fd;
} parts;

/* A plot of `radar` with rolling counter `counter`; `salt` makes plots distinct. */
static parts make(int stream, unsigned radar, unsigned counter, unsigned salt)
{
    rr_can_plot p;
    parts x;
    memset(&p, 0, sizeof(p));
    p.radar = (uint8_t)radar;
    p.counter = (uint8_t)counter;
    p.track = (uint16_t)(100 + salt);
    p.timestamp_us = 5000000000ll + (int64_t)salt * 1000;
    p.range_m = 10000.0 + salt;
    p.azimuth_rad = 0.001 * salt;
    p.elevation_rad = 0.01;
    p.quality = (uint8_t)salt;
    ck_assert_int_eq(rr_can_plot_pack_parts(&p, stream, &x.a, &x.b), 8);
    ck_assert_int_eq(stream == RR_CAN_STREAM_PLOT ? rr_can_plot_fd_pack(&p, &x.fd)
                                                  : rr_can_corrplot_fd_pack(&p, &x.fd),
                     16);
    return x;
}

static rr_can_asm as;
static rr_can_plot out;
static int64_t now;

static int push(const rr_can_frame *f)
{
    now += 100; /* 100 us between frames */
    return rr_can_asm_push(&as, f, now, &out, NULL);
}

static void setup(void)
{
    ck_assert_int_eq(rr_can_asm_init(&as, 0), RR_CAN_OK);
    memset(&out, 0, sizeof(out));
    now = 0;
}

START_TEST(test_pair_completes)
{
    parts p = make(RR_CAN_STREAM_PLOT, 3, 4, 17);
    rr_can_stream stream = RR_CAN_STREAM_CORR;
    ck_assert_int_eq(push(&p.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(rr_can_asm_push(&as, &p.b, now + 10, &out, &stream), RR_CAN_ASM_COMPLETE);
    ck_assert_int_eq(stream, RR_CAN_STREAM_PLOT);
    ck_assert_uint_eq(out.radar, 3);
    ck_assert_uint_eq(out.counter, 4);
    ck_assert_uint_eq(out.track, 117);
    ck_assert_int_eq(out.timestamp_us, 5000017000ll);
    ck_assert_double_eq_tol(out.range_m, 10017.0, 1e-9);
    ck_assert_double_eq_tol(out.azimuth_rad, 0.017, 2 * PI / 65536);
    ck_assert_uint_eq(out.quality, 17);
    ck_assert_uint_eq(as.stats.complete, 1);
    /* the slot is empty again: a second B is B-without-A (not a duplicate: it differs) */
    {
        parts q = make(RR_CAN_STREAM_PLOT, 3, 4, 18);
        ck_assert_int_eq(push(&q.b), RR_CAN_E_NO_A);
    }
}
END_TEST

START_TEST(test_lost_b_gives_incomplete)
{
    parts p1 = make(RR_CAN_STREAM_PLOT, 0, 1, 1), p2 = make(RR_CAN_STREAM_PLOT, 0, 2, 2);
    ck_assert_int_eq(push(&p1.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&p2.a), RR_CAN_E_INCOMPLETE); /* B1 lost */
    ck_assert_int_eq(push(&p2.b), RR_CAN_ASM_COMPLETE);
    ck_assert_uint_eq(out.counter, 2);
    ck_assert_uint_eq(out.track, 102);
    ck_assert_uint_eq(as.stats.incomplete, 1);
    ck_assert_uint_eq(as.stats.complete, 1);
}
END_TEST

START_TEST(test_lost_a_gives_no_a)
{
    parts p1 = make(RR_CAN_STREAM_PLOT, 0, 1, 1), p2 = make(RR_CAN_STREAM_PLOT, 0, 2, 2);
    ck_assert_int_eq(push(&p1.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&p1.b), RR_CAN_ASM_COMPLETE);
    ck_assert_int_eq(push(&p2.b), RR_CAN_E_NO_A); /* A2 lost */
    ck_assert_uint_eq(as.stats.no_a, 1);
}
END_TEST

START_TEST(test_counter_mismatch_drops_both)
{
    parts p1 = make(RR_CAN_STREAM_PLOT, 6, 1, 1), p2 = make(RR_CAN_STREAM_PLOT, 6, 2, 2),
          p3 = make(RR_CAN_STREAM_PLOT, 6, 3, 3);
    ck_assert_int_eq(push(&p1.a), RR_CAN_ASM_WAITING);
    /* B1 and A2 lost */
    ck_assert_int_eq(push(&p2.b), RR_CAN_E_COUNTER);
    ck_assert_uint_eq(as.stats.mismatch, 1);
    /* both are gone: the next B without its A is B-without-A, the next pair works */
    ck_assert_int_eq(push(&p3.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&p3.b), RR_CAN_ASM_COMPLETE);
    ck_assert_uint_eq(out.counter, 3);
}
END_TEST

START_TEST(test_duplicates)
{
    parts p1 = make(RR_CAN_STREAM_PLOT, 2, 5, 1);
    ck_assert_int_eq(push(&p1.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&p1.a), RR_CAN_E_DUP); /* gateway repeats A */
    ck_assert_int_eq(push(&p1.b), RR_CAN_ASM_COMPLETE);
    ck_assert_int_eq(push(&p1.b), RR_CAN_E_DUP); /* and B */
    ck_assert_uint_eq(as.stats.duplicate, 2);
    ck_assert_uint_eq(as.stats.complete, 1);
    ck_assert_uint_eq(as.stats.no_a, 0);
    /* a late repeat of A after B is not "the part just seen": it waits, and is
     * dropped as incomplete by the next A (documented in PROTOCOL.md) */
    ck_assert_int_eq(push(&p1.a), RR_CAN_ASM_WAITING);
    {
        parts p2 = make(RR_CAN_STREAM_PLOT, 2, 6, 2);
        ck_assert_int_eq(push(&p2.a), RR_CAN_E_INCOMPLETE);
        ck_assert_int_eq(push(&p2.b), RR_CAN_ASM_COMPLETE);
        ck_assert_uint_eq(out.counter, 6);
    }
}
END_TEST

START_TEST(test_same_counter_different_content_is_not_duplicate)
{
    /* a radar restarting its counter: same counter, other plot */
    parts p1 = make(RR_CAN_STREAM_PLOT, 2, 5, 1), p2 = make(RR_CAN_STREAM_PLOT, 2, 5, 2);
    ck_assert_int_eq(push(&p1.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&p2.a), RR_CAN_E_INCOMPLETE);
    ck_assert_int_eq(push(&p2.b), RR_CAN_ASM_COMPLETE);
    ck_assert_uint_eq(out.track, 102);
}
END_TEST

START_TEST(test_radars_interleave)
{
    parts r0 = make(RR_CAN_STREAM_PLOT, 0, 1, 10), r3 = make(RR_CAN_STREAM_PLOT, 3, 1, 13),
          r7 = make(RR_CAN_STREAM_PLOT, 7, 9, 17);
    ck_assert_int_eq(push(&r0.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&r3.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&r7.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&r3.b), RR_CAN_ASM_COMPLETE);
    ck_assert_uint_eq(out.radar, 3);
    ck_assert_uint_eq(out.track, 113);
    ck_assert_int_eq(push(&r0.b), RR_CAN_ASM_COMPLETE);
    ck_assert_uint_eq(out.radar, 0);
    ck_assert_uint_eq(out.track, 110);
    ck_assert_int_eq(push(&r7.b), RR_CAN_ASM_COMPLETE);
    ck_assert_uint_eq(out.radar, 7);
    ck_assert_uint_eq(as.stats.complete, 3);
}
END_TEST

START_TEST(test_streams_are_separate)
{
    parts p = make(RR_CAN_STREAM_PLOT, 1, 4, 1), c = make(RR_CAN_STREAM_CORR, 1, 4, 1);
    rr_can_stream stream = RR_CAN_STREAM_PLOT;
    ck_assert_int_eq(push(&p.a), RR_CAN_ASM_WAITING);
    /* a corrected B never joins a raw A, even with the same radar and counter */
    ck_assert_int_eq(push(&c.b), RR_CAN_E_NO_A);
    ck_assert_int_eq(push(&c.b), RR_CAN_E_DUP); /* the part just seen in the CORR slot */
    ck_assert_int_eq(push(&c.a), RR_CAN_ASM_WAITING);
    now += 10;
    ck_assert_int_eq(rr_can_asm_push(&as, &c.b, now, &out, &stream), RR_CAN_ASM_COMPLETE);
    ck_assert_int_eq(stream, RR_CAN_STREAM_CORR);
    /* the raw A is still pending in its own slot */
    ck_assert_int_eq(push(&p.b), RR_CAN_ASM_COMPLETE);
}
END_TEST

START_TEST(test_fd_plots)
{
    parts p = make(RR_CAN_STREAM_PLOT, 4, 8, 3), q = make(RR_CAN_STREAM_PLOT, 4, 9, 4);
    rr_can_stream stream = RR_CAN_STREAM_CORR;
    now = 1;
    ck_assert_int_eq(rr_can_asm_push(&as, &p.fd, now, &out, &stream), RR_CAN_ASM_COMPLETE);
    ck_assert_int_eq(stream, RR_CAN_STREAM_PLOT);
    ck_assert_uint_eq(out.track, 103);
    ck_assert_int_eq(push(&p.fd), RR_CAN_E_DUP);
    /* an FD plot does not touch a pending part A */
    ck_assert_int_eq(push(&q.a), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(push(&p.fd), RR_CAN_ASM_COMPLETE); /* not a dup: A came in between */
    ck_assert_int_eq(push(&q.b), RR_CAN_ASM_COMPLETE);
    ck_assert_uint_eq(out.track, 104);
    {
        parts c = make(RR_CAN_STREAM_CORR, 4, 8, 3);
        ck_assert_int_eq(rr_can_asm_push(&as, &c.fd, now, &out, &stream), RR_CAN_ASM_COMPLETE);
        ck_assert_int_eq(stream, RR_CAN_STREAM_CORR);
    }
}
END_TEST

START_TEST(test_late_b)
{
    parts p1 = make(RR_CAN_STREAM_PLOT, 5, 1, 1), p2 = make(RR_CAN_STREAM_PLOT, 5, 2, 2);
    ck_assert_int_eq(rr_can_asm_init(&as, 5000), RR_CAN_OK);
    ck_assert_int_eq(rr_can_asm_push(&as, &p1.a, 1000000, &out, NULL), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(rr_can_asm_push(&as, &p1.b, 1005000, &out, NULL), RR_CAN_ASM_COMPLETE);
    ck_assert_int_eq(rr_can_asm_push(&as, &p2.a, 2000000, &out, NULL), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(rr_can_asm_push(&as, &p2.b, 2005001, &out, NULL), RR_CAN_E_LATE);
    ck_assert_uint_eq(as.stats.late, 1);
    /* both dropped: the slot is empty */
    {
        parts p3 = make(RR_CAN_STREAM_PLOT, 5, 3, 3);
        ck_assert_int_eq(rr_can_asm_push(&as, &p3.b, 2005002, &out, NULL), RR_CAN_E_NO_A);
    }
    /* a clock that steps back is not "late" */
    {
        parts p4 = make(RR_CAN_STREAM_PLOT, 5, 4, 4);
        ck_assert_int_eq(rr_can_asm_push(&as, &p4.a, 3000000, &out, NULL), RR_CAN_ASM_WAITING);
        ck_assert_int_eq(rr_can_asm_push(&as, &p4.b, 10, &out, NULL), RR_CAN_ASM_COMPLETE);
    }
    /* extreme clocks do not overflow */
    {
        parts p5 = make(RR_CAN_STREAM_PLOT, 5, 5, 5);
        ck_assert_int_eq(rr_can_asm_push(&as, &p5.a, INT64_MIN, &out, NULL), RR_CAN_ASM_WAITING);
        ck_assert_int_eq(rr_can_asm_push(&as, &p5.b, INT64_MAX, &out, NULL), RR_CAN_E_LATE);
    }
}
END_TEST

START_TEST(test_expire)
{
    parts p0 = make(RR_CAN_STREAM_PLOT, 0, 1, 1), p1 = make(RR_CAN_STREAM_CORR, 1, 1, 1),
          p2 = make(RR_CAN_STREAM_PLOT, 2, 1, 1);
    ck_assert_int_eq(rr_can_asm_init(&as, 1000), RR_CAN_OK);
    ck_assert_int_eq(rr_can_asm_push(&as, &p0.a, 0, &out, NULL), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(rr_can_asm_push(&as, &p1.a, 500, &out, NULL), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(rr_can_asm_push(&as, &p2.a, 1200, &out, NULL), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(rr_can_asm_expire(&as, 1000), 0);  /* exactly max_gap: kept */
    ck_assert_int_eq(rr_can_asm_expire(&as, 1600), 2);  /* p0 (1600 us) and p1 (1100 us) */
    ck_assert_uint_eq(as.stats.incomplete, 2);
    ck_assert_int_eq(rr_can_asm_push(&as, &p0.b, 1601, &out, NULL), RR_CAN_E_NO_A);
    ck_assert_int_eq(rr_can_asm_push(&as, &p2.b, 1602, &out, NULL), RR_CAN_ASM_COMPLETE);
    ck_assert_int_eq(rr_can_asm_expire(NULL, 0), RR_CAN_E_ARG);
    /* without a gap limit nothing expires */
    ck_assert_int_eq(rr_can_asm_init(&as, 0), RR_CAN_OK);
    ck_assert_int_eq(rr_can_asm_push(&as, &p0.a, 0, &out, NULL), RR_CAN_ASM_WAITING);
    ck_assert_int_eq(rr_can_asm_expire(&as, INT64_MAX), 0);
}
END_TEST

START_TEST(test_invalid_and_foreign_frames)
{
    parts p = make(RR_CAN_STREAM_PLOT, 1, 1, 1);
    rr_can_frame bad, f;
    rr_can_plot sentinel;
    rr_can_bias b;
    memset(&sentinel, 0x42, sizeof(sentinel));
    out = sentinel;
    ck_assert_int_eq(push(&p.a), RR_CAN_ASM_WAITING);
    /* a corrupted B (elevation raw 0x7FFF) is rejected and does not drop the pending A */
    bad = p.b;
    bad.data[5] = 0xFF;
    bad.data[6] = 0x7F;
    ck_assert_int_eq(push(&bad), RR_CAN_E_RANGE);
    bad = p.b;
    bad.len = 6;
    ck_assert_int_eq(push(&bad), RR_CAN_E_DLC);
    bad = p.b;
    bad.flags = RR_CAN_FLAG_FD;
    ck_assert_int_eq(push(&bad), RR_CAN_E_FLAGS);
    ck_assert_uint_eq(as.stats.invalid, 3);
    ck_assert_mem_eq(&out, &sentinel, sizeof(out));
    ck_assert_int_eq(push(&p.b), RR_CAN_ASM_COMPLETE);
    /* not plots */
    memset(&b, 0, sizeof(b));
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    ck_assert_int_eq(push(&f), RR_CAN_E_NOT_PLOT);
    f.id = 0x700;
    ck_assert_int_eq(push(&f), RR_CAN_E_NOT_PLOT);
    f.id = 0x123;
    ck_assert_int_eq(push(&f), RR_CAN_E_ID);
    f.flags = RR_CAN_FLAG_ERR;
    ck_assert_int_eq(push(&f), RR_CAN_E_FLAGS);
    ck_assert_uint_eq(as.stats.invalid, 3);
    /* arguments */
    ck_assert_int_eq(rr_can_asm_push(NULL, &p.a, 0, &out, NULL), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_asm_push(&as, NULL, 0, &out, NULL), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_asm_push(&as, &p.a, 0, NULL, NULL), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_asm_init(NULL, 0), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_asm_init(&as, -1), RR_CAN_E_ARG);
}
END_TEST

START_TEST(test_long_lossy_stream)
{
    /* 8 radars x 200 plots, round-robin interleaved; drop every 7th frame and
     * repeat every 11th. Every complete plot must be one that was sent whole
     * (its A and B both delivered), and every such plot must come out. */
    unsigned sent_whole = 0, frames = 0, n, r;
    unsigned complete = 0;
    for (n = 0; n < 200; n++) {
        for (r = 0; r < 8; r++) {
            parts p = make(RR_CAN_STREAM_PLOT, r, n % 16, n);
            int a_ok, b_ok, st;
            frames++;
            a_ok = frames % 7 != 0;
            if (a_ok) {
                push(&p.a);
                if (frames % 11 == 0) {
                    ck_assert_int_eq(push(&p.a), RR_CAN_E_DUP);
                }
            }
            frames++;
            b_ok = frames % 7 != 0;
            if (b_ok) {
                st = push(&p.b);
                if (a_ok) {
                    ck_assert_int_eq(st, RR_CAN_ASM_COMPLETE);
                    ck_assert_uint_eq(out.radar, r);
                    ck_assert_uint_eq(out.track, 100 + n);
                    complete++;
                } else {
                    ck_assert_int_lt(st, 0);
                }
                if (frames % 11 == 0) {
                    ck_assert_int_eq(push(&p.b), RR_CAN_E_DUP);
                }
            }
            sent_whole += (unsigned)(a_ok && b_ok);
        }
    }
    ck_assert_uint_eq(complete, sent_whole);
    ck_assert_uint_eq(as.stats.complete, sent_whole);
    ck_assert_uint_gt(as.stats.incomplete + as.stats.no_a + as.stats.mismatch, 0);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("can_assembler");
    TCase *tc = tcase_create("rules");
    tcase_add_checked_fixture(tc, setup, NULL);
    tcase_add_test(tc, test_pair_completes);
    tcase_add_test(tc, test_lost_b_gives_incomplete);
    tcase_add_test(tc, test_lost_a_gives_no_a);
    tcase_add_test(tc, test_counter_mismatch_drops_both);
    tcase_add_test(tc, test_duplicates);
    tcase_add_test(tc, test_same_counter_different_content_is_not_duplicate);
    tcase_add_test(tc, test_radars_interleave);
    tcase_add_test(tc, test_streams_are_separate);
    tcase_add_test(tc, test_fd_plots);
    tcase_add_test(tc, test_late_b);
    tcase_add_test(tc, test_expire);
    tcase_add_test(tc, test_invalid_and_foreign_frames);
    tcase_add_test(tc, test_long_lossy_stream);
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
