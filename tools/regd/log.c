/* regd logging (log.h). */
#define _DEFAULT_SOURCE 1

#include "log.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <syslog.h>
#include <unistd.h>

static int g_syslog;
static int g_journal; /* stderr is the journal: "<N>" sd-daemon prefixes */
static regd_log_level g_level = REGD_LOG_INFO;
static char g_line[2048];

static const char *const level_names[] = {"error", "warning", "info", "debug"};

int regd_log_stderr_is_journal(void)
{
    /* systemd sets JOURNAL_STREAM=<dev>:<ino> of the stream it connected to
     * stdout/stderr; if stderr was redirected since, the numbers differ. */
    const char *js = getenv("JOURNAL_STREAM");
    unsigned long long dev, ino;
    struct stat st;
    char tail;
    if (js == NULL || sscanf(js, "%llu:%llu%c", &dev, &ino, &tail) != 2 ||
        fstat(STDERR_FILENO, &st) != 0) {
        return 0;
    }
    return (unsigned long long)st.st_dev == dev && (unsigned long long)st.st_ino == ino;
}

void regd_log_open(int use_syslog, regd_log_level level)
{
    g_journal = regd_log_stderr_is_journal();
    if (use_syslog && !g_syslog) {
        openlog("regd", LOG_PID | LOG_NDELAY, LOG_DAEMON);
    } else if (!use_syslog && g_syslog) {
        closelog();
    }
    g_syslog = use_syslog ? 1 : 0;
    g_level = level;
}

void regd_log_set_level(regd_log_level level)
{
    g_level = level;
}

void regd_log_close(void)
{
    if (g_syslog) {
        closelog();
        g_syslog = 0;
    }
}

int regd_log_level_from_name(const char *name, regd_log_level *level)
{
    unsigned i;
    for (i = 0; i < sizeof level_names / sizeof level_names[0]; ++i) {
        if (strcmp(name, level_names[i]) == 0) {
            *level = (regd_log_level)i;
            return 0;
        }
    }
    return -1;
}

void regd_log(regd_log_level level, const char *fmt, ...)
{
    static const int prio[] = {LOG_ERR, LOG_WARNING, LOG_INFO, LOG_DEBUG};
    va_list ap;
    char *p;
    if (level > g_level) {
        return;
    }
    va_start(ap, fmt);
    (void)vsnprintf(g_line, sizeof g_line, fmt, ap);
    va_end(ap);
    for (p = g_line; *p != '\0'; ++p) {
        if (*p == '\n' || *p == '\r') {
            *p = ' ';
        }
    }
    if (g_syslog) {
        syslog(prio[level], "%s", g_line);
    } else {
        /* One fprintf: the line reaches stderr (unbuffered) in one write. */
        if (g_journal) {
            (void)fprintf(stderr, "<%d>regd: %s: %s\n", prio[level], level_names[level], g_line);
        } else {
            (void)fprintf(stderr, "regd: %s: %s\n", level_names[level], g_line);
        }
    }
}
