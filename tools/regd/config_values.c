/* regd configuration: value parsers (config_internal.h). */
#define _DEFAULT_SOURCE 1

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config_internal.h"

/* Degrees to radians in the order the core writes its own defaults,
 * (v * pi) / 180, so that "2 deg" here is bit-identical to its "2 deg". */
double cfg_deg_to_rad(double v)
{
    return v * M_PI / 180.0;
}

/* ---- value parsers: 0 on success, -1 after reporting ----------------------- */

/* A decimal number and nothing else: [+-] digits [. digits] [e [+-] digits],
 * at least one digit before the exponent. strtod alone would also take
 * "0x10", hex floats, "inf", "nan" and leading blanks. */
int cfg_is_decimal(const char *s)
{
    const char *p = s;
    int digits = 0;
    if (*p == '+' || *p == '-') {
        ++p;
    }
    while (*p >= '0' && *p <= '9') {
        ++p;
        ++digits;
    }
    if (*p == '.') {
        ++p;
        while (*p >= '0' && *p <= '9') {
            ++p;
            ++digits;
        }
    }
    if (digits == 0) {
        return 0;
    }
    if (*p == 'e' || *p == 'E') {
        ++p;
        if (*p == '+' || *p == '-') {
            ++p;
        }
        if (*p < '0' || *p > '9') {
            return 0;
        }
        while (*p >= '0' && *p <= '9') {
            ++p;
        }
    }
    return *p == '\0';
}

int cfg_parse_double(loader *ld, const entry *e, double *out)
{
    char *end;
    double v;
    errno = 0;
    v = strtod(e->value, &end);
    if (!cfg_is_decimal(e->value) || end == e->value || *end != '\0' || errno == ERANGE ||
        !isfinite(v)) {
        cfg_key_error(ld, e, "'%s' is not a number", e->value);
        return -1;
    }
    *out = v;
    return 0;
}

int cfg_parse_uint(loader *ld, const entry *e, unsigned long lo, unsigned long hi,
                      unsigned long *out)
{
    const char *p = e->value;
    unsigned long v = 0;
    if (*p == '\0') {
        cfg_key_error(ld, e, "'%s' is not a whole number", e->value);
        return -1;
    }
    for (; *p != '\0'; ++p) {
        if (*p < '0' || *p > '9' || v > 429496729ul) {
            cfg_key_error(ld, e, "'%s' is not a whole number in %lu .. %lu", e->value, lo, hi);
            return -1;
        }
        v = v * 10u + (unsigned long)(*p - '0');
    }
    if (v < lo || v > hi) {
        cfg_key_error(ld, e, "%lu is out of range (%lu .. %lu)", v, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cfg_parse_range(loader *ld, const entry *e, double lo, double hi, int lo_open,
                       const char *unit, double *out)
{
    double v;
    if (cfg_parse_double(ld, e, &v) != 0) {
        return -1;
    }
    if ((lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
        cfg_key_error(ld, e, "%s is out of range (%s%g .. %g%s%s)", e->value, lo_open ? "> " : "",
                  lo, hi, unit[0] ? " " : "", unit);
        return -1;
    }
    *out = v;
    return 0;
}

int cfg_parse_period(loader *ld, const entry *e, double lo, double hi, double us_per_unit,
                     int zero_off, const char *unit, int64_t *out_us)
{
    double v;
    if (cfg_parse_double(ld, e, &v) != 0) {
        return -1;
    }
    if (zero_off && v == 0.0) {
        *out_us = 0;
        return 0;
    }
    if (!(v >= lo) || !(v <= hi)) {
        cfg_key_error(ld, e, "%s is out of range (%g .. %g %s)", e->value, lo, hi, unit);
        return -1;
    }
    *out_us = (int64_t)(v * us_per_unit + 0.5);
    return 0;
}

int cfg_parse_bool(loader *ld, const entry *e, uint8_t *out)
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
    cfg_key_error(ld, e, "'%s' is not on or off (on, off, yes, no, true, false, 1, 0)", e->value);
    return -1;
}

/* Split a comma list in place; returns the number of items or -1 (reported). */
int cfg_split_list(loader *ld, const entry *e, char *buf, size_t size, char **items,
                      int max_items)
{
    int n = 0;
    char *p, *comma;
    cfg_copy_str(buf, size, e->value);
    p = buf;
    if (cfg_trim(p)[0] == '\0') {
        return 0;
    }
    for (;;) {
        char *item;
        comma = strchr(p, ',');
        if (comma != NULL) {
            *comma = '\0';
        }
        item = cfg_trim(p);
        if (item[0] == '\0') {
            cfg_key_error(ld, e, "empty item in the list '%s'", e->value);
            return -1;
        }
        if (n >= max_items) {
            cfg_key_error(ld, e, "too many items in '%s' (at most %d)", e->value, max_items);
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

int cfg_parse_vec3(loader *ld, const entry *e, rr_vec3 *out)
{
    char buf[VALUE_SIZE];
    char *items[3];
    double v[3];
    int i;
    char *end;
    if (cfg_split_list(ld, e, buf, sizeof buf, items, 3) != 3) {
        if (ld->n_err == 0u || ld->errs[ld->n_err - 1u].line != e->line) {
            cfg_key_error(ld, e, "'%s' is not three numbers x, y, z (metres)", e->value);
        }
        return -1;
    }
    for (i = 0; i < 3; ++i) {
        errno = 0;
        v[i] = strtod(items[i], &end);
        if (!cfg_is_decimal(items[i]) || end == items[i] || *end != '\0' || errno == ERANGE || !isfinite(v[i])) {
            cfg_key_error(ld, e, "'%s' is not three numbers x, y, z (metres)", e->value);
            return -1;
        }
    }
    out->x = (rr_real)v[0];
    out->y = (rr_real)v[1];
    out->z = (rr_real)v[2];
    return 0;
}

int cfg_valid_ifname(const char *s)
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
int cfg_kind_from_name(const char *name, rr_estimator_kind *kind)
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


