/* Internal: precision-generic maths for libradreg (not installed).
 * Every literal goes through RR_C so that a float build does no double
 * arithmetic by accident (-Wdouble-promotion is on in float builds). */
#ifndef RADREG_RR_MATH_H
#define RADREG_RR_MATH_H

#include <math.h>

#include "radreg/estimate.h"
#include "radreg/types.h"

#define RR_C(x) ((rr_real)(x))

#if RR_REAL_IS_FLOAT
#define RR_SIN sinf
#define RR_COS cosf
#define RR_ATAN2 atan2f
#define RR_SQRT sqrtf
#define RR_EXP expf
#define RR_LOG logf
#define RR_ERFC erfcf
#define RR_FABS fabsf
#define RR_FLOOR floorf
#define RR_POW powf
#define RR_REAL_MAX 3.402823466e+38F
#define RR_REAL_EPS 1.1920929e-7F
#else
#define RR_SIN sin
#define RR_COS cos
#define RR_ATAN2 atan2
#define RR_SQRT sqrt
#define RR_EXP exp
#define RR_LOG log
#define RR_ERFC erfc
#define RR_FABS fabs
#define RR_FLOOR floor
#define RR_POW pow
#define RR_REAL_MAX 1.7976931348623157e+308
#define RR_REAL_EPS 2.220446049250313e-16
#endif

#define RR_PI RR_C(3.14159265358979323846)
#define RR_TWO_PI RR_C(6.28318530717958647692)
#define RR_HALF_PI RR_C(1.57079632679489661923)

/* isfinite is a C99 type-generic macro: no promotion. */
#define RR_FINITE(x) (isfinite(x))

static inline int rr_sph_finite(const rr_sph *s)
{
    return RR_FINITE(s->r) && RR_FINITE(s->az) && RR_FINITE(s->el);
}

static inline int rr_vec3_finite(const rr_vec3 *v)
{
    return RR_FINITE(v->x) && RR_FINITE(v->y) && RR_FINITE(v->z);
}

/* Every component finite and > 0 (a noise, a bandwidth). */
static inline int rr_sph_positive(const rr_sph *v)
{
    return rr_sph_finite(v) && v->r > RR_C(0) && v->az > RR_C(0) && v->el > RR_C(0);
}

/* The sample noise the estimators default to when given none: two radars of
 * 100 m and 0.3 degree, sqrt(2) times each (141 m, 0.42 degree). */
static inline rr_sph rr_default_sample_noise(void)
{
    rr_sph n;
    n.r = RR_C(141.4213562373095);
    n.az = RR_C(0.4242640687119285) * RR_PI / RR_C(180.0);
    n.el = n.az;
    return n;
}

/* Seconds from a microsecond difference. Converts straight to rr_real so a
 * float build does no double arithmetic (relative rounding 6e-8 in float). */
static inline rr_real rr_us_to_s(rr_time_us dt)
{
    return (rr_real)dt * RR_C(1e-6);
}

/* b - a for a <= b as an unsigned count of microseconds: well defined over
 * the whole int64 range (two's complement wrap-around of unsigned maths). */
static inline uint64_t rr_time_span(rr_time_us a, rr_time_us b)
{
    return (uint64_t)b - (uint64_t)a;
}

/* x + d, saturated to [-RR_TIME_LIMIT_US, RR_TIME_LIMIT_US] (for shifts of
 * stored times after a clock jump): never overflows. */
static inline rr_time_us rr_time_shift(rr_time_us x, rr_time_us d)
{
    const rr_time_us lim = RR_TIME_LIMIT_US;
    x = (x > lim) ? lim : (x < -lim) ? -lim : x;
    d = (d > 2 * lim) ? 2 * lim : (d < -2 * lim) ? -2 * lim : d;
    x += d; /* |x + d| <= 3e18 < INT64_MAX */
    return (x > lim) ? lim : (x < -lim) ? -lim : x;
}

/* t in the core's time domain. */
static inline int rr_time_ok(rr_time_us t)
{
    return t >= -RR_TIME_LIMIT_US && t <= RR_TIME_LIMIT_US;
}

/* Every reported number of an estimate is finite. */
static inline int rr_estimate_finite(const rr_estimate *e)
{
    return rr_sph_finite(&e->value) && rr_sph_finite(&e->std_error) && RR_FINITE(e->quality);
}

/* A counter that saturates. */
static inline uint32_t rr_count_up(uint32_t n)
{
    return (n < UINT32_MAX) ? n + 1u : n;
}

#endif
