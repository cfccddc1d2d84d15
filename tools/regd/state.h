/*
 * regd state file: the estimator states (primary and comparisons of every
 * registered radar), saved at stop and periodically, restored at start.
 *
 * This module is the file format only: it writes a set of records and reads
 * them back, checked; it knows nothing of the daemon. Which records to write
 * and how a read record is applied (persist.c) is the caller's.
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
 *    44   4  number of platform records (version 2; reserved, 0 in version 1)
 *    48   8  configuration hash (FNV-1a over the records' hashes)
 *    56   8  wall-clock time of the save, microseconds since the epoch
 *   records, each 16 + sizeof(rr_estimator) bytes:
 *     0   1  radar id
 *     1   1  estimator kind (rr_estimator_kind)
 *     2   6  reserved, 0
 *     8   8  regd_config_reg_hash of the estimator's configuration
 *    16   .  the rr_estimator, as in memory (same build only: checked above)
 *   platform records (version 2; issue 13), each 16 + sizeof(rr_platform) bytes:
 *     0   1  radar id
 *     1   1  0xFF (REGD_STATE_PLATFORM_KIND)
 *     2   2  reserved, 0
 *     4   4  sizeof(rr_platform) of the writer
 *     8   8  regd_config_reg_hash of the radar's primary (it covers the model)
 *    16   .  the rr_platform (the extended model's state), as in memory
 *   trailer: CRC-32 (IEEE 802.3, as zlib's crc32) of every byte before it.
 *
 * Written to "<path>.tmp" (created with O_EXCL | O_NOFOLLOW, mode 0600: a
 * planted link is never followed; a leftover regular file of an interrupted
 * save is removed first), fsync'd, renamed over <path>, and the directory
 * fsync'd: a reader sees the old file or the new one, never a part. <path>
 * must be a regular file or absent: a device node, FIFO, directory or
 * symbolic link there is never replaced. "<path>.lock" holds an flock
 * taken by regd_state_lock: one regd per state file.
 */
#ifndef REGD_STATE_H
#define REGD_STATE_H

#include <stddef.h>
#include <stdint.h>

#include "config.h"
#include "radreg/radreg.h"

#define REGD_STATE_VERSION 2u           /**< written; version 1 files (no platform records) are read */
#define REGD_STATE_VERSION_MIN 1u
#define REGD_STATE_PLATFORM_KIND 0xFFu
#define REGD_STATE_MAX_PLATFORM RR_MAX_RADARS
#define REGD_STATE_HEADER_SIZE 64u
#define REGD_STATE_RECORD_HEADER 16u
#define REGD_STATE_MAX_RECORDS (RR_MAX_RADARS * REGD_MAX_EST)
#define REGD_STATE_TMP_SUFFIX ".tmp"
#define REGD_STATE_LOCK_SUFFIX ".lock"
/** Longest state path: room for the suffixes in a REGD_PATH_SIZE buffer. */
#define REGD_STATE_PATH_MAX (REGD_PATH_SIZE - 1 - (sizeof REGD_STATE_LOCK_SUFFIX - 1))

/** One record: an estimator state and what it belongs to. */
typedef struct regd_state_record {
    uint8_t radar;
    uint8_t kind;     /**< rr_estimator_kind */
    uint64_t hash;    /**< regd_config_reg_hash of its configuration */
    rr_estimator est;
} regd_state_record;

/** One platform record: the extended platform model of a radar (issue 13). */
typedef struct regd_state_platform {
    uint8_t radar;
    uint64_t hash;    /**< regd_config_reg_hash of the radar's primary */
    rr_platform pl;
} regd_state_platform;

/** Outcome of regd_state_read. */
typedef enum regd_state_result {
    REGD_STATE_RESTORED = 0, /**< the file was valid (its records are returned) */
    REGD_STATE_ABSENT = 1,   /**< no state file: cold start */
    REGD_STATE_REJECTED = 2, /**< the file is unusable (why says why): cold start */
    REGD_STATE_UNUSABLE = 3  /**< there is something regd must not overwrite: not a
                                  regular file, a symbolic link, or a file it cannot
                                  read (EACCES, EIO). why says what; do not start */
} regd_state_result;

/** Write n records to `path` (atomically). 0, or -1 (logged). */
int regd_state_write(const char *path, const regd_state_record *rec, unsigned n);

/** regd_state_write with n_plat (<= REGD_STATE_MAX_PLATFORM) platform records. */
int regd_state_write_all(const char *path, const regd_state_record *rec, unsigned n,
                         const regd_state_platform *plat, unsigned n_plat);

/**
 * Read `path`: header, CRC, build identity, and every record sound (radar
 * and kind in range, rr_estimator_check) before any is returned. rec must
 * hold REGD_STATE_MAX_RECORDS; *n receives the number read. On
 * REGD_STATE_ABSENT or REGD_STATE_REJECTED, `why` (size > 0) receives one
 * line ending in ": cold start" (also logged) and *n is 0. On
 * REGD_STATE_UNUSABLE (not a regular file, a link, unreadable) `why` says
 * what, the caller must not start (the save would destroy it), *n is 0.
 */
regd_state_result regd_state_read(const char *path, regd_state_record *rec, unsigned *n, char *why,
                                  size_t why_size);

/**
 * Start-up check of a state path, before anything is written: 0 if it is
 * absent or a readable regular file; -1 (why: one line) if it is a device
 * node, FIFO, directory, symbolic link, unreadable or too long. Never
 * blocks (O_NONBLOCK) and never creates anything.
 */
int regd_state_probe(const char *path, char *why, size_t why_size);

/**
 * Take the instance lock: flock(LOCK_EX | LOCK_NB) on "<path>.lock"
 * (created 0600, never through a link). Returns the lock's fd (keep it
 * open: the lock lasts while it is open), -2 when another process holds it,
 * -1 on another error; why receives one line on failure.
 */
int regd_state_lock(const char *path, char *why, size_t why_size);

/** regd_state_read that also returns the platform records (plat must hold
 *  REGD_STATE_MAX_PLATFORM; *n_plat receives their number, 0 in a version 1
 *  file). Each is checked (radar in range, its size this build's,
 *  rr_platform_check) before any record is returned. */
regd_state_result regd_state_read_all(const char *path, regd_state_record *rec, unsigned *n,
                                      regd_state_platform *plat, unsigned *n_plat, char *why,
                                      size_t why_size);

/** CRC-32 (IEEE, reflected, init and final xor 0xFFFFFFFF) of n bytes. */
uint32_t regd_crc32(const void *data, size_t n);

#endif /* REGD_STATE_H */
