/* Shared helpers for the core's Check tests: a deterministic RNG (so every
 * run sees the same noise) and precision-dependent tolerances. */
#ifndef RADREG_TESTUTIL_H
#define RADREG_TESTUTIL_H

#include <check.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "radreg/types.h"

#define DEG (3.14159265358979323846 / 180.0)
/* Tolerance: the first value in double builds, the second in float builds. */
#define TOL(d, f) (RR_REAL_IS_FLOAT ? (f) : (d))

typedef struct test_rng {
    uint64_t s;
} test_rng;

static inline uint64_t rng_next(test_rng *g)
{
    /* splitmix64: small, good enough for test noise */
    uint64_t z = (g->s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static inline double rng_uniform(test_rng *g)
{
    return (double)(rng_next(g) >> 11) * (1.0 / 9007199254740992.0);
}

static inline double rng_normal(test_rng *g)
{
    double u1 = rng_uniform(g), u2 = rng_uniform(g);
    if (u1 < 1e-300) {
        u1 = 1e-300;
    }
    return sqrt(-2.0 * log(u1)) * cos(2.0 * 3.14159265358979323846 * u2);
}

static inline rr_sph sph(double r, double az, double el)
{
    rr_sph s;
    s.r = (rr_real)r;
    s.az = (rr_real)az;
    s.el = (rr_real)el;
    return s;
}

static inline rr_vec3 vec3(double x, double y, double z)
{
    rr_vec3 v;
    v.x = (rr_real)x;
    v.y = (rr_real)y;
    v.z = (rr_real)z;
    return v;
}

#define ck_close(a, b, tol)                                                           \
    ck_assert_msg(fabs((double)(a) - (double)(b)) <= (tol), "%s = %.12g, %s = %.12g, " \
                  "|diff| %.3g > %.3g", #a, (double)(a), #b, (double)(b),              \
                  fabs((double)(a) - (double)(b)), (double)(tol))

/* Run a suite: exit status 0 when every test passed. */
static inline int run_suite(Suite *s)
{
    SRunner *sr = srunner_create(s);
    int failed;
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? 0 : 1;
}

#endif
