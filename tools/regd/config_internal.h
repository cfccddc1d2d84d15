/*
 * regd configuration loader, internals shared by its source files (not for
 * other modules: they use config.h):
 *   config_ini.c     the INI line reader (phase 1: file -> entries), errors
 *   config_values.c  value parsers (numbers, lists, booleans, names)
 *   config_params.c  the estimator and [pairing] keys, from the core's
 *                    parameter table (radreg/params.h)
 *   config.c         the loaders (phase 2: entries -> regd_config), queries,
 *                    the summary
 *   config_hash.c    the canonical hashes of a configuration
 */
#ifndef REGD_CONFIG_INTERNAL_H
#define REGD_CONFIG_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "config.h"
#include "log.h"

#define MAX_ENTRIES 512
#define MAX_SECTIONS 64
#define MAX_ERRORS 64
#define SECTION_SIZE 64 /* inih keeps 50 bytes of a section name (49 characters) */
#define KEY_SIZE 64
#define VALUE_SIZE 256
#define LINE_SIZE 1024
/* Shortest periods: regd's timers never spin, a value never rounds to 0. */
#define REGD_MIN_SAVE_PERIOD_S 0.01
#define REGD_MIN_BIAS_PERIOD_S 0.01
#define REGD_MIN_STALE_AFTER_S 0.001
#define REGD_MIN_PART_GAP_MS 0.001
#define INIH_SECTION_MAX 49
#define INIH_NAME_MAX 49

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

/* ---- errors and reading (config_ini.c) ---- */
void cfg_add_error(loader *ld, unsigned line, const char *fmt, ...) REGD_PRINTF(3, 4);
/** An error about one key: "[section] key: message". */
void cfg_key_error(loader *ld, const entry *e, const char *fmt, ...) REGD_PRINTF(3, 4);
/** Join the errors, sorted by line (stable), into err. */
void cfg_format_errors(loader *ld, char *err, size_t size);
const section *cfg_find_section(const loader *ld, const char *name);
char *cfg_trim(char *s);
/** Copy at most size-1 bytes of src and a NUL (size > 0). */
void cfg_copy_str(char *dst, size_t size, const char *src);
/** "noise_az_deg" -> base "noise_az", returns 1; otherwise the key itself, 0. */
int cfg_split_deg(const char *key, char *base, size_t size);
/** Phase 1: read ld->fp (opened) into entries and sections; errors in ld. */
void cfg_read(loader *ld);

/* ---- value parsers, 0 on success, -1 after reporting (config_values.c) ---- */
double cfg_deg_to_rad(double v);
int cfg_parse_double(loader *ld, const entry *e, double *out);
int cfg_parse_uint(loader *ld, const entry *e, unsigned long lo, unsigned long hi,
                   unsigned long *out);
int cfg_parse_range(loader *ld, const entry *e, double lo, double hi, int lo_open,
                    const char *unit, double *out);
/** 1 if s is a decimal number and nothing else (no hex, inf, nan, blanks). */
int cfg_is_decimal(const char *s);
/** A period in [lo, hi] units (or 0 when zero_off: off), to microseconds.
 *  lo keeps a non-zero value from rounding to 0 and a timer from spinning. */
int cfg_parse_period(loader *ld, const entry *e, double lo, double hi, double us_per_unit,
                     int zero_off, const char *unit, int64_t *out_us);
int cfg_parse_bool(loader *ld, const entry *e, uint8_t *out);
int cfg_split_list(loader *ld, const entry *e, char *buf, size_t size, char **items,
                   int max_items);
int cfg_parse_vec3(loader *ld, const entry *e, rr_vec3 *out);
int cfg_valid_ifname(const char *s);
/** Estimator kind from a name: case-insensitive, '_' accepted for '-'. */
int cfg_kind_from_name(const char *name, rr_estimator_kind *kind);

/* ---- parameter keys (config_params.c) ---- */
/** Apply one estimator key to n configurations (all of one kind). */
void cfg_apply_est_key(loader *ld, const entry *e, rr_estimator_config **cfgs, unsigned n,
                       rr_estimator_kind kind);
/** Apply one [pairing] key. */
void cfg_apply_pairing_key(loader *ld, const entry *e, rr_pairing_config *pc);
/** A [radar.N] value of parameter `name` (noise_r, noise_az, noise_el, a
 *  site coordinate) in the table's domain; 0, or -1 after reporting. */
int cfg_radar_value(loader *ld, const entry *e, const char *name, int is_deg, double *v);

#endif /* REGD_CONFIG_INTERNAL_H */
