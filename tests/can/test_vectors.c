/*
 * Agreement of the C codec with cantools (the reference implementation of the
 * DBC). The vectors are written by tests/can/gen_vectors.py (ctest fixture
 * can_vectors); the path comes in the environment variable RADREG_CAN_VECTORS.
 *
 * For every OK vector: the C unpack of the cantools frame must give each
 * physical value within half a resolution step of the value given to cantools,
 * and the C pack of those values must give the very same bytes. For every
 * REJECT vector (a value cantools refuses), the C pack must fail.
 */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/can_codec.h"

#define PI 3.14159265358979323846
#define MAX_SIGS 16

typedef struct sigval {
    char name[32];
    double value; /* DBC units */
    double scale;
} sigval;

typedef struct vec {
    int ok;          /* 1: OK line, 0: REJECT line */
    char msg[32];
    uint32_t id;
    int fd;
    uint8_t data[64];
    unsigned len;
    sigval sig[MAX_SIGS];
    unsigned nsig;
} vec;

typedef union any_msg {
    rr_can_plot_a a;
    rr_can_plot_b b;
    rr_can_plot p;
    rr_can_bias bias;
    rr_can_heartbeat hb;
    rr_can_platform pl;
} any_msg;

static int hexval(int c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    return -1;
}

/* Parse one vector line; returns 1 on success, 0 for comments. Aborts the test
 * on a malformed line (the vector file is machine-written). */
static int parse_vec(char *line, vec *v)
{
    char *tok, *save = NULL;
    unsigned i;
    memset(v, 0, sizeof(*v));
    tok = strtok_r(line, " \n", &save);
    if (tok == NULL || tok[0] == '#') {
        return 0;
    }
    ck_assert(strcmp(tok, "OK") == 0 || strcmp(tok, "REJECT") == 0);
    v->ok = strcmp(tok, "OK") == 0;
    tok = strtok_r(NULL, " \n", &save);
    ck_assert_ptr_nonnull(tok);
    ck_assert_uint_lt(strlen(tok), sizeof(v->msg));
    strcpy(v->msg, tok);
    tok = strtok_r(NULL, " \n", &save);
    ck_assert_ptr_nonnull(tok);
    v->id = (uint32_t)strtoul(tok, NULL, 16);
    tok = strtok_r(NULL, " \n", &save);
    ck_assert_ptr_nonnull(tok);
    v->fd = tok[0] == 'F';
    tok = strtok_r(NULL, " \n", &save);
    ck_assert_ptr_nonnull(tok);
    if (v->ok) {
        size_t n = strlen(tok);
        ck_assert(n % 2 == 0 && n / 2 <= sizeof(v->data));
        for (i = 0; i < n / 2; i++) {
            int hi = hexval(tok[2 * i]), lo = hexval(tok[2 * i + 1]);
            ck_assert(hi >= 0 && lo >= 0);
            v->data[i] = (uint8_t)(hi * 16 + lo);
        }
        v->len = (unsigned)(n / 2);
    }
    while ((tok = strtok_r(NULL, " \n", &save)) != NULL) {
        char *eq = strchr(tok, '='), *colon = strrchr(tok, ':');
        ck_assert(eq != NULL && colon != NULL && colon > eq);
        ck_assert_uint_lt(v->nsig, MAX_SIGS);
        *eq = '\0';
        ck_assert_uint_lt(strlen(tok), sizeof(v->sig[0].name));
        strcpy(v->sig[v->nsig].name, tok);
        v->sig[v->nsig].value = strtod(eq + 1, NULL);
        v->sig[v->nsig].scale = strtod(colon + 1, NULL);
        v->nsig++;
    }
    return 1;
}

static int is_angle(const char *name)
{
    return strcmp(name, "Azimuth") == 0 || strcmp(name, "Elevation") == 0 ||
           strcmp(name, "BiasAzimuth") == 0 || strcmp(name, "BiasElevation") == 0 ||
           strcmp(name, "Pitch") == 0 || strcmp(name, "PitchStdErr") == 0 ||
           strcmp(name, "Roll") == 0 || strcmp(name, "RollStdErr") == 0;
}

/* Platform_R<n>: the page's value and standard error signals. */
static const char *const PL_VALUES[] = {"SiteX", "SiteY", "SiteZ", "Pitch", "Roll", "Clock"};

static int is_pl_value(const char *name)
{
    size_t i;
    for (i = 0; i < sizeof(PL_VALUES) / sizeof(PL_VALUES[0]); i++) {
        if (strcmp(name, PL_VALUES[i]) == 0) {
            return 1;
        }
    }
    return 0;
}

static int is_pl_std_error(const char *name)
{
    size_t i, n = strlen(name);
    char base[32];
    if (n < 7 || n - 6 >= sizeof(base) || strcmp(name + n - 6, "StdErr") != 0) {
        return 0;
    }
    for (i = 0; i + 6 < n; i++) {
        base[i] = name[i];
    }
    base[n - 6] = '\0';
    return is_pl_value(base);
}

static const char *const HB_COUNTERS[] = {"RxFrames",      "UnknownId", "WrongDlc",
                                          "OutOfRange",    "UnmatchedPart", "Duplicate",
                                          "TimeBackwards", "ErrorFrames", "KernelDrops",
                                          "TxDrops",       "ParseErrors", "TracksDropped",
                                          "Forced",        "CapacityEpisodes"};

static int is_hb_counter(const char *name)
{
    size_t i;
    for (i = 0; i < sizeof(HB_COUNTERS) / sizeof(HB_COUNTERS[0]); i++) {
        if (strcmp(name, HB_COUNTERS[i]) == 0) {
            return 1;
        }
    }
    return 0;
}

/* Integer value that fits [0, max]? */
static int fits(double x, double max)
{
    return x >= 0.0 && x <= max && floor(x) == x;
}

/* Store one signal (DBC units) into the struct of `kind`. Returns 1 if stored,
 * 0 if the value cannot be represented by the C field type at all. */
static int set_field(int kind, any_msg *m, const char *n, double x)
{
    double r = is_angle(n) ? x * PI / 180.0 : x;
    switch (kind) {
    case RR_CAN_KIND_PLOT_A:
    case RR_CAN_KIND_CORR_PLOT_A:
        if (strcmp(n, "Counter") == 0 && fits(x, 255)) {
            m->a.counter = (uint8_t)x;
        } else if (strcmp(n, "Track") == 0 && fits(x, 65535)) {
            m->a.track = (uint16_t)x;
        } else if (strcmp(n, "Timestamp") == 0 && floor(x) == x && fabs(x) < 9e18) {
            m->a.timestamp_us = (int64_t)x;
        } else {
            return 0;
        }
        return 1;
    case RR_CAN_KIND_PLOT_B:
    case RR_CAN_KIND_CORR_PLOT_B:
        if (strcmp(n, "Counter") == 0 && fits(x, 255)) {
            m->b.counter = (uint8_t)x;
        } else if (strcmp(n, "Quality") == 0 && fits(x, 255)) {
            m->b.quality = (uint8_t)x;
        } else if (strcmp(n, "Range") == 0) {
            m->b.range_m = r;
        } else if (strcmp(n, "Azimuth") == 0) {
            m->b.azimuth_rad = r;
        } else if (strcmp(n, "Elevation") == 0) {
            m->b.elevation_rad = r;
        } else {
            return 0;
        }
        return 1;
    case RR_CAN_KIND_PLOT_FD:
    case RR_CAN_KIND_CORR_PLOT_FD:
        if (strcmp(n, "Counter") == 0 && fits(x, 255)) {
            m->p.counter = (uint8_t)x;
        } else if (strcmp(n, "Track") == 0 && fits(x, 65535)) {
            m->p.track = (uint16_t)x;
        } else if (strcmp(n, "Timestamp") == 0 && floor(x) == x && fabs(x) < 9e18) {
            m->p.timestamp_us = (int64_t)x;
        } else if (strcmp(n, "Quality") == 0 && fits(x, 255)) {
            m->p.quality = (uint8_t)x;
        } else if (strcmp(n, "Range") == 0) {
            m->p.range_m = r;
        } else if (strcmp(n, "Azimuth") == 0) {
            m->p.azimuth_rad = r;
        } else if (strcmp(n, "Elevation") == 0) {
            m->p.elevation_rad = r;
        } else {
            return 0;
        }
        return 1;
    case RR_CAN_KIND_BIAS:
        if (strcmp(n, "Page") == 0 && fits(x, 255)) {
            m->bias.page = (uint8_t)x;
        } else if (strcmp(n, "Counter") == 0 && fits(x, 255)) {
            m->bias.counter = (uint8_t)x;
        } else if (strcmp(n, "Status") == 0 && fits(x, 255)) {
            m->bias.status = (uint8_t)x;
        } else if (strcmp(n, "Estimator") == 0 && fits(x, 255)) {
            m->bias.estimator = (uint8_t)x;
        } else if (strcmp(n, "Samples") == 0 && fits(x, 4294967295.0)) {
            m->bias.samples = (uint32_t)x;
        } else if (strcmp(n, "BiasRange") == 0) {
            m->bias.bias_range_m = r;
        } else if (strcmp(n, "BiasAzimuth") == 0) {
            m->bias.bias_azimuth_rad = r;
        } else if (strcmp(n, "BiasElevation") == 0) {
            m->bias.bias_elevation_rad = r;
        } else if (strcmp(n, "Quality") == 0) {
            m->bias.quality = r;
        } else {
            return 0;
        }
        return 1;
    case RR_CAN_KIND_HEARTBEAT:
        if (strcmp(n, "Page") == 0 && fits(x, 255)) {
            m->hb.page = (uint8_t)x;
        } else if (strcmp(n, "State") == 0 && fits(x, 255)) {
            m->hb.state = (uint8_t)x;
        } else if (strcmp(n, "Sequence") == 0 && fits(x, 4294967295.0)) {
            m->hb.sequence = (uint32_t)x;
        } else if (strcmp(n, "ProtocolVersion") == 0 && fits(x, 255)) {
            m->hb.protocol_version = (uint8_t)x;
        } else if (strcmp(n, "MainRadar") == 0 && fits(x, 255)) {
            m->hb.main_radar = (uint8_t)x;
        } else if (is_hb_counter(n) && fits(x, 4294967295.0)) {
            m->hb.count = (uint32_t)x;
        } else {
            return 0;
        }
        return 1;
    case RR_CAN_KIND_PLATFORM:
        if (strcmp(n, "Page") == 0 && fits(x, 255)) {
            m->pl.page = (uint8_t)x;
        } else if (strcmp(n, "Counter") == 0 && fits(x, 255)) {
            m->pl.counter = (uint8_t)x;
        } else if (strcmp(n, "ParamStatus") == 0 && fits(x, 255)) {
            m->pl.status = (uint8_t)x;
        } else if (is_pl_value(n)) {
            m->pl.value = r;
        } else if (is_pl_std_error(n)) {
            m->pl.std_error = r;
        } else {
            return 0;
        }
        return 1;
    default:
        return 0;
    }
}

/* One signal of an unpacked struct, in DBC units; aborts on an unknown name. */
static double get_field(int kind, const any_msg *m, const char *n)
{
    double x = NAN;
    switch (kind) {
    case RR_CAN_KIND_PLOT_A:
    case RR_CAN_KIND_CORR_PLOT_A:
        x = strcmp(n, "Counter") == 0     ? m->a.counter
            : strcmp(n, "Track") == 0     ? m->a.track
            : strcmp(n, "Timestamp") == 0 ? (double)m->a.timestamp_us
                                          : (double)NAN;
        break;
    case RR_CAN_KIND_PLOT_B:
    case RR_CAN_KIND_CORR_PLOT_B:
        x = strcmp(n, "Counter") == 0     ? m->b.counter
            : strcmp(n, "Quality") == 0   ? m->b.quality
            : strcmp(n, "Range") == 0     ? m->b.range_m
            : strcmp(n, "Azimuth") == 0   ? m->b.azimuth_rad
            : strcmp(n, "Elevation") == 0 ? m->b.elevation_rad
                                          : (double)NAN;
        break;
    case RR_CAN_KIND_PLOT_FD:
    case RR_CAN_KIND_CORR_PLOT_FD:
        x = strcmp(n, "Counter") == 0     ? m->p.counter
            : strcmp(n, "Track") == 0     ? m->p.track
            : strcmp(n, "Timestamp") == 0 ? (double)m->p.timestamp_us
            : strcmp(n, "Quality") == 0   ? m->p.quality
            : strcmp(n, "Range") == 0     ? m->p.range_m
            : strcmp(n, "Azimuth") == 0   ? m->p.azimuth_rad
            : strcmp(n, "Elevation") == 0 ? m->p.elevation_rad
                                          : (double)NAN;
        break;
    case RR_CAN_KIND_BIAS:
        x = strcmp(n, "Page") == 0            ? m->bias.page
            : strcmp(n, "Counter") == 0       ? m->bias.counter
            : strcmp(n, "Status") == 0        ? m->bias.status
            : strcmp(n, "Estimator") == 0     ? m->bias.estimator
            : strcmp(n, "Samples") == 0       ? m->bias.samples
            : strcmp(n, "BiasRange") == 0     ? m->bias.bias_range_m
            : strcmp(n, "BiasAzimuth") == 0   ? m->bias.bias_azimuth_rad
            : strcmp(n, "BiasElevation") == 0 ? m->bias.bias_elevation_rad
            : strcmp(n, "Quality") == 0       ? m->bias.quality
                                              : (double)NAN;
        break;
    case RR_CAN_KIND_HEARTBEAT:
        x = strcmp(n, "Page") == 0              ? m->hb.page
            : strcmp(n, "State") == 0           ? m->hb.state
            : strcmp(n, "Sequence") == 0        ? m->hb.sequence
            : strcmp(n, "ProtocolVersion") == 0 ? m->hb.protocol_version
            : strcmp(n, "MainRadar") == 0       ? m->hb.main_radar
            : is_hb_counter(n)                  ? m->hb.count
                                                : (double)NAN;
        break;
    case RR_CAN_KIND_PLATFORM:
        x = strcmp(n, "Page") == 0          ? m->pl.page
            : strcmp(n, "Counter") == 0     ? m->pl.counter
            : strcmp(n, "ParamStatus") == 0 ? m->pl.status
            : is_pl_value(n)                ? m->pl.value
            : is_pl_std_error(n)            ? m->pl.std_error
                                            : (double)NAN;
        break;
    default:
        break;
    }
    ck_assert_msg(!isnan(x), "signal %s not known for kind %d", n, kind);
    return is_angle(n) ? x * 180.0 / PI : x;
}

static void set_radar(int kind, any_msg *m, uint8_t radar)
{
    switch (kind) {
    case RR_CAN_KIND_PLOT_A:
    case RR_CAN_KIND_CORR_PLOT_A:
        m->a.radar = radar;
        break;
    case RR_CAN_KIND_PLOT_B:
    case RR_CAN_KIND_CORR_PLOT_B:
        m->b.radar = radar;
        break;
    case RR_CAN_KIND_PLOT_FD:
    case RR_CAN_KIND_CORR_PLOT_FD:
        m->p.radar = radar;
        break;
    case RR_CAN_KIND_BIAS:
        m->bias.radar = radar;
        break;
    case RR_CAN_KIND_PLATFORM:
        m->pl.radar = radar;
        break;
    default:
        break;
    }
}

static int do_unpack(int kind, const rr_can_frame *f, any_msg *m)
{
    switch (kind) {
    case RR_CAN_KIND_PLOT_A: return rr_can_plot_a_unpack(f, &m->a);
    case RR_CAN_KIND_PLOT_B: return rr_can_plot_b_unpack(f, &m->b);
    case RR_CAN_KIND_PLOT_FD: return rr_can_plot_fd_unpack(f, &m->p);
    case RR_CAN_KIND_CORR_PLOT_A: return rr_can_corrplot_a_unpack(f, &m->a);
    case RR_CAN_KIND_CORR_PLOT_B: return rr_can_corrplot_b_unpack(f, &m->b);
    case RR_CAN_KIND_CORR_PLOT_FD: return rr_can_corrplot_fd_unpack(f, &m->p);
    case RR_CAN_KIND_BIAS: return rr_can_bias_unpack(f, &m->bias);
    case RR_CAN_KIND_HEARTBEAT: return rr_can_heartbeat_unpack(f, &m->hb);
    case RR_CAN_KIND_PLATFORM: return rr_can_platform_unpack(f, &m->pl);
    default: return RR_CAN_E_ARG;
    }
}

static int do_pack(int kind, const any_msg *m, rr_can_frame *f)
{
    switch (kind) {
    case RR_CAN_KIND_PLOT_A: return rr_can_plot_a_pack(&m->a, f);
    case RR_CAN_KIND_PLOT_B: return rr_can_plot_b_pack(&m->b, f);
    case RR_CAN_KIND_PLOT_FD: return rr_can_plot_fd_pack(&m->p, f);
    case RR_CAN_KIND_CORR_PLOT_A: return rr_can_corrplot_a_pack(&m->a, f);
    case RR_CAN_KIND_CORR_PLOT_B: return rr_can_corrplot_b_pack(&m->b, f);
    case RR_CAN_KIND_CORR_PLOT_FD: return rr_can_corrplot_fd_pack(&m->p, f);
    case RR_CAN_KIND_BIAS: return rr_can_bias_pack(&m->bias, f);
    case RR_CAN_KIND_HEARTBEAT: return rr_can_heartbeat_pack(&m->hb, f);
    case RR_CAN_KIND_PLATFORM: return rr_can_platform_pack(&m->pl, f);
    default: return RR_CAN_E_ARG;
    }
}

static unsigned n_ok, n_reject, n_by_type;

static void check_vector(const vec *v, unsigned line_no)
{
    rr_can_frame f;
    any_msg m;
    uint8_t radar = 0;
    int kind, st;
    unsigned i;

    memset(&f, 0, sizeof(f));
    f.id = v->id;
    f.len = (uint8_t)v->len;
    f.flags = v->fd ? (uint8_t)(RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS) : 0u;
    kind = rr_can_classify(&f, &radar);
    ck_assert_msg(kind >= 0, "line %u: %s id %X not classified (%d)", line_no, v->msg, v->id, kind);
    /* the kind's name must be the DBC message name without "_R<n>" */
    ck_assert_msg(strncmp(v->msg, rr_can_kind_name(kind), strlen(rr_can_kind_name(kind))) == 0,
                  "line %u: %s classified as %s", line_no, v->msg, rr_can_kind_name(kind));

    if (v->ok) {
        rr_can_frame g;
        memcpy(f.data, v->data, v->len);
        memset(&m, 0, sizeof(m));
        st = do_unpack(kind, &f, &m);
        ck_assert_msg(st == (int)v->len, "line %u: %s unpack returned %d (%s)", line_no, v->msg, st,
                      rr_can_status_str(st));
        for (i = 0; i < v->nsig; i++) {
            double c = get_field(kind, &m, v->sig[i].name);
            /* a float codec adds the float rounding of the value (2^-23 relative) */
            double tol = v->sig[i].scale / 2.0 * (1.0 + 1e-9) +
                         (RR_CAN_REAL_IS_FLOAT ? 2.4e-7 : 1e-12) * fabs(v->sig[i].value);
            ck_assert_msg(fabs(c - v->sig[i].value) <= tol,
                          "line %u: %s.%s: C %.17g, cantools input %.17g (half step %g)", line_no,
                          v->msg, v->sig[i].name, c, v->sig[i].value, v->sig[i].scale / 2.0);
        }
        memset(&m, 0, sizeof(m));
        set_radar(kind, &m, radar);
        for (i = 0; i < v->nsig; i++) {
            ck_assert_msg(set_field(kind, &m, v->sig[i].name, v->sig[i].value),
                          "line %u: %s.%s=%g does not fit its C field", line_no, v->msg,
                          v->sig[i].name, v->sig[i].value);
        }
        memset(&g, 0xA5, sizeof(g));
        st = do_pack(kind, &m, &g);
        ck_assert_msg(st == (int)v->len, "line %u: %s pack returned %d (%s)", line_no, v->msg, st,
                      rr_can_status_str(st));
        ck_assert_uint_eq(g.id, v->id);
        ck_assert_uint_eq(g.len, v->len);
        ck_assert_uint_eq((g.flags & RR_CAN_FLAG_FD) != 0, (unsigned)v->fd);
#if RR_CAN_REAL_IS_FLOAT
        /* A float codec rounds value / step in float: a value that lies within
         * float precision of a half step may round to the other neighbour.
         * Every signal decodes within one step of cantools' frame. */
        {
            any_msg mine, theirs;
            memset(&mine, 0, sizeof(mine));
            memset(&theirs, 0, sizeof(theirs));
            ck_assert_int_eq(do_unpack(kind, &g, &mine), (int)v->len);
            ck_assert_int_eq(do_unpack(kind, &f, &theirs), (int)v->len);
            for (i = 0; i < v->nsig; i++) {
                double a = get_field(kind, &mine, v->sig[i].name);
                double c = get_field(kind, &theirs, v->sig[i].name);
                double step = v->sig[i].scale * (1.0 + 1e-6) + 4.8e-7 * fabs(c);
                if (strstr(v->sig[i].name, "Azimuth") != NULL && fabs(a - c) > 180.0) {
                    a = a > c ? a - 360.0 : a + 360.0; /* degrees: 360 and 0 are one grid point */
                }
                ck_assert_msg(fabs(a - c) <= step, "line %u: %s.%s: C %.9g, cantools %.9g (step %g)",
                              line_no, v->msg, v->sig[i].name, a, c, v->sig[i].scale);
            }
        }
#else
        for (i = 0; i < v->len; i++) {
            ck_assert_msg(g.data[i] == v->data[i], "line %u: %s byte %u: C %02X cantools %02X",
                          line_no, v->msg, i, g.data[i], v->data[i]);
        }
#endif
        n_ok++;
    } else {
        int representable = 1;
        rr_can_frame g;
        memset(&m, 0, sizeof(m));
        set_radar(kind, &m, radar);
        for (i = 0; i < v->nsig; i++) {
            representable &= set_field(kind, &m, v->sig[i].name, v->sig[i].value);
        }
        if (!representable) {
            n_by_type++; /* the C type itself cannot hold the value */
            return;
        }
        st = do_pack(kind, &m, &g);
#if RR_CAN_REAL_IS_FLOAT
        /* A float codec converts (radians to degrees, value / step) in float: a
         * value beyond a limit by less than float precision may land on the
         * limit's raw value. Taken as unrepresentable only if every signal
         * then decodes within one step (and float precision) of the value. */
        if (st >= 0) {
            any_msg back;
            int edge = 1;
            memset(&back, 0, sizeof(back));
            ck_assert_int_ge(do_unpack(kind, &g, &back), 0);
            for (i = 0; i < v->nsig; i++) {
                const double a = get_field(kind, &back, v->sig[i].name);
                const double c = v->sig[i].value;
                edge &= fabs(a - c) <= v->sig[i].scale * (1.0 + 1e-6) + 4.8e-7 * fabs(c);
            }
            if (edge) {
                n_by_type++;
                return;
            }
        }
#endif
        ck_assert_msg(st < 0, "line %u: %s: C packed a value cantools refuses (returned %d)", line_no,
                      v->msg, st);
        n_reject++;
    }
}

START_TEST(test_cantools_vectors)
{
    const char *path = getenv("RADREG_CAN_VECTORS");
#ifdef RADREG_CAN_VECTORS_PATH
    if (path == NULL) { /* no environment on a bare-metal target (tests/target) */
        path = RADREG_CAN_VECTORS_PATH;
    }
#endif
    char line[4096];
    unsigned line_no = 0;
    FILE *fp;
    ck_assert_msg(path != NULL && path[0] != '\0',
                  "RADREG_CAN_VECTORS is not set: run through ctest (fixture can_vectors)");
    fp = fopen(path, "r");
    ck_assert_msg(fp != NULL, "cannot open the vector file %s", path);
    while (fgets(line, sizeof(line), fp) != NULL) {
        vec v;
        line_no++;
        if (parse_vec(line, &v)) {
            check_vector(&v, line_no);
        }
    }
    fclose(fp);
    fprintf(stderr, "test_can_vectors: %u OK vectors agree, %u rejections agree, %u not representable in C\n",
            n_ok, n_reject, n_by_type);
    /* the generator writes well over a thousand: a short file means a broken generator */
    ck_assert_uint_gt(n_ok, 1000);
    ck_assert_uint_gt(n_reject, 200);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("can_vectors");
    TCase *tc = tcase_create("cantools");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_cantools_vectors);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    SRunner *sr = srunner_create(suite());
    int failed;
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
