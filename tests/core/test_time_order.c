/* The pairing engine as the one owner of time order (pairing.h, 5.): the
 * per-radar rule, a reset of the shared mission clock, a stuck timestamp
 * bit on a non-main and on the main radar, a radar whose clock comes back,
 * a restored estimator newer than the data, and times at the edges of
 * int64. Each case feeds a sequence with refused plots and checks every
 * push's status and verdict, and that registration goes on afterwards. */
#include "scene.h"

#define MAIN 0u
#define REG 1u
#define STUCK_BIT ((rr_time_us)1 << 40) /* about 12.7 days */

static rr_pairing eng, ref_eng;
static rr_pair_event events[RR_PAIRING_MAX_EVENTS];

static void two_radar_scene(scene *sc, double duration, uint64_t seed)
{
    scene_cfg c;
    memset(&c, 0, sizeof c);
    c.n_radars = 2;
    c.main = MAIN;
    c.period[MAIN] = 2.0;
    c.period[REG] = 3.1;
    c.n_targets = 3;
    c.duration = duration;
    c.seed = seed;
    c.t0 = 1000000000;
    scene_make(sc, &c);
}

static rr_time_verdict verdict(const rr_pairing *e)
{
    rr_pairing_time ti;
    ck_assert_int_eq(rr_pairing_time_info(e, &ti), RR_OK);
    return ti.verdict;
}

/* Push and count the events; samples of REG. */
static rr_status push(rr_pairing *e, const rr_plot *p, unsigned *samples, unsigned *decided)
{
    size_t n = 0, i;
    const rr_status st = rr_pairing_push(e, p, events, RR_PAIRING_MAX_EVENTS, &n);
    for (i = 0; i < n; ++i) {
        if (events[i].kind == RR_PAIR_SAMPLE && events[i].status == RR_OK) {
            ++*samples;
        }
    }
    *decided += (unsigned)n;
    return st;
}

static unsigned run_reference(const scene *sc)
{
    rr_pairing_config cfg;
    unsigned samples = 0, decided = 0;
    size_t i;
    scene_engine(sc, &ref_eng, &cfg, RR_EST_IGMSR);
    for (i = 0; i < sc->n; ++i) {
        ck_assert_int_eq(push(&ref_eng, &sc->plots[i], &samples, &decided), RR_OK);
    }
    return samples;
}

START_TEST(per_radar_rule)
{
    /* regd's former rule, now the engine's: a plot not after its radar's
     * newest plot is refused whatever its track number. */
    scene sc;
    rr_pairing_config cfg;
    unsigned s = 0, d = 0;
    size_t i, last_reg = 0, last_main = 0;
    rr_plot p;
    two_radar_scene(&sc, 60, 1);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    for (i = 0; i < sc.n; ++i) {
        ck_assert_int_eq(push(&eng, &sc.plots[i], &s, &d), RR_OK);
        ck_assert_int_eq(verdict(&eng), RR_TIME_IN_ORDER);
        if (sc.plots[i].radar == REG) {
            last_reg = i;
        } else {
            last_main = i;
        }
    }
    p = sc.plots[last_reg];
    p.track = 999; /* a new track, 1 us before the radar's newest plot */
    p.t -= 1;
    ck_assert_int_eq(push(&eng, &p, &s, &d), RR_E_TIME);
    ck_assert_int_eq(verdict(&eng), RR_TIME_BACKWARDS);
    p.t += 1; /* same time as the newest: a duplicate */
    ck_assert_int_eq(push(&eng, &p, &s, &d), RR_E_TIME);
    p = sc.plots[last_main];
    p.track = 998;
    ck_assert_int_eq(push(&eng, &p, &s, &d), RR_E_TIME);
    ck_assert_uint_eq(eng.stats.time_backwards[REG], 2);
    ck_assert_uint_eq(eng.stats.time_backwards[MAIN], 1);
    ck_assert_uint_eq(eng.stats.rejected[-RR_E_TIME], 3);
    p.t += 1;
    ck_assert_int_eq(push(&eng, &p, &s, &d), RR_OK);
    scene_free(&sc);
}
END_TEST

START_TEST(time_domain_edges)
{
    /* Times at the edges of int64 are refused as outside the domain, and
     * times at the domain's edges are handled without overflow (UBSan). */
    scene sc;
    rr_pairing_config cfg;
    unsigned s = 0, d = 0;
    rr_plot p;
    const rr_time_us bad[] = {INT64_MAX, INT64_MIN, RR_TIME_LIMIT_US + 1, -RR_TIME_LIMIT_US - 1};
    const rr_time_us good[] = {-RR_TIME_LIMIT_US, -RR_TIME_LIMIT_US + 1, 0, RR_TIME_LIMIT_US};
    unsigned i, r;
    two_radar_scene(&sc, 10, 2);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    p = sc.plots[0];
    for (i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        p.t = bad[i];
        ck_assert_int_eq(push(&eng, &p, &s, &d), RR_E_ARG);
        ck_assert_int_eq(verdict(&eng), RR_TIME_OUT_OF_DOMAIN);
    }
    for (r = 0; r < 2; ++r) {
        for (i = 0; i < sizeof good / sizeof good[0]; ++i) {
            p.radar = (uint8_t)r;
            p.t = good[i];
            (void)push(&eng, &p, &s, &d); /* any verdict; no overflow */
        }
    }
    ck_assert_int_eq(rr_pairing_shift_time(&eng, INT64_MIN), RR_OK);
    ck_assert_int_eq(rr_pairing_shift_time(&eng, INT64_MAX), RR_OK);
    ck_assert_int_eq(rr_pairing_flush(&eng, events, RR_PAIRING_MAX_EVENTS, NULL), RR_OK);
    scene_free(&sc);
}
END_TEST

/* Feed the scene, with `stuck` consecutive plots of radar `who` stamped
 * with a stuck bit after `at` of them. Returns the samples of REG; every
 * plot but the stuck ones must be taken. */
static unsigned run_stuck(const scene *sc, uint8_t who, unsigned stuck, uint32_t jump_plots,
                          unsigned *returns)
{
    rr_pairing_config cfg;
    unsigned samples = 0, decided = 0, k;
    size_t i, at = sc->n / 2;
    rr_time_us last_good = 0;
    scene_engine(sc, &eng, &cfg, RR_EST_IGMSR);
    cfg.jump_plots = jump_plots;
    ck_assert_int_eq(rr_pairing_init(&eng, &cfg), RR_OK);
    *returns = 0;
    for (i = 0; i < sc->n; ++i) {
        if (i == at) {
            for (k = 0; k < stuck; ++k) {
                rr_plot p = sc->plots[i];
                rr_status st;
                p.radar = who;
                p.track = (uint16_t)(500 + k);
                p.t = last_good + 1000 * (k + 1) + STUCK_BIT;
                st = push(&eng, &p, &samples, &decided);
                if (k + 1 < jump_plots) {
                    ck_assert_int_eq(st, RR_E_TIME);
                    ck_assert_int_eq(verdict(&eng), RR_TIME_AHEAD);
                } else {
                    ck_assert_int_eq(st, RR_OK); /* taken as a jump: wrongly, but consistent */
                    ck_assert_int_eq(verdict(&eng), RR_TIME_JUMP);
                }
            }
        }
        ck_assert_int_eq(push(&eng, &sc->plots[i], &samples, &decided), RR_OK);
        if (verdict(&eng) == RR_TIME_RETURN) {
            ++*returns;
        }
        if (sc->plots[i].radar == who) {
            last_good = sc->plots[i].t;
        }
    }
    return samples;
}

START_TEST(stuck_bit_does_not_lock_out)
{
    /* Issue 9: two consecutive plots of radar 1 with a stuck high bit used
     * to be taken as its clock, and every later plot refused. Now they are
     * held back (jump_plots = 8), and even an engine configured to take them
     * (jump_plots = 2) takes radar 1 back at its next good plot. The same
     * for the main radar. */
    scene sc;
    unsigned ref, got, returns;
    two_radar_scene(&sc, 600, 3);
    ref = run_reference(&sc);
    ck_assert_msg(ref > 300, "%u samples in the reference", ref);

    got = run_stuck(&sc, REG, 2, RR_PAIRING_JUMP_PLOTS, &returns);
    ck_assert_uint_eq(returns, 0);
    ck_assert_uint_eq(got, ref); /* as if they never came */
    ck_assert_uint_eq(eng.stats.time_ahead[REG], 2);

    got = run_stuck(&sc, REG, 2, 2, &returns);
    ck_assert_uint_eq(returns, 1);
    ck_assert_uint_eq(eng.stats.clock_jumps, 1);
    ck_assert_uint_eq(eng.stats.clock_returns, 1);
    ck_assert_msg(got + 2 >= ref, "%u samples against %u", got, ref);

    got = run_stuck(&sc, MAIN, 2, RR_PAIRING_JUMP_PLOTS, &returns);
    ck_assert_uint_eq(returns, 0);
    ck_assert_uint_eq(got, ref);

    got = run_stuck(&sc, MAIN, 2, 2, &returns);
    ck_assert_uint_eq(returns, 1);
    /* the main radar's jump made the pending plots decidable and its tracks
     * are rebuilt after the return: a few scans of samples are lost */
    ck_assert_msg(got + 20 >= ref, "%u samples against %u", got, ref);
    scene_free(&sc);
}
END_TEST

START_TEST(stuck_run_contradicted_by_other_radar)
{
    /* Plots ahead interleaved with the other radar's plots on the old
     * clock are never taken, however many. */
    scene sc;
    rr_pairing_config cfg;
    unsigned s = 0, d = 0, k;
    size_t i;
    two_radar_scene(&sc, 120, 4);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    for (i = 0; i < sc.n; ++i) {
        ck_assert_int_eq(push(&eng, &sc.plots[i], &s, &d), RR_OK);
        if (sc.plots[i].radar == MAIN && i > sc.n / 3) {
            rr_plot p = sc.plots[i];
            p.radar = REG;
            p.track = 600;
            p.t += STUCK_BIT;
            for (k = 0; k < 2; ++k) {
                p.t += 1;
                ck_assert_int_eq(push(&eng, &p, &s, &d), RR_E_TIME);
            }
        }
    }
    ck_assert_uint_eq(eng.stats.clock_jumps, 0);
    scene_free(&sc);
}
END_TEST

START_TEST(lagging_radar_does_not_hold_back_the_main_radar)
{
    /* Radar 1's clock runs one hour behind the main radar's. Both are taken
     * on their own clocks (nothing pairs: the times do not match); the main
     * radar is never held back as "ahead" of radar 1. */
    scene sc;
    rr_pairing_config cfg;
    unsigned s = 0, d = 0;
    size_t i;
    two_radar_scene(&sc, 120, 8);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    for (i = 0; i < sc.n; ++i) {
        rr_plot p = sc.plots[i];
        if (p.radar == REG) {
            p.t -= 3600000000LL;
        }
        ck_assert_int_eq(push(&eng, &p, &s, &d), RR_OK);
    }
    ck_assert_uint_eq(eng.stats.time_ahead[MAIN], 0); /* the main radar speaks first */
    ck_assert_uint_eq(s, 0);
    scene_free(&sc);
}
END_TEST

START_TEST(shared_clock_reset_followed)
{
    /* The mission clock goes back one hour for every radar at mid-scene.
     * The first clock_reset_plots - 1 main plots and the registered radar's
     * plots before the reset are refused; the next main plot shifts every
     * stored time, and registration goes on with the estimate kept. */
    scene sc;
    rr_pairing_config cfg;
    unsigned s = 0, d = 0, main_back = 0, resets = 0;
    size_t i, at;
    rr_estimate before, after;
    rr_pairing_time ti;
    const rr_time_us back = 3600000000LL;
    rr_time_us newest = 0, first_back = 0;
    two_radar_scene(&sc, 900, 5);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    at = sc.n / 2;
    for (i = 0; i < at; ++i) {
        ck_assert_int_eq(push(&eng, &sc.plots[i], &s, &d), RR_OK);
        newest = sc.plots[i].t; /* of any radar */
    }
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &before), RR_OK);
    for (i = at; i < sc.n; ++i) {
        rr_plot p = sc.plots[i];
        rr_status st;
        p.t -= back;
        st = push(&eng, &p, &s, &d);
        ck_assert_int_eq(rr_pairing_time_info(&eng, &ti), RR_OK);
        if (resets == 0) {
            if (p.radar == MAIN && ++main_back == 1) {
                first_back = p.t;
            }
            if (p.radar == MAIN && main_back == RR_PAIRING_CLOCK_RESET_PLOTS) {
                ck_assert_int_eq(st, RR_OK);
                ck_assert_int_eq(ti.verdict, RR_TIME_RESET);
                ck_assert_int_eq(ti.shift_us, first_back - newest - 1);
                ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &after), RR_OK);
                ck_assert_int_eq(after.t, before.t + ti.shift_us);
                ck_assert(after.value.r == before.value.r);
                resets = 1;
            } else {
                ck_assert_int_eq(st, RR_E_TIME);
                ck_assert_int_eq(ti.verdict, RR_TIME_BACKWARDS);
            }
        } else {
            ck_assert_int_eq(st, RR_OK);
            ck_assert_int_eq(ti.verdict, RR_TIME_IN_ORDER);
        }
    }
    ck_assert_uint_eq(eng.stats.clock_resets, 1);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &after), RR_OK);
    ck_assert_msg(after.count > before.count + 100, "%u samples, %u before the reset",
                  after.count, before.count);
    ck_close(after.value.r, sc.bias[REG].r, TOL(1.0, 5.0));
    scene_free(&sc);
}
END_TEST

START_TEST(reordered_main_plots_are_not_a_reset)
{
    /* Main-radar plots far behind but not consistent with one another (a
     * replayed old frame now and then) never reset the clock. */
    scene sc;
    rr_pairing_config cfg;
    unsigned s = 0, d = 0, n_old = 0;
    size_t i;
    two_radar_scene(&sc, 300, 6);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    for (i = 0; i < sc.n; ++i) {
        ck_assert_int_eq(push(&eng, &sc.plots[i], &s, &d), RR_OK);
        if (sc.plots[i].radar == MAIN && sc.plots[i].t > sc.cfg.t0 + 150000000) {
            rr_plot p = sc.plots[i];
            p.t -= (n_old % 2 == 0) ? 100000000 : 3000000000LL; /* 100 s, 3000 s back */
            ++n_old;
            ck_assert_int_eq(push(&eng, &p, &s, &d), RR_E_TIME);
        }
    }
    ck_assert_uint_gt(n_old, 20);
    ck_assert_uint_eq(eng.stats.clock_resets, 0);
    ck_assert_uint_eq(eng.stats.time_backwards[MAIN], n_old);
    scene_free(&sc);
}
END_TEST

START_TEST(restored_estimator_newer_than_data)
{
    /* regd's former check_future: an estimator restored from a run one day
     * later than the data would refuse every sample; it starts cold. */
    static rr_estimator saved;
    scene sc;
    rr_pairing_config cfg;
    unsigned s = 0, d = 0;
    size_t i;
    rr_estimate e;
    rr_pairing_time ti;
    int first = 1;
    two_radar_scene(&sc, 300, 7);
    (void)run_reference(&sc);
    memcpy(&saved, rr_pairing_estimator(&ref_eng, REG), sizeof saved);
    ck_assert_int_eq(rr_estimator_shift_time(&saved, 86400000000LL), RR_OK);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    ck_assert_int_eq(rr_pairing_restore_estimator(&eng, REG, &saved), RR_OK);
    for (i = 0; i < sc.n; ++i) {
        ck_assert_int_eq(push(&eng, &sc.plots[i], &s, &d), RR_OK);
        ck_assert_int_eq(rr_pairing_time_info(&eng, &ti), RR_OK);
        if (sc.plots[i].radar == REG) {
            ck_assert_uint_eq(ti.cold_started, first ? 1u : 0u);
            first = 0;
        } else {
            ck_assert_uint_eq(ti.cold_started, 0u);
        }
    }
    ck_assert_uint_eq(eng.stats.cold_starts, 1);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &e), RR_OK);
    ck_assert_uint_eq(e.count, s);
    ck_assert_uint_eq(eng.stats.estimator_rejects, 0);
    /* a restored state that is not newer is kept */
    memcpy(&saved, rr_pairing_estimator(&ref_eng, REG), sizeof saved);
    ck_assert_int_eq(rr_estimator_shift_time(&saved, -86400000000LL), RR_OK);
    scene_engine(&sc, &eng, &cfg, RR_EST_IGMSR);
    ck_assert_int_eq(rr_pairing_restore_estimator(&eng, REG, &saved), RR_OK);
    s = 0;
    for (i = 0; i < sc.n; ++i) {
        ck_assert_int_eq(push(&eng, &sc.plots[i], &s, &d), RR_OK);
    }
    ck_assert_uint_eq(eng.stats.cold_starts, 0);
    ck_assert_int_eq(rr_pairing_estimate(&eng, REG, &e), RR_OK);
    ck_assert_uint_gt(e.count, s);
    scene_free(&sc);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("time_order");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, per_radar_rule);
    tcase_add_test(tc, time_domain_edges);
    tcase_add_test(tc, stuck_bit_does_not_lock_out);
    tcase_add_test(tc, stuck_run_contradicted_by_other_radar);
    tcase_add_test(tc, lagging_radar_does_not_hold_back_the_main_radar);
    tcase_add_test(tc, shared_clock_reset_followed);
    tcase_add_test(tc, reordered_main_plots_are_not_a_reset);
    tcase_add_test(tc, restored_estimator_newer_than_data);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
