/*
 * libFuzzer target: the pairing engine fed random plots, with times over the
 * whole int64 range (issue 9: check_ahead overflowed on far-apart times).
 * Built with -fsanitize=fuzzer,address,undefined and -fno-sanitize-recover,
 * so any signed overflow or other undefined behaviour aborts.
 *
 * Input: a header (main radar, radar mask, estimator kind, track timeout,
 * max gap, jump_plots, clock_reset_plots), then records of 16 bytes:
 *   op (low 2 bits: push, push near the previous time, flush, shift /
 *   restore), radar, track (2), time (8, raw int64 or a delta), range,
 *   azimuth, elevation (1 byte each, mapped onto their domain or beyond).
 * Properties checked (abort on violation):
 *  - push returns one of its documented statuses, and its time verdict
 *    agrees with the status;
 *  - a push or flush never reports more than RR_PAIRING_MAX_EVENTS events;
 *  - every accepted plot of a non-main radar is decided exactly once (after
 *    the final flush nothing is pending and the events match the plots);
 *  - a sample taken with RR_OK is finite and so is the estimate;
 *  - correction of a plot returns a documented status.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/pairing.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CHECK(c)       \
    do {               \
        if (!(c)) {    \
            abort();   \
        }              \
    } while (0)

static rr_pairing eng;
static rr_estimator saved;
static rr_pair_event events[RR_PAIRING_MAX_EVENTS];

static int64_t get_i64(const uint8_t *p)
{
    uint64_t v = 0;
    int i;
    for (i = 7; i >= 0; --i) {
        v = (v << 8) | p[i];
    }
    return (int64_t)v; /* two's complement on every target we build for */
}

static int finite_sph(const rr_sph *s)
{
    return s->r == s->r && s->az == s->az && s->el == s->el && s->r - s->r == 0 &&
           s->az - s->az == 0 && s->el - s->el == 0;
}

/* A duration from one byte: small, ordinary, or enormous (up to INT64_MAX). */
static rr_time_us duration(uint8_t b)
{
    static const rr_time_us table[8] = {1, 1000, 1000000, 10000000, 60000000,
                                        3600000000LL, INT64_MAX / 2, INT64_MAX};
    const rr_time_us base = table[b & 7u], extra = (rr_time_us)(b >> 3);
    return (base > INT64_MAX - extra) ? INT64_MAX : base + extra;
}

static unsigned long count_events(size_t n)
{
    size_t i;
    CHECK(n <= RR_PAIRING_MAX_EVENTS);
    for (i = 0; i < n; ++i) {
        const rr_pair_event *ev = &events[i];
        CHECK(ev->kind == RR_PAIR_SAMPLE || ev->kind == RR_PAIR_UNPAIRED);
        CHECK(ev->plot.radar != eng.cfg.main_radar);
        if (ev->kind == RR_PAIR_SAMPLE && ev->status == RR_OK) {
            rr_estimate e;
            CHECK(finite_sph(&ev->sample));
            if (rr_pairing_estimate(&eng, ev->plot.radar, &e) == RR_OK) {
                CHECK(finite_sph(&e.value) && finite_sph(&e.std_error));
            }
        }
    }
    return (unsigned long)n;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rr_pairing_config cfg;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    unsigned long accepted_other = 0, decided = 0;
    rr_time_us prev_t = 0;
    uint8_t main;
    uint32_t mask;
    size_t off, n;
    unsigned i;
    if (size < 8u) {
        return 0;
    }
    main = (uint8_t)(data[0] % RR_MAX_RADARS);
    mask = (uint32_t)(data[1] | (1u << main)) & (uint32_t)((1u << RR_MAX_RADARS) - 1u);
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        sites[i].x = (rr_real)(10.0 * i);
        sites[i].y = (rr_real)(-7.0 * i);
        sites[i].z = (rr_real)5.0;
        noises[i].r = (rr_real)50.0;
        noises[i].az = (rr_real)0.003;
        noises[i].el = (rr_real)0.003;
    }
    if (rr_pairing_config_default(&cfg, mask, main, sites, noises,
                                  (rr_estimator_kind)(data[2] % RR_EST_KIND_COUNT)) != RR_OK) {
        return 0;
    }
    cfg.track_timeout_us = duration(data[3]);
    cfg.max_gap_us = duration(data[4]);
    cfg.jump_plots = 1u + data[5] % 4u;
    cfg.clock_reset_plots = 1u + data[6] % 4u;
    if (data[7] & 1u) {
        (void)rr_pairing_config_set_estimator(&cfg, RR_ALL_RADARS, "window", 16.0);
    }
    CHECK(rr_pairing_init(&eng, &cfg) == RR_OK);

    for (off = 8; off + 16u <= size; off += 16u) {
        const uint8_t *rec = data + off;
        const unsigned op = rec[0] & 3u;
        rr_plot p;
        rr_status st;
        rr_pairing_time ti;
        p.radar = (uint8_t)(rec[1] % (RR_MAX_RADARS + 1u)); /* one beyond: unconfigured */
        p.track = (uint16_t)(rec[2] | (rec[3] << 8));
        p.t = get_i64(rec + 4);
        if (op == 1u) {
            /* near the previous time: what real traffic looks like */
            const int64_t d = (int64_t)(int16_t)(rec[4] | (rec[5] << 8)) * 1000;
            p.t = prev_t + d; /* |prev_t| <= RR_TIME_LIMIT_US: no overflow */
        }
        p.m.r = (rec[12] == 255u) ? (rr_real)-1.0 : (rr_real)(1000.0 + 300.0 * rec[12]);
        p.m.az = (rr_real)(rec[13] * (6.283185307179586 / 256.0));
        p.m.el = (rec[14] == 255u) ? (rr_real)2.0 : (rr_real)((rec[14] - 128) * 0.012);
        p.quality = rec[15];
        if (op == 2u) {
            st = rr_pairing_flush(&eng, events, RR_PAIRING_MAX_EVENTS, &n);
            CHECK(st == RR_OK && eng.n_pending == 0u);
            decided += count_events(n);
            continue;
        }
        if (op == 3u) {
            if (rec[15] & 1u) {
                CHECK(rr_pairing_shift_time(&eng, p.t) == RR_OK);
            } else {
                const uint8_t r = (uint8_t)(rec[1] % RR_MAX_RADARS);
                const rr_estimator *e = rr_pairing_estimator(&eng, r);
                if (e != NULL) {
                    saved = *e;
                    (void)rr_estimator_shift_time(&saved, get_i64(rec + 4));
                    st = rr_pairing_restore_estimator(&eng, r, &saved);
                    CHECK(st == RR_OK || st == RR_E_STATE);
                }
            }
            continue;
        }
        st = rr_pairing_push(&eng, &p, events, RR_PAIRING_MAX_EVENTS, &n);
        CHECK(st == RR_OK || st == RR_E_ARG || st == RR_E_NONFINITE || st == RR_E_RANGE ||
              st == RR_E_TIME);
        CHECK(rr_pairing_time_info(&eng, &ti) == RR_OK);
        if (st == RR_OK) {
            CHECK(ti.verdict == RR_TIME_IN_ORDER || ti.verdict == RR_TIME_JUMP ||
                  ti.verdict == RR_TIME_RETURN || ti.verdict == RR_TIME_RESET);
            CHECK(ti.verdict != RR_TIME_RESET || ti.shift_us < 0);
            if (p.radar != cfg.main_radar) {
                accepted_other++;
            }
            prev_t = p.t;
        } else if (st == RR_E_TIME) {
            CHECK(ti.verdict == RR_TIME_BACKWARDS || ti.verdict == RR_TIME_AHEAD);
        } else {
            CHECK(ti.verdict == RR_TIME_IN_ORDER || ti.verdict == RR_TIME_OUT_OF_DOMAIN);
            CHECK(ti.verdict != RR_TIME_OUT_OF_DOMAIN || st == RR_E_ARG);
        }
        decided += count_events(n);
        if (p.radar < RR_MAX_RADARS && ((mask >> p.radar) & 1u)) {
            rr_plot out;
            st = rr_pairing_correct(&eng, &p, &out);
            CHECK(st == RR_OK || st == RR_E_EMPTY || st == RR_E_RANGE);
        }
    }
    CHECK(rr_pairing_flush(&eng, events, RR_PAIRING_MAX_EVENTS, &n) == RR_OK);
    decided += count_events(n);
    CHECK(eng.n_pending == 0u);
    CHECK(decided == accepted_other); /* every accepted plot decided once */
    return 0;
}
