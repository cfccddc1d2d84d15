/*
 * bench_core: times one estimator update (push) and one pairing-engine plot,
 * and prints one JSON object per line:
 *
 *   {"bench":"igmsr_push","window":128,"iterations":10,"real":"double",
 *    "case":"worst","median_ns":...,"p90_ns":...,"runs":...,"isa":"..."}
 *
 * Cases: "worst" runs all K iterations (tolerance never met); "typical" is
 * the warm-started update of a steady stream with the default tolerance.
 * The samples of each (window, case) are written with --dump DIR, so the
 * NumPy reference (bench/bench_core.py) times identical work.
 *
 *   bench_core [--runs N] [--dump DIR]
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "radreg/radreg.h"

#define MAX_RUNS 20001

static rr_estimator est;
static rr_pairing eng;
static double timings[MAX_RUNS];

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double percentile(double *v, int n, double p)
{
    qsort(v, (size_t)n, sizeof v[0], cmp_double);
    return v[(int)(p * (n - 1))];
}

/* Deterministic stream: a slowly drifting bias with Gaussian noise. */
static unsigned long long rng_state = 88172645463325252ull;
static double uniform(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}
static double normal(void)
{
    double u = uniform();
    if (u < 1e-300) {
        u = 1e-300;
    }
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * uniform());
}

static const double noise_r = 141.42, noise_a = 0.0074;

static rr_sph stream_sample(long i)
{
    rr_sph s;
    s.r = (rr_real)(300.0 + 0.1 * (double)i * 0.5 + noise_r * normal());
    s.az = (rr_real)(0.017 + noise_a * normal());
    s.el = (rr_real)(-0.012 + noise_a * normal());
    return s;
}

static const char *isa(void)
{
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) {
        return "x86-64-v4 (AVX-512)";
    }
    if (__builtin_cpu_supports("avx2")) {
        return "x86-64-v3 (AVX2)";
    }
    return "x86-64 (SSE2)";
#else
    return "generic";
#endif
}

static void bench_estimator(rr_estimator_kind kind, const char *name, uint32_t window,
                            uint32_t k, int worst, int runs, const char *dump_dir)
{
    rr_estimator_config cfg;
    const rr_sph n = {(rr_real)noise_r, (rr_real)noise_a, (rr_real)noise_a};
    FILE *dump = NULL;
    long i;
    int r;
    rr_estimator_config_default(&cfg, kind, &n);
    if (kind == RR_EST_IGMSRA) {
        rr_estimator_config_set(&cfg, "memory", window); /* equivalent memory; cost is O(1) */
    } else if (kind != RR_EST_LS && kind != RR_EST_RLS && kind != RR_EST_KF &&
               kind != RR_EST_CVKF) {
        rr_estimator_config_set(&cfg, "window", window);
        rr_estimator_config_set(&cfg, "iterations", k);
        if (worst) {
            rr_estimator_config_set(&cfg, "tolerance", 1e-15);
        }
    } else if (kind == RR_EST_LS) {
        rr_estimator_config_set(&cfg, "window", window);
    }
    if (rr_estimator_init(&est, &cfg) != RR_OK) {
        fprintf(stderr, "bench_core: init %s W=%u K=%u failed\n", name, window, k);
        exit(1);
    }
    if (dump_dir != NULL) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s_w%u_k%u_%s.csv", dump_dir, name, window, k,
                 worst ? "worst" : "typical");
        dump = fopen(path, "w");
        if (dump == NULL) {
            perror(path);
            exit(1);
        }
        fprintf(dump, "t_us,r,az,el,x_r,x_az,x_el,iterations,timed\n");
    }
    /* Fill the window first, then time `runs` pushes (each a full update). */
    for (i = 0; i < (long)window + 50; ++i) {
        const rr_sph s = stream_sample(i);
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
        if (dump != NULL) {
            fprintf(dump, "%ld,%.17g,%.17g,%.17g,0,0,0,0,0\n", i * 500000L, (double)s.r,
                    (double)s.az, (double)s.el);
        }
    }
    for (r = 0; r < runs; ++r, ++i) {
        const rr_sph s = stream_sample(i);
        rr_estimate before, after;
        double t0, t1;
        if (dump != NULL) {
            rr_estimator_get(&est, &before);
        }
        t0 = now_ns();
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
        t1 = now_ns();
        timings[r] = t1 - t0;
        if (dump != NULL && r < 200) {
            rr_estimator_get(&est, &after);
            /* the sample and the estimate before it: the reference starts there */
            fprintf(dump, "%ld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%u,1\n", i * 500000L,
                    (double)s.r, (double)s.az, (double)s.el, (double)before.value.r,
                    (double)before.value.az, (double)before.value.el, after.iterations);
        }
    }
    if (dump != NULL) {
        fclose(dump);
    }
    {
        const double med = percentile(timings, runs, 0.5);
        const double p90 = percentile(timings, runs, 0.9);
        printf("{\"bench\":\"%s_push\",\"window\":%u,\"iterations\":%u,\"real\":\"%s\","
               "\"case\":\"%s\",\"median_ns\":%.1f,\"p90_ns\":%.1f,\"runs\":%d,\"isa\":\"%s\"}\n",
               name, window, k, RR_REAL_IS_FLOAT ? "float" : "double", worst ? "worst" : "typical",
               med, p90, runs, isa());
    }
}

/* IGMSR-A's restart push (the last of
 * `reacquire` samples in a row outside the gate: every filter predicted and
 * tested, then the restart). Each timed push starts from the same saved
 * state (copied back untimed). */
static void bench_igmsra_worst(uint32_t memory, int runs)
{
    static rr_estimator saved;
    rr_estimator_config cfg;
    const rr_sph n = {(rr_real)noise_r, (rr_real)noise_a, (rr_real)noise_a};
    long i;
    int r;
    rr_estimator_config_default(&cfg, RR_EST_IGMSRA, &n);
    rr_estimator_config_set(&cfg, "memory", memory);
    if (rr_estimator_init(&est, &cfg) != RR_OK) {
        fprintf(stderr, "bench_core: init igmsr-a failed\n");
        exit(1);
    }
    for (i = 0; i < 600; ++i) {
        const rr_sph s = stream_sample(i);
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
    }
    for (; i < 600 + (long)cfg.u.igmsra.reacquire - 1; ++i) {
        rr_sph s = stream_sample(i);
        s.r += (rr_real)(50.0 * noise_r);
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
    }
    saved = est;
    for (r = 0; r < runs; ++r) {
        rr_sph s = stream_sample(i);
        double t0, t1;
        s.r += (rr_real)(50.0 * noise_r);
        est = saved;
        t0 = now_ns();
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
        t1 = now_ns();
        timings[r] = t1 - t0;
    }
    if (rr_igmsra_restarts(&est.u.igmsra) != 1u) {
        fprintf(stderr, "bench_core: the igmsr-a restart case did not restart\n");
        exit(1);
    }
    printf("{\"bench\":\"igmsra_push\",\"window\":%u,\"iterations\":1,\"real\":\"%s\","
           "\"case\":\"restart\",\"median_ns\":%.1f,\"p90_ns\":%.1f,\"runs\":%d,\"isa\":\"%s\"}\n",
           memory, RR_REAL_IS_FLOAT ? "float" : "double", percentile(timings, runs, 0.5),
           percentile(timings, runs, 0.9), runs, isa());
}

#if RR_IGMSRA_ENSEMBLE
/* IGMSR-A's worst-case update: its IGMSR member forced to all K = 10
 * iterations (tolerance 1e-15, as IGMSR's own worst case here), its IGMSR-T
 * member's single iteration over its default window, the bank and the
 * other members (the long-window member on the push that wraps its ring,
 * set up untimed before each timed push), the ensemble's weights. */
static void bench_igmsra_members_worst(int runs)
{
    rr_estimator_config cfg;
    const rr_sph n = {(rr_real)noise_r, (rr_real)noise_a, (rr_real)noise_a};
    long i;
    int r;
    rr_estimator_config_default(&cfg, RR_EST_IGMSRA, &n);
    if (rr_estimator_init(&est, &cfg) != RR_OK) {
        fprintf(stderr, "bench_core: init igmsr-a failed\n");
        exit(1);
    }
    est.u.igmsra.m_igmsr.cfg.tolerance = (rr_real)1e-15;
    est.u.igmsra.m_igmsrt.base.cfg.tolerance = (rr_real)1e-15;
    for (i = 0; i < 1200; ++i) {
        const rr_sph s = stream_sample(i);
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
    }
    for (r = 0; r < runs; ++r, ++i) {
        const rr_sph s = stream_sample(i);
        double t0, t1;
        rr_estimate e;
        /* the next push fills the last slot of the long window's ring: it wraps */
        est.u.igmsra.lhead = est.u.igmsra.cfg.long_window - 1u;
        t0 = now_ns();
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
        t1 = now_ns();
        timings[r] = t1 - t0;
        if (rr_igmsr_get(&est.u.igmsra.m_igmsr, &e) != RR_OK || e.iterations != 10u ||
            est.u.igmsra.lhead != 0u) {
            fprintf(stderr, "bench_core: igmsr-a's worst case is not (10 iterations, wrap)\n");
            exit(1);
        }
    }
    printf("{\"bench\":\"igmsra_push\",\"window\":128,\"iterations\":10,\"real\":\"%s\","
           "\"case\":\"worst\",\"median_ns\":%.1f,\"p90_ns\":%.1f,\"runs\":%d,\"isa\":\"%s\"}\n",
           RR_REAL_IS_FLOAT ? "float" : "double", percentile(timings, runs, 0.5),
           percentile(timings, runs, 0.9), runs, isa());
}
#endif

/* For scale: the same worst-case update (weights, then K mean-shift steps
 * over W samples) written as a plain loop with libm's exp(), as one would
 * write it first. Not part of the library. */
static rr_real plain_r[1024], plain_az[1024], plain_el[1024];
static rr_time_us plain_t[1024];

static void plain_update(uint32_t n, rr_time_us now, uint32_t k, double x[3])
{
    const double decay = 0.1 * log(0.9);
    const double h[3] = {2 * noise_r, 2 * noise_a, 2 * noise_a};
    double w[1024];
    uint32_t i, it;
    for (i = 0; i < n; ++i) {
        w[i] = exp(decay * (double)(now - plain_t[i]) * 1e-6);
    }
    for (it = 0; it < k; ++it) {
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
        for (i = 0; i < n; ++i) {
            const double d0 = ((double)plain_r[i] - x[0]) / h[0];
            const double d1 = ((double)plain_az[i] - x[1]) / h[1];
            const double d2 = ((double)plain_el[i] - x[2]) / h[2];
            const double e = w[i] * exp(-0.5 * (d0 * d0 + d1 * d1 + d2 * d2));
            s0 += e;
            s1 += e * (double)plain_r[i];
            s2 += e * (double)plain_az[i];
            s3 += e * (double)plain_el[i];
        }
        x[0] = s1 / s0;
        x[1] = s2 / s0;
        x[2] = s3 / s0;
    }
}

static void bench_plain(uint32_t window, uint32_t k, int runs)
{
    double x[3] = {300.0, 0.017, -0.012};
    long i;
    int r;
    for (i = 0; i < (long)window; ++i) {
        const rr_sph s = stream_sample(i);
        plain_r[i] = s.r;
        plain_az[i] = s.az;
        plain_el[i] = s.el;
        plain_t[i] = (rr_time_us)i * 500000;
    }
    for (r = 0; r < runs; ++r) {
        const double t0 = now_ns();
        plain_update(window, (rr_time_us)window * 500000, k, x);
        timings[r] = now_ns() - t0;
    }
    printf("{\"bench\":\"plain_libm_update\",\"window\":%u,\"iterations\":%u,\"real\":\"%s\","
           "\"case\":\"worst\",\"median_ns\":%.1f,\"p90_ns\":%.1f,\"runs\":%d,\"isa\":\"%s\","
           "\"check\":%.3f}\n",
           window, k, RR_REAL_IS_FLOAT ? "float" : "double", percentile(timings, runs, 0.5),
           percentile(timings, runs, 0.9), runs, isa(), x[0]);
}

/* Pairing engine: two radars at the paper's sites, 8 targets, asynchronous
 * scans; the time of one rr_pairing_push, over main and registered plots. */
static void bench_pairing(int runs, int platform)
{
    rr_pairing_config cfg;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    static rr_pair_event events[RR_PAIRING_MAX_EVENTS];
    int i, r = 0;
    size_t n;
    memset(sites, 0, sizeof sites);
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        noises[i].r = (rr_real)100;
        noises[i].az = noises[i].el = (rr_real)0.0052;
    }
    sites[1].x = sites[1].y = (rr_real)10;
    sites[2].x = sites[2].y = (rr_real)45;
    rr_pairing_config_default(&cfg, 0x6u, 2u, sites, noises, RR_EST_IGMSR);
    if (platform) {
        cfg.platform[1].groups = RR_PLATFORM_ALL;
    }
    if (rr_pairing_init(&eng, &cfg) != RR_OK) {
        fprintf(stderr, "bench_core: pairing init failed\n");
        exit(1);
    }
    for (i = 0; r < runs; ++i) {
        /* radar 2 (main) every 3 s, radar 1 every 2 s; targets spread in azimuth */
        const int radar = (i % 5 < 2) ? 2 : 1;
        const int target = i % 8;
        const double t = (double)i * 0.25;
        const double az = 0.785 * target + 0.0005 * t;
        rr_plot p;
        double t0, t1;
        p.t = (rr_time_us)(t * 1e6);
        p.m.r = (rr_real)(15000 + 2000 * target + (radar == 1 ? 300 : 0) + noise_r * 0.7 * normal());
        p.m.az = (rr_real)(az + (radar == 1 ? 0.017 : 0.0) + 0.005 * normal());
        p.m.el = (rr_real)(0.05 + 0.005 * normal());
        p.track = (uint16_t)(radar * 100 + target);
        p.radar = (uint8_t)radar;
        p.quality = 0;
        t0 = now_ns();
        rr_pairing_push(&eng, &p, events, RR_PAIRING_MAX_EVENTS, &n);
        t1 = now_ns();
        if (i > 2000) {
            timings[r++] = t1 - t0;
        }
    }
    printf("{\"bench\":\"%s\",\"window\":128,\"iterations\":10,\"real\":\"%s\","
           "\"case\":\"typical\",\"median_ns\":%.1f,\"p90_ns\":%.1f,\"runs\":%d,\"isa\":\"%s\","
           "\"samples\":%u}\n",
           platform ? "pairing_push_platform" : "pairing_push",
           RR_REAL_IS_FLOAT ? "float" : "double", percentile(timings, runs, 0.5),
           percentile(timings, runs, 0.9), runs, isa(), eng.stats.samples[1]);
}

/* One rr_platform_update with every extension on (site offset, tilt, clock:
 * the 9-state filter, both gates, the guard), or one
 * rr_platform_correct_sample, on a stream of targets all round the radar
 * moving at 200 m/s, timed after a warm-up of 2000 samples. */
static void bench_platform(int runs, int update)
{
    static rr_platform pl;
    rr_platform_config cfg;
    rr_estimate primary;
    uint32_t accepted = 0u;
    int i, r = 0;
    rr_platform_config_default(&cfg, NULL);
    cfg.groups = RR_PLATFORM_ALL;
    if (rr_platform_init(&pl, &cfg) != RR_OK) {
        fprintf(stderr, "bench_core: platform init failed\n");
        exit(1);
    }
    memset(&primary, 0, sizeof primary);
    primary.value.r = (rr_real)300;
    primary.value.az = primary.value.el = (rr_real)0.017;
    primary.count = 100u;
    for (i = 0; r < runs; ++i) {
        const double az = 0.785 * (i % 8) + 0.0005 * i, rg = 15000 + 2000 * (i % 8);
        rr_platform_geom g;
        rr_sph d;
        double t0, t1;
        rr_status st = RR_OK;
        g.site.x = g.site.y = (rr_real)10;
        g.site.z = (rr_real)4;
        g.ref.x = (rr_real)(rg * sin(az));
        g.ref.y = (rr_real)(rg * cos(az));
        g.ref.z = (rr_real)1000;
        g.vel.x = (rr_real)(200 * cos(az));
        g.vel.y = (rr_real)(-200 * sin(az));
        g.vel.z = (rr_real)0;
        g.clock_sens_var = (rr_real)0.02; /* a noisy velocity: the clock downdate runs */
        g.m.r = (rr_real)(rg + 300 + noise_r * normal());
        g.m.az = (rr_real)(az + 0.017 + noise_a * normal());
        g.m.el = (rr_real)(atan2(1000.0, rg) + 0.017 + noise_a * normal());
        t0 = now_ns();
        if (update) {
            st = rr_platform_update(&pl, &g, (rr_time_us)i * 500000, &primary, 1);
        } else {
            st = rr_platform_correct_sample(&pl, &g, &d);
        }
        t1 = now_ns();
        if (!update) {
            /* the filter must move for the correction to be a real one */
            (void)rr_platform_update(&pl, &g, (rr_time_us)i * 500000, &primary, 1);
        }
        accepted += (st == RR_OK) ? 1u : 0u;
        if (i >= 2000) {
            timings[r++] = t1 - t0;
        }
    }
    printf("{\"bench\":\"%s\",\"real\":\"%s\",\"case\":\"all extensions\","
           "\"median_ns\":%.1f,\"p90_ns\":%.1f,\"runs\":%d,\"isa\":\"%s\",\"ok\":%u}\n",
           update ? "platform_update" : "platform_correct_sample",
           RR_REAL_IS_FLOAT ? "float" : "double", percentile(timings, runs, 0.5),
           percentile(timings, runs, 0.9), runs, isa(), accepted);
}

int main(int argc, char **argv)
{
    static const uint32_t windows[] = {32, 64, 128, 256};
    static const uint32_t iters[] = {5, 10, 20};
    const char *dump = NULL;
    int runs = 2001, a;
    size_t w, k;
    for (a = 1; a < argc; ++a) {
        if (strcmp(argv[a], "--runs") == 0 && a + 1 < argc) {
            runs = atoi(argv[++a]);
        } else if (strcmp(argv[a], "--dump") == 0 && a + 1 < argc) {
            dump = argv[++a];
        } else {
            fprintf(stderr,
                    "usage: bench_core [--runs N] [--dump DIR]\n"
                    "  times estimator updates and pairing pushes; JSON lines on stdout\n");
            return 2;
        }
    }
    if (runs < 11 || runs > MAX_RUNS) {
        fprintf(stderr, "bench_core: --runs must be in 11..%d\n", MAX_RUNS);
        return 2;
    }
    for (w = 0; w < sizeof windows / sizeof windows[0]; ++w) {
        if (windows[w] > RR_IGMSR_MAX_WINDOW) {
            continue;
        }
        for (k = 0; k < sizeof iters / sizeof iters[0]; ++k) {
            bench_estimator(RR_EST_IGMSR, "igmsr", windows[w], iters[k], 1, runs, dump);
            bench_estimator(RR_EST_IGMSR, "igmsr", windows[w], iters[k], 0, runs, dump);
        }
        bench_estimator(RR_EST_IGMSRT, "igmsrt", windows[w], 10, 1, runs, NULL);
    }
    bench_plain(128, 10, runs);
    bench_estimator(RR_EST_MSR, "msr", RR_MSR_MAX_WINDOW, 10, 1, runs, NULL);
    bench_estimator(RR_EST_LS, "ls", 128, 1, 0, runs, NULL);
    bench_estimator(RR_EST_KF, "kf", 1, 1, 0, runs, NULL);
    bench_estimator(RR_EST_CVKF, "cvkf", 1, 1, 0, runs, NULL);
    bench_estimator(RR_EST_IGMSRA, "igmsra", 128, 1, 0, runs, NULL);
    bench_igmsra_worst(128, runs);
#if RR_IGMSRA_ENSEMBLE
    bench_igmsra_members_worst(runs);
#endif
    bench_pairing(runs, 0);
    bench_pairing(runs, 1);
    bench_platform(runs, 1);
    bench_platform(runs, 0);
    printf("{\"bench\":\"sizeof\",\"real\":\"%s\",\"rr_igmsr\":%zu,\"rr_estimator\":%zu,"
           "\"rr_pairing\":%zu,\"igmsr_max_window\":%d}\n",
           RR_REAL_IS_FLOAT ? "float" : "double", sizeof(rr_igmsr), sizeof(rr_estimator),
           sizeof(rr_pairing), RR_IGMSR_MAX_WINDOW);
    return 0;
}
