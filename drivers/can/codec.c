/*
 * radreg CAN codec: pack / unpack of every message of drivers/can/radreg.dbc.
 * OS-free: no stdio, no libm, no allocation. See include/radreg/can_codec.h.
 *
 * Every signal is described once, below, by its bit position, width,
 * signedness, raw range and scale (physical units of the C API per raw step:
 * metres, radians, or 1 for plain integers). The DBC is the source of those
 * numbers; tests/can/test_vectors.c checks them against cantools.
 */
#include "radreg/can_codec.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "codec_internal.h"

/* ---- Compile-time checks of the assumptions -------------------------------- */
RR_STATIC_ASSERT(RR_CAN_MAX_DLEN >= RR_CAN_PLOTFD_LEN, frame_holds_fd_plot);
RR_STATIC_ASSERT(RR_CAN_CLASSIC_MAX_DLEN == RR_CAN_CLASSIC_LEN, classic_len);
RR_STATIC_ASSERT(sizeof(double) == 8, double_is_binary64);
RR_STATIC_ASSERT(RR_CAN_RADARS == 8u, radar_id_is_3_bits);
RR_STATIC_ASSERT(RR_CAN_HB_PAGE_COUNT <= 16, hb_page_fits_4_bits);
RR_STATIC_ASSERT(RR_CAN_EST_MAX < 8u, estimator_fits_3_bits);
RR_STATIC_ASSERT(RR_CAN_BIAS_RESET < 4, bias_status_fits_2_bits);
RR_STATIC_ASSERT(RR_CAN_HB_STOPPING < 8, hb_state_fits_3_bits);
RR_STATIC_ASSERT(RR_CAN_KIND_COUNT == 9, kind_count);
RR_STATIC_ASSERT(RR_CAN_PLATFORM_PAGE_COUNT <= 16, platform_page_fits_4_bits);
RR_STATIC_ASSERT(-RR_CAN_E_IO == RR_CAN_STATUS_COUNT - 1, status_count);
RR_STATIC_ASSERT(RR_CAN_ID_HEARTBEAT <= RR_CAN_SFF_MASK, ids_are_standard);

/* Every literal goes through RR_CAN_C: in a float codec no double arithmetic
 * (software-emulated on a single-precision FPU) is left. */
#define RR_CAN_C(x) ((rr_can_real)(x))
#define RR_PI 3.14159265358979323846
#define RR_TWO_PI RR_CAN_C(2.0 * RR_PI) /* exact: doubling */
#define RR_HALF_PI RR_CAN_C(0.5 * RR_PI)
#define RR_RAD_PER_DEG (RR_PI / 180.0)

/* ---- Signal descriptors ------------------------------------------------------ */
typedef struct rr_sig {
    uint8_t start;   /* bit position of the LSB, little-endian (Intel) numbering */
    uint8_t len;     /* bits */
    uint8_t is_signed;
    int64_t raw_min; /* DBC min / scale */
    int64_t raw_max; /* DBC max / scale */
    rr_can_real scale; /* API units per raw step (1 for integer signals) */
} rr_sig;

/* PlotA (and bytes 0..7 of PlotFD) */
static const rr_sig SIG_COUNTER = {0, 4, 0, 0, 15, RR_CAN_C(1.0)};
static const rr_sig SIG_TRACK = {4, 12, 0, 0, 4095, RR_CAN_C(1.0)};
static const rr_sig SIG_TIMESTAMP = {16, 48, 0, 0, RR_CAN_TIMESTAMP_MAX, RR_CAN_C(1.0)};
/* PlotB; PlotFD has the same signals 64 bits further on (and no second counter) */
static const rr_sig SIG_RANGE = {4, 20, 0, 0, 1048575, RR_CAN_C(0.5)};
static const rr_sig SIG_AZIMUTH = {24, 16, 0, 0, 65535, RR_CAN_C(6.28318530717958647692 / 65536.0)};
static const rr_sig SIG_ELEVATION = {40, 16, 1, -30000, 30000, RR_CAN_C(0.003 * RR_RAD_PER_DEG)};
static const rr_sig SIG_QUALITY = {56, 8, 0, 0, 255, RR_CAN_C(1.0)};
#define RR_FD_B_OFFSET 64u
/* Bias_R<n> */
static const rr_sig SIG_BIAS_PAGE = {0, 2, 0, 0, 1, RR_CAN_C(1.0)};
static const rr_sig SIG_BIAS_COUNTER = {2, 4, 0, 0, 15, RR_CAN_C(1.0)};
static const rr_sig SIG_BIAS_STATUS = {6, 2, 0, 0, 3, RR_CAN_C(1.0)};
static const rr_sig SIG_BIAS_RANGE = {8, 20, 1, -524288, 524287, RR_CAN_C(0.01)};
static const rr_sig SIG_BIAS_AZIMUTH = {28, 18, 1, -131072, 131071, RR_CAN_C(0.0001 * RR_RAD_PER_DEG)};
static const rr_sig SIG_BIAS_ELEVATION = {46, 18, 1, -131072, 131071, RR_CAN_C(0.0001 * RR_RAD_PER_DEG)};
static const rr_sig SIG_BIAS_ESTIMATOR = {8, 3, 0, 0, RR_CAN_EST_MAX, RR_CAN_C(1.0)};
static const rr_sig SIG_BIAS_QUALITY = {11, 10, 0, 0, 1000, RR_CAN_C(0.001)};
static const rr_sig SIG_BIAS_SAMPLES = {32, 32, 0, 0, 0xFFFFFFFFll, RR_CAN_C(1.0)};
/* Platform_R<n>: page, counter, status, then one (value, standard error) pair
 * per page, each of 24 bits */
static const rr_sig SIG_PL_PAGE = {0, 4, 0, 0, RR_CAN_PLATFORM_PAGE_COUNT - 1, RR_CAN_C(1.0)};
static const rr_sig SIG_PL_COUNTER = {4, 4, 0, 0, 15, RR_CAN_C(1.0)};
static const rr_sig SIG_PL_STATUS = {8, 2, 0, 0, 3, RR_CAN_C(1.0)};
static const rr_sig SIG_PL_VALUE[RR_CAN_PLATFORM_PAGE_COUNT] = {
    {16, 24, 1, -8388608, 8388607, RR_CAN_C(0.01)},
    {16, 24, 1, -8388608, 8388607, RR_CAN_C(0.01)},
    {16, 24, 1, -8388608, 8388607, RR_CAN_C(0.01)},
    {16, 24, 1, -8388608, 8388607, RR_CAN_C(1e-5 * RR_RAD_PER_DEG)},
    {16, 24, 1, -8388608, 8388607, RR_CAN_C(1e-5 * RR_RAD_PER_DEG)},
    {16, 24, 1, -8388608, 8388607, RR_CAN_C(1e-4)}};
static const rr_sig SIG_PL_SE[RR_CAN_PLATFORM_PAGE_COUNT] = {
    {40, 24, 0, 0, 16777215, RR_CAN_C(0.01)},
    {40, 24, 0, 0, 16777215, RR_CAN_C(0.01)},
    {40, 24, 0, 0, 16777215, RR_CAN_C(0.01)},
    {40, 24, 0, 0, 16777215, RR_CAN_C(1e-5 * RR_RAD_PER_DEG)},
    {40, 24, 0, 0, 16777215, RR_CAN_C(1e-5 * RR_RAD_PER_DEG)},
    {40, 24, 0, 0, 16777215, RR_CAN_C(1e-4)}};
/* Heartbeat */
static const rr_sig SIG_HB_PAGE = {0, 4, 0, 0, RR_CAN_HB_PAGE_COUNT - 1, RR_CAN_C(1.0)};
static const rr_sig SIG_HB_STATE = {4, 3, 0, 0, RR_CAN_HB_STOPPING, RR_CAN_C(1.0)};
static const rr_sig SIG_HB_SEQUENCE = {8, 24, 0, 0, RR_CAN_HB_SEQUENCE_MAX, RR_CAN_C(1.0)};
static const rr_sig SIG_HB_VERSION = {32, 8, 0, 0, 255, RR_CAN_C(1.0)};
static const rr_sig SIG_HB_MAIN_RADAR = {40, 3, 0, 0, 7, RR_CAN_C(1.0)};
static const rr_sig SIG_HB_COUNT = {32, 32, 0, 0, 0xFFFFFFFFll, RR_CAN_C(1.0)};

/* ---- Message table ------------------------------------------------------------ */
typedef struct rr_msg_info {
    uint32_t base_id;
    uint8_t len;
    uint8_t is_fd;
    uint8_t per_radar;
    const char *name;
} rr_msg_info;

static const rr_msg_info MSGS[RR_CAN_KIND_COUNT] = {
    {RR_CAN_ID_PLOT_A, RR_CAN_CLASSIC_LEN, 0, 1, "PlotA"},
    {RR_CAN_ID_PLOT_B, RR_CAN_CLASSIC_LEN, 0, 1, "PlotB"},
    {RR_CAN_ID_PLOT_FD, RR_CAN_PLOTFD_LEN, 1, 1, "PlotFD"},
    {RR_CAN_ID_CORR_PLOT_A, RR_CAN_CLASSIC_LEN, 0, 1, "CorrPlotA"},
    {RR_CAN_ID_CORR_PLOT_B, RR_CAN_CLASSIC_LEN, 0, 1, "CorrPlotB"},
    {RR_CAN_ID_CORR_PLOT_FD, RR_CAN_PLOTFD_LEN, 1, 1, "CorrPlotFD"},
    {RR_CAN_ID_BIAS, RR_CAN_CLASSIC_LEN, 0, 1, "Bias"},
    {RR_CAN_ID_HEARTBEAT, RR_CAN_CLASSIC_LEN, 0, 0, "Heartbeat"},
    {RR_CAN_ID_PLATFORM, RR_CAN_CLASSIC_LEN, 0, 1, "Platform"},
};

/* ---- Bit access (little-endian / Intel bit numbering, as in the DBC) ----------- */
/* A byte at a time (at most 9 steps for a 64-bit signal): the assembler
 * decodes every received frame, on a microcontroller too. */
static uint64_t get_bits(const uint8_t *d, unsigned start, unsigned len)
{
    uint64_t v = 0;
    unsigned got = 0, bit = start;
    while (got < len) {
        const unsigned off = bit & 7u;
        const unsigned take = (8u - off < len - got) ? 8u - off : len - got;
        const unsigned chunk = ((unsigned)d[bit >> 3] >> off) & ((1u << take) - 1u);
        v |= (uint64_t)chunk << got;
        got += take;
        bit += take;
    }
    return v;
}

static void put_bits(uint8_t *d, unsigned start, unsigned len, uint64_t v)
{
    unsigned done = 0, bit = start;
    while (done < len) {
        const unsigned off = bit & 7u;
        const unsigned take = (8u - off < len - done) ? 8u - off : len - done;
        const unsigned mask = ((1u << take) - 1u) << off;
        const unsigned bits = ((unsigned)(v >> done) << off) & mask;
        d[bit >> 3] = (uint8_t)(((unsigned)d[bit >> 3] & ~mask) | bits);
        done += take;
        bit += take;
    }
}

/* Raw value of a signal, sign-extended; `offset` shifts the whole signal. */
static int64_t get_raw(const uint8_t *d, const rr_sig *s, unsigned offset)
{
    uint64_t u = get_bits(d, s->start + offset, s->len);
    if (s->is_signed && s->len < 64u && ((u >> (s->len - 1u)) & 1u)) {
        /* two's complement: value = u - 2^len, computed without overflow */
        return -(int64_t)((~u & ((UINT64_C(1) << s->len) - 1u)) + 1u);
    }
    return (int64_t)u;
}

static int get_int(const uint8_t *d, const rr_sig *s, unsigned offset, int64_t *raw)
{
    int64_t r = get_raw(d, s, offset);
    if (r < s->raw_min || r > s->raw_max) {
        return RR_CAN_E_RANGE;
    }
    *raw = r;
    return RR_CAN_OK;
}

static int put_int(uint8_t *d, const rr_sig *s, unsigned offset, int64_t raw)
{
    if (raw < s->raw_min || raw > s->raw_max) {
        return RR_CAN_E_RANGE;
    }
    put_bits(d, s->start + offset, s->len, (uint64_t)raw); /* modulo 2^64: two's complement */
    return RR_CAN_OK;
}

static rr_can_real quant_tol(int64_t bound)
{
#if RR_CAN_REAL_IS_FLOAT
    rr_can_real b = (rr_can_real)(bound < 0 ? -bound : bound);
    return RR_CAN_C(1e-6) + b * RR_CAN_C(1.1920929e-7); /* 2^-23 */
#else
    (void)bound;
    return RR_CAN_C(1e-6);
#endif
}

static int quantise(rr_can_real x, int64_t raw_min, int64_t raw_max, int64_t *raw)
{
    int64_t t;
    rr_can_real f;
    if (!isfinite(x)) {
        return RR_CAN_E_NONFINITE;
    }
    /* cantools' tolerance: 1e-6 of a resolution step beyond min / max. A
     * float codec adds 1.5 ulp of the bound, the rounding of x = value /
     * step itself (RR_CAN_QUANT_TOL). */
    if (x < (rr_can_real)raw_min - quant_tol(raw_min) ||
        x > (rr_can_real)raw_max + quant_tol(raw_max)) {
        return RR_CAN_E_RANGE;
    }
    /* The cast and the fraction are exact: in double |x| < 2^53 here (raw
     * ranges are at most 48 bits); in float every physical signal's raw range
     * is at most 20 bits, and a float of 2^23 or more has no fraction.
     * Round half to even, as cantools (Python round()). */
#if RR_CAN_REAL_IS_FLOAT
    /* through int32_t: a hardware conversion (|x| < 2^21 here), where a
     * float -> int64_t conversion calls libgcc's, which works in double */
    t = (int64_t)(int32_t)x;
#else
    t = (int64_t)x;
#endif
    f = x - (rr_can_real)t;
    if (f > RR_CAN_C(0.5) || (f == RR_CAN_C(0.5) && t % 2 != 0)) {
        t++;
    } else if (f < RR_CAN_C(-0.5) || (f == RR_CAN_C(-0.5) && t % 2 != 0)) {
        t--;
    }
    if (t < raw_min) { /* x within the tolerance below min */
        t = raw_min;
    } else if (t > raw_max) {
        t = raw_max;
    }
    *raw = t;
    return RR_CAN_OK;
}

static int put_phys(uint8_t *d, const rr_sig *s, unsigned offset, rr_can_real v)
{
    int64_t raw = 0;
    int st = quantise(v / s->scale, s->raw_min, s->raw_max, &raw);
    if (st != RR_CAN_OK) {
        return st;
    }
    return put_int(d, s, offset, raw);
}

static int get_phys(const uint8_t *d, const rr_sig *s, unsigned offset, rr_can_real *v)
{
    int64_t raw = 0;
    int st = get_int(d, s, offset, &raw);
    if (st != RR_CAN_OK) {
        return st;
    }
    *v = (rr_can_real)raw * s->scale;
    /* +-90 degrees is valid, but 30000 * (0.003 degree in radians) rounds to
     * just beyond pi/2, where the core rejects the plot: the ends of the
     * elevation range are exactly +-pi/2. */
    if (s == &SIG_ELEVATION && (raw == s->raw_max || raw == s->raw_min)) {
        *v = raw > 0 ? RR_HALF_PI : -RR_HALF_PI;
    }
    return RR_CAN_OK;
}

/* Azimuth is periodic: [0, 2*pi) is accepted, a value rounding to 2*pi is 0. */
static int put_azimuth(uint8_t *d, unsigned offset, rr_can_real az)
{
    int64_t raw = 0;
    int st;
    if (!isfinite(az)) {
        return RR_CAN_E_NONFINITE;
    }
    if (az < RR_CAN_C(0) || az >= RR_TWO_PI) {
        return RR_CAN_E_RANGE;
    }
    st = quantise(az / SIG_AZIMUTH.scale, 0, 65536, &raw);
    if (st != RR_CAN_OK) {
        return st;
    }
    if (raw == 65536) {
        raw = 0;
    }
    return put_int(d, &SIG_AZIMUTH, offset, raw);
}

/* ---- Frame checks -------------------------------------------------------------- */
static int valid_kind(int kind)
{
    return kind >= 0 && kind < RR_CAN_KIND_COUNT;
}

int rr_can_classify(const rr_can_frame *f, uint8_t *radar)
{
    int k;
    if (f == NULL) {
        return RR_CAN_E_ARG;
    }
    if (f->flags & RR_CAN_FLAG_ERR) {
        return RR_CAN_E_FLAGS;
    }
    if ((f->flags & RR_CAN_FLAG_EFF) || f->id > RR_CAN_SFF_MASK) {
        return RR_CAN_E_ID;
    }
    for (k = 0; k < RR_CAN_KIND_COUNT; k++) {
        const rr_msg_info *m = &MSGS[k];
        uint32_t span = m->per_radar ? RR_CAN_RADARS : 1u;
        if (f->id >= m->base_id && f->id < m->base_id + span) {
            if (radar != NULL) {
                *radar = (uint8_t)(f->id - m->base_id);
            }
            return k;
        }
    }
    return RR_CAN_E_ID;
}

const char *rr_can_kind_name(int kind)
{
    return valid_kind(kind) ? MSGS[kind].name : "?";
}

int32_t rr_can_msg_id(int kind, unsigned radar)
{
    if (!valid_kind(kind) || radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    return (int32_t)(MSGS[kind].base_id + (MSGS[kind].per_radar ? radar : 0u));
}

int rr_can_msg_len(int kind)
{
    return valid_kind(kind) ? (int)MSGS[kind].len : RR_CAN_E_ARG;
}

/* The checks every unpack makes before looking at the payload (order as documented). */
/* Flags and length of a frame already known to be of `kind`. */
static int check_format(const rr_can_frame *f, int kind)
{
    const rr_msg_info *m = &MSGS[kind];
    const uint8_t known = RR_CAN_FLAG_EFF | RR_CAN_FLAG_RTR | RR_CAN_FLAG_ERR | RR_CAN_FLAG_FD |
                          RR_CAN_FLAG_BRS | RR_CAN_FLAG_ESI;
    if ((f->flags & ~known) || (f->flags & RR_CAN_FLAG_RTR)) {
        return RR_CAN_E_FLAGS;
    }
    if (m->is_fd) {
        if (!(f->flags & RR_CAN_FLAG_FD)) {
            return RR_CAN_E_FLAGS;
        }
    } else if (f->flags & (RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS | RR_CAN_FLAG_ESI)) {
        return RR_CAN_E_FLAGS;
    }
    if (f->len != m->len) {
        return RR_CAN_E_DLC;
    }
    return RR_CAN_OK;
}

static int check_frame(const rr_can_frame *f, int kind, uint8_t *radar)
{
    uint8_t r = 0;
    int k = rr_can_classify(f, &r);
    if (k < 0) {
        return k;
    }
    if (k != kind) {
        return RR_CAN_E_ID;
    }
    k = check_format(f, kind);
    if (k != RR_CAN_OK) {
        return k;
    }
    *radar = r;
    return RR_CAN_OK;
}

static void frame_init(rr_can_frame *f, int kind, uint8_t radar)
{
    const rr_msg_info *m = &MSGS[kind];
    memset(f, 0, sizeof(*f));
    f->id = m->base_id + (m->per_radar ? radar : 0u);
    f->len = m->len;
    f->flags = m->is_fd ? (uint8_t)(RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS) : 0u;
}

/* ---- Plots ------------------------------------------------------------------------ */
static int pack_a_signals(uint8_t *d, uint8_t counter, uint16_t track, int64_t ts)
{
    int st = put_int(d, &SIG_COUNTER, 0, counter);
    if (st == RR_CAN_OK) {
        st = put_int(d, &SIG_TRACK, 0, track);
    }
    if (st == RR_CAN_OK) {
        st = put_int(d, &SIG_TIMESTAMP, 0, ts);
    }
    return st;
}

static int pack_b_signals(uint8_t *d, unsigned off, rr_can_real r, rr_can_real az,
                          rr_can_real el, uint8_t q)
{
    int st = put_phys(d, &SIG_RANGE, off, r);
    if (st == RR_CAN_OK) {
        st = put_azimuth(d, off, az);
    }
    if (st == RR_CAN_OK) {
        st = put_phys(d, &SIG_ELEVATION, off, el);
    }
    if (st == RR_CAN_OK) {
        st = put_int(d, &SIG_QUALITY, off, q);
    }
    return st;
}

static int unpack_a_signals(const uint8_t *d, uint8_t *counter, uint16_t *track, int64_t *ts)
{
    /* every raw value of these signals is in range */
    *counter = (uint8_t)get_raw(d, &SIG_COUNTER, 0);
    *track = (uint16_t)get_raw(d, &SIG_TRACK, 0);
    *ts = get_raw(d, &SIG_TIMESTAMP, 0);
    return RR_CAN_OK;
}

static int unpack_b_signals(const uint8_t *d, unsigned off, rr_can_real *r, rr_can_real *az,
                            rr_can_real *el, uint8_t *q)
{
    int st = get_phys(d, &SIG_RANGE, off, r);
    if (st == RR_CAN_OK) {
        st = get_phys(d, &SIG_AZIMUTH, off, az);
    }
    if (st == RR_CAN_OK) {
        st = get_phys(d, &SIG_ELEVATION, off, el);
    }
    if (st == RR_CAN_OK) {
        *q = (uint8_t)get_raw(d, &SIG_QUALITY, off);
    }
    return st;
}

static int plot_a_pack(int kind, const rr_can_plot_a *src, rr_can_frame *dst)
{
    rr_can_frame f;
    int st;
    if (src == NULL || dst == NULL || src->radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    frame_init(&f, kind, src->radar);
    st = pack_a_signals(f.data, src->counter, src->track, src->timestamp_us);
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = f;
    return (int)f.len;
}

static int plot_a_unpack(int kind, const rr_can_frame *src, rr_can_plot_a *dst)
{
    rr_can_plot_a p;
    int st;
    if (src == NULL || dst == NULL) {
        return RR_CAN_E_ARG;
    }
    st = check_frame(src, kind, &p.radar);
    if (st != RR_CAN_OK) {
        return st;
    }
    st = unpack_a_signals(src->data, &p.counter, &p.track, &p.timestamp_us);
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = p;
    return (int)src->len;
}

static int plot_b_pack(int kind, const rr_can_plot_b *src, rr_can_frame *dst)
{
    rr_can_frame f;
    int st;
    if (src == NULL || dst == NULL || src->radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    frame_init(&f, kind, src->radar);
    st = put_int(f.data, &SIG_COUNTER, 0, src->counter);
    if (st == RR_CAN_OK) {
        st = pack_b_signals(f.data, 0, src->range_m, src->azimuth_rad, src->elevation_rad,
                            src->quality);
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = f;
    return (int)f.len;
}

static int plot_b_unpack(int kind, const rr_can_frame *src, rr_can_plot_b *dst)
{
    rr_can_plot_b p;
    int st;
    if (src == NULL || dst == NULL) {
        return RR_CAN_E_ARG;
    }
    st = check_frame(src, kind, &p.radar);
    if (st != RR_CAN_OK) {
        return st;
    }
    p.counter = (uint8_t)get_raw(src->data, &SIG_COUNTER, 0);
    st = unpack_b_signals(src->data, 0, &p.range_m, &p.azimuth_rad, &p.elevation_rad, &p.quality);
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = p;
    return (int)src->len;
}

static int plot_fd_pack(int kind, const rr_can_plot *src, rr_can_frame *dst)
{
    rr_can_frame f;
    int st;
    if (src == NULL || dst == NULL || src->radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    frame_init(&f, kind, src->radar);
    st = pack_a_signals(f.data, src->counter, src->track, src->timestamp_us);
    if (st == RR_CAN_OK) {
        st = pack_b_signals(f.data, RR_FD_B_OFFSET, src->range_m, src->azimuth_rad,
                            src->elevation_rad, src->quality);
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = f;
    return (int)f.len;
}

static int plot_fd_unpack(int kind, const rr_can_frame *src, rr_can_plot *dst)
{
    rr_can_plot p;
    int st;
    if (src == NULL || dst == NULL) {
        return RR_CAN_E_ARG;
    }
    st = check_frame(src, kind, &p.radar);
    if (st != RR_CAN_OK) {
        return st;
    }
    st = unpack_a_signals(src->data, &p.counter, &p.track, &p.timestamp_us);
    if (st == RR_CAN_OK) {
        st = unpack_b_signals(src->data, RR_FD_B_OFFSET, &p.range_m, &p.azimuth_rad,
                              &p.elevation_rad, &p.quality);
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = p;
    return (int)src->len;
}

int rr_can_plot_a_pack(const rr_can_plot_a *src, rr_can_frame *dst)
{
    return plot_a_pack(RR_CAN_KIND_PLOT_A, src, dst);
}
int rr_can_plot_a_unpack(const rr_can_frame *src, rr_can_plot_a *dst)
{
    return plot_a_unpack(RR_CAN_KIND_PLOT_A, src, dst);
}
int rr_can_plot_b_pack(const rr_can_plot_b *src, rr_can_frame *dst)
{
    return plot_b_pack(RR_CAN_KIND_PLOT_B, src, dst);
}
int rr_can_plot_b_unpack(const rr_can_frame *src, rr_can_plot_b *dst)
{
    return plot_b_unpack(RR_CAN_KIND_PLOT_B, src, dst);
}
int rr_can_plot_fd_pack(const rr_can_plot *src, rr_can_frame *dst)
{
    return plot_fd_pack(RR_CAN_KIND_PLOT_FD, src, dst);
}
int rr_can_plot_fd_unpack(const rr_can_frame *src, rr_can_plot *dst)
{
    return plot_fd_unpack(RR_CAN_KIND_PLOT_FD, src, dst);
}
int rr_can_corrplot_a_pack(const rr_can_plot_a *src, rr_can_frame *dst)
{
    return plot_a_pack(RR_CAN_KIND_CORR_PLOT_A, src, dst);
}
int rr_can_corrplot_a_unpack(const rr_can_frame *src, rr_can_plot_a *dst)
{
    return plot_a_unpack(RR_CAN_KIND_CORR_PLOT_A, src, dst);
}
int rr_can_corrplot_b_pack(const rr_can_plot_b *src, rr_can_frame *dst)
{
    return plot_b_pack(RR_CAN_KIND_CORR_PLOT_B, src, dst);
}
int rr_can_corrplot_b_unpack(const rr_can_frame *src, rr_can_plot_b *dst)
{
    return plot_b_unpack(RR_CAN_KIND_CORR_PLOT_B, src, dst);
}
int rr_can_corrplot_fd_pack(const rr_can_plot *src, rr_can_frame *dst)
{
    return plot_fd_pack(RR_CAN_KIND_CORR_PLOT_FD, src, dst);
}
int rr_can_corrplot_fd_unpack(const rr_can_frame *src, rr_can_plot *dst)
{
    return plot_fd_unpack(RR_CAN_KIND_CORR_PLOT_FD, src, dst);
}

int rr_can_plot_pack_parts(const rr_can_plot *src, int stream, rr_can_frame *a, rr_can_frame *b)
{
    rr_can_plot_a pa;
    rr_can_plot_b pb;
    rr_can_frame fa, fb;
    int st;
    if (src == NULL || a == NULL || b == NULL || a == b ||
        (stream != RR_CAN_STREAM_PLOT && stream != RR_CAN_STREAM_CORR)) {
        return RR_CAN_E_ARG;
    }
    pa.radar = src->radar;
    pa.counter = src->counter;
    pa.track = src->track;
    pa.timestamp_us = src->timestamp_us;
    pb.radar = src->radar;
    pb.counter = src->counter;
    pb.range_m = src->range_m;
    pb.azimuth_rad = src->azimuth_rad;
    pb.elevation_rad = src->elevation_rad;
    pb.quality = src->quality;
    st = plot_a_pack(stream == RR_CAN_STREAM_PLOT ? RR_CAN_KIND_PLOT_A : RR_CAN_KIND_CORR_PLOT_A,
                     &pa, &fa);
    if (st < 0) {
        return st;
    }
    st = plot_b_pack(stream == RR_CAN_STREAM_PLOT ? RR_CAN_KIND_PLOT_B : RR_CAN_KIND_CORR_PLOT_B,
                     &pb, &fb);
    if (st < 0) {
        return st;
    }
    *a = fa;
    *b = fb;
    return st;
}

/* ---- Bias ------------------------------------------------------------------------- */
int rr_can_bias_pack(const rr_can_bias *src, rr_can_frame *dst)
{
    rr_can_frame f;
    int st;
    if (src == NULL || dst == NULL || src->radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    if (src->page > RR_CAN_BIAS_PAGE_STATISTICS) {
        return RR_CAN_E_MUX;
    }
    frame_init(&f, RR_CAN_KIND_BIAS, src->radar);
    st = put_int(f.data, &SIG_BIAS_PAGE, 0, src->page);
    if (st == RR_CAN_OK) {
        st = put_int(f.data, &SIG_BIAS_COUNTER, 0, src->counter);
    }
    if (st == RR_CAN_OK) {
        st = put_int(f.data, &SIG_BIAS_STATUS, 0, src->status);
    }
    if (src->page == RR_CAN_BIAS_PAGE_ESTIMATE) {
        if (st == RR_CAN_OK) {
            st = put_phys(f.data, &SIG_BIAS_RANGE, 0, src->bias_range_m);
        }
        if (st == RR_CAN_OK) {
            st = put_phys(f.data, &SIG_BIAS_AZIMUTH, 0, src->bias_azimuth_rad);
        }
        if (st == RR_CAN_OK) {
            st = put_phys(f.data, &SIG_BIAS_ELEVATION, 0, src->bias_elevation_rad);
        }
    } else {
        if (st == RR_CAN_OK) {
            st = put_int(f.data, &SIG_BIAS_ESTIMATOR, 0, src->estimator);
        }
        if (st == RR_CAN_OK) {
            st = put_phys(f.data, &SIG_BIAS_QUALITY, 0, src->quality);
        }
        if (st == RR_CAN_OK) {
            st = put_int(f.data, &SIG_BIAS_SAMPLES, 0, src->samples);
        }
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = f;
    return (int)f.len;
}

int rr_can_bias_unpack(const rr_can_frame *src, rr_can_bias *dst)
{
    rr_can_bias b;
    int64_t raw = 0;
    int st;
    if (src == NULL || dst == NULL) {
        return RR_CAN_E_ARG;
    }
    memset(&b, 0, sizeof(b));
    st = check_frame(src, RR_CAN_KIND_BIAS, &b.radar);
    if (st != RR_CAN_OK) {
        return st;
    }
    if (get_int(src->data, &SIG_BIAS_PAGE, 0, &raw) != RR_CAN_OK) {
        return RR_CAN_E_MUX;
    }
    b.page = (uint8_t)raw;
    b.counter = (uint8_t)get_raw(src->data, &SIG_BIAS_COUNTER, 0);
    b.status = (uint8_t)get_raw(src->data, &SIG_BIAS_STATUS, 0);
    if (b.page == RR_CAN_BIAS_PAGE_ESTIMATE) {
        st = get_phys(src->data, &SIG_BIAS_RANGE, 0, &b.bias_range_m);
        if (st == RR_CAN_OK) {
            st = get_phys(src->data, &SIG_BIAS_AZIMUTH, 0, &b.bias_azimuth_rad);
        }
        if (st == RR_CAN_OK) {
            st = get_phys(src->data, &SIG_BIAS_ELEVATION, 0, &b.bias_elevation_rad);
        }
    } else {
        st = get_int(src->data, &SIG_BIAS_ESTIMATOR, 0, &raw);
        if (st == RR_CAN_OK) {
            b.estimator = (uint8_t)raw;
            st = get_phys(src->data, &SIG_BIAS_QUALITY, 0, &b.quality);
        }
        if (st == RR_CAN_OK) {
            b.samples = (uint32_t)get_raw(src->data, &SIG_BIAS_SAMPLES, 0);
        }
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = b;
    return (int)src->len;
}

/* ---- Platform ----------------------------------------------------------------------- */
int rr_can_platform_pack(const rr_can_platform *src, rr_can_frame *dst)
{
    rr_can_frame f;
    int st;
    if (src == NULL || dst == NULL || src->radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    if (src->page >= RR_CAN_PLATFORM_PAGE_COUNT) {
        return RR_CAN_E_MUX;
    }
    frame_init(&f, RR_CAN_KIND_PLATFORM, src->radar);
    st = put_int(f.data, &SIG_PL_PAGE, 0, src->page);
    if (st == RR_CAN_OK) {
        st = put_int(f.data, &SIG_PL_COUNTER, 0, src->counter);
    }
    if (st == RR_CAN_OK) {
        st = put_int(f.data, &SIG_PL_STATUS, 0, src->status);
    }
    if (st == RR_CAN_OK) {
        st = put_phys(f.data, &SIG_PL_VALUE[src->page], 0, src->value);
    }
    if (st == RR_CAN_OK) {
        st = put_phys(f.data, &SIG_PL_SE[src->page], 0, src->std_error);
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = f;
    return (int)f.len;
}

int rr_can_platform_unpack(const rr_can_frame *src, rr_can_platform *dst)
{
    rr_can_platform p;
    int64_t raw = 0;
    int st;
    if (src == NULL || dst == NULL) {
        return RR_CAN_E_ARG;
    }
    memset(&p, 0, sizeof(p));
    st = check_frame(src, RR_CAN_KIND_PLATFORM, &p.radar);
    if (st != RR_CAN_OK) {
        return st;
    }
    if (get_int(src->data, &SIG_PL_PAGE, 0, &raw) != RR_CAN_OK) {
        return RR_CAN_E_MUX;
    }
    p.page = (uint8_t)raw;
    p.counter = (uint8_t)get_raw(src->data, &SIG_PL_COUNTER, 0);
    p.status = (uint8_t)get_raw(src->data, &SIG_PL_STATUS, 0);
    st = get_phys(src->data, &SIG_PL_VALUE[p.page], 0, &p.value);
    if (st == RR_CAN_OK) {
        st = get_phys(src->data, &SIG_PL_SE[p.page], 0, &p.std_error);
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = p;
    return (int)src->len;
}

/* ---- Heartbeat ---------------------------------------------------------------------- */
int rr_can_heartbeat_pack(const rr_can_heartbeat *src, rr_can_frame *dst)
{
    rr_can_frame f;
    int st;
    if (src == NULL || dst == NULL) {
        return RR_CAN_E_ARG;
    }
    if (src->page >= RR_CAN_HB_PAGE_COUNT) {
        return RR_CAN_E_MUX;
    }
    frame_init(&f, RR_CAN_KIND_HEARTBEAT, 0);
    st = put_int(f.data, &SIG_HB_PAGE, 0, src->page);
    if (st == RR_CAN_OK) {
        st = put_int(f.data, &SIG_HB_STATE, 0, src->state);
    }
    if (st == RR_CAN_OK) {
        st = put_int(f.data, &SIG_HB_SEQUENCE, 0, src->sequence);
    }
    if (src->page == RR_CAN_HB_INFO) {
        if (st == RR_CAN_OK) {
            st = put_int(f.data, &SIG_HB_VERSION, 0, src->protocol_version);
        }
        if (st == RR_CAN_OK) {
            st = put_int(f.data, &SIG_HB_MAIN_RADAR, 0, src->main_radar);
        }
    } else if (st == RR_CAN_OK) {
        st = put_int(f.data, &SIG_HB_COUNT, 0, src->count);
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = f;
    return (int)f.len;
}

int rr_can_heartbeat_unpack(const rr_can_frame *src, rr_can_heartbeat *dst)
{
    rr_can_heartbeat h;
    int64_t raw = 0;
    uint8_t radar = 0;
    int st;
    if (src == NULL || dst == NULL) {
        return RR_CAN_E_ARG;
    }
    memset(&h, 0, sizeof(h));
    st = check_frame(src, RR_CAN_KIND_HEARTBEAT, &radar);
    if (st != RR_CAN_OK) {
        return st;
    }
    if (get_int(src->data, &SIG_HB_PAGE, 0, &raw) != RR_CAN_OK) {
        return RR_CAN_E_MUX;
    }
    h.page = (uint8_t)raw;
    st = get_int(src->data, &SIG_HB_STATE, 0, &raw);
    if (st != RR_CAN_OK) {
        return st;
    }
    h.state = (uint8_t)raw;
    h.sequence = (uint32_t)get_raw(src->data, &SIG_HB_SEQUENCE, 0);
    if (h.page == RR_CAN_HB_INFO) {
        h.protocol_version = (uint8_t)get_raw(src->data, &SIG_HB_VERSION, 0);
        h.main_radar = (uint8_t)get_raw(src->data, &SIG_HB_MAIN_RADAR, 0);
    } else {
        h.count = (uint32_t)get_raw(src->data, &SIG_HB_COUNT, 0);
    }
    *dst = h;
    return (int)src->len;
}

/* ---- Status strings --------------------------------------------------------------- */
static const char *const STATUS_STR[RR_CAN_STATUS_COUNT] = {
    "ok",
    "bad argument",
    "wrong or unknown CAN id",
    "wrong payload length",
    "wrong frame format (FD/classic, RTR, error frame)",
    "signal out of range",
    "value is NaN or infinite",
    "undefined multiplexor value",
    "not a plot frame",
    "plot part B without part A",
    "plot part A replaced an incomplete one",
    "plot part counter mismatch",
    "duplicate plot part",
    "plot part B too late",
    "candump line syntax",
    "candump timestamp",
    "candump interface name",
    "candump CAN id",
    "candump data",
    "output buffer too small",
    "line too long",
    "I/O error",
};

const char *rr_can_status_str(int status)
{
    if (status > 0 || status <= -RR_CAN_STATUS_COUNT) {
        return "unknown status";
    }
    return STATUS_STR[-status];
}

/* ---- Additions: classified unpack, quantised bias -------------------------------- */

int rr_can_plot_unpack_classified(const rr_can_frame *f, int kind, uint8_t radar,
                                  rr_can_plot_a *a, rr_can_plot_b *b, rr_can_plot *p)
{
    int st;
    if (f == NULL || kind < RR_CAN_KIND_PLOT_A || kind > RR_CAN_KIND_CORR_PLOT_FD ||
        radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    st = check_format(f, kind);
    if (st != RR_CAN_OK) {
        return st;
    }
    switch (kind) {
    case RR_CAN_KIND_PLOT_A:
    case RR_CAN_KIND_CORR_PLOT_A:
        if (a == NULL) {
            return RR_CAN_E_ARG;
        }
        a->radar = radar;
        st = unpack_a_signals(f->data, &a->counter, &a->track, &a->timestamp_us);
        break;
    case RR_CAN_KIND_PLOT_B:
    case RR_CAN_KIND_CORR_PLOT_B: {
        rr_can_plot_b v;
        if (b == NULL) {
            return RR_CAN_E_ARG;
        }
        v.radar = radar;
        v.counter = (uint8_t)get_raw(f->data, &SIG_COUNTER, 0);
        st = unpack_b_signals(f->data, 0, &v.range_m, &v.azimuth_rad, &v.elevation_rad,
                              &v.quality);
        if (st == RR_CAN_OK) {
            *b = v;
        }
        break;
    }
    default: { /* PlotFD, CorrPlotFD */
        rr_can_plot v;
        if (p == NULL) {
            return RR_CAN_E_ARG;
        }
        v.radar = radar;
        st = unpack_a_signals(f->data, &v.counter, &v.track, &v.timestamp_us);
        if (st == RR_CAN_OK) {
            st = unpack_b_signals(f->data, RR_FD_B_OFFSET, &v.range_m, &v.azimuth_rad,
                                  &v.elevation_rad, &v.quality);
        }
        if (st == RR_CAN_OK) {
            *p = v;
        }
        break;
    }
    }
    return st == RR_CAN_OK ? (int)f->len : st;
}

/* One physical value as the bus carries it: quantised and scaled back. */
static int phys_on_bus(const rr_sig *s, rr_can_real v, rr_can_real *out)
{
    int64_t raw = 0;
    int st = quantise(v / s->scale, s->raw_min, s->raw_max, &raw);
    if (st == RR_CAN_OK) {
        *out = (rr_can_real)raw * s->scale;
    }
    return st;
}

int rr_can_bias_quantised(const rr_can_bias *src, rr_can_bias *dst)
{
    rr_can_bias q;
    int st = RR_CAN_OK;
    if (src == NULL || dst == NULL || src->radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    if (src->page > RR_CAN_BIAS_PAGE_STATISTICS) {
        return RR_CAN_E_MUX;
    }
    if (src->counter > SIG_BIAS_COUNTER.raw_max || src->status > SIG_BIAS_STATUS.raw_max) {
        return RR_CAN_E_RANGE;
    }
    memset(&q, 0, sizeof q);
    q.radar = src->radar;
    q.page = src->page;
    q.counter = src->counter;
    q.status = src->status;
    if (src->page == RR_CAN_BIAS_PAGE_ESTIMATE) {
        st = phys_on_bus(&SIG_BIAS_RANGE, src->bias_range_m, &q.bias_range_m);
        if (st == RR_CAN_OK) {
            st = phys_on_bus(&SIG_BIAS_AZIMUTH, src->bias_azimuth_rad, &q.bias_azimuth_rad);
        }
        if (st == RR_CAN_OK) {
            st = phys_on_bus(&SIG_BIAS_ELEVATION, src->bias_elevation_rad, &q.bias_elevation_rad);
        }
    } else {
        if (src->estimator > SIG_BIAS_ESTIMATOR.raw_max) {
            return RR_CAN_E_RANGE;
        }
        q.estimator = src->estimator;
        q.samples = src->samples;
        st = phys_on_bus(&SIG_BIAS_QUALITY, src->quality, &q.quality);
    }
    if (st != RR_CAN_OK) {
        return st;
    }
    *dst = q;
    return RR_CAN_OK;
}
