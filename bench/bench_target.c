/*
 * bench_target: bench_core's work on a Cortex-M board under QEMU, counted in
 * instructions instead of nanoseconds. Run with instruction counting
 * (cmake/qemu-mps2 --icount: qemu -icount shift=0, one instruction per
 * virtual nanosecond); the SysTick timer, clocked by the CPU clock, is read
 * before and after each measured call, and a calibration loop of known
 * length gives the instructions per SysTick tick (40 at the MPS2's 25 MHz).
 * Prints bench_core's JSON lines with "target" and "instructions" (median)
 * and "p90_instructions" in place of "median_ns" / "p90_ns":
 *
 *   {"bench":"igmsr_push","window":128,"iterations":10,"real":"float",
 *    "case":"worst","instructions":...,"p90_instructions":...,"runs":...,
 *    "target":"cortex-m4f"}
 *
 * Instructions are a floor for cycles: a real core adds wait states, FPU
 * and load latencies, and divide / square-root cycles.
 *   ctest --preset m4f -L bench -V      (and m7)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/can_codec.h"
#include "radreg/radreg.h"

#if defined(__ARM_FP) && (__ARM_FP & 8)
#define TARGET_NAME "cortex-m7"
#else
#define TARGET_NAME "cortex-m4f"
#endif

#define RUNS 201
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

static rr_estimator est;
static rr_pairing eng;
static rr_can_asm as;
static uint32_t counts[RUNS];
static double insn_per_tick;
static uint32_t overhead_ticks;

static void timer_start(void)
{
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0u;
    SYST_CSR = 5u; /* enable, processor clock, no interrupt */
}

static inline uint32_t ticks(void)
{
    return SYST_CVR;
}

static inline uint32_t elapsed(uint32_t t0, uint32_t t1)
{
    return (t0 - t1) & 0x00FFFFFFu; /* a down-counter */
}

/* exactly 2 * n instructions */
static void spin(uint32_t n)
{
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

static int cmp_u32(const void *a, const void *b)
{
    const uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

static uint32_t pct(uint32_t *v, int n, double p)
{
    qsort(v, (size_t)n, sizeof v[0], cmp_u32);
    return v[(int)(p * (n - 1))];
}

static unsigned long to_insn(uint32_t t)
{
    const uint32_t net = t > overhead_ticks ? t - overhead_ticks : 0u;
    return (unsigned long)((double)net * insn_per_tick + 0.5);
}

static void calibrate(void)
{
    const uint32_t n = 500000u;
    uint32_t t0, t1, t2, i;
    for (i = 0; i < 31u; ++i) {
        t0 = ticks();
        t1 = ticks();
        counts[i] = elapsed(t0, t1);
    }
    overhead_ticks = pct(counts, 31, 0.5);
    t0 = ticks();
    spin(n);
    t1 = ticks();
    t2 = elapsed(t0, t1);
    insn_per_tick = 2.0 * (double)n / (double)(t2 > overhead_ticks ? t2 - overhead_ticks : 1u);
    printf("{\"bench\":\"calibration\",\"target\":\"%s\",\"instructions_per_tick\":%.3f}\n",
           TARGET_NAME, insn_per_tick);
}

static void report(const char *bench, unsigned window, unsigned k, const char *kase, int runs,
                   double divide)
{
    const unsigned long med = to_insn(pct(counts, runs, 0.5));
    const unsigned long p90 = to_insn(pct(counts, runs, 0.9));
    printf("{\"bench\":\"%s\",\"window\":%u,\"iterations\":%u,\"real\":\"%s\",\"case\":\"%s\","
           "\"instructions\":%lu,\"p90_instructions\":%lu,\"runs\":%d,\"target\":\"%s\"}\n",
           bench, window, k, RR_REAL_IS_FLOAT ? "float" : "double", kase,
           (unsigned long)((double)med / divide + 0.5), (unsigned long)((double)p90 / divide + 0.5),
           runs, TARGET_NAME);
}

/* bench_core's deterministic stream (xorshift, Box-Muller) */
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

static void bench_estimator(rr_estimator_kind kind, const char *name, uint32_t window, uint32_t k,
                            int worst)
{
    rr_estimator_config cfg;
    const rr_sph n = {(rr_real)noise_r, (rr_real)noise_a, (rr_real)noise_a};
    long i;
    int r;
    char bench[32];
    rr_estimator_config_default(&cfg, kind, &n);
    if (kind != RR_EST_LS && kind != RR_EST_RLS && kind != RR_EST_KF) {
        rr_estimator_config_set(&cfg, "window", window);
        rr_estimator_config_set(&cfg, "iterations", k);
        if (worst) {
            rr_estimator_config_set(&cfg, "tolerance", 1e-15);
        }
    } else if (kind == RR_EST_LS) {
        rr_estimator_config_set(&cfg, "window", window);
    }
    if (rr_estimator_init(&est, &cfg) != RR_OK) {
        printf("bench_target: init %s W=%u K=%u failed\n", name, (unsigned)window, (unsigned)k);
        exit(1);
    }
    for (i = 0; i < (long)window + 50; ++i) {
        const rr_sph s = stream_sample(i);
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
    }
    for (r = 0; r < RUNS; ++r, ++i) {
        const rr_sph s = stream_sample(i);
        uint32_t t0, t1;
        t0 = ticks();
        rr_estimator_push(&est, &s, (rr_time_us)i * 500000);
        t1 = ticks();
        counts[r] = elapsed(t0, t1);
    }
    snprintf(bench, sizeof bench, "%s_push", name);
    report(bench, (unsigned)window, (unsigned)k, worst ? "worst" : "typical", RUNS, 1.0);
}

static void bench_pairing(void)
{
    static rr_pairing_config cfg;
    static rr_pair_event events[RR_PAIRING_MAX_EVENTS];
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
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
    if (rr_pairing_init(&eng, &cfg) != RR_OK) {
        printf("bench_target: pairing init failed\n");
        exit(1);
    }
    for (i = 0; r < RUNS; ++i) {
        const int radar = (i % 5 < 2) ? 2 : 1;
        const int target = i % 8;
        const double t = (double)i * 0.25;
        const double az = 0.785 * target + 0.0005 * t;
        rr_plot p;
        uint32_t t0, t1;
        p.t = (rr_time_us)(t * 1e6);
        p.m.r = (rr_real)(15000 + 2000 * target + (radar == 1 ? 300 : 0) + noise_r * 0.7 * normal());
        p.m.az = (rr_real)(az + (radar == 1 ? 0.017 : 0.0) + 0.005 * normal());
        p.m.el = (rr_real)(0.05 + 0.005 * normal());
        p.track = (uint16_t)(radar * 100 + target);
        p.radar = (uint8_t)radar;
        p.quality = 0;
        t0 = ticks();
        rr_pairing_push(&eng, &p, events, RR_PAIRING_MAX_EVENTS, &n);
        t1 = ticks();
        if (i > 1000) {
            counts[r++] = elapsed(t0, t1);
        }
    }
    report("pairing_push", 128, 10, "typical", RUNS, 1.0);
}

/* One frame through the plot assembler (rr_can_asm_push): PlotA / PlotB
 * pairs of 8 radars, interleaved; per frame, averaged over a batch. */
static void bench_assembler(void)
{
    enum { BATCH = 64 };
    static rr_can_frame frames[BATCH];
    rr_can_plot plot;
    int r, i;
    for (i = 0; i < BATCH / 2; ++i) {
        rr_can_plot p;
        memset(&p, 0, sizeof p);
        p.radar = (uint8_t)(i % 8);
        p.track = (uint16_t)i;
        p.counter = (uint8_t)((i / 8) & 15);
        p.timestamp_us = 1000000 + i * 1000;
        p.range_m = (rr_can_real)(10000 + 37 * i);
        p.azimuth_rad = (rr_can_real)(0.1 * i);
        p.elevation_rad = (rr_can_real)0.02;
        if (rr_can_plot_pack_parts(&p, RR_CAN_STREAM_PLOT, &frames[2 * i], &frames[2 * i + 1]) <= 0) {
            printf("bench_target: pack failed\n");
            exit(1);
        }
    }
    rr_can_asm_init(&as, 50000);
    for (r = 0; r < RUNS; ++r) {
        uint32_t t0, t1;
        t0 = ticks();
        for (i = 0; i < BATCH; ++i) {
            (void)rr_can_asm_push(&as, &frames[i], 1000000 + r * 100000 + i, &plot, NULL);
        }
        t1 = ticks();
        counts[r] = elapsed(t0, t1);
    }
    report("asm_frame", 0, 0, "typical", RUNS, (double)BATCH);
}

int main(void)
{
    timer_start();
    calibrate();
    bench_estimator(RR_EST_IGMSR, "igmsr", 128, 10, 1);
    bench_estimator(RR_EST_IGMSR, "igmsr", 128, 10, 0);
    bench_estimator(RR_EST_IGMSR, "igmsr", 64, 10, 1);
    bench_estimator(RR_EST_IGMSRT, "igmsrt", 128, 10, 1);
    bench_estimator(RR_EST_MSR, "msr", RR_MSR_MAX_WINDOW, 10, 1);
    bench_estimator(RR_EST_LS, "ls", 128, 1, 0);
    bench_estimator(RR_EST_KF, "kf", 1, 1, 0);
    bench_pairing();
    bench_assembler();
    printf("{\"bench\":\"sizeof\",\"real\":\"%s\",\"target\":\"%s\",\"rr_igmsr\":%lu,"
           "\"rr_estimator\":%lu,\"rr_pairing\":%lu,\"rr_can_asm\":%lu,\"igmsr_max_window\":%d}\n",
           RR_REAL_IS_FLOAT ? "float" : "double", TARGET_NAME, (unsigned long)sizeof(rr_igmsr),
           (unsigned long)sizeof(rr_estimator), (unsigned long)sizeof(rr_pairing),
           (unsigned long)sizeof(rr_can_asm), RR_IGMSR_MAX_WINDOW);
    return 0;
}
