/** @file
 * radreg: the can-utils log format (`candump -L`, read by canplayer, log2asc
 * and `cantools decode`), one line at a time.
 *
 * The line parser and formatter are OS-free (no stdio, no allocation, no
 * locale; part of radreg_can). The small FILE*-based reader and writer at the
 * end live in radreg_canio; define RR_CANDUMP_NO_STDIO before including this
 * header to leave their declarations (and <stdio.h>) out, e.g. on a target
 * without stdio.
 *
 * Accepted line (the format candump -L writes):
 *
 *     (SECONDS.MICROS) IFNAME FRAME[ DIR]
 *
 *  - SECONDS: 1..13 decimal digits, MICROS: exactly 6 decimal digits. The
 *    timestamp becomes integer microseconds (int64_t, never a float), at
 *    most RR_CANDUMP_MAX_T_US (999999999999.999999 s, about 31,700 years):
 *    a time the core can hold (below RR_TIME_LIMIT_US) and to which a
 *    reader can add any period below 8e18 us without overflow. Anything
 *    else, a larger time included, is RR_CAN_E_TIMESTAMP.
 *  - IFNAME: 1..15 printable non-blank ASCII characters (Linux IFNAMSIZ),
 *    otherwise RR_CAN_E_IFNAME.
 *  - FRAME, where ID is 3 hex digits (standard id, at most 7FF) or 8 hex
 *    digits (extended id up to 1FFFFFFF, or an error frame: CAN_ERR_FLAG
 *    20000000 set, the low 29 bits are the error class; other values are
 *    RR_CAN_E_CANID):
 *      ID#DATA          classic data frame, 0..8 bytes (more: RR_CAN_E_DLC);
 *      ID#DATA_L        classic, 8 bytes with a raw DLC L = 9..F (len8_dlc);
 *      ID#R, ID#R<d>    remote request, optional length digit 0..8;
 *      `ID##<f>DATA`    CAN FD: `<f>` is one hex digit of flags, BRS = 1,
 *                       ESI = 2 and FDF = 4 (the FD marker newer kernels set;
 *                       8..F are RR_CAN_E_DATA); DATA must be a valid FD
 *                       length 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes
 *                       (otherwise RR_CAN_E_DLC).
 *    DATA is pairs of hex digits, either case, no separators (bad digits or
 *    an odd count: RR_CAN_E_DATA). Error frames must be classic data frames.
 *  - DIR: an optional direction marker " R" or " T" (candump -x), kept.
 *  - Fields are separated by exactly one space; nothing may follow.
 *  - Line end: one trailing "\n", "\r\n" or "\r" is ignored. A line that is
 *    empty or blank (spaces, tabs) or whose first non-blank character is '#'
 *    is a comment: RR_CANDUMP_SKIP, *out untouched.
 * Any other deviation is RR_CAN_E_SYNTAX. A NUL byte inside the line is a
 * syntax error.
 *
 * The formatter writes the same canonical form candump -L writes: seconds
 * zero-padded to at least 10 digits, 6 digits of microseconds, hex in upper
 * case, RTR length only when non-zero. Every line the parser accepts formats
 * back to a line that parses to the identical record; a log written by
 * candump -L formats back byte-identically (lower-case hex, an "R0" or a
 * short seconds field are normalised).
 */
#ifndef RADREG_CANDUMP_H
#define RADREG_CANDUMP_H

#include <stddef.h>
#include <stdint.h>

#include "radreg/can_codec.h"
#include "radreg/can_frame.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Longest interface name (Linux IFNAMSIZ - 1). */
#define RR_CANDUMP_IFNAME_MAX 15u

/** A buffer of this many bytes holds any line the formatter writes plus
 *  "\r\n" and the terminating NUL (the longest is about 190 characters). */
#define RR_CANDUMP_LINE_MAX 256u

/** Non-negative results of the parser and the reader. */
enum rr_candump_result {
    RR_CANDUMP_FRAME = 0, /**< a frame was parsed into *out */
    RR_CANDUMP_SKIP = 1,  /**< comment or blank line: nothing parsed */
    RR_CANDUMP_EOF = 2    /**< reader only: end of file */
};

/** Largest timestamp a line may carry, microseconds (see SECONDS above). */
#define RR_CANDUMP_MAX_T_US INT64_C(999999999999999999)

/** One log line. */
typedef struct rr_candump_rec {
    int64_t t_us;       /**< timestamp, microseconds (seconds * 1e6 + micros),
                             0 .. RR_CANDUMP_MAX_T_US */
    rr_can_frame frame; /**< id (no flag bits), len, flags RR_CAN_FLAG_*, data */
    char ifname[RR_CANDUMP_IFNAME_MAX + 1]; /**< NUL-terminated, 1..15 characters */
    uint8_t fdf;        /**< FD frames: the flags digit carried FDF (4); 0 or 1 */
    uint8_t len8_dlc;   /**< classic 8-byte data frames: raw DLC 9..15 after '_'; 0 = none */
    char dir;           /**< 'R', 'T', or 0 when the line has no direction marker */
} rr_candump_rec;

/**
 * Parse one line of `len` bytes (need not be NUL-terminated; `line` may be
 * NULL only if len is 0). Returns RR_CANDUMP_FRAME with *out filled,
 * RR_CANDUMP_SKIP for a comment or blank line, or a negative rr_can_status
 * as listed above; RR_CAN_E_ARG if `out` is NULL or line is NULL with
 * len > 0. *out is written only on RR_CANDUMP_FRAME.
 * O(len), no allocation, no stdio, reads only line[0 .. len-1].
 */
int rr_candump_parse(const char *line, size_t len, rr_candump_rec *out);

/**
 * Format `rec` as one line (no line terminator) into `buf` of `size` bytes,
 * NUL-terminated. Returns the line length in characters (excluding the NUL).
 * Errors: RR_CAN_E_ARG if rec or buf is NULL, or rec is not a record the
 * parser could produce (t_us < 0 or > RR_CANDUMP_MAX_T_US; ifname empty, longer than 15 or not
 * printable non-blank ASCII; id beyond 7FF (standard) or 1FFFFFFF; len not
 * valid for the frame type; RTR with FD, error or a len above 8; error frame
 * with FD or EFF; BRS / ESI / fdf without FD; len8_dlc outside 0, 9..15 or on
 * a frame that is not a classic 8-byte data frame; dir not 0, 'R' or 'T');
 * RR_CAN_E_SPACE if the line does not fit (buf[0] is then NUL when size > 0).
 * RR_CANDUMP_LINE_MAX bytes always suffice. O(line length), no allocation.
 */
int rr_candump_format(const rr_candump_rec *rec, char *buf, size_t size);

#ifndef RR_CANDUMP_NO_STDIO
#include <stdio.h>

/** Line reader state (radreg_canio). */
typedef struct rr_candump_reader {
    FILE *fp; /**< the stream read (the caller opens and closes it) */
    unsigned long line_no; /**< 1-based number of the last line read */
} rr_candump_reader;

/**
 * Start reading `fp` (opened by the caller, who also closes it).
 * Errors: RR_CAN_E_ARG if r or fp is NULL. O(1).
 */
int rr_candump_reader_init(rr_candump_reader *r, FILE *fp);

/**
 * Read lines into `buf` (`size` bytes, at least 2) until one holds a frame.
 * Returns RR_CANDUMP_FRAME (*out filled, buf holds the line without its
 * terminator, r->line_no its number), RR_CANDUMP_EOF at end of file, or a
 * negative status for a bad line, r->line_no naming it: the parse errors,
 * RR_CAN_E_TOOLONG for a line longer than size-1 characters without its
 * "\n" (the rest of the line is consumed), RR_CAN_E_IO for a read error. After an error on a line
 * the next call continues with the next line. RR_CAN_E_ARG if r, buf or out
 * is NULL or size < 2. O(line length) per line; no allocation.
 */
int rr_candump_read(rr_candump_reader *r, char *buf, size_t size, rr_candump_rec *out);

/**
 * Write `rec` as one line followed by "\n". Returns the number of characters
 * written (including the newline), RR_CAN_E_ARG (NULL fp, or as
 * rr_candump_format) or RR_CAN_E_IO. O(line length), no allocation.
 */
int rr_candump_write(FILE *fp, const rr_candump_rec *rec);
#endif /* RR_CANDUMP_NO_STDIO */

#ifdef __cplusplus
}
#endif

#endif /* RADREG_CANDUMP_H */
