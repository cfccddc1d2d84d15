/*
 * write_log LOG EXPECT: pack a set of messages of every kind with the C codec,
 * write them as a candump -L log with the C formatter (LOG), and write what
 * was packed, in DBC units, to EXPECT (one line per frame:
 * "<message> <id hex> <signal>=<value> ..."). tests/can/test_dbc.py decodes
 * LOG with cantools and compares, so C pack -> cantools decode is checked in
 * the direction the vector test does not cover.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/can_codec.h"
#include "radreg/candump.h"

#define PI 3.14159265358979323846
#define R2D (180.0 / PI)

static FILE *logf_, *exp_fp;
static int64_t t_us = 1700000000000000ll;

static void emit(const rr_can_frame *f)
{
    rr_candump_rec r;
    int st;
    memset(&r, 0, sizeof(r));
    t_us += 137;
    r.t_us = t_us;
    strcpy(r.ifname, "vcan0");
    r.frame = *f;
    r.fdf = (f->flags & RR_CAN_FLAG_FD) ? 1u : 0u; /* as newer kernels report FD frames */
    st = rr_candump_write(logf_, &r);
    if (st < 0) {
        fprintf(stderr, "write_log: rr_candump_write: %s\n", rr_can_status_str(st));
        exit(1);
    }
}

static void die(const char *what, int st)
{
    fprintf(stderr, "write_log: %s: %s\n", what, rr_can_status_str(st));
    exit(1);
}

static void plot(int stream, unsigned radar, unsigned n, int fd)
{
    rr_can_plot p;
    rr_can_frame a, b;
    int st;
    const char *pre = stream == RR_CAN_STREAM_PLOT ? "" : "Corr";
    memset(&p, 0, sizeof(p));
    p.radar = (uint8_t)radar;
    p.counter = (uint8_t)(n % 16u);
    p.track = (uint16_t)((n * 613u) % 4096u);
    p.timestamp_us = 1000000000000ll + (int64_t)n * 1234567;
    p.range_m = n == 0 ? 0.0 : n == 1 ? RR_CAN_RANGE_MAX_M : 150.3 * n;
    p.azimuth_rad = n == 0 ? 0.0 : n == 1 ? 2.0 * PI - 2.0 * PI / 65536.0 : 0.37 * n;
    while (p.azimuth_rad >= 2.0 * PI) {
        p.azimuth_rad -= 2.0 * PI;
    }
    p.elevation_rad = n == 0 ? -PI / 2.0 : n == 1 ? PI / 2.0 : 0.013 * n - 0.3;
    p.quality = (uint8_t)(n * 37u);
    if (fd) {
        st = stream == RR_CAN_STREAM_PLOT ? rr_can_plot_fd_pack(&p, &a) : rr_can_corrplot_fd_pack(&p, &a);
        if (st < 0) {
            die("fd pack", st);
        }
        emit(&a);
        fprintf(exp_fp, "%sPlotFD_R%u %X Counter=%u Track=%u Timestamp=%lld Range=%.17g Azimuth=%.17g "
                      "Elevation=%.17g Quality=%u\n",
                pre, radar, (unsigned)a.id, p.counter, p.track, (long long)p.timestamp_us, p.range_m,
                p.azimuth_rad * R2D, p.elevation_rad * R2D, p.quality);
        return;
    }
    st = rr_can_plot_pack_parts(&p, stream, &a, &b);
    if (st < 0) {
        die("pack parts", st);
    }
    emit(&a);
    fprintf(exp_fp, "%sPlotA_R%u %X Counter=%u Track=%u Timestamp=%lld\n", pre, radar, (unsigned)a.id,
            p.counter, p.track, (long long)p.timestamp_us);
    emit(&b);
    fprintf(exp_fp, "%sPlotB_R%u %X Counter=%u Range=%.17g Azimuth=%.17g Elevation=%.17g Quality=%u\n",
            pre, radar, (unsigned)b.id, p.counter, p.range_m, p.azimuth_rad * R2D,
            p.elevation_rad * R2D, p.quality);
}

static void bias(unsigned radar, unsigned n)
{
    rr_can_bias b;
    rr_can_frame f;
    int st;
    memset(&b, 0, sizeof(b));
    b.radar = (uint8_t)radar;
    b.counter = (uint8_t)(n % 16u);
    b.status = (uint8_t)(n % 4u);
    b.page = RR_CAN_BIAS_PAGE_ESTIMATE;
    b.bias_range_m = n == 0 ? RR_CAN_BIAS_RANGE_MIN_M : n == 1 ? RR_CAN_BIAS_RANGE_MAX_M : 12.345 * n - 40.0;
    b.bias_azimuth_rad = (0.11 * n - 0.3) / R2D;
    b.bias_elevation_rad = (-0.07 * n + 0.2) / R2D;
    if ((st = rr_can_bias_pack(&b, &f)) < 0) {
        die("bias pack", st);
    }
    emit(&f);
    fprintf(exp_fp, "Bias_R%u %X Page=0 Counter=%u Status=%u BiasRange=%.17g BiasAzimuth=%.17g "
                  "BiasElevation=%.17g\n",
            radar, (unsigned)f.id, b.counter, b.status, b.bias_range_m, b.bias_azimuth_rad * R2D,
            b.bias_elevation_rad * R2D);
    b.page = RR_CAN_BIAS_PAGE_STATISTICS;
    b.estimator = (uint8_t)(n % (RR_CAN_EST_MAX + 1u));
    b.quality = n == 0 ? 0.0 : n == 1 ? 1.0 : 0.0123 * n;
    b.samples = n == 1 ? 0xFFFFFFFFu : 1000u * n;
    if ((st = rr_can_bias_pack(&b, &f)) < 0) {
        die("bias pack", st);
    }
    emit(&f);
    fprintf(exp_fp, "Bias_R%u %X Page=1 Counter=%u Status=%u Estimator=%u Quality=%.17g Samples=%u\n",
            radar, (unsigned)f.id, b.counter, b.status, b.estimator, b.quality, b.samples);
}

static void heartbeat(unsigned seq)
{
    static const char *const names[RR_CAN_HB_PAGE_COUNT] = {
        "", "RxFrames", "UnknownId", "WrongDlc", "OutOfRange", "UnmatchedPart", "Duplicate",
        "TimeBackwards", "ErrorFrames", "KernelDrops", "TxDrops", "ParseErrors",
        "TracksDropped", "Forced", "CapacityEpisodes"};
    unsigned page;
    for (page = 0; page < RR_CAN_HB_PAGE_COUNT; page++) {
        rr_can_heartbeat h;
        rr_can_frame f;
        int st;
        memset(&h, 0, sizeof(h));
        h.page = (uint8_t)page;
        h.state = (uint8_t)(seq % 4u);
        h.sequence = seq;
        h.protocol_version = RR_CAN_PROTOCOL_VERSION;
        h.main_radar = 2;
        h.count = 4000000000u + page;
        if ((st = rr_can_heartbeat_pack(&h, &f)) < 0) {
            die("heartbeat pack", st);
        }
        emit(&f);
        if (page == 0) {
            fprintf(exp_fp, "Heartbeat %X Page=0 State=%u Sequence=%u ProtocolVersion=%u MainRadar=%u\n",
                    (unsigned)f.id, h.state, h.sequence, h.protocol_version, h.main_radar);
        } else {
            fprintf(exp_fp, "Heartbeat %X Page=%u State=%u Sequence=%u %s=%u\n", (unsigned)f.id, page,
                    h.state, h.sequence, names[page], h.count);
        }
    }
}

int main(int argc, char **argv)
{
    unsigned radar, n;
    if (argc != 3) {
        fprintf(stderr, "usage: write_log LOG EXPECT\n");
        return 2;
    }
    logf_ = fopen(argv[1], "w");
    exp_fp = fopen(argv[2], "w");
    if (logf_ == NULL || exp_fp == NULL) {
        perror("write_log");
        return 1;
    }
    for (n = 0; n < 6; n++) {
        for (radar = 0; radar < RR_CAN_RADARS; radar++) {
            plot(RR_CAN_STREAM_PLOT, radar, n + radar, 0);
            plot(RR_CAN_STREAM_PLOT, radar, n * 3u + radar, 1);
            plot(RR_CAN_STREAM_CORR, radar, n + 2u * radar, 0);
            plot(RR_CAN_STREAM_CORR, radar, n + 5u, 1);
            bias(radar, n + radar);
        }
        heartbeat(n == 5 ? RR_CAN_HB_SEQUENCE_MAX : n);
    }
    if (fclose(logf_) != 0 || fclose(exp_fp) != 0) {
        perror("write_log");
        return 1;
    }
    return 0;
}
