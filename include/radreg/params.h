/** @file
 * radreg parameter table: every configuration parameter of the estimators,
 * the pairing engine and the radars, one record each: its name (the key of
 * rr_estimator_config_set / rr_pairing_config_set and of a configuration
 * file), what it applies to, its type, unit, whether it is an angle, and its
 * domain. The domains keep the estimators finite (no NaN or infinity from
 * any accepted configuration) and are enforced by rr_estimator_config_check
 * and rr_pairing_config_check; the setters accept exactly the keys of this
 * table. Configuration front ends (regd's INI keys and --help, radsim's
 * regdconf) are generated from it, so there is one list to keep.
 *
 * Adding a parameter (or an estimator kind): one row in src/params.c, the
 * field in the setter and getter (src/estimator.c or src/pairing.c).
 *
 * Memory: a static const table; nothing is allocated. O(rows) look-ups.
 */
#ifndef RADREG_PARAMS_H
#define RADREG_PARAMS_H

#include <stddef.h>
#include <stdint.h>

#include "radreg/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* rr_param.scope: bit k (k < RR_EST_KIND_COUNT) for estimator kind k, and: */
#define RR_PARAM_KIND(k) (1u << (unsigned)(k)) /**< estimator kind k (rr_estimator_kind) */
#define RR_PARAM_PAIRING (1u << 16)            /**< the pairing engine (rr_pairing_config_set) */
#define RR_PARAM_RADAR (1u << 17)              /**< a radar's site / noise (rr_pairing_config) */

/** Type of a parameter's value (always passed as a double). */
typedef enum rr_param_type {
    RR_PARAM_REAL = 0,   /**< a finite real */
    RR_PARAM_UINT = 1,   /**< a whole number */
    RR_PARAM_BOOL = 2,   /**< 0 or 1 */
    RR_PARAM_CHOICE = 3  /**< a whole number naming one of a few choices (see note) */
} rr_param_type;

/* rr_param.bounds */
#define RR_PARAM_MIN_OPEN 0x1u /**< min itself is excluded */
#define RR_PARAM_MAX_OPEN 0x2u /**< max itself is excluded */
#define RR_PARAM_NO_MIN 0x4u   /**< no lower bound (any finite value) */
#define RR_PARAM_NO_MAX 0x8u   /**< no upper bound (any finite value) */
#define RR_PARAM_SET_ONLY 0x10u /**< a setter shorthand with no field of its own (not checked
                                     by the config checks: bandwidth_scale sets bandwidth_*) */

/** One row of the parameter table: a configuration key, its domain and its doc. */
typedef struct rr_param {
    const char *name;  /**< the key, e.g. "noise_az" (radians: a file may also give noise_az_deg) */
    uint32_t scope;    /**< RR_PARAM_KIND bits, RR_PARAM_PAIRING, RR_PARAM_RADAR */
    uint8_t type;      /**< rr_param_type */
    uint8_t is_angle;  /**< radians (front ends also accept degrees) */
    uint8_t bounds;    /**< RR_PARAM_MIN_OPEN, ... */
    double min;        /**< domain, in SI units (radians for angles, seconds, metres) */
    double max; /**< domain upper bound, SI units (see bounds) */
    const char *unit;  /**< "m", "rad", "s", "m^2/s", ... or "" */
    const char *note;  /**< remark on the domain ("" if none), e.g. "0: off" */
    const char *doc;   /**< one line: what it does */
    rr_real min_real;  /**< min and max as rr_real: the core's own checks compare in rr_real, so
                            that a float build (Cortex-M4F) needs no double arithmetic */
    rr_real max_real;  /**< max as rr_real (see min_real) */
} rr_param;

/** Number of rows. O(1). */
size_t rr_param_count(void);

/** Row i (0 .. rr_param_count() - 1), NULL beyond. O(1). */
const rr_param *rr_param_at(size_t i);

/** The first row named `name` whose scope shares a bit with `scope`, or
 *  NULL (also for NULL name). O(rows). */
const rr_param *rr_param_find(const char *name, uint32_t scope);

/** 1 if v is in p's domain (finite, of its type, within its bounds), else 0
 *  (also for NULL p). O(1). */
int rr_param_in_domain(const rr_param *p, double v);

/** rr_param_in_domain for a value the core already holds as rr_real, with no
 *  double arithmetic (the config checks use it). O(1). */
int rr_param_in_domain_real(const rr_param *p, rr_real v);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_PARAMS_H */
