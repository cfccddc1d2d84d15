/*
 * regd --replay: the pipeline driven by a candump -L log at full speed. The
 * daemon's clock is the log's timestamps (virtual time): timers fire at the
 * same log times a live run would see them, so the output is what a live
 * run at that timing publishes. Published frames go to --replay-out as a
 * candump log (interface name: [can] output), stamped with the virtual time.
 */
#ifndef REGD_REPLAY_H
#define REGD_REPLAY_H

#include "app.h"

/** The replay's sink: frames go to fp as candump lines (NULL: dropped). */
void regd_replay_sink(regd_app *app, regd_sink *sink, FILE *fp);

/** Run the replay; returns the process exit status. */
int regd_run_replay(regd_app *app);

#endif /* REGD_REPLAY_H */
