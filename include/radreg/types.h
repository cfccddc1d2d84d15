/** @file
 * radreg: radar bias registration. Common types, status codes and units.
 *
 * Conventions used by every radreg header (stated once, here):
 *
 *  - Frame: a common local east-north-up (ENU) Cartesian frame, metres.
 *    x = east, y = north, z = up. Each radar has a site position in it.
 *  - Spherical measurement (r, az, el) of a radar, relative to its site:
 *      r  : slant range, metres, > 0;
 *      az : azimuth, radians, measured clockwise from north (+y) towards
 *           east (+x); radreg outputs it in [0, 2*pi);
 *      el : elevation, radians, up from the horizontal plane, in
 *           [-pi/2, pi/2].
 *    So x = r sin(az) cos(el), y = r cos(az) cos(el), z = r sin(el)
 *    (paper eq. 4).
 *  - A bias or a bias sample is an rr_sph too: (metres, radians, radians).
 *    The relative bias of radar j is bias_j - bias_main: what radar j's
 *    measurement carries in excess of the main radar's. A plot of radar j is
 *    corrected by subtracting it.
 *  - Time: rr_time_us, signed 64-bit microseconds on the caller's clock
 *    (monotonic or epoch, as long as all radars share it). Never float, so
 *    that a float build keeps microsecond resolution over a long mission.
 *
 * Library code never allocates, prints, aborts or calls the OS. Every
 * function that can fail returns an rr_status; RR_OK is zero and every
 * error is negative.
 *
 * Threads and interrupts: the core holds no global mutable state (no
 * writable static or global data in any of its objects: tests/docs checks
 * it with readelf). Every function touches only its arguments, so calls on
 * different structs may run at once, in different threads or in an ISR and
 * the main loop, with no locking; calls on one struct must not overlap (the
 * caller serialises them: a mutex, or one owner). Nothing blocks; cost
 * bounds are stated per function. docs/integrating.md has the details.
 */
#ifndef RADREG_TYPES_H
#define RADREG_TYPES_H

#include <stddef.h>
#include <stdint.h>

#include "radreg/rr_build.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @typedef rr_real
 *  The core's floating-point type: double, or float with -DRADREG_REAL_FLOAT=ON
 *  (RR_REAL_IS_FLOAT). */
#if RR_REAL_IS_FLOAT
typedef float rr_real;
#else
typedef double rr_real;
#endif

/** Microseconds on the shared clock of all radars. */
typedef int64_t rr_time_us;

/** The time domain of the core: |t| <= RR_TIME_LIMIT_US (1e18 us, about
 *  31,700 years either side of the clock's epoch). Plots and samples outside
 *  it are refused, and stored times saturate at it when shifted, so that the
 *  difference of any two times (<= 2e18) and the sum of a time and any
 *  duration below 7e18 us fit int64 without overflow. */
#define RR_TIME_LIMIT_US INT64_C(1000000000000000000)

/** Status codes. RR_OK is 0; errors are negative and stable (part of the ABI). */
typedef enum rr_status {
    RR_OK = 0,
    RR_E_ARG = -1,         /**< NULL pointer or argument outside its documented domain */
    RR_E_NONFINITE = -2,   /**< an input is NaN or infinite */
    RR_E_RANGE = -3,       /**< range not positive */
    RR_E_ILLCOND = -4,     /**< Jacobian ill-conditioned (target too near the zenith) */
    RR_E_IMPLAUSIBLE = -5, /**< sample beyond the configured plausibility bound */
    RR_E_CONFIG = -6,      /**< invalid configuration */
    RR_E_FULL = -7,        /**< fixed capacity exhausted (the item was not stored) */
    RR_E_TIME = -8,        /**< timestamp not after the previous one where order is required */
    RR_E_NOPAIR = -9,      /**< no partner could be found (no association, gap too long) */
    RR_E_EMPTY = -10,      /**< nothing to report yet (no sample accepted) */
    RR_E_STATE = -11       /**< a state struct fails its consistency check */
} rr_status;

/** Number of distinct status codes, for tables indexed by -status. */
#define RR_STATUS_COUNT 12

/** Spherical triple: range metres, azimuth radians, elevation radians.
 *  Used for measurements, biases and bias samples alike. */
typedef struct rr_sph {
    rr_real r; /**< range component, metres */
    rr_real az; /**< azimuth component, radians */
    rr_real el; /**< elevation component, radians */
} rr_sph;

/** Cartesian ENU vector, metres. */
typedef struct rr_vec3 {
    rr_real x; /**< east, metres */
    rr_real y; /**< north, metres */
    rr_real z; /**< up, metres */
} rr_vec3;

/** Row-major 3x3 matrix. */
typedef struct rr_mat3 {
    rr_real m[3][3]; /**< row-major: m[row][column] */
} rr_mat3;

/** One radar plot (a detection associated to the radar's own track). */
typedef struct rr_plot {
    rr_time_us t;   /**< detection time, microseconds */
    rr_sph m;       /**< measurement (r, az, el) relative to the radar's site */
    uint16_t track; /**< the radar's own track number; numbers differ between radars */
    uint8_t radar;  /**< radar id, 0 .. RR_MAX_RADARS-1 */
    uint8_t quality;/**< radar-reported quality / SNR figure, 0..255, carried through */
} rr_plot;

/**
 * Human-readable name of a status code ("ok", "bad argument", ...).
 * Returns a static string; never NULL (unknown codes give "unknown status").
 * O(1), no side effects.
 */
const char *rr_status_str(rr_status s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_TYPES_H */
