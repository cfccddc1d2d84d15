/** @file
 * radreg: the CAN frame codec of the radreg protocol (drivers/can/radreg.dbc).
 *
 * OS-free C99: no allocation, no stdio, no libm, no global state; every
 * function is reentrant and touches only its arguments. Builds for a
 * microcontroller (Cortex-M4F) as well as for Linux.
 *
 * The DBC file drivers/can/radreg.dbc is the one source of truth; this codec
 * implements it by hand (cantools-generated-C style) and is checked against
 * cantools by tests/can (test vectors written by tests/can/gen_vectors.py).
 * drivers/can/PROTOCOL.md gives the rationale and the receiver rules.
 *
 * Conventions of this header:
 *  - Physical structs use rr_can_real for metres and radians (double, or
 *    float in a build configured with -DRADREG_CAN_REAL_FLOAT=ON, the
 *    firmware presets' choice: a single-precision FPU then does the codec's
 *    arithmetic and no soft-float double is linked) and integer types for
 *    ids, counters and microseconds. Angles are radians here (the DBC shows
 *    degrees): azimuth in [0, 2*pi), elevation in [-pi/2, pi/2], bias
 *    angles signed.
 *  - pack() rounds every value to its resolution (round half to even, like
 *    cantools / Python round()) and range-checks it against the DBC minimum
 *    and maximum (with cantools' tolerance of 1e-6 of a resolution step; a
 *    float codec adds one float ulp of the bound, the rounding of the
 *    division by the step itself):
 *    out-of-range values and NaN / infinity are rejected, never clamped.
 *    The one exception is azimuth, which is periodic: any value in
 *    [0, 2*pi) is accepted and a value that rounds to 2*pi is sent as 0.
 *  - pack() returns the payload length in bytes (> 0) and fills the whole
 *    rr_can_frame (id, len, flags, data; unused data bytes zero). unpack()
 *    returns the payload length too. Both return a negative rr_can_status on
 *    error and then leave the output untouched.
 *  - unpack() checks, in this order: NULL arguments (RR_CAN_E_ARG); error
 *    frame flag (RR_CAN_E_FLAGS); extended id or an id that is not this
 *    message's (RR_CAN_E_ID); RTR, or FD flag not matching the message
 *    (RR_CAN_E_FLAGS: an FD message in a classic frame is an error, and vice
 *    versa); payload length not exactly the message's (RR_CAN_E_DLC); a raw
 *    value outside the DBC range (RR_CAN_E_RANGE) or an undefined
 *    multiplexor value (RR_CAN_E_MUX). On an FD frame BRS and ESI are
 *    ignored; on a classic frame they, like any unknown flag bit, are
 *    RR_CAN_E_FLAGS. Reserved bits are ignored on receive and sent as zero.
 *  - Every function is O(1) (bounded by the 16-byte payload), not recursive,
 *    and needs well under 0.5 KiB of stack: the largest worst case is
 *    rr_can_plot_pack_parts() with 456 bytes on x86-64 with gcc -O2 (the
 *    ctest test can_no_recursion prints every function's figure; on the
 *    Cortex-M4F and M7 presets 404 and 448 bytes, docs/benchmarks.md).
 */
#ifndef RADREG_CAN_CODEC_H
#define RADREG_CAN_CODEC_H

#include <stdint.h>

#include "radreg/can_frame.h"
#include "radreg/rr_build.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The codec's number type for metres, radians and the Bias quality:
 *  RR_CAN_REAL_IS_FLOAT (from radreg/rr_build.h, CMake option
 *  RADREG_CAN_REAL_FLOAT) selects float, else double. Float keeps every
 *  signal within one resolution step: the widest physical signal, range, has
 *  20 bits of raw value, inside float's 24-bit significand. */
#if RR_CAN_REAL_IS_FLOAT
typedef float rr_can_real;
#else
typedef double rr_can_real;
#endif

/** Version of the protocol this codec implements (Heartbeat ProtocolVersion). */
#define RR_CAN_PROTOCOL_VERSION 1u

/** Radar ids on the bus: 0 .. RR_CAN_RADARS-1, the low 3 bits of the CAN id. */
#define RR_CAN_RADARS 8u

/** Payload lengths, bytes. */
#define RR_CAN_CLASSIC_LEN 8u  /**< every classic message */
#define RR_CAN_PLOTFD_LEN 16u  /**< PlotFD / CorrPlotFD */

/** Base ids (add the radar id 0..7 for the per-radar messages). */
#define RR_CAN_ID_PLOT_A 0x100u /**< PlotA_R<n>: range, azimuth, track */
#define RR_CAN_ID_PLOT_B 0x108u /**< PlotB_R<n>: elevation, timestamp */
#define RR_CAN_ID_PLOT_FD 0x110u /**< PlotFD_R<n>: a whole plot in one CAN FD frame */
#define RR_CAN_ID_CORR_PLOT_A 0x180u /**< CorrPlotA_R<n>: corrected PlotA */
#define RR_CAN_ID_CORR_PLOT_B 0x188u /**< CorrPlotB_R<n>: corrected PlotB */
#define RR_CAN_ID_CORR_PLOT_FD 0x190u /**< CorrPlotFD_R<n>: corrected PlotFD */
#define RR_CAN_ID_BIAS 0x200u /**< Bias_R<n>: the estimates, two pages */
#define RR_CAN_ID_PLATFORM 0x210u /**< Platform_R<n>: the extended platform model (issue 13) */
#define RR_CAN_ID_HEARTBEAT 0x700u /**< Heartbeat: regd's state and counters, 15 pages (no radar id) */

/** Signal limits that are not plain bit widths (see the DBC). */
#define RR_CAN_COUNTER_MAX 15u                 /**< 4-bit rolling counter */
#define RR_CAN_TRACK_MAX 4095u                 /**< 12-bit track number */
#define RR_CAN_TIMESTAMP_MAX 0xFFFFFFFFFFFFll  /**< 48 bits of microseconds: 8.9 years */
#define RR_CAN_RANGE_MAX_M 524287.5            /**< 20 bits of 0.5 m */
#define RR_CAN_BIAS_RANGE_MIN_M (-5242.88)     /**< 20 bits signed of 0.01 m */
#define RR_CAN_BIAS_RANGE_MAX_M 5242.87 /**< 20 bits signed of 0.01 m */
#define RR_CAN_HB_SEQUENCE_MAX 0xFFFFFFu       /**< 24 bits */

/** Status codes. RR_CAN_OK is zero; errors are negative and stable. */
typedef enum rr_can_status {
    RR_CAN_OK = 0,
    RR_CAN_E_ARG = -1,         /**< NULL pointer or argument outside its documented domain */
    RR_CAN_E_ID = -2,          /**< frame id is not this message's / not in the protocol (or extended) */
    RR_CAN_E_DLC = -3,         /**< payload length wrong for the message or the frame type */
    RR_CAN_E_FLAGS = -4,       /**< frame format wrong: FD vs classic, RTR, error frame */
    RR_CAN_E_RANGE = -5,       /**< a signal outside its DBC range */
    RR_CAN_E_NONFINITE = -6,   /**< a physical value is NaN or infinite */
    RR_CAN_E_MUX = -7,         /**< multiplexor (page) value not defined */
    RR_CAN_E_NOT_PLOT = -8,    /**< assembler: the frame is not a plot or corrected plot */
    RR_CAN_E_NO_A = -9,        /**< assembler: part B without a pending part A */
    RR_CAN_E_INCOMPLETE = -10, /**< assembler: part A replaced a pending A (old one dropped) */
    RR_CAN_E_COUNTER = -11,    /**< assembler: part B counter differs from the pending A's */
    RR_CAN_E_DUP = -12,        /**< assembler: duplicate of the last part seen */
    RR_CAN_E_LATE = -13,       /**< assembler: part B came more than max_gap_us after its A */
    RR_CAN_E_SYNTAX = -14,     /**< candump: line structure not recognised */
    RR_CAN_E_TIMESTAMP = -15,  /**< candump: timestamp malformed or out of range */
    RR_CAN_E_IFNAME = -16,     /**< candump: interface name empty or longer than 15 */
    RR_CAN_E_CANID = -17,      /**< candump: identifier field malformed or out of range */
    RR_CAN_E_DATA = -18,       /**< candump: data field not pairs of hex digits */
    RR_CAN_E_SPACE = -19,      /**< output buffer too small */
    RR_CAN_E_TOOLONG = -20,    /**< candump reader: line longer than the caller's buffer */
    RR_CAN_E_IO = -21          /**< candump reader / writer: stdio error */
} rr_can_status;

/** Number of status codes, for tables indexed by -status. */
#define RR_CAN_STATUS_COUNT 22

/** Message kinds of the protocol. */
typedef enum rr_can_kind {
    RR_CAN_KIND_PLOT_A = 0,
    RR_CAN_KIND_PLOT_B = 1,
    RR_CAN_KIND_PLOT_FD = 2,
    RR_CAN_KIND_CORR_PLOT_A = 3,
    RR_CAN_KIND_CORR_PLOT_B = 4,
    RR_CAN_KIND_CORR_PLOT_FD = 5,
    RR_CAN_KIND_BIAS = 6,
    RR_CAN_KIND_HEARTBEAT = 7,
    RR_CAN_KIND_PLATFORM = 8
} rr_can_kind;
#define RR_CAN_KIND_COUNT 9 /**< number of rr_can_kind values */

/** Plot streams: radar plots and the daemon's corrected plots. */
typedef enum rr_can_stream {
    RR_CAN_STREAM_PLOT = 0,
    RR_CAN_STREAM_CORR = 1
} rr_can_stream;
#define RR_CAN_STREAM_COUNT 2 /**< number of rr_can_stream values */

/** Bias_R<n> pages (the multiplexor `Page`). */
typedef enum rr_can_bias_page {
    RR_CAN_BIAS_PAGE_ESTIMATE = 0,  /**< BiasRange, BiasAzimuth, BiasElevation */
    RR_CAN_BIAS_PAGE_STATISTICS = 1 /**< Estimator, Quality, Samples */
} rr_can_bias_page;

/** Bias `Status` value table. */
typedef enum rr_can_bias_status {
    RR_CAN_BIAS_CONVERGING = 0,
    RR_CAN_BIAS_VALID = 1,
    RR_CAN_BIAS_STALE = 2,
    RR_CAN_BIAS_RESET = 3
} rr_can_bias_status;

/** Bias `Estimator` value table (equal to rr_estimator_kind; all 8 values of
 *  the 3-bit field are used). */
typedef enum rr_can_estimator {
    RR_CAN_EST_IGMSR = 0,
    RR_CAN_EST_MSR = 1,
    RR_CAN_EST_LS = 2,      /**< least squares over a window (window mean) */
    RR_CAN_EST_RLS = 3,     /**< recursive least squares with forgetting */
    RR_CAN_EST_KF = 4,      /**< Kalman filter */
    RR_CAN_EST_IGMSR_T = 5, /**< IGMSR, trend variant */
    RR_CAN_EST_CVKF = 6,    /**< constant-velocity Kalman filter */
    RR_CAN_EST_IGMSR_A = 7  /**< IGMSR-A, adaptive bank */
} rr_can_estimator;
#define RR_CAN_EST_MAX 7u /**< largest rr_can_estimator value */

/** Heartbeat `State` value table (4..7 reserved: out of range). */
typedef enum rr_can_hb_state {
    RR_CAN_HB_STARTING = 0,
    RR_CAN_HB_RUNNING = 1,
    RR_CAN_HB_DEGRADED = 2,
    RR_CAN_HB_STOPPING = 3
} rr_can_hb_state;

/** Heartbeat pages (the multiplexor `Page`): 0 info, then one counter each. */
typedef enum rr_can_hb_page {
    RR_CAN_HB_INFO = 0,           /**< ProtocolVersion, MainRadar */
    RR_CAN_HB_RX_FRAMES = 1,      /**< frames received */
    RR_CAN_HB_UNKNOWN_ID = 2,     /**< rejected: id not in the protocol */
    RR_CAN_HB_WRONG_DLC = 3,      /**< rejected: length or format */
    RR_CAN_HB_OUT_OF_RANGE = 4,   /**< rejected: signal out of range */
    RR_CAN_HB_UNMATCHED_PART = 5, /**< plot parts dropped (no A, incomplete, mismatch, late) */
    RR_CAN_HB_DUPLICATE = 6,      /**< duplicates dropped */
    RR_CAN_HB_TIME_BACKWARDS = 7, /**< plots with a timestamp not after the previous one */
    RR_CAN_HB_ERROR_FRAMES = 8,   /**< CAN error frames */
    RR_CAN_HB_KERNEL_DROPS = 9,   /**< frames dropped by the kernel */
    RR_CAN_HB_TX_DROPS = 10,      /**< frames regd failed to send */
    /* added within protocol 1 (a receiver ignores pages it does not know) */
    RR_CAN_HB_PARSE_ERRORS = 11,  /**< input records that were not frames (replay log lines) */
    RR_CAN_HB_TRACKS_DROPPED = 12,/**< main tracks evicted or not kept: capacity */
    RR_CAN_HB_FORCED = 13,        /**< pending plots decided early (list full): capacity */
    RR_CAN_HB_CAPACITY_EPISODES = 14 /**< capacity episodes started */
} rr_can_hb_page;
#define RR_CAN_HB_PAGE_COUNT 15 /**< heartbeat pages, 0 .. 14 */

/** PlotA_R<n> / CorrPlotA_R<n>: the first part of a plot over classic CAN. */
typedef struct rr_can_plot_a {
    int64_t timestamp_us; /**< detection time, us on the mission clock, 0 .. RR_CAN_TIMESTAMP_MAX */
    uint16_t track;       /**< radar's track number, 0 .. 4095 */
    uint8_t radar;        /**< radar id 0..7 (the low 3 bits of the CAN id) */
    uint8_t counter;      /**< rolling counter 0..15, same in part B */
} rr_can_plot_a;

/** PlotB_R<n> / CorrPlotB_R<n>: the second part. */
typedef struct rr_can_plot_b {
    rr_can_real range_m;       /**< slant range, metres, 0 .. 524287.5, resolution 0.5 */
    rr_can_real azimuth_rad;   /**< radians, [0, 2*pi), resolution 2*pi/65536 */
    rr_can_real elevation_rad; /**< radians, [-pi/2, pi/2], resolution 0.003 degree */
    uint8_t radar;        /**< radar id 0..7 */
    uint8_t counter;      /**< the counter of part A */
    uint8_t quality;      /**< radar quality / SNR figure 0..255 */
} rr_can_plot_b;

/** A whole plot: PlotFD_R<n> / CorrPlotFD_R<n>, and what the assembler returns. */
typedef struct rr_can_plot {
    int64_t timestamp_us;      /**< as rr_can_plot_a */
    rr_can_real range_m;       /**< as rr_can_plot_b */
    rr_can_real azimuth_rad;   /**< as rr_can_plot_b */
    rr_can_real elevation_rad; /**< as rr_can_plot_b */
    uint16_t track;            /**< as rr_can_plot_a */
    uint8_t radar;             /**< radar id 0..7 */
    uint8_t counter;           /**< rolling counter 0..15 (sent in both parts over classic CAN) */
    uint8_t quality;           /**< as rr_can_plot_b */
} rr_can_plot;

/** Bias_R<n>: one page of a relative bias estimate. Only the fields of `page`
 *  are packed; unpack sets the other page's fields to zero. */
typedef struct rr_can_bias {
    /* page 0 (estimate) */
    rr_can_real bias_range_m;       /**< radar minus main radar, metres, -5242.88 .. 5242.87, res 0.01 */
    rr_can_real bias_azimuth_rad;   /**< radians, -13.1072 .. 13.1071 degree, res 0.0001 degree */
    rr_can_real bias_elevation_rad; /**< radians, same range and resolution */
    /* page 1 (statistics) */
    rr_can_real quality;            /**< 0 .. 1, resolution 0.001 */
    uint32_t samples;          /**< samples behind the estimate */
    uint8_t estimator;         /**< rr_can_estimator, 0 .. 5 */
    /* both pages */
    uint8_t radar;             /**< radar id 0..7 */
    uint8_t page;              /**< rr_can_bias_page */
    uint8_t counter;           /**< 0..15, same in both pages of one estimate */
    uint8_t status;            /**< rr_can_bias_status, 0..3 */
} rr_can_bias;

/** Platform_R<n> pages (the multiplexor `Page`): one parameter of the
 *  extended platform model each, in radreg/platform.h's order
 *  (RR_PLATFORM_SITE_X .. RR_PLATFORM_CLOCK_S). */
typedef enum rr_can_platform_page {
    RR_CAN_PLATFORM_SITE_X = 0, /**< SiteX, SiteXStdErr: metres, res 0.01 m */
    RR_CAN_PLATFORM_SITE_Y = 1, /**< SiteY, SiteYStdErr */
    RR_CAN_PLATFORM_SITE_Z = 2, /**< SiteZ, SiteZStdErr */
    RR_CAN_PLATFORM_PITCH = 3,  /**< Pitch, PitchStdErr: radians here, degrees on the bus, res 1e-5 degree */
    RR_CAN_PLATFORM_ROLL = 4,   /**< Roll, RollStdErr */
    RR_CAN_PLATFORM_CLOCK = 5   /**< Clock, ClockStdErr: seconds, res 1e-4 s */
} rr_can_platform_page;
#define RR_CAN_PLATFORM_PAGE_COUNT 6 /**< Platform_R<n> pages, 0 .. 5 */

/** Platform_R<n> `ParamStatus` value table (radreg/platform.h's rr_param_status). */
typedef enum rr_can_param_status {
    RR_CAN_PARAM_OFF = 0,
    RR_CAN_PARAM_UNOBSERVABLE = 1,
    RR_CAN_PARAM_ESTIMATED = 2,
    RR_CAN_PARAM_ZERO = 3
} rr_can_param_status;

/** Largest value and standard error each page carries (SI units of the C
 *  API; the value's range is symmetric but for one step: -max-step .. max). */
#define RR_CAN_PLATFORM_SITE_MAX_M 83886.07 /**< largest site offset component, m */
#define RR_CAN_PLATFORM_SITE_SE_MAX_M 167772.15 /**< largest standard error of a site component, m */
#define RR_CAN_PLATFORM_TILT_MAX_DEG 83.88607 /**< largest pitch or roll, degrees */
#define RR_CAN_PLATFORM_TILT_SE_MAX_DEG 167.77215 /**< largest standard error of pitch or roll, degrees */
#define RR_CAN_PLATFORM_CLOCK_MAX_S 838.8607 /**< largest clock offset, s */
#define RR_CAN_PLATFORM_CLOCK_SE_MAX_S 1677.7215 /**< largest standard error of the clock offset, s */

/** Platform_R<n>: one parameter of radar `radar`'s extended platform model
 *  relative to the main radar. */
typedef struct rr_can_platform {
    rr_can_real value;      /**< metres (pages 0..2), radians (3, 4), seconds (5) */
    rr_can_real std_error;  /**< same unit, >= 0 */
    uint8_t radar;          /**< radar id 0..7 */
    uint8_t page;           /**< rr_can_platform_page, 0..5 */
    uint8_t counter;        /**< 0..15, same in the six pages of one publication */
    uint8_t status;         /**< rr_can_param_status, 0..3 */
} rr_can_platform;

/** Heartbeat: one page. Only the fields of `page` are packed; unpack sets the
 *  others to zero. */
typedef struct rr_can_heartbeat {
    uint32_t sequence;        /**< burst number 0 .. 2^24-1, same in all pages of a burst */
    uint32_t count;           /**< pages 1..10: the page's counter (wraps at 2^32) */
    uint8_t page;             /**< rr_can_hb_page, 0 .. 14 */
    uint8_t state;            /**< rr_can_hb_state, 0..3 */
    uint8_t protocol_version; /**< page 0 */
    uint8_t main_radar;       /**< page 0: 0..7 */
} rr_can_heartbeat;

/**
 * Human-readable name of a status code ("ok", "bad argument", ...).
 * Returns a static string, never NULL ("unknown status" for other values).
 * O(1).
 */
const char *rr_can_status_str(int status);

/**
 * Message name without the radar suffix ("PlotA", "CorrPlotFD", "Heartbeat").
 * Returns a static string, never NULL ("?" for an invalid kind). O(1).
 */
const char *rr_can_kind_name(int kind);

/**
 * Classify a frame by its identifier.
 * Returns the rr_can_kind (>= 0) and, if `radar` is not NULL, stores the radar
 * id (0 for the Heartbeat). Looks at the id and the EFF/ERR flags only; the
 * length and the FD flag are checked by unpack().
 * Errors: RR_CAN_E_ARG if `f` is NULL; RR_CAN_E_FLAGS for an error frame;
 * RR_CAN_E_ID for an extended id or an id outside the protocol. *radar is
 * written only on success. O(1), no side effects.
 */
int rr_can_classify(const rr_can_frame *f, uint8_t *radar);

/**
 * The CAN id of message `kind` of radar `radar` (radar is ignored for the
 * Heartbeat but must still be 0..7).
 * Returns the id (> 0), or RR_CAN_E_ARG if kind is not an rr_can_kind or
 * radar > 7. O(1).
 */
int32_t rr_can_msg_id(int kind, unsigned radar);

/**
 * Payload length of message `kind` in bytes (8, or 16 for the FD plots),
 * or RR_CAN_E_ARG for an invalid kind. O(1).
 */
int rr_can_msg_len(int kind);

/* ---- Plots ---------------------------------------------------------------
 * pack errors: RR_CAN_E_ARG (NULL, radar > 7); RR_CAN_E_RANGE (counter > 15,
 * track > 4095, timestamp outside 0 .. 2^48-1, range outside 0 .. 524287.5 m,
 * azimuth outside [0, 2*pi), elevation outside [-pi/2, pi/2]);
 * RR_CAN_E_NONFINITE (a NaN or infinite value).
 * unpack errors: as in the header comment; RR_CAN_E_RANGE only for an
 * elevation raw value beyond +-90 degrees (every other raw value is valid).
 * An elevation of exactly +-90 degrees (raw +-30000) decodes to exactly
 * +-pi/2 as rr_can_real (the product raw * step would round beyond it), so
 * it passes the core's [-pi/2, pi/2] check.
 * PlotFD frames are sent with the FD and BRS flags set.
 */
/** Pack a PlotA frame. Returns 8 or a pack error above. O(1). */
int rr_can_plot_a_pack(const rr_can_plot_a *src, rr_can_frame *dst);
/** Unpack a PlotA frame. Returns RR_CAN_OK or an unpack error. O(1). */
int rr_can_plot_a_unpack(const rr_can_frame *src, rr_can_plot_a *dst);
/** Pack a PlotB frame. Returns 8 or a pack error above. O(1). */
int rr_can_plot_b_pack(const rr_can_plot_b *src, rr_can_frame *dst);
/** Unpack a PlotB frame. Returns RR_CAN_OK or an unpack error. O(1). */
int rr_can_plot_b_unpack(const rr_can_frame *src, rr_can_plot_b *dst);
/** Pack a PlotFD frame (FD and BRS set). Returns 16 or a pack error above. O(1). */
int rr_can_plot_fd_pack(const rr_can_plot *src, rr_can_frame *dst);
/** Unpack a PlotFD frame. Returns RR_CAN_OK or an unpack error. O(1). */
int rr_can_plot_fd_unpack(const rr_can_frame *src, rr_can_plot *dst);
/* The same layouts for the corrected plots (CorrPlotA/B/FD_R<n>). */
/** As rr_can_plot_a_pack, for CorrPlotA_R<n>. O(1). */
int rr_can_corrplot_a_pack(const rr_can_plot_a *src, rr_can_frame *dst);
/** As rr_can_plot_a_unpack, for CorrPlotA_R<n>. O(1). */
int rr_can_corrplot_a_unpack(const rr_can_frame *src, rr_can_plot_a *dst);
/** As rr_can_plot_b_pack, for CorrPlotB_R<n>. O(1). */
int rr_can_corrplot_b_pack(const rr_can_plot_b *src, rr_can_frame *dst);
/** As rr_can_plot_b_unpack, for CorrPlotB_R<n>. O(1). */
int rr_can_corrplot_b_unpack(const rr_can_frame *src, rr_can_plot_b *dst);
/** As rr_can_plot_fd_pack, for CorrPlotFD_R<n>. O(1). */
int rr_can_corrplot_fd_pack(const rr_can_plot *src, rr_can_frame *dst);
/** As rr_can_plot_fd_unpack, for CorrPlotFD_R<n>. O(1). */
int rr_can_corrplot_fd_unpack(const rr_can_frame *src, rr_can_plot *dst);

/**
 * Pack a whole plot as the part A and part B frames of `stream` (PlotA/PlotB
 * or CorrPlotA/CorrPlotB), in the order they must be sent: *a first.
 * Returns 8 (each payload's length) or the pack errors above, RR_CAN_E_ARG
 * also for an invalid stream or a == b. Both frames are written only on
 * success. O(1).
 */
int rr_can_plot_pack_parts(const rr_can_plot *src, int stream, rr_can_frame *a, rr_can_frame *b);

/* ---- Bias and heartbeat --------------------------------------------------
 * bias pack errors: RR_CAN_E_ARG (NULL, radar > 7); RR_CAN_E_MUX (page > 1);
 * RR_CAN_E_RANGE (counter > 15, status > 3; page 0: a bias beyond its range;
 * page 1: estimator > 5, quality outside [0, 1]); RR_CAN_E_NONFINITE.
 * bias unpack: RR_CAN_E_MUX for page 2 or 3, RR_CAN_E_RANGE for estimator
 * 6..7 or quality raw > 1000.
 * heartbeat pack errors: RR_CAN_E_ARG (NULL); RR_CAN_E_MUX (page > 10);
 * RR_CAN_E_RANGE (state > 3, sequence > 2^24-1, page 0: main_radar > 7).
 * heartbeat unpack: RR_CAN_E_MUX for page 11..15, RR_CAN_E_RANGE for state 4..7.
 */
/** Pack one Bias_R<n> page (src->page 0 or 1). Returns 8 or a bias pack error above. O(1). */
int rr_can_bias_pack(const rr_can_bias *src, rr_can_frame *dst);
/** Unpack a Bias_R<n> frame (either page). Returns RR_CAN_OK or a bias unpack error above.
 *  O(1). */
int rr_can_bias_unpack(const rr_can_frame *src, rr_can_bias *dst);

/**
 * The Bias page a receiver decodes from rr_can_bias_pack(src): every
 * physical value rounded to its signal's resolution as pack rounds it, the
 * other page's fields zero. For a caller that must act on exactly what the
 * bus carries (regd corrects plots with it) without packing and unpacking a
 * frame. Returns RR_CAN_OK or the bias pack errors; *dst is written only on
 * success. O(1).
 */
int rr_can_bias_quantised(const rr_can_bias *src, rr_can_bias *dst);
/** Pack one heartbeat page (src->page 0 .. 10). Returns 8 or a heartbeat pack error above.
 *  O(1). */
int rr_can_heartbeat_pack(const rr_can_heartbeat *src, rr_can_frame *dst);
/** Unpack a heartbeat frame (any page). Returns RR_CAN_OK or a heartbeat unpack error
 *  above. O(1). */
int rr_can_heartbeat_unpack(const rr_can_frame *src, rr_can_heartbeat *dst);

/**
 * Platform_R<n> (cantools-style): pack returns the payload length (8) or a
 * negative rr_can_status, *dst written only on success: RR_CAN_E_ARG (NULL,
 * radar > 7), RR_CAN_E_MUX (page > 5), RR_CAN_E_RANGE (counter > 15,
 * status > 3, the value or the standard error outside its signal's range,
 * a negative standard error), RR_CAN_E_NONFINITE. unpack returns the length
 * or RR_CAN_E_ID / E_FLAGS / E_DLC (the frame checks of every unpack),
 * RR_CAN_E_MUX for page 6..15; every raw value of the other signals is
 * valid. O(1), no allocation.
 */
int rr_can_platform_pack(const rr_can_platform *src, rr_can_frame *dst);
/** Unpack a Platform_R<n> frame (see rr_can_platform_pack for the returns). O(1). */
int rr_can_platform_unpack(const rr_can_frame *src, rr_can_platform *dst);

/* ---- Plot assembler ------------------------------------------------------
 * Joins PlotA/PlotB (and CorrPlotA/CorrPlotB) parts into whole plots. One slot
 * per (stream, radar); parts of different radars and streams may interleave
 * freely. The rules, per slot, for a frame that unpacks cleanly:
 *
 *  1. Duplicate: a frame byte-identical (same kind, same payload) to the last
 *     frame accepted in its slot is RR_CAN_E_DUP and changes nothing (a
 *     gateway or a retransmission repeated it).
 *  2. Part A: stored as the pending A with its receive time. If an A was
 *     already pending, that A is dropped (its B was lost) and counted, and
 *     RR_CAN_E_INCOMPLETE is returned (the new A is kept and waits);
 *     otherwise RR_CAN_ASM_WAITING.
 *  3. Part B: with no pending A, RR_CAN_E_NO_A (its A was lost). With a
 *     pending A received more than max_gap_us earlier (max_gap_us > 0),
 *     both are dropped: RR_CAN_E_LATE. With a pending A of another counter,
 *     both are dropped: RR_CAN_E_COUNTER (frames of two plots were lost).
 *     Otherwise the plot is complete: RR_CAN_ASM_COMPLETE, *out filled and
 *     the slot is empty again.
 *  4. PlotFD / CorrPlotFD: complete on its own (RR_CAN_ASM_COMPLETE); it
 *     does not touch a pending A.
 *
 * A frame that fails unpack (id, length, flags, range) returns that error,
 * is counted in stats.invalid and changes nothing. Any other kind of frame is
 * RR_CAN_E_NOT_PLOT (not counted). The sender must send A then B of one plot
 * before the next A of the same radar (see PROTOCOL.md: CAN controllers send
 * queued frames lowest id first, so use a FIFO).
 */

/** Non-negative results of rr_can_asm_push(). */
enum rr_can_asm_result {
    RR_CAN_ASM_WAITING = 0, /**< part A stored, waiting for part B */
    RR_CAN_ASM_COMPLETE = 1 /**< a whole plot is in *out */
};

/** Event counters of an assembler (each wraps at 2^32). */
typedef struct rr_can_asm_stats {
    uint32_t complete;   /**< plots returned */
    uint32_t incomplete; /**< pending A dropped: another A came first, or expired */
    uint32_t no_a;       /**< part B without a pending A */
    uint32_t mismatch;   /**< part B with another counter (A and B dropped) */
    uint32_t late;       /**< part B after max_gap_us (A and B dropped) */
    uint32_t duplicate;  /**< duplicates ignored */
    uint32_t invalid;    /**< plot frames that failed unpack */
} rr_can_asm_stats;

/** One slot; the fields are internal. */
typedef struct rr_can_asm_slot {
    rr_can_plot_a a;        /**< the pending part A, valid when has_a */
    int64_t a_rx_us;        /**< its receive time */
    uint8_t has_a;          /**< 1 while a part A waits for its part B */
    uint8_t last_kind;      /**< kind of the last accepted frame + 1; 0 = none */
    uint8_t last_len;       /**< payload length of that frame (duplicate check) */
    uint8_t last_data[RR_CAN_PLOTFD_LEN]; /**< its payload (duplicate check) */
} rr_can_asm_slot;

/** Assembler state, caller-owned; 808 bytes (x86-64 and Cortex-M4). No internal pointers. */
typedef struct rr_can_asm {
    rr_can_asm_slot slot[RR_CAN_STREAM_COUNT][RR_CAN_RADARS]; /**< per stream and radar */
    int64_t max_gap_us;     /**< 0: no limit */
    rr_can_asm_stats stats; /**< counters since init */
} rr_can_asm;

/**
 * Initialise (or reset) an assembler: all slots empty, statistics zero.
 * `max_gap_us` is the longest accepted time between a part A and its B on
 * the caller's receive clock, microseconds (0 = no limit; a value of a few
 * milliseconds suits a bus where B follows A directly).
 * Errors: RR_CAN_E_ARG if `as` is NULL or max_gap_us < 0. O(1) in the
 * (fixed) slot count; no allocation.
 */
int rr_can_asm_init(rr_can_asm *as, int64_t max_gap_us);

/**
 * Feed one received frame. `now_us` is its receive time (caller's monotonic
 * clock, microseconds); it is used only for the max_gap_us rule.
 * Returns RR_CAN_ASM_WAITING, RR_CAN_ASM_COMPLETE (then *out holds the plot
 * and, if `stream` is not NULL, *stream its rr_can_stream), or a negative
 * rr_can_status as listed above; *out and *stream are written only on
 * RR_CAN_ASM_COMPLETE. RR_CAN_E_ARG if `as`, `f` or `out` is NULL.
 * O(1), no allocation.
 */
int rr_can_asm_push(rr_can_asm *as, const rr_can_frame *f, int64_t now_us, rr_can_plot *out,
                    rr_can_stream *stream);

/**
 * rr_can_asm_push for a frame the caller has already classified: `kind` and
 * `radar` are what rr_can_classify(f, &radar) returned (>= 0), so the frame's
 * id is not looked at again (a receiver classifies each frame once). Results
 * as rr_can_asm_push; RR_CAN_E_ARG also for a kind that is not an rr_can_kind
 * or a radar >= RR_CAN_RADARS. O(1), no allocation.
 */
int rr_can_asm_push_classified(rr_can_asm *as, const rr_can_frame *f, int kind, uint8_t radar,
                               int64_t now_us, rr_can_plot *out, rr_can_stream *stream);

/**
 * Drop every pending part A received more than max_gap_us before `now_us`
 * (counted in stats.incomplete), e.g. from a periodic timer so that a radar
 * that went silent does not keep a stale A. Does nothing when max_gap_us is 0.
 * Returns the number of parts dropped (>= 0), or RR_CAN_E_ARG if `as` is
 * NULL. O(slots).
 */
int rr_can_asm_expire(rr_can_asm *as, int64_t now_us);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_CAN_CODEC_H */
