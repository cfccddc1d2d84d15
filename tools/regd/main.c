/*
 * regd: the radar bias registration daemon. Entry point: options, the
 * configuration, the state file, then the live loop (live.c) or the replay
 * loop (replay.c). The per-frame work is in pipeline.c.
 */
#define _GNU_SOURCE 1

#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sysexits.h>
#include <unistd.h>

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

/* An estimates write error is logged at once, then at most once per period. */
#define WRITE_ERROR_LOG_PERIOD_NS (60ll * 1000000000ll)

static regd_app g_app;
static regd_persist_status g_persist;
static char g_err[REGD_ERR_SIZE];
static char g_text[4096];
static char g_est_buf[1u << 16];
static char g_out_buf[1u << 16];

static int usage_error(const char *msg)
{
    (void)fprintf(stderr, "regd: error: %s (regd --help for usage)\n", msg);
    return EX_USAGE;
}

static const char *node_kind(mode_t m)
{
    return S_ISDIR(m)    ? "a directory"
           : S_ISCHR(m)  ? "a character device"
           : S_ISBLK(m)  ? "a block device"
           : S_ISFIFO(m) ? "a FIFO"
           : S_ISSOCK(m) ? "a socket"
                         : "not a regular file";
}

/* /dev/null (character device 1, 3): an output may be discarded there. */
static int is_null_device(const struct stat *st)
{
    return S_ISCHR(st->st_mode) && major(st->st_rdev) == 1u && minor(st->st_rdev) == 3u;
}

/*
 * An output file (--estimates-out, --replay-out): a regular file, a new
 * path, or the null device (discarded). Opened without O_TRUNC and without blocking (a FIFO with no reader
 * fails at once, ENXIO), checked with fstat, and only then emptied: a device
 * node, FIFO or directory is refused and left as it was. The fd, or -1
 * (logged).
 */
static int open_output_fd(const char *opt, const char *path, int append)
{
    struct stat st;
    int fd = open(path, O_WRONLY | O_CREAT | O_NONBLOCK | O_NOCTTY | O_CLOEXEC | (append ? O_APPEND : 0),
                  0644);
    memset(&st, 0, sizeof st);
    if (fd < 0) {
        if (errno == ENXIO || errno == EISDIR) {
            regd_error("%s %s: not a regular file (%s): refused", opt, path,
                       errno == ENXIO ? "a FIFO or socket" : "a directory");
        } else {
            regd_error("%s %s: cannot create: %s", opt, path, strerror(errno));
        }
        return -1;
    }
    if (fstat(fd, &st) == 0 && is_null_device(&st)) {
        return fd; /* discarded: nothing to replace, nothing to block */
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        regd_error("%s %s: is %s, not a regular file: refused (left as it is)", opt, path,
                   node_kind(st.st_mode));
        (void)close(fd);
        return -1;
    }
    if ((!append && ftruncate(fd, 0) != 0) || fcntl(fd, F_SETFL, append ? O_APPEND : 0) != 0) {
        regd_error("%s %s: cannot empty: %s", opt, path, strerror(errno));
        (void)close(fd);
        return -1;
    }
    return fd;
}

/* Live, a reader follows the file (tail -f): whole lines as they come. In
 * replay, big blocks. */
static FILE *open_output(const char *opt, const char *path, char *buf, size_t size, int live)
{
    FILE *fp;
    int fd;
    if (strcmp(path, "-") == 0) {
        fp = stdout;
    } else {
        fd = open_output_fd(opt, path, 0);
        if (fd < 0) {
            return NULL;
        }
        fp = fdopen(fd, "w");
        if (fp == NULL) {
            regd_error("%s %s: %s", opt, path, strerror(errno));
            (void)close(fd);
            return NULL;
        }
    }
    (void)setvbuf(fp, buf, live ? _IOLBF : _IOFBF, size);
    return fp;
}

/*
 * --estimates-out through a stdio cookie, so that a write error (disk full,
 * EFBIG, EIO) is seen when it happens, not at exit: it is counted
 * (estimates_write_errors, in the status line), logged at its first
 * occurrence and then at most once a minute, and the lines it held are
 * lost (never retried out of order). regd exits EX_IOERR if any occurred.
 */
typedef struct estimates_sink {
    char path[PATH_MAX];
    int fd;
    uint64_t *errors;       /* the daemon's counter */
    uint64_t lost_bytes;
    uint64_t logged_errors; /* errors already told */
    int64_t last_log_ns;
} estimates_sink;

static estimates_sink g_est_sink;

static ssize_t estimates_write(void *cookie, const char *buf, size_t size)
{
    estimates_sink *s = (estimates_sink *)cookie;
    size_t done = 0;
    int e = 0;
    while (done < size) {
        const ssize_t w = write(s->fd, buf + done, size - done);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            e = w < 0 ? errno : ENOSPC;
            break;
        }
        done += (size_t)w;
    }
    if (done < size) {
        const int64_t now = regd_mono_ns();
        ++*s->errors;
        s->lost_bytes += (uint64_t)(size - done);
        if (s->logged_errors == 0u || now - s->last_log_ns >= WRITE_ERROR_LOG_PERIOD_NS) {
            regd_error("%s: write error: %s (%llu write errors, %llu bytes of estimates lost so "
                       "far; logged again at most once a minute)",
                       s->path, strerror(e), (unsigned long long)*s->errors,
                       (unsigned long long)s->lost_bytes);
            s->logged_errors = *s->errors;
            s->last_log_ns = now;
        }
    }
    return (ssize_t)size; /* what was not written is counted, not retried */
}

static int estimates_close(void *cookie)
{
    const estimates_sink *s = (const estimates_sink *)cookie;
    return s->fd == STDOUT_FILENO ? 0 : close(s->fd);
}

FILE *regd_open_estimates_file(regd_app *app, const char *path, int append)
{
    const int live = app->opt.replay_path == NULL;
    static const cookie_io_functions_t io = {NULL, estimates_write, NULL, estimates_close};
    estimates_sink *s = &g_est_sink;
    const char *opt = app->opt.estimates_out != NULL ? "--estimates-out" : "[regd] estimates_file";
    FILE *fp;
    memset(s, 0, sizeof *s);
    (void)snprintf(s->path, sizeof s->path, "%s", strcmp(path, "-") == 0 ? "standard output" : path);
    s->errors = &app->d.n.estimates_write_errors;
    s->fd = strcmp(path, "-") == 0 ? STDOUT_FILENO : open_output_fd(opt, path, append);
    if (s->fd < 0) {
        return NULL;
    }
    fp = fopencookie(s, "w", io);
    if (fp == NULL) {
        regd_error("%s %s: %s", opt, path, strerror(errno));
        (void)estimates_close(s);
        return NULL;
    }
    (void)setvbuf(fp, g_est_buf, live ? _IOLBF : _IOFBF, sizeof g_est_buf);
    return fp;
}

/* ---- every path names its own file ------------------------------------------------ */

typedef struct path_id {
    const char *what; /* the option */
    const char *path;
    int is_input;
    int exists;
    int null_dev;
    dev_t dev;
    ino_t ino;
    char name[PATH_MAX]; /* a new file: its directory's real path + its name */
} path_id;

static path_id g_ids[5];

static void identify(path_id *id, const char *what, const char *path, int is_input)
{
    struct stat st;
    static char dir[PATH_MAX], real[PATH_MAX];
    const char *slash = strrchr(path, '/');
    memset(id, 0, sizeof *id);
    id->what = what;
    id->path = path;
    id->is_input = is_input;
    if (strcmp(path, "-") != 0 && stat(path, &st) == 0) {
        id->exists = 1;
        id->null_dev = is_null_device(&st);
        id->dev = st.st_dev;
        id->ino = st.st_ino;
        return;
    }
    if (slash == NULL) {
        (void)snprintf(dir, sizeof dir, ".");
    } else {
        (void)snprintf(dir, sizeof dir, "%.*s", (int)(slash == path ? 1 : slash - path), path);
    }
    if (realpath(dir, real) == NULL) {
        (void)snprintf(real, sizeof real, "%s", dir);
    }
    (void)snprintf(id->name, sizeof id->name, "%.2000s/%.2000s", real,
                   slash != NULL ? slash + 1 : path);
}

static int same_id(const path_id *a, const path_id *b)
{
    if (strcmp(a->path, "-") == 0 || strcmp(b->path, "-") == 0) {
        /* "-" is standard input for --replay, standard output for an output */
        return strcmp(a->path, b->path) == 0 && !a->is_input && !b->is_input;
    }
    if (a->exists && b->exists) {
        /* two outputs may both discard into /dev/null */
        const int both_discard = a->null_dev && b->null_dev && !a->is_input && !b->is_input;
        return a->dev == b->dev && a->ino == b->ino && !both_discard;
    }
    return !a->exists && !b->exists && strcmp(a->name, b->name) == 0;
}

/* Configuration, replay log, state file, estimates and replay output: each
 * a different file (by device and inode when it exists, by real directory
 * and name when it is new). 0, or EX_USAGE (logged). */
static int check_distinct(const regd_app *app, const char *state_path)
{
    const regd_options *o = &app->opt;
    unsigned n = 0, i, j;
    identify(&g_ids[n++], "--config", o->config_path, 1);
    if (o->replay_path != NULL) {
        identify(&g_ids[n++], "--replay", o->replay_path, 1);
    }
    if (state_path[0] != '\0') {
        identify(&g_ids[n++], "the state file", state_path, 1);
    }
    if (o->estimates_out != NULL) {
        identify(&g_ids[n++], "--estimates-out", o->estimates_out, 0);
    }
    if (o->replay_out != NULL) {
        identify(&g_ids[n++], "--replay-out", o->replay_out, 0);
    }
    for (i = 0; i < n; ++i) {
        for (j = i + 1u; j < n; ++j) {
            if (same_id(&g_ids[i], &g_ids[j])) {
                regd_error("%s %s and %s %s are the same file: give each its own%s",
                           g_ids[i].what, g_ids[i].path, g_ids[j].what, g_ids[j].path,
                           (i == 1u && o->replay_path != NULL && !g_ids[j].is_input)
                               ? " (an output file is the replay log itself)"
                               : "");
                return EX_USAGE;
            }
        }
    }
    return 0;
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
        {"allow-root", no_argument, NULL, 'R'},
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
        case 'R': o->allow_root = 1; break;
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
    if (o->stats && ((o->replay_out != NULL && strcmp(o->replay_out, "-") == 0) ||
                     (o->estimates_out != NULL && strcmp(o->estimates_out, "-") == 0))) {
        return usage_error("--stats prints on standard output, where an output ('-') already goes");
    }
    if (o->state_path != NULL && strlen(o->state_path) > REGD_STATE_PATH_MAX) {
        (void)snprintf(g_text, sizeof g_text, "--state: path too long (%zu characters, at most %u)",
                       strlen(o->state_path), (unsigned)REGD_STATE_PATH_MAX);
        return usage_error(g_text);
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
        *replay_out = open_output("--replay-out", app->opt.replay_out, g_out_buf,
                                  sizeof g_out_buf, 0);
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
    if (app->estimates != NULL &&
        (fflush(app->estimates) != 0 || ferror(app->estimates) ||
         app->d.n.estimates_write_errors > 0u)) {
        regd_error("%s: %llu write errors, %llu bytes of estimates lost", app->estimates_path,
                   (unsigned long long)app->d.n.estimates_write_errors,
                   (unsigned long long)g_est_sink.lost_bytes);
        status = status == EX_OK ? EX_IOERR : status;
    }
    if (g_persist.final_failed) {
        regd_error("the final state save failed (see above): the state on disk is not this run's");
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
    if (app->opt.replay_path == NULL && geteuid() == 0 && !app->opt.allow_root) {
        /* regd needs no privilege (CAN_RAW needs none; systemd runs it as a
         * DynamicUser): as root a mistake costs the whole machine. */
        regd_error("refusing to run as root (regd needs no privilege: run it as an ordinary "
                   "user, or give --allow-root)");
        return EX_NOPERM;
    }
    if (regd_app_state_path(app, cfg, state_path, sizeof state_path) != 0) {
        regd_error("the state file path is too long (with $STATE_DIRECTORY: at most %u characters)",
                   (unsigned)REGD_STATE_PATH_MAX);
        return EX_CONFIG;
    }
    rc = check_distinct(app, state_path);
    if (rc != 0) {
        return rc;
    }
    if (state_path[0] != '\0') {
        /* Before any file is written: a state path regd must not replace,
         * or one another regd uses, stops the start here. */
        if (regd_state_probe(state_path, g_err, sizeof g_err) != 0) {
            regd_error("%s: not started", g_err);
            return EX_CANTCREAT;
        }
        rc = regd_state_lock(state_path, g_err, sizeof g_err);
        if (rc < 0) {
            regd_error("%s", g_err);
            return rc == -2 ? EX_TEMPFAIL : EX_CANTCREAT;
        }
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
    if (regd_daemon_init(&app->d, cfg, state_path, sink, app->estimates) != 0) {
        return EX_SOFTWARE;
    }
    if (state_path[0] != '\0') {
        const regd_save_hook hook = {regd_persist_hook, &g_persist};
        regd_daemon_set_save_hook(&app->d, hook);
        if (regd_persist_load(&app->d, state_path, NULL, 0u, NULL) == REGD_STATE_UNUSABLE) {
            regd_error("state file %s: not started", state_path);
            return EX_CANTCREAT; /* (logged by state.c) */
        }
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
