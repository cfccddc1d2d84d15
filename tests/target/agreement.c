/*
 * Host/target agreement: one deterministic workload, compiled for the host
 * (tests/target/agreement.cmake, the host's cc and glibc) and for the board
 * (newlib, under QEMU), printing one line per result:
 *   E <name> <hex bits>     must agree bit for bit: computed with + - * /
 *                           and sqrt only (IEEE-754 correctly rounded on both
 *                           sides, no contraction: -ffp-contract=off), which
 *                           is every estimator's update and the frame codec;
 *   T <name> <value> <tol>  may differ by libm (sin, cos, atan2 in the
 *                           geometry and bias samples, exp and log in
 *                           IGMSR-A's mode weights: newlib against glibc)
 *                           by at most tol (absolute: metres or radians; a
 *                           few ulps of the largest operand: 24 km and
 *                           2*pi).
 * The inputs are built from small integers and powers of two, exact in both
 * precisions, so both sides start from identical bits.
 */
#include <stdio.h>
#include <string.h>

#include "radreg/can_codec.h"
#include "radreg/radreg.h"

static rr_estimator est;

static void print_bits(const char *name, rr_real x)
{
#if RR_REAL_IS_FLOAT
    unsigned long u;
    float f = x;
    unsigned int w;
    memcpy(&w, &f, sizeof w);
    u = w;
    printf("E %s %08lx\n", name, u);
#else
    unsigned int w[2];
    double d = x;
    memcpy(w, &d, sizeof w);
    printf("E %s %08lx%08lx\n", name, (unsigned long)w[1], (unsigned long)w[0]);
#endif
}

static void print_tol(const char *name, rr_real x, double tol)
{
    printf("T %s %.17g %g\n", name, (double)x, tol);
}

/* splitmix-free integer noise: a 32-bit LCG, reduced to small integers */
static unsigned lcg(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 16;
}

static void estimators(void)
{
    int kind;
    for (kind = 0; kind < RR_EST_KIND_COUNT; ++kind) {
        rr_estimator_config cfg;
        rr_estimate e;
        unsigned seed = 12345u + (unsigned)kind, i;
        char name[64];
        if (rr_estimator_config_default(&cfg, (rr_estimator_kind)kind, NULL) != RR_OK ||
            rr_estimator_init(&est, &cfg) != RR_OK) {
            printf("X init %d failed\n", kind);
            continue;
        }
        for (i = 0; i < 400; ++i) {
            rr_sph s;
            /* bias 250 m, 0.015625 rad, -0.0078125 rad; noise in steps of
             * 1/8 m and 2^-12 rad; every 16th sample an outlier; a drift of
             * 1/64 m per sample after 200 */
            s.r = (rr_real)250 + (rr_real)((int)(lcg(&seed) % 161u) - 80) * (rr_real)0.125;
            s.az = (rr_real)0.015625 + (rr_real)((int)(lcg(&seed) % 33u) - 16) * (rr_real)0.000244140625;
            s.el = (rr_real)-0.0078125 + (rr_real)((int)(lcg(&seed) % 33u) - 16) * (rr_real)0.000244140625;
            if (i % 16u == 15u) {
                s.r += (rr_real)2048;
            }
            if (i >= 200u) {
                s.r += (rr_real)(i - 200u) * (rr_real)0.015625;
            }
            (void)rr_estimator_push(&est, &s, (rr_time_us)i * 250000);
            if (i % 50u == 49u && rr_estimator_get(&est, &e) == RR_OK) {
                /* IGMSR-A weighs its modes with exp and log (libm): a few
                 * ulps apart, within these absolute tolerances (metres,
                 * radians; about 50 float ulps of the values) */
                const int libm = kind == (int)RR_EST_IGMSRA;
                snprintf(name, sizeof name, "%s.%u.r", rr_estimator_name((rr_estimator_kind)kind), i);
                libm ? print_tol(name, e.value.r, 1e-3) : print_bits(name, e.value.r);
                snprintf(name, sizeof name, "%s.%u.az", rr_estimator_name((rr_estimator_kind)kind), i);
                libm ? print_tol(name, e.value.az, 1e-6) : print_bits(name, e.value.az);
                snprintf(name, sizeof name, "%s.%u.el", rr_estimator_name((rr_estimator_kind)kind), i);
                libm ? print_tol(name, e.value.el, 1e-6) : print_bits(name, e.value.el);
                snprintf(name, sizeof name, "%s.%u.std_r", rr_estimator_name((rr_estimator_kind)kind), i);
                libm ? print_tol(name, e.std_error.r, 1e-3) : print_bits(name, e.std_error.r);
                snprintf(name, sizeof name, "%s.%u.quality", rr_estimator_name((rr_estimator_kind)kind), i);
                libm ? print_tol(name, e.quality, 1e-4) : print_bits(name, e.quality);
                printf("E %s.%u.iterations %lu\n", rr_estimator_name((rr_estimator_kind)kind), i,
                       (unsigned long)e.iterations);
            }
        }
    }
}

static void geometry(void)
{
    rr_vec3 site = {(rr_real)10, (rr_real)-20, (rr_real)15};
    rr_vec3 ref = {(rr_real)0, (rr_real)0, (rr_real)20};
    rr_sample_config sc;
    unsigned i;
    rr_sample_config_default(&sc);
    for (i = 0; i < 24u; ++i) {
        rr_sph m, back, d;
        rr_vec3 p;
        char name[48];
        m.r = (rr_real)(5000 + 1000 * (int)i);
        m.az = (rr_real)i * (rr_real)0.25;
        m.el = (rr_real)((int)i - 12) * (rr_real)0.0078125;
        if (rr_sph_to_enu(&site, &m, &p) != RR_OK || rr_enu_to_sph(&site, &p, &back) != RR_OK) {
            printf("X geometry %u failed\n", i);
            continue;
        }
        snprintf(name, sizeof name, "enu.%u.x", i);
        print_tol(name, p.x, RR_REAL_IS_FLOAT ? 1e-2 : 1e-8);
        snprintf(name, sizeof name, "enu.%u.y", i);
        print_tol(name, p.y, RR_REAL_IS_FLOAT ? 1e-2 : 1e-8);
        snprintf(name, sizeof name, "back.%u.el", i);
        print_tol(name, back.el, RR_REAL_IS_FLOAT ? 2e-6 : 4e-15);
        if (rr_bias_sample(&sc, &site, &m, &ref, &m, &d) == RR_OK) {
            snprintf(name, sizeof name, "sample.%u.r", i);
            print_tol(name, d.r, RR_REAL_IS_FLOAT ? 1e-2 : 1e-8);
            snprintf(name, sizeof name, "sample.%u.az", i);
            print_tol(name, d.az, RR_REAL_IS_FLOAT ? 2e-6 : 4e-15);
        }
    }
}

static void codec(void)
{
    unsigned seed = 777u, i, k;
    for (i = 0; i < 64u; ++i) {
        rr_can_plot p;
        rr_can_bias b;
        rr_can_frame f;
        memset(&p, 0, sizeof p);
        p.radar = (uint8_t)(i % 8u);
        p.track = (uint16_t)(lcg(&seed) % 4096u);
        p.timestamp_us = (int64_t)lcg(&seed) * 1000;
        p.range_m = (rr_can_real)(lcg(&seed) % 100000u) * (rr_can_real)0.3;
        p.azimuth_rad = (rr_can_real)(lcg(&seed) % 6283u) * (rr_can_real)0.001;
        p.elevation_rad = (rr_can_real)((int)(lcg(&seed) % 3001u) - 1500) * (rr_can_real)0.001;
        p.quality = (uint8_t)(i * 3u);
        memset(&b, 0, sizeof b);
        b.radar = (uint8_t)(i % 8u);
        b.bias_range_m = (rr_can_real)((int)(lcg(&seed) % 20001u) - 10000) * (rr_can_real)0.037;
        b.bias_azimuth_rad = (rr_can_real)((int)(lcg(&seed) % 401u) - 200) * (rr_can_real)0.0001;
        b.bias_elevation_rad = (rr_can_real)((int)(lcg(&seed) % 401u) - 200) * (rr_can_real)0.0001;
        if (rr_can_plot_fd_pack(&p, &f) > 0) {
            printf("E plotfd.%u", i);
            for (k = 0; k < f.len; ++k) {
                printf(" %02x", f.data[k]);
            }
            printf("\n");
        }
        if (rr_can_bias_pack(&b, &f) > 0) {
            printf("E bias.%u", i);
            for (k = 0; k < f.len; ++k) {
                printf(" %02x", f.data[k]);
            }
            printf("\n");
        }
    }
}

int main(void)
{
    printf("# real %s, codec %s\n", RR_REAL_IS_FLOAT ? "float" : "double",
           RR_CAN_REAL_IS_FLOAT ? "float" : "double");
    estimators();
    geometry();
    codec();
    return 0;
}
