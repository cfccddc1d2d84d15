/* regd live mode (live.h). */
#define _DEFAULT_SOURCE 1

#include "live.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sysexits.h>
#include <time.h>

#include "log.h"
#include "notify.h"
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

/* How often an interface that does not exist yet is looked for. */
#define RETRY_MISSING_US 1000000

/* An interface of the configuration that did not exist at start: opened
 * when it appears. Until then it holds a link_down slot (Degraded). */
typedef struct live_missing {
    char name[RR_SC_IFNAME_SIZE];
    uint8_t is_input;
    uint8_t is_output;
} live_missing;

typedef struct live_io {
    rr_sc_bus bus;
    uint8_t is_input[RR_SC_MAX_IFACES];
    uint8_t out_index;
    uint8_t out_open;            /* the output interface is open */
    uint8_t n;                   /* interfaces open (bus indices 0 .. n-1) */
    uint8_t nofd_logged;
    live_missing missing[RR_SC_MAX_IFACES];
    uint8_t n_missing;
    int64_t next_retry_us;
} live_io;

static live_io g_io;

static int live_send(void *ctx, const rr_can_frame *f, int64_t t_us)
{
    live_io *io = (live_io *)ctx;
    rr_sc_status st;
    (void)t_us;
    if (!io->out_open) {
        return -1; /* the output interface does not exist yet: a send failure */
    }
    st = rr_sc_send(&io->bus, io->out_index, f);
    if (st == RR_SC_E_NOFD && !io->nofd_logged) {
        io->nofd_logged = 1u;
        regd_error("output interface cannot send CAN FD frames: set [output] corrected_frames = "
                   "classic, or bring the link up with 'fd on'");
    }
    return st == RR_SC_OK ? 0 : -1;
}

/* The missing interfaces take the bus indices they will get when they
 * appear (rr_sc_open hands them out in order): down until then. */
static void mark_missing(const live_io *io, regd_daemon *d)
{
    unsigned k;
    for (k = io->n; k < REGD_MAX_LINKS; ++k) {
        d->link_down[k] = (uint8_t)(k < (unsigned)io->n + io->n_missing);
    }
}

/* Open one interface. RR_SC_E_NODEV is returned unlogged (the caller waits
 * for it); other errors are logged. */
static rr_sc_status open_one(live_io *io, regd_daemon *d, const regd_config *cfg,
                             const char *name, int is_input, int is_output)
{
    rr_sc_config sc;
    rr_sc_iface_info info;
    uint8_t index;
    rr_sc_status st;
    rr_sc_config_default(&sc);
    sc.fd = cfg->fd;
    sc.rcvbuf_bytes = cfg->rcvbuf_bytes;
    if (!is_input) {
        /* Output only: receive nothing but error frames and link events. */
        sc.n_filters = 1u;
        sc.filters[0].id = 0u;
        sc.filters[0].mask = 0u;
        sc.filters[0].flags = RR_SC_FILTER_INVERT;
    }
    st = rr_sc_open(&io->bus, name, &sc, &index);
    if (st == RR_SC_E_NODEV) {
        return st;
    }
    if (st != RR_SC_OK) {
        regd_error("%s: cannot open: %s (%s)%s", name, rr_sc_status_str(st),
                   strerror(rr_sc_errno(&io->bus)),
                   st == RR_SC_E_SOCKET && rr_sc_errno(&io->bus) == EAFNOSUPPORT
                       ? ": the kernel has no CAN_RAW (modprobe can_raw)"
                       : "");
        return st;
    }
    io->is_input[index] = (uint8_t)(is_input != 0);
    if (is_output) {
        io->out_index = index;
        io->out_open = 1u;
    }
    (void)rr_sc_get_info(&io->bus, index, &info);
    if (index < REGD_MAX_LINKS) {
        d->link_down[index] = (uint8_t)!info.up;
    }
    regd_info("%s: opened (%s%s, link %s%s)", name, is_input ? "input" : "output",
              is_output && is_input ? " and output" : "", info.up ? "up" : "down",
              info.fd ? ", CAN FD" : "");
    if (is_input && cfg->rcvbuf_bytes > 0 && info.rcvbuf_bytes > 0 &&
        info.rcvbuf_bytes < cfg->rcvbuf_bytes) {
        regd_warn("%s: receive buffer %ld KiB of the %ld KiB asked ([can] rcvbuf_kib): "
                  "the kernel caps it at net.core.rmem_max; raise it (sysctl -w "
                  "net.core.rmem_max=%ld) or bursts may be dropped",
                  name, (long)info.rcvbuf_bytes / 1024, (long)cfg->rcvbuf_bytes / 1024,
                  (long)cfg->rcvbuf_bytes);
    }
    io->n++;
    return RR_SC_OK;
}

/* Open every interface once: the inputs, then the output if it is another.
 * One that does not exist yet is waited for, like a link that is down. */
static int open_links(live_io *io, regd_daemon *d, const regd_config *cfg)
{
    unsigned i;
    rr_sc_status st = rr_sc_bus_init(&io->bus);
    if (st != RR_SC_OK) {
        regd_error("epoll: %s (%s)", rr_sc_status_str(st), strerror(rr_sc_errno(&io->bus)));
        return -1;
    }
    for (i = 0; i <= cfg->n_input; ++i) {
        const char *name = (i < cfg->n_input) ? cfg->input[i] : cfg->output;
        const int is_input = i < cfg->n_input;
        const int is_output = strcmp(name, cfg->output) == 0;
        unsigned k;
        int dup = 0;
        for (k = 0; k < cfg->n_input && !is_input; ++k) {
            dup |= strcmp(cfg->input[k], name) == 0;
        }
        if (dup) {
            continue;
        }
        st = open_one(io, d, cfg, name, is_input, is_output);
        if (st == RR_SC_E_NODEV) {
            live_missing *m = &io->missing[io->n_missing++];
            (void)snprintf(m->name, sizeof m->name, "%s", name);
            m->is_input = (uint8_t)is_input;
            m->is_output = (uint8_t)is_output;
            regd_warn("%s: no such interface yet: Degraded, waiting for it to appear", name);
        } else if (st != RR_SC_OK) {
            return -1;
        }
    }
    mark_missing(io, d);
    return 0;
}

/* Look for the missing interfaces again (every RETRY_MISSING_US). */
static void retry_missing(live_io *io, regd_daemon *d, const regd_config *cfg, int64_t now_us)
{
    unsigned i = 0;
    if (io->n_missing == 0u || now_us < io->next_retry_us) {
        return;
    }
    io->next_retry_us = now_us + RETRY_MISSING_US;
    while (i < io->n_missing) {
        const live_missing m = io->missing[i];
        const rr_sc_status st = open_one(io, d, cfg, m.name, m.is_input, m.is_output);
        if (st == RR_SC_E_NODEV) {
            ++i;
            continue;
        }
        if (st != RR_SC_OK) {
            regd_error("%s: appeared but cannot be opened; trying again", m.name);
            ++i;
            continue;
        }
        regd_info("%s: appeared", m.name);
        io->missing[i] = io->missing[io->n_missing - 1u];
        io->n_missing--;
    }
    mark_missing(io, d);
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
    char status[512];
    memset(io, 0, sizeof *io);
    if (open_links(io, d, &app->cfg[app->cur]) != 0) {
        rr_sc_bus_close(&io->bus);
        return EX_UNAVAILABLE;
    }
    io->next_retry_us = regd_mono_us() + RETRY_MISSING_US;
    d->out.send = live_send;
    d->out.ctx = io;
    regd_daemon_start(d, regd_mono_us(), regd_wall_us());
    regd_info("running");
    regd_notify_ready(regd_notify_status_text(d, status, sizeof status));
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
        retry_missing(io, d, &app->cfg[app->cur], regd_mono_us());
        regd_daemon_advance(d, regd_mono_us());
    }
    regd_notify_stopping();
    regd_info("signal %d: stopping", (int)regd_sig_stop);
    regd_daemon_stop(d);
    rr_sc_bus_close(&io->bus);
    return EX_OK;
}
