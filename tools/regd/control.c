/* regd signal handling, reload and --stats (app.h). */
#define _DEFAULT_SOURCE 1

#include <stdlib.h>
#include <string.h>

#include "app.h"
#include "log.h"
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

void regd_app_reload(regd_app *app)
{
    static char err[REGD_ERR_SIZE];
    char path[REGD_PATH_SIZE];
    const unsigned next = app->cur ^ 1u;
    char *line, *save = NULL;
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
    regd_app_apply_log_level(app);
    regd_info("reload done");
}

int regd_app_poll_signals(regd_app *app)
{
    if (regd_sig_reload) {
        regd_sig_reload = 0;
        regd_app_reload(app);
    }
    if (regd_sig_status) {
        static char line[4096];
        regd_sig_status = 0;
        regd_info("%s", regd_daemon_status_line(&app->d, line, sizeof line));
        if (app->estimates != NULL) {
            (void)fflush(app->estimates);
        }
    }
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
