/*
 * SocketCAN driver against real virtual CAN interfaces: vcan0 with the CAN
 * FD MTU (72) and vcan1 classic (16), as
 *     tools/vcan/run-on-vcan --ifaces vcan0:fd,vcan1 -- test_socketcan_vcan
 * sets them up (ctest: socketcan_vcan). Link-state tests run `ip` and `tc`
 * and need root; they are left out (with a note) otherwise.
 *
 * Exit 77 (ctest: skipped) when the kernel has no CAN_RAW sockets or the
 * interfaces are missing, unless RADREG_SC_REQUIRE=1, which turns that into a
 * failure (set where the interfaces are known to exist: the VM run).
 *
 * Independent checks: frames are also sent from plain CAN_RAW sockets (not
 * through the driver), timestamps are compared with CLOCK_REALTIME read
 * around the send, drops are compared with frames sent minus received.
 */
#define _GNU_SOURCE 1

#include <check.h>
#include <errno.h>
#include <net/if.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include <libsocketcan.h>

#include "radreg/socketcan.h"

#define WAIT_MS 5000 /* generous: under software emulation everything is slow */

/* ------------------------------------------------------------------ helpers */

static int64_t real_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static int64_t mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static void msleep(unsigned ms)
{
    struct timespec ts;
    ts.tv_sec = (time_t)(ms / 1000u);
    ts.tv_nsec = (long)(ms % 1000u) * 1000000L;
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
    }
}

static int sh(const char *cmd)
{
    int r = system(cmd);
    return (r != -1 && WIFEXITED(r)) ? WEXITSTATUS(r) : -1;
}

/* Run `cmd` in a child after `delay_ms`, while the parent waits in the driver. */
static pid_t later(unsigned delay_ms, const char *cmd)
{
    pid_t p = fork();
    if (p == 0) {
        msleep(delay_ms);
        _exit(sh(cmd) == 0 ? 0 : 1);
    }
    return p;
}

static void reap(pid_t p)
{
    int st = 0;
    ck_assert_int_gt(p, 0);
    ck_assert_int_eq(waitpid(p, &st, 0), p);
    ck_assert_msg(WIFEXITED(st) && WEXITSTATUS(st) == 0, "helper command failed");
}

/* Send one classic frame from a plain CAN_RAW socket: not through the driver. */
static void raw_send(const char *ifname, canid_t can_id, uint8_t len, uint8_t fill)
{
    struct sockaddr_can a;
    struct can_frame f;
    int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    ck_assert_int_ge(s, 0);
    memset(&a, 0, sizeof a);
    a.can_family = AF_CAN;
    a.can_ifindex = (int)if_nametoindex(ifname);
    ck_assert_int_gt(a.can_ifindex, 0);
    ck_assert_int_eq(bind(s, (struct sockaddr *)&a, sizeof a), 0);
    memset(&f, 0, sizeof f);
    f.can_id = can_id;
    f.len = len;
    memset(f.data, fill, len);
    ck_assert_int_eq((int)write(s, &f, sizeof f), (int)sizeof f);
    close(s);
}

static rr_can_frame frame(uint32_t id, uint8_t flags, uint8_t len)
{
    rr_can_frame f;
    unsigned i;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.flags = flags;
    f.len = len;
    if ((flags & RR_CAN_FLAG_RTR) == 0u) {
        for (i = 0; i < len; ++i) {
            f.data[i] = (uint8_t)(id + i * 7u);
        }
    }
    return f;
}

static void open_bus(rr_sc_bus *b, const char *ifname, const rr_sc_config *c)
{
    uint8_t idx = 99;
    ck_assert_int_eq(rr_sc_bus_init(b), RR_SC_OK);
    ck_assert_int_eq(rr_sc_open(b, ifname, c, &idx), RR_SC_OK);
    ck_assert_uint_eq(idx, 0);
}

static void expect_frame(rr_sc_bus *b, const rr_can_frame *want)
{
    rr_sc_event ev;
    ck_assert_int_eq(rr_sc_recv(b, WAIT_MS, &ev), RR_SC_OK);
    ck_assert_int_eq(ev.kind, RR_SC_EV_FRAME);
    ck_assert_uint_eq(ev.frame.id, want->id);
    ck_assert_uint_eq(ev.frame.flags, want->flags);
    ck_assert_uint_eq(ev.frame.len, want->len);
    ck_assert_int_eq(memcmp(&ev.frame, want, sizeof *want), 0);
}

static void expect_quiet(rr_sc_bus *b, int32_t ms)
{
    rr_sc_event ev;
    rr_sc_status st = rr_sc_recv(b, ms, &ev);
    ck_assert_msg(st == RR_SC_TIMEOUT, "expected nothing, got status %d kind %d id 0x%x", (int)st,
                  (int)ev.kind, (unsigned)ev.frame.id);
}

/* ----------------------------------------------------------- basic opening */

START_TEST(open_and_describe)
{
    rr_sc_bus b, other;
    rr_sc_iface_info i0, i1;
    rr_sc_config c;
    uint8_t idx = 99;

    ck_assert_int_eq(rr_sc_bus_init(&b), RR_SC_OK);
    ck_assert_int_eq(rr_sc_open(&b, "vcan0", NULL, &idx), RR_SC_OK);
    ck_assert_uint_eq(idx, 0);
    ck_assert_int_eq(rr_sc_open(&b, "vcan1", NULL, &idx), RR_SC_OK);
    ck_assert_uint_eq(idx, 1);
    ck_assert_int_eq(rr_sc_get_info(&b, 0, &i0), RR_SC_OK);
    ck_assert_int_eq(rr_sc_get_info(&b, 1, &i1), RR_SC_OK);
    ck_assert_str_eq(i0.name, "vcan0");
    ck_assert_int_eq(i0.ifindex, (int)if_nametoindex("vcan0"));
    ck_assert_uint_eq(i0.present, 1);
    ck_assert_uint_eq(i0.up, 1);
    ck_assert_uint_eq(i0.mtu, CANFD_MTU);
    ck_assert_uint_eq(i0.fd, 1);
    ck_assert_uint_eq(i0.controller, 0);
    ck_assert_str_eq(i1.name, "vcan1");
    ck_assert_uint_eq(i1.mtu, CAN_MTU);
    ck_assert_uint_eq(i1.fd, 0);
    ck_assert_int_eq(rr_sc_get_info(&b, 2, &i1), RR_SC_E_ARG);

    /* The same interface may be opened again (another socket), up to the capacity. */
    ck_assert_int_eq(rr_sc_open(&b, "vcan0", NULL, &idx), RR_SC_OK);
    ck_assert_int_eq(rr_sc_open(&b, "vcan1", NULL, &idx), RR_SC_OK);
    ck_assert_uint_eq(idx, RR_SC_MAX_IFACES - 1);
    ck_assert_int_eq(rr_sc_open(&b, "vcan0", NULL, &idx), RR_SC_E_FULL);
    rr_sc_bus_close(&b);

    ck_assert_int_eq(rr_sc_bus_init(&other), RR_SC_OK);
    ck_assert_int_eq(rr_sc_open(&other, "lo", NULL, NULL), RR_SC_E_NOTCAN);
    ck_assert_int_eq(rr_sc_open(&other, "vcan9", NULL, NULL), RR_SC_E_NODEV);
    rr_sc_config_default(&c);
    c.fd = 0; /* classic only, even on an FD interface */
    ck_assert_int_eq(rr_sc_open(&other, "vcan0", &c, &idx), RR_SC_OK);
    ck_assert_uint_eq(idx, 0);
    ck_assert_int_eq(rr_sc_get_info(&other, 0, &i0), RR_SC_OK);
    ck_assert_uint_eq(i0.fd, 0);
    ck_assert_uint_eq(i0.mtu, CANFD_MTU);
    /* The receive buffer the kernel granted is reported, capped by
     * net.core.rmem_max whatever was asked. */
    {
        long rmem_max = 0;
        FILE *fp = fopen("/proc/sys/net/core/rmem_max", "r");
        ck_assert_ptr_nonnull(fp);
        ck_assert_int_eq(fscanf(fp, "%ld", &rmem_max), 1);
        (void)fclose(fp);
        c.rcvbuf_bytes = (int32_t)(4 * rmem_max);
        ck_assert_int_eq(rr_sc_open(&other, "vcan1", &c, &idx), RR_SC_OK);
        ck_assert_int_eq(rr_sc_get_info(&other, idx, &i1), RR_SC_OK);
        ck_assert_int_gt(i1.rcvbuf_bytes, 0);
        ck_assert_int_le(i1.rcvbuf_bytes, rmem_max);
        ck_assert_int_lt(i1.rcvbuf_bytes, c.rcvbuf_bytes);
    }
    rr_sc_bus_close(&other);
}
END_TEST

/* ------------------------------------------------------------------ filters */

START_TEST(kernel_filters)
{
    rr_sc_bus rx, tx;
    rr_sc_config c;
    rr_can_frame want_std = frame(0x100, 0, 2), want_ext = frame(0x1234567, RR_CAN_FLAG_EFF, 3);
    rr_can_frame f;

    rr_sc_config_default(&c);
    c.n_filters = 2;
    c.filters[0].id = 0x100;
    c.filters[0].mask = 0x7FF;
    c.filters[1].id = 0x1234567;
    c.filters[1].mask = 0x1FFFFFFF;
    c.filters[1].flags = RR_CAN_FLAG_EFF;
    open_bus(&rx, "vcan0", &c);
    open_bus(&tx, "vcan0", NULL);

    f = frame(0x101, 0, 2); /* other id */
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    f = frame(0x100, RR_CAN_FLAG_EFF, 2); /* same number, extended: another id */
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    f = frame(0x567, 0, 2); /* low bits of the extended filter, standard */
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    f = frame(0x100, RR_CAN_FLAG_RTR, 2); /* remote frame: the filter is for data */
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    ck_assert_int_eq(rr_sc_send(&tx, 0, &want_std), RR_SC_OK);
    ck_assert_int_eq(rr_sc_send(&tx, 0, &want_ext), RR_SC_OK);

    expect_frame(&rx, &want_std);
    expect_frame(&rx, &want_ext);
    expect_quiet(&rx, 100);
    rr_sc_bus_close(&rx);

    /* An inverted filter passes everything else. */
    rr_sc_config_default(&c);
    c.n_filters = 1;
    c.filters[0].id = 0x100;
    c.filters[0].mask = 0x7FF;
    c.filters[0].flags = RR_SC_FILTER_INVERT;
    open_bus(&rx, "vcan0", &c);
    ck_assert_int_eq(rr_sc_send(&tx, 0, &want_std), RR_SC_OK);
    f = frame(0x200, 0, 1);
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    expect_frame(&rx, &f);
    expect_quiet(&rx, 100);
    rr_sc_bus_close(&rx);
    rr_sc_bus_close(&tx);
}
END_TEST

/* --------------------------------------------------------------- round trip */

START_TEST(round_trip_classic_and_fd)
{
    rr_sc_bus rx, tx;
    rr_sc_iface_info info;
    rr_can_frame fr[7];
    unsigned i;

    fr[0] = frame(0x7FF, 0, 8);
    fr[1] = frame(0x1FFFFFFF, RR_CAN_FLAG_EFF, 0);
    fr[2] = frame(0x55, RR_CAN_FLAG_RTR, 4);
    fr[3] = frame(0x123, RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS, 64);
    fr[4] = frame(0x124, RR_CAN_FLAG_FD | RR_CAN_FLAG_ESI, 12);
    fr[5] = frame(0x18DA00F1, RR_CAN_FLAG_EFF | RR_CAN_FLAG_FD, 20);
    fr[6] = frame(0x0, RR_CAN_FLAG_FD, 0);
    open_bus(&rx, "vcan0", NULL);
    open_bus(&tx, "vcan0", NULL);
    for (i = 0; i < 7u; ++i) {
        ck_assert_int_eq(rr_sc_send(&tx, 0, &fr[i]), RR_SC_OK);
    }
    for (i = 0; i < 7u; ++i) {
        expect_frame(&rx, &fr[i]);
    }
    expect_quiet(&rx, 50); /* own frames are not looped back to the sender's bus */
    ck_assert_int_eq(rr_sc_get_info(&tx, 0, &info), RR_SC_OK);
    ck_assert_uint_eq(info.tx_frames, 7);
    ck_assert_int_eq(rr_sc_get_info(&rx, 0, &info), RR_SC_OK);
    ck_assert_uint_eq(info.rx_frames, 7);
    rr_sc_bus_close(&rx);
    rr_sc_bus_close(&tx);
}
END_TEST

START_TEST(raw_socket_frames_are_received)
{
    rr_sc_bus rx;
    rr_can_frame want = frame(0x42, 0, 5);
    open_bus(&rx, "vcan1", NULL);
    memset(want.data, 0x5A, 5);
    raw_send("vcan1", 0x42, 5, 0x5A);
    expect_frame(&rx, &want);
    rr_sc_bus_close(&rx);
}
END_TEST

START_TEST(fd_frame_on_classic_interface_is_an_error)
{
    rr_sc_bus b;
    rr_sc_config c;
    rr_can_frame fd = frame(0x10, RR_CAN_FLAG_FD, 16), classic = frame(0x10, 0, 8);
    open_bus(&b, "vcan1", NULL);
    ck_assert_int_eq(rr_sc_send(&b, 0, &fd), RR_SC_E_NOFD);
    ck_assert_int_eq(rr_sc_send(&b, 0, &classic), RR_SC_OK);
    rr_sc_bus_close(&b);

    rr_sc_config_default(&c);
    c.fd = 0;
    open_bus(&b, "vcan0", &c);
    ck_assert_int_eq(rr_sc_send(&b, 0, &fd), RR_SC_E_NOFD);
    rr_sc_bus_close(&b);
}
END_TEST

START_TEST(invalid_frames_are_refused)
{
    rr_sc_bus b;
    rr_can_frame f;
    open_bus(&b, "vcan0", NULL);
    f = frame(0x800, 0, 1);
    ck_assert_int_eq(rr_sc_send(&b, 0, &f), RR_SC_E_FRAME);
    f = frame(0x10, RR_CAN_FLAG_FD, 33);
    ck_assert_int_eq(rr_sc_send(&b, 0, &f), RR_SC_E_FRAME);
    ck_assert_int_eq(rr_sc_send(&b, 1, &f), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_send(&b, 0, NULL), RR_SC_E_ARG);
    rr_sc_bus_close(&b);
}
END_TEST

/* --------------------------------------------------------------- timestamps */

START_TEST(timestamps_monotonic_and_realtime)
{
    rr_sc_bus rx, tx;
    rr_sc_event ev;
    int64_t prev = 0;
    unsigned i;
    open_bus(&rx, "vcan0", NULL);
    open_bus(&tx, "vcan0", NULL);
    for (i = 0; i < 20u; ++i) {
        rr_can_frame f = frame(0x300 + i, 0, 1);
        int64_t before = real_us(), after;
        ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
        ck_assert_int_eq(rr_sc_recv(&rx, WAIT_MS, &ev), RR_SC_OK);
        after = real_us();
        ck_assert_int_eq(ev.kind, RR_SC_EV_FRAME);
        ck_assert_uint_eq(ev.frame.id, 0x300 + i);
        /* Stamped by the kernel between our send and our read (1 ms slack
         * for clock granularity). */
        ck_assert_int_ge(ev.t_us, before - 1000);
        ck_assert_int_le(ev.t_us, after + 1000);
        ck_assert_int_gt(ev.t_us, prev);
        prev = ev.t_us;
        msleep(2);
    }
    rr_sc_bus_close(&rx);
    rr_sc_bus_close(&tx);
}
END_TEST

/* -------------------------------------------------------------------- drops */

START_TEST(drop_counter)
{
    rr_sc_bus rx, tx;
    rr_sc_config c;
    rr_sc_event ev;
    rr_sc_iface_info info;
    rr_can_frame last = frame(0x7FF, 0, 8);
    unsigned i, received = 0;
    uint64_t sum_new = 0;
    const unsigned flood = 200;

    rr_sc_config_default(&c);
    c.rcvbuf_bytes = 1; /* the kernel raises it to its minimum: a few frames */
    open_bus(&rx, "vcan0", &c);
    open_bus(&tx, "vcan0", NULL);
    for (i = 0; i < flood; ++i) {
        rr_can_frame f = frame(i, 0, 8);
        ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    }
    while (rr_sc_recv(&rx, 100, &ev) == RR_SC_OK) {
        ck_assert_int_eq(ev.kind, RR_SC_EV_FRAME);
        received++;
        sum_new += ev.drops_new;
    }
    ck_assert_uint_gt(received, 0);
    ck_assert_uint_lt(received, flood);
    /* The kernel reports drops with the next frame it queues. */
    ck_assert_int_eq(rr_sc_send(&tx, 0, &last), RR_SC_OK);
    ck_assert_int_eq(rr_sc_recv(&rx, WAIT_MS, &ev), RR_SC_OK);
    ck_assert_uint_eq(ev.frame.id, 0x7FF);
    sum_new += ev.drops_new;
    ck_assert_uint_eq(ev.drops_total, flood - received);
    ck_assert_uint_eq(sum_new, ev.drops_total);
    ck_assert_uint_eq(ev.drops_new, ev.drops_total - (sum_new - ev.drops_new));
    ck_assert_int_eq(rr_sc_get_info(&rx, 0, &info), RR_SC_OK);
    ck_assert_uint_eq(info.drops_total, flood - received);
    rr_sc_bus_close(&rx);
    rr_sc_bus_close(&tx);
}
END_TEST

/* ------------------------------------------------------------- error frames */

START_TEST(error_frames_delivered_and_classified)
{
    rr_sc_bus rx, none, crtl_only, tx;
    rr_sc_config c;
    rr_sc_event ev;
    rr_can_frame busoff = frame(CAN_ERR_BUSOFF | CAN_ERR_CRTL, RR_CAN_FLAG_ERR, 8);
    rr_can_frame passive = frame(CAN_ERR_CRTL, RR_CAN_FLAG_ERR, 8);

    memset(busoff.data, 0, 8);
    busoff.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
    memset(passive.data, 0, 8);
    passive.data[1] = CAN_ERR_CRTL_RX_PASSIVE;

    rr_sc_config_default(&c); /* all error classes ... */
    c.n_filters = 1;          /* ... and a data filter, which error frames bypass */
    c.filters[0].id = 0x100;
    c.filters[0].mask = 0x7FF;
    open_bus(&rx, "vcan0", &c);
    rr_sc_config_default(&c);
    c.err_mask = 0;
    open_bus(&none, "vcan0", &c);
    rr_sc_config_default(&c);
    c.err_mask = RR_SC_ERR_CRTL;
    open_bus(&crtl_only, "vcan0", &c);
    open_bus(&tx, "vcan0", NULL);

    /* vcan delivers error frames written by a program: CAN_ERR_FLAG in the id. */
    ck_assert_int_eq(rr_sc_send(&tx, 0, &busoff), RR_SC_OK);
    ck_assert_int_eq(rr_sc_recv(&rx, WAIT_MS, &ev), RR_SC_OK);
    ck_assert_int_eq(ev.kind, RR_SC_EV_ERROR_FRAME);
    ck_assert_uint_ne(ev.frame.flags & RR_CAN_FLAG_ERR, 0);
    ck_assert_uint_eq(ev.err.classes, RR_SC_ERR_BUSOFF | RR_SC_ERR_CRTL);
    ck_assert_int_eq(ev.err.state, RR_SC_STATE_BUS_OFF);
    ck_assert_uint_eq(ev.err.ctrl, RR_SC_CTRL_TX_PASSIVE);
    ck_assert_int_eq(rr_sc_recv(&crtl_only, WAIT_MS, &ev), RR_SC_OK); /* has CRTL */
    ck_assert_int_eq(ev.kind, RR_SC_EV_ERROR_FRAME);

    ck_assert_int_eq(rr_sc_send(&tx, 0, &passive), RR_SC_OK);
    ck_assert_int_eq(rr_sc_recv(&rx, WAIT_MS, &ev), RR_SC_OK);
    ck_assert_int_eq(ev.kind, RR_SC_EV_ERROR_FRAME);
    ck_assert_int_eq(ev.err.state, RR_SC_STATE_PASSIVE);
    ck_assert_int_eq(rr_sc_recv(&crtl_only, WAIT_MS, &ev), RR_SC_OK);
    ck_assert_int_eq(ev.err.state, RR_SC_STATE_PASSIVE);

    busoff.id = CAN_ERR_BUSOFF; /* no CRTL bit: not for crtl_only */
    ck_assert_int_eq(rr_sc_send(&tx, 0, &busoff), RR_SC_OK);
    ck_assert_int_eq(rr_sc_recv(&rx, WAIT_MS, &ev), RR_SC_OK);
    ck_assert_int_eq(ev.err.state, RR_SC_STATE_BUS_OFF);
    expect_quiet(&crtl_only, 100);
    expect_quiet(&none, 100);
    rr_sc_bus_close(&rx);
    rr_sc_bus_close(&none);
    rr_sc_bus_close(&crtl_only);
    rr_sc_bus_close(&tx);
}
END_TEST

/* ----------------------------------------------------- several interfaces */

START_TEST(one_bus_two_interfaces)
{
    rr_sc_bus rx, tx;
    rr_sc_event ev;
    rr_can_frame f;
    unsigned i, got0 = 0, got1 = 0, first1 = 0;

    ck_assert_int_eq(rr_sc_bus_init(&rx), RR_SC_OK);
    ck_assert_int_eq(rr_sc_open(&rx, "vcan0", NULL, NULL), RR_SC_OK);
    ck_assert_int_eq(rr_sc_open(&rx, "vcan1", NULL, NULL), RR_SC_OK);
    ck_assert_int_eq(rr_sc_bus_init(&tx), RR_SC_OK);
    ck_assert_int_eq(rr_sc_open(&tx, "vcan0", NULL, NULL), RR_SC_OK);
    ck_assert_int_eq(rr_sc_open(&tx, "vcan1", NULL, NULL), RR_SC_OK);
    for (i = 0; i < 30u; ++i) {
        f = frame(0x10 + i, 0, 1);
        ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    }
    f = frame(0x555, 0, 1);
    ck_assert_int_eq(rr_sc_send(&tx, 1, &f), RR_SC_OK);
    for (i = 0; i < 31u; ++i) {
        ck_assert_int_eq(rr_sc_recv(&rx, WAIT_MS, &ev), RR_SC_OK);
        ck_assert_int_eq(ev.kind, RR_SC_EV_FRAME);
        if (ev.iface == 1) {
            ck_assert_uint_eq(ev.frame.id, 0x555);
            got1++;
            first1 = i;
        } else {
            ck_assert_uint_eq(ev.iface, 0);
            ck_assert_uint_eq(ev.frame.id, 0x10 + got0);
            got0++;
        }
    }
    ck_assert_uint_eq(got0, 30);
    ck_assert_uint_eq(got1, 1);
    /* Served in turn: the quiet interface is not stuck behind 30 frames. */
    ck_assert_uint_le(first1, 1);
    expect_quiet(&rx, 50);
    rr_sc_bus_close(&rx);
    rr_sc_bus_close(&tx);
}
END_TEST

/* --------------------------------------------------------- libsocketcan */

START_TEST(vcan_is_not_a_controller)
{
    rr_sc_bus b;
    rr_sc_ctrl_state st = RR_SC_STATE_UNKNOWN;
    rr_sc_iface_info info;
    int raw_state = -1;
    open_bus(&b, "vcan0", NULL);
    ck_assert_int_eq(rr_sc_get_ctrl_state(&b, 0, &st), RR_SC_OK);
    ck_assert_int_eq(st, RR_SC_STATE_NOT_CONTROLLER);
    ck_assert_int_eq(rr_sc_restart(&b, 0), RR_SC_E_NOTCTRL);
    ck_assert_int_eq(rr_sc_get_info(&b, 0, &info), RR_SC_OK);
    ck_assert_uint_eq(info.controller, 0);
    /* The premise: libsocketcan itself fails on vcan (it prints "no link data
     * found" on stderr, which is why the driver does not ask it there). */
    ck_assert_int_ne(can_get_state("vcan0", &raw_state), 0);
    rr_sc_bus_close(&b);
}
END_TEST

/* ------------------------------------------------------- link state (root) */

START_TEST(link_down_then_up_polled)
{
    rr_sc_bus b, tx;
    rr_sc_config c;
    rr_sc_event ev;
    rr_sc_iface_info info;
    rr_can_frame f = frame(0x321, 0, 2);
    pid_t p;

    rr_sc_config_default(&c);
    c.link_poll_ms = 20;
    open_bus(&b, "vcan1", &c);
    open_bus(&tx, "vcan1", NULL);

    p = later(200, "ip link set dev vcan1 down");
    ck_assert_int_eq(rr_sc_recv(&b, WAIT_MS, &ev), RR_SC_OK); /* waiting when it goes down */
    reap(p);
    ck_assert_int_eq(ev.kind, RR_SC_EV_LINK_DOWN);
    ck_assert_int_eq(ev.sys_errno, ENETDOWN);
    ck_assert_uint_eq(ev.iface, 0);
    ck_assert_int_eq(rr_sc_get_info(&b, 0, &info), RR_SC_OK);
    ck_assert_uint_eq(info.up, 0);
    ck_assert_uint_eq(info.present, 1);
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_E_LINKDOWN); /* not fatal */
    ck_assert_int_eq(rr_sc_errno(&tx), ENETDOWN);
    expect_quiet(&b, 150); /* still down: no event */

    p = later(200, "ip link set dev vcan1 up");
    ck_assert_int_eq(rr_sc_recv(&b, WAIT_MS, &ev), RR_SC_OK);
    reap(p);
    ck_assert_int_eq(ev.kind, RR_SC_EV_LINK_UP);
    ck_assert_int_eq(rr_sc_get_info(&b, 0, &info), RR_SC_OK);
    ck_assert_uint_eq(info.up, 1);
    /* Frames flow again, both ways, on the same sockets. */
    raw_send("vcan1", 0x321, 2, 0x11);
    memset(f.data, 0x11, 2);
    expect_frame(&b, &f);
    f = frame(0x322, 0, 1);
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    expect_frame(&b, &f);
    rr_sc_bus_close(&b);
    rr_sc_bus_close(&tx);
}
END_TEST

START_TEST(link_up_seen_through_a_frame)
{
    rr_sc_bus b;
    rr_sc_config c;
    rr_sc_event ev;
    rr_can_frame want = frame(0x77, 0, 1);
    pid_t p;

    rr_sc_config_default(&c);
    c.link_poll_ms = 60000; /* the poll would not notice in time: the frame must */
    open_bus(&b, "vcan1", &c);
    ck_assert_int_eq(sh("ip link set dev vcan1 down"), 0);
    ck_assert_int_eq(rr_sc_recv(&b, WAIT_MS, &ev), RR_SC_OK);
    ck_assert_int_eq(ev.kind, RR_SC_EV_LINK_DOWN);
    p = later(100, "ip link set dev vcan1 up");
    reap(p);
    raw_send("vcan1", 0x77, 1, 0x33);
    memset(want.data, 0x33, 1);
    ck_assert_int_eq(rr_sc_recv(&b, WAIT_MS, &ev), RR_SC_OK);
    ck_assert_int_eq(ev.kind, RR_SC_EV_LINK_UP); /* first the link ... */
    expect_frame(&b, &want);                      /* ... then the frame */
    expect_quiet(&b, 50);
    rr_sc_bus_close(&b);
}
END_TEST

START_TEST(link_deleted_and_recreated)
{
    rr_sc_bus b;
    rr_sc_config c;
    rr_sc_event ev;
    rr_sc_iface_info info;
    rr_can_frame f = frame(0x99, 0, 3);
    int old_index;
    pid_t p;

    rr_sc_config_default(&c);
    c.reopen_ms = 50;
    open_bus(&b, "vcan1", &c);
    ck_assert_int_eq(rr_sc_get_info(&b, 0, &info), RR_SC_OK);
    old_index = info.ifindex;

    p = later(200, "ip link del dev vcan1");
    ck_assert_int_eq(rr_sc_recv(&b, WAIT_MS, &ev), RR_SC_OK);
    reap(p);
    ck_assert_int_eq(ev.kind, RR_SC_EV_LINK_DOWN);
    /* The kernel takes the link down before it removes it: the driver may
     * see the down first (ENETDOWN) and the removal at its next poll, with
     * no second event; which one comes first depends on scheduling. */
    ck_assert_msg(ev.sys_errno == ENODEV || ev.sys_errno == ENETDOWN, "sys_errno %d",
                  ev.sys_errno);
    {
        int polls;
        ck_assert_int_eq(rr_sc_get_info(&b, 0, &info), RR_SC_OK);
        for (polls = 0; info.present && polls < WAIT_MS / 100; ++polls) {
            expect_quiet(&b, 100);
            ck_assert_int_eq(rr_sc_get_info(&b, 0, &info), RR_SC_OK);
        }
    }
    ck_assert_uint_eq(info.present, 0);
    ck_assert_int_eq(info.ifindex, 0);
    ck_assert_int_eq(rr_sc_send(&b, 0, &f), RR_SC_E_LINKDOWN);
    expect_quiet(&b, 200); /* looked for, not found: no event */

    p = later(200, "ip link add dev vcan1 type vcan && ip link set dev vcan1 up");
    ck_assert_int_eq(rr_sc_recv(&b, WAIT_MS, &ev), RR_SC_OK);
    reap(p);
    ck_assert_int_eq(ev.kind, RR_SC_EV_LINK_UP);
    ck_assert_int_eq(rr_sc_get_info(&b, 0, &info), RR_SC_OK);
    ck_assert_uint_eq(info.present, 1);
    ck_assert_uint_eq(info.reopens, 1);
    ck_assert_int_eq(info.ifindex, (int)if_nametoindex("vcan1"));
    ck_assert_int_ne(info.ifindex, old_index);
    raw_send("vcan1", 0x99, 3, 0x44);
    memset(f.data, 0x44, 3);
    expect_frame(&b, &f);
    rr_sc_bus_close(&b);
}
END_TEST

/* ------------------------------------------------------ full transmit queue */

START_TEST(tx_queue_full_bounded_retry)
{
    rr_sc_bus tx, rx;
    rr_sc_config c;
    rr_can_frame f = frame(0x66, 0, 1);
    int64_t t0, dt;
    pid_t p;

    /* A pfifo of length 0 drops every frame: the kernel answers ENOBUFS, as
     * when a controller's queue is full. */
    ck_assert_int_eq(sh("tc qdisc add dev vcan1 root pfifo limit 0"), 0);
    rr_sc_config_default(&c);
    c.tx_retries = 3;
    c.tx_retry_wait_us = 5000;
    open_bus(&tx, "vcan1", &c);
    open_bus(&rx, "vcan1", NULL);
    t0 = mono_us();
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_E_TXFULL);
    dt = mono_us() - t0;
    ck_assert_int_eq(rr_sc_errno(&tx), ENOBUFS);
    ck_assert_int_ge(dt, 3 * 5000); /* it did wait before each retry */
    expect_quiet(&rx, 50);
    rr_sc_bus_close(&tx);

    /* The queue frees while we retry: the send succeeds. */
    rr_sc_config_default(&c);
    c.tx_retries = 1000;
    c.tx_retry_wait_us = 2000;
    open_bus(&tx, "vcan1", &c);
    p = later(100, "tc qdisc del dev vcan1 root");
    ck_assert_int_eq(rr_sc_send(&tx, 0, &f), RR_SC_OK);
    reap(p);
    expect_frame(&rx, &f);
    rr_sc_bus_close(&tx);
    rr_sc_bus_close(&rx);
}
END_TEST

/* --------------------------------------------------------------------- main */

static int require(void)
{
    const char *r = getenv("RADREG_SC_REQUIRE");
    return r != NULL && strcmp(r, "1") == 0;
}

static void skip(const char *why)
{
    fprintf(stderr, "test_socketcan_vcan: %s\n", why);
    exit(require() ? EXIT_FAILURE : 77);
}

static int mtu_of(const char *ifname)
{
    struct ifreq ifr;
    int s = socket(PF_CAN, SOCK_RAW, CAN_RAW), r = -1;
    if (s < 0) {
        return -1;
    }
    memset(&ifr, 0, sizeof ifr);
    strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
    if (ioctl(s, SIOCGIFMTU, &ifr) == 0) {
        r = ifr.ifr_mtu;
    }
    close(s);
    return r;
}

int main(void)
{
    Suite *s = suite_create("socketcan_vcan");
    TCase *io = tcase_create("io");
    TCase *link = tcase_create("link");
    SRunner *sr;
    int failed, probe, root = geteuid() == 0;

    probe = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (probe < 0) {
        char msg[160];
        snprintf(msg, sizeof msg, "no CAN_RAW sockets here (%s): run it through tools/vcan/run-on-vcan",
                 strerror(errno));
        skip(msg);
    }
    close(probe);
    if (if_nametoindex("vcan0") == 0 || if_nametoindex("vcan1") == 0) {
        skip("needs vcan0 and vcan1: tools/vcan/run-on-vcan --ifaces vcan0:fd,vcan1 -- ...");
    }
    if (mtu_of("vcan0") != (int)CANFD_MTU || mtu_of("vcan1") != (int)CAN_MTU) {
        skip("needs vcan0 with MTU 72 (CAN FD) and vcan1 with MTU 16 (classic)");
    }

    tcase_set_timeout(io, 60);
    tcase_set_timeout(link, 60);
    tcase_add_test(io, open_and_describe);
    tcase_add_test(io, kernel_filters);
    tcase_add_test(io, round_trip_classic_and_fd);
    tcase_add_test(io, raw_socket_frames_are_received);
    tcase_add_test(io, fd_frame_on_classic_interface_is_an_error);
    tcase_add_test(io, invalid_frames_are_refused);
    tcase_add_test(io, timestamps_monotonic_and_realtime);
    tcase_add_test(io, drop_counter);
    tcase_add_test(io, error_frames_delivered_and_classified);
    tcase_add_test(io, one_bus_two_interfaces);
    tcase_add_test(io, vcan_is_not_a_controller);
    suite_add_tcase(s, io);
    if (root && sh("ip -V >/dev/null 2>&1") == 0) {
        tcase_add_test(link, link_down_then_up_polled);
        tcase_add_test(link, link_up_seen_through_a_frame);
        if (sh("tc -V >/dev/null 2>&1") == 0) {
            tcase_add_test(link, tx_queue_full_bounded_retry);
        } else {
            fprintf(stderr, "test_socketcan_vcan: no tc: the full-queue test is left out\n");
        }
        tcase_add_test(link, link_deleted_and_recreated); /* last: vcan1 is new afterwards */
        suite_add_tcase(s, link);
    } else if (require()) {
        fprintf(stderr, "test_socketcan_vcan: link tests need root and ip(8)\n");
        return EXIT_FAILURE;
    } else {
        fprintf(stderr, "test_socketcan_vcan: not root or no ip(8): link tests left out\n");
    }
    sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
