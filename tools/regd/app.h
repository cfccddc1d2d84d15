/*
 * regd application state shared by main.c, live.c and replay.c: the command
 * line options, the two configuration buffers (current and reload target),
 * the daemon and its output files, and the handling of SIGHUP / SIGUSR1.
 */
#ifndef REGD_APP_H
#define REGD_APP_H

#include <stdio.h>

#include "config.h"
#include "pipeline.h"

typedef struct regd_options {
    const char *config_path;   /**< --config */
    const char *replay_path;   /**< --replay ("-": stdin), NULL: live */
    const char *replay_out;    /**< --replay-out ("-": stdout) */
    const char *estimates_out; /**< --estimates-out ("-": stdout) */
    const char *state_path;    /**< --state: overrides [regd] state_file */
    int no_state;              /**< --no-state: neither load nor save */
    int stats;                 /**< --stats: throughput and latency JSON on stdout at exit */
    int use_syslog;            /**< --syslog */
    int verbosity;             /**< -q: -1, default 0, -v: 1 */
    int check_config;          /**< --check-config */
    int allow_root;            /**< --allow-root: run live as root (refused otherwise) */
} regd_options;

typedef struct regd_app {
    regd_options opt;
    regd_config cfg[2];
    unsigned cur;              /**< index of the configuration in use */
    uint64_t cfg_file_hash;    /**< regd_app_file_hash of the file in use; 0: unknown */
    regd_daemon d;
    FILE *estimates;
    char estimates_path[REGD_PATH_SIZE]; /**< the estimates file in use ("" : none, "-": stdout) */
    char metrics_path[REGD_PATH_SIZE];   /**< the metrics file in use ("": none) */
    int64_t metrics_next_us;   /**< CLOCK_MONOTONIC of the next metrics write */
    int64_t status_next_us;    /**< CLOCK_MONOTONIC of the next sd_notify STATUS= */
    int64_t run_start_ns;      /**< first frame read (for --stats) */
    int64_t run_end_ns;        /**< last frame handled */
    double run_start_cpu_s;    /**< process CPU time at run_start_ns */
    double run_end_cpu_s;      /**< process CPU time at run_end_ns */
} regd_app;

/** Log level from the configuration and -q / -v. */
void regd_app_apply_log_level(const regd_app *app);

/** The state path in force: --no-state, --state, or [regd] state_file
 *  (relative paths are taken in $STATE_DIRECTORY when systemd sets it).
 *  0, or -1 when it does not fit `size` with room for ".lock" (out = ""). */
int regd_app_state_path(const regd_app *app, const regd_config *cfg, char *out, size_t size);

/** Act on SIGHUP (reload) and SIGUSR1 (status line). Returns 1 when SIGTERM
 *  or SIGINT asked to stop, 0 otherwise. */
int regd_app_poll_signals(regd_app *app);

/** Reload the configuration file: an invalid file is logged and ignored. */
void regd_app_reload(regd_app *app);

/** FNV-1a 64 of a file's bytes (0 if it cannot be read): a reload of a file
 *  whose content is unchanged rebuilds nothing. */
uint64_t regd_app_file_hash(const char *path);

/** Resolve an output path of the configuration: absolute as it is, relative
 *  in the first directory of the environment variable `dir_env` (systemd's
 *  LOGS_DIRECTORY, STATE_DIRECTORY) when set, else in the working directory. */
void regd_app_resolve(const char *path, const char *dir_env, char *out, size_t size);

/** Open the estimates file in force (--estimates-out, else [regd]
 *  estimates_file; "" : none). reopen: close the current one first and open
 *  in append mode (SIGHUP, after logrotate renamed it). 0, or -1 (logged). */
int regd_app_open_estimates(regd_app *app, int reopen);

/** The estimates file at `path` ("-": standard output), a regular file or a
 *  new path only (never blocks, never replaces a node), truncated unless
 *  `append`; write errors are counted and logged as they happen (main.c).
 *  NULL (logged) if it cannot be opened. */
FILE *regd_open_estimates_file(regd_app *app, const char *path, int append);

/** Work of the main loop besides frames: the watchdog ping, the STATUS=
 *  line, the metrics file when due. now_us: CLOCK_MONOTONIC. */
void regd_app_housekeeping(regd_app *app, int64_t now_us);

/** Write the metrics file now (if one is configured); 0, or -1 (logged). */
int regd_app_write_metrics(regd_app *app);

/** Print the --stats JSON line. */
void regd_app_print_stats(const regd_app *app, const char *mode);

#endif /* REGD_APP_H */
