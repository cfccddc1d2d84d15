/* The pairing engine at the protocol's design load (PROTOCOL.md section 8:
 * 8 radars, 64 tracks each) and beyond it (pairing.h, 6.). At the default
 * limits (RADREG_MAX_TRACKS, RADREG_MAX_PENDING) every radar registers, no
 * track is evicted or refused and under 1 % of the plots are decided early,
 * whichever radar is main; beyond capacity samples keep flowing and the
 * drops are counted in one capacity episode. */
#include <stdio.h>

#include "scene.h"

static rr_pairing eng;
static rr_pair_event events[RR_PAIRING_MAX_EVENTS];
static scene sc;

/* Scan periods of the 8 radars, seconds: the fastest is radar 3. */
static const double periods[8] = {1.7, 2.3, 4.1, 1.2, 2.9, 3.5, 4.8, 2.0};

typedef struct outcome {
    unsigned long plots_other, samples_total, decided;
    unsigned long samples[RR_MAX_RADARS];
} outcome;

static void run(unsigned n_radars, unsigned main, unsigned targets, double duration,
                outcome *o)
{
    scene_cfg c;
    rr_pairing_config cfg;
    size_t i, n, k;
    unsigned r;
    memset(&c, 0, sizeof c);
    memset(o, 0, sizeof *o);
    c.n_radars = n_radars;
    c.main = main;
    for (r = 0; r < n_radars; ++r) {
        c.period[r] = periods[r];
    }
    c.n_targets = targets;
    c.duration = duration;
    c.seed = 100u + main;
    c.t0 = 5000000;
    c.noise_r = 30.0;
    c.noise_a = 0.05 * DEG;
    scene_make(&sc, &c);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    for (i = 0; i < sc.n; ++i) {
        ck_assert_int_eq(rr_pairing_push(&eng, &sc.plots[i], events, RR_PAIRING_MAX_EVENTS, &n),
                         RR_OK);
        o->plots_other += sc.plots[i].radar != main;
        for (k = 0; k < n; ++k) {
            if (events[k].kind == RR_PAIR_SAMPLE && events[k].status == RR_OK) {
                o->samples[events[k].plot.radar]++;
                o->samples_total++;
            }
        }
        o->decided += n;
    }
    ck_assert_int_eq(rr_pairing_flush(&eng, events, RR_PAIRING_MAX_EVENTS, &n), RR_OK);
    for (k = 0; k < n; ++k) {
        if (events[k].kind == RR_PAIR_SAMPLE && events[k].status == RR_OK) {
            o->samples[events[k].plot.radar]++;
            o->samples_total++;
        }
    }
    o->decided += n;
    ck_assert_uint_eq(o->decided, o->plots_other); /* nothing lost */
    printf("radars %u main %u targets %u: %zu plots, %lu samples, forced %u (%.3f %%), "
           "evictions %u, refused %u, episodes %u, pending high water %u of %d\n",
           n_radars, main, targets, sc.n, o->samples_total, eng.stats.forced,
           100.0 * eng.stats.forced / (double)o->plots_other, eng.stats.track_evictions,
           eng.stats.tracks_refused, eng.stats.capacity_episodes, eng.stats.pending_high_water,
           RR_MAX_PENDING);
    scene_free(&sc);
}

START_TEST(design_load)
{
    /* main: the slowest (6), a middle one (1), the second fastest (0) */
    const unsigned mains[3] = {6, 1, 0};
    const unsigned main = mains[_i];
    outcome o;
    unsigned r;
    if (RR_MAX_RADARS < 8 || RR_MAX_TRACKS < 64) {
        return; /* a build below the design load (a microcontroller preset) */
    }
    run(8, main, 64, 240, &o);
    ck_assert_uint_eq(eng.stats.track_evictions, 0);
    ck_assert_uint_eq(eng.stats.tracks_refused, 0);
    ck_assert_msg(eng.stats.forced * 100.0 < (double)o.plots_other,
                  "forced %u of %lu plots", eng.stats.forced, o.plots_other);
    for (r = 0; r < 8; ++r) {
        if (r != main) {
            /* most of the radar's plots of 64 targets become samples */
            const double scans = 240.0 / periods[r];
            ck_assert_msg((double)o.samples[r] > 0.8 * 64 * scans, "radar %u: %lu samples", r,
                          o.samples[r]);
            ck_assert_uint_eq(eng.stats.samples[r], o.samples[r]);
        }
    }
}
END_TEST

START_TEST(beyond_capacity_keeps_registering)
{
    /* More targets than tracks: the engine keeps the tracks it follows,
     * refuses the new ones, and every registered radar still gets samples. */
    const unsigned targets[2] = {RR_MAX_TRACKS + 1, 1000};
    outcome o;
    unsigned r;
    if (RR_MAX_RADARS < 3) {
        return;
    }
    run(3, 2, targets[_i], 120, &o);
    for (r = 0; r < 2; ++r) {
        ck_assert_msg(o.samples[r] > 200, "radar %u: %lu samples with %u targets", r,
                      o.samples[r], targets[_i]);
    }
    ck_assert_uint_gt(eng.stats.tracks_refused, 0);
    ck_assert_uint_eq(eng.stats.track_evictions, 0); /* every kept track is still followed */
    ck_assert_uint_eq(eng.stats.capacity_episodes, 1);
    ck_assert_uint_eq(eng.stats.capacity_exceeded, 1);
}
END_TEST

START_TEST(capacity_episode_ends)
{
    /* An episode ends after track_timeout_us of main time without a drop,
     * and the next drop starts a second one. */
    rr_pairing_config cfg;
    scene_cfg c;
    size_t i;
    memset(&c, 0, sizeof c);
    c.n_radars = 2;
    c.main = 0;
    c.period[0] = 2.0;
    c.period[1] = 3.0;
    c.n_targets = 4;
    c.duration = 400;
    c.seed = 9;
    c.t0 = 0;
    scene_make(&sc, &c);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    for (i = 0; i < sc.n; ++i) {
        const int in_burst = (sc.plots[i].t > 100000000 && sc.plots[i].t < 101000000) ||
                             (sc.plots[i].t > 300000000 && sc.plots[i].t < 301000000);
        ck_assert_int_eq(rr_pairing_push(&eng, &sc.plots[i], NULL, 0, NULL), RR_OK);
        if (in_burst && sc.plots[i].radar == 0) {
            /* a burst of new main track numbers fills the table */
            unsigned k;
            for (k = 0; k < RR_MAX_TRACKS + 5; ++k) {
                rr_plot p = sc.plots[i];
                p.track = (uint16_t)(20000 + (sc.plots[i].t / 1000) % 1000 * 50 + k);
                p.t += 1 + k;
                if (rr_pairing_push(&eng, &p, NULL, 0, NULL) != RR_OK) {
                    break;
                }
            }
        }
        if (sc.plots[i].t > 200000000 && sc.plots[i].t < 250000000) {
            ck_assert_uint_eq(eng.stats.capacity_exceeded, 0);
        }
    }
    ck_assert_uint_eq(eng.stats.capacity_episodes, 2);
    scene_free(&sc);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("capacity");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_loop_test(tc, design_load, 0, 3);
    tcase_add_loop_test(tc, beyond_capacity_keeps_registering, 0, 2);
    tcase_add_test(tc, capacity_episode_ends);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
