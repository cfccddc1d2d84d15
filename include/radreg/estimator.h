/** @file
 * One estimator of any kind behind one interface: a tagged union over
 * IGMSR, MSR, LS, RLS, KF, IGMSR-T, CVKF and IGMSR-A, for code that picks the estimator
 * at run time (the pairing engine, the daemon, the Python bindings).
 *
 * Costs are those of the selected estimator (see its header); the dispatch
 * itself is O(1). sizeof(rr_estimator) is that of the largest member, in
 * practice rr_msr (RR_MSR_MAX_WINDOW samples).
 */
#ifndef RADREG_ESTIMATOR_H
#define RADREG_ESTIMATOR_H

#include "radreg/cvkf.h"
#include "radreg/igmsr.h"
#include "radreg/igmsra.h"
#include "radreg/igmsrt.h"
#include "radreg/kf.h"
#include "radreg/ls.h"
#include "radreg/msr.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Configuration of any estimator: a tagged union (rr_estimator_config_default fills it). */
typedef struct rr_estimator_config {
    rr_estimator_kind kind; /**< which estimator this configures */
    union {
        rr_igmsr_config igmsr; /* RR_EST_IGMSR and RR_EST_IGMSRT */
        rr_msr_config msr;
        rr_ls_config ls;
        rr_rls_config rls;
        rr_kf_config kf;
        rr_cvkf_config cvkf;
        rr_igmsra_config igmsra;
    } u; /**< the configuration of `kind` (only that member is valid) */
} rr_estimator_config;

/** Any estimator: a tagged union, sized for the largest. Caller-owned; initialise with
 *  rr_estimator_init. */
typedef struct rr_estimator {
    rr_estimator_kind kind; /**< which estimator the union holds */
    union {
        rr_igmsr igmsr;
        rr_igmsrt igmsrt;
        rr_msr msr;
        rr_ls ls;
        rr_rls rls;
        rr_kf kf;
        rr_cvkf cvkf;
        rr_igmsra igmsra;
    } u; /**< the state of `kind` (only that member is valid) */
} rr_estimator;

/** The defaults of `kind` for the given sample noise (NULL: two 100 m /
 *  0.3 degree radars). RR_E_ARG for NULL cfg, RR_E_CONFIG for an unknown
 *  kind (cfg untouched). O(1). */
rr_status rr_estimator_config_default(rr_estimator_config *cfg, rr_estimator_kind kind,
                                      const rr_sph *sample_noise);

/**
 * Set one parameter by name, in SI units (metres, radians, seconds), as a
 * configuration file or a binding would:
 *   all kinds:        noise_r, noise_az, noise_el
 *   IGMSR, IGMSR-T:   window, iterations, tolerance, lambda, kappa,
 *                     bandwidth_r, bandwidth_az, bandwidth_el,
 *                     bandwidth_scale (sets bandwidth = scale * noise),
 *                     adaptive (0 or 1), adaptive_scale; IGMSR-T also slope_shrink,
 *                     change_threshold
 *   MSR:              window, iterations, tolerance, bandwidth_r,
 *                     bandwidth_az, bandwidth_el, bandwidth_scale
 *   LS:               window
 *   RLS:              forgetting
 *   KF:               q_r, q_az, q_el
 *   CVKF:             q_r, q_az, q_el (rate noise, per s^3), rate_sigma_r,
 *                     rate_sigma_az, rate_sigma_el, gate, gate_reset
 *   IGMSR-A:          memory, q_level_*, q_trend_*, q_fast_*, rate_sigma_*
 *                     (* = r, az, el), bandwidth_scale, test_memory,
 *                     complexity, reseed, gate, reacquire
 * Integer parameters must be given as whole numbers in [0, 2^32).
 * Returns RR_OK, RR_E_ARG (NULL), RR_E_CONFIG (unknown key for this kind,
 * NaN, or a non-integer for an integer key). Range checks happen at init
 * (rr_estimator_init). O(number of keys).
 */
rr_status rr_estimator_config_set(rr_estimator_config *cfg, const char *key, double value);

/** Check cfg for its kind: RR_OK, RR_E_CONFIG, RR_E_ARG. O(1). */
rr_status rr_estimator_config_check(const rr_estimator_config *cfg);

/** Initialise e from cfg. RR_E_ARG, RR_E_CONFIG (e untouched). O(1). */
rr_status rr_estimator_init(rr_estimator *e, const rr_estimator_config *cfg);

/** Push a sample; errors and cost as the selected estimator's push
 *  (RR_E_STATE for an unknown kind). */
rr_status rr_estimator_push(rr_estimator *e, const rr_sph *sample, rr_time_us t);

/** Read the estimate: RR_OK, RR_E_EMPTY (no sample yet), RR_E_ARG, RR_E_STATE. O(1). */
rr_status rr_estimator_get(const rr_estimator *e, rr_estimate *out);

/** Forget all samples, keep the configuration. No-op for NULL. O(1). */
void rr_estimator_reset(rr_estimator *e);

/** Shift stored times by delta_us (after a clock jump). O(W). */
rr_status rr_estimator_shift_time(rr_estimator *e, rr_time_us delta_us);

/** The configuration a state was initialised with (e.g. to compare a state
 *  read back from a file with the one configured now). The union members
 *  other than the state's kind are zeroed. RR_OK, RR_E_ARG (NULL),
 *  RR_E_STATE (unknown kind). O(1). */
rr_status rr_estimator_config_of(const rr_estimator *e, rr_estimator_config *out);

/** Validate a state (e.g. read back from a file): RR_OK, RR_E_STATE, RR_E_ARG. O(W). */
rr_status rr_estimator_check(const rr_estimator *e);

/** The dominant mode of an adaptive estimator (IGMSR-A: its bank's "still",
 *  "level", "trend", "fast", or the dominant ensemble member's "window",
 *  "line", "velocity", "walk"; see igmsra.h), NULL for the other kinds,
 *  before the first sample and for NULL e. Static string. O(1). */
const char *rr_estimator_mode_name(const rr_estimator *e);

/** Short name: "igmsr", "msr", "ls", "rls", "kf", "igmsr-t", "cvkf",
 *  "igmsr-a"; "?" if unknown. */
const char *rr_estimator_name(rr_estimator_kind kind);

/** Kind from a name as above (case-sensitive). RR_E_CONFIG if unknown,
 *  RR_E_ARG for NULL. O(1). */
rr_status rr_estimator_kind_from_name(const char *name, rr_estimator_kind *kind);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_ESTIMATOR_H */
