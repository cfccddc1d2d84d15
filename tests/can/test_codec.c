/*
 * Unit tests of the CAN frame codec (include/radreg/can_codec.h): round trips,
 * hand-computed byte layouts, every boundary (min, max, one resolution step
 * beyond), NaN / infinity, and every rejection path of unpack.
 *
 * Expected bytes here are worked out by hand from the DBC layout (bit
 * positions and scales in drivers/can/radreg.dbc), not copied from the codec;
 * the agreement with cantools is tested separately (test_vectors.c).
 */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/can_codec.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define AZ_STEP (2.0 * PI / 65536.0)
#define EL_STEP (0.003 * DEG)
#define BIAS_ANG_STEP (0.0001 * DEG)
/* Representation error of a decoded value beyond its quantisation: about one
 * ulp of an angle near 2*pi in a float codec (RADREG_CAN_REAL_FLOAT). */
#define REPR_TOL(d) (RR_CAN_REAL_IS_FLOAT ? 1e-6 : (d))

static rr_can_plot_a plot_a(void)
{
    rr_can_plot_a a;
    memset(&a, 0, sizeof(a));
    a.radar = 2;
    a.counter = 7;
    a.track = 1234;
    a.timestamp_us = 1000000000123ll;
    return a;
}

static rr_can_plot_b plot_b(void)
{
    rr_can_plot_b b;
    memset(&b, 0, sizeof(b));
    b.radar = 2;
    b.counter = 7;
    b.range_m = 23456.5;
    b.azimuth_rad = 1.25;
    b.elevation_rad = 0.05;
    b.quality = 200;
    return b;
}

static rr_can_plot plot_fd(void)
{
    rr_can_plot p;
    memset(&p, 0, sizeof(p));
    p.radar = 5;
    p.counter = 15;
    p.track = 4095;
    p.timestamp_us = RR_CAN_TIMESTAMP_MAX;
    p.range_m = 100.0;
    p.azimuth_rad = 3.0;
    p.elevation_rad = -0.2;
    p.quality = 1;
    return p;
}

static rr_can_bias bias0(void)
{
    rr_can_bias b;
    memset(&b, 0, sizeof(b));
    b.radar = 3;
    b.page = RR_CAN_BIAS_PAGE_ESTIMATE;
    b.counter = 9;
    b.status = RR_CAN_BIAS_VALID;
    b.bias_range_m = -312.34;
    b.bias_azimuth_rad = 0.9 * DEG;
    b.bias_elevation_rad = -1.2 * DEG;
    return b;
}

static rr_can_bias bias1(void)
{
    rr_can_bias b;
    memset(&b, 0, sizeof(b));
    b.radar = 3;
    b.page = RR_CAN_BIAS_PAGE_STATISTICS;
    b.counter = 9;
    b.status = RR_CAN_BIAS_VALID;
    b.estimator = RR_CAN_EST_IGMSR_T;
    b.quality = 0.875;
    b.samples = 4000000000u;
    return b;
}

static rr_can_heartbeat hb(uint8_t page)
{
    rr_can_heartbeat h;
    memset(&h, 0, sizeof(h));
    h.page = page;
    h.state = RR_CAN_HB_RUNNING;
    h.sequence = 0xABCDEFu;
    if (page == RR_CAN_HB_INFO) {
        h.protocol_version = RR_CAN_PROTOCOL_VERSION;
        h.main_radar = 6;
    } else {
        h.count = 0xDEADBEEFu;
    }
    return h;
}

/* ---- hand-computed layouts ------------------------------------------------------- */

START_TEST(test_plot_a_layout)
{
    /* Counter 3 -> byte0 bits 0..3; Track 5 -> bits 4..15; Timestamp 1e9 =
     * 0x3B9ACA00 -> bytes 2..7 little-endian. */
    rr_can_plot_a a = plot_a();
    rr_can_frame f;
    const uint8_t want[8] = {0x53, 0x00, 0x00, 0xCA, 0x9A, 0x3B, 0x00, 0x00};
    a.radar = 4;
    a.counter = 3;
    a.track = 5;
    a.timestamp_us = 1000000000;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), 8);
    ck_assert_uint_eq(f.id, 0x104);
    ck_assert_uint_eq(f.len, 8);
    ck_assert_uint_eq(f.flags, 0);
    ck_assert_mem_eq(f.data, want, 8);
}
END_TEST

START_TEST(test_plot_b_layout)
{
    /* Counter 0xA; Range 1000 m = raw 2000 = 0x007D0 in bits 4..23;
     * Azimuth 90 deg = raw 16384 = 0x4000 in bits 24..39;
     * Elevation -1.5 deg = raw -500 = 0xFE0C in bits 40..55; Quality 0x7F. */
    rr_can_plot_b b = plot_b();
    rr_can_frame f;
    const uint8_t want[8] = {0x0A, 0x7D, 0x00, 0x00, 0x40, 0x0C, 0xFE, 0x7F};
    b.radar = 0;
    b.counter = 0xA;
    b.range_m = 1000.0;
    b.azimuth_rad = PI / 2.0;
    b.elevation_rad = -1.5 * DEG;
    b.quality = 0x7F;
    ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
    ck_assert_uint_eq(f.id, 0x108);
    ck_assert_mem_eq(f.data, want, 8);
}
END_TEST

START_TEST(test_plot_fd_layout)
{
    /* bytes 0..7 as part A, bytes 8..15 as part B with a zero counter nibble */
    rr_can_plot p = plot_fd();
    rr_can_frame f;
    const uint8_t want[16] = {0x53, 0x00, 0x00, 0xCA, 0x9A, 0x3B, 0x00, 0x00,
                              0x00, 0x7D, 0x00, 0x00, 0x40, 0x0C, 0xFE, 0x7F};
    int i;
    p.radar = 7;
    p.counter = 3;
    p.track = 5;
    p.timestamp_us = 1000000000;
    p.range_m = 1000.0;
    p.azimuth_rad = PI / 2.0;
    p.elevation_rad = -1.5 * DEG;
    p.quality = 0x7F;
    ck_assert_int_eq(rr_can_plot_fd_pack(&p, &f), 16);
    ck_assert_uint_eq(f.id, 0x117);
    ck_assert_uint_eq(f.len, 16);
    ck_assert_uint_eq(f.flags, RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS);
    ck_assert_mem_eq(f.data, want, 16);
    for (i = 16; i < RR_CAN_MAX_DLEN; i++) {
        ck_assert_uint_eq(f.data[i], 0);
    }
}
END_TEST

START_TEST(test_bias_layout)
{
    /* Page 0, Counter 1, Status 2 -> byte0 = 0 | 1<<2 | 2<<6 = 0x84.
     * BiasRange -0.01 m = raw -1: bits 8..27 all ones.
     * BiasAzimuth +0.0001 deg = raw 1: bit 28. BiasElevation raw 0. */
    rr_can_bias b = bias0();
    rr_can_frame f;
    const uint8_t want[8] = {0x84, 0xFF, 0xFF, 0x1F, 0x00, 0x00, 0x00, 0x00};
    b.radar = 1;
    b.counter = 1;
    b.status = 2;
    b.bias_range_m = -0.01;
    b.bias_azimuth_rad = 0.0001 * DEG;
    b.bias_elevation_rad = 0.0;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    ck_assert_uint_eq(f.id, 0x201);
    ck_assert_mem_eq(f.data, want, 8);
}
END_TEST

START_TEST(test_bias_stats_layout)
{
    /* Page 1, Counter 0, Status 1 -> byte0 = 1 | 1<<6 = 0x41; Estimator 5 in
     * bits 8..10, Quality 1.0 = raw 1000 = 0x3E8 in bits 11..20:
     * bits 8..20 = 5 | 1000<<3 = 0x1F45 -> bytes 0x45 0x1F; Samples 0x01020304. */
    rr_can_bias b = bias1();
    rr_can_frame f;
    const uint8_t want[8] = {0x41, 0x45, 0x1F, 0x00, 0x04, 0x03, 0x02, 0x01};
    b.counter = 0;
    b.status = 1;
    b.estimator = 5;
    b.quality = 1.0;
    b.samples = 0x01020304u;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    ck_assert_mem_eq(f.data, want, 8);
}
END_TEST

START_TEST(test_heartbeat_layout)
{
    /* Page 0, State 2 -> byte0 0x20; Sequence 0x123456 in bytes 1..3;
     * ProtocolVersion 1 in byte 4; MainRadar 5 in bits 40..42. */
    rr_can_heartbeat h = hb(RR_CAN_HB_INFO);
    rr_can_frame f;
    const uint8_t want0[8] = {0x20, 0x56, 0x34, 0x12, 0x01, 0x05, 0x00, 0x00};
    const uint8_t want9[8] = {0x19, 0x00, 0x00, 0x00, 0xEF, 0xBE, 0xAD, 0xDE};
    h.state = 2;
    h.sequence = 0x123456u;
    h.protocol_version = 1;
    h.main_radar = 5;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), 8);
    ck_assert_uint_eq(f.id, 0x700);
    ck_assert_mem_eq(f.data, want0, 8);
    h = hb(RR_CAN_HB_KERNEL_DROPS);
    h.state = 1;
    h.sequence = 0;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), 8);
    ck_assert_mem_eq(f.data, want9, 8);
}
END_TEST

/* ---- round trips -------------------------------------------------------------------- */

START_TEST(test_round_trip_plots)
{
    rr_can_plot_a a = plot_a(), a2;
    rr_can_plot_b b = plot_b(), b2;
    rr_can_plot p = plot_fd(), p2;
    rr_can_frame f, g;

    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), 8);
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &a2), 8);
    ck_assert_uint_eq(a2.radar, a.radar);
    ck_assert_uint_eq(a2.counter, a.counter);
    ck_assert_uint_eq(a2.track, a.track);
    ck_assert_int_eq(a2.timestamp_us, a.timestamp_us);

    ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), 8);
    ck_assert_uint_eq(b2.radar, b.radar);
    ck_assert_uint_eq(b2.counter, b.counter);
    ck_assert_uint_eq(b2.quality, b.quality);
    ck_assert_double_eq_tol(b2.range_m, b.range_m, 0.25 + 1e-9);
    ck_assert_double_eq_tol(b2.azimuth_rad, b.azimuth_rad, AZ_STEP / 2 + REPR_TOL(1e-15));
    ck_assert_double_eq_tol(b2.elevation_rad, b.elevation_rad, EL_STEP / 2 + REPR_TOL(1e-15));
    /* a decoded value is on the grid: packing it again gives the same bytes */
    ck_assert_int_eq(rr_can_plot_b_pack(&b2, &g), 8);
    ck_assert_mem_eq(f.data, g.data, 8);

    ck_assert_int_eq(rr_can_plot_fd_pack(&p, &f), 16);
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &p2), 16);
    ck_assert_uint_eq(p2.radar, p.radar);
    ck_assert_uint_eq(p2.counter, p.counter);
    ck_assert_uint_eq(p2.track, p.track);
    ck_assert_int_eq(p2.timestamp_us, p.timestamp_us);
    ck_assert_uint_eq(p2.quality, p.quality);
    ck_assert_double_eq_tol(p2.range_m, p.range_m, 0.25 + 1e-9);
    ck_assert_double_eq_tol(p2.azimuth_rad, p.azimuth_rad, AZ_STEP / 2 + REPR_TOL(1e-15));
    ck_assert_double_eq_tol(p2.elevation_rad, p.elevation_rad, EL_STEP / 2 + REPR_TOL(1e-15));
    ck_assert_int_eq(rr_can_plot_fd_pack(&p2, &g), 16);
    ck_assert_mem_eq(f.data, g.data, 16);
}
END_TEST

START_TEST(test_round_trip_corrplots)
{
    rr_can_plot_a a = plot_a(), a2;
    rr_can_plot_b b = plot_b(), b2;
    rr_can_plot p = plot_fd(), p2;
    rr_can_frame f;
    ck_assert_int_eq(rr_can_corrplot_a_pack(&a, &f), 8);
    ck_assert_uint_eq(f.id, 0x180u + a.radar);
    ck_assert_int_eq(rr_can_corrplot_a_unpack(&f, &a2), 8);
    ck_assert_int_eq(a2.timestamp_us, a.timestamp_us);
    /* the plain PlotA decoder must refuse a CorrPlotA frame */
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &a2), RR_CAN_E_ID);
    ck_assert_int_eq(rr_can_corrplot_b_pack(&b, &f), 8);
    ck_assert_uint_eq(f.id, 0x188u + b.radar);
    ck_assert_int_eq(rr_can_corrplot_b_unpack(&f, &b2), 8);
    ck_assert_double_eq_tol(b2.range_m, b.range_m, 0.25 + 1e-9);
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), RR_CAN_E_ID);
    ck_assert_int_eq(rr_can_corrplot_fd_pack(&p, &f), 16);
    ck_assert_uint_eq(f.id, 0x190u + p.radar);
    ck_assert_int_eq(rr_can_corrplot_fd_unpack(&f, &p2), 16);
    ck_assert_double_eq_tol(p2.azimuth_rad, p.azimuth_rad, AZ_STEP / 2 + REPR_TOL(1e-15));
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &p2), RR_CAN_E_ID);
}
END_TEST

START_TEST(test_round_trip_bias_heartbeat)
{
    rr_can_bias b = bias0(), b2;
    rr_can_heartbeat h, h2;
    rr_can_frame f;
    unsigned page;

    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    memset(&b2, 0x5A, sizeof(b2));
    ck_assert_int_eq(rr_can_bias_unpack(&f, &b2), 8);
    ck_assert_uint_eq(b2.radar, 3);
    ck_assert_uint_eq(b2.page, 0);
    ck_assert_uint_eq(b2.counter, 9);
    ck_assert_uint_eq(b2.status, RR_CAN_BIAS_VALID);
    ck_assert_double_eq_tol(b2.bias_range_m, b.bias_range_m, 0.005 + 1e-9);
    ck_assert_double_eq_tol(b2.bias_azimuth_rad, b.bias_azimuth_rad, BIAS_ANG_STEP / 2 + REPR_TOL(1e-15));
    ck_assert_double_eq_tol(b2.bias_elevation_rad, b.bias_elevation_rad, BIAS_ANG_STEP / 2 + REPR_TOL(1e-15));
    /* the other page's fields are zero */
    ck_assert_uint_eq(b2.samples, 0);
    ck_assert_uint_eq(b2.estimator, 0);
    ck_assert(b2.quality == 0.0);

    b = bias1();
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    memset(&b2, 0x5A, sizeof(b2));
    ck_assert_int_eq(rr_can_bias_unpack(&f, &b2), 8);
    ck_assert_uint_eq(b2.page, 1);
    ck_assert_uint_eq(b2.estimator, RR_CAN_EST_IGMSR_T);
    ck_assert_uint_eq(b2.samples, 4000000000u);
    ck_assert_double_eq_tol(b2.quality, 0.875, 0.0005 + 1e-12);
    ck_assert(b2.bias_range_m == 0.0 && b2.bias_azimuth_rad == 0.0 && b2.bias_elevation_rad == 0.0);

    for (page = 0; page < RR_CAN_HB_PAGE_COUNT; page++) {
        h = hb((uint8_t)page);
        h.count = 1000u + page;
        ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), 8);
        memset(&h2, 0x5A, sizeof(h2));
        ck_assert_int_eq(rr_can_heartbeat_unpack(&f, &h2), 8);
        ck_assert_uint_eq(h2.page, page);
        ck_assert_uint_eq(h2.state, h.state);
        ck_assert_uint_eq(h2.sequence, h.sequence);
        if (page == 0) {
            ck_assert_uint_eq(h2.protocol_version, RR_CAN_PROTOCOL_VERSION);
            ck_assert_uint_eq(h2.main_radar, 6);
            ck_assert_uint_eq(h2.count, 0);
        } else {
            ck_assert_uint_eq(h2.count, 1000u + page);
            ck_assert_uint_eq(h2.protocol_version, 0);
        }
    }
}
END_TEST

START_TEST(test_pack_parts)
{
    rr_can_plot p = plot_fd();
    rr_can_plot_a a, a2;
    rr_can_plot_b b, b2;
    rr_can_frame fa, fb, ga, gb;
    p.timestamp_us = 123456789;
    ck_assert_int_eq(rr_can_plot_pack_parts(&p, RR_CAN_STREAM_PLOT, &fa, &fb), 8);
    ck_assert_uint_eq(fa.id, 0x105);
    ck_assert_uint_eq(fb.id, 0x10D);
    ck_assert_int_eq(rr_can_plot_a_unpack(&fa, &a), 8);
    ck_assert_int_eq(rr_can_plot_b_unpack(&fb, &b), 8);
    ck_assert_int_eq(a.timestamp_us, 123456789);
    ck_assert_uint_eq(a.counter, b.counter);
    ck_assert_double_eq_tol(b.elevation_rad, p.elevation_rad, EL_STEP / 2 + REPR_TOL(1e-15));
    ck_assert_int_eq(rr_can_plot_pack_parts(&p, RR_CAN_STREAM_CORR, &ga, &gb), 8);
    ck_assert_uint_eq(ga.id, 0x185);
    ck_assert_uint_eq(gb.id, 0x18D);
    ck_assert_int_eq(rr_can_corrplot_a_unpack(&ga, &a2), 8);
    ck_assert_int_eq(rr_can_corrplot_b_unpack(&gb, &b2), 8);
    ck_assert_mem_eq(fa.data, ga.data, 8);
    ck_assert_mem_eq(fb.data, gb.data, 8);
    ck_assert_int_eq(rr_can_plot_pack_parts(&p, 2, &fa, &fb), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_plot_pack_parts(&p, RR_CAN_STREAM_PLOT, &fa, &fa), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_plot_pack_parts(NULL, RR_CAN_STREAM_PLOT, &fa, &fb), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_plot_pack_parts(&p, RR_CAN_STREAM_PLOT, NULL, &fb), RR_CAN_E_ARG);
    /* an invalid B signal leaves both outputs untouched */
    p.range_m = -1.0;
    memset(&ga, 0x11, sizeof(ga));
    memcpy(&gb, &ga, sizeof(gb));
    ck_assert_int_eq(rr_can_plot_pack_parts(&p, RR_CAN_STREAM_PLOT, &fa, &fb), RR_CAN_E_RANGE);
    memcpy(&fa, &ga, sizeof(fa));
    ck_assert_int_eq(rr_can_plot_pack_parts(&p, RR_CAN_STREAM_PLOT, &ga, &gb), RR_CAN_E_RANGE);
    ck_assert_mem_eq(&ga, &fa, sizeof(ga));
    ck_assert_mem_eq(&gb, &fa, sizeof(gb));
}
END_TEST

/* ---- boundaries of pack ------------------------------------------------------------- */

static int pack_b_with(double r, double az, double el)
{
    rr_can_plot_b b = plot_b();
    rr_can_frame f;
    b.range_m = r;
    b.azimuth_rad = az;
    b.elevation_rad = el;
    return rr_can_plot_b_pack(&b, &f);
}

START_TEST(test_plot_b_boundaries)
{
    ck_assert_int_eq(pack_b_with(0.0, 1, 0), 8);
    ck_assert_int_eq(pack_b_with(RR_CAN_RANGE_MAX_M, 1, 0), 8);
    ck_assert_int_eq(pack_b_with(RR_CAN_RANGE_MAX_M + 0.5, 1, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(RR_CAN_RANGE_MAX_M + 0.1, 1, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(-0.5, 1, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(-0.01, 1, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(1, 0.0, 0), 8);
    ck_assert_int_eq(pack_b_with(1, 2.0 * PI - AZ_STEP, 0), 8);
    ck_assert_int_eq(pack_b_with(1, 2.0 * PI, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(1, -1e-9, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(1, -AZ_STEP, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(1, 1, PI / 2.0), 8);
    ck_assert_int_eq(pack_b_with(1, 1, -PI / 2.0), 8);
    ck_assert_int_eq(pack_b_with(1, 1, PI / 2.0 + EL_STEP), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(1, 1, -PI / 2.0 - EL_STEP), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(1, 1, PI / 2.0 + EL_STEP * 0.4), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_b_with(NAN, 1, 0), RR_CAN_E_NONFINITE);
    ck_assert_int_eq(pack_b_with(INFINITY, 1, 0), RR_CAN_E_NONFINITE);
    ck_assert_int_eq(pack_b_with(1, NAN, 0), RR_CAN_E_NONFINITE);
    ck_assert_int_eq(pack_b_with(1, -INFINITY, 0), RR_CAN_E_NONFINITE);
    ck_assert_int_eq(pack_b_with(1, 1, NAN), RR_CAN_E_NONFINITE);
    ck_assert_int_eq(pack_b_with(1, 1, INFINITY), RR_CAN_E_NONFINITE);
}
END_TEST

START_TEST(test_plot_b_extremes_decode)
{
    rr_can_plot_b b = plot_b(), b2;
    rr_can_frame f;
    b.range_m = RR_CAN_RANGE_MAX_M;
    b.azimuth_rad = 2.0 * PI - AZ_STEP;
    b.elevation_rad = PI / 2.0;
    ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), 8);
    ck_assert(b2.range_m == RR_CAN_RANGE_MAX_M);
    ck_assert_double_eq_tol(b2.azimuth_rad, 2.0 * PI - AZ_STEP, REPR_TOL(1e-12));
    ck_assert_double_eq_tol(b2.elevation_rad, PI / 2.0, REPR_TOL(1e-12));
    b.elevation_rad = -PI / 2.0;
    ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), 8);
    ck_assert_double_eq_tol(b2.elevation_rad, -PI / 2.0, REPR_TOL(1e-12));
}
END_TEST

START_TEST(test_azimuth_wraps)
{
    /* within half a step below 2*pi the nearest grid point is 2*pi == 0 */
    rr_can_plot_b b = plot_b(), b2;
    rr_can_frame f;
    b.azimuth_rad = 2.0 * PI - AZ_STEP * 0.25;
    ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
    ck_assert_uint_eq(f.data[3], 0);
    ck_assert_uint_eq(f.data[4], 0);
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), 8);
    ck_assert(b2.azimuth_rad == 0.0);
}
END_TEST

START_TEST(test_round_half_even)
{
    /* 0.25 m is raw 0.5 -> 0; 0.75 -> 1.5 -> 2; 1.25 -> 2.5 -> 2 (as cantools) */
    rr_can_plot_b b2;
    rr_can_frame f;
    ck_assert_int_eq(pack_b_with(0.25, 1, 0), 8);
    {
        rr_can_plot_b b = plot_b();
        b.range_m = 0.25;
        ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
        ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), 8);
        ck_assert(b2.range_m == 0.0);
        b.range_m = 0.75;
        ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
        ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), 8);
        ck_assert(b2.range_m == 1.0);
        b.range_m = 1.25;
        ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
        ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), 8);
        ck_assert(b2.range_m == 1.0);
        b.range_m = 1.2500001;
        ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
        ck_assert_int_eq(rr_can_plot_b_unpack(&f, &b2), 8);
        ck_assert(b2.range_m == 1.5);
    }
}
END_TEST

START_TEST(test_plot_a_boundaries)
{
    rr_can_plot_a a = plot_a();
    rr_can_frame f, before;
    a.counter = 15;
    a.track = 4095;
    a.timestamp_us = RR_CAN_TIMESTAMP_MAX;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), 8);
    a.timestamp_us = 0;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), 8);
    memset(&before, 0x77, sizeof(before));
    f = before;
    a = plot_a();
    a.counter = 16;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), RR_CAN_E_RANGE);
    a = plot_a();
    a.track = 4096;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), RR_CAN_E_RANGE);
    a = plot_a();
    a.timestamp_us = RR_CAN_TIMESTAMP_MAX + 1;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), RR_CAN_E_RANGE);
    a.timestamp_us = -1;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), RR_CAN_E_RANGE);
    a = plot_a();
    a.radar = 8;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &f), RR_CAN_E_ARG);
    ck_assert_mem_eq(&f, &before, sizeof(f)); /* untouched on every error */
    ck_assert_int_eq(rr_can_plot_a_pack(NULL, &f), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_plot_a_pack(&a, NULL), RR_CAN_E_ARG);
}
END_TEST

START_TEST(test_plot_fd_boundaries)
{
    rr_can_plot p = plot_fd();
    rr_can_frame f;
    p.counter = 16;
    ck_assert_int_eq(rr_can_plot_fd_pack(&p, &f), RR_CAN_E_RANGE);
    p = plot_fd();
    p.elevation_rad = PI / 2.0 + EL_STEP;
    ck_assert_int_eq(rr_can_plot_fd_pack(&p, &f), RR_CAN_E_RANGE);
    p = plot_fd();
    p.range_m = NAN;
    ck_assert_int_eq(rr_can_plot_fd_pack(&p, &f), RR_CAN_E_NONFINITE);
    p = plot_fd();
    p.radar = 200;
    ck_assert_int_eq(rr_can_corrplot_fd_pack(&p, &f), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_corrplot_fd_pack(NULL, &f), RR_CAN_E_ARG);
}
END_TEST

static int pack_bias0(double r, double az, double el)
{
    rr_can_bias b = bias0();
    rr_can_frame f;
    b.bias_range_m = r;
    b.bias_azimuth_rad = az;
    b.bias_elevation_rad = el;
    return rr_can_bias_pack(&b, &f);
}

START_TEST(test_bias_boundaries)
{
    const double amax = 131071 * BIAS_ANG_STEP, amin = -131072 * BIAS_ANG_STEP;
    rr_can_bias b;
    rr_can_frame f;
    ck_assert_int_eq(pack_bias0(RR_CAN_BIAS_RANGE_MAX_M, amax, amax), 8);
    ck_assert_int_eq(pack_bias0(RR_CAN_BIAS_RANGE_MIN_M, amin, amin), 8);
    ck_assert_int_eq(pack_bias0(RR_CAN_BIAS_RANGE_MAX_M + 0.01, 0, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_bias0(RR_CAN_BIAS_RANGE_MIN_M - 0.01, 0, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_bias0(0, amax + BIAS_ANG_STEP, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_bias0(0, amin - BIAS_ANG_STEP, 0), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_bias0(0, 0, amax + BIAS_ANG_STEP), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_bias0(0, 0, amin - BIAS_ANG_STEP), RR_CAN_E_RANGE);
    ck_assert_int_eq(pack_bias0(NAN, 0, 0), RR_CAN_E_NONFINITE);
    ck_assert_int_eq(pack_bias0(0, INFINITY, 0), RR_CAN_E_NONFINITE);
    ck_assert_int_eq(pack_bias0(0, 0, -INFINITY), RR_CAN_E_NONFINITE);

    b = bias0();
    b.counter = 16;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), RR_CAN_E_RANGE);
    b = bias0();
    b.status = 4;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), RR_CAN_E_RANGE);
    b = bias0();
    b.page = 2;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), RR_CAN_E_MUX);
    b = bias0();
    b.radar = 8;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_bias_pack(NULL, &f), RR_CAN_E_ARG);

    b = bias1();
    b.quality = 0.0;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    b.quality = 1.0;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    b.quality = 1.001;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), RR_CAN_E_RANGE);
    b.quality = -0.001;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), RR_CAN_E_RANGE);
    b.quality = NAN;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), RR_CAN_E_NONFINITE);
    b = bias1();
    b.estimator = RR_CAN_EST_MAX;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    b.estimator = RR_CAN_EST_MAX + 1;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), RR_CAN_E_RANGE);
    b = bias1();
    b.samples = 0xFFFFFFFFu;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
    /* page 1 ignores the page 0 fields, even invalid ones */
    b.bias_range_m = NAN;
    ck_assert_int_eq(rr_can_bias_pack(&b, &f), 8);
}
END_TEST

START_TEST(test_heartbeat_boundaries)
{
    rr_can_heartbeat h = hb(RR_CAN_HB_TX_DROPS);
    rr_can_frame f;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), 8);
    h.page = RR_CAN_HB_PAGE_COUNT;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), RR_CAN_E_MUX);
    h = hb(1);
    h.state = 3;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), 8);
    h.state = 4;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), RR_CAN_E_RANGE);
    h = hb(1);
    h.sequence = RR_CAN_HB_SEQUENCE_MAX;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), 8);
    h.sequence = RR_CAN_HB_SEQUENCE_MAX + 1u;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), RR_CAN_E_RANGE);
    h = hb(0);
    h.main_radar = 7;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), 8);
    h.main_radar = 8;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &f), RR_CAN_E_RANGE);
    ck_assert_int_eq(rr_can_heartbeat_pack(NULL, &f), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, NULL), RR_CAN_E_ARG);
}
END_TEST

/* ---- rejection paths of unpack -------------------------------------------------- */

START_TEST(test_unpack_rejections_classic)
{
    rr_can_plot_a a = plot_a(), out, sentinel;
    rr_can_frame good, f;
    ck_assert_int_eq(rr_can_plot_a_pack(&a, &good), 8);
    memset(&sentinel, 0x3C, sizeof(sentinel));
    out = sentinel;

    f = good;
    f.id = 0x10A; /* a PlotB id */
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_ID);
    f.id = 0x0FF; /* not in the protocol */
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_ID);
    f = good;
    f.flags = RR_CAN_FLAG_EFF;
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_ID);
    f = good;
    f.flags = RR_CAN_FLAG_ERR;
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_FLAGS);
    f = good;
    f.flags = RR_CAN_FLAG_RTR;
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_FLAGS);
    f = good;
    f.flags = RR_CAN_FLAG_FD; /* a classic message in an FD frame */
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_FLAGS);
    f = good;
    f.flags = RR_CAN_FLAG_BRS;
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_FLAGS);
    f = good;
    f.flags = 0x80; /* unknown flag bit */
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_FLAGS);
    f = good;
    f.len = 7;
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_DLC);
    f.len = 0;
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_DLC);
    f.len = 12;
    ck_assert_int_eq(rr_can_plot_a_unpack(&f, &out), RR_CAN_E_DLC);
    ck_assert_int_eq(rr_can_plot_a_unpack(NULL, &out), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_plot_a_unpack(&good, NULL), RR_CAN_E_ARG);
    ck_assert_mem_eq(&out, &sentinel, sizeof(out));
}
END_TEST

START_TEST(test_unpack_rejections_fd)
{
    rr_can_plot p = plot_fd(), out, sentinel;
    rr_can_frame good, f;
    ck_assert_int_eq(rr_can_plot_fd_pack(&p, &good), 16);
    memset(&sentinel, 0x3C, sizeof(sentinel));
    out = sentinel;
    f = good;
    f.flags = 0; /* an FD message in a classic frame */
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &out), RR_CAN_E_FLAGS);
    f = good;
    f.flags = RR_CAN_FLAG_FD | RR_CAN_FLAG_RTR;
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &out), RR_CAN_E_FLAGS);
    f = good;
    f.len = 20;
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &out), RR_CAN_E_DLC);
    f.len = 8;
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &out), RR_CAN_E_DLC);
    f = good;
    f.data[13] = 0x75; /* elevation raw 0x7530 + 1 = 30001 */
    f.data[13] = 0x31;
    f.data[14] = 0x75;
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &out), RR_CAN_E_RANGE);
    ck_assert_mem_eq(&out, &sentinel, sizeof(out));
    /* BRS and ESI do not matter; FD without BRS is fine */
    f = good;
    f.flags = RR_CAN_FLAG_FD | RR_CAN_FLAG_ESI;
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &out), 16);
    /* reserved bits 64..67 are ignored */
    f = good;
    f.data[8] = (uint8_t)(f.data[8] | 0x0F);
    ck_assert_int_eq(rr_can_plot_fd_unpack(&f, &out), 16);
    ck_assert_int_eq(out.timestamp_us, p.timestamp_us);
}
END_TEST

START_TEST(test_unpack_elevation_range)
{
    rr_can_plot_b b = plot_b(), out;
    rr_can_frame f;
    ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
    /* raw +30000 = 0x7530 accepted, 30001 and 32767 rejected; -30000 = 0x8AD0
     * accepted, -30001 = 0x8ACF and -32768 rejected */
    f.data[5] = 0x30;
    f.data[6] = 0x75;
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &out), 8);
    ck_assert_double_eq_tol(out.elevation_rad, PI / 2.0, REPR_TOL(1e-12));
    f.data[5] = 0x31;
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &out), RR_CAN_E_RANGE);
    f.data[5] = 0xFF;
    f.data[6] = 0x7F;
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &out), RR_CAN_E_RANGE);
    f.data[5] = 0xD0;
    f.data[6] = 0x8A;
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &out), 8);
    ck_assert_double_eq_tol(out.elevation_rad, -PI / 2.0, REPR_TOL(1e-12));
    f.data[5] = 0xCF;
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &out), RR_CAN_E_RANGE);
    f.data[5] = 0x00;
    f.data[6] = 0x80;
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &out), RR_CAN_E_RANGE);
}
END_TEST

/* +-90 degrees (raw +-30000, valid in the DBC) decodes to no more than pi/2
 * in magnitude (the value the core's [-pi/2, pi/2] check compares with), and
 * packs back to the same raw value. */
START_TEST(test_unpack_elevation_ends_within_half_pi)
{
    const rr_can_real half_pi = (rr_can_real)(PI / 2.0);
    rr_can_plot_b b = plot_b(), out;
    rr_can_frame f, g;
    ck_assert_int_eq(rr_can_plot_b_pack(&b, &f), 8);
    f.data[5] = 0x30; /* +30000 */
    f.data[6] = 0x75;
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &out), 8);
    ck_assert_msg(out.elevation_rad <= half_pi, "+90 deg decodes to %.17g > pi/2 = %.17g",
                  (double)out.elevation_rad, (double)half_pi);
    ck_assert(out.elevation_rad == half_pi);
    ck_assert_int_eq(rr_can_plot_b_pack(&out, &g), 8);
    ck_assert_mem_eq(g.data, f.data, 8);
    f.data[5] = 0xD0; /* -30000 */
    f.data[6] = 0x8A;
    ck_assert_int_eq(rr_can_plot_b_unpack(&f, &out), 8);
    ck_assert_msg(out.elevation_rad >= -half_pi, "-90 deg decodes to %.17g < -pi/2",
                  (double)out.elevation_rad);
    ck_assert(out.elevation_rad == -half_pi);
    ck_assert_int_eq(rr_can_plot_b_pack(&out, &g), 8);
    ck_assert_mem_eq(g.data, f.data, 8);
}
END_TEST

START_TEST(test_unpack_bias_rejections)
{
    rr_can_bias b = bias1(), out;
    rr_can_frame good, f;
    ck_assert_int_eq(rr_can_bias_pack(&b, &good), 8);
    f = good;
    f.data[0] = (uint8_t)((f.data[0] & ~3u) | 2u); /* page 2 */
    ck_assert_int_eq(rr_can_bias_unpack(&f, &out), RR_CAN_E_MUX);
    f.data[0] = (uint8_t)(f.data[0] | 3u); /* page 3 */
    ck_assert_int_eq(rr_can_bias_unpack(&f, &out), RR_CAN_E_MUX);
    f = good;
    /* every 3-bit estimator value is assigned: 6 and 7 decode as CVKF and IGMSR-A */
    f.data[1] = (uint8_t)((f.data[1] & ~7u) | 6u);
    ck_assert_int_eq(rr_can_bias_unpack(&f, &out), 8);
    ck_assert_uint_eq(out.estimator, RR_CAN_EST_CVKF);
    f.data[1] = (uint8_t)((f.data[1] & ~7u) | 7u);
    ck_assert_int_eq(rr_can_bias_unpack(&f, &out), 8);
    ck_assert_uint_eq(out.estimator, RR_CAN_EST_IGMSR_A);
    f = good;
    /* quality raw 1001 = 0x3E9 in bits 11..20 */
    f.data[1] = (uint8_t)((f.data[1] & 7u) | ((0x3E9u & 0x1Fu) << 3));
    f.data[2] = (uint8_t)((f.data[2] & ~0x1Fu) | (0x3E9u >> 5));
    ck_assert_int_eq(rr_can_bias_unpack(&f, &out), RR_CAN_E_RANGE);
    f = good;
    f.data[3] = 0xFF; /* reserved bits 24..31 of page 1 are ignored */
    ck_assert_int_eq(rr_can_bias_unpack(&f, &out), 8);
    ck_assert_uint_eq(out.samples, b.samples);
    f = good;
    f.id = 0x208; /* not a Bias id */
    ck_assert_int_eq(rr_can_bias_unpack(&f, &out), RR_CAN_E_ID);
    f = good;
    f.len = 9;
    ck_assert_int_eq(rr_can_bias_unpack(&f, &out), RR_CAN_E_DLC);
    ck_assert_int_eq(rr_can_bias_unpack(NULL, &out), RR_CAN_E_ARG);
}
END_TEST

START_TEST(test_unpack_heartbeat_rejections)
{
    rr_can_heartbeat h = hb(3), out;
    rr_can_frame good, f;
    ck_assert_int_eq(rr_can_heartbeat_pack(&h, &good), 8);
    f = good;
    f.data[0] = (uint8_t)((f.data[0] & 0xF0u) | (unsigned)RR_CAN_HB_PAGE_COUNT); /* the first reserved page */
    ck_assert_int_eq(rr_can_heartbeat_unpack(&f, &out), RR_CAN_E_MUX);
    f.data[0] = (uint8_t)((f.data[0] & 0xF0u) | 15u);
    ck_assert_int_eq(rr_can_heartbeat_unpack(&f, &out), RR_CAN_E_MUX);
    f = good;
    f.data[0] = (uint8_t)((f.data[0] & 0x8Fu) | (4u << 4)); /* state 4 */
    ck_assert_int_eq(rr_can_heartbeat_unpack(&f, &out), RR_CAN_E_RANGE);
    f = good;
    f.data[0] = (uint8_t)(f.data[0] | 0x80u); /* reserved bit 7 ignored */
    ck_assert_int_eq(rr_can_heartbeat_unpack(&f, &out), 8);
    f = good;
    f.id = 0x701;
    ck_assert_int_eq(rr_can_heartbeat_unpack(&f, &out), RR_CAN_E_ID);
    f = good;
    f.flags = RR_CAN_FLAG_FD;
    ck_assert_int_eq(rr_can_heartbeat_unpack(&f, &out), RR_CAN_E_FLAGS);
    ck_assert_int_eq(rr_can_heartbeat_unpack(&good, NULL), RR_CAN_E_ARG);
}
END_TEST

/* ---- classification and tables -------------------------------------------------- */

START_TEST(test_classify_all_ids)
{
    static const uint32_t base[RR_CAN_KIND_COUNT] = {0x100, 0x108, 0x110, 0x180,
                                                     0x188, 0x190, 0x200, 0x700, 0x210};
    rr_can_frame f;
    uint8_t radar = 99;
    uint32_t id;
    int k;
    unsigned r, known = 0;
    memset(&f, 0, sizeof(f));
    for (k = 0; k < RR_CAN_KIND_COUNT; k++) {
        for (r = 0; r < (k == RR_CAN_KIND_HEARTBEAT ? 1u : 8u); r++) {
            f.id = base[k] + r;
            ck_assert_int_eq(rr_can_classify(&f, &radar), k);
            ck_assert_uint_eq(radar, r);
            ck_assert_int_eq(rr_can_msg_id(k, r), (int32_t)(base[k] + r));
        }
        ck_assert_int_eq(rr_can_msg_len(k), (k == RR_CAN_KIND_PLOT_FD || k == RR_CAN_KIND_CORR_PLOT_FD) ? 16 : 8);
    }
    /* every other standard id is unknown: exactly 8*8 + 1 ids are known */
    for (id = 0; id <= 0x7FF; id++) {
        f.id = id;
        if (rr_can_classify(&f, NULL) >= 0) {
            known++;
        } else {
            ck_assert_int_eq(rr_can_classify(&f, &radar), RR_CAN_E_ID);
        }
    }
    ck_assert_uint_eq(known, 65);
    f.id = 0x100;
    f.flags = RR_CAN_FLAG_EFF;
    ck_assert_int_eq(rr_can_classify(&f, &radar), RR_CAN_E_ID);
    f.flags = RR_CAN_FLAG_ERR;
    ck_assert_int_eq(rr_can_classify(&f, &radar), RR_CAN_E_FLAGS);
    f.flags = 0;
    f.id = 0x800;
    ck_assert_int_eq(rr_can_classify(&f, &radar), RR_CAN_E_ID);
    ck_assert_int_eq(rr_can_classify(NULL, &radar), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_msg_id(RR_CAN_KIND_HEARTBEAT, 7), 0x700);
    ck_assert_int_eq(rr_can_msg_id(RR_CAN_KIND_PLOT_A, 8), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_msg_id(-1, 0), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_msg_id(RR_CAN_KIND_COUNT, 0), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_msg_len(RR_CAN_KIND_COUNT), RR_CAN_E_ARG);
    ck_assert_str_eq(rr_can_kind_name(RR_CAN_KIND_CORR_PLOT_FD), "CorrPlotFD");
    ck_assert_str_eq(rr_can_kind_name(99), "?");
}
END_TEST

START_TEST(test_status_strings)
{
    int s, t;
    for (s = 0; s > -RR_CAN_STATUS_COUNT; s--) {
        const char *str = rr_can_status_str(s);
        ck_assert_ptr_nonnull(str);
        ck_assert_str_ne(str, "unknown status");
        for (t = s - 1; t > -RR_CAN_STATUS_COUNT; t--) {
            ck_assert_str_ne(str, rr_can_status_str(t));
        }
    }
    ck_assert_str_eq(rr_can_status_str(-RR_CAN_STATUS_COUNT), "unknown status");
    ck_assert_str_eq(rr_can_status_str(1), "unknown status");
    ck_assert_str_eq(rr_can_status_str(RR_CAN_OK), "ok");
}
END_TEST

/* ---- Platform_R<n> (issue 13) ----------------------------------------------------- */

START_TEST(test_platform_roundtrip_and_range_checks)
{
    static const double max_value[RR_CAN_PLATFORM_PAGE_COUNT] = {
        RR_CAN_PLATFORM_SITE_MAX_M, RR_CAN_PLATFORM_SITE_MAX_M, RR_CAN_PLATFORM_SITE_MAX_M,
        RR_CAN_PLATFORM_TILT_MAX_DEG * 3.14159265358979323846 / 180.0,
        RR_CAN_PLATFORM_TILT_MAX_DEG * 3.14159265358979323846 / 180.0,
        RR_CAN_PLATFORM_CLOCK_MAX_S};
    static const double step[RR_CAN_PLATFORM_PAGE_COUNT] = {
        0.01, 0.01, 0.01, 1e-5 * 3.14159265358979323846 / 180.0,
        1e-5 * 3.14159265358979323846 / 180.0, 1e-4};
    rr_can_platform p, out;
    rr_can_frame f;
    uint8_t page;
    for (page = 0; page < RR_CAN_PLATFORM_PAGE_COUNT; page++) {
        memset(&p, 0, sizeof p);
        p.radar = 5;
        p.page = page;
        p.counter = 9;
        p.status = RR_CAN_PARAM_ESTIMATED;
        p.value = (rr_can_real)(-0.37 * max_value[page]);
        p.std_error = (rr_can_real)(0.011 * max_value[page]);
        ck_assert_int_eq(rr_can_platform_pack(&p, &f), 8);
        ck_assert_uint_eq(f.id, 0x215);
        ck_assert_int_eq(rr_can_platform_unpack(&f, &out), 8);
        ck_assert_uint_eq(out.radar, 5);
        ck_assert_uint_eq(out.page, page);
        ck_assert_uint_eq(out.counter, 9);
        ck_assert_uint_eq(out.status, RR_CAN_PARAM_ESTIMATED);
        ck_assert(fabs((double)out.value - (double)p.value) <= step[page]);
        ck_assert(fabs((double)out.std_error - (double)p.std_error) <= step[page]);
        /* beyond the range by two steps, a negative standard error, NaN */
        p.value = (rr_can_real)(max_value[page] + 2.0 * step[page]);
        ck_assert_int_eq(rr_can_platform_pack(&p, &f), RR_CAN_E_RANGE);
        p.value = 0;
        p.std_error = (rr_can_real)(-2.0 * step[page]);
        ck_assert_int_eq(rr_can_platform_pack(&p, &f), RR_CAN_E_RANGE);
        p.std_error = (rr_can_real)NAN;
        ck_assert_int_eq(rr_can_platform_pack(&p, &f), RR_CAN_E_NONFINITE);
    }
    memset(&p, 0, sizeof p);
    p.page = RR_CAN_PLATFORM_PAGE_COUNT;
    ck_assert_int_eq(rr_can_platform_pack(&p, &f), RR_CAN_E_MUX);
    p.page = 0;
    p.counter = 16;
    ck_assert_int_eq(rr_can_platform_pack(&p, &f), RR_CAN_E_RANGE);
    p.counter = 0;
    p.status = 4;
    ck_assert_int_eq(rr_can_platform_pack(&p, &f), RR_CAN_E_RANGE);
    p.status = 0;
    p.radar = 8;
    ck_assert_int_eq(rr_can_platform_pack(&p, &f), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_can_platform_pack(NULL, &f), RR_CAN_E_ARG);
    p.radar = 0;
    ck_assert_int_eq(rr_can_platform_pack(&p, &f), 8);
    /* undefined pages 6..15 */
    f.data[0] = (uint8_t)((f.data[0] & 0xF0u) | 6u);
    ck_assert_int_eq(rr_can_platform_unpack(&f, &out), RR_CAN_E_MUX);
    f.data[0] = (uint8_t)(f.data[0] | 15u);
    ck_assert_int_eq(rr_can_platform_unpack(&f, &out), RR_CAN_E_MUX);
    /* wrong length, a Bias frame, FD flag */
    f.data[0] = (uint8_t)(f.data[0] & 0xF0u);
    f.len = 7;
    ck_assert_int_eq(rr_can_platform_unpack(&f, &out), RR_CAN_E_DLC);
    f.len = 8;
    f.id = 0x200;
    ck_assert_int_eq(rr_can_platform_unpack(&f, &out), RR_CAN_E_ID);
    f.id = 0x210;
    f.flags = RR_CAN_FLAG_FD;
    ck_assert_int_eq(rr_can_platform_unpack(&f, &out), RR_CAN_E_FLAGS);
    ck_assert_int_eq(rr_can_platform_unpack(NULL, &out), RR_CAN_E_ARG);
    ck_assert_str_eq(rr_can_kind_name(RR_CAN_KIND_PLATFORM), "Platform");
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("can_codec");
    TCase *tc = tcase_create("layout");
    tcase_add_test(tc, test_plot_a_layout);
    tcase_add_test(tc, test_plot_b_layout);
    tcase_add_test(tc, test_plot_fd_layout);
    tcase_add_test(tc, test_bias_layout);
    tcase_add_test(tc, test_bias_stats_layout);
    tcase_add_test(tc, test_heartbeat_layout);
    suite_add_tcase(s, tc);
    tc = tcase_create("round_trip");
    tcase_add_test(tc, test_round_trip_plots);
    tcase_add_test(tc, test_round_trip_corrplots);
    tcase_add_test(tc, test_round_trip_bias_heartbeat);
    tcase_add_test(tc, test_pack_parts);
    suite_add_tcase(s, tc);
    tc = tcase_create("pack_boundaries");
    tcase_add_test(tc, test_plot_b_boundaries);
    tcase_add_test(tc, test_plot_b_extremes_decode);
    tcase_add_test(tc, test_azimuth_wraps);
    tcase_add_test(tc, test_round_half_even);
    tcase_add_test(tc, test_plot_a_boundaries);
    tcase_add_test(tc, test_plot_fd_boundaries);
    tcase_add_test(tc, test_bias_boundaries);
    tcase_add_test(tc, test_heartbeat_boundaries);
    suite_add_tcase(s, tc);
    tc = tcase_create("unpack_rejections");
    tcase_add_test(tc, test_unpack_rejections_classic);
    tcase_add_test(tc, test_unpack_rejections_fd);
    tcase_add_test(tc, test_unpack_elevation_range);
    tcase_add_test(tc, test_unpack_elevation_ends_within_half_pi);
    tcase_add_test(tc, test_unpack_bias_rejections);
    tcase_add_test(tc, test_unpack_heartbeat_rejections);
    suite_add_tcase(s, tc);
    tc = tcase_create("tables");
    tcase_add_test(tc, test_classify_all_ids);
    tcase_add_test(tc, test_platform_roundtrip_and_range_checks);
    tcase_add_test(tc, test_status_strings);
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
