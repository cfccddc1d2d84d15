/*
 * libFuzzer target: the CAN frame decoder. The input is one byte of
 * assembler configuration (max_gap_us = byte * 100 us) and a stream of frames,
 * each encoded as
 *
 *     flags (1 byte, rr_can_frame.flags, any bits)
 *     id    (2 bytes little-endian, masked to 12 bits: standard ids and a
 *            few beyond)
 *     len   (1 byte, any value 0..255: the codec must not trust it)
 *     gap   (1 byte: receive-time step for the assembler, units of 64 us)
 *     data  (min(len, 64) bytes)
 *
 * Every frame is classified and offered to every unpack function and to a
 * plot assembler. Properties checked (abort on violation):
 *  - unpack succeeds only for the kind classify() names;
 *  - what unpacks packs again, and unpacks to the identical struct
 *    (decoded values are on the grid);
 *  - a complete plot from the assembler has every field in its range.
 * ASan / UBSan catch any out-of-bounds read or undefined arithmetic.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/can_codec.h"

#define PI 3.14159265358979323846

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CHECK(c)       \
    do {               \
        if (!(c)) {    \
            abort();   \
        }              \
    } while (0)

static void plot_in_range(const rr_can_plot *p)
{
    CHECK(p->radar < RR_CAN_RADARS);
    CHECK(p->counter <= RR_CAN_COUNTER_MAX);
    CHECK(p->track <= RR_CAN_TRACK_MAX);
    CHECK(p->timestamp_us >= 0 && p->timestamp_us <= RR_CAN_TIMESTAMP_MAX);
    CHECK(p->range_m >= 0.0 && p->range_m <= RR_CAN_RANGE_MAX_M);
    CHECK(p->azimuth_rad >= 0.0 && p->azimuth_rad < 2.0 * PI);
    CHECK(p->elevation_rad >= -PI / 2.0 - 1e-12 && p->elevation_rad <= PI / 2.0 + 1e-12);
}

static int same_plot(const rr_can_plot *x, const rr_can_plot *y)
{
    return x->radar == y->radar && x->counter == y->counter && x->track == y->track &&
           x->quality == y->quality && x->timestamp_us == y->timestamp_us &&
           x->range_m == y->range_m && x->azimuth_rad == y->azimuth_rad &&
           x->elevation_rad == y->elevation_rad;
}

static void try_all(const rr_can_frame *f, int kind)
{
    rr_can_frame g;
    int st;
    {
        rr_can_plot_a a, a2;
        st = rr_can_plot_a_unpack(f, &a);
        CHECK(st < 0 || kind == RR_CAN_KIND_PLOT_A);
        if (st >= 0) {
            CHECK(rr_can_plot_a_pack(&a, &g) == st && rr_can_plot_a_unpack(&g, &a2) == st);
            CHECK(a.radar == a2.radar && a.counter == a2.counter && a.track == a2.track &&
                  a.timestamp_us == a2.timestamp_us);
        }
        st = rr_can_corrplot_a_unpack(f, &a);
        CHECK(st < 0 || kind == RR_CAN_KIND_CORR_PLOT_A);
        if (st >= 0) {
            CHECK(rr_can_corrplot_a_pack(&a, &g) == st && rr_can_corrplot_a_unpack(&g, &a2) == st);
            CHECK(a.timestamp_us == a2.timestamp_us);
        }
    }
    {
        rr_can_plot_b b, b2;
        st = rr_can_plot_b_unpack(f, &b);
        CHECK(st < 0 || kind == RR_CAN_KIND_PLOT_B);
        if (st >= 0) {
            CHECK(rr_can_plot_b_pack(&b, &g) == st && rr_can_plot_b_unpack(&g, &b2) == st);
            CHECK(b.range_m == b2.range_m && b.azimuth_rad == b2.azimuth_rad &&
                  b.elevation_rad == b2.elevation_rad && b.quality == b2.quality &&
                  b.counter == b2.counter && b.radar == b2.radar);
        }
        st = rr_can_corrplot_b_unpack(f, &b);
        CHECK(st < 0 || kind == RR_CAN_KIND_CORR_PLOT_B);
        if (st >= 0) {
            CHECK(rr_can_corrplot_b_pack(&b, &g) == st && rr_can_corrplot_b_unpack(&g, &b2) == st);
            CHECK(b.elevation_rad == b2.elevation_rad);
        }
    }
    {
        rr_can_plot p, p2;
        st = rr_can_plot_fd_unpack(f, &p);
        CHECK(st < 0 || kind == RR_CAN_KIND_PLOT_FD);
        if (st >= 0) {
            plot_in_range(&p);
            CHECK(rr_can_plot_fd_pack(&p, &g) == st && rr_can_plot_fd_unpack(&g, &p2) == st);
            CHECK(same_plot(&p, &p2));
        }
        st = rr_can_corrplot_fd_unpack(f, &p);
        CHECK(st < 0 || kind == RR_CAN_KIND_CORR_PLOT_FD);
        if (st >= 0) {
            CHECK(rr_can_corrplot_fd_pack(&p, &g) == st && rr_can_corrplot_fd_unpack(&g, &p2) == st);
            CHECK(same_plot(&p, &p2));
        }
    }
    {
        rr_can_bias b, b2;
        st = rr_can_bias_unpack(f, &b);
        CHECK(st < 0 || kind == RR_CAN_KIND_BIAS);
        if (st >= 0) {
            CHECK(rr_can_bias_pack(&b, &g) == st && rr_can_bias_unpack(&g, &b2) == st);
            CHECK(b.page == b2.page && b.counter == b2.counter && b.status == b2.status &&
                  b.bias_range_m == b2.bias_range_m && b.bias_azimuth_rad == b2.bias_azimuth_rad &&
                  b.bias_elevation_rad == b2.bias_elevation_rad && b.quality == b2.quality &&
                  b.samples == b2.samples && b.estimator == b2.estimator);
        }
    }
    {
        rr_can_platform q, q2;
        st = rr_can_platform_unpack(f, &q);
        CHECK(st < 0 || kind == RR_CAN_KIND_PLATFORM);
        if (st >= 0) {
            CHECK(rr_can_platform_pack(&q, &g) == st && rr_can_platform_unpack(&g, &q2) == st);
            CHECK(q.page == q2.page && q.counter == q2.counter && q.status == q2.status &&
                  q.radar == q2.radar && q.value == q2.value && q.std_error == q2.std_error);
        }
    }
    {
        rr_can_heartbeat h, h2;
        st = rr_can_heartbeat_unpack(f, &h);
        CHECK(st < 0 || kind == RR_CAN_KIND_HEARTBEAT);
        if (st >= 0) {
            CHECK(rr_can_heartbeat_pack(&h, &g) == st && rr_can_heartbeat_unpack(&g, &h2) == st);
            CHECK(h.page == h2.page && h.state == h2.state && h.sequence == h2.sequence &&
                  h.count == h2.count && h.protocol_version == h2.protocol_version &&
                  h.main_radar == h2.main_radar);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static rr_can_asm as;
    size_t pos = 1;
    int64_t now = 0;
    if (rr_can_asm_init(&as, size > 0 ? (int64_t)data[0] * 100 : 0) != RR_CAN_OK) {
        abort();
    }
    while (pos + 5 <= size) {
        rr_can_frame f;
        rr_can_plot out;
        rr_can_stream stream;
        uint8_t radar = 0;
        size_t n;
        int kind, st;
        memset(&f, 0, sizeof(f));
        f.flags = data[pos];
        f.id = ((uint32_t)data[pos + 1] | ((uint32_t)data[pos + 2] << 8)) & 0xFFFu;
        f.len = data[pos + 3];
        now += (int64_t)data[pos + 4] * 64;
        pos += 5;
        n = f.len < RR_CAN_MAX_DLEN ? f.len : RR_CAN_MAX_DLEN;
        if (n > size - pos) {
            n = size - pos;
        }
        memcpy(f.data, data + pos, n);
        pos += n;

        kind = rr_can_classify(&f, &radar);
        CHECK(kind < 0 || (kind < RR_CAN_KIND_COUNT && radar < RR_CAN_RADARS));
        try_all(&f, kind);
        st = rr_can_asm_push(&as, &f, now, &out, &stream);
        if (st == RR_CAN_ASM_COMPLETE) {
            plot_in_range(&out);
            CHECK(stream == RR_CAN_STREAM_PLOT || stream == RR_CAN_STREAM_CORR);
        } else {
            CHECK(st == RR_CAN_ASM_WAITING || (st < 0 && st > -RR_CAN_STATUS_COUNT));
        }
        if ((data[pos - 1] & 0x3Fu) == 0x3Fu) {
            CHECK(rr_can_asm_expire(&as, now) >= 0);
        }
    }
    return 0;
}
