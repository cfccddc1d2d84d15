/*
 * regd configuration: the INI file (parsed with libinih), validated into one
 * fixed-size struct. The format is documented in tools/regd/regd.ini (the
 * commented example) and docs/regd.md; `regd --help` summarises it.
 *
 * Loading never exits or logs: every problem becomes one line of the error
 * text, "FILE:LINE: [section] key: message" (FILE:LINE: [section]: ... for a
 * section, FILE: ... when there is no line), in file order, so a caller can
 * print them and a test can compare them.
 */
#ifndef REGD_CONFIG_H
#define REGD_CONFIG_H

#include <stddef.h>
#include <stdint.h>

#include "radreg/radreg.h"

#define REGD_MAX_COMPARE (RR_EST_KIND_COUNT - 1) /**< comparison estimators per radar */
#define REGD_MAX_EST (1 + REGD_MAX_COMPARE)       /**< estimators per radar, primary first */
#define REGD_IFNAME_SIZE 16                       /**< 15 characters + NUL (IFNAMSIZ; live.c checks) */
#define REGD_MAX_INPUTS 4                         /**< [can] input interfaces (live.c checks the driver takes them) */
#define REGD_PATH_SIZE 4096                       /**< Linux PATH_MAX: a longer path is refused, never cut */
#define REGD_NAME_SIZE 32
#define REGD_ERR_SIZE 8192                        /**< error text buffer a caller passes */

/** Form of the corrected plots ([output] corrected_frames). */
typedef enum regd_frames {
    REGD_FRAMES_SAME = 0,    /**< as the plot came: PlotA/B pair -> CorrPlotA/B, PlotFD -> CorrPlotFD */
    REGD_FRAMES_CLASSIC = 1, /**< always CorrPlotA/B pairs */
    REGD_FRAMES_FD = 2       /**< always CorrPlotFD */
} regd_frames;

/** When a plot is corrected ([output] correct_when). */
typedef enum regd_correct_when {
    REGD_CORRECT_VALID = 0, /**< only with a published estimate that is Valid (or Stale after Valid) */
    REGD_CORRECT_ALWAYS = 1 /**< with the last published estimate whatever its status (not Reset) */
} regd_correct_when;

typedef struct regd_config {
    char path[REGD_PATH_SIZE];            /**< the file it was loaded from */
    /* [regd] */
    uint8_t main_radar;
    char state_file[REGD_PATH_SIZE];      /**< "" = no state file */
    int64_t save_period_us;               /**< periodic save; 0 = only at stop */
    int log_level;                        /**< regd_log_level */
    char estimates_file[REGD_PATH_SIZE];  /**< JSON lines of the estimates; "" = none
                                               (--estimates-out overrides) */
    /* [metrics] */
    char metrics_file[REGD_PATH_SIZE];    /**< Prometheus text file; "" = none */
    int64_t metrics_period_us;            /**< rewrite period */
    /* [radar.N] */
    uint32_t radar_mask;                  /**< bit N: radar N configured (main included) */
    char radar_name[RR_MAX_RADARS][REGD_NAME_SIZE];
    /* [can] */
    char input[REGD_MAX_INPUTS][REGD_IFNAME_SIZE];
    uint8_t n_input;
    char output[REGD_IFNAME_SIZE];
    uint8_t fd;                           /**< open interfaces in CAN FD mode where possible */
    uint8_t restart_on_bus_off;           /**< restart a bus-off controller (CAP_NET_ADMIN) */
    int64_t part_gap_us;                  /**< plot assembler: longest A -> B gap; 0 = no limit */
    int32_t rcvbuf_bytes;                 /**< SO_RCVBUF; 0 = kernel default */
    /* [output] */
    int64_t bias_period_us;               /**< bias publication period */
    uint8_t corrected_plots;              /**< publish corrected plots */
    regd_frames corrected_frames;
    regd_correct_when correct_when;
    uint8_t forward_main;                 /**< also republish the main radar's plots (unchanged) */
    uint8_t heartbeat;                    /**< publish the heartbeat burst every second */
    /* [status] */
    uint32_t valid_min_samples;
    double valid_min_quality;
    double invalid_quality;
    int64_t stale_after_us;
    int64_t no_sample_warn_us;            /**< warn when a radar's plots give no sample this long;
                                               0: off. [status] no_sample_warn_s, default 60 s */
    /* estimation: [pairing], [estimator], [estimator.<kind>], [radar.N.estimator] */
    rr_pairing_config pairing;            /**< sites, noise, engine, primary estimator per radar */
    rr_estimator_kind primary;
    uint8_t n_compare;
    rr_estimator_kind compare[REGD_MAX_COMPARE];
    rr_estimator_config compare_cfg[RR_MAX_RADARS][REGD_MAX_COMPARE];
} regd_config;

/**
 * Load and validate `path`. Returns 0 and fills *cfg, or -1 with the
 * problems in `err` (one per line, '\n'-separated, NUL-terminated; at most
 * err_size bytes, truncated with "..." if longer). *cfg is undefined after
 * an error: load into a scratch struct when the old one must survive.
 */
int regd_config_load(regd_config *cfg, const char *path, char *err, size_t err_size);

/** The estimator configuration of radar `radar`'s estimator of kind
 *  `kind` (primary or comparison), or NULL if it has none. */
const rr_estimator_config *regd_config_estimator(const regd_config *cfg, uint8_t radar,
                                                 rr_estimator_kind kind);

/**
 * Hash (64-bit FNV-1a over a canonical encoding) of everything that gives an
 * estimator state of radar `radar` its meaning: the main radar's id, the
 * sites of `radar` and of the main radar, the sample method, and the
 * estimator configuration `ec` (kind and every parameter). Two
 * configurations with equal hashes may share estimator states: the state
 * file and a SIGHUP reload keep a state only when it is unchanged.
 */
uint64_t regd_config_reg_hash(const regd_config *cfg, uint8_t radar,
                              const rr_estimator_config *ec);

/** Canonical hash of an estimator configuration alone (part of the above). */
uint64_t regd_estimator_config_hash(const rr_estimator_config *ec);

/** Estimators of radar `radar` in publication order: the primary first,
 *  then the comparisons in `compare` order. Returns their number (0 for the
 *  main radar or an unconfigured one). */
unsigned regd_config_estimators(const regd_config *cfg, uint8_t radar,
                                rr_estimator_kind kinds[REGD_MAX_EST]);

/** The domain of a parameter of the core's table as configuration text,
 *  e.g. "> 0 and <= 1", "1 .. 512", ">= 0 sample sigmas; 0: off"; in
 *  degrees when is_deg and the parameter is an angle. Returns buf. */
const char *regd_param_domain(const rr_param *p, int is_deg, char *buf, size_t size);

/** Print a summary (radars, estimators, interfaces, outputs) as lines of
 *  text into buf; returns buf. */
const char *regd_config_summary(const regd_config *cfg, char *buf, size_t size);

#endif /* REGD_CONFIG_H */
