/*
 * regd: the radar bias registration daemon. Entry point: options, the
 * configuration, the state file, then the live loop (live.c) or the replay
 * loop (replay.c). The per-frame work is in pipeline.c.
 */
#define _GNU_SOURCE 1

#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sysexits.h>

#include "app.h"
#include "help.h"
#include "live.h"
#include "log.h"
#include "notify.h"
#include "radreg/can_codec.h"
#include "replay.h"
#include "sig.h"
#include "persist.h"
#include "stats.h"

static regd_app g_app;
static char g_err[REGD_ERR_SIZE];
static char g_text[4096];
static char g_out_buf[1u << 16];

static int usage_error(const char *msg)
{
    (void)fprintf(stderr, "regd: error: %s (regd --help for usage)\n", msg);
    return EX_USAGE;
}

/* Live, a reader follows the file (tail -f): whole lines as they come. In
 * replay, big blocks. */
static FILE *open_output(const char *path, char *buf, size_t size, int live)
{
    FILE *fp = (strcmp(path, "-") == 0) ? stdout : fopen(path, "w");
    if (fp == NULL) {
        regd_error("%s: cannot create: %s", path, strerror(errno));
        return NULL;
    }
    (void)setvbuf(fp, buf, live ? _IOLBF : _IOFBF, size);
    return fp;
}

/* 1 if both paths name one existing file (opening the output would empty the input). */
static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    if (strcmp(a, "-") == 0 || strcmp(b, "-") == 0 || stat(a, &sa) != 0 || stat(b, &sb) != 0) {
        return 0;
    }
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

static int parse_options(int argc, char **argv, regd_options *o)
{
    static const struct option longs[] = {
        {"config", required_argument, NULL, 'c'},
        {"replay", required_argument, NULL, 'r'},
        {"replay-out", required_argument, NULL, 'o'},
        {"estimates-out", required_argument, NULL, 'e'},
        {"state", required_argument, NULL, 's'},
        {"no-state", no_argument, NULL, 'N'},
        {"check-config", no_argument, NULL, 'C'},
        {"stats", no_argument, NULL, 'S'},
        {"syslog", no_argument, NULL, 'L'},
        {"verbose", no_argument, NULL, 'v'},
        {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},
        {NULL, 0, NULL, 0},
    };
    int c;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":c:r:o:e:s:vqhV", longs, NULL)) != -1) {
        switch (c) {
        case 'c': o->config_path = optarg; break;
        case 'r': o->replay_path = optarg; break;
        case 'o': o->replay_out = optarg; break;
        case 'e': o->estimates_out = optarg; break;
        case 's': o->state_path = optarg; break;
        case 'N': o->no_state = 1; break;
        case 'C': o->check_config = 1; break;
        case 'S': o->stats = 1; break;
        case 'L': o->use_syslog = 1; break;
        case 'v': o->verbosity++; break;
        case 'q': o->verbosity--; break;
        case 'h': regd_print_help(); return -1;
        case 'V':
            (void)printf("regd %s (radreg %s, rr_real %s, CAN protocol %u)\n", RR_VERSION_STRING,
                         rr_version(), rr_real_is_float() ? "float" : "double",
                         (unsigned)RR_CAN_PROTOCOL_VERSION);
            return -1;
        case ':':
            (void)snprintf(g_text, sizeof g_text, "option %s needs an argument", argv[optind - 1]);
            return usage_error(g_text);
        default:
            (void)snprintf(g_text, sizeof g_text, "unknown option %s", argv[optind - 1]);
            return usage_error(g_text);
        }
    }
    if (optind < argc) {
        (void)snprintf(g_text, sizeof g_text, "unexpected argument '%s'", argv[optind]);
        return usage_error(g_text);
    }
    if (o->config_path == NULL) {
        return usage_error("--config FILE is required");
    }
    if (o->replay_out != NULL && o->replay_path == NULL) {
        return usage_error("--replay-out needs --replay (live, frames go to the bus)");
    }
    if (o->no_state && o->state_path != NULL) {
        return usage_error("--state and --no-state exclude each other");
    }
    if (o->replay_path != NULL &&
        ((o->replay_out != NULL && same_file(o->replay_path, o->replay_out)) ||
         (o->estimates_out != NULL && same_file(o->replay_path, o->estimates_out)))) {
        return usage_error("an output file is the replay log itself");
    }
    return 0;
}

/* Load the configuration; 0, or EX_CONFIG with every problem logged. */
static int load_config(regd_app *app)
{
    char *line, *save = NULL;
    const uint64_t hash = regd_app_file_hash(app->opt.config_path);
    if (regd_config_load(&app->cfg[0], app->opt.config_path, g_err, sizeof g_err) != 0) {
        for (line = strtok_r(g_err, "\n", &save); line != NULL; line = strtok_r(NULL, "\n", &save)) {
            regd_error("%s", line);
        }
        regd_error("invalid configuration: not started");
        return EX_CONFIG;
    }
    app->cfg_file_hash = hash == regd_app_file_hash(app->opt.config_path) ? hash : 0u;
    return 0;
}

/* --estimates-out (or [regd] estimates_file) and --replay-out; 0, or
 * EX_CANTCREAT (logged). */
static int open_outputs(regd_app *app, FILE **replay_out)
{
    if (regd_app_open_estimates(app, 0) != 0) {
        return EX_CANTCREAT;
    }
    if (app->opt.replay_out != NULL) {
        *replay_out = open_output(app->opt.replay_out, g_out_buf, sizeof g_out_buf, 0);
        if (*replay_out == NULL) {
            return EX_CANTCREAT;
        }
    }
    return 0;
}

/* The last status line, output errors, --stats, closing; the exit status. */
static int finish(regd_app *app, FILE *replay_out, int status)
{
    regd_info("%s", regd_daemon_status_line(&app->d, g_text, sizeof g_text));
    (void)regd_app_write_metrics(app);
    if (app->estimates != NULL && (fflush(app->estimates) != 0 || ferror(app->estimates))) {
        regd_error("%s: write error", app->estimates_path);
        status = status == EX_OK ? EX_IOERR : status;
    }
    if (replay_out != NULL && (fflush(replay_out) != 0 || ferror(replay_out))) {
        regd_error("%s: write error", app->opt.replay_out);
        status = status == EX_OK ? EX_IOERR : status;
    }
    if (app->opt.stats) {
        regd_app_print_stats(app, app->opt.replay_path != NULL ? "replay" : "live");
    }
    if (app->estimates != NULL && app->estimates != stdout) {
        (void)fclose(app->estimates);
    }
    if (replay_out != NULL && replay_out != stdout) {
        (void)fclose(replay_out);
    }
    regd_info("stopped (exit status %d)", status);
    regd_log_close();
    return status;
}

int main(int argc, char **argv)
{
    regd_app *app = &g_app;
    regd_config *cfg = &app->cfg[0];
    FILE *replay_out = NULL;
    regd_sink sink = {NULL, NULL};
    char state_path[REGD_PATH_SIZE];
    char *line, *save = NULL;
    /* The handlers first (they only set flags): a SIGHUP or SIGUSR1 that
     * arrives during start-up must not kill regd (sig.h). */
    const int sig_rc = regd_signals_install();
    const int sig_errno = errno;
    int status, rc = parse_options(argc, argv, &app->opt);
    if (rc != 0) {
        return rc < 0 ? EX_OK : rc;
    }
    regd_log_open(app->opt.use_syslog, REGD_LOG_INFO);
    if (sig_rc != 0) {
        regd_error("cannot install signal handlers: %s", strerror(sig_errno));
        return EX_OSERR;
    }
    regd_notify_init();
    rc = load_config(app);
    if (rc != 0) {
        return rc;
    }
    app->cur = 0;
    regd_app_apply_log_level(app);
    if (app->opt.check_config) {
        (void)fputs(regd_config_summary(cfg, g_text, sizeof g_text), stdout);
        (void)printf("%s: ok\n", app->opt.config_path);
        return EX_OK;
    }
    (void)regd_config_summary(cfg, g_text, sizeof g_text);
    for (line = strtok_r(g_text, "\n", &save); line != NULL; line = strtok_r(NULL, "\n", &save)) {
        regd_info("%s", line);
    }
    regd_app_resolve(cfg->metrics_file, "STATE_DIRECTORY", app->metrics_path,
                     sizeof app->metrics_path);
    rc = open_outputs(app, &replay_out);
    if (rc != 0) {
        return rc;
    }
    if (app->opt.replay_path != NULL) {
        regd_replay_sink(app, &sink, replay_out);
    }
    regd_app_state_path(app, cfg, state_path, sizeof state_path);
    if (regd_daemon_init(&app->d, cfg, state_path, sink, app->estimates) != 0) {
        return EX_SOFTWARE;
    }
    if (state_path[0] != '\0') {
        const regd_save_hook hook = {regd_persist_hook, NULL};
        regd_daemon_set_save_hook(&app->d, hook);
        (void)regd_persist_load(&app->d, state_path, NULL, 0u, NULL);
    } else {
        regd_info("no state file: cold start, nothing will be saved");
    }

    if (app->opt.replay_path != NULL) {
        /* No interfaces in replay: ready once the state is loaded. */
        regd_notify_ready(regd_notify_status_text(&app->d, g_text, sizeof g_text));
        status = regd_run_replay(app);
    } else {
        app->run_start_ns = regd_mono_ns();
        app->run_start_cpu_s = regd_cpu_s();
        status = regd_run_live(app);
        app->run_end_ns = regd_mono_ns();
        app->run_end_cpu_s = regd_cpu_s();
    }

    return finish(app, replay_out, status);
}
