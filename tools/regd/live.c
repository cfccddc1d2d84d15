/* regd live mode (live.h). */
#define _DEFAULT_SOURCE 1

#include "live.h"

#include <errno.h>
#include <string.h>
#include <sysexits.h>
#include <time.h>

#include "log.h"
#include "radreg/socketcan.h"
#include "radreg/static_assert.h"
#include "sig.h"
#include "stats.h"

/* Link state is kept per bus interface index; the configuration's sizes are
 * the driver's (config.h does not include the driver). */
RR_STATIC_ASSERT(RR_SC_MAX_IFACES <= REGD_MAX_LINKS, links_fit);
RR_STATIC_ASSERT(REGD_MAX_INPUTS == RR_SC_MAX_IFACES, inputs_are_the_bus_interfaces);
RR_STATIC_ASSERT(REGD_IFNAME_SIZE == RR_SC_IFNAME_SIZE, ifname_size);

/* The longest wait in one rr_sc_recv call: link checks happen inside it. */
#define MAX_WAIT_MS 100

typedef struct live_io {
    rr_sc_bus bus;
    uint8_t is_input[RR_SC_MAX_IFACES];
    uint8_t out_index;
    uint8_t n;
    uint8_t nofd_logged;
} live_io;

static live_io g_io;

static int live_send(void *ctx, const rr_can_frame *f, int64_t t_us)
{
    live_io *io = (live_io *)ctx;
    const rr_sc_status st = rr_sc_send(&io->bus, io->out_index, f);
    (void)t_us;
    if (st == RR_SC_E_NOFD && !io->nofd_logged) {
        io->nofd_logged = 1u;
        regd_error("output interface cannot send CAN FD frames: set [output] corrected_frames = "
                   "classic, or bring the link up with 'fd on'");
    }
    return st == RR_SC_OK ? 0 : -1;
}

/* Open every interface once: the inputs, then the output if it is another. */
static int open_links(live_io *io, const regd_config *cfg)
{
    rr_sc_config sc;
    unsigned i;
    uint8_t index;
    rr_sc_status st = rr_sc_bus_init(&io->bus);
    if (st != RR_SC_OK) {
        regd_error("epoll: %s (%s)", rr_sc_status_str(st), strerror(rr_sc_errno(&io->bus)));
        return -1;
    }
    rr_sc_config_default(&sc);
    sc.fd = cfg->fd;
    sc.rcvbuf_bytes = cfg->rcvbuf_bytes;
    for (i = 0; i <= cfg->n_input; ++i) {
        const char *name = (i < cfg->n_input) ? cfg->input[i] : cfg->output;
        rr_sc_iface_info info;
        unsigned k;
        int dup = 0;
        for (k = 0; k < cfg->n_input && i == cfg->n_input; ++k) {
            dup |= strcmp(cfg->input[k], name) == 0;
        }
        if (dup) {
            continue;
        }
        if (i == cfg->n_input) {
            /* Output only: receive nothing but error frames and link events. */
            sc.n_filters = 1u;
            sc.filters[0].id = 0u;
            sc.filters[0].mask = 0u;
            sc.filters[0].flags = RR_SC_FILTER_INVERT;
        }
        st = rr_sc_open(&io->bus, name, &sc, &index);
        if (st != RR_SC_OK) {
            regd_error("%s: cannot open: %s (%s)%s", name, rr_sc_status_str(st),
                       strerror(rr_sc_errno(&io->bus)),
                       st == RR_SC_E_SOCKET && rr_sc_errno(&io->bus) == EAFNOSUPPORT
                           ? ": the kernel has no CAN_RAW (modprobe can_raw)"
                           : "");
            return -1;
        }
        io->is_input[index] = (uint8_t)(i < cfg->n_input);
        if (strcmp(name, cfg->output) == 0) {
            io->out_index = index;
        }
        (void)rr_sc_get_info(&io->bus, index, &info);
        regd_info("%s: opened (%s%s, link %s%s)", name, i < cfg->n_input ? "input" : "output",
                  strcmp(name, cfg->output) == 0 && i < cfg->n_input ? " and output" : "",
                  info.up ? "up" : "down", info.fd ? ", CAN FD" : "");
        if (i < cfg->n_input && cfg->rcvbuf_bytes > 0 && info.rcvbuf_bytes > 0 &&
            info.rcvbuf_bytes < cfg->rcvbuf_bytes) {
            regd_warn("%s: receive buffer %ld KiB of the %ld KiB asked ([can] rcvbuf_kib): "
                      "the kernel caps it at net.core.rmem_max; raise it (sysctl -w "
                      "net.core.rmem_max=%ld) or bursts may be dropped",
                      name, (long)info.rcvbuf_bytes / 1024, (long)cfg->rcvbuf_bytes / 1024,
                      (long)cfg->rcvbuf_bytes);
        }
        io->n++;
    }
    return 0;
}

static void handle_event(regd_app *app, live_io *io, const rr_sc_event *ev)
{
    regd_daemon *d = &app->d;
    const regd_config *cfg = &app->cfg[app->cur];
    rr_sc_iface_info info;
    int result;
    (void)rr_sc_get_info(&io->bus, ev->iface, &info);
    if (ev->drops_new > 0u) {
        d->n.hb[RR_CAN_HB_KERNEL_DROPS] += ev->drops_new;
        regd_warn("%s: the kernel dropped %lu frames (receive queue overflow; total %llu)",
                  info.name, (unsigned long)ev->drops_new, (unsigned long long)ev->drops_total);
    }
    switch (ev->kind) {
    case RR_SC_EV_FRAME:
        if (!io->is_input[ev->iface]) {
            break;
        }
        d->t_in_ns = regd_mono_ns();
        (void)regd_daemon_frame(d, &ev->frame, d->t_in_ns / 1000, ev->t_us, ev->iface);
        break;
    case RR_SC_EV_ERROR_FRAME:
        d->t_in_ns = 0;
        result = regd_daemon_frame(d, &ev->frame, regd_mono_us(), ev->t_us, ev->iface);
        if ((result & REGD_FRAME_BUS_OFF) != 0 && cfg->restart_on_bus_off && info.controller) {
            const rr_sc_status st = rr_sc_restart(&io->bus, ev->iface);
            if (st == RR_SC_OK) {
                regd_info("%s: bus-off: controller restarted", info.name);
            } else {
                regd_error("%s: bus-off: restart failed: %s (%s; regd needs CAP_NET_ADMIN for "
                           "this, or set the link's restart-ms)",
                           info.name, rr_sc_status_str(st), strerror(rr_sc_errno(&io->bus)));
            }
        }
        break;
    case RR_SC_EV_LINK_DOWN:
        if (ev->iface < REGD_MAX_LINKS) {
            d->link_down[ev->iface] = 1u;
        }
        regd_warn("%s: link %s: Degraded until it comes back", info.name,
                  ev->sys_errno == ENODEV ? "vanished" : "down");
        break;
    case RR_SC_EV_LINK_UP:
        if (ev->iface < REGD_MAX_LINKS) {
            d->link_down[ev->iface] = 0u;
        }
        regd_info("%s: link up again", info.name);
        break;
    default:
        break;
    }
}

int regd_run_live(regd_app *app)
{
    live_io *io = &g_io;
    regd_daemon *d = &app->d;
    unsigned errors = 0;
    memset(io, 0, sizeof *io);
    if (open_links(io, &app->cfg[app->cur]) != 0) {
        rr_sc_bus_close(&io->bus);
        return EX_UNAVAILABLE;
    }
    d->out.send = live_send;
    d->out.ctx = io;
    regd_daemon_start(d, regd_mono_us(), regd_wall_us());
    regd_info("running");
    /* The main loop: wait for a frame or the next timer, whichever first. */
    while (!regd_app_poll_signals(app)) {
        rr_sc_event ev;
        const int64_t now = regd_mono_us();
        const int64_t due = regd_daemon_next_due(d);
        int64_t wait_ms = (due == INT64_MAX) ? MAX_WAIT_MS : (due - now + 999) / 1000;
        rr_sc_status st;
        if (wait_ms < 0) {
            wait_ms = 0;
        } else if (wait_ms > MAX_WAIT_MS) {
            wait_ms = MAX_WAIT_MS;
        }
        st = rr_sc_recv(&io->bus, (int32_t)wait_ms, &ev);
        if (st == RR_SC_OK) {
            handle_event(app, io, &ev);
            errors = 0;
        } else if (st < 0) {
            const struct timespec pause = {0, 10 * 1000 * 1000};
            if (errors++ < 5u) {
                regd_error("receive: %s (%s)", rr_sc_status_str(st), strerror(rr_sc_errno(&io->bus)));
            }
            (void)nanosleep(&pause, NULL); /* no busy loop on a persistent error */
        }
        regd_daemon_advance(d, regd_mono_us());
    }
    regd_info("signal %d: stopping", (int)regd_sig_stop);
    regd_daemon_stop(d);
    rr_sc_bus_close(&io->bus);
    return EX_OK;
}
