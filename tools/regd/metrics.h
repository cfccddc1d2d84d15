/*
 * regd metrics: every counter, the estimators and the latency histogram in
 * the Prometheus text exposition format (version 0.0.4), for
 * node_exporter's textfile collector ([metrics] file = .../regd.prom).
 * The file is replaced atomically: written as FILE.tmp in the same
 * directory (the collector reads only *.prom), then renamed over FILE, so a
 * reader never sees a partial file. Names follow Prometheus conventions:
 * prefix regd_, base units (seconds, metres, radians), _total for counters.
 * The heartbeat counters (rx, rejections, error frames, kernel drops, send
 * failures) are the heartbeat's 32-bit ones and wrap at 2^32, which
 * Prometheus' rate() reads as a counter reset.
 */
#ifndef REGD_METRICS_H
#define REGD_METRICS_H

#include <stdio.h>

#include "app.h"

/** Write every metric of `app` to fp (no atomicity: the caller's file).
 *  Returns 0, or -1 on a write error. */
int regd_metrics_print(const regd_app *app, FILE *fp);

/** Replace `path` atomically with the metrics (path.tmp, then rename).
 *  Returns 0, or -1 (logged once per distinct failure, not every period). */
int regd_metrics_write(const regd_app *app, const char *path);

#endif /* REGD_METRICS_H */
