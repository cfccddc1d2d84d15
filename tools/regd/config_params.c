/*
 * regd configuration: the estimator keys ([estimator], [estimator.KIND],
 * [radar.N.estimator]), the [pairing] keys and the radars' site and noise,
 * all from the core's parameter table (radreg/params.h): which keys exist,
 * for which estimator, their type, whether a _deg variant is accepted, and
 * their domain (also in the error message and in --help).
 */
#define _DEFAULT_SOURCE 1

#include <math.h>
#include <string.h>

#include "config_internal.h"

#define ALL_KINDS ((1u << RR_EST_KIND_COUNT) - 1u)

static double shown(const rr_param *p, double v, int is_deg)
{
    return (is_deg && p->is_angle) ? v * 180.0 / M_PI : v;
}

static void add_number(char *buf, size_t size, size_t *len, const rr_param *p, double v,
                       int is_deg)
{
    int n;
    if (*len >= size) {
        return;
    }
    n = p->type == RR_PARAM_REAL ? snprintf(buf + *len, size - *len, "%g", shown(p, v, is_deg))
                                 : snprintf(buf + *len, size - *len, "%.0f", v);
    *len = n > 0 ? *len + (size_t)n : *len;
}

static void add_text(char *buf, size_t size, size_t *len, const char *s)
{
    int n;
    if (*len >= size) {
        return;
    }
    n = snprintf(buf + *len, size - *len, "%s", s);
    *len = n > 0 ? *len + (size_t)n : *len;
}

const char *regd_param_domain(const rr_param *p, int is_deg, char *buf, size_t size)
{
    const int lo = (p->bounds & RR_PARAM_NO_MIN) == 0u;
    const int hi = (p->bounds & RR_PARAM_NO_MAX) == 0u;
    const int lo_open = (p->bounds & RR_PARAM_MIN_OPEN) != 0u;
    const int hi_open = (p->bounds & RR_PARAM_MAX_OPEN) != 0u;
    const char *unit = (is_deg && p->is_angle) ? "deg" : p->unit;
    size_t len = 0;
    if (size == 0u) {
        return buf;
    }
    buf[0] = '\0';
    if (p->type == RR_PARAM_BOOL) {
        add_text(buf, size, &len, "on or off");
    } else if (lo && hi && !lo_open && !hi_open) {
        add_number(buf, size, &len, p, p->min, is_deg);
        add_text(buf, size, &len, " .. ");
        add_number(buf, size, &len, p, p->max, is_deg);
    } else {
        if (lo) {
            add_text(buf, size, &len, lo_open ? "> " : ">= ");
            add_number(buf, size, &len, p, p->min, is_deg);
        }
        if (hi) {
            add_text(buf, size, &len, lo ? (hi_open ? " and < " : " and <= ")
                                         : (hi_open ? "< " : "<= "));
            add_number(buf, size, &len, p, p->max, is_deg);
        }
    }
    if (unit[0] != '\0' && p->type != RR_PARAM_BOOL) {
        add_text(buf, size, &len, len > 0u ? " " : "");
        add_text(buf, size, &len, unit);
    }
    if (p->note[0] != '\0') {
        add_text(buf, size, &len, len > 0u ? "; " : "");
        add_text(buf, size, &len, p->note);
    }
    return buf;
}

/* The value of an entry of parameter p, _deg converted; 0, or -1 reported. */
static int param_value(loader *ld, const entry *e, const rr_param *p, int is_deg, double *v)
{
    if (p->type == RR_PARAM_BOOL) {
        uint8_t b;
        if (cfg_parse_bool(ld, e, &b) != 0) {
            return -1;
        }
        *v = (double)b;
        return 0;
    }
    if (p->type != RR_PARAM_REAL) {
        unsigned long u;
        if (cfg_parse_uint(ld, e, 0ul, 4294967295ul, &u) != 0) {
            return -1;
        }
        *v = (double)u;
        return 0;
    }
    if (cfg_parse_double(ld, e, v) != 0) {
        return -1;
    }
    if (is_deg) {
        *v = cfg_deg_to_rad(*v);
    }
    return 0;
}

/*
 * Apply one estimator key to n configurations (all of one kind), each
 * checked after the change; on any failure none of them changes.
 */
void cfg_apply_est_key(loader *ld, const entry *e, rr_estimator_config **cfgs, unsigned n,
                       rr_estimator_kind kind)
{
    char base[KEY_SIZE], domain[128];
    const int is_deg = cfg_split_deg(e->key, base, sizeof base);
    const rr_param *p = rr_param_find(base, RR_PARAM_KIND(kind));
    const rr_param *any = rr_param_find(base, ALL_KINDS);
    static rr_estimator_config tmp[RR_MAX_RADARS];
    double v;
    unsigned i;
    if (any == NULL || (is_deg && !any->is_angle)) {
        cfg_key_error(ld, e, "unknown estimator parameter");
        return;
    }
    if (p == NULL) {
        cfg_key_error(ld, e, "not a parameter of the %s estimator", rr_estimator_name(kind));
        return;
    }
    if (param_value(ld, e, p, is_deg, &v) != 0) {
        return;
    }
    for (i = 0; i < n && i < RR_MAX_RADARS; ++i) {
        tmp[i] = *cfgs[i];
        if (!rr_param_in_domain(p, v) || rr_estimator_config_set(&tmp[i], base, v) != RR_OK ||
            rr_estimator_config_check(&tmp[i]) != RR_OK) {
            cfg_key_error(ld, e, "%s is out of range for %s (%s)", e->value,
                          rr_estimator_name(kind), regd_param_domain(p, 0, domain, sizeof domain));
            return;
        }
    }
    for (i = 0; i < n && i < RR_MAX_RADARS; ++i) {
        *cfgs[i] = tmp[i];
    }
}

void cfg_apply_pairing_key(loader *ld, const entry *e, rr_pairing_config *pc)
{
    char base[KEY_SIZE], domain[128];
    const int is_deg = cfg_split_deg(e->key, base, sizeof base);
    const rr_param *p = rr_param_find(base, RR_PARAM_PAIRING);
    static rr_pairing_config tmp;
    double v;
    if (strcmp(e->key, "sample_method") == 0) {
        if (strcmp(e->value, "linearised") == 0 || strcmp(e->value, "linearized") == 0 ||
            strcmp(e->value, "0") == 0) {
            pc->sample.method = RR_SAMPLE_LINEARISED;
        } else if (strcmp(e->value, "exact") == 0 || strcmp(e->value, "1") == 0) {
            pc->sample.method = RR_SAMPLE_EXACT;
        } else {
            cfg_key_error(ld, e, "'%s' is not linearised or exact", e->value);
        }
        return;
    }
    if (p == NULL || (is_deg && !p->is_angle)) {
        cfg_key_error(ld, e, "unknown key");
        return;
    }
    if (param_value(ld, e, p, is_deg, &v) != 0) {
        return;
    }
    tmp = *pc;
    if (!rr_param_in_domain(p, v) || rr_pairing_config_set(&tmp, base, v) != RR_OK ||
        rr_pairing_config_check(&tmp) != RR_OK) {
        cfg_key_error(ld, e, "%s is out of range (%s)", e->value,
                      regd_param_domain(p, 0, domain, sizeof domain));
        return;
    }
    *pc = tmp;
}

int cfg_radar_value(loader *ld, const entry *e, const char *name, int is_deg, double *v)
{
    char domain[128];
    const rr_param *p = rr_param_find(name, RR_PARAM_RADAR);
    if (p == NULL) {
        return -1;
    }
    if (!rr_param_in_domain(p, *v)) {
        cfg_key_error(ld, e, "%s is out of range (%s)", e->value,
                      regd_param_domain(p, is_deg, domain, sizeof domain));
        return -1;
    }
    return 0;
}
