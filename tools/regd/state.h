/*
 * regd state file: the estimator states (primary and comparisons of every
 * registered radar), saved at stop and periodically, restored at start.
 *
 * Layout (little-endian; docs/regd.md has the table):
 *
 *   header, 64 bytes:
 *     0   8  magic "RRREGDST"
 *     8   4  format version (REGD_STATE_VERSION)
 *    12   4  header size (64)
 *    16  16  rr_version() of the writer, NUL-padded
 *    32   4  rr_abi_sizeof("rr_estimator") of the writer
 *    36   4  rr_real_is_float() of the writer
 *    40   4  number of records
 *    44   4  reserved, 0
 *    48   8  configuration hash (FNV-1a over the records' hashes)
 *    56   8  wall-clock time of the save, microseconds since the epoch
 *   records, each 16 + sizeof(rr_estimator) bytes:
 *     0   1  radar id
 *     1   1  estimator kind (rr_estimator_kind)
 *     2   6  reserved, 0
 *     8   8  regd_config_reg_hash of the estimator's configuration
 *    16   .  the rr_estimator, as in memory (same build only: checked above)
 *   trailer: CRC-32 (IEEE 802.3, as zlib's crc32) of every byte before it.
 *
 * Written to "<path>.tmp", fsync'd, renamed over <path>, and the directory
 * fsync'd: a reader sees the old file or the new one, never a part.
 */
#ifndef REGD_STATE_H
#define REGD_STATE_H

#include <stddef.h>
#include <stdint.h>

struct regd_daemon;

#define REGD_STATE_VERSION 1u
#define REGD_STATE_HEADER_SIZE 64u
#define REGD_STATE_RECORD_HEADER 16u

/** Outcome of regd_state_load. */
typedef enum regd_state_result {
    REGD_STATE_RESTORED = 0, /**< the file was valid; some or all estimators restored */
    REGD_STATE_ABSENT = 1,   /**< no state file: cold start */
    REGD_STATE_REJECTED = 2  /**< the file is unusable (why says why): cold start */
} regd_state_result;

/** Save every estimator of d to `path` (atomically). 0, or -1 (logged). */
int regd_state_save(const struct regd_daemon *d, const char *path);

/**
 * Restore d's estimators from `path`. Each estimator whose radar, kind and
 * registration hash match a record (and that passes rr_estimator_check) is
 * restored; the others start cold. `why` receives one summary line (also
 * logged), e.g. "restored 3 of 4 estimators; radar 1 msr: configuration
 * changed since the state was saved: cold start".
 * *n_restored (may be NULL) receives the number restored.
 */
regd_state_result regd_state_load(struct regd_daemon *d, const char *path, char *why,
                                  size_t why_size, unsigned *n_restored);

/** CRC-32 (IEEE, reflected, init and final xor 0xFFFFFFFF) of n bytes. */
uint32_t regd_crc32(const void *data, size_t n);

#endif /* REGD_STATE_H */
