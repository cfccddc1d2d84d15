/*
 * regd persistence: the daemon's estimator bank to and from the state file.
 * state.c is the file format; this is which records are written and how the
 * records read are applied (matching radar, kind and configuration hash).
 * regd_persist_hook is what the application installs as the daemon's save
 * hook (the save timer and the stop call it).
 */
#ifndef REGD_PERSIST_H
#define REGD_PERSIST_H

#include <stddef.h>

#include "pipeline.h"
#include "state.h"

/** Save every estimator of d to `path` (atomically). 0, or -1 (logged). */
int regd_persist_save(const regd_daemon *d, const char *path);

/**
 * Restore d's estimators from `path`. Each estimator whose radar, kind and
 * registration hash match a record is restored; the others start cold.
 * `why` receives one summary line (also logged), e.g. "restored 3 of 4
 * estimators; radar 1 msr: configuration changed since the state was saved:
 * cold start". *n_restored (may be NULL) receives the number restored.
 */
regd_state_result regd_persist_load(regd_daemon *d, const char *path, char *why, size_t why_size,
                                    unsigned *n_restored);

/** What the save hook saw (its ctx, may be NULL): the application exits
 *  non-zero when the final save (the one at stop) failed. */
typedef struct regd_persist_status {
    unsigned long failures; /**< saves that failed (each logged by state.c) */
    int final_done;         /**< the save at stop was attempted */
    int final_failed;       /**< ... and failed */
} regd_persist_status;

/** The save hook (regd_save_hook): regd_persist_save(d, path); ctx, when
 *  not NULL, is a regd_persist_status it updates. */
int regd_persist_hook(void *ctx, const regd_daemon *d, const char *path);

#endif /* REGD_PERSIST_H */
