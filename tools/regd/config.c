/*
 * regd configuration loader (config.h), phase 2 and the queries.
 *
 * Two phases. Phase 1 (config_ini.c) reads the file through libinih
 * (ini_parse_stream with our own line reader, which numbers the lines,
 * records the section headers and rejects lines inih would silently
 * misread) and stores every key with its line. Phase 2 (here) builds the
 * configuration in a fixed order, whatever the order in the file: [regd],
 * the radars, [estimator] kind, [pairing], the estimator parameters, the
 * comparisons, then [can], [output], [status]. Every key is range-checked as
 * it is applied, so an error names its key. The estimator and [pairing]
 * keys and their domains are the core's parameter table (config_params.c).
 */
#define _DEFAULT_SOURCE 1

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "config_internal.h"
#include "radreg/can_codec.h"

#define DEG (M_PI / 180.0)
#define KIND_NAMES "igmsr, msr, ls, rls, kf, igmsr-t, cvkf, igmsr-a"

static loader g_ld;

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
            strcmp(n, "estimator") == 0 || strcmp(n, "metrics") == 0) {
            continue;
        }
        if (strncmp(n, "estimator.", 10) == 0) {
            if (cfg_kind_from_name(n + 10, &kind) != 0) {
                cfg_add_error(ld, ld->sec[i].line, "[%s]: unknown estimator '%s' (known: " KIND_NAMES
                          ")", n, n + 10);
            }
            continue;
        }
        r = radar_section(n, &suffix);
        if (r >= 0 && (suffix[0] == '\0' || strcmp(suffix, ".estimator") == 0)) {
            if (r >= (int)RR_MAX_RADARS) {
                cfg_add_error(ld, ld->sec[i].line, "[%s]: radar id out of range (0 .. %d)", n,
                          (int)RR_MAX_RADARS - 1);
            }
            continue;
        }
        cfg_add_error(ld, ld->sec[i].line,
                  "[%s]: unknown section (known: regd, can, output, status, metrics, pairing, estimator, "
                  "estimator.<kind>, radar.<id>, radar.<id>.estimator)",
                  n);
    }
}

/* [metrics]: the Prometheus text file (metrics.h). */
static void load_metrics(loader *ld, regd_config *cfg)
{
    unsigned i;
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        double v;
        if (strcmp(e->section, "metrics") != 0) {
            continue;
        }
        if (strcmp(e->key, "file") == 0) {
            if (strlen(e->value) >= sizeof cfg->metrics_file - 16u) {
                cfg_key_error(ld, e, "path too long");
            } else {
                cfg_copy_str(cfg->metrics_file, sizeof cfg->metrics_file, e->value);
            }
        } else if (strcmp(e->key, "period_s") == 0) {
            if (cfg_parse_range(ld, e, 0.1, 3600.0, 0, "s", &v) == 0) {
                cfg->metrics_period_us = (int64_t)(v * 1e6 + 0.5);
            }
        } else {
            cfg_key_error(ld, e, "unknown key");
        }
    }
}

static void missing_key(loader *ld, const char *sec, const char *key)
{
    const section *s = cfg_find_section(ld, sec);
    cfg_add_error(ld, s != NULL ? s->line : 0u, "[%s] %s: required key missing", sec, key);
}

static void unknown_key(loader *ld, const entry *e)
{
    cfg_key_error(ld, e, "unknown key");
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
        if (!in_section(e, "regd")) {
            continue;
        }
        if (strcmp(e->key, "main_radar") == 0) {
            if (cfg_parse_uint(ld, e, 0ul, (unsigned long)RR_MAX_RADARS - 1ul, &u) == 0) {
                cfg->main_radar = (uint8_t)u;
                *have_main = 1;
            } else {
                *have_main = -1;
            }
        } else if (strcmp(e->key, "state_file") == 0) {
            if (strlen(e->value) >= sizeof cfg->state_file - 8u) {
                cfg_key_error(ld, e, "path too long");
            } else {
                cfg_copy_str(cfg->state_file, sizeof cfg->state_file, e->value);
            }
        } else if (strcmp(e->key, "estimates_file") == 0) {
            if (strlen(e->value) >= sizeof cfg->estimates_file - 8u) {
                cfg_key_error(ld, e, "path too long");
            } else {
                cfg_copy_str(cfg->estimates_file, sizeof cfg->estimates_file, e->value);
            }
        } else if (strcmp(e->key, "save_period_s") == 0) {
            (void)cfg_parse_period(ld, e, REGD_MIN_SAVE_PERIOD_S, 86400.0, 1e6, 1,
                                   "s; 0: only at stop", &cfg->save_period_us);
        } else if (strcmp(e->key, "log_level") == 0) {
            regd_log_level lvl;
            if (regd_log_level_from_name(e->value, &lvl) != 0) {
                cfg_key_error(ld, e, "'%s' is not error, warning, info or debug", e->value);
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
/* Every coordinate of a site in the table's domain (reported once). */
static int site_in_domain(loader *ld, const entry *e, const rr_vec3 *s)
{
    double c[3];
    unsigned i;
    c[0] = (double)s->x;
    c[1] = (double)s->y;
    c[2] = (double)s->z;
    for (i = 0; i < 3u; ++i) {
        if (cfg_radar_value(ld, e, "site", 0, &c[i]) != 0) {
            return 0;
        }
    }
    return 1;
}

static unsigned load_radars(loader *ld, regd_config *cfg, rr_vec3 *sites, rr_sph *noises)
{
    unsigned r, i, count = 0;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        char sec[SECTION_SIZE];
        uint8_t have[4] = {0u, 0u, 0u, 0u}; /* site, noise r, az, el */
        static const char *const names[4] = {"site", "noise_r", "noise_az", "noise_el"};
        unsigned k;
        (void)snprintf(sec, sizeof sec, "radar.%u", r);
        if (cfg_find_section(ld, sec) == NULL) {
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
            is_deg = cfg_split_deg(e->key, base, sizeof base);
            if (strcmp(e->key, "name") == 0) {
                if (strlen(e->value) >= REGD_NAME_SIZE) {
                    cfg_key_error(ld, e, "longer than %d characters", REGD_NAME_SIZE - 1);
                } else {
                    cfg_copy_str(cfg->radar_name[r], sizeof cfg->radar_name[r], e->value);
                }
            } else if (strcmp(e->key, "site") == 0) {
                have[0] = 2u;
                if (cfg_parse_vec3(ld, e, &sites[r]) == 0 && site_in_domain(ld, e, &sites[r])) {
                    have[0] = 1u;
                }
            } else if (strcmp(e->key, "noise_r") == 0) {
                have[1] = 2u;
                if (cfg_parse_double(ld, e, &v) == 0 && cfg_radar_value(ld, e, "noise_r", 0, &v) == 0) {
                    noises[r].r = (rr_real)v;
                    have[1] = 1u;
                }
            } else if (strcmp(base, "noise_az") == 0 || strcmp(base, "noise_el") == 0) {
                const int az = base[6] == 'a';
                have[az ? 2 : 3] = 2u;
                int ok = cfg_parse_double(ld, e, &v) == 0;
                if (ok && is_deg) {
                    v = cfg_deg_to_rad(v);
                }
                if (ok && cfg_radar_value(ld, e, base, is_deg, &v) == 0) {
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
                const section *s = cfg_find_section(ld, sec);
                cfg_add_error(ld, s->line, "[%s] %s: required key missing%s", sec, names[k],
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
            if (cfg_kind_from_name(e->value, &cfg->primary) != 0) {
                cfg_key_error(ld, e, "unknown estimator '%s' (known: " KIND_NAMES ")", e->value);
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
        n = cfg_split_list(ld, e, buf, sizeof buf, items, REGD_MAX_EST + 1);
        for (j = 0; j < n; ++j) {
            rr_estimator_kind k;
            if (cfg_kind_from_name(items[j], &k) != 0) {
                cfg_key_error(ld, e, "unknown estimator '%s' (known: " KIND_NAMES ")", items[j]);
                return;
            }
            if (k == cfg->primary) {
                cfg_key_error(ld, e, "%s is the primary estimator ([estimator] kind)",
                          rr_estimator_name(k));
                return;
            }
            for (m = 0; m < (int)cfg->n_compare; ++m) {
                if (cfg->compare[m] == k) {
                    cfg_key_error(ld, e, "%s listed twice", rr_estimator_name(k));
                    return;
                }
            }
            cfg->compare[cfg->n_compare++] = k;
        }
    }
}

/* [radar.N.estimator]: one radar's primary. */
static void load_radar_estimators(loader *ld, regd_config *cfg)
{
    unsigned i, r;
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        char sec[SECTION_SIZE];
        const section *s;
        rr_estimator_config *one[1];
        (void)snprintf(sec, sizeof sec, "radar.%u.estimator", r);
        s = cfg_find_section(ld, sec);
        if (s == NULL) {
            continue;
        }
        if ((cfg->radar_mask & (1u << r)) == 0u) {
            cfg_add_error(ld, s->line, "[%s]: radar %u is not configured (no [radar.%u])", sec, r,
                          r);
            continue;
        }
        if (r == cfg->main_radar) {
            cfg_add_error(ld, s->line, "[%s]: radar %u is the main radar, it has no estimator",
                          sec, r);
            continue;
        }
        one[0] = &cfg->pairing.estimator[r];
        for (i = 0; i < ld->n_ent; ++i) {
            const entry *e = &ld->ent[i];
            if (!in_section(e, sec)) {
                continue;
            }
            if (strcmp(e->key, "kind") == 0 || strcmp(e->key, "compare") == 0) {
                cfg_key_error(ld, e, "only in [estimator] (every radar has the same estimators)");
                continue;
            }
            cfg_apply_est_key(ld, e, one, 1u, cfg->primary);
        }
    }
}

/* Comparisons: defaults from each radar's sample noise, then [estimator.<kind>]. */
static void load_comparisons(loader *ld, regd_config *cfg)
{
    unsigned i, r, c;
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
                cfg_kind_from_name(ld->sec[i].name + 10, &k) != 0 || k != cfg->compare[c]) {
                continue;
            }
            for (j = 0; j < ld->n_ent; ++j) {
                if (in_section(&ld->ent[j], ld->sec[i].name)) {
                    cfg_apply_est_key(ld, &ld->ent[j], cs, n, k);
                }
            }
        }
    }
}

/* [estimator.<kind>] for a kind that is not compared. */
static void check_compare_sections(loader *ld, const regd_config *cfg)
{
    unsigned i;
    for (i = 0; i < ld->n_sec; ++i) {
        rr_estimator_kind k;
        unsigned j;
        int found = 0;
        if (strncmp(ld->sec[i].name, "estimator.", 10) != 0 ||
            cfg_kind_from_name(ld->sec[i].name + 10, &k) != 0) {
            continue;
        }
        for (j = 0; j < cfg->n_compare; ++j) {
            found |= cfg->compare[j] == k;
        }
        if (!found) {
            cfg_add_error(ld, ld->sec[i].line,
                          "[%s]: %s is not in [estimator] compare (the primary's parameters go in "
                          "[estimator])",
                          ld->sec[i].name, rr_estimator_name(k));
        }
    }
}

static void load_estimation(loader *ld, regd_config *cfg)
{
    unsigned i, r;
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
            cfg_apply_pairing_key(ld, &ld->ent[i], &cfg->pairing);
        }
    }
    /* [estimator]: the primary of every registered radar */
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        if (!in_section(e, "estimator") || strcmp(e->key, "kind") == 0 ||
            strcmp(e->key, "compare") == 0) {
            continue;
        }
        cfg_apply_est_key(ld, e, all, n_all, cfg->primary);
    }
    load_radar_estimators(ld, cfg);
    load_comparisons(ld, cfg);
    check_compare_sections(ld, cfg);
}

/* [can] input: 1 if the interfaces were taken, -1 after reporting. */
static int load_inputs(loader *ld, const entry *e, regd_config *cfg)
{
    char buf[VALUE_SIZE];
    char *items[REGD_MAX_INPUTS + 1];
    const int n = cfg_split_list(ld, e, buf, sizeof buf, items, REGD_MAX_INPUTS);
    int j, m;
    if (n == 0) {
        cfg_key_error(ld, e, "no interface named");
    }
    for (j = 0; j < n; ++j) {
        if (!cfg_valid_ifname(items[j])) {
            cfg_key_error(ld, e, "'%s' is not an interface name (1 .. 15 characters)", items[j]);
            return -1;
        }
        for (m = 0; m < j; ++m) {
            if (strcmp(items[m], items[j]) == 0) {
                cfg_key_error(ld, e, "%s listed twice", items[j]);
                return -1;
            }
        }
        cfg_copy_str(cfg->input[j], sizeof cfg->input[j], items[j]);
    }
    if (n <= 0) {
        return -1;
    }
    cfg->n_input = (uint8_t)n;
    return 1;
}

static void check_output(loader *ld, regd_config *cfg);

static void load_can(loader *ld, regd_config *cfg)
{
    unsigned i;
    int have_input = 0;
    for (i = 0; i < ld->n_ent; ++i) {
        const entry *e = &ld->ent[i];
        unsigned long u;
        if (!in_section(e, "can")) {
            continue;
        }
        if (strcmp(e->key, "input") == 0) {
            have_input = load_inputs(ld, e, cfg);
        } else if (strcmp(e->key, "output") == 0) {
            if (!cfg_valid_ifname(e->value)) {
                cfg_key_error(ld, e, "'%s' is not an interface name (1 .. 15 characters)", e->value);
            } else {
                cfg_copy_str(cfg->output, sizeof cfg->output, e->value);
            }
        } else if (strcmp(e->key, "fd") == 0) {
            (void)cfg_parse_bool(ld, e, &cfg->fd);
        } else if (strcmp(e->key, "restart_on_bus_off") == 0) {
            (void)cfg_parse_bool(ld, e, &cfg->restart_on_bus_off);
        } else if (strcmp(e->key, "part_gap_ms") == 0) {
            (void)cfg_parse_period(ld, e, REGD_MIN_PART_GAP_MS, 10000.0, 1e3, 1,
                                   "ms; 0: no limit", &cfg->part_gap_us);
        } else if (strcmp(e->key, "rcvbuf_kib") == 0) {
            if (cfg_parse_uint(ld, e, 0ul, 65536ul, &u) == 0) {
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
    check_output(ld, cfg);
}

/* The output defaults to the first input; inputs and output fit the bus. */
static void check_output(loader *ld, regd_config *cfg)
{
    unsigned i;
    if (cfg->output[0] == '\0') {
        cfg_copy_str(cfg->output, sizeof cfg->output, cfg->input[0]);
    } else {
        unsigned n = cfg->n_input, j;
        int found = 0;
        for (j = 0; j < cfg->n_input; ++j) {
            found |= strcmp(cfg->input[j], cfg->output) == 0;
        }
        if (!found && n + 1u > REGD_MAX_INPUTS) {
            for (i = 0; i < ld->n_ent; ++i) {
                if (in_section(&ld->ent[i], "can") && strcmp(ld->ent[i].key, "output") == 0) {
                    cfg_key_error(ld, &ld->ent[i], "too many interfaces (inputs and output: at most %d)",
                              REGD_MAX_INPUTS);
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
        if (!in_section(e, "output")) {
            continue;
        }
        if (strcmp(e->key, "bias_period_s") == 0) {
            (void)cfg_parse_period(ld, e, REGD_MIN_BIAS_PERIOD_S, 3600.0, 1e6, 0, "s",
                                   &cfg->bias_period_us);
        } else if (strcmp(e->key, "corrected_plots") == 0) {
            (void)cfg_parse_bool(ld, e, &cfg->corrected_plots);
        } else if (strcmp(e->key, "corrected_frames") == 0) {
            if (strcmp(e->value, "same") == 0) {
                cfg->corrected_frames = REGD_FRAMES_SAME;
            } else if (strcmp(e->value, "classic") == 0) {
                cfg->corrected_frames = REGD_FRAMES_CLASSIC;
            } else if (strcmp(e->value, "fd") == 0) {
                cfg->corrected_frames = REGD_FRAMES_FD;
                if (!cfg->fd) {
                    cfg_key_error(ld, e, "fd needs [can] fd = on");
                }
            } else {
                cfg_key_error(ld, e, "'%s' is not same, classic or fd", e->value);
            }
        } else if (strcmp(e->key, "correct_when") == 0) {
            if (strcmp(e->value, "valid") == 0) {
                cfg->correct_when = REGD_CORRECT_VALID;
            } else if (strcmp(e->value, "always") == 0) {
                cfg->correct_when = REGD_CORRECT_ALWAYS;
            } else {
                cfg_key_error(ld, e, "'%s' is not valid or always", e->value);
            }
        } else if (strcmp(e->key, "forward_main") == 0) {
            (void)cfg_parse_bool(ld, e, &cfg->forward_main);
        } else if (strcmp(e->key, "heartbeat") == 0) {
            (void)cfg_parse_bool(ld, e, &cfg->heartbeat);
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
            if (cfg_parse_uint(ld, e, 1ul, 1000000000ul, &u) == 0) {
                cfg->valid_min_samples = (uint32_t)u;
            }
        } else if (strcmp(e->key, "valid_min_quality") == 0) {
            if (cfg_parse_range(ld, e, 0.0, 1.0, 0, "", &v) == 0) {
                cfg->valid_min_quality = v;
            }
        } else if (strcmp(e->key, "invalid_quality") == 0) {
            if (cfg_parse_range(ld, e, 0.0, 1.0, 0, "", &v) == 0) {
                cfg->invalid_quality = v;
                inv = e;
            }
        } else if (strcmp(e->key, "stale_after_s") == 0) {
            (void)cfg_parse_period(ld, e, REGD_MIN_STALE_AFTER_S, 86400.0, 1e6, 0, "s",
                                   &cfg->stale_after_us);
        } else if (strcmp(e->key, "no_sample_warn_s") == 0) { /* regd's own: 0 turns it off */
            (void)cfg_parse_period(ld, e, 1.0, 86400.0, 1e6, 1, "s", &cfg->no_sample_warn_us);
        } else {
            unknown_key(ld, e);
        }
    }
    if (cfg->invalid_quality > cfg->valid_min_quality) {
        if (inv != NULL) {
            cfg_key_error(ld, inv, "%g is above valid_min_quality (%g)", cfg->invalid_quality,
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
    cfg->metrics_period_us = 15 * 1000000ll;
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
    cfg->no_sample_warn_us = 60 * 1000000ll;
}

int regd_config_load(regd_config *cfg, const char *path, char *err, size_t err_size)
{
    loader *ld = &g_ld;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    int have_main, fd;
    unsigned n_radars, i;
    struct stat st;
    memset(&st, 0, sizeof st);
    memset(ld, 0, sizeof *ld);
    memset(sites, 0, sizeof sites);
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        noises[i].r = noises[i].az = noises[i].el = (rr_real)1;
    }
    ld->path = path;
    set_defaults(cfg);
    cfg_copy_str(cfg->path, sizeof cfg->path, path);
    /* O_NONBLOCK: a FIFO given as the file must not block the start-up. */
    fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        cfg_add_error(ld, 0u, "cannot open: %s", strerror(errno));
        cfg_format_errors(ld, err, err_size);
        return -1;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        cfg_add_error(ld, 0u, "not a regular file (%s)",
                      S_ISDIR(st.st_mode) ? "a directory" : S_ISFIFO(st.st_mode) ? "a FIFO"
                                                          : "a device or socket");
        (void)close(fd);
        cfg_format_errors(ld, err, err_size);
        return -1;
    }
    ld->fp = fdopen(fd, "r");
    if (ld->fp == NULL) {
        cfg_add_error(ld, 0u, "cannot open: %s", strerror(errno));
        (void)close(fd);
        cfg_format_errors(ld, err, err_size);
        return -1;
    }
    cfg_read(ld);
    (void)fclose(ld->fp);
    ld->fp = NULL;
    if (ld->n_err > 0u) {
        cfg_format_errors(ld, err, err_size);
        return -1;
    }

    check_sections(ld);
    load_regd(ld, cfg, &have_main);
    n_radars = load_radars(ld, cfg, sites, noises);
    if (n_radars < 2u) {
        cfg_add_error(ld, 0u, "at least two [radar.<id>] sections are needed (found %u)", n_radars);
    }
    if (have_main == 1 && (cfg->radar_mask & (1u << cfg->main_radar)) == 0u) {
        for (i = 0; i < ld->n_ent; ++i) {
            if (in_section(&ld->ent[i], "regd") && strcmp(ld->ent[i].key, "main_radar") == 0) {
                cfg_key_error(ld, &ld->ent[i], "radar %u is not configured (no [radar.%u] section)",
                          (unsigned)cfg->main_radar, (unsigned)cfg->main_radar);
            }
        }
    }
    load_estimator_kinds(ld, cfg);
    if (ld->n_err == 0u) {
        if (rr_pairing_config_default(&cfg->pairing, cfg->radar_mask, cfg->main_radar, sites,
                                      noises, cfg->primary) != RR_OK) {
            cfg_add_error(ld, 0u, "the radreg core refused the radar configuration");
        } else {
            load_estimation(ld, cfg);
            if (ld->n_err == 0u && rr_pairing_config_check(&cfg->pairing) != RR_OK) {
                cfg_add_error(ld, 0u, "the radreg core refused the configuration "
                                  "(rr_pairing_config_check)");
            }
        }
    }
    load_can(ld, cfg);
    load_output(ld, cfg);
    load_status(ld, cfg);
    load_metrics(ld, cfg);
    if (ld->n_err > 0u) {
        cfg_format_errors(ld, err, err_size);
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
    if (cfg->estimates_file[0] != '\0') {
        APPEND("estimates: %s (reopened on SIGHUP)\n", cfg->estimates_file);
    }
    if (cfg->metrics_file[0] != '\0') {
        APPEND("metrics: %s, every %g s\n", cfg->metrics_file, (double)cfg->metrics_period_us / 1e6);
    }
#undef APPEND
    return buf;
}

