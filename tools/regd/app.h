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
    regd_daemon d;
    FILE *estimates;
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

/** Print the --stats JSON line. */
void regd_app_print_stats(const regd_app *app, const char *mode);

#endif /* REGD_APP_H */
