#include "meanshift.h"

#include <string.h>

#include "rr_math.h"

/* ---- exp2 -------------------------------------------------------------
 * 2^y = 2^k * 2^f with k = round(y), f = y - k in [-1/2, 1/2] (exact).
 * k is rounded by adding 1.5 * 2^(mantissa bits), which leaves k in the low
 * bits of the sum; 2^k is then built directly in the exponent field. 2^f is
 * a near-minimax polynomial (tools/dev/exp2_coeffs.py prints the
 * coefficients and their error: degree 7, 9.3e-11 in double; degree 5,
 * 1.8e-7 in float). */
#if RR_REAL_IS_FLOAT
typedef uint32_t rr_bits;
#define EXP2_LO RR_C(-125.0)
#define EXP2_SHIFT RR_C(12582912.0) /* 1.5 * 2^23 */
#define EXP2_BIAS 127u
#define EXP2_MANT 23
#else
typedef uint64_t rr_bits;
#define EXP2_LO RR_C(-1020.0)
#define EXP2_SHIFT RR_C(6755399441055744.0) /* 1.5 * 2^52 */
#define EXP2_BIAS 1023u
#define EXP2_MANT 52
#endif

/* 2^f for f in [-1/2, 1/2]. */
static inline rr_real exp2_poly(rr_real f)
{
    rr_real p;
#if RR_REAL_IS_FLOAT
    p = RR_C(0.001327747209473649);
    p = p * f + RR_C(0.009675550395607897);
    p = p * f + RR_C(0.05550710189218439);
    p = p * f + RR_C(0.24022119498549296);
    p = p * f + RR_C(0.6931469689414116);
    p = p * f + RR_C(1.0);
#else
    p = RR_C(1.5202625512509728e-05);
    p = p * f + RR_C(0.00015469297415878822);
    p = p * f + RR_C(0.0013333919510220965);
    p = p * f + RR_C(0.009618027230203576);
    p = p * f + RR_C(0.055504103572147745);
    p = p * f + RR_C(0.24022651198376418);
    p = p * f + RR_C(0.6931471807273096);
    p = p * f + RR_C(1.0);
#endif
    return p;
}

static inline rr_real exp2_neg(rr_real y)
{
    rr_real kd, f, p, scale;
    rr_bits u;
    y = (y > EXP2_LO) ? y : EXP2_LO;
    kd = y + EXP2_SHIFT;
    memcpy(&u, &kd, sizeof u);
    kd -= EXP2_SHIFT;
    f = y - kd;
    p = exp2_poly(f);
    /* The low bits of u hold k (two's complement within the mantissa);
     * shifting (u + bias) into the exponent field discards the rest. */
    u = (rr_bits)((u + EXP2_BIAS) << EXP2_MANT);
    memcpy(&scale, &u, sizeof scale);
    return p * scale;
}

rr_real rr_ms_exp2_neg(rr_real y)
{
    return exp2_neg(y);
}

/* ---- kernels ----------------------------------------------------------
 * Without -ffast-math the compiler may not reorder a floating-point
 * reduction, so the loops keep RR_LANES separate accumulators explicitly;
 * the fixed-size inner loop is then vectorised and the lanes are added up
 * once at the end. On x86 Linux the kernels are also compiled for AVX2 and
 * AVX-512 and the best one is picked at load time (target_clones); every
 * clone computes the same operations in the same order. */
#ifndef RR_LANES
#define RR_LANES 16u
#endif

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__)) && \
    defined(__linux__) && !defined(RR_NO_TARGET_CLONES) && !defined(__clang__)
#define RR_KERNEL __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define RR_KERNEL
#endif

typedef struct lane_acc {
    rr_real v[RR_LANES];
} lane_acc;

static inline void lane_zero(lane_acc *a)
{
    size_t j;
    for (j = 0; j < RR_LANES; ++j) {
        a->v[j] = RR_C(0);
    }
}

static inline rr_real lane_sum(const lane_acc *a)
{
    rr_real s = RR_C(0);
    size_t j;
    for (j = 0; j < RR_LANES; ++j) {
        s += a->v[j];
    }
    return s;
}

#define LEVEL_TERM(i, j, LW2)                                                    \
    do {                                                                         \
        const rr_real d0_ = zr[i] - x0, d1_ = zaz[i] - x1, d2_ = zel[i] - x2;    \
        const rr_real e_ = exp2_neg((LW2) - (d0_ * d0_ + d1_ * d1_ + d2_ * d2_)); \
        s0.v[j] += e_;                                                           \
        sa.v[j] += e_ * d0_;                                                     \
        sb.v[j] += e_ * d1_;                                                     \
        sc.v[j] += e_ * d2_;                                                     \
        s00.v[j] += e_ * e_;                                                     \
    } while (0)

/* Lane-major order, for cores without vector units (Cortex-M): the same
 * operations on the same values as the block order below, lane by lane, so
 * each lane's partial sums stay in registers instead of 5 x RR_LANES
 * accumulators in memory. A lane's terms are added in the same order
 * (lane j: samples j, j + RR_LANES, ..., and lane 0 then the tail), the
 * lanes are combined in the same order (a running sum over j is lane_sum),
 * and each term is computed alike: the results are bit for bit those of
 * the block order. */
#ifndef RR_MS_LANE_MAJOR
#if defined(__ARM_ARCH_PROFILE) && (__ARM_ARCH_PROFILE == 'M')
#define RR_MS_LANE_MAJOR 1
#else
#define RR_MS_LANE_MAJOR 0
#endif
#endif

#if RR_MS_LANE_MAJOR
/* GCC threads the exp's underflow clamp into a path where the term is a
 * constant and then computes that path's products on every sample; an
 * empty asm makes the clamped value opaque (no instruction, no change of
 * value). */
#if defined(__GNUC__)
#if RR_REAL_IS_FLOAT
#define RR_OPAQUE(v) __asm__("" : "+t"(v))
#else
#define RR_OPAQUE(v) __asm__("" : "+w"(v))
#endif
#define RR_UNLIKELY(c) __builtin_expect((c), 0)
#else
#define RR_OPAQUE(v) ((void)0)
#define RR_UNLIKELY(c) (c)
#endif

/* exp2_neg for y <= 0 (the kernel's exponents: lw2 <= 0 minus a square;
 * the weights' decay2 * age <= 0). In float, 2^k is applied by adding k to
 * the exponent field of p: p is in [0.7, 1.42] and k in [EXP2_LO, 0], so
 * p * 2^k is normal and the product exact, and adding k to the exponent
 * field is that product (one integer add instead of building 2^k and
 * multiplying). */
static inline rr_real exp2_neg_lm(rr_real y)
{
    rr_real kd, f, p;
    rr_bits u, pb;
    if (RR_UNLIKELY(!(y > EXP2_LO))) {
        y = EXP2_LO;
        RR_OPAQUE(y); /* keeps this a branch, not a predicated move */
    }
    RR_OPAQUE(y);
    kd = y + EXP2_SHIFT;
    memcpy(&u, &kd, sizeof u);
    kd -= EXP2_SHIFT;
    f = y - kd;
    p = exp2_poly(f);
#if RR_REAL_IS_FLOAT
    memcpy(&pb, &p, sizeof pb);
    pb += (rr_bits)(u << EXP2_MANT);
    memcpy(&p, &pb, sizeof p);
    return p;
#else
    /* in double the 64-bit integer add costs more than the multiply */
    pb = (rr_bits)((u + EXP2_BIAS) << EXP2_MANT);
    memcpy(&kd, &pb, sizeof kd);
    return p * kd;
#endif
}

/* One term of a lane: sample k of the arrays R, A, E (LW2: its lw2). */
#define LANE_TERM(R, A, E, k, LW2)                                                 \
    do {                                                                           \
        const rr_real d0_ = (R)[k] - x0, d1_ = (A)[k] - x1, d2_ = (E)[k] - x2;    \
        const rr_real e_ = exp2_neg_lm((LW2) - (d0_ * d0_ + d1_ * d1_ + d2_ * d2_)); \
        a0 += e_;                                                                  \
        a1 += e_ * d0_;                                                            \
        a2 += e_ * d1_;                                                            \
        a3 += e_ * d2_;                                                            \
        a4 += e_ * e_;                                                             \
    } while (0)

/* One lane's blocks (blocks >= 1): the samples pr[0], pr[RR_LANES], ...,
 * four at a time. The pointers end at the start of the last group of four,
 * (blocks - 1) / 4 groups on: never past the arrays. */
#define LANE_BLOCKS(LW2, MOVE_PL)                                                  \
    do {                                                                           \
        size_t k_ = blocks;                                                        \
        for (; k_ > 4u; k_ -= 4u) {                                                \
            LANE_TERM(pr, pa, pe, 0, LW2(0));                                      \
            LANE_TERM(pr, pa, pe, RR_LANES, LW2(RR_LANES));                        \
            LANE_TERM(pr, pa, pe, 2u * RR_LANES, LW2(2u * RR_LANES));              \
            LANE_TERM(pr, pa, pe, 3u * RR_LANES, LW2(3u * RR_LANES));              \
            pr += 4u * RR_LANES;                                                   \
            pa += 4u * RR_LANES;                                                   \
            pe += 4u * RR_LANES;                                                   \
            MOVE_PL(4 * (ptrdiff_t)RR_LANES);                                      \
        }                                                                          \
        LANE_TERM(pr, pa, pe, 0, LW2(0));                                          \
        if (k_ > 1u) {                                                             \
            LANE_TERM(pr, pa, pe, RR_LANES, LW2(RR_LANES));                        \
            if (k_ > 2u) {                                                         \
                LANE_TERM(pr, pa, pe, 2u * RR_LANES, LW2(2u * RR_LANES));          \
                if (k_ > 3u) {                                                     \
                    LANE_TERM(pr, pa, pe, 3u * RR_LANES, LW2(3u * RR_LANES));      \
                }                                                                  \
            }                                                                      \
        }                                                                          \
    } while (0)
#define LW2_LANE(k) pl[k]
#define LW2_TAIL(k) lw2[k]
#define LW2_ZERO(k) RR_C(0)
#define PL_MOVE(d) (pl += (d))
#define PL_STAY(d) ((void)0)

/* Lane 0 (its blocks, then the tail), then lanes 1 .. RR_LANES - 1; the
 * pointers step from a lane's last group to the next lane's first sample.
 * Without blocks, lanes 1 .. RR_LANES - 1 are empty and add +0 to sums
 * that are never -0: skipped. */
#define LEVEL_LANES(LW2, LW2T, MOVE_PL)                                            \
    do {                                                                           \
        if (blocks > 0u) {                                                         \
            const ptrdiff_t next_ =                                                \
                1 - (ptrdiff_t)(4u * RR_LANES * ((blocks - 1u) / 4u));             \
            for (j = 0; j < RR_LANES; ++j) {                                       \
                rr_real a0 = RR_C(0), a1 = RR_C(0), a2 = RR_C(0), a3 = RR_C(0),    \
                        a4 = RR_C(0);                                              \
                LANE_BLOCKS(LW2, MOVE_PL);                                         \
                if (j == 0u) {                                                     \
                    for (i = nb; i < (size_t)n; ++i) {                             \
                        LANE_TERM(zr, zaz, zel, i, LW2T(i));                       \
                    }                                                              \
                }                                                                  \
                t0 += a0; /* lane_sum's order */                                   \
                t1 += a1;                                                          \
                t2 += a2;                                                          \
                t3 += a3;                                                          \
                t4 += a4;                                                          \
                if (j + 1u < RR_LANES) {                                           \
                    pr += next_;                                                   \
                    pa += next_;                                                   \
                    pe += next_;                                                   \
                    MOVE_PL(next_);                                                \
                }                                                                  \
            }                                                                      \
        } else {                                                                   \
            rr_real a0 = RR_C(0), a1 = RR_C(0), a2 = RR_C(0), a3 = RR_C(0),        \
                    a4 = RR_C(0);                                                  \
            for (i = 0; i < (size_t)n; ++i) {                                      \
                LANE_TERM(zr, zaz, zel, i, LW2T(i));                               \
            }                                                                      \
            t0 += a0;                                                              \
            t1 += a1;                                                              \
            t2 += a2;                                                              \
            t3 += a3;                                                              \
            t4 += a4;                                                              \
        }                                                                          \
    } while (0)

void rr_ms_level_sums(const rr_real *zr, const rr_real *zaz, const rr_real *zel,
                      const rr_real *lw2, uint32_t n, const rr_real zx[3],
                      rr_ms_sums *out)
{
    const rr_real x0 = zx[0], x1 = zx[1], x2 = zx[2];
    rr_real t0 = RR_C(0), t1 = RR_C(0), t2 = RR_C(0), t3 = RR_C(0), t4 = RR_C(0);
    size_t i, j;
    const size_t blocks = (size_t)(n / RR_LANES), nb = blocks * RR_LANES;
    const rr_real *pr = zr, *pa = zaz, *pe = zel, *pl = lw2;
    if (lw2 != NULL) {
        LEVEL_LANES(LW2_LANE, LW2_TAIL, PL_MOVE);
    } else {
        LEVEL_LANES(LW2_ZERO, LW2_ZERO, PL_STAY);
    }
    out->s0 = t0;
    out->s1[0] = t1;
    out->s1[1] = t2;
    out->s1[2] = t3;
    out->s00 = t4;
}
#else
RR_KERNEL
void rr_ms_level_sums(const rr_real *zr, const rr_real *zaz, const rr_real *zel,
                      const rr_real *lw2, uint32_t n, const rr_real zx[3],
                      rr_ms_sums *out)
{
    const rr_real x0 = zx[0], x1 = zx[1], x2 = zx[2];
    lane_acc s0, sa, sb, sc, s00;
    size_t i, j; /* size_t keeps the index arithmetic affine for the vectoriser */
    const size_t nb = (size_t)(n - n % RR_LANES);
    lane_zero(&s0);
    lane_zero(&sa);
    lane_zero(&sb);
    lane_zero(&sc);
    lane_zero(&s00);
    if (lw2 != NULL) {
        for (i = 0; i < nb; i += RR_LANES) {
            for (j = 0; j < RR_LANES; ++j) {
                LEVEL_TERM(i + j, j, lw2[i + j]);
            }
        }
        for (i = nb; i < (size_t)n; ++i) {
            LEVEL_TERM(i, 0, lw2[i]);
        }
    } else {
        for (i = 0; i < nb; i += RR_LANES) {
            for (j = 0; j < RR_LANES; ++j) {
                LEVEL_TERM(i + j, j, RR_C(0));
            }
        }
        for (i = nb; i < (size_t)n; ++i) {
            LEVEL_TERM(i, 0, RR_C(0));
        }
    }
    out->s0 = lane_sum(&s0);
    out->s1[0] = lane_sum(&sa);
    out->s1[1] = lane_sum(&sb);
    out->s1[2] = lane_sum(&sc);
    out->s00 = lane_sum(&s00);
}
#endif

/* Sums of the trend model x(tau) = a + c tau, in scaled coordinates. */
typedef struct trend_sums {
    rr_real s0, s1, s2;   /* sum e, sum e tau, sum e tau^2 */
    rr_real y0[3], y1[3]; /* sum e res_d, sum e tau res_d */
    rr_real q0, q1, q2;   /* sum e^2, sum e^2 tau, sum e^2 tau^2 */
} trend_sums;

#define TREND_TERM(i, j)                                                         \
    do {                                                                         \
        const rr_real t_ = tau[i];                                               \
        const rr_real d0_ = zr[i] - (a0 + c0 * t_);                              \
        const rr_real d1_ = zaz[i] - (a1 + c1 * t_);                             \
        const rr_real d2_ = zel[i] - (a2 + c2 * t_);                             \
        const rr_real e_ = exp2_neg(lw2[i] - (d0_ * d0_ + d1_ * d1_ + d2_ * d2_)); \
        const rr_real et_ = e_ * t_;                                             \
        const rr_real ee_ = e_ * e_;                                             \
        s0.v[j] += e_;                                                           \
        s1.v[j] += et_;                                                          \
        s2.v[j] += et_ * t_;                                                     \
        y00.v[j] += e_ * d0_;                                                    \
        y01.v[j] += e_ * d1_;                                                    \
        y02.v[j] += e_ * d2_;                                                    \
        y10.v[j] += et_ * d0_;                                                   \
        y11.v[j] += et_ * d1_;                                                   \
        y12.v[j] += et_ * d2_;                                                   \
        q0.v[j] += ee_;                                                          \
        q1.v[j] += ee_ * t_;                                                     \
        q2.v[j] += ee_ * t_ * t_;                                                \
    } while (0)

RR_KERNEL
static void trend_sums_run(const rr_real *zr, const rr_real *zaz, const rr_real *zel,
                           const rr_real *tau, const rr_real *lw2, uint32_t n,
                           const rr_real za[3], const rr_real zc[3], trend_sums *out)
{
    const rr_real a0 = za[0], a1 = za[1], a2 = za[2];
    const rr_real c0 = zc[0], c1 = zc[1], c2 = zc[2];
    lane_acc s0, s1, s2, y00, y01, y02, y10, y11, y12, q0, q1, q2;
    size_t i, j;
    const size_t nb = (size_t)(n - n % RR_LANES);
    lane_zero(&s0);
    lane_zero(&s1);
    lane_zero(&s2);
    lane_zero(&y00);
    lane_zero(&y01);
    lane_zero(&y02);
    lane_zero(&y10);
    lane_zero(&y11);
    lane_zero(&y12);
    lane_zero(&q0);
    lane_zero(&q1);
    lane_zero(&q2);
    for (i = 0; i < nb; i += RR_LANES) {
        for (j = 0; j < RR_LANES; ++j) {
            TREND_TERM(i + j, j);
        }
    }
    for (i = nb; i < (size_t)n; ++i) {
        TREND_TERM(i, 0);
    }
    out->s0 = lane_sum(&s0);
    out->s1 = lane_sum(&s1);
    out->s2 = lane_sum(&s2);
    out->y0[0] = lane_sum(&y00);
    out->y0[1] = lane_sum(&y01);
    out->y0[2] = lane_sum(&y02);
    out->y1[0] = lane_sum(&y10);
    out->y1[1] = lane_sum(&y11);
    out->y1[2] = lane_sum(&y12);
    out->q0 = lane_sum(&q0);
    out->q1 = lane_sum(&q1);
    out->q2 = lane_sum(&q2);
}

/* ---- the estimator core ---------------------------------------------- */

#define MS_MAGIC 0x4d534331u /* "MSC1" */
/* Fewest samples for the trend model to fit a slope; below, level only. */
#define TREND_MIN_SAMPLES 16u

void rr_ms_core_reset(rr_ms_core *c, const rr_ms_params *p)
{
    uint32_t i;
    c->head = 0u;
    c->n = 0u;
    c->count = 0u;
    c->iterations = 0u;
    c->t_latest = 0;
    c->x.r = c->x.az = c->x.el = RR_C(0);
    c->slope = c->x;
    c->value = c->x;
    for (i = 0; i < 6u; ++i) {
        c->cusum[i] = RR_C(0);
        c->cusum_len[i] = 0u;
    }
    c->changes = 0u;
    c->nonfinite_resets = 0u;
    c->h = p->adaptive ? p->noise : p->bandwidth;
    c->std_error = p->noise;
    c->quality = RR_C(0);
    c->magic = MS_MAGIC;
}

/* Time-weighted mean (weights 2^lw2, NULL: 1) of the raw samples. */
static void weighted_mean(const rr_ms_arrays *a, uint32_t n, rr_real x[3])
{
    rr_real s0 = RR_C(0), sa = RR_C(0), sb = RR_C(0), sc = RR_C(0);
    const rr_real c0 = a->r[0], c1 = a->az[0], c2 = a->el[0]; /* centred: float accuracy */
    uint32_t i;
    for (i = 0; i < n; ++i) {
        const rr_real w = (a->w != NULL) ? a->w[i] : RR_C(1);
        s0 += w;
        sa += w * (a->r[i] - c0);
        sb += w * (a->az[i] - c1);
        sc += w * (a->el[i] - c2);
    }
    x[0] = c0 + sa / s0; /* s0 >= the newest sample's weight, 1 */
    x[1] = c1 + sb / s0;
    x[2] = c2 + sc / s0;
}

/* Median of one axis by bisection on the value: RR_MS_MEDIAN_STEPS passes of
 * O(n), no scratch memory, no sort. Precise to the value range / 2^steps,
 * which is all a starting point for the mean shift needs. */
#define RR_MS_MEDIAN_STEPS 24
static rr_real median_axis(const rr_real *v, uint32_t n)
{
    rr_real lo = v[0], hi = v[0];
    uint32_t i, k;
    const uint32_t half = (n + 1u) / 2u; /* at least half the samples <= the median */
    for (i = 1; i < n; ++i) {
        lo = (v[i] < lo) ? v[i] : lo;
        hi = (v[i] > hi) ? v[i] : hi;
    }
    for (k = 0; k < RR_MS_MEDIAN_STEPS; ++k) {
        const rr_real mid = lo + RR_C(0.5) * (hi - lo);
        uint32_t below = 0u;
        for (i = 0; i < n; ++i) {
            below += (v[i] <= mid) ? 1u : 0u;
        }
        if (below >= half) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    return hi;
}

/* The restart point: the coordinate-wise median of the window, robust to a
 * minority of outliers wherever they are. */
static void restart_point(const rr_ms_arrays *a, uint32_t n, rr_real m[3])
{
    m[0] = median_axis(a->r, n);
    m[1] = median_axis(a->az, n);
    m[2] = median_axis(a->el, n);
}

/* Microseconds to seconds, vectorisable. In double, |dt| < 2^51 us (71
 * years) is converted exactly by the 1.5 * 2^52 magic number (an integer
 * add and a subtraction, where a cast would be a scalar conversion per
 * element on AVX2); float builds use the plain conversion. */
static inline rr_real us_to_s_vec(rr_time_us dt)
{
#if RR_REAL_IS_FLOAT
    return rr_us_to_s(dt);
#else
    uint64_t u = (uint64_t)dt + UINT64_C(0x4338000000000000);
    double d;
    memcpy(&d, &u, sizeof d);
    return (d - 6755399441055744.0) * 1e-6;
#endif
}

/* The time weights of every sample, once per push (eq. 17): lw2_i = kappa
 * log2(lambda) (t_k - t_i) for the kernel's exponent, w_i = 2^lw2_i for
 * the rest; tau_i = t_i - t_k (seconds) for the trend model. Returns
 * sum w_i. */
#if RR_MS_LANE_MAJOR
/* Microseconds to seconds as us_to_s_vec: in float, a difference that fits
 * 32 bits is converted by one instruction instead of libgcc's int64 one
 * (both round the same integer to nearest: the same value). */
static inline rr_real us_to_s_lm(rr_time_us dt)
{
#if RR_REAL_IS_FLOAT
    const uint64_t u = (uint64_t)dt;
    if ((((uint32_t)(u >> 32)) | ((uint32_t)u >> 31)) == 0u) { /* 0 <= dt < 2^31 */
        return (rr_real)(int32_t)(uint32_t)u * RR_C(1e-6);
    }
    return rr_us_to_s(dt);
#else
    return us_to_s_vec(dt);
#endif
}

/* weights_run in lane-major order (see rr_ms_level_sums): the same values
 * and the same sum. */
static rr_real weights_run(const rr_time_us *t, uint32_t n, rr_time_us now, rr_real decay2,
                           rr_real *lw2, rr_real *w, rr_real *tau)
{
    size_t i, j;
    const size_t nb = (size_t)(n - n % RR_LANES);
    rr_real total = RR_C(0);
    if (tau != NULL) {
        for (i = 0; i < (size_t)n; ++i) {
            tau[i] = us_to_s_vec(t[i] - now);
        }
    }
    for (j = 0; j < RR_LANES; ++j) {
        rr_real acc = RR_C(0);
        for (i = j; i < nb; i += RR_LANES) {
            const rr_real l = decay2 * us_to_s_lm(now - t[i]);
            const rr_real v = exp2_neg_lm(l); /* l <= 0: decay2 <= 0, t[i] <= now */
            lw2[i] = l;
            w[i] = v;
            acc += v;
        }
        if (j == 0u) {
            for (i = nb; i < (size_t)n; ++i) {
                lw2[i] = decay2 * us_to_s_lm(now - t[i]);
                w[i] = exp2_neg_lm(lw2[i]);
                acc += w[i];
            }
        }
        total += acc;
    }
    return total;
}
#else
RR_KERNEL
static rr_real weights_run(const rr_time_us *t, uint32_t n, rr_time_us now, rr_real decay2,
                           rr_real *lw2, rr_real *w, rr_real *tau)
{
    lane_acc acc;
    size_t i, j;
    const size_t nb = (size_t)(n - n % RR_LANES);
    if (tau != NULL) {
        for (i = 0; i < (size_t)n; ++i) {
            tau[i] = us_to_s_vec(t[i] - now);
        }
    }
    lane_zero(&acc);
    for (i = 0; i < nb; i += RR_LANES) {
        for (j = 0; j < RR_LANES; ++j) {
            const rr_real l = decay2 * us_to_s_vec(now - t[i + j]);
            const rr_real v = exp2_neg(l);
            lw2[i + j] = l;
            w[i + j] = v;
            acc.v[j] += v;
        }
    }
    for (i = nb; i < (size_t)n; ++i) {
        lw2[i] = decay2 * us_to_s_vec(now - t[i]);
        w[i] = exp2_neg(lw2[i]);
        acc.v[0] += w[i];
    }
    return lane_sum(&acc);
}
#endif

/* Silverman's rule for d = 3 with the weighted spread and effective count:
 * h = scale * sigma_hat * (4 / (5 n_eff))^(1/7), floored at 5 % of the noise
 * so that a window of identical samples still has a usable kernel. */
static void adaptive_bandwidth(rr_ms_core *c, const rr_ms_arrays *a, const rr_ms_params *p)
{
    rr_real m[3], s0 = RR_C(0), s00 = RR_C(0), v[3] = {RR_C(0), RR_C(0), RR_C(0)};
    rr_real f, n_eff, h[3];
    const rr_real noise[3] = {p->noise.r, p->noise.az, p->noise.el};
    uint32_t i, d;
    weighted_mean(a, c->n, m);
    for (i = 0; i < c->n; ++i) {
        const rr_real w = (a->w != NULL) ? a->w[i] : RR_C(1);
        const rr_real d0 = a->r[i] - m[0], d1 = a->az[i] - m[1], d2 = a->el[i] - m[2];
        s0 += w;
        s00 += w * w;
        v[0] += w * d0 * d0;
        v[1] += w * d1 * d1;
        v[2] += w * d2 * d2;
    }
    n_eff = s0 * s0 / s00;
    f = p->adaptive_scale * RR_POW(RR_C(4) / (RR_C(5) * n_eff), RR_C(1) / RR_C(7));
    for (d = 0; d < 3u; ++d) {
        h[d] = f * RR_SQRT(v[d] / s0);
        if (!(h[d] > RR_C(0.05) * noise[d])) {
            h[d] = RR_C(0.05) * noise[d];
        }
    }
    c->h.r = h[0];
    c->h.az = h[1];
    c->h.el = h[2];
}

static void scale_all(const rr_ms_arrays *a, uint32_t n, const rr_real g[3])
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        a->zr[i] = a->r[i] * g[0];
        a->zaz[i] = a->az[i] * g[1];
        a->zel[i] = a->el[i] * g[2];
    }
}

/* Weighted share of samples within the chi-square gate of the estimate
 * (level, or the trend line at each sample's time). Vectorised like the
 * kernels: one O(W) pass per push. */
#define QUALITY_TERM(i, j, W)                                                    \
    do {                                                                         \
        const rr_real t_ = (tau != NULL) ? tau[i] : RR_C(0);                     \
        const rr_real u0_ = (r[i] - (x0 + c0 * t_)) * i0;                        \
        const rr_real u1_ = (az[i] - (x1 + c1 * t_)) * i1;                       \
        const rr_real u2_ = (el[i] - (x2 + c2 * t_)) * i2;                       \
        const rr_real w_ = (W);                                                  \
        all.v[j] += w_;                                                          \
        in.v[j] += (u0_ * u0_ + u1_ * u1_ + u2_ * u2_ <= gate) ? w_ : RR_C(0);   \
    } while (0)

#if RR_MS_LANE_MAJOR
/* quality_run in lane-major order (see rr_ms_level_sums). total is
 * weights_run's sum: the same weights added in the same lanes and order,
 * so it equals quality_run's own sum of them (n without weights). A sample
 * outside the gate adds nothing: in + 0 = in, in >= 0. */
static rr_real quality_run(const rr_real *r, const rr_real *az, const rr_real *el,
                           const rr_real *tau, const rr_real *wt, uint32_t n,
                           const rr_real x[3], const rr_real c[3], const rr_real isig[3],
                           rr_real total)
{
    const rr_real x0 = x[0], x1 = x[1], x2 = x[2], c0 = c[0], c1 = c[1], c2 = c[2];
    const rr_real i0 = isig[0], i1 = isig[1], i2 = isig[2];
    /* the level model's centre, x + c * 0, as the per-sample form computes it */
    const rr_real l0 = x0 + c0 * RR_C(0), l1 = x1 + c1 * RR_C(0), l2 = x2 + c2 * RR_C(0);
    const rr_real gate = RR_C(RR_QUALITY_GATE_CHI2);
    rr_real sum_in = RR_C(0);
    size_t i, j;
    const size_t nb = (size_t)(n - n % RR_LANES);
    const rr_real *pr = r, *pa = az, *pe = el; /* QUALITY_LANES indexes from 0 */
#define QUALITY_LM(i, C0, C1, C2, W)                                             \
    do {                                                                         \
        const rr_real u0_ = (pr[i] - (C0)) * i0;                                 \
        const rr_real u1_ = (pa[i] - (C1)) * i1;                                 \
        const rr_real u2_ = (pe[i] - (C2)) * i2;                                 \
        if (u0_ * u0_ + u1_ * u1_ + u2_ * u2_ <= gate) {                         \
            in += (W);                                                           \
        }                                                                        \
    } while (0)
#define QUALITY_LANES(C0, C1, C2, W)                                             \
    for (j = 0; j < RR_LANES; ++j) {                                             \
        rr_real in = RR_C(0);                                                    \
        for (i = j; i < nb; i += RR_LANES) {                                     \
            QUALITY_LM(i, C0, C1, C2, W);                                        \
        }                                                                        \
        if (j == 0u) {                                                           \
            for (i = nb; i < (size_t)n; ++i) {                                   \
                QUALITY_LM(i, C0, C1, C2, W);                                    \
            }                                                                    \
        }                                                                        \
        sum_in += in;                                                            \
    }
    if (tau != NULL) {
        if (wt != NULL) {
            QUALITY_LANES(x0 + c0 * tau[i], x1 + c1 * tau[i], x2 + c2 * tau[i], wt[i])
        } else {
            QUALITY_LANES(x0 + c0 * tau[i], x1 + c1 * tau[i], x2 + c2 * tau[i], RR_C(1))
        }
    } else if (wt != NULL) {
        /* the common case, four samples of a lane at a time */
        for (j = 0; j < RR_LANES; ++j) {
            rr_real in = RR_C(0);
            const rr_real *pw = wt + j;
            size_t k = nb / RR_LANES;
            pr = r + j;
            pa = az + j;
            pe = el + j;
            for (; k >= 4u; k -= 4u) {
                QUALITY_LM(0, l0, l1, l2, pw[0]);
                QUALITY_LM(RR_LANES, l0, l1, l2, pw[RR_LANES]);
                QUALITY_LM(2u * RR_LANES, l0, l1, l2, pw[2u * RR_LANES]);
                QUALITY_LM(3u * RR_LANES, l0, l1, l2, pw[3u * RR_LANES]);
                pr += 4u * RR_LANES;
                pa += 4u * RR_LANES;
                pe += 4u * RR_LANES;
                pw += 4u * RR_LANES;
            }
            for (; k > 0u; --k) {
                QUALITY_LM(0, l0, l1, l2, pw[0]);
                pr += RR_LANES;
                pa += RR_LANES;
                pe += RR_LANES;
                pw += RR_LANES;
            }
            if (j == 0u) {
                for (i = nb; i < (size_t)n; ++i) {
                    const rr_real u0 = (r[i] - l0) * i0, u1 = (az[i] - l1) * i1,
                                  u2 = (el[i] - l2) * i2;
                    if (u0 * u0 + u1 * u1 + u2 * u2 <= gate) {
                        in += wt[i];
                    }
                }
            }
            sum_in += in;
        }
    } else {
        QUALITY_LANES(l0, l1, l2, RR_C(1))
    }
#undef QUALITY_LANES
#undef QUALITY_LM
    return (total > RR_C(0)) ? sum_in / total : RR_C(0);
}

static rr_real quality(const rr_ms_core *c, const rr_ms_arrays *a, const rr_ms_params *p,
                       rr_real wsum)
{
    const rr_real x[3] = {c->x.r, c->x.az, c->x.el};
    const rr_real sl[3] = {c->slope.r, c->slope.az, c->slope.el};
    const rr_real isig[3] = {RR_C(1) / p->noise.r, RR_C(1) / p->noise.az,
                             RR_C(1) / p->noise.el};
    return quality_run(a->r, a->az, a->el, a->tau, a->w, c->n, x, sl, isig, wsum);
}
#else
RR_KERNEL
static rr_real quality_run(const rr_real *r, const rr_real *az, const rr_real *el,
                           const rr_real *tau, const rr_real *wt, uint32_t n,
                           const rr_real x[3], const rr_real c[3], const rr_real isig[3])
{
    const rr_real x0 = x[0], x1 = x[1], x2 = x[2], c0 = c[0], c1 = c[1], c2 = c[2];
    const rr_real i0 = isig[0], i1 = isig[1], i2 = isig[2];
    const rr_real gate = RR_C(RR_QUALITY_GATE_CHI2);
    lane_acc in, all;
    size_t i, j;
    const size_t nb = (size_t)(n - n % RR_LANES);
    rr_real total;
    lane_zero(&in);
    lane_zero(&all);
    if (wt != NULL) {
        for (i = 0; i < nb; i += RR_LANES) {
            for (j = 0; j < RR_LANES; ++j) {
                QUALITY_TERM(i + j, j, wt[i + j]);
            }
        }
        for (i = nb; i < (size_t)n; ++i) {
            QUALITY_TERM(i, 0, wt[i]);
        }
    } else {
        for (i = 0; i < nb; i += RR_LANES) {
            for (j = 0; j < RR_LANES; ++j) {
                QUALITY_TERM(i + j, j, RR_C(1));
            }
        }
        for (i = nb; i < (size_t)n; ++i) {
            QUALITY_TERM(i, 0, RR_C(1));
        }
    }
    total = lane_sum(&all);
    return (total > RR_C(0)) ? lane_sum(&in) / total : RR_C(0);
}

static rr_real quality(const rr_ms_core *c, const rr_ms_arrays *a, const rr_ms_params *p,
                       rr_real wsum)
{
    const rr_real x[3] = {c->x.r, c->x.az, c->x.el};
    const rr_real sl[3] = {c->slope.r, c->slope.az, c->slope.el};
    const rr_real isig[3] = {RR_C(1) / p->noise.r, RR_C(1) / p->noise.az,
                             RR_C(1) / p->noise.el};
    (void)wsum; /* the lane-major build uses it */
    return quality_run(a->r, a->az, a->el, a->tau, a->w, c->n, x, sl, isig);
}
#endif

/* Level model: at most K steps zx <- m(zx) in scaled coordinates. */
static uint32_t iterate_level(rr_ms_core *c, const rr_ms_arrays *a, const rr_ms_params *p,
                              const rr_real g[3], rr_real min_s0, rr_real zx[3],
                              rr_real *se_factor)
{
    const rr_real tol = p->tolerance * RR_C(RR_MS_KSCALE); /* bandwidths -> scaled units */
    rr_ms_sums s;
    uint32_t it;
    s.s0 = RR_C(0);
    s.s00 = RR_C(0);
    for (it = 1u; it <= p->max_iterations; ++it) {
        rr_real d0, d1, d2;
        rr_ms_level_sums(a->zr, a->zaz, a->zel, a->lw2, c->n, zx, &s);
        if (!(s.s0 > RR_MS_TINY) || (it == 1u && s.s0 < min_s0)) {
            /* The warm start has lost the data (no sample within reach of the
             * kernel, or too little of the window's weight near it): restart
             * from the median of the window. */
            rr_real m[3];
            restart_point(a, c->n, m);
            zx[0] = m[0] * g[0];
            zx[1] = m[1] * g[1];
            zx[2] = m[2] * g[2];
            continue;
        }
        d0 = s.s1[0] / s.s0;
        d1 = s.s1[1] / s.s0;
        d2 = s.s1[2] / s.s0;
        zx[0] += d0;
        zx[1] += d1;
        zx[2] += d2;
        if (d0 * d0 + d1 * d1 + d2 * d2 < tol * tol) {
            break;
        }
    }
    /* Standard error factor of a weighted mean with the final weights. */
    *se_factor = (s.s0 > RR_MS_TINY) ? RR_SQRT(s.s00) / s.s0 : RR_C(1);
    return (it > p->max_iterations) ? p->max_iterations : it;
}

/* Trend model: iteratively reweighted local linear regression; each step
 * solves the 2x2 weighted least-squares system per axis for the correction
 * of (level, slope). Falls back to a level step while the window is too
 * short or too concentrated in time for a slope. */
/* What the trend fit tells besides its line: the weighted mean time of the
 * window (seconds, <= 0), the variance factors of the window's weighted mean
 * and of the slope (in units of the sample variance), and whether a slope
 * was fitted at all. */
typedef struct trend_fit {
    rr_real tau_bar, var_mean, var_slope;
    int has_slope;
} trend_fit;

static uint32_t iterate_trend(rr_ms_core *c, const rr_ms_arrays *a, const rr_ms_params *p,
                              const rr_real g[3], rr_real min_s0, rr_real za[3], rr_real zc[3],
                              rr_real *se_factor, trend_fit *fit)
{
    const rr_real tol = p->tolerance * RR_C(RR_MS_KSCALE);
    trend_sums s;
    uint32_t it, d;
    /* A slope from a short window is mostly noise (its standard error falls
     * as n^-1.5): fit one only once half the window is filled. */
    const uint32_t min_n = (p->window / 2u > TREND_MIN_SAMPLES) ? p->window / 2u : TREND_MIN_SAMPLES;
    int use_slope = (c->n >= min_n);
    s.s0 = RR_C(0);
    *se_factor = RR_C(1);
    if (!use_slope) {
        zc[0] = zc[1] = zc[2] = RR_C(0); /* too few samples for a slope */
    }
    for (it = 1u; it <= p->max_iterations; ++it) {
        rr_real det, step2 = RR_C(0);
        trend_sums_run(a->zr, a->zaz, a->zel, a->tau, a->lw2, c->n, za, zc, &s);
        if (!(s.s0 > RR_MS_TINY) || (it == 1u && s.s0 < min_s0)) {
            rr_real m[3];
            restart_point(a, c->n, m);
            for (d = 0; d < 3u; ++d) {
                za[d] = m[d] * g[d];
                zc[d] = RR_C(0);
            }
            continue;
        }
        det = s.s0 * s.s2 - s.s1 * s.s1;
        if (use_slope && det > RR_C(1e-6) * s.s0 * s.s2) {
            for (d = 0; d < 3u; ++d) {
                const rr_real da = (s.s2 * s.y0[d] - s.s1 * s.y1[d]) / det;
                const rr_real dc = (s.s0 * s.y1[d] - s.s1 * s.y0[d]) / det;
                za[d] += da;
                zc[d] += dc;
                step2 += da * da;
            }
            /* Variance factor of the intercept: (S2^2 Q0 - 2 S2 S1 Q1 + S1^2 Q2) / det^2. */
            {
                rr_real v = (s.s2 * s.s2 * s.q0 - RR_C(2) * s.s2 * s.s1 * s.q1 +
                             s.s1 * s.s1 * s.q2) / (det * det);
                *se_factor = (v > RR_C(0)) ? RR_SQRT(v) : RR_C(0);
            }
        } else {
            for (d = 0; d < 3u; ++d) {
                const rr_real da = s.y0[d] / s.s0;
                za[d] += da;
                step2 += da * da;
            }
            *se_factor = RR_SQRT(s.q0) / s.s0;
        }
        if (step2 < tol * tol) {
            break;
        }
    }
    fit->has_slope = 0;
    fit->tau_bar = RR_C(0);
    fit->var_mean = RR_C(1);
    fit->var_slope = RR_C(0);
    if (s.s0 > RR_MS_TINY) {
        const rr_real det = s.s0 * s.s2 - s.s1 * s.s1;
        fit->tau_bar = s.s1 / s.s0;
        fit->var_mean = s.q0 / (s.s0 * s.s0);
        if (use_slope && det > RR_C(1e-6) * s.s0 * s.s2) {
            /* Var(c) / sigma^2 = (S0^2 Q2 - 2 S0 S1 Q1 + S1^2 Q0) / det^2 */
            const rr_real v = (s.s0 * s.s0 * s.q2 - RR_C(2) * s.s0 * s.s1 * s.q1 +
                               s.s1 * s.s1 * s.q0) / (det * det);
            fit->var_slope = (v > RR_C(0)) ? v : RR_C(0);
            fit->has_slope = 1;
        }
    }
    return (it > p->max_iterations) ? p->max_iterations : it;
}

/* The reported IGMSR-T estimate. The line's value now, a, is unbiased under
 * a linear drift but noisy; the window's weighted mean, a + c tau_bar, is
 * quiet but lags. Shrinking the slope, c' = c * c^2 / (c^2 + k^2 se_c^2) per
 * axis, moves between them by the evidence for a drift: the estimate is
 * a + (c - c') tau_bar, its variance (var_mean + (c'/c)^2 tau_bar^2 var_slope)
 * sigma^2. k = 0 reports the line. */
static void report_trend(rr_ms_core *c, const rr_ms_params *p, const trend_fit *fit,
                         rr_real se_line)
{
    const rr_real k = p->slope_shrink;
    const rr_real x[3] = {c->x.r, c->x.az, c->x.el};
    const rr_real sl[3] = {c->slope.r, c->slope.az, c->slope.el};
    const rr_real sig[3] = {p->noise.r, p->noise.az, p->noise.el};
    rr_real out[3], se[3];
    uint32_t d;
    for (d = 0; d < 3u; ++d) {
        if (!fit->has_slope || !(k > RR_C(0))) {
            out[d] = x[d];
            se[d] = sig[d] * se_line;
        } else {
            const rr_real c2 = sl[d] * sl[d];
            const rr_real n2 = k * k * sig[d] * sig[d] * fit->var_slope;
            const rr_real f = (c2 + n2 > RR_C(0)) ? c2 / (c2 + n2) : RR_C(0);
            out[d] = x[d] + (RR_C(1) - f) * sl[d] * fit->tau_bar;
            se[d] = sig[d] * RR_SQRT(fit->var_mean +
                                     f * f * fit->tau_bar * fit->tau_bar * fit->var_slope);
        }
    }
    c->value.r = out[0];
    c->value.az = out[1];
    c->value.el = out[2];
    c->std_error.r = se[0];
    c->std_error.az = se[1];
    c->std_error.el = se[2];
}

/* IGMSR-T's change detector: a two-sided CUSUM per axis on the new
 * sample's residual from the current line, in sample sigmas, clipped at 3
 * so that an isolated outlier cannot raise an alarm on its own; reference
 * value 0.5 sigma. On an alarm the samples before the change (estimated as
 * where the alarming statistic last left zero) leave the window, and the
 * fit starts again on the rest. Returns 1 on an alarm. O(W) then, O(1)
 * otherwise. */
#define CUSUM_K RR_C(0.5)
#define CUSUM_CLIP RR_C(3.0)

static int detect_change(rr_ms_core *c, const rr_ms_arrays *a, const rr_ms_params *p,
                         const rr_sph *sample, rr_time_us t)
{
    const rr_real dt = rr_us_to_s(t - c->t_latest);
    const rr_real y[3] = {sample->r, sample->az, sample->el};
    const rr_real x[3] = {c->x.r, c->x.az, c->x.el};
    const rr_real sl[3] = {c->slope.r, c->slope.az, c->slope.el};
    const rr_real sig[3] = {p->noise.r, p->noise.az, p->noise.el};
    uint32_t d, keep = 0u, k, alarm = 0u;
    for (d = 0; d < 3u; ++d) {
        rr_real r = (y[d] - (x[d] + sl[d] * dt)) / sig[d];
        uint32_t s;
        r = (r > CUSUM_CLIP) ? CUSUM_CLIP : ((r < -CUSUM_CLIP) ? -CUSUM_CLIP : r);
        for (s = 0; s < 2u; ++s) {
            const uint32_t idx = 2u * d + s;
            const rr_real v = c->cusum[idx] + ((s == 0u) ? r : -r) - CUSUM_K;
            if (v > RR_C(0)) {
                c->cusum[idx] = v;
                c->cusum_len[idx]++;
            } else {
                c->cusum[idx] = RR_C(0);
                c->cusum_len[idx] = 0u;
            }
            if (c->cusum[idx] > p->change_threshold) {
                alarm = 1u;
                keep = (c->cusum_len[idx] > keep) ? c->cusum_len[idx] : keep;
            }
        }
    }
    if (!alarm) {
        return 0;
    }
    /* Keep the newest keep - 1 stored samples (the new one is stored next),
     * moved to slots 0 .. keep - 2 in time order. */
    keep = (keep > 0u) ? keep - 1u : 0u;
    keep = (keep < c->n) ? keep : c->n;
    for (k = 0; k < keep; ++k) {
        const uint32_t from = (c->head + p->window - keep + k) % p->window;
        if (from != k) { /* from >= k: copying forward never overwrites a source */
            a->r[k] = a->r[from];
            a->az[k] = a->az[from];
            a->el[k] = a->el[from];
            a->zr[k] = a->zr[from];
            a->zaz[k] = a->zaz[from];
            a->zel[k] = a->zel[from];
            a->t[k] = a->t[from];
        }
    }
    c->n = keep;
    c->head = (keep == p->window) ? 0u : keep;
    c->slope.r = c->slope.az = c->slope.el = RR_C(0);
    for (k = 0; k < 6u; ++k) {
        c->cusum[k] = RR_C(0);
        c->cusum_len[k] = 0u;
    }
    if (c->changes < UINT32_MAX) {
        c->changes++;
    }
    return 1;
}

rr_status rr_ms_push(rr_ms_core *c, const rr_ms_arrays *a, const rr_ms_params *p,
                     const rr_sph *sample, rr_time_us t)
{
    const rr_real ks = RR_C(RR_MS_KSCALE);
    rr_real g[3], zx[3], zc[3], se, min_s0, wsum;
    uint32_t i, slot;
    rr_time_us t_prev;
    int first;

    if (c->magic != MS_MAGIC || p->window < 1u || p->window > a->cap ||
        c->n > p->window || c->head >= p->window) {
        return RR_E_STATE;
    }
    if (!rr_sph_finite(sample)) {
        return RR_E_NONFINITE;
    }
    if (!rr_time_ok(t)) {
        return RR_E_ARG;
    }
    if (c->count > 0u && t < c->t_latest) {
        return RR_E_TIME;
    }
    if (p->trend && p->change_threshold > RR_C(0) && c->count > 0u) {
        (void)detect_change(c, a, p, sample, t);
    }
    slot = c->head;
    t_prev = c->t_latest;
    first = (c->count == 0u) || (c->n == 0u);

    a->r[slot] = sample->r;
    a->az[slot] = sample->az;
    a->el[slot] = sample->el;
    a->t[slot] = t;
    c->head = (slot + 1u == p->window) ? 0u : slot + 1u;
    if (c->n < p->window) {
        c->n++;
    }
    if (c->count < UINT32_MAX) {
        c->count++;
    }
    c->t_latest = t;

    /* Weights once per push (eq. 17). */
    wsum = (a->lw2 != NULL)
               ? weights_run(a->t, c->n, t, p->decay2, a->lw2, a->w, a->tau)
               : (rr_real)c->n;
    if (a->lw2 == NULL && a->tau != NULL) {
        for (i = 0; i < c->n; ++i) {
            a->tau[i] = rr_us_to_s(a->t[i] - t);
        }
    }
    if (p->adaptive) {
        adaptive_bandwidth(c, a, p);
    }
    g[0] = ks / c->h.r;
    g[1] = ks / c->h.az;
    g[2] = ks / c->h.el;
    if (p->adaptive) {
        scale_all(a, c->n, g);
    } else {
        a->zr[slot] = sample->r * g[0];
        a->zaz[slot] = sample->az * g[1];
        a->zel[slot] = sample->el * g[2];
    }

    if (first) {
        zx[0] = sample->r * g[0]; /* first sample: start on it */
        zx[1] = sample->az * g[1];
        zx[2] = sample->el * g[2];
        zc[0] = zc[1] = zc[2] = RR_C(0);
    } else {
        /* Warm start from the previous estimate, moved along its slope. */
        const rr_real dt = rr_us_to_s(t - t_prev);
        zx[0] = (c->x.r + c->slope.r * dt) * g[0];
        zx[1] = (c->x.az + c->slope.az * dt) * g[1];
        zx[2] = (c->x.el + c->slope.el * dt) * g[2];
        zc[0] = c->slope.r * g[0];
        zc[1] = c->slope.az * g[1];
        zc[2] = c->slope.el * g[2];
    }
    /* Least kernel mass near the warm start for it to be kept: a fraction of
     * the mass that Gaussian samples of the configured noise would put there,
     * prod_d (1 + sigma_d^2 / h_d^2)^(-1/2) of the window's weight. */
    {
        const rr_real q0 = p->noise.r / c->h.r, q1 = p->noise.az / c->h.az,
                      q2 = p->noise.el / c->h.el;
        const rr_real expected = RR_C(1) / RR_SQRT((RR_C(1) + q0 * q0) * (RR_C(1) + q1 * q1) *
                                                   (RR_C(1) + q2 * q2));
        min_s0 = RR_C(RR_MS_MIN_SUPPORT) * expected * wsum;
    }
    if (p->trend) {
        trend_fit fit;
        c->iterations = iterate_trend(c, a, p, g, min_s0, zx, zc, &se, &fit);
        c->slope.r = zc[0] / g[0];
        c->slope.az = zc[1] / g[1];
        c->slope.el = zc[2] / g[2];
        c->x.r = zx[0] / g[0];
        c->x.az = zx[1] / g[1];
        c->x.el = zx[2] / g[2];
        report_trend(c, p, &fit, se);
    } else {
        c->iterations = iterate_level(c, a, p, g, min_s0, zx, &se);
        c->x.r = zx[0] / g[0];
        c->x.az = zx[1] / g[1];
        c->x.el = zx[2] / g[2];
        c->value = c->x;
        c->std_error.r = p->noise.r * se;
        c->std_error.az = p->noise.az * se;
        c->std_error.el = p->noise.el * se;
    }
    c->quality = quality(c, a, p, wsum);
    if (!rr_sph_finite(&c->value) || !rr_sph_finite(&c->std_error) || !RR_FINITE(c->quality) ||
        !rr_sph_finite(&c->x) || !rr_sph_finite(&c->slope) || !rr_sph_positive(&c->h)) {
        /* Never RR_OK with an estimate that overflowed (a bandwidth far
         * below the noise, absurd samples): reset, count, report. */
        const uint32_t n = c->nonfinite_resets;
        rr_ms_core_reset(c, p);
        c->nonfinite_resets = rr_count_up(n);
        return RR_E_NONFINITE;
    }
    return RR_OK;
}

void rr_ms_core_get(const rr_ms_core *c, rr_estimate *out)
{
    out->value = c->value;
    out->std_error = c->std_error;
    out->quality = c->quality;
    out->count = c->count;
    out->window = c->n;
    out->iterations = c->iterations;
    out->t = c->t_latest;
}

void rr_ms_shift_time(rr_ms_core *c, const rr_ms_arrays *a, rr_time_us delta_us)
{
    uint32_t i;
    for (i = 0; i < c->n; ++i) {
        a->t[i] = rr_time_shift(a->t[i], delta_us);
    }
    c->t_latest = rr_time_shift(c->t_latest, delta_us);
}

rr_status rr_ms_core_check(const rr_ms_core *c, const rr_ms_view *a,
                           const rr_ms_params *p)
{
    uint32_t i;
    const rr_real ks = RR_C(RR_MS_KSCALE);
    rr_real g[3];
    if (c->magic != MS_MAGIC || p->window > a->cap || c->n > p->window ||
        c->head >= p->window || c->count < c->n ||
        (c->n < p->window && c->head != c->n) ||
        c->iterations > p->max_iterations || !rr_time_ok(c->t_latest) ||
        !rr_sph_finite(&c->x) || !rr_sph_finite(&c->slope) || !rr_sph_finite(&c->value) ||
        !rr_sph_positive(&c->h) ||
        !rr_sph_finite(&c->std_error) || !RR_FINITE(c->quality) ||
        c->quality < RR_C(0) || c->quality > RR_C(1)) {
        return RR_E_STATE;
    }
    if (!p->trend && (c->slope.r != RR_C(0) || c->slope.az != RR_C(0) ||
                      c->slope.el != RR_C(0))) {
        return RR_E_STATE;
    }
    if (!p->adaptive && (c->h.r != p->bandwidth.r || c->h.az != p->bandwidth.az ||
                         c->h.el != p->bandwidth.el)) {
        return RR_E_STATE;
    }
    g[0] = ks / c->h.r;
    g[1] = ks / c->h.az;
    g[2] = ks / c->h.el;
    for (i = 0; i < c->n; ++i) {
        /* The scaled copy must be the raw sample times g (same rounding). */
        if (!RR_FINITE(a->r[i]) || !RR_FINITE(a->az[i]) || !RR_FINITE(a->el[i]) ||
            a->t[i] > c->t_latest || !rr_time_ok(a->t[i]) || a->zr[i] != a->r[i] * g[0] ||
            a->zaz[i] != a->az[i] * g[1] || a->zel[i] != a->el[i] * g[2]) {
            return RR_E_STATE;
        }
    }
    return RR_OK;
}
