/*
 * regd logging: one line per message, "regd: <level>: <message>" on stderr,
 * or the message alone to syslog (facility LOG_DAEMON) with --syslog.
 * When stderr is the journal (JOURNAL_STREAM names stderr's device and
 * inode: systemd's StandardError=journal), each line starts with its
 * sd-daemon priority, "<3>regd: error: ...", which journald strips and
 * records as the PRIORITY (journalctl -p).
 * Newlines inside a message are replaced by spaces, so a message is always
 * one greppable line. Not thread-safe (regd is single-threaded); must not be
 * called from a signal handler.
 */
#ifndef REGD_LOG_H
#define REGD_LOG_H

typedef enum regd_log_level {
    REGD_LOG_ERROR = 0,
    REGD_LOG_WARNING = 1,
    REGD_LOG_INFO = 2,
    REGD_LOG_DEBUG = 3
} regd_log_level;

/** Start logging (to syslog when use_syslog is non-zero). Messages above
 *  `level` are dropped. May be called again (e.g. after a reload). */
void regd_log_open(int use_syslog, regd_log_level level);
void regd_log_set_level(regd_log_level level);
/** 1 if stderr is the journal stream systemd set up (JOURNAL_STREAM). */
int regd_log_stderr_is_journal(void);
void regd_log_close(void);

/** Level from its name; 0 on success, -1 for an unknown name. */
int regd_log_level_from_name(const char *name, regd_log_level *level);

#if defined(__GNUC__)
#define REGD_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define REGD_PRINTF(a, b)
#endif

void regd_log(regd_log_level level, const char *fmt, ...) REGD_PRINTF(2, 3);

#define regd_error(...) regd_log(REGD_LOG_ERROR, __VA_ARGS__)
#define regd_warn(...) regd_log(REGD_LOG_WARNING, __VA_ARGS__)
#define regd_info(...) regd_log(REGD_LOG_INFO, __VA_ARGS__)
#define regd_debug(...) regd_log(REGD_LOG_DEBUG, __VA_ARGS__)

#endif /* REGD_LOG_H */
