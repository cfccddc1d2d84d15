/*
 * Example fusion firmware for a Cortex-M (MPS2 AN386 / AN500 under QEMU):
 * the radreg core linked the way a fusion engineer would, all state static.
 *
 *   CAN receive interrupt -> ring buffer (can_rx_isr: copies the frame, no
 *   other work) -> main loop: timers, plot assembler, pairing engine with
 *   IGMSR, Bias frames encoded and handed to the CAN transmitter.
 *
 * Under QEMU the CAN peripheral is a candump log read through semihosting
 * (argv[1]) and the transmitter writes a candump log (argv[2]); everything
 * between them is what a real image runs. Its Bias frames follow regd's
 * publication rules (tools/regd/pipeline.c: the period timer, the status
 * latch, the page layout), so that `regd --replay` on the same log and
 * configuration publishes the same frames: checked by firmware_replay_paper
 * (firmware/example/CMakeLists.txt).
 *
 * No printf: newlib's formatted output would link double formatting
 * (soft-float on the M4F); messages are fixed strings.
 */
#include <stdio.h>
#include <string.h>

#include "radreg/can_codec.h"
#include "radreg/candump.h"
#include "board.h"
#include "radreg/radreg.h"
#include "ship_config.h"

/* ---- receive ring buffer: filled by the ISR, drained by the main loop ------ */
#define RX_RING 64u /* a power of two */
typedef struct rx_slot {
    rr_can_frame frame;
    int64_t t_us; /* receive time stamp (the peripheral's timer) */
} rx_slot;
static rx_slot rx_ring[RX_RING];
static volatile uint32_t rx_head; /* written by the ISR only */
static volatile uint32_t rx_tail; /* written by the main loop only */
static uint32_t rx_overruns;

/* The receive interrupt: copy out of the mailbox, nothing else. */
static void can_rx_isr(const rr_can_frame *mailbox, int64_t t_us)
{
    const uint32_t head = rx_head;
    if (head - rx_tail == RX_RING) {
        rx_overruns++; /* the main loop fell behind: the frame is lost */
        return;
    }
    rx_ring[head % RX_RING].frame = *mailbox;
    rx_ring[head % RX_RING].t_us = t_us;
    __asm__ volatile("dmb" ::: "memory"); /* slot before index */
    rx_head = head + 1u;
}

static int rx_pop(rx_slot *out)
{
    const uint32_t tail = rx_tail;
    if (tail == rx_head) {
        return 0;
    }
    *out = rx_ring[tail % RX_RING];
    __asm__ volatile("dmb" ::: "memory");
    rx_tail = tail + 1u;
    return 1;
}

/* ---- the "CAN peripheral" under QEMU: a candump log in, a candump log out -- */
static FILE *bus_in, *bus_out;
static char line[RR_CANDUMP_LINE_MAX + 2];
static uint32_t bad_lines, tx_errors, bias_unrepresentable;

/* Deliver the next frame of the log to the ISR; 0 at the end of the log. */
static int peripheral_poll(void)
{
    while (fgets(line, sizeof line, bus_in) != NULL) {
        rr_candump_rec rec;
        size_t n = strlen(line);
        while (n > 0u && (line[n - 1u] == '\n' || line[n - 1u] == '\r')) {
            --n;
        }
        switch (rr_candump_parse(line, n, &rec)) {
        case RR_CANDUMP_FRAME:
            can_rx_isr(&rec.frame, rec.t_us);
            return 1;
        case RR_CANDUMP_SKIP:
            break;
        default:
            bad_lines++;
            break;
        }
    }
    return 0;
}

static void can_transmit(const rr_can_frame *f, int64_t t_us)
{
    rr_candump_rec rec;
    char out[RR_CANDUMP_LINE_MAX];
    int n;
    memset(&rec, 0, sizeof rec);
    rec.t_us = t_us;
    rec.frame = *f;
    memcpy(rec.ifname, "can0", 5);
    n = rr_candump_format(&rec, out, sizeof out - 1u);
    if (n < 0) {
        tx_errors++;
        return;
    }
    out[n++] = '\n';
    if (fwrite(out, 1, (size_t)n, bus_out) != (size_t)n) {
        tx_errors++;
    }
}

/* text, a decimal number, text: on stdout (no printf, see above) */
static void report(const char *before, uint32_t value, const char *after)
{
    char digits[11];
    int n = 0;
    do {
        digits[n++] = (char)('0' + (int)(value % 10u));
        value /= 10u;
    } while (value != 0u);
    fputs(before, stdout);
    while (n > 0) {
        fputc(digits[--n], stdout);
    }
    fputs(after, stdout);
}

/* ---- registration ------------------------------------------------------------ */
static rr_pairing engine;
static rr_can_asm assembler;
static rr_pair_event events[RR_PAIRING_MAX_EVENTS];

typedef struct radar_status {
    uint8_t latched;       /* Valid latch (hysteresis), as regd */
    uint8_t have_rx;       /* a sample arrived */
    uint8_t has_last_plot; /* plot-time order check */
    uint8_t bias_counter;  /* Bias frames' rolling counter */
    int64_t last_sample_rx_us;
    int64_t last_plot_t;
} radar_status;
static radar_status radars[RR_MAX_RADARS];

static int64_t now_us, next_bias_us, next_expire_us;
static const int64_t expire_period_us = FW_PART_GAP_US > 100000 ? FW_PART_GAP_US : 100000;

static int registered(unsigned r)
{
    return r < RR_MAX_RADARS && ((FW_RADAR_MASK >> r) & 1u) != 0u && r != FW_MAIN_RADAR;
}

static int bias_status(unsigned r)
{
    rr_estimate e;
    if (rr_pairing_estimate(&engine, (uint8_t)r, &e) != RR_OK || e.count == 0u) {
        return RR_CAN_BIAS_RESET;
    }
    if (!radars[r].have_rx || now_us - radars[r].last_sample_rx_us > FW_STALE_AFTER_US) {
        return RR_CAN_BIAS_STALE;
    }
    return radars[r].latched ? RR_CAN_BIAS_VALID : RR_CAN_BIAS_CONVERGING;
}

static void publish_bias(int64_t t_us)
{
    unsigned r;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        rr_can_bias b0, b1;
        rr_can_frame f0, f1;
        rr_estimate e;
        int status;
        if (!registered(r)) {
            continue;
        }
        status = bias_status(r);
        memset(&e, 0, sizeof e);
        (void)rr_pairing_estimate(&engine, (uint8_t)r, &e);
        memset(&b0, 0, sizeof b0);
        b0.radar = (uint8_t)r;
        b0.page = RR_CAN_BIAS_PAGE_ESTIMATE;
        b0.counter = radars[r].bias_counter;
        b0.status = (uint8_t)status;
        b0.bias_range_m = (rr_can_real)e.value.r;
        b0.bias_azimuth_rad = (rr_can_real)e.value.az;
        b0.bias_elevation_rad = (rr_can_real)e.value.el;
        b1 = b0;
        b1.page = RR_CAN_BIAS_PAGE_STATISTICS;
        b1.bias_range_m = b1.bias_azimuth_rad = b1.bias_elevation_rad = 0;
        b1.estimator = (uint8_t)RR_EST_IGMSR;
        b1.quality = e.quality < 0 ? (rr_can_real)0
                     : e.quality > 1 ? (rr_can_real)1
                                     : (rr_can_real)e.quality;
        b1.samples = e.count;
        if (rr_can_bias_pack(&b0, &f0) <= 0 || rr_can_bias_pack(&b1, &f1) <= 0) {
            bias_unrepresentable++; /* beyond the frame's range: not sent (regd alike) */
            continue;
        }
        can_transmit(&f0, t_us);
        can_transmit(&f1, t_us);
        radars[r].bias_counter = (uint8_t)((radars[r].bias_counter + 1u) & RR_CAN_COUNTER_MAX);
    }
}

/* Periodic work due up to t (the bias period and the assembler's timeout). */
static void advance(int64_t t)
{
    if (t < now_us) {
        t = now_us;
    }
    for (;;) {
        const int bias_first = next_bias_us <= next_expire_us;
        const int64_t due = bias_first ? next_bias_us : next_expire_us;
        if (due > t) {
            break;
        }
        now_us = due;
        if (bias_first) {
            publish_bias(due);
            next_bias_us = due + FW_BIAS_PERIOD_US;
        } else {
            (void)rr_can_asm_expire(&assembler, due);
            next_expire_us = due + expire_period_us;
        }
    }
    now_us = t;
}

static void handle_events(size_t n)
{
    size_t i;
    unsigned r;
    uint8_t updated[RR_MAX_RADARS];
    memset(updated, 0, sizeof updated);
    for (i = 0; i < n; ++i) {
        if (events[i].kind == (uint8_t)RR_PAIR_SAMPLE && registered(events[i].plot.radar) &&
            events[i].status == RR_OK) {
            updated[events[i].plot.radar] = 1u;
        }
    }
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        rr_estimate e;
        rr_status st;
        if (!updated[r]) {
            continue;
        }
        st = rr_pairing_estimate(&engine, (uint8_t)r, &e);
        radars[r].have_rx = 1u;
        radars[r].last_sample_rx_us = now_us;
        if (st != RR_OK || e.count == 0u) {
            radars[r].latched = 0u;
        } else if (!radars[r].latched) {
            if (e.count >= FW_VALID_MIN_SAMPLES && e.quality >= (rr_real)FW_VALID_MIN_QUALITY) {
                radars[r].latched = 1u;
            }
        } else if (e.quality < (rr_real)FW_INVALID_QUALITY) {
            radars[r].latched = 0u;
        }
    }
}

static void handle_plot(const rr_can_plot *cp)
{
    const uint8_t r = cp->radar;
    rr_plot p;
    size_t n = 0;
    p.t = cp->timestamp_us;
    p.m.r = (rr_real)cp->range_m;
    p.m.az = (rr_real)cp->azimuth_rad;
    p.m.el = (rr_real)cp->elevation_rad;
    p.track = cp->track;
    p.radar = r;
    p.quality = cp->quality;
    if (radars[r].has_last_plot && p.t <= radars[r].last_plot_t) {
        return; /* not after the radar's previous plot (PROTOCOL.md) */
    }
    if (rr_pairing_push(&engine, &p, events, RR_PAIRING_MAX_EVENTS, &n) != RR_OK) {
        return;
    }
    radars[r].has_last_plot = 1u;
    radars[r].last_plot_t = p.t;
    handle_events(n);
}

static void handle_frame(const rx_slot *s)
{
    uint8_t radar = 0;
    rr_can_plot plot;
    int kind;
    advance(s->t_us);
    if ((s->frame.flags & RR_CAN_FLAG_ERR) != 0u) {
        return;
    }
    kind = rr_can_classify(&s->frame, &radar);
    if ((kind == RR_CAN_KIND_PLOT_A || kind == RR_CAN_KIND_PLOT_B || kind == RR_CAN_KIND_PLOT_FD) &&
        ((FW_RADAR_MASK >> radar) & 1u) != 0u &&
        rr_can_asm_push(&assembler, &s->frame, now_us, &plot, NULL) == RR_CAN_ASM_COMPLETE) {
        handle_plot(&plot);
    }
}

static int init(void)
{
    static const rr_real sites_m[FW_N_SITES][3] = FW_SITES;
    static const rr_real noises[FW_N_SITES][3] = FW_NOISES;
    static rr_pairing_config cfg;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noise[RR_MAX_RADARS];
    unsigned r;
    memset(sites, 0, sizeof sites);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        const unsigned k = r < FW_N_SITES ? r : 0u;
        if (r < FW_N_SITES) {
            sites[r].x = (rr_real)sites_m[k][0];
            sites[r].y = (rr_real)sites_m[k][1];
            sites[r].z = (rr_real)sites_m[k][2];
        }
        noise[r].r = (rr_real)noises[k][0];
        noise[r].az = (rr_real)noises[k][1];
        noise[r].el = (rr_real)noises[k][2];
    }
    if (rr_pairing_config_default(&cfg, FW_RADAR_MASK, FW_MAIN_RADAR, sites, noise,
                                  RR_EST_IGMSR) != RR_OK ||
        rr_pairing_init(&engine, &cfg) != RR_OK ||
        rr_can_asm_init(&assembler, FW_PART_GAP_US) != RR_CAN_OK) {
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    rx_slot s;
    int more = 1, started = 0;
    if (argc < 3) {
        fputs("usage: firmware IN.log OUT.log (candump -L logs, through semihosting)\n", stderr);
        return 2;
    }
    bus_in = fopen(argv[1], "r");
    bus_out = fopen(argv[2], "w");
    if (bus_in == NULL || bus_out == NULL || init() != 0) {
        fputs("firmware: cannot open the logs or initialise the core\n", stderr);
        return 1;
    }
    while (more || rx_tail != rx_head) {
        /* the peripheral raises the interrupt for up to a ring's worth of frames */
        while (more && rx_head - rx_tail < RX_RING) {
            more = peripheral_poll();
        }
        while (rx_pop(&s)) {
            if (!started) { /* timers start with the first frame, as regd's replay */
                now_us = s.t_us;
                next_bias_us = s.t_us;
                next_expire_us = s.t_us + expire_period_us;
                started = 1;
            }
            handle_frame(&s);
        }
    }
    if (started) { /* end of the log: decide what is pending, publish once more */
        size_t n = 0;
        if (rr_pairing_flush(&engine, events, RR_PAIRING_MAX_EVENTS, &n) == RR_OK) {
            handle_events(n);
        }
        publish_bias(now_us);
    }
    if (fclose(bus_out) != 0) {
        tx_errors++;
    }
    fclose(bus_in);
    report("firmware: stack high-water mark ", rr_board_stack_used(), " bytes\n");
    if (bad_lines > 0u || tx_errors > 0u || rx_overruns > 0u) {
        fputs("firmware: bad log lines, transmit errors or receive overruns\n", stderr);
        return 1;
    }
    return 0;
}
