/*
 * regd configuration loader (config.h).
 *
 * Two phases. Phase 1 reads the file through libinih (ini_parse_stream with
 * our own line reader, which numbers the lines, records the section headers
 * and rejects lines inih would silently misread) and stores every key with
 * its line. Phase 2 builds the configuration in a fixed order, whatever the
 * order in the file: [regd], the radars, [estimator] kind, [pairing], the
 * estimator parameters, the comparisons, then [can], [output], [status].
 * Every key is range-checked as it is applied, so an error names its key.
 */
#define _DEFAULT_SOURCE 1

#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "log.h"
#include "radreg/can_codec.h"

#define MAX_ENTRIES 512
#define MAX_SECTIONS 64
#define MAX_ERRORS 64
#define SECTION_SIZE 64 /* inih keeps 50 bytes of a section name (49 characters) */
#define KEY_SIZE 64
#define VALUE_SIZE 256
#define LINE_SIZE 1024
#define INIH_SECTION_MAX 49
#define INIH_NAME_MAX 49

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* Degrees to radians in the order the core writes its own defaults,
 * (v * pi) / 180, so that "2 deg" here is bit-identical to its "2 deg". */
static void copy_str(char *dst, size_t size, const char *src);

static double deg_to_rad(double v)
{
    return v * PI / 180.0;
}

typedef struct entry {
    char section[SECTION_SIZE];
    char key[KEY_SIZE];
    char value[VALUE_SIZE];
    unsigned line;
} entry;

typedef struct section {
    char name[SECTION_SIZE];
    unsigned line;
} section;

typedef struct error_line {
    unsigned line;
    char text[320];
} error_line;

typedef struct loader {
    const char *path;
    FILE *fp;
    unsigned line;
    int max_line;
    char buf[LINE_SIZE];
    entry ent[MAX_ENTRIES];
    unsigned n_ent;
    section sec[MAX_SECTIONS];
    unsigned n_sec;
    error_line errs[MAX_ERRORS];
    unsigned n_err;
    unsigned dropped_errors;
} loader;

static loader g_ld;

/* ---- errors ------------------------------------------------------------- */

static void add_error(loader *ld, unsigned line, const char *fmt, ...) REGD_PRINTF(3, 4);

static void add_error(loader *ld, unsigned line, const char *fmt, ...)
{
    va_list ap;
    error_line *e;
    int n;
    if (ld->n_err >= MAX_ERRORS) {
        ld->dropped_errors++;
        return;
    }
    e = &ld->errs[ld->n_err++];
    e->line = line;
    if (line > 0u) {
        n = snprintf(e->text, sizeof e->text, "%s:%u: ", ld->path, line);
    } else {
        n = snprintf(e->text, sizeof e->text, "%s: ", ld->path);
    }
    if (n < 0 || (size_t)n >= sizeof e->text) {
        return;
    }
    va_start(ap, fmt);
    (void)vsnprintf(e->text + n, sizeof e->text - (size_t)n, fmt, ap);
    va_end(ap);
}

/* An error about one key: "[section] key: message". */
static void key_error(loader *ld, const entry *e, const char *fmt, ...) REGD_PRINTF(3, 4);

static void key_error(loader *ld, const entry *e, const char *fmt, ...)
{
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    (void)vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    add_error(ld, e->line, "[%s] %s: %s", e->section, e->key, msg);
}

/* Join the errors, sorted by line (stable), into err. */
static void format_errors(loader *ld, char *err, size_t size)
{
    unsigned i, j;
    size_t len = 0;
    if (err == NULL || size == 0u) {
        return;
    }
    err[0] = '\0';
    for (i = 1; i < ld->n_err; ++i) { /* insertion sort: stable, few items */
        error_line tmp = ld->errs[i];
        j = i;
        while (j > 0u && ld->errs[j - 1u].line > tmp.line) {
            ld->errs[j] = ld->errs[j - 1u];
            --j;
        }
        ld->errs[j] = tmp;
    }
    for (i = 0; i < ld->n_err; ++i) {
        const size_t need = strlen(ld->errs[i].text) + 1u;
        if (len + need + 4u > size) {
            if (size >= 4u) {
                (void)strcpy(err + (len < size - 4u ? len : size - 4u), "...");
            }
            return;
        }
        (void)memcpy(err + len, ld->errs[i].text, need - 1u);
        len += need - 1u;
        err[len++] = '\n';
        err[len] = '\0';
    }
    if (ld->dropped_errors > 0u && len + 40u < size) {
        (void)snprintf(err + len, size - len, "%s: (%u more errors)\n", ld->path,
                       ld->dropped_errors);
    }
}

/* ---- phase 1: reading ----------------------------------------------------- */

static const section *find_section(const loader *ld, const char *name)
{
    unsigned i;
    for (i = 0; i < ld->n_sec; ++i) {
        if (strcmp(ld->sec[i].name, name) == 0) {
            return &ld->sec[i];
        }
    }
    return NULL;
}

static char *trim(char *s)
{
    char *end;
    while (*s == ' ' || *s == '\t') {
        ++s;
    }
    end = s + strlen(s);
    while (end > s && (end[-1] == ' ' || end[-1] == '\t' || end[-1] == '\r' || end[-1] == '\n')) {
        *--end = '\0';
    }
    return s;
}

/*
 * inih's line reader. Hands inih each line without its leading blanks (so an
 * indented line is never taken as the continuation of the previous value),
 * and replaces by a comment every line that inih would misread or report
 * without a reason: too long, a section header without ']', a line that is
 * neither a comment, a header nor "key = value".
 */
static char *cfg_line_reader(char *str, int num, void *stream)
{
    loader *ld = (loader *)stream;
    size_t len;
    char *s;
    if (fgets(ld->buf, (int)sizeof ld->buf, ld->fp) == NULL) {
        return NULL;
    }
    ld->line++;
    len = strlen(ld->buf);
    if (len == sizeof ld->buf - 1u && ld->buf[len - 1u] != '\n') {
        int c;
        do {
            c = fgetc(ld->fp);
        } while (c != EOF && c != '\n');
        add_error(ld, ld->line, "line too long (at most %d characters)", num - 3);
        (void)snprintf(str, (size_t)num, ";\n");
        return str;
    }
    s = trim(ld->buf);
    len = strlen(s);
    if ((int)len > num - 3) {
        add_error(ld, ld->line, "line too long (at most %d characters)", num - 3);
        (void)snprintf(str, (size_t)num, ";\n");
        return str;
    }
    if (s[0] == '[') {
        char *close = strchr(s, ']');
        if (close == NULL) {
            add_error(ld, ld->line, "section header without ']'");
            (void)snprintf(str, (size_t)num, ";\n");
            return str;
        } else {
            char name[LINE_SIZE];
            char *n;
            const section *prev;
            size_t nlen = (size_t)(close - s - 1);
            (void)memcpy(name, s + 1, nlen);
            name[nlen] = '\0';
            n = trim(name);
            prev = find_section(ld, n);
            if (strlen(n) > INIH_SECTION_MAX) {
                add_error(ld, ld->line, "[%.20s...]: section name too long (at most %d characters)",
                          n, INIH_SECTION_MAX);
            } else if (prev != NULL) {
                add_error(ld, ld->line, "[%s]: section given twice (first on line %u)", n,
                          prev->line);
            } else if (ld->n_sec >= MAX_SECTIONS) {
                add_error(ld, ld->line, "[%s]: too many sections (at most %d)", n, MAX_SECTIONS);
            } else {
                copy_str(ld->sec[ld->n_sec].name, SECTION_SIZE, n);
                ld->sec[ld->n_sec].line = ld->line;
                ld->n_sec++;
            }
        }
    } else if (s[0] != '\0' && s[0] != ';' && s[0] != '#' && strchr(s, '=') == NULL &&
               strchr(s, ':') == NULL) {
        add_error(ld, ld->line, "expected '[section]' or 'key = value', found '%.40s'", s);
        (void)snprintf(str, (size_t)num, ";\n");
        return str;
    }
    (void)snprintf(str, (size_t)num, "%s\n", s);
    return str;
}

/* Copy at most size-1 bytes of src and a NUL (size > 0). */
static void copy_str(char *dst, size_t size, const char *src)
{
    size_t n = strlen(src);
    if (n >= size) {
        n = size - 1u;
    }
    (void)memcpy(dst, src, n);
    dst[n] = '\0';
}

/* "noise_az_deg" -> base "noise_az", factor DEG; otherwise the key itself. */
static int split_deg(const char *key, char *base, size_t size)
{
    const size_t n = strlen(key);
    if (n > 4u && strcmp(key + n - 4u, "_deg") == 0 && n - 4u < size) {
        (void)memcpy(base, key, n - 4u);
        base[n - 4u] = '\0';
        return 1;
    }
    copy_str(base, size, key);
    return 0;
}

static int cfg_key_handler(void *user, const char *sec, const char *name, const char *value)
{
    loader *ld = (loader *)user;
    entry *e;
    char base[KEY_SIZE], other[KEY_SIZE];
    unsigned i;
    if (sec[0] == '\0') {
        add_error(ld, ld->line, "%s: key outside any section", name);
        return 1;
    }
    if (strlen(name) >= INIH_NAME_MAX) {
        add_error(ld, ld->line, "[%s] %.20s...: key name too long", sec, name);
        return 1;
    }
    if (find_section(ld, sec) == NULL) {
        return 1; /* its header was rejected (and reported) */
    }
    (void)split_deg(name, base, sizeof base);
    for (i = 0; i < ld->n_ent; ++i) {
        if (strcmp(ld->ent[i].section, sec) != 0) {
            continue;
        }
        (void)split_deg(ld->ent[i].key, other, sizeof other);
        if (strcmp(other, base) == 0) {
            add_error(ld, ld->line, "[%s] %s: given twice (first on line %u as %s)", sec, name,
                      ld->ent[i].line, ld->ent[i].key);
            return 1;
        }
    }
    if (ld->n_ent >= MAX_ENTRIES) {
        add_error(ld, ld->line, "too many keys (at most %d)", MAX_ENTRIES);
        return 1;
    }
    e = &ld->ent[ld->n_ent++];
    copy_str(e->section, sizeof e->section, sec);
    copy_str(e->key, sizeof e->key, name);
    copy_str(e->value, sizeof e->value, value);
    e->line = ld->line;
    return 1;
}

/* ---- value parsers: 0 on success, -1 after reporting ----------------------- */

static int parse_double(loader *ld, const entry *e, double *out)
{
    char *end;
    double v;
    errno = 0;
    v = strtod(e->value, &end);
    if (e->value[0] == '\0' || end == e->value || *end != '\0' || errno == ERANGE ||
        !isfinite(v)) {
        key_error(ld, e, "'%s' is not a number", e->value);
        return -1;
    }
    *out = v;
    return 0;
}

static int parse_uint(loader *ld, const entry *e, unsigned long lo, unsigned long hi,
                      unsigned long *out)
{
    const char *p = e->value;
    unsigned long v = 0;
    if (*p == '\0') {
        key_error(ld, e, "'%s' is not a whole number", e->value);
        return -1;
    }
    for (; *p != '\0'; ++p) {
        if (*p < '0' || *p > '9' || v > 429496729ul) {
            key_error(ld, e, "'%s' is not a whole number in %lu .. %lu", e->value, lo, hi);
            return -1;
        }
        v = v * 10u + (unsigned long)(*p - '0');
    }
    if (v < lo || v > hi) {
        key_error(ld, e, "%lu is out of range (%lu .. %lu)", v, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

static int parse_range(loader *ld, const entry *e, double lo, double hi, int lo_open,
                       const char *unit, double *out)
{
    double v;
    if (parse_double(ld, e, &v) != 0) {
        return -1;
    }
    if ((lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
        key_error(ld, e, "%s is out of range (%s%g .. %g%s%s)", e->value, lo_open ? "> " : "",
                  lo, hi, unit[0] ? " " : "", unit);
        return -1;
    }
    *out = v;
    return 0;
}

static int parse_bool(loader *ld, const entry *e, uint8_t *out)
{
    static const char *const yes[] = {"on", "yes", "true", "1"};
    static const char *const no[] = {"off", "no", "false", "0"};
    unsigned i;
    for (i = 0; i < 4u; ++i) {
        if (strcmp(e->value, yes[i]) == 0) {
            *out = 1u;
            return 0;
        }
        if (strcmp(e->value, no[i]) == 0) {
            *out = 0u;
            return 0;
        }
    }
    key_error(ld, e, "'%s' is not on or off (on, off, yes, no, true, false, 1, 0)", e->value);
    return -1;
}

/* Split a comma list in place; returns the number of items or -1 (reported). */
static int split_list(loader *ld, const entry *e, char *buf, size_t size, char **items,
                      int max_items)
{
    int n = 0;
    char *p, *comma;
    copy_str(buf, size, e->value);
    p = buf;
    if (trim(p)[0] == '\0') {
        return 0;
    }
    for (;;) {
        char *item;
        comma = strchr(p, ',');
        if (comma != NULL) {
            *comma = '\0';
        }
        item = trim(p);
        if (item[0] == '\0') {
            key_error(ld, e, "empty item in the list '%s'", e->value);
            return -1;
        }
        if (n >= max_items) {
            key_error(ld, e, "too many items in '%s' (at most %d)", e->value, max_items);
            return -1;
        }
        items[n++] = item;
        if (comma == NULL) {
            break;
        }
        p = comma + 1;
    }
    return n;
}

static int parse_vec3(loader *ld, const entry *e, rr_vec3 *out)
{
    char buf[VALUE_SIZE];
    char *items[3];
    double v[3];
    int i;
    char *end;
    if (split_list(ld, e, buf, sizeof buf, items, 3) != 3) {
        if (ld->n_err == 0u || ld->errs[ld->n_err - 1u].line != e->line) {
            key_error(ld, e, "'%s' is not three numbers x, y, z (metres)", e->value);
        }
        return -1;
    }
    for (i = 0; i < 3; ++i) {
        errno = 0;
        v[i] = strtod(items[i], &end);
        if (end == items[i] || *end != '\0' || errno == ERANGE || !isfinite(v[i])) {
            key_error(ld, e, "'%s' is not three numbers x, y, z (metres)", e->value);
            return -1;
        }
    }
    out->x = (rr_real)v[0];
    out->y = (rr_real)v[1];
    out->z = (rr_real)v[2];
    return 0;
}

static int valid_ifname(const char *s)
{
    size_t n = strlen(s), i;
    if (n == 0u || n >= REGD_IFNAME_SIZE || strcmp(s, ".") == 0 || strcmp(s, "..") == 0) {
        return 0;
    }
    for (i = 0; i < n; ++i) {
        const unsigned char c = (unsigned char)s[i];
        if (c <= ' ' || c >= 127u || c == '/' || c == ':') {
            return 0;
        }
    }
    return 1;
}

/* Estimator kind from a name: case-insensitive, '_' accepted for '-'. */
static int kind_from_name(const char *name, rr_estimator_kind *kind)
{
    char buf[32];
    size_t i, n = strlen(name);
    if (n >= sizeof buf) {
        return -1;
    }
    for (i = 0; i <= n; ++i) {
        char c = (char)tolower((unsigned char)name[i]);
        buf[i] = (c == '_') ? '-' : c;
    }
    return rr_estimator_kind_from_name(buf, kind) == RR_OK ? 0 : -1;
}

#define KIND_NAMES "igmsr, msr, ls, rls, kf, igmsr-t, cvkf, igmsr-a"

/* ---- estimator parameters ------------------------------------------------ */

#define K_IGMSR (1u << RR_EST_IGMSR)
#define K_IGMSRT (1u << RR_EST_IGMSRT)
#define K_MSR (1u << RR_EST_MSR)
#define K_LS (1u << RR_EST_LS)
#define K_RLS (1u << RR_EST_RLS)
#define K_KF (1u << RR_EST_KF)
#define K_CVKF (1u << RR_EST_CVKF)
#define K_IGMSRA (1u << RR_EST_IGMSRA)
#define K_ALL (K_IGMSR | K_IGMSRT | K_MSR | K_LS | K_RLS | K_KF | K_CVKF | K_IGMSRA)
#define K_MS (K_IGMSR | K_IGMSRT | K_MSR)

typedef enum value_type { V_REAL, V_INT, V_BOOL } value_type;

typedef struct est_key {
    const char *key;
    unsigned kinds;
    value_type type;
    int angle;          /* radians; a _deg variant is accepted */
    const char *domain; /* for the out-of-range message; NULL: window, by kind */
} est_key;

static const est_key est_keys[] = {
    {"noise_r", K_ALL, V_REAL, 0, "> 0 m"},
    {"noise_az", K_ALL, V_REAL, 1, "> 0 rad"},
    {"noise_el", K_ALL, V_REAL, 1, "> 0 rad"},
    {"window", K_MS | K_LS, V_INT, 0, NULL},
    {"iterations", K_MS, V_INT, 0, "1 .. 100"},
    {"tolerance", K_MS, V_REAL, 0, "> 0, in bandwidths"},
    {"lambda", K_IGMSR | K_IGMSRT, V_REAL, 0, "> 0 and <= 1"},
    {"kappa", K_IGMSR | K_IGMSRT, V_REAL, 0, ">= 0, per second"},
    {"bandwidth_r", K_MS, V_REAL, 0, "> 0 m"},
    {"bandwidth_az", K_MS, V_REAL, 1, "> 0 rad"},
    {"bandwidth_el", K_MS, V_REAL, 1, "> 0 rad"},
    {"bandwidth_scale", K_MS | K_IGMSRA, V_REAL, 0, "> 0"},
    {"adaptive", K_IGMSR | K_IGMSRT, V_BOOL, 0, "on or off"},
    {"adaptive_scale", K_IGMSR | K_IGMSRT, V_REAL, 0, "> 0"},
    {"slope_shrink", K_IGMSRT, V_REAL, 0, ">= 0"},
    {"change_threshold", K_IGMSRT | K_IGMSRA, V_REAL, 0, ">= 0 sample sigmas; 0: off"},
    {"forgetting", K_RLS, V_REAL, 0, "> 0 and <= 1"},
    {"q_r", K_KF | K_CVKF, V_REAL, 0, ">= 0 m^2/s (cvkf: m^2/s^3)"},
    {"q_az", K_KF | K_CVKF, V_REAL, 0, ">= 0 rad^2/s (cvkf: rad^2/s^3)"},
    {"q_el", K_KF | K_CVKF, V_REAL, 0, ">= 0 rad^2/s (cvkf: rad^2/s^3)"},
    {"rate_sigma_r", K_CVKF | K_IGMSRA, V_REAL, 0, "> 0 m/s"},
    {"rate_sigma_az", K_CVKF | K_IGMSRA, V_REAL, 1, "> 0 rad/s"},
    {"rate_sigma_el", K_CVKF | K_IGMSRA, V_REAL, 1, "> 0 rad/s"},
    {"gate", K_CVKF | K_IGMSRA, V_REAL, 0, "chi-square(3); cvkf >= 0 (0: off), igmsr-a > 0"},
    {"gate_reset", K_CVKF, V_INT, 0, "samples; 0: never"},
    {"memory", K_IGMSRA, V_INT, 0, ">= 2 samples"},
    {"q_level_r", K_IGMSRA, V_REAL, 0, "> 0 m^2/s"},
    {"q_level_az", K_IGMSRA, V_REAL, 0, "> 0 rad^2/s"},
    {"q_level_el", K_IGMSRA, V_REAL, 0, "> 0 rad^2/s"},
    {"q_trend_r", K_IGMSRA, V_REAL, 0, "> 0 m^2/s^3"},
    {"q_trend_az", K_IGMSRA, V_REAL, 0, "> 0 rad^2/s^3"},
    {"q_trend_el", K_IGMSRA, V_REAL, 0, "> 0 rad^2/s^3"},
    {"q_fast_r", K_IGMSRA, V_REAL, 0, "> 0 m^2/s^3"},
    {"q_fast_az", K_IGMSRA, V_REAL, 0, "> 0 rad^2/s^3"},
    {"q_fast_el", K_IGMSRA, V_REAL, 0, "> 0 rad^2/s^3"},
    {"test_memory", K_IGMSRA, V_INT, 0, "2 .. 4096 samples"},
    {"complexity", K_IGMSRA, V_REAL, 0, ">= 0"},
    {"dispersion", K_IGMSRA, V_REAL, 0, "> 0"},
    {"reseed", K_IGMSRA, V_REAL, 0, ">= 0; 0: never"},
    {"reacquire", K_IGMSRA, V_INT, 0, "1 .. 16 samples"},
};

static const est_key *find_est_key(const char *base)
{
    size_t i;
    for (i = 0; i < sizeof est_keys / sizeof est_keys[0]; ++i) {
        if (strcmp(est_keys[i].key, base) == 0) {
            return &est_keys[i];
        }
    }
    return NULL;
}

/* Value of an estimator or pairing key, _deg converted; -1 reported. */
static int est_value(loader *ld, const entry *e, value_type type, int is_deg, double *v)
{
    if (type == V_BOOL) {
        uint8_t b;
        if (parse_bool(ld, e, &b) != 0) {
            return -1;
        }
        *v = (double)b;
        return 0;
    }
    if (type == V_INT) {
        unsigned long u;
        if (parse_uint(ld, e, 0ul, 4294967295ul, &u) != 0) {
            return -1;
        }
        *v = (double)u;
        return 0;
    }
    if (parse_double(ld, e, v) != 0) {
        return -1;
    }
    if (is_deg) {
        *v = deg_to_rad(*v);
    }
    return 0;
}

/*
 * Apply one estimator key to n configurations (all of one kind), each
 * checked after the change; on any failure none of them changes.
 */
static void apply_est_key(loader *ld, const entry *e, rr_estimator_config **cfgs, unsigned n,
                          rr_estimator_kind kind)
{
    char base[KEY_SIZE];
    const int is_deg = split_deg(e->key, base, sizeof base);
    const est_key *k = find_est_key(base);
    static rr_estimator_config tmp[RR_MAX_RADARS];
    double v;
    unsigned i;
    if (k == NULL || (is_deg && !k->angle)) {
        key_error(ld, e, "unknown estimator parameter");
        return;
    }
    if ((k->kinds & (1u << kind)) == 0u) {
        key_error(ld, e, "not a parameter of the %s estimator", rr_estimator_name(kind));
        return;
    }
    if (est_value(ld, e, k->type, is_deg, &v) != 0) {
        return;
    }
    for (i = 0; i < n && i < RR_MAX_RADARS; ++i) {
        tmp[i] = *cfgs[i];
        if (rr_estimator_config_set(&tmp[i], base, v) != RR_OK ||
            rr_estimator_config_check(&tmp[i]) != RR_OK) {
            char domain[64];
            if (k->domain != NULL) {
                copy_str(domain, sizeof domain, k->domain);
            } else {
                (void)snprintf(domain, sizeof domain, "1 .. %u",
                               kind == RR_EST_MSR ? (unsigned)RR_MSR_MAX_WINDOW
                                                  : (unsigned)RR_IGMSR_MAX_WINDOW);
            }
            key_error(ld, e, "%s is out of range for %s (%s)", e->value, rr_estimator_name(kind),
                      domain);
            return;
        }
    }
    for (i = 0; i < n && i < RR_MAX_RADARS; ++i) {
        *cfgs[i] = tmp[i];
    }
}

/* ---- [pairing] ------------------------------------------------------------ */

typedef struct pairing_key {
    const char *key;
    value_type type;
    int angle;
    const char *domain;
} pairing_key;

static const pairing_key pairing_keys[] = {
    {"max_gap_s", V_REAL, 0, "> 0 s"},
    {"track_timeout_s", V_REAL, 0, "> 0 s"},
    {"gate_chi2", V_REAL, 0, "> 0"},
    {"bias_prior_r", V_REAL, 0, "> 0 m"},
    {"bias_prior_az", V_REAL, 1, "> 0 rad"},
    {"bias_prior_el", V_REAL, 1, "> 0 rad"},
    {"min_count_for_gate", V_INT, 0, "0 .. 4294967295"},
    {"min_cos_el", V_REAL, 0, "> 0 and < 1"},
    {"max_abs_r", V_REAL, 0, "m; <= 0 turns the bound off"},
    {"max_abs_az", V_REAL, 1, "rad; <= 0 turns the bound off"},
    {"max_abs_el", V_REAL, 1, "rad; <= 0 turns the bound off"},
};

static void apply_pairing_key(loader *ld, const entry *e, rr_pairing_config *pc)
{
    char base[KEY_SIZE];
    const int is_deg = split_deg(e->key, base, sizeof base);
    static rr_pairing_config tmp;
    const pairing_key *k = NULL;
    double v;
    size_t i;
    if (strcmp(e->key, "sample_method") == 0) {
        if (strcmp(e->value, "linearised") == 0 || strcmp(e->value, "linearized") == 0 ||
            strcmp(e->value, "0") == 0) {
            pc->sample.method = RR_SAMPLE_LINEARISED;
        } else if (strcmp(e->value, "exact") == 0 || strcmp(e->value, "1") == 0) {
            pc->sample.method = RR_SAMPLE_EXACT;
        } else {
            key_error(ld, e, "'%s' is not linearised or exact", e->value);
        }
        return;
    }
    for (i = 0; i < sizeof pairing_keys / sizeof pairing_keys[0]; ++i) {
        if (strcmp(pairing_keys[i].key, base) == 0) {
            k = &pairing_keys[i];
        }
    }
    if (k == NULL || (is_deg && !k->angle)) {
        key_error(ld, e, "unknown key");
        return;
    }
    if (est_value(ld, e, k->type, is_deg, &v) != 0) {
        return;
    }
    tmp = *pc;
    if (rr_pairing_config_set(&tmp, base, v) != RR_OK || rr_pairing_config_check(&tmp) != RR_OK) {
        key_error(ld, e, "%s is out of range (%s)", e->value, k->domain);
        return;
    }
    *pc = tmp;
}

/* ---- phase 2 ----------------------------------------------------------------- */

/* Radar id of "radar.N" / "radar.N.estimator" (suffix receives the rest), or -1. */
static int radar_section(const char *name, const char **suffix)
{
    if (strncmp(name, "radar.", 6) != 0 || !isdigit((unsigned char)name[6])) {
        return -1;
    }
    if (isdigit((unsigned char)name[7])) {
        *suffix = name + 6;
        return 100; /* two or more digits: out of range */
    }
    *suffix = name + 7;
    return name[6] - '0';
}

/* Check section names; return 0 if every one is known. */
static void check_sections(loader *ld)
{
    unsigned i;
    for (i = 0; i < ld->n_sec; ++i) {
        const char *n = ld->sec[i].name;
        const char *suffix = "";
        int r;
        rr_estimator_kind kind;
        if (strcmp(n, "regd") == 0 || strcmp(n, "can") == 0 || strcmp(n, "output") == 0 ||
            strcmp(n, "status") == 0 || strcmp(n, "pairing") == 0 ||
            strcmp(n, "estimator") == 0) {
            continue;
        }
        if (strncmp(n, "estimator.", 10) == 0) {
            if (kind_from_name(n + 10, &kind) != 0) {
                add_error(ld, ld->sec[i].line, "[%s]: unknown estimator '%s' (known: " KIND_NAMES
                          ")", n, n + 10);
            }
            continue;
        }
        r = radar_section(n, &suffix);
        if (r >= 0 && (suffix[0] == '\0' || strcmp(suffix, ".estimator") == 0)) {
            if (r >= (int)RR_MAX_RADARS) {
                add_error(ld, ld->sec[i].line, "[%s]: radar id out of range (0 .. %d)", n,
                          (int)RR_MAX_RADARS - 1);
            }
            continue;
        }
        add_error(ld, ld->sec[i].line,
                  "[%s]: unknown section (known: regd, can, output, status, pairing, estimator, "
                  "estimator.<kind>, radar.<id>, radar.<id>.estimator)",
                  n);
    }
}

static void missing_key(loader *ld, const char *sec, const char *key)
{
    const section *s = find_section(ld, sec);
    add_error(ld, s != NULL ? s->line : 0u, "[%s] %s: required key missing", sec, key);
}

static void unknown_key(loader *ld, const entry *e)
{
    key_error(ld, e, "unknown key");
}

static int in_section(const entry *e, const char *sec)
{
    return strcmp(e->section, sec) == 0;
}

static void load_regd(loader *ld, regd_config *cfg, int *have_main)
{
    unsigned i;
    *have_main = 0;
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        unsigned long u;
        double v;
        if (!in_section(e, "regd")) {
            continue;
        }
        if (strcmp(e->key, "main_radar") == 0) {
            if (parse_uint(ld, e, 0ul, (unsigned long)RR_MAX_RADARS - 1ul, &u) == 0) {
                cfg->main_radar = (uint8_t)u;
                *have_main = 1;
            } else {
                *have_main = -1;
            }
        } else if (strcmp(e->key, "state_file") == 0) {
            if (strlen(e->value) >= sizeof cfg->state_file - 8u) {
                key_error(ld, e, "path too long");
            } else {
                copy_str(cfg->state_file, sizeof cfg->state_file, e->value);
            }
        } else if (strcmp(e->key, "save_period_s") == 0) {
            if (parse_range(ld, e, 0.0, 86400.0, 0, "s; 0: only at stop", &v) == 0) {
                cfg->save_period_us = (int64_t)(v * 1e6 + 0.5);
            }
        } else if (strcmp(e->key, "log_level") == 0) {
            regd_log_level lvl;
            if (regd_log_level_from_name(e->value, &lvl) != 0) {
                key_error(ld, e, "'%s' is not error, warning, info or debug", e->value);
            } else {
                cfg->log_level = (int)lvl;
            }
        } else {
            unknown_key(ld, e);
        }
    }
    if (*have_main == 0) {
        missing_key(ld, "regd", "main_radar");
    }
}

/* [radar.N]: site and noise. Returns the number of radars configured. */
static unsigned load_radars(loader *ld, regd_config *cfg, rr_vec3 *sites, rr_sph *noises)
{
    unsigned r, i, count = 0;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        char sec[SECTION_SIZE];
        uint8_t have[4] = {0u, 0u, 0u, 0u}; /* site, noise r, az, el */
        static const char *const names[4] = {"site", "noise_r", "noise_az", "noise_el"};
        unsigned k;
        (void)snprintf(sec, sizeof sec, "radar.%u", r);
        if (find_section(ld, sec) == NULL) {
            continue;
        }
        cfg->radar_mask |= 1u << r;
        ++count;
        (void)snprintf(cfg->radar_name[r], sizeof cfg->radar_name[r], "radar %u", r);
        for (i = 0; i < ld->n_ent; ++i) {
            const entry *e = &ld->ent[i];
            char base[KEY_SIZE];
            int is_deg;
            double v;
            if (!in_section(e, sec)) {
                continue;
            }
            is_deg = split_deg(e->key, base, sizeof base);
            if (strcmp(e->key, "name") == 0) {
                if (strlen(e->value) >= REGD_NAME_SIZE) {
                    key_error(ld, e, "longer than %d characters", REGD_NAME_SIZE - 1);
                } else {
                    copy_str(cfg->radar_name[r], sizeof cfg->radar_name[r], e->value);
                }
            } else if (strcmp(e->key, "site") == 0) {
                if (parse_vec3(ld, e, &sites[r]) == 0) {
                    have[0] = 1u;
                } else {
                    have[0] = 2u;
                }
            } else if (strcmp(e->key, "noise_r") == 0) {
                have[1] = 2u;
                if (parse_range(ld, e, 0.0, 1e6, 1, "m", &v) == 0) {
                    noises[r].r = (rr_real)v;
                    have[1] = 1u;
                }
            } else if (strcmp(base, "noise_az") == 0 || strcmp(base, "noise_el") == 0) {
                const int az = base[6] == 'a';
                const double hi = is_deg ? 90.0 : 90.0 * DEG;
                have[az ? 2 : 3] = 2u;
                if (parse_range(ld, e, 0.0, hi, 1, is_deg ? "deg" : "rad", &v) == 0) {
                    if (is_deg) {
                        v = deg_to_rad(v);
                    }
                    if (az) {
                        noises[r].az = (rr_real)v;
                    } else {
                        noises[r].el = (rr_real)v;
                    }
                    have[az ? 2 : 3] = 1u;
                }
            } else {
                unknown_key(ld, e);
            }
        }
        for (k = 0; k < 4u; ++k) {
            if (have[k] == 0u) {
                const section *s = find_section(ld, sec);
                add_error(ld, s->line, "[%s] %s: required key missing%s", sec, names[k],
                          k >= 2u ? " (radians, or degrees as *_deg)" : "");
            }
        }
    }
    return count;
}

static void load_estimator_kinds(loader *ld, regd_config *cfg)
{
    unsigned i;
    cfg->primary = RR_EST_IGMSR;
    cfg->n_compare = 0;
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        if (!in_section(e, "estimator")) {
            continue;
        }
        if (strcmp(e->key, "kind") == 0) {
            if (kind_from_name(e->value, &cfg->primary) != 0) {
                key_error(ld, e, "unknown estimator '%s' (known: " KIND_NAMES ")", e->value);
            }
        }
    }
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        char buf[VALUE_SIZE];
        char *items[REGD_MAX_EST + 1];
        int n, j, m;
        if (!in_section(e, "estimator") || strcmp(e->key, "compare") != 0) {
            continue;
        }
        if (strcmp(e->value, "none") == 0) {
            continue;
        }
        n = split_list(ld, e, buf, sizeof buf, items, REGD_MAX_EST + 1);
        for (j = 0; j < n; ++j) {
            rr_estimator_kind k;
            if (kind_from_name(items[j], &k) != 0) {
                key_error(ld, e, "unknown estimator '%s' (known: " KIND_NAMES ")", items[j]);
                return;
            }
            if (k == cfg->primary) {
                key_error(ld, e, "%s is the primary estimator ([estimator] kind)",
                          rr_estimator_name(k));
                return;
            }
            for (m = 0; m < (int)cfg->n_compare; ++m) {
                if (cfg->compare[m] == k) {
                    key_error(ld, e, "%s listed twice", rr_estimator_name(k));
                    return;
                }
            }
            cfg->compare[cfg->n_compare++] = k;
        }
    }
}

static void load_estimation(loader *ld, regd_config *cfg)
{
    unsigned i, r, c;
    rr_estimator_config *all[RR_MAX_RADARS];
    unsigned n_all = 0;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        if ((cfg->radar_mask & (1u << r)) != 0u && r != cfg->main_radar) {
            all[n_all++] = &cfg->pairing.estimator[r];
        }
    }
    /* [pairing] */
    for (i = 0; i < ld->n_ent; ++i) {
        if (in_section(&ld->ent[i], "pairing")) {
            apply_pairing_key(ld, &ld->ent[i], &cfg->pairing);
        }
    }
    /* [estimator]: the primary of every registered radar */
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        if (!in_section(e, "estimator") || strcmp(e->key, "kind") == 0 ||
            strcmp(e->key, "compare") == 0) {
            continue;
        }
        apply_est_key(ld, e, all, n_all, cfg->primary);
    }
    /* [radar.N.estimator]: one radar's primary */
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        char sec[SECTION_SIZE];
        const section *s;
        rr_estimator_config *one[1];
        (void)snprintf(sec, sizeof sec, "radar.%u.estimator", r);
        s = find_section(ld, sec);
        if (s == NULL) {
            continue;
        }
        if ((cfg->radar_mask & (1u << r)) == 0u) {
            add_error(ld, s->line, "[%s]: radar %u is not configured (no [radar.%u])", sec, r, r);
            continue;
        }
        if (r == cfg->main_radar) {
            add_error(ld, s->line, "[%s]: radar %u is the main radar, it has no estimator", sec,
                      r);
            continue;
        }
        one[0] = &cfg->pairing.estimator[r];
        for (i = 0; i < ld->n_ent; ++i) {
            const entry *e = &ld->ent[i];
            if (!in_section(e, sec)) {
                continue;
            }
            if (strcmp(e->key, "kind") == 0 || strcmp(e->key, "compare") == 0) {
                key_error(ld, e, "only in [estimator] (every radar has the same estimators)");
                continue;
            }
            apply_est_key(ld, e, one, 1u, cfg->primary);
        }
    }
    /* Comparisons: defaults from each radar's sample noise, then [estimator.<kind>]. */
    for (c = 0; c < cfg->n_compare; ++c) {
        rr_estimator_config *cs[RR_MAX_RADARS];
        unsigned n = 0;
        for (r = 0; r < RR_MAX_RADARS; ++r) {
            rr_sph sn;
            if ((cfg->radar_mask & (1u << r)) == 0u || r == cfg->main_radar) {
                continue;
            }
            rr_sample_noise(&cfg->pairing.noise[r], &cfg->pairing.noise[cfg->main_radar], &sn);
            (void)rr_estimator_config_default(&cfg->compare_cfg[r][c], cfg->compare[c], &sn);
            cs[n++] = &cfg->compare_cfg[r][c];
        }
        for (i = 0; i < ld->n_sec; ++i) {
            rr_estimator_kind k;
            unsigned j;
            if (strncmp(ld->sec[i].name, "estimator.", 10) != 0 ||
                kind_from_name(ld->sec[i].name + 10, &k) != 0 || k != cfg->compare[c]) {
                continue;
            }
            for (j = 0; j < ld->n_ent; ++j) {
                if (in_section(&ld->ent[j], ld->sec[i].name)) {
                    apply_est_key(ld, &ld->ent[j], cs, n, k);
                }
            }
        }
    }
    /* [estimator.<kind>] for a kind that is not compared */
    for (i = 0; i < ld->n_sec; ++i) {
        rr_estimator_kind k;
        unsigned j;
        int found = 0;
        if (strncmp(ld->sec[i].name, "estimator.", 10) != 0 ||
            kind_from_name(ld->sec[i].name + 10, &k) != 0) {
            continue;
        }
        for (j = 0; j < cfg->n_compare; ++j) {
            found |= cfg->compare[j] == k;
        }
        if (!found) {
            add_error(ld, ld->sec[i].line,
                      "[%s]: %s is not in [estimator] compare (the primary's parameters go in "
                      "[estimator])",
                      ld->sec[i].name, rr_estimator_name(k));
        }
    }
}

static void load_can(loader *ld, regd_config *cfg)
{
    unsigned i;
    int have_input = 0;
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        double v;
        unsigned long u;
        if (!in_section(e, "can")) {
            continue;
        }
        if (strcmp(e->key, "input") == 0) {
            char buf[VALUE_SIZE];
            char *items[RR_SC_MAX_IFACES + 1];
            int n = split_list(ld, e, buf, sizeof buf, items, RR_SC_MAX_IFACES);
            int j, m;
            have_input = -1;
            if (n == 0) {
                key_error(ld, e, "no interface named");
            }
            for (j = 0; j < n; ++j) {
                if (!valid_ifname(items[j])) {
                    key_error(ld, e, "'%s' is not an interface name (1 .. 15 characters)",
                              items[j]);
                    n = -1;
                    break;
                }
                for (m = 0; m < j; ++m) {
                    if (strcmp(items[m], items[j]) == 0) {
                        key_error(ld, e, "%s listed twice", items[j]);
                        n = -1;
                        break;
                    }
                }
                if (n < 0) {
                    break;
                }
                copy_str(cfg->input[j], sizeof cfg->input[j], items[j]);
            }
            if (n > 0) {
                cfg->n_input = (uint8_t)n;
                have_input = 1;
            }
        } else if (strcmp(e->key, "output") == 0) {
            if (!valid_ifname(e->value)) {
                key_error(ld, e, "'%s' is not an interface name (1 .. 15 characters)", e->value);
            } else {
                copy_str(cfg->output, sizeof cfg->output, e->value);
            }
        } else if (strcmp(e->key, "fd") == 0) {
            (void)parse_bool(ld, e, &cfg->fd);
        } else if (strcmp(e->key, "restart_on_bus_off") == 0) {
            (void)parse_bool(ld, e, &cfg->restart_on_bus_off);
        } else if (strcmp(e->key, "part_gap_ms") == 0) {
            if (parse_range(ld, e, 0.0, 10000.0, 0, "ms; 0: no limit", &v) == 0) {
                cfg->part_gap_us = (int64_t)(v * 1e3 + 0.5);
            }
        } else if (strcmp(e->key, "rcvbuf_kib") == 0) {
            if (parse_uint(ld, e, 0ul, 65536ul, &u) == 0) {
                cfg->rcvbuf_bytes = (int32_t)(u * 1024ul);
            }
        } else {
            unknown_key(ld, e);
        }
    }
    if (have_input == 0) {
        missing_key(ld, "can", "input");
        return;
    }
    if (have_input < 0) {
        return;
    }
    if (cfg->output[0] == '\0') {
        copy_str(cfg->output, sizeof cfg->output, cfg->input[0]);
    } else {
        unsigned n = cfg->n_input, j;
        int found = 0;
        for (j = 0; j < cfg->n_input; ++j) {
            found |= strcmp(cfg->input[j], cfg->output) == 0;
        }
        if (!found && n + 1u > RR_SC_MAX_IFACES) {
            for (i = 0; i < ld->n_ent; ++i) {
                if (in_section(&ld->ent[i], "can") && strcmp(ld->ent[i].key, "output") == 0) {
                    key_error(ld, &ld->ent[i], "too many interfaces (inputs and output: at most %d)",
                              RR_SC_MAX_IFACES);
                }
            }
        }
    }
}

static void load_output(loader *ld, regd_config *cfg)
{
    unsigned i;
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        double v;
        if (!in_section(e, "output")) {
            continue;
        }
        if (strcmp(e->key, "bias_period_s") == 0) {
            if (parse_range(ld, e, 0.01, 3600.0, 0, "s", &v) == 0) {
                cfg->bias_period_us = (int64_t)(v * 1e6 + 0.5);
            }
        } else if (strcmp(e->key, "corrected_plots") == 0) {
            (void)parse_bool(ld, e, &cfg->corrected_plots);
        } else if (strcmp(e->key, "corrected_frames") == 0) {
            if (strcmp(e->value, "same") == 0) {
                cfg->corrected_frames = REGD_FRAMES_SAME;
            } else if (strcmp(e->value, "classic") == 0) {
                cfg->corrected_frames = REGD_FRAMES_CLASSIC;
            } else if (strcmp(e->value, "fd") == 0) {
                cfg->corrected_frames = REGD_FRAMES_FD;
                if (!cfg->fd) {
                    key_error(ld, e, "fd needs [can] fd = on");
                }
            } else {
                key_error(ld, e, "'%s' is not same, classic or fd", e->value);
            }
        } else if (strcmp(e->key, "correct_when") == 0) {
            if (strcmp(e->value, "valid") == 0) {
                cfg->correct_when = REGD_CORRECT_VALID;
            } else if (strcmp(e->value, "always") == 0) {
                cfg->correct_when = REGD_CORRECT_ALWAYS;
            } else {
                key_error(ld, e, "'%s' is not valid or always", e->value);
            }
        } else if (strcmp(e->key, "forward_main") == 0) {
            (void)parse_bool(ld, e, &cfg->forward_main);
        } else if (strcmp(e->key, "heartbeat") == 0) {
            (void)parse_bool(ld, e, &cfg->heartbeat);
        } else {
            unknown_key(ld, e);
        }
    }
}

static void load_status(loader *ld, regd_config *cfg)
{
    unsigned i;
    const entry *inv = NULL;
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        double v;
        unsigned long u;
        if (!in_section(e, "status")) {
            continue;
        }
        if (strcmp(e->key, "valid_min_samples") == 0) {
            if (parse_uint(ld, e, 1ul, 1000000000ul, &u) == 0) {
                cfg->valid_min_samples = (uint32_t)u;
            }
        } else if (strcmp(e->key, "valid_min_quality") == 0) {
            if (parse_range(ld, e, 0.0, 1.0, 0, "", &v) == 0) {
                cfg->valid_min_quality = v;
            }
        } else if (strcmp(e->key, "invalid_quality") == 0) {
            if (parse_range(ld, e, 0.0, 1.0, 0, "", &v) == 0) {
                cfg->invalid_quality = v;
                inv = e;
            }
        } else if (strcmp(e->key, "stale_after_s") == 0) {
            if (parse_range(ld, e, 0.0, 86400.0, 1, "s", &v) == 0) {
                cfg->stale_after_us = (int64_t)(v * 1e6 + 0.5);
            }
        } else {
            unknown_key(ld, e);
        }
    }
    if (cfg->invalid_quality > cfg->valid_min_quality) {
        if (inv != NULL) {
            key_error(ld, inv, "%g is above valid_min_quality (%g)", cfg->invalid_quality,
                      cfg->valid_min_quality);
        } else {
            cfg->invalid_quality = cfg->valid_min_quality;
        }
    }
}

static void set_defaults(regd_config *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->save_period_us = 60 * 1000000ll;
    cfg->log_level = (int)REGD_LOG_INFO;
    cfg->fd = 1u;
    cfg->part_gap_us = 50 * 1000ll;
    cfg->rcvbuf_bytes = 1024 * 1024;
    cfg->bias_period_us = 1000000ll;
    cfg->corrected_plots = 1u;
    cfg->corrected_frames = REGD_FRAMES_SAME;
    cfg->correct_when = REGD_CORRECT_VALID;
    cfg->heartbeat = 1u;
    cfg->valid_min_samples = 30u;
    cfg->valid_min_quality = 0.5;
    cfg->invalid_quality = 0.3;
    cfg->stale_after_us = 30 * 1000000ll;
}

int regd_config_load(regd_config *cfg, const char *path, char *err, size_t err_size)
{
    loader *ld = &g_ld;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    int have_main, rc;
    unsigned n_radars, i;
    memset(ld, 0, sizeof *ld);
    memset(sites, 0, sizeof sites);
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        noises[i].r = noises[i].az = noises[i].el = (rr_real)1;
    }
    ld->path = path;
    set_defaults(cfg);
    copy_str(cfg->path, sizeof cfg->path, path);
    ld->fp = fopen(path, "r");
    if (ld->fp == NULL) {
        add_error(ld, 0u, "cannot open: %s", strerror(errno));
        format_errors(ld, err, err_size);
        return -1;
    }
    rc = ini_parse_stream(cfg_line_reader, ld, cfg_key_handler, ld);
    if (ferror(ld->fp)) {
        add_error(ld, 0u, "read error: %s", strerror(errno));
    }
    (void)fclose(ld->fp);
    ld->fp = NULL;
    if (rc > 0) {
        unsigned seen = 0;
        for (i = 0; i < ld->n_err; ++i) {
            seen |= ld->errs[i].line == (unsigned)rc;
        }
        if (!seen) {
            add_error(ld, (unsigned)rc, "syntax error");
        }
    } else if (rc < 0) {
        add_error(ld, 0u, "cannot parse (libinih error %d)", rc);
    }
    if (ld->n_err > 0u) {
        format_errors(ld, err, err_size);
        return -1;
    }

    check_sections(ld);
    load_regd(ld, cfg, &have_main);
    n_radars = load_radars(ld, cfg, sites, noises);
    if (n_radars < 2u) {
        add_error(ld, 0u, "at least two [radar.<id>] sections are needed (found %u)", n_radars);
    }
    if (have_main == 1 && (cfg->radar_mask & (1u << cfg->main_radar)) == 0u) {
        for (i = 0; i < ld->n_ent; ++i) {
            if (in_section(&ld->ent[i], "regd") && strcmp(ld->ent[i].key, "main_radar") == 0) {
                key_error(ld, &ld->ent[i], "radar %u is not configured (no [radar.%u] section)",
                          (unsigned)cfg->main_radar, (unsigned)cfg->main_radar);
            }
        }
    }
    load_estimator_kinds(ld, cfg);
    if (ld->n_err == 0u) {
        if (rr_pairing_config_default(&cfg->pairing, cfg->radar_mask, cfg->main_radar, sites,
                                      noises, cfg->primary) != RR_OK) {
            add_error(ld, 0u, "the radreg core refused the radar configuration");
        } else {
            load_estimation(ld, cfg);
            if (ld->n_err == 0u && rr_pairing_config_check(&cfg->pairing) != RR_OK) {
                add_error(ld, 0u, "the radreg core refused the configuration "
                                  "(rr_pairing_config_check)");
            }
        }
    }
    load_can(ld, cfg);
    load_output(ld, cfg);
    load_status(ld, cfg);
    if (ld->n_err > 0u) {
        format_errors(ld, err, err_size);
        return -1;
    }
    if (err != NULL && err_size > 0u) {
        err[0] = '\0';
    }
    return 0;
}

/* ---- queries --------------------------------------------------------------- */

const rr_estimator_config *regd_config_estimator(const regd_config *cfg, uint8_t radar,
                                                 rr_estimator_kind kind)
{
    unsigned c;
    if (radar >= RR_MAX_RADARS || (cfg->radar_mask & (1u << radar)) == 0u ||
        radar == cfg->main_radar) {
        return NULL;
    }
    if (kind == cfg->primary) {
        return &cfg->pairing.estimator[radar];
    }
    for (c = 0; c < cfg->n_compare; ++c) {
        if (cfg->compare[c] == kind) {
            return &cfg->compare_cfg[radar][c];
        }
    }
    return NULL;
}

unsigned regd_config_estimators(const regd_config *cfg, uint8_t radar,
                                rr_estimator_kind kinds[REGD_MAX_EST])
{
    unsigned c;
    if (radar >= RR_MAX_RADARS || (cfg->radar_mask & (1u << radar)) == 0u ||
        radar == cfg->main_radar) {
        return 0u;
    }
    kinds[0] = cfg->primary;
    for (c = 0; c < cfg->n_compare; ++c) {
        kinds[1u + c] = cfg->compare[c];
    }
    return 1u + cfg->n_compare;
}

/* ---- hashes ---------------------------------------------------------------- */

#define FNV_OFFSET 0xcbf29ce484222325ull
#define FNV_PRIME 0x100000001b3ull

static uint64_t fnv_u64(uint64_t h, uint64_t v)
{
    unsigned i;
    for (i = 0; i < 8u; ++i) {
        h ^= (uint64_t)((v >> (8u * i)) & 0xFFu);
        h *= FNV_PRIME;
    }
    return h;
}

static uint64_t fnv_real(uint64_t h, rr_real r)
{
    double d = (double)r;
    uint64_t bits;
    if (d == 0.0) {
        d = 0.0; /* -0 and +0 hash alike */
    }
    (void)memcpy(&bits, &d, sizeof bits);
    return fnv_u64(h, bits);
}

static uint64_t fnv_sph(uint64_t h, const rr_sph *s)
{
    return fnv_real(fnv_real(fnv_real(h, s->r), s->az), s->el);
}

static uint64_t fnv_igmsr(uint64_t h, const rr_igmsr_config *c)
{
    h = fnv_u64(h, c->window);
    h = fnv_u64(h, c->max_iterations);
    h = fnv_real(h, c->tolerance);
    h = fnv_real(h, c->lambda);
    h = fnv_real(h, c->kappa);
    h = fnv_sph(h, &c->noise);
    h = fnv_sph(h, &c->bandwidth);
    h = fnv_u64(h, (uint64_t)(c->adaptive != 0));
    h = fnv_real(h, c->adaptive_scale);
    h = fnv_real(h, c->slope_shrink);
    return fnv_real(h, c->change_threshold);
}

/*
 * The hash must cover every field of every estimator configuration: a field
 * the core adds and the hash misses would let a state saved under another
 * value be restored. These mirrors hold exactly the fields hashed above; a
 * change of the core's structs breaks the build here until the hash follows.
 */
typedef struct mirror_igmsr {
    uint32_t window, max_iterations;
    rr_real tolerance, lambda, kappa;
    rr_sph noise, bandwidth;
    int adaptive;
    rr_real adaptive_scale, slope_shrink, change_threshold;
} mirror_igmsr;
typedef struct mirror_msr {
    uint32_t window, max_iterations;
    rr_real tolerance;
    rr_sph noise, bandwidth;
} mirror_msr;
typedef struct mirror_ls {
    uint32_t window;
    rr_sph noise;
} mirror_ls;
typedef struct mirror_rls {
    rr_real forgetting;
    rr_sph noise;
} mirror_rls;
typedef struct mirror_kf {
    rr_sph q, noise;
} mirror_kf;
typedef struct mirror_cvkf {
    rr_sph q, noise, rate_sigma;
    rr_real gate;
    uint32_t gate_reset;
} mirror_cvkf;
typedef struct mirror_igmsra {
    rr_sph noise;
    uint32_t memory;
    rr_sph q_level, q_trend, q_fast, rate_sigma;
    rr_real bandwidth_scale;
    uint32_t test_memory;
    rr_real complexity, dispersion, reseed, gate;
    uint32_t reacquire;
    rr_real change_threshold;
} mirror_igmsra;
#define HASH_COVERS(a, b) typedef char regd_hash_covers_##a[(sizeof(a) == sizeof(b)) ? 1 : -1]
HASH_COVERS(rr_igmsr_config, mirror_igmsr);
HASH_COVERS(rr_msr_config, mirror_msr);
HASH_COVERS(rr_ls_config, mirror_ls);
HASH_COVERS(rr_rls_config, mirror_rls);
HASH_COVERS(rr_kf_config, mirror_kf);
HASH_COVERS(rr_cvkf_config, mirror_cvkf);
HASH_COVERS(rr_igmsra_config, mirror_igmsra);

uint64_t regd_estimator_config_hash(const rr_estimator_config *ec)
{
    uint64_t h = FNV_OFFSET;
    h = fnv_u64(h, (uint64_t)ec->kind);
    switch (ec->kind) {
    case RR_EST_IGMSR:
    case RR_EST_IGMSRT:
        h = fnv_igmsr(h, &ec->u.igmsr);
        break;
    case RR_EST_MSR:
        h = fnv_u64(h, ec->u.msr.window);
        h = fnv_u64(h, ec->u.msr.max_iterations);
        h = fnv_real(h, ec->u.msr.tolerance);
        h = fnv_sph(h, &ec->u.msr.noise);
        h = fnv_sph(h, &ec->u.msr.bandwidth);
        break;
    case RR_EST_LS:
        h = fnv_u64(h, ec->u.ls.window);
        h = fnv_sph(h, &ec->u.ls.noise);
        break;
    case RR_EST_RLS:
        h = fnv_real(h, ec->u.rls.forgetting);
        h = fnv_sph(h, &ec->u.rls.noise);
        break;
    case RR_EST_KF:
        h = fnv_sph(h, &ec->u.kf.q);
        h = fnv_sph(h, &ec->u.kf.noise);
        break;
    case RR_EST_CVKF:
        h = fnv_sph(h, &ec->u.cvkf.q);
        h = fnv_sph(h, &ec->u.cvkf.noise);
        h = fnv_sph(h, &ec->u.cvkf.rate_sigma);
        h = fnv_real(h, ec->u.cvkf.gate);
        h = fnv_u64(h, ec->u.cvkf.gate_reset);
        break;
    case RR_EST_IGMSRA: {
        const rr_igmsra_config *a = &ec->u.igmsra;
        h = fnv_sph(h, &a->noise);
        h = fnv_u64(h, a->memory);
        h = fnv_sph(fnv_sph(fnv_sph(fnv_sph(h, &a->q_level), &a->q_trend), &a->q_fast),
                    &a->rate_sigma);
        h = fnv_real(h, a->bandwidth_scale);
        h = fnv_u64(h, a->test_memory);
        h = fnv_real(fnv_real(fnv_real(h, a->complexity), a->dispersion), a->reseed);
        h = fnv_real(h, a->gate);
        h = fnv_u64(h, a->reacquire);
        h = fnv_real(h, a->change_threshold);
        break;
    }
    default:
        h = fnv_u64(h, 0xFFFFu);
        break;
    }
    return h;
}

uint64_t regd_config_reg_hash(const regd_config *cfg, uint8_t radar, const rr_estimator_config *ec)
{
    const uint8_t m = cfg->main_radar;
    uint64_t h = FNV_OFFSET;
    const rr_vec3 *sj = &cfg->pairing.site[radar < RR_MAX_RADARS ? radar : 0];
    const rr_vec3 *sm = &cfg->pairing.site[m];
    h = fnv_u64(h, 0x7265676431ull); /* "regd1": bump when the encoding changes */
    h = fnv_u64(h, m);
    h = fnv_u64(h, radar);
    h = fnv_real(fnv_real(fnv_real(h, sj->x), sj->y), sj->z);
    h = fnv_real(fnv_real(fnv_real(h, sm->x), sm->y), sm->z);
    h = fnv_u64(h, (uint64_t)cfg->pairing.sample.method);
    return fnv_u64(h, regd_estimator_config_hash(ec));
}

/* ---- summary ------------------------------------------------------------------ */

const char *regd_config_summary(const regd_config *cfg, char *buf, size_t size)
{
    size_t len = 0;
    unsigned r, i;
#define APPEND(...)                                                                 \
    do {                                                                            \
        if (len < size) {                                                           \
            int n_ = snprintf(buf + len, size - len, __VA_ARGS__);                  \
            len = (n_ > 0) ? len + (size_t)n_ : len;                                \
        }                                                                           \
    } while (0)
    if (size == 0u) {
        return buf;
    }
    buf[0] = '\0';
    APPEND("config %s: main radar %u, estimator %s", cfg->path, (unsigned)cfg->main_radar,
           rr_estimator_name(cfg->primary));
    if (cfg->n_compare > 0u) {
        APPEND(", compare");
        for (i = 0; i < cfg->n_compare; ++i) {
            APPEND("%s%s", i ? ", " : " ", rr_estimator_name(cfg->compare[i]));
        }
    }
    APPEND("\n");
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        const rr_vec3 *s = &cfg->pairing.site[r];
        const rr_sph *n = &cfg->pairing.noise[r];
        if ((cfg->radar_mask & (1u << r)) == 0u) {
            continue;
        }
        APPEND("radar %u (%s)%s: ids 0x%03X/0x%03X/0x%03X, site (%g, %g, %g) m, noise %g m %g deg "
               "%g deg\n",
               r, cfg->radar_name[r], r == cfg->main_radar ? " main" : "",
               RR_CAN_ID_PLOT_A + r, RR_CAN_ID_PLOT_B + r, RR_CAN_ID_PLOT_FD + r, (double)s->x,
               (double)s->y, (double)s->z, (double)n->r, (double)n->az / DEG,
               (double)n->el / DEG);
    }
    APPEND("can: input");
    for (i = 0; i < cfg->n_input; ++i) {
        APPEND("%s%s", i ? ", " : " ", cfg->input[i]);
    }
    APPEND("; output %s; fd %s\n", cfg->output, cfg->fd ? "on" : "off");
    APPEND("output: bias every %g s, corrected plots %s (%s, correct when %s)%s, heartbeat %s\n",
           (double)cfg->bias_period_us / 1e6, cfg->corrected_plots ? "on" : "off",
           cfg->corrected_frames == REGD_FRAMES_SAME      ? "same frames"
           : cfg->corrected_frames == REGD_FRAMES_CLASSIC ? "classic"
                                                          : "fd",
           cfg->correct_when == REGD_CORRECT_VALID ? "valid" : "always",
           cfg->forward_main ? ", main radar forwarded" : "", cfg->heartbeat ? "on" : "off");
    if (cfg->state_file[0] != '\0') {
        APPEND("state: %s, saved at stop and every %g s\n", cfg->state_file,
               (double)cfg->save_period_us / 1e6);
    } else {
        APPEND("state: no state file\n");
    }
#undef APPEND
    return buf;
}
