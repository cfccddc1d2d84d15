/* regd signal handling, reload and --stats (app.h). */
#define _DEFAULT_SOURCE 1

#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

#include "app.h"
#include "log.h"
#include "metrics.h"
#include "notify.h"
#include "sig.h"
#include "stats.h"

void regd_app_apply_log_level(const regd_app *app)
{
    int lvl = app->cfg[app->cur].log_level + app->opt.verbosity;
    if (lvl < (int)REGD_LOG_ERROR) {
        lvl = (int)REGD_LOG_ERROR;
    }
    if (lvl > (int)REGD_LOG_DEBUG) {
        lvl = (int)REGD_LOG_DEBUG;
    }
    regd_log_set_level((regd_log_level)lvl);
}

int regd_app_state_path(const regd_app *app, const regd_config *cfg, char *out, size_t size)
{
    const char *p = app->opt.state_path != NULL ? app->opt.state_path : cfg->state_file;
    const char *dir = getenv("STATE_DIRECTORY");
    int n = 0;
    if (app->opt.no_state || p == NULL || p[0] == '\0') {
        out[0] = '\0';
        return 0;
    } else if (p[0] != '/' && app->opt.state_path == NULL && dir != NULL && dir[0] != '\0') {
        /* systemd's StateDirectory= may list several, colon-separated: use the first. */
        const char *colon = strchr(dir, ':');
        const int len = colon != NULL ? (int)(colon - dir) : (int)strlen(dir);
        n = snprintf(out, size, "%.*s/%s", len, dir, p);
    } else {
        n = snprintf(out, size, "%s", p);
    }
    /* Room for ".lock" too: a path that does not fit is refused, never cut. */
    if (n < 0 || (size_t)n + 6u > size) {
        out[0] = '\0';
        return -1;
    }
    return 0;
}

uint64_t regd_app_file_hash(const char *path)
{
    static unsigned char buf[65536];
    uint64_t h = 0xcbf29ce484222325ull;
    size_t n, i;
    int bad;
    struct stat st;
    FILE *fp;
    /* never blocks (a FIFO) and reads only a regular file: the loader
     * refuses anything else with its own message */
    const int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        return 0u;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || (fp = fdopen(fd, "rb")) == NULL) {
        (void)close(fd);
        return 0u;
    }
    while ((n = fread(buf, 1, sizeof buf, fp)) > 0u) {
        for (i = 0; i < n; ++i) {
            h = (h ^ buf[i]) * 0x100000001b3ull;
        }
    }
    bad = ferror(fp);
    (void)fclose(fp);
    return (bad || h == 0u) ? 0u : h;
}

void regd_app_resolve(const char *path, const char *dir_env, char *out, size_t size)
{
    const char *dir = dir_env != NULL ? getenv(dir_env) : NULL;
    if (path[0] != '\0' && path[0] != '/' && strcmp(path, "-") != 0 && dir != NULL &&
        dir[0] != '\0') {
        const char *colon = strchr(dir, ':');
        const int n = colon != NULL ? (int)(colon - dir) : (int)strlen(dir);
        (void)snprintf(out, size, "%.*s/%s", n, dir, path);
    } else {
        (void)snprintf(out, size, "%s", path);
    }
}

int regd_app_open_estimates(regd_app *app, int reopen)
{
    char path[REGD_PATH_SIZE];
    FILE *fp;
    if (app->opt.estimates_out != NULL) {
        (void)snprintf(path, sizeof path, "%s", app->opt.estimates_out);
    } else {
        regd_app_resolve(app->cfg[app->cur].estimates_file, "LOGS_DIRECTORY", path, sizeof path);
    }
    if (reopen && app->estimates != NULL) {
        if (app->estimates == stdout) {
            return 0; /* nothing to reopen */
        }
        if (fclose(app->estimates) != 0) {
            regd_error("%s: write error", app->estimates_path);
        }
        app->estimates = NULL;
        app->d.estimates = NULL;
    }
    (void)snprintf(app->estimates_path, sizeof app->estimates_path, "%s", path);
    if (path[0] == '\0') {
        return 0;
    }
    fp = regd_open_estimates_file(app, path, reopen);
    if (fp == NULL) {
        return -1;
    }
    app->estimates = fp;
    app->d.estimates = fp;
    if (reopen) {
        regd_info("%s: estimates file reopened", path);
    }
    return 0;
}

void regd_app_reload(regd_app *app)
{
    static char err[REGD_ERR_SIZE];
    char path[REGD_PATH_SIZE];
    const unsigned next = app->cur ^ 1u;
    char *line, *save = NULL;
    const uint64_t hash = regd_app_file_hash(app->opt.config_path);
    if (hash != 0u && hash == app->cfg_file_hash) {
        /* Rebuilding the engine would drop its tracks and pending plots for
         * nothing (issue 9: 181 such reloads left 18 samples). */
        regd_info("SIGHUP: %s unchanged (content hash %016llx): nothing reloaded", app->opt.config_path,
                  (unsigned long long)hash);
        return;
    }
    regd_info("SIGHUP: reloading %s", app->opt.config_path);
    if (regd_config_load(&app->cfg[next], app->opt.config_path, err, sizeof err) != 0) {
        for (line = strtok_r(err, "\n", &save); line != NULL; line = strtok_r(NULL, "\n", &save)) {
            regd_error("%s", line);
        }
        regd_error("reload failed: the new configuration is invalid; still running on the old one");
        return;
    }
    if (strcmp(app->cfg[next].output, app->cfg[app->cur].output) != 0 ||
        app->cfg[next].n_input != app->cfg[app->cur].n_input ||
        memcmp(app->cfg[next].input, app->cfg[app->cur].input, sizeof app->cfg[next].input) != 0 ||
        app->cfg[next].fd != app->cfg[app->cur].fd) {
        regd_warn("reload: [can] interfaces and fd take effect at the next start only");
    }
    if (regd_app_state_path(app, &app->cfg[next], path, sizeof path) != 0) {
        regd_error("reload failed: the state path is too long; still running on the old one");
        return;
    }
    if (strcmp(path, app->d.state_path) != 0) {
        /* The lock and the start-up checks hold for the path in use. */
        regd_warn("reload: the state file (%s) takes effect at the next start only; still saving "
                  "to %s",
                  path[0] ? path : "none", app->d.state_path[0] ? app->d.state_path : "none");
        (void)snprintf(path, sizeof path, "%s", app->d.state_path);
    }
    if (regd_daemon_reload(&app->d, &app->cfg[next], path) != 0) {
        regd_error("reload failed: the radreg core refused the new configuration; still running "
                   "on the old one");
        return;
    }
    app->cur = next;
    /* the hash of what was loaded, if the file did not change meanwhile */
    app->cfg_file_hash = hash == regd_app_file_hash(app->opt.config_path) ? hash : 0u;
    regd_app_apply_log_level(app);
    regd_info("reload done");
}

static void reload_and_reopen(regd_app *app)
{
    static char status[512];
    regd_notify_reloading();
    regd_app_reload(app);
    /* Also when the reload failed: logrotate's postrotate sends SIGHUP and
     * must get a new file whatever the configuration says. */
    (void)regd_app_open_estimates(app, 1);
    regd_app_resolve(app->cfg[app->cur].metrics_file, "STATE_DIRECTORY", app->metrics_path,
                     sizeof app->metrics_path);
    regd_notify_ready(regd_notify_status_text(&app->d, status, sizeof status));
}

int regd_app_write_metrics(regd_app *app)
{
    if (app->metrics_path[0] == '\0') {
        return 0;
    }
    return regd_metrics_write(app, app->metrics_path);
}

void regd_app_housekeeping(regd_app *app, int64_t now_us)
{
    static char status[512];
    (void)regd_notify_watchdog(now_us);
    if (now_us >= app->status_next_us) {
        app->status_next_us = now_us + 1000000;
        regd_notify_status(regd_notify_status_text(&app->d, status, sizeof status));
    }
    if (app->metrics_path[0] != '\0' && now_us >= app->metrics_next_us) {
        app->metrics_next_us = now_us + app->cfg[app->cur].metrics_period_us;
        (void)regd_app_write_metrics(app);
    }
}

int regd_app_poll_signals(regd_app *app)
{
    if (regd_sig_reload) {
        regd_sig_reload = 0;
        reload_and_reopen(app);
    }
    if (regd_sig_status) {
        static char line[4096];
        regd_sig_status = 0;
        regd_info("%s", regd_daemon_status_line(&app->d, line, sizeof line));
        if (app->estimates != NULL) {
            (void)fflush(app->estimates);
        }
    }
    regd_app_housekeeping(app, regd_mono_us());
    return regd_sig_stop != 0;
}

void regd_app_print_stats(const regd_app *app, const char *mode)
{
    const regd_daemon *d = &app->d;
    const double wall = (app->run_end_ns > app->run_start_ns)
                            ? (double)(app->run_end_ns - app->run_start_ns) * 1e-9
                            : 0.0;
    const double cpu = app->run_end_cpu_s - app->run_start_cpu_s;
    (void)printf("{\"regd_stats\":\"%s\",\"frames_read\":%llu,\"frames_processed\":%llu,"
                 "\"plots\":%llu,\"plots_accepted\":%llu,\"corrected_plots\":%llu,"
                 "\"estimate_updates\":%llu,\"wall_s\":%.6f,\"cpu_s\":%.6f,"
                 "\"frames_per_s\":%.1f,\"frames_per_cpu_s\":%.1f,"
                 "\"latency_ns\":{\"count\":%llu,\"median\":%llu,"
                 "\"p90\":%llu,\"p99\":%llu,\"max\":%llu}}\n",
                 mode, (unsigned long long)d->n.frames_read, (unsigned long long)d->n.frames_done,
                 (unsigned long long)d->n.plots, (unsigned long long)d->n.plots_accepted,
                 (unsigned long long)d->n.corrected, (unsigned long long)d->n.estimate_updates,
                 wall, cpu, wall > 0.0 ? (double)d->n.frames_read / wall : 0.0,
                 cpu > 0.0 ? (double)d->n.frames_read / cpu : 0.0,
                 (unsigned long long)d->latency.count,
                 (unsigned long long)regd_hist_quantile(&d->latency, 0.5),
                 (unsigned long long)regd_hist_quantile(&d->latency, 0.9),
                 (unsigned long long)regd_hist_quantile(&d->latency, 0.99),
                 (unsigned long long)d->latency.max);
    (void)fflush(stdout);
}
