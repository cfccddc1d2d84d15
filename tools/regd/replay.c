/* regd --replay (replay.h). */
#define _DEFAULT_SOURCE 1

#include "replay.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sysexits.h>
#include <unistd.h>

#include "log.h"
#include "radreg/candump.h"
#include "sig.h"
#include "stats.h"

#define READ_BUF (1u << 20)
#define MAX_BAD_LINE_LOGS 5u

static char g_buf[READ_BUF];

typedef struct replay_out {
    FILE *fp;
    char ifname[RR_CANDUMP_IFNAME_MAX + 1];
} replay_out;

static replay_out g_out;

/* The sink: one candump -L line per published frame. */
static int replay_send(void *ctx, const rr_can_frame *f, int64_t t_us)
{
    replay_out *o = (replay_out *)ctx;
    rr_candump_rec rec;
    char line[RR_CANDUMP_LINE_MAX];
    int n;
    memset(&rec, 0, sizeof rec);
    rec.t_us = t_us;
    rec.frame = *f;
    memcpy(rec.ifname, o->ifname, sizeof rec.ifname);
    n = rr_candump_format(&rec, line, sizeof line - 1u);
    if (n < 0) {
        return -1;
    }
    line[n++] = '\n';
    return fwrite(line, 1, (size_t)n, o->fp) == (size_t)n ? 0 : -1;
}

static unsigned link_of(const regd_config *cfg, const char *ifname)
{
    unsigned i;
    for (i = 0; i < cfg->n_input; ++i) {
        if (strcmp(cfg->input[i], ifname) == 0) {
            return i;
        }
    }
    return 0u;
}

/* One log line: parse, start the clock at the first frame, hand it over. */
static void replay_line(regd_app *app, const char *line, size_t len, unsigned long line_no,
                        unsigned long *bad)
{
    rr_candump_rec rec;
    const int64_t t_in = regd_mono_ns();
    const int rc = rr_candump_parse(line, len, &rec);
    regd_daemon *d = &app->d;
    if (rc == RR_CANDUMP_SKIP) {
        return;
    }
    if (rc != RR_CANDUMP_FRAME) {
        regd_daemon_parse_error(d); /* ParseErrors in the heartbeat, at once */
        if (++*bad <= MAX_BAD_LINE_LOGS) {
            regd_warn("%s:%lu: %s: line skipped%s", app->opt.replay_path, line_no,
                      rr_can_status_str(rc), *bad == MAX_BAD_LINE_LOGS ? " (no more such lines logged)" : "");
        }
        return;
    }
    if (!d->started) {
        app->run_start_ns = t_in;
        app->run_start_cpu_s = regd_cpu_s();
        regd_daemon_start(d, rec.t_us, rec.t_us);
    }
    d->t_in_ns = t_in;
    (void)regd_daemon_frame(d, &rec.frame, rec.t_us, rec.t_us,
                            link_of(&app->cfg[app->cur], rec.ifname));
}

int regd_run_replay(regd_app *app)
{
    const char *path = app->opt.replay_path;
    const int is_stdin = strcmp(path, "-") == 0;
    size_t have = 0, start = 0;
    unsigned long line_no = 0, bad = 0;
    int skipping = 0, status = EX_OK, fd;
    regd_daemon *d = &app->d;
    fd = is_stdin ? STDIN_FILENO : open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        regd_error("%s: cannot open the replay log: %s", path, strerror(errno));
        return EX_NOINPUT;
    }
    regd_info("replaying %s", is_stdin ? "standard input" : path);
    for (;;) {
        char *nl;
        ssize_t n;
        if (regd_app_poll_signals(app)) {
            regd_info("signal %d: stopping the replay after line %lu", (int)regd_sig_stop, line_no);
            break;
        }
        nl = (start < have) ? memchr(g_buf + start, '\n', have - start) : NULL;
        if (nl != NULL) {
            const size_t len = (size_t)(nl - (g_buf + start));
            ++line_no;
            if (!skipping) {
                replay_line(app, g_buf + start, len, line_no, &bad);
            }
            skipping = 0;
            start += len + 1u;
            continue;
        }
        if (start > 0u) {
            memmove(g_buf, g_buf + start, have - start);
            have -= start;
            start = 0;
        }
        if (have == sizeof g_buf) { /* a line longer than the buffer */
            if (!skipping) { /* one bad line, one warning, however long it is */
                ++bad;
                regd_daemon_parse_error(d);
                regd_warn("%s:%lu: line longer than %u bytes: skipped", path, line_no + 1u,
                          READ_BUF);
            }
            have = 0;
            skipping = 1;
        }
        n = read(fd, g_buf + have, sizeof g_buf - have);
        if (n < 0) {
            if (errno == EINTR) {
                continue; /* a signal: handled at the top of the loop */
            }
            regd_error("%s: read error: %s", path, strerror(errno));
            status = EX_IOERR;
            break;
        }
        if (n == 0) { /* end of the log; a last line without '\n' still counts */
            if (have > 0u && !skipping) {
                replay_line(app, g_buf, have, ++line_no, &bad);
            }
            break;
        }
        have += (size_t)n;
    }
    app->run_end_ns = regd_mono_ns();
    app->run_end_cpu_s = regd_cpu_s();
    if (!is_stdin) {
        (void)close(fd);
    }
    regd_daemon_stop(d);
    if (bad > 0u) {
        regd_warn("%s: %lu lines were not candump frames and were skipped", path, bad);
    }
    if (status == EX_OK && bad > 0u && d->n.frames_read == 0u) {
        /* nothing to register on: not a success (regd --help, EXIT STATUS) */
        regd_error("%s: none of its %lu lines is a candump frame: nothing replayed", path, bad);
        status = EX_DATAERR;
    }
    return status;
}

void regd_replay_sink(regd_app *app, regd_sink *sink, FILE *fp)
{
    const regd_config *cfg = &app->cfg[app->cur];
    g_out.fp = fp;
    (void)snprintf(g_out.ifname, sizeof g_out.ifname, "%s", cfg->output);
    sink->send = fp != NULL ? replay_send : NULL;
    sink->ctx = &g_out;
}
