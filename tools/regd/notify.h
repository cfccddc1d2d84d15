/*
 * regd service manager notification (sd_notify(3)): readiness, reload,
 * watchdog and a status line for systemd's Type=notify. Built on libsystemd
 * when it is found at build time (REGD_HAVE_SYSTEMD); otherwise every call
 * does nothing, and so does a libsystemd build when NOTIFY_SOCKET is unset
 * (regd started by hand). Not thread-safe; not for signal handlers.
 */
#ifndef REGD_NOTIFY_H
#define REGD_NOTIFY_H

#include <stddef.h>
#include <stdint.h>

/** Read WATCHDOG_USEC / WATCHDOG_PID once (sd_watchdog_enabled): after this,
 *  regd_notify_watchdog pings at half the period systemd asked for. */
void regd_notify_init(void);

/** READY=1 with a STATUS= line: interfaces open and state loaded, or a
 *  reload done. status may be NULL. */
void regd_notify_ready(const char *status);

/** RELOADING=1 (with MONOTONIC_USEC, as systemd >= 253 wants it) before a
 *  configuration reload. */
void regd_notify_reloading(void);

/** STOPPING=1 at the start of a clean stop. */
void regd_notify_stopping(void);

/** STATUS=<status> (one line; systemctl status shows it). */
void regd_notify_status(const char *status);

/** WATCHDOG=1 if the watchdog is enabled and half its period has passed
 *  since the last ping (now_us: CLOCK_MONOTONIC, microseconds). Returns 1
 *  when a ping was sent, 0 otherwise. Call it from the main loop. */
int regd_notify_watchdog(int64_t now_us);

/** Watchdog period systemd asked for, microseconds (0: none). */
uint64_t regd_notify_watchdog_usec(void);

struct regd_daemon;

/** The STATUS= text: the heartbeat state and each registered radar's
 *  primary estimator (kind, bias status, samples), e.g. "running; r1 igmsr
 *  valid n=812; r3 igmsr converging n=12". Returns buf. */
const char *regd_notify_status_text(const struct regd_daemon *d, char *buf, size_t size);

/** 1 if regd was built with libsystemd. */
int regd_notify_built_in(void);

#endif /* REGD_NOTIFY_H */
